//! # talus-geometry
//!
//! Geometry for talus, knowing nothing of mechanics: particle clouds that fill polygons,
//! Delaunay triangulation (via spade), alpha shapes, free boundaries, connected components,
//! polylines and distances. It is the lowest layer of talus and depends on no other talus
//! crate; `talus-smoothing` builds its cells on the [`TriMesh`] made here, and `talus-pfem`
//! calls the alpha shape at every remeshing (paper section 3, step 2).
//!
//! ## The pieces
//!
//! - [`Polygon`] (validated, counter-clockwise) and [`fill_polygon`] / [`fill_polygons`]: a
//!   deterministic [`ParticleCloud`] at target spacing `h`, boundary particles on the edges,
//!   interior particles on a clipped triangular lattice.
//! - [`delaunay()`]: the Delaunay triangulation over point indices; exact and near duplicates
//!   are merged (lowest index kept) and reported, never a panic.
//! - [`alpha_shape`], [`alpha_shape_uniform`], [`alpha_shape_with`]: keep the Delaunay
//!   triangles whose circumradius `R ≤ α h`, `h` the local spacing. The result is a
//!   [`TriMesh`] over all input points, indices unchanged.
//! - [`boundary_loops`], [`free_points`], [`connected_components`], [`sanity_check`]: the
//!   topology of a mesh (free boundary as closed loops with the body on the left, particles
//!   in no triangle, vertex-connected components, invariants).
//! - [`Polyline`] and [`GraphPolyline`]: closest point, distance, and the depth below a
//!   surface (material on the polyline's right, see [`polyline`]);
//!   [`closest_point_on_polyline`] and [`distance_to_polyline`] for bare vertex lists.
//! - [`PointCorners`]: the triangles at each point (a counting sort), for per-node sums.
//! - [`nearest_points`] and [`coincident_sites`]: proximity through grids of buckets (the
//!   nearest old particle of each new one; bodies' shared edges as one site).
//! - [`crest`]: the crest of a cliff's profile, the leftmost point on its top level.
//! - [`primitives`] and [`quality`]: triangle and polygon measures, radius ratio, angles.
//!
//! ## Conventions
//!
//! Points are `[x, y]` in `f64`. Triangles are counter-clockwise index triples with
//! positive area. Every function is a pure, deterministic function of its input: no global
//! state, no randomness, no hash-map order in any result. Bad input returns a
//! [`GeometryError`] naming the field or parameter.
//!
//! ```
//! use talus_geometry::{Polygon, alpha_shape, boundary_loops, fill_polygon, sanity_check};
//!
//! let rect = Polygon::new(vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])?;
//! let cloud = fill_polygon(&rect, 0.1)?;
//! let mesh = alpha_shape(&cloud.points, &cloud.spacing, 1.3)?;
//! sanity_check(&mesh)?;
//! let loops = boundary_loops(&mesh)?;
//! assert_eq!(loops.len(), 1);
//! assert!((mesh.area() - 2.0).abs() < 1e-9);
//! # Ok::<(), talus_geometry::GeometryError>(())
//! ```

/// The conversions of a validated vertex list `$t` (its `new` and its `vertices` field) from
/// and into a `Vec<Point>`, for serde's `try_from` and `into`.
macro_rules! vertex_list {
    ($t:ty) => {
        impl TryFrom<Vec<$crate::Point>> for $t {
            type Error = $crate::GeometryError;
            fn try_from(vertices: Vec<$crate::Point>) -> Result<Self, $crate::GeometryError> {
                Self::new(vertices)
            }
        }

        impl From<$t> for Vec<$crate::Point> {
            fn from(p: $t) -> Self {
                p.vertices
            }
        }
    };
}
pub(crate) use vertex_list;

pub mod alpha;
pub mod delaunay;
pub mod error;
pub mod fill;
pub mod mesh;
pub mod neighbours;
pub mod polygon;
pub mod polyline;
pub mod primitives;
pub mod profile;
pub mod quality;
pub mod topology;

pub use alpha::{
    AlphaShape, AlphaShapeParams, Spacing, alpha_filter, alpha_shape, alpha_shape_uniform,
    alpha_shape_with,
};
pub use delaunay::{
    DEFAULT_MERGE_RELATIVE, MAX_COORDINATE, MergedPoint, Triangulation, delaunay,
    delaunay_with_merge_distance,
};
pub use error::GeometryError;
pub use fill::{
    INTERIOR_CLEARANCE, MAX_FILL_PARTICLES, ParticleCloud, fill_polygon, fill_polygons,
};
pub use mesh::TriMesh;
pub use neighbours::{coincident_sites, nearest_points};
pub use polygon::Polygon;
pub use polyline::{
    GraphPolyline, Polyline, PolylineProjection, closest_point_on_polyline, distance_to_polyline,
};
pub use primitives::Point;
pub use profile::crest;
pub use quality::{MeshQuality, mesh_quality, radius_ratios};
pub use topology::{
    BoundaryLoop, Components, PointCorners, boundary_edges, boundary_loops, connected_components,
    free_points, sanity_check,
};
