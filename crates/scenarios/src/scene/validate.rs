//! Validation of a scene: every value checked, every problem named by its field's path.

use talus_pfem::PfemError;
use talus_pfem::conic::{ConicError, Settings};
use talus_pfem::geometry::primitives::{
    closest_point_on_segment, distance, distance_between_segments, orient2d, segments_intersect,
};
use talus_pfem::geometry::{
    GeometryError, MAX_COORDINATE, MAX_FILL_PARTICLES, Polygon, closest_point_on_polyline,
};
use talus_pfem::material::{ElasticParams, MaterialError, MaterialParams, MohrCoulombParams};
use talus_pfem::recession::MIN_RELATIVE_RESOLUTION;

use super::{
    Benchmark, ContactLaw, DebrisHandling, Fix, Inertia, MaterialSpec, Remeshing, Resurface, Scene,
    SceneError, SolverParams, Until, WALL_BOUNDARY, WallSpec, WeatheringSpec,
};

/// The most halvings of a step: 2²⁰ sub-steps of one step is already far past useful.
const MAX_HALVINGS: u32 = 20;

/// The fewest particles a body must have across its thinnest part: a body thinner than
/// `MIN_PARTICLES_ACROSS − 1` spacings is refused (a mesh one or two particles thick has no
/// interior, and its few particles carry no meaningful stress).
pub(crate) const MIN_PARTICLES_ACROSS: f64 = 3.0;

/// A number for a message: as written for ordinary magnitudes, in scientific notation for
/// very large or very small ones (so that 10³⁰⁰ is `1e300`, not three hundred digits).
pub(crate) fn num(value: f64) -> String {
    let a = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e7).contains(&a) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// The problems found so far.
#[derive(Default)]
struct Problems(Vec<SceneError>);

impl Problems {
    fn push(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        self.0.push(SceneError::invalid(field, reason));
    }

    fn positive(&mut self, field: impl Into<String>, value: f64) {
        if !value.is_finite() {
            self.push(
                field,
                format!("must be a finite number, got {}", num(value)),
            );
        } else if !(value > 0.0) {
            self.push(field, format!("must be positive, got {}", num(value)));
        }
    }

    fn non_negative(&mut self, field: impl Into<String>, value: f64) {
        if !value.is_finite() {
            self.push(
                field,
                format!("must be a finite number, got {}", num(value)),
            );
        } else if !(value >= 0.0) {
            self.push(field, format!("must be at least 0, got {}", num(value)));
        }
    }

    fn in_range(&mut self, field: impl Into<String>, value: f64, lo: f64, hi: f64, what: &str) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.push(field, format!("must satisfy {what}, got {}", num(value)));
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
    general_problems(scene, &mut p);
    materials_problems(scene, &mut p);
    let polygons = bodies_problems(scene, &mut p);
    boundaries_problems(scene, &polygons, &mut p);
    walls_problems(scene, &polygons, &mut p);
    supports_problems(scene, &mut p);
    settings_problems(scene, &mut p);

    // A quasi-static state is an equilibrium: under gravity every body must rest on
    // something.
    resting_problems(scene, &polygons, &mut p);

    // [weathering], [failure], [debris]
    weathering_problems(scene, &mut p);

    benchmark_problems(scene, &polygons, &mut p);
    p.0
}

/// The problems of the `[scene]` and `[time]` tables, the gravity and `[effects]`.
fn general_problems(scene: &Scene, p: &mut Problems) {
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
                num(t.duration),
                num(t.dt)
            ),
        );
    }
    for (field, theta) in [("time.theta1", t.theta1), ("time.theta2", t.theta2)] {
        if !(theta > 0.0 && theta <= 1.0) {
            p.push(field, format!("must satisfy 0 < θ ≤ 1, got {}", num(theta)));
        }
    }

    if t.configuration == super::Configuration::Midpoint && scene.effects.active_region {
        p.push(
            "time.configuration",
            "\"midpoint\" is not available with [effects] active_region: the region's balance \
             check reads the cells at the step's start",
        );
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
    if e.contact == Some(true) && scene.resolved_boundaries().is_empty() {
        p.push(
            "effects.contact",
            "is on, but the scene has no [[boundaries]]",
        );
    }
    if e.active_region && e.inertia == Inertia::QuasiStatic {
        p.push(
            "effects.active_region",
            "is on, but the steps are quasi-static (the region is for dynamic steps)",
        );
    }
    if e.region.is_some() && !e.active_region {
        p.push("effects.region", "is set, but active_region is false");
    }
    for problem in talus_pfem::RegionParams::from(e.region.unwrap_or_default()).problems() {
        if let talus_pfem::PfemError::InvalidInput { field, reason } = problem {
            p.push(field, reason);
        }
    }
}

/// The problems of the `[[materials]]`.
fn materials_problems(scene: &Scene, p: &mut Problems) {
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
}

/// The problems of the `[[bodies]]`, and each body's polygon where it is valid.
fn bodies_problems(scene: &Scene, p: &mut Problems) -> Vec<Option<Polygon>> {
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
                .map_err(|e| {
                    p.0.push(polygon_error(&format!("{field}.polygon"), e, &b.polygon))
                })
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
                        "{} m would give about {estimate:.3e} particles, more than the limit \
                         {MAX_FILL_PARTICLES} (the spacing is in metres)",
                        num(h)
                    ),
                );
            }
        }
        if let Some(polygon) = polygon
            .as_ref()
            .filter(|_| b.spacing > 0.0 && b.spacing.is_finite())
            && let Some(reason) = too_thin(polygon, b.spacing)
        {
            p.push(format!("{field}.spacing"), reason);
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
    polygons
}

/// The problems of the `[walls]` table, against the bodies' `polygons` and the other
/// boundaries' names too.
fn walls_problems(scene: &Scene, polygons: &[Option<Polygon>], p: &mut Problems) {
    let Some(w) = &scene.walls else { return };
    p.non_negative("walls.height", w.height);
    p.positive("walls.thickness", w.thickness);
    let toe_ok = p.points("walls.toe", &[w.toe]);
    if let Err(PfemError::InvalidInput { field, reason }) =
        talus_pfem::ContactLaw::from(w.contact).validate("walls.contact")
    {
        p.push(field, reason);
    }
    let sized = w.height.is_finite() && w.height > 0.0 && w.thickness.is_finite();
    if !(sized && w.thickness > 0.0 && toe_ok) {
        return;
    }
    if let Some(i) = scene
        .boundaries
        .iter()
        .position(|b| b.name == WALL_BOUNDARY)
    {
        p.push(
            format!("boundaries[{i}].name"),
            format!("\"{WALL_BOUNDARY}\" is the name of the [walls] boundary; choose another"),
        );
    }
    // A particle against one face must not see the other within its contact window (one
    // spacing behind a face).
    let spacing = scene.bodies.iter().map(|b| b.spacing).fold(0.0, f64::max);
    if spacing.is_finite() && w.thickness < spacing {
        p.push(
            "walls.thickness",
            format!(
                "must be at least the largest particle spacing ({} m), got {} m: a particle \
                 against one face of the wall would also touch the other",
                num(spacing),
                num(w.thickness)
            ),
        );
    }
    if scene.effects.contact == Some(false) {
        p.push(
            "effects.contact",
            "is off, but the scene has a [walls] table (a wall acts only through contact)",
        );
    }
    let outline = w.polyline();
    wall_foot_problems(scene, w, &outline, p);
    // The wall stands outside every body: its inside and the bodies' insides are apart.
    let (lo, hi) = outline.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), v| {
            (
                [lo[0].min(v[0]), lo[1].min(v[1])],
                [hi[0].max(v[0]), hi[1].max(v[1])],
            )
        },
    );
    let inside_wall = |v: [f64; 2], margin: f64| {
        v[0] > lo[0] + margin
            && v[0] < hi[0] - margin
            && v[1] > lo[1] + margin
            && v[1] < hi[1] - margin
    };
    for (j, polygon) in polygons.iter().enumerate() {
        let Some(polygon) = polygon else { continue };
        let margin = 1e-3 * scene.bodies[j].spacing.abs();
        let vertex_inside = polygon.vertices().iter().any(|&v| inside_wall(v, margin));
        // Points of the wall just inside its outline: its centre and its corners.
        let mut probes = vec![[0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])]];
        for &c in &outline {
            probes.push([
                c[0] + (0.5 * (lo[0] + hi[0]) - c[0]).signum() * margin,
                c[1] + (0.5 * (lo[1] + hi[1]) - c[1]).signum() * margin,
            ]);
        }
        let wall_inside = probes.iter().any(|&q| polygon.contains(q));
        // A body crossing the wall with no vertex in it (a slab through the wall): an edge of
        // the body meets the wall's outline drawn a margin inside.
        let inner = [
            [lo[0] + margin, lo[1] + margin],
            [hi[0] - margin, lo[1] + margin],
            [hi[0] - margin, hi[1] - margin],
            [lo[0] + margin, hi[1] - margin],
        ];
        let body = polygon.vertices();
        let crossing = (0..body.len()).any(|i| {
            let (a, b) = (body[i], body[(i + 1) % body.len()]);
            (0..4).any(|j| segments_intersect(a, b, inner[j], inner[(j + 1) % 4]))
        });
        if vertex_inside || wall_inside || crossing {
            p.push(
                "walls",
                format!(
                    "the wall (x in [{}, {}] m, y in [{}, {}] m) overlaps bodies[{j}] `{}`: it \
                     must stand outside the cliff, its back face against the cliff's face",
                    num(lo[0]),
                    num(hi[0]),
                    num(lo[1]),
                    num(hi[1]),
                    scene.bodies[j].name
                ),
            );
        }
    }
}

/// The wall stands on a boundary: each end of its `outline` (the feet of its two faces) lies
/// on another boundary, or behind one. A gap under the wall, however thin, lets debris
/// sliding on the base pass beneath it (the outline is open at its foot).
fn wall_foot_problems(scene: &Scene, w: &WallSpec, outline: &[[f64; 2]], p: &mut Problems) {
    let tolerance = 1e-9 * w.height.max(w.thickness).max(1.0);
    let bases: Vec<_> = scene
        .boundaries
        .iter()
        .filter_map(|b| {
            talus_pfem::RigidBoundary::new(&b.name, b.vertices.clone(), b.contact.into()).ok()
        })
        .collect();
    for foot in [outline[0], outline[outline.len() - 1]] {
        let nearest = bases
            .iter()
            .map(|b| (b.signed_distance(foot).0, b.name()))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if nearest.is_none_or(|(d, _)| d > tolerance) {
            let to = nearest.map_or(" (the scene has no boundary)".to_string(), |(d, name)| {
                format!(" (the nearest, `{name}`, is {} m from it)", num(d))
            });
            p.push(
                "walls.toe",
                format!(
                    "the wall's foot at ({}, {}) m stands on no boundary{to}: debris would pass \
                     under the wall; put the toe on the base",
                    num(foot[0]),
                    num(foot[1])
                ),
            );
            break;
        }
    }
}

/// The problems of the `[[boundaries]]`, against the bodies' `polygons` too.
fn boundaries_problems(scene: &Scene, polygons: &[Option<Polygon>], p: &mut Problems) {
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
            talus_pfem::ContactLaw::from(b.contact).validate(&format!("{field}.contact"))
        {
            p.push(field, reason);
        }
        if !ok {
            continue;
        }
        if let Some(reason) = polyline_self_intersection(&b.vertices) {
            p.push(&vertices, reason);
            continue;
        }
        // A body behind the boundary: the polyline is most likely written backwards. A body
        // with vertices on both sides crosses it instead.
        for (j, polygon) in polygons.iter().enumerate() {
            let Some(polygon) = polygon else { continue };
            let tolerance = 1e-3 * scene.bodies[j].spacing.abs();
            let depths: Vec<f64> = polygon
                .vertices()
                .iter()
                .filter_map(|&v| signed_depth_behind(&b.vertices, v))
                .collect();
            let behind = depths.iter().copied().fold(0.0, f64::max);
            let in_front = depths.iter().any(|&d| d < -tolerance);
            if behind > tolerance && in_front {
                p.push(
                    &vertices,
                    format!(
                        "crosses bodies[{j}] (\"{}\"): the body has vertices on both sides of \
                         this boundary, up to {} m behind it; a rigid boundary must not cut \
                         through a body (move the body or the boundary)",
                        scene.bodies[j].name,
                        num_m(behind)
                    ),
                );
            } else if behind > tolerance {
                p.push(
                    &vertices,
                    format!(
                        "bodies[{j}] (\"{}\") lies on the right-hand side of this boundary (a \
                         vertex {} m behind it); walking from the first vertex to the \
                         last, the bodies must be on the left: reverse the vertices?",
                        scene.bodies[j].name,
                        num_m(behind)
                    ),
                );
            }
        }
    }
}

/// The problems of the `[[supports]]`.
fn supports_problems(scene: &Scene, p: &mut Problems) {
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
}

/// The problems of the `[mesh]`, `[solver]`, `[scaling]` and `[output]` settings.
fn settings_problems(scene: &Scene, p: &mut Problems) {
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
            format!("must lie in (0, 1), got {}", num(t)),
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
    if let Some(interval) = scene.output.checkpoint_interval {
        p.positive("output.checkpoint_interval", interval);
        if interval.is_finite()
            && interval > 0.0
            && matches!(scene.weathering, Some(WeatheringSpec::Uniform { .. }))
        {
            p.push(
                "output.checkpoint_interval",
                "uniform-weathering runs write no checkpoints (front-weathering and plain runs \
                 do)"
                .to_string(),
            );
        }
    }
}

/// The problems of the `[benchmark]` table, against the bodies' `polygons` too.
fn benchmark_problems(scene: &Scene, polygons: &[Option<Polygon>], p: &mut Problems) {
    // [benchmark]
    if let Some(Benchmark::UniformWeathering { .. }) = scene.benchmark
        && !matches!(scene.weathering, Some(WeatheringSpec::Uniform { .. }))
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
                format!("must satisfy 0 < β < 90, got {}", num(slope_deg)),
            );
        }
        if !(0.0..90.0).contains(&friction_deg) {
            p.push(
                "benchmark.friction_deg",
                format!("must satisfy 0 ≤ φ < 90, got {}", num(friction_deg)),
            );
        }
        p.non_negative("benchmark.cohesion", cohesion);
        p.positive("benchmark.interface_area", interface_area);
        p.positive("benchmark.mass", mass);
        // Against the scene only when its own values are in range.
        if p.0
            .iter()
            .all(|e| !e.field().is_some_and(|f| f.starts_with("benchmark.")))
        {
            sliding_block_problems(scene, polygons, p);
        }
    }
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
    uniform_strength_problems(scene, decrement, min_cohesion, p);
    uniform_failure_problems(scene, p);
}

/// The problems of uniform weathering's strengths: one cohesion c0 for all materials, and
/// the decrement and floor against it.
fn uniform_strength_problems(scene: &Scene, decrement: f64, min_cohesion: f64, p: &mut Problems) {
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
            if decrement.is_finite() && decrement > 0.0 {
                let floor = MIN_RELATIVE_RESOLUTION * c0;
                // With c0 = 0 there is nothing to lower: the run is the one state at c = 0
                // (a cohesionless cliff fails at once, and says so), whatever the decrement.
                if c0 > 0.0 && decrement > c0 {
                    p.push(
                        "weathering.decrement",
                        format!(
                            "must not exceed the materials' cohesion c0 = {} Pa, got {} Pa: the \
                             first decrement would take all of it",
                            num(c0),
                            num(decrement)
                        ),
                    );
                } else if decrement < floor {
                    p.push(
                        "weathering.decrement",
                        format!(
                            "must be at least the cohesion resolution {} Pa ({:e} of c0 = {} \
                             Pa), got {} Pa: cohesions closer than that are not told apart \
                             (by the floating-point numbers or the solver's tolerance), and \
                             the search would repeat the same state",
                            num(floor),
                            MIN_RELATIVE_RESOLUTION,
                            num(c0),
                            num(decrement)
                        ),
                    );
                }
            }
            if min_cohesion.is_finite() && min_cohesion > c0 {
                p.push(
                    "weathering.min_cohesion",
                    format!(
                        "must not exceed the materials' cohesion {} Pa, got {}",
                        num(c0),
                        num(min_cohesion)
                    ),
                );
            }
        }
    }
}

/// The problems of uniform weathering's `[failure]` and `[debris]` tables.
fn uniform_failure_problems(scene: &Scene, p: &mut Problems) {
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
        p.push(
            "failure.top_level",
            format!("must be finite, got {}", num(t)),
        );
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

/// The problems of `[weathering] snapshot_times`: continuous clock only, 0.01 s apart.
fn snapshot_problems(
    clock: talus_pfem::front::ClockMode,
    snapshot_times: Option<&[f64]>,
    p: &mut Problems,
) {
    let Some(times) = snapshot_times else {
        return;
    };
    if clock != talus_pfem::front::ClockMode::Continuous {
        p.push(
            "weathering.snapshot_times",
            "is for the continuous clock: the paused and event clocks take their snapshots \
             at WF/H = 0.1, 0.2, … and at each landslide's end",
        );
    }
    for (i, &t) in times.iter().enumerate() {
        p.non_negative(format!("weathering.snapshot_times[{i}]"), t);
        // Labels are to 0.01 s (`t06.30`): two snapshots closer would share their files.
        if i > 0 && !(t >= times[i - 1] + 0.01 * (1.0 - 1e-9)) {
            p.push(
                format!("weathering.snapshot_times[{i}]"),
                format!(
                    "must be at least 0.01 s after the one before ({} s), got {} s",
                    num(times[i - 1]),
                    num(t)
                ),
            );
        }
    }
}

/// The problems of a front-weathering (transport-limited) scene.
fn front_problems(scene: &Scene, spec: &WeatheringSpec, p: &mut Problems) {
    let WeatheringSpec::Front {
        front_speed,
        front_speed_per_year,
        width,
        exposed,
        clock,
        snapshot_times,
        ..
    } = spec
    else {
        return;
    };
    run_length_problems(spec, p);
    snapshot_problems(*clock, snapshot_times.as_deref(), p);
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
            "a front-weathering run has no failure count: it runs to [weathering] until, or \
             for [time] duration",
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
            format!("must satisfy {requirement}, got {}", num(value)),
        ),
        MaterialError::DilationExceedsFriction {
            dilation_deg,
            friction_deg,
        } => SceneError::invalid(
            format!("{table}.dilation_deg"),
            format!(
                "must satisfy 0 ≤ ψ ≤ φ (friction_deg = {}), got {}",
                num(friction_deg),
                num(dilation_deg)
            ),
        ),
        other => SceneError::invalid(table, other.to_string()),
    }
}

/// A polygon error as a validation error of `field`, the polygon's `vertices` as written.
fn polygon_error(field: &str, e: GeometryError, vertices: &[[f64; 2]]) -> SceneError {
    match e {
        GeometryError::ZeroArea { area } => {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for v in vertices {
                for d in 0..2 {
                    lo[d] = lo[d].min(v[d]);
                    hi[d] = hi[d].max(v[d]);
                }
            }
            SceneError::invalid(
                field,
                format!(
                    "encloses no area: its vertices lie on one line, or nearly (an area of {} m² \
                     inside a bounding box of {} m × {} m)",
                    num(area.abs()),
                    num(hi[0] - lo[0]),
                    num(hi[1] - lo[1])
                ),
            )
        }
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
                format!("must satisfy 0 < tolerance < 1, got {}", num(t)),
            ));
        }
        builder = builder.tolerance(t);
    }
    if let Some(n) = s.max_iterations {
        builder = builder.max_iter(n);
    }
    if let Some(kkt) = s.kkt {
        builder = builder.kkt_solver(kkt.into());
    }
    if let Some(on) = s.iterative_refinement {
        builder = builder.iterative_refinement(on);
    }
    if let Some(backend) = s.backend {
        builder = builder.backend(backend.into());
    }
    if let Some(ordering) = s.ordering {
        builder = builder.ordering(ordering.into());
    }
    if let Some(on) = s.warm_start {
        builder = builder.warm_start(on);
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

/// `x` rounded down to two significant digits (0.6667 → 0.66), for a suggested spacing.
fn round_down(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let unit = 10f64.powf(x.log10().floor() - 1.0);
    // Rounded back to the unit's decimals, so that 0.66 prints as 0.66.
    let digits = (-(x.log10().floor() - 1.0)).max(0.0) as i32;
    let scale = 10f64.powi(digits);
    ((x / unit).floor() * unit * scale).round() / scale
}

/// A length in metres for a message, to three decimals (trailing zeros dropped) when
/// ordinary.
fn num_m(value: f64) -> String {
    if (1e-3..1e7).contains(&value.abs()) {
        let s = format!("{value:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        num(value)
    }
}

/// Why the polyline `vertices` (finite, no repeated consecutive vertex) is not simple: two
/// segments that are not neighbours meet, or two neighbours fold back onto each other.
/// `None` for a simple polyline; a closed one (last vertex equal to the first) is allowed.
fn polyline_self_intersection(vertices: &[[f64; 2]]) -> Option<String> {
    let n = vertices.len().checked_sub(1)?;
    let closed = n >= 3 && vertices[0] == vertices[n];
    let seg = |i: usize| (vertices[i], vertices[i + 1]);
    for i in 0..n {
        let (a, b) = seg(i);
        for j in i + 1..n {
            let (c, d) = seg(j);
            let neighbours = j == i + 1 || (closed && i == 0 && j == n - 1);
            if neighbours {
                // They share a vertex; they fold back when collinear and pointing back.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let u = [p[0] - shared[0], p[1] - shared[1]];
                let w = [q[0] - shared[0], q[1] - shared[1]];
                if orient2d(shared, p, q) == 0.0 && u[0] * w[0] + u[1] * w[1] > 0.0 {
                    return Some(format!(
                        "folds back: segments {i} and {j} overlap; a rigid boundary must be a \
                         simple polyline"
                    ));
                }
            } else if segments_intersect(a, b, c, d) {
                return Some(format!(
                    "crosses itself: segments {i} and {j} meet; a rigid boundary must be a \
                     simple polyline (write two boundaries where two surfaces meet)"
                ));
            }
        }
    }
    None
}

/// How far `p` lies behind the polyline `vertices` (on its right-hand side; negative in
/// front of it), when its closest point is not an end of the polyline; `None` when it is.
fn signed_depth_behind(vertices: &[[f64; 2]], p: [f64; 2]) -> Option<f64> {
    let c = closest_point_on_polyline(p, vertices)?;
    let (d, s, t) = (c.distance, c.segment, c.t);
    let last = vertices.len().checked_sub(2)?;
    if (s == 0 && t == 0.0) || (s == last && t == 1.0) {
        return None;
    }
    if orient2d(vertices[s], vertices[s + 1], p) < 0.0 {
        Some(d)
    } else {
        Some(-d)
    }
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

/// Why a body is too thin for its spacing `h`, if it is: fewer than [`MIN_PARTICLES_ACROSS`]
/// particles would lie across it. Two measures: its mean thickness 2A/P (A the area, P the
/// perimeter; b for a long strip of width b, a/2 for a square of side a) below h, or two edges
/// that are not neighbours facing each other across the interior closer than
/// (`MIN_PARTICLES_ACROSS` − 1) h. Neighbouring edges (a corner, however sharp) are not a
/// thin part.
fn too_thin(polygon: &Polygon, h: f64) -> Option<String> {
    let across = MIN_PARTICLES_ACROSS - 1.0;
    let (area, perimeter) = (polygon.area(), polygon.perimeter());
    let mean = 2.0 * area / perimeter;
    if !(mean >= h) {
        return Some(format!(
            "{} m is too coarse for this body: its mean thickness 2A/P is {} m (an area of {} \
             m² within a perimeter of {} m), less than one spacing, so it would hold fewer \
             than {MIN_PARTICLES_ACROSS} particles across; use a spacing of at most {} m",
            num(h),
            num_m(mean),
            num_m(area),
            num_m(perimeter),
            num(round_down(mean))
        ));
    }
    let v = polygon.vertices();
    let m = v.len();
    let limit = across * h;
    for e in 0..m {
        let (a, b) = (v[e], v[(e + 1) % m]);
        for f in e + 2..m {
            if (f + 1) % m == e {
                continue;
            }
            let (c, d) = (v[f], v[(f + 1) % m]);
            let mut samples = vec![0.25, 0.5, 0.75];
            for end in [c, d] {
                let (_, t) = closest_point_on_segment(end, a, b);
                if t > 0.01 && t < 0.99 {
                    samples.push(t);
                }
            }
            for t in samples {
                let s = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                let (q, _) = closest_point_on_segment(s, c, d);
                let width = distance(s, q);
                if !(width < limit) || width == 0.0 {
                    continue;
                }
                let mid = [0.5 * (s[0] + q[0]), 0.5 * (s[1] + q[1])];
                if polygon.contains(mid) && polygon.distance_to_boundary(mid) >= 0.25 * width {
                    return Some(format!(
                        "{} m is too coarse for this body: it is {} m across between its edges \
                         {e} and {f}, less than {across} spacings, so it would hold fewer than \
                         {MIN_PARTICLES_ACROSS} particles across there; use a spacing of at \
                         most {} m",
                        num(h),
                        num_m(width),
                        num(round_down(width / across))
                    ));
                }
            }
        }
    }
    None
}

/// The closed edges of a polygon's vertex list.
fn polygon_edges(v: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
}

/// Whether a polygon and a polyline (one vertex: a point) come within `tolerance` of each
/// other, the polyline inside the polygon included.
fn polyline_near_polygon(line: &[[f64; 2]], polygon: &Polygon, tolerance: f64) -> bool {
    if line.iter().any(|&q| polygon.contains(q)) {
        return true;
    }
    match line {
        [] => false,
        [q] => polygon.distance_to_boundary(*q) <= tolerance,
        _ => line.windows(2).any(|w| {
            polygon_edges(polygon.vertices())
                .any(|(a, b)| distance_between_segments(w[0], w[1], a, b) <= tolerance)
        }),
    }
}

/// A quasi-static scene under gravity solves for equilibrium states: a body that rests on no
/// boundary able to carry its weight, on no support and on no such body has none (the first
/// state is infeasible, and a uniform-weathering cliff would "fail" at once as a whole).
fn resting_problems(scene: &Scene, polygons: &[Option<Polygon>], p: &mut Problems) {
    let g = scene.gravity;
    let weight = scene.effects.gravity && (g[0] != 0.0 || g[1] != 0.0);
    if scene.effects.inertia != Inertia::QuasiStatic
        || !weight
        || !(g[0].is_finite() && g[1].is_finite())
        || polygons.iter().any(Option::is_none)
    {
        return;
    }
    let polygons: Vec<&Polygon> = polygons.iter().flatten().collect();
    let contact = scene.resolved_effects().contact;
    let mut held: Vec<bool> = polygons
        .iter()
        .zip(&scene.bodies)
        .map(|(polygon, body)| {
            let tolerance = 0.5 * body.spacing;
            // A boundary segment whose normal into the bodies (its left) points against
            // gravity can push the body up.
            let on_boundary = contact
                && scene.boundaries.iter().any(|boundary| {
                    boundary.vertices.windows(2).any(|w| {
                        let (a, b) = (w[0], w[1]);
                        let normal = [-(b[1] - a[1]), b[0] - a[0]];
                        normal[0] * g[0] + normal[1] * g[1] < 0.0
                            && polygon_edges(polygon.vertices())
                                .any(|(c, d)| distance_between_segments(a, b, c, d) <= tolerance)
                    })
                });
            let on_support = scene.supports.iter().any(|support| {
                let [fx, fy] = support.fix.components();
                let carries = (fx && g[0] != 0.0) || (fy && g[1] != 0.0) || support.fix == Fix::Xy;
                carries
                    && polyline_near_polygon(
                        &support.vertices,
                        polygon,
                        support.tolerance.unwrap_or(0.25 * body.spacing),
                    )
            });
            on_boundary || on_support
        })
        .collect();
    // A body resting on a held body is held.
    loop {
        let mut changed = false;
        for i in 0..polygons.len() {
            if held[i] {
                continue;
            }
            let tolerance = 0.5 * scene.bodies[i].spacing;
            let touches = (0..polygons.len()).any(|j| {
                held[j]
                    && polygon_edges(polygons[i].vertices()).any(|(a, b)| {
                        polygon_edges(polygons[j].vertices())
                            .any(|(c, d)| distance_between_segments(a, b, c, d) <= tolerance)
                    })
            });
            if touches {
                held[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    for (i, ok) in held.iter().enumerate() {
        if !ok {
            p.push(
                format!("bodies[{i}]"),
                format!(
                    "rests on nothing: the scene is quasi-static (a sequence of equilibrium \
                     states) under gravity, but \"{}\" touches no boundary that can carry its \
                     weight (one it lies on, with the body on its left), no support and no \
                     body that does, so no equilibrium exists; add a base boundary or a \
                     support",
                    scene.bodies[i].name
                ),
            );
        }
    }
}

/// A `[benchmark] kind = "sliding-block"` table against the scene it describes: the
/// reference is one block of mass m on a plane through the origin rising at β, its base of
/// length A on the plane, with the plane's friction and cohesion, under gravity straight
/// down.
fn sliding_block_problems(scene: &Scene, polygons: &[Option<Polygon>], p: &mut Problems) {
    let Some(Benchmark::SlidingBlock {
        slope_deg,
        friction_deg,
        cohesion,
        interface_area,
        mass,
    }) = scene.benchmark
    else {
        return;
    };
    let g = scene.gravity;
    if !(g[1] < 0.0 && g[0].abs() <= 1e-9 * g[1].abs()) {
        p.push(
            "benchmark.kind",
            format!(
                "the sliding-block reference takes gravity straight down, the scene's is [{}, {}]",
                num(g[0]),
                num(g[1])
            ),
        );
        return;
    }
    let [Some(block)] = polygons else {
        p.push(
            "benchmark.kind",
            format!(
                "the sliding-block reference is one block, the scene has {} bodies",
                polygons.len()
            ),
        );
        return;
    };
    let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * a.abs().max(b.abs());
    // The plane: a boundary segment through the origin at β.
    let beta = slope_deg.to_radians();
    let dir = [beta.cos(), beta.sin()];
    let scale = {
        let (lo, hi) = block.bounding_box();
        (hi[0] - lo[0]).max(hi[1] - lo[1])
    };
    let (plane, mut inclinations) = plane_at(scene, dir, scale);
    let Some((i, u)) = plane else {
        inclinations.dedup();
        p.push(
            "benchmark.slope_deg",
            format!(
                "is {}°, but no boundary of the scene is a plane at {}° through the origin, \
                 where the reference's plane lies ({})",
                num(slope_deg),
                num(slope_deg),
                if inclinations.is_empty() {
                    "the scene has no boundaries".to_owned()
                } else {
                    inclinations.join(", ")
                }
            ),
        );
        return;
    };
    plane_law_problems(scene, i, friction_deg, cohesion, p);
    if let Some(m) = scene.material_index(&scene.bodies[0].material) {
        let rho = scene.materials[m].density;
        let actual = rho * block.area();
        if rho > 0.0 && actual.is_finite() && !close(actual, mass, 1e-3) {
            p.push(
                "benchmark.mass",
                format!(
                    "is {} kg, but the block weighs {} kg per metre (ρ = {} kg/m³ over {} m²)",
                    num(mass),
                    num(actual),
                    num(rho),
                    num(block.area())
                ),
            );
        }
    }
    // The base: the block's edges on the plane.
    let on_plane = |q: [f64; 2]| (q[0] * u[1] - q[1] * u[0]).abs() <= 1e-6 * scale;
    let base: f64 = polygon_edges(block.vertices())
        .filter(|&(a, b)| on_plane(a) && on_plane(b))
        .map(|(a, b)| distance(a, b))
        .sum();
    if !close(base, interface_area, 1e-3) {
        p.push(
            "benchmark.interface_area",
            format!(
                "is {} m, but the block's base on its plane boundaries[{i}] is {} m long",
                num(interface_area),
                num(base)
            ),
        );
    }
}

/// The first boundary segment through the origin along `dir` (its boundary and unit
/// direction), and every segment's inclination for the message when there is none.
fn plane_at(scene: &Scene, dir: [f64; 2], scale: f64) -> (Option<(usize, [f64; 2])>, Vec<String>) {
    let mut plane = None;
    let mut inclinations = Vec::new();
    for (i, boundary) in scene.boundaries.iter().enumerate() {
        for w in boundary.vertices.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = distance(a, b);
            let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
            let sin = (u[0] * dir[1] - u[1] * dir[0]).abs();
            let through_origin = (a[0] * u[1] - a[1] * u[0]).abs() <= 1e-9 * scale.max(len);
            let angle = u[1].atan2(u[0]).to_degrees();
            inclinations.push(format!(
                "boundaries[{i}] at {}°",
                num((if angle < -90.0 {
                    angle + 180.0
                } else if angle > 90.0 {
                    angle - 180.0
                } else {
                    angle
                } * 1e6)
                    .round()
                    / 1e6)
            ));
            if sin <= 1e-6 && through_origin && plane.is_none() {
                plane = Some((i, u));
            }
        }
    }
    (plane, inclinations)
}

/// The sliding-block reference's friction and cohesion against those of the block's plane,
/// boundary `i`.
fn plane_law_problems(scene: &Scene, i: usize, friction_deg: f64, cohesion: f64, p: &mut Problems) {
    let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * a.abs().max(b.abs());
    let law = scene.boundaries[i].contact;
    let (phi, c) = match law {
        ContactLaw::Frictionless => (Some(0.0), 0.0),
        ContactLaw::Frictional { friction_deg } => (Some(friction_deg), 0.0),
        ContactLaw::CohesiveFrictional {
            friction_deg,
            cohesion,
        } => (Some(friction_deg), cohesion),
        _ => (None, 0.0),
    };
    match phi {
        None => p.push(
            "benchmark.friction_deg",
            format!(
                "the block's plane boundaries[{i}] is rough (it never slips), which the \
                 sliding-block reference does not describe"
            ),
        ),
        Some(phi) if !(close(phi, friction_deg, 1e-9) || (phi == 0.0 && friction_deg == 0.0)) => p
            .push(
                "benchmark.friction_deg",
                format!(
                    "is {}°, but the block's plane boundaries[{i}] has friction_deg = {}°",
                    num(friction_deg),
                    num(phi)
                ),
            ),
        _ => {}
    }
    if !(close(c, cohesion, 1e-9) || (c == 0.0 && cohesion == 0.0)) {
        p.push(
            "benchmark.cohesion",
            format!(
                "is {} Pa, but the block's plane boundaries[{i}] has a cohesion of {} Pa",
                num(cohesion),
                num(c)
            ),
        );
    }
}

/// The problems of a front's run length (`until`, `until_cap`) and of the event clock's
/// onset search (`onset_step`, `onset_tolerance`).
fn run_length_problems(spec: &WeatheringSpec, p: &mut Problems) {
    let WeatheringSpec::Front {
        clock,
        onset_step,
        onset_tolerance,
        until,
        until_cap,
        ..
    } = spec
    else {
        return;
    };
    let event = *clock == talus_pfem::front::ClockMode::Event;
    for (name, value) in [
        ("weathering.onset_step", onset_step),
        ("weathering.onset_tolerance", onset_tolerance),
    ] {
        match value {
            Some(_) if !event => p.push(name, "applies to clock = \"event\" only"),
            Some(v) => p.positive(name, *v),
            None => {}
        }
    }
    if let (Some(step), Some(tol)) = (onset_step, onset_tolerance)
        && *tol > *step
    {
        p.push(
            "weathering.onset_tolerance",
            format!("must not exceed onset_step = {step} m, got {tol} m"),
        );
    }
    match until {
        None if event => p.push(
            "weathering.until",
            "the event clock's run is measured in weathering progress: give a WF/H or \"end\"",
        ),
        Some(Until::WfOverH(x)) => p.positive("weathering.until", *x),
        _ => {}
    }
    match (until, until_cap) {
        (Some(Until::End), None) => p.push(
            "weathering.until_cap",
            "is required with until = \"end\": the WF/H at which the run stops if the \
             evolution has not ended by then",
        ),
        (Some(Until::End), Some(c)) => p.positive("weathering.until_cap", *c),
        (_, Some(_)) => p.push("weathering.until_cap", "applies to until = \"end\" only"),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::{num, num_m, round_down};

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(num(-1.0), "-1");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-1e-12), "-1e-12");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num_m(0.6666666666666666), "0.667");
        assert_eq!(num_m(2.0), "2");
        assert_eq!(num_m(0.3), "0.3");
        assert_eq!(round_down(0.6666666666666666), 0.66);
        assert_eq!(round_down(0.15), 0.15);
        assert_eq!(round_down(2.0), 2.0);
    }
}
