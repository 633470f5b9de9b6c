//! Scalar fields on triangulated particles as SVG (the paper's fig. 7).
//!
//! A [`FieldPlot`] borrows the particles' positions, the mesh's triangles and one value per
//! particle. [`render_field_svg`] fills each triangle with the colour of the mean of its three
//! vertex values on the perceptual, sequential [`viridis`] map, draws both axes to the same
//! scale (metres across as long as metres up), adds a colour bar with the colour range's ends,
//! a few ticks between them and the field's name, and can mark a subset of the particles
//! (e.g. the failed mass) with small black dots.
//!
//! The file stays compact: colours are quantised to 256 levels and the triangles of a level
//! form one `<path>`, filled and stroked with that colour (a thin stroke of the same colour
//! hides the hairline seams that anti-aliasing leaves between triangles); coordinates are
//! rounded to 0.01 px. A 30 000-triangle mesh gives about 1.3 MB. The same plot gives the
//! same bytes.

use std::fmt::Write as _;
use std::path::Path;

use super::svg::{Layout, equal_axes, line, linear_ticks, num, text};
use super::{OutputError, Result, write_atomic, xml_escape};

/// Canvas width (px).
const WIDTH: f64 = 720.0;
/// Plot area: left, top, right (px); the bottom follows from the data's aspect.
const AREA: [f64; 3] = [84.0, 44.0, 580.0];
/// Room below the plot area, for the tick labels and the x label (px).
const BELOW: f64 = 64.0;
/// Bounds of the plot-area height (px).
const HEIGHTS: [f64; 2] = [160.0, 640.0];
/// The colour bar's left edge and width (px).
const BAR: [f64; 2] = [600.0, 16.0];
/// Colour levels the values are quantised to.
const LEVELS: usize = 256;
/// Radius of the dots that mark points (px).
const DOT: f64 = 1.3;

/// The viridis colour map (matplotlib's), sampled at 17 evenly spaced points from 0 to 1.
const VIRIDIS: [[u8; 3]; 17] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x18, 0x6a],
    [0x47, 0x2d, 0x7b],
    [0x42, 0x40, 0x86],
    [0x3b, 0x52, 0x8b],
    [0x33, 0x63, 0x8d],
    [0x2c, 0x72, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x1f, 0xa0, 0x88],
    [0x28, 0xae, 0x80],
    [0x3f, 0xbc, 0x73],
    [0x5e, 0xc9, 0x62],
    [0x84, 0xd4, 0x4b],
    [0xad, 0xdc, 0x30],
    [0xd8, 0xe2, 0x19],
    [0xfd, 0xe7, 0x25],
];

/// The viridis colour at `t` ∈ [0, 1] (dark purple at 0, yellow at 1) as RGB bytes: linear
/// interpolation between 17 samples of matplotlib's map. `t` is clamped to [0, 1]; NaN gives
/// the colour at 0.
pub fn viridis(t: f64) -> [u8; 3] {
    let last = (VIRIDIS.len() - 1) as f64;
    let s = if t.is_nan() {
        0.0
    } else {
        t.clamp(0.0, 1.0) * last
    };
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| {
        (f64::from(a[k]) + f * (f64::from(b[k]) - f64::from(a[k]))).round() as u8
    })
}

/// A scalar field on the particles: triangles filled by value, with a colour bar.
///
/// Build it with [`FieldPlot::new`] and the `with_*` methods, then draw it with
/// [`render_field_svg`] or [`write_field_svg`].
#[derive(Debug, Clone, PartialEq)]
pub struct FieldPlot<'a> {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label, with its unit (default `"x (m)"`).
    pub x_label: String,
    /// Vertical axis label, with its unit (default `"y (m)"`).
    pub y_label: String,
    /// The colour bar's label: the field's name and unit (e.g. `"plastic shear strain
    /// increment"`).
    pub value_label: String,
    /// The particles' positions (m).
    pub points: &'a [[f64; 2]],
    /// The triangles, as indices into `points`.
    pub triangles: &'a [[usize; 3]],
    /// One value per point; a triangle is filled with the colour of its vertices' mean.
    pub values: &'a [f64],
    /// Fixed colour range `[min, max]` (values outside take the end colours); `None` spans
    /// the values' minimum to maximum.
    pub colour_range: Option<[f64; 2]>,
    /// Points drawn as small black dots over the triangles (e.g. the failed mass).
    pub marked: &'a [usize],
    /// Fixed horizontal extent `[min, max]` (m); `None` fits the points. Widened if needed
    /// to keep the scales equal.
    pub x_range: Option<[f64; 2]>,
    /// Fixed vertical extent `[min, max]` (m); `None` fits the points. Widened if needed
    /// to keep the scales equal.
    pub y_range: Option<[f64; 2]>,
}

impl<'a> FieldPlot<'a> {
    /// A plot of `values` (one per point) on the triangles, with axes labelled `x (m)` and
    /// `y (m)`, an automatic colour range, no colour-bar label and no marked points.
    pub fn new(
        title: impl Into<String>,
        points: &'a [[f64; 2]],
        triangles: &'a [[usize; 3]],
        values: &'a [f64],
    ) -> Self {
        Self {
            title: title.into(),
            x_label: "x (m)".to_owned(),
            y_label: "y (m)".to_owned(),
            value_label: String::new(),
            points,
            triangles,
            values,
            colour_range: None,
            marked: &[],
            x_range: None,
            y_range: None,
        }
    }

    /// Sets the axis labels (builder style).
    pub fn with_labels(mut self, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Sets the colour bar's label (builder style).
    pub fn with_value_label(mut self, label: impl Into<String>) -> Self {
        self.value_label = label.into();
        self
    }

    /// Fixes the colour range to `[min, max]` (builder style), e.g. to compare frames.
    pub fn with_colour_range(mut self, range: [f64; 2]) -> Self {
        self.colour_range = Some(range);
        self
    }

    /// Marks these points with small black dots (builder style).
    pub fn with_marked(mut self, marked: &'a [usize]) -> Self {
        self.marked = marked;
        self
    }
}

/// Renders `plot` and writes it to `path` (through a temporary file and a rename).
pub fn write_field_svg(path: impl AsRef<Path>, plot: &FieldPlot<'_>) -> Result<()> {
    let text = render_field_svg(plot)?;
    write_atomic(path.as_ref(), text.as_bytes())
}

/// Renders `plot` as an SVG document.
///
/// Errors, naming the plot, if the values are not one per point, a point or a value is not
/// finite, a triangle or a mark refers to a missing point, or a fixed range (colour or
/// extent) is not finite and increasing. A constant field (automatic range) is drawn in the
/// map's lowest colour, with the value at both ends of the colour bar.
pub fn render_field_svg(plot: &FieldPlot<'_>) -> Result<String> {
    let plot_error = |reason: String| OutputError::Plot {
        title: plot.title.clone(),
        reason,
    };
    let n = plot.points.len();
    if plot.values.len() != n {
        let field = if plot.value_label.is_empty() {
            "values"
        } else {
            &plot.value_label
        };
        return Err(OutputError::FieldLength {
            field: field.to_owned(),
            len: plot.values.len(),
            points: n,
        });
    }
    if let Some((i, p)) = plot
        .points
        .iter()
        .enumerate()
        .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
    {
        return Err(plot_error(format!(
            "point {i} at ({}, {}) is not finite",
            p[0], p[1]
        )));
    }
    if let Some((i, v)) = plot.values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(plot_error(format!("value {v} at point {i} is not finite")));
    }
    for (triangle, t) in plot.triangles.iter().enumerate() {
        if let Some(&vertex) = t.iter().find(|&&v| v >= n) {
            return Err(OutputError::TriangleVertex {
                triangle,
                vertex,
                points: n,
            });
        }
    }
    if let Some(&i) = plot.marked.iter().find(|&&i| i >= n) {
        return Err(plot_error(format!(
            "marked point {i} out of range ({n} points)"
        )));
    }
    let [lo, hi] = match plot.colour_range {
        Some([lo, hi]) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(plot_error(format!(
                    "colour range [{lo}, {hi}] must be finite and increasing"
                )));
            }
            [lo, hi]
        }
        None if plot.values.is_empty() => [0.0, 1.0],
        None => plot
            .values
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[a, b], &v| {
                [a.min(v), b.max(v)]
            }),
    };
    // The colour level of a value; a constant field (hi == lo) takes level 0.
    let level = |v: f64| {
        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
        (t.clamp(0.0, 1.0) * (LEVELS - 1) as f64).round() as usize
    };

    let [left, top, right] = AREA;
    let (x, y, h) = equal_axes(
        plot.points.iter().map(|p| p[0]),
        plot.points.iter().map(|p| p[1]),
        [plot.x_range, plot.y_range],
        [left, right],
        top,
        HEIGHTS,
    )
    .map_err(plot_error)?;
    let bottom = top + h;
    let layout = Layout {
        width: WIDTH,
        height: bottom + BELOW,
        area: [left, top, right, bottom],
    };
    let mut gradient =
        String::from("<linearGradient id=\"colour-map\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">");
    for (k, c) in VIRIDIS.iter().enumerate() {
        let offset = k as f64 / (VIRIDIS.len() - 1) as f64;
        let _ = write!(
            gradient,
            "<stop offset=\"{}\" stop-color=\"{}\"/>",
            num(offset * 100.0) + "%",
            hex(*c)
        );
    }
    gradient.push_str("</linearGradient>");
    let mut out = layout.open("field-area", &gradient);

    // The triangles, one path per colour level.
    let px = |i: usize| {
        let [a, b] = plot.points[i];
        [num(x.px(a)), num(y.px(b))]
    };
    let mut paths = vec![String::new(); LEVELS];
    for t in plot.triangles {
        let mean = (plot.values[t[0]] + plot.values[t[1]] + plot.values[t[2]]) / 3.0;
        let d = &mut paths[level(mean)];
        let ([x0, y0], [x1, y1], [x2, y2]) = (px(t[0]), px(t[1]), px(t[2]));
        let _ = write!(d, "M{x0} {y0}L{x1} {y1}L{x2} {y2}Z");
    }
    out.push_str(
        "<g clip-path=\"url(#field-area)\" stroke-width=\"0.4\" stroke-linejoin=\"round\">\n",
    );
    for (k, d) in paths.iter().enumerate().filter(|(_, d)| !d.is_empty()) {
        let c = hex(viridis(k as f64 / (LEVELS - 1) as f64));
        let _ = writeln!(out, "<path fill=\"{c}\" stroke=\"{c}\" d=\"{d}\"/>");
    }
    out.push_str("</g>\n");
    layout.axes(&mut out, &x, &y, false);
    if !plot.marked.is_empty() {
        out.push_str("<g clip-path=\"url(#field-area)\" fill=\"black\">\n");
        for &i in plot.marked {
            let [a, b] = px(i);
            let _ = writeln!(out, "<circle cx=\"{a}\" cy=\"{b}\" r=\"{DOT}\"/>");
        }
        out.push_str("</g>\n");
    }
    colour_bar(&mut out, [lo, hi], [top, bottom], &plot.value_label);
    layout.labels(&mut out, &plot.title, &plot.x_label, &plot.y_label);
    out.push_str("</svg>\n");
    Ok(out)
}

/// Draws the colour bar for the colour range `[lo, hi]` from `top` to `bottom` (px): the
/// gradient, the range's ends and the nice ticks between them, and `label` beside it.
fn colour_bar(out: &mut String, [lo, hi]: [f64; 2], [top, bottom]: [f64; 2], label: &str) {
    let [bx, bw] = BAR;
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"url(#colour-map)\" \
         stroke=\"black\" stroke-width=\"0.8\"/>",
        num(bx),
        num(top),
        num(bw),
        num(bottom - top)
    );
    let at = |v: f64| {
        if hi > lo {
            bottom - (v - lo) / (hi - lo) * (bottom - top)
        } else {
            bottom
        }
    };
    let mut ticks = vec![(bottom, lo), (top, hi)];
    if hi > lo {
        // Inner ticks, kept clear of the end labels.
        let inner = linear_ticks(lo, hi, 4).into_iter().map(|v| (at(v), v));
        ticks.extend(inner.filter(|&(p, _)| p > top + 14.0 && p < bottom - 14.0));
    }
    out.push_str("<g stroke=\"black\">\n");
    for &(p, _) in &ticks {
        line(out, [bx + bw, p], [bx + bw + 4.0, p], "");
    }
    out.push_str("</g>\n<g>\n");
    for &(p, v) in &ticks {
        text(out, [bx + bw + 7.0, p + 4.0], "", &short(v));
    }
    out.push_str("</g>\n");
    if !label.is_empty() {
        let (cx, cy) = (WIDTH - 16.0, (top + bottom) / 2.0);
        let rotate = format!(
            " transform=\"rotate(-90 {} {})\" text-anchor=\"middle\" font-size=\"14\"",
            num(cx),
            num(cy)
        );
        text(out, [cx, cy], &rotate, &xml_escape(label));
    }
}

/// `#rrggbb` for RGB bytes.
fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// `v` to three significant digits, without trailing zeros: plain decimal for
/// 10⁻³ ≤ |v| < 10⁵ (and zero), scientific (`1.5e-4`) otherwise.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    // Round to three significant digits first, then print the rounded value.
    let sci = format!("{v:.2e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s.to_owned()
        }
    };
    if (-3..5).contains(&exponent) {
        let rounded: f64 = sci.parse().unwrap_or(v);
        let decimals = (2 - exponent).max(0) as usize;
        trim(&format!("{rounded:.decimals$}"))
    } else {
        format!("{}e{exponent}", trim(mantissa))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{check_xml, test_dir};

    /// A cliff-like block, `nx` × `ny` squares of 1 m split into two triangles each, and a
    /// value per point that grows towards the top right.
    fn block(nx: usize, ny: usize) -> (Vec<[f64; 2]>, Vec<[usize; 3]>, Vec<f64>) {
        let mut points = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                points.push([i as f64, j as f64]);
            }
        }
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut triangles = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let values = points.iter().map(|p| 1e-3 * (p[0] + 2.0 * p[1])).collect();
        (points, triangles, values)
    }

    /// The number in `name="…"` of the first `<tag …>` element.
    fn attr(svg: &str, tag: &str, name: &str) -> f64 {
        let el = svg.split(&format!("<{tag} ")).nth(1).unwrap();
        let el = &el[..el.find('>').unwrap()];
        let v = el.split(&format!(" {name}=\"")).nth(1).unwrap();
        v[..v.find('"').unwrap()].parse().unwrap()
    }

    #[test]
    fn viridis_ends_and_midpoint() {
        assert_eq!(viridis(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(viridis(1.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(viridis(0.5), [0x21, 0x91, 0x8c]);
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Lightness grows along the map (a rough luma check).
        let luma =
            |[r, g, b]: [u8; 3]| 0.3 * f64::from(r) + 0.59 * f64::from(g) + 0.11 * f64::from(b);
        for k in 0..20 {
            let (a, b) = (f64::from(k) / 20.0, f64::from(k + 1) / 20.0);
            assert!(luma(viridis(b)) > luma(viridis(a)), "{a}..{b}");
        }
    }

    #[test]
    fn field_plot_is_well_formed_with_colour_bar_and_marks() {
        let (points, triangles, values) = block(20, 10);
        let marked = [0, 5, 21];
        let plot = FieldPlot::new("Uniform weathering, step 12", &points, &triangles, &values)
            .with_value_label("plastic shear strain increment")
            .with_marked(&marked);
        let svg = render_field_svg(&plot).unwrap();
        let names = check_xml(&svg);
        assert_eq!(names[0], "svg");
        assert!(svg.contains(">Uniform weathering, step 12</text>"));
        assert!(svg.contains(">plastic shear strain increment</text>"));
        assert!(svg.contains(">x (m)</text>") && svg.contains(">y (m)</text>"));
        // The bar reads the range 0 … 0.04 at its ends.
        assert!(
            svg.contains(">0</text>") && svg.contains(">0.04</text>"),
            "{svg}"
        );
        assert!(svg.contains("fill=\"url(#colour-map)\""));
        assert_eq!(svg.matches("<stop ").count(), VIRIDIS.len());
        assert_eq!(svg.matches("<circle ").count(), marked.len());
        // Every triangle is one subpath; the lowest and the highest colours are used.
        assert_eq!(svg.matches('Z').count(), triangles.len());
        assert!(svg.matches("<path ").count() > 30, "many colour levels");
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        assert_eq!(
            svg,
            render_field_svg(&plot.clone()).unwrap(),
            "deterministic"
        );

        // A fixed range shows on the bar; values above it take the top colour.
        let fixed = plot.clone().with_colour_range([0.0, 0.01]);
        let svg = render_field_svg(&fixed).unwrap();
        check_xml(&svg);
        assert!(svg.contains(">0.01</text>") && !svg.contains(">0.04</text>"));
        assert!(svg.contains(&format!("fill=\"{}\"", hex(viridis(1.0)))));

        let dir = test_dir("field");
        write_field_svg(dir.join("fig7.svg"), &plot).unwrap();
        let bytes = std::fs::read(dir.join("fig7.svg")).unwrap();
        assert_eq!(bytes, render_field_svg(&plot).unwrap().into_bytes());
    }

    #[test]
    fn field_plot_scales_are_equal() {
        // 20 m × 10 m: the plot area is 496 px wide and 248 px high, 24.8 px a metre.
        let (points, triangles, values) = block(20, 10);
        let plot = FieldPlot::new("aspect", &points, &triangles, &values);
        let svg = render_field_svg(&plot).unwrap();
        let frame = svg
            .split("<rect ")
            .find(|r| r.contains("fill=\"none\" stroke=\"black\""))
            .unwrap();
        let num_of = |name: &str| -> f64 {
            let v = frame.split(&format!("{name}=\"")).nth(1).unwrap();
            v[..v.find('"').unwrap()].parse().unwrap()
        };
        let (w, h) = (num_of("width"), num_of("height"));
        assert_eq!((w, h), (496.0, 248.0));
        assert_eq!(attr(&svg, "svg", "height"), 44.0 + 248.0 + BELOW);

        // A tall, thin block hits the height bound: x is widened, scales stay equal.
        let (points, triangles, values) = block(1, 40);
        let plot = FieldPlot::new("tall", &points, &triangles, &values);
        let [left, top, right] = AREA;
        let (x, y, h) = equal_axes(
            points.iter().map(|p| p[0]),
            points.iter().map(|p| p[1]),
            [None, None],
            [left, right],
            top,
            HEIGHTS,
        )
        .unwrap();
        assert_eq!(h, HEIGHTS[1]);
        let sx = (x.px(1.0) - x.px(0.0)).abs();
        let sy = (y.px(1.0) - y.px(0.0)).abs();
        assert!((sx - sy).abs() < 1e-9 * sx, "{sx} vs {sy}");
        check_xml(&render_field_svg(&plot).unwrap());
    }

    #[test]
    fn constant_field_and_empty_mesh() {
        let (points, triangles, _) = block(4, 2);
        let zeros = vec![0.0; points.len()];
        let svg = render_field_svg(&FieldPlot::new("c", &points, &triangles, &zeros)).unwrap();
        check_xml(&svg);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let low = hex(viridis(0.0));
        assert_eq!(svg.matches(&format!("<path fill=\"{low}\"")).count(), 1);
        assert_eq!(svg.matches("<path ").count(), 1, "one level only");
        assert_eq!(
            svg.matches(">0</text>").count(),
            2 + 2,
            "x and y ticks, both bar ends"
        );

        let twos = vec![2.5; points.len()];
        let svg = render_field_svg(&FieldPlot::new("c", &points, &triangles, &twos)).unwrap();
        assert_eq!(svg.matches(">2.5</text>").count(), 2);

        let svg = render_field_svg(&FieldPlot::new("empty", &[], &[], &[])).unwrap();
        check_xml(&svg);
        assert!(!svg.contains("<path "));
    }

    #[test]
    fn bad_input_is_an_error() {
        let (points, triangles, mut values) = block(3, 2);
        values[4] = f64::NAN;
        let err = render_field_svg(&FieldPlot::new("nan", &points, &triangles, &values))
            .unwrap_err()
            .to_string();
        assert_eq!(err, "plot `nan`: value NaN at point 4 is not finite");
        values[4] = f64::INFINITY;
        assert!(render_field_svg(&FieldPlot::new("inf", &points, &triangles, &values)).is_err());
        values[4] = 0.0;

        let mut bad_points = points.clone();
        bad_points[2][1] = f64::NAN;
        let err = render_field_svg(&FieldPlot::new("p", &bad_points, &triangles, &values))
            .unwrap_err()
            .to_string();
        assert!(err.contains("point 2 at (2, NaN) is not finite"), "{err}");

        let short_values = &values[1..];
        let plot = FieldPlot::new("len", &points, &triangles, short_values).with_value_label("εp");
        let err = render_field_svg(&plot).unwrap_err().to_string();
        assert_eq!(
            err,
            format!(
                "field `εp`: {} values for {} points",
                values.len() - 1,
                points.len()
            )
        );

        let bad_triangles = [[0, 1, 99]];
        let err = render_field_svg(&FieldPlot::new("t", &points, &bad_triangles, &values))
            .unwrap_err()
            .to_string();
        assert!(err.contains("vertex 99 out of range"), "{err}");

        let marked = [99];
        let plot = FieldPlot::new("m", &points, &triangles, &values).with_marked(&marked);
        assert!(
            render_field_svg(&plot)
                .unwrap_err()
                .to_string()
                .contains("marked point 99")
        );

        for range in [[1.0, 1.0], [0.0, f64::NAN], [2.0, 1.0]] {
            let plot = FieldPlot::new("r", &points, &triangles, &values).with_colour_range(range);
            let err = render_field_svg(&plot).unwrap_err().to_string();
            assert!(err.contains("colour range"), "{err}");
        }
        let mut plot = FieldPlot::new("x", &points, &triangles, &values);
        plot.x_range = Some([3.0, 0.0]);
        assert!(
            render_field_svg(&plot)
                .unwrap_err()
                .to_string()
                .contains("x axis")
        );
    }

    #[test]
    fn large_mesh_stays_compact() {
        // 150 × 100 squares: 30 000 triangles.
        let (points, triangles, values) = block(150, 100);
        assert_eq!(triangles.len(), 30_000);
        let svg = render_field_svg(&FieldPlot::new("big", &points, &triangles, &values)).unwrap();
        assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
        assert!(svg.matches("<path ").count() <= LEVELS);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.0), "0");
        assert_eq!(short(0.04), "0.04");
        assert_eq!(short(0.012345), "0.0123");
        assert_eq!(short(1.0), "1");
        assert_eq!(short(12.5), "12.5");
        assert_eq!(short(-2.5), "-2.5");
        assert_eq!(short(1234.5), "1230");
        assert_eq!(short(0.000_153), "1.53e-4");
        assert_eq!(short(2e6), "2e6");
        assert_eq!(short(9.999e-4), "0.001");
        assert_eq!(short(0.0009994), "9.99e-4");
    }
}
