//! The deposit analysis (`talus_scenarios::deposit`) on synthetic end states of a
//! transport-limited cliff: a cliff of height 40 m whose rock core below the scree follows
//! a Fisher-Lehmann profile, a retreated face above it and a straight scree of a known angle
//! in front, filled with particles and meshed by the alpha shape; the debris particles carry
//! a large displacement and initial areas that make a known bulking.

use talus_pfem::geometry::{
    AlphaShapeParams, Point, Polygon, Spacing, alpha_shape_with, boundary_edges, fill_polygon,
};
use talus_scenarios::deposit::{Deposit, DepositError, DepositInput, analyse};
use talus_scenarios::fisher_lehmann::FisherLehmann;

const H: f64 = 40.0;
const SPACING: f64 = 1.0;
/// The failure criterion's crest displacement, 3.5·10⁻³ H.
const THRESHOLD: f64 = 3.5e-3 * H;
/// The cliff body extends to this x.
const BACK: f64 = 100.0;

/// The shape of a synthetic deposit.
#[derive(Clone, Copy)]
struct Shape {
    /// The scree top's height above the base (m).
    scree_top: f64,
    /// The scree angle (degrees).
    scree_deg: f64,
    /// The bulking the initial areas are set to.
    bulking: f64,
    /// The angle of the retreated face above the scree (degrees).
    face_deg: f64,
    /// The core is the Fisher-Lehmann core (vertical original face, `scree_deg`,
    /// `bulking`) shifted by this much in x (m).
    shift: f64,
}

const PAPER_LIKE: Shape = Shape {
    scree_top: 24.0,
    scree_deg: 30.0,
    bulking: 1.2,
    face_deg: 90.0,
    shift: 0.0,
};

/// A particle set and what is known of it.
struct Fixture {
    position: Vec<Point>,
    initial_position: Vec<Point>,
    displacement: Vec<Point>,
    area: Vec<f64>,
    initial_area: Vec<f64>,
    triangles: Vec<[usize; 3]>,
    boundary: Vec<bool>,
    /// Which particles were made debris.
    debris: Vec<bool>,
    /// The Fisher-Lehmann model the core follows (before the shift).
    model: FisherLehmann,
    /// Where the scree top meets the face, and the crest.
    junction: Point,
    crest: Point,
}

fn cot(deg: f64) -> f64 {
    if deg == 90.0 {
        0.0
    } else {
        1.0 / deg.to_radians().tan()
    }
}

/// Area of a closed polygon (shoelace), positive counter-clockwise.
fn shoelace(points: &[Point]) -> f64 {
    let n = points.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

impl Fixture {
    fn new(shape: Shape) -> Self {
        let model = FisherLehmann::vertical(H, shape.scree_deg, shape.bulking).unwrap();
        let core_x = |y: f64| model.core_x(y) + shape.shift;
        let ys = shape.scree_top;
        let junction = [core_x(ys), ys];
        let crest = [junction[0] + (H - ys) * cot(shape.face_deg), H];
        let scree_toe = [junction[0] - ys * cot(shape.scree_deg), 0.0];
        let mut outline = vec![scree_toe, [BACK, 0.0], [BACK, H], crest];
        if ys < H {
            outline.push(junction);
        }
        let polygon = Polygon::new(outline).unwrap();
        let cloud = fill_polygon(&polygon, SPACING).unwrap();
        let mesh = alpha_shape_with(
            &cloud.points,
            &AlphaShapeParams::new(1.3, Spacing::Uniform(SPACING))
                .with_known_boundary(&cloud.boundary_edges),
        )
        .unwrap()
        .mesh;
        let position = cloud.points.clone();
        let n = position.len();
        let triangles = mesh.triangles().to_vec();
        let mut boundary = vec![false; n];
        for [a, b] in boundary_edges(n, &triangles).unwrap() {
            boundary[a] = true;
            boundary[b] = true;
        }
        let mut area = vec![0.0; n];
        for t in 0..mesh.num_triangles() {
            let third = mesh.triangle_signed_area(t) / 3.0;
            for &i in &triangles[t] {
                area[i] += third;
            }
        }
        let debris: Vec<bool> = position
            .iter()
            .map(|p| p[1] < ys && p[0] < core_x(p[1].max(0.0)))
            .collect();
        // The debris region: the ground, the core and the scree surface.
        let mut region = vec![scree_toe];
        region.extend((0..=400).map(|i| {
            let y = ys * i as f64 / 400.0;
            [core_x(y), y]
        }));
        let num_debris = debris.iter().filter(|&&d| d).count();
        let debris_initial = shoelace(&region) / shape.bulking / num_debris as f64;
        let moved = [-4.0, -3.0];
        let displacement: Vec<Point> = debris
            .iter()
            .map(|&d| if d { moved } else { [1e-3, -1e-3] })
            .collect();
        let initial_position = position
            .iter()
            .zip(&displacement)
            .map(|(p, d)| [p[0] - d[0], p[1] - d[1]])
            .collect();
        let initial_area = debris
            .iter()
            .zip(&area)
            .map(|(&d, &a)| if d { debris_initial } else { a })
            .collect();
        Self {
            position,
            initial_position,
            displacement,
            area,
            initial_area,
            triangles,
            boundary,
            debris,
            model,
            junction,
            crest,
        }
    }

    fn input(&self) -> DepositInput<'_> {
        DepositInput {
            position: &self.position,
            initial_position: &self.initial_position,
            displacement: &self.displacement,
            area: &self.area,
            initial_area: &self.initial_area,
            triangles: &self.triangles,
            boundary: &self.boundary,
            height: H,
            base_level: 0.0,
            toe_x: 0.0,
            original_face_angle_deg: 90.0,
            spacing: SPACING,
        }
    }

    fn analyse(&self) -> Deposit {
        analyse(&self.input(), THRESHOLD).unwrap()
    }
}

fn near(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} against {b} (tolerance {tol})"
    );
}

#[test]
fn a_fisher_lehmann_deposit_is_measured() {
    let fixture = Fixture::new(PAPER_LIKE);
    let deposit = fixture.analyse();
    assert_eq!(deposit.debris, fixture.debris);
    assert_eq!(deposit.free_debris, 0);

    near(deposit.scree_angle_deg(), 30.0, 1.0, "scree angle");
    assert!(deposit.scree.points.len() >= 10, "{:?}", deposit.scree);
    assert!(deposit.scree.rms < 0.25 * SPACING, "{:?}", deposit.scree);
    // Every scree point is a debris particle between the trimmed ends of the surface.
    for p in &deposit.scree.points {
        assert!(p[1] > 0.1 * PAPER_LIKE.scree_top && p[1] < 0.9 * PAPER_LIKE.scree_top);
    }
    near(
        deposit.scree_top,
        PAPER_LIKE.scree_top,
        SPACING,
        "scree top",
    );

    let face = deposit.face.as_ref().expect("an exposed face");
    near(face.angle_deg, 90.0, 1.5, "face angle");
    assert_eq!(deposit.face_is_parallel(), Some(true));
    for p in &face.points {
        near(p[0], fixture.junction[0], SPACING, "face point x");
        assert!(p[1] > PAPER_LIKE.scree_top && p[1] < H);
    }

    let crest = deposit.crest.expect("a crest");
    near(crest[0], fixture.crest[0], SPACING, "crest x");
    near(crest[1], H, 1e-9, "crest y");
    near(
        deposit.crest_retreat.unwrap(),
        fixture.crest[0],
        SPACING,
        "crest retreat",
    );

    near(deposit.bulking, 1.2, 0.03 * 1.2, "bulking");
    let eroded: f64 = (0..fixture.debris.len())
        .filter(|&i| fixture.debris[i])
        .map(|i| fixture.initial_area[i])
        .sum();
    near(deposit.eroded_area, eroded, 1e-9 * eroded, "eroded area");
    near(
        deposit.debris_area,
        deposit.bulking * deposit.eroded_area,
        1e-9 * eroded,
        "debris area",
    );

    // The core: one point per height bin up to the scree top, sorted, on the model's core.
    assert!(deposit.core.len() as f64 >= PAPER_LIKE.scree_top / SPACING - 1.0);
    assert!(deposit.core.windows(2).all(|w| w[0][1] <= w[1][1]));
    for p in &deposit.core {
        assert!(p[1] <= deposit.scree_top + 1e-12);
        assert!(
            fixture.model.distance_to_core(*p) < SPACING,
            "core point {p:?}"
        );
    }
    let model = deposit.fisher_lehmann.as_ref().unwrap();
    near(
        model.scree_angle_deg(),
        deposit.scree_angle_deg(),
        0.0,
        "model α",
    );
    near(model.bulking(), deposit.bulking, 0.0, "model k");
    let over_h = deposit.core_distance_mean_over_h.unwrap();
    assert!(over_h < 0.02, "core distance / H = {over_h}");
    near(
        deposit.reference_crest_retreat.unwrap(),
        fixture.model.retreat(PAPER_LIKE.scree_top),
        1.5 * SPACING,
        "reference crest retreat",
    );

    let summary = serde_json::to_value(deposit.summary()).unwrap();
    for key in [
        "scree_angle_deg",
        "scree_fit_rms",
        "face_angle_deg",
        "bulking",
        "debris_area",
        "eroded_area",
        "crest_retreat",
        "core_distance_mean",
        "core_distance_mean_over_h",
        "core_points",
    ] {
        assert!(
            summary.get(key).is_some(),
            "summary without {key}: {summary}"
        );
    }
    assert_eq!(summary["core_points"], deposit.core.len());
    assert_eq!(summary["scree_angle_deg"], deposit.scree_angle_deg());
}

#[test]
fn a_core_off_the_model_is_far_from_it() {
    let right = Fixture::new(PAPER_LIKE).analyse();
    let right_distance = right.core_distance_mean.unwrap();
    // The core points are particles of the rock, about h/2 inside the interface.
    assert!(right_distance < 0.6 * SPACING, "{right_distance}");
    // The same deposit with its core, face and scree 5 m further into the cliff.
    let shifted = Fixture::new(Shape {
        shift: 5.0,
        ..PAPER_LIKE
    })
    .analyse();
    near(shifted.scree_angle_deg(), 30.0, 1.0, "shifted scree angle");
    let far = shifted.core_distance_mean_over_h.unwrap();
    assert!(far > 0.075, "shifted core distance / H = {far}");
    assert!(far * H > 5.0 * right_distance);
    // The right deposit against a wrong model (a much steeper scree).
    let wrong = FisherLehmann::vertical(H, 45.0, right.bulking).unwrap();
    let wrong_distance = right.core_distance_to(&wrong).unwrap();
    assert!(
        wrong_distance > 3.0 * right_distance && wrong_distance > 0.04 * H,
        "wrong model {wrong_distance} against {right_distance}"
    );
    // The method gives the same number as the stored one for the stored model.
    let model = right.fisher_lehmann.as_ref().unwrap();
    near(
        right.core_distance_to(model).unwrap(),
        right_distance,
        1e-12,
        "core distance",
    );
}

#[test]
fn a_leaning_face_and_a_steeper_scree_are_measured() {
    let shape = Shape {
        scree_top: 18.0,
        scree_deg: 36.0,
        bulking: 1.4,
        face_deg: 80.0,
        shift: 0.0,
    };
    let fixture = Fixture::new(shape);
    let deposit = fixture.analyse();
    near(deposit.scree_angle_deg(), 36.0, 1.0, "scree angle");
    near(deposit.face_angle_deg().unwrap(), 80.0, 2.0, "face angle");
    near(
        deposit.face_deviation_deg().unwrap(),
        -10.0,
        2.0,
        "deviation",
    );
    near(deposit.bulking, 1.4, 0.03 * 1.4, "bulking");
    near(
        deposit.crest_retreat.unwrap(),
        fixture.crest[0],
        SPACING,
        "crest retreat",
    );
    assert!(deposit.core_distance_mean_over_h.unwrap() < 0.02);
    // The scree stops below H/2: the rock face is the exposed face.
    near(
        deposit.summary().rock_face_angle_deg.unwrap(),
        80.0,
        2.0,
        "rock face angle",
    );
}

/// The face's outer 2 m slides as a skin of debris over the rock, from the scree top to the
/// crest: no free face is exposed, and the rock face beneath keeps the face's angle.
#[test]
fn a_face_under_a_sliding_skin_has_a_rock_face_but_no_free_face() {
    let shape = Shape {
        scree_top: 12.0,
        scree_deg: 30.0,
        bulking: 1.2,
        face_deg: 84.0,
        shift: 0.0,
    };
    let mut fixture = Fixture::new(shape);
    let (j, skin) = (fixture.junction, 2.0);
    let face_x = |y: f64| j[0] + (y - j[1]) * cot(shape.face_deg);
    for i in 0..fixture.position.len() {
        let p = fixture.position[i];
        if p[1] > j[1] && p[0] < face_x(p[1]) + skin {
            fixture.debris[i] = true;
            fixture.displacement[i] = [-4.0, -3.0];
        }
    }
    let deposit = fixture.analyse();
    assert!(
        deposit.face.is_none(),
        "an exposed face: {:?}",
        deposit.face
    );
    let summary = deposit.summary();
    near(
        summary.rock_face_angle_deg.unwrap(),
        84.0,
        2.0,
        "rock face angle",
    );
    assert!(summary.rock_face_points >= 10, "{summary:?}");
    // The rock face lies behind the skin.
    let rock = deposit.rock_face.as_ref().unwrap();
    for p in &rock.points {
        assert!(
            p[0] >= face_x(p[1]) + skin - 1e-9,
            "a rock face point {p:?} in the skin"
        );
    }
}

#[test]
fn a_scree_up_to_the_crest_leaves_no_face() {
    let shape = Shape {
        scree_top: H,
        ..PAPER_LIKE
    };
    let fixture = Fixture::new(shape);
    let deposit = fixture.analyse();
    assert!(deposit.face.is_none(), "{:?}", deposit.face);
    assert_eq!(deposit.face_is_parallel(), None);
    assert_eq!(deposit.summary().face_angle_deg, None);
    near(deposit.scree_angle_deg(), 30.0, 1.0, "scree angle");
    near(
        deposit.crest.unwrap()[0],
        fixture.crest[0],
        SPACING,
        "crest",
    );
    near(deposit.scree_top, H, SPACING, "scree top");
    assert!(deposit.core_distance_mean_over_h.unwrap() < 0.02);
}

/// Debris left on the lip of the face, 3 m deep behind the old crest, is not the scree's
/// top: above a vertical face its bins neighbour the scree's top bin, above a leaning one
/// the face's bins lie between; in both the scree keeps its top, angle and fit, and the face
/// is not buried.
#[test]
fn debris_on_the_lip_is_not_the_scree_top() {
    for face_deg in [90.0, 80.0] {
        let shape = Shape {
            face_deg,
            ..PAPER_LIKE
        };
        let reference = Fixture::new(shape).analyse();
        let mut fixture = Fixture::new(shape);
        let lip = 3.0;
        let mut on_lip = 0;
        for i in 0..fixture.position.len() {
            let p = fixture.position[i];
            if p[1] >= H - lip && p[0] < fixture.crest[0] + lip {
                fixture.debris[i] = true;
                fixture.displacement[i] = [-0.5, -0.2];
                on_lip += 1;
            }
        }
        assert!(on_lip >= 9, "{face_deg}°: {on_lip} particles on the lip");
        let deposit = fixture.analyse();
        let what = format!("{face_deg}° face");
        near(deposit.scree_top, reference.scree_top, 1e-9, &what);
        near(deposit.scree_top, shape.scree_top, SPACING, &what);
        assert_eq!(deposit.scree, reference.scree, "{what}");
        near(deposit.scree_angle_deg(), 30.0, 1.0, &what);
        assert!(deposit.face_exposed_points > 0, "{what}: {deposit:?}");
        assert!(!deposit.face_buried(0.0, SPACING), "{what}: buried");
        assert!(
            !reference.face_buried(0.0, SPACING),
            "{what}: reference buried"
        );
    }
}

/// Debris lying on a 45° face above 25 m, with no scree below it at the base, is not a
/// scree: it does not rest on the base, so it neither sets a scree top nor buries the face.
#[test]
fn debris_on_the_face_above_the_base_is_not_a_scree() {
    let shape = Shape {
        scree_top: 1.0,
        face_deg: 45.0,
        ..PAPER_LIKE
    };
    let mut fixture = Fixture::new(shape);
    let j = fixture.junction;
    let face_x = |y: f64| j[0] + (y - j[1]) * cot(shape.face_deg);
    let mut on_face = 0;
    for i in 0..fixture.position.len() {
        let p = fixture.position[i];
        if p[1] > 25.0 && p[0] < face_x(p[1]) + 2.0 {
            fixture.debris[i] = true;
            fixture.displacement[i] = [-0.5, -0.5];
            on_face += 1;
        }
    }
    assert!(on_face >= 20, "{on_face} particles on the face");
    match analyse(&fixture.input(), THRESHOLD) {
        Err(DepositError::TooFewPoints { what, .. }) => assert_eq!(what, "scree"),
        Ok(d) => {
            assert!(d.scree_top < 25.0, "a scree top at {} m", d.scree_top);
            assert!(!d.face_buried(0.0, SPACING), "buried: {d:?}");
        }
        Err(e) => panic!("{e}"),
    }
}

/// A scree up to the crest buries the face; one that stops short of it does not.
#[test]
fn only_a_scree_up_to_the_crest_buries_the_face() {
    let full = Fixture::new(Shape {
        scree_top: H,
        ..PAPER_LIKE
    })
    .analyse();
    assert!(full.face_buried(0.0, SPACING));
    let short = Fixture::new(PAPER_LIKE).analyse();
    assert!(!short.face_buried(0.0, SPACING));
    // Five spacings short of the crest is not buried.
    let near_top = Fixture::new(Shape {
        scree_top: H - 5.0 * SPACING,
        ..PAPER_LIKE
    })
    .analyse();
    assert!(
        !near_top.face_buried(0.0, SPACING),
        "{}",
        near_top.scree_top
    );
}

#[test]
fn stray_and_free_debris_leave_the_scree_alone() {
    let clean = Fixture::new(PAPER_LIKE);
    let reference = clean.analyse();
    let mut fixture = Fixture::new(PAPER_LIKE);
    // A particle on the top, behind the crest, that moved past the threshold.
    let stray = (0..fixture.position.len())
        .find(|&i| {
            fixture.boundary[i] && fixture.position[i][1] == H && fixture.position[i][0] > 60.0
        })
        .unwrap();
    fixture.displacement[stray] = [0.5, 0.0];
    // A debris particle thrown clear of the mesh, in front of the scree.
    fixture.position.push([-60.0, 0.3]);
    fixture.initial_position.push([5.0, 30.0]);
    fixture.displacement.push([-65.0, -29.7]);
    fixture.area.push(0.0);
    fixture.initial_area.push(0.8);
    fixture.boundary.push(false);
    let deposit = fixture.analyse();
    assert_eq!(deposit.scree, reference.scree);
    assert_eq!(deposit.crest, reference.crest);
    assert_eq!(deposit.core, reference.core);
    assert_eq!(deposit.free_debris, 1);
    assert!(deposit.debris[stray]);
    near(
        deposit.eroded_area,
        reference.eroded_area + 0.8 + fixture.initial_area[stray],
        1e-9,
        "eroded area",
    );
    near(deposit.bulking, reference.bulking, 0.005, "bulking");
    // The free particle counts in the eroded area, not in the bulking's sums.
    let meshed_only = (reference.debris_area + fixture.area[stray])
        / (reference.eroded_area + fixture.initial_area[stray]);
    near(
        deposit.bulking,
        meshed_only,
        1e-12,
        "bulking of the meshed debris",
    );
}

#[test]
fn bad_input_is_refused_by_name() {
    let fixture = Fixture::new(PAPER_LIKE);
    let n = fixture.position.len();
    let short_points = &fixture.position[..n - 1];
    let short_values = &fixture.area[..n - 1];
    let short_flags = &fixture.boundary[..n - 1];
    let cases: [(&str, DepositInput<'_>); 5] = [
        (
            "initial_position",
            DepositInput {
                initial_position: short_points,
                ..fixture.input()
            },
        ),
        (
            "displacement",
            DepositInput {
                displacement: short_points,
                ..fixture.input()
            },
        ),
        (
            "area",
            DepositInput {
                area: short_values,
                ..fixture.input()
            },
        ),
        (
            "initial_area",
            DepositInput {
                initial_area: short_values,
                ..fixture.input()
            },
        ),
        (
            "boundary",
            DepositInput {
                boundary: short_flags,
                ..fixture.input()
            },
        ),
    ];
    for (name, input) in cases {
        assert_eq!(
            analyse(&input, THRESHOLD).unwrap_err(),
            DepositError::LengthMismatch {
                name,
                expected: n,
                got: n - 1
            }
        );
    }

    let spacing = DepositInput {
        spacing: 0.0,
        ..fixture.input()
    };
    assert!(matches!(
        analyse(&spacing, THRESHOLD),
        Err(DepositError::InvalidParameter {
            name: "spacing",
            ..
        })
    ));
    let height = DepositInput {
        height: f64::NAN,
        ..fixture.input()
    };
    assert!(matches!(
        analyse(&height, THRESHOLD),
        Err(DepositError::InvalidParameter { name: "height", .. })
    ));
    assert!(matches!(
        analyse(&fixture.input(), -1.0),
        Err(DepositError::InvalidParameter {
            name: "displaced_threshold",
            ..
        })
    ));

    let mut area = fixture.area.clone();
    area[7] = -1.0;
    let negative = DepositInput {
        area: &area,
        ..fixture.input()
    };
    assert!(matches!(
        analyse(&negative, THRESHOLD),
        Err(DepositError::InvalidValue {
            name: "area",
            index: 7,
            ..
        })
    ));

    let mut triangles = fixture.triangles.clone();
    triangles[3][1] = n;
    let out_of_range = DepositInput {
        triangles: &triangles,
        ..fixture.input()
    };
    assert_eq!(
        analyse(&out_of_range, THRESHOLD).unwrap_err(),
        DepositError::TriangleIndex {
            triangle: 3,
            index: n,
            num_particles: n
        }
    );

    assert_eq!(
        analyse(&fixture.input(), 1e3).unwrap_err(),
        DepositError::NoDebris { threshold: 1e3 }
    );
    // Every particle moved a little: with a zero threshold all are debris.
    assert_eq!(
        analyse(&fixture.input(), 0.0).unwrap_err(),
        DepositError::NoUndisturbed { threshold: 0.0 }
    );

    // Two debris particles make no scree.
    let mut displacement = vec![[0.0, 0.0]; n];
    let toe: Vec<usize> = (0..n)
        .filter(|&i| fixture.debris[i] && fixture.boundary[i])
        .take(2)
        .collect();
    for &i in &toe {
        displacement[i] = [-4.0, -3.0];
    }
    let tiny = DepositInput {
        displacement: &displacement,
        ..fixture.input()
    };
    assert!(matches!(
        analyse(&tiny, THRESHOLD),
        Err(DepositError::TooFewPoints { what: "scree", found, needed: 3 }) if found < 3
    ));
}

/// A deterministic offset in [−1, 1] for particle `i` and coordinate `c`.
fn jitter(i: usize, c: usize) -> f64 {
    let mut z = (i as u64 * 2 + c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z ^= z >> 31;
    z = z.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 29;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn a_rough_deposit_is_measured_within_tolerance() {
    let mut fixture = Fixture::new(PAPER_LIKE);
    // Every particle moved by up to 0.15 h in each direction; the cells follow.
    for (i, p) in fixture.position.iter_mut().enumerate() {
        p[0] += 0.15 * SPACING * jitter(i, 0);
        p[1] += 0.15 * SPACING * jitter(i, 1);
    }
    let mut area = vec![0.0; fixture.position.len()];
    for t in &fixture.triangles {
        let [a, b, c] = t.map(|i| fixture.position[i]);
        let third = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])) / 3.0;
        for &i in t {
            area[i] += third;
        }
    }
    let scale: f64 = area.iter().sum::<f64>() / fixture.area.iter().sum::<f64>();
    near(scale, 1.0, 0.01, "total area after the jitter");
    fixture.area = area;
    let deposit = fixture.analyse();
    near(deposit.scree_angle_deg(), 30.0, 1.0, "scree angle");
    assert!(deposit.scree.rms > 0.01 * SPACING && deposit.scree.rms < 0.2 * SPACING);
    near(deposit.face_angle_deg().unwrap(), 90.0, 2.0, "face angle");
    near(deposit.bulking, 1.2, 0.04 * 1.2, "bulking");
    near(
        deposit.crest_retreat.unwrap(),
        fixture.crest[0],
        1.5 * SPACING,
        "crest retreat",
    );
    assert!(deposit.core_distance_mean.unwrap() < 0.7 * SPACING);
}
