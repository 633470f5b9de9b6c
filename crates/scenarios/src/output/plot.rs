//! Line plots: curves of (x, y) points on linear or log10 axes.
//!
//! A [`LinePlot`] holds a title, axis labels and [`Series`] drawn as solid lines, dashed
//! lines, markers or lines with markers, each in its own colour or in [`PALETTE`]'s at its
//! index. Drawn (see [`super::figure`]) on a 720 × 480 px canvas, it has a framed plot area
//! with grid lines at plotters' ticks (powers of ten labelled `10ⁿ` on a log axis, with
//! unlabelled ticks between them), and a legend of the named series in the corner of the plot
//! area that hides the fewest drawn points.
//!
//! Points with a non-finite coordinate (or a non-positive one on a log axis) are skipped and
//! break the line there. Without an explicit range an axis spans its data, widened to a round
//! step (whole decades on a log axis); with one, lines are cut at its edge and markers outside
//! it are left out.
//!
//! Two helpers serve particular figures:
//!
//! - [`staircase`] turns a sequence of failures (cohesion at failure, crest retreat after it)
//!   into the step line of a "normalised cohesion against crest retreat" plot (the paper's
//!   fig. 8); draw it as an ordinary [`Series`].
//! - [`LinePlot::with_equal_aspect`] gives both axes the same scale (1 m across is as long as
//!   1 m up, as for the cliff profiles of fig. 9); the canvas height then follows the data.
//!   [`Series::closed`] closes an outline into a polygon.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::{
    Circle, Color, DashedLineSeries, DrawingArea, DrawingBackend, IntoLogRange, LineSeries,
    PathElement, RGBColor, Rectangle, Text, TextStyle, WHITE,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::Result;
use super::figure::{self, BELOW, FONT, Figure, LEFT, TEXT, TOP, WIDTH, fail, plot_error, rgb};

/// Colours given to series without their own, by series index (the "tab10" palette).
pub const PALETTE: [[u8; 3]; 10] = [
    [0x1f, 0x77, 0xb4],
    [0xff, 0x7f, 0x0e],
    [0x2c, 0xa0, 0x2c],
    [0xd6, 0x27, 0x28],
    [0x94, 0x67, 0xbd],
    [0x8c, 0x56, 0x4b],
    [0xe3, 0x77, 0xc2],
    [0x7f, 0x7f, 0x7f],
    [0xbc, 0xbd, 0x22],
    [0x17, 0xbe, 0xcf],
];

/// Black, the colour of the references (limit analysis) drawn against the runs.
pub const BLACK: [u8; 3] = [0, 0, 0];

/// Canvas height (px) of a plot without equal aspect.
const HEIGHT: u32 = 480;
/// The room right of the plot area (px).
const RIGHT: u32 = 24;
/// Width of the plot area (px).
const PLOT_WIDTH: u32 = WIDTH - LEFT - RIGHT;
/// Bounds of the plot-area height of an equal-aspect plot (px).
const EQUAL_HEIGHT: [u32; 2] = [180, 720];
/// Line width (px).
const LINE: u32 = 2;
/// Marker radius (px).
const MARKER: i32 = 3;
/// Dash and gap lengths of a dashed line (px).
const DASH: [i32; 2] = [7, 4];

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

    /// Whether the line is dashed.
    fn is_dashed(self) -> bool {
        matches!(self, Self::Dashed | Self::DashedMarkers)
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
    /// RGB colour; `None` takes [`PALETTE`] at the series index.
    pub colour: Option<[u8; 3]>,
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
    pub fn with_colour(mut self, colour: [u8; 3]) -> Self {
        self.colour = Some(colour);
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
    /// its centre (a fixed range is the least that is shown). Log axes are refused when the
    /// plot is drawn.
    pub fn with_equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// The axes' ranges (x then y) and the plot area's height (px).
    fn frame(&self) -> std::result::Result<([[f64; 2]; 2], u32), String> {
        let xs = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p[0]))
        };
        let ys = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p[1]))
        };
        if self.equal_aspect {
            if self.log_x || self.log_y {
                return Err("equal aspect needs linear axes".to_owned());
            }
            let fixed = [self.x_range, self.y_range];
            return figure::equal_ranges(xs(), ys(), fixed, PLOT_WIDTH, EQUAL_HEIGHT);
        }
        let x = figure::axis_range(xs(), self.x_range, self.log_x)
            .map_err(|r| format!("x axis: {r}"))?;
        let y = figure::axis_range(ys(), self.y_range, self.log_y)
            .map_err(|r| format!("y axis: {r}"))?;
        Ok(([x, y], HEIGHT - TOP - BELOW))
    }

    /// Draws the plot area with the axes `x` and `y` (the ranges of `frame`, linear or log)
    /// and the legend.
    fn draw_on<DB, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (ranges, rows): ([[f64; 2]; 2], u32),
        x: X,
        y: Y,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let area = figure::below_title(root, &self.title)?;
        let mut chart = figure::chart(&area, RIGHT, x, y)?;
        let log = [self.log_x, self.log_y];
        figure::mesh(&mut chart, [&self.x_label, &self.y_label], log, true, rows)?;
        // Pixels that the series cover, sampled, for the legend's corner.
        let mut drawn: Vec<(i32, i32)> = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = rgb(s.colour.unwrap_or(PALETTE[i % PALETTE.len()]));
            if s.style.has_line() {
                let style = colour.stroke_width(LINE);
                for run in stretches(&s.points, ranges, log) {
                    let px: Vec<_> = run.iter().map(|p| chart.backend_coord(p)).collect();
                    for w in px.windows(2) {
                        drawn.extend((1..8).map(|k| {
                            let f = |a: i32, b: i32| a + (b - a) * k / 8;
                            (f(w[0].0, w[1].0), f(w[0].1, w[1].1))
                        }));
                    }
                    drawn.extend(px);
                    if s.style.is_dashed() {
                        let line = DashedLineSeries::new(run, DASH[0], DASH[1], style);
                        chart.draw_series(line).map_err(fail)?;
                    } else {
                        chart
                            .draw_series(LineSeries::new(run, style))
                            .map_err(fail)?;
                    }
                }
            }
            if s.style.has_markers() {
                let inside = inside(&s.points, ranges, log);
                drawn.extend(inside.iter().map(|p| chart.backend_coord(p)));
                let style = colour.stroke_width(1);
                let circles = inside.into_iter().map(|p| Circle::new(p, MARKER, style));
                chart.draw_series(circles).map_err(fail)?;
            }
        }
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        legend(
            root,
            &self.series,
            &drawn,
            [xs.start, ys.start, xs.end, ys.end],
        )
    }
}

impl Figure for LinePlot {
    fn title(&self) -> &str {
        &self.title
    }

    fn size(&self) -> Result<(u32, u32)> {
        let (_, rows) = self.frame().map_err(plot_error(&self.title))?;
        Ok((WIDTH, TOP + rows + BELOW))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let frame = self.frame().map_err(plot_error(&self.title))?;
        let [[x0, x1], [y0, y1]] = frame.0;
        // plotters starts a log axis's ticks at 10 to the ceiling of log10 of its low end,
        // which rounding can push a decade up (log10(1e-4) > -4): start a hair lower.
        let below = |lo: f64| lo * (1.0 - 1e-9);
        let (lx, ly) = ((below(x0)..x1).log_scale(), (below(y0)..y1).log_scale());
        match (self.log_x, self.log_y) {
            (false, false) => self.draw_on(root, frame, x0..x1, y0..y1),
            (true, false) => self.draw_on(root, frame, lx, y0..y1),
            (false, true) => self.draw_on(root, frame, x0..x1, ly),
            (true, true) => self.draw_on(root, frame, lx, ly),
        }
        .map_err(plot_error(&self.title))
    }
}

/// The legend of the named `series` in the corner of the plot `area` (left, top, right,
/// bottom, px) that covers the fewest `drawn` pixels (ties: top right, top left, bottom
/// right, bottom left).
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    drawn: &[(i32, i32)],
    [left, top, right, bottom]: [i32; 4],
) -> std::result::Result<(), String> {
    let entries: Vec<(usize, &Series)> = (series.iter().enumerate())
        .filter(|(_, s)| !s.name.is_empty())
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    let font = TextStyle::from((FONT, TEXT[2])).pos(Pos::new(HPos::Left, VPos::Center));
    let mut text = 0;
    for (_, s) in &entries {
        text = text.max(root.estimate_text_size(&s.name, &font).map_err(fail)?.0 as i32);
    }
    let (w, h) = (52 + text, 10 + 18 * entries.len() as i32);
    let covered = |(cx, cy): (i32, i32)| {
        let inside = |&&(a, b): &&(i32, i32)| a >= cx && a <= cx + w && b >= cy && b <= cy + h;
        drawn.iter().filter(inside).count()
    };
    let (xl, xr, yt, yb) = (left + 8, right - 8 - w, top + 8, bottom - 8 - h);
    let mut corner = (xr, yt);
    for c in [(xl, yt), (xr, yb), (xl, yb)] {
        if covered(c) < covered(corner) {
            corner = c;
        }
    }
    let (bx, by) = corner;
    let frame = [(bx, by), (bx + w, by + h)];
    root.draw(&Rectangle::new(frame, WHITE.mix(0.9).filled()))
        .map_err(fail)?;
    let grey = RGBColor(0xb0, 0xb0, 0xb0);
    root.draw(&Rectangle::new(frame, grey.stroke_width(1)))
        .map_err(fail)?;
    for (row, &(i, s)) in entries.iter().enumerate() {
        let colour = rgb(s.colour.unwrap_or(PALETTE[i % PALETTE.len()]));
        let (yc, x0, x1) = (by + 14 + 18 * row as i32, bx + 8, bx + 36);
        let line = [(x0, yc), (x1, yc)];
        if s.style.is_dashed() {
            let dashed = DashedPathElement::new(line, DASH[0], DASH[1], colour.stroke_width(LINE));
            root.draw(&dashed).map_err(fail)?;
        } else if s.style.has_line() {
            root.draw(&PathElement::new(line, colour.stroke_width(LINE)))
                .map_err(fail)?;
        }
        if s.style.has_markers() {
            let circle = Circle::new(((x0 + x1) / 2, yc), MARKER, colour.stroke_width(1));
            root.draw(&circle).map_err(fail)?;
        }
        root.draw(&Text::new(s.name.as_str(), (x1 + 8, yc), font.clone()))
            .map_err(fail)?;
    }
    Ok(())
}

/// A point on the axes' scale: log10 of the coordinate on a log axis; `None` for one that
/// cannot be drawn (non-finite, or ≤ 0 on a log axis).
fn to_scale(p: [f64; 2], log: [bool; 2]) -> Option<[f64; 2]> {
    let f = |v: f64, log: bool| match (v.is_finite(), log) {
        (true, false) => Some(v),
        (true, true) if v > 0.0 => Some(v.log10()),
        _ => None,
    };
    Some([f(p[0], log[0])?, f(p[1], log[1])?])
}

/// A point on the axes' scale back in data coordinates.
fn from_scale(q: [f64; 2], log: [bool; 2]) -> (f64, f64) {
    let f = |v: f64, log: bool| if log { 10f64.powf(v) } else { v };
    (f(q[0], log[0]), f(q[1], log[1]))
}

/// The drawable points of `points` inside `ranges` (x then y).
fn inside(points: &[[f64; 2]], ranges: [[f64; 2]; 2], log: [bool; 2]) -> Vec<(f64, f64)> {
    let bounds = scale_bounds(ranges, log);
    let within = |q: &[f64; 2]| (0..2).all(|k| q[k] >= bounds[k][0] && q[k] <= bounds[k][1]);
    (points.iter())
        .filter_map(|&p| to_scale(p, log).filter(within).map(|q| from_scale(q, log)))
        .collect()
}

/// `ranges` on the axes' scale.
fn scale_bounds(ranges: [[f64; 2]; 2], log: [bool; 2]) -> [[f64; 2]; 2] {
    [0, 1].map(|k| ranges[k].map(|v| if log[k] { v.log10() } else { v }))
}

/// The polylines that draw `points` within `ranges`: a point that cannot be drawn ends one,
/// and a segment that crosses the ranges' edge is cut there (on the axes' scale, where the
/// segments are straight).
fn stretches(points: &[[f64; 2]], ranges: [[f64; 2]; 2], log: [bool; 2]) -> Vec<Vec<(f64, f64)>> {
    let bounds = scale_bounds(ranges, log);
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    // Whether the last polyline ends at the previous point.
    let mut open = false;
    let scaled: Vec<Option<[f64; 2]>> = points.iter().map(|&p| to_scale(p, log)).collect();
    for pair in scaled.windows(2) {
        let [Some(a), Some(b)] = [pair[0], pair[1]] else {
            open = false;
            continue;
        };
        let Some((c, d)) = clip(a, b, bounds) else {
            open = false;
            continue;
        };
        match out.last_mut() {
            Some(run) if open && c == a => run.push(from_scale(d, log)),
            _ => out.push(vec![from_scale(c, log), from_scale(d, log)]),
        }
        open = d == b;
    }
    out
}

/// The part of segment `a`–`b` inside `bounds` (Liang-Barsky), if any.
fn clip(a: [f64; 2], b: [f64; 2], bounds: [[f64; 2]; 2]) -> Option<([f64; 2], [f64; 2])> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        let d = b[k] - a[k];
        for (p, q) in [(-d, a[k] - bounds[k][0]), (d, bounds[k][1] - a[k])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
    }
    let at = |t: f64| match t {
        0.0 => a,
        1.0 => b,
        t => [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])],
    };
    (t0 <= t1).then(|| (at(t0), at(t1)))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{
        check_xml, decode_png, has_text, render_png, render_svg, test_dir, write_figure,
    };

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
        let mesh = vec![[0.8, 3e-2], [4.0, 9e-3], [25.0, 2.5e-3], [160.0, 7e-4]];
        let dt = vec![
            [0.5, 5e-2],
            [2.0, f64::NAN],
            [9.0, 6e-3],
            [40.0, 1.1e-3],
            [300.0, -1.0],
        ];
        plot.with_series(Series::new("mesh refinement", mesh, Style::Line))
            .with_series(Series::new("Δt refinement", dt, Style::Markers))
    }

    /// `#rrggbb` as plotters writes it.
    fn hex([r, g, b]: [u8; 3]) -> String {
        format!("#{r:02X}{g:02X}{b:02X}")
    }

    /// The SVG elements `<tag …>` whose stroke is `colour`.
    fn stroked(svg: &str, tag: &str, colour: [u8; 3]) -> usize {
        let stroke = format!("stroke=\"{}\"", hex(colour));
        (svg.split(&format!("<{tag} ")).skip(1))
            .filter(|el| el[..el.find('>').unwrap()].contains(&stroke))
            .count()
    }

    /// The points of each `<polyline>` whose stroke is `colour`.
    fn polylines(svg: &str, colour: [u8; 3]) -> Vec<Vec<[f64; 2]>> {
        let stroke = format!("stroke=\"{}\"", hex(colour));
        (svg.split("<polyline ").skip(1))
            .map(|el| &el[..el.find('>').unwrap()])
            .filter(|el| el.contains(&stroke))
            .map(|el| {
                let pts = el.split("points=\"").nth(1).unwrap();
                (pts[..pts.find('"').unwrap()].split_whitespace())
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        [x.parse().unwrap(), y.parse().unwrap()]
                    })
                    .collect()
            })
            .collect()
    }

    /// The canvas size that the `<svg>` element declares.
    fn svg_size(svg: &str) -> [u32; 2] {
        ["width", "height"].map(|a| {
            let v = svg.split(&format!(" {a}=\"")).nth(1).unwrap();
            v[..v.find('"').unwrap()].parse().unwrap()
        })
    }

    #[test]
    fn svg_has_each_series_its_legend_and_labels() {
        let svg = render_svg(&sliding_block_plot()).unwrap();
        check_xml(&svg);
        assert_eq!(svg_size(&svg), [720, 480]);
        for (i, c) in ["0", "1", "10"].into_iter().enumerate() {
            assert!(has_text(&svg, &format!("N-PFEM, c = {c} kPa")));
            assert!(has_text(&svg, &format!("analytical, c = {c} kPa")));
            // The solid series (11 points) and, dash by dash, the dashed one and both legend
            // lines.
            let lines = polylines(&svg, PALETTE[i]);
            assert_eq!(
                lines.iter().filter(|l| l.len() == 11).count(),
                1,
                "colour {i}"
            );
            assert!(
                lines.iter().filter(|l| l.len() == 2).count() > 20,
                "colour {i}"
            );
        }
        assert!(has_text(&svg, "Sliding block, slope 45°"));
        assert!(has_text(&svg, "slide distance S (m)") && has_text(&svg, "t (s)"));
        assert_eq!(
            svg,
            render_svg(&sliding_block_plot()).unwrap(),
            "deterministic"
        );

        let svg = render_svg(&error_plot()).unwrap();
        check_xml(&svg);
        assert_eq!(
            polylines(&svg, PALETTE[0]).len(),
            2,
            "the line and its legend's"
        );
        assert_eq!(
            stroked(&svg, "circle", PALETTE[1]),
            3 + 1,
            "3 drawable markers and the legend's"
        );
        assert!(has_text(&svg, "10⁻³") && has_text(&svg, "10²"), "{svg}");
        assert!(has_text(&svg, "Δt refinement"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn gaps_break_lines_and_ranges_cut_them() {
        let pts = vec![
            [0.0, 0.0],
            [1.0, 1.0],
            [2.0, f64::NAN],
            [3.0, 1.0],
            [4.0, 0.0],
        ];
        let plot = LinePlot::new("gap", "x", "y").with_series(Series::new("", pts, Style::Line));
        let svg = render_svg(&plot).unwrap();
        let lines = polylines(&svg, PALETTE[0]);
        assert_eq!(
            lines.iter().map(Vec::len).collect::<Vec<_>>(),
            [2, 2],
            "{svg}"
        );
        assert!(!svg.contains("fill-opacity"), "no legend without names");

        // A fixed range: the lines stay inside the plot area (84…696 px across).
        let mut plot = sliding_block_plot();
        plot.x_range = Some([0.0, 0.5]);
        plot.y_range = Some([0.0, 0.4]);
        let svg = render_svg(&plot).unwrap();
        let lines = polylines(&svg, PALETTE[0]);
        assert!(!lines.is_empty());
        for p in lines.iter().flatten() {
            assert!(
                p[0] >= 84.0 && p[0] <= 696.0 && p[1] >= 44.0 && p[1] <= 416.0,
                "{p:?}"
            );
        }
        assert_eq!(
            stretches(
                &[[-1.0, 0.5], [2.0, 0.5], [2.0, 3.0]],
                [[0.0, 1.0], [0.0, 1.0]],
                [false; 2]
            ),
            [vec![(0.0, 0.5), (1.0, 0.5)]]
        );
        assert_eq!(
            stretches(
                &[[0.5, 0.5], [0.6, 0.5], [0.7, 0.9]],
                [[0.0, 1.0], [0.0, 1.0]],
                [false; 2]
            ),
            [vec![(0.5, 0.5), (0.6, 0.5), (0.7, 0.9)]]
        );
        assert_eq!(
            stretches(
                &[[1.0, 1.0], [100.0, 1.0]],
                [[10.0, 100.0], [0.1, 10.0]],
                [true; 2]
            ),
            [vec![(10.0, 1.0), (100.0, 1.0)]]
        );
    }

    #[test]
    fn bad_ranges_are_errors_naming_the_plot_and_axis() {
        let mut plot = sliding_block_plot();
        plot.y_range = Some([1.0, 1.0]);
        let err = render_svg(&plot).unwrap_err().to_string();
        assert!(
            err.starts_with("plot `Sliding block, slope 45°`: y axis"),
            "{err}"
        );
        let mut plot = error_plot();
        plot.x_range = Some([0.0, 10.0]);
        let err = render_svg(&plot).unwrap_err().to_string();
        assert!(err.contains("positive on a log axis"), "{err}");
        let mut plot = profiles_plot();
        plot.log_y = true;
        let err = render_png(&plot).unwrap_err().to_string();
        assert!(err.contains("equal aspect needs linear axes"), "{err}");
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
                    Style::LineMarkers,
                )
                .with_colour(PALETTE[k]),
            );
        }
        let reference = staircase(0.5, &[[0.31, 0.1], [0.2, 0.28], [0.14, 0.47]]);
        plot.with_series(
            Series::new("limit analysis", reference, Style::DashedMarkers).with_colour(BLACK),
        )
    }

    #[test]
    fn step_plot_with_markers_and_a_black_reference() {
        let svg = render_svg(&cohesion_retreat_plot()).unwrap();
        check_xml(&svg);
        for k in 0..2 {
            assert_eq!(polylines(&svg, PALETTE[k]).len(), 2, "line and legend");
            assert_eq!(
                stroked(&svg, "circle", PALETTE[k]),
                7 + 1,
                "7 corners, legend"
            );
        }
        assert_eq!(
            stroked(&svg, "circle", BLACK),
            7 + 1,
            "the reference's corners"
        );
        for name in ["N-PFEM, mesh 1", "N-PFEM, mesh 2", "limit analysis"] {
            assert!(has_text(&svg, name), "{name}");
        }
        assert!(has_text(&svg, "c/(γH)") && has_text(&svg, "CR/H"));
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
                    .with_colour(BLACK)
                    .closed(),
            )
            .with_equal_aspect()
    }

    #[test]
    fn equal_aspect_sets_the_canvas_height() {
        let plot = profiles_plot();
        assert_eq!(
            plot.series[0].points.len(),
            7,
            "closed: first point repeated"
        );
        assert_eq!(
            plot.series[0].clone().closed(),
            plot.series[0],
            "closing twice"
        );
        let svg = render_svg(&plot).unwrap();
        check_xml(&svg);
        // 0…40 m across 612 px would be 153 px up: the bound of 180 px, and the title and
        // the x labels around it.
        assert_eq!(svg_size(&svg), [720, 44 + 180 + 64]);
        let outline = &polylines(&svg, PALETTE[0])[0];
        let (xs, ys) = (outline.iter().map(|p| p[0]), outline.iter().map(|p| p[1]));
        let span = |v: &mut dyn Iterator<Item = f64>| {
            let (a, b) = v.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            b - a
        };
        // 40 m across and 10 m up: the same pixels per metre, to the pixel.
        let (w, h) = (span(&mut xs.clone()), span(&mut ys.clone()));
        assert!((w / 40.0 - h / 10.0).abs() <= 0.2, "{w} px by {h} px");

        let square = vec![[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]];
        let plot = LinePlot::new("square", "x (m)", "y (m)")
            .with_series(Series::new("", square, Style::Line).closed())
            .with_equal_aspect();
        assert_eq!(svg_size(&render_svg(&plot).unwrap()), [720, 44 + 612 + 64]);
    }

    #[test]
    fn png_is_drawn_with_its_text_and_written_beside_the_svg() {
        let plot = cohesion_retreat_plot();
        let (w, h, rgb) = decode_png(&render_png(&plot).unwrap());
        assert_eq!((w, h), (720, 480));
        let count = |c: [u8; 3], rows: std::ops::Range<usize>| {
            (rgb.chunks(3).enumerate())
                .filter(|(k, p)| rows.contains(&(k / 720)) && *p == c)
                .count()
        };
        assert!(count(PALETTE[0], 44..416) > 200, "the first mesh's line");
        assert!(count(PALETTE[1], 44..416) > 200, "the second mesh's line");
        // The title's glyphs: dark pixels in the band above the plot area.
        let dark = (rgb.chunks(3).take(720 * 44))
            .filter(|p| p.iter().all(|&v| v < 96))
            .count();
        assert!(dark > 100, "{dark} dark pixels in the title band");

        let dir = test_dir("plot-files");
        write_figure(dir.join("fig8.svg"), &plot, false).unwrap();
        assert!(dir.join("fig8.svg").exists() && !dir.join("fig8.png").exists());
        write_figure(dir.join("fig9.svg"), &profiles_plot(), true).unwrap();
        let svg = std::fs::read_to_string(dir.join("fig9.svg")).unwrap();
        assert_eq!(svg, render_svg(&profiles_plot()).unwrap());
        let (w, h, _) = decode_png(&std::fs::read(dir.join("fig9.png")).unwrap());
        assert_eq!([w, h], svg_size(&svg));
    }
}
