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
