//! A retaining wall's gauge: the force of the body on the wall in every step, its point of
//! application and its overturning moment, and the wall's part of `summary.json` (the
//! paper's section 7).
//!
//! The rigid boundary of a `[walls]` table exerts the force F_b on the body, with the moment
//! M_b = Σ x_I × f_I about the origin ([`Simulation::boundary_moments`]); the wall takes
//! F = −F_b. With n the back face's normal into the cliff and the toe x₀ the foot of the
//! back face:
//! - the normal force N = F_b · n (N/m): the horizontal push on the wall towards its open
//!   side, positive when the cliff pushes the wall away (the debris piled in front pushes
//!   back, negatively);
//! - the shear force T = F_b,y (N/m): the vertical force on the wall, positive downwards
//!   (the weight of debris resting on it, the cliff's drag on its back face);
//! - the moment about the heel (the foot of the back face, x₀) M₀ = −(M_b − x₀ × F_b) of the
//!   force on the wall, and about its toe (the foot of the front face, x₀ − s t e_x, t the
//!   thickness) M₀ + s t F_y; the overturning moment is s (M₀ + s t F_y) = s M₀ − t T
//!   (N m/m), s = n_x, positive when the load tends to tip the wall over its toe towards the
//!   open side (debris resting on the top, and the cliff's drag down the back face, resist
//!   it);
//! - the point of application: the height above the toe where the resultant's line of action
//!   crosses the back face, y_a − y₀ = −M₀ / F_x (m), undefined (NaN) while the horizontal
//!   force is below 10⁻⁹ of the wall's weight scale ρ g h².

use serde::{Deserialize, Serialize};
use talus_pfem::Simulation;

use crate::scene::{Scene, WallSpec};

/// The columns a wall adds to `series.csv`, in order.
pub const WALL_COLUMNS: [&str; 4] = [
    "wall_normal_force",
    "wall_shear_force",
    "wall_force_height",
    "wall_overturning_moment",
];

/// The force on the wall in one state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallLoad {
    /// The normal force N (N/m), positive pushing the wall towards its open side.
    pub normal_force: f64,
    /// The shear force T (N/m), positive downwards.
    pub shear_force: f64,
    /// The height above the toe of the resultant's point of application on the back face (m);
    /// NaN (written `null`) without a horizontal force.
    pub force_height: f64,
    /// The overturning moment about the wall's toe, the foot of its front face (N m/m),
    /// positive tipping the wall over it towards its open side.
    pub overturning_moment: f64,
}

impl WallLoad {
    /// The series columns ([`WALL_COLUMNS`]).
    pub fn columns(&self) -> [f64; 4] {
        [
            self.normal_force,
            self.shear_force,
            self.force_height,
            self.overturning_moment,
        ]
    }
}

/// Reads the wall's load from a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct WallGauge {
    /// The wall's boundary among the simulation's.
    boundary: usize,
    spec: WallSpec,
    /// The horizontal force below which no point of application is given (N/m).
    small: f64,
}

impl WallGauge {
    /// The gauge of `scene`'s wall, if it has one of positive height.
    pub fn of(scene: &Scene) -> Option<Self> {
        let boundary = scene.wall_boundary()?;
        let spec = scene.walls.clone()?;
        let density = scene
            .materials
            .iter()
            .map(|m| m.density)
            .fold(0.0, f64::max);
        let g = scene.gravity[0].hypot(scene.gravity[1]);
        let small = 1e-9 * density * g * spec.height * spec.height;
        Some(Self {
            boundary,
            spec,
            small,
        })
    }

    /// The wall's specification.
    pub fn spec(&self) -> &WallSpec {
        &self.spec
    }

    /// The wall's load after the last step of `sim`.
    pub fn load(&self, sim: &Simulation) -> WallLoad {
        let fb = sim.boundary_forces()[self.boundary];
        let mb = sim.boundary_moments()[self.boundary];
        let n = self.spec.back_normal();
        let [x0, y0] = self.spec.toe;
        // The force on the wall and its moment about the toe.
        let f = [-fb[0], -fb[1]];
        let m0 = -(mb - (x0 * fb[1] - y0 * fb[0]));
        let force_height = if f[0].abs() > self.small {
            -m0 / f[0]
        } else {
            f64::NAN
        };
        let shear_force = fb[1];
        WallLoad {
            normal_force: fb[0] * n[0] + fb[1] * n[1],
            shear_force,
            force_height,
            overturning_moment: n[0] * m0 - self.spec.thickness * shear_force,
        }
    }

    /// How deep the body covers the wall in `sim`: the highest particle of the body over the
    /// wall's top (its x within the wall's thickness) above the top (m), and the highest
    /// particle within two spacings in front of the front face above the top (m); each
    /// `None` where there is no particle.
    pub fn cover(&self, sim: &Simulation) -> (Option<f64>, Option<f64>) {
        let w = &self.spec;
        let top = w.toe[1] + w.height;
        let (back, front) = match w.open_side {
            crate::scene::OpenSide::Left => (w.toe[0], w.toe[0] - w.thickness),
            crate::scene::OpenSide::Right => (w.toe[0], w.toe[0] + w.thickness),
        };
        let (lo, hi) = (back.min(front), back.max(front));
        let p = sim.particles();
        let mut over = None::<f64>;
        let mut before = None::<f64>;
        for k in 0..p.len() {
            let [x, y] = p.position[k];
            let reach = 2.0 * p.spacing[k];
            let ahead = match w.open_side {
                crate::scene::OpenSide::Left => x < front && x >= front - reach,
                crate::scene::OpenSide::Right => x > front && x <= front + reach,
            };
            if (lo..=hi).contains(&x) && y >= top {
                over = Some(over.map_or(y - top, |o| o.max(y - top)));
            }
            if ahead {
                before = Some(before.map_or(y - top, |o| o.max(y - top)));
            }
        }
        (over, before)
    }
}

/// The simulated time (s) over which the load's median gives its sustained peaks.
pub const MEDIAN_WINDOW: f64 = 0.1;

/// What a run measures of its wall as it goes: the peaks of each step's load, and of its
/// median over [`MEDIAN_WINDOW`].
///
/// A single step's contact forces include impulses: debris that lands on the wall is
/// stopped within one step (docs/retaining-walls.md). The median over 0.1 s (ten steps of
/// 0.01 s) passes over up to four such steps in ten: it is the sustained load.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WallTracker {
    /// The largest normal force of a step so far (N/m) and the simulated time of it (s).
    pub peak_normal_force: Option<(f64, f64)>,
    /// The largest overturning moment of a step so far (N m/m) and its time (s).
    pub peak_overturning_moment: Option<(f64, f64)>,
    /// The largest median normal force over [`MEDIAN_WINDOW`] so far (N/m), and the end of its
    /// window (s).
    #[serde(default)]
    pub peak_median_normal_force: Option<(f64, f64)>,
    /// The largest median overturning moment over [`MEDIAN_WINDOW`] so far (N m/m), and the end
    /// of its window (s).
    #[serde(default)]
    pub peak_median_overturning_moment: Option<(f64, f64)>,
    /// The recorded states within the last window: time, normal force, overturning moment.
    #[serde(default)]
    recent: std::collections::VecDeque<[f64; 3]>,
}

impl WallTracker {
    /// Takes the load at simulated time `t` into the peaks.
    pub fn record(&mut self, load: &WallLoad, t: f64) {
        let raise = |peak: &mut Option<(f64, f64)>, v: f64| {
            if v.is_finite() && peak.is_none_or(|(p, _)| v > p) {
                *peak = Some((v, t));
            }
        };
        raise(&mut self.peak_normal_force, load.normal_force);
        raise(&mut self.peak_overturning_moment, load.overturning_moment);
        self.recent
            .push_back([t, load.normal_force, load.overturning_moment]);
        // The states of the window (t − 0.1 s, t], with a rounding error's slack.
        while self
            .recent
            .front()
            .is_some_and(|r| r[0] <= t - MEDIAN_WINDOW * (1.0 - 1e-9))
        {
            self.recent.pop_front();
        }
        // A window only once the run has lasted as long.
        let first = self.recent.front().map_or(t, |r| r[0]);
        let full = t - first >= MEDIAN_WINDOW * (1.0 - 1e-6) - self.step_of_window();
        if full {
            let median = |i: usize| {
                let mut v: Vec<f64> = self.recent.iter().map(|r| r[i]).collect();
                v.sort_by(f64::total_cmp);
                let m = v.len() / 2;
                if v.len() % 2 == 1 {
                    v[m]
                } else {
                    0.5 * (v[m - 1] + v[m])
                }
            };
            let (mn, mm) = (median(1), median(2));
            raise(&mut self.peak_median_normal_force, mn);
            raise(&mut self.peak_median_overturning_moment, mm);
        }
    }

    /// Takes the load of a quasi-static state (numbered `state`) into the peaks: a state has
    /// no impulse, so its load is a sustained one and counts for the median peaks as well.
    pub fn record_quasi_static(&mut self, load: &WallLoad, state: f64) {
        let raise = |peak: &mut Option<(f64, f64)>, v: f64| {
            if v.is_finite() && peak.is_none_or(|(p, _)| v > p) {
                *peak = Some((v, state));
            }
        };
        raise(&mut self.peak_normal_force, load.normal_force);
        raise(&mut self.peak_overturning_moment, load.overturning_moment);
        raise(&mut self.peak_median_normal_force, load.normal_force);
        raise(
            &mut self.peak_median_overturning_moment,
            load.overturning_moment,
        );
    }

    /// The spacing of the window's states (s): the last interval between two.
    fn step_of_window(&self) -> f64 {
        let n = self.recent.len();
        if n < 2 {
            return 0.0;
        }
        self.recent[n - 1][0] - self.recent[n - 2][0]
    }
}

/// The wall's part of `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct WallSummary {
    /// The wall's height h (m).
    pub height: f64,
    /// h / H, H the cliff's height.
    pub height_over_h: f64,
    /// The wall's thickness (m).
    pub thickness: f64,
    /// The foot of its back face (m).
    pub toe: [f64; 2],
    /// The largest normal force of any step (N/m).
    pub peak_normal_force: Option<f64>,
    /// The simulated time of the largest normal force (s).
    pub peak_normal_force_time: Option<f64>,
    /// The largest overturning moment of any step (N m/m).
    pub peak_overturning_moment: Option<f64>,
    /// The simulated time of the largest overturning moment (s).
    pub peak_overturning_moment_time: Option<f64>,
    /// The largest median normal force over 0.1 s of simulated time ([`MEDIAN_WINDOW`]): the
    /// sustained load, without the impulses of single steps (N/m).
    pub peak_median_normal_force: Option<f64>,
    /// The largest median overturning moment over 0.1 s (N m/m).
    pub peak_median_overturning_moment: Option<f64>,
    /// The load at the end.
    pub final_load: WallLoad,
    /// The height of the highest particle over the wall's top above the top at the end (m;
    /// absent if none is over it).
    pub final_cover: Option<f64>,
    /// The height of the highest particle within two spacings in front of the wall above its
    /// top at the end (m; negative below the top, absent if none is there).
    pub final_front_deposit: Option<f64>,
    /// Whether the debris buries the wall at the end: particles lie over its top and the
    /// deposit in front of it reaches the top (within one spacing of the finest body).
    pub buried: bool,
}

impl WallSummary {
    /// The summary of a run of `scene` (cliff height `height`) that ended in `sim`.
    pub fn new(gauge: &WallGauge, tracker: &WallTracker, sim: &Simulation, height: f64) -> Self {
        let w = gauge.spec();
        let (cover, front) = gauge.cover(sim);
        let spacing = sim
            .particles()
            .spacing
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        WallSummary {
            height: w.height,
            height_over_h: w.height / height,
            thickness: w.thickness,
            toe: w.toe,
            peak_normal_force: tracker.peak_normal_force.map(|p| p.0),
            peak_normal_force_time: tracker.peak_normal_force.map(|p| p.1),
            peak_overturning_moment: tracker.peak_overturning_moment.map(|p| p.0),
            peak_overturning_moment_time: tracker.peak_overturning_moment.map(|p| p.1),
            peak_median_normal_force: tracker.peak_median_normal_force.map(|p| p.0),
            peak_median_overturning_moment: tracker.peak_median_overturning_moment.map(|p| p.0),
            final_load: gauge.load(sim),
            final_cover: cover,
            final_front_deposit: front,
            buried: cover.is_some() && front.is_some_and(|f| f >= -spacing),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(n: f64) -> WallLoad {
        WallLoad {
            normal_force: n,
            shear_force: 0.0,
            force_height: f64::NAN,
            overturning_moment: 2.0 * n,
        }
    }

    #[test]
    fn a_one_step_impulse_is_a_peak_of_the_steps_but_not_of_the_medians() {
        let mut t = WallTracker::default();
        // 1 N/m for a second, with one step of 100 N/m at 0.5 s; steps of 0.01 s.
        for i in 0..=100 {
            let time = 0.01 * f64::from(i);
            t.record(&load(if i == 50 { 100.0 } else { 1.0 }), time);
        }
        assert_eq!(t.peak_normal_force, Some((100.0, 0.5)));
        assert_eq!(t.peak_overturning_moment.map(|p| p.0), Some(200.0));
        // Ten steps a window: the impulse is one of ten, and no window's median sees it.
        let (median, _) = t.peak_median_normal_force.unwrap();
        assert_eq!(median, 1.0);
        let (moment, _) = t.peak_median_overturning_moment.unwrap();
        assert_eq!(moment, 2.0);
    }

    #[test]
    fn no_mean_before_the_window_has_passed() {
        let mut t = WallTracker::default();
        for i in 0..5 {
            t.record(&load(1.0), 0.01 * f64::from(i));
        }
        assert!(t.peak_median_normal_force.is_none());
        assert_eq!(t.peak_normal_force.map(|p| p.0), Some(1.0));
    }
}
