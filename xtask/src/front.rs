//! The transport-limited cliff of the paper's section 6 in the bench suite: a weathering
//! front, the debris staying at the toe, for three speed-up ratios κ.
//!
//! The cases are the fine fixtures of the continuous clock,
//! `nonuniform-weathering-paper-times-k{0.50,1.00,1.58}e10` (16 s simulated, about an hour
//! each), or with `--quick` the coarse fixture
//! `nonuniform-weathering-paper-times-coarse-k1.00e10` at the same three κ and 4 s
//! simulated. They run one after another, once each, into `front/<case>/` (no frames).
//! The fine κ = 1.0 × 10¹⁰ case, whose wall time is held against the goal, runs
//! `--front-cost-runs N` times in all (default 1): the repeats come after every case, one
//! at a time, into `front/<case>-run<k>/`; its cost is the median of the runs' wall times, and each repeat
//! must give the first run's numbers bit for bit (every column of `series.csv` but the wall
//! time), which the report checks.
//!
//! The report shows each run's crest retreat, landslides, final deposit, mass and area
//! balance and cost, and compares (without asserting) the results with the paper's:
//! κ = 0.5 and 1.0 × 10¹⁰ give the same CR/H against WF/H for WF/H < 0.4 (fig. 11), the final
//! scree lies at about 30° with the free face parallel to the original and the undisturbed
//! core close to the Fisher-Lehmann one (figs. 12-14), nothing is lost, and the fine
//! κ = 1.0 × 10¹⁰ run costs at most an hour (the paper's took about 62.6 h).

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use talus_scenarios::deposit::DepositSummary;
use talus_scenarios::output::{LinePlot, PALETTE, Series, Style, read_csv, write_figure};
use talus_scenarios::run::{BalanceSummary, CostSummary, RunError, SnapshotSummary, Summary, run};
use talus_scenarios::scene::{Scene, WeatheringSpec};

/// The three speed-up ratios κ of the paper's fig. 11.
const KAPPAS: [f64; 3] = [0.5e10, 1.0e10, 1.58e10];

/// The fine fixtures, one per κ of [`KAPPAS`].
const FINE_FIXTURES: [&str; 3] = [
    "nonuniform-weathering-paper-times-k0.50e10",
    "nonuniform-weathering-paper-times-k1.00e10",
    "nonuniform-weathering-paper-times-k1.58e10",
];

/// The coarse fixture the `--quick` cases start from.
const COARSE_FIXTURE: &str = "nonuniform-weathering-paper-times-coarse-k1.00e10";

/// The simulated time of the `--quick` cases (s).
const QUICK_DURATION: f64 = 4.0;

/// The fig. 11 comparison covers WF/H below this.
const WF_LIMIT: f64 = 0.4;

/// The spacing of the common WF/H grid of the comparison.
const WF_STEP: f64 = 0.005;

/// The bar of the κ = 0.5 against 1.0 × 10¹⁰ comparison: max |Δ(CR/H)|.
const CREST_BAR: f64 = 0.05;

/// The expected scree angle and its tolerance (degrees).
const SCREE_ANGLE: [f64; 2] = [30.0, 4.0];

/// The original face's angle and the tolerance of the final one (degrees).
const FACE_ANGLE: [f64; 2] = [90.0, 10.0];

/// The bar of the core's mean distance to the Fisher-Lehmann core, over H.
const CORE_BAR: f64 = 0.1;

/// The bar of the final penetration, over the mean spacing.
const PENETRATION_BAR: f64 = 0.01;

/// The bar of |area drift|.
const AREA_BAR: f64 = 0.03;

/// The bar of the relative mass change ("exactly conserved", up to rounding).
const MASS_BAR: f64 = 1e-12;

/// The cost goal of the fine κ = 1.0 × 10¹⁰ run (s).
const COST_GOAL: f64 = 3600.0;

/// The paper's wall time of one simulation (h).
const PAPER_HOURS: f64 = 62.6;

/// What part of the front benchmark to run.
#[derive(Debug, Clone, Copy)]
pub struct FrontOptions {
    /// The coarse mesh at 4 s simulated instead of the fine fixtures.
    pub quick: bool,
    /// The coarse mesh at the three κ for the fixtures' full duration (16 s) instead of the
    /// fine fixtures (`--front-coarse`; about an hour each on two busy cores).
    pub coarse: bool,
    /// Read a case's earlier run from its folder when it holds the `case.json` the bench
    /// wrote after a completed run, instead of running it again (`--front-reuse`).
    pub reuse: bool,
    /// How many cases run at the same time (`--front-jobs N`, default 1). One step's solve
    /// uses one core, so two jobs on two cores finish the three runs in about two thirds of
    /// the time; each run's wall time is then measured with the other core busy.
    pub jobs: usize,
    /// How many times the fine κ = 1.0 × 10¹⁰ case runs for its cost
    /// (`--front-cost-runs N`, default 1); the repeats run alone, after the cases.
    pub cost_runs: usize,
}

/// One case to run.
pub struct FrontSpec {
    /// The case's identifier (also its folder under `front/`).
    pub id: String,
    /// `fine` or `coarse`.
    pub mesh: String,
    /// The fixture it starts from.
    pub fixture: String,
    /// The scene to run.
    pub scene: Scene,
}

/// One measured case.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrontCase {
    /// The case's identifier (its folder under `front/`).
    pub id: String,
    /// `fine` or `coarse`.
    pub mesh: String,
    /// The fixture it starts from.
    pub fixture: String,
    /// The speed-up ratio κ.
    pub time_scale: f64,
    /// Particle spacing h (m).
    pub spacing: f64,
    /// The scene's duration (s).
    pub duration: f64,
    /// Particles.
    pub particles: usize,
    /// Triangles of the final mesh.
    pub triangles: usize,
    /// `completed` or `stopped`.
    pub status: String,
    /// Why the run stopped, if it did.
    pub stop_reason: Option<String>,
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// The cliff height H (m).
    pub height: f64,
    /// WF / H at the end.
    pub final_wf_over_h: f64,
    /// CR / H at the end (absent without a crest).
    pub final_crest_retreat_ratio: Option<f64>,
    /// The real time reached (years).
    pub final_real_time_years: f64,
    /// Landslides (dynamic phases).
    pub landslides: usize,
    /// Simulated time in weathering phases (s).
    pub weathering_time: f64,
    /// Simulated time in dynamic phases (s).
    pub dynamic_time: f64,
    /// The largest particle speed at the end (m/s; absent in a summary that predates it).
    pub final_max_speed: Option<f64>,
    /// Whether the deposit was at rest at the end (every particle of the body slower than
    /// the motion thresholds' stop speed); a scree measured on a deposit that still flows is
    /// a snapshot, not an angle of repose.
    pub final_at_rest: Option<bool>,
    /// The final deposit, absent if it could not be analysed.
    pub deposit: Option<DepositSummary>,
    /// Why the deposit could not be analysed.
    pub deposit_error: Option<String>,
    /// The state at the paper's frame times (empty for runs written before they were
    /// recorded).
    pub snapshots: Vec<SnapshotSummary>,
    /// Mass and area.
    pub balance: BalanceSummary,
    /// The cost.
    pub cost: CostSummary,
    /// [WF/H, CR/H] per step with a crest, from `series.csv`.
    #[serde(skip)]
    pub curve: Vec<[f64; 2]>,
}

/// Two runs' CR/H against WF/H on a common WF/H grid.
#[derive(Debug, Clone, Serialize)]
pub struct CurveComparison {
    /// The two cases.
    pub cases: [String; 2],
    /// Their κ.
    pub time_scales: [f64; 2],
    /// The WF/H range compared, [0, min(0.4, the smaller final WF/H)].
    pub wf_range: [f64; 2],
    /// Whether the range reached WF/H = 0.4.
    pub full_range: bool,
    /// Grid points compared.
    pub points: usize,
    /// The grid spacing.
    pub step: f64,
    /// max |CR/H difference| over the grid.
    pub max_difference: f64,
    /// The WF/H where it is largest.
    pub at_wf_over_h: f64,
    /// The bar.
    pub bar: f64,
    /// `max_difference` < `bar`.
    pub pass: bool,
}

/// The deposit and balance checks of one case (absent value: MISS).
#[derive(Debug, Clone, Serialize)]
pub struct FrontChecks {
    /// The case.
    pub case: String,
    /// |scree − 30°| ≤ 4°.
    pub scree_angle: bool,
    /// |face − 90°| ≤ 10°.
    pub face_angle: bool,
    /// core distance mean < 0.1 H.
    pub core_distance: bool,
    /// The particle count unchanged.
    pub particles: bool,
    /// |Δm| / m ≤ 1e-12.
    pub mass: bool,
    /// final penetration < 1% of the mean spacing.
    pub penetration: bool,
    /// |area drift| < 3%.
    pub area_drift: bool,
}

/// The cost of the fine κ = 1.0 × 10¹⁰ run against the goal.
#[derive(Debug, Clone, Serialize)]
pub struct CostCheck {
    /// The case.
    pub case: String,
    /// The median of `wall_times` (s).
    pub wall_time: f64,
    /// The wall time of each run (s), the first run first.
    pub wall_times: Vec<f64>,
    /// The goal (s).
    pub goal: f64,
    /// Where a repeat's `series.csv` first differs from the first run's (the wall time
    /// aside), one entry per repeat that differs; empty when every repeat gave the same
    /// numbers bit for bit.
    pub differences: Vec<String>,
    /// Every run completed and `wall_time` ≤ `goal`.
    pub pass: bool,
}

impl CostCheck {
    /// The check of `case` from its runs: each run's wall time and whether it completed,
    /// and the repeats' differences from the first run.
    fn new(case: &str, runs: &[(f64, bool)], differences: Vec<String>) -> Self {
        let wall_times: Vec<f64> = runs.iter().map(|r| r.0).collect();
        let wall_time = crate::bench::median(&wall_times);
        let completed = !runs.is_empty() && runs.iter().all(|r| r.1);
        Self {
            case: case.to_owned(),
            wall_time,
            wall_times,
            goal: COST_GOAL,
            differences,
            pass: completed && wall_time <= COST_GOAL,
        }
    }
}

/// Where the series `b` first differs from `a` in any column but those named in `skip`:
/// `None` when they hold the same columns, rows and values bit for bit (NaN equal to NaN).
fn series_difference(
    a: &talus_scenarios::output::SeriesTable,
    b: &talus_scenarios::output::SeriesTable,
    skip: &[&str],
) -> Option<String> {
    if a.names != b.names {
        return Some("the columns differ".into());
    }
    if a.rows() != b.rows() {
        return Some(format!("{} rows against {}", b.rows(), a.rows()));
    }
    let t = a.column("t");
    for row in 0..a.rows() {
        for (j, name) in a.names.iter().enumerate() {
            if skip.contains(&name.as_str()) {
                continue;
            }
            let (x, y) = (a.columns[j][row], b.columns[j][row]);
            if x.to_bits() != y.to_bits() && !(x.is_nan() && y.is_nan()) {
                let at = t.map_or(String::new(), |t| format!(" (t = {} s)", t[row]));
                return Some(format!("row {row}{at}, column `{name}`: {y} against {x}"));
            }
        }
    }
    None
}

/// Everything the front part of the suite measured.
#[derive(Debug, Clone, Serialize)]
pub struct FrontResults {
    /// Whether this was a `--quick` run (coarse mesh, 4 s).
    pub quick: bool,
    /// The cases, in order.
    pub cases: Vec<FrontCase>,
    /// κ = 0.5 against 1.0 × 10¹⁰, absent unless both ran far enough to compare.
    pub crest_agreement: Option<CurveComparison>,
    /// Why the comparison is absent.
    pub crest_agreement_missing: Option<String>,
    /// The deposit and balance checks, per case.
    pub checks: Vec<FrontChecks>,
    /// The cost goal, absent unless the fine κ = 1.0 × 10¹⁰ case ran.
    pub cost: Option<CostCheck>,
    /// The paper's wall time of one simulation (h).
    pub paper_wall_time_hours: f64,
}

/// The label of κ: `0.50e10`.
fn kappa_label(k: f64) -> String {
    format!("{:.2}e10", k / 1e10)
}

/// The cases: the three fine fixtures, or (`quick`) the coarse fixture at the three κ and
/// 4 s simulated.
pub fn cases(root: &Path, quick: bool, coarse: bool) -> Result<Vec<FrontSpec>> {
    let load = |name: &str| crate::bench::load(root, name);
    let mut specs = Vec::new();
    if quick || coarse {
        let base = load(COARSE_FIXTURE)?;
        for k in KAPPAS {
            let mut scene = with_time_scale(&base, k)?;
            if quick {
                scene.time.duration = QUICK_DURATION;
            }
            specs.push(FrontSpec {
                id: format!("coarse-k{}", kappa_label(k)),
                mesh: "coarse".into(),
                fixture: COARSE_FIXTURE.into(),
                scene,
            });
        }
    } else {
        for name in FINE_FIXTURES {
            let scene = load(name)?;
            let k = time_scale(&scene)?;
            specs.push(FrontSpec {
                id: format!("fine-k{}", kappa_label(k)),
                mesh: "fine".into(),
                fixture: name.into(),
                scene,
            });
        }
    }
    Ok(specs)
}

/// The scene's κ.
fn time_scale(scene: &Scene) -> Result<f64> {
    match &scene.weathering {
        Some(WeatheringSpec::Front { time_scale, .. }) => Ok(time_scale.unwrap_or(1.0)),
        _ => bail!("{}: not a front-weathering scene", scene.info.name),
    }
}

/// `base` with κ set to `k`.
fn with_time_scale(base: &Scene, k: f64) -> Result<Scene> {
    let mut scene = base.clone();
    match scene.weathering.as_mut() {
        Some(WeatheringSpec::Front { time_scale, .. }) => *time_scale = Some(k),
        _ => bail!("{}: not a front-weathering scene", base.info.name),
    }
    scene.info.name = format!("{}-k{}", base.info.name, kappa_label(k));
    Ok(scene)
}

/// Runs the section's cases (see [`cases`]) into `out/front/`.
pub fn run_front(root: &Path, out: &Path, options: &FrontOptions) -> Result<FrontResults> {
    let specs = cases(root, options.quick, options.coarse)?;
    let jobs = options.jobs.clamp(1, specs.len().max(1));
    if jobs == 1 {
        eprintln!(
            "weathering front (section 6): {} case(s), one after another, once each",
            specs.len()
        );
    } else {
        eprintln!(
            "weathering front (section 6): {} case(s), {jobs} at a time, once each",
            specs.len()
        );
    }
    run_cases(
        out,
        &specs,
        options.quick,
        options.reuse,
        jobs,
        options.cost_runs.max(1),
    )
}

/// Runs `specs` into `out/front/<id>/`, `jobs` of them at a time, and compares them; the
/// fine κ = 1.0 × 10¹⁰ case runs `cost_runs` times in all, its repeats alone after the cases.
pub fn run_cases(
    out: &Path,
    specs: &[FrontSpec],
    quick: bool,
    reuse: bool,
    jobs: usize,
    cost_runs: usize,
) -> Result<FrontResults> {
    let cases = measure_all(out, specs, reuse, jobs)?;
    let find = |k: f64| {
        cases
            .iter()
            .find(|c| (c.time_scale - k).abs() <= 1e-9 * k && !c.curve.is_empty())
    };
    let (crest_agreement, crest_agreement_missing) = match (find(KAPPAS[0]), find(KAPPAS[1])) {
        (Some(a), Some(b)) => match compare_curves(&a.curve, &b.curve, WF_STEP, WF_LIMIT) {
            Some((max, at, limit, points)) => (
                Some(CurveComparison {
                    cases: [a.id.clone(), b.id.clone()],
                    time_scales: [a.time_scale, b.time_scale],
                    wf_range: [0.0, limit],
                    full_range: limit >= WF_LIMIT - 1e-12,
                    points,
                    step: WF_STEP,
                    max_difference: max,
                    at_wf_over_h: at,
                    bar: CREST_BAR,
                    pass: max < CREST_BAR,
                }),
                None,
            ),
            None => (
                None,
                Some("the two curves have no common WF/H range".into()),
            ),
        },
        _ => (
            None,
            Some(format!(
                "the κ = {} and {} runs did not both give a crest retreat curve",
                kappa_label(KAPPAS[0]),
                kappa_label(KAPPAS[1])
            )),
        ),
    };
    let checks = cases.iter().map(checks).collect();
    let cost = match cases
        .iter()
        .position(|c| c.mesh == "fine" && (c.time_scale - KAPPAS[1]).abs() <= 1e-9 * KAPPAS[1])
    {
        Some(i) => Some(measure_cost(out, &specs[i], &cases[i], reuse, cost_runs)?),
        None => None,
    };
    if let Some(a) = &crest_agreement {
        eprintln!(
            "  κ {} vs {}: max |ΔCR/H| = {:.3} at WF/H = {:.3} over WF/H in [0, {:.3}] {}",
            kappa_label(a.time_scales[0]),
            kappa_label(a.time_scales[1]),
            a.max_difference,
            a.at_wf_over_h,
            a.wf_range[1],
            pass(a.pass)
        );
    }
    Ok(FrontResults {
        quick,
        cases,
        crest_agreement,
        crest_agreement_missing,
        checks,
        cost,
        paper_wall_time_hours: PAPER_HOURS,
    })
}

/// The cost check of the case `first` (the run of `spec`): `runs − 1` more runs of it, one
/// at a time into `front/<id>-run<k>/` (or, with `reuse`, their completed earlier runs),
/// the median of all the wall times, and each repeat's series compared with the first's.
fn measure_cost(
    out: &Path,
    spec: &FrontSpec,
    first: &FrontCase,
    reuse: bool,
    runs: usize,
) -> Result<CostCheck> {
    let series = |id: &str| {
        let path = out.join("front").join(id).join("series.csv");
        read_csv(&path).with_context(|| format!("reading {}", path.display()))
    };
    let mut walls = vec![(first.cost.wall_time, first.status == "completed")];
    let mut differences = Vec::new();
    if runs > 1 {
        eprintln!(
            "  {}: {} more run(s) for its cost, one at a time",
            first.id,
            runs - 1
        );
        let reference = series(&first.id)?;
        for k in 2..=runs {
            let repeat = FrontSpec {
                id: format!("{}-run{k}", spec.id),
                mesh: spec.mesh.clone(),
                fixture: spec.fixture.clone(),
                scene: spec.scene.clone(),
            };
            let case = measure(out, &repeat, reuse)?;
            walls.push((case.cost.wall_time, case.status == "completed"));
            if let Some(d) = series_difference(&reference, &series(&repeat.id)?, &["wall_time"]) {
                eprintln!("  {}: differs from {}: {d}", repeat.id, first.id);
                differences.push(format!("{}: {d}", repeat.id));
            }
        }
    }
    let check = CostCheck::new(&first.id, &walls, differences);
    eprintln!(
        "  {}: cost {:.1} s (median of {} run(s)) against {:.0} s {}",
        check.case,
        check.wall_time,
        walls.len(),
        check.goal,
        pass(check.pass)
    );
    Ok(check)
}

/// Measures every case of `specs`, `jobs` at a time; the cases come back in the order of
/// `specs`, so the report does not depend on which finished first. Each run is
/// deterministic on its own.
fn measure_all(
    out: &Path,
    specs: &[FrontSpec],
    reuse: bool,
    jobs: usize,
) -> Result<Vec<FrontCase>> {
    in_parallel(specs.len(), jobs, |i| measure(out, &specs[i], reuse))
        .into_iter()
        .collect()
}

/// `f(0), …, f(n − 1)` on a pool of `jobs` threads (on the calling thread when `jobs` ≤ 1),
/// in the order of the indices.
fn in_parallel<T: Send>(n: usize, jobs: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    use rayon::prelude::*;
    if jobs <= 1 {
        return (0..n).map(f).collect();
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .expect("a thread pool")
        .install(|| (0..n).into_par_iter().map(&f).collect())
}

/// Runs one case once and measures it from the run's typed summary and its series; with
/// `reuse`, a completed earlier run's `case.json` (which the bench writes after each run) is
/// read instead.
fn measure(out: &Path, spec: &FrontSpec, reuse: bool) -> Result<FrontCase> {
    let id = &spec.id;
    let dir = out.join("front").join(id);
    let record = dir.join("case.json");
    if reuse {
        let earlier = std::fs::read_to_string(&record)
            .ok()
            .and_then(|t| serde_json::from_str::<FrontCase>(&t).ok())
            .filter(|c| c.status == "completed");
        if let Some(mut case) = earlier {
            eprintln!("  {id}: reading the earlier run in {}", dir.display());
            case.curve = curve_of(&dir, id)?;
            print_case(&case);
            return Ok(case);
        }
    }
    let scene = &spec.scene;
    let k = time_scale(scene)?;
    eprintln!(
        "  {id}: κ = {}, h = {} m, {} s simulated…",
        kappa_label(k),
        scene.bodies[0].spacing,
        scene.time.duration
    );
    let summary = match run(scene, &crate::bench::case_options(&dir, true)) {
        Ok(s) => s,
        Err(RunError::Stopped {
            time,
            source,
            summary: Some(s),
        }) => {
            eprintln!("  {id}: STOPPED at t = {time} s: {source}");
            *s
        }
        Err(e) => return Err(e).with_context(|| format!("running case {id}")),
    };
    let case = case_of(spec, &summary, curve_of(&dir, id)?)?;
    let text = serde_json::to_string_pretty(&case)? + "\n";
    std::fs::write(&record, text).with_context(|| format!("writing {}", record.display()))?;
    print_case(&case);
    Ok(case)
}

/// [WF/H, CR/H] of case `id`'s `series.csv` in `dir`.
fn curve_of(dir: &Path, id: &str) -> Result<Vec<[f64; 2]>> {
    let table = read_csv(dir.join("series.csv"))
        .with_context(|| format!("reading case {id}'s series.csv"))?;
    Ok(crest_curve(
        table.column("wf_over_h").context("series has wf_over_h")?,
        table
            .column("crest_retreat_ratio")
            .context("series has crest_retreat_ratio")?,
    ))
}

/// The case of `spec` from its run's summary `s` and its crest curve.
fn case_of(spec: &FrontSpec, s: &Summary, curve: Vec<[f64; 2]>) -> Result<FrontCase> {
    let id = &spec.id;
    let f =
        (s.front.as_ref()).with_context(|| format!("case {id}: the summary has no front part"))?;
    let scene = &spec.scene;
    Ok(FrontCase {
        id: id.clone(),
        mesh: spec.mesh.clone(),
        fixture: spec.fixture.clone(),
        time_scale: f.time_scale,
        spacing: scene.bodies[0].spacing,
        duration: scene.time.duration,
        particles: s.particles,
        triangles: s.triangles,
        status: s.status.clone(),
        stop_reason: s.failure.clone(),
        simulated_time: s.simulated_time,
        height: f.height,
        final_wf_over_h: f.final_wf_over_h,
        final_crest_retreat_ratio: f.final_crest_retreat_ratio,
        final_real_time_years: f.final_real_time_years,
        landslides: f.landslides.len(),
        weathering_time: f.weathering_time,
        dynamic_time: f.dynamic_time,
        final_max_speed: Some(f.final_max_speed),
        final_at_rest: Some(f.final_at_rest),
        deposit: f.deposit.clone(),
        deposit_error: f.deposit_error.clone(),
        snapshots: f.snapshots.clone(),
        balance: f.balance.clone(),
        cost: f.cost.clone(),
        curve,
    })
}

/// One line on the terminal for a measured case.
fn print_case(case: &FrontCase) {
    eprintln!(
        "  {}: {} at t = {:.2} s, WF/H = {:.3}, CR/H = {}, {} landslide(s), scree {}°{}, {:.1} s",
        case.id,
        case.status,
        case.simulated_time,
        case.final_wf_over_h,
        opt(case.final_crest_retreat_ratio, 3),
        case.landslides,
        opt(case.deposit.as_ref().map(|d| d.scree_angle_deg), 1),
        match (case.final_at_rest, case.final_max_speed) {
            (Some(false), Some(v)) => format!(" (still moving at {v:.2} m/s)"),
            _ => String::new(),
        },
        case.cost.wall_time
    );
}

/// The [WF/H, CR/H] pairs of the rows where both are finite, in order.
pub(crate) fn crest_curve(wf: &[f64], cr: &[f64]) -> Vec<[f64; 2]> {
    wf.iter()
        .zip(cr)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(&a, &b)| [a, b])
        .collect()
}

/// The last CR/H of `curve` recorded at or before WF/H = `wf` (CR/H is a step function of
/// WF/H: it jumps at a landslide, during which WF/H stands still).
fn crest_at(curve: &[[f64; 2]], wf: f64) -> Option<f64> {
    let tol = 1e-12;
    curve.iter().rev().find(|p| p[0] <= wf + tol).map(|p| p[1])
}

/// Compares two CR/H(WF/H) curves on the grid 0, `step`, 2 `step`, … up to
/// min(`limit`, the smaller of the two curves' largest WF/H): (max |ΔCR/H|, the WF/H where it
/// is largest, the range's end, the grid points), absent if a curve is empty.
pub(crate) fn compare_curves(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    step: f64,
    limit: f64,
) -> Option<(f64, f64, f64, usize)> {
    let end = |c: &[[f64; 2]]| c.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    let top = limit.min(end(a)).min(end(b));
    if !top.is_finite() || top < 0.0 {
        return None;
    }
    let n = (top / step + 1e-9).floor() as usize;
    let (mut max, mut at) = (0.0f64, 0.0);
    let mut points = 0;
    for i in 0..=n {
        let wf = i as f64 * step;
        if let (Some(x), Some(y)) = (crest_at(a, wf), crest_at(b, wf)) {
            points += 1;
            let d = (x - y).abs();
            if d > max {
                (max, at) = (d, wf);
            }
        }
    }
    (points > 0).then_some((max, at, top, points))
}

/// The deposit and balance checks of one case.
fn checks(c: &FrontCase) -> FrontChecks {
    let d = c.deposit.as_ref();
    let within =
        |x: Option<f64>, [centre, tol]: [f64; 2]| x.is_some_and(|x| (x - centre).abs() <= tol);
    FrontChecks {
        case: c.id.clone(),
        scree_angle: within(d.map(|d| d.scree_angle_deg), SCREE_ANGLE),
        face_angle: within(d.and_then(|d| d.face_angle_deg), FACE_ANGLE),
        core_distance: d
            .and_then(|d| d.core_distance_mean_over_h)
            .is_some_and(|x| x < CORE_BAR),
        particles: c.balance.particles[0] == c.balance.particles[1],
        mass: c.balance.mass_change().abs() <= MASS_BAR,
        penetration: c.balance.final_penetration_ratio() < PENETRATION_BAR,
        area_drift: c.balance.area_drift.abs() < AREA_BAR,
    }
}

fn pass(ok: bool) -> &'static str {
    if ok { "PASS" } else { "MISS" }
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.filter(|v| v.is_finite())
        .map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn num(x: f64, digits: usize) -> String {
    opt(Some(x), digits)
}

fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:+.2}%", 100.0 * x)
    } else {
        "-".into()
    }
}

/// The report's section on the weathering front.
pub fn report_section(r: &FrontResults) -> String {
    let mut md = String::new();
    runs_table(&mut md, r);
    deposit_tables(&mut md, r);
    balance_and_cost(&mut md, r);
    paper_checks(&mut md, r);
    md.push_str(
        "\nPlot: `front-crest-retreat.svg` (fig. 11: CR/H against WF/H for each κ); per case \
         `front/<case>/crest_retreat.svg`, `deposit.svg` (fig. 14) and the profile and damage \
         snapshots (figs. 12-13).\n",
    );
    md
}

/// The section's opening and the table of the runs.
fn runs_table(md: &mut String, r: &FrontResults) {
    md.push_str("\n## Weathering front, transport-limited (paper section 6)\n\n");
    md.push_str(
        "The 40 m cliff of section 5 (ψ = 0) weathers from its face and top: a front moves in \
         at v_front = 0.01 m/yr with a damaged zone W_D = 2 m (eqs. 21-22), sped up κ times \
         while the cliff is quasi-static and at κ = 1 during a landslide (eq. 23); the debris \
         stays and piles up at the toe. Each case ran once, one after another, from its \
         fixture; outputs in `front/<case>/` (no frames).\n\n",
    );
    if r.quick {
        md.push_str(&format!(
            "`--quick`: the coarse fixture `{COARSE_FIXTURE}` with κ set in memory and \
             {QUICK_DURATION} s simulated instead of 16 s, so WF/H stays small and the \
             deposit is early; the acceptance bars are meant for the fine 16 s runs.\n\n"
        ));
    }
    md.push_str("| case | mesh | h (m) | κ | duration (s) | particles | triangles | status | simulated (s) | WF/H | CR/H | landslides | weathering (s) | dynamic (s) | real time (yr) |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(15)));
    for c in &r.cases {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {:.2} | {:.2} | {:.0} |\n",
            c.id,
            c.mesh,
            c.spacing,
            kappa_label(c.time_scale),
            c.duration,
            c.particles,
            c.triangles,
            c.status,
            c.simulated_time,
            num(c.final_wf_over_h, 4),
            opt(c.final_crest_retreat_ratio, 4),
            c.landslides,
            c.weathering_time,
            c.dynamic_time,
            c.final_real_time_years,
        ));
    }
    for c in r.cases.iter().filter(|c| c.status != "completed") {
        md.push_str(&format!(
            "\n**{} stopped** at t = {:.2} s: {}. Its numbers are those of the last good state.\n",
            c.id,
            c.simulated_time,
            c.stop_reason.as_deref().unwrap_or("?")
        ));
    }
}

/// The final deposit and, where there are snapshots, the deposit at each frame time.
fn deposit_tables(md: &mut String, r: &FrontResults) {
    md.push_str("\n### Final deposit (figs. 12-14)\n\n");
    md.push_str("At rest: every particle of the body slower than the stop speed of the motion thresholds at the end; a scree that still flows is a snapshot of the flow, not its angle of repose.\n\n");
    md.push_str("Rock face: the face of the undisturbed zone in the upper half of the cliff, exposed or under debris sliding over it (the free face is only the exposed part).\n\n");
    md.push_str("| case | at rest (max speed, m/s) | scree (°) | free face (°) | rock face (°) | bulking k | core distance mean / H | debris particles |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(8)));
    for c in &r.cases {
        let d = c.deposit.as_ref();
        let rest = match c.final_at_rest {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        md.push_str(&format!(
            "| {} | {} ({}) | {} | {} | {} | {} | {} | {} |\n",
            c.id,
            rest,
            opt(c.final_max_speed, 2),
            opt(d.map(|d| d.scree_angle_deg), 1),
            opt(d.and_then(|d| d.face_angle_deg), 1),
            opt(d.and_then(|d| d.rock_face_angle_deg), 1),
            opt(d.map(|d| d.bulking), 3),
            opt(d.and_then(|d| d.core_distance_mean_over_h), 4),
            d.map(|d| d.debris_particles)
                .map_or("-".into(), |n| n.to_string()),
        ));
    }
    for c in &r.cases {
        if let Some(e) = &c.deposit_error {
            md.push_str(&format!("\n{}: the deposit was not analysed: {e}.\n", c.id));
        }
    }

    if r.cases.iter().any(|c| !c.snapshots.is_empty()) {
        md.push_str("\n### The frames (figs. 12-13)\n\n");
        md.push_str("The deposit measured as the final one is, at each of the paper's frame times: the face can be judged before the scree has buried it.\n\n");
        md.push_str("| case | t (s) | phase (body max speed, m/s) | WF/H | CR/H | scree (°) | free face (°) | rock face (°) | core distance mean / H | debris particles |\n");
        md.push_str(&format!("|{}\n", " --- |".repeat(10)));
        for c in &r.cases {
            for x in &c.snapshots {
                let d = x.deposit.as_ref();
                md.push_str(&format!(
                    "| {} | {:.1} | {} ({}) | {} | {} | {} | {} | {} | {} | {} |\n",
                    c.id,
                    x.time,
                    if x.dynamic { "landslide" } else { "weathering" },
                    num(x.body_max_speed, 2),
                    num(x.wf_over_h, 3),
                    opt(x.crest_retreat_ratio, 3),
                    opt(d.map(|d| d.scree_angle_deg), 1),
                    opt(d.and_then(|d| d.face_angle_deg), 1),
                    opt(d.and_then(|d| d.rock_face_angle_deg), 1),
                    opt(d.and_then(|d| d.core_distance_mean_over_h), 4),
                    d.map(|d| d.debris_particles)
                        .map_or("-".into(), |n| n.to_string()),
                ));
            }
        }
    }
}

/// The mass and area balance and the cost of each case.
fn balance_and_cost(md: &mut String, r: &FrontResults) {
    md.push_str("\n### Balance\n\n");
    md.push_str("Penetration: the deepest any particle lies behind a rigid boundary, over the mean particle spacing h.\n\n");
    md.push_str("| case | particles start → end | mass start → end (kg/m) | Δm/m | area drift | max area drift | final penetration / h | max penetration / h |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(8)));
    for c in &r.cases {
        let b = &c.balance;
        md.push_str(&format!(
            "| {} | {} → {} | {:.6e} → {:.6e} | {:.1e} | {} | {} | {} | {} |\n",
            c.id,
            b.particles[0],
            b.particles[1],
            b.mass[0],
            b.mass[1],
            b.mass_change(),
            percent(b.area_drift),
            percent(b.max_area_drift.abs()).trim_start_matches('+'),
            percent(b.final_penetration_ratio()).trim_start_matches('+'),
            percent(b.max_penetration_ratio()).trim_start_matches('+'),
        ));
    }

    md.push_str("\n### Cost\n\n");
    md.push_str(&format!(
        "Wall times in s; the paper's one simulation took about {PAPER_HOURS} h.\n\n"
    ));
    md.push_str("| case | wall | wall (h) | assembly | solve | remesh | output | other | steps | solves | iterations | remeshes |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(12)));
    for c in &r.cases {
        let k = &c.cost;
        md.push_str(&format!(
            "| {} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} |\n",
            c.id,
            k.wall_time,
            k.wall_time / 3600.0,
            k.assembly_time,
            k.solve_time,
            k.remesh_time,
            k.output_time,
            k.other_time,
            k.steps,
            k.solves,
            k.solver_iterations,
            k.remeshes,
        ));
    }
}

/// The checks against the paper: the crest curves, the deposit and balance, the cost.
fn paper_checks(md: &mut String, r: &FrontResults) {
    md.push_str("\n### Against the paper (each a bar of the exit status, but in `--quick`)\n\n");
    md.push_str(&format!(
        "1. κ = {} against {} (fig. 11): max |ΔCR/H| over WF/H < {WF_LIMIT}, both curves taken \
         on a grid every {WF_STEP} of WF/H (each at its last CR/H at or before the grid value). \
         Bar {CREST_BAR}.\n\n",
        kappa_label(KAPPAS[0]),
        kappa_label(KAPPAS[1])
    ));
    match (&r.crest_agreement, &r.crest_agreement_missing) {
        (Some(a), _) => {
            md.push_str(&format!(
                "   {} against {}: max |ΔCR/H| = {:.4} (at WF/H = {:.3}) over WF/H in [0, {:.3}] \
                 ({} grid points): **{}**.",
                a.cases[0],
                a.cases[1],
                a.max_difference,
                a.at_wf_over_h,
                a.wf_range[1],
                a.points,
                pass(a.pass)
            ));
            if !a.full_range {
                md.push_str(&format!(
                    " The runs did not reach WF/H = {WF_LIMIT}: only [0, {:.3}] was compared.",
                    a.wf_range[1]
                ));
            }
            md.push_str("\n\n");
        }
        (None, reason) => md.push_str(&format!(
            "   Not measured: {}: **MISS**.\n\n",
            reason.as_deref().unwrap_or("no curves")
        )),
    }
    md.push_str(&format!(
        "2. The final deposit and the balance: scree {}° ± {}°, free face within {}° of the \
         original {}°, core distance mean < {CORE_BAR} H, particles unchanged, |Δm|/m ≤ \
         {MASS_BAR:.0e}, final penetration < {}% of h, |area drift| < {}%. An absent number \
         is a MISS.\n\n",
        SCREE_ANGLE[0],
        SCREE_ANGLE[1],
        FACE_ANGLE[1],
        FACE_ANGLE[0],
        100.0 * PENETRATION_BAR,
        100.0 * AREA_BAR
    ));
    md.push_str("| case | scree | face | core | particles | mass | penetration | area | all |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(9)));
    for x in &r.checks {
        let all = x.scree_angle
            && x.face_angle
            && x.core_distance
            && x.particles
            && x.mass
            && x.penetration
            && x.area_drift;
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            x.case,
            pass(x.scree_angle),
            pass(x.face_angle),
            pass(x.core_distance),
            pass(x.particles),
            pass(x.mass),
            pass(x.penetration),
            pass(x.area_drift),
            pass(all)
        ));
    }
    md.push_str(&format!(
        "\n3. Cost of the fine κ = {} run against the goal of {:.0} h (the paper: about \
         {PAPER_HOURS} h): ",
        kappa_label(KAPPAS[1]),
        COST_GOAL / 3600.0
    ));
    match &r.cost {
        Some(c) if c.wall_times.len() > 1 => {
            let each: Vec<String> = c.wall_times.iter().map(|t| format!("{t:.0}")).collect();
            md.push_str(&format!(
                "{} took {:.0} s = {:.2} h, the median of {} runs ({} s; the repeats one at a \
                 time, after the other cases): **{}**. ",
                c.case,
                c.wall_time,
                c.wall_time / 3600.0,
                c.wall_times.len(),
                each.join(", "),
                pass(c.pass)
            ));
            if c.differences.is_empty() {
                md.push_str(
                    "Every repeat gave the first run's numbers bit for bit (`series.csv` but \
                     the wall time).\n",
                );
            } else {
                md.push_str(&format!(
                    "**Not deterministic**: {}.\n",
                    c.differences.join("; ")
                ));
            }
        }
        Some(c) => md.push_str(&format!(
            "{} took {:.0} s = {:.2} h, one run: **{}**.\n",
            c.case,
            c.wall_time,
            c.wall_time / 3600.0,
            pass(c.pass)
        )),
        None => md.push_str("not measured (the fine κ = 1.00e10 case did not run).\n"),
    }
}

/// Writes `front-crest-retreat.svg` (and `.png` if `png`): CR/H against WF/H for each case
/// (fig. 11).
pub fn write_plots(out: &Path, r: &FrontResults, png: bool) -> Result<()> {
    let reached = r
        .cases
        .iter()
        .flat_map(|c| c.curve.iter().map(|p| p[0]))
        .fold(0.0f64, f64::max);
    let top = WF_LIMIT.min(reached);
    let mut meshes: Vec<&str> = r.cases.iter().map(|c| c.mesh.as_str()).collect();
    meshes.dedup();
    let mut plot = LinePlot::new(
        format!(
            "Weathering front: crest retreat against the front ({} mesh)",
            meshes.join(", ")
        ),
        "WF / H",
        "CR / H",
    );
    for (i, c) in r.cases.iter().enumerate() {
        let pts: Vec<[f64; 2]> = c
            .curve
            .iter()
            .copied()
            .filter(|p| p[0] <= top + 1e-12)
            .collect();
        if pts.is_empty() {
            continue;
        }
        plot = plot.with_series(
            Series::new(
                format!("κ = {} ({})", kappa_label(c.time_scale), c.id),
                pts,
                Style::Line,
            )
            .with_colour(PALETTE[i % PALETTE.len()]),
        );
    }
    if plot.series.is_empty() {
        return Ok(());
    }
    if top > 0.0 {
        plot.x_range = Some([0.0, top]);
    }
    write_figure(out.join("front-crest-retreat.svg"), &plot, png)?;
    Ok(())
}

/// The bars of the weathering front checked for the exit status ([`crate::bars`]): the
/// κ = 0.5 against 1.0 × 10¹⁰ crest comparison, each case's deposit and balance checks
/// with their measured values, and the cost goal. None in `--quick` (its short coarse runs
/// are not what the bars are meant for).
pub fn bars(r: &FrontResults) -> Vec<crate::bars::Bar> {
    use crate::bars::Bar;
    let mut bars = Vec::new();
    if r.quick {
        return bars;
    }
    match (&r.crest_agreement, &r.crest_agreement_missing) {
        (Some(c), _) => bars.push(Bar::new(
            format!("front κ 0.5 vs 1.0: max |ΔCR/H| < {}", c.bar),
            format!("{:.4}", c.max_difference),
            c.pass,
        )),
        (None, why) => bars.push(Bar::new(
            format!("front κ 0.5 vs 1.0: max |ΔCR/H| < {CREST_BAR}"),
            format!(
                "not measured ({})",
                why.as_deref().unwrap_or("no pair of runs")
            ),
            false,
        )),
    }
    for c in &r.cases {
        let name = |what: &str| format!("front {}: {what}", c.id);
        let d = c.deposit.as_ref();
        let b = &c.balance;
        bars.push(Bar::within(
            &name("scree angle (°)"),
            d.map(|d| d.scree_angle_deg),
            SCREE_ANGLE,
        ));
        bars.push(Bar::within(
            &name("face angle (°)"),
            d.and_then(|d| d.face_angle_deg),
            FACE_ANGLE,
        ));
        bars.push(Bar::below(
            &name("core distance / H"),
            d.and_then(|d| d.core_distance_mean_over_h),
            CORE_BAR,
        ));
        bars.push(Bar::new(
            name("particles at the start and end unchanged"),
            format!("{} → {}", b.particles[0], b.particles[1]),
            b.particles[0] == b.particles[1],
        ));
        bars.push(Bar::at_most(
            &name("|Δm|/m"),
            Some(b.mass_change().abs()),
            MASS_BAR,
        ));
        bars.push(Bar::below(
            &name("final penetration / spacing"),
            Some(b.final_penetration_ratio()),
            PENETRATION_BAR,
        ));
        bars.push(Bar::below(
            &name("|area drift|"),
            Some(b.area_drift.abs()),
            AREA_BAR,
        ));
    }
    if let Some(cost) = &r.cost {
        bars.push(Bar::new(
            format!(
                "front {}: wall time ≤ {:.0} s, every run completed",
                cost.case, cost.goal
            ),
            format!("{:.0} s", cost.wall_time),
            cost.pass,
        ));
    }
    bars
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_case_is_measured_from_its_typed_summary_and_read_back_for_reuse() {
        let root = crate::workspace_root();
        let name = "nonuniform-weathering-coarse-short";
        let path = root.join("fixtures/scenes").join(format!("{name}.toml"));
        let mut scene = Scene::from_file(&path).unwrap();
        scene.time.duration = 0.05;
        let spec = FrontSpec {
            id: "typed".into(),
            mesh: "coarse".into(),
            fixture: name.into(),
            scene,
        };
        let out = std::env::temp_dir().join(format!("talus-front-measure-{}", std::process::id()));
        let case = measure(&out, &spec, false).unwrap();
        assert_eq!(case.status, "completed");
        assert_eq!(case.balance.particles[0], case.balance.particles[1]);
        assert_eq!(case.cost.steps, 6, "the geostatic state and 5 steps");
        assert!(
            (case.simulated_time - 0.05).abs() < 1e-9,
            "{}",
            case.simulated_time
        );
        assert!(!case.curve.is_empty());
        // Reused: the same case, read from its case.json (and its series for the curve).
        let again = measure(&out, &spec, true).unwrap();
        assert_eq!(
            serde_json::to_string(&again).unwrap(),
            serde_json::to_string(&case).unwrap()
        );
        assert_eq!(again.curve, case.curve);
        std::fs::remove_dir_all(&out).ok();
    }

    #[test]
    fn crest_is_read_as_a_step_function() {
        // A landslide at WF/H = 0.01 lifts CR/H from 0 to 0.1 while WF/H stands still.
        let c = [
            [0.0, 0.0],
            [0.01, 0.0],
            [0.01, 0.05],
            [0.01, 0.1],
            [0.02, 0.1],
        ];
        assert_eq!(crest_at(&c, 0.005), Some(0.0));
        assert_eq!(crest_at(&c, 0.01), Some(0.1));
        assert_eq!(crest_at(&c, 0.015), Some(0.1));
        assert_eq!(crest_at(&[[0.01, 0.0]], 0.005), None);
    }

    #[test]
    fn curves_are_compared_up_to_the_shorter_one() {
        let a = [[0.0, 0.0], [0.012, 0.0], [0.012, 0.1], [0.03, 0.1]];
        let b = [[0.0, 0.0], [0.022, 0.0], [0.022, 0.12], [0.5, 0.12]];
        let (max, at, top, points) = compare_curves(&a, &b, 0.005, 0.4).unwrap();
        // Grid 0, 0.005, …, 0.03: a is 0.1 from 0.015 on, b 0.12 from 0.025 on.
        assert_eq!(points, 7);
        assert!((top - 0.03).abs() < 1e-12);
        assert!((max - 0.1).abs() < 1e-12);
        assert!((at - 0.015).abs() < 1e-12);
        let (_, _, top, points) = compare_curves(&b, &b, 0.005, 0.4).unwrap();
        assert!((top - 0.4).abs() < 1e-12);
        assert_eq!(points, 81);
        assert!(compare_curves(&a, &[], 0.005, 0.4).is_none());
    }

    #[test]
    fn parallel_jobs_keep_the_order_of_the_cases() {
        // The later indices finish first.
        let f = |i: usize| {
            std::thread::sleep(std::time::Duration::from_millis(10 * (4 - i as u64)));
            i * i
        };
        let expected = vec![0, 1, 4, 9, 16];
        assert_eq!(in_parallel(5, 1, f), expected);
        assert_eq!(in_parallel(5, 2, f), expected);
        assert_eq!(in_parallel(5, 8, f), expected);
        assert!(in_parallel(0, 2, f).is_empty());
    }

    #[test]
    fn repeats_are_compared_bit_for_bit_but_the_skipped_columns() {
        use talus_scenarios::output::parse_csv;
        let a = parse_csv("t,cr,wall_time\n0,0.5,1.0\n0.01,NaN,2.0\n").unwrap();
        // The same numbers, another wall time: the same run.
        let b = parse_csv("t,cr,wall_time\n0,0.5,1.5\n0.01,NaN,2.5\n").unwrap();
        assert_eq!(series_difference(&a, &b, &["wall_time"]), None);
        assert!(
            series_difference(&a, &b, &[])
                .unwrap()
                .contains("wall_time")
        );
        // One ulp off in the first row.
        let c = parse_csv("t,cr,wall_time\n0,0.5000000000000001,1.0\n0.01,NaN,2.0\n").unwrap();
        let d = series_difference(&a, &c, &["wall_time"]).unwrap();
        assert!(d.contains("row 0") && d.contains("`cr`"), "{d}");
        let e = parse_csv("t,cr,wall_time\n0,0.5,1.0\n").unwrap();
        assert!(
            series_difference(&a, &e, &["wall_time"])
                .unwrap()
                .contains("rows")
        );
        let f = parse_csv("t,crest,wall_time\n0,0.5,1.0\n0.01,NaN,2.0\n").unwrap();
        assert!(
            series_difference(&a, &f, &["wall_time"])
                .unwrap()
                .contains("columns")
        );
    }

    #[test]
    fn the_cost_is_the_median_of_the_runs() {
        let c = CostCheck::new(
            "fine",
            &[(3655.0, true), (3500.0, true), (3700.0, true)],
            vec![],
        );
        assert_eq!(c.wall_time, 3655.0);
        assert_eq!(c.wall_times, vec![3655.0, 3500.0, 3700.0]);
        assert!(!c.pass);
        let c = CostCheck::new(
            "fine",
            &[(3655.0, true), (3500.0, true), (3590.0, true)],
            vec![],
        );
        assert_eq!(c.wall_time, 3590.0);
        assert!(c.pass);
        // A run that stopped fails the check whatever the times.
        let c = CostCheck::new(
            "fine",
            &[(100.0, true), (100.0, false), (100.0, true)],
            vec![],
        );
        assert!(!c.pass);
        let c = CostCheck::new("fine", &[(3000.0, true)], vec![]);
        assert!(c.pass && c.wall_time == 3000.0);
    }

    #[test]
    fn nan_rows_are_skipped() {
        let c = crest_curve(&[0.0, 0.01, 0.02], &[0.0, f64::NAN, 0.2]);
        assert_eq!(c, vec![[0.0, 0.0], [0.02, 0.2]]);
    }
}
