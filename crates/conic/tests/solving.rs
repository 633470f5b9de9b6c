//! Solving programs with closed-form optima, the sign of the duals, statuses, both KKT
//! solvers and re-solving. Expected values are derived in the comments, not taken from runs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use talus_conic::{
    ConBlock, ConicError, KktSolver, Problem, ProblemBuilder, Settings, SolveStatus, Solver,
    VarBlock, solve,
};

/// The accuracy the acceptance criteria ask for, at default settings (tolerances 1e-8).
const ACC: f64 = 1e-7;

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol,
            "{what}[{k}]: got {g}, want {w} (tol {tol})"
        );
    }
}

fn qdldl() -> Settings {
    Settings::builder()
        .kkt_solver(KktSolver::Qdldl)
        .build()
        .unwrap()
}

/// LP: minimise −x − y subject to x + 2y ≤ 4, 3x + y ≤ 6, x ≥ 0, y ≥ 0.
/// The optimum is the vertex where the first two bind: x = 8/5, y = 6/5, f = −14/5, and
/// c + Aᵀz = 0 on the binding rows gives z = (2/5, 1/5), the others 0.
fn lp() -> (Problem, VarBlock, ConBlock) {
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("xy", 2).unwrap();
    pb.add_linear_block(x, &[-1.0, -1.0]).unwrap();
    let rows = pb.add_nonnegatives("rows", 4).unwrap();
    pb.add_row(rows, 0, &[(x, 0, 1.0), (x, 1, 2.0)], 4.0)
        .unwrap();
    pb.add_row(rows, 1, &[(x, 0, 3.0), (x, 1, 1.0)], 6.0)
        .unwrap();
    pb.add_row(rows, 2, &[(x, 0, -1.0)], 0.0).unwrap();
    pb.add_row(rows, 3, &[(x, 1, -1.0)], 0.0).unwrap();
    (pb.build().unwrap(), x, rows)
}

#[test]
fn lp_vertex_optimum_and_inequality_duals() {
    let (problem, x, rows) = lp();
    for settings in [Settings::default(), qdldl()] {
        let sol = solve(&problem, &settings).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        assert_close(sol.primal(x), &[8.0 / 5.0, 6.0 / 5.0], ACC, "x");
        assert!(
            (sol.objective - (-14.0 / 5.0)).abs() <= ACC,
            "f = {}",
            sol.objective
        );
        assert_close(sol.dual(rows), &[0.4, 0.2, 0.0, 0.0], ACC, "z");
        // Slacks are b − Ax: zero on the binding rows, x and y on the sign rows.
        assert_close(sol.slack(rows), &[0.0, 0.0, 1.6, 1.2], ACC, "s");
        // Primal feasibility A x + s = b through the public matrix view.
        let mut ax_s = sol.s.clone();
        problem.a().mul_add(&sol.x, &mut ax_s);
        assert_close(&ax_s, problem.b(), 1e-8, "Ax + s");
        // Stationarity P x + c + Aᵀ z = 0 (P = 0 here).
        let mut grad = problem.c().to_vec();
        problem.a().mul_transpose_add(&sol.z, &mut grad);
        assert_close(&grad, &[0.0, 0.0], 1e-8, "c + Aᵀz");
        assert!(sol.iterations > 0);
    }
}

/// QP: project a = (0.9, 0.5, −0.3) onto the simplex {x ≥ 0, Σx = 1}, i.e. minimise
/// ½‖x‖² − aᵀx. Sorting a, the threshold is τ = (0.9 + 0.5 − 1)/2 = 0.2 (0.5 − τ > 0 and
/// −0.3 − τ < 0), so x = max(a − τ, 0) = (0.7, 0.3, 0) and f = ½·0.58 − 0.78 = −0.49.
/// Stationarity x − a + z_eq·1 − z_nn = 0 gives z_eq = τ = 0.2 and z_nn = (0, 0, 0.5).
#[test]
fn qp_projection_onto_the_simplex() {
    let a = [0.9, 0.5, -0.3];
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 3).unwrap();
    for i in 0..3 {
        pb.add_quadratic(x, i, x, i, 1.0).unwrap();
        pb.add_linear(x, i, -a[i]).unwrap();
    }
    let sum = pb.add_equalities("sum", 1).unwrap();
    pb.add_row(sum, 0, &[(x, 0, 1.0), (x, 1, 1.0), (x, 2, 1.0)], 1.0)
        .unwrap();
    let nn = pb.add_nonnegatives("sign", 3).unwrap();
    for i in 0..3 {
        pb.add_coefficient(nn, i, x, i, -1.0).unwrap();
    }
    let problem = pb.build().unwrap();
    let sol = solve(&problem, &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    let tau = (a[0] + a[1] - 1.0) / 2.0;
    let want = [a[0] - tau, a[1] - tau, 0.0];
    assert_close(sol.primal(x), &want, ACC, "x");
    let f = 0.5 * want.iter().map(|v| v * v).sum::<f64>()
        - want.iter().zip(&a).map(|(v, a)| v * a).sum::<f64>();
    assert!(
        (sol.objective - f).abs() <= ACC,
        "f = {}, want {f}",
        sol.objective
    );
    assert!((problem.objective(&sol.x) - f).abs() <= ACC);
    assert_close(sol.dual(sum), &[tau], ACC, "z_eq");
    assert_close(sol.dual(nn), &[0.0, 0.0, -a[2] + tau], ACC, "z_nn");
}

/// QP with a coupled P = [[4, 1], [1, 3]], c = (−1, −2), subject to x₀ + x₁ = 1.
/// KKT: 4x₀ + x₁ − 1 + z = 0, x₀ + 3x₁ − 2 + z = 0, x₀ + x₁ = 1, so x = (1/5, 4/5),
/// z = 1 − 4x₀ − x₁ = −3/5, f = ½xᵀPx + cᵀx = 1.2 − 1.8 = −3/5.
/// P is given three ways, which must agree.
fn coupled_qp(way: usize, rhs: f64) -> (Problem, VarBlock, ConBlock) {
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 2).unwrap();
    match way {
        0 => pb
            .add_quadratic_dense(x, &[0, 1], &[4.0, 1.0, 1.0, 3.0])
            .unwrap(),
        1 => {
            pb.add_quadratic_pair(x, 0, x, 0, 4.0).unwrap();
            pb.add_quadratic_pair(x, 1, x, 0, 1.0).unwrap();
            pb.add_quadratic_pair(x, 1, x, 1, 3.0).unwrap();
        }
        _ => {
            // Full-matrix entries, the diagonal split into two duplicates.
            pb.add_quadratic(x, 0, x, 0, 1.5).unwrap();
            pb.add_quadratic(x, 0, x, 1, 1.0).unwrap();
            pb.add_quadratic(x, 1, x, 0, 1.0).unwrap();
            pb.add_quadratic(x, 1, x, 1, 3.0).unwrap();
            pb.add_quadratic(x, 0, x, 0, 2.5).unwrap();
        }
    }
    pb.add_linear_block(x, &[-1.0, -2.0]).unwrap();
    let eq = pb.add_equalities("sum", 1).unwrap();
    pb.add_row(eq, 0, &[(x, 0, 1.0), (x, 1, 1.0)], rhs).unwrap();
    (pb.build().unwrap(), x, eq)
}

#[test]
fn qp_with_coupled_quadratic_given_three_ways() {
    for way in 0..3 {
        let (problem, x, eq) = coupled_qp(way, 1.0);
        assert_eq!(
            problem.counts().p_nnz,
            3,
            "way {way}: upper triangle of a full 2×2"
        );
        let sol = solve(&problem, &Settings::default()).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        assert_close(sol.primal(x), &[0.2, 0.8], ACC, "x");
        assert!(
            (sol.objective + 0.6).abs() <= ACC,
            "way {way}: f = {}",
            sol.objective
        );
        assert_close(sol.dual(eq), &[-0.6], ACC, "z");
    }
}

/// SOCP: minimise aᵀx over the ball ‖x‖ ≤ r. The optimum is x = −r a/‖a‖, f = −r‖a‖.
/// With the cone rows s = (r, x) (A = [0; −I], b = (r, 0, 0, 0)), c + Aᵀz = 0 gives
/// z_u = a and complementarity sᵀz = 0 gives z_t = ‖a‖ = −∂f*/∂r.
#[test]
fn socp_linear_objective_over_a_ball() {
    let a = [1.0, -2.0, 2.0];
    let r = 1.5;
    let norm_a = (a.iter().map(|v| v * v).sum::<f64>()).sqrt();
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 3).unwrap();
    pb.add_linear_block(x, &a).unwrap();
    let ball = pb.add_second_order_cone("ball", 4).unwrap();
    pb.add_rhs(ball, 0, r).unwrap();
    for i in 0..3 {
        pb.add_coefficient(ball, i + 1, x, i, -1.0).unwrap();
    }
    let problem = pb.build().unwrap();
    let sol = solve(&problem, &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    let want: Vec<f64> = a.iter().map(|v| -r * v / norm_a).collect();
    assert_close(sol.primal(x), &want, ACC, "x");
    assert!(
        (sol.objective + r * norm_a).abs() <= ACC,
        "f = {}",
        sol.objective
    );
    assert_close(sol.dual(ball), &[norm_a, a[0], a[1], a[2]], ACC, "z");
}

/// Euclidean projection of (t, u) ∈ ℝ × ℝ² onto the second-order cone.
fn project_soc(p: [f64; 3]) -> [f64; 3] {
    let (t, nu) = (p[0], (p[1] * p[1] + p[2] * p[2]).sqrt());
    if nu <= t {
        p
    } else if nu <= -t {
        [0.0; 3]
    } else {
        let alpha = 0.5 * (t + nu);
        [alpha, alpha * p[1] / nu, alpha * p[2] / nu]
    }
}

/// Seeded points, a third inside the cone, a third in its polar cone, a third outside
/// both, each a clear margin away from the case boundaries.
fn cone_points(count: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|k| {
            let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let (radius, t) = match k % 3 {
                0 => {
                    let t = rng.random_range(1.0..2.0);
                    (t * rng.random_range(0.1..0.8), t)
                }
                1 => {
                    let t: f64 = -rng.random_range(1.0..2.0);
                    (t.abs() * rng.random_range(0.1..0.8), t)
                }
                _ => {
                    let radius = rng.random_range(1.0..2.0);
                    (radius, radius * rng.random_range(-0.8..0.8))
                }
            };
            [t, radius * angle.cos(), radius * angle.sin()]
        })
        .collect()
}

/// Projection onto k second-order cones declared in one call: minimise ½‖x − p‖² with
/// s = x ∈ SOC(3)ᵏ. Each cone's optimum is the closed-form projection, the objective
/// ½‖x − p‖² − ½‖p‖², and the duals z = x − p (stationarity with A = −I).
fn check_projection(count: usize, settings: &Settings) {
    let points = cone_points(count, 11);
    let mut pb = ProblemBuilder::with_capacity(3 * count, 3 * count);
    let x = pb.add_variables("x", 3 * count).unwrap();
    let cones = pb.add_second_order_cones("cones", 3, count).unwrap();
    for (k, p) in points.iter().enumerate() {
        for j in 0..3 {
            pb.add_quadratic(x, 3 * k + j, x, 3 * k + j, 1.0).unwrap();
            pb.add_linear(x, 3 * k + j, -p[j]).unwrap();
            pb.add_coefficient(cones, 3 * k + j, x, 3 * k + j, -1.0)
                .unwrap();
        }
    }
    let problem = pb.build().unwrap();
    let counts = problem.counts();
    assert_eq!(counts.second_order_cones, count);
    assert_eq!(counts.second_order_rows, 3 * count);
    let sol = solve(&problem, settings).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    let xs = sol.primal(x);
    let zs = sol.dual(cones);
    let mut f = 0.0;
    for (k, p) in points.iter().enumerate() {
        let want = project_soc(*p);
        assert_close(&xs[3 * k..3 * k + 3], &want, ACC, &format!("x of cone {k}"));
        let dual: Vec<f64> = (0..3).map(|j| want[j] - p[j]).collect();
        assert_close(&zs[3 * k..3 * k + 3], &dual, ACC, &format!("z of cone {k}"));
        f += (0..3)
            .map(|j| 0.5 * (want[j] - p[j]).powi(2) - 0.5 * p[j] * p[j])
            .sum::<f64>();
    }
    // The objective sums `count` terms: compare relative to its size.
    assert!(
        (sol.objective - f).abs() <= ACC * f.abs().max(1.0),
        "f = {}, want {f}",
        sol.objective
    );
}

#[test]
fn socp_projection_onto_many_cones_declared_at_once() {
    check_projection(300, &Settings::default());
}

#[test]
fn socp_projection_with_qdldl_and_without_equilibration() {
    check_projection(60, &qdldl());
    let settings = Settings::builder().equilibrate(false).build().unwrap();
    check_projection(60, &settings);
}

#[test]
fn refinement_on_and_off_give_the_same_answer() {
    assert!(!Settings::default().iterative_refinement);
    let refined = Settings::builder()
        .iterative_refinement(true)
        .build()
        .unwrap();
    check_projection(60, &refined);
    let problems = [lp().0, coupled_qp(0, 1.0).0];
    for problem in &problems {
        let a = solve(problem, &Settings::default()).unwrap();
        let b = solve(problem, &refined).unwrap();
        assert_eq!(a.status, SolveStatus::Solved);
        assert_eq!(b.status, SolveStatus::Solved);
        assert_close(&a.x, &b.x, 1e-8, "x");
        assert_close(&a.z, &b.z, 1e-8, "z");
        assert!((a.objective - b.objective).abs() <= 1e-8);
    }
}

#[cfg(feature = "faer-sparse")]
#[test]
fn both_kkt_solvers_give_the_same_answer() {
    assert_eq!(Settings::default().kkt_solver, KktSolver::Faer);
    let faer = Settings::builder()
        .kkt_solver(KktSolver::Faer)
        .build()
        .unwrap();
    let problems = [lp().0, coupled_qp(0, 1.0).0];
    for problem in &problems {
        let a = solve(problem, &faer).unwrap();
        let b = solve(problem, &qdldl()).unwrap();
        assert_eq!(a.status, SolveStatus::Solved);
        assert_eq!(b.status, SolveStatus::Solved);
        assert_close(&a.x, &b.x, 1e-8, "x");
        assert_close(&a.z, &b.z, 1e-8, "z");
        assert!((a.objective - b.objective).abs() <= 1e-8);
    }
}

#[cfg(not(feature = "faer-sparse"))]
#[test]
fn without_the_feature_qdldl_is_the_default_and_faer_is_refused() {
    assert_eq!(Settings::default().kkt_solver, KktSolver::Qdldl);
    let err = Settings::builder()
        .kkt_solver(KktSolver::Faer)
        .build()
        .unwrap_err();
    assert!(matches!(
        err,
        ConicError::BadSetting {
            name: "kkt_solver",
            ..
        }
    ));
}

/// Minimise ½x² subject to x = b: x = b, and KKT x + z = 0 gives z = −b. This pins the
/// documented convention z = −∂f*/∂b for equality duals (f* = ½b², ∂f*/∂b = b).
#[test]
fn equality_dual_sign_is_minus_the_rhs_sensitivity() {
    for b in [0.75, -2.0] {
        let mut pb = ProblemBuilder::new();
        let x = pb.add_variables("x", 1).unwrap();
        pb.add_quadratic(x, 0, x, 0, 1.0).unwrap();
        let eq = pb.add_equalities("eq", 1).unwrap();
        pb.add_row(eq, 0, &[(x, 0, 1.0)], b).unwrap();
        let sol = solve(&pb.build().unwrap(), &Settings::default()).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        assert!((sol.primal(x)[0] - b).abs() <= ACC);
        assert!(
            (sol.dual(eq)[0] + b).abs() <= ACC,
            "z = {} for b = {b}",
            sol.dual(eq)[0]
        );
    }
}

/// The same convention on the coupled QP, by finite differences: f*(b) is exactly
/// quadratic in b (equality constraints only), so the central difference is exact and
/// z = −(f*(b + h) − f*(b − h)) / 2h up to solver accuracy.
#[test]
fn equality_dual_matches_a_finite_difference_of_the_optimum() {
    let (b, h) = (1.0, 0.1);
    let f = |rhs: f64| {
        let sol = solve(&coupled_qp(0, rhs).0, &Settings::default()).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        sol
    };
    let centre = f(b);
    let slope = (f(b + h).objective - f(b - h).objective) / (2.0 * h);
    assert!(
        (centre.z[0] + slope).abs() <= 1e-6,
        "z = {}, −df*/db = {}",
        centre.z[0],
        -slope
    );
}

#[test]
fn primal_infeasible_lp_is_a_status_with_a_certificate() {
    // x ≤ 0 and −x ≤ −1 (x ≥ 1).
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 1).unwrap();
    pb.add_linear(x, 0, 1.0).unwrap();
    let rows = pb.add_nonnegatives("bounds", 2).unwrap();
    pb.add_row(rows, 0, &[(x, 0, 1.0)], 0.0).unwrap();
    pb.add_row(rows, 1, &[(x, 0, -1.0)], -1.0).unwrap();
    let problem = pb.build().unwrap();
    let sol = solve(&problem, &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::PrimalInfeasible);
    assert!(sol.status.is_infeasible() && !sol.status.has_solution());
    assert!(sol.objective.is_nan());
    // Farkas certificate: Aᵀz = 0, bᵀz < 0, z ≥ 0.
    let mut atz = vec![0.0; 1];
    problem.a().mul_transpose_add(&sol.z, &mut atz);
    let btz: f64 = problem.b().iter().zip(&sol.z).map(|(b, z)| b * z).sum();
    assert!(atz[0].abs() <= 1e-8 * btz.abs(), "Aᵀz = {}", atz[0]);
    assert!(btz < 0.0 && sol.z.iter().all(|&z| z >= 0.0));
}

#[test]
fn primal_infeasible_socp_is_a_status() {
    // ‖(x, y)‖ ≤ 1 and x ≥ 2.
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 2).unwrap();
    let ball = pb.add_second_order_cone("ball", 3).unwrap();
    pb.add_rhs(ball, 0, 1.0).unwrap();
    pb.add_coefficient(ball, 1, x, 0, -1.0).unwrap();
    pb.add_coefficient(ball, 2, x, 1, -1.0).unwrap();
    let lower = pb.add_nonnegatives("lower", 1).unwrap();
    pb.add_row(lower, 0, &[(x, 0, -1.0)], -2.0).unwrap();
    let sol = solve(&pb.build().unwrap(), &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::PrimalInfeasible);
}

#[test]
fn unbounded_lp_is_dual_infeasible_with_a_certificate() {
    // Minimise −x subject to x ≥ 0.
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 1).unwrap();
    pb.add_linear(x, 0, -1.0).unwrap();
    let rows = pb.add_nonnegatives("sign", 1).unwrap();
    pb.add_coefficient(rows, 0, x, 0, -1.0).unwrap();
    let sol = solve(&pb.build().unwrap(), &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::DualInfeasible);
    assert!(sol.status.is_infeasible());
    // Certificate: a ray x > 0 along which cᵀx < 0 and −Ax = x ≥ 0 stays feasible.
    assert!(sol.x[0] > 0.0);
}

#[test]
fn iteration_limit_is_a_status() {
    let (problem, _, _) = lp();
    let settings = Settings::builder().max_iter(1).build().unwrap();
    let sol = solve(&problem, &settings).unwrap();
    assert_eq!(sol.status, SolveStatus::MaxIterations);
    assert_eq!(sol.iterations, 1);
}

#[test]
fn time_limit_is_a_status() {
    let (problem, _, _) = lp();
    let settings = Settings::builder().max_time(Some(1e-12)).build().unwrap();
    let sol = solve(&problem, &settings).unwrap();
    assert_eq!(sol.status, SolveStatus::MaxTime);
}

#[test]
fn block_slices_are_the_blocks_ranges() {
    // Two variable blocks, two constraint blocks: minimise ½(u² + v₀² + v₁²) subject to
    // u = 1 (block `fix`) and v₀ + v₁ ≥ 4 (block `floor`, −v₀ − v₁ ≤ −4): u = 1, v = (2, 2).
    let mut pb = ProblemBuilder::new();
    let u = pb.add_variables("u", 1).unwrap();
    let v = pb.add_variables("v", 2).unwrap();
    pb.add_quadratic(u, 0, u, 0, 1.0).unwrap();
    pb.add_quadratic_dense(v, &[0, 1], &[1.0, 0.0, 0.0, 1.0])
        .unwrap();
    let fix = pb.add_equalities("fix", 1).unwrap();
    pb.add_row(fix, 0, &[(u, 0, 1.0)], 1.0).unwrap();
    let floor = pb.add_nonnegatives("floor", 1).unwrap();
    pb.add_row(floor, 0, &[(v, 0, -1.0), (v, 1, -1.0)], -4.0)
        .unwrap();
    let ball = pb.add_second_order_cones("ball", 3, 2).unwrap();
    pb.add_rhs_block(ball, &[10.0, 0.0, 0.0, 10.0, 0.0, 0.0])
        .unwrap();
    pb.add_coefficient(ball, 1, v, 0, 1.0).unwrap();
    let problem = pb.build().unwrap();
    let counts = problem.counts();
    assert_eq!(
        counts,
        talus_conic::ProblemCounts {
            variables: 3,
            rows: 8,
            zero_rows: 1,
            nonnegative_rows: 1,
            second_order_cones: 2,
            second_order_rows: 6,
            a_nnz: 4,
            p_nnz: 4,
        }
    );
    assert_eq!(ball.range(), 2..8);
    assert_eq!(
        ball.kind(),
        talus_conic::ConeKind::SecondOrder { dim: 3, count: 2 }
    );
    assert_eq!(problem.var_block("v"), Some(v));
    assert_eq!(problem.con_block("floor"), Some(floor));
    assert_eq!(problem.con_block_name(fix), Some("fix"));
    assert_eq!(problem.var_blocks().collect::<Vec<_>>(), vec![u, v]);
    assert_eq!(v.range(), 1..3);
    assert_eq!(floor.range(), 1..2);
    let sol = solve(&problem, &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert_eq!(sol.primal(v), &sol.x[1..3]);
    assert_close(sol.primal(u), &[1.0], ACC, "u");
    assert_close(sol.primal(v), &[2.0, 2.0], ACC, "v");
    // z = −∂f*/∂b: f*(b_fix) = ½b², so z_fix = −1; f*(b_floor) = b²/4, so z_floor = 2.
    assert_close(sol.dual(fix), &[-1.0], ACC, "z_fix");
    assert_close(sol.dual(floor), &[2.0], ACC, "z_floor");
}

#[test]
fn repeated_solves_are_bitwise_identical() {
    let points_problem = || {
        let (problem, _, _) = coupled_qp(2, 1.0);
        problem
    };
    let a = solve(&points_problem(), &Settings::default()).unwrap();
    let b = solve(&points_problem(), &Settings::default()).unwrap();
    assert_eq!(a.x, b.x);
    assert_eq!(a.z, b.z);
    assert_eq!(a.iterations, b.iterations);
}

#[test]
fn resolve_with_new_values_matches_a_fresh_solve() {
    let (first, x, _) = coupled_qp(0, 1.0);
    let mut solver = Solver::new(&first, &Settings::default()).unwrap();
    let sol1 = solver.solve();
    assert_eq!(sol1.status, SolveStatus::Solved);
    assert_close(sol1.primal(x), &[0.2, 0.8], ACC, "x before update");

    // Same structure, new P and b: P = [[2, 0], [0, 2]] (dense, zeros kept), b = 3.
    let mut pb = ProblemBuilder::new();
    let x2 = pb.add_variables("x", 2).unwrap();
    pb.add_quadratic_dense(x2, &[0, 1], &[2.0, 0.0, 0.0, 2.0])
        .unwrap();
    pb.add_linear_block(x2, &[-1.0, -2.0]).unwrap();
    let eq = pb.add_equalities("sum", 1).unwrap();
    pb.add_row(eq, 0, &[(x2, 0, 1.0), (x2, 1, 1.0)], 3.0)
        .unwrap();
    let second = pb.build().unwrap();
    assert!(first.same_structure(&second));
    solver.update(&second).unwrap();
    let updated = solver.solve();
    let fresh = solve(&second, &Settings::default()).unwrap();
    assert_eq!(updated.status, SolveStatus::Solved);
    // KKT: 2x₀ − 1 + z = 0, 2x₁ − 2 + z = 0, x₀ + x₁ = 3 → x = (5/4, 7/4), z = −3/2.
    assert_close(updated.primal(x2), &[1.25, 1.75], ACC, "x after update");
    assert_close(updated.dual(eq), &[-1.5], ACC, "z after update");
    assert_close(&updated.x, &fresh.x, 1e-8, "updated vs fresh");
}

#[test]
fn update_with_another_structure_is_an_error() {
    let (first, _, _) = coupled_qp(0, 1.0);
    let mut solver = Solver::new(&first, &Settings::default()).unwrap();
    let (lp_problem, _, _) = lp();
    let err = solver.update(&lp_problem).unwrap_err();
    assert!(matches!(err, ConicError::StructureChanged(_)), "{err}");
    // Same blocks, one more entry in A.
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 2).unwrap();
    pb.add_quadratic_dense(x, &[0, 1], &[4.0, 1.0, 1.0, 3.0])
        .unwrap();
    let eq = pb.add_equalities("sum", 1).unwrap();
    pb.add_row(eq, 0, &[(x, 0, 1.0)], 1.0).unwrap();
    let other = pb.build().unwrap();
    assert!(!first.same_structure(&other));
    let err = solver.update(&other).unwrap_err();
    assert!(err.to_string().contains("sparsity pattern of A"), "{err}");
}

#[test]
fn solver_and_results_can_move_across_threads() {
    fn send<T: Send>() {}
    fn send_sync<T: Send + Sync>() {}
    send::<Solver>();
    send_sync::<Problem>();
    send_sync::<talus_conic::Solution>();
}

#[test]
fn times_split_setup_from_iterations() {
    let (problem, _, _) = coupled_qp(0, 1.0);
    let mut solver = Solver::new(&problem, &Settings::default()).unwrap();
    let first = solver.solve();
    assert!(first.setup_time.is_finite() && first.setup_time > 0.0);
    assert!(first.solve_time.is_finite() && first.solve_time > 0.0);
    // A second solve without an update has no setup of its own.
    let second = solver.solve();
    assert_eq!(second.setup_time, 0.0);
    assert_eq!(second.x, first.x);
    solver.update(&problem).unwrap();
    assert!(solver.solve().setup_time > 0.0);
}

/// No constraint rows at all: minimise ½xᵀPx + cᵀx unconstrained, x = −P⁻¹c.
/// With P = [[4, 1], [1, 3]] and c = (−1, −2): x = (1/11)(3·1 − 2, −1 + 4·2) = (1/11, 7/11).
#[test]
fn unconstrained_qp_without_rows() {
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 2).unwrap();
    pb.add_quadratic_dense(x, &[0, 1], &[4.0, 1.0, 1.0, 3.0])
        .unwrap();
    pb.add_linear_block(x, &[-1.0, -2.0]).unwrap();
    let problem = pb.build().unwrap();
    assert_eq!(problem.num_rows(), 0);
    let sol = solve(&problem, &Settings::default()).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    assert_close(sol.primal(x), &[1.0 / 11.0, 7.0 / 11.0], ACC, "x");
    assert!(
        (sol.objective + 15.0 / 22.0).abs() <= ACC,
        "f = {}",
        sol.objective
    );
}
