//! One run a folder: the output folder's policy and its manifest.
//!
//! A run writes into an empty folder, or into one that holds an earlier talus run when the
//! caller asks for it to be replaced ([`Existing::Replace`], `talus run --force`): the
//! folder is then cleared first, so that no frame, plot or table of the earlier run is left
//! beside the new run's. A folder that holds anything else is never touched.
//!
//! The manifest `talus-run.json` marks a folder as a talus run's. It is written when the
//! run starts (`"status": "running"`), so that a run killed before its end leaves a mark
//! that the folder is incomplete, and again when it ends, with its status and the list of
//! the files it wrote.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::RunError;
use crate::output::write_atomic;

/// The manifest's file name.
pub const MANIFEST: &str = "talus-run.json";

/// What to do with an output folder that holds an earlier run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Existing {
    /// Refuse to write into it (the default).
    #[default]
    Refuse,
    /// Clear it first (`talus run --force`). A folder that holds files of anything but a
    /// talus run is refused all the same.
    Replace,
}

/// The manifest of a run's folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The talus version that wrote the run.
    pub talus: String,
    /// The scene's name.
    pub scene: String,
    /// `running` while the run goes on (or if it was killed), then `completed`, `stopped`
    /// or `interrupted` (the status of `summary.json`).
    pub status: String,
    /// The files and folders of the run, relative to the folder, sorted (empty while it
    /// runs).
    pub files: Vec<String>,
}

impl Manifest {
    fn new(scene: &str, status: &str, files: Vec<String>) -> Self {
        Manifest {
            talus: env!("CARGO_PKG_VERSION").to_owned(),
            scene: scene.to_owned(),
            status: status.to_owned(),
            files,
        }
    }
}

/// Files that only talus writes, by which a folder from before manifests is known as a
/// run's.
const RUN_MARKS: [&str; 3] = ["summary.json", "series.csv", "frames.pvd"];

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The entries of the folder `dir`, sorted by name.
fn entries(dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let mut list = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_error(dir))? {
        list.push(entry.map_err(io_error(dir))?.path());
    }
    list.sort();
    Ok(list)
}

/// Makes `out` ready for a run of `scene`: creates it if missing, clears an earlier run
/// from it if `existing` says so, refuses it otherwise, and writes the manifest with the
/// status `running`.
pub fn prepare(out: &Path, existing: Existing, scene: &str) -> Result<(), RunError> {
    if out.exists() && !out.is_dir() {
        return Err(RunError::OutFolder {
            path: out.to_owned(),
            reason: "is a file, not a folder".into(),
        });
    }
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let list = entries(out)?;
    if !list.is_empty() {
        let has = |name: &str| list.iter().any(|p| p.file_name() == Some(name.as_ref()));
        let earlier_run = has(MANIFEST) || RUN_MARKS.iter().any(|m| has(m));
        match (earlier_run, existing) {
            (false, _) => {
                return Err(RunError::OutFolder {
                    path: out.to_owned(),
                    reason: format!(
                        "is not empty and holds no talus run (it has {}); choose an empty or \
                         new folder",
                        list[0]
                            .file_name()
                            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
                    ),
                });
            }
            (true, Existing::Refuse) => {
                return Err(RunError::OutFolder {
                    path: out.to_owned(),
                    reason: "holds an earlier run; give another folder, or --force to replace \
                             it"
                    .into(),
                });
            }
            (true, Existing::Replace) => clear(&list)?,
        }
    }
    write_manifest(out, &Manifest::new(scene, "running", Vec::new()))
}

/// Checks that `out` holds a run of `scene` that can be resumed: one that was interrupted
/// or killed (its manifest says `interrupted` or `running`), with a checkpoint. Touches
/// nothing.
pub fn resumable(out: &Path, scene: &str) -> Result<(), RunError> {
    let refuse = |reason: String| RunError::OutFolder {
        path: out.to_owned(),
        reason,
    };
    let Some(manifest) = read_manifest(out) else {
        return Err(refuse(
            "holds no talus run to resume (no talus-run.json)".into(),
        ));
    };
    if manifest.scene != scene {
        return Err(refuse(format!(
            "holds a run of the scene `{}`, not `{scene}`",
            manifest.scene
        )));
    }
    if !matches!(manifest.status.as_str(), "running" | "interrupted") {
        return Err(refuse(format!(
            "holds a run that has {}: there is nothing to resume (--force runs it anew)",
            manifest.status
        )));
    }
    if !out.join(super::CHECKPOINT).is_file() {
        return Err(refuse(format!(
            "holds no {} to resume from: the run ended before its first checkpoint \
             (--force runs it anew)",
            super::CHECKPOINT
        )));
    }
    Ok(())
}

/// Marks the run in `out` as going on again (a resumed run).
pub fn mark_running(out: &Path, scene: &str) -> Result<(), RunError> {
    write_manifest(out, &Manifest::new(scene, "running", Vec::new()))
}

/// Removes every entry of `list`.
fn clear(list: &[PathBuf]) -> Result<(), RunError> {
    for path in list {
        if path.is_dir() {
            std::fs::remove_dir_all(path).map_err(io_error(path))?;
        } else {
            std::fs::remove_file(path).map_err(io_error(path))?;
        }
    }
    Ok(())
}

/// Rewrites the manifest of `out` at the end of the run with `status` and the folder's
/// entries (every one of which the run wrote, the folder having been empty at its start).
pub fn finish(out: &Path, scene: &str, status: &str) -> Result<(), RunError> {
    let files = entries(out)?
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .filter(|n| n != MANIFEST)
        .collect();
    write_manifest(out, &Manifest::new(scene, status, files))
}

fn write_manifest(out: &Path, manifest: &Manifest) -> Result<(), RunError> {
    let path = out.join(MANIFEST);
    let text = serde_json::to_string_pretty(manifest).expect("a manifest serialises");
    write_atomic(&path, (text + "\n").as_bytes())?;
    Ok(())
}

/// The manifest of the run in `out`, if it has one.
pub fn read_manifest(out: &Path) -> Option<Manifest> {
    let text = std::fs::read_to_string(out.join(MANIFEST)).ok()?;
    serde_json::from_str(&text).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("talus-out-dir-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_new_folder_is_created_and_marked_running() {
        let d = dir("new");
        prepare(&d, Existing::Refuse, "s").unwrap();
        let m = read_manifest(&d).unwrap();
        assert_eq!(m.status, "running");
        assert_eq!(m.scene, "s");
        std::fs::write(d.join("series.csv"), "t\n").unwrap();
        finish(&d, "s", "completed").unwrap();
        let m = read_manifest(&d).unwrap();
        assert_eq!(
            (m.status.as_str(), m.files),
            ("completed", vec!["series.csv".into()])
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_earlier_run_is_refused_unless_replaced() {
        let d = dir("earlier");
        prepare(&d, Existing::Refuse, "long").unwrap();
        std::fs::write(d.join("frames_000020.vtu"), "x").unwrap();
        std::fs::create_dir(d.join("programs")).unwrap();
        finish(&d, "long", "completed").unwrap();
        let err = prepare(&d, Existing::Refuse, "short").unwrap_err();
        assert!(err.to_string().contains("--force"), "{err}");
        assert!(
            d.join("frames_000020.vtu").exists(),
            "a refusal touches nothing"
        );
        prepare(&d, Existing::Replace, "short").unwrap();
        assert!(!d.join("frames_000020.vtu").exists());
        assert!(!d.join("programs").exists());
        assert_eq!(read_manifest(&d).unwrap().scene, "short");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_run_from_before_manifests_is_known_by_its_summary() {
        let d = dir("old");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("summary.json"), "{}").unwrap();
        std::fs::write(d.join("slide_distance.svg"), "<svg/>").unwrap();
        assert!(prepare(&d, Existing::Refuse, "s").is_err());
        prepare(&d, Existing::Replace, "s").unwrap();
        assert!(!d.join("slide_distance.svg").exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_folder_of_other_files_is_never_cleared() {
        let d = dir("foreign");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("thesis.tex"), "keep me").unwrap();
        for existing in [Existing::Refuse, Existing::Replace] {
            let err = prepare(&d, existing, "s").unwrap_err();
            assert!(err.to_string().contains("thesis.tex"), "{err}");
        }
        assert_eq!(
            std::fs::read_to_string(d.join("thesis.tex")).unwrap(),
            "keep me"
        );
        assert!(!d.join(MANIFEST).exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn only_an_unfinished_run_with_a_checkpoint_is_resumable() {
        let d = dir("resumable");
        let err = resumable(&d, "s").unwrap_err().to_string();
        assert!(err.contains("no talus run"), "{err}");
        prepare(&d, Existing::Refuse, "s").unwrap();
        let err = resumable(&d, "s").unwrap_err().to_string();
        assert!(err.contains("before its first checkpoint"), "{err}");
        assert!(!err.contains("  "), "a run of spaces in: {err}");
        std::fs::write(d.join(super::super::CHECKPOINT), "x").unwrap();
        resumable(&d, "s").unwrap();
        let err = resumable(&d, "other").unwrap_err().to_string();
        assert!(err.contains("`s`, not `other`"), "{err}");
        finish(&d, "s", "interrupted").unwrap();
        resumable(&d, "s").unwrap();
        mark_running(&d, "s").unwrap();
        assert_eq!(read_manifest(&d).unwrap().status, "running");
        for status in ["completed", "stopped"] {
            finish(&d, "s", status).unwrap();
            let err = resumable(&d, "s").unwrap_err().to_string();
            assert!(err.contains("nothing to resume"), "{status}: {err}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_file_in_place_of_the_folder_is_refused() {
        let d = dir("file");
        std::fs::write(&d, "x").unwrap();
        let err = prepare(&d, Existing::Replace, "s").unwrap_err();
        assert!(err.to_string().contains("not a folder"), "{err}");
        std::fs::remove_file(&d).unwrap();
    }
}
