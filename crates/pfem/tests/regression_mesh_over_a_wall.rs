//! Regression: the mesh bridged a retaining wall's top, and the particles at its corners sank
//! into the wall.
//!
//! The alpha shape knows only the particles. Debris piled in front of a wall 2 m thick and the
//! cliff behind it lie close enough over the wall's top to be meshed together: the triangles
//! over the top cover the wall. The particles at their corners are inside the mesh, where no
//! contact is looked for, and the cliff against a rough wall 25 m high had a particle 0.1 m
//! to 0.95 m inside the wall for seconds, then a step that could not be solved. Remeshing now
//! drops the triangles that reach into a rigid boundary.

mod common;

use common::*;
use talus_pfem::geometry::alpha_shape;
use talus_pfem::{ContactLaw, Inertia, Particles, RigidBoundary, Scaling, Simulation};

/// The wall from x = −2 to 0, 4 m high, and the ground.
fn boundaries() -> Vec<RigidBoundary> {
    vec![
        RigidBoundary::new("ground", vec![[-20.0, 0.0], [20.0, 0.0]], ContactLaw::Rough).unwrap(),
        RigidBoundary::new(
            "wall",
            vec![[-2.0, 0.0], [-2.0, 4.0], [0.0, 4.0], [0.0, 0.0]],
            ContactLaw::Rough,
        )
        .unwrap(),
    ]
}

/// A cliff 6 m high behind the wall, debris 4.5 m high in front of it, and a cap of debris
/// resting on the wall's top, spacing 1 m.
fn particles() -> Particles {
    let mut points = block_particles([0.0, 0.0], 4.0, 6.0, 0.0, 1.0).position;
    points.extend(block_particles([-6.0, 0.0], 4.0, 4.0, 0.0, 1.0).position);
    points.extend(block_particles([-2.0, 4.0], 2.0, 1.0, 0.0, 1.0).position);
    points.sort_by(|a, b| a.partial_cmp(b).unwrap());
    points.dedup();
    let n = points.len();
    Particles::new(points, vec![1.0; n], vec![0; n], vec![0.0; n]).unwrap()
}

/// Whether a triangle's centroid lies inside the wall.
fn in_wall(t: &[usize; 3], p: &[[f64; 2]]) -> bool {
    let c = [0, 1].map(|d| t.iter().map(|&k| p[k][d]).sum::<f64>() / 3.0);
    c[0] > -2.0 && c[0] < 0.0 && c[1] > 0.0 && c[1] < 4.0
}

#[test]
fn the_mesh_does_not_cover_the_wall() {
    let p = particles();
    // The alpha shape alone covers part of the wall: the case is the one that failed.
    let bare = alpha_shape(&p.position, &p.spacing, 1.3).unwrap();
    let covering = bare
        .triangles()
        .iter()
        .filter(|t| in_wall(t, &p.position))
        .count();
    assert!(covering > 0, "the alpha shape no longer bridges the wall");
    let mut sim = Simulation::new(
        p,
        vec![elastic(2000.0, 1e8, 0.3)],
        boundaries(),
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(6.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    for step in 0..30 {
        let pos = &sim.particles().position;
        let t = sim.triangles().iter().filter(|t| in_wall(t, pos)).count();
        assert_eq!(t, 0, "step {step}: {t} triangles over the wall");
        sim.step().unwrap();
        sim.remesh().unwrap();
        let deepest = sim
            .particles()
            .position
            .iter()
            .map(|&x| -sim.boundaries()[1].signed_distance(x).0)
            .fold(0.0, f64::max);
        assert!(
            deepest < 0.01,
            "step {step}: a particle {deepest} m inside the wall"
        );
    }
}

#[test]
fn a_block_on_the_ground_or_on_a_slope_loses_no_triangle() {
    use talus_pfem::boundary::clear_of_boundaries;
    // A block on flat ground, a block on a slope running down into flat ground (a concave
    // corner under the block's toe), and a block against a back wall as high as it:
    // nothing reaches into a boundary. (A wall lower than the block, its top end on the
    // block's face, loses the triangles over that end once the face leans over it: the
    // rule is strict there, docs/retaining-walls.md.)
    let cases: Vec<(Particles, Vec<RigidBoundary>)> = vec![
        (
            block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
            vec![
                RigidBoundary::new("g", vec![[-5.0, 0.0], [5.0, 0.0]], ContactLaw::Rough).unwrap(),
            ],
        ),
        (
            block_particles([-1.0, 1.0], 1.0, 1.0, -std::f64::consts::FRAC_PI_4, 0.25),
            vec![
                RigidBoundary::new(
                    "slope",
                    vec![[-5.0, 5.0], [0.0, 0.0], [5.0, 0.0]],
                    ContactLaw::Frictional { friction_deg: 30.0 },
                )
                .unwrap(),
            ],
        ),
        (
            block_particles([0.0, 0.0], 2.0, 2.0, 0.0, 0.25),
            vec![
                RigidBoundary::new("g", vec![[-5.0, 0.0], [5.0, 0.0]], ContactLaw::Rough).unwrap(),
                RigidBoundary::new(
                    "back",
                    vec![[2.0, -1.0], [2.0, 3.0]],
                    ContactLaw::Frictionless,
                )
                .unwrap(),
            ],
        ),
    ];
    for (i, (p, boundaries)) in cases.into_iter().enumerate() {
        let mut positions = p.position.clone();
        // Moved a little, as a step moves them.
        for x in &mut positions {
            x[0] += 1e-4 * x[1];
        }
        let mesh = alpha_shape(&positions, &p.spacing, 1.3).unwrap();
        let all = mesh.triangles().to_vec();
        let kept = clear_of_boundaries(&positions, &p.spacing, all.clone(), &boundaries);
        assert_eq!(kept, all, "case {i}");
    }
}
