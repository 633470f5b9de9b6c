//! Scenes that used to be accepted and then hung, ran out of memory or "completed" with
//! nonsense: each is refused with the field's name (a named regression test per defect).

use talus_scenarios::scene::{ResourceLimits, Scene};

/// The default cliff (fixtures/scenes/default.toml).
fn default_cliff() -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes/default.toml"),
    )
    .unwrap()
}

/// The 45° sliding block (fixtures/scenes/sliding-block-45-c1.toml).
fn sliding_block() -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/scenes/sliding-block-45-c1.toml"),
    )
    .unwrap()
}

/// The sliding block with its polygon replaced by `polygon`.
fn block_shaped(polygon: &str) -> String {
    let block = sliding_block();
    let start = block.find("polygon = [").unwrap();
    let end = start + block[start..].find("\n]\n").unwrap() + 2;
    format!("{}polygon = {polygon}{}", &block[..start], &block[end..])
}

/// `text` with `from` replaced by `to` (which must occur).
fn with(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "no {from:?} in the scene");
    text.replacen(from, to, 1)
}

/// Every problem of `text`, as messages; panics if it is accepted. Each refusal prints a
/// `bad input refused:` line, which the bench report counts.
fn problems(text: &str) -> Vec<String> {
    match Scene::check_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(problems) => {
            eprintln!("bad input refused: {}", problems[0]);
            problems.iter().map(|e| e.to_string()).collect()
        }
    }
}

/// Asserts that some problem of `text` starts with `field` and contains `words`.
fn refused(text: &str, field: &str, words: &str) {
    let all = problems(text);
    assert!(
        all.iter()
            .any(|m| m.starts_with(&format!("{field}:")) && m.contains(words)),
        "expected `{field}: …{words}…`, got {all:#?}"
    );
}

#[test]
fn a_decrement_below_the_float_spacing_of_the_cohesion_is_refused() {
    // decrement = 1e-12 (and 1e-300) at c0 = 500 kPa: c0 − Δc == c0, and the bisection's
    // bracket never narrows below the float spacing: both searches repeated the same state
    // forever.
    for decrement in ["1e-12", "1e-300", "1e-5"] {
        for search in ["bisection", "stepping"] {
            let text = with(
                &with(
                    &default_cliff(),
                    "decrement = 500.0",
                    &format!("decrement = {decrement}"),
                ),
                "search = \"bisection\"",
                &format!("search = \"{search}\""),
            );
            refused(&text, "weathering.decrement", "resolution");
        }
    }
    // At the floor itself, 10⁻⁹ c0 = 0.5 mPa, it is accepted.
    let text = with(&default_cliff(), "decrement = 500.0", "decrement = 5e-4");
    Scene::from_toml_str(&text).unwrap();
}

#[test]
fn a_decrement_above_the_start_cohesion_is_refused() {
    let text = with(&default_cliff(), "decrement = 500.0", "decrement = 600.0e3");
    refused(&text, "weathering.decrement", "must not exceed");
    // No cohesion at all: the run is the one state at c = 0 (a cohesionless cliff fails at
    // once, and says so), whatever the decrement.
    let text = with(&default_cliff(), "cohesion = 500.0e3", "cohesion = 0.0");
    Scene::from_toml_str(&text).unwrap();
}

#[test]
fn a_self_intersecting_boundary_is_refused() {
    // An X-shaped boundary: the block slid 54.5 m where 8.0 m is right.
    let text = with(
        &sliding_block(),
        "vertices = [[-14.142135623730951, -14.14213562373095], [14.142135623730951, 14.14213562373095]]",
        "vertices = [[-14.142135623730951, -14.14213562373095], [14.142135623730951, 14.14213562373095], \
         [14.142135623730951, -14.14213562373095], [-14.142135623730951, 14.14213562373095]]",
    );
    refused(
        &text,
        "boundaries[0].vertices",
        "crosses itself: segments 0 and 2",
    );
    // A boundary that folds back onto itself.
    let text = with(
        &default_cliff(),
        "vertices = [[-100.0, 0.0], [120.0, 0.0]]",
        "vertices = [[-100.0, 0.0], [120.0, 0.0], [50.0, 0.0]]",
    );
    refused(&text, "boundaries[0].vertices", "folds back");
}

#[test]
fn every_contact_law_refuses_unknown_keys() {
    let base = default_cliff();
    let from = r#"contact = { law = "rough" }"#;
    for (contact, key) in [
        (r#"{ law = "rough", bogus = 1 }"#, "bogus"),
        (r#"{ law = "rough", friction_deg = 30.0 }"#, "friction_deg"),
        (r#"{ law = "rough", cohesion = 1.0 }"#, "cohesion"),
        (r#"{ law = "frictionless", bogus = 1 }"#, "bogus"),
        (
            r#"{ law = "frictionless", friction_deg = 30.0 }"#,
            "friction_deg",
        ),
        (r#"{ law = "frictionless", cohesion = 1.0 }"#, "cohesion"),
        (
            r#"{ law = "frictional", friction_deg = 30.0, cohesion = 1.0 }"#,
            "cohesion",
        ),
        (
            r#"{ law = "frictional", friction_deg = 30.0, bogus = 1 }"#,
            "bogus",
        ),
        (
            r#"{ law = "cohesive-frictional", friction_deg = 30.0, cohesion = 1.0, bogus = 1 }"#,
            "bogus",
        ),
    ] {
        let text = with(&base, from, &format!("contact = {contact}"));
        let all = problems(&text);
        assert_eq!(all.len(), 1, "{contact}: {all:#?}");
        assert!(
            all[0].starts_with(&format!(
                "boundaries[0].contact.{key}: unknown field `{key}`"
            )),
            "{contact}: {}",
            all[0]
        );
        assert!(all[0].contains("line 57"), "{contact}: {}", all[0]);
    }
    // The laws still read, with their parameters.
    for contact in [
        r#"{ law = "rough" }"#,
        r#"{ law = "frictionless" }"#,
        r#"{ law = "frictional", friction_deg = 30.0 }"#,
        r#"{ law = "cohesive-frictional", friction_deg = 30.0, cohesion = 1.0 }"#,
    ] {
        let text = with(&base, from, &format!("contact = {contact}"));
        let scene = Scene::from_toml_str(&text).unwrap_or_else(|e| panic!("{contact}: {e}"));
        let back = Scene::from_toml_str(&scene.to_toml_string().unwrap()).unwrap();
        assert_eq!(back, scene);
    }
    let text = with(&base, from, r#"contact = { friction_deg = 30.0 }"#);
    refused(&text, "boundaries[0].contact.law", "missing field `law`");
    let text = with(&base, from, r#"contact = { law = "sticky" }"#);
    refused(
        &text,
        "boundaries[0].contact.law",
        "unknown variant `sticky`",
    );
}

#[test]
fn a_sliding_block_benchmark_must_describe_its_scene() {
    let block = sliding_block();
    Scene::from_toml_str(&block).unwrap();
    // A 30° benchmark on the 45° plane: a 188% "error".
    let text = with(&block, "slope_deg = 45.0", "slope_deg = 30.0");
    refused(
        &text,
        "benchmark.slope_deg",
        "no boundary of the scene is a plane at 30°",
    );
    let text = with(
        &block,
        "[benchmark]\nkind = \"sliding-block\"\nslope_deg = 45.0\nfriction_deg = 20.0",
        "[benchmark]\nkind = \"sliding-block\"\nslope_deg = 45.0\nfriction_deg = 25.0",
    );
    refused(&text, "benchmark.friction_deg", "friction_deg = 20°");
    let text = with(&block, "mass = 4000.0", "mass = 5000.0");
    refused(&text, "benchmark.mass", "weighs 4000 kg");
    let text = with(&block, "interface_area = 2.0", "interface_area = 3.0");
    refused(&text, "benchmark.interface_area", "is 2 m long");
    let text = with(&block, "cohesion = 1000.0      # Pa", "cohesion = 2000.0");
    refused(&text, "benchmark.cohesion", "cohesion of 1000 Pa");
    // A plane at 45° that does not pass through the origin, where the penetration is
    // measured.
    let text = with(
        &block,
        "vertices = [[-14.142135623730951, -14.14213562373095], [14.142135623730951, 14.14213562373095]]",
        "vertices = [[-14.142135623730951, -15.14213562373095], [14.142135623730951, 13.14213562373095]]",
    );
    refused(&text, "benchmark.slope_deg", "through the origin");
    // Gravity not straight down.
    let text = with(&block, "gravity = [0.0, -10.0]", "gravity = [1.0, -10.0]");
    refused(&text, "benchmark.kind", "straight down");
}

#[test]
fn a_uniform_weathering_benchmark_needs_uniform_weathering() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/scenes/nonuniform-weathering-coarse-short.toml"),
    )
    .unwrap()
        + "\n[benchmark]\nkind = \"uniform-weathering\"\n";
    refused(&text, "benchmark.kind", "model = \"uniform\"");
}

#[test]
fn a_body_thinner_than_a_few_spacings_is_refused() {
    // A 1e-7 m body at spacing 0.25: a particle at 378 m/s in the first step.
    let block = sliding_block();
    let tiny = block_shaped("[[0.0, 0.0], [1e-7, 0.0], [1e-7, 1e-7], [0.0, 1e-7]]");
    refused(&tiny, "bodies[0].spacing", "too coarse for this body");
    // A spacing larger than the body (4-6 particles).
    let text = with(&block, "spacing = 0.25", "spacing = 1.5");
    refused(&text, "bodies[0].spacing", "too coarse for this body");
    // A long strip 0.3 m thick at 0.25 m: two particles across.
    let strip = block_shaped("[[0.0, 0.0], [10.0, 0.0], [10.0, 0.3], [0.0, 0.3]]");
    let all = problems(&strip);
    assert!(
        all.iter().any(|m| m.starts_with("bodies[0].spacing:")
            && m.contains("0.3 m across between its edges 0 and 2")),
        "{all:#?}"
    );
    // Three particles across (0.5 m at 0.25 m) is enough; a sharp corner is not a thin part.
    let ok = strip.replace("0.3]", "0.5]");
    assert!(
        !problems(&ok)
            .iter()
            .any(|m| m.starts_with("bodies[0].spacing")),
        "{:#?}",
        problems(&ok)
    );
    let wedge = block_shaped("[[0.0, 0.0], [10.0, 0.0], [10.0, 2.0]]");
    assert!(
        !problems(&wedge)
            .iter()
            .any(|m| m.starts_with("bodies[0].spacing")),
        "{:#?}",
        problems(&wedge)
    );
}

#[test]
fn a_quasi_static_cliff_with_no_base_is_refused() {
    // Without its base the cliff "failed" at once as a whole: 0 failures (exhausted).
    let cliff = default_cliff();
    let start = cliff.find("[[boundaries]]\nname = \"base\"").unwrap();
    let end = start
        + cliff[start..]
            .find("[[boundaries]]\nname = \"back-wall\"")
            .unwrap();
    let text = format!("{}{}", &cliff[..start], &cliff[end..]);
    refused(&text, "bodies[0]", "rests on nothing");
    // A support under it holds it.
    let supported =
        format!("{text}\n[[supports]]\nvertices = [[0.0, 0.0], [100.0, 0.0]]\nfix = \"xy\"\n");
    Scene::from_toml_str(&supported).unwrap();
    // A dynamic scene may fall freely.
    let block = sliding_block();
    let start = block.find("[[boundaries]]").unwrap();
    let end = start + block[start..].find("[output]").unwrap();
    let falling = format!("{}{}", &block[..start], &block[end..]);
    let falling = falling.replace("[benchmark]", "[unused]");
    let falling = falling[..falling.find("[unused]").unwrap()].replace("contact = true\n", "");
    Scene::from_toml_str(&falling).unwrap();
}

#[test]
fn a_body_straddling_a_boundary_is_not_told_to_reverse_it() {
    // The ground cuts through the middle of the cliff.
    let text = with(
        &default_cliff(),
        "vertices = [[-100.0, 0.0], [120.0, 0.0]]",
        "vertices = [[-100.0, 20.0], [99.0, 20.0]]",
    );
    let all = problems(&text);
    let m = all
        .iter()
        .find(|m| m.starts_with("boundaries[0].vertices"))
        .unwrap_or_else(|| panic!("{all:#?}"));
    assert!(m.contains("crosses bodies[0]"), "{m}");
    assert!(!m.contains("reverse"), "{m}");
    // Written backwards, it is.
    let text = with(
        &default_cliff(),
        "vertices = [[-100.0, 0.0], [120.0, 0.0]]",
        "vertices = [[120.0, 0.0], [-100.0, 0.0]]",
    );
    refused(&text, "boundaries[0].vertices", "reverse the vertices?");
}

#[test]
fn messages_say_what_is_wrong_in_plain_numbers() {
    // A polygon on one line: "area 0e0 / 3.5e29 is zero relative to its size".
    let block = sliding_block();
    let flat = block_shaped("[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]");
    refused(&flat, "bodies[0].polygon", "vertices lie on one line");
    // Huge values are written in scientific notation, not in 300 digits.
    let text = with(&block, "dt = 0.01", "dt = -1e300");
    let all = problems(&text);
    assert!(all.iter().any(|m| m.contains("got -1e300")), "{all:#?}");
    assert!(all.iter().all(|m| m.len() < 400), "{all:#?}");
}

#[test]
fn more_than_ten_million_steps_need_a_flag() {
    // 2·10⁹ steps, or a duration of 10¹² s, with no word.
    let block = sliding_block();
    for (from, to) in [
        ("duration = 2.0", "duration = 2.0e7"),
        ("duration = 2.0", "duration = 1e12"),
    ] {
        let scene = Scene::from_toml_str(&with(&block, from, to)).unwrap();
        let needs = scene.resources().unwrap();
        assert!(needs.steps > 10_000_000, "{needs:?}");
        let limits = ResourceLimits {
            max_memory: Some(u64::MAX),
            allow_many_steps: false,
        };
        let refusals = scene.resource_refusals(&needs, &limits);
        assert_eq!(refusals.len(), 1, "{refusals:?}");
        let m = refusals[0].to_string();
        assert!(
            m.starts_with("time.duration:") && m.contains("--allow-many-steps"),
            "{m}"
        );
        let allowed = ResourceLimits {
            allow_many_steps: true,
            ..limits
        };
        assert!(scene.resource_refusals(&needs, &allowed).is_empty());
    }
    // Stepping by 1 mPa through 500 kPa: 5·10⁸ states.
    let text = with(
        &with(&default_cliff(), "decrement = 500.0", "decrement = 1e-3"),
        "search = \"bisection\"",
        "search = \"stepping\"",
    );
    let scene = Scene::from_toml_str(&text).unwrap();
    let needs = scene.resources().unwrap();
    let refusals = scene.resource_refusals(
        &needs,
        &ResourceLimits {
            max_memory: Some(u64::MAX),
            allow_many_steps: false,
        },
    );
    assert_eq!(refusals.len(), 1, "{refusals:?}");
    assert!(refusals[0].to_string().starts_with("weathering.decrement:"));
    // The fixtures need no flag.
    let needs = Scene::from_toml_str(&default_cliff())
        .unwrap()
        .resources()
        .unwrap();
    assert!(needs.steps < 100, "{needs:?}");
}

#[test]
fn a_scene_that_needs_more_memory_than_allowed_is_refused() {
    let cliff = default_cliff();
    let scene = Scene::from_toml_str(&cliff).unwrap();
    let needs = scene.resources().unwrap();
    // The particles are those the run creates.
    assert_eq!(needs.particles, scene.build().unwrap().particles().len());
    let limits = |bytes| ResourceLimits {
        max_memory: Some(bytes),
        allow_many_steps: false,
    };
    assert!(
        scene
            .resource_refusals(&needs, &limits(needs.memory))
            .is_empty()
    );
    let refusals = scene.resource_refusals(&needs, &limits(needs.memory / 2));
    assert_eq!(refusals.len(), 1);
    let m = refusals
        .into_iter()
        .next()
        .unwrap()
        .located_in(&cliff)
        .to_string();
    assert!(
        m.starts_with("bodies[0].spacing:") && m.contains("--max-memory"),
        "{m}"
    );
    assert!(m.contains("line 51"), "{m}");
    // The default cliff at 0.05 m (1.85 M particles) passed check, then ran out of memory in
    // its first factorisation: it needs tens of gigabytes.
    let fine = Scene::from_toml_str(&with(&cliff, "spacing = 2.0", "spacing = 0.05")).unwrap();
    let needs = fine.resources().unwrap();
    assert!(needs.particles > 1_800_000, "{needs:?}");
    assert!(needs.memory > 20 << 30, "{needs:?}");
    assert_eq!(fine.resource_refusals(&needs, &limits(16 << 30)).len(), 1);
}

#[test]
fn active_region_parameters_are_validated_by_field() {
    let remeshing = "remeshing = \"never\"";
    let on = with(
        &sliding_block(),
        remeshing,
        &format!("{remeshing}\nactive_region = true"),
    );
    // The switch alone is a valid scene, and so is its table with valid values.
    assert!(Scene::check_toml_str(&on).is_ok());
    let valid = with(
        &sliding_block(),
        remeshing,
        &format!(
            "{remeshing}\nactive_region = true\n\n[effects.region]\nrings = 3\nwhole_every = 10\n\
             hold = \"predicted\"\nacceleration = 0.01"
        ),
    );
    assert!(Scene::check_toml_str(&valid).is_ok());
    let unknown_hold = with(
        &sliding_block(),
        remeshing,
        &format!("{remeshing}\nactive_region = true\n\n[effects.region]\nhold = \"frozen\""),
    );
    refused(
        &unknown_hold,
        "effects.region.hold",
        "`rest` or `predicted`",
    );
    let bad = with(
        &sliding_block(),
        remeshing,
        &format!(
            "{remeshing}\nactive_region = true\n\n[effects.region]\nspeed = -1.0\n\
             yield_ratio = 1.5\nbalance_tolerance = 0.0\nwhole_every = 0\nacceleration = -1.0"
        ),
    );
    refused(&bad, "effects.region.speed", "non-negative");
    refused(&bad, "effects.region.yield_ratio", "(0, 1]");
    refused(&bad, "effects.region.balance_tolerance", "positive");
    refused(&bad, "effects.region.whole_every", "at least 1");
    refused(&bad, "effects.region.acceleration", "non-negative");
    // Parameters without the switch, and the switch on quasi-static steps.
    let off = with(
        &sliding_block(),
        remeshing,
        &format!("{remeshing}\n\n[effects.region]\nrings = 3"),
    );
    refused(&off, "effects.region", "active_region is false");
    let quasi = with(&on, "inertia = \"dynamic\"", "inertia = \"quasi-static\"");
    refused(&quasi, "effects.active_region", "quasi-static");
}

#[test]
fn the_midpoint_configuration_is_a_time_option_refused_with_an_active_region() {
    let time = "duration = 2.0  # s";
    let midpoint = with(
        &sliding_block(),
        time,
        &format!("{time}\nconfiguration = \"midpoint\""),
    );
    let scene = Scene::from_toml_str(&midpoint).unwrap();
    assert!(scene.simulation_params().unwrap().midpoint_configuration);
    let start = Scene::from_toml_str(&sliding_block()).unwrap();
    assert!(!start.simulation_params().unwrap().midpoint_configuration);
    let remeshing = "remeshing = \"never\"";
    let with_region = with(
        &midpoint,
        remeshing,
        &format!("{remeshing}\nactive_region = true"),
    );
    refused(&with_region, "time.configuration", "active_region");
    let unknown = with(
        &sliding_block(),
        time,
        &format!("{time}\nconfiguration = \"end\""),
    );
    assert!(Scene::check_toml_str(&unknown).is_err());
}

/// The retaining-wall fixture (fixtures/scenes/retaining-wall.toml).
fn retaining_wall() -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/scenes/retaining-wall.toml"),
    )
    .unwrap()
}

#[test]
fn a_wall_that_is_not_a_wall_is_refused_naming_its_field() {
    let scene = retaining_wall();
    Scene::from_toml_str(&scene).expect("the fixture is valid");
    let height = "height = 25.0          # m: h (h/H = 0.625)";
    refused(
        &with(&scene, height, "height = -1.0"),
        "walls.height",
        "at least 0",
    );
    let thickness = "thickness = 2.0        # m: it reaches to x = -2 m";
    refused(
        &with(&scene, thickness, "thickness = 0.0"),
        "walls.thickness",
        "positive",
    );
    // Thinner than the spacing (1.38 m): a particle on one face would touch the other.
    refused(
        &with(&scene, thickness, "thickness = 1.0"),
        "walls.thickness",
        "at least the largest particle spacing",
    );
    // Standing in the cliff instead of in front of it.
    let toe = "toe = [0.0, 0.0]       # m: the foot of its back face, at the cliff's toe";
    refused(
        &with(&scene, toe, "toe = [10.0, 0.0]"),
        "walls",
        "overlaps bodies[0]",
    );
    // A slab through the wall, none of its vertices in it: the cliff with a ledge reaching
    // out over the open side at mid-height.
    let cliff = "polygon = [[0.0, 0.0], [100.0, 0.0], [100.0, 40.0], [0.0, 40.0]]";
    refused(
        &with(
            &scene,
            cliff,
            "polygon = [[0.0, 0.0], [100.0, 0.0], [100.0, 40.0], [0.0, 40.0], [0.0, 12.0], \
             [-10.0, 12.0], [-10.0, 10.0], [0.0, 10.0]]",
        ),
        "walls",
        "overlaps bodies[0]",
    );
    refused(
        // Open to the right: the wall would reach into the rock.
        &with(&scene, toe, "toe = [0.0, 0.0]\nopen_side = \"right\""),
        "walls",
        "overlaps bodies[0]",
    );
    // Standing in the air: debris would slide under it.
    refused(
        &with(&scene, toe, "toe = [0.0, 1.0]"),
        "walls.toe",
        "stands on no boundary (the nearest, `base`, is 1 m from it)",
    );
    // The base stops short of the wall's front foot (x = -2 m).
    refused(
        &with(
            &scene,
            "vertices = [[-100.0, 0.0], [120.0, 0.0]]",
            "vertices = [[-1.0, 0.0], [120.0, 0.0]]",
        ),
        "walls.toe",
        "the wall's foot at (-2, 0) m stands on no boundary",
    );
    refused(
        &with(&scene, "name = \"back-wall\"", "name = \"wall\""),
        "boundaries[1].name",
        "the name of the [walls] boundary",
    );
    refused(
        &with(&scene, "contact = true", "contact = false"),
        "effects.contact",
        "a [walls] table",
    );
    refused(
        &with(&scene, "[walls]\n", "[walls]\nlength = 3.0\n"),
        "walls.length",
        "unknown field",
    );
}

#[test]
fn snapshot_times_are_for_the_continuous_clock_and_apart_by_their_labels_resolution() {
    let cont = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/scenes/retaining-wall-paper-times.toml"),
    )
    .unwrap();
    let times = "snapshot_times = [1.8, 6.3, 8.05, 16.0]";
    refused(
        &with(&cont, times, "snapshot_times = [1.8, 1.803]"),
        "weathering.snapshot_times[1]",
        "at least 0.01 s after",
    );
    refused(
        &with(&cont, times, "snapshot_times = [-1.0]"),
        "weathering.snapshot_times[0]",
        "at least 0",
    );
    let paused = retaining_wall();
    refused(
        &with(
            &paused,
            "[weathering]\n",
            "[weathering]\nsnapshot_times = [1.0]\n",
        ),
        "weathering.snapshot_times",
        "continuous clock",
    );
}
