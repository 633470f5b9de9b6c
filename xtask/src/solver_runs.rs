//! The solves of a run on both cone-solver backends: the first dynamic steps of the section-6
//! front (`nonuniform-weathering-paper-times-k1.00e10.toml`, the program of the solver issue's
//! own measurements) at the fine mesh (0.92 m, 5,706 particles) and the very fine one
//! (0.553 m, 15,448), run three ways: Clarabel, the structured backend started cold at every
//! solve, and the structured backend with its default warm starts.
//!
//! Where [`crate::solver`] times one quasi-static program in isolation, this times what a run
//! pays: every solve of the steps (the friction and pressure fixed points included), with the
//! structured backend's analysis kept across them and Clarabel's setup paid at each, as they
//! are in a run. The three runs must take the same steps and solves on every repeat. Each
//! run's series (largest speed, kinetic energy) is compared with that of a tight run (the
//! structured backend started cold at every solve, at tolerances of 10⁻¹¹, run once): the
//! comparison says how far each way's answer is from the program's, not only from another
//! solver's, and a bar holds the warm run to no farther from it than Clarabel's.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::Serialize;
use talus_scenarios::output::read_csv;
use talus_scenarios::run::{Summary, run};
use talus_scenarios::scene::{Backend, Scene};

use crate::bench::{Bar, median};

/// The front whose first dynamic steps are timed.
const FRONT_SCENE: &str = "fixtures/scenes/nonuniform-weathering-paper-times-k1.00e10.toml";

/// (spacing m, simulated time s): the fine mesh's first 0.5 s (51 solves) and the very fine
/// mesh's first 0.2 s (21 solves), every step dynamic.
const CASES: [(f64, f64); 2] = [(0.92, 0.5), (0.553, 0.2)];

/// The tolerances of the reference run that every way is compared with.
const TIGHT_TOLERANCE: f64 = 1e-11;

/// The warm run's series may lie this far from the tight run's even where Clarabel's lies
/// closer (relative to the largest value of each series).
const SERIES_FLOOR: f64 = 1e-3;

/// The speed bars: (particles, the least speed-up of a structured solve over Clarabel's in a
/// run with the default settings).
const SPEED_BARS: [(usize, f64); 2] = [(5_700, 2.5), (15_000, 1.8)];

/// How the three runs of a case solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Way {
    /// Clarabel on the whole KKT system.
    Clarabel,
    /// The structured backend, every solve from the cold start.
    StructuredCold,
    /// The structured backend with its default warm starts.
    StructuredWarm,
}

impl Way {
    /// The three ways, in the order they run.
    const ALL: [Way; 3] = [Way::Clarabel, Way::StructuredCold, Way::StructuredWarm];

    /// A short label for the report.
    fn label(self) -> &'static str {
        match self {
            Way::Clarabel => "Clarabel",
            Way::StructuredCold => "structured, cold",
            Way::StructuredWarm => "structured, warm (default)",
        }
    }
}

/// One way of solving one case's run.
#[derive(Debug, Clone, Serialize)]
pub struct WayTiming {
    /// How it solved.
    pub way: Way,
    /// Solves of the run.
    pub solves: u64,
    /// Interior-point iterations of the run.
    pub iterations: u64,
    /// Solves handed to Clarabel by the structured backend.
    pub fallbacks: u64,
    /// Solves that started warm and ended solved.
    pub warm: u64,
    /// Warm starts solved again from the cold start.
    pub restarted: u64,
    /// Median time in the solver over the repeats (s).
    pub solve_time: f64,
    /// Every repeat's time in the solver (s).
    pub solve_times: Vec<f64>,
    /// Median solver time per solve (s).
    pub per_solve: f64,
    /// The largest difference of the run's series (largest speed, kinetic energy) from the
    /// tight solve's, relative to the largest value of each over the tight run.
    pub difference_from_tight: f64,
}

/// One case: a mesh's first dynamic steps on the three ways.
#[derive(Debug, Clone, Serialize)]
pub struct RunTiming {
    /// The mesh spacing (m).
    pub spacing: f64,
    /// Particles.
    pub particles: usize,
    /// Steps of the run.
    pub steps: u64,
    /// Clarabel, the structured backend cold, warm.
    pub ways: Vec<WayTiming>,
    /// The same difference as [`WayTiming::difference_from_tight`] between the warm
    /// structured run and Clarabel's.
    pub warm_from_clarabel: f64,
}

impl RunTiming {
    /// The timing of `way`.
    fn of(&self, way: Way) -> &WayTiming {
        self.ways
            .iter()
            .find(|w| w.way == way)
            .expect("every way is measured")
    }

    /// Clarabel's time per solve over `way`'s.
    pub fn speed_up(&self, way: Way) -> f64 {
        self.of(Way::Clarabel).per_solve / self.of(way).per_solve
    }
}

/// Runs every case of [`CASES`] `repeats` times each way, alternating the ways within each
/// repeat, into `out/solver-runs`.
pub fn front_series(root: &Path, out: &Path, repeats: usize) -> Result<Vec<RunTiming>> {
    CASES
        .iter()
        .map(|&(spacing, duration)| measure(root, out, spacing, duration, repeats))
        .collect()
}

/// The scene of one case solved `way`, or (`way` = `None`) the tight reference.
fn scene_for(root: &Path, spacing: f64, duration: f64, way: Option<Way>) -> Result<Scene> {
    let mut scene = Scene::from_file(root.join(FRONT_SCENE))
        .with_context(|| format!("reading {FRONT_SCENE}"))?;
    for body in &mut scene.bodies {
        body.spacing = spacing;
    }
    scene.time.duration = duration;
    scene.output.checkpoint_interval = None;
    let (backend, warm) = match way {
        Some(Way::Clarabel) => (Backend::Clarabel, None),
        Some(Way::StructuredCold) | None => (Backend::Structured, Some(false)),
        Some(Way::StructuredWarm) => (Backend::Structured, None),
    };
    scene.solver.backend = Some(backend);
    scene.solver.warm_start = warm;
    if way.is_none() {
        scene.solver.tolerance = Some(TIGHT_TOLERANCE);
    }
    Ok(scene)
}

/// One case, `repeats` times each way.
fn measure(
    root: &Path,
    out: &Path,
    spacing: f64,
    duration: f64,
    repeats: usize,
) -> Result<RunTiming> {
    let run_once = |way: Option<Way>| -> Result<Summary> {
        let scene = scene_for(root, spacing, duration, way)?;
        let options = crate::bench::case_options(case_dir(out, spacing, way), false);
        let label = way.map_or("tight reference", Way::label);
        run(&scene, &options).with_context(|| format!("running the front at {spacing} m ({label})"))
    };
    let mut summaries: Vec<Vec<Summary>> = vec![Vec::new(); Way::ALL.len()];
    for _ in 0..repeats {
        for (i, way) in Way::ALL.iter().enumerate() {
            summaries[i].push(run_once(Some(*way))?);
        }
    }
    let reference = run_once(None)?;
    if reference.status != "completed" || reference.solver_fallbacks > 0 {
        bail!(
            "the front at {spacing} m: the tight reference ended {} with {} solves handed to \
             Clarabel",
            reference.status,
            reference.solver_fallbacks
        );
    }
    let tight = read_series(out, spacing, None)?;
    let first = &summaries[0][0];
    for (way, runs) in Way::ALL.iter().zip(&summaries) {
        for s in runs {
            if s.steps != first.steps || s.solves != first.solves {
                bail!(
                    "the front at {spacing} m: {} took {} steps and {} solves, Clarabel {} \
                     and {}",
                    way.label(),
                    s.steps,
                    s.solves,
                    first.steps,
                    first.solves
                );
            }
        }
    }
    let ways: Vec<WayTiming> = Way::ALL
        .iter()
        .zip(&summaries)
        .map(|(&way, runs)| -> Result<WayTiming> {
            let solve_times: Vec<f64> = runs.iter().map(|s| s.solve_time).collect();
            let solve_time = median(&solve_times);
            let s = &runs[0];
            Ok(WayTiming {
                way,
                solves: s.solves,
                iterations: s.solver_iterations,
                fallbacks: s.solver_fallbacks,
                warm: s.warm_start.map_or(0, |w| w.warm),
                restarted: s.warm_start.map_or(0, |w| w.restarted),
                solve_time,
                solve_times,
                per_solve: solve_time / s.solves.max(1) as f64,
                difference_from_tight: series_difference(
                    &tight,
                    &read_series(out, spacing, Some(way))?,
                )?,
            })
        })
        .collect::<Result<_>>()?;
    let row = RunTiming {
        spacing,
        particles: first.particles,
        steps: first.steps,
        ways,
        warm_from_clarabel: series_difference(
            &read_series(out, spacing, Some(Way::Clarabel))?,
            &read_series(out, spacing, Some(Way::StructuredWarm))?,
        )?,
    };
    eprintln!(
        "  front at {spacing} m: {} particles, {} solves; Clarabel {:.3} s a solve, structured \
         cold {:.3} s ({:.2}×), warm {:.3} s ({:.2}×); from a tight solve: Clarabel {:.1e}, \
         warm {:.1e}",
        row.particles,
        first.solves,
        row.of(Way::Clarabel).per_solve,
        row.of(Way::StructuredCold).per_solve,
        row.speed_up(Way::StructuredCold),
        row.of(Way::StructuredWarm).per_solve,
        row.speed_up(Way::StructuredWarm),
        row.of(Way::Clarabel).difference_from_tight,
        row.of(Way::StructuredWarm).difference_from_tight,
    );
    Ok(row)
}

/// Where one case's run solved `way` (`None`: the tight reference) writes.
fn case_dir(out: &Path, spacing: f64, way: Option<Way>) -> std::path::PathBuf {
    let way = match way {
        Some(Way::Clarabel) => "clarabel",
        Some(Way::StructuredCold) => "structured-cold",
        Some(Way::StructuredWarm) => "structured-warm",
        None => "tight",
    };
    out.join("solver-runs")
        .join(format!("front-{spacing}-{way}"))
}

/// The largest speed and the kinetic energy of one case's run solved `way`.
fn read_series(out: &Path, spacing: f64, way: Option<Way>) -> Result<[Vec<f64>; 2]> {
    let path = case_dir(out, spacing, way).join("series.csv");
    let table = read_csv(&path).with_context(|| format!("reading {}", path.display()))?;
    let column = |name: &str| -> Result<Vec<f64>> {
        Ok(table
            .column(name)
            .with_context(|| format!("{} has no {name}", path.display()))?
            .to_vec())
    };
    Ok([column("max_speed")?, column("kinetic_energy")?])
}

/// The largest difference of `b`'s series from `a`'s, each relative to its largest value
/// over `a`. An error if they have different lengths.
fn series_difference(a: &[Vec<f64>; 2], b: &[Vec<f64>; 2]) -> Result<f64> {
    let mut worst = 0.0f64;
    for (a, b) in a.iter().zip(b) {
        if a.len() != b.len() {
            bail!("series of {} and {} rows compared", a.len(), b.len());
        }
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // A NaN anywhere is the largest difference, not one that `max` drops.
        let diff = a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
            let d = (x - y).abs();
            if d.is_nan() { f64::INFINITY } else { m.max(d) }
        });
        if scale > 0.0 {
            worst = worst.max(diff / scale);
        } else if diff > 0.0 {
            worst = f64::INFINITY;
        }
    }
    Ok(worst)
}

/// The speed bars (issue "A structured interior-point solver…"): a structured solve in a run,
/// with the default settings, at least [`SPEED_BARS`]× as fast as Clarabel's at about 5,700
/// and 15,000 particles, with no fallback.
pub fn bars(rows: &[RunTiming]) -> Vec<Bar> {
    SPEED_BARS
        .iter()
        .map(|&(particles, bar)| {
            let name = format!(
                "structured solve ≥ {bar}× Clarabel's in a run at about {particles} particles \
                 (front, default settings)"
            );
            match rows
                .iter()
                .find(|r| r.particles.abs_diff(particles) * 5 < particles)
            {
                Some(r) => {
                    let speed_up = r.speed_up(Way::StructuredWarm);
                    let no_fallback = r.ways.iter().all(|w| w.fallbacks == 0);
                    Bar::new(
                        name,
                        format!(
                            "{speed_up:.2}× at {} particles (cold starts {:.2}×)",
                            r.particles,
                            r.speed_up(Way::StructuredCold)
                        ),
                        speed_up >= bar && no_fallback,
                    )
                }
                None => Bar::new(name, "no run of that size measured", false),
            }
        })
        .collect()
}

/// The accuracy bar of each case: the warm structured run's series no farther from the
/// tight run's than Clarabel's, or than [`SERIES_FLOOR`].
pub fn accuracy_bars(rows: &[RunTiming]) -> Vec<Bar> {
    rows.iter()
        .map(|r| {
            let (warm, clarabel) = (
                r.of(Way::StructuredWarm).difference_from_tight,
                r.of(Way::Clarabel).difference_from_tight,
            );
            Bar::new(
                format!(
                    "front at {} m: the warm run's series as close to a tight run's as \
                     Clarabel's (or within {SERIES_FLOOR:.0e})",
                    r.spacing
                ),
                format!("{warm:.1e} against Clarabel's {clarabel:.1e}"),
                warm <= clarabel.max(SERIES_FLOOR),
            )
        })
        .collect()
}

/// The bench report's section.
pub fn report_section(rows: &[RunTiming]) -> String {
    let mut md = String::from(
        "\n## Cone solvers in a run\n\nThe first dynamic steps of the section-6 front \
         (`nonuniform-weathering-paper-times-k1.00e10.toml`), every solve of the run (the \
         friction and pressure fixed points included), median of the repeats.\n\n| spacing | \
         particles | solves | way | iterations | s a solve | speed-up | warm / restarted | \
         fallbacks | from a tight solve |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        for w in &r.ways {
            md.push_str(&format!(
                "| {} m | {} | {} | {} | {} | {:.3} | {:.2}× | {} / {} | {} | {:.1e} |\n",
                r.spacing,
                r.particles,
                w.solves,
                w.way.label(),
                w.iterations,
                w.per_solve,
                r.of(Way::Clarabel).per_solve / w.per_solve,
                w.warm,
                w.restarted,
                w.fallbacks,
                w.difference_from_tight,
            ));
        }
    }
    md.push_str(&format!(
        "\nFrom a tight solve: the largest difference of the run's series (largest speed, \
         kinetic energy) from those of the structured backend at tolerances of \
         {TIGHT_TOLERANCE:.0e}, relative to the largest value of each. The warm run against \
         Clarabel's: "
    ));
    let parts: Vec<String> = rows
        .iter()
        .map(|r| format!("{:.1e} at {} m", r.warm_from_clarabel, r.spacing))
        .collect();
    md.push_str(&parts.join(", "));
    md.push_str(".\n");
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn way(way: Way, per_solve: f64, fallbacks: u64) -> WayTiming {
        WayTiming {
            way,
            solves: 10,
            iterations: 100,
            fallbacks,
            warm: 0,
            restarted: 0,
            solve_time: 10.0 * per_solve,
            solve_times: vec![10.0 * per_solve],
            per_solve,
            difference_from_tight: 0.0,
        }
    }

    fn row(particles: usize, warm: f64, fallbacks: u64) -> RunTiming {
        RunTiming {
            spacing: 1.0,
            particles,
            steps: 10,
            ways: vec![
                way(Way::Clarabel, 1.0, 0),
                way(Way::StructuredCold, 0.5, 0),
                way(Way::StructuredWarm, warm, fallbacks),
            ],
            warm_from_clarabel: 0.0,
        }
    }

    #[test]
    fn speed_bars_read_the_warm_runs_and_miss_on_a_fallback_or_a_missing_mesh() {
        let bars = bars(&[row(5_706, 0.3, 0), row(15_448, 0.6, 0)]);
        assert!(bars[0].pass, "{bars:?}");
        assert!(bars[0].measured.starts_with("3.33×"), "{bars:?}");
        assert!(!bars[1].pass, "1.67× is under 1.8×: {bars:?}");
        let bars = super::bars(&[row(5_706, 0.3, 1)]);
        assert!(!bars[0].pass, "a fallback misses: {bars:?}");
        assert!(
            !bars[1].pass && bars[1].measured.contains("no run"),
            "{bars:?}"
        );
    }

    #[test]
    fn series_differ_by_the_largest_gap_relative_to_the_first_series_peak() {
        let a = [vec![0.0, 2.0, 4.0], vec![1.0, 1.0, 1.0]];
        let b = [vec![0.0, 2.5, 4.0], vec![1.0, 1.0, 0.9]];
        let d = series_difference(&a, &b).unwrap();
        assert!((d - 0.125).abs() < 1e-15, "{d}");
        assert!(series_difference(&a, &[vec![0.0], vec![1.0]]).is_err());
        let nan = [vec![0.0, f64::NAN, 4.0], vec![1.0, 1.0, 1.0]];
        assert_eq!(series_difference(&a, &nan).unwrap(), f64::INFINITY);
    }

    #[test]
    fn the_accuracy_bar_holds_the_warm_run_to_clarabels_distance_or_the_floor() {
        let mut r = row(5_706, 0.3, 0);
        r.ways[0].difference_from_tight = 3e-3;
        r.ways[2].difference_from_tight = 2e-3;
        assert!(accuracy_bars(std::slice::from_ref(&r))[0].pass);
        r.ways[2].difference_from_tight = 4e-3;
        assert!(!accuracy_bars(std::slice::from_ref(&r))[0].pass);
        r.ways[0].difference_from_tight = 1e-5;
        r.ways[2].difference_from_tight = 9e-4;
        assert!(accuracy_bars(&[r])[0].pass, "under the floor");
    }
}
