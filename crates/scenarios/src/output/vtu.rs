//! One particle frame as a VTK `UnstructuredGrid` file (`.vtu`, VTK XML format version 1.0).
//!
//! The frame is a 2-D particle mesh: points are written with z = 0, each triangle as a
//! `VTK_TRIANGLE` cell (type 5), then each free particle (a point in no triangle, paper
//! section 3) as a `VTK_VERTEX` cell (type 1), in increasing point order, so that free
//! particles show up in ParaView. Point data, one value per point:
//!
//! | [`FieldData`] | VTK array |
//! | --- | --- |
//! | `Scalar` | `Float64`, 1 component |
//! | `Vector` | `Float64`, 3 components (x, y, 0) |
//! | `Stress` | `Float64`, 3 components (σxx, σyy, τxy), named `xx`, `yy`, `xy` |
//! | `Int` | `Int64`, 1 component (material id, component id, …) |
//!
//! The stress is written as its three in-plane components, not as a 9-component tensor; the
//! out-of-plane σzz is not part of the frame. The first scalar and the first vector field
//! are marked as the active ones.
//!
//! Two encodings ([`VtuFormat`]): inline base64 binary (the default: compact, and carries
//! NaN and infinities exactly) and ASCII (readable, for tests and debugging; numbers in the
//! shortest round-trip form of [`format_f64`], non-finite values as `NaN`, `inf`, `-inf`;
//! VTK 9.7 reads these, older readers may not).

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;
use base64::prelude::BASE64_STANDARD;

use super::{OutputError, Result, format_f64, write_atomic, xml_escape};

/// VTK cell type of a 3-node triangle.
pub const VTK_TRIANGLE: u8 = 5;
/// VTK cell type of a single point.
pub const VTK_VERTEX: u8 = 1;

/// One output frame: the particles, the triangles between them and per-particle fields.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Particle positions (m).
    pub points: Vec<[f64; 2]>,
    /// Triangles as indices into `points`.
    pub triangles: Vec<[usize; 3]>,
    /// Point data: each field has one value per point.
    pub fields: Vec<Field>,
}

/// A named point-data field of a [`Frame`].
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The array's name in ParaView (unique within the frame, not empty).
    pub name: String,
    /// The values, one per point.
    pub data: FieldData,
}

/// The values of a [`Field`], one per point.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldData {
    /// A scalar (e.g. plastic strain, damage).
    Scalar(Vec<f64>),
    /// A 2-vector (e.g. velocity, displacement), written as (x, y, 0).
    Vector(Vec<[f64; 2]>),
    /// A plane stress state (σxx, σyy, τxy), tension positive.
    Stress(Vec<[f64; 3]>),
    /// An integer (e.g. material id, component id).
    Int(Vec<i64>),
}

impl FieldData {
    /// Number of values (points) in the field.
    pub fn len(&self) -> usize {
        match self {
            Self::Scalar(v) => v.len(),
            Self::Vector(v) => v.len(),
            Self::Stress(v) => v.len(),
            Self::Int(v) => v.len(),
        }
    }

    /// Whether the field has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Frame {
    /// A frame with these points and triangles and no fields yet.
    pub fn new(points: Vec<[f64; 2]>, triangles: Vec<[usize; 3]>) -> Self {
        Self {
            points,
            triangles,
            fields: Vec::new(),
        }
    }

    /// Adds a field (builder style); [`Frame::validate`] checks it on writing.
    pub fn with_field(mut self, name: impl Into<String>, data: FieldData) -> Self {
        self.fields.push(Field {
            name: name.into(),
            data,
        });
        self
    }

    /// The points that belong to no triangle, in increasing order.
    ///
    /// Triangle vertices out of range are ignored here; [`Frame::validate`] reports them.
    pub fn free_vertices(&self) -> Vec<usize> {
        let mut used = vec![false; self.points.len()];
        for &v in self.triangles.iter().flatten() {
            if let Some(u) = used.get_mut(v) {
                *u = true;
            }
        }
        (0..used.len()).filter(|&i| !used[i]).collect()
    }

    /// Checks that every triangle vertex is a point and that every field has a unique,
    /// non-empty name and one value per point.
    pub fn validate(&self) -> Result<()> {
        let points = self.points.len();
        for (triangle, t) in self.triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&v| v >= points) {
                return Err(OutputError::TriangleVertex {
                    triangle,
                    vertex,
                    points,
                });
            }
        }
        let mut names = HashSet::new();
        for f in &self.fields {
            let reason = if f.name.is_empty() {
                Some("is empty")
            } else if f.name.chars().any(char::is_control) {
                Some("has a control character")
            } else if !names.insert(f.name.as_str()) {
                Some("appears twice")
            } else {
                None
            };
            super::name_refused("field", &f.name, reason)?;
            if f.data.len() != points {
                return Err(OutputError::FieldLength {
                    field: f.name.clone(),
                    len: f.data.len(),
                    points,
                });
            }
        }
        Ok(())
    }
}

/// How the arrays of a `.vtu` file are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VtuFormat {
    /// Inline base64 of little-endian binary values, each array preceded by its byte count
    /// as a `UInt64` (VTK's `format="binary"` without compression). The default.
    #[default]
    Base64,
    /// Numbers as text.
    Ascii,
}

/// Writes `frame` to `path` in the default encoding ([`VtuFormat::Base64`]).
pub fn write_vtu(path: impl AsRef<Path>, frame: &Frame) -> Result<()> {
    write_vtu_with(path, frame, VtuFormat::default())
}

/// Writes `frame` to `path` in the given encoding, through a temporary file and a rename.
pub fn write_vtu_with(path: impl AsRef<Path>, frame: &Frame, format: VtuFormat) -> Result<()> {
    let text = vtu_string(frame, format)?;
    write_atomic(path.as_ref(), text.as_bytes())
}

/// The `.vtu` document for `frame`, after [`Frame::validate`].
pub fn vtu_string(frame: &Frame, format: VtuFormat) -> Result<String> {
    frame.validate()?;
    let free = frame.free_vertices();
    let n_cells = frame.triangles.len() + free.len();
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\"?>\n");
    out.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
    );
    let _ = writeln!(
        out,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{n_cells}\">",
        frame.points.len()
    );

    // Point data, with the first scalar and vector fields marked active.
    let active = |pick: fn(&FieldData) -> bool, attr: &str| {
        frame
            .fields
            .iter()
            .find(|f| pick(&f.data))
            .map(|f| format!(" {attr}=\"{}\"", xml_escape(&f.name)))
            .unwrap_or_default()
    };
    let scalars = active(|d| matches!(d, FieldData::Scalar(_)), "Scalars");
    let vectors = active(|d| matches!(d, FieldData::Vector(_)), "Vectors");
    let _ = writeln!(out, "      <PointData{scalars}{vectors}>");
    for f in &frame.fields {
        let name = xml_escape(&f.name);
        match &f.data {
            FieldData::Scalar(v) => data_array(&mut out, &name, "", 1, 1, v, format),
            FieldData::Vector(v) => {
                let flat: Vec<f64> = v.iter().flat_map(|&[x, y]| [x, y, 0.0]).collect();
                data_array(&mut out, &name, "", 3, 3, &flat, format);
            }
            FieldData::Stress(v) => {
                let flat: Vec<f64> = v.iter().flatten().copied().collect();
                let names = " ComponentName0=\"xx\" ComponentName1=\"yy\" ComponentName2=\"xy\"";
                data_array(&mut out, &name, names, 3, 3, &flat, format);
            }
            FieldData::Int(v) => data_array(&mut out, &name, "", 1, 1, v, format),
        }
    }
    out.push_str("      </PointData>\n      <Points>\n");
    let xyz: Vec<f64> = frame
        .points
        .iter()
        .flat_map(|&[x, y]| [x, y, 0.0])
        .collect();
    data_array(&mut out, "Points", "", 3, 3, &xyz, format);
    out.push_str("      </Points>\n      <Cells>\n");

    // Triangles first, then one vertex cell per free particle.
    let mut connectivity: Vec<i64> = Vec::with_capacity(3 * frame.triangles.len() + free.len());
    connectivity.extend(frame.triangles.iter().flatten().map(|&v| v as i64));
    connectivity.extend(free.iter().map(|&v| v as i64));
    let offsets: Vec<i64> = (1..=frame.triangles.len() as i64)
        .map(|i| 3 * i)
        .chain((1..=free.len() as i64).map(|i| 3 * frame.triangles.len() as i64 + i))
        .collect();
    let mut types = vec![VTK_TRIANGLE; frame.triangles.len()];
    types.resize(n_cells, VTK_VERTEX);
    data_array(&mut out, "connectivity", "", 1, 3, &connectivity, format);
    data_array(&mut out, "offsets", "", 1, 1, &offsets, format);
    data_array(&mut out, "types", "", 1, 1, &types, format);
    out.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    Ok(out)
}

/// A value that a VTK `DataArray` can hold.
trait VtkValue: Copy {
    /// The VTK type name.
    const TYPE: &'static str;
    /// The value as ASCII text.
    fn text(self) -> String;
    /// Appends the little-endian bytes of the value.
    fn push_le(self, out: &mut Vec<u8>);
}

impl VtkValue for f64 {
    const TYPE: &'static str = "Float64";
    fn text(self) -> String {
        format_f64(self)
    }
    fn push_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl VtkValue for i64 {
    const TYPE: &'static str = "Int64";
    fn text(self) -> String {
        self.to_string()
    }
    fn push_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl VtkValue for u8 {
    const TYPE: &'static str = "UInt8";
    fn text(self) -> String {
        self.to_string()
    }
    fn push_le(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}

/// Appends one `<DataArray>` element; `name` is already XML-escaped, `extra` holds further
/// attributes (with a leading space). ASCII data is written `per_line` values per line.
fn data_array<T: VtkValue>(
    out: &mut String,
    name: &str,
    extra: &str,
    components: usize,
    per_line: usize,
    values: &[T],
    format: VtuFormat,
) {
    const INDENT: &str = "          ";
    let fmt = match format {
        VtuFormat::Ascii => "ascii",
        VtuFormat::Base64 => "binary",
    };
    let comps = if components > 1 {
        format!(" NumberOfComponents=\"{components}\"")
    } else {
        String::new()
    };
    let _ = writeln!(
        out,
        "        <DataArray type=\"{}\" Name=\"{name}\"{comps}{extra} format=\"{fmt}\">",
        T::TYPE
    );
    match format {
        VtuFormat::Ascii => {
            for tuple in values.chunks(per_line) {
                out.push_str(INDENT);
                let words: Vec<String> = tuple.iter().map(|v| v.text()).collect();
                out.push_str(&words.join(" "));
                out.push('\n');
            }
        }
        VtuFormat::Base64 => {
            let size = size_of_val(values);
            let mut bytes = Vec::with_capacity(8 + size);
            bytes.extend_from_slice(&(size as u64).to_le_bytes());
            for &v in values {
                v.push_le(&mut bytes);
            }
            out.push_str(INDENT);
            BASE64_STANDARD.encode_string(&bytes, out);
            out.push('\n');
        }
    }
    out.push_str("        </DataArray>\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{check_xml, test_dir};

    /// Two triangles sharing an edge, plus point 4 in no triangle.
    fn two_triangles() -> Frame {
        let points = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [2.5, -0.125],
        ];
        Frame::new(points, vec![[0, 1, 2], [0, 2, 3]])
            .with_field(
                "damage",
                FieldData::Scalar(vec![0.0, 0.25, 0.5, 1.0, f64::NAN]),
            )
            .with_field("velocity", FieldData::Vector(vec![[1.0, -2.0]; 5]))
            .with_field("stress", FieldData::Stress(vec![[-1e5, -2e5, 3.5e3]; 5]))
            .with_field("material", FieldData::Int(vec![0, 0, 1, 1, -1]))
    }

    /// The whitespace-separated words of the `<DataArray Name="name" …>` element.
    fn array_words<'a>(xml: &'a str, name: &str) -> Vec<&'a str> {
        let start = xml.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &xml[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace().collect()
    }

    #[test]
    fn ascii_two_triangles_and_a_free_particle() {
        let frame = two_triangles();
        assert_eq!(frame.free_vertices(), [4]);
        let xml = vtu_string(&frame, VtuFormat::Ascii).unwrap();
        let names = check_xml(&xml);
        assert_eq!(names.iter().filter(|n| *n == "DataArray").count(), 8);
        assert!(xml.contains("<Piece NumberOfPoints=\"5\" NumberOfCells=\"3\">"));
        assert!(xml.contains("<PointData Scalars=\"damage\" Vectors=\"velocity\">"));
        assert_eq!(
            array_words(&xml, "connectivity"),
            ["0", "1", "2", "0", "2", "3", "4"]
        );
        assert!(xml.contains("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"));
        assert_eq!(array_words(&xml, "offsets"), ["3", "6", "7"]);
        assert_eq!(array_words(&xml, "types"), ["5", "5", "1"]);
        let points = array_words(&xml, "Points");
        assert_eq!(points.len(), 15);
        assert_eq!(points[12..], ["2.5", "-0.125", "0"]);
        assert_eq!(array_words(&xml, "damage")[3..], ["1", "NaN"]);
        assert_eq!(array_words(&xml, "velocity")[..3], ["1", "-2", "0"]);
        assert_eq!(
            array_words(&xml, "stress")[..3],
            ["-100000", "-200000", "3500"]
        );
        assert!(xml.contains(
            "Name=\"stress\" NumberOfComponents=\"3\" ComponentName0=\"xx\" \
             ComponentName1=\"yy\" ComponentName2=\"xy\" format=\"ascii\""
        ));
        assert!(xml.contains("<DataArray type=\"Int64\" Name=\"material\" format=\"ascii\">"));
        assert_eq!(array_words(&xml, "material"), ["0", "0", "1", "1", "-1"]);
    }

    #[test]
    fn base64_arrays_decode_to_the_values() {
        let frame = two_triangles();
        let xml = vtu_string(&frame, VtuFormat::Base64).unwrap();
        check_xml(&xml);
        let decode = |name: &str| BASE64_STANDARD.decode(array_words(&xml, name)[0]).unwrap();
        let types = decode("types");
        assert_eq!(types, [3, 0, 0, 0, 0, 0, 0, 0, 5, 5, 1]);
        let offsets = decode("offsets");
        assert_eq!(u64::from_le_bytes(offsets[..8].try_into().unwrap()), 24);
        let words: Vec<i64> = offsets[8..]
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(words, [3, 6, 7]);
        let damage = decode("damage");
        let last = f64::from_le_bytes(damage[8 + 32..].try_into().unwrap());
        assert!(last.is_nan());
        assert_eq!(
            f64::from_le_bytes(damage[8 + 16..8 + 24].try_into().unwrap()),
            0.5
        );
    }

    #[test]
    fn empty_frame_and_all_free() {
        let xml = vtu_string(&Frame::default(), VtuFormat::Ascii).unwrap();
        check_xml(&xml);
        assert!(xml.contains("NumberOfPoints=\"0\" NumberOfCells=\"0\""));
        let frame = Frame::new(vec![[0.0, 0.0], [1.0, 1.0]], vec![]);
        let xml = vtu_string(&frame, VtuFormat::Ascii).unwrap();
        assert_eq!(array_words(&xml, "types"), ["1", "1"]);
        assert_eq!(array_words(&xml, "offsets"), ["1", "2"]);
    }

    #[test]
    fn bad_frames_are_errors_naming_the_field() {
        let frame = two_triangles().with_field("phase", FieldData::Int(vec![1, 2]));
        let err = vtu_string(&frame, VtuFormat::Ascii).unwrap_err();
        assert!(matches!(
            err,
            OutputError::FieldLength {
                len: 2,
                points: 5,
                ..
            }
        ));
        assert_eq!(err.to_string(), "field `phase`: 2 values for 5 points");

        let frame = two_triangles().with_field("damage", FieldData::Scalar(vec![0.0; 5]));
        let err = frame.validate().unwrap_err().to_string();
        assert_eq!(err, "field `damage`: appears twice");
        let err = two_triangles()
            .with_field("", FieldData::Int(vec![0; 5]))
            .validate();
        assert!(err.unwrap_err().to_string().contains("is empty"));

        let mut frame = two_triangles();
        frame.triangles.push([1, 2, 7]);
        let err = frame.validate().unwrap_err().to_string();
        assert_eq!(err, "triangle 2: vertex 7 out of range (5 points)");
    }

    #[test]
    fn names_are_escaped_and_output_is_deterministic() {
        let frame = two_triangles().with_field("a<b & \"c\"", FieldData::Int(vec![0; 5]));
        let a = vtu_string(&frame, VtuFormat::Ascii).unwrap();
        check_xml(&a);
        assert!(a.contains("Name=\"a&lt;b &amp; &quot;c&quot;\""));
        assert_eq!(a, vtu_string(&frame.clone(), VtuFormat::Ascii).unwrap());

        let dir = test_dir("vtu");
        let (p, q) = (dir.join("a.vtu"), dir.join("b.vtu"));
        write_vtu(&p, &frame).unwrap();
        write_vtu(&q, &frame).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
        let err = write_vtu(dir.join("no/such/dir.vtu"), &frame).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err}");
    }
}
