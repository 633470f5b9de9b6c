//! A campaign paused between its states and run again, on its own simulation or on a fresh
//! one restored from the state ([`Simulation::state`], [`Simulation::restore`]), takes the
//! same states bit for bit as one that never paused: what a checkpoint relies on.

mod common;

use talus_pfem::Simulation;
use talus_pfem::campaign::{Campaign, End, Keep, NoWeathering, Search, Sink, StateEvent};

/// Records every particle's position and velocity bits at each state; pauses after every
/// `every`-th state if asked.
#[derive(Default)]
struct Record {
    states: Vec<Vec<u64>>,
    every: Option<usize>,
}

impl Sink<NoWeathering> for Record {
    type Error = std::convert::Infallible;

    fn state(&mut self, e: &StateEvent<'_>, _w: &NoWeathering) -> Result<(), Self::Error> {
        let p = e.sim.particles();
        let bits = p
            .position
            .iter()
            .chain(&p.velocity)
            .flat_map(|x| [x[0].to_bits(), x[1].to_bits()])
            .chain([e.sim.time().to_bits()])
            .collect();
        self.states.push(bits);
        Ok(())
    }

    fn pause(&mut self) -> bool {
        self.every
            .is_some_and(|n| self.states.len().is_multiple_of(n))
    }
}

fn block() -> Simulation {
    common::sliding_block(45.0, 0.0, 0.25, 0.01, 1e8)
}

fn campaign() -> Campaign<NoWeathering, (), Keep> {
    Campaign::new(NoWeathering, (), Keep, Search::Steps { count: 6 }, 0.0)
}

#[test]
fn a_paused_campaign_run_again_takes_the_same_states() {
    let mut sim = block();
    let mut whole = Record::default();
    assert_eq!(campaign().run(&mut sim, &mut whole).unwrap(), End::Steps);
    assert_eq!(whole.states.len(), 6);

    // Paused after every second state, and run again on the same simulation.
    let mut sim = block();
    let mut c = campaign();
    let mut paused = Record {
        every: Some(2),
        ..Record::default()
    };
    let mut pauses = 0;
    while c.run(&mut sim, &mut paused).unwrap() == End::Paused {
        pauses += 1;
    }
    // After the 2nd and 4th states; the 6th ends the campaign first.
    assert_eq!(pauses, 2);
    assert_eq!(paused.states, whole.states);

    // Paused after every state, each time carried over to a fresh simulation of the same
    // scene through its state, as a resumed run is.
    let (carried, _) = carried_over(block, |sim, states| {
        assert_eq!(sim.stats().steps, states as u64, "the counters carry over");
    });
    assert_eq!(carried.states, whole.states);
}

/// The campaign on `make()`'s simulation, paused after every state and each time carried
/// over to a fresh `make()` through its state; `check` sees each fresh simulation and the
/// states recorded so far.
fn carried_over(
    make: impl Fn() -> Simulation,
    check: impl Fn(&Simulation, usize),
) -> (Record, Simulation) {
    let mut sim = make();
    let mut c = campaign();
    let mut carried = Record {
        every: Some(1),
        ..Record::default()
    };
    while c.run(&mut sim, &mut carried).unwrap() == End::Paused {
        let state = sim.state();
        sim = make();
        sim.restore(state).unwrap();
        check(&sim, carried.states.len());
    }
    assert_eq!(c.state.steps, 6);
    (carried, sim)
}

/// On the structured backend each step starts from the last step's solution, and the state
/// carries that start: a campaign carried over to a fresh simulation after every state takes
/// the same states bit for bit, with the same warm starts.
#[test]
fn a_structured_campaign_carried_over_keeps_its_warm_starts() {
    let structured = || {
        let solver = talus_conic::Settings {
            backend: talus_conic::Backend::Structured,
            ..Default::default()
        };
        common::sliding_block_solved_by(45.0, 0.0, 0.25, 0.01, 1e8, solver)
    };
    let mut sim = structured();
    let mut whole = Record::default();
    assert_eq!(campaign().run(&mut sim, &mut whole).unwrap(), End::Steps);
    let stats = *sim.stats();
    // Every step but the first started warm.
    assert_eq!(stats.warm_starts, 5, "{stats:?}");
    assert_eq!(stats.warm_restarts, 0);

    let (carried, sim) = carried_over(structured, |sim, _| {
        assert!(
            sim.state().solver_start.is_some(),
            "the state keeps the start"
        );
    });
    assert_eq!(carried.states, whole.states);
    assert_eq!(sim.stats().warm_starts, stats.warm_starts);
    assert_eq!(sim.stats().solver_iterations, stats.solver_iterations);
}

#[test]
fn a_state_that_does_not_fit_the_simulation_is_refused() {
    let mut sim = block();
    sim.step().unwrap();
    let good = sim.state();
    let mut fresh = block();

    let mut bad = good.clone();
    bad.particles.velocity.pop();
    let err = fresh.restore(bad).unwrap_err().to_string();
    assert!(err.contains("state.particles"), "{err}");

    let mut bad = good.clone();
    bad.triangles.push([0, 1, bad.particles.len()]);
    let err = fresh.restore(bad).unwrap_err().to_string();
    assert!(err.contains("state.triangles"), "{err}");

    let mut bad = good.clone();
    bad.boundary_forces.push([0.0; 2]);
    let err = fresh.restore(bad).unwrap_err().to_string();
    assert!(err.contains("state.boundary_forces"), "{err}");

    // The refusals left it as it was; the good state is taken whole.
    assert_eq!(fresh.time(), 0.0);
    fresh.restore(good.clone()).unwrap();
    assert_eq!(fresh.state(), good);
    assert_eq!(fresh.cells().areas(), sim.cells().areas());
}
