//! # talus-conic
//!
//! A second-order cone program (SOCP) builder and two interior-point solvers for it: a
//! structured method on the Newton system reduced to the equality rows (the default,
//! `structured`) and the Clarabel solver ([`Backend`]).
//!
//! ## Where it sits
//!
//! talus simulates cliff recession with the nodal-integration particle finite element
//! method; every time step is one SOCP (the paper's eq. A5). This crate is the bottom layer
//! that states and solves such programs. It depends on no other talus crate and knows
//! nothing of soil, particles or stresses: `talus-pfem` assembles the step program with it,
//! and anyone may use it alone for any SOCP.
//!
//! ## The program
//!
//! Clarabel's standard form, used unchanged:
//!
//! ```text
//! minimise    ½ xᵀ P x + cᵀ x
//! subject to  A x + s = b,     s ∈ K = K₁ × K₂ × … × K_p
//! ```
//!
//! with optimality (KKT) conditions `P x + c + Aᵀ z = 0`, `s ∈ K`, `z ∈ K*`, `sᵀ z = 0`.
//! The cones are the zero cone (equalities `A x = b`), the nonnegative orthant (`A x ≤ b`)
//! and second-order cones `{(t, u) : t ≥ ‖u‖₂}` (the paper's quadratic cone, eq. A2); the
//! quadratic objective is passed to Clarabel directly, so the rotated cones of the paper's
//! eqs. A6-A7 are not needed.
//!
//! **Dual sign.** `z = −∂f*/∂b`: the dual of an equality row is minus the sensitivity of the
//! optimal objective to that row's right-hand side. Minimise `½x²` subject to `x = b`: then
//! `x = b` and `z = −b`. Pinned by a test.
//!
//! ## Use
//!
//! 1. [`ProblemBuilder`]: declare named variable blocks ([`VarBlock`] handles) and
//!    constraint blocks of one cone kind each ([`ConBlock`] handles; `k` second-order cones
//!    of one dimension in one call), then add entries of `P`, `c`, `A`, `b` by block-local
//!    indices. Everything sums; every call checks its input.
//! 2. [`ProblemBuilder::build`] assembles `P` and `A` in compressed sparse column form in
//!    `O(nnz + n + m)` time (columns of bounded length; `O(nnz log nnz)` at worst) into a
//!    [`Problem`].
//! 3. [`solve`] (or a [`Solver`], which can re-solve with new values of the same
//!    structure) with [`Settings`] returns a [`Solution`]: a [`SolveStatus`], `x`, `z`, `s`, the
//!    objective, iterations and times; [`Solution::primal`] and [`Solution::dual`] slice
//!    them by block.
//!
//! ```
//! use talus_conic::{ProblemBuilder, Settings, SolveStatus, solve};
//!
//! // Minimise x + y subject to ‖(x, y)‖ ≤ 1: the optimum is −(1, 1)/√2.
//! let mut pb = ProblemBuilder::new();
//! let x = pb.add_variables("x", 2)?;
//! pb.add_linear_block(x, &[1.0, 1.0])?;
//! let ball = pb.add_second_order_cone("ball", 3)?;
//! pb.add_rhs(ball, 0, 1.0)?; // s₀ = 1
//! pb.add_coefficient(ball, 1, x, 0, -1.0)?; // s₁ = x
//! pb.add_coefficient(ball, 2, x, 1, -1.0)?; // s₂ = y
//! let sol = solve(&pb.build()?, &Settings::default())?;
//! assert_eq!(sol.status, SolveStatus::Solved);
//! assert!((sol.primal(x)[0] + 0.5f64.sqrt()).abs() < 1e-7);
//! # Ok::<(), talus_conic::ConicError>(())
//! ```
//!
//! ## Errors and statuses
//!
//! Bad input (a wrong length, an index out of range, a NaN or infinity anywhere, a
//! non-symmetric `P`, an empty block, a second-order cone of dimension below 2, a bad
//! setting) is a [`ConicError`] naming what is wrong. An infeasible or unbounded program is
//! not an error but a [`SolveStatus`].
//!
//! ## Backends
//!
//! [`Settings::backend`] chooses the implementation: [`Backend::Structured`] (the default)
//! runs Clarabel's algorithm on the Newton system reduced block by block to the equality rows
//! (`structured/`, docs/solver.md), for programs with small blocks of variables that only the
//! equality rows couple, as finite-element step programs have; a program without that
//! structure, and a structured solve that does not end as solved or certified, is solved
//! again by [`Backend::Clarabel`], Clarabel on the whole KKT system ([`Solution::fallback`]).
//!
//! ## Features
//!
//! `faer-sparse` (default): offers [`KktSolver::Faer`], faer's sparse LDLᵀ, and makes it
//! Clarabel's default. Without it only Clarabel's QDLDL is available.

mod builder;
pub mod capture;
mod csc;
mod error;
mod problem;
mod settings;
mod solve;
mod structured;

pub use builder::{ConBlock, ConeKind, ProblemBuilder, VarBlock};
pub use error::ConicError;
pub use problem::{CscRef, Problem, ProblemCounts};
pub use settings::{Backend, KktSolver, Settings, SettingsBuilder, SolveOrdering};
pub use solve::{Solution, SolveStatus, Solver, Start, StartUse, solve, solve_from};
