//! Solver settings: validated defaults in one place.

use serde::{Deserialize, Serialize};

use crate::ConicError;

/// The sparse LDLᵀ factorisation Clarabel uses for its KKT systems.
///
/// Both variants always exist so that a choice read from a file can be reported clearly;
/// [`Faer`](KktSolver::Faer) is valid only when the crate is built with its `faer-sparse`
/// feature (the default), otherwise [`Settings::validate`] rejects it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KktSolver {
    /// Clarabel's built-in QDLDL. Always available.
    Qdldl,
    /// faer's supernodal sparse LDLᵀ (needs the `faer-sparse` feature). 1.2-2× faster than
    /// QDLDL on talus's step programs of 5-15 k particles.
    Faer,
}

impl KktSolver {
    /// The default: [`Faer`](KktSolver::Faer) when the `faer-sparse` feature is on,
    /// [`Qdldl`](KktSolver::Qdldl) otherwise.
    pub const DEFAULT: KktSolver = if cfg!(feature = "faer-sparse") {
        KktSolver::Faer
    } else {
        KktSolver::Qdldl
    };

    /// Whether this build of the crate can use this solver.
    pub fn is_available(self) -> bool {
        match self {
            KktSolver::Qdldl => true,
            KktSolver::Faer => cfg!(feature = "faer-sparse"),
        }
    }

    /// Clarabel's name for this solver (its `direct_solve_method` setting).
    pub fn clarabel_name(self) -> &'static str {
        match self {
            KktSolver::Qdldl => "qdldl",
            KktSolver::Faer => "faer",
        }
    }
}

/// The interior-point implementation that solves a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// Clarabel on the whole KKT system (its LDLᵀ factorisation of
    /// `[P, Aᵀ; A, −W²]`).
    Clarabel,
    /// The structured method of this crate: Clarabel's algorithm on the Newton system
    /// reduced block by block to `S = E H⁻¹ Eᵀ` over the equality rows, factored by a sparse
    /// Cholesky. It needs `P` block diagonal and every cone inside one block (blocks of at
    /// most 24 variables), as in finite-element step programs. A program without that
    /// structure, and a solve that ends in anything but solved, a certificate of
    /// infeasibility or the caller's iteration or time limit, is solved again by Clarabel
    /// ([`Solution::fallback`](crate::Solution)).
    Structured,
}

/// The fill-reducing ordering of the structured backend's reduced system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveOrdering {
    /// Approximate minimum degree.
    Amd,
    /// Nested dissection by coordinate bisection, from the coordinates attached to the
    /// equality rows ([`ProblemBuilder::set_row_coordinates`](crate::ProblemBuilder)); AMD
    /// where none are attached.
    NestedDissection,
}

/// Settings of one solve. Every default is stated on its field and set in
/// [`SettingsBuilder::new`]; [`Default`] goes through the builder.
///
/// The fields are public so that `Settings { max_iter: 50, ..Settings::default() }` works;
/// whatever way a value is made, [`solve`](crate::solve) validates it again.
///
/// Tolerances are Clarabel's, measured on the problem as given (its equilibration undone).
/// The feasibility residuals are relative to `max(1, ‖b‖ + ‖x‖ + ‖s‖)` (primal) and
/// `max(1, ‖c‖ + ‖x‖ + ‖z‖)` (dual), so below unit size they are absolute: a program whose
/// data or solution are tiny in its own units is solved only to `tol_feas` in those units.
/// Scale the program so that its numbers are of order one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Absolute duality-gap tolerance. Default `1e-9`. Must be finite and > 0.
    ///
    /// Why 10⁻⁹ and not Clarabel's 10⁻⁸: the displacements of a step program are the duals
    /// of its equilibrium rows, and at a gap of 10⁻⁸ the duals of a sticking contact's
    /// inactive friction rows still carry a slip of about μ_barrier / margin, always towards
    /// the nearer side of the friction cone. A block 1% inside its friction limit (30° plane,
    /// φ = 25°, c = 2.02 kPa) crept 0.58 mm in 10 s at 10⁻⁸ and 0.065 mm at 10⁻⁹ (the
    /// elastic settling under its weight is 0.02 mm), for 17% more iterations.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance. Default `1e-9` (see [`tol_gap_abs`](Self::tol_gap_abs)).
    /// Must be finite and > 0.
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility (relative residual) tolerance. Default `1e-8`. Must be
    /// finite and > 0.
    pub tol_feas: f64,
    /// Absolute tolerance of the infeasibility certificates. Default `1e-8`. Must be finite
    /// and > 0.
    pub tol_infeas_abs: f64,
    /// Relative tolerance of the infeasibility certificates. Default `1e-8`. Must be finite
    /// and > 0.
    pub tol_infeas_rel: f64,
    /// Maximum number of interior-point iterations. Default `200`. Must be ≥ 1.
    pub max_iter: u32,
    /// Wall-clock limit of one solve in seconds, `None` for no limit. Default `None`.
    /// When given it must be finite and > 0.
    pub max_time: Option<f64>,
    /// Print Clarabel's iteration log to standard output. Default `false`.
    pub verbose: bool,
    /// The KKT factorisation. Default [`KktSolver::DEFAULT`]: `Faer` with the `faer-sparse`
    /// feature (the crate's default), `Qdldl` without it.
    pub kkt_solver: KktSolver,
    /// Threads for the faer factorisation (Clarabel's KKT system, or the structured
    /// backend's Cholesky of its reduced system and the solves with it): `1` sequential, `0`
    /// all of rayon's threads, `k` uses `k`. Default `1`: two threads did not speed up one
    /// talus step on two cores (docs/solver.md), and parallelism is better spent across
    /// independent cases. QDLDL ignores it. A result depends on it only through the order of
    /// the parallel kernels' sums, and is the same for the same value.
    pub threads: u32,
    /// Clarabel's Ruiz equilibration of the data before solving. Default `true`.
    pub equilibrate: bool,
    /// Clarabel's iterative refinement of each KKT solve (its own default: on, up to 10
    /// refinement steps toward a residual of 10⁻¹³). Default `false`. Refinement corrects
    /// the error that the static regularisation of the factorisation (10⁻⁸) leaves in a
    /// search direction; the interior-point method does not need that accuracy in its
    /// directions, and the termination tests are made on the unregularised problem, so a
    /// solve reported `Solved` meets the tolerances either way. On talus's step programs the
    /// refinement took 60% of the triangular solves and about a quarter of the wall time
    /// (the 1.38 m cliff of the paper's section 6, 3 s, 301 steps: 21,640 refinement solves
    /// of 36,054), for the same interior-point iterations (4,566 with it, 4,572 without)
    /// and the same trajectory to six digits. Turn it on for answers accurate beyond about
    /// 10⁻⁸ of their size: a free fall solved to a tolerance of 10⁻¹⁰ follows its discrete
    /// solution to 4·10⁻⁹ without it and to better than 10⁻⁹ with it. The structured
    /// backend refines to the same tolerances when it is on, and otherwise only the solves
    /// whose residual exceeds 10⁻⁷ of their right-hand side.
    pub iterative_refinement: bool,
    /// The interior-point implementation. Default [`Backend::Structured`]: it passes the
    /// whole test suite, as Clarabel does, and solved the step programs of a run 1.7-2.4
    /// times as fast from cold starts and 3.4-4.5 times warm-started, at 5,700 and 15,000
    /// particles, and the uniform cliff's bisection 1.76 times as fast end to end
    /// (docs/solver.md). A program without its block structure goes to Clarabel.
    pub backend: Backend,
    /// The ordering of the structured backend's reduced system. Default
    /// [`SolveOrdering::Amd`]. Clarabel ignores it.
    pub ordering: SolveOrdering,
    /// Whether the structured backend starts from the caller's [`Start`](crate::Start) when
    /// [`solve_from`](crate::solve_from) is given one. Default `true`: on the coarse short
    /// paused front (814 particles, 376 steps, each step started from the last one's
    /// solution) it took 3,117 iterations against 5,034 from the cold start, for the same
    /// tolerances (docs/solver.md). Clarabel ignores it.
    pub warm_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        SettingsBuilder::new()
            .build()
            .expect("the default settings are valid (pinned by a test)")
    }
}

impl Settings {
    /// A builder starting from the defaults.
    pub fn builder() -> SettingsBuilder {
        SettingsBuilder::new()
    }

    /// Checks every setting; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConicError> {
        let tolerances = [
            ("tol_gap_abs", self.tol_gap_abs),
            ("tol_gap_rel", self.tol_gap_rel),
            ("tol_feas", self.tol_feas),
            ("tol_infeas_abs", self.tol_infeas_abs),
            ("tol_infeas_rel", self.tol_infeas_rel),
        ];
        for (name, value) in tolerances {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConicError::BadSetting {
                    name,
                    reason: format!("must be finite and > 0, got {value}"),
                });
            }
        }
        if self.max_iter == 0 {
            return Err(ConicError::BadSetting {
                name: "max_iter",
                reason: "must be at least 1".into(),
            });
        }
        if let Some(t) = self.max_time.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(ConicError::BadSetting {
                name: "max_time",
                reason: format!("must be finite and > 0 seconds (or None), got {t}"),
            });
        }
        if !self.kkt_solver.is_available() {
            return Err(ConicError::BadSetting {
                name: "kkt_solver",
                reason: format!(
                    "{:?} needs talus-conic's `faer-sparse` feature, which this build lacks",
                    self.kkt_solver
                ),
            });
        }
        Ok(())
    }

    /// Clarabel's settings for these, after validation.
    pub(crate) fn to_clarabel(&self) -> Result<clarabel::solver::DefaultSettings<f64>, ConicError> {
        self.validate()?;
        clarabel::solver::DefaultSettingsBuilder::default()
            .tol_gap_abs(self.tol_gap_abs)
            .tol_gap_rel(self.tol_gap_rel)
            .tol_feas(self.tol_feas)
            .tol_infeas_abs(self.tol_infeas_abs)
            .tol_infeas_rel(self.tol_infeas_rel)
            .max_iter(self.max_iter)
            .time_limit(self.max_time.unwrap_or(f64::INFINITY))
            .verbose(self.verbose)
            .direct_solve_method(self.kkt_solver.clarabel_name().to_owned())
            .max_threads(self.threads)
            .equilibrate_enable(self.equilibrate)
            .iterative_refinement_enable(self.iterative_refinement)
            // The builder rejects infinite bounds, so there is nothing to presolve; keeping
            // presolve and zero-dropping off guarantees that data updates are accepted.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .map_err(|e| ConicError::BadSetting {
                name: "kkt_solver",
                reason: format!("Clarabel rejected its settings: {e}"),
            })
    }
}

/// Builds [`Settings`], starting from the defaults; [`build`](SettingsBuilder::build)
/// validates.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsBuilder {
    settings: Settings,
}

impl Default for SettingsBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl SettingsBuilder {
    /// The defaults, written once here (and on each field of [`Settings`]).
    pub fn new() -> Self {
        SettingsBuilder {
            settings: Settings {
                tol_gap_abs: 1e-9,
                tol_gap_rel: 1e-9,
                tol_feas: 1e-8,
                tol_infeas_abs: 1e-8,
                tol_infeas_rel: 1e-8,
                max_iter: 200,
                max_time: None,
                verbose: false,
                kkt_solver: KktSolver::DEFAULT,
                threads: 1,
                equilibrate: true,
                iterative_refinement: false,
                backend: Backend::Structured,
                ordering: SolveOrdering::Amd,
                warm_start: true,
            },
        }
    }

    /// Sets [`Settings::tol_gap_abs`].
    pub fn tol_gap_abs(mut self, value: f64) -> Self {
        self.settings.tol_gap_abs = value;
        self
    }

    /// Sets [`Settings::tol_gap_rel`].
    pub fn tol_gap_rel(mut self, value: f64) -> Self {
        self.settings.tol_gap_rel = value;
        self
    }

    /// Sets [`Settings::tol_feas`].
    pub fn tol_feas(mut self, value: f64) -> Self {
        self.settings.tol_feas = value;
        self
    }

    /// Sets [`Settings::tol_infeas_abs`].
    pub fn tol_infeas_abs(mut self, value: f64) -> Self {
        self.settings.tol_infeas_abs = value;
        self
    }

    /// Sets [`Settings::tol_infeas_rel`].
    pub fn tol_infeas_rel(mut self, value: f64) -> Self {
        self.settings.tol_infeas_rel = value;
        self
    }

    /// Sets all five tolerances (gaps, feasibility, infeasibility) to `value`.
    pub fn tolerance(self, value: f64) -> Self {
        self.tol_gap_abs(value)
            .tol_gap_rel(value)
            .tol_feas(value)
            .tol_infeas_abs(value)
            .tol_infeas_rel(value)
    }

    /// Sets [`Settings::max_iter`].
    pub fn max_iter(mut self, value: u32) -> Self {
        self.settings.max_iter = value;
        self
    }

    /// Sets [`Settings::max_time`].
    pub fn max_time(mut self, seconds: Option<f64>) -> Self {
        self.settings.max_time = seconds;
        self
    }

    /// Sets [`Settings::verbose`].
    pub fn verbose(mut self, value: bool) -> Self {
        self.settings.verbose = value;
        self
    }

    /// Sets [`Settings::kkt_solver`].
    pub fn kkt_solver(mut self, value: KktSolver) -> Self {
        self.settings.kkt_solver = value;
        self
    }

    /// Sets [`Settings::threads`].
    pub fn threads(mut self, value: u32) -> Self {
        self.settings.threads = value;
        self
    }

    /// Sets [`Settings::equilibrate`].
    pub fn equilibrate(mut self, value: bool) -> Self {
        self.settings.equilibrate = value;
        self
    }

    /// Sets [`Settings::iterative_refinement`].
    pub fn iterative_refinement(mut self, value: bool) -> Self {
        self.settings.iterative_refinement = value;
        self
    }

    /// Sets [`Settings::backend`].
    pub fn backend(mut self, value: Backend) -> Self {
        self.settings.backend = value;
        self
    }

    /// Sets [`Settings::ordering`].
    pub fn ordering(mut self, value: SolveOrdering) -> Self {
        self.settings.ordering = value;
        self
    }

    /// Sets [`Settings::warm_start`].
    pub fn warm_start(mut self, value: bool) -> Self {
        self.settings.warm_start = value;
        self
    }

    /// Validates and returns the settings.
    pub fn build(self) -> Result<Settings, ConicError> {
        self.settings.validate()?;
        Ok(self.settings)
    }
}
