//! `cargo xtask column-bench`: the granular-column convergence study (docs/benchmarks.md,
//! "Granular column convergence").
//!
//! A column of cohesionless Mohr-Coulomb material (φ = 30°, ψ = 0, c = 0; ρ = 2000 kg/m³,
//! E = 10 MPa, ν = 0.3, the collapsing heap's material of the pfem tests), height
//! h0 = 4 m and width d0 = h0/a for each aspect ratio a, stands on a rough base (y = 0)
//! against a smooth vertical wall (x = 0) on its left, free on its right. Released from rest,
//! it runs until every particle is slower than 0.05 m/s (and stays so for 0.2 s) or until the
//! time cap, remeshed before every step, at spacings h0/N for each resolution N.
//!
//! Measured per case: the run-out, as the toe of the deposit (the farthest x at which the
//! mesh is at least one spacing thick, measured along vertical lines) and as the farthest
//! meshed particle's x (both from the wall), and at the fixed thicknesses 0.05 h0 and 0.1 h0
//! (from the deposit's profile, sampled every 0.1 m); the final height at the wall (the
//! highest meshed particle within one spacing of it); the rest time; the mesh area at the
//! start and at the end (the deposit's bulking); percentiles of the accumulated plastic
//! strain; particles, steps, solves and wall time. The friction fixed point may take 20
//! solves a sub-step (the library's default is 10: at h0/40 the rough base once stopped a
//! run with a mismatch 1% above the tolerance after 10 solves at Δt/16). Between
//! successive resolutions it gives the relative change of the toe run-out and of the height,
//! and over three the observed order p = log2(|f_h − f_{h/2}| / |f_{h/2} − f_{h/4}|). The bar
//! (the granular-flow item of the section-6 issue): between the two finest resolutions both
//! change by less than 5%, for each aspect ratio; the bench exits non-zero on a miss, naming
//! it. It writes `target/bench-suite/<name>.md` and `<name>.json` (`column` by default)
//! after every case, so that a long bench leaves what it has.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use talus_scenarios::pfem::conic::{Backend, Settings};
use talus_scenarios::pfem::geometry::{Polygon, fill_polygon};
use talus_scenarios::pfem::material::{ElasticParams, MaterialParams, MohrCoulombParams};
use talus_scenarios::pfem::{
    ContactLaw, Effects, Inertia, NonAssociated, Particles, Remeshing, RigidBoundary, Scaling,
    Simulation, SimulationParams, StepParams,
};

use crate::bars::{Bar, verdict};

/// The column's height h0 (m): the 4 m of the collapsing heap of the pfem tests.
const H0: f64 = 4.0;
/// Gravity (m/s²), as in the pfem tests.
const G: f64 = 10.0;
/// The density (kg/m³).
const DENSITY: f64 = 2000.0;
/// Young's modulus (Pa) and Poisson's ratio.
const ELASTIC: (f64, f64) = (1e7, 0.3);
/// The friction angle φ and dilation angle ψ (degrees).
const PHI_PSI: (f64, f64) = (30.0, 0.0);
/// The speed (m/s) below which every particle counts as at rest.
const REST_SPEED: f64 = 0.05;
/// How long (s) every particle must stay below [`REST_SPEED`] for the run to stop.
const REST_HOLD: f64 = 0.2;
/// The sampling interval (m) of the deposit's profile.
const PROFILE_STEP: f64 = 0.1;
/// The fixed thicknesses, as fractions of h0, at which the run-out is also measured (from the
/// profile, to within [`PROFILE_STEP`]): resolution independent, unlike the toe at one spacing.
const FIXED_THICKNESS: [f64; 2] = [0.05, 0.1];
/// The bar: the largest relative change between the two finest resolutions.
const BAR_CHANGE: f64 = 0.05;

/// `column-bench` options.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// The aspect ratios a = h0/d0.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1.0, 2.0])]
    pub aspects: Vec<f64>,
    /// The resolutions N: spacings h0/N.
    #[arg(long, value_delimiter = ',', default_values_t = vec![20, 40, 80])]
    pub resolutions: Vec<u32>,
    /// The time cap (s).
    #[arg(long, default_value_t = 6.0)]
    pub until: f64,
    /// How the cones of ψ < φ are written: `lagged_pressure` (default), `davis` or
    /// `fixed_pressure`.
    #[arg(long = "non-associated", default_value = "lagged_pressure", value_parser = parse_method)]
    pub non_associated: NonAssociated,
    /// The base's contact law: `rough` (default), `smooth` or the friction angle in degrees
    /// of a frictional base (e.g. `30`).
    #[arg(long, default_value = "rough", value_parser = parse_law)]
    pub base: ContactLaw,
    /// The alpha-shape parameter α of the remeshing.
    #[arg(long, default_value_t = 1.3)]
    pub alpha: f64,
    /// The time step Δt (s) at the coarsest resolution given.
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Scale Δt with the spacing (Δt ∝ h from the coarsest resolution) instead of keeping it.
    #[arg(long)]
    pub dt_with_spacing: bool,
    /// Solve each dynamic step on the cells of the predicted midpoint configuration.
    #[arg(long)]
    pub midpoint: bool,
    /// The most solves of the friction fixed point in a sub-step (the library's default is
    /// 10; the rough base at h0/40 once left a mismatch 1% above the tolerance after 10).
    #[arg(long, default_value_t = 20)]
    pub friction_iterations: u32,
    /// The floor of the yield cones' radius at zero mean stress, as a fraction of ρ g h0
    /// (`[solver] yield_radius_floor` of a scene; its default 10⁻⁶).
    #[arg(long, default_value_t = 1e-6)]
    pub yield_floor: f64,
    /// Solve on Clarabel instead of the structured backend (the library's default).
    #[arg(long)]
    pub clarabel: bool,
    /// The report's file stem under target/bench-suite.
    #[arg(long, default_value = "column")]
    pub name: String,
    /// Keep the cases of an earlier report of the same name and settings; run only the rest.
    #[arg(long)]
    pub reuse: bool,
}

fn parse_method(s: &str) -> Result<NonAssociated, String> {
    match s.replace('-', "_").as_str() {
        "lagged_pressure" => Ok(NonAssociated::LaggedPressure),
        "davis" => Ok(NonAssociated::Davis),
        "fixed_pressure" => Ok(NonAssociated::FixedPressure),
        _ => Err(format!(
            "`{s}`: expected lagged_pressure, davis or fixed_pressure"
        )),
    }
}

fn parse_law(s: &str) -> Result<ContactLaw, String> {
    match s {
        "rough" => Ok(ContactLaw::Rough),
        "smooth" => Ok(ContactLaw::Frictionless),
        _ => s
            .parse::<f64>()
            .map(|friction_deg| ContactLaw::Frictional { friction_deg })
            .map_err(|_| format!("`{s}`: expected rough, smooth or a friction angle (degrees)")),
    }
}

/// The settings a case ran with (the reuse of a case needs them all equal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseSettings {
    /// The cones of ψ < φ.
    pub non_associated: NonAssociated,
    /// The base's contact law.
    pub base: ContactLaw,
    /// The alpha-shape parameter.
    pub alpha: f64,
    /// The time step (s).
    pub dt: f64,
    /// The time cap (s).
    pub until: f64,
    /// Whether the steps solve on the midpoint configuration.
    pub midpoint: bool,
    /// The most solves of the friction fixed point in a sub-step.
    #[serde(default = "default_friction_iterations")]
    pub friction_iterations: u32,
    /// The yield radius floor as a fraction of ρ g h0.
    #[serde(default = "default_yield_floor")]
    pub yield_floor: f64,
    /// Whether the structured backend solved the steps (Clarabel otherwise).
    #[serde(default)]
    pub structured: bool,
}

/// A scene's default yield radius floor, as a fraction of ρ g H.
fn default_yield_floor() -> f64 {
    1e-6
}

/// The friction fixed point's default limit (`SimulationParams::new`'s).
fn default_friction_iterations() -> u32 {
    10
}

/// One column at one spacing.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ColumnCase {
    /// The aspect ratio a = h0/d0.
    pub aspect: f64,
    /// The resolution N (spacing h0/N).
    pub resolution: u32,
    /// The spacing (m).
    pub spacing: f64,
    /// The column's width d0 (m).
    pub width: f64,
    /// What it ran with.
    pub settings: CaseSettings,
    /// Particles.
    pub particles: usize,
    /// `at rest`, `time cap` or the step error.
    pub status: String,
    /// The simulated time at the end (s).
    pub end_time: f64,
    /// When every particle fell below 0.05 m/s for good (s), if it did.
    pub rest_time: Option<f64>,
    /// The largest speed at the end (m/s).
    pub final_max_speed: f64,
    /// The toe of the deposit: the farthest x where the mesh is at least one spacing thick (m).
    pub runout_toe: f64,
    /// The farthest meshed particle's x (m).
    pub runout_farthest: f64,
    /// The highest meshed particle within one spacing of the wall (m).
    pub height_at_wall: f64,
    /// The mesh area at the start and at the end (m² per metre).
    pub area: [f64; 2],
    /// Particles in no triangle at the end.
    pub unmeshed: usize,
    /// The accumulated plastic shear strain over the particles: the mass-weighted mean, and
    /// the 50th, 90th and 99th percentiles (localisation into bands a cell wide shows as
    /// upper percentiles that grow as the spacing shrinks).
    #[serde(default)]
    pub plastic_strain: [f64; 4],
    /// The deposit's profile: the mesh's thickness (m) every [`PROFILE_STEP`] from the wall.
    #[serde(default)]
    pub profile: Vec<f64>,
    /// Steps.
    pub steps: u64,
    /// Solves.
    pub solves: u64,
    /// Steps retried in sub-steps.
    pub retried_steps: u64,
    /// Wall time (s).
    pub wall_time: f64,
}

impl ColumnCase {
    /// The run-out at thickness `t` (m): the farthest sample of the profile at least `t`
    /// thick (0 if none).
    pub fn toe_at(&self, t: f64) -> f64 {
        self.profile
            .iter()
            .rposition(|&v| v >= t)
            .map_or(0.0, |i| i as f64 * PROFILE_STEP)
    }
}

/// The column of `aspect` at resolution `n`, set up as `settings` say.
fn column(aspect: f64, n: u32, settings: &CaseSettings) -> Result<Simulation> {
    let (h, d0) = (H0 / f64::from(n), H0 / aspect);
    let polygon = Polygon::new(vec![[0.0, 0.0], [d0, 0.0], [d0, H0], [0.0, H0]])?;
    let cloud = fill_polygon(&polygon, h)?;
    let count = cloud.points.len();
    let particles = Particles::new(
        cloud.points,
        cloud.spacing,
        vec![0; count],
        vec![0.0; count],
    )?;
    let material = MaterialParams::new(
        DENSITY,
        ElasticParams::new(ELASTIC.0, ELASTIC.1)?,
        Some(MohrCoulombParams::new(0.0, PHI_PSI.0, PHI_PSI.1)?),
    )?;
    let base = RigidBoundary::new("base", vec![[-H0, 0.0], [12.0 * H0, 0.0]], settings.base)?;
    let wall = RigidBoundary::new(
        "wall",
        vec![[0.0, 3.0 * H0], [0.0, -H0]],
        ContactLaw::Frictionless,
    )?;
    let effects = Effects {
        gravity: true,
        inertia: Inertia::Dynamic,
        plasticity: true,
        contact: true,
        remeshing: Remeshing::EveryStep,
    };
    let scaling = Scaling::for_body(H0, DENSITY, G, 0.0);
    let mut params = SimulationParams::new(StepParams {
        dt: settings.dt,
        theta1: 1.0,
        theta2: 1.0,
        gravity: [0.0, -G],
        scaling,
        solver: Settings {
            backend: if settings.structured {
                Backend::Structured
            } else {
                Backend::Clarabel
            },
            ..Settings::default()
        },
        yield_radius_floor: settings.yield_floor * scaling.stress(),
    });
    params.alpha = settings.alpha;
    params.non_associated = settings.non_associated;
    params.midpoint_configuration = settings.midpoint;
    params.friction_iterations = settings.friction_iterations;
    Ok(Simulation::with_known_boundary(
        particles,
        vec![material],
        vec![base, wall],
        effects,
        params,
        &cloud.boundary_edges,
    )?)
}

/// Runs one case to rest or to the time cap, printing progress.
fn run_case(aspect: f64, n: u32, settings: &CaseSettings) -> Result<ColumnCase> {
    let start = Instant::now();
    let mut sim = column(aspect, n, settings)?;
    let label = format!("a = {aspect}, h0/{n}");
    let area0 = sim.area();
    println!(
        "{label}: {} particles, Δt = {} s, until {} s",
        sim.particles().len(),
        settings.dt,
        settings.until
    );
    let (mut moved, mut rest_since, mut status) = (false, None::<f64>, "time cap".to_string());
    let mut next_print = 0.25;
    while sim.time() < settings.until - 1e-9 {
        if let Err(e) = sim.step() {
            status = format!("failed at t = {:.2} s: {e}", sim.time());
            break;
        }
        let v = sim.particles().max_speed();
        moved |= v >= REST_SPEED;
        if v >= REST_SPEED {
            rest_since = None;
        } else if moved && rest_since.is_none() {
            rest_since = Some(sim.time());
        }
        if sim.time() >= next_print - 1e-9 {
            next_print += 0.25;
            let s = sim.stats();
            println!(
                "  {label}: t = {:.2} s, max speed {v:.3} m/s, {} steps, {} solves, {} retried, \
                 wall {:.0} s",
                sim.time(),
                s.steps,
                s.solves,
                s.retried_steps,
                start.elapsed().as_secs_f64()
            );
        }
        if rest_since.is_some_and(|t| sim.time() - t >= REST_HOLD - 1e-9) {
            status = "at rest".into();
            break;
        }
    }
    let rest_time = rest_since.filter(|_| status == "at rest");
    Ok(measure(
        aspect, n, settings, &sim, area0, status, rest_time, start,
    ))
}

/// The case's numbers from the final state.
#[allow(clippy::too_many_arguments)]
fn measure(
    aspect: f64,
    n: u32,
    settings: &CaseSettings,
    sim: &Simulation,
    area0: f64,
    status: String,
    rest_time: Option<f64>,
    start: Instant,
) -> ColumnCase {
    let h = H0 / f64::from(n);
    let p = sim.particles();
    let tris = sim.triangles();
    let mut meshed = vec![false; p.len()];
    for t in tris {
        for &k in t {
            meshed[k] = true;
        }
    }
    let meshed_x = || (0..p.len()).filter(|&k| meshed[k]).map(|k| p.position[k]);
    let farthest = meshed_x().map(|q| q[0]).fold(0.0, f64::max);
    let height_at_wall = meshed_x()
        .filter(|q| q[0] < h)
        .map(|q| q[1])
        .fold(0.0, f64::max);
    let s = sim.stats();
    ColumnCase {
        aspect,
        resolution: n,
        spacing: h,
        width: H0 / aspect,
        settings: settings.clone(),
        particles: p.len(),
        status,
        end_time: sim.time(),
        rest_time,
        final_max_speed: p.max_speed(),
        runout_toe: toe(&p.position, tris, h, farthest),
        runout_farthest: farthest,
        height_at_wall,
        area: [area0, sim.area()],
        unmeshed: meshed.iter().filter(|m| !**m).count(),
        plastic_strain: plastic_strain_stats(p),
        profile: (0..=(farthest / PROFILE_STEP).ceil() as usize)
            .map(|i| thickness(&p.position, tris, i as f64 * PROFILE_STEP))
            .collect(),
        steps: s.steps,
        solves: s.solves,
        retried_steps: s.retried_steps,
        wall_time: start.elapsed().as_secs_f64(),
    }
}

/// The mass-weighted mean of the accumulated plastic strain and its 50th, 90th and 99th
/// percentiles over the particles.
fn plastic_strain_stats(p: &Particles) -> [f64; 4] {
    let mut e = p.plastic_strain.clone();
    let mean = e.iter().zip(&p.mass).map(|(e, m)| e * m).sum::<f64>() / p.total_mass();
    e.sort_by(f64::total_cmp);
    let at = |q: f64| e[((q * (e.len() - 1) as f64).round() as usize).min(e.len() - 1)];
    [mean, at(0.5), at(0.9), at(0.99)]
}

/// The mesh's thickness along the vertical line at `x`: the summed lengths of its
/// intersections with the triangles (which do not overlap).
pub fn thickness(position: &[[f64; 2]], triangles: &[[usize; 3]], x: f64) -> f64 {
    let mut total = 0.0;
    for t in triangles {
        let v = t.map(|k| position[k]);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..3 {
            let (a, b) = (v[i], v[(i + 1) % 3]);
            let (x0, x1) = (a[0].min(b[0]), a[0].max(b[0]));
            if x < x0 || x > x1 || x1 == x0 {
                continue;
            }
            let y = a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]);
            lo = lo.min(y);
            hi = hi.max(y);
        }
        if hi > lo {
            total += hi - lo;
        }
    }
    total
}

/// The toe: the farthest x in [0, `farthest`] at which the mesh is at least `h` thick,
/// sampled every h/8 (0 if nowhere).
pub fn toe(position: &[[f64; 2]], triangles: &[[usize; 3]], h: f64, farthest: f64) -> f64 {
    let samples = (farthest / (h / 8.0)).ceil() as usize;
    (0..=samples)
        .rev()
        .map(|i| i as f64 * h / 8.0)
        .find(|&x| thickness(position, triangles, x) >= h)
        .unwrap_or(0.0)
}

/// The change between two successive resolutions and the order over three, per aspect.
#[derive(Debug, Clone, Serialize)]
pub struct Convergence {
    /// The aspect ratio.
    pub aspect: f64,
    /// The resolutions, coarse to fine.
    pub resolutions: Vec<u32>,
    /// The toe run-out's relative change between successive resolutions.
    pub toe_change: Vec<f64>,
    /// The farthest particle's relative change.
    pub farthest_change: Vec<f64>,
    /// The relative change of the run-out at a fixed thickness, for each of
    /// [`FIXED_THICKNESS`] (from the profiles).
    pub fixed_toe_change: Vec<Vec<f64>>,
    /// The height at the wall's relative change.
    pub height_change: Vec<f64>,
    /// The observed order of the toe run-out over successive triples.
    pub toe_order: Vec<f64>,
    /// The observed order of the height.
    pub height_order: Vec<f64>,
}

/// The relative changes f_{i+1}/f_i − 1.
fn changes(f: &[f64]) -> Vec<f64> {
    f.windows(2).map(|w| w[1] / w[0] - 1.0).collect()
}

/// The observed orders p = log2(|f_h − f_{h/2}| / |f_{h/2} − f_{h/4}|) over successive
/// triples (for resolutions doubling each time).
fn orders(f: &[f64]) -> Vec<f64> {
    f.windows(3)
        .map(|w| ((w[0] - w[1]).abs() / (w[1] - w[2]).abs()).log2())
        .collect()
}

/// The convergence of each aspect's cases (sorted by resolution).
fn convergence(cases: &[ColumnCase], aspects: &[f64]) -> Vec<Convergence> {
    aspects
        .iter()
        .map(|&a| {
            let mut of: Vec<&ColumnCase> = cases.iter().filter(|c| c.aspect == a).collect();
            of.sort_by_key(|c| c.resolution);
            let toe: Vec<f64> = of.iter().map(|c| c.runout_toe).collect();
            let far: Vec<f64> = of.iter().map(|c| c.runout_farthest).collect();
            let height: Vec<f64> = of.iter().map(|c| c.height_at_wall).collect();
            let fixed_toe_change = FIXED_THICKNESS
                .iter()
                .map(|&t| changes(&of.iter().map(|c| c.toe_at(t * H0)).collect::<Vec<_>>()))
                .collect();
            Convergence {
                aspect: a,
                resolutions: of.iter().map(|c| c.resolution).collect(),
                toe_change: changes(&toe),
                farthest_change: changes(&far),
                fixed_toe_change,
                height_change: changes(&height),
                toe_order: orders(&toe),
                height_order: orders(&height),
            }
        })
        .collect()
}

/// The bars: per aspect, the toe run-out and the height at the wall change by less than 5%
/// between the two finest resolutions; a case that did not come to rest misses too.
fn bars(cases: &[ColumnCase], conv: &[Convergence]) -> Vec<Bar> {
    let mut out = Vec::new();
    for c in conv {
        let finest = match c.resolutions.as_slice() {
            [.., a, b] => format!("h0/{a} → h0/{b}"),
            _ => "two resolutions".into(),
        };
        for (what, change) in [
            ("toe run-out", c.toe_change.last()),
            ("height at the wall", c.height_change.last()),
        ] {
            let name = format!(
                "column a = {}, {finest}: {what} changes by < {}%",
                c.aspect,
                BAR_CHANGE * 100.0
            );
            let measured = change.map_or("not measured".into(), |d| format!("{:+.1}%", d * 100.0));
            out.push(Bar::new(
                name,
                measured,
                change.is_some_and(|d| d.abs() < BAR_CHANGE),
            ));
        }
    }
    for c in cases.iter().filter(|c| c.status != "at rest") {
        out.push(Bar::new(
            format!("column a = {}, h0/{}: at rest", c.aspect, c.resolution),
            c.status.clone(),
            false,
        ));
    }
    out
}

/// The settings of the cases at resolution `n` (`coarsest` the grid's coarsest).
fn settings_for(options: &Options, coarsest: u32, n: u32) -> CaseSettings {
    let dt = if options.dt_with_spacing {
        options.dt * f64::from(coarsest) / f64::from(n)
    } else {
        options.dt
    };
    CaseSettings {
        non_associated: options.non_associated,
        base: options.base,
        alpha: options.alpha,
        dt,
        until: options.until,
        midpoint: options.midpoint,
        friction_iterations: options.friction_iterations,
        yield_floor: options.yield_floor,
        structured: !options.clarabel,
    }
}

/// The cases by aspect ratio, then resolution.
fn cases_sorted(cases: &[ColumnCase]) -> Vec<ColumnCase> {
    let mut c = cases.to_vec();
    c.sort_by(|a, b| {
        a.aspect
            .total_cmp(&b.aspect)
            .then(a.resolution.cmp(&b.resolution))
    });
    c
}

/// Runs the study and writes its report; fails naming each missed bar.
pub fn column_bench(root: &Path, options: &Options) -> Result<()> {
    verdict(&run_study(root, options)?)
}

impl Options {
    /// The defaults of `column-bench`, at the resolutions `resolutions`.
    pub fn at_resolutions(resolutions: Vec<u32>) -> Result<Options> {
        use clap::{Args, FromArgMatches};
        let matches = Options::augment_args(clap::Command::new("column-bench"))
            .try_get_matches_from(["column-bench"])?;
        let mut options = Options::from_arg_matches(&matches)?;
        options.resolutions = resolutions;
        Ok(options)
    }
}

/// Runs the study, writes `column.md` and `column.json` (under `options.name`) and gives its
/// bars.
pub fn run_study(root: &Path, options: &Options) -> Result<Vec<Bar>> {
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out)?;
    if options.resolutions.is_empty() || options.aspects.is_empty() {
        bail!("no resolutions or no aspect ratios");
    }
    let coarsest = *options.resolutions.iter().min().expect("non-empty");
    let earlier = if options.reuse {
        read_cases(&out.join(format!("{}.json", options.name)))?
    } else {
        Vec::new()
    };
    // The earlier cases outside this run's grid, with the settings it would give them, stay
    // in the report.
    let in_grid = |c: &ColumnCase| {
        options.aspects.contains(&c.aspect) && options.resolutions.contains(&c.resolution)
    };
    let mut cases: Vec<ColumnCase> = earlier
        .iter()
        .filter(|c| !in_grid(c) && c.settings == settings_for(options, coarsest, c.resolution))
        .cloned()
        .collect();
    for &aspect in &options.aspects {
        for &n in &options.resolutions {
            let settings = settings_for(options, coarsest, n);
            let found = earlier
                .iter()
                .find(|c| c.aspect == aspect && c.resolution == n && c.settings == settings);
            let case = match found {
                Some(c) => c.clone(),
                None => run_case(aspect, n, &settings)?,
            };
            print_case(&case);
            cases.push(case);
            write_report(&out, &cases_sorted(&cases), options)?;
        }
    }
    let cases = cases_sorted(&cases);
    let b = write_report(&out, &cases, options)?;
    println!(
        "wrote {}",
        out.join(format!("{}.md", options.name)).display()
    );
    Ok(b)
}

fn print_case(c: &ColumnCase) {
    println!(
        "a = {}, h0/{}: {}; toe {:.3} m, farthest {:.3} m, height at wall {:.3} m, rest {:?} s, \
         area {:.3} → {:.3} m², {} unmeshed, plastic strain mean/p50/p90/p99 {:.2?}, {} steps, \
         {} solves, wall {:.0} s",
        c.aspect,
        c.resolution,
        c.status,
        c.runout_toe,
        c.runout_farthest,
        c.height_at_wall,
        c.rest_time,
        c.area[0],
        c.area[1],
        c.unmeshed,
        c.plastic_strain,
        c.steps,
        c.solves,
        c.wall_time
    );
}

/// The cases of an earlier report (none if there is none).
fn read_cases(path: &Path) -> Result<Vec<ColumnCase>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(path)?;
    let v: serde_json::Value = serde_json::from_str(&text)?;
    serde_json::from_value(v["cases"].clone())
        .with_context(|| format!("reading {}", path.display()))
}

/// Writes `<name>.md` and `<name>.json`; gives the bars.
fn write_report(out: &Path, cases: &[ColumnCase], options: &Options) -> Result<Vec<Bar>> {
    let mut aspects: Vec<f64> = cases.iter().map(|c| c.aspect).collect();
    aspects.sort_by(f64::total_cmp);
    aspects.dedup();
    let conv = convergence(cases, &aspects);
    let b = bars(cases, &conv);
    let json = serde_json::json!({
        "height": H0,
        "cases": cases,
        "convergence": conv,
        "bars": b,
    });
    std::fs::write(
        out.join(format!("{}.json", options.name)),
        serde_json::to_string_pretty(&json)?,
    )?;
    std::fs::write(
        out.join(format!("{}.md", options.name)),
        markdown(options, cases, &conv, &b),
    )?;
    Ok(b)
}

fn pct(v: Option<&f64>) -> String {
    v.map_or("–".into(), |d| format!("{:+.1}%", d * 100.0))
}

/// The report.
fn markdown(options: &Options, cases: &[ColumnCase], conv: &[Convergence], b: &[Bar]) -> String {
    let mut md = format!(
        "# Granular column convergence\n\nA cohesionless column (φ = 30°, ψ = 0, c = 0, \
         ρ = 2000 kg/m³, E = 10 MPa, ν = 0.3), h0 = {H0} m, width d0 = h0/a, on a {:?} base \
         against a smooth wall at x = 0; {:?} cones, α = {}, Δt = {} s{}, at most {} solves of the \
         friction fixed point, remeshed every step; \
         run until every particle is slower than {REST_SPEED} m/s for {REST_HOLD} s or to \
         t = {} s. Toe: the farthest x where the mesh is at least one spacing thick; \
         farthest: the farthest meshed particle; height: the highest meshed particle within \
         one spacing of the wall; at 0.05 h0 and 0.1 h0: the farthest x where the deposit is \
         that thick (sampled every {PROFILE_STEP} m). Yield radius floor {:e} ρ g h0. Solved \
         on {}.\n\n",
        options.base,
        options.non_associated,
        options.alpha,
        options.dt,
        if options.dt_with_spacing {
            " at the coarsest, ∝ h"
        } else {
            ""
        },
        options.friction_iterations,
        options.until,
        options.yield_floor,
        if options.clarabel {
            "Clarabel"
        } else {
            "the structured backend"
        }
    );
    md.push_str(&cases_table(cases));
    md.push_str(&changes_table(conv));
    md.push_str(&crate::bars::report_section(b));
    md
}

/// The table of the cases.
fn cases_table(cases: &[ColumnCase]) -> String {
    let mut md = String::new();
    md.push_str(
        "| a | h0/N | particles | toe (m) | farthest (m) | at 0.05 h0, 0.1 h0 (m) | \
         height at wall (m) | rest (s) | \
         area start → end (m²) | εᵖ mean, p99 | steps | solves | retried | wall (s) | status |\n",
    );
    md.push_str(
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for c in cases {
        md.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.1}, {:.1} | {:.3} | {} | {:.3} → {:.3} | {:.2}, {:.2} | {} | {} | {} \
             | {:.0} | {} |\n",
            c.aspect,
            c.resolution,
            c.particles,
            c.runout_toe,
            c.runout_farthest,
            c.toe_at(FIXED_THICKNESS[0] * H0),
            c.toe_at(FIXED_THICKNESS[1] * H0),
            c.height_at_wall,
            c.rest_time.map_or("–".into(), |t| format!("{t:.2}")),
            c.area[0],
            c.area[1],
            c.plastic_strain[0],
            c.plastic_strain[3],
            c.steps,
            c.solves,
            c.retried_steps,
            c.wall_time,
            c.status
        ));
    }
    md
}

/// The table of the changes between successive resolutions and the orders.
fn changes_table(conv: &[Convergence]) -> String {
    let mut md = String::from(
        "\n## Changes between successive resolutions\n\n| a | resolutions | toe change | \
         farthest change | at 0.05 h0, 0.1 h0 change | height change | toe order p | \
         height order p |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for c in conv {
        for i in 0..c.toe_change.len() {
            md.push_str(&format!(
                "| {} | h0/{} → h0/{} | {} | {} | {}, {} | {} | {} | {} |\n",
                c.aspect,
                c.resolutions[i],
                c.resolutions[i + 1],
                pct(c.toe_change.get(i)),
                pct(c.farthest_change.get(i)),
                pct(c.fixed_toe_change[0].get(i)),
                pct(c.fixed_toe_change[1].get(i)),
                pct(c.height_change.get(i)),
                c.toe_order
                    .get(i.wrapping_sub(1))
                    .map_or("–".into(), |p| format!("{p:.2}")),
                c.height_order
                    .get(i.wrapping_sub(1))
                    .map_or("–".into(), |p| format!("{p:.2}")),
            ));
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bench_suite_gets_the_command_line_defaults_at_its_resolutions() {
        let o = Options::at_resolutions(vec![20, 40]).unwrap();
        assert_eq!(o.resolutions, vec![20, 40]);
        assert_eq!(o.aspects, vec![1.0, 2.0]);
        assert_eq!(o.friction_iterations, 20);
        assert_eq!(o.name, "column");
        assert!(!o.reuse);
    }

    #[test]
    fn the_thickness_of_a_unit_square_mesh_is_one_inside_and_the_toe_is_its_edge() {
        let pos = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 0.0]];
        // The square in two triangles, and a thin sliver out to x = 2.
        let tris = [[0, 1, 2], [0, 2, 3], [1, 4, 2]];
        assert!((thickness(&pos, &tris[..2], 0.3) - 1.0).abs() < 1e-12);
        assert!((thickness(&pos, &tris, 1.5) - 0.5).abs() < 1e-12);
        // At least 0.6 thick out to x = 1.4 (the sliver thins linearly from 1 to 0).
        assert!((toe(&pos, &tris, 0.6, 2.0) - 1.4).abs() <= 0.6 / 8.0);
    }

    #[test]
    fn the_observed_order_of_a_first_order_sequence_is_one() {
        let f: Vec<f64> = [1.0, 0.5, 0.25].iter().map(|h| 3.0 + 2.0 * h).collect();
        assert!((orders(&f)[0] - 1.0).abs() < 1e-12);
        let c = changes(&[2.0, 2.2]);
        assert!((c[0] - 0.1).abs() < 1e-12);
    }
}
