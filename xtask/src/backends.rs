//! One run of each benchmark kind on Clarabel, next to the same run on the default backend
//! (the structured one): the sliding block, the uniform cliff's bisection, the weathering
//! front on the continuous clock and on the paused clock (the clock of the runs to the end
//! of the evolution), each on its coarse fixture (the cliff as the suite's coarse
//! bisection: Δc = 100 Pa, four failures), and the granular column at its coarsest
//! resolution (by `column-bench --clarabel`, see [`crate::column`]). The suite's other parts
//! run on the default backend; these keep Clarabel measured on every kind of run, so that a
//! change in either backend shows in the report. Each run once: the times are one run's, the
//! results are what the two backends should share.

use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
use talus_scenarios::run::{BenchmarkSummary, Existing, RunOptions, Summary, run};
use talus_scenarios::scene::{Backend, Scene};

/// (kind, fixture) of the runs.
const KINDS: [(&str, &str); 4] = [
    ("sliding block", "sliding-block-45-c0"),
    ("uniform cliff, bisection", "uniform-weathering-coarse"),
    (
        "weathering front, continuous clock",
        "nonuniform-weathering-coarse-short",
    ),
    (
        "weathering front, paused clock",
        "nonuniform-weathering-coarse-short-paused",
    ),
];

/// One kind's run on one backend.
#[derive(Debug, Clone, Serialize)]
pub struct BackendRun {
    /// The benchmark kind.
    pub kind: String,
    /// The fixture under `fixtures/scenes`.
    pub fixture: String,
    /// `clarabel` or `structured`.
    pub backend: String,
    /// `completed`, or why it stopped.
    pub status: String,
    /// Wall time of the run (s).
    pub wall_time: f64,
    /// Solver time of the run (s).
    pub solve_time: f64,
    /// Step programs solved.
    pub solves: u64,
    /// Interior-point iterations.
    pub iterations: u64,
    /// Structured solves handed to Clarabel.
    pub fallbacks: u64,
    /// The kind's result, in words: the slide, the failure cohesions, the front's end.
    pub result: String,
}

/// The kind's result of a run, in words.
fn result_of(s: &Summary) -> String {
    if let Some(BenchmarkSummary::SlidingBlock { slide, .. }) = &s.benchmark {
        return format!("slide {slide:.6} m");
    }
    if let Some(f) = &s.failures {
        let c: Vec<String> = f
            .iter()
            .map(|f| format!("{:.1}", f.cohesion / 1e3))
            .collect();
        return format!("failures at c = {} kPa", c.join(", "));
    }
    if let Some(f) = &s.front {
        return format!(
            "WF/H = {:.4}, CR/H = {}",
            f.final_wf_over_h,
            f.final_crest_retreat_ratio
                .map_or("-".into(), |r| format!("{r:.4}"))
        );
    }
    String::new()
}

/// The scene of a kind: the fixture, the cliff as the bench's coarse bisection.
fn scene_of(root: &Path, fixture: &str) -> Result<Scene> {
    let path = root.join("fixtures/scenes").join(format!("{fixture}.toml"));
    let scene = Scene::from_file(&path).with_context(|| format!("loading {}", path.display()))?;
    if fixture.starts_with("uniform-weathering") {
        crate::cliff::bisection_scene(&scene)
    } else {
        Ok(scene)
    }
}

/// Runs each kind on the default backend and on Clarabel, once each, into
/// `out/backends/<fixture>-<backend>/`, then the granular column on Clarabel at h0/`column`
/// (`column-clarabel.md`; its bars are not the suite's).
pub fn run_all(root: &Path, out: &Path, column: u32) -> Result<Vec<BackendRun>> {
    eprintln!("one run of each kind on both backends");
    let mut runs = Vec::new();
    for (kind, fixture) in KINDS {
        for backend in [Backend::Structured, Backend::Clarabel] {
            let name = match backend {
                Backend::Structured => "structured",
                Backend::Clarabel => "clarabel",
            };
            let mut scene = scene_of(root, fixture)?;
            scene.solver.backend = Some(backend);
            let dir = out.join("backends").join(format!("{fixture}-{name}"));
            let mut options = RunOptions::new(&dir);
            options.existing = Existing::Replace;
            options.progress = false;
            options.frames = false;
            options.plots = false;
            let s = run(&scene, &options).with_context(|| format!("{fixture} on {name}"))?;
            let r = BackendRun {
                kind: kind.into(),
                fixture: fixture.into(),
                backend: name.into(),
                status: s.failure.clone().unwrap_or_else(|| s.status.clone()),
                wall_time: s.wall_time,
                solve_time: s.solve_time,
                solves: s.solves,
                iterations: s.solver_iterations,
                fallbacks: s.solver_fallbacks,
                result: result_of(&s),
            };
            eprintln!(
                "  {kind} on {name}: {:.1} s, {} solves, {} iterations; {}",
                r.wall_time, r.solves, r.iterations, r.result
            );
            runs.push(r);
        }
    }
    let mut clarabel = crate::column::Options::at_resolutions(vec![column])?;
    clarabel.clarabel = true;
    clarabel.name = "column-clarabel".into();
    crate::column::run_study(root, &clarabel)?;
    Ok(runs)
}

/// The report's section.
pub fn section(runs: &[BackendRun]) -> String {
    let mut md = String::from(
        "\n## Clarabel on each kind of run\n\nThe suite runs on the default backend (the \
         structured one); one run of each kind also runs on Clarabel, next to the same run on \
         the default (`xtask/src/backends.rs`; the granular column on Clarabel is in \
         `column-clarabel.md`). One run each: the times are single runs.\n\n\
         | kind | fixture | backend | status | wall (s) | solve (s) | solves | iterations | \
         fallbacks | result |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
        md.push_str(&format!(
            "| {} | `{}` | {} | {} | {:.1} | {:.1} | {} | {} | {} | {} |\n",
            r.kind,
            r.fixture,
            r.backend,
            r.status,
            r.wall_time,
            r.solve_time,
            r.solves,
            r.iterations,
            r.fallbacks,
            r.result
        ));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use talus_scenarios::scene::SearchMethod;

    #[test]
    fn every_kind_has_a_fixture_that_loads_and_the_cliff_bisects() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for (kind, fixture) in KINDS {
            let scene = scene_of(&root, fixture).unwrap_or_else(|e| panic!("{kind}: {e:#}"));
            scene.validate().unwrap_or_else(|e| panic!("{kind}: {e}"));
        }
        let cliff = scene_of(&root, "uniform-weathering-coarse").unwrap();
        assert!(matches!(
            cliff.weathering,
            Some(talus_scenarios::scene::WeatheringSpec::Uniform {
                search: SearchMethod::Bisection,
                ..
            })
        ));
    }
}
