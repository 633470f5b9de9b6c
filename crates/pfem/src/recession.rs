//! Weathering-limited cliff recession under uniform weathering (paper section 5): a sequence
//! of failures, each failed mass removed before weathering goes on (DESIGN.md §5-6).
//!
//! The cohesion of every particle is lowered between quasi-static states, the friction
//! staying constant; each state is the elasto-plastic step from the previous one, so the
//! history (stresses, plastic strain) stays on the particles. A failure is declared by either
//! criterion of [`crate::reduction`]: the failure index I = d_crest / H reaches I_failure, or
//! no statically admissible state exists; a step whose displacement would turn the mesh
//! inside out is a failure too (a mechanism too large to mesh:
//! [`FailureCriterion::MeshInverted`]). The failed mass is identified from the mechanism
//! ([`failed_mass`]), removed together with whatever it leaves unconnected to the largest
//! remaining piece, the cliff is remeshed, the reference of I is reset to the new crest, and
//! the sequence goes on from the failure's cohesion until a given number of failures or until
//! the cohesion reaches its floor with the cliff standing.
//!
//! Two ways of finding each failure's cohesion ([`Search`]):
//!
//! - **stepping**: c_k = c_start − k Δc, one state per decrement, as in the paper. States in
//!   which every particle would stay elastic are skipped exactly: lowering c changes nothing
//!   while the current stress lies strictly inside every particle's yield surface at the next
//!   cohesion (the step from an equilibrated state with unchanged loads and an admissible
//!   elastic predictor is Δu = 0), so the driver jumps to the first decrement at which some
//!   particle reaches its yield surface. The skipped states are counted.
//! - **bisection**: the failure cohesion is bracketed between a cohesion at which the cliff
//!   stands and one at which it fails, halving the bracket to a tolerance. A trial is a step
//!   from the last standing state; a trial that stands becomes the state (the history
//!   follows a decreasing cohesion, as in stepping, with larger decrements), one that fails
//!   is dropped.
//!
//! The failure index is measured from the first state that stands in each search (the
//! geostatic state for the first failure, the re-equilibrated cliff after a removal), so
//! that the elastic response to gravity and the rebound after a removal do not count as
//! motion towards failure.
//!
//! The reported cohesion of a failure is that of the failing state (stepping) or the highest
//! cohesion found to fail (bisection, within the tolerance of one found to stand).

use talus_geometry::{Polygon, boundary_loops, connected_components, fill_polygon};

use crate::effects::Inertia;
use crate::error::{PfemError, StepFailure, invalid};
use crate::reduction::{FailureCriterion, collapse_mechanism, failed_mass, set_cohesion};
use crate::simulation::Simulation;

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

/// What becomes of the particles a removal leaves along the new face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Resurface {
    /// They stay as the failure left them (the paper's method): the surface is the cut
    /// through the shear band, rough at the scale of a particle spacing, and the particles
    /// next to it are those the band sheared.
    #[default]
    Keep,
    /// The cut is smoothed and the body filled afresh: see [`reseeded`].
    Reseed,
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
            uniform_spacing(sim)?;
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
#[derive(Debug, Clone, PartialEq)]
pub struct RecessionFailure {
    /// 1 for the first failure, 2 for the next, ...
    pub index: usize,
    /// The cohesion at failure (Pa).
    pub cohesion: f64,
    /// The criterion that fired.
    pub criterion: FailureCriterion,
    /// The crest before the failure (m).
    pub crest_before: [f64; 2],
    /// The crest after the removal (m); `None` if no free-surface particle is left on the top
    /// level.
    pub crest_after: Option<[f64; 2]>,
    /// Particles removed: the failed mass and the fragments it left.
    pub removed_particles: usize,
    /// Particles of the failed mass alone.
    pub failed_particles: usize,
    /// The mesh area removed (m² per metre).
    pub removed_area: f64,
    /// The mass removed (kg per metre).
    pub removed_mass: f64,
    /// Whether the cliff was re-seeded after the removal ([`Resurface::Reseed`]; a body
    /// with holes or pinches is kept as it is).
    pub resurfaced: bool,
    /// The change of the body's area (m² per metre) by the re-seeding: the smoothed cut
    /// against the rough one (its mass changes by ρ times as much).
    pub resurface_area_change: f64,
    /// Particles in the cliff after the removal and any re-seeding.
    pub particles_after: usize,
    /// Quasi-static states solved since the previous failure (bisection trials included).
    pub states: u64,
    /// States skipped because they stayed elastic (stepping only).
    pub skipped_states: u64,
    /// The onset of the failure, before the removal: positions, mesh and fields.
    pub onset: Onset,
}

/// The cliff at the onset of a failure, before its mass is removed (for the paper's fig. 7).
#[derive(Debug, Clone, PartialEq)]
pub struct Onset {
    /// Particle positions (m).
    pub position: Vec<[f64; 2]>,
    /// The mesh's triangles.
    pub triangles: Vec<[usize; 3]>,
    /// The mechanism: each particle's displacement in the failing state (m), or the collapse
    /// direction scaled to a largest entry of 1 when no admissible state exists.
    pub mechanism: Vec<[f64; 2]>,
    /// The shear strain of the mechanism field, √((εxx − εyy)² + γxy²) of its smoothed
    /// strain (dimensionless; relative for a collapse direction): where the shear band is.
    pub mechanism_shear_strain: Vec<f64>,
    /// The increment of accumulated plastic shear strain in the failing state (zero
    /// everywhere for a collapse, whose state does not exist).
    pub plastic_strain_increment: Vec<f64>,
    /// Whether each particle belongs to the failed mass.
    pub failed: Vec<bool>,
}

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

/// The crest of the current cliff (see [`RecessionParams::top_level`]).
fn crest_particle(sim: &Simulation, params: &RecessionParams) -> Option<usize> {
    let cells = sim.cells();
    sim.particles()
        .position
        .iter()
        .enumerate()
        .filter(|&(k, p)| {
            cells.is_boundary(k) && (p[1] - params.top_level).abs() <= params.level_tolerance
        })
        .min_by(|a, b| a.1[0].total_cmp(&b.1[0]).then(a.0.cmp(&b.0)))
        .map(|(k, _)| k)
}

/// The highest cohesion at which some particle's current stress reaches the yield surface
/// the step solves with (the Mohr-Coulomb surface of φ for associated flow, the Davis
/// reduced one of c* = βc, φ* otherwise): below it some particle yields, above it every
/// particle is elastic. −∞ when no particle has a strength.
pub fn yield_onset_cohesion(sim: &Simulation) -> f64 {
    let p = sim.particles();
    let mut onset = f64::NEG_INFINITY;
    for k in 0..p.len() {
        let Some(mc) = sim.materials()[p.material[k]].mohr_coulomb() else {
            continue;
        };
        let s = p.stress[k];
        // The cone the step solves (DESIGN.md §2): the Davis reduced strength c* = βc,
        // tan φ* = β tan φ (β = 1 for associated flow). F(σ; c) = R + p sin φ* − βc cos φ*
        // (tension positive): F = 0 at c = (R + p sin φ*) / (β cos φ*).
        let reduced = mc.davis_reduced();
        let r = (0.25 * (s[0] - s[1]).powi(2) + s[2] * s[2]).sqrt();
        let mean = 0.5 * (s[0] + s[1]);
        onset = onset.max(
            (r + mean * reduced.sin_friction()) / (mc.davis_factor() * reduced.cos_friction()),
        );
    }
    onset
}

/// A trial state: the step at cohesion `c` from `sim` and what came of it.
enum Trial {
    /// It stood with failure index `index`.
    Stood { index: f64 },
    /// No state: no admissible one, or one that inverts the mesh; `sim` is unchanged.
    NoState(FailureCriterion),
}

/// The index is measured from `x0`, the crest's x in the reference state; without one (the
/// first state of a search) it is 0 and the state becomes the reference.
fn trial(
    sim: &mut Simulation,
    c: f64,
    crest: usize,
    x0: &mut Option<f64>,
    h: f64,
) -> Result<Trial, PfemError> {
    set_cohesion(sim, c);
    match sim.step() {
        Ok(_) => {
            let x = sim.particles().position[crest][0];
            let reference = *x0.get_or_insert(x);
            Ok(Trial::Stood {
                index: (x - reference).abs() / h,
            })
        }
        Err(PfemError::StepFailed {
            reason: StepFailure::Solver(status),
            ..
        }) if status.is_infeasible() => Ok(Trial::NoState(FailureCriterion::NoAdmissibleState {
            status,
        })),
        Err(PfemError::StepFailed {
            reason: StepFailure::InvertedTriangle { triangle },
            ..
        }) => Ok(Trial::NoState(FailureCriterion::MeshInverted { triangle })),
        Err(e) => Err(e),
    }
}

/// The shear strain √((εxx − εyy)² + γxy²) of a displacement field through the cells.
fn shear_strain(sim: &Simulation, field: &[[f64; 2]]) -> Vec<f64> {
    let u: Vec<f64> = field.iter().flat_map(|d| [d[0], d[1]]).collect();
    let cells = sim.cells();
    (0..field.len())
        .map(|k| {
            if cells.areas()[k] > 0.0 {
                let e = cells.strain(k, &u);
                (e[0] - e[1]).hypot(e[2])
            } else {
                0.0
            }
        })
        .collect()
}

/// A failure found, before removal: the simulation at the onset and what failed.
struct Found {
    sim: Simulation,
    cohesion: f64,
    criterion: FailureCriterion,
    mechanism: Vec<[f64; 2]>,
    plastic_increment: Vec<f64>,
    /// The work of solving for a collapse's mechanism (on `sim`, after the search).
    mechanism_work: crate::simulation::RunStats,
}

/// The failing state as a [`Found`]: `stood` holds the state the failing step started from
/// and `failing` the failed state itself (`None` for a collapse).
fn found(
    mut stood: Simulation,
    failing: Option<Simulation>,
    cohesion: f64,
    criterion: FailureCriterion,
) -> Result<Found, PfemError> {
    match failing {
        Some(sim) => {
            let mechanism = sim
                .particles()
                .position
                .iter()
                .zip(&stood.particles().position)
                .map(|(x, y)| [x[0] - y[0], x[1] - y[1]])
                .collect();
            let plastic_increment = sim
                .particles()
                .plastic_strain
                .iter()
                .zip(&stood.particles().plastic_strain)
                .map(|(a, b)| a - b)
                .collect();
            Ok(Found {
                sim,
                cohesion,
                criterion,
                mechanism,
                plastic_increment,
                mechanism_work: Default::default(),
            })
        }
        None => {
            let before = *stood.stats();
            let mechanism = collapse_mechanism(&mut stood, cohesion)?;
            let mechanism_work = stood.stats().since(&before);
            let n = mechanism.len();
            Ok(Found {
                sim: stood,
                cohesion,
                criterion,
                mechanism,
                plastic_increment: vec![0.0; n],
                mechanism_work,
            })
        }
    }
}

/// The outcome of one search: a failure, or the cliff standing at the floor.
enum SearchOutcome {
    Failed(Box<Found>),
    Stable,
}

/// Stepping from the current state down by Δc until a failure or the floor; the first state
/// is at `c_next` itself (it has not been solved: after a removal the cliff must first find
/// its new equilibrium).
fn search_stepping(
    sim: &mut Simulation,
    mut c_next: f64,
    decrement: f64,
    params: &RecessionParams,
    crest: usize,
    counts: &mut (u64, u64),
    observe: &mut dyn FnMut(RecessionEvent<'_>),
) -> Result<SearchOutcome, PfemError> {
    let mut first = true;
    let mut x0: Option<f64> = None;
    loop {
        // Skip the decrements through which every particle stays elastic.
        if !first {
            let onset = yield_onset_cohesion(sim);
            let target = onset.max(params.min_cohesion);
            if c_next > target {
                // The states c_next, c_next − Δc, … above the target are all the current
                // state; the first at or below it, c_next − k Δc with
                // k = ⌈(c_next − target) / Δc⌉, is the next one that can differ.
                let k = ((c_next - target) / decrement).ceil();
                if k >= 1.0 && k.is_finite() {
                    c_next -= k * decrement;
                    counts.1 += k as u64;
                }
            }
        }
        first = false;
        let c = c_next.max(params.min_cohesion);
        let before = sim.clone();
        counts.0 += 1;
        match trial(sim, c, crest, &mut x0, params.height)? {
            Trial::NoState(criterion) => {
                observe(RecessionEvent::State {
                    cohesion: c,
                    failure_index: None,
                    failed: true,
                });
                return Ok(SearchOutcome::Failed(Box::new(found(
                    before, None, c, criterion,
                )?)));
            }
            Trial::Stood { index } => {
                let failed = index >= params.failure_index;
                observe(RecessionEvent::State {
                    cohesion: c,
                    failure_index: Some(index),
                    failed,
                });
                if failed {
                    let criterion = FailureCriterion::Displacement { index };
                    let failing = sim.clone();
                    return Ok(SearchOutcome::Failed(Box::new(found(
                        before,
                        Some(failing),
                        c,
                        criterion,
                    )?)));
                }
            }
        }
        if c <= params.min_cohesion {
            return Ok(SearchOutcome::Stable);
        }
        c_next = c - decrement;
        if !(c_next < c) {
            // A decrement below the float spacing of c: the next state would be this one.
            return Err(invalid(
                "search.decrement",
                format!("{decrement:e} Pa does not lower the cohesion {c:e} Pa"),
            ));
        }
    }
}

/// A failing trial kept by the bisection: its cohesion, the failed state (`None` for a
/// collapse) and the criterion.
struct Candidate {
    cohesion: f64,
    failing: Option<Simulation>,
    criterion: FailureCriterion,
}

/// Bisection for the failure below `c_high`. The first trial is the state at `c_high`
/// itself (it has not been solved: after a removal the cliff must first find its new
/// equilibrium); if it stands it becomes the base state, and every further trial is one
/// elasto-plastic step from that base at a lower cohesion. Trials do not advance the base, so
/// the bracket is exact: the cliff stands at `stand` and fails at `fail` as seen from the
/// same state, and the onset is a step from it.
fn search_bisection(
    sim: &mut Simulation,
    c_high: f64,
    tolerance: f64,
    params: &RecessionParams,
    crest: usize,
    counts: &mut (u64, u64),
    observe: &mut dyn FnMut(RecessionEvent<'_>),
) -> Result<SearchOutcome, PfemError> {
    let mut x0: Option<f64> = None;
    // The work of trials that are dropped, for the run's counters.
    let work = std::cell::Cell::new(crate::simulation::RunStats::default());
    // One trial at `c` from `base`: `Ok(Err(state))` if it stands, `Ok(Ok(candidate))` if
    // it fails.
    let mut decide = |base: &mut Simulation,
                      c: f64,
                      counts: &mut (u64, u64)|
     -> Result<Result<Candidate, Simulation>, PfemError> {
        let mut t = base.clone();
        counts.0 += 1;
        let before = *base.stats();
        // The first trial that stands sets the reference of the index (a collapse leaves it
        // unset, and the first standing state has index 0).
        let result = trial(&mut t, c, crest, &mut x0, params.height)?;
        work.set(add(work.get(), t.stats().since(&before)));
        let (index, outcome) = match result {
            Trial::NoState(criterion) => (
                None,
                Ok(Candidate {
                    cohesion: c,
                    failing: None,
                    criterion,
                }),
            ),
            Trial::Stood { index } if index >= params.failure_index => (
                Some(index),
                Ok(Candidate {
                    cohesion: c,
                    failing: Some(t),
                    criterion: FailureCriterion::Displacement { index },
                }),
            ),
            Trial::Stood { index } => (Some(index), Err(t)),
        };
        observe(RecessionEvent::State {
            cohesion: c,
            failure_index: index,
            failed: outcome.is_ok(),
        });
        Ok(outcome)
    };
    let fail_now = |base: &mut Simulation, cand: Candidate| -> Result<SearchOutcome, PfemError> {
        Ok(SearchOutcome::Failed(Box::new(found(
            base.clone(),
            cand.failing,
            cand.cohesion,
            cand.criterion,
        )?)))
    };
    // The top of the bracket: does the cliff stand at c_high? Its state is the base.
    match decide(sim, c_high, counts)? {
        Ok(cand) => return fail_now(sim, cand),
        Err(state) => *sim = state,
    }
    let first_work = work.get();
    let mut stand = c_high;
    // The bottom: the floor. If the cliff stands there, the sequence is over.
    let floor = params.min_cohesion;
    let mut fail = match decide(sim, floor, counts)? {
        Ok(cand) => cand,
        Err(state) => {
            *sim = state;
            return Ok(SearchOutcome::Stable);
        }
    };
    while stand - fail.cohesion > tolerance {
        // The bracket cannot shrink below the float spacing: stop there rather than try the
        // same cohesion again.
        let Some(mid) = midpoint_between(fail.cohesion, stand) else {
            break;
        };
        match decide(sim, mid, counts)? {
            Err(_) => stand = mid,
            Ok(cand) => fail = cand,
        }
    }
    // Every trial after the base's was dropped: its work joins the run's.
    let dropped = work.get().since(&first_work);
    sim.add_work(&dropped);
    fail_now(sim, fail)
}

/// The midpoint of `lo < hi`, when a number lies strictly between them; `None` when they are
/// neighbouring floats (or not ordered), so that a bisection cannot repeat a trial.
pub fn midpoint_between(lo: f64, hi: f64) -> Option<f64> {
    let mid = lo + 0.5 * (hi - lo);
    (lo < mid && mid < hi).then_some(mid)
}

/// The sum of two tallies of work (steps excepted: trials are not steps of the run).
fn add(
    a: crate::simulation::RunStats,
    b: crate::simulation::RunStats,
) -> crate::simulation::RunStats {
    crate::simulation::RunStats {
        steps: 0,
        solves: a.solves + b.solves,
        retried_steps: 0,
        solver_iterations: a.solver_iterations + b.solver_iterations,
        remeshes: a.remeshes + b.remeshes,
        assembly_time: a.assembly_time + b.assembly_time,
        solve_time: a.solve_time + b.solve_time,
        remesh_time: a.remesh_time + b.remesh_time,
        remesh_area_change: a.remesh_area_change + b.remesh_area_change,
        remesh_area_variation: a.remesh_area_variation + b.remesh_area_variation,
    }
}

/// Runs the sequence of failures of a weathering-limited cliff from the simulation's current
/// state (usually unstressed: the first state at `start_cohesion` is then the geostatic one),
/// calling `observe` as it goes. See the module documentation.
pub fn recession(
    sim: &mut Simulation,
    params: &RecessionParams,
    mut observe: impl FnMut(RecessionEvent<'_>),
) -> Result<Recession, PfemError> {
    params.validate(sim)?;
    let mut failures: Vec<RecessionFailure> = Vec::new();
    let mut counts_total = (0u64, 0u64);
    let mut c = params.start_cohesion;
    let end = loop {
        let Some(crest) = crest_particle(sim, params) else {
            break RecessionEnd::Exhausted;
        };
        let crest_before = sim.particles().position[crest];
        let mut counts = (0u64, 0u64);
        let outcome = match params.search {
            Search::Stepping { decrement } => {
                search_stepping(sim, c, decrement, params, crest, &mut counts, &mut observe)?
            }
            Search::Bisection { tolerance } => {
                search_bisection(sim, c, tolerance, params, crest, &mut counts, &mut observe)?
            }
        };
        counts_total.0 += counts.0;
        counts_total.1 += counts.1;
        // The search's simulation has counted all its work, dropped trials included; the
        // onset it gives may be a clone that has not.
        let search_stats = *sim.stats();
        let found = match outcome {
            SearchOutcome::Stable => {
                c = params.min_cohesion;
                break RecessionEnd::Stable;
            }
            SearchOutcome::Failed(f) => *f,
        };
        let Found {
            sim: mut onset_sim,
            cohesion,
            criterion,
            mechanism,
            plastic_increment,
            mechanism_work,
        } = found;
        onset_sim.set_stats(search_stats);
        onset_sim.add_work(&mechanism_work);
        let failed = failed_mass(&onset_sim.particles().position, &mechanism);
        let n = mechanism.len();
        if failed.is_empty() || failed.len() == n {
            break RecessionEnd::Exhausted;
        }
        let mut is_failed = vec![false; n];
        for &k in &failed {
            is_failed[k] = true;
        }
        let mut failure = RecessionFailure {
            index: failures.len() + 1,
            cohesion,
            criterion,
            crest_before,
            crest_after: None,
            removed_particles: 0,
            failed_particles: failed.len(),
            removed_area: 0.0,
            removed_mass: 0.0,
            resurfaced: false,
            resurface_area_change: 0.0,
            particles_after: 0,
            states: counts.0,
            skipped_states: counts.1,
            onset: Onset {
                position: onset_sim.particles().position.clone(),
                triangles: onset_sim.triangles().to_vec(),
                mechanism_shear_strain: shear_strain(&onset_sim, &mechanism),
                mechanism,
                plastic_strain_increment: plastic_increment,
                failed: is_failed.clone(),
            },
        };
        observe(RecessionEvent::Onset {
            failure: &failure,
            sim: &onset_sim,
        });
        // Remove the failed mass from the onset state, then whatever it leaves apart from
        // the largest remaining piece (fragments and lone particles).
        *sim = onset_sim;
        let area0 = sim.area();
        let mass0 = sim.particles().total_mass();
        // Which particles were on the surface before the removal, followed through it.
        let mut was_boundary = vec![false; n];
        for l in boundary_loops(&sim.mesh())? {
            for &k in &l.vertices {
                was_boundary[k] = true;
            }
        }
        sim.remove_particles(&failed)?;
        was_boundary.retain({
            let mut k = 0;
            move |_| {
                k += 1;
                !is_failed[k - 1]
            }
        });
        let fragments = fragments(sim)?;
        if fragments.len() == sim.particles().len() {
            break RecessionEnd::Exhausted;
        }
        if !fragments.is_empty() {
            sim.remove_particles(&fragments)?;
            let mut gone = vec![false; was_boundary.len()];
            for &k in &fragments {
                gone[k] = true;
            }
            let mut k = 0;
            was_boundary.retain(|_| {
                k += 1;
                !gone[k - 1]
            });
        }
        failure.removed_particles = n - sim.particles().len();
        failure.removed_area = area0 - sim.area();
        failure.removed_mass = mass0 - sim.particles().total_mass();
        if params.resurface == Resurface::Reseed {
            let area1 = sim.area();
            if let Some(new) = reseeded(sim, &was_boundary)? {
                *sim = new;
                failure.resurfaced = true;
            }
            failure.resurface_area_change = sim.area() - area1;
        }
        failure.particles_after = sim.particles().len();
        failure.crest_after = crest_particle(sim, params).map(|k| sim.particles().position[k]);
        observe(RecessionEvent::Removed {
            failure: &failure,
            sim,
        });
        c = cohesion;
        failures.push(failure);
        if failures.len() >= params.max_failures {
            break RecessionEnd::MaxFailures;
        }
    };
    Ok(Recession {
        failures,
        end,
        final_cohesion: c,
        states: counts_total.0,
        skipped_states: counts_total.1,
    })
}

/// The particles outside the largest connected piece of the mesh (lone particles included).
fn fragments(sim: &Simulation) -> Result<Vec<usize>, PfemError> {
    let mesh = sim.mesh();
    let comps = connected_components(&mesh)?;
    let counts = comps.point_counts();
    let Some(largest) = (0..counts.len()).max_by_key(|&i| (counts[i], std::cmp::Reverse(i))) else {
        return Ok((0..sim.particles().len()).collect());
    };
    Ok((0..sim.particles().len())
        .filter(|&k| comps.of_point[k] != Some(largest))
        .collect())
}

/// The particles' spacing h, which must be the same for all of them to re-seed.
fn uniform_spacing(sim: &Simulation) -> Result<f64, PfemError> {
    let s = &sim.particles().spacing;
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &h| (a.min(h), b.max(h)));
    if hi > lo * (1.0 + 1e-9) {
        return Err(invalid(
            "resurface",
            format!("re-seeding needs one particle spacing, got {lo} to {hi} m"),
        ));
    }
    Ok(hi)
}

/// The cliff re-seeded after a removal ([`Resurface::Reseed`]), or `None` when its mesh is
/// not one simple polygon (a hole, a pinch, or no new surface), which is then kept.
///
/// The removal cuts through the shear band between particles, so the new face is a
/// staircase about a spacing h rough, and the particles next to it are those the band
/// sheared out of their lattice. Both make the next failure depend on the mesh more than
/// the collapse load of a smooth profile does (docs/uniform-weathering.md). Here:
///
/// 1. the outline is the mesh's boundary loop; its vertices that were on the surface before
///    the removal stay where they are, and each run of newly exposed ones (the cut) is
///    smoothed by two passes of the (1/4, 1/2, 1/4) filter between its two fixed
///    neighbours, then resampled at equal arc lengths of at most h;
/// 2. the polygon so found is filled afresh at h (`talus_geometry::fill_polygon`: particles
///    on its edges, a triangular lattice inside);
/// 3. each new particle takes the state of the nearest old one
///    ([`Simulation::refilled`]), and the body is meshed with the polygon as its known
///    boundary.
///
/// The next state re-equilibrates the mapped stresses. This is the one place the recession
/// maps state between particles; the area change is reported
/// ([`RecessionFailure::resurface_area_change`]).
pub fn reseeded(sim: &Simulation, was_boundary: &[bool]) -> Result<Option<Simulation>, PfemError> {
    let h = uniform_spacing(sim)?;
    let loops = boundary_loops(&sim.mesh())?;
    let [outline] = loops.as_slice() else {
        return Ok(None);
    };
    let v = &outline.vertices;
    let m = v.len();
    let mut seen = vec![false; sim.particles().len()];
    for &k in v {
        if std::mem::replace(&mut seen[k], true) {
            return Ok(None);
        }
    }
    let pos = &sim.particles().position;
    let exposed: Vec<bool> = v.iter().map(|&k| !was_boundary[k]).collect();
    let Some(s) = (0..m).find(|&i| !exposed[i]) else {
        return Ok(None);
    };
    if exposed.iter().all(|&e| !e) {
        return Ok(None);
    }
    let mut polygon = Vec::with_capacity(m);
    let mut i = 0;
    while i < m {
        let a = pos[v[(s + i) % m]];
        polygon.push(a);
        let mut run = Vec::new();
        let mut j = i + 1;
        while j < m && exposed[(s + j) % m] {
            run.push(pos[v[(s + j) % m]]);
            j += 1;
        }
        if !run.is_empty() {
            let b = pos[v[(s + j) % m]];
            polygon.extend(smoothed_run(a, &run, b, h));
        }
        i = j;
    }
    let polygon = Polygon::new(polygon)?;
    let cloud = fill_polygon(&polygon, h)?;
    Ok(Some(sim.refilled(cloud.points, &cloud.boundary_edges)?))
}

/// The run of points between the fixed ends `a` and `b`, smoothed by two passes of the
/// (1/4, 1/2, 1/4) filter and resampled at equal arc lengths of at most `h`: the interior
/// points of the resampled polyline, `a` and `b` excluded.
fn smoothed_run(a: [f64; 2], run: &[[f64; 2]], b: [f64; 2], h: f64) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = std::iter::once(a)
        .chain(run.iter().copied())
        .chain(std::iter::once(b))
        .collect();
    for _ in 0..2 {
        let q = p.clone();
        for i in 1..p.len() - 1 {
            for d in 0..2 {
                p[i][d] = 0.25 * q[i - 1][d] + 0.5 * q[i][d] + 0.25 * q[i + 1][d];
            }
        }
    }
    let seg: Vec<f64> = p
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .collect();
    let total: f64 = seg.iter().sum();
    let parts = ((total / h) - 1e-9).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(parts.saturating_sub(1));
    let (mut k, mut walked) = (0, 0.0);
    for t in 1..parts {
        let target = total * t as f64 / parts as f64;
        while k + 1 < seg.len() && walked + seg[k] < target {
            walked += seg[k];
            k += 1;
        }
        let f = if seg[k] > 0.0 {
            ((target - walked) / seg[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([
            p[k][0] + f * (p[k + 1][0] - p[k][0]),
            p[k][1] + f * (p[k + 1][1] - p[k][1]),
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{midpoint_between, smoothed_run};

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

    #[test]
    fn a_straight_run_stays_straight_and_is_resampled_at_most_h_apart() {
        let run: Vec<[f64; 2]> = (1..10)
            .map(|k| [0.37 * k as f64, 0.74 * k as f64])
            .collect();
        let (a, b) = ([0.0, 0.0], [3.7, 7.4]);
        let h = 1.0;
        let out = smoothed_run(a, &run, b, h);
        let total = 3.7f64.hypot(7.4);
        assert_eq!(out.len() + 1, (total / h).ceil() as usize);
        let pts: Vec<[f64; 2]> = std::iter::once(a).chain(out).chain([b]).collect();
        for w in pts.windows(2) {
            let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            assert!(
                (len - total / (pts.len() - 1) as f64).abs() < 1e-12,
                "{len}"
            );
            // On the line y = 2x.
            assert!((w[1][1] - 2.0 * w[1][0]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_staircase_is_flattened() {
        // Steps of half a spacing about the line y = 0.
        let run: Vec<[f64; 2]> = (1..20)
            .map(|k| [0.5 * k as f64, if k % 2 == 0 { 0.25 } else { -0.25 }])
            .collect();
        let out = smoothed_run([0.0, 0.25], &run, [10.0, 0.25], 1.0);
        // The filter removes the alternation; what is left is the ends' pull, under h/8.
        for p in &out {
            assert!(p[1].abs() < 0.125, "{p:?}");
        }
        // About 10 m long: ten or eleven parts of at most h.
        assert!((9..=10).contains(&out.len()), "{}", out.len());
        let pts: Vec<[f64; 2]> = std::iter::once([0.0, 0.25])
            .chain(out)
            .chain([[10.0, 0.25]])
            .collect();
        for w in pts.windows(2) {
            assert!((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) <= 1.0 + 1e-12);
        }
    }
}
