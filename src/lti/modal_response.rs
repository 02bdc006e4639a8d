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
    /// C̃ = C V, row-major p×n.
    ct: Vec<C64>,
    d: Vec<f64>,
    /// ‖A v_i − λ_i v_i‖₂.
    e: Vec<f64>,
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

/// `|Re z| + |Im z|` ≥ |z| (within √2): keeps `hypot` out of the per-point loop; both uses
/// (the backward bound and the cancellation sum) only grow by it, so they stay on the safe side.
#[inline]
fn cabs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

fn col_norm(m: &Mat<C64>, j: usize) -> f64 {
    (0..m.nrows()).map(|i| m[(i, j)].norm_sqr()).sum::<f64>().sqrt()
}

fn norm_1(m: &Mat<C64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl ModalForm {
    /// Decompose `a` (n×n, balanced) and transform `b`, `c`; `None` if the eigendecomposition
    /// fails or V is singular to working precision.
    pub fn new(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>) -> Option<Self> {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        let eig = a.eigen().ok()?;
        let v: Mat<C64> = Mat::from_fn(n, n, |i, j| {
            let z = eig.U()[(i, j)];
            C64::new(z.re, z.im)
        });
        let lambda: Vec<C64> = (0..n)
            .map(|i| {
                let z = eig.S()[i];
                C64::new(z.re, z.im)
            })
            .collect();
        // A V as two real products (A is real): half the flops of a complex product.
        let (v_re, v_im) = (
            Mat::<f64>::from_fn(n, n, |i, j| v[(i, j)].re),
            Mat::<f64>::from_fn(n, n, |i, j| v[(i, j)].im),
        );
        let (av_re, av_im) = (a * &v_re, a * &v_im);
        let e: Vec<f64> = (0..n)
            .map(|j| {
                (0..n)
                    .map(|i| (C64::new(av_re[(i, j)], av_im[(i, j)]) - v[(i, j)] * lambda[j]).norm_sqr())
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let lu = v.partial_piv_lu();
        let bc: Mat<C64> = Mat::from_fn(n, m, |i, j| C64::new(b[(i, j)], 0.0));
        let btm = lu.solve(&bc);
        let back = &v * &btm - &bc;
        let beta: Vec<f64> = (0..m).map(|j| col_norm(&back, j)).collect();
        let bnorm: Vec<f64> = (0..m).map(|j| col_norm(&bc, j)).collect();
        let cc: Mat<C64> = Mat::from_fn(p, n, |i, j| C64::new(c[(i, j)], 0.0));
        let ctm = &cc * &v;
        // Hager's estimate of ‖V⁻¹‖₁ (Higham 1988, complex version).
        let mut x = Mat::<C64>::from_fn(n, 1, |_, _| C64::new(1.0 / n as f64, 0.0));
        let mut est = 0.0;
        for it in 0..5 {
            let y = lu.solve(&x);
            est = (0..n).map(|i| y[(i, 0)].norm()).sum::<f64>();
            let xi = Mat::<C64>::from_fn(n, 1, |i, _| {
                let yi = y[(i, 0)];
                if yi.norm() > 0.0 {
                    yi / yi.norm()
                } else {
                    C64::new(1.0, 0.0)
                }
            });
            let z = lu.solve_adjoint(&xi);
            let (jmax, zmax) =
                (0..n)
                    .map(|i| (i, z[(i, 0)].norm()))
                    .fold((0, -1.0), |acc, t| if t.1 > acc.1 { t } else { acc });
            let ztx: f64 = (0..n).map(|i| (z[(i, 0)].conj() * x[(i, 0)]).re).sum();
            if it > 0 && zmax <= ztx {
                break;
            }
            x = Mat::from_fn(n, 1, |i, _| C64::new(if i == jmax { 1.0 } else { 0.0 }, 0.0));
        }
        let kappa = norm_1(&v) * est;

        let row_major = |x: &Mat<C64>| {
            let mut out = Vec::with_capacity(x.nrows() * x.ncols());
            for i in 0..x.nrows() {
                for j in 0..x.ncols() {
                    out.push(x[(i, j)]);
                }
            }
            out
        };
        let ok = kappa.is_finite()
            && e.iter().chain(&beta).all(|v| v.is_finite())
            && btm.norm_max().is_finite()
            && ctm.norm_max().is_finite();
        ok.then(|| ModalForm {
            n,
            m,
            p,
            lambda,
            bt: row_major(&btm),
            ct: row_major(&ctm),
            d: (0..p)
                .flat_map(|i| (0..m).map(move |j| (i, j)))
                .map(|(i, j)| d[(i, j)])
                .collect(),
            e,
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
        for i in 0..n {
            let w = (s - self.lambda[i]).inv();
            for j in 0..m {
                let y = self.bt[i * m + j] * w;
                rho[j] += self.e[i] * cabs1(y);
                for k in 0..p {
                    let t = self.ct[k * n + i] * y;
                    out[k * m + j] += t;
                    sum_abs[k * m + j] += cabs1(t);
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
