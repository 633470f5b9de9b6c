//! One run of each benchmark kind on Clarabel, next to the same run on the default backend
//! (the structured one), so that the default suite keeps both backends on every kind of run
//! and holds them to one answer: the sliding block (its slide within 10⁻⁶ m), the uniform
//! cliff's bisection (its first failure's cohesion within the bisection's Δc), and the
//! weathering front on the continuous and on the paused clock (the same landslides, the
//! first starting at the same WF/H, and the final WF/H and CR/H, within 10⁻³: on the
//! continuous clock WF/H is the clock's, so the onset is what tells). The bench suite runs
//! the same kinds to their ends (`xtask/src/backends.rs`).

use std::path::PathBuf;

use talus_scenarios::run::{BenchmarkSummary, RunOptions, Summary, run};
use talus_scenarios::scene::{Backend, Scene, SearchMethod, WeatheringSpec};

fn fixture(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"));
    Scene::from_file(path).unwrap()
}

/// Runs `scene` on `backend` into a temporary folder, removed afterwards.
fn run_on(scene: &Scene, backend: Backend, name: &str) -> Summary {
    let mut scene = scene.clone();
    scene.solver.backend = Some(backend);
    let dir = std::env::temp_dir().join(format!(
        "talus-backends-{}-{name}-{backend:?}",
        std::process::id()
    ));
    let mut options = RunOptions::new(&dir);
    options.progress = false;
    options.frames = false;
    options.plots = false;
    let s = run(&scene, &options).unwrap_or_else(|e| panic!("{name} on {backend:?}: {e}"));
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(s.status, "completed", "{name} on {backend:?}");
    s
}

/// The default backend and Clarabel on `scene`: (default, Clarabel).
fn both(scene: &Scene, name: &str) -> (Summary, Summary) {
    assert_eq!(
        talus_pfem::conic::Settings::default().backend,
        talus_pfem::conic::Backend::Structured,
        "the default backend is the structured one"
    );
    assert!(scene.solver.backend.is_none(), "{name} takes the default");
    let s = run_on(scene, Backend::Structured, name);
    let c = run_on(scene, Backend::Clarabel, name);
    assert_eq!(
        s.solver_fallbacks, 0,
        "{name}: a structured solve fell back"
    );
    (s, c)
}

#[test]
fn the_sliding_block_slides_as_far_on_either_backend() {
    let (s, c) = both(&fixture("sliding-block-45-c0"), "sliding");
    let slide = |s: &Summary| match &s.benchmark {
        Some(BenchmarkSummary::SlidingBlock { slide, .. }) => *slide,
        _ => panic!("no sliding-block summary"),
    };
    let (a, b) = (slide(&s), slide(&c));
    assert!((a - b).abs() <= 1e-6, "slide {a} m against {b} m");
}

#[test]
fn the_cliff_fails_at_one_cohesion_on_either_backend() {
    let mut scene = fixture("uniform-weathering-coarse");
    let decrement = 100.0;
    scene.weathering = Some(WeatheringSpec::Uniform {
        decrement,
        search: SearchMethod::Bisection,
        min_cohesion: 0.0,
    });
    scene.failure.as_mut().unwrap().max_failures = 1;
    let (s, c) = both(&scene, "cliff");
    let first = |s: &Summary| s.failures.as_ref().unwrap()[0].cohesion;
    let (a, b) = (first(&s), first(&c));
    assert!(
        (a - b).abs() <= decrement,
        "first failure at {a} Pa against {b} Pa"
    );
}

/// The front's landslides (their count, the first one's WF/H) and its final WF/H and CR/H on
/// both backends, within 10⁻³.
fn same_front(name: &str, scene: &Scene) {
    let (s, c) = both(scene, name);
    let slides = |s: &Summary| {
        let l = &s.front.as_ref().unwrap().landslides;
        (l.len(), l.first().map(|l| l.wf_over_h))
    };
    let ((na, fa), (nb, fb)) = (slides(&s), slides(&c));
    assert!(na > 0, "{name}: no landslide to compare");
    assert_eq!(na, nb, "{name}: {na} landslides against {nb}");
    let (fa, fb) = (fa.unwrap(), fb.unwrap());
    assert!(
        (fa - fb).abs() <= 1e-3,
        "{name}: the first landslide at WF/H = {fa} against {fb}"
    );
    let end = |s: &Summary| {
        let f = s.front.as_ref().unwrap();
        (f.final_wf_over_h, f.final_crest_retreat_ratio.unwrap())
    };
    let ((wa, ca), (wb, cb)) = (end(&s), end(&c));
    assert!(
        (wa - wb).abs() <= 1e-3 && (ca - cb).abs() <= 1e-3,
        "{name}: WF/H {wa}, CR/H {ca} against {wb}, {cb}"
    );
}

#[test]
fn the_front_retreats_alike_on_either_backend_on_the_continuous_clock() {
    same_front("front", &fixture("nonuniform-weathering-coarse-short"));
}

/// The paused clock's short fixture cut to its first 2 s of simulated time: the front's
/// weathering steps and the first landslide's start.
#[test]
fn the_front_retreats_alike_on_either_backend_on_the_paused_clock() {
    let mut scene = fixture("nonuniform-weathering-coarse-short-paused");
    scene.time.duration = 2.0;
    same_front("paused", &scene);
}
