//! Regression: a block standing against a retaining wall's back face could not be solved.
//!
//! Contact detection gave a particle near a corner of a polyline one contact for every
//! segment facing another way whose span it lay over, meant for a concave corner (a floor
//! meeting a wall). At the convex corner of a wall's top, the particles on the wall's back
//! face below the top lie over the top's span too, and got a second contact with the top:
//! its gap the depth below the top (negative, up to one spacing), its normal upwards. The
//! first step of a cliff against a rough wall 25 m high was refused as unbounded.

mod common;

use common::*;
use talus_pfem::boundary::detect_contacts;
use talus_pfem::{ContactLaw, Inertia, RigidBoundary, Scaling, Simulation};

/// A wall 2 m thick from x = −2 to 0 and 2.1 m high, up its front, over its top, down its
/// back; the ground on its own boundary.
fn wall() -> Vec<RigidBoundary> {
    vec![
        RigidBoundary::new("ground", vec![[-10.0, 0.0], [10.0, 0.0]], ContactLaw::Rough).unwrap(),
        RigidBoundary::new(
            "wall",
            vec![[-2.0, 0.0], [-2.0, 2.1], [0.0, 2.1], [0.0, 0.0]],
            ContactLaw::Rough,
        )
        .unwrap(),
    ]
}

#[test]
fn a_block_against_a_wall_below_its_top_touches_only_its_back_face() {
    // A 2 m block on the ground against the wall's back face, its top 0.1 m below the
    // wall's: within a spacing (0.25 m) of it.
    let particles = block_particles([0.0, 0.0], 2.0, 2.0, 0.0, 0.25);
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        wall(),
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(2.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let n = sim.particles().len();
    let contacts = detect_contacts(
        &sim.particles().position,
        &sim.particles().spacing,
        &vec![0.0; n],
        sim.cells(),
        sim.boundaries(),
    );
    for c in contacts.iter().filter(|c| c.boundary == 1) {
        let p = sim.particles().position[c.particle];
        assert_eq!(
            c.normal,
            [1.0, 0.0],
            "particle at {p:?}: normal {:?}",
            c.normal
        );
        assert!(c.gap.abs() < 1e-12, "particle at {p:?}: gap {}", c.gap);
    }
    // And it stands: the wall and the ground hold it.
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let moved = sim
        .particles()
        .displacement
        .iter()
        .map(|d| d[0].hypot(d[1]))
        .fold(0.0, f64::max);
    assert!(moved < 1e-3, "moved {moved} m");
}

#[test]
fn a_floor_meeting_a_wall_still_gives_a_particle_in_the_corner_both_contacts() {
    // The concave corner keeps its second contact.
    let corner = RigidBoundary::new(
        "corner",
        vec![[-5.0, 0.0], [0.0, 0.0], [0.0, 5.0]],
        ContactLaw::Frictionless,
    )
    .unwrap();
    let mut points = block_particles([-4.0, 0.0], 1.0, 1.0, 0.0, 0.25).position;
    points.push([-0.05, 0.05]);
    let n = points.len();
    let particles =
        talus_pfem::Particles::new(points, vec![0.25; n], vec![0; n], vec![0.0; n]).unwrap();
    let sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![corner],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let contacts = detect_contacts(
        &sim.particles().position,
        &sim.particles().spacing,
        &vec![0.0; n],
        sim.cells(),
        sim.boundaries(),
    );
    let lone: Vec<_> = contacts.iter().filter(|c| c.particle == n - 1).collect();
    assert_eq!(lone.len(), 2, "{lone:?}");
}

#[test]
fn a_particle_sunk_into_a_wall_top_touches_only_the_top() {
    // A particle 1 cm into the top of a wall 2 m thick lies behind the front face and the
    // back face too, within a spacing of both (1.38 m, the paper's coarse mesh): two
    // contacts pushing it out both ways, with negative gaps, made the step unbounded.
    let points = vec![[-1.0, 2.09], [-1.5, 3.0], [-0.5, 3.0]];
    let particles =
        talus_pfem::Particles::new(points, vec![1.38; 3], vec![0; 3], vec![0.0; 3]).unwrap();
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        wall(),
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let contacts = detect_contacts(
        &sim.particles().position,
        &sim.particles().spacing,
        &[0.0; 3],
        sim.cells(),
        sim.boundaries(),
    );
    let sunk: Vec<_> = contacts.iter().filter(|c| c.particle == 0).collect();
    assert_eq!(sunk.len(), 1, "{sunk:?}");
    assert_eq!(sunk[0].normal, [-0.0, 1.0]);
    assert!((sunk[0].gap + 0.01).abs() < 1e-12, "gap {}", sunk[0].gap);
    for _ in 0..10 {
        sim.step().unwrap();
    }
    assert!(sim.particles().position[0][1] > 2.1 - 1e-3);
}
