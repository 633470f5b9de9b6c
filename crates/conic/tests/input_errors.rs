//! Every kind of bad input is an error naming what is wrong, and a failing call adds
//! nothing.

use talus_conic::{ConicError, KktSolver, ProblemBuilder, Settings, SettingsBuilder, solve};

/// A builder with variables `x` (3) and `y` (2), equality block `eq` (2 rows) and
/// nonnegative block `nn` (1 row).
fn setup() -> (
    ProblemBuilder,
    talus_conic::VarBlock,
    talus_conic::VarBlock,
    talus_conic::ConBlock,
    talus_conic::ConBlock,
) {
    let mut pb = ProblemBuilder::new();
    let x = pb.add_variables("x", 3).unwrap();
    let y = pb.add_variables("y", 2).unwrap();
    let eq = pb.add_equalities("eq", 2).unwrap();
    let nn = pb.add_nonnegatives("nn", 1).unwrap();
    (pb, x, y, eq, nn)
}

fn message(err: &ConicError) -> String {
    err.to_string()
}

#[test]
fn empty_variable_block() {
    let err = ProblemBuilder::new()
        .add_variables("stress", 0)
        .unwrap_err();
    assert!(matches!(&err, ConicError::BadBlock { block, .. } if block == "stress"));
    assert!(message(&err).contains("stress"));
}

#[test]
fn empty_equality_block() {
    let err = ProblemBuilder::new()
        .add_equalities("equilibrium", 0)
        .unwrap_err();
    assert!(matches!(&err, ConicError::BadBlock { block, .. } if block == "equilibrium"));
    assert!(message(&err).contains("dimension ≥ 1"), "{err}");
}

#[test]
fn empty_nonnegative_block() {
    let err = ProblemBuilder::new()
        .add_nonnegatives("gap", 0)
        .unwrap_err();
    assert!(matches!(&err, ConicError::BadBlock { block, .. } if block == "gap"));
}

#[test]
fn second_order_cone_of_dimension_below_two() {
    for dim in [0, 1] {
        let err = ProblemBuilder::new()
            .add_second_order_cones("yield", dim, 4)
            .unwrap_err();
        assert!(matches!(&err, ConicError::BadBlock { block, .. } if block == "yield"));
        assert!(message(&err).contains(&format!("got {dim}")), "{err}");
    }
    assert!(
        ProblemBuilder::new()
            .add_second_order_cone("one", 1)
            .is_err()
    );
}

#[test]
fn second_order_block_without_cones() {
    let err = ProblemBuilder::new()
        .add_second_order_cones("yield", 3, 0)
        .unwrap_err();
    assert!(matches!(&err, ConicError::BadBlock { block, .. } if block == "yield"));
}

#[test]
fn second_order_block_whose_row_count_overflows() {
    let err = ProblemBuilder::new()
        .add_second_order_cones("huge", 2, usize::MAX)
        .unwrap_err();
    assert!(message(&err).contains("overflow"), "{err}");
}

#[test]
fn duplicate_block_names() {
    let (mut pb, ..) = setup();
    let err = pb.add_variables("x", 1).unwrap_err();
    assert!(matches!(&err, ConicError::DuplicateName { kind: "variable", name } if name == "x"));
    let err = pb.add_second_order_cones("eq", 3, 1).unwrap_err();
    assert!(matches!(&err, ConicError::DuplicateName { kind: "constraint", name } if name == "eq"));
    // A variable block and a constraint block may share a name.
    assert!(pb.add_equalities("x", 1).is_ok());
}

#[test]
fn handle_from_another_builder() {
    let (mut pb, ..) = setup();
    let mut other = ProblemBuilder::new();
    let foreign_v = other.add_variables("v", 7).unwrap();
    let _ = other.add_variables("w", 1).unwrap();
    let foreign_w = other.add_variables("w2", 1).unwrap();
    let foreign_c = other.add_second_order_cones("k", 3, 1).unwrap();
    let err = pb.add_linear(foreign_v, 0, 1.0).unwrap_err();
    assert!(matches!(
        err,
        ConicError::ForeignHandle {
            kind: "variable",
            id: 0
        }
    ));
    let err = pb.add_linear(foreign_w, 0, 1.0).unwrap_err();
    assert!(matches!(
        err,
        ConicError::ForeignHandle {
            kind: "variable",
            id: 2
        }
    ));
    let err = pb.add_rhs(foreign_c, 0, 1.0).unwrap_err();
    assert!(matches!(
        err,
        ConicError::ForeignHandle {
            kind: "constraint",
            ..
        }
    ));
}

#[test]
fn variable_index_out_of_range() {
    let (mut pb, x, y, eq, _) = setup();
    let err = pb.add_linear(x, 3, 1.0).unwrap_err();
    assert!(matches!(
        &err,
        ConicError::IndexOutOfRange { what: "variable", block, index: 3, len: 3 } if block == "x"
    ));
    assert!(pb.add_coefficient(eq, 0, y, 2, 1.0).is_err());
    assert!(pb.add_quadratic(x, 0, y, 5, 1.0).is_err());
    assert!(pb.add_quadratic_pair(y, 9, x, 0, 1.0).is_err());
    assert!(pb.add_quadratic_dense(x, &[0, 3], &[1.0; 4]).is_err());
    assert!(pb.add_row(eq, 0, &[(x, 0, 1.0), (y, 2, 1.0)], 0.0).is_err());
}

#[test]
fn row_index_out_of_range() {
    let (mut pb, x, _, eq, nn) = setup();
    let err = pb.add_coefficient(eq, 2, x, 0, 1.0).unwrap_err();
    assert!(matches!(
        &err,
        ConicError::IndexOutOfRange { what: "row", block, index: 2, len: 2 } if block == "eq"
    ));
    assert!(message(&err).contains("row index 2"), "{err}");
    assert!(pb.add_rhs(nn, 1, 0.0).is_err());
    assert!(pb.add_row(nn, 1, &[], 0.0).is_err());
}

#[test]
fn slice_length_mismatches() {
    let (mut pb, x, _, eq, _) = setup();
    let err = pb.add_linear_block(x, &[1.0, 2.0]).unwrap_err();
    assert!(matches!(
        err,
        ConicError::DimensionMismatch {
            expected: 3,
            got: 2,
            ..
        }
    ));
    assert!(message(&err).contains("`x`"), "{err}");
    let err = pb.add_rhs_block(eq, &[1.0, 2.0, 3.0]).unwrap_err();
    assert!(matches!(
        err,
        ConicError::DimensionMismatch {
            expected: 2,
            got: 3,
            ..
        }
    ));
    let err = pb.add_quadratic_dense(x, &[0, 1], &[1.0; 3]).unwrap_err();
    assert!(matches!(
        err,
        ConicError::DimensionMismatch {
            expected: 4,
            got: 3,
            ..
        }
    ));
}

#[test]
fn non_finite_quadratic_entries() {
    let (mut pb, x, y, ..) = setup();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let err = pb.add_quadratic(x, 1, y, 0, bad).unwrap_err();
        assert!(
            matches!(err, ConicError::NonFinite { what: "P", .. }),
            "{err}"
        );
        assert!(message(&err).contains("variable 1 of `x`"), "{err}");
        assert!(pb.add_quadratic_pair(x, 0, x, 0, bad).is_err());
        let mut block = [1.0, 0.0, 0.0, 1.0];
        block[2] = bad;
        assert!(pb.add_quadratic_dense(y, &[0, 1], &block).is_err());
    }
}

#[test]
fn non_finite_linear_cost() {
    let (mut pb, x, ..) = setup();
    let err = pb.add_linear(x, 2, f64::INFINITY).unwrap_err();
    assert!(matches!(err, ConicError::NonFinite { what: "c", .. }));
    let err = pb.add_linear_block(x, &[0.0, f64::NAN, 0.0]).unwrap_err();
    assert!(message(&err).contains("variable 1 of `x`"), "{err}");
}

#[test]
fn non_finite_constraint_coefficient() {
    let (mut pb, x, y, eq, _) = setup();
    let err = pb.add_coefficient(eq, 1, y, 0, f64::NAN).unwrap_err();
    assert!(matches!(err, ConicError::NonFinite { what: "A", .. }));
    assert!(
        message(&err).contains("row 1 of `eq`, variable 0 of `y`"),
        "{err}"
    );
    assert!(
        pb.add_row(eq, 0, &[(x, 0, 1.0), (x, 1, f64::INFINITY)], 0.0)
            .is_err()
    );
}

#[test]
fn non_finite_right_hand_side() {
    let (mut pb, x, _, eq, nn) = setup();
    let err = pb.add_rhs(nn, 0, f64::INFINITY).unwrap_err();
    assert!(matches!(err, ConicError::NonFinite { what: "b", .. }));
    assert!(message(&err).contains("row 0 of `nn`"), "{err}");
    assert!(pb.add_rhs_block(eq, &[0.0, f64::NAN]).is_err());
    assert!(
        pb.add_row(eq, 1, &[(x, 0, 1.0)], f64::NEG_INFINITY)
            .is_err()
    );
}

#[test]
fn a_failing_call_adds_nothing() {
    let (mut pb, x, y, eq, _) = setup();
    pb.add_row(eq, 0, &[(x, 0, 1.0)], 1.0).unwrap();
    let (a, p) = (pb.num_a_entries(), pb.num_p_entries());
    // The last term is bad: none of the row is added, nor its right-hand side.
    assert!(pb.add_row(eq, 1, &[(x, 1, 1.0), (y, 9, 1.0)], 5.0).is_err());
    assert!(
        pb.add_quadratic_dense(x, &[0, 1], &[1.0, 0.0, 0.0, f64::NAN])
            .is_err()
    );
    assert!(pb.add_linear_block(x, &[1.0, f64::NAN, 1.0]).is_err());
    assert!(pb.add_rhs_block(eq, &[1.0, f64::NAN]).is_err());
    assert_eq!((pb.num_a_entries(), pb.num_p_entries()), (a, p));
    pb.add_quadratic_dense(
        x,
        &[0, 1, 2],
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    )
    .unwrap();
    pb.add_quadratic_dense(y, &[0, 1], &[1.0, 0.0, 0.0, 1.0])
        .unwrap();
    let problem = pb.build().unwrap();
    assert_eq!(problem.b(), &[1.0, 0.0, 0.0]);
    assert_eq!(problem.c(), &[0.0; 5]);
}

#[test]
fn non_symmetric_quadratic() {
    let (mut pb, x, y, ..) = setup();
    // P[x1][y0] = 2 but P[y0][x1] = 1.5: global indices 1 and 3.
    pb.add_quadratic(x, 1, y, 0, 2.0).unwrap();
    pb.add_quadratic(y, 0, x, 1, 1.5).unwrap();
    let err = pb.build().unwrap_err();
    assert!(
        matches!(
            err,
            ConicError::NotSymmetric {
                row: 1,
                col: 3,
                upper: 2.0,
                lower: 1.5
            }
        ),
        "{err}"
    );
}

#[test]
fn upper_triangle_only_is_not_symmetric() {
    let (mut pb, x, ..) = setup();
    pb.add_quadratic(x, 0, x, 0, 1.0).unwrap();
    pb.add_quadratic(x, 0, x, 2, 0.5).unwrap();
    let err = pb.build().unwrap_err();
    assert!(message(&err).contains("add_quadratic_pair"), "{err}");
}

#[test]
fn no_variables() {
    let err = ProblemBuilder::new().build().unwrap_err();
    assert!(matches!(err, ConicError::NoVariables));
}

#[test]
fn default_settings_are_valid_and_as_documented() {
    let s = Settings::default();
    assert_eq!(s, SettingsBuilder::new().build().unwrap());
    s.validate().unwrap();
    assert_eq!(
        (
            s.tol_gap_abs,
            s.tol_gap_rel,
            s.tol_feas,
            s.tol_infeas_abs,
            s.tol_infeas_rel
        ),
        (1e-9, 1e-9, 1e-8, 1e-8, 1e-8)
    );
    assert_eq!(
        (s.backend, s.ordering),
        (
            talus_conic::Backend::Structured,
            talus_conic::SolveOrdering::Amd
        )
    );
    assert_eq!((s.max_iter, s.max_time, s.verbose), (200, None, false));
    assert_eq!(
        (s.threads, s.equilibrate, s.iterative_refinement),
        (1, true, false)
    );
    assert_eq!(s.kkt_solver, KktSolver::DEFAULT);
    assert!(s.kkt_solver.is_available());
}

#[test]
fn each_bad_tolerance_is_named() {
    type Set = fn(SettingsBuilder, f64) -> SettingsBuilder;
    let setters: [(&str, Set); 5] = [
        ("tol_gap_abs", SettingsBuilder::tol_gap_abs),
        ("tol_gap_rel", SettingsBuilder::tol_gap_rel),
        ("tol_feas", SettingsBuilder::tol_feas),
        ("tol_infeas_abs", SettingsBuilder::tol_infeas_abs),
        ("tol_infeas_rel", SettingsBuilder::tol_infeas_rel),
    ];
    for (name, set) in setters {
        for bad in [0.0, -1e-8, f64::NAN, f64::INFINITY] {
            let err = set(Settings::builder(), bad).build().unwrap_err();
            assert!(
                matches!(err, ConicError::BadSetting { name: n, .. } if n == name),
                "{name} = {bad}: {err}"
            );
        }
        assert!(set(Settings::builder(), 1e-6).build().is_ok());
    }
}

#[test]
fn zero_iterations_is_a_bad_setting() {
    let err = Settings::builder().max_iter(0).build().unwrap_err();
    assert!(matches!(
        err,
        ConicError::BadSetting {
            name: "max_iter",
            ..
        }
    ));
}

#[test]
fn bad_time_limits_are_named() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = Settings::builder().max_time(Some(bad)).build().unwrap_err();
        assert!(
            matches!(
                err,
                ConicError::BadSetting {
                    name: "max_time",
                    ..
                }
            ),
            "{bad}"
        );
    }
    assert!(Settings::builder().max_time(Some(2.5)).build().is_ok());
}

#[test]
fn solve_revalidates_settings_made_by_hand() {
    let (mut pb, x, ..) = setup();
    pb.add_quadratic(x, 0, x, 0, 1.0).unwrap();
    let problem = pb.build().unwrap();
    let settings = Settings {
        tol_feas: -1.0,
        ..Settings::default()
    };
    let err = solve(&problem, &settings).unwrap_err();
    assert!(matches!(
        err,
        ConicError::BadSetting {
            name: "tol_feas",
            ..
        }
    ));
    assert!(message(&err).contains("tol_feas"));
}

#[test]
fn settings_read_from_a_file_fill_defaults_and_reject_unknown_fields() {
    let s: Settings = serde_json::from_str(r#"{"kkt_solver": "qdldl", "max_iter": 50}"#).unwrap();
    assert_eq!(s.kkt_solver, KktSolver::Qdldl);
    assert_eq!(s.max_iter, 50);
    assert_eq!(s.tol_feas, Settings::default().tol_feas);
    assert!(serde_json::from_str::<Settings>(r#"{"max_iters": 50}"#).is_err());
    // Values are checked when used.
    let s: Settings = serde_json::from_str(r#"{"tol_gap_abs": 0.0}"#).unwrap();
    assert!(matches!(
        s.validate(),
        Err(ConicError::BadSetting {
            name: "tol_gap_abs",
            ..
        })
    ));
}
