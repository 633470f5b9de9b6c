//! Weathering damage: cohesion lost over time, uniformly (paper section 5) or behind a
//! weathering front moving inwards from the exposed surface (paper section 6, eqs. 21-22).
//!
//! Both models act on cohesion only (friction stays constant, as in the paper). They take
//! the intact cohesion c0 from the material's [`MohrCoulombParams`](crate::MohrCoulombParams)
//! and return the weathered cohesion; the caller builds the cone rows from it.
//!
//! Note: the paper numbers two equations (21): the sliding-block displacement of section 4
//! and c(t) = c (1 − D) of section 6. Here "eq. 21" always means the latter.

use crate::error::{MaterialError, require};

/// Seconds in one Julian year (365.25 days of 86 400 s), to convert rates given per year,
/// such as the paper's v_front = 0.01 m/yr, into the SI rates that files use.
pub const SECONDS_PER_YEAR: f64 = 365.25 * 86_400.0;

/// Uniform weathering (paper section 5): cohesion decreases by a fixed decrement Δc
/// between successive quasi-static states, c_k = max(c0 − k Δc, 0); friction is constant.
///
/// Invariant: `0 < decrement < ∞` (Pa). The paper uses Δc = 0.5 kPa.
///
/// In files: `decrement = 500.0   # Pa`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "UniformWeatheringRaw", into = "UniformWeatheringRaw")
)]
pub struct UniformWeathering {
    decrement: f64,
}

/// The file form of [`UniformWeathering`], before validation.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
struct UniformWeatheringRaw {
    decrement: f64,
}

impl TryFrom<UniformWeatheringRaw> for UniformWeathering {
    type Error = MaterialError;
    fn try_from(raw: UniformWeatheringRaw) -> Result<Self, Self::Error> {
        Self::new(raw.decrement)
    }
}

impl From<UniformWeathering> for UniformWeatheringRaw {
    fn from(w: UniformWeathering) -> Self {
        Self {
            decrement: w.decrement,
        }
    }
}

impl UniformWeathering {
    /// Validates the cohesion decrement `decrement` (Δc, Pa).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `decrement` unless `0 < Δc < ∞`.
    pub fn new(decrement: f64) -> Result<Self, MaterialError> {
        let decrement = require(decrement, "decrement", "0 < Δc < ∞", |d| d > 0.0)?;
        Ok(Self { decrement })
    }

    /// The cohesion decrement Δc (Pa).
    pub fn decrement(&self) -> f64 {
        self.decrement
    }

    /// The cohesion after `k` decrements, c_k = max(c0 − k Δc, 0) (Pa), computed from c0
    /// directly (no accumulated round-off over many steps).
    #[inline]
    pub fn cohesion(&self, initial_cohesion: f64, k: u32) -> f64 {
        (initial_cohesion - f64::from(k) * self.decrement).max(0.0)
    }

    /// The number of decrements after which the cohesion is zero: the least k with
    /// c0 − k Δc ≤ 0, i.e. ⌈c0 / Δc⌉ (saturating at `u32::MAX`).
    pub fn steps_to_exhaust(&self, initial_cohesion: f64) -> u32 {
        // Float-to-int `as` saturates (and maps NaN to 0).
        let k = (initial_cohesion / self.decrement).ceil().max(0.0) as u32;
        // Guard the rounding of the quotient: make k the least integer that exhausts c0.
        if k > 0 && self.cohesion(initial_cohesion, k - 1) <= 0.0 {
            k - 1
        } else if self.cohesion(initial_cohesion, k) > 0.0 {
            k.saturating_add(1)
        } else {
            k
        }
    }
}

/// A weathering front parallel to the initial exposed surface, moving inwards at constant
/// speed (paper section 6, fig. 10, eqs. 21-22).
///
/// At real time t the front has reached depth W_front = v_front · t. Damage D at depth d
/// (measured at the particle's initial position) is 1 for d ≤ W_front − W_D, 0 for
/// d ≥ W_front, and linear in between; the cohesion is c = c0 (1 − D) (eq. 21). The width
/// of the partially weathered zone is W_D = v_front / v_D (eq. 22) with v_D the damage
/// rate. At t = 0 the material is intact (D = 0 at every depth ≥ 0).
///
/// Invariants: `0 < front_speed < ∞` (m/s), `0 < width < ∞` (m).
///
/// In files, with exactly one of `width` (m) and `damage_rate` (1/s):
///
/// ```toml
/// front_speed = 3.168808781e-10   # m/s (0.01 m/yr)
/// width = 2.0                     # m
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "WeatheringFrontRaw", into = "WeatheringFrontRaw")
)]
pub struct WeatheringFront {
    front_speed: f64,
    width: f64,
}

/// The file form of [`WeatheringFront`], before validation.
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
struct WeatheringFrontRaw {
    front_speed: f64,
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    width: Option<f64>,
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    damage_rate: Option<f64>,
}

impl TryFrom<WeatheringFrontRaw> for WeatheringFront {
    type Error = MaterialError;
    fn try_from(raw: WeatheringFrontRaw) -> Result<Self, Self::Error> {
        match (raw.width, raw.damage_rate) {
            (Some(width), None) => Self::new(raw.front_speed, width),
            (None, Some(rate)) => Self::from_damage_rate(raw.front_speed, rate),
            _ => Err(MaterialError::ExactlyOneOf {
                first: "width",
                second: "damage_rate",
            }),
        }
    }
}

impl From<WeatheringFront> for WeatheringFrontRaw {
    fn from(w: WeatheringFront) -> Self {
        Self {
            front_speed: w.front_speed,
            width: Some(w.width),
            damage_rate: None,
        }
    }
}

impl WeatheringFront {
    /// Validates the front speed `front_speed` (v_front, m/s) and the width of the partially
    /// weathered zone `width` (W_D, m).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `front_speed` unless `0 < v_front < ∞`, or
    /// `width` unless `0 < W_D < ∞`.
    pub fn new(front_speed: f64, width: f64) -> Result<Self, MaterialError> {
        let front_speed = require(front_speed, "front_speed", "0 < v_front < ∞", |v| v > 0.0)?;
        let width = require(width, "width", "0 < W_D < ∞", |w| w > 0.0)?;
        Ok(Self { front_speed, width })
    }

    /// Builds from the front speed `front_speed` (v_front, m/s) and the damage rate
    /// `damage_rate` (v_D, 1/s) with W_D = v_front / v_D (eq. 22).
    ///
    /// # Errors
    /// [`MaterialError::OutOfRange`] naming `front_speed` unless `0 < v_front < ∞`,
    /// `damage_rate` unless `0 < v_D < ∞`, or `damage_rate` again if v_front / v_D
    /// overflows.
    pub fn from_damage_rate(front_speed: f64, damage_rate: f64) -> Result<Self, MaterialError> {
        let front_speed = require(front_speed, "front_speed", "0 < v_front < ∞", |v| v > 0.0)?;
        let damage_rate = require(damage_rate, "damage_rate", "0 < v_D < ∞", |r| r > 0.0)?;
        let width = front_speed / damage_rate;
        require(width, "damage_rate", "0 < v_front / v_D < ∞", |w| w > 0.0)?;
        Ok(Self { front_speed, width })
    }

    /// The front speed v_front (m/s).
    pub fn front_speed(&self) -> f64 {
        self.front_speed
    }

    /// The width W_D of the partially weathered zone (m).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// The damage rate v_D = v_front / W_D (1/s), eq. 22 solved for v_D: how fast D grows
    /// at a fixed depth inside the partially weathered zone.
    pub fn damage_rate(&self) -> f64 {
        self.front_speed / self.width
    }

    /// The depth reached by the front, W_front = v_front · t_real (m).
    #[inline]
    pub fn front_depth(&self, t_real: f64) -> f64 {
        self.front_speed * t_real
    }

    /// The real time (s) at which the material at `depth` (m) is fully weathered (D = 1),
    /// (depth + W_D) / v_front.
    pub fn time_to_full_damage(&self, depth: f64) -> f64 {
        (depth + self.width) / self.front_speed
    }

    /// The damage D ∈ [0, 1] at `depth` (m, below the initial exposed surface, at the
    /// particle's initial position) and real time `t_real` (s):
    /// D = clamp((W_front − d) / W_D, 0, 1). NaN in, NaN out.
    #[inline]
    pub fn damage(&self, depth: f64, t_real: f64) -> f64 {
        ((self.front_depth(t_real) - depth) / self.width).clamp(0.0, 1.0)
    }

    /// The weathered cohesion c = c0 (1 − D) (Pa), eq. 21, with D from
    /// [`damage`](Self::damage).
    #[inline]
    pub fn cohesion(&self, initial_cohesion: f64, depth: f64, t_real: f64) -> f64 {
        initial_cohesion * (1.0 - self.damage(depth, t_real))
    }

    /// Writes D at each depth of `depths` into `damage` at real time `t_real`.
    ///
    /// # Errors
    /// [`MaterialError::LengthMismatch`] naming `damage` if its length differs from
    /// `depths`'s.
    pub fn damage_field(
        &self,
        depths: &[f64],
        t_real: f64,
        damage: &mut [f64],
    ) -> Result<(), MaterialError> {
        check_len(depths.len(), damage.len(), "damage")?;
        for (d, &depth) in damage.iter_mut().zip(depths) {
            *d = self.damage(depth, t_real);
        }
        Ok(())
    }

    /// Writes c0 (1 − D) at each depth of `depths` into `cohesion` at real time `t_real`,
    /// with one intact cohesion `initial_cohesion` (Pa) for all.
    ///
    /// # Errors
    /// [`MaterialError::LengthMismatch`] naming `cohesion` if its length differs from
    /// `depths`'s.
    pub fn cohesion_field(
        &self,
        initial_cohesion: f64,
        depths: &[f64],
        t_real: f64,
        cohesion: &mut [f64],
    ) -> Result<(), MaterialError> {
        check_len(depths.len(), cohesion.len(), "cohesion")?;
        for (c, &depth) in cohesion.iter_mut().zip(depths) {
            *c = self.cohesion(initial_cohesion, depth, t_real);
        }
        Ok(())
    }
}

fn check_len(expected: usize, got: usize, name: &'static str) -> Result<(), MaterialError> {
    if expected == got {
        Ok(())
    } else {
        Err(MaterialError::LengthMismatch {
            name,
            expected,
            got,
        })
    }
}

/// A weathering model as a scene file names it, tagged by `model`:
///
/// ```toml
/// [weathering]
/// model = "uniform"
/// decrement = 500.0          # Pa
/// ```
///
/// or
///
/// ```toml
/// [weathering]
/// model = "front"
/// front_speed = 3.17e-10     # m/s
/// width = 2.0                # m
/// ```
///
/// A scene without weathering omits the table.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "model", rename_all = "snake_case"))]
pub enum WeatheringParams {
    /// Uniform cohesion decrease between quasi-static states (paper section 5).
    Uniform(UniformWeathering),
    /// A moving weathering front (paper section 6).
    Front(WeatheringFront),
}

#[cfg(test)]
mod tests {
    use super::*;

    const YEAR: f64 = SECONDS_PER_YEAR;

    #[test]
    fn julian_year_in_seconds() {
        assert_eq!(SECONDS_PER_YEAR, 31_557_600.0);
    }

    #[test]
    fn uniform_schedule_follows_c0_minus_k_dc() {
        // The paper: c0 = 500 kPa, Δc = 0.5 kPa.
        let w = UniformWeathering::new(500.0).unwrap();
        assert_eq!(w.cohesion(500.0e3, 0), 500.0e3);
        assert_eq!(w.cohesion(500.0e3, 1), 499.5e3);
        assert_eq!(w.cohesion(500.0e3, 600), 200.0e3);
        assert_eq!(w.cohesion(500.0e3, 999), 500.0);
        assert_eq!(w.cohesion(500.0e3, 1000), 0.0);
        assert_eq!(w.cohesion(500.0e3, 5000), 0.0, "never negative");
        assert_eq!(w.steps_to_exhaust(500.0e3), 1000);
        assert_eq!(w.steps_to_exhaust(500.2e3), 1001);
        assert_eq!(w.steps_to_exhaust(0.0), 0);
        // A decrement that is not a binary fraction: the least k is still found.
        let w = UniformWeathering::new(0.1).unwrap();
        let k = w.steps_to_exhaust(0.3);
        assert!(
            w.cohesion(0.3, k) == 0.0 && w.cohesion(0.3, k - 1) > 0.0,
            "k = {k}"
        );
    }

    #[test]
    fn front_damage_matches_eqs_21_22_by_hand() {
        // v_front = 0.01 m/yr, W_D = 2 m (paper section 6), c0 = 500 kPa.
        let v = 0.01 / YEAR;
        let front = WeatheringFront::new(v, 2.0).unwrap();
        // t = 0: intact everywhere.
        for d in [0.0, 1.0, 10.0] {
            assert_eq!(front.damage(d, 0.0), 0.0);
        }
        // t = 100 yr: W_front = 1 m, fully weathered above 1 − 2 = −1 m (nowhere);
        // D = (1 − d)/2: 0.5 at the surface, 0.25 at 0.5 m, 0 from 1 m on.
        let t = 100.0 * YEAR;
        assert!((front.front_depth(t) - 1.0).abs() < 1e-12);
        let cases = [(0.0, 0.5), (0.5, 0.25), (1.0, 0.0), (3.0, 0.0)];
        for (d, expected) in cases {
            let got = front.damage(d, t);
            assert!((got - expected).abs() < 1e-12, "d = {d}: D = {got}");
            let c = front.cohesion(500.0e3, d, t);
            assert!(
                (c - 500.0e3 * (1.0 - expected)).abs() < 1e-6,
                "d = {d}: c = {c}"
            );
        }
        // t = 500 yr: W_front = 5 m; D = 1 for d ≤ 3 m, (5 − d)/2 between, 0 from 5 m on.
        let t = 500.0 * YEAR;
        let cases = [
            (0.0, 1.0),
            (3.0, 1.0),
            (3.5, 0.75),
            (4.0, 0.5),
            (5.0, 0.0),
            (6.0, 0.0),
        ];
        for (d, expected) in cases {
            let got = front.damage(d, t);
            assert!((got - expected).abs() < 1e-12, "d = {d}: D = {got}");
        }
        assert_eq!(front.cohesion(500.0e3, 2.0, t), 0.0);
        assert!((front.cohesion(500.0e3, 4.0, t) - 250.0e3).abs() < 1e-6);
        // Fully weathered at 4 m once the front is at 6 m: 600 yr.
        assert!((front.time_to_full_damage(4.0) / YEAR - 600.0).abs() < 1e-9);
        assert!((front.damage(4.0, front.time_to_full_damage(4.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn width_from_damage_rate_is_eq_22() {
        // W_D = v_front / v_D: 0.01 m/yr over 0.005 /yr is 2 m.
        let front = WeatheringFront::from_damage_rate(0.01 / YEAR, 0.005 / YEAR).unwrap();
        assert!((front.width() - 2.0).abs() < 1e-12);
        assert!((front.damage_rate() * YEAR - 0.005).abs() < 1e-15);
        // Inside the zone D grows at v_D: over 10 yr, by 0.05.
        let t0 = 300.0 * YEAR;
        let dd = front.damage(2.0, t0 + 10.0 * YEAR) - front.damage(2.0, t0);
        assert!((dd - 0.05).abs() < 1e-12, "ΔD = {dd}");
    }

    #[test]
    fn damage_is_monotone_and_bounded() {
        let front = WeatheringFront::new(1.0e-3, 0.7).unwrap();
        let mut last_in_depth = f64::INFINITY;
        for i in 0..200 {
            let d = -1.0 + 0.05 * f64::from(i);
            let dmg = front.damage(d, 3000.0);
            assert!((0.0..=1.0).contains(&dmg));
            assert!(dmg <= last_in_depth, "D must not grow with depth");
            last_in_depth = dmg;
            let later = front.damage(d, 3100.0);
            assert!(later >= dmg, "D must not decrease in time");
        }
    }

    #[test]
    fn field_kernels_match_the_pointwise_functions() {
        let front = WeatheringFront::new(0.02, 1.5).unwrap();
        let depths = [0.0, 0.3, 1.1, 2.0, 4.9, 7.5];
        let t = 150.0;
        let mut dmg = [f64::NAN; 6];
        let mut coh = [f64::NAN; 6];
        front.damage_field(&depths, t, &mut dmg).unwrap();
        front.cohesion_field(2.0e5, &depths, t, &mut coh).unwrap();
        for i in 0..6 {
            assert_eq!(dmg[i], front.damage(depths[i], t));
            assert_eq!(coh[i], front.cohesion(2.0e5, depths[i], t));
        }
        let mut short = [0.0; 5];
        assert_eq!(
            front.damage_field(&depths, t, &mut short),
            Err(MaterialError::LengthMismatch {
                name: "damage",
                expected: 6,
                got: 5
            })
        );
        assert!(matches!(
            front.cohesion_field(1.0, &depths, t, &mut short),
            Err(MaterialError::LengthMismatch {
                name: "cohesion",
                ..
            })
        ));
    }

    #[test]
    fn invalid_weathering_names_the_parameter() {
        let name_of = |r: Result<WeatheringFront, MaterialError>| match r {
            Err(MaterialError::OutOfRange { name, .. }) => name,
            other => panic!("expected an OutOfRange error, got {other:?}"),
        };
        assert_eq!(name_of(WeatheringFront::new(0.0, 2.0)), "front_speed");
        assert_eq!(name_of(WeatheringFront::new(f64::NAN, 2.0)), "front_speed");
        assert_eq!(name_of(WeatheringFront::new(1.0, -2.0)), "width");
        assert_eq!(name_of(WeatheringFront::new(1.0, f64::INFINITY)), "width");
        assert_eq!(
            name_of(WeatheringFront::from_damage_rate(1.0, 0.0)),
            "damage_rate"
        );
        assert_eq!(
            name_of(WeatheringFront::from_damage_rate(1.0, 1e-320)),
            "damage_rate"
        );
        assert_eq!(
            name_of(WeatheringFront::from_damage_rate(-1.0, 1.0)),
            "front_speed"
        );
        for bad in [0.0, -500.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                UniformWeathering::new(bad),
                Err(MaterialError::OutOfRange {
                    name: "decrement",
                    ..
                })
            ));
        }
    }
}
