//! Modal frequency response: `G(s) = C̃ (sI − Λ)⁻¹ B̃ + D` with `A = V Λ V⁻¹` (complex
//! eigendecomposition of the balanced A by faer's `Mat::eigen`), `B̃ = V⁻¹ B`, `C̃ = C V`:
//! after the O(n³) decomposition, O(n·m·p) per frequency instead of the Hessenberg path's O(n²·m).
//!
//! Trust, per frequency, by a rigorous backward-error bound: with the measured eigenvector
//! residuals `e_i = ‖A v_i − λ_i v_i‖₂` and the measured error of forming B̃,
//! `β_j = ‖V B̃_j − b_j‖₂`, the modal solution `x = V y`, `y = (sI − Λ)⁻¹ B̃_j` satisfies
//! `(sI − A) x = b_j + (V B̃_j − b_j) − E y` with `‖E y‖ ≤ Σ_i e_i |y_i|`, so its normwise
//! backward error is at most `η_j(s) = (β_j + Σ_i e_i |y_i|) / ‖b_j‖₂` — computable in O(n)
//! per input beside the O(n·m·p) evaluation. A point whose bound exceeds the threshold goes to
//! the Hessenberg path (which has its own check and the dense fallback).
//!
//! The path is chosen per system by the eigenvector condition number: `κ₁(V) = ‖V‖₁‖V⁻¹‖₁`
//! (‖V⁻¹‖₁ by Hager's estimator on the LU factors) above [`MODAL_MAX_COND`] means the bound
//! would fail nearly everywhere (a Jordan-like block, say), and the Hessenberg path is used.

use super::C64;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Largest eigenvector condition number κ₁(V) for which the modal path is tried.
pub const MODAL_MAX_COND: f64 = 1e6;

/// Backward-error bound up to which a modal point is accepted. Looser than the Hessenberg
/// path's 1e4·ε because the bound is a worst case (triangle inequality over all modes), not a
/// measured residual; at 1e-10 a point with condition number κ(sI − A) carries ≥ 10 − log₁₀ κ
/// correct digits.
pub const MODAL_BACKWARD_ERROR_TOL: f64 = 1e-10;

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
        let ac: Mat<C64> = Mat::from_fn(n, n, |i, j| C64::new(a[(i, j)], 0.0));
        let av = &ac * &v;
        let e: Vec<f64> = (0..n)
            .map(|j| {
                (0..n)
                    .map(|i| (av[(i, j)] - v[(i, j)] * lambda[j]).norm_sqr())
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

    /// G(s) into `out` (p×m row-major); returns the backward-error bound (max over inputs).
    /// `acc` is scratch of length ≥ m.
    pub fn eval(&self, s: C64, out: &mut [C64], acc: &mut Vec<f64>) -> f64 {
        let (n, m, p) = (self.n, self.m, self.p);
        for (o, &d) in out.iter_mut().zip(&self.d) {
            *o = C64::new(d, 0.0);
        }
        acc.clear();
        acc.resize(m, 0.0);
        for i in 0..n {
            let w = (s - self.lambda[i]).inv();
            for j in 0..m {
                let y = self.bt[i * m + j] * w;
                acc[j] += self.e[i] * y.norm();
                for k in 0..p {
                    out[k * m + j] += self.ct[k * n + i] * y;
                }
            }
        }
        let mut bound: f64 = 0.0;
        for j in 0..m {
            if self.bnorm[j] > 0.0 {
                bound = bound.max((self.beta[j] + acc[j]) / self.bnorm[j]);
            }
        }
        if bound.is_finite() && out.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            bound
        } else {
            f64::INFINITY
        }
    }
}
