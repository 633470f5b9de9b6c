//! The contact block (paper eqs. 18-20): a normal force p ≥ 0 per potential contact, with
//! the gap g0 + μŝ in the objective, and, where the law has friction or cohesion, a shear
//! force q with |q| ≤ μp + cℓ. A scene without contact has none.

use talus_conic::{ConBlock, ProblemBuilder, VarBlock};

use super::{NONE, Plan, StepLayout, contact_force_factor};
use crate::error::PfemError;

/// The normal and shear force variables.
pub(super) fn declare_variables(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
) -> Result<(Option<VarBlock>, Option<VarBlock>), PfemError> {
    let n = plan.contacts.len();
    let normal = (n > 0)
        .then(|| b.add_variables("contact_normal", n))
        .transpose()?;
    let shear = (plan.n_shear > 0)
        .then(|| b.add_variables("contact_shear", plan.n_shear))
        .transpose()?;
    Ok((normal, shear))
}

/// The rows p ≥ 0 and the two friction rows μp + cℓ ∓ q ≥ 0 of each shear contact.
pub(super) fn declare_rows(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
) -> Result<(Option<ConBlock>, Option<ConBlock>), PfemError> {
    let n = plan.contacts.len();
    let normal = (n > 0)
        .then(|| b.add_nonnegatives("contact_nonnegative", n))
        .transpose()?;
    let friction = (plan.n_shear > 0)
        .then(|| b.add_nonnegatives("friction", 2 * plan.n_shear))
        .transpose()?;
    Ok((normal, friction))
}

/// The contact forces in the equilibrium rows, the gap term and the friction rows.
pub(super) fn assemble(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let input = plan.input;
    let mut friction_row = 0;
    for (i, c) in plan.contacts.iter().enumerate() {
        let pv = layout.normal.expect("contacts have a normal block");
        let k = c.particle;
        let t = c.tangent();
        for d in 0..2 {
            let row = plan.row_of[2 * k + d];
            if row == NONE {
                continue;
            }
            b.add_coefficient(layout.equilibrium, row, pv, i, -c.normal[d])?;
            if plan.shear_of[i] != NONE {
                let qv = layout.shear.expect("a shear block");
                b.add_coefficient(layout.equilibrium, row, qv, plan.shear_of[i], -t[d])?;
            }
        }
        let law = input.boundaries[c.boundary].law();
        // The gap plus the associated dilation μ ŝ (see the module docs).
        // μ is the contact's own: the law's, lowered at a corner (boundary.rs).
        let mu = c.friction;
        b.add_linear(pv, i, (c.gap + mu * c.slip_estimate) / plan.l_ref)?;
        b.add_row(
            layout.contact_normal.expect("a contact block"),
            i,
            &[(pv, i, -1.0)],
            0.0,
        )?;
        if let Some(fv) = layout.friction
            && plan.shear_of[i] != NONE
        {
            let qv = layout.shear.expect("a shear block");
            let q = plan.shear_of[i];
            // The dynamic rows are eq. 3, divided by θ1: so are the contact forces in them,
            // and the cohesive bound with them.
            let cohesion = if c.touches(input.particles.spacing[k]) {
                law.cohesion() * c.length / (plan.f_ref * contact_force_factor(input))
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
    Ok(())
}
