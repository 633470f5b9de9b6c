//! The uniformly weathering cliff of the paper's section 5 in the bench suite: what accuracy
//! costs in time.
//!
//! Three meshes (the fixtures `uniform-weathering-{coarse,fine,very-fine}`) × three searches
//! for each failure's cohesion (stepping with Δc = 500 Pa and 2000 Pa, bisection to within
//! 100 Pa), four failures each, against the limit-analysis sequence. The runs are long, so
//! each case runs once, except the coarse bisection, which follows `--repeat`. The very fine
//! stepping cases (hours) run only with `--cliff-very-fine-stepping`.
//!
//! The searches use the fixture's own `[debris] resurface`. Each mesh also runs the bisection
//! with `resurface = "keep"` (the paper's removal: the particles the removal leaves stay as
//! they are), as the case `cliff-{mesh}-bisection-100-keep` right after the fixture's
//! bisection, so that the report shows the fine against very fine agreement with both. When
//! the fixture already keeps, that case would repeat its bisection and is skipped.

use crate::bench::{case_options, load, median};
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde::Serialize;
use talus_scenarios::output::{
    BLACK, LinePlot, PALETTE, Series, Style, read_csv, staircase, write_figure,
};
use talus_scenarios::run::{FailureSummary, RunError, Summary, reference_sequence, run};
use talus_scenarios::scene::Resurface;
use talus_scenarios::scene::{DebrisParams, Scene, SearchMethod, WeatheringSpec};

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

/// The bracket's tolerance (Pa) of the bisection, the one of [`SEARCHES`] that also runs with
/// the paper's removal (`resurface = "keep"`).
const BISECTION_DC: f64 = 100.0;

/// What part of the cliff benchmark to run.
#[derive(Debug, Clone, Copy)]
pub struct CliffOptions {
    /// Runs of the coarse bisection case (the others run once).
    pub repeat: usize,
    /// Only the coarse mesh: bisection (the fixture's setting and `resurface = "keep"`) and
    /// stepping with 2000 Pa.
    pub quick: bool,
    /// Also the very fine stepping cases.
    pub very_fine_stepping: bool,
}

/// One measured cliff case.
#[derive(Debug, Clone, Default, Serialize)]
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
    /// What became of the particles each removal left, as in the scene run: `keep` (the
    /// paper's removal) or `reseed` (the cut smoothed and the cliff filled afresh).
    pub resurface: String,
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
    pub failures: Vec<FailureSummary>,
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
    /// The run's scale and reference, from its recession summary (absent if it stopped).
    #[serde(skip)]
    pub scale: Option<Scale>,
}

/// A completed run's scale and reference: H (m), γH (Pa), c0/(γH) and the limit-analysis
/// sequence (c/(γH), CR/H), if the scene has the benchmark.
#[derive(Debug, Clone)]
pub struct Scale {
    height: f64,
    gamma_h: f64,
    start_cohesion_ratio: f64,
    reference: Option<Vec<[f64; 2]>>,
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
    /// `keep` or `reseed`, as the case would have run.
    pub resurface: String,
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
    /// Fine against very fine, bisection with the fixtures' own `resurface`, per failure;
    /// absent unless both ran.
    pub agreement: Option<Vec<Agreement>>,
    /// Fine against very fine, bisection with `resurface = "keep"` (the paper's removal), per
    /// failure; absent unless both ran. The fixtures' own cases when those already keep.
    pub agreement_keep: Option<Vec<Agreement>>,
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

fn resurface_name(r: Resurface) -> &'static str {
    match r {
        Resurface::Keep => "keep",
        Resurface::Reseed => "reseed",
    }
}

/// The scene's `[debris] resurface` (keep when the table is absent).
fn resurface_of(scene: &Scene) -> Resurface {
    scene.debris.unwrap_or_default().resurface
}

/// The id of a mesh's bisection case with `resurface = "keep"` forced.
fn keep_case_id(mesh: &str) -> String {
    format!(
        "{}-keep",
        case_id(mesh, SearchMethod::Bisection, BISECTION_DC)
    )
}

/// Whether `c` is the bisection with `resurface = "keep"` forced, not a fixture's own case.
fn is_keep_variant(c: &CliffCase) -> bool {
    c.id == keep_case_id(&c.mesh)
}

/// The completed bisection case of `mesh` (Δc = 100 Pa): with the fixture's own `resurface`
/// (`keep` false), or with the paper's removal (`keep` true: the `-keep` case, or the
/// fixture's own when that already keeps).
fn bisection_case<'a>(cases: &'a [CliffCase], mesh: &str, keep: bool) -> Option<&'a CliffCase> {
    let find = |id: &str| cases.iter().find(|c| c.id == id && c.status == "completed");
    let fixture = find(&case_id(mesh, SearchMethod::Bisection, BISECTION_DC));
    if keep {
        find(&keep_case_id(mesh)).or(fixture.filter(|c| c.resurface == "keep"))
    } else {
        fixture
    }
}

/// The fine and very fine bisection cases side by side, failure by failure; absent unless
/// both completed.
fn agreement(cases: &[CliffCase], keep: bool) -> Option<Vec<Agreement>> {
    let f = bisection_case(cases, "fine", keep)?;
    let vf = bisection_case(cases, "very-fine", keep)?;
    Some(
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
    )
}

/// The distinct `resurface` settings of some cases, joined (e.g. `reseed`, or `keep, reseed`).
fn settings<'a>(cases: impl IntoIterator<Item = &'a CliffCase>) -> String {
    let mut names: Vec<&str> = cases.into_iter().map(|c| c.resurface.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    names.join(", ")
}

/// max |f| over the first `n` failures, absent if there are fewer or one is missing.
fn max_abs(
    failures: &[FailureSummary],
    n: usize,
    f: impl Fn(&FailureSummary) -> Option<f64>,
) -> Option<f64> {
    if failures.len() < n {
        return None;
    }
    failures[..n]
        .iter()
        .map(|x| f(x).map(f64::abs))
        .try_fold(0.0_f64, |m, e| e.map(|e| m.max(e)))
}

/// The coarse bisection of the suite's cliff cases from a uniform-weathering `base`: the
/// bisection with Δc = 100 Pa and four failures.
pub(crate) fn bisection_scene(base: &Scene) -> Result<Scene> {
    case_scene(base, SearchMethod::Bisection, BISECTION_DC)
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
        let mut options = case_options(&dir, r == 0);
        // A spinner on a terminal only; these runs take minutes.
        options.progress = true;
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
        resurface: resurface_name(resurface_of(scene)).into(),
        runs: summaries.len() + usize::from(stopped.is_some()),
        status: "completed".into(),
        wall_time: f64::NAN,
        solve_time: f64::NAN,
        ..CliffCase::default()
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
    let failures = case_failures(s);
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
        max_cohesion_error_first_two: max_abs(&failures, 2, |f| f.cohesion_ratio_error()),
        max_crest_error_first_two: max_abs(&failures, 2, |f| f.crest_retreat_error()),
        max_cohesion_error: max_abs(&failures, FAILURES, |f| f.cohesion_ratio_error()),
        max_crest_error: max_abs(&failures, FAILURES, |f| f.crest_retreat_error()),
        failures,
        scale: Some(Scale {
            height: rec.height,
            gamma_h: rec.unit_weight * rec.height,
            start_cohesion_ratio: rec.initial_cohesion / (rec.unit_weight * rec.height),
            reference: rec.reference.clone(),
        }),
        ..base
    };
    print_case(id, &case, &rec.end);
    Ok(case)
}

/// The failures of a run's summary.
fn case_failures(s: &Summary) -> Vec<FailureSummary> {
    s.failures.clone().unwrap_or_default()
}

/// One line on the terminal for a measured case that ended with `end`.
fn print_case(id: &str, case: &CliffCase, end: &str) {
    let opt = |x: Option<f64>, scale: f64, digits: usize| {
        x.map_or("-".into(), |v| format!("{:.*}", digits, scale * v))
    };
    eprintln!(
        "  {id}: {} failures ({}), {} states, max |c error| {}% (first two {}%), max |CR/H error| {} (first two {}), {:.1} s ({:.1} s solver){}",
        case.failures.len(),
        end,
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
        mesh_cases(
            root,
            out,
            options,
            (mesh, fixture),
            &mut cases,
            &mut skipped,
        )?;
    }
    for s in &skipped {
        eprintln!("  {}: skipped ({})", s.id, s.reason);
    }

    // The reference and the scale, from the first completed case.
    let scale = cases.iter().find_map(|c| c.scale.clone());

    let agreement_fixture = agreement(&cases, false);
    let agreement_keep = agreement(&cases, true);
    for (a, label) in [
        (&agreement_fixture, "fixture setting"),
        (&agreement_keep, "keep"),
    ] {
        for x in a.iter().flatten() {
            eprintln!(
                "  fine vs very fine ({label}), failure {}: |Δc|/c = {:.2}% {}, |ΔCR/H| = {} {}",
                x.index,
                100.0 * x.cohesion_difference,
                pass(x.cohesion_pass),
                x.crest_difference.map_or("-".into(), |d| format!("{d:.3}")),
                pass(x.crest_pass)
            );
        }
    }
    Ok(CliffResults {
        height: scale.as_ref().map(|s| s.height),
        gamma_h: scale.as_ref().map(|s| s.gamma_h),
        start_cohesion_ratio: scale.as_ref().map(|s| s.start_cohesion_ratio),
        reference: scale.and_then(|s| s.reference),
        cases,
        skipped,
        quick: options.quick,
        agreement: agreement_fixture,
        agreement_keep,
        agreement_bars: [COHESION_BAR, CREST_BAR],
    })
}

/// The cases of one mesh (`mesh`, its `fixture`): each search, and the paper's removal next
/// to the fixture's bisection; onto `cases` and `skipped`.
fn mesh_cases(
    root: &Path,
    out: &Path,
    options: &CliffOptions,
    (mesh, fixture): (&str, &str),
    cases: &mut Vec<CliffCase>,
    skipped: &mut Vec<SkippedCase>,
) -> Result<()> {
    let base = load(root, fixture)?;
    let t = Instant::now();
    let sim = base.build().with_context(|| {
        format!(
            "building {}",
            root.join(format!("fixtures/scenes/{fixture}.toml"))
                .display()
        )
    })?;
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
        if mesh == "very-fine" && search == SearchMethod::Stepping && !options.very_fine_stepping {
            skipped.push(SkippedCase {
                id,
                mesh: mesh.into(),
                search: search_name(search).into(),
                decrement: dc,
                resurface: resurface_name(resurface_of(&base)).into(),
                reason: very_fine_stepping_cost(cases, dc),
            });
            continue;
        }
        let repeat = if mesh == "coarse" && search == SearchMethod::Bisection {
            options.repeat
        } else {
            1
        };
        let scene = case_scene(&base, search, dc)?;
        eprintln!(
            "  {id}: {} with Δc = {dc} Pa, resurface = {}, {repeat} run(s)…",
            search_name(search),
            resurface_name(resurface_of(&scene))
        );
        cases.push(measure(&id, mesh, fixture, &scene, initial, out, repeat)?);
        if search == SearchMethod::Bisection && dc == BISECTION_DC {
            // The same bisection with the paper's removal, next to the fixture's setting.
            let id = keep_case_id(mesh);
            if resurface_of(&scene) == Resurface::Keep {
                skipped.push(SkippedCase {
                    id,
                    mesh: mesh.into(),
                    search: search_name(search).into(),
                    decrement: dc,
                    resurface: resurface_name(Resurface::Keep).into(),
                    reason: format!(
                        "the fixture already has resurface = \"keep\": the same run as {}",
                        case_id(mesh, search, dc)
                    ),
                });
            } else {
                let mut scene = scene;
                scene.debris = Some(DebrisParams {
                    resurface: Resurface::Keep,
                    ..scene.debris.unwrap_or_default()
                });
                eprintln!(
                    "  {id}: {} with Δc = {dc} Pa, resurface = keep (the paper's removal), 1 run…",
                    search_name(search)
                );
                cases.push(measure(&id, mesh, fixture, &scene, initial, out, 1)?);
            }
        }
    }
    Ok(())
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
    let vf = bisection_case(cases, "very-fine", false).filter(|c| c.states > 0);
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
    report_intro(&mut md, r, repeat);
    let heads: String = (1..=FAILURES).map(|i| format!(" failure {i} |")).collect();
    error_table(&mut md, r, &heads);
    failure_table(&mut md, r, &heads);
    report_notes(&mut md, r);
    agreement_sections(&mut md, r);
    md.push_str(
        "\nPlots: `cliff-error-vs-time.svg` and `cliff-crest-error-vs-time.svg` (max error over the \
         four failures against wall time; the `keep` bisections a series of their own), \
         `cliff-retreat.svg` (fig. 8) and `cliff-profiles.svg` (fig. 9), both of the fixtures' \
         own bisections.\n",
    );
    md
}

/// The section's opening: the cases, the resurface settings and the reference.
fn report_intro(md: &mut String, r: &CliffResults, repeat: usize) {
    md.push_str("\n## Uniformly weathering cliff (paper section 5)\n\n");
    md.push_str(&format!(
        "The 40 m cliff (γH = 800 kPa, c0 = 500 kPa, φ = 34°) loses cohesion uniformly; {FAILURES} failures \
         per case against the log-spiral limit-analysis sequence (Utili & Crosta 2011a). Each case \
         ran once (the coarse bisection {repeat} time(s), median wall time). Errors: c/(γH) relative \
         (c − c_ref)/c_ref, CR/H absolute (CR/H − (CR/H)_ref). Wall time includes the \
         limit-analysis reference (~0.2 s) and the outputs.\n\n"
    ));
    md.push_str(
        "Resurface (`[debris] resurface`): what becomes of the particles a removal leaves. \
         `keep` is the paper's removal (they stay as the failure left them); `reseed` smooths \
         the cut and fills the cliff afresh after each removal. The searches use the fixture's \
         own setting; each mesh also runs the bisection with `keep` (`…-keep`), once.\n\n",
    );
    if r.quick {
        md.push_str(
            "`--quick`: the coarse mesh only, bisection (the fixture's setting and `keep`) and \
             stepping with Δc = 2000 Pa.\n\n",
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
}

/// Per case, each failure's errors against the reference (`heads`: the failures' columns).
fn error_table(md: &mut String, r: &CliffResults, heads: &str) {
    md.push_str(&format!(
        "Per failure: c/(γH) error, CR/H error.\n\n| case | mesh | triangles | particles | search | Δc (Pa) | resurface | states |{heads} max over 1-2 | max over 1-{FAILURES} | wall (s) | solver (s) |\n"
    ));
    md.push_str(&format!("|{}\n", " --- |".repeat(13 + FAILURES)));
    for c in &r.cases {
        let mut cells = String::new();
        for i in 0..FAILURES {
            let cell = c.failures.get(i).map_or("-".into(), |f| {
                format!(
                    "{}, {}",
                    pct(f.cohesion_ratio_error()),
                    signed(f.crest_retreat_error())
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
            "| {}{status} | {} | {} | {} | {} | {} | {} | {} |{cells} {} | {} | {:.1} | {:.1} |\n",
            c.id,
            c.mesh,
            c.triangles,
            c.particles,
            c.search,
            c.decrement,
            c.resurface,
            c.states,
            max(c.max_cohesion_error_first_two, c.max_crest_error_first_two),
            max(c.max_cohesion_error, c.max_crest_error),
            c.wall_time,
            c.solve_time,
        ));
    }
}

/// Per case, each failure's c/(γH), CR/H and wall time (`heads`: the failures' columns).
fn failure_table(md: &mut String, r: &CliffResults, heads: &str) {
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
}

/// Undercounted solver work, stopped cases and skipped ones.
fn report_notes(md: &mut String, r: &CliffResults) {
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
}

/// Fine against very fine, for the fixtures' setting and for `keep`.
fn agreement_sections(md: &mut String, r: &CliffResults) {
    md.push_str(&format!(
        "\n### Fine against very fine (bisection)\n\nBar: |Δc|/c ≤ {}% (relative to the very fine c) and |ΔCR/H| ≤ {} per failure.\n",
        100.0 * COHESION_BAR,
        CREST_BAR
    ));
    for keep in [false, true] {
        let pair =
            bisection_case(&r.cases, "fine", keep).zip(bisection_case(&r.cases, "very-fine", keep));
        let fixture_pair = bisection_case(&r.cases, "fine", false).zip(bisection_case(
            &r.cases,
            "very-fine",
            false,
        ));
        let (title, table) = if keep {
            (
                "`keep` (the paper's removal)".to_string(),
                &r.agreement_keep,
            )
        } else {
            // The fine and very fine cases' setting, else that of every fixture case run.
            let setting = fixture_pair.map_or_else(
                || settings(r.cases.iter().filter(|c| !is_keep_variant(c))),
                |(f, vf)| settings([f, vf]),
            );
            let title = if setting.is_empty() {
                "Fixture setting".to_string()
            } else {
                format!("Fixture setting ({setting})")
            };
            (title, &r.agreement)
        };
        md.push_str(&format!("\n#### {title}\n\n"));
        let Some((f, vf)) = pair else {
            if r.quick {
                md.push_str("Not measured (`--quick`: the coarse mesh only).\n");
                continue;
            }
            md.push_str(if keep {
                "Not measured: the fine and very fine bisection cases with `keep` did not both complete.\n"
            } else {
                "Not measured: the fine and very fine bisection cases did not both complete.\n"
            });
            continue;
        };
        if keep && fixture_pair.is_some_and(|(a, b)| a.id == f.id && b.id == vf.id) {
            md.push_str("The fixtures already use `keep`: the same cases as the table above.\n");
            continue;
        }
        md.push_str(&format!("{} against {}.\n\n", f.id, vf.id));
        agreement_table(md, table.as_deref().unwrap_or(&[]));
    }
}

/// One fine against very fine table, PASS or MISS per failure.
fn agreement_table(md: &mut String, a: &[Agreement]) {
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

/// The limit-analysis outline after `failures` failures in the scene's frame (the scene's
/// cliff faces −x with its crest at the left end of the body's top; the limit analysis's
/// faces +x with its crest at x = 0), as the run's own reference is set up.
fn reference_profile(scene: &Scene, failures: usize) -> Result<Option<Vec<[f64; 2]>>> {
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
    let seq = reference_sequence(scene, height, crest0, failures)?.map(|s| s.0);
    Ok(seq.as_ref().and_then(|s| s.last()).map(|s| {
        s.profile
            .vertices()
            .iter()
            .map(|p| [crest0 - p[0], bottom + p[1]])
            .collect()
    }))
}

/// The position of `mesh` in [`MESHES`] (coarse first), for sorting.
fn mesh_order(mesh: &str) -> usize {
    MESHES
        .iter()
        .position(|m| m.0 == mesh)
        .unwrap_or(usize::MAX)
}

/// The colour of a mesh's series.
fn mesh_colour(mesh: &str) -> [u8; 3] {
    PALETTE[mesh_order(mesh) % PALETTE.len()]
}

/// Writes the cliff's plots, also as PNG if `png`.
pub fn write_plots(root: &Path, out: &Path, r: &CliffResults, png: bool) -> Result<()> {
    error_plots(out, r, png)?;
    // The fixtures' own bisection staircases and outlines (not the `keep` cases).
    let mut bisections: Vec<&CliffCase> = r
        .cases
        .iter()
        .filter(|c| {
            c.search == "bisection"
                && c.decrement == BISECTION_DC
                && !is_keep_variant(c)
                && !c.failures.is_empty()
        })
        .collect();
    bisections.sort_by_key(|c| mesh_order(&c.mesh));
    retreat_plot(out, r, &bisections, png)?;
    profiles_plot(root, out, &bisections, png)
}

/// Error against wall time: one series per search with the fixture's setting and one for the
/// bisection with `keep`, points = meshes.
fn error_plots(out: &Path, r: &CliffResults, png: bool) -> Result<()> {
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
        let groups = SEARCHES
            .iter()
            .map(|&(search, dc)| (search, dc, false))
            .chain([(SearchMethod::Bisection, BISECTION_DC, true)]);
        for (i, (search, dc, keep)) in groups.enumerate() {
            let mut cases: Vec<&CliffCase> = r
                .cases
                .iter()
                .filter(|c| {
                    c.search == search_name(search)
                        && c.decrement == dc
                        && is_keep_variant(c) == keep
                })
                .collect();
            cases.sort_by_key(|c| mesh_order(&c.mesh));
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
                let setting = if keep {
                    "keep (paper's removal)".to_string()
                } else {
                    settings(cases.iter().copied())
                };
                plot = plot.with_series(
                    Series::new(
                        format!(
                            "{}, Δc = {dc} Pa, {setting}, failures {which} ({})",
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
            write_figure(out.join(file), &plot, png)?;
        }
    }
    Ok(())
}

/// Fig. 8: the `bisections`' staircases and the limit-analysis sequence.
fn retreat_plot(out: &Path, r: &CliffResults, bisections: &[&CliffCase], png: bool) -> Result<()> {
    let setting = settings(bisections.iter().copied());
    let first = r
        .reference
        .as_ref()
        .and_then(|s| s.first().map(|x| x[0]))
        .or_else(|| bisections.first().map(|c| c.failures[0].cohesion_ratio));
    if let (Some(c0), Some(first)) = (r.start_cohesion_ratio, first) {
        // As the runs' own retreat.svg: start the steps at 1.5 times the first failure's level.
        let top = c0.min(1.5 * first);
        let mut plot = LinePlot::new(
            format!(
                "Uniform weathering: crest retreat (bisection, Δc = {BISECTION_DC} Pa, {setting})"
            ),
            "CR/H",
            "c/(γH)",
        );
        for c in bisections {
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
                .with_colour(mesh_colour(&c.mesh)),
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
                .with_colour(BLACK),
            );
        }
        if !plot.series.is_empty() {
            write_figure(out.join("cliff-retreat.svg"), &plot, png)?;
        }
    }
    Ok(())
}

/// Fig. 9: the `bisections`' outlines after the fourth failure and the limit analysis's.
fn profiles_plot(root: &Path, out: &Path, bisections: &[&CliffCase], png: bool) -> Result<()> {
    let setting = settings(bisections.iter().copied());
    let mut plot = LinePlot::new(
        format!("Cliff after {FAILURES} failures (bisection, Δc = {BISECTION_DC} Pa, {setting})"),
        "x (m)",
        "y (m)",
    )
    .with_equal_aspect();
    let mut fixture = None;
    let mut min_x = f64::INFINITY;
    for c in bisections {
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
                .with_colour(mesh_colour(&c.mesh))
                .closed(),
        );
        fixture.get_or_insert(c.scene.clone());
    }
    if let Some(fixture) = fixture {
        let scene = load(root, &fixture)?;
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
                Series::new("limit analysis", profile, Style::Dashed).with_colour(BLACK),
            );
        }
        write_figure(out.join("cliff-profiles.svg"), &plot, png)?;
    }
    Ok(())
}

/// The bars of the cliff checked for the exit status ([`crate::bars`]): the fine against
/// very fine agreement of each failure, in the fixture setting and with `keep`, and that
/// all [`FAILURES`] failures were in both runs. None in `--quick` (the coarse mesh only).
pub fn bars(r: &CliffResults) -> Vec<crate::bars::Bar> {
    use crate::bars::Bar;
    let mut bars = Vec::new();
    if r.quick {
        return bars;
    }
    for (label, agreement) in [
        ("fixture setting", &r.agreement),
        ("keep", &r.agreement_keep),
    ] {
        let name = |what: &str| format!("cliff fine vs very fine ({label}): {what}");
        let Some(a) = agreement else {
            bars.push(Bar::new(
                name("agreement measured, both runs complete"),
                "not measured",
                false,
            ));
            continue;
        };
        for x in a {
            bars.push(Bar::at_most(
                &name(&format!("failure {} |Δc|/c", x.index)),
                Some(x.cohesion_difference),
                COHESION_BAR,
            ));
            bars.push(Bar::at_most(
                &name(&format!("failure {} |ΔCR/H|", x.index)),
                x.crest_difference,
                CREST_BAR,
            ));
        }
        bars.push(Bar::new(
            name(&format!("failures in both runs = {FAILURES}")),
            a.len().to_string(),
            a.len() >= FAILURES,
        ));
    }
    bars
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A completed bisection case with the given failures' c/(γH) (CR/H = 0.1 each).
    fn case(id: &str, mesh: &str, resurface: &str, cohesion: &[f64]) -> CliffCase {
        CliffCase {
            id: id.into(),
            mesh: mesh.into(),
            scene: format!("uniform-weathering-{mesh}"),
            spacing: 1.0,
            particles: 100,
            triangles: 150,
            search: "bisection".into(),
            decrement: BISECTION_DC,
            resurface: resurface.into(),
            runs: 1,
            status: "completed".into(),
            stop_reason: None,
            end: Some("max-failures".into()),
            failures: cohesion
                .iter()
                .enumerate()
                .map(|(i, &c)| FailureSummary {
                    index: i + 1,
                    cohesion: c * 8e5,
                    cohesion_ratio: c,
                    crest_retreat: Some(4.0),
                    crest_retreat_ratio: Some(0.1),
                    removed_area: 10.0,
                    removed_mass: 2e4,
                    removed_particles: 10,
                    resurfaced: false,
                    resurface_area_change: 0.0,
                    particles_after: 90,
                    criterion: "displacement".into(),
                    failure_index: Some(0.02),
                    states: 1,
                    skipped_states: 0,
                    wall_time: 1.0,
                    reference: None,
                })
                .collect(),
            states: 4,
            skipped_states: 0,
            solves: 4,
            solver_iterations: 40,
            final_particles: 90,
            wall_time: 10.0,
            wall_times: vec![10.0],
            solve_time: 5.0,
            scale: None,
            reference_wall_time: None,
            max_cohesion_error_first_two: None,
            max_crest_error_first_two: None,
            max_cohesion_error: None,
            max_crest_error: None,
        }
    }

    fn cases() -> Vec<CliffCase> {
        vec![
            case("cliff-fine-bisection-100", "fine", "reseed", &[0.2, 0.1]),
            case("cliff-fine-bisection-100-keep", "fine", "keep", &[0.2, 0.1]),
            case(
                "cliff-very-fine-bisection-100",
                "very-fine",
                "reseed",
                &[0.2, 0.101],
            ),
            case(
                "cliff-very-fine-bisection-100-keep",
                "very-fine",
                "keep",
                &[0.2, 0.11],
            ),
        ]
    }

    #[test]
    fn the_fixture_bisection_is_not_the_keep_case() {
        let cases = cases();
        assert_eq!(keep_case_id("fine"), "cliff-fine-bisection-100-keep");
        let fixture = bisection_case(&cases, "fine", false).unwrap();
        assert_eq!(fixture.id, "cliff-fine-bisection-100");
        assert!(!is_keep_variant(fixture));
        let keep = bisection_case(&cases, "fine", true).unwrap();
        assert_eq!(keep.id, "cliff-fine-bisection-100-keep");
        assert!(is_keep_variant(keep));
        // A fixture that already keeps stands for the keep case.
        let mut kept = cases[..1].to_vec();
        kept[0].resurface = "keep".into();
        assert_eq!(
            bisection_case(&kept, "fine", true).unwrap().id,
            "cliff-fine-bisection-100"
        );
    }

    #[test]
    fn both_agreements_are_reported() {
        let cases = cases();
        let a = agreement(&cases, false).unwrap();
        let k = agreement(&cases, true).unwrap();
        assert!(a[1].cohesion_pass, "1% passes the 2% bar");
        assert!(!k[1].cohesion_pass, "9% misses it");
        let r = CliffResults {
            height: Some(40.0),
            gamma_h: Some(8.0e5),
            start_cohesion_ratio: Some(0.625),
            reference: None,
            cases,
            skipped: Vec::new(),
            quick: false,
            agreement: Some(a),
            agreement_keep: Some(k),
            agreement_bars: [COHESION_BAR, CREST_BAR],
        };
        let md = report_section(&r, 1);
        assert!(md.contains("#### Fixture setting (reseed)"), "{md}");
        assert!(md.contains("#### `keep` (the paper's removal)"), "{md}");
        assert!(
            md.contains("cliff-fine-bisection-100-keep against cliff-very-fine-bisection-100-keep")
        );
        assert!(md.contains(
            "| cliff-fine-bisection-100-keep | fine | 150 | 100 | bisection | 100 | keep |"
        ));
        assert_eq!(md.matches("| 2 | 0.1000 |").count(), 2);

        // The exit status's bars: the 9% of the `keep` case's failure 2 fails, by name.
        let failed: Vec<String> = bars(&r)
            .into_iter()
            .filter(|b| !b.pass)
            .map(|b| b.to_string())
            .collect();
        assert!(
            failed.iter().any(|b| b.starts_with(
                "cliff fine vs very fine (keep): failure 2 |Δc|/c ≤ 0.02: measured 0.09"
            )),
            "{failed:#?}"
        );
        assert!(
            !failed
                .iter()
                .any(|b| b.contains("(fixture setting): failure 2 |Δc|/c ≤")),
            "{failed:#?}"
        );
        let quick = CliffResults { quick: true, ..r };
        assert!(bars(&quick).is_empty());
    }
}
