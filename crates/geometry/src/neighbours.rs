//! Proximity on point sets through uniform grids of buckets: the nearest point of a set to
//! each query, and the points of different groups that coincide (one site).

use std::collections::HashMap;

use crate::primitives::{Point, distance};

/// For each of `queries`, the index of the nearest of `points` (ties to the lower index;
/// empty if `points` is). Through a uniform grid of buckets about one mean spacing wide,
/// searched in rings outwards: about O(points + queries) for evenly spread points.
pub fn nearest_points(points: &[Point], queries: &[Point]) -> Vec<usize> {
    if points.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points.iter().chain(queries) {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(f64::MIN_POSITIVE);
    let cell = (area / points.len() as f64)
        .sqrt()
        .max(1e-12 * (hi[0] - lo[0] + hi[1] - lo[1]));
    let cols = (((hi[0] - lo[0]) / cell) as usize + 1).min(1 << 15);
    let rows = (((hi[1] - lo[1]) / cell) as usize + 1).min(1 << 15);
    let at = |p: Point| {
        let i = (((p[0] - lo[0]) / cell) as usize).min(cols - 1);
        let j = (((p[1] - lo[1]) / cell) as usize).min(rows - 1);
        (i, j)
    };
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); cols * rows];
    for (k, &p) in points.iter().enumerate() {
        let (i, j) = at(p);
        buckets[j * cols + i].push(k);
    }
    let nearest = |q: Point| {
        let (qi, qj) = at(q);
        let mut best = (f64::INFINITY, usize::MAX);
        // Rings of buckets outwards until the ring lies beyond the best distance found.
        for r in 0..cols.max(rows) {
            if best.1 != usize::MAX && (r as f64 - 1.0) * cell > best.0.sqrt() {
                break;
            }
            let (i0, i1) = (qi.saturating_sub(r), (qi + r).min(cols - 1));
            let (j0, j1) = (qj.saturating_sub(r), (qj + r).min(rows - 1));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let on_ring = i + r == qi || i == qi + r || j + r == qj || j == qj + r;
                    if !on_ring {
                        continue;
                    }
                    for &k in &buckets[j * cols + i] {
                        let p = points[k];
                        let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                        if d < best.0 || (d == best.0 && k < best.1) {
                            best = (d, k);
                        }
                    }
                }
            }
        }
        best.1
    };
    queries.iter().map(|&q| nearest(q)).collect()
}

/// The site of each point when points of different groups (bodies filled apart, sharing
/// an edge) that coincide are one: the point itself, or the lowest-index earlier site of
/// another group within `fraction` × the smaller of the two spacings. Points of one group
/// never merge; with a single group every point is its own site.
///
/// `group` and `spacing` have one entry per point; spacings are positive. Through a hash
/// grid of buckets one spacing wide, only looked up, so no result depends on its order.
pub fn coincident_sites(
    points: &[Point],
    group: &[usize],
    spacing: &[f64],
    fraction: f64,
) -> Vec<usize> {
    let n = points.len();
    let mut site: Vec<usize> = (0..n).collect();
    if group.iter().all(|&g| Some(&g) == group.first()) {
        return site;
    }
    // Wide enough that the coincidence radius never exceeds one bucket.
    let smallest = spacing.iter().copied().fold(f64::INFINITY, f64::min);
    let largest = spacing.iter().copied().fold(0.0, f64::max);
    let cell = smallest.max(fraction * largest);
    let key = |p: Point| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for k in 0..n {
        let p = points[k];
        let (cx, cy) = key(p);
        let coincident = (cx - 1..=cx + 1)
            .flat_map(|x| (cy - 1..=cy + 1).map(move |y| (x, y)))
            .filter_map(|cell| grid.get(&cell))
            .flatten()
            .copied()
            .filter(|&j| {
                group[j] != group[k]
                    && distance(p, points[j]) <= fraction * spacing[j].min(spacing[k])
            })
            .min();
        match coincident {
            Some(j) => site[k] = j,
            None => grid.entry((cx, cy)).or_default().push(k),
        }
    }
    site
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_points_match_a_brute_force_search() {
        // A scrambled lattice with duplicates and queries inside and outside its box.
        let points: Vec<Point> = (0..400)
            .map(|k| {
                let t = k as f64;
                [
                    (t * 0.618_034).fract() * 10.0,
                    (t * 0.414_214).fract() * 4.0,
                ]
            })
            .chain([[1.0, 1.0], [1.0, 1.0]])
            .collect();
        let queries: Vec<Point> = (0..300)
            .map(|k| {
                let t = k as f64;
                [
                    (t * 0.2971).fract() * 14.0 - 2.0,
                    (t * 0.8413).fract() * 8.0 - 2.0,
                ]
            })
            .chain([[1.0, 1.0]])
            .collect();
        let found = nearest_points(&points, &queries);
        for (q, &k) in queries.iter().zip(&found) {
            let d = |p: Point| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            let brute = (0..points.len())
                .min_by(|&a, &b| d(points[a]).total_cmp(&d(points[b])).then(a.cmp(&b)))
                .unwrap();
            assert_eq!(k, brute, "query {q:?}");
        }
        assert!(nearest_points(&[], &queries).is_empty());
    }

    #[test]
    fn coincident_points_of_other_groups_become_one_site() {
        let points = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1e-9], // group 1, on point 1
            [1.0, 0.0],  // group 2, on points 1 and 2: the lowest site
            [0.0, 0.0],  // group 0 again: same group as point 0, kept
            [2.0, 0.0],
        ];
        let group = [0, 0, 1, 2, 0, 1];
        let sites = coincident_sites(&points, &group, &[1.0; 6], 1e-6);
        assert_eq!(sites, [0, 1, 1, 1, 4, 5]);
        // A single group: nothing merges.
        assert_eq!(
            coincident_sites(&points, &[3; 6], &[1.0; 6], 1e-6),
            [0, 1, 2, 3, 4, 5]
        );
        // Beyond the fraction of the smaller spacing: apart.
        let far = [[0.0, 0.0], [0.0, 0.15]];
        assert_eq!(coincident_sites(&far, &[0, 1], &[1.0, 0.1], 1.0), [0, 1]);
        assert_eq!(coincident_sites(&far, &[0, 1], &[1.0, 0.2], 1.0), [0, 0]);
    }
}
