//! Hard cases stay numerically stable: every state finite, every step converged, no
//! penetration of a rigid boundary.

mod common;

use common::*;
use talus_pfem::{ContactLaw, Inertia, Particles, Scaling, Simulation};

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

/// The slide of the block after `steps` steps of `dt` on the 60° plane against the θ = 1
/// discrete distance a Δt² n(n + 1)/2 of a rigid block (a = g (sin β − cos β tan φ)).
fn slide_error(young: f64, poisson: f64, dt: f64, steps: usize) -> f64 {
    let beta = 60f64.to_radians();
    let start = [
        0.5 * (2.0 * beta.cos() - beta.sin()),
        0.5 * (2.0 * beta.sin() + beta.cos()),
    ];
    let sim = run_block(60.0, young, poisson, dt, steps);
    let a = G * (beta.sin() - beta.cos() * 20f64.to_radians().tan());
    let n = steps as f64;
    let expected = 0.5 * a * dt * dt * n * (n + 1.0);
    let slide = slide_distance(&sim, start, 60.0);
    (slide - expected) / expected
}

/// The elastic strain scale γH/E of the 1 m block of ρ = 2000 kg/m³.
fn strain_scale(young: f64) -> f64 {
    2000.0 * G * 1.0 / young
}

/// From soft (γH/E = 2 %) to rigid, the elastic block slides as the rigid one does, within
/// its elastic strain γH/E (plus the solver's absolute accuracy, 10⁻⁶ of the slide), and the
/// closer the stiffer it is. (Measured: 0.55 %, 0.079 %, 8.3·10⁻⁶ and 4.2·10⁻⁷ at E = 10⁶,
/// 10⁷, 10⁹ and 10¹¹ Pa, against γH/E = 2 %, 0.2 %, 2·10⁻⁵ and 2·10⁻⁷.)
#[test]
fn stiffness_from_soft_to_rigid() {
    let mut last = f64::INFINITY;
    for young in [1e6, 1e7, 1e9, 1e11] {
        let e = slide_error(young, 0.2, 0.01, 20).abs();
        let bar = strain_scale(young) + 1e-6;
        assert!(
            e <= bar,
            "E = {young:e}: relative slide error {e:e} above {bar:e}"
        );
        assert!(
            e < last,
            "E = {young:e}: {e:e} not below the softer block's {last:e}"
        );
        last = e;
    }
}

/// At ν = 0.49 (a bulk modulus 25 times the shear modulus) the block slides as at ν = 0.2:
/// as the rigid block does within its elastic strain γH/E. (Measured: 9.0·10⁻⁵ at
/// E = 10⁸ Pa, against γH/E = 2·10⁻⁴.)
#[test]
fn nearly_incompressible() {
    for young in [1e6, 1e8] {
        let e = slide_error(young, 0.49, 0.01, 20).abs();
        let bar = strain_scale(young) + 1e-6;
        assert!(
            e <= bar,
            "E = {young:e}, ν = 0.49: relative slide error {e:e} above {bar:e}"
        );
    }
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
