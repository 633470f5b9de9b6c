//! One run of each benchmark kind on Clarabel, next to the same run on the default backend
//! (the structured one): the sliding block, the uniform cliff's bisection, the weathering
//! front on the continuous clock and on the paused clock (the clock of the runs to the end
//! of the evolution), each on its coarse fixture (the cliff as the suite's coarse
//! bisection: Δc = 100 Pa, four failures), and the granular column at its coarsest
//! resolution (by `column-bench --clarabel`, see [`crate::column`]). The suite's other parts
//! run on the default backend; these keep Clarabel measured on every kind of run, so that a
//! change in either backend shows in the report. Each run once: the times are one run's, the
//! results are what the two backends should share, and a bar per kind holds them to it
//! ([`bars`]): the slide within 10⁻⁶ m, the failure cohesions within the bisection's Δc of
//! 100 Pa, the front's final WF/H and CR/H, its landslides' count and the first one's WF/H
//! within 10⁻³ (on the continuous clock WF/H is the clock's, so the onset is what tells). It also runs the solver issue's
//! end-to-end bar: the fine uniform bisection (5,706 particles, four failures) on both
//! backends, alternating, `--repeat` times, at least twice as fast on the structured one
//! (medians, [`bisection_bar`]).

use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use talus_scenarios::run::{BenchmarkSummary, RunError, Summary, run};
use talus_scenarios::scene::{Backend, Scene, SearchMethod, WeatheringSpec};

use crate::bench::{Bar, median};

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
#[derive(Debug, Clone, Default, Serialize)]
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
    /// The same as numbers: the slide (m), the failure cohesions (Pa), or the front's final
    /// WF/H and CR/H, its landslides' count and the first one's WF/H; empty for a run that
    /// stopped before it had one, or could not run.
    pub values: Vec<f64>,
}

/// How far the two backends' [`BackendRun::values`] may lie apart, by kind.
fn tolerance(kind: &str) -> f64 {
    match kind {
        "sliding block" => 1e-6,
        "uniform cliff, bisection" => 100.0,
        _ => 1e-3,
    }
}

/// The kind's result of a run, in words and as numbers ([`BackendRun::values`]).
fn result_of(s: &Summary) -> (String, Vec<f64>) {
    if let Some(BenchmarkSummary::SlidingBlock { slide, .. }) = &s.benchmark {
        return (format!("slide {slide:.6} m"), vec![*slide]);
    }
    if let Some(f) = &s.failures {
        let c: Vec<String> = f
            .iter()
            .map(|f| format!("{:.1}", f.cohesion / 1e3))
            .collect();
        return (
            format!("failures at c = {} kPa", c.join(", ")),
            f.iter().map(|f| f.cohesion).collect(),
        );
    }
    if let Some(f) = &s.front {
        let cr = f.final_crest_retreat_ratio.unwrap_or(f64::NAN);
        let first = f.landslides.first().map_or(f64::NAN, |l| l.wf_over_h);
        return (
            format!(
                "WF/H = {:.4}, CR/H = {cr:.4}, {} landslide(s) from WF/H = {first:.4}",
                f.final_wf_over_h,
                f.landslides.len()
            ),
            vec![f.final_wf_over_h, cr, f.landslides.len() as f64, first],
        );
    }
    (String::new(), Vec::new())
}

/// The scene of a kind: the fixture, the cliff as the bench's coarse bisection.
fn scene_of(root: &Path, fixture: &str) -> Result<Scene> {
    let scene = crate::bench::load(root, fixture)?;
    if fixture.starts_with("uniform-weathering") {
        crate::cliff::bisection_scene(&scene)
    } else {
        Ok(scene)
    }
}

/// Both backends' wall times on the fine uniform bisection, end to end, alternating.
#[derive(Debug, Clone, Serialize)]
pub struct BisectionSpeed {
    /// The fixture under `fixtures/scenes`, searched by bisection.
    pub fixture: String,
    /// Its bracket's tolerance Δc (Pa): the two backends' failures must agree within it.
    pub decrement: f64,
    /// The structured backend's wall times (s), one per repeat.
    pub structured: Vec<f64>,
    /// Clarabel's, run after each structured one.
    pub clarabel: Vec<f64>,
    /// Each repeat's pair of runs (structured, then Clarabel), for their statuses,
    /// iterations and failures.
    pub runs: Vec<[BackendRun; 2]>,
}

/// What [`run_all`] measured.
#[derive(Debug, Clone, Serialize)]
pub struct Backends {
    /// One run of each kind on each backend.
    pub runs: Vec<BackendRun>,
    /// The fine bisection's speed-up.
    pub bisection: BisectionSpeed,
}

/// The fine bisection of the speed bar: the section-5 cliff at its fine mesh (5,706
/// particles), its fixture's Δc and four failures, searched by bisection.
const FINE_BISECTION: &str = "uniform-weathering-fine";

/// The least speed-up of the structured backend over Clarabel on [`FINE_BISECTION`], end to
/// end (the solver issue's bar), on the medians of the repeats.
const BISECTION_BAR: f64 = 2.0;

/// Runs `scene` on `backend` into `out/backends/<id>-<backend>/`: the row of `kind`. A run
/// that stops, or cannot run, is a row (and misses its bar), not the end of the suite.
fn run_one(
    out: &Path,
    kind: &str,
    id: &str,
    scene: &Scene,
    backend: Backend,
) -> Result<BackendRun> {
    let name = match backend {
        Backend::Structured => "structured",
        Backend::Clarabel => "clarabel",
    };
    let mut scene = scene.clone();
    scene.solver.backend = Some(backend);
    let dir = out.join("backends").join(format!("{id}-{name}"));
    let s = match run(&scene, &crate::bench::case_options(&dir, false)) {
        Ok(s) => s,
        Err(RunError::Stopped {
            summary: Some(s), ..
        }) => *s,
        Err(e) => {
            eprintln!("  {kind} on {name}: {e}");
            return Ok(BackendRun {
                kind: kind.into(),
                fixture: id.into(),
                backend: name.into(),
                status: format!("failed ({e})"),
                wall_time: f64::NAN,
                solve_time: f64::NAN,
                ..BackendRun::default()
            });
        }
    };
    let (result, values) = result_of(&s);
    let r = BackendRun {
        kind: kind.into(),
        fixture: id.into(),
        backend: name.into(),
        status: s.failure.clone().unwrap_or_else(|| s.status.clone()),
        wall_time: s.wall_time,
        solve_time: s.solve_time,
        solves: s.solves,
        iterations: s.solver_iterations,
        fallbacks: s.solver_fallbacks,
        result,
        values,
    };
    eprintln!(
        "  {kind} on {name}: {:.1} s, {} solves, {} iterations; {}",
        r.wall_time, r.solves, r.iterations, r.result
    );
    Ok(r)
}

/// Runs each kind on the default backend and on Clarabel, once each, into
/// `out/backends/<fixture>-<backend>/`; then the fine bisection on both, alternating,
/// `repeat` times; then the granular column on Clarabel at h0/`column`
/// (`column-clarabel.md`; its bars are not the suite's).
pub fn run_all(root: &Path, out: &Path, column: u32, repeat: usize) -> Result<Backends> {
    eprintln!("one run of each kind on both backends");
    let mut runs = Vec::new();
    for (kind, fixture) in KINDS {
        let scene = scene_of(root, fixture)?;
        for backend in [Backend::Structured, Backend::Clarabel] {
            runs.push(run_one(out, kind, fixture, &scene, backend)?);
        }
    }
    eprintln!("the fine bisection on both backends, {repeat} time(s), alternating");
    let mut scene = crate::bench::load(root, FINE_BISECTION)?;
    let decrement = match scene.weathering.as_mut() {
        Some(WeatheringSpec::Uniform {
            search, decrement, ..
        }) => {
            *search = SearchMethod::Bisection;
            *decrement
        }
        _ => anyhow::bail!("{FINE_BISECTION}: not a uniform-weathering scene"),
    };
    let id = format!("{FINE_BISECTION}-bisection");
    let kind = "fine uniform cliff, bisection";
    let mut bisection = BisectionSpeed {
        fixture: FINE_BISECTION.into(),
        decrement,
        structured: Vec::new(),
        clarabel: Vec::new(),
        runs: Vec::new(),
    };
    for _ in 0..repeat.max(1) {
        let s = run_one(out, kind, &id, &scene, Backend::Structured)?;
        let c = run_one(out, kind, &id, &scene, Backend::Clarabel)?;
        bisection.structured.push(s.wall_time);
        bisection.clarabel.push(c.wall_time);
        bisection.runs.push([s, c]);
    }
    let mut clarabel = crate::column::Options::at_resolutions(vec![column])?;
    clarabel.clarabel = true;
    clarabel.name = "column-clarabel".into();
    crate::column::run_study(root, &clarabel)?;
    Ok(Backends { runs, bisection })
}

/// The fine bisection's speed bar: the median of Clarabel's wall times over the median of
/// the structured backend's at least [`BISECTION_BAR`], every run completed, and each pair
/// with the same failures (at least one, within the fixture's Δc).
pub fn bisection_bar(b: &BisectionSpeed) -> Bar {
    let (s, c) = (median(&b.structured), median(&b.clarabel));
    let ratio = c / s;
    let completed = b.runs.iter().flatten().all(|r| r.status == "completed");
    let same = !b.runs.is_empty()
        && b.runs.iter().all(|[x, y]| {
            !x.values.is_empty()
                && x.values.len() == y.values.len()
                && x.values
                    .iter()
                    .zip(&y.values)
                    .all(|(p, q)| (p - q).abs() <= b.decrement)
        });
    Bar::new(
        format!(
            "the fine uniform bisection at least {BISECTION_BAR}× faster end to end on the \
             structured backend"
        ),
        format!(
            "{ratio:.2}× (medians of {}, structured {s:.1} s, Clarabel {c:.1} s){}",
            b.structured.len(),
            if !completed {
                ", a run did not complete"
            } else if !same {
                ", the failures differ"
            } else {
                ""
            }
        ),
        completed && same && ratio >= BISECTION_BAR,
    )
}

/// The bars: per kind, both runs completed with results that agree within [`tolerance`];
/// then the fine bisection's speed ([`bisection_bar`]).
pub fn bars(b: &Backends) -> Vec<Bar> {
    let mut bars = agreement_bars(&b.runs);
    bars.push(bisection_bar(&b.bisection));
    bars
}

/// Per kind, both runs completed with results that agree within [`tolerance`].
fn agreement_bars(runs: &[BackendRun]) -> Vec<Bar> {
    KINDS
        .iter()
        .map(|&(kind, _)| {
            let of: Vec<&BackendRun> = runs.iter().filter(|r| r.kind == kind).collect();
            let tol = tolerance(kind);
            let name = format!("{kind}: the same result on both backends (within {tol:e})");
            match of.as_slice() {
                [a, b] => {
                    let completed = a.status == "completed" && b.status == "completed";
                    let same_len = a.values.len() == b.values.len() && !a.values.is_empty();
                    let diff = a
                        .values
                        .iter()
                        .zip(&b.values)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0f64, |m, d| {
                            if m.is_nan() || d.is_nan() {
                                f64::NAN
                            } else {
                                m.max(d)
                            }
                        });
                    let measured = format!(
                        "{} against {}, largest difference {diff:.3e}",
                        a.result, b.result
                    );
                    Bar::new(name, measured, completed && same_len && diff <= tol)
                }
                _ => Bar::new(name, "not run on both backends", false),
            }
        })
        .collect()
}

/// The report's section.
pub fn section(b: &Backends) -> String {
    let runs = &b.runs;
    let mut md = String::from(
        "\n## Clarabel on each kind of run\n\nThe suite runs on the default backend (the \
         structured one); one run of each kind also runs on Clarabel, next to the same run on \
         the default (`xtask/src/backends.rs`; the granular column on Clarabel is in \
         `column-clarabel.md`), then the fine bisection on both, alternating, for the \
         solver's end-to-end bar. One run each but for the fine bisection: those times are \
         single runs.\n\n\
         | kind | fixture | backend | status | wall (s) | solve (s) | solves | iterations | \
         fallbacks | result |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs
        .iter()
        .chain(b.bisection.runs.last().into_iter().flatten())
    {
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
    let bar = bisection_bar(&b.bisection);
    let times = |v: &[f64]| {
        v.iter()
            .map(|t| format!("{t:.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    md.push_str(&format!(
        "\nThe fine bisection (the last rows: its last repeat) ran {} time(s) on each backend, \
         alternating: structured {} s, Clarabel {} s. {}: {} ({}).\n",
        b.bisection.structured.len(),
        times(&b.bisection.structured),
        times(&b.bisection.clarabel),
        bar.name,
        bar.measured,
        if bar.pass { "holds" } else { "**missed**" }
    ));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(kind: &str, backend: &str, status: &str, values: Vec<f64>) -> BackendRun {
        BackendRun {
            kind: kind.into(),
            fixture: String::new(),
            backend: backend.into(),
            status: status.into(),
            wall_time: 1.0,
            solve_time: 1.0,
            solves: 1,
            iterations: 1,
            fallbacks: 0,
            result: String::new(),
            values,
        }
    }

    #[test]
    fn a_bar_holds_the_two_backends_to_one_result_per_kind() {
        let kind = KINDS[1].0;
        let both = |a: Vec<f64>, b: Vec<f64>, status: &str| {
            let runs = [
                row(kind, "structured", "completed", a),
                row(kind, "clarabel", status, b),
            ];
            agreement_bars(&runs)
                .into_iter()
                .find(|b| b.name.starts_with(kind))
                .unwrap()
                .pass
        };
        // The cohesions within the bisection's Δc = 100 Pa.
        assert!(both(vec![1e5, 4e4], vec![1e5 + 99.0, 4e4], "completed"));
        assert!(!both(vec![1e5, 4e4], vec![1e5 + 101.0, 4e4], "completed"));
        // Another count of failures, a stopped run, no result, a NaN: missed.
        assert!(!both(vec![1e5, 4e4], vec![1e5], "completed"));
        assert!(!both(vec![1e5], vec![1e5], "stopped"));
        assert!(!both(vec![], vec![], "completed"));
        assert!(!both(vec![f64::NAN], vec![1.0], "completed"));
        assert!(!both(vec![f64::NAN, 1.0], vec![1.0, 1.0], "completed"));
        // A kind run on one backend only is missed too.
        let one = [row(kind, "structured", "completed", vec![1.0])];
        assert!(agreement_bars(&one).iter().all(|b| !b.pass));
    }

    #[test]
    fn the_bisection_bar_holds_at_twice_as_fast_with_the_same_failures() {
        let kind = "fine uniform cliff, bisection";
        let speed = |s: Vec<f64>, c: Vec<f64>, failures: [Vec<f64>; 2]| {
            let [a, b] = failures;
            BisectionSpeed {
                fixture: FINE_BISECTION.into(),
                decrement: 500.0,
                structured: s,
                clarabel: c,
                runs: vec![[
                    row(kind, "structured", "completed", a),
                    row(kind, "clarabel", "completed", b),
                ]],
            }
        };
        let same = || [vec![1e5, 4e4], vec![1e5 + 400.0, 4e4]];
        // Medians: 20 s against 41 s holds, against 39 s misses (one slow repeat aside).
        assert!(
            bisection_bar(&speed(
                vec![20.0, 19.0, 30.0],
                vec![41.0, 42.0, 40.0],
                same()
            ))
            .pass
        );
        assert!(
            !bisection_bar(&speed(
                vec![20.0, 19.0, 30.0],
                vec![39.0, 39.5, 60.0],
                same()
            ))
            .pass
        );
        // Failures more than Δc apart, or none, miss even when fast.
        let apart = [vec![1e5, 4e4], vec![1e5 + 600.0, 4e4]];
        assert!(!bisection_bar(&speed(vec![10.0], vec![40.0], apart)).pass);
        assert!(!bisection_bar(&speed(vec![10.0], vec![40.0], [vec![], vec![]])).pass);
        // An earlier repeat that stopped misses, whatever the last pair says.
        let mut two = speed(vec![10.0, 10.0], vec![40.0, 40.0], same());
        let mut stopped = two.runs[0].clone();
        stopped[1].status = "stopped".into();
        two.runs.insert(0, stopped);
        assert!(!bisection_bar(&two).pass);
    }

    #[test]
    fn every_kind_has_a_fixture_that_loads_and_the_cliff_bisects() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for (kind, fixture) in KINDS {
            let scene = scene_of(&root, fixture).unwrap_or_else(|e| panic!("{kind}: {e:#}"));
            scene.validate().unwrap_or_else(|e| panic!("{kind}: {e}"));
        }
        let cliff = scene_of(&root, "uniform-weathering-coarse").unwrap();
        assert!(
            cliff.solver.backend.is_none(),
            "the fixture's own backend is the default"
        );
        assert!(matches!(
            cliff.weathering,
            Some(talus_scenarios::scene::WeatheringSpec::Uniform {
                search: SearchMethod::Bisection,
                ..
            })
        ));
    }
}
