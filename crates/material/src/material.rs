//! The composite material of a scene: density, elasticity and optional strength.

use crate::elastic::ElasticParams;
use crate::error::{MaterialError, require};
use crate::mohr_coulomb::MohrCoulombParams;

/// One material: density ρ (kg/m³), elastic constants and, unless the material is purely
/// elastic, Mohr-Coulomb strength.
///
/// Invariant: `0 < density < ∞`; the parts are validated by their own types.
///
/// In files:
///
/// ```toml
/// density = 2000.0          # kg/m³
///
/// [elastic]
/// young = 1.0e9             # Pa
/// poisson = 0.3
///
/// [mohr_coulomb]            # omit for a purely elastic material
/// cohesion = 500.0e3        # Pa
/// friction_deg = 34.0
/// dilation_deg = 0.0
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "MaterialParamsRaw", into = "MaterialParamsRaw")
)]
pub struct MaterialParams {
    density: f64,
    elastic: ElasticParams,
    mohr_coulomb: Option<MohrCoulombParams>,
}

/// The file form of [`MaterialParams`], before validation of the density.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
struct MaterialParamsRaw {
    density: f64,
    elastic: ElasticParams,
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    mohr_coulomb: Option<MohrCoulombParams>,
}

impl TryFrom<MaterialParamsRaw> for MaterialParams {
    type Error = MaterialError;
    fn try_from(raw: MaterialParamsRaw) -> Result<Self, Self::Error> {
        Self::new(raw.density, raw.elastic, raw.mohr_coulomb)
    }
}

impl From<MaterialParams> for MaterialParamsRaw {
    fn from(m: MaterialParams) -> Self {
        Self {
            density: m.density,
            elastic: m.elastic,
            mohr_coulomb: m.mohr_coulomb,
        }
    }
}

impl MaterialParams {
    /// Validates the density `density` (ρ, kg/m³) and combines it with the already
    /// validated elastic constants and optional strength.
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `density` unless `0 < ρ < ∞`.
    pub fn new(
        density: f64,
        elastic: ElasticParams,
        mohr_coulomb: Option<MohrCoulombParams>,
    ) -> Result<Self, MaterialError> {
        let density = require(density, "density", "0 < ρ < ∞", |rho| rho > 0.0)?;
        Ok(Self {
            density,
            elastic,
            mohr_coulomb,
        })
    }

    /// Density ρ (kg/m³).
    pub fn density(&self) -> f64 {
        self.density
    }

    /// Unit weight γ = ρ g (N/m³) under gravity `gravity` (m/s²); the paper's
    /// γ = 20 kN/m³ is ρ = 2000 kg/m³ with g = 10 m/s².
    pub fn unit_weight(&self, gravity: f64) -> f64 {
        self.density * gravity
    }

    /// The elastic constants.
    pub fn elastic(&self) -> &ElasticParams {
        &self.elastic
    }

    /// The Mohr-Coulomb strength, or `None` for a purely elastic material (no cones).
    pub fn mohr_coulomb(&self) -> Option<&MohrCoulombParams> {
        self.mohr_coulomb.as_ref()
    }

    /// The elastic wave speed √(M/ρ) (m/s) with M the P-wave modulus, for time-step
    /// estimates.
    pub fn p_wave_speed(&self) -> f64 {
        (self.elastic.p_wave_modulus() / self.density).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_keeps_its_parts() {
        let e = ElasticParams::new(1.0e9, 0.25).unwrap();
        let mc = MohrCoulombParams::new(500.0e3, 34.0, 0.0).unwrap();
        let m = MaterialParams::new(2000.0, e, Some(mc)).unwrap();
        assert_eq!(m.density(), 2000.0);
        assert_eq!(m.unit_weight(10.0), 20_000.0);
        assert_eq!(m.elastic(), &e);
        assert_eq!(m.mohr_coulomb(), Some(&mc));
        // M = E (1 − ν)/((1 + ν)(1 − 2ν)) = 1.2e9 for ν = 0.25; √(1.2e9 / 2000) = 774.6 m/s.
        assert!((m.p_wave_speed() - 600_000.0_f64.sqrt()).abs() < 1e-9);
        let elastic_only = MaterialParams::new(2000.0, e, None).unwrap();
        assert!(elastic_only.mohr_coulomb().is_none());
    }

    #[test]
    fn invalid_density_is_named() {
        let e = ElasticParams::new(1.0e9, 0.25).unwrap();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                MaterialParams::new(bad, e, None),
                Err(MaterialError::OutOfRange {
                    name: "density",
                    ..
                })
            ));
        }
    }
}
