//! `cargo xtask solver-bench`: both cone-solver backends on the same step programs, side by
//! side in one run.
//!
//! Each scene's first step program (as `Simulation::next_program` assembles it) is solved
//! `repeats` times by Clarabel and by the structured backend, alternating, and the medians
//! are reported: wall time per solve and per iteration, iterations, and the structured
//! backend's factorisation and solve times. The growth exponent of each backend's time per
//! iteration against the number of particles is the slope of a least-squares line in
//! log-log. Captured programs (`talus run --capture-programs N`) are replayed the same way
//! with `--programs DIR`. Writes `target/bench-suite/solver.md`, `solver.json` and
//! `solver.svg` (solve time against particles; also `solver.png` with `--png`).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;
use talus_scenarios::output::{LinePlot, PALETTE, Series, Style, write_figure};
use talus_scenarios::pfem::conic::capture::ProgramFile;
use talus_scenarios::pfem::conic::{Backend, Problem, Settings, Solution, SolveStatus, solve};
use talus_scenarios::scene::{Scene, SolveOrdering};

use crate::bench::Bar;

/// The scene measured by default, at each of [`DEFAULT_SPACINGS`].
const DEFAULT_SCENE: &str = "fixtures/scenes/uniform-weathering-fine.toml";

/// The default mesh series (m): the section-5 cliff from about 800 to about 31,000
/// particles, through the paper's coarse (1.38 m), fine (0.92 m) and very fine (0.553 m)
/// meshes.
const DEFAULT_SPACINGS: [f64; 5] = [2.4, 1.38, 0.92, 0.553, 0.39];

/// The bar of the primal solutions' difference, relative to Clarabel's norm.
const PRIMAL_BAR: f64 = 1e-6;

/// The bar of the objectives' difference, relative to the larger of 1 and Clarabel's.
const OBJECTIVE_BAR: f64 = 1e-8;

/// One backend on one program.
#[derive(Debug, Clone, Serialize)]
pub struct BackendTiming {
    /// The status of the last solve.
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Median wall time of a solve, setup included (s).
    pub solve: f64,
    /// The same, per iteration (s).
    pub per_iteration: f64,
    /// Median time in factorisations (structured only) (s).
    pub factor: f64,
    /// Median time in solves with the factors (structured only) (s).
    pub kkt_solve: f64,
    /// Whether the structured backend fell back to Clarabel.
    pub fallback: bool,
    /// Refinement steps of the structured backend's solves.
    pub refinements: u32,
    /// Entries of the structured backend's Cholesky factor.
    pub factor_nnz: usize,
}

/// Both backends on one program.
#[derive(Debug, Clone, Serialize)]
pub struct ProgramTiming {
    /// The scene file.
    pub scene: String,
    /// Particles of the scene.
    pub particles: usize,
    /// Variables and rows of the program.
    pub variables: usize,
    /// Rows of the program.
    pub rows: usize,
    /// Clarabel.
    pub clarabel: BackendTiming,
    /// The structured backend.
    pub structured: BackendTiming,
    /// The largest difference of the primal solutions, relative to Clarabel's norm.
    pub primal_difference: f64,
    /// The same for the duals.
    pub dual_difference: f64,
    /// The difference of the objectives relative to the larger of 1 and Clarabel's.
    pub objective_difference: f64,
    /// Clarabel's primal and dual solutions against those of a tight Clarabel solve (all its
    /// tolerances at [`TIGHT_TOLERANCE`]), relative to the tight solve's norms (NaN unless
    /// all three are solved).
    pub clarabel_from_tight: [f64; 2],
    /// The same for the structured backend.
    pub structured_from_tight: [f64; 2],
}

/// The tolerances of the tight solve that both backends' solutions are measured against.
const TIGHT_TOLERANCE: f64 = 1e-10;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let n = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(1.0)
}

/// Least-squares slope of log y against log x.
fn growth_exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// The options of `cargo xtask solver-bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// Solves of each program per backend; the medians are reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    repeats: u64,
    /// A folder of captured programs (`talus run --capture-programs N`), replayed too; may be
    /// given more than once.
    #[arg(long = "programs", value_name = "DIR")]
    program_dirs: Vec<String>,
    /// The structured backend's ordering of its reduced system.
    #[arg(long, value_enum, default_value_t = OrderingArg::Amd)]
    ordering: OrderingArg,
    /// Threads of both backends' factorisations (`Settings::threads`: 1 sequential, 0 all
    /// cores); the scenes' own setting when not given.
    #[arg(long)]
    threads: Option<u32>,
    /// Also writes the plot as PNG.
    #[arg(long)]
    png: bool,
    /// Also times every solve of the section-6 front's first dynamic steps on both backends
    /// (cold and warm), at 5,706 and 15,448 particles: the runs that the speed bars read
    /// ([`crate::solver_runs`], several minutes a repeat).
    #[arg(long)]
    runs: bool,
    /// Mesh spacings (m, comma-separated) at which each scene is measured, every body's
    /// spacing set to each in turn; the scenes' own spacings when not given.
    #[arg(long, value_delimiter = ',', value_parser = positive_spacing)]
    spacings: Vec<f64>,
    /// Scene files whose first step program is solved; when neither scenes nor programs are
    /// given, the section-5 cliff (uniform-weathering-fine.toml) at spacings from 2.4 m to
    /// 0.39 m (about 800 to 31,000 particles).
    scenes: Vec<String>,
}

/// A spacing given to `--spacings`: a finite number of metres above zero.
fn positive_spacing(value: &str) -> Result<f64, String> {
    match value.trim().parse::<f64>() {
        Ok(h) if h.is_finite() && h > 0.0 => Ok(h),
        _ => Err(format!("`{value}` is not a spacing in metres above zero")),
    }
}

/// The orderings `--ordering` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OrderingArg {
    /// Approximate minimum degree.
    Amd,
    /// Nested dissection from the particles' coordinates.
    NestedDissection,
}

/// Runs the solver comparison; with `--runs`, fails after writing the report when a speed
/// or accuracy bar of the runs misses (as the bench suite does, [`crate::bars::verdict`]).
pub fn solver_bench(root: &Path, options: &Options) -> Result<()> {
    let mut rows = Vec::new();
    for (name, particles, problem, mut settings) in sources(root, options)? {
        if let Some(threads) = options.threads {
            settings.threads = threads;
        }
        rows.push(measure(
            &name,
            particles,
            &problem,
            &settings,
            options.repeats as usize,
        )?);
    }
    let mut md = report(&rows);
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out)?;
    let mut checked = Vec::new();
    if options.runs {
        let runs = crate::solver_runs::front_series(root, &out, options.repeats as usize)?;
        md.push_str(&crate::solver_runs::report_section(&runs));
        let bars = crate::solver_runs::bars(&runs)
            .into_iter()
            .chain(crate::solver_runs::accuracy_bars(&runs));
        for bar in bars {
            let mark = if bar.pass { "pass" } else { "MISS" };
            println!("{mark}: {} ({})", bar.name, bar.measured);
            checked.push(bar);
        }
        md.push_str(&crate::bars::report_section(&checked));
        std::fs::write(
            out.join("solver-runs.json"),
            serde_json::to_string_pretty(&runs)?,
        )?;
    }
    std::fs::write(out.join("solver.md"), md)?;
    std::fs::write(
        out.join("solver.json"),
        serde_json::to_string_pretty(&rows)?,
    )?;
    write_figure(out.join("solver.svg"), &plot(&rows), options.png)?;
    println!("wrote {}", out.join("solver.md").display());
    crate::bars::verdict(&checked)
}

/// The default mesh series (the section-5 cliff's first program at each of
/// [`DEFAULT_SPACINGS`], AMD ordering), each program solved `repeats` times per backend.
pub fn default_series(root: &Path, repeats: usize) -> Result<Vec<ProgramTiming>> {
    let mut rows = Vec::new();
    for h in DEFAULT_SPACINGS {
        let (name, particles, problem, settings) =
            scene_source(root, DEFAULT_SCENE, Some(h), OrderingArg::Amd)?;
        rows.push(measure(&name, particles, &problem, &settings, repeats)?);
    }
    Ok(rows)
}

/// The agreement bars (issue "A structured interior-point solver…") on the mesh series:
/// on every program the same status and primal agreement within [`PRIMAL_BAR`]. (The speed
/// bars are judged on the solves of a run, [`crate::solver_runs::bars`]; these isolated
/// first programs are reported beside them.)
pub fn bars(rows: &[ProgramTiming]) -> Vec<Bar> {
    let mut bars = Vec::new();
    for r in rows {
        let same = r.clarabel.status == r.structured.status;
        // Only solved programs have solutions to compare; a certificate's status is the bar.
        let solved = r.clarabel.status == "Solved";
        bars.push(Bar {
            name: format!(
                "{}: same status, primal within {PRIMAL_BAR:.0e}, objective within \
                 {OBJECTIVE_BAR:.0e}",
                r.scene
            ),
            measured: format!(
                "{} / {}, Δx {:.1e}, Δobj {:.1e}",
                r.clarabel.status, r.structured.status, r.primal_difference, r.objective_difference
            ),
            pass: same
                && (!solved
                    || (r.primal_difference <= PRIMAL_BAR
                        && r.objective_difference <= OBJECTIVE_BAR)),
        });
    }
    bars
}

/// The bench report's section: the table of [`report`] and the bars.
pub fn report_section(rows: &[ProgramTiming], bars: &[Bar]) -> String {
    let table = report(rows).replacen(
        "# Cone solvers side by side",
        "\n## Cone solvers side by side",
        1,
    );
    let mut md = table + "\n| bar | measured | |\n| --- | --- | --- |\n";
    for b in bars {
        let mark = if b.pass { "pass" } else { "**MISS**" };
        md.push_str(&format!("| {} | {} | {mark} |\n", b.name, b.measured));
    }
    md
}

/// A program to measure: its name, particles, the program and the settings to solve it with.
type Source = (String, usize, Problem, Settings);

/// Each scene's first program, then every captured program (its particles counted as half
/// its equality rows, its settings the defaults).
fn sources(root: &Path, options: &Options) -> Result<Vec<Source>> {
    let mut scenes = options.scenes.clone();
    let mut spacings: Vec<Option<f64>> = options.spacings.iter().copied().map(Some).collect();
    let program_dirs = &options.program_dirs;
    if scenes.is_empty() && program_dirs.is_empty() {
        scenes = vec![DEFAULT_SCENE.to_owned()];
        if spacings.is_empty() {
            spacings = DEFAULT_SPACINGS.iter().copied().map(Some).collect();
        }
    }
    if spacings.is_empty() {
        spacings.push(None);
    }
    let mut sources: Vec<Source> = Vec::new();
    for scene_path in &scenes {
        for &spacing in &spacings {
            sources.push(scene_source(root, scene_path, spacing, options.ordering)?);
        }
    }
    for dir in program_dirs {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .with_context(|| format!("reading {dir}"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        files.sort();
        for f in files {
            let text = std::fs::read_to_string(&f)?;
            let file: ProgramFile =
                serde_json::from_str(&text).with_context(|| format!("parsing {}", f.display()))?;
            let problem = file.into_problem()?;
            let eq = problem.counts().zero_rows;
            sources.push((
                f.display().to_string(),
                eq / 2,
                problem,
                Settings::default(),
            ));
        }
    }
    Ok(sources)
}

/// The first program of the scene at `scene_path`, every body's spacing set to `spacing`
/// when one is given.
fn scene_source(
    root: &Path,
    scene_path: &str,
    spacing: Option<f64>,
    ordering: OrderingArg,
) -> Result<Source> {
    let path = root.join(scene_path);
    let mut scene = Scene::from_file(&path).with_context(|| format!("reading {scene_path}"))?;
    let mut name = scene_path.to_owned();
    if let Some(h) = spacing {
        for body in &mut scene.bodies {
            body.spacing = h;
        }
        name = format!("{scene_path} (h = {h} m)");
    }
    scene.solver.ordering = Some(match ordering {
        OrderingArg::Amd => SolveOrdering::Amd,
        OrderingArg::NestedDissection => SolveOrdering::NestedDissection,
    });
    let settings = scene.solver_settings()?;
    let sim = scene.build().with_context(|| format!("building {name}"))?;
    let (problem, _) = sim.next_program().context("assembling the first program")?;
    Ok((name, sim.particles().len(), problem, settings))
}

/// Both backends on one program, alternating, `repeats` times each.
fn measure(
    scene_path: &str,
    particles: usize,
    problem: &Problem,
    base: &Settings,
    repeats: usize,
) -> Result<ProgramTiming> {
    let mut runs: [Vec<Solution>; 2] = [Vec::new(), Vec::new()];
    let mut walls: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    for _ in 0..repeats {
        for (i, backend) in [Backend::Clarabel, Backend::Structured].iter().enumerate() {
            let settings = Settings {
                backend: *backend,
                ..base.clone()
            };
            let t0 = Instant::now();
            let sol = solve(problem, &settings)?;
            walls[i].push(t0.elapsed().as_secs_f64());
            runs[i].push(sol);
        }
    }
    let timing = |i: usize| -> BackendTiming {
        let last = runs[i].last().expect("at least one run");
        let solve = median(walls[i].clone());
        BackendTiming {
            status: format!("{:?}", last.status),
            iterations: last.iterations,
            solve,
            per_iteration: solve / f64::from(last.iterations.max(1)),
            factor: median(runs[i].iter().map(|s| s.factor_time).collect()),
            kkt_solve: median(runs[i].iter().map(|s| s.kkt_solve_time).collect()),
            fallback: last.fallback,
            refinements: last.refinements,
            factor_nnz: last.factor_nnz,
        }
    };
    let (c, s) = (&runs[0][0], &runs[1][0]);
    if c.status != s.status {
        println!(
            "{scene_path}: STATUS DIFFERS: Clarabel {:?}, structured {:?}",
            c.status, s.status
        );
    }
    let both = c.status == SolveStatus::Solved && s.status == SolveStatus::Solved;
    let tight = if both {
        let settings = Settings {
            backend: Backend::Clarabel,
            tol_gap_abs: TIGHT_TOLERANCE,
            tol_gap_rel: TIGHT_TOLERANCE,
            tol_feas: TIGHT_TOLERANCE,
            ..base.clone()
        };
        Some(solve(problem, &settings)?).filter(|t| t.status == SolveStatus::Solved)
    } else {
        None
    };
    let from_tight = |sol: &Solution| match &tight {
        Some(t) => [rel_diff(&sol.x, &t.x), rel_diff(&sol.z, &t.z)],
        None => [f64::NAN; 2],
    };
    let row = ProgramTiming {
        scene: scene_path.to_owned(),
        particles,
        variables: problem.num_variables(),
        rows: problem.num_rows(),
        clarabel: timing(0),
        structured: timing(1),
        primal_difference: if both { rel_diff(&s.x, &c.x) } else { f64::NAN },
        dual_difference: if both { rel_diff(&s.z, &c.z) } else { f64::NAN },
        objective_difference: if both {
            (s.objective - c.objective).abs() / c.objective.abs().max(1.0)
        } else {
            f64::NAN
        },
        clarabel_from_tight: from_tight(c),
        structured_from_tight: from_tight(s),
    };
    println!(
        "{}: {} particles; clarabel {:.3} s ({} it, {:.1} ms/it), structured {:.3} s ({} it, \
         {:.1} ms/it, factor {:.3} s with {} entries, solves {:.3} s, {} refinements){}; speed-up {:.2}×; Δx {:.1e}, Δz {:.1e}, Δobj {:.1e}; from a tight solve: Clarabel {:.1e}/{:.1e}, structured {:.1e}/{:.1e}",
        row.scene,
        row.particles,
        row.clarabel.solve,
        row.clarabel.iterations,
        1e3 * row.clarabel.per_iteration,
        row.structured.solve,
        row.structured.iterations,
        1e3 * row.structured.per_iteration,
        row.structured.factor,
        row.structured.factor_nnz,
        row.structured.kkt_solve,
        row.structured.refinements,
        if row.structured.fallback {
            " FELL BACK"
        } else {
            ""
        },
        row.clarabel.solve / row.structured.solve,
        row.primal_difference,
        row.dual_difference,
        row.objective_difference,
        row.clarabel_from_tight[0],
        row.clarabel_from_tight[1],
        row.structured_from_tight[0],
        row.structured_from_tight[1],
    );
    Ok(row)
}

/// The markdown table of the rows, with the growth exponents.
fn report(rows: &[ProgramTiming]) -> String {
    let mut md = String::from(
        "# Cone solvers side by side\n\nThe first step program of each scene, solved by both \
         backends in one run (median of the repeats). Δx, Δz: the backends' solutions apart, \
         relative to Clarabel's norms; from tight: each backend's primal solution against a \
         Clarabel solve at tolerances of 10⁻¹⁰.\n\n| scene | particles | Clarabel s | it | \
         ms/it | structured s | it | ms/it | factor s | speed-up | Δx | Δz | Δobj | from tight \
         (Clarabel, structured) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {:.3} | {} | {:.1} | {:.3} | {} | {:.1} | {:.3} | {:.2}×{} | {:.1e} | \
             {:.1e} | {:.1e} | {:.1e}, {:.1e} |\n",
            r.scene,
            r.particles,
            r.clarabel.solve,
            r.clarabel.iterations,
            1e3 * r.clarabel.per_iteration,
            r.structured.solve,
            r.structured.iterations,
            1e3 * r.structured.per_iteration,
            r.structured.factor,
            r.clarabel.solve / r.structured.solve,
            if r.structured.fallback {
                " (fell back)"
            } else {
                ""
            },
            r.primal_difference,
            r.dual_difference,
            r.objective_difference,
            r.clarabel_from_tight[0],
            r.structured_from_tight[0],
        ));
    }
    if rows.len() >= 2 {
        let c: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.particles as f64, r.clarabel.per_iteration))
            .collect();
        let s: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.particles as f64, r.structured.per_iteration))
            .collect();
        let line = format!(
            "\nGrowth of the time per iteration with the particles (log-log slope): Clarabel \
             {:.2}, structured {:.2}.\n",
            growth_exponent(&c),
            growth_exponent(&s)
        );
        print!("{line}");
        md.push_str(&line);
    }
    md
}

/// Solve time against particles for both backends, log-log.
pub fn plot(rows: &[ProgramTiming]) -> LinePlot {
    let mut plot = LinePlot::new(
        "One step program's solve time against particles",
        "particles",
        "solve time (s)",
    );
    (plot.log_x, plot.log_y) = (true, true);
    for (name, colour, time) in [
        (
            "Clarabel",
            PALETTE[3],
            (|r| r.clarabel.solve) as fn(&ProgramTiming) -> f64,
        ),
        ("structured", PALETTE[0], |r| r.structured.solve),
    ] {
        let points = rows.iter().map(|r| [r.particles as f64, time(r)]).collect();
        plot = plot.with_series(Series::new(name, points, Style::LineMarkers).with_colour(colour));
    }
    plot
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_growth_exponent_of_a_power_law_is_its_power() {
        let pts: Vec<(f64, f64)> = [1e3, 4e3, 2e4]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.4)))
            .collect();
        assert!((growth_exponent(&pts) - 1.4).abs() < 1e-12);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }

    /// A row of `particles` where Clarabel takes `clarabel` s and the structured backend
    /// `structured` s, with primal difference `dx`.
    fn row(particles: usize, clarabel: f64, structured: f64, dx: f64) -> ProgramTiming {
        let timing = |solve: f64| BackendTiming {
            status: "Solved".into(),
            iterations: 20,
            solve,
            per_iteration: solve / 20.0,
            factor: 0.0,
            kkt_solve: 0.0,
            fallback: false,
            refinements: 0,
            factor_nnz: 0,
        };
        ProgramTiming {
            scene: format!("cliff ({particles})"),
            particles,
            variables: 10 * particles,
            rows: 8 * particles,
            clarabel: timing(clarabel),
            structured: timing(structured),
            primal_difference: dx,
            dual_difference: 0.0,
            objective_difference: 1e-10,
            clarabel_from_tight: [0.0; 2],
            structured_from_tight: [0.0; 2],
        }
    }

    #[test]
    fn agreement_bars_name_each_program_that_misses() {
        let rows = [row(5_706, 3.0, 1.0, 1e-8), row(15_448, 9.0, 5.0, 1e-8)];
        let b = bars(&rows);
        assert_eq!(b.len(), rows.len());
        assert!(b.iter().all(|b| b.pass), "{b:#?}");

        // A primal difference of 6e-5 misses 1e-6; the speed is not barred here.
        let rows = [row(5_706, 3.0, 1.0, 6e-5), row(15_448, 9.0, 9.0, 1e-8)];
        let missed: Vec<String> = bars(&rows)
            .into_iter()
            .filter(|b| !b.pass)
            .map(|b| b.name)
            .collect();
        assert_eq!(
            missed,
            ["cliff (5706): same status, primal within 1e-6, objective within 1e-8"]
        );
        // An objective 2e-8 apart misses; two certificates of the same kind hold.
        let mut far = row(5_706, 3.0, 1.0, 1e-8);
        far.objective_difference = 2e-8;
        let mut certified = row(15_448, 9.0, 5.0, f64::NAN);
        certified.clarabel.status = "PrimalInfeasible".into();
        certified.structured.status = "PrimalInfeasible".into();
        let b = bars(&[far, certified]);
        assert!(!b[0].pass && b[1].pass, "{b:#?}");
    }
}
