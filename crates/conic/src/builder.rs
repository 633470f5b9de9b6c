//! The problem builder: named variable blocks, constraint blocks with one cone kind each,
//! sparse affine rows and a sparse quadratic objective, gathered as triplets.

use std::ops::Range;

use clarabel::solver::SupportedConeT;

use crate::ConicError;
use crate::csc::{symmetric_upper_csc, triplets_to_csc};
use crate::problem::{Problem, into_clarabel};

/// Handle to a block of variables: the columns `start..start + len` of the program.
///
/// Obtained from [`ProblemBuilder::add_variables`]; valid for that builder, the
/// [`Problem`] it builds and the [`Solution`](crate::Solution)s of that problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VarBlock {
    pub(crate) id: usize,
    pub(crate) start: usize,
    pub(crate) len: usize,
}

impl VarBlock {
    /// The block's number, in order of creation.
    pub fn id(&self) -> usize {
        self.id
    }

    /// The block's first global variable index.
    pub fn start(&self) -> usize {
        self.start
    }

    /// Number of variables in the block (at least 1).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: blocks are never empty. Present for API symmetry with `len`.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The block's global variable indices (its slice of `x`).
    pub fn range(&self) -> Range<usize> {
        self.start..self.start + self.len
    }
}

/// The cone of a constraint block.
///
/// Rows are Clarabel's: `A x + s = b` with `s ∈ K`, i.e. the block constrains the
/// *slack* `s = b − A x` of its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConeKind {
    /// `s = 0`: equality rows `A x = b`.
    Zero,
    /// `s ≥ 0` elementwise: rows `A x ≤ b`.
    Nonnegative,
    /// `count` consecutive second-order cones of dimension `dim` each: for every cone, with
    /// `s = (t, u) ∈ ℝ × ℝ^{dim−1}`, `t ≥ ‖u‖₂` (paper eq. A2). The first row of each cone
    /// is its `t`.
    SecondOrder {
        /// Dimension of each cone (at least 2).
        dim: usize,
        /// Number of cones (at least 1).
        count: usize,
    },
}

/// Handle to a block of constraint rows: the rows `start..start + len` of `A`, `b`, `s`, `z`.
///
/// Obtained from [`ProblemBuilder::add_equalities`] and its siblings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConBlock {
    pub(crate) id: usize,
    pub(crate) start: usize,
    pub(crate) len: usize,
    pub(crate) kind: ConeKind,
}

impl ConBlock {
    /// The block's number, in order of creation.
    pub fn id(&self) -> usize {
        self.id
    }

    /// The block's first global row.
    pub fn start(&self) -> usize {
        self.start
    }

    /// Number of rows in the block (at least 1).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: blocks are never empty. Present for API symmetry with `len`.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The block's global rows (its slice of `b`, `s` and `z`).
    pub fn range(&self) -> Range<usize> {
        self.start..self.start + self.len
    }

    /// The block's cone.
    pub fn kind(&self) -> ConeKind {
        self.kind
    }
}

/// Name and extent of a variable block.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct VarMeta {
    pub name: String,
    pub handle: VarBlock,
}

/// Name and extent of a constraint block.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ConMeta {
    pub name: String,
    pub handle: ConBlock,
}

/// Gathers a second-order cone program in Clarabel's standard form:
///
/// ```text
/// minimise    ½ xᵀ P x + cᵀ x
/// subject to  A x + s = b,   s ∈ K = K₁ × K₂ × …
/// ```
///
/// Its optimality (KKT) conditions, which fix the sign of
/// every dual, are
///
/// ```text
/// P x + c + Aᵀ z = 0,   A x + s = b,   s ∈ K,   z ∈ K*,   sᵀ z = 0
/// ```
///
/// (all cones used here are self-dual, `K* = K`). So `z` is the multiplier of the
/// Lagrangian `L = f(x) + zᵀ(A x − b)`, and by the envelope theorem `z = −∂f*/∂b`: raising
/// `b` by `δ` changes the optimal objective `f*` by `−zᵀδ`. **Equality duals have that
/// sign**: minimise `½x²` subject to `x = b` gives `x = b` and `z = −b` (pinned by a test).
/// Inequality duals are `z ≥ 0` and second-order duals lie in the cone.
///
/// Variables come in named blocks ([`add_variables`](Self::add_variables)), rows in named
/// constraint blocks of one cone kind each ([`add_equalities`](Self::add_equalities),
/// [`add_nonnegatives`](Self::add_nonnegatives),
/// [`add_second_order_cones`](Self::add_second_order_cones)); the order of the constraint
/// blocks is the order of the rows. Every index is local to its block: row `r` of a
/// constraint block, variable `i` of a variable block.
///
/// **Everything sums.** `P`, `c`, `A` and `b` start at zero and every `add_*` call adds to
/// them, so duplicates sum; entries are kept even when they are (or sum to) zero, so the
/// sparsity pattern depends only on which positions were touched, never on the values.
///
/// **`P` is given as a full matrix.** [`add_quadratic`](Self::add_quadratic) adds to one
/// entry `P[i][j]`; an off-diagonal entry needs its mirror `P[j][i]` too, and the summed
/// matrix must be symmetric (checked by [`build`](Self::build), to 1e-12 relative).
/// [`add_quadratic_pair`](Self::add_quadratic_pair) adds a mirrored pair in one call and
/// [`add_quadratic_dense`](Self::add_quadratic_dense) a dense symmetric block. `P` must also
/// be positive semidefinite; that is not checked (Clarabel's result would be meaningless).
///
/// Every call checks its input at once (handles, indices, lengths, finiteness) and returns
/// an error naming the block and index; nothing is added by a failing call.
///
/// [`build`](Self::build) assembles `P` (upper triangle) and `A` in compressed sparse column
/// form in `O(nnz + n + m)` time when columns hold a bounded number of entries (as in
/// finite-element programs), `O(nnz log nnz)` at worst: about 70 ms for 1.1 M entries of `A`
/// and 0.27 M of `P` in a release build.
#[derive(Debug, Clone, Default)]
pub struct ProblemBuilder {
    vars: Vec<VarMeta>,
    cons: Vec<ConMeta>,
    n: usize,
    m: usize,
    c: Vec<f64>,
    b: Vec<f64>,
    a_rows: Vec<usize>,
    a_cols: Vec<usize>,
    a_vals: Vec<f64>,
    p_rows: Vec<usize>,
    p_cols: Vec<usize>,
    p_vals: Vec<f64>,
    row_coords: Vec<(usize, [f64; 2])>,
}

impl ProblemBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty builder with room for `a_entries` entries of `A` and `p_entries` of `P`.
    pub fn with_capacity(a_entries: usize, p_entries: usize) -> Self {
        let mut b = Self::new();
        b.reserve(a_entries, p_entries);
        b
    }

    /// Reserves room for `a_entries` more entries of `A` and `p_entries` more of `P`.
    pub fn reserve(&mut self, a_entries: usize, p_entries: usize) {
        self.a_rows.reserve(a_entries);
        self.a_cols.reserve(a_entries);
        self.a_vals.reserve(a_entries);
        self.p_rows.reserve(p_entries);
        self.p_cols.reserve(p_entries);
        self.p_vals.reserve(p_entries);
    }

    /// Number of variables declared so far.
    pub fn num_variables(&self) -> usize {
        self.n
    }

    /// Number of constraint rows declared so far.
    pub fn num_rows(&self) -> usize {
        self.m
    }

    /// Entries of `A` added so far (before duplicates are summed).
    pub fn num_a_entries(&self) -> usize {
        self.a_vals.len()
    }

    /// Entries of `P` added so far (before duplicates are summed).
    pub fn num_p_entries(&self) -> usize {
        self.p_vals.len()
    }

    /// Declares a block of `len ≥ 1` variables named `name` (unique among variable blocks).
    pub fn add_variables(&mut self, name: &str, len: usize) -> Result<VarBlock, ConicError> {
        if len == 0 {
            return Err(ConicError::BadBlock {
                block: name.to_owned(),
                reason: "a variable block needs at least one variable".into(),
            });
        }
        if self.vars.iter().any(|v| v.name == name) {
            return Err(ConicError::DuplicateName {
                kind: "variable",
                name: name.to_owned(),
            });
        }
        let handle = VarBlock {
            id: self.vars.len(),
            start: self.n,
            len,
        };
        self.vars.push(VarMeta {
            name: name.to_owned(),
            handle,
        });
        self.n += len;
        self.c.resize(self.n, 0.0);
        Ok(handle)
    }

    /// Declares `rows ≥ 1` equality rows `A x = b` (Clarabel's zero cone).
    pub fn add_equalities(&mut self, name: &str, rows: usize) -> Result<ConBlock, ConicError> {
        if rows == 0 {
            return Err(ConicError::BadBlock {
                block: name.to_owned(),
                reason: "an equality block needs at least one row (cone dimension ≥ 1)".into(),
            });
        }
        self.add_con_block(name, rows, ConeKind::Zero)
    }

    /// Declares `rows ≥ 1` inequality rows `A x ≤ b` (the nonnegative cone on `b − A x`).
    pub fn add_nonnegatives(&mut self, name: &str, rows: usize) -> Result<ConBlock, ConicError> {
        if rows == 0 {
            return Err(ConicError::BadBlock {
                block: name.to_owned(),
                reason: "a nonnegative block needs at least one row (cone dimension ≥ 1)".into(),
            });
        }
        self.add_con_block(name, rows, ConeKind::Nonnegative)
    }

    /// Declares `count ≥ 1` second-order cones of dimension `dim ≥ 2` each, `dim · count`
    /// rows: cone `k` is rows `k·dim .. (k+1)·dim` of the block, its first row the `t` of
    /// `t ≥ ‖u‖` on the slack `s = b − A x`. The argument order is that of
    /// [`ConeKind::SecondOrder`]: dimension first (`add_second_order_cones("yield", 3, n)`
    /// is `n` cones of dimension 3).
    pub fn add_second_order_cones(
        &mut self,
        name: &str,
        dim: usize,
        count: usize,
    ) -> Result<ConBlock, ConicError> {
        if dim < 2 {
            return Err(ConicError::BadBlock {
                block: name.to_owned(),
                reason: format!("a second-order cone needs dimension ≥ 2, got {dim}"),
            });
        }
        if count == 0 {
            return Err(ConicError::BadBlock {
                block: name.to_owned(),
                reason: "a second-order block needs at least one cone".into(),
            });
        }
        let rows = count.checked_mul(dim).ok_or_else(|| ConicError::BadBlock {
            block: name.to_owned(),
            reason: format!("{count} cones of dimension {dim} overflow the row count"),
        })?;
        self.add_con_block(name, rows, ConeKind::SecondOrder { dim, count })
    }

    /// Declares one second-order cone of dimension `dim ≥ 2`.
    pub fn add_second_order_cone(
        &mut self,
        name: &str,
        dim: usize,
    ) -> Result<ConBlock, ConicError> {
        self.add_second_order_cones(name, dim, 1)
    }

    fn add_con_block(
        &mut self,
        name: &str,
        rows: usize,
        kind: ConeKind,
    ) -> Result<ConBlock, ConicError> {
        if self.cons.iter().any(|c| c.name == name) {
            return Err(ConicError::DuplicateName {
                kind: "constraint",
                name: name.to_owned(),
            });
        }
        let handle = ConBlock {
            id: self.cons.len(),
            start: self.m,
            len: rows,
            kind,
        };
        self.cons.push(ConMeta {
            name: name.to_owned(),
            handle,
        });
        self.m += rows;
        self.b.resize(self.m, 0.0);
        Ok(handle)
    }

    fn var_meta(&self, v: VarBlock) -> Result<&VarMeta, ConicError> {
        match self.vars.get(v.id) {
            Some(meta) if meta.handle == v => Ok(meta),
            _ => Err(ConicError::ForeignHandle {
                kind: "variable",
                id: v.id,
            }),
        }
    }

    fn con_meta(&self, c: ConBlock) -> Result<&ConMeta, ConicError> {
        match self.cons.get(c.id) {
            Some(meta) if meta.handle == c => Ok(meta),
            _ => Err(ConicError::ForeignHandle {
                kind: "constraint",
                id: c.id,
            }),
        }
    }

    /// Global column of variable `i` of block `v`, checked.
    fn col(&self, v: VarBlock, i: usize) -> Result<usize, ConicError> {
        let meta = self.var_meta(v)?;
        if i >= v.len {
            return Err(ConicError::IndexOutOfRange {
                what: "variable",
                block: meta.name.clone(),
                index: i,
                len: v.len,
            });
        }
        Ok(v.start + i)
    }

    /// Global row of row `r` of block `c`, checked.
    fn row(&self, c: ConBlock, r: usize) -> Result<usize, ConicError> {
        let meta = self.con_meta(c)?;
        if r >= c.len {
            return Err(ConicError::IndexOutOfRange {
                what: "row",
                block: meta.name.clone(),
                index: r,
                len: c.len,
            });
        }
        Ok(c.start + r)
    }

    fn var_name(&self, v: VarBlock) -> &str {
        &self.vars[v.id].name
    }

    fn con_name(&self, c: ConBlock) -> &str {
        &self.cons[c.id].name
    }

    /// Adds `value` to the linear cost `c` of variable `i` of block `v`.
    pub fn add_linear(&mut self, v: VarBlock, i: usize, value: f64) -> Result<(), ConicError> {
        let col = self.col(v, i)?;
        if !value.is_finite() {
            return Err(ConicError::NonFinite {
                what: "c",
                location: format!("variable {i} of `{}`", self.var_name(v)),
                value,
            });
        }
        self.c[col] += value;
        Ok(())
    }

    /// Adds `values` (one per variable of block `v`) to the linear cost `c`.
    pub fn add_linear_block(&mut self, v: VarBlock, values: &[f64]) -> Result<(), ConicError> {
        self.var_meta(v)?;
        if values.len() != v.len {
            return Err(ConicError::DimensionMismatch {
                what: format!("linear cost of block `{}`", self.var_name(v)),
                expected: v.len,
                got: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            return Err(ConicError::NonFinite {
                what: "c",
                location: format!("variable {i} of `{}`", self.var_name(v)),
                value: values[i],
            });
        }
        for (ci, &x) in self.c[v.range()].iter_mut().zip(values) {
            *ci += x;
        }
        Ok(())
    }

    fn check_p_value(
        &self,
        vr: VarBlock,
        i: usize,
        vc: VarBlock,
        j: usize,
        value: f64,
    ) -> Result<(), ConicError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ConicError::NonFinite {
                what: "P",
                location: format!(
                    "(variable {i} of `{}`, variable {j} of `{}`)",
                    self.var_name(vr),
                    self.var_name(vc)
                ),
                value,
            })
        }
    }

    /// Adds `value` to the single entry `P[row][col]` of the full matrix, where `row` is
    /// variable `i` of block `vr` and `col` variable `j` of block `vc`. An off-diagonal
    /// entry needs its mirror (see [`add_quadratic_pair`](Self::add_quadratic_pair)).
    pub fn add_quadratic(
        &mut self,
        vr: VarBlock,
        i: usize,
        vc: VarBlock,
        j: usize,
        value: f64,
    ) -> Result<(), ConicError> {
        let r = self.col(vr, i)?;
        let c = self.col(vc, j)?;
        self.check_p_value(vr, i, vc, j, value)?;
        self.p_rows.push(r);
        self.p_cols.push(c);
        self.p_vals.push(value);
        Ok(())
    }

    /// Adds `value` to both `P[row][col]` and `P[col][row]` (once if they are the same
    /// diagonal entry). The objective gains `value · x_row · x_col` for an off-diagonal pair
    /// and `½ value · x_row²` for a diagonal entry.
    pub fn add_quadratic_pair(
        &mut self,
        vr: VarBlock,
        i: usize,
        vc: VarBlock,
        j: usize,
        value: f64,
    ) -> Result<(), ConicError> {
        let r = self.col(vr, i)?;
        let c = self.col(vc, j)?;
        self.check_p_value(vr, i, vc, j, value)?;
        self.p_rows.push(r);
        self.p_cols.push(c);
        self.p_vals.push(value);
        if r != c {
            self.p_rows.push(c);
            self.p_cols.push(r);
            self.p_vals.push(value);
        }
        Ok(())
    }

    /// Adds a dense `k × k` block to `P`: `values` is row-major, full (both triangles),
    /// `values[a·k + b]` added to `P[idx[a]][idx[b]]` with `idx[a]` variable `indices[a]` of
    /// block `v`. All `k²` entries are stored, zeros included. Typical use: one 3 × 3
    /// compliance block per particle.
    pub fn add_quadratic_dense(
        &mut self,
        v: VarBlock,
        indices: &[usize],
        values: &[f64],
    ) -> Result<(), ConicError> {
        let k = indices.len();
        self.var_meta(v)?;
        if values.len() != k * k {
            return Err(ConicError::DimensionMismatch {
                what: format!(
                    "dense quadratic block of `{}` with {k} indices (k² values)",
                    self.var_name(v)
                ),
                expected: k * k,
                got: values.len(),
            });
        }
        for &i in indices {
            self.col(v, i)?;
        }
        for a in 0..k {
            for b in 0..k {
                self.check_p_value(v, indices[a], v, indices[b], values[a * k + b])?;
            }
        }
        self.p_rows.reserve(k * k);
        self.p_cols.reserve(k * k);
        self.p_vals.reserve(k * k);
        for a in 0..k {
            for b in 0..k {
                self.p_rows.push(v.start + indices[a]);
                self.p_cols.push(v.start + indices[b]);
                self.p_vals.push(values[a * k + b]);
            }
        }
        Ok(())
    }

    /// Adds `value` to `A[row][col]`, `row` being row `r` of constraint block `con` and `col`
    /// variable `i` of block `v`.
    pub fn add_coefficient(
        &mut self,
        con: ConBlock,
        r: usize,
        v: VarBlock,
        i: usize,
        value: f64,
    ) -> Result<(), ConicError> {
        let row = self.row(con, r)?;
        let col = self.col(v, i)?;
        if !value.is_finite() {
            return Err(ConicError::NonFinite {
                what: "A",
                location: format!(
                    "row {r} of `{}`, variable {i} of `{}`",
                    self.con_name(con),
                    self.var_name(v)
                ),
                value,
            });
        }
        self.a_rows.push(row);
        self.a_cols.push(col);
        self.a_vals.push(value);
        Ok(())
    }

    /// Adds the terms `(block, variable, coefficient)` to row `r` of `con` and `rhs` to its
    /// `b`. All terms are checked before any is added.
    pub fn add_row(
        &mut self,
        con: ConBlock,
        r: usize,
        terms: &[(VarBlock, usize, f64)],
        rhs: f64,
    ) -> Result<(), ConicError> {
        let row = self.row(con, r)?;
        for &(v, i, value) in terms {
            self.col(v, i)?;
            if !value.is_finite() {
                return Err(ConicError::NonFinite {
                    what: "A",
                    location: format!(
                        "row {r} of `{}`, variable {i} of `{}`",
                        self.con_name(con),
                        self.var_name(v)
                    ),
                    value,
                });
            }
        }
        self.check_rhs(con, r, rhs)?;
        for &(v, i, value) in terms {
            self.a_rows.push(row);
            self.a_cols.push(v.start + i);
            self.a_vals.push(value);
        }
        self.b[row] += rhs;
        Ok(())
    }

    fn check_rhs(&self, con: ConBlock, r: usize, value: f64) -> Result<(), ConicError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ConicError::NonFinite {
                what: "b",
                location: format!("row {r} of `{}`", self.con_name(con)),
                value,
            })
        }
    }

    /// Adds `value` to `b` of row `r` of `con`.
    pub fn add_rhs(&mut self, con: ConBlock, r: usize, value: f64) -> Result<(), ConicError> {
        let row = self.row(con, r)?;
        self.check_rhs(con, r, value)?;
        self.b[row] += value;
        Ok(())
    }

    /// Adds `values` (one per row of `con`) to `b`.
    pub fn add_rhs_block(&mut self, con: ConBlock, values: &[f64]) -> Result<(), ConicError> {
        self.con_meta(con)?;
        if values.len() != con.len {
            return Err(ConicError::DimensionMismatch {
                what: format!("right-hand side of block `{}`", self.con_name(con)),
                expected: con.len,
                got: values.len(),
            });
        }
        if let Some(r) = values.iter().position(|x| !x.is_finite()) {
            return self.check_rhs(con, r, values[r]);
        }
        for (bi, &x) in self.b[con.range()].iter_mut().zip(values) {
            *bi += x;
        }
        Ok(())
    }

    /// Assembles the program: `P` (upper triangle) and `A` in compressed sparse column form,
    /// duplicates summed, and Clarabel's cone list.
    ///
    /// Errors: [`ConicError::NoVariables`] without variables, [`ConicError::NotSymmetric`]
    /// if the summed `P` is not symmetric.
    pub fn build(self) -> Result<Problem, ConicError> {
        if self.n == 0 {
            return Err(ConicError::NoVariables);
        }
        let p = symmetric_upper_csc(self.n, &self.p_rows, &self.p_cols, &self.p_vals).map_err(
            |asym| ConicError::NotSymmetric {
                row: asym.row,
                col: asym.col,
                upper: asym.upper,
                lower: asym.lower,
            },
        )?;
        let a = triplets_to_csc(self.m, self.n, &self.a_rows, &self.a_cols, &self.a_vals);

        let mut cones = Vec::new();
        for meta in &self.cons {
            match meta.handle.kind {
                ConeKind::Zero => cones.push(SupportedConeT::ZeroConeT(meta.handle.len)),
                ConeKind::Nonnegative => {
                    cones.push(SupportedConeT::NonnegativeConeT(meta.handle.len))
                }
                ConeKind::SecondOrder { dim, count } => cones.extend(std::iter::repeat_n(
                    SupportedConeT::SecondOrderConeT(dim),
                    count,
                )),
            }
        }

        Ok(Problem {
            p: into_clarabel(p),
            c: self.c,
            a: into_clarabel(a),
            b: self.b,
            cones,
            vars: self.vars,
            cons: self.cons,
            row_coords: self.row_coords,
        })
    }

    /// Attaches a point to row `r` of the equality block `con`: the place in space of what
    /// the row balances (a node's coordinates, in a finite-element program). Only the
    /// structured backend's nested-dissection ordering reads them; rows without a point, or
    /// a program where some equality row has none, are ordered by AMD.
    pub fn set_row_coordinates(
        &mut self,
        con: ConBlock,
        r: usize,
        point: [f64; 2],
    ) -> Result<(), ConicError> {
        let row = self.row(con, r)?;
        let meta = self.con_meta(con)?;
        if meta.handle.kind != ConeKind::Zero {
            return Err(ConicError::BadBlock {
                block: meta.name.clone(),
                reason: "coordinates belong to equality rows only".into(),
            });
        }
        if !(point[0].is_finite() && point[1].is_finite()) {
            return Err(ConicError::BadBlock {
                block: meta.name.clone(),
                reason: format!("the coordinates of row {r} are not finite: {point:?}"),
            });
        }
        self.row_coords.push((row, point));
        Ok(())
    }
}
