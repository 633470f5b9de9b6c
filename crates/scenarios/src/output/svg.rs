//! Dependency-free line plots as SVG.
//!
//! A [`LinePlot`] holds a title, axis labels and [`Series`] of (x, y) points drawn as solid
//! lines, dashed lines, markers or lines with markers. [`render_svg`] draws it on a 720 × 480 px
//! canvas:
//! a framed plot area with grid lines at "nice" ticks (1, 2 or 5 × 10ᵏ on a linear axis,
//! powers of ten on a log10 axis, with unlabelled minor ticks at 2‥9 × 10ᵏ), tick labels, a
//! legend of the named series in the corner of the plot area that hides the fewest points,
//! and a colour per series from [`PALETTE`] unless the series sets its own.
//!
//! Points with a non-finite coordinate (or a non-positive one on a log axis) are skipped and
//! break the line there. Without an explicit range an axis spans its data, widened to the
//! enclosing ticks; with one, points outside it are clipped. Coordinates are written rounded
//! to 0.01 px, so the same plot gives the same bytes.
//!
//! Two helpers serve particular figures:
//!
//! - [`staircase`] turns a sequence of failures (cohesion at failure, crest retreat after it)
//!   into the step line of a "normalised cohesion against crest retreat" plot (the paper's
//!   fig. 8); draw it as an ordinary [`Series`].
//! - [`LinePlot::with_equal_aspect`] gives both axes the same scale (1 m across is as long as
//!   1 m up, as for the cliff profiles of fig. 9); the canvas height then follows the data.
//!   [`Series::closed`] closes an outline into a polygon.
//!
//! The scalar-field plots of [`super::field_plot`] share the axes and the layout code here.

use std::fmt::Write as _;
use std::path::Path;

use super::{OutputError, Result, write_atomic, xml_escape};

/// Colours given to series without their own, by series index (the "tab10" palette).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Canvas width (px).
const WIDTH: f64 = 720.0;
/// Canvas height (px).
const HEIGHT: f64 = 480.0;
/// Plot area: left, top, right, bottom (px).
const AREA: [f64; 4] = [84.0, 44.0, 696.0, 416.0];
/// The series are clipped to the plot area widened by this (px).
const CLIP_MARGIN: f64 = 2.0;
/// Coordinates are clamped to ±this (px) so that far-away points stay printable.
const FAR: f64 = 1e5;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points.
    #[default]
    Line,
    /// A dashed line through the points (e.g. an analytical reference).
    Dashed,
    /// An open circle at each point, no line.
    Markers,
    /// A solid line with an open circle at each point.
    LineMarkers,
    /// A dashed line with an open circle at each point (e.g. a reference with its data
    /// points).
    DashedMarkers,
}

impl Style {
    /// Whether the style draws a line through the points.
    fn has_line(self) -> bool {
        self != Self::Markers
    }

    /// Whether the style draws a circle at each point.
    fn has_markers(self) -> bool {
        matches!(
            self,
            Self::Markers | Self::LineMarkers | Self::DashedMarkers
        )
    }
}

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The legend entry; an empty name keeps the series out of the legend.
    pub name: String,
    /// The (x, y) points, drawn in order.
    pub points: Vec<[f64; 2]>,
    /// Line, dashed line, markers or a line with markers.
    pub style: Style,
    /// Any SVG colour (`"#1f77b4"`, `"black"`); `None` takes [`PALETTE`] at the series index.
    pub colour: Option<String>,
}

impl Series {
    /// A series in the palette colour of its position.
    pub fn new(name: impl Into<String>, points: Vec<[f64; 2]>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
            colour: None,
        }
    }

    /// Sets the colour (builder style), e.g. to pair a numerical line with its reference.
    pub fn with_colour(mut self, colour: impl Into<String>) -> Self {
        self.colour = Some(colour.into());
        self
    }

    /// Closes the outline (builder style): appends the first point after the last, unless
    /// they are already equal, so that a line style draws a closed polygon.
    pub fn closed(mut self) -> Self {
        if let (Some(&first), Some(&last)) = (self.points.first(), self.points.last())
            && first != last
        {
            self.points.push(first);
        }
        self
    }
}

/// A 2-D line plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label, with its unit (e.g. `"t (s)"`).
    pub x_label: String,
    /// Vertical axis label, with its unit.
    pub y_label: String,
    /// The curves, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Fixed horizontal range `[min, max]`; `None` fits the data.
    pub x_range: Option<[f64; 2]>,
    /// Fixed vertical range `[min, max]`; `None` fits the data.
    pub y_range: Option<[f64; 2]>,
    /// Log10 horizontal axis.
    pub log_x: bool,
    /// Log10 vertical axis.
    pub log_y: bool,
    /// Equal scales on both axes (see [`LinePlot::with_equal_aspect`]).
    pub equal_aspect: bool,
}

impl LinePlot {
    /// An empty plot with linear axes fitted to the data.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Adds a series (builder style).
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Draws both axes to the same scale (builder style): a data unit is as many pixels
    /// across as up, e.g. for outlines in metres.
    ///
    /// The plot area keeps its width (612 px) and takes the height that the data's aspect
    /// asks for, between 180 and 720 px; the canvas grows or shrinks with it. When the
    /// height hits a bound, or when [`x_range`](Self::x_range) and
    /// [`y_range`](Self::y_range) are both fixed, the axis with room to spare is widened about
    /// its centre (a fixed range is the least that is shown). Both axes get the same tick
    /// step. Log axes are refused by [`render_svg`].
    pub fn with_equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }
}

/// The step line of failures on a "normalised cohesion c/(γH) against crest retreat CR/H"
/// plot (the paper's fig. 8), as points `[CR/H, c/(γH)]`.
///
/// The cliff starts intact (CR = 0) at cohesion ratio `start_cohesion_ratio`; each failure
/// `[c_i/(γH), CR_i/H]` happens when the weakening cohesion reaches `c_i` and moves the crest
/// to `CR_i`. The line goes down from `(0, c₀)` to `(0, c₁)`, across to `(CR₁, c₁)`, down to
/// `(CR₁, c₂)`, across to `(CR₂, c₂)` and so on, ending at the last failure `(CRₙ, cₙ)`.
/// Without failures it is the single point `(0, c₀)`. Draw it with
/// `Series::new(name, staircase(c0, &failures), Style::Line)`.
pub fn staircase(start_cohesion_ratio: f64, failures: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut points = Vec::with_capacity(1 + 2 * failures.len());
    points.push([0.0, start_cohesion_ratio]);
    let mut retreat = 0.0;
    for &[cohesion, crest_retreat] in failures {
        points.push([retreat, cohesion]);
        points.push([crest_retreat, cohesion]);
        retreat = crest_retreat;
    }
    points
}

/// Renders `plot` and writes it to `path` (through a temporary file and a rename).
pub fn write_svg(path: impl AsRef<Path>, plot: &LinePlot) -> Result<()> {
    let text = render_svg(plot)?;
    write_atomic(path.as_ref(), text.as_bytes())
}

/// Nice tick values (1, 2 or 5 × 10ᵏ apart, about `target` intervals) covering `[lo, hi]`:
/// the first is ≤ `lo` and the last ≥ `hi`. Values are the nearest `f64` to the decimal
/// (`0.3`, not `0.30000000000000004`). Returns `[lo]` for an empty or non-finite span.
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    nice_ticks(lo, hi, target as f64)
}

/// [`linear_ticks`] for a fractional number of intervals.
fn nice_ticks(lo: f64, hi: f64, target: f64) -> Vec<f64> {
    let Some((m, e)) = nice_step(lo, hi, target) else {
        return vec![lo];
    };
    let step = decimal(m, e);
    // Tick i sits at i·m·10^e; correct the rounded guesses so that the ticks cover the span.
    let mut first = (lo / step).floor() as i64;
    first -= i64::from(decimal(first * m, e) > lo);
    let mut last = (hi / step).ceil() as i64;
    last += i64::from(decimal(last * m, e) < hi);
    (first..=last).map(|i| decimal(i * m, e)).collect()
}

/// Powers of ten covering `[lo, hi]` (both > 0): the first ≤ `lo`, the last ≥ `hi`, at least
/// two, every decade or every 2, 5, 10, … decades when the span is wide. Returns an empty
/// vector for a non-positive or non-finite bound.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return Vec::new();
    }
    let (k0, k1) = (
        exponent_floor(lo),
        exponent_ceil(hi).max(exponent_floor(lo) + 1),
    );
    let every = decade_step(k1 - k0);
    let k0 = k0.div_euclid(every) * every;
    let k1 = k0 + (k1 - k0 + every - 1) / every * every;
    (k0..=k1)
        .step_by(every as usize)
        .map(power_of_ten)
        .collect()
}

/// Renders `plot` as an SVG document.
///
/// Errors if an explicit range is empty or not finite, or not positive on a log axis, or if
/// an equal-aspect plot has a log axis.
pub fn render_svg(plot: &LinePlot) -> Result<String> {
    let plot_error = |reason: String| OutputError::Plot {
        title: plot.title.clone(),
        reason,
    };
    let xs = || {
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p[0]))
    };
    let ys = || {
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p[1]))
    };
    let [left, top, right, bottom] = AREA;
    let (x, y, layout) = if plot.equal_aspect {
        if plot.log_x || plot.log_y {
            return Err(plot_error("equal aspect needs linear axes".to_owned()));
        }
        let (x, y, h) = equal_axes(
            xs(),
            ys(),
            [plot.x_range, plot.y_range],
            [left, right],
            top,
            EQUAL_HEIGHT,
        )
        .map_err(plot_error)?;
        let layout = Layout {
            width: WIDTH,
            height: top + h + (HEIGHT - bottom),
            area: [left, top, right, top + h],
        };
        (x, y, layout)
    } else {
        let axis_error = |name| move |reason| plot_error(format!("{name} axis: {reason}"));
        let x = Axis::new(xs(), plot.x_range, plot.log_x, [left, right], 6.0)
            .map_err(axis_error("x"))?;
        let y = Axis::new(ys(), plot.y_range, plot.log_y, [bottom, top], 5.0)
            .map_err(axis_error("y"))?;
        let layout = Layout {
            width: WIDTH,
            height: HEIGHT,
            area: AREA,
        };
        (x, y, layout)
    };

    let mut out = layout.open("plot-area", "");
    layout.axes(&mut out, &x, &y, true);

    // The series over the frame, clipped to the plot area (and a margin, so that a line on
    // the frame shows whole); `drawn` samples what they cover, for the legend.
    out.push_str("<g clip-path=\"url(#plot-area)\" fill=\"none\">\n");
    let mut drawn: Vec<[f64; 2]> = Vec::new();
    for (i, s) in plot.series.iter().enumerate() {
        let colour = colour(s, i);
        let pts: Vec<Option<[f64; 2]>> = s
            .points
            .iter()
            .map(|&[a, b]| Some([x.map(a)?, y.map(b)?]))
            .collect();
        if s.style.has_line() {
            // A point that cannot be drawn lifts the pen: the next one starts a new subpath.
            let mut d = String::new();
            let mut pen_down = false;
            for p in &pts {
                if let Some([a, b]) = p {
                    let op = if pen_down { 'L' } else { 'M' };
                    let _ = write!(
                        d,
                        "{}{op}{} {}",
                        if d.is_empty() { "" } else { " " },
                        num(*a),
                        num(*b)
                    );
                }
                pen_down = p.is_some();
            }
            for pair in pts.windows(2) {
                if let [Some(a), Some(b)] = pair {
                    drawn.extend((1..8).map(|k| lerp(*a, *b, f64::from(k) / 8.0)));
                }
            }
            let _ = writeln!(
                out,
                "<path d=\"{d}\" stroke=\"{colour}\" stroke-width=\"1.8\" \
                 stroke-linejoin=\"round\"{}/>",
                dash(s.style)
            );
        }
        if s.style.has_markers() {
            let _ = writeln!(out, "<g stroke=\"{colour}\" stroke-width=\"1.5\">");
            for &[a, b] in pts.iter().flatten() {
                let _ = writeln!(
                    out,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\"/>",
                    num(a),
                    num(b)
                );
            }
            out.push_str("</g>\n");
        }
        drawn.extend(pts.iter().flatten());
    }
    out.push_str("</g>\n");
    legend(&mut out, plot, &drawn, layout.area);
    layout.labels(&mut out, &plot.title, &plot.x_label, &plot.y_label);
    out.push_str("</svg>\n");
    Ok(out)
}

/// Draws the legend of the named series in the corner of the plot `area` that covers the
/// fewest of the `drawn` points (ties: top right, top left, bottom right, bottom left).
fn legend(out: &mut String, plot: &LinePlot, drawn: &[[f64; 2]], area: [f64; 4]) {
    let entries: Vec<(usize, &Series)> = plot
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.name.is_empty())
        .collect();
    if entries.is_empty() {
        return;
    }
    // Text width estimated at 7 px a character (12 px sans-serif).
    let chars = entries
        .iter()
        .map(|(_, s)| s.name.chars().count())
        .max()
        .unwrap_or(0);
    let (w, h) = (
        52.0 + 7.0 * chars as f64,
        10.0 + 18.0 * entries.len() as f64,
    );
    let [left, top, right, bottom] = area;
    let (xl, xr, yt, yb) = (left + 8.0, right - 8.0 - w, top + 8.0, bottom - 8.0 - h);
    let covered = |[cx, cy]: [f64; 2]| {
        let inside = |&&[a, b]: &&[f64; 2]| a >= cx && a <= cx + w && b >= cy && b <= cy + h;
        drawn.iter().filter(inside).count()
    };
    let mut corner = [xr, yt];
    for c in [[xl, yt], [xr, yb], [xl, yb]] {
        if covered(c) < covered(corner) {
            corner = c;
        }
    }
    let [bx, by] = corner;
    let _ = writeln!(
        out,
        "<g><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\" \
         fill-opacity=\"0.9\" stroke=\"#b0b0b0\"/>",
        num(bx),
        num(by),
        num(w),
        num(h)
    );
    for (row, &(i, s)) in entries.iter().enumerate() {
        let (colour, yc) = (colour(s, i), by + 14.0 + 18.0 * row as f64);
        let (x0, x1) = (bx + 8.0, bx + 36.0);
        if s.style.has_line() {
            let attrs = format!(" stroke=\"{colour}\" stroke-width=\"1.8\"{}", dash(s.style));
            line(out, [x0, yc], [x1, yc], &attrs);
        }
        if s.style.has_markers() {
            let _ = writeln!(
                out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"none\" stroke=\"{colour}\" \
                 stroke-width=\"1.5\"/>",
                num((x0 + x1) / 2.0),
                num(yc)
            );
        }
        text(out, [x1 + 8.0, yc + 4.0], "", &xml_escape(&s.name));
    }
    out.push_str("</g>\n");
}

/// The series' colour, escaped: its own or the palette's at index `i`.
fn colour(s: &Series, i: usize) -> String {
    xml_escape(s.colour.as_deref().unwrap_or(PALETTE[i % PALETTE.len()]))
}

/// The dash attribute of a line style.
fn dash(style: Style) -> &'static str {
    if matches!(style, Style::Dashed | Style::DashedMarkers) {
        " stroke-dasharray=\"7 4\""
    } else {
        ""
    }
}

/// Bounds of the plot-area height of an equal-aspect [`LinePlot`] (px).
const EQUAL_HEIGHT: [f64; 2] = [180.0, 720.0];
/// Aimed-at distance between ticks on equal-aspect axes (px).
const TICK_PX: f64 = 90.0;

/// A canvas and its plot area, and the parts of a plot drawn around the data.
pub(super) struct Layout {
    /// Canvas width (px).
    pub(super) width: f64,
    /// Canvas height (px).
    pub(super) height: f64,
    /// Plot area: left, top, right, bottom (px).
    pub(super) area: [f64; 4],
}

impl Layout {
    /// The opening of the document: the `<svg>` element, a white background and the `<defs>`
    /// with the clip path `clip_id` (the plot area and a margin) and `extra_defs`.
    pub(super) fn open(&self, clip_id: &str, extra_defs: &str) -> String {
        let [left, top, right, bottom] = self.area;
        let (w, h) = (self.width, self.height);
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Helvetica, Arial, \
             sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" \
             fill=\"white\"/>\n<defs><clipPath id=\"{clip_id}\"><rect x=\"{}\" y=\"{}\" \
             width=\"{}\" height=\"{}\"/></clipPath>{extra_defs}</defs>\n",
            num(left - CLIP_MARGIN),
            num(top - CLIP_MARGIN),
            num(right - left + 2.0 * CLIP_MARGIN),
            num(bottom - top + 2.0 * CLIP_MARGIN)
        )
    }

    /// Grid lines at the major ticks (if `grid`), tick marks outside the frame, tick labels
    /// and the frame.
    pub(super) fn axes(&self, out: &mut String, x: &Axis, y: &Axis, grid: bool) {
        let [left, top, right, bottom] = self.area;
        if grid {
            out.push_str("<g stroke=\"#e4e4e4\">\n");
            for p in x.ticks.iter().map(|&t| x.px(t)) {
                line(out, [p, top], [p, bottom], "");
            }
            for p in y.ticks.iter().map(|&t| y.px(t)) {
                line(out, [left, p], [right, p], "");
            }
            out.push_str("</g>\n");
        }
        out.push_str("<g stroke=\"black\">\n");
        for (ticks, len) in [(&x.ticks, 6.0), (&x.minor, 3.0)] {
            for p in ticks.iter().map(|&t| x.px(t)) {
                line(out, [p, bottom], [p, bottom + len], "");
            }
        }
        for (ticks, len) in [(&y.ticks, 6.0), (&y.minor, 3.0)] {
            for p in ticks.iter().map(|&t| y.px(t)) {
                line(out, [left - len, p], [left, p], "");
            }
        }
        out.push_str("</g>\n<g text-anchor=\"middle\">\n");
        for (&t, label) in x.ticks.iter().zip(x.labels()) {
            text(out, [x.px(t), bottom + 20.0], "", &label);
        }
        out.push_str("</g>\n<g text-anchor=\"end\">\n");
        for (&t, label) in y.ticks.iter().zip(y.labels()) {
            text(out, [left - 10.0, y.px(t) + 4.0], "", &label);
        }
        let _ = writeln!(
            out,
            "</g>\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" \
             stroke=\"black\"/>",
            num(left),
            num(top),
            num(right - left),
            num(bottom - top)
        );
    }

    /// The title above the plot area and the axis labels; the texts are escaped here.
    pub(super) fn labels(&self, out: &mut String, title: &str, x_label: &str, y_label: &str) {
        let [left, top, right, bottom] = self.area;
        let centre = (left + right) / 2.0;
        text(
            out,
            [centre, 28.0],
            " text-anchor=\"middle\" font-size=\"16\" font-weight=\"bold\"",
            &xml_escape(title),
        );
        text(
            out,
            [centre, self.height - 16.0],
            " text-anchor=\"middle\" font-size=\"14\"",
            &xml_escape(x_label),
        );
        let (cx, cy) = (22.0, (top + bottom) / 2.0);
        let rotate = format!(
            " transform=\"rotate(-90 {} {})\" text-anchor=\"middle\" font-size=\"14\"",
            num(cx),
            num(cy)
        );
        text(out, [cx, cy], &rotate, &xml_escape(y_label));
    }
}

/// Linear axes with the same scale (px per data unit) over the data `xs`, `ys` (or the fixed
/// `ranges`, x then y): the plot area spans `x_px` across and starts at `top`; its height,
/// returned with the axes, is what the data's aspect asks for within `heights`. The axis
/// with room to spare is widened about its centre. Errors name the axis at fault.
pub(super) fn equal_axes(
    xs: impl Iterator<Item = f64>,
    ys: impl Iterator<Item = f64>,
    ranges: [Option<[f64; 2]>; 2],
    x_px: [f64; 2],
    top: f64,
    heights: [f64; 2],
) -> std::result::Result<(Axis, Axis, f64), String> {
    let w = x_px[1] - x_px[0];
    let x0 = Axis::new(xs, ranges[0], false, x_px, w / TICK_PX)
        .map_err(|reason| format!("x axis: {reason}"))?;
    let y0 = Axis::new(ys, ranges[1], false, [1.0, 0.0], heights[0] / TICK_PX)
        .map_err(|reason| format!("y axis: {reason}"))?;
    let (dx, dy) = (x0.hi - x0.lo, y0.hi - y0.lo);
    let h = (w * dy / dx).clamp(heights[0], heights[1]);
    let widened = |a: &Axis, span: f64| {
        let (centre, half) = ((a.lo + a.hi) / 2.0, span / 2.0);
        [(centre - half).min(a.lo), (centre + half).max(a.hi)]
    };
    let (x_range, y_range) = if w / dx <= h / dy {
        ([x0.lo, x0.hi], widened(&y0, h * dx / w))
    } else {
        (widened(&x0, w * dy / h), [y0.lo, y0.hi])
    };
    let none = std::iter::empty;
    let x = Axis::new(none(), Some(x_range), false, x_px, w / TICK_PX);
    let y = Axis::new(none(), Some(y_range), false, [top + h, top], h / TICK_PX);
    Ok((x?, y?, h))
}

/// Appends a `<line>` from `a` to `b` with extra attributes `attrs` (leading space).
pub(super) fn line(out: &mut String, a: [f64; 2], b: [f64; 2], attrs: &str) {
    let (x1, y1, x2, y2) = (num(a[0]), num(a[1]), num(b[0]), num(b[1]));
    let _ = writeln!(
        out,
        "<line x1=\"{x1}\" y1=\"{y1}\" x2=\"{x2}\" y2=\"{y2}\"{attrs}/>"
    );
}

/// Appends a `<text>` at `at` with extra attributes `attrs`; `content` is already escaped.
pub(super) fn text(out: &mut String, at: [f64; 2], attrs: &str, content: &str) {
    let (x, y) = (num(at[0]), num(at[1]));
    let _ = writeln!(out, "<text x=\"{x}\" y=\"{y}\"{attrs}>{content}</text>");
}

/// One axis: its range, ticks and the map from data to pixels.
pub(super) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    /// Pixel positions of `lo` and `hi`.
    px_range: [f64; 2],
    ticks: Vec<f64>,
    minor: Vec<f64>,
    /// (mantissa, exponent) of the linear tick step, for labels.
    step: (i64, i32),
    /// Whether the ticks are powers of ten, labelled 10^k.
    powers: bool,
}

impl Axis {
    /// The axis over `data` (or the fixed `range`) drawn on `px_range` (the pixels of the
    /// low and the high end) with about `target` tick intervals. Errors say what is wrong
    /// with the range.
    pub(super) fn new(
        data: impl Iterator<Item = f64>,
        range: Option<[f64; 2]>,
        log: bool,
        px_range: [f64; 2],
        target: f64,
    ) -> std::result::Result<Self, String> {
        let (lo, hi, fixed) = match range {
            Some([lo, hi]) => {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(format!("range [{lo}, {hi}] must be finite and increasing"));
                }
                if log && lo <= 0.0 {
                    return Err(format!("range [{lo}, {hi}] must be positive on a log axis"));
                }
                (lo, hi, true)
            }
            None => {
                let usable = data.filter(|v| v.is_finite() && (!log || *v > 0.0));
                let (lo, hi) = usable.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
                match (lo <= hi, log) {
                    (false, false) => (0.0, 1.0, false),
                    (false, true) => (1.0, 10.0, false),
                    (true, false) if lo == hi => {
                        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
                        (lo - pad, hi + pad, false)
                    }
                    (true, _) => (lo, hi, false),
                }
            }
        };
        let mut axis = Self {
            lo,
            hi,
            log,
            px_range,
            ticks: Vec::new(),
            minor: Vec::new(),
            step: (1, 0),
            powers: log,
        };
        if log {
            axis.ticks = log_ticks(lo, hi);
            if log_ticks_every(lo, hi) == 1 && axis.ticks.len() <= 9 {
                for w in axis.ticks.windows(2) {
                    axis.minor.extend((2..10).map(|m| w[0] * f64::from(m)));
                }
            }
        } else {
            axis.ticks = nice_ticks(lo, hi, target);
            axis.step = nice_step(lo, hi, target).unwrap_or((1, 0));
        }
        if fixed {
            let tol = (hi - lo) * 1e-9;
            let inside = |t: &f64| *t >= lo - tol && *t <= hi + tol;
            axis.ticks.retain(inside);
            axis.minor.retain(inside);
            if log && axis.ticks.len() < 2 {
                // Less than a decade shown: linear nice ticks, placed on the log scale.
                axis.ticks = nice_ticks(lo, hi, target);
                axis.ticks.retain(inside);
                axis.step = nice_step(lo, hi, target).unwrap_or((1, 0));
                (axis.minor, axis.powers) = (Vec::new(), false);
            }
        } else if let (Some(&a), Some(&b)) = (axis.ticks.first(), axis.ticks.last()) {
            (axis.lo, axis.hi) = (a, b);
        }
        Ok(axis)
    }

    /// Pixel coordinate of data value `v` (clamped to ±[`FAR`] px).
    pub(super) fn px(&self, v: f64) -> f64 {
        let t = |v: f64| if self.log { v.log10() } else { v };
        let f = (t(v) - t(self.lo)) / (t(self.hi) - t(self.lo));
        (self.px_range[0] + f * (self.px_range[1] - self.px_range[0])).clamp(-FAR, FAR)
    }

    /// Pixel coordinate of a drawable value, `None` for one that cannot be drawn.
    pub(super) fn map(&self, v: f64) -> Option<f64> {
        (v.is_finite() && (!self.log || v > 0.0)).then(|| self.px(v))
    }

    /// Tick labels (SVG text content).
    fn labels(&self) -> Vec<String> {
        if self.powers {
            let sup = |k: i32| format!("10<tspan dy=\"-7\" font-size=\"9\">{k}</tspan>");
            return self.ticks.iter().map(|&t| sup(exponent_floor(t))).collect();
        }
        let (_, e) = self.step;
        let big = self.ticks.iter().fold(0.0f64, |a, t| a.max(t.abs()));
        self.ticks
            .iter()
            .map(|&t| {
                if t == 0.0 {
                    "0".to_owned()
                } else if (-4..=5).contains(&e) && big < 1e6 {
                    format!("{t:.*}", (-e).max(0) as usize)
                } else {
                    format!("{t:.*e}", (exponent_floor(t.abs()) - e).max(0) as usize)
                }
            })
            .collect()
    }
}

/// The tick step (mantissa 1, 2 or 5, exponent) for about `target` intervals over the span.
fn nice_step(lo: f64, hi: f64, target: f64) -> Option<(i64, i32)> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return None;
    }
    let raw = span / target.max(1.0);
    let e = exponent_floor(raw);
    let f = raw / decimal(1, e);
    Some(match f {
        f if f < 1.5 => (1, e),
        f if f < 3.0 => (2, e),
        f if f < 7.0 => (5, e),
        _ => (1, e + 1),
    })
}

/// The decade step of [`log_ticks`] for the span `[lo, hi]`.
fn log_ticks_every(lo: f64, hi: f64) -> i32 {
    decade_step(exponent_ceil(hi).max(exponent_floor(lo) + 1) - exponent_floor(lo))
}

/// Decades between labelled log ticks: 1 up to 8 decades, then 2, 5, 10, 20, … as needed
/// to keep at most 8 intervals.
fn decade_step(decades: i32) -> i32 {
    let mut scale = 1;
    loop {
        for m in [1, 2, 5] {
            if decades <= 8 * m * scale {
                return m * scale;
            }
        }
        scale *= 10;
    }
}

/// The nearest `f64` to the decimal `m × 10^e`.
fn decimal(m: i64, e: i32) -> f64 {
    if e >= 0 {
        m as f64 * 10f64.powi(e)
    } else {
        m as f64 / 10f64.powi(-e)
    }
}

/// Exactly 10^k (parsed, so that 10^-3 is the literal `1e-3`).
fn power_of_ten(k: i32) -> f64 {
    format!("1e{k}").parse().unwrap_or(f64::NAN)
}

/// The largest k with 10^k ≤ v (v > 0).
fn exponent_floor(v: f64) -> i32 {
    let k = v.log10().floor() as i32;
    if power_of_ten(k) > v {
        k - 1
    } else if power_of_ten(k + 1) <= v {
        k + 1
    } else {
        k
    }
}

/// The smallest k with 10^k ≥ v (v > 0).
fn exponent_ceil(v: f64) -> i32 {
    let k = exponent_floor(v);
    if power_of_ten(k) < v { k + 1 } else { k }
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// A pixel coordinate rounded to 0.01 px, without trailing zeros.
pub(super) fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{check_xml, test_dir};

    /// Whether `t` is 1, 2 or 5 × 10^k (or zero).
    fn is_nice(t: f64) -> bool {
        if t == 0.0 {
            return true;
        }
        let e = exponent_floor(t.abs());
        let m = t.abs() / power_of_ten(e);
        [1.0, 2.0, 5.0, 10.0].iter().any(|n| (m - n).abs() < 1e-9)
    }

    #[test]
    fn linear_ticks_are_nice_and_cover_the_range() {
        let ranges = [
            (0.0, 1.0),
            (0.0, 0.3),
            (-3.7, 12.2),
            (1e-6, 7.3e-6),
            (1234.0, 1290.0),
            (-5e8, -1e8),
            (0.0, 16.0),
            (0.999, 1.001),
        ];
        for (lo, hi) in ranges {
            let ticks = linear_ticks(lo, hi, 5);
            assert!(
                ticks[0] <= lo && *ticks.last().unwrap() >= hi,
                "{lo}..{hi}: {ticks:?}"
            );
            assert!((4..=12).contains(&ticks.len()), "{lo}..{hi}: {ticks:?}");
            let step = ticks[1] - ticks[0];
            assert!(is_nice(step), "{lo}..{hi}: step {step}");
            for w in ticks.windows(2) {
                assert!((w[1] - w[0] - step).abs() <= 1e-9 * step, "{ticks:?}");
            }
            // Each tick is a multiple of the step (a nice value itself when it is one step).
            for &t in &ticks {
                let k = t / step;
                assert!((k - k.round()).abs() < 1e-6, "{t} in {ticks:?}");
            }
        }
        assert_eq!(
            linear_ticks(0.0, 0.3, 5),
            [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
        );
        assert_eq!(linear_ticks(0.0, 1.0, 5), [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(linear_ticks(-3.7, 12.2, 5), [-5.0, 0.0, 5.0, 10.0, 15.0]);
        assert_eq!(linear_ticks(2.0, 2.0, 5), [2.0]);
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        assert_eq!(log_ticks(0.003, 0.4), [1e-3, 1e-2, 1e-1, 1.0]);
        assert_eq!(log_ticks(1.0, 1000.0), [1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log_ticks(2.0, 8.0), [1.0, 10.0]);
        assert_eq!(log_ticks(10.0, 10.0), [10.0, 100.0]);
        let wide = log_ticks(1e-12, 1e7);
        assert_eq!(
            wide,
            [1e-15, 1e-10, 1e-5, 1.0, 1e5, 1e10],
            "every 5 decades"
        );
        assert!(wide.len() <= 10 && wide[0] <= 1e-12 && *wide.last().unwrap() >= 1e7);
        for t in wide {
            assert_eq!(
                t,
                power_of_ten(exponent_floor(t)),
                "{t:e} is a power of ten"
            );
        }
        assert!(log_ticks(0.0, 1.0).is_empty());
        assert!(log_ticks(-1.0, 1.0).is_empty());
        assert_eq!(decade_step(8), 1);
        assert_eq!(decade_step(9), 2);
        assert_eq!(decade_step(19), 5);
        assert_eq!(decade_step(100), 20);
    }

    /// Like the paper's fig. 4(b): numerical lines against dashed analytical curves.
    fn sliding_block_plot() -> LinePlot {
        let mut plot = LinePlot::new("Sliding block, slope 45°", "t (s)", "slide distance S (m)");
        for (i, c) in [0.0, 1.0, 10.0].into_iter().enumerate() {
            // S = ½ (g sin β − g cos β tan φ − cA/m) t², A = 2 m², m = 4000 kg.
            let (g, beta, phi) = (10.0, 45f64.to_radians(), 20f64.to_radians());
            let a = (g * beta.sin() - g * beta.cos() * phi.tan() - c * 1e3 * 2.0 / 4e3).max(0.0);
            let exact: Vec<[f64; 2]> = (0..=40)
                .map(|k| k as f64 * 0.025)
                .map(|t| [t, 0.5 * a * t * t])
                .collect();
            let numeric: Vec<[f64; 2]> = exact
                .iter()
                .step_by(4)
                .map(|&[t, s]| [t, s * 0.97])
                .collect();
            plot.series.push(
                Series::new(format!("N-PFEM, c = {c} kPa"), numeric, Style::Line)
                    .with_colour(PALETTE[i]),
            );
            plot.series.push(
                Series::new(format!("analytical, c = {c} kPa"), exact, Style::Dashed)
                    .with_colour(PALETTE[i]),
            );
        }
        plot
    }

    fn error_plot() -> LinePlot {
        let mut plot = LinePlot::new("Error against wall time", "wall time (s)", "relative error");
        plot.log_x = true;
        plot.log_y = true;
        let mesh: Vec<[f64; 2]> = [(0.8, 3e-2), (4.0, 9e-3), (25.0, 2.5e-3), (160.0, 7e-4)]
            .map(|(t, e)| [t, e])
            .to_vec();
        let dt = vec![
            [0.5, 5e-2],
            [2.0, f64::NAN],
            [9.0, 6e-3],
            [40.0, 1.1e-3],
            [300.0, -1.0],
        ];
        plot.series
            .push(Series::new("mesh refinement", mesh, Style::Line));
        plot.series
            .push(Series::new("Δt refinement", dt, Style::Markers));
        plot
    }

    #[test]
    fn svg_has_one_path_per_line_series_and_the_legend() {
        let svg = render_svg(&sliding_block_plot()).unwrap();
        check_xml(&svg);
        assert_eq!(svg.matches("<path ").count(), 6);
        assert_eq!(
            svg.matches("stroke-dasharray=\"7 4\"/>").count(),
            3 + 3,
            "3 paths, 3 legend lines"
        );
        for c in ["0", "1", "10"] {
            assert!(svg.contains(&format!(">N-PFEM, c = {c} kPa</text>")));
            assert!(svg.contains(&format!(">analytical, c = {c} kPa</text>")));
        }
        assert!(svg.contains(">Sliding block, slope 45°</text>"));
        assert!(svg.contains(">slide distance S (m)</text>"));
        assert!(svg.contains(">0.2</text>"), "x tick label");

        let svg = render_svg(&error_plot()).unwrap();
        check_xml(&svg);
        assert_eq!(svg.matches("<path ").count(), 1);
        assert_eq!(
            svg.matches("<circle ").count(),
            3 + 1,
            "3 drawable markers and the legend's"
        );
        assert!(svg.contains("10<tspan dy=\"-7\" font-size=\"9\">-3</tspan>"));
        assert!(svg.contains(">Δt refinement</text>"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn gaps_break_lines_and_output_is_deterministic() {
        let pts = vec![
            [0.0, 0.0],
            [1.0, 1.0],
            [2.0, f64::NAN],
            [3.0, 1.0],
            [4.0, 0.0],
        ];
        let plot = LinePlot::new("gap", "x", "y").with_series(Series::new("", pts, Style::Line));
        let svg = render_svg(&plot).unwrap();
        let d = svg.split("<path d=\"").nth(1).unwrap();
        let d = &d[..d.find('"').unwrap()];
        assert_eq!(d.matches('M').count(), 2, "{d}");
        assert_eq!(d.matches('L').count(), 2, "{d}");
        assert!(!svg.contains("fill-opacity"), "no legend without names");
        assert_eq!(svg, render_svg(&plot.clone()).unwrap());

        let dir = test_dir("svg");
        for (name, plot) in [
            ("fig4b.svg", sliding_block_plot()),
            ("error.svg", error_plot()),
        ] {
            write_svg(dir.join(name), &plot).unwrap();
            let bytes = std::fs::read(dir.join(name)).unwrap();
            assert_eq!(bytes, render_svg(&plot).unwrap().into_bytes());
        }
    }

    #[test]
    fn fixed_ranges_and_bad_ranges() {
        let mut plot = sliding_block_plot();
        plot.x_range = Some([0.0, 0.5]);
        plot.y_range = Some([0.0, 4.0]);
        let svg = render_svg(&plot).unwrap();
        assert!(svg.contains("clip-path=\"url(#plot-area)\""));
        assert!(svg.contains(">0.5</text>") && !svg.contains(">0.6</text>"));

        plot.y_range = Some([1.0, 1.0]);
        let err = render_svg(&plot).unwrap_err().to_string();
        assert!(
            err.starts_with("plot `Sliding block, slope 45°`: y axis"),
            "{err}"
        );
        let mut plot = error_plot();
        plot.x_range = Some([0.0, 10.0]);
        assert!(
            render_svg(&plot)
                .unwrap_err()
                .to_string()
                .contains("positive on a log axis")
        );

        // A fixed log range within one decade gets linear nice ticks.
        let mut plot = error_plot();
        plot.y_range = Some([2e-3, 8e-3]);
        let svg = render_svg(&plot).unwrap();
        assert!(
            svg.contains(">0.002</text>") && svg.contains(">0.008</text>"),
            "{svg}"
        );

        // Empty and single-valued data still give a plot.
        let empty = LinePlot::new("empty", "x", "y");
        check_xml(&render_svg(&empty).unwrap());
        let flat = empty.with_series(Series::new(
            "flat",
            vec![[0.0, 3.0], [1.0, 3.0]],
            Style::Line,
        ));
        check_xml(&render_svg(&flat).unwrap());
    }

    #[test]
    fn labels_and_numbers() {
        assert_eq!(num(1.005), "1");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(-3.0), "-3");
        let axis =
            |lo, hi| Axis::new([lo, hi].into_iter(), None, false, [0.0, 100.0], 5.0).unwrap();
        assert_eq!(axis(0.0, 0.3).labels()[..3], ["0", "0.05", "0.10"]);
        assert_eq!(axis(0.0, 3e-6).labels()[1..3], ["5e-7", "1.0e-6"]);
        assert_eq!(axis(0.0, 4e7).labels()[1], "1e7");
        assert_eq!(axis(-20.0, 20.0).labels(), ["-20", "-10", "0", "10", "20"]);
    }

    #[test]
    fn staircase_steps_down_then_across() {
        assert_eq!(staircase(0.5, &[]), [[0.0, 0.5]]);
        let failures = [[0.3, 0.1], [0.2, 0.25], [0.12, 0.4]];
        assert_eq!(
            staircase(0.5, &failures),
            [
                [0.0, 0.5],
                [0.0, 0.3],
                [0.1, 0.3],
                [0.1, 0.2],
                [0.25, 0.2],
                [0.25, 0.12],
                [0.4, 0.12],
            ]
        );
        // Each segment is vertical or horizontal, alternately.
        let pts = staircase(0.5, &failures);
        for (k, w) in pts.windows(2).enumerate() {
            let vertical = w[0][0] == w[1][0];
            let horizontal = w[0][1] == w[1][1];
            assert!(if k % 2 == 0 { vertical } else { horizontal }, "{k}");
        }
    }

    /// Like the paper's fig. 8: N-PFEM staircases against a limit-analysis reference.
    fn cohesion_retreat_plot() -> LinePlot {
        let mut plot = LinePlot::new("Uniform weathering", "CR/H", "c/(γH)");
        for (k, shift) in [0.0, 0.02].into_iter().enumerate() {
            let failures = [[0.3 - shift, 0.12], [0.21, 0.3 + shift], [0.15, 0.45]];
            plot.series.push(
                Series::new(
                    format!("N-PFEM, mesh {}", k + 1),
                    staircase(0.5, &failures),
                    Style::Line,
                )
                .with_colour(PALETTE[k]),
            );
        }
        let reference = staircase(0.5, &[[0.31, 0.1], [0.2, 0.28], [0.14, 0.47]]);
        plot.with_series(
            Series::new("limit analysis", reference, Style::DashedMarkers).with_colour("black"),
        )
    }

    #[test]
    fn step_plot_with_several_styles_and_a_legend() {
        let plot = cohesion_retreat_plot();
        let svg = render_svg(&plot).unwrap();
        check_xml(&svg);
        assert_eq!(svg.matches("<path ").count(), 3);
        assert_eq!(
            svg.matches("stroke-dasharray=\"7 4\"/>").count(),
            2,
            "the reference's path and its legend line"
        );
        assert_eq!(
            svg.matches("<circle ").count(),
            7 + 1,
            "7 corners and the legend's"
        );
        for name in ["N-PFEM, mesh 1", "N-PFEM, mesh 2", "limit analysis"] {
            assert!(svg.contains(&format!(">{name}</text>")), "{name}");
        }
        assert!(svg.contains(">c/(γH)</text>") && svg.contains(">CR/H</text>"));
        assert!(svg.contains("stroke=\"#1f77b4\"") && svg.contains("stroke=\"black\""));
        // Solid lines with markers: one path and its circles.
        let plot = LinePlot::new("lm", "x", "y").with_series(Series::new(
            "a",
            vec![[0.0, 0.0], [1.0, 1.0]],
            Style::LineMarkers,
        ));
        let svg = render_svg(&plot).unwrap();
        assert_eq!(svg.matches("<path ").count(), 1);
        assert_eq!(svg.matches("<circle ").count(), 2 + 1);
        assert!(!svg.contains("stroke-dasharray"));
    }

    /// The `<rect>` of the frame: x, y, width, height.
    fn frame(svg: &str) -> [f64; 4] {
        let r = svg
            .split("<rect ")
            .find(|r| r.contains("fill=\"none\" stroke=\"black\""))
            .unwrap();
        ["x", "y", "width", "height"].map(|a| {
            let v = r.split(&format!("{a}=\"")).nth(1).unwrap();
            v[..v.find('"').unwrap()].parse().unwrap()
        })
    }

    /// Like the paper's fig. 9: cliff outlines in metres, one per mesh and a reference.
    fn profiles_plot() -> LinePlot {
        let cliff = |retreat: f64| {
            vec![
                [0.0, 0.0],
                [40.0, 0.0],
                [40.0, 10.0],
                [15.0 + retreat, 10.0],
                [10.0 + retreat, 5.0],
                [10.0, 0.0],
            ]
        };
        LinePlot::new("Profiles", "x (m)", "y (m)")
            .with_series(Series::new("mesh 1", cliff(2.0), Style::Line).closed())
            .with_series(Series::new("mesh 2", cliff(2.5), Style::Line).closed())
            .with_series(
                Series::new("limit analysis", cliff(2.2), Style::Dashed)
                    .with_colour("black")
                    .closed(),
            )
            .with_equal_aspect()
    }

    #[test]
    fn equal_aspect_scales_are_equal() {
        let plot = profiles_plot();
        assert_eq!(
            plot.series[0].points.len(),
            7,
            "closed: first point repeated"
        );
        assert_eq!(plot.series[0].points[0], plot.series[0].points[6]);
        assert_eq!(
            plot.series[0].clone().closed(),
            plot.series[0],
            "closing twice"
        );
        let svg = render_svg(&plot).unwrap();
        check_xml(&svg);
        assert_eq!(svg.matches("<path ").count(), 3);
        assert!(svg.contains(">limit analysis</text>"));
        // 0…40 m across 612 px, 0…10 m up: 153 px high, so the bound of 180 px widens y.
        let [_, _, w, h] = frame(&svg);
        assert_eq!((w, h), (612.0, 180.0));
        let (x, y, h) = equal_axes(
            plot.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p[0])),
            plot.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p[1])),
            [None, None],
            [AREA[0], AREA[2]],
            AREA[1],
            EQUAL_HEIGHT,
        )
        .unwrap();
        assert_eq!(h, 180.0);
        let sx = x.px(1.0) - x.px(0.0);
        let sy = y.px(0.0) - y.px(1.0);
        assert!((sx - sy).abs() < 1e-9 * sx, "{sx} vs {sy}");
        assert_eq!(x.step, y.step, "the same tick step");
        assert!(y.lo < 0.0 && y.hi > 10.0, "y widened about its centre");

        // A taller outline sets the height from the data, and the canvas follows.
        let square = vec![[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]];
        let plot = LinePlot::new("square", "x (m)", "y (m)")
            .with_series(Series::new("", square, Style::Line).closed())
            .with_equal_aspect();
        let svg = render_svg(&plot).unwrap();
        let [_, top, w, h] = frame(&svg);
        assert_eq!((w, h), (612.0, 612.0));
        assert!(svg.contains(&format!("height=\"{}\"", top + h + (HEIGHT - AREA[3]))));

        // Both ranges fixed: the short one is widened; log axes are refused.
        let mut plot = profiles_plot();
        plot.x_range = Some([0.0, 10.0]);
        plot.y_range = Some([0.0, 40.0]);
        let svg = render_svg(&plot).unwrap();
        let [_, _, w, h] = frame(&svg);
        assert_eq!((w, h), (612.0, EQUAL_HEIGHT[1]));
        // 40 m up in 720 px: 34 m across, about x = 5 m, so −12 … 22 m.
        assert!(
            svg.contains(">-10</text>") && svg.contains(">20</text>"),
            "{svg}"
        );
        plot.log_y = true;
        let err = render_svg(&plot).unwrap_err().to_string();
        assert!(err.contains("equal aspect needs linear axes"), "{err}");

        let dir = test_dir("svg-figures");
        write_svg(dir.join("fig8.svg"), &cohesion_retreat_plot()).unwrap();
        write_svg(dir.join("fig9.svg"), &profiles_plot()).unwrap();
    }
}
