//! The elastic block: one stress variable triple per cell and its complementary energy
//! ½ A_k (σ − σ_n)ᵀ C (σ − σ_n) (paper eqs. 6 and A5).

use talus_conic::{ProblemBuilder, VarBlock};

use super::{NONE, Plan, StepLayout};
use crate::error::PfemError;

/// The stress variables (σxx, σyy, τxy) of every cell, if any particle carries stress.
pub(super) fn declare(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
) -> Result<Option<VarBlock>, PfemError> {
    Ok((plan.n_cells > 0)
        .then(|| b.add_variables("stress", 3 * plan.n_cells))
        .transpose()?)
}

/// The complementary energy ½ A_k Δσᵀ C Δσ (eq. A5), scaled by 1/(S L²).
pub(super) fn assemble(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let Some(sv) = layout.stress else {
        return Ok(());
    };
    let (particles, areas) = (plan.input.particles, plan.input.cells.areas());
    let (s_ref, l_ref) = (plan.s_ref, plan.l_ref);
    for k in 0..plan.n {
        let c = plan.cell_of[k];
        if c == NONE {
            continue;
        }
        let compliance = plan.material(k).elastic().compliance();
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
    Ok(())
}
