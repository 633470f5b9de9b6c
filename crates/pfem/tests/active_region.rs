//! The active region of dynamic steps (crate::region) against the whole program, on the hard
//! cases of its acceptance: a block landing on a slab that has stood still for a second, a
//! block creeping down a plane with a driving force below the balance tolerance, the energy
//! of both, and a standing cut whose face is weakened as a weathering front would weaken it;
//! and, for the hold at the predicted motion, a run carried over through its state, a block
//! drifting steadily, and the wakes by yield (a sheared block) and by contact (a block
//! drifting into a wall). Each case runs the same scene with and without the region, and
//! compares.

mod common;

use common::*;
use talus_geometry::{Polygon, fill_polygon};
use talus_pfem::{
    ContactLaw, Hold, Inertia, Particles, RegionParams, RegionStats, Remeshing, RigidBoundary,
    Scaling, Simulation,
};

const DT: f64 = 0.01;

/// The region's default parameters, holding the particles outside it by `hold`.
fn region_params(hold: Hold) -> RegionParams {
    RegionParams {
        hold,
        ..RegionParams::default()
    }
}

/// The same simulation with the region on (default parameters but `hold`).
fn with_region(sim: &Simulation, hold: Hold) -> Simulation {
    with_region_params(sim, region_params(hold))
}

/// The same simulation with the region on, with `region`'s parameters.
fn with_region_params(sim: &Simulation, region: RegionParams) -> Simulation {
    let mut params = sim.params().clone();
    params.region = Some(region);
    Simulation::new(
        sim.particles().clone(),
        sim.materials().to_vec(),
        sim.boundaries().to_vec(),
        *sim.effects(),
        params,
    )
    .unwrap()
}

/// The mechanical energy (J/m): kinetic, gravitational and elastic over the current cells.
fn energy(sim: &Simulation) -> f64 {
    let p = sim.particles();
    let areas = sim.cells().areas();
    let mut e = p.kinetic_energy();
    for k in 0..p.len() {
        e += p.mass[k] * G * p.position[k][1];
        let c = sim.materials()[p.material[k]].elastic().compliance();
        let s = p.stress[k];
        let w: f64 = (0..3)
            .map(|i| (0..3).map(|j| s[i] * c[i][j] * s[j]).sum::<f64>())
            .sum();
        e += 0.5 * w * areas[k];
    }
    e
}

/// The largest rise of the energy over one step of `history`.
fn largest_rise(history: &[f64]) -> f64 {
    history.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
}

/// The largest difference of two displacement fields over `which`, and the largest
/// displacement of the first (m).
fn displacement_difference(a: &Simulation, b: &Simulation, which: &[usize]) -> (f64, f64) {
    let (ua, ub) = (&a.particles().displacement, &b.particles().displacement);
    let mut diff = 0.0f64;
    let mut size = 0.0f64;
    for &k in which {
        diff = diff.max((ua[k][0] - ub[k][0]).hypot(ua[k][1] - ub[k][1]));
        size = size.max(ua[k][0].hypot(ua[k][1]));
    }
    (diff, size)
}

/// A slab 6 m × 1 m on a rough base (E = 10 MPa, elastic) and a 0.5 m block 5 m above it,
/// remeshed every step: the block falls for a second and lands on the slab, which has stood
/// still all that time.
fn slab_and_block() -> (Simulation, usize) {
    let slab = block_particles([0.0, 0.0], 6.0, 1.0, 0.0, 0.25);
    let block = block_particles([2.75, 6.0], 0.5, 0.5, 0.0, 0.25);
    let n_slab = slab.len();
    let points: Vec<[f64; 2]> = slab
        .position
        .iter()
        .chain(&block.position)
        .copied()
        .collect();
    let n = points.len();
    let particles = Particles::new(points, vec![0.25; n], vec![0; n], vec![0.0; n]).unwrap();
    let mut e = effects(Inertia::Dynamic, true);
    e.remeshing = Remeshing::EveryStep;
    let base =
        RigidBoundary::new("base", vec![[-5.0, 0.0], [11.0, 0.0]], ContactLaw::Rough).unwrap();
    // The friction fixed point stops within 10⁻³ h by default, 2.5·10⁻⁴ m here, and two
    // runs from states 10⁻⁶ m apart may stop at iterates that far apart: more than the 1%
    // bar of the slab's millimetres. Both runs converge it much further.
    let mut p = params(DT, Scaling::for_body(1.0, 2000.0, G, 0.0));
    p.slip_tolerance = 1e-7;
    p.friction_iterations = 60;
    let mut sim =
        Simulation::new(particles, vec![elastic(2000.0, 1e7, 0.3)], vec![base], e, p).unwrap();
    sim.geostatic_start().unwrap();
    (sim, n_slab)
}

/// The slab's mean vertical displacement under the block (its top within 0.5 m of the
/// block's axis), m.
fn settlement(sim: &Simulation, slab: &[usize], top: &[[f64; 2]]) -> f64 {
    let under: Vec<usize> = slab
        .iter()
        .copied()
        .filter(|&k| (top[k][0] - 3.0).abs() < 0.5 && top[k][1] > 0.9)
        .collect();
    let u = &sim.particles().displacement;
    under.iter().map(|&k| u[k][1]).sum::<f64>() / under.len() as f64
}

/// The slab's response to the block landing matches the whole program's: its settlement
/// under the block within 1% at every step after the landing, or within 5% more than that
/// of a whole run from positions 10⁻⁶ m apart, which itself must stay within 2%: the
/// landing decides co-circular diagonals (see below), so that the whole program is
/// determined only to that run's difference (docs/benchmarks.md, "The hard cases under
/// perturbations"). The region holds the still
/// slab while the block falls and wakes it where the block lands, and neither run creates
/// energy. The largest difference of a single particle's displacement is reported, with that
/// of a second whole-program run from positions moved by 10⁻⁶ m: the landing amplifies such
/// differences (the Delaunay mesh of a lattice has co-circular quadrilaterals whose diagonal
/// a micrometre decides), and the region's held slab differs from the whole program's, which
/// settles by 7.6·10⁻⁷ m in that second, by that much before the landing.
#[test]
fn a_block_landing_on_a_still_slab_wakes_it_where_it_lands() {
    landing(Hold::Rest);
}

/// [`a_block_landing_on_a_still_slab_wakes_it_where_it_lands`] with the held particles at
/// their predicted motion.
#[test]
fn a_block_landing_on_a_slab_held_at_its_predicted_motion_wakes_it_where_it_lands() {
    landing(Hold::Predicted);
}

fn landing(hold: Hold) {
    let (mut whole, n_slab) = slab_and_block();
    let mut region = with_region(&whole, hold);
    region.geostatic_start().unwrap();
    let mut perturbed = {
        let (sim, _) = slab_and_block();
        let mut particles = sim.particles().clone();
        for (k, x) in particles.position.iter_mut().enumerate().take(n_slab) {
            x[0] += 1e-6 * ((k as f64) * 0.618_034).fract();
        }
        let mut s = Simulation::new(
            particles,
            sim.materials().to_vec(),
            sim.boundaries().to_vec(),
            *sim.effects(),
            sim.params().clone(),
        )
        .unwrap();
        s.geostatic_start().unwrap();
        s
    };
    let slab: Vec<usize> = (0..n_slab).collect();
    let top = whole.particles().position.clone();
    let (mut e_whole, mut e_region) = (vec![energy(&whole)], vec![energy(&region)]);
    let (mut worst, mut worst_particle, mut worst_perturbed) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_settlement_perturbed = 0.0f64;
    let mut woken_under_block = false;
    let mut held_far = false;
    for step in 0..160 {
        whole.step().unwrap();
        perturbed.step().unwrap();
        let report = region.step().unwrap();
        e_whole.push(energy(&whole));
        e_region.push(energy(&region));
        let (sw, sr) = (
            settlement(&whole, &slab, &top),
            settlement(&region, &slab, &top),
        );
        if sw.abs() > 1e-4 {
            worst = worst.max((sr - sw).abs() / sw.abs());
            let sp = settlement(&perturbed, &slab, &top);
            worst_settlement_perturbed = worst_settlement_perturbed.max((sp - sw).abs() / sw.abs());
        }
        let (diff, size) = displacement_difference(&whole, &region, &slab);
        let (diff_p, _) = displacement_difference(&whole, &perturbed, &slab);
        if size > 1e-4 {
            worst_particle = worst_particle.max(diff / size);
            worst_perturbed = worst_perturbed.max(diff_p / size);
        }
        let r = report
            .region
            .expect("a dynamic step with a region reports it");
        // While the block is in the air the slab is held: the region is the block's.
        if step > 30 && step < 90 && !r.whole {
            held_far |= r.dofs < 40;
        }
        // The slab's top under the block moves in the region run once the block is there.
        let p = region.particles();
        woken_under_block |= slab.iter().any(|&k| {
            (p.position[k][0] - 3.0).abs() < 0.5
                && p.position[k][1] > 0.9
                && p.displacement[k][1] < -1e-5
        });
    }
    let stats = *region.region_stats();
    eprintln!(
        "landing ({hold:?}): settlement under the block differs by at most {worst:.3e} of the whole \
         program's (a whole run from positions 10⁻⁶ m apart: {worst_settlement_perturbed:.3e}); \
         a particle's displacement by {worst_particle:.3e} of the largest (a \
         whole run from positions 10⁻⁶ m apart: {worst_perturbed:.3e}); {stats:?}; mean \
         active fraction {:?}",
        stats.mean_active_fraction()
    );
    assert!(
        held_far,
        "the still slab was never held while the block fell"
    );
    assert!(
        woken_under_block,
        "the slab did not move where the block landed"
    );
    assert!(
        worst_settlement_perturbed <= 0.02,
        "a whole run from positions 10⁻⁶ m apart settles {worst_settlement_perturbed} away \
         from the whole run"
    );
    assert!(
        worst <= 0.01f64.max(1.05 * worst_settlement_perturbed),
        "the settlement under the block differs from the whole program's by {worst} of it, a \
         whole run from positions 10⁻⁶ m apart by {worst_settlement_perturbed}"
    );
    let scale = e_whole[0].abs();
    for (label, e) in [("whole", &e_whole), ("region", &e_region)] {
        let rise = largest_rise(e);
        assert!(
            rise <= 1e-4 * scale,
            "{label}: the energy rose by {rise} J/m in a step (of {scale} J/m)"
        );
    }
}

/// A block on a plane whose slope exceeds its friction angle so little that the driving
/// force is 0.5% of its weight, below the region's balance tolerance (1%): it creeps, and
/// the region never freezes it. Its slide matches the whole program's within 1% at every
/// step from 1 mm on, and it never stops.
#[test]
fn a_block_creeping_below_the_balance_tolerance_is_never_frozen() {
    creeping(Hold::Rest);
}

/// [`a_block_creeping_below_the_balance_tolerance_is_never_frozen`] with the held particles
/// at their predicted motion.
#[test]
fn a_block_creeping_held_at_its_predicted_motion_is_never_frozen() {
    creeping(Hold::Predicted);
}

/// The plane's angle β (radians) at which the creeping block's drive is 0.5% of its weight:
/// sin β − cos β tan 20° = 0.005.
fn creep_angle() -> f64 {
    let t = 20f64.to_radians().tan();
    let (mut lo, mut hi) = (15f64.to_radians(), 30f64.to_radians());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid.sin() - mid.cos() * t < 0.005 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A creeping slide followed on both runs: the largest relative difference of the region's
/// slide from the whole program's (from 1 mm on), and the region's last slide.
#[derive(Default)]
struct Creep {
    worst: f64,
    last: f64,
}

impl Creep {
    /// Takes a step's slides, the whole program's `sw` and the region's `sr` (m), and
    /// asserts that the region's has grown.
    fn record(&mut self, sw: f64, sr: f64, what: &str) {
        if sw > 1e-3 {
            self.worst = self.worst.max((sr - sw).abs() / sw);
        }
        assert!(
            sr > self.last,
            "{what}: the block stopped at {sr} m (whole program: {sw} m)"
        );
        self.last = sr;
    }
}

fn creeping(hold: Hold) {
    let beta_deg = creep_angle().to_degrees();
    let mut whole = sliding_block(beta_deg, 0.0, 0.25, DT, 1e8);
    let mut region = with_region(&whole, hold);
    let start = whole.particles().centre_of_mass();
    let mut creep = Creep::default();
    for _ in 0..120 {
        whole.step().unwrap();
        region.step().unwrap();
        creep.record(
            slide_distance(&whole, start, beta_deg),
            slide_distance(&region, start, beta_deg),
            &format!("{hold:?}"),
        );
    }
    let (worst, last) = (creep.worst, creep.last);
    eprintln!(
        "creep ({hold:?}): slide {last:.4e} m, worst relative difference {worst:.3e}; {:?}",
        region.region_stats()
    );
    assert!(
        worst <= 0.01,
        "the slide differs by {worst} of the whole program's"
    );
}

/// Only part of a scene creeps: the block of [`creeping`] on its plane, driven at 0.5% of its
/// weight, beside a 4 m × 1 m block that stands on a rough flat base 10 m below and to the
/// side of it. On either hold the creeping block is never frozen and slides as on the whole
/// program (within 1% from 1 mm on), and the standing block, once settled, is held: every
/// step of the last 40 that is not a scheduled whole step solves only the creeping block's
/// degrees of freedom (a third of the scene's), without falling back to the whole program.
/// The settled block keeps velocities of 2-4·10⁻⁵ m/s that do not decay; the predicted hold
/// holds it at rest because they are below `speed` (moving a stiff block by them strained it
/// by more than the balance check allows, c_p Δt = 2.4 m against h = 0.25 m:
/// docs/active-region.md), also with a seeds' threshold of 10⁻⁴ g Δt, below the velocities
/// themselves.
#[test]
fn a_creeping_block_beside_a_standing_one_is_solved_alone() {
    for (hold, acceleration) in [
        (Hold::Rest, None),
        (Hold::Predicted, None),
        (Hold::Predicted, Some(1e-4)),
    ] {
        let (largest, total, creeping_dofs) = part_creeping(hold, acceleration);
        assert!(
            largest <= creeping_dofs,
            "{hold:?}, acceleration {acceleration:?}: the standing block is not held: \
             {largest} dofs of {total}"
        );
    }
}

/// Runs [`a_creeping_block_beside_a_standing_one_is_solved_alone`] on `hold` (and the seeds'
/// `acceleration`, if given): the largest region of the last 40 steps (a fallback to the
/// whole program counts as the whole), the scene's and the creeping block's degrees of
/// freedom.
fn part_creeping(hold: Hold, acceleration: Option<f64>) -> (usize, usize, usize) {
    let beta = creep_angle();
    let a = block_particles([0.0, 0.0], 2.0, 1.0, beta, 0.25);
    let b = block_particles([-30.0, -10.0], 4.0, 1.0, 0.0, 0.25);
    let n_a = a.len();
    let points: Vec<[f64; 2]> = a.position.iter().chain(&b.position).copied().collect();
    let n = points.len();
    let particles = Particles::new(points, vec![0.25; n], vec![0; n], vec![0.0; n]).unwrap();
    let law = ContactLaw::CohesiveFrictional {
        friction_deg: 20.0,
        cohesion: 0.0,
    };
    let base = RigidBoundary::new(
        "base",
        vec![[-40.0, -10.0], [-20.0, -10.0]],
        ContactLaw::Rough,
    )
    .unwrap();
    let mut whole = Simulation::new(
        particles,
        vec![elastic(2000.0, 1e8, 0.2)],
        vec![plane([0.0, 0.0], beta, law), base],
        effects(Inertia::Dynamic, true),
        params(DT, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let mut rp = region_params(hold);
    if let Some(a) = acceleration {
        rp.acceleration = a;
    }
    let mut region = with_region_params(&whole, rp);
    let a_only: Vec<usize> = (0..n_a).collect();
    let centre = |sim: &Simulation| -> [f64; 2] {
        let p = sim.particles();
        let m: f64 = a_only.iter().map(|&k| p.mass[k]).sum();
        let mut c = [0.0; 2];
        for &k in &a_only {
            c[0] += p.mass[k] * p.position[k][0] / m;
            c[1] += p.mass[k] * p.position[k][1] / m;
        }
        c
    };
    let start = centre(&whole);
    // Down the slope: the plane rises along (cos β, sin β).
    let slide = |sim: &Simulation| -> f64 {
        let c = centre(sim);
        -((c[0] - start[0]) * beta.cos() + (c[1] - start[1]) * beta.sin())
    };
    let (mut creep, mut largest_late) = (Creep::default(), 0usize);
    for step in 0..120 {
        whole.step().unwrap();
        let report = region.step().unwrap();
        creep.record(
            slide(&whole),
            slide(&region),
            &format!("{hold:?}, beside a standing block"),
        );
        if step >= 80 {
            let r = report.region.expect("a dynamic step reports its region");
            // A scheduled whole step has no re-solves; a fallback has.
            if !r.whole || r.resolves > 0 {
                largest_late = largest_late.max(r.dofs);
            }
        }
    }
    let stats = *region.region_stats();
    let (worst, last) = (creep.worst, creep.last);
    eprintln!(
        "part creeping ({hold:?}, {acceleration:?}): slide {last:.4e} m, worst relative difference {worst:.3e}; \
         largest region of the last 40 steps {largest_late} of {} dofs (the creeping block \
         {}); {stats:?}",
        2 * n,
        2 * n_a
    );
    assert!(
        worst <= 0.01,
        "{hold:?}: the slide differs by {worst} of the whole program's"
    );
    (largest_late, 2 * n, 2 * n_a)
}

/// A 4 m cut of strong rock (c = 200 kPa, φ = 30°) standing on a rough base stands still;
/// then the 1.5 m behind its face and below its top lose their cohesion (c = 1 kPa), as a
/// front would weaken them. The region wakes where the weakened face fails: the particles
/// that move more than 1 cm in the whole program are the ones that do with the region, and
/// the displacements of the face agree within 1% of the largest.
#[test]
fn a_standing_cut_weakened_at_its_face_wakes_where_it_fails() {
    weakened_cut(Hold::Rest);
}

/// [`a_standing_cut_weakened_at_its_face_wakes_where_it_fails`] with the held particles at
/// their predicted motion.
#[test]
fn a_standing_cut_held_at_its_predicted_motion_wakes_where_it_fails() {
    weakened_cut(Hold::Predicted);
}

fn weakened_cut(hold: Hold) {
    let (h, w) = (4.0, 10.0);
    let polygon = Polygon::new(vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]).unwrap();
    let cloud = fill_polygon(&polygon, 0.5).unwrap();
    let n = cloud.points.len();
    let c0 = 200e3;
    let particles = Particles::new(
        cloud.points.clone(),
        cloud.spacing.clone(),
        vec![0; n],
        vec![c0; n],
    )
    .unwrap();
    let mut e = effects(Inertia::Dynamic, true);
    e.plasticity = true;
    e.remeshing = Remeshing::WhenMoved;
    let base =
        RigidBoundary::new("base", vec![[-20.0, 0.0], [30.0, 0.0]], ContactLaw::Rough).unwrap();
    let back =
        RigidBoundary::new("back", vec![[w, -1.0], [w, 10.0]], ContactLaw::Frictionless).unwrap();
    let mut whole = Simulation::with_known_boundary(
        particles,
        vec![mohr_coulomb(2000.0, 1e8, 0.3, c0, 30.0)],
        vec![base, back],
        e,
        params(DT, Scaling::for_body(h, 2000.0, G, c0)),
        &cloud.boundary_edges,
    )
    .unwrap();
    whole.geostatic_start().unwrap();
    let mut params = whole.params().clone();
    params.region = Some(region_params(hold));
    let mut region = Simulation::with_known_boundary(
        whole.particles().clone(),
        whole.materials().to_vec(),
        whole.boundaries().to_vec(),
        *whole.effects(),
        params,
        &cloud.boundary_edges,
    )
    .unwrap();
    region.geostatic_start().unwrap();
    let weakened: Vec<usize> = (0..n)
        .filter(|&k| cloud.points[k][0] < 1.5 || cloud.points[k][1] > h - 1.5)
        .collect();
    let mut first_dofs = None;
    let mut seeds_before = None;
    for step in 0..60 {
        if step == 1 {
            seeds_before = Some(region.region_stats().seeds);
        }
        if step == 10 {
            // Nothing moved, weakened or came near yield in steps 1-9: no seed.
            let seeds = region.region_stats().seeds;
            assert_eq!(
                Some(seeds.seeds),
                seeds_before.map(|s| s.seeds),
                "{seeds:?}"
            );
            seeds_before = Some(seeds);
            for sim in [&mut whole, &mut region] {
                for &k in &weakened {
                    sim.particles_mut().cohesion[k] = 1e3;
                }
            }
        }
        whole.step().unwrap();
        let report = region.step().unwrap();
        if step == 10 {
            first_dofs = report.region.map(|r| r.dofs);
            // The weakened particles, and only they, seed the weakened step's region.
            let (a, b) = (seeds_before.unwrap(), region.region_stats().seeds);
            assert_eq!(b.weakened - a.weakened, weakened.len() as u64, "{b:?}");
            assert_eq!(b.moving - a.moving, 0, "{b:?}");
        }
    }
    let moved = |sim: &Simulation| -> Vec<usize> {
        let u = &sim.particles().displacement;
        (0..n).filter(|&k| u[k][0].hypot(u[k][1]) > 0.01).collect()
    };
    let all: Vec<usize> = (0..n).collect();
    let (diff, size) = displacement_difference(&whole, &region, &all);
    eprintln!(
        "cut: {} moved (whole) / {} (region), the weakened step's region {first_dofs:?} \
         dofs, largest displacement {size:.3e} m, difference {diff:.3e} m; {:?}",
        moved(&whole).len(),
        moved(&region).len(),
        region.region_stats()
    );
    assert!(size > 0.01, "the weakened face did not fail ({size} m)");
    assert!(
        first_dofs.is_some_and(|d| d >= weakened.len()),
        "the weakened particles were not woken: {first_dofs:?} dofs for {}",
        weakened.len()
    );
    assert_eq!(moved(&whole), moved(&region), "the failed masses differ");
    assert!(
        diff <= 0.01 * size,
        "the displacements differ by {diff} m of {size} m"
    );
}

/// A run with the predicted hold carried over through its state (as a checkpoint does) takes
/// the same steps bit for bit as one run straight through: the region's memory, the last
/// velocities its seeds compare with included, is part of the state.
#[test]
fn a_predicted_hold_carried_over_through_its_state_takes_the_same_steps() {
    let (whole, _) = slab_and_block();
    let mut straight = with_region(&whole, Hold::Predicted);
    let mut first = with_region(&whole, Hold::Predicted);
    for _ in 0..40 {
        straight.step().unwrap();
    }
    for _ in 0..20 {
        first.step().unwrap();
    }
    let state = first.state();
    assert!(
        !state.region.last_velocity.is_empty(),
        "the state carries the last velocities"
    );
    let mut carried = with_region(&whole, Hold::Predicted);
    carried.restore(state).unwrap();
    for _ in 0..20 {
        carried.step().unwrap();
    }
    assert_eq!(
        straight.particles().position,
        carried.particles().position,
        "positions after 40 steps"
    );
    assert_eq!(straight.particles().velocity, carried.particles().velocity);
    // The counters agree but for the wall times.
    let untimed = |s: &Simulation| RegionStats {
        region_time: 0.0,
        whole_time: 0.0,
        ..*s.region_stats()
    };
    assert_eq!(untimed(&straight), untimed(&carried));
}

/// A block drifting without gravity at a uniform velocity, unstressed: nothing accelerates,
/// so with the predicted hold the region empties once the first steps' history is in, every
/// particle moves by v Δt without a solve, and the block drifts as the whole program drifts
/// it. At rest instead the region has to keep the whole block, which moves faster than
/// `speed`.
#[test]
fn a_block_drifting_steadily_is_held_at_its_motion_without_a_solve() {
    let mut p = block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25);
    for v in &mut p.velocity {
        *v = [0.3, -0.1];
    }
    let mut e = effects(Inertia::Dynamic, false);
    e.gravity = false;
    let mut whole = Simulation::new(
        p,
        vec![elastic(2000.0, 1e7, 0.3)],
        Vec::new(),
        e,
        params(DT, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let mut predicted = with_region(&whole, Hold::Predicted);
    let mut rest = with_region(&whole, Hold::Rest);
    for _ in 0..30 {
        whole.step().unwrap();
        predicted.step().unwrap();
        rest.step().unwrap();
    }
    let all: Vec<usize> = (0..whole.particles().len()).collect();
    let (diff, size) = displacement_difference(&whole, &predicted, &all);
    let stats = *predicted.region_stats();
    eprintln!(
        "drift: {diff:.3e} m of {size:.3e} m; predicted {stats:?}; rest {:?}",
        rest.region_stats()
    );
    assert!(size > 0.09, "the block drifts: {size} m");
    assert!(
        diff <= 1e-9 * size,
        "the drift differs by {diff} m of {size} m"
    );
    assert!(
        stats.still_steps >= 20,
        "the predicted hold solves nothing once the history is in: {stats:?}"
    );
    assert_eq!(
        rest.region_stats().still_steps,
        0,
        "at rest the moving block is solved"
    );
}

/// Steps `whole` and `region` side by side `steps` times: the largest of `measure` over the
/// steps on each (the region's run first), the largest difference of their displacements,
/// the largest displacement of the whole program's, and the region's counters.
fn side_by_side(
    whole: &mut Simulation,
    region: &mut Simulation,
    steps: usize,
    measure: impl Fn(&Simulation) -> f64,
) -> (f64, f64, f64, f64, RegionStats) {
    let (mut region_max, mut whole_max) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for _ in 0..steps {
        whole.step().unwrap();
        region.step().unwrap();
        region_max = region_max.max(measure(region));
        whole_max = whole_max.max(measure(whole));
    }
    let all: Vec<usize> = (0..whole.particles().len()).collect();
    let (diff, size) = displacement_difference(whole, region, &all);
    (region_max, whole_max, diff, size, *region.region_stats())
}

/// A soft cohesive-frictional block (E = 100 kPa, c = 100 Pa, φ = 30°) sheared without
/// gravity, v_x = γ̇ (y − h/2), from a uniform shear stress of −0.95 times its strength c cos φ:
/// each step adds 0.2 of the strength to the shear stress, which crosses the yield cone in
/// the tenth step from 0.85 of it, after the first steps' history (the first step is whole
/// and the next five linger) is in. Its inner stress is uniform, so inner particles are in
/// balance and, with the predicted hold, held at their motion while their kept stresses take
/// the shear elastically (its shear waves travel 0.044 m a step, so the free faces are not
/// felt inside for many steps). The balance check cannot see a kept stress leave the cone (a
/// uniform stress exerts no force); the yield wake must bring those particles into the
/// program, whose cones cap their stress. Every stress after every step lies within the
/// Mohr-Coulomb cone (DESIGN.md §2: shear radius ½‖(σxx − σyy, 2τxy)‖ at most
/// c cos φ − σm sin φ), as on the whole program, and the block deforms as the whole program
/// deforms it.
#[test]
fn a_held_stress_that_the_motion_carries_to_yield_wakes() {
    let (w, h) = (6.0, 3.0);
    let (young, poisson, c, phi) = (1e5, 0.3, 100.0, 30.0f64);
    let (sin, cos) = phi.to_radians().sin_cos();
    let strength = c * cos;
    let shear_modulus = young / (2.0 * (1.0 + poisson));
    let rate = 0.2 * strength / (shear_modulus * DT);
    let mut p = block_particles([0.0, 0.0], w, h, 0.0, 0.25);
    for k in 0..p.len() {
        p.velocity[k] = [rate * (p.position[k][1] - 0.5 * h), 0.0];
        p.cohesion[k] = c;
        p.stress[k] = [0.0, 0.0, -0.95 * strength];
    }
    let mut e = effects(Inertia::Dynamic, false);
    e.gravity = false;
    e.plasticity = true;
    let mut whole = Simulation::new(
        p,
        vec![mohr_coulomb(2000.0, young, poisson, c, phi)],
        Vec::new(),
        e,
        params(DT, Scaling::for_body(1.0, 2000.0, G, c)),
    )
    .unwrap();
    let mut predicted = with_region(&whole, Hold::Predicted);
    // The largest excess of a shear radius over the cone's radius at its mean stress, over
    // the strength at zero mean stress (negative inside; a stress past the apex counts).
    let outside = |sim: &Simulation| -> f64 {
        sim.particles()
            .stress
            .iter()
            .map(|s| {
                let radius = 0.5 * (s[0] - s[1]).hypot(2.0 * s[2]);
                let cone = c * cos - 0.5 * (s[0] + s[1]) * sin;
                (radius - cone) / strength
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (worst, largest, diff, size, stats) = side_by_side(&mut whole, &mut predicted, 20, outside);
    eprintln!(
        "sheared block: largest excess over the cone {worst:.3e} of the strength (whole \
         {largest:.3e}); displacements differ by {diff:.3e} m of {size:.3e} m; {stats:?}"
    );
    assert!(largest > -1e-3, "the whole program yields: {largest}");
    assert!(stats.yield_wakes > 0, "the yield wake acts: {stats:?}");
    assert!(
        stats.region_steps > 0,
        "some steps are solved on a region: {stats:?}"
    );
    assert!(
        worst <= 1e-6,
        "a stress lies outside the yield cone by {worst} of the strength"
    );
    assert!(
        diff <= 1e-2 * size,
        "the deformation differs by {diff} m of {size} m"
    );
}

/// A block drifting without gravity at 0.3 m/s into a frictionless wall, elastic: with the
/// predicted hold its particles are held at their motion while it drifts, and a held
/// particle's contact is not in the program, so the contact wake must bring the particles
/// closing on the wall into the program before they pass through it. No particle crosses
/// the wall by more than the whole program lets one, and the block rebounds as the whole
/// program rebounds it.
#[test]
fn a_held_particle_closing_on_a_boundary_wakes() {
    let mut p = block_particles([0.0, 0.0], 2.0, 1.0, 0.0, 0.25);
    for v in &mut p.velocity {
        *v = [0.3, 0.0];
    }
    let mut e = effects(Inertia::Dynamic, true);
    e.gravity = false;
    let wall = RigidBoundary::new(
        "wall",
        vec![[2.2, -1.0], [2.2, 2.0]],
        ContactLaw::Frictionless,
    )
    .unwrap();
    let mut whole = Simulation::new(
        p,
        vec![elastic(2000.0, 1e7, 0.3)],
        vec![wall],
        e,
        params(DT, Scaling::for_body(1.0, 2000.0, G, 0.0)),
    )
    .unwrap();
    let mut predicted = with_region(&whole, Hold::Predicted);
    let reach = |sim: &Simulation| -> f64 {
        sim.particles()
            .position
            .iter()
            .map(|x| x[0])
            .fold(f64::MIN, f64::max)
    };
    let (deepest, deepest_whole, diff, size, stats) =
        side_by_side(&mut whole, &mut predicted, 120, reach);
    eprintln!(
        "drift into a wall: reach {deepest:.6} m (whole {deepest_whole:.6} m); displacements \
         differ by {diff:.3e} m of {size:.3e} m; {stats:?}"
    );
    assert!(
        deepest_whole >= 2.2 - 1e-3,
        "the block reaches the wall: {deepest_whole} m"
    );
    assert!(stats.contact_wakes > 0, "the contact wake acts: {stats:?}");
    assert!(stats.still_steps > 0, "the drift is held: {stats:?}");
    assert!(
        deepest <= deepest_whole.max(2.2) + 1e-6,
        "a particle crosses the wall to x = {deepest} m (whole program {deepest_whole} m)"
    );
    assert!(
        diff <= 1e-2 * size,
        "the motion differs by {diff} m of {size} m"
    );
}
