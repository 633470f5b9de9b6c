//! Project chores for talus, run as `cargo xtask <command>`; `cargo xtask <command> --help`
//! lists a command's options, each bench module's documentation what it runs and writes.
//!
//! - `ci`: the same steps as `.ci/run` (fmt, clippy, docs, each base layer alone, tests).
//! - `layers`: checks that no talus crate depends on one above it (DESIGN.md §1).
//! - `bench-suite`: every benchmark at several accuracy levels, the uniformly weathering
//!   cliff and the weathering front included, into `target/bench-suite/report.md` and
//!   `results.json` with plots and a reliability table; exits 0 exactly when every bar it
//!   checks holds, else names each failed bar (`bench.rs`).
//! - `solver-bench`: both cone-solver backends on the same step programs (`solver.rs`).
//! - `region-bench`: the paused front run with and without the active region of dynamic
//!   steps (`region.rs`).
//! - `evolution-bench`: the section-6 cliff to the end of its evolution on the paused and
//!   event clocks, with its bars (`evolution.rs`).
//! - `column-bench`: the granular-column convergence study; exits non-zero when the run-out
//!   or the height at the wall changes by 5% or more between the two finest spacings
//!   (`column.rs`).
//! - `fuzz`: seeded fuzzing of the scene reader, polygon filling and the mesher; exits
//!   non-zero on a finding, naming its seed (`fuzz.rs`).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use clap::Parser;

mod backends;
mod bars;
mod bench;
mod cliff;
mod column;
mod evolution;
mod front;
mod fuzz;
mod layers;
mod region;
mod reliability;
mod solver;
mod solver_runs;

/// Project chores for talus.
#[derive(Debug, Parser)]
#[command(bin_name = "cargo xtask")]
enum Cli {
    /// The same steps as `.ci/run` (fmt, clippy, docs, each base layer alone, tests).
    Ci,
    /// Checks that no talus crate depends on one above it (DESIGN.md §1).
    Layers,
    /// Every benchmark at several accuracy levels.
    BenchSuite(bench::Options),
    /// Seeded fuzzing of the scene reader, polygon filling and the mesher.
    Fuzz(fuzz::Options),
    /// Both cone-solver backends on the same step programs, side by side.
    SolverBench(solver::Options),
    /// The paused front run with and without the active region of dynamic steps.
    RegionBench(region::Options),
    /// The section-6 cliff to the end of its evolution on the paused and event clocks.
    EvolutionBench(evolution::BenchOptions),
    /// The granular-column convergence study: run-out and height against the spacing.
    ColumnBench(column::Options),
}

fn main() -> Result<()> {
    let root = workspace_root();
    match Cli::parse() {
        Cli::Ci => ci(&root),
        Cli::BenchSuite(options) => bench::bench_suite(&root, &options),
        Cli::Fuzz(options) => fuzz::fuzz(&root, &options),
        Cli::SolverBench(options) => solver::solver_bench(&root, &options),
        Cli::RegionBench(options) => region::region_bench(&root, &options),
        Cli::EvolutionBench(options) => evolution::evolution_bench(&root, &options),
        Cli::ColumnBench(options) => column::column_bench(&root, &options),
        Cli::Layers => {
            layers::check(&root)?;
            println!("layering holds");
            Ok(())
        }
    }
}

/// The workspace root: the parent of this package's folder.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn ci(root: &Path) -> Result<()> {
    layers::check(root)?;
    let status = Command::new("bash")
        .arg(root.join(".ci/run"))
        .current_dir(root)
        .status()
        .context("running .ci/run")?;
    if !status.success() {
        bail!(".ci/run failed");
    }
    Ok(())
}
