//! Running a sweep's cases: in parallel, each in its own folder and thread pool, finished
//! cases skipped, optionally one shard of them.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::spec::{BASE_COPY, Case, CaseOptions, SWEEP_COPY, Sweep};
use super::{SweepError, combine};
use crate::run::{CHECKPOINT, Existing, RunError, RunOptions, read_manifest, run};

/// The record a finished case leaves in its folder, written after its run has ended.
pub const CASE_FILE: &str = "case.json";

/// The reason of a [`CaseState::Fresh`] case whose folder does not exist.
const NOT_STARTED: &str = "not started";

/// The resolved scene a case's folder holds.
const CASE_SCENE: &str = "scene.toml";

/// One shard of a sweep: the cases whose index is `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// The shard's index, from 0.
    pub index: usize,
    /// How many shards there are, at least 1.
    pub count: usize,
}

impl Shard {
    /// Reads `i/n` (`0 ≤ i < n`), e.g. `0/2`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("`{text}` is not a shard i/n with 0 ≤ i < n, such as 0/2");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The shard of a Slurm array task, from `SLURM_ARRAY_TASK_ID` and
    /// `SLURM_ARRAY_TASK_COUNT` as `var` gives them (e.g. `|k| std::env::var(k).ok()`).
    /// The task ids must be 0 to count − 1 (`#SBATCH --array=0-N`).
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let read = |key: &str| -> Result<usize, String> {
            let text = var(key).ok_or_else(|| {
                format!(
                    "--shard slurm needs {key}, which is not set: run it as a task of a Slurm \
                     job array (sbatch --array=0-N), or give --shard i/n"
                )
            })?;
            text.trim()
                .parse()
                .map_err(|_| format!("{key} = `{text}` is not a whole number"))
        };
        let index = read("SLURM_ARRAY_TASK_ID")?;
        let count = read("SLURM_ARRAY_TASK_COUNT")?;
        if count == 0 || index >= count {
            return Err(format!(
                "SLURM_ARRAY_TASK_ID = {index} is not below SLURM_ARRAY_TASK_COUNT = {count}: \
                 number the array's tasks from 0 (sbatch --array=0-{})",
                count.saturating_sub(1)
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether the case of index `case` is this shard's.
    pub fn includes(&self, case: usize) -> bool {
        case % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The output folder: created if missing; it must be empty or hold this sweep's (or
    /// another sweep's) outputs.
    pub out_dir: PathBuf,
    /// Cases run at once; 0 takes the number of cores.
    pub jobs: usize,
    /// Run only this shard's cases, and write no combined outputs. Default: every case.
    pub shard: Option<Shard>,
    /// One line on standard error per case started, skipped and ended.
    pub progress: bool,
    /// A flag that, once set (SIGINT, SIGTERM), interrupts the running cases at their next
    /// state and starts no more.
    pub interrupt: Option<Arc<AtomicBool>>,
}

impl SweepOptions {
    /// Every case, as many at once as there are cores, with progress, into `out_dir`.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        SweepOptions {
            out_dir: out_dir.into(),
            jobs: 0,
            shard: None,
            progress: true,
            interrupt: None,
        }
    }
}

/// What the sweep did with a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseOutcome {
    /// It was finished already and was not run.
    Skipped,
    /// It ran from its start.
    Ran,
    /// It was continued from its checkpoint.
    Resumed,
    /// It was interrupted, or not started because of an interrupt.
    Interrupted,
    /// Its run failed other than by the solver (an output that could not be written).
    Failed,
}

/// A case of this run of a sweep.
#[derive(Debug, Clone)]
pub struct CaseReport {
    /// The case's index.
    pub index: usize,
    /// Its folder, relative to the output folder.
    pub folder: String,
    /// What was done.
    pub outcome: CaseOutcome,
    /// Its run's status (`completed`, `stopped`, `interrupted`), or the error of a failed
    /// run.
    pub status: String,
    /// Whether a failed run's error is a file that could not be read or written.
    pub io: bool,
}

/// What a run of a sweep did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// This run's cases (the shard's, with a shard), by index.
    pub cases: Vec<CaseReport>,
    /// The combined outputs, if they were written (every case finished, no shard).
    pub combined: Option<combine::Combined>,
}

impl SweepReport {
    /// Whether a case was interrupted.
    pub fn interrupted(&self) -> bool {
        self.cases
            .iter()
            .any(|c| c.outcome == CaseOutcome::Interrupted)
    }

    /// The cases whose run failed other than by the solver.
    pub fn failed(&self) -> Vec<&CaseReport> {
        self.cases
            .iter()
            .filter(|c| c.outcome == CaseOutcome::Failed)
            .collect()
    }

    /// The cases the solver stopped.
    pub fn stopped(&self) -> Vec<&CaseReport> {
        self.cases
            .iter()
            .filter(|c| c.status == "stopped")
            .collect()
    }
}

/// The record of a finished case (`case.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct CaseRecord {
    pub index: usize,
    pub label: String,
    pub parameters: serde_json::Map<String, serde_json::Value>,
    /// [`scene_hash`](super::scene_hash) of the resolved scene, 16 hex digits.
    pub scene_hash: String,
    pub options: CaseOptions,
    pub status: String,
}

/// Where a case stands in its folder.
#[derive(Debug, Clone, PartialEq)]
pub enum CaseState {
    /// Finished: its run ended (`completed`, or `stopped` by the solver, which a rerun
    /// would repeat), its `summary.json` is whole, and its `case.json` records this scene
    /// and these options. Holds the summary (`{"status": "stopped"}` for a run stopped
    /// before it had one).
    Finished(serde_json::Value),
    /// Started and interrupted or killed after a checkpoint: it is continued from it.
    Resumable,
    /// Not started, stopped half-way without a checkpoint, or run with another scene or
    /// options: it is run from its start.
    Fresh(String),
}

/// Where `case` of `sweep` stands in the output folder `dir`.
pub fn case_state(dir: &Path, sweep: &Sweep, case: &Case) -> CaseState {
    let folder = dir.join(&case.folder);
    let manifest = read_manifest(&folder);
    let status = manifest.as_ref().map(|m| m.status.as_str());
    if matches!(status, Some("running" | "interrupted")) && folder.join(CHECKPOINT).is_file() {
        return CaseState::Resumable;
    }
    let Some(status) = status else {
        return CaseState::Fresh(if folder.exists() {
            "no run in its folder".into()
        } else {
            "not started".into()
        });
    };
    if !matches!(status, "completed" | "stopped") {
        return CaseState::Fresh(format!("its run is {status}"));
    }
    let record: Option<CaseRecord> = std::fs::read_to_string(folder.join(CASE_FILE))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let Some(record) = record else {
        return CaseState::Fresh(format!("no {CASE_FILE}"));
    };
    if record.scene_hash != format!("{:016x}", case.hash) {
        return CaseState::Fresh("its scene has changed".into());
    }
    if record.options != sweep.options {
        return CaseState::Fresh("its options (frames, plots, threads) have changed".into());
    }
    let summary: Option<serde_json::Value> = std::fs::read_to_string(folder.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    match summary {
        Some(s) if s.get("status").and_then(|v| v.as_str()) == Some(status) => {
            CaseState::Finished(s)
        }
        // A front run that the solver stopped in its geostatic state has no summary to
        // write; running it again would stop it the same way.
        None if status == "stopped" && !folder.join("summary.json").exists() => {
            CaseState::Finished(serde_json::json!({ "status": "stopped" }))
        }
        _ => CaseState::Fresh("its summary.json is missing or incomplete".into()),
    }
}

/// Runs the cases of `sweep` (those of `options.shard`, if given) into `options.out_dir`,
/// skipping those finished already, then, without a shard and when every case is finished,
/// writes the combined outputs ([`write_combined`](super::write_combined)).
///
/// Cases run `options.jobs` at once, each on its own thread with its own rayon pool of
/// `[sweep] threads` threads, so that its numbers do not depend on the others. The folder
/// keeps copies of the sweep file and its base scene (`sweep.toml`, `base.toml`) for
/// `collect`. A case the solver stops is finished (status `stopped`) and the others go on;
/// an interrupt stops the running cases at their next state and starts no more.
pub fn run_sweep(sweep: &Sweep, options: &SweepOptions) -> Result<SweepReport, SweepError> {
    let dir = &options.out_dir;
    prepare(dir, sweep)?;
    let start = Instant::now();
    let mine: Vec<&Case> = sweep
        .cases
        .iter()
        .filter(|c| options.shard.is_none_or(|s| s.includes(c.index)))
        .collect();
    let finished = AtomicUsize::new(0);
    let say = |line: String| {
        if options.progress {
            eprintln!(
                "talus: sweep [{:7.1} s] {line}",
                start.elapsed().as_secs_f64()
            );
        }
    };
    let reports: Mutex<Vec<CaseReport>> = Mutex::new(Vec::new());
    let mut todo = Vec::new();
    for case in &mine {
        match case_state(dir, sweep, case) {
            CaseState::Finished(summary) => {
                let status = summary["status"].as_str().unwrap_or("").to_owned();
                let done = finished.fetch_add(1, Ordering::SeqCst) + 1;
                say(format!(
                    "{}: finished earlier ({status}), skipped [{done}/{} finished]",
                    case.folder,
                    mine.len()
                ));
                reports.lock().unwrap().push(CaseReport {
                    index: case.index,
                    folder: case.folder.clone(),
                    outcome: CaseOutcome::Skipped,
                    status,
                    io: false,
                });
            }
            state => todo.push((*case, state)),
        }
    }
    let jobs = match options.jobs {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .min(todo.len())
    .max(1);
    let next = AtomicUsize::new(0);
    let interrupted = || {
        options
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::SeqCst))
    };
    let pool_error: Mutex<Option<SweepError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(sweep.options.threads)
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        *pool_error.lock().unwrap() = Some(SweepError::Io {
                            what: "starting a case's thread pool for ".into(),
                            path: dir.clone(),
                            source: std::io::Error::other(e.to_string()),
                        });
                        return;
                    }
                };
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some((case, state)) = todo.get(k) else {
                        break;
                    };
                    let report = if interrupted() {
                        CaseReport {
                            index: case.index,
                            folder: case.folder.clone(),
                            outcome: CaseOutcome::Interrupted,
                            status: "not started".into(),
                            io: false,
                        }
                    } else {
                        let progress = Progress {
                            say: &say,
                            finished: &finished,
                            total: mine.len(),
                        };
                        pool_case(&pool, (dir, sweep, options), case, state, &progress)
                    };
                    reports.lock().unwrap().push(report);
                }
            });
        }
    });
    if let Some(e) = pool_error.into_inner().unwrap() {
        return Err(e);
    }
    let mut cases = reports.into_inner().unwrap();
    cases.sort_by_key(|c| c.index);
    let mut report = SweepReport {
        cases,
        combined: None,
    };
    let unfinished = report
        .cases
        .iter()
        .any(|c| matches!(c.outcome, CaseOutcome::Interrupted | CaseOutcome::Failed));
    if options.shard.is_none() && !unfinished {
        report.combined = Some(combine::write_combined(dir, sweep)?);
    }
    Ok(report)
}

/// How a worker reports its cases: a progress line, and the count of finished cases.
struct Progress<'a> {
    say: &'a dyn Fn(String),
    finished: &'a AtomicUsize,
    total: usize,
}

/// Runs `case` (in `state`) on `pool`, with its started and ended progress lines.
fn pool_case(
    pool: &rayon::ThreadPool,
    (dir, sweep, options): (&Path, &Sweep, &SweepOptions),
    case: &Case,
    state: &CaseState,
    progress: &Progress<'_>,
) -> CaseReport {
    (progress.say)(match state {
        CaseState::Fresh(why) if why == NOT_STARTED => format!("{}: started", case.folder),
        CaseState::Fresh(why) => format!("{}: started anew ({why})", case.folder),
        _ => format!("{}: resumed from its checkpoint", case.folder),
    });
    let t0 = Instant::now();
    let report = pool.install(|| run_case(dir, sweep, case, state, options));
    let wall = t0.elapsed().as_secs_f64();
    (progress.say)(match report.outcome {
        CaseOutcome::Interrupted | CaseOutcome::Failed => {
            format!("{}: {} after {wall:.1} s", case.folder, report.status)
        }
        _ => {
            let done = progress.finished.fetch_add(1, Ordering::SeqCst) + 1;
            format!(
                "{}: {} in {wall:.1} s [{done}/{} finished]",
                case.folder, report.status, progress.total
            )
        }
    });
    report
}

/// Makes `dir` ready for `sweep`: creates it and its `cases` folder, refuses a folder with
/// files of anything but a sweep, and writes the copies of the sweep file and the base
/// scene.
fn prepare(dir: &Path, sweep: &Sweep) -> Result<(), SweepError> {
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::OutFolder {
            path: dir.to_owned(),
            reason: "is a file, not a folder".into(),
        });
    }
    std::fs::create_dir_all(dir.join("cases")).map_err(SweepError::io("", dir))?;
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(SweepError::io("", dir))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let ours = |n: &str| {
        matches!(
            n,
            "cases" | SWEEP_COPY | BASE_COPY | combine::SWEEP_JSON | combine::SWEEP_CSV
        ) || n.ends_with(".svg")
            || n.ends_with(".png")
            || n.contains(".tmp")
    };
    if let Some(other) = names.iter().find(|n| !ours(n)) {
        return Err(SweepError::OutFolder {
            path: dir.to_owned(),
            reason: format!(
                "holds `{other}`, which no sweep writes: give an empty or new folder, or one \
                 that holds a sweep"
            ),
        });
    }
    write_shared(&dir.join(SWEEP_COPY), sweep.sweep_text.as_bytes())?;
    write_shared(&dir.join(BASE_COPY), sweep.base_text.as_bytes())
}

/// Writes `bytes` to `path` through a temporary file of this process and thread and a
/// rename, so that shards writing the same file at once do not trip on each other; a file
/// that already holds `bytes` is left alone.
pub(crate) fn write_shared(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(
        ".tmp-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(SweepError::io("", &tmp))?;
    std::fs::rename(&tmp, path).map_err(SweepError::io("", path))
}

/// Runs one case into its folder: continued from its checkpoint if it has one that fits,
/// else from its start; writes its `scene.toml` and `case.json` once its run has ended.
fn run_case(
    dir: &Path,
    sweep: &Sweep,
    case: &Case,
    state: &CaseState,
    options: &SweepOptions,
) -> CaseReport {
    let folder = dir.join(&case.folder);
    let report = |outcome, status: String, io| CaseReport {
        index: case.index,
        folder: case.folder.clone(),
        outcome,
        status,
        io,
    };
    let mut run_options = RunOptions::new(&folder);
    run_options.progress = false;
    run_options.frames = sweep.options.frames;
    run_options.plots = sweep.options.plots;
    run_options.interrupt = options.interrupt.clone();
    let mut outcome = CaseOutcome::Ran;
    let mut result = None;
    if *state == CaseState::Resumable {
        run_options.resume = true;
        match run(&case.scene, &run_options) {
            // A checkpoint that does not fit (another scene, another talus) is set aside
            // and the case runs from its start.
            Err(RunError::Checkpoint { .. } | RunError::OutFolder { .. }) => {}
            r => {
                outcome = CaseOutcome::Resumed;
                result = Some(r);
            }
        }
        run_options.resume = false;
    }
    let result = match result {
        Some(r) => r,
        None => {
            // The case's folder is the sweep's: whatever a killed run or a killed sweep
            // left there (a run's half-written manifest, the case's records) goes.
            if folder.exists()
                && let Err(e) = std::fs::remove_dir_all(&folder)
            {
                let e = SweepError::io("clearing the case's folder ", &folder)(e);
                return report(CaseOutcome::Failed, e.to_string(), true);
            }
            run_options.existing = Existing::Replace;
            run(&case.scene, &run_options)
        }
    };
    let status = match &result {
        Ok(summary) => summary.status.clone(),
        Err(RunError::Stopped { .. }) => "stopped".to_owned(),
        Err(RunError::Interrupted { .. }) => {
            return report(CaseOutcome::Interrupted, "interrupted".into(), false);
        }
        Err(e) => {
            use crate::scene::SceneError;
            let io = matches!(
                e,
                RunError::Io { .. }
                    | RunError::Output(_)
                    | RunError::Scene(SceneError::Io { .. } | SceneError::Write(_))
            );
            return report(CaseOutcome::Failed, e.to_string(), io);
        }
    };
    match write_record(&folder, sweep, case, &status) {
        Ok(()) => report(outcome, status, false),
        Err(e) => report(CaseOutcome::Failed, e.to_string(), e.is_io()),
    }
}

/// Writes the resolved scene and the record of the case whose run ended with `status`.
fn write_record(folder: &Path, sweep: &Sweep, case: &Case, status: &str) -> Result<(), SweepError> {
    write_shared(&folder.join(CASE_SCENE), case.scene_text.as_bytes())?;
    let record = CaseRecord {
        index: case.index,
        label: case.label.clone(),
        parameters: combine::parameters_json(sweep, case),
        scene_hash: format!("{:016x}", case.hash),
        options: sweep.options,
        status: status.to_owned(),
    };
    let text = serde_json::to_string_pretty(&record).expect("a record serialises") + "\n";
    write_shared(&folder.join(CASE_FILE), text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_read_and_checked() {
        assert_eq!(Shard::parse("0/2"), Ok(Shard { index: 0, count: 2 }));
        assert_eq!(Shard::parse(" 3 / 4 "), Ok(Shard { index: 3, count: 4 }));
        for bad in ["2/2", "1/0", "a/2", "1", "-1/2", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains("0 ≤ i < n"), "{bad}: {e}");
        }
        let s = Shard::parse("1/3").unwrap();
        let picked: Vec<usize> = (0..8).filter(|&i| s.includes(i)).collect();
        assert_eq!(picked, [1, 4, 7]);
    }

    #[test]
    fn slurm_shards_come_from_the_array_variables() {
        let env = |id: Option<&'static str>, count: Option<&'static str>| {
            move |k: &str| match k {
                "SLURM_ARRAY_TASK_ID" => id.map(str::to_owned),
                "SLURM_ARRAY_TASK_COUNT" => count.map(str::to_owned),
                _ => None,
            }
        };
        assert_eq!(
            Shard::from_slurm(env(Some("1"), Some("3"))),
            Ok(Shard { index: 1, count: 3 })
        );
        let e = Shard::from_slurm(env(None, Some("3"))).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID, which is not set"), "{e}");
        let e = Shard::from_slurm(env(Some("0"), None)).unwrap_err();
        assert!(
            e.contains("SLURM_ARRAY_TASK_COUNT, which is not set"),
            "{e}"
        );
        let e = Shard::from_slurm(env(Some("x"), Some("3"))).unwrap_err();
        assert!(e.contains("`x` is not a whole number"), "{e}");
        let e = Shard::from_slurm(env(Some("3"), Some("3"))).unwrap_err();
        assert!(e.contains("not below"), "{e}");
    }
}
