//! The sweep file: read, validated, and expanded into cases with their resolved scenes.

use std::path::Path;

use serde::{Deserialize, Serialize};
use toml::Value;

use super::plots::PlotSpec;
use super::{SweepError, set_path};
use crate::output::format_f64;
use crate::scene::{Scene, SceneError};

/// The copy of the sweep file that a sweep keeps in its output folder (for `collect`).
pub const SWEEP_COPY: &str = "sweep.toml";
/// The copy of the base scene that a sweep keeps in its output folder.
pub const BASE_COPY: &str = "base.toml";

/// The most cases a sweep may have.
const MAX_CASES: usize = 100_000;

/// Column names of `sweep.csv` that a parameter may not take.
const RESERVED: [&str; 5] = ["index", "label", "folder", "status", "wall_time"];

/// How the parameters' value lists make the cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The cartesian product of the lists, the first parameter varying slowest (the last
    /// fastest), as nested loops in the order the parameters are written.
    #[default]
    Grid,
    /// The lists side by side: case i takes the i-th value of every list, which must all
    /// have the same length.
    Zip,
}

/// How every case is run (the sweep file's `[sweep]` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CaseOptions {
    /// Write each case's ParaView frames. Default false.
    pub frames: bool,
    /// Write each case's own plots. Default true.
    pub plots: bool,
    /// The worker threads of each case's own thread pool. Default 1. A case's numbers are
    /// the same whatever else runs beside it.
    pub threads: usize,
}

/// One varied scene field.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Its name in labels, `sweep.csv` and `sweep.json`: the sweep file's `name`, or the
    /// path.
    pub name: String,
    /// Its dotted path in the scene (see [`set_path`]).
    pub path: String,
    /// Its values, in order.
    pub values: Vec<Value>,
    /// The short name in case labels: `name` if given, else the path's last segment.
    pub short: String,
}

/// One case of a sweep: the base scene with one value of each parameter.
#[derive(Debug, Clone)]
pub struct Case {
    /// Its index, from 0, in the sweep's order.
    pub index: usize,
    /// A file-name safe label from its parameter values, e.g. `cohesion-1000`.
    pub label: String,
    /// Its folder relative to the sweep's output folder, `cases/NNN-LABEL`.
    pub folder: String,
    /// The value of each parameter, in the parameters' order.
    pub values: Vec<Value>,
    /// The resolved scene, validated.
    pub scene: Scene,
    /// The resolved scene's TOML, as written to the case's `scene.toml`.
    pub scene_text: String,
    /// [`scene_hash`] of the resolved scene.
    pub hash: u64,
}

/// A sweep, read and validated: its cases' scenes are resolved and valid.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep's name (`[sweep] name`).
    pub name: String,
    /// Its description.
    pub description: String,
    /// Grid or zip.
    pub mode: Mode,
    /// How each case is run.
    pub options: CaseOptions,
    /// The varied fields.
    pub parameters: Vec<Parameter>,
    /// The fields set in every case (`[overrides]`), by path, in path order.
    pub overrides: Vec<(String, Value)>,
    /// The plots to draw.
    pub plots: Vec<PlotSpec>,
    /// Draw the plots as PNG too (`[sweep] png`, default false).
    pub png: bool,
    /// The cases, by index.
    pub cases: Vec<Case>,
    /// The sweep file's text.
    pub sweep_text: String,
    /// The base scene's text.
    pub base_text: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    base: String,
    sweep: SweepTable,
    #[serde(default)]
    overrides: toml::Table,
    #[serde(default)]
    parameters: Vec<ParameterFile>,
    #[serde(default)]
    plots: Vec<PlotSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepTable {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    mode: Mode,
    #[serde(default)]
    frames: bool,
    #[serde(default = "yes")]
    plots: bool,
    #[serde(default = "one")]
    threads: i64,
    #[serde(default)]
    png: bool,
}

fn yes() -> bool {
    true
}

fn one() -> i64 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterFile {
    path: String,
    values: Vec<Value>,
    #[serde(default)]
    name: Option<String>,
}

impl Sweep {
    /// Reads the sweep file at `path` and its base scene (`base`, relative to the sweep
    /// file's folder).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Sweep, SweepError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(SweepError::io("", path))?;
        let file = parse(&text)?;
        let base = path.parent().unwrap_or(Path::new("")).join(&file.base);
        let base_text =
            std::fs::read_to_string(&base).map_err(SweepError::io("base = ", base.clone()))?;
        Sweep::from_parts(&text, &base_text)
    }

    /// Reads a sweep from the sweep file's text and the base scene's (its `base` is not
    /// read: `base_text` stands for it). Everything is validated, every case's scene
    /// included; errors name the sweep file's field.
    pub fn from_parts(sweep_text: &str, base_text: &str) -> Result<Sweep, SweepError> {
        let file = parse(sweep_text)?;
        if file.base.trim().is_empty() {
            return Err(SweepError::invalid("base", "must name the base scene file"));
        }
        let t = &file.sweep;
        if t.name.trim().is_empty() {
            return Err(SweepError::invalid("sweep.name", "must not be empty"));
        }
        if t.threads < 1 || t.threads > 4096 {
            return Err(SweepError::invalid(
                "sweep.threads",
                format!("must be a whole number from 1 to 4096, got {}", t.threads),
            ));
        }
        let options = CaseOptions {
            frames: t.frames,
            plots: t.plots,
            threads: t.threads as usize,
        };
        let parameters = parameters(&file.parameters, t.mode)?;
        let mut overrides = Vec::new();
        flatten(&file.overrides, "", &mut overrides);
        overrides.sort_by(|a, b| a.0.cmp(&b.0));
        for (path, _) in &overrides {
            if let Some(k) = parameters.iter().position(|p| p.path == *path) {
                return Err(SweepError::invalid(
                    format!("overrides.\"{path}\""),
                    format!("is also parameters[{k}].path: a field is set in one place"),
                ));
            }
        }
        super::plots::validate(&file.plots, &parameters)?;
        let base: Value = match toml::from_str::<toml::Table>(base_text) {
            Ok(t) => Value::Table(t),
            Err(e) => {
                return Err(SweepError::invalid(
                    "base",
                    format!("the base scene is not TOML: {e}"),
                ));
            }
        };
        // The base scene itself must be valid, so that a case's problem is its parameters'.
        Scene::from_toml_str(base_text)
            .map_err(|e| SweepError::invalid("base", format!("the base scene: {e}")))?;
        let mut with_overrides = base;
        let mut added = Vec::new();
        for (path, value) in &overrides {
            let existed = set_path(&mut with_overrides, path, value.clone())
                .map_err(|e| SweepError::invalid(format!("overrides.\"{path}\""), e.to_string()))?;
            if !existed {
                added.push(path.clone());
            }
        }
        let combos = combinations(&parameters, t.mode);
        let width = (combos.len().saturating_sub(1)).to_string().len().max(3);
        let mut cases = Vec::with_capacity(combos.len());
        for (index, pick) in combos.iter().enumerate() {
            cases.push(resolve(
                &with_overrides,
                &parameters,
                &added,
                index,
                pick,
                width,
            )?);
        }
        Ok(Sweep {
            name: t.name.clone(),
            description: t.description.clone(),
            mode: t.mode,
            options,
            parameters,
            overrides,
            plots: file.plots,
            png: t.png,
            cases,
            sweep_text: sweep_text.to_owned(),
            base_text: base_text.to_owned(),
        })
    }

    /// `name = value, …` of a case's parameters, for messages and legends.
    pub fn describe(&self, case: &Case) -> String {
        self.parameters
            .iter()
            .zip(&case.values)
            .map(|(p, v)| format!("{} = {}", p.name, value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn parse(text: &str) -> Result<SweepFile, SweepError> {
    toml::from_str(text).map_err(|e| SweepError::Toml(e.to_string().trim_end().to_owned()))
}

/// The parameters of the file, validated.
fn parameters(list: &[ParameterFile], mode: Mode) -> Result<Vec<Parameter>, SweepError> {
    if list.is_empty() {
        return Err(SweepError::invalid(
            "parameters",
            "a sweep needs at least one [[parameters]] table with a path and values",
        ));
    }
    let mut out: Vec<Parameter> = Vec::new();
    for (k, p) in list.iter().enumerate() {
        let field = |f: &str| format!("parameters[{k}].{f}");
        if let Err(e) = set_path(&mut Value::Table(toml::Table::new()), &p.path, 0.into()) {
            return Err(SweepError::invalid(field("path"), e.to_string()));
        }
        if let Some(j) = out.iter().position(|q| q.path == p.path) {
            return Err(SweepError::invalid(
                field("path"),
                format!("`{}` is also parameters[{j}].path", p.path),
            ));
        }
        let name = p.name.clone().unwrap_or_else(|| p.path.clone());
        if name.trim().is_empty() || name.contains([',', '"', '\n', '\r']) {
            return Err(SweepError::invalid(
                field("name"),
                format!("`{name}` must be a non-empty name without commas, quotes or newlines"),
            ));
        }
        if RESERVED.contains(&name.as_str()) {
            return Err(SweepError::invalid(
                field("name"),
                format!("`{name}` is a column of sweep.csv of its own: give the parameter a name"),
            ));
        }
        if let Some(j) = out.iter().position(|q| q.name == name) {
            return Err(SweepError::invalid(
                field("name"),
                format!("`{name}` is also the name of parameters[{j}]"),
            ));
        }
        if p.values.is_empty() {
            return Err(SweepError::invalid(
                field("values"),
                "must hold at least one value",
            ));
        }
        for (i, v) in p.values.iter().enumerate() {
            if let Some(kind) = refused(v) {
                return Err(SweepError::invalid(
                    format!("parameters[{k}].values[{i}]"),
                    format!(
                        "is {kind}: a value is a number, a string, a boolean or an array of them"
                    ),
                ));
            }
        }
        if mode == Mode::Zip && p.values.len() != list[0].values.len() {
            return Err(SweepError::invalid(
                field("values"),
                format!(
                    "has {} values and parameters[0].values has {}: with mode = \"zip\" every \
                     list has the same length",
                    p.values.len(),
                    list[0].values.len()
                ),
            ));
        }
        let short = match &p.name {
            Some(n) => n.clone(),
            None => p.path.rsplit('.').next().unwrap_or(&p.path).to_owned(),
        };
        out.push(Parameter {
            name,
            path: p.path.clone(),
            values: p.values.clone(),
            short,
        });
    }
    let count = match mode {
        Mode::Grid => out
            .iter()
            .try_fold(1usize, |n, p| n.checked_mul(p.values.len())),
        Mode::Zip => Some(out[0].values.len()),
    };
    match count {
        Some(n) if n <= MAX_CASES => Ok(out),
        _ => Err(SweepError::invalid(
            "parameters",
            format!("the sweep has more than {MAX_CASES} cases"),
        )),
    }
}

/// What kind of value `v` is, if a parameter may not take it.
fn refused(v: &Value) -> Option<&'static str> {
    match v {
        Value::Table(_) => Some("a table"),
        Value::Datetime(_) => Some("a date"),
        Value::Array(items) => items.iter().find_map(refused),
        _ => None,
    }
}

/// The leaf values of `table` by dotted path (a nested table is walked into).
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            Value::Table(t) => flatten(t, &path, out),
            v => out.push((path, v.clone())),
        }
    }
}

/// The value index of each parameter, for each case in order.
fn combinations(parameters: &[Parameter], mode: Mode) -> Vec<Vec<usize>> {
    match mode {
        Mode::Zip => (0..parameters[0].values.len())
            .map(|i| vec![i; parameters.len()])
            .collect(),
        Mode::Grid => {
            let mut combos = vec![Vec::new()];
            for p in parameters {
                combos = combos
                    .into_iter()
                    .flat_map(|c| {
                        (0..p.values.len()).map(move |i| {
                            let mut c = c.clone();
                            c.push(i);
                            c
                        })
                    })
                    .collect();
            }
            combos
        }
    }
}

/// The case `index` whose parameters take the values `pick`, its scene resolved from
/// `base` (the overrides applied) and validated.
fn resolve(
    base: &Value,
    parameters: &[Parameter],
    added_overrides: &[String],
    index: usize,
    pick: &[usize],
    width: usize,
) -> Result<Case, SweepError> {
    let values: Vec<Value> = parameters
        .iter()
        .zip(pick)
        .map(|(p, &i)| p.values[i].clone())
        .collect();
    let describe = parameters
        .iter()
        .zip(&values)
        .map(|(p, v)| format!("{} = {}", p.name, value_text(v)))
        .collect::<Vec<_>>()
        .join(", ");
    let fail = |reason: String| SweepError::Case {
        index,
        values: describe.clone(),
        reason,
    };
    let mut tree = base.clone();
    let mut added = Vec::new();
    for (k, (p, v)) in parameters.iter().zip(&values).enumerate() {
        let existed = set_path(&mut tree, &p.path, v.clone()).map_err(|e| {
            let field = if e.wrong_type {
                format!("values[{}]", pick[k])
            } else {
                "path".to_owned()
            };
            fail(format!("parameters[{k}].{field}: {e}"))
        })?;
        if !existed {
            added.push(format!("parameters[{k}].path `{}`", p.path));
        }
    }
    for path in added_overrides {
        added.push(format!("overrides \"{path}\""));
    }
    let text = toml::to_string(&tree).map_err(|e| fail(format!("writing its scene: {e}")))?;
    let scene = Scene::from_toml_str(&text).map_err(|e| {
        // A line of the resolved scene's text, which is written nowhere yet, would mislead.
        let e = match e {
            SceneError::Invalid { field, reason, .. } => format!("{field}: {reason}"),
            SceneError::Toml {
                field: Some(field),
                message,
                ..
            } => format!("{field}: {message}"),
            SceneError::Toml { message, .. } => message,
            e => e.to_string(),
        };
        let mut reason = format!("the resolved scene is invalid: {e}");
        if !added.is_empty() {
            reason.push_str(&format!(
                " (fields the base scene does not write, added by {}: is a path misspelt?)",
                added.join(", ")
            ));
        } else {
            reason.push_str(&format!(
                " (set by {})",
                parameters
                    .iter()
                    .enumerate()
                    .map(|(k, p)| format!("parameters[{k}].path `{}`", p.path))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        fail(reason)
    })?;
    let mut label = parameters
        .iter()
        .zip(&values)
        .map(|(p, v)| format!("{}-{}", p.short, value_text(v)))
        .collect::<Vec<_>>()
        .join("_");
    label = label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '_') {
                c
            } else {
                '-'
            }
        })
        .take(80)
        .collect();
    Ok(Case {
        index,
        folder: format!("cases/{index:0width$}-{label}"),
        label,
        values,
        hash: scene_hash(&scene),
        scene,
        scene_text: text,
    })
}

/// A value as a case label or a legend shows it: numbers in their shortest round-trip
/// form, strings bare, arrays joined with commas.
pub(crate) fn value_text(v: &Value) -> String {
    match v {
        Value::Float(f) => format_f64(*f),
        Value::Integer(i) => i.to_string(),
        Value::String(s) => s.clone(),
        Value::Boolean(b) => b.to_string(),
        Value::Array(items) => items.iter().map(value_text).collect::<Vec<_>>().join(","),
        other => other.to_string(),
    }
}

/// The hash of a resolved scene that a finished case records (FNV-1a over 64 bits of the
/// scene's JSON): a case whose scene has changed since it ran is run again.
pub fn scene_hash(scene: &Scene) -> u64 {
    let text = serde_json::to_string(scene).expect("a scene serialises");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
gravity = [0.0, -10.0]

[scene]
name = "block-on-ground"

[time]
dt = 0.01
duration = 0.05

[[materials]]
name = "rock"
density = 2000.0
elastic = { young = 1.0e9, poisson = 0.2 }

[[bodies]]
name = "block"
material = "rock"
spacing = 0.25
polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]

[[boundaries]]
name = "ground"
vertices = [[-5.0, 0.0], [5.0, 0.0]]
contact = { law = "frictional", friction_deg = 30.0 }
"#;

    fn sweep(body: &str) -> Result<Sweep, SweepError> {
        Sweep::from_parts(
            &format!("base = \"base.toml\"\n[sweep]\nname = \"s\"\n{body}"),
            BASE,
        )
    }

    fn error(body: &str) -> String {
        sweep(body).unwrap_err().to_string()
    }

    #[test]
    fn a_grid_is_the_product_with_the_first_parameter_slowest() {
        let s = sweep(
            r#"
[[parameters]]
path = "boundaries.ground.contact.friction_deg"
name = "friction"
values = [20, 30.5]
[[parameters]]
path = "materials.rock.density"
values = [1800.0, 2000.0, 2200.0]
"#,
        )
        .unwrap();
        assert_eq!(s.cases.len(), 6);
        let labels: Vec<&str> = s.cases.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "friction-20_density-1800",
                "friction-20_density-2000",
                "friction-20_density-2200",
                "friction-30.5_density-1800",
                "friction-30.5_density-2000",
                "friction-30.5_density-2200",
            ]
        );
        assert_eq!(s.cases[4].folder, "cases/004-friction-30.5_density-2000");
        let c = &s.cases[4].scene;
        assert_eq!(c.materials[0].density, 2000.0);
        assert!(s.cases[4].scene_text.contains("friction_deg = 30.5"));
        assert_eq!(s.parameters[1].name, "materials.rock.density");
        assert_eq!(
            s.describe(&s.cases[0]),
            "friction = 20, materials.rock.density = 1800"
        );
        // Different scenes, different hashes; the same scene, the same hash.
        let hashes: std::collections::HashSet<u64> = s.cases.iter().map(|c| c.hash).collect();
        assert_eq!(hashes.len(), 6);
        assert_eq!(scene_hash(&s.cases[0].scene), s.cases[0].hash);
    }

    #[test]
    fn zip_takes_the_lists_side_by_side_and_overrides_apply_to_every_case() {
        let s = sweep(
            r#"
mode = "zip"
[overrides]
"time.duration" = 0.02
bodies.block.spacing = 0.5
[[parameters]]
path = "time.dt"
values = [0.01, 0.005]
[[parameters]]
path = "scene.description"
values = ["coarse", "fine"]
"#,
        )
        .unwrap();
        assert_eq!(s.cases.len(), 2);
        assert_eq!(s.cases[1].label, "dt-0.005_description-fine");
        assert_eq!(s.cases[1].scene.time.dt, 0.005);
        assert_eq!(s.cases[1].scene.info.description, "fine");
        for c in &s.cases {
            assert_eq!(c.scene.time.duration, 0.02);
            assert_eq!(c.scene.bodies[0].spacing, 0.5);
        }
        assert_eq!(
            s.overrides.iter().map(|o| o.0.as_str()).collect::<Vec<_>>(),
            ["bodies.block.spacing", "time.duration"]
        );
    }

    #[test]
    fn problems_name_the_sweep_files_field() {
        let p = |path: &str, values: &str| {
            format!("[[parameters]]\npath = \"{path}\"\nvalues = {values}\n")
        };
        let e = error(&p("materials.granite.density", "[1.0]"));
        assert!(e.starts_with("case 0 (materials.granite.density = 1): parameters[0].path: `materials.granite.density`"), "{e}");
        assert!(e.contains("named `granite`"), "{e}");
        let e = error(&p("time.dt", "[]"));
        assert!(e.starts_with("parameters[0].values: must hold"), "{e}");
        let e = error(&p("time.dt", "[0.01, \"fast\"]"));
        assert!(
            e.starts_with(
                "case 1 (time.dt = fast): parameters[0].values[1]: `time.dt`: is a float in \
                 the base scene, not a string"
            ),
            "{e}"
        );
        let e = error(&p("time.dt", "[-0.01]"));
        assert!(e.contains("the resolved scene is invalid: time.dt"), "{e}");
        assert!(e.contains("set by parameters[0].path `time.dt`"), "{e}");
        let e = error(&p("time.duraton", "[1.0]"));
        assert!(e.contains("duraton"), "{e}");
        assert!(
            e.contains("added by parameters[0].path `time.duraton`"),
            "{e}"
        );
        let e = error(&p("time..dt", "[1.0]"));
        assert!(e.starts_with("parameters[0].path: `time..dt`"), "{e}");
        let e = error(&(p("time.dt", "[0.01]") + &p("time.dt", "[0.02]")));
        assert!(
            e.starts_with("parameters[1].path: `time.dt` is also parameters[0].path"),
            "{e}"
        );
        let e = error(&p("time.dt", "[{ a = 1 }]"));
        assert!(e.starts_with("parameters[0].values[0]: is a table"), "{e}");
        let e = error(&format!(
            "mode = \"zip\"\n{}{}",
            p("time.dt", "[0.01, 0.02]"),
            p("time.duration", "[1.0]")
        ));
        assert!(
            e.starts_with("parameters[1].values: has 1 values and parameters[0].values has 2"),
            "{e}"
        );
        let e = error("");
        assert!(e.starts_with("parameters: a sweep needs"), "{e}");
        let e = error(&format!("threads = 0\n{}", p("time.dt", "[0.01]")));
        assert!(e.starts_with("sweep.threads"), "{e}");
        let e = error(&format!("mode = \"spiral\"\n{}", p("time.dt", "[0.01]")));
        assert!(e.contains("spiral"), "{e}");
        let e = error(&format!(
            "[overrides]\n\"time.dt\" = 0.02\n{}",
            p("time.dt", "[0.01]")
        ));
        assert!(
            e.starts_with("overrides.\"time.dt\": is also parameters[0].path"),
            "{e}"
        );
        let e = error(&format!(
            "[overrides]\n\"materials.9.density\" = 1.0\n{}",
            p("time.dt", "[0.01]")
        ));
        assert!(e.starts_with("overrides.\"materials.9.density\""), "{e}");
        let e = error(&format!(
            "{}[[parameters]]\npath = \"time.duration\"\nname = \"time.dt\"\nvalues = [1.0]\n",
            p("time.dt", "[0.01]")
        ));
        assert!(
            e.starts_with("parameters[1].name: `time.dt` is also the name of parameters[0]"),
            "{e}"
        );
        let e = error(&format!(
            "{}[[parameters]]\npath = \"time.duration\"\nname = \"status\"\nvalues = [1.0]\n",
            p("time.dt", "[0.01]")
        ));
        assert!(e.starts_with("parameters[1].name: `status`"), "{e}");
    }

    #[test]
    fn plots_are_checked_against_the_parameters() {
        let p = "[[parameters]]\npath = \"time.dt\"\nname = \"dt\"\nvalues = [0.01]\n";
        let e = error(&format!(
            "{p}[[plots]]\nname = \"a b\"\nkind = \"series\"\nx = \"t\"\ny = \"com_x\"\n"
        ));
        assert!(e.starts_with("plots[0].name: `a b`"), "{e}");
        let e = error(&format!(
            "{p}[[plots]]\nname = \"d\"\nkind = \"summary\"\nx = \"spacing\"\ny = [\"steps\"]\n"
        ));
        assert!(
            e.starts_with("plots[0].x: `spacing` is not a parameter (they are `dt`)"),
            "{e}"
        );
        let e = error(&format!(
            "{p}[[plots]]\nname = \"d\"\nkind = \"summary\"\nx = \"dt\"\ny = []\n"
        ));
        assert!(e.starts_with("plots[0].y"), "{e}");
        let e = error(&format!("{p}[[plots]]\nname = \"d\"\nkind = \"pie\"\n"));
        assert!(e.contains("pie"), "{e}");
        let s = sweep(&format!(
            "{p}[[plots]]\nname = \"d\"\nkind = \"summary\"\nx = \"time.dt\"\ny = [\"steps\"]\n\
             [[plots]]\nname = \"d\"\nkind = \"series\"\nx = \"t\"\ny = \"com_x\"\n"
        ));
        assert!(
            s.unwrap_err()
                .to_string()
                .starts_with("plots[1].name: `d` is also")
        );
    }

    #[test]
    fn an_invalid_base_scene_is_named_as_such() {
        let e = Sweep::from_parts(
            "base = \"b.toml\"\n[sweep]\nname = \"s\"\n[[parameters]]\npath = \"time.dt\"\nvalues = [0.01]\n",
            &BASE.replace("density = 2000.0", "density = -1.0"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("base: the base scene: materials[0].density"),
            "{e}"
        );
    }
}
