//! Validated simple polygons (no holes), stored counter-clockwise.

use crate::error::GeometryError;
use crate::primitives::{
    Point, distance_to_polygon_boundary, point_in_polygon, polygon_perimeter, polygon_signed_area,
    segments_intersect,
};

/// A simple polygon (no holes, not self-intersecting, non-zero area), its vertices stored
/// counter-clockwise whatever the input orientation.
///
/// Serialises as its vertex list; deserialising validates through [`Polygon::new`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Vec<Point>", into = "Vec<Point>")]
pub struct Polygon {
    vertices: Vec<Point>,
}

impl Polygon {
    /// Validates and normalises a polygon.
    ///
    /// A last vertex equal to the first (an explicitly closed ring) is dropped. Errors, each
    /// naming the problem: fewer than 3 vertices, a non-finite vertex, a zero-length edge,
    /// zero area (|A| ≤ 10⁻¹² × the squared bounding-box diagonal), edges that cross, touch
    /// or overlap. Clockwise input is reversed to counter-clockwise (vertex 0 stays first).
    ///
    /// The intersection test compares every pair of edges: O(m²) for m vertices, which is
    /// meant for scene outlines (tens to thousands of vertices).
    pub fn new(mut vertices: Vec<Point>) -> Result<Self, GeometryError> {
        const WHAT: &str = "polygon";
        for (index, v) in vertices.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(GeometryError::NonFinitePoint {
                    what: WHAT,
                    index,
                    x: v[0],
                    y: v[1],
                });
            }
        }
        if vertices.len() > 3 && vertices.first() == vertices.last() {
            vertices.pop();
        }
        let m = vertices.len();
        if m < 3 {
            return Err(GeometryError::TooFewVertices {
                what: WHAT,
                min: 3,
                got: m,
            });
        }
        for i in 0..m {
            if vertices[i] == vertices[(i + 1) % m] {
                return Err(GeometryError::ZeroLengthEdge {
                    what: WHAT,
                    index: i,
                    next: (i + 1) % m,
                });
            }
        }
        let area = polygon_signed_area(&vertices);
        let (lo, hi) = bounding_box(&vertices);
        let diag2 = (hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2);
        if !(area.abs() > 1e-12 * diag2) {
            return Err(GeometryError::ZeroArea { area });
        }
        if let Some((first, second)) = first_self_intersection(&vertices) {
            return Err(GeometryError::SelfIntersecting { first, second });
        }
        if area < 0.0 {
            vertices[1..].reverse();
        }
        Ok(Self { vertices })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// The area (positive).
    pub fn area(&self) -> f64 {
        polygon_signed_area(&self.vertices)
    }

    /// The perimeter.
    pub fn perimeter(&self) -> f64 {
        polygon_perimeter(&self.vertices)
    }

    /// Whether `p` is inside (see [`point_in_polygon`] for points on the boundary).
    pub fn contains(&self, p: Point) -> bool {
        point_in_polygon(p, &self.vertices)
    }

    /// Distance from `p` to the polygon's boundary.
    pub fn distance_to_boundary(&self, p: Point) -> f64 {
        distance_to_polygon_boundary(p, &self.vertices)
    }

    /// The axis-aligned bounding box, `(min, max)`.
    pub fn bounding_box(&self) -> (Point, Point) {
        bounding_box(&self.vertices)
    }
}

crate::vertex_list!(Polygon);

/// Axis-aligned bounding box `(min, max)` of a non-empty point slice (empty: infinities).
pub(crate) fn bounding_box(points: &[Point]) -> (Point, Point) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The first pair of edges `(i, j)`, `i < j`, that meet other than at the vertex shared by
/// neighbours; neighbours that fold back onto each other count as meeting.
fn first_self_intersection(v: &[Point]) -> Option<(usize, usize)> {
    let m = v.len();
    let edge = |i: usize| (v[i], v[(i + 1) % m]);
    for i in 0..m {
        let (a, b) = edge(i);
        for j in (i + 1)..m {
            let (c, d) = edge(j);
            let adjacent_after = j == i + 1; // b == c
            let adjacent_before = i == 0 && j == m - 1; // d == a
            if adjacent_after || adjacent_before {
                // Share one vertex; they may only meet there. They overlap when collinear
                // and pointing back: the far vertex of one lies on the other.
                let (shared, p, q) = if adjacent_after { (b, a, d) } else { (a, b, c) };
                if on_segment_collinear(p, shared, q) || on_segment_collinear(q, shared, p) {
                    return Some((i, j));
                }
                continue;
            }
            if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Whether `r` lies on the closed segment `p q` (exactly collinear and within it).
fn on_segment_collinear(p: Point, q: Point, r: Point) -> bool {
    crate::primitives::exact_orient2d(p, q, r) == 0.0
        && r[0] >= p[0].min(q[0])
        && r[0] <= p[0].max(q[0])
        && r[1] >= p[1].min(q[1])
        && r[1] <= p[1].max(q[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by `cargo xtask fuzz` (polygon target, seed 1000272): a star with extra
    /// vertices on one edge out of order, so that the edge runs out, back and out again along
    /// nearly one line (slope ≈ −0.4248, coordinates ~10⁷-10⁸ m). Edges 1 → 2 and 3 → 4 cross
    /// at a tiny angle, which the rounded orientations took for apart: it was accepted.
    #[test]
    fn edges_crossing_at_a_tiny_angle_are_refused() {
        let v = vec![
            [22293380.06271651, 98396670.92653383],
            [48748615.8368823, -6373854.7608769],
            [72487871.33026268, -16459098.828540677],
            [50915444.09768496, -7294397.187702367],
            [80362614.02037092, -19804557.66240927],
            [26978461.087542646, -145826964.36792865],
            [11493621.900621934, -182381570.83024567],
            [-4738024.0452158805, -175696345.5119949],
            [-6403076.91920447, -175010570.7195581],
            [-112987824.0416004, -46385040.44945103],
            [-186298763.79845104, 42085953.34102341],
            [-143497550.04965127, 291203357.23831815],
            [-6220671.133538901, 248708210.9580685],
            [3083434.54463857, 245828051.27697128],
            [3775128.5332468464, 220957976.4242694],
            [5252589.152878009, 167835415.2811861],
            [5313604.686857162, 165641582.57159105],
        ];
        let e = Polygon::new(v).unwrap_err();
        assert!(
            matches!(
                e,
                GeometryError::SelfIntersecting {
                    first: 1,
                    second: 3
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn normalises_orientation_and_closing_vertex() {
        let cw = vec![[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0], [0.0, 0.0]];
        let p = Polygon::new(cw).unwrap();
        assert_eq!(p.vertices().len(), 4);
        assert_eq!(p.vertices()[0], [0.0, 0.0]);
        assert_eq!(p.area(), 2.0);
        assert_eq!(p.perimeter(), 6.0);
        assert!(p.contains([1.0, 0.5]));
        assert_eq!(p.bounding_box(), ([0.0, 0.0], [2.0, 1.0]));
    }

    #[test]
    fn rejects_bad_polygons_naming_the_problem() {
        let e = Polygon::new(vec![[0.0, 0.0], [1.0, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::TooFewVertices { got: 2, .. }),
            "{e}"
        );
        let e = Polygon::new(vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFinitePoint { index: 1, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("polygon[1]"));
        let e = Polygon::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::ZeroLengthEdge { index: 1, .. }),
            "{e}"
        );
        let e = Polygon::new(vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).unwrap_err();
        assert!(matches!(e, GeometryError::ZeroArea { .. }), "{e}");
        // A bow tie (lopsided, so that its signed area is not zero).
        let e = Polygon::new(vec![[0.0, 0.0], [3.0, 1.0], [3.0, 0.0], [0.0, 2.0]]).unwrap_err();
        assert!(matches!(e, GeometryError::SelfIntersecting { .. }), "{e}");
        assert!(e.to_string().contains("self-intersecting"));
        // A vertex touching a non-adjacent edge.
        let e = Polygon::new(vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [2.0, 0.0],
            [0.0, 2.0],
        ])
        .unwrap_err();
        assert!(matches!(e, GeometryError::SelfIntersecting { .. }), "{e}");
        // A spike folding back onto the previous edge.
        let e = Polygon::new(vec![[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap_err();
        assert!(matches!(e, GeometryError::SelfIntersecting { .. }), "{e}");
    }

    #[test]
    fn accepts_non_convex_polygon() {
        let l = Polygon::new(vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ])
        .unwrap();
        assert_eq!(l.area(), 3.0);
        assert!(!l.contains([1.5, 1.5]));
        assert!(l.contains([0.5, 1.5]));
    }
}
