//! The structured backend: a primal-dual interior-point method for programs whose
//! variables fall into small blocks coupled only by equality rows.
//!
//! Such a program (talus's step programs are one: a node's stress, a momentum, a contact's
//! pair of forces) has `P` block diagonal and each cone inside one block. Each Newton system
//! of the interior-point method then reduces, block by block, to `S = E H⁻¹ Eᵀ` on the
//! equality rows' multipliers, which is symmetric positive definite and is factored by
//! faer's supernodal Cholesky ([`kkt`]). The method itself, its statuses and its stopping
//! rules are Clarabel's ([`ipm`]); the structure is found from the program's pattern
//! ([`blocks`]) and analysed once per pattern: a solve of a program with the pattern of the
//! previous solve on the same thread reuses the ordering and the symbolic factorisation.
//!
//! A program without that structure (a block of more than [`blocks::MAX_BLOCK`] variables,
//! a cone spanning blocks that nothing else joins) is reported as such, and the caller
//! solves it with Clarabel.

pub(crate) mod blocks;
mod cones;
mod ipm;
mod kkt;
mod ordering;

use std::cell::RefCell;
use std::time::Instant;

pub(crate) use blocks::NotStructured;
use blocks::{Analysis, Ordering};
pub(crate) use ipm::IpmResult;
use kkt::Kkt;

use crate::{Problem, Settings, SolveOrdering, SolveStatus, Start, StartUse};

/// The most iterations of a warm start before it is given up for the cold start. A warm
/// start into a program that has no solution makes slow progress towards its certificate:
/// on the default cliff's bisection, 8 of 18 such starts ran to 200 iterations or ended in
/// a numerical error after 158, where the cold start certified in 10-28; the solved warm
/// starts there took 9-39.
const WARM_MAX_ITER: u32 = 40;

/// An analysed pattern with its numeric buffers.
pub(crate) struct Prepared {
    analysis: Analysis,
    kkt: Kkt,
    ordering: SolveOrdering,
    /// The threads the numeric buffers were sized for.
    threads: u32,
}

impl Prepared {
    /// Analyses `problem`'s pattern.
    pub fn new(problem: &Problem, settings: &Settings) -> Result<Prepared, NotStructured> {
        let ordering = match settings.ordering {
            SolveOrdering::Amd => Ordering::Amd,
            SolveOrdering::NestedDissection => Ordering::NestedDissection,
        };
        let coords = problem.eq_coordinates();
        let analysis = Analysis::new(problem, ordering, coords.as_deref())?;
        let kkt = Kkt::new(&analysis, kkt::parallelism(settings.threads));
        Ok(Prepared {
            analysis,
            kkt,
            ordering: settings.ordering,
            threads: settings.threads,
        })
    }

    /// Whether this analysis serves `problem` under `settings`.
    pub fn fits(&self, problem: &Problem, settings: &Settings) -> bool {
        self.ordering == settings.ordering
            && self.threads == settings.threads
            && self.analysis.fingerprint.matches(problem)
    }

    /// Runs the method on `problem` (which must fit): from `start` when it is given, has
    /// the program's sizes and `settings.warm_start` is on, else from the cold start (also
    /// when the start, moved towards the cones' centre, is not interior). A warm solve that
    /// ends in anything but solved (or the caller's own time or iteration limit), or is not
    /// solved in [`WARM_MAX_ITER`] iterations, is run again from the cold start, with what is
    /// left of the time limit, so that a status other than solved is the cold start's; the
    /// iterations and times are then those of both runs.
    pub fn solve(
        &mut self,
        problem: &Problem,
        settings: &Settings,
        start: Option<&Start>,
    ) -> (IpmResult, StartUse) {
        let (n, m) = (self.analysis.n, self.analysis.m);
        let start = start
            .filter(|s| settings.warm_start && s.x.len() == n && s.s.len() == m && s.z.len() == m);
        let Some(start) = start else {
            let cold = ipm::solve(problem, &self.analysis, &mut self.kkt, settings, None);
            return (cold, StartUse::Cold);
        };
        let capped = Settings {
            max_iter: settings.max_iter.min(WARM_MAX_ITER),
            ..settings.clone()
        };
        let t0 = Instant::now();
        let warm = ipm::solve(problem, &self.analysis, &mut self.kkt, &capped, Some(start));
        if !warm.started_warm {
            // The start was refused and that run was the cold one, but under the cap: it
            // stands unless the cap stopped it.
            if warm.status != SolveStatus::MaxIterations || capped.max_iter == settings.max_iter {
                return (warm, StartUse::Cold);
            }
            let cold = ipm::solve(problem, &self.analysis, &mut self.kkt, settings, None);
            return (cold, StartUse::Cold);
        }
        // Solved, or stopped by the caller's own limits (a time limit, or an iteration limit
        // no larger than the cap), which a second run would break.
        let callers_limit = warm.status == SolveStatus::MaxTime
            || (warm.status == SolveStatus::MaxIterations && capped.max_iter == settings.max_iter);
        if warm.status == SolveStatus::Solved || callers_limit {
            return (warm, StartUse::Warm);
        }
        let rest = Settings {
            max_time: settings
                .max_time
                .map(|limit| (limit - t0.elapsed().as_secs_f64()).max(f64::MIN_POSITIVE)),
            ..settings.clone()
        };
        let mut cold = ipm::solve(problem, &self.analysis, &mut self.kkt, &rest, None);
        cold.iterations += warm.iterations;
        cold.factor_time += warm.factor_time;
        cold.kkt_solve_time += warm.kkt_solve_time;
        cold.factorizations += warm.factorizations;
        cold.refinements += warm.refinements;
        (cold, StartUse::WarmDiscarded)
    }

    /// Entries of the Cholesky factor of `S`.
    pub fn factor_nnz(&self) -> usize {
        self.analysis.factor_nnz()
    }

    /// Unknowns of `S` (equality rows).
    pub fn reduced_size(&self) -> usize {
        self.analysis.eq_rows.len()
    }
}

thread_local! {
    /// The analysis of the last pattern solved on this thread.
    static LAST: RefCell<Option<Prepared>> = const { RefCell::new(None) };
}

/// What one structured solve did, besides its result.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Costs {
    /// Seconds spent analysing the pattern (0 when the last one was reused).
    pub setup_time: f64,
    /// Entries of the factor of `S`.
    pub factor_nnz: usize,
    /// Unknowns of `S`.
    pub reduced_size: usize,
    /// How the solve started.
    pub start: StartUse,
}

/// Solves `problem` with the structured method, reusing the analysis of the previous
/// solve on this thread when the pattern is the same.
///
/// A solve can run inside another on the same thread: while the block work of one solve
/// waits in rayon for its parallel parts, the thread may take up any pending job of the
/// pool, such as another case of a parallel bench, which solves programs of its own. The
/// inner solve then finds the thread's analysis in use and analyses its pattern afresh,
/// without keeping it. With the AMD ordering the numbers are the same, the analysis being a
/// function of the pattern; a nested-dissection ordering depends on the coordinates too,
/// which the kept analysis of the same pattern may predate, so with it the last digits of
/// such a nested solve can differ from those of one that reuses the analysis.
pub(crate) fn solve(
    problem: &Problem,
    settings: &Settings,
    start: Option<&Start>,
) -> Result<(IpmResult, Costs), NotStructured> {
    LAST.with(|cell| {
        let mut costs = Costs::default();
        let Ok(mut last) = cell.try_borrow_mut() else {
            let t0 = Instant::now();
            let mut prepared = Prepared::new(problem, settings)?;
            costs.setup_time = t0.elapsed().as_secs_f64();
            return Ok(solve_prepared(
                &mut prepared,
                problem,
                settings,
                start,
                costs,
            ));
        };
        if !last.as_ref().is_some_and(|p| p.fits(problem, settings)) {
            *last = None;
            let t0 = Instant::now();
            let prepared = Prepared::new(problem, settings)?;
            costs.setup_time = t0.elapsed().as_secs_f64();
            *last = Some(prepared);
        }
        let prepared = last.as_mut().expect("prepared above");
        Ok(solve_prepared(prepared, problem, settings, start, costs))
    })
}

/// [`Prepared::solve`] with its costs.
fn solve_prepared(
    prepared: &mut Prepared,
    problem: &Problem,
    settings: &Settings,
    start: Option<&Start>,
    mut costs: Costs,
) -> (IpmResult, Costs) {
    costs.factor_nnz = prepared.factor_nnz();
    costs.reduced_size = prepared.reduced_size();
    let (result, start_use) = prepared.solve(problem, settings, start);
    costs.start = start_use;
    (result, costs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ProblemBuilder;

    /// A solve that runs while the thread's analysis is held by an outer solve (as a rayon
    /// job taken up inside the outer solve's block work would) analyses afresh and gives
    /// the same numbers, instead of panicking on the held cell.
    #[test]
    fn a_solve_nested_in_another_on_its_thread_analyses_afresh() {
        let mut pb = ProblemBuilder::new();
        let x = pb.add_variables("x", 2).unwrap();
        pb.add_quadratic(x, 0, x, 0, 1.0).unwrap();
        pb.add_quadratic(x, 1, x, 1, 2.0).unwrap();
        let eq = pb.add_equalities("sum", 1).unwrap();
        pb.add_row(eq, 0, &[(x, 0, 1.0), (x, 1, 1.0)], 1.0).unwrap();
        let problem = pb.build().unwrap();
        let settings = Settings::default();
        let (alone, _) = solve(&problem, &settings, None).unwrap();
        let (nested, costs) = LAST.with(|cell| {
            let _outer = cell.borrow_mut();
            solve(&problem, &settings, None).unwrap()
        });
        assert_eq!(nested.status, crate::SolveStatus::Solved);
        assert_eq!(nested.x, alone.x);
        assert!(costs.setup_time > 0.0, "analysed afresh");
    }
}
