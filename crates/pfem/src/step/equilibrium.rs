//! The equilibrium rows Bᵀσ + R − Σ(n p + t q) = f̂ (paper eqs. 17, 19), two a free node,
//! scaled by 1/F₀: the internal force and the known right-hand side. The inertial and
//! contact blocks add their own columns to these rows.

use talus_conic::{ConBlock, ProblemBuilder, SolveOrdering};

use super::{NONE, Plan, StepLayout, prescribed_motion};
use crate::error::PfemError;

/// The equilibrium rows.
pub(super) fn declare(b: &mut ProblemBuilder, plan: &Plan<'_>) -> Result<ConBlock, PfemError> {
    Ok(b.add_equalities("equilibrium", plan.n_rows)?)
}

/// The internal force Bᵀσ and the right-hand side f̂.
pub(super) fn assemble(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let input = plan.input;
    let (particles, cells, params) = (input.particles, input.cells, input.params);
    let equilibrium = layout.equilibrium;
    // The internal force of the particles that keep σ_n outside the program, a known force
    // on the rows it reaches (moved to the right-hand side).
    let mut kept = vec![0.0; plan.n_rows];
    if plan.frozen.iter().any(|&f| f) {
        cells.for_each_internal_force_entry(|dof, col, w| {
            let row = plan.row_of[dof];
            let (k, comp) = (col / 3, col % 3);
            if row != NONE && plan.frozen[k] {
                kept[row] += w * particles.stress[k][comp];
            }
        });
    }
    if let Some(sv) = layout.stress {
        let mut err = None;
        cells.for_each_internal_force_entry(|dof, col, w| {
            let row = plan.row_of[dof];
            let (k, comp) = (col / 3, col % 3);
            if row != NONE
                && plan.cell_of[k] != NONE
                && err.is_none()
                && let Err(e) = b.add_coefficient(
                    equilibrium,
                    row,
                    sv,
                    3 * plan.cell_of[k] + comp,
                    w / plan.l_ref,
                )
            {
                err = Some(e);
            }
        });
        if let Some(e) = err {
            return Err(e.into());
        }
    }
    let (dt, th1, th2) = (params.dt, params.theta1, params.theta2);
    let g = if input.effects.gravity {
        params.gravity
    } else {
        [0.0, 0.0]
    };
    // Stresses at t_n enter f̃ when θ1 < 1 (eq. 17); a quasi-static step is plain
    // equilibrium, Bᵀσ = f.
    let old_internal = (plan.dynamic && th1 < 1.0).then(|| cells.internal_force(&particles.stress));
    // The structured solver's nested dissection orders the rows by their nodes' places.
    let coordinates = params.solver.ordering == SolveOrdering::NestedDissection;
    for k in 0..plan.n {
        let m = particles.mass[k];
        for d in 0..2 {
            let row = plan.row_of[2 * k + d];
            if row == NONE {
                continue;
            }
            let mut rhs = if plan.dynamic {
                (m * g[d] + m * particles.velocity[k][d] / (th2 * dt)) / th1
            } else {
                m * g[d]
            };
            if let Some(f) = &old_internal {
                rhs -= (1.0 - th1) / th1 * f[2 * k + d];
            }
            rhs -= kept[row];
            b.add_rhs(equilibrium, row, rhs / plan.f_ref)?;
            if coordinates {
                b.set_row_coordinates(equilibrium, row, particles.position[k])?;
            }
        }
    }
    Ok(())
}

/// The work of the held particles' prescribed motion on the stresses in the program,
/// −Δuᵀ A_k B̄_kᵀ σ_k (eq. A5 with Δu given on rows the program does not have), scaled by
/// 1/(S L²) as the objective is. Its stationarity in σ_k adds the motion's strain to that
/// of the free rows' Δu = −z L: C A_k Δσ_k = A_k B̄_k Δu. Nothing without
/// [`crate::StepInput::held_motion`].
pub(super) fn assemble_held_motion(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let input = plan.input;
    let Some(sv) = layout.stress else {
        return Ok(());
    };
    if input.held_motion.is_empty() {
        return Ok(());
    }
    let l2 = plan.l_ref * plan.l_ref;
    let mut err = None;
    input.cells.for_each_internal_force_entry(|dof, col, w| {
        let (k, comp) = (col / 3, col % 3);
        if plan.row_of[dof] != NONE || plan.cell_of[k] == NONE || err.is_some() {
            return;
        }
        if let Some(m) = prescribed_motion(input, dof / 2, dof % 2)
            && m != 0.0
            && let Err(e) = b.add_linear(sv, 3 * plan.cell_of[k] + comp, -w * m / l2)
        {
            err = Some(e);
        }
    });
    match err {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}
