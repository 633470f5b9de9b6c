//! The cones of the structured backend and their Nesterov-Todd scalings.
//!
//! The operations are Clarabel's for its symmetric cones (the nonnegative orthant and the
//! second-order cone), written per cone so that each can run inside the block that owns it.
//! Notation: a point `v = (v₀, v̄)`, `J = diag(1, −I)`, `det(v) = vᵀJv = v₀² − ‖v̄‖²`, the
//! Jordan product `x ∘ y = (xᵀy, x₀ȳ + y₀x̄)` and the identity `e = (1, 0)`. The scaling `W` is
//! symmetric with `W z = W⁻¹ s = λ`; `Hs = W²` enters the Newton system (docs/solver.md).

/// One cone of the program other than the zero cone: its rows are `start..start + dim`.
#[derive(Debug, Clone)]
pub(crate) struct Cone {
    /// First row of the cone in the program.
    pub start: usize,
    /// Number of rows: 1 for a nonnegative row, `d ≥ 2` for a second-order cone.
    pub dim: usize,
    /// Whether this is a second-order cone (else one nonnegative row).
    pub soc: bool,
}

/// The scaling of one cone at the current iterate.
#[derive(Debug, Clone)]
pub(crate) struct Scaling {
    /// The nonnegative row's `√(s/z)`, or the second-order cone's normalised `w̄`.
    pub w: Vec<f64>,
    /// The scaled point `λ = W z = W⁻¹ s`.
    pub lambda: Vec<f64>,
    /// The second-order cone's `η = (det s / det z)^¼`; 1 for a nonnegative row.
    pub eta: f64,
}

impl Scaling {
    /// The scaling of a cone of `dim` rows, set to the identity.
    pub fn identity(dim: usize) -> Self {
        let mut w = vec![0.0; dim];
        w[0] = 1.0;
        Scaling {
            w,
            lambda: vec![0.0; dim],
            eta: 1.0,
        }
    }
}

/// `det(v) = v₀² − ‖v̄‖²`, written as `(v₀ − ‖v̄‖)(v₀ + ‖v̄‖)` for accuracy.
fn soc_residual(v: &[f64]) -> f64 {
    let n = norm(&v[1..]);
    (v[0] - n) * (v[0] + n)
}

fn sqrt_soc_residual(v: &[f64]) -> f64 {
    let r = soc_residual(v);
    if r > 0.0 { r.sqrt() } else { 0.0 }
}

/// The Euclidean norm, scaled against overflow for long or extreme vectors.
pub(crate) fn norm(v: &[f64]) -> f64 {
    norm_of(|| v.iter().copied())
}

/// [`norm`] of the entries that `v()` yields (called twice: for the scale, then the sum).
pub(crate) fn norm_of<I: Iterator<Item = f64>>(v: impl Fn() -> I) -> f64 {
    let scale = v().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    let sum: f64 = v().map(|x| (x / scale) * (x / scale)).sum();
    scale * sum.sqrt()
}

/// The dot product.
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

impl Cone {
    /// The cone's degree in the barrier (1 for either kind).
    pub fn degree(&self) -> usize {
        1
    }

    /// `(α, β)`: how far `z` lies inside the cone (negative if outside), and its positive
    /// part, for the initial shift into the interior.
    pub fn margins(&self, z: &[f64]) -> (f64, f64) {
        let a = if self.soc { z[0] - norm(&z[1..]) } else { z[0] };
        (a, a.max(0.0))
    }

    /// `z += α e`.
    pub fn unit_shift(&self, z: &mut [f64], alpha: f64) {
        z[0] += alpha;
    }

    /// Updates the Nesterov-Todd scaling at the interior point `(s, z)`. `false` if either
    /// lies on the boundary (a numerical failure).
    pub fn update_scaling(&self, s: &[f64], z: &[f64], sc: &mut Scaling) -> bool {
        if !self.soc {
            sc.lambda[0] = (s[0] * z[0]).sqrt();
            sc.w[0] = (s[0] / z[0]).sqrt();
            return sc.w[0].is_finite() && sc.w[0] > 0.0;
        }
        let zscale = sqrt_soc_residual(z);
        let sscale = sqrt_soc_residual(s);
        if zscale == 0.0 || sscale == 0.0 {
            return false;
        }
        sc.eta = (sscale / zscale).sqrt();
        let w = &mut sc.w;
        for i in 0..self.dim {
            w[i] = s[i] / sscale;
        }
        w[0] += z[0] / zscale;
        for i in 1..self.dim {
            w[i] -= z[i] / zscale;
        }
        let wscale = sqrt_soc_residual(w);
        if wscale == 0.0 {
            return false;
        }
        for x in w.iter_mut() {
            *x /= wscale;
        }
        let w1sq: f64 = w[1..].iter().map(|x| x * x).sum();
        w[0] = (1.0 + w1sq).sqrt();
        let gamma = 0.5 * wscale;
        let lam = &mut sc.lambda;
        lam[0] = gamma;
        let a = (gamma + z[0] / zscale) / sscale;
        let b = (gamma + s[0] / sscale) / zscale;
        let d = 1.0 / (s[0] / sscale + z[0] / zscale + 2.0 * gamma);
        for i in 1..self.dim {
            lam[i] = (a * s[i] + b * z[i]) * d;
        }
        let f = (sscale * zscale).sqrt();
        for x in lam.iter_mut() {
            *x *= f;
        }
        true
    }

    /// `Hs = W²` of the cone, dense row-major `dim × dim`, plus `reg` on its diagonal.
    pub fn hs_dense(&self, sc: &Scaling, reg: f64, out: &mut [f64]) {
        let d = self.dim;
        if !self.soc {
            out[0] = sc.w[0] * sc.w[0] + reg;
            return;
        }
        // W² = η² (2 w̄ w̄ᵀ − J).
        let e2 = sc.eta * sc.eta;
        for i in 0..d {
            for j in 0..d {
                let mut v = 2.0 * sc.w[i] * sc.w[j];
                if i == j {
                    v += if i == 0 { -1.0 } else { 1.0 };
                }
                out[i * d + j] = e2 * v;
            }
            out[i * d + i] += reg;
        }
    }

    /// `y = Hs x = W² x`.
    pub fn mul_hs(&self, sc: &Scaling, x: &[f64], y: &mut [f64]) {
        if !self.soc {
            y[0] = sc.w[0] * sc.w[0] * x[0];
            return;
        }
        let c = 2.0 * dot(&sc.w, x);
        let e2 = sc.eta * sc.eta;
        y[0] = e2 * (-x[0] + c * sc.w[0]);
        for i in 1..self.dim {
            y[i] = e2 * (x[i] + c * sc.w[i]);
        }
    }

    /// `y = W x`.
    fn mul_w(&self, sc: &Scaling, x: &[f64], y: &mut [f64]) {
        if !self.soc {
            y[0] = sc.w[0] * x[0];
            return;
        }
        let w = &sc.w;
        let zeta = dot(&w[1..], &x[1..]);
        let c = x[0] + zeta / (1.0 + w[0]);
        y[0] = sc.eta * (w[0] * x[0] + zeta);
        for i in 1..self.dim {
            y[i] = sc.eta * (c * w[i] + x[i]);
        }
    }

    /// `y = W⁻¹ x`.
    fn mul_winv(&self, sc: &Scaling, x: &[f64], y: &mut [f64]) {
        if !self.soc {
            y[0] = x[0] / sc.w[0];
            return;
        }
        let w = &sc.w;
        let zeta = dot(&w[1..], &x[1..]);
        let c = -x[0] + zeta / (1.0 + w[0]);
        y[0] = (w[0] * x[0] - zeta) / sc.eta;
        for i in 1..self.dim {
            y[i] = (c * w[i] + x[i]) / sc.eta;
        }
    }

    /// `out = λ ∘ λ`, the affine step's complementarity term.
    pub fn affine_ds(&self, sc: &Scaling, out: &mut [f64]) {
        circ(&sc.lambda, &sc.lambda, out, self.soc);
    }

    /// `out = (W⁻¹Δs) ∘ (WΔz) − σμ e`, Mehrotra's second-order correction.
    pub fn combined_ds_shift(
        &self,
        sc: &Scaling,
        dz: &[f64],
        ds: &[f64],
        sigma_mu: f64,
        out: &mut [f64],
    ) {
        let d = self.dim;
        let mut wdz = [0.0; MAX_DIM];
        let mut wids = [0.0; MAX_DIM];
        self.mul_w(sc, dz, &mut wdz[..d]);
        self.mul_winv(sc, ds, &mut wids[..d]);
        circ(&wids[..d], &wdz[..d], out, self.soc);
        out[0] -= sigma_mu;
    }

    /// `out = W (λ \ ds)`, the constant part of Δs in the combined step (`\` the inverse of
    /// the Jordan product with λ).
    pub fn ds_from_dz_offset(&self, sc: &Scaling, ds: &[f64], out: &mut [f64]) {
        let d = self.dim;
        let mut work = [0.0; MAX_DIM];
        inv_circ(&sc.lambda, ds, &mut work[..d], self.soc);
        self.mul_w(sc, &work[..d], out);
    }

    /// The largest `α ≤ αmax` with `z + αΔz` and `s + αΔs` in the cone: `(α_z, α_s)`.
    pub fn step_length(
        &self,
        dz: &[f64],
        ds: &[f64],
        z: &[f64],
        s: &[f64],
        alpha_max: f64,
    ) -> (f64, f64) {
        if !self.soc {
            let mut az = alpha_max;
            let mut as_ = alpha_max;
            if dz[0] < 0.0 {
                az = az.min(-z[0] / dz[0]);
            }
            if ds[0] < 0.0 {
                as_ = as_.min(-s[0] / ds[0]);
            }
            return (az, as_);
        }
        (
            soc_step_length(z, dz, alpha_max),
            soc_step_length(s, ds, alpha_max),
        )
    }
}

/// The largest cone dimension the backend handles.
pub(crate) const MAX_DIM: usize = 16;

fn circ(x: &[f64], y: &[f64], out: &mut [f64], soc: bool) {
    if !soc {
        out[0] = x[0] * y[0];
        return;
    }
    out[0] = dot(x, y);
    for i in 1..x.len() {
        out[i] = x[0] * y[i] + y[0] * x[i];
    }
}

/// `out = y \ z`: the `x` with `y ∘ x = z`.
fn inv_circ(y: &[f64], z: &[f64], out: &mut [f64], soc: bool) {
    if !soc {
        out[0] = z[0] / y[0];
        return;
    }
    let p = soc_residual(y);
    let pinv = 1.0 / p;
    let v = dot(&y[1..], &z[1..]);
    out[0] = (y[0] * z[0] - v) * pinv;
    let c1 = pinv * (v / y[0] - z[0]);
    let c2 = 1.0 / y[0];
    for i in 1..y.len() {
        out[i] = c1 * y[i] + c2 * z[i];
    }
}

/// The largest `α ≤ αmax` with `x + αy` in the second-order cone (`x` inside it): the
/// smallest positive root of `det(x + αy) = 0`.
fn soc_step_length(x: &[f64], y: &[f64], alpha_max: f64) -> f64 {
    let mut amax = alpha_max;
    if x[0] >= 0.0 && y[0] < 0.0 {
        amax = amax.min(-x[0] / y[0]);
    }
    let a = soc_residual(y);
    let b = 2.0 * (x[0] * y[0] - dot(&x[1..], &y[1..]));
    let c = soc_residual(x).max(0.0);
    let d = b * b - 4.0 * a * c;
    if a == 0.0 {
        // det(x + αy) = c + bα is linear in α (Clarabel takes αmax here).
        return if b < 0.0 { amax.min(-c / b) } else { amax };
    }
    if (a > 0.0 && b > 0.0) || d < 0.0 {
        return amax;
    }
    if c == 0.0 {
        return if a >= 0.0 { amax } else { 0.0 };
    }
    let t = if b >= 0.0 {
        -b - d.sqrt()
    } else {
        -b + d.sqrt()
    };
    let r1 = 2.0 * c / t;
    let r2 = t / (2.0 * a);
    let r1 = if r1 < 0.0 { f64::INFINITY } else { r1 };
    let r2 = if r2 < 0.0 { f64::INFINITY } else { r2 };
    amax.min(r1.min(r2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn soc3() -> Cone {
        Cone {
            start: 0,
            dim: 3,
            soc: true,
        }
    }

    #[test]
    fn the_nt_scaling_maps_z_and_s_to_one_point() {
        let cone = soc3();
        let s = [2.0, 0.5, -0.7];
        let z = [1.5, -0.3, 0.9];
        let mut sc = Scaling::identity(3);
        assert!(cone.update_scaling(&s, &z, &mut sc));
        let mut wz = [0.0; 3];
        let mut wis = [0.0; 3];
        cone.mul_w(&sc, &z, &mut wz);
        cone.mul_winv(&sc, &s, &mut wis);
        for i in 0..3 {
            assert!(
                (wz[i] - sc.lambda[i]).abs() < 1e-12,
                "{wz:?} {:?}",
                sc.lambda
            );
            assert!((wis[i] - sc.lambda[i]).abs() < 1e-12);
        }
        // Hs z = W² z = s.
        let mut hz = [0.0; 3];
        cone.mul_hs(&sc, &z, &mut hz);
        for i in 0..3 {
            assert!((hz[i] - s[i]).abs() < 1e-12);
        }
        let mut dense = [0.0; 9];
        cone.hs_dense(&sc, 0.0, &mut dense);
        for i in 0..3 {
            let v: f64 = (0..3).map(|j| dense[3 * i + j] * z[j]).sum();
            assert!((v - s[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn the_inverse_jordan_product_undoes_the_product() {
        let y = [2.0, 0.3, -0.4];
        let x = [0.7, -1.1, 0.2];
        let mut p = [0.0; 3];
        circ(&y, &x, &mut p, true);
        let mut back = [0.0; 3];
        inv_circ(&y, &p, &mut back, true);
        for i in 0..3 {
            assert!((back[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn the_step_length_stops_on_the_boundary() {
        let x = [1.0, 0.0, 0.0];
        let y = [-1.0, 1.0, 0.0];
        // det(x + αy) = (1 − α)² − α² = 1 − 2α: zero at α = ½.
        let a = soc_step_length(&x, &y, 1.0);
        assert!((a - 0.5).abs() < 1e-14, "{a}");
        assert_eq!(soc_step_length(&x, &[1.0, 0.0, 0.0], 1.0), 1.0);
    }
}
