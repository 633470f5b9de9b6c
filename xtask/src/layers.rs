//! The layering rule of DESIGN.md §1: geometry, conic and material depend on no talus crate;
//! smoothing only on geometry; pfem on the four base layers; scenarios on pfem (and what pfem
//! brings). The dependency graph is read from `cargo metadata`, as cargo resolves it.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};
use serde_json::Value;

/// Each talus package (`talus-` left out) and the talus packages it may depend on.
pub const ALLOWED: &[(&str, &[&str])] = &[
    ("geometry", &[]),
    ("conic", &[]),
    ("material", &[]),
    ("smoothing", &["geometry"]),
    ("pfem", &["geometry", "smoothing", "conic", "material"]),
    (
        "scenarios",
        &["geometry", "smoothing", "conic", "material", "pfem"],
    ),
];

/// The output of `cargo metadata --format-version 1 --no-deps` for the workspace under
/// `root`: its own packages, each with its declared dependencies.
pub fn metadata(root: &Path) -> Result<Value> {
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

/// The dependencies in `metadata` that break [`ALLOWED`], one line each: a talus package on
/// one above it (dev-dependencies included: a test of a lower layer must not pull in a higher
/// one either), or a talus package the rule does not know.
pub fn problems(metadata: &Value) -> Vec<String> {
    let mut problems = Vec::new();
    let empty = Vec::new();
    let packages = metadata["packages"].as_array().unwrap_or(&empty);
    for package in packages {
        let name = package["name"].as_str().unwrap_or_default();
        let Some(layer) = name.strip_prefix("talus-") else {
            continue;
        };
        let Some((_, allowed)) = ALLOWED.iter().find(|(n, _)| *n == layer) else {
            problems.push(format!(
                "{name} has no place in the layering (xtask/src/layers.rs)"
            ));
            continue;
        };
        for dep in package["dependencies"].as_array().unwrap_or(&empty) {
            let dep_name = dep["name"].as_str().unwrap_or_default();
            if dep_name
                .strip_prefix("talus-")
                .is_some_and(|d| !allowed.contains(&d))
            {
                let kind = dep["kind"]
                    .as_str()
                    .map_or(String::new(), |k| format!(" ({k})"));
                problems.push(format!("{name} depends on {dep_name}{kind}"));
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
        let names: Vec<&str> = metadata["packages"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|p| p["name"].as_str())
            .collect();
        for (name, _) in ALLOWED {
            let name = format!("talus-{name}");
            assert!(
                names.contains(&name.as_str()),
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
        let metadata: Value = serde_json::from_str(json).unwrap();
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
