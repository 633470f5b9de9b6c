//! Weathering under a moving front, with the time scaling of the paper's section 6
//! (DESIGN.md §5).
//!
//! A weathering front parallel to the initially exposed surfaces moves inwards,
//! W_front = v_front · t_real. A particle at depth d below those surfaces, measured at its
//! initial (material) position, has damage D = clamp((W_front − d) / W_D, 0, 1) and cohesion
//! c = c0 (1 − D) (eqs. 21-22; [`talus_material::WeatheringFront`]).
//!
//! Weathering is far slower than a landslide, so the simulation speeds it up: while the
//! cliff is quasi-static, real time runs κ times faster than simulated time,
//! t_real = κ t_sim (eq. 23). As soon as any particle moves dynamically, weathering stops and
//! κ = 1 until the motion has died out; then κ is restored ([`ClockMode::Paused`]; with
//! [`ClockMode::Continuous`] t_real = κ t_sim throughout; [`ClockMode::Event`] is the limit
//! κ → 0, quasi-static states advancing the front between landslides). [`FrontClock`] keeps the two
//! times and the phase; "moving" and "at rest again" are decided by [`MotionThresholds`]:
//! the motion starts when the fastest particle exceeds `start_speed`, and ends when every
//! particle has stayed below `stop_speed` for `quiet_time` of simulated time. Which particles
//! are watched is the caller's choice: the scene runner watches those of the body (in some
//! triangle), not grains that have come off and are in flight. The gap
//! between the two speeds keeps the phase from flickering.
//!
//! [`FrontWeathering`] holds each particle's depth and intact cohesion and writes D and c
//! onto the particles for a given real time.

use talus_geometry::Polyline;
use talus_material::WeatheringFront;

use crate::error::{PfemError, invalid};
use crate::simulation::Simulation;

/// When the cliff counts as moving dynamically, and when as at rest again.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct MotionThresholds {
    /// A dynamic phase starts when some particle is faster than this (m/s). Default 0.5 m/s:
    /// a free fall reaches it in 0.05 s at g = 10 m/s², while the creep of a weathered face
    /// under the speed-up stays below it (docs/scenes.md, `[weathering]`).
    pub start_speed: f64,
    /// A dynamic phase ends when every particle has been slower than this (m/s) for
    /// `quiet_time`. Default 0.05 m/s, a tenth of the start speed.
    pub stop_speed: f64,
    /// How long (s of simulated time) every particle must stay below `stop_speed` for the
    /// motion to count as over. Default 0.2 s (20 steps of 0.01 s).
    pub quiet_time: f64,
    /// The area (m² per metre, of the particles' cells) that must move for a motion to count
    /// ([`FrontClock::observe_body`]): a phase starts when the particles faster than
    /// `start_speed` cover more than this, and its quiet time runs while those faster than
    /// `stop_speed` cover no more than this. Default 0: any particle of the body (the
    /// paper's "dynamic motion in any point").
    pub start_area: f64,
}

impl Default for MotionThresholds {
    fn default() -> Self {
        Self {
            start_speed: 0.5,
            stop_speed: 0.05,
            quiet_time: 0.2,
            start_area: 0.0,
        }
    }
}

impl MotionThresholds {
    /// Checks `0 < stop_speed ≤ start_speed < ∞` and `0 ≤ quiet_time < ∞`; the error names
    /// the field under `prefix` (e.g. `weathering.start_speed`).
    pub fn validate(&self, prefix: &str) -> Result<(), PfemError> {
        let name = |f: &str| {
            if prefix.is_empty() {
                f.to_string()
            } else {
                format!("{prefix}.{f}")
            }
        };
        if !(self.start_speed > 0.0 && self.start_speed.is_finite()) {
            return Err(invalid(
                name("start_speed"),
                format!(
                    "must be positive and finite (m/s), got {}",
                    self.start_speed
                ),
            ));
        }
        if !(self.stop_speed > 0.0 && self.stop_speed <= self.start_speed) {
            return Err(invalid(
                name("stop_speed"),
                format!(
                    "must be positive and at most start_speed = {} (m/s), got {}",
                    self.start_speed, self.stop_speed
                ),
            ));
        }
        if !(self.quiet_time >= 0.0 && self.quiet_time.is_finite()) {
            return Err(invalid(
                name("quiet_time"),
                format!(
                    "must be non-negative and finite (s), got {}",
                    self.quiet_time
                ),
            ));
        }
        if !(self.start_area >= 0.0 && self.start_area.is_finite()) {
            return Err(invalid(
                name("start_area"),
                format!(
                    "must be non-negative and finite (m²), got {}",
                    self.start_area
                ),
            ));
        }
        Ok(())
    }
}

/// The phase of a run under time scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Phase {
    /// Quasi-static: the front advances, t_real = κ t_sim.
    Weathering,
    /// Something moves dynamically: the front stops, t_real advances with t_sim (κ = 1).
    Dynamic,
}

/// How real time runs during a dynamic phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ClockMode {
    /// As the paper's section 6 describes it: while anything moves, weathering stops and
    /// t_real advances with t_sim (κ = 1); κ is restored when the motion has ended.
    #[default]
    Paused,
    /// t_real = κ t_sim throughout, whatever moves: the front never stops. The phases are
    /// still detected and reported. This is what the real times the paper reports in its
    /// section 7 amount to (e.g. 199.8 years at t_sim = 6.3 s with κ = 10⁹, after several
    /// landslides).
    Continuous,
    /// The limit κ → 0, an event-driven onset: while the cliff stands, the weathering phase
    /// is a sequence of quasi-static states that advance the front and take no simulated
    /// time; the first state with no admissible solution, or whose crest index passes the
    /// threshold, is bracketed in the front's depth by bisection, and the dynamic phase
    /// starts from the last admissible state with the front just past it
    /// ([`crate::campaign::Search::Event`]). Dynamic phases are as with [`ClockMode::Paused`].
    /// No κ enters: [`FrontParams::time_scale`] is 1.
    Event,
}

/// The parameters of front weathering with time scaling.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrontParams {
    /// v_front and W_D (eqs. 21-22).
    pub front: WeatheringFront,
    /// The speed-up ratio κ = t_real / t_sim of the weathering phases (eq. 23), ≥ 1; 1 for
    /// [`ClockMode::Event`], which steps no weathering phase in time.
    pub time_scale: f64,
    /// What counts as moving.
    pub motion: MotionThresholds,
    /// Whether weathering pauses while something moves.
    pub clock: ClockMode,
}

impl FrontParams {
    /// Checks κ ≥ 1 (finite) and the thresholds; the error names the field under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), PfemError> {
        let time_scale = || {
            if prefix.is_empty() {
                "time_scale".to_string()
            } else {
                format!("{prefix}.time_scale")
            }
        };
        if !(self.time_scale >= 1.0 && self.time_scale.is_finite()) {
            return Err(invalid(
                time_scale(),
                format!(
                    "the speed-up ratio κ must be at least 1 and finite, got {}",
                    self.time_scale
                ),
            ));
        }
        if self.clock == ClockMode::Event && self.time_scale != 1.0 {
            return Err(invalid(
                time_scale(),
                format!(
                    "the event clock is the limit κ → 0 and takes no κ, got {}",
                    self.time_scale
                ),
            ));
        }
        self.motion.validate(prefix)
    }
}

/// A change of phase seen by [`FrontClock::observe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseChange {
    /// A dynamic phase began (weathering stopped).
    MotionStarted,
    /// The motion died out (weathering resumed).
    MotionEnded,
}

/// The two clocks of a time-scaled run and its phase (eq. 23).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrontClock {
    params: FrontParams,
    t_real: f64,
    phase: Phase,
    /// Simulated time every particle has been below the stop speed in this dynamic phase.
    quiet_for: f64,
    /// Simulated time spent in weathering phases (s).
    weathering_time: f64,
    /// Dynamic phases begun.
    motions: u32,
}

impl FrontClock {
    /// A clock at t_real = 0, in the weathering phase.
    pub fn new(params: FrontParams) -> Result<Self, PfemError> {
        params.validate("")?;
        Ok(Self {
            params,
            t_real: 0.0,
            phase: Phase::Weathering,
            quiet_for: 0.0,
            weathering_time: 0.0,
            motions: 0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &FrontParams {
        &self.params
    }

    /// The real (physical) time t_real (s).
    pub fn real_time(&self) -> f64 {
        self.t_real
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The simulated time spent in weathering phases so far (s).
    pub fn weathering_time(&self) -> f64 {
        self.weathering_time
    }

    /// The number of dynamic phases begun so far.
    pub fn motions(&self) -> u32 {
        self.motions
    }

    /// The front's depth W_front = v_front t_real (m).
    pub fn front_depth(&self) -> f64 {
        self.params.front.front_depth(self.t_real)
    }

    /// Advances the real time over a step of simulated time `dt` (s): by κ dt while
    /// weathering (eq. 23), by dt during a dynamic phase ([`ClockMode::Paused`],
    /// [`ClockMode::Event`]) or κ dt ([`ClockMode::Continuous`]).
    pub fn advance(&mut self, dt: f64) {
        match (self.phase, self.params.clock) {
            (Phase::Weathering, _) => {
                self.t_real += self.params.time_scale * dt;
                self.weathering_time += dt;
            }
            (Phase::Dynamic, ClockMode::Paused | ClockMode::Event) => self.t_real += dt,
            (Phase::Dynamic, ClockMode::Continuous) => {
                self.t_real += self.params.time_scale * dt;
            }
        }
    }

    /// Sets the real time to `t_real` (s), in a weathering phase: the event clock's
    /// quasi-static states take the front to their depth without simulated time passing.
    /// The real time never runs back: an earlier `t_real` is an error.
    pub fn set_real_time(&mut self, t_real: f64) -> Result<(), PfemError> {
        if !(t_real >= self.t_real && t_real.is_finite()) {
            return Err(invalid(
                "t_real",
                format!(
                    "the real time runs forwards: {t_real} s after {} s",
                    self.t_real
                ),
            ));
        }
        self.t_real = t_real;
        Ok(())
    }

    /// Starts a dynamic phase now, whatever the speeds: the event clock's onset, found by
    /// its search rather than seen in the motion. Its end is seen as on the paused clock.
    pub fn start_motion(&mut self) -> PhaseChange {
        self.phase = Phase::Dynamic;
        self.quiet_for = 0.0;
        self.motions += 1;
        PhaseChange::MotionStarted
    }

    /// Looks at the state after a step of simulated time `dt` whose fastest particle moves
    /// at `max_speed` (m/s), and switches phase if the thresholds say so.
    pub fn observe(&mut self, max_speed: f64, dt: f64) -> Option<PhaseChange> {
        let m = self.params.motion;
        self.switch(max_speed > m.start_speed, max_speed < m.stop_speed, dt)
    }

    /// As [`observe`](Self::observe), from each particle's speed (m/s) and cell area (m²; 0
    /// for a particle in no triangle, which does not count): a motion starts when the
    /// particles faster than `start_speed` cover more than `start_area`, and is quiet while
    /// those faster than `stop_speed` cover no more than `start_area`.
    pub fn observe_body(&mut self, speeds: &[f64], areas: &[f64], dt: f64) -> Option<PhaseChange> {
        let m = self.params.motion;
        // The area of the meshed particles whose speed is `fast`.
        let area = |fast: &dyn Fn(f64) -> bool| -> f64 {
            (speeds.iter().zip(areas))
                .filter(|&(&s, &a)| fast(s) && a > 0.0)
                .map(|(_, &a)| a)
                .sum()
        };
        let starting = area(&|s| s > m.start_speed) > m.start_area;
        // Quiet: the particles at or above the stop speed cover no more than the area (with
        // no area, there are none: a sum of positive areas is positive).
        let quiet = area(&|s| s >= m.stop_speed) <= m.start_area;
        self.switch(starting, quiet, dt)
    }

    /// The phase switch: `starting` whether a motion starts now (in a weathering phase),
    /// `quiet` whether this step counts towards the quiet time (in a dynamic phase).
    fn switch(&mut self, starting: bool, quiet: bool, dt: f64) -> Option<PhaseChange> {
        let m = self.params.motion;
        match self.phase {
            Phase::Weathering => starting.then(|| self.start_motion()),
            Phase::Dynamic => {
                if quiet {
                    self.quiet_for += dt;
                } else {
                    self.quiet_for = 0.0;
                }
                // The quiet time is reached to within a part in 10⁹ of the step.
                if self.quiet_for + 1e-9 * dt >= m.quiet_time {
                    self.phase = Phase::Weathering;
                    self.quiet_for = 0.0;
                    return Some(PhaseChange::MotionEnded);
                }
                None
            }
        }
    }
}

/// The depth of each particle below the initially exposed surfaces, and its intact
/// cohesion: what a weathering front needs to damage the particles.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrontWeathering {
    /// Depth d_k (m) of each particle's initial position below the nearest exposed surface.
    depth: Vec<f64>,
    /// Intact cohesion c0 of each particle (Pa).
    intact: Vec<f64>,
}

impl FrontWeathering {
    /// The depths of `sim`'s particles below `exposed` (surface polylines with the material
    /// on their right, e.g. a face going up then the top going inland), taken at each
    /// particle's initial position: the smallest [`Polyline::depth`] over the polylines.
    /// Each particle's current cohesion is taken as its intact cohesion c0.
    pub fn new(sim: &Simulation, exposed: &[Polyline]) -> Result<Self, PfemError> {
        if exposed.is_empty() {
            return Err(invalid(
                "exposed",
                "at least one exposed surface polyline is needed",
            ));
        }
        let p = sim.particles();
        let depth = p
            .initial_position
            .iter()
            .map(|&x| {
                exposed
                    .iter()
                    .map(|s| s.depth(x))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Ok(Self {
            depth,
            intact: p.cohesion.clone(),
        })
    }

    /// The depth of each particle (m).
    pub fn depths(&self) -> &[f64] {
        &self.depth
    }

    /// Writes the damage D and the cohesion c0 (1 − D) at real time `t_real` (s) onto the
    /// particles (eqs. 21-22). The particle count must be the one the depths were taken
    /// for: under transport-limited conditions no particle is created or removed.
    pub fn apply(
        &self,
        sim: &mut Simulation,
        front: &WeatheringFront,
        t_real: f64,
    ) -> Result<(), PfemError> {
        let p = sim.particles_mut();
        if p.len() != self.depth.len() {
            return Err(invalid(
                "particles",
                format!(
                    "the front's depths are for {} particles, the body has {}",
                    self.depth.len(),
                    p.len()
                ),
            ));
        }
        for k in 0..p.len() {
            let d = front.damage(self.depth[k], t_real);
            p.damage[k] = d;
            p.cohesion[k] = self.intact[k] * (1.0 - d);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(kappa: f64) -> FrontClock {
        FrontClock::new(FrontParams {
            front: WeatheringFront::new(1e-3, 2.0).unwrap(),
            time_scale: kappa,
            motion: MotionThresholds::default(),
            clock: ClockMode::Paused,
        })
        .unwrap()
    }

    #[test]
    fn real_time_runs_kappa_times_faster_only_while_weathering() {
        let mut c = clock(1e4);
        c.advance(0.01);
        assert_eq!(c.real_time(), 100.0);
        assert!((c.front_depth() - 0.1).abs() < 1e-15);
        assert_eq!(c.observe(0.6, 0.01), Some(PhaseChange::MotionStarted));
        c.advance(0.01);
        assert_eq!(c.real_time(), 100.01);
        assert_eq!(c.phase(), Phase::Dynamic);
        assert_eq!(c.weathering_time(), 0.01);
    }

    #[test]
    fn motion_ends_after_the_quiet_time_below_the_stop_speed() {
        let mut c = clock(10.0);
        assert_eq!(c.observe(0.4, 0.01), None, "below the start speed");
        assert_eq!(c.observe(0.6, 0.01), Some(PhaseChange::MotionStarted));
        // Between the two speeds: still moving, and the quiet time does not count.
        for _ in 0..50 {
            assert_eq!(c.observe(0.1, 0.01), None);
        }
        for i in 0..20 {
            let change = c.observe(0.04, 0.01);
            if i < 19 {
                assert_eq!(change, None, "step {i}");
            } else {
                assert_eq!(change, Some(PhaseChange::MotionEnded));
            }
        }
        // A burst resets the quiet time.
        c.observe(1.0, 0.01);
        for _ in 0..10 {
            c.observe(0.01, 0.01);
        }
        c.observe(0.06, 0.01);
        for _ in 0..19 {
            assert_eq!(c.observe(0.0, 0.01), None);
        }
        assert_eq!(c.observe(0.0, 0.01), Some(PhaseChange::MotionEnded));
        assert_eq!(c.motions(), 2);
    }

    #[test]
    fn with_an_area_a_single_moving_grain_does_not_stop_the_front() {
        let mut c = FrontClock::new(FrontParams {
            front: WeatheringFront::new(1e-3, 2.0).unwrap(),
            time_scale: 10.0,
            motion: MotionThresholds {
                start_area: 5.0,
                ..MotionThresholds::default()
            },
            clock: ClockMode::Paused,
        })
        .unwrap();
        // One fast grain of 2 m², and a fast particle in no triangle: no motion.
        assert_eq!(
            c.observe_body(&[3.0, 9.0, 0.0], &[2.0, 0.0, 2.0], 0.01),
            None
        );
        // Three fast grains of 2 m² each: a motion.
        assert_eq!(
            c.observe_body(&[3.0, 3.0, 3.0], &[2.0, 2.0, 2.0], 0.01),
            Some(PhaseChange::MotionStarted)
        );
        // Quiet once no more than 5 m² moves faster than the stop speed.
        for _ in 0..19 {
            assert_eq!(
                c.observe_body(&[0.1, 0.1, 0.0], &[2.0, 2.0, 2.0], 0.01),
                None
            );
        }
        assert_eq!(
            c.observe_body(&[0.1, 0.1, 0.0], &[2.0, 2.0, 2.0], 0.01),
            Some(PhaseChange::MotionEnded)
        );
        // With no area, any particle of the body counts, one in no triangle does not.
        let mut c = clock(10.0);
        assert_eq!(c.observe_body(&[9.0, 0.0], &[0.0, 1.0], 0.01), None);
        assert_eq!(
            c.observe_body(&[0.0, 0.6], &[1.0, 1.0], 0.01),
            Some(PhaseChange::MotionStarted)
        );
    }

    #[test]
    fn a_continuous_clock_keeps_the_front_moving_through_a_dynamic_phase() {
        let mut c = FrontClock::new(FrontParams {
            front: WeatheringFront::new(1e-3, 2.0).unwrap(),
            time_scale: 1e4,
            motion: MotionThresholds::default(),
            clock: ClockMode::Continuous,
        })
        .unwrap();
        c.advance(0.01);
        assert_eq!(c.observe(0.6, 0.01), Some(PhaseChange::MotionStarted));
        c.advance(0.01);
        assert_eq!(c.phase(), Phase::Dynamic);
        assert_eq!(c.real_time(), 200.0, "κ dt in the dynamic phase too");
        assert!((c.front_depth() - 0.2).abs() < 1e-15);
        // Only the quasi-static step counts as weathering time.
        assert_eq!(c.weathering_time(), 0.01);
        assert_eq!(c.motions(), 1);
    }

    #[test]
    fn the_event_clock_is_set_by_its_states_and_paused_in_motion() {
        let front = WeatheringFront::new(1e-3, 2.0).unwrap();
        let params = FrontParams {
            front,
            time_scale: 1.0,
            motion: MotionThresholds::default(),
            clock: ClockMode::Event,
        };
        let mut c = FrontClock::new(params).unwrap();
        c.set_real_time(500.0).unwrap();
        assert!((c.front_depth() - 0.5).abs() < 1e-15);
        assert_eq!(c.phase(), Phase::Weathering);
        assert!(
            c.set_real_time(499.0)
                .unwrap_err()
                .to_string()
                .contains("t_real")
        );
        assert_eq!(c.start_motion(), PhaseChange::MotionStarted);
        assert_eq!((c.phase(), c.motions()), (Phase::Dynamic, 1));
        c.advance(0.01);
        assert_eq!(
            c.real_time(),
            500.01,
            "Δt of real time in motion, as paused"
        );
        // The motion ends as on the paused clock: 0.2 s below the stop speed.
        let ends = (0..20)
            .filter_map(|_| c.observe(0.0, 0.01))
            .collect::<Vec<_>>();
        assert_eq!(ends, [PhaseChange::MotionEnded]);
        // A κ other than 1 is refused by name.
        let e = FrontParams {
            time_scale: 1e10,
            ..params
        }
        .validate("weathering")
        .unwrap_err();
        assert!(e.to_string().contains("weathering.time_scale"), "{e}");
    }

    #[test]
    fn bad_thresholds_and_kappa_are_refused_by_name() {
        let front = WeatheringFront::new(1e-3, 2.0).unwrap();
        let bad = |time_scale: f64, motion: MotionThresholds| {
            let e = FrontParams {
                front,
                time_scale,
                motion,
                clock: ClockMode::Paused,
            }
            .validate("weathering")
            .unwrap_err();
            e.to_string()
        };
        let ok = MotionThresholds::default();
        assert!(bad(0.5, ok).contains("weathering.time_scale"));
        assert!(bad(f64::NAN, ok).contains("weathering.time_scale"));
        let m = MotionThresholds {
            stop_speed: 0.6,
            ..ok
        };
        assert!(bad(1e10, m).contains("weathering.stop_speed"));
        let m = MotionThresholds {
            start_speed: -1.0,
            ..ok
        };
        assert!(bad(1e10, m).contains("weathering.start_speed"));
        let m = MotionThresholds {
            quiet_time: f64::INFINITY,
            ..ok
        };
        assert!(bad(1e10, m).contains("weathering.quiet_time"));
        let m = MotionThresholds {
            start_area: -1.0,
            ..ok
        };
        assert!(bad(1e10, m).contains("weathering.start_area"));
    }
}
