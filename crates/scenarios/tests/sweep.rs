//! Sweeps: a sweep stopped half-way and run again finishes without running its finished
//! cases again, and its combined outputs equal an uninterrupted sweep's (wall times
//! aside); a changed scene runs its case again; two shards run as separate processes and
//! collected give the same combined outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

use talus_scenarios::run::{MANIFEST, Manifest};
use talus_scenarios::sweep::{
    CaseOutcome, CaseState, Sweep, SweepOptions, case_state, collect, run_sweep,
};

fn talus() -> Command {
    Command::new(env!("CARGO_BIN_EXE_talus"))
}

fn scene_fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.toml"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talus-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sweep of the sliding block over its interface cohesion (with the reference's, side by
/// side), shortened to `duration` (s), with both kinds of plot; written into `dir` as
/// `sweep.toml` with `base` the scene at `base`.
fn write_sweep(dir: &Path, base: &Path, cohesions: &[f64], duration: f64) -> PathBuf {
    let values = format!("{cohesions:?}");
    let text = format!(
        r#"base = "{base}"

[sweep]
name = "cohesion"
mode = "zip"

[overrides]
"time.duration" = {duration:?}

[[parameters]]
path = "boundaries.slope.contact.cohesion"
name = "cohesion"
values = {values}

[[parameters]]
path = "benchmark.cohesion"
values = {values}

[[plots]]
name = "slide"
kind = "series"
x = "t"
y = "slide_distance"

[[plots]]
name = "design"
kind = "summary"
x = "cohesion"
y = ["benchmark.slide", "benchmark.reference_slide"]
"#,
        base = base.display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The combined outputs of the sweep in `dir` with the wall times taken out: `sweep.json`
/// without each case's `wall_times`, `sweep.csv` without its last column (`wall_time`),
/// and the plots.
fn combined(dir: &Path) -> Vec<(String, String)> {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    for case in json["cases"].as_array_mut().unwrap() {
        let walls = case.as_object_mut().unwrap().remove("wall_times").unwrap();
        assert!(walls["wall_time"].as_f64().unwrap() > 0.0);
    }
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let csv: Vec<String> = csv
        .lines()
        .map(|l| {
            let (rest, last) = l.rsplit_once(',').unwrap();
            assert!(last == "wall_time" || last.parse::<f64>().is_ok(), "{l}");
            rest.to_owned()
        })
        .collect();
    let mut out = vec![
        (
            "sweep.json".into(),
            serde_json::to_string_pretty(&json).unwrap(),
        ),
        ("sweep.csv".into(), csv.join("\n")),
    ];
    for plot in ["slide.svg", "design.svg"] {
        out.push((
            plot.into(),
            std::fs::read_to_string(dir.join(plot)).unwrap(),
        ));
    }
    out
}

fn assert_same(a: &[(String, String)], b: &[(String, String)]) {
    assert_eq!(a.len(), b.len());
    for ((name, x), (_, y)) in a.iter().zip(b) {
        assert!(x == y, "{name} differs:\n{x}\n---\n{y}");
    }
}

fn modified(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

fn quiet(dir: &Path) -> SweepOptions {
    let mut o = SweepOptions::new(dir);
    o.progress = false;
    o.jobs = 2;
    o
}

#[test]
fn a_sweep_stopped_half_way_finishes_without_rerunning_finished_cases() {
    let dir = scratch("resume");
    let path = write_sweep(
        &dir,
        &scene_fixture("sliding-block-45-c1"),
        &[0.0, 1000.0, 3000.0, 10000.0],
        0.2,
    );
    let sweep = Sweep::from_file(&path).unwrap();
    assert_eq!(sweep.cases.len(), 4);
    assert_eq!(
        sweep.cases[1].folder,
        "cases/001-cohesion-1000_cohesion-1000"
    );

    let whole = dir.join("whole");
    let t = Instant::now();
    let report = run_sweep(&sweep, &quiet(&whole)).unwrap();
    eprintln!("four cases in {:.1} s", t.elapsed().as_secs_f64());
    assert!(report.cases.iter().all(|c| c.outcome == CaseOutcome::Ran));
    let combined_files = report.combined.unwrap().files;
    assert_eq!(combined_files.len(), 4);
    let reference = combined(&whole);
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("index,label,status,cohesion,benchmark.cohesion,"),
        "{header}"
    );
    assert!(
        header.contains(",benchmark.slide,") && header.ends_with(",wall_time"),
        "{header}"
    );
    assert!(!header.contains("solve_time"), "{header}");
    assert_eq!(csv.lines().count(), 5);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("sweep.json")).unwrap()).unwrap();
    let case3 = &json["cases"][3];
    assert_eq!(case3["parameters"]["cohesion"], 10000.0);
    assert_eq!(case3["status"], "completed");
    assert_eq!(case3["summary"]["benchmark"]["sticks"], true);
    assert!(case3["summary"].get("wall_time").is_none());
    assert!(case3["wall_times"]["solve_time"].as_f64().is_some());

    // Run again as it is: nothing runs, and the combined outputs are the same.
    let report = run_sweep(&sweep, &quiet(&whole)).unwrap();
    assert!(
        report
            .cases
            .iter()
            .all(|c| c.outcome == CaseOutcome::Skipped)
    );
    assert_same(&combined(&whole), &reference);

    // A sweep killed half-way: case 0 finished; case 1 killed while it ran (its manifest
    // says running, no summary); case 2 never started; case 3 killed after its run but
    // before its record.
    let half = dir.join("half");
    std::fs::create_dir_all(&half).unwrap();
    copy_dir(&whole.join("cases"), &half.join("cases"));
    let case = |i: usize| half.join(&sweep.cases[i].folder);
    let manifest_path = case(1).join(MANIFEST);
    let mut manifest: Manifest =
        serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    manifest.status = "running".into();
    manifest.files.clear();
    std::fs::write(&manifest_path, serde_json::to_string(&manifest).unwrap()).unwrap();
    std::fs::remove_file(case(1).join("summary.json")).unwrap();
    std::fs::remove_dir_all(case(2)).unwrap();
    std::fs::remove_file(case(3).join("case.json")).unwrap();
    for i in 1..4 {
        assert!(
            matches!(
                case_state(&half, &sweep, &sweep.cases[i]),
                CaseState::Fresh(_)
            ),
            "case {i}"
        );
    }
    assert!(matches!(
        case_state(&half, &sweep, &sweep.cases[0]),
        CaseState::Finished(_)
    ));
    let err = collect(&half).unwrap_err().to_string();
    assert!(err.contains("sweep.toml"), "no definition yet: {err}");
    let summary0 = case(0).join("summary.json");
    let (time0, text0) = (modified(&summary0), std::fs::read(&summary0).unwrap());
    std::thread::sleep(Duration::from_millis(20));
    let report = run_sweep(&sweep, &quiet(&half)).unwrap();
    let outcomes: Vec<CaseOutcome> = report.cases.iter().map(|c| c.outcome).collect();
    use CaseOutcome::{Ran, Skipped};
    assert_eq!(outcomes, [Skipped, Ran, Ran, Ran]);
    assert_eq!(modified(&summary0), time0, "case 0 was not run again");
    assert_eq!(std::fs::read(&summary0).unwrap(), text0);
    assert_same(&combined(&half), &reference);
    // `collect` of the folder writes the same again.
    collect(&half).unwrap();
    assert_same(&combined(&half), &reference);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_changed_scene_runs_its_case_again() {
    let dir = scratch("changed");
    let base = dir.join("base.toml");
    let text = std::fs::read_to_string(scene_fixture("sliding-block-45-c1")).unwrap();
    std::fs::write(&base, &text).unwrap();
    let path = write_sweep(&dir, &base, &[0.0, 1000.0], 0.2);
    let out = dir.join("out");
    let sweep = Sweep::from_file(&path).unwrap();
    run_sweep(&sweep, &quiet(&out)).unwrap();
    let report = run_sweep(&sweep, &quiet(&out)).unwrap();
    assert!(
        report
            .cases
            .iter()
            .all(|c| c.outcome == CaseOutcome::Skipped)
    );
    // The base scene's Δt is changed: every case's scene changes.
    std::fs::write(&base, text.replace("dt = 0.01 ", "dt = 0.02 ")).unwrap();
    let changed = Sweep::from_file(&path).unwrap();
    assert_eq!(
        case_state(&out, &changed, &changed.cases[0]),
        CaseState::Fresh("its scene has changed".into())
    );
    let report = run_sweep(&changed, &quiet(&out)).unwrap();
    assert!(report.cases.iter().all(|c| c.outcome == CaseOutcome::Ran));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["cases"][0]["summary"]["dt"], 0.02);
    assert_eq!(json["cases"][0]["summary"]["steps"], 10);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `talus` with `args` (and the environment `env`), expecting the exit code `code`;
/// returns its standard error.
fn run_talus(args: &[&str], env: &[(&str, &str)], code: i32) -> String {
    let out = talus()
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "talus {args:?}: {stderr}");
    stderr
}

#[test]
fn a_killed_sweep_and_two_shards_give_the_same_combined_outputs() {
    let dir = scratch("cli");
    // 1 s of sliding: about a quarter of a second of wall time a case.
    let path = write_sweep(
        &dir,
        &scene_fixture("sliding-block-45-c1"),
        &[0.0, 1000.0, 3000.0, 10000.0],
        1.0,
    );
    let sweep = Sweep::from_file(&path).unwrap();
    let p = path.to_str().unwrap();

    // One process, one case at a time, killed (SIGKILL) once its first case has finished.
    let whole = dir.join("whole");
    let w = whole.to_str().unwrap();
    let mut child = talus()
        .args(["sweep", p, "--out", w, "--jobs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let first = whole.join(&sweep.cases[0].folder).join("case.json");
    let t = Instant::now();
    while !first.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the first case never finished"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let summary0 = whole.join(&sweep.cases[0].folder).join("summary.json");
    let time0 = modified(&summary0);
    let stderr = run_talus(&["sweep", p, "--out", w], &[], 0);
    assert!(
        stderr.contains("cases/000-cohesion-0_cohesion-0: finished earlier (completed), skipped"),
        "{stderr}"
    );
    assert!(
        stderr.contains(": started"),
        "the kill left cases to run: {stderr}"
    );
    assert_eq!(modified(&summary0), time0, "case 0 was not run again");
    let reference = combined(&whole);

    // Two shards at once, as separate processes, each running its two cases at once.
    let shards = dir.join("shards");
    let s = shards.to_str().unwrap();
    let children: Vec<_> = ["0/2", "1/2"]
        .iter()
        .map(|shard| {
            talus()
                .args(["sweep", p, "--out", s, "--shard", shard])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for child in children {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(
        !shards.join("sweep.json").exists(),
        "a shard writes nothing combined"
    );
    // Case 3 (shard 1's) is lost: collect names it and writes nothing.
    std::fs::remove_dir_all(shards.join(&sweep.cases[3].folder)).unwrap();
    let stderr = run_talus(&["sweep", "collect", s], &[], 2);
    assert!(
        stderr.contains("1 of 4 cases are not finished") && stderr.contains("003-cohesion-10000"),
        "{stderr}"
    );
    assert!(!shards.join("sweep.json").exists());
    // Shard 1 again, as a Slurm array task: it runs case 3 alone.
    let stderr = run_talus(
        &["sweep", p, "--out", s, "--shard", "slurm"],
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
        0,
    );
    assert!(
        stderr.contains("cases/001-cohesion-1000_cohesion-1000: finished earlier"),
        "{stderr}"
    );
    assert!(
        stderr.contains("cases/003-cohesion-10000_cohesion-10000: started\n"),
        "{stderr}"
    );
    assert!(
        !stderr.contains("cases/000-"),
        "shard 0's cases are not shard 1's: {stderr}"
    );
    run_talus(&["sweep", "collect", s], &[], 0);
    assert_same(&combined(&shards), &reference);

    // Bad shards are refused.
    let e = run_talus(&["sweep", p, "--out", s, "--shard", "2/2"], &[], 2);
    assert!(e.contains("0 ≤ i < n"), "{e}");
    let e = run_talus(
        &["sweep", p, "--out", s, "--shard", "slurm"],
        &[("SLURM_ARRAY_TASK_ID", "0")],
        2,
    );
    assert!(
        e.contains("SLURM_ARRAY_TASK_COUNT, which is not set"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_sweep_resumes_its_cases_from_their_checkpoints() {
    let dir = scratch("interrupt");
    let path = write_sweep(
        &dir,
        &scene_fixture("sliding-block-45-c1"),
        &[0.0, 1000.0, 3000.0, 10000.0],
        2.0,
    );
    let sweep = Sweep::from_file(&path).unwrap();
    let whole = dir.join("whole");
    run_sweep(&sweep, &quiet(&whole)).unwrap();
    let reference = combined(&whole);

    let out = dir.join("out");
    let (p, o) = (path.to_str().unwrap(), out.to_str().unwrap());
    let child = talus()
        .args(["sweep", p, "--out", o, "--jobs", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // SIGTERM once the first case's run has begun (the signals are watched by then).
    let first = out.join(&sweep.cases[0].folder).join(MANIFEST);
    let t = Instant::now();
    while !first.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the first case never started"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(50));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains(": interrupted after"), "{stderr}");
    assert!(
        !out.join("sweep.json").exists(),
        "an interrupted sweep combines nothing"
    );
    assert!(
        matches!(
            case_state(&out, &sweep, &sweep.cases[0]),
            CaseState::Resumable
        ),
        "{stderr}"
    );
    let stderr = run_talus(&["sweep", p, "--out", o], &[], 0);
    assert!(stderr.contains("resumed from its checkpoint"), "{stderr}");
    assert_same(&combined(&out), &reference);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_design_chart_of_a_grid_has_a_line_for_each_value_of_the_other_parameter() {
    let dir = scratch("grid");
    let path = dir.join("grid.toml");
    std::fs::write(
        &path,
        format!(
            r#"base = "{}"
[sweep]
name = "grid"
plots = false
[overrides]
"time.duration" = 0.1
[[parameters]]
path = "bodies.block.spacing"
values = [0.25, 0.3]
[[parameters]]
path = "time.dt"
name = "dt"
values = [0.01, 0.02, 0.025]
[[plots]]
name = "design"
kind = "summary"
x = "dt"
y = ["benchmark.slide"]
"#,
            scene_fixture("sliding-block-45-c1").display()
        ),
    )
    .unwrap();
    let sweep = Sweep::from_file(&path).unwrap();
    assert_eq!(sweep.cases[4].label, "spacing-0.3_dt-0.02");
    let out = dir.join("out");
    run_sweep(&sweep, &quiet(&out)).unwrap();
    let svg = std::fs::read_to_string(out.join("design.svg")).unwrap();
    for legend in ["bodies.block.spacing = 0.25", "bodies.block.spacing = 0.3"] {
        assert!(svg.contains(legend), "{legend}");
    }
    assert!(
        !out.join(&sweep.cases[0].folder)
            .join("kinetic_energy.svg")
            .exists()
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let row: Vec<&str> = csv.lines().nth(5).unwrap().split(',').collect();
    assert_eq!(
        &row[..5],
        ["4", "spacing-0.3_dt-0.02", "completed", "0.3", "0.02"]
    );
    // The summary's own `dt` is named after the parameter's column.
    assert!(csv.lines().next().unwrap().contains(",summary.dt,"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A column far too soft for its weight at E = 10 kPa (its first step would turn triangles
/// inside out: tests/run_failure.rs), and one that stands at E = 100 MPa.
const COLUMN: &str = r#"
gravity = [0.0, -10.0]
[scene]
name = "column"
[time]
dt = 1.0
duration = 2.0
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
fn a_case_the_solver_stops_is_reported_and_the_others_run() {
    let dir = scratch("stopped");
    std::fs::write(dir.join("column.toml"), COLUMN).unwrap();
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        "base = \"column.toml\"\n[sweep]\nname = \"stiffness\"\nplots = false\n\
         [[parameters]]\npath = \"materials.jelly.elastic.young\"\nname = \"young\"\n\
         values = [1.0e4, 1.0e8]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (p, o) = (path.to_str().unwrap(), out.to_str().unwrap());
    let stderr = run_talus(&["sweep", p, "--out", o], &[], 4);
    assert!(
        stderr.contains("the solver stopped 1 case (index 0)"),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let status: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    assert_eq!(status, ["stopped", "completed"]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert!(
        json["cases"][0]["summary"]["failure"]
            .as_str()
            .unwrap()
            .contains("inside out")
    );
    // A stopped case is finished: run again, nothing runs, and the exit code says so again.
    let stderr = run_talus(&["sweep", p, "--out", o], &[], 4);
    assert_eq!(stderr.matches("finished earlier").count(), 2, "{stderr}");
    run_talus(&["sweep", "collect", o], &[], 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_program_refuses_a_bad_sweep_naming_the_field_and_a_foreign_folder() {
    let dir = scratch("bad");
    let path = dir.join("bad.toml");
    std::fs::write(
        &path,
        format!(
            "base = \"{}\"\n[sweep]\nname = \"b\"\n[[parameters]]\npath = \"materials.granite.density\"\nvalues = [1.0]\n",
            scene_fixture("sliding-block-45-c1").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let e = run_talus(
        &[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        2,
    );
    assert!(e.contains("bad.toml: case 0"), "{e}");
    assert!(
        e.contains("parameters[0].path: `materials.granite.density`"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written");
    std::fs::write(&path, "base = \"missing.toml\"\n[sweep]\nname = \"b\"\n").unwrap();
    let e = run_talus(
        &[
            "sweep",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        3,
    );
    assert!(e.contains("base = ") && e.contains("missing.toml"), "{e}");
    // A folder of other files is refused.
    let good = write_sweep(&dir, &scene_fixture("sliding-block-45-c1"), &[0.0], 0.1);
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "keep me").unwrap();
    let e = run_talus(
        &[
            "sweep",
            good.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
        2,
    );
    assert!(e.contains("holds `thesis.tex`"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_fixture_sweeps_are_valid() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/sweeps");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            if let Err(e) = Sweep::from_file(&path) {
                panic!("{}: {e}", path.display());
            }
            n += 1;
        }
    }
    assert!(n >= 1);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
