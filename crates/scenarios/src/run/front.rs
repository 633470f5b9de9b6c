//! Running a front-weathering scene: transport-limited cliff recession (paper section 6,
//! figs. 11-14).
//!
//! The cliff starts from its geostatic state. On the paused and continuous clocks, each step
//! of Δt the [`FrontClock`] advances the real time (κ Δt while weathering; during a
//! landslide Δt, or κ Δt with a continuous clock), the front damages the particles
//! (eqs. 21-22), and one dynamic step is solved. On the event clock (the limit κ → 0,
//! [`Search::Event`]) quasi-static states advance the front while the cliff stands, each
//! onset is bracketed in the front's depth, and the landslides are stepped as on the paused
//! clock. The debris stays, flows and piles up at the toe. The series has one row per state
//! the run keeps.
//!
//! A run lasts `[time] duration`, or, with `[weathering] until`, until the front reaches a
//! WF/H or the cliff's evolution ends (the free face buried, the deposit at rest;
//! [`super::evolution`]), the duration then capping the simulated time. The deposit is
//! measured at each landslide's end, at the paper's frame times (continuous clock) or at
//! WF/H = 0.1, 0.2, … (paused and event clocks), and at the end; the summary holds the crest
//! retreat against the front's depth, the landslides, the final deposit against the
//! Fisher-Lehmann model, the drift bars, the mass and area balance and the run's cost.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use talus_pfem::campaign::{
    Campaign, CampaignError, CampaignState, CrestIndex, End, Failure, Front, Inadmissibility, Keep,
    Search, Sink, StateEvent,
};
use talus_pfem::front::{ClockMode, FrontClock, FrontParams, FrontWeathering, Phase, PhaseChange};
use talus_pfem::geometry::Polyline;
use talus_pfem::reduction::{crest, undisturbed_crest};
use talus_pfem::{PfemError, Simulation, StepReport};

use super::checkpoint::{self, Body, Header, Schedule};
use super::evolution::{DriftSummary, FaceJudgement, buried, drift, free_face};
use super::wall::{WALL_COLUMNS, WallGauge, WallSummary, WallTracker};
use super::{RunError, RunOptions, RunOutput, Summary};
use crate::output::{FieldPlot, LinePlot, Series, Style, write_figure};
use crate::scene::{Scene, Until, WeatheringSpec};

/// The simulated times (s) of the paper's figs. 12 and 13, at which a front run writes its
/// profile and damage plots (those within the run's duration, and the final state).
pub const SNAPSHOT_TIMES: [f64; 9] = [0.0, 1.5, 1.8, 2.4, 3.3, 4.1, 5.4, 8.2, 16.0];

/// A particle counts as displaced (debris, as opposed to the undisturbed zone of fig. 12)
/// once its accumulated displacement exceeds this fraction of H: the paper's failure index
/// I = d_crest / H = 3.5 × 10⁻³ (section 5), the displacement that marks a failure.
pub const DISPLACED_RATIO: f64 = 3.5e-3;

/// The columns of `series.csv` of a front run: one row per step.
pub const FRONT_COLUMNS: &[&str] = &[
    "t",
    "t_real",
    "t_real_years",
    "phase",
    "w_front",
    "wf_over_h",
    "crest_x",
    "crest_retreat_ratio",
    "max_speed",
    "body_max_speed",
    "free_particles",
    "kinetic_energy",
    "area",
    "remeshed",
    "iterations",
    "solver_fallbacks",
    "substeps",
    "contacts",
    "base_penetration",
    "wall_time",
    "region_dofs",
    "region_cones",
    "region_resolves",
];

/// The columns of `series.csv` of a front run of `scene`: [`FRONT_COLUMNS`], and
/// [`WALL_COLUMNS`] for a scene with a retaining wall.
fn front_columns(scene: &Scene) -> Vec<&'static str> {
    let mut columns = FRONT_COLUMNS.to_vec();
    if scene.wall_boundary().is_some() {
        columns.extend(WALL_COLUMNS);
    }
    columns
}

/// One landslide (dynamic phase) of a front run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MotionSummary {
    /// The simulated time it began (s).
    pub start: f64,
    /// The simulated time the motion died out (s); absent if it was still going at the end.
    pub end: Option<f64>,
    /// WF / H when it began.
    pub wf_over_h: f64,
    /// CR / H when it began (absent without a crest).
    pub crest_retreat_before: Option<f64>,
    /// CR / H when it ended (absent without a crest, or if it had not ended).
    pub crest_retreat_after: Option<f64>,
    /// The fastest speed of a particle of the body (in some triangle) during it (m/s).
    pub max_speed: f64,
    /// The onset the event clock found (absent on the other clocks, whose landslides start
    /// when the body moves faster than the start speed).
    pub onset: Option<OnsetSummary>,
    /// The state and the deposit when the motion ended (absent if it had not).
    pub end_state: Option<SnapshotSummary>,
}

/// The onset of a landslide on the event clock: what failed, and the search that found it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct OnsetSummary {
    /// `"no-admissible-state"`, `"displacement"` (the crest index reached its threshold),
    /// `"mesh-inverted"` or `"sliding"` (the state's contacts keep sliding).
    pub criterion: String,
    /// The crest index reached, for the displacement criterion.
    pub failure_index: Option<f64>,
    /// Quasi-static states solved in the weathering phase before it, trials included.
    pub states: u64,
    /// Particles of the failed mass (those that move with the mechanism).
    pub failed_particles: usize,
}

/// The mass and area balance of a front run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BalanceSummary {
    /// Particles at the start and at the end (no particle is created or lost).
    pub particles: [usize; 2],
    /// Total mass at the start and at the end (kg per metre).
    pub mass: [f64; 2],
    /// The body's area (sum of the cells) after the geostatic state and at the end (m² per
    /// metre).
    pub area: [f64; 2],
    /// (area_end − area_start) / area_start.
    pub area_drift: f64,
    /// The largest |area − area_start| / area_start over the run.
    pub max_area_drift: f64,
    /// The sum over remeshes of the area after minus before (m² per metre).
    pub remesh_area_change: f64,
    /// The sum over remeshes of |area after − area before| (m² per metre).
    pub remesh_area_variation: f64,
    /// The deepest any particle ended behind a rigid boundary (m, 0 if none).
    pub final_penetration: f64,
    /// The deepest any particle was behind a rigid boundary at the end of a step (m).
    pub max_penetration: f64,
    /// The mean particle spacing h (m), for scale.
    pub mean_spacing: f64,
}

impl BalanceSummary {
    /// (mass_end − mass_start) / mass_start.
    pub fn mass_change(&self) -> f64 {
        (self.mass[1] - self.mass[0]) / self.mass[0]
    }

    /// The deepest any particle ended behind a rigid boundary, over the mean spacing.
    pub fn final_penetration_ratio(&self) -> f64 {
        self.final_penetration / self.mean_spacing
    }

    /// The deepest any particle was behind a rigid boundary at the end of a step, over the
    /// mean spacing.
    pub fn max_penetration_ratio(&self) -> f64 {
        self.max_penetration / self.mean_spacing
    }
}

/// Where a front run's wall time went (s).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CostSummary {
    /// The whole run, outputs included.
    pub wall_time: f64,
    /// Assembling the cone programs.
    pub assembly_time: f64,
    /// In the solver (its setup included).
    pub solve_time: f64,
    /// Remeshing and building smoothing cells.
    pub remesh_time: f64,
    /// Writing the series, frames, plots and summary.
    pub output_time: f64,
    /// The rest: weathering, contact detection, motion detection, bookkeeping.
    pub other_time: f64,
    /// Steps, the geostatic state included.
    pub steps: u64,
    /// Cone programs solved.
    pub solves: u64,
    /// Remeshes.
    pub remeshes: u64,
    /// Interior-point iterations.
    pub solver_iterations: u64,
    /// Solves that the structured backend handed to Clarabel.
    pub solver_fallbacks: u64,
}

/// A state measured as the final deposit is: at one of the paper's frame times or WF/H
/// (figs. 12-14), at a landslide's end, or at the end of the run. The bars on the face and
/// the scree can be read before the scree has buried the face, as well as at the end.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SnapshotSummary {
    /// The simulated time (s): for a frame of the continuous clock, one of
    /// [`SNAPSHOT_TIMES`] after 0.
    pub time: f64,
    /// Whether a landslide was running (`true`) or the front weathering (`false`).
    pub dynamic: bool,
    /// WF / H.
    pub wf_over_h: f64,
    /// CR / H (absent without a crest on the top level).
    pub crest_retreat_ratio: Option<f64>,
    /// The largest speed of a particle of the body (m/s).
    pub body_max_speed: f64,
    /// Every particle of the body slower than the motion thresholds' `stop_speed`.
    pub at_rest: bool,
    /// The deposit as [`FrontSummary::deposit`] measures it (absent if it could not be
    /// analysed, with the reason in `deposit_error`).
    pub deposit: Option<crate::deposit::DepositSummary>,
    /// Why the deposit could not be analysed (before the first landslide: no debris).
    pub deposit_error: Option<String>,
    /// The free face's exposed height, crest to scree top (m; absent without a deposit or a
    /// crest).
    pub exposed_face_height: Option<f64>,
    /// The free face judged where exposed over 0.2 H (absent otherwise).
    pub face: Option<FaceJudgement>,
    /// Whether the free face is buried (the scree's top within one spacing of the crest's
    /// level, or no exposed undisturbed face left).
    pub buried: bool,
    /// The two drift bars.
    pub drift: DriftSummary,
}

/// The front part of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FrontSummary {
    /// The speed-up ratio κ.
    pub time_scale: f64,
    /// Whether weathering paused while something moved (`"paused"`) or not
    /// (`"continuous"`).
    pub clock: talus_pfem::front::ClockMode,
    /// v_front (m/s of real time).
    pub front_speed: f64,
    /// v_front (m per year).
    pub front_speed_per_year: f64,
    /// W_D (m).
    pub width: f64,
    /// The cliff height H (m).
    pub height: f64,
    /// The initial crest (m).
    pub initial_crest: [f64; 2],
    /// The front's final depth W_front (m) and over H.
    pub final_front_depth: f64,
    /// WF / H at the end.
    pub final_wf_over_h: f64,
    /// CR / H at the end (absent without a crest on the top level).
    pub final_crest_retreat_ratio: Option<f64>,
    /// The real time reached (s) and in years.
    pub final_real_time: f64,
    /// The real time reached in years.
    pub final_real_time_years: f64,
    /// Simulated time in weathering phases (s).
    pub weathering_time: f64,
    /// Simulated time in dynamic phases (s).
    pub dynamic_time: f64,
    /// The event clock's step in the front's depth between quasi-static states and its
    /// onsets' bracket (m; absent on the other clocks).
    pub onset_step: Option<f64>,
    /// The event clock's bracket of an onset (m).
    pub onset_tolerance: Option<f64>,
    /// The WF/H the run was to reach (`until`, or `until_cap` for a run to the end).
    pub until_wf_over_h: Option<f64>,
    /// Whether the run was to go to the end of the evolution (`until = "end"`).
    pub to_end: bool,
    /// How the run ended: `"end-of-evolution"`, `"until"` (its WF/H reached), `"cap"` (a run
    /// to the end reached its cap), `"duration"` (`[time] duration` reached), `"exhausted"`
    /// (nothing left to measure a failure on), `"stopped"` (a step failed) or
    /// `"interrupted"` (SIGINT or SIGTERM; the run can be resumed).
    pub end: String,
    /// The landslides, each with its state at its end.
    pub landslides: Vec<MotionSummary>,
    /// Whether the free face was parallel to the original within 10° at every landslide end
    /// where it was exposed over 0.2 H (absent if it never was).
    pub face_parallel_at_every_end: Option<bool>,
    /// The largest speed of any particle at the end (m/s): whether the final deposit is at
    /// rest, which a scree angle measured on it assumes.
    pub final_max_speed: f64,
    /// The largest speed at the end of a particle in some triangle of the mesh (m/s), what
    /// the motion detector watches.
    pub final_body_max_speed: f64,
    /// The kinetic energy at the end (J per metre).
    pub final_kinetic_energy: f64,
    /// Whether the deposit was at rest at the end: every particle of the body slower than the
    /// motion thresholds' `stop_speed`. A deposit that still flows has no angle of repose
    /// yet; its scree angle is that of a snapshot.
    pub final_at_rest: bool,
    /// The state and the deposit at each of the paper's frame times the run reached
    /// ([`SNAPSHOT_TIMES`] after 0), in order.
    pub snapshots: Vec<SnapshotSummary>,
    /// The final deposit against the Fisher-Lehmann model (absent if it could not be
    /// analysed, with the reason in `deposit_error`).
    pub deposit: Option<crate::deposit::DepositSummary>,
    /// Why the deposit could not be analysed.
    pub deposit_error: Option<String>,
    /// The final state measured as a landslide's end is: the deposit, at rest or not, the
    /// free face, whether it is buried, and the drift bars.
    pub final_state: SnapshotSummary,
    /// Mass and area.
    pub balance: BalanceSummary,
    /// The cost.
    pub cost: CostSummary,
}

/// Everything measured per step that the summary needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Tracker {
    /// Particles and total mass after the geostatic state.
    particles0: usize,
    mass0: f64,
    area0: f64,
    max_area_drift: f64,
    max_penetration: f64,
    motions: Vec<MotionSummary>,
    snapshots: Vec<SnapshotSummary>,
    output_time: f64,
    /// Trials solved and dropped by the event clock's search (no row of the series).
    trials: u64,
    /// The retaining wall's peaks (empty without a wall).
    #[serde(default)]
    wall: WallTracker,
}

/// The largest speed of a particle of the body (m/s): of the particles in some triangle of
/// the mesh. This is what the motion detector watches: a particle in no triangle has come
/// off the cliff (a weathered grain falling away, debris in flight) and is no longer part of
/// the slope whose motion stops the weathering; when it lands it joins the mesh again and
/// counts.
fn body_max_speed(sim: &Simulation) -> f64 {
    let p = sim.particles();
    let areas = sim.cells().areas();
    (0..p.len())
        .filter(|&k| areas[k] > 0.0)
        .map(|k| p.velocity[k][0].hypot(p.velocity[k][1]))
        .fold(0.0, f64::max)
}

/// The deepest any particle lies behind a rigid boundary (m, 0 if none).
fn penetration(sim: &Simulation) -> f64 {
    let mut deepest = 0.0f64;
    for p in &sim.particles().position {
        for b in sim.boundaries() {
            let (d, _) = b.signed_distance(*p);
            deepest = deepest.max(-d);
        }
    }
    deepest
}

/// The deposit of `sim`'s present state (see [`crate::deposit`]): debris is what moved more
/// than [`DISPLACED_RATIO`] H, the original face vertical with its toe at (`toe_x`, `lo`).
fn deposit_of(
    sim: &Simulation,
    height: f64,
    lo: f64,
    toe_x: f64,
    mean_spacing: f64,
) -> Result<crate::deposit::Deposit, crate::deposit::DepositError> {
    let p = sim.particles();
    let initial_area: Vec<f64> = p
        .mass
        .iter()
        .zip(&p.material)
        .map(|(m, &j)| m / sim.materials()[j].density())
        .collect();
    let boundary: Vec<bool> = (0..p.len()).map(|k| sim.cells().is_boundary(k)).collect();
    let input = crate::deposit::DepositInput {
        position: &p.position,
        initial_position: &p.initial_position,
        displacement: &p.displacement,
        area: sim.cells().areas(),
        initial_area: &initial_area,
        triangles: sim.triangles(),
        boundary: &boundary,
        height,
        base_level: lo,
        toe_x,
        original_face_angle_deg: 90.0,
        spacing: mean_spacing,
    };
    crate::deposit::analyse(&input, DISPLACED_RATIO * height)
}

/// The front run's fixed measures: the cliff and where its crest started.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct FrontGeometry {
    /// The base level and the top level (m).
    lo: f64,
    hi: f64,
    /// The cliff height H (m).
    height: f64,
    /// Particles within this distance (m) of the top level are on it.
    tolerance: f64,
    /// The initial crest (m).
    crest0: [f64; 2],
    /// The particles' mean spacing (m).
    mean_spacing: f64,
    /// v_front (m/s of real time).
    front_speed: f64,
}

impl FrontGeometry {
    /// The crest of the undisturbed zone (DESIGN.md §6): a particle of a landslide still on
    /// the top level, or debris left there, is not the crest.
    fn crest(&self, sim: &Simulation) -> Option<[f64; 2]> {
        undisturbed_crest(sim, self.hi, self.tolerance, DISPLACED_RATIO * self.height)
    }

    /// CR / H now.
    fn crest_ratio(&self, sim: &Simulation) -> Option<f64> {
        self.crest(sim)
            .map(|c| (c[0] - self.crest0[0]) / self.height)
    }

    /// The deposit now (see [`deposit_of`]).
    fn deposit(
        &self,
        sim: &Simulation,
    ) -> Result<crate::deposit::Deposit, crate::deposit::DepositError> {
        deposit_of(sim, self.height, self.lo, self.crest0[0], self.mean_spacing)
    }

    /// The state of `sim` measured: its deposit, free face and drift bars, whether the face
    /// is buried; `stop_speed` decides whether it is at rest, `area0` is the body's area at
    /// the start.
    fn measure(
        &self,
        sim: &Simulation,
        clock: &FrontClock,
        area0: f64,
    ) -> (
        SnapshotSummary,
        Result<crate::deposit::Deposit, crate::deposit::DepositError>,
    ) {
        let vmax = body_max_speed(sim);
        let deposit = self.deposit(sim);
        let (exposed_face_height, face) = match &deposit {
            Ok(d) => free_face(d, self.lo),
            Err(_) => (None, None),
        };
        let state = SnapshotSummary {
            time: sim.time(),
            dynamic: clock.phase() == Phase::Dynamic,
            wf_over_h: clock.front_depth() / self.height,
            crest_retreat_ratio: self.crest_ratio(sim),
            body_max_speed: vmax,
            at_rest: vmax < clock.params().motion.stop_speed,
            deposit: deposit.as_ref().ok().map(|d| d.summary()),
            deposit_error: deposit.as_ref().err().map(|e| e.to_string()),
            exposed_face_height,
            face,
            buried: buried(&deposit, self.lo, self.mean_spacing),
            drift: drift(sim, DISPLACED_RATIO * self.height, area0),
        };
        (state, deposit)
    }
}

/// When a front run ends, besides `[time] duration`: a WF/H, and whether at the end of the
/// evolution.
#[derive(Debug, Clone, Copy)]
struct Goal {
    /// The WF/H to reach (`until`, or the cap of a run to the end).
    until: Option<f64>,
    /// Whether the run ends with the evolution (`until = "end"`).
    to_end: bool,
}

impl Goal {
    /// The goal of a front scene's `[weathering]`.
    fn of(scene: &Scene) -> Self {
        let (until, cap) = match &scene.weathering {
            Some(WeatheringSpec::Front {
                until, until_cap, ..
            }) => (*until, *until_cap),
            _ => (None, None),
        };
        let to_end = until == Some(Until::End);
        let until = match until {
            Some(Until::WfOverH(x)) => Some(x),
            _ if to_end => cap,
            _ => None,
        };
        Goal { until, to_end }
    }
}

/// The outputs of a front run as its campaign goes: the series, frames, snapshots, progress
/// and the measurements the summary needs.
struct FrontSink<'a> {
    options: &'a RunOptions,
    geometry: FrontGeometry,
    wall: Instant,
    output: RunOutput,
    row: Vec<f64>,
    eps: f64,
    /// The continuous clock's frame times (s), or, on the other clocks, empty: their
    /// snapshots are at WF/H = 0.1, 0.2, ….
    snapshots: Vec<f64>,
    next_snapshot: usize,
    /// Whether the snapshots are at WF/H = 0.1, 0.2, … (paused and event clocks).
    by_wf: bool,
    /// The next WF/H of a snapshot.
    next_wf_snapshot: f64,
    step: u64,
    max_speed_in_motion: f64,
    tracker: Tracker,
    goal: Goal,
    /// Why the sink ends the run, once it does.
    finished: Option<&'static str>,
    /// The number of the landslide that has just ended, whose snapshot (`end01`, …) is due.
    ended: Option<usize>,
    /// Whether the plots are also written as PNG.
    png: bool,
    /// When checkpoints are due.
    schedule: Schedule,
    /// The checkpoints' header (its wall and simulated times set as each is written).
    header: Header,
    /// The retaining wall's gauge, if the scene has a wall.
    wall_gauge: Option<WallGauge>,
}

/// What a checkpoint keeps of a front run's sink: everything but what the scene and the
/// options give.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct FrontSinkState {
    geometry: FrontGeometry,
    snapshots: Vec<f64>,
    next_snapshot: usize,
    next_wf_snapshot: f64,
    step: u64,
    max_speed_in_motion: f64,
    tracker: Tracker,
    finished: Option<String>,
}

/// A front run's campaign: time steps (paused and continuous clocks) or the event search
/// with its detectors.
#[derive(Debug, Clone, Serialize, Deserialize)]
enum FrontCampaign {
    /// The paused and continuous clocks.
    Steps(Campaign<Front, (), Keep>),
    /// The event clock.
    Event(Campaign<Front, (Inadmissibility, CrestIndex), Keep>),
}

impl FrontCampaign {
    /// The front part and the loop's state.
    fn into_parts(self) -> (Front, CampaignState) {
        match self {
            FrontCampaign::Steps(c) => (c.weathering, c.state),
            FrontCampaign::Event(c) => (c.weathering, c.state),
        }
    }
}

/// The runner's part of a front run's checkpoint: the campaign (a reference when it is
/// written) and the sink's state.
#[derive(Debug, Serialize, Deserialize)]
struct FrontRun<C> {
    campaign: C,
    sink: FrontSinkState,
}

/// The sink's end reasons, as a checkpoint stores them.
const FINISHED: [&str; 3] = ["end-of-evolution", "cap", "until"];

impl FrontSink<'_> {
    /// The sink's state, for a checkpoint.
    fn saved(&self) -> FrontSinkState {
        FrontSinkState {
            geometry: self.geometry.clone(),
            snapshots: self.snapshots.clone(),
            next_snapshot: self.next_snapshot,
            next_wf_snapshot: self.next_wf_snapshot,
            step: self.step,
            max_speed_in_motion: self.max_speed_in_motion,
            tracker: self.tracker.clone(),
            finished: self.finished.map(str::to_owned),
        }
    }

    /// Takes the state of a checkpoint.
    fn restore(&mut self, s: FrontSinkState) {
        self.geometry = s.geometry;
        self.snapshots = s.snapshots;
        self.next_snapshot = s.next_snapshot;
        self.next_wf_snapshot = s.next_wf_snapshot;
        self.step = s.step;
        self.max_speed_in_motion = s.max_speed_in_motion;
        self.tracker = s.tracker;
        self.finished = s
            .finished
            .and_then(|f| FINISHED.iter().copied().find(|&g| g == f));
    }

    /// Writes the checkpoint of the run: `sim` and `campaign` between two states, the
    /// outputs and this sink.
    fn checkpoint(&mut self, sim: &Simulation, campaign: &FrontCampaign) -> Result<(), RunError> {
        let t0 = Instant::now();
        self.header.wall_time = self.wall.elapsed().as_secs_f64();
        self.header.time = sim.time();
        let body = Body {
            sim: sim.state(),
            output: self.output.state(),
            run: FrontRun {
                campaign,
                sink: self.saved(),
            },
        };
        checkpoint::write(&self.options.out_dir, &self.header, &body)?;
        self.schedule.written();
        self.tracker.output_time += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

/// The WF/H between two snapshots on the paused and event clocks.
const WF_SNAPSHOT_STEP: f64 = 0.1;

impl FrontSink<'_> {
    /// One row of the series.
    fn write_row(
        &mut self,
        sim: &Simulation,
        clock: &FrontClock,
        report: Option<&StepReport>,
        pen: f64,
    ) -> Result<(), RunError> {
        let height = self.geometry.height;
        let p = sim.particles();
        let c = self.geometry.crest(sim);
        self.row.clear();
        self.row.extend([
            sim.time(),
            clock.real_time(),
            clock.real_time() / talus_pfem::material::SECONDS_PER_YEAR,
            match clock.phase() {
                Phase::Weathering => 0.0,
                Phase::Dynamic => 1.0,
            },
            clock.front_depth(),
            clock.front_depth() / height,
            c.map_or(f64::NAN, |c| c[0]),
            c.map_or(f64::NAN, |c| (c[0] - self.geometry.crest0[0]) / height),
            p.max_speed(),
            body_max_speed(sim),
            (0..p.len())
                .filter(|&k| sim.cells().areas()[k] == 0.0)
                .count() as f64,
            p.kinetic_energy(),
            sim.area(),
            report.map_or(0.0, |r| r.remeshes as f64),
            report.map_or(0.0, |r| r.iterations as f64),
            report.map_or(0.0, |r| r.solver_fallbacks as f64),
            report.map_or(0.0, |r| f64::from(r.substeps)),
            report.map_or(0.0, |r| r.contacts as f64),
            pen,
            self.wall.elapsed().as_secs_f64(),
        ]);
        self.row.extend(crate::run::region_columns(report));
        if let Some(gauge) = &self.wall_gauge {
            let load = gauge.load(sim);
            self.tracker.wall.record(&load, sim.time());
            self.row.extend(load.columns());
        }
        self.output.row(&self.row)?;
        Ok(())
    }

    /// The landslides: a phase change after a step whose body's fastest speed is `vmax`. At
    /// a landslide's end the state is measured, and a run to the end stops once the free
    /// face is buried.
    fn track_motion(
        &mut self,
        sim: &Simulation,
        clock: &FrontClock,
        change: Option<PhaseChange>,
        vmax: f64,
    ) {
        match change {
            Some(PhaseChange::MotionStarted) => {
                self.max_speed_in_motion = vmax;
                self.tracker.motions.push(MotionSummary {
                    start: sim.time(),
                    end: None,
                    wf_over_h: clock.front_depth() / self.geometry.height,
                    crest_retreat_before: self.geometry.crest_ratio(sim),
                    crest_retreat_after: None,
                    max_speed: vmax,
                    onset: None,
                    end_state: None,
                });
            }
            Some(PhaseChange::MotionEnded) => {
                let (state, _) = self.geometry.measure(sim, clock, self.tracker.area0);
                if self.goal.to_end && state.buried && state.at_rest {
                    self.finished = Some("end-of-evolution");
                }
                self.ended = Some(self.tracker.motions.len());
                if let Some(m) = self.tracker.motions.last_mut() {
                    m.end = Some(sim.time());
                    m.crest_retreat_after = self.geometry.crest_ratio(sim);
                    m.max_speed = self.max_speed_in_motion;
                    m.end_state = Some(state);
                }
            }
            None => {
                if clock.phase() == Phase::Dynamic {
                    self.max_speed_in_motion = self.max_speed_in_motion.max(vmax);
                    if let Some(m) = self.tracker.motions.last_mut() {
                        m.max_speed = self.max_speed_in_motion;
                    }
                }
            }
        }
    }

    /// The frames, snapshots and progress after a step at `t`.
    fn write_outputs(
        &mut self,
        sim: &Simulation,
        clock: &FrontClock,
        last: bool,
    ) -> Result<(), RunError> {
        let t = sim.time();
        let eps = self.eps;
        self.output.scheduled_frame(sim, last)?;
        let g = &self.geometry;
        // The snapshots due: their file label and, on the continuous clock, their time.
        let mut due: Vec<(String, Option<f64>)> = Vec::new();
        while self.next_snapshot < self.snapshots.len()
            && t + eps >= self.snapshots[self.next_snapshot]
        {
            let time = self.snapshots[self.next_snapshot];
            due.push((snapshot_label(time), Some(time)));
            self.next_snapshot += 1;
        }
        let wf = clock.front_depth() / g.height;
        if self.by_wf && clock.phase() == Phase::Weathering {
            while wf + 1e-9 >= self.next_wf_snapshot {
                due.push((format!("wf{:04.2}", self.next_wf_snapshot), None));
                self.next_wf_snapshot += WF_SNAPSHOT_STEP;
            }
        }
        if let Some(n) = self.ended.take().filter(|_| self.options.plots) {
            // The landslide's end (figs. 12-13 at the end of each landslide); its state is
            // the landslide's `end_state`.
            self.snapshot(sim, &format!("end{n:02}"))?;
        }
        for (label, time) in due {
            let (mut state, _) = g.measure(sim, clock, self.tracker.area0);
            if let Some(time) = time {
                state.time = time;
            }
            self.tracker.snapshots.push(state);
            if self.options.plots {
                self.snapshot(sim, &label)?;
            }
        }
        if self.options.plots && last && self.snapshots.last().is_none_or(|&s| (s - t).abs() > eps)
        {
            self.snapshot(sim, &snapshot_label(t))?;
        }
        Ok(())
    }

    /// The profile and damage plots of `sim` labelled `label` ([`write_snapshot`]).
    fn snapshot(&self, sim: &Simulation, label: &str) -> Result<(), RunError> {
        let height = self.geometry.height;
        write_snapshot(&self.options.out_dir, sim, label, height, self.png)
    }

    /// The row and the snapshot of the geostatic state, output since `t_out` counted.
    fn first_state(
        &mut self,
        sim: &Simulation,
        clock: &FrontClock,
        t_out: Instant,
    ) -> Result<(), RunError> {
        let pen0 = self.tracker.max_penetration;
        self.write_row(sim, clock, None, pen0)?;
        if self.options.plots {
            self.snapshot(sim, &snapshot_label(0.0))?;
        }
        self.tracker.output_time += t_out.elapsed().as_secs_f64();
        Ok(())
    }
}

impl Sink<Front> for FrontSink<'_> {
    type Error = RunError;

    fn state(&mut self, e: &StateEvent<'_>, front: &Front) -> Result<(), RunError> {
        if !e.kept {
            self.tracker.trials += 1;
            return Ok(());
        }
        let sim = e.sim;
        let clock = &front.clock;
        let vmax = body_max_speed(sim);
        self.track_motion(sim, clock, e.change, vmax);
        let area = sim.area();
        let t = &mut self.tracker;
        t.max_area_drift = t.max_area_drift.max(((area - t.area0) / t.area0).abs());
        let pen = penetration(sim);
        t.max_penetration = t.max_penetration.max(pen);

        let t_out = Instant::now();
        self.write_row(sim, clock, e.report, pen)?;
        self.write_outputs(sim, clock, e.last)?;
        self.tracker.output_time += t_out.elapsed().as_secs_f64();
        let wf = clock.front_depth() / self.geometry.height;
        if let Some(until) = self.goal.until
            && clock.phase() == Phase::Weathering
            && wf >= until * (1.0 - 1e-12)
            && self.finished.is_none()
        {
            self.finished = Some(if self.goal.to_end { "cap" } else { "until" });
        }
        self.step += 1;
        if let Some(bar) = self.output.progress() {
            bar.set_position(self.step);
            let cr = self
                .geometry
                .crest_ratio(sim)
                .map_or("-".to_string(), |c| format!("{c:.3}"));
            bar.set_message(format!(
                "t = {:.2} s, {}, WF/H = {wf:.3}, CR/H = {cr}",
                sim.time(),
                match clock.phase() {
                    Phase::Weathering => "weathering",
                    Phase::Dynamic => "landslide",
                },
            ));
        }
        Ok(())
    }

    /// The event clock's onset: a landslide begins at the onset's front.
    fn onset(&mut self, failure: &Failure, sim: &Simulation) -> Result<(), RunError> {
        let g = &self.geometry;
        let (criterion, failure_index) = super::criterion_name(&failure.criterion);
        self.max_speed_in_motion = 0.0;
        self.tracker.motions.push(MotionSummary {
            start: sim.time(),
            end: None,
            wf_over_h: g.front_speed * failure.cohesion / g.height,
            crest_retreat_before: g.crest_ratio(sim),
            crest_retreat_after: None,
            max_speed: 0.0,
            onset: Some(OnsetSummary {
                criterion: criterion.into(),
                failure_index,
                states: failure.states,
                failed_particles: failure.failed_particles,
            }),
            end_state: None,
        });
        Ok(())
    }

    fn finished(&mut self) -> bool {
        self.finished.is_some()
    }

    fn pause(&mut self) -> bool {
        self.schedule.due()
    }
}

/// How a front run ended, and what it was to reach.
struct Ending {
    /// See [`FrontSummary::end`].
    end: &'static str,
    goal: Goal,
    /// The event clock's onset step and tolerance (m).
    onset: Option<(f64, f64)>,
}

/// The front part of the summary at the end of the run.
fn front_summary(
    sim: &Simulation,
    front_part: &Front,
    geometry: &FrontGeometry,
    tracker: Tracker,
    stats: &talus_pfem::RunStats,
    (deposit, deposit_error): (Option<crate::deposit::DepositSummary>, Option<String>),
    ending: Ending,
) -> FrontSummary {
    let clock = &front_part.clock;
    let front = clock.params().front;
    let height = geometry.height;
    let area1 = sim.area();
    let final_body_speed = body_max_speed(sim);
    let (final_state, _) = geometry.measure(sim, clock, tracker.area0);
    let judged: Vec<bool> = tracker
        .motions
        .iter()
        .filter_map(|m| m.end_state.as_ref()?.face.as_ref().map(|f| f.parallel))
        .collect();
    FrontSummary {
        time_scale: clock.params().time_scale,
        clock: clock.params().clock,
        front_speed: front.front_speed(),
        front_speed_per_year: front.front_speed() * talus_pfem::material::SECONDS_PER_YEAR,
        width: front.width(),
        height,
        initial_crest: geometry.crest0,
        final_front_depth: clock.front_depth(),
        final_wf_over_h: clock.front_depth() / height,
        final_crest_retreat_ratio: geometry.crest_ratio(sim),
        final_real_time: clock.real_time(),
        final_real_time_years: clock.real_time() / talus_pfem::material::SECONDS_PER_YEAR,
        weathering_time: clock.weathering_time(),
        dynamic_time: front_part.dynamic_time,
        onset_step: ending.onset.map(|o| o.0),
        onset_tolerance: ending.onset.map(|o| o.1),
        until_wf_over_h: ending.goal.until,
        to_end: ending.goal.to_end,
        end: ending.end.into(),
        landslides: tracker.motions,
        face_parallel_at_every_end: (!judged.is_empty()).then(|| judged.iter().all(|&p| p)),
        final_max_speed: sim.particles().max_speed(),
        final_body_max_speed: final_body_speed,
        final_kinetic_energy: sim.particles().kinetic_energy(),
        final_at_rest: final_body_speed < clock.params().motion.stop_speed,
        snapshots: tracker.snapshots,
        deposit,
        deposit_error,
        final_state,
        balance: BalanceSummary {
            particles: [tracker.particles0, sim.particles().len()],
            mass: [tracker.mass0, sim.particles().total_mass()],
            area: [tracker.area0, area1],
            area_drift: (area1 - tracker.area0) / tracker.area0,
            max_area_drift: tracker.max_area_drift,
            remesh_area_change: stats.remesh_area_change,
            remesh_area_variation: stats.remesh_area_variation,
            final_penetration: penetration(sim),
            max_penetration: tracker.max_penetration,
            mean_spacing: geometry.mean_spacing,
        },
        cost: CostSummary {
            wall_time: 0.0,
            assembly_time: stats.assembly_time,
            solve_time: stats.solve_time,
            remesh_time: stats.remesh_time,
            output_time: 0.0,
            other_time: 0.0,
            steps: stats.steps,
            solves: stats.solves,
            remeshes: stats.remeshes,
            solver_iterations: stats.solver_iterations,
            solver_fallbacks: stats.solver_fallbacks,
        },
    }
}

/// The front's parameters and exposed surfaces of a front-weathering scene.
fn front_inputs(scene: &Scene) -> Result<(FrontParams, Vec<Polyline>), RunError> {
    let params: FrontParams = scene
        .weathering
        .as_ref()
        .and_then(|w| w.front_params().transpose())
        .expect("called for front-weathering scenes")?;
    let Some(WeatheringSpec::Front { exposed, .. }) = &scene.weathering else {
        unreachable!("checked above");
    };
    let exposed: Vec<Polyline> = exposed
        .iter()
        .enumerate()
        .map(|(j, l)| {
            Polyline::new(l.clone()).map_err(|e| {
                RunError::Scene(crate::scene::SceneError::invalid(
                    format!("weathering.exposed[{j}]"),
                    e.to_string(),
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((params, exposed))
}

impl<'a> FrontSink<'a> {
    /// The sink of a front run whose geostatic state is `sim`.
    fn new(
        options: &'a RunOptions,
        geometry: FrontGeometry,
        (wall, output): (Instant, RunOutput),
        scene: &Scene,
        sim: &Simulation,
        clock: ClockMode,
    ) -> Self {
        let dt = scene.time.dt;
        let by_wf = clock != ClockMode::Continuous;
        FrontSink {
            options,
            geometry,
            wall,
            output,
            row: Vec::with_capacity(FRONT_COLUMNS.len()),
            eps: 1e-9 * dt,
            snapshots: snapshot_times(scene)
                .into_iter()
                .filter(|&t| !by_wf && t <= scene.time.duration + 1e-9 * dt)
                .collect(),
            next_snapshot: 1,
            by_wf,
            next_wf_snapshot: WF_SNAPSHOT_STEP,
            step: 0,
            max_speed_in_motion: 0.0,
            png: scene.output.png,
            tracker: Tracker {
                particles0: sim.particles().len(),
                mass0: sim.particles().total_mass(),
                area0: sim.area(),
                max_area_drift: 0.0,
                max_penetration: penetration(sim),
                motions: Vec::new(),
                snapshots: Vec::new(),
                output_time: 0.0,
                trials: 0,
                wall: WallTracker::default(),
            },
            goal: Goal::of(scene),
            finished: None,
            ended: None,
            schedule: Schedule::new(scene, options),
            header: checkpoint::header(scene, options, "front", 0.0, 0.0),
            wall_gauge: WallGauge::of(scene),
        }
    }
}

/// The final deposit (and its plot, fig. 14, if `plots`), or why it could not be analysed.
fn final_deposit(
    sim: &Simulation,
    geometry: &FrontGeometry,
    options: &RunOptions,
    plots: bool,
    scene: &Scene,
) -> Result<(Option<crate::deposit::DepositSummary>, Option<String>), RunError> {
    Ok(match geometry.deposit(sim) {
        Ok(d) => {
            if plots {
                write_deposit_plot(&options.out_dir, sim, &d, scene, geometry.height)?;
            }
            (Some(d.summary()), None)
        }
        Err(e) => (None, Some(e.to_string())),
    })
}

/// Closes the run's cost: its wall time, the output time, and the rest.
fn close_cost(summary: &mut Summary, wall_time: f64, output_time: f64) {
    summary.wall_time = wall_time;
    if let Some(f) = summary.front.as_mut() {
        let c = &mut f.cost;
        c.wall_time = wall_time;
        c.output_time = output_time;
        c.other_time =
            (wall_time - c.assembly_time - c.solve_time - c.remesh_time - c.output_time).max(0.0);
    }
}

/// The campaign of a front run for `scene`, from its start: its search and detector by
/// the clock.
fn new_campaign(scene: &Scene, front: Front, g: &FrontGeometry) -> FrontCampaign {
    match event_search(scene, g) {
        Some(search) => {
            let crest = CrestIndex::new(DISPLACED_RATIO, g.height, g.hi, g.tolerance);
            let detector = (Inadmissibility::unsettled(), crest);
            FrontCampaign::Event(Campaign::new(front, detector, Keep, search, 0.0))
        }
        None => {
            let search = Search::Steps {
                count: scene.time.steps(),
            };
            FrontCampaign::Steps(Campaign::new(front, (), Keep, search, 0.0))
        }
    }
}

/// Runs `campaign` on `sim` into `sink` until it ends, writing a checkpoint at each pause
/// the sink asks for. Gives how it ended: a step's error if one stopped it, and
/// [`End::Paused`] if the run was interrupted (its checkpoint written).
fn run_campaign(
    campaign: &mut FrontCampaign,
    sim: &mut Simulation,
    sink: &mut FrontSink<'_>,
) -> Result<Result<End, PfemError>, RunError> {
    loop {
        let end = match campaign {
            FrontCampaign::Steps(c) => c.run(sim, sink),
            FrontCampaign::Event(c) => c.run(sim, sink),
        };
        match end {
            Ok(End::Paused) => {
                sink.checkpoint(sim, campaign)?;
                if sink.schedule.interrupted() {
                    return Ok(Ok(End::Paused));
                }
            }
            Ok(end) => return Ok(Ok(end)),
            Err(CampaignError::Pfem(e)) => return Ok(Err(e)),
            Err(CampaignError::Sink(e)) => return Err(e),
        }
    }
}

/// The event clock's onset step and tolerance of a scene (m), with their defaults; `None`
/// on the other clocks.
fn onset_parameters(scene: &Scene) -> Option<(f64, f64)> {
    match &scene.weathering {
        Some(WeatheringSpec::Front {
            clock: ClockMode::Event,
            onset_step,
            onset_tolerance,
            ..
        }) => Some((
            onset_step.unwrap_or(DEFAULT_ONSET_STEP),
            onset_tolerance.unwrap_or(DEFAULT_ONSET_TOLERANCE),
        )),
        _ => None,
    }
}

/// The event clock's search of a scene, its levels in real time (s); `None` on the other
/// clocks.
fn event_search(scene: &Scene, g: &FrontGeometry) -> Option<Search> {
    let (step, tolerance) = onset_parameters(scene)?;
    let v = g.front_speed;
    let until = Goal::of(scene)
        .until
        .map_or(f64::INFINITY, |x| x * g.height / v);
    Some(Search::Event {
        increment: step / v,
        tolerance: tolerance / v,
        until,
        count: scene.time.steps(),
    })
}

/// The event clock's default step in the front's depth between quasi-static states (m).
pub const DEFAULT_ONSET_STEP: f64 = 0.25;

/// The event clock's default bracket of an onset (m).
pub const DEFAULT_ONSET_TOLERANCE: f64 = 0.01;

/// What ended a front campaign, in the summary's words (see [`FrontSummary::end`]).
fn end_reason(end: &Result<End, PfemError>, sink: &FrontSink<'_>) -> &'static str {
    match end {
        Err(_) => "stopped",
        Ok(End::Paused) => "interrupted",
        Ok(End::Sink) => sink.finished.unwrap_or("until"),
        Ok(End::Level) => {
            if sink.goal.to_end {
                "cap"
            } else {
                "until"
            }
        }
        Ok(End::Exhausted) => "exhausted",
        Ok(_) => "duration",
    }
}

/// A front run ready to go: its simulation, campaign and sink.
struct Started<'a> {
    sim: Simulation,
    campaign: FrontCampaign,
    sink: FrontSink<'a>,
}

/// A front run from its start: the geostatic state, the front, the first row and snapshot.
fn start<'a>(
    scene: &Scene,
    options: &'a RunOptions,
    wall: Instant,
    mut sim: Simulation,
) -> Result<Started<'a>, RunError> {
    let (params, exposed) = front_inputs(scene)?;
    let (lo, hi) = scene.vertical_extent();
    let spacing = scene
        .bodies
        .iter()
        .map(|b| b.spacing)
        .fold(f64::INFINITY, f64::min);
    let tolerance = 0.5 * spacing;
    let stopped = |sim: &Simulation, source: PfemError| RunError::Stopped {
        time: sim.time(),
        source,
        summary: None,
    };
    // The geostatic state at the intact strengths.
    sim.geostatic_start().map_err(|e| stopped(&sim, e))?;
    let weathering = FrontWeathering::new(&sim, &exposed).map_err(|e| stopped(&sim, e))?;
    let clock = FrontClock::new(params).map_err(|e| stopped(&sim, e))?;
    let crest0 = crest(&sim, hi, tolerance).ok_or_else(|| {
        RunError::Reference(format!(
            "no free-surface particle lies on the top level y = {hi} m: the crest retreat \
             cannot be measured"
        ))
    })?;
    let mean_spacing =
        sim.particles().spacing.iter().sum::<f64>() / sim.particles().len().max(1) as f64;

    let t_out = Instant::now();
    let output = RunOutput::create(
        options,
        &front_columns(scene),
        &sim,
        scene.output.frame_interval,
        scene.time.dt,
    )?;
    let geometry = FrontGeometry {
        lo,
        hi,
        height: hi - lo,
        tolerance,
        crest0,
        mean_spacing,
        front_speed: params.front.front_speed(),
    };
    let campaign = new_campaign(scene, Front::new(weathering, clock.clone()), &geometry);
    let mut sink = FrontSink::new(options, geometry, (wall, output), scene, &sim, params.clock);
    sink.first_state(&sim, &clock, t_out)?;
    Ok(Started {
        sim,
        campaign,
        sink,
    })
}

/// A front run from the checkpoint in its folder (`sim` built from the scene, which the
/// checkpoint's header was checked against).
fn resume<'a>(
    scene: &Scene,
    options: &'a RunOptions,
    mut sim: Simulation,
) -> Result<Started<'a>, RunError> {
    let (run, output, wall) =
        checkpoint::resume(scene, options, &mut sim, "front", &front_columns(scene))?;
    let FrontRun { campaign, sink }: FrontRun<FrontCampaign> = run;
    let clock = match &campaign {
        FrontCampaign::Steps(c) => c.weathering.clock.params().clock,
        FrontCampaign::Event(c) => c.weathering.clock.params().clock,
    };
    let geometry = sink.geometry.clone();
    let mut front_sink = FrontSink::new(options, geometry, (wall, output), scene, &sim, clock);
    front_sink.restore(sink);
    Ok(Started {
        sim,
        campaign,
        sink: front_sink,
    })
}

/// Runs a front-weathering scene (see [`super::run`]): a campaign with the front's
/// weathering and the debris kept, time steps on the paused and continuous clocks, the
/// event search on the event clock; from the checkpoint in the output folder if
/// [`RunOptions::resume`].
pub(super) fn run_front(
    scene: &Scene,
    options: &RunOptions,
    wall: Instant,
    sim: Simulation,
) -> Result<Summary, RunError> {
    let Started {
        mut sim,
        mut campaign,
        mut sink,
    } = if options.resume {
        resume(scene, options, sim)?
    } else {
        start(scene, options, wall, sim)?
    };
    sink.output
        .step_progress(options, scene.time.steps(), &scene.info.name, "{msg}");
    let end = run_campaign(&mut campaign, &mut sim, &mut sink)?;
    sink.output.finish_progress();
    let (front_part, state) = campaign.into_parts();
    finish(scene, options, sim, sink, end, (front_part, state))
}

/// The end of a front run: the last state, the final deposit, the summary and the plots;
/// the run's error if a step stopped it or it was interrupted.
fn finish(
    scene: &Scene,
    options: &RunOptions,
    sim: Simulation,
    sink: FrontSink<'_>,
    end: Result<End, PfemError>,
    (front_part, state): (Front, CampaignState),
) -> Result<Summary, RunError> {
    let ending = Ending {
        end: end_reason(&end, &sink),
        goal: sink.goal,
        onset: onset_parameters(scene),
    };
    let interrupted = matches!(end, Ok(End::Paused));
    let failure = end.err();
    let FrontSink {
        mut output,
        tracker,
        geometry,
        wall,
        wall_gauge,
        ..
    } = sink;
    let height = geometry.height;
    let walls = wall_gauge.map(|g| WallSummary::new(&g, &tracker.wall, &sim, height));
    let t_out = Instant::now();
    // An interrupted run writes no last frame: its resumed run goes on from the
    // checkpoint's frames.
    if !interrupted && (failure.is_some() || ending.end != "duration") {
        output.last_good_state(&sim, sim.time())?;
        if options.plots && failure.is_none() {
            write_snapshot(&options.out_dir, &sim, "final", height, scene.output.png)?;
        }
    }

    // Nor its plots: a plot written now could outlive the resumed run (the final deposit
    // may not be analysable at the end), and that run writes them all.
    let plots = options.plots && !interrupted;
    let deposit = final_deposit(&sim, &geometry, options, plots, scene)?;

    let stats = state.work(&sim);
    let mut summary = Summary::of_run(
        scene,
        &sim,
        &stats,
        failure.as_ref(),
        wall.elapsed().as_secs_f64(),
        tracker.area0,
    );
    if interrupted {
        summary.status = "interrupted".into();
        summary.checkpoint = Some(checkpoint::CHECKPOINT.into());
    }
    let output_time = tracker.output_time;
    summary.walls = walls;
    summary.front = Some(front_summary(
        &sim,
        &front_part,
        &geometry,
        tracker,
        &stats,
        deposit,
        ending,
    ));
    if plots {
        write_front_plots(&output, &summary, scene.output.png)?;
    }
    close_cost(
        &mut summary,
        wall.elapsed().as_secs_f64(),
        output_time + t_out.elapsed().as_secs_f64(),
    );
    output.summary(&summary)?;
    super::ending(summary, failure, interrupted, sim.time(), &options.out_dir)
}

/// The simulated times of a continuous-clock run's snapshots: the scene's
/// `snapshot_times`, or [`SNAPSHOT_TIMES`]; 0 first.
fn snapshot_times(scene: &Scene) -> Vec<f64> {
    let given = match &scene.weathering {
        Some(WeatheringSpec::Front {
            snapshot_times: Some(t),
            ..
        }) => t.clone(),
        _ => SNAPSHOT_TIMES.to_vec(),
    };
    let mut times = vec![0.0];
    times.extend(given.into_iter().filter(|&t| t > 0.0));
    times
}

/// The file-name label of a snapshot time: `t01.50` for 1.5 s.
fn snapshot_label(t: f64) -> String {
    format!("t{t:05.2}")
}

/// The paper's figs. 12 and 13 for the state labelled `label` (`t01.50` at 1.5 s, `wf0.20` at
/// WF/H = 0.2, `final`): the profile coloured by accumulated horizontal displacement with
/// the displaced particles (debris) dotted, and the damage; also as PNG if `png`.
fn write_snapshot(
    out: &Path,
    sim: &Simulation,
    label: &str,
    height: f64,
    png: bool,
) -> Result<(), RunError> {
    let p = sim.particles();
    let ux: Vec<f64> = p.displacement.iter().map(|d| d[0]).collect();
    let threshold = DISPLACED_RATIO * height;
    let debris: Vec<usize> = (0..p.len())
        .filter(|&k| p.displacement[k][0].hypot(p.displacement[k][1]) > threshold)
        .collect();
    let t = sim.time();
    let plot = FieldPlot::new(
        format!("profile {label}, t = {t:.1} s (dots: displaced more than {threshold:.2} m)"),
        &p.position,
        sim.triangles(),
        &ux,
    )
    .with_labels("x (m)", "y (m)")
    .with_value_label("horizontal displacement (m)")
    .with_marked(&debris);
    write_figure(out.join(format!("profile-{label}.svg")), &plot, png)?;
    super::recession::write_outline(
        &out.join(format!("profile-{label}.csv")),
        &super::outline(sim),
    )?;
    let plot = FieldPlot::new(
        format!("damage {label}, t = {t:.1} s"),
        &p.position,
        sim.triangles(),
        &p.damage,
    )
    .with_labels("x (m)", "y (m)")
    .with_value_label("damage D")
    .with_colour_range([0.0, 1.0]);
    write_figure(out.join(format!("damage-{label}.svg")), &plot, png)?;
    Ok(())
}

/// The paper's fig. 14: the final outline, the original profile, the undisturbed core and
/// the Fisher-Lehmann core for the scree angle and bulking measured in the run.
fn write_deposit_plot(
    out: &Path,
    sim: &Simulation,
    deposit: &crate::deposit::Deposit,
    scene: &Scene,
    height: f64,
) -> Result<(), RunError> {
    let mut outline = super::outline(sim);
    if let Some(&first) = outline.first() {
        outline.push(first);
    }
    let original: Vec<[f64; 2]> = scene
        .bodies
        .first()
        .map(|b| {
            let mut v = b.polygon.clone();
            if let Some(&f) = v.first() {
                v.push(f);
            }
            v
        })
        .unwrap_or_default();
    // The model's core up to the run's scree top, in the scene's frame (its origin at the
    // original toe).
    let fl = deposit.fisher_lehmann_profile(64);
    let plot = LinePlot::new(
        format!("final deposit ({}), H = {height} m", scene.info.name),
        "x (m)",
        "y (m)",
    )
    .with_series(Series::new("N-PFEM outline", outline, Style::Line))
    .with_series(Series::new("original profile", original, Style::Dashed))
    .with_series(Series::new(
        "undisturbed core (N-PFEM)",
        deposit.core.clone(),
        Style::Markers,
    ))
    .with_series(Series::new(
        format!(
            "Fisher-Lehmann core (scree {:.1}°, k = {:.2})",
            deposit.scree_angle_deg(),
            deposit.bulking
        ),
        fl,
        Style::Dashed,
    ))
    .with_equal_aspect();
    write_figure(out.join("deposit.svg"), &plot, scene.output.png)?;
    Ok(())
}

/// The paper's fig. 11 for this run: CR/H against WF/H, from the series; also as PNG if
/// `png`.
fn write_front_plots(output: &RunOutput, summary: &Summary, png: bool) -> Result<(), RunError> {
    let (out, table) = (output.dir(), output.series());
    let col = |name: &str| table.column(name).unwrap_or(&[]);
    let points: Vec<[f64; 2]> = col("wf_over_h")
        .iter()
        .zip(col("crest_retreat_ratio"))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(&a, &b)| [a, b])
        .collect();
    let plot = LinePlot::new(
        format!(
            "{}: crest retreat against the weathering front",
            summary.scene
        ),
        "WF / H",
        "CR / H",
    )
    .with_series(Series::new("N-PFEM", points, Style::Line));
    write_figure(out.join("crest_retreat.svg"), &plot, png)?;
    Ok(())
}
