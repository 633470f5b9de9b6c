//! Validation of a scene: every value checked, every problem named by its field's path.

use talus_pfem::conic::{ConicError, Settings};
use talus_pfem::geometry::primitives::{closest_point_on_segment, distance, orient2d};
use talus_pfem::geometry::{GeometryError, MAX_COORDINATE, MAX_FILL_PARTICLES, Polygon};
use talus_pfem::material::{ElasticParams, MaterialError, MaterialParams, MohrCoulombParams};
use talus_pfem::recession::Resurface;
use talus_pfem::{Inertia, PfemError, Remeshing};

use super::{
    Benchmark, DebrisHandling, MaterialSpec, Scene, SceneError, SolverParams, WeatheringSpec,
};

/// The most halvings of a step: 2²⁰ sub-steps of one step is already far past useful.
const MAX_HALVINGS: u32 = 20;

/// The problems found so far.
#[derive(Default)]
struct Problems(Vec<SceneError>);

impl Problems {
    fn push(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        self.0.push(SceneError::invalid(field, reason));
    }

    fn positive(&mut self, field: impl Into<String>, value: f64) {
        if !value.is_finite() {
            self.push(field, format!("must be a finite number, got {value}"));
        } else if !(value > 0.0) {
            self.push(field, format!("must be positive, got {value}"));
        }
    }

    fn non_negative(&mut self, field: impl Into<String>, value: f64) {
        if !value.is_finite() {
            self.push(field, format!("must be a finite number, got {value}"));
        } else if !(value >= 0.0) {
            self.push(field, format!("must be at least 0, got {value}"));
        }
    }

    fn in_range(&mut self, field: impl Into<String>, value: f64, lo: f64, hi: f64, what: &str) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.push(field, format!("must satisfy {what}, got {value}"));
        }
    }

    fn points(&mut self, field: &str, points: &[[f64; 2]]) -> bool {
        let mut ok = true;
        for (i, p) in points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                self.push(
                    format!("{field}[{i}]"),
                    format!("is not finite: ({}, {})", p[0], p[1]),
                );
                ok = false;
            } else if p[0].abs().max(p[1].abs()) > MAX_COORDINATE {
                self.push(
                    format!("{field}[{i}]"),
                    format!("has a coordinate above {MAX_COORDINATE:e} m in magnitude"),
                );
                ok = false;
            }
        }
        ok
    }

    /// Checks a name's characters and that no earlier entry of `section` has it.
    fn name(&mut self, section: &str, index: usize, name: &str, earlier: &[Option<&str>]) {
        let field = format!("{section}[{index}].name");
        if let Err(reason) = check_name(name) {
            self.push(field, reason);
        } else if let Some(j) = earlier.iter().position(|e| *e == Some(name)) {
            self.push(
                field,
                format!("\"{name}\" is already the name of {section}[{j}]"),
            );
        }
    }
}

/// Names are non-empty and use lower-case letters, digits, `-`, `_` and `.` (not first: a
/// name must not make a hidden folder or `..`).
fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("must not be empty".into());
    }
    if name.starts_with('.')
        || !name.chars().all(|c| {
            c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_' || c == '.'
        })
    {
        return Err(format!(
            "must use only lower-case letters, digits, '-', '_' and '.' (not first), got \"{name}\""
        ));
    }
    Ok(())
}

/// Every problem of `scene`, in the order of its sections.
pub(super) fn problems(scene: &Scene) -> Vec<SceneError> {
    let mut p = Problems::default();

    // [scene]
    if let Err(reason) = check_name(&scene.info.name) {
        p.push("scene.name", reason);
    }

    // [time]
    let t = &scene.time;
    p.positive("time.dt", t.dt);
    p.positive("time.duration", t.duration);
    if t.dt > t.duration && t.duration > 0.0 && t.duration.is_finite() {
        p.push(
            "time.dt",
            format!(
                "must not exceed time.duration ({} s), got {} s",
                t.duration, t.dt
            ),
        );
    }
    for (field, theta) in [("time.theta1", t.theta1), ("time.theta2", t.theta2)] {
        if !(theta > 0.0 && theta <= 1.0) {
            p.push(field, format!("must satisfy 0 < θ ≤ 1, got {theta}"));
        }
    }

    // gravity
    if !(scene.gravity[0].is_finite() && scene.gravity[1].is_finite()) {
        p.push(
            "gravity",
            format!(
                "must be finite, got [{}, {}]",
                scene.gravity[0], scene.gravity[1]
            ),
        );
    }

    // [effects]
    let e = &scene.effects;
    if e.remeshing == Remeshing::Every(0) {
        p.push("effects.remeshing.every", "must be at least 1, got 0");
    }
    if e.plasticity == Some(true) && scene.materials.iter().all(|m| m.mohr_coulomb.is_none()) {
        p.push(
            "effects.plasticity",
            "is on, but no material has a [mohr_coulomb] table",
        );
    }
    if e.contact == Some(true) && scene.boundaries.is_empty() {
        p.push(
            "effects.contact",
            "is on, but the scene has no [[boundaries]]",
        );
    }

    // [[materials]]
    if scene.materials.is_empty() {
        p.push("materials", "the scene has no materials");
    }
    let mut names = Vec::new();
    for (i, m) in scene.materials.iter().enumerate() {
        p.name("materials", i, &m.name, &names);
        names.push(Some(m.name.as_str()));
        p.0.extend(material_problems(m, &format!("materials[{i}]")).1);
    }

    // [[bodies]]
    if scene.bodies.is_empty() {
        p.push("bodies", "the scene has no bodies");
    }
    let mut names = Vec::new();
    let mut polygons: Vec<Option<Polygon>> = Vec::new();
    for (i, b) in scene.bodies.iter().enumerate() {
        let field = format!("bodies[{i}]");
        p.name("bodies", i, &b.name, &names);
        names.push(Some(b.name.as_str()));
        if scene.material_index(&b.material).is_none() {
            let known: Vec<String> = scene
                .materials
                .iter()
                .map(|m| format!("\"{}\"", m.name))
                .collect();
            let known = if known.is_empty() {
                "there are none".to_owned()
            } else {
                format!("the materials are {}", known.join(", "))
            };
            p.push(
                format!("{field}.material"),
                format!("no material named \"{}\" ({known})", b.material),
            );
        }
        p.positive(format!("{field}.spacing"), b.spacing);
        let polygon = if p.points(&format!("{field}.polygon"), &b.polygon) {
            Polygon::new(b.polygon.clone())
                .map_err(|e| p.0.push(polygon_error(&format!("{field}.polygon"), e)))
                .ok()
        } else {
            None
        };
        if let Some(polygon) = polygon
            .as_ref()
            .filter(|_| b.spacing > 0.0 && b.spacing.is_finite())
        {
            let (lo, hi) = polygon.bounding_box();
            let h = b.spacing;
            let estimate = (hi[0] - lo[0] + h) * (hi[1] - lo[1] + h) / (h * h * 0.75f64.sqrt())
                + polygon.perimeter() / h;
            if estimate > MAX_FILL_PARTICLES as f64 {
                p.push(
                    format!("{field}.spacing"),
                    format!(
                        "{h} m would give about {estimate:.3e} particles, more than the limit \
                         {MAX_FILL_PARTICLES} (the spacing is in metres)"
                    ),
                );
            }
        }
        polygons.push(polygon);
    }
    for j in 0..polygons.len() {
        for i in 0..j {
            let overlapping = match (&polygons[i], &polygons[j]) {
                (Some(a), Some(b)) => overlap(a, b),
                _ => false,
            };
            if overlapping {
                p.push(
                    format!("bodies[{j}].polygon"),
                    format!(
                        "overlaps bodies[{i}] (\"{}\"); bodies may share edges but not area",
                        scene.bodies[i].name
                    ),
                );
            }
        }
    }

    // [[boundaries]]
    let mut names = Vec::new();
    for (i, b) in scene.boundaries.iter().enumerate() {
        let field = format!("boundaries[{i}]");
        p.name("boundaries", i, &b.name, &names);
        names.push(Some(b.name.as_str()));
        let vertices = format!("{field}.vertices");
        let mut ok = p.points(&vertices, &b.vertices);
        if b.vertices.len() < 2 {
            p.push(
                &vertices,
                format!("needs at least 2 vertices, got {}", b.vertices.len()),
            );
            ok = false;
        }
        for k in 1..b.vertices.len() {
            if b.vertices[k] == b.vertices[k - 1] {
                p.push(
                    format!("{vertices}[{k}]"),
                    format!("repeats vertex {}: segments need a length", k - 1),
                );
                ok = false;
            }
        }
        if let Err(PfemError::InvalidInput { field, reason }) =
            b.contact.validate(&format!("{field}.contact"))
        {
            p.push(field, reason);
        }
        if !ok {
            continue;
        }
        // A body behind the boundary: the polyline is most likely written backwards.
        for (j, polygon) in polygons.iter().enumerate() {
            let Some(polygon) = polygon else { continue };
            let tolerance = 1e-3 * scene.bodies[j].spacing.abs();
            let behind = polygon
                .vertices()
                .iter()
                .find_map(|&v| depth_behind(&b.vertices, v).filter(|&d| d > tolerance));
            if let Some(depth) = behind {
                p.push(
                    &vertices,
                    format!(
                        "bodies[{j}] (\"{}\") lies on the right-hand side of this boundary (a \
                         vertex {depth:.3} m behind it); walking from the first vertex to the \
                         last, the bodies must be on the left: reverse the vertices?",
                        scene.bodies[j].name
                    ),
                );
            }
        }
    }

    // [[supports]]
    let mut names = Vec::new();
    for (i, s) in scene.supports.iter().enumerate() {
        let field = format!("supports[{i}]");
        if let Some(name) = &s.name {
            p.name("supports", i, name, &names);
        }
        names.push(s.name.as_deref());
        p.points(&format!("{field}.vertices"), &s.vertices);
        if s.vertices.is_empty() {
            p.push(
                format!("{field}.vertices"),
                "needs at least 1 vertex, got 0",
            );
        }
        if let Some(tolerance) = s.tolerance {
            p.positive(format!("{field}.tolerance"), tolerance);
        }
    }

    // [mesh]
    if let Some(alpha) = scene.mesh.alpha {
        p.in_range("mesh.alpha", alpha, 1.0, 3.0, "1 ≤ α ≤ 3");
    }

    // [solver]
    let s = &scene.solver;
    if let Err(e) = solver_settings(s) {
        p.0.push(e);
    }
    if let Some(n) = s.max_halvings.filter(|&n| n > MAX_HALVINGS) {
        p.push(
            "solver.max_halvings",
            format!("must be at most {MAX_HALVINGS}, got {n}"),
        );
    }
    if s.friction_iterations == Some(0) {
        p.push("solver.friction_iterations", "must be at least 1, got 0");
    }
    if let Some(t) = s.slip_tolerance {
        p.positive("solver.slip_tolerance", t);
    }
    if let Some(t) = s.pressure_tolerance
        && !(t > 0.0 && t < 1.0)
    {
        p.push(
            "solver.pressure_tolerance",
            format!("must lie in (0, 1), got {t}"),
        );
    }

    if let Some(r) = s.yield_radius_floor {
        p.non_negative("solver.yield_radius_floor", r);
    }

    // [scaling]
    if let Some(stress) = scene.scaling.stress {
        p.positive("scaling.stress", stress);
    }
    if let Some(length) = scene.scaling.length {
        p.positive("scaling.length", length);
    }

    // [output]
    p.non_negative("output.frame_interval", scene.output.frame_interval);
    p.non_negative("output.series_interval", scene.output.series_interval);

    // [weathering], [failure], [debris]
    weathering_problems(scene, &mut p);

    // [benchmark]
    if let Some(Benchmark::UniformWeathering { .. }) = scene.benchmark
        && scene.weathering.is_none()
    {
        p.push(
            "benchmark.kind",
            "\"uniform-weathering\" needs a [weathering] table with model = \"uniform\"",
        );
    }
    if let Some(Benchmark::SlidingBlock {
        slope_deg,
        friction_deg,
        cohesion,
        interface_area,
        mass,
    }) = scene.benchmark
    {
        if !(slope_deg > 0.0 && slope_deg < 90.0) {
            p.push(
                "benchmark.slope_deg",
                format!("must satisfy 0 < β < 90, got {slope_deg}"),
            );
        }
        if !(0.0..90.0).contains(&friction_deg) {
            p.push(
                "benchmark.friction_deg",
                format!("must satisfy 0 ≤ φ < 90, got {friction_deg}"),
            );
        }
        p.non_negative("benchmark.cohesion", cohesion);
        p.positive("benchmark.interface_area", interface_area);
        p.positive("benchmark.mass", mass);
    }

    p.0
}

/// The problems of the weathering, failure and debris tables.
fn weathering_problems(scene: &Scene, p: &mut Problems) {
    if let Some(spec @ WeatheringSpec::Front { .. }) = &scene.weathering {
        front_problems(scene, spec, p);
        return;
    }
    if scene.debris.unwrap_or_default().handling == DebrisHandling::Keep {
        p.push(
            "debris.handling",
            "\"keep\" (transport-limited) needs [weathering] model = \"front\"",
        );
    }
    let Some(WeatheringSpec::Uniform {
        decrement,
        min_cohesion,
        ..
    }) = scene.weathering.clone()
    else {
        if scene.failure.is_some() {
            p.push(
                "failure",
                "needs a [weathering] table: nothing fails without it",
            );
        }
        if scene.debris.is_some() {
            p.push(
                "debris",
                "needs a [weathering] table: nothing fails without it",
            );
        }
        return;
    };
    p.positive("weathering.decrement", decrement);
    p.non_negative("weathering.min_cohesion", min_cohesion);
    if scene.effects.inertia != Inertia::QuasiStatic {
        p.push(
            "effects.inertia",
            "uniform weathering runs quasi-static states: set inertia = \"quasi-static\"",
        );
    }
    if scene.effects.plasticity == Some(false) {
        p.push(
            "effects.plasticity",
            "uniform weathering needs plasticity: the cliff fails by yielding",
        );
    }
    let strengths: Vec<(usize, f64)> = scene
        .materials
        .iter()
        .enumerate()
        .filter_map(|(i, m)| m.mohr_coulomb.map(|mc| (i, mc.cohesion)))
        .collect();
    match strengths.first() {
        None => p.push(
            "weathering",
            "uniform weathering needs a material with a [mohr_coulomb] strength",
        ),
        Some(&(i0, c0)) => {
            for &(i, c) in &strengths[1..] {
                if c != c0 {
                    p.push(
                        format!("materials[{i}].mohr_coulomb.cohesion"),
                        format!(
                            "uniform weathering lowers one cohesion for all materials: \
                             materials[{i0}] has {c0} Pa, this one {c} Pa"
                        ),
                    );
                }
            }
            if min_cohesion.is_finite() && min_cohesion > c0 {
                p.push(
                    "weathering.min_cohesion",
                    format!("must not exceed the materials' cohesion {c0} Pa, got {min_cohesion}"),
                );
            }
        }
    }
    let Some(f) = scene.failure else {
        p.push(
            "failure",
            "uniform weathering needs a [failure] table (at least max_failures)",
        );
        return;
    };
    p.positive("failure.index", f.index);
    if f.max_failures == 0 {
        p.push("failure.max_failures", "must be at least 1, got 0");
    }
    if let Some(h) = f.height {
        p.positive("failure.height", h);
    }
    if let Some(t) = f.top_level
        && !t.is_finite()
    {
        p.push("failure.top_level", format!("must be finite, got {t}"));
    }
    if let Some(t) = f.level_tolerance {
        p.positive("failure.level_tolerance", t);
    }
    if scene.debris.unwrap_or_default().resurface == Resurface::Reseed
        && let Some(first) = scene.bodies.first()
        && let Some(i) = scene.bodies.iter().position(|b| b.spacing != first.spacing)
    {
        p.push(
            "debris.resurface",
            format!(
                "\"reseed\" fills the cliff afresh at one spacing: bodies[0] has {} m, \
                 bodies[{i}] {} m",
                first.spacing, scene.bodies[i].spacing
            ),
        );
    }
}

/// The problems of a front-weathering (transport-limited) scene.
fn front_problems(scene: &Scene, spec: &WeatheringSpec, p: &mut Problems) {
    let WeatheringSpec::Front {
        front_speed,
        front_speed_per_year,
        width,
        exposed,
        ..
    } = spec
    else {
        return;
    };
    match (front_speed, front_speed_per_year) {
        (Some(v), None) => p.positive("weathering.front_speed", *v),
        (None, Some(v)) => p.positive("weathering.front_speed_per_year", *v),
        (Some(_), Some(_)) => p.push(
            "weathering.front_speed",
            "give only one of front_speed (m/s) and front_speed_per_year (m/yr)",
        ),
        (None, None) => p.push(
            "weathering.front_speed",
            "is required (m/s), or front_speed_per_year (m/yr)",
        ),
    }
    p.positive("weathering.width", *width);
    if let Err(e) = spec.front_params()
        && !(e.field().is_some_and(|f| {
            f == "weathering.front_speed"
                || f == "weathering.front_speed_per_year"
                || f == "weathering.width"
        }))
    {
        p.0.push(e);
    }
    if exposed.is_empty() {
        p.push(
            "weathering.exposed",
            "needs at least one polyline of the surfaces that weather",
        );
    }
    for (j, line) in exposed.iter().enumerate() {
        if line.len() < 2 {
            p.push(
                format!("weathering.exposed[{j}]"),
                format!("a polyline needs at least 2 vertices, got {}", line.len()),
            );
        } else if line.iter().flatten().any(|x| !x.is_finite()) {
            p.push(
                format!("weathering.exposed[{j}]"),
                "every coordinate must be finite",
            );
        } else if talus_pfem::geometry::Polyline::new(line.clone()).is_err() {
            p.push(
                format!("weathering.exposed[{j}]"),
                "is not a valid polyline (repeated vertices?)",
            );
        }
    }
    if scene.effects.inertia != Inertia::Dynamic {
        p.push(
            "effects.inertia",
            "front weathering runs landslides dynamically: set inertia = \"dynamic\"",
        );
    }
    if scene.effects.plasticity == Some(false) {
        p.push(
            "effects.plasticity",
            "front weathering needs plasticity: the cliff fails by yielding",
        );
    }
    if scene.effects.remeshing == Remeshing::Never {
        p.push(
            "effects.remeshing",
            "the debris of a transport-limited run flows and separates: set remeshing = \
             \"when-moved\" or \"every-step\"",
        );
    }
    if !scene.materials.iter().any(|m| m.mohr_coulomb.is_some()) {
        p.push(
            "weathering",
            "front weathering needs a material with a [mohr_coulomb] strength",
        );
    }
    if scene.failure.is_some() {
        p.push(
            "failure",
            "a front-weathering run has no failure count: it runs for [time] duration",
        );
    }
    if scene.debris.unwrap_or_default().handling != DebrisHandling::Keep {
        p.push(
            "debris.handling",
            "front weathering keeps its debris (transport-limited): set handling = \"keep\"",
        );
    }
    if scene.debris.unwrap_or_default().resurface == Resurface::Reseed {
        p.push(
            "debris.resurface",
            "\"reseed\" applies to removed debris; a transport-limited run keeps it",
        );
    }
}

/// The validated material, and every problem of its entry.
pub(super) fn material_problems(
    m: &MaterialSpec,
    field: &str,
) -> (Option<MaterialParams>, Vec<SceneError>) {
    let mut problems = Vec::new();
    let elastic = ElasticParams::new(m.elastic.young, m.elastic.poisson)
        .map_err(|e| problems.push(material_error(&format!("{field}.elastic"), e)))
        .ok();
    let strength = match &m.mohr_coulomb {
        None => Some(None),
        Some(mc) => MohrCoulombParams::new(mc.cohesion, mc.friction_deg, mc.dilation_deg)
            .map_err(|e| problems.push(material_error(&format!("{field}.mohr_coulomb"), e)))
            .ok()
            .map(Some),
    };
    // The density is checked even when the rest is bad, against plain elastic constants.
    let reference = ElasticParams::new(1.0, 0.0).expect("valid constants");
    let density = MaterialParams::new(m.density, elastic.unwrap_or(reference), None)
        .map_err(|e| problems.push(material_error(field, e)))
        .ok();
    let params = match (density, elastic, strength) {
        (Some(_), Some(elastic), Some(strength)) if problems.is_empty() => {
            MaterialParams::new(m.density, elastic, strength).ok()
        }
        _ => None,
    };
    // Keep the file's order: density, elastic, mohr_coulomb.
    problems.sort_by_key(|e| match e.field() {
        Some(f) if f.ends_with(".density") => 0,
        Some(f) if f.contains(".elastic.") => 1,
        _ => 2,
    });
    (params, problems)
}

/// The validated material of `m`, or its first problem.
pub(super) fn material_params(m: &MaterialSpec, field: &str) -> Result<MaterialParams, SceneError> {
    match material_problems(m, field) {
        (Some(params), _) => Ok(params),
        (None, mut problems) => Err(if problems.is_empty() {
            SceneError::invalid(field, "is not a valid material")
        } else {
            problems.swap_remove(0)
        }),
    }
}

/// A material error as a validation error of the field below `table`.
fn material_error(table: &str, e: MaterialError) -> SceneError {
    match e {
        MaterialError::OutOfRange {
            name,
            requirement,
            value,
        } => SceneError::invalid(
            format!("{table}.{name}"),
            format!("must satisfy {requirement}, got {value}"),
        ),
        MaterialError::DilationExceedsFriction {
            dilation_deg,
            friction_deg,
        } => SceneError::invalid(
            format!("{table}.dilation_deg"),
            format!("must satisfy 0 ≤ ψ ≤ φ (friction_deg = {friction_deg}), got {dilation_deg}"),
        ),
        other => SceneError::invalid(table, other.to_string()),
    }
}

/// A polygon error as a validation error of `field`.
fn polygon_error(field: &str, e: GeometryError) -> SceneError {
    match e {
        GeometryError::TooFewVertices { min, got, .. } => {
            SceneError::invalid(field, format!("needs at least {min} vertices, got {got}"))
        }
        GeometryError::NonFinitePoint { index, x, y, .. } => SceneError::invalid(
            format!("{field}[{index}]"),
            format!("is not finite: ({x}, {y})"),
        ),
        GeometryError::ZeroLengthEdge { index, next, .. } => SceneError::invalid(
            field,
            format!("edge {index} has zero length (vertices {index} and {next} coincide)"),
        ),
        other => {
            let message = other.to_string();
            let reason = message.strip_prefix("polygon: ").unwrap_or(&message);
            SceneError::invalid(field, reason)
        }
    }
}

/// The solver settings of the `[solver]` table, errors naming its fields.
pub(super) fn solver_settings(s: &SolverParams) -> Result<Settings, SceneError> {
    let mut builder = Settings::builder();
    if let Some(t) = s.tolerance {
        if !(t > 0.0 && t < 1.0) {
            return Err(SceneError::invalid(
                "solver.tolerance",
                format!("must satisfy 0 < tolerance < 1, got {t}"),
            ));
        }
        builder = builder.tolerance(t);
    }
    if let Some(n) = s.max_iterations {
        builder = builder.max_iter(n);
    }
    if let Some(kkt) = s.kkt {
        builder = builder.kkt_solver(kkt);
    }
    if let Some(on) = s.iterative_refinement {
        builder = builder.iterative_refinement(on);
    }
    if let Some(backend) = s.backend {
        builder = builder.backend(backend);
    }
    if let Some(ordering) = s.ordering {
        builder = builder.ordering(ordering);
    }
    builder.build().map_err(|e| match e {
        ConicError::BadSetting { name, reason } => {
            let field = match name {
                "max_iter" => "solver.max_iterations",
                "kkt_solver" => "solver.kkt",
                n if n.starts_with("tol_") => "solver.tolerance",
                _ => "solver",
            };
            SceneError::invalid(field, reason)
        }
        other => SceneError::invalid("solver", other.to_string()),
    })
}

/// How far `p` lies behind the polyline `vertices` (on its right-hand side), when its closest
/// point is not an end of the polyline; `None` when it is in front or beyond an end.
pub(super) fn depth_behind(vertices: &[[f64; 2]], p: [f64; 2]) -> Option<f64> {
    let mut best = (f64::INFINITY, 0, 0.0);
    for (s, w) in vertices.windows(2).enumerate() {
        let (c, t) = closest_point_on_segment(p, w[0], w[1]);
        let d = distance(p, c);
        if d < best.0 {
            best = (d, s, t);
        }
    }
    let (d, s, t) = best;
    let last = vertices.len().checked_sub(2)?;
    if (s == 0 && t == 0.0) || (s == last && t == 1.0) {
        return None;
    }
    (orient2d(vertices[s], vertices[s + 1], p) < 0.0).then_some(d)
}

/// Whether two valid polygons share area: an edge of one properly crosses an edge of the
/// other, or a vertex of one lies inside the other, off its boundary.
fn overlap(a: &Polygon, b: &Polygon) -> bool {
    let (va, vb) = (a.vertices(), b.vertices());
    let scale = {
        let (lo, hi) = a.bounding_box();
        (hi[0] - lo[0]).max(hi[1] - lo[1])
    };
    let tolerance = 1e-9 * scale;
    // Orientations this small are collinear up to rounding (edges shared by two bodies).
    let flat = 1e-9 * scale * scale;
    let crossing = |o1: f64, o2: f64| o1 * o2 < 0.0 && o1.abs() > flat && o2.abs() > flat;
    let inside = |p: &Polygon, v: [f64; 2]| p.contains(v) && p.distance_to_boundary(v) > tolerance;
    if vb.iter().any(|&v| inside(a, v)) || va.iter().any(|&v| inside(b, v)) {
        return true;
    }
    let edges = |v: &[[f64; 2]]| {
        let n = v.len();
        (0..n)
            .map(move |i| (v[i], v[(i + 1) % n]))
            .collect::<Vec<_>>()
    };
    let (ea, eb) = (edges(va), edges(vb));
    ea.iter().any(|&(p, q)| {
        eb.iter().any(|&(r, s)| {
            let (o1, o2) = (orient2d(p, q, r), orient2d(p, q, s));
            let (o3, o4) = (orient2d(r, s, p), orient2d(r, s, q));
            crossing(o1, o2) && crossing(o3, o4)
        })
    })
}
