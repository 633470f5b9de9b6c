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
    ConBlock, ProblemBuilder, ProblemCounts, Settings, Solution, SolveStatus, VarBlock, solve,
};
use talus_material::{
    MaterialParams, apex_mean_stress, fixed_pressure_cone_rows, mohr_coulomb_cone_rows,
};
use talus_smoothing::SmoothingCells;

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
    /// Particles held in place in a quasi-static step (no equilibrium rows, Δu = 0), one flag
    /// per particle, or empty for none. [`crate::Simulation`] holds the parts of the mesh that
    /// nothing supports, which a quasi-static step cannot carry.
    pub held: &'a [bool],
    /// How the cones of non-associated materials (ψ < φ) are written. `None`: the Davis
    /// reduced strength, associated on φ*. `Some(σ̂m)`, one mean stress per particle (Pa,
    /// tension positive): the fixed-pressure cones of
    /// [`talus_material::fixed_pressure_cone_rows`] at σ̂m with a tension cut-off, flowing by
    /// the potential of dilation ψ; the caller iterates σ̂m to the solved mean stress.
    pub mean_stress: Option<&'a [f64]>,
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
    /// Interior-point iterations.
    pub iterations: u32,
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
/// not determined: the interior-point method leaves it deep inside its cone, along the axis.
/// A thin column that fell over met a cell of 3.4·10⁻²⁰ m² with a particle of nominal area
/// 0.026 m², whose stress came out at −2.1 MPa isotropic (the column's weight makes 40 kPa);
/// on the cell of normal size it had after the step that stress held 9.4 kJ/m of elastic
/// energy, a quarter of all the energy the fall dissipated, released as a kick. Below 10⁻⁶
/// of the nominal area (the grains within a thousandth of a spacing) the particle is treated
/// as in no triangle: it moves with its inertia and carries no stress.
const DEGENERATE_CELL: f64 = 1e-6;

/// Whether a particle of `mass` (kg/m) and material `density` (kg/m³) with cell `area`
/// (m²/m) carries stress in a step: its cell is not degenerate ([`DEGENERATE_CELL`]).
pub(crate) fn carries_stress(area: f64, mass: f64, density: f64) -> bool {
    area > DEGENERATE_CELL * mass / density
}

/// Assembles the step's cone program (scaled; see [`crate::scaling`]).
pub fn assemble(input: &StepInput<'_>) -> Result<(talus_conic::Problem, StepLayout), PfemError> {
    let StepInput {
        particles,
        cells,
        contacts,
        materials,
        boundaries,
        effects,
        params,
        held,
        mean_stress,
    } = *input;
    params.validate()?;
    if let Some(m) = mean_stress
        && m.len() != particles.len()
    {
        return Err(invalid(
            "mean_stress",
            format!(
                "one mean stress per particle: {} for {}",
                m.len(),
                particles.len()
            ),
        ));
    }
    if !held.is_empty() && held.len() != particles.len() {
        return Err(invalid(
            "held",
            format!(
                "one flag per particle: {} for {}",
                held.len(),
                particles.len()
            ),
        ));
    }
    let n = particles.len();
    if cells.n_nodes() != n {
        return Err(invalid(
            "cells",
            format!("{} nodes for {n} particles", cells.n_nodes()),
        ));
    }
    let s_ref = params.scaling.stress();
    let l_ref = params.scaling.length();
    let f_ref = params.scaling.force();
    let dynamic = effects.inertia == Inertia::Dynamic;
    let (dt, th1, th2) = (params.dt, params.theta1, params.theta2);
    let g = if effects.gravity {
        params.gravity
    } else {
        [0.0, 0.0]
    };

    // Phase 1: which particles carry stress, which degrees of freedom carry a row.
    let areas = cells.areas();
    let mut cell_of = vec![NONE; n];
    let mut n_cells = 0;
    for k in 0..n {
        let density = materials[particles.material[k]].density();
        if carries_stress(areas[k], particles.mass[k], density) {
            cell_of[k] = n_cells;
            n_cells += 1;
        }
    }
    let mut row_of = vec![NONE; 2 * n];
    let mut n_rows = 0;
    for k in 0..n {
        // Quasi-static steps hold particles that carry no stress (in no triangle, or on a
        // degenerate cell), and those asked to be.
        let is_held = !dynamic && held.get(k).copied().unwrap_or(false);
        let active = particles.mass[k] > 0.0 && (dynamic || cell_of[k] != NONE) && !is_held;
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
    let plastic = |k: usize| -> bool {
        effects.plasticity && materials[particles.material[k]].mohr_coulomb().is_some()
    };
    let n_plastic = (0..n).filter(|&k| cell_of[k] != NONE && plastic(k)).count();
    // The fixed-pressure cones of non-associated materials, each with a tension cut-off.
    let fixed_pressure = |k: usize| -> bool {
        mean_stress.is_some()
            && materials[particles.material[k]]
                .mohr_coulomb()
                .is_some_and(|mc| !mc.is_associated())
    };
    let cut_off = |k: usize| -> bool {
        fixed_pressure(k)
            && materials[particles.material[k]]
                .mohr_coulomb()
                .is_some_and(|mc| mc.sin_friction() > 0.0)
    };
    let n_cut = (0..n)
        .filter(|&k| cell_of[k] != NONE && plastic(k) && cut_off(k))
        .count();
    let contacts: &[Contact] = if effects.contact { contacts } else { &[] };
    let mut shear_of = vec![NONE; contacts.len()];
    let mut n_shear = 0;
    let mut n_friction = 0;
    for (i, c) in contacts.iter().enumerate() {
        let law = boundaries[c.boundary].law();
        // |q| ≤ μp + cℓ bounds q (p = 0 unless the contact closes); frictionless contacts
        // without cohesion have no tangential force at all.
        let shear = law.friction_coefficient() > 0.0 || law.cohesion() > 0.0;
        if shear {
            shear_of[i] = n_shear;
            n_shear += 1;
            n_friction += 1;
        }
    }

    // Phase 2: declare the blocks.
    let mut b = ProblemBuilder::with_capacity(
        cells.internal_force_nnz() + n_rows + 2 * contacts.len() + 9 * n_plastic + 2 * n_cut,
        9 * n_cells + n_rows,
    );
    let stress = (n_cells > 0)
        .then(|| b.add_variables("stress", 3 * n_cells))
        .transpose()?;
    let inertia = (dynamic && n_rows > 0)
        .then(|| b.add_variables("inertia", n_rows))
        .transpose()?;
    let normal = (!contacts.is_empty())
        .then(|| b.add_variables("contact_normal", contacts.len()))
        .transpose()?;
    let shear = (n_shear > 0)
        .then(|| b.add_variables("contact_shear", n_shear))
        .transpose()?;
    let equilibrium = b.add_equalities("equilibrium", n_rows)?;
    let contact_normal = (!contacts.is_empty())
        .then(|| b.add_nonnegatives("contact_nonnegative", contacts.len()))
        .transpose()?;
    let friction = (n_friction > 0)
        .then(|| b.add_nonnegatives("friction", 2 * n_friction))
        .transpose()?;
    let yield_cones = (n_plastic > 0)
        .then(|| b.add_second_order_cones("mohr_coulomb", 3, n_plastic))
        .transpose()?;
    let tension_cutoffs = (n_cut > 0)
        .then(|| b.add_nonnegatives("tension_cutoff", n_cut))
        .transpose()?;

    // Phase 3: complementary energy ½ A_k Δσᵀ C Δσ (eq. A5), scaled by 1/(S L²).
    if let Some(sv) = stress {
        for k in 0..n {
            let c = cell_of[k];
            if c == NONE {
                continue;
            }
            let compliance = materials[particles.material[k]].elastic().compliance();
            let w = areas[k] / (l_ref * l_ref) * s_ref;
            let mut block = [0.0; 9];
            for r in 0..3 {
                for q in 0..3 {
                    block[3 * r + q] = w * compliance[r][q];
                }
            }
            b.add_quadratic_dense(sv, &[3 * c, 3 * c + 1, 3 * c + 2], &block)?;
            let sn = particles.stress[k];
            for r in 0..3 {
                let lin: f64 = (0..3).map(|q| block[3 * r + q] * sn[q] / s_ref).sum();
                b.add_linear(sv, 3 * c + r, -lin)?;
            }
        }
    }

    // Phase 4: equilibrium rows Bᵀσ + R − Σ(n p + t q) = f̂ (eqs. 17, 19), scaled by 1/F₀.
    if let Some(sv) = stress {
        let mut err = None;
        cells.for_each_internal_force_entry(|dof, col, w| {
            let row = row_of[dof];
            let (k, comp) = (col / 3, col % 3);
            if row != NONE
                && cell_of[k] != NONE
                && err.is_none()
                && let Err(e) =
                    b.add_coefficient(equilibrium, row, sv, 3 * cell_of[k] + comp, w / l_ref)
            {
                err = Some(e);
            }
        });
        if let Some(e) = err {
            return Err(e.into());
        }
    }
    // Stresses at t_n enter f̃ when θ1 < 1 (eq. 17); a quasi-static step is plain
    // equilibrium, Bᵀσ = f.
    let old_internal = (dynamic && th1 < 1.0).then(|| cells.internal_force(&particles.stress));
    for k in 0..n {
        let m = particles.mass[k];
        for d in 0..2 {
            let row = row_of[2 * k + d];
            if row == NONE {
                continue;
            }
            let mut rhs = if dynamic {
                (m * g[d] + m * particles.velocity[k][d] / (th2 * dt)) / th1
            } else {
                m * g[d]
            };
            if let Some(f) = &old_internal {
                rhs -= (1.0 - th1) / th1 * f[2 * k + d];
            }
            b.add_rhs(equilibrium, row, rhs / f_ref)?;
            if let Some(rv) = inertia {
                b.add_coefficient(equilibrium, row, rv, row, 1.0)?;
                // ½ Δt² θ1 θ2 R²/m (eq. 5 with ρ̂ = ρ/(θ1 θ2)), scaled.
                b.add_quadratic(rv, row, rv, row, dt * dt * th1 * th2 * s_ref / m)?;
            }
        }
    }

    // Phase 5: contacts (eqs. 18-20).
    let mut friction_row = 0;
    for (i, c) in contacts.iter().enumerate() {
        let pv = normal.expect("contacts have a normal block");
        let k = c.particle;
        let t = c.tangent();
        for d in 0..2 {
            let row = row_of[2 * k + d];
            if row == NONE {
                continue;
            }
            b.add_coefficient(equilibrium, row, pv, i, -c.normal[d])?;
            if shear_of[i] != NONE {
                let qv = shear.expect("a shear block");
                b.add_coefficient(equilibrium, row, qv, shear_of[i], -t[d])?;
            }
        }
        let law = boundaries[c.boundary].law();
        // The gap plus the associated dilation μ ŝ (see the module docs).
        let mu = law.friction_coefficient();
        b.add_linear(pv, i, (c.gap + mu * c.slip_estimate) / l_ref)?;
        b.add_row(
            contact_normal.expect("a contact block"),
            i,
            &[(pv, i, -1.0)],
            0.0,
        )?;
        if let Some(fv) = friction
            && shear_of[i] != NONE
        {
            let qv = shear.expect("a shear block");
            let q = shear_of[i];
            // The dynamic rows are eq. 3, divided by θ1: so are the contact forces in them,
            // and the cohesive bound with them.
            let cohesion = if c.touches(particles.spacing[k]) {
                law.cohesion() * c.length / (f_ref * contact_force_factor(input))
            } else {
                0.0
            };
            // μp + cℓ − q ≥ 0 and μp + cℓ + q ≥ 0, i.e. |q| ≤ μp + cℓ.
            b.add_row(fv, friction_row, &[(pv, i, -mu), (qv, q, 1.0)], cohesion)?;
            b.add_row(
                fv,
                friction_row + 1,
                &[(pv, i, -mu), (qv, q, -1.0)],
                cohesion,
            )?;
            friction_row += 2;
        }
    }

    // Phase 6: Mohr-Coulomb cones, s = b − Aσ ∈ SOC(3) (DESIGN.md §2). Non-associated
    // materials: the Davis reduced strength (c* = βc_k, tan φ* = β tan φ), or with mean
    // stress estimates the fixed-pressure cone and the tension cut-off 2c cot φ − (σxx + σyy)
    // ≥ 0.
    if let (Some(sv), Some(yc)) = (stress, yield_cones) {
        let mut cone = 0;
        let mut cut = 0;
        for k in 0..n {
            let c = cell_of[k];
            if c == NONE || !plastic(k) {
                continue;
            }
            let mc = materials[particles.material[k]]
                .mohr_coulomb()
                .expect("plastic materials have a strength");
            let (a, rhs) = match mean_stress {
                Some(mean) if fixed_pressure(k) => {
                    let (a, mut rhs) = fixed_pressure_cone_rows(
                        particles.cohesion[k],
                        mc.sin_friction(),
                        mc.cos_friction(),
                        mc.dilation_rad().sin(),
                        mean[k],
                    );
                    // The first entry is 2R at σm = 0: at least twice the floor.
                    rhs[0] = rhs[0].max(2.0 * params.yield_radius_floor);
                    (a, rhs)
                }
                _ => {
                    let beta = mc.davis_factor();
                    let reduced = mc.davis_reduced();
                    mohr_coulomb_cone_rows(
                        beta * particles.cohesion[k],
                        reduced.sin_friction(),
                        reduced.cos_friction(),
                    )
                }
            };
            for r in 0..3 {
                b.add_row(
                    yc,
                    3 * cone + r,
                    &[
                        (sv, 3 * c, a[r][0]),
                        (sv, 3 * c + 1, a[r][1]),
                        (sv, 3 * c + 2, a[r][2]),
                    ],
                    rhs[r] / s_ref,
                )?;
            }
            cone += 1;
            if let Some(tc) = tension_cutoffs
                && cut_off(k)
            {
                let apex =
                    apex_mean_stress(particles.cohesion[k], mc.sin_friction(), mc.cos_friction());
                b.add_row(
                    tc,
                    cut,
                    &[(sv, 3 * c, 1.0), (sv, 3 * c + 1, 1.0)],
                    2.0 * apex / s_ref,
                )?;
                cut += 1;
            }
        }
    }

    let problem = b.build()?;
    Ok((
        problem,
        StepLayout {
            stress,
            inertia,
            normal,
            shear,
            equilibrium,
            contact_normal,
            friction,
            yield_cones,
            tension_cutoffs,
            cell_of,
            row_of,
            shear_of,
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
    let solution = solve(&problem, &input.params.solver)?;
    let mut result = extract(input, &layout, &solution);
    result.assembly_time = assembly_time;
    result.counts = counts;
    Ok(result)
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
            }
        }
    }
    let mut stress = vec![[0.0; 3]; n];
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
            for d in 0..2 {
                boundary_forces[c.boundary][d] += c.normal[d] * pi + t[d] * qi;
            }
        }
    }
    StepResult {
        status: solution.status,
        delta_u,
        stress,
        contact_forces,
        boundary_forces,
        iterations: solution.iterations,
        assembly_time: 0.0,
        solve_time: solution.setup_time + solution.solve_time,
        counts: ProblemCounts::default(),
    }
}
