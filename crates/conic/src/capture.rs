//! Programs as files: a serialisable form of a [`Problem`], and a capture of the programs a
//! process solves.
//!
//! [`ProgramFile`] holds a program's blocks, cones and entries; [`ProgramFile::into_problem`]
//! rebuilds it through the [`ProblemBuilder`], so a file is checked as any program is.
//! [`capture_every`] makes [`solve`](crate::solve) write every N-th program it is given to a
//! folder as JSON (`program-000001.json`, …), for replaying a run's programs on both
//! backends. The capture is process-wide and off unless asked for; with parallel solves the
//! numbering follows the order in which solves begin.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use crate::builder::ConeKind;
use crate::{ConicError, Problem, ProblemBuilder};

/// The cone of a constraint block in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ConeFile {
    /// Equality rows.
    Zero {
        /// Rows.
        rows: usize,
    },
    /// Nonnegative rows.
    Nonnegative {
        /// Rows.
        rows: usize,
    },
    /// `count` second-order cones of dimension `dim`.
    SecondOrder {
        /// Dimension of each cone.
        dim: usize,
        /// Number of cones.
        count: usize,
    },
}

/// A program as data: blocks in order, `P`'s upper triangle and `A` as (row, column, value)
/// triplets in global indices, `c`, `b`, and the points attached to equality rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProgramFile {
    /// Variable blocks: name and length.
    pub variables: Vec<(String, usize)>,
    /// Constraint blocks: name and cone.
    pub constraints: Vec<(String, ConeFile)>,
    /// Upper triangle of `P`.
    pub p: Vec<(usize, usize, f64)>,
    /// Entries of `A`.
    pub a: Vec<(usize, usize, f64)>,
    /// The linear cost.
    pub c: Vec<f64>,
    /// The right-hand side.
    pub b: Vec<f64>,
    /// Points of equality rows (global row, point).
    #[serde(default)]
    pub row_coordinates: Vec<(usize, [f64; 2])>,
}

impl Problem {
    /// This program as data.
    pub fn to_file(&self) -> ProgramFile {
        let triplets = |m: &clarabel::algebra::CscMatrix<f64>| {
            let mut t = Vec::with_capacity(m.nzval.len());
            for j in 0..m.n {
                for k in m.colptr[j]..m.colptr[j + 1] {
                    t.push((m.rowval[k], j, m.nzval[k]));
                }
            }
            t
        };
        ProgramFile {
            variables: self
                .vars
                .iter()
                .map(|v| (v.name.clone(), v.handle.len))
                .collect(),
            constraints: self
                .cons
                .iter()
                .map(|c| {
                    let cone = match c.handle.kind {
                        ConeKind::Zero => ConeFile::Zero { rows: c.handle.len },
                        ConeKind::Nonnegative => ConeFile::Nonnegative { rows: c.handle.len },
                        ConeKind::SecondOrder { dim, count } => {
                            ConeFile::SecondOrder { dim, count }
                        }
                    };
                    (c.name.clone(), cone)
                })
                .collect(),
            p: triplets(&self.p),
            a: triplets(&self.a),
            c: self.c.clone(),
            b: self.b.clone(),
            row_coordinates: self.row_coords.clone(),
        }
    }
}

impl ProgramFile {
    /// Rebuilds the program; every entry is checked as the builder checks it.
    pub fn into_problem(self) -> Result<Problem, ConicError> {
        let mut pb = ProblemBuilder::new();
        let mut vars = Vec::new();
        for (name, len) in &self.variables {
            vars.push(pb.add_variables(name, *len)?);
        }
        let mut cons = Vec::new();
        for (name, cone) in &self.constraints {
            cons.push(match *cone {
                ConeFile::Zero { rows } => pb.add_equalities(name, rows)?,
                ConeFile::Nonnegative { rows } => pb.add_nonnegatives(name, rows)?,
                ConeFile::SecondOrder { dim, count } => {
                    pb.add_second_order_cones(name, dim, count)?
                }
            });
        }
        let var_of = |j: usize| -> Result<(crate::VarBlock, usize), ConicError> {
            vars.iter()
                .find(|v| v.range().contains(&j))
                .map(|v| (*v, j - v.start()))
                .ok_or_else(|| ConicError::BadBlock {
                    block: "variables".into(),
                    reason: format!("column {j} lies in no variable block"),
                })
        };
        let con_of = |r: usize| -> Result<(crate::ConBlock, usize), ConicError> {
            cons.iter()
                .find(|c| c.range().contains(&r))
                .map(|c| (*c, r - c.start()))
                .ok_or_else(|| ConicError::BadBlock {
                    block: "constraints".into(),
                    reason: format!("row {r} lies in no constraint block"),
                })
        };
        for &(i, j, v) in &self.p {
            let (vi, li) = var_of(i)?;
            let (vj, lj) = var_of(j)?;
            if i == j {
                pb.add_quadratic(vi, li, vj, lj, v)?;
            } else {
                pb.add_quadratic_pair(vi, li, vj, lj, v)?;
            }
        }
        for &(r, j, v) in &self.a {
            let (c, lr) = con_of(r)?;
            let (vj, lj) = var_of(j)?;
            pb.add_coefficient(c, lr, vj, lj, v)?;
        }
        for (j, &v) in self.c.iter().enumerate() {
            let (vj, lj) = var_of(j)?;
            pb.add_linear(vj, lj, v)?;
        }
        for (r, &v) in self.b.iter().enumerate() {
            let (c, lr) = con_of(r)?;
            pb.add_rhs(c, lr, v)?;
        }
        for &(r, point) in &self.row_coordinates {
            let (c, lr) = con_of(r)?;
            pb.set_row_coordinates(c, lr, point)?;
        }
        pb.build()
    }
}

struct Capture {
    dir: PathBuf,
    every: u64,
    seen: u64,
}

static CAPTURE: Mutex<Option<Capture>> = Mutex::new(None);

/// Makes [`solve`](crate::solve) write every `every`-th program it is given (the first, the
/// `every + 1`-th, …) to `dir` as `program-NNNNNN.json`; `every = 0` stops the capture.
/// The folder is created if needed.
pub fn capture_every(dir: impl AsRef<Path>, every: u64) -> std::io::Result<()> {
    let dir = dir.as_ref().to_path_buf();
    if every > 0 {
        std::fs::create_dir_all(&dir)?;
    }
    let mut cap = CAPTURE.lock().unwrap_or_else(|e| e.into_inner());
    *cap = (every > 0).then_some(Capture {
        dir,
        every,
        seen: 0,
    });
    Ok(())
}

/// Writes `problem` if the capture asks for it. A failure to write is reported on standard
/// error once and ends the capture: it must not stop a run.
pub(crate) fn maybe_capture(problem: &Problem) {
    let mut cap = CAPTURE.lock().unwrap_or_else(|e| e.into_inner());
    let Some(c) = cap.as_mut() else { return };
    c.seen += 1;
    if (c.seen - 1) % c.every != 0 {
        return;
    }
    let path = c.dir.join(format!("program-{:06}.json", c.seen));
    let result = std::fs::File::create(&path).and_then(|f| {
        serde_json::to_writer(std::io::BufWriter::new(f), &problem.to_file())
            .map_err(std::io::Error::other)
    });
    if let Err(e) = result {
        eprintln!(
            "talus-conic: capturing programs stopped: {}: {e}",
            path.display()
        );
        *cap = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Settings, solve};

    #[test]
    fn a_program_survives_its_file() {
        let mut pb = ProblemBuilder::new();
        let x = pb.add_variables("x", 2).unwrap();
        let y = pb.add_variables("y", 1).unwrap();
        pb.add_quadratic_pair(x, 0, x, 1, 0.5).unwrap();
        pb.add_quadratic(x, 0, x, 0, 2.0).unwrap();
        pb.add_quadratic(y, 0, y, 0, 1.0).unwrap();
        pb.add_linear_block(x, &[1.0, -1.0]).unwrap();
        let eq = pb.add_equalities("eq", 1).unwrap();
        pb.add_row(eq, 0, &[(x, 0, 1.0), (y, 0, 1.0)], 1.0).unwrap();
        pb.set_row_coordinates(eq, 0, [3.0, 4.0]).unwrap();
        let ball = pb.add_second_order_cone("ball", 3).unwrap();
        pb.add_rhs(ball, 0, 2.0).unwrap();
        pb.add_coefficient(ball, 1, x, 0, -1.0).unwrap();
        pb.add_coefficient(ball, 2, x, 1, -1.0).unwrap();
        let problem = pb.build().unwrap();
        let file = problem.to_file();
        let json = serde_json::to_string(&file).unwrap();
        let back: ProgramFile = serde_json::from_str(&json).unwrap();
        let again = back.into_problem().unwrap();
        assert!(problem.same_structure(&again));
        assert_eq!(again.to_file(), file);
        let (s1, s2) = (
            solve(&problem, &Settings::default()).unwrap(),
            solve(&again, &Settings::default()).unwrap(),
        );
        assert_eq!(s1.x, s2.x);
    }
}
