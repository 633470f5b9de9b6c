//! The series table (`series.csv`): a header of column names, then one row of numbers per
//! step or event.
//!
//! The format is plain comma-separated text, one line per row, no quoting: the first line
//! holds the column names, every other line one [`format_f64`] value per column (shortest
//! round-trip form, so reading gives back exactly the value written; `NaN` for a value that
//! does not exist at that row, `inf`/`-inf` for infinities). Column names carry no units: the
//! code that chooses the columns documents them, in SI (e.g. `t` in s, `slide_distance` in m).
//!
//! [`CsvWriter`] hands each row to the operating system as soon as it is written, so a run
//! that crashes keeps every row written before. [`read_csv`] and [`parse_csv`] read such a
//! file back into columns.

use std::collections::HashSet;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::{OutputError, Result, format_f64, io_error};

/// Writes a series table row by row.
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    file: File,
    columns: Vec<String>,
}

impl CsvWriter {
    /// Creates (or truncates) `path` and writes the header.
    ///
    /// Column names must be non-empty, unique, without surrounding spaces and without
    /// commas, quotes or line breaks.
    pub fn create(path: impl AsRef<Path>, columns: &[&str]) -> Result<Self> {
        super::name_refused(
            "column",
            "",
            columns.is_empty().then_some("no columns given"),
        )?;
        let mut seen = HashSet::new();
        for &name in columns {
            let reason = if name.is_empty() {
                Some("is empty")
            } else if name.trim() != name {
                Some("has surrounding spaces")
            } else if name.contains([',', '"']) || name.chars().any(char::is_control) {
                Some("has a comma, a quote or a control character")
            } else if !seen.insert(name) {
                Some("appears twice")
            } else {
                None
            };
            super::name_refused("column", name, reason)?;
        }
        let path = path.as_ref().to_owned();
        let mut file = File::create(&path).map_err(io_error(&path))?;
        let header = columns.join(",") + "\n";
        file.write_all(header.as_bytes()).map_err(io_error(&path))?;
        Ok(Self {
            path,
            file,
            columns: columns.iter().map(|&c| c.to_owned()).collect(),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The column names, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Appends one row (one value per column) and hands it to the operating system.
    pub fn write_row(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.columns.len() {
            return Err(OutputError::RowLength {
                path: self.path.clone(),
                len: row.len(),
                columns: self.columns.len(),
            });
        }
        let words: Vec<String> = row.iter().map(|&x| format_f64(x)).collect();
        let line = words.join(",") + "\n";
        // One write per row on an unbuffered file: nothing stays behind in this process.
        self.file
            .write_all(line.as_bytes())
            .map_err(io_error(&self.path))
    }
}

/// A series table read back: the column names and, for each, its values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeriesTable {
    /// Column names, in file order.
    pub names: Vec<String>,
    /// `columns[j][i]` is row `i` of column `names[j]`.
    pub columns: Vec<Vec<f64>>,
}

impl SeriesTable {
    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[j])
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
}

/// Reads a series table written by [`CsvWriter`].
pub fn read_csv(path: impl AsRef<Path>) -> Result<SeriesTable> {
    let path = path.as_ref();
    let text = fs::read_to_string(path).map_err(io_error(path))?;
    parse_table(&text, path)
}

/// Parses the text of a series table (errors name the file as `<string>`).
pub fn parse_csv(text: &str) -> Result<SeriesTable> {
    parse_table(text, Path::new("<string>"))
}

fn parse_table(text: &str, path: &Path) -> Result<SeriesTable> {
    let error = |line: usize, reason: String| OutputError::Parse {
        path: path.to_owned(),
        line,
        reason,
    };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (_, header) = lines.next().ok_or_else(|| error(1, "no header".into()))?;
    let names: Vec<String> = header.split(',').map(|n| n.trim().to_owned()).collect();
    if names.iter().any(String::is_empty) {
        return Err(error(1, "empty column name".into()));
    }
    let mut columns = vec![Vec::new(); names.len()];
    for (line, text) in lines {
        if text.trim().is_empty() {
            continue;
        }
        let words: Vec<&str> = text.split(',').collect();
        if words.len() != names.len() {
            let reason = format!(
                "{} values, the header has {} columns",
                words.len(),
                names.len()
            );
            return Err(error(line, reason));
        }
        for ((word, column), name) in words.iter().zip(&mut columns).zip(&names) {
            let value = word
                .trim()
                .parse::<f64>()
                .map_err(|_| error(line, format!("column `{name}`: `{word}` is not a number")))?;
            column.push(value);
        }
    }
    Ok(SeriesTable { names, columns })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::test_dir;

    #[test]
    fn round_trip_is_exact() {
        let dir = test_dir("csv");
        let path = dir.join("series.csv");
        let rows = [
            [0.0, -0.0, 1.0, 0.1],
            [-2.5e-12, 1e-300, 5e-324, f64::NAN],
            [f64::MAX, -f64::MIN_POSITIVE, 1.0 / 3.0, f64::NEG_INFINITY],
            [123456.789, 1e15, -7.0, 0.30000000000000004],
        ];
        let mut w = CsvWriter::create(&path, &["t", "t_real", "slide_distance", "index"]).unwrap();
        for row in &rows {
            w.write_row(row).unwrap();
        }
        // Rows are on disk before the writer is dropped.
        let table = read_csv(&path).unwrap();
        assert_eq!(table.names, ["t", "t_real", "slide_distance", "index"]);
        assert_eq!(table.rows(), 4);
        for (j, column) in table.columns.iter().enumerate() {
            for (i, &v) in column.iter().enumerate() {
                let expected: f64 = rows[i][j];
                assert!(
                    v.to_bits() == expected.to_bits() || (v.is_nan() && expected.is_nan()),
                    "row {i} column {j}: {v:e} != {expected:e}"
                );
            }
        }
        assert_eq!(table.column("slide_distance").unwrap()[2], 1.0 / 3.0);
        assert!(table.column("missing").is_none());
        let text = fs::read_to_string(&path).unwrap();
        assert_eq!(
            text.lines().nth(2).unwrap(),
            "-2.5e-12,1e-300,5e-324,NaN",
            "shortest round-trip text"
        );
        drop(w);
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            text,
            "deterministic bytes"
        );
    }

    #[test]
    fn wrong_row_length_is_an_error() {
        let path = test_dir("csv-row").join("s.csv");
        let mut w = CsvWriter::create(&path, &["t", "x"]).unwrap();
        let err = w.write_row(&[1.0]).unwrap_err();
        assert!(matches!(
            err,
            OutputError::RowLength {
                len: 1,
                columns: 2,
                ..
            }
        ));
        assert!(err.to_string().contains("s.csv"), "{err}");
        assert!(w.write_row(&[1.0, 2.0, 3.0]).is_err());
        w.write_row(&[1.0, 2.0]).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "t,x\n1,2\n");
    }

    #[test]
    fn bad_column_names_are_errors() {
        let path = test_dir("csv-names").join("s.csv");
        for bad in [&["t", "t"][..], &[""], &["a,b"], &[" t"], &["x\n"], &[]] {
            let err = CsvWriter::create(&path, bad).unwrap_err();
            assert!(matches!(
                err,
                OutputError::InvalidName { what: "column", .. }
            ));
        }
    }

    #[test]
    fn parse_errors_name_line_and_column() {
        let err = parse_csv("t,x\n1,2\n3\n").unwrap_err().to_string();
        assert_eq!(err, "<string>, line 3: 1 values, the header has 2 columns");
        let err = parse_csv("t,x\n1,abc\n").unwrap_err().to_string();
        assert_eq!(err, "<string>, line 2: column `x`: `abc` is not a number");
        assert!(parse_csv("").is_err());
        let table = parse_csv("t, x\r\n1, -inf\r\n\r\n").unwrap();
        assert_eq!(table.names, ["t", "x"]);
        assert_eq!(table.columns, [vec![1.0], vec![f64::NEG_INFINITY]]);
        let err = read_csv(test_dir("csv-missing").join("none.csv")).unwrap_err();
        assert!(err.to_string().contains("none.csv"));
    }
}
