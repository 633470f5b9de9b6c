//! # talus-material
//!
//! The constitutive layer of talus: plane-strain elasticity, Mohr-Coulomb strength as rows
//! of a second-order cone, and the weathering models that lower cohesion over time. It
//! depends on no other talus crate; `talus-pfem` uses it to assemble each step's conic
//! program (paper program A5), and `talus-scenarios` reads its parameter types from scene
//! files.
//!
//! There is no return mapping here: in the N-PFEM the conic solver projects stresses onto
//! the yield cone. This crate supplies the ingredients, as pure functions of small arrays:
//!
//! - [`ElasticParams`]: the compliance C of the paper's eq. (6), the stiffness D = C⁻¹, and
//!   C^½ / its Cholesky factor for the rotated-cone form of the appendix (eq. A7).
//! - [`MohrCoulombParams`]: the yield function F(σ), the cone rows (A, b) with
//!   `s = b − Aσ ∈ SOC(3)` ([`mohr_coulomb_cone_rows`]), and the Davis reduced strength
//!   for non-associated flow ([`MohrCoulombParams::davis_reduced`]).
//! - [`UniformWeathering`] (paper section 5) and [`WeatheringFront`] (section 6,
//!   eqs. 21-22): weathered cohesion by decrement count or by depth and real time.
//! - [`MaterialParams`]: density, elasticity and optional strength together.
//!
//! ## Conventions
//!
//! Plane strain, tension positive. Stress σ = (σxx, σyy, τxy) and strain
//! ε = (εxx, εyy, γxy) with engineering shear strain γxy = 2εxy; 3×3 matrices are
//! row-major [`Mat3`]. SI units: Pa, kg/m³, m, s. Angles are in degrees in files and
//! constructors (`friction_deg`), with radian accessors.
//!
//! Every parameter type validates on construction and on deserialization (serde, any
//! format), and an invalid value is a [`MaterialError`] naming the file field:
//!
//! ```
//! use talus_material::{ElasticParams, MohrCoulombParams};
//!
//! let err = ElasticParams::new(1.0e8, 0.5).unwrap_err();
//! assert_eq!(err.to_string(), "poisson must satisfy 0 ≤ ν < 0.5, got 0.5");
//!
//! let mc = MohrCoulombParams::new(500.0e3, 34.0, 0.0)?;
//! assert!(mc.yield_function([-1.0e5, -2.0e5, 0.0]) < 0.0);
//! # Ok::<(), talus_material::MaterialError>(())
//! ```

mod elastic;
mod error;
mod material;
mod mohr_coulomb;
mod weathering;

pub use elastic::{ElasticParams, Mat3};
pub use error::MaterialError;
pub use material::MaterialParams;
pub use mohr_coulomb::{
    MohrCoulombParams, apex_mean_stress, davis_factor, fixed_pressure_cone_rows,
    mohr_coulomb_cone_rows, mohr_coulomb_cone_slack, mohr_coulomb_yield,
};
pub use weathering::{SECONDS_PER_YEAR, UniformWeathering, WeatheringFront, WeatheringParams};
