//! Sweeps: one base scene run over a list or a grid of parameter values (`talus sweep`,
//! documented in `docs/sweeps.md`).
//!
//! A sweep file (TOML) names a base scene and the scene fields to vary, each by its dotted
//! path (`time.duration`, `materials.rock.elastic.young`, `boundaries.slope.contact.cohesion`:
//! an element of an array of tables is named by its `name` field or by its index). The
//! cases are the cartesian product of the value lists (`mode = "grid"`, the first parameter
//! slowest) or the lists taken side by side (`mode = "zip"`).
//!
//! - [`Sweep`]: the sweep file read and validated whole, every case's scene resolved and
//!   validated before anything runs ([`Sweep::from_file`], [`Sweep::from_parts`]).
//! - [`set_path`]: one override applied to a scene's TOML tree.
//! - [`run_sweep`]: the cases run in parallel into `DIR/cases/NNN-LABEL/`, finished cases
//!   skipped (a sweep is resumable), optionally one shard of them ([`Shard`]).
//! - [`collect`] and [`write_combined`]: `sweep.json`, `sweep.csv` and the plots of a
//!   folder whose cases are all finished.
//!
//! Plots are declared in the sweep file (`[[plots]]`, [`PlotSpec`]); a new kind is a new
//! variant of [`PlotSpec`] and its drawing in `sweep/plots.rs`.

mod combine;
mod exec;
mod path;
mod plots;
mod spec;

use std::path::PathBuf;

pub use combine::{Combined, WALL_KEYS, collect, write_combined};
pub use exec::{
    CASE_FILE, CaseOutcome, CaseReport, CaseState, Shard, SweepOptions, SweepReport, case_state,
    run_sweep,
};
pub use path::{PathError, set_path};
pub use plots::PlotSpec;
pub use spec::{BASE_COPY, Case, CaseOptions, Mode, Parameter, SWEEP_COPY, Sweep, scene_hash};

/// Everything that can go wrong with a sweep.
///
/// Problems of the sweep file name its field (`parameters[1].values[2]`, `plots[0].x`);
/// problems of a case's resolved scene name the case and the parameters that made it.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file is not TOML or does not fit the format (an unknown key, a missing
    /// field, a value of the wrong type).
    #[error("{0}")]
    Toml(String),
    /// A field of the sweep file is invalid.
    #[error("{field}: {reason}")]
    Invalid {
        /// The field's path in the sweep file, e.g. `parameters[0].path`.
        field: String,
        /// What is wrong, with the value found.
        reason: String,
    },
    /// A case's resolved scene is invalid.
    #[error("case {index} ({values}): {reason}")]
    Case {
        /// The case's index.
        index: usize,
        /// The case's parameters, `name = value, …`.
        values: String,
        /// What is wrong, naming the parameters' fields in the sweep file.
        reason: String,
    },
    /// A file or folder could not be read or written.
    #[error("{what}{}: {source}", path.display())]
    Io {
        /// What the file is for, e.g. "base = " (may be empty).
        what: String,
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The output folder cannot take the sweep.
    #[error("the output folder {}: {reason}", path.display())]
    OutFolder {
        /// The folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// `collect` found cases that are not finished.
    #[error(
        "{} of {total} cases are not finished (run the sweep, or its missing shards, again): {}",
        missing.len(),
        missing.join(", ")
    )]
    Unfinished {
        /// The unfinished cases' folders, with what is wrong.
        missing: Vec<String>,
        /// How many cases the sweep has.
        total: usize,
    },
    /// An output of the sweep (a table, a plot) could not be written.
    #[error("{0}")]
    Output(#[from] crate::output::OutputError),
}

impl SweepError {
    /// Whether the error is a file that could not be read or written (the program's exit
    /// code 3) rather than an invalid sweep (2).
    pub fn is_io(&self) -> bool {
        matches!(
            self,
            SweepError::Io { .. } | SweepError::Output(crate::output::OutputError::Io { .. })
        )
    }

    fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        SweepError::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    fn io(
        what: impl Into<String>,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let (what, path) = (what.into(), path.into());
        move |source| SweepError::Io { what, path, source }
    }
}
