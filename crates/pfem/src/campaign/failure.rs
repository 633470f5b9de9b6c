//! The failure detection part: which states count as a failure of the body (paper
//! section 5, DESIGN.md §6).

use crate::error::{PfemError, StepFailure};
use crate::reduction::FailureCriterion;
use crate::simulation::Simulation;

/// A detector's judgement of a state that stood.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Judgement {
    /// The failure index reached, if the detector measures one.
    pub index: Option<f64>,
    /// The failure, if the state is one.
    pub failure: Option<FailureCriterion>,
}

/// Judges each state: a failure of the body, or not.
pub trait FailureDetector {
    /// Starts the search for the next failure on `sim` (the first state, or the body after
    /// a failure's mass was handled); `false` when nothing is left to measure a failure on.
    fn start(&mut self, _sim: &Simulation) -> bool {
        true
    }

    /// Judges a state that stood.
    fn stood(&mut self, _sim: &Simulation) -> Judgement {
        Judgement::default()
    }

    /// Judges a step that failed: the criterion if the error is a failure of the body, `None`
    /// if it is one of the run (which then stops).
    fn no_state(&self, _error: &PfemError) -> Option<FailureCriterion> {
        None
    }

    /// The point the detector measures on in `sim`, if any (the crest).
    fn crest(&self, _sim: &Simulation) -> Option<[f64; 2]> {
        None
    }

    /// Whether the detector can declare failures: a time-stepping search then keeps the
    /// state before each step, for the failure's mechanism.
    fn watches(&self) -> bool {
        true
    }
}

/// No failure detection: every step error stops the run.
impl FailureDetector for () {
    fn watches(&self) -> bool {
        false
    }
}

/// Two detectors at once: a failure if either says so (the first's index and criterion
/// first).
impl<A: FailureDetector, B: FailureDetector> FailureDetector for (A, B) {
    fn start(&mut self, sim: &Simulation) -> bool {
        let a = self.0.start(sim);
        let b = self.1.start(sim);
        a && b
    }

    fn stood(&mut self, sim: &Simulation) -> Judgement {
        let a = self.0.stood(sim);
        let b = self.1.stood(sim);
        Judgement {
            index: a.index.or(b.index),
            failure: a.failure.or(b.failure),
        }
    }

    fn no_state(&self, error: &PfemError) -> Option<FailureCriterion> {
        self.0.no_state(error).or_else(|| self.1.no_state(error))
    }

    fn crest(&self, sim: &Simulation) -> Option<[f64; 2]> {
        self.0.crest(sim).or_else(|| self.1.crest(sim))
    }

    fn watches(&self) -> bool {
        self.0.watches() || self.1.watches()
    }
}

/// The friction fixed point's mismatch μ|slip − ŝ| over the particle's spacing from which a
/// quasi-static state whose fixed point did not converge counts as sliding
/// ([`FailureCriterion::Sliding`]): a hundred times the default `slip_tolerance` (10⁻³;
/// the threshold does not follow a scene's own). Below it, the fixed point converges slowly
/// and the state is an error of the run.
pub const SLIDING_MISMATCH: f64 = 0.1;

/// A failure when no statically admissible state exists (the program is infeasible), when
/// the step would turn the mesh inside out (a mechanism too large to mesh), or when a
/// quasi-static state's contacts keep sliding (its friction fixed point ends with
/// μ|slip − ŝ| of at least `sliding_mismatch` of a spacing; by default a tenth,
/// [`SLIDING_MISMATCH`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inadmissibility {
    /// The mismatch μ|slip − ŝ| over the particle's spacing from which a quasi-static state
    /// whose friction fixed point did not converge counts as sliding. 0 counts every such
    /// state: the event clock's, where a body that has just come to rest and finds no
    /// equilibrium has not settled, and its motion goes on.
    pub sliding_mismatch: f64,
}

impl Default for Inadmissibility {
    fn default() -> Self {
        Self {
            sliding_mismatch: SLIDING_MISMATCH,
        }
    }
}

impl Inadmissibility {
    /// The detector of the event clock: every quasi-static state whose friction fixed point
    /// does not converge slides (the motion goes on from it).
    pub fn unsettled() -> Self {
        Self {
            sliding_mismatch: 0.0,
        }
    }
}

impl FailureDetector for Inadmissibility {
    fn no_state(&self, error: &PfemError) -> Option<FailureCriterion> {
        match error {
            PfemError::StepFailed {
                reason: StepFailure::Solver(status),
                ..
            } if status.is_infeasible() => {
                Some(FailureCriterion::NoAdmissibleState { status: *status })
            }
            PfemError::StepFailed {
                reason:
                    StepFailure::Friction {
                        mismatch, relative, ..
                    },
                quasi_static: true,
                ..
            } if *relative >= self.sliding_mismatch => Some(FailureCriterion::Sliding {
                mismatch: *mismatch,
                relative: *relative,
            }),
            PfemError::StepFailed {
                reason: StepFailure::InvertedTriangle { triangle },
                ..
            } => Some(FailureCriterion::MeshInverted {
                triangle: *triangle,
            }),
            _ => None,
        }
    }
}

/// The failure index I = d_crest / H (paper section 5): the horizontal displacement of the
/// crest since the first state that stood in the search, over the cliff height; a failure
/// at I ≥ `failure_index`. The crest is the free-surface particle on the top level that
/// lies furthest towards −x (the cliff faces −x), chosen afresh for each search.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CrestIndex {
    /// The threshold I_failure (paper: 3.5 × 10⁻³).
    pub failure_index: f64,
    /// The cliff height H (m).
    pub height: f64,
    /// The undisturbed top level (m).
    pub top_level: f64,
    /// Particles within this distance (m) of the top level count as on it.
    pub level_tolerance: f64,
    /// The crest particle of the search under way.
    pub crest: Option<usize>,
    /// The crest's x in the search's first standing state (m).
    pub reference: Option<f64>,
}

impl CrestIndex {
    /// A detector of threshold `failure_index` on a cliff of `height` whose top lies at
    /// `top_level` (± `level_tolerance`).
    pub fn new(failure_index: f64, height: f64, top_level: f64, level_tolerance: f64) -> Self {
        Self {
            failure_index,
            height,
            top_level,
            level_tolerance,
            crest: None,
            reference: None,
        }
    }

    /// The crest particle of `sim`, if a free-surface particle lies on the top level.
    pub fn crest_particle(&self, sim: &Simulation) -> Option<usize> {
        crate::reduction::crest_particle(sim, self.top_level, self.level_tolerance)
    }
}

impl FailureDetector for CrestIndex {
    fn start(&mut self, sim: &Simulation) -> bool {
        self.crest = self.crest_particle(sim);
        self.reference = None;
        self.crest.is_some()
    }

    fn stood(&mut self, sim: &Simulation) -> Judgement {
        let Some(k) = self.crest else {
            return Judgement::default();
        };
        let x = sim.particles().position[k][0];
        let reference = *self.reference.get_or_insert(x);
        let index = (x - reference).abs() / self.height;
        Judgement {
            index: Some(index),
            failure: (index >= self.failure_index)
                .then_some(FailureCriterion::Displacement { index }),
        }
    }

    fn crest(&self, sim: &Simulation) -> Option<[f64; 2]> {
        self.crest_particle(sim)
            .map(|k| sim.particles().position[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn friction_failure(relative: f64, quasi_static: bool) -> PfemError {
        PfemError::StepFailed {
            time: 0.0,
            dt: 0.01,
            halvings: 0,
            quasi_static,
            reason: StepFailure::Friction {
                iterations: 10,
                mismatch: 2.0 * relative,
                relative,
            },
        }
    }

    /// A quasi-static state whose friction fixed point ends with μ|slip − ŝ| of a tenth of a
    /// spacing or more slides; one nearer, or a time step that did not converge, is an error
    /// of the run.
    #[test]
    fn a_quasi_static_state_slides_when_its_slip_runs_a_tenth_of_a_spacing_away() {
        let d = Inadmissibility::default();
        assert_eq!(
            d.no_state(&friction_failure(0.92, true)),
            Some(FailureCriterion::Sliding {
                mismatch: 1.84,
                relative: 0.92
            })
        );
        assert!(matches!(
            d.no_state(&friction_failure(SLIDING_MISMATCH, true)),
            Some(FailureCriterion::Sliding { .. })
        ));
        assert_eq!(d.no_state(&friction_failure(0.099, true)), None);
        assert_eq!(d.no_state(&friction_failure(0.92, false)), None);
        // The event clock's: any quasi-static state that did not converge.
        let e = Inadmissibility::unsettled();
        assert!(matches!(
            e.no_state(&friction_failure(0.0079, true)),
            Some(FailureCriterion::Sliding { .. })
        ));
        assert_eq!(e.no_state(&friction_failure(0.92, false)), None);
    }
}
