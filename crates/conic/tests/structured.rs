//! The structured backend against Clarabel on randomised programs of the step program's
//! structure: small blocks with a block-diagonal `P`, cones inside blocks, and equality rows
//! coupling them. Feasible, primal infeasible and dual infeasible programs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use talus_conic::{
    Backend, Problem, ProblemBuilder, Settings, Solution, SolveStatus, Start, StartUse, solve,
    solve_from,
};

/// A random program like a dynamic step: `nodes` stress blocks (3 unknowns, SPD P, one
/// SOC(3) each), momentum unknowns (one per equality row, P diagonal), `contacts` pairs
/// (p ≥ 0, |q| ≤ μp + c), and two equality rows per node coupling each stress block to
/// its own and a few neighbouring rows.
fn step_like(rng: &mut ChaCha8Rng, nodes: usize, contacts: usize, inertia: bool) -> Problem {
    step_like_loaded(rng, nodes, contacts, inertia, 1.0)
}

/// [`step_like`] with the equality rows' right-hand sides (the loads) scaled by `load`: the
/// same random draws, so that two calls from equal generators give neighbouring programs.
fn step_like_loaded(
    rng: &mut ChaCha8Rng,
    nodes: usize,
    contacts: usize,
    inertia: bool,
    load: f64,
) -> Problem {
    let rows = 2 * nodes;
    let mut pb = ProblemBuilder::new();
    let sigma = pb.add_variables("stress", 3 * nodes).unwrap();
    let r = inertia.then(|| pb.add_variables("inertia", rows).unwrap());
    let p = (contacts > 0).then(|| pb.add_variables("p", contacts).unwrap());
    let q = (contacts > 0).then(|| pb.add_variables("q", contacts).unwrap());
    let eq = pb.add_equalities("equilibrium", rows).unwrap();
    let nonneg = (contacts > 0).then(|| pb.add_nonnegatives("p_nonneg", 3 * contacts).unwrap());
    let cones = pb.add_second_order_cones("yield", 3, nodes).unwrap();
    for k in 0..nodes {
        // P = LLᵀ + 0.1 I, random.
        let mut l = [0.0; 9];
        for v in &mut l {
            *v = rng.random_range(-1.0..1.0);
        }
        let mut block = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                block[3 * i + j] = (0..3).map(|t| l[3 * i + t] * l[3 * j + t]).sum::<f64>()
                    + if i == j { 0.1 } else { 0.0 };
            }
        }
        pb.add_quadratic_dense(sigma, &[3 * k, 3 * k + 1, 3 * k + 2], &block)
            .unwrap();
        for i in 0..3 {
            pb.add_linear(sigma, 3 * k + i, rng.random_range(-1.0..1.0))
                .unwrap();
        }
        // Couples to its own rows and up to three neighbours'.
        let mut touched = vec![k];
        for _ in 0..3 {
            touched.push(rng.random_range(0..nodes));
        }
        touched.sort_unstable();
        touched.dedup();
        for &nb in &touched {
            for d in 0..2 {
                for i in 0..3 {
                    pb.add_coefficient(
                        eq,
                        2 * nb + d,
                        sigma,
                        3 * k + i,
                        rng.random_range(-1.0..1.0),
                    )
                    .unwrap();
                }
            }
        }
        // ‖(σ₀ − σ₁, 2σ₂)‖ ≤ c − (σ₀ + σ₁) s.
        let (c, s) = (rng.random_range(0.5..2.0), rng.random_range(0.1..0.6));
        pb.add_row(cones, 3 * k, &[(sigma, 3 * k, s), (sigma, 3 * k + 1, s)], c)
            .unwrap();
        pb.add_row(
            cones,
            3 * k + 1,
            &[(sigma, 3 * k, -1.0), (sigma, 3 * k + 1, 1.0)],
            0.0,
        )
        .unwrap();
        pb.add_row(cones, 3 * k + 2, &[(sigma, 3 * k + 2, -2.0)], 0.0)
            .unwrap();
    }
    for row in 0..rows {
        pb.add_rhs(eq, row, load * rng.random_range(-1.0..1.0))
            .unwrap();
        if let Some(r) = r {
            pb.add_coefficient(eq, row, r, row, 1.0).unwrap();
            pb.add_quadratic(r, row, r, row, rng.random_range(0.5..2.0))
                .unwrap();
        }
    }
    if let (Some(p), Some(q), Some(nn)) = (p, q, nonneg) {
        for i in 0..contacts {
            let row = rng.random_range(0..rows);
            pb.add_coefficient(eq, row, p, i, -1.0).unwrap();
            pb.add_coefficient(eq, row ^ 1, q, i, -1.0).unwrap();
            pb.add_linear(p, i, rng.random_range(0.0..0.5)).unwrap();
            let mu = rng.random_range(0.1..1.0);
            let coh = rng.random_range(0.0..0.2);
            pb.add_row(nn, 3 * i, &[(p, i, -1.0)], 0.0).unwrap();
            pb.add_row(nn, 3 * i + 1, &[(p, i, -mu), (q, i, 1.0)], coh)
                .unwrap();
            pb.add_row(nn, 3 * i + 2, &[(p, i, -mu), (q, i, -1.0)], coh)
                .unwrap();
        }
    }
    pb.build().unwrap()
}

fn settings(backend: Backend) -> Settings {
    Settings {
        backend,
        ..Settings::default()
    }
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(1.0)
}

#[test]
fn random_feasible_step_programs_agree_with_clarabel() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for case in 0..40 {
        let nodes = rng.random_range(2..40);
        let contacts = rng.random_range(0..6);
        let problem = step_like(&mut rng, nodes, contacts, true);
        let c = solve(&problem, &settings(Backend::Clarabel)).unwrap();
        let s = solve(&problem, &settings(Backend::Structured)).unwrap();
        assert_eq!(c.status, SolveStatus::Solved, "case {case}");
        assert_eq!(s.status, SolveStatus::Solved, "case {case}");
        assert_eq!(
            s.backend,
            Backend::Structured,
            "case {case} fell back: {:?}",
            s.structured_status
        );
        agree_or_closer_to_a_tight_solve(&problem, &c, &s, case);
        let dobj = (s.objective - c.objective).abs() / c.objective.abs().max(1.0);
        assert!(
            dobj < 1e-8,
            "case {case}: objective {} {}",
            s.objective,
            c.objective
        );
    }
}

/// The tolerances of the solve that [`agree_or_closer_to_a_tight_solve`] measures against.
const TIGHT: f64 = 1e-10;

/// The structured solution `s` within 10⁻⁶ of Clarabel's `c` (primal and dual), or, where
/// it is not, closer than Clarabel's to a solve of the program at tolerances of [`TIGHT`]
/// (and within 10⁻⁵ of it): at
/// the default tolerances Clarabel's own answer can lie farther than 10⁻⁶ from the
/// program's (case 35 below: 2.6·10⁻⁶ from the tight solve, after 9 iterations, where the
/// structured backend's lies 7.9·10⁻⁹ from it, after 10), and then the distance between the
/// two measures Clarabel's error.
fn agree_or_closer_to_a_tight_solve(problem: &Problem, c: &Solution, s: &Solution, case: usize) {
    let (dx, dz) = (rel(&s.x, &c.x), rel(&s.z, &c.z));
    if dx < 1e-6 && dz < 1e-6 {
        return;
    }
    let tight = Settings {
        tol_gap_abs: TIGHT,
        tol_gap_rel: TIGHT,
        tol_feas: TIGHT,
        ..settings(Backend::Clarabel)
    };
    let t = solve(problem, &tight).unwrap();
    assert_eq!(
        t.status,
        SolveStatus::Solved,
        "case {case}: the tight solve"
    );
    for (name, sv, cv, tv) in [("x", &s.x, &c.x, &t.x), ("z", &s.z, &c.z, &t.z)] {
        let (ds, dc) = (rel(sv, tv), rel(cv, tv));
        assert!(
            ds <= dc && ds < 1e-5,
            "case {case}: {name} {:.2e} from Clarabel's, {ds:.2e} from a tight solve where \
             Clarabel's is {dc:.2e}",
            rel(sv, cv)
        );
    }
}

#[test]
fn random_quasi_static_programs_agree_with_clarabel() {
    // No momentum: the equality rows are balanced by the stress blocks alone, and some of
    // these programs are infeasible (the loads exceed what the cones can carry).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut infeasible = 0;
    for case in 0..40 {
        let nodes = rng.random_range(3..30);
        let problem = step_like(&mut rng, nodes, 0, false);
        let c = solve(&problem, &settings(Backend::Clarabel)).unwrap();
        let s = solve(&problem, &settings(Backend::Structured)).unwrap();
        assert_eq!(s.status, c.status, "case {case}");
        if c.status == SolveStatus::PrimalInfeasible {
            infeasible += 1;
            assert_eq!(s.backend, Backend::Structured);
            // The certificate: Aᵀz ≈ 0 with bᵀz < 0.
            let mut atz = vec![0.0; problem.num_variables()];
            problem.a().mul_transpose_add(&s.z, &mut atz);
            let bz: f64 = problem.b().iter().zip(&s.z).map(|(b, z)| b * z).sum();
            assert!(bz < 0.0);
            let n: f64 = atz.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(n < 1e-6 * bz.abs(), "case {case}: |Aᵀz| {n}, bᵀz {bz}");
        } else if c.status == SolveStatus::Solved {
            assert!(rel(&s.x, &c.x) < 1e-6, "case {case}: x {}", rel(&s.x, &c.x));
            assert!(rel(&s.z, &c.z) < 1e-6, "case {case}: z {}", rel(&s.z, &c.z));
        }
    }
    assert!(infeasible > 0, "the sample holds no infeasible program");
}

#[test]
fn an_unbounded_program_is_certified_dual_infeasible() {
    // Minimise −x − y subject to x − y = 0, x ≥ 0: unbounded along (1, 1).
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 1).unwrap();
    let y = pb.add_variables("y", 1).unwrap();
    pb.add_linear(x, 0, -1.0).unwrap();
    pb.add_linear(y, 0, -1.0).unwrap();
    let eq = pb.add_equalities("eq", 1).unwrap();
    pb.add_row(eq, 0, &[(x, 0, 1.0), (y, 0, -1.0)], 0.0)
        .unwrap();
    let nn = pb.add_nonnegatives("pos", 2).unwrap();
    pb.add_row(nn, 0, &[(x, 0, -1.0)], 0.0).unwrap();
    pb.add_row(nn, 1, &[(y, 0, -1.0)], 0.0).unwrap();
    let problem = pb.build().unwrap();
    let c = solve(&problem, &settings(Backend::Clarabel)).unwrap();
    let s = solve(&problem, &settings(Backend::Structured)).unwrap();
    assert_eq!(c.status, SolveStatus::DualInfeasible);
    assert_eq!(s.status, SolveStatus::DualInfeasible);
    assert_eq!(s.backend, Backend::Structured);
    assert!(s.x[0] > 0.0 && (s.x[0] - s.x[1]).abs() < 1e-8 * s.x[0]);
}

#[test]
fn a_program_without_the_structure_falls_back_to_clarabel() {
    // One cone over 30 variables: a block larger than the backend factors densely.
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 29).unwrap();
    pb.add_linear_block(x, &[1.0; 29]).unwrap();
    let ball = pb.add_second_order_cone("ball", 30).unwrap();
    pb.add_rhs(ball, 0, 1.0).unwrap();
    for i in 0..29 {
        pb.add_coefficient(ball, i + 1, x, i, -1.0).unwrap();
    }
    let problem = pb.build().unwrap();
    let c = solve(&problem, &settings(Backend::Clarabel)).unwrap();
    let s = solve(&problem, &settings(Backend::Structured)).unwrap();
    assert!(s.fallback);
    assert_eq!(s.structured_status, None, "no structured attempt");
    assert_eq!(s.backend, Backend::Clarabel);
    assert_eq!(s.status, c.status);
    assert_eq!(s.x, c.x);
}

/// `Settings::threads` reaches the structured backend's Cholesky factorisation and solves:
/// a solve on two threads repeats itself bit for bit, and agrees with the sequential one to
/// the solver's precision (the parallel kernels sum in another order).
#[test]
fn a_parallel_factorisation_is_deterministic_and_agrees_with_the_sequential_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let problem = step_like(&mut rng, 1500, 4, true);
    let with = |threads: u32| Settings {
        threads,
        ..settings(Backend::Structured)
    };
    let seq = solve(&problem, &with(1)).unwrap();
    let par = solve(&problem, &with(2)).unwrap();
    let again = solve(&problem, &with(2)).unwrap();
    for s in [&seq, &par, &again] {
        assert_eq!(s.status, SolveStatus::Solved);
        assert_eq!(s.backend, Backend::Structured, "{:?}", s.structured_status);
    }
    assert_eq!(par.x, again.x, "two-thread solves differ");
    assert_eq!(par.z, again.z, "two-thread solves differ");
    assert_eq!(par.iterations, again.iterations);
    assert!(rel(&par.x, &seq.x) < 1e-6, "x {}", rel(&par.x, &seq.x));
    assert!(rel(&par.z, &seq.z) < 1e-6, "z {}", rel(&par.z, &seq.z));
}

/// A structured solve started from the solution of a neighbouring program (the loads 2%
/// larger) is as good a solution as a cold one, and the warm starts take fewer iterations
/// in all.
///
/// The two backends' cold solves agree to about 10⁻¹⁰ because they follow the same central
/// path and stop at the same point of it; both lie 1.7·10⁻⁷ to 2.2·10⁻⁶ from a solve to
/// 10⁻¹³ (Clarabel's best, `AlmostSolved`). A warm solve reaches the tolerances from
/// elsewhere and stops at another point inside them: 5.7·10⁻⁷ to 4.1·10⁻⁶ from the tight
/// solve, and up to 6.0·10⁻⁶ from Clarabel's, with objectives within 4·10⁻⁹. So the bar here
/// is 10⁻⁵, not the 10⁻⁶ of two cold solves.
#[test]
fn a_warm_start_from_a_neighbouring_program_agrees_with_clarabel_in_fewer_iterations() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut warm_iterations, mut cold_iterations) = (0, 0);
    let tight = Settings {
        tol_gap_abs: 1e-13,
        tol_gap_rel: 1e-13,
        tol_feas: 1e-12,
        ..settings(Backend::Clarabel)
    };
    for case in 0..20 {
        let nodes = rng.random_range(2..40);
        let contacts = rng.random_range(0..6);
        let seed = rng.random::<u64>();
        let program = |load| {
            step_like_loaded(
                &mut ChaCha8Rng::seed_from_u64(seed),
                nodes,
                contacts,
                true,
                load,
            )
        };
        let (before, after) = (program(1.0), program(1.02));
        let structured = settings(Backend::Structured);
        let first = solve(&before, &structured).unwrap();
        let start = Start::of(&first).expect("the first program is solved");
        let c = solve(&after, &settings(Backend::Clarabel)).unwrap();
        let reference = solve(&after, &tight).unwrap();
        let cold = solve(&after, &structured).unwrap();
        let warm = solve_from(&after, &structured, Some(&start)).unwrap();
        assert_eq!(c.status, SolveStatus::Solved, "case {case}");
        assert_eq!(warm.status, SolveStatus::Solved, "case {case}");
        assert_eq!(warm.start, StartUse::Warm, "case {case}");
        assert_eq!(cold.start, StartUse::Cold, "case {case}");
        assert!(!warm.fallback, "case {case}");
        for (name, d) in [
            ("x from Clarabel's", rel(&warm.x, &c.x)),
            ("z from Clarabel's", rel(&warm.z, &c.z)),
            ("x from the tight solve", rel(&warm.x, &reference.x)),
        ] {
            assert!(d < 1e-5, "case {case}: {name} {d:.2e}");
        }
        let dobj = (warm.objective - c.objective).abs() / c.objective.abs().max(1.0);
        assert!(
            dobj < 1e-8,
            "case {case}: objective {} {}",
            warm.objective,
            c.objective
        );
        warm_iterations += warm.iterations;
        cold_iterations += cold.iterations;
    }
    assert!(
        warm_iterations < cold_iterations,
        "warm {warm_iterations} iterations, cold {cold_iterations}"
    );
}

/// A warm start into a program that has no solution is discarded: the program is solved
/// again from the cold start, and the status is Clarabel's.
#[test]
fn a_warm_start_into_an_infeasible_program_ends_as_the_cold_start_does() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut tried = 0;
    for case in 0..40 {
        let nodes = rng.random_range(3..30);
        let seed = rng.random::<u64>();
        let program =
            |load| step_like_loaded(&mut ChaCha8Rng::seed_from_u64(seed), nodes, 0, false, load);
        let structured = settings(Backend::Structured);
        let Some(start) = Start::of(&solve(&program(0.1), &structured).unwrap()) else {
            continue;
        };
        let heavy = program(100.0);
        let c = solve(&heavy, &settings(Backend::Clarabel)).unwrap();
        if c.status != SolveStatus::PrimalInfeasible {
            continue;
        }
        tried += 1;
        let warm = solve_from(&heavy, &structured, Some(&start)).unwrap();
        let cold = solve(&heavy, &structured).unwrap();
        assert_eq!(warm.status, SolveStatus::PrimalInfeasible, "case {case}");
        assert_eq!(warm.start, StartUse::WarmDiscarded, "case {case}");
        assert!(!warm.fallback, "case {case}");
        // The certificate is the cold start's, and both runs' iterations are counted.
        assert_eq!(warm.z, cold.z, "case {case}");
        assert!(warm.iterations > cold.iterations, "case {case}");
    }
    assert!(
        tried > 0,
        "the sample holds no infeasible program with a feasible neighbour"
    );
}

/// A start of other sizes, or any start with `warm_start` off, is not used: the solve is the
/// cold one, bit for bit.
#[test]
fn a_start_of_other_sizes_or_with_warm_start_off_is_not_used() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let small = step_like(&mut rng, 6, 1, true);
    let large = step_like(&mut rng, 9, 1, true);
    let structured = settings(Backend::Structured);
    let start = Start::of(&solve(&small, &structured).unwrap()).unwrap();
    let cold = solve(&large, &structured).unwrap();
    let other_sizes = solve_from(&large, &structured, Some(&start)).unwrap();
    assert_eq!(other_sizes.start, StartUse::Cold);
    assert_eq!(other_sizes.x, cold.x);
    assert_eq!(other_sizes.iterations, cold.iterations);
    let own = Start::of(&cold).unwrap();
    let off = Settings {
        warm_start: false,
        ..structured
    };
    let unused = solve_from(&large, &off, Some(&own)).unwrap();
    assert_eq!(unused.start, StartUse::Cold);
    assert_eq!(unused.x, cold.x);
    let used = solve_from(&large, &structured, Some(&own)).unwrap();
    assert_eq!(used.start, StartUse::Warm);
    assert!(
        used.iterations < cold.iterations,
        "{} {}",
        used.iterations,
        cold.iterations
    );
    // A start outside the cones (here the solution with its slacks and duals negated) is
    // not taken.
    let outside = Start {
        s: own.s.iter().map(|v| -v - 1.0).collect(),
        z: own.z.iter().map(|v| -v - 1.0).collect(),
        ..own.clone()
    };
    let refused = solve_from(&large, &structured, Some(&outside)).unwrap();
    assert_eq!(refused.start, StartUse::Cold);
    assert_eq!(refused.x, cold.x);
}
