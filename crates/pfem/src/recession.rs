//! Weathering-limited cliff recession under uniform weathering (paper section 5): a sequence
//! of failures, each failed mass removed before weathering goes on (DESIGN.md §5-6).
//!
//! This is a configuration of the [`campaign`] loop
//! ([`RecessionParams::campaign`]): uniform weathering lowers the cohesion of every particle
//! between quasi-static states, the friction staying constant, and each state is the
//! elasto-plastic step from the previous one, so the history stays on the particles. A
//! failure is declared when the failure index I = d_crest / H reaches I_failure
//! ([`CrestIndex`]), or when no statically admissible state exists, the step would turn
//! the mesh inside out or the state's contacts keep sliding ([`Inadmissibility`]). The failed mass
//! ([`crate::reduction::failed_mass`]) is removed with whatever it leaves unconnected to the
//! largest remaining piece ([`Remove`]), the reference of I is reset to the new crest, and
//! the sequence goes on from the failure's cohesion until a given number of failures or until
//! the cohesion reaches its floor with the cliff standing.
//!
//! Each failure's cohesion is found by stepping (one state per Δc, the states that stay
//! elastic skipped exactly) or by bisection ([`Search`], [`campaign::Search`]). The failure
//! index is measured from the first state that stands in each search (the geostatic state
//! for the first failure, the re-equilibrated cliff after a removal), so that the elastic
//! response to gravity and the rebound after a removal do not count as motion towards
//! failure.

use std::convert::Infallible;

use crate::campaign::{
    self, Campaign, CampaignError, CrestIndex, End, Failure, Inadmissibility, Remove, Sink,
    StateEvent, UniformWeathering,
};
use crate::effects::Inertia;
use crate::error::{PfemError, invalid};
use crate::simulation::Simulation;

pub use crate::campaign::{Onset, Resurface, reseeded, yield_onset_cohesion};

/// The finest cohesion resolution, relative to the start cohesion c0: a decrement or a
/// bisection tolerance below `MIN_RELATIVE_RESOLUTION · c0` is refused. Cohesions closer than
/// that are not told apart by the step (its solver tolerance is 10⁻⁸ by default), and at the
/// float spacing of c0 (2.2 · 10⁻¹⁶ c0) a decrement would repeat the same state forever.
pub const MIN_RELATIVE_RESOLUTION: f64 = 1e-9;

/// How each failure's cohesion is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// One quasi-static state per decrement Δc (Pa), skipping states that stay elastic.
    Stepping {
        /// The cohesion decrement Δc (Pa), > 0. The paper uses 0.5 kPa.
        decrement: f64,
    },
    /// Bisection of the bracket between standing and failing to `tolerance` (Pa), > 0.
    Bisection {
        /// The width of the final bracket (Pa).
        tolerance: f64,
    },
}

/// The parameters of a recession sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecessionParams {
    /// How each failure's cohesion is found.
    pub search: Search,
    /// The failure index I_failure (paper: 3.5 × 10⁻³), > 0.
    pub failure_index: f64,
    /// The cliff height H (m) of the failure index and of the ratios, > 0.
    pub height: f64,
    /// The undisturbed top level (m): the crest is the free-surface particle on this level
    /// that lies furthest towards −x (the cliff faces −x).
    pub top_level: f64,
    /// Particles within this distance (m) of the top level count as on it, > 0.
    pub level_tolerance: f64,
    /// The cohesion of the first state (Pa), ≥ 0: the intact cohesion c0.
    pub start_cohesion: f64,
    /// The cohesion floor (Pa), in [0, start_cohesion]: the sequence ends, standing, when the
    /// cliff stands at it. 0 runs until the material has no cohesion left.
    pub min_cohesion: f64,
    /// The sequence ends after this many failures (≥ 1).
    pub max_failures: usize,
    /// Re-seed the cliff after each removal ([`Resurface::Reseed`]) or keep the particles
    /// the removal leaves ([`Resurface::Keep`], the paper's).
    pub resurface: Resurface,
}

impl RecessionParams {
    /// Checks the parameters against a simulation, naming the bad field.
    pub fn validate(&self, sim: &Simulation) -> Result<(), PfemError> {
        let positive = |v: f64, field: &str| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(invalid(field, format!("must be positive, got {v}")))
            }
        };
        let (resolution, field) = match self.search {
            Search::Stepping { decrement } => (decrement, "search.decrement"),
            Search::Bisection { tolerance } => (tolerance, "search.tolerance"),
        };
        positive(resolution, field)?;
        let floor = MIN_RELATIVE_RESOLUTION * self.start_cohesion;
        if resolution < floor {
            return Err(invalid(
                field,
                format!(
                    "must be at least {floor:e} Pa ({MIN_RELATIVE_RESOLUTION:e} of the start \
                     cohesion), got {resolution:e}: finer cohesions are not told apart"
                ),
            ));
        }
        positive(self.failure_index, "failure_index")?;
        positive(self.height, "height")?;
        positive(self.level_tolerance, "level_tolerance")?;
        if !self.top_level.is_finite() {
            return Err(invalid(
                "top_level",
                format!("must be finite, got {}", self.top_level),
            ));
        }
        if !(self.start_cohesion >= 0.0 && self.start_cohesion.is_finite()) {
            return Err(invalid(
                "start_cohesion",
                format!("must be non-negative, got {}", self.start_cohesion),
            ));
        }
        if !(self.min_cohesion >= 0.0 && self.min_cohesion <= self.start_cohesion) {
            return Err(invalid(
                "min_cohesion",
                format!(
                    "must lie in [0, start_cohesion = {}], got {}",
                    self.start_cohesion, self.min_cohesion
                ),
            ));
        }
        if self.max_failures == 0 {
            return Err(invalid("max_failures", "must be at least 1"));
        }
        if self.resurface == Resurface::Reseed {
            crate::campaign::uniform_spacing(sim)?;
        }
        if sim.effects().inertia != Inertia::QuasiStatic || !sim.effects().plasticity {
            return Err(invalid(
                "effects",
                "cliff recession needs quasi-static steps with plasticity",
            ));
        }
        if !sim
            .particles()
            .material
            .iter()
            .any(|&m| sim.materials()[m].mohr_coulomb().is_some())
        {
            return Err(invalid(
                "materials",
                "no material has a strength to weather",
            ));
        }
        Ok(())
    }
}

/// One failure of a recession sequence.
pub type RecessionFailure = Failure;

/// How a recession sequence ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecessionEnd {
    /// `max_failures` failures happened.
    MaxFailures,
    /// The cliff stands at the cohesion floor.
    Stable,
    /// Nothing is left of the cliff's top level to measure a crest on, or the failed mass
    /// would be the whole body.
    Exhausted,
}

/// Something a sequence reports as it goes, for progress and outputs.
#[derive(Debug)]
pub enum RecessionEvent<'a> {
    /// A state stood (stepping) or a trial was decided (bisection).
    State {
        /// Its cohesion (Pa).
        cohesion: f64,
        /// The failure index reached, if the state stood.
        failure_index: Option<f64>,
        /// Whether the state failed.
        failed: bool,
    },
    /// A failure, before its mass is removed (the simulation is at the onset).
    Onset {
        /// The failure.
        failure: &'a RecessionFailure,
        /// The simulation at the onset.
        sim: &'a Simulation,
    },
    /// A failure's mass was removed and the cliff remeshed.
    Removed {
        /// The failure.
        failure: &'a RecessionFailure,
        /// The simulation after the removal.
        sim: &'a Simulation,
    },
}

/// The result of a recession sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Recession {
    /// The failures, in order.
    pub failures: Vec<RecessionFailure>,
    /// How the sequence ended.
    pub end: RecessionEnd,
    /// The last cohesion at which the cliff stood (Pa).
    pub final_cohesion: f64,
    /// Quasi-static states solved in all.
    pub states: u64,
    /// States skipped as elastic in all.
    pub skipped_states: u64,
}

/// Passes a campaign's events on to a recession's observer, and keeps the failures.
struct Observer<F> {
    observe: F,
    failures: Vec<RecessionFailure>,
}

impl<F: FnMut(RecessionEvent<'_>)> Sink<UniformWeathering> for Observer<F> {
    type Error = Infallible;

    fn state(&mut self, e: &StateEvent<'_>, w: &UniformWeathering) -> Result<(), Infallible> {
        (self.observe)(RecessionEvent::State {
            cohesion: w.cohesion,
            failure_index: e.failure_index,
            failed: e.failed,
        });
        Ok(())
    }

    fn onset(&mut self, failure: &Failure, sim: &Simulation) -> Result<(), Infallible> {
        (self.observe)(RecessionEvent::Onset { failure, sim });
        Ok(())
    }

    fn removed(&mut self, failure: &Failure, sim: &Simulation) -> Result<(), Infallible> {
        (self.observe)(RecessionEvent::Removed { failure, sim });
        self.failures.push(failure.clone());
        Ok(())
    }
}

impl RecessionParams {
    /// The campaign of these parameters: uniform weathering, failure by the crest index or
    /// by inadmissibility, the failed mass removed.
    pub fn campaign(&self) -> Campaign<UniformWeathering, (Inadmissibility, CrestIndex), Remove> {
        let search = match self.search {
            Search::Stepping { decrement } => campaign::Search::Stepping {
                decrement,
                floor: self.min_cohesion,
            },
            Search::Bisection { tolerance } => campaign::Search::Bisection {
                tolerance,
                floor: self.min_cohesion,
            },
        };
        let detector = CrestIndex::new(
            self.failure_index,
            self.height,
            self.top_level,
            self.level_tolerance,
        );
        Campaign::new(
            UniformWeathering::default(),
            (Inadmissibility::default(), detector),
            Remove {
                resurface: self.resurface,
            },
            search,
            self.start_cohesion,
        )
        .with_max_failures(self.max_failures)
    }
}

/// Runs the sequence of failures of a weathering-limited cliff from the simulation's current
/// state (usually unstressed: the first state at `start_cohesion` is then the geostatic one),
/// calling `observe` as it goes. See the module documentation; the run's work, dropped
/// trials included, is that of [`RecessionParams::campaign`]'s state.
pub fn recession(
    sim: &mut Simulation,
    params: &RecessionParams,
    observe: impl FnMut(RecessionEvent<'_>),
) -> Result<Recession, PfemError> {
    params.validate(sim)?;
    let mut campaign = params.campaign();
    let mut sink = Observer {
        observe,
        failures: Vec::new(),
    };
    let end = campaign.run(sim, &mut sink).map_err(|e| match e {
        CampaignError::Pfem(e) => e,
        CampaignError::Sink(never) => match never {},
    })?;
    let s = &campaign.state;
    Ok(Recession {
        failures: sink.failures,
        end: match end {
            End::MaxFailures => RecessionEnd::MaxFailures,
            End::Stable => RecessionEnd::Stable,
            End::Exhausted | End::Steps | End::Level | End::Sink => RecessionEnd::Exhausted,
            // The observer never pauses the campaign.
            End::Paused => unreachable!("the recession's observer does not pause"),
        },
        final_cohesion: s.level,
        states: s.total_states,
        skipped_states: s.total_skipped,
    })
}
