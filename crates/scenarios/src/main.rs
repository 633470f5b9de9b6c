//! The `talus` command-line program.
//!
//! ```text
//! talus                              run the default scene into ./talus-out
//! talus run SCENE.toml --out DIR     run a scene
//! talus check SCENE.toml             validate a scene and say what it holds
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use talus_scenarios::run::{RunOptions, run};
use talus_scenarios::scene::Scene;

/// The default scene, embedded: a short demonstration that finishes quickly.
const DEFAULT_SCENE: &str = include_str!("../../../fixtures/scenes/default.toml");

#[derive(Parser)]
#[command(
    name = "talus",
    version,
    about = "Cliff recession with the nodal-integration particle finite element method (N-PFEM)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: progress on the terminal; summary.json, series.csv, frames.pvd with its
    /// .vtu frames and SVG plots in the output folder.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// The output folder (created if missing).
        #[arg(long, default_value = "talus-out")]
        out: PathBuf,
        /// Write no ParaView frames.
        #[arg(long)]
        no_frames: bool,
        /// Write no SVG plots.
        #[arg(long)]
        no_plots: bool,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a scene: every error names its field.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => {
            let scene = match Scene::from_toml_str(DEFAULT_SCENE) {
                Ok(s) => s,
                Err(e) => return fail(&format!("the default scene: {e}")),
            };
            let out = PathBuf::from("talus-out");
            println!("talus: running the default scene `{}`", scene.info.name);
            println!("       {}", scene.info.description);
            execute(&scene, RunOptions::new(&out))
        }
        Some(Command::Run {
            scene,
            out,
            no_frames,
            no_plots,
            quiet,
        }) => {
            let scene = match Scene::from_file(&scene) {
                Ok(s) => s,
                Err(e) => return fail(&e.to_string()),
            };
            let mut options = RunOptions::new(out);
            options.frames = !no_frames;
            options.plots = !no_plots;
            options.progress = !quiet;
            execute(&scene, options)
        }
        Some(Command::Check { scene: path }) => {
            let text = match std::fs::read_to_string(&path) {
                Ok(t) => t,
                Err(e) => return fail(&format!("{}: {e}", path.display())),
            };
            // Every problem at once, each with its field and line.
            let scene = match Scene::check_toml_str(&text) {
                Ok(s) => s,
                Err(problems) => {
                    for p in &problems {
                        eprintln!("talus: error: {}: {p}", path.display());
                    }
                    eprintln!(
                        "talus: {}: {} problem{}",
                        path.display(),
                        problems.len(),
                        if problems.len() == 1 { "" } else { "s" }
                    );
                    return ExitCode::from(2);
                }
            };
            match scene.build() {
                Ok(sim)
                    if matches!(
                        scene.weathering,
                        Some(talus_scenarios::scene::WeatheringSpec::Front { .. })
                    ) =>
                {
                    let (kappa, clock) = match &scene.weathering {
                        Some(talus_scenarios::scene::WeatheringSpec::Front {
                            time_scale,
                            clock,
                            ..
                        }) => (*time_scale, *clock),
                        _ => (1.0, talus_pfem::front::ClockMode::Paused),
                    };
                    let clock = match clock {
                        talus_pfem::front::ClockMode::Paused => "paused while anything moves",
                        talus_pfem::front::ClockMode::Continuous => "never paused",
                    };
                    println!(
                        "{}: valid. {} particles, {} triangles, {} materials, {} rigid boundaries; weathering front with κ = {:e} ({}), debris kept, Δt = {} s for {} s",
                        path.display(),
                        sim.particles().len(),
                        sim.triangles().len(),
                        sim.materials().len(),
                        sim.boundaries().len(),
                        kappa,
                        clock,
                        scene.time.dt,
                        scene.time.duration
                    );
                    ExitCode::SUCCESS
                }
                Ok(sim) if scene.weathering.is_some() => {
                    println!(
                        "{}: valid. {} particles, {} triangles, {} materials, {} rigid boundaries; uniform weathering, {} failures at most",
                        path.display(),
                        sim.particles().len(),
                        sim.triangles().len(),
                        sim.materials().len(),
                        sim.boundaries().len(),
                        scene.failure.map_or(0, |f| f.max_failures),
                    );
                    ExitCode::SUCCESS
                }
                Ok(sim) => {
                    println!(
                        "{}: valid. {} particles, {} triangles, {} materials, {} rigid boundaries; Δt = {} s for {} s",
                        path.display(),
                        sim.particles().len(),
                        sim.triangles().len(),
                        sim.materials().len(),
                        sim.boundaries().len(),
                        scene.time.dt,
                        scene.time.duration
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => fail(&e.to_string()),
            }
        }
    }
}

fn execute(scene: &Scene, options: RunOptions) -> ExitCode {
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
            let code = fail(&e.to_string());
            if matches!(e, talus_scenarios::run::RunError::Stopped { .. }) {
                eprintln!(
                    "talus: the last good state and the summary are in {}",
                    out.display()
                );
            }
            code
        }
    }
}

fn fail(message: &str) -> ExitCode {
    eprintln!("talus: error: {message}");
    ExitCode::from(2)
}
