//! `cargo xtask region-bench`: the paused front run with and without the active region of
//! dynamic steps (docs/active-region.md).
//!
//! Each case is a front fixture on the paused clock, run twice in one process, one after
//! the other (so both settings meet the same machine): `[effects] active_region` off, then
//! on. The report sets the two side by side: the landslides (start WF/H, CR/H at their end),
//! the final CR/H and deposit (scree angle, core from Fisher-Lehmann), the mass, and the cost
//! (the wall time of the dynamic phases, summed from `series.csv`, and the mean active
//! fraction of the dynamic steps). It writes `target/bench-suite/region.md` and
//! `region.json`; the bars of issue "an active region in each dynamic step" are compared
//! there, not asserted.

use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
use talus_scenarios::output::read_csv;
use talus_scenarios::pfem::Hold;
use talus_scenarios::run::run;
use talus_scenarios::scene::{Scene, WeatheringSpec};

/// `region-bench` options.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// The fixtures to run (names under fixtures/scenes, without `.toml`), each on the
    /// paused clock. Default: the 2.5 m paused fixture.
    #[arg(long = "fixture", default_values_t = vec!["nonuniform-weathering-coarse-paused".to_string()])]
    pub fixtures: Vec<String>,
    /// Simulated time of each run (s); default the fixture's.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Only the runs with the region (reads the run without it from an earlier bench).
    #[arg(long)]
    pub reuse_whole: bool,
    /// How the region holds the particles outside it, one run each: `rest`, `predicted`.
    #[arg(long = "hold", default_values_t = vec!["rest".to_string()], value_parser = ["rest", "predicted"])]
    pub holds: Vec<String>,
    /// `[effects.region] acceleration` of the runs with `hold = "predicted"` (a fraction of
    /// g Δt); default the scene's or the engine's.
    #[arg(long)]
    pub acceleration: Option<f64>,
}

impl Options {
    /// The bench suite's case: the 1.38 m paused front to t = 5 s (the weathering to the
    /// first landslide and 3.9 s of it), whole, at rest and at the predicted motion with the
    /// seeds' threshold the balance check accepts on that mesh (docs/active-region.md).
    pub fn suite() -> Self {
        Self {
            fixtures: vec!["nonuniform-weathering-coarse-k1.00e10".to_string()],
            duration: Some(5.0),
            reuse_whole: false,
            holds: vec!["rest".to_string(), "predicted".to_string()],
            acceleration: Some(3e-4),
        }
    }
}

/// The cost bars: the mean active fraction of the dynamic steps below this...
const ACTIVE_FRACTION_BAR: f64 = 0.25;
/// ...and the dynamic phases' wall time divided by at least this.
const SPEED_UP_BAR: f64 = 3.0;

/// One run's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct RegionRun {
    /// Whether the region was on.
    pub active_region: bool,
    /// The region's hold (`rest`, `predicted`), if on.
    pub hold: Option<String>,
    /// `completed` or `stopped`.
    pub status: String,
    /// The landslides: (WF/H at their start, CR/H at their end, if they ended).
    pub landslides: Vec<(f64, Option<f64>)>,
    /// The final WF/H and CR/H.
    pub final_wf_over_h: f64,
    /// The final CR/H.
    pub final_crest_retreat_ratio: Option<f64>,
    /// The final scree angle (degrees).
    pub scree_angle_deg: Option<f64>,
    /// The core's mean distance from Fisher-Lehmann's, over H.
    pub core_over_h: Option<f64>,
    /// The mass at the start and at the end (kg/m).
    pub mass: [f64; 2],
    /// The run's solves.
    pub solves: u64,
    /// The run's interior-point iterations.
    pub iterations: u64,
    /// The run's wall time (s).
    pub wall_time: f64,
    /// The wall time of the steps taken in dynamic phases (s).
    pub dynamic_wall_time: f64,
    /// Steps in dynamic phases.
    pub dynamic_steps: usize,
    /// The region's summary, if on.
    pub region: Option<serde_json::Value>,
}

/// A case: a fixture run both ways.
#[derive(Debug, Clone, Serialize)]
pub struct RegionCase {
    /// The fixture.
    pub fixture: String,
    /// The spacing (m).
    pub spacing: f64,
    /// The height H (m).
    pub height: f64,
    /// The front's advance in one step over H: the bar on a landslide's start.
    pub step_advance_over_h: f64,
    /// Without the region.
    pub whole: RegionRun,
    /// With it, one run per hold.
    pub regions: Vec<RegionRun>,
}

/// Runs the cases and writes the report.
pub fn region_bench(root: &Path, options: &Options) -> Result<()> {
    run_cases(root, options)?;
    println!(
        "wrote {}",
        root.join("target/bench-suite/region.md").display()
    );
    Ok(())
}

/// The bench suite's section: [`Options::suite`] (with `quick`, the 2.5 m paused fixture
/// for its first second), its tables and bars; `region.md` has them too.
pub fn suite_section(root: &Path, quick: bool) -> Result<String> {
    let mut options = Options::suite();
    if quick {
        options.fixtures = vec!["nonuniform-weathering-coarse-paused".to_string()];
        options.duration = Some(1.0);
        options.acceleration = Some(1e-3);
    }
    let cases = run_cases(root, &options)?;
    Ok(format!(
        "\n## The active region of dynamic steps\n\nThe paused front with and without the \
         region, one run after the other (`cargo xtask region-bench`, `region.md`; \
         docs/active-region.md).\n\n{}",
        cases_markdown(&cases, "###")
    ))
}

/// Runs the cases, writing the report after each.
fn run_cases(root: &Path, options: &Options) -> Result<Vec<RegionCase>> {
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out)?;
    let mut cases = Vec::new();
    for fixture in &options.fixtures {
        let scene = crate::bench::load(root, fixture)?;
        let scene = paused(scene, options.duration);
        let spacing = scene.bodies.first().map_or(f64::NAN, |b| b.spacing);
        let height = 40.0;
        let dir = out.join("region").join(fixture);
        let whole_dir = dir.join("whole");
        let whole = if options.reuse_whole && whole_dir.join("summary.json").exists() {
            read_run(&whole_dir, None)?
        } else {
            one_run(&scene, None, &whole_dir)?
        };
        let mut regions = Vec::new();
        for hold in &options.holds {
            let mut scene = scene.clone();
            let mut params = scene.effects.region.unwrap_or_default();
            params.hold = Some(if hold == "predicted" {
                Hold::Predicted
            } else {
                Hold::Rest
            });
            if hold == "predicted" && options.acceleration.is_some() {
                params.acceleration = options.acceleration;
            }
            scene.effects.region = Some(params);
            regions.push(one_run(
                &scene,
                Some(hold),
                &dir.join(format!("region-{hold}")),
            )?);
        }
        cases.push(RegionCase {
            fixture: fixture.clone(),
            spacing,
            height,
            step_advance_over_h: step_advance(&scene) / height,
            whole,
            regions,
        });
        // Written after each case, so that a long bench leaves what it has.
        write_report(&out, &cases)?;
    }
    Ok(cases)
}

/// The scene on the paused clock, with `duration` if given.
fn paused(mut scene: Scene, duration: Option<f64>) -> Scene {
    if let Some(WeatheringSpec::Front { clock, .. }) = scene.weathering.as_mut() {
        *clock = talus_scenarios::pfem::front::ClockMode::Paused;
    }
    if let Some(d) = duration {
        scene.time.duration = d;
    }
    scene
}

/// The front's advance in one step (m): v_front κ Δt.
fn step_advance(scene: &Scene) -> f64 {
    match &scene.weathering {
        Some(WeatheringSpec::Front {
            front_speed,
            front_speed_per_year,
            time_scale,
            ..
        }) => {
            let v = front_speed
                .or(front_speed_per_year
                    .map(|v| v / talus_scenarios::pfem::material::SECONDS_PER_YEAR));
            v.unwrap_or(f64::NAN) * time_scale.unwrap_or(1.0) * scene.time.dt
        }
        _ => f64::NAN,
    }
}

/// Runs `scene` with the region on, holding by `hold`, or off (`None`) into `dir`.
fn one_run(scene: &Scene, hold: Option<&str>, dir: &Path) -> Result<RegionRun> {
    let mut scene = scene.clone();
    scene.effects.active_region = hold.is_some();
    if hold.is_none() {
        scene.effects.region = None;
    }
    let options = crate::bench::case_options(dir, false);
    println!(
        "region-bench: {} with the region {} ...",
        scene.info.name,
        hold.map_or("off".to_string(), |h| format!("holding at {h}"))
    );
    let summary = match run(&scene, &options) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("  stopped: {e}");
            let text = std::fs::read_to_string(dir.join("summary.json"))?;
            return read_run_text(&text, dir, hold);
        }
    };
    let text = serde_json::to_string(&summary)?;
    read_run_text(&text, dir, hold)
}

/// A run's numbers from its folder.
fn read_run(dir: &Path, hold: Option<&str>) -> Result<RegionRun> {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .with_context(|| format!("reading {}", dir.join("summary.json").display()))?;
    read_run_text(&text, dir, hold)
}

/// A run's numbers from its summary's text and its series.
fn read_run_text(text: &str, dir: &Path, hold: Option<&str>) -> Result<RegionRun> {
    let s: serde_json::Value = serde_json::from_str(text)?;
    let front = &s["front"];
    let series = read_csv(dir.join("series.csv"))?;
    let col = |name: &str| -> Result<Vec<f64>> {
        Ok(series
            .column(name)
            .with_context(|| format!("series.csv has no {name}"))?
            .to_vec())
    };
    let (t, phase, wall, cr) = (
        col("t")?,
        col("phase")?,
        col("wall_time")?,
        col("crest_retreat_ratio")?,
    );
    // A row's wall time goes to the phase of its step.
    let mut dynamic_wall_time = 0.0;
    let mut dynamic_steps = 0;
    for i in 1..t.len() {
        if phase[i] == 1.0 {
            dynamic_wall_time += wall[i] - wall[i - 1];
            dynamic_steps += 1;
        }
    }
    let at = |time: f64| -> Option<f64> {
        let i = t
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - time).abs().total_cmp(&(b.1 - time).abs()))?
            .0;
        cr[i].is_finite().then_some(cr[i])
    };
    let landslides = front["landslides"]
        .as_array()
        .map(|m| {
            m.iter()
                .map(|m| {
                    let wf = m["wf_over_h"].as_f64().unwrap_or(f64::NAN);
                    (wf, m["end"].as_f64().and_then(at))
                })
                .collect()
        })
        .unwrap_or_default();
    let mass = &front["balance"]["mass"];
    let deposit = &front["deposit"];
    Ok(RegionRun {
        active_region: hold.is_some(),
        hold: hold.map(str::to_string),
        status: s["status"].as_str().unwrap_or("?").to_string(),
        landslides,
        final_wf_over_h: front["final_wf_over_h"].as_f64().unwrap_or(f64::NAN),
        final_crest_retreat_ratio: front["final_crest_retreat_ratio"].as_f64(),
        scree_angle_deg: deposit["scree_angle_deg"].as_f64(),
        core_over_h: deposit["core_distance_mean_over_h"].as_f64(),
        mass: [
            mass[0].as_f64().unwrap_or(f64::NAN),
            mass[1].as_f64().unwrap_or(f64::NAN),
        ],
        solves: s["solves"].as_u64().unwrap_or(0),
        iterations: s["solver_iterations"].as_u64().unwrap_or(0),
        wall_time: s["wall_time"].as_f64().unwrap_or(f64::NAN),
        dynamic_wall_time,
        dynamic_steps,
        region: (!s["region"].is_null()).then(|| s["region"].clone()),
    })
}

/// The mean seeds of a selection by criterion, from the region's counters (a line under the
/// table, for the run with `hold`).
fn seed_line(hold: &str, stats: &serde_json::Value) -> String {
    let n = stats["selections"].as_f64().unwrap_or(0.0);
    let seeds = &stats["seeds"];
    let mean = |key: &str| seeds[key].as_f64().map(|v| v / n);
    if n == 0.0 {
        return String::new();
    }
    format!(
        "- hold {hold}, mean seeds of a selection: moving {} (by that alone {}), weakened {}, \
         near yield {}; all seeds {}, with their rings {}, of {} particles\n",
        opt(mean("moving"), 0),
        opt(mean("moving_only"), 0),
        opt(mean("weakened"), 0),
        opt(mean("yielding"), 0),
        opt(mean("seeds"), 0),
        opt(mean("active"), 0),
        opt(mean("particles"), 0),
    )
}

/// `x` to `digits` decimals, or a dash.
fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// Writes region.md and region.json.
fn write_report(out: &Path, cases: &[RegionCase]) -> Result<()> {
    std::fs::write(
        out.join("region.json"),
        serde_json::to_string_pretty(cases)?,
    )?;
    let md = format!(
        "# The active region against the whole program (paused front runs)\n\n{}",
        cases_markdown(cases, "##")
    );
    std::fs::write(out.join("region.md"), md)?;
    Ok(())
}

/// Every case's table, bars and counters, each case under a heading of `level` (`##`, …).
fn cases_markdown(cases: &[RegionCase], level: &str) -> String {
    let mut md = String::new();
    for c in cases {
        md += &format!("{level} {} (h = {} m)\n\n", c.fixture, c.spacing);
        md += &case_table(c);
        md += &case_bars(c);
        for r in &c.regions {
            if let Some(reg) = &r.region {
                md += &format!(
                    "Region counters, hold {}: `{}`\n\n",
                    r.hold.as_deref().unwrap_or("?"),
                    reg["stats"]
                );
            }
        }
    }
    md
}

/// One case's runs side by side.
fn case_table(c: &RegionCase) -> String {
    let runs: Vec<&RegionRun> = std::iter::once(&c.whole).chain(&c.regions).collect();
    let row = |name: &str, f: &dyn Fn(&RegionRun) -> String| {
        let cells: Vec<String> = runs.iter().map(|r| f(r)).collect();
        format!("| {name} | {} |\n", cells.join(" | "))
    };
    let mut md = String::from("| |");
    for r in &runs {
        md += &match &r.hold {
            None => " whole program |".to_string(),
            Some(h) => format!(" region, hold {h} |"),
        };
    }
    md += &format!("\n|{}\n", " --- |".repeat(runs.len() + 1));
    md += &row("status", &|r| r.status.clone());
    let n = runs
        .iter()
        .map(|r| r.landslides.len())
        .max()
        .unwrap_or(0)
        .min(3);
    for i in 0..n {
        md += &row(&format!("landslide {}", i + 1), &|r| {
            r.landslides.get(i).map_or("–".into(), |l| {
                format!("WF/H {:.5}, CR/H at end {}", l.0, opt(l.1, 5))
            })
        });
    }
    md += &row("landslides in all", &|r| r.landslides.len().to_string());
    md += &row("final WF/H, CR/H", &|r| {
        format!(
            "{:.4}, {}",
            r.final_wf_over_h,
            opt(r.final_crest_retreat_ratio, 6)
        )
    });
    md += &row("scree angle", &|r| {
        format!("{}°", opt(r.scree_angle_deg, 1))
    });
    md += &row("core from Fisher-Lehmann", &|r| {
        format!("{} H", opt(r.core_over_h, 3))
    });
    md += &row("mass change", &|r| {
        format!("{:.1e}", (r.mass[1] - r.mass[0]) / r.mass[0])
    });
    md += &row("solves / iterations", &|r| {
        format!("{} / {}", r.solves, r.iterations)
    });
    md += &row("wall time", &|r| format!("{:.1} s", r.wall_time));
    md += &row("dynamic wall time (steps)", &|r| {
        format!(
            "{:.1} s ({}; {:.2}× the whole program's speed)",
            r.dynamic_wall_time,
            r.dynamic_steps,
            c.whole.dynamic_wall_time / r.dynamic_wall_time
        )
    });
    md += &row("mean active fraction", &|r| match &r.region {
        Some(reg) => opt(reg["mean_active_fraction"].as_f64(), 3),
        None => "1".into(),
    });
    md += "\n";
    for r in &c.regions {
        if let Some(reg) = &r.region {
            md += &seed_line(r.hold.as_deref().unwrap_or("?"), &reg["stats"]);
        }
    }
    md + "\n"
}

/// One case's bars, each region run against the whole program: the landslides' starts
/// within one step's front advance, their ends within one spacing of CR/H, the final CR/H
/// within 0.03 H, the mass exact, and the cost bars. Measured, not asserted.
fn case_bars(c: &RegionCase) -> String {
    let verdict = |ok: bool| if ok { "holds" } else { "**misses**" };
    let mut md = String::from("| bar | hold | measured | |\n| --- | --- | --- | --- |\n");
    for r in &c.regions {
        let hold = r.hold.as_deref().unwrap_or("?");
        let n = r.landslides.len().min(c.whole.landslides.len()).min(3);
        let pairs = || c.whole.landslides.iter().zip(&r.landslides).take(n);
        let start = pairs().map(|(w, r)| (w.0 - r.0).abs()).fold(0.0, f64::max);
        let end = pairs()
            .filter_map(|(w, r)| Some((w.1? - r.1?).abs()))
            .fold(0.0, f64::max);
        let spacing = c.spacing / c.height;
        md += &format!(
            "| first {n} landslides start within one step's advance ({:.2e} H) | {hold} | {start:.2e} H | {} |\n",
            c.step_advance_over_h,
            verdict(start <= c.step_advance_over_h)
        );
        md += &format!(
            "| and end within one spacing ({spacing:.4} H) of CR/H | {hold} | {end:.2e} H | {} |\n",
            verdict(end <= spacing)
        );
        let cr = match (
            c.whole.final_crest_retreat_ratio,
            r.final_crest_retreat_ratio,
        ) {
            (Some(a), Some(b)) => (a - b).abs(),
            _ => f64::NAN,
        };
        md += &format!(
            "| final CR/H within 0.03 H | {hold} | {cr:.2e} H | {} |\n",
            verdict(cr <= 0.03)
        );
        let exact = r.mass[0] == r.mass[1];
        md += &format!(
            "| mass exact | {hold} | {:.1e} | {} |\n",
            (r.mass[1] - r.mass[0]) / r.mass[0],
            verdict(exact)
        );
        let fraction = r
            .region
            .as_ref()
            .and_then(|reg| reg["mean_active_fraction"].as_f64())
            .unwrap_or(f64::NAN);
        md += &format!(
            "| mean active fraction below {ACTIVE_FRACTION_BAR} | {hold} | {fraction:.3} | {} |\n",
            verdict(fraction < ACTIVE_FRACTION_BAR)
        );
        let speed_up = c.whole.dynamic_wall_time / r.dynamic_wall_time;
        md += &format!(
            "| dynamic wall time {SPEED_UP_BAR}× less | {hold} | {speed_up:.2}× | {} |\n",
            verdict(speed_up >= SPEED_UP_BAR)
        );
    }
    md + "\nOn the paper's cliff a landslide keeps most of the body accelerating above what the \
          balance check can hold, so the region is most of the body on either hold \
          (docs/active-region.md, \"What the tolerance asks of the seeds\").\n\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        hold: Option<&str>,
        starts: &[(f64, Option<f64>)],
        fraction: f64,
        dyn_wall: f64,
    ) -> RegionRun {
        RegionRun {
            active_region: hold.is_some(),
            hold: hold.map(str::to_string),
            status: "completed".into(),
            landslides: starts.to_vec(),
            final_wf_over_h: 0.1,
            final_crest_retreat_ratio: Some(0.2),
            scree_angle_deg: None,
            core_over_h: None,
            mass: [1.0, 1.0],
            solves: 1,
            iterations: 1,
            wall_time: dyn_wall,
            dynamic_wall_time: dyn_wall,
            dynamic_steps: 1,
            region: hold.map(|_| serde_json::json!({ "mean_active_fraction": fraction })),
        }
    }

    /// Each region run is held against the whole program: a landslide starting two steps'
    /// advance late misses, one within it holds; the cost bars read the active fraction and
    /// the dynamic phases' wall times.
    #[test]
    fn the_bars_compare_each_region_run_with_the_whole_program() {
        let whole = run(None, &[(0.06, Some(0.0625)), (0.1, Some(0.19))], 1.0, 90.0);
        let near = run(
            Some("rest"),
            &[(0.0605, Some(0.0625)), (0.1, Some(0.19))],
            0.2,
            20.0,
        );
        let late = run(
            Some("predicted"),
            &[(0.062, Some(0.0625)), (0.1, Some(0.3))],
            0.9,
            120.0,
        );
        let case = RegionCase {
            fixture: "f".into(),
            spacing: 2.5,
            height: 40.0,
            step_advance_over_h: 0.001,
            whole,
            regions: vec![near, late],
        };
        let md = case_bars(&case);
        let verdicts = |hold: &str| -> Vec<bool> {
            md.lines()
                .filter(|l| l.contains(&format!("| {hold} |")))
                .map(|l| !l.contains("misses"))
                .collect()
        };
        // Start, end, final CR/H, mass, active fraction, speed-up.
        assert_eq!(
            verdicts("rest"),
            [true, true, true, true, true, true],
            "{md}"
        );
        assert_eq!(
            verdicts("predicted"),
            [false, false, true, true, false, false],
            "{md}"
        );
    }

    /// The front's advance in a step is v_front κ Δt.
    #[test]
    fn a_steps_advance_is_the_sped_up_front_times_the_step() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let scene = crate::bench::load(&root, "nonuniform-weathering-coarse-k1.00e10").unwrap();
        let v = 0.01 / talus_scenarios::pfem::material::SECONDS_PER_YEAR;
        let expected = v * 1.0e10 * 0.01;
        assert!((step_advance(&scene) - expected).abs() < 1e-12 * expected);
    }
}
