//! Validation of the limit-analysis reference (`talus_scenarios::limit_analysis`):
//! against the classical upper bounds for vertical cuts, against an independent closed form
//! of the vertical cut, against numerical integration of the failed block, and by the
//! invariances the model must have. The paper's cliff (section 5: H = 40 m, γ = 20 kN/m³,
//! φ = 34°) is reported with `--nocapture`.

use std::f64::consts::PI;

use talus_scenarios::limit_analysis::*;

/// The paper's cliff (section 5): a vertical cliff H = 40 m with the level top 10 H deep
/// and the ground 2 H out in front.
fn paper_cliff() -> Profile {
    Profile::vertical_cliff(40.0, 400.0, 80.0).unwrap()
}

const GAMMA: f64 = 20e3; // N/m³
const PHI: f64 = 34.0; // degrees

fn stability_number(friction_deg: f64) -> f64 {
    let p = Profile::vertical_cliff(1.0, 10.0, 2.0).unwrap();
    let m = critical_cohesion(&p, friction_deg, 1.0, &SearchOptions::default()).unwrap();
    1.0 / m.cohesion_ratio
}

// ---------------------------------------------------------------------------------------
// An independent closed form of the vertical cut through the toe (Chen 1975, ch. 8, in the
// angles θ measured at the centre from the horizontal towards the cliff, turning down).
// With E = exp((θh − θ0) tan φ), per r0:
//   H/r0 = E sin θh − sin θ0,  L/r0 = cos θ0 − E cos θh (crest to upper end),
//   x_c/r0 = E cos θh (centre in front of the face),
//   f1 = [(3k cos θh + sin θh) E³ − 3k cos θ0 − sin θ0] / (3 (1 + 9k²))  (the spiral's fan),
//   f2 = (1/6) (L/r0) sin θ0 (2 cos θ0 − L/r0)                          (triangle C, A, crest),
//   f3 = (1/3) (H/r0) (x_c/r0)²                                         (triangle C, crest, toe),
//   γH/c = (H/r0) (E² − 1)/(2k) / (f1 − f2 − f3),   (E² − 1)/(2k) → θh − θ0 for φ = 0.
// ---------------------------------------------------------------------------------------

/// γH/c of the vertical-cut mechanism (θ0, θh), or `None` if it is not admissible (the
/// spiral must start on the top behind the crest, end at the toe with the centre in front of
/// the face, and stay behind the face and below the top in between).
fn chen_vertical_cut(theta0: f64, theta_h: f64, friction_deg: f64) -> Option<f64> {
    let k = friction_deg.to_radians().tan();
    let sweep = theta_h - theta0;
    if !(theta0 > 0.0 && sweep > 0.0 && theta_h < PI) {
        return None;
    }
    let e = (sweep * k).exp();
    let h = e * theta_h.sin() - theta0.sin();
    let l = theta0.cos() - e * theta_h.cos();
    let xc = e * theta_h.cos();
    if !(h > 0.0 && l > 0.0 && xc > 0.0) {
        return None;
    }
    // Points of the spiral (per r0, origin at the toe): x = xc − r cos θ, y = yc − r sin θ.
    let yc = e * theta_h.sin();
    for i in 1..64 {
        let t = theta0 + sweep * i as f64 / 64.0;
        let r = ((t - theta0) * k).exp();
        if xc - r * t.cos() > 1e-12 || yc - r * t.sin() > h + 1e-12 {
            return None;
        }
    }
    let f1 = ((3.0 * k * theta_h.cos() + theta_h.sin()) * e.powi(3)
        - 3.0 * k * theta0.cos()
        - theta0.sin())
        / (3.0 * (1.0 + 9.0 * k * k));
    let f2 = l * theta0.sin() * (2.0 * theta0.cos() - l) / 6.0;
    let f3 = h * xc * xc / 3.0;
    let g = if k == 0.0 {
        sweep
    } else {
        (e * e - 1.0) / (2.0 * k)
    };
    let work = f1 - f2 - f3;
    (work > 0.0).then(|| h * g / work)
}

/// The least γH/c of the closed form: a 200 × 200 grid over (θ0, θh), then grids shrinking
/// about the best point.
fn chen_vertical_cut_minimum(friction_deg: f64) -> (f64, f64, f64) {
    let n = 200;
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 1..n {
        for j in 1..n {
            let t0 = 0.5 * PI * i as f64 / n as f64;
            let th = t0 + (PI - t0) * j as f64 / n as f64;
            if let Some(ns) = chen_vertical_cut(t0, th, friction_deg)
                && ns < best.0
            {
                best = (ns, t0, th);
            }
        }
    }
    let mut h = PI / n as f64;
    for _ in 0..60 {
        let (_, c0, ch) = best;
        for i in -10..=10 {
            for j in -10..=10 {
                let (t0, th) = (c0 + h * i as f64 / 10.0, ch + h * j as f64 / 10.0);
                if let Some(ns) = chen_vertical_cut(t0, th, friction_deg)
                    && ns < best.0
                {
                    best = (ns, t0, th);
                }
            }
        }
        h *= 0.5;
    }
    best
}

#[test]
fn vertical_cut_phi_0_is_the_classical_3_83() {
    // Chen (1975), "Limit analysis and soil plasticity", Elsevier, ch. 8: the upper bound of
    // the critical height of a vertical cut by a rotational (circular, φ = 0) mechanism
    // through the toe, H_c = 3.83 c/γ.
    let ns = stability_number(0.0);
    eprintln!("vertical cut, φ = 0: γH/c = {ns:.5} (Chen 1975: 3.83)");
    assert!((ns - 3.83).abs() < 0.005, "γH/c = {ns}");
    // Three digits, not more: the planar wedge gives 4 and the best circle lies below it.
    assert!(ns < 4.0);
}

#[test]
fn vertical_cuts_match_chen_s_table() {
    // Chen (1975), ch. 8, stability factors γH/c of log-spiral mechanisms for β = 90°, as
    // quoted (two decimals) in the verification notes of a public slope-stability code,
    // whose author marks them as recalled and unchecked against the book; the book itself
    // could not be consulted. Chen searched a coarser set of mechanisms than ours, which
    // contains his, so our minimum may only be lower (a better upper bound) by the rounding
    // or a little more.
    let quoted = [(10.0, 4.59), (20.0, 5.51), (30.0, 6.69), (40.0, 8.30)];
    for (phi, chen) in quoted {
        let ns = stability_number(phi);
        eprintln!("vertical cut, φ = {phi}°: γH/c = {ns:.4} (Chen 1975, quoted: {chen:.2})");
        assert!(ns <= chen + 0.005, "φ = {phi}: {ns} above Chen's {chen}");
        assert!(
            ns >= chen - 0.015,
            "φ = {phi}: {ns} far below Chen's {chen}"
        );
    }
}

#[test]
fn vertical_cuts_match_an_independent_closed_form() {
    // The general machinery (any polyline, exact fans, Nelder-Mead) against the vertical
    // cut's own closed form minimised by brute force.
    for phi in [0.0, 10.0, 20.0, 30.0, 34.0, 40.0] {
        let (chen, t0, th) = chen_vertical_cut_minimum(phi);
        let ns = stability_number(phi);
        eprintln!(
            "φ = {phi:4}°: search {ns:.7}, closed form {chen:.7} at θ0 = {t0:.5}, θh = {th:.5}"
        );
        assert!(
            (ns - chen).abs() <= 1e-6 * chen,
            "φ = {phi}: {ns} vs {chen}"
        );
    }
}

#[test]
fn one_mechanism_matches_the_closed_form() {
    // A given (θ0, θh): the evaluation of the spiral on the profile equals the closed form.
    let p = Profile::vertical_cliff(1.0, 10.0, 2.0).unwrap();
    for (phi, t0, th) in [
        (0.0, 0.45, 1.05),
        (20.0, 0.6, 1.2),
        (34.0, 0.84, 1.2),
        (34.0, 0.9, 1.15),
    ] {
        let k = f64::to_radians(phi).tan();
        let e = ((th - t0) * k).exp();
        let r0 = 1.0 / (e * f64::sin(th) - f64::sin(t0));
        let centre = [r0 * e * f64::cos(th), r0 * e * f64::sin(th)];
        // θ (Chen) = polar angle − π for a cliff facing +x.
        let spiral = LogSpiral::new(centre, r0, PI + t0, PI + th, phi).unwrap();
        let e = evaluate_mechanism(&p, &spiral, 1.0).unwrap();
        assert_eq!(e.admissibility, Admissibility::Admissible);
        let chen = chen_vertical_cut(t0, th, phi).unwrap();
        assert!(
            (1.0 / e.cohesion - chen).abs() < 1e-10 * chen,
            "{} vs {chen}",
            1.0 / e.cohesion
        );
    }
}

// ---------------------------------------------------------------------------------------
// The rates of work against numerical integration.
// ---------------------------------------------------------------------------------------

/// Area and ∫∫ x dA of a polygon (either orientation, returned for counter-clockwise).
fn shoelace(poly: &[[f64; 2]]) -> (f64, f64) {
    let (mut a, mut mx) = (0.0, 0.0);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let c = p[0] * q[1] - q[0] * p[1];
        a += 0.5 * c;
        mx += (p[0] + q[0]) * c / 6.0;
    }
    if a < 0.0 { (-a, -mx) } else { (a, mx) }
}

#[test]
fn block_integrals_match_the_shoelace_of_a_fine_polygon() {
    // The second failure of the paper's cliff: a block bounded by the level top, the first
    // failure's spiral (as a polyline) and the new spiral.
    let fine = SearchOptions {
        spiral_segments: 8192,
        ..SearchOptions::default()
    };
    let first = critical_cohesion(&paper_cliff(), PHI, GAMMA, &fine).unwrap();
    let second = critical_cohesion(&first.remaining_profile, PHI, GAMMA, &fine).unwrap();
    for m in [&first, &second] {
        let (area, mx) = shoelace(&m.removed_polygon);
        let xc = m.spiral.centre()[0];
        let lever = xc * area - mx;
        assert!(
            (area - m.removed_area).abs() < 1e-6 * area,
            "{area} vs {}",
            m.removed_area
        );
        assert!(
            (GAMMA * lever - m.weight_work).abs() < 1e-6 * m.weight_work,
            "{} vs {}",
            GAMMA * lever,
            m.weight_work
        );
        // The dissipation as the line integral ∫ c |v| cos φ dl along the polyline.
        let pts = m.spiral.points(8192);
        let c = m.spiral.centre();
        let cos_phi = PHI.to_radians().cos();
        let d: f64 = pts
            .windows(2)
            .map(|w| {
                let mid = [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])];
                let r = (mid[0] - c[0]).hypot(mid[1] - c[1]);
                r * cos_phi * (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])
            })
            .sum();
        assert!(
            (d - m.unit_dissipation).abs() < 1e-6 * d,
            "{d} vs {}",
            m.unit_dissipation
        );
    }
}

// ---------------------------------------------------------------------------------------
// The paper's cliff and its sequence of failures.
// ---------------------------------------------------------------------------------------

#[test]
fn paper_cliff_first_failure() {
    let m = critical_cohesion(&paper_cliff(), PHI, GAMMA, &SearchOptions::default()).unwrap();
    let cr = -m.upper_end[0] / 40.0;
    eprintln!(
        "paper's cliff, first failure: c = {:.1} kPa, c/(γH) = {:.4}, CR/H = {:.4}, area {:.1} m², \
         sweep {:.4} rad, {} evaluations",
        m.cohesion / 1e3,
        m.cohesion_ratio,
        cr,
        m.removed_area,
        m.spiral.sweep(),
        m.evaluations
    );
    // The vertical cut's closed form at φ = 34°.
    let (chen, _, _) = chen_vertical_cut_minimum(PHI);
    assert!((1.0 / m.cohesion_ratio - chen).abs() < 1e-6 * chen);
    // Between Chen's tabulated φ = 30° and 35° values (quoted 6.69 and 7.43).
    assert!(m.cohesion_ratio < 1.0 / 6.69 && m.cohesion_ratio > 1.0 / 7.43);
    // The lower end is the toe, the upper end on the top behind the crest.
    assert!(m.lower_end[0].abs() < 1e-9 && m.lower_end[1].abs() < 1e-9);
    assert!((m.upper_end[1] - 40.0).abs() < 1e-9 && cr > 0.0);
    // c = ratio · γH.
    assert!((m.cohesion - m.cohesion_ratio * GAMMA * 40.0).abs() < 1e-9 * m.cohesion);
}

fn report(name: &str, seq: &[FailureStep]) {
    eprintln!("{name}:");
    for s in seq {
        eprintln!(
            "  failure {}: c/(γH) = {:.5}  (c = {:6.2} kPa)  CR/H = {:.4}  area/H² = {:.4}  lower end ({:.2}, {:.2}) m",
            s.index,
            s.cohesion_ratio,
            s.cohesion / 1e3,
            s.crest_retreat_ratio,
            s.removed_area / 1600.0,
            s.spiral.lower_end()[0],
            s.spiral.lower_end()[1],
        );
    }
}

#[test]
fn paper_cliff_sequence_of_four_failures() {
    let seq = failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &SearchOptions::default()).unwrap();
    report("paper's cliff, mechanisms through the toe", &seq);
    assert_eq!(seq.len(), 4);
    for w in seq.windows(2) {
        // Weathering must go on between failures: each profile left is more stable.
        assert!(
            w[1].cohesion < w[0].cohesion,
            "{} then {}",
            w[0].cohesion,
            w[1].cohesion
        );
        // The crest retreats.
        assert!(w[1].crest_retreat > w[0].crest_retreat);
    }
    for s in &seq {
        // Every failure passes through the (unchanged) toe and starts on the top level.
        assert!(s.spiral.lower_end()[0].abs() < 1e-9 && s.spiral.lower_end()[1].abs() < 1e-9);
        assert!((s.profile.crest()[1] - 40.0).abs() < 1e-9);
        assert_eq!(s.profile.toe(), [0.0, 0.0]);
        assert!(s.removed_area > 0.0);
        let (a, _) = shoelace(&s.removed_polygon);
        assert!((a - s.removed_area).abs() < 1e-3 * a);
    }
}

#[test]
fn paper_cliff_sequence_with_the_lower_end_free_on_the_face() {
    let face = SearchOptions {
        lower_end: LowerEnd::Face,
        ..SearchOptions::default()
    };
    let toe = failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &SearchOptions::default()).unwrap();
    let free = failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &face).unwrap();
    report("paper's cliff, lower end free on the face", &free);
    // The first failure of a vertical cut passes through the toe either way.
    assert!((free[0].cohesion - toe[0].cohesion).abs() < 1e-6 * toe[0].cohesion);
    // Toe mechanisms are among the face's: a free lower end never needs less cohesion.
    let second = critical_cohesion(&toe[0].profile, PHI, GAMMA, &face).unwrap();
    assert!(second.cohesion >= toe[1].cohesion * (1.0 - 1e-6));
    for w in free.windows(2) {
        assert!(w[1].cohesion < w[0].cohesion);
    }
}

#[test]
fn each_failure_spiral_lies_inside_the_material() {
    // Sample the spiral of each failure: inside the material of the profile it failed from
    // (the profile closed far below), or on its surface.
    let face = SearchOptions {
        lower_end: LowerEnd::Face,
        ..SearchOptions::default()
    };
    for opts in [SearchOptions::default(), face] {
        check_inside_material(&failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &opts).unwrap());
    }
}

fn check_inside_material(seq: &[FailureStep]) {
    let mut before = paper_cliff();
    for s in seq {
        let mut poly: Vec<[f64; 2]> = before.vertices().to_vec();
        let (first, last) = (poly[0], poly[poly.len() - 1]);
        poly.push([last[0], -1000.0]);
        poly.push([first[0], -1000.0]);
        let pl = before.polyline();
        for p in s.spiral.points(2000).iter().skip(1).take(1999) {
            let inside = talus_scenarios::pfem::geometry::primitives::point_in_polygon(*p, &poly);
            assert!(
                inside || pl.distance(*p) < 1e-6,
                "failure {}: {p:?} outside",
                s.index
            );
        }
        before = s.profile.clone();
    }
}

#[test]
fn the_search_beats_a_dense_grid() {
    // The second failure of the paper's cliff, where the new spiral must stay behind the
    // first: no mechanism of a dense grid over (distance behind the toe, sweep) needs more
    // cohesion than the one found.
    let first = critical_cohesion(&paper_cliff(), PHI, GAMMA, &SearchOptions::default()).unwrap();
    let profile = &first.remaining_profile;
    let found = critical_cohesion(profile, PHI, GAMMA, &SearchOptions::default()).unwrap();
    let s_toe = profile.arc_length_at(profile.toe_index());
    let toe = profile.toe();
    let mut best = 0.0_f64;
    for i in 1..=150 {
        let s = s_toe - 150.0 * i as f64 / 150.0;
        for j in 1..=150 {
            let sweep = 2.0 * j as f64 / 150.0;
            let spiral = LogSpiral::through(profile.point_at(s), toe, sweep, PHI).unwrap();
            let e = evaluate_mechanism(profile, &spiral, GAMMA).unwrap();
            if e.admissibility == Admissibility::Admissible {
                best = best.max(e.cohesion);
            }
        }
    }
    eprintln!(
        "second failure: search {:.2} Pa, dense grid {best:.2} Pa",
        found.cohesion
    );
    assert!(best > 0.0 && best <= found.cohesion * (1.0 + 1e-9));
    assert!(best > found.cohesion * 0.99);
}

// ---------------------------------------------------------------------------------------
// Invariances.
// ---------------------------------------------------------------------------------------

#[test]
fn scaling_height_and_cohesion_together_changes_nothing() {
    let opts = SearchOptions::default();
    let big = failure_sequence(&paper_cliff(), PHI, GAMMA, 3, &opts).unwrap();
    let small_cliff = Profile::vertical_cliff(2.5, 25.0, 5.0).unwrap();
    let small = failure_sequence(&small_cliff, PHI, GAMMA, 3, &opts).unwrap();
    for (a, b) in big.iter().zip(&small) {
        assert!((a.cohesion_ratio - b.cohesion_ratio).abs() < 1e-9 * a.cohesion_ratio);
        assert!((a.crest_retreat_ratio - b.crest_retreat_ratio).abs() < 1e-4);
        // c scales with H at fixed γ: c(40 m) = 16 c(2.5 m).
        assert!((a.cohesion - 16.0 * b.cohesion).abs() < 1e-8 * a.cohesion);
    }
}

#[test]
fn moving_the_cliff_changes_nothing() {
    let opts = SearchOptions::default();
    let here = failure_sequence(&paper_cliff(), PHI, GAMMA, 3, &opts).unwrap();
    let moved: Vec<[f64; 2]> = paper_cliff()
        .vertices()
        .iter()
        .map(|p| [p[0] + 1234.5, p[1] - 67.8])
        .collect();
    let there = failure_sequence(&Profile::new(moved).unwrap(), PHI, GAMMA, 3, &opts).unwrap();
    for (a, b) in here.iter().zip(&there) {
        assert!((a.cohesion_ratio - b.cohesion_ratio).abs() < 1e-8 * a.cohesion_ratio);
        assert!((a.crest_retreat_ratio - b.crest_retreat_ratio).abs() < 1e-4);
    }
}

#[test]
fn a_finer_spiral_polyline_changes_the_cohesions_by_less_than_1e_4() {
    let coarse = SearchOptions::default();
    let fine = SearchOptions {
        spiral_segments: 4 * coarse.spiral_segments,
        ..coarse.clone()
    };
    let a = failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &coarse).unwrap();
    let b = failure_sequence(&paper_cliff(), PHI, GAMMA, 4, &fine).unwrap();
    for (x, y) in a.iter().zip(&b) {
        let rel = (x.cohesion - y.cohesion).abs() / y.cohesion;
        eprintln!("failure {}: relative change {rel:.1e}", x.index);
        assert!(rel < 1e-4, "failure {}: {rel}", x.index);
        assert!((x.crest_retreat_ratio - y.crest_retreat_ratio).abs() < 1e-3);
    }
}

#[test]
fn the_searches_of_a_sequence_succeed_with_either_lower_end() {
    // (Their cost is measured by the bench suite, not asserted here.)
    let m = critical_cohesion(&paper_cliff(), PHI, GAMMA, &SearchOptions::default()).unwrap();
    let second =
        critical_cohesion(&m.remaining_profile, PHI, GAMMA, &SearchOptions::default()).unwrap();
    let face = SearchOptions {
        lower_end: LowerEnd::Face,
        ..SearchOptions::default()
    };
    let third = critical_cohesion(&second.remaining_profile, PHI, GAMMA, &face).unwrap();
    assert!(third.cohesion > 0.0 && third.cohesion < second.cohesion);
}

// ---------------------------------------------------------------------------------------
// Admissibility and errors.
// ---------------------------------------------------------------------------------------

#[test]
fn inadmissible_mechanisms_are_results_not_errors() {
    let p = paper_cliff();
    // An arc from the top, 5 m behind the crest, to the ground 30 m in front of the toe:
    // it passes through the air in front of the face.
    let s = LogSpiral::through([-5.0, 40.0], [30.0, 0.0], 0.3, PHI).unwrap();
    let e = evaluate_mechanism(&p, &s, GAMMA).unwrap();
    assert_eq!(e.admissibility, Admissibility::CrossesSurface);
    // The same ends on the first failure's surface with too flat an arc: the new spiral would
    // pass in front of the old one.
    let first = critical_cohesion(&p, PHI, GAMMA, &SearchOptions::default()).unwrap();
    let q = &first.remaining_profile;
    let upper = [first.upper_end[0] - 5.0, 40.0];
    let flat = LogSpiral::through(upper, [0.0, 0.0], 0.05, PHI).unwrap();
    assert_eq!(
        evaluate_mechanism(q, &flat, GAMMA).unwrap().admissibility,
        Admissibility::CrossesSurface
    );
}

#[test]
fn bad_input_names_the_parameter() {
    let p = paper_cliff();
    let opts = SearchOptions::default();
    let name = |e: LimitAnalysisError| match e {
        LimitAnalysisError::InvalidParameter { name, .. } => name,
        other => panic!("{other}"),
    };
    assert_eq!(
        name(critical_cohesion(&p, 90.0, GAMMA, &opts).unwrap_err()),
        "friction_deg"
    );
    assert_eq!(
        name(critical_cohesion(&p, -1.0, GAMMA, &opts).unwrap_err()),
        "friction_deg"
    );
    assert_eq!(
        name(critical_cohesion(&p, PHI, 0.0, &opts).unwrap_err()),
        "unit_weight"
    );
    assert_eq!(
        name(critical_cohesion(&p, PHI, f64::NAN, &opts).unwrap_err()),
        "unit_weight"
    );
    let few = SearchOptions {
        spiral_segments: 2,
        ..opts.clone()
    };
    assert_eq!(
        name(critical_cohesion(&p, PHI, GAMMA, &few).unwrap_err()),
        "options.spiral_segments"
    );
    let wide = SearchOptions {
        max_sweep: 7.0,
        ..opts.clone()
    };
    assert_eq!(
        name(failure_sequence(&p, PHI, GAMMA, 2, &wide).unwrap_err()),
        "options.max_sweep"
    );
    assert_eq!(
        name(Profile::vertical_cliff(-1.0, 10.0, 0.0).unwrap_err()),
        "height"
    );
    assert_eq!(
        name(LogSpiral::through([0.0, 0.0], [1.0, 0.0], 0.0, 30.0).unwrap_err()),
        "sweep"
    );
    assert_eq!(
        name(LogSpiral::new([0.0, 0.0], -1.0, 0.0, 1.0, 30.0).unwrap_err()),
        "r0"
    );
}

#[test]
fn bad_profiles_are_refused_with_their_reason() {
    use LimitAnalysisError as E;
    // The top must come first, level, walked towards the face.
    assert!(matches!(
        Profile::new(vec![[0.0, 10.0], [-5.0, 10.0], [-5.0, 0.0]]),
        Err(E::TopNotLevel { .. })
    ));
    assert!(matches!(
        Profile::new(vec![[0.0, 10.0], [5.0, 11.0], [5.0, 0.0]]),
        Err(E::TopNotLevel { .. })
    ));
    assert!(matches!(
        Profile::new(vec![[0.0, 0.0], [1.0, 0.0]]),
        Err(E::TooFewVertices { got: 2, .. })
    ));
    assert!(matches!(
        Profile::new(vec![[0.0, 10.0], [5.0, 10.0], [5.0, 10.0], [5.0, 0.0]]),
        Err(E::ZeroLengthSegment { index: 1, .. })
    ));
    assert!(matches!(
        Profile::new(vec![[0.0, 10.0], [5.0, 10.0], [f64::NAN, 0.0]]),
        Err(E::NonFiniteVertex { index: 2, .. })
    ));
    // A face that comes back across the top.
    assert!(matches!(
        Profile::new(vec![
            [0.0, 10.0],
            [5.0, 10.0],
            [6.0, 0.0],
            [2.0, 12.0],
            [2.0, 5.0]
        ]),
        Err(E::SelfIntersecting { .. })
    ));
    // No height.
    assert!(matches!(
        Profile::new(vec![[0.0, 10.0], [5.0, 10.0], [8.0, 10.0]]),
        Err(E::NoHeight { .. })
    ));
    // A spiral whose end is off the profile.
    let p = paper_cliff();
    let s = LogSpiral::through([-10.0, 45.0], [0.0, 0.0], 0.5, PHI).unwrap();
    assert!(matches!(
        evaluate_mechanism(&p, &s, GAMMA),
        Err(E::EndNotOnProfile { end: "upper", .. })
    ));
}

#[test]
fn a_short_top_is_reported() {
    // The first failure reaches 0.46 H behind the crest: a top 0.3 H deep cannot hold it.
    let p = Profile::vertical_cliff(40.0, 12.0, 10.0).unwrap();
    assert!(matches!(
        critical_cohesion(&p, PHI, GAMMA, &SearchOptions::default()),
        Err(LimitAnalysisError::TopTooShort { .. })
    ));
}
