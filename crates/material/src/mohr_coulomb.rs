//! Mohr-Coulomb strength in plane strain: the yield function, its second-order-cone rows for
//! a conic solver, and the Davis reduced strength for non-associated flow.
//!
//! With σ = (σxx, σyy, τxy), tension positive, the plane-strain Mohr-Coulomb criterion is
//!
//! ```text
//! F(σ) = √((σxx − σyy)² + (2τxy)²) + (σxx + σyy) sin φ − 2c cos φ ≤ 0
//! ```
//!
//! (the constraint F(σ) ≤ 0 of the paper's programs (5), (17) and (A5)). It is the
//! second-order cone (appendix eq. A2) of s = b − Aσ with
//!
//! ```text
//! A = [[sin φ, sin φ, 0], [−1, 1, 0], [0, 0, −2]],   b = (2c cos φ, 0, 0),
//! s = (2c cos φ − (σxx + σyy) sin φ,  σxx − σyy,  2τxy) ∈ SOC(3) = {s₁ ≥ ‖(s₂, s₃)‖},
//! ```
//!
//! so that F(σ) = ‖(s₂, s₃)‖ − s₁ identically.

use crate::elastic::Mat3;
use crate::error::{MaterialError, require};

/// Validated Mohr-Coulomb strength parameters.
///
/// Invariants: cohesion `0 ≤ c < ∞` (Pa), friction angle `0 ≤ φ < 90°`, dilation angle
/// `0 ≤ ψ ≤ φ`. Angles are given in degrees (as in files) and kept in both degrees and
/// radians, with sin φ and cos φ cached for the per-node kernels.
///
/// In files (TOML, JSON):
///
/// ```toml
/// cohesion = 500.0e3   # Pa
/// friction_deg = 34.0
/// dilation_deg = 0.0
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "MohrCoulombParamsRaw", into = "MohrCoulombParamsRaw")
)]
pub struct MohrCoulombParams {
    cohesion: f64,
    friction_deg: f64,
    dilation_deg: f64,
    friction: f64,
    dilation: f64,
    sin_phi: f64,
    cos_phi: f64,
}

/// The file form of [`MohrCoulombParams`], before validation.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
struct MohrCoulombParamsRaw {
    cohesion: f64,
    friction_deg: f64,
    dilation_deg: f64,
}

impl TryFrom<MohrCoulombParamsRaw> for MohrCoulombParams {
    type Error = MaterialError;
    fn try_from(raw: MohrCoulombParamsRaw) -> Result<Self, Self::Error> {
        Self::new(raw.cohesion, raw.friction_deg, raw.dilation_deg)
    }
}

impl From<MohrCoulombParams> for MohrCoulombParamsRaw {
    fn from(p: MohrCoulombParams) -> Self {
        Self {
            cohesion: p.cohesion,
            friction_deg: p.friction_deg,
            dilation_deg: p.dilation_deg,
        }
    }
}

impl MohrCoulombParams {
    /// Validates cohesion `cohesion` (c, Pa), friction angle `friction_deg` (φ, degrees) and
    /// dilation angle `dilation_deg` (ψ, degrees).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `cohesion` unless `0 ≤ c < ∞`, `friction_deg`
    /// unless `0 ≤ φ < 90`, `dilation_deg` unless ψ is finite and `≥ 0`;
    /// [`MaterialError::DilationExceedsFriction`] if ψ > φ. NaN fails every check.
    pub fn new(cohesion: f64, friction_deg: f64, dilation_deg: f64) -> Result<Self, MaterialError> {
        let cohesion = require(cohesion, "cohesion", "0 ≤ c < ∞", |c| c >= 0.0)?;
        let friction_deg = require(friction_deg, "friction_deg", "0 ≤ φ < 90", |phi| {
            (0.0..90.0).contains(&phi)
        })?;
        let dilation_deg = require(dilation_deg, "dilation_deg", "0 ≤ ψ ≤ φ", |psi| {
            psi >= 0.0
        })?;
        if dilation_deg > friction_deg {
            return Err(MaterialError::DilationExceedsFriction {
                dilation_deg,
                friction_deg,
            });
        }
        Ok(Self::from_parts(
            cohesion,
            friction_deg,
            friction_deg.to_radians(),
            dilation_deg,
            dilation_deg.to_radians(),
        ))
    }

    /// Builds from already validated parts (both units given, so that degrees read back as
    /// written).
    fn from_parts(
        cohesion: f64,
        friction_deg: f64,
        friction: f64,
        dilation_deg: f64,
        dilation: f64,
    ) -> Self {
        let (sin_phi, cos_phi) = friction.sin_cos();
        Self {
            cohesion,
            friction_deg,
            dilation_deg,
            friction,
            dilation,
            sin_phi,
            cos_phi,
        }
    }

    /// The same friction and dilation with another cohesion (e.g. a weathered one).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `cohesion` unless `0 ≤ c < ∞`.
    pub fn with_cohesion(&self, cohesion: f64) -> Result<Self, MaterialError> {
        let cohesion = require(cohesion, "cohesion", "0 ≤ c < ∞", |c| c >= 0.0)?;
        Ok(Self { cohesion, ..*self })
    }

    /// Cohesion c (Pa).
    pub fn cohesion(&self) -> f64 {
        self.cohesion
    }

    /// Friction angle φ in degrees.
    pub fn friction_deg(&self) -> f64 {
        self.friction_deg
    }

    /// Friction angle φ in radians.
    pub fn friction_rad(&self) -> f64 {
        self.friction
    }

    /// Dilation angle ψ in degrees.
    pub fn dilation_deg(&self) -> f64 {
        self.dilation_deg
    }

    /// Dilation angle ψ in radians.
    pub fn dilation_rad(&self) -> f64 {
        self.dilation
    }

    /// sin φ (cached).
    pub fn sin_friction(&self) -> f64 {
        self.sin_phi
    }

    /// cos φ (cached).
    pub fn cos_friction(&self) -> f64 {
        self.cos_phi
    }

    /// Whether the flow rule is associated (ψ = φ), which is what a conic program
    /// represents directly; otherwise use [`davis_reduced`](Self::davis_reduced).
    pub fn is_associated(&self) -> bool {
        self.dilation_deg == self.friction_deg
    }

    /// The yield function F(σ) with this cohesion and friction; see
    /// [`mohr_coulomb_yield`].
    pub fn yield_function(&self, stress: [f64; 3]) -> f64 {
        mohr_coulomb_yield(stress, self.cohesion, self.sin_phi, self.cos_phi)
    }

    /// Evaluates F at every node: `stresses` holds (σxx, σyy, τxy) of node k at
    /// `3k..3k + 3`, `cohesion` the node's cohesion c_k (Pa, e.g. weathered), and `out[k]`
    /// receives F(σ_k) with this friction angle.
    ///
    /// # Errors
    /// [`MaterialError::LengthMismatch`] naming `stresses` unless its length is
    /// 3 × `cohesion.len()`, or naming `out` unless its length is `cohesion.len()`.
    pub fn yield_field(
        &self,
        stresses: &[f64],
        cohesion: &[f64],
        out: &mut [f64],
    ) -> Result<(), MaterialError> {
        let n = cohesion.len();
        if stresses.len() != 3 * n {
            return Err(MaterialError::LengthMismatch {
                name: "stresses",
                expected: 3 * n,
                got: stresses.len(),
            });
        }
        if out.len() != n {
            return Err(MaterialError::LengthMismatch {
                name: "out",
                expected: n,
                got: out.len(),
            });
        }
        for ((f, sigma), &c) in out.iter_mut().zip(stresses.chunks_exact(3)).zip(cohesion) {
            *f = mohr_coulomb_yield(
                [sigma[0], sigma[1], sigma[2]],
                c,
                self.sin_phi,
                self.cos_phi,
            );
        }
        Ok(())
    }

    /// The cone rows (A, b) with this cohesion and friction; see [`mohr_coulomb_cone_rows`].
    pub fn cone_rows(&self) -> (Mat3, [f64; 3]) {
        mohr_coulomb_cone_rows(self.cohesion, self.sin_phi, self.cos_phi)
    }

    /// The cone rows (A, b) with this friction and the given cohesion (Pa), e.g. a node's
    /// weathered cohesion, used as is. With [`davis_reduced`](Self::davis_reduced) params,
    /// pass the reduced cohesion β·c of the node.
    pub fn cone_rows_with_cohesion(&self, cohesion: f64) -> (Mat3, [f64; 3]) {
        mohr_coulomb_cone_rows(cohesion, self.sin_phi, self.cos_phi)
    }

    /// The Davis factor β = cos ψ cos φ / (1 − sin ψ sin φ); see [`davis_factor`].
    pub fn davis_factor(&self) -> f64 {
        davis_factor(self.friction, self.dilation)
    }

    /// The Davis reduced strength for non-associated flow, as associated parameters:
    /// c* = β c, tan φ* = β tan φ, ψ* = φ* (Davis 1968; the method talus uses for ψ < φ).
    ///
    /// For ψ = φ this returns the same strength (β = 1). Because β depends on φ and ψ only,
    /// a weathered cohesion c_k reduces to β c_k: reduce once, then scale each node's
    /// cohesion by [`davis_factor`](Self::davis_factor).
    pub fn davis_reduced(&self) -> Self {
        if self.is_associated() {
            return *self;
        }
        let beta = self.davis_factor();
        let friction = (beta * self.friction.tan()).atan();
        let friction_deg = friction.to_degrees();
        Self::from_parts(
            beta * self.cohesion,
            friction_deg,
            friction,
            friction_deg,
            friction,
        )
    }
}

/// The plane-strain Mohr-Coulomb yield function (Pa), tension positive:
///
/// ```text
/// F(σ) = √((σxx − σyy)² + (2τxy)²) + (σxx + σyy) sin φ − 2c cos φ
/// ```
///
/// F ≤ 0 is admissible, F = 0 on the yield surface. F is the diameter of Mohr's circle
/// minus twice the strength at its centre. A pure function of `stress` = (σxx, σyy, τxy),
/// `cohesion` = c and the cached `sin_phi`, `cos_phi`; NaN in, NaN out.
#[inline]
pub fn mohr_coulomb_yield(stress: [f64; 3], cohesion: f64, sin_phi: f64, cos_phi: f64) -> f64 {
    let [sxx, syy, txy] = stress;
    let (dev, shear) = (sxx - syy, 2.0 * txy);
    // A plain square root rather than `hypot`: stresses in Pa are far from overflow and
    // this runs once per node per step.
    (dev * dev + shear * shear).sqrt() + (sxx + syy) * sin_phi - 2.0 * cohesion * cos_phi
}

/// The Mohr-Coulomb criterion as rows of a conic program in Clarabel's form
/// `s = b − A σ ∈ SOC(3)` (the cone's scalar t = s₁ first, appendix eq. A2):
///
/// ```text
/// A = [[sin φ, sin φ, 0], [−1, 1, 0], [0, 0, −2]]   (row-major, A[row][column])
/// b = (2c cos φ, 0, 0)
/// s = (2c cos φ − (σxx + σyy) sin φ, σxx − σyy, 2τxy)
/// ```
///
/// s ∈ SOC(3) ⇔ F(σ) ≤ 0, and F(σ) = ‖(s₂, s₃)‖ − s₁ ([`mohr_coulomb_yield`]). Multiply
/// both A and b by a node's area or a scale factor as the program needs; the cone is
/// invariant under positive scaling of s.
#[inline]
pub fn mohr_coulomb_cone_rows(cohesion: f64, sin_phi: f64, cos_phi: f64) -> (Mat3, [f64; 3]) {
    (
        [[sin_phi, sin_phi, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, -2.0]],
        [2.0 * cohesion * cos_phi, 0.0, 0.0],
    )
}

/// The cone slack s = b − A σ of [`mohr_coulomb_cone_rows`] for a given stress:
/// (2c cos φ − (σxx + σyy) sin φ, σxx − σyy, 2τxy). The stress is admissible iff
/// s₁ ≥ ‖(s₂, s₃)‖.
#[inline]
pub fn mohr_coulomb_cone_slack(
    stress: [f64; 3],
    cohesion: f64,
    sin_phi: f64,
    cos_phi: f64,
) -> [f64; 3] {
    let [sxx, syy, txy] = stress;
    [
        2.0 * cohesion * cos_phi - (sxx + syy) * sin_phi,
        sxx - syy,
        2.0 * txy,
    ]
}

/// The Mohr-Coulomb criterion for non-associated flow as the rows of a conic program, with
/// the mean stress fixed at an estimate (Krabbenhøft, Karim, Lyamin & Sloan 2012,
/// *Associated computational plasticity schemes for nonassociated frictional materials*):
///
/// ```text
/// A = [[sin ψ, sin ψ, 0], [−1, 1, 0], [0, 0, −2]]
/// b = (2c cos φ − 2σ̂m (sin φ − sin ψ), 0, 0),   σ̂m = min(mean_estimate, c cot φ)
/// s = b − Aσ = (2c cos φ − 2σ̂m (sin φ − sin ψ) − (σxx + σyy) sin ψ, σxx − σyy, 2τxy)
/// ```
///
/// with σm = (σxx + σyy)/2 tension positive. The set s ∈ SOC(3) is a cone of friction angle ψ
/// that meets the Mohr-Coulomb surface (F = 0 of [`mohr_coulomb_yield`]) where σm = σ̂m: the
/// plastic flow of an associated program on it, normal to it, is the flow of the potential
/// G = ‖(σxx − σyy, 2τxy)‖ + (σxx + σyy) sin ψ. Where the solved σm equals its estimate (a
/// fixed point, which the caller iterates to) the stress is on or inside the true yield
/// surface and flows as the non-associated rule says. For ψ = 0 the cone is a cylinder of
/// radius c cos φ − σ̂m sin φ: shear without volume change, and with it the frictional
/// dissipation that the associated cone of a cohesionless material does not have (its
/// dissipation σ : ε̇ᵖ is c cot φ tr ε̇ᵖ, zero for c = 0).
///
/// The estimate is clamped at the apex σm = c cot φ so that the radius at σ̂m is not negative.
/// For φ > 0 the caller adds the apex as a tension cut-off, σxx + σyy ≤ 2c cot φ
/// ([`apex_mean_stress`]), which a cylinder does not have.
#[inline]
pub fn fixed_pressure_cone_rows(
    cohesion: f64,
    sin_phi: f64,
    cos_phi: f64,
    sin_psi: f64,
    mean_estimate: f64,
) -> (Mat3, [f64; 3]) {
    let mean = mean_estimate.min(apex_mean_stress(cohesion, sin_phi, cos_phi));
    (
        [[sin_psi, sin_psi, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, -2.0]],
        [
            2.0 * cohesion * cos_phi - 2.0 * mean * (sin_phi - sin_psi),
            0.0,
            0.0,
        ],
    )
}

/// The mean stress of the Mohr-Coulomb cone's apex, c cot φ (Pa, tension positive): the
/// largest σm = (σxx + σyy)/2 any admissible stress has. Infinite for φ = 0 (Tresca).
#[inline]
pub fn apex_mean_stress(cohesion: f64, sin_phi: f64, cos_phi: f64) -> f64 {
    if sin_phi > 0.0 {
        cohesion * cos_phi / sin_phi
    } else {
        f64::INFINITY
    }
}

/// The Davis factor for non-associated flow (Davis 1968),
///
/// ```text
/// β = cos ψ cos φ / (1 − sin ψ sin φ)
/// ```
///
/// with `friction` = φ and `dilation` = ψ in radians. β = 1 for ψ = φ, β = cos φ for ψ = 0,
/// and 0 < β ≤ 1 for 0 ≤ ψ ≤ φ < π/2.
///
/// The denominator is evaluated as 1 − sin ψ sin φ = cos ψ cos φ + 2 sin²((φ − ψ)/2),
/// an identity (cos(φ − ψ) = cos φ cos ψ + sin φ sin ψ) that avoids the cancellation of
/// 1 − sin²φ at steep friction angles and gives β = 1 exactly for ψ = φ.
#[inline]
pub fn davis_factor(friction: f64, dilation: f64) -> f64 {
    let cc = dilation.cos() * friction.cos();
    let half_gap = (0.5 * (friction - dilation)).sin();
    cc / (cc + 2.0 * half_gap * half_gap)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixed_pressure_cone_meets_mohr_coulomb_at_the_estimate() {
        let (c, phi, psi) = (10e3, 34f64.to_radians(), 0.0f64);
        let (sp, cp, ss) = (phi.sin(), phi.cos(), psi.sin());
        for &pm in &[-200e3, -5e3, 0.0, 10e3] {
            let (a, b) = fixed_pressure_cone_rows(c, sp, cp, ss, pm);
            // On the Mohr-Coulomb surface at the estimated mean stress.
            let r = c * cp - pm * sp;
            for k in 0..8 {
                let theta = k as f64 * 0.7;
                let sigma = circle(pm, r, theta);
                let slack: [f64; 3] =
                    std::array::from_fn(|i| b[i] - (0..3).map(|j| a[i][j] * sigma[j]).sum::<f64>());
                let f_cone = slack[1].hypot(slack[2]) - slack[0];
                assert!(f_cone.abs() < 1e-9 * c, "pm {pm}: {f_cone}");
                assert!(mohr_coulomb_yield(sigma, c, sp, cp).abs() < 1e-9 * c);
            }
            // ψ = 0: the radius does not depend on the mean stress (a cylinder).
            let sigma = circle(pm - 50e3, r, 0.3);
            let slack0 = b[0] - (0..3).map(|j| a[0][j] * sigma[j]).sum::<f64>();
            assert!((slack0 - 2.0 * r).abs() < 1e-9 * c);
        }
        // Beyond the apex the estimate is clamped: the radius is zero, not negative.
        let (_, b) = fixed_pressure_cone_rows(c, sp, cp, ss, 1e6);
        assert!(b[0].abs() < 1e-9 * c);
        assert!((apex_mean_stress(c, sp, cp) - c / phi.tan()).abs() < 1e-9 * c);
        assert_eq!(apex_mean_stress(c, 0.0, 1.0), f64::INFINITY);
        // ψ = φ is the associated cone.
        let (a, b) = fixed_pressure_cone_rows(c, sp, cp, sp, -1e5);
        assert_eq!((a, b), mohr_coulomb_cone_rows(c, sp, cp));
    }

    /// A stress with Mohr-circle centre `p` (mean in-plane stress) and radius `r` at
    /// orientation `theta`.
    fn circle(p: f64, r: f64, theta: f64) -> [f64; 3] {
        [p + r * theta.cos(), p - r * theta.cos(), r * theta.sin()]
    }

    /// Round-off allowance for F: a few ulps of the stress and strength magnitudes.
    fn roundoff(stress: [f64; 3], c: f64) -> f64 {
        8.0 * f64::EPSILON * (stress[0].abs() + stress[1].abs() + 2.0 * stress[2].abs() + 2.0 * c)
    }

    #[test]
    fn stresses_on_inside_and_outside_the_surface() {
        let mc = MohrCoulombParams::new(500.0e3, 34.0, 34.0).unwrap();
        let (sin_phi, cos_phi) = (mc.sin_friction(), mc.cos_friction());
        // Apex at p = c cot φ (= 741.3 kPa here); on the surface r = c cos φ − p sin φ.
        let apex = mc.cohesion() * cos_phi / sin_phi;
        let mut checked = 0;
        for p in [-2.0e6, -5.0e5, 0.0, 3.0e5, 0.99 * apex] {
            let r = mc.cohesion() * cos_phi - p * sin_phi;
            assert!(r > 0.0);
            for theta in [0.0, 0.4, 1.3, 2.9, -2.2] {
                let on = circle(p, r, theta);
                let f = mc.yield_function(on);
                assert!(
                    f.abs() <= roundoff(on, mc.cohesion()),
                    "F = {f} on the surface"
                );
                // F grows with the radius at unit rate 2: F = 2(r' − r).
                let inside = circle(p, 0.5 * r, theta);
                let outside = circle(p, 1.5 * r, theta);
                let f_in = mc.yield_function(inside);
                let f_out = mc.yield_function(outside);
                assert!(f_in < 0.0 && f_out > 0.0);
                assert!((f_in + r).abs() <= roundoff(outside, mc.cohesion()));
                assert!((f_out - r).abs() <= roundoff(outside, mc.cohesion()));
                checked += 1;
            }
        }
        assert_eq!(checked, 25);
        // Beyond the apex even a hydrostatic stress fails.
        assert!(mc.yield_function([1.01 * apex, 1.01 * apex, 0.0]) > 0.0);
        assert!(mc.yield_function([0.99 * apex, 0.99 * apex, 0.0]) < 0.0);
    }

    #[test]
    fn tresca_limit_and_purely_frictional_limit() {
        // φ = 0: F = 2 r − 2c, independent of the mean stress.
        let tresca = MohrCoulombParams::new(100.0, 0.0, 0.0).unwrap();
        assert_eq!(tresca.yield_function([-1.0e6, -1.0e6, 100.0]), 0.0);
        assert_eq!(tresca.yield_function([50.0, -50.0, 0.0]), -100.0);
        // c = 0: the apex is the origin; any tension fails, the origin is on the surface.
        let sand = MohrCoulombParams::new(0.0, 30.0, 0.0).unwrap();
        assert_eq!(sand.yield_function([0.0, 0.0, 0.0]), 0.0);
        assert!(sand.yield_function([1.0, 1.0, 0.0]) > 0.0);
        assert!(sand.yield_function([-1.0, -1.0, 0.0]) < 0.0);
    }

    #[test]
    fn cone_rows_have_the_documented_form() {
        let mc = MohrCoulombParams::new(2.0e4, 30.0, 0.0).unwrap();
        let (a, b) = mc.cone_rows();
        let s = mc.sin_friction();
        assert_eq!(a, [[s, s, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, -2.0]]);
        assert_eq!(b, [2.0 * 2.0e4 * mc.cos_friction(), 0.0, 0.0]);
        let (_, b_weathered) = mc.cone_rows_with_cohesion(1.0e4);
        assert_eq!(b_weathered[0], 0.5 * b[0]);
        // The slack kernel is b − A σ.
        let sigma = [-3.0e4, 1.0e4, 7.0e3];
        let slack = mohr_coulomb_cone_slack(sigma, 2.0e4, s, mc.cos_friction());
        for i in 0..3 {
            let asigma: f64 = (0..3).map(|j| a[i][j] * sigma[j]).sum();
            assert!((slack[i] - (b[i] - asigma)).abs() <= 1e-15 * 1.0e5);
        }
    }

    #[test]
    fn davis_factor_limits_and_hand_values() {
        // ψ = φ: β = cos²φ / (1 − sin²φ) = 1, and the reduced strength is the original.
        for phi in [0.0, 10.0, 34.0, 60.0, 89.0, 89.999] {
            let mc = MohrCoulombParams::new(1.0e5, phi, phi).unwrap();
            assert!(
                (mc.davis_factor() - 1.0).abs() <= f64::EPSILON,
                "φ = ψ = {phi}"
            );
            assert_eq!(mc.davis_reduced(), mc);
        }
        // (At φ = 89.999° the textbook 1 − sin ψ sin φ would be off by ~1e-6 relative.)
        // Away from that cancellation the stable form agrees with the textbook one.
        for phi_deg in [5.0_f64, 20.0, 34.0, 50.0, 70.0] {
            for frac in [0.0, 0.3, 0.7, 0.95] {
                let (phi, psi) = (phi_deg.to_radians(), (frac * phi_deg).to_radians());
                let textbook = psi.cos() * phi.cos() / (1.0 - psi.sin() * phi.sin());
                assert!(
                    (davis_factor(phi, psi) - textbook).abs() < 1e-14,
                    "φ {phi_deg} ψ/φ {frac}"
                );
            }
        }
        // ψ = 0: β = cos φ.
        for phi in [0.0, 20.0, 34.0, 45.0] {
            let mc = MohrCoulombParams::new(1.0e5, phi, 0.0).unwrap();
            assert!((mc.davis_factor() - phi.to_radians().cos()).abs() < 1e-15);
        }
        // φ = 34°, ψ = 0, c = 500 kPa, by hand:
        // sin 34° = 0.559192903471, cos 34° = 0.829037572555,
        // β = cos 34° = 0.829037572555, c* = 414.518786278 kPa,
        // tan φ* = β tan φ = cos φ · tan φ = sin 34° = 0.559192903471,
        // φ* = atan(0.559192903471) = 29.2136108°.
        let red = MohrCoulombParams::new(500.0e3, 34.0, 0.0)
            .unwrap()
            .davis_reduced();
        assert!((red.cohesion() - 414_518.786_278).abs() < 1e-6);
        assert!((red.friction_rad().tan() - 0.559_192_903_471).abs() < 1e-12);
        assert!((red.friction_deg() - 29.213_610_8).abs() < 1e-7);
        assert!(red.is_associated());
        assert_eq!(red.dilation_deg(), red.friction_deg());
        // φ = 34°, ψ = 10°: sin 10° = 0.173648177667, cos 10° = 0.984807753012,
        // β = 0.984807753012 × 0.829037572555 / (1 − 0.173648177667 × 0.559192903471)
        //   = 0.816442628991 / 0.902897171348 = 0.904247632.
        let mc = MohrCoulombParams::new(500.0e3, 34.0, 10.0).unwrap();
        assert!((mc.davis_factor() - 0.904_247_632).abs() < 1e-9);
    }

    #[test]
    fn yield_field_matches_pointwise_and_checks_lengths() {
        let mc = MohrCoulombParams::new(500.0e3, 34.0, 0.0).unwrap();
        let stresses = [-1.0e5, -2.0e5, 3.0e4, 4.0e5, -9.0e5, 0.0, 0.0, 0.0, 0.0];
        let cohesion = [500.0e3, 100.0e3, 0.0];
        let mut out = [f64::NAN; 3];
        mc.yield_field(&stresses, &cohesion, &mut out).unwrap();
        for k in 0..3 {
            let sigma = [stresses[3 * k], stresses[3 * k + 1], stresses[3 * k + 2]];
            let expected = mc.with_cohesion(cohesion[k]).unwrap().yield_function(sigma);
            assert_eq!(out[k], expected, "node {k}");
        }
        assert!(matches!(
            mc.yield_field(&stresses[..8], &cohesion, &mut out),
            Err(MaterialError::LengthMismatch {
                name: "stresses",
                expected: 9,
                got: 8
            })
        ));
        assert!(matches!(
            mc.yield_field(&stresses, &cohesion, &mut out[..2]),
            Err(MaterialError::LengthMismatch {
                name: "out",
                expected: 3,
                got: 2
            })
        ));
    }

    #[test]
    fn davis_reduction_commutes_with_weathered_cohesion() {
        let base = MohrCoulombParams::new(500.0e3, 34.0, 0.0).unwrap();
        let reduced = base.davis_reduced();
        let c_k = 123.0e3;
        let a = base.with_cohesion(c_k).unwrap().davis_reduced();
        let b = reduced.with_cohesion(base.davis_factor() * c_k).unwrap();
        assert!((a.cohesion() - b.cohesion()).abs() < 1e-9);
        assert_eq!(a.friction_rad(), b.friction_rad());
    }

    #[test]
    fn reduced_strength_is_weaker_on_every_stress() {
        let base = MohrCoulombParams::new(500.0e3, 34.0, 0.0).unwrap();
        let red = base.davis_reduced();
        for p in [-3.0e6, -1.0e6, 0.0, 2.0e5] {
            for r in [0.0, 1.0e5, 1.0e6] {
                let s = circle(p, r, 0.7);
                assert!(red.yield_function(s) >= base.yield_function(s) - 1e-6);
            }
        }
    }

    #[test]
    fn invalid_strength_names_the_parameter() {
        let cases = [
            (-1.0, 30.0, 0.0, "cohesion"),
            (f64::NAN, 30.0, 0.0, "cohesion"),
            (f64::INFINITY, 30.0, 0.0, "cohesion"),
            (1.0, 90.0, 0.0, "friction_deg"),
            (1.0, -1.0, 0.0, "friction_deg"),
            (1.0, f64::NAN, 0.0, "friction_deg"),
            (1.0, 30.0, -1.0, "dilation_deg"),
            (1.0, 30.0, f64::NAN, "dilation_deg"),
        ];
        for (c, phi, psi, field) in cases {
            match MohrCoulombParams::new(c, phi, psi) {
                Err(MaterialError::OutOfRange { name, .. }) => assert_eq!(name, field),
                other => panic!("({c}, {phi}, {psi}): expected an error on {field}, got {other:?}"),
            }
        }
        let err = MohrCoulombParams::new(1.0, 30.0, 30.5).unwrap_err();
        assert_eq!(
            err,
            MaterialError::DilationExceedsFriction {
                dilation_deg: 30.5,
                friction_deg: 30.0
            }
        );
        assert!(err.to_string().starts_with("dilation_deg must satisfy"));
        let mc = MohrCoulombParams::new(1.0, 30.0, 0.0).unwrap();
        assert!(matches!(
            mc.with_cohesion(-2.0),
            Err(MaterialError::OutOfRange {
                name: "cohesion",
                ..
            })
        ));
    }
}
