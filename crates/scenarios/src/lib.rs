//! # talus-scenarios
//!
//! The top layer of talus: scene files (TOML), the paper's benchmarks with their reference
//! solutions, the outputs (summary, series, ParaView frames, plots) and the `talus`
//! command-line program. It uses `talus-pfem` and, through it, the base layers.
//!
//! - [`scene`]: the scene file format (documented in `docs/scenes.md`), validated whole with
//!   every error naming its field, and built into a `talus_pfem::Simulation`.
//! - [`run`]: running a scene with progress, writing `summary.json`, `series.csv`,
//!   `frames.pvd` and plots.
//! - [`mod@reference`]: reference solutions of the paper's benchmarks (the sliding block).
//! - [`limit_analysis`]: the upper-bound log-spiral model of cliff failures (Utili & Crosta
//!   2011a), an independent reference for the uniform-weathering benchmark.
//! - [`fisher_lehmann`]: a cliff retreating behind its scree, the section 6 reference.
//! - [`deposit`]: the final deposit of a transport-limited run measured against it.
//! - [`output`]: the writers (VTU, PVD, CSV, SVG).
//! - [`sweep`]: one base scene run over a list or a grid of parameter values (`talus
//!   sweep`), resumable and sharded across machines.

pub mod deposit;
pub mod fisher_lehmann;
pub mod limit_analysis;
pub mod output;
pub mod reference;
pub mod run;
pub mod scene;
pub mod sweep;

pub use talus_pfem as pfem;
