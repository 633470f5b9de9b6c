//! What a run of a scene needs, found before anything is meshed: its particles (the bodies
//! filled exactly as the run fills them), an estimate of its peak memory and the most steps
//! or states it takes; and the refusals of a scene that needs more than it may have.

use super::{Scene, SceneError, SearchMethod, WeatheringSpec, build};

/// The most steps (or quasi-static states) a run may take without
/// [`ResourceLimits::allow_many_steps`]: 10⁷.
pub const MAX_STEPS: u64 = 10_000_000;

/// The memory of a run that does not depend on its size (bytes): the program, its tables and
/// the solver's fixed workspaces (measured 9.8 MB: see [`BYTES_PER_PARTICLE`]).
pub const BASE_MEMORY: u64 = 16 << 20;

/// The peak memory of a run per particle (bytes), above [`BASE_MEMORY`]: measured 14.0 kB on
/// the heaviest kind of run, a uniform-weathering bisection (docs/scenes.md). The
/// factorisation's fill grows a little faster than the particles (as N log N for a planar
/// mesh), so far above 10⁵ particles the estimate may be low by a few tens of percent.
pub const BYTES_PER_PARTICLE: u64 = 16 << 10;

/// What a run may use: its memory and whether it may take more than [`MAX_STEPS`] steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ResourceLimits {
    /// The most memory the run may need (bytes); `None` for the machine's available memory
    /// ([`machine_memory`]), and no limit where that is unknown.
    pub max_memory: Option<u64>,
    /// Allow more than [`MAX_STEPS`] steps or states (`talus --allow-many-steps`).
    pub allow_many_steps: bool,
}

/// A scene's needs, as [`Scene::resources`] finds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resources {
    /// The particles of the bodies, as the run creates them (bodies sharing an edge share
    /// its particles).
    pub particles: usize,
    /// The estimated peak memory of the run (bytes): [`BASE_MEMORY`] plus
    /// [`BYTES_PER_PARTICLE`] a particle.
    pub memory: u64,
    /// The most steps the run takes: ⌈duration / Δt⌉, or for uniform weathering the most
    /// quasi-static states its search can solve.
    pub steps: u64,
    /// The field that sets `steps`: `time.duration` or `weathering.decrement`.
    pub steps_field: &'static str,
    /// The field whose change shrinks the run the most: the spacing of the body with the
    /// most particles.
    pub spacing_field: usize,
}

/// The memory this machine has available now (bytes): `MemAvailable` of `/proc/meminfo`
/// (or `MemTotal` where the kernel does not give it) on Linux; `None` elsewhere or when it
/// cannot be read.
pub fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// `MemAvailable` (else `MemTotal`) of a `/proc/meminfo` text, in bytes.
pub(crate) fn parse_meminfo(text: &str) -> Option<u64> {
    let field = |name: &str| {
        text.lines().find_map(|line| {
            let rest = line.strip_prefix(name)?.strip_prefix(':')?;
            let kb: u64 = rest.trim().strip_suffix("kB")?.trim().parse().ok()?;
            kb.checked_mul(1024)
        })
    };
    field("MemAvailable").or_else(|| field("MemTotal"))
}

/// A byte count for messages: `1.5 GB`, `310 MB`.
pub fn format_bytes(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.0} MB", b / 1e6)
    } else {
        format!("{:.0} kB", b / 1e3)
    }
}

/// The needs of a valid scene (see [`Scene::resources`]).
pub(super) fn resources(scene: &Scene) -> Result<Resources, SceneError> {
    scene.validate()?;
    let (particles, body_counts) = build::count_particles(scene)?;
    let memory = BASE_MEMORY.saturating_add((particles as u64).saturating_mul(BYTES_PER_PARTICLE));
    let spacing_field = (0..body_counts.len())
        .max_by_key(|&i| (body_counts[i], std::cmp::Reverse(i)))
        .unwrap_or(0);
    let (steps, steps_field) = match &scene.weathering {
        Some(WeatheringSpec::Uniform {
            decrement,
            search,
            min_cohesion,
        }) => {
            let c0 = scene
                .materials
                .iter()
                .filter_map(|m| m.mohr_coulomb.map(|mc| mc.cohesion))
                .fold(0.0, f64::max);
            let span = (c0 - min_cohesion).max(0.0);
            let failures = scene.failure.map_or(1, |f| f.max_failures) as f64;
            let states = match search {
                // One state per decrement from c0 down to the floor, whatever the failures
                // (each search goes on from the failure's cohesion), and a state after each
                // failure.
                SearchMethod::Stepping => (span / decrement).ceil() + failures + 1.0,
                // Each failure: the top and the floor, then halvings of the bracket down to
                // the decrement.
                SearchMethod::Bisection => {
                    failures * ((span / decrement).max(1.0).log2().ceil() + 3.0)
                }
            };
            (saturating_count(states), "weathering.decrement")
        }
        _ => (scene.time.steps(), "time.duration"),
    };
    Ok(Resources {
        particles,
        memory,
        steps,
        steps_field,
        spacing_field,
    })
}

/// `x` rounded up to two significant digits (0.05946 → 0.06).
fn round_up(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let unit = 10f64.powf(x.log10().floor() - 1.0);
    (x / unit).ceil() * unit
}

/// A non-negative count as an integer, saturating (and NaN as the largest).
fn saturating_count(x: f64) -> u64 {
    if x.is_nan() || x >= u64::MAX as f64 {
        u64::MAX
    } else {
        x.max(0.0) as u64
    }
}

/// The refusals of a scene whose run needs more than `limits` allow, given its needs and the
/// memory available (`available`, bytes, when known).
pub(super) fn refusals(
    scene: &Scene,
    needs: &Resources,
    limits: &ResourceLimits,
    available: Option<u64>,
) -> Vec<SceneError> {
    let mut refusals = Vec::new();
    let limit = limits.max_memory.or(available);
    if let Some(limit) = limit
        && needs.memory > limit
    {
        let i = needs.spacing_field;
        let whose = if limits.max_memory.is_some() {
            "the limit set by --max-memory"
        } else {
            "the memory this machine has available"
        };
        // Memory grows with the particles, as 1/h²: the spacing that fits.
        let room = limit.saturating_sub(BASE_MEMORY) as f64 / BYTES_PER_PARTICLE as f64;
        let factor = (needs.particles as f64 / room.max(1.0)).sqrt();
        let h = scene.bodies.get(i).map_or(f64::NAN, |b| b.spacing);
        refusals.push(SceneError::invalid(
            format!("bodies[{i}].spacing"),
            format!(
                "the run would need about {} of memory for its {} particles, more than {} \
                 ({}); use a coarser spacing (about {} m or more), or give a larger \
                 --max-memory if the estimate is too cautious for this scene",
                format_bytes(needs.memory),
                needs.particles,
                whose,
                format_bytes(limit),
                super::validate::num(round_up(h * factor)),
            ),
        ));
    }
    if needs.steps > MAX_STEPS && !limits.allow_many_steps {
        let what = if needs.steps_field == "time.duration" {
            format!(
                "⌈duration / dt⌉ = {} steps",
                if needs.steps == u64::MAX {
                    "more than 10¹⁹".to_owned()
                } else {
                    needs.steps.to_string()
                }
            )
        } else {
            format!("up to {} quasi-static states", needs.steps)
        };
        refusals.push(SceneError::invalid(
            needs.steps_field,
            format!(
                "the run would take {what}, more than {MAX_STEPS}: check the units (seconds, \
                 pascals), or pass --allow-many-steps to run it anyway"
            ),
        ));
    }
    refusals
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meminfo_gives_the_available_memory_else_the_total() {
        let text = "MemTotal:       24000000 kB\nMemFree:  1000 kB\nMemAvailable:   22000000 kB\n";
        assert_eq!(parse_meminfo(text), Some(22_000_000 * 1024));
        assert_eq!(
            parse_meminfo("MemTotal:       8000 kB\n"),
            Some(8000 * 1024)
        );
        assert_eq!(parse_meminfo("nothing here"), None);
    }

    #[test]
    fn spacings_are_suggested_in_two_digits() {
        assert!((round_up(0.05946063801474286) - 0.06).abs() < 1e-15);
        assert!((round_up(1.234) - 1.3).abs() < 1e-12);
        assert!((round_up(2.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn byte_counts_read_as_units() {
        assert_eq!(format_bytes(1_500_000_000), "1.5 GB");
        assert_eq!(format_bytes(310_000_000), "310 MB");
        assert_eq!(format_bytes(5_000), "5 kB");
    }
}
