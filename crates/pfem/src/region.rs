//! The active region of a dynamic step: simulate only what moves (DESIGN.md §4), verified by
//! the out-of-balance force on the rest.
//!
//! Most dynamic steps of a cliff's recession move a few hundred particles (a slab falling,
//! the surface of a pile) while thousands stand still far from yield. A step with a region
//! solves the step program (eq. A5) with every particle outside the region held at Δu = 0
//! ([`crate::StepInput::held`]); only the particles whose cell touches a free degree of
//! freedom keep their stress blocks in the program ([`crate::StepInput::stress_nodes`]), the
//! deeper ones keep σ_n. The region's particles are
//!
//! - those that move (speed above [`RegionParams::speed`]) or moved in the last
//!   [`RegionParams::linger`] steps,
//! - those whose stress is near yield ([`RegionParams::yield_ratio`]),
//! - those whose strength changed since they were last solved,
//!
//! and [`RegionParams::rings`] rings of mesh neighbours around them.
//!
//! **Why it is safe.** Holding Δu = 0 is the whole program with a displacement prescribed;
//! a held particle's equilibrium row (eq. 19) is then not enforced. After each step with a
//! region, [`out_of_balance`] evaluates every held row from the new stresses: the residual
//! r = Bᵀσ_{n+1} − f̂ − (n p + t q), with the contact force the admissible one (p ≥ 0,
//! |q| ≤ μp + cℓ, eq. 20) nearest to balancing it. Where |r| exceeds
//! [`RegionParams::balance_tolerance`] times the particle's weight, those particles and their
//! rings wake and the step is solved again ([`crate::Simulation`]). A held particle does no
//! work (Δu = 0) and a deep one's stress is unchanged, so holding never creates energy; it can
//! only withhold motion, and the check bounds the force withheld. The whole program is
//! solved every [`RegionParams::whole_every`] steps and at each phase change, and each such
//! step counts the particles the region would have held that were out of balance
//! ([`RegionStats::unbalanced_at_checks`]).

use talus_material::MaterialParams;
use talus_smoothing::SmoothingCells;

use crate::boundary::{Contact, RigidBoundary};
use crate::error::{PfemError, invalid};
use crate::particles::Particles;
use crate::step::{StepParams, carries_stress};

/// How a particle outside the region moves over a step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Hold {
    /// At rest, Δu = 0: its row then lacks m v_n/Δt, so a particle cannot be held while it
    /// moves faster than about `balance_tolerance` · g · Δt (less on a stiff mesh, where the
    /// elastic force of its offset v_n Δt dominates: docs/active-region.md), and the region
    /// seeds every particle faster than [`RegionParams::speed`].
    #[default]
    Rest,
    /// At its predicted motion, Δu = v_n Δt ([`crate::StepInput::held_motion`]), or at rest
    /// if it is no faster than [`RegionParams::speed`] (its row then lacks m v_n/(θ2 Δt), as
    /// on [`Hold::Rest`]; with θ2 < 1 its velocity changes sign each such step, −(1 − θ2)/θ2
    /// times v_n, 0 at θ2 = 1). A particle at its predicted motion keeps
    /// its velocity, its row lacks m times its true acceleration and the elastic force of
    /// the offset a Δt² (which dominates where c_p Δt exceeds the spacing: the check then
    /// holds a particle only below about `balance_tolerance` · g · (h/(c_p Δt))²,
    /// docs/active-region.md), and the region seeds
    /// the particles whose velocity changed in a step by more than
    /// [`RegionParams::acceleration`] · g · Δt. The stresses outside the program take the
    /// motion elastically, and one that the motion carries within `yield_ratio` of the cone
    /// the program writes wakes; so does a held particle that closes on a boundary faster
    /// than that change of velocity, or moves along one it touches faster than `speed`.
    Predicted,
}

/// The parameters of the active region, each with its default.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct RegionParams {
    /// A particle moves when its speed exceeds this (m/s). Default 10⁻⁴ m/s: a held
    /// particle's row lacks m v/Δt, 10⁻³ of its weight at Δt = 0.01 s and g = 10 m/s².
    /// With [`Hold::Predicted`] a held particle no faster than this is held at rest.
    pub speed: f64,
    /// A particle stays in the region this many steps after it last moved. Default 5.
    pub linger: u32,
    /// Rings of mesh neighbours added around the particles that seed the region, and around
    /// those woken by the check. Default 2.
    pub rings: u32,
    /// A particle is near yield when its shear radius exceeds this fraction of the
    /// Mohr-Coulomb radius at its mean stress, in (0, 1]. Default 0.9.
    pub yield_ratio: f64,
    /// A held particle is out of balance when its residual force exceeds this fraction of
    /// its weight m|g|, > 0. Default 10⁻².
    pub balance_tolerance: f64,
    /// The whole program is solved every this many dynamic steps (≥ 1), and at each phase
    /// change. Default 25.
    pub whole_every: u32,
    /// The most re-solves of one sub-step with a grown region; then the whole program is
    /// solved. Default 3.
    pub max_resolves: u32,
    /// How the particles outside the region move. Default [`Hold::Rest`].
    pub hold: Hold,
    /// With [`Hold::Predicted`], a particle moves when its velocity changed in a step by
    /// more than this fraction of g Δt (≥ 0). Default 5·10⁻³, half the balance tolerance:
    /// the row of a particle held at its predicted motion lacks m times its acceleration, and
    /// on a mesh whose spacing is below c_p Δt the elastic force of its offset too, which
    /// asks for a threshold lower by (h/(c_p Δt))² ([`Hold::Predicted`]).
    pub acceleration: f64,
}

impl Default for RegionParams {
    fn default() -> Self {
        Self {
            speed: 1e-4,
            linger: 5,
            rings: 2,
            yield_ratio: 0.9,
            balance_tolerance: 1e-2,
            whole_every: 25,
            max_resolves: 3,
            hold: Hold::Rest,
            acceleration: 5e-3,
        }
    }
}

impl RegionParams {
    /// Every problem of the parameters, each an [`PfemError::InvalidInput`] naming its scene
    /// field (`effects.region.<name>`).
    pub fn problems(&self) -> Vec<PfemError> {
        let mut p = Vec::new();
        if !(self.speed >= 0.0 && self.speed.is_finite()) {
            p.push(invalid(
                "effects.region.speed",
                format!("must be non-negative and finite, got {}", self.speed),
            ));
        }
        if !(self.yield_ratio > 0.0 && self.yield_ratio <= 1.0) {
            p.push(invalid(
                "effects.region.yield_ratio",
                format!("must lie in (0, 1], got {}", self.yield_ratio),
            ));
        }
        if !(self.balance_tolerance > 0.0 && self.balance_tolerance.is_finite()) {
            p.push(invalid(
                "effects.region.balance_tolerance",
                format!(
                    "must be positive and finite, got {}",
                    self.balance_tolerance
                ),
            ));
        }
        if !(self.acceleration >= 0.0 && self.acceleration.is_finite()) {
            p.push(invalid(
                "effects.region.acceleration",
                format!("must be non-negative and finite, got {}", self.acceleration),
            ));
        }
        if self.whole_every == 0 {
            p.push(invalid(
                "effects.region.whole_every",
                "must be at least 1, got 0",
            ));
        }
        p
    }

    /// The first of [`Self::problems`], if any.
    pub fn validate(&self) -> Result<(), PfemError> {
        self.problems().into_iter().next().map_or(Ok(()), Err)
    }
}

/// What a region's selection reads: the state at t_n and what acts on it.
#[derive(Debug, Clone, Copy)]
pub struct RegionContext<'a> {
    /// The particles at t_n.
    pub particles: &'a Particles,
    /// The smoothing cells of the current mesh.
    pub cells: &'a SmoothingCells,
    /// The materials, indexed by `particles.material`.
    pub materials: &'a [MaterialParams],
    /// The rigid boundaries, indexed by `Contact::boundary`.
    pub boundaries: &'a [RigidBoundary],
    /// The step's parameters (Δt, θ, gravity, the yield radius floor).
    pub step: &'a StepParams,
    /// Whether gravity acts.
    pub gravity: bool,
}

/// The region's memory between steps: how long ago each particle moved and the strength
/// it was last solved with.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RegionState {
    /// Steps since each particle last moved (saturating).
    pub since_moved: Vec<u32>,
    /// The cohesion each particle had when it was last in a solved program (Pa).
    pub solved_cohesion: Vec<f64>,
    /// Dynamic steps since the last whole program.
    pub since_whole: u32,
    /// Whether the next dynamic step solves the whole program (a phase change, a change
    /// of the particles, the first dynamic step).
    pub whole_next: bool,
    /// Each particle's velocity after the last step recorded (m/s), against which
    /// [`Hold::Predicted`] measures a change; empty otherwise.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub last_velocity: Vec<[f64; 2]>,
}

impl RegionState {
    /// Whether the next step must solve the whole program: asked for, the history does not
    /// match the particles (the first step, a removal), or `whole_every` steps have passed.
    pub fn wants_whole(&self, n: usize, params: &RegionParams) -> bool {
        self.whole_next
            || self.since_moved.len() != n
            || self.solved_cohesion.len() != n
            || self.since_whole + 1 >= params.whole_every
    }

    /// Records a step taken: the particles' speeds after it (with [`Hold::Predicted`], the
    /// change of their velocities against `g_dt`, g Δt), and the cohesion of those in its
    /// program (`solved`, one flag per particle; `None` for all).
    pub fn record(
        &mut self,
        particles: &Particles,
        params: &RegionParams,
        g_dt: f64,
        solved: Option<&[bool]>,
    ) {
        let n = particles.len();
        let predicted = params.hold == Hold::Predicted;
        if self.since_moved.len() != n || self.solved_cohesion.len() != n {
            self.since_moved = vec![u32::MAX; n];
            self.solved_cohesion.clone_from(&particles.cohesion);
            self.last_velocity.clear();
        }
        let history = predicted && self.last_velocity.len() == n;
        for k in 0..n {
            let v = particles.velocity[k];
            let moved = if history {
                let w = self.last_velocity[k];
                (v[0] - w[0]).hypot(v[1] - w[1]) > params.acceleration * g_dt
            } else {
                // At rest, or no velocity to compare with yet: the speed decides.
                v[0].hypot(v[1]) > params.speed
            };
            self.since_moved[k] = if moved {
                0
            } else {
                self.since_moved[k].saturating_add(1)
            };
            if solved.is_none_or(|s| s[k]) {
                self.solved_cohesion[k] = particles.cohesion[k];
            }
        }
        if predicted {
            self.last_velocity.clone_from(&particles.velocity);
        }
        match solved {
            None => self.since_whole = 0,
            Some(_) => self.since_whole += 1,
        }
        self.whole_next = false;
    }
}

/// The particles of a step's region and the stress blocks in its program.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Whether each particle is in the region (its degrees of freedom free).
    pub active: Vec<bool>,
    /// Whether each particle's stress enters the program: its cell touches a particle of the
    /// region.
    pub stress_nodes: Vec<bool>,
    /// Why the seeds (the particles selected before the rings) were selected.
    pub seeds: SeedCounts,
}

/// How many particles each criterion of [`select`] seeds the region with (a particle may
/// meet several), summed over selections in [`RegionStats::seeds`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SeedCounts {
    /// Faster than [`RegionParams::speed`], or so within the last `linger` steps.
    pub moving: u64,
    /// Of those, the ones that meet no other criterion.
    pub moving_only: u64,
    /// Cohesion changed since the particle was last in a solved program.
    pub weakened: u64,
    /// Stress near yield.
    pub yielding: u64,
    /// Seeds of any criterion.
    pub seeds: u64,
    /// Particles in the region once the rings are added.
    pub active: u64,
    /// Particles with mass, in or out of the region.
    pub particles: u64,
}

impl SeedCounts {
    /// Adds `other`'s counts to these.
    pub fn add(&mut self, other: &SeedCounts) {
        self.moving += other.moving;
        self.moving_only += other.moving_only;
        self.weakened += other.weakened;
        self.yielding += other.yielding;
        self.seeds += other.seeds;
        self.active += other.active;
        self.particles += other.particles;
    }
}

impl Region {
    /// The particles held: every one outside the region.
    pub fn held(&self) -> Vec<bool> {
        self.active.iter().map(|&a| !a).collect()
    }

    /// Whether the region is empty: nothing to solve.
    pub fn is_empty(&self) -> bool {
        !self.active.iter().any(|&a| a)
    }

    /// Adds `woken` and `rings` rings of neighbours around them, and updates the stress
    /// blocks.
    pub fn wake(&mut self, cells: &SmoothingCells, woken: &[usize], rings: u32) {
        for &k in woken {
            self.active[k] = true;
        }
        grow(cells, &mut self.active, woken.to_vec(), rings);
        self.stress_nodes = stress_nodes(cells, &self.active);
    }

    /// The free degrees of freedom of the region and of the whole body.
    pub fn dofs(&self, particles: &Particles) -> (usize, usize) {
        let mut region = 0;
        let mut all = 0;
        for k in 0..particles.len() {
            if particles.mass[k] <= 0.0 {
                continue;
            }
            let free = particles.fixed[k].iter().filter(|&&f| !f).count();
            all += free;
            if self.active[k] {
                region += free;
            }
        }
        (region, all)
    }
}

/// Grows `active` by `rings` rings of mesh neighbours around `front`.
fn grow(cells: &SmoothingCells, active: &mut [bool], mut front: Vec<usize>, rings: u32) {
    for _ in 0..rings {
        let mut next = Vec::new();
        for &k in &front {
            for &j in cells.neighbours(k) {
                if !active[j] {
                    active[j] = true;
                    next.push(j);
                }
            }
        }
        if next.is_empty() {
            break;
        }
        front = next;
    }
}

/// The particles whose cell touches an active one (its stress enters an active row).
fn stress_nodes(cells: &SmoothingCells, active: &[bool]) -> Vec<bool> {
    (0..active.len())
        .map(|k| active[k] || cells.weighted_gradients(k).0.iter().any(|&j| active[j]))
        .collect()
}

/// Whether particle `k`'s stress is near yield: its shear radius
/// ½‖(σxx − σyy, 2τxy)‖ at least `ratio` times the Mohr-Coulomb radius c cos φ − σm sin φ
/// at its mean stress (floored at `floor`). False for a material without strength.
pub fn near_yield(
    material: &MaterialParams,
    cohesion: f64,
    s: [f64; 3],
    ratio: f64,
    floor: f64,
) -> bool {
    let Some(mc) = material.mohr_coulomb() else {
        return false;
    };
    let mean = 0.5 * (s[0] + s[1]);
    let radius = 0.5 * (s[0] - s[1]).hypot(2.0 * s[2]);
    let strength = (cohesion * mc.cos_friction() - mean * mc.sin_friction()).max(floor);
    radius >= ratio * strength
}

/// The region of the next step from the state in `ctx`: the particles that move, moved in
/// the last steps, are near yield or changed strength since their last solve, and
/// `params.rings` rings around them.
pub fn select(ctx: &RegionContext<'_>, state: &RegionState, params: &RegionParams) -> Region {
    let p = ctx.particles;
    let n = p.len();
    let mut active = vec![false; n];
    let mut seeds = Vec::new();
    let mut counts = SeedCounts::default();
    for k in 0..n {
        if p.mass[k] <= 0.0 {
            continue;
        }
        counts.particles += 1;
        let v = p.velocity[k];
        let fast = params.hold == Hold::Rest && v[0].hypot(v[1]) > params.speed;
        let moving = fast || state.since_moved.get(k).is_none_or(|&s| s < params.linger);
        let weakened = state
            .solved_cohesion
            .get(k)
            .is_none_or(|&c| c != p.cohesion[k]);
        let material = &ctx.materials[p.material[k]];
        let yielding = near_yield(
            material,
            p.cohesion[k],
            p.stress[k],
            params.yield_ratio,
            ctx.step.yield_radius_floor,
        );
        counts.moving += u64::from(moving);
        counts.moving_only += u64::from(moving && !weakened && !yielding);
        counts.weakened += u64::from(weakened);
        counts.yielding += u64::from(yielding);
        if moving || weakened || yielding {
            active[k] = true;
            seeds.push(k);
        }
    }
    counts.seeds = seeds.len() as u64;
    grow(ctx.cells, &mut active, seeds, params.rings);
    counts.active = active.iter().filter(|&&a| a).count() as u64;
    let stress_nodes = stress_nodes(ctx.cells, &active);
    Region {
        active,
        stress_nodes,
        seeds: counts,
    }
}

/// The out-of-balance force on the held particles after a step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Balance {
    /// The held particles whose residual exceeds the tolerance.
    pub unbalanced: Vec<usize>,
    /// The largest residual over the particle's weight among the held ones.
    pub worst: f64,
    /// The force each rigid boundary exerts on the held particles (N/m): the admissible
    /// contact forces that balance them.
    pub boundary_forces: Vec<[f64; 2]>,
    /// Their moment about the origin (N m/m), at the held particles' positions after the
    /// step.
    pub boundary_moments: Vec<f64>,
}

/// The admissible contact force (p, q) nearest to (`an`, `at`), the normal and tangential
/// parts of the force to be balanced: p ≥ 0, |q| ≤ μp + k (eq. 20). The set is convex; its
/// nearest point is the point itself, or on the segment p = 0, |q| ≤ k, or on one of the two
/// rays q = ±(μp + k), p ≥ 0.
fn nearest_contact_force(an: f64, at: f64, mu: f64, k: f64) -> (f64, f64) {
    if an >= 0.0 && at.abs() <= mu * an + k {
        return (an, at);
    }
    let mut best = (0.0, at.clamp(-k, k));
    let dist = |(p, q): (f64, f64)| (an - p).powi(2) + (at - q).powi(2);
    for s in [1.0, -1.0] {
        let p = ((an + s * mu * (at - s * k)) / (1.0 + mu * mu)).max(0.0);
        let c = (p, s * (mu * p + k));
        if dist(c) < dist(best) {
            best = c;
        }
    }
    best
}

/// The residual force of every held particle's equilibrium rows (eq. 19 with Δu given: zero,
/// or `motion` where it is not empty) from the stresses `stress` after a sub-step of size
/// `dt`, against `tolerance` times its weight: r = θ1 Bᵀσ_{n+1} + (1 − θ1) Bᵀσ_n − m g
/// − m v_n/(θ2 Δt) + m Δu/(θ2 Δt²) − (n p + t q), the contact force of `contacts` (those the
/// particle touches) the admissible one nearest to balancing it. Fixed directions carry
/// reactions and are not counted.
pub fn out_of_balance(
    ctx: &RegionContext<'_>,
    held: &[bool],
    motion: &[[f64; 2]],
    stress: &[[f64; 3]],
    contacts: &[Contact],
    dt: f64,
    tolerance: f64,
) -> Balance {
    let p = ctx.particles;
    let n = p.len();
    let (th1, th2) = (ctx.step.theta1, ctx.step.theta2);
    let g = if ctx.gravity {
        ctx.step.gravity
    } else {
        [0.0; 2]
    };
    let weight_g = ctx.step.gravity[0].hypot(ctx.step.gravity[1]);
    // Stresses only on cells that carry them, as in the program.
    let areas = ctx.cells.areas();
    let carried = |s: &[[f64; 3]]| -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let rho = ctx.materials[p.material[k]].density();
                if carries_stress(areas[k], p.mass[k], rho) {
                    s[k]
                } else {
                    [0.0; 3]
                }
            })
            .collect()
    };
    let f_new = ctx.cells.internal_force(&carried(stress));
    let f_old = (th1 < 1.0).then(|| ctx.cells.internal_force(&carried(&p.stress)));
    let mut by_particle: Vec<Vec<&Contact>> = vec![Vec::new(); n];
    for c in contacts {
        if held[c.particle] && c.touches(p.spacing[c.particle]) {
            by_particle[c.particle].push(c);
        }
    }
    let mut balance = Balance {
        boundary_forces: vec![[0.0; 2]; ctx.boundaries.len()],
        boundary_moments: vec![0.0; ctx.boundaries.len()],
        ..Balance::default()
    };
    for k in 0..n {
        if !held[k] || p.mass[k] <= 0.0 {
            continue;
        }
        let m = p.mass[k];
        let mut r = [0.0; 2];
        for d in 0..2 {
            let old = f_old.as_ref().map_or(0.0, |f| (1.0 - th1) * f[2 * k + d]);
            r[d] = th1 * f_new[2 * k + d] + old - m * g[d] - m * p.velocity[k][d] / (th2 * dt);
            if let Some(u) = motion.get(k) {
                // The held motion's inertia: θ1 R = m Δu/(θ2 Δt²).
                r[d] += m * u[d] / (th2 * dt * dt);
            }
        }
        // The contacts take what they can: r = a − (n p + t q), (p, q) admissible, where the
        // row reads Bᵀσ + R − (n p + t q) = f̂ with R the held motion's (0 at rest).
        for c in &by_particle[k] {
            let law = ctx.boundaries[c.boundary].law();
            let t = c.tangent();
            let an = c.normal[0] * r[0] + c.normal[1] * r[1];
            let at = t[0] * r[0] + t[1] * r[1];
            let (pn, qt) = nearest_contact_force(an, at, c.friction, law.cohesion() * c.length);
            let force = [0, 1].map(|d| c.normal[d] * pn + t[d] * qt);
            let x = [0, 1].map(|d| p.position[k][d] + motion.get(k).map_or(0.0, |u| u[d]));
            for d in 0..2 {
                r[d] -= force[d];
                balance.boundary_forces[c.boundary][d] += force[d];
            }
            balance.boundary_moments[c.boundary] += x[0] * force[1] - x[1] * force[0];
        }
        for d in 0..2 {
            if p.fixed[k][d] {
                r[d] = 0.0;
            }
        }
        let ratio = r[0].hypot(r[1]) / (m * weight_g).max(f64::MIN_POSITIVE);
        balance.worst = balance.worst.max(ratio);
        if ratio > tolerance {
            balance.unbalanced.push(k);
        }
    }
    balance
}

/// The counters of the active region over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RegionStats {
    /// Dynamic sub-steps solved with a region (re-solves not counted again).
    pub region_steps: u64,
    /// Dynamic sub-steps solved whole: every `whole_every` steps, at phase changes, and where
    /// the region's re-solves did not balance the held particles.
    pub whole_steps: u64,
    /// Of those, the ones the re-solves gave up on.
    pub fallbacks: u64,
    /// Region sub-steps with an empty region: nothing solved, the check alone.
    pub still_steps: u64,
    /// Re-solves of a sub-step with a grown region.
    pub resolves: u64,
    /// Held particles woken because they were out of balance after a region's solve
    /// (counted once per solve that found them).
    #[cfg_attr(feature = "serde", serde(default))]
    pub balance_wakes: u64,
    /// Particles woken because their stress, kept out of the program and strained by the
    /// held motion, came near the yield cone ([`Hold::Predicted`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub yield_wakes: u64,
    /// Held particles woken before a solve because they close on, or slide along, a
    /// boundary ([`Hold::Predicted`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub contact_wakes: u64,
    /// The sum over region sub-steps of the region's free degrees of freedom.
    pub region_dofs: u64,
    /// The sum over region sub-steps of the body's free degrees of freedom.
    pub region_total_dofs: u64,
    /// The sum over whole sub-steps of the body's free degrees of freedom.
    pub whole_dofs: u64,
    /// Wall time of region sub-steps: assembly, solves and checks, re-solves included (s).
    pub region_time: f64,
    /// Wall time of whole sub-steps: assembly and solves (s).
    pub whole_time: f64,
    /// Held particles the region would have held that were out of balance at the start
    /// of a whole sub-step (residual above the tolerance from the state reached).
    pub unbalanced_at_checks: u64,
    /// The largest residual over weight met at those checks.
    pub worst_at_checks: f64,
    /// Regions selected (one per dynamic sub-step, whole ones included: a whole sub-step
    /// selects the region it checks).
    pub selections: u64,
    /// The seeds of every selection by criterion, summed: which criterion fills the region.
    pub seeds: SeedCounts,
}

impl RegionStats {
    /// The mean fraction of the body's free degrees of freedom that the dynamic sub-steps
    /// solved (whole sub-steps count as 1).
    pub fn mean_active_fraction(&self) -> Option<f64> {
        let steps = self.region_steps + self.whole_steps;
        if steps == 0 {
            return None;
        }
        let region = if self.region_total_dofs > 0 {
            self.region_dofs as f64 / self.region_total_dofs as f64 * self.region_steps as f64
        } else {
            0.0
        };
        Some((region + self.whole_steps as f64) / steps as f64)
    }

    /// An estimate of the wall time the region sub-steps would have taken whole: the mean
    /// time of a whole sub-step, scaled by the degrees of freedom (s). `None` before any
    /// whole sub-step.
    pub fn whole_estimate(&self) -> Option<f64> {
        if self.whole_steps == 0 || self.whole_dofs == 0 {
            return None;
        }
        let per_dof = self.whole_time / self.whole_dofs as f64;
        Some(per_dof * self.region_total_dofs as f64)
    }

    /// The estimate of the time saved: [`Self::whole_estimate`] less the region sub-steps'
    /// time (s).
    pub fn time_saved(&self) -> Option<f64> {
        self.whole_estimate().map(|w| w - self.region_time)
    }
}

/// What the region did in one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RegionReport {
    /// The region's free degrees of freedom in the step's last sub-step (all of them in a
    /// whole sub-step).
    pub dofs: usize,
    /// The body's free degrees of freedom.
    pub total_dofs: usize,
    /// The yield cones of the last program solved (0 if none was).
    pub cones: usize,
    /// Re-solves with a grown region in this step.
    pub resolves: u32,
    /// Whether the last sub-step solved the whole program.
    pub whole: bool,
}

#[cfg(test)]
mod tests {
    use super::nearest_contact_force;

    #[test]
    fn the_nearest_contact_force_lies_in_the_friction_cone() {
        // Inside: the force itself.
        assert_eq!(nearest_contact_force(2.0, 1.0, 1.0, 0.0), (2.0, 1.0));
        // Pulling away: no normal force, no friction without cohesion.
        assert_eq!(nearest_contact_force(-1.0, 0.5, 1.0, 0.0), (0.0, 0.0));
        // Too much shear: onto the ray q = μp; (1, 3) with μ = 1 projects to (2, 2).
        let (p, q) = nearest_contact_force(1.0, 3.0, 1.0, 0.0);
        assert!(
            (p - 2.0).abs() < 1e-12 && (q - 2.0).abs() < 1e-12,
            "{p} {q}"
        );
        // Cohesion bounds the shear at p = 0.
        assert_eq!(nearest_contact_force(-1.0, 0.5, 1.0, 1.0), (0.0, 0.5));
        let (p, q) = nearest_contact_force(-1.0, -3.0, 0.0, 1.0);
        assert_eq!((p, q), (0.0, -1.0));
    }
}
