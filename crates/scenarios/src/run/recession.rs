//! Running a uniform-weathering scene: the sequence of failures of
//! [`talus_pfem::recession`], its outputs, and the comparison with the limit-analysis
//! sequence (paper section 5, figs. 7-9).

use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use talus_pfem::Simulation;
use talus_pfem::campaign::{
    CampaignError, CampaignState, End, Sink, StateEvent, UniformWeathering,
};
use talus_pfem::geometry::boundary_loops;
use talus_pfem::recession::{RecessionFailure, RecessionParams};
use talus_pfem::reduction::{FailureCriterion, crest};

use super::wall::{WALL_COLUMNS, WallGauge, WallSummary, WallTracker};
use super::{RunError, RunOptions, RunOutput, Summary, frame};
use crate::limit_analysis::{FailureStep, Profile, SearchOptions, failure_sequence};
use crate::output::{CsvWriter, FieldData};
use crate::scene::{Benchmark, Scene};

/// The columns of `series.csv` of a uniform-weathering run: one row per quasi-static state
/// (or bisection trial), followed by [`WALL_COLUMNS`] in a scene with a retaining wall.
pub const RECESSION_COLUMNS: &[&str] = &[
    "state",
    "cohesion",
    "cohesion_ratio",
    "failure_index",
    "failed",
    "failures",
    "crest_retreat_ratio",
    "particles",
    "wall_time",
];

/// One failure of a uniform-weathering run, as written in `summary.json`'s `failures`.
#[derive(Debug, Clone, Serialize)]
pub struct FailureSummary {
    /// 1 for the first failure, ...
    pub index: usize,
    /// The cohesion at failure c (Pa).
    pub cohesion: f64,
    /// c / (γ H).
    pub cohesion_ratio: f64,
    /// The crest retreat CR after the removal (m): from the initial crest to the current
    /// one, horizontally. Absent if no crest is left on the top level.
    pub crest_retreat: Option<f64>,
    /// CR / H.
    pub crest_retreat_ratio: Option<f64>,
    /// The area removed (m² per metre).
    pub removed_area: f64,
    /// The mass removed (kg per metre).
    pub removed_mass: f64,
    /// Particles removed (the failed mass and the fragments it left).
    pub removed_particles: usize,
    /// Whether the cliff was re-seeded after the removal (`[debris] resurface = "reseed"`).
    pub resurfaced: bool,
    /// The body's area change by the re-seeding (m² per metre; 0 without it).
    pub resurface_area_change: f64,
    /// Particles in the cliff after the removal (and the re-seeding).
    pub particles_after: usize,
    /// `"displacement"` (the failure index reached its threshold),
    /// `"no-admissible-state"` (the static program is infeasible), `"mesh-inverted"` (the
    /// failing step's displacement would turn the mesh inside out) or `"sliding"` (the
    /// state's contacts keep sliding: its friction fixed point did not converge).
    pub criterion: String,
    /// The failure index reached, for the displacement criterion.
    pub failure_index: Option<f64>,
    /// Quasi-static states solved since the previous failure.
    pub states: u64,
    /// States skipped because they stayed elastic.
    pub skipped_states: u64,
    /// Wall time from the start of the run to this failure's removal (s).
    pub wall_time: f64,
    /// The limit-analysis failure of the same rank, if the scene has the benchmark.
    pub reference: Option<ReferenceComparison>,
}

impl FailureSummary {
    /// (c − c_ref) / c_ref against the limit-analysis failure of the same rank.
    pub fn cohesion_ratio_error(&self) -> Option<f64> {
        self.reference.as_ref().map(|r| r.cohesion_ratio_error)
    }

    /// CR/H − (CR/H)_ref against the limit-analysis failure of the same rank.
    pub fn crest_retreat_error(&self) -> Option<f64> {
        self.reference.as_ref().and_then(|r| r.crest_retreat_error)
    }
}

/// A failure against the limit-analysis failure of the same rank.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceComparison {
    /// The reference's c / (γ H).
    pub cohesion_ratio: f64,
    /// The reference's CR / H.
    pub crest_retreat_ratio: f64,
    /// The reference's removed area (m² per metre).
    pub removed_area: f64,
    /// (c − c_ref) / c_ref.
    pub cohesion_ratio_error: f64,
    /// CR/H − (CR/H)_ref, absent without a crest.
    pub crest_retreat_error: Option<f64>,
}

/// The recession part of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RecessionSummary {
    /// How each failure's cohesion was found: `"stepping"` or `"bisection"`.
    pub search: String,
    /// Δc (Pa): the decrement (stepping) or the bracket's tolerance (bisection).
    pub decrement: f64,
    /// The cliff height H (m).
    pub height: f64,
    /// The unit weight γ = ρ |g| (N/m³).
    pub unit_weight: f64,
    /// The initial cohesion c0 (Pa).
    pub initial_cohesion: f64,
    /// `"max-failures"`, `"stable"` (the cliff stands at the cohesion floor) or
    /// `"exhausted"` (nothing left to fail).
    pub end: String,
    /// The last cohesion at which the cliff stood (Pa).
    pub final_cohesion: f64,
    /// Quasi-static states solved.
    pub states: u64,
    /// States skipped as elastic.
    pub skipped_states: u64,
    /// Whether the first state already failed (the cliff cannot stand at c0).
    pub failed_at_once: bool,
    /// The limit-analysis sequence (c / (γ H), CR / H) of the benchmark, if any.
    pub reference: Option<Vec<[f64; 2]>>,
    /// Wall time of the limit-analysis reference (s).
    pub reference_wall_time: Option<f64>,
}

/// The limit-analysis sequence of `failures` failures of the scene's cliff of `height`
/// whose face is at x = `face_x`, with the wall time it took (s), or `None` without the
/// uniform-weathering benchmark. The limit analysis's cliff faces +x with its crest at
/// x = 0, the scene's faces −x: a point (x, y) of it is (`face_x` − x, y) in the scene.
pub fn reference_sequence(
    scene: &Scene,
    height: f64,
    face_x: f64,
    failures: usize,
) -> Result<Option<(Vec<FailureStep>, f64)>, RunError> {
    let Some(Benchmark::UniformWeathering { lower_end }) = scene.benchmark else {
        return Ok(None);
    };
    let (unit_weight, friction_deg) = strength_of(scene);
    let start = Instant::now();
    let max_x = scene
        .bodies
        .iter()
        .flat_map(|b| &b.polygon)
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let top_length = (max_x - face_x).max(height);
    let la_error = |e: crate::limit_analysis::LimitAnalysisError| {
        RunError::Reference(format!("the limit-analysis reference: {e}"))
    };
    let profile = Profile::vertical_cliff(height, top_length, 2.0 * height).map_err(la_error)?;
    let options = SearchOptions {
        lower_end,
        ..SearchOptions::default()
    };
    let seq = failure_sequence(&profile, friction_deg, unit_weight, failures, &options)
        .map_err(la_error)?;
    Ok(Some((seq, start.elapsed().as_secs_f64())))
}

/// The outer outline of the mesh, as points (the longest boundary loop).
pub fn outline(sim: &Simulation) -> Vec<[f64; 2]> {
    let Ok(loops) = boundary_loops(&sim.mesh()) else {
        return Vec::new();
    };
    loops
        .iter()
        .max_by_key(|l| l.vertices.len())
        .map(|l| {
            l.vertices
                .iter()
                .map(|&k| sim.particles().position[k])
                .collect()
        })
        .unwrap_or_default()
}

/// Writes the outline as a two-column CSV (x, y).
pub(super) fn write_outline(path: &Path, points: &[[f64; 2]]) -> Result<(), RunError> {
    let mut w = CsvWriter::create(path, &["x", "y"])?;
    for p in points {
        w.write_row(p)?;
    }
    Ok(())
}

/// The unit weight γ = ρ |g| (N/m³) and the friction angle (degrees) of the scene's
/// material with a strength.
fn strength_of(scene: &Scene) -> (f64, f64) {
    let g = scene.gravity[0].hypot(scene.gravity[1]);
    let strength = scene
        .materials
        .iter()
        .find(|m| m.mohr_coulomb.is_some())
        .expect("validated: a strength material");
    let friction_deg = strength.mohr_coulomb.expect("found").friction_deg;
    (strength.density * g, friction_deg)
}

impl<'a> RecessionSink<'a> {
    /// The sink of a run of `params` whose cliff is `sim`, of γH = `gamma_h` (Pa), its
    /// initial crest at x = `crest0`.
    fn new(
        options: &'a RunOptions,
        output: RunOutput,
        wall: Instant,
        params: &RecessionParams,
        (gamma_h, crest0): (f64, f64),
        sim: &Simulation,
    ) -> Self {
        Self {
            options,
            output,
            wall,
            gamma_h,
            crest0,
            height: params.height,
            max_failures: params.max_failures,
            state: 0,
            n_failures: 0,
            crest_ratio: 0.0,
            n_particles: sim.particles().len(),
            failure_walls: Vec::new(),
            first_state_failed: None,
            onset_frames: Vec::new(),
            failures: Vec::new(),
            retaining: None,
        }
    }
}

/// Runs a uniform-weathering scene (see [`super::run`]).
pub(super) fn run_recession(
    scene: &Scene,
    options: &RunOptions,
    wall: Instant,
    mut sim: Simulation,
) -> Result<Summary, RunError> {
    let params = scene
        .recession_params()?
        .expect("called for uniform-weathering scenes");
    let out = options.out_dir.as_path();
    let (unit_weight, _) = strength_of(scene);
    let gamma_h = unit_weight * params.height;
    // The initial crest: the free-surface particle on the top level furthest towards −x.
    let Some([crest0, _]) = crest(&sim, params.top_level, params.level_tolerance) else {
        return Err(RunError::Reference(format!(
            "no free-surface particle lies on the top level y = {} m (failure.top_level)",
            params.top_level
        )));
    };
    let reference = reference_sequence(scene, params.height, crest0, params.max_failures)?;

    let gauge = WallGauge::of(scene);
    let mut columns = RECESSION_COLUMNS.to_vec();
    if gauge.is_some() {
        columns.extend(WALL_COLUMNS);
    }
    let mut output = RunOutput::create(options, &columns, &sim, 0.0, scene.time.dt)?;
    output.spinner(options, &scene.info.name);

    let area0 = sim.area();
    let mut sink = RecessionSink::new(options, output, wall, &params, (gamma_h, crest0), &sim);
    sink.retaining = gauge.map(|g| (g, WallTracker::default()));
    let mut campaign = params.campaign();
    let outcome = match params.validate(&sim) {
        Ok(()) => campaign.run(&mut sim, &mut sink),
        Err(e) => Err(CampaignError::Pfem(e)),
    };
    sink.output.finish_progress();
    let (end, stopped) = match outcome {
        Ok(end) => (Some(end), None),
        Err(CampaignError::Pfem(e)) => (None, Some(e)),
        Err(CampaignError::Sink(e)) => return Err(e),
    };
    if stopped.is_some() {
        sink.output
            .last_good_state(&sim, sink.state as f64 + 0.75)?;
    }
    write_outline(&out.join("profile.csv"), &outline(&sim))?;

    let failures: Vec<FailureSummary> = sink
        .failures
        .iter()
        .zip(&sink.failure_walls)
        .map(|(f, &w)| {
            failure_summary(
                f,
                crest0,
                params.height,
                gamma_h,
                w,
                reference.as_ref().map(|r| &r.0),
            )
        })
        .collect();
    let mut summary = Summary::of_run(
        scene,
        &sim,
        &campaign.state.work(&sim),
        stopped.as_ref(),
        wall.elapsed().as_secs_f64(),
        area0,
    );
    summary.failures = Some(if end.is_some() { failures } else { Vec::new() });
    summary.walls = (sink.retaining.as_ref())
        .map(|(g, tracker)| WallSummary::new(g, tracker, &sim, params.height));
    summary.recession = Some(recession_summary(
        &params,
        unit_weight,
        end,
        &campaign.state,
        sink.first_state_failed.unwrap_or(false),
        reference.as_ref(),
    ));
    if options.plots {
        super::plots::recession_plots(
            out,
            &summary,
            &outline(&sim),
            reference.as_ref().map(|r| (&r.0[..], crest0)),
            &sink.onset_frames,
            scene.output.png,
        )?;
    }
    sink.output.summary(&summary)?;
    super::ending(summary, stopped, false, sim.time(), out)
}

/// The recession part of the summary of a run of `params` that ended with `end` (`None`:
/// stopped by an error) in the campaign state `s`.
fn recession_summary(
    params: &RecessionParams,
    unit_weight: f64,
    end: Option<End>,
    s: &CampaignState,
    failed_at_once: bool,
    reference: Option<&(Vec<FailureStep>, f64)>,
) -> RecessionSummary {
    let (search, decrement) = match params.search {
        talus_pfem::recession::Search::Stepping { decrement } => ("stepping", decrement),
        talus_pfem::recession::Search::Bisection { tolerance } => ("bisection", tolerance),
    };
    RecessionSummary {
        search: search.into(),
        decrement,
        height: params.height,
        unit_weight,
        initial_cohesion: params.start_cohesion,
        end: match end {
            Some(End::MaxFailures) => "max-failures",
            Some(End::Stable) => "stable",
            Some(End::Exhausted | End::Steps | End::Level | End::Sink) => "exhausted",
            Some(End::Paused) => "interrupted",
            None => "stopped",
        }
        .into(),
        final_cohesion: end.map_or(f64::NAN, |_| s.level),
        states: end.map_or(0, |_| s.total_states),
        skipped_states: end.map_or(0, |_| s.total_skipped),
        failed_at_once,
        reference: reference.map(|(seq, _)| {
            seq.iter()
                .map(|s| [s.cohesion_ratio, s.crest_retreat_ratio])
                .collect()
        }),
        reference_wall_time: reference.map(|r| r.1),
    }
}

/// The outputs of a uniform-weathering run as its campaign goes: one row per state (or
/// bisection trial), the onset and removal frames, the profiles and the progress.
struct RecessionSink<'a> {
    options: &'a RunOptions,
    output: RunOutput,
    wall: Instant,
    /// γH (Pa).
    gamma_h: f64,
    /// The initial crest's x (m).
    crest0: f64,
    height: f64,
    max_failures: usize,
    /// States and trials so far.
    state: u64,
    n_failures: usize,
    /// CR / H after the last removal.
    crest_ratio: f64,
    n_particles: usize,
    /// The wall time of each removal (s).
    failure_walls: Vec<f64>,
    first_state_failed: Option<bool>,
    onset_frames: Vec<OnsetPicture>,
    failures: Vec<RecessionFailure>,
    /// The retaining wall and its peaks over the kept states (quasi-static: the median peaks
    /// are the peaks, [`WallTracker::record_quasi_static`]; their "times" are the states'
    /// numbers).
    retaining: Option<(WallGauge, WallTracker)>,
}

impl Sink<UniformWeathering> for RecessionSink<'_> {
    type Error = RunError;

    fn state(&mut self, e: &StateEvent<'_>, w: &UniformWeathering) -> Result<(), RunError> {
        let cohesion = w.cohesion;
        self.state += 1;
        self.first_state_failed.get_or_insert(e.failed);
        let mut row = vec![
            self.state as f64,
            cohesion,
            cohesion / self.gamma_h,
            e.failure_index.unwrap_or(f64::NAN),
            f64::from(u8::from(e.failed)),
            self.n_failures as f64,
            self.crest_ratio,
            self.n_particles as f64,
            self.wall.elapsed().as_secs_f64(),
        ];
        if let Some((gauge, tracker)) = &mut self.retaining {
            // Every state's own load, a trial's too; the peaks only of the states kept.
            let load = gauge.load(e.sim);
            row.extend(load.columns());
            if e.kept {
                tracker.record_quasi_static(&load, self.state as f64);
            }
        }
        self.output.row(&row)?;
        if let Some(bar) = self.output.progress() {
            bar.set_message(format!(
                "failures {}/{}, state {}: c = {:.1} kPa, I = {}",
                self.n_failures,
                self.max_failures,
                self.state,
                cohesion / 1e3,
                e.failure_index.map_or("-".into(), |i| format!("{i:.2e}")),
            ));
            bar.tick();
        }
        Ok(())
    }

    fn onset(&mut self, failure: &RecessionFailure, sim: &Simulation) -> Result<(), RunError> {
        if self.options.frames {
            let onset = &failure.onset;
            let f = frame(sim)
                .with_field("mechanism", FieldData::Vector(onset.mechanism.clone()))
                .with_field(
                    "mechanism_shear_strain",
                    FieldData::Scalar(onset.mechanism_shear_strain.clone()),
                )
                .with_field(
                    "plastic_strain_increment",
                    FieldData::Scalar(onset.plastic_strain_increment.clone()),
                )
                .with_field(
                    "failed",
                    FieldData::Int(onset.failed.iter().map(|&b| i64::from(b)).collect()),
                );
            self.output.frame(self.state as f64, &f)?;
        }
        self.onset_frames.push(OnsetPicture {
            index: failure.index,
            position: failure.onset.position.clone(),
            triangles: failure.onset.triangles.clone(),
            field: onset_field(failure),
            plastic: matches!(failure.criterion, FailureCriterion::Displacement { .. }),
            failed: failure.onset.failed.clone(),
        });
        Ok(())
    }

    fn removed(&mut self, failure: &RecessionFailure, sim: &Simulation) -> Result<(), RunError> {
        self.n_failures = failure.index;
        self.n_particles = sim.particles().len();
        if let Some(c) = failure.crest_after {
            self.crest_ratio = (c[0] - self.crest0) / self.height;
        }
        self.failure_walls.push(self.wall.elapsed().as_secs_f64());
        if self.options.frames {
            self.output.frame(self.state as f64 + 0.5, &frame(sim))?;
        }
        let dir = self.output.dir();
        write_outline(
            &dir.join(format!("profile-{}.csv", failure.index)),
            &outline(sim),
        )?;
        self.failures.push(failure.clone());
        Ok(())
    }
}

/// What the picture of a failure's onset shows (fig. 7).
pub(super) struct OnsetPicture {
    /// The failure's rank.
    pub index: usize,
    /// Particle positions (m).
    pub position: Vec<[f64; 2]>,
    /// The mesh.
    pub triangles: Vec<[usize; 3]>,
    /// The field drawn.
    pub field: Vec<f64>,
    /// Whether the field is the plastic strain increment (else the collapse mechanism's
    /// shear strain).
    pub plastic: bool,
    /// The failed mass.
    pub failed: Vec<bool>,
}

/// The field shown for a failure's onset (fig. 7): the plastic strain increment of the
/// failing state, or the mechanism's shear strain for a collapse (which has no state).
fn onset_field(f: &RecessionFailure) -> Vec<f64> {
    match f.criterion {
        FailureCriterion::Displacement { .. } => f.onset.plastic_strain_increment.clone(),
        FailureCriterion::NoAdmissibleState { .. }
        | FailureCriterion::MeshInverted { .. }
        | FailureCriterion::Sliding { .. } => f.onset.mechanism_shear_strain.clone(),
    }
}

fn failure_summary(
    f: &RecessionFailure,
    crest0: f64,
    height: f64,
    gamma_h: f64,
    wall_time: f64,
    reference: Option<&Vec<FailureStep>>,
) -> FailureSummary {
    let cr = f.crest_after.map(|c| c[0] - crest0);
    let ratio = cr.map(|c| c / height);
    let (criterion, index) = super::criterion_name(&f.criterion);
    let reference = reference
        .and_then(|seq| seq.get(f.index - 1))
        .map(|r| ReferenceComparison {
            cohesion_ratio: r.cohesion_ratio,
            crest_retreat_ratio: r.crest_retreat_ratio,
            removed_area: r.removed_area,
            cohesion_ratio_error: (f.cohesion / gamma_h - r.cohesion_ratio) / r.cohesion_ratio,
            crest_retreat_error: ratio.map(|x| x - r.crest_retreat_ratio),
        });
    FailureSummary {
        index: f.index,
        cohesion: f.cohesion,
        cohesion_ratio: f.cohesion / gamma_h,
        crest_retreat: cr,
        crest_retreat_ratio: ratio,
        removed_area: f.removed_area,
        removed_mass: f.removed_mass,
        removed_particles: f.removed_particles,
        resurfaced: f.resurfaced,
        resurface_area_change: f.resurface_area_change,
        particles_after: f.particles_after,
        criterion: criterion.into(),
        failure_index: index,
        states: f.states,
        skipped_states: f.skipped_states,
        wall_time,
        reference,
    }
}
