//! Scene files: a simulation described in TOML, validated, and turned into a ready
//! [`Simulation`](talus_pfem::Simulation).
//!
//! A scene says what is simulated (bodies of material, rigid boundaries, supports), which
//! physical effects are on (DESIGN.md §4), how time advances, how the program is solved and
//! what is written out. Files are in SI units (m, s, kg, Pa) with angles in degrees; the
//! format is described field by field in `docs/scenes.md`.
//!
//! ```
//! use talus_scenarios::scene::Scene;
//!
//! let scene = Scene::from_toml_str(
//!     r#"
//! gravity = [0.0, -10.0]
//!
//! [scene]
//! name = "block-on-ground"
//!
//! [time]
//! dt = 0.01
//! duration = 0.05
//!
//! [[materials]]
//! name = "rock"
//! density = 2000.0
//! elastic = { young = 1.0e9, poisson = 0.2 }
//!
//! [[bodies]]
//! name = "block"
//! material = "rock"
//! spacing = 0.25
//! polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
//!
//! [[boundaries]]
//! name = "ground"
//! vertices = [[-5.0, 0.0], [5.0, 0.0]]   # walking left to right, the body is on the left
//! contact = { law = "frictional", friction_deg = 30.0 }
//! "#,
//! )?;
//! let sim = scene.build()?;
//! assert!(sim.effects().contact);
//! assert!((sim.particles().total_mass() - 4000.0).abs() < 40.0);
//! # Ok::<(), talus_scenarios::scene::SceneError>(())
//! ```
//!
//! ## Reading, validating, building
//!
//! [`Scene::from_toml_str`] and [`Scene::from_file`] parse the file (every table refuses
//! unknown keys) and validate every value before anything is built; [`Scene::check_toml_str`]
//! does the same but reports every problem, not only the first. Each error names its field
//! by its path in the file (`bodies[0].spacing`, `materials[1].elastic.poisson`) and, when
//! the text is known, its line: see [`SceneError`].
//!
//! A [`Scene`] is plain data with public fields, so that a program can vary it (a finer
//! spacing, a smaller Δt) before building. [`Scene::build`] validates again, then fills the
//! bodies with particles, applies the supports, and sets up the
//! [`Simulation`](talus_pfem::Simulation). It either returns a simulation or an error:
//! nothing is left half built.

mod build;
mod error;
mod file_types;
mod locate;
mod resources;
mod validate;

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};
use talus_pfem::conic::Settings;
use talus_pfem::material::MaterialParams;
use talus_pfem::recession::{RecessionParams, Search};
use talus_pfem::{Effects, Scaling, SimulationParams, StepParams};

pub use error::{Location, SceneError};
pub use file_types::{
    Backend, ContactLaw, Inertia, KktSolver, NonAssociated, RegionParams, Remeshing, Resurface,
    SolveOrdering,
};
pub use resources::{
    BASE_MEMORY, BYTES_PER_PARTICLE, MAX_STEPS, ResourceLimits, Resources, format_bytes,
    machine_memory,
};

use locate::SpanIndex;

/// A scene: everything a simulation needs, as read from a scene file.
///
/// Fields are public and mirror the file's sections one to one (see `docs/scenes.md`).
/// Values are checked by [`Scene::validate`], which the readers and [`Scene::build`] call.
/// Optional values whose default depends on the rest of the scene are `Option`s here; the
/// `resolved_*` methods give the values used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Gravity g (m/s²), a top-level key (written before the first table). Default
    /// `[0, -9.81]`.
    #[serde(default = "default_gravity", deserialize_with = "de_point")]
    pub gravity: [f64; 2],
    /// The `[scene]` table: name and description.
    #[serde(rename = "scene")]
    pub info: SceneInfo,
    /// The `[time]` table.
    pub time: TimeParams,
    /// The `[effects]` table: which physical effects are simulated.
    #[serde(default)]
    pub effects: EffectsParams,
    /// The `[[materials]]`, referred to by name from the bodies.
    pub materials: Vec<MaterialSpec>,
    /// The `[[bodies]]`: polygons filled with particles of one material.
    pub bodies: Vec<BodySpec>,
    /// The `[[boundaries]]`: rigid polylines the bodies may touch.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boundaries: Vec<BoundarySpec>,
    /// The `[walls]` table: a retaining wall at the cliff's toe (the paper's section 7), if
    /// any. It adds the rigid boundary [`WALL_BOUNDARY`] ([`Scene::resolved_boundaries`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<WallSpec>,
    /// The `[[supports]]`: particles with prescribed zero displacement.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub supports: Vec<SupportSpec>,
    /// The `[mesh]` table.
    #[serde(default)]
    pub mesh: MeshParams,
    /// The `[solver]` table.
    #[serde(default)]
    pub solver: SolverParams,
    /// The `[scaling]` table: the internal scaling of the cone program.
    #[serde(default)]
    pub scaling: ScalingParams,
    /// The `[output]` table.
    #[serde(default)]
    pub output: OutputParams,
    /// The `[weathering]` table: how the material's strength decreases, if it does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weathering: Option<WeatheringSpec>,
    /// The `[failure]` table: how failures are detected (with weathering).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<FailureParams>,
    /// The `[debris]` table: what happens to a failed mass (with weathering). Default
    /// `handling = "remove"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub debris: Option<DebrisParams>,
    /// The `[benchmark]` table: the reference this scene is checked against, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub benchmark: Option<Benchmark>,
}

/// The `[weathering]` table, tagged by `model` (DESIGN.md §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
#[non_exhaustive]
pub enum WeatheringSpec {
    /// Uniform weathering (paper section 5): the cohesion of every particle decreases
    /// between quasi-static states, friction constant, and the cliff fails in a sequence of
    /// landslides (run by [`talus_pfem::recession`]).
    Uniform {
        /// The cohesion resolution Δc (Pa), positive: the decrement between states when
        /// stepping (paper: 500 Pa), the final bracket's width when bisecting. Required.
        decrement: f64,
        /// `"stepping"` (one state per Δc, as the paper) or `"bisection"` (each failure's
        /// cohesion bracketed to within Δc). Default `"stepping"`.
        #[serde(default)]
        search: SearchMethod,
        /// The cohesion floor (Pa), at least 0: the sequence ends when the cliff stands at it.
        /// Default 0.
        #[serde(default)]
        min_cohesion: f64,
    },
    /// A weathering front moving into the cliff from its exposed surfaces, with the time
    /// scaling κ (paper section 6, eqs. 21-23; run by the transport-limited driver with
    /// `[debris] handling = "keep"`).
    Front {
        /// The front speed v_front (m/s), positive. Exactly one of `front_speed` and
        /// `front_speed_per_year` is required.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        front_speed: Option<f64>,
        /// The front speed in m per year of 365.25 days (paper: 0.01 m/yr).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        front_speed_per_year: Option<f64>,
        /// The width W_D of the partially weathered zone (m), positive (paper: 2 m). Required.
        width: f64,
        /// The speed-up ratio κ = t_real / t_sim of the quasi-static phases (eq. 23), at least
        /// 1 (paper: 0.5, 1.0 and 1.58 × 10¹⁰). Required on the paused and continuous
        /// clocks; refused on the event clock, which takes none (the limit κ → 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        time_scale: Option<f64>,
        /// The initially exposed surfaces that weather, each a polyline with the material on
        /// its right (e.g. up the face, then inland along the top). A particle's depth is its
        /// initial position's distance below the nearest one. Required, at least one.
        #[serde(deserialize_with = "de_polylines")]
        exposed: Vec<Vec<[f64; 2]>>,
        /// A dynamic phase starts when some particle is faster than this (m/s). Default 0.5.
        #[serde(default = "default_start_speed")]
        start_speed: f64,
        /// A dynamic phase ends when every particle has stayed slower than this (m/s) for
        /// `quiet_time`. Default 0.05.
        #[serde(default = "default_stop_speed")]
        stop_speed: f64,
        /// How long (s, simulated) the particles must stay below `stop_speed`. Default 0.2.
        #[serde(default = "default_quiet_time")]
        quiet_time: f64,
        /// The area (m² per metre) that must move for a motion to count: a landslide starts
        /// when the body's particles faster than `start_speed` cover more than this, and its
        /// quiet time runs while those faster than `stop_speed` cover no more. Default 0: any
        /// particle of the body (the paper's "any point").
        #[serde(default)]
        start_area: f64,
        /// `"paused"` (weathering stops while anything moves, as the paper's section 6
        /// describes), `"continuous"` (t_real = κ t_sim throughout, as the real times the
        /// paper reports amount to) or `"event"` (the limit κ → 0: quasi-static states
        /// advance the front between landslides, each onset bracketed by bisection).
        /// Default `"paused"`.
        #[serde(default, deserialize_with = "de_clock")]
        clock: talus_pfem::front::ClockMode,
        /// The event clock's step in the front's depth between quasi-static states (m),
        /// positive. Default 0.25 (W_D / 8 for the paper's front). Event clock only.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        onset_step: Option<f64>,
        /// The event clock's bracket of an onset in the front's depth (m), positive. Default
        /// 0.01. Event clock only.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        onset_tolerance: Option<f64>,
        /// How far the run goes, in weathering progress: a WF/H to reach, or `"end"`, the end
        /// of the cliff's evolution (the free face buried by its scree and the deposit at
        /// rest), capped at `until_cap`. `[time] duration` then caps the simulated time.
        /// Required on the event clock; without it the run lasts `[time] duration`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        until: Option<Until>,
        /// The WF/H at which a run to `until = "end"` stops if its evolution has not ended by
        /// then, positive. Required with `"end"`, refused otherwise.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        until_cap: Option<f64>,
        /// The simulated times (s) of the profile and damage snapshots on the continuous
        /// clock, increasing, at least 0. Default: the paper's section-6 frame times
        /// (`SNAPSHOT_TIMES`: 0, 1.5, 1.8, 2.4, 3.3, 4.1, 5.4, 8.2 and 16 s); section 7's
        /// fig. 16 is at 1.8, 6.3, 8.05 and 16 s. Continuous clock only: the others take their
        /// snapshots at WF/H = 0.1, 0.2, … and at each landslide's end.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        snapshot_times: Option<Vec<f64>>,
    },
}

impl WeatheringSpec {
    /// The front's parameters (v_front in m/s, W_D, κ and the motion thresholds) of a
    /// `"front"` model; `None` for other models. Call after validation: an invalid speed or
    /// width is an error naming its field.
    pub fn front_params(&self) -> Result<Option<talus_pfem::front::FrontParams>, SceneError> {
        let WeatheringSpec::Front {
            front_speed,
            front_speed_per_year,
            width,
            time_scale,
            start_speed,
            stop_speed,
            quiet_time,
            start_area,
            clock,
            ..
        } = self
        else {
            return Ok(None);
        };
        let time_scale = match (clock, time_scale) {
            (talus_pfem::front::ClockMode::Event, None) => 1.0,
            (talus_pfem::front::ClockMode::Event, Some(k)) => {
                return Err(SceneError::invalid(
                    "weathering.time_scale",
                    format!(
                        "the event clock is the limit κ → 0 and takes no κ: remove it (got {k})"
                    ),
                ));
            }
            (_, Some(k)) => *k,
            (_, None) => {
                return Err(SceneError::invalid(
                    "weathering.time_scale",
                    "is required on the paused and continuous clocks (κ, at least 1)",
                ));
            }
        };
        let (speed, field) = match (front_speed, front_speed_per_year) {
            (Some(v), None) => (*v, "weathering.front_speed"),
            (None, Some(v)) => (
                v / talus_pfem::material::SECONDS_PER_YEAR,
                "weathering.front_speed_per_year",
            ),
            _ => {
                return Err(SceneError::invalid(
                    "weathering.front_speed",
                    "give exactly one of front_speed (m/s) and front_speed_per_year (m/yr)",
                ));
            }
        };
        let front = talus_pfem::material::WeatheringFront::new(speed, *width).map_err(|e| {
            let name = if e.to_string().contains("width") {
                "weathering.width"
            } else {
                field
            };
            SceneError::invalid(name, e.to_string())
        })?;
        let params = talus_pfem::front::FrontParams {
            front,
            time_scale,
            motion: talus_pfem::front::MotionThresholds {
                start_speed: *start_speed,
                stop_speed: *stop_speed,
                quiet_time: *quiet_time,
                start_area: *start_area,
            },
            clock: *clock,
        };
        params.validate("weathering").map_err(|e| match e {
            talus_pfem::PfemError::InvalidInput { field, reason } => {
                SceneError::invalid(field, reason)
            }
            other => SceneError::invalid("weathering", other.to_string()),
        })?;
        Ok(Some(params))
    }
}

/// How far a front run goes (`[weathering] until`), in weathering progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Until {
    /// Until the front's depth over the cliff height, WF/H, reaches this.
    WfOverH(f64),
    /// Until the end of the cliff's evolution: the free face buried by its scree (the
    /// scree's top within one spacing of the crest's level, or no exposed undisturbed face
    /// left) and the deposit at rest; capped at `until_cap`.
    End,
}

impl Serialize for Until {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Until::WfOverH(x) => s.serialize_f64(*x),
            Until::End => s.serialize_str("end"),
        }
    }
}

impl<'de> Deserialize<'de> for Until {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Until;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a WF/H (a number) or \"end\"")
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<Until, E> {
                Ok(Until::WfOverH(x))
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<Until, E> {
                Ok(Until::WfOverH(x as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<Until, E> {
                Ok(Until::WfOverH(x as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Until, E> {
                match v {
                    "end" => Ok(Until::End),
                    _ => Err(E::custom(format_args!(
                        "until must be a WF/H (a number) or \"end\", got {v:?}"
                    ))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

fn default_start_speed() -> f64 {
    talus_pfem::front::MotionThresholds::default().start_speed
}

fn default_stop_speed() -> f64 {
    talus_pfem::front::MotionThresholds::default().stop_speed
}

fn default_quiet_time() -> f64 {
    talus_pfem::front::MotionThresholds::default().quiet_time
}

/// How a uniform-weathering run finds each failure's cohesion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SearchMethod {
    /// One quasi-static state per decrement (states that stay elastic are skipped exactly).
    #[default]
    Stepping,
    /// Bisection of the bracket between standing and failing to within the decrement.
    Bisection,
}

/// The `[failure]` table: the failure criterion of DESIGN.md §6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureParams {
    /// The failure index I_failure = d_crest / H at which a failure is declared, positive.
    /// Default 3.5 × 10⁻³ (paper section 5).
    #[serde(default = "default_failure_index")]
    pub index: f64,
    /// The run ends after this many failures, at least 1. Required.
    pub max_failures: usize,
    /// The cliff height H (m), positive. Default: the height of the bodies' bounding box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// The undisturbed top level (m) on which the crest is sought. Default: the top of the
    /// bodies' bounding box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_level: Option<f64>,
    /// Free-surface particles within this distance (m) of the top level are on it,
    /// positive. Default: half the smallest body spacing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level_tolerance: Option<f64>,
}

/// The `[debris]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DebrisParams {
    /// What happens to a failed mass. Default `"remove"`.
    pub handling: DebrisHandling,
    /// What becomes of the particles a removal leaves along the new face: `"keep"` (the
    /// default, the paper's method) or `"reseed"` (the cut smoothed and the body filled
    /// afresh, each new particle taking the state of the nearest old one; needs one spacing
    /// for every body). See `talus_pfem::recession::reseeded`.
    pub resurface: Resurface,
}

/// What happens to a failed mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum DebrisHandling {
    /// Removed at once (weathering-limited conditions, paper section 5).
    #[default]
    Remove,
    /// Kept: the failed mass flows and piles up at the toe as a scree (transport-limited
    /// conditions, paper section 6). Needs `[weathering] model = "front"`.
    Keep,
}

/// The `[scene]` table.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneInfo {
    /// The scene's name: lower-case letters, digits, `-`, `_` and `.` (not first; it names output folders).
    /// Required.
    pub name: String,
    /// What the scene shows, one line. Default empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
}

/// The `[time]` table: the time step and the θ-method (paper eqs. 2-4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeParams {
    /// The time step Δt (s), positive and at most `duration`. Required.
    pub dt: f64,
    /// The simulated time (s), positive. Required.
    pub duration: f64,
    /// θ1 of the θ-method (stresses), in (0, 1]. Default 1.
    #[serde(default = "one")]
    pub theta1: f64,
    /// θ2 of the θ-method (velocities), in (0, 1]. Default 1; ½ is the trapezoidal rule.
    #[serde(default = "one")]
    pub theta2: f64,
    /// The configuration a dynamic step's smoothing cells are built on: `"start"` (x_n, as
    /// the paper does) or `"midpoint"` (x_n + ½ v_n Δt, which keeps a turning body's area:
    /// docs/formulation.md, "Debris at rest"). Default `"start"`. `"midpoint"` is refused
    /// with `[effects] active_region`.
    #[serde(default, skip_serializing_if = "Configuration::is_start")]
    pub configuration: Configuration,
}

/// The configuration of a dynamic step's cells (`[time] configuration`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Configuration {
    /// The cells at the step's start, x_n.
    #[default]
    Start,
    /// The cells at the predicted midpoint, x_n + ½ v_n Δt.
    Midpoint,
}

impl Configuration {
    /// Whether this is the default, the step's start.
    fn is_start(&self) -> bool {
        *self == Configuration::Start
    }
}

impl TimeParams {
    /// The number of steps that cover `duration`: ⌈duration / Δt⌉, a ratio within 10⁻⁹ of an
    /// integer counting as that integer (so 2 s in steps of 0.01 s is 200 steps).
    pub fn steps(&self) -> u64 {
        let ratio = self.duration / self.dt;
        if ratio.is_finite() {
            (ratio - 1e-9).ceil().max(1.0) as u64
        } else {
            0
        }
    }
}

/// The `[effects]` table: the physical effects a scene switches on (DESIGN.md §4). Every
/// field is optional; [`Scene::resolved_effects`] gives the values used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EffectsParams {
    /// Gravity body forces. Default `true`.
    pub gravity: bool,
    /// `"dynamic"` or `"quasi-static"`. Default `"dynamic"`.
    pub inertia: Inertia,
    /// Mohr-Coulomb plasticity. Default: on when some material has a `[mohr_coulomb]`
    /// table. On with no such material is an error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plasticity: Option<bool>,
    /// Contact with the rigid boundaries. Default: on when the scene has boundaries. On
    /// with no boundary is an error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<bool>,
    /// `"never"`, `"every-step"` or `{ every = n }` (n ≥ 1). Default `"never"`.
    pub remeshing: Remeshing,
    /// Whether dynamic steps solve only an active region, checked by the out-of-balance
    /// force on the particles it holds (talus_pfem::region; docs/active-region.md).
    /// Default `false`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub active_region: bool,
    /// The `[effects.region]` table: the active region's parameters (talus_pfem's
    /// `RegionParams`, each with its default). Only with `active_region = true`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region: Option<RegionParams>,
}

impl Default for EffectsParams {
    fn default() -> Self {
        Self {
            gravity: true,
            inertia: Inertia::Dynamic,
            plasticity: None,
            contact: None,
            remeshing: Remeshing::Never,
            active_region: false,
            region: None,
        }
    }
}

/// One `[[materials]]` entry: a name and the file form of
/// [`MaterialParams`] (density, `[elastic]`, optional
/// `[mohr_coulomb]`). Kept unvalidated here so that errors can name the field's path; see
/// [`MaterialSpec::params`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// The name bodies refer to (lower-case letters, digits, `-`, `_`, `.`; unique). Required.
    pub name: String,
    /// Density ρ (kg/m³), positive. Required.
    pub density: f64,
    /// The elastic constants. Required.
    pub elastic: ElasticSpec,
    /// The Mohr-Coulomb strength; absent for a purely elastic material.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mohr_coulomb: Option<MohrCoulombSpec>,
}

/// The `[materials.elastic]` table (plane strain).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticSpec {
    /// Young's modulus E (Pa), positive. Required.
    pub young: f64,
    /// Poisson's ratio ν, in [0, 0.5). Required.
    pub poisson: f64,
}

/// The `[materials.mohr_coulomb]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MohrCoulombSpec {
    /// Cohesion c (Pa), at least 0; also the particles' initial cohesion. Required.
    pub cohesion: f64,
    /// Friction angle φ (degrees), in [0, 90). Required.
    pub friction_deg: f64,
    /// Dilation angle ψ (degrees), in [0, φ]. Required.
    pub dilation_deg: f64,
}

impl MaterialSpec {
    /// The validated material. Errors name the field below `field` (the entry's path, e.g.
    /// `materials[1]`): `materials[1].elastic.poisson: must satisfy 0 ≤ ν < 0.5, got 0.5`.
    pub fn params(&self, field: &str) -> Result<MaterialParams, SceneError> {
        validate::material_params(self, field)
    }
}

/// One `[[bodies]]` entry: a polygon filled with particles of one material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// The body's name (lower-case letters, digits, `-`, `_`, `.`; unique). Required.
    pub name: String,
    /// The name of one of the scene's materials. Required.
    pub material: String,
    /// The particle spacing h (m), positive. Required.
    pub spacing: f64,
    /// The outline (m): a simple polygon of at least three vertices, either orientation, no
    /// holes. Required.
    #[serde(deserialize_with = "de_points")]
    pub polygon: Vec<[f64; 2]>,
}

/// One `[[boundaries]]` entry: a rigid polyline with the bodies on its left, walking from the
/// first vertex to the last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// The boundary's name (lower-case letters, digits, `-`, `_`, `.`; unique). Required.
    pub name: String,
    /// The polyline (m): at least two vertices, no two consecutive ones equal. Required.
    #[serde(deserialize_with = "de_points")]
    pub vertices: Vec<[f64; 2]>,
    /// The contact law of the interface (paper eq. 20), e.g.
    /// `{ law = "cohesive-frictional", friction_deg = 20.0, cohesion = 1.0e3 }`. Required.
    /// Each law takes only its own fields: `friction_deg` on a `"rough"` law is an error.
    #[serde(deserialize_with = "de_contact")]
    pub contact: ContactLaw,
}

/// The name of the rigid boundary a `[walls]` table adds.
pub const WALL_BOUNDARY: &str = "wall";

/// Which side of a retaining wall is open (away from the cliff).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OpenSide {
    /// The cliff is on the wall's right (+x), its debris falls to the left: the paper's
    /// section 6 cliff, whose face is at x = 0 with the rock at x > 0.
    #[default]
    Left,
    /// The cliff is on the wall's left (−x).
    Right,
}

/// The `[walls]` table: a rigid retaining wall at the toe of the cliff (the paper's section 7,
/// fig. 15), a rectangle standing on the base against the cliff's face, modelled as a rigid
/// boundary (a rough one by default, as in the paper). Every step records the force on it
/// (`series.csv`: `wall_normal_force`, `wall_shear_force`, `wall_force_height`,
/// `wall_overturning_moment`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// The wall's height h above its toe (m), ≥ 0; 0 means no wall (the scene runs as without
    /// the table, bit for bit). Required.
    pub height: f64,
    /// The foot of the wall's back face, the face against the cliff (m), e.g. the cliff's toe
    /// `[0.0, 0.0]`. Required.
    #[serde(deserialize_with = "de_point")]
    pub toe: [f64; 2],
    /// The wall's thickness (m), positive; it reaches from the back face into the open side.
    /// Its front face stops the debris piled in front of it, so it must be thicker than a
    /// particle may penetrate in a step. Default 2 m.
    #[serde(default = "default_wall_thickness")]
    pub thickness: f64,
    /// Which side is open. Default `"left"`.
    #[serde(default)]
    pub open_side: OpenSide,
    /// The contact law of the wall's faces (paper eq. 20). Default `{ law = "rough" }`: no
    /// slip where pressed, the paper's "rough boundary condition".
    #[serde(default = "default_wall_contact", deserialize_with = "de_contact")]
    pub contact: ContactLaw,
}

fn default_wall_thickness() -> f64 {
    2.0
}

fn default_wall_contact() -> ContactLaw {
    ContactLaw::Rough
}

impl WallSpec {
    /// The wall as a rigid boundary's polyline, the bodies on its left, an open polyline
    /// whose two ends stand on the base: open to the left, up the front face, across the
    /// top and down the back face; open to the right, up the back face, across the top and
    /// down the front face. Empty for a wall of height 0.
    pub fn polyline(&self) -> Vec<[f64; 2]> {
        if self.height <= 0.0 {
            return Vec::new();
        }
        let [x, y] = self.toe;
        let (h, t) = (self.height, self.thickness);
        match self.open_side {
            OpenSide::Left => vec![[x - t, y], [x - t, y + h], [x, y + h], [x, y]],
            OpenSide::Right => vec![[x, y], [x, y + h], [x + t, y + h], [x + t, y]],
        }
    }

    /// The wall as the simulation's rigid boundary: [`Self::polyline`] with both faces
    /// continued below the toe's level by the wall's thickness, into the base it stands on.
    /// The outline's two ends are then no open ends: a particle at the wall's heel that has
    /// sunk a little into the base still lies against the face, where past the end of an
    /// open polyline it would take a normal from the end's vertex, pointing under the wall,
    /// and be let through. Empty for a wall of height 0.
    pub fn boundary_polyline(&self) -> Vec<[f64; 2]> {
        let mut v = self.polyline();
        if let (Some(first), Some(last)) = (v.first().copied(), v.last().copied()) {
            let n = v.len();
            v[0] = [first[0], first[1] - self.thickness];
            v[n - 1] = [last[0], last[1] - self.thickness];
        }
        v
    }

    /// The unit normal of the back face, pointing into the cliff.
    pub fn back_normal(&self) -> [f64; 2] {
        match self.open_side {
            OpenSide::Left => [1.0, 0.0],
            OpenSide::Right => [-1.0, 0.0],
        }
    }
}

/// One `[[supports]]` entry: the particles near a polyline get a prescribed zero
/// displacement in x, y or both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// An optional name for messages (lower-case letters, digits, `-`, `_`, `.`; unique).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The polyline (m); one vertex is a point support. Required.
    #[serde(deserialize_with = "de_points")]
    pub vertices: Vec<[f64; 2]>,
    /// Which displacement components are fixed. Required.
    pub fix: Fix,
    /// Particles within this distance (m) of the polyline are fixed. Default: a quarter of
    /// each particle's spacing, h/4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
}

/// The displacement components a support fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fix {
    /// Only x (a roller on a vertical wall).
    X,
    /// Only y (a roller on a horizontal floor).
    Y,
    /// Both (a pin).
    Xy,
}

impl Fix {
    /// Which of (x, y) are fixed.
    pub fn components(self) -> [bool; 2] {
        match self {
            Fix::X => [true, false],
            Fix::Y => [false, true],
            Fix::Xy => [true, true],
        }
    }
}

/// The `[mesh]` table.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshParams {
    /// The alpha-shape parameter α, in [1, 3]: triangles with circumradius above α·h are
    /// dropped. Default: pfem's [`SimulationParams::alpha`] (1.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
}

/// The `[solver]` table: the cone solver's settings and the step retries. Every field is
/// optional; the defaults are those of [`Settings`] and [`SimulationParams`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverParams {
    /// All five of the solver's gap, feasibility and infeasibility tolerances, in (0, 1).
    /// Default 10⁻⁸ ([`Settings`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// The most interior-point iterations of one solve, at least 1. Default 200.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<u32>,
    /// The KKT factorisation: `"faer"` or `"qdldl"`. Default `"faer"` when the build has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kkt: Option<KktSolver>,
    /// Clarabel's iterative refinement of each KKT solve. Default off
    /// ([`Settings::iterative_refinement`]): the same iterations and answers for a quarter
    /// less wall time on talus's step programs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterative_refinement: Option<bool>,
    /// The interior-point backend: `"clarabel"` (Clarabel on the whole KKT system) or
    /// `"structured"` (the same method on the system reduced to the equilibrium rows, with
    /// Clarabel solving again any step it does not end as solved or certified infeasible).
    /// Default `"structured"` ([`Settings::backend`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backend: Option<Backend>,
    /// The ordering of the structured backend's reduced system: `"amd"` or
    /// `"nested_dissection"` (from the particles' coordinates). Default `"amd"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ordering: Option<SolveOrdering>,
    /// Whether the structured backend starts each solve from the last solved program's
    /// point when the new one has its sizes ([`Settings::warm_start`]). Default `true`,
    /// except for a uniform-weathering scene with `search = "bisection"`, whose trials jump
    /// between distant cohesions, where a warm start costs more iterations than a cold one
    /// (docs/scenes.md, docs/solver.md). Clarabel ignores it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<bool>,
    /// The smallest sub-step is Δt/2^`max_halvings`: a step that does not converge, or that
    /// would turn a triangle inside out, is retried in smaller sub-steps down to it (a
    /// sub-step that turns only slivers over, under 10⁻³ of h²/2, is accepted with a remesh
    /// instead). At most 20. Default 4.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_halvings: Option<u32>,
    /// The most solves of one sub-step in the friction fixed point, at least 1. Default 10.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_iterations: Option<u32>,
    /// The friction fixed point's tolerance, a fraction of the particle spacing, positive.
    /// Default 10⁻³.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slip_tolerance: Option<f64>,
    /// How the cones of non-associated materials (ψ < φ) are written: `"davis"` (the Davis
    /// reduced strength, associated on φ*), `"fixed-pressure"` (the true strength, flow by
    /// the potential of dilation ψ, the mean stress iterated to a fixed point) or
    /// `"lagged-pressure"` (the same cones at the mean stress of the step's start, one solve
    /// per step). Default `"davis"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub non_associated: Option<NonAssociated>,
    /// The mean-stress fixed point's tolerance, a fraction of the yield radius, in (0, 1).
    /// Default 10⁻².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_tolerance: Option<f64>,
    /// The smallest yield radius R (Pa) of the fixed- and lagged-pressure cones, ≥ 0: a
    /// cohesionless particle at zero mean stress can carry a shear stress up to R (a cohesion
    /// of about R / cos φ), and its cone keeps an interior for the solver. Default
    /// 10⁻⁶ ρ_max g H, with ρ_max and H as in the default [`ScalingParams::stress`]; 0 for
    /// none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yield_radius_floor: Option<f64>,
}

/// The `[scaling]` table: the reference stress and length of the cone program (the answer
/// does not depend on them, the solver's convergence does).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScalingParams {
    /// The reference stress S (Pa), positive. Default
    /// [`Scaling::for_body`]`(H, ρ_max, |g|, c_max)`: ρ g H with H the height of the bodies'
    /// bounding box, ρ_max the largest density of a body's material, c_max the largest
    /// cohesion of a material or a boundary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stress: Option<f64>,
    /// The reference length L (m), positive. Default 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
}

/// The `[output]` table: how often the run writes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputParams {
    /// Simulated time (s) between ParaView frames, at least 0; 0 writes the first and last
    /// frames only. Default 0.
    pub frame_interval: f64,
    /// Simulated time (s) between rows of the series table, at least 0; 0 writes every step.
    /// Default 0.
    pub series_interval: f64,
    /// Also write each plot as PNG, beside its SVG. Default false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub png: bool,
    /// Wall time (s) between checkpoints (`checkpoint.bin` in the output folder, from
    /// which `talus run --resume` continues the run), positive; absent: a checkpoint only
    /// when the run is interrupted (SIGINT, SIGTERM). Front-weathering and plain runs
    /// write checkpoints (docs/checkpoints.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_interval: Option<f64>,
}

/// The `[benchmark]` table: the reference a scene is checked against, tagged by `kind`.
///
/// Later benchmarks of the paper (uniform weathering, a weathering front, a retaining wall)
/// become further variants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Benchmark {
    /// The sliding block of the paper's section 4: a rigid block on a plane, whose slide is
    /// S(t) = ½ (g sin β − g cos β tan φ − cA/m) t², or no motion where that is ≤ 0.
    SlidingBlock {
        /// The plane's inclination β (degrees), in (0, 90).
        slope_deg: f64,
        /// The interface friction angle φ (degrees), in [0, 90).
        friction_deg: f64,
        /// The interface cohesion c (Pa), at least 0.
        cohesion: f64,
        /// The interface area A (m² per metre of thickness, i.e. the base length in m),
        /// positive.
        interface_area: f64,
        /// The block's mass m (kg per metre of thickness), positive.
        mass: f64,
    },
    /// The uniformly weathering vertical cliff of the paper's section 5, against the
    /// log-spiral limit-analysis sequence of Utili & Crosta (2011a)
    /// ([`crate::limit_analysis::failure_sequence`]) of the same cliff (height, friction and
    /// unit weight from the scene).
    UniformWeathering {
        /// Where the reference mechanisms' lower end lies: `"toe"` (Utili & Crosta) or
        /// `"face"`. Default `"toe"`.
        #[serde(default = "default_lower_end")]
        lower_end: crate::limit_analysis::LowerEnd,
    },
}

impl Benchmark {
    /// The `kind` written in files, e.g. `"sliding-block"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Benchmark::SlidingBlock { .. } => "sliding-block",
            Benchmark::UniformWeathering { .. } => "uniform-weathering",
        }
    }
}

impl Scene {
    /// Reads and validates a scene from TOML text. The first problem found is the error;
    /// [`Scene::check_toml_str`] reports them all.
    pub fn from_toml_str(text: &str) -> Result<Self, SceneError> {
        Self::check_toml_str(text).map_err(|mut problems| problems.swap_remove(0))
    }

    /// Reads and validates a scene file (see [`Scene::from_toml_str`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// Reads and validates a scene from TOML text, reporting every problem (for
    /// `talus check`). A text that is not TOML or does not fit the schema gives one
    /// [`SceneError::Toml`]; a scene that fits gives every [`SceneError::Invalid`] found, in
    /// file order of sections. The list is never empty.
    pub fn check_toml_str(text: &str) -> Result<Self, Vec<SceneError>> {
        let index = SpanIndex::new(text);
        let scene: Scene = toml::from_str(text)
            .map_err(|e| vec![SceneError::from_toml(e, text, index.as_ref())])?;
        let mut problems = scene.problems();
        if problems.is_empty() {
            return Ok(scene);
        }
        if let Some(index) = &index {
            for p in &mut problems {
                p.locate(index, text);
            }
        }
        Err(problems)
    }

    /// Checks every value, giving the first problem (without a line: the scene may not come
    /// from a file). Called by the readers and by [`Scene::build`].
    pub fn validate(&self) -> Result<(), SceneError> {
        let mut problems = self.problems();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.swap_remove(0))
        }
    }

    /// Every problem of the scene, each a [`SceneError::Invalid`] naming its field.
    pub fn problems(&self) -> Vec<SceneError> {
        validate::problems(self)
    }

    /// Validates the scene and sets up its simulation: the bodies filled with particles
    /// (each at its own spacing, of its material, with the material's cohesion), the
    /// supports applied, the rigid boundaries, the effects and the parameters.
    ///
    /// Bodies are filled in order; a particle that coincides with one of an earlier body
    /// (bodies sharing an edge) is left out, so that the shared edge carries one particle per
    /// site. The first mesh knows the bodies' outlines, so that a re-entrant corner (a
    /// cliff's toe) is not bridged. Errors: the first validation problem, a support that fixes no particle, or a
    /// simulation that cannot be set up (see [`SceneError`]).
    pub fn build(&self) -> Result<talus_pfem::Simulation, SceneError> {
        build::build(self)
    }

    /// What a run of the scene needs, without building it: the particles (the bodies filled
    /// as [`Scene::build`] fills them, the supports checked), an estimate of the run's peak
    /// memory and the most steps or states it takes. Linear in the particles, and no mesh is
    /// built: about a second for 10⁷ particles. Errors: the first validation problem, or a
    /// support that fixes no particle.
    pub fn resources(&self) -> Result<Resources, SceneError> {
        resources::resources(self)
    }

    /// The refusals of a scene whose run needs more than `limits` allow: more memory than
    /// [`ResourceLimits::max_memory`] (by default, the machine's available memory,
    /// [`machine_memory`]), or more than [`MAX_STEPS`] steps without
    /// [`ResourceLimits::allow_many_steps`]. Each names the field to change
    /// (`bodies[0].spacing`, `time.duration`, `weathering.decrement`). `needs` comes from
    /// [`Scene::resources`].
    pub fn resource_refusals(&self, needs: &Resources, limits: &ResourceLimits) -> Vec<SceneError> {
        let available = if limits.max_memory.is_some() {
            None
        } else {
            machine_memory()
        };
        resources::refusals(self, needs, limits, available)
    }

    /// The scene as TOML text (defaults that were not written stay unwritten). Reading it
    /// back gives an equal scene.
    pub fn to_toml_string(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Write(Box::new(e)))
    }

    /// The rigid boundaries simulated: the `[[boundaries]]`, then the wall of a `[walls]`
    /// table of positive height, named [`WALL_BOUNDARY`].
    pub fn resolved_boundaries(&self) -> Vec<BoundarySpec> {
        let mut all = self.boundaries.clone();
        if let Some(w) = &self.walls {
            let vertices = w.boundary_polyline();
            if !vertices.is_empty() {
                all.push(BoundarySpec {
                    name: WALL_BOUNDARY.to_owned(),
                    vertices,
                    contact: w.contact,
                });
            }
        }
        all
    }

    /// The index of the wall's boundary among [`Scene::resolved_boundaries`], if the scene has
    /// a wall of positive height.
    pub fn wall_boundary(&self) -> Option<usize> {
        let w = self.walls.as_ref()?;
        (w.height > 0.0).then_some(self.boundaries.len())
    }

    /// The scene's name.
    pub fn name(&self) -> &str {
        &self.info.name
    }

    /// The scene's description.
    pub fn description(&self) -> &str {
        &self.info.description
    }

    /// The index of the material named `name`.
    pub fn material_index(&self, name: &str) -> Option<usize> {
        self.materials.iter().position(|m| m.name == name)
    }

    /// The effects used: the `[effects]` table with its scene-dependent defaults filled in
    /// (plasticity when a material has strength, contact when there are boundaries).
    pub fn resolved_effects(&self) -> Effects {
        let e = &self.effects;
        Effects {
            gravity: e.gravity,
            inertia: e.inertia.into(),
            plasticity: e
                .plasticity
                .unwrap_or_else(|| self.materials.iter().any(|m| m.mohr_coulomb.is_some())),
            contact: e.contact.unwrap_or(!self.resolved_boundaries().is_empty()),
            remeshing: e.remeshing.into(),
        }
    }

    /// The scaling used: the `[scaling]` table with its defaults filled in (see
    /// [`ScalingParams`]).
    pub fn resolved_scaling(&self) -> Result<Scaling, SceneError> {
        let stress = match self.scaling.stress {
            Some(s) => s,
            None => {
                let (height, density) = self.height_and_density();
                let material_cohesion = self
                    .materials
                    .iter()
                    .filter_map(|m| m.mohr_coulomb.map(|mc| mc.cohesion));
                let contact_cohesion = self
                    .resolved_boundaries()
                    .into_iter()
                    .map(|b| talus_pfem::ContactLaw::from(b.contact).cohesion());
                let cohesion = material_cohesion
                    .chain(contact_cohesion)
                    .fold(0.0, f64::max);
                let g = self.gravity[0].hypot(self.gravity[1]);
                Scaling::for_body(height, density, g, cohesion).stress()
            }
        };
        let length = self.scaling.length.unwrap_or(1.0);
        Scaling::new(stress, length).map_err(SceneError::from_pfem_input)
    }

    /// The bodies' height H (m; their bounding box in y, 1 if flat) and the largest density
    /// ρ_max (kg/m³) of a body's material: the weight scale ρ_max g H of the defaults.
    fn height_and_density(&self) -> (f64, f64) {
        let (lo, hi) = self.vertical_extent();
        let density = (self.bodies.iter())
            .filter_map(|b| self.material_index(&b.material))
            .map(|m| self.materials[m].density)
            .fold(0.0, f64::max);
        let height = if hi > lo { hi - lo } else { 1.0 };
        (height, density)
    }

    /// The smallest yield radius of the pressure cones (Pa): `[solver] yield_radius_floor`,
    /// by default 10⁻⁶ ρ_max g H.
    pub fn yield_radius_floor(&self) -> f64 {
        self.solver.yield_radius_floor.unwrap_or_else(|| {
            let (height, density) = self.height_and_density();
            let g = self.gravity[0].hypot(self.gravity[1]);
            let floor = 1e-6 * density * g * height;
            if floor.is_finite() { floor } else { 0.0 }
        })
    }

    /// The cone solver's settings: [`Settings::default`] with the `[solver]` table's
    /// tolerance, iteration limit and KKT solver. The structured backend's warm start is off
    /// by default for a uniform-weathering bisection (see [`SolverParams::warm_start`]).
    pub fn solver_settings(&self) -> Result<Settings, SceneError> {
        let mut settings = validate::solver_settings(&self.solver)?;
        let bisection = matches!(
            self.weathering,
            Some(WeatheringSpec::Uniform {
                search: SearchMethod::Bisection,
                ..
            })
        );
        if self.solver.warm_start.is_none() && bisection {
            settings.warm_start = false;
        }
        Ok(settings)
    }

    /// The bodies' bounding box in y: (lowest, highest) vertex elevation (m).
    pub fn vertical_extent(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for v in self.bodies.iter().flat_map(|b| &b.polygon) {
            lo = lo.min(v[1]);
            hi = hi.max(v[1]);
        }
        (lo, hi)
    }

    /// The parameters of a uniform-weathering recession run, with the `[failure]` table's
    /// defaults filled in; `None` unless the scene has uniform weathering. The start cohesion
    /// is that of the materials (validation makes every strength material share it).
    pub fn recession_params(&self) -> Result<Option<RecessionParams>, SceneError> {
        let Some(WeatheringSpec::Uniform {
            decrement,
            search,
            min_cohesion,
        }) = self.weathering.clone()
        else {
            return Ok(None);
        };
        self.validate()?;
        let failure = self
            .failure
            .expect("validated: uniform weathering has a [failure] table");
        let (lo, hi) = self.vertical_extent();
        let spacing = self
            .bodies
            .iter()
            .map(|b| b.spacing)
            .fold(f64::INFINITY, f64::min);
        let start_cohesion = self
            .materials
            .iter()
            .filter_map(|m| m.mohr_coulomb.map(|mc| mc.cohesion))
            .fold(0.0, f64::max);
        Ok(Some(RecessionParams {
            search: match search {
                SearchMethod::Stepping => Search::Stepping { decrement },
                SearchMethod::Bisection => Search::Bisection {
                    tolerance: decrement,
                },
            },
            failure_index: failure.index,
            height: failure.height.unwrap_or(hi - lo),
            top_level: failure.top_level.unwrap_or(hi),
            level_tolerance: failure.level_tolerance.unwrap_or(0.5 * spacing),
            start_cohesion,
            min_cohesion,
            max_failures: failure.max_failures,
            resurface: self.debris.unwrap_or_default().resurface.into(),
        }))
    }

    /// The simulation's parameters: [`SimulationParams::new`] with the scene's time step,
    /// θs, gravity, scaling and solver settings, then the `[mesh]` and `[solver]` values.
    pub fn simulation_params(&self) -> Result<SimulationParams, SceneError> {
        let mut params = SimulationParams::new(StepParams {
            dt: self.time.dt,
            theta1: self.time.theta1,
            theta2: self.time.theta2,
            gravity: self.gravity,
            scaling: self.resolved_scaling()?,
            solver: self.solver_settings()?,
            yield_radius_floor: self.yield_radius_floor(),
        });
        if let Some(alpha) = self.mesh.alpha {
            params.alpha = alpha;
        }
        if let Some(n) = self.solver.max_halvings {
            params.max_halvings = n;
        }
        if let Some(n) = self.solver.friction_iterations {
            params.friction_iterations = n;
        }
        if let Some(t) = self.solver.slip_tolerance {
            params.slip_tolerance = t;
        }
        if let Some(m) = self.solver.non_associated {
            params.non_associated = m.into();
        }
        if let Some(t) = self.solver.pressure_tolerance {
            params.pressure_tolerance = t;
        }
        if self.effects.active_region {
            params.region = Some(self.effects.region.unwrap_or_default().into());
        }
        params.midpoint_configuration = self.time.configuration == Configuration::Midpoint;
        Ok(params)
    }
}

fn default_failure_index() -> f64 {
    3.5e-3
}

fn default_lower_end() -> crate::limit_analysis::LowerEnd {
    crate::limit_analysis::LowerEnd::Toe
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

fn one() -> f64 {
    1.0
}

/// Reads a point `[x, y]`, refusing any other number of coordinates (a plain `[f64; 2]`
/// would silently drop a third).
fn de_point<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(deserializer)?;
    match v[..] {
        [x, y] => Ok([x, y]),
        _ => Err(serde::de::Error::custom(format_args!(
            "has {} coordinates; write a point as [x, y]",
            v.len()
        ))),
    }
}

/// Reads a contact law, refusing any field its law does not take (the internally tagged
/// [`ContactLaw`] alone would accept `{ law = "rough", bogus = 1 }`).
fn de_contact<'de, D: Deserializer<'de>>(deserializer: D) -> Result<ContactLaw, D::Error> {
    use serde::de::Error;
    const LAWS: &[&str] = &["frictionless", "frictional", "cohesive-frictional", "rough"];
    let table = toml::Table::deserialize(deserializer)?;
    let law = match table.get("law") {
        None => return Err(D::Error::missing_field("law")),
        Some(toml::Value::String(law)) => law.clone(),
        Some(other) => {
            return Err(D::Error::custom(format_args!(
                "invalid type: {} for `law`, expected one of {}",
                other.type_str(),
                LAWS.join(", ")
            )));
        }
    };
    let (fields, note): (&[&str], &str) = match law.as_str() {
        "frictionless" => (
            &[],
            "the \"frictionless\" law takes no parameters: it carries no shear",
        ),
        "rough" => (&[], "the \"rough\" law takes no parameters: it never slips"),
        "frictional" => (
            &["friction_deg"],
            "the \"frictional\" law takes only `friction_deg` (with a cohesion, use law = \
             \"cohesive-frictional\")",
        ),
        "cohesive-frictional" => (
            &["friction_deg", "cohesion"],
            "the \"cohesive-frictional\" law takes `friction_deg` and `cohesion`",
        ),
        other => return Err(D::Error::unknown_variant(other, LAWS)),
    };
    if let Some(key) = table
        .keys()
        .find(|k| k.as_str() != "law" && !fields.contains(&k.as_str()))
    {
        return Err(D::Error::custom(format_args!(
            "unknown field `{key}`: {note}"
        )));
    }
    ContactLaw::deserialize(toml::Value::Table(table)).map_err(D::Error::custom)
}

/// Reads a list of polylines `[[[x, y], …], …]` (see [`de_point`]).
/// `clock = "paused" | "continuous"`, with an error that names the field (serde's own names
/// only the `[weathering]` table of an internally tagged enum).
fn de_clock<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<talus_pfem::front::ClockMode, D::Error> {
    let v = String::deserialize(deserializer)?;
    match v.as_str() {
        "paused" => Ok(talus_pfem::front::ClockMode::Paused),
        "continuous" => Ok(talus_pfem::front::ClockMode::Continuous),
        "event" => Ok(talus_pfem::front::ClockMode::Event),
        _ => Err(serde::de::Error::custom(format_args!(
            "clock must be \"paused\", \"continuous\" or \"event\", got {v:?}"
        ))),
    }
}

fn de_polylines<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<Vec<[f64; 2]>>, D::Error> {
    let v = Vec::<Vec<Vec<f64>>>::deserialize(deserializer)?;
    v.iter()
        .enumerate()
        .map(|(j, line)| {
            line.iter()
                .enumerate()
                .map(|(i, p)| match p[..] {
                    [x, y] => Ok([x, y]),
                    _ => Err(serde::de::Error::custom(format_args!(
                        "polyline {j}, vertex {i} has {} coordinates; write each vertex as [x, y]",
                        p.len()
                    ))),
                })
                .collect()
        })
        .collect()
}

/// Reads a list of points `[[x, y], …]` (see [`de_point`]).
fn de_points<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<[f64; 2]>, D::Error> {
    let v = Vec::<Vec<f64>>::deserialize(deserializer)?;
    v.iter()
        .enumerate()
        .map(|(i, p)| match p[..] {
            [x, y] => Ok([x, y]),
            _ => Err(serde::de::Error::custom(format_args!(
                "vertex {i} has {} coordinates; write each vertex as [x, y]",
                p.len()
            ))),
        })
        .collect()
}
