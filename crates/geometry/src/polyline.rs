//! Polylines: distance, closest point, and the depth of a point below a surface.
//!
//! **Depth convention.** A surface polyline is oriented so that the material lies on its
//! right. For a cliff drawn from inland along the top, over the crest and down the face to
//! the toe, the material is below the top and behind the face, which is on the right of
//! that walk. The depth of a point is its distance to the polyline, positive on the
//! material side (right), negative outside (left). The weathering front of the paper
//! (section 6, eqs. 21-22) is parallel to the initial exposed surface, so the depth below
//! the front is this depth minus `W_front`.
//!
//! Beyond the polyline's ends, where the closest point is an end vertex, the side is taken
//! from the line through the end segment, so a surface can be drawn just past the domain.

use crate::error::GeometryError;
use crate::primitives::{Point, closest_point_on_segment, distance};

/// A validated polyline: at least two finite vertices, no zero-length segment.
///
/// Serialises as its vertex list; deserialising validates through [`Polyline::new`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Vec<Point>", into = "Vec<Point>")]
pub struct Polyline {
    vertices: Vec<Point>,
}

/// The point of a polyline closest to a query point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolylineProjection {
    /// The closest point.
    pub point: Point,
    /// The segment it lies on (segment i joins vertices i and i + 1); on a tie, the lowest.
    pub segment: usize,
    /// Its parameter along the segment, in [0, 1].
    pub t: f64,
    /// The distance from the query point.
    pub distance: f64,
}

fn validate_vertices(what: &'static str, vertices: &[Point]) -> Result<(), GeometryError> {
    for (index, v) in vertices.iter().enumerate() {
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(GeometryError::NonFinitePoint {
                what,
                index,
                x: v[0],
                y: v[1],
            });
        }
    }
    if vertices.len() < 2 {
        return Err(GeometryError::TooFewVertices {
            what,
            min: 2,
            got: vertices.len(),
        });
    }
    if let Some(index) = vertices.windows(2).position(|w| w[0] == w[1]) {
        return Err(GeometryError::ZeroLengthEdge {
            what,
            index,
            next: index + 1,
        });
    }
    Ok(())
}

/// The point of the polyline through `vertices` closest to `p` (ties to the lowest segment),
/// for vertex lists that need not be a validated [`Polyline`]: one vertex is a point, none
/// gives `None`. O(segments).
pub fn closest_point_on_polyline(p: Point, vertices: &[Point]) -> Option<PolylineProjection> {
    let &first = vertices.first()?;
    let mut best = PolylineProjection {
        point: first,
        segment: 0,
        t: 0.0,
        distance: if vertices.len() == 1 {
            distance(p, first)
        } else {
            f64::INFINITY
        },
    };
    for (segment, w) in vertices.windows(2).enumerate() {
        let (q, t) = closest_point_on_segment(p, w[0], w[1]);
        let d = distance(p, q);
        if d < best.distance {
            best = PolylineProjection {
                point: q,
                segment,
                t,
                distance: d,
            };
        }
    }
    Some(best)
}

/// The distance from `p` to the polyline through `vertices` (one vertex: a point; none:
/// infinite), see [`closest_point_on_polyline`].
pub fn distance_to_polyline(p: Point, vertices: &[Point]) -> f64 {
    closest_point_on_polyline(p, vertices).map_or(f64::INFINITY, |c| c.distance)
}

impl Polyline {
    /// Validates a polyline: at least 2 vertices, all finite, consecutive vertices distinct.
    pub fn new(vertices: Vec<Point>) -> Result<Self, GeometryError> {
        validate_vertices("polyline", &vertices)?;
        Ok(Self { vertices })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// Number of segments (vertices − 1).
    pub fn num_segments(&self) -> usize {
        self.vertices.len() - 1
    }

    /// Total length.
    pub fn length(&self) -> f64 {
        self.vertices.windows(2).map(|w| distance(w[0], w[1])).sum()
    }

    /// The same polyline walked the other way (material side swapped).
    pub fn reversed(&self) -> Self {
        let mut vertices = self.vertices.clone();
        vertices.reverse();
        Self { vertices }
    }

    /// The closest point of the polyline to `p`. O(segments).
    pub fn closest_point(&self, p: Point) -> PolylineProjection {
        closest_point_on_polyline(p, &self.vertices).expect("a polyline has two vertices")
    }

    /// Distance from `p` to the polyline.
    pub fn distance(&self, p: Point) -> f64 {
        self.closest_point(p).distance
    }

    /// Signed distance: positive on the right of the polyline (the material side of a
    /// surface), negative on its left, 0 on it. See the module documentation for the
    /// convention at vertices and beyond the ends.
    pub fn signed_distance(&self, p: Point) -> f64 {
        let proj = self.closest_point(p);
        if proj.distance == 0.0 {
            return 0.0;
        }
        let v = &self.vertices;
        let last = v.len() - 1;
        // An interior vertex is closest: use the bisector of the two segments' right
        // normals (the pseudo-normal), which tells the side correctly for every point
        // whose closest point is that vertex.
        let vertex = if proj.t == 1.0 && proj.segment + 1 < last {
            Some(proj.segment + 1)
        } else if proj.t == 0.0 && proj.segment > 0 {
            Some(proj.segment)
        } else {
            None
        };
        let side = match vertex {
            Some(k) => {
                let r1 = right_normal(v[k - 1], v[k]);
                let r2 = right_normal(v[k], v[k + 1]);
                let mut m = [r1[0] + r2[0], r1[1] + r2[1]];
                if m[0].abs() + m[1].abs() < 1e-12 {
                    m = r1; // the polyline folds straight back: use the incoming side
                }
                m[0] * (p[0] - v[k][0]) + m[1] * (p[1] - v[k][1])
            }
            None => {
                let (a, b) = (v[proj.segment], v[proj.segment + 1]);
                let r = right_normal(a, b);
                r[0] * (p[0] - a[0]) + r[1] * (p[1] - a[1])
            }
        };
        if side >= 0.0 {
            proj.distance
        } else {
            -proj.distance
        }
    }

    /// Depth of `p` below this surface polyline (material on its right): the
    /// [`signed_distance`](Self::signed_distance), positive inside the material.
    pub fn depth(&self, p: Point) -> f64 {
        self.signed_distance(p)
    }

    /// [`depth`](Self::depth) of each point, written into `out` (same length as `points`;
    /// extra entries of either are ignored). O(points × segments).
    pub fn depths_into(&self, points: &[Point], out: &mut [f64]) {
        for (o, &p) in out.iter_mut().zip(points) {
            *o = self.depth(p);
        }
    }

    /// [`depth`](Self::depth) of each point.
    pub fn depths(&self, points: &[Point]) -> Vec<f64> {
        points.iter().map(|&p| self.depth(p)).collect()
    }
}

crate::vertex_list!(Polyline);
crate::vertex_list!(GraphPolyline);

/// The unit normal to the right of the direction `a → b`.
fn right_normal(a: Point, b: Point) -> Point {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    [dy / len, -dx / len]
}

/// A polyline that is the graph of a function y(x): x strictly increasing along it.
///
/// Serialises as its vertex list; deserialising validates through [`GraphPolyline::new`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Vec<Point>", into = "Vec<Point>")]
pub struct GraphPolyline {
    vertices: Vec<Point>,
}

impl GraphPolyline {
    /// Validates a graph polyline: at least 2 finite vertices with strictly increasing x.
    pub fn new(vertices: Vec<Point>) -> Result<Self, GeometryError> {
        for (index, v) in vertices.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(GeometryError::NonFinitePoint {
                    what: "polyline",
                    index,
                    x: v[0],
                    y: v[1],
                });
            }
        }
        if vertices.len() < 2 {
            return Err(GeometryError::TooFewVertices {
                what: "polyline",
                min: 2,
                got: vertices.len(),
            });
        }
        if let Some(i) = vertices.windows(2).position(|w| !(w[1][0] > w[0][0])) {
            return Err(GeometryError::NotAGraph { index: i + 1 });
        }
        Ok(Self { vertices })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// The height y(x) by linear interpolation, or `None` outside `[x_first, x_last]`.
    /// O(log segments).
    pub fn height_at(&self, x: f64) -> Option<f64> {
        let v = &self.vertices;
        let (first, last) = (v[0][0], v[v.len() - 1][0]);
        if !(x >= first && x <= last) {
            return None;
        }
        // First vertex with vx > x; x == last falls on the last segment.
        let i = v.partition_point(|q| q[0] <= x).clamp(1, v.len() - 1);
        let (a, b) = (v[i - 1], v[i]);
        let t = (x - a[0]) / (b[0] - a[0]);
        Some(a[1] + t * (b[1] - a[1]))
    }

    /// Vertical depth of `p` below the graph: `y(p.x) − p.y` (positive below), or `None`
    /// when `p.x` is outside the graph's x range.
    pub fn vertical_depth(&self, p: Point) -> Option<f64> {
        self.height_at(p[0]).map(|y| y - p[1])
    }

    /// The same vertices as a general [`Polyline`] (material below, on the right when
    /// walking towards increasing x).
    pub fn to_polyline(&self) -> Polyline {
        Polyline {
            vertices: self.vertices.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_lists_of_any_length_have_a_closest_point() {
        assert_eq!(closest_point_on_polyline([1.0, 1.0], &[]), None);
        assert_eq!(distance_to_polyline([1.0, 1.0], &[]), f64::INFINITY);
        assert_eq!(distance_to_polyline([3.0, 4.0], &[[0.0, 0.0]]), 5.0);
        // Two segments equally close: the first one.
        let v = [[-1.0, 1.0], [0.0, 0.0], [1.0, 1.0]];
        let c = closest_point_on_polyline([0.0, 2.0], &v).unwrap();
        assert_eq!((c.segment, c.t, c.point), (0, 0.0, [-1.0, 1.0]));
        assert_eq!(c.distance, 2f64.sqrt());
        assert_eq!(distance_to_polyline([0.0, -1.0], &v), 1.0);
        let line = Polyline::new(v.to_vec()).unwrap();
        assert_eq!(
            line.closest_point([0.3, 0.1]),
            closest_point_on_polyline([0.3, 0.1], &v).unwrap()
        );
    }

    /// A cliff of height 10 with its crest at the origin: top from (−20, 0) to (0, 0), face
    /// down to (0, −10), toe out to (15, −10). Material on the right of the walk.
    fn cliff() -> Polyline {
        Polyline::new(vec![[-20.0, 0.0], [0.0, 0.0], [0.0, -10.0], [15.0, -10.0]]).unwrap()
    }

    #[test]
    fn closest_point_and_segment() {
        let c = cliff();
        let pr = c.closest_point([-5.0, 3.0]);
        assert_eq!(pr.segment, 0);
        assert_eq!(pr.point, [-5.0, 0.0]);
        assert_eq!(pr.distance, 3.0);
        assert!((pr.t - 0.75).abs() < 1e-15);
        let pr = c.closest_point([2.0, -4.0]);
        assert_eq!((pr.segment, pr.point, pr.distance), (1, [0.0, -4.0], 2.0));
        let pr = c.closest_point([3.0, 4.0]);
        assert_eq!(pr.point, [0.0, 0.0]);
        assert_eq!(pr.distance, 5.0);
        assert_eq!(c.length(), 45.0);
        assert_eq!(c.num_segments(), 3);
    }

    #[test]
    fn depth_is_positive_in_the_material() {
        let c = cliff();
        // Below the top, far from the face: depth = vertical distance.
        assert_eq!(c.depth([-15.0, -3.0]), 3.0);
        // Behind the face, near it: depth = horizontal distance to the face.
        assert_eq!(c.depth([-1.0, -5.0]), 1.0);
        // Near the crest inside: the nearer of top and face.
        assert_eq!(c.depth([-1.0, -2.0]), 1.0);
        // Outside: above the top, in front of the face, above the crest (vertex case).
        assert_eq!(c.depth([-15.0, 2.0]), -2.0);
        assert_eq!(c.depth([4.0, -5.0]), -4.0);
        assert_eq!(c.depth([3.0, 4.0]), -5.0);
        // Below the toe ground: material again (right of the toe segment).
        assert_eq!(c.depth([10.0, -12.0]), 2.0);
        // The re-entrant toe corner seen from the material side (vertex case, convex
        // towards the material).
        assert!((c.depth([-3.0, -13.0]) - 18f64.sqrt()).abs() < 1e-12);
        // On the surface.
        assert_eq!(c.depth([0.0, -3.0]), 0.0);
        // Beyond the ends: side from the end segments' lines.
        assert_eq!(c.depth([-25.0, -1.0]), 26f64.sqrt());
        assert_eq!(c.depth([20.0, -9.0]), -(26f64.sqrt()));
        // Reversing swaps the sides.
        assert_eq!(c.reversed().depth([-15.0, -3.0]), -3.0);
        let pts = [[-15.0, -3.0], [4.0, -5.0]];
        assert_eq!(c.depths(&pts), vec![3.0, -4.0]);
        let mut out = [0.0; 2];
        c.depths_into(&pts, &mut out);
        assert_eq!(out, [3.0, -4.0]);
    }

    #[test]
    fn depth_sign_agrees_with_the_polygon_side_on_a_grid() {
        // The cliff closed below into a polygon: material = inside.
        let c = cliff();
        let body = crate::polygon::Polygon::new(vec![
            [-20.0, 0.0],
            [0.0, 0.0],
            [0.0, -10.0],
            [15.0, -10.0],
            [15.0, -30.0],
            [-20.0, -30.0],
        ])
        .unwrap();
        for i in 0..40 {
            for j in 0..30 {
                let p = [-19.3 + i as f64 * 0.83, -19.1 + j as f64 * 0.71];
                let d = c.depth(p);
                if body.distance_to_boundary(p) < 1e-9 {
                    continue;
                }
                // Only where the closest boundary feature belongs to the surface.
                if (c.distance(p) - body.distance_to_boundary(p)).abs() < 1e-12 {
                    assert_eq!(d > 0.0, body.contains(p), "{p:?} depth {d}");
                }
            }
        }
    }

    #[test]
    fn graph_polyline_vertical_depth() {
        let g = GraphPolyline::new(vec![[0.0, 0.0], [10.0, 5.0], [20.0, 5.0]]).unwrap();
        assert_eq!(g.height_at(5.0), Some(2.5));
        assert_eq!(g.height_at(10.0), Some(5.0));
        assert_eq!(g.height_at(20.0), Some(5.0));
        assert_eq!(g.height_at(0.0), Some(0.0));
        assert_eq!(g.height_at(-1.0), None);
        assert_eq!(g.height_at(f64::NAN), None);
        assert_eq!(g.vertical_depth([15.0, 1.0]), Some(4.0));
        assert_eq!(g.vertical_depth([15.0, 6.0]), Some(-1.0));
        assert_eq!(g.to_polyline().depth([15.0, 1.0]), 4.0);
        let e = GraphPolyline::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, -1.0]]).unwrap_err();
        assert!(matches!(e, GeometryError::NotAGraph { index: 2 }), "{e}");
    }

    #[test]
    fn bad_polylines_are_errors() {
        let e = Polyline::new(vec![[0.0, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::TooFewVertices { got: 1, .. }),
            "{e}"
        );
        assert!(e.to_string().starts_with("polyline"));
        let e = Polyline::new(vec![[0.0, 0.0], [f64::INFINITY, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::NonFinitePoint { index: 1, .. }),
            "{e}"
        );
        let e = Polyline::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]).unwrap_err();
        assert!(
            matches!(e, GeometryError::ZeroLengthEdge { index: 1, .. }),
            "{e}"
        );
        let e = GraphPolyline::new(vec![[0.0, 0.0]]).unwrap_err();
        assert!(matches!(e, GeometryError::TooFewVertices { .. }), "{e}");
    }
}
