//! Effects: the physical units a scene switches on (DESIGN.md §4). The step loop builds and
//! runs only those; a scene pays nothing for an effect it leaves off.

/// How inertia enters the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Inertia {
    /// Dynamic: inertial forces R_k = m_k Δu_k / (θ1 θ2 Δt²) (paper eqs. 3-4), one pair of
    /// variables per particle.
    Dynamic,
    /// Quasi-static: no inertial variables; each step is an equilibrium state. Particles in
    /// no triangle (free particles) are held in place, since nothing but inertia could carry
    /// them.
    QuasiStatic,
}

/// When the mesh is rebuilt from the particles (Delaunay + alpha shape).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Remeshing {
    /// Never: the initial triangles are kept and only their nodes move (a small-deformation
    /// or sliding scene).
    Never,
    /// Before every step (the PFEM cycle of the paper's section 3).
    EveryStep,
    /// Before every `n`-th step.
    Every(u32),
    /// Before a step when some particle has moved more than
    /// [`SimulationParams::remesh_distance`](crate::SimulationParams::remesh_distance) times
    /// its spacing since the last remesh: every step while anything moves, never while the
    /// body stands still (DESIGN.md §3).
    WhenMoved,
}

/// The effects a scene switches on.
///
/// Elasticity is always on: it is the body's constitutive law. Each other effect can be left
/// off; the assembled program then has none of its variables or cones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Effects {
    /// Gravity body forces m_k g.
    pub gravity: bool,
    /// Dynamic or quasi-static steps.
    pub inertia: Inertia,
    /// Mohr-Coulomb plasticity: one second-order cone per particle whose material has a
    /// strength.
    pub plasticity: bool,
    /// Contact with the scene's rigid boundaries: contact forces p, q and their cones.
    pub contact: bool,
    /// When to remesh.
    pub remeshing: Remeshing,
}

impl Effects {
    /// Whether the mesh is rebuilt before step number `step` (counting from 0), given
    /// whether some particle has `moved` beyond the remeshing distance since the last remesh
    /// (only [`Remeshing::WhenMoved`] looks at it).
    pub fn remesh_before(&self, step: u64, moved: bool) -> bool {
        match self.remeshing {
            Remeshing::Never => false,
            Remeshing::EveryStep => true,
            Remeshing::Every(n) => n > 0 && step.is_multiple_of(u64::from(n)),
            Remeshing::WhenMoved => moved,
        }
    }
}
