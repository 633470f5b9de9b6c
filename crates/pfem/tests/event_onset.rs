//! The event clock of a weathering front (`Search::Event`, the limit κ → 0) on a small
//! vertical cut (H = 10 m, h = 1 m, a Tresca material on a rough base, weathering from its
//! face inwards): quasi-static states advance the front without simulated time, the onset is
//! bracketed to the tolerance and does not depend on the states' increment, the motion
//! starts at the top of the bracket with the front then held, and `until` ends the run.

mod common;

use common::*;
use talus_geometry::{Polygon, Polyline, fill_polygon};
use talus_material::WeatheringFront;
use talus_pfem::campaign::{
    Campaign, End, Failure, Front, Inadmissibility, Keep, Search, Sink, StateEvent,
};
use talus_pfem::front::{
    ClockMode, FrontClock, FrontParams, FrontWeathering, MotionThresholds, Phase,
};
use talus_pfem::reduction::FailureCriterion;
use talus_pfem::{ContactLaw, Inertia, Particles, Remeshing, RigidBoundary, Scaling, Simulation};

const H: f64 = 10.0;
/// Intact cohesion: γH/c = 2, half the cut's collapse ratio (3.93 on this mesh).
const C0: f64 = 2000.0 * G * H / 2.0;
/// The front's speed (m/s of real time) and the width of the damaged zone (m).
const V: f64 = 1.0;
const WIDTH: f64 = 1.0;
const DT: f64 = 0.01;

/// The cut of `common::vertical_cut`, for dynamic steps of `DT` with remeshing when moved.
fn dynamic_cut() -> Simulation {
    let w = 3.0 * H;
    let polygon = Polygon::new(vec![[0.0, 0.0], [w, 0.0], [w, H], [0.0, H]]).unwrap();
    let cloud = fill_polygon(&polygon, 1.0).unwrap();
    let n = cloud.points.len();
    let particles = Particles::new(
        cloud.points.clone(),
        cloud.spacing.clone(),
        vec![0; n],
        vec![C0; n],
    )
    .unwrap();
    let mut e = effects(Inertia::Dynamic, true);
    e.plasticity = true;
    e.remeshing = Remeshing::WhenMoved;
    let base = RigidBoundary::new(
        "base",
        vec![[-5.0 * H, 0.0], [8.0 * H, 0.0]],
        ContactLaw::Rough,
    )
    .unwrap();
    let back = RigidBoundary::new(
        "back",
        vec![[w, -H], [w, 6.0 * H]],
        ContactLaw::Frictionless,
    )
    .unwrap();
    let mut sim = Simulation::with_known_boundary(
        particles,
        vec![mohr_coulomb(2000.0, 1e9, 0.3, C0, 0.0)],
        vec![base, back],
        e,
        params(DT, Scaling::for_body(H, 2000.0, G, C0)),
        &cloud.boundary_edges,
    )
    .unwrap();
    sim.geostatic_start().unwrap();
    sim
}

/// The front part: the face weathers (the top does not), on the event clock.
fn front(sim: &Simulation) -> Front {
    let face = Polyline::new(vec![[0.0, 0.0], [0.0, H]]).unwrap();
    let weathering = FrontWeathering::new(sim, &[face]).unwrap();
    let clock = FrontClock::new(FrontParams {
        front: WeatheringFront::new(V, WIDTH).unwrap(),
        time_scale: 1.0,
        motion: MotionThresholds::default(),
        clock: ClockMode::Event,
    })
    .unwrap();
    Front::new(weathering, clock)
}

/// What the sink heard: the kept states' (real time, simulated time, phase), the trials
/// and the onsets' (level, criterion, simulated time).
#[derive(Default)]
struct Record {
    kept: Vec<(f64, f64, Phase)>,
    trials: usize,
    onsets: Vec<(f64, FailureCriterion, f64)>,
}

impl Sink<Front> for Record {
    type Error = std::convert::Infallible;

    fn state(&mut self, e: &StateEvent<'_>, f: &Front) -> Result<(), Self::Error> {
        if e.kept {
            self.kept
                .push((f.clock.real_time(), e.sim.time(), f.clock.phase()));
        } else {
            self.trials += 1;
        }
        Ok(())
    }

    fn onset(&mut self, failure: &Failure, sim: &Simulation) -> Result<(), Self::Error> {
        self.onsets
            .push((failure.cohesion, failure.criterion, sim.time()));
        Ok(())
    }
}

/// Runs the event search with quasi-static states `increment` m of front apart, onsets to
/// `tolerance` m, up to a front depth `until` (m) and `count` steps of motion.
fn run(increment: f64, tolerance: f64, until: f64, count: u64) -> (Record, End, Front, f64) {
    let mut sim = dynamic_cut();
    let crest = talus_pfem::campaign::CrestIndex::new(3.5e-3, H, H, 0.5);
    let mut campaign = Campaign::new(
        front(&sim),
        (Inadmissibility::unsettled(), crest),
        Keep,
        Search::Event {
            increment: increment / V,
            tolerance: tolerance / V,
            until: until / V,
            count,
        },
        0.0,
    );
    let mut record = Record::default();
    let end = campaign.run(&mut sim, &mut record).unwrap();
    (record, end, campaign.weathering, sim.time())
}

#[test]
fn the_onset_is_bracketed_to_the_tolerance_whatever_the_increment() {
    let tol = 0.01;
    let (a, end_a, front_a, t_a) = run(0.5, tol, 8.0, 3);
    let (b, end_b, _, _) = run(0.3, tol, 8.0, 3);
    assert_eq!((end_a, end_b), (End::Steps, End::Steps));
    assert_eq!(a.onsets.len(), 1, "{:?}", a.onsets);
    let (onset_a, criterion, t_onset) = a.onsets[0];
    let (onset_b, _, _) = b.onsets[0];
    // No simulated time passes in the weathering phase; three steps of motion follow.
    assert_eq!(t_onset, 0.0);
    assert!((t_a - 3.0 * DT).abs() < 1e-12, "{t_a}");
    // The weathering phase: quasi-static states 0.5 m of front apart, from 0.
    let quiet: Vec<f64> = a
        .kept
        .iter()
        .filter(|k| k.2 == Phase::Weathering)
        .map(|k| k.0)
        .collect();
    assert!(quiet.len() >= 2, "{quiet:?}");
    for (i, &t) in quiet.iter().enumerate() {
        assert!((t - 0.5 * i as f64).abs() < 1e-9, "{quiet:?}");
        assert_eq!(a.kept[i].1, 0.0);
    }
    // The onset lies within the step after the last standing state, and the bisection
    // brought its bracket to the tolerance: more trials than log2(0.5 / 0.01) = 5.6.
    let last = *quiet.last().unwrap();
    assert!(
        onset_a > last && onset_a <= last + 0.5 + 1e-9,
        "{onset_a} after {last}"
    );
    assert!(a.trials >= 6, "{} trials", a.trials);
    // Two sequences of states give the same onset to within the tolerance (the collapse
    // load of the cut does not depend on the path to it), well inside one increment.
    assert!(
        (onset_a - onset_b).abs() <= 2.0 * tol / V,
        "onsets {onset_a} and {onset_b} (criterion {criterion:?})"
    );
    // The motion runs with the front held: Δt of real time a step, as on the paused clock.
    let moving: Vec<&(f64, f64, Phase)> = a.kept.iter().filter(|k| k.2 == Phase::Dynamic).collect();
    assert_eq!(moving.len(), 3);
    for (i, k) in moving.iter().enumerate() {
        assert!(
            (k.0 - (onset_a + (i + 1) as f64 * DT)).abs() < 1e-9,
            "{k:?}"
        );
    }
    assert_eq!(front_a.clock.motions(), 1);
    assert!(front_a.clock.phase() == Phase::Dynamic);
}

#[test]
fn until_ends_the_weathering_at_its_level() {
    // Before the onset (about 2-3 m of front on this cut, the test above): no motion.
    let (r, end, front, t) = run(0.5, 0.01, 0.75, 10);
    assert_eq!(end, End::Level);
    assert!(r.onsets.is_empty(), "{:?}", r.onsets);
    let levels: Vec<f64> = r.kept.iter().map(|k| k.0).collect();
    assert_eq!(levels, [0.0, 0.5, 0.75]);
    assert_eq!(front.clock.real_time(), 0.75);
    assert_eq!(t, 0.0);
}

/// A weathering phase whose first state fails starts the motion again at the level it came
/// to rest at; when that keeps happening with the body standing still (here the motion
/// counts as over after one step, and the cut is weathered past its collapse), the run
/// stops after its limit of such motions (here 4) rather than alternating for ever.
#[test]
fn a_first_state_that_keeps_failing_stops_the_run_after_the_restarts() {
    let mut sim = dynamic_cut();
    let mut front = front(&sim);
    front.clock = FrontClock::new(FrontParams {
        front: WeatheringFront::new(V, WIDTH).unwrap(),
        time_scale: 1.0,
        motion: MotionThresholds {
            start_speed: 1e3,
            stop_speed: 1e3,
            quiet_time: 0.0,
            start_area: 0.0,
        },
        clock: ClockMode::Event,
    })
    .unwrap();
    // Weathered 5 m deep: past the cut's onset (2-3 m, the test above).
    front.clock.set_real_time(5.0 / V).unwrap();
    let crest = talus_pfem::campaign::CrestIndex::new(3.5e-3, H, H, 0.5);
    let mut campaign = Campaign::new(
        front,
        (Inadmissibility::unsettled(), crest),
        Keep,
        Search::Event {
            increment: 0.5 / V,
            tolerance: 0.01 / V,
            until: 8.0 / V,
            count: 100,
        },
        0.0,
    )
    .with_max_restarts(4);
    let mut record = Record::default();
    let error = campaign.run(&mut sim, &mut record).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(
            error,
            talus_pfem::campaign::CampaignError::Pfem(talus_pfem::PfemError::NoProgress {
                restarts: 4,
                ..
            })
        ),
        "{message}"
    );
    assert!(message.contains("NoAdmissibleState"), "{message}");
    // One onset per motion, each at the level the last motion came to rest at: the motion's
    // one step advances the front by Δt of real time.
    let restarts = 4;
    assert_eq!(record.onsets.len(), restarts, "{:?}", record.onsets);
    for (i, (level, criterion, _)) in record.onsets.iter().enumerate() {
        assert!((level - (5.0 / V + i as f64 * DT)).abs() < 1e-9, "{level}");
        assert!(
            matches!(criterion, FailureCriterion::NoAdmissibleState { .. }),
            "{criterion:?}"
        );
    }
    assert_eq!(campaign.weathering.clock.motions() as usize, restarts);
    // The run stops where the last motion came to rest: four steps of Δt simulated.
    assert!(
        (sim.time() - restarts as f64 * DT).abs() < 1e-12,
        "{}",
        sim.time()
    );
}
