//! Strength reduction on a vertical Tresca cut (H = 10 m, γ = 20 kN/m³, rough base, smooth
//! back wall 3H behind, h = 1 m), whose static program's collapse on this mesh is bisected
//! independently (tests/collapse.rs): a stepping campaign finds the failure there, and the
//! failed mass is the wedge behind the face, not the ground behind it.

mod common;

use common::*;
use talus_pfem::Simulation;
use talus_pfem::campaign::{
    Campaign, CrestIndex, End, Failure, Inadmissibility, Keep, Search, Sink, StateEvent,
    UniformWeathering,
};
use talus_pfem::reduction::{FailureCriterion, crest};

/// Keeps the first failure's onset.
#[derive(Default)]
struct FirstFailure(Option<Failure>);

impl Sink<UniformWeathering> for FirstFailure {
    type Error = std::convert::Infallible;

    fn state(&mut self, _: &StateEvent<'_>, _: &UniformWeathering) -> Result<(), Self::Error> {
        Ok(())
    }

    fn onset(&mut self, failure: &Failure, _: &Simulation) -> Result<(), Self::Error> {
        self.0.get_or_insert_with(|| failure.clone());
        Ok(())
    }
}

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
    let decrement = 0.01 * GAMMA_H;
    let crest_particle = nearest(&sim, [0.0, H]);
    let mut campaign = Campaign::new(
        UniformWeathering::default(),
        (
            Inadmissibility::default(),
            CrestIndex::new(3.5e-3, H, H, 0.25),
        ),
        Keep,
        Search::Stepping {
            decrement,
            floor: 0.0,
        },
        start,
    )
    .with_max_failures(1);
    let mut sink = FirstFailure::default();
    let end = campaign.run(&mut sim, &mut sink).unwrap();
    assert_eq!(end, End::MaxFailures);
    assert_eq!(campaign.detector.1.crest, Some(crest_particle));
    let failure = sink.0.expect("the cut must fail");
    // The mesh's static program collapses at `collapse` (one quasi-static step from the
    // stress-free cut, bisected to 0.002 in γH/c): the failure comes at the first state past
    // it (the last one that stood is one decrement higher), or earlier if the crest moved
    // enough first, but not before the exact cut can collapse (limit analysis).
    let resolution = 0.002;
    let collapse = stability_number(1.0, resolution);
    let failing = GAMMA_H / failure.cohesion;
    let stood = GAMMA_H / (failure.cohesion + decrement);
    println!(
        "the mesh's collapse γH/c = {collapse:.4}; failed at {failing:.4}, stood at {stood:.4}"
    );
    assert!(
        stood < collapse && failing > EXACT.0,
        "failed at γH/c = {failing:.3}, stood at {stood:.3} ({:?}); the mesh collapses at {collapse:.4}",
        failure.criterion
    );
    if let FailureCriterion::NoAdmissibleState { .. } = failure.criterion {
        assert!(
            failing >= collapse - resolution,
            "collapse before the mesh's stability number {collapse:.4}: {failing:.4}"
        );
    }
    match failure.criterion {
        FailureCriterion::NoAdmissibleState { status } => assert!(status.is_infeasible()),
        FailureCriterion::Displacement { index } => assert!(index >= 3.5e-3),
        FailureCriterion::MeshInverted { .. } => panic!("the cut's failure inverts no triangle"),
        FailureCriterion::Sliding { .. } => {
            panic!("the cut fails through its body, not on its base")
        }
    }
    // The failed mass: the crest and the face's top move; the ground far behind does not.
    let failed: Vec<usize> = (0..failure.onset.failed.len())
        .filter(|&k| failure.onset.failed[k])
        .collect();
    assert!(
        failed.contains(&crest_particle),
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
    sim.remove_particles(&failed).unwrap();
    // The crest retreats: the top level now begins behind the removed wedge.
    let crest_after = crest(&sim, H, 0.25).unwrap();
    assert!(crest_after[0] > 0.2 * H, "crest at {crest_after:?}");
    assert_eq!(sim.particles().len(), n_before - failed.len());
    assert!((sim.particles().total_mass() - mass_kept).abs() < 1e-9 * mass_kept);
    assert!(sim.area() < 3.0 * H * H);
}
