//! Regressions found by reviewing the step: each test fails on the code before its fix.

mod common;

use common::*;
use talus_pfem::{ContactLaw, Inertia, PfemError, RigidBoundary, Scaling, Simulation, StepFailure};

/// A rough wall with an unbounded shear force held a block that only touched it: a block
/// leaving a rough vertical wall (no floor, moving away at 1 m/s) was stopped from falling,
/// since an unbounded q forces tᵀΔu = 0 at every touching contact. Rough is now |q| ≤ 10 p:
/// the block leaves in free fall.
#[test]
fn a_rough_wall_does_not_hold_a_block_that_leaves_it() {
    let wall =
        RigidBoundary::new("wall", vec![[0.0, 10.0], [0.0, -10.0]], ContactLaw::Rough).unwrap();
    // The block's left side on the wall (x = 0); the wall's body side is its left walking
    // down, i.e. x > 0.
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 1.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e9, 0.2)],
        vec![wall],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    for v in &mut sim.particles_mut().velocity {
        *v = [1.0, 0.0];
    }
    let y0 = sim.particles().position.clone();
    sim.step().unwrap();
    // θ = 1: Δy = −g Δt² for every particle, Δx = 1 m/s × Δt.
    for (p, q) in sim.particles().position.iter().zip(&y0) {
        assert!(
            (p[1] - q[1] + G * 1e-4).abs() < 1e-7,
            "Δy = {}",
            p[1] - q[1]
        );
        assert!((p[0] - q[0] - 0.01).abs() < 1e-7, "Δx = {}", p[0] - q[0]);
    }
    // Zero to the solver's tolerance, relative to the block's weight.
    let f = sim.boundary_forces()[0];
    assert!(
        f[0].hypot(f[1]) < 1e-6 * 2000.0 * G,
        "the wall pushed {f:?}"
    );
}

/// With θ1 < 1 a quasi-static step subtracted (1 − θ1)/θ1 Bᵀσ_n without dividing m g by θ1:
/// a column carried θ1 of its weight. Quasi-static steps are plain equilibrium now.
#[test]
fn theta1_does_not_change_a_quasi_static_column() {
    let mut p = params(1.0, Scaling::for_body(4.0, 2000.0, G, 0.0));
    p.step.theta1 = 0.5;
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 4.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![plane([0.0, 0.0], 0.0, ContactLaw::Rough)],
        effects(Inertia::QuasiStatic, true),
        p,
    )
    .unwrap();
    let weight = 2000.0 * G * 4.0;
    for step in 0..3 {
        sim.step().unwrap();
        let fy = sim.boundary_forces()[0][1];
        assert!(
            (fy - weight).abs() < 1e-6 * weight,
            "step {step}: {fy} vs {weight}"
        );
    }
}

/// In dynamic steps with θ1 < 1 the rows are eq. 3 divided by θ1: the reported contact
/// forces were the physical ones over θ1, and the interface cohesion acted as θ1 c. A block
/// at rest must report its weight, and a 45° block with c = 12 kPa (9 kPa make it stick)
/// must stick.
#[test]
fn theta1_scales_neither_contact_forces_nor_cohesion() {
    for theta1 in [0.5, 0.75] {
        let mut p = params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0));
        p.step.theta1 = theta1;
        let mut sim = Simulation::new(
            block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
            vec![elastic(2000.0, 1e9, 0.2)],
            vec![plane(
                [0.0, 0.0],
                0.0,
                ContactLaw::Frictional { friction_deg: 20.0 },
            )],
            effects(Inertia::Dynamic, true),
            p,
        )
        .unwrap();
        // θ1 < 1 damps the block's elastic vibration less: average the force over steps.
        let mut mean = 0.0;
        for step in 0..40 {
            sim.step().unwrap();
            if step >= 20 {
                mean += sim.boundary_forces()[0][1] / 20.0;
            }
        }
        let weight = 4000.0 * G;
        assert!(
            (mean - weight).abs() < 1e-2 * weight,
            "θ1 = {theta1}: {mean} vs {weight}"
        );

        let mut sim = sliding_block(45.0, 12e3, 0.25, 0.01, 1e9);
        let mut p = sim.params().clone();
        p.step.theta1 = theta1;
        sim = Simulation::new(
            sim.particles().clone(),
            sim.materials().to_vec(),
            sim.boundaries().to_vec(),
            *sim.effects(),
            p,
        )
        .unwrap();
        let start = sim.particles().centre_of_mass();
        for _ in 0..100 {
            sim.step().unwrap();
        }
        let s = slide_distance(&sim, start, 45.0);
        assert!(
            s.abs() < 1e-3,
            "θ1 = {theta1}: the sticking block slid {s} m"
        );
    }
}

/// `retried_steps` counted friction iterations as retries; it counts halved steps only.
#[test]
fn friction_iterations_are_not_retries() {
    let mut sim = sliding_block(45.0, 0.0, 0.25, 0.05, 1e9);
    for _ in 0..20 {
        sim.step().unwrap();
    }
    assert!(
        sim.stats().solves > sim.stats().steps,
        "the fixed point iterated"
    );
    assert_eq!(sim.stats().retried_steps, 0);
}

/// The update was not transactional: a step that turned a triangle inside out moved the
/// particles and then failed building the cells, leaving new positions with stale cells. It
/// is now a failed step, and the state stays as it was.
#[test]
fn an_inverting_step_fails_and_leaves_the_state_unchanged() {
    // A column far too soft for its weight (γH/E = 8): one quasi-static step crushes it.
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 4.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e4, 0.3)],
        vec![plane([0.0, 0.0], 0.0, ContactLaw::Rough)],
        effects(Inertia::QuasiStatic, true),
        params(1.0, Scaling::for_body(4.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let before = sim.particles().clone();
    match sim.step() {
        Err(PfemError::StepFailed {
            reason: StepFailure::InvertedTriangle { .. },
            ..
        }) => {}
        other => panic!("expected an inverted triangle, got {other:?}"),
    }
    assert_eq!(sim.particles(), &before);
    assert_eq!(sim.time(), 0.0);
    assert!((sim.area() - 4.0).abs() < 1e-9);
}

/// A contact whose normal lies along a fixed direction made the program unbounded (its
/// force p entered no equilibrium row, and a gap of −1e-9 from round-off made the cost
/// g0 p unbounded below): such contacts are dropped.
#[test]
fn a_contact_along_a_fixed_direction_is_dropped() {
    let mut particles = block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25);
    for k in 0..particles.len() {
        if particles.position[k][1] == 0.0 {
            particles.fixed[k][1] = true;
        }
    }
    // The plane 1e-9 m above the base: the fixed particles "penetrate" it by round-off.
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e9, 0.2)],
        vec![plane(
            [0.0, 1e-9],
            0.0,
            ContactLaw::Frictional { friction_deg: 20.0 },
        )],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    assert_eq!(sim.stats().retried_steps, 0);
}

/// Beyond the open end of a boundary the signed distance took the end segment's line: a
/// point above and behind a wall's top got a negative gap and was pushed through the top.
#[test]
fn past_the_end_of_a_wall_is_open_air() {
    let wall =
        RigidBoundary::new("wall", vec![[1.1, -1.0], [1.1, 10.0]], ContactLaw::Rough).unwrap();
    let (gap, normal) = wall.signed_distance([1.3, 10.1]);
    assert!(gap > 0.0, "gap {gap}");
    let expected = [0.2 / 0.05f64.sqrt(), 0.1 / 0.05f64.sqrt()];
    assert!((normal[0] - expected[0]).abs() < 1e-12 && (normal[1] - expected[1]).abs() < 1e-12);
    // Along the wall nothing changes: the body side is its left (x < 1.1).
    let (gap, normal) = wall.signed_distance([1.0, 5.0]);
    assert!((gap - 0.1).abs() < 1e-12 && normal == [-1.0, 0.0]);
    let (gap, _) = wall.signed_distance([1.2, 5.0]);
    assert!((gap + 0.1).abs() < 1e-12);
}

/// In a quasi-static step one part of the mesh that nothing supports (here a small block
/// 1 m above the floor, beside a column standing on it) made the whole program infeasible.
/// Unsupported parts are held now; the rest is solved as if they were absent.
#[test]
fn an_unsupported_part_is_held_in_a_quasi_static_step() {
    use talus_geometry::{Polygon, fill_polygons};
    let column = Polygon::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]]).unwrap();
    let floating = Polygon::new(vec![[3.0, 1.0], [3.5, 1.0], [3.5, 1.5], [3.0, 1.5]]).unwrap();
    let cloud = fill_polygons(&[column, floating], &[0.25, 0.25]).unwrap();
    let n = cloud.points.len();
    let particles = talus_pfem::Particles::new(
        cloud.points.clone(),
        cloud.spacing.clone(),
        vec![0; n],
        vec![0.0; n],
    )
    .unwrap();
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![plane([0.0, 0.0], 0.0, ContactLaw::Rough)],
        effects(Inertia::QuasiStatic, true),
        params(1.0, Scaling::for_body(2.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let held = sim.unsupported(&sim.contacts(1.0)).unwrap();
    let floating: Vec<usize> = (0..n).filter(|&k| cloud.body[k] == 1).collect();
    assert!(floating.iter().all(|&k| held[k]));
    assert!((0..n).filter(|&k| cloud.body[k] == 0).all(|k| !held[k]));
    let before = sim.particles().position.clone();
    sim.step().unwrap();
    for &k in &floating {
        assert_eq!(sim.particles().position[k], before[k]);
    }
    // The column carries its weight on the floor.
    let weight = 2000.0 * G * 2.0;
    let fy = sim.boundary_forces()[0][1];
    assert!((fy - weight).abs() < 1e-6 * weight, "{fy} vs {weight}");
}

/// At a concave corner only the nearest segment was enforced: a particle falling at 5 m/s
/// beside a wall went 5 cm through the floor, and the push-out bounced it up 1 m. Every
/// segment facing another way gets its own contact now.
#[test]
fn a_particle_falling_into_a_corner_stops_on_the_floor() {
    let corner = RigidBoundary::new(
        "corner",
        // Floor from the left to the corner, then up the wall: the body is above the floor
        // and left of the wall.
        vec![[-5.0, 0.0], [0.0, 0.0], [0.0, 5.0]],
        ContactLaw::Frictional { friction_deg: 30.0 },
    )
    .unwrap();
    // A block resting on the floor away from the corner, and a lone particle by the wall.
    let mut points = block_particles([-4.0, 0.0], 1.0, 1.0, 0.0, 0.25).position;
    points.push([-0.001, 0.2]);
    let n = points.len();
    let particles =
        talus_pfem::Particles::new(points, vec![0.25; n], vec![0; n], vec![0.0; n]).unwrap();
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![corner],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let lone = n - 1;
    sim.particles_mut().velocity[lone] = [0.0, -5.0];
    let mut highest: f64 = 0.0;
    for step in 0..30 {
        sim.step().unwrap();
        let p = sim.particles().position[lone];
        assert!(p[1] > -1e-3, "step {step}: through the floor at {p:?}");
        assert!(p[0] < 1e-3, "step {step}: through the wall at {p:?}");
        if step > 5 {
            highest = highest.max(p[1]);
        }
    }
    assert!(highest < 0.2, "bounced up to {highest} m");
}

/// A step that turned a triangle inside out at every sub-step size was halved four times
/// (four failed attempts), accepted at Δt/16 by meshing the particles anew, and then went on
/// in the ladder Δt/16, Δt/8, Δt/4, Δt/2 that the halving had left: five sub-steps, though
/// the new mesh no longer had the triangle. On the fine cliff of section 6 such steps were
/// 60 of 1,600 and a sixth of the run's iterations. The retry now goes to the size at which
/// the triangle would still be the right way round at once, and the rest of Δt after the
/// remesh is tried whole.
#[test]
fn a_step_remeshed_at_the_smallest_sub_step_does_the_rest_whole() {
    // A soft block (its stiffness is far below m/Δt²) whose centre particle is thrown
    // sideways at 1 km/s: it crosses its triangles within a few hundredths of the step.
    let mut fx = effects(Inertia::Dynamic, false);
    fx.remeshing = talus_pfem::Remeshing::EveryStep;
    let dt = 0.01;
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 1.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e4, 0.3)],
        Vec::new(),
        fx,
        params(dt, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let off_centre = |k: usize| {
        let x = sim.particles().position[k];
        (x[0] - 0.5).hypot(x[1] - 0.5)
    };
    let centre = (0..sim.particles().len())
        .min_by(|&a, &b| off_centre(a).total_cmp(&off_centre(b)))
        .unwrap();
    assert!(off_centre(centre) < 0.2, "no particle near the centre");
    sim.particles_mut().velocity[centre] = [1000.0, 0.0];
    let report = sim.step().unwrap();
    assert!(report.remeshes >= 1, "the step did not remesh: {report:?}");
    assert_eq!(report.min_dt, dt / 16.0, "{report:?}");
    assert!(
        report.substeps < 5,
        "{} sub-steps: the halvings' ladder was kept after the remesh",
        report.substeps
    );
    assert!((sim.time() - dt).abs() < 1e-15, "t = {}", sim.time());
}

/// Two particles 10⁻⁴ h apart make sliver triangles (10⁻⁴ of a regular one) that any
/// relative motion of the pair turns inside out. Halving Δt cannot cure that, and the remesh
/// keeps the pair together, so every sub-step turned a sliver over again: on the fine cliff
/// of section 6 a step with such a pair took 6-11 sub-steps. A sub-step whose inverted
/// triangles were all slivers is now accepted at once, with a remesh.
#[test]
fn a_pair_of_particles_that_meet_does_not_halve_the_step() {
    let mut fx = effects(Inertia::Dynamic, false);
    fx.remeshing = talus_pfem::Remeshing::EveryStep;
    let dt = 0.01;
    let h = 0.25;
    let mut particles = block_particles([0.0, 0.0], 1.0, 1.0, 0.0, h);
    let off_centre = |x: [f64; 2]| (x[0] - 0.5).hypot(x[1] - 0.5);
    let centre = (0..particles.len())
        .min_by(|&a, &b| {
            off_centre(particles.position[a]).total_cmp(&off_centre(particles.position[b]))
        })
        .unwrap();
    assert!(
        off_centre(particles.position[centre]) < 0.2,
        "no particle near the centre"
    );
    // A second particle 10⁻⁴ h to the right of the centre one.
    let mut position = particles.position.clone();
    let x = position[centre];
    position.push([x[0] + 1e-4 * h, x[1]]);
    let n = position.len();
    particles = talus_pfem::Particles::new(position, vec![h; n], vec![0; n], vec![0.0; n]).unwrap();
    let mut sim = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e4, 0.3)],
        Vec::new(),
        fx,
        params(dt, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    // The pair moves apart vertically by about 1 mm in the step, 40 times their distance.
    sim.particles_mut().velocity[centre] = [0.0, 0.05];
    sim.particles_mut().velocity[n - 1] = [0.0, -0.05];
    let energy = |sim: &Simulation| {
        let p = sim.particles();
        p.kinetic_energy()
            + (0..p.len())
                .map(|k| p.mass[k] * G * p.position[k][1])
                .sum::<f64>()
    };
    let before = energy(&sim);
    let report = sim.step().unwrap();
    assert!(report.remeshes >= 1, "the step did not remesh: {report:?}");
    assert_eq!(report.substeps, 1, "{report:?}");
    assert_eq!(report.min_dt, dt, "{report:?}");
    assert!((sim.time() - dt).abs() < 1e-15, "t = {}", sim.time());
    // Kinetic plus potential energy does not grow (the strain energy it feeds is ≥ 0).
    let after = energy(&sim);
    assert!(
        after <= before + 1e-9 * before.abs(),
        "energy {before} -> {after}"
    );
}

/// Outside a convex corner (the top of a retaining wall) the normal was the first segment's:
/// a particle just above the corner, a little in front of the wall, was held off the line of
/// the front face, so that debris passing over the wall was stopped in the air.
#[test]
fn outside_a_wall_s_top_corner_the_normal_points_from_the_corner() {
    // A wall open to the left: up its front face at x = -2, over its top at y = 3, down its
    // back face at x = 0.
    let wall = RigidBoundary::new(
        "wall",
        vec![[-2.0, 0.0], [-2.0, 3.0], [0.0, 3.0], [0.0, 0.0]],
        ContactLaw::Rough,
    )
    .unwrap();
    // Above and in front of the front-top corner, 0.3 m up and 0.4 m out: 0.5 m from it.
    let (gap, normal) = wall.signed_distance([-2.4, 3.3]);
    assert!((gap - 0.5).abs() < 1e-12, "gap {gap}");
    assert!(
        (normal[0] + 0.8).abs() < 1e-12 && (normal[1] - 0.6).abs() < 1e-12,
        "normal {normal:?}"
    );
    // Beside the faces and over the top nothing changes.
    assert_eq!(wall.signed_distance([-2.5, 1.0]), (0.5, [-1.0, 0.0]));
    let (gap, normal) = wall.signed_distance([-1.0, 3.2]);
    assert!(
        (gap - 0.2).abs() < 1e-12 && normal == [-0.0, 1.0],
        "{gap} {normal:?}"
    );
    // Inside the wall, near the corner, the nearest face's line still gives the depth.
    let (gap, normal) = wall.signed_distance([-1.9, 2.5]);
    assert!(
        (gap + 0.1).abs() < 1e-12 && normal == [-1.0, 0.0],
        "{gap} {normal:?}"
    );
}
