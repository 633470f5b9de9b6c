//! The combined outputs of a sweep: `sweep.json`, `sweep.csv` and the plots, from the case
//! folders alone (so that an unsharded sweep and `collect` after shards write the same).

use std::path::{Path, PathBuf};

use serde_json::{Map, Value as Json, json};

use super::exec::{CaseState, case_state, write_shared};
use super::spec::{BASE_COPY, Case, SWEEP_COPY, Sweep};
use super::{SweepError, plots};
use crate::output::format_f64;

/// The combined JSON file.
pub const SWEEP_JSON: &str = "sweep.json";
/// The combined table.
pub const SWEEP_CSV: &str = "sweep.csv";

/// The keys of `summary.json`, at any depth, that hold wall-clock times or numbers made
/// from them: they differ from one run of a case to the next. `sweep.json` moves them out of
/// each case's `summary` into its `wall_times` (by dotted path), and `sweep.csv` leaves
/// them out but for its last column, `wall_time`.
pub const WALL_KEYS: &[&str] = &[
    "wall_time",
    "assembly_time",
    "solve_time",
    "remesh_time",
    "output_time",
    "other_time",
    "region_time",
    "whole_time",
    "whole_estimate",
    "time_saved",
    "reference_wall_time",
];

/// What [`write_combined`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Combined {
    /// The sweep's cases.
    pub cases: usize,
    /// The indices of the cases the solver stopped.
    pub stopped: Vec<usize>,
    /// The files written, `sweep.json`, `sweep.csv` and one SVG a plot.
    pub files: Vec<PathBuf>,
}

/// `talus sweep collect DIR`: reads the sweep that `dir` holds (its `sweep.toml` and
/// `base.toml`), checks that every case is finished, and writes the combined outputs, the
/// same as an unsharded sweep writes. Unfinished cases are listed in the error.
pub fn collect(dir: &Path) -> Result<Combined, SweepError> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path)
            .map_err(SweepError::io("the sweep's copy of its definition, ", path))
    };
    let sweep = Sweep::from_parts(&read(SWEEP_COPY)?, &read(BASE_COPY)?)?;
    write_combined(dir, &sweep)
}

/// Writes `sweep.json`, `sweep.csv` and the plots of `sweep` into `dir` from its case
/// folders, every one of which must hold its finished case.
pub fn write_combined(dir: &Path, sweep: &Sweep) -> Result<Combined, SweepError> {
    let mut summaries = Vec::with_capacity(sweep.cases.len());
    let mut missing = Vec::new();
    for case in &sweep.cases {
        match case_state(dir, sweep, case) {
            CaseState::Finished(s) => summaries.push(s),
            CaseState::Resumable => missing.push(format!("{} (interrupted)", case.folder)),
            CaseState::Fresh(why) => missing.push(format!("{} ({why})", case.folder)),
        }
    }
    if !missing.is_empty() {
        return Err(SweepError::Unfinished {
            missing,
            total: sweep.cases.len(),
        });
    }
    let mut entries = Vec::new();
    let mut stopped = Vec::new();
    let mut rows = Vec::new();
    for (case, summary) in sweep.cases.iter().zip(summaries) {
        let status = summary["status"].as_str().unwrap_or("").to_owned();
        if status == "stopped" {
            stopped.push(case.index);
        }
        let mut summary = summary;
        let mut walls = Map::new();
        take_walls(&mut summary, "", &mut walls);
        let mut scalars = Vec::new();
        scalars_of(&summary, "", &mut scalars);
        rows.push(Row {
            status: status.clone(),
            scalars,
            wall_time: walls.get("wall_time").and_then(Json::as_f64),
        });
        entries.push(json!({
            "index": case.index,
            "label": case.label,
            "folder": case.folder,
            "parameters": parameters_json(sweep, case),
            "scene_hash": format!("{:016x}", case.hash),
            "status": status,
            "summary": summary,
            "wall_times": walls,
        }));
    }
    let doc = json!({
        "talus": env!("CARGO_PKG_VERSION"),
        "sweep": {
            "name": sweep.name,
            "description": sweep.description,
            "mode": sweep.mode,
            "cases": sweep.cases.len(),
            "options": sweep.options,
            "parameters": sweep.parameters.iter().map(|p| json!({
                "name": p.name,
                "path": p.path,
                "values": p.values,
            })).collect::<Vec<_>>(),
            "overrides": sweep.overrides.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<Map<_, _>>(),
        },
        "cases": entries,
    });
    let mut files = Vec::new();
    let json_path = dir.join(SWEEP_JSON);
    let text = serde_json::to_string_pretty(&doc).expect("the sweep serialises") + "\n";
    write_shared(&json_path, text.as_bytes())?;
    files.push(json_path);
    let table = Table::new(sweep, &rows);
    let csv_path = dir.join(SWEEP_CSV);
    write_shared(&csv_path, table.csv().as_bytes())?;
    files.push(csv_path);
    files.extend(plots::draw(dir, sweep, &table)?);
    Ok(Combined {
        cases: sweep.cases.len(),
        stopped,
        files,
    })
}

/// The case's parameters as a JSON object, name → value.
pub(crate) fn parameters_json(sweep: &Sweep, case: &Case) -> Map<String, Json> {
    sweep
        .parameters
        .iter()
        .zip(&case.values)
        .map(|(p, v)| (p.name.clone(), json!(v)))
        .collect()
}

/// Moves the wall-time keys of `value` (at any depth) into `walls`, by dotted path.
fn take_walls(value: &mut Json, prefix: &str, walls: &mut Map<String, Json>) {
    match value {
        Json::Object(map) => {
            for key in WALL_KEYS {
                if let Some(v) = map.remove(*key) {
                    walls.insert(join(prefix, key), v);
                }
            }
            for (k, v) in map.iter_mut() {
                take_walls(v, &join(prefix, k), walls);
            }
        }
        Json::Array(items) => {
            for (i, v) in items.iter_mut().enumerate() {
                take_walls(v, &join(prefix, &i.to_string()), walls);
            }
        }
        _ => {}
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// A cell of `sweep.csv` from a summary: a number or a boolean.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Cell {
    /// A number, written in its shortest round-trip form (integers as integers).
    Number(Json),
    /// A boolean.
    Bool(bool),
}

impl Cell {
    fn text(&self) -> String {
        match self {
            Cell::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
                (Some(u), _, _) => u.to_string(),
                (_, Some(i), _) => i.to_string(),
                (_, _, Some(f)) => format_f64(f),
                _ => String::new(),
            },
            Cell::Bool(b) => b.to_string(),
        }
    }

    /// The cell as a number for plots (a boolean is 0 or 1).
    pub(crate) fn number(&self) -> Option<f64> {
        match self {
            Cell::Number(n) => n.as_f64(),
            Cell::Bool(b) => Some(f64::from(u8::from(*b))),
        }
    }
}

/// The numbers and booleans of a summary by dotted path, in the summary's key order.
fn scalars_of(value: &Json, prefix: &str, out: &mut Vec<(String, Cell)>) {
    match value {
        Json::Number(_) => out.push((prefix.to_owned(), Cell::Number(value.clone()))),
        Json::Bool(b) => out.push((prefix.to_owned(), Cell::Bool(*b))),
        Json::Object(map) => {
            for (k, v) in map {
                scalars_of(v, &join(prefix, k), out);
            }
        }
        Json::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                scalars_of(v, &join(prefix, &i.to_string()), out);
            }
        }
        Json::String(_) | Json::Null => {}
    }
}

struct Row {
    status: String,
    scalars: Vec<(String, Cell)>,
    wall_time: Option<f64>,
}

/// `sweep.csv` in memory: one row a case.
pub(crate) struct Table {
    /// The header: index, label, status, the parameters, the summaries' fields, wall_time.
    pub names: Vec<String>,
    /// The cells of each row, by column; `None` where a case has no such field.
    pub rows: Vec<Vec<Option<String>>>,
    /// The numbers of each row's cells, by column.
    pub numbers: Vec<Vec<Option<f64>>>,
}

impl Table {
    fn new(sweep: &Sweep, rows: &[Row]) -> Table {
        // The summaries' fields: every one that some case has, in the order of the first
        // case that has it.
        let mut fields: Vec<String> = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for row in rows {
            for (name, _) in &row.scalars {
                if seen.insert(name.clone()) {
                    fields.push(name.clone());
                }
            }
        }
        let mut names: Vec<String> = ["index", "label", "status"].map(String::from).to_vec();
        names.extend(sweep.parameters.iter().map(|p| p.name.clone()));
        // A summary field named as a parameter or a column of the sweep's own is
        // `summary.FIELD`.
        let taken = |f: &str| names.iter().any(|n| n == f) || f == "wall_time";
        let header: Vec<String> = fields
            .iter()
            .map(|f| {
                if taken(f) {
                    format!("summary.{f}")
                } else {
                    f.clone()
                }
            })
            .collect();
        names.extend(header);
        names.push("wall_time".into());
        let mut cells = Vec::new();
        let mut numbers = Vec::new();
        for (case, row) in sweep.cases.iter().zip(rows) {
            let mut text = vec![
                Some(case.index.to_string()),
                Some(case.label.clone()),
                Some(row.status.clone()),
            ];
            let mut nums = vec![Some(case.index as f64), None, None];
            for v in &case.values {
                text.push(Some(super::spec::value_text(v)));
                nums.push(v.as_float().or(v.as_integer().map(|i| i as f64)));
            }
            for f in &fields {
                let cell = row.scalars.iter().find(|(n, _)| n == f).map(|(_, c)| c);
                text.push(cell.map(Cell::text));
                nums.push(cell.and_then(Cell::number));
            }
            text.push(row.wall_time.map(format_f64));
            nums.push(row.wall_time);
            cells.push(text);
            numbers.push(nums);
        }
        Table {
            names,
            rows: cells,
            numbers,
        }
    }

    /// The column called `name` (or `summary.NAME`).
    pub(crate) fn column(&self, name: &str) -> Option<usize> {
        let prefixed = format!("summary.{name}");
        self.names
            .iter()
            .position(|n| n == name)
            .or_else(|| self.names.iter().position(|n| *n == prefixed))
    }

    fn csv(&self) -> String {
        let mut out = self
            .names
            .iter()
            .map(|n| quote(n))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for row in &self.rows {
            let line = row
                .iter()
                .map(|c| c.as_deref().map_or(String::new(), quote))
                .collect::<Vec<_>>()
                .join(",");
            out.push_str(&line);
            out.push('\n');
        }
        out
    }
}

/// A CSV field, quoted if it needs to be.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}
