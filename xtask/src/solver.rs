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
//! `solver.svg` (solve time against particles).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;
use talus_scenarios::pfem::conic::capture::ProgramFile;
use talus_scenarios::pfem::conic::{
    Backend, Problem, Settings, Solution, SolveOrdering, SolveStatus, solve,
};
use talus_scenarios::scene::Scene;

/// The scene measured by default, at each of [`DEFAULT_SPACINGS`].
const DEFAULT_SCENE: &str = "fixtures/scenes/uniform-weathering-fine.toml";

/// The default mesh series (m): the section-5 cliff from about 800 to about 31,000
/// particles, through the paper's coarse (1.38 m), fine (0.92 m) and very fine (0.553 m)
/// meshes.
const DEFAULT_SPACINGS: [f64; 5] = [2.4, 1.38, 0.92, 0.553, 0.39];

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
}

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

/// Runs the solver comparison.
pub fn solver_bench(root: &Path, options: &Options) -> Result<()> {
    let mut rows = Vec::new();
    for (name, particles, problem, settings) in &sources(root, options)? {
        rows.push(measure(
            name,
            *particles,
            problem,
            settings,
            options.repeats as usize,
        )?);
    }
    let md = report(&rows);
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("solver.md"), md)?;
    std::fs::write(
        out.join("solver.json"),
        serde_json::to_string_pretty(&rows)?,
    )?;
    std::fs::write(out.join("solver.svg"), plot(&rows))?;
    println!("wrote {}", out.join("solver.md").display());
    Ok(())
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
    let row = ProgramTiming {
        scene: scene_path.to_owned(),
        particles,
        variables: problem.num_variables(),
        rows: problem.num_rows(),
        clarabel: timing(0),
        structured: timing(1),
        primal_difference: if both { rel_diff(&s.x, &c.x) } else { f64::NAN },
        dual_difference: if both { rel_diff(&s.z, &c.z) } else { f64::NAN },
    };
    println!(
        "{}: {} particles; clarabel {:.3} s ({} it, {:.1} ms/it), structured {:.3} s ({} it, \
         {:.1} ms/it, factor {:.3} s with {} entries, solves {:.3} s, {} refinements){}; speed-up {:.2}×; Δx {:.1e}, Δz {:.1e}",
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
    );
    Ok(row)
}

/// The markdown table of the rows, with the growth exponents.
fn report(rows: &[ProgramTiming]) -> String {
    let mut md = String::from(
        "# Cone solvers side by side\n\nThe first step program of each scene, solved by both \
         backends in one run (median of the repeats).\n\n| scene | particles | Clarabel s | it | \
         ms/it | structured s | it | ms/it | factor s | speed-up | Δx | Δz |\n|---|---|---|---|\
         ---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {:.3} | {} | {:.1} | {:.3} | {} | {:.1} | {:.3} | {:.2}×{} | {:.1e} | \
             {:.1e} |\n",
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

/// Solve time against particles for both backends, log-log, as an SVG.
fn plot(rows: &[ProgramTiming]) -> String {
    let (w, h, m) = (640.0, 420.0, 60.0);
    let pts = |f: &dyn Fn(&ProgramTiming) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.particles as f64, f(r))).collect()
    };
    let series = [
        ("Clarabel", "#d62728", pts(&|r| r.clarabel.solve)),
        ("structured", "#1f77b4", pts(&|r| r.structured.solve)),
    ];
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.2.iter().copied()).collect();
    let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.0.log10()), b.max(p.0.log10()))
    });
    let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.1.log10()), b.max(p.1.log10()))
    });
    let (x0, x1, y0, y1) = (x0.floor(), x1.ceil(), y0.floor(), y1.ceil());
    let sx = |x: f64| m + (x.log10() - x0) / (x1 - x0).max(1e-9) * (w - 2.0 * m);
    let sy = |y: f64| h - m - (y.log10() - y0) / (y1 - y0).max(1e-9) * (h - 2.0 * m);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" \
         fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\">One step \
         program's solve time against particles</text>\n",
        w / 2.0
    );
    svg.push_str(&format!(
        "<rect x=\"{m}\" y=\"{m}\" width=\"{}\" height=\"{}\" fill=\"none\" \
         stroke=\"black\"/>\n",
        w - 2.0 * m,
        h - 2.0 * m
    ));
    for e in (x0 as i32)..=(x1 as i32) {
        let x = sx(10f64.powi(e));
        svg.push_str(&format!(
            "<text x=\"{x}\" y=\"{}\" text-anchor=\"middle\">1e{e}</text>\n",
            h - m + 18.0
        ));
    }
    for e in (y0 as i32)..=(y1 as i32) {
        let y = sy(10f64.powi(e));
        svg.push_str(&format!(
            "<text x=\"{}\" y=\"{y}\" text-anchor=\"end\">1e{e} s</text>\n",
            m - 6.0
        ));
    }
    svg.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">particles</text>\n",
        w / 2.0,
        h - 18.0
    ));
    for (k, (name, colour, p)) in series.iter().enumerate() {
        let path: Vec<String> = p
            .iter()
            .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
            .collect();
        svg.push_str(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>\n",
            path.join(" ")
        ));
        for &(x, y) in p {
            svg.push_str(&format!(
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{colour}\"/>\n",
                sx(x),
                sy(y)
            ));
        }
        svg.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" fill=\"{colour}\">{name}</text>\n",
            m + 10.0,
            m + 18.0 + 16.0 * k as f64
        ));
    }
    svg.push_str("</svg>\n");
    svg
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
}
