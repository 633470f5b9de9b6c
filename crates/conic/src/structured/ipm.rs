//! The interior-point method: Clarabel's homogeneous embedding, Mehrotra predictor-corrector
//! and stopping rules, on the reduced Newton system of [`super::kkt`].
//!
//! The iterates are `(x, s, z, τ, κ)` of the homogeneous self-dual embedding of
//! `min ½xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K`:
//!
//! ```text
//! P x + Aᵀ z + q τ = 0,   A x + s − b τ = 0,   κ = −xᵀPx/τ − qᵀx − bᵀz,   s ∘ z = 0, τκ = 0
//! ```
//!
//! A solution is `(x, s, z)/τ` as `κ/τ → 0`; a certificate of infeasibility as `τ/κ → 0`
//! (`bᵀz < 0` with `Aᵀz ≈ 0`: primal infeasible; `qᵀx < 0` with `Px, Ax + s ≈ 0`: dual
//! infeasible). The residuals, the stopping tests, the initial point, the step lengths and
//! the centring `σ = (1 − α_aff)³` are Clarabel's (0.11), so that both backends stop on the
//! same criteria; the data are equilibrated the same way (Ruiz, 10 passes, scalings in
//! [10⁻⁴, 10⁴], one scaling per second-order cone).

use std::time::Instant;

use super::blocks::Analysis;
use super::cones::{MAX_DIM, Scaling, dot, norm_of};
use super::kkt::{Column, Kkt, Mats, Refinement};
use crate::{Problem, Settings, SolveStatus, Start};

// Clarabel's defaults for what talus's settings do not expose.
const MAX_STEP_FRACTION: f64 = 0.99;
const TOL_KTRATIO: f64 = 1e-6;
const REDUCED_TOL_GAP_ABS: f64 = 5e-5;
const REDUCED_TOL_GAP_REL: f64 = 5e-5;
const REDUCED_TOL_FEAS: f64 = 1e-4;
const REDUCED_TOL_INFEAS_ABS: f64 = 5e-12;
const REDUCED_TOL_INFEAS_REL: f64 = 5e-5;
const REDUCED_TOL_KTRATIO: f64 = 1e-4;
const EQUILIBRATE_MAX_ITER: usize = 10;
const EQUILIBRATE_MIN: f64 = 1e-4;
const EQUILIBRATE_MAX: f64 = 1e4;
const MIN_TERMINATE_STEP_LENGTH: f64 = 1e-4;

/// The result of the method, unscaled.
#[derive(Debug, Clone)]
pub(crate) struct IpmResult {
    pub status: SolveStatus,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub s: Vec<f64>,
    pub objective: f64,
    pub dual_objective: f64,
    pub iterations: u32,
    pub primal_residual: f64,
    pub dual_residual: f64,
    /// Seconds in the factorisations.
    pub factor_time: f64,
    /// Seconds in the solves with the factors.
    pub kkt_solve_time: f64,
    /// Number of factorisations.
    pub factorizations: u32,
    /// Refinement steps over all solves with the factors.
    pub refinements: u32,
    /// Whether the method started from the caller's start (a start that is not interior
    /// after its move towards the cones' centre is not taken).
    pub started_warm: bool,
}

/// The equilibrated data.
struct Data<'a> {
    p_colptr: &'a [usize],
    p_rowval: &'a [usize],
    a_colptr: &'a [usize],
    a_rowval: &'a [usize],
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    d: Vec<f64>,
    dinv: Vec<f64>,
    e: Vec<f64>,
    einv: Vec<f64>,
    c: f64,
    normq: f64,
    normb: f64,
    p_nnz: usize,
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `norm` of the entrywise product `x ∘ w`, without a buffer.
fn norm_scaled(x: &[f64], w: &[f64]) -> f64 {
    norm_of(|| x.iter().zip(w).map(|(a, b)| a * b))
}

impl<'a> Data<'a> {
    fn new(problem: &'a Problem, an: &Analysis, equilibrate: bool) -> Self {
        let (n, m) = (an.n, an.m);
        let mut data = Data {
            p_colptr: &problem.p.colptr,
            p_rowval: &problem.p.rowval,
            a_colptr: &problem.a.colptr,
            a_rowval: &problem.a.rowval,
            p: problem.p.nzval.clone(),
            q: problem.c.clone(),
            a: problem.a.nzval.clone(),
            b: problem.b.clone(),
            d: vec![1.0; n],
            dinv: vec![1.0; n],
            e: vec![1.0; m],
            einv: vec![1.0; m],
            c: 1.0,
            normq: norm_inf(&problem.c),
            normb: norm_inf(&problem.b),
            p_nnz: problem.p.nzval.len(),
        };
        if equilibrate {
            data.equilibrate(an);
        }
        data
    }

    /// Ruiz equilibration as Clarabel's: `P ← c D P D`, `A ← E A D`, `q ← c D q`,
    /// `b ← E b`.
    fn equilibrate(&mut self, an: &Analysis) {
        let (n, m) = (an.n, an.m);
        let mut dw = vec![0.0f64; n];
        let mut ew = vec![0.0f64; m];
        for _ in 0..EQUILIBRATE_MAX_ITER {
            dw.fill(0.0);
            ew.fill(0.0);
            for j in 0..n {
                for k in self.p_colptr[j]..self.p_colptr[j + 1] {
                    let v = self.p[k].abs();
                    let i = self.p_rowval[k];
                    dw[j] = dw[j].max(v);
                    dw[i] = dw[i].max(v);
                }
                for k in self.a_colptr[j]..self.a_colptr[j + 1] {
                    let v = self.a[k].abs();
                    dw[j] = dw[j].max(v);
                    let r = self.a_rowval[k];
                    ew[r] = ew[r].max(v);
                }
            }
            for (w, &d) in dw.iter_mut().zip(&self.d) {
                let v: f64 = if *w == 0.0 { 1.0 } else { *w };
                *w = (1.0 / v.sqrt()).clamp(EQUILIBRATE_MIN / d, EQUILIBRATE_MAX / d);
            }
            for (w, &e) in ew.iter_mut().zip(&self.e) {
                let v: f64 = if *w == 0.0 { 1.0 } else { *w };
                *w = (1.0 / v.sqrt()).clamp(EQUILIBRATE_MIN / e, EQUILIBRATE_MAX / e);
            }
            self.scale(Some(&dw), &ew);
            for (d, w) in self.d.iter_mut().zip(&dw) {
                *d *= w;
            }
            for (e, w) in self.e.iter_mut().zip(&ew) {
                *e *= w;
            }
            // The cost scaling, from the column norms of P's upper triangle.
            let mut mean = 0.0;
            for j in 0..n {
                let mut cn = 0.0f64;
                for k in self.p_colptr[j]..self.p_colptr[j + 1] {
                    cn = cn.max(self.p[k].abs());
                }
                mean += cn;
            }
            let mean = if n > 0 { mean / n as f64 } else { 0.0 };
            let qinf = norm_inf(&self.q);
            if mean != 0.0 && qinf != 0.0 {
                let ctmp = (1.0 / qinf.max(mean))
                    .clamp(EQUILIBRATE_MIN / self.c, EQUILIBRATE_MAX / self.c);
                for v in &mut self.p {
                    *v *= ctmp;
                }
                for v in &mut self.q {
                    *v *= ctmp;
                }
                self.c *= ctmp;
            }
        }
        // One scaling per second-order cone: the mean of its rows'.
        let mut delta = vec![1.0; m];
        let mut any = false;
        for c in &an.cones {
            if c.cone.soc {
                let rows = c.cone.start..c.cone.start + c.cone.dim;
                let mean = self.e[rows.clone()].iter().sum::<f64>() / c.cone.dim as f64;
                for r in rows {
                    delta[r] = mean / self.e[r];
                }
                any = true;
            }
        }
        if any {
            self.scale(None, &delta);
            for (e, w) in self.e.iter_mut().zip(&delta) {
                *e *= w;
            }
        }
        for (i, d) in self.dinv.iter_mut().zip(&self.d) {
            *i = 1.0 / d;
        }
        for (i, e) in self.einv.iter_mut().zip(&self.e) {
            *i = 1.0 / e;
        }
    }

    fn scale(&mut self, d: Option<&[f64]>, e: &[f64]) {
        let n = self.q.len();
        if let Some(d) = d {
            for j in 0..n {
                for k in self.p_colptr[j]..self.p_colptr[j + 1] {
                    self.p[k] *= d[self.p_rowval[k]] * d[j];
                }
                for k in self.a_colptr[j]..self.a_colptr[j + 1] {
                    self.a[k] *= e[self.a_rowval[k]] * d[j];
                }
            }
            for (q, d) in self.q.iter_mut().zip(d) {
                *q *= d;
            }
        } else {
            for j in 0..n {
                for k in self.a_colptr[j]..self.a_colptr[j + 1] {
                    self.a[k] *= e[self.a_rowval[k]];
                }
            }
        }
        for (b, e) in self.b.iter_mut().zip(e) {
            *b *= e;
        }
    }

    fn mats(&self) -> Mats<'_> {
        Mats {
            p_colptr: self.p_colptr,
            p_rowval: self.p_rowval,
            p: &self.p,
            a_colptr: self.a_colptr,
            a_rowval: self.a_rowval,
            a: &self.a,
        }
    }

    /// `y = P x` (P symmetric, stored as its upper triangle).
    fn p_mul(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for j in 0..x.len() {
            for k in self.p_colptr[j]..self.p_colptr[j + 1] {
                let i = self.p_rowval[k];
                let v = self.p[k];
                y[i] += v * x[j];
                if i != j {
                    y[j] += v * x[i];
                }
            }
        }
    }

    fn quad_form(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut acc = 0.0;
        for j in 0..x.len() {
            for k in self.p_colptr[j]..self.p_colptr[j + 1] {
                let i = self.p_rowval[k];
                let v = self.p[k];
                acc += v * x[i] * y[j];
                if i != j {
                    acc += v * x[j] * y[i];
                }
            }
        }
        acc
    }

    /// `y = α A x + β y`.
    fn a_mul(&self, x: &[f64], y: &mut [f64], alpha: f64, beta: f64) {
        for v in y.iter_mut() {
            *v *= beta;
        }
        for j in 0..x.len() {
            let xj = alpha * x[j];
            for k in self.a_colptr[j]..self.a_colptr[j + 1] {
                y[self.a_rowval[k]] += self.a[k] * xj;
            }
        }
    }

    /// `y = α Aᵀ z`.
    fn at_mul(&self, z: &[f64], y: &mut [f64], alpha: f64) {
        for j in 0..y.len() {
            let mut acc = 0.0;
            for k in self.a_colptr[j]..self.a_colptr[j + 1] {
                acc += self.a[k] * z[self.a_rowval[k]];
            }
            y[j] = alpha * acc;
        }
    }
}

#[derive(Debug, Clone)]
struct Vars {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    tau: f64,
    kappa: f64,
}

impl Vars {
    fn new(n: usize, m: usize) -> Self {
        Vars {
            x: vec![0.0; n],
            s: vec![0.0; m],
            z: vec![0.0; m],
            tau: 1.0,
            kappa: 1.0,
        }
    }

    fn add_step(&mut self, step: &Vars, alpha: f64) {
        for (v, d) in self.x.iter_mut().zip(&step.x) {
            *v += alpha * d;
        }
        for (v, d) in self.s.iter_mut().zip(&step.s) {
            *v += alpha * d;
        }
        for (v, d) in self.z.iter_mut().zip(&step.z) {
            *v += alpha * d;
        }
        self.tau += alpha * step.tau;
        self.kappa += alpha * step.kappa;
    }
}

struct Residuals {
    rx: Vec<f64>,
    rz: Vec<f64>,
    rtau: f64,
    rx_inf: Vec<f64>,
    rz_inf: Vec<f64>,
    px: Vec<f64>,
    dot_qx: f64,
    dot_bz: f64,
    dot_sz: f64,
    dot_xpx: f64,
}

impl Residuals {
    fn new(n: usize, m: usize) -> Self {
        Residuals {
            rx: vec![0.0; n],
            rz: vec![0.0; m],
            rtau: 1.0,
            rx_inf: vec![0.0; n],
            rz_inf: vec![0.0; m],
            px: vec![0.0; n],
            dot_qx: 0.0,
            dot_bz: 0.0,
            dot_sz: 0.0,
            dot_xpx: 0.0,
        }
    }

    fn update(&mut self, v: &Vars, data: &Data<'_>) {
        self.dot_qx = dot(&data.q, &v.x);
        self.dot_bz = dot(&data.b, &v.z);
        self.dot_sz = dot(&v.s, &v.z);
        data.p_mul(&v.x, &mut self.px);
        self.dot_xpx = dot(&v.x, &self.px);
        data.at_mul(&v.z, &mut self.rx_inf, -1.0);
        self.rz_inf.copy_from_slice(&v.s);
        data.a_mul(&v.x, &mut self.rz_inf, 1.0, 1.0);
        for j in 0..self.rx.len() {
            self.rx[j] = -self.px[j] - v.tau * data.q[j] + self.rx_inf[j];
        }
        for i in 0..self.rz.len() {
            self.rz[i] = self.rz_inf[i] - v.tau * data.b[i];
        }
        self.rtau = self.dot_qx + self.dot_bz + v.kappa + self.dot_xpx / v.tau;
    }
}

#[derive(Debug, Default, Clone, Copy)]
struct Info {
    cost_primal: f64,
    cost_dual: f64,
    res_primal: f64,
    res_dual: f64,
    res_primal_inf: f64,
    res_dual_inf: f64,
    gap_abs: f64,
    gap_rel: f64,
    ktratio: f64,
}

impl Info {
    fn update(data: &Data<'_>, v: &Vars, r: &Residuals) -> Info {
        let tinv = 1.0 / v.tau;
        let cinv = 1.0 / data.c;
        let xpx = r.dot_xpx * tinv * tinv / 2.0;
        let cost_primal = (r.dot_qx * tinv + xpx) * cinv;
        let cost_dual = (-r.dot_bz * tinv - xpx) * cinv;
        let mut normx = norm_scaled(&v.x, &data.d);
        let mut normz = norm_scaled(&v.z, &data.e) * cinv;
        let mut norms = norm_scaled(&v.s, &data.einv);
        let res_primal_inf = norm_scaled(&r.rx_inf, &data.dinv) * cinv / normz.max(1.0);
        let res_dual_inf = (norm_scaled(&r.px, &data.dinv) / normx.max(1.0))
            .max(norm_scaled(&r.rz_inf, &data.einv) / (normx + norms).max(1.0));
        normx *= tinv;
        normz *= tinv;
        norms *= tinv;
        let res_primal =
            norm_scaled(&r.rz, &data.einv) * tinv / (data.normb + normx + norms).max(1.0);
        let res_dual =
            norm_scaled(&r.rx, &data.dinv) * tinv * cinv / (data.normq + normx + normz).max(1.0);
        let gap_abs = (cost_primal - cost_dual).abs();
        let gap_rel = gap_abs / cost_primal.abs().min(cost_dual.abs()).max(1.0);
        Info {
            cost_primal,
            cost_dual,
            res_primal,
            res_dual,
            res_primal_inf,
            res_dual_inf,
            gap_abs,
            gap_rel,
            ktratio: v.kappa * tinv,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn convergence(
        &self,
        r: &Residuals,
        gap_abs: f64,
        gap_rel: f64,
        feas: f64,
        infeas_abs: f64,
        infeas_rel: f64,
        ktratio: f64,
        almost: bool,
    ) -> Option<SolveStatus> {
        let solved = (self.gap_abs < gap_abs || self.gap_rel < gap_rel)
            && self.res_primal < feas
            && self.res_dual < feas;
        if self.ktratio <= 1.0 && solved {
            return Some(if almost {
                SolveStatus::AlmostSolved
            } else {
                SolveStatus::Solved
            });
        }
        if self.ktratio > 1000.0 / ktratio {
            if r.dot_bz < -infeas_abs && self.res_primal_inf < -infeas_rel * r.dot_bz {
                return Some(if almost {
                    SolveStatus::AlmostPrimalInfeasible
                } else {
                    SolveStatus::PrimalInfeasible
                });
            }
            if r.dot_qx < -infeas_abs && self.res_dual_inf < -infeas_rel * r.dot_qx {
                return Some(if almost {
                    SolveStatus::AlmostDualInfeasible
                } else {
                    SolveStatus::DualInfeasible
                });
            }
        }
        None
    }
}

/// The cone-wise state: scalings of the non-zero cones.
struct ConeState<'a> {
    an: &'a Analysis,
    sc: Vec<Scaling>,
    degree: usize,
}

impl<'a> ConeState<'a> {
    fn new(an: &'a Analysis) -> Self {
        ConeState {
            an,
            sc: an
                .cones
                .iter()
                .map(|c| Scaling::identity(c.cone.dim))
                .collect(),
            degree: an.cones.iter().map(|c| c.cone.degree()).sum(),
        }
    }

    fn set_identity(&mut self) {
        for (c, s) in self.an.cones.iter().zip(&mut self.sc) {
            s.w.fill(0.0);
            s.w[0] = 1.0;
            s.eta = 1.0;
            let _ = c;
        }
    }

    /// Shifts `v` into the interior of the cones as Clarabel does; zero-cone entries of a
    /// primal `v` are set to 0.
    fn shift_to_interior(&self, v: &mut [f64], primal: bool) {
        let mut min_margin = f64::MAX;
        let mut pos_margin = 0.0;
        for c in &self.an.cones {
            let (a, b) = c.cone.margins(&v[c.cone.start..c.cone.start + c.cone.dim]);
            min_margin = min_margin.min(a);
            pos_margin += b;
        }
        let target = 1.0f64.max(pos_margin * 0.1 / self.degree as f64);
        let shift = |v: &mut [f64], alpha: f64| {
            for c in &self.an.cones {
                c.cone
                    .unit_shift(&mut v[c.cone.start..c.cone.start + c.cone.dim], alpha);
            }
        };
        if min_margin <= 0.0 {
            shift(v, -min_margin);
            shift(v, target);
        } else if min_margin < target {
            shift(v, target - min_margin);
        }
        if primal {
            for &r in &self.an.eq_rows {
                v[r] = 0.0;
            }
        }
    }

    fn update_scaling(&mut self, s: &[f64], z: &[f64]) -> bool {
        let mut ok = true;
        for (c, sc) in self.an.cones.iter().zip(&mut self.sc) {
            let r = c.cone.start..c.cone.start + c.cone.dim;
            ok &= c.cone.update_scaling(&s[r.clone()], &z[r], sc);
        }
        ok
    }
}

/// The time spent in the reduced system.
#[derive(Debug, Default, Clone, Copy)]
struct Times {
    factor: f64,
    kkt_solve: f64,
    factorizations: u32,
}

/// The buffers of one solve besides the iterate.
struct Work {
    /// The constant solve K⁻¹ (−q, b) of the current factorisation.
    x2: Vec<f64>,
    z2: Vec<f64>,
    /// −q, the constant solve's right-hand side.
    neg_q: Vec<f64>,
    workx: Vec<f64>,
    workz: Vec<f64>,
    ds_const: Vec<f64>,
    step: Vars,
    rhs: Vars,
}

impl Work {
    fn new(n: usize, m: usize, q: &[f64]) -> Self {
        Work {
            x2: vec![0.0; n],
            z2: vec![0.0; m],
            neg_q: q.iter().map(|q| -q).collect(),
            workx: vec![0.0; n],
            workz: vec![0.0; m],
            ds_const: vec![0.0; m],
            step: Vars::new(n, m),
            rhs: Vars::new(n, m),
        }
    }
}

/// Factors the reduced system at the cones' current scalings, timed.
fn factor(
    an: &Analysis,
    kkt: &mut Kkt,
    data: &Data<'_>,
    cones: &ConeState<'_>,
    t: &mut Times,
) -> bool {
    let t0 = Instant::now();
    let ok = kkt.update(an, &cones.sc, &data.p, &data.a);
    t.factor += t0.elapsed().as_secs_f64();
    t.factorizations += 1;
    ok
}

/// One solve with the factors, timed.
#[allow(clippy::too_many_arguments)]
fn timed_solve(
    an: &Analysis,
    kkt: &mut Kkt,
    data: &Data<'_>,
    rx: &[f64],
    rz: &[f64],
    x: &mut [f64],
    z: &mut [f64],
    t: &mut Times,
) -> bool {
    let t0 = Instant::now();
    let ok = kkt.solve(an, data.mats(), &mut [Column { rx, rz, x, z }]);
    t.kkt_solve += t0.elapsed().as_secs_f64();
    ok
}

/// The constant solve `(x2, z2) = K⁻¹ (−q, b)` of a new factorisation.
fn constant_solve(
    an: &Analysis,
    kkt: &mut Kkt,
    data: &Data<'_>,
    w: &mut Work,
    t: &mut Times,
) -> bool {
    timed_solve(an, kkt, data, &w.neg_q, &data.b, &mut w.x2, &mut w.z2, t)
}

/// Clarabel's default start for symmetric cones: the KKT solution at the identity scaling,
/// shifted into the cones. `false` on a numerical failure.
fn initial_point(
    an: &Analysis,
    kkt: &mut Kkt,
    data: &Data<'_>,
    cones: &mut ConeState<'_>,
    v: &mut Vars,
    w: &mut Work,
    t: &mut Times,
) -> bool {
    let (n, m) = (an.n, an.m);
    cones.set_identity();
    if !factor(an, kkt, data, cones, t) {
        return false;
    }
    let mut ok = constant_solve(an, kkt, data, w, t);
    if data.p_nnz == 0 {
        // An LP: x and −s from (0, b), z from (−q, 0).
        w.workx.fill(0.0);
        let mut s = vec![0.0; m];
        ok &= timed_solve(an, kkt, data, &w.workx, &data.b, &mut v.x, &mut s, t);
        for (dst, src) in v.s.iter_mut().zip(&s) {
            *dst = -src;
        }
        for (x, q) in w.workx.iter_mut().zip(&data.q) {
            *x = -q;
        }
        w.workz.fill(0.0);
        let mut xx = vec![0.0; n];
        ok &= timed_solve(an, kkt, data, &w.workx, &w.workz, &mut xx, &mut v.z, t);
    } else {
        v.x.copy_from_slice(&w.x2);
        v.z.copy_from_slice(&w.z2);
        for (s, z) in v.s.iter_mut().zip(&v.z) {
            *s = -z;
        }
    }
    cones.shift_to_interior(&mut v.s, true);
    cones.shift_to_interior(&mut v.z, false);
    v.tau = 1.0;
    v.kappa = 1.0;
    ok
}

/// The weight λ of the earlier solution in a warm start; the cones' centre takes `1 − λ`.
/// Iterations against λ (docs/solver.md, "Warm starts"):
///
/// | run | cold | 0.95 | 0.99 | 0.999 |
/// |---|---|---|---|---|
/// | coarse short paused front, 376 steps | 5,034 | 3,333 | 3,117 | 2,725 |
/// | coarse short front, continuous clock, 151 steps | 1,861 | 1,290 | 1,170 | 1,219 |
/// | fine front, continuous clock, first 2.5 s | 4,282 | 3,210 | 3,324 | 3,739 |
///
/// The finer mesh favours a smaller λ, the coarse ones a larger; 0.99 is within 4% of the
/// best on the fine mesh and within 15% on the coarse ones.
const WARM_START_WEIGHT: f64 = 0.99;

/// The primal-dual warm start of Skajaa, Andersen & Ye (Math. Prog. Comp. 2013): the earlier
/// solution in this program's scaled units, moved towards the cones' centre `e` by `1 − λ`, with τ = 1
/// and κ = 1 − λ. The variables `x` and the equality rows' duals (free, unlike the method's
/// own, whose free parts it scales by λ too) are taken as they are. A start inside the cones
/// gives an interior point: `s`, `z` on the cones' boundary move inside by `(1 − λ) e`.
/// `false` if the point is not interior (a start that is not the solution of a program
/// with these cones).
fn warm_point(an: &Analysis, data: &Data<'_>, v: &mut Vars, start: &Start) -> bool {
    let lam = WARM_START_WEIGHT;
    for ((x, &w), d) in v.x.iter_mut().zip(&start.x).zip(&data.dinv) {
        *x = w * d;
    }
    for ((s, &w), e) in v.s.iter_mut().zip(&start.s).zip(&data.e) {
        *s = lam * (w * e);
    }
    for ((z, &w), e) in v.z.iter_mut().zip(&start.z).zip(&data.einv) {
        *z = lam * (w * e * data.c);
    }
    for c in &an.cones {
        let r = c.cone.start..c.cone.start + c.cone.dim;
        c.cone.unit_shift(&mut v.s[r.clone()], 1.0 - lam);
        c.cone.unit_shift(&mut v.z[r], 1.0 - lam);
    }
    for &r in &an.eq_rows {
        v.s[r] = 0.0;
        v.z[r] = start.z[r] * data.einv[r] * data.c;
    }
    v.tau = 1.0;
    v.kappa = 1.0 - lam;
    // A start from a program whose cones lie elsewhere (the same sizes, another layout) can
    // leave the cones; the scaling would not notice, so it is refused here.
    an.cones.iter().all(|c| {
        let r = c.cone.start..c.cone.start + c.cone.dim;
        c.cone.margins(&v.s[r.clone()]).0 > 0.0 && c.cone.margins(&v.z[r]).0 > 0.0
    })
}

/// Clarabel's termination test at an iterate (`check_termination`): converged, certified,
/// stalled, or out of iterations or time.
fn check_termination(
    info: &Info,
    prev: &Info,
    r: &Residuals,
    settings: &Settings,
    iter: u32,
    elapsed: f64,
) -> Option<SolveStatus> {
    let st = info.convergence(
        r,
        settings.tol_gap_abs,
        settings.tol_gap_rel,
        settings.tol_feas,
        settings.tol_infeas_abs,
        settings.tol_infeas_rel,
        TOL_KTRATIO,
        false,
    );
    if st.is_some() {
        return st;
    }
    if iter > 1 && (info.res_dual > prev.res_dual || info.res_primal > prev.res_primal) {
        let gap_met = prev.gap_abs < settings.tol_gap_abs || prev.gap_rel < settings.tol_gap_rel;
        let blown_up = (info.res_dual > settings.tol_feas * 100.0
            && info.res_dual > prev.res_dual * 100.0)
            || (info.res_primal > settings.tol_feas * 100.0
                && info.res_primal > prev.res_primal * 100.0);
        if (info.ktratio < f64::EPSILON * 100.0 && gap_met) || (info.ktratio < 1.0 && blown_up) {
            return Some(SolveStatus::InsufficientProgress);
        }
    }
    if settings.max_iter == iter {
        Some(SolveStatus::MaxIterations)
    } else if settings.max_time.is_some_and(|t| elapsed > t) {
        Some(SolveStatus::MaxTime)
    } else {
        None
    }
}

/// The Mehrotra direction into `w.step`: the affine (predictor) direction, solved together
/// with the constant solve `(x2, z2) = K⁻¹ (−q, b)` of the new factorisation, then the
/// combined one with the centring σ = (1 − α_aff)³ and the second-order correction
/// (`mcorr` scales it, Clarabel's `m`: α_aff on the first iteration, 1 after).
#[allow(clippy::too_many_arguments)]
fn mehrotra_direction(
    an: &Analysis,
    kkt: &mut Kkt,
    data: &Data<'_>,
    cones: &ConeState<'_>,
    v: &Vars,
    r: &Residuals,
    mu: f64,
    first: bool,
    w: &mut Work,
    t: &mut Times,
) -> bool {
    let Work {
        x2,
        z2,
        neg_q,
        workx,
        workz,
        ds_const,
        step,
        rhs,
    } = w;
    // The affine direction, and the constant solve with it.
    rhs.x.copy_from_slice(&r.rx);
    rhs.z.copy_from_slice(&r.rz);
    rhs.s.fill(0.0);
    for (c, sc) in an.cones.iter().zip(&cones.sc) {
        let rg = c.cone.start..c.cone.start + c.cone.dim;
        c.cone.affine_ds(sc, &mut rhs.s[rg]);
    }
    rhs.tau = r.rtau;
    rhs.kappa = v.tau * v.kappa;
    newton_rhs(an, cones, v, rhs, true, ds_const, workx, workz);
    let t0 = Instant::now();
    let ok = kkt.solve(
        an,
        data.mats(),
        &mut [
            Column {
                rx: neg_q,
                rz: &data.b,
                x: x2,
                z: z2,
            },
            Column {
                rx: workx,
                rz: workz,
                x: &mut step.x,
                z: &mut step.z,
            },
        ],
    );
    t.kkt_solve += t0.elapsed().as_secs_f64();
    if !(ok && newton_finish(an, data, cones, v, rhs, x2, z2, ds_const, step)) {
        return false;
    }
    let alpha = step_length(an, v, step, false);
    let sigma = (1.0 - alpha).powi(3);
    let mcorr = if first { alpha } else { 1.0 };
    // The combined direction.
    let sigma_mu = sigma * mu;
    for (d, rx) in rhs.x.iter_mut().zip(&r.rx) {
        *d = (1.0 - sigma) * rx;
    }
    rhs.tau = (1.0 - sigma) * r.rtau;
    rhs.kappa = -sigma_mu + mcorr * step.tau * step.kappa + v.tau * v.kappa;
    if mcorr != 1.0 {
        for zz in &mut step.z {
            *zz *= mcorr;
        }
    }
    let mut shift = [0.0; MAX_DIM];
    for (c, sc) in an.cones.iter().zip(&cones.sc) {
        let rg = c.cone.start..c.cone.start + c.cone.dim;
        let d = c.cone.dim;
        c.cone.combined_ds_shift(
            sc,
            &step.z[rg.clone()],
            &step.s[rg.clone()],
            sigma_mu,
            &mut shift[..d],
        );
        for (k, i) in rg.enumerate() {
            rhs.s[i] += shift[k];
        }
    }
    for (d, rz) in rhs.z.iter_mut().zip(&r.rz) {
        *d = (1.0 - sigma) * rz;
    }
    newton_rhs(an, cones, v, rhs, false, ds_const, workx, workz);
    let t0 = Instant::now();
    let ok = kkt.solve(
        an,
        data.mats(),
        &mut [Column {
            rx: workx,
            rz: workz,
            x: &mut step.x,
            z: &mut step.z,
        }],
    );
    t.kkt_solve += t0.elapsed().as_secs_f64();
    ok && newton_finish(an, data, cones, v, rhs, x2, z2, ds_const, step)
}

/// The unscaled result: `(x, s, z)/τ`, or `/κ` for a certificate, the equilibration undone.
fn unscaled(
    status: SolveStatus,
    v: &Vars,
    info: &Info,
    iter: u32,
    data: &Data<'_>,
    t: Times,
) -> IpmResult {
    let infeasible = status.is_infeasible();
    let scaleinv = if infeasible {
        1.0 / v.kappa
    } else {
        1.0 / v.tau
    };
    let cinv = 1.0 / data.c;
    let scale = |x: &[f64], w: &[f64], f: f64| -> Vec<f64> {
        x.iter().zip(w).map(|(x, w)| x * w * f).collect()
    };
    IpmResult {
        status,
        x: scale(&v.x, &data.d, scaleinv),
        z: scale(&v.z, &data.e, scaleinv * cinv),
        s: scale(&v.s, &data.einv, scaleinv),
        objective: if infeasible {
            f64::NAN
        } else {
            info.cost_primal
        },
        dual_objective: if infeasible { f64::NAN } else { info.cost_dual },
        iterations: iter,
        primal_residual: info.res_primal,
        dual_residual: info.res_dual,
        factor_time: t.factor,
        kkt_solve_time: t.kkt_solve,
        factorizations: t.factorizations,
        refinements: 0,
        started_warm: false,
    }
}

/// Clarabel's post-processing: a stop without a solution is tested against the reduced
/// tolerances.
fn reduced_status(status: SolveStatus, info: &Info, r: &Residuals) -> SolveStatus {
    if !matches!(
        status,
        SolveStatus::NumericalError
            | SolveStatus::InsufficientProgress
            | SolveStatus::MaxIterations
            | SolveStatus::MaxTime
    ) {
        return status;
    }
    info.convergence(
        r,
        REDUCED_TOL_GAP_ABS,
        REDUCED_TOL_GAP_REL,
        REDUCED_TOL_FEAS,
        REDUCED_TOL_INFEAS_ABS,
        REDUCED_TOL_INFEAS_REL,
        REDUCED_TOL_KTRATIO,
        true,
    )
    .unwrap_or(status)
}

/// The structured interior-point method on `problem`, with the analysis `an` of its
/// pattern and the reduced system `kkt` made for it. The phases are Clarabel's: the initial
/// point, then per iteration the residuals, the termination test, the scaling, the
/// factorisation, the Mehrotra direction and the step.
pub(crate) fn solve(
    problem: &Problem,
    an: &Analysis,
    kkt: &mut Kkt,
    settings: &Settings,
    warm: Option<&Start>,
) -> IpmResult {
    let start = Instant::now();
    let (n, m) = (an.n, an.m);
    kkt.refinements = 0;
    kkt.refinement = if settings.iterative_refinement {
        Refinement::CLARABEL
    } else {
        Refinement::SAFETY_NET
    };
    let data = Data::new(problem, an, settings.equilibrate);
    let mut cones = ConeState::new(an);
    let mut v = Vars::new(n, m);
    let mut r = Residuals::new(n, m);
    let mut w = Work::new(n, m, &data.q);
    let mut t = Times::default();

    let started_warm = warm.is_some_and(|warm| warm_point(an, &data, &mut v, warm));
    if !started_warm && !initial_point(an, kkt, &data, &mut cones, &mut v, &mut w, &mut t) {
        return unscaled(
            SolveStatus::NumericalError,
            &v,
            &Info::default(),
            0,
            &data,
            t,
        );
    }
    let mut iter: u32 = 0;
    let mut prev = v.clone();
    let mut prev_info = Info::default();
    let mut info;
    let status = loop {
        r.update(&v, &data);
        let mu = (r.dot_sz + v.tau * v.kappa) / (cones.degree + 1) as f64;
        info = Info::update(&data, &v, &r);
        if settings.verbose {
            println!(
                "{iter:3}  {:+.8e}  {:+.8e}  {:.2e}  {:.2e}  {:.2e}  {:.2e}  {:.2e}",
                info.cost_primal,
                info.cost_dual,
                info.gap_abs,
                info.res_primal,
                info.res_dual,
                info.ktratio,
                mu
            );
        }
        let elapsed = start.elapsed().as_secs_f64();
        if let Some(s) = check_termination(&info, &prev_info, &r, settings, iter, elapsed) {
            if s == SolveStatus::InsufficientProgress {
                v = prev.clone();
                info = prev_info;
                r.update(&v, &data);
            }
            break s;
        }
        if !cones.update_scaling(&v.s, &v.z) {
            break SolveStatus::NumericalError;
        }
        iter += 1;
        let ok = factor(an, kkt, &data, &cones, &mut t)
            && mehrotra_direction(
                an,
                kkt,
                &data,
                &cones,
                &v,
                &r,
                mu,
                iter == 1,
                &mut w,
                &mut t,
            );
        if !ok {
            break SolveStatus::NumericalError;
        }
        let alpha = step_length(an, &v, &w.step, true);
        if alpha <= MIN_TERMINATE_STEP_LENGTH {
            break SolveStatus::InsufficientProgress;
        }
        prev_info = info;
        prev.clone_from(&v);
        v.add_step(&w.step, alpha);
    };
    let status = reduced_status(status, &info, &r);
    let mut result = unscaled(status, &v, &info, iter, &data, t);
    result.refinements = kkt.refinements;
    result.started_warm = started_warm;
    result
}

/// The right-hand side of one Newton direction of the embedding (Clarabel's
/// `DefaultKKTSystem::solve`) for the reduced system: `(workx, workz)`, with the constant
/// part of Δs in `ds_const`.
#[allow(clippy::too_many_arguments)]
fn newton_rhs(
    an: &Analysis,
    cones: &ConeState<'_>,
    v: &Vars,
    rhs: &Vars,
    affine: bool,
    ds_const: &mut [f64],
    workx: &mut [f64],
    workz: &mut [f64],
) {
    // The constant part of Δs in Hs Δz + Δs = −c.
    ds_const.fill(0.0);
    if affine {
        for c in &an.cones {
            let rg = c.cone.start..c.cone.start + c.cone.dim;
            ds_const[rg.clone()].copy_from_slice(&v.s[rg]);
        }
    } else {
        for (c, sc) in an.cones.iter().zip(&cones.sc) {
            let rg = c.cone.start..c.cone.start + c.cone.dim;
            c.cone
                .ds_from_dz_offset(sc, &rhs.s[rg.clone()], &mut ds_const[rg]);
        }
    }
    for i in 0..workz.len() {
        workz[i] = ds_const[i] - rhs.z[i];
    }
    workx.copy_from_slice(&rhs.x);
}

/// The rest of a Newton direction once the reduced system is solved into `(step.x,
/// step.z)`: Δτ from the scalar equation with the constant solve `(x2, z2)`, then Δs and Δκ.
/// `false` if they are not finite.
#[allow(clippy::too_many_arguments)]
fn newton_finish(
    an: &Analysis,
    data: &Data<'_>,
    cones: &ConeState<'_>,
    v: &Vars,
    rhs: &Vars,
    x2: &[f64],
    z2: &[f64],
    ds_const: &[f64],
    step: &mut Vars,
) -> bool {
    let (x1, z1) = (&step.x, &step.z);
    let xi: Vec<f64> = v.x.iter().map(|x| x / v.tau).collect();
    let tau_num = rhs.tau - rhs.kappa / v.tau
        + dot(&data.q, x1)
        + dot(&data.b, z1)
        + 2.0 * data.quad_form(&xi, x1);
    let xi_x2: Vec<f64> = xi.iter().zip(x2).map(|(a, b)| a - b).collect();
    let tau_den = v.kappa / v.tau - dot(&data.q, x2) - dot(&data.b, z2)
        + data.quad_form(&xi_x2, &xi_x2)
        - data.quad_form(x2, x2);
    let dtau = tau_num / tau_den;
    step.tau = dtau;
    for (x, b) in step.x.iter_mut().zip(x2) {
        *x += dtau * b;
    }
    for (z, b) in step.z.iter_mut().zip(z2) {
        *z += dtau * b;
    }
    // Δs = −(Hs Δz + c); zero rows keep Δs = 0.
    step.s.fill(0.0);
    for (c, sc) in an.cones.iter().zip(&cones.sc) {
        let rg = c.cone.start..c.cone.start + c.cone.dim;
        c.cone
            .mul_hs(sc, &step.z[rg.clone()], &mut step.s[rg.clone()]);
        for i in rg {
            step.s[i] = -step.s[i] - ds_const[i];
        }
    }
    step.kappa = -(rhs.kappa + v.kappa * dtau) / v.tau;
    dtau.is_finite() && step.kappa.is_finite()
}

/// The step length along `step` (Clarabel's `calc_step_length`).
fn step_length(an: &Analysis, v: &Vars, step: &Vars, combined: bool) -> f64 {
    let at = if step.tau < 0.0 {
        -v.tau / step.tau
    } else {
        f64::MAX
    };
    let ak = if step.kappa < 0.0 {
        -v.kappa / step.kappa
    } else {
        f64::MAX
    };
    let mut alpha = at.min(ak).min(1.0);
    for c in &an.cones {
        let rg = c.cone.start..c.cone.start + c.cone.dim;
        let (az, as_) = c.cone.step_length(
            &step.z[rg.clone()],
            &step.s[rg.clone()],
            &v.z[rg.clone()],
            &v.s[rg],
            alpha,
        );
        alpha = alpha.min(az).min(as_);
    }
    if combined {
        alpha *= MAX_STEP_FRACTION;
    }
    alpha
}
