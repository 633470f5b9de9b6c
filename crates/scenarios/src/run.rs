//! Running a scene: the step loop with progress, the series table, ParaView frames, the
//! summary and the plots (DESIGN.md §8).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::Serialize;
use talus_pfem::campaign::{Campaign, End, Keep, NoWeathering, Search, Sink, StateEvent};
use talus_pfem::reduction::FailureCriterion;
use talus_pfem::{PfemError, Simulation};

use crate::output::{FieldData, Frame, LinePlot, OutputError, Series, Style, write_figure};
use crate::reference::SlidingBlockReference;

mod checkpoint;
mod evolution;
mod front;
mod out_dir;
mod output;
mod plain;
mod plots;
mod recession;
mod wall;

pub use checkpoint::CHECKPOINT;
pub use out_dir::{Existing, MANIFEST, Manifest, read_manifest};
use output::RunOutput;

use crate::scene::{Benchmark, Scene, SceneError};
pub use evolution::{
    DriftSummary, FACE_EXPOSED_RATIO, FaceJudgement, UNDISTURBED_DRIFT_BAR, UNEXPLAINED_DRIFT_BAR,
};
pub use front::{
    BalanceSummary, CostSummary, DEFAULT_ONSET_STEP, DEFAULT_ONSET_TOLERANCE, DISPLACED_RATIO,
    FRONT_COLUMNS, FrontSummary, MotionSummary, OnsetSummary, SNAPSHOT_TIMES, SnapshotSummary,
};
pub use recession::{
    FailureSummary, RECESSION_COLUMNS, RecessionSummary, ReferenceComparison, outline,
    reference_sequence,
};
pub use wall::{MEDIAN_WINDOW, WALL_COLUMNS, WallGauge, WallLoad, WallSummary, WallTracker};

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is invalid; nothing was written.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Writing the summary failed.
    #[error("writing {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The output folder cannot take the run; nothing was written.
    #[error("the output folder {}: {reason}", path.display())]
    OutFolder {
        /// The folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A benchmark's reference could not be computed, or the scene has nothing to measure
    /// it on.
    #[error("{0}")]
    Reference(String),
    /// A checkpoint cannot be written, read, or resumed from.
    #[error("the checkpoint {}: {reason}", path.display())]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The run was interrupted (SIGINT, SIGTERM): its checkpoint and its summary (status
    /// `interrupted`) were written, and `talus run --resume` continues it.
    #[error("the run was interrupted at t = {time} s; its checkpoint is {}", checkpoint.display())]
    Interrupted {
        /// The simulated time reached (s).
        time: f64,
        /// The checkpoint to resume from.
        checkpoint: PathBuf,
    },
    /// The simulation stopped; the last good state and the summary were written.
    #[error("the run stopped at t = {time} s: {source}")]
    Stopped {
        /// The simulated time reached (s).
        time: f64,
        /// Why.
        #[source]
        source: PfemError,
        /// The summary written (status `stopped`), absent if the run stopped before it had
        /// one to write (in the geostatic state of a front run).
        summary: Option<Box<Summary>>,
    },
}

/// How to run a scene.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The output folder (created if missing; see [`Existing`] for one that is not empty).
    pub out_dir: PathBuf,
    /// What to do if the output folder holds an earlier run. Default: refuse.
    pub existing: Existing,
    /// Write every n-th cone program the run solves to `OUT/programs` (for
    /// `cargo xtask solver-bench --programs`). Default: none.
    pub capture_programs: Option<u64>,
    /// Show a progress bar on standard error (hidden anyway when it is not a terminal).
    pub progress: bool,
    /// Write ParaView frames.
    pub frames: bool,
    /// Write SVG plots.
    pub plots: bool,
    /// Continue the run in `out_dir` from its checkpoint (`talus run --resume`) instead of
    /// starting anew. Default: false.
    pub resume: bool,
    /// A flag that, once set (by SIGINT or SIGTERM), makes the run stop at the next state
    /// with a checkpoint and an `interrupted` summary. Default: none.
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl RunOptions {
    /// Every output, with a progress bar, into `out_dir`.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            existing: Existing::Refuse,
            capture_programs: None,
            progress: true,
            frames: true,
            plots: true,
            resume: false,
            interrupt: None,
        }
    }
}

/// The headline numbers of a run and its cost, written to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The scene's name.
    pub scene: String,
    /// The scene's description.
    pub description: String,
    /// `completed`, `stopped` if a step failed, or `interrupted` (SIGINT, SIGTERM) with a
    /// checkpoint to resume from.
    pub status: String,
    /// The checkpoint an interrupted run can be resumed from (absent for other runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<String>,
    /// Why the run stopped, if it did.
    pub failure: Option<String>,
    /// Particles in the scene.
    pub particles: usize,
    /// Triangles of the final mesh.
    pub triangles: usize,
    /// The time step Δt (s).
    pub dt: f64,
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Cone programs solved (retries and friction iterations included).
    pub solves: u64,
    /// Steps that needed Δt halved.
    pub retried_steps: u64,
    /// Interior-point iterations, all solves.
    pub solver_iterations: u64,
    /// Solves that the structured backend handed to Clarabel (0 with Clarabel itself).
    pub solver_fallbacks: u64,
    /// Wall time of the whole run, outputs included (s).
    pub wall_time: f64,
    /// Wall time assembling programs (s).
    pub assembly_time: f64,
    /// Wall time in the solver (s).
    pub solve_time: f64,
    /// Wall time remeshing and building cells (s).
    pub remesh_time: f64,
    /// The mesh area at the start and at the end (m² per metre).
    pub area: [f64; 2],
    /// The comparison with the scene's reference, if it has one.
    pub benchmark: Option<BenchmarkSummary>,
    /// The failures of a uniform-weathering run, in order (absent for other runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failures: Option<Vec<FailureSummary>>,
    /// The rest of a uniform-weathering run's results (absent for other runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recession: Option<RecessionSummary>,
    /// The results of a front-weathering (transport-limited) run (absent for other runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub front: Option<FrontSummary>,
    /// The retaining wall's loads (absent without a `[walls]` table of positive height).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walls: Option<WallSummary>,
    /// What the active region did (absent without `[effects] active_region`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region: Option<RegionSummary>,
    /// How the structured backend's solves started (absent when none started warm: every
    /// Clarabel run, and structured runs with `[solver] warm_start = false`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<WarmStartSummary>,
}

/// The warm starts of a run's structured solves ([`solve_from`](crate::pfem::conic::solve_from)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WarmStartSummary {
    /// Solves that started from the last solved program's point and ended solved.
    pub warm: u64,
    /// Solves whose warm start ended otherwise and that were solved again from the cold
    /// start (their iterations count both runs).
    pub restarted: u64,
}

impl WarmStartSummary {
    /// The summary of `stats`, `None` if no solve started warm.
    pub fn of(stats: &talus_pfem::RunStats) -> Option<WarmStartSummary> {
        (stats.warm_starts + stats.warm_restarts > 0).then_some(WarmStartSummary {
            warm: stats.warm_starts,
            restarted: stats.warm_restarts,
        })
    }
}

/// The active region's part of `summary.json` (docs/active-region.md).
#[derive(Debug, Clone, Serialize)]
pub struct RegionSummary {
    /// The mean fraction of the free degrees of freedom that the dynamic sub-steps solved
    /// (a whole sub-step counts 1).
    pub mean_active_fraction: Option<f64>,
    /// An estimate of the time the region sub-steps would have taken as whole programs, from
    /// the whole sub-steps' time per degree of freedom (s).
    pub whole_estimate: Option<f64>,
    /// That estimate less the region sub-steps' time (s).
    pub time_saved: Option<f64>,
    /// The region's counters.
    pub stats: talus_pfem::RegionStats,
}

/// The three region columns of a series row: the region's free degrees of freedom, its
/// yield cones and its re-solves (zeros without a region).
pub(crate) fn region_columns(report: Option<&talus_pfem::StepReport>) -> [f64; 3] {
    match report.and_then(|r| r.region) {
        Some(r) => [r.dofs as f64, r.cones as f64, f64::from(r.resolves)],
        None => [0.0; 3],
    }
}

impl Summary {
    /// The headline numbers every run has, from the simulation's state and the run's
    /// work; the benchmark and the recession parts are left empty.
    fn of_run(
        scene: &Scene,
        sim: &Simulation,
        stats: &talus_pfem::RunStats,
        stopped: Option<&PfemError>,
        wall_time: f64,
        area0: f64,
    ) -> Self {
        Summary {
            scene: scene.info.name.clone(),
            description: scene.info.description.clone(),
            status: if stopped.is_some() {
                "stopped".into()
            } else {
                "completed".into()
            },
            checkpoint: None,
            failure: stopped.map(|e| e.to_string()),
            particles: sim.particles().len(),
            triangles: sim.triangles().len(),
            dt: scene.time.dt,
            simulated_time: sim.time(),
            steps: stats.steps,
            solves: stats.solves,
            retried_steps: stats.retried_steps,
            solver_iterations: stats.solver_iterations,
            solver_fallbacks: stats.solver_fallbacks,
            wall_time,
            assembly_time: stats.assembly_time,
            solve_time: stats.solve_time,
            remesh_time: stats.remesh_time,
            area: [area0, sim.area()],
            benchmark: None,
            failures: None,
            recession: None,
            front: None,
            walls: None,
            region: sim.params().region.map(|_| {
                let st = *sim.region_stats();
                RegionSummary {
                    mean_active_fraction: st.mean_active_fraction(),
                    whole_estimate: st.whole_estimate(),
                    time_saved: st.time_saved(),
                    stats: st,
                }
            }),
            warm_start: WarmStartSummary::of(stats),
        }
    }
}

/// A run compared with its benchmark's reference.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum BenchmarkSummary {
    /// The sliding block (paper section 4).
    SlidingBlock {
        /// The reference's parameters and acceleration a (m/s²).
        slope_deg: f64,
        /// The interface friction angle (degrees).
        friction_deg: f64,
        /// The interface cohesion (Pa).
        cohesion: f64,
        /// a = g sin β − g cos β tan φ − cA/m (m/s²); the block sticks if a ≤ 0.
        acceleration: f64,
        /// Whether the reference block sticks.
        sticks: bool,
        /// The analytical slide S at the final time (m).
        reference_slide: f64,
        /// The computed slide of the block's centre of mass (m).
        slide: f64,
        /// |slide − S| (m).
        absolute_error: f64,
        /// |slide − S| / S, absent for a sticking block.
        relative_error: Option<f64>,
        /// The deepest penetration of the plane seen over the run (m).
        max_penetration: f64,
        /// The relative change of the block's area over the run.
        area_change: f64,
    },
}

/// Per-run state of a benchmark's measurements.
enum Probe {
    None,
    SlidingBlock {
        reference: SlidingBlockReference,
        start: [f64; 2],
        max_penetration: f64,
    },
}

impl Probe {
    fn new(scene: &Scene, sim: &Simulation) -> Self {
        match scene.benchmark {
            Some(Benchmark::SlidingBlock {
                slope_deg,
                friction_deg,
                cohesion,
                interface_area,
                mass,
            }) => Probe::SlidingBlock {
                reference: SlidingBlockReference {
                    slope_deg,
                    friction_deg,
                    cohesion,
                    interface_area,
                    mass,
                    gravity: scene.gravity[0].hypot(scene.gravity[1]),
                },
                start: sim.particles().centre_of_mass(),
                max_penetration: 0.0,
            },
            _ => Probe::None,
        }
    }

    fn columns(&self) -> &'static [&'static str] {
        match self {
            Probe::None => &[],
            Probe::SlidingBlock { .. } => &["slide_distance", "slide_reference", "penetration"],
        }
    }

    /// The down-slope displacement of the centre of mass and the penetration now.
    fn sliding(reference: &SlidingBlockReference, start: [f64; 2], sim: &Simulation) -> (f64, f64) {
        let b = reference.slope_deg.to_radians();
        let c = sim.particles().centre_of_mass();
        // The plane rises along (cos β, sin β) through the origin; down-slope is opposite.
        let slide = -((c[0] - start[0]) * b.cos() + (c[1] - start[1]) * b.sin());
        let penetration = sim
            .particles()
            .position
            .iter()
            .map(|p| p[0] * b.sin() - p[1] * b.cos())
            .fold(0.0, f64::max);
        (slide, penetration)
    }

    fn record(&mut self, sim: &Simulation, row: &mut Vec<f64>) {
        if let Probe::SlidingBlock {
            reference,
            start,
            max_penetration,
        } = self
        {
            let (slide, pen) = Self::sliding(reference, *start, sim);
            *max_penetration = max_penetration.max(pen);
            row.extend([slide, reference.slide_distance(sim.time()), pen]);
        }
    }

    fn summary(&self, sim: &Simulation, area0: f64) -> Option<BenchmarkSummary> {
        match self {
            Probe::None => None,
            Probe::SlidingBlock {
                reference,
                start,
                max_penetration,
            } => {
                let (slide, pen) = Self::sliding(reference, *start, sim);
                let s = reference.slide_distance(sim.time());
                let err = (slide - s).abs();
                Some(BenchmarkSummary::SlidingBlock {
                    slope_deg: reference.slope_deg,
                    friction_deg: reference.friction_deg,
                    cohesion: reference.cohesion,
                    acceleration: reference.acceleration(),
                    sticks: reference.sticks(),
                    reference_slide: s,
                    slide,
                    absolute_error: err,
                    relative_error: (!reference.sticks()).then(|| err / s),
                    max_penetration: max_penetration.max(pen),
                    area_change: (sim.area() - area0) / area0,
                })
            }
        }
    }
}

/// The columns of `series.csv` that every run has.
pub const SERIES_COLUMNS: &[&str] = &[
    "t",
    "kinetic_energy",
    "max_speed",
    "com_x",
    "com_y",
    "iterations",
    "solver_fallbacks",
    "substeps",
    "contacts",
    "boundary_force_x",
    "boundary_force_y",
    "region_dofs",
    "region_cones",
    "region_resolves",
];

/// A ParaView frame of the simulation's current state, every particle field included.
pub fn frame(sim: &Simulation) -> Frame {
    let p = sim.particles();
    Frame::new(p.position.clone(), sim.triangles().to_vec())
        .with_field("velocity", FieldData::Vector(p.velocity.clone()))
        .with_field("displacement", FieldData::Vector(p.displacement.clone()))
        .with_field("stress", FieldData::Stress(p.stress.clone()))
        .with_field(
            "plastic_strain",
            FieldData::Scalar(p.plastic_strain.clone()),
        )
        .with_field("mass", FieldData::Scalar(p.mass.clone()))
        .with_field("cohesion", FieldData::Scalar(p.cohesion.clone()))
        .with_field("damage", FieldData::Scalar(p.damage.clone()))
        .with_field("spacing", FieldData::Scalar(p.spacing.clone()))
        .with_field(
            "initial_position",
            FieldData::Vector(p.initial_position.clone()),
        )
        .with_field(
            "material",
            FieldData::Int(p.material.iter().map(|&m| m as i64).collect()),
        )
        .with_field(
            "fixed",
            // 0 free, 1 fixed in x, 2 fixed in y, 3 fixed in both.
            FieldData::Int(
                p.fixed
                    .iter()
                    .map(|f| i64::from(f[0]) + 2 * i64::from(f[1]))
                    .collect(),
            ),
        )
}

/// The outputs of a run without weathering as its campaign goes: the series (every
/// `series_interval` and the last step), the frames, the benchmark's probe and the progress.
struct StepSink {
    output: RunOutput,
    row: Vec<f64>,
    probe: Probe,
    series_interval: f64,
    next_row: f64,
    eps: f64,
    last_row_time: f64,
    step: u64,
    /// When checkpoints are due.
    schedule: checkpoint::Schedule,
    /// The checkpoints' header.
    header: checkpoint::Header,
    /// When the run began (shifted back by a resumed run's earlier wall time).
    wall: Instant,
    /// The retaining wall's gauge, if the scene has a wall.
    wall_gauge: Option<WallGauge>,
    /// The retaining wall's peaks.
    wall_tracker: WallTracker,
}

impl StepSink {
    /// The sink of a plain run of `scene` into `output`, its series of `width` columns.
    fn new(
        scene: &Scene,
        options: &RunOptions,
        output: RunOutput,
        probe: Probe,
        width: usize,
        wall: Instant,
    ) -> Self {
        StepSink {
            output,
            row: Vec::with_capacity(width),
            probe,
            series_interval: scene.output.series_interval,
            next_row: scene.output.series_interval,
            eps: 1e-9 * scene.time.dt,
            last_row_time: 0.0,
            step: 0,
            schedule: checkpoint::Schedule::new(scene, options),
            header: checkpoint::header(scene, options, "plain", 0.0, 0.0),
            wall,
            wall_gauge: WallGauge::of(scene),
            wall_tracker: WallTracker::default(),
        }
    }

    /// One row of the series, `report` the step's.
    fn write_row(
        &mut self,
        sim: &Simulation,
        report: Option<&talus_pfem::StepReport>,
    ) -> Result<(), RunError> {
        let p = sim.particles();
        let c = p.centre_of_mass();
        let force = sim
            .boundary_forces()
            .iter()
            .fold([0.0, 0.0], |a, f| [a[0] + f[0], a[1] + f[1]]);
        self.row.clear();
        self.row.extend([
            sim.time(),
            p.kinetic_energy(),
            p.max_speed(),
            c[0],
            c[1],
            report.map_or(0.0, |r| r.iterations as f64),
            report.map_or(0.0, |r| r.solver_fallbacks as f64),
            report.map_or(0.0, |r| f64::from(r.substeps)),
            report.map_or(0.0, |r| r.contacts as f64),
            force[0],
            force[1],
        ]);
        self.row.extend(region_columns(report));
        self.probe.record(sim, &mut self.row);
        if let Some(gauge) = &self.wall_gauge {
            self.row.extend(gauge.load(sim).columns());
        }
        self.output.row(&self.row)?;
        self.last_row_time = sim.time();
        Ok(())
    }

    /// Takes the wall's load after a state into its peaks: every state, whether or not
    /// it gets a row of the series.
    fn record_wall(&mut self, sim: &Simulation) {
        if let Some(gauge) = &self.wall_gauge {
            self.wall_tracker.record(&gauge.load(sim), sim.time());
        }
    }
}

impl Sink<NoWeathering> for StepSink {
    type Error = RunError;

    fn state(&mut self, e: &StateEvent<'_>, _w: &NoWeathering) -> Result<(), RunError> {
        let sim = e.sim;
        let t = sim.time();
        let eps = self.eps;
        self.record_wall(sim);
        if self.series_interval <= 0.0 || t + eps >= self.next_row || e.last {
            self.write_row(sim, e.report)?;
            if self.series_interval > 0.0 {
                while self.next_row <= t + eps {
                    self.next_row += self.series_interval;
                }
            }
        }
        self.output.scheduled_frame(sim, e.last)?;
        self.step += 1;
        if let Some(bar) = self.output.progress() {
            bar.set_position(self.step);
            bar.set_message(format!("{:.3} s", sim.time()));
        }
        Ok(())
    }

    fn pause(&mut self) -> bool {
        self.schedule.due()
    }
}

/// Runs `scene`, writing `summary.json`, `series.csv`, `frames.pvd` with its `.vtu` frames and
/// SVG plots into `options.out_dir`.
///
/// The scene is built (and so fully validated) before anything is written: a bad scene
/// leaves no folder behind. The folder must be empty or new, or hold an earlier run that
/// [`RunOptions::existing`] allows to be replaced; its manifest (`talus-run.json`) says
/// whether the run is still going, and lists the files it wrote once it ends. A step that fails even with Δt halved stops the run: the last
/// good state is written as a final frame, the summary says why, and the error is returned.
pub fn run(scene: &Scene, options: &RunOptions) -> Result<Summary, RunError> {
    let wall = Instant::now();
    let sim = scene.build()?;
    let out = &options.out_dir;
    let name = &scene.info.name;
    if options.resume {
        out_dir::resumable(out, name)?;
        let header = checkpoint::read_header(out)?;
        if let Some(reason) = checkpoint::mismatch(&header, scene, options) {
            return Err(RunError::Checkpoint {
                path: out.join(CHECKPOINT),
                reason,
            });
        }
        checkpoint::remove_temporaries(out);
        out_dir::mark_running(out, name)?;
    } else {
        out_dir::prepare(out, options.existing, name)?;
    }
    let capture = options.capture_programs.filter(|&n| n > 0);
    let programs = out.join("programs");
    if let Some(every) = capture {
        talus_pfem::conic::capture::capture_every(&programs, every).map_err(|source| {
            RunError::Io {
                path: programs.clone(),
                source,
            }
        })?;
    }
    let result = run_scene(scene, options, wall, sim);
    if capture.is_some() {
        // Capture is process-wide: it ends with the run that asked for it.
        let _ = talus_pfem::conic::capture::capture_every(&programs, 0);
    }
    match &result {
        Ok(summary) => {
            checkpoint::remove(out);
            out_dir::finish(out, name, &summary.status)?
        }
        Err(RunError::Interrupted { .. }) => {
            checkpoint::remove_temporaries(out);
            out_dir::finish(out, name, "interrupted")?
        }
        // Any other error but the solver's (an output that could not be written, a
        // checkpoint that does not fit) leaves the checkpoint, if there is one, to resume
        // from. The run's own error is the one to report.
        Err(e) if !matches!(e, RunError::Stopped { .. }) && out.join(CHECKPOINT).is_file() => {
            checkpoint::remove_temporaries(out);
            let _ = out_dir::finish(out, name, "interrupted");
        }
        Err(_) => {
            checkpoint::remove(out);
            let _ = out_dir::finish(out, name, "stopped");
        }
    }
    result
}

/// A run into the prepared output folder.
fn run_scene(
    scene: &Scene,
    options: &RunOptions,
    wall: Instant,
    mut sim: Simulation,
) -> Result<Summary, RunError> {
    match scene.weathering {
        Some(crate::scene::WeatheringSpec::Front { .. }) => {
            return front::run_front(scene, options, wall, sim);
        }
        Some(_) if options.resume => {
            return Err(RunError::Checkpoint {
                path: options.out_dir.join(CHECKPOINT),
                reason: "uniform-weathering runs write no checkpoints and cannot be resumed".into(),
            });
        }
        Some(_) => return recession::run_recession(scene, options, wall, sim),
        None => {}
    }
    let probe = Probe::new(scene, &sim);
    let mut columns: Vec<&str> = SERIES_COLUMNS.to_vec();
    columns.extend(probe.columns());
    if scene.wall_boundary().is_some() {
        columns.extend(WALL_COLUMNS);
    }
    let n_steps = scene.time.steps();
    let (mut campaign, mut sink, area0) = if options.resume {
        plain::resume(scene, options, &mut sim, &columns, probe)?
    } else {
        let area0 = sim.area();
        let frames = scene.output.frame_interval;
        let output = RunOutput::create(options, &columns, &sim, frames, scene.time.dt)?;
        let mut sink = StepSink::new(scene, options, output, probe, columns.len(), wall);
        sink.record_wall(&sim);
        sink.write_row(&sim, None)?;
        let search = Search::Steps { count: n_steps };
        let campaign = Campaign::new(NoWeathering, (), Keep, search, 0.0);
        (campaign, sink, area0)
    };
    sink.output
        .step_progress(options, n_steps, &scene.info.name, "t = {msg}");
    if let Some(bar) = sink.output.progress() {
        bar.set_position(sink.step);
    }
    let end = plain::run_campaign(&mut campaign, &mut sim, &mut sink, area0)?;
    let interrupted = matches!(end, Ok(End::Paused));
    let failure = match end {
        Ok(_) => None,
        Err(e) => {
            // The last good state (sub-steps that converged before the failure may have
            // advanced it) gets its row and its frame.
            if sim.time() > sink.last_row_time {
                sink.write_row(&sim, None)?;
            }
            sink.output.last_good_state(&sim, sim.time())?;
            Some(e)
        }
    };
    sink.output.finish_progress();

    let mut summary = Summary::of_run(
        scene,
        &sim,
        &campaign.state.work(&sim),
        failure.as_ref(),
        sink.wall.elapsed().as_secs_f64(),
        area0,
    );
    summary.benchmark = sink.probe.summary(&sim, area0);
    summary.walls = (sink.wall_gauge.as_ref()).map(|g| {
        let (lo, hi) = scene.vertical_extent();
        WallSummary::new(g, &sink.wall_tracker, &sim, hi - lo)
    });
    if interrupted {
        summary.status = "interrupted".into();
        summary.checkpoint = Some(CHECKPOINT.into());
    } else if options.plots {
        // An interrupted run's plots are left to the resumed run.
        write_plots(&sink.output, &summary, scene.output.png)?;
    }
    sink.output.summary(&summary)?;
    ending(summary, failure, interrupted, sim.time(), &options.out_dir)
}

/// How a run that wrote its `summary` at simulated time `time` ends: stopped by the solver's
/// `failure`, interrupted (its checkpoint in `out_dir`), or completed.
pub(crate) fn ending(
    summary: Summary,
    failure: Option<PfemError>,
    interrupted: bool,
    time: f64,
    out_dir: &Path,
) -> Result<Summary, RunError> {
    match failure {
        Some(source) => Err(RunError::Stopped {
            time,
            source,
            summary: Some(Box::new(summary)),
        }),
        None if interrupted => Err(RunError::Interrupted {
            time,
            checkpoint: out_dir.join(CHECKPOINT),
        }),
        None => Ok(summary),
    }
}

/// The name of a failure criterion in `summary.json`, and the failure index it reached.
pub(crate) fn criterion_name(c: &FailureCriterion) -> (&'static str, Option<f64>) {
    match *c {
        FailureCriterion::Displacement { index } => ("displacement", Some(index)),
        FailureCriterion::NoAdmissibleState { .. } => ("no-admissible-state", None),
        FailureCriterion::MeshInverted { .. } => ("mesh-inverted", None),
        FailureCriterion::Sliding { .. } => ("sliding", None),
    }
}

/// The run's plots from its series: kinetic energy against time, and the benchmark's curve
/// against its reference; also as PNG if `png`.
fn write_plots(output: &RunOutput, summary: &Summary, png: bool) -> Result<(), RunError> {
    let out = output.dir();
    let table = output.series();
    let col = |name: &str| table.column(name).unwrap_or(&[]);
    let t = col("t");
    let pairs = |y: &[f64]| t.iter().zip(y).map(|(&a, &b)| [a, b]).collect::<Vec<_>>();
    let energy = LinePlot::new(
        format!("{}: kinetic energy", summary.scene),
        "t (s)",
        "kinetic energy (J/m)",
    )
    .with_series(Series::new(
        "kinetic energy",
        pairs(col("kinetic_energy")),
        Style::Line,
    ));
    write_figure(out.join("kinetic_energy.svg"), &energy, png)?;
    if table.column("slide_distance").is_some() {
        let plot = LinePlot::new(
            format!("{}: slide distance", summary.scene),
            "t (s)",
            "slide distance (m)",
        )
        .with_series(Series::new(
            "N-PFEM",
            pairs(col("slide_distance")),
            Style::Line,
        ))
        .with_series(Series::new(
            "analytical",
            pairs(col("slide_reference")),
            Style::Dashed,
        ));
        write_figure(out.join("slide_distance.svg"), &plot, png)?;
    }
    Ok(())
}
