//! The block structure of a program, found from its sparsity pattern alone.
//!
//! Variables that share an entry of `P` or a cone (other than the zero cone) are joined
//! into one block: then `P` is block diagonal and every cone touches one block, and only the
//! equality rows `E` (the zero cone) couple the blocks. The reduced matrix of the Newton
//! system, `S = E H⁻¹ Eᵀ` with `H` block diagonal, has one unknown per equality row; its
//! pattern is the union over blocks of (rows the block touches)², fixed while the program's
//! pattern is, and analysed (ordered, symbolically factored) once.

use faer24::Side;
use faer24::perm::Perm;
use faer24::sparse::SymbolicSparseColMatRef;
use faer24::sparse::linalg::SupernodalThreshold;
use faer24::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};

use super::cones::{Cone, MAX_DIM};
use crate::Problem;
use crate::builder::ConeKind;

/// No index.
pub(crate) const NONE: usize = usize::MAX;

/// The largest block the backend factors densely.
pub(crate) const MAX_BLOCK: usize = 24;

/// Why a program does not have the structure the backend needs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NotStructured(pub String);

/// A block of variables and what touches it.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    /// Its variables, ascending.
    pub vars: Vec<usize>,
    /// Per (i, j) of the block, row-major, the index in `P`'s upper-triangle values of
    /// `P[vars[i]][vars[j]]`, [`NONE`] if not stored.
    pub p_idx: Vec<usize>,
    /// The cones that touch the block.
    pub cones: Vec<usize>,
    /// The equality rows (indices into the equalities) the block touches: ascending as found,
    /// in no particular order once a supernodal S is renumbered in its factor's order.
    pub rows: Vec<usize>,
    /// Per (r, j), row-major `rows.len() × vars.len()`, the index in `A`'s values of
    /// `E[rows[r]][vars[j]]`, [`NONE`] if not stored.
    pub e_idx: Vec<usize>,
    /// Per pair (r, q) with r ≥ q of `rows`, in the order `r = 0.., q = 0..=r`, the index in
    /// `S`'s values of that entry of the lower triangle.
    pub s_pos: Vec<usize>,
}

/// A cone, the block it touches and its rows of `A` by block column.
#[derive(Debug, Clone)]
pub(crate) struct ConeBlock {
    /// The cone's rows and kind.
    pub cone: Cone,
    /// The block it touches, [`NONE`] for a cone whose rows are empty.
    pub block: usize,
    /// Per (r, j), row-major `dim × block size`, the index in `A`'s values of
    /// `A[start + r][vars[j]]`, [`NONE`] if not stored.
    pub g_idx: Vec<usize>,
}

/// Everything about a program's structure that its values do not change.
pub(crate) struct Analysis {
    /// Variables.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// The global row of each equality row.
    pub eq_rows: Vec<usize>,
    /// `E`, the equality rows of `A`, by column: column `j`'s entries are
    /// `e_entries[e_colptr[j]..e_colptr[j + 1]]`, each its equality and its index in `A`'s
    /// values, in `A`'s order.
    pub e_colptr: Vec<usize>,
    /// See [`Analysis::e_colptr`].
    pub e_entries: Vec<(usize, usize)>,
    /// The other cones, in row order.
    pub cones: Vec<ConeBlock>,
    /// The blocks.
    pub blocks: Vec<Block>,
    /// `S`'s lower triangle: column pointers.
    pub s_colptr: Vec<usize>,
    /// `S`'s lower triangle: row indices, ascending in each column.
    pub s_rowidx: Vec<usize>,
    /// The value index of each diagonal entry of `S`.
    pub s_diag: Vec<usize>,
    /// The symbolic Cholesky factorisation of `S`.
    pub symbolic: SymbolicCholesky<usize>,
    /// The pattern this analysis was made for, to recognise it again.
    pub fingerprint: Fingerprint,
}

/// The sparsity pattern and cones of a program.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Fingerprint {
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    cones: Vec<(usize, usize, usize)>,
}

impl Fingerprint {
    /// The pattern of `problem`.
    pub fn of(problem: &Problem) -> Self {
        Fingerprint {
            p_colptr: problem.p.colptr.clone(),
            p_rowval: problem.p.rowval.clone(),
            a_colptr: problem.a.colptr.clone(),
            a_rowval: problem.a.rowval.clone(),
            cones: cones_of(problem),
        }
    }

    /// Whether `problem` has this pattern.
    pub fn matches(&self, problem: &Problem) -> bool {
        self.p_colptr == problem.p.colptr
            && self.p_rowval == problem.p.rowval
            && self.a_colptr == problem.a.colptr
            && self.a_rowval == problem.a.rowval
            && self.cones == cones_of(problem)
    }
}

fn cones_of(problem: &Problem) -> Vec<(usize, usize, usize)> {
    problem
        .cons
        .iter()
        .map(|c| match c.handle.kind {
            ConeKind::Zero => (0, c.handle.len, 0),
            ConeKind::Nonnegative => (1, c.handle.len, 0),
            ConeKind::SecondOrder { dim, count } => (2, dim, count),
        })
        .collect()
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller root wins, so that the result does not depend on the order of unions.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi] = lo;
    }
}

/// The ordering of `S`'s unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ordering {
    /// Approximate minimum degree (faer's).
    Amd,
    /// Nested dissection from coordinates of the equality rows.
    NestedDissection,
}

impl Analysis {
    /// Analyses `problem`'s structure; `coords`, when given with nested dissection, holds a
    /// point per equality row for the ordering. The phases: the rows, the blocks, each
    /// block's entries, the pattern of S, its symbolic factorisation.
    pub fn new(
        problem: &Problem,
        ordering: Ordering,
        coords: Option<&[[f64; 2]]>,
    ) -> Result<Analysis, NotStructured> {
        Analysis::with_factor_order(problem, ordering, coords, true)
    }

    /// [`Analysis::new`]; with `factor_order`, a supernodal S is numbered in its factor's
    /// order (below), and otherwise faer permutes it at every factorisation.
    fn with_factor_order(
        problem: &Problem,
        ordering: Ordering,
        coords: Option<&[[f64; 2]]>,
        factor_order: bool,
    ) -> Result<Analysis, NotStructured> {
        let mut rows = Rows::of(problem)?;
        let (mut blocks, block_of, first_var_of_cone) = find_blocks(problem, &rows)?;
        let cones = index_entries(problem, &rows, &mut blocks, &block_of, &first_var_of_cone);
        let (s_colptr, s_rowidx, s_diag) = s_pattern(rows.eq_rows.len(), &mut blocks);
        let ordered = symbolic_factor(&s_colptr, &s_rowidx, ordering, coords)?;
        let supernodal = matches!(ordered.raw(), SymbolicCholeskyRaw::Supernodal(_));
        let (s_colptr, s_rowidx, s_diag, symbolic) = match ordered.perm() {
            Some(perm) if supernodal && factor_order => {
                // The equalities renumbered in the factor's order: S is then assembled as
                // faer's supernodal factorisation takes it, which saves permuting S at every
                // factorisation, and the factor is the same bit for bit. (The simplicial
                // factorisation's sums run in the order of S's entries, so small programs keep
                // faer's permutation and its numbers.)
                let new = perm.arrays().1;
                rows.renumber(new);
                for b in &mut blocks {
                    b.rows.iter_mut().for_each(|e| *e = new[*e]);
                }
                let (colptr, rowidx, diag) = s_pattern(rows.eq_rows.len(), &mut blocks);
                let symbolic = supernodal_symbolic(&colptr, &rowidx)?;
                (colptr, rowidx, diag, symbolic)
            }
            _ => (s_colptr, s_rowidx, s_diag, ordered),
        };
        let a = &problem.a;
        let mut e_colptr = Vec::with_capacity(a.colptr.len());
        let mut e_entries = Vec::new();
        e_colptr.push(0);
        for j in 0..problem.c.len() {
            for k in a.colptr[j]..a.colptr[j + 1] {
                let e = rows.eq_of_row[a.rowval[k]];
                if e != NONE {
                    e_entries.push((e, k));
                }
            }
            e_colptr.push(e_entries.len());
        }
        Ok(Analysis {
            n: problem.c.len(),
            m: problem.b.len(),
            eq_rows: rows.eq_rows,
            e_colptr,
            e_entries,
            cones,
            blocks,
            s_colptr,
            s_rowidx,
            s_diag,
            symbolic,
            fingerprint: Fingerprint::of(problem),
        })
    }

    /// Entries in the factor of `S`.
    pub fn factor_nnz(&self) -> usize {
        self.symbolic.len_val()
    }
}

/// The rows of a program: the equalities and the other cones.
struct Rows {
    eq_rows: Vec<usize>,
    eq_of_row: Vec<usize>,
    cones: Vec<Cone>,
    cone_of_row: Vec<usize>,
}

impl Rows {
    fn of(problem: &Problem) -> Result<Rows, NotStructured> {
        let m = problem.b.len();
        let mut eq_rows = Vec::new();
        let mut eq_of_row = vec![NONE; m];
        let mut cones = Vec::new();
        let mut row = 0;
        for meta in &problem.cons {
            let h = meta.handle;
            match h.kind {
                ConeKind::Zero => {
                    for r in row..row + h.len {
                        eq_of_row[r] = eq_rows.len();
                        eq_rows.push(r);
                    }
                }
                ConeKind::Nonnegative => {
                    for r in row..row + h.len {
                        cones.push(Cone {
                            start: r,
                            dim: 1,
                            soc: false,
                        });
                    }
                }
                ConeKind::SecondOrder { dim, count } => {
                    if dim > MAX_DIM {
                        return Err(NotStructured(format!(
                            "second-order cones of dimension {dim} (at most {MAX_DIM})"
                        )));
                    }
                    for k in 0..count {
                        cones.push(Cone {
                            start: row + k * dim,
                            dim,
                            soc: true,
                        });
                    }
                }
            }
            row += h.len;
        }
        let mut cone_of_row = vec![NONE; m];
        for (i, c) in cones.iter().enumerate() {
            for r in c.start..c.start + c.dim {
                cone_of_row[r] = i;
            }
        }

        Ok(Rows {
            eq_rows,
            eq_of_row,
            cones,
            cone_of_row,
        })
    }

    /// Renumbers the equalities: equality `e` becomes `new[e]`.
    fn renumber(&mut self, new: &[usize]) {
        let mut eq_rows = vec![0; self.eq_rows.len()];
        for (e, &row) in self.eq_rows.iter().enumerate() {
            eq_rows[new[e]] = row;
            self.eq_of_row[row] = new[e];
        }
        self.eq_rows = eq_rows;
    }
}

/// The blocks: variables joined by P's entries and by the cones. Returns the blocks (their
/// variables only), the block of each variable and the first variable of each cone.
#[allow(clippy::type_complexity)]
fn find_blocks(
    problem: &Problem,
    rows: &Rows,
) -> Result<(Vec<Block>, Vec<usize>, Vec<usize>), NotStructured> {
    let n = problem.c.len();
    let (a, p) = (&problem.a, &problem.p);
    let (cones, cone_of_row) = (&rows.cones, &rows.cone_of_row);
    let mut parent: Vec<usize> = (0..n).collect();
    for j in 0..n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            union(&mut parent, p.rowval[k], j);
        }
    }
    let mut first_var_of_cone = vec![NONE; cones.len()];
    for j in 0..n {
        for k in a.colptr[j]..a.colptr[j + 1] {
            let c = cone_of_row[a.rowval[k]];
            if c == NONE {
                continue;
            }
            if first_var_of_cone[c] == NONE {
                first_var_of_cone[c] = j;
            } else {
                union(&mut parent, first_var_of_cone[c], j);
            }
        }
    }
    // The root of a component is its smallest variable (unions keep the smaller root), so
    // it is met first and names the block of all the others.
    let mut block_of = vec![NONE; n];
    let mut blocks: Vec<Block> = Vec::new();
    for j in 0..n {
        let r = find(&mut parent, j);
        if block_of[r] == NONE {
            block_of[r] = blocks.len();
            blocks.push(Block {
                vars: Vec::new(),
                p_idx: Vec::new(),
                cones: Vec::new(),
                rows: Vec::new(),
                e_idx: Vec::new(),
                s_pos: Vec::new(),
            });
        }
        let b = block_of[r];
        block_of[j] = b;
        blocks[b].vars.push(j);
        if blocks[b].vars.len() > MAX_BLOCK {
            return Err(NotStructured(format!(
                "a block of more than {MAX_BLOCK} variables joined by P and the cones"
            )));
        }
    }
    let mut local = vec![NONE; n];
    for b in &blocks {
        for (i, &v) in b.vars.iter().enumerate() {
            local[v] = i;
        }
    }

    Ok((blocks, block_of, first_var_of_cone))
}

/// Each block's entries of P and E, and each cone's rows of A by block column; returns the
/// cones with their blocks.
fn index_entries(
    problem: &Problem,
    rows: &Rows,
    blocks: &mut [Block],
    block_of: &[usize],
    first_var_of_cone: &[usize],
) -> Vec<ConeBlock> {
    let n = problem.c.len();
    let (a, p) = (&problem.a, &problem.p);
    let (eq_of_row, cone_of_row) = (&rows.eq_of_row, &rows.cone_of_row);
    let cones = rows.cones.clone();
    let mut local = vec![NONE; n];
    for b in blocks.iter() {
        for (i, &v) in b.vars.iter().enumerate() {
            local[v] = i;
        }
    }
    // P's entries by block.
    for b in blocks.iter_mut() {
        let bs = b.vars.len();
        b.p_idx = vec![NONE; bs * bs];
    }
    for j in 0..n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            let i = p.rowval[k];
            let b = &mut blocks[block_of[j]];
            let bs = b.vars.len();
            let (li, lj) = (local[i], local[j]);
            b.p_idx[li * bs + lj] = k;
            b.p_idx[lj * bs + li] = k;
        }
    }

    // Cones by block, and their rows of A.
    let mut cone_blocks: Vec<ConeBlock> = cones
        .into_iter()
        .enumerate()
        .map(|(i, cone)| {
            let v = first_var_of_cone[i];
            let block = if v == NONE { NONE } else { block_of[v] };
            let bs = if block == NONE {
                0
            } else {
                blocks[block].vars.len()
            };
            ConeBlock {
                g_idx: vec![NONE; cone.dim * bs],
                cone,
                block,
            }
        })
        .collect();
    for (i, c) in cone_blocks.iter().enumerate() {
        if c.block != NONE {
            blocks[c.block].cones.push(i);
        }
    }
    // Equality rows by block.
    for j in 0..n {
        for k in a.colptr[j]..a.colptr[j + 1] {
            let r = a.rowval[k];
            let b = block_of[j];
            let e = eq_of_row[r];
            if e != NONE {
                blocks[b].rows.push(e);
            } else {
                let c = &mut cone_blocks[cone_of_row[r]];
                let bs = blocks[b].vars.len();
                c.g_idx[(r - c.cone.start) * bs + local[j]] = k;
            }
        }
    }
    for b in blocks.iter_mut() {
        b.rows.sort_unstable();
        b.rows.dedup();
        b.e_idx = vec![NONE; b.rows.len() * b.vars.len()];
    }
    for j in 0..n {
        for k in a.colptr[j]..a.colptr[j + 1] {
            let e = eq_of_row[a.rowval[k]];
            if e == NONE {
                continue;
            }
            let b = &mut blocks[block_of[j]];
            let r = b.rows.binary_search(&e).expect("row recorded above");
            let bs = b.vars.len();
            b.e_idx[r * bs + local[j]] = k;
        }
    }

    cone_blocks
}

/// S's lower pattern (column pointers, rows, the diagonal's positions): the union of rows²
/// over blocks, and the diagonal; fills each block's `s_pos`. A block's rows need not be
/// ascending: its pair (r, q) is the entry (max, min) of the lower triangle.
fn s_pattern(ne: usize, blocks: &mut [Block]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let mut cols: Vec<Vec<usize>> = (0..ne).map(|i| vec![i]).collect();
    for b in blocks.iter() {
        for (ri, &r) in b.rows.iter().enumerate() {
            for &q in &b.rows[..=ri] {
                cols[r.min(q)].push(r.max(q));
            }
        }
    }
    let mut s_colptr = Vec::with_capacity(ne + 1);
    let mut s_rowidx = Vec::new();
    s_colptr.push(0);
    for col in &mut cols {
        col.sort_unstable();
        col.dedup();
        s_rowidx.extend_from_slice(col);
        s_colptr.push(s_rowidx.len());
    }
    drop(cols);
    let pos = |r: usize, q: usize| -> usize {
        let (r, q) = (r.max(q), r.min(q));
        let range = s_colptr[q]..s_colptr[q + 1];
        s_colptr[q]
            + s_rowidx[range]
                .binary_search(&r)
                .expect("entry in S's pattern")
    };
    let s_diag: Vec<usize> = (0..ne).map(|i| pos(i, i)).collect();
    for b in blocks.iter_mut() {
        let mut s_pos = Vec::with_capacity(b.rows.len() * (b.rows.len() + 1) / 2);
        for (ri, &r) in b.rows.iter().enumerate() {
            for &q in &b.rows[..=ri] {
                s_pos.push(pos(r, q));
            }
        }
        b.s_pos = s_pos;
    }

    (s_colptr, s_rowidx, s_diag)
}

/// The supernodal symbolic Cholesky factorisation of S, already in its factor's order, from
/// its lower pattern (supernodal as the ordered analysis chose: faer's choice rests on a flop
/// count, which an unordered analysis takes from the column counts and AMD from its own
/// elimination, so the two may choose differently). faer reads the pattern of an unordered analysis as
/// the upper triangle whatever side it is told, so it is handed the transpose.
fn supernodal_symbolic(
    s_colptr: &[usize],
    s_rowidx: &[usize],
) -> Result<SymbolicCholesky<usize>, NotStructured> {
    let ne = s_colptr.len() - 1;
    let mut colptr = vec![0; ne + 1];
    for &r in s_rowidx {
        colptr[r + 1] += 1;
    }
    for i in 0..ne {
        colptr[i + 1] += colptr[i];
    }
    let mut next = colptr.clone();
    let mut rowidx = vec![0; s_rowidx.len()];
    for q in 0..ne {
        for &r in &s_rowidx[s_colptr[q]..s_colptr[q + 1]] {
            rowidx[next[r]] = q;
            next[r] += 1;
        }
    }
    let pattern = SymbolicSparseColMatRef::new_checked(ne, ne, &colptr, None, &rowidx);
    factorize_symbolic_cholesky(
        pattern,
        Side::Upper,
        SymmetricOrdering::Identity,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        },
    )
    .map_err(|e| NotStructured(format!("the symbolic factorisation failed: {e:?}")))
}

/// The symbolic Cholesky factorisation of S in the asked-for ordering (AMD where nested
/// dissection has no coordinates).
fn symbolic_factor(
    s_colptr: &[usize],
    s_rowidx: &[usize],
    ordering: Ordering,
    coords: Option<&[[f64; 2]]>,
) -> Result<SymbolicCholesky<usize>, NotStructured> {
    let ne = s_colptr.len() - 1;
    let pattern = SymbolicSparseColMatRef::new_checked(ne, ne, s_colptr, None, s_rowidx);
    let symbolic = match (ordering, coords) {
        (Ordering::NestedDissection, Some(xy)) if xy.len() == ne => {
            let (fwd, inv) = super::ordering::nested_dissection(xy, s_colptr, s_rowidx);
            let perm = Perm::new_checked(fwd.into_boxed_slice(), inv.into_boxed_slice(), ne);
            factorize_symbolic_cholesky(
                pattern,
                Side::Lower,
                SymmetricOrdering::Custom(perm.as_ref()),
                CholeskySymbolicParams::default(),
            )
        }
        _ => factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        ),
    }
    .map_err(|e| NotStructured(format!("the symbolic factorisation failed: {e:?}")))?;
    Ok(symbolic)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structured::ipm;
    use crate::structured::kkt::Kkt;
    use crate::{Backend, ProblemBuilder, Settings, SolveStatus};
    use faer24::Par;

    /// A dynamic step's program on a `w × w` grid of nodes: per node a stress block of three
    /// with its yield cone, coupled to its own and its four neighbours' two equilibrium rows,
    /// and per row an inertia variable (a block of one, without a cone).
    fn grid_program(w: usize) -> Problem {
        let nodes = w * w;
        let rows = 2 * nodes;
        let mut pb = ProblemBuilder::new();
        let sigma = pb.add_variables("stress", 3 * nodes).unwrap();
        let r = pb.add_variables("inertia", rows).unwrap();
        let eq = pb.add_equalities("equilibrium", rows).unwrap();
        let cones = pb.add_second_order_cones("yield", 3, nodes).unwrap();
        // A deterministic spread of values in [-1, 1).
        let mut seed = 12345u64;
        let mut value = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for k in 0..nodes {
            let d = [
                1.0 + value().abs(),
                1.0 + value().abs(),
                1.0 + value().abs(),
            ];
            let block = [d[0], 0.2, 0.0, 0.2, d[1], 0.0, 0.0, 0.0, d[2]];
            pb.add_quadratic_dense(sigma, &[3 * k, 3 * k + 1, 3 * k + 2], &block)
                .unwrap();
            let (x, y) = (k % w, k / w);
            let mut touched = vec![k];
            if x > 0 {
                touched.push(k - 1);
            }
            if x + 1 < w {
                touched.push(k + 1);
            }
            if y > 0 {
                touched.push(k - w);
            }
            if y + 1 < w {
                touched.push(k + w);
            }
            for &nb in &touched {
                for d in 0..2 {
                    for i in 0..3 {
                        pb.add_coefficient(eq, 2 * nb + d, sigma, 3 * k + i, value())
                            .unwrap();
                    }
                }
            }
            let c = 1.0 + value().abs();
            pb.add_row(
                cones,
                3 * k,
                &[(sigma, 3 * k, 0.3), (sigma, 3 * k + 1, 0.3)],
                c,
            )
            .unwrap();
            pb.add_row(
                cones,
                3 * k + 1,
                &[(sigma, 3 * k, -1.0), (sigma, 3 * k + 1, 1.0)],
                0.0,
            )
            .unwrap();
            pb.add_row(cones, 3 * k + 2, &[(sigma, 3 * k + 2, -2.0)], 0.0)
                .unwrap();
        }
        for row in 0..rows {
            pb.add_rhs(eq, row, value()).unwrap();
            pb.add_coefficient(eq, row, r, row, 1.0).unwrap();
            pb.add_quadratic(r, row, r, row, 1.0 + value().abs())
                .unwrap();
        }
        pb.build().unwrap()
    }

    #[test]
    fn s_numbered_in_its_factor_order_solves_the_same_bit_for_bit() {
        let problem = grid_program(30);
        let settings = Settings {
            backend: Backend::Structured,
            ..Settings::default()
        };
        let ordered = Analysis::with_factor_order(&problem, Ordering::Amd, None, true).unwrap();
        let permuted = Analysis::with_factor_order(&problem, Ordering::Amd, None, false).unwrap();
        assert!(matches!(
            ordered.symbolic.raw(),
            SymbolicCholeskyRaw::Supernodal(_)
        ));
        assert!(ordered.symbolic.perm().is_none(), "S is not renumbered");
        assert!(permuted.symbolic.perm().is_some());
        assert_eq!(ordered.factor_nnz(), permuted.factor_nnz());
        let solve =
            |an: &Analysis| ipm::solve(&problem, an, &mut Kkt::new(an, Par::Seq), &settings, None);
        let (a, b) = (solve(&ordered), solve(&permuted));
        assert_eq!(a.status, SolveStatus::Solved);
        assert!(a.iterations > 5);
        assert_eq!(a.iterations, b.iterations);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.x), bits(&b.x));
        assert_eq!(bits(&a.z), bits(&b.z));
    }
}
