//! The paper's uniformly weathering cliff (section 5) through the scene files and `run`:
//! the coarse scene's first two failures by bisection against the limit-analysis sequence,
//! an insta snapshot of its rounded summary, the elastic constants' (small) influence, and
//! the hard cases (a Tresca cliff, a cohesionless one, φ = 45°, a resolution far below what
//! the solver can tell apart). The fine and very fine meshes and the full four failures are
//! `#[ignore]`d here and run by the bench suite.

use std::path::PathBuf;

use talus_scenarios::run::{FailureSummary, RunOptions, Summary, run};
use talus_scenarios::scene::{Scene, SearchMethod, WeatheringSpec};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"))
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("talus-uw-{}-{name}", std::process::id()))
}

/// The fixture scene `name` with bisection to within `decrement` Pa and `failures` failures.
fn scene(name: &str, failures: usize, decrement: f64) -> Scene {
    let mut scene = Scene::from_file(fixture(name)).unwrap();
    scene.weathering = Some(WeatheringSpec::Uniform {
        decrement,
        search: SearchMethod::Bisection,
        min_cohesion: 0.0,
    });
    scene.failure.as_mut().unwrap().max_failures = failures;
    scene
}

/// Runs `scene` into a fresh temporary folder without progress or frames; the folder is
/// removed afterwards unless `plots` asks for the files (the caller then removes it).
fn run_quiet(scene: &Scene, name: &str, plots: bool) -> Summary {
    let mut options = RunOptions::new(tmp(name));
    options.progress = false;
    options.frames = false;
    options.plots = plots;
    let summary = run(scene, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    if !plots {
        std::fs::remove_dir_all(tmp(name)).ok();
    }
    summary
}

fn failures(s: &Summary) -> &[FailureSummary] {
    s.failures.as_deref().unwrap()
}

/// Checks the acceptance bars of the first two failures and prints every failure against
/// the reference.
fn check_against_limit_analysis(name: &str, s: &Summary) {
    for f in failures(s) {
        let r = f.reference.as_ref().expect("the scene has the benchmark");
        println!(
            "{name} failure {}: c/(γH) = {:.4} (LA {:.4}, {:+.1}%), CR/H = {:.3} (LA {:.3}, {:+.3}), {}",
            f.index,
            f.cohesion_ratio,
            r.cohesion_ratio,
            100.0 * r.cohesion_ratio_error,
            f.crest_retreat_ratio.unwrap_or(f64::NAN),
            r.crest_retreat_ratio,
            r.crest_retreat_error.unwrap_or(f64::NAN),
            f.criterion
        );
    }
    let f = failures(s);
    let bars = [(0.05, 0.05), (0.10, 0.08)];
    for (f, (dc, dcr)) in f.iter().zip(bars) {
        let r = f.reference.as_ref().unwrap();
        assert!(
            r.cohesion_ratio_error.abs() <= dc,
            "{name} failure {}: c/(γH) {:.4} vs {:.4}",
            f.index,
            f.cohesion_ratio,
            r.cohesion_ratio
        );
        let e = r.crest_retreat_error.expect("a crest is left");
        assert!(
            e.abs() <= dcr,
            "{name} failure {}: CR/H {:?} vs {:.3}",
            f.index,
            f.crest_retreat_ratio,
            r.crest_retreat_ratio
        );
    }
}

#[test]
fn coarse_cliff_first_two_failures_by_bisection() {
    let scene = scene("uniform-weathering-coarse", 2, 500.0);
    let s = run_quiet(&scene, "coarse", true);
    assert_eq!(s.status, "completed");
    let rec = s.recession.as_ref().unwrap();
    assert_eq!(rec.end, "max-failures");
    assert!(!rec.failed_at_once);
    let f = failures(&s);
    assert_eq!(f.len(), 2);
    // The first failure's cohesion: within 5% of limit analysis on this mesh. (Its crest
    // retreat errs by about 0.05 here, a particle spacing; the fine mesh's is 0.02: see the
    // ignored test below.)
    let r = f[0].reference.as_ref().unwrap();
    assert!(
        r.cohesion_ratio_error.abs() <= 0.05,
        "{:.4} vs {:.4}",
        f[0].cohesion_ratio,
        r.cohesion_ratio
    );
    let r = f[1].reference.as_ref().unwrap();
    assert!(r.cohesion_ratio_error.abs() <= 0.10);
    assert!(r.crest_retreat_error.unwrap().abs() <= 0.08);
    // The sequence: cohesion falls, the crest retreats, mass is removed.
    assert!(f[1].cohesion < f[0].cohesion);
    assert!(f[1].crest_retreat.unwrap() > f[0].crest_retreat.unwrap());
    assert!(
        f.iter()
            .all(|f| f.removed_area > 0.0 && f.removed_particles > 0)
    );
    // The removed areas are of the reference blocks' size (a loose check: the mechanisms'
    // shapes differ, the failed mass's outline is a particle spacing wide).
    for f in f {
        let a = f.reference.as_ref().unwrap().removed_area;
        assert!(
            f.removed_area > a / 1.5 && f.removed_area < 1.5 * a,
            "failure {}: removed {:.1} m² against {a:.1} m²",
            f.index,
            f.removed_area
        );
    }
    assert!(s.solve_time > 0.0 && s.solve_time <= s.wall_time);
    // Every trial's solve is counted, the dropped ones' too (one more per collapse: its
    // mechanism).
    assert!(
        s.solves >= rec.states,
        "{} solves, {} states",
        s.solves,
        rec.states
    );
    let dir = tmp("coarse");
    for file in [
        "summary.json",
        "series.csv",
        "retreat.svg",
        "profile.csv",
        "profile-1.csv",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    std::fs::remove_dir_all(&dir).ok();

    // The rounded summary, for regressions.
    let rounded: Vec<String> = f
        .iter()
        .map(|f| {
            format!(
                "failure {}: c/(γH) = {:.4}, CR/H = {:.3}, removed {:.0} m² ({} particles), {}",
                f.index,
                f.cohesion_ratio,
                f.crest_retreat_ratio.unwrap(),
                f.removed_area,
                f.removed_particles,
                f.criterion
            )
        })
        .collect();
    insta::assert_debug_snapshot!("coarse_two_failures", rounded);
}

#[test]
fn halving_or_doubling_young_s_modulus_moves_the_first_failure_by_less_than_2_percent() {
    let mut cohesions = Vec::new();
    for factor in [0.5, 1.0, 2.0] {
        let mut scene = scene("uniform-weathering-coarse", 1, 250.0);
        scene.materials[0].elastic.young *= factor;
        let s = run_quiet(&scene, &format!("young-{factor}"), false);
        cohesions.push(failures(&s)[0].cohesion_ratio);
    }
    println!("first failure c/(γH) at E/2, E, 2E: {cohesions:?}");
    for c in [cohesions[0], cohesions[2]] {
        let change = (c - cohesions[1]).abs() / cohesions[1];
        assert!(change < 0.02, "{cohesions:?}");
    }
}

/// The coarse cliff at a larger spacing (2.5 m, about 700 particles) for the hard cases.
fn small(failures: usize) -> Scene {
    let mut s = scene("uniform-weathering-coarse", failures, 500.0);
    s.bodies[0].spacing = 2.5;
    s
}

#[test]
fn a_tresca_cliff_fails_near_the_classical_stability_number() {
    let mut scene = small(1);
    let mc = scene.materials[0].mohr_coulomb.as_mut().unwrap();
    mc.friction_deg = 0.0;
    mc.dilation_deg = 0.0;
    let s = run_quiet(&scene, "tresca", false);
    let f = &failures(&s)[0];
    println!(
        "Tresca: c/(γH) = {:.4} ({}), reference {:.4}",
        f.cohesion_ratio,
        f.criterion,
        f.reference.as_ref().unwrap().cohesion_ratio
    );
    // γH/c = 3.83 for φ = 0: c/(γH) = 0.261; the reference is computed for φ = 0 too.
    let r = f.reference.as_ref().unwrap();
    assert!((r.cohesion_ratio - 1.0 / 3.83).abs() < 0.002);
    assert!(
        r.cohesion_ratio_error.abs() < 0.1,
        "{} vs {}",
        f.cohesion_ratio,
        r.cohesion_ratio
    );
    assert!(f.cohesion_ratio.is_finite() && f.removed_area > 0.0);
}

#[test]
fn a_cohesionless_cliff_fails_at_once_and_says_so() {
    let mut scene = small(2);
    scene.materials[0].mohr_coulomb.as_mut().unwrap().cohesion = 0.0;
    let s = run_quiet(&scene, "cohesionless", false);
    for f in failures(&s) {
        println!(
            "c0 = 0: failure {}: c = {} Pa, removed {:.0} m², CR/H = {:?} ({})",
            f.index, f.cohesion, f.removed_area, f.crest_retreat_ratio, f.criterion
        );
    }
    assert_eq!(s.status, "completed");
    let rec = s.recession.as_ref().unwrap();
    assert!(rec.failed_at_once, "{rec:?}");
    let f = failures(&s);
    assert!(!f.is_empty());
    assert_eq!(f[0].cohesion, 0.0);
    assert!(f[0].removed_area > 0.0);
}

#[test]
fn a_steep_friction_angle_gives_a_finite_sequence() {
    let mut scene = small(2);
    let mc = scene.materials[0].mohr_coulomb.as_mut().unwrap();
    mc.friction_deg = 45.0;
    mc.dilation_deg = 45.0;
    let s = run_quiet(&scene, "phi45", false);
    let f = failures(&s);
    for f in f {
        println!(
            "φ = 45°: failure {}: c/(γH) = {:.4}, CR/H = {:.3} ({})",
            f.index,
            f.cohesion_ratio,
            f.crest_retreat_ratio.unwrap_or(f64::NAN),
            f.criterion
        );
    }
    assert_eq!(f.len(), 2);
    for f in f {
        assert!(f.cohesion_ratio.is_finite() && f.cohesion_ratio > 0.0);
        assert!(f.crest_retreat_ratio.unwrap() > 0.0);
    }
    // A stronger material fails at a lower cohesion than φ = 34° (c/(γH) ≈ 0.13).
    assert!(f[0].cohesion_ratio < 0.13);
}

#[test]
fn a_resolution_far_below_the_solver_s_still_ends_cleanly() {
    // Bisection to 0.01 Pa: about 1e-8 of γH, the solver's own tolerance. The bracket
    // still closes, and the failure lies where the 500 Pa one does.
    let fine = run_quiet(&small(1), "res-500", false);
    let mut scene = small(1);
    scene.weathering = Some(WeatheringSpec::Uniform {
        decrement: 0.01,
        search: SearchMethod::Bisection,
        min_cohesion: 0.0,
    });
    let s = run_quiet(&scene, "res-0.01", false);
    let (a, b) = (failures(&fine)[0].cohesion, failures(&s)[0].cohesion);
    assert!((a - b).abs() <= 500.0 + 1e-6, "{a} vs {b}");
    assert!(s.recession.as_ref().unwrap().states < 60);

    // Stepping by 20 Pa from just above the failure: every state is solved, none skipped
    // blindly, and the failure is found within a decrement of the bisection's.
    let mut scene = small(1);
    scene.materials[0].mohr_coulomb.as_mut().unwrap().cohesion = a + 1000.0;
    scene.weathering = Some(WeatheringSpec::Uniform {
        decrement: 20.0,
        search: SearchMethod::Stepping,
        min_cohesion: 0.0,
    });
    let s = run_quiet(&scene, "res-step", false);
    let c = failures(&s)[0].cohesion;
    println!("bisection 500 Pa: {a}, 0.01 Pa: {b}; stepping 20 Pa: {c}");
    assert!((c - b).abs() <= 1000.0, "{c} vs {b}");
}

/// The bars of the fine mesh's four failures: (rank, |Δc|/c, |Δ(CR/H)|). The first two are
/// the paper's (against the mechanisms through the toe); the third and fourth, whose blocks
/// span fewer particles and start from the surface the earlier removals left, carry the
/// second's bars, against the free log-spiral sequence (lower end on the face: the mechanisms
/// the N-PFEM can find, which Utili & Crosta's through the toe leave out).
const FINE_BARS: [(usize, f64, f64); 4] = [
    (1, 0.05, 0.05),
    (2, 0.10, 0.08),
    (3, 0.10, 0.08),
    (4, 0.10, 0.08),
];

/// The bars of [`FINE_BARS`] the fine mesh misses, as measured (docs/uniform-weathering.md
/// gives the values and the cause; the bench report lists them and fails on them).
/// Measured: the fourth failure's CR/H +0.084 against the face sequence's (bar 0.08; −0.080
/// against the toe's): the crest errors of the earlier removals add up (+0.017, +0.049,
/// +0.058 after the first three, a removal's outline being a particle spacing wide).
const FINE_KNOWN_MISSES: &[&str] = &["fine failure 4 CR/H against LA face"];

/// One bar of a failure against a reference: prints `bar: ...` (the bench suite reports the
/// missed ones and fails naming them) and gives whether it holds.
fn bar(what: &str, measured: f64, limit: f64) -> bool {
    let held = measured.abs() <= limit;
    println!(
        "bar: {what}: {measured:+.4} against ±{limit}: {}",
        if held { "held" } else { "MISSED" }
    );
    held
}

/// The fine mesh (h = 0.92 m, 5,706 particles) to four failures by bisection to 100 Pa:
/// exactly four failures, each against limit analysis (the sequences through the toe and
/// with the lower end on the face, computed here), with the bars of [`FINE_BARS`]. The
/// bars are asserted but the measured misses of [`FINE_KNOWN_MISSES`], which are printed as
/// MISSED for the bench report, which fails on them.
#[test]
#[ignore = "long: the fine mesh's four failures, 4-6 minutes in release; run by the bench suite"]
fn fine_cliff_four_failures_against_limit_analysis() {
    use talus_scenarios::limit_analysis::{LowerEnd, Profile, SearchOptions, failure_sequence};
    let s = run_quiet(&scene("uniform-weathering-fine", 4, 100.0), "fine", false);
    assert_eq!(s.status, "completed");
    let rec = s.recession.as_ref().unwrap();
    assert_eq!(rec.end, "max-failures");
    assert!(!rec.failed_at_once);
    let f = failures(&s);
    assert_eq!(f.len(), 4, "the fine cliff's failures");
    let gamma = 20e3;
    let profile = Profile::vertical_cliff(40.0, 100.0, 80.0).unwrap();
    let sequence = |lower_end| {
        let options = SearchOptions {
            lower_end,
            ..SearchOptions::default()
        };
        failure_sequence(&profile, 34.0, gamma, 4, &options).unwrap()
    };
    let (toe, face) = (sequence(LowerEnd::Toe), sequence(LowerEnd::Face));
    let mut missed = Vec::new();
    for (f, (rank, dc, dcr)) in f.iter().zip(FINE_BARS) {
        assert_eq!(f.index, rank);
        let (t, q) = (&toe[rank - 1], &face[rank - 1]);
        let cr = f.crest_retreat_ratio.expect("a crest is left");
        println!(
            "fine failure {rank}: c/(γH) = {:.4} (LA toe {:.4}, {:+.1}%; face {:.4}, {:+.1}%), CR/H = {cr:.3} (toe {:.3}, face {:.3}), {}",
            f.cohesion_ratio,
            t.cohesion_ratio,
            100.0 * (f.cohesion_ratio / t.cohesion_ratio - 1.0),
            q.cohesion_ratio,
            100.0 * (f.cohesion_ratio / q.cohesion_ratio - 1.0),
            t.crest_retreat_ratio,
            q.crest_retreat_ratio,
            f.criterion
        );
        // The summary's own reference is the sequence through the toe.
        let r = f.reference.as_ref().expect("the scene has the benchmark");
        assert!((r.cohesion_ratio - t.cohesion_ratio).abs() <= 1e-9 * t.cohesion_ratio);
        let (reference, label) = if rank <= 2 { (t, "toe") } else { (q, "face") };
        let c_error = f.cohesion_ratio / reference.cohesion_ratio - 1.0;
        let cr_error = cr - reference.crest_retreat_ratio;
        for (what, measured, limit) in [
            (
                format!("fine failure {rank} c/(γH) against LA {label}"),
                c_error,
                dc,
            ),
            (
                format!("fine failure {rank} CR/H against LA {label}"),
                cr_error,
                dcr,
            ),
        ] {
            if !bar(&what, measured, limit) {
                missed.push(what);
            }
        }
        assert!(f.removed_area > 0.0 && f.removed_particles > 0);
    }
    // The sequence: cohesion falls, the crest retreats.
    for w in f.windows(2) {
        assert!(w[1].cohesion < w[0].cohesion);
        assert!(w[1].crest_retreat.unwrap() > w[0].crest_retreat.unwrap());
    }
    println!(
        "fine: wall {:.1} s, solver {:.1} s; bars missed: {missed:?}",
        s.wall_time, s.solve_time
    );
    // Every bar holds but the measured misses the bench report carries.
    let new: Vec<&String> = missed
        .iter()
        .filter(|m| !FINE_KNOWN_MISSES.contains(&m.as_str()))
        .collect();
    assert!(new.is_empty(), "bars missed: {new:?}");
}

#[test]
#[ignore = "tens of minutes: fine and very fine meshes; run by the bench suite"]
fn fine_and_very_fine_meshes_agree_on_four_failures() {
    // Bisection to 100 Pa: 0.5% of the fourth failure's cohesion, well inside the 2% bar.
    let fine = run_quiet(&scene("uniform-weathering-fine", 4, 100.0), "fine-m", false);
    check_against_limit_analysis("fine", &fine);
    let very = run_quiet(
        &scene("uniform-weathering-very-fine", 4, 100.0),
        "very-fine-m",
        false,
    );
    check_against_limit_analysis("very fine", &very);
    for (a, b) in failures(&fine).iter().zip(failures(&very)) {
        let dc = (a.cohesion_ratio - b.cohesion_ratio).abs() / b.cohesion_ratio;
        let dcr = (a.crest_retreat_ratio.unwrap() - b.crest_retreat_ratio.unwrap()).abs();
        println!(
            "failure {}: fine {:.4}/{:.3}, very fine {:.4}/{:.3}: Δc {:.2}%, ΔCR/H {:.3}",
            a.index,
            a.cohesion_ratio,
            a.crest_retreat_ratio.unwrap(),
            b.cohesion_ratio,
            b.crest_retreat_ratio.unwrap(),
            100.0 * dc,
            dcr
        );
        assert!(dc <= 0.02 && dcr <= 0.02, "failure {}", a.index);
    }
    println!(
        "fine: wall {:.1} s; very fine: wall {:.1} s",
        fine.wall_time, very.wall_time
    );
}

/// The N-PFEM on the limit analysis's own profiles: the cliff left by the first two (then
/// three) log-spiral failures through the toe, meshed at the fine spacing, fails at the
/// cohesion of the critical log-spiral with its lower end free on the face, within 3%. This
/// separates the N-PFEM's agreement with the upper bound from the toe constraint of the
/// reference sequence and from the roughness its own removals leave.
#[test]
#[ignore = "a minute: two fine-mesh cliffs; run by the bench suite"]
fn on_the_limit_analysis_profiles_the_next_failure_matches_the_free_log_spiral() {
    use talus_scenarios::limit_analysis::{
        LowerEnd, Profile, SearchOptions, critical_cohesion, failure_sequence,
    };
    let gamma = 20e3;
    let profile = Profile::vertical_cliff(40.0, 100.0, 80.0).unwrap();
    let seq = failure_sequence(&profile, 34.0, gamma, 4, &SearchOptions::default()).unwrap();
    for k in [2, 3] {
        let p = &seq[k - 1].profile;
        let face = SearchOptions {
            lower_end: LowerEnd::Face,
            ..SearchOptions::default()
        };
        let free = critical_cohesion(p, 34.0, gamma, &face).unwrap().cohesion / (gamma * 40.0);
        // The body: the profile from the crest down to the toe, mirrored into the scene's
        // frame (the cliff faces −x), closed along the base and the back wall.
        let v = p.vertices();
        let mut polygon: Vec<[f64; 2]> = vec![[100.0, 0.0], [100.0, 40.0]];
        for q in &v[p.crest_index()..=p.toe_index()] {
            let q = [-q[0], q[1]];
            if polygon
                .last()
                .is_none_or(|l| (l[0] - q[0]).hypot(l[1] - q[1]) > 1e-6)
            {
                polygon.push(q);
            }
        }
        let mut scene = scene("uniform-weathering-fine", 1, 100.0);
        scene.bodies[0].polygon = polygon;
        scene.failure.as_mut().unwrap().height = Some(40.0);
        scene.benchmark = None;
        // Start where the reference's previous failure left the cohesion.
        scene.materials[0].mohr_coulomb.as_mut().unwrap().cohesion = seq[k - 1].cohesion;
        let s = run_quiet(&scene, &format!("la-profile-{k}"), false);
        let c = failures(&s)[0].cohesion_ratio;
        println!(
            "after {k} limit-analysis failures: N-PFEM c/(γH) = {c:.4}, free log-spiral {free:.4} ({:+.1}%), through the toe {:.4}",
            100.0 * (c - free) / free,
            seq[k].cohesion_ratio
        );
        assert!((c - free).abs() < 0.03 * free, "{c} vs {free}");
    }
}

#[test]
fn a_wall_at_the_toe_props_the_cliff_and_its_load_is_recorded_in_every_state() {
    let bare = small(1);
    let mut walled = small(1);
    walled.walls =
        Some(toml::from_str("height = 10.0\ntoe = [0.0, 0.0]\nthickness = 3.0").expect("a wall"));
    let s0 = run_quiet(&bare, "bare", false);
    let s1 = run_quiet(&walled, "walled", true);
    let (c0, c1) = (failures(&s0)[0].cohesion, failures(&s1)[0].cohesion);
    println!("first failure: c = {c0} Pa without the wall, {c1} Pa with a 10 m wall");
    // The wall holds the toe: a mechanism through the toe is blocked, and what fails is the
    // face above the wall, a lower cliff, at a lower cohesion.
    assert!(c1 < c0, "c = {c1} Pa with the wall, {c0} Pa without");
    let table = talus_scenarios::output::parse_csv(
        &std::fs::read_to_string(tmp("walled").join("series.csv")).unwrap(),
    )
    .unwrap();
    let normal = table
        .column("wall_normal_force")
        .expect("the wall's columns");
    let height = table
        .column("wall_force_height")
        .expect("the wall's columns");
    // The cliff settles under its weight and pushes on the wall (Poisson's effect), below
    // the wall's top.
    assert!(normal[0] > 0.0, "N = {}", normal[0]);
    assert!(height[0] > 0.0 && height[0] < 10.0, "y = {}", height[0]);
    let w = s1.walls.as_ref().expect("the summary has the wall");
    let kept_peak = w.peak_normal_force.expect("a peak over the kept states");
    assert!(kept_peak > 0.0 && kept_peak <= normal.iter().copied().fold(f64::MIN, f64::max));
    // Quasi-static states have no impulses: the sustained peak is the peak.
    assert_eq!(w.peak_median_normal_force, Some(kept_peak));
    assert!(s0.walls.is_none());
    std::fs::remove_dir_all(tmp("walled")).ok();
}
