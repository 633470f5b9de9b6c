//! Construction and use of node-based smoothing cells (paper eqs. 9-13).

use talus_geometry::{PointCorners, TriMesh};

/// Errors from building smoothing cells.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SmoothingError {
    /// A triangle names a point that the mesh does not have.
    #[error("triangle {triangle} names point {index}, but the mesh has {n_points} points")]
    IndexOutOfRange {
        /// The triangle's index in the mesh.
        triangle: usize,
        /// The offending point index.
        index: usize,
        /// The number of points in the mesh.
        n_points: usize,
    },
    /// A triangle has a zero or negative (clockwise) area, or a non-finite one.
    #[error(
        "triangle {triangle} has area {area}; smoothing cells need counter-clockwise triangles with positive area"
    )]
    NonPositiveArea {
        /// The triangle's index in the mesh.
        triangle: usize,
        /// Its signed area.
        area: f64,
    },
}

/// One non-zero entry of a smoothed strain-displacement matrix B̄_k (eq. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainRowEntry {
    /// The strain component: 0 for ε_xx, 1 for ε_yy, 2 for the engineering shear γ_xy.
    pub component: usize,
    /// The global degree of freedom: `2j` (u_x of node j) or `2j + 1` (u_y of node j).
    pub dof: usize,
    /// The entry of B̄_k.
    pub value: f64,
}

/// Node-based smoothing cells of a 3-node triangle mesh (paper eqs. 9-12).
///
/// Built once per mesh by [`SmoothingCells::new`]; it stores per node k the cell area A_k,
/// the weighted gradients w_kj = A_k b̄_kj of its neighbours j (k included) in a compressed
/// sparse row layout, the boundary length the node carries, and the outward boundary normal
/// integrated over that length.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingCells {
    areas: Vec<f64>,
    /// `row_start[k]..row_start[k + 1]` indexes the entries of node k.
    row_start: Vec<usize>,
    /// Neighbour j of each entry, increasing within a node.
    cols: Vec<usize>,
    /// w_kj = A_k b̄_kj = Σ_{e∋k, e∋j} (A_e/3) ∇N_j^e of each entry.
    weighted_grads: Vec<[f64; 2]>,
    boundary_length: Vec<f64>,
    boundary_normal: Vec<[f64; 2]>,
    /// Neighbours of each node without the node itself: `adj_start[k]..adj_start[k + 1]`.
    adj_start: Vec<usize>,
    adj: Vec<usize>,
    /// Neighbours across one-sided (free boundary) edges: `bnd_start[k]..bnd_start[k + 1]`.
    bnd_start: Vec<usize>,
    bnd: Vec<usize>,
}

/// The gradients ∇N_i of the three linear shape functions of a counter-clockwise triangle,
/// and its area. ∇N_a = (y_b − y_c, x_c − x_b) / (2A), and cyclically.
fn triangle_gradients(p: [[f64; 2]; 3]) -> ([[f64; 2]; 3], f64) {
    let [a, b, c] = p;
    let twice_area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    let inv = 1.0 / twice_area;
    let grads = [
        [(b[1] - c[1]) * inv, (c[0] - b[0]) * inv],
        [(c[1] - a[1]) * inv, (a[0] - c[0]) * inv],
        [(a[1] - b[1]) * inv, (b[0] - a[0]) * inv],
    ];
    (grads, 0.5 * twice_area)
}

/// One triangle's contribution to the entry (k, j) while a node's row is gathered.
#[derive(Clone, Copy)]
struct Contribution {
    j: usize,
    w: [f64; 2],
    /// +1 if the triangle holds the directed edge k → j, −1 if j → k, 0 if j = k.
    direction: i8,
}

/// A triangle's shape-function gradients ∇N_i and its area.
type TriangleMeasure = ([[f64; 2]; 3], f64);

/// Each triangle's shape-function gradients and area, after checking its indices and that
/// its area is positive.
fn triangle_measures(
    points: &[[f64; 2]],
    triangles: &[[usize; 3]],
) -> Result<Vec<TriangleMeasure>, SmoothingError> {
    let n = points.len();
    let mut tri_grads = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for &index in tri {
            if index >= n {
                return Err(SmoothingError::IndexOutOfRange {
                    triangle: t,
                    index,
                    n_points: n,
                });
            }
        }
        let (grads, area) = triangle_gradients([points[tri[0]], points[tri[1]], points[tri[2]]]);
        if !(area > 0.0 && area.is_finite()) {
            return Err(SmoothingError::NonPositiveArea { triangle: t, area });
        }
        tri_grads.push((grads, area));
    }
    Ok(tri_grads)
}

/// Node `k`'s contributions (A_e/3) ∇N_j^e from the triangles at its `corners`, into
/// `scratch`; returns its cell area A_k = Σ_{e∋k} A_e/3 (eq. 11).
fn contributions(
    k: usize,
    corners: &[usize],
    triangles: &[[usize; 3]],
    tri_grads: &[TriangleMeasure],
    scratch: &mut Vec<Contribution>,
) -> f64 {
    scratch.clear();
    let mut area_k = 0.0;
    for &c in corners {
        let (t, local_k) = (c / 3, c % 3);
        let tri = triangles[t];
        let (grads, area) = tri_grads[t];
        area_k += area / 3.0;
        for (local_j, &j) in tri.iter().enumerate() {
            let direction = if j == k {
                0
            } else if (local_k + 1) % 3 == local_j {
                1
            } else {
                -1
            };
            scratch.push(Contribution {
                j,
                w: [
                    grads[local_j][0] * area / 3.0,
                    grads[local_j][1] * area / 3.0,
                ],
                direction,
            });
        }
    }
    area_k
}

impl SmoothingCells {
    /// Builds the smoothing cells of `mesh`.
    ///
    /// Cost is linear in the number of triangles (each node's row is sorted, but rows hold a
    /// handful of entries). The result is deterministic: it depends only on the mesh.
    pub fn new(mesh: &TriMesh) -> Result<Self, SmoothingError> {
        let points = mesh.points();
        let triangles = mesh.triangles();
        let n = points.len();

        // Phase 1: validate, and compute each triangle's area and shape-function gradients.
        let tri_grads = triangle_measures(points, triangles)?;

        // Phase 2: node → triangles (keeps triangle order per node).
        let corners = PointCorners::new(n, triangles);

        // Phase 3: gather each node's row, eq. 11-12 weighted by A_k, and its boundary.
        let mut cells = Self {
            areas: vec![0.0; n],
            row_start: Vec::with_capacity(n + 1),
            cols: Vec::with_capacity(7 * n),
            weighted_grads: Vec::with_capacity(7 * n),
            boundary_length: vec![0.0; n],
            boundary_normal: vec![[0.0; 2]; n],
            adj_start: Vec::with_capacity(n + 1),
            adj: Vec::with_capacity(6 * n),
            bnd_start: Vec::with_capacity(n + 1),
            bnd: Vec::new(),
        };
        cells.row_start.push(0);
        cells.adj_start.push(0);
        cells.bnd_start.push(0);
        let mut scratch: Vec<Contribution> = Vec::with_capacity(32);
        for k in 0..n {
            cells.areas[k] = contributions(k, corners.of(k), triangles, &tri_grads, &mut scratch);
            cells.push_row(k, points, &mut scratch);
        }
        Ok(cells)
    }

    /// Appends node `k`'s row from its triangles' contributions: one entry per neighbour j
    /// (the sum of its contributions), and the free-boundary edges k–j (one triangle only).
    fn push_row(&mut self, k: usize, points: &[[f64; 2]], scratch: &mut [Contribution]) {
        scratch.sort_by_key(|c| c.j);
        let mut i = 0;
        while i < scratch.len() {
            let j = scratch[i].j;
            let mut w = [0.0; 2];
            let mut count = 0usize;
            let mut direction = 0i8;
            while i < scratch.len() && scratch[i].j == j {
                w[0] += scratch[i].w[0];
                w[1] += scratch[i].w[1];
                direction = scratch[i].direction;
                count += 1;
                i += 1;
            }
            self.cols.push(j);
            self.weighted_grads.push(w);
            if j != k {
                self.adj.push(j);
                if count == 1 {
                    // Edge k–j belongs to one triangle: it is on the free boundary. The
                    // node carries half of it; the outward normal lies to the right of
                    // the edge's counter-clockwise direction.
                    let d = [points[j][0] - points[k][0], points[j][1] - points[k][1]];
                    self.boundary_length[k] += 0.5 * d[0].hypot(d[1]);
                    let s = f64::from(direction) * 0.5;
                    self.boundary_normal[k][0] += s * d[1];
                    self.boundary_normal[k][1] -= s * d[0];
                    self.bnd.push(j);
                }
            }
        }
        self.row_start.push(self.cols.len());
        self.adj_start.push(self.adj.len());
        self.bnd_start.push(self.bnd.len());
    }

    /// The number of nodes (the mesh's points, free ones included).
    pub fn n_nodes(&self) -> usize {
        self.areas.len()
    }

    /// The cell areas A_k = Σ_{e∋k} A_e/3 (eq. 11), zero for nodes in no triangle.
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// The sum of all cell areas, equal to the mesh's area.
    pub fn total_area(&self) -> f64 {
        self.areas.iter().sum()
    }

    /// The neighbours j of node k (k included), increasing, and the weighted gradients
    /// w_kj = A_k b̄_kj of each.
    pub fn weighted_gradients(&self, k: usize) -> (&[usize], &[[f64; 2]]) {
        let r = self.row_start[k]..self.row_start[k + 1];
        (&self.cols[r.clone()], &self.weighted_grads[r])
    }

    /// The smoothed gradients b̄_kj of node k's cell (eq. 12), as (j, b̄_kj). Empty for a
    /// node in no triangle.
    pub fn smoothed_gradients(&self, k: usize) -> impl Iterator<Item = (usize, [f64; 2])> + '_ {
        let (cols, w) = self.weighted_gradients(k);
        let inv = if self.areas[k] > 0.0 {
            1.0 / self.areas[k]
        } else {
            0.0
        };
        cols.iter()
            .zip(w)
            .map(move |(&j, w)| (j, [w[0] * inv, w[1] * inv]))
    }

    /// The non-zero entries of B̄_k (eq. 12): three strain rows against the interleaved
    /// degrees of freedom.
    pub fn strain_rows(&self, k: usize) -> impl Iterator<Item = StrainRowEntry> + '_ {
        self.smoothed_gradients(k).flat_map(|(j, [bx, by])| {
            [
                StrainRowEntry {
                    component: 0,
                    dof: 2 * j,
                    value: bx,
                },
                StrainRowEntry {
                    component: 1,
                    dof: 2 * j + 1,
                    value: by,
                },
                StrainRowEntry {
                    component: 2,
                    dof: 2 * j,
                    value: by,
                },
                StrainRowEntry {
                    component: 2,
                    dof: 2 * j + 1,
                    value: bx,
                },
            ]
        })
    }

    /// Visits every non-zero entry of Bᵀ with cell weights, the matrix of the internal force
    /// Bᵀσ = Σ_k A_k B̄_kᵀ σ_k (eq. 17), as `f(dof_row, stress_col, value)` with
    /// `stress_col = 3k + component`. Entries come node by node in a fixed order.
    pub fn for_each_internal_force_entry(&self, mut f: impl FnMut(usize, usize, f64)) {
        for k in 0..self.n_nodes() {
            let (cols, w) = self.weighted_gradients(k);
            for (&j, &[wx, wy]) in cols.iter().zip(w) {
                f(2 * j, 3 * k, wx);
                f(2 * j, 3 * k + 2, wy);
                f(2 * j + 1, 3 * k + 1, wy);
                f(2 * j + 1, 3 * k + 2, wx);
            }
        }
    }

    /// The number of entries [`Self::for_each_internal_force_entry`] visits.
    pub fn internal_force_nnz(&self) -> usize {
        4 * self.cols.len()
    }

    /// The smoothed strain ε̄_k = B̄_k u of node k's cell (eq. 13), with u interleaved
    /// (length 2 × nodes) and the shear as engineering strain γ_xy.
    pub fn strain(&self, k: usize, u: &[f64]) -> [f64; 3] {
        let mut e = [0.0; 3];
        for (j, [bx, by]) in self.smoothed_gradients(k) {
            let (ux, uy) = (u[2 * j], u[2 * j + 1]);
            e[0] += bx * ux;
            e[1] += by * uy;
            e[2] += by * ux + bx * uy;
        }
        e
    }

    /// The internal force Bᵀσ = Σ_k A_k B̄_kᵀ σ_k (eq. 17), interleaved (length 2 × nodes),
    /// for one stress (σxx, σyy, τxy) per node.
    ///
    /// # Panics
    /// If `stress` does not have one entry per node.
    pub fn internal_force(&self, stress: &[[f64; 3]]) -> Vec<f64> {
        assert_eq!(stress.len(), self.n_nodes(), "one stress per node");
        let mut f = vec![0.0; 2 * self.n_nodes()];
        self.for_each_internal_force_entry(|row, col, v| f[row] += v * stress[col / 3][col % 3]);
        f
    }

    /// The length of free boundary that node k carries: half of each boundary edge at k.
    pub fn boundary_length(&self, k: usize) -> f64 {
        self.boundary_length[k]
    }

    /// The boundary length of every node (zero for interior and free nodes).
    pub fn boundary_lengths(&self) -> &[f64] {
        &self.boundary_length
    }

    /// ∫ n dΓ over the half boundary edges at node k: the outward unit normal integrated over
    /// the length the node carries. A uniform traction σn on the boundary gives the nodal
    /// force σ · this vector.
    pub fn boundary_normal(&self, k: usize) -> [f64; 2] {
        self.boundary_normal[k]
    }

    /// Whether node k lies on the free boundary (carries boundary length).
    pub fn is_boundary(&self, k: usize) -> bool {
        self.boundary_length[k] > 0.0
    }

    /// The neighbours of node k through triangle edges, increasing, k excluded.
    pub fn neighbours(&self, k: usize) -> &[usize] {
        &self.adj[self.adj_start[k]..self.adj_start[k + 1]]
    }

    /// The neighbours of node k across free-boundary edges (edges of one triangle),
    /// increasing: two for a node on a simple boundary loop, none for an interior node.
    pub fn boundary_neighbours(&self, k: usize) -> &[usize] {
        &self.bnd[self.bnd_start[k]..self.bnd_start[k + 1]]
    }

    /// Lumped masses m_k = ρ_k A_k, for one density per node.
    ///
    /// # Panics
    /// If `density` does not have one entry per node.
    pub fn lumped_masses(&self, density: &[f64]) -> Vec<f64> {
        assert_eq!(density.len(), self.n_nodes(), "one density per node");
        self.areas.iter().zip(density).map(|(a, r)| a * r).collect()
    }
}
