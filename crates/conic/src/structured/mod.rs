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

use crate::{Problem, Settings, SolveOrdering};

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

    /// Runs the method on `problem` (which must fit).
    pub fn solve(&mut self, problem: &Problem, settings: &Settings) -> IpmResult {
        ipm::solve(problem, &self.analysis, &mut self.kkt, settings)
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
}

/// Solves `problem` with the structured method, reusing the analysis of the previous
/// solve on this thread when the pattern is the same.
pub(crate) fn solve(
    problem: &Problem,
    settings: &Settings,
) -> Result<(IpmResult, Costs), NotStructured> {
    LAST.with(|cell| {
        let mut last = cell.borrow_mut();
        let mut costs = Costs::default();
        if !last.as_ref().is_some_and(|p| p.fits(problem, settings)) {
            *last = None;
            let t0 = Instant::now();
            let prepared = Prepared::new(problem, settings)?;
            costs.setup_time = t0.elapsed().as_secs_f64();
            *last = Some(prepared);
        }
        let prepared = last.as_mut().expect("prepared above");
        costs.factor_nnz = prepared.factor_nnz();
        costs.reduced_size = prepared.reduced_size();
        Ok((prepared.solve(problem, settings), costs))
    })
}
