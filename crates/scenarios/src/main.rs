//! The `talus` command-line program.
//!
//! ```text
//! talus                              run the default scene into ./talus-out
//! talus run SCENE.toml --out DIR     run a scene
//! talus run SCENE.toml --out DIR --resume   continue an interrupted run from its checkpoint
//! talus check SCENE.toml             validate a scene and say what it holds
//! talus sweep SWEEP.toml --out DIR   run a scene over a list or a grid of parameter values
//! talus sweep SWEEP.toml --out DIR --shard i/n   only the cases of index i modulo n
//! talus sweep collect DIR            merge the shards' cases into the combined outputs
//! ```
//!
//! Exit codes: 0 success, 2 usage or an invalid scene, 3 an input or output error, 4 a run
//! stopped by the solver (the last good state and the summary are written), 130 an
//! interrupt: SIGINT (Ctrl-C) or SIGTERM stops the run at its next state with a checkpoint
//! and an `interrupted` summary (a second signal ends the program at once).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use clap::{Parser, Subcommand};
use talus_scenarios::run::{Existing, RunError, RunOptions, run};
use talus_scenarios::scene::{
    ResourceLimits, Resources, Scene, SceneError, WeatheringSpec, format_bytes, machine_memory,
};

/// The default scene, embedded: a short demonstration that finishes quickly.
const DEFAULT_SCENE: &str = include_str!("../../../fixtures/scenes/default.toml");

/// Usage errors and invalid scenes.
const EXIT_INVALID: u8 = 2;
/// A file that could not be read or written.
const EXIT_IO: u8 = 3;
/// A run the solver stopped.
const EXIT_STOPPED: u8 = 4;
/// An interrupted run (SIGINT, SIGTERM): 128 + SIGINT, as a shell reports a program that
/// Ctrl-C ended.
const EXIT_INTERRUPTED: u8 = 130;

const AFTER_HELP: &str = "\
With no command, talus runs its default scene (a 40 m cliff that weathers uniformly and \
fails four times, about a minute) into ./talus-out, replacing its earlier run there.

Exit codes:
  0    success
  2    usage error, or an invalid scene (every problem is named by its field and line)
  3    a file could not be read or written
  4    the run was stopped by the solver: a step failed even at the smallest sub-step; the
       last good state and summary.json (status \"stopped\", with the reason) are written
  130  interrupted (SIGINT, e.g. Ctrl-C, or SIGTERM): the run stops at its next state,
       writes checkpoint.bin and summary.json (status \"interrupted\"), and
       `talus run SCENE --out DIR --resume` continues it; a second signal ends it at once";

#[derive(Parser)]
#[command(
    name = "talus",
    version,
    about = "Cliff recession with the nodal-integration particle finite element method (N-PFEM)",
    after_help = AFTER_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// What a run may use, shared by `run` and `check`.
#[derive(clap::Args, Clone, Copy)]
struct Limits {
    /// The most memory the run may need, e.g. `8G`, `500M` (bytes, or with a k, M, G or T
    /// suffix); default: the memory the machine has available (from /proc/meminfo).
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    max_memory: Option<u64>,
    /// Allow a run of more than 10⁷ steps or states.
    #[arg(long)]
    allow_many_steps: bool,
}

impl Limits {
    fn resource_limits(self) -> ResourceLimits {
        ResourceLimits {
            max_memory: self.max_memory,
            allow_many_steps: self.allow_many_steps,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene, with progress on the terminal.
    ///
    /// The output folder gets summary.json (the headline numbers, the cost and the status),
    /// talus-run.json (the manifest: the run's status and files), checkpoint.bin while a run
    /// with checkpoints goes on or after it was interrupted,
    /// series.csv (one row per step or state), frames.pvd with its frames_NNNNNN.vtu (every
    /// particle field, for ParaView) and SVG plots (and PNG ones beside them with the scene's
    /// `[output] png = true`): kinetic_energy.svg for every run and
    /// slide_distance.svg for a sliding block; retreat.svg, profile.svg, profile.csv and
    /// onset-N.svg (each failure's mechanism) for uniform weathering; crest_retreat.svg,
    /// deposit.svg, profile-LABEL.svg, damage-LABEL.svg and profile-LABEL.csv (snapshots of
    /// the slope: at the paper's frame times on the continuous clock; at WF/H = 0.1, 0.2, …
    /// and at the end of each landslide, LABEL endNN, on the others) for a weathering front.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// The output folder: created if missing; it must be empty, or hold an earlier talus
        /// run to be replaced with --force. Its talus-run.json says whether the run is still
        /// going and lists the files it wrote.
        #[arg(long, default_value = "talus-out")]
        out: PathBuf,
        /// Clear an earlier talus run from the output folder first (a folder with other
        /// files is refused all the same).
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Continue the interrupted or killed run in the output folder from its
        /// checkpoint.bin, which `[output] checkpoint_interval` (wall seconds) and an
        /// interrupt write. The scene must be the one the run started with (its hash is in
        /// the checkpoint), and so must --no-frames, --no-plots and the worker-thread
        /// count: the outputs then equal an uninterrupted run's bit for bit, wall times
        /// aside. A completed run is refused.
        #[arg(long)]
        resume: bool,
        /// Write no ParaView frames.
        #[arg(long)]
        no_frames: bool,
        /// Write no plots.
        #[arg(long)]
        no_plots: bool,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Write every N-th cone program the run solves to OUT/programs as JSON
        /// (program-NNNNNN.json, the first, the N+1-th, …), for replaying on both solver
        /// backends (`cargo xtask solver-bench --programs OUT/programs`).
        #[arg(long, value_name = "N")]
        capture_programs: Option<u64>,
        #[command(flatten)]
        limits: Limits,
    },
    /// Validate a scene: every error names its field; the particles, the memory and the
    /// steps of its run are estimated (no mesh is built, so it is fast at any size).
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
        #[command(flatten)]
        limits: Limits,
    },
    /// Run a base scene over a list or a grid of parameter values (docs/sweeps.md).
    ///
    /// Each case runs into DIR/cases/NNN-LABEL/ (its scene.toml, case.json and the run's
    /// outputs); cases run in parallel; finished cases are not run again, so a sweep
    /// stopped half-way is continued by the same command. At the end, DIR gets sweep.json,
    /// sweep.csv (one row a case) and the sweep file's plots. With --shard only that
    /// shard's cases run and nothing combined is written: `talus sweep collect DIR` merges
    /// once every shard has ended. Exit codes as `talus run`: 4 if the solver stopped a
    /// case (the others run on), 130 on an interrupt (the running cases stop at their next
    /// state; the same command continues them).
    Sweep(SweepArgs),
}

/// `talus sweep`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// The sweep file (TOML).
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// The output folder: created if missing; empty, or holding a sweep.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Cases run at once (default: the number of cores). Each case has its own pool of
    /// `[sweep] threads` worker threads, so its numbers do not depend on this.
    #[arg(long, short, value_name = "N")]
    jobs: Option<usize>,
    /// Run only the cases whose index is i modulo n (`0/2`, `1/2`), or `slurm` for a task
    /// of a Slurm job array (SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "i/n|slurm")]
    shard: Option<String>,
    /// No line per case on standard error.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Merge the cases in DIR (run by shards, on any machines) into sweep.json, sweep.csv
    /// and the plots; lists the cases that are not finished, if any, and writes nothing.
    Collect {
        /// The sweep's output folder.
        dir: PathBuf,
    },
}

/// A size with an optional k, M, G or T suffix (powers of 1024), e.g. `8G`.
fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (digits, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((i, _)) => t.split_at(i),
        None => (t, ""),
    };
    let shift = match unit.trim_end_matches(['B', 'b', 'i']) {
        "" => 0,
        "k" | "K" => 10,
        "M" | "m" => 20,
        "G" | "g" => 30,
        "T" | "t" => 40,
        _ => return Err(format!("unknown unit in `{text}`: use k, M, G or T")),
    };
    let value: f64 = digits
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a size such as 8G or 500M"))?;
    if !(value.is_finite() && value > 0.0) {
        return Err(format!("`{text}` must be a positive size"));
    }
    Ok((value * (1u64 << shift) as f64) as u64)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => {
            let scene = match Scene::from_toml_str(DEFAULT_SCENE) {
                Ok(s) => s,
                Err(e) => return fail(&format!("the default scene: {e}"), EXIT_INVALID),
            };
            let out = PathBuf::from("talus-out");
            println!("talus: running the default scene `{}`", scene.info.name);
            println!("       {}", scene.info.description);
            // A bare `talus` replaces its own earlier run in ./talus-out.
            let mut options = RunOptions::new(&out);
            options.existing = Existing::Replace;
            execute(&scene, options, None)
        }
        Some(Command::Run {
            scene: path,
            out,
            no_frames,
            no_plots,
            quiet,
            capture_programs,
            force,
            resume,
            limits,
        }) => {
            let (scene, text) = match read_scene(&path) {
                Ok(s) => s,
                Err(code) => return code,
            };
            if let Err(problems) = needs(&scene, &text, &limits) {
                return scene_failure(&path, &problems);
            }
            let mut options = RunOptions::new(out);
            options.capture_programs = capture_programs;
            if force {
                options.existing = Existing::Replace;
            }
            options.frames = !no_frames;
            options.plots = !no_plots;
            options.progress = !quiet;
            options.resume = resume;
            // Uniform-weathering runs write no checkpoints: an interrupt ends them at once.
            if !matches!(scene.weathering, Some(WeatheringSpec::Uniform { .. })) {
                match interrupt_flag() {
                    Ok(flag) => options.interrupt = Some(flag),
                    Err(e) => {
                        return fail(
                            &format!("cannot watch for SIGINT and SIGTERM: {e}"),
                            EXIT_IO,
                        );
                    }
                }
            }
            execute(&scene, options, Some(&path))
        }
        Some(Command::Check {
            scene: path,
            limits,
        }) => check(&path, limits),
        Some(Command::Sweep(args)) => sweep(args),
    }
}

/// `talus sweep` and `talus sweep collect`.
fn sweep(args: SweepArgs) -> ExitCode {
    use talus_scenarios::sweep::{self, Shard, Sweep, SweepOptions};
    let code_of = |e: &sweep::SweepError| if e.is_io() { EXIT_IO } else { EXIT_INVALID };
    if let Some(SweepCommand::Collect { dir }) = args.command {
        return match sweep::collect(&dir) {
            Ok(combined) => {
                println!(
                    "talus: {} cases of {} collected into {}",
                    combined.cases,
                    dir.display(),
                    combined
                        .files
                        .iter()
                        .map(|f| f.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                stopped_cases(&combined.stopped)
            }
            Err(e) => fail(&format!("{}: {e}", dir.display()), code_of(&e)),
        };
    }
    let (Some(path), Some(out)) = (args.sweep, args.out) else {
        return fail("talus sweep needs SWEEP.toml and --out DIR", EXIT_INVALID);
    };
    let shard = match args.shard.as_deref() {
        None => None,
        Some("slurm") => match Shard::from_slurm(|k| std::env::var(k).ok()) {
            Ok(s) => Some(s),
            Err(e) => return fail(&format!("--shard slurm: {e}"), EXIT_INVALID),
        },
        Some(text) => match Shard::parse(text) {
            Ok(s) => Some(s),
            Err(e) => return fail(&format!("--shard: {e}"), EXIT_INVALID),
        },
    };
    let definition = match Sweep::from_file(&path) {
        Ok(s) => s,
        Err(e) => return fail(&format!("{}: {e}", path.display()), code_of(&e)),
    };
    let mut options = SweepOptions::new(&out);
    options.jobs = args.jobs.unwrap_or(0);
    options.shard = shard;
    options.progress = !args.quiet;
    match interrupt_flag() {
        Ok(flag) => options.interrupt = Some(flag),
        Err(e) => {
            return fail(
                &format!("cannot watch for SIGINT and SIGTERM: {e}"),
                EXIT_IO,
            );
        }
    }
    let mine = definition
        .cases
        .iter()
        .filter(|c| shard.is_none_or(|s| s.includes(c.index)))
        .count();
    println!(
        "talus: sweep `{}`: {} cases{} into {}",
        definition.name,
        definition.cases.len(),
        shard.map_or(String::new(), |s| format!(", {mine} of them in shard {s}")),
        out.display()
    );
    let report = match sweep::run_sweep(&definition, &options) {
        Ok(r) => r,
        Err(e) => return fail(&format!("{}: {e}", path.display()), code_of(&e)),
    };
    let count = |outcomes: &[sweep::CaseOutcome]| {
        report
            .cases
            .iter()
            .filter(|c| outcomes.contains(&c.outcome))
            .count()
    };
    use sweep::CaseOutcome::{Ran, Resumed, Skipped};
    println!(
        "talus: {} cases run ({} of them resumed), {} finished earlier and skipped",
        count(&[Ran, Resumed]),
        count(&[Resumed]),
        count(&[Skipped])
    );
    let failed = report.failed();
    for c in &failed {
        eprintln!("talus: error: case {}: {}", c.folder, c.status);
    }
    if report.interrupted() {
        eprintln!(
            "talus: the sweep was interrupted; continue it with talus sweep {} --out {}{}",
            path.display(),
            out.display(),
            shard.map_or(String::new(), |s| format!(" --shard {s}"))
        );
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    if !failed.is_empty() {
        let io = failed.iter().all(|c| c.io);
        return ExitCode::from(if io { EXIT_IO } else { EXIT_INVALID });
    }
    match &report.combined {
        Some(combined) => {
            println!("talus: combined outputs written to {}", out.display());
            stopped_cases(&combined.stopped)
        }
        None => {
            println!(
                "talus: shard {} done; once every shard has ended, talus sweep collect {} \
                 writes the combined outputs",
                shard.map_or(String::new(), |s| s.to_string()),
                out.display()
            );
            let stopped: Vec<usize> = report.stopped().iter().map(|c| c.index).collect();
            stopped_cases(&stopped)
        }
    }
}

/// Success, or exit code 4 naming the cases the solver stopped.
fn stopped_cases(stopped: &[usize]) -> ExitCode {
    if stopped.is_empty() {
        return ExitCode::SUCCESS;
    }
    eprintln!(
        "talus: the solver stopped {} case{} (index {}): see their summary.json",
        stopped.len(),
        if stopped.len() == 1 { "" } else { "s" },
        stopped
            .iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    ExitCode::from(EXIT_STOPPED)
}

/// A flag that SIGINT and SIGTERM set, for the run to stop at its next state with a
/// checkpoint; a second signal, the flag being set, ends the program at once with 130.
fn interrupt_flag() -> std::io::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // The order matters: the exit is armed before the flag is set.
        signal_hook::flag::register_conditional_shutdown(
            signal,
            i32::from(EXIT_INTERRUPTED),
            Arc::clone(&flag),
        )?;
        signal_hook::flag::register(signal, Arc::clone(&flag))?;
    }
    Ok(flag)
}

/// Reads a scene file, or reports its first problem with the file's name.
fn read_scene(path: &Path) -> Result<(Scene, String), ExitCode> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| fail(&format!("{}: {e}", path.display()), EXIT_IO))?;
    match Scene::from_toml_str(&text) {
        Ok(scene) => Ok((scene, text)),
        Err(e) => Err(scene_failure(path, &[e])),
    }
}

/// Reports the problems of the scene at `path`, each with the file's name.
fn scene_failure(path: &Path, problems: &[SceneError]) -> ExitCode {
    for p in problems {
        eprintln!("talus: error: {}: {p}", path.display());
    }
    let io = problems
        .iter()
        .all(|p| matches!(p, SceneError::Io { .. } | SceneError::Write(_)));
    ExitCode::from(if io && !problems.is_empty() {
        EXIT_IO
    } else {
        EXIT_INVALID
    })
}

/// The problems `check` found, and how many.
fn check_failure(path: &Path, problems: &[SceneError]) -> ExitCode {
    let code = scene_failure(path, problems);
    eprintln!(
        "talus: {}: {} problem{}",
        path.display(),
        problems.len(),
        if problems.len() == 1 { "" } else { "s" }
    );
    code
}

/// `talus check`: every problem at once, then the run's needs against the limits.
fn check(path: &Path, limits: Limits) -> ExitCode {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return fail(&format!("{}: {e}", path.display()), EXIT_IO),
    };
    let scene = match Scene::check_toml_str(&text) {
        Ok(s) => s,
        Err(problems) => return check_failure(path, &problems),
    };
    let needs = match needs(&scene, &text, &limits) {
        Ok(n) => n,
        Err(problems) => return check_failure(path, &problems),
    };
    println!(
        "{}: valid. {}",
        path.display(),
        describe(&scene, &needs, limits)
    );
    ExitCode::SUCCESS
}

/// What a run of the valid `scene` (read from `text`) needs, or why `limits` refuse it,
/// each problem located in the text.
fn needs(scene: &Scene, text: &str, limits: &Limits) -> Result<Resources, Vec<SceneError>> {
    let needs = scene.resources().map_err(|e| vec![e.located_in(text)])?;
    let refusals = scene.resource_refusals(&needs, &limits.resource_limits());
    if refusals.is_empty() {
        Ok(needs)
    } else {
        Err(refusals.into_iter().map(|e| e.located_in(text)).collect())
    }
}

/// What `check` says of a valid scene.
fn describe(scene: &Scene, needs: &Resources, limits: Limits) -> String {
    let kind = match &scene.weathering {
        Some(WeatheringSpec::Front {
            time_scale, clock, ..
        }) => {
            let clock = match clock {
                talus_scenarios::pfem::front::ClockMode::Paused => "paused while anything moves",
                talus_scenarios::pfem::front::ClockMode::Continuous => "never paused",
                talus_scenarios::pfem::front::ClockMode::Event => {
                    "event-driven onsets, the limit κ → 0"
                }
            };
            let kappa = time_scale.map_or(String::new(), |k| format!(" with κ = {k:e}"));
            format!(
                "weathering front{kappa} ({clock}), debris kept, Δt = {} s for {} s at most",
                scene.time.dt, scene.time.duration
            )
        }
        Some(_) => format!(
            "uniform weathering, {} failures at most, {} states at most",
            scene.failure.map_or(0, |f| f.max_failures),
            needs.steps
        ),
        None => format!(
            "Δt = {} s for {} s ({} steps)",
            scene.time.dt, scene.time.duration, needs.steps
        ),
    };
    let memory = match limits.max_memory.or_else(machine_memory) {
        Some(limit) => format!(
            "about {} of memory ({} {})",
            format_bytes(needs.memory),
            format_bytes(limit),
            if limits.max_memory.is_some() {
                "allowed"
            } else {
                "available"
            }
        ),
        None => format!(
            "about {} of memory (the machine's is unknown: --max-memory sets a limit)",
            format_bytes(needs.memory)
        ),
    };
    format!(
        "{} particles, {} materials, {} rigid boundaries; {kind}; {memory}",
        needs.particles,
        scene.materials.len(),
        scene.resolved_boundaries().len(),
    )
}

/// Runs a valid scene (read from `path`, if from a file) and reports the outcome.
fn execute(scene: &Scene, options: RunOptions, path: Option<&Path>) -> ExitCode {
    let out = options.out_dir.clone();
    match run(scene, &options) {
        Ok(summary) => {
            if let (Some(failures), Some(rec)) = (&summary.failures, &summary.recession) {
                println!(
                    "talus: {} failures ({}), {} states solved and {} skipped as elastic in {:.1} s of wall time ({:.1} s in the solver)",
                    failures.len(),
                    rec.end,
                    rec.states,
                    rec.skipped_states,
                    summary.wall_time,
                    summary.solve_time
                );
                for f in failures {
                    let reference = f.reference.as_ref().map_or(String::new(), |r| {
                        format!(
                            "; limit analysis c/(γH) = {:.4}, CR/H = {:.3}",
                            r.cohesion_ratio, r.crest_retreat_ratio
                        )
                    });
                    println!(
                        "talus: failure {} ({}): c/(γH) = {:.4}, CR/H = {}{reference}",
                        f.index,
                        f.criterion,
                        f.cohesion_ratio,
                        f.crest_retreat_ratio
                            .map_or("-".into(), |r| format!("{r:.3}")),
                    );
                }
            } else {
                println!(
                    "talus: {} steps, {:.3} s simulated in {:.1} s of wall time ({} solver iterations)",
                    summary.steps,
                    summary.simulated_time,
                    summary.wall_time,
                    summary.solver_iterations
                );
            }
            if let Some(b) = &summary.benchmark {
                println!("talus: {}", serde_json::to_string(b).unwrap_or_default());
            }
            println!("talus: output written to {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            if let RunError::Interrupted { .. } = &e {
                eprintln!("talus: {e}");
                eprintln!(
                    "talus: the summary (status \"interrupted\") is in {}; continue with \
                     talus run {} --out {} --resume",
                    out.display(),
                    path.map_or_else(|| "SCENE".into(), |p| p.display().to_string()),
                    out.display()
                );
                return ExitCode::from(EXIT_INTERRUPTED);
            }
            let code = match &e {
                RunError::Stopped { .. } => EXIT_STOPPED,
                RunError::Io { .. } | RunError::Output(_) => EXIT_IO,
                RunError::Scene(SceneError::Io { .. } | SceneError::Write(_)) => EXIT_IO,
                _ => EXIT_INVALID,
            };
            match (&e, path) {
                (RunError::Scene(_) | RunError::Reference(_), Some(path)) => {
                    fail(&format!("{}: {e}", path.display()), code)
                }
                _ => fail(&e.to_string(), code),
            };
            if code == EXIT_STOPPED {
                eprintln!(
                    "talus: the last good state and the summary are in {}",
                    out.display()
                );
            }
            ExitCode::from(code)
        }
    }
}

fn fail(message: &str, code: u8) -> ExitCode {
    eprintln!("talus: error: {message}");
    ExitCode::from(code)
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes_read_with_their_units() {
        assert_eq!(parse_size("1000"), Ok(1000));
        assert_eq!(parse_size("8G"), Ok(8 << 30));
        assert_eq!(parse_size("500M"), Ok(500 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert_eq!(parse_size("2GiB"), Ok(2 << 30));
        assert!(parse_size("-1G").is_err());
        assert!(parse_size("8X").is_err());
        assert!(parse_size("lots").is_err());
    }
}
