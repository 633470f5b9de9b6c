//! Rigid boundaries and contact detection (paper eqs. 18-20).

use talus_geometry::closest_point_on_polyline;
use talus_smoothing::SmoothingCells;

use crate::error::{PfemError, invalid};

/// The friction coefficient of a rough contact: |q| ≤ 10 p, a friction angle of 84.3°. It
/// sticks wherever the boundary is pressed at all steeply, and, unlike an unbounded shear
/// force, holds nothing with p = 0 (a rough wall must not carry a block that merely touches
/// it).
pub const ROUGH_FRICTION: f64 = 10.0;

/// The shear strength of a contact interface (paper eq. 20).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "law", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum ContactLaw {
    /// No shear: |q| = 0.
    Frictionless,
    /// Coulomb friction |q| ≤ μ p with μ = tan φ.
    Frictional {
        /// The interface friction angle φ (degrees, in [0, 90)).
        friction_deg: f64,
    },
    /// Cohesive-frictional: |q| ≤ μ p + c ℓ, ℓ the contact's tributary length.
    CohesiveFrictional {
        /// The interface friction angle φ (degrees, in [0, 90)).
        friction_deg: f64,
        /// The interface cohesion c (Pa).
        cohesion: f64,
    },
    /// Rough: no slip while the particle presses on the boundary (e.g. a retaining wall's
    /// face). Written as Coulomb friction with the coefficient [`ROUGH_FRICTION`], so that a
    /// rough boundary holds nothing that does not press on it.
    Rough,
}

impl ContactLaw {
    /// Checks the law's parameters; `field` names the law in errors.
    pub fn validate(&self, field: &str) -> Result<(), PfemError> {
        let check_phi = |phi: f64| {
            if (0.0..90.0).contains(&phi) {
                Ok(())
            } else {
                Err(invalid(
                    format!("{field}.friction_deg"),
                    format!("must satisfy 0 ≤ φ < 90, got {phi}"),
                ))
            }
        };
        match *self {
            ContactLaw::Frictionless | ContactLaw::Rough => Ok(()),
            ContactLaw::Frictional { friction_deg } => check_phi(friction_deg),
            ContactLaw::CohesiveFrictional {
                friction_deg,
                cohesion,
            } => {
                check_phi(friction_deg)?;
                if cohesion >= 0.0 && cohesion.is_finite() {
                    Ok(())
                } else {
                    Err(invalid(
                        format!("{field}.cohesion"),
                        format!("must be non-negative and finite, got {cohesion}"),
                    ))
                }
            }
        }
    }

    /// The friction coefficient μ = tan φ; [`ROUGH_FRICTION`] for a rough law.
    pub fn friction_coefficient(&self) -> f64 {
        match *self {
            ContactLaw::Frictionless => 0.0,
            ContactLaw::Frictional { friction_deg }
            | ContactLaw::CohesiveFrictional { friction_deg, .. } => {
                friction_deg.to_radians().tan()
            }
            ContactLaw::Rough => ROUGH_FRICTION,
        }
    }

    /// The interface cohesion c (Pa).
    pub fn cohesion(&self) -> f64 {
        match *self {
            ContactLaw::CohesiveFrictional { cohesion, .. } => cohesion,
            _ => 0.0,
        }
    }
}

/// A rigid boundary: a polyline with the body on its left (walking from the first vertex to
/// the last) and a contact law.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBoundary {
    name: String,
    vertices: Vec<[f64; 2]>,
    law: ContactLaw,
}

impl RigidBoundary {
    /// A boundary named `name` along `vertices` (at least two, finite, no zero-length
    /// segment), the body on the left.
    pub fn new(name: &str, vertices: Vec<[f64; 2]>, law: ContactLaw) -> Result<Self, PfemError> {
        let field = format!("boundary `{name}`");
        if vertices.len() < 2 {
            return Err(invalid(
                format!("{field}.vertices"),
                "needs at least two vertices",
            ));
        }
        if vertices
            .iter()
            .any(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            return Err(invalid(format!("{field}.vertices"), "must be finite"));
        }
        if vertices
            .windows(2)
            .any(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) == 0.0)
        {
            return Err(invalid(
                format!("{field}.vertices"),
                "two consecutive vertices coincide",
            ));
        }
        law.validate(&field)?;
        Ok(Self {
            name: name.to_owned(),
            vertices,
            law,
        })
    }

    /// The boundary's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The polyline's vertices.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The contact law.
    pub fn law(&self) -> ContactLaw {
        self.law
    }

    /// The signed distance from `p` to the polyline (positive on the body's side), with the
    /// unit normal pointing into the body at the closest point. Ties between segments go to
    /// the first. Beyond an open end of the polyline (the closest point is an end vertex and
    /// `p` lies past it) the point is in open air: the distance is positive and the normal
    /// points from the end vertex to `p`. Likewise outside a convex corner (the top of a
    /// retaining wall), where the closest point is the corner's vertex: the normal points
    /// from the vertex to `p`, so that a particle passing over the corner is held off the
    /// vertex, not off the line of one of its segments.
    pub fn signed_distance(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let c = closest_point_on_polyline(p, &self.vertices).expect("validated: 2 vertices");
        let (i, d) = (c.segment, c.distance);
        let (a, b) = (self.vertices[i], self.vertices[i + 1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        // The left normal of the segment: into the body.
        let n = [-dy / len, dx / len];
        let side = (p[0] - a[0]) * n[0] + (p[1] - a[1]) * n[1];
        // The projection's parameter along the segment, unclamped.
        let t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (len * len);
        let past_end = (i == 0 && t < 0.0) || (i == self.vertices.len() - 2 && t > 1.0);
        if past_end {
            let q = c.point;
            let n = if d > 0.0 {
                [(p[0] - q[0]) / d, (p[1] - q[1]) / d]
            } else {
                n
            };
            return (d, n);
        }
        // The closest point is an interior vertex (the projection clamped to an end of its
        // segment), on the body's side: outside the corner if it turns right. Ties go to
        // the first segment, so the vertex is its end (t > 1), never the next one's start.
        if t > 1.0 && side > 0.0 && d > 0.0 {
            let v = i + 1;
            let (a, b, c) = (self.vertices[v - 1], self.vertices[v], self.vertices[v + 1]);
            let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            if turn < 0.0 {
                let q = b;
                return (d, [(p[0] - q[0]) / d, (p[1] - q[1]) / d]);
            }
        }
        (if side < 0.0 { -d } else { d }, n)
    }
}

/// Two segment normals whose cosine exceeds this (10°) face the same way: a particle gets
/// one contact for them, not two.
const SAME_NORMAL_COS: f64 = 0.984_807_753_012_208;

/// One potential contact between a particle and a rigid boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The particle.
    pub particle: usize,
    /// The boundary's index in the simulation's list.
    pub boundary: usize,
    /// The unit normal n_I of the boundary, pointing into the body.
    pub normal: [f64; 2],
    /// The gap g0_I at the start of the step (m); negative if the particle has penetrated.
    pub gap: f64,
    /// The tributary length ℓ_I (m) that carries the interface cohesion: half of each
    /// free-boundary edge at the particle whose other end also touches the same boundary
    /// ([`Contact::touches`]). Zero for a particle in no triangle.
    pub length: f64,
    /// The estimate ŝ_I of this step's tangential slip |t_Iᵀ Δu| (m), used to remove the
    /// dilatancy of associated friction (see [`crate::step`]). Zero unless set.
    pub slip_estimate: f64,
    /// The friction coefficient μ_I of this contact in the step (paper eq. 20): the
    /// boundary law's ([`ContactLaw::friction_coefficient`]); the step's contacts
    /// ([`crate::Simulation::contacts`]) have it lowered where the particle has another
    /// contact at a corner ([`cap_corner_friction`]).
    pub friction: f64,
}

/// A contact touches (and so carries the interface cohesion) when its gap is at most this
/// fraction of the particle spacing. A particle merely near a cohesive wall is not glued to it.
pub const TOUCH_GAP_FRACTION: f64 = 1e-2;

impl Contact {
    /// Whether the particle touches the boundary: gap ≤ [`TOUCH_GAP_FRACTION`] × `spacing`.
    pub fn touches(&self, spacing: f64) -> bool {
        self.gap <= TOUCH_GAP_FRACTION * spacing
    }

    /// The unit tangent t_I: the normal turned clockwise, so (t, n) is right-handed.
    pub fn tangent(&self) -> [f64; 2] {
        [self.normal[1], -self.normal[0]]
    }
}

/// The number of convex vertices (turning right, the bodies on the left) among the interior
/// vertices 1..=v of `boundary`, for each v: a chain of vertices i+1..=j has a convex one when
/// the counts at j and i differ.
fn convex_counts(boundary: &RigidBoundary) -> Vec<usize> {
    let v = boundary.vertices();
    let mut count = vec![0; v.len()];
    for i in 1..v.len() {
        let convex = i + 1 < v.len() && {
            let (a, b, c) = (v[i - 1], v[i], v[i + 1]);
            (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) < 0.0
        };
        count[i] = count[i - 1] + usize::from(convex);
    }
    count
}

/// Finds the potential contacts of the particles at `positions` with `boundaries`.
///
/// Only particles on the free boundary or in no triangle can touch a rigid boundary. A
/// particle is a potential contact of a boundary when its signed distance g0 lies in
/// (−h_k, h_k/2 + reach_k], with h_k its spacing and reach_k how far it may travel in the
/// step (`reach`). Contacts come ordered by particle, then boundary. A particle near a
/// concave corner of a boundary gets one contact per segment facing a distinct way (normals
/// 10° or more apart).
pub fn detect_contacts(
    positions: &[[f64; 2]],
    spacing: &[f64],
    reach: &[f64],
    cells: &SmoothingCells,
    boundaries: &[RigidBoundary],
) -> Vec<Contact> {
    let n = positions.len();
    let mut contacts = Vec::new();
    // Contacts with a further segment of a boundary at a concave corner.
    let mut secondary = Vec::new();
    // The contact index of each (particle, boundary) pair within `contacts`, for the
    // tributary lengths.
    let mut first_of = vec![usize::MAX; n];
    let convex_before: Vec<Vec<usize>> = boundaries.iter().map(convex_counts).collect();
    for k in 0..n {
        let on_surface = cells.is_boundary(k) || cells.areas()[k] == 0.0;
        if !on_surface {
            continue;
        }
        first_of[k] = contacts.len();
        let window = |gap: f64| gap > -spacing[k] && gap <= 0.5 * spacing[k] + reach[k];
        for (b, boundary) in boundaries.iter().enumerate() {
            let (gap, normal) = boundary.signed_distance(positions[k]);
            if !window(gap) {
                continue;
            }
            contacts.push(Contact {
                particle: k,
                boundary: b,
                normal,
                gap,
                length: 0.0,
                slip_estimate: 0.0,
                friction: boundary.law().friction_coefficient(),
            });
            // At a concave corner (a floor meeting a wall) the nearest segment is not the only
            // one the particle may reach: every segment facing another way whose span the
            // particle lies over gets a contact too (without cohesive length). Not across a
            // convex corner (the top of a retaining wall): there the rigid side is the
            // intersection of the two half-planes, and a particle beside the wall's face,
            // below its top, lies "under" the top without being in the wall; a particle on
            // the top lies "behind" both faces, whose two contacts would push it out both
            // ways at once.
            let first = contacts.len() - 1;
            let nearest = closest_point_on_polyline(positions[k], boundary.vertices())
                .expect("validated: 2 vertices")
                .segment;
            let vertices = boundary.vertices();
            for (s, w) in vertices.windows(2).enumerate() {
                // Every vertex from the nearest segment to this one must turn left, the
                // bodies on the left: a concave corner (or a chain of them, a channel).
                let (i, j) = (s.min(nearest), s.max(nearest));
                if convex_before[b][j] != convex_before[b][i] {
                    continue;
                }
                let (a, e) = (w[0], w[1]);
                let d = [e[0] - a[0], e[1] - a[1]];
                let len = d[0].hypot(d[1]);
                let n = [-d[1] / len, d[0] / len];
                let r = [positions[k][0] - a[0], positions[k][1] - a[1]];
                let t = (r[0] * d[0] + r[1] * d[1]) / (len * len);
                let side = r[0] * n[0] + r[1] * n[1];
                let distinct = contacts[first..]
                    .iter()
                    .all(|c| c.normal[0] * n[0] + c.normal[1] * n[1] < SAME_NORMAL_COS);
                if (0.0..=1.0).contains(&t) && window(side) && distinct {
                    secondary.push(contacts.len());
                    contacts.push(Contact {
                        particle: k,
                        boundary: b,
                        normal: n,
                        gap: side,
                        length: 0.0,
                        slip_estimate: 0.0,
                        friction: boundary.law().friction_coefficient(),
                    });
                }
            }
        }
    }
    // Tributary lengths: an edge whose two ends both touch a boundary lies along it. A
    // neighbour that is only near the boundary (a potential contact of a fast particle) does
    // not count.
    let touches = |k: usize, b: usize, contacts: &[Contact]| -> bool {
        let start = first_of[k];
        start != usize::MAX
            && contacts[start..]
                .iter()
                .take_while(|c| c.particle == k)
                .any(|c| c.boundary == b && c.touches(spacing[k]))
    };
    for i in 0..contacts.len() {
        let (k, b) = (contacts[i].particle, contacts[i].boundary);
        let mut length = 0.0;
        for &j in cells.boundary_neighbours(k) {
            if touches(j, b, &contacts) {
                let (p, q) = (positions[k], positions[j]);
                length += 0.5 * (q[0] - p[0]).hypot(q[1] - p[1]);
            }
        }
        contacts[i].length = length;
    }
    for i in secondary {
        contacts[i].length = 0.0;
    }
    contacts
}

/// The friction angles of two contacts of one particle add up to at most π − θ − this
/// (5°), θ the angle between their normals ([`cap_corner_friction`]).
pub const CORNER_FRICTION_MARGIN: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Lowers the friction of contacts that meet at a corner so that no pair of them can
/// squeeze their particle (`contacts` ordered by particle, as [`detect_contacts`] gives
/// them). Applied to a step's contacts once those that take no force are dropped, and to
/// every potential contact (within the detection window, touching or not): both of a pair
/// may close during the step.
///
/// Two Coulomb contacts of one particle, with friction angles φ₁, φ₂ and normals θ apart,
/// can carry a self-equilibrating pair of forces (each one's reaction in the other's friction
/// cone) when φ₁ + φ₂ ≥ π − θ: at a right angle, the floor's friction balancing the wall's
/// normal force and the wall's friction the floor's, whenever μ₁μ₂ ≥ 1. Such a pair does no
/// work and has any size, so the step's program does not fix it (the contact forces are
/// indeterminate), and with both gaps negative it lowers the objective without bound (the
/// step is unbounded). Two rough contacts (μ = 10) at the foot of a retaining wall are such a
/// pair. So for each pair of a particle's contacts the angles are brought to
/// φ₁ + φ₂ ≤ π − θ − [`CORNER_FRICTION_MARGIN`], taking from the larger angle first (a
/// frictional floor keeps its angle against a rough wall) and then from both alike; where
/// the budget is gone (normals nearly opposite) both become frictionless.
///
/// Pairs only: a particle whose contact normals alone span the plane (three faces around
/// it, or two opposite ones, a slot one particle wide) can still be squeezed without
/// friction, and no friction cap removes that.
pub fn cap_corner_friction(contacts: &mut [Contact]) {
    let mut start = 0;
    while start < contacts.len() {
        let k = contacts[start].particle;
        let end = start
            + contacts[start..]
                .iter()
                .take_while(|c| c.particle == k)
                .count();
        for i in start..end {
            for j in i + 1..end {
                let (a, b) = (contacts[i], contacts[j]);
                let cos = (a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1]).clamp(-1.0, 1.0);
                let budget = std::f64::consts::PI - cos.acos() - CORNER_FRICTION_MARGIN;
                let (phi_a, phi_b) = (a.friction.atan(), b.friction.atan());
                if phi_a + phi_b <= budget {
                    continue;
                }
                let (phi_a, phi_b) = if budget <= 0.0 {
                    (0.0, 0.0)
                } else {
                    let low = phi_a.min(phi_b);
                    if low <= 0.5 * budget {
                        // The larger angle gives way; the smaller keeps its value.
                        let high = budget - low;
                        if phi_a <= phi_b {
                            (phi_a, high)
                        } else {
                            (high, phi_b)
                        }
                    } else {
                        (0.5 * budget, 0.5 * budget)
                    }
                };
                contacts[i].friction = phi_a.tan();
                contacts[j].friction = phi_b.tan();
            }
        }
        start = end;
    }
}

/// A triangle reaches into a boundary's rigid side when its centroid lies behind the
/// boundary by more than this fraction of the smallest spacing of its corners.
pub const BEHIND_FRACTION: f64 = 0.1;

/// Drops from `triangles` (of the particles at `positions`, each of spacing `spacing`) those
/// that reach into a rigid boundary: whose centroid lies behind a boundary (its signed
/// distance below −[`BEHIND_FRACTION`] h), or that hold a vertex of a boundary strictly
/// inside. The alpha shape knows only the particles: over the top of a retaining wall,
/// debris piled in front of it and the cliff behind it are close enough to be meshed
/// together, and the triangles over the wall's top corners then cover the wall; the
/// particles at their corners are inside the mesh, where no contact is looked for, and sink
/// into the wall. Without those triangles they are on the free boundary and touch the wall.
pub fn clear_of_boundaries(
    positions: &[[f64; 2]],
    spacing: &[f64],
    triangles: Vec<[usize; 3]>,
    boundaries: &[RigidBoundary],
) -> Vec<[usize; 3]> {
    if boundaries.is_empty() {
        return triangles;
    }
    triangles
        .into_iter()
        .filter(|t| {
            let [a, b, c] = t.map(|k| positions[k]);
            let h = t.iter().map(|&k| spacing[k]).fold(f64::INFINITY, f64::min);
            let centroid = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0];
            let lo = [a[0].min(b[0]).min(c[0]), a[1].min(b[1]).min(c[1])];
            let hi = [a[0].max(b[0]).max(c[0]), a[1].max(b[1]).max(c[1])];
            let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            // Strictly inside: on the triangle's side of its three edges, by more than a
            // rounding error. A vertex a tenth of a spacing inside was tried instead: it keeps
            // the slivers over the top corner of a wall's back face, and two of the six
            // section-7 runs on the paper's times then stopped with an unbounded step
            // (docs/retaining-walls.md). The strict rule drops such a sliver as soon as the
            // cliff's face above the wall leans over the corner.
            let inside = |v: [f64; 2]| {
                let margin = 1e-9 * area2.abs();
                let edge = |p: [f64; 2], q: [f64; 2]| {
                    ((q[0] - p[0]) * (v[1] - p[1]) - (q[1] - p[1]) * (v[0] - p[0])) * area2.signum()
                };
                edge(a, b) > margin && edge(b, c) > margin && edge(c, a) > margin
            };
            !boundaries.iter().any(|boundary| {
                let behind = boundary.signed_distance(centroid).0 < -BEHIND_FRACTION * h;
                behind
                    || boundary.vertices().iter().any(|&v| {
                        v[0] > lo[0] && v[0] < hi[0] && v[1] > lo[1] && v[1] < hi[1] && inside(v)
                    })
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(particle: usize, normal: [f64; 2], friction: f64) -> Contact {
        Contact {
            particle,
            boundary: 0,
            normal,
            gap: 0.0,
            length: 0.0,
            slip_estimate: 0.0,
            friction,
        }
    }

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn two_rough_contacts_at_a_right_angle_share_what_the_corner_allows() {
        let mut c = [
            contact(0, [0.0, 1.0], ROUGH_FRICTION),
            contact(0, [1.0, 0.0], ROUGH_FRICTION),
        ];
        cap_corner_friction(&mut c);
        // φ1 + φ2 = 90° − 5°, alike: μ = tan 42.5° < 1, so μ1 μ2 < 1.
        for k in &c {
            assert!(
                (k.friction.atan() - 42.5 * DEG).abs() < 1e-12,
                "{}",
                k.friction
            );
        }
        assert!(c[0].friction * c[1].friction < 1.0);
    }

    #[test]
    fn a_frictional_floor_keeps_its_angle_against_a_rough_wall() {
        let mut c = [
            contact(3, [0.0, 1.0], (30.0 * DEG).tan()),
            contact(3, [1.0, 0.0], ROUGH_FRICTION),
        ];
        cap_corner_friction(&mut c);
        assert!((c[0].friction.atan() - 30.0 * DEG).abs() < 1e-12);
        assert!((c[1].friction.atan() - 55.0 * DEG).abs() < 1e-12);
    }

    #[test]
    fn contacts_that_cannot_squeeze_or_belong_to_other_particles_are_left_alone() {
        // Two smooth-ish contacts at a right angle: 20° + 20° < 85°.
        let mu = (20.0 * DEG).tan();
        let mut c = [
            contact(0, [0.0, 1.0], mu),
            contact(0, [1.0, 0.0], mu),
            // Rough, but on two particles.
            contact(1, [0.0, 1.0], ROUGH_FRICTION),
            contact(2, [1.0, 0.0], ROUGH_FRICTION),
        ];
        let before = c;
        cap_corner_friction(&mut c);
        assert_eq!(c, before);
    }

    #[test]
    fn nearly_opposite_contacts_lose_their_friction() {
        let a = 178.0 * DEG;
        let mut c = [
            contact(0, [0.0, 1.0], ROUGH_FRICTION),
            contact(0, [a.sin(), a.cos()], ROUGH_FRICTION),
        ];
        cap_corner_friction(&mut c);
        assert_eq!(c[0].friction, 0.0);
        assert_eq!(c[1].friction, 0.0);
    }
}
