//! Modal frequency response: `G(s) = C̃ (sI − Λ)⁻¹ B̃ + D` with `A = V Λ V⁻¹` (complex
//! eigendecomposition of the balanced A by faer's `Mat::eigen`), `B̃ = V⁻¹ B`, `C̃ = C V`:
//! after the O(n³) decomposition, O(n·m·p) per frequency instead of the Hessenberg path's O(n²·m).
//!
//! Trust, per frequency, by two checks; a point that fails either goes to the Hessenberg path
//! (which has its own check and the dense fallback):
//!
//! 1. A rigorous right-hand-side backward-error bound. With the measured eigenvector residuals
//!    `e_i = ‖A v_i − λ_i v_i‖₂` and the measured error of forming B̃, `β_j = ‖V B̃_j − b_j‖₂`,
//!    the modal solution `x = V y`, `y = (sI − Λ)⁻¹ B̃_j` satisfies `(sI − A) x = b_j + r_j`
//!    with `‖r_j‖₂ ≤ β_j + Σ_i e_i |y_i|`; `η_j = (β_j + Σ_i e_i |y_i|) / ‖b_j‖₂` must be
//!    ≤ [`MODAL_BACKWARD_ERROR_TOL`] (this rejects the points near a nearly defective pole).
//! 2. An estimate of each entry's relative forward error from the cancellation in the modal
//!    sum: `√n · ε · Σ_i |c̃_ki y_ij| / |g_kj|` must be ≤ [`MODAL_FORWARD_ERROR_TOL`]. The
//!    backward bound alone is not enough: where the modal terms cancel (a chain of lags far
//!    above its poles, G ~ s⁻⁵ from terms ~ s⁻¹) the actuator's x_L/U_V came out 1.4e-10 off
//!    with a backward bound of 5e-14. Measured (numpy `eig`, against a dense solve), the
//!    relative error divided by `ε · Σ|c̃ y| / |g|` stayed ≤ 5.4 on the issue-12 random systems
//!    (n = 40, 100, 400, up to 1.4e3 cancellation) and ≤ 0.8 on chains of 5 and 10 lags (up to
//!    1e13): the √n factor (20 at n = 400) is a margin over that, not a proof. Rigorous
//!    alternatives cost what the modal path saves: the first-order error is `w_kᵀ V⁻¹ E y_j`
//!    (`w_ki = c̃_ki / (s − λ_i)`, E = AV − VΛ), O(n²) per point; bounding it by norms or
//!    absolute values overestimates by 10³–10⁴ on the random n = 400 system (3e-9 vs 2e-12).
//!
//! The path is chosen per system by the eigenvector condition number: `κ₁(V) = ‖V‖₁‖V⁻¹‖₁`
//! above [`MODAL_MAX_COND`] means the bound would fail nearly everywhere (a Jordan-like block,
//! say), and the Hessenberg path is used.

use super::C64;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Largest eigenvector condition number κ₁(V) for which the modal path is tried.
pub const MODAL_MAX_COND: f64 = 1e6;

/// Right-hand-side backward-error bound up to which a modal point is accepted (check 1). Looser
/// than the Hessenberg path's 1e4·ε because the bound is a worst case (triangle inequality over
/// all modes), not a measured residual.
pub const MODAL_BACKWARD_ERROR_TOL: f64 = 1e-10;

/// Estimated relative forward error per entry up to which a modal point is accepted (check 2):
/// modal and Hessenberg values are to agree to 1e-10 (issue 12); 1e-11 leaves a factor 10 for
/// the Hessenberg side's own error.
pub const MODAL_FORWARD_ERROR_TOL: f64 = 1e-11;

/// The modal form of a (balanced) system.
#[derive(Debug, Clone)]
pub struct ModalForm {
    n: usize,
    m: usize,
    p: usize,
    lambda: Vec<C64>,
    /// B̃ = V⁻¹ B, row-major n×m.
    bt: Vec<C64>,
    /// C̃ = C V stored mode by mode (n×p row-major: entry (i, k) is c̃_ki).
    ct: Vec<C64>,
    /// e_i |b̃_ij| (n×m row-major): the backward-bound terms without the resolvent.
    eb: Vec<f64>,
    /// |c̃_ki| |b̃_ij| (n×p×m): the cancellation-sum terms without the resolvent.
    cb: Vec<f64>,
    d: Vec<f64>,
    /// ‖V B̃_j − b_j‖₂ per input.
    beta: Vec<f64>,
    /// ‖b_j‖₂ per input.
    bnorm: Vec<f64>,
    /// κ₁(V) estimate.
    pub kappa: f64,
}

/// What [`ModalForm::eval`] says about one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalBounds {
    /// Right-hand-side backward-error bound, max over inputs of ρ_j / ‖b_j‖₂.
    pub backward: f64,
    /// Estimated relative forward error, max over entries of `√n ε Σ_i |c̃_ki y_ij| / |g_kj|`
    /// (∞ if an entry is 0 while its terms are not).
    pub forward: f64,
}

/// Scratch of [`ModalForm::eval`], reused across points.
#[derive(Debug, Clone, Default)]
pub struct ModalScratch {
    rho: Vec<f64>,
    sum_abs: Vec<f64>,
}

impl ModalForm {
    /// Decompose `a` (n×n, balanced) and transform `b`, `c`; `None` if the eigendecomposition
    /// fails or V is singular to working precision.
    ///
    /// Everything before the per-point loop is done in real arithmetic on faer's packed real
    /// eigenvector matrix `V_r` (a complex pair u ± i w stored as the columns u, w), with
    /// `V = V_r T` and T block diagonal with blocks `[[1, 1], [i, −i]]`: A·V_r is one real
    /// product, V⁻¹B = T⁻¹ V_r⁻¹ B needs one real LU (a quarter of the flops of a complex one),
    /// and T, T⁻¹ = ½[[1, −i], [1, i]] only add, subtract and halve, which rounds nothing, so
    /// the residuals measured on the real form are those of the complex one.
    pub fn new(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Option<Self> {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        let par = faer::get_global_parallelism();
        let (lambda, mut vr) = super::dense::eigen_real_packed(a.as_ref(), par).ok()?;
        // Column groups: (first column, 1 for a real eigenvalue or 2 for a pair).
        let mut groups = Vec::with_capacity(n);
        let mut j = 0;
        while j < n {
            let w = if lambda[j].im != 0.0 && j + 1 < n { 2 } else { 1 };
            groups.push((j, w));
            j += w;
        }
        // Unit 2-norm complex eigenvectors (‖u‖² + ‖w‖² = 1): κ(V) is then near its minimum
        // over column scalings (van der Sluis).
        for &(j, w) in &groups {
            let nrm = (j..j + w)
                .map(|k| vr.col(k).iter().map(|x| x * x).sum::<f64>())
                .sum::<f64>()
                .sqrt();
            if !(nrm > 0.0 && nrm.is_finite()) {
                return None;
            }
            for k in j..j + w {
                vr.col_mut(k).iter_mut().for_each(|x| *x /= nrm);
            }
        }
        let av = a * &vr;
        // e_i = ‖A v_i − λ_i v_i‖₂; for v = u + i w, λ = α + iβ:
        // A v − λ v = (A u − α u + β w) + i (A w − α w − β u); the conjugate has the same norm.
        let mut e = vec![0.0; n];
        for &(j, w) in &groups {
            let (al, be) = (lambda[j].re, lambda[j].im);
            let au = av.col_as_slice(j);
            let u = vr.col_as_slice(j);
            let r2 = if w == 1 {
                au.iter().zip(u).map(|(x, y)| (x - al * y).powi(2)).sum::<f64>()
            } else {
                let aw = av.col_as_slice(j + 1);
                let wv = vr.col_as_slice(j + 1);
                (0..n)
                    .map(|i| {
                        (au[i] - al * u[i] + be * wv[i]).powi(2) + (aw[i] - al * wv[i] - be * u[i]).powi(2)
                    })
                    .sum::<f64>()
            };
            e[j] = r2.sqrt();
            if w == 2 {
                e[j + 1] = e[j];
            }
        }
        let lu = vr.partial_piv_lu();
        // Y = V_r⁻¹ B; B̃ = T⁻¹ Y: rows (y_u − i y_w)/2, (y_u + i y_w)/2 for a pair.
        let y = lu.solve(b);
        let back = &vr * &y - b;
        let beta: Vec<f64> = (0..m).map(|j| back.col(j).norm_l2()).collect();
        let bnorm: Vec<f64> = (0..m).map(|j| b.col(j).norm_l2()).collect();
        let zero = C64::new(0.0, 0.0);
        let mut bt = vec![zero; n * m];
        for &(j, w) in &groups {
            for k in 0..m {
                if w == 1 {
                    bt[j * m + k] = C64::new(y[(j, k)], 0.0);
                } else {
                    let (yu, yw) = (y[(j, k)], y[(j + 1, k)]);
                    bt[j * m + k] = C64::new(0.5 * yu, -0.5 * yw);
                    bt[(j + 1) * m + k] = C64::new(0.5 * yu, 0.5 * yw);
                }
            }
        }
        // C̃ = C V = (C V_r) T: columns c·u + i c·w, c·u − i c·w for a pair.
        let cv = c * &vr;
        let mut ct = vec![zero; p * n];
        for &(j, w) in &groups {
            for k in 0..p {
                if w == 1 {
                    ct[j * p + k] = C64::new(cv[(k, j)], 0.0);
                } else {
                    let (cu, cw) = (cv[(k, j)], cv[(k, j + 1)]);
                    ct[j * p + k] = C64::new(cu, cw);
                    ct[(j + 1) * p + k] = C64::new(cu, -cw);
                }
            }
        }
        // κ₁(V) = ‖V‖₁ ‖V⁻¹‖₁ with V⁻¹ = T⁻¹ V_r⁻¹, ‖T⁻¹‖₁ ≤ 1: ‖V⁻¹‖₁ ≤ ‖V_r⁻¹‖₁, estimated by
        // Hager's method (Higham 1988) on the real LU.
        let mut x = Mat::<f64>::from_fn(n, 1, |_, _| 1.0 / n as f64);
        let mut est: f64 = 0.0;
        for it in 0..5 {
            let yv = lu.solve(&x);
            est = est.max(yv.col(0).iter().map(|v| v.abs()).sum::<f64>());
            let xi = Mat::<f64>::from_fn(n, 1, |i, _| if yv[(i, 0)] >= 0.0 { 1.0 } else { -1.0 });
            let z = lu.solve_transpose(&xi);
            let (jmax, zmax) =
                (0..n)
                    .map(|i| (i, z[(i, 0)].abs()))
                    .fold((0, -1.0), |acc, t| if t.1 > acc.1 { t } else { acc });
            let ztx: f64 = (0..n).map(|i| z[(i, 0)] * x[(i, 0)]).sum();
            if it > 0 && zmax <= ztx {
                break;
            }
            x = Mat::from_fn(n, 1, |i, _| if i == jmax { 1.0 } else { 0.0 });
        }
        // ‖V‖₁: the column sums of |u ± i w|.
        let mut norm_v: f64 = 0.0;
        for &(j, w) in &groups {
            let u = vr.col_as_slice(j);
            let s = if w == 1 {
                u.iter().map(|x| x.abs()).sum::<f64>()
            } else {
                let wv = vr.col_as_slice(j + 1);
                u.iter().zip(wv).map(|(a, b)| a.hypot(*b)).sum::<f64>()
            };
            norm_v = norm_v.max(s);
        }
        let kappa = norm_v * est;
        let eb: Vec<f64> = (0..n * m).map(|ij| e[ij / m] * bt[ij].norm()).collect();
        let mut cb = vec![0.0; n * p * m];
        for i in 0..n {
            for k in 0..p {
                let ck = ct[i * p + k].norm();
                for j in 0..m {
                    cb[(i * p + k) * m + j] = ck * bt[i * m + j].norm();
                }
            }
        }
        let ok = kappa.is_finite()
            && e.iter().chain(&beta).all(|v| v.is_finite())
            && bt.iter().chain(&ct).all(|z| z.re.is_finite() && z.im.is_finite());
        ok.then(|| ModalForm {
            n,
            m,
            p,
            lambda,
            bt,
            ct,
            eb,
            cb,
            d: (0..p)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .map(|(i, j)| d[(i, j)])
                .collect(),
            beta,
            bnorm,
            kappa,
        })
    }

    /// G(s) into `out` (p×m row-major) with the point's error bounds.
    pub fn eval(&self, s: C64, out: &mut [C64], scratch: &mut ModalScratch) -> ModalBounds {
        let (n, m, p) = (self.n, self.m, self.p);
        for (o, &d) in out.iter_mut().zip(&self.d) {
            *o = C64::new(d, 0.0);
        }
        let ModalScratch { rho, sum_abs } = scratch;
        rho.clear();
        rho.extend_from_slice(&self.beta);
        sum_abs.clear();
        sum_abs.resize(p * m, 0.0);
        // Per mode: w = 1/(s − λ_i) and r = |w|; the absolute sums use the precomputed
        // |c̃_ki||b̃_ij| and e_i|b̃_ij| times r, exact absolute values at one square root per mode.
        for i in 0..n {
            let dz = s - self.lambda[i];
            let inv2 = 1.0 / dz.norm_sqr();
            let w = C64::new(dz.re * inv2, -dz.im * inv2);
            let r = inv2.sqrt();
            let bti = &self.bt[i * m..(i + 1) * m];
            let cti = &self.ct[i * p..(i + 1) * p];
            let cbi = &self.cb[i * p * m..(i + 1) * p * m];
            for (j, (&b, &eb)) in bti.iter().zip(&self.eb[i * m..(i + 1) * m]).enumerate() {
                let y = b * w;
                rho[j] += eb * r;
                for k in 0..p {
                    out[k * m + j] += cti[k] * y;
                    sum_abs[k * m + j] += cbi[k * m + j] * r;
                }
            }
        }
        let mut backward: f64 = 0.0;
        for j in 0..m {
            if self.bnorm[j] > 0.0 {
                backward = backward.max(rho[j] / self.bnorm[j]);
            }
        }
        let gamma = (n as f64).sqrt() * f64::EPSILON;
        let mut forward: f64 = 0.0;
        for (t, g) in sum_abs.iter().zip(out.iter()) {
            if *t > 0.0 {
                forward = forward.max(gamma * t / g.norm());
            }
        }
        if out.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            ModalBounds {
                backward: if backward.is_finite() {
                    backward
                } else {
                    f64::INFINITY
                },
                forward: if forward.is_finite() {
                    forward
                } else {
                    f64::INFINITY
                },
            }
        } else {
            ModalBounds {
                backward: f64::INFINITY,
                forward: f64::INFINITY,
            }
        }
    }
}
