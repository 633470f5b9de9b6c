//! The plastic block: a Mohr-Coulomb cone s = b − Aσ ∈ SOC(3) per cell of a material with a
//! strength (DESIGN.md §2). Non-associated materials take the Davis reduced strength
//! (c* = βc_k, tan φ* = β tan φ), or with mean-stress estimates the fixed-pressure cone and
//! the tension cut-off 2c cot φ − (σxx + σyy) ≥ 0. A scene without plasticity has none.

use talus_conic::{ConBlock, ProblemBuilder};
use talus_material::{apex_mean_stress, fixed_pressure_cone_rows, mohr_coulomb_cone_rows};

use super::{NONE, Plan, StepLayout};
use crate::error::PfemError;

impl Plan<'_> {
    /// Whether particle `k` has a yield cone.
    pub(super) fn plastic(&self, k: usize) -> bool {
        self.input.effects.plasticity && self.material(k).mohr_coulomb().is_some()
    }

    /// Whether particle `k`'s cone is the fixed-pressure one of a non-associated material.
    fn fixed_pressure(&self, k: usize) -> bool {
        self.input.mean_stress.is_some()
            && self
                .material(k)
                .mohr_coulomb()
                .is_some_and(|mc| !mc.is_associated())
    }

    /// Whether particle `k`'s fixed-pressure cone has a tension cut-off.
    pub(super) fn cut_off(&self, k: usize) -> bool {
        self.fixed_pressure(k)
            && self
                .material(k)
                .mohr_coulomb()
                .is_some_and(|mc| mc.sin_friction() > 0.0)
    }
}

/// The yield cones and the tension cut-offs.
pub(super) fn declare(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
) -> Result<(Option<ConBlock>, Option<ConBlock>), PfemError> {
    let cones = (plan.n_plastic > 0)
        .then(|| b.add_second_order_cones("mohr_coulomb", 3, plan.n_plastic))
        .transpose()?;
    let cut_offs = (plan.n_cut > 0)
        .then(|| b.add_nonnegatives("tension_cutoff", plan.n_cut))
        .transpose()?;
    Ok((cones, cut_offs))
}

/// The rows of each cone and cut-off.
pub(super) fn assemble(
    b: &mut ProblemBuilder,
    plan: &Plan<'_>,
    layout: &StepLayout,
) -> Result<(), PfemError> {
    let (Some(sv), Some(yc)) = (layout.stress, layout.yield_cones) else {
        return Ok(());
    };
    let (particles, s_ref) = (plan.input.particles, plan.s_ref);
    let mut cone = 0;
    let mut cut = 0;
    for k in 0..plan.n {
        let c = plan.cell_of[k];
        if c == NONE || !plan.plastic(k) {
            continue;
        }
        let mc = plan
            .material(k)
            .mohr_coulomb()
            .expect("plastic materials have a strength");
        let (a, rhs) = match plan.input.mean_stress {
            Some(mean) if plan.fixed_pressure(k) => {
                let (a, mut rhs) = fixed_pressure_cone_rows(
                    particles.cohesion[k],
                    mc.sin_friction(),
                    mc.cos_friction(),
                    mc.dilation_rad().sin(),
                    mean[k],
                );
                // The first entry is 2R at σm = 0: at least twice the floor.
                rhs[0] = rhs[0].max(2.0 * plan.input.params.yield_radius_floor);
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
        if let Some(tc) = layout.tension_cutoffs
            && plan.cut_off(k)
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
    Ok(())
}
