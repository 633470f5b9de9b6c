//! A nested-dissection ordering of `S` from coordinates attached to its unknowns.
//!
//! Recursive coordinate bisection: the unknowns are split at the median of the longer side of
//! their bounding box; the separator is the set of unknowns of the lower half that `S`
//! couples to the upper half; each half is ordered before the separator, recursively, down
//! to pieces of [`LEAF`] unknowns, which keep their order.

/// The size below which a piece is not split again.
const LEAF: usize = 64;

/// The ordering as (forward, inverse): `forward[i]` is the unknown placed at position `i`.
pub(crate) fn nested_dissection(
    xy: &[[f64; 2]],
    colptr: &[usize],
    rowidx: &[usize],
) -> (Vec<usize>, Vec<usize>) {
    let n = xy.len();
    // Full adjacency from the lower triangle.
    let mut deg = vec![0usize; n];
    for j in 0..n {
        for &i in &rowidx[colptr[j]..colptr[j + 1]] {
            if i != j {
                deg[i] += 1;
                deg[j] += 1;
            }
        }
    }
    let mut adj_ptr = vec![0usize; n + 1];
    for i in 0..n {
        adj_ptr[i + 1] = adj_ptr[i] + deg[i];
    }
    let mut fill = adj_ptr.clone();
    let mut adj = vec![0usize; adj_ptr[n]];
    for j in 0..n {
        for &i in &rowidx[colptr[j]..colptr[j + 1]] {
            if i != j {
                adj[fill[i]] = j;
                fill[i] += 1;
                adj[fill[j]] = i;
                fill[j] += 1;
            }
        }
    }
    let mut side = vec![0u8; n];
    let mut order = Vec::with_capacity(n);
    let all: Vec<usize> = (0..n).collect();
    dissect(all, xy, &adj_ptr, &adj, &mut side, &mut order);
    let mut inverse = vec![0usize; n];
    for (pos, &i) in order.iter().enumerate() {
        inverse[i] = pos;
    }
    (order, inverse)
}

fn dissect(
    mut ids: Vec<usize>,
    xy: &[[f64; 2]],
    adj_ptr: &[usize],
    adj: &[usize],
    side: &mut [u8],
    order: &mut Vec<usize>,
) {
    if ids.len() <= LEAF {
        order.extend_from_slice(&ids);
        return;
    }
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for &i in &ids {
        for d in 0..2 {
            lo[d] = lo[d].min(xy[i][d]);
            hi[d] = hi[d].max(xy[i][d]);
        }
    }
    let axis = if hi[0] - lo[0] >= hi[1] - lo[1] { 0 } else { 1 };
    // A total order (coordinate, then index) so that the split is deterministic.
    ids.sort_unstable_by(|&a, &b| xy[a][axis].total_cmp(&xy[b][axis]).then(a.cmp(&b)));
    let half = ids.len() / 2;
    let (left, right) = ids.split_at(half);
    // 1: left, 2: right, 3: separator; 0 outside this piece.
    for &i in left {
        side[i] = 1;
    }
    for &i in right {
        side[i] = 2;
    }
    let mut sep = Vec::new();
    for &i in left {
        if adj[adj_ptr[i]..adj_ptr[i + 1]]
            .iter()
            .any(|&j| side[j] == 2)
        {
            sep.push(i);
        }
    }
    for &i in &sep {
        side[i] = 3;
    }
    let l: Vec<usize> = left.iter().copied().filter(|&i| side[i] == 1).collect();
    let r: Vec<usize> = right.to_vec();
    for &i in &ids {
        side[i] = 0;
    }
    if l.is_empty() || sep.len() * 2 > ids.len() {
        // No useful split (a dense piece): keep the order.
        order.extend_from_slice(&ids);
        return;
    }
    dissect(l, xy, adj_ptr, adj, side, order);
    dissect(r, xy, adj_ptr, adj, side, order);
    order.extend_from_slice(&sep);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ordering_is_a_permutation_and_puts_a_separator_last() {
        // A 20 × 20 grid with 5-point coupling.
        let w = 20;
        let n = w * w;
        let xy: Vec<[f64; 2]> = (0..n).map(|i| [(i % w) as f64, (i / w) as f64]).collect();
        let mut colptr = vec![0];
        let mut rowidx = Vec::new();
        for j in 0..n {
            rowidx.push(j);
            if j % w + 1 < w {
                rowidx.push(j + 1);
            }
            if j + w < n {
                rowidx.push(j + w);
            }
            colptr.push(rowidx.len());
        }
        let (fwd, inv) = nested_dissection(&xy, &colptr, &rowidx);
        let mut seen = vec![false; n];
        for (p, &i) in fwd.iter().enumerate() {
            assert!(!seen[i]);
            seen[i] = true;
            assert_eq!(inv[i], p);
        }
        // The top-level separator is a grid line of 20 unknowns: the last 20 share x.
        let last: Vec<f64> = fwd[n - w..].iter().map(|&i| xy[i][0]).collect();
        assert!(last.iter().all(|&x| x == last[0]), "{last:?}");
    }
}
