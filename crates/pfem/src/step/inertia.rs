//! The inertial block of a dynamic step: one variable R per equilibrium row, entering the
//! row with coefficient 1 and the objective as ½ Δt² θ1 θ2 R²/m (paper eq. 5 with
//! ρ̂ = ρ/(θ1 θ2)). A quasi-static step has none.

use talus_conic::{ProblemBuilder, VarBlock};

use super::{NONE, Plan, StepLayout};
use crate::error::PfemError;

/// The inertial variables, in a dynamic step.
pub(super) fn declare(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
) -> Result<Option<VarBlock>, PfemError> {
    Ok((plan.dynamic && plan.n_rows > 0)
        .then(|| b.add_variables("inertia", plan.n_rows))
        .transpose()?)
}

/// R in the equilibrium rows and its kinetic term, scaled.
pub(super) fn assemble(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let Some(rv) = layout.inertia else {
        return Ok(());
    };
    let params = plan.input.params;
    let (dt, th1, th2) = (params.dt, params.theta1, params.theta2);
    for k in 0..plan.n {
        let m = plan.input.particles.mass[k];
        for d in 0..2 {
            let row = plan.row_of[2 * k + d];
            if row == NONE {
                continue;
            }
            b.add_coefficient(layout.equilibrium, row, rv, row, 1.0)?;
            b.add_quadratic(rv, row, rv, row, dt * dt * th1 * th2 * plan.s_ref / m)?;
        }
    }
    Ok(())
}
