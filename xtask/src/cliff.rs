//! The uniformly weathering cliff of the paper's section 5 in the bench suite: what accuracy
//! costs in time.
//!
//! Three meshes (the fixtures `uniform-weathering-{coarse,fine,very-fine}`) × three searches
//! for each failure's cohesion (stepping with Δc = 500 Pa and 2000 Pa, bisection to within
//! 100 Pa), four failures each, against the limit-analysis sequence. The runs are long, so
//! each case runs once, except the coarse bisection, which follows `--repeat`. The very fine
//! stepping cases (hours) run only with `--cliff-very-fine-stepping`.

use crate::bench::median;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde::Serialize;
use talus_scenarios::limit_analysis::{Profile, SearchOptions, failure_sequence};
use talus_scenarios::output::{LinePlot, PALETTE, Series, Style, read_csv, staircase, write_svg};
use talus_scenarios::run::{RunError, RunOptions, Summary, run};
use talus_scenarios::scene::{Benchmark, Scene, SearchMethod, WeatheringSpec};

/// How many failures each case runs to.
const FAILURES: usize = 4;

/// The bar of the fine against very fine agreement: |Δc|/c.
const COHESION_BAR: f64 = 0.02;

/// The bar of the fine against very fine agreement: |Δ(CR/H)|.
const CREST_BAR: f64 = 0.02;

/// The three meshes, coarse to very fine: (label, fixture).
const MESHES: [(&str, &str); 3] = [
    ("coarse", "uniform-weathering-coarse"),
    ("fine", "uniform-weathering-fine"),
    ("very-fine", "uniform-weathering-very-fine"),
];

/// The three searches: (method, Δc in Pa), cheapest first.
const SEARCHES: [(SearchMethod, f64); 3] = [
    (SearchMethod::Bisection, 100.0),
    (SearchMethod::Stepping, 2000.0),
    (SearchMethod::Stepping, 500.0),
];

/// What part of the cliff benchmark to run.
#[derive(Debug, Clone, Copy)]
pub struct CliffOptions {
    /// Runs of the coarse bisection case (the others run once).
    pub repeat: usize,
    /// Only the coarse mesh, bisection and stepping with 2000 Pa.
    pub quick: bool,
    /// Also the very fine stepping cases.
    pub very_fine_stepping: bool,
}

/// One failure of a cliff case.
#[derive(Debug, Clone, Serialize)]
pub struct CliffFailure {
    /// 1 for the first failure, ...
    pub index: usize,
    /// c / (γH) at failure.
    pub cohesion_ratio: f64,
    /// CR / H after the removal, absent without a crest on the top level.
    pub crest_retreat_ratio: Option<f64>,
    /// The limit-analysis c / (γH) of the same rank.
    pub reference_cohesion_ratio: Option<f64>,
    /// The limit-analysis CR / H of the same rank.
    pub reference_crest_retreat_ratio: Option<f64>,
    /// (c − c_ref) / c_ref.
    pub cohesion_ratio_error: Option<f64>,
    /// CR/H − (CR/H)_ref.
    pub crest_retreat_error: Option<f64>,
    /// `"displacement"` or `"no-admissible-state"`.
    pub criterion: String,
    /// Quasi-static states solved since the previous failure.
    pub states: u64,
    /// Wall time from the start of the run to this failure's removal (s), first run.
    pub wall_time: f64,
}

/// One measured cliff case.
#[derive(Debug, Clone, Serialize)]
pub struct CliffCase {
    /// The case's identifier (also its folder under `cases/`).
    pub id: String,
    /// `coarse`, `fine` or `very-fine`.
    pub mesh: String,
    /// The fixture scene it starts from.
    pub scene: String,
    /// Particle spacing h (m).
    pub spacing: f64,
    /// Particles of the initial mesh.
    pub particles: usize,
    /// Triangles of the initial mesh.
    pub triangles: usize,
    /// `stepping` or `bisection`.
    pub search: String,
    /// Δc (Pa): the decrement (stepping) or the bracket's tolerance (bisection).
    pub decrement: f64,
    /// How many times the case ran.
    pub runs: usize,
    /// `completed` or `stopped` (a step failed; the failures are then unknown here, see the
    /// case's `summary.json`).
    pub status: String,
    /// Why the run stopped, if it did.
    pub stop_reason: Option<String>,
    /// How the sequence ended: `max-failures`, `stable` or `exhausted`.
    pub end: Option<String>,
    /// The failures, first run.
    pub failures: Vec<CliffFailure>,
    /// Quasi-static states solved.
    pub states: u64,
    /// States skipped as elastic.
    pub skipped_states: u64,
    /// Cone programs solved.
    pub solves: u64,
    /// Interior-point iterations.
    pub solver_iterations: u64,
    /// Particles left at the end.
    pub final_particles: usize,
    /// Median wall time of the runs (s), the limit-analysis reference and outputs included.
    pub wall_time: f64,
    /// Every run's wall time (s).
    pub wall_times: Vec<f64>,
    /// Median time in the solver (s).
    pub solve_time: f64,
    /// Wall time of the limit-analysis reference within the run (s).
    pub reference_wall_time: Option<f64>,
    /// max |relative c/(γH) error| over the first two failures (absent if fewer).
    pub max_cohesion_error_first_two: Option<f64>,
    /// max |CR/H error| over the first two failures.
    pub max_crest_error_first_two: Option<f64>,
    /// max |relative c/(γH) error| over all four failures (absent if fewer).
    pub max_cohesion_error: Option<f64>,
    /// max |CR/H error| over all four failures.
    pub max_crest_error: Option<f64>,
}

/// A case left out, and why.
#[derive(Debug, Clone, Serialize)]
pub struct SkippedCase {
    /// The case's identifier.
    pub id: String,
    /// The mesh.
    pub mesh: String,
    /// `stepping` or `bisection`.
    pub search: String,
    /// Δc (Pa).
    pub decrement: f64,
    /// Why it was not run.
    pub reason: String,
}

/// One failure of the fine and the very fine bisection runs side by side.
#[derive(Debug, Clone, Serialize)]
pub struct Agreement {
    /// The failure's rank.
    pub index: usize,
    /// c / (γH), fine mesh.
    pub fine_cohesion_ratio: f64,
    /// c / (γH), very fine mesh.
    pub very_fine_cohesion_ratio: f64,
    /// |c_fine − c_very_fine| / c_very_fine.
    pub cohesion_difference: f64,
    /// CR / H, fine mesh.
    pub fine_crest_retreat_ratio: Option<f64>,
    /// CR / H, very fine mesh.
    pub very_fine_crest_retreat_ratio: Option<f64>,
    /// |CR/H fine − CR/H very fine|.
    pub crest_difference: Option<f64>,
    /// `cohesion_difference` ≤ 2%.
    pub cohesion_pass: bool,
    /// `crest_difference` ≤ 0.02 (false without a crest).
    pub crest_pass: bool,
}

/// Everything the cliff part of the suite measured.
#[derive(Debug, Clone, Serialize)]
pub struct CliffResults {
    /// The cliff height H (m).
    pub height: Option<f64>,
    /// γH (Pa).
    pub gamma_h: Option<f64>,
    /// c0 / (γH).
    pub start_cohesion_ratio: Option<f64>,
    /// The limit-analysis sequence [c/(γH), CR/H].
    pub reference: Option<Vec<[f64; 2]>>,
    /// The cases run, in order.
    pub cases: Vec<CliffCase>,
    /// The cases left out.
    pub skipped: Vec<SkippedCase>,
    /// Whether this was a `--quick` run (coarse mesh only).
    pub quick: bool,
    /// Fine against very fine, bisection, per failure; absent unless both ran.
    pub agreement: Option<Vec<Agreement>>,
    /// The bars of the agreement: [|Δc|/c, |Δ(CR/H)|].
    pub agreement_bars: [f64; 2],
}

fn search_name(s: SearchMethod) -> &'static str {
    match s {
        SearchMethod::Stepping => "stepping",
        SearchMethod::Bisection => "bisection",
    }
}

fn case_id(mesh: &str, search: SearchMethod, decrement: f64) -> String {
    format!("cliff-{mesh}-{}-{decrement}", search_name(search))
}

/// max |f| over the first `n` failures, absent if there are fewer or one is missing.
fn max_abs(
    failures: &[CliffFailure],
    n: usize,
    f: impl Fn(&CliffFailure) -> Option<f64>,
) -> Option<f64> {
    if failures.len() < n {
        return None;
    }
    failures[..n]
        .iter()
        .map(|x| f(x).map(f64::abs))
        .try_fold(0.0_f64, |m, e| e.map(|e| m.max(e)))
}

/// The scene of one case: the fixture with the search, Δc and four failures.
fn case_scene(base: &Scene, search: SearchMethod, dc: f64) -> Result<Scene> {
    let mut scene = base.clone();
    match scene.weathering.as_mut() {
        Some(WeatheringSpec::Uniform {
            decrement,
            search: s,
            ..
        }) => {
            *decrement = dc;
            *s = search;
        }
        _ => bail!("{}: not a uniform-weathering scene", base.info.name),
    }
    scene
        .failure
        .as_mut()
        .context("a uniform-weathering scene has a [failure] table")?
        .max_failures = FAILURES;
    Ok(scene)
}

/// Runs one case `repeat` times (plots on the first run only).
fn measure(
    id: &str,
    mesh: &str,
    fixture: &str,
    scene: &Scene,
    initial: (usize, usize),
    out: &Path,
    repeat: usize,
) -> Result<CliffCase> {
    let dir = out.join("cases").join(id);
    let mut summaries: Vec<Summary> = Vec::new();
    let (search, decrement) = match scene.weathering {
        Some(WeatheringSpec::Uniform {
            decrement, search, ..
        }) => (search_name(search), decrement),
        _ => bail!("case {id}: not a uniform-weathering scene"),
    };
    let mut stopped = None;
    for r in 0..repeat {
        let mut options = RunOptions::new(&dir);
        // A spinner on a terminal only; these runs take minutes.
        options.progress = true;
        options.frames = false;
        options.plots = r == 0;
        let start = Instant::now();
        match run(scene, &options) {
            Ok(s) => summaries.push(s),
            Err(e @ RunError::Stopped { .. }) => {
                stopped = Some((e.to_string(), start.elapsed().as_secs_f64()));
                break;
            }
            Err(e) => return Err(e).with_context(|| format!("running case {id}")),
        }
    }
    let base = CliffCase {
        id: id.into(),
        mesh: mesh.into(),
        scene: fixture.into(),
        spacing: scene.bodies[0].spacing,
        particles: initial.0,
        triangles: initial.1,
        search: search.into(),
        decrement,
        runs: summaries.len() + usize::from(stopped.is_some()),
        status: "completed".into(),
        stop_reason: None,
        end: None,
        failures: Vec::new(),
        states: 0,
        skipped_states: 0,
        solves: 0,
        solver_iterations: 0,
        final_particles: 0,
        wall_time: f64::NAN,
        wall_times: Vec::new(),
        solve_time: f64::NAN,
        reference_wall_time: None,
        max_cohesion_error_first_two: None,
        max_crest_error_first_two: None,
        max_cohesion_error: None,
        max_crest_error: None,
    };
    if let Some((reason, wall)) = stopped
        && summaries.is_empty()
    {
        eprintln!("  {id}: STOPPED after {wall:.1} s: {reason}");
        return Ok(CliffCase {
            status: "stopped".into(),
            stop_reason: Some(reason),
            wall_time: wall,
            wall_times: vec![wall],
            ..base
        });
    }
    let walls: Vec<f64> = summaries.iter().map(|s| s.wall_time).collect();
    let solves: Vec<f64> = summaries.iter().map(|s| s.solve_time).collect();
    let s = &summaries[0];
    let rec = s
        .recession
        .as_ref()
        .with_context(|| format!("case {id}: the run has no recession summary"))?;
    let failures: Vec<CliffFailure> = s
        .failures
        .as_deref()
        .unwrap_or(&[])
        .iter()
        .map(|f| CliffFailure {
            index: f.index,
            cohesion_ratio: f.cohesion_ratio,
            crest_retreat_ratio: f.crest_retreat_ratio,
            reference_cohesion_ratio: f.reference.as_ref().map(|r| r.cohesion_ratio),
            reference_crest_retreat_ratio: f.reference.as_ref().map(|r| r.crest_retreat_ratio),
            cohesion_ratio_error: f.reference.as_ref().map(|r| r.cohesion_ratio_error),
            crest_retreat_error: f.reference.as_ref().and_then(|r| r.crest_retreat_error),
            criterion: f.criterion.clone(),
            states: f.states,
            wall_time: f.wall_time,
        })
        .collect();
    let case = CliffCase {
        end: Some(rec.end.clone()),
        states: rec.states,
        skipped_states: rec.skipped_states,
        solves: s.solves,
        solver_iterations: s.solver_iterations,
        final_particles: s.particles,
        wall_time: median(&walls),
        wall_times: walls,
        solve_time: median(&solves),
        reference_wall_time: rec.reference_wall_time,
        max_cohesion_error_first_two: max_abs(&failures, 2, |f| f.cohesion_ratio_error),
        max_crest_error_first_two: max_abs(&failures, 2, |f| f.crest_retreat_error),
        max_cohesion_error: max_abs(&failures, FAILURES, |f| f.cohesion_ratio_error),
        max_crest_error: max_abs(&failures, FAILURES, |f| f.crest_retreat_error),
        failures,
        ..base
    };
    let opt = |x: Option<f64>, scale: f64, digits: usize| {
        x.map_or("-".into(), |v| format!("{:.*}", digits, scale * v))
    };
    eprintln!(
        "  {id}: {} failures ({}), {} states, max |c error| {}% (first two {}%), max |CR/H error| {} (first two {}), {:.1} s ({:.1} s solver){}",
        case.failures.len(),
        rec.end,
        case.states,
        opt(case.max_cohesion_error, 100.0, 2),
        opt(case.max_cohesion_error_first_two, 100.0, 2),
        opt(case.max_crest_error, 1.0, 3),
        opt(case.max_crest_error_first_two, 1.0, 3),
        case.wall_time,
        case.solve_time,
        if case.runs > 1 {
            format!(", median of {}", case.runs)
        } else {
            String::new()
        }
    );
    Ok(case)
}

/// Runs the cliff cases.
pub fn run_cliff(root: &Path, out: &Path, options: &CliffOptions) -> Result<CliffResults> {
    eprintln!(
        "uniform-weathering cliff: {} failures per case, each case once (coarse bisection: {} run(s))",
        FAILURES, options.repeat
    );
    let mut cases: Vec<CliffCase> = Vec::new();
    let mut skipped: Vec<SkippedCase> = Vec::new();
    let meshes: &[(&str, &str)] = if options.quick { &MESHES[..1] } else { &MESHES };
    for &(mesh, fixture) in meshes {
        let path = root.join("fixtures/scenes").join(format!("{fixture}.toml"));
        let base =
            Scene::from_file(&path).with_context(|| format!("loading {}", path.display()))?;
        let t = Instant::now();
        let sim = base
            .build()
            .with_context(|| format!("building {}", path.display()))?;
        let initial = (sim.particles().len(), sim.triangles().len());
        drop(sim);
        eprintln!(
            "  {mesh} mesh: h = {} m, {} particles, {} triangles (built in {:.1} s)",
            base.bodies[0].spacing,
            initial.0,
            initial.1,
            t.elapsed().as_secs_f64()
        );
        for &(search, dc) in &SEARCHES {
            let id = case_id(mesh, search, dc);
            if options.quick && search == SearchMethod::Stepping && dc != 2000.0 {
                continue;
            }
            if mesh == "very-fine"
                && search == SearchMethod::Stepping
                && !options.very_fine_stepping
            {
                skipped.push(SkippedCase {
                    id,
                    mesh: mesh.into(),
                    search: search_name(search).into(),
                    decrement: dc,
                    reason: very_fine_stepping_cost(&cases, dc),
                });
                continue;
            }
            let repeat = if mesh == "coarse" && search == SearchMethod::Bisection {
                options.repeat
            } else {
                1
            };
            eprintln!(
                "  {id}: {} with Δc = {dc} Pa, {repeat} run(s)…",
                search_name(search)
            );
            let scene = case_scene(&base, search, dc)?;
            cases.push(measure(&id, mesh, fixture, &scene, initial, out, repeat)?);
        }
    }
    for s in &skipped {
        eprintln!("  {}: skipped ({})", s.id, s.reason);
    }

    // The reference and the scale, from any completed case.
    let (mut height, mut gamma_h, mut start, mut reference) = (None, None, None, None);
    for case in cases.iter().filter(|c| c.status == "completed") {
        let summary_path = out.join("cases").join(&case.id).join("summary.json");
        let text = std::fs::read_to_string(&summary_path)
            .with_context(|| format!("reading {}", summary_path.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text)?;
        let rec = &v["recession"];
        if let (Some(h), Some(g), Some(c0)) = (
            rec["height"].as_f64(),
            rec["unit_weight"].as_f64(),
            rec["initial_cohesion"].as_f64(),
        ) {
            height = Some(h);
            gamma_h = Some(g * h);
            start = Some(c0 / (g * h));
            reference = serde_json::from_value::<Option<Vec<[f64; 2]>>>(rec["reference"].clone())
                .ok()
                .flatten();
            break;
        }
    }

    let bisection = |mesh: &str| {
        cases
            .iter()
            .find(|c| c.mesh == mesh && c.search == "bisection" && c.status == "completed")
    };
    let agreement: Option<Vec<Agreement>> = match (bisection("fine"), bisection("very-fine")) {
        (Some(f), Some(vf)) => Some(
            f.failures
                .iter()
                .zip(&vf.failures)
                .map(|(a, b)| {
                    let dc = (a.cohesion_ratio - b.cohesion_ratio).abs() / b.cohesion_ratio;
                    let dcr = a
                        .crest_retreat_ratio
                        .zip(b.crest_retreat_ratio)
                        .map(|(x, y)| (x - y).abs());
                    Agreement {
                        index: a.index,
                        fine_cohesion_ratio: a.cohesion_ratio,
                        very_fine_cohesion_ratio: b.cohesion_ratio,
                        cohesion_difference: dc,
                        fine_crest_retreat_ratio: a.crest_retreat_ratio,
                        very_fine_crest_retreat_ratio: b.crest_retreat_ratio,
                        crest_difference: dcr,
                        cohesion_pass: dc <= COHESION_BAR,
                        crest_pass: dcr.is_some_and(|d| d <= CREST_BAR),
                    }
                })
                .collect(),
        ),
        _ => None,
    };
    if let Some(a) = &agreement {
        for x in a {
            eprintln!(
                "  fine vs very fine, failure {}: |Δc|/c = {:.2}% {}, |ΔCR/H| = {} {}",
                x.index,
                100.0 * x.cohesion_difference,
                pass(x.cohesion_pass),
                x.crest_difference.map_or("-".into(), |d| format!("{d:.3}")),
                pass(x.crest_pass)
            );
        }
    }
    Ok(CliffResults {
        height,
        gamma_h,
        start_cohesion_ratio: start,
        reference,
        cases,
        skipped,
        quick: options.quick,
        agreement,
        agreement_bars: [COHESION_BAR, CREST_BAR],
    })
}

fn pass(ok: bool) -> &'static str {
    if ok { "PASS" } else { "MISS" }
}

/// Why a very fine stepping case is skipped: its cost, estimated from the very fine
/// bisection's time per state and the coarser meshes' stepping state counts when those ran.
fn very_fine_stepping_cost(cases: &[CliffCase], dc: f64) -> String {
    let mut reason = format!(
        "very fine stepping with Δc = {dc} Pa solves hundreds of states at ~30 000 triangles: hours; \
         run with --cliff-very-fine-stepping"
    );
    let vf = cases
        .iter()
        .find(|c| c.mesh == "very-fine" && c.search == "bisection" && c.states > 0);
    let coarser = cases
        .iter()
        .filter(|c| c.search == "stepping" && c.decrement == dc && c.states > 0)
        .max_by_key(|c| c.triangles);
    if let (Some(vf), Some(st)) = (vf, coarser) {
        let per_state = vf.wall_time / vf.states as f64;
        reason.push_str(&format!(
            " (estimate: {} states as on the {} mesh × {:.0} s per state of the very fine bisection ≈ {:.1} h)",
            st.states,
            st.mesh,
            per_state,
            per_state * st.states as f64 / 3600.0
        ));
    }
    reason
}

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{:+.2}%", 100.0 * v))
}

fn signed(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:+.3}"))
}

fn unsigned(x: Option<f64>, scale: f64, digits: usize, unit: &str) -> String {
    x.map_or("-".into(), |v| format!("{:.*}{unit}", digits, scale * v))
}

/// The report's section on the cliff.
pub fn report_section(r: &CliffResults, repeat: usize) -> String {
    let mut md = String::new();
    md.push_str("\n## Uniformly weathering cliff (paper section 5)\n\n");
    md.push_str(&format!(
        "The 40 m cliff (γH = 800 kPa, c0 = 500 kPa, φ = 34°) loses cohesion uniformly; {FAILURES} failures \
         per case against the log-spiral limit-analysis sequence (Utili & Crosta 2011a). Each case \
         ran once (the coarse bisection {repeat} time(s), median wall time). Errors: c/(γH) relative \
         (c − c_ref)/c_ref, CR/H absolute (CR/H − (CR/H)_ref). Wall time includes the \
         limit-analysis reference (~0.2 s) and the outputs.\n\n"
    ));
    if r.quick {
        md.push_str(
            "`--quick`: the coarse mesh only, bisection and stepping with Δc = 2000 Pa.\n\n",
        );
    }
    if let Some(seq) = &r.reference {
        md.push_str(
            "Limit-analysis reference:\n\n| failure | c/(γH) | CR/H |\n| --- | --- | --- |\n",
        );
        for (i, [c, cr]) in seq.iter().enumerate() {
            md.push_str(&format!("| {} | {c:.4} | {cr:.3} |\n", i + 1));
        }
        md.push('\n');
    }
    let heads: String = (1..=FAILURES).map(|i| format!(" failure {i} |")).collect();
    md.push_str(&format!(
        "Per failure: c/(γH) error, CR/H error.\n\n| case | mesh | triangles | particles | search | Δc (Pa) | states |{heads} max over 1-2 | max over 1-{FAILURES} | wall (s) | solver (s) |\n"
    ));
    md.push_str(&format!("|{}\n", " --- |".repeat(12 + FAILURES)));
    for c in &r.cases {
        let mut cells = String::new();
        for i in 0..FAILURES {
            let cell = c.failures.get(i).map_or("-".into(), |f| {
                format!(
                    "{}, {}",
                    pct(f.cohesion_ratio_error),
                    signed(f.crest_retreat_error)
                )
            });
            cells.push_str(&format!(" {cell} |"));
        }
        let max = |a: Option<f64>, b: Option<f64>| {
            format!(
                "{}, {}",
                unsigned(a, 100.0, 2, "%"),
                unsigned(b, 1.0, 3, "")
            )
        };
        let status = if c.status == "completed" {
            String::new()
        } else {
            format!(" ({})", c.status)
        };
        md.push_str(&format!(
            "| {}{status} | {} | {} | {} | {} | {} | {} |{cells} {} | {} | {:.1} | {:.1} |\n",
            c.id,
            c.mesh,
            c.triangles,
            c.particles,
            c.search,
            c.decrement,
            c.states,
            max(c.max_cohesion_error_first_two, c.max_crest_error_first_two),
            max(c.max_cohesion_error, c.max_crest_error),
            c.wall_time,
            c.solve_time,
        ));
    }
    md.push_str(&format!(
        "\nPer failure: c/(γH), CR/H and the wall time at the failure's removal (s).\n\n| case |{heads} end |\n|{}\n",
        " --- |".repeat(2 + FAILURES)
    ));
    for c in &r.cases {
        let mut cells = String::new();
        for i in 0..FAILURES {
            let cell = c.failures.get(i).map_or("-".into(), |f| {
                format!(
                    "{:.4}, {}, {:.1} s",
                    f.cohesion_ratio,
                    unsigned(f.crest_retreat_ratio, 1.0, 3, ""),
                    f.wall_time
                )
            });
            cells.push_str(&format!(" {cell} |"));
        }
        let end = c
            .end
            .clone()
            .or_else(|| c.stop_reason.clone())
            .unwrap_or_default();
        md.push_str(&format!("| {} |{cells} {end} |\n", c.id));
    }
    let undercounted: Vec<&str> = r
        .cases
        .iter()
        .filter(|c| c.status == "completed" && c.solves < c.states)
        .map(|c| c.id.as_str())
        .collect();
    if !undercounted.is_empty() {
        md.push_str(&format!(
            "\nNote: {} counted fewer cone programs than states (solves < states), so their \
             solver time misses some trials' work; their wall time is right.\n",
            undercounted.join(", ")
        ));
    }
    for c in r.cases.iter().filter(|c| c.status != "completed") {
        md.push_str(&format!(
            "\n**{} stopped** after {:.1} s: {}. Its failures up to the stop are not in this report.\n",
            c.id,
            c.wall_time,
            c.stop_reason.as_deref().unwrap_or("?")
        ));
    }
    if !r.skipped.is_empty() {
        md.push_str("\nSkipped:\n\n");
        for s in &r.skipped {
            md.push_str(&format!("- {}: {}\n", s.id, s.reason));
        }
    }
    md.push_str(&format!(
        "\n### Fine against very fine (bisection)\n\nBar: |Δc|/c ≤ {}% (relative to the very fine c) and |ΔCR/H| ≤ {} per failure.\n\n",
        100.0 * COHESION_BAR,
        CREST_BAR
    ));
    match &r.agreement {
        None => {
            md.push_str("Not measured: the fine and very fine bisection cases did not both run.\n")
        }
        Some(a) => {
            md.push_str("| failure | c/(γH) fine | c/(γH) very fine | \\|Δc\\|/c | | CR/H fine | CR/H very fine | \\|ΔCR/H\\| | | failure |\n");
            md.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
            for x in a {
                md.push_str(&format!(
                    "| {} | {:.4} | {:.4} | {:.2}% | {} | {} | {} | {} | {} | {} |\n",
                    x.index,
                    x.fine_cohesion_ratio,
                    x.very_fine_cohesion_ratio,
                    100.0 * x.cohesion_difference,
                    pass(x.cohesion_pass),
                    unsigned(x.fine_crest_retreat_ratio, 1.0, 3, ""),
                    unsigned(x.very_fine_crest_retreat_ratio, 1.0, 3, ""),
                    unsigned(x.crest_difference, 1.0, 3, ""),
                    pass(x.crest_pass),
                    pass(x.cohesion_pass && x.crest_pass),
                ));
            }
            if a.len() < FAILURES {
                md.push_str(&format!(
                    "\nOnly {} of {FAILURES} failures in both runs: the rest are MISS.\n",
                    a.len()
                ));
            }
        }
    }
    md.push_str(
        "\nPlots: `cliff-error-vs-time.svg` and `cliff-crest-error-vs-time.svg` (max error over the \
         four failures against wall time), `cliff-retreat.svg` (fig. 8), `cliff-profiles.svg` \
         (fig. 9).\n",
    );
    md
}

/// The limit-analysis outline after `failures` failures in the scene's frame (the scene's
/// cliff faces −x with its crest at the left end of the body's top; the limit analysis's
/// faces +x with its crest at x = 0), as the run's own reference is set up.
fn reference_profile(scene: &Scene, failures: usize) -> Result<Option<Vec<[f64; 2]>>> {
    let Some(Benchmark::UniformWeathering { lower_end }) = scene.benchmark else {
        return Ok(None);
    };
    let points: Vec<[f64; 2]> = scene
        .bodies
        .iter()
        .flat_map(|b| b.polygon.clone())
        .collect();
    let top = points
        .iter()
        .map(|p| p[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let (bottom, _) = scene.vertical_extent();
    let height = scene.failure.and_then(|f| f.height).unwrap_or(top - bottom);
    let crest0 = points
        .iter()
        .filter(|p| (p[1] - top).abs() < 1e-9)
        .map(|p| p[0])
        .fold(f64::INFINITY, f64::min);
    let max_x = points
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let material = scene
        .materials
        .iter()
        .find(|m| m.mohr_coulomb.is_some())
        .context("a strength material")?;
    let friction = material
        .mohr_coulomb
        .as_ref()
        .context("found")?
        .friction_deg;
    let unit_weight = material.density * scene.gravity[0].hypot(scene.gravity[1]);
    let profile = Profile::vertical_cliff(height, (max_x - crest0).max(height), 2.0 * height)?;
    let options = SearchOptions {
        lower_end,
        ..SearchOptions::default()
    };
    let seq = failure_sequence(&profile, friction, unit_weight, failures, &options)?;
    Ok(seq.last().map(|s| {
        s.profile
            .vertices()
            .iter()
            .map(|p| [crest0 - p[0], bottom + p[1]])
            .collect()
    }))
}

/// Writes the cliff's plots.
pub fn write_plots(root: &Path, out: &Path, r: &CliffResults) -> Result<()> {
    let order = |mesh: &str| {
        MESHES
            .iter()
            .position(|m| m.0 == mesh)
            .unwrap_or(usize::MAX)
    };
    let colour = |mesh: &str| PALETTE[order(mesh) % PALETTE.len()];

    // Error against wall time: one series per search, points = meshes.
    for (file, title, y_label, cohesion) in [
        (
            "cliff-error-vs-time.svg",
            "Cliff, 4 failures: c/(γH) error against wall time",
            "max |relative error of c/(γH)|",
            true,
        ),
        (
            "cliff-crest-error-vs-time.svg",
            "Cliff, 4 failures: CR/H error against wall time",
            "max |error of CR/H|",
            false,
        ),
    ] {
        // Over all four failures (solid) and over the first two (dashed).
        let pick = |c: &CliffCase, all: bool| match (cohesion, all) {
            (true, true) => c.max_cohesion_error,
            (true, false) => c.max_cohesion_error_first_two,
            (false, true) => c.max_crest_error,
            (false, false) => c.max_crest_error_first_two,
        };
        let mut plot = LinePlot::new(title, "wall time (s)", y_label);
        plot.log_x = true;
        plot.log_y = true;
        for (i, &(search, dc)) in SEARCHES.iter().enumerate() {
            let mut cases: Vec<&CliffCase> = r
                .cases
                .iter()
                .filter(|c| c.search == search_name(search) && c.decrement == dc)
                .collect();
            cases.sort_by_key(|c| order(&c.mesh));
            for all in [true, false] {
                let pts: Vec<[f64; 2]> = cases
                    .iter()
                    .filter_map(|c| pick(c, all).map(|e| [c.wall_time, e]))
                    .filter(|p| p[0] > 0.0 && p[1] > 0.0 && p[0].is_finite() && p[1].is_finite())
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                let labels: Vec<&str> = cases
                    .iter()
                    .filter(|c| pick(c, all).is_some())
                    .map(|c| c.mesh.as_str())
                    .collect();
                let (which, style) = if all {
                    (format!("1-{FAILURES}"), Style::LineMarkers)
                } else {
                    ("1-2".to_string(), Style::DashedMarkers)
                };
                plot = plot.with_series(
                    Series::new(
                        format!(
                            "{}, Δc = {dc} Pa, failures {which} ({})",
                            search_name(search),
                            labels.join(", ")
                        ),
                        pts,
                        style,
                    )
                    .with_colour(PALETTE[i % PALETTE.len()]),
                );
            }
        }
        if !plot.series.is_empty() {
            write_svg(out.join(file), &plot)?;
        }
    }

    // Fig. 8: the bisection staircases and the limit-analysis sequence.
    let mut bisections: Vec<&CliffCase> = r
        .cases
        .iter()
        .filter(|c| c.search == "bisection" && !c.failures.is_empty())
        .collect();
    bisections.sort_by_key(|c| order(&c.mesh));
    let first = r
        .reference
        .as_ref()
        .and_then(|s| s.first().map(|x| x[0]))
        .or_else(|| bisections.first().map(|c| c.failures[0].cohesion_ratio));
    if let (Some(c0), Some(first)) = (r.start_cohesion_ratio, first) {
        // As the runs' own retreat.svg: start the steps at 1.5 times the first failure's level.
        let top = c0.min(1.5 * first);
        let mut plot = LinePlot::new(
            "Cliff under uniform weathering: crest retreat (bisection, Δc = 100 Pa)",
            "CR/H",
            "c/(γH)",
        );
        for c in &bisections {
            let steps: Vec<[f64; 2]> = c
                .failures
                .iter()
                .filter_map(|f| f.crest_retreat_ratio.map(|cr| [f.cohesion_ratio, cr]))
                .collect();
            plot = plot.with_series(
                Series::new(
                    format!("{} mesh ({} triangles)", c.mesh, c.triangles),
                    staircase(top, &steps),
                    Style::LineMarkers,
                )
                .with_colour(colour(&c.mesh)),
            );
        }
        if let Some(seq) = &r.reference {
            let steps: Vec<[f64; 2]> = seq.iter().map(|&[c, cr]| [c, cr]).collect();
            plot = plot.with_series(
                Series::new(
                    "limit analysis (log-spiral, Utili & Crosta 2011a)",
                    staircase(top, &steps),
                    Style::DashedMarkers,
                )
                .with_colour("black"),
            );
        }
        if !plot.series.is_empty() {
            write_svg(out.join("cliff-retreat.svg"), &plot)?;
        }
    }

    // Fig. 9: the outlines after the fourth failure.
    let mut plot = LinePlot::new(
        format!("Cliff after {FAILURES} failures (bisection, Δc = 100 Pa)"),
        "x (m)",
        "y (m)",
    )
    .with_equal_aspect();
    let mut fixture = None;
    let mut min_x = f64::INFINITY;
    for c in &bisections {
        let path = out
            .join("cases")
            .join(&c.id)
            .join(format!("profile-{FAILURES}.csv"));
        if !path.exists() {
            continue;
        }
        let table = read_csv(&path)?;
        let (x, y) = (
            table.column("x").context("profile has x")?,
            table.column("y").context("profile has y")?,
        );
        let pts: Vec<[f64; 2]> = x.iter().zip(y).map(|(&a, &b)| [a, b]).collect();
        min_x = pts.iter().map(|p| p[0]).fold(min_x, f64::min);
        plot = plot.with_series(
            Series::new(format!("{} mesh", c.mesh), pts, Style::Line)
                .with_colour(colour(&c.mesh))
                .closed(),
        );
        fixture.get_or_insert(c.scene.clone());
    }
    if let Some(fixture) = fixture {
        let path = root.join("fixtures/scenes").join(format!("{fixture}.toml"));
        let scene =
            Scene::from_file(&path).with_context(|| format!("loading {}", path.display()))?;
        // The limit analysis's ground runs 2H out from the toe: show 10 m of it.
        let max_x = plot
            .series
            .iter()
            .flat_map(|s| &s.points)
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max);
        plot.x_range = Some([min_x - 10.0, max_x]);
        if let Some(profile) = reference_profile(&scene, FAILURES)? {
            plot = plot.with_series(
                Series::new("limit analysis", profile, Style::Dashed).with_colour("black"),
            );
        }
        write_svg(out.join("cliff-profiles.svg"), &plot)?;
    }
    Ok(())
}
