//! `cargo xtask bench-suite`: every benchmark at several accuracy levels, with the error
//! against its reference and the wall time it cost.
//!
//! Writes `target/bench-suite/report.md`, `results.json` and SVG plots. Wall times are the
//! median of `--repeat` runs (default 3), one case at a time so that cases do not compete for
//! the two cores. The uniformly weathering cliff ([`crate::cliff`]) runs each case once (the
//! coarse bisection `--repeat` times).
//!
//! The options ([`Options`], `cargo xtask bench-suite --help`) leave parts out
//! (`--skip-…`), shrink them all (`--quick`) or size one part; docs/benchmarks.md says what
//! each part runs and what it costs.
//!
//! The exit status is 0 exactly when every bar the suite checks holds ([`crate::bars`]): the
//! solvers', section 6's, the cliff's and the front's acceptance bars (the last two not in
//! `--quick`), each `#[ignore]`d test and the bars it reports as missed (its `bar: … MISSED`
//! lines), the bad-input tests and the fuzz targets. On a failure the error lists each
//! failed bar by name with its measured value, after the whole report has been written.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;
use talus_scenarios::output::{LinePlot, PALETTE, Series, Style, read_csv, write_figure};
use talus_scenarios::run::{BenchmarkSummary, Existing, RunOptions, Summary, run};
use talus_scenarios::scene::Scene;

use crate::backends;
use crate::cliff::{self, CliffOptions, CliffResults};
use crate::column;
use crate::evolution;
use crate::front::{self, FrontOptions, FrontResults};
use crate::region;
use crate::reliability;
use crate::solver;
use crate::solver_runs;

pub use crate::bars::Bar;

/// One measured case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// The benchmark group.
    pub group: String,
    /// The case's identifier (also its folder under `cases/`).
    pub id: String,
    /// The fixture scene it starts from.
    pub scene: String,
    /// Particle spacing h (m).
    pub spacing: f64,
    /// Time step Δt (s).
    pub dt: f64,
    /// θ2 of the θ-method.
    pub theta2: f64,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Cone programs solved.
    pub solves: u64,
    /// Interior-point iterations.
    pub solver_iterations: u64,
    /// Median wall time of the runs (s).
    pub wall_time: f64,
    /// Every run's wall time (s).
    pub wall_times: Vec<f64>,
    /// Median time in the solver (s).
    pub solve_time: f64,
    /// The computed slide at the end (m).
    pub slide: f64,
    /// The analytical slide at the end (m).
    pub reference: f64,
    /// |slide − reference| (m).
    pub absolute_error: f64,
    /// |slide − reference| / reference, absent for a sticking block.
    pub relative_error: Option<f64>,
    /// Deepest penetration of the plane (m).
    pub max_penetration: f64,
    /// Steps of the first run that needed Δt halved.
    pub retried_steps: u64,
    /// Solves of the first run that the structured backend handed to Clarabel.
    pub solver_fallbacks: u64,
}

/// The options of `cargo xtask bench-suite` (see the module documentation).
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Runs per case; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = positive)]
    repeat: usize,
    /// Fewer sliding-block spacings, one run each, the cliff's coarse mesh only.
    #[arg(long)]
    quick: bool,
    /// Leaves out the uniformly weathering cliff.
    #[arg(long)]
    skip_cliff: bool,
    /// Adds the very fine stepping cases of the cliff (hours).
    #[arg(long)]
    cliff_very_fine_stepping: bool,
    /// Leaves out the `#[ignore]`d tests.
    #[arg(long)]
    skip_ignored: bool,
    /// Leaves out the weathering front.
    #[arg(long)]
    skip_front: bool,
    /// The front's three κ on the coarse mesh for the full 16 s.
    #[arg(long)]
    front_coarse: bool,
    /// Reads a front case's completed earlier run from its folder instead of running it.
    #[arg(long)]
    front_reuse: bool,
    /// Front cases run at once.
    #[arg(long, default_value_t = 1, value_parser = positive)]
    front_jobs: usize,
    /// Runs of the fine κ = 1.0 front case held against the cost goal (their median).
    #[arg(long, default_value_t = 1, value_parser = positive)]
    front_cost_runs: usize,
    /// Leaves out the two cone-solver backends side by side.
    #[arg(long)]
    skip_solver: bool,
    /// Leaves out the one run of each kind on Clarabel (and the column on Clarabel).
    #[arg(long)]
    skip_backends: bool,
    /// Leaves out the section-6 cliff run to the end of its evolution.
    #[arg(long)]
    skip_evolution: bool,
    /// Leaves out the granular-column convergence study (`column-bench`).
    #[arg(long)]
    skip_column: bool,
    /// Leaves out the active region against the whole program (`region-bench`).
    #[arg(long)]
    skip_region: bool,
    /// The column study's resolutions h0/N (`column-bench --resolutions`; h0/80 takes hours).
    #[arg(long, value_delimiter = ',', default_values_t = vec![20, 40])]
    column_resolutions: Vec<u32>,
    /// The cases of the section-6 cliff to the end of its evolution; with `--quick`, the
    /// 2.5 m mesh to WF/H = 0.1 unless `--evolution-until` says otherwise.
    #[command(flatten)]
    evolution: evolution::EvolutionOptions,
    /// Also writes the suite's plots as PNG.
    #[arg(long)]
    png: bool,
    /// Seconds each fuzz target runs for the reliability table (0: none).
    #[arg(long, default_value_t = 30.0)]
    fuzz_time: f64,
    /// Leaves out the bad-input tests of the reliability table.
    #[arg(long)]
    skip_bad_inputs: bool,
}

/// A positive count.
fn positive(value: &str) -> Result<usize, String> {
    match value.parse::<usize>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!("needs a positive number, got {value}")),
    }
}

/// The fixture scene `fixtures/scenes/{name}.toml`.
pub(crate) fn load(root: &Path, name: &str) -> Result<Scene> {
    let path = root.join("fixtures/scenes").join(format!("{name}.toml"));
    Scene::from_file(&path).with_context(|| format!("loading {}", path.display()))
}

/// The options of a bench run into `dir`: it replaces its own earlier run, shows no
/// progress, writes no frames, and its plots if `plots`.
pub(crate) fn case_options(dir: impl Into<PathBuf>, plots: bool) -> RunOptions {
    let mut options = RunOptions::new(dir);
    options.existing = Existing::Replace;
    options.progress = false;
    options.frames = false;
    options.plots = plots;
    options
}

/// The median of `v` (the mean of the middle two for an even count).
pub(crate) fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Runs one case `repeat` times and measures it.
fn measure(
    group: &str,
    id: &str,
    fixture: &str,
    scene: &Scene,
    out: &Path,
    repeat: usize,
) -> Result<CaseResult> {
    let dir = out.join("cases").join(id);
    let mut summaries: Vec<Summary> = Vec::new();
    for r in 0..repeat {
        let options = case_options(&dir, r == 0);
        let s = run(scene, &options).with_context(|| format!("running case {id}"))?;
        summaries.push(s);
    }
    let walls: Vec<f64> = summaries.iter().map(|s| s.wall_time).collect();
    let solves: Vec<f64> = summaries.iter().map(|s| s.solve_time).collect();
    let s = &summaries[0];
    let Some(BenchmarkSummary::SlidingBlock {
        reference_slide,
        slide,
        absolute_error,
        relative_error,
        max_penetration,
        ..
    }) = s.benchmark.clone()
    else {
        bail!("case {id}: the scene has no sliding-block benchmark");
    };
    let result = CaseResult {
        group: group.into(),
        id: id.into(),
        scene: fixture.into(),
        spacing: scene.bodies[0].spacing,
        dt: scene.time.dt,
        theta2: scene.time.theta2,
        particles: s.particles,
        steps: s.steps,
        solves: s.solves,
        solver_iterations: s.solver_iterations,
        wall_time: median(&walls),
        wall_times: walls,
        solve_time: median(&solves),
        slide,
        reference: reference_slide,
        absolute_error,
        relative_error,
        max_penetration,
        retried_steps: s.retried_steps,
        solver_fallbacks: s.solver_fallbacks,
    };
    eprintln!(
        "  {id}: {} particles, {} steps, error {:.3e} m, {:.2} s",
        result.particles, result.steps, result.absolute_error, result.wall_time
    );
    Ok(result)
}

/// The six sliding-block cases of the paper (fig. 4(b)).
const SIX: [&str; 6] = [
    "sliding-block-45-c0",
    "sliding-block-45-c1",
    "sliding-block-45-c10",
    "sliding-block-60-c0",
    "sliding-block-60-c1",
    "sliding-block-60-c10",
];

/// The mesh spacings of the accuracy sweep (m).
fn sweep_spacings(quick: bool) -> &'static [f64] {
    if quick {
        &[0.25, 0.125]
    } else {
        &[0.25, 0.125, 0.0625]
    }
}

/// The sliding-block cases: the paper's six, then accuracy against cost over `spacings` × Δt
/// and θ2 = ½, each measured `repeat` times.
fn sliding_block_cases(
    root: &Path,
    out: &Path,
    spacings: &[f64],
    repeat: usize,
) -> Result<Vec<CaseResult>> {
    let mut results = Vec::new();
    // 1. The six sliding-block cases of the paper (fig. 4(b)) at their fixture settings.
    eprintln!("sliding block, the paper's six cases");
    for name in SIX {
        let scene = load(root, name)?;
        results.push(measure("paper", name, name, &scene, out, repeat)?);
    }

    // 2. Accuracy against cost: three spacings × three Δt on the 45°, c = 0 case (θ2 = 1).
    eprintln!("sliding block 45° c = 0: mesh spacing × Δt");
    let dts = [0.02, 0.01, 0.005];
    for &h in spacings {
        for &dt in &dts {
            let mut scene = load(root, "sliding-block-45-c0")?;
            scene.bodies[0].spacing = h;
            scene.time.dt = dt;
            let id = format!("sweep-h{h}-dt{dt}");
            results.push(measure(
                "sweep",
                &id,
                "sliding-block-45-c0",
                &scene,
                out,
                repeat,
            )?);
        }
    }

    // 3. The time discretisation: θ2 = ½ removes the O(Δt) error of θ2 = 1.
    eprintln!("sliding block 45° c = 0: θ2 = ½");
    for &dt in &dts {
        let mut scene = load(root, "sliding-block-45-c0")?;
        scene.time.dt = dt;
        scene.time.theta2 = 0.5;
        let id = format!("theta-half-dt{dt}");
        results.push(measure(
            "theta",
            &id,
            "sliding-block-45-c0",
            &scene,
            out,
            repeat,
        )?);
    }
    Ok(results)
}

/// `part`'s result, or `None` (said on the terminal) when the option `flag` skips `what`.
fn unless_skipped<T>(
    skip: bool,
    what: &str,
    flag: &str,
    part: impl FnOnce() -> Result<T>,
) -> Result<Option<T>> {
    if skip {
        eprintln!("{what}: skipped ({flag})");
        return Ok(None);
    }
    part().map(Some)
}

/// The two cone-solver backends side by side.
#[derive(Serialize)]
struct SolverResults {
    /// The section-5 cliff's first program from 800 to 31,000 particles.
    programs: Vec<solver::ProgramTiming>,
    /// The section-6 front's first dynamic steps, every solve of the run.
    runs: Vec<solver_runs::RunTiming>,
    /// The speed bars (on the runs), then the agreement bars (on the programs).
    #[serde(skip)]
    bars: Vec<Bar>,
}

/// The parts of the suite after the sliding block, each absent if skipped.
struct Measured {
    /// The solvers' first programs, their solves in a run, and the bars of both.
    solver: Option<SolverResults>,
    cliff: Option<CliffResults>,
    front: Option<FrontResults>,
    evolution: Option<evolution::Results>,
    /// The granular-column study's bars.
    column: Option<Vec<Bar>>,
    /// The active region's section of the report.
    region: Option<String>,
    /// One run of each kind on both backends, and the fine bisection's speed.
    backends: Option<backends::Backends>,
    /// The ignored tests' output and whether they all passed.
    ignored: Option<(String, bool)>,
}

/// The suite: measure every part, write the report and `results.json`, hold every bar, then
/// draw the plots.
pub fn bench_suite(root: &Path, options: &Options) -> Result<()> {
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let repeat = if options.quick { 1 } else { options.repeat };
    let spacings = sweep_spacings(options.quick);
    let results = sliding_block_cases(root, &out, spacings, repeat)?;
    let m = measure_parts(root, &out, options, repeat)?;
    write_sections(&out, &results, &m, repeat)?;
    // 8. Reliability (the bad-input tests, a short fuzz run), and every bar checked.
    let earlier: Vec<Bar> = (m.solver.iter().flat_map(|s| s.bars.iter()))
        .chain(m.evolution.iter().flat_map(|e| e.bars.iter()))
        .chain(m.column.iter().flatten())
        .cloned()
        .chain(m.backends.iter().flat_map(backends::bars))
        .collect();
    let bars = reliability_and_bars(
        root,
        &out,
        options,
        &results,
        earlier,
        (m.cliff.as_ref(), m.front.as_ref()),
        m.ignored.as_ref(),
    )?;
    write_all_plots(root, &out, &results, &m, spacings, options.png)?;
    println!("bench suite written to {}", out.display());
    crate::bars::verdict(&bars)
}

/// The two cone-solver backends: on the isolated first programs and on the solves of a run,
/// with the bars of both.
fn solvers(root: &Path, out: &Path, repeat: usize) -> Result<SolverResults> {
    eprintln!("cone solvers side by side");
    let programs = solver::default_series(root, repeat)?;
    eprintln!("cone solvers in a run");
    let runs = solver_runs::front_series(root, out, repeat)?;
    let mut bars = solver_runs::bars(&runs);
    bars.extend(solver_runs::accuracy_bars(&runs));
    bars.extend(solver::bars(&programs));
    Ok(SolverResults {
        programs,
        runs,
        bars,
    })
}

/// Section 6's supporting studies, each unless its option skips it: the granular column at
/// several spacings (the scree rests on such flow) and the active region against the whole
/// program.
fn granular_and_region(
    root: &Path,
    options: &Options,
) -> Result<(Option<Vec<Bar>>, Option<String>)> {
    // 6b. The granular column collapse at several spacings (the scree rests on such flow).
    let column = unless_skipped(
        options.skip_column,
        "the granular-column convergence study",
        "--skip-column",
        || {
            let resolutions = if options.quick {
                vec![10, 20]
            } else {
                options.column_resolutions.clone()
            };
            column::run_study(root, &column::Options::at_resolutions(resolutions)?)
        },
    )?;

    // 6d. The active region of dynamic steps against the whole program.
    let region = unless_skipped(
        options.skip_region,
        "the active region against the whole program",
        "--skip-region",
        || region::suite_section(root, options.quick),
    )?;
    Ok((column, region))
}

/// Runs the parts after the sliding block, each unless its option skips it.
fn measure_parts(root: &Path, out: &Path, options: &Options, repeat: usize) -> Result<Measured> {
    let out = out.to_path_buf();
    // The two cone-solver backends on the section-5 cliff's first step, 800 to 31,000
    // particles.
    let solver = unless_skipped(options.skip_solver, "cone solvers", "--skip-solver", || {
        solvers(root, &out, repeat)
    })?;

    // 4. The uniformly weathering cliff (paper section 5): mesh × search, four failures.
    let cliff = unless_skipped(
        options.skip_cliff,
        "uniform-weathering cliff",
        "--skip-cliff",
        || {
            cliff::run_cliff(
                root,
                &out,
                &CliffOptions {
                    repeat,
                    quick: options.quick,
                    very_fine_stepping: options.cliff_very_fine_stepping,
                },
            )
        },
    )?;

    // 5. The weathering front (paper section 6): three κ, the debris staying.
    let front = unless_skipped(
        options.skip_front,
        "weathering front",
        "--skip-front",
        || {
            front::run_front(
                root,
                &out,
                &FrontOptions {
                    quick: options.quick,
                    coarse: options.front_coarse,
                    reuse: options.front_reuse,
                    jobs: options.front_jobs,
                    cost_runs: options.front_cost_runs,
                },
            )
        },
    )?;

    // 6. The same cliff to the end of its evolution, paused and event clocks.
    let evolution = unless_skipped(
        options.skip_evolution,
        "section 6 to the end of the evolution",
        "--skip-evolution",
        || {
            let mut cases = options.evolution.clone();
            if options.quick {
                cases.meshes = vec![2.5];
                cases.until = cases.until.or(Some(0.1));
            }
            evolution::run_evolution(root, &out, &cases)
        },
    )?;

    let (column, region) = granular_and_region(root, options)?;

    // 6c. One run of each kind on Clarabel too, and the column on Clarabel at its coarsest
    // resolution (`column-clarabel.md`; its bars are not the suite's).
    let backends = unless_skipped(
        options.skip_backends,
        "one run of each kind on Clarabel",
        "--skip-backends",
        || {
            let coarsest = if options.quick {
                10
            } else {
                *options.column_resolutions.iter().min().unwrap_or(&20)
            };
            backends::run_all(root, &out, coarsest, repeat)
        },
    )?;

    // 7. The long tests kept out of the default suite (`#[ignore]`), in release.
    let ignored = unless_skipped(
        options.skip_ignored,
        "the ignored (long) tests",
        "--skip-ignored",
        || {
            eprintln!("the ignored (long) tests");
            run_ignored_tests(root)
        },
    )?;
    Ok(Measured {
        solver,
        cliff,
        front,
        evolution,
        column,
        region,
        backends,
        ignored,
    })
}

/// `results.json` and the report's sections of every part (the skipped ones say so).
fn write_sections(out: &Path, results: &[CaseResult], m: &Measured, repeat: usize) -> Result<()> {
    let parts = Parts {
        solver: m.solver.as_ref(),
        cliff: m.cliff.as_ref(),
        front: m.front.as_ref(),
        evolution: m.evolution.as_ref(),
        backends: m.backends.as_ref(),
    };
    write_results(out, results, &parts)?;
    write_report(out, results, repeat)?;
    match &m.solver {
        Some(s) => {
            append(out, &solver::report_section(&s.programs, &s.bars))?;
            append(out, &solver_runs::report_section(&s.runs))?;
        }
        None => append(out, "\n## Cone solvers\n\nNot run (`--skip-solver`).\n")?,
    }
    if let Some(cliff) = &m.cliff {
        append(out, &cliff::report_section(cliff, repeat))?;
    }
    match &m.front {
        Some(front) => append(out, &front::report_section(front))?,
        None => append(
            out,
            "\n## Weathering front, transport-limited (paper section 6)\n\nNot run (`--skip-front`).\n",
        )?,
    }
    match &m.evolution {
        Some(e) => append(out, &evolution::report_section(e))?,
        None => append(
            out,
            "\n## Section 6 to the end of the evolution\n\nNot run (`--skip-evolution`).\n",
        )?,
    }
    match &m.column {
        Some(bars) => append(out, &column_section(bars))?,
        None => append(
            out,
            "\n## Granular column convergence\n\nNot run (`--skip-column`).\n",
        )?,
    }
    match &m.region {
        Some(section) => append(out, section)?,
        None => append(
            out,
            "\n## The active region of dynamic steps\n\nNot run (`--skip-region`).\n",
        )?,
    }
    match &m.backends {
        Some(runs) => append(out, &backends::section(runs))?,
        None => append(
            out,
            "\n## Clarabel on each kind of run\n\nNot run (`--skip-backends`).\n",
        )?,
    }
    match &m.ignored {
        Some((text, ok)) => append_ignored(out, text, *ok),
        None => append(
            out,
            "\n## Long tests (`#[ignore]`, release)\n\nNot run (`--skip-ignored`).\n",
        ),
    }
}

/// The report's section of the granular-column study: its bars, the tables in `column.md`.
fn column_section(bars: &[Bar]) -> String {
    let mut md = String::from(
        "\n## Granular column convergence\n\nA cohesionless column against a smooth wall on a \
         rough base, collapsed at several spacings (`cargo xtask column-bench`; the runs, the \
         changes and the observed order are in `column.md`).\n\n| bar | measured | |\n|---|---|---|\n",
    );
    for b in bars {
        let mark = if b.pass { "holds" } else { "**missed**" };
        md.push_str(&format!("| {} | {} | {mark} |\n", b.name, b.measured));
    }
    md
}

/// Every part's plots (SVG, and PNG too if `png`).
fn write_all_plots(
    root: &Path,
    out: &Path,
    results: &[CaseResult],
    m: &Measured,
    spacings: &[f64],
    png: bool,
) -> Result<()> {
    write_plots(out, results, &SIX, spacings, png)?;
    if let Some(cliff) = &m.cliff {
        cliff::write_plots(root, out, cliff, png)?;
    }
    if let Some(front) = &m.front {
        front::write_plots(out, front, png)?;
    }
    if let Some(e) = &m.evolution {
        evolution::write_plots(out, e, png)?;
    }
    if let Some(s) = &m.solver {
        write_figure(out.join("solver.svg"), &solver::plot(&s.programs), png)?;
    }
    Ok(())
}

/// Runs the reliability parts (the bad-input tests, a short fuzz run), appends the
/// reliability table and the table of every bar to the report, and gives the bars:
/// `earlier` (the solvers' and section 6's), then those of the cliff, the front, the
/// ignored tests and the reliability parts.
fn reliability_and_bars(
    root: &Path,
    out: &Path,
    options: &Options,
    results: &[CaseResult],
    mut bars: Vec<Bar>,
    (cliff, front): (Option<&CliffResults>, Option<&FrontResults>),
    ignored: Option<&(String, bool)>,
) -> Result<Vec<Bar>> {
    let bad = unless_skipped(
        options.skip_bad_inputs,
        "the bad-input tests",
        "--skip-bad-inputs",
        || {
            eprintln!("the bad-input tests");
            reliability::bad_inputs(root)
        },
    )?;
    let fuzz = unless_skipped(
        !(options.fuzz_time > 0.0),
        "fuzzing",
        "--fuzz-time 0",
        || {
            eprintln!("fuzzing");
            reliability::fuzz_run(root, options.fuzz_time)
        },
    )?;
    bars.extend(cliff.map(cliff::bars).unwrap_or_default());
    bars.extend(front.map(front::bars).unwrap_or_default());
    if let Some((text, ok)) = ignored {
        bars.extend(ignored_bars(text));
        bars.extend(crate::bars::ignored_tests(text, *ok));
    }
    let stopped = cliff
        .iter()
        .flat_map(|c| &c.cases)
        .filter(|c| c.status != "completed")
        .count()
        + front
            .iter()
            .flat_map(|f| &f.cases)
            .filter(|c| c.status != "completed")
            .count();
    let non_converged = reliability::NonConverged {
        runs: results.len(),
        steps: results.iter().map(|r| r.steps).sum(),
        retried_steps: results.iter().map(|r| r.retried_steps).sum(),
        solver_fallbacks: results.iter().map(|r| r.solver_fallbacks).sum(),
        stopped_runs: stopped,
    };
    let history = crate::fuzz::History::read(&root.join("target/fuzz"))?;
    let (section, reliability_bars) = reliability::section(
        bad.as_ref(),
        fuzz.as_deref(),
        &history,
        reliability::kills_survived(root),
        &non_converged,
    );
    append(out, &section)?;
    bars.extend(reliability_bars);
    append(out, &crate::bars::report_section(&bars))?;
    Ok(bars)
}

/// The bars the long tests measured: their `bar: WHAT: MEASURED against ±LIMIT: held` or
/// `… MISSED` lines (a test prints one for each bar whose miss it does not assert: a measured
/// miss that the report carries).
fn ignored_bars(text: &str) -> Vec<Bar> {
    text.lines()
        .filter_map(|l| l.strip_prefix("bar: "))
        .filter_map(|l| {
            let (rest, verdict) = l.rsplit_once(": ")?;
            let (name, measured) = rest.rsplit_once(": ")?;
            Some(Bar::new(name, measured, verdict == "held"))
        })
        .collect()
}

/// The parts of `results.json` after the sliding block, each absent if skipped.
#[derive(Serialize)]
struct Parts<'a> {
    solver: Option<&'a SolverResults>,
    cliff: Option<&'a CliffResults>,
    front: Option<&'a FrontResults>,
    evolution: Option<&'a evolution::Results>,
    backends: Option<&'a backends::Backends>,
}

/// `results.json`: the sliding-block cases, then the cliff's, the weathering front's, the
/// evolution's and the runs on both backends.
#[derive(Serialize)]
struct Results<'a> {
    sliding_block: &'a [CaseResult],
    #[serde(flatten)]
    parts: &'a Parts<'a>,
}

fn write_results(out: &Path, results: &[CaseResult], parts: &Parts<'_>) -> Result<()> {
    let path = out.join("results.json");
    let text = serde_json::to_string_pretty(&Results {
        sliding_block: results,
        parts,
    })?;
    std::fs::write(&path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

fn write_report(out: &Path, results: &[CaseResult], repeat: usize) -> Result<()> {
    let mut md = String::new();
    md.push_str("# talus bench suite\n\n");
    md.push_str(&format!(
        "Wall times are medians of {repeat} run(s), one case at a time, release build.\n\n"
    ));
    md.push_str("## Sliding block (paper section 4)\n\n");
    md.push_str(
        "S = ½ (g sin β − g cos β tan φ − cA/m) t² at t = 2 s; a sticking block has S = 0.\n\n",
    );
    md.push_str("| case | h (m) | Δt (s) | θ2 | particles | steps | solves | iterations | S (m) | computed (m) | error | wall (s) | solver (s) |\n");
    md.push_str(
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in results {
        let err = match r.relative_error {
            Some(e) => format!("{:.3}%", 100.0 * e),
            None => format!("{:.2e} m", r.absolute_error),
        };
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {} | {:.2} | {:.2} |\n",
            r.id,
            r.spacing,
            r.dt,
            r.theta2,
            r.particles,
            r.steps,
            r.solves,
            r.solver_iterations,
            r.reference,
            r.slide,
            err,
            r.wall_time,
            r.solve_time
        ));
    }
    // The observed order of convergence in Δt for θ2 = 1 at the coarsest spacing.
    let order = |group: &str, h: Option<f64>| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = results
            .iter()
            .filter(|r| r.group == group && h.is_none_or(|h| r.spacing == h))
            .map(|r| (r.dt, r.relative_error.unwrap_or(f64::NAN)))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    md.push_str("\n## Order of convergence in Δt\n\n");
    for (label, pts) in [
        ("θ2 = 1, h = 0.25", order("sweep", Some(0.25))),
        ("θ2 = ½, h = 0.25", order("theta", None)),
    ] {
        let mut line = format!("- {label}: errors");
        for (dt, e) in &pts {
            line.push_str(&format!(" {:.3e} (Δt = {dt})", e));
        }
        let rates: Vec<String> = pts
            .windows(2)
            .map(|w| format!("{:.2}", (w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln()))
            .collect();
        line.push_str(&format!("; observed orders {}\n", rates.join(", ")));
        md.push_str(&line);
    }
    md.push_str("\nPlots: `sliding_block.svg` (fig. 4(b)), `error_vs_wall_time.svg`, `dt_convergence.svg`.\n");
    let path = out.join("report.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))
}

fn write_plots(
    out: &Path,
    results: &[CaseResult],
    six: &[&str],
    spacings: &[f64],
    png: bool,
) -> Result<()> {
    // Fig. 4(b): slide against time, numerical and analytical, for the six cases.
    let mut fig = LinePlot::new(
        "Sliding block: N-PFEM (lines) and analytical (dashed)",
        "t (s)",
        "slide distance (m)",
    );
    for (i, name) in six.iter().enumerate() {
        let table = read_csv(case_dir(out, name).join("series.csv"))?;
        let t = table.column("t").context("series has t")?;
        let s = table
            .column("slide_distance")
            .context("series has slide_distance")?;
        let a = table
            .column("slide_reference")
            .context("series has slide_reference")?;
        let colour = PALETTE[i % PALETTE.len()];
        // "sliding-block-45-c10" → "45°, c = 10 kPa".
        let rest = name.trim_start_matches("sliding-block-");
        let (beta, c) = rest.split_once("-c").unwrap_or((rest, "?"));
        let label = format!("{beta}°, c = {c} kPa");
        fig = fig
            .with_series(Series::new(label, zip(t, s), Style::Line).with_colour(colour))
            .with_series(Series::new("", zip(t, a), Style::Dashed).with_colour(colour));
    }
    write_figure(out.join("sliding_block.svg"), &fig, png)?;

    // Error against wall time, one series per spacing.
    let mut cost = LinePlot::new(
        "Sliding block 45°, c = 0: error against wall time",
        "wall time (s)",
        "relative error of S at 2 s",
    );
    cost.log_x = true;
    cost.log_y = true;
    for &h in spacings {
        let pts: Vec<[f64; 2]> = results
            .iter()
            .filter(|r| r.group == "sweep" && r.spacing == h)
            .map(|r| [r.wall_time, r.relative_error.unwrap_or(f64::NAN)])
            .collect();
        cost = cost.with_series(Series::new(format!("h = {h} m"), pts, Style::Markers));
    }
    write_figure(out.join("error_vs_wall_time.svg"), &cost, png)?;

    // Error against Δt for θ2 = 1 and ½.
    let mut conv = LinePlot::new(
        "Sliding block 45°, c = 0: error against Δt",
        "Δt (s)",
        "relative error of S at 2 s",
    );
    conv.log_x = true;
    conv.log_y = true;
    for (label, group, h) in [("θ2 = 1", "sweep", 0.25), ("θ2 = ½", "theta", 0.25)] {
        let mut pts: Vec<[f64; 2]> = results
            .iter()
            .filter(|r| r.group == group && r.spacing == h)
            .map(|r| [r.dt, r.relative_error.unwrap_or(f64::NAN)])
            .collect();
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        conv = conv.with_series(Series::new(label, pts, Style::Line));
    }
    // The θ = 1 discretisation error Δt/t alone, for reference.
    conv = conv.with_series(Series::new(
        "Δt / t",
        vec![[0.005, 0.0025], [0.02, 0.01]],
        Style::Dashed,
    ));
    write_figure(out.join("dt_convergence.svg"), &conv, png)?;
    Ok(())
}

fn case_dir(out: &Path, id: &str) -> PathBuf {
    out.join("cases").join(id)
}

fn zip(x: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    x.iter().zip(y).map(|(&a, &b)| [a, b]).collect()
}

/// Runs cargo with `args` in `root` (`what` names the run in an error): its standard output
/// and error together, and whether it succeeded; the output is also printed on a failure.
pub(crate) fn cargo_output(root: &Path, args: &[&str], what: &str) -> Result<(String, bool)> {
    let output = std::process::Command::new(std::env::var("CARGO").unwrap_or("cargo".into()))
        .args(args)
        .current_dir(root)
        .output()
        .with_context(|| format!("running {what}"))?;
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    if !output.status.success() {
        eprintln!("{text}");
    }
    Ok((text, output.status.success()))
}

/// Runs the `#[ignore]`d tests in release, then the hard cases of
/// `crates/pfem/tests/large_deformation.rs` for the `bar:` lines they print: their output
/// and whether they all passed (a failure is reported, after the rest of the suite has been
/// written).
fn run_ignored_tests(root: &Path) -> Result<(String, bool)> {
    let cargo = |args: &[&str]| cargo_output(root, args, "the ignored tests");
    let (ignored, ok) = cargo(&[
        "test",
        "--release",
        "--workspace",
        "--exclude",
        "xtask",
        "--",
        "--ignored",
        "--nocapture",
    ])?;
    // The hard cases' own `bar:` lines (the remeshing's energy, the heaps' symmetry), which
    // the default suite's tests print.
    let (hard, hard_ok) = cargo(&[
        "test",
        "--release",
        "-p",
        "talus-pfem",
        "--test",
        "large_deformation",
        "--",
        "--nocapture",
    ])?;
    Ok((ignored + &hard, ok && hard_ok))
}

/// Appends `text` to the report.
fn append(out: &Path, text: &str) -> Result<()> {
    let path = out.join("report.md");
    let mut md = std::fs::read_to_string(&path)?;
    md.push_str(text);
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))
}

/// Appends what the ignored tests measured (their `eprintln!` lines and results) to the
/// report.
fn append_ignored(out: &Path, text: &str, ok: bool) -> Result<()> {
    let path = out.join("report.md");
    let mut md = std::fs::read_to_string(&path)?;
    md.push_str("\n## Long tests (`#[ignore]`, release)\n\n");
    if !ok {
        md.push_str(
            "**Some of these tests FAILED** (see `test ... FAILED` and the panics below).\n\n",
        );
    }
    let missed: Vec<String> = ignored_bars(text)
        .into_iter()
        .filter(|b| !b.pass)
        .map(|b| format!("{}: {}", b.name, b.measured))
        .collect();
    if !missed.is_empty() {
        md.push_str(&format!(
            "**Bars missed** (measured, reported here and not asserted by the tests): {}.\n\n",
            missed.join("; ")
        ));
    }
    md.push_str(&test_bars_table(&ignored_bars(text)));
    md.push_str("```text\n");
    for line in text.lines() {
        let keep = line.starts_with("test ") && !line.contains("... ignored")
            || line.starts_with("h = ")
            || line.starts_with("bar: ")
            || line.contains("γH/c")
            || line.contains("c/(γH)")
            || line.contains("panicked")
            || line.contains("wall");
        if keep {
            md.push_str(line);
            md.push('\n');
        }
    }
    md.push_str("```\n");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))
}

/// The long tests' bars ([`ignored_bars`]) as a table of the report, met and missed; empty
/// when there are none.
fn test_bars_table(bars: &[Bar]) -> String {
    if bars.is_empty() {
        return String::new();
    }
    let missed = bars.iter().filter(|b| !b.pass).count();
    let mut md = format!(
        "### Bars measured by tests\n\nBars that a test measures and reports instead of \
         asserting (the test holds what it can; the cause of a miss is given): {missed} of {} \
         missed.\n\n| bar | verdict | measured |\n| --- | --- | --- |\n",
        bars.len()
    );
    for b in bars {
        let verdict = if b.pass { "met" } else { "**missed**" };
        md.push_str(&format!("| {} | {verdict} | {} |\n", b.name, b.measured));
    }
    md.push('\n');
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_long_tests_bars_become_rows_of_a_table() {
        let text = "test a ... ok\n\
                    bar: heap at rest by t = 3 s, Davis: 5.1 m/s at 3 s (no dissipation): MISSED\n\
                    noise\n\
                    bar: heap at rest by t = 3 s, lagged: 0.04 m/s at 3 s (at rest from 2.98 s): held\n";
        let md = test_bars_table(&ignored_bars(text));
        assert!(md.contains("1 of 2 missed"), "{md}");
        assert!(
            md.contains(
                "| heap at rest by t = 3 s, Davis | **missed** | 5.1 m/s at 3 s (no dissipation) |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| heap at rest by t = 3 s, lagged | met | 0.04 m/s"),
            "{md}"
        );
        assert_eq!(test_bars_table(&[]), "");
    }

    fn parse(a: &[&str]) -> Result<Options, clap::Error> {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            options: Options,
        }
        let all = std::iter::once("bench-suite").chain(a.iter().copied());
        <Cli as clap::Parser>::try_parse_from(all).map(|c| c.options)
    }

    #[test]
    fn the_long_tests_bars_are_their_bar_lines() {
        let text = "test a ... ok\nbar: fine failure 3 c/(γH) against LA face: +0.0100 against ±0.1: held\n\
                    bar: fine failure 4 CR/H against LA face: +0.0850 against ±0.08: MISSED\n\
                    fine: wall 1 s; bars missed: [\"MISSED\"]\n";
        let bars = ignored_bars(text);
        assert_eq!(bars.len(), 2);
        assert!(bars[0].pass && !bars[1].pass);
        assert_eq!(bars[1].name, "fine failure 4 CR/H against LA face");
        assert_eq!(bars[1].measured, "+0.0850 against ±0.08");
        assert!(ignored_bars("test a ... ok\n").is_empty());
    }

    #[test]
    fn counts_are_positive_numbers() {
        let o = parse(&[
            "--repeat",
            "5",
            "--front-jobs",
            "2",
            "--front-cost-runs",
            "3",
        ])
        .unwrap();
        assert_eq!((o.repeat, o.front_jobs, o.front_cost_runs), (5, 2, 3));
        let o = parse(&[]).unwrap();
        assert_eq!((o.repeat, o.front_jobs, o.front_cost_runs), (3, 1, 1));
        for bad in [
            &["--front-jobs", "0"][..],
            &["--front-jobs", "two"],
            &["--repeat"],
            &["--front-cost-runs", "0"],
        ] {
            let e = parse(bad).unwrap_err();
            assert!(e.to_string().contains(bad[0]), "{e}");
        }
    }
}
