//! Strength reduction between quasi-static states (paper section 5; DESIGN.md §5-6).
//!
//! Weathering lowers the cohesion of every particle by Δc between quasi-static states, the
//! friction staying constant; each state is the elasto-plastic step from the previous one
//! (the history stays on the particles). A failure is declared when either criterion fires:
//!
//! - **displacement**: the failure index I = d_crest / H, the horizontal displacement of the
//!   crest particle since the reference state over the cliff height, reaches
//!   I_failure (3.5 × 10⁻³ in the paper);
//! - **no admissible state**: the quasi-static program is infeasible, i.e. no statically
//!   admissible stress field exists with the lowered strength (collapse); the campaign's
//!   [`Inadmissibility`](crate::campaign::Inadmissibility) detector also counts a state
//!   that turns the mesh inside out, and one whose contacts keep sliding.
//!
//! The failed mass is identified from the mechanism: the particles whose displacement in the
//! failing state (for the displacement criterion, the last step's Δu; for collapse, the
//! solver's certificate of infeasibility, the collapse velocity field) is at least
//! [`MECHANISM_FRACTION`] of the largest.

use talus_conic::SolveStatus;

use crate::error::PfemError;
use crate::simulation::{RunStats, Simulation};

/// No particle moving less than this fraction of the mechanism's largest displacement
/// belongs to the failed mass; the particles moving at least half of it seed the block's
/// rigid motion (see [`failed_mass`]).
pub const MECHANISM_FRACTION: f64 = 0.1;

/// Which criterion declared a failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailureCriterion {
    /// The failure index reached the threshold.
    Displacement {
        /// The failure index I = d_crest / H reached.
        index: f64,
    },
    /// The quasi-static program has no solution: no statically admissible state.
    NoAdmissibleState {
        /// The solver's status (an infeasibility).
        status: SolveStatus,
    },
    /// The failing step's displacement is so large that it would turn a triangle inside
    /// out: a mechanism has formed, and the state it leads to cannot be meshed, so the
    /// failure index cannot be measured on it.
    MeshInverted {
        /// The first triangle that would invert.
        triangle: usize,
    },
    /// A quasi-static state whose contacts keep sliding: the friction fixed point ended with
    /// μ|slip − ŝ| at some contact at least the detector's threshold of its particle's
    /// spacing ([`crate::campaign::SLIDING_MISMATCH`] by default; any on the event clock,
    /// [`crate::campaign::Inadmissibility::unsettled`]). Each solve lets the contact slide by as much as it is allowed to
    /// without opening, and it takes all of it and more: no equilibrium with non-dilatant
    /// Coulomb friction is near, the body slides off (a mechanism, as a collapse is one; its
    /// mechanism is the next step's first solve, as for a collapse).
    Sliding {
        /// The largest μ |slip − estimate| left (m).
        mismatch: f64,
        /// The same over the spacing of the contact's particle.
        relative: f64,
    },
}

/// The particles that move with a mechanism: those that follow the failing block's rigid
/// motion more closely than they stay at rest.
///
/// A mechanism is a block moving almost rigidly over a shear band a few particles wide
/// (paper fig. 7), whose particles move by anything between the block's motion and none.
/// The block's motion R(x) = t + ω ẑ × (x − x̄) is fitted by least squares to the particles
/// moving at least half the largest displacement; then particle k belongs to the failed mass
/// when |u_k − R(x_k)| < |u_k| (it is nearer to moving with the block than to standing
/// still, which cuts the band along its middle) and |u_k| ≥ [`MECHANISM_FRACTION`] × max |u|.
/// The fit is repeated on the particles so found until they no longer change (at most 8
/// times). Positions are `positions`, displacements `mechanism`; empty when nothing moves.
pub fn failed_mass(positions: &[[f64; 2]], mechanism: &[[f64; 2]]) -> Vec<usize> {
    let norm = |u: [f64; 2]| u[0].hypot(u[1]);
    let max = mechanism.iter().map(|&u| norm(u)).fold(0.0, f64::max);
    if max == 0.0 || !max.is_finite() {
        return Vec::new();
    }
    let mut set: Vec<usize> = (0..mechanism.len())
        .filter(|&k| norm(mechanism[k]) >= 0.5 * max)
        .collect();
    for _ in 0..8 {
        let [t, c, omega] = fit_rigid(positions, mechanism, &set);
        let next: Vec<usize> = (0..mechanism.len())
            .filter(|&k| {
                let u = mechanism[k];
                let d = [positions[k][0] - c[0], positions[k][1] - c[1]];
                let r = [t[0] - omega[0] * d[1], t[1] + omega[0] * d[0]];
                norm(u) >= MECHANISM_FRACTION * max && norm([u[0] - r[0], u[1] - r[1]]) < norm(u)
            })
            .collect();
        if next == set || next.is_empty() {
            return if next.is_empty() { set } else { next };
        }
        set = next;
    }
    set
}

/// The least-squares rigid motion of the particles `set`: [translation at the centroid,
/// centroid, [ω, 0]] with u ≈ t + ω ẑ × (x − x̄) (small rotation).
fn fit_rigid(positions: &[[f64; 2]], u: &[[f64; 2]], set: &[usize]) -> [[f64; 2]; 3] {
    let n = set.len().max(1) as f64;
    let mut c = [0.0; 2];
    let mut t = [0.0; 2];
    for &k in set {
        c[0] += positions[k][0] / n;
        c[1] += positions[k][1] / n;
        t[0] += u[k][0] / n;
        t[1] += u[k][1] / n;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for &k in set {
        let d = [positions[k][0] - c[0], positions[k][1] - c[1]];
        num += d[0] * u[k][1] - d[1] * u[k][0];
        den += d[0] * d[0] + d[1] * d[1];
    }
    let omega = if den > 0.0 { num / den } else { 0.0 };
    [t, c, [omega, 0.0]]
}

/// The mechanism of a failing step that leaves no state, from the current state with its
/// current strengths, scaled to a largest entry of 1, and the work of solving for it: the
/// displacement field of the infeasible program's certificate (no admissible state), or the
/// step's own displacement (one that would invert the mesh).
pub(crate) fn collapse_mechanism(sim: &Simulation) -> Result<(Vec<[f64; 2]>, RunStats), PfemError> {
    let r = sim.solve_next()?;
    let work = RunStats {
        solves: 1,
        solver_iterations: u64::from(r.iterations),
        solver_fallbacks: u64::from(r.solver_fallback),
        assembly_time: r.assembly_time,
        solve_time: r.solve_time,
        ..Default::default()
    };
    let max = r
        .delta_u
        .iter()
        .map(|u| u[0].hypot(u[1]))
        .fold(0.0, f64::max);
    let s = if max > 0.0 { 1.0 / max } else { 0.0 };
    Ok((
        r.delta_u.iter().map(|u| [u[0] * s, u[1] * s]).collect(),
        work,
    ))
}

/// The crest of a cliff whose face looks towards −x: the free-surface particle lying on the
/// undisturbed top level `level` (within `tolerance`, m) that is furthest towards −x
/// (DESIGN.md §6). `None` if no free-surface particle lies on that level.
pub fn crest(sim: &Simulation, level: f64, tolerance: f64) -> Option<[f64; 2]> {
    crest_particle(sim, level, tolerance).map(|k| sim.particles().position[k])
}

/// As [`crest`], among the particles displaced by at most `max_displacement` (m) only: the
/// crest of the undisturbed zone. A particle of a landslide that is still on the top level
/// in its first steps (or debris left there) is not the crest. `None` if no such particle
/// lies on the level.
pub fn undisturbed_crest(
    sim: &Simulation,
    level: f64,
    tolerance: f64,
    max_displacement: f64,
) -> Option<[f64; 2]> {
    let u = &sim.particles().displacement;
    crest_particle_among(sim, level, tolerance, |k| {
        u[k][0].hypot(u[k][1]) <= max_displacement
    })
    .map(|k| sim.particles().position[k])
}

/// The index of the particle [`crest`] finds (the lowest index among equals).
pub fn crest_particle(sim: &Simulation, level: f64, tolerance: f64) -> Option<usize> {
    crest_particle_among(sim, level, tolerance, |_| true)
}

fn crest_particle_among(
    sim: &Simulation,
    level: f64,
    tolerance: f64,
    keep: impl Fn(usize) -> bool,
) -> Option<usize> {
    let cells = sim.cells();
    talus_geometry::crest(&sim.particles().position, level, tolerance, |k| {
        cells.is_boundary(k) && keep(k)
    })
}
