//! Solving: Clarabel set up once per structure, its statuses mapped once to talus's own.

use std::time::Instant;

use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus};
use serde::{Deserialize, Serialize};

use crate::builder::{ConBlock, ConMeta, VarBlock, VarMeta};
use crate::structured::{self, IpmResult, Prepared};
use crate::{Backend, ConicError, Problem, Settings};

/// How a solve ended. Callers must match on it: only [`Solved`](SolveStatus::Solved) (and, if
/// the caller accepts reduced accuracy, [`AlmostSolved`](SolveStatus::AlmostSolved)) carries an
/// optimal point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SolveStatus {
    /// Optimal to the requested tolerances.
    Solved,
    /// Optimal to Clarabel's reduced tolerances only (by default gaps 5e-5, feasibility
    /// 1e-4): inaccurate.
    AlmostSolved,
    /// The constraints cannot be met; `z` holds a certificate (`Aᵀz = 0`, `bᵀz < 0`,
    /// `z ∈ K*`).
    PrimalInfeasible,
    /// The objective is unbounded below; `x` holds a certificate (`Px = 0`, `cᵀx < 0`,
    /// `−Ax ∈ K`).
    DualInfeasible,
    /// Primal infeasible to the reduced tolerances only.
    AlmostPrimalInfeasible,
    /// Dual infeasible to the reduced tolerances only.
    AlmostDualInfeasible,
    /// Stopped at [`Settings::max_iter`] without a solution or certificate.
    MaxIterations,
    /// Stopped at [`Settings::max_time`] without a solution or certificate.
    MaxTime,
    /// A numerical failure (e.g. in the KKT factorisation). Also reported, for completeness,
    /// if Clarabel ever returned a status this crate never asks for (unsolved, stopped by
    /// a callback).
    NumericalError,
    /// Stopped because the iterates no longer improved.
    InsufficientProgress,
}

impl SolveStatus {
    /// Maps Clarabel's status, exhaustively: a new Clarabel status fails to compile here.
    pub(crate) fn from_clarabel(status: SolverStatus) -> SolveStatus {
        match status {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => SolveStatus::PrimalInfeasible,
            SolverStatus::DualInfeasible => SolveStatus::DualInfeasible,
            SolverStatus::AlmostPrimalInfeasible => SolveStatus::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => SolveStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => SolveStatus::MaxIterations,
            SolverStatus::MaxTime => SolveStatus::MaxTime,
            SolverStatus::NumericalError => SolveStatus::NumericalError,
            SolverStatus::InsufficientProgress => SolveStatus::InsufficientProgress,
            // `solve` always runs the solver and installs no callback; neither can occur.
            SolverStatus::Unsolved | SolverStatus::CallbackTerminated => {
                SolveStatus::NumericalError
            }
        }
    }

    /// `true` for [`Solved`](SolveStatus::Solved) only.
    pub fn is_solved(self) -> bool {
        self == SolveStatus::Solved
    }

    /// `true` for [`Solved`](SolveStatus::Solved) and [`AlmostSolved`](SolveStatus::AlmostSolved):
    /// `x`, `z`, `s` are an (approximately) optimal point.
    pub fn has_solution(self) -> bool {
        matches!(self, SolveStatus::Solved | SolveStatus::AlmostSolved)
    }

    /// `true` for the four (almost) primal or dual infeasible statuses.
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            SolveStatus::PrimalInfeasible
                | SolveStatus::DualInfeasible
                | SolveStatus::AlmostPrimalInfeasible
                | SolveStatus::AlmostDualInfeasible
        )
    }
}

/// The result of one solve.
///
/// Sign conventions are those of [`ProblemBuilder`](crate::ProblemBuilder): `Ax + s = b`,
/// `s ∈ K`, `Px + c + Aᵀz = 0`. The dual `z` of an equality row is `−∂f*/∂b`, the negative
/// sensitivity of the optimal objective to that row's right-hand side; minimising `½x²`
/// subject to `x = b` gives `z = −b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How the solve ended. Read it before using anything else.
    pub status: SolveStatus,
    /// Primal variables, length `n` (a certificate if dual infeasible).
    pub x: Vec<f64>,
    /// Duals of the constraint rows, length `m` (a certificate if primal infeasible).
    pub z: Vec<f64>,
    /// Slacks `s = b − Ax ∈ K`, length `m`.
    pub s: Vec<f64>,
    /// Primal objective `½xᵀPx + cᵀx`; NaN for the infeasible statuses.
    pub objective: f64,
    /// Dual objective; NaN for the infeasible statuses.
    pub dual_objective: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Seconds spent setting up (copying, equilibrating, ordering the KKT system) for this
    /// solve: the solver's creation for its first solve, the data update for later ones.
    pub setup_time: f64,
    /// Seconds spent in the interior-point method (iterations and post-processing), setup
    /// excluded: `setup_time + solve_time` is the whole cost.
    pub solve_time: f64,
    /// Clarabel's final primal residual (relative).
    pub primal_residual: f64,
    /// Clarabel's final dual residual (relative).
    pub dual_residual: f64,
    /// The backend that produced this solution: [`Backend::Clarabel`] also when the
    /// structured backend was asked for and fell back.
    pub backend: Backend,
    /// Whether the structured backend was asked for and Clarabel solved the program again
    /// (a program without the block structure, or a structured solve that ended in anything
    /// but solved, a certificate of infeasibility or the caller's iteration or time limit).
    pub fallback: bool,
    /// The structured solve's status when it fell back; `None` if it did not run or did not
    /// fall back. A program without the structure gives `None` too.
    pub structured_status: Option<SolveStatus>,
    /// Seconds in factorisations of the Newton system (structured backend; 0 for Clarabel,
    /// whose factorisations are inside `solve_time`).
    pub factor_time: f64,
    /// Factorisations of the Newton system (structured backend; 0 for Clarabel).
    pub factorizations: u32,
    /// Seconds in solves with the factors, refinement included (structured backend; 0 for
    /// Clarabel).
    pub kkt_solve_time: f64,
    /// Iterative-refinement steps over the solves with the factors (structured backend; 0
    /// for Clarabel).
    pub refinements: u32,
    /// Entries of the Cholesky factor of the reduced system (structured backend through
    /// [`solve`]; 0 otherwise).
    pub factor_nnz: usize,
    /// How the interior-point method started ([`solve_from`]; always
    /// [`StartUse::Cold`] for Clarabel, also when the structured backend fell back to it:
    /// [`Solution::structured_status`] then says how the structured attempt ended).
    pub start: StartUse,
}

/// A point to start the structured backend's interior-point method from: the solution of
/// an earlier program with the same variables and rows, in that program's own units (as
/// [`Solution`] gives them). The next program of a sequence that changes a little from one
/// to the next (the steps of a simulation, a fixed point, a bisection) then needs fewer
/// iterations. A start is only a start: the solve meets the same tolerances from it, and
/// a start of the wrong sizes is ignored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// Primal variables.
    pub x: Vec<f64>,
    /// Slacks.
    pub s: Vec<f64>,
    /// Duals.
    pub z: Vec<f64>,
}

impl Start {
    /// The start that `solution` gives: its point if it is solved, else `None` (a
    /// certificate or an unfinished iterate is no start).
    pub fn of(solution: &Solution) -> Option<Start> {
        (solution.status == SolveStatus::Solved).then(|| Start {
            x: solution.x.clone(),
            s: solution.s.clone(),
            z: solution.z.clone(),
        })
    }
}

/// How a structured solve started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StartUse {
    /// From the cold start (Clarabel's default point), as every Clarabel solve does.
    #[default]
    Cold,
    /// From the caller's [`Start`].
    Warm,
    /// From the caller's [`Start`], which ended in something other than solved; the
    /// program was then solved again from the cold start, whose result this is.
    WarmDiscarded,
}

impl Solution {
    /// The primal values of a variable block.
    ///
    /// # Panics
    /// If the handle is from a problem with fewer variables (a programming error, as with
    /// slice indexing).
    pub fn primal(&self, v: VarBlock) -> &[f64] {
        &self.x[v.range()]
    }

    /// The duals `z` of a constraint block.
    ///
    /// # Panics
    /// If the handle is from a problem with fewer rows.
    pub fn dual(&self, c: ConBlock) -> &[f64] {
        &self.z[c.range()]
    }

    /// The slacks `s = b − Ax` of a constraint block.
    ///
    /// # Panics
    /// If the handle is from a problem with fewer rows.
    pub fn slack(&self, c: ConBlock) -> &[f64] {
        &self.s[c.range()]
    }
}

/// What must not change between the problem a [`Solver`] was set up for and an update.
#[derive(Debug, Clone)]
struct Structure {
    vars: Vec<VarMeta>,
    cons: Vec<ConMeta>,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
}

impl Structure {
    fn of(problem: &Problem) -> Self {
        Structure {
            vars: problem.vars.clone(),
            cons: problem.cons.clone(),
            p_colptr: problem.p.colptr.clone(),
            p_rowval: problem.p.rowval.clone(),
            a_colptr: problem.a.colptr.clone(),
            a_rowval: problem.a.rowval.clone(),
        }
    }

    fn difference(&self, problem: &Problem) -> Option<&'static str> {
        if self.vars != problem.vars {
            Some("the variable blocks differ")
        } else if self.cons != problem.cons {
            Some("the constraint blocks (or their cones) differ")
        } else if self.p_colptr != problem.p.colptr || self.p_rowval != problem.p.rowval {
            Some("the sparsity pattern of P differs")
        } else if self.a_colptr != problem.a.colptr || self.a_rowval != problem.a.rowval {
            Some("the sparsity pattern of A differs")
        } else {
            None
        }
    }
}

/// A Clarabel solver set up for one problem structure, which can be re-solved after its
/// numeric values are replaced by those of a problem of the same structure
/// ([`update`](Solver::update)), reusing the KKT system's symbolic analysis.
pub struct Solver {
    inner: Inner,
    structure: Structure,
    pending_setup_time: f64,
}

enum Inner {
    Clarabel(Box<DefaultSolver<f64>>),
    Structured {
        problem: Box<Problem>,
        settings: Box<Settings>,
        prepared: Option<Box<Prepared>>,
    },
}

impl std::fmt::Debug for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field(
                "variables",
                &self
                    .structure
                    .vars
                    .iter()
                    .map(|v| v.handle.len)
                    .sum::<usize>(),
            )
            .field(
                "rows",
                &self
                    .structure
                    .cons
                    .iter()
                    .map(|c| c.handle.len)
                    .sum::<usize>(),
            )
            .finish_non_exhaustive()
    }
}

impl Solver {
    /// Validates `settings` and sets the backend up for `problem`: Clarabel copies the data,
    /// equilibrates them and analyses the KKT system's sparsity; the structured backend finds
    /// the blocks and analyses the reduced system (a program without the structure is set up
    /// for the fallback to Clarabel at its first solve).
    pub fn new(problem: &Problem, settings: &Settings) -> Result<Self, ConicError> {
        let start = Instant::now();
        let inner = match settings.backend {
            Backend::Clarabel => Inner::Clarabel(Box::new(clarabel_solver(problem, settings)?)),
            Backend::Structured => {
                settings.validate()?;
                Inner::Structured {
                    problem: Box::new(problem.clone()),
                    settings: Box::new(settings.clone()),
                    prepared: Prepared::new(problem, settings).ok().map(Box::new),
                }
            }
        };
        Ok(Solver {
            inner,
            structure: Structure::of(problem),
            pending_setup_time: start.elapsed().as_secs_f64(),
        })
    }

    /// Replaces all numeric data (`P`, `c`, `A`, `b`) by those of `problem`, which must have
    /// the structure the solver was set up with (same blocks, cones and sparsity patterns;
    /// see [`Problem::same_structure`]). Clarabel's equilibration keeps the scaling computed
    /// at setup; the structured backend equilibrates each solve's data afresh.
    pub fn update(&mut self, problem: &Problem) -> Result<(), ConicError> {
        if let Some(what) = self.structure.difference(problem) {
            return Err(ConicError::StructureChanged(what.to_owned()));
        }
        let start = Instant::now();
        match &mut self.inner {
            Inner::Clarabel(inner) => {
                inner.update_data(&problem.p.nzval, &problem.c, &problem.a.nzval, &problem.b)?
            }
            Inner::Structured { problem: p, .. } => **p = problem.clone(),
        }
        self.pending_setup_time += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Runs the interior-point method on the current data.
    pub fn solve(&mut self) -> Solution {
        let setup_time = std::mem::take(&mut self.pending_setup_time);
        match &mut self.inner {
            Inner::Clarabel(inner) => {
                let mut sol = run_clarabel(inner);
                sol.setup_time += setup_time;
                sol
            }
            Inner::Structured {
                problem,
                settings,
                prepared,
            } => {
                let attempt = prepared.as_mut().map(|p| {
                    let t0 = Instant::now();
                    let (r, _) = p.solve(problem, settings, None);
                    (r, t0.elapsed().as_secs_f64())
                });
                let mut sol = accept_or_fall_back(problem, settings, attempt);
                sol.setup_time += setup_time;
                sol
            }
        }
    }
}

fn clarabel_solver(
    problem: &Problem,
    settings: &Settings,
) -> Result<DefaultSolver<f64>, ConicError> {
    let clarabel_settings = settings.to_clarabel()?;
    Ok(DefaultSolver::new(
        &problem.p,
        &problem.c,
        &problem.a,
        &problem.b,
        &problem.cones,
        clarabel_settings,
    )?)
}

fn run_clarabel(inner: &mut DefaultSolver<f64>) -> Solution {
    let start = Instant::now();
    inner.solve();
    // Clarabel's own `solve_time` also counts its setup; time the iterations here.
    let solve_time = start.elapsed().as_secs_f64();
    let sol = &inner.solution;
    Solution {
        status: SolveStatus::from_clarabel(sol.status),
        x: sol.x.clone(),
        z: sol.z.clone(),
        s: sol.s.clone(),
        objective: sol.obj_val,
        dual_objective: sol.obj_val_dual,
        iterations: sol.iterations,
        setup_time: 0.0,
        solve_time,
        primal_residual: sol.r_prim,
        dual_residual: sol.r_dual,
        backend: Backend::Clarabel,
        fallback: false,
        structured_status: None,
        factor_time: 0.0,
        factorizations: 0,
        kkt_solve_time: 0.0,
        refinements: 0,
        factor_nnz: 0,
        start: StartUse::Cold,
    }
}

/// A structured result that is solved or a certificate stands, and so does one stopped by
/// the caller's own limits (`max_iter`, `max_time`: Clarabel takes the same iterations, and
/// a second solve would break a time limit); anything else (or no attempt, for a program
/// without the structure) is solved again by Clarabel.
fn accept_or_fall_back(
    problem: &Problem,
    settings: &Settings,
    attempt: Option<(IpmResult, f64)>,
) -> Solution {
    if let Some((r, time)) = &attempt
        && matches!(
            r.status,
            SolveStatus::Solved
                | SolveStatus::PrimalInfeasible
                | SolveStatus::DualInfeasible
                | SolveStatus::MaxIterations
                | SolveStatus::MaxTime
        )
    {
        return Solution {
            status: r.status,
            x: r.x.clone(),
            z: r.z.clone(),
            s: r.s.clone(),
            objective: r.objective,
            dual_objective: r.dual_objective,
            iterations: r.iterations,
            setup_time: 0.0,
            solve_time: *time,
            primal_residual: r.primal_residual,
            dual_residual: r.dual_residual,
            backend: Backend::Structured,
            fallback: false,
            structured_status: None,
            factor_time: r.factor_time,
            factorizations: r.factorizations,
            kkt_solve_time: r.kkt_solve_time,
            refinements: r.refinements,
            factor_nnz: 0,
            start: StartUse::Cold,
        };
    }
    let start = Instant::now();
    let mut sol = match clarabel_solver(problem, settings) {
        Ok(mut inner) => run_clarabel(&mut inner),
        Err(e) => unreachable!("settings validated before: {e}"),
    };
    sol.setup_time = start.elapsed().as_secs_f64() - sol.solve_time;
    sol.fallback = true;
    if let Some((r, time)) = attempt {
        sol.structured_status = Some(r.status);
        sol.solve_time += time;
        sol.iterations += r.iterations;
        sol.factor_time = r.factor_time;
        sol.factorizations = r.factorizations;
        sol.kkt_solve_time = r.kkt_solve_time;
        sol.refinements = r.refinements;
    }
    sol
}

/// Solves `problem` once with `settings`.
///
/// Errors are bad settings or a setup Clarabel refuses; an infeasible, unbounded or
/// unfinished solve is a [`SolveStatus`] of the returned [`Solution`], never an error.
pub fn solve(problem: &Problem, settings: &Settings) -> Result<Solution, ConicError> {
    solve_from(problem, settings, None)
}

/// [`solve`] from `start`, the solution of an earlier program with the same variables and
/// rows, when the backend is the structured one and [`Settings::warm_start`] is on
/// (Clarabel has no warm start and ignores it). A warm solve that does not end solved is
/// run again from the cold start, so the statuses are the cold start's;
/// [`Solution::start`] says which start the result came from.
pub fn solve_from(
    problem: &Problem,
    settings: &Settings,
    start: Option<&Start>,
) -> Result<Solution, ConicError> {
    crate::capture::maybe_capture(problem);
    match settings.backend {
        Backend::Clarabel => Ok(Solver::new(problem, settings)?.solve()),
        Backend::Structured => {
            settings.validate()?;
            let t0 = Instant::now();
            let attempt = structured::solve(problem, settings, start).ok();
            let elapsed = t0.elapsed().as_secs_f64();
            let setup = attempt.as_ref().map_or(elapsed, |(_, c)| c.setup_time);
            let factor_nnz = attempt.as_ref().map_or(0, |(_, c)| c.factor_nnz);
            let start_use = attempt.as_ref().map_or(StartUse::Cold, |(_, c)| c.start);
            let mut sol = accept_or_fall_back(
                problem,
                settings,
                attempt.map(|(r, _)| (r, elapsed - setup)),
            );
            sol.setup_time += setup;
            sol.factor_nnz = factor_nnz;
            if !sol.fallback {
                sol.start = start_use;
            }
            Ok(sol)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_clarabel_status_maps_to_its_namesake() {
        let pairs = [
            (SolverStatus::Solved, SolveStatus::Solved),
            (SolverStatus::AlmostSolved, SolveStatus::AlmostSolved),
            (
                SolverStatus::PrimalInfeasible,
                SolveStatus::PrimalInfeasible,
            ),
            (SolverStatus::DualInfeasible, SolveStatus::DualInfeasible),
            (
                SolverStatus::AlmostPrimalInfeasible,
                SolveStatus::AlmostPrimalInfeasible,
            ),
            (
                SolverStatus::AlmostDualInfeasible,
                SolveStatus::AlmostDualInfeasible,
            ),
            (SolverStatus::MaxIterations, SolveStatus::MaxIterations),
            (SolverStatus::MaxTime, SolveStatus::MaxTime),
            (SolverStatus::NumericalError, SolveStatus::NumericalError),
            (
                SolverStatus::InsufficientProgress,
                SolveStatus::InsufficientProgress,
            ),
            (SolverStatus::Unsolved, SolveStatus::NumericalError),
            (
                SolverStatus::CallbackTerminated,
                SolveStatus::NumericalError,
            ),
        ];
        for (clarabel, ours) in pairs {
            assert_eq!(SolveStatus::from_clarabel(clarabel), ours, "{clarabel:?}");
        }
    }

    #[test]
    fn status_predicates_partition_as_documented() {
        use SolveStatus::*;
        let all = [
            Solved,
            AlmostSolved,
            PrimalInfeasible,
            DualInfeasible,
            AlmostPrimalInfeasible,
            AlmostDualInfeasible,
            MaxIterations,
            MaxTime,
            NumericalError,
            InsufficientProgress,
        ];
        for s in all {
            assert_eq!(s.is_solved(), s == Solved);
            assert_eq!(s.has_solution(), matches!(s, Solved | AlmostSolved));
            assert!(!(s.has_solution() && s.is_infeasible()));
        }
        assert_eq!(all.iter().filter(|s| s.is_infeasible()).count(), 4);
    }
}
