//! The error type of talus-pfem.

use talus_conic::{ConicError, SolveStatus};

/// Errors from building or advancing a simulation.
#[derive(Debug, thiserror::Error)]
pub enum PfemError {
    /// An input value is out of its range; `field` names it.
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// The offending field or parameter.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The cone program could not be built or handed to the solver.
    #[error(transparent)]
    Conic(#[from] ConicError),
    /// The mesh could not be built.
    #[error(transparent)]
    Geometry(#[from] talus_geometry::GeometryError),
    /// The smoothing cells could not be built (e.g. an inverted triangle).
    #[error(transparent)]
    Smoothing(#[from] talus_smoothing::SmoothingError),
    /// A material parameter is invalid.
    #[error(transparent)]
    Material(#[from] talus_material::MaterialError),
    /// The event clock cannot go on: the first state of its weathering phase fails at the
    /// level its last motion came to rest at, after `restarts` motions in a row started
    /// again from it ([`crate::campaign::Campaign::with_max_restarts`]).
    #[error(
        "the weathering cannot go on from level {level:e}: its first state fails ({criterion}) \
         after {restarts} motions started again from it came to rest"
    )]
    NoProgress {
        /// The level (s of the front's real time).
        level: f64,
        /// The motions started from it in a row.
        restarts: u32,
        /// The failure criterion of its first state.
        criterion: String,
    },
    /// The step did not converge, even after the time step was halved `halvings` times.
    #[error(
        "step at t = {time} s did not converge with Δt = {dt} s after {halvings} halvings: {reason}"
    )]
    StepFailed {
        /// The simulated time at the start of the failed sub-step (s).
        time: f64,
        /// The smallest time step tried (s).
        dt: f64,
        /// The number of halvings tried.
        halvings: u32,
        /// Whether the step was quasi-static (a state of equilibrium, not a time step: its
        /// Δt only labels it, and it is never halved).
        quasi_static: bool,
        /// Why the last attempt failed.
        reason: StepFailure,
    },
}

/// Why an attempt at a step was not accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepFailure {
    /// The cone solver did not report `Solved`.
    Solver(SolveStatus),
    /// The step would turn a triangle of the (unremeshed) mesh inside out.
    InvertedTriangle {
        /// The triangle's index in the mesh.
        triangle: usize,
    },
    /// The friction fixed point (see `talus_pfem::step`) did not converge: after
    /// `iterations` solves the slip still differed from its estimate by `mismatch` metres
    /// (times μ).
    Friction {
        /// Solves tried.
        iterations: u32,
        /// The largest μ |slip − estimate| left (m).
        mismatch: f64,
        /// The largest μ |slip − estimate| over the spacing of the contact's particle: the
        /// fixed point's tolerance is `slip_tolerance` (10⁻³) of it.
        relative: f64,
    },
    /// The mean-stress fixed point of the fixed-pressure cones (see `talus_pfem::step`) did
    /// not converge: after `iterations` solves some yield radius at the estimated mean
    /// stress still differed from the radius at the solved one by `mismatch` of it.
    Pressure {
        /// Solves tried.
        iterations: u32,
        /// The largest relative mismatch left.
        mismatch: f64,
    },
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepFailure::Solver(status) => {
                write!(f, "{} ({status:?})", status_meaning(*status))
            }
            StepFailure::InvertedTriangle { triangle } => write!(
                f,
                "the step would turn triangle {triangle} inside out (the scene does not remesh)"
            ),
            StepFailure::Friction {
                iterations,
                mismatch,
                relative,
            } => write!(
                f,
                "the friction fixed point left a slip mismatch of {mismatch:.3e} m \
                 ({relative:.3e} of the particle's spacing) after {iterations} solves"
            ),
            StepFailure::Pressure {
                iterations,
                mismatch,
            } => write!(
                f,
                "the mean-stress fixed point left a yield-radius mismatch of {mismatch:.3e} after {iterations} solves"
            ),
        }
    }
}

/// What a solver status that stopped a step means for the run.
fn status_meaning(status: SolveStatus) -> &'static str {
    match status {
        SolveStatus::Solved => "the step was solved",
        SolveStatus::AlmostSolved => {
            "the solver reached only a reduced accuracy, which is not accepted as a solution"
        }
        SolveStatus::PrimalInfeasible | SolveStatus::AlmostPrimalInfeasible => {
            "no admissible state exists: the loads exceed what the bodies' strength and their \
             contacts can carry"
        }
        SolveStatus::DualInfeasible | SolveStatus::AlmostDualInfeasible => {
            "the step's program is unbounded: some part of the bodies can move without limit \
             (held by nothing)"
        }
        SolveStatus::MaxIterations => {
            "the solver did not converge within its iteration limit (solver.max_iterations)"
        }
        SolveStatus::MaxTime => "the solver ran out of time before converging",
        SolveStatus::NumericalError => {
            "the solver failed numerically (its linear systems could not be factorised)"
        }
        SolveStatus::InsufficientProgress => {
            "the solver stopped improving before it reached the requested accuracy \
             (solver.tolerance)"
        }
    }
}

/// Shorthand for an [`PfemError::InvalidInput`].
pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> PfemError {
    PfemError::InvalidInput {
        field: field.into(),
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_solver_status_is_said_in_words_with_the_raw_status_in_parentheses() {
        let e = PfemError::StepFailed {
            time: 1.5,
            dt: 0.01,
            halvings: 4,
            quasi_static: false,
            reason: StepFailure::Solver(SolveStatus::InsufficientProgress),
        };
        let m = e.to_string();
        assert!(
            m.ends_with(
                "the solver stopped improving before it reached the requested accuracy \
                 (solver.tolerance) (InsufficientProgress)"
            ),
            "{m}"
        );
        let m = StepFailure::Solver(SolveStatus::PrimalInfeasible).to_string();
        assert!(m.starts_with("no admissible state exists") && m.ends_with("(PrimalInfeasible)"));
    }
}
