//! One N-FEM time step as a second-order cone program (paper eq. 19 and appendix eq. A5;
//! DESIGN.md §2).
//!
//! The program, in SI before scaling (θ1 = θ2 = 1 shown; [`StepParams`] has the general
//! θ-method of eqs. 2-4):
//!
//! ```text
//! minimise    ½ Σ_k A_k (σ_k − σ_n,k)ᵀ C_k (σ_k − σ_n,k) + ½ Δt² Σ_k |R_k|² / m_k + Σ_I g0_I p_I
//! subject to  Bᵀσ + R − Σ_I (n_I p_I + t_I q_I) = f̂                 (2 rows per node; multiplier −Δu)
//!             ‖(σxx − σyy, 2τxy)‖ ≤ 2c_k cos φ − (σxx + σyy) sin φ    (Mohr-Coulomb, per node)
//!             p_I ≥ 0,  |q_I| ≤ μ_I p_I + c_I ℓ_I                       (contact I, eq. 20)
//! ```
//!
//! with f̂ = m g + m v_n/Δt. Optimality gives back the physics: R = MΔu/Δt² (momentum),
//! C Δσ = B̄ Δu inside the cone (elasticity), the projection onto the cone outside it
//! (associated plasticity), g0 + nᵀΔu ≥ 0 with p · gap = 0 (eq. 18), Coulomb friction.
//!
//! Sign of the displacement: the equilibrium rows are written `Bᵀσ + R − … = f̂` in Clarabel's
//! form `Ax + s = b`, s = 0, whose KKT condition is `Px + c + Aᵀz = 0`. Stationarity in R gives
//! Δt² R/m + z = 0, so **Δu = −z** (a test releases a block under gravity and checks it falls).
//!
//! Friction without dilatancy. With the friction rows above, optimality gives the gap after
//! the step as g0 + nᵀΔu = z_p + μ|tᵀΔu|, z_p ≥ 0 the multiplier of p ≥ 0: associated Coulomb
//! friction opens a sliding contact by μ times its slip in every step, so that a sliding block
//! lifts off its plane (by 6 cm at the end of the paper's 45° case with c = 1 kPa, where the
//! lift-off also loses the cohesion). talus removes this in the manner of Krabbenhoft et al.
//! (2012, *Granular contact dynamics using mathematical programming methods*): the gap term
//! of the objective is written with g0 + μ ŝ, ŝ an estimate of the slip, so that the gap after
//! the step is z_p + μ(|tᵀΔu| − ŝ); the simulation re-solves with ŝ set to the slip found until
//! the two agree ([`crate::simulation`]). At the fixed point the gap after the step is z_p ≥ 0
//! with p · gap = 0: Coulomb friction with no dilation.
//!
//! Non-associated flow (ψ < φ). By default the cones of such a material are the Davis reduced
//! strength, associated on φ*. With mean-stress estimates ([`StepInput::mean_stress`]) they
//! are instead cones of friction angle ψ through the true yield surface at the estimated mean
//! stress σ̂m (Krabbenhøft, Karim, Lyamin & Sloan 2012; for ψ = 0 the cylinder
//! ‖(σxx − σyy, 2τxy)‖ ≤ 2c cos φ − 2σ̂m sin φ), each with the tension cut-off
//! σxx + σyy ≤ 2c cot φ: the flow is that of the plastic potential of dilation ψ, and a
//! cohesionless material dissipates energy when it flows, which on the associated cone it
//! does not. [`crate::Simulation`] takes σ̂m from σ_n, and iterates it to the solved mean
//! stress or not ([`crate::NonAssociated`]).
//!
//! Only the effects a scene switches on enter: no inertial variables when quasi-static, no
//! yield cones without plasticity, no contact variables without contact.

use std::time::Instant;

use talus_conic::{
    ConBlock, ProblemBuilder, ProblemCounts, Settings, Solution, SolveStatus, Start, StartUse,
    VarBlock, solve_from,
};
use talus_material::MaterialParams;
use talus_smoothing::SmoothingCells;

mod contact;
mod elastic;
mod equilibrium;
mod inertia;
mod plasticity;

use crate::boundary::{Contact, RigidBoundary};
use crate::effects::{Effects, Inertia};
use crate::error::{PfemError, invalid};
use crate::particles::Particles;
use crate::scaling::Scaling;

/// The parameters of one step.
#[derive(Debug, Clone)]
pub struct StepParams {
    /// The time step Δt (s).
    pub dt: f64,
    /// θ1 of the θ-method for the stresses (paper eq. 2), in (0, 1]. Default 1.
    pub theta1: f64,
    /// θ2 of the θ-method for the velocities (paper eq. 2), in (0, 1]. Default 1; ½ is the
    /// trapezoidal rule.
    pub theta2: f64,
    /// Gravity g (m/s²), used when the gravity effect is on.
    pub gravity: [f64; 2],
    /// The internal scaling of the program.
    pub scaling: Scaling,
    /// The cone solver's settings.
    pub solver: Settings,
    /// The smallest radius R (Pa) of a fixed-pressure cone ([`StepInput::mean_stress`]): a
    /// cone narrower than this at its estimated mean stress is widened to it, ≥ 0. The
    /// cylinder of a cohesionless particle at σ̂m = 0 (debris in flight, or at a free
    /// surface) has R = 0 and no interior, and the interior-point solver takes about twice
    /// its iterations on programs with such cones. The floor lets such a particle carry a
    /// shear stress up to R at zero mean stress, a cohesion of about R / cos φ. A scene's
    /// default is 10⁻⁶ ρ g H (`[solver] yield_radius_floor`); 0 writes the cones as they are.
    pub yield_radius_floor: f64,
}

impl StepParams {
    /// Checks Δt and the θs.
    pub fn validate(&self) -> Result<(), PfemError> {
        if !(self.dt > 0.0 && self.dt.is_finite()) {
            return Err(invalid(
                "time.dt",
                format!("must be positive and finite, got {}", self.dt),
            ));
        }
        for (name, t) in [("time.theta1", self.theta1), ("time.theta2", self.theta2)] {
            if !(t > 0.0 && t <= 1.0) {
                return Err(invalid(name, format!("must lie in (0, 1], got {t}")));
            }
        }
        if !(self.gravity[0].is_finite() && self.gravity[1].is_finite()) {
            return Err(invalid("gravity", "must be finite"));
        }
        if !(self.yield_radius_floor >= 0.0 && self.yield_radius_floor.is_finite()) {
            return Err(invalid(
                "solver.yield_radius_floor",
                format!(
                    "must be non-negative and finite, got {}",
                    self.yield_radius_floor
                ),
            ));
        }
        Ok(())
    }
}

/// Everything a step reads.
#[derive(Debug, Clone, Copy)]
pub struct StepInput<'a> {
    /// The particles at t_n.
    pub particles: &'a Particles,
    /// The smoothing cells of the current mesh, at the particles' current positions.
    pub cells: &'a SmoothingCells,
    /// The potential contacts (ignored unless the contact effect is on). Each contact's
    /// particle must have at least one equilibrium row (not fixed in both directions, and in
    /// a triangle if the step is quasi-static): a contact force on a particle that cannot
    /// move is unbounded. [`crate::Simulation`] drops such contacts.
    pub contacts: &'a [Contact],
    /// The materials, indexed by `particles.material`.
    pub materials: &'a [MaterialParams],
    /// The rigid boundaries, indexed by `Contact::boundary`.
    pub boundaries: &'a [RigidBoundary],
    /// The effects switched on.
    pub effects: &'a Effects,
    /// Δt, θ, gravity, scaling and solver settings.
    pub params: &'a StepParams,
    /// Particles held (no equilibrium rows; Δu = 0 unless [`Self::held_motion`] gives it), one
    /// flag per particle, or empty
    /// for none. [`crate::Simulation`] holds the parts of the mesh that nothing supports in a
    /// quasi-static step, which it cannot carry, and in a dynamic step with an active region
    /// ([`crate::region`]) every particle outside the region.
    pub held: &'a [bool],
    /// The displacement Δu over the step of each held particle (m), one per particle, or
    /// empty for Δu = 0. A held particle with a prescribed Δu has no equilibrium rows; its
    /// motion strains the cells it reaches, as a prescribed displacement does: the program
    /// gains the work −Δuᵀ A_k B̄_kᵀ σ_k of the stresses it touches (eq. A5), and a particle
    /// that keeps σ_n outside the program ([`Self::stress_nodes`]) takes the elastic
    /// stress σ_n + D ε̄_k(Δu), with Δu that of every particle its cell reaches: a kept
    /// stress is meant for a cell that touches only held particles, as the active region's
    /// stress nodes leave it (a kept cell touching a free row enters that row with σ_n and
    /// returns the strained stress). The active region's `hold = "predicted"` prescribes
    /// Δu = v_n Δt, 0 for particles no faster than its `speed` ([`crate::region`]).
    pub held_motion: &'a [[f64; 2]],
    /// The particles whose stress blocks enter the program, one flag per particle, or empty
    /// for all. A particle that carries stress but is not listed keeps its stress σ_n: it
    /// has no variables, and its internal force A_k B̄_kᵀ σ_n,k goes to the right-hand side of
    /// the rows it reaches. [`crate::region`] lists the particles whose cell touches a
    /// degree of freedom that is not held.
    pub stress_nodes: &'a [bool],
    /// How the cones of non-associated materials (ψ < φ) are written. `None`: the Davis
    /// reduced strength, associated on φ*. `Some(σ̂m)`, one mean stress per particle (Pa,
    /// tension positive): the fixed-pressure cones of
    /// [`talus_material::fixed_pressure_cone_rows`] at σ̂m with a tension cut-off, flowing by
    /// the potential of dilation ψ; the caller iterates σ̂m to the solved mean stress.
    pub mean_stress: Option<&'a [f64]>,
    /// Where the solver starts ([`talus_conic::solve_from`]): the solution of the last
    /// program solved, which the structured backend takes when the new program has its
    /// sizes. `None` for the cold start.
    pub start: Option<&'a Start>,
}

/// What a solved step gives back, in SI.
#[derive(Debug, Clone)]
pub struct StepResult {
    /// The solver's status; the caller must check it before using the rest.
    pub status: SolveStatus,
    /// The displacement increment Δu of every particle (m).
    pub delta_u: Vec<[f64; 2]>,
    /// The stress σ_{n+1} of every particle (Pa); zero for particles in no triangle or on a
    /// degenerate cell (below 10⁻⁶ of its nominal area m/ρ).
    pub stress: Vec<[f64; 3]>,
    /// Per contact: the normal force p_I and the tangential force q_I on the body (N/m).
    pub contact_forces: Vec<[f64; 2]>,
    /// Per rigid boundary: the total force Σ (n_I p_I + t_I q_I) it exerts on the body (N/m).
    /// The force on the boundary is the opposite.
    pub boundary_forces: Vec<[f64; 2]>,
    /// Per rigid boundary: the moment about the origin Σ (x_I × (n_I p_I + t_I q_I)) of the
    /// forces it exerts on the body (N m/m, counter-clockwise positive), x_I the contact
    /// particle's position at the end of the step. With the force, it gives the line of
    /// action of the resultant (a retaining wall's point of application).
    pub boundary_moments: Vec<f64>,
    /// Interior-point iterations.
    pub iterations: u32,
    /// The solved program's point, the start of the next solve (`None` unless solved by the
    /// structured backend with its warm start on).
    pub start: Option<Start>,
    /// How the solve of this program started.
    pub solver_start: StartUse,
    /// Whether the structured solver backend fell back to Clarabel for this program.
    pub solver_fallback: bool,
    /// Wall time spent assembling the program (s).
    pub assembly_time: f64,
    /// Wall time spent in the solver, set-up and factorisations included (s).
    pub solve_time: f64,
    /// The sizes of the assembled program.
    pub counts: ProblemCounts,
}

/// The blocks of an assembled step program.
#[derive(Debug, Clone)]
pub struct StepLayout {
    /// σ' of the particles with a cell, three per cell.
    pub stress: Option<VarBlock>,
    /// R' of each equilibrium row (dynamic steps only).
    pub inertia: Option<VarBlock>,
    /// p' of each contact.
    pub normal: Option<VarBlock>,
    /// q' of each contact that has a tangential force (all but frictionless ones).
    pub shear: Option<VarBlock>,
    /// The equilibrium rows, one per free degree of freedom.
    pub equilibrium: ConBlock,
    /// p ≥ 0 of each contact.
    pub contact_normal: Option<ConBlock>,
    /// The two friction rows of each frictional contact.
    pub friction: Option<ConBlock>,
    /// One SOC(3) per plastic cell.
    pub yield_cones: Option<ConBlock>,
    /// σxx + σyy ≤ 2c cot φ of each fixed-pressure cone (non-associated materials under
    /// [`StepInput::mean_stress`], φ > 0).
    pub tension_cutoffs: Option<ConBlock>,
    /// The stress variable index (in cells) of each particle, `usize::MAX` for none.
    pub cell_of: Vec<usize>,
    /// Whether each particle carries stress but keeps σ_n outside the program
    /// ([`StepInput::stress_nodes`]).
    pub frozen: Vec<bool>,
    /// The equilibrium row of each degree of freedom, `usize::MAX` for none.
    pub row_of: Vec<usize>,
    /// The shear variable of each contact, `usize::MAX` for none.
    pub shear_of: Vec<usize>,
}

const NONE: usize = usize::MAX;

/// A particle's cell counts as degenerate, and the particle as carrying no stress, when its
/// area is below this fraction of the particle's nominal area m/ρ.
///
/// The stress σ_k of a particle enters the program only through its cell area A_k (the
/// energy ½ A_k Δσᵀ C Δσ and the internal force A_k B̄_kᵀ σ_k). Where the particles that
/// span a cell lie almost on top of each other (debris in flight meets no mesh until it is
/// meshed again, and two grains may land on the same spot), A_k is next to nothing and σ_k is
/// not determined: the interior-point method leaves it deep inside its cone, along the axis,
/// and the next step releases the energy it holds as a kick (docs/formulation.md, "Debris at
/// rest"). Below 10⁻⁶ of the nominal area (the grains within a thousandth of a spacing) the
/// particle is treated as in no triangle: it moves with its inertia and carries no stress.
const DEGENERATE_CELL: f64 = 1e-6;

/// Whether a particle of `mass` (kg/m) and material `density` (kg/m³) with cell `area`
/// (m²/m) carries stress in a step: its cell is not degenerate ([`DEGENERATE_CELL`]).
pub(crate) fn carries_stress(area: f64, mass: f64, density: f64) -> bool {
    area > DEGENERATE_CELL * mass / density
}

/// What phase 1 of the assembly found: which particles carry stress and which degrees of
/// freedom carry a row, the contacts that enter, and the counts of each block. Every block
/// of the program reads it.
struct Plan<'a> {
    input: &'a StepInput<'a>,
    n: usize,
    dynamic: bool,
    /// The cell (stress block) of each particle, or [`NONE`].
    cell_of: Vec<usize>,
    n_cells: usize,
    /// Whether each particle carries stress but keeps σ_n, outside the program
    /// ([`StepInput::stress_nodes`]).
    frozen: Vec<bool>,
    /// The equilibrium row of each degree of freedom, or [`NONE`].
    row_of: Vec<usize>,
    n_rows: usize,
    /// The contacts that enter (none without the contact effect).
    contacts: &'a [Contact],
    /// The shear variable of each contact, or [`NONE`].
    shear_of: Vec<usize>,
    n_shear: usize,
    n_plastic: usize,
    n_cut: usize,
    /// The reference stress, length and force of the scaling.
    s_ref: f64,
    l_ref: f64,
    f_ref: f64,
}

impl<'a> Plan<'a> {
    /// Phase 1: which particles carry stress, which degrees of freedom carry a row.
    fn new(input: &'a StepInput<'a>) -> Result<Self, PfemError> {
        let StepInput {
            particles,
            cells,
            contacts,
            materials,
            boundaries,
            effects,
            params,
            held,
            stress_nodes,
            ..
        } = *input;
        let n = particles.len();
        let dynamic = effects.inertia == Inertia::Dynamic;
        let areas = cells.areas();
        let mut cell_of = vec![NONE; n];
        let mut frozen = vec![false; n];
        let mut n_cells = 0;
        for k in 0..n {
            let density = materials[particles.material[k]].density();
            if carries_stress(areas[k], particles.mass[k], density) {
                if stress_nodes.get(k).copied().unwrap_or(true) {
                    cell_of[k] = n_cells;
                    n_cells += 1;
                } else {
                    frozen[k] = true;
                }
            }
        }
        let mut row_of = vec![NONE; 2 * n];
        let mut n_rows = 0;
        for k in 0..n {
            // Quasi-static steps hold particles that carry no stress (in no triangle, or on
            // a degenerate cell); every step holds those asked to be.
            let is_held = held.get(k).copied().unwrap_or(false);
            let stressed = cell_of[k] != NONE || frozen[k];
            let active = particles.mass[k] > 0.0 && (dynamic || stressed) && !is_held;
            for d in 0..2 {
                if active && !particles.fixed[k][d] {
                    row_of[2 * k + d] = n_rows;
                    n_rows += 1;
                }
            }
        }
        if n_rows == 0 {
            return Err(invalid(
                "particles",
                "no particle has a free degree of freedom: there is nothing to solve",
            ));
        }
        let contacts: &[Contact] = if effects.contact { contacts } else { &[] };
        let mut shear_of = vec![NONE; contacts.len()];
        let mut n_shear = 0;
        for (i, c) in contacts.iter().enumerate() {
            let law = boundaries[c.boundary].law();
            // |q| ≤ μp + cℓ bounds q (p = 0 unless the contact closes); frictionless contacts
            // without cohesion have no tangential force at all.
            if c.friction > 0.0 || law.cohesion() > 0.0 {
                shear_of[i] = n_shear;
                n_shear += 1;
            }
        }
        let mut plan = Plan {
            input,
            n,
            dynamic,
            cell_of,
            n_cells,
            frozen,
            row_of,
            n_rows,
            contacts,
            shear_of,
            n_shear,
            n_plastic: 0,
            n_cut: 0,
            s_ref: params.scaling.stress(),
            l_ref: params.scaling.length(),
            f_ref: params.scaling.force(),
        };
        plan.n_plastic = (0..n)
            .filter(|&k| plan.cell_of[k] != NONE && plan.plastic(k))
            .count();
        plan.n_cut = (0..n)
            .filter(|&k| plan.cell_of[k] != NONE && plan.plastic(k) && plan.cut_off(k))
            .count();
        Ok(plan)
    }

    /// The material of particle `k`.
    fn material(&self, k: usize) -> &MaterialParams {
        &self.input.materials[self.input.particles.material[k]]
    }
}

/// The input's own consistency: one mean stress and one hold flag per particle (if any),
/// cells for the particles.
fn check_input(input: &StepInput<'_>) -> Result<(), PfemError> {
    let n = input.particles.len();
    input.params.validate()?;
    if let Some(m) = input.mean_stress
        && m.len() != n
    {
        return Err(invalid(
            "mean_stress",
            format!("one mean stress per particle: {} for {n}", m.len()),
        ));
    }
    if !input.held.is_empty() && input.held.len() != n {
        return Err(invalid(
            "held",
            format!("one flag per particle: {} for {n}", input.held.len()),
        ));
    }
    if !input.held_motion.is_empty() && input.held_motion.len() != n {
        return Err(invalid(
            "held_motion",
            format!(
                "one displacement per particle: {} for {n}",
                input.held_motion.len()
            ),
        ));
    }
    if input.held_motion.iter().flatten().any(|v| !v.is_finite()) {
        return Err(invalid("held_motion", "a displacement is not finite"));
    }
    if !input.stress_nodes.is_empty() && input.stress_nodes.len() != n {
        return Err(invalid(
            "stress_nodes",
            format!(
                "one flag per particle: {} for {n}",
                input.stress_nodes.len()
            ),
        ));
    }
    if input.cells.n_nodes() != n {
        return Err(invalid(
            "cells",
            format!("{} nodes for {n} particles", input.cells.n_nodes()),
        ));
    }
    Ok(())
}

/// Assembles the step's cone program (scaled; see [`crate::scaling`]) from the blocks the
/// scene's effects switch on, one file each under `step/`: the stresses and their
/// complementary energy (`elastic`), the equilibrium rows (`equilibrium`), the inertial forces
/// of a dynamic step (`inertia`), the contacts (`contact`) and the yield cones
/// (`plasticity`).
pub fn assemble(input: &StepInput<'_>) -> Result<(talus_conic::Problem, StepLayout), PfemError> {
    check_input(input)?;
    let plan = Plan::new(input)?;
    let mut b = ProblemBuilder::with_capacity(
        input.cells.internal_force_nnz()
            + plan.n_rows
            + 2 * plan.contacts.len()
            + 9 * plan.n_plastic
            + 2 * plan.n_cut,
        9 * plan.n_cells + plan.n_rows,
    );
    // Each block declares its variables, then its rows and cones.
    let stress = elastic::declare(&mut b, &plan)?;
    let inertia = inertia::declare(&mut b, &plan)?;
    let (normal, shear) = contact::declare_variables(&mut b, &plan)?;
    let equilibrium = equilibrium::declare(&mut b, &plan)?;
    let (contact_normal, friction) = contact::declare_rows(&mut b, &plan)?;
    let (yield_cones, tension_cutoffs) = plasticity::declare(&mut b, &plan)?;
    let layout = StepLayout {
        stress,
        inertia,
        normal,
        shear,
        equilibrium,
        contact_normal,
        friction,
        yield_cones,
        tension_cutoffs,
        cell_of: Vec::new(),
        frozen: Vec::new(),
        row_of: Vec::new(),
        shear_of: Vec::new(),
    };
    elastic::assemble(&mut b, &plan, &layout)?;
    equilibrium::assemble(&mut b, &plan, &layout)?;
    equilibrium::assemble_held_motion(&mut b, &plan, &layout)?;
    inertia::assemble(&mut b, &plan, &layout)?;
    contact::assemble(&mut b, &plan, &layout)?;
    plasticity::assemble(&mut b, &plan, &layout)?;
    let problem = b.build()?;
    Ok((
        problem,
        StepLayout {
            cell_of: plan.cell_of,
            frozen: plan.frozen,
            row_of: plan.row_of,
            shear_of: plan.shear_of,
            ..layout
        },
    ))
}

/// Assembles and solves one step. The result carries the solver's status, which the caller
/// must check: this function does not judge convergence.
pub fn solve_step(input: &StepInput<'_>) -> Result<StepResult, PfemError> {
    let start = Instant::now();
    let (problem, layout) = assemble(input)?;
    let assembly_time = start.elapsed().as_secs_f64();
    let counts = problem.counts();
    let solution = solve_from(&problem, &input.params.solver, input.start)?;
    let mut result = extract(input, &layout, &solution);
    result.assembly_time = assembly_time;
    result.counts = counts;
    Ok(result)
}

/// Whether a solve with `settings` starts from the last one's point: the structured backend
/// with its warm start on. Other solves keep no start.
fn uses_start(settings: &Settings) -> bool {
    settings.backend == talus_conic::Backend::Structured && settings.warm_start
}

/// The physical contact force per unit of the program's p and q: θ1 in a dynamic step, whose
/// rows are eq. 3 divided by θ1; 1 in a quasi-static one.
fn contact_force_factor(input: &StepInput<'_>) -> f64 {
    if input.effects.inertia == Inertia::Dynamic {
        input.params.theta1
    } else {
        1.0
    }
}

/// Node `k`'s stress `s` strained elastically by the displacements `u` (interleaved, one
/// pair per node): s + D ε̄_k(u) (eqs. 6 and 13).
pub(crate) fn strained_elastically(
    material: &MaterialParams,
    cells: &SmoothingCells,
    k: usize,
    u: &[f64],
    mut s: [f64; 3],
) -> [f64; 3] {
    let e = cells.strain(k, u);
    let d = material.elastic().stiffness();
    for r in 0..3 {
        s[r] += (0..3).map(|q| d[r][q] * e[q]).sum::<f64>();
    }
    s
}

/// The prescribed displacement of particle `k` in direction `d` ([`StepInput::held_motion`]):
/// `Some` for a held particle with a motion given, free in that direction.
pub(crate) fn prescribed_motion(input: &StepInput<'_>, k: usize, d: usize) -> Option<f64> {
    let held = input.held.get(k).copied().unwrap_or(false);
    (held && !input.particles.fixed[k][d])
        .then(|| input.held_motion.get(k).map(|m| m[d]))
        .flatten()
}

/// Maps a solution back to SI quantities on the particles.
fn extract(input: &StepInput<'_>, layout: &StepLayout, solution: &Solution) -> StepResult {
    let n = input.particles.len();
    let scaling = input.params.scaling;
    let contacts: &[Contact] = if input.effects.contact {
        input.contacts
    } else {
        &[]
    };
    let z = solution.dual(layout.equilibrium);
    let mut delta_u = vec![[0.0; 2]; n];
    for k in 0..n {
        for d in 0..2 {
            let row = layout.row_of[2 * k + d];
            if row != NONE {
                delta_u[k][d] = -z[row] * scaling.length();
            } else if let Some(m) = prescribed_motion(input, k, d) {
                delta_u[k][d] = m;
            }
        }
    }
    // Particles outside the program keep σ_n, strained elastically by a prescribed motion.
    let mut stress: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            if layout.frozen[k] {
                input.particles.stress[k]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    if !input.held_motion.is_empty() {
        let u: Vec<f64> = delta_u.iter().flatten().copied().collect();
        for k in (0..n).filter(|&k| layout.frozen[k]) {
            let material = &input.materials[input.particles.material[k]];
            stress[k] = strained_elastically(material, input.cells, k, &u, stress[k]);
        }
    }
    if let Some(sv) = layout.stress {
        let x = solution.primal(sv);
        for k in 0..n {
            let c = layout.cell_of[k];
            if c != NONE {
                for r in 0..3 {
                    stress[k][r] = x[3 * c + r] * scaling.stress();
                }
            }
        }
    }
    let mut contact_forces = vec![[0.0; 2]; contacts.len()];
    let mut boundary_forces = vec![[0.0; 2]; input.boundaries.len()];
    let mut boundary_moments = vec![0.0; input.boundaries.len()];
    if let Some(pv) = layout.normal {
        let p = solution.primal(pv);
        let q = layout.shear.map(|qv| solution.primal(qv));
        let unit = scaling.force() * contact_force_factor(input);
        for (i, c) in contacts.iter().enumerate() {
            let pi = p[i] * unit;
            let qi = match (q, layout.shear_of[i]) {
                (Some(q), s) if s != NONE => q[s] * unit,
                _ => 0.0,
            };
            contact_forces[i] = [pi, qi];
            let t = c.tangent();
            let f = [0, 1].map(|d| c.normal[d] * pi + t[d] * qi);
            let x =
                [0, 1].map(|d| input.particles.position[c.particle][d] + delta_u[c.particle][d]);
            for d in 0..2 {
                boundary_forces[c.boundary][d] += f[d];
            }
            boundary_moments[c.boundary] += x[0] * f[1] - x[1] * f[0];
        }
    }
    StepResult {
        status: solution.status,
        delta_u,
        stress,
        contact_forces,
        boundary_forces,
        boundary_moments,
        iterations: solution.iterations,
        start: uses_start(&input.params.solver)
            .then(|| Start::of(solution))
            .flatten(),
        solver_start: solution.start,
        solver_fallback: solution.fallback,
        assembly_time: 0.0,
        solve_time: solution.setup_time + solution.solve_time,
        counts: ProblemCounts::default(),
    }
}
