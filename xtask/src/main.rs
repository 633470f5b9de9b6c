//! Project chores for talus, run as `cargo xtask <command>`.
//!
//! - `ci`: the same steps as `.ci/run` (fmt, clippy, docs, each base layer alone, tests).
//! - `solver-bench [--repeats N] [SCENE …]`: both cone-solver backends on each scene's first
//!   step program, side by side; writes `target/bench-suite/solver.md` and `solver.json`.
//! - `layers`: checks that no talus crate depends on one above it (DESIGN.md §1).
//! - `bench-suite [--repeat N] [--quick] [--skip-cliff] [--cliff-very-fine-stepping]
//!   [--skip-ignored] [--skip-front] [--front-coarse] [--front-reuse] [--front-jobs N]`:
//!   every benchmark at
//!   several accuracy levels, the uniformly weathering cliff and the weathering front
//!   included; writes
//!   `target/bench-suite/report.md`, `results.json` and plots of error against wall time.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

mod bench;
mod cliff;
mod front;
mod layers;
mod solver;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = workspace_root();
    match args.first().map(String::as_str) {
        Some("ci") => ci(&root),
        Some("bench-suite") => bench::bench_suite(&root, &args[1..]),
        Some("solver-bench") => solver::solver_bench(&root, &args[1..]),
        Some("layers") => {
            layers::check(&root)?;
            println!("layering holds");
            Ok(())
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <ci | layers | solver-bench [--repeats N] [SCENE …] | {}>",
                bench::USAGE
            );
            bail!("unknown or missing command")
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
