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
    /// Only the run with the region (reads the run without it from an earlier bench).
    #[arg(long)]
    pub reuse_whole: bool,
}

/// One run's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct RegionRun {
    /// Whether the region was on.
    pub active_region: bool,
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
    /// Without the region.
    pub whole: RegionRun,
    /// With it.
    pub region: RegionRun,
}

/// Runs the cases and writes the report.
pub fn region_bench(root: &Path, options: &Options) -> Result<()> {
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out)?;
    let mut cases = Vec::new();
    for fixture in &options.fixtures {
        let scene = crate::bench::load(root, fixture)?;
        let scene = paused(scene, options.duration);
        let spacing = scene.bodies.first().map_or(f64::NAN, |b| b.spacing);
        let dir = out.join("region").join(fixture);
        let whole_dir = dir.join("whole");
        let whole = if options.reuse_whole && whole_dir.join("summary.json").exists() {
            read_run(&whole_dir, false)?
        } else {
            one_run(&scene, false, &whole_dir)?
        };
        let region = one_run(&scene, true, &dir.join("region"))?;
        let height = 40.0;
        cases.push(RegionCase {
            fixture: fixture.clone(),
            spacing,
            height,
            whole,
            region,
        });
        // Written after each case, so that a long bench leaves what it has.
        write_report(&out, &cases)?;
    }
    println!("wrote {}", out.join("region.md").display());
    Ok(())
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

/// Runs `scene` with the region `on` or off into `dir`.
fn one_run(scene: &Scene, on: bool, dir: &Path) -> Result<RegionRun> {
    let mut scene = scene.clone();
    scene.effects.active_region = on;
    let options = crate::bench::case_options(dir, false);
    println!(
        "region-bench: {} with active_region = {on} ...",
        scene.info.name
    );
    let summary = match run(&scene, &options) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("  stopped: {e}");
            let text = std::fs::read_to_string(dir.join("summary.json"))?;
            return read_run_text(&text, dir, on);
        }
    };
    let text = serde_json::to_string(&summary)?;
    read_run_text(&text, dir, on)
}

/// A run's numbers from its folder.
fn read_run(dir: &Path, on: bool) -> Result<RegionRun> {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .with_context(|| format!("reading {}", dir.join("summary.json").display()))?;
    read_run_text(&text, dir, on)
}

/// A run's numbers from its summary's text and its series.
fn read_run_text(text: &str, dir: &Path, on: bool) -> Result<RegionRun> {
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
        active_region: on,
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
        wall_time: s["wall_time"].as_f64().unwrap_or(f64::NAN),
        dynamic_wall_time,
        dynamic_steps,
        region: (!s["region"].is_null()).then(|| s["region"].clone()),
    })
}

/// The mean seeds of a selection by criterion, from the region's counters (a table row).
fn seed_line(stats: &serde_json::Value) -> String {
    let n = stats["selections"].as_f64().unwrap_or(0.0);
    let seeds = &stats["seeds"];
    let mean = |key: &str| seeds[key].as_f64().map(|v| v / n);
    if n == 0.0 {
        return String::new();
    }
    format!(
        "| mean seeds of a selection: moving (only), weakened, near yield; all seeds, with \
         rings, of particles | – | {} ({}), {}, {}; {}, {}, of {} |\n",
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
    let mut md =
        String::from("# The active region against the whole program (paused front runs)\n\n");
    for c in cases {
        md += &format!("## {} (h = {} m)\n\n", c.fixture, c.spacing);
        md += "| | whole program | active region |\n| --- | --- | --- |\n";
        let (w, r) = (&c.whole, &c.region);
        md += &format!("| status | {} | {} |\n", w.status, r.status);
        let n = w.landslides.len().max(r.landslides.len()).min(3);
        for i in 0..n {
            let f = |run: &RegionRun| {
                run.landslides.get(i).map_or("–".into(), |l| {
                    format!("WF/H {:.4}, CR/H at end {}", l.0, opt(l.1, 3))
                })
            };
            md += &format!("| landslide {} | {} | {} |\n", i + 1, f(w), f(r));
        }
        md += &format!(
            "| landslides in all | {} | {} |\n",
            w.landslides.len(),
            r.landslides.len()
        );
        md += &format!(
            "| final WF/H, CR/H | {:.4}, {} | {:.4}, {} |\n",
            w.final_wf_over_h,
            opt(w.final_crest_retreat_ratio, 3),
            r.final_wf_over_h,
            opt(r.final_crest_retreat_ratio, 3)
        );
        md += &format!(
            "| scree angle | {}° | {}° |\n",
            opt(w.scree_angle_deg, 1),
            opt(r.scree_angle_deg, 1)
        );
        md += &format!(
            "| core from Fisher-Lehmann | {} H | {} H |\n",
            opt(w.core_over_h, 3),
            opt(r.core_over_h, 3)
        );
        let dm = |run: &RegionRun| (run.mass[1] - run.mass[0]) / run.mass[0];
        md += &format!("| mass change | {:.1e} | {:.1e} |\n", dm(w), dm(r));
        md += &format!(
            "| wall time | {:.1} s | {:.1} s |\n",
            w.wall_time, r.wall_time
        );
        md += &format!(
            "| dynamic wall time ({} / {} steps) | {:.1} s | {:.1} s ({:.2}×) |\n",
            w.dynamic_steps,
            r.dynamic_steps,
            w.dynamic_wall_time,
            r.dynamic_wall_time,
            w.dynamic_wall_time / r.dynamic_wall_time
        );
        if let Some(reg) = &r.region {
            md += &format!(
                "| mean active fraction | 1 | {} |\n",
                opt(reg["mean_active_fraction"].as_f64(), 3)
            );
            md += &seed_line(&reg["stats"]);
            md += &format!("\nRegion counters: `{}`\n\n", reg["stats"]);
        }
    }
    std::fs::write(out.join("region.md"), md)?;
    Ok(())
}
