//! The campaign loop: a run of states written once, in phases, with the effects of a
//! campaign plugged in as parts (DESIGN.md §4-6).
//!
//! Each state of a campaign goes through the same phases:
//!
//! 1. **weather**: the [`Weathering`] part writes the strengths of the next state (a front
//!    advanced over Δt, or a uniform cohesion at the level the search chose);
//! 2. **step**: one step of the simulation ([`Simulation::step`]);
//! 3. **detect failure**: the [`FailureDetector`] part judges the state (a crest index, no
//!    admissible state);
//! 4. **handle debris**: the [`Debris`] part acts on the state kept, or on a failure's mass
//!    (removed, or kept to flow);
//! 5. **emit events**: the [`Sink`] hears of every state, failure onset and removal, and may
//!    stop the run with an error.
//!
//! Which states are solved is the [`Search`] strategy's choice: one time step after another
//! ([`Search::Steps`], the dynamic runs and the front of paper section 6), one quasi-static
//! state per strength decrement ([`Search::Stepping`], paper section 5), a bisection of
//! the strength between standing and failing ([`Search::Bisection`]), or the event clock of
//! a weathering front, quasi-static states between landslides with each onset bracketed
//! ([`Search::Event`]).
//!
//! The loop's own bookkeeping is the [`CampaignState`], plain data: the counters of the
//! search under way, the failures so far, and the work done on trials the run dropped
//! ([`CampaignState::work`] adds it to the simulation's own counters).
//!
//! A new effect of a campaign is a new type implementing one of the part traits, in its own
//! file; the loop does not change.

mod debris;
mod failure;
mod search;
mod sink;
mod weathering;

pub(crate) use debris::uniform_spacing;
pub use debris::{Debris, Keep, Remove, Resurface, reseeded};
pub use failure::{CrestIndex, FailureDetector, Inadmissibility, Judgement, SLIDING_MISMATCH};
pub use search::{MAX_RESTARTS, Search};
pub use sink::{Failure, Onset, Sink, StateEvent};
pub use weathering::{Front, NoWeathering, UniformWeathering, Weathering, yield_onset_cohesion};

use crate::error::PfemError;
use crate::front::PhaseChange;
use crate::reduction::failed_mass;
use crate::simulation::{RunStats, Simulation, StepReport};

/// How a campaign ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum End {
    /// The time steps of [`Search::Steps`] were all taken.
    Steps,
    /// The campaign's `max_failures` failures happened.
    MaxFailures,
    /// The body stands at the search's floor.
    Stable,
    /// Nothing is left to measure a failure on, or the failed mass would be the whole body.
    Exhausted,
    /// The weathering reached the search's final level ([`Search::Event`]).
    Level,
    /// The sink ended the campaign: a goal it watches was reached ([`Sink::finished`]).
    Sink,
    /// The sink asked for a pause between two states ([`Sink::pause`]), e.g. to write a
    /// checkpoint: the campaign has not ended, and running it again on the same simulation
    /// goes on exactly where it stopped (its state is all in [`Campaign`] and the
    /// simulation).
    Paused,
}

/// An error that stopped a campaign: the simulation's, or the sink's.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError<E> {
    /// A step or a part failed; the simulation holds the last good state.
    #[error(transparent)]
    Pfem(#[from] PfemError),
    /// The sink could not take an event.
    #[error("the campaign's sink: {0}")]
    Sink(E),
}

/// The loop's bookkeeping between states: plain data, so that a campaign can be resumed from
/// it with the simulation it belongs to.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CampaignState {
    /// Time steps taken ([`Search::Steps`]).
    pub steps: u64,
    /// The strength level the next search starts from, and after the run the last level at
    /// which the body stood (quasi-static searches).
    pub level: f64,
    /// The level of the next state of a stepping search.
    pub next_level: f64,
    /// Whether a search for the next failure is under way (its reference taken).
    pub searching: bool,
    /// Whether the next state is the first of its search.
    pub first: bool,
    /// Bisection: whether the top of the bracket stood, so that the search bisects.
    pub bracketed: bool,
    /// States solved in the search under way (trials included).
    pub states: u64,
    /// States skipped as elastic in the search under way.
    pub skipped: u64,
    /// States solved in all.
    pub total_states: u64,
    /// States skipped in all.
    pub total_skipped: u64,
    /// Failures so far (those whose mass was handled).
    pub failures: usize,
    /// The detector's measuring point at the start of the search under way (m).
    pub crest_before: Option<[f64; 2]>,
    /// The work done on trials and attempts that the run dropped (on clones of its state).
    pub extra_work: RunStats,
    /// Steps of trials whose state the run took over as a failure's onset: they are not
    /// steps of the run.
    pub trial_steps: u64,
    /// The event clock: the motions started in a row from the first state of a weathering
    /// phase, at the level the last motion came to rest at ([`Campaign::with_max_restarts`]).
    pub restarts: u32,
}

impl CampaignState {
    /// All the work of the run: `sim`'s counters (the states the run kept) and the work on
    /// dropped trials.
    pub fn work(&self, sim: &Simulation) -> RunStats {
        let mut w = sim.stats().plus(&self.extra_work);
        w.steps -= self.trial_steps;
        w
    }

    /// Adds the counters of the search under way to the totals and zeroes them.
    fn close_search(&mut self) {
        self.total_states += self.states;
        self.total_skipped += self.skipped;
        self.states = 0;
        self.skipped = 0;
    }
}

/// A campaign: its parts, its search and its state. With the `serde` feature it is
/// serialisable whole when its parts are: with the simulation's state
/// ([`Simulation::state`]) it is what a checkpoint holds.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Campaign<W, F, D> {
    /// The weathering part.
    pub weathering: W,
    /// The failure detection part.
    pub detector: F,
    /// The debris part.
    pub debris: D,
    /// Which states are solved.
    pub search: Search,
    /// The campaign ends after this many failures (`None`: no limit).
    pub max_failures: Option<usize>,
    /// The event clock: how many motions in a row may start from the first state of a
    /// weathering phase before its failure stops the run ([`MAX_RESTARTS`] unless set).
    pub max_restarts: u32,
    /// The loop's bookkeeping.
    pub state: CampaignState,
}

/// What the search found: a state the run keeps, or a failure.
enum Next {
    /// A state the run keeps; `end` if the campaign ends with it.
    Kept {
        report: StepReport,
        failure_index: Option<f64>,
        change: Option<PhaseChange>,
        last: bool,
        end: Option<End>,
    },
    /// A failure before its mass is handled.
    Failed(Box<Found>),
    /// The campaign ends without a new state.
    End(End),
}

impl Next {
    /// A state the run keeps, with no phase change, not the last of the run.
    fn kept(report: StepReport, failure_index: Option<f64>, end: Option<End>) -> Self {
        Next::Kept {
            report,
            failure_index,
            change: None,
            last: false,
            end,
        }
    }
}

/// A failure found, before its mass is handled: the simulation at the onset and the
/// mechanism.
struct Found {
    sim: Simulation,
    level: f64,
    criterion: crate::reduction::FailureCriterion,
    mechanism: Vec<[f64; 2]>,
    plastic_increment: Vec<f64>,
}

impl<W: Weathering, F: FailureDetector, D: Debris> Campaign<W, F, D> {
    /// A campaign from its parts, starting at strength level `level` (for the quasi-static
    /// searches: the intact cohesion; ignored by time stepping).
    pub fn new(weathering: W, detector: F, debris: D, search: Search, level: f64) -> Self {
        Self {
            weathering,
            detector,
            debris,
            search,
            max_failures: None,
            max_restarts: MAX_RESTARTS,
            state: CampaignState {
                level,
                ..CampaignState::default()
            },
        }
    }

    /// On the event clock, stops the run when the first state of a weathering phase fails
    /// after `n` motions in a row have started from such states ([`MAX_RESTARTS`] unless
    /// set).
    pub fn with_max_restarts(mut self, n: u32) -> Self {
        self.max_restarts = n;
        self
    }

    /// Ends the campaign after `n` failures.
    pub fn with_max_failures(mut self, n: usize) -> Self {
        self.max_failures = Some(n);
        self
    }

    /// Runs the campaign on `sim` until it ends, telling `sink` of every event. On an error
    /// `sim` holds the last good state.
    pub fn run<K: Sink<W>>(
        &mut self,
        sim: &mut Simulation,
        sink: &mut K,
    ) -> Result<End, CampaignError<K::Error>> {
        loop {
            // A new search for the next failure: the detector takes its reference.
            if !self.state.searching {
                if !self.detector.start(sim) {
                    return Ok(End::Exhausted);
                }
                let s = &mut self.state;
                s.searching = true;
                s.first = true;
                s.bracketed = false;
                s.states = 0;
                s.skipped = 0;
                s.next_level = s.level;
                s.crest_before = self.detector.crest(sim);
            }
            // Phases 1-3: weather, step, detect (the search's strategy).
            let next = match self.search {
                Search::Steps { count } => self.next_step(sim, count)?,
                Search::Stepping { decrement, floor } => {
                    self.next_stepping(sim, decrement, floor, sink)?
                }
                Search::Bisection { tolerance, floor } => {
                    self.next_bisection(sim, tolerance, floor, sink)?
                }
                Search::Event { .. } => self.next_event(sim, sink)?,
            };
            // Phases 4-5: debris and events.
            match next {
                Next::Kept {
                    report,
                    failure_index,
                    change,
                    last,
                    end,
                } => {
                    // A phase change (motion starts or ends): the next step solves the
                    // whole program, whatever its active region.
                    if change.is_some() {
                        sim.request_whole_step();
                    }
                    self.debris.after_step(sim)?;
                    let event = StateEvent {
                        sim,
                        report: Some(&report),
                        failure_index,
                        failed: false,
                        kept: true,
                        last,
                        change,
                    };
                    sink.state(&event, &self.weathering)
                        .map_err(CampaignError::Sink)?;
                    if let Some(end) = end {
                        return Ok(self.finish(end));
                    }
                    if sink.finished() {
                        return Ok(self.finish(End::Sink));
                    }
                }
                Next::Failed(found) => {
                    if let Some(end) = self.handle_failure(sim, *found, sink)? {
                        return Ok(self.finish(end));
                    }
                }
                Next::End(end) => return Ok(self.finish(end)),
            }
            // Between two states: the loop can be left here and entered again.
            if sink.pause() {
                return Ok(End::Paused);
            }
        }
    }

    /// Closes the counters of the search under way.
    fn finish(&mut self, end: End) -> End {
        self.state.close_search();
        end
    }

    /// Phases 4-5 for a failure: the failed mass, the onset event, the debris part, the
    /// removal event. `Some(end)` if the campaign ends with it.
    fn handle_failure<K: Sink<W>>(
        &mut self,
        sim: &mut Simulation,
        found: Found,
        sink: &mut K,
    ) -> Result<Option<End>, CampaignError<K::Error>> {
        let Found {
            sim: onset_sim,
            level,
            criterion,
            mechanism,
            plastic_increment,
        } = found;
        let failed = failed_mass(&onset_sim.particles().position, &mechanism);
        let n = mechanism.len();
        if failed.is_empty() || failed.len() == n {
            return Ok(Some(End::Exhausted));
        }
        let mut failure = Failure::at_onset(
            &onset_sim,
            self.state.failures + 1,
            level,
            criterion,
            mechanism,
            plastic_increment,
            &failed,
        );
        failure.crest_before = self.state.crest_before;
        failure.states = self.state.states;
        failure.skipped_states = self.state.skipped;
        sink.onset(&failure, &onset_sim)
            .map_err(CampaignError::Sink)?;
        *sim = onset_sim;
        if !self.debris.on_failure(sim, &mut failure)? {
            return Ok(Some(End::Exhausted));
        }
        failure.particles_after = sim.particles().len();
        failure.crest_after = self.detector.crest(sim);
        sink.removed(&failure, sim).map_err(CampaignError::Sink)?;
        let s = &mut self.state;
        s.level = level;
        s.failures += 1;
        s.searching = false;
        s.close_search();
        Ok(self
            .max_failures
            .is_some_and(|m| s.failures >= m)
            .then_some(End::MaxFailures))
    }
}
