//! Regression: a particle in the corner of two rough boundaries could be squeezed.
//!
//! Two rough contacts (μ = 10) at a right angle admit a self-equilibrating pair of forces:
//! the floor's friction balancing the wall's normal force and the wall's friction the
//! floor's, of any size, since 10 × 10 ≥ 1. The pair does no work, so the step's program
//! does not fix it, and where both gaps are negative (the particle sunk slightly into the
//! corner) it lowers the objective without bound: the step was refused as unbounded. The
//! corner's friction is now lowered so that no such pair exists
//! ([`talus_pfem::boundary::cap_corner_friction`]).

mod common;

use common::*;
use talus_pfem::boundary::{CORNER_FRICTION_MARGIN, detect_contacts};
use talus_pfem::{ContactLaw, Inertia, RigidBoundary, Scaling, Simulation};

const NU: f64 = 0.3;

/// A 2 m block on a rough floor against a rough wall at x = 0, its corner particle sunk
/// `sink` into both.
fn cornered(sink: f64) -> Simulation {
    let mut particles = block_particles([0.0, 0.0], 2.0, 2.0, 0.0, 0.25);
    let corner = particles
        .position
        .iter()
        .position(|p| p[0].abs() < 1e-12 && p[1].abs() < 1e-12)
        .expect("a particle at the corner");
    particles.position[corner] = [-sink, -sink];
    let boundaries = vec![
        RigidBoundary::new("floor", vec![[-10.0, 0.0], [10.0, 0.0]], ContactLaw::Rough).unwrap(),
        RigidBoundary::new("wall", vec![[0.0, 5.0], [0.0, -1.0]], ContactLaw::Rough).unwrap(),
    ];
    let mut params = params(0.01, Scaling::for_body(2.0, 2000.0, G, 0.0));
    // Pushed out of the corner, the rough floor's neighbours slip; the fixed point that
    // removes the dilatancy of their associated friction (μ = 10) needs more than its
    // default 10 solves for that.
    params.friction_iterations = 100;
    Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, NU)],
        boundaries,
        effects(Inertia::Dynamic, true),
        params,
    )
    .unwrap()
}

#[test]
fn the_rough_corner_contacts_cannot_squeeze_their_particle() {
    let sim = cornered(2e-3);
    let contacts = sim.contacts(0.01);
    let mut checked = 0;
    for k in 0..sim.particles().len() {
        let own: Vec<_> = contacts.iter().filter(|c| c.particle == k).collect();
        for (i, a) in own.iter().enumerate() {
            for b in &own[i + 1..] {
                let theta = (a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1]).acos();
                let sum = a.friction.atan() + b.friction.atan();
                assert!(
                    sum <= std::f64::consts::PI - theta - CORNER_FRICTION_MARGIN + 1e-12,
                    "particle {k}: φ1 + φ2 = {sum}, θ = {theta}"
                );
                checked += 1;
            }
        }
        // A particle with one contact keeps the rough law's coefficient.
        if own.len() == 1 {
            assert_eq!(own[0].friction, 10.0);
        }
    }
    assert!(checked >= 1, "the corner particle has two contacts");
    // The detection itself leaves the laws' coefficients: the cap is the step's.
    let n = sim.particles().len();
    let detected = detect_contacts(
        &sim.particles().position,
        &sim.particles().spacing,
        &vec![0.0; n],
        sim.cells(),
        sim.boundaries(),
    );
    assert!(detected.iter().all(|c| c.friction == 10.0));
}

#[test]
fn a_contact_the_step_drops_lowers_no_other_s_friction() {
    // The corner particle fixed horizontally: its wall contact (normal along x) takes no
    // force and is dropped, and its floor contact keeps the rough law's μ = 10.
    let mut sim = cornered(0.0);
    let corner = sim
        .particles()
        .position
        .iter()
        .position(|p| p[0].abs() < 1e-12 && p[1].abs() < 1e-12)
        .unwrap();
    sim.particles_mut().fixed[corner] = [true, false];
    let own: Vec<_> = sim
        .contacts(0.01)
        .into_iter()
        .filter(|c| c.particle == corner)
        .collect();
    assert_eq!(own.len(), 1, "{own:?}");
    assert_eq!(own[0].normal, [-0.0, 1.0]);
    assert_eq!(own[0].friction, 10.0);
}

#[test]
fn a_particle_sunk_into_a_rough_corner_is_pushed_out_by_a_bounded_step() {
    // 2 mm into both: the step was refused as dual infeasible (unbounded).
    let mut sim = cornered(2e-3);
    for _ in 0..5 {
        sim.step().expect("the step is bounded");
    }
}

#[test]
fn a_block_standing_in_a_rough_corner_barely_pushes_on_the_wall() {
    // The block stands free on its right: only its Poisson expansion under its own weight
    // pushes on the wall, less than the at-rest thrust K0 ρ g H²/2 of a block restrained
    // on both sides. The squeeze added a horizontal 28-38 kN/m in each of these steps, above
    // that thrust (17.1 kN/m).
    let mut sim = cornered(0.0);
    let k0 = NU / (1.0 - NU);
    let thrust = k0 * 2000.0 * G * 2.0 * 2.0 / 2.0;
    for step in 0..5 {
        let report = sim.step().expect("the step solves");
        let push = report.boundary_forces[1][0];
        assert!(
            push.abs() < thrust,
            "step {step}: the wall's horizontal force {push} N/m, K0 thrust {thrust} N/m"
        );
    }
}
