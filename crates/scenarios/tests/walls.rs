//! Retaining walls (`[walls]`, the paper's section 7): the force on the wall, its point of
//! application and its overturning moment, against the at-rest earth pressure of an elastic
//! backfill; a wall of height 0 changes nothing.

use std::path::{Path, PathBuf};

use talus_scenarios::output::SeriesTable;
use talus_scenarios::output::parse_csv;
use talus_scenarios::run::{Existing, RunOptions, WALL_COLUMNS, run};
use talus_scenarios::scene::Scene;
use talus_scenarios::sweep::{Sweep, SweepOptions, run_sweep};

/// Backfill: an elastic block H = 4 m high and 8 m wide on a frictionless base, between a
/// frictionless boundary on its right and the wall on its left, in one quasi-static step.
const H: f64 = 4.0;
const RHO: f64 = 2000.0;
const G: f64 = 10.0;
const NU: f64 = 0.25;

fn backfill(wall: &str) -> Scene {
    backfill_on("frictionless", wall)
}

/// The backfill on a base of contact law `base`.
fn backfill_on(base: &str, wall: &str) -> Scene {
    let text = format!(
        r#"
gravity = [0.0, -{G}]

[scene]
name = "backfill"

[time]
dt = 1.0
duration = 1.0

[effects]
inertia = "quasi-static"

[[materials]]
name = "soil"
density = {RHO}
elastic = {{ young = 1.0e7, poisson = {NU} }}

[[bodies]]
name = "backfill"
material = "soil"
spacing = 0.25
polygon = [[0.0, 0.0], [8.0, 0.0], [8.0, {H}], [0.0, {H}]]

[[boundaries]]
name = "base"
vertices = [[-10.0, 0.0], [20.0, 0.0]]
contact = {{ law = "{base}" }}

[[boundaries]]
name = "right"
vertices = [[8.0, -1.0], [8.0, 10.0]]
contact = {{ law = "frictionless" }}

{wall}

[output]
series_interval = 0.0
"#
    );
    Scene::from_toml_str(&text).expect("a valid scene")
}

fn out(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talus-walls-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_quietly(scene: &Scene, dir: &Path) -> talus_scenarios::run::Summary {
    let mut options = RunOptions::new(dir);
    options.existing = Existing::Replace;
    options.progress = false;
    options.frames = false;
    options.plots = false;
    run(scene, &options).expect("the run completes")
}

/// The last row's value of `column` in the run's series.
fn last(dir: &Path, column: &str) -> f64 {
    let table = parse_csv(&std::fs::read_to_string(dir.join("series.csv")).unwrap()).unwrap();
    *table
        .column(column)
        .expect("the column exists")
        .last()
        .unwrap()
}

#[test]
fn an_elastic_backfill_pushes_on_a_smooth_wall_with_the_at_rest_pressure_at_a_third_of_its_height()
{
    let scene = backfill(
        r#"[walls]
height = 6.0
toe = [0.0, 0.0]
thickness = 1.0
contact = { law = "frictionless" }"#,
    );
    let dir = out("k0");
    let summary = run_quietly(&scene, &dir);
    // Plane strain, no lateral strain: σ_xx = K0 σ_yy with K0 = ν / (1 − ν), σ_yy = −ρ g (H − y).
    let k0 = NU / (1.0 - NU);
    let thrust = k0 * RHO * G * H * H / 2.0;
    let n = last(&dir, "wall_normal_force");
    let y = last(&dir, "wall_force_height");
    let m = last(&dir, "wall_overturning_moment");
    let t = last(&dir, "wall_shear_force");
    eprintln!(
        "N = {n} (K0 thrust {thrust}), y = {y} (H/3 = {}), M = {m}, T = {t}",
        H / 3.0
    );
    // The thrust balances the stress the block carries: exact to the solver's tolerance. Its
    // height comes from forces lumped at the particles of the wall's face, 0.25 m apart.
    assert!(
        (n / thrust - 1.0).abs() < 1e-3,
        "N = {n}, K0 ρ g H²/2 = {thrust}"
    );
    assert!(
        (y / (H / 3.0) - 1.0).abs() < 0.02,
        "y = {y}, H/3 = {}",
        H / 3.0
    );
    // About the toe, with no shear: the thrust at a third of the height.
    assert!(
        (m / (thrust * H / 3.0) - 1.0).abs() < 0.02,
        "M = {m}, K0 ρ g H³/6 = {}",
        thrust * H / 3.0
    );
    // A smooth wall carries no shear.
    assert!(t.abs() < 1e-6 * thrust, "T = {t}");
    let w = summary.walls.expect("the summary has the wall");
    assert_eq!(w.height, 6.0);
    assert!((w.height_over_h - 1.5).abs() < 1e-12);
    assert!(!w.buried, "the backfill stands below the wall's top");
    assert!(w.final_cover.is_none());
    assert_eq!(w.peak_normal_force, Some(n));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_backfill_mirrored_and_moved_pushes_on_its_wall_alike() {
    // The backfill of the test above, mirrored about x = 4 m and moved 3 m up, on a base at
    // y = 3 m: the wall on its right, open to the right, its toe at (8, 3). The mirrored
    // grid is meshed with some diagonals the other way, so the two agree to the mesh (10⁻⁴
    // measured), not to the bit.
    let left = backfill(
        r#"[walls]
height = 6.0
toe = [0.0, 0.0]
thickness = 1.0
contact = { law = "frictionless" }"#,
    );
    let mut right = left.clone();
    let walls = right.walls.as_mut().unwrap();
    walls.toe = [8.0, 3.0];
    walls.open_side = talus_scenarios::scene::OpenSide::Right;
    right.bodies[0].polygon = vec![[0.0, 3.0], [8.0, 3.0], [8.0, 3.0 + H], [0.0, 3.0 + H]];
    right.boundaries[0].vertices = vec![[-10.0, 3.0], [20.0, 3.0]];
    right.boundaries[1].vertices = vec![[0.0, 13.0], [0.0, 2.0]];
    let (a, b) = (out("left"), out("right"));
    run_quietly(&left, &a);
    run_quietly(&right, &b);
    let scale = last(&a, "wall_overturning_moment").abs();
    for column in WALL_COLUMNS {
        let (x, y) = (last(&a, column), last(&b, column));
        eprintln!("{column}: {x} against {y}");
        assert!(
            (x - y).abs() <= 1e-3 * x.abs() + 1e-9 * scale,
            "{column}: {x} on the left, {y} on the right"
        );
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn a_rough_wall_holds_the_settling_backfill_up_and_so_carries_it_downwards() {
    let mut scene = backfill("[walls]\nheight = 6.0\ntoe = [0.0, 0.0]\nthickness = 1.0");
    // The whole settlement in one step: the friction fixed point needs more than its default
    // 10 solves here (after 10 its slip mismatch is 2·10⁻³ m).
    scene.solver.friction_iterations = Some(40);
    let dir = out("rough");
    run_quietly(&scene, &dir);
    let (n, t) = (
        last(&dir, "wall_normal_force"),
        last(&dir, "wall_shear_force"),
    );
    eprintln!("N = {n}, T = {t}");
    // The block settles under its weight; the rough face holds its edge, so the body pulls
    // the wall down (T > 0), within the rough law's |q| ≤ 10 p.
    assert!(n > 0.0, "N = {n}");
    assert!(
        t > 1e-3 * n && t <= 10.0 * n * (1.0 + 1e-6),
        "T = {t}, N = {n}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_rough_base_does_not_squeeze_the_foot_of_a_rough_wall() {
    // The particle at the foot of the wall touches two rough boundaries at a right angle.
    // With μ = 10 on both, the base's friction could balance any wall normal force and the
    // wall's friction the base's (a squeeze the step's program does not fix); the corner's
    // friction is lowered so that it cannot (boundary.rs, cap_corner_friction).
    let wall = "[walls]\nheight = 6.0\ntoe = [0.0, 0.0]\nthickness = 1.0";
    let mut smooth = backfill(wall);
    let mut rough = backfill_on("rough", wall);
    smooth.solver.friction_iterations = Some(40);
    rough.solver.friction_iterations = Some(40);
    let (dir_s, dir_r) = (out("rough-wall-smooth-base"), out("rough-wall-rough-base"));
    run_quietly(&smooth, &dir_s);
    run_quietly(&rough, &dir_r);
    let k0 = NU / (1.0 - NU);
    let thrust = k0 * RHO * G * H * H / 2.0;
    let (n_s, t_s) = (
        last(&dir_s, "wall_normal_force"),
        last(&dir_s, "wall_shear_force"),
    );
    let (n_r, t_r) = (
        last(&dir_r, "wall_normal_force"),
        last(&dir_r, "wall_shear_force"),
    );
    eprintln!(
        "smooth base: N = {n_s} ({} K0), T = {t_s}; rough base: N = {n_r} ({} K0), T = {t_r}",
        n_s / thrust,
        n_r / thrust
    );
    // A base that holds the block's foot takes part of its lateral load: an elastic solution
    // with both faces bonded (linear triangles, 64 × 32 cells) has the wall's thrust fall
    // from 0.85 to 0.41 K0 ρ g H²/2 when the base is bonded too. The squeeze raised it
    // instead, to 3.06 times, with an upward shear.
    assert!(
        n_r > 0.0 && n_r < n_s,
        "N = {n_r} on a rough base, {n_s} on a smooth one"
    );
    assert!(
        t_r > 0.0,
        "the settling backfill pulls the wall down: T = {t_r}"
    );
    let _ = std::fs::remove_dir_all(&dir_s);
    let _ = std::fs::remove_dir_all(&dir_r);
}

#[test]
fn a_wall_of_height_zero_is_no_wall() {
    let none = backfill("");
    let zero = backfill("[walls]\nheight = 0.0\ntoe = [0.0, 0.0]");
    let (a, b) = (out("none"), out("zero"));
    let sa = run_quietly(&none, &a);
    let sb = run_quietly(&zero, &b);
    assert!(sb.walls.is_none());
    let ta = std::fs::read_to_string(a.join("series.csv")).unwrap();
    let tb = std::fs::read_to_string(b.join("series.csv")).unwrap();
    // The plain series has no wall-time column: the two are equal bit for bit.
    assert!(!ta.lines().next().unwrap().contains(WALL_COLUMNS[0]));
    assert_eq!(ta, tb);
    assert_eq!(sa.area, sb.area);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// The series of the run in `dir`.
fn read_series(dir: &Path) -> SeriesTable {
    parse_csv(&std::fs::read_to_string(dir.join("series.csv")).unwrap()).unwrap()
}

/// The fixture `name`'s scene.
fn fixture(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"));
    Scene::from_file(path).expect("the fixture is valid")
}

#[test]
fn a_coarse_short_sweep_of_two_walls_runs_and_its_wall_less_case_is_the_section_6_run() {
    // Section 6: v_front = 0.01 m/yr, κ = 10¹⁰; section 7: 0.1 m/yr, κ = 10⁹, the same front
    // speed in simulated time (3.17 m/s). The sweep runs section 7's front with no wall and
    // with a 20 m wall; its case with no wall and the section-6 run are one in simulated
    // time: the same steps, solves and meshes, and the same numbers but for what the front's
    // real speed does in the landslides' real time (nanometres of front).
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/sweeps/retaining-wall-coarse-short.toml");
    let sweep = Sweep::from_file(&file).expect("the fixture sweep is valid");
    assert_eq!(sweep.cases.len(), 2);
    let dir = out("sweep");
    let mut options = SweepOptions::new(&dir);
    options.progress = false;
    let report = run_sweep(&sweep, &options).expect("the sweep runs");
    assert!(report.combined.is_some(), "every case finished");
    for name in [
        "sweep.json",
        "sweep.csv",
        "crest-retreat.svg",
        "wall-force.svg",
        "design-force.svg",
        "profiles-final.svg",
    ] {
        assert!(dir.join(name).is_file(), "no {name}");
    }
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "a header and a row a case:\n{csv}");

    // The wall of 20 m: its load in every row, pushed by the cliff, and in the summary.
    let walled = dir.join(&sweep.cases[1].folder);
    let table = read_series(&walled);
    let normal = table
        .column("wall_normal_force")
        .expect("the wall's columns");
    assert!(normal.iter().all(|f| f.is_finite()));
    assert!(
        normal[0] > 0.0,
        "the cliff pushes on the wall at its start: {}",
        normal[0]
    );
    let height = table.column("wall_force_height").unwrap();
    assert!(
        height
            .iter()
            .all(|y| !y.is_finite() || (0.0..=20.0).contains(y))
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(walled.join("summary.json")).unwrap())
            .unwrap();
    let peak = summary["walls"]["peak_normal_force"].as_f64().unwrap();
    assert_eq!(
        peak,
        normal.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );
    assert_eq!(summary["walls"]["height_over_h"].as_f64(), Some(0.5));

    // The case with no wall against the section-6 run.
    let six = fixture("nonuniform-weathering-coarse-short-paused");
    let a = out("six");
    let sa = run_quietly(&six, &a);
    let b = dir.join(&sweep.cases[0].folder);
    let (ta, tb) = (read_series(&a), read_series(&b));
    assert_eq!(ta.names, tb.names, "no wall columns at h = 0");
    assert!(!tb.names.iter().any(|n| WALL_COLUMNS.contains(&n.as_str())));
    let sb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("summary.json")).unwrap()).unwrap();
    let landslides = sa.front.as_ref().unwrap().landslides.len();
    assert!(landslides >= 1, "the short run has its first landslide");
    assert_eq!(
        sb["front"]["landslides"].as_array().unwrap().len(),
        landslides
    );
    assert!(sb.get("walls").is_none());
    let column =
        |t: &talus_scenarios::output::SeriesTable, name: &str| t.column(name).unwrap().to_vec();
    let dynamic = sa.front.as_ref().unwrap().dynamic_time;
    let year = talus_scenarios::pfem::material::SECONDS_PER_YEAR;
    let (v6, v7) = (0.01 / year, 0.1 / year);
    let mut compared = 0;
    for (name, (ca, cb)) in ta.names.iter().zip(ta.columns.iter().zip(&tb.columns)) {
        if matches!(name.as_str(), "wall_time" | "t_real" | "t_real_years") {
            continue;
        }
        assert_eq!(ca.len(), cb.len());
        let scale = ca
            .iter()
            .filter(|x| x.is_finite())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = ca.iter().zip(cb).fold(0.0f64, |m, (x, y)| {
            if x.is_nan() && y.is_nan() {
                m
            } else {
                m.max((x - y).abs())
            }
        });
        eprintln!("{name}: worst {worst:.3e} of {scale:.3e}");
        let bound = match name.as_str() {
            // Counts and the clock: the same steps, solves and meshes.
            "t" | "phase" | "free_particles" | "remeshed" | "iterations" | "solver_fallbacks"
            | "substeps" | "contacts" | "region_dofs" | "region_cones" | "region_resolves" => 0.0,
            // On the paused clock a landslide's own time is real time one to one, in which the
            // front moves at its real speed: ten times further in section 7 (3.2 nm/s against
            // 0.32 nm/s). That is the one difference in the physics.
            "w_front" => dynamic * (v7 - v6) * (1.0 + 1e-6),
            "wf_over_h" => dynamic * (v7 - v6) * (1.0 + 1e-6) / 40.0,
            // The nanometres of front carry into the rest at about 10⁻⁹ of its scale.
            // (the penetration, nearly zero, at 10⁻¹⁴ m).
            _ => 1e-8 * scale.max(1e-6),
        };
        assert!(
            worst <= bound,
            "{name}: differs by {worst:e}, more than {bound:e}"
        );
        compared += 1;
    }
    // The real time is κ times the weathering time w plus the dynamic time t − w, one to one.
    let t = column(&ta, "t");
    for (i, (x, y)) in column(&ta, "t_real")
        .iter()
        .zip(column(&tb, "t_real"))
        .enumerate()
    {
        let w = (x - y) / 9.0e9;
        assert!(
            w >= -1e-12 && w <= t[i] + 1e-9,
            "row {i}: weathering time {w} of {} s",
            t[i]
        );
        let expected = 1.0e9 * w + (t[i] - w);
        assert!(
            (y - expected).abs() <= 1e-9 * y.abs().max(1.0),
            "row {i}: t_real {y} against {expected}"
        );
    }
    assert!(compared > 15);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The wall's two faces go on into the base below its toe: a particle at the heel (the foot
/// of the back face) that has sunk 0.1 mm into the base and moved 25 mm behind the face lies
/// 25 mm inside the wall, the face's normal pushing it back out. On the outline alone, open
/// at the toe, it lay past the outline's end: 25 mm away from the wall, its normal from the
/// end's vertex pointing under the wall (the cliff's toe particle was let through there, and
/// in the corner with the base the step's friction fixed point did not converge).
#[test]
fn a_particle_sunk_into_the_base_at_the_wall_s_heel_lies_inside_the_wall() {
    let scene = backfill(
        r#"[walls]
height = 6.0
toe = [0.0, 0.0]
thickness = 1.0"#,
    );
    let spec = scene.walls.as_ref().unwrap();
    let boundary = |vertices: Vec<[f64; 2]>| {
        talus_scenarios::pfem::RigidBoundary::new(
            "wall",
            vertices,
            talus_scenarios::pfem::ContactLaw::Rough,
        )
        .unwrap()
    };
    let wall = scene
        .resolved_boundaries()
        .into_iter()
        .find(|b| b.name == talus_scenarios::scene::WALL_BOUNDARY)
        .unwrap();
    let (closed, open) = (boundary(wall.vertices), boundary(spec.polyline()));
    let back = spec.back_normal();
    let heel = [spec.toe[0] - 0.025 * back[0], spec.toe[1] - 1e-4];
    let (gap, normal) = closed.signed_distance(heel);
    assert!((gap + 0.025).abs() < 1e-12, "{gap}");
    assert_eq!(normal, back);
    // The open outline: past its end, away from the wall.
    let (gap, normal) = open.signed_distance(heel);
    assert!(gap > 0.0 && normal[0] * back[0] < 0.0, "{gap} {normal:?}");
    // Above the toe's level the two are the same wall.
    for y in [1e-4, 1.0, 5.9] {
        let p = [heel[0], spec.toe[1] + y];
        assert_eq!(closed.signed_distance(p), open.signed_distance(p));
    }
}
