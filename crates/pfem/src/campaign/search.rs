//! The search part: which states a campaign solves, one strategy each.

use super::{Campaign, CampaignError, Debris, End, FailureDetector, Found, Next, Sink};
use super::{StateEvent, Weathering};
use crate::reduction::{FailureCriterion, collapse_mechanism};
use crate::simulation::{RunStats, Simulation};

/// How a campaign chooses its states.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Search {
    /// `count` time steps of the simulation's Δt, the weathering advanced over each.
    Steps {
        /// The number of steps.
        count: u64,
    },
    /// One quasi-static state per strength decrement, as in the paper's section 5: level
    /// c_k = c_start − k Δc down to `floor`. States in which every particle would stay
    /// elastic are skipped exactly: lowering c changes nothing while the current stress lies
    /// strictly inside every yield surface at the next level (the step from an equilibrated
    /// state with unchanged loads and an admissible elastic predictor is Δu = 0), so the
    /// search jumps to the first decrement at which some particle reaches its yield surface
    /// ([`Weathering::elastic_above`]). The skipped states are counted.
    Stepping {
        /// The decrement Δc of the level (Pa), > 0.
        decrement: f64,
        /// The lowest level (Pa): the body stands there, the campaign ends.
        floor: f64,
    },
    /// Bisection of the level between one at which the body stands and one at which it
    /// fails, to `tolerance`. The first state of a search (not yet solved: after a removal
    /// the body must first find its new equilibrium) is the top of the bracket; if it
    /// stands it becomes the base, and every trial is one step from that base on a clone.
    /// Trials do not advance the base, so the bracket is exact, and the onset is a step from
    /// it.
    Bisection {
        /// The width of the final bracket (Pa), > 0.
        tolerance: f64,
        /// The bottom of the first bracket (Pa): if the body stands there, the campaign ends.
        floor: f64,
    },
    /// The event clock of a weathering front, the limit κ → 0 ([`crate::front::ClockMode::Event`]).
    /// While the body stands, a weathering phase is a sequence of quasi-static states that
    /// raise the level (the front's real time) by `increment`, taking no simulated time;
    /// the first state of the phase re-equilibrates the body at the level it stands at.
    /// The first state that fails (the detector's verdict: no admissible state, contacts
    /// that keep sliding, or its index past its threshold) is bracketed by bisection to
    /// `tolerance`, every trial one state from the last kept state on a clone, as
    /// [`Search::Bisection`] brackets c. The motion then
    /// starts from the highest level that stood (its state), the weathering written at the
    /// top of the bracket, just past it: time steps of Δt until the weathering sees the
    /// motion end, and a new weathering phase.
    Event {
        /// The rise of the level between quasi-static states, > 0 (s of real time for a
        /// front: the step in its depth over v_front).
        increment: f64,
        /// The width of the final bracket of an onset, > 0 (same units).
        tolerance: f64,
        /// The campaign ends at this level ([`End::Level`]).
        until: f64,
        /// The campaign ends after this many time steps of motion ([`End::Steps`]).
        count: u64,
    },
}

/// How many motions in a row the event clock starts, by default, from the first state of a
/// weathering phase (at the level the last motion came to rest at, the front not advanced by
/// a quasi-static state in between) before a failure of that first state stops the run
/// ([`Campaign::with_max_restarts`]). A state that fails again and again while the body
/// stands still would otherwise alternate for ever with motions that end at once (each at
/// least the quiet time, 20 steps by default). A landslide that sets off the next as it comes
/// to rest is a restart too: the 2.5 m wall sweep chains up to three, so the limit is far
/// above any chain seen, and a loop costs a few thousand steps before it stops.
pub const MAX_RESTARTS: u32 = 100;

/// A trial's verdict: the state stood (with the detector's index), or a failure.
enum Verdict {
    Stood {
        report: crate::StepReport,
        index: Option<f64>,
    },
    /// The state failed; `stood` whether a state exists (the failing one).
    Failed {
        criterion: FailureCriterion,
        index: Option<f64>,
        stood: bool,
    },
}

impl<W: Weathering, F: FailureDetector, D: Debris> Campaign<W, F, D> {
    /// Phases 1-3 of one state at `level`: weathers `sim` to it, steps and judges.
    fn trial(&mut self, sim: &mut Simulation, level: f64) -> Result<Verdict, crate::PfemError> {
        self.weathering.weather_to(sim, level)?;
        let result = sim.step();
        self.judge(sim, result)
    }

    /// Phase 3: the detector's verdict on a step's result. A failed step that the detector
    /// does not take for a failure of the body is an error.
    fn judge(
        &mut self,
        sim: &Simulation,
        result: Result<crate::StepReport, crate::PfemError>,
    ) -> Result<Verdict, crate::PfemError> {
        match result {
            Ok(report) => {
                let j = self.detector.stood(sim);
                Ok(match j.failure {
                    Some(criterion) => Verdict::Failed {
                        criterion,
                        index: j.index,
                        stood: true,
                    },
                    None => Verdict::Stood {
                        report,
                        index: j.index,
                    },
                })
            }
            Err(e) => match self.detector.no_state(&e) {
                Some(criterion) => Ok(Verdict::Failed {
                    criterion,
                    index: None,
                    stood: false,
                }),
                None => Err(e),
            },
        }
    }

    /// Tells the sink of a state that the run does not keep.
    fn emit_dropped<K: Sink<W>>(
        &self,
        sink: &mut K,
        sim: &Simulation,
        failure_index: Option<f64>,
        failed: bool,
    ) -> Result<(), CampaignError<K::Error>> {
        let event = StateEvent {
            sim,
            report: None,
            failure_index,
            failed,
            kept: false,
            last: false,
            change: None,
        };
        sink.state(&event, &self.weathering)
            .map_err(CampaignError::Sink)
    }

    /// The start of a time step of a stepping search: `None` once `count` steps are taken,
    /// otherwise Δt, with the weathering advanced over it.
    fn advance_step<E>(
        &mut self,
        sim: &mut Simulation,
        count: u64,
    ) -> Result<Option<f64>, CampaignError<E>> {
        if self.state.steps >= count {
            return Ok(None);
        }
        let dt = sim.params().step.dt;
        self.weathering.advance(sim, dt)?;
        Ok(Some(dt))
    }

    /// [`Search::Steps`]: one time step, the weathering advanced over it.
    pub(super) fn next_step<E>(
        &mut self,
        sim: &mut Simulation,
        count: u64,
    ) -> Result<Next, CampaignError<E>> {
        let Some(dt) = self.advance_step(sim, count)? else {
            return Ok(Next::End(End::Steps));
        };
        let before = self.detector.watches().then(|| sim.clone());
        let result = sim.step();
        let verdict = self.judge(sim, result)?;
        self.state.steps += 1;
        let last = self.state.steps >= count;
        match verdict {
            Verdict::Stood { report, index } => Ok(Next::Kept {
                change: self.weathering.observe(sim, dt),
                report,
                failure_index: index,
                last,
                end: last.then_some(End::Steps),
            }),
            Verdict::Failed {
                criterion, stood, ..
            } => {
                let Some(before) = before else {
                    return Err(crate::error::invalid(
                        "detector",
                        "declares a failure but does not watch the steps",
                    )
                    .into());
                };
                let failing = stood.then(|| sim.clone());
                Ok(Next::Failed(Box::new(self.found(
                    sim,
                    before,
                    failing,
                    sim.time(),
                    criterion,
                    false,
                )?)))
            }
        }
    }

    /// [`Search::Stepping`]: the next state down by Δc, the elastic ones skipped.
    pub(super) fn next_stepping<K: Sink<W>>(
        &mut self,
        sim: &mut Simulation,
        decrement: f64,
        floor: f64,
        sink: &mut K,
    ) -> Result<Next, CampaignError<K::Error>> {
        if !self.state.first {
            let target = self.weathering.elastic_above(sim).max(floor);
            let s = &mut self.state;
            if s.next_level > target {
                // The states c_next, c_next − Δc, … above the target are all the current
                // state; the first at or below it, c_next − k Δc with
                // k = ⌈(c_next − target) / Δc⌉, is the next one that can differ.
                let k = ((s.next_level - target) / decrement).ceil();
                if k >= 1.0 && k.is_finite() {
                    s.next_level -= k * decrement;
                    s.skipped += k as u64;
                }
            }
        }
        self.state.first = false;
        let c = self.state.next_level.max(floor);
        let before = sim.clone();
        self.state.states += 1;
        match self.trial(sim, c)? {
            Verdict::Failed {
                criterion,
                index,
                stood,
            } => {
                self.emit_dropped(sink, sim, index, true)?;
                let failing = stood.then(|| sim.clone());
                Ok(Next::Failed(Box::new(
                    self.found(sim, before, failing, c, criterion, true)?,
                )))
            }
            Verdict::Stood { report, index } => {
                self.state.next_level = c - decrement;
                if !(self.state.next_level < c) {
                    // A decrement below the float spacing of c: the next state would be this
                    // one.
                    return Err(crate::error::invalid(
                        "search.decrement",
                        format!("{decrement:e} Pa does not lower the cohesion {c:e} Pa"),
                    )
                    .into());
                }
                let end = (c <= floor).then(|| {
                    self.state.level = floor;
                    End::Stable
                });
                Ok(Next::kept(report, index, end))
            }
        }
    }

    /// One bisection trial at `level` from `base`, on a clone: `Ok(clone)` if it stands,
    /// `Err(candidate)` if it fails. `keep` if a state that stands becomes the run's; the
    /// work of a trial whose state is dropped is counted as dropped (that of a failing
    /// state when a better candidate replaces it).
    fn decide<K: Sink<W>>(
        &mut self,
        base: &Simulation,
        level: f64,
        keep: bool,
        sink: &mut K,
    ) -> Result<Result<Standing, Candidate>, CampaignError<K::Error>> {
        let mut t = base.clone();
        self.state.states += 1;
        match self.trial(&mut t, level)? {
            Verdict::Stood { report, index } => {
                if !keep {
                    self.drop_work(&t, base);
                    self.emit_dropped(sink, &t, index, false)?;
                }
                Ok(Ok(Standing {
                    sim: t,
                    report,
                    index,
                }))
            }
            Verdict::Failed {
                criterion,
                index,
                stood,
            } => {
                if !stood {
                    self.drop_work(&t, base);
                }
                self.emit_dropped(sink, &t, index, true)?;
                Ok(Err(Candidate {
                    level,
                    failing: stood.then_some(t),
                    criterion,
                }))
            }
        }
    }

    /// Counts the work `t` did since `base` as dropped (its steps excepted: trials are not
    /// steps of the run).
    fn drop_work(&mut self, t: &Simulation, base: &Simulation) {
        let w = t.stats().since(base.stats());
        self.state.extra_work = self.state.extra_work.plus(&RunStats {
            steps: 0,
            retried_steps: 0,
            ..w
        });
    }

    /// [`Search::Bisection`]: the top of the bracket (the base), or the whole bisection.
    pub(super) fn next_bisection<K: Sink<W>>(
        &mut self,
        sim: &mut Simulation,
        tolerance: f64,
        floor: f64,
        sink: &mut K,
    ) -> Result<Next, CampaignError<K::Error>> {
        let c_high = self.state.level;
        let top = !self.state.bracketed;
        // The top of the bracket, then the bottom (the floor: if the body stands there, the
        // campaign is over).
        let mut fail = match self.decide(sim, if top { c_high } else { floor }, true, sink)? {
            Ok(s) => {
                *sim = s.sim;
                self.state.bracketed = true;
                if !top {
                    self.state.level = floor;
                }
                return Ok(Next::kept(s.report, s.index, (!top).then_some(End::Stable)));
            }
            Err(cand) => cand,
        };
        let mut stand = c_high;
        while !top && (stand - fail.level).abs() > tolerance {
            // The bracket cannot shrink below the float spacing: stop there rather than try
            // the same level again.
            let Some(mid) = midpoint_between(fail.level, stand) else {
                break;
            };
            match self.decide(sim, mid, false, sink)? {
                Ok(_) => stand = mid,
                Err(cand) => {
                    if let Some(t) = &fail.failing {
                        self.drop_work(t, sim);
                    }
                    fail = cand;
                }
            }
        }
        // The candidate's step is on the onset's own counters, but it is not a step of the
        // run.
        if let Some(t) = &fail.failing {
            self.state.trial_steps += t.stats().steps - sim.stats().steps;
        }
        let before = sim.clone();
        let found = self.found(sim, before, fail.failing, fail.level, fail.criterion, true)?;
        Ok(Next::Failed(Box::new(found)))
    }

    /// The failure at `level` as a [`Found`]: `stood` is the state the failing step started
    /// from, `failing` the failed state itself (`None` for a collapse, whose mechanism is
    /// then solved for from `stood`, weathered to `level` first if `weather`). The work of the run's `sim` since `stood` (a failed
    /// attempt) is counted as dropped when the onset is `stood`.
    fn found(
        &mut self,
        sim: &Simulation,
        mut stood: Simulation,
        failing: Option<Simulation>,
        level: f64,
        criterion: FailureCriterion,
        weather: bool,
    ) -> Result<Found, crate::PfemError> {
        match failing {
            Some(f) => {
                let (mechanism, plastic_increment) = change_from(&f, &stood);
                Ok(Found {
                    sim: f,
                    level,
                    criterion,
                    mechanism,
                    plastic_increment,
                })
            }
            None => {
                self.drop_work(sim, &stood);
                if weather {
                    self.weathering.weather_to(&mut stood, level)?;
                }
                let (mechanism, plastic_increment) = self.collapse(&stood)?;
                Ok(Found {
                    sim: stood,
                    level,
                    criterion,
                    mechanism,
                    plastic_increment,
                })
            }
        }
    }

    /// The collapse mechanism of `sim` and no plastic increment, its work counted as
    /// dropped.
    fn collapse(&mut self, sim: &Simulation) -> Result<Change, crate::PfemError> {
        let (mechanism, work) = collapse_mechanism(sim)?;
        self.state.extra_work = self.state.extra_work.plus(&work);
        let n = mechanism.len();
        Ok((mechanism, vec![0.0; n]))
    }
}

/// A failure's mechanism (each particle's displacement) and plastic strain increment.
type Change = (Vec<[f64; 2]>, Vec<f64>);

/// The displacement and plastic strain increment of each particle of `f` from `base`.
fn change_from(f: &Simulation, base: &Simulation) -> Change {
    let (p, q) = (f.particles(), base.particles());
    let mechanism = p.position.iter().zip(&q.position);
    let plastic = p.plastic_strain.iter().zip(&q.plastic_strain);
    (
        mechanism.map(|(x, y)| [x[0] - y[0], x[1] - y[1]]).collect(),
        plastic.map(|(a, b)| a - b).collect(),
    )
}

impl<W: Weathering, F: FailureDetector, D: Debris> Campaign<W, F, D> {
    /// One quasi-static state at `level` from `sim` (on `sim` itself): weathers, solves and
    /// judges.
    fn quasi_static_trial(
        &mut self,
        sim: &mut Simulation,
        level: f64,
    ) -> Result<Verdict, crate::PfemError> {
        self.weathering.weather_to(sim, level)?;
        let result = sim.quasi_static_state();
        self.judge(sim, result)
    }

    /// [`Search::Event`]: a time step of the motion under way, the first state of a
    /// weathering phase, the next quasi-static state, or an onset bracketed.
    pub(super) fn next_event<K: Sink<W>>(
        &mut self,
        sim: &mut Simulation,
        sink: &mut K,
    ) -> Result<Next, CampaignError<K::Error>> {
        let Search::Event {
            increment,
            tolerance,
            until,
            count,
        } = self.search
        else {
            unreachable!("the event strategy runs for Search::Event only")
        };
        if self.weathering.in_motion() {
            return self.next_motion_step(sim, count);
        }
        let first = self.state.first;
        self.state.first = false;
        let level = if first {
            self.weathering.level()
        } else {
            self.state.next_level.min(until)
        };
        let base_level = if first { level } else { self.state.level };
        let before = sim.clone();
        self.state.states += 1;
        let verdict = self.quasi_static_trial(sim, level)?;
        // A phase's first state that fails starts the motion again at the level it came to
        // rest at; after `max_restarts` such motions in a row its failure stops the run.
        if first {
            if let Verdict::Failed { criterion, .. } = verdict {
                if self.state.restarts >= self.max_restarts {
                    // The run's state is the last good one.
                    *sim = before;
                    return Err(crate::PfemError::NoProgress {
                        level,
                        restarts: self.state.restarts,
                        criterion: format!("{criterion:?}"),
                    }
                    .into());
                }
                self.state.restarts += 1;
            } else {
                self.state.restarts = 0;
            }
        }
        match verdict {
            Verdict::Stood { report, index } => {
                self.weathering.keep_level(level)?;
                let next = level + increment;
                if !(next > level) {
                    return Err(crate::error::invalid(
                        "search.increment",
                        format!("{increment:e} does not raise the level {level:e}"),
                    )
                    .into());
                }
                let s = &mut self.state;
                s.level = level;
                s.next_level = next;
                let end = (level >= until).then_some(End::Level);
                Ok(Next::kept(report, index, end))
            }
            Verdict::Failed {
                criterion,
                index,
                stood,
            } => {
                self.emit_dropped(sink, sim, index, true)?;
                // The trial was made on the run's state: the bracket's trials start from the
                // state before it. A failing state that stood is the candidate (its work is
                // dropped with it); the work of one that left no state is dropped now.
                let failing = stood.then(|| sim.clone());
                if !stood {
                    self.drop_work(sim, &before);
                }
                *sim = before;
                let fail = Candidate {
                    level,
                    failing,
                    criterion,
                };
                let found = self.bracket_onset(sim, base_level, fail, tolerance, sink)?;
                Ok(Next::Failed(Box::new(found)))
            }
        }
    }

    /// A time step of the motion under way, the weathering advanced over it (by Δt of real
    /// time, as on the paused clock); the search ends with the motion.
    fn next_motion_step<E>(
        &mut self,
        sim: &mut Simulation,
        count: u64,
    ) -> Result<Next, CampaignError<E>> {
        let Some(dt) = self.advance_step(sim, count)? else {
            return Ok(Next::End(End::Steps));
        };
        let report = sim.step()?;
        self.state.steps += 1;
        let change = self.weathering.observe(sim, dt);
        if change == Some(crate::front::PhaseChange::MotionEnded) {
            // A new weathering phase: the detector takes its reference afresh.
            self.state.searching = false;
            self.state.close_search();
        }
        let last = self.state.steps >= count;
        Ok(Next::Kept {
            report,
            failure_index: None,
            change,
            last,
            end: last.then_some(End::Steps),
        })
    }

    /// Brackets an onset between `stand` (the level of `base`, which stood) and `fail.level`
    /// to `tolerance`, every trial one quasi-static state from `base` on a clone. The onset
    /// is the highest state that stood (`base` itself if no trial did), the weathering
    /// written at the top of the bracket and a motion started there; its mechanism is the
    /// failing state's displacement from `base`, or, where no state exists, the first
    /// motion step's from the onset.
    fn bracket_onset<K: Sink<W>>(
        &mut self,
        base: &Simulation,
        mut stand: f64,
        mut fail: Candidate,
        tolerance: f64,
        sink: &mut K,
    ) -> Result<Found, CampaignError<K::Error>> {
        let mut standing: Option<Simulation> = None;
        while fail.level - stand > tolerance {
            let Some(mid) = midpoint_between(stand, fail.level) else {
                break;
            };
            let mut t = base.clone();
            self.state.states += 1;
            match self.quasi_static_trial(&mut t, mid)? {
                Verdict::Stood { index, .. } => {
                    self.emit_dropped(sink, &t, index, false)?;
                    if let Some(old) = standing.replace(t) {
                        self.drop_work(&old, base);
                    }
                    stand = mid;
                }
                Verdict::Failed {
                    criterion,
                    index,
                    stood,
                } => {
                    self.emit_dropped(sink, &t, index, true)?;
                    if let Some(old) = &fail.failing {
                        self.drop_work(old, base);
                    }
                    if !stood {
                        self.drop_work(&t, base);
                    }
                    fail = Candidate {
                        level: mid,
                        failing: stood.then_some(t),
                        criterion,
                    };
                }
            }
        }
        let mut onset = standing.unwrap_or_else(|| base.clone());
        self.weathering.start_motion(&mut onset, fail.level)?;
        let (mechanism, plastic_increment) = match fail.failing {
            Some(f) => {
                self.drop_work(&f, base);
                change_from(&f, base)
            }
            None => self.collapse(&onset)?,
        };
        Ok(Found {
            sim: onset,
            level: fail.level,
            criterion: fail.criterion,
            mechanism,
            plastic_increment,
        })
    }
}

/// A bisection trial that stood: its state, report and index.
struct Standing {
    sim: Simulation,
    report: crate::StepReport,
    index: Option<f64>,
}

/// A failing trial kept by the bisection: its level, the failed state (`None` for a
/// collapse) and the criterion.
struct Candidate {
    level: f64,
    failing: Option<Simulation>,
    criterion: FailureCriterion,
}

/// The midpoint of `lo < hi`, when a number lies strictly between them; `None` when they are
/// neighbouring floats (or not ordered), so that a bisection cannot repeat a trial.
pub fn midpoint_between(lo: f64, hi: f64) -> Option<f64> {
    let mid = lo + 0.5 * (hi - lo);
    (lo < mid && mid < hi).then_some(mid)
}

#[cfg(test)]
mod tests {
    use super::midpoint_between;

    #[test]
    fn a_bisection_bracket_stops_at_the_float_spacing() {
        assert_eq!(midpoint_between(1.0, 3.0), Some(2.0));
        let c: f64 = 500.0e3;
        let next = f64::from_bits(c.to_bits() + 1);
        assert_eq!(midpoint_between(c, next), None);
        assert_eq!(midpoint_between(c, c), None);
        assert_eq!(midpoint_between(2.0, 1.0), None);
        // Halving a bracket of 1 Pa at 500 kPa ends in a few dozen steps.
        let (mut lo, mut hi, mut steps) = (c - 1.0, c, 0);
        while let Some(mid) = midpoint_between(lo, hi) {
            if steps % 2 == 0 {
                lo = mid
            } else {
                hi = mid
            }
            steps += 1;
            assert!(steps < 100, "the bracket never closes");
        }
        assert!(hi - lo <= 2.0 * f64::EPSILON * c);
    }
}
