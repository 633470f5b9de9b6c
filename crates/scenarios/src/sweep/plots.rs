//! The sweep's plots, declared in the sweep file (`[[plots]]`) and drawn into `NAME.svg`.
//!
//! A new kind of plot is a new variant of [`PlotSpec`] (its fields are the sweep file's
//! keys), a check in [`validate`] and a drawing in [`draw`].

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::SweepError;
use super::combine::Table;
use super::spec::{Parameter, Sweep};
use crate::output::{LinePlot, Series, Style, read_csv, write_figure};

/// A plot of the sweep file (`[[plots]]`, tagged by `kind`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PlotSpec {
    /// Columns of every case's `series.csv` against each other, one line a case labelled
    /// by its parameters.
    Series {
        /// The file name, without `.svg`.
        name: String,
        /// The horizontal column of `series.csv`, e.g. `t`.
        x: String,
        /// The vertical column, e.g. `kinetic_energy`.
        y: String,
        /// The title. Default: the sweep's name and `y`.
        #[serde(default)]
        title: Option<String>,
        /// The horizontal axis label. Default: `x`.
        #[serde(default)]
        x_label: Option<String>,
        /// The vertical axis label. Default: `y`.
        #[serde(default)]
        y_label: Option<String>,
        /// Log10 vertical axis.
        #[serde(default)]
        log_y: bool,
    },
    /// A design chart: summary fields (columns of `sweep.csv`) against a numeric
    /// parameter, one line for each field and, in a grid, each combination of the other
    /// parameters (the cases of a zip make one line).
    Summary {
        /// The file name, without `.svg`.
        name: String,
        /// The parameter on the horizontal axis (its name or its path).
        x: String,
        /// The fields on the vertical axis: columns of `sweep.csv`, e.g.
        /// `benchmark.slide` (dotted paths into `summary.json`).
        y: Vec<String>,
        /// The title. Default: the sweep's name.
        #[serde(default)]
        title: Option<String>,
        /// The horizontal axis label. Default: `x`.
        #[serde(default)]
        x_label: Option<String>,
        /// The vertical axis label. Default: the fields, joined.
        #[serde(default)]
        y_label: Option<String>,
        /// Log10 horizontal axis.
        #[serde(default)]
        log_x: bool,
        /// Log10 vertical axis.
        #[serde(default)]
        log_y: bool,
    },
    /// The outlines of every case's body at one snapshot (each case's
    /// `profile-LABEL.csv`, written beside a front run's snapshot plots), one line a case,
    /// with the crest of one case marked: the paper's fig. 16, the cliff behind walls of
    /// each height at one time with the crest of the cliff without a wall.
    Profiles {
        /// The file name, without `.svg`.
        name: String,
        /// The snapshot's label: `t06.30` (a continuous-clock run at 6.3 s), `wf0.20`,
        /// `end03` or `final`.
        label: String,
        /// The index of the case whose crest is marked by a dashed vertical line (e.g. the
        /// case with no wall). Default: none.
        #[serde(default)]
        crest_of: Option<usize>,
        /// The title. Default: the sweep's name and the label.
        #[serde(default)]
        title: Option<String>,
    },
}

impl PlotSpec {
    /// The plot's file name, without `.svg`.
    pub fn name(&self) -> &str {
        match self {
            PlotSpec::Series { name, .. }
            | PlotSpec::Summary { name, .. }
            | PlotSpec::Profiles { name, .. } => name,
        }
    }
}

/// Checks the plots of a sweep file against its parameters.
pub(crate) fn validate(plots: &[PlotSpec], parameters: &[Parameter]) -> Result<(), SweepError> {
    for (k, plot) in plots.iter().enumerate() {
        let field = |f: &str| format!("plots[{k}].{f}");
        let name = plot.name();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            || name.starts_with('.')
        {
            return Err(SweepError::invalid(
                field("name"),
                format!("`{name}` must be a file name of letters, digits, '-', '_' and '.'"),
            ));
        }
        if let Some(j) = plots[..k].iter().position(|p| p.name() == name) {
            return Err(SweepError::invalid(
                field("name"),
                format!("`{name}` is also the name of plots[{j}]"),
            ));
        }
        match plot {
            PlotSpec::Profiles {
                label, crest_of, ..
            } => {
                if label.is_empty()
                    || !label
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
                {
                    return Err(SweepError::invalid(
                        field("label"),
                        format!("`{label}` must be a snapshot's label, e.g. `t06.30` or `final`"),
                    ));
                }
                let cases: usize = parameters.iter().map(|p| p.values.len()).product();
                if let Some(i) = crest_of.filter(|&i| i >= cases.max(1)) {
                    return Err(SweepError::invalid(
                        field("crest_of"),
                        format!("case {i} is past the sweep's last case"),
                    ));
                }
            }
            PlotSpec::Series { x, y, .. } => {
                for (f, v) in [("x", x), ("y", y)] {
                    if v.trim().is_empty() {
                        return Err(SweepError::invalid(
                            field(f),
                            "must name a column of series.csv",
                        ));
                    }
                }
            }
            PlotSpec::Summary { x, y, .. } => {
                let Some(p) = parameters.iter().find(|p| p.name == *x || p.path == *x) else {
                    return Err(SweepError::invalid(
                        field("x"),
                        format!(
                            "`{x}` is not a parameter (they are {})",
                            parameters
                                .iter()
                                .map(|p| format!("`{}`", p.name))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                };
                if let Some(i) = p
                    .values
                    .iter()
                    .position(|v| v.as_float().is_none() && v.as_integer().is_none())
                {
                    return Err(SweepError::invalid(
                        field("x"),
                        format!("`{x}` must take numbers: its value {i} is not one"),
                    ));
                }
                if y.is_empty() || y.iter().any(|f| f.trim().is_empty()) {
                    return Err(SweepError::invalid(
                        field("y"),
                        "must name one or more fields of the summaries, e.g. [\"steps\"]",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Draws the plots of `sweep` into `dir`, from its cases' `series.csv` and from `table`
/// (`sweep.csv`); returns the files written.
pub(crate) fn draw(dir: &Path, sweep: &Sweep, table: &Table) -> Result<Vec<PathBuf>, SweepError> {
    let mut files = Vec::new();
    for (k, plot) in sweep.plots.iter().enumerate() {
        let figure = match plot {
            PlotSpec::Series {
                name: _,
                x,
                y,
                title,
                x_label,
                y_label,
                log_y,
            } => {
                let mut figure = LinePlot::new(
                    title
                        .clone()
                        .unwrap_or_else(|| format!("{}: {y}", sweep.name)),
                    x_label.clone().unwrap_or_else(|| x.clone()),
                    y_label.clone().unwrap_or_else(|| y.clone()),
                );
                figure.log_y = *log_y;
                for case in &sweep.cases {
                    let path = dir.join(&case.folder).join("series.csv");
                    let Ok(series) = read_csv(&path) else {
                        continue;
                    };
                    if let (Some(xs), Some(ys)) = (series.column(x), series.column(y)) {
                        let points = xs.iter().zip(ys).map(|(&a, &b)| [a, b]).collect();
                        figure = figure.with_series(Series::new(
                            sweep.describe(case),
                            points,
                            Style::Line,
                        ));
                    }
                }
                if figure.series.is_empty() {
                    return Err(SweepError::invalid(
                        format!("plots[{k}]"),
                        format!("no case's series.csv has both columns `{x}` and `{y}`"),
                    ));
                }
                figure
            }
            PlotSpec::Summary {
                name: _,
                x,
                y,
                title,
                x_label,
                y_label,
                log_x,
                log_y,
            } => summary_plot(
                sweep,
                table,
                k,
                (x, y),
                (title, x_label, y_label),
                (*log_x, *log_y),
            )?,
            PlotSpec::Profiles {
                name: _,
                label,
                crest_of,
                title,
            } => profiles_plot(dir, sweep, k, label, *crest_of, title)?,
        };
        let path = dir.join(format!("{}.svg", plot.name()));
        write_figure(&path, &figure, sweep.png)?;
        if sweep.png {
            files.push(path.with_extension("png"));
        }
        files.push(path);
    }
    Ok(files)
}

/// The design chart of `plots[k]`: the fields `y` against the parameter `x`, one line for
/// each field and, in a grid, each combination of the other parameters' values (in case
/// order).
fn summary_plot(
    sweep: &Sweep,
    table: &Table,
    k: usize,
    (x, y): (&String, &Vec<String>),
    (title, x_label, y_label): (&Option<String>, &Option<String>, &Option<String>),
    (log_x, log_y): (bool, bool),
) -> Result<LinePlot, SweepError> {
    let p = sweep
        .parameters
        .iter()
        .position(|p| p.name == *x || p.path == *x)
        .expect("validated");
    let x_col = 3 + p;
    let mut figure = LinePlot::new(
        title.clone().unwrap_or_else(|| sweep.name.clone()),
        x_label
            .clone()
            .unwrap_or_else(|| sweep.parameters[p].name.clone()),
        y_label.clone().unwrap_or_else(|| y.join(", ")),
    );
    figure.log_x = log_x;
    figure.log_y = log_y;
    // The other parameters' values of each case, as a legend's words (in a grid; the
    // lists of a zip go together, so that its cases make one line).
    let others = |case: &super::Case| {
        if sweep.mode == super::Mode::Zip {
            return String::new();
        }
        sweep
            .parameters
            .iter()
            .zip(&case.values)
            .enumerate()
            .filter(|(j, _)| *j != p)
            .map(|(_, (q, v))| format!("{} = {}", q.name, super::spec::value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut groups: Vec<String> = Vec::new();
    for case in &sweep.cases {
        let g = others(case);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    for (f, field) in y.iter().enumerate() {
        let Some(col) = table.column(field) else {
            return Err(SweepError::invalid(
                format!("plots[{k}].y[{f}]"),
                format!("`{field}` is not a column of sweep.csv (a number of every summary)"),
            ));
        };
        for group in &groups {
            let mut points: Vec<[f64; 2]> = sweep
                .cases
                .iter()
                .filter(|c| others(c) == *group)
                .filter_map(|c| {
                    let row = &table.numbers[c.index];
                    Some([row[x_col]?, row[col]?])
                })
                .collect();
            points.sort_by(|a, b| a[0].total_cmp(&b[0]));
            let legend = match (y.len() > 1, group.is_empty()) {
                (_, true) => field.clone(),
                (false, false) => group.clone(),
                (true, false) => format!("{field} ({group})"),
            };
            if !points.is_empty() {
                figure = figure.with_series(Series::new(legend, points, Style::LineMarkers));
            }
        }
    }
    Ok(figure)
}

/// The outlines of `plots[k]`: each case's `profile-LABEL.csv`, closed, and a dashed
/// vertical line at the crest of case `crest_of` (the most seaward point of its outline
/// within 1% of its height of its top).
fn profiles_plot(
    dir: &Path,
    sweep: &Sweep,
    k: usize,
    label: &str,
    crest_of: Option<usize>,
    title: &Option<String>,
) -> Result<LinePlot, SweepError> {
    let mut figure = LinePlot::new(
        title
            .clone()
            .unwrap_or_else(|| format!("{}: the profiles at {label}", sweep.name)),
        "x (m)",
        "y (m)",
    );
    let mut crest = None;
    for case in &sweep.cases {
        let path = dir.join(&case.folder).join(format!("profile-{label}.csv"));
        let Ok(outline) = read_csv(&path) else {
            continue;
        };
        let (Some(xs), Some(ys)) = (outline.column("x"), outline.column("y")) else {
            continue;
        };
        let mut points: Vec<[f64; 2]> = xs.iter().zip(ys).map(|(&a, &b)| [a, b]).collect();
        if let Some(&first) = points.first() {
            points.push(first);
        }
        if crest_of == Some(case.index) && !points.is_empty() {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p[1]), h.max(p[1]))
                });
            let x = points
                .iter()
                .filter(|p| p[1] >= hi - 0.01 * (hi - lo))
                .map(|p| p[0])
                .fold(f64::INFINITY, f64::min);
            crest = Some((x, lo, hi, sweep.describe(case)));
        }
        figure = figure.with_series(Series::new(sweep.describe(case), points, Style::Line));
    }
    if figure.series.is_empty() {
        return Err(SweepError::invalid(
            format!("plots[{k}].label"),
            format!("no case has profile-{label}.csv (front runs write one at each snapshot)"),
        ));
    }
    if let Some((x, lo, hi, case)) = crest {
        figure = figure.with_series(Series::new(
            format!("crest of {case}"),
            vec![[x, lo], [x, hi]],
            Style::Dashed,
        ));
    }
    Ok(figure)
}
