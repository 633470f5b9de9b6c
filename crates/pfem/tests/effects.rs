//! A scene pays only for the effects it switches on (DESIGN.md §4): the assembled program has
//! no cones, variables or remeshes for effects left off.

mod common;

use common::*;
use talus_pfem::{Inertia, Remeshing, Scaling, Simulation};

fn counts_and_layout(
    sim: &Simulation,
) -> (talus_conic::ProblemCounts, talus_pfem::step::StepLayout) {
    let (problem, layout) = sim.next_program().unwrap();
    (problem.counts(), layout)
}

fn block_on_plane(
    material: talus_material::MaterialParams,
    plastic: bool,
    contact: bool,
    inertia: Inertia,
) -> Simulation {
    let mut e = effects(inertia, contact);
    e.plasticity = plastic;
    Simulation::new(
        block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
        vec![material],
        vec![plane(
            [0.0, 0.0],
            0.0,
            talus_pfem::ContactLaw::Frictional { friction_deg: 30.0 },
        )],
        e,
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap()
}

#[test]
fn an_elastic_scene_builds_no_plastic_cones() {
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::Dynamic);
    let (counts, layout) = counts_and_layout(&sim);
    assert_eq!(counts.second_order_cones, 0);
    assert!(layout.yield_cones.is_none());
    // The same block with a Mohr-Coulomb material but plasticity off: still none.
    let mc = mohr_coulomb(2000.0, 1e8, 0.3, 1e4, 30.0);
    let sim = block_on_plane(mc, false, true, Inertia::Dynamic);
    assert_eq!(counts_and_layout(&sim).0.second_order_cones, 0);
    // Plasticity on: one cone per particle with a cell.
    let sim = block_on_plane(mc, true, true, Inertia::Dynamic);
    let cells = sim.cells().areas().iter().filter(|&&a| a > 0.0).count();
    let (counts, _) = counts_and_layout(&sim);
    assert_eq!(counts.second_order_cones, cells);
    assert_eq!(counts.second_order_rows, 3 * cells);
}

#[test]
fn a_scene_without_contact_builds_no_contact_variables() {
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, false, Inertia::Dynamic);
    let (counts, layout) = counts_and_layout(&sim);
    assert!(layout.normal.is_none() && layout.shear.is_none());
    assert!(layout.contact_normal.is_none() && layout.friction.is_none());
    assert_eq!(counts.nonnegative_rows, 0);
    let n = sim.particles().len();
    let cells = sim.cells().areas().iter().filter(|&&a| a > 0.0).count();
    // σ per cell and R per degree of freedom, nothing else.
    assert_eq!(counts.variables, 3 * cells + 2 * n);
    // With contact: the plane's contacts appear.
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::Dynamic);
    let (counts, layout) = counts_and_layout(&sim);
    assert!(!layout.normal.unwrap().is_empty());
    assert!(counts.nonnegative_rows > 0);
}

#[test]
fn a_quasi_static_scene_builds_no_inertia() {
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::QuasiStatic);
    let (_, layout) = counts_and_layout(&sim);
    assert!(layout.inertia.is_none());
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::Dynamic);
    assert!(counts_and_layout(&sim).1.inertia.is_some());
}

#[test]
fn a_scene_without_remeshing_does_not_remesh() {
    let mut sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::Dynamic);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    // The one mesh built at set-up, no more.
    assert_eq!(sim.stats().remeshes, 1);
    assert!(sim.stats().remesh_time > 0.0);

    // EveryStep: set-up, then before steps 2 to 5. Every(2): set-up, then before steps 3 and
    // 5 (step numbers 2 and 4 counting from 0).
    for (remeshing, expected) in [(Remeshing::EveryStep, 5), (Remeshing::Every(2), 3)] {
        let mut e = *sim.effects();
        e.remeshing = remeshing;
        let mut other = Simulation::new(
            block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
            sim.materials().to_vec(),
            sim.boundaries().to_vec(),
            e,
            sim.params().clone(),
        )
        .unwrap();
        for _ in 0..5 {
            other.step().unwrap();
        }
        assert_eq!(other.stats().remeshes, expected, "{remeshing:?}");
    }
}

#[test]
fn gravity_off_leaves_a_block_at_rest() {
    let mut e = effects(Inertia::Dynamic, false);
    e.gravity = false;
    let mut sim = Simulation::new(
        block_particles([0.0, 0.0], 1.0, 1.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![],
        e,
        params(0.01, Scaling::new(1e4, 1.0).unwrap()),
    )
    .unwrap();
    let x0 = sim.particles().position.clone();
    for _ in 0..3 {
        sim.step().unwrap();
    }
    for (p, q) in sim.particles().position.iter().zip(&x0) {
        assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
    }
}

/// A Mohr-Coulomb soil (ρ = 2000 kg/m³, E = 100 MPa, ν = 0.3, φ = 30°) of cohesion `c` (Pa)
/// and dilation angle `psi` (degrees).
fn soil(c: f64, psi: f64) -> talus_material::MaterialParams {
    talus_material::MaterialParams::new(
        2000.0,
        talus_material::ElasticParams::new(1e8, 0.3).unwrap(),
        Some(talus_material::MohrCoulombParams::new(c, 30.0, psi).unwrap()),
    )
    .unwrap()
}

/// Non-associated flow costs tension cut-offs only when written with fixed-pressure cones:
/// the Davis method and associated materials build none; a material with ψ < φ under
/// [`talus_pfem::NonAssociated::LaggedPressure`] or `FixedPressure` one per cone, and the same
/// cones.
#[test]
fn tension_cut_offs_only_for_fixed_pressure_cones() {
    use talus_pfem::NonAssociated;
    let material = |psi: f64| soil(1e4, psi);
    let build = |psi: f64, method: NonAssociated| {
        let mut e = effects(Inertia::Dynamic, true);
        e.plasticity = true;
        let mut p = params(0.01, Scaling::for_body(1.0, 2000.0, G, 1e4));
        p.non_associated = method;
        Simulation::new(
            block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
            vec![material(psi)],
            vec![plane(
                [0.0, 0.0],
                0.0,
                talus_pfem::ContactLaw::Frictional { friction_deg: 30.0 },
            )],
            e,
            p,
        )
        .unwrap()
    };
    let davis = counts_and_layout(&build(0.0, NonAssociated::Davis));
    assert!(davis.1.tension_cutoffs.is_none());
    let cones = davis.0.second_order_cones;
    assert!(cones > 0);
    for method in [NonAssociated::LaggedPressure, NonAssociated::FixedPressure] {
        let (counts, layout) = counts_and_layout(&build(0.0, method));
        assert_eq!(counts.second_order_cones, cones, "{method:?}");
        assert_eq!(layout.tension_cutoffs.unwrap().len(), cones, "{method:?}");
        assert_eq!(
            counts.nonnegative_rows,
            davis.0.nonnegative_rows + cones,
            "{method:?}"
        );
        // An associated material keeps its cone and needs no cut-off.
        let (_, layout) = counts_and_layout(&build(30.0, method));
        assert!(layout.tension_cutoffs.is_none(), "{method:?}");
    }
}

/// The lagged-pressure cylinder of a cohesionless particle at zero mean stress has radius 0
/// and no interior; `yield_radius_floor` widens it to the floor (first cone entry 2R, in
/// scaled units 2R/S), and leaves a cone wider than the floor as it is.
#[test]
fn pressure_cones_are_no_narrower_than_the_radius_floor() {
    use talus_pfem::NonAssociated;
    let material = |c: f64| soil(c, 0.0);
    let scaling = Scaling::for_body(1.0, 2000.0, G, 0.0);
    // The first entries of the cones' right-hand sides, scaled: 2R/S.
    let radii = |c: f64, floor: f64| {
        let mut e = effects(Inertia::Dynamic, true);
        e.plasticity = true;
        let mut p = params(0.01, scaling);
        p.non_associated = NonAssociated::LaggedPressure;
        p.step.yield_radius_floor = floor;
        let mut particles = block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25);
        particles.cohesion.fill(c);
        let sim = Simulation::new(
            particles,
            vec![material(c)],
            vec![plane([0.0, 0.0], 0.0, talus_pfem::ContactLaw::Rough)],
            e,
            p,
        )
        .unwrap();
        let (problem, layout) = sim.next_program().unwrap();
        let cones = layout.yield_cones.unwrap();
        assert!(cones.len() >= 3);
        cones
            .range()
            .step_by(3)
            .map(|row| problem.b()[row])
            .collect::<Vec<f64>>()
    };
    let s = scaling.stress();
    // The particles start stress-free: σ̂m = 0, so a cohesionless cylinder has R = 0.
    assert!(radii(0.0, 0.0).iter().all(|&r| r == 0.0));
    let floor = 1e-6 * s;
    for r in radii(0.0, floor) {
        assert!((r - 2.0 * floor / s).abs() < 1e-15, "{r}");
    }
    // A cohesive cylinder, R = c cos φ at σ̂m = 0, is wider than the floor and keeps its width.
    let c = 1e3;
    for r in radii(c, floor) {
        let expected = 2.0 * c * 30f64.to_radians().cos() / s;
        assert!(
            (r - expected).abs() < 1e-12 * expected,
            "{r} against {expected}"
        );
    }
}

#[test]
fn the_elastic_block_is_one_stress_triple_per_cell() {
    // Quasi-static and elastic: the stresses and the contact forces are all the program has.
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::QuasiStatic);
    let cells = sim.cells().areas().iter().filter(|&&a| a > 0.0).count();
    let (counts, layout) = counts_and_layout(&sim);
    assert_eq!(layout.stress.unwrap().len(), 3 * cells);
    let contact = layout.normal.unwrap().len() + layout.shear.map_or(0, |q| q.len());
    assert_eq!(counts.variables, 3 * cells + contact);
}

#[test]
fn the_equilibrium_block_has_a_row_per_free_degree_of_freedom() {
    let mut sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, false, Inertia::Dynamic);
    let n = sim.particles().len();
    assert_eq!(counts_and_layout(&sim).0.zero_rows, 2 * n);
    // Fix the bottom row of particles in both directions, and one more in x alone.
    let bottom: Vec<usize> = (0..n)
        .filter(|&k| sim.particles().position[k][1].abs() < 1e-9)
        .collect();
    assert!(!bottom.is_empty());
    for &k in &bottom {
        sim.particles_mut().fixed[k] = [true, true];
    }
    let other = (0..n).find(|k| !bottom.contains(k)).unwrap();
    sim.particles_mut().fixed[other][0] = true;
    let (counts, layout) = counts_and_layout(&sim);
    assert_eq!(counts.zero_rows, 2 * n - 2 * bottom.len() - 1);
    assert_eq!(layout.equilibrium.len(), counts.zero_rows);
}

#[test]
fn the_contact_block_has_shear_forces_only_for_laws_with_friction_or_cohesion() {
    let frictionless = Simulation::new(
        block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25),
        vec![elastic(2000.0, 1e8, 0.3)],
        vec![plane([0.0, 0.0], 0.0, talus_pfem::ContactLaw::Frictionless)],
        effects(Inertia::Dynamic, true),
        params(0.01, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let (counts, layout) = counts_and_layout(&frictionless);
    let contacts = layout.normal.unwrap().len();
    assert!(contacts > 0);
    assert!(layout.shear.is_none() && layout.friction.is_none());
    assert_eq!(counts.nonnegative_rows, contacts, "p ≥ 0 alone");
    // With friction: a shear force and two friction rows per contact.
    let sim = block_on_plane(elastic(2000.0, 1e8, 0.3), false, true, Inertia::Dynamic);
    let (counts, layout) = counts_and_layout(&sim);
    let contacts = layout.normal.unwrap().len();
    assert_eq!(layout.shear.unwrap().len(), contacts);
    assert_eq!(counts.nonnegative_rows, 3 * contacts);
}
