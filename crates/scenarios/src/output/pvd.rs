//! A ParaView collection (`.pvd`): the frames of a run with their times.
//!
//! [`PvdWriter`] writes frame `i` as `{prefix}_{i:06}.vtu` (index from 0) beside the
//! collection `{prefix}.pvd`, and rewrites the collection after every frame through a
//! temporary file and a rename, so that a run that stops at any moment leaves a valid
//! collection listing every complete frame. File names in the collection are relative to its
//! folder, so the folder can be moved. Times are written in shortest round-trip form
//! ([`format_f64`]).

use std::fs;
use std::path::PathBuf;

use super::vtu::{Frame, VtuFormat, write_vtu_with};
use super::{OutputError, Result, format_f64, io_error, write_atomic, xml_escape};

/// Writes frames and keeps their ParaView collection up to date.
#[derive(Debug, Clone)]
pub struct PvdWriter {
    dir: PathBuf,
    prefix: String,
    format: VtuFormat,
    /// (time, file name relative to `dir`) of each frame written.
    entries: Vec<(f64, String)>,
}

impl PvdWriter {
    /// Creates `dir` if needed and writes an empty collection `dir/{prefix}.pvd`, replacing
    /// any earlier one. The prefix must be a plain file name (no path separator).
    pub fn new(dir: impl Into<PathBuf>, prefix: &str) -> Result<Self> {
        let reason = if prefix.is_empty() {
            Some("is empty")
        } else if prefix.contains(['/', '\\']) || prefix == "." || prefix == ".." {
            Some("must be a file name, not a path")
        } else if prefix.chars().any(char::is_control) {
            Some("has a control character")
        } else {
            None
        };
        super::name_refused("frame prefix", prefix, reason)?;
        let dir = dir.into();
        fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        let writer = Self {
            dir,
            prefix: prefix.to_owned(),
            format: VtuFormat::default(),
            entries: Vec::new(),
        };
        writer.write_collection()?;
        Ok(writer)
    }

    /// A writer that goes on after the frames `entries` (time, file name relative to
    /// `dir`, as [`PvdWriter::entries`] gave them), e.g. in a resumed run: the collection is
    /// rewritten to list exactly those, and the next frame takes the index after them.
    pub fn resume(
        dir: impl Into<PathBuf>,
        prefix: &str,
        entries: Vec<(f64, String)>,
    ) -> Result<Self> {
        let mut writer = Self::new(dir, prefix)?;
        writer.entries = entries;
        writer.write_collection()?;
        Ok(writer)
    }

    /// Uses `format` for the frames written from now on (default [`VtuFormat::Base64`]).
    pub fn with_format(mut self, format: VtuFormat) -> Self {
        self.format = format;
        self
    }

    /// The collection file, `dir/{prefix}.pvd`.
    pub fn path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.prefix))
    }

    /// The (time, relative file name) of each frame written so far, in order.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Writes `frame` as the next `.vtu` file, lists it at `time` in the collection and
    /// returns the path of the `.vtu` file.
    ///
    /// `time` must be finite and later than the previous frame's (ParaView orders frames by
    /// time and merges equal times). On error nothing is added to the collection.
    pub fn add_frame(&mut self, time: f64, frame: &Frame) -> Result<PathBuf> {
        let previous = self.entries.last().map_or(f64::NEG_INFINITY, |e| e.0);
        if !time.is_finite() || time <= previous {
            return Err(OutputError::FrameTime {
                path: self.path(),
                time,
                previous,
            });
        }
        let name = format!("{}_{:06}.vtu", self.prefix, self.entries.len());
        let path = self.dir.join(&name);
        write_vtu_with(&path, frame, self.format)?;
        self.entries.push((time, name));
        if let Err(e) = self.write_collection() {
            self.entries.pop();
            return Err(e);
        }
        Ok(path)
    }

    fn write_collection(&self) -> Result<()> {
        write_atomic(&self.path(), pvd_string(&self.entries).as_bytes())
    }
}

/// The `.pvd` document listing `entries` as (time, file relative to the collection).
pub fn pvd_string(entries: &[(f64, String)]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
         byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (time, file) in entries {
        out.push_str(&format!(
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            format_f64(*time),
            xml_escape(file)
        ));
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::test_dir;
    use crate::output::vtu::FieldData;
    use std::path::Path;

    /// The (timestep, file) attributes of each entry of a collection file.
    fn listed_files(pvd: &Path) -> Vec<(String, String)> {
        let text = fs::read_to_string(pvd).unwrap();
        crate::output::check_xml(&text);
        let attr = |line: &str, key: &str| {
            let start = line.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
            line[start..start + line[start..].find('"').unwrap()].to_owned()
        };
        text.lines()
            .filter(|l| l.contains("<DataSet"))
            .map(|l| (attr(l, "timestep"), attr(l, "file")))
            .collect()
    }

    fn frame(shift: f64) -> Frame {
        Frame::new(vec![[shift, 0.0], [1.0, 0.0], [0.0, 1.0]], vec![[0, 1, 2]])
            .with_field("id", FieldData::Int(vec![0, 1, 2]))
    }

    #[test]
    fn three_frames_listed_in_order() {
        let dir = test_dir("pvd");
        let mut pvd = PvdWriter::new(dir.join("out"), "frames").unwrap();
        assert!(
            listed_files(&pvd.path()).is_empty(),
            "empty collection at creation"
        );
        for (i, t) in [0.0, 0.01, 2.5].into_iter().enumerate() {
            let path = pvd.add_frame(t, &frame(i as f64 * 0.1)).unwrap();
            assert_eq!(path, dir.join(format!("out/frames_{i:06}.vtu")));
            assert!(path.is_file());
            assert_eq!(
                listed_files(&pvd.path()).len(),
                i + 1,
                "rewritten after each frame"
            );
        }
        assert_eq!(
            listed_files(&pvd.path()),
            [
                ("0".into(), "frames_000000.vtu".into()),
                ("0.01".into(), "frames_000001.vtu".into()),
                ("2.5".into(), "frames_000002.vtu".into()),
            ]
        );
        assert_eq!(pvd.entries().len(), 3);
        let mut names: Vec<_> = fs::read_dir(dir.join("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                "frames.pvd",
                "frames_000000.vtu",
                "frames_000001.vtu",
                "frames_000002.vtu"
            ]
        );
    }

    #[test]
    fn bad_times_and_frames_leave_the_collection_unchanged() {
        let dir = test_dir("pvd-bad");
        let mut pvd = PvdWriter::new(&dir, "run")
            .unwrap()
            .with_format(VtuFormat::Ascii);
        pvd.add_frame(1.0, &frame(0.0)).unwrap();
        for t in [1.0, 0.5, f64::NAN, f64::INFINITY] {
            let err = pvd.add_frame(t, &frame(0.0)).unwrap_err();
            assert!(matches!(err, OutputError::FrameTime { .. }));
            assert!(err.to_string().contains("run.pvd"), "{err}");
        }
        let bad = frame(0.0).with_field("short", FieldData::Scalar(vec![1.0]));
        assert!(pvd.add_frame(2.0, &bad).is_err());
        assert_eq!(listed_files(&pvd.path()).len(), 1);
        // The next good frame takes the next index.
        let path = pvd.add_frame(2.0, &frame(0.0)).unwrap();
        assert!(path.ends_with("run_000001.vtu"));
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains("format=\"ascii\""));
    }

    #[test]
    fn prefix_must_be_a_file_name() {
        let dir = test_dir("pvd-prefix");
        for bad in ["", "a/b", "..", "x\ny"] {
            let err = PvdWriter::new(&dir, bad).unwrap_err();
            assert!(matches!(err, OutputError::InvalidName { .. }), "{bad:?}");
        }
    }

    #[test]
    fn collection_text_is_fixed() {
        let entries = [
            (0.5, "a&b_000000.vtu".to_owned()),
            (1e-7, "x.vtu".to_owned()),
        ];
        assert_eq!(
            pvd_string(&entries),
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n    \
             <DataSet timestep=\"0.5\" group=\"\" part=\"0\" file=\"a&amp;b_000000.vtu\"/>\n    \
             <DataSet timestep=\"1e-7\" group=\"\" part=\"0\" file=\"x.vtu\"/>\n  \
             </Collection>\n</VTKFile>\n"
        );
    }
}
