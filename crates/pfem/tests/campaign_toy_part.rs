//! A new campaign part in one file: debris handling that removes every particle above a
//! level y0 after each step. The campaign loop is not changed for it.

mod common;

use talus_pfem::Simulation;
use talus_pfem::campaign::{
    Campaign, Debris, End, Failure, NoWeathering, Search, Sink, StateEvent,
};
use talus_pfem::error::PfemError;

/// Removes every particle above `y0` after each step.
struct Ceiling {
    y0: f64,
    removed: usize,
}

impl Debris for Ceiling {
    fn after_step(&mut self, sim: &mut Simulation) -> Result<(), PfemError> {
        let above: Vec<usize> = (0..sim.particles().len())
            .filter(|&k| sim.particles().position[k][1] > self.y0)
            .collect();
        if !above.is_empty() {
            self.removed += above.len();
            sim.remove_particles(&above)?;
        }
        Ok(())
    }

    fn on_failure(&mut self, _sim: &mut Simulation, _f: &mut Failure) -> Result<bool, PfemError> {
        Ok(true)
    }
}

/// Records, for each state the sink hears of, the particle count and the highest particle.
#[derive(Default)]
struct Heights(Vec<(usize, f64)>);

impl Sink<NoWeathering> for Heights {
    type Error = std::convert::Infallible;

    fn state(&mut self, e: &StateEvent<'_>, _w: &NoWeathering) -> Result<(), Self::Error> {
        let p = &e.sim.particles().position;
        let top = p.iter().map(|x| x[1]).fold(f64::NEG_INFINITY, f64::max);
        self.0.push((p.len(), top));
        Ok(())
    }
}

#[test]
fn a_ceiling_part_removes_what_rises_above_it_after_every_step() {
    let mut sim = common::sliding_block(45.0, 0.0, 0.25, 0.01, 1e8);
    let ys: Vec<f64> = sim.particles().position.iter().map(|x| x[1]).collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    let y0 = 0.5 * (lo + hi);
    let n0 = sim.particles().len();
    let above0 = ys.iter().filter(|&&y| y > y0).count();
    assert!(above0 > 0 && above0 < n0, "{above0} of {n0} above y0");

    let mut campaign = Campaign::new(
        NoWeathering,
        (),
        Ceiling { y0, removed: 0 },
        Search::Steps { count: 3 },
        0.0,
    );
    let mut sink = Heights::default();
    let end = campaign.run(&mut sim, &mut sink).unwrap();

    assert_eq!(end, End::Steps);
    assert_eq!(campaign.state.steps, 3);
    assert_eq!(sink.0.len(), 3, "one event per step");
    // Every state the sink heard of was handled first: nothing above y0.
    for &(n, top) in &sink.0 {
        assert!(top <= y0, "a particle at y = {top} above y0 = {y0}");
        assert!(n < n0);
    }
    // The first step removed at least the particles that started above y0 (the block
    // slides down, so few more, if any, rise above it later).
    assert!(campaign.debris.removed >= above0);
    assert_eq!(sim.particles().len(), n0 - campaign.debris.removed);
}
