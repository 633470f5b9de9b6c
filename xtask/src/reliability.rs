//! The bench report's reliability table: bad inputs tried, fuzzing, kills survived and
//! resumed, and non-converged steps accepted.
//!
//! - Bad inputs: the scene tests that assert a refusal (`crates/scenarios/tests/bad_scenes.rs`
//!   and the refusals of `scene_files.rs`) print one `bad input refused:` line each; the
//!   suite runs them and counts the lines.
//! - Fuzzing: the suite runs each fuzz target for `--fuzz-time` seconds itself, and also
//!   adds up every run recorded in `target/fuzz/history.jsonl` (the long `cargo xtask fuzz`
//!   runs on this machine, this one included); the table says which number is which.
//! - Kills: [`kills_survived`] runs the kill-and-resume test and reads its count; the row
//!   says "not measured" if the test printed none.
//! - Non-converged steps accepted: see [`NonConverged`].

use std::path::Path;
use std::time::Duration;

use anyhow::Result;

use crate::bars::Bar;
use crate::fuzz::{History, Target, TargetRun, run_target};

/// The marker line of a refusal in the scene tests.
const REFUSED: &str = "bad input refused:";

/// The bad-input tests' run: the refusals counted and whether every test passed.
#[derive(Debug, Clone)]
pub struct BadInputs {
    /// `bad input refused:` lines printed.
    pub refused: usize,
    /// Whether the tests passed.
    pub passed: bool,
    /// The failed tests' names.
    pub failed: Vec<String>,
}

/// Runs the scene tests that assert refusals (in the xtask's own profile) and counts them.
pub fn bad_inputs(root: &Path) -> Result<BadInputs> {
    let mut refused = 0;
    let mut passed = true;
    let mut failed = Vec::new();
    // bad_scenes.rs is all refusals; of scene_files.rs, the tests that refuse.
    let runs: [&[&str]; 2] = [
        &["--test", "bad_scenes", "--"],
        &[
            "--test",
            "scene_files",
            "--",
            "refused",
            "validated",
            "every_problem",
            "a_support_must",
        ],
    ];
    for args in runs {
        let mut all = vec!["test", "-p", "talus-scenarios"];
        if !cfg!(debug_assertions) {
            all.push("--release");
        }
        all.extend_from_slice(args);
        all.extend(["--nocapture", "--test-threads", "1"]);
        let (text, ok) = crate::bench::cargo_output(root, &all, "the bad-input tests")?;
        refused += text.lines().filter(|l| l.starts_with(REFUSED)).count();
        passed &= ok;
        failed.extend(
            text.lines()
                .filter_map(|l| l.strip_prefix("test ")?.strip_suffix(" ... FAILED"))
                .map(str::to_owned),
        );
    }
    Ok(BadInputs {
        refused,
        passed,
        failed,
    })
}

/// The suite's own fuzz run: each target for `seconds` from a seed of its own (appended to
/// the history like any `cargo xtask fuzz` run).
pub fn fuzz_run(root: &Path, seconds: f64) -> Result<Vec<TargetRun>> {
    // A seed from the clock, so that successive suites try new inputs; it is recorded.
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
        << 20;
    let runs: Vec<TargetRun> = Target::ALL
        .iter()
        .map(|&t| {
            eprintln!("  fuzz {}: {seconds} s from seed {seed}", t.name());
            run_target(
                t,
                seed,
                Duration::from_secs_f64(seconds),
                None,
                Duration::from_secs(20),
            )
        })
        .collect();
    let record = crate::fuzz::Record {
        finished: seed >> 20,
        commit: None,
        release: !cfg!(debug_assertions),
        targets: runs.clone(),
    };
    History::append(&root.join("target/fuzz"), &record)?;
    Ok(runs)
}

/// The marker line of the kill-and-resume test: `kills resumed bit for bit: K of N`.
const KILLS: &str = "kills resumed bit for bit:";

/// Kills survived and resumed bit for bit, (N, K): runs the kill-and-resume test
/// (`crates/scenarios/tests/checkpoint_resume.rs`: a coarse front run stopped by SIGTERM
/// once and SIGKILLed at three random moments, resumed each time, its outputs compared
/// with the uninterrupted run's) and reads its marker line; `None` if the test printed
/// none (it failed before the comparison, or could not run: the table says so).
pub fn kills_survived(root: &Path) -> Option<(u64, u64)> {
    let cargo = std::env::var("CARGO").unwrap_or("cargo".into());
    let mut cmd = std::process::Command::new(&cargo);
    cmd.args(["test", "-p", "talus-scenarios"]);
    if !cfg!(debug_assertions) {
        cmd.arg("--release");
    }
    let output = (cmd.args(["--test", "checkpoint_resume", "--", "--nocapture"]))
        .current_dir(root)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        eprintln!("the kill-and-resume test failed:\n{text}");
    }
    // The test prints its count only once every resumed run's outputs matched.
    text.lines()
        .find_map(|l| parse_kills(l.strip_prefix(KILLS)?))
}

/// `K of N` as (N, K).
fn parse_kills(text: &str) -> Option<(u64, u64)> {
    let (k, n) = text.trim().split_once(" of ")?;
    Some((n.trim().parse().ok()?, k.trim().parse().ok()?))
}

/// What the suite's runs record of non-converged steps. `Simulation::advance` accepts a
/// sub-step only when its program is `Solved` and its friction and pressure fixed points
/// converged; any other sub-step is retried at a smaller Δt or stops the run with its
/// status. `summary.json` records no per-step solver status, so accepted non-converged
/// steps are not counted step by step: the table gives the counts that are recorded.
#[derive(Debug, Clone, Copy, Default)]
pub struct NonConverged {
    /// Runs measured (sliding-block runs).
    pub runs: usize,
    /// Their steps.
    pub steps: u64,
    /// Steps retried at a smaller Δt (a sub-step rejected).
    pub retried_steps: u64,
    /// Solves the structured backend handed to Clarabel.
    pub solver_fallbacks: u64,
    /// Runs of the suite (all parts) that a step stopped.
    pub stopped_runs: usize,
}

/// The reliability section and its bars.
pub fn section(
    bad: Option<&BadInputs>,
    fuzz: Option<&[TargetRun]>,
    history: &History,
    kills: Option<(u64, u64)>,
    nc: &NonConverged,
) -> (String, Vec<Bar>) {
    let mut bars = Vec::new();
    let mut md = String::from("\n## Reliability\n\n");
    md.push_str("| what | measured | how |\n| --- | --- | --- |\n");
    match bad {
        Some(b) => {
            md.push_str(&format!(
                "| bad inputs tried | {} refused{} | the refusals asserted by `tests/bad_scenes.rs` and `tests/scene_files.rs`, run now |\n",
                b.refused,
                if b.passed { ", each naming its field" } else { "; SOME TESTS FAILED" }
            ));
            bars.push(Bar::new(
                "bad-input tests all pass",
                if b.passed {
                    format!("{} refusals, all as named", b.refused)
                } else {
                    format!("failed: {}", b.failed.join(", "))
                },
                b.passed,
            ));
        }
        None => md.push_str("| bad inputs tried | not run (`--skip-bad-inputs`) | |\n"),
    }
    let fuzz_refused: u64 = fuzz.map_or(0, |r| r.iter().map(|t| t.cases - t.accepted).sum());
    match fuzz {
        Some(runs) => {
            for r in runs {
                md.push_str(&format!(
                    "| fuzz {}, this suite | {} inputs in {:.0} s ({} accepted, {} refused), {} | seeds {} on, `--fuzz-time` |\n",
                    r.target.name(),
                    r.cases,
                    r.seconds,
                    r.accepted,
                    r.cases - r.accepted,
                    if r.finding.is_some() { "**a finding**" } else { "no finding" },
                    r.first_seed
                ));
                bars.push(Bar::new(
                    format!("fuzz {}: findings = 0", r.target.name()),
                    r.finding
                        .as_ref()
                        .map_or("0".into(), |f| format!("seed {}: {}", f.seed, f.what)),
                    r.finding.is_none(),
                ));
            }
            md.push_str(&format!(
                "| fuzz inputs refused, this suite | {fuzz_refused} | bad inputs the targets made |\n"
            ));
        }
        None => md.push_str("| fuzz, this suite | not run (`--fuzz-time 0`) | |\n"),
    }
    let runs = history.records.len();
    for t in Target::ALL {
        let total = history.totals(t);
        md.push_str(&format!(
            "| fuzz {}, every recorded run | {} inputs in {:.2} h, {} runs with a finding | {runs} runs in `target/fuzz/history.jsonl` on this machine |\n",
            t.name(),
            total.cases,
            total.seconds / 3600.0,
            total.findings
        ));
    }
    bars.push(Bar::new(
        "kills survived, every one resumed bit for bit",
        kills.map_or("not measured".into(), |(n, k)| format!("{k} of {n}")),
        kills.is_some_and(|(n, k)| n > 0 && k == n),
    ));
    match kills {
        Some((killed, identical)) => md.push_str(&format!(
            "| kills survived, resumed bit for bit | {identical} of {killed} | the kill-and-resume test (`tests/checkpoint_resume.rs`: a coarse front run, one SIGTERM and three SIGKILLs at seeded random moments), run now |\n"
        )),
        None => md.push_str(
            "| kills survived, resumed bit for bit | not measured | the kill-and-resume test printed no count |\n",
        ),
    }
    md.push_str(&format!(
        "| non-converged steps accepted | not counted step by step (0 by construction) | a sub-step is accepted only when its program is `Solved` and its fixed points converged, else retried at a smaller Δt or the run stops; over the {} sliding-block runs: {} steps, {} retried at a smaller Δt, {} solver fallbacks; {} runs of the suite stopped by a step |\n",
        nc.runs, nc.steps, nc.retried_steps, nc.solver_fallbacks, nc.stopped_runs
    ));
    (md, bars)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzz::Finding;

    #[test]
    fn the_table_reports_what_was_measured_and_names_findings() {
        let runs = vec![
            TargetRun {
                target: Target::Scene,
                cases: 100,
                accepted: 7,
                seconds: 10.0,
                first_seed: 5,
                finding: None,
            },
            TargetRun {
                target: Target::Cloud,
                cases: 3,
                accepted: 2,
                seconds: 0.5,
                first_seed: 5,
                finding: Some(Finding {
                    seed: 7,
                    what: "panicked: boom".into(),
                }),
            },
        ];
        let bad = BadInputs {
            refused: 120,
            passed: true,
            failed: Vec::new(),
        };
        let (md, bars) = section(
            Some(&bad),
            Some(&runs),
            &History::default(),
            None,
            &NonConverged::default(),
        );
        assert!(
            md.contains("| bad inputs tried | 120 refused, each naming its field"),
            "{md}"
        );
        assert!(
            md.contains("100 inputs in 10 s (7 accepted, 93 refused), no finding"),
            "{md}"
        );
        assert!(
            md.contains("| fuzz inputs refused, this suite | 94 |"),
            "{md}"
        );
        assert!(
            md.contains("| kills survived, resumed bit for bit | not measured |"),
            "{md}"
        );
        let failed: Vec<&Bar> = bars.iter().filter(|b| !b.pass).collect();
        assert_eq!(failed.len(), 2);
        assert_eq!(failed[0].name, "fuzz cloud: findings = 0");
        assert_eq!(failed[0].measured, "seed 7: panicked: boom");
        // No count from the kill test is a miss, not a pass.
        assert_eq!(
            failed[1].name,
            "kills survived, every one resumed bit for bit"
        );
        assert_eq!(failed[1].measured, "not measured");
        let (md, bars) = section(
            None,
            None,
            &History::default(),
            Some((3, 3)),
            &NonConverged::default(),
        );
        assert_eq!(bars.len(), 1);
        assert!(bars[0].pass, "{bars:?}");
        assert!(md.contains("| 3 of 3 |"), "{md}");
        let (_, bars) = section(
            None,
            None,
            &History::default(),
            Some((4, 3)),
            &NonConverged::default(),
        );
        assert!(!bars[0].pass && bars[0].measured == "3 of 4", "{bars:?}");
    }

    #[test]
    fn the_kill_tests_count_is_read_from_its_line() {
        let line = "kills resumed bit for bit: 4 of 4";
        assert_eq!(parse_kills(line.strip_prefix(KILLS).unwrap()), Some((4, 4)));
        assert_eq!(parse_kills(" 3 of 4"), Some((4, 3)));
        assert_eq!(parse_kills(" four of 4"), None);
    }
}
