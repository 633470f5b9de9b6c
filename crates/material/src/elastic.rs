//! Plane-strain linear elasticity: the compliance of the paper's eq. (6), its inverse and
//! its square roots.
//!
//! Voigt order is (xx, yy, xy) with engineering shear strain γxy = 2εxy, so that
//! ε = C σ and σ = D ε with σ = (σxx, σyy, τxy) and ε = (εxx, εyy, γxy). Tension is
//! positive.

use crate::error::{MaterialError, require};

/// A 3×3 matrix in Voigt order (xx, yy, xy), row-major: `m[row][column]`.
pub type Mat3 = [[f64; 3]; 3];

/// Validated isotropic elastic constants for plane strain.
///
/// Invariants: `0 < young < ∞` (Pa) and `0 ≤ poisson < 0.5`. ν = 0.5 (incompressible) is
/// excluded because the stiffness D is then unbounded; the compliance C stays finite, but
/// the conic step and the wave-speed estimate both need D.
///
/// In files (TOML, JSON):
///
/// ```toml
/// young = 1.0e8   # Pa
/// poisson = 0.3
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "ElasticParamsRaw", into = "ElasticParamsRaw")
)]
pub struct ElasticParams {
    young: f64,
    poisson: f64,
}

/// The file form of [`ElasticParams`], before validation.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
struct ElasticParamsRaw {
    young: f64,
    poisson: f64,
}

impl TryFrom<ElasticParamsRaw> for ElasticParams {
    type Error = MaterialError;
    fn try_from(raw: ElasticParamsRaw) -> Result<Self, Self::Error> {
        Self::new(raw.young, raw.poisson)
    }
}

impl From<ElasticParams> for ElasticParamsRaw {
    fn from(p: ElasticParams) -> Self {
        Self {
            young: p.young,
            poisson: p.poisson,
        }
    }
}

impl ElasticParams {
    /// Validates Young's modulus `young` (E, Pa) and Poisson's ratio `poisson` (ν).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `young` unless `0 < E < ∞`, or naming `poisson`
    /// unless `0 ≤ ν < 0.5` (NaN fails both).
    pub fn new(young: f64, poisson: f64) -> Result<Self, MaterialError> {
        let young = require(young, "young", "0 < E < ∞", |e| e > 0.0)?;
        let poisson = require(poisson, "poisson", "0 ≤ ν < 0.5", |nu| {
            (0.0..0.5).contains(&nu)
        })?;
        Ok(Self { young, poisson })
    }

    /// Young's modulus E (Pa).
    pub fn young(&self) -> f64 {
        self.young
    }

    /// Poisson's ratio ν.
    pub fn poisson(&self) -> f64 {
        self.poisson
    }

    /// Shear modulus G = E / (2 (1 + ν)) (Pa).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// P-wave (constrained) modulus M = E (1 − ν) / ((1 + ν)(1 − 2ν)) (Pa), the entry D₁₁
    /// of the plane-strain stiffness; the elastic wave speed is √(M/ρ).
    pub fn p_wave_modulus(&self) -> f64 {
        let nu = self.poisson;
        self.young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// The plane-strain compliance of the paper's eq. (6), ε = C σ (1/Pa):
    ///
    /// ```text
    /// C = (1+ν)/E [[1−ν, −ν, 0], [−ν, 1−ν, 0], [0, 0, 2]]
    /// ```
    pub fn compliance(&self) -> Mat3 {
        let nu = self.poisson;
        let k = (1.0 + nu) / self.young;
        [
            [k * (1.0 - nu), -k * nu, 0.0],
            [-k * nu, k * (1.0 - nu), 0.0],
            [0.0, 0.0, 2.0 * k],
        ]
    }

    /// The plane-strain stiffness D = C⁻¹, σ = D ε (Pa):
    ///
    /// ```text
    /// D = E/((1+ν)(1−2ν)) [[1−ν, ν, 0], [ν, 1−ν, 0], [0, 0, (1−2ν)/2]]
    /// ```
    ///
    /// The shear entry is written as G = E/(2(1+ν)) so that it stays exact near ν = ½.
    pub fn stiffness(&self) -> Mat3 {
        let nu = self.poisson;
        let lam = self.young / ((1.0 + nu) * (1.0 - 2.0 * nu));
        [
            [lam * (1.0 - nu), lam * nu, 0.0],
            [lam * nu, lam * (1.0 - nu), 0.0],
            [0.0, 0.0, self.shear_modulus()],
        ]
    }

    /// The symmetric positive square root C^½ of the compliance (M M = C, M = Mᵀ), the
    /// matrix of the paper's appendix eq. (A7), ξ = C^½ Δσ.
    ///
    /// C's eigenvectors are (1, 1, 0)/√2, (1, −1, 0)/√2 and (0, 0, 1) with eigenvalues
    /// k(1−2ν), k and 2k, k = (1+ν)/E; C^½ takes their square roots.
    pub fn compliance_sqrt(&self) -> Mat3 {
        let nu = self.poisson;
        let k = (1.0 + nu) / self.young;
        let s_mean = (k * (1.0 - 2.0 * nu)).sqrt();
        let s_dev = k.sqrt();
        let p = 0.5 * (s_mean + s_dev);
        let q = 0.5 * (s_mean - s_dev);
        [[p, q, 0.0], [q, p, 0.0], [0.0, 0.0, (2.0 * k).sqrt()]]
    }

    /// The lower Cholesky factor L of the compliance, C = L Lᵀ. Then
    /// σᵀ C σ = ‖Lᵀ σ‖², so Lᵀ can replace C^½ wherever only the norm matters
    /// (a rotated-cone form of the energy, appendix eq. A7), with fewer nonzeros.
    pub fn compliance_cholesky(&self) -> Mat3 {
        let nu = self.poisson;
        let k = (1.0 + nu) / self.young;
        let l11 = (k * (1.0 - nu)).sqrt();
        let l21 = -k * nu / l11;
        let l22 = (k * (1.0 - 2.0 * nu) / (1.0 - nu)).sqrt();
        [
            [l11, 0.0, 0.0],
            [l21, l22, 0.0],
            [0.0, 0.0, (2.0 * k).sqrt()],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matmul(a: &Mat3, b: &Mat3) -> Mat3 {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    c[i][j] += a[i][k] * b[k][j];
                }
            }
        }
        c
    }

    fn transpose(a: &Mat3) -> Mat3 {
        let mut t = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                t[i][j] = a[j][i];
            }
        }
        t
    }

    /// Largest |a_ij − b_ij| relative to the largest |b_ij|.
    fn rel_diff(a: &Mat3, b: &Mat3) -> f64 {
        let scale = b.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
        let diff = a
            .iter()
            .flatten()
            .zip(b.iter().flatten())
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        diff / scale
    }

    const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    const CASES: [(f64, f64); 6] = [
        (1.0e8, 0.0),
        (1.0e8, 0.3),
        (2.5e10, 0.25),
        (3.0e5, 0.45),
        (1.0e9, 0.49),
        (7.0e7, 0.499),
    ];

    #[test]
    fn compliance_times_stiffness_is_identity() {
        for (e, nu) in CASES {
            let p = ElasticParams::new(e, nu).unwrap();
            let cd = matmul(&p.compliance(), &p.stiffness());
            let dc = matmul(&p.stiffness(), &p.compliance());
            assert!(
                rel_diff(&cd, &IDENTITY) < 1e-12,
                "E={e} ν={nu}: C D = {cd:?}"
            );
            assert!(
                rel_diff(&dc, &IDENTITY) < 1e-12,
                "E={e} ν={nu}: D C = {dc:?}"
            );
        }
    }

    #[test]
    fn compliance_matches_eq6_entries() {
        // E = 2, ν = 0.25: (1+ν)/E = 0.625.
        let c = ElasticParams::new(2.0, 0.25).unwrap().compliance();
        let k = 0.625;
        let expected = [
            [k * 0.75, -k * 0.25, 0.0],
            [-k * 0.25, k * 0.75, 0.0],
            [0.0, 0.0, k * 2.0],
        ];
        assert!(rel_diff(&c, &expected) < 1e-15);
        assert_eq!(transpose(&c), c, "C is symmetric");
    }

    #[test]
    fn uniaxial_strain_gives_the_p_wave_modulus() {
        // σ = D (ε, 0, 0): σxx = M ε, σyy = ν/(1−ν) σxx (lateral restraint), τ = 0.
        let p = ElasticParams::new(5.0e7, 0.3).unwrap();
        let d = p.stiffness();
        assert!((d[0][0] - p.p_wave_modulus()).abs() <= 1e-15 * d[0][0]);
        assert!((d[1][0] / d[0][0] - 0.3 / 0.7).abs() < 1e-15);
        // Simple shear: τ = G γ.
        assert!((d[2][2] - 5.0e7 / 2.6).abs() <= 1e-15 * d[2][2]);
    }

    #[test]
    fn square_roots_reproduce_the_compliance() {
        for (e, nu) in CASES {
            let p = ElasticParams::new(e, nu).unwrap();
            let c = p.compliance();
            let m = p.compliance_sqrt();
            assert_eq!(transpose(&m), m, "C^½ is symmetric");
            assert!(rel_diff(&matmul(&m, &m), &c) < 1e-12, "E={e} ν={nu}");
            let l = p.compliance_cholesky();
            assert_eq!(
                [l[0][1], l[0][2], l[1][2]],
                [0.0; 3],
                "L is lower triangular"
            );
            assert!(l[0][0] > 0.0 && l[1][1] > 0.0 && l[2][2] > 0.0);
            assert!(
                rel_diff(&matmul(&l, &transpose(&l)), &c) < 1e-12,
                "E={e} ν={nu}"
            );
        }
    }

    #[test]
    fn invalid_constants_name_the_parameter() {
        let cases = [
            (0.0, 0.3, "young"),
            (-1.0e8, 0.3, "young"),
            (f64::NAN, 0.3, "young"),
            (f64::INFINITY, 0.3, "young"),
            (1.0e8, 0.5, "poisson"),
            (1.0e8, -0.01, "poisson"),
            (1.0e8, f64::NAN, "poisson"),
        ];
        for (e, nu, field) in cases {
            match ElasticParams::new(e, nu) {
                Err(MaterialError::OutOfRange { name, .. }) => assert_eq!(name, field),
                other => panic!("E={e} ν={nu}: expected an error on {field}, got {other:?}"),
            }
        }
        let msg = ElasticParams::new(1.0e8, 0.5).unwrap_err().to_string();
        assert_eq!(msg, "poisson must satisfy 0 ≤ ν < 0.5, got 0.5");
    }
}
