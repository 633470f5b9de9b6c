//! A held particle with a prescribed motion (`StepInput::held_motion`): holding part of a body
//! at the displacements the whole program gives it must give the rest of the body the whole
//! program's answer, since the whole solution meets every optimality condition of the smaller
//! program (eq. A5 with Δu given on the held rows). Checked on an elastic and a yielding
//! body, with every stress in the program and with the held part's stresses kept out of it.

mod common;

use common::*;
use talus_pfem::conic::{Settings, SolveStatus};
use talus_pfem::step::solve_step;
use talus_pfem::{Inertia, Scaling, Simulation, StepInput, StepResult};

const DT: f64 = 0.01;

/// A 4 m × 2 m block fixed along its base, moving with a velocity field that strains it,
/// its program scaled by a reference length of 0.37 m (so that a wrong power of the length in
/// the held motion's term shows).
fn moving_block(plastic: bool) -> Simulation {
    let mut p = block_particles([0.0, 0.0], 4.0, 2.0, 0.0, 0.25);
    for k in 0..p.len() {
        let [x, y] = p.position[k];
        if y < 0.1 {
            p.fixed[k] = [true, true];
        } else {
            p.velocity[k] = [0.2 * y, -0.05 * x * y];
        }
    }
    let material = if plastic {
        mohr_coulomb(2000.0, 1e7, 0.3, 2e3, 30f64.to_radians())
    } else {
        elastic(2000.0, 1e7, 0.3)
    };
    let mut e = effects(Inertia::Dynamic, false);
    e.plasticity = plastic;
    Simulation::new(
        p,
        vec![material],
        Vec::new(),
        e,
        params(DT, Scaling::new(2000.0 * G * 2.0, 0.37).unwrap()),
    )
    .unwrap()
}

/// The step input of `sim`'s program with `held` particles moved by `motion` and only
/// `stress_nodes` (empty: all) in the program.
fn input<'a>(
    sim: &'a Simulation,
    held: &'a [bool],
    motion: &'a [[f64; 2]],
    stress_nodes: &'a [bool],
) -> StepInput<'a> {
    StepInput {
        particles: sim.particles(),
        cells: sim.cells(),
        contacts: &[],
        materials: sim.materials(),
        boundaries: sim.boundaries(),
        effects: sim.effects(),
        params: &sim.params().step,
        held,
        held_motion: motion,
        stress_nodes,
        mean_stress: None,
        start: None,
    }
}

/// One step of [`input`], which must end solved.
fn step(sim: &Simulation, held: &[bool], motion: &[[f64; 2]], stress_nodes: &[bool]) -> StepResult {
    let r = solve_step(&input(sim, held, motion, stress_nodes)).unwrap();
    assert_eq!(r.status, SolveStatus::Solved);
    r
}

/// The largest difference of two results' displacements over the particles not `held` (m)
/// and of their stresses (Pa), and the largest of the first's.
fn difference(a: &StepResult, b: &StepResult, held: &[bool]) -> ([f64; 2], [f64; 2]) {
    let mut du = [0.0f64; 2];
    for ((x, y), &h) in a.delta_u.iter().zip(&b.delta_u).zip(held) {
        if !h {
            du[0] = du[0].max((x[0] - y[0]).hypot(x[1] - y[1]));
            du[1] = du[1].max(x[0].hypot(x[1]));
        }
    }
    let mut ds = [0.0f64; 2];
    for (x, y) in a.stress.iter().zip(&b.stress) {
        for r in 0..3 {
            ds[0] = ds[0].max((x[r] - y[r]).abs());
            ds[1] = ds[1].max(x[r].abs());
        }
    }
    (du, ds)
}

/// The particles right of x = 2 m held, and those whose cell touches a particle left of it.
fn split(sim: &Simulation) -> (Vec<bool>, Vec<bool>) {
    let p = sim.particles();
    let held: Vec<bool> = p.position.iter().map(|x| x[0] > 2.0).collect();
    let cells = sim.cells();
    let nodes = (0..p.len())
        .map(|k| !held[k] || cells.weighted_gradients(k).0.iter().any(|&j| !held[j]))
        .collect();
    (held, nodes)
}

/// Holds the right half of the block at the whole program's Δu and compares. The stresses
/// of yielding cells are pinned less tightly by the solver's tolerance than elastic ones:
/// on the yielding block scaled by a length of 1 m the two programs' stresses differed by
/// 6.7, 2.8 and 0.95 Pa of 2.3·10⁴ Pa at tolerances of 10⁻⁹, 10⁻¹⁰ and 10⁻¹¹ (Δu by 3·10⁻⁸,
/// 8·10⁻⁹ and 1.5·10⁻¹⁰ m; 1.3 Pa at 10⁻¹¹ with the 0.37 m here), a difference that goes
/// with the tolerance, so that case is solved at 10⁻¹¹ and its
/// stresses held to 10⁻⁴ of their size; the elastic ones agree to about 10⁻⁸ at the default
/// tolerances and are held to 10⁻⁷.
fn check(plastic: bool, keep_stresses_out: bool) {
    let mut sim = moving_block(plastic);
    let stress_bar = if plastic {
        let mut params = sim.params().clone();
        params.step.solver = Settings::builder().tolerance(1e-11).build().unwrap();
        sim = Simulation::new(
            sim.particles().clone(),
            sim.materials().to_vec(),
            sim.boundaries().to_vec(),
            *sim.effects(),
            params,
        )
        .unwrap();
        1e-4
    } else {
        1e-7
    };
    let whole = step(&sim, &[], &[], &[]);
    let (held, nodes) = split(&sim);
    let motion: Vec<[f64; 2]> = (0..held.len())
        .map(|k| if held[k] { whole.delta_u[k] } else { [0.0; 2] })
        .collect();
    let nodes = if keep_stresses_out { nodes } else { Vec::new() };
    let part = step(&sim, &held, &motion, &nodes);
    let (du, ds) = difference(&whole, &part, &held);
    println!(
        "plastic {plastic}, stresses out {keep_stresses_out}: Δu differs by {:.3e} m of {:.3e} m, \
         σ by {:.3e} Pa of {:.3e} Pa",
        du[0], du[1], ds[0], ds[1]
    );
    assert!(du[1] > 1e-4, "the step moves the block: {} m", du[1]);
    assert!(du[0] <= 1e-7 * du[1], "Δu: {} of {}", du[0], du[1]);
    assert!(ds[0] <= stress_bar * ds[1], "σ: {} of {}", ds[0], ds[1]);
    // Held at rest instead, the free part answers otherwise: the motion is not ignored.
    let rest = step(&sim, &held, &[], &nodes);
    let (du_rest, _) = difference(&whole, &rest, &held);
    assert!(
        du_rest[0] > 1e-3 * du[1],
        "holding at rest changes Δu: {}",
        du_rest[0]
    );
}

#[test]
fn an_elastic_body_held_at_its_own_motion_answers_as_the_whole_program() {
    check(false, false);
}

#[test]
fn a_yielding_body_held_at_its_own_motion_answers_as_the_whole_program() {
    check(true, false);
}

#[test]
fn held_stresses_outside_the_program_take_the_motion_elastically() {
    check(false, true);
}

#[test]
fn a_held_motion_of_the_wrong_length_is_refused() {
    let sim = moving_block(false);
    let (held, _) = split(&sim);
    let motion = [[0.0; 2]; 3];
    let e = solve_step(&input(&sim, &held, &motion, &[]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("held_motion"), "{e}");
}
