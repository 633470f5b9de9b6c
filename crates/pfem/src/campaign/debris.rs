//! The debris part: what becomes of the states kept and of a failure's mass (DESIGN.md §6).

use talus_geometry::{Polygon, boundary_loops, connected_components, fill_polygon};

use super::Failure;
use crate::error::{PfemError, invalid};
use crate::simulation::Simulation;

/// Acts on the body after each state the run keeps and after each failure.
pub trait Debris {
    /// After a state the run keeps.
    fn after_step(&mut self, _sim: &mut Simulation) -> Result<(), PfemError> {
        Ok(())
    }

    /// After a failure: `sim` is at its onset, `failure.onset.failed` marks the failed
    /// mass. Fills in what was removed; `false` when nothing would be left of the body.
    fn on_failure(
        &mut self,
        sim: &mut Simulation,
        failure: &mut Failure,
    ) -> Result<bool, PfemError>;
}

/// Transport-limited conditions: the failed mass stays and flows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Keep;

impl Debris for Keep {
    fn on_failure(&mut self, _sim: &mut Simulation, _f: &mut Failure) -> Result<bool, PfemError> {
        Ok(true)
    }
}

/// What becomes of the particles a removal leaves along the new face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Resurface {
    /// They stay as the failure left them (the paper's method): the surface is the cut
    /// through the shear band, rough at the scale of a particle spacing, and the particles
    /// next to it are those the band sheared.
    #[default]
    Keep,
    /// The cut is smoothed and the body filled afresh: see [`reseeded`].
    Reseed,
}

/// Weathering-limited conditions (paper section 5): the failed mass is removed together
/// with whatever it leaves unconnected to the largest remaining piece (fragments and lone
/// particles), the body is remeshed, and re-seeded if asked.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Remove {
    /// Whether the new face is re-seeded.
    pub resurface: Resurface,
}

impl Debris for Remove {
    fn on_failure(&mut self, sim: &mut Simulation, f: &mut Failure) -> Result<bool, PfemError> {
        let is_failed = &f.onset.failed;
        let n = is_failed.len();
        let failed: Vec<usize> = (0..n).filter(|&k| is_failed[k]).collect();
        let area0 = sim.area();
        let mass0 = sim.particles().total_mass();
        // Which particles were on the surface before the removal, followed through it.
        let mut was_boundary = vec![false; n];
        for l in boundary_loops(&sim.mesh())? {
            for &k in &l.vertices {
                was_boundary[k] = true;
            }
        }
        sim.remove_particles(&failed)?;
        retain_flags(&mut was_boundary, is_failed);
        let fragments = fragments(sim)?;
        if fragments.len() == sim.particles().len() {
            return Ok(false);
        }
        if !fragments.is_empty() {
            sim.remove_particles(&fragments)?;
            let mut gone = vec![false; was_boundary.len()];
            for &k in &fragments {
                gone[k] = true;
            }
            retain_flags(&mut was_boundary, &gone);
        }
        f.removed_particles = n - sim.particles().len();
        f.removed_area = area0 - sim.area();
        f.removed_mass = mass0 - sim.particles().total_mass();
        if self.resurface == Resurface::Reseed {
            let area1 = sim.area();
            if let Some(new) = reseeded(sim, &was_boundary)? {
                *sim = new;
                f.resurfaced = true;
            }
            f.resurface_area_change = sim.area() - area1;
        }
        Ok(true)
    }
}

/// Keeps the entries of `flags` whose particle is not `gone`.
fn retain_flags(flags: &mut Vec<bool>, gone: &[bool]) {
    let mut k = 0;
    flags.retain(|_| {
        k += 1;
        !gone[k - 1]
    });
}

/// The particles outside the largest connected piece of the mesh (lone particles included).
fn fragments(sim: &Simulation) -> Result<Vec<usize>, PfemError> {
    let mesh = sim.mesh();
    let comps = connected_components(&mesh)?;
    let counts = comps.point_counts();
    let Some(largest) = (0..counts.len()).max_by_key(|&i| (counts[i], std::cmp::Reverse(i))) else {
        return Ok((0..sim.particles().len()).collect());
    };
    Ok((0..sim.particles().len())
        .filter(|&k| comps.of_point[k] != Some(largest))
        .collect())
}

/// The particles' spacing h, which must be the same for all of them to re-seed.
pub(crate) fn uniform_spacing(sim: &Simulation) -> Result<f64, PfemError> {
    let s = &sim.particles().spacing;
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &h| (a.min(h), b.max(h)));
    if hi > lo * (1.0 + 1e-9) {
        return Err(invalid(
            "resurface",
            format!("re-seeding needs one particle spacing, got {lo} to {hi} m"),
        ));
    }
    Ok(hi)
}

/// The cliff re-seeded after a removal ([`Resurface::Reseed`]), or `None` when its mesh is
/// not one simple polygon (a hole, a pinch, or no new surface), which is then kept.
///
/// The removal cuts through the shear band between particles, so the new face is a
/// staircase about a spacing h rough, and the particles next to it are those the band
/// sheared out of their lattice. Both make the next failure depend on the mesh more than
/// the collapse load of a smooth profile does (docs/uniform-weathering.md). Here:
///
/// 1. the outline is the mesh's boundary loop; its vertices that were on the surface before
///    the removal stay where they are, and each run of newly exposed ones (the cut) is
///    smoothed by two passes of the (1/4, 1/2, 1/4) filter between its two fixed
///    neighbours, then resampled at equal arc lengths of at most h;
/// 2. the polygon so found is filled afresh at h (`talus_geometry::fill_polygon`: particles
///    on its edges, a triangular lattice inside);
/// 3. each new particle takes the state of the nearest old one
///    ([`Simulation::refilled`]), and the body is meshed with the polygon as its known
///    boundary.
///
/// The next state re-equilibrates the mapped stresses. This is the one place the recession
/// maps state between particles; the area change is reported
/// ([`Failure::resurface_area_change`]).
pub fn reseeded(sim: &Simulation, was_boundary: &[bool]) -> Result<Option<Simulation>, PfemError> {
    let h = uniform_spacing(sim)?;
    let loops = boundary_loops(&sim.mesh())?;
    let [outline] = loops.as_slice() else {
        return Ok(None);
    };
    let v = &outline.vertices;
    let m = v.len();
    let mut seen = vec![false; sim.particles().len()];
    for &k in v {
        if std::mem::replace(&mut seen[k], true) {
            return Ok(None);
        }
    }
    let pos = &sim.particles().position;
    let exposed: Vec<bool> = v.iter().map(|&k| !was_boundary[k]).collect();
    let Some(s) = (0..m).find(|&i| !exposed[i]) else {
        return Ok(None);
    };
    if exposed.iter().all(|&e| !e) {
        return Ok(None);
    }
    let mut polygon = Vec::with_capacity(m);
    let mut i = 0;
    while i < m {
        let a = pos[v[(s + i) % m]];
        polygon.push(a);
        let mut run = Vec::new();
        let mut j = i + 1;
        while j < m && exposed[(s + j) % m] {
            run.push(pos[v[(s + j) % m]]);
            j += 1;
        }
        if !run.is_empty() {
            let b = pos[v[(s + j) % m]];
            polygon.extend(smoothed_run(a, &run, b, h));
        }
        i = j;
    }
    let polygon = Polygon::new(polygon)?;
    let cloud = fill_polygon(&polygon, h)?;
    Ok(Some(sim.refilled(cloud.points, &cloud.boundary_edges)?))
}

/// The run of points between the fixed ends `a` and `b`, smoothed by two passes of the
/// (1/4, 1/2, 1/4) filter and resampled at equal arc lengths of at most `h`: the interior
/// points of the resampled polyline, `a` and `b` excluded.
fn smoothed_run(a: [f64; 2], run: &[[f64; 2]], b: [f64; 2], h: f64) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = std::iter::once(a)
        .chain(run.iter().copied())
        .chain(std::iter::once(b))
        .collect();
    for _ in 0..2 {
        let q = p.clone();
        for i in 1..p.len() - 1 {
            for d in 0..2 {
                p[i][d] = 0.25 * q[i - 1][d] + 0.5 * q[i][d] + 0.25 * q[i + 1][d];
            }
        }
    }
    let seg: Vec<f64> = p
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .collect();
    let total: f64 = seg.iter().sum();
    let parts = ((total / h) - 1e-9).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(parts.saturating_sub(1));
    let (mut k, mut walked) = (0, 0.0);
    for t in 1..parts {
        let target = total * t as f64 / parts as f64;
        while k + 1 < seg.len() && walked + seg[k] < target {
            walked += seg[k];
            k += 1;
        }
        let f = if seg[k] > 0.0 {
            ((target - walked) / seg[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([
            p[k][0] + f * (p[k + 1][0] - p[k][0]),
            p[k][1] + f * (p[k + 1][1] - p[k][1]),
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::smoothed_run;

    #[test]
    fn a_straight_run_stays_straight_and_is_resampled_at_most_h_apart() {
        let run: Vec<[f64; 2]> = (1..10)
            .map(|k| [0.37 * k as f64, 0.74 * k as f64])
            .collect();
        let (a, b) = ([0.0, 0.0], [3.7, 7.4]);
        let h = 1.0;
        let out = smoothed_run(a, &run, b, h);
        let total = 3.7f64.hypot(7.4);
        assert_eq!(out.len() + 1, (total / h).ceil() as usize);
        let pts: Vec<[f64; 2]> = std::iter::once(a).chain(out).chain([b]).collect();
        for w in pts.windows(2) {
            let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(
                (len - total / (pts.len() - 1) as f64).abs() < 1e-12,
                "{len}"
            );
            // On the line y = 2x.
            assert!((w[1][1] - 2.0 * w[1][0]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_staircase_is_flattened() {
        // Steps of half a spacing about the line y = 0.
        let run: Vec<[f64; 2]> = (1..20)
            .map(|k| [0.5 * k as f64, if k % 2 == 0 { 0.25 } else { -0.25 }])
            .collect();
        let out = smoothed_run([0.0, 0.25], &run, [10.0, 0.25], 1.0);
        // The filter removes the alternation; what is left is the ends' pull, under h/8.
        for p in &out {
            assert!(p[1].abs() < 0.125, "{p:?}");
        }
        // About 10 m long: ten or eleven parts of at most h.
        assert!((9..=10).contains(&out.len()), "{}", out.len());
        let pts: Vec<[f64; 2]> = std::iter::once([0.0, 0.25])
            .chain(out)
            .chain([[10.0, 0.25]])
            .collect();
        for w in pts.windows(2) {
            assert!((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) <= 1.0 + 1e-12);
        }
    }
}
