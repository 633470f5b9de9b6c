//! Scene files: the fixtures parse, build and match their references; bad input is refused
//! with a message naming the field; what a scene switches on reaches the simulation.

use std::path::PathBuf;

use talus_scenarios::pfem::conic::KktSolver;
use talus_scenarios::pfem::{Inertia, Remeshing, Scaling, SimulationParams, StepParams};
use talus_scenarios::scene::{Benchmark, Scene, SceneError};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes")
}

fn fixture_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixtures())
        .expect("fixtures/scenes exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// A small valid scene; tests replace parts of it.
const BASE: &str = r#"
gravity = [0.0, -10.0]

[scene]
name = "base"

[time]
dt = 0.01
duration = 0.1

[[materials]]
name = "rock"
density = 2000.0

[materials.elastic]
young = 1.0e9
poisson = 0.2

[[bodies]]
name = "block"
material = "rock"
spacing = 0.25
polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]

[[boundaries]]
name = "ground"
vertices = [[-10.0, 0.0], [10.0, 0.0]]
contact = { law = "frictional", friction_deg = 30.0 }
"#;

/// `BASE` with `from` replaced by `to` (which must occur).
fn base_with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "BASE has no {from:?}");
    BASE.replacen(from, to, 1)
}

/// The error of reading `text`, as a message. Each refusal prints a `bad input refused:`
/// line, which the bench report counts.
fn refused(text: &str) -> String {
    match Scene::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            eprintln!("bad input refused: {e}");
            e.to_string()
        }
    }
}

/// The slide of the centre of mass down a slope at `beta_deg` (the slope rises along
/// (cos β, sin β)).
fn slide(start: [f64; 2], now: [f64; 2], beta_deg: f64) -> f64 {
    let b = beta_deg.to_radians();
    -((now[0] - start[0]) * b.cos() + (now[1] - start[1]) * b.sin())
}

/// The paper's reference S = ½ (g sin β − g cos β tan φ − cA/m) t², 0 where that is ≤ 0.
fn reference_slide(benchmark: &Benchmark, g: f64, t: f64) -> f64 {
    match *benchmark {
        Benchmark::SlidingBlock {
            slope_deg,
            friction_deg,
            cohesion,
            interface_area,
            mass,
        } => {
            let (b, phi) = (slope_deg.to_radians(), friction_deg.to_radians());
            let a = g * b.sin() - g * b.cos() * phi.tan() - cohesion * interface_area / mass;
            (0.5 * a * t * t).max(0.0)
        }
        _ => unreachable!("only sliding blocks here"),
    }
}

#[test]
fn every_fixture_parses_and_builds() {
    let files = fixture_files();
    assert_eq!(
        files.len(),
        27,
        "six sliding blocks, three uniformly weathering cliffs, thirteen under a weathering front \
         (six paused and event runs to the end, four on the paper's times, two short ones, and \
         the 2.5 m paused run of the active-region bench), three with a retaining wall (to the \
         end, on the paper's times, and to the end on 2.5 m and the event clock), the block \
         run-out and the default: {files:?}"
    );
    for path in files {
        let scene = Scene::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let stem = path.file_stem().unwrap().to_str().unwrap();
        assert_eq!(scene.name(), stem, "the scene is named after its file");
        assert!(!scene.description().is_empty());
        let sim = scene
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!sim.particles().is_empty());
        if stem.starts_with("retaining-wall") {
            // The wall is a boundary of its own, and the front that of section 6 in
            // simulated time: 0.1 m/yr at κ = 10⁹ (0.1 m/yr on the event clock, κ → 0).
            assert_eq!(scene.wall_boundary(), Some(scene.boundaries.len()));
            assert_eq!(sim.boundaries().len(), scene.boundaries.len() + 1);
            let front = scene
                .weathering
                .as_ref()
                .unwrap()
                .front_params()
                .unwrap()
                .unwrap();
            let year = talus_scenarios::pfem::material::SECONDS_PER_YEAR;
            if front.clock == talus_scenarios::pfem::front::ClockMode::Event {
                assert!((front.front.front_speed() - 0.1 / year).abs() < 1e-20);
            } else {
                let per_sim_second = front.front.front_speed() * front.time_scale;
                assert!((per_sim_second - 0.01 / year * 1e10).abs() < 1e-12);
            }
        }
        if stem.starts_with("sliding-block") {
            let m = sim.particles().total_mass();
            assert!((m - 4000.0).abs() <= 40.0, "{stem}: mass {m} kg/m");
            assert!(matches!(
                scene.benchmark,
                Some(Benchmark::SlidingBlock { mass: 4000.0, .. })
            ));
            let e = sim.effects();
            assert!(e.gravity && e.contact && !e.plasticity);
            assert_eq!(
                (e.inertia, e.remeshing),
                (Inertia::Dynamic, Remeshing::Never)
            );
            assert_eq!(scene.time.steps(), 200);
            assert_eq!(scene.gravity, [0.0, -10.0]);
        }
    }
}

/// Each sliding-block file's header states the reference at t = 2 s that its benchmark table
/// gives.
#[test]
fn sliding_block_headers_state_their_reference() {
    for path in fixture_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let scene = Scene::from_toml_str(&text).unwrap();
        let Some(benchmark @ Benchmark::SlidingBlock { .. }) = &scene.benchmark else {
            continue;
        };
        let s = reference_slide(benchmark, 10.0, 2.0);
        let header: String = text
            .lines()
            .take_while(|l| l.starts_with('#') || l.is_empty())
            .collect::<Vec<_>>()
            .join("\n");
        if s > 0.0 {
            let stated = format!("S = {s:.4} m at t = 2 s");
            assert!(
                header.contains(&stated),
                "{}: no {stated:?}",
                path.display()
            );
        } else {
            assert!(header.contains("sticks"), "{}", path.display());
        }
    }
}

/// The six sliding blocks, run as written: at t = 2 s the slide is within 1% of the
/// reference, or under 1 mm where the block sticks.
#[test]
fn sliding_block_fixtures_match_the_reference() {
    for path in fixture_files() {
        let scene = Scene::from_file(&path).unwrap();
        let Some(benchmark @ Benchmark::SlidingBlock { slope_deg, .. }) = &scene.benchmark else {
            continue;
        };
        let slope_deg = *slope_deg;
        let mut sim = scene.build().unwrap();
        let start = sim.particles().centre_of_mass();
        for _ in 0..scene.time.steps() {
            sim.step().unwrap();
        }
        assert!((sim.time() - scene.time.duration).abs() < 1e-9);
        let g = scene.gravity[0].hypot(scene.gravity[1]);
        let exact = reference_slide(benchmark, g, sim.time());
        let s = slide(start, sim.particles().centre_of_mass(), slope_deg);
        if exact > 0.0 {
            assert!(
                (s - exact).abs() <= 0.01 * exact,
                "{}: S = {s} m, reference {exact} m",
                scene.name()
            );
        } else {
            assert!(s.abs() < 1e-3, "{}: stuck block moved {s} m", scene.name());
        }
    }
}

/// The block run-out scene runs to its end, the block reaching the flat ground.
#[test]
fn the_block_runout_scene_runs() {
    let scene = Scene::from_file(fixtures().join("block-runout.toml")).unwrap();
    let mut sim = scene.build().unwrap();
    let n = sim.particles().len();
    assert!((200..=500).contains(&n), "{n} particles");
    let e = *sim.effects();
    assert!(e.gravity && e.contact && e.plasticity);
    assert_eq!(e.remeshing, Remeshing::EveryStep);
    let mass = sim.particles().total_mass();
    for _ in 0..scene.time.steps() {
        sim.step().unwrap();
    }
    // The block's front has run out past the toe (x = 0) onto the flat ground.
    let front = sim
        .particles()
        .position
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(front > 0.5, "front at x = {front}");
    assert_eq!(sim.particles().total_mass(), mass);
    assert_eq!(sim.stats().remeshes, scene.time.steps());
}

/// The default scene (built into `talus`) is the paper's cliff on a 2 m mesh: it runs its
/// four failures by bisection, each at a lower cohesion and a larger retreat than the last.
#[test]
fn the_default_scene_runs_four_failures() {
    use talus_scenarios::run::{RunOptions, run};
    let scene = Scene::from_file(fixtures().join("default.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("talus-default-{}", std::process::id()));
    let mut options = RunOptions::new(&dir);
    options.progress = false;
    options.frames = false;
    let s = run(&scene, &options).unwrap();
    let f = s.failures.as_deref().unwrap();
    assert_eq!(f.len(), 4);
    for w in f.windows(2) {
        assert!(w[1].cohesion < w[0].cohesion);
        assert!(w[1].crest_retreat.unwrap() > w[0].crest_retreat.unwrap());
    }
    // The first failure near the limit-analysis value even on this coarse mesh.
    let r = f[0].reference.as_ref().unwrap();
    assert!(r.cohesion_ratio_error.abs() < 0.1, "{r:?}");
    for file in ["retreat.svg", "profile.svg", "onset-1.svg", "summary.json"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
}

#[test]
fn the_base_scene_builds() {
    let scene = Scene::from_toml_str(BASE).unwrap();
    let sim = scene.build().unwrap();
    assert!((sim.particles().total_mass() - 4000.0).abs() < 40.0);
    assert_eq!(sim.boundaries().len(), 1);
    assert_eq!(sim.boundaries()[0].name(), "ground");
}

#[test]
fn a_negative_density_is_refused() {
    let e = refused(&base_with("density = 2000.0", "density = -2000.0"));
    assert_eq!(
        e,
        "materials[0].density: must satisfy 0 < ρ < ∞, got -2000 (line 13, column 11)"
    );
}

#[test]
fn an_incompressible_material_is_refused() {
    let e = refused(&base_with("poisson = 0.2", "poisson = 0.5"));
    assert_eq!(
        e,
        "materials[0].elastic.poisson: must satisfy 0 ≤ ν < 0.5, got 0.5 (line 17, column 11)"
    );
}

#[test]
fn an_unknown_key_is_refused_with_its_line() {
    let e = refused(&base_with("poisson = 0.2", "poison = 0.2"));
    assert!(
        e.starts_with("materials[0].elastic.poison: unknown field `poison`"),
        "{e}"
    );
    assert!(e.ends_with("(line 17, column 1)"), "{e}");
    // In an inline table, a top-level table, and in the scene's top level.
    let e = refused(&base_with(
        "friction_deg = 30.0 }",
        "friction_deg = 30.0, cohesion = 1.0 }",
    ));
    assert!(
        e.starts_with("boundaries[0].contact.cohesion: unknown field `cohesion`"),
        "{e}"
    );
    let e = refused(&base_with("duration = 0.1", "duration = 0.1\nsteps = 10"));
    assert!(e.starts_with("time.steps: unknown field `steps`"), "{e}");
    assert!(e.contains("line 10"), "{e}");
    let e = refused(&format!("colour = \"red\"\n{BASE}"));
    assert!(e.starts_with("colour: unknown field `colour`"), "{e}");
    // Gravity written below a table header falls into that table: the message says so.
    let text = BASE.replacen("gravity = [0.0, -10.0]\n", "", 1).replacen(
        "duration = 0.1",
        "duration = 0.1\ngravity = [0.0, -10.0]",
        1,
    );
    let e = refused(&text);
    assert!(
        e.starts_with("time.gravity: unknown field `gravity`"),
        "{e}"
    );
    assert!(e.contains("gravity is a top-level key"), "{e}");
}

#[test]
fn an_empty_or_self_intersecting_polygon_is_refused() {
    let polygon = "polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]";
    let e = refused(&base_with(polygon, "polygon = []"));
    assert_eq!(
        e,
        "bodies[0].polygon: needs at least 3 vertices, got 0 (line 23, column 11)"
    );
    let e = refused(&base_with(
        polygon,
        "polygon = [[0.0, 0.0], [3.0, 1.0], [3.0, 0.0], [0.0, 2.0]]",
    ));
    assert!(
        e.starts_with("bodies[0].polygon: self-intersecting, edges 0 and 2 meet"),
        "{e}"
    );
    let e = refused(&base_with(
        polygon,
        "polygon = [[0.0, 0.0], [2.0, 0.0, 1.0], [2.0, 1.0], [0.0, 1.0]]",
    ));
    assert!(
        e.starts_with("bodies[0].polygon: vertex 1 has 3 coordinates"),
        "{e}"
    );
}

#[test]
fn an_unknown_material_is_refused() {
    let e = refused(&base_with("material = \"rock\"", "material = \"rok\""));
    assert_eq!(
        e,
        "bodies[0].material: no material named \"rok\" (the materials are \"rock\") \
         (line 21, column 12)"
    );
}

#[test]
fn a_missing_required_field_is_refused() {
    let e = refused(&base_with("spacing = 0.25\n", ""));
    assert!(
        e.starts_with("bodies[0].spacing: missing field `spacing`"),
        "{e}"
    );
    assert!(e.contains("line 19"), "{e}");
    let e = refused(&base_with("name = \"base\"\n", ""));
    assert!(e.starts_with("scene.name: missing field `name`"), "{e}");
    let e = refused(&base_with("[time]\ndt = 0.01\nduration = 0.1\n", ""));
    assert!(e.contains("missing field `time`"), "{e}");
}

#[test]
fn a_non_positive_time_step_is_refused() {
    for dt in ["0.0", "-0.01"] {
        let e = refused(&base_with("dt = 0.01", &format!("dt = {dt}")));
        let shown = dt.parse::<f64>().unwrap();
        assert_eq!(
            e,
            format!("time.dt: must be positive, got {shown} (line 8, column 6)")
        );
    }
    let e = refused(&base_with("dt = 0.01", "dt = 1.0"));
    assert!(
        e.starts_with("time.dt: must not exceed time.duration (0.1 s), got 1 s"),
        "{e}"
    );
    let e = refused(&base_with("dt = 0.01", "dt = nan"));
    assert!(
        e.starts_with("time.dt: must be a finite number, got NaN"),
        "{e}"
    );
}

#[test]
fn further_bad_values_are_refused_naming_the_field() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "spacing = 0.25",
            "spacing = -1",
            "bodies[0].spacing: must be positive, got -1",
        ),
        (
            "name = \"base\"",
            "name = \"Base scene\"",
            "scene.name: must use only lower-case letters, digits, '-', '_' and '.' (not first), got \"Base scene\"",
        ),
        (
            "vertices = [[-10.0, 0.0], [10.0, 0.0]]",
            "vertices = [[-10.0, 0.0]]",
            "boundaries[0].vertices: needs at least 2 vertices, got 1",
        ),
        (
            "vertices = [[-10.0, 0.0], [10.0, 0.0]]",
            "vertices = [[10.0, 0.0], [-10.0, 0.0]]",
            "boundaries[0].vertices: bodies[0] (\"block\") lies on the right-hand side of this boundary",
        ),
        (
            "friction_deg = 30.0",
            "friction_deg = 90.0",
            "boundaries[0].contact.friction_deg: must satisfy 0 ≤ φ < 90, got 90",
        ),
        (
            "law = \"frictional\"",
            "law = \"sticky\"",
            "boundaries[0].contact.law: unknown variant `sticky`",
        ),
        (
            "young = 1.0e9",
            "young = 0.0",
            "materials[0].elastic.young: must satisfy 0 < E < ∞, got 0",
        ),
        (
            "duration = 0.1",
            "duration = 0.1\ntheta1 = 0.0",
            "time.theta1: must satisfy 0 < θ ≤ 1, got 0",
        ),
        (
            "gravity = [0.0, -10.0]",
            "gravity = [0.0, -10.0, 0.0]",
            "gravity: has 3 coordinates; write a point as [x, y]",
        ),
    ];
    for (from, to, expected) in cases {
        let e = refused(&base_with(from, to));
        assert!(e.starts_with(expected), "{to}: {e}");
    }
    let tail: &[(&str, &str)] = &[
        (
            "[output]\nframe_interval = -0.1",
            "output.frame_interval: must be at least 0, got -0.1",
        ),
        (
            "[mesh]\nalpha = 0.5",
            "mesh.alpha: must satisfy 1 ≤ α ≤ 3, got 0.5",
        ),
        (
            "[solver]\ntolerance = 0.0",
            "solver.tolerance: must satisfy 0 < tolerance < 1, got 0",
        ),
        (
            "[solver]\nmax_iterations = 0",
            "solver.max_iterations: must be at least 1",
        ),
        (
            "[solver]\nkkt = \"mumps\"",
            "solver.kkt: unknown variant `mumps`",
        ),
        (
            "[solver]\nmax_halvings = 40",
            "solver.max_halvings: must be at most 20, got 40",
        ),
        (
            "[scaling]\nstress = -1.0",
            "scaling.stress: must be positive, got -1",
        ),
        (
            "[effects]\nremeshing = { every = 0 }",
            "effects.remeshing.every: must be at least 1, got 0",
        ),
        (
            "[effects]\nremeshing = \"sometimes\"",
            "effects.remeshing: unknown variant `sometimes`",
        ),
        (
            "[effects]\ninertia = \"static\"",
            "effects.inertia: unknown variant `static`",
        ),
        (
            "[effects]\nplasticity = true",
            "effects.plasticity: is on, but no material has a [mohr_coulomb] table",
        ),
        (
            "[benchmark]\nkind = \"sliding-block\"\nslope_deg = 95.0\nfriction_deg = 20.0\n\
             cohesion = 0.0\ninterface_area = 2.0\nmass = 4000.0",
            "benchmark.slope_deg: must satisfy 0 < β < 90, got 95",
        ),
        (
            "[benchmark]\nkind = \"landslide\"",
            "benchmark.kind: unknown variant `landslide`",
        ),
        (
            "[[supports]]\nvertices = [[0.0, 0.0]]\nfix = \"z\"",
            "supports[0].fix: unknown variant `z`",
        ),
        (
            "[[materials]]\nname = \"rock\"\ndensity = 1.0\nelastic = { young = 1.0, poisson = 0.0 }",
            "materials[1].name: \"rock\" is already the name of materials[0]",
        ),
        (
            "[[bodies]]\nname = \"slab\"\nmaterial = \"rock\"\nspacing = 0.25\n\
             polygon = [[1.0, 0.5], [3.0, 0.5], [3.0, 1.5], [1.0, 1.5]]",
            "bodies[1].polygon: overlaps bodies[0] (\"block\")",
        ),
        (
            "[[materials]]\nname = \"soil\"\ndensity = 1800.0\nelastic = { young = 1.0e7, poisson = 0.3 }\n\
             mohr_coulomb = { cohesion = 1.0e3, friction_deg = 30.0, dilation_deg = 35.0 }",
            "materials[1].mohr_coulomb.dilation_deg: must satisfy 0 ≤ ψ ≤ φ (friction_deg = 30), got 35",
        ),
    ];
    for (table, expected) in tail {
        let e = refused(&format!("{BASE}\n{table}\n"));
        assert!(e.starts_with(expected), "{table}: {e}");
        assert!(e.contains("(line "), "{table}: no line in {e}");
    }
    let no_bodies = base_with(
        "[[bodies]]\nname = \"block\"\nmaterial = \"rock\"\nspacing = 0.25\n\
         polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]\n",
        "",
    );
    let e = refused(&format!("bodies = []\n{no_bodies}"));
    assert!(e.starts_with("bodies: the scene has no bodies"), "{e}");
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = base_with("dt = 0.01", "dt = -1.0")
        .replacen("density = 2000.0", "density = 0.0", 1)
        .replacen("poisson = 0.2", "poisson = 0.7", 1)
        .replacen("spacing = 0.25", "spacing = 0.0", 1);
    let problems = Scene::check_toml_str(&text).unwrap_err();
    let fields: Vec<&str> = problems.iter().map(|p| p.field().unwrap()).collect();
    assert_eq!(
        fields,
        [
            "time.dt",
            "materials[0].density",
            "materials[0].elastic.poisson",
            "bodies[0].spacing"
        ]
    );
    assert!(problems.iter().all(|p| p.location().is_some()));
    assert!(
        problems
            .iter()
            .all(|p| matches!(p, SceneError::Invalid { .. }))
    );
}

#[test]
fn a_support_must_fix_something() {
    let fixed = Scene::from_toml_str(&format!(
        "{BASE}\n[[supports]]\nname = \"left\"\nvertices = [[0.0, 0.0], [0.0, 1.0]]\nfix = \"x\"\n"
    ))
    .unwrap()
    .build()
    .unwrap();
    let p = fixed.particles();
    let n_fixed = p.fixed.iter().filter(|f| f[0]).count();
    assert_eq!(n_fixed, 5, "the left edge at h = 0.25 has 5 particles");
    assert!(p.fixed.iter().all(|f| !f[1]));
    for (k, f) in p.fixed.iter().enumerate() {
        assert_eq!(f[0], p.position[k][0].abs() < 1e-9);
    }
    let e = Scene::from_toml_str(&format!(
        "{BASE}\n[[supports]]\nvertices = [[5.0, 5.0]]\nfix = \"xy\"\n"
    ))
    .unwrap()
    .build()
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("supports[0].vertices: fixes no particle"),
        "{e}"
    );
}

#[test]
fn the_effect_switches_reach_the_simulation() {
    // Defaults: gravity, dynamic, no remeshing; contact because there is a boundary;
    // no plasticity because no material has a strength.
    let sim = Scene::from_toml_str(BASE).unwrap().build().unwrap();
    let e = *sim.effects();
    assert!(e.gravity && e.contact && !e.plasticity);
    assert_eq!(
        (e.inertia, e.remeshing),
        (Inertia::Dynamic, Remeshing::Never)
    );

    let text = format!(
        "{BASE}\n[effects]\ngravity = false\ninertia = \"quasi-static\"\ncontact = false\n\
         remeshing = {{ every = 10 }}\n"
    );
    let e = *Scene::from_toml_str(&text)
        .unwrap()
        .build()
        .unwrap()
        .effects();
    assert!(!e.gravity && !e.contact && !e.plasticity);
    assert_eq!(
        (e.inertia, e.remeshing),
        (Inertia::QuasiStatic, Remeshing::Every(10))
    );

    // A strength turns plasticity on unless the scene says otherwise; no boundary, no contact.
    let text = BASE
        .replacen(
            "poisson = 0.2\n",
            "poisson = 0.2\n\n[materials.mohr_coulomb]\ncohesion = 5.0e3\nfriction_deg = 30.0\ndilation_deg = 0.0\n",
            1,
        )
        .replacen(
            "[[boundaries]]\nname = \"ground\"\nvertices = [[-10.0, 0.0], [10.0, 0.0]]\ncontact = { law = \"frictional\", friction_deg = 30.0 }\n",
            "",
            1,
        );
    let scene = Scene::from_toml_str(&text).unwrap();
    let sim = scene.build().unwrap();
    let e = *sim.effects();
    assert!(e.plasticity && !e.contact);
    assert!(sim.particles().cohesion.iter().all(|&c| c == 5.0e3));
    let e = *Scene::from_toml_str(&format!("{text}\n[effects]\nplasticity = false\n"))
        .unwrap()
        .build()
        .unwrap()
        .effects();
    assert!(!e.plasticity);
    let e = refused(&format!("{text}\n[effects]\ncontact = true\n"));
    assert!(
        e.starts_with("effects.contact: is on, but the scene has no [[boundaries]]"),
        "{e}"
    );
}

#[test]
fn the_parameters_reach_the_simulation() {
    let text = format!(
        "{BASE}\n[mesh]\nalpha = 1.4\n\n[solver]\ntolerance = 1e-9\nmax_iterations = 50\n\
         kkt = \"qdldl\"\niterative_refinement = true\nmax_halvings = 2\nfriction_iterations = 5\nslip_tolerance = 1e-4\n\
         non_associated = \"lagged-pressure\"\npressure_tolerance = 0.05\n\
         yield_radius_floor = 25.0\n\n\
         [scaling]\nstress = 1.0e4\nlength = 2.0\n"
    )
    .replacen("duration = 0.1", "duration = 0.1\ntheta2 = 0.5", 1);
    let sim = Scene::from_toml_str(&text).unwrap().build().unwrap();
    let p = sim.params();
    assert_eq!(p.alpha, 1.4);
    assert_eq!(p.max_halvings, 2);
    assert_eq!(p.friction_iterations, 5);
    assert_eq!(p.slip_tolerance, 1e-4);
    assert_eq!(
        p.non_associated,
        talus_scenarios::pfem::NonAssociated::LaggedPressure
    );
    assert_eq!(p.pressure_tolerance, 0.05);
    for bad in ["0.0", "1.0", "nan"] {
        let e = refused(&text.replacen(
            "pressure_tolerance = 0.05",
            &format!("pressure_tolerance = {bad}"),
            1,
        ));
        assert!(e.contains("solver.pressure_tolerance"), "{e}");
    }
    assert_eq!(p.step.yield_radius_floor, 25.0);
    for bad in ["-1.0", "nan", "inf"] {
        let e = refused(&text.replacen(
            "yield_radius_floor = 25.0",
            &format!("yield_radius_floor = {bad}"),
            1,
        ));
        assert!(e.contains("solver.yield_radius_floor"), "{e}");
    }
    let e = refused(&text.replacen("\"lagged-pressure\"", "\"mapped\"", 1));
    assert!(e.contains("non_associated"), "{e}");
    assert_eq!((p.step.dt, p.step.theta1, p.step.theta2), (0.01, 1.0, 0.5));
    assert_eq!(p.step.gravity, [0.0, -10.0]);
    assert_eq!(p.step.scaling, Scaling::new(1.0e4, 2.0).unwrap());
    let s = &p.step.solver;
    assert_eq!(
        (s.tol_gap_abs, s.tol_feas, s.tol_infeas_rel),
        (1e-9, 1e-9, 1e-9)
    );
    assert_eq!(s.max_iter, 50);
    assert_eq!(s.kkt_solver, KktSolver::Qdldl);
    assert!(s.iterative_refinement);
}

/// The defaults the documentation states are pfem's and conic's.
#[test]
fn the_documented_defaults_hold() {
    let text = BASE.replacen("gravity = [0.0, -10.0]\n", "", 1);
    let scene = Scene::from_toml_str(&text).unwrap();
    assert_eq!(scene.gravity, [0.0, -9.81]);
    assert_eq!((scene.time.theta1, scene.time.theta2), (1.0, 1.0));
    assert_eq!(scene.output.frame_interval, 0.0);
    assert_eq!(scene.output.series_interval, 0.0);
    let sim = scene.build().unwrap();
    let p = sim.params();
    let defaults = SimulationParams::new(p.step.clone());
    assert_eq!(p.alpha, 1.3);
    assert_eq!(defaults.alpha, 1.3);
    assert_eq!((p.max_halvings, p.friction_iterations), (4, 10));
    assert_eq!(p.slip_tolerance, 1e-3);
    assert_eq!(
        p.non_associated,
        talus_scenarios::pfem::NonAssociated::Davis
    );
    assert_eq!(p.pressure_tolerance, 1e-2);
    assert_eq!(
        (defaults.non_associated, defaults.pressure_tolerance),
        (p.non_associated, p.pressure_tolerance)
    );
    assert_eq!(p.step.solver.tol_gap_abs, 1e-9);
    assert_eq!(p.step.solver.max_iter, 200);
    assert_eq!(p.step.solver.kkt_solver, KktSolver::DEFAULT);
    assert!(!p.step.solver.iterative_refinement);
    // The scaling: ρ g H with H = 1 m (the block's height), ρ = 2000 kg/m³, g = 9.81.
    assert_eq!(p.step.scaling, Scaling::for_body(1.0, 2000.0, 9.81, 0.0));
    // The pressure cones' radius floor: 10⁻⁶ ρ g H.
    assert_eq!(p.step.yield_radius_floor, 1e-6 * 2000.0 * 9.81 * 1.0);
    let _: &StepParams = &p.step;
}

#[test]
fn integers_are_accepted_for_reals() {
    let text = base_with("density = 2000.0", "density = 2000")
        .replacen("spacing = 0.25", "spacing = 1", 1)
        // At a spacing of 1 m the block must be at least 2 m thick.
        .replacen(
            "[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]",
            "[[0, 0], [4, 0], [4, 2], [0, 2]]",
            1,
        )
        .replacen("friction_deg = 30.0", "friction_deg = 30", 1);
    let scene = Scene::from_toml_str(&text).unwrap();
    assert_eq!(scene.materials[0].density, 2000.0);
    assert_eq!(scene.bodies[0].polygon[2], [4.0, 2.0]);
}

#[test]
fn a_scene_reads_back_as_written() {
    for path in fixture_files() {
        let scene = Scene::from_file(&path).unwrap();
        let text = scene.to_toml_string().unwrap();
        let again = Scene::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(again, scene, "{}", path.display());
    }
}

/// Two bodies sharing an edge: the sites on it are filled once, so the masses add up.
#[test]
fn bodies_sharing_an_edge_share_its_particles() {
    let text = format!(
        "{BASE}\n[[bodies]]\nname = \"top\"\nmaterial = \"rock\"\nspacing = 0.25\n\
         polygon = [[0.0, 1.0], [2.0, 1.0], [2.0, 2.0], [0.0, 2.0]]\n"
    );
    let sim = Scene::from_toml_str(&text).unwrap().build().unwrap();
    let p = sim.particles();
    for i in 0..p.len() {
        for j in 0..i {
            let d =
                (p.position[i][0] - p.position[j][0]).hypot(p.position[i][1] - p.position[j][1]);
            assert!(d > 1e-6, "particles {j} and {i} coincide");
        }
    }
    assert!((p.total_mass() - 8000.0).abs() < 80.0, "{}", p.total_mass());
    assert!((sim.area() - 4.0).abs() < 1e-9, "area {}", sim.area());
}

/// A re-entrant corner (a cliff's toe) is meshed as drawn, not bridged.
#[test]
fn a_re_entrant_corner_is_not_bridged() {
    let text = base_with(
        "polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]",
        "polygon = [[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]]",
    );
    let sim = Scene::from_toml_str(&text).unwrap().build().unwrap();
    assert!((sim.area() - 6.0).abs() < 1e-9, "area {}", sim.area());
    assert!((sim.particles().total_mass() - 12_000.0).abs() < 1e-6);
}

#[test]
fn a_missing_file_names_its_path() {
    let e = Scene::from_file("no/such/scene.toml").unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }));
    assert!(e.to_string().starts_with("no/such/scene.toml: "), "{e}");
}

/// The example of `docs/scenes.md` builds, and the messages the page shows are the ones its
/// example gives with the page's changes.
#[test]
fn the_documented_example_and_messages_hold() {
    let doc = std::fs::read_to_string(fixtures().join("../../docs/scenes.md")).unwrap();
    let start = doc.find("```toml\n").unwrap() + "```toml\n".len();
    let example = &doc[start..start + doc[start..].find("```").unwrap()];
    let sim = Scene::from_toml_str(example).unwrap().build().unwrap();
    assert!((sim.particles().total_mass() - 4000.0).abs() < 40.0);
    for (from, to) in [
        ("spacing = 0.25", "spacing = -1"),
        ("poisson = 0.2", "poisson = 0.5"),
        ("poisson = 0.2", "poison = 0.2"),
        ("material = \"rock\"", "material = \"rok\""),
        ("spacing = 0.25\n", ""),
    ] {
        let e = refused(&example.replacen(from, to, 1));
        assert!(
            doc.contains(&format!("\n{e}\n")),
            "docs/scenes.md lacks {e:?}"
        );
    }
}

#[test]
fn bad_weathering_failure_and_debris_values_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(fixtures().join("default.toml")).unwrap();
    assert!(Scene::from_toml_str(&text).is_ok());
    let with = |from: &str, to: &str| {
        assert!(text.contains(from), "default.toml has no {from:?}");
        text.replacen(from, to, 1)
    };
    let cases = [
        (
            with("decrement = 500.0", "decrement = 0.0"),
            "weathering.decrement",
        ),
        (with("index = 3.5e-3", "index = -1.0"), "failure.index"),
        (
            with("max_failures = 4", "max_failures = 0"),
            "failure.max_failures",
        ),
        (
            with("handling = \"remove\"", "handling = \"keep\""),
            "handling",
        ),
        (
            with("resurface = \"reseed\"", "resurface = \"smooth\""),
            "resurface",
        ),
    ];
    for (bad, field) in cases {
        let e = refused(&bad);
        assert!(e.contains(field), "{field}: {e}");
    }
    // Re-seeding (the fixture's setting) fills the cliff at one spacing: a second body at
    // another is refused.
    let two = text.clone()
        + r#"
[[bodies]]
name = "cap"
material = "rock"
spacing = 1.0
polygon = [[40.0, 40.0], [44.0, 40.0], [44.0, 44.0], [40.0, 44.0]]
"#;
    let e = refused(&two);
    assert!(e.contains("debris.resurface"), "{e}");
    // With one spacing it is accepted and reaches the run's parameters; "keep" is the
    // default.
    use talus_scenarios::pfem::recession::Resurface;
    let scene = Scene::from_toml_str(&text).unwrap();
    assert_eq!(
        scene.recession_params().unwrap().unwrap().resurface,
        Resurface::Reseed
    );
    let scene = Scene::from_toml_str(&with("resurface = \"reseed\"\n", "")).unwrap();
    assert_eq!(
        scene.recession_params().unwrap().unwrap().resurface,
        Resurface::Keep
    );
}

#[test]
fn bad_front_weathering_values_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(
        fixtures().join("nonuniform-weathering-paper-times-coarse-k1.00e10.toml"),
    )
    .unwrap();
    let scene = Scene::from_toml_str(&text).unwrap();
    // The fixture's front reaches the run's parameters: 0.01 m/yr in m/s, W_D, κ and the
    // default motion thresholds.
    let params = scene
        .weathering
        .as_ref()
        .unwrap()
        .front_params()
        .unwrap()
        .unwrap();
    let per_second = 0.01 / talus_scenarios::pfem::material::SECONDS_PER_YEAR;
    assert!((params.front.front_speed() - per_second).abs() < 1e-12 * per_second);
    assert_eq!(params.front.width(), 2.0);
    assert_eq!(params.time_scale, 1.0e10);
    assert_eq!(
        params.motion,
        talus_scenarios::pfem::front::MotionThresholds::default()
    );
    // The fixture keeps the front moving; without a `clock` line weathering pauses.
    assert_eq!(
        params.clock,
        talus_scenarios::pfem::front::ClockMode::Continuous
    );
    let line = "clock = \"continuous\"";
    assert!(text.contains(line));
    let paused = text
        .lines()
        .filter(|l| !l.starts_with(line))
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(
        Scene::from_toml_str(&paused)
            .unwrap()
            .weathering
            .as_ref()
            .unwrap()
            .front_params()
            .unwrap()
            .unwrap()
            .clock,
        talus_scenarios::pfem::front::ClockMode::Paused,
        "weathering pauses during motion unless the scene says otherwise"
    );
    let with = |from: &str, to: &str| {
        assert!(text.contains(from), "the fixture has no {from:?}");
        text.replacen(from, to, 1)
    };
    let cases = [
        (
            with(
                "front_speed_per_year = 0.01",
                "front_speed_per_year = -0.01",
            ),
            "weathering.front_speed_per_year",
        ),
        (
            with(
                "front_speed_per_year = 0.01",
                "front_speed_per_year = 0.01\nfront_speed = 1e-9",
            ),
            "weathering.front_speed",
        ),
        (
            with("front_speed_per_year = 0.01", ""),
            "weathering.front_speed",
        ),
        (with("width = 2.0", "width = 0.0"), "weathering.width"),
        (
            with("time_scale = 1.0e10", "time_scale = 0.5"),
            "weathering.time_scale",
        ),
        (
            with(
                "time_scale = 1.0e10",
                "time_scale = 1.0e10\nstop_speed = 1.0",
            ),
            "weathering.stop_speed",
        ),
        (
            with(
                "time_scale = 1.0e10",
                "time_scale = 1.0e10\nstart_speed = 0.0",
            ),
            "weathering.start_speed",
        ),
        (
            with(
                "time_scale = 1.0e10",
                "time_scale = 1.0e10\nquiet_time = -1.0",
            ),
            "weathering.quiet_time",
        ),
        (
            with("clock = \"continuous\"", "clock = \"sometimes\""),
            "clock",
        ),
        (
            with(
                "exposed = [[[0.0, 0.0], [0.0, 40.0], [100.0, 40.0]]]",
                "exposed = []",
            ),
            "weathering.exposed",
        ),
        (
            with(
                "exposed = [[[0.0, 0.0], [0.0, 40.0], [100.0, 40.0]]]",
                "exposed = [[[0.0, 0.0]]]",
            ),
            "weathering.exposed[0]",
        ),
        (
            with("inertia = \"dynamic\"", "inertia = \"quasi-static\""),
            "effects.inertia",
        ),
        (
            with("remeshing = \"when-moved\"", "remeshing = \"never\""),
            "effects.remeshing",
        ),
        (
            with("handling = \"keep\"", "handling = \"remove\""),
            "debris.handling",
        ),
        (
            with(
                "handling = \"keep\"",
                "handling = \"keep\"\nresurface = \"reseed\"",
            ),
            "debris.resurface",
        ),
        (text.clone() + "\n[failure]\nmax_failures = 4\n", "failure"),
    ];
    for (bad, field) in cases {
        let e = refused(&bad);
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn the_event_clock_and_the_run_length_are_validated_naming_the_field() {
    let text = std::fs::read_to_string(fixtures().join("nonuniform-weathering-coarse-event.toml"))
        .unwrap();
    let scene = Scene::from_toml_str(&text).unwrap();
    let params = scene
        .weathering
        .as_ref()
        .unwrap()
        .front_params()
        .unwrap()
        .unwrap();
    assert_eq!(params.clock, talus_scenarios::pfem::front::ClockMode::Event);
    assert_eq!(params.time_scale, 1.0, "no κ on the event clock");
    let Some(talus_scenarios::scene::WeatheringSpec::Front {
        until, until_cap, ..
    }) = &scene.weathering
    else {
        panic!("a front scene");
    };
    assert_eq!(*until, Some(talus_scenarios::scene::Until::End));
    assert_eq!(*until_cap, Some(1.2));
    let with = |from: &str, to: &str| {
        assert!(text.contains(from), "the fixture has no {from:?}");
        text.replacen(from, to, 1)
    };
    let paused = with(
        "clock = \"event\"",
        "clock = \"paused\"\ntime_scale = 1.0e10",
    );
    let cases = [
        (
            with(
                "clock = \"event\"",
                "clock = \"event\"\ntime_scale = 1.0e10",
            ),
            "weathering.time_scale",
        ),
        (
            with("clock = \"event\"", "clock = \"paused\"")
                .replacen("onset_step = 0.25", "", 1)
                .replacen("onset_tolerance = 0.01", "", 1),
            "weathering.time_scale",
        ),
        (
            paused.replacen("onset_step = 0.25", "", 1),
            "weathering.onset_tolerance",
        ),
        (
            with("onset_step = 0.25", "onset_step = 0.0"),
            "weathering.onset_step",
        ),
        (
            with("onset_tolerance = 0.01", "onset_tolerance = 0.5"),
            "weathering.onset_tolerance",
        ),
        (with("\nuntil = \"end\"", "\n"), "weathering.until"),
        (with("\nuntil = \"end\"", "\nuntil = \"ever\""), "until"),
        (
            with("\nuntil = \"end\"", "\nuntil = -0.5"),
            "weathering.until",
        ),
        (with("\nuntil_cap = 1.2", "\n"), "weathering.until_cap"),
        (
            with("\nuntil_cap = 1.2", "\nuntil_cap = 0.0"),
            "weathering.until_cap",
        ),
        (
            with("\nuntil = \"end\"", "\nuntil = 0.4"),
            "weathering.until_cap",
        ),
    ];
    for (bad, field) in cases {
        let e = refused(&bad);
        assert!(e.contains(field), "{field}: {e}");
    }
    // A WF/H to reach, without a cap, is a run length of its own.
    let to_wf = with("\nuntil = \"end\"", "\nuntil = 0.4").replacen("\nuntil_cap = 1.2", "\n", 1);
    assert!(Scene::from_toml_str(&to_wf).is_ok());
}

/// The structured backend's warm start is on by default, off for a uniform-weathering
/// bisection (whose trials jump between distant cohesions), and `[solver] warm_start` sets
/// it either way.
#[test]
fn the_warm_start_default_follows_the_search_and_the_solver_table_overrides_it() {
    let warm = |file: &str, edit: &dyn Fn(String) -> String| {
        let text = std::fs::read_to_string(fixtures().join(file)).unwrap();
        let scene = Scene::from_toml_str(&edit(text)).unwrap();
        scene.solver_settings().unwrap().warm_start
    };
    let same = |t: String| t;
    let bisect = |t: String| t.replace("search = \"stepping\"", "search = \"bisection\"");
    let with = |on: &'static str| move |t: String| format!("{t}\n[solver]\nwarm_start = {on}\n");
    assert!(warm("nonuniform-weathering-coarse-short.toml", &same));
    assert!(warm("uniform-weathering-fine.toml", &same), "stepping");
    assert!(!warm("uniform-weathering-fine.toml", &bisect));
    assert!(!warm("default.toml", &same), "the default scene bisects");
    assert!(warm("default.toml", &with("true")));
    assert!(!warm("sliding-block-45-c1.toml", &with("false")));
}
