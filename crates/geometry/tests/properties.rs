//! Property tests, seeded: random polygons are either refused with an error or filled and
//! meshed into a valid mesh that keeps every particle; Delaunay plus the alpha shape of
//! random, clustered, collinear and duplicated clouds gives counter-clockwise triangles over
//! every input point. Each seed is a case; a failure names its seed, to be kept as a named
//! regression test. `TALUS_PROPERTY_CASES` sets the number of cases (the default keeps the
//! suite fast; the ignored `*_long` variants run many more).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use talus_geometry::{
    AlphaShapeParams, Point, Polygon, Spacing, alpha_shape_with, delaunay, fill_polygon,
    free_points, sanity_check,
};

/// The number of cases: `TALUS_PROPERTY_CASES`, else `default`.
fn cases(default: u64) -> u64 {
    std::env::var("TALUS_PROPERTY_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A random vertex list: a star-shaped polygon (radii random around a centre), a random
/// walk, or a few random points, at a random scale and offset, sometimes with a repeated or
/// collinear vertex.
fn random_vertices(rng: &mut ChaCha8Rng) -> Vec<Point> {
    let scale = 10f64.powf(rng.random_range(-3.0..3.0));
    let offset = [
        rng.random_range(-1e3..1e3) * scale,
        rng.random_range(-1e3..1e3) * scale,
    ];
    let n = rng.random_range(3..24);
    let mut v: Vec<Point> = match rng.random_range(0..3) {
        0 => {
            let mut angles: Vec<f64> = (0..n)
                .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                .collect();
            angles.sort_by(f64::total_cmp);
            angles
                .iter()
                .map(|a| {
                    let r = rng.random_range(0.2..1.0);
                    [r * a.cos(), r * a.sin()]
                })
                .collect()
        }
        1 => {
            let mut p = [0.0, 0.0];
            (0..n)
                .map(|_| {
                    p[0] += rng.random_range(-1.0..1.0);
                    p[1] += rng.random_range(-1.0..1.0);
                    p
                })
                .collect()
        }
        _ => (0..n)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect(),
    };
    for p in &mut v {
        *p = [offset[0] + scale * p[0], offset[1] + scale * p[1]];
    }
    match rng.random_range(0..6) {
        0 => {
            let i = rng.random_range(0..v.len());
            v.insert(i, v[i]);
        }
        1 => {
            let i = rng.random_range(0..v.len() - 1);
            let (a, b) = (v[i], v[i + 1]);
            v.insert(i + 1, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
        }
        _ => {}
    }
    v
}

/// The polygon's feature size: the shortest distance from a vertex to an edge not incident
/// to it (the narrowest notch, neck or spike).
fn feature_size(polygon: &Polygon) -> f64 {
    let v = polygon.vertices();
    let m = v.len();
    let mut best = f64::INFINITY;
    for i in 0..m {
        for e in 0..m {
            if e == i || (e + 1) % m == i {
                continue;
            }
            best = best.min(talus_geometry::primitives::distance_to_segment(
                v[i],
                v[e],
                v[(e + 1) % m],
            ));
        }
    }
    best
}

/// One random polygon case: refused, or filled and meshed validly with every particle in a
/// triangle and the mesh inside the polygon. The spacing resolves the polygon (at most a
/// third of its feature size: a triangle across a notch of width w has a circumradius of at
/// least w/2, so the alpha shape at α = 1.3 bridges notches narrower than 2.6 h, as it must,
/// no particle lying inside them); a polygon whose features would need more than about 10⁵
/// particles is skipped. Returns whether the polygon was meshed.
fn polygon_case(seed: u64) -> bool {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let vertices = random_vertices(&mut rng);
    let Ok(polygon) = Polygon::new(vertices.clone()) else {
        return false;
    };
    let (lo, hi) = polygon.bounding_box();
    let h = feature_size(&polygon) / rng.random_range(3.0..6.0);
    // The fill's lattice covers the bounding box: a long thin sliver at a fine spacing would
    // be refused as too many particles (a documented error, not a property case).
    let bbox = (hi[0] - lo[0] + h) * (hi[1] - lo[1] + h);
    if !(polygon.area() / (h * h) < 1e5 && bbox / (h * h) < 1e6) {
        return false;
    }
    let cloud = fill_polygon(&polygon, h)
        .unwrap_or_else(|e| panic!("seed {seed}: fill of {vertices:?} at {h}: {e}"));
    let params = AlphaShapeParams::new(1.3, Spacing::PerPoint(&cloud.spacing))
        .with_known_boundary(&cloud.boundary_edges);
    let shape = alpha_shape_with(&cloud.points, &params)
        .unwrap_or_else(|e| panic!("seed {seed}: alpha shape of {vertices:?} at {h}: {e}"));
    let mesh = &shape.mesh;
    assert_eq!(mesh.num_points(), cloud.len(), "seed {seed}");
    sanity_check(mesh).unwrap_or_else(|e| panic!("seed {seed}: {vertices:?} at {h}: {e}"));
    for t in 0..mesh.num_triangles() {
        assert!(
            mesh.triangle_signed_area(t) > 0.0,
            "seed {seed}: triangle {t}"
        );
    }
    // Every particle of a fill is in the mesh (none merged, none left free), and the mesh
    // lies inside the polygon.
    assert!(
        shape.merged.is_empty(),
        "seed {seed}: merged {:?}",
        shape.merged
    );
    let free = free_points(mesh);
    assert!(
        free.is_empty(),
        "seed {seed}: {vertices:?} at {h}: free particles {free:?}"
    );
    assert!(
        mesh.area() <= polygon.area() * (1.0 + 1e-9),
        "seed {seed}: mesh area {} above the polygon's {}",
        mesh.area(),
        polygon.area()
    );
    true
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// A random cloud: uniform, clustered, nearly collinear, or with duplicates and near
/// duplicates; and a spacing.
fn random_cloud(rng: &mut ChaCha8Rng) -> (Vec<Point>, f64, &'static str) {
    let n = rng.random_range(0..400);
    let scale = 10f64.powf(rng.random_range(-4.0..4.0));
    let (mut pts, kind): (Vec<Point>, _) = match rng.random_range(0..4) {
        0 => (
            (0..n)
                .map(|_| [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)])
                .collect(),
            "uniform",
        ),
        1 => {
            let mut pts = Vec::new();
            while pts.len() < n {
                let c = [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)];
                let sigma = 10f64.powf(rng.random_range(-9.0..-1.0));
                for _ in 0..rng.random_range(1..40) {
                    pts.push([c[0] + sigma * gaussian(rng), c[1] + sigma * gaussian(rng)]);
                }
            }
            (pts, "clustered")
        }
        2 => {
            let noise = [0.0, 1e-15, 1e-12, 1e-8][rng.random_range(0..4)];
            let slope = rng.random_range(-3.0..3.0);
            (
                (0..n)
                    .map(|_| {
                        let t: f64 = rng.random_range(-1.0..1.0);
                        [t, slope * t + noise * rng.random_range(-1.0..1.0)]
                    })
                    .collect(),
                "collinear",
            )
        }
        _ => {
            let base: Vec<Point> = (0..n / 3 + 1)
                .map(|_| [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)])
                .collect();
            let mut pts = Vec::new();
            for p in &base {
                for _ in 0..rng.random_range(1..4) {
                    pts.push(*p);
                }
                let eps: f64 = 10f64.powf(rng.random_range(-17.0..-8.0));
                pts.push([p[0] + eps, p[1] - eps]);
            }
            for i in (1..pts.len()).rev() {
                let j = rng.random_range(0..=i);
                pts.swap(i, j);
            }
            (pts, "duplicates")
        }
    };
    for p in &mut pts {
        *p = [scale * p[0], scale * p[1]];
    }
    let h = scale * (1.0 / (pts.len().max(1) as f64)).sqrt() * rng.random_range(0.3..3.0);
    (pts, h, kind)
}

/// One random cloud case: the triangulation and the alpha shape are valid meshes over every
/// input point.
fn cloud_case(seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (pts, h, kind) = random_cloud(&mut rng);
    let tri = delaunay(&pts).unwrap_or_else(|e| panic!("seed {seed} ({kind}): {e}"));
    for t in &tri.triangles {
        for &k in t {
            assert!(k < pts.len(), "seed {seed} ({kind}): index {k}");
        }
        // Exactly: nearly collinear triangles have a rounded cross product of either sign.
        let [a, b, c] = t.map(|k| robust::Coord {
            x: pts[k][0],
            y: pts[k][1],
        });
        assert!(
            robust::orient2d(a, b, c) > 0.0,
            "seed {seed} ({kind}): triangle {t:?} not CCW"
        );
    }
    // Every point is in a triangle or merged into one that is kept, unless the cloud has no
    // triangle at all (fewer than three distinct points, or all collinear).
    let mut used = vec![false; pts.len()];
    for t in &tri.triangles {
        for &k in t {
            used[k] = true;
        }
    }
    for m in &tri.merged {
        assert!(m.kept < m.index, "seed {seed} ({kind}): {m:?}");
        assert!(!used[m.index], "seed {seed} ({kind}): merged {m:?} used");
    }
    if !tri.triangles.is_empty() {
        let merged: Vec<usize> = tri.merged.iter().map(|m| m.index).collect();
        for k in 0..pts.len() {
            assert!(
                used[k] || merged.binary_search(&k).is_ok(),
                "seed {seed} ({kind}): point {k} is in no triangle and not merged"
            );
        }
    }
    for alpha in [1.3, 3.0] {
        let params = AlphaShapeParams::new(alpha, Spacing::Uniform(h));
        let shape = alpha_shape_with(&pts, &params)
            .unwrap_or_else(|e| panic!("seed {seed} ({kind}), α {alpha}: {e}"));
        assert_eq!(shape.mesh.num_points(), pts.len(), "seed {seed} ({kind})");
        sanity_check(&shape.mesh)
            .unwrap_or_else(|e| panic!("seed {seed} ({kind}), α {alpha}: {e}"));
        // The alpha shape keeps a subset of the Delaunay triangles.
        for t in shape.mesh.triangles() {
            assert!(
                tri.triangles.binary_search(t).is_ok() || {
                    let mut r = *t;
                    r.rotate_left(1);
                    tri.triangles.contains(&r) || {
                        r.rotate_left(1);
                        tri.triangles.contains(&r)
                    }
                },
                "seed {seed} ({kind}): triangle {t:?} not Delaunay"
            );
        }
    }
}

#[test]
fn random_polygons_are_refused_or_meshed_with_every_particle() {
    let n = cases(200);
    let accepted = (0..n).filter(|&seed| polygon_case(seed)).count();
    // The generator must exercise both outcomes.
    assert!(accepted > 0 && (accepted as u64) < n, "{accepted} of {n}");
}

#[test]
fn random_clouds_triangulate_into_valid_meshes_over_every_point() {
    for seed in 0..cases(200) {
        cloud_case(seed);
    }
}

#[test]
#[ignore = "long: 20,000 cases of each (about three minutes in release)"]
fn random_polygons_and_clouds_long() {
    for seed in 1_000_000..1_020_000 {
        polygon_case(seed);
        cloud_case(seed);
    }
}

/// Found by `random_clouds_triangulate_into_valid_meshes_over_every_point` (seed 2): three
/// nearly collinear points whose rounded cross product has the wrong sign. The triangulation
/// turned spade's counter-clockwise triangle over by that rounded test, giving a clockwise
/// one.
#[test]
fn a_nearly_collinear_triangle_stays_counter_clockwise() {
    let pts = [
        [0.11298495523222447, -0.18260977937965367],
        [-0.22565506996990406, 0.3647107038137047],
        [0.23576592526632656, -0.3810521808822614],
    ];
    let tri = delaunay(&pts).unwrap();
    assert_eq!(tri.triangles.len(), 1);
    let [a, b, c] = tri.triangles[0].map(|k| robust::Coord {
        x: pts[k][0],
        y: pts[k][1],
    });
    assert!(robust::orient2d(a, b, c) > 0.0, "{:?}", tri.triangles);
}
