//! # talus-pfem
//!
//! The N-PFEM step loop of talus (paper sections 2-3): particles carrying all state, the
//! remeshing, the one-SOCP time step with inertia, gravity, elasticity, Mohr-Coulomb
//! plasticity and rigid contact, and the effects a scene switches on.
//!
//! It sits above the four base layers and uses all of them; `talus-scenarios` sits above it.
//! The layers whose types appear in its interface are re-exported, so that users get matching
//! versions.
//!
//! - [`particles`]: the particle cloud and its fields.
//! - [`effects`]: what a scene switches on.
//! - [`boundary`]: rigid boundaries, contact laws (eq. 20) and contact detection.
//! - [`scaling`]: the internal scaling of the cone program.
//! - [`step`]: one time step as a cone program (eqs. 19, A5).
//! - [`simulation`]: the PFEM cycle with retries on non-convergence.
//! - [`region`]: the active region of a dynamic step, checked by the out-of-balance force
//!   on the particles it holds.
//! - [`campaign`]: the campaign loop (weather, step, detect failure, handle debris, emit
//!   events) with its parts and searches.
//! - [`front`]: weathering under a moving front with the time scaling κ (paper section 6).
//! - [`reduction`]: strength reduction between quasi-static states, failure criteria and
//!   the failed mass (paper section 5).

pub mod boundary;
pub mod campaign;
pub mod effects;
pub mod error;
pub mod front;
pub mod particles;
pub mod recession;
pub mod reduction;
pub mod region;
pub mod scaling;
pub mod simulation;
pub mod step;

pub use boundary::{Contact, ContactLaw, RigidBoundary};
pub use effects::{Effects, Inertia, Remeshing};
pub use error::{PfemError, StepFailure};
pub use particles::Particles;
pub use region::{Hold, RegionParams, RegionReport, RegionStats, SeedCounts};
pub use scaling::Scaling;
pub use simulation::{
    NonAssociated, RunStats, Simulation, SimulationParams, SimulationState, StepReport,
};
pub use step::{StepInput, StepParams, StepResult};

pub use talus_conic as conic;
pub use talus_geometry as geometry;
pub use talus_material as material;
pub use talus_smoothing as smoothing;
