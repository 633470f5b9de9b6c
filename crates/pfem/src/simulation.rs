//! The PFEM cycle (paper section 3; DESIGN.md §3): remesh when asked, build the smoothing
//! cells, detect contacts, solve one cone program, check it, update the particles.

use std::ops::{Add, Sub};
use std::time::Instant;

use talus_conic::{SolveStatus, Start, StartUse};
use talus_geometry::{
    AlphaShapeParams, Spacing, TriMesh, alpha_shape, alpha_shape_with, nearest_points,
};
use talus_material::MaterialParams;
use talus_smoothing::SmoothingCells;

use crate::boundary::{
    Contact, RigidBoundary, cap_corner_friction, clear_of_boundaries, detect_contacts,
};
use crate::effects::Effects;
use crate::error::{PfemError, StepFailure, invalid};
use crate::particles::Particles;
use crate::region::{
    Hold, Region, RegionContext, RegionParams, RegionReport, RegionState, RegionStats,
    out_of_balance, select,
};
use crate::step::{StepInput, StepLayout, StepParams, StepResult, assemble, solve_step};

/// The parameters of a simulation beyond one step's.
#[derive(Debug, Clone)]
pub struct SimulationParams {
    /// Δt, θ, gravity, scaling and solver settings of each step.
    pub step: StepParams,
    /// The alpha-shape parameter α: triangles with circumradius above α·h are dropped.
    /// Default 1.3 (DESIGN.md §3 gives 1.2-1.5).
    pub alpha: f64,
    /// The smallest sub-step is Δt/2^`max_halvings`: a step that does not converge, or turns
    /// a triangle inside out, is retried in smaller sub-steps down to it. Default 4.
    pub max_halvings: u32,
    /// The most solves of one sub-step in the friction fixed point, and in the mean-stress
    /// fixed point of [`NonAssociated::FixedPressure`] (the two iterate together). Default 10.
    pub friction_iterations: u32,
    /// The friction fixed point stops when μ |slip − estimate| ≤ this fraction of the
    /// particle spacing at every frictional contact. Default 10⁻³.
    pub slip_tolerance: f64,
    /// Under [`Remeshing::WhenMoved`](crate::Remeshing::WhenMoved), a step remeshes first
    /// when some particle has moved more than this fraction of its spacing since the last
    /// remesh. Default 0.1.
    pub remesh_distance: f64,
    /// How the cones of non-associated materials (ψ < φ) are written. Default
    /// [`NonAssociated::Davis`].
    pub non_associated: NonAssociated,
    /// The mean-stress fixed point of [`NonAssociated::FixedPressure`] stops when, at every
    /// plastic particle, the yield radius at the estimated mean stress is within this
    /// fraction of the radius at the solved one (for a particle inside the cone: when its
    /// stress is also admissible at the solved mean stress to within it). Default 10⁻².
    pub pressure_tolerance: f64,
    /// The active region of dynamic steps ([`crate::region`]): `None` solves the whole
    /// program in every step. Default `None`.
    pub region: Option<RegionParams>,
    /// Whether a dynamic step solves on the cells of the predicted midpoint configuration
    /// x_n + ½ v_n Δt (Hughes & Winget 1980) instead of those at x_n. With the cells at x_n,
    /// the update x_{n+1} = x_n + Δu of a rigid turn by θ = ωΔt is strain-free along the
    /// tangent and grows the body's area by θ² a step (ω²Δt a second); at the midpoint the
    /// strain-free turn is the chord, which keeps the distance to the centre to O(θ⁴) a step.
    /// Where the predicted midpoint turns a triangle over, the step solves on the cells at
    /// x_n. Not with an active region. Default `false`.
    pub midpoint_configuration: bool,
}

/// How a step represents a non-associated Mohr-Coulomb material (ψ < φ) in its cone program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum NonAssociated {
    /// The Davis reduced strength (c* = βc, tan φ* = β tan φ,
    /// β = cos ψ cos φ / (1 − sin ψ sin φ)), associated on φ*: one solve, but the flow dilates
    /// at φ*, and a cohesionless material dissipates no energy when it flows (its plastic
    /// work σ : ε̇ᵖ = c* cot φ* tr ε̇ᵖ is zero for c = 0).
    #[default]
    Davis,
    /// The true strength on a cone of friction angle ψ through the yield surface at the
    /// estimated mean stress, iterated to the solved one (Krabbenhøft et al. 2012; see
    /// [`talus_material::fixed_pressure_cone_rows`]), with a tension cut-off at the apex:
    /// flow by the potential of dilation ψ, frictional dissipation. Costs a re-solve
    /// wherever the mean stress changes much within a step.
    FixedPressure,
    /// The cones of [`FixedPressure`](Self::FixedPressure) at the mean stress of σ_n, not
    /// iterated: one solve per step, the strength's dependence on the mean stress taken
    /// explicitly (lagged one step). Within a step a stress may exceed the true strength by
    /// the drop of its mean stress times sin φ; the next step starts from the new one.
    LaggedPressure,
}

impl SimulationParams {
    /// The parameters with `step` and every other value at its default.
    pub fn new(step: StepParams) -> Self {
        Self {
            step,
            alpha: 1.3,
            max_halvings: 4,
            friction_iterations: 10,
            slip_tolerance: 1e-3,
            remesh_distance: 0.1,
            non_associated: NonAssociated::Davis,
            pressure_tolerance: 1e-2,
            region: None,
            midpoint_configuration: false,
        }
    }
}

/// Counters and timers of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RunStats {
    /// Steps taken (each of the scene's Δt counts once, however many sub-steps it took).
    pub steps: u64,
    /// Cone programs solved, sub-steps and failed attempts included.
    pub solves: u64,
    /// Steps that needed Δt halved at least once.
    pub retried_steps: u64,
    /// Interior-point iterations, summed over all solves.
    pub solver_iterations: u64,
    /// Solves that the structured backend handed to Clarabel (`[solver] backend =
    /// "structured"`): a program without its block structure, or a structured solve that
    /// ended in neither a solution nor a certificate of infeasibility.
    pub solver_fallbacks: u64,
    /// Remeshes (Delaunay + alpha shape) done.
    pub remeshes: u64,
    /// Wall time assembling programs (s).
    pub assembly_time: f64,
    /// Wall time in the solver (s).
    pub solve_time: f64,
    /// Wall time remeshing and building smoothing cells (s).
    pub remesh_time: f64,
    /// The sum over remeshes of the mesh area after minus before (m² per metre): how much
    /// area the alpha shape added (positive) or dropped (negative) in all. Masses are fixed,
    /// so this is the drift of the body's area that remeshing alone caused.
    pub remesh_area_change: f64,
    /// The sum over remeshes of |area after − area before| (m² per metre).
    pub remesh_area_variation: f64,
    /// Structured solves that started from the last solved program's point and kept it
    /// ([`talus_conic::StartUse::Warm`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub warm_starts: u64,
    /// Structured solves whose warm start did not end solved and that were solved again from
    /// the cold start ([`talus_conic::StartUse::WarmDiscarded`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub warm_restarts: u64,
}

impl RunStats {
    /// The sum of two tallies of work, counters and timers alike.
    pub fn plus(&self, other: &RunStats) -> RunStats {
        self.zip(other, u64::add, f64::add)
    }

    /// The work done since `earlier`, a snapshot of the same run (counters and timers
    /// subtracted).
    pub fn since(&self, earlier: &RunStats) -> RunStats {
        self.zip(earlier, u64::sub, f64::sub)
    }

    /// Each counter of `self` and `other` combined by `count`, each timer and area by `real`.
    fn zip(
        &self,
        other: &RunStats,
        count: impl Fn(u64, u64) -> u64,
        real: impl Fn(f64, f64) -> f64,
    ) -> RunStats {
        let (a, b) = (self, other);
        RunStats {
            steps: count(a.steps, b.steps),
            solves: count(a.solves, b.solves),
            retried_steps: count(a.retried_steps, b.retried_steps),
            solver_iterations: count(a.solver_iterations, b.solver_iterations),
            solver_fallbacks: count(a.solver_fallbacks, b.solver_fallbacks),
            remeshes: count(a.remeshes, b.remeshes),
            assembly_time: real(a.assembly_time, b.assembly_time),
            solve_time: real(a.solve_time, b.solve_time),
            remesh_time: real(a.remesh_time, b.remesh_time),
            remesh_area_change: real(a.remesh_area_change, b.remesh_area_change),
            remesh_area_variation: real(a.remesh_area_variation, b.remesh_area_variation),
            warm_starts: count(a.warm_starts, b.warm_starts),
            warm_restarts: count(a.warm_restarts, b.warm_restarts),
        }
    }
}

/// What one step did.
#[derive(Debug, Clone)]
pub struct StepReport {
    /// The time after the step (s).
    pub time: f64,
    /// The smallest sub-step used (s): Δt unless the step was retried.
    pub min_dt: f64,
    /// The number of sub-steps (1 unless retried).
    pub substeps: u32,
    /// Interior-point iterations in this step, all attempts included.
    pub iterations: u64,
    /// Solves of this step that the structured backend handed to Clarabel.
    pub solver_fallbacks: u64,
    /// The force each rigid boundary exerts on the body at the end of the step (N/m).
    pub boundary_forces: Vec<[f64; 2]>,
    /// The moment about the origin of each rigid boundary's force on the body at the end of
    /// the step (N m/m, counter-clockwise positive; [`StepResult::boundary_moments`]).
    pub boundary_moments: Vec<f64>,
    /// The number of potential contacts in the last sub-step.
    pub contacts: usize,
    /// The remeshes this step did (before it, or because a triangle turned inside out).
    pub remeshes: u64,
    /// The mesh area just before and just after this step's last remesh (m² per metre), if
    /// it remeshed.
    pub remesh_area: Option<[f64; 2]>,
    /// What the active region did, in a dynamic step of a simulation that has one.
    pub region: Option<RegionReport>,
    /// The plastic work of the step (J per metre): Σ_k A_k σ_{n+1,k} · Δεᵖ_k over the
    /// plastic cells of each sub-step, with Δεᵖ = B̄Δu − C(σ_{n+1} − σ_n) the plastic strain
    /// increment (engineering shear) on the cells the sub-step solved on, summed over the
    /// sub-steps. A yield cone the material flows on makes each term non-negative; the
    /// associated cone of a cohesionless material (the Davis cone) makes it zero, so a
    /// step's plastic work on it measures how far the solve is from exact. Zero without
    /// plasticity.
    pub plastic_work: f64,
}

/// A simulation's state between two steps, less what its scene gives (materials, rigid
/// boundaries, parameters): everything that the later steps read, so that a simulation
/// restored from it ([`Simulation::restore`]) takes the same steps bit for bit. The
/// smoothing cells are left out: they are a function of the positions and the triangles
/// (each step rebuilds them so), and are rebuilt on restore.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SimulationState {
    /// The particles.
    pub particles: Particles,
    /// The effects switched on (the inertia may differ from the scene's).
    pub effects: Effects,
    /// The triangles of the current mesh.
    pub triangles: Vec<[usize; 3]>,
    /// The simulated time (s).
    pub time: f64,
    /// The counters and timers so far.
    pub stats: RunStats,
    /// The force of each rigid boundary in the last step (N/m).
    pub boundary_forces: Vec<[f64; 2]>,
    /// The moment about the origin of each rigid boundary's force in the last step (N m/m).
    pub boundary_moments: Vec<f64>,
    /// The positions at the last remesh.
    pub meshed_at: Vec<[f64; 2]>,
    /// The mesh area before and after the last remesh.
    pub last_remesh_area: Option<[f64; 2]>,
    /// The accelerations of the last dynamic (sub-)step (m/s²).
    pub acceleration: Vec<[f64; 2]>,
    /// The active region's memory.
    pub region: RegionState,
    /// The active region's counters.
    pub region_stats: RegionStats,
    /// The last solved program's point, where the next solve starts (absent in checkpoints
    /// written before it was kept: the next solve then starts cold).
    #[cfg_attr(feature = "serde", serde(default))]
    pub solver_start: Option<Start>,
}

/// A running simulation: the particles, what acts on them, and the current mesh.
#[derive(Debug, Clone)]
pub struct Simulation {
    materials: Vec<MaterialParams>,
    boundaries: Vec<RigidBoundary>,
    params: SimulationParams,
    cells: SmoothingCells,
    /// Everything the later steps read but what the scene gives and the cells.
    state: SimulationState,
    /// The step under way: what its region did, and which particles its programs solved
    /// (`None`: all, a whole sub-step).
    step_region: Option<(RegionReport, Option<Vec<bool>>)>,
}

impl Simulation {
    /// Sets up a simulation: meshes the particles (alpha shape), builds the cells and fixes
    /// each particle's mass m_k = ρ A_k (a particle in no triangle at the start gets
    /// ρ h_k², h_k its spacing).
    pub fn new(
        particles: Particles,
        materials: Vec<MaterialParams>,
        boundaries: Vec<RigidBoundary>,
        effects: Effects,
        params: SimulationParams,
    ) -> Result<Self, PfemError> {
        Self::with_known_boundary(particles, materials, boundaries, effects, params, &[])
    }

    /// As [`Simulation::new`], with the bodies' boundary edges known for the first mesh
    /// (directed, body on the left, e.g. `ParticleCloud::boundary_edges`). The plain alpha
    /// shape bridges re-entrant corners such as a cliff's toe (a 90° notch makes a triangle
    /// of circumradius h/√2, the same as a convex corner's); with the edges known it does not.
    pub fn with_known_boundary(
        mut particles: Particles,
        materials: Vec<MaterialParams>,
        boundaries: Vec<RigidBoundary>,
        effects: Effects,
        params: SimulationParams,
        known_boundary: &[[usize; 2]],
    ) -> Result<Self, PfemError> {
        if particles.is_empty() {
            return Err(invalid("particles", "the scene has no particles"));
        }
        if let Some(k) = particles
            .material
            .iter()
            .position(|&m| m >= materials.len())
        {
            return Err(invalid(
                format!("material of particle {k}"),
                format!(
                    "names material {} but there are {}",
                    particles.material[k],
                    materials.len()
                ),
            ));
        }
        params.step.validate()?;
        if !(params.alpha > 0.0 && params.alpha.is_finite()) {
            return Err(invalid(
                "alpha",
                format!("must be positive, got {}", params.alpha),
            ));
        }
        if let Some(region) = &params.region {
            region.validate()?;
            if params.midpoint_configuration {
                return Err(invalid(
                    "midpoint_configuration",
                    "is not available with an active region (region): the region's balance \
                     check reads the cells at x_n",
                ));
            }
        }
        if !(params.remesh_distance > 0.0 && params.remesh_distance.is_finite()) {
            return Err(invalid(
                "remesh_distance",
                format!(
                    "must be positive and finite, got {}",
                    params.remesh_distance
                ),
            ));
        }
        let mesh = alpha_shape_with(
            &particles.position,
            &AlphaShapeParams::new(params.alpha, Spacing::PerPoint(&particles.spacing))
                .with_known_boundary(known_boundary),
        )?
        .mesh;
        let (points, triangles) = mesh.into_parts();
        let triangles = clear_of_boundaries(&points, &particles.spacing, triangles, &boundaries);
        let mesh = TriMesh::from_parts(points, triangles);
        let cells = SmoothingCells::new(&mesh)?;
        for k in 0..particles.len() {
            let rho = materials[particles.material[k]].density();
            let a = cells.areas()[k];
            particles.mass[k] = if a > 0.0 {
                rho * a
            } else {
                rho * particles.spacing[k] * particles.spacing[k]
            };
        }
        let n_boundaries = boundaries.len();
        let state = SimulationState {
            meshed_at: particles.position.clone(),
            last_remesh_area: None,
            acceleration: vec![[0.0; 2]; particles.len()],
            region: RegionState::default(),
            region_stats: RegionStats::default(),
            solver_start: None,
            particles,
            effects,
            triangles: mesh.triangles().to_vec(),
            time: 0.0,
            stats: RunStats {
                remeshes: 1,
                ..RunStats::default()
            },
            boundary_forces: vec![[0.0; 2]; n_boundaries],
            boundary_moments: vec![0.0; n_boundaries],
        };
        Ok(Self {
            materials,
            boundaries,
            params,
            cells,
            state,
            step_region: None,
        })
    }

    /// The state between steps (see [`SimulationState`]), e.g. for a checkpoint.
    pub fn state(&self) -> SimulationState {
        self.state.clone()
    }

    /// Puts this simulation (built from the same scene) into `state`, taken from it or
    /// from a simulation of the same scene by [`Simulation::state`], and rebuilds the cells
    /// at its positions. A state that does not fit the scene (another material or boundary
    /// count, triangles naming missing particles, fields of other lengths) is refused and
    /// the simulation left as it was.
    pub fn restore(&mut self, state: SimulationState) -> Result<(), PfemError> {
        let n = state.particles.len();
        let p = &state.particles;
        let lengths = [
            p.initial_position.len(),
            p.velocity.len(),
            p.stress.len(),
            p.plastic_strain.len(),
            p.displacement.len(),
            p.mass.len(),
            p.spacing.len(),
            p.material.len(),
            p.cohesion.len(),
            p.fixed.len(),
            p.damage.len(),
            state.acceleration.len(),
        ];
        if n == 0 || lengths.iter().any(|&l| l != n) {
            return Err(invalid(
                "state.particles",
                format!("fields of {n} particles differ in length: {lengths:?}"),
            ));
        }
        if p.material.iter().any(|&m| m >= self.materials.len()) {
            return Err(invalid(
                "state.particles.material",
                format!(
                    "names a material beyond the scene's {}",
                    self.materials.len()
                ),
            ));
        }
        if state.boundary_forces.len() != self.boundaries.len() {
            return Err(invalid(
                "state.boundary_forces",
                format!(
                    "{} forces for {} rigid boundaries",
                    state.boundary_forces.len(),
                    self.boundaries.len()
                ),
            ));
        }
        if state.boundary_moments.len() != self.boundaries.len() {
            return Err(invalid(
                "state.boundary_moments",
                format!(
                    "{} moments for {} rigid boundaries",
                    state.boundary_moments.len(),
                    self.boundaries.len()
                ),
            ));
        }
        if state.triangles.iter().flatten().any(|&k| k >= n) {
            return Err(invalid(
                "state.triangles",
                format!("a triangle names a particle beyond the {n} there are"),
            ));
        }
        let cells = SmoothingCells::new(&TriMesh::from_parts(
            p.position.clone(),
            state.triangles.clone(),
        ))?;
        self.cells = cells;
        self.state = state;
        self.step_region = None;
        Ok(())
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.state.particles
    }

    /// Mutable access to the particles (e.g. to lower cohesion between steps). Masses must
    /// not be changed.
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.state.particles
    }

    /// The materials.
    pub fn materials(&self) -> &[MaterialParams] {
        &self.materials
    }

    /// The rigid boundaries.
    pub fn boundaries(&self) -> &[RigidBoundary] {
        &self.boundaries
    }

    /// Puts the body into its geostatic state before a dynamic run: one quasi-static step
    /// (equilibrium under gravity with the current strengths, free particles held), then
    /// back to the scene's inertia with the particles at rest, their displacements set to
    /// zero (displacements count from the geostatic state) and the clock back at 0. The
    /// step's work is counted in the run's statistics, as one step.
    ///
    /// A cliff loaded by gravity all at once in a dynamic step would ring elastically and
    /// start with velocities that have nothing to do with weathering.
    pub fn geostatic_start(&mut self) -> Result<StepReport, PfemError> {
        let inertia = self.state.effects.inertia;
        self.state.effects.inertia = crate::effects::Inertia::QuasiStatic;
        let report = self.step();
        self.state.effects.inertia = inertia;
        let report = report?;
        self.set_at_rest();
        for d in &mut self.state.particles.displacement {
            *d = [0.0; 2];
        }
        self.state.time = 0.0;
        Ok(report)
    }

    /// One quasi-static state from the current one (equilibrium under the current loads and
    /// strengths, no inertia, free particles held), the scene's inertia restored after it:
    /// the particles are left at rest and the clock where it was, as a state between
    /// dynamic phases takes no simulated time (the event clock of a weathering front).
    pub fn quasi_static_state(&mut self) -> Result<StepReport, PfemError> {
        let (inertia, time) = (self.state.effects.inertia, self.state.time);
        self.state.effects.inertia = crate::effects::Inertia::QuasiStatic;
        let report = self.step();
        self.state.effects.inertia = inertia;
        self.state.time = time;
        let report = report?;
        self.set_at_rest();
        Ok(report)
    }

    /// Sets every particle's velocity to zero: the state of a body at rest, e.g. after the
    /// quasi-static geostatic state that starts a dynamic run (the velocity that state's
    /// elastic settling leaves, Δu/Δt with a Δt that only labels the state, is not a motion).
    pub fn set_at_rest(&mut self) {
        for v in &mut self.state.particles.velocity {
            *v = [0.0; 2];
        }
        // The active region's last velocities are no longer the particles'.
        self.state.region.last_velocity.clear();
    }

    /// The effects switched on.
    pub fn effects(&self) -> &Effects {
        &self.state.effects
    }

    /// The parameters.
    pub fn params(&self) -> &SimulationParams {
        &self.params
    }

    /// The triangles of the current mesh.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.state.triangles
    }

    /// The smoothing cells of the current mesh.
    pub fn cells(&self) -> &SmoothingCells {
        &self.cells
    }

    /// The current mesh, at the particles' positions.
    pub fn mesh(&self) -> TriMesh {
        TriMesh::from_parts(
            self.state.particles.position.clone(),
            self.state.triangles.clone(),
        )
    }

    /// The simulated time (s).
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Counters and timers so far.
    pub fn stats(&self) -> &RunStats {
        &self.state.stats
    }

    /// The active region's counters so far.
    pub fn region_stats(&self) -> &RegionStats {
        &self.state.region_stats
    }

    /// Asks the next dynamic step to solve the whole program (a phase change: motion
    /// starts or ends). Does nothing without an active region.
    pub fn request_whole_step(&mut self) {
        self.state.region.whole_next = true;
    }

    /// The force each rigid boundary exerted on the body in the last step (N/m).
    pub fn boundary_forces(&self) -> &[[f64; 2]] {
        &self.state.boundary_forces
    }

    /// The moment about the origin, Σ x_I × f_I, of each rigid boundary's force on the body in
    /// the last step (N m/m, counter-clockwise positive): with [`Simulation::boundary_forces`]
    /// it places the resultant's line of action.
    pub fn boundary_moments(&self) -> &[f64] {
        &self.state.boundary_moments
    }

    /// The area of the current mesh (m² per metre), the sum of the cell areas.
    pub fn area(&self) -> f64 {
        self.cells.total_area()
    }

    /// Advances by one time step Δt. A sub-step whose program is not `Solved` is retried as
    /// two sub-steps of half the size, down to Δt/2^`max_halvings`; if that fails the state
    /// stays at the last sub-step that converged and the error says why. One that turns a
    /// triangle inside out is retried at once at the size at which the triangle would stay
    /// the right way round; where the scene remeshes, it is accepted at the smallest size by
    /// meshing the particles anew, and the rest of Δt is tried whole. A quasi-static step
    /// is not retried (its program does not contain Δt): it fails at once, e.g. with
    /// `PrimalInfeasible` when no statically admissible stress field exists.
    pub fn step(&mut self) -> Result<StepReport, PfemError> {
        // Phase 1: remesh when the scene asks for it.
        let remeshes = self.state.stats.remeshes;
        let fallbacks = self.state.stats.solver_fallbacks;
        if self.state.stats.steps > 0
            && self
                .state
                .effects
                .remesh_before(self.state.stats.steps, self.moved())
        {
            self.remesh()?;
        }
        let dt = self.params.step.dt;
        let mut report = StepReport {
            time: self.state.time,
            min_dt: dt,
            substeps: 0,
            iterations: 0,
            solver_fallbacks: 0,
            boundary_forces: Vec::new(),
            boundary_moments: Vec::new(),
            contacts: 0,
            remeshes: 0,
            remesh_area: None,
            region: None,
            plastic_work: 0.0,
        };
        self.step_region = None;
        let mut left = dt;
        loop {
            let cover = self.advance(left, 0, &mut report)?;
            if !cover.stopped || cover.rest <= 0.0 {
                break;
            }
            left = cover.rest;
        }
        report.remeshes = self.state.stats.remeshes - remeshes;
        report.solver_fallbacks = self.state.stats.solver_fallbacks - fallbacks;
        if report.remeshes > 0 {
            report.remesh_area = self.state.last_remesh_area;
        }
        if report.substeps > 1 {
            self.state.stats.retried_steps += 1;
        }
        if let (Some(rp), Some((r, solved))) = (self.params.region, self.step_region.take()) {
            let g = self.params.step.gravity;
            let g_dt = g[0].hypot(g[1]) * self.params.step.dt;
            self.state
                .region
                .record(&self.state.particles, &rp, g_dt, solved.as_deref());
            report.region = Some(r);
        }
        self.state.stats.steps += 1;
        report.time = self.state.time;
        report.boundary_forces = self.state.boundary_forces.clone();
        report.boundary_moments = self.state.boundary_moments.clone();
        Ok(report)
    }

    /// Removes the particles listed in `remove` (e.g. a failed mass under
    /// weathering-limited conditions) and remeshes the rest. The others keep their state and
    /// masses; their indices close up in order.
    pub fn remove_particles(&mut self, remove: &[usize]) -> Result<(), PfemError> {
        let mut gone = vec![false; self.state.particles.len()];
        for &k in remove {
            if k >= gone.len() {
                return Err(invalid(
                    "remove",
                    format!("particle {k} does not exist ({} particles)", gone.len()),
                ));
            }
            gone[k] = true;
        }
        if gone.iter().all(|&g| g) {
            return Err(invalid("remove", "would remove every particle"));
        }
        self.state.particles.retain(|k| !gone[k]);
        self.state.region = RegionState::default();
        let mut k = 0;
        self.state.acceleration.retain(|_| {
            k += 1;
            !gone[k - 1]
        });
        self.remesh()
    }

    /// The same simulation on new particles at `points`: each takes the state of the
    /// nearest current particle (stress, plastic strain, displacement, velocity, material,
    /// cohesion, spacing and fixity; its initial position is the nearest one's shifted by
    /// the same offset), and the body is meshed with `known_boundary` as its boundary
    /// (directed edges, body on the left, as in [`Simulation::with_known_boundary`]). Masses
    /// are set afresh, m_k = ρ A_k, so the total mass is ρ times the new mesh's area. The
    /// simulated time carries over, and so do the counters (one remesh more).
    ///
    /// This maps state, which the N-PFEM otherwise never does: it is meant for a body whose
    /// particles are re-seeded once, e.g. after a removal (`crate::recession`). Ties between
    /// equidistant particles go to the lower index, so the mapping is deterministic.
    pub fn refilled(
        &self,
        points: Vec<[f64; 2]>,
        known_boundary: &[[usize; 2]],
    ) -> Result<Simulation, PfemError> {
        let old = &self.state.particles;
        let nearest = nearest_points(&old.position, &points);
        let pick = |k: usize| nearest[k];
        let n = points.len();
        let mut particles = Particles::new(
            points,
            (0..n).map(|k| old.spacing[pick(k)]).collect(),
            (0..n).map(|k| old.material[pick(k)]).collect(),
            (0..n).map(|k| old.cohesion[pick(k)]).collect(),
        )?;
        for k in 0..n {
            let j = pick(k);
            let (p, q) = (particles.position[k], old.position[j]);
            let q0 = old.initial_position[j];
            particles.initial_position[k] = [q0[0] + (p[0] - q[0]), q0[1] + (p[1] - q[1])];
            particles.velocity[k] = old.velocity[j];
            particles.stress[k] = old.stress[j];
            particles.plastic_strain[k] = old.plastic_strain[j];
            particles.displacement[k] = old.displacement[j];
            particles.fixed[k] = old.fixed[j];
            particles.damage[k] = old.damage[j];
        }
        let start = Instant::now();
        let mut sim = Simulation::with_known_boundary(
            particles,
            self.materials.clone(),
            self.boundaries.clone(),
            self.state.effects,
            self.params.clone(),
            known_boundary,
        )?;
        sim.state.time = self.state.time;
        sim.state.stats = self.state.stats;
        sim.state.stats.remeshes += 1;
        sim.state.stats.remesh_time += start.elapsed().as_secs_f64();
        sim.state.boundary_forces = self.state.boundary_forces.clone();
        sim.state.boundary_moments = self.state.boundary_moments.clone();
        Ok(sim)
    }

    /// `mesh` without its triangles that reach into a rigid boundary
    /// ([`clear_of_boundaries`]).
    fn clear_of_boundaries(&self, mesh: TriMesh) -> TriMesh {
        let (points, triangles) = mesh.into_parts();
        let p = &self.state.particles;
        let triangles = clear_of_boundaries(&points, &p.spacing, triangles, &self.boundaries);
        TriMesh::from_parts(points, triangles)
    }

    /// Rebuilds the mesh from the particles (Delaunay + alpha shape, less the triangles that
    /// reach into a rigid boundary) and its cells, and records the area before and after
    /// ([`RunStats::remesh_area_change`]).
    pub fn remesh(&mut self) -> Result<(), PfemError> {
        let start = Instant::now();
        let mesh = alpha_shape(
            &self.state.particles.position,
            &self.state.particles.spacing,
            self.params.alpha,
        )?;
        let mesh = self.clear_of_boundaries(mesh);
        let before = self.cells.total_area();
        self.cells = SmoothingCells::new(&mesh)?;
        self.state.triangles = mesh.triangles().to_vec();
        let after = self.cells.total_area();
        self.state.last_remesh_area = Some([before, after]);
        self.state.stats.remesh_area_change += after - before;
        self.state.stats.remesh_area_variation += (after - before).abs();
        self.state
            .meshed_at
            .clone_from(&self.state.particles.position);
        self.state.stats.remeshes += 1;
        self.state.stats.remesh_time += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Whether some particle has moved more than `remesh_distance` times its spacing since
    /// the last remesh.
    pub fn moved(&self) -> bool {
        let f = self.params.remesh_distance;
        let p = &self.state.particles;
        if self.state.meshed_at.len() != p.len() {
            return true;
        }
        p.position
            .iter()
            .zip(&self.state.meshed_at)
            .zip(&p.spacing)
            .any(|((x, x0), h)| {
                let d = [x[0] - x0[0], x[1] - x0[1]];
                d[0] * d[0] + d[1] * d[1] > (f * h) * (f * h)
            })
    }

    /// The mesh area (m² per metre) just before and just after the last remesh, if the
    /// simulation has remeshed since it was set up.
    pub fn last_remesh_area(&self) -> Option<[f64; 2]> {
        self.state.last_remesh_area
    }

    /// Covers `dt` of the step from the current state: in one sub-step, or, when that cannot
    /// be accepted, in smaller ones. A failed sub-step is retried as two halves, except that
    /// one that turns a triangle inside out goes at once to the size at which the triangle
    /// would still be the right way round ([`inversion_fraction`]), down to the smallest
    /// sub-step Δt/2^`max_halvings`, and then covers the rest whole (one that turns only
    /// slivers over is accepted with a remesh: [`only_slivers_inverted`]). When a sub-step had to
    /// be accepted by meshing the particles anew (a triangle inverted at the smallest size),
    /// the cover stops there: the reason for the small sub-steps is gone with the old mesh,
    /// and [`Self::step`] tries what is left of Δt as a whole.
    fn advance(
        &mut self,
        dt: f64,
        depth: u32,
        report: &mut StepReport,
    ) -> Result<Cover, PfemError> {
        let (result, outcome) = self.solve(dt)?;
        report.iterations += u64::from(result.iterations);
        report.contacts = result.contact_forces.len();
        let (failure, halvings) = match outcome {
            None => match self.apply(dt, &result, self.halvings_left(dt))? {
                Applied::Accepted {
                    remeshed,
                    plastic_work,
                } => {
                    report.substeps += 1;
                    report.plastic_work += plastic_work;
                    report.min_dt = report.min_dt.min(dt);
                    return Ok(Cover {
                        rest: 0.0,
                        stopped: remeshed,
                    });
                }
                Applied::Failed { failure, halvings } => (failure, halvings),
            },
            Some(failure) => (failure, 1),
        };
        if !self.can_halve(dt) {
            return Err(PfemError::StepFailed {
                time: self.state.time,
                dt,
                halvings: depth,
                quasi_static: self.state.effects.inertia == crate::effects::Inertia::QuasiStatic,
                reason: failure,
            });
        }
        let first = dt * 0.5f64.powi(halvings as i32);
        let cover = self.advance(first, depth + halvings, report)?;
        if cover.stopped {
            return Ok(Cover {
                rest: cover.rest + (dt - first),
                stopped: true,
            });
        }
        // dt − dt/2 is dt/2 exactly: a plain halving gives two equal sub-steps.
        self.advance(dt - first, depth + 1, report)
    }

    /// Whether a sub-step of size `dt` may be retried as two of half the size: not below
    /// Δt/2^`max_halvings`, and not in a quasi-static step, whose program does not contain Δt
    /// (halving it would solve the same program again).
    fn can_halve(&self, dt: f64) -> bool {
        self.halvings_left(dt) > 0
    }

    /// How many more times a sub-step of size `dt` may be halved before it is smaller than
    /// Δt/2^`max_halvings` (0 where [`Self::can_halve`] says no).
    fn halvings_left(&self, dt: f64) -> u32 {
        if self.state.effects.inertia == crate::effects::Inertia::QuasiStatic {
            return 0;
        }
        let smallest = self.params.step.dt * 0.5f64.powi(self.params.max_halvings as i32);
        let mut k = 0;
        // The margin keeps Δt/2^k at exactly k halvings from round-off.
        while dt * 0.5f64.powi(k as i32 + 1) >= smallest * (1.0 - 1e-9) {
            k += 1;
        }
        k
    }

    /// Assembles and solves the programs of a sub-step `dt` from the current state: one, or
    /// more while the friction fixed point iterates. Gives the last result and why it cannot
    /// be accepted, if it cannot.
    fn solve(&mut self, dt: f64) -> Result<(StepResult, Option<StepFailure>), PfemError> {
        let contacts = self.contacts(dt);
        match self.params.region {
            Some(rp) if self.state.effects.inertia == crate::effects::Inertia::Dynamic => {
                self.solve_with_region(dt, contacts, &rp)
            }
            _ => {
                // What nothing supports is held in a quasi-static step.
                let held = self.unsupported(&contacts)?;
                self.solve_program(dt, contacts, &held, &[], &[])
            }
        }
    }

    /// The programs of a sub-step `dt` with `contacts`, the particles `held` and the stress
    /// blocks of `stress_nodes` (empty for all): one, or more while the friction and
    /// mean-stress fixed points iterate.
    fn solve_program(
        &mut self,
        dt: f64,
        mut contacts: Vec<Contact>,
        held: &[bool],
        stress_nodes: &[bool],
        held_motion: &[[f64; 2]],
    ) -> Result<(StepResult, Option<StepFailure>), PfemError> {
        let mut params = self.params.step.clone();
        params.dt = dt;
        let mut iterations = 0;
        let mut iterations_total = 0u32;
        // Each contact's previous (estimate, slip) pair, for a secant step on the fixed point
        // ŝ = slip(ŝ): plain substitution crawls where the slip follows its estimate closely
        // (a sliding, lightly pressed rough contact, μ = 10, moved its slip by 1% per solve)
        // and overshoots where it runs against it.
        let mut previous: Vec<Option<(f64, f64)>> = vec![None; contacts.len()];
        let mut mean = self.initial_mean_stress();
        let midpoint = self.midpoint_cells(dt);
        loop {
            let mut input = self.input(&contacts, &params, held, mean.as_deref());
            input.stress_nodes = stress_nodes;
            input.held_motion = held_motion;
            if let Some(cells) = &midpoint {
                input.cells = cells;
            }
            let mut result = solve_step(&input)?;
            // The next solve starts where this one ended, or cold after one that did not
            // end solved (a start next to an inadmissible state is a poor one).
            self.state.solver_start = result.start.take();
            iterations += 1;
            iterations_total += result.iterations;
            self.state.stats.solves += 1;
            self.state.stats.solver_iterations += u64::from(result.iterations);
            self.state.stats.solver_fallbacks += u64::from(result.solver_fallback);
            self.state.stats.warm_starts += u64::from(result.solver_start == StartUse::Warm);
            self.state.stats.warm_restarts +=
                u64::from(result.solver_start == StartUse::WarmDiscarded);
            self.state.stats.assembly_time += result.assembly_time;
            self.state.stats.solve_time += result.solve_time;
            result.iterations = iterations_total;
            if result.status != SolveStatus::Solved {
                let status = result.status;
                return Ok((result, Some(StepFailure::Solver(status))));
            }
            // The friction fixed point: compare each frictional contact's slip with its
            // estimate.
            let (mut converged, worst, relative) =
                self.friction_update(&mut contacts, &mut previous, &result.delta_u);
            let friction_converged = converged;
            // The mean-stress fixed point: substitute the solved mean stresses.
            let mut pressure_worst = 0.0f64;
            if let Some(mean) = mean
                .as_mut()
                .filter(|_| self.params.non_associated == NonAssociated::FixedPressure)
            {
                pressure_worst = self.pressure_mismatch(mean, &result.stress, stress_nodes);
                if pressure_worst > self.params.pressure_tolerance {
                    converged = false;
                }
                // Plain substitution. The solved mean stress follows its estimate with a
                // slope of about sin φ where the cone is active, so each solve gains about
                // that factor. A secant step per particle, as for the slips, diverged: a
                // particle's mean stress answers its neighbours' estimates as much as its
                // own, so its own two last pairs give no slope (the heap of the tests
                // retried 299 of 300 steps with Δt halved, 15,259 solves; with
                // substitution 6 steps, 1,838 solves).
                for (m, s) in mean.iter_mut().zip(&result.stress) {
                    *m = 0.5 * (s[0] + s[1]);
                }
            }
            if converged {
                return Ok((result, None));
            }
            if iterations >= self.params.friction_iterations {
                let failure = if friction_converged {
                    StepFailure::Pressure {
                        iterations,
                        mismatch: pressure_worst,
                    }
                } else {
                    StepFailure::Friction {
                        iterations,
                        mismatch: worst,
                        relative,
                    }
                };
                return Ok((result, Some(failure)));
            }
        }
    }

    /// One update of the friction fixed point after a solve with displacements `delta_u`:
    /// each frictional contact's slip estimate moves towards its solved slip (by a secant
    /// step on `previous`, its last (estimate, slip) pair). Whether every contact was within
    /// the slip tolerance, the largest mismatch μ|slip − ŝ| (m), and the largest over the
    /// spacing of the contact's particle.
    fn friction_update(
        &self,
        contacts: &mut [Contact],
        previous: &mut [Option<(f64, f64)>],
        delta_u: &[[f64; 2]],
    ) -> (bool, f64, f64) {
        let mut worst = 0.0f64;
        let mut relative = 0.0f64;
        let mut converged = true;
        for (i, c) in contacts.iter_mut().enumerate() {
            let mu = c.friction;
            if mu == 0.0 {
                continue;
            }
            let du = delta_u[c.particle];
            let t = c.tangent();
            let slip = (t[0] * du[0] + t[1] * du[1]).abs();
            let error = slip - c.slip_estimate;
            let tolerance = self.params.slip_tolerance * self.state.particles.spacing[c.particle];
            // A contact that the step leaves open is at its fixed point whatever its
            // estimate. The gap after the step is g = g0 + nᵀΔu = z_p + μ(slip − ŝ)
            // (step.rs, module docs): where g − μ(slip − ŝ) > 0 the contact carries
            // no force (p = 0, by complementarity with z_p or with the friction cone's
            // multiplier), and the same solution then solves the program with ŝ = slip
            // as long as g ≥ 0, since ŝ enters it only as the cost μŝ p of a p that is
            // zero. A particle of the debris in flight near the base is such a contact:
            // its slip, the tangential motion of a particle that touches nothing, is no
            // reason to re-solve.
            let gap = c.gap + c.normal[0] * du[0] + c.normal[1] * du[1];
            if gap >= 0.0 && gap - mu * error > tolerance {
                previous[i] = Some((c.slip_estimate, slip));
                c.slip_estimate = slip;
                continue;
            }
            let mismatch = mu * error.abs();
            worst = worst.max(mismatch);
            relative = relative.max(mismatch / self.state.particles.spacing[c.particle]);
            if mismatch > tolerance {
                converged = false;
            }
            // The secant step: with the slope σ = Δslip/Δŝ of the last two solves, the
            // fixed point of the linear model is ŝ + (slip − ŝ)/(1 − σ). The factor is kept
            // within [0.1, 20], and the estimate non-negative (it is a slip magnitude).
            let factor = secant_factor(previous[i], c.slip_estimate, slip);
            previous[i] = Some((c.slip_estimate, slip));
            c.slip_estimate = (c.slip_estimate + factor * error).max(0.0);
        }
        (converged, worst, relative)
    }

    /// The cells of the predicted midpoint configuration x_n + ½ v_n `dt` on the current
    /// triangles, when a dynamic step solves on them
    /// ([`SimulationParams::midpoint_configuration`]); `None` otherwise, and where the
    /// prediction turns a triangle over (the step then solves on the cells at x_n).
    fn midpoint_cells(&self, dt: f64) -> Option<SmoothingCells> {
        if !self.params.midpoint_configuration
            || self.state.effects.inertia != crate::effects::Inertia::Dynamic
        {
            return None;
        }
        let p = &self.state.particles;
        let mid: Vec<[f64; 2]> = p
            .position
            .iter()
            .zip(&p.velocity)
            .map(|(x, v)| [x[0] + 0.5 * v[0] * dt, x[1] + 0.5 * v[1] * dt])
            .collect();
        SmoothingCells::new(&TriMesh::from_parts(mid, self.state.triangles.clone())).ok()
    }

    /// What the active region reads of the current state.
    fn region_context(&self) -> RegionContext<'_> {
        RegionContext {
            particles: &self.state.particles,
            cells: &self.cells,
            materials: &self.materials,
            boundaries: &self.boundaries,
            step: &self.params.step,
            gravity: self.state.effects.gravity,
        }
    }

    /// A sub-step `dt` with an active region ([`crate::region`]): the region's program,
    /// checked by the out-of-balance force on the held particles and solved again with the
    /// unbalanced ones and their rings woken, up to `max_resolves` times; the whole program
    /// when the region's state asks for it (every `whole_every` steps, a phase change) or
    /// the re-solves do not balance.
    fn solve_with_region(
        &mut self,
        dt: f64,
        contacts: Vec<Contact>,
        rp: &RegionParams,
    ) -> Result<(StepResult, Option<StepFailure>), PfemError> {
        let start = Instant::now();
        let n = self.state.particles.len();
        let mut region = select(&self.region_context(), &self.state.region, rp);
        self.state.region_stats.selections += 1;
        self.state.region_stats.seeds.add(&region.seeds);
        let (_, total) = region.dofs(&self.state.particles);
        if self.state.region.wants_whole(n, rp) {
            // The check: the particles this region would hold, in the state reached.
            if self.state.region.since_moved.len() == n {
                let held = region.held();
                let motion = self.held_motion(&held, dt, rp);
                let balance = out_of_balance(
                    &self.region_context(),
                    &held,
                    &motion,
                    &self.state.particles.stress,
                    &contacts,
                    dt,
                    rp.balance_tolerance,
                );
                self.state.region_stats.unbalanced_at_checks += balance.unbalanced.len() as u64;
                self.state.region_stats.worst_at_checks =
                    self.state.region_stats.worst_at_checks.max(balance.worst);
            }
            return self.solve_whole(dt, contacts, total, 0, start);
        }
        if rp.hold == Hold::Predicted {
            self.wake_moving_contacts(&mut region, &contacts, dt, rp);
        }
        let mut resolves = 0u32;
        let mut iterations = 0u32;
        loop {
            let held = region.held();
            let motion = self.held_motion(&held, dt, rp);
            let (dofs, _) = region.dofs(&self.state.particles);
            let (mut result, failure) = if region.is_empty() {
                (self.still_result(&motion), None)
            } else {
                let inside: Vec<Contact> = contacts
                    .iter()
                    .filter(|c| region.active[c.particle])
                    .cloned()
                    .collect();
                self.solve_program(dt, inside, &held, &region.stress_nodes, &motion)?
            };
            iterations += result.iterations;
            result.iterations = iterations;
            if failure.is_some() {
                self.state.region_stats.region_time += start.elapsed().as_secs_f64();
                return Ok((result, failure));
            }
            let mut balance = out_of_balance(
                &self.region_context(),
                &held,
                &motion,
                &result.stress,
                &contacts,
                dt,
                rp.balance_tolerance,
            );
            self.state.region_stats.balance_wakes += balance.unbalanced.len() as u64;
            if rp.hold == Hold::Predicted {
                let yielded = self.yielded_outside(&region, &result.stress, rp);
                self.state.region_stats.yield_wakes += yielded.len() as u64;
                balance.unbalanced.extend(yielded);
            }
            if balance.unbalanced.is_empty() {
                for (b, f) in result
                    .boundary_forces
                    .iter_mut()
                    .zip(&balance.boundary_forces)
                {
                    b[0] += f[0];
                    b[1] += f[1];
                }
                for (m, dm) in result
                    .boundary_moments
                    .iter_mut()
                    .zip(&balance.boundary_moments)
                {
                    *m += dm;
                }
                let st = &mut self.state.region_stats;
                st.region_steps += 1;
                st.still_steps += u64::from(region.is_empty());
                st.resolves += u64::from(resolves);
                st.region_dofs += dofs as u64;
                st.region_total_dofs += total as u64;
                st.region_time += start.elapsed().as_secs_f64();
                let report = RegionReport {
                    dofs,
                    total_dofs: total,
                    cones: result.counts.second_order_cones,
                    resolves,
                    whole: false,
                };
                self.note_region(report, Some(&region));
                return Ok((result, None));
            }
            if resolves >= rp.max_resolves {
                self.state.region_stats.resolves += u64::from(resolves);
                self.state.region_stats.fallbacks += 1;
                self.state.region_stats.region_time += start.elapsed().as_secs_f64();
                return self.solve_whole(dt, contacts, total, resolves, Instant::now());
            }
            region.wake(&self.cells, &balance.unbalanced, rp.rings);
            resolves += 1;
        }
    }

    /// A dynamic sub-step of the whole program, in a simulation with an active region.
    fn solve_whole(
        &mut self,
        dt: f64,
        contacts: Vec<Contact>,
        total: usize,
        resolves: u32,
        start: Instant,
    ) -> Result<(StepResult, Option<StepFailure>), PfemError> {
        let (result, failure) = self.solve_program(dt, contacts, &[], &[], &[])?;
        let st = &mut self.state.region_stats;
        st.whole_steps += 1;
        st.whole_dofs += total as u64;
        st.whole_time += start.elapsed().as_secs_f64();
        if failure.is_none() {
            let report = RegionReport {
                dofs: total,
                total_dofs: total,
                cones: result.counts.second_order_cones,
                resolves,
                whole: true,
            };
            self.note_region(report, None);
        }
        Ok((result, failure))
    }

    /// Adds a solved sub-step's region to the step under way: its report (re-solves
    /// summed) and the particles its program solved (`None`: all).
    fn note_region(&mut self, mut report: RegionReport, region: Option<&Region>) {
        let (previous, solved) = match self.step_region.take() {
            Some((r, solved)) => (r.resolves, solved),
            None => (0, Some(vec![false; self.state.particles.len()])),
        };
        report.resolves += previous;
        let solved = match (solved, region) {
            (Some(mut s), Some(region)) => {
                for (s, &r) in s.iter_mut().zip(&region.stress_nodes) {
                    *s |= r;
                }
                Some(s)
            }
            _ => None,
        };
        self.step_region = Some((report, solved));
    }

    /// With [`Hold::Predicted`], wakes the held particles whose contact the region's program
    /// would leave out while it matters: a held particle's contact is not in the program, and
    /// the balance check takes the contact force that balances it best, as for a particle at
    /// rest. What moves along a boundary it touches, or towards one faster than the seeds'
    /// change of velocity, is solved.
    fn wake_moving_contacts(
        &mut self,
        region: &mut Region,
        contacts: &[Contact],
        dt: f64,
        rp: &RegionParams,
    ) {
        let p = &self.state.particles;
        let g = self.params.step.gravity;
        let closing_speed = rp.acceleration * g[0].hypot(g[1]) * dt;
        let closing: Vec<usize> = contacts
            .iter()
            .filter(|c| !region.active[c.particle])
            .filter(|c| {
                let v = p.velocity[c.particle];
                let vn = v[0] * c.normal[0] + v[1] * c.normal[1];
                let touching = c.touches(p.spacing[c.particle]);
                vn < -closing_speed || (touching && v[0].hypot(v[1]) > rp.speed)
            })
            .map(|c| c.particle)
            .collect();
        self.state.region_stats.contact_wakes += closing.len() as u64;
        if !closing.is_empty() {
            region.wake(&self.cells, &closing, rp.rings);
        }
    }

    /// The motion of the `held` particles over a sub-step `dt`: their predicted Δu = v_n Δt
    /// with [`Hold::Predicted`] (fixed directions and particles without mass at rest, as the
    /// whole program leaves them, and particles no faster than [`RegionParams::speed`]: a
    /// settled body keeps velocities at that level that do not decay, and moving a stiff
    /// body by them strains it more than holding it still), else none (Δu = 0).
    fn held_motion(&self, held: &[bool], dt: f64, rp: &RegionParams) -> Vec<[f64; 2]> {
        if rp.hold != Hold::Predicted {
            return Vec::new();
        }
        let p = &self.state.particles;
        (0..p.len())
            .map(|k| {
                let mut u = [0.0; 2];
                let moving = p.velocity[k][0].hypot(p.velocity[k][1]) > rp.speed;
                for d in 0..2 {
                    if held[k] && moving && !p.fixed[k][d] && p.mass[k] > 0.0 {
                        u[d] = p.velocity[k][d] * dt;
                    }
                }
                u
            })
            .collect()
    }

    /// The particles outside `region`'s program whose stress after a step (`stress`), taken
    /// elastically, has come near the program's yield cone: within `yield_ratio` of the Davis
    /// cone (βc, φ*) that a non-associated material is written with (the Mohr-Coulomb cone
    /// for an associated one), which lies inside the fixed-pressure cones too. They must be
    /// solved. None without plasticity.
    fn yielded_outside(
        &self,
        region: &Region,
        stress: &[[f64; 3]],
        rp: &RegionParams,
    ) -> Vec<usize> {
        if !self.state.effects.plasticity {
            return Vec::new();
        }
        let p = &self.state.particles;
        let floor = self.params.step.yield_radius_floor;
        (0..p.len())
            .filter(|&k| !region.stress_nodes[k] && p.mass[k] > 0.0)
            .filter(|&k| {
                let material = &self.materials[p.material[k]];
                let Some(mc) = material.mohr_coulomb() else {
                    return false;
                };
                let reduced = mc.davis_reduced();
                let s = stress[k];
                let mean = 0.5 * (s[0] + s[1]);
                let radius = 0.5 * (s[0] - s[1]).hypot(2.0 * s[2]);
                let strength = (mc.davis_factor() * p.cohesion[k] * reduced.cos_friction()
                    - mean * reduced.sin_friction())
                .max(floor);
                radius >= rp.yield_ratio * strength
            })
            .collect()
    }

    /// The result of a sub-step in which nothing is solved: every particle moves by `motion`
    /// (none: at rest) and every stress takes that motion elastically.
    fn still_result(&self, motion: &[[f64; 2]]) -> StepResult {
        let n = self.state.particles.len();
        let areas = self.cells.areas();
        let u: Vec<f64> = motion.iter().flatten().copied().collect();
        let stress = (0..n)
            .map(|k| {
                let material = &self.materials[self.state.particles.material[k]];
                if !crate::step::carries_stress(
                    areas[k],
                    self.state.particles.mass[k],
                    material.density(),
                ) {
                    return [0.0; 3];
                }
                let s = self.state.particles.stress[k];
                if u.is_empty() {
                    s
                } else {
                    crate::step::strained_elastically(material, &self.cells, k, &u, s)
                }
            })
            .collect();
        StepResult {
            status: SolveStatus::Solved,
            delta_u: if motion.is_empty() {
                vec![[0.0; 2]; n]
            } else {
                motion.to_vec()
            },
            stress,
            contact_forces: Vec::new(),
            boundary_forces: vec![[0.0; 2]; self.boundaries.len()],
            boundary_moments: vec![0.0; self.boundaries.len()],
            iterations: 0,
            start: None,
            solver_start: StartUse::Cold,
            solver_fallback: false,
            assembly_time: 0.0,
            solve_time: 0.0,
            counts: talus_conic::ProblemCounts::default(),
        }
    }

    /// The first mean-stress estimates of the fixed-pressure cones, those of σ_n (Pa, tension
    /// positive); `None` when the steps write none.
    fn initial_mean_stress(&self) -> Option<Vec<f64>> {
        self.fixed_pressure().then(|| {
            self.state
                .particles
                .stress
                .iter()
                .map(|s| 0.5 * (s[0] + s[1]))
                .collect()
        })
    }

    /// Whether steps write fixed-pressure cones: [`NonAssociated::FixedPressure`] or
    /// [`NonAssociated::LaggedPressure`] with plasticity on and some non-associated material.
    fn fixed_pressure(&self) -> bool {
        matches!(
            self.params.non_associated,
            NonAssociated::FixedPressure | NonAssociated::LaggedPressure
        ) && self.state.effects.plasticity
            && self
                .materials
                .iter()
                .any(|m| m.mohr_coulomb().is_some_and(|mc| !mc.is_associated()))
    }

    /// The largest relative mismatch of the fixed-pressure cones between the estimated mean
    /// stresses `mean` and the solved `stress`: at a particle on its cone (shear radius q at
    /// the radius r̂ of the estimate, to within the tolerance), |r̂ − r| / r with r the radius
    /// at the solved mean stress; at one inside it, how far q exceeds r, over r. The radii are
    /// floored at 10⁻³ of the program's reference stress: below that a radius counts as
    /// that (a particle at a free surface of cohesionless material has σm near 0). Only the
    /// stresses of the program count (`stress_nodes`, empty for all): a stress an active
    /// region keeps out of it does not depend on the estimate.
    fn pressure_mismatch(&self, mean: &[f64], stress: &[[f64; 3]], stress_nodes: &[bool]) -> f64 {
        let tol = self.params.pressure_tolerance;
        let floor = 1e-3 * self.params.step.scaling.stress();
        let areas = self.cells.areas();
        let mut worst = 0.0f64;
        for k in 0..self.state.particles.len() {
            if stress_nodes.get(k) == Some(&false) {
                continue;
            }
            let density = self.materials[self.state.particles.material[k]].density();
            if !crate::step::carries_stress(areas[k], self.state.particles.mass[k], density) {
                continue;
            }
            let Some(mc) = self.materials[self.state.particles.material[k]].mohr_coulomb() else {
                continue;
            };
            if mc.is_associated() {
                continue;
            }
            let (sp, cp) = (mc.sin_friction(), mc.cos_friction());
            let sq = mc.dilation_rad().sin();
            let c = self.state.particles.cohesion[k];
            let apex = talus_material::apex_mean_stress(c, sp, cp);
            let s = stress[k];
            let m = 0.5 * (s[0] + s[1]);
            let q = 0.5 * (s[0] - s[1]).hypot(2.0 * s[2]);
            // The radius of the cone at σm = x for an estimate e, and the true one (e = x).
            let radius = |e: f64, x: f64| c * cp - e.min(apex) * (sp - sq) - x * sq;
            let r_true = radius(m, m).max(floor);
            let r_hat = radius(mean[k], m).max(floor);
            let e = if q >= r_hat * (1.0 - tol) {
                (r_hat - r_true).abs() / r_true
            } else {
                (q - r_true).max(0.0) / r_true
            };
            worst = worst.max(e);
        }
        worst
    }

    /// The potential contacts of a step of size `dt` from the current state, each with its
    /// first slip estimate (the tangential motion of the last step, extrapolated in a dynamic
    /// step). Empty unless the contact effect is on.
    pub fn contacts(&self, dt: f64) -> Vec<Contact> {
        if !self.state.effects.contact {
            return Vec::new();
        }
        // How far a particle may travel in the step, twice over: its last motion, plus the
        // fall under gravity in a dynamic step (a quasi-static step has no such scale: its
        // Δt is a load parameter, not a time).
        let dynamic = self.state.effects.inertia == crate::effects::Inertia::Dynamic;
        let g = if dynamic {
            self.params.step.gravity[0].hypot(self.params.step.gravity[1])
        } else {
            0.0
        };
        let reach: Vec<f64> = self
            .state
            .particles
            .velocity
            .iter()
            .map(|v| 2.0 * (v[0].hypot(v[1]) * dt + 0.5 * g * dt * dt))
            .collect();
        let mut contacts = detect_contacts(
            &self.state.particles.position,
            &self.state.particles.spacing,
            &reach,
            &self.cells,
            &self.boundaries,
        );
        // A particle that cannot move (fixed in both directions, or held because it is in no
        // triangle during a quasi-static step) takes no contact force.
        // Nor does one whose normal lies along its fixed directions: p would appear in no
        // equilibrium row, and its cost g0 p would be unbounded below for g0 < 0.
        contacts.retain(|c| {
            let k = c.particle;
            let fixed = self.state.particles.fixed[k];
            let normal_free = (0..2).any(|d| !fixed[d] && c.normal[d].abs() > 1e-12);
            let density = self.materials[self.state.particles.material[k]].density();
            let stressed = crate::step::carries_stress(
                self.cells.areas()[k],
                self.state.particles.mass[k],
                density,
            );
            normal_free && (dynamic || stressed)
        });
        // No two contacts of a particle may squeeze it (boundary.rs): after the drops, so
        // that a contact the program does not have lowers no other's friction.
        cap_corner_friction(&mut contacts);
        // The first slip estimate: the tangential motion of the step, |tᵀΔu| with
        // Δu = Δt (θ2 v_{n+1} + (1 − θ2) v_n) and v_{n+1} extrapolated from the last
        // sub-step's acceleration, v_n + a Δt (a slide that accelerates steadily, under
        // gravity, is then estimated to well within the fixed point's tolerance, where v_n
        // alone is a step behind and costs a re-solve). Only where the contact slid in both
        // of the last two steps, in the same direction, by more than the fixed point's
        // tolerance allows for (μ |v_t| Δt above it): extrapolating a contact that has just
        // started to slip, or sticks, can select another converged answer of the fixed
        // point (a thin weak column then stood where it falls). Elsewhere, where the
        // extrapolation would stop or reverse the slide, and in a quasi-static step (no
        // accelerations), v_n alone.
        let th2 = self.params.step.theta2;
        for c in &mut contacts {
            let v = self.state.particles.velocity[c.particle];
            let t = c.tangent();
            let vt = t[0] * v[0] + t[1] * v[1];
            let vt = if dynamic {
                let a = self
                    .state
                    .acceleration
                    .get(c.particle)
                    .copied()
                    .unwrap_or([0.0; 2]);
                let at = t[0] * a[0] + t[1] * a[1];
                let ahead = vt + th2 * at * dt;
                let before = vt - at * dt;
                let mu = c.friction;
                let floor = self.params.slip_tolerance * self.state.particles.spacing[c.particle];
                let sliding = mu * vt.abs() * dt > floor
                    && mu * before.abs() * dt > floor
                    && before * vt > 0.0;
                if sliding && ahead * vt > 0.0 {
                    ahead
                } else {
                    vt
                }
            } else {
                vt
            };
            c.slip_estimate = vt.abs() * dt;
        }
        contacts
    }

    /// The step input of the current state with `contacts`, `params` and the particles held.
    fn input<'a>(
        &'a self,
        contacts: &'a [Contact],
        params: &'a StepParams,
        held: &'a [bool],
        mean_stress: Option<&'a [f64]>,
    ) -> StepInput<'a> {
        StepInput {
            particles: &self.state.particles,
            cells: &self.cells,
            contacts,
            materials: &self.materials,
            boundaries: &self.boundaries,
            effects: &self.state.effects,
            params,
            held,
            held_motion: &[],
            stress_nodes: &[],
            mean_stress,
            start: self.state.solver_start.as_ref(),
        }
    }

    /// The particles a quasi-static step must hold: those of every part of the mesh
    /// (connected component) with no fixed direction and no potential contact, which nothing
    /// supports. Empty for a dynamic step, or when every part is supported.
    pub fn unsupported(&self, contacts: &[Contact]) -> Result<Vec<bool>, PfemError> {
        if self.state.effects.inertia == crate::effects::Inertia::Dynamic {
            return Ok(Vec::new());
        }
        let components = talus_geometry::connected_components(&TriMesh::from_parts(
            self.state.particles.position.clone(),
            self.state.triangles.clone(),
        ))?;
        let mut supported = vec![false; components.count];
        let of = &components.of_point;
        for (k, f) in self.state.particles.fixed.iter().enumerate() {
            if let Some(c) = of[k]
                && (f[0] || f[1])
            {
                supported[c] = true;
            }
        }
        for contact in contacts {
            if let Some(c) = of[contact.particle] {
                supported[c] = true;
            }
        }
        if supported.iter().all(|&s| s) {
            return Ok(Vec::new());
        }
        Ok(of
            .iter()
            .map(|c| c.is_some_and(|c| !supported[c]))
            .collect())
    }

    /// The cone program of the next step (size Δt) from the current state, as
    /// [`Simulation::step`] would assemble it first, without advancing: for inspecting what
    /// a scene builds (the counts of variables, rows and cones of each effect).
    pub fn next_program(&self) -> Result<(talus_conic::Problem, StepLayout), PfemError> {
        let contacts = self.contacts(self.params.step.dt);
        let held = self.unsupported(&contacts)?;
        let mean = self.initial_mean_stress();
        assemble(&self.input(&contacts, &self.params.step, &held, mean.as_deref()))
    }

    /// Solves the first program of the next step (size Δt) without advancing the state (the
    /// friction fixed point's first pass), from the cold start: it is asked for where the
    /// step is expected to fail (the mechanism of a collapse), and a warm start into a
    /// program without a solution only delays its certificate. The caller must check its
    /// status.
    pub fn solve_next(&self) -> Result<StepResult, PfemError> {
        let contacts = self.contacts(self.params.step.dt);
        let held = self.unsupported(&contacts)?;
        let mean = self.initial_mean_stress();
        let mut input = self.input(&contacts, &self.params.step, &held, mean.as_deref());
        input.start = None;
        solve_step(&input)
    }

    /// Updates the particles with a converged step (DESIGN.md §3, item 4) and rebuilds the
    /// cells at the new positions. `halvings_left`: how many more times a failure here may be
    /// retried with Δt halved ([`Self::halvings_left`]).
    fn apply(&mut self, dt: f64, r: &StepResult, halvings_left: u32) -> Result<Applied, PfemError> {
        // Phase 1: the cells at the new positions, before anything is committed. A triangle
        // turned inside out is a failed sub-step, retried smaller: the step's small-strain
        // increment has moved a particle across its triangle. Where the scene remeshes and
        // the sub-step cannot be halved any more, the particles are meshed anew where they
        // now are (docs/formulation.md, "Retries": why such a step is not accepted at once).
        let start = Instant::now();
        let moved: Vec<[f64; 2]> = self
            .state
            .particles
            .position
            .iter()
            .zip(&r.delta_u)
            .map(|(x, d)| [x[0] + d[0], x[1] + d[1]])
            .collect();
        let cells = match SmoothingCells::new(&TriMesh::from_parts(
            moved.clone(),
            self.state.triangles.clone(),
        )) {
            Ok(cells) => Some(cells),
            Err(talus_smoothing::SmoothingError::NonPositiveArea { triangle, .. }) => {
                let never = self.state.effects.remeshing == crate::effects::Remeshing::Never;
                // A sub-step that turned only slivers over is accepted, with a remesh: see
                // `only_slivers_inverted`.
                let slivers = only_slivers_inverted(
                    &self.state.particles.position,
                    &r.delta_u,
                    &self.state.triangles,
                    &self.state.particles.spacing,
                );
                if never || (!slivers && halvings_left > 0) {
                    self.state.stats.remesh_time += start.elapsed().as_secs_f64();
                    let s = inversion_fraction(
                        &self.state.particles.position,
                        &r.delta_u,
                        &self.state.triangles,
                    );
                    return Ok(Applied::Failed {
                        failure: StepFailure::InvertedTriangle { triangle },
                        halvings: halvings_needed(s).clamp(1, halvings_left.max(1)),
                    });
                }
                None
            }
            Err(e) => return Err(e.into()),
        };
        self.state.stats.remesh_time += start.elapsed().as_secs_f64();

        // Phase 2: commit.
        let th2 = self.params.step.theta2;
        let midpoint = if self.state.effects.plasticity {
            self.midpoint_cells(dt)
        } else {
            None
        };
        let p = &mut self.state.particles;
        let n = p.len();
        // Plastic strain increments: Δεᵖ = B̄Δu − CΔσ at plastic cells, on the cells the
        // step solved on, and their work σ_{n+1} · Δεᵖ.
        let mut plastic_work = 0.0;
        if self.state.effects.plasticity {
            let solved_on = midpoint.as_ref().unwrap_or(&self.cells);
            let du: Vec<f64> = r.delta_u.iter().flat_map(|d| [d[0], d[1]]).collect();
            for k in 0..n {
                let material = &self.materials[p.material[k]];
                let stressed = crate::step::carries_stress(
                    solved_on.areas()[k],
                    p.mass[k],
                    material.density(),
                );
                if material.mohr_coulomb().is_none() || !stressed {
                    continue;
                }
                let total = solved_on.strain(k, &du);
                let c = material.elastic().compliance();
                let ds: [f64; 3] = std::array::from_fn(|i| r.stress[k][i] - p.stress[k][i]);
                let ep: [f64; 3] = std::array::from_fn(|i| {
                    total[i] - (0..3).map(|j| c[i][j] * ds[j]).sum::<f64>()
                });
                p.plastic_strain[k] += (ep[0] - ep[1]).hypot(ep[2]);
                plastic_work +=
                    solved_on.areas()[k] * (0..3).map(|i| r.stress[k][i] * ep[i]).sum::<f64>();
            }
        }
        self.state.acceleration.resize(n, [0.0; 2]);
        for k in 0..n {
            let du = r.delta_u[k];
            for d in 0..2 {
                // θ2 v_{n+1} + (1 − θ2) v_n = Δu/Δt (eq. 2).
                let v = (du[d] / dt - (1.0 - th2) * p.velocity[k][d]) / th2;
                self.state.acceleration[k][d] = (v - p.velocity[k][d]) / dt;
                p.velocity[k][d] = v;
                p.displacement[k][d] += du[d];
            }
            p.stress[k] = r.stress[k];
        }
        p.position = moved;
        self.state.boundary_forces = r.boundary_forces.clone();
        self.state.boundary_moments = r.boundary_moments.clone();
        self.state.time += dt;
        // Phase 3: the cells follow the particles (an updated Lagrangian mesh), or the
        // particles are meshed anew.
        let remeshed = cells.is_none();
        match cells {
            Some(cells) => self.cells = cells,
            None => self.remesh()?,
        }
        Ok(Applied::Accepted {
            remeshed,
            plastic_work,
        })
    }
}

/// How much of a sub-step [`Simulation::advance`] left uncovered.
#[derive(Debug, Clone, Copy)]
struct Cover {
    /// The time not covered (s), 0 when all was.
    rest: f64,
    /// Whether the cover stopped at a sub-step accepted by remeshing (the rest is to be tried
    /// whole on the new mesh).
    stopped: bool,
}

/// What [`Simulation::apply`] made of a converged sub-step.
#[derive(Debug, Clone, Copy)]
enum Applied {
    /// Committed; `remeshed` when a triangle inverted and the particles were meshed anew.
    Accepted {
        /// Whether the particles were meshed anew.
        remeshed: bool,
        /// The sub-step's plastic work (J/m, [`StepReport::plastic_work`]).
        plastic_work: f64,
    },
    /// Not committed: why, and how many halvings the retry should take at once.
    Failed {
        /// Why.
        failure: StepFailure,
        /// Halvings of the retry's first sub-step (1 but for an inverted triangle).
        halvings: u32,
    },
}

/// Twice the signed area (m², positive counter-clockwise) of triangle `t` with its vertices
/// moved to x + s Δu, from positions `start` and increments `du`.
fn twice_area_along(start: &[[f64; 2]], du: &[[f64; 2]], t: &[usize; 3], s: f64) -> f64 {
    let p = t.map(|k| [start[k][0] + s * du[k][0], start[k][1] + s * du[k][1]]);
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1])
}

/// The smallest fraction s ∈ (0, 1] of the displacement increments `du` at which a triangle
/// of `triangles` (counter-clockwise at `start`) that is inside out at s = 1 reaches zero
/// area; 1 if none is. The signed area of a triangle whose vertices move along x + s Δu is a
/// quadratic in s, positive at s = 0; one that is not positive at s = 1 crosses zero once in
/// between (an odd number of roots, at most two), found by bisection.
fn inversion_fraction(start: &[[f64; 2]], du: &[[f64; 2]], triangles: &[[usize; 3]]) -> f64 {
    let area = |t: &[usize; 3], s: f64| twice_area_along(start, du, t, s);
    let mut first = 1.0f64;
    for t in triangles {
        if area(t, 1.0) > 0.0 {
            continue;
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if area(t, mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        first = first.min(hi);
    }
    first
}

/// Start area, as a fraction of h²/2 (h the mean spacing of its vertices), under which a
/// triangle is a sliver for [`only_slivers_inverted`]. A regular triangle of the particle
/// clouds has about 0.87 h²/2; the slivers of particles that meet on the cliff of section 6
/// had 10⁻⁵ to 2·10⁻⁴ of h²/2, and the next smallest triangles of those meshes 10⁻² or more.
const SLIVER_AREA: f64 = 1e-3;

/// Whether every triangle of `triangles` that the increments `du` turn inside out (or flat)
/// started as a sliver (area under [`SLIVER_AREA`] h²/2), and at least one did.
///
/// Two particles that come within 10⁻⁴-10⁻³ h of each other (debris that meets) make such
/// triangles, and any relative motion of the pair turns one over: halving the sub-step does
/// not cure it, and the remesh keeps the pair together, so every later sub-step turned one
/// over again (6-11 sub-steps a step on the fine cliff). A sliver's cells carry a share of
/// its area, at most a thousandth of a regular triangle's, so a sub-step that turns only
/// slivers over has not deformed the mesh beyond what its strains describe, and it is
/// accepted with a remesh. A sub-step that turns any other triangle over is still retried,
/// its size set by all the inverted triangles, slivers included (sizing it by the others
/// alone let the frictional 0.25 m column of the hard cases press a particle 5.8 mm into its
/// base, where it stays within 2.5 mm).
fn only_slivers_inverted(
    start: &[[f64; 2]],
    du: &[[f64; 2]],
    triangles: &[[usize; 3]],
    spacing: &[f64],
) -> bool {
    let twice_area = |t: &[usize; 3], s: f64| twice_area_along(start, du, t, s);
    let mut any = false;
    for t in triangles {
        if twice_area(t, 1.0) > 0.0 {
            continue;
        }
        let h = t.iter().map(|&k| spacing[k]).sum::<f64>() / 3.0;
        // Twice the area against twice SLIVER_AREA h²/2.
        if twice_area(t, 0.0) >= SLIVER_AREA * h * h {
            return false;
        }
        any = true;
    }
    any
}

/// How many halvings make a sub-step's first part shorter than the fraction `s` of it, the
/// least k with 2⁻ᵏ < s.
fn halvings_needed(s: f64) -> u32 {
    let mut k = 0;
    while 0.5f64.powi(k as i32) >= s && k < 64 {
        k += 1;
    }
    k
}

/// The step factor of a secant update on a fixed point x = f(x): with the previous
/// (estimate, value) pair and the current ones, the slope σ = Δvalue/Δestimate, the fixed
/// point of the linear model lies at estimate + (value − estimate)/(1 − σ). The factor
/// 1/(1 − σ) is kept within [0.1, 20] (20 where σ ≥ 1); 1 (plain substitution) without a
/// previous pair or where the estimate did not move.
fn secant_factor(previous: Option<(f64, f64)>, estimate: f64, value: f64) -> f64 {
    match previous {
        Some((e0, v0)) if (estimate - e0).abs() > 1e-300 => {
            let slope = (value - v0) / (estimate - e0);
            if slope < 1.0 {
                (1.0 / (1.0 - slope)).clamp(0.1, 20.0)
            } else {
                20.0
            }
        }
        _ => 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::{
        NonAssociated, Simulation, SimulationParams, halvings_needed, inversion_fraction,
        only_slivers_inverted,
    };
    use crate::{Effects, Inertia, Particles, Remeshing, Scaling, StepParams};
    use talus_material::{ElasticParams, MaterialParams, MohrCoulombParams};

    /// The fixed-pressure fixed point judges only the stresses of the program: a stress on
    /// its estimate's cone away from its own mean counts when it is in the program and not
    /// when an active region keeps it out (it does not depend on the estimate).
    #[test]
    fn the_pressure_mismatch_counts_only_the_programs_stresses() {
        let points: Vec<[f64; 2]> = (0..25)
            .map(|i| [0.5 * f64::from(i % 5), 0.5 * f64::from(i / 5)])
            .collect();
        let (c, phi) = (1e4, 30.0f64);
        let particles = Particles::new(points, vec![0.5; 25], vec![0; 25], vec![c; 25]).unwrap();
        let material = MaterialParams::new(
            2000.0,
            ElasticParams::new(1e7, 0.3).unwrap(),
            Some(MohrCoulombParams::new(c, phi, 0.0).unwrap()),
        )
        .unwrap();
        let effects = Effects {
            gravity: true,
            inertia: Inertia::Dynamic,
            plasticity: true,
            contact: false,
            remeshing: Remeshing::Never,
        };
        let scaling = Scaling::for_body(2.0, 2000.0, 10.0, c);
        let mut params = SimulationParams::new(StepParams {
            dt: 0.01,
            theta1: 1.0,
            theta2: 1.0,
            gravity: [0.0, -10.0],
            scaling,
            solver: talus_conic::Settings::default(),
            yield_radius_floor: 1e-6 * scaling.stress(),
        });
        params.non_associated = NonAssociated::FixedPressure;
        let sim = Simulation::new(particles, vec![material], Vec::new(), effects, params).unwrap();
        // The middle particle: mean stress −10 kPa, its estimate −20 kPa, and its shear
        // radius on the estimate's cone, c cos φ + 20 kPa · sin φ (ψ = 0).
        let k = 12;
        assert!(sim.cells.areas()[k] > 0.0);
        let (sin, cos) = phi.to_radians().sin_cos();
        let q = c * cos + 2e4 * sin;
        let mut stress = vec![[0.0; 3]; 25];
        stress[k] = [-1e4, -1e4, q];
        let mut mean = vec![0.0; 25];
        mean[k] = -2e4;
        let all = sim.pressure_mismatch(&mean, &stress, &[]);
        let expected = 1e4 * sin / (c * cos + 1e4 * sin);
        assert!((all - expected).abs() < 1e-12, "{all} against {expected}");
        let mut in_program = vec![true; 25];
        assert_eq!(sim.pressure_mismatch(&mean, &stress, &in_program), all);
        in_program[k] = false;
        assert_eq!(sim.pressure_mismatch(&mean, &stress, &in_program), 0.0);
    }

    /// A vertex moving straight across the opposite edge: the area is linear in s and
    /// vanishes where the vertex meets the edge's line.
    #[test]
    fn the_inversion_fraction_is_where_the_area_vanishes() {
        let start = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]];
        let tri = [[0, 1, 2]];
        // Vertex 2 goes from y = 1 to y = −3: it crosses y = 0 a quarter of the way.
        let du = [[0.0, 0.0], [0.0, 0.0], [0.0, -4.0], [0.0, 0.0]];
        let s = inversion_fraction(&start, &du, &tri);
        assert!((s - 0.25).abs() < 1e-12, "s = {s}");
        assert_eq!(halvings_needed(s), 3, "1/8 < 0.25 ≤ 1/4");
        // The smallest root of a quadratic area: vertices 1 and 2 both move, towards and
        // then past each other's lines. 2A(s) = (1 − s)(1 − s) − (s)(s) = 1 − 2s: s = 0.5.
        let du = [[0.0, 0.0], [-1.0, 1.0], [1.0, -1.0], [0.0, 0.0]];
        let s = inversion_fraction(&start, &du, &tri);
        assert!((s - 0.5).abs() < 1e-12, "s = {s}");
        assert_eq!(halvings_needed(s), 2);
        // Nothing inverts: 1.
        let du = [[0.0; 2]; 4];
        assert_eq!(inversion_fraction(&start, &du, &tri), 1.0);
        assert_eq!(halvings_needed(1.0), 1);
    }

    #[test]
    fn only_slivers_inverted_tells_a_sliver_from_a_regular_triangle() {
        // A regular triangle (area 1/2 at h = 1) and a sliver (area 2.5·10⁻⁵, 5·10⁻⁵ of
        // h²/2) beside it, sharing no vertex.
        let start = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [5.0, 0.0],
            [5.0 + 5e-5, 0.0],
            [5.0, 1.0],
        ];
        let tri = [[0, 1, 2], [3, 4, 5]];
        let h = [1.0; 6];
        let still = [[0.0; 2]; 6];
        // Nothing inverts: not a sliver-only sub-step.
        assert!(!only_slivers_inverted(&start, &still, &tri, &h));
        // The sliver's second vertex moves 10⁻⁴ to the left, past the first: only it inverts.
        let mut du = still;
        du[4] = [-1e-4, 0.0];
        assert!(only_slivers_inverted(&start, &du, &tri, &h));
        // The regular triangle inverts as well: a sub-step to retry.
        du[2] = [0.0, -2.0];
        assert!(!only_slivers_inverted(&start, &du, &tri, &h));
        // The regular one alone.
        du[4] = [0.0, 0.0];
        assert!(!only_slivers_inverted(&start, &du, &tri, &h));
        // The threshold scales with h²: at h = 0.1 the same small triangle is 5·10⁻³ of
        // h²/2, no sliver.
        let mut du = still;
        du[4] = [-1e-4, 0.0];
        assert!(!only_slivers_inverted(&start, &du, &tri, &[0.1; 6]));
    }
}
