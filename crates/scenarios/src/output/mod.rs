//! Output writers: ParaView frames, the series table and plots.
//!
//! - [`vtu`]: one particle frame as a VTK `UnstructuredGrid` (`.vtu`): triangles, free
//!   particles as vertex cells, and per-particle fields.
//! - [`pvd`]: a ParaView collection (`frames.pvd`) that lists the frames with their times and
//!   is rewritten, atomically, after every frame.
//! - [`csv`]: the series table (`series.csv`): a fixed header, one row of numbers per step or
//!   event, flushed row by row; and a reader for it.
//! - [`plot`]: line plots (linear or log10 axes); [`field_plot`]: scalar fields on the
//!   particles' triangles; [`figure`]: both drawn with plotters and written as SVG and, when
//!   asked, PNG.
//!
//! Every writer is deterministic: the same input gives the same bytes. Floating-point numbers
//! in text are written in their shortest round-trip form (see [`format_f64`]), so a value read
//! back is the value written.
//!
//! Files that are written whole (`.vtu`, `.pvd`, `.svg`, `.png`) go to a temporary file beside
//! the target first and are renamed into place, so a crashed run never leaves a half-written
//! one.

pub mod csv;
pub mod field_plot;
pub mod figure;
pub mod plot;
pub mod pvd;
pub mod vtu;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

pub use csv::{CsvWriter, SeriesTable, parse_csv, read_csv};
pub use field_plot::{FieldPlot, viridis};
pub use figure::{Figure, render_png, render_svg, write_figure};
pub use plot::{BLACK, LinePlot, PALETTE, Series, Style, staircase};
pub use pvd::PvdWriter;
pub use vtu::{Field, FieldData, Frame, VtuFormat, vtu_string, write_vtu, write_vtu_with};

/// Everything that can go wrong while writing or reading an output file.
///
/// Each variant names the file, the field or the plot it concerns.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Reading, writing, creating or renaming a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A frame's field does not have one value per point.
    #[error("field `{field}`: {len} values for {points} points")]
    FieldLength {
        /// The field's name.
        field: String,
        /// How many values it has.
        len: usize,
        /// How many points the frame has.
        points: usize,
    },
    /// A name (of a field, a column or a file prefix) is empty, repeated or has a character
    /// the format cannot carry.
    #[error("{what} `{name}`: {reason}")]
    InvalidName {
        /// What the name is for: "field", "column", "frame prefix".
        what: &'static str,
        /// The name as given.
        name: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A triangle refers to a point that does not exist.
    #[error("triangle {triangle}: vertex {vertex} out of range ({points} points)")]
    TriangleVertex {
        /// Index of the triangle in the frame.
        triangle: usize,
        /// The offending point index.
        vertex: usize,
        /// How many points the frame has.
        points: usize,
    },
    /// A frame's time is not finite or not after the previous frame's.
    #[error("{}: frame time {time} must be finite and after {previous}", path.display())]
    FrameTime {
        /// The collection file.
        path: PathBuf,
        /// The time given.
        time: f64,
        /// The previous frame's time (−∞ before the first frame).
        previous: f64,
    },
    /// A series row does not have one value per column.
    #[error("{}: row has {len} values, the header has {columns} columns", path.display())]
    RowLength {
        /// The series file.
        path: PathBuf,
        /// How many values the row has.
        len: usize,
        /// How many columns the header has.
        columns: usize,
    },
    /// A series file could not be parsed.
    #[error("{}, line {line}: {reason}", path.display())]
    Parse {
        /// The series file (`<string>` when parsed from memory).
        path: PathBuf,
        /// The 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A plot cannot be drawn as asked (an empty or non-finite range, a non-positive range on
    /// a log axis).
    #[error("plot `{title}`: {reason}")]
    Plot {
        /// The plot's title.
        title: String,
        /// What is wrong.
        reason: String,
    },
}

/// The result type of the output writers.
pub type Result<T, E = OutputError> = std::result::Result<T, E>;

/// Formats `x` in its shortest round-trip form: plain decimal for 10⁻⁴ ≤ |x| < 10¹⁵ (and
/// zero), scientific (`1.5e-9`) otherwise; `NaN`, `inf` and `-inf` for the non-finite values.
///
/// Parsing the result with [`str::parse::<f64>`] gives back `x` exactly (the sign of zero
/// included).
pub fn format_f64(x: f64) -> String {
    let a = x.abs();
    if x.is_nan() {
        "NaN".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Escapes the five XML special characters for use in text or in a quoted attribute.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Wraps an I/O error with the path it concerns.
pub(crate) fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The refusal of the name `name` of a `what` for `reason`, if there is one.
pub(crate) fn name_refused(
    what: &'static str,
    name: &str,
    reason: Option<&'static str>,
) -> Result<(), OutputError> {
    reason.map_or(Ok(()), |reason| {
        Err(OutputError::InvalidName {
            what,
            name: name.to_owned(),
            reason,
        })
    })
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename, so that readers
/// see either the old file or the new one, never a half-written one.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut file = fs::File::create(&tmp).map_err(io_error(&tmp))?;
    file.write_all(bytes).map_err(io_error(&tmp))?;
    file.sync_all().map_err(io_error(&tmp))?;
    drop(file);
    fs::rename(&tmp, path).map_err(io_error(path))
}

/// A fresh, empty scratch folder for the module's tests.
#[cfg(test)]
pub(crate) fn test_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("talus-output-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Checks that `text` is well-formed XML as far as tags go: every element closed in order,
/// attributes quoted, no stray `<` or `&`. Returns the element names in document order.
#[cfg(test)]
pub(crate) fn check_xml(text: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        let between = &rest[..start];
        assert!(!between.contains('>'), "stray '>' in {between:?}");
        for (i, _) in between.match_indices('&') {
            let ent = &between[i..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| ent.starts_with(e)),
                "bad entity at {ent:?}"
            );
        }
        let end = start + rest[start..].find('>').expect("unclosed tag");
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.trim()),
                "mismatched close"
            );
            continue;
        }
        assert_eq!(
            tag.matches('"').count() % 2,
            0,
            "unbalanced quotes in <{tag}>"
        );
        let self_closing = tag.ends_with('/');
        let name = tag
            .trim_end_matches('/')
            .split_whitespace()
            .next()
            .expect("empty tag")
            .to_owned();
        names.push(name.clone());
        if !self_closing {
            stack.push(name);
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    assert!(rest.trim().is_empty(), "text after the root element");
    names
}

/// Whether an SVG `<text>` element of `svg` reads `content` (plotters writes it on a line
/// of its own).
#[cfg(test)]
pub(crate) fn has_text(svg: &str, content: &str) -> bool {
    let escaped = xml_escape(content);
    (svg.split("<text ").skip(1)).any(|el| {
        let inner = &el[el.find('>').unwrap() + 1..el.find("</text>").unwrap()];
        inner.trim() == escaped
    })
}

/// Decodes an 8-bit RGB PNG: its width, height and pixels, row by row.
#[cfg(test)]
pub(crate) fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a PNG header");
    let mut rgb = vec![0; reader.output_buffer_size().expect("a sane size")];
    let info = reader.next_frame(&mut rgb).expect("the image data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    rgb.truncate(info.buffer_size());
    (info.width, info.height, rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_f64_round_trips() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -2.5,
            0.1,
            1e-4,
            9.99e-5,
            1e-300,
            -5e-324,
            1e15,
            123456789012345.6,
            f64::MAX,
            f64::MIN_POSITIVE,
            std::f64::consts::PI,
        ] {
            let s = format_f64(x);
            let y: f64 = s.parse().unwrap();
            assert_eq!(x.to_bits(), y.to_bits(), "{x:e} -> {s}");
        }
        assert_eq!(format_f64(0.5), "0.5");
        assert_eq!(format_f64(1e-9), "1e-9");
        assert_eq!(format_f64(-1.5e20), "-1.5e20");
        assert_eq!(format_f64(f64::NAN), "NaN");
        assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
        assert!(
            format_f64(f64::INFINITY)
                .parse::<f64>()
                .unwrap()
                .is_infinite()
        );
    }

    #[test]
    fn xml_escape_and_checker() {
        assert_eq!(xml_escape(r#"a<b>&"c'"#), "a&lt;b&gt;&amp;&quot;c&apos;");
        let names = check_xml(r#"<?xml version="1.0"?><a x="1"><b/><c>t &amp; u</c></a>"#);
        assert_eq!(names, ["a", "b", "c"]);
        assert!(std::panic::catch_unwind(|| check_xml("<a><b></a></b>")).is_err());
        assert!(std::panic::catch_unwind(|| check_xml("<a>x & y</a>")).is_err());
    }

    #[test]
    fn write_atomic_replaces_the_file() {
        let dir = test_dir("atomic");
        let path = dir.join("f.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary file left"
        );
        let err = write_atomic(&dir.join("missing/f.txt"), b"x").unwrap_err();
        assert!(err.to_string().contains("missing"), "{err}");
    }
}
