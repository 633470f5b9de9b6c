//! Strength reduction on a vertical Tresca cut (H = 10 m, γ = 20 kN/m³, rough base, smooth
//! back wall 3H behind, h = 1 m), whose static program collapses at γH/c = 3.933 on this
//! mesh (tests/collapse.rs): the sequence finds the failure near there, the bisection to
//! its tolerance, and the failed mass is the wedge behind the face, not the ground behind it.

mod common;

use common::*;
use talus_pfem::Simulation;
use talus_pfem::reduction::{
    FailureCriterion, ReductionOutcome, ReductionParams, bisect_collapse_cohesion, crest,
    reduce_until_failure,
};

const H: f64 = 10.0;
const GAMMA_H: f64 = 2000.0 * G * H;

fn cut(c: f64) -> Simulation {
    vertical_cut(H, c, 1.0, 0.0)
}

fn nearest(sim: &Simulation, x: [f64; 2]) -> usize {
    let p = &sim.particles().position;
    (0..p.len())
        .min_by(|&a, &b| {
            let da = (p[a][0] - x[0]).hypot(p[a][1] - x[1]);
            let db = (p[b][0] - x[0]).hypot(p[b][1] - x[1]);
            da.total_cmp(&db)
        })
        .unwrap()
}

#[test]
fn reduction_finds_the_cut_failure_and_its_wedge() {
    let start = GAMMA_H / 3.6;
    let mut sim = cut(start);
    // The geostatic state first.
    sim.step().unwrap();
    let params = ReductionParams {
        decrement: 0.01 * GAMMA_H,
        failure_index: 3.5e-3,
        height: H,
        crest: nearest(&sim, [0.0, H]),
        min_cohesion: 0.0,
    };
    let outcome = reduce_until_failure(&mut sim, start, &params).unwrap();
    let ReductionOutcome::Failed(failure) = outcome else {
        panic!("the cut must fail: {outcome:?}");
    };
    // The static program collapses at γH/c = 3.933 on this mesh: the failure comes at the
    // first state past it (the last one that stood is one decrement higher), or earlier if
    // the crest moved enough first.
    let failing = GAMMA_H / failure.cohesion;
    let stood = GAMMA_H / (failure.cohesion + params.decrement);
    assert!(
        stood < 3.933 && failing > 3.88,
        "failed at γH/c = {failing:.3}, stood at {stood:.3} ({:?})",
        failure.criterion
    );
    if let FailureCriterion::NoAdmissibleState { .. } = failure.criterion {
        assert!(
            failing >= 3.933,
            "collapse before the stability number: {failing:.3}"
        );
    }
    match failure.criterion {
        FailureCriterion::NoAdmissibleState { status } => assert!(status.is_infeasible()),
        FailureCriterion::Displacement { index } => assert!(index >= 3.5e-3),
        FailureCriterion::MeshInverted { .. } => {
            panic!("reduce_until_failure reports no inversion")
        }
    }
    // The failed mass: the crest and the face's top move; the ground far behind does not.
    let failed = &failure.failed;
    assert!(
        failed.contains(&params.crest),
        "the crest is in the failed mass"
    );
    assert!(failed.contains(&nearest(&sim, [0.0, 0.6 * H])));
    assert!(!failed.contains(&nearest(&sim, [2.5 * H, 0.5 * H])));
    assert!(!failed.contains(&nearest(&sim, [H, 0.0])));
    // The wedge is a minority of the body.
    assert!(
        failed.len() < sim.particles().len() / 3,
        "{} failed",
        failed.len()
    );

    // Removing it leaves the rest meshed, with its mass.
    let n_before = sim.particles().len();
    let mass_kept: f64 = (0..n_before)
        .filter(|k| !failed.contains(k))
        .map(|k| sim.particles().mass[k])
        .sum();
    let crest_before = crest(&sim, H, 0.25).unwrap();
    assert!(
        crest_before[0].abs() < 0.05,
        "the crest starts at the face: {crest_before:?}"
    );
    sim.remove_particles(failed).unwrap();
    // The crest retreats: the top level now begins behind the removed wedge.
    let crest_after = crest(&sim, H, 0.25).unwrap();
    assert!(crest_after[0] > 0.2 * H, "crest at {crest_after:?}");
    assert_eq!(sim.particles().len(), n_before - failed.len());
    assert!((sim.particles().total_mass() - mass_kept).abs() < 1e-9 * mass_kept);
    assert!(sim.area() < 3.0 * H * H);
}

#[test]
fn bisection_finds_the_collapse_cohesion() {
    let mut sim = cut(GAMMA_H / 3.6);
    sim.step().unwrap();
    let tolerance = 1e-3 * GAMMA_H / 3.9;
    let (c, trials) =
        bisect_collapse_cohesion(&sim, GAMMA_H / 3.6, GAMMA_H / 4.2, tolerance).unwrap();
    let n = GAMMA_H / c;
    // The stability number of this mesh by a 14-halving bisection from scratch: 3.933.
    assert!(
        (n - 3.933).abs() < 0.01,
        "γH/c = {n:.4} after {trials} trials"
    );
    assert!(trials <= 10);
}

#[test]
fn bad_parameters_are_refused() {
    let mut sim = cut(GAMMA_H / 3.6);
    let good = ReductionParams {
        decrement: 1e3,
        failure_index: 3.5e-3,
        height: H,
        crest: 0,
        min_cohesion: 0.0,
    };
    for (bad, field) in [
        (
            ReductionParams {
                decrement: 0.0,
                ..good
            },
            "decrement",
        ),
        (
            ReductionParams {
                height: -1.0,
                ..good
            },
            "height",
        ),
        (
            ReductionParams {
                crest: 1_000_000,
                ..good
            },
            "crest",
        ),
        (
            ReductionParams {
                failure_index: f64::NAN,
                ..good
            },
            "failure_index",
        ),
    ] {
        let e = reduce_until_failure(&mut sim, 1e4, &bad).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}
