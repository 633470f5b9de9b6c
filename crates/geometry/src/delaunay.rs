//! Delaunay triangulation of a point set, with spade's bulk loader.
//!
//! Points closer than a merge distance (exact duplicates included) are merged before
//! triangulating: of each cluster the lowest index is kept and the others are reported in
//! [`Triangulation::merged`] and belong to no triangle. Clusters are found by single
//! linkage over the Delaunay edges, which is exact because the Euclidean minimum spanning
//! tree is a subgraph of the Delaunay triangulation: two points within the merge distance
//! are always joined by a path of Delaunay edges no longer than that distance.

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation as _};

use crate::error::GeometryError;
use crate::polygon::bounding_box;
use crate::primitives::Point;

/// Default merge distance, relative to the diagonal of the points' bounding box.
pub const DEFAULT_MERGE_RELATIVE: f64 = 1e-9;

/// The largest coordinate magnitude accepted (spade's limit for robust predicates).
pub const MAX_COORDINATE: f64 = spade::MAX_ALLOWED_VALUE;

/// A point merged into another before triangulating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MergedPoint {
    /// The point left out of the triangulation.
    pub index: usize,
    /// The point it was merged into (the lowest index of its cluster), which is kept.
    pub kept: usize,
}

/// A Delaunay triangulation over the indices of the input points.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Triangulation {
    /// The triangles, counter-clockwise (spade's exact orientation predicate), each rotated so
    /// that its smallest index comes first, and sorted: the output does not depend on
    /// spade's internal order.
    pub triangles: Vec<[usize; 3]>,
    /// Points merged into another (ascending by `index`); they are in no triangle.
    pub merged: Vec<MergedPoint>,
}

/// A vertex handed to spade: its position and its index in the caller's slice.
#[derive(Debug, Clone, Copy)]
struct Vertex {
    position: Point2<f64>,
    index: usize,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// Delaunay triangulation with the default merge distance
/// ([`DEFAULT_MERGE_RELATIVE`] × the bounding-box diagonal).
///
/// Errors on a non-finite point or a coordinate above [`MAX_COORDINATE`], naming the point.
/// Fewer than three distinct points, or all points collinear, give no triangles.
pub fn delaunay(points: &[Point]) -> Result<Triangulation, GeometryError> {
    validate_points(points)?;
    let (lo, hi) = bounding_box(points);
    let diag = if points.is_empty() {
        0.0
    } else {
        (hi[0] - lo[0]).hypot(hi[1] - lo[1])
    };
    delaunay_with_merge_distance(points, DEFAULT_MERGE_RELATIVE * diag)
}

/// Delaunay triangulation merging points closer than `merge_distance` (≥ 0; 0 merges exact
/// duplicates only).
///
/// Runs in O(n log n). The points are triangulated scaled by a power of two that brings the
/// largest coordinate to [1, 2) (exact: the same triangles); a coordinate below 2⁻¹⁴² of the
/// largest (spade's smallest accepted value after scaling) is treated as 0.
pub fn delaunay_with_merge_distance(
    points: &[Point],
    merge_distance: f64,
) -> Result<Triangulation, GeometryError> {
    validate_points(points)?;
    if !(merge_distance >= 0.0 && merge_distance.is_finite()) {
        return Err(GeometryError::InvalidParameter {
            name: "merge_distance",
            index: None,
            value: merge_distance,
            requirement: "must be zero or positive, and finite",
        });
    }
    // spade sees the points scaled by a power of two (exact, so every predicate keeps its
    // sign and the triangulation is the same) that brings the largest coordinate to [1, 2):
    // a coordinate is then flushed to 0 only if it is below 2⁻¹⁴² of the largest. Flushing
    // coordinates below 2⁻¹⁴² themselves distorted a cloud 10⁻²⁶ m across, 10⁻⁴³ m thick:
    // its triangles overlapped in the true coordinates.
    let scale = unit_scale(points);
    let flush = |x: f64| {
        let y = x * scale;
        if y.abs() < spade::MIN_ALLOWED_VALUE {
            0.0
        } else {
            y
        }
    };
    let vertex = |index: usize| Vertex {
        position: Point2::new(flush(points[index][0]), flush(points[index][1])),
        index,
    };
    let flushed = |index: usize| [flush(points[index][0]), flush(points[index][1])];

    // 0. All on one line: no triangles, and spade's insertion of exactly collinear points is
    //    quadratic (docs/fuzzing.md), so the line is handled here.
    if let Some(representative) = merged_on_a_line(points, &flushed, merge_distance) {
        return Ok(Triangulation {
            triangles: Vec::new(),
            merged: merged_points(&representative),
        });
    }

    // 1. Exact duplicates: spade's stable bulk loader keeps the lowest index of each set of
    //    identical positions. Only when it dropped some do we work out which they are.
    let mut tri = bulk_load((0..points.len()).map(vertex).collect())?;
    // representative[i] == i for points kept.
    let mut representative: Vec<usize> = (0..points.len()).collect();
    if tri.num_vertices() < points.len() {
        let mut order: Vec<(f64, f64, usize)> = (0..points.len())
            .map(|i| {
                let p = vertex(i).position;
                (p.x, p.y, i)
            })
            .collect();
        order.sort_unstable_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        for w in order.windows(2) {
            if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
                representative[w[1].2] = representative[w[0].2];
            }
        }
    }

    // 2. Near duplicates: union the ends of Delaunay edges no longer than merge_distance.
    if merge_distance > 0.0 {
        let mut close = Vec::new();
        for edge in tri.undirected_edges() {
            let [a, b] = edge.vertices();
            let (i, j) = (a.data().index, b.data().index);
            if crate::primitives::distance(points[i], points[j]) <= merge_distance {
                close.push((i, j));
            }
        }
        if !close.is_empty() {
            let mut dsu = DisjointSets::new(points.len());
            for (i, j) in close {
                dsu.union(i, j);
            }
            let kept: Vec<Vertex> = tri
                .vertices()
                .map(|v| v.data().index)
                .filter(|&i| dsu.find(i) == i)
                .map(vertex)
                .collect();
            for r in representative.iter_mut() {
                *r = dsu.find(*r);
            }
            tri = bulk_load(kept)?;
        }
    }

    let mut triangles: Vec<[usize; 3]> = Vec::with_capacity(tri.num_inner_faces());
    for face in tri.inner_faces() {
        let [a, b, c] = face.vertices().map(|v| v.data().index);
        // spade returns faces counter-clockwise; guard against a convention change with the
        // exact predicate spade itself uses (a rounded cross product has the wrong sign on
        // nearly collinear triangles, and turned such a triangle over).
        let exact = |k: usize| robust::Coord {
            x: flush(points[k][0]),
            y: flush(points[k][1]),
        };
        let t = if robust::orient2d(exact(a), exact(b), exact(c)) < 0.0 {
            [a, c, b]
        } else {
            [a, b, c]
        };
        triangles.push(canonical(t));
    }
    sort_triangles(&mut triangles, points.len());

    Ok(Triangulation {
        triangles,
        merged: merged_points(&representative),
    })
}

/// The power of two that brings the largest coordinate magnitude of `points` to [1, 2)
/// (1 for no points or all at the origin).
fn unit_scale(points: &[Point]) -> f64 {
    let largest = points
        .iter()
        .flat_map(|p| [p[0].abs(), p[1].abs()])
        .fold(0.0f64, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return 1.0;
    }
    // 2^−e for largest in [2^e, 2^(e+1)) (a normal number: |e| ≤ 1000 covers all but
    // the smallest subnormals, which are then brought to about 2⁻⁷⁰).
    let e = (largest.log2().floor() as i32).clamp(-1000, 1000);
    2f64.powi(-e)
}

/// The points whose representative is another, ascending.
fn merged_points(representative: &[usize]) -> Vec<MergedPoint> {
    representative
        .iter()
        .enumerate()
        .filter(|&(i, &r)| r != i)
        .map(|(index, &kept)| MergedPoint { index, kept })
        .collect()
}

/// When the points (as `flushed` gives them) are all on one line, exactly, or fewer than
/// three distinct: each point's representative, as the triangulation would merge them (the
/// lowest index of identical positions, then single linkage at `merge_distance` over
/// neighbours along the line, the Delaunay edges of collinear points). `None` otherwise, in
/// O(n) and usually at the first points.
fn merged_on_a_line(
    points: &[Point],
    flushed: &impl Fn(usize) -> Point,
    merge_distance: f64,
) -> Option<Vec<usize>> {
    let coord = |i: usize| {
        let p = flushed(i);
        robust::Coord { x: p[0], y: p[1] }
    };
    if let Some(b) = (1..points.len()).find(|&k| flushed(k) != flushed(0)) {
        let (a, b) = (coord(0), coord(b));
        if (0..points.len()).any(|c| robust::orient2d(a, b, coord(c)) != 0.0) {
            return None;
        }
    }
    // Along a line, the lexicographic order of (x, y) is the order along it.
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_unstable_by(|&i, &j| {
        let (p, q) = (flushed(i), flushed(j));
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(i.cmp(&j))
    });
    let mut representative: Vec<usize> = (0..points.len()).collect();
    let mut dsu = DisjointSets::new(points.len());
    for w in order.windows(2) {
        if flushed(w[0]) == flushed(w[1]) {
            representative[w[1]] = representative[w[0]];
        } else if merge_distance > 0.0 {
            let (i, j) = (representative[w[0]], w[1]);
            if crate::primitives::distance(points[i], points[j]) <= merge_distance {
                dsu.union(i, j);
            }
        }
    }
    for r in representative.iter_mut() {
        *r = dsu.find(*r);
    }
    Some(representative)
}

/// Rotates a triangle (keeping its orientation) so that its smallest index comes first.
#[inline]
pub(crate) fn canonical([a, b, c]: [usize; 3]) -> [usize; 3] {
    if a <= b && a <= c {
        [a, b, c]
    } else if b <= a && b <= c {
        [b, c, a]
    } else {
        [c, a, b]
    }
}

/// Sorts canonical triangles lexicographically in O(T): a counting sort on the first
/// (smallest) index, then a sort of each small bucket.
fn sort_triangles(triangles: &mut Vec<[usize; 3]>, num_points: usize) {
    let mut start = vec![0usize; num_points + 1];
    for t in triangles.iter() {
        start[t[0] + 1] += 1;
    }
    for i in 0..num_points {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut sorted = vec![[0usize; 3]; triangles.len()];
    for &t in triangles.iter() {
        sorted[next[t[0]]] = t;
        next[t[0]] += 1;
    }
    for i in 0..num_points {
        sorted[start[i]..start[i + 1]].sort_unstable();
    }
    *triangles = sorted;
}

/// spade's stable bulk loader: O(n log n), keeps the lowest index of identical positions.
fn bulk_load(vertices: Vec<Vertex>) -> Result<DelaunayTriangulation<Vertex>, GeometryError> {
    DelaunayTriangulation::<Vertex>::bulk_load_stable(vertices).map_err(|e| {
        GeometryError::Triangulation {
            message: e.to_string(),
        }
    })
}

/// Checks that every point is finite and within [`MAX_COORDINATE`].
pub(crate) fn validate_points(points: &[Point]) -> Result<(), GeometryError> {
    for (index, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(GeometryError::NonFinitePoint {
                what: "points",
                index,
                x: p[0],
                y: p[1],
            });
        }
        for value in *p {
            if value.abs() > MAX_COORDINATE {
                return Err(GeometryError::CoordinateTooLarge {
                    what: "points",
                    index,
                    value,
                    limit: MAX_COORDINATE,
                });
            }
        }
    }
    Ok(())
}

/// Union-find whose representative is always the smallest index of the set.
pub(crate) struct DisjointSets {
    parent: Vec<usize>,
}

impl DisjointSets {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
        }
    }

    pub(crate) fn find(&mut self, mut i: usize) -> usize {
        let mut root = i;
        while self.parent[root] != root {
            root = self.parent[root];
        }
        while self.parent[i] != root {
            let next = self.parent[i];
            self.parent[i] = root;
            i = next;
        }
        root
    }

    pub(crate) fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi] = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::orient2d;

    /// Found by `cargo xtask fuzz` (cloud target, seed 1000433): 3,142 points on a vertical
    /// line took 1.5 s, spade's insertion of exactly collinear points being quadratic (8,000
    /// took 7 s, 10⁵ would take half an hour). The line is now handled before spade, in
    /// linear time and with the same merging.
    #[test]
    fn points_on_a_line_are_merged_without_triangulating() {
        let n = 200_000;
        // A vertical line, shuffled, each point twice, one near duplicate.
        let mut pts: Vec<Point> = (0..n)
            .map(|k| [0.25, ((k * 7919) % n) as f64 * 1e-3])
            .collect();
        pts.extend_from_within(..);
        pts.push([0.25, 5e-13]);
        // Before, this took over an hour (a hang); now well under a second.
        let t = delaunay(&pts).unwrap();
        assert!(t.triangles.is_empty());
        assert_eq!(t.merged.len(), n + 1);
        assert!(
            t.merged[..n]
                .iter()
                .enumerate()
                .all(|(k, m)| m.index == n + k && m.kept == k)
        );
        // (0.25, 0) is point 0; the near duplicate 5·10⁻¹³ from it merges into it.
        assert_eq!(
            t.merged[n],
            MergedPoint {
                index: 2 * n,
                kept: 0
            }
        );
        // A slanted line, exactly (slope 1/2 on a binary grid), each point twice and a near
        // duplicate of (2, 1).
        let line: Vec<Point> = (0..400)
            .map(|k| [((k * 13) % 400) as f64, ((k * 13) % 400) as f64 * 0.5])
            .collect();
        let mut twice = line.clone();
        twice.extend_from_within(..);
        twice.push([2.0 + 1e-12, 1.0]);
        let t = delaunay(&twice).unwrap();
        assert!(t.triangles.is_empty());
        let kept_of = |i: usize| t.merged.iter().find(|m| m.index == i).map(|m| m.kept);
        assert_eq!(
            kept_of(800),
            Some(line.iter().position(|p| *p == [2.0, 1.0]).unwrap())
        );
        // One point off the line: triangles again, through spade.
        twice.push([0.0, 1.0]);
        assert!(!delaunay(&twice).unwrap().triangles.is_empty());
    }

    /// Found by `cargo xtask fuzz` (cloud target, seed 1000572): a nearly collinear cloud
    /// 10⁻²⁶ m long and 10⁻⁴³ m thick. Its coordinates below 1.8·10⁻⁴³ were flushed to 0
    /// for spade, and two triangles that are apart on the flushed points overlapped on the
    /// true ones: the mesh's free boundary "did not close at point 2".
    #[test]
    fn a_cloud_thinner_than_spade_s_smallest_value_is_triangulated_as_it_is() {
        let pts = [
            [1.8030234798011776e-26, -1.491023807406573e-43],
            [1.9031914509012427e-26, 1.569541778311443e-43],
            [1.5025195665009814e-26, -7.940770199585806e-43],
            [2.0033594220013082e-26, -1.4086924437475213e-43],
            [1.702855508701112e-26, 2.022145825103151e-44],
        ];
        let t = delaunay(&pts).unwrap();
        let exact = |p: Point| robust::Coord { x: p[0], y: p[1] };
        for [a, b, c] in &t.triangles {
            assert!(robust::orient2d(exact(pts[*a]), exact(pts[*b]), exact(pts[*c])) > 0.0);
        }
        // Every point is a vertex (none is merged: they are 10⁻²⁷ m apart).
        assert!(t.merged.is_empty());
        let mesh = crate::mesh::TriMesh::from_parts(pts.to_vec(), t.triangles.clone());
        crate::topology::sanity_check(&mesh).unwrap();
        // The same points scaled by 2¹⁰⁰ give the same triangles.
        let big: Vec<Point> = pts
            .iter()
            .map(|p| [p[0] * 2f64.powi(100), p[1] * 2f64.powi(100)])
            .collect();
        assert_eq!(delaunay(&big).unwrap().triangles, t.triangles);
    }

    #[test]
    fn square_gives_two_ccw_triangles() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let t = delaunay(&pts).unwrap();
        assert_eq!(t.triangles.len(), 2);
        assert!(t.merged.is_empty());
        for tri in &t.triangles {
            assert!(orient2d(pts[tri[0]], pts[tri[1]], pts[tri[2]]) > 0.0);
            assert_eq!(tri[0], *tri.iter().min().unwrap());
        }
    }

    #[test]
    fn exact_and_near_duplicates_are_merged_into_the_lowest_index() {
        let pts = [
            [1.0, 0.0],
            [0.0, 0.0],
            [1.0, 1.0],
            [0.0, 0.0],         // 3: exact duplicate of 1
            [1.0, 1.0 + 1e-13], // 4: near duplicate of 2
            [0.0, 1.0],
            [0.0, 0.0], // 6: another duplicate of 1
        ];
        let t = delaunay(&pts).unwrap();
        assert_eq!(
            t.merged,
            vec![
                MergedPoint { index: 3, kept: 1 },
                MergedPoint { index: 4, kept: 2 },
                MergedPoint { index: 6, kept: 1 },
            ]
        );
        assert_eq!(t.triangles.len(), 2);
        for tri in &t.triangles {
            for v in tri {
                assert!(![3, 4, 6].contains(v));
            }
        }
        // With merge distance 0, only exact duplicates go.
        let t0 = delaunay_with_merge_distance(&pts, 0.0).unwrap();
        assert_eq!(t0.merged.len(), 2);
    }

    #[test]
    fn degenerate_inputs_give_no_triangles() {
        assert!(delaunay(&[]).unwrap().triangles.is_empty());
        assert!(delaunay(&[[0.0, 0.0]]).unwrap().triangles.is_empty());
        let line: Vec<Point> = (0..10).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert!(delaunay(&line).unwrap().triangles.is_empty());
        let same = [[1.0, 1.0]; 5];
        let t = delaunay(&same).unwrap();
        assert!(t.triangles.is_empty());
        assert_eq!(t.merged.len(), 4);
    }

    #[test]
    fn bad_points_are_errors() {
        let e = delaunay(&[[0.0, 0.0], [f64::NAN, 1.0], [1.0, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFinitePoint { index: 1, .. }),
            "{e}"
        );
        let e = delaunay(&[[0.0, 0.0], [1.0, 1e61], [1.0, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::CoordinateTooLarge { index: 1, .. }),
            "{e}"
        );
        let e = delaunay_with_merge_distance(&[[0.0, 0.0]], -1.0).unwrap_err();
        assert!(e.to_string().contains("merge_distance"));
        // Tiny coordinates are accepted.
        let t = delaunay(&[[0.0, 0.0], [1e-50, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
        assert_eq!(t.triangles.len(), 1);
    }

    #[test]
    fn union_find_keeps_smallest() {
        let mut d = DisjointSets::new(6);
        d.union(5, 3);
        d.union(3, 4);
        d.union(4, 1);
        assert_eq!(d.find(5), 1);
        assert_eq!(d.find(0), 0);
    }
}
