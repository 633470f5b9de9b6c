//! The paper's sliding block (section 4) through the scene files and `run`: the six fixture
//! scenes against the analytical solution, and an insta snapshot of the rounded summaries.

use std::path::PathBuf;

use talus_scenarios::run::{BenchmarkSummary, RunOptions, run};
use talus_scenarios::scene::Scene;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"))
}

const CASES: [&str; 6] = [
    "sliding-block-45-c0",
    "sliding-block-45-c1",
    "sliding-block-45-c10",
    "sliding-block-60-c0",
    "sliding-block-60-c1",
    "sliding-block-60-c10",
];

#[test]
fn the_six_cases_match_the_analytical_slide() {
    let tmp = std::env::temp_dir().join(format!("talus-sliding-{}", std::process::id()));
    let mut rounded = Vec::new();
    for name in CASES {
        let scene = Scene::from_file(fixture(name)).unwrap();
        let mut options = RunOptions::new(tmp.join(name));
        options.progress = false;
        let summary = run(&scene, &options).unwrap();
        assert_eq!(summary.status, "completed");
        assert!((summary.simulated_time - 2.0).abs() < 1e-9);
        let Some(BenchmarkSummary::SlidingBlock {
            sticks,
            reference_slide,
            slide,
            relative_error,
            max_penetration,
            area_change,
            ..
        }) = summary.benchmark.clone()
        else {
            panic!("{name}: no sliding-block summary");
        };
        if sticks {
            assert!(
                slide.abs() < 1e-3,
                "{name}: a sticking block moved {slide} m"
            );
        } else {
            let e = relative_error.unwrap();
            assert!(
                e <= 0.01,
                "{name}: S = {slide} vs {reference_slide} ({e:.4})"
            );
        }
        assert!(
            area_change.abs() < 1e-3,
            "{name}: area changed by {area_change}"
        );
        assert!(
            max_penetration <= 1e-3,
            "{name}: penetration {max_penetration}"
        );
        // The outputs exist.
        for file in [
            "summary.json",
            "series.csv",
            "frames.pvd",
            "slide_distance.svg",
        ] {
            assert!(tmp.join(name).join(file).is_file(), "{name}: {file}");
        }
        rounded.push(serde_json::json!({
            "case": name,
            "particles": summary.particles,
            "steps": summary.steps,
            "reference_slide": round(reference_slide, 4),
            "slide": round(slide, 4),
            "sticks": sticks,
        }));
    }
    insta::assert_json_snapshot!("sliding_block_summaries", rounded);
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Rounds to `digits` decimals (so that the snapshot holds across platforms' last bits).
fn round(x: f64, digits: i32) -> f64 {
    let f = 10f64.powi(digits);
    (x * f).round() / f
}

/// The structured backend, each step started from the last one's solution (its default),
/// slides as Clarabel does to within 10⁻⁶ m (measured: 2.0·10⁻⁷ and 3.6·10⁻⁷ m), and
/// `summary.json` counts its warm starts; a Clarabel run has no such part.
#[test]
fn warm_started_structured_slides_agree_with_clarabel() {
    let tmp = std::env::temp_dir().join(format!("talus-sliding-warm-{}", std::process::id()));
    for name in ["sliding-block-45-c1", "sliding-block-60-c10"] {
        let text = std::fs::read_to_string(fixture(name)).unwrap();
        let mut slides = Vec::new();
        for backend in ["clarabel", "structured"] {
            let scene =
                Scene::from_toml_str(&format!("{text}\n[solver]\nbackend = \"{backend}\"\n"))
                    .unwrap();
            let out = tmp.join(format!("{name}-{backend}"));
            let mut options = RunOptions::new(&out);
            options.progress = false;
            options.frames = false;
            options.plots = false;
            let summary = run(&scene, &options).unwrap();
            let Some(BenchmarkSummary::SlidingBlock { slide, .. }) = summary.benchmark else {
                panic!("{name}: no sliding-block summary");
            };
            slides.push(slide);
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                    .unwrap();
            let warm = &json["warm_start"];
            if backend == "clarabel" {
                assert!(warm.is_null(), "{name}: {warm}");
            } else {
                // All but the first solve and those whose contacts changed the program's
                // sizes (one on 45° c = 1 kPa).
                let started = warm["warm"].as_u64().unwrap();
                assert!(started + 2 >= summary.solves, "{name}: {warm}");
                assert_eq!(warm["restarted"], 0, "{name}: {warm}");
            }
        }
        let d = (slides[0] - slides[1]).abs();
        assert!(d < 1e-6, "{name}: the slides differ by {d:.2e} m");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
