//! Modal frequency response: `G(s) = C̃ (sI − Λ)⁻¹ B̃ + D` with `A = V Λ V⁻¹` (complex
//! eigendecomposition of the balanced A by faer's `Mat::eigen`), `B̃ = V⁻¹ B`, `C̃ = C V`:
//! after the O(n³) decomposition, O(n·m·p) per frequency instead of the Hessenberg path's O(n²·m).
//!
//! Trust, per frequency and input column j (each input is its own solve `(sI − A) x = b_j`), by
//! two checks; the modal value of a column that fails either is not used: the column is
//! re-solved in the state coordinates by iterative refinement with a measured componentwise
//! backward error ([`super::modal_refine`]), and where that does not converge, the point on the
//! Hessenberg path (which has its own check and the dense fallback):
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
    pub(super) lambda: Vec<C64>,
    /// B̃ = V⁻¹ B, row-major n×m.
    pub(super) bt: Vec<C64>,
    /// Real parts of the eigenvalues (the per-point loops run over separate real arrays, which
    /// the compiler vectorises).
    lam_re: Vec<f64>,
    /// Imaginary parts of the eigenvalues.
    lam_im: Vec<f64>,
    /// c̃_ki b̃_ij, entry by entry: `[(k·m + j)·n + i]`, real parts.
    cbt_re: Vec<f64>,
    /// Imaginary parts of `cbt_re`'s products.
    cbt_im: Vec<f64>,
    /// |c̃_ki| |b̃_ij| in the same layout: the cancellation-sum terms without the resolvent.
    cb: Vec<f64>,
    /// e_i |b̃_ij|, input by input (`[j·n + i]`): the backward-bound terms without the resolvent.
    eb: Vec<f64>,
    d: Vec<f64>,
    /// ‖V B̃_j − b_j‖₂ per input.
    beta: Vec<f64>,
    /// ‖b_j‖₂ per input.
    bnorm: Vec<f64>,
    /// κ₁(V) estimate.
    pub kappa: f64,
    /// faer's packed real eigenvectors V_r (unit-norm columns as scaled above): `V = V_r T`.
    pub(super) vr: Mat<f64>,
    /// LU of V_r, for V⁻¹ = T⁻¹ V_r⁻¹ in the refinement ([`super::modal_refine`]).
    pub(super) lu: faer::linalg::solvers::PartialPivLu<f64>,
    /// Column groups of V_r: (first column, 1 for a real eigenvalue or 2 for a pair u, w).
    pub(super) groups: Vec<(usize, usize)>,
}

/// What [`ModalForm::eval`] says about one point (or, by [`ModalScratch::input_bounds`],
/// about one input column of it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalBounds {
    /// Right-hand-side backward-error bound, max over inputs of ρ_j / ‖b_j‖₂.
    pub backward: f64,
    /// Estimated relative forward error, max over entries of `√n ε Σ_i |c̃_ki y_ij| / |g_kj|`
    /// (∞ if an entry is 0 while its terms are not).
    pub forward: f64,
}

impl ModalBounds {
    /// Whether these bounds pass the modal checks: backward ≤ [`MODAL_BACKWARD_ERROR_TOL`] and
    /// forward ≤ `forward_tol` (normally [`MODAL_FORWARD_ERROR_TOL`]).
    pub fn accepted(&self, forward_tol: f64) -> bool {
        self.forward <= forward_tol && self.backward <= MODAL_BACKWARD_ERROR_TOL
    }
}

/// `|re + i·im|` as `√(re² + im²)` where the sum of squares is far from overflow and from the
/// subnormal range (there it is within 2 ulp, as `hypot`, and an underflowed square is below
/// 1e-290 of the sum, so it changes nothing), else by `hypot`: the moduli of the κ₁(V) norm and
/// of the rescue's componentwise backward error without a library call per entry.
#[inline(always)]
pub(super) fn modulus(re: f64, im: f64) -> f64 {
    let q = re * re + im * im;
    if q > 1e-290 && q < 1e290 {
        q.sqrt()
    } else {
        re.hypot(im)
    }
}

/// Scratch of [`ModalForm::eval`], reused across points; after a call it also holds the
/// bounds of each input column ([`ModalScratch::input_bounds`]).
#[derive(Debug, Clone, Default)]
pub struct ModalScratch {
    wr: Vec<f64>,
    wi: Vec<f64>,
    r: Vec<f64>,
    /// Per input j of the last point: (backward, forward) bounds of column j.
    cols: Vec<ModalBounds>,
}

impl ModalScratch {
    /// The bounds of input column `j` of the point last passed to [`ModalForm::eval`]: the
    /// backward bound ρ_j/‖b_j‖₂ of that right-hand side and the largest forward estimate over
    /// the entries (k, j). Each input is its own solve `(sI − A) x_j = b_j`, so a column whose
    /// bounds pass is as trustworthy as a point whose columns all pass; the point's
    /// [`ModalBounds`] are the maxima over its columns.
    pub fn input_bounds(&self, j: usize) -> ModalBounds {
        self.cols[j]
    }
}

/// `(Σ a_i w_i − b_i v_i, Σ a_i v_i + b_i w_i, Σ c_i r_i)`: the real and imaginary parts of
/// `Σ (a + ib)_i (w + iv)_i` and a real dot product, in four interleaved partial sums each (so
/// that the compiler keeps them in vector registers).
#[inline(always)]
fn dot3(a: &[f64], b: &[f64], c: &[f64], w: &[f64], v: &[f64], r: &[f64]) -> (f64, f64, f64) {
    const L: usize = 4;
    let n = a.len();
    let (b, c, w, v, r) = (&b[..n], &c[..n], &w[..n], &v[..n], &r[..n]);
    let (mut sr, mut si, mut sc) = ([0.0; L], [0.0; L], [0.0; L]);
    let full = n / L * L;
    for (((((a4, b4), c4), w4), v4), r4) in a[..full]
        .chunks_exact(L)
        .zip(b[..full].chunks_exact(L))
        .zip(c[..full].chunks_exact(L))
        .zip(w[..full].chunks_exact(L))
        .zip(v[..full].chunks_exact(L))
        .zip(r[..full].chunks_exact(L))
    {
        for l in 0..L {
            sr[l] += a4[l] * w4[l] - b4[l] * v4[l];
            si[l] += a4[l] * v4[l] + b4[l] * w4[l];
            sc[l] += c4[l] * r4[l];
        }
    }
    for k in full..n {
        sr[0] += a[k] * w[k] - b[k] * v[k];
        si[0] += a[k] * v[k] + b[k] * w[k];
        sc[0] += c[k] * r[k];
    }
    let red = |x: [f64; L]| (x[0] + x[1]) + (x[2] + x[3]);
    (red(sr), red(si), red(sc))
}

/// `Σ a_i r_i` in four interleaved partial sums.
#[inline(always)]
fn dot1(a: &[f64], r: &[f64]) -> f64 {
    const L: usize = 4;
    let n = a.len();
    let r = &r[..n];
    let mut acc = [0.0; L];
    let full = n / L * L;
    for (a4, r4) in a[..full].chunks_exact(L).zip(r[..full].chunks_exact(L)) {
        for l in 0..L {
            acc[l] += a4[l] * r4[l];
        }
    }
    for k in full..n {
        acc[0] += a[k] * r[k];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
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
                u.iter().zip(wv).map(|(a, b)| modulus(*a, *b)).sum::<f64>()
            };
            norm_v = norm_v.max(s);
        }
        let kappa = norm_v * est;
        let eb: Vec<f64> = (0..m * n)
            .map(|ji| e[ji % n] * bt[(ji % n) * m + ji / n].norm())
            .collect();
        let (mut cbt_re, mut cbt_im, mut cb) =
            (vec![0.0; p * m * n], vec![0.0; p * m * n], vec![0.0; p * m * n]);
        for k in 0..p {
            for j in 0..m {
                for i in 0..n {
                    let (c, b) = (ct[i * p + k], bt[i * m + j]);
                    let idx = (k * m + j) * n + i;
                    let cbv = c * b;
                    cbt_re[idx] = cbv.re;
                    cbt_im[idx] = cbv.im;
                    cb[idx] = c.norm() * b.norm();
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
            lam_re: lambda.iter().map(|z| z.re).collect(),
            lam_im: lambda.iter().map(|z| z.im).collect(),
            lambda,
            bt,
            cbt_re,
            cbt_im,
            cb,
            eb,
            d: (0..p)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .map(|(i, j)| d[(i, j)])
                .collect(),
            beta,
            bnorm,
            kappa,
            vr,
            lu,
            groups,
        })
    }

    /// G(s) into `out` (p×m row-major) with the point's error bounds; the bounds of each input
    /// column are left in `scratch` ([`ModalScratch::input_bounds`]). The sums run entry by
    /// entry over the modes with the products `c̃_ki b̃_ij` formed once (another association of
    /// the same terms as `c̃_ki (b̃_ij w_i)`, with the same rounding estimate). On x86-64 with
    /// AVX2 and FMA (detected at run time) the same code is compiled for those instructions:
    /// the same operations in the same order (no contraction to FMA), four lanes wide.
    pub fn eval(&self, s: C64, out: &mut [C64], scratch: &mut ModalScratch) -> ModalBounds {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function is compiled for (checked above).
            return unsafe { self.eval_avx2(s, out, scratch) };
        }
        self.eval_portable(s, out, scratch)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn eval_avx2(&self, s: C64, out: &mut [C64], scratch: &mut ModalScratch) -> ModalBounds {
        self.eval_portable(s, out, scratch)
    }

    #[inline(always)]
    fn eval_portable(&self, s: C64, out: &mut [C64], scratch: &mut ModalScratch) -> ModalBounds {
        let (n, m, p) = (self.n, self.m, self.p);
        let ModalScratch { wr, wi, r, cols } = scratch;
        // Per mode: w = 1/(s − λ_i) and r = |w| (exact modulus, one square root per mode).
        wr.resize(n, 0.0);
        wi.resize(n, 0.0);
        r.resize(n, 0.0);
        for ((((wr, wi), r), &lr), &li) in wr
            .iter_mut()
            .zip(wi.iter_mut())
            .zip(r.iter_mut())
            .zip(&self.lam_re)
            .zip(&self.lam_im)
        {
            let (dr, di) = (s.re - lr, s.im - li);
            let inv2 = 1.0 / (dr * dr + di * di);
            *wr = dr * inv2;
            *wi = -di * inv2;
            *r = inv2.sqrt();
        }
        // Input j: ρ_j = β_j + Σ_i e_i |b̃_ij| r_i, backward bound ρ_j / ‖b_j‖₂.
        cols.clear();
        for j in 0..m {
            let rho = self.beta[j] + dot1(&self.eb[j * n..(j + 1) * n], r);
            let backward = if self.bnorm[j] > 0.0 {
                rho / self.bnorm[j]
            } else {
                0.0
            };
            cols.push(ModalBounds {
                backward: if backward.is_finite() {
                    backward
                } else {
                    f64::INFINITY
                },
                forward: 0.0,
            });
        }
        // Entry (k, j): g = d + Σ_i (c̃_ki b̃_ij) w_i and Σ_i |c̃_ki||b̃_ij| r_i. Dot products over
        // contiguous arrays.
        let gamma = (n as f64).sqrt() * f64::EPSILON;
        for e in 0..p * m {
            let span = e * n..(e + 1) * n;
            let (gr, gi, sa) = dot3(
                &self.cbt_re[span.clone()],
                &self.cbt_im[span.clone()],
                &self.cb[span],
                wr,
                wi,
                r,
            );
            let g = C64::new(self.d[e] + gr, gi);
            out[e] = g;
            let col = &mut cols[e % m];
            let forward = if !(g.re.is_finite() && g.im.is_finite()) {
                col.backward = f64::INFINITY;
                f64::INFINITY
            } else if sa > 0.0 {
                let f = gamma * sa / modulus(g.re, g.im);
                if f.is_finite() {
                    f
                } else {
                    f64::INFINITY
                }
            } else {
                0.0
            };
            col.forward = col.forward.max(forward);
        }
        let mut point = ModalBounds {
            backward: 0.0,
            forward: 0.0,
        };
        for c in cols.iter() {
            point.backward = point.backward.max(c.backward);
            point.forward = point.forward.max(c.forward);
        }
        if out.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            point
        } else {
            ModalBounds {
                backward: f64::INFINITY,
                forward: f64::INFINITY,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The run-time AVX2 + FMA dispatch of [`ModalForm::eval`] gives the portable code's values
    /// and bounds bit for bit (same operations, same order, no FMA contraction), point by point
    /// and input by input; and a point's bounds are the maxima of its inputs' bounds.
    #[test]
    fn dispatched_eval_equals_portable_bit_for_bit() {
        let (n, m, p) = (37, 3, 2);
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(5);
        let shift = 1.5 * (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |i, j| rng.normal() - if i == j { shift } else { 0.0 });
        let b = Mat::from_fn(n, m, |_, _| rng.normal());
        let c = Mat::from_fn(p, n, |_, _| rng.normal());
        let d = Mat::from_fn(p, m, |_, _| rng.normal());
        let mf = ModalForm::new(&a, &b, &c, &d).unwrap();
        let (mut s1, mut s2) = (ModalScratch::default(), ModalScratch::default());
        let (mut g1, mut g2) = (vec![C64::new(0.0, 0.0); p * m], vec![C64::new(0.0, 0.0); p * m]);
        for k in 0..200 {
            let s = C64::new(0.0, 10f64.powf(-2.0 + 6.0 * k as f64 / 199.0));
            let b1 = mf.eval(s, &mut g1, &mut s1);
            let b2 = mf.eval_portable(s, &mut g2, &mut s2);
            assert_eq!(b1, b2);
            assert_eq!(g1, g2);
            for j in 0..m {
                assert_eq!(s1.input_bounds(j), s2.input_bounds(j));
            }
            let back = (0..m).map(|j| s1.input_bounds(j).backward).fold(0.0, f64::max);
            let fwd = (0..m).map(|j| s1.input_bounds(j).forward).fold(0.0, f64::max);
            assert_eq!((b1.backward, b1.forward), (back, fwd));
            assert!(b1.backward > 0.0 && b1.forward > 0.0 && b1.accepted(MODAL_FORWARD_ERROR_TOL));
        }
    }

    /// The modulus used for the κ₁(V) column norms and the rescue's backward error is within
    /// 2 ulp of `hypot`, also far outside the range where it squares directly.
    #[test]
    fn modulus_matches_hypot() {
        for &(re, im) in &[
            (3.0, 4.0),
            (1e-200, 3e-201),
            (1e200, -7e199),
            (0.0, 0.0),
            (-2.5e-160, 0.0),
            (1.0, 1e-300),
            (1e300, -1e300),
            (f64::MAX / 4.0, f64::MAX / 8.0),
        ] {
            let (q, h) = (modulus(re, im), f64::hypot(re, im));
            assert!((q - h).abs() <= 4.0 * f64::EPSILON * h, "{re} {im}: {q} vs {h}");
        }
    }
}
