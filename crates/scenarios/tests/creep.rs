//! No creep from the solver's tolerance: a block 1% inside its friction limit stays put.
//!
//! A 2 m × 1 m block (m = 4000 kg/m) on a 30° plane with φ = 25°: gravity drives it with
//! m g sin β = 20,000 N/m, friction resists with m g cos β tan φ = 16,154 N/m, and the
//! cohesion over A = 2 m is set so that the resistance is 1.01 times the drive
//! (c = 2,023 Pa). A rigid block does not move; the step program's duals, which are the
//! displacements, are accurate only to the solver's tolerance, and an inaccuracy that always
//! points downhill adds up. Each backend's default settings must hold the block to under
//! 0.1 mm in 10 s (1,000 steps).

use talus_scenarios::pfem::conic::Backend;
use talus_scenarios::scene::Scene;

fn scene(backend: &str) -> Scene {
    let beta = 30f64.to_radians();
    let phi = 25f64.to_radians();
    let (g, m, len) = (10.0, 4000.0, 2.0);
    let drive = m * g * beta.sin();
    let friction = m * g * beta.cos() * phi.tan();
    let cohesion = (1.01 * drive - friction) / len;
    let (c, s) = (beta.cos(), beta.sin());
    let p = |x: f64, y: f64| format!("[{}, {}]", x, y);
    let text = format!(
        r#"
gravity = [0.0, -10.0]

[scene]
name = "creep"

[time]
dt = 0.01
duration = 10.0

[effects]
gravity = true
inertia = "dynamic"
plasticity = false
contact = true
remeshing = "never"

[[materials]]
name = "rock"
density = 2000.0

[materials.elastic]
young = 1.0e9
poisson = 0.2

[[bodies]]
name = "block"
material = "rock"
spacing = 0.25
polygon = [{a}, {b}, {cc}, {d}]

[[boundaries]]
name = "slope"
vertices = [{lo}, {hi}]
contact = {{ law = "cohesive-frictional", friction_deg = 25.0, cohesion = {cohesion} }}

[solver]
backend = "{backend}"
"#,
        a = p(0.0, 0.0),
        b = p(2.0 * c, 2.0 * s),
        cc = p(2.0 * c - s, 2.0 * s + c),
        d = p(-s, c),
        lo = p(-20.0 * c, -20.0 * s),
        hi = p(20.0 * c, 20.0 * s),
    );
    Scene::from_toml_str(&text).unwrap()
}

fn creep(backend: &str) -> f64 {
    let scene = scene(backend);
    let mut sim = scene.build().unwrap();
    let centre = |sim: &talus_scenarios::pfem::Simulation| -> [f64; 2] {
        let p = sim.particles();
        let (mut mx, mut my, mut mt) = (0.0, 0.0, 0.0);
        for k in 0..p.len() {
            mx += p.mass[k] * p.position[k][0];
            my += p.mass[k] * p.position[k][1];
            mt += p.mass[k];
        }
        [mx / mt, my / mt]
    };
    let start = centre(&sim);
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    let end = centre(&sim);
    (end[0] - start[0]).hypot(end[1] - start[1])
}

#[test]
fn a_block_inside_its_friction_limit_does_not_creep_on_either_backend() {
    for (backend, expect) in [
        ("clarabel", Backend::Clarabel),
        ("structured", Backend::Structured),
    ] {
        assert_eq!(scene(backend).solver_settings().unwrap().backend, expect);
        let d = creep(backend);
        assert!(d < 1e-4, "{backend}: the block moved {d:.3e} m in 10 s");
    }
}
