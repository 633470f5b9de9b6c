//! The transport-limited cliff of the paper's section 6 run to the end of its evolution, on
//! the paused and event clocks: the bars of the second pass and what accuracy costs.
//!
//! Each mesh of `--evolution-meshes` (default 2.5, 1.38 and 0.92 m) runs the event scene;
//! the 1.38 m and 0.92 m meshes also run the paused clock at κ = 0.5 and 1.0 × 10¹⁰, and the
//! 1.38 m mesh the event scene at each Δt of `--evolution-dts` (default 0.02, 0.01 and
//! 0.005 s). The scenes are the fixtures `nonuniform-weathering-{coarse,fine}-{event,k0.50e10,
//! k1.00e10}` (1.38 and 0.92 m), other spacings on the coarse ones. `--evolution-until WF/H`
//! stops every case there instead of at the end of the evolution (a short run of the
//! machinery; the end-of-evolution bars then miss). Cases run cheapest first into
//! `evolution/<case>/`, each once; `--evolution-reuse` reads a case's `case.json`, which the
//! bench writes after a completed run, instead of running it again.
//!
//! The bars (issue "Transport-limited recession, second pass"), on the 1.38 and 0.92 m
//! meshes at Δt = 0.01 s:
//! - κ: the paused κ = 0.5 and 1.0 × 10¹⁰ runs' CR/H against WF/H within 0.05 of each other
//!   over WF/H < 0.4, and each within 0.05 of the event run;
//! - at the end of the evolution, at rest: scree 30° ± 4°, the free face within 10° of the
//!   original at every landslide end where it is exposed, the undisturbed core within 0.1 H
//!   of the Fisher-Lehmann core on average, particles and mass exact, no particle below the
//!   base by more than 1% of the spacing, and the two drift bars (the undisturbed zone's area
//!   within 1% of its particles' m/ρ; the body's area change that bulking does not explain
//!   within 3%);
//! - cost: the 1.38 m event run in under 20 minutes, the 0.92 m one in under 90.
//!
//! The accuracy-cost table and `evolution-cost.svg` give, for every event run, the final
//! CR/H, scree angle and core distance against the wall time.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use talus_scenarios::output::{LinePlot, PALETTE, Series, Style, read_csv, write_figure};
use talus_scenarios::run::{RunError, Summary, run};
use talus_scenarios::scene::{Scene, Until, WeatheringSpec};

use crate::bench::Bar;
use crate::front::{compare_curves, crest_curve};

/// The paused clock's two κ.
const KAPPAS: [f64; 2] = [0.5e10, 1.0e10];

/// The meshes the bars are set on (m).
const BAR_MESHES: [f64; 2] = [1.38, 0.92];

/// The Δt of the bars' runs (s), the fixtures'.
const BAR_DT: f64 = 0.01;

/// The κ comparison covers WF/H below this, on a grid of this step.
const WF_LIMIT: f64 = 0.4;
const WF_STEP: f64 = 0.005;

/// The bar of each κ comparison: max |Δ(CR/H)|.
const CREST_BAR: f64 = 0.05;

/// The scree angle and its tolerance (degrees).
const SCREE_ANGLE: [f64; 2] = [30.0, 4.0];

/// The bar of the core's mean distance from the Fisher-Lehmann core, over H.
const CORE_BAR: f64 = 0.1;

/// The bar of the deepest final penetration of the base, over the mean spacing.
const PENETRATION_BAR: f64 = 0.01;

/// The bar of the relative mass change ("exact", up to rounding).
const MASS_BAR: f64 = 1e-12;

/// The cost bars of the event runs: (spacing m, wall seconds).
const COST_BARS: [(f64, f64); 2] = [(1.38, 1200.0), (0.92, 5400.0)];

/// The options of the section-6 evolution cases (see the module documentation).
#[derive(Debug, Clone, clap::Args)]
pub struct EvolutionOptions {
    /// The meshes' spacings (m).
    #[arg(long = "evolution-meshes", value_delimiter = ',', default_values_t = [2.5, 1.38, 0.92])]
    pub meshes: Vec<f64>,
    /// The time steps of the 1.38 m event runs (s).
    #[arg(long = "evolution-dts", value_delimiter = ',', default_values_t = [0.02, 0.01, 0.005])]
    pub dts: Vec<f64>,
    /// Stops every case at this WF/H instead of at the end of the evolution.
    #[arg(long = "evolution-until")]
    pub until: Option<f64>,
    /// Reads a case's earlier completed run (`case.json`) instead of running it again.
    #[arg(long = "evolution-reuse")]
    pub reuse: bool,
    /// The cone-solver backend of every case (`clarabel` or `structured`; default the
    /// scenes' own, the structured backend).
    #[arg(long = "evolution-backend")]
    pub backend: Option<String>,
}

/// One case to run.
#[derive(Debug)]
pub struct Spec {
    /// The case's identifier (also its folder under `evolution/`).
    pub id: String,
    /// Particle spacing h (m).
    pub spacing: f64,
    /// The clock: `event`, or `paused` with κ.
    pub time_scale: Option<f64>,
    /// Δt (s).
    pub dt: f64,
    /// The scene.
    pub scene: Scene,
}

/// One measured case, as `case.json` holds it.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Case {
    /// The case's identifier.
    pub id: String,
    /// Particle spacing h (m).
    pub spacing: f64,
    /// κ of the paused clock; absent on the event clock.
    pub time_scale: Option<f64>,
    /// Δt (s).
    pub dt: f64,
    /// Particles.
    pub particles: usize,
    /// `completed` or `stopped`.
    pub status: String,
    /// Why the run stopped, if it did.
    pub stop_reason: Option<String>,
    /// How the run ended (`end-of-evolution`, `cap`, `until`, `duration`, …).
    pub end: Option<String>,
    /// Landslides.
    pub landslides: usize,
    /// WF/H at the end.
    pub final_wf_over_h: Option<f64>,
    /// CR/H at the end.
    pub final_crest_retreat_ratio: Option<f64>,
    /// The deposit at rest at the end.
    pub at_rest: bool,
    /// The final scree angle (degrees).
    pub scree_angle_deg: Option<f64>,
    /// The free face within 10° of the original at every landslide end where exposed.
    pub face_parallel_at_every_end: Option<bool>,
    /// The core's mean distance from the Fisher-Lehmann core over H.
    pub core_distance_mean_over_h: Option<f64>,
    /// Particles at the start and at the end.
    pub particle_counts: [usize; 2],
    /// (mass_end − mass_start) / mass_start.
    pub mass_change: f64,
    /// The deepest final penetration of a rigid boundary over the mean spacing.
    pub final_penetration_ratio: f64,
    /// The undisturbed zone's meshed area over its particles' m/ρ, less 1, at the end.
    pub undisturbed_drift: f64,
    /// Whether that is within its bar (1%), as the run judged it.
    pub undisturbed_within_bar: bool,
    /// The body's area change that bulking does not explain, over the starting area.
    pub unexplained_drift: f64,
    /// Whether that is within its bar (3%), as the run judged it.
    pub unexplained_within_bar: bool,
    /// The whole run's wall time (s).
    pub wall_time: f64,
    /// Wall time in the solver (s).
    pub solve_time: f64,
    /// Steps.
    pub steps: u64,
    /// Interior-point iterations.
    pub solver_iterations: u64,
    /// Solves the structured backend handed to Clarabel.
    pub solver_fallbacks: u64,
    /// The backend (`clarabel` or `structured`).
    pub backend: String,
    /// Whether the active region was on.
    pub active_region: bool,
    /// [WF/H, CR/H] per step with a crest, from `series.csv`.
    pub curve: Vec<[f64; 2]>,
}

/// The cases and their bars.
#[derive(Debug, Clone, Serialize)]
pub struct Results {
    /// The measured cases, cheapest first.
    pub cases: Vec<Case>,
    /// The bars.
    pub bars: Vec<Bar>,
    /// The WF/H every case stopped at, if not the end of the evolution.
    pub until: Option<f64>,
}

/// The fixture a case of `spacing` and clock starts from: the 0.92 m ones at 0.92 m, the
/// 1.38 m ones otherwise.
fn fixture(spacing: f64, time_scale: Option<f64>) -> String {
    let mesh = if (spacing - 0.92).abs() < 1e-9 {
        "fine"
    } else {
        "coarse"
    };
    match time_scale {
        None => format!("nonuniform-weathering-{mesh}-event"),
        Some(k) => format!("nonuniform-weathering-{mesh}-k{:.2}e10", k / 1e10),
    }
}

/// The cases of `options`, cheapest first: by spacing (largest first), then event before
/// paused, then Δt (largest first).
pub fn cases(root: &Path, options: &EvolutionOptions) -> Result<Vec<Spec>> {
    let mut meshes = options.meshes.clone();
    meshes.sort_by(|a, b| b.total_cmp(a));
    meshes.dedup();
    let mut dts = options.dts.clone();
    dts.sort_by(|a, b| b.total_cmp(a));
    dts.dedup();
    let mut specs = Vec::new();
    for &h in &meshes {
        if !(h.is_finite() && h > 0.0) {
            bail!("--evolution-meshes: {h} is not a positive spacing");
        }
        let bar_mesh = BAR_MESHES.iter().any(|&b| (b - h).abs() < 1e-9);
        let mut runs: Vec<(Option<f64>, f64)> = Vec::new();
        if (h - 1.38).abs() < 1e-9 {
            runs.extend(dts.iter().map(|&dt| (None, dt)));
        } else {
            runs.push((None, BAR_DT));
        }
        if bar_mesh {
            runs.extend(KAPPAS.iter().map(|&k| (Some(k), BAR_DT)));
        }
        for (time_scale, dt) in runs {
            specs.push(spec(root, options, h, time_scale, dt)?);
        }
    }
    Ok(specs)
}

/// One case: the fixture of `h` and the clock, at spacing `h` and Δt `dt`.
fn spec(
    root: &Path,
    options: &EvolutionOptions,
    h: f64,
    time_scale: Option<f64>,
    dt: f64,
) -> Result<Spec> {
    if !(dt.is_finite() && dt > 0.0) {
        bail!("--evolution-dts: {dt} is not a positive time step");
    }
    let name = fixture(h, time_scale);
    let mut scene = crate::bench::load(root, &name)?;
    scene.bodies[0].spacing = h;
    scene.time.dt = dt;
    if let Some(wf) = options.until {
        match scene.weathering.as_mut() {
            Some(WeatheringSpec::Front {
                until, until_cap, ..
            }) => {
                *until = Some(Until::WfOverH(wf));
                *until_cap = None;
            }
            _ => bail!("{name}: not a front-weathering scene"),
        }
    }
    if let Some(b) = &options.backend {
        let backend = serde_json::from_value(serde_json::Value::from(b.as_str()));
        scene.solver.backend = Some(backend.with_context(|| {
            format!("--evolution-backend: `{b}` is not clarabel or structured")
        })?);
    }
    let clock = time_scale.map_or("event".to_owned(), |k| format!("k{:.2}e10", k / 1e10));
    let id = format!("h{h}-{clock}-dt{dt}");
    scene.info.name = format!("evolution-{id}");
    Ok(Spec {
        id,
        spacing: h,
        time_scale,
        dt,
        scene,
    })
}

/// The options of `cargo xtask evolution-bench`.
#[derive(Debug, clap::Args)]
pub struct BenchOptions {
    /// The cases.
    #[command(flatten)]
    pub cases: EvolutionOptions,
    /// Also writes the plots as PNG.
    #[arg(long)]
    pub png: bool,
}

/// `cargo xtask evolution-bench`: the cases of `options` into `target/bench-suite/`, with
/// `evolution.md`, `evolution.json` and the plots; fails naming every bar that misses.
pub fn evolution_bench(root: &Path, options: &BenchOptions) -> Result<()> {
    let out = root.join("target/bench-suite");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let r = run_evolution(root, &out, &options.cases)?;
    let md = out.join("evolution.md");
    std::fs::write(&md, report_section(&r)).with_context(|| format!("writing {}", md.display()))?;
    let json = out.join("evolution.json");
    let text = serde_json::to_string_pretty(&r)? + "\n";
    std::fs::write(&json, text).with_context(|| format!("writing {}", json.display()))?;
    write_plots(&out, &r, options.png)?;
    println!("written to {} and {}", md.display(), json.display());
    let missed: Vec<&Bar> = r.bars.iter().filter(|b| !b.pass).collect();
    for b in &missed {
        eprintln!("MISS: {}: {}", b.name, b.measured);
    }
    if !missed.is_empty() {
        bail!("{} of {} bars missed", missed.len(), r.bars.len());
    }
    Ok(())
}

/// Runs the cases of `options` into `out/evolution/` and holds them against the bars.
pub fn run_evolution(root: &Path, out: &Path, options: &EvolutionOptions) -> Result<Results> {
    let specs = cases(root, options)?;
    eprintln!(
        "section 6 to the end of the evolution: {} case(s), one after another",
        specs.len()
    );
    let mut cases = Vec::new();
    for spec in &specs {
        let case = measure(&out.join("evolution").join(&spec.id), spec, options.reuse)?;
        eprintln!(
            "  {}: {} ({}), WF/H {}, CR/H {}, scree {}°, {:.0} s",
            case.id,
            case.status,
            case.end.as_deref().unwrap_or("-"),
            opt(case.final_wf_over_h, 3),
            opt(case.final_crest_retreat_ratio, 3),
            opt(case.scree_angle_deg, 1),
            case.wall_time
        );
        cases.push(case);
    }
    let bars = bars(&cases);
    Ok(Results {
        cases,
        bars,
        until: options.until,
    })
}

/// Runs one case into `dir` (or, with `reuse`, reads its completed earlier run) and
/// measures it from the run's typed summary and its `series.csv`.
fn measure(dir: &Path, spec: &Spec, reuse: bool) -> Result<Case> {
    let record = dir.join("case.json");
    if reuse {
        let earlier = std::fs::read_to_string(&record)
            .ok()
            .and_then(|t| serde_json::from_str::<Case>(&t).ok());
        if let Some(case) = earlier.filter(|c| c.status == "completed") {
            eprintln!(
                "  {}: reading the earlier run in {}",
                spec.id,
                dir.display()
            );
            return Ok(case);
        }
    }
    eprintln!(
        "  {}: h = {} m, Δt = {} s, {}…",
        spec.id,
        spec.spacing,
        spec.dt,
        spec.time_scale
            .map_or("event clock".to_owned(), |k| format!("paused, κ = {k:.2e}"))
    );
    let case = match run(&spec.scene, &crate::bench::case_options(dir, true)) {
        Ok(summary) => case_of(spec, &summary, dir)?,
        Err(RunError::Stopped {
            summary: Some(summary),
            ..
        }) => case_of(spec, &summary, dir)?,
        Err(e @ RunError::Stopped { .. }) => stopped(spec, e.to_string()),
        Err(e) => return Err(e).with_context(|| format!("running case {}", spec.id)),
    };
    let text = serde_json::to_string_pretty(&case)?;
    std::fs::write(&record, text + "\n")
        .with_context(|| format!("writing {}", record.display()))?;
    Ok(case)
}

/// The case of a completed run.
fn case_of(spec: &Spec, s: &Summary, dir: &Path) -> Result<Case> {
    let f = s
        .front
        .as_ref()
        .with_context(|| format!("case {}: the summary has no front part", spec.id))?;
    let table = read_csv(dir.join("series.csv"))
        .with_context(|| format!("reading case {}'s series.csv", spec.id))?;
    let column = |name: &str| {
        table
            .column(name)
            .with_context(|| format!("case {}: series.csv has no {name}", spec.id))
    };
    let curve = crest_curve(column("wf_over_h")?, column("crest_retreat_ratio")?);
    let b = &f.balance;
    let deposit = f.deposit.as_ref();
    Ok(Case {
        id: spec.id.clone(),
        spacing: spec.spacing,
        time_scale: spec.time_scale,
        dt: spec.dt,
        particles: s.particles,
        status: s.status.clone(),
        stop_reason: s.failure.clone(),
        end: Some(f.end.clone()),
        landslides: f.landslides.len(),
        final_wf_over_h: Some(f.final_wf_over_h),
        final_crest_retreat_ratio: f.final_crest_retreat_ratio,
        at_rest: f.final_at_rest,
        scree_angle_deg: deposit.map(|d| d.scree_angle_deg),
        face_parallel_at_every_end: f.face_parallel_at_every_end,
        core_distance_mean_over_h: deposit.and_then(|d| d.core_distance_mean_over_h),
        particle_counts: b.particles,
        mass_change: b.mass_change(),
        final_penetration_ratio: b.final_penetration_ratio(),
        undisturbed_drift: f.final_state.drift.undisturbed_drift,
        undisturbed_within_bar: f.final_state.drift.undisturbed_within_bar,
        unexplained_drift: f.final_state.drift.unexplained_drift,
        unexplained_within_bar: f.final_state.drift.unexplained_within_bar,
        wall_time: s.wall_time,
        solve_time: s.solve_time,
        steps: s.steps,
        solver_iterations: s.solver_iterations,
        solver_fallbacks: s.solver_fallbacks,
        backend: serde_json::to_value(spec.scene.solver_settings()?.backend)?
            .as_str()
            .unwrap_or_default()
            .to_owned(),
        active_region: spec.scene.effects.active_region,
        curve,
    })
}

/// The case of a run the solver stopped: its reason and no numbers.
fn stopped(spec: &Spec, reason: String) -> Case {
    Case {
        id: spec.id.clone(),
        spacing: spec.spacing,
        time_scale: spec.time_scale,
        dt: spec.dt,
        status: "stopped".into(),
        stop_reason: Some(reason),
        mass_change: f64::NAN,
        final_penetration_ratio: f64::NAN,
        undisturbed_drift: f64::NAN,
        unexplained_drift: f64::NAN,
        wall_time: f64::NAN,
        solve_time: f64::NAN,
        ..Case::default()
    }
}

/// The case of `cases` on mesh `h` at the bars' Δt with the clock `time_scale`.
fn find(cases: &[Case], h: f64, time_scale: Option<f64>) -> Option<&Case> {
    cases.iter().find(|c| {
        (c.spacing - h).abs() < 1e-9 && (c.dt - BAR_DT).abs() < 1e-12 && c.time_scale == time_scale
    })
}

/// Every bar of the meshes in `cases` that the bars are set on.
pub fn bars(cases: &[Case]) -> Vec<Bar> {
    let mut bars = Vec::new();
    for h in BAR_MESHES {
        if !cases.iter().any(|c| (c.spacing - h).abs() < 1e-9) {
            continue;
        }
        let [a, b] = KAPPAS.map(|k| find(cases, h, Some(k)));
        let event = find(cases, h, None);
        for (x, y) in [(a, b), (a, event), (b, event)] {
            bars.push(kappa_bar(h, x, y));
        }
        for c in [event, a, b].into_iter().flatten() {
            end_bars(c, &mut bars);
        }
        if let Some(&(_, limit)) = COST_BARS.iter().find(|(s, _)| (s - h).abs() < 1e-9) {
            let (measured, pass) = match event {
                Some(c) if c.status == "completed" => (
                    format!("{:.0} s ({}{})", c.wall_time, c.backend, region(c)),
                    c.wall_time < limit,
                ),
                Some(c) => (format!("{}: {}", c.status, reason(c)), false),
                None => ("not run".into(), false),
            };
            let name = format!("{h} m event: wall time under {:.0} min", limit / 60.0);
            bars.push(Bar::new(name, measured, pass));
        }
    }
    bars
}

/// ", active region" if the case ran with one.
fn region(c: &Case) -> &'static str {
    if c.active_region {
        ", active region"
    } else {
        ""
    }
}

/// Why a case has no numbers.
fn reason(c: &Case) -> &str {
    c.stop_reason.as_deref().unwrap_or("no reason given")
}

/// The label of a case's clock.
fn clock(c: &Case) -> String {
    c.time_scale
        .map_or("event".to_owned(), |k| format!("κ = {:.2}e10", k / 1e10))
}

/// max |ΔCR/H| of two cases over WF/H < 0.4 against the bar.
fn kappa_bar(h: f64, x: Option<&Case>, y: Option<&Case>) -> Bar {
    let (name, measured, pass) = match (x, y) {
        (Some(x), Some(y)) => {
            let name = format!("{h} m: CR/H of {} against {}", clock(x), clock(y));
            match compare_curves(&x.curve, &y.curve, WF_STEP, WF_LIMIT) {
                Some((max, at, top, _)) => {
                    let short = if top < WF_LIMIT - 1e-12 {
                        format!(", only WF/H < {top:.3} reached")
                    } else {
                        String::new()
                    };
                    (
                        name,
                        format!("max |Δ| {max:.4} at WF/H {at:.3}{short}"),
                        max < CREST_BAR && short.is_empty(),
                    )
                }
                None => (name, "no common WF/H range".into(), false),
            }
        }
        _ => (
            format!("{h} m: CR/H of two clocks"),
            "a case did not run".into(),
            false,
        ),
    };
    Bar::new(
        format!("{name} within {CREST_BAR} over WF/H < {WF_LIMIT}"),
        measured,
        pass,
    )
}

/// The end-of-evolution bars of one case, onto `bars`.
fn end_bars(c: &Case, bars: &mut Vec<Bar>) {
    let who = format!("{} m {}", c.spacing, clock(c));
    if c.status != "completed" {
        let measured = format!("{}: {}", c.status, reason(c));
        bars.push(Bar::new(format!("{who}: completed"), measured, false));
        return;
    }
    let end = c.end.as_deref().unwrap_or("-");
    let mut bar = |what: &str, measured: String, pass: bool| {
        bars.push(Bar::new(format!("{who}: {what}"), measured, pass));
    };
    bar(
        "the end of the evolution reached, at rest",
        format!("ended by {end}, at rest: {}", c.at_rest),
        end == "end-of-evolution" && c.at_rest,
    );
    bar(
        &format!("scree {}° ± {}°", SCREE_ANGLE[0], SCREE_ANGLE[1]),
        opt(c.scree_angle_deg, 2),
        c.scree_angle_deg
            .is_some_and(|a| (a - SCREE_ANGLE[0]).abs() <= SCREE_ANGLE[1]),
    );
    bar(
        "free face within 10° of the original at every landslide end where exposed",
        format!("{:?}", c.face_parallel_at_every_end),
        c.face_parallel_at_every_end == Some(true),
    );
    bar(
        &format!("core within {CORE_BAR} H of Fisher-Lehmann"),
        opt(c.core_distance_mean_over_h, 4),
        c.core_distance_mean_over_h.is_some_and(|d| d < CORE_BAR),
    );
    let [n0, n1] = c.particle_counts;
    bar(
        "particles and mass exact",
        format!("{n0} → {n1} particles, Δm/m {:.1e}", c.mass_change),
        n0 == n1 && c.mass_change.abs() <= MASS_BAR,
    );
    bar(
        &format!("no particle below the base by more than {PENETRATION_BAR} h"),
        format!("{:.2e} h", c.final_penetration_ratio),
        c.final_penetration_ratio <= PENETRATION_BAR,
    );
    bar(
        "undisturbed zone's area within 1% of its m/ρ",
        format!("{:+.3}%", 100.0 * c.undisturbed_drift),
        c.undisturbed_within_bar,
    );
    bar(
        "area change that bulking does not explain within 3%",
        format!("{:+.3}%", 100.0 * c.unexplained_drift),
        c.unexplained_within_bar,
    );
}

/// `x` to `digits` decimals, or `-`.
fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The section of the bench report.
pub fn report_section(r: &Results) -> String {
    let mut md =
        String::from("\n## Section 6 to the end of the evolution (paused and event clocks)\n\n");
    md.push_str(
        "The 40 m cliff under a weathering front, the debris kept, run until its free face is \
         buried and the deposit at rest (capped at WF/H = 1.2). The event clock is the limit \
         κ → 0; the paused clock runs at κ = 0.5 and 1.0 × 10¹⁰. One run per case.\n\n",
    );
    if let Some(wf) = r.until {
        md.push_str(&format!(
            "**Every case stopped at WF/H = {wf}** (`--evolution-until`): the end-of-evolution \
             bars cannot hold on these runs.\n\n"
        ));
    }
    md.push_str("### What accuracy costs\n\n");
    md.push_str("| case | h (m) | clock | Δt (s) | particles | end | landslides | WF/H | CR/H | scree (°) | core / H | steps | iterations | fallbacks | backend | wall (s) | solver (s) |\n");
    md.push_str(&format!("|{}\n", " --- |".repeat(17)));
    for c in &r.cases {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}{} | {:.0} | {:.0} |\n",
            c.id,
            c.spacing,
            clock(c),
            c.dt,
            c.particles,
            c.end.as_deref().unwrap_or(&c.status),
            c.landslides,
            opt(c.final_wf_over_h, 3),
            opt(c.final_crest_retreat_ratio, 3),
            opt(c.scree_angle_deg, 1),
            opt(c.core_distance_mean_over_h, 3),
            c.steps,
            c.solver_iterations,
            c.solver_fallbacks,
            c.backend,
            region(c),
            c.wall_time,
            c.solve_time
        ));
    }
    md.push_str("\n### Bars\n\n| bar | measured | |\n| --- | --- | --- |\n");
    for b in &r.bars {
        let mark = if b.pass { "pass" } else { "**MISS**" };
        md.push_str(&format!("| {} | {} | {mark} |\n", b.name, b.measured));
    }
    if r.bars.is_empty() {
        md.push_str("| (no case on the 1.38 or 0.92 m mesh ran) | | |\n");
    }
    md.push_str(
        "\nPlot: `evolution-cost.svg` (the event runs' final CR/H, scree angle / 100° and core \
         distance / H against the wall time); `evolution-crest-retreat.svg` (CR/H against WF/H \
         of every case).\n",
    );
    md
}

/// A number read off a case.
type Measure = fn(&Case) -> Option<f64>;

/// Writes `evolution-cost.svg` and `evolution-crest-retreat.svg` (and PNG if `png`).
pub fn write_plots(out: &Path, r: &Results, png: bool) -> Result<()> {
    let events: Vec<&Case> = (r.cases.iter())
        .filter(|c| c.time_scale.is_none() && c.wall_time.is_finite())
        .collect();
    let measures: [(&str, Measure); 3] = [
        ("final CR/H", |c| c.final_crest_retreat_ratio),
        ("scree angle / 100°", |c| {
            c.scree_angle_deg.map(|a| a / 100.0)
        }),
        ("core distance / H", |c| c.core_distance_mean_over_h),
    ];
    let mut cost = LinePlot::new(
        "Section 6, event clock: results against wall time",
        "wall time (s)",
        "value",
    );
    cost.log_x = true;
    for (i, (name, value)) in measures.iter().enumerate() {
        let points: Vec<[f64; 2]> = (events.iter())
            .filter_map(|c| value(c).map(|v| [c.wall_time, v]))
            .collect();
        if !points.is_empty() {
            let series = Series::new(*name, points, Style::Markers);
            cost = cost.with_series(series.with_colour(PALETTE[i % PALETTE.len()]));
        }
    }
    if !cost.series.is_empty() {
        write_figure(out.join("evolution-cost.svg"), &cost, png)?;
    }
    let mut crest = LinePlot::new(
        "Section 6: crest retreat against the front",
        "WF / H",
        "CR / H",
    );
    for (i, c) in r.cases.iter().filter(|c| !c.curve.is_empty()).enumerate() {
        let series = Series::new(c.id.clone(), c.curve.clone(), Style::Line);
        crest = crest.with_series(series.with_colour(PALETTE[i % PALETTE.len()]));
    }
    if !crest.series.is_empty() {
        write_figure(out.join("evolution-crest-retreat.svg"), &crest, png)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A completed case on `h` with the clock `k` whose CR/H is `slope` WF/H, every
    /// end-of-evolution bar held.
    fn case(h: f64, k: Option<f64>, slope: f64) -> Case {
        let curve = (0..=100).map(|i| [i as f64 * 0.005, slope * i as f64 * 0.005]);
        Case {
            id: format!("{h}-{k:?}"),
            spacing: h,
            time_scale: k,
            dt: BAR_DT,
            particles: 100,
            status: "completed".into(),
            stop_reason: None,
            end: Some("end-of-evolution".into()),
            landslides: 5,
            final_wf_over_h: Some(0.5),
            final_crest_retreat_ratio: Some(0.5 * slope),
            at_rest: true,
            scree_angle_deg: Some(31.0),
            face_parallel_at_every_end: Some(true),
            core_distance_mean_over_h: Some(0.05),
            particle_counts: [100, 100],
            mass_change: 0.0,
            final_penetration_ratio: 0.001,
            undisturbed_drift: 0.002,
            undisturbed_within_bar: true,
            unexplained_drift: -0.01,
            unexplained_within_bar: true,
            wall_time: 600.0,
            solve_time: 500.0,
            steps: 1000,
            solver_iterations: 10_000,
            solver_fallbacks: 0,
            backend: "clarabel".into(),
            active_region: false,
            curve: curve.collect(),
        }
    }

    #[test]
    fn cases_run_cheapest_first_and_only_the_bar_meshes_run_paused() {
        let root = crate::workspace_root();
        let options = EvolutionOptions {
            meshes: vec![0.92, 2.5, 1.38],
            dts: vec![0.01, 0.02],
            until: Some(0.1),
            reuse: false,
            backend: Some("structured".into()),
        };
        let ids: Vec<String> = cases(&root, &options)
            .unwrap()
            .into_iter()
            .map(|s| s.id)
            .collect();
        assert_eq!(
            ids,
            [
                "h2.5-event-dt0.01",
                "h1.38-event-dt0.02",
                "h1.38-event-dt0.01",
                "h1.38-k0.50e10-dt0.01",
                "h1.38-k1.00e10-dt0.01",
                "h0.92-event-dt0.01",
                "h0.92-k0.50e10-dt0.01",
                "h0.92-k1.00e10-dt0.01",
            ]
        );
        let bad = EvolutionOptions {
            backend: Some("fast".into()),
            ..options
        };
        assert!(
            cases(&root, &bad)
                .unwrap_err()
                .to_string()
                .contains("--evolution-backend")
        );
    }

    #[test]
    fn bars_hold_on_agreeing_runs_and_name_what_misses() {
        let mut cases = vec![
            case(1.38, None, 0.30),
            case(1.38, Some(0.5e10), 0.32),
            case(1.38, Some(1.0e10), 0.31),
        ];
        let bars = bars(&cases);
        // Three κ comparisons, eight end bars per case, and the cost.
        assert_eq!(bars.len(), 3 + 3 * 8 + 1);
        assert!(bars.iter().all(|b| b.pass), "{bars:#?}");

        // κ = 0.5's CR/H grows as 0.45 WF/H, 0.056 above κ = 1's and 0.06 above the event
        // run's at WF/H = 0.4; its scree is too steep; the event run is too slow.
        cases[1].curve.iter_mut().for_each(|p| p[1] = 0.45 * p[0]);
        cases[1].scree_angle_deg = Some(35.0);
        cases[0].wall_time = 1300.0;
        let missed: Vec<String> = bars_missed(&cases);
        assert_eq!(
            missed,
            [
                "1.38 m: CR/H of κ = 0.50e10 against κ = 1.00e10 within 0.05 over WF/H < 0.4",
                "1.38 m: CR/H of κ = 0.50e10 against event within 0.05 over WF/H < 0.4",
                "1.38 m κ = 0.50e10: scree 30° ± 4°",
                "1.38 m event: wall time under 20 min",
            ]
        );

        // A stopped run misses its own bars and the comparisons it is in.
        cases[2] = stopped(
            &Spec {
                id: "x".into(),
                spacing: 1.38,
                time_scale: Some(1.0e10),
                dt: BAR_DT,
                scene: Scene::from_file(
                    crate::workspace_root()
                        .join("fixtures/scenes/nonuniform-weathering-coarse-k1.00e10.toml"),
                )
                .unwrap(),
            },
            "the solver gave up".into(),
        );
        let missed = bars_missed(&cases);
        assert!(
            missed.contains(&"1.38 m κ = 1.00e10: completed".to_owned()),
            "{missed:#?}"
        );
    }

    fn bars_missed(cases: &[Case]) -> Vec<String> {
        bars(cases)
            .into_iter()
            .filter(|b| !b.pass)
            .map(|b| b.name)
            .collect()
    }

    #[test]
    fn a_case_record_reads_back() {
        let c = case(0.92, Some(1.0e10), 0.3);
        let text = serde_json::to_string(&c).unwrap();
        let back: Case = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
    }
}
