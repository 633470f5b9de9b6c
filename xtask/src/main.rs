//! Project chores for talus, run as `cargo xtask <command>`.
//!
//! - `ci`: the same steps as `.ci/run` (fmt, clippy, docs, each base layer alone, tests).
//! - `solver-bench [--repeats N] [--spacings H,…] [--programs DIR] [--png] [SCENE …]`: both
//!   cone-solver backends on each scene's first step program (at each spacing) and on
//!   captured programs, side by side; writes `target/bench-suite/solver.md`, `solver.json`
//!   and `solver.svg` (and `solver.png` with `--png`).
//! - `region-bench [--fixture NAME …] [--duration S] [--reuse-whole]`: the paused front run
//!   with and without the active region of dynamic steps, side by side; writes
//!   `target/bench-suite/region.md` and `region.json`.
//! - `fuzz [--time S] [--seed N] [--cases N] [--target scene|polygon|cloud] [--case-limit S]`:
//!   seeded fuzzing of the scene reader, polygon filling and the mesher, `S` seconds per
//!   target (default 60); appends to `target/fuzz/history.jsonl` and exits non-zero on a
//!   finding, naming its seed (see [`fuzz`]).
//! - `evolution-bench [--evolution-meshes H,…] [--evolution-dts DT,…] [--evolution-until WF/H]
//!   [--evolution-reuse] [--evolution-backend B] [--png]`: the section-6 cliff to the end of
//!   its evolution on the paused and event clocks, with its bars and what accuracy costs;
//!   writes `target/bench-suite/evolution.md`, `evolution.json` and plots.
//! - `column-bench [--aspects A,…] [--resolutions N,…] [--until S]
//!   [--non-associated lagged_pressure|davis|fixed_pressure] [--base rough|smooth|DEG]
//!   [--alpha A] [--dt DT] [--dt-with-spacing] [--midpoint] [--name NAME] [--reuse]`: the
//!   granular-column convergence study (a cohesionless column of height 4 m and aspect
//!   ratios h0/d0 collapsing against a smooth wall on a rough base, at spacings h0/N); writes
//!   `target/bench-suite/column.md` and `column.json` and exits non-zero when the run-out or
//!   the height at the wall changes by 5% or more between the two finest spacings.
//! - `layers`: checks that no talus crate depends on one above it (DESIGN.md §1).
//! - `bench-suite [--repeat N] [--quick] [--skip-cliff] [--cliff-very-fine-stepping]
//!   [--skip-ignored] [--skip-front] [--front-coarse] [--front-reuse] [--front-jobs N]
//!   [--skip-evolution] [--evolution-…] [--skip-column] [--column-resolutions N,…]
//!   [--fuzz-time S] [--skip-bad-inputs] [--png]`: every
//!   benchmark at several accuracy levels, the uniformly weathering cliff and
//!   the weathering front included; writes `target/bench-suite/report.md`, `results.json` and
//!   plots of error against wall time (SVG, and PNG too with `--png`), with a reliability
//!   table; exits 0 exactly when every bar it checks holds, else names each failed bar.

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
