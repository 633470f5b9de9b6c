//! The structured backend against Clarabel on randomised programs of the step program's
//! structure: small blocks with a block-diagonal `P`, cones inside blocks, and equality rows
//! coupling them. Feasible, primal infeasible and dual infeasible programs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use talus_conic::{Backend, Problem, ProblemBuilder, Settings, SolveStatus, solve};

/// A random program like a dynamic step: `nodes` stress blocks (3 unknowns, SPD P, one
/// SOC(3) each), momentum unknowns (one per equality row, P diagonal), `contacts` pairs
/// (p ≥ 0, |q| ≤ μp + c), and two equality rows per node coupling each stress block to
/// its own and a few neighbouring rows.
fn step_like(rng: &mut ChaCha8Rng, nodes: usize, contacts: usize, inertia: bool) -> Problem {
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
        pb.add_rhs(eq, row, rng.random_range(-1.0..1.0)).unwrap();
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
        assert!(rel(&s.x, &c.x) < 1e-6, "case {case}: x {}", rel(&s.x, &c.x));
        assert!(rel(&s.z, &c.z) < 1e-6, "case {case}: z {}", rel(&s.z, &c.z));
        let dobj = (s.objective - c.objective).abs() / c.objective.abs().max(1.0);
        assert!(
            dobj < 1e-8,
            "case {case}: objective {} {}",
            s.objective,
            c.objective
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
