//! The search for the critical mechanism: the largest cohesion any admissible mechanism
//! needs, by a grid over the mechanism's parameters and Nelder-Mead polishing.

use talus_pfem::geometry::Point;

use super::mechanism::{evaluate, positive_weight, remove_block};
use super::spiral::friction;
use super::{Admissibility, LimitAnalysisError, LogSpiral, Profile};

/// Where the lower end of the mechanisms may lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LowerEnd {
    /// Through the toe, as Utili & Crosta (2011a) assume: two parameters, the upper end's
    /// distance behind the toe along the profile and the spiral's sweep.
    Toe,
    /// Anywhere on the face, from just below the crest down to the toe: three parameters.
    Face,
}

/// Settings of the critical-cohesion search, with validated defaults.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SearchOptions {
    /// Where the lower end of the mechanisms may lie. Default [`LowerEnd::Toe`].
    pub lower_end: LowerEnd,
    /// Segments of the polyline that replaces the spiral in the profile left after a failure
    /// (and of the removed polygon). The rates of work are exact (closed forms); this only
    /// sets how well the next profile follows the spiral. Default 256, at least 8.
    pub spiral_segments: usize,
    /// Grid points for the upper end (its distance behind the lower end along the profile,
    /// spaced quadratically, finer near the lower end). Default 32, at least 4.
    pub upper_end_samples: usize,
    /// Grid points for the sweep θh − θ0 in (0, `max_sweep`]. Default 24, at least 4.
    pub sweep_samples: usize,
    /// Grid points for the lower end along the face ([`LowerEnd::Face`] only). Default 8,
    /// at least 2.
    pub lower_end_samples: usize,
    /// The largest sweep searched (radians), in (0, 2π). Default π.
    pub max_sweep: f64,
    /// How many of the best grid points, each a separate local maximum of the grid, are
    /// polished by Nelder-Mead. Default 4, at least 1.
    pub starts: usize,
    /// Relative tolerance on the cohesion at which Nelder-Mead stops. Default 10⁻¹², in
    /// (0, 10⁻³].
    pub tolerance: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            lower_end: LowerEnd::Toe,
            spiral_segments: 256,
            upper_end_samples: 32,
            sweep_samples: 24,
            lower_end_samples: 8,
            max_sweep: std::f64::consts::PI,
            starts: 4,
            tolerance: 1e-12,
        }
    }
}

impl SearchOptions {
    /// Checks every field's range; the error names the field.
    pub fn validate(&self) -> Result<(), LimitAnalysisError> {
        let counts = [
            ("options.spiral_segments", self.spiral_segments, 8),
            ("options.upper_end_samples", self.upper_end_samples, 4),
            ("options.sweep_samples", self.sweep_samples, 4),
            ("options.lower_end_samples", self.lower_end_samples, 2),
            ("options.starts", self.starts, 1),
        ];
        for (name, value, min) in counts {
            if value < min {
                return Err(LimitAnalysisError::InvalidParameter {
                    name,
                    value: value as f64,
                    expected: "at least the documented minimum",
                });
            }
        }
        if !(self.max_sweep > 0.0 && self.max_sweep < std::f64::consts::TAU) {
            return Err(LimitAnalysisError::InvalidParameter {
                name: "options.max_sweep",
                value: self.max_sweep,
                expected: "in (0, 2π) radians",
            });
        }
        if !(self.tolerance > 0.0 && self.tolerance <= 1e-3) {
            return Err(LimitAnalysisError::InvalidParameter {
                name: "options.tolerance",
                value: self.tolerance,
                expected: "in (0, 1e-3]",
            });
        }
        Ok(())
    }
}

/// The critical mechanism of a profile: the admissible log-spiral mechanism that needs the
/// largest cohesion to stay stable.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CriticalMechanism {
    /// The critical cohesion c (units of the unit weight times metres: Pa for N/m³): the
    /// cliff fails when its cohesion drops to this value.
    pub cohesion: f64,
    /// c / (γ H), H the profile's height.
    pub cohesion_ratio: f64,
    /// The critical spiral.
    pub spiral: LogSpiral,
    /// Its upper end, on the profile.
    pub upper_end: Point,
    /// Its lower end, on the profile.
    pub lower_end: Point,
    /// The area of the failed block (m² per metre), exact.
    pub removed_area: f64,
    /// The outline of the failed block: the profile from the upper to the lower end, then
    /// the spiral's polyline back.
    pub removed_polygon: Vec<Point>,
    /// The profile left once the block is removed.
    pub remaining_profile: Profile,
    /// The rate of work of the weight per unit ω.
    pub weight_work: f64,
    /// The dissipation per unit cohesion and unit ω.
    pub unit_dissipation: f64,
    /// How many mechanisms the search evaluated.
    pub evaluations: usize,
}

/// The critical cohesion of `profile` for the friction angle `friction_deg` (degrees) and
/// the unit weight `unit_weight`: the maximum over admissible mechanisms of the cohesion at
/// which the dissipation equals the work of the weight (the upper-bound theorem makes every
/// mechanism's value a lower bound on the cohesion needed for stability, so the largest is
/// the best estimate).
///
/// The search: a grid over the mechanism's parameters (see [`SearchOptions`]), then
/// Nelder-Mead from the best separated grid points, restarted until it stops improving.
/// Deterministic.
pub fn critical_cohesion(
    profile: &Profile,
    friction_deg: f64,
    unit_weight: f64,
    options: &SearchOptions,
) -> Result<CriticalMechanism, LimitAnalysisError> {
    let tan_phi = friction(friction_deg)?;
    positive_weight(unit_weight)?;
    options.validate()?;
    let h = profile.height();
    let problem = Problem {
        profile,
        friction_deg,
        tan_phi,
        options,
        s_toe: profile.arc_length_at(profile.toe_index()),
        s_crest: profile.arc_length_at(profile.crest_index()),
        evaluations: std::cell::Cell::new(0),
    };
    let dims = match options.lower_end {
        LowerEnd::Toe => 2,
        LowerEnd::Face => 3,
    };
    let (grid, shape) = problem.grid();
    let values: Vec<f64> = grid.iter().map(|x| problem.objective(x)).collect();
    let starts = local_maxima(&values, &shape, options.starts);
    if starts.is_empty() {
        return Err(LimitAnalysisError::NoAdmissibleMechanism);
    }
    let steps = problem.steps(&shape);
    let mut best: Option<(Vec<f64>, f64)> = None;
    for i in starts {
        let (mut x, mut f) = (grid[i].clone(), values[i]);
        let mut scale = 1.0;
        for _ in 0..8 {
            let step: Vec<f64> = steps.iter().map(|s| s * scale).collect();
            let (x1, f1) = nelder_mead(|y| -problem.objective(y), &x, &step, options.tolerance);
            let improved = -f1 > f * (1.0 + options.tolerance);
            if -f1 > f {
                (x, f) = (x1, -f1);
            }
            if !improved {
                break;
            }
            scale *= 0.3;
        }
        if best.as_ref().is_none_or(|(_, fb)| f > *fb) {
            best = Some((x, f));
        }
    }
    let (x, _) = best.expect("at least one start");
    debug_assert_eq!(x.len(), dims);
    let (s_upper, s_lower, spiral) = problem.mechanism(&x);
    if s_upper < 0.01 * h {
        return Err(LimitAnalysisError::TopTooShort { distance: s_upper });
    }
    let e = evaluate(profile, s_upper, s_lower, &spiral, unit_weight);
    if e.admissibility != Admissibility::Admissible {
        return Err(LimitAnalysisError::NoAdmissibleMechanism);
    }
    let (remaining_profile, removed_polygon) =
        remove_block(profile, s_upper, s_lower, &spiral, options.spiral_segments)?;
    Ok(CriticalMechanism {
        cohesion: e.cohesion,
        cohesion_ratio: e.cohesion / (unit_weight * h),
        spiral,
        upper_end: spiral.upper_end(),
        lower_end: spiral.lower_end(),
        removed_area: e.block_area,
        removed_polygon,
        remaining_profile,
        weight_work: e.weight_work,
        unit_dissipation: e.unit_dissipation,
        evaluations: problem.evaluations.get(),
    })
}

/// The mechanism parameters, normalised: x = [d/H, sweep] (toe) or [f, d/H, sweep] (face),
/// d the arc-length distance of the upper end behind the lower end, f the lower end's
/// position along the face (0 at the crest, 1 at the toe).
struct Problem<'a> {
    profile: &'a Profile,
    friction_deg: f64,
    tan_phi: f64,
    options: &'a SearchOptions,
    s_toe: f64,
    s_crest: f64,
    evaluations: std::cell::Cell<usize>,
}

impl Problem<'_> {
    fn lower(&self, x: &[f64]) -> f64 {
        match self.options.lower_end {
            LowerEnd::Toe => self.s_toe,
            LowerEnd::Face => self.s_crest + x[0] * (self.s_toe - self.s_crest),
        }
    }

    fn mechanism(&self, x: &[f64]) -> (f64, f64, LogSpiral) {
        let n = x.len();
        let (d, sweep) = (x[n - 2] * self.profile.height(), x[n - 1]);
        let s_lower = self.lower(x);
        let s_upper = s_lower - d;
        let spiral = LogSpiral::through_unchecked(
            self.profile.point_at(s_upper),
            self.profile.point_at(s_lower),
            sweep,
            self.friction_deg,
            self.tan_phi,
        );
        (s_upper, s_lower, spiral)
    }

    /// The cohesion of the mechanism x at unit weight 1 and height 1 (c/(γH)), or −∞ where
    /// x is out of range or the mechanism inadmissible.
    fn objective(&self, x: &[f64]) -> f64 {
        let n = x.len();
        let h = self.profile.height();
        if n == 3 && !(x[0] > 0.0 && x[0] <= 1.0) {
            return f64::NEG_INFINITY;
        }
        let s_lower = self.lower(x);
        let (d, sweep) = (x[n - 2], x[n - 1]);
        if !(d > 0.0 && d * h < s_lower && sweep > 1e-4 && sweep <= self.options.max_sweep) {
            return f64::NEG_INFINITY;
        }
        self.evaluations.set(self.evaluations.get() + 1);
        let (s_upper, s_lower, spiral) = self.mechanism(x);
        let e = evaluate(self.profile, s_upper, s_lower, &spiral, 1.0);
        if e.admissibility == Admissibility::Admissible && e.cohesion.is_finite() {
            e.cohesion / h
        } else {
            f64::NEG_INFINITY
        }
    }

    fn d_max(&self, s_lower: f64) -> f64 {
        s_lower / self.profile.height()
    }

    fn d_samples(&self, d_max: f64) -> Vec<f64> {
        let n = self.options.upper_end_samples;
        (1..=n)
            .map(|i| d_max * (i as f64 / (n as f64 + 0.5)).powi(2))
            .collect()
    }

    fn sweep_samples(&self) -> Vec<f64> {
        let n = self.options.sweep_samples;
        (1..=n)
            .map(|i| self.options.max_sweep * i as f64 / (n as f64 + 0.5))
            .collect()
    }

    /// The grid points (row-major over the parameters) and the grid's shape.
    fn grid(&self) -> (Vec<Vec<f64>>, Vec<usize>) {
        let sweeps = self.sweep_samples();
        let mut grid = Vec::new();
        match self.options.lower_end {
            LowerEnd::Toe => {
                let ds = self.d_samples(self.d_max(self.s_toe));
                for &d in &ds {
                    for &w in &sweeps {
                        grid.push(vec![d, w]);
                    }
                }
                (grid, vec![ds.len(), sweeps.len()])
            }
            LowerEnd::Face => {
                let m = self.options.lower_end_samples;
                // d is sampled relative to each lower end's own range.
                let unit = self.d_samples(1.0);
                for i in 1..=m {
                    let f = i as f64 / m as f64;
                    let d_max = self.d_max(self.lower(&[f]));
                    for &u in &unit {
                        for &w in &sweeps {
                            grid.push(vec![f, u * d_max, w]);
                        }
                    }
                }
                (grid, vec![m, unit.len(), sweeps.len()])
            }
        }
    }

    /// Initial Nelder-Mead steps: about one grid spacing per parameter.
    fn steps(&self, shape: &[usize]) -> Vec<f64> {
        let n = shape.len();
        let d_max = self.d_max(self.s_toe);
        let mut s = vec![0.0; n];
        s[n - 1] = self.options.max_sweep / shape[n - 1] as f64;
        s[n - 2] = (2.0 * d_max / shape[n - 2] as f64).min(0.25);
        if n == 3 {
            s[0] = 0.5 / shape[0] as f64;
        }
        s
    }
}

/// Indices of up to `count` best finite grid values, each a local maximum over its grid
/// neighbours (ties kept), best first.
fn local_maxima(values: &[f64], shape: &[usize], count: usize) -> Vec<usize> {
    let strides: Vec<usize> = (0..shape.len())
        .map(|k| shape[k + 1..].iter().product())
        .collect();
    let mut maxima: Vec<usize> = (0..values.len())
        .filter(|&i| values[i].is_finite())
        .filter(|&i| {
            (0..shape.len()).all(|k| {
                let idx = (i / strides[k]) % shape[k];
                let below = idx > 0 && values[i - strides[k]] > values[i];
                let above = idx + 1 < shape[k] && values[i + strides[k]] > values[i];
                !below && !above
            })
        })
        .collect();
    maxima.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
    maxima.truncate(count);
    maxima
}

/// Minimises `f` by Nelder-Mead from `x0` with initial steps `step` (one per coordinate);
/// stops when the simplex's values agree to `tol` (relative) or after 400·n iterations.
fn nelder_mead(f: impl Fn(&[f64]) -> f64, x0: &[f64], step: &[f64], tol: f64) -> (Vec<f64>, f64) {
    let n = x0.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    simplex.push((x0.to_vec(), f(x0)));
    for k in 0..n {
        let mut x = x0.to_vec();
        x[k] += step[k];
        let mut fx = f(&x);
        if !fx.is_finite() {
            x[k] = x0[k] - step[k];
            fx = f(&x);
        }
        simplex.push((x, fx));
    }
    let order = |s: &mut Vec<(Vec<f64>, f64)>| s.sort_by(|a, b| a.1.total_cmp(&b.1));
    for _ in 0..400 * n {
        order(&mut simplex);
        let (fb, fw) = (simplex[0].1, simplex[n].1);
        if fw.is_finite() && (fw - fb).abs() <= tol * fb.abs().max(1e-300) {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|p| p.0[k]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|k| centroid[k] + t * (simplex[n].0[k] - centroid[k]))
                .collect()
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let (xc, fc) = if fr < simplex[n].1 {
                let xc = along(-0.5);
                let fc = f(&xc);
                (xc, fc)
            } else {
                let xc = along(0.5);
                let fc = f(&xc);
                (xc, fc)
            };
            if fc < simplex[n].1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                let best = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    for k in 0..n {
                        p.0[k] = best[k] + 0.5 * (p.0[k] - best[k]);
                    }
                    p.1 = f(&p.0);
                }
            }
        }
    }
    order(&mut simplex);
    simplex.swap_remove(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_the_minimum_of_rosenbrock() {
        let f = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let (x, fx) = nelder_mead(f, &[-1.2, 1.0], &[0.1, 0.1], 1e-15);
        assert!(fx < 1e-10, "{fx}");
        assert!((x[0] - 1.0).abs() < 1e-4 && (x[1] - 1.0).abs() < 1e-4);
    }

    #[test]
    fn nelder_mead_stays_inside_an_infinite_wall() {
        // Minimum on the wall x ≥ 0 of f = (x + 1)² + y²: approached from inside.
        let f = |x: &[f64]| {
            if x[0] < 0.0 {
                f64::INFINITY
            } else {
                (x[0] + 1.0).powi(2) + x[1] * x[1]
            }
        };
        let (x, _) = nelder_mead(f, &[1.0, 0.5], &[0.2, 0.2], 1e-14);
        assert!(x[0] >= 0.0 && x[0] < 1e-5 && x[1].abs() < 1e-5, "{x:?}");
    }

    #[test]
    fn local_maxima_of_a_grid() {
        // Two bumps on a 3 × 4 grid; −∞ cells are ignored.
        let v = [
            1.0,
            5.0,
            1.0,
            0.0,
            0.0,
            1.0,
            0.0,
            3.0,
            f64::NEG_INFINITY,
            0.0,
            0.0,
            2.0,
        ];
        assert_eq!(local_maxima(&v, &[3, 4], 5), vec![1, 7]);
        assert_eq!(local_maxima(&v, &[3, 4], 1), vec![1]);
    }

    #[test]
    fn default_options_are_valid_and_checked() {
        SearchOptions::default().validate().unwrap();
        let bad = SearchOptions {
            tolerance: 0.0,
            ..SearchOptions::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(LimitAnalysisError::InvalidParameter {
                name: "options.tolerance",
                ..
            })
        ));
        let json = serde_json::to_string(&SearchOptions::default()).unwrap();
        let back: SearchOptions = serde_json::from_str(&json).unwrap();
        assert_eq!(back, SearchOptions::default());
    }
}
