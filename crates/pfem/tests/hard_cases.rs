//! Hard cases stay numerically stable: every state finite, every step converged, no
//! penetration of a rigid boundary.

mod common;

use common::*;
use talus_pfem::{ContactLaw, Inertia, Particles, RigidBoundary, Scaling, Simulation};

fn assert_sane(sim: &Simulation, beta_deg: f64) {
    let p = sim.particles();
    for k in 0..p.len() {
        assert!(
            p.position[k].iter().all(|x| x.is_finite()),
            "position of {k}"
        );
        assert!(
            p.velocity[k].iter().all(|x| x.is_finite()),
            "velocity of {k}"
        );
        assert!(p.stress[k].iter().all(|x| x.is_finite()), "stress of {k}");
    }
    let pen = penetration(sim, beta_deg);
    assert!(pen <= 1e-3, "penetration {pen}");
}

fn run_block(beta_deg: f64, young: f64, poisson: f64, dt: f64, steps: usize) -> Simulation {
    let beta = beta_deg.to_radians();
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 2.0, 1.0, beta, 0.25),
        vec![elastic(2000.0, young, poisson)],
        vec![plane(
            [0.0, 0.0],
            beta,
            ContactLaw::Frictional { friction_deg: 20.0 },
        )],
        effects(Inertia::Dynamic, true),
        params(dt, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
        assert_sane(&sim, beta_deg);
    }
    sim
}

/// The 2 m × 1 m block released on the 60° plane (φ = 20°), after `steps` steps of 0.01 s.
struct Slide {
    /// The centre of mass's slide beyond the rigid block's θ = 1 discrete distance
    /// a Δt² n(n + 1)/2 (a = g (sin β − cos β tan φ)), over that distance.
    excess: f64,
    /// The centre of mass's drop towards the plane, over the laterally free elastic column's
    /// δ = γ cos β H² (1 − ν²) / (3E) (plane strain, σxx = 0, σyy = −γ cos β (H − y)).
    drop: f64,
    /// The slide minus the rigid distance minus tan φ times the drop, over the rigid distance
    /// (zero by the momentum balance, see [`slide_of_the_block`]).
    momentum_residual: f64,
    /// The largest drop over δ at any step.
    max_drop: f64,
}

/// Runs the block and compares its slide with the rigid block's. The rigid block's normal
/// force is m g cos β at every step; the elastic block's differs by m times its centre of
/// mass's normal acceleration, and the friction (μ times the normal force, every base contact
/// sliding) by μ times that. Summed over the particles, the θ = 1 momentum balance (paper
/// eq. 2) then gives, exactly and at every step, slide − rigid slide = μ · drop: the elastic
/// block slides further by tan φ times its settlement.
fn slide_of_the_block(young: f64, poisson: f64, steps: usize) -> Slide {
    let (dt, beta) = (0.01, 60f64.to_radians());
    let mu = 20f64.to_radians().tan();
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 2.0, 1.0, beta, 0.25),
        vec![elastic(2000.0, young, poisson)],
        vec![plane(
            [0.0, 0.0],
            beta,
            ContactLaw::Frictional { friction_deg: 20.0 },
        )],
        effects(Inertia::Dynamic, true),
        {
            // The friction fixed point to 10⁻⁶ h (μ|slip − ŝ| ≤ 0.25 µm) rather than the
            // default 10⁻³ h: at that, the first step's estimate (zero slip) is accepted
            // with the block lifted by nearly μ a Δt² = 0.25 mm, which then bounces on the
            // plane: 67 times the settlement at E = 10⁹ Pa.
            let mut p = params(dt, Scaling::for_body(1.0, 2000.0, G, 0.0));
            p.slip_tolerance = 1e-6;
            p.friction_iterations = 30;
            // The cone program to gaps of 10⁻¹⁰ and residuals of 10⁻⁹ rather than the
            // default 10⁻⁹ and 10⁻⁸: the stiffest block settles by 3·10⁻⁸ m while it slides
            // 1.2 m, so a bar at 1% of its settlement asks each step's solution for
            // 2.5·10⁻¹⁰ of its size (docs/benchmarks.md, "The hard cases under
            // perturbations").
            p.step.solver = talus_conic::Settings::builder()
                .tol_gap_abs(1e-10)
                .tol_gap_rel(1e-10)
                .tol_feas(1e-9)
                .build()
                .unwrap();
            p
        },
    )
    .unwrap();
    let start = sim.particles().centre_of_mass();
    let a = G * (beta.sin() - beta.cos() * mu);
    let delta = 2000.0 * G * beta.cos() * (1.0 - poisson * poisson) / (3.0 * young);
    let mut max_drop = 0.0f64;
    let (mut slide, mut drop, mut rigid) = (0.0, 0.0, 0.0);
    for n in 1..=steps {
        sim.step().unwrap();
        assert_sane(&sim, 60.0);
        let c = sim.particles().centre_of_mass();
        let (dx, dy) = (c[0] - start[0], c[1] - start[1]);
        slide = -(dx * beta.cos() + dy * beta.sin());
        drop = dx * beta.sin() - dy * beta.cos();
        let n = n as f64;
        rigid = 0.5 * a * dt * dt * n * (n + 1.0);
        max_drop = max_drop.max(drop / delta);
    }
    // The rigid distance is that of whole steps: none may have been retried in sub-steps.
    assert_eq!(sim.stats().retried_steps, 0, "E = {young:e}, ν = {poisson}");
    assert_eq!(sim.stats().steps, steps as u64);
    Slide {
        excess: (slide - rigid) / rigid,
        drop: drop / delta,
        momentum_residual: (slide - rigid - mu * drop) / rigid,
        max_drop,
    }
}

/// The 1 m wide, 2 m tall column between smooth walls on a smooth base, one quasi-static
/// elastic step under gravity: the top's mean shortening over the oedometric closed form
/// γH²/(2E'), E' = E (1 − ν) / ((1 + ν)(1 − 2ν)) the constrained modulus. (u = u_y(y), the
/// walls keep u_x = 0; linear elements with the lumped weight are nodally exact in 1-D.)
fn column_shortening(young: f64, poisson: f64) -> f64 {
    let (w, h) = (1.0, 2.0);
    let smooth = |name: &str, a: [f64; 2], b: [f64; 2]| {
        RigidBoundary::new(name, vec![a, b], ContactLaw::Frictionless).unwrap()
    };
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], w, h, 0.0, 0.25),
        vec![elastic(2000.0, young, poisson)],
        vec![
            smooth("base", [-5.0, 0.0], [5.0, 0.0]),
            smooth("left", [0.0, 10.0], [0.0, -1.0]),
            smooth("right", [w, -1.0], [w, 10.0]),
        ],
        effects(Inertia::QuasiStatic, true),
        params(1.0, Scaling::for_body(h, 2000.0, G, 0.0)),
    )
    .unwrap();
    let top: Vec<usize> = (0..sim.particles().len())
        .filter(|&k| (sim.particles().position[k][1] - h).abs() < 1e-9)
        .collect();
    assert!(top.len() >= 3, "the column's top row");
    sim.step().unwrap();
    assert_sane(&sim, 0.0);
    let shortening = top
        .iter()
        .map(|&k| h - sim.particles().position[k][1])
        .sum::<f64>()
        / top.len() as f64;
    let constrained = young * (1.0 - poisson) / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    shortening / (2000.0 * G * h * h / (2.0 * constrained))
}

/// The momentum balance's bar: the solver's absolute accuracy, 10⁻⁶ of the slide.
const MOMENTUM_BAR: f64 = 1e-6;

/// The oedometric column's bar: the 1-D solution is nodally exact, so this is the fill's
/// irregular rows and the solver's tolerance.
const COLUMN_BAR: f64 = 5e-3;

/// From soft to rigid. The column's shortening follows γH²/(2E') from E = 10⁶ to 10¹⁰ Pa.
/// The sliding block slides further than the rigid block by exactly tan φ times its
/// settlement (the momentum balance above), and once its elastic waves have died out (E ≥
/// 10⁷ Pa: ω Δt ≥ 1, backward Euler damps them within the 60 steps) the settlement is E⁻¹
/// times one constant, between the laterally constrained and the laterally free column's
/// (the rigid base holds its foot against the Poisson expansion): so the excess slide falls
/// as 1/E to the rigid block's. The softest block (E = 10⁶ Pa, ω Δt ≈ 0.36) still rings,
/// within the suddenly loaded column's 2δ.
#[test]
fn stiffness_from_soft_to_rigid() {
    let nu: f64 = 0.2;
    for young in [1e6, 1e8, 1e10] {
        let r = column_shortening(young, nu);
        println!("column, E = {young:e}, ν = {nu}: shortening / (γH²/2E') = {r:.5}");
        assert!((r - 1.0).abs() <= COLUMN_BAR, "E = {young:e}: {r}");
    }
    // The laterally constrained column's settlement over the free one's: E*/E'.
    let constrained = (1.0 + nu) * (1.0 - 2.0 * nu) / ((1.0 - nu) * (1.0 - nu * nu));
    let mut settled = Vec::new();
    for young in [1e6, 1e7, 1e9, 1e11] {
        let s = slide_of_the_block(young, nu, 60);
        println!(
            "block, E = {young:e}: excess slide {:.3e}, drop / δ {:.4} (max {:.4}), momentum residual {:.1e}",
            s.excess, s.drop, s.max_drop, s.momentum_residual
        );
        assert!(
            s.momentum_residual.abs() <= MOMENTUM_BAR,
            "E = {young:e}: slide − rigid slide − μ·drop = {:e} of the slide",
            s.momentum_residual
        );
        assert!(
            s.max_drop > 0.0 && s.max_drop <= 2.0,
            "E = {young:e}: the drop reached {} δ",
            s.max_drop
        );
        if young >= 1e7 {
            assert!(
                s.drop >= constrained && s.drop <= 1.0,
                "E = {young:e}: settled drop {} δ outside [{constrained:.4}, 1]",
                s.drop
            );
            settled.push(s.drop);
        }
    }
    // Linear elasticity: E times the settlement is one constant (to 1%: the stiffest block's
    // 3·10⁻⁸ m settlement is near the solver's absolute accuracy).
    for d in &settled {
        assert!(
            (d - settled[0]).abs() <= 0.01 * settled[0],
            "E·drop not constant: {settled:?}"
        );
    }
}

/// At ν = 0.49 (a bulk modulus 25 times the shear modulus): the column's shortening is the
/// constrained modulus's (E' = 17.1 E: the volumetric stiffness, which a locking or
/// ill-conditioned program gets wrong). The settled block slides further than the rigid
/// block by exactly tan φ times its settlement, as at ν = 0.2, and its settlement is E⁻¹
/// times one constant between the laterally constrained and the laterally free column's.
/// (The block at E = 10⁶ Pa is left out: it widens by ν(1 + ν) γH cos β/E ≈ 0.7% as it
/// settles, at first as fast as it slides, so in the first step the upslope end of its base
/// sticks (those particles move 10⁻⁹-10⁻⁷ m, the downslope end 10⁻³ m), where the friction is
/// below μ times the normal force; the balance then misses by 10⁻⁴ of the slide.)
#[test]
fn nearly_incompressible() {
    let nu: f64 = 0.49;
    for young in [1e6, 1e8] {
        let r = column_shortening(young, nu);
        println!("column, E = {young:e}, ν = {nu}: shortening / (γH²/2E') = {r:.5}");
        assert!((r - 1.0).abs() <= COLUMN_BAR, "E = {young:e}: {r}");
    }
    let constrained = (1.0 + nu) * (1.0 - 2.0 * nu) / ((1.0 - nu) * (1.0 - nu * nu));
    let mut settled = Vec::new();
    for young in [1e7, 1e8] {
        let s = slide_of_the_block(young, nu, 60);
        println!(
            "block, E = {young:e}, ν = {nu}: excess slide {:.3e}, drop / δ {:.4} (max {:.4}), momentum residual {:.1e}",
            s.excess, s.drop, s.max_drop, s.momentum_residual
        );
        assert!(
            s.momentum_residual.abs() <= MOMENTUM_BAR,
            "E = {young:e}: slide − rigid slide − μ·drop = {:e} of the slide",
            s.momentum_residual
        );
        assert!(
            s.drop >= constrained && s.drop <= 1.0,
            "E = {young:e}: settled drop {} δ outside [{constrained:.4}, 1]",
            s.drop
        );
        assert!(s.max_drop <= 2.0, "E = {young:e}: {} δ", s.max_drop);
        settled.push(s.drop);
    }
    assert!(
        (settled[1] - settled[0]).abs() <= 0.01 * settled[0],
        "E·drop not constant: {settled:?}"
    );
}

#[test]
fn time_steps_from_tiny_to_huge() {
    let beta = 60f64.to_radians();
    let start = [
        0.5 * (2.0 * beta.cos() - beta.sin()),
        0.5 * (2.0 * beta.sin() + beta.cos()),
    ];
    let a = G * (beta.sin() - beta.cos() * 20f64.to_radians().tan());
    for (dt, steps) in [(1e-4, 10), (1e-3, 10), (0.1, 5), (0.5, 3)] {
        let sim = run_block(60.0, 1e9, 0.2, dt, steps);
        // The block slides down the plane, by the θ = 1 discrete distance a Δt² n(n + 1)/2.
        // Over the first millisecond the stress-free block is suddenly loaded: elastic waves
        // make the normal force, and so the friction, oscillate, and 10 steps of 0.1 ms
        // resolve that transient (they slide 19% further); the other steps compare within 10%.
        let n = steps as f64;
        let expected = 0.5 * a * dt * dt * n * (n + 1.0);
        let slide = slide_distance(&sim, start, 60.0);
        let tolerance = if dt < 1e-3 { 0.5 } else { 0.1 };
        assert!(
            (slide - expected).abs() <= tolerance * expected,
            "Δt = {dt}: slid {slide}, expected {expected}"
        );
    }
}

#[test]
fn a_nearly_vertical_plane() {
    let sim = run_block(89.0, 1e9, 0.2, 0.01, 30);
    // Close to free fall along the plane: g (sin 89° − cos 89° tan 20°) ≈ 9.93 m/s².
    let v = sim.particles().velocity[0];
    let speed = v[0].hypot(v[1]);
    let expected =
        G * (89f64.to_radians().sin() - 89f64.to_radians().cos() * 20f64.to_radians().tan()) * 0.3;
    assert!(
        (speed - expected).abs() < 0.02 * expected,
        "{speed} vs {expected}"
    );
}

/// A lone particle, 0.5 m above the plane and far from the block, belongs to no triangle: it
/// falls ballistically, lands and stays on the plane.
#[test]
fn a_detached_particle_falls_alone() {
    let block = block_particles([0.0, 0.0], 1.0, 1.0, 0.0, 0.25);
    let mut points = block.position.clone();
    points.push([4.0, 0.5]);
    let n = points.len();
    let particles = Particles::new(points, vec![0.25; n], vec![0; n], vec![0.0; n]).unwrap();
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![plane(
            [0.0, 0.0],
            0.0,
            ContactLaw::Frictional { friction_deg: 30.0 },
        )],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let lone = n - 1;
    assert_eq!(sim.cells().areas()[lone], 0.0, "the particle is free");
    // Free fall from 0.5 m takes √(2·0.5/10) ≈ 0.32 s.
    for step in 0..60 {
        sim.step().unwrap();
        assert_sane(&sim, 0.0);
        let y = sim.particles().position[lone][1];
        if step < 25 {
            let t = 0.01 * (step + 1) as f64;
            // θ = 1: y_n = 0.5 − ½ g Δt² n(n+1).
            let n = (step + 1) as f64;
            let exact = 0.5 - 0.5 * G * 0.01 * 0.01 * n * (n + 1.0);
            assert!((y - exact).abs() < 1e-6, "t = {t}: {y} vs {exact}");
        }
    }
    let p = sim.particles();
    assert!(p.position[lone][1].abs() < 1e-3, "lands on the plane");
    assert!(p.velocity[lone][1].abs() < 1e-3, "and stays");
}

/// A quasi-static block too weak to carry its own weight has no statically admissible stress
/// field: the step fails at once with the solver's infeasibility, without futile retries, and
/// the state stays as it was.
#[test]
fn a_collapsing_quasi_static_body_is_reported_not_retried() {
    let mut e = effects(Inertia::QuasiStatic, true);
    e.plasticity = true;
    // A 4 m tall, 1 m wide column of purely frictionless-cohesive material (φ = 0) with a
    // cohesion far below what its weight needs (γH/2 = 40 kPa): it must collapse.
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 4.0, 0.0, 0.25),
        vec![mohr_coulomb(2000.0, 1e8, 0.3, 100.0, 0.0)],
        vec![plane([0.0, 0.0], 0.0, ContactLaw::Rough)],
        e,
        params(1.0, Scaling::for_body(4.0, 2000.0, G, 100.0)),
    )
    .unwrap();
    // The particles' cohesion is the material's.
    for c in &mut sim.particles_mut().cohesion {
        *c = 100.0;
    }
    let before = sim.particles().position.clone();
    let err = sim.step().unwrap_err();
    match err {
        talus_pfem::PfemError::StepFailed {
            halvings, reason, ..
        } => {
            assert_eq!(halvings, 0);
            assert!(
                matches!(
                    reason,
                    talus_pfem::StepFailure::Solver(s) if s.is_infeasible()
                ),
                "{reason}"
            );
        }
        other => panic!("expected a failed step, got {other}"),
    }
    assert_eq!(sim.stats().solves, 1);
    assert_eq!(sim.particles().position, before);
    assert_eq!(sim.time(), 0.0);
}
