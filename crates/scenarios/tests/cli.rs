//! The `talus` program: `check` and `run` refuse bad scenes with the field's name and write
//! nothing; `check` accepts the fixtures.

use std::path::{Path, PathBuf};
use std::process::Command;

fn talus() -> Command {
    Command::new(env!("CARGO_BIN_EXE_talus"))
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talus-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The sliding-block fixture with `from` replaced by `to` (which must occur).
fn broken(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixture("sliding-block-45-c0")).unwrap();
    assert!(text.contains(from), "the fixture has `{from}`");
    let path = dir.join("scene.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn check_accepts_the_fixtures() {
    for name in [
        "sliding-block-45-c0",
        "sliding-block-60-c10",
        "default",
        "block-runout",
        "uniform-weathering-coarse",
        "uniform-weathering-fine",
        "uniform-weathering-very-fine",
    ] {
        let out = talus().arg("check").arg(fixture(name)).output().unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("valid"));
    }
}

#[test]
fn bad_scenes_are_refused_naming_the_field_and_nothing_is_written() {
    let cases = [
        (
            "negative density",
            "density = 2000.0",
            "density = -2000.0",
            "density",
        ),
        ("ν = 0.5", "poisson = 0.2", "poisson = 0.5", "poisson"),
        (
            "unknown key",
            "[time]",
            "[time]\nspeed_of_light = 3.0e8",
            "speed_of_light",
        ),
        (
            "empty polygon",
            "polygon = [",
            "polygon = [] \nunused = [",
            "polygon",
        ),
    ];
    for (what, from, to, field) in cases {
        let dir = scratch(&what.replace([' ', '='], "-"));
        let scene = broken(&dir, from, to);
        let check = talus().arg("check").arg(&scene).output().unwrap();
        assert!(!check.status.success(), "{what}: check accepted it");
        let msg = String::from_utf8_lossy(&check.stderr);
        assert!(msg.contains(field), "{what}: check said `{msg}`");

        let out_dir = dir.join("out");
        let run = talus()
            .args(["run", "--quiet"])
            .arg(&scene)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert!(!run.status.success(), "{what}: run accepted it");
        let msg = String::from_utf8_lossy(&run.stderr);
        assert!(msg.contains(field), "{what}: run said `{msg}`");
        assert!(!out_dir.exists(), "{what}: run wrote {}", out_dir.display());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `check` reports every problem of a scene, not only the first.
#[test]
fn check_lists_every_problem() {
    let dir = scratch("two-problems");
    let text = std::fs::read_to_string(fixture("sliding-block-45-c0"))
        .unwrap()
        .replacen("density = 2000.0", "density = -2000.0", 1)
        .replacen("spacing = 0.25", "spacing = -0.25", 1);
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let out = talus().arg("check").arg(&scene).output().unwrap();
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("density") && msg.contains("spacing"), "{msg}");
    assert!(msg.contains("2 problems"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A quasi-static column far too soft for its weight: its first step fails (run_failure.rs).
const CRUSHED_COLUMN: &str = r#"
gravity = [0.0, -10.0]

[scene]
name = "crushed-column"

[time]
dt = 1.0
duration = 3.0

[effects]
inertia = "quasi-static"
remeshing = "never"

[[materials]]
name = "jelly"
density = 2000.0
elastic = { young = 1.0e4, poisson = 0.3 }

[[bodies]]
name = "column"
material = "jelly"
spacing = 0.25
polygon = [[0.0, 0.0], [1.0, 0.0], [1.0, 4.0], [0.0, 4.0]]

[[boundaries]]
name = "base"
vertices = [[-5.0, 0.0], [5.0, 0.0]]
contact = { law = "rough" }
"#;

#[test]
fn exit_codes_say_what_went_wrong() {
    let dir = scratch("exit-codes");
    let code = |cmd: &mut Command| cmd.output().unwrap().status.code();
    // 2: usage, and an invalid scene.
    assert_eq!(code(talus().args(["run", "--no-such-flag"])), Some(2));
    let bad = broken(&dir, "density = 2000.0", "density = -2000.0");
    assert_eq!(code(talus().arg("check").arg(&bad)), Some(2));
    assert_eq!(
        code(
            talus()
                .args(["run", "-q"])
                .arg(&bad)
                .arg("--out")
                .arg(dir.join("o"))
        ),
        Some(2)
    );
    // 3: a file that cannot be read, an output folder that cannot be made.
    assert_eq!(
        code(talus().arg("check").arg(dir.join("missing.toml"))),
        Some(3)
    );
    let column = dir.join("column.toml");
    std::fs::write(&column, CRUSHED_COLUMN).unwrap();
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "").unwrap();
    let out = talus()
        .args(["run", "-q"])
        .arg(fixture("sliding-block-45-c0"))
        .arg("--out")
        .arg(blocker.join("out"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 4: the solver stopped the run; the summary says why.
    let out = talus()
        .args(["run", "-q", "--no-plots"])
        .arg(&column)
        .arg("--out")
        .arg(dir.join("column-out"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("column-out/summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn errors_name_the_scene_file() {
    let dir = scratch("names-the-file");
    // Not TOML at all: run used to say "duplicate key" without the file.
    let scene = broken(&dir, "[time]", "[time]\ndt = 0.01");
    let check = talus().arg("check").arg(&scene).output().unwrap();
    let run = talus()
        .args(["run", "-q"])
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    for (what, out) in [("check", check), ("run", run)] {
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(
            msg.contains(&format!("{}: duplicate key `dt`", scene.display())),
            "{what}: {msg}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn help_says_what_a_bare_talus_does_and_lists_every_output() {
    let help = talus().arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.contains("With no command, talus runs its default scene"),
        "{help}"
    );
    for code in ["0 ", "2 ", "3 ", "4 ", "130 "] {
        assert!(
            help.contains(&format!("\n  {code}")),
            "exit code {code}: {help}"
        );
    }
    let run = talus().args(["run", "--help"]).output().unwrap();
    let run = String::from_utf8_lossy(&run.stdout);
    for file in [
        "summary.json",
        "series.csv",
        "frames.pvd",
        "kinetic_energy.svg",
        "slide_distance.svg",
        "retreat.svg",
        "profile.svg",
        "onset-N.svg",
        "crest_retreat.svg",
        "deposit.svg",
        "damage-LABEL.svg",
    ] {
        assert!(run.contains(file), "{file}: {run}");
    }
}

#[test]
fn check_and_run_refuse_a_scene_beyond_the_memory_or_step_limits() {
    let dir = scratch("limits");
    let default = fixture("default");
    let out = talus()
        .args(["check", "--max-memory", "1M"])
        .arg(&default)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(
        msg.contains("bodies[0].spacing: the run would need about") && msg.contains("line 51"),
        "{msg}"
    );
    let out = talus()
        .args(["check", "--max-memory", "8G"])
        .arg(&default)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("of memory (8.6 GB allowed)"));
    // run refuses before it writes anything.
    let out_dir = dir.join("out");
    let run = talus()
        .args(["run", "-q", "--max-memory", "1M"])
        .arg(&default)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(!out_dir.exists());
    // 2·10⁷ steps need the flag.
    let long = broken(&dir, "duration = 2.0", "duration = 2.0e5");
    let out = talus().arg("check").arg(&long).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("time.duration: the run would take"));
    let out = talus()
        .args(["check", "--allow-many-steps"])
        .arg(&long)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `check` builds no mesh: a million particles take well under a second in a release build
/// (it took 21 s when it meshed them); the bar here allows a test build on a busy machine.
#[test]
fn check_is_fast_at_a_million_particles() {
    let dir = scratch("fast-check");
    let text = std::fs::read_to_string(fixture("default"))
        .unwrap()
        .replacen("spacing = 2.0", "spacing = 0.068", 1);
    let scene = dir.join("cliff.toml");
    std::fs::write(&scene, text).unwrap();
    let start = std::time::Instant::now();
    let out = talus()
        .args(["check", "--max-memory", "1T"])
        .arg(&scene)
        .output()
        .unwrap();
    let elapsed = start.elapsed();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("1002250 particles"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(elapsed.as_secs_f64() < 5.0, "check took {elapsed:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_never_mixes_with_an_earlier_one_in_its_folder() {
    let dir = scratch("out-policy");
    let out = dir.join("out");
    let run = |scene: &Path, force: bool| {
        let mut cmd = talus();
        cmd.args(["run", "-q", "--no-plots"])
            .arg(scene)
            .arg("--out")
            .arg(&out);
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    let long = fixture("sliding-block-45-c0");
    let first = run(&long, false);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(out.join("frames_000020.vtu").exists());
    let manifest = std::fs::read_to_string(out.join("talus-run.json")).unwrap();
    assert!(manifest.contains("\"completed\""), "{manifest}");
    assert!(manifest.contains("frames_000020.vtu"), "{manifest}");

    // A shorter run into the same folder is refused, and touches nothing.
    let short = broken(&dir, "duration = 2.0", "duration = 0.2");
    let refused = run(&short, false);
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("earlier run") && err.contains("--force"),
        "{err}"
    );
    assert!(out.join("frames_000020.vtu").exists());

    // With --force the earlier run is cleared first: only the new run's frames are left.
    let replaced = run(&short, true);
    assert!(
        replaced.status.success(),
        "{}",
        String::from_utf8_lossy(&replaced.stderr)
    );
    assert!(out.join("frames_000002.vtu").exists());
    assert!(!out.join("frames_000003.vtu").exists());
    assert!(!out.join("frames_000020.vtu").exists());

    // A folder with files of anything else is never cleared.
    let other = dir.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let refused = talus()
        .args(["run", "-q", "--force"])
        .arg(&long)
        .arg("--out")
        .arg(&other)
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(other.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}
