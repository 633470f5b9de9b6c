//! The Newton system of one interior-point iteration, reduced block by block.
//!
//! The system, for `A = [E; G]` (equality rows `E`, cone rows `G`), regularised on `P`, the
//! equalities and the cones as Clarabel's is (static ε = 10⁻⁸):
//!
//! ```text
//! [ P + εI    Eᵀ     Gᵀ  ] [Δx]   [r_x]
//! [ E        −εI     0   ] [Δy] = [r_y]
//! [ G         0    −W²−εI] [Δz]   [r_z]
//! ```
//!
//! Each block b of variables with its cones has the local system
//! `K_b = [P_b + εI, G_bᵀ; G_b, −W_b² − εI]`, which is small (a node's stress with its yield cone
//! is 6 × 6) and is factored by an LU with partial pivoting: backward stable however extreme
//! the scalings get near the end of a solve, where forming `W⁻²` (entries of 10¹⁷ on an
//! active cone) loses every digit of Δz. Eliminating (Δx_b, Δz_b) leaves
//! `S Δy = Σ_b E_b t_b − r_y` with `S = Σ_b E_b H_b⁻¹ E_bᵀ + εI`, `H_b⁻¹` the leading block
//! of `K_b⁻¹` and `t_b` the x-part of `K_b⁻¹ (r_x,b, r_z,b)`; S is symmetric positive
//! definite and is factored by faer's supernodal Cholesky (docs/solver.md). Then
//! `(Δx_b, Δz_b) = K_b⁻¹ (r_x,b − E_bᵀ Δy, r_z,b)`. A few steps of iterative refinement
//! against the whole system follow each solve.

use faer24::dyn_stack::{MemBuffer, MemStack};
use faer24::linalg::cholesky::llt::factor::LltRegularization;
use faer24::sparse::SparseColMatRef;
use faer24::sparse::SymbolicSparseColMatRef;
use faer24::sparse::linalg::cholesky::LltRef;
use faer24::{Conj, MatMut, Par, Side};
use rayon::prelude::*;

use super::blocks::{Analysis, Block, MAX_BLOCK, NONE};
use super::cones::Scaling;

/// The regularisation ε of the Newton system: Clarabel's static regularisation,
/// `1e-8 + ε_mach² · max |diag|`.
const STATIC_REG: f64 = 1e-8;
const STATIC_REG_PROPORTIONAL: f64 = f64::EPSILON * f64::EPSILON;

/// Numeric state of the reduced system.
pub(crate) struct Kkt {
    /// Per block, the LU factors of its local system `K_b` (row-major, unit lower and upper
    /// in one array) and their row pivots.
    block_lu: Vec<Vec<f64>>,
    block_piv: Vec<Vec<usize>>,
    /// Per block, the lower triangle of `E_b H_b⁻¹ E_bᵀ` in the order of `Block::s_pos`.
    block_s: Vec<Vec<f64>>,
    /// Per cone, `W² + εI` (row-major), the cone rows' block of the system negated.
    cone_hs: Vec<Vec<f64>>,
    /// `S`'s lower-triangle values.
    s_values: Vec<f64>,
    /// The Cholesky factor's values.
    l_values: Vec<f64>,
    mem: MemBuffer,
    /// The regularisation of the current factorisation.
    pub eps: f64,
    work_x: Vec<f64>,
    work_y: Vec<f64>,
    res_x: Vec<f64>,
    res_z: Vec<f64>,
    dx: Vec<f64>,
    dz: Vec<f64>,
    /// Refinement steps taken in all solves so far.
    pub refinements: u32,
    /// How far solves are refined.
    pub refinement: Refinement,
    /// The parallelism of the Cholesky factorisation of `S` and of the solves with its
    /// factors ([`Settings::threads`](crate::Settings::threads)).
    pub par: Par,
}

/// faer's parallelism for `threads` ([`Settings::threads`](crate::Settings::threads)): `1`
/// sequential, `0` rayon's current pool, `k` k threads of it.
pub(crate) fn parallelism(threads: u32) -> Par {
    match threads {
        1 => Par::Seq,
        0 => Par::rayon(0),
        k => Par::rayon(k as usize),
    }
}

/// The matrices of the (equilibrated) program, by reference.
#[derive(Clone, Copy)]
pub(crate) struct Mats<'a> {
    /// `P`'s upper triangle: column pointers, rows, values.
    pub p_colptr: &'a [usize],
    /// Rows of `P`'s entries.
    pub p_rowval: &'a [usize],
    /// Values of `P`'s entries.
    pub p: &'a [f64],
    /// `A`: column pointers.
    pub a_colptr: &'a [usize],
    /// Rows of `A`'s entries.
    pub a_rowval: &'a [usize],
    /// Values of `A`'s entries.
    pub a: &'a [f64],
}

/// Refinement of a solve against the regularised system, as a safety net: at most
/// [`REFINE_MAX`] steps, taken while the residual exceeds
/// `REFINE_ABS + REFINE_REL · max(‖rhs‖∞, ‖solution‖∞)` and falls by at least
/// [`REFINE_STOP_RATIO`] a step. The local LU factors keep an unrefined solve's residual near
/// 10⁻⁸ of the larger of the two on talus's programs and on the randomised tests, where
/// refining it further to 10⁻¹² changed no status and no iteration count but moved the
/// iterates away from Clarabel's (which are unrefined too) and cost a fifth of the solve
/// time; the net catches the solves that go wrong, as they did when `W⁻²` was formed
/// explicitly (residuals of 10⁻² to 10). Measured against the right-hand side alone, the net
/// refined most solves of an inadmissible state, whose directions grow to 10² as the
/// iterates head for a certificate (docs/solver.md).
const REFINE_MAX: u32 = 3;
const REFINE_ABS: f64 = 1e-7;
const REFINE_REL: f64 = 1e-7;
const REFINE_STOP_RATIO: f64 = 2.0;

/// How many times the right-hand side the solution may count in the safety net's tolerance:
/// the directions of talus's programs grow to 10²-10³ times it as the iterates head for a
/// certificate.
const MAX_SOLUTION_GROWTH: f64 = 1e4;

/// How far each solve is refined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Refinement {
    /// The most steps.
    pub max_steps: u32,
    /// The absolute residual below which a solve is kept.
    pub abs: f64,
    /// The residual, relative to the right-hand side's largest entry (or, with
    /// `relative_to_solution`, to the larger of it and the solution's), below which a solve
    /// is kept.
    pub rel: f64,
    /// Whether the residual is that of the unregularised system (so that refinement removes
    /// the static regularisation's error too, as Clarabel's does) or of the regularised one.
    pub unregularised: bool,
    /// Whether the relative tolerance scales with the larger of the right-hand side and the
    /// solution (the safety net) or with the right-hand side alone (Clarabel's).
    pub relative_to_solution: bool,
}

impl Refinement {
    /// The residual below which the solve of the right-hand side `rhs` (its two parts) into
    /// `sol` is kept: a backward-stable solve leaves a residual that grows with the solution.
    fn tolerance(&self, rhs: [&[f64]; 2], sol: [&[f64]; 2]) -> f64 {
        let norm = |v: [&[f64]; 2]| {
            (v[0].iter())
                .chain(v[1])
                .fold(0.0f64, |m, v| m.max(v.abs()))
        };
        // The solution counts up to MAX_SOLUTION_GROWTH times the right-hand side, so that a
        // wrong solve of enormous size is refined all the same.
        let scale = if self.relative_to_solution {
            norm(rhs).max(norm(sol).min(MAX_SOLUTION_GROWTH * norm(rhs)))
        } else {
            norm(rhs)
        };
        self.abs + self.rel * scale
    }

    /// The safety net of the default settings.
    pub const SAFETY_NET: Refinement = Refinement {
        max_steps: REFINE_MAX,
        abs: REFINE_ABS,
        rel: REFINE_REL,
        unregularised: false,
        relative_to_solution: true,
    };
    /// Clarabel's refinement (`Settings::iterative_refinement`): up to 10 steps towards
    /// 10⁻¹² + 10⁻¹³ ‖rhs‖∞.
    pub const CLARABEL: Refinement = Refinement {
        max_steps: 10,
        abs: 1e-12,
        rel: 1e-13,
        unregularised: true,
        relative_to_solution: false,
    };
}

/// LU factorisation with partial pivoting in place of a row-major `n × n` matrix:
/// `P A = L U`, `piv[k]` the row swapped into row `k` at step `k`. `false` if singular.
/// The sizes of talus's blocks run through a copy compiled for their size, with the same
/// arithmetic.
fn dense_lu(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    match n {
        1 => dense_lu_n(a, 1, piv),
        2 => dense_lu_n(a, 2, piv),
        3 => dense_lu_n(a, 3, piv),
        4 => dense_lu_n(a, 4, piv),
        5 => dense_lu_n(a, 5, piv),
        6 => dense_lu_n(a, 6, piv),
        7 => dense_lu_n(a, 7, piv),
        8 => dense_lu_n(a, 8, piv),
        _ => dense_lu_n(a, n, piv),
    }
}

/// [`dense_lu`]'s body, inlined into each call with a constant `n`.
#[inline(always)]
fn dense_lu_n(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    let (a, piv) = (&mut a[..n * n], &mut piv[..n]);
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0) || !best.is_finite() {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let d = a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] / d;
            a[i * n + k] = f;
            if f != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
            }
        }
    }
    true
}

/// `x ← A⁻¹ x` with the factors of [`dense_lu`].
fn lu_solve(lu: &[f64], piv: &[usize], n: usize, x: &mut [f64]) {
    let mut cols = [0.0; MAX_LOCAL];
    cols[..n].copy_from_slice(&x[..n]);
    let mut cols = [cols];
    lu_solve_cols(lu, piv, n, &mut cols);
    x[..n].copy_from_slice(&cols[0][..n]);
}

/// `x_c ← A⁻¹ x_c` for `K` columns with the factors of [`dense_lu`], side by side, so that
/// their dependent chains interleave; each column's arithmetic is that of a solve of its
/// own. The sizes of talus's blocks run through a copy compiled for their size.
fn lu_solve_cols<const K: usize, const L: usize>(
    lu: &[f64],
    piv: &[usize],
    n: usize,
    x: &mut [[f64; L]; K],
) {
    match n {
        1 => lu_solve_cols_n(lu, piv, 1, x),
        2 => lu_solve_cols_n(lu, piv, 2, x),
        3 => lu_solve_cols_n(lu, piv, 3, x),
        4 => lu_solve_cols_n(lu, piv, 4, x),
        5 => lu_solve_cols_n(lu, piv, 5, x),
        6 => lu_solve_cols_n(lu, piv, 6, x),
        7 => lu_solve_cols_n(lu, piv, 7, x),
        8 => lu_solve_cols_n(lu, piv, 8, x),
        _ => lu_solve_cols_n(lu, piv, n, x),
    }
}

/// [`lu_solve_cols`]'s body, inlined into each call with a constant `n`.
#[inline(always)]
fn lu_solve_cols_n<const K: usize, const L: usize>(
    lu: &[f64],
    piv: &[usize],
    n: usize,
    x: &mut [[f64; L]; K],
) {
    let (lu, piv) = (&lu[..n * n], &piv[..n]);
    for (k, &p) in piv.iter().enumerate() {
        for c in x.iter_mut() {
            c.swap(k, p);
        }
    }
    for i in 1..n {
        let mut v: [f64; K] = std::array::from_fn(|c| x[c][i]);
        for (j, &a) in lu[i * n..i * n + i].iter().enumerate() {
            for c in 0..K {
                v[c] -= a * x[c][j];
            }
        }
        for c in 0..K {
            x[c][i] = v[c];
        }
    }
    for i in (0..n).rev() {
        let mut v: [f64; K] = std::array::from_fn(|c| x[c][i]);
        for (j, &a) in lu[i * n + i + 1..(i + 1) * n].iter().enumerate() {
            for c in 0..K {
                v[c] -= a * x[c][i + 1 + j];
            }
        }
        let d = lu[i * n + i];
        for c in 0..K {
            x[c][i] = v[c] / d;
        }
    }
}

/// One block's buffers and description, as the block work takes them.
type BlockWork<'a> = (
    ((&'a mut Vec<f64>, &'a mut Vec<usize>), &'a mut Vec<f64>),
    &'a Block,
);

/// One right-hand side `(r_x, r_z)` of the reduced system and where its solution `(x, z)`
/// goes.
pub(crate) struct Column<'a> {
    /// The right-hand side's variable part.
    pub rx: &'a [f64],
    /// Its row part, over all rows.
    pub rz: &'a [f64],
    /// The solution's variable part.
    pub x: &'a mut [f64],
    /// Its row part.
    pub z: &'a mut [f64],
}

/// The most right-hand sides one solve takes together: the constant and the affine
/// directions of an iteration.
pub(crate) const MAX_COLUMNS: usize = 2;

/// A block's LU buffers and pivots.
type LuBuffers<'a> = (&'a mut Vec<f64>, &'a mut Vec<usize>);

/// Below this many blocks the block work runs on the calling thread.
const PARALLEL_BLOCKS: usize = 1024;

/// The largest local system: a block of [`MAX_BLOCK`] variables with as many cone rows.
const MAX_LOCAL: usize = 2 * MAX_BLOCK;

impl Kkt {
    /// Buffers for `analysis`, factored and solved with the parallelism `par`.
    pub fn new(an: &Analysis, par: Par) -> Self {
        let ne = an.eq_rows.len();
        let req = an
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default())
            .or(an.symbolic.solve_in_place_scratch::<f64>(MAX_COLUMNS, par));
        let local = |b: &Block| -> usize {
            b.vars.len() + b.cones.iter().map(|&c| an.cones[c].cone.dim).sum::<usize>()
        };
        Kkt {
            block_lu: an
                .blocks
                .iter()
                .map(|b| vec![0.0; local(b) * local(b)])
                .collect(),
            block_piv: an.blocks.iter().map(|b| vec![0; local(b)]).collect(),
            block_s: an.blocks.iter().map(|b| vec![0.0; b.s_pos.len()]).collect(),
            cone_hs: an
                .cones
                .iter()
                .map(|c| vec![0.0; c.cone.dim * c.cone.dim])
                .collect(),
            s_values: vec![0.0; an.s_rowidx.len()],
            l_values: vec![0.0; an.symbolic.len_val()],
            mem: MemBuffer::new(req),
            eps: STATIC_REG,
            work_x: vec![0.0; an.n * MAX_COLUMNS],
            work_y: vec![0.0; ne * MAX_COLUMNS],
            res_x: vec![0.0; an.n],
            res_z: vec![0.0; an.m],
            dx: vec![0.0; an.n],
            dz: vec![0.0; an.m],
            refinements: 0,
            refinement: Refinement::SAFETY_NET,
            par,
        }
    }

    /// Forms and factors the system for the scalings `sc` of the cones, on the values
    /// `p` (upper triangle of `P`) and `a` (of `A`). `false` on a numerical failure.
    pub fn update(&mut self, an: &Analysis, sc: &[Scaling], p: &[f64], a: &[f64]) -> bool {
        // W² per cone, and ε from the largest diagonal entry of [P, −W²].
        let mut maxdiag = 0.0f64;
        for b in &an.blocks {
            let bs = b.vars.len();
            for i in 0..bs {
                let k = b.p_idx[i * bs + i];
                if k != NONE {
                    maxdiag = maxdiag.max(p[k].abs());
                }
            }
        }
        for ((h, c), s) in self.cone_hs.iter_mut().zip(&an.cones).zip(sc) {
            let d = c.cone.dim;
            c.cone.hs_dense(s, 0.0, h);
            for i in 0..d {
                maxdiag = maxdiag.max(h[i * d + i].abs());
            }
        }
        if !self.cone_hs.iter().flatten().all(|v| v.is_finite()) {
            return false;
        }
        let eps = STATIC_REG + STATIC_REG_PROPORTIONAL * maxdiag;
        self.eps = eps;
        // Clarabel regularises every row of the constraint block, the cones' too:
        // −(W² + εI).
        for (h, c) in self.cone_hs.iter_mut().zip(&an.cones) {
            let d = c.cone.dim;
            for i in 0..d {
                h[i * d + i] += eps;
            }
        }

        // K_b, its LU and E_b H_b⁻¹ E_bᵀ per block.
        let cone_hs = &self.cone_hs;
        let work = |scratch: &mut Vec<f64>, ((lu_piv, sb), b): BlockWork<'_>| -> bool {
            if lu_piv.1.len() == 1 {
                factor_scalar_block(b, p, a, eps, lu_piv, sb)
            } else {
                factor_general_block(an, b, cone_hs, p, a, eps, lu_piv, sb, scratch)
            }
        };
        // Small programs stay on this thread: handing their blocks to the pool costs more
        // than the work.
        let ok = if an.blocks.len() < PARALLEL_BLOCKS {
            let mut scratch = Vec::new();
            self.block_lu
                .iter_mut()
                .zip(self.block_piv.iter_mut())
                .zip(self.block_s.iter_mut())
                .zip(an.blocks.iter())
                .all(|item| work(&mut scratch, item))
        } else {
            self.block_lu
                .par_iter_mut()
                .zip(self.block_piv.par_iter_mut())
                .zip(self.block_s.par_iter_mut())
                .zip(an.blocks.par_iter())
                .map_init(Vec::new, work)
                .all(|ok| ok)
        };
        if !ok {
            return false;
        }

        // S, summed in block order (deterministic), and factored.
        self.s_values.fill(0.0);
        for (b, sb) in an.blocks.iter().zip(&self.block_s) {
            for (&pos, &v) in b.s_pos.iter().zip(sb) {
                self.s_values[pos] += v;
            }
        }
        for &d in &an.s_diag {
            self.s_values[d] += eps;
        }
        let ne = an.eq_rows.len();
        if ne == 0 {
            return true;
        }
        let pattern =
            SymbolicSparseColMatRef::new_checked(ne, ne, &an.s_colptr, None, &an.s_rowidx);
        let s = SparseColMatRef::new(pattern, &self.s_values);
        an.symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                s,
                Side::Lower,
                LltRegularization::default(),
                self.par,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .is_ok()
    }

    /// Solves the regularised system for each column's `(r_x, r_z)` (`r_z` over all rows,
    /// equalities included) into its `(x, z)`, with refinement. Two columns share one pass
    /// over the factors. `false` if a result is not finite.
    pub fn solve(&mut self, an: &Analysis, mats: Mats<'_>, cols: &mut [Column<'_>]) -> bool {
        if !self.solve_once(an, mats, cols) {
            return false;
        }
        cols.iter_mut().all(|c| self.refine(an, mats, c))
    }

    /// Refines one column's solution while its residual exceeds the tolerance of
    /// [`Refinement`]. `false` if the result is not finite.
    fn refine(&mut self, an: &Analysis, mats: Mats<'_>, col: &mut Column<'_>) -> bool {
        let (rx, rz) = (col.rx, col.rz);
        let tol = self.refinement.tolerance([rx, rz], [col.x, col.z]);
        let mut res = self.residual(an, mats, rx, rz, col.x, col.z);
        for _ in 0..self.refinement.max_steps {
            if !(res > tol) {
                break;
            }
            let (res_x, res_z) = (
                std::mem::take(&mut self.res_x),
                std::mem::take(&mut self.res_z),
            );
            let (mut dx, mut dz) = (std::mem::take(&mut self.dx), std::mem::take(&mut self.dz));
            let ok = self.solve_once(
                an,
                mats,
                &mut [Column {
                    rx: &res_x,
                    rz: &res_z,
                    x: &mut dx,
                    z: &mut dz,
                }],
            );
            if ok {
                for (a, b) in dx.iter_mut().zip(col.x.iter()) {
                    *a += b;
                }
                for (a, b) in dz.iter_mut().zip(col.z.iter()) {
                    *a += b;
                }
            }
            self.res_x = res_x;
            self.res_z = res_z;
            let new = if ok {
                self.residual(an, mats, rx, rz, &dx, &dz)
            } else {
                f64::INFINITY
            };
            self.refinements += 1;
            if new < res {
                col.x.copy_from_slice(&dx);
                col.z.copy_from_slice(&dz);
            }
            self.dx = dx;
            self.dz = dz;
            if !(new * REFINE_STOP_RATIO < res) {
                break;
            }
            res = new;
        }
        col.x.iter().all(|v| v.is_finite()) && col.z.iter().all(|v| v.is_finite())
    }

    /// `(res_x, res_z) = (r_x, r_z) − K (x, z)` with the regularised `K` (or the
    /// unregularised one, as the refinement asks); returns its largest entry.
    fn residual(
        &mut self,
        an: &Analysis,
        mats: Mats<'_>,
        rx: &[f64],
        rz: &[f64],
        x: &[f64],
        z: &[f64],
    ) -> f64 {
        let eps = if self.refinement.unregularised {
            0.0
        } else {
            self.eps
        };
        let (res_x, res_z) = (&mut self.res_x, &mut self.res_z);
        for j in 0..an.n {
            res_x[j] = rx[j] - eps * x[j];
        }
        res_z.copy_from_slice(rz);
        for j in 0..an.n {
            for k in mats.p_colptr[j]..mats.p_colptr[j + 1] {
                let i = mats.p_rowval[k];
                let v = mats.p[k];
                res_x[i] -= v * x[j];
                if i != j {
                    res_x[j] -= v * x[i];
                }
            }
            let mut acc = 0.0;
            for k in mats.a_colptr[j]..mats.a_colptr[j + 1] {
                let r = mats.a_rowval[k];
                acc += mats.a[k] * z[r];
                res_z[r] -= mats.a[k] * x[j];
            }
            res_x[j] -= acc;
        }
        // The equality rows' block is −εI (S = E H⁻¹ Eᵀ + εI), the cones' −(W² + εI) with ε
        // inside `cone_hs`; the unregularised residual takes it out again.
        for &row in &an.eq_rows {
            res_z[row] += eps * z[row];
        }
        let unreg = self.eps - eps;
        for (c, h) in an.cones.iter().zip(&self.cone_hs) {
            let d = c.cone.dim;
            let s = c.cone.start;
            for r in 0..d {
                let v: f64 = (0..d).map(|q| h[r * d + q] * z[s + q]).sum();
                res_z[s + r] += v - unreg * z[s + r];
            }
        }
        res_x.iter().chain(res_z.iter()).fold(0.0f64, |m, v| {
            if v.is_nan() { f64::NAN } else { m.max(v.abs()) }
        })
    }

    /// One solve with the factors for each column (at most [`MAX_COLUMNS`]), without
    /// refinement. Each column's arithmetic is that of a solve of its own but for the
    /// Cholesky solve, which takes the columns together.
    fn solve_once(&mut self, an: &Analysis, mats: Mats<'_>, cols: &mut [Column<'_>]) -> bool {
        let a = mats.a;
        let (n, ne, k) = (an.n, an.eq_rows.len(), cols.len());
        assert!(k <= MAX_COLUMNS, "at most {MAX_COLUMNS} columns a solve");
        // t_b, the x-part of K_b⁻¹ (r_x,b, r_z,b) (x holds it for now).
        self.local_solve(an, cols, None);
        // S Δy = E t − r_y, one column of y per right-hand side.
        let y = &mut self.work_y[..ne * k];
        for (c, y) in cols.iter().zip(y.chunks_exact_mut(ne.max(1))) {
            for (e, &row) in an.eq_rows.iter().enumerate() {
                y[e] = -c.rz[row];
            }
            for j in 0..n {
                for &(e, p) in &an.e_entries[an.e_colptr[j]..an.e_colptr[j + 1]] {
                    y[e] += a[p] * c.x[j];
                }
            }
        }
        if ne > 0 {
            let llt = LltRef::new(&an.symbolic, &self.l_values);
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(y, ne, k),
                self.par,
                MemStack::new(&mut self.mem),
            );
        }
        // (Δx_b, Δz_b) = K_b⁻¹ (r_x,b − E_bᵀ Δy, r_z,b).
        let mut rt = std::mem::take(&mut self.work_x);
        for (ci, (c, rt)) in cols.iter().zip(rt.chunks_exact_mut(n.max(1))).enumerate() {
            let y = &self.work_y[ci * ne..(ci + 1) * ne];
            for j in 0..n {
                let mut acc = c.rx[j];
                for &(e, p) in &an.e_entries[an.e_colptr[j]..an.e_colptr[j + 1]] {
                    acc -= a[p] * y[e];
                }
                rt[j] = acc;
            }
        }
        self.local_solve(an, cols, Some(&rt));
        for (ci, c) in cols.iter_mut().enumerate() {
            let y = &self.work_y[ci * ne..(ci + 1) * ne];
            for (e, &row) in an.eq_rows.iter().enumerate() {
                c.z[row] = y[e];
            }
        }
        self.work_x = rt;
        cols.iter_mut()
            .all(|c| self.free_cones(an, c.rz, c.z) && c.x.iter().all(|v| v.is_finite()))
    }

    /// The cones that touch no variable: `(W² + εI) Δz = −r_z`. `false` if one is singular or a
    /// result is not finite.
    fn free_cones(&self, an: &Analysis, rz: &[f64], z: &mut [f64]) -> bool {
        for (c, h) in an.cones.iter().zip(&self.cone_hs) {
            if c.block != NONE {
                continue;
            }
            let d = c.cone.dim;
            let s = c.cone.start;
            let mut m = [0.0; MAX_LOCAL * MAX_LOCAL];
            let mut piv = [0usize; MAX_LOCAL];
            m[..d * d].copy_from_slice(h);
            let mut v = [0.0; MAX_LOCAL];
            for r in 0..d {
                v[r] = -rz[s + r];
            }
            if !dense_lu(&mut m[..d * d], d, &mut piv[..d]) {
                return false;
            }
            lu_solve(&m[..d * d], &piv[..d], d, &mut v[..d]);
            z[s..s + d].copy_from_slice(&v[..d]);
        }
        z.iter().all(|v| v.is_finite())
    }

    /// For every block and each column (one or two, solved together),
    /// `(x_b, z_b) = K_b⁻¹ (r_x,b, r_z,b)` into the column's `x`. Without `rt` the variable
    /// part of the right-hand side is the column's own `r_x` and no cone part is written;
    /// with it, column `c`'s is `rt[c n..(c + 1) n]` and the cone part goes to its `z`.
    fn local_solve(&self, an: &Analysis, cols: &mut [Column<'_>], rt: Option<&[f64]>) {
        let rt = |c: usize| rt.map(|rt| &rt[c * an.n..(c + 1) * an.n]);
        match cols {
            [a] => self.local_solve_k(an, [&mut local_column(a, rt(0))]),
            [a, b] => {
                let (mut la, mut lb) = (local_column(a, rt(0)), local_column(b, rt(1)));
                self.local_solve_k(an, [&mut la, &mut lb])
            }
            [] => {}
            _ => unreachable!("at most {MAX_COLUMNS} columns a solve"),
        }
    }

    /// [`Kkt::local_solve`] for `K` columns.
    fn local_solve_k<const K: usize>(&self, an: &Analysis, mut cols: [&mut LocalColumn<'_>; K]) {
        let mut local = [[0.0; MAX_LOCAL]; K];
        for ((b, lu), piv) in an.blocks.iter().zip(&self.block_lu).zip(&self.block_piv) {
            let bs = b.vars.len();
            let nl = piv.len();
            if nl == 1 {
                // A scalar block (no cone): x = r / K_b.
                let v = b.vars[0];
                for c in cols.iter_mut() {
                    c.x[v] = c.rx[v] / lu[0];
                }
                continue;
            }
            for (c, local) in cols.iter().zip(local.iter_mut()) {
                for (i, &v) in b.vars.iter().enumerate() {
                    local[i] = c.rx[v];
                }
                let mut off = bs;
                for &ci in &b.cones {
                    let cone = &an.cones[ci].cone;
                    local[off..off + cone.dim]
                        .copy_from_slice(&c.rz[cone.start..cone.start + cone.dim]);
                    off += cone.dim;
                }
            }
            lu_solve_cols(lu, piv, nl, &mut local);
            for (c, local) in cols.iter_mut().zip(local.iter()) {
                for (i, &v) in b.vars.iter().enumerate() {
                    c.x[v] = local[i];
                }
                if let Some(z) = c.z.as_deref_mut() {
                    let mut off = bs;
                    for &ci in &b.cones {
                        let cone = &an.cones[ci].cone;
                        z[cone.start..cone.start + cone.dim]
                            .copy_from_slice(&local[off..off + cone.dim]);
                        off += cone.dim;
                    }
                }
            }
        }
    }
}

/// Column `col` as a local solve takes it: with `rt`, that as the right-hand side's variable
/// part and the cone part of the solution written to `col.z`.
fn local_column<'a>(col: &'a mut Column<'_>, rt: Option<&'a [f64]>) -> LocalColumn<'a> {
    let (rx, z) = match rt {
        Some(rt) => (rt, Some(&mut *col.z)),
        None => (col.rx, None),
    };
    LocalColumn {
        rx,
        rz: col.rz,
        x: &mut *col.x,
        z,
    }
}

/// One column of a local solve: its right-hand side and where its solution goes.
struct LocalColumn<'a> {
    /// The right-hand side's variable part.
    rx: &'a [f64],
    /// Its row part.
    rz: &'a [f64],
    /// The solution's variable part.
    x: &'a mut [f64],
    /// Its cone part, when it is wanted.
    z: Option<&'a mut [f64]>,
}

/// Forms block `b`'s local system `K_b = [P_b + εI, G_bᵀ; G_b, −W_b² − εI]` into `lu`, factors it,
/// and writes the lower triangle of `E_b H_b⁻¹ E_bᵀ` into `sb`, with `scratch` for `H_b⁻¹`,
/// `E_b` and `E_b H_b⁻¹`. `false` if `K_b` is singular. (A block of one variable without a
/// cone takes [`factor_scalar_block`].)
#[allow(clippy::too_many_arguments)]
fn factor_general_block(
    an: &Analysis,
    b: &Block,
    cone_hs: &[Vec<f64>],
    p: &[f64],
    a: &[f64],
    eps: f64,
    (lu, piv): LuBuffers<'_>,
    sb: &mut [f64],
    scratch: &mut Vec<f64>,
) -> bool {
    let bs = b.vars.len();
    let nl = piv.len();
    lu.fill(0.0);
    for i in 0..bs {
        for j in 0..bs {
            let k = b.p_idx[i * bs + j];
            if k != NONE {
                lu[i * nl + j] = p[k];
            }
        }
        lu[i * nl + i] += eps;
    }
    let mut off = bs;
    for &ci in &b.cones {
        let c = &an.cones[ci];
        let d = c.cone.dim;
        for r in 0..d {
            for j in 0..bs {
                let k = c.g_idx[r * bs + j];
                if k != NONE {
                    lu[(off + r) * nl + j] = a[k];
                    lu[j * nl + off + r] = a[k];
                }
            }
            for q in 0..d {
                lu[(off + r) * nl + off + q] = -cone_hs[ci][r * d + q];
            }
        }
        off += d;
    }
    if !dense_lu(lu, nl, piv) {
        return false;
    }
    // H_b⁻¹, the leading block of K_b⁻¹ (its columns together for blocks of two or three
    // variables, else one at a time); then
    // S_b = E_b H_b⁻¹ E_bᵀ through T = E_b H_b⁻¹.
    let nr = b.rows.len();
    let need = bs * bs + 2 * nr * bs;
    if scratch.len() < need {
        scratch.resize(need, 0.0);
    }
    let (hinv, et) = scratch[..need].split_at_mut(bs * bs);
    let (e, t) = et.split_at_mut(nr * bs);
    match (bs, nl) {
        // The stress blocks (three variables) and the contacts' (two), columns together.
        (3, ..=8) => leading_inverse::<3>(lu, piv, nl, hinv),
        (2, ..=8) => leading_inverse::<2>(lu, piv, nl, hinv),
        _ => {
            let mut col = [0.0; MAX_LOCAL];
            for j in 0..bs {
                col[..nl].fill(0.0);
                col[j] = 1.0;
                lu_solve(lu, piv, nl, &mut col[..nl]);
                for i in 0..bs {
                    hinv[i * bs + j] = col[i];
                }
            }
        }
    }
    for (v, &k) in e.iter_mut().zip(&b.e_idx) {
        *v = if k != NONE { a[k] } else { 0.0 };
    }
    match bs {
        2 => block_schur(2, nr, e, hinv, t, sb),
        3 => block_schur(3, nr, e, hinv, t, sb),
        _ => block_schur(bs, nr, e, hinv, t, sb),
    }
    true
}

/// The lower triangle of `E_b H_b⁻¹ E_bᵀ` into `sb` (`e`: `E_b`, `nr × bs`; `hinv`: `H_b⁻¹`;
/// `t` receives `E_b H_b⁻¹`), inlined into each call with a constant `bs`.
#[inline(always)]
fn block_schur(bs: usize, nr: usize, e: &[f64], hinv: &[f64], t: &mut [f64], sb: &mut [f64]) {
    let (e, hinv, t) = (&e[..nr * bs], &hinv[..bs * bs], &mut t[..nr * bs]);
    for (er, tr) in e.chunks_exact(bs).zip(t.chunks_exact_mut(bs)) {
        for (j, tj) in tr.iter_mut().enumerate() {
            *tj = (0..bs).map(|i| er[i] * hinv[i * bs + j]).sum();
        }
    }
    let mut k = 0;
    for (r, tr) in t.chunks_exact(bs).enumerate() {
        for eq in e.chunks_exact(bs).take(r + 1) {
            sb[k] = (0..bs).map(|j| tr[j] * eq[j]).sum();
            k += 1;
        }
    }
}

/// The leading `B × B` block of `K_b⁻¹` (`K_b` of size `nl ≤ 8`, factored) into `hinv`,
/// row-major: its `B` columns solved together.
fn leading_inverse<const B: usize>(lu: &[f64], piv: &[usize], nl: usize, hinv: &mut [f64]) {
    let mut cols = [[0.0; 8]; B];
    for (j, c) in cols.iter_mut().enumerate() {
        c[j] = 1.0;
    }
    lu_solve_cols(lu, piv, nl, &mut cols);
    for (j, c) in cols.iter().enumerate() {
        for i in 0..B {
            hinv[i * B + j] = c[i];
        }
    }
}

/// [`factor_general_block`] for a block of one variable and no cone (the inertia of a degree of
/// freedom): `K_b = [P_b + ε]`, `H_b⁻¹ = 1/K_b`, with the arithmetic of the general path
/// (the same numbers bit for bit) and none of its buffers.
fn factor_scalar_block(
    b: &Block,
    p: &[f64],
    a: &[f64],
    eps: f64,
    (lu, piv): LuBuffers<'_>,
    sb: &mut [f64],
) -> bool {
    let k = b.p_idx[0];
    let d = if k != NONE { p[k] + eps } else { eps };
    if !(d.abs() > 0.0) || !d.is_finite() {
        return false;
    }
    (lu[0], piv[0]) = (d, 0);
    let hinv = 1.0 / d;
    let e = |r: usize| {
        let k = b.e_idx[r];
        if k != NONE { a[k] } else { 0.0 }
    };
    let mut k = 0;
    for r in 0..b.rows.len() {
        let t = e(r) * hinv;
        for q in 0..=r {
            sb[k] = t * e(q);
            k += 1;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scalar_block_factors_as_the_general_path_does() {
        // Blocks of one variable without a cone: the inertia of each row.
        let mut pb = crate::ProblemBuilder::new();
        let r = pb.add_variables("inertia", 3).unwrap();
        let s = pb.add_variables("free", 1).unwrap();
        let eq = pb.add_equalities("equilibrium", 2).unwrap();
        let values = [(0, 0, 0.7), (0, 1, -1.3), (1, 1, 2.9), (1, 2, 1e-3)];
        for &(row, v, c) in &values {
            pb.add_coefficient(eq, row, r, v, c).unwrap();
        }
        pb.add_coefficient(eq, 0, s, 0, 1.0).unwrap();
        for (v, d) in [(0, 1.7), (1, 3.1e4), (2, 2.3e-7)] {
            pb.add_quadratic(r, v, r, v, d).unwrap();
        }
        pb.add_rhs(eq, 0, 1.0).unwrap();
        let problem = pb.build().unwrap();
        let an = Analysis::new(&problem, super::super::blocks::Ordering::Amd, None).unwrap();
        let (p, a) = (&problem.p.nzval, &problem.a.nzval);
        let mut scalar_blocks = 0;
        for b in an
            .blocks
            .iter()
            .filter(|b| b.vars.len() == 1 && b.cones.is_empty())
        {
            let ns = b.s_pos.len();
            let (mut lu1, mut piv1, mut sb1) = (vec![0.0], vec![0], vec![0.0; ns]);
            let (mut lu2, mut piv2, mut sb2) = (vec![0.0], vec![0], vec![0.0; ns]);
            let eps = 1e-8;
            assert!(factor_scalar_block(
                b,
                p,
                a,
                eps,
                (&mut lu1, &mut piv1),
                &mut sb1
            ));
            let general = (&mut lu2, &mut piv2);
            let mut scratch = Vec::new();
            assert!(factor_general_block(
                &an,
                b,
                &[],
                p,
                a,
                eps,
                general,
                &mut sb2,
                &mut scratch
            ));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lu1), bits(&lu2));
            assert_eq!(bits(&sb1), bits(&sb2));
            assert!(sb1.iter().any(|&v| v != 0.0));
            scalar_blocks += 1;
        }
        assert_eq!(scalar_blocks, 4);
    }

    /// The LU solve written plainly, one column: the arithmetic the solves must keep.
    fn reference_solve(lu: &[f64], piv: &[usize], n: usize, x: &mut [f64]) {
        for (k, &p) in piv.iter().enumerate() {
            x.swap(k, p);
        }
        for i in 1..n {
            let mut v = x[i];
            for j in 0..i {
                v -= lu[i * n + j] * x[j];
            }
            x[i] = v;
        }
        for i in (0..n).rev() {
            let mut v = x[i];
            for j in i + 1..n {
                v -= lu[i * n + j] * x[j];
            }
            x[i] = v / lu[i * n + i];
        }
    }

    /// Columns solved together against the plain solve of each, bit for bit, for a local
    /// system of size `n` (pivoting exercised) and `K` columns.
    fn check_columns<const K: usize, const L: usize>(n: usize) {
        let mut lu: Vec<f64> = (0..n * n)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.3 + if i % (n + 1) == 0 { 0.1 } else { 0.0 })
            .collect();
        let mut piv = vec![0; n];
        assert!(dense_lu(&mut lu, n, &mut piv));
        assert!(
            piv.iter().enumerate().any(|(k, &p)| p != k),
            "no pivoting exercised"
        );
        let mut cols = [[0.0; L]; K];
        for (c, col) in cols.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().take(n).enumerate() {
                *v = (i as f64 + 1.0) * (c as f64 - 0.7) + 1e-3 * i as f64;
            }
        }
        let alone: Vec<Vec<f64>> = cols
            .iter()
            .map(|col| {
                let mut x = col[..n].to_vec();
                reference_solve(&lu, &piv, n, &mut x);
                x
            })
            .collect();
        let mut single = cols[0][..n].to_vec();
        lu_solve(&lu, &piv, n, &mut single);
        lu_solve_cols(&lu, &piv, n, &mut cols);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&single), bits(&alone[0]));
        for (together, alone) in cols.iter().zip(&alone) {
            assert_eq!(bits(&together[..n]), bits(alone));
        }
    }

    #[test]
    fn columns_solved_together_are_each_solved_as_alone() {
        check_columns::<3, 8>(7);
        check_columns::<2, 8>(5);
        check_columns::<2, MAX_LOCAL>(11);
        check_columns::<1, MAX_LOCAL>(7);
    }

    #[test]
    fn the_safety_net_scales_with_the_solution_and_clarabels_refinement_does_not() {
        let (rx, rz) = ([1.0, -0.5], [0.25]);
        let (x, z) = ([40.0, 3.0], [-200.0]);
        let net = Refinement::SAFETY_NET.tolerance([&rx, &rz], [&x, &z]);
        assert_eq!(net, REFINE_ABS + REFINE_REL * 200.0);
        let small = Refinement::SAFETY_NET.tolerance([&rx, &rz], [&[0.1, 0.0], &[0.2]]);
        assert_eq!(small, REFINE_ABS + REFINE_REL * 1.0);
        let huge = Refinement::SAFETY_NET.tolerance([&rx, &rz], [&[1e9, 0.0], &[0.2]]);
        assert_eq!(huge, REFINE_ABS + REFINE_REL * MAX_SOLUTION_GROWTH);
        let clarabel = Refinement::CLARABEL.tolerance([&rx, &rz], [&x, &z]);
        assert_eq!(clarabel, 1e-12 + 1e-13 * 1.0);
    }

    #[test]
    fn dense_lu_solves_an_indefinite_system() {
        // A quasidefinite matrix with tiny and huge pivots.
        let a = [
            4.0, 1.0, 1.0, 0.0, //
            1.0, 3.0, 0.0, 1.0, //
            1.0, 0.0, -1e-14, 0.0, //
            0.0, 1.0, 0.0, -1e6,
        ];
        let mut lu = a;
        let mut piv = [0; 4];
        assert!(dense_lu(&mut lu, 4, &mut piv));
        let b = [1.0, -2.0, 0.5, 3.0];
        let mut x = b;
        lu_solve(&lu, &piv, 4, &mut x);
        for i in 0..4 {
            let v: f64 = (0..4).map(|j| a[4 * i + j] * x[j]).sum();
            assert!((v - b[i]).abs() < 1e-12, "row {i}: {v} against {}", b[i]);
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(!dense_lu(&mut singular, 2, &mut [0; 2]));
    }
}
