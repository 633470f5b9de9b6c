//! The layering rule of DESIGN.md §1: geometry, conic and material depend on no talus crate;
//! smoothing only on geometry; pfem on the four base layers; scenarios on pfem (and what pfem
//! brings). The dependency graph is read from `cargo metadata`, as cargo resolves it.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// Each talus package and the talus packages it may depend on.
pub const ALLOWED: &[(&str, &[&str])] = &[
    ("talus-geometry", &[]),
    ("talus-conic", &[]),
    ("talus-material", &[]),
    ("talus-smoothing", &["talus-geometry"]),
    (
        "talus-pfem",
        &[
            "talus-geometry",
            "talus-smoothing",
            "talus-conic",
            "talus-material",
        ],
    ),
    (
        "talus-scenarios",
        &[
            "talus-geometry",
            "talus-smoothing",
            "talus-conic",
            "talus-material",
            "talus-pfem",
        ],
    ),
];

/// The part of `cargo metadata --format-version 1` the check reads.
#[derive(Debug, Deserialize)]
pub struct Metadata {
    /// The workspace's packages.
    pub packages: Vec<Package>,
}

/// One package of the workspace.
#[derive(Debug, Deserialize)]
pub struct Package {
    /// The package's name.
    pub name: String,
    /// Its declared dependencies, of every kind (normal, dev, build).
    pub dependencies: Vec<Dependency>,
}

/// One declared dependency.
#[derive(Debug, Deserialize)]
pub struct Dependency {
    /// The dependency's package name.
    pub name: String,
    /// `None` for a normal dependency, else `"dev"` or `"build"`.
    pub kind: Option<String>,
}

/// The workspace's packages from `cargo metadata` (its own packages only, `--no-deps`).
pub fn metadata(root: &Path) -> Result<Metadata> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .arg("--manifest-path")
        .arg(root.join("Cargo.toml"))
        .output()
        .context("running cargo metadata")?;
    if !output.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    serde_json::from_slice(&output.stdout).context("parsing cargo metadata's output")
}

/// The dependencies that break [`ALLOWED`], one line each: a talus package on one above it
/// (dev-dependencies included: a test of a lower layer must not pull in a higher one either),
/// or a talus package the rule does not know.
pub fn problems(metadata: &Metadata) -> Vec<String> {
    let mut problems = Vec::new();
    for package in metadata
        .packages
        .iter()
        .filter(|p| p.name.starts_with("talus-"))
    {
        let Some((_, allowed)) = ALLOWED.iter().find(|(name, _)| *name == package.name) else {
            problems.push(format!(
                "{} has no place in the layering (xtask/src/layers.rs)",
                package.name
            ));
            continue;
        };
        for dep in &package.dependencies {
            if dep.name.starts_with("talus-") && !allowed.contains(&dep.name.as_str()) {
                let kind = dep
                    .kind
                    .as_deref()
                    .map_or(String::new(), |k| format!(" ({k})"));
                problems.push(format!("{} depends on {}{kind}", package.name, dep.name));
            }
        }
    }
    problems
}

/// Checks the workspace under `root` against [`ALLOWED`].
pub fn check(root: &Path) -> Result<()> {
    let problems = problems(&metadata(root)?);
    if !problems.is_empty() {
        bail!("layering broken (DESIGN.md §1): {}", problems.join("; "));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_workspace_keeps_its_layering() {
        let metadata = metadata(&crate::workspace_root()).unwrap();
        for (name, _) in ALLOWED {
            assert!(
                metadata.packages.iter().any(|p| p.name == *name),
                "{name} is not in the workspace"
            );
        }
        assert_eq!(problems(&metadata), Vec::<String>::new());
    }

    #[test]
    fn a_forbidden_or_unknown_dependency_is_found() {
        let json = r#"{"packages": [
            {"name": "talus-conic", "dependencies": [
                {"name": "talus-pfem", "kind": null},
                {"name": "serde", "kind": null},
                {"name": "talus-scenarios", "kind": "dev"}]},
            {"name": "talus-smoothing", "dependencies": [{"name": "talus-geometry", "kind": null}]},
            {"name": "talus-extra", "dependencies": []}]}"#;
        let metadata: Metadata = serde_json::from_str(json).unwrap();
        assert_eq!(
            problems(&metadata),
            [
                "talus-conic depends on talus-pfem",
                "talus-conic depends on talus-scenarios (dev)",
                "talus-extra has no place in the layering (xtask/src/layers.rs)",
            ]
        );
    }
}
