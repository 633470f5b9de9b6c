//! Scenes shared by the pfem tests.

#![allow(dead_code)]

use talus_conic::Settings;
use talus_geometry::{Polygon, fill_polygon};
use talus_material::{ElasticParams, MaterialParams, MohrCoulombParams};
use talus_pfem::{
    ContactLaw, Effects, Inertia, Particles, Remeshing, RigidBoundary, Scaling, Simulation,
    SimulationParams, StepParams,
};

pub const G: f64 = 10.0;

/// A rectangle `w × h` filled at spacing `spacing`, its bottom-left corner at `origin`, its
/// base along the unit vector at angle `beta` (radians).
pub fn block_particles(origin: [f64; 2], w: f64, h: f64, beta: f64, spacing: f64) -> Particles {
    let (c, s) = (beta.cos(), beta.sin());
    let corner = |a: f64, b: f64| [origin[0] + a * c - b * s, origin[1] + a * s + b * c];
    let polygon = Polygon::new(vec![
        corner(0.0, 0.0),
        corner(w, 0.0),
        corner(w, h),
        corner(0.0, h),
    ])
    .expect("a valid block");
    let cloud = fill_polygon(&polygon, spacing).expect("a filled block");
    let n = cloud.points.len();
    Particles::new(cloud.points, cloud.spacing, vec![0; n], vec![0.0; n]).unwrap()
}

pub fn elastic(density: f64, young: f64, poisson: f64) -> MaterialParams {
    MaterialParams::new(density, ElasticParams::new(young, poisson).unwrap(), None).unwrap()
}

pub fn mohr_coulomb(density: f64, young: f64, poisson: f64, c: f64, phi: f64) -> MaterialParams {
    MaterialParams::new(
        density,
        ElasticParams::new(young, poisson).unwrap(),
        Some(MohrCoulombParams::new(c, phi, phi).unwrap()),
    )
    .unwrap()
}

pub fn effects(inertia: Inertia, contact: bool) -> Effects {
    Effects {
        gravity: true,
        inertia,
        plasticity: false,
        contact,
        remeshing: Remeshing::Never,
    }
}

pub fn params(dt: f64, scaling: Scaling) -> SimulationParams {
    SimulationParams::new(StepParams {
        dt,
        theta1: 1.0,
        theta2: 1.0,
        gravity: [0.0, -G],
        scaling,
        solver: Settings::default(),
        // A scene's default, 10⁻⁶ ρ g H: 10⁻⁶ of the reference stress, which the tests
        // take as ρ g H.
        yield_radius_floor: 1e-6 * scaling.stress(),
    })
}

/// How far [`plane`] reaches either side of its origin, along it (m).
pub const PLANE_HALF_LENGTH: f64 = 20.0;

/// A plane through `origin` at angle `beta` (radians), the body above it, reaching
/// [`PLANE_HALF_LENGTH`] either side.
pub fn plane(origin: [f64; 2], beta: f64, law: ContactLaw) -> RigidBoundary {
    let (c, s) = (beta.cos(), beta.sin());
    RigidBoundary::new(
        "plane",
        vec![
            [
                origin[0] - PLANE_HALF_LENGTH * c,
                origin[1] - PLANE_HALF_LENGTH * s,
            ],
            [
                origin[0] + PLANE_HALF_LENGTH * c,
                origin[1] + PLANE_HALF_LENGTH * s,
            ],
        ],
        law,
    )
    .unwrap()
}

/// The 2 m × 1 m block of the paper's section 4 (γ = 20 kN/m³ with g = 10, so ρ = 2000) on a
/// plane at `beta_deg` with interface friction 20° and cohesion `c` (Pa).
pub fn sliding_block(beta_deg: f64, c: f64, spacing: f64, dt: f64, young: f64) -> Simulation {
    sliding_block_solved_by(beta_deg, c, spacing, dt, young, Settings::default())
}

/// [`sliding_block`] with the cone solver's `solver` settings.
pub fn sliding_block_solved_by(
    beta_deg: f64,
    c: f64,
    spacing: f64,
    dt: f64,
    young: f64,
    solver: Settings,
) -> Simulation {
    let beta = beta_deg.to_radians();
    let particles = block_particles([0.0, 0.0], 2.0, 1.0, beta, spacing);
    let law = ContactLaw::CohesiveFrictional {
        friction_deg: 20.0,
        cohesion: c,
    };
    Simulation::new(
        particles,
        vec![elastic(2000.0, young, 0.2)],
        vec![plane([0.0, 0.0], beta, law)],
        effects(Inertia::Dynamic, true),
        {
            let mut p = params(dt, Scaling::for_body(1.0, 2000.0, G, c));
            p.step.solver = solver;
            p
        },
    )
    .unwrap()
}

/// The analytical slide distance S = ½ (g sin β − g cos β tan φ − cA/m) t² (≥ 0).
pub fn analytical_slide(beta_deg: f64, c: f64, t: f64) -> f64 {
    let (b, phi) = (beta_deg.to_radians(), 20f64.to_radians());
    let a = G * b.sin() - G * b.cos() * phi.tan() - c * 2.0 / 4000.0;
    (0.5 * a * t * t).max(0.0)
}

/// The centre of mass's displacement down the slope (the plane rises along
/// (cos β, sin β), so down is the opposite direction).
pub fn slide_distance(sim: &Simulation, start: [f64; 2], beta_deg: f64) -> f64 {
    let b = beta_deg.to_radians();
    let c = sim.particles().centre_of_mass();
    -((c[0] - start[0]) * b.cos() + (c[1] - start[1]) * b.sin())
}

/// The deepest penetration of any particle below the plane of [`plane`] through the origin
/// at `beta_deg`: only where the plane is, within [`PLANE_HALF_LENGTH`] of the origin along
/// it. A particle thrown beyond the plane's end falls past it; it is not in it.
pub fn penetration(sim: &Simulation, beta_deg: f64) -> f64 {
    let b = beta_deg.to_radians();
    sim.particles()
        .position
        .iter()
        .filter(|p| (p[0] * b.cos() + p[1] * b.sin()).abs() <= PLANE_HALF_LENGTH)
        .map(|p| -(-p[0] * b.sin() + p[1] * b.cos()))
        .fold(0.0, f64::max)
}

/// A vertical cut of height `height` (m) standing on a rough base, three heights deep against
/// a smooth back wall, filled at `spacing`, of a Mohr-Coulomb material (ρ = 2000 kg/m³,
/// E = 1 GPa, ν = 0.3, associated) with cohesion `c` and friction `phi` (degrees), set up
/// for quasi-static plastic steps.
pub fn vertical_cut(height: f64, c: f64, spacing: f64, phi: f64) -> Simulation {
    use talus_geometry::Polygon;
    let w = 3.0 * height;
    let polygon = Polygon::new(vec![[0.0, 0.0], [w, 0.0], [w, height], [0.0, height]]).unwrap();
    let cloud = fill_polygon(&polygon, spacing).unwrap();
    let n = cloud.points.len();
    let particles = Particles::new(
        cloud.points.clone(),
        cloud.spacing.clone(),
        vec![0; n],
        vec![c; n],
    )
    .unwrap();
    let mut e = effects(Inertia::QuasiStatic, true);
    e.plasticity = true;
    let base = RigidBoundary::new(
        "base",
        vec![[-5.0 * height, 0.0], [8.0 * height, 0.0]],
        ContactLaw::Rough,
    )
    .unwrap();
    let back = RigidBoundary::new(
        "back",
        vec![[w, -height], [w, 6.0 * height]],
        ContactLaw::Frictionless,
    )
    .unwrap();
    Simulation::with_known_boundary(
        particles,
        vec![mohr_coulomb(2000.0, 1e9, 0.3, c, phi)],
        vec![base, back],
        e,
        params(1.0, Scaling::for_body(height, 2000.0, G, c)),
        &cloud.boundary_edges,
    )
    .unwrap()
}

/// Prints a bar of the bench report, `bar: NAME: MEASURED (WHY): held|MISSED`, the form that
/// `cargo xtask bench-suite` reads from the long tests' output: a bar a test cannot hold yet
/// is reported with its measured value and its cause, and fails the suite by name, rather
/// than asserted by an ignored failing test. MEASURED and WHY must not contain ": ".
pub fn report_bar(name: &str, held: bool, measured: &str, why: &str) {
    assert!(
        !measured.contains(": ") && !why.contains(": "),
        "a bar's measured value and cause must not contain \": \""
    );
    let verdict = if held { "held" } else { "MISSED" };
    eprintln!("bar: {name}: {measured} ({why}): {verdict}");
}

/// The vertical Tresca cut's stability number γH/c, bracketed by finite-element limit
/// analysis between 3.7752 (static) and 3.7776 (kinematic).
pub const EXACT: (f64, f64) = (3.7752, 3.7776);

/// The planar wedge's upper bound (a 45° plane through the toe).
pub const WEDGE: f64 = 4.0;

/// The best rigid log-spiral mechanism through the toe (docs/limit-analysis.md).
pub const LOG_SPIRAL: f64 = 3.8313;

/// Whether one quasi-static step of the 10 m Tresca cut (`vertical_cut`) with γH/c = `number` finds a statically
/// admissible state.
pub fn stands(number: f64, spacing: f64) -> bool {
    let sim = vertical_cut(10.0, 2000.0 * G * 10.0 / number, spacing, 0.0);
    let r = sim.solve_next().unwrap();
    assert!(
        r.status.is_solved() || r.status.is_infeasible(),
        "γH/c = {number}: {:?}",
        r.status
    );
    r.status.is_solved()
}

/// The mesh's stability number by bisection on γH/c from the bracket [3.6, 4.2] (both ends
/// checked) to within `resolution`: the lowest number found to collapse.
pub fn stability_number(spacing: f64, resolution: f64) -> f64 {
    let (mut lo, mut hi) = (3.6, 4.2);
    assert!(stands(lo, spacing), "h = {spacing}: γH/c = {lo} must stand");
    assert!(!stands(hi, spacing), "h = {spacing}: γH/c = {hi} must fall");
    while hi - lo > resolution {
        let mid = 0.5 * (lo + hi);
        if stands(mid, spacing) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}
