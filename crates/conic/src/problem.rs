//! An assembled program, ready for Clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

use crate::builder::{ConBlock, ConMeta, ConeKind, VarBlock, VarMeta};
use crate::csc::Csc;

/// A borrowed sparse matrix in compressed sparse column form: rows sorted and unique within
/// each column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CscRef<'a> {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// Column pointers: column `j` is entries `colptr[j]..colptr[j + 1]`.
    pub colptr: &'a [usize],
    /// Row of each entry.
    pub rowval: &'a [usize],
    /// Value of each entry.
    pub nzval: &'a [f64],
}

impl CscRef<'_> {
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.nzval.len()
    }

    /// `y += M x` for this matrix `M`.
    ///
    /// # Panics
    /// If `x.len() != ncols` or `y.len() != nrows`.
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.ncols, "x has the wrong length");
        assert_eq!(y.len(), self.nrows, "y has the wrong length");
        for j in 0..self.ncols {
            let xj = x[j];
            for k in self.colptr[j]..self.colptr[j + 1] {
                y[self.rowval[k]] += self.nzval[k] * xj;
            }
        }
    }

    /// `y += Mᵀ x` for this matrix `M`.
    ///
    /// # Panics
    /// If `x.len() != nrows` or `y.len() != ncols`.
    pub fn mul_transpose_add(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.nrows, "x has the wrong length");
        assert_eq!(y.len(), self.ncols, "y has the wrong length");
        for j in 0..self.ncols {
            let mut acc = 0.0;
            for k in self.colptr[j]..self.colptr[j + 1] {
                acc += self.nzval[k] * x[self.rowval[k]];
            }
            y[j] += acc;
        }
    }
}

/// Sizes of an assembled program, e.g. to check that a scene without an effect pays nothing
/// for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ProblemCounts {
    /// Number of variables `n`.
    pub variables: usize,
    /// Number of rows `m` (all cones).
    pub rows: usize,
    /// Rows in zero cones (equalities).
    pub zero_rows: usize,
    /// Rows in nonnegative cones.
    pub nonnegative_rows: usize,
    /// Number of second-order cones.
    pub second_order_cones: usize,
    /// Rows in second-order cones.
    pub second_order_rows: usize,
    /// Stored entries of `A` (duplicates summed).
    pub a_nnz: usize,
    /// Stored entries of the upper triangle of `P` (duplicates summed).
    pub p_nnz: usize,
}

/// An assembled second-order cone program `min ½xᵀPx + cᵀx s.t. Ax + s = b, s ∈ K`, made by
/// [`ProblemBuilder::build`](crate::ProblemBuilder::build). Immutable; solve it with
/// [`solve`](crate::solve) or a [`Solver`](crate::Solver).
#[derive(Debug, Clone)]
pub struct Problem {
    /// Upper triangle of `P`.
    pub(crate) p: CscMatrix<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) a: CscMatrix<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) cones: Vec<SupportedConeT<f64>>,
    pub(crate) vars: Vec<VarMeta>,
    pub(crate) cons: Vec<ConMeta>,
    /// Points attached to equality rows (global row, point), in the order given.
    pub(crate) row_coords: Vec<(usize, [f64; 2])>,
}

impl Problem {
    /// Number of variables `n`.
    pub fn num_variables(&self) -> usize {
        self.c.len()
    }

    /// Number of constraint rows `m`.
    pub fn num_rows(&self) -> usize {
        self.b.len()
    }

    /// The upper triangle of `P` (diagonal included), `n × n`.
    pub fn p(&self) -> CscRef<'_> {
        csc_ref(&self.p)
    }

    /// The constraint matrix `A`, `m × n`.
    pub fn a(&self) -> CscRef<'_> {
        csc_ref(&self.a)
    }

    /// The linear cost `c`, length `n`.
    pub fn c(&self) -> &[f64] {
        &self.c
    }

    /// The right-hand side `b`, length `m`.
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// The objective `½ xᵀ P x + cᵀ x` at `x`.
    ///
    /// # Panics
    /// If `x.len()` is not the number of variables.
    pub fn objective(&self, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.num_variables(), "x has the wrong length");
        let mut quad = 0.0;
        for j in 0..self.p.n {
            for k in self.p.colptr[j]..self.p.colptr[j + 1] {
                let i = self.p.rowval[k];
                let w = if i == j { 0.5 } else { 1.0 };
                quad += w * self.p.nzval[k] * x[i] * x[j];
            }
        }
        quad + self.c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>()
    }

    /// The variable blocks, in order of creation.
    pub fn var_blocks(&self) -> impl ExactSizeIterator<Item = VarBlock> + '_ {
        self.vars.iter().map(|m| m.handle)
    }

    /// The constraint blocks, in row order.
    pub fn con_blocks(&self) -> impl ExactSizeIterator<Item = ConBlock> + '_ {
        self.cons.iter().map(|m| m.handle)
    }

    /// The variable block named `name`.
    pub fn var_block(&self, name: &str) -> Option<VarBlock> {
        self.vars.iter().find(|m| m.name == name).map(|m| m.handle)
    }

    /// The constraint block named `name`.
    pub fn con_block(&self, name: &str) -> Option<ConBlock> {
        self.cons.iter().find(|m| m.name == name).map(|m| m.handle)
    }

    /// The name of a variable block of this problem, `None` for a foreign handle.
    pub fn var_block_name(&self, v: VarBlock) -> Option<&str> {
        self.vars
            .get(v.id)
            .filter(|m| m.handle == v)
            .map(|m| m.name.as_str())
    }

    /// The name of a constraint block of this problem, `None` for a foreign handle.
    pub fn con_block_name(&self, c: ConBlock) -> Option<&str> {
        self.cons
            .get(c.id)
            .filter(|m| m.handle == c)
            .map(|m| m.name.as_str())
    }

    /// The point of every equality row, in row order, when each has one (the last given
    /// wins); `None` otherwise.
    pub(crate) fn eq_coordinates(&self) -> Option<Vec<[f64; 2]>> {
        if self.row_coords.is_empty() {
            return None;
        }
        let mut by_row: Vec<Option<[f64; 2]>> = vec![None; self.b.len()];
        for &(r, p) in &self.row_coords {
            by_row[r] = Some(p);
        }
        let mut out = Vec::new();
        let mut row = 0;
        for meta in &self.cons {
            let len = meta.handle.len;
            if meta.handle.kind == ConeKind::Zero {
                for r in row..row + len {
                    out.push(by_row[r]?);
                }
            }
            row += len;
        }
        Some(out)
    }

    /// Sizes of the program.
    pub fn counts(&self) -> ProblemCounts {
        let mut counts = ProblemCounts {
            variables: self.num_variables(),
            rows: self.num_rows(),
            a_nnz: self.a.nzval.len(),
            p_nnz: self.p.nzval.len(),
            ..ProblemCounts::default()
        };
        for meta in &self.cons {
            match meta.handle.kind {
                ConeKind::Zero => counts.zero_rows += meta.handle.len,
                ConeKind::Nonnegative => counts.nonnegative_rows += meta.handle.len,
                ConeKind::SecondOrder { count, .. } => {
                    counts.second_order_cones += count;
                    counts.second_order_rows += meta.handle.len;
                }
            }
        }
        counts
    }

    /// Whether `other` has the same blocks, cones and sparsity patterns of `P` and `A`, so
    /// that a [`Solver`](crate::Solver) set up for one can take the other's values.
    pub fn same_structure(&self, other: &Problem) -> bool {
        self.vars == other.vars
            && self.cons == other.cons
            && same_pattern(&self.p, &other.p)
            && same_pattern(&self.a, &other.a)
    }
}

fn same_pattern(x: &CscMatrix<f64>, y: &CscMatrix<f64>) -> bool {
    x.m == y.m && x.n == y.n && x.colptr == y.colptr && x.rowval == y.rowval
}

/// Moves an assembled matrix into Clarabel's type (no copy).
pub(crate) fn into_clarabel(m: Csc) -> CscMatrix<f64> {
    CscMatrix::new(m.nrows, m.ncols, m.colptr, m.rowval, m.nzval)
}

fn csc_ref(m: &CscMatrix<f64>) -> CscRef<'_> {
    CscRef {
        nrows: m.m,
        ncols: m.n,
        colptr: &m.colptr,
        rowval: &m.rowval,
        nzval: &m.nzval,
    }
}
