//! Frequency response G(iω) = C (iωI − A)⁻¹ B + D at many frequencies.
//!
//! Method (Laub 1981, "Efficient multivariable frequency response computations"): balance A
//! exactly by powers of two ([`super::balance`]), reduce it once to Hessenberg form A = Q H Qᵀ
//! ([`super::hessenberg`]), transform B̃ = Qᵀ B, C̃ = C Q, then for each frequency solve the
//! Hessenberg system (iωI − H) X = B̃ by Gaussian elimination with adjacent-row pivoting in
//! O(n²·m) operations instead of O(n³) for a dense LU.
//!
//! Accuracy check: for every frequency the normwise backward error
//! ‖(iωI − H)X − B̃‖∞ / (‖iωI − H‖∞‖X‖∞ + ‖B̃‖∞) is computed (another O(n²·m); entries measured
//! by |Re| + |Im|, LAPACK's CABS1, which avoids `hypot` and changes the bound by ≤ 2); where it exceeds
//! [`BACKWARD_ERROR_TOL`] the point is recomputed by a dense complex LU of (iωI − A) with faer
//! and counted in [`FreqResponse::fallbacks`].
//!
//! Modal path ([`super::modal_response`]): where enough frequencies are asked for (N·m ≥ n)
//! and the eigenvectors of A are well conditioned (κ₁(V) ≤
//! [`super::modal_response::MODAL_MAX_COND`]), one complex eigendecomposition replaces the
//! Hessenberg solves and each point costs O(n·m·p); a point whose backward-error bound exceeds
//! [`super::modal_response::MODAL_BACKWARD_ERROR_TOL`] or whose estimated forward error (the
//! cancellation in the modal sum) exceeds [`super::modal_response::MODAL_FORWARD_ERROR_TOL`]
//! is re-solved in the state coordinates ([`super::modal_refine`]: `x = V y`, iterative
//! refinement against sI − A itself, accepted on a measured componentwise backward error
//! ≤ √(n+2)·ε and counted in [`FreqResponse::rescued_points`]; only the inputs of a point that
//! fail their own modal bounds, the failing ones of a chunk together), and only where that does
//! not converge on the Hessenberg path (then, if need be, densely). Both forms are built lazily, on first use: on the issue-12 systems the Hessenberg
//! form is no longer needed at all.

use super::balance::balance_in_place;
use super::hessenberg::hessenberg;
use super::modal_refine::{rescue, StateSystem};
use super::modal_response::{ModalForm, ModalScratch, MODAL_FORWARD_ERROR_TOL, MODAL_MAX_COND};
use super::state_space::StateSpace;
use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;
use std::sync::OnceLock;

/// Backward-error threshold above which a frequency point is recomputed by dense LU.
/// Gaussian elimination with partial pivoting is backward stable with a growth factor that is
/// small in practice; a backward error 10⁴ times the unit round-off signals trouble.
pub const BACKWARD_ERROR_TOL: f64 = 1e4 * f64::EPSILON;

/// Largest accepted lower bound of the condition number of (iωI − A), ‖M‖‖X‖/‖B‖. Beyond
/// 1/(100 ε) a solution has no guaranteed correct digit: the frequency is on (or within
/// rounding of) a pole, and an error is returned instead of a meaningless huge number.
pub const CONDITION_LIMIT: f64 = 1.0 / (100.0 * f64::EPSILON);

/// `|Re z| + |Im z|` (LAPACK's CABS1): within √2 of |z| and free of `hypot`, for pivot choices
/// and the ∞-norm estimates of the backward-error check (the norms there are then measured in
/// the 1-norm of ℝ² per entry, which changes the bound by at most a factor 2).
#[inline]
fn cabs1(z: Complex64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// Which algorithm computed a frequency response point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreqResponseMethod {
    /// Hessenberg-reduced O(n²) solve.
    Hessenberg,
    /// Dense complex LU, O(n³).
    Dense,
}

/// Which fast path an evaluator uses ([`FreqResponseEvaluator::with_path`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreqResponsePath {
    /// Modal where it pays and the eigenvectors are well conditioned, else Hessenberg.
    Auto,
    /// Always the Hessenberg solve (with the dense fallback).
    Hessenberg,
    /// The modal path whenever the eigendecomposition exists, whatever κ(V) (each point still
    /// checked by its backward-error bound, with the Hessenberg and dense fallbacks).
    Modal,
}

/// Frequency response of a p×m system at a list of frequencies.
#[derive(Debug, Clone)]
pub struct FreqResponse {
    /// Frequencies, Hz, in the order requested.
    pub freqs_hz: Vec<f64>,
    /// Number of outputs p.
    pub n_outputs: usize,
    /// Number of inputs m.
    pub n_inputs: usize,
    /// Values, row-major per frequency: `values[k·p·m + i·m + j]` = G_ij(i·2π·f_k).
    pub values: Vec<Complex64>,
    /// Number of points that failed the backward-error check and were recomputed densely.
    pub fallbacks: usize,
    /// Number of points accepted on the modal path by its checks.
    pub modal_points: usize,
    /// Number of points that failed the modal checks and were accepted in the state
    /// coordinates instead (measured backward error, [`super::modal_refine`]: the inputs that
    /// failed re-solved there, the others with their checked modal values); the rest of the
    /// points are Hessenberg or dense ones.
    pub rescued_points: usize,
    /// Largest backward error of the accepted fast-path solutions (measured on the Hessenberg
    /// path, the right-hand-side backward-error bound on the modal path).
    pub max_backward_error: f64,
}

impl FreqResponse {
    /// G_ij at frequency index k.
    pub fn get(&self, k: usize, output: usize, input: usize) -> Complex64 {
        self.values[(k * self.n_outputs + output) * self.n_inputs + input]
    }

    /// The response of one output to one input at all frequencies.
    pub fn series(&self, output: usize, input: usize) -> Vec<Complex64> {
        (0..self.freqs_hz.len())
            .map(|k| self.get(k, output, input))
            .collect()
    }
}

/// One chunk's values and counts.
#[derive(Debug, Default)]
struct ChunkOut {
    values: Vec<Complex64>,
    fallbacks: usize,
    max_berr: f64,
    modal_points: usize,
    rescued_points: usize,
}

/// The Hessenberg form of a balanced system, row-major.
#[derive(Debug, Clone)]
struct HessForm {
    /// H (n×n).
    h: Vec<f64>,
    /// B̃ = Qᵀ D⁻¹ B (n×m).
    bt: Vec<f64>,
    /// C̃ = C D Q (p×n).
    ct: Vec<f64>,
}

fn row_major(x: &Mat<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(x.nrows() * x.ncols());
    for i in 0..x.nrows() {
        for j in 0..x.ncols() {
            v.push(x[(i, j)]);
        }
    }
    v
}

/// A system prepared for frequency responses at any set of frequencies: balanced once; its
/// Hessenberg and modal forms are computed on first need and reused.
#[derive(Debug, Clone)]
pub struct FreqResponseEvaluator {
    n: usize,
    m: usize,
    p: usize,
    /// Balanced A, B, C (D A D⁻¹, D⁻¹ B, C D).
    a_bal: Mat<f64>,
    b_bal: Mat<f64>,
    c_bal: Mat<f64>,
    d: Vec<f64>,
    /// Σ_l |a_il| per row of the balanced A (for ‖sI − A‖∞ of the rescued modal points).
    row_abs: Vec<f64>,
    /// |A| of the balanced A entry by entry, built on the first rescue of failing modal points.
    abs_a: OnceLock<Mat<f64>>,
    hess: OnceLock<HessForm>,
    modal: OnceLock<Option<ModalForm>>,
    /// The original system, for the dense fallback.
    sys: StateSpace,
    /// Backward-error threshold for accepting the Hessenberg solution.
    tol: f64,
    /// Threshold of the estimated relative forward error for accepting a modal point.
    modal_tol: f64,
    path: FreqResponsePath,
}

impl FreqResponseEvaluator {
    /// Balance `sys` (O(n²)); the O(n³) reductions follow on first use.
    pub fn new(sys: &StateSpace) -> Self {
        let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
        let mut a = sys.a.clone();
        let scale = balance_in_place(&mut a);
        let b_bal = Mat::from_fn(n, m, |i, j| sys.b[(i, j)] / scale[i]);
        let c_bal = Mat::from_fn(p, n, |i, j| sys.c[(i, j)] * scale[j]);
        let row_abs = (0..n).map(|i| (0..n).map(|j| a[(i, j)].abs()).sum()).collect();
        FreqResponseEvaluator {
            n,
            m,
            p,
            a_bal: a,
            b_bal,
            c_bal,
            d: row_major(&sys.d),
            row_abs,
            abs_a: OnceLock::new(),
            hess: OnceLock::new(),
            modal: OnceLock::new(),
            sys: sys.clone(),
            tol: BACKWARD_ERROR_TOL,
            modal_tol: MODAL_FORWARD_ERROR_TOL,
            path: FreqResponsePath::Auto,
        }
    }

    /// Use another backward-error threshold (default [`BACKWARD_ERROR_TOL`]); `0.0` sends every
    /// point to the dense fallback, `f64::INFINITY` never does. `0.0` also turns the modal
    /// path off (every point is then a dense one); otherwise the modal path keeps its own
    /// forward-error threshold.
    pub fn with_backward_error_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self.modal_tol = if tol == 0.0 { -1.0 } else { MODAL_FORWARD_ERROR_TOL };
        self
    }

    /// Use another threshold of the estimated relative forward error of modal points (default
    /// [`MODAL_FORWARD_ERROR_TOL`]).
    pub fn with_modal_tol(mut self, tol: f64) -> Self {
        self.modal_tol = tol;
        self
    }

    /// Choose the fast path (default [`FreqResponsePath::Auto`]).
    pub fn with_path(mut self, path: FreqResponsePath) -> Self {
        self.path = path;
        self
    }

    fn hess(&self) -> &HessForm {
        self.hess.get_or_init(|| {
            let hs = hessenberg(&self.a_bal);
            HessForm {
                h: row_major(&hs.h),
                bt: row_major(&(hs.q.transpose() * &self.b_bal)),
                ct: row_major(&(&self.c_bal * &hs.q)),
            }
        })
    }

    /// The modal form, if the eigendecomposition exists (computed on first call).
    pub fn modal_form(&self) -> Option<&ModalForm> {
        self.modal
            .get_or_init(|| {
                let d = Mat::from_fn(self.p, self.m, |i, j| self.d[i * self.m + j]);
                ModalForm::new(&self.a_bal, &self.b_bal, &self.c_bal, &d)
            })
            .as_ref()
    }

    /// The modal form if this evaluation should use it: N·m ≥ n (the decomposition pays for
    /// itself against N Hessenberg solves) and κ₁(V) ≤ [`MODAL_MAX_COND`], or forced.
    fn modal_for(&self, n_points: usize) -> Option<&ModalForm> {
        match self.path {
            FreqResponsePath::Hessenberg => None,
            FreqResponsePath::Modal => self.modal_form(),
            FreqResponsePath::Auto => {
                if n_points * self.m.max(1) < self.n {
                    return None;
                }
                self.modal_form().filter(|f| f.kappa <= MODAL_MAX_COND)
            }
        }
    }

    /// G(s) at one complex frequency by the Hessenberg solve; returns the p×m values
    /// (row-major) and the backward error of the solve. `work` is scratch of any length.
    fn eval_hessenberg(&self, s: Complex64, work: &mut Vec<Complex64>) -> (Vec<Complex64>, f64) {
        let (n, m, p) = (self.n, self.m, self.p);
        let hf = self.hess();
        let zero = Complex64::new(0.0, 0.0);
        // work = [M (n×n) | X (n×m)] row-major, M = sI − H
        work.clear();
        work.resize(n * n + n * m, zero);
        let (mm, x) = work.split_at_mut(n * n);
        let mut norm_m: f64 = 0.0;
        for i in 0..n {
            let lo = i.saturating_sub(1);
            let mut row = 0.0;
            for j in lo..n {
                let hij = hf.h[i * n + j];
                let v = if i == j {
                    s - hij
                } else {
                    Complex64::new(-hij, 0.0)
                };
                mm[i * n + j] = v;
                row += cabs1(v);
            }
            norm_m = norm_m.max(row);
            for j in 0..m {
                x[i * m + j] = Complex64::new(hf.bt[i * m + j], 0.0);
            }
        }
        // Elimination: only row k+1 has an entry in column k below the diagonal.
        for k in 0..n.saturating_sub(1) {
            let (piv, sub) = (mm[k * n + k], mm[(k + 1) * n + k]);
            if cabs1(sub) > cabs1(piv) {
                for j in k..n {
                    mm.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..m {
                    x.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = mm[k * n + k];
            if piv == zero {
                continue;
            }
            let l = mm[(k + 1) * n + k] / piv;
            mm[(k + 1) * n + k] = zero;
            for j in (k + 1)..n {
                let t = mm[k * n + j];
                mm[(k + 1) * n + j] -= l * t;
            }
            for j in 0..m {
                let t = x[k * m + j];
                x[(k + 1) * m + j] -= l * t;
            }
        }
        // Back substitution on the upper triangle.
        for i in (0..n).rev() {
            let piv = mm[i * n + i];
            for j in 0..m {
                let mut acc = x[i * m + j];
                for l in (i + 1)..n {
                    acc -= mm[i * n + l] * x[l * m + j];
                }
                x[i * m + j] = acc / piv;
            }
        }
        // Backward error against the unfactored Hessenberg matrix.
        let mut res: f64 = 0.0;
        let mut norm_x: f64 = 0.0;
        let mut norm_b: f64 = 0.0;
        // (sI − H) x − b̃ from H itself (row i: s·x_i − Σ_l h_il x_l − b̃_i), not from a copy
        // of the unfactored matrix.
        for i in 0..n {
            let lo = i.saturating_sub(1);
            let hrow = &hf.h[i * n..(i + 1) * n];
            for j in 0..m {
                let mut r = s * x[i * m + j] - Complex64::new(hf.bt[i * m + j], 0.0);
                for l in lo..n {
                    r -= x[l * m + j] * hrow[l];
                }
                res = res.max(cabs1(r));
                norm_b = norm_b.max(hf.bt[i * m + j].abs());
            }
            let rowx: f64 = (0..m).map(|j| cabs1(x[i * m + j])).sum();
            norm_x = norm_x.max(rowx);
        }
        let denom = norm_m * norm_x + norm_b;
        let berr = if denom > 0.0 { res / denom } else { 0.0 };
        let mut berr = if berr.is_finite() { berr } else { f64::INFINITY };
        if norm_b > 0.0 && norm_m * norm_x / norm_b > CONDITION_LIMIT {
            berr = f64::INFINITY; // too close to a pole: let the dense path decide and report
        }
        // G = C̃ X + D
        let mut g = vec![zero; p * m];
        for i in 0..p {
            for j in 0..m {
                let mut acc = Complex64::new(self.d[i * m + j], 0.0);
                for l in 0..n {
                    acc += hf.ct[i * n + l] * x[l * m + j];
                }
                g[i * m + j] = acc;
            }
        }
        (g, berr)
    }

    /// G(s) into `dst` by the Hessenberg solve, or densely where its backward error is too
    /// large (counted in `c`).
    fn eval_slow(
        &self,
        s: Complex64,
        dst: &mut [Complex64],
        work: &mut Vec<Complex64>,
        c: &mut ChunkOut,
    ) -> Result<()> {
        let (g, berr) = self.eval_hessenberg(s, work);
        if berr <= self.tol && g.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
            c.max_berr = c.max_berr.max(berr);
            dst.copy_from_slice(&g);
        } else {
            c.fallbacks += 1;
            let gd = eval_dense(&self.sys, s)?;
            for i in 0..self.p {
                for j in 0..self.m {
                    dst[i * self.m + j] = gd[(i, j)];
                }
            }
        }
        Ok(())
    }

    /// Frequency response at `freqs_hz` (Hz). Runs in parallel over frequencies.
    pub fn eval_hz(&self, freqs_hz: &[f64]) -> Result<FreqResponse> {
        if let Some(f) = freqs_hz.iter().find(|f| !f.is_finite()) {
            return Err(Error::invalid("frequency", format!("{f} Hz is not finite")));
        }
        let pm = self.p * self.m;
        let chunk = 64;
        let modal = self.modal_for(freqs_hz.len());
        let one_chunk = |fs: &[f64]| -> Result<ChunkOut> {
            let mut work = Vec::new();
            let mut scratch = ModalScratch::default();
            let mut gm = vec![Complex64::new(0.0, 0.0); pm];
            let mut out = vec![Complex64::new(0.0, 0.0); fs.len() * pm];
            let mut c = ChunkOut::default();
            // Points (index in fs) that failed the modal checks, with their failing input
            // columns (a range of `cols`) and the largest backward bound of the columns that
            // passed: the failing columns of the chunk are rescued together in the state
            // coordinates (super::modal_refine), the points where that fails go to the
            // Hessenberg path.
            let mut failed: Vec<(usize, std::ops::Range<usize>, f64)> = Vec::new();
            let mut cols: Vec<(Complex64, usize)> = Vec::new();
            for (k, &f) in fs.iter().enumerate() {
                let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
                if let Some(mf) = modal {
                    let bound = mf.eval(s, &mut gm, &mut scratch);
                    if bound.accepted(self.modal_tol) {
                        c.max_berr = c.max_berr.max(bound.backward);
                        c.modal_points += 1;
                        out[k * pm..(k + 1) * pm].copy_from_slice(&gm);
                        continue;
                    }
                    if self.tol > 0.0 {
                        // Each input is its own solve: the columns that pass keep their modal
                        // values, only the others are rescued.
                        out[k * pm..(k + 1) * pm].copy_from_slice(&gm);
                        let first = cols.len();
                        let mut passed_berr: f64 = 0.0;
                        for j in 0..self.m {
                            let b = scratch.input_bounds(j);
                            if b.accepted(self.modal_tol) {
                                passed_berr = passed_berr.max(b.backward);
                            } else {
                                cols.push((s, j));
                            }
                        }
                        failed.push((k, first..cols.len(), passed_berr));
                        continue;
                    }
                }
                self.eval_slow(s, &mut out[k * pm..(k + 1) * pm], &mut work, &mut c)?;
            }
            if let (Some(mf), false) = (modal, failed.is_empty()) {
                let sys = StateSystem {
                    a: self.a_bal.as_ref(),
                    b: self.b_bal.as_ref(),
                    c: self.c_bal.as_ref(),
                    d: &self.d,
                    row_abs: &self.row_abs,
                    abs_a: self
                        .abs_a
                        .get_or_init(|| Mat::from_fn(self.n, self.n, |i, j| self.a_bal[(i, j)].abs()))
                        .as_ref(),
                    tol: self.tol,
                };
                let rescued = rescue(mf, &sys, &cols);
                for (k, range, passed_berr) in failed {
                    let dst = &mut out[k * pm..(k + 1) * pm];
                    let got = &rescued[range.clone()];
                    if !range.is_empty() && got.iter().all(Option::is_some) {
                        let mut berr = passed_berr;
                        for (&(_, j), r) in cols[range].iter().zip(got.iter().flatten()) {
                            berr = berr.max(r.backward);
                            for (i, &g) in r.g.iter().enumerate() {
                                dst[i * self.m + j] = g;
                            }
                        }
                        c.max_berr = c.max_berr.max(berr);
                        c.rescued_points += 1;
                    } else {
                        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * fs[k]);
                        self.eval_slow(s, dst, &mut work, &mut c)?;
                    }
                }
            }
            c.values = out;
            Ok(c)
        };
        // One chunk (a single point while refining a crossing, say) runs on this thread: rayon's
        // dispatch would cost more than the solve.
        let parts: Vec<Result<ChunkOut>> = if freqs_hz.len() <= chunk {
            vec![one_chunk(freqs_hz)]
        } else {
            freqs_hz.par_chunks(chunk).map(one_chunk).collect()
        };
        let mut values = Vec::with_capacity(freqs_hz.len() * pm);
        let (mut fallbacks, mut modal_points, mut rescued_points) = (0, 0, 0);
        let mut max_backward_error: f64 = 0.0;
        for part in parts {
            let part = part?;
            values.extend(part.values);
            fallbacks += part.fallbacks;
            modal_points += part.modal_points;
            rescued_points += part.rescued_points;
            max_backward_error = max_backward_error.max(part.max_berr);
        }
        Ok(FreqResponse {
            freqs_hz: freqs_hz.to_vec(),
            n_outputs: self.p,
            n_inputs: self.m,
            values,
            fallbacks,
            modal_points,
            rescued_points,
            max_backward_error,
        })
    }
}

/// `n` log-spaced frequencies from `fmin_hz` to `fmax_hz` inclusive.
pub fn log_space_hz(fmin_hz: f64, fmax_hz: f64, n: usize) -> Result<Vec<f64>> {
    for (name, v) in [("fmin_hz", fmin_hz), ("fmax_hz", fmax_hz)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::out_of_range(name, v, "must be finite and > 0 Hz"));
        }
    }
    if fmax_hz <= fmin_hz {
        return Err(Error::invalid(
            "fmax_hz",
            format!("{fmax_hz} Hz must exceed fmin_hz = {fmin_hz} Hz"),
        ));
    }
    if !(2..=crate::limits::MAX_FREQ_POINTS).contains(&n) {
        return Err(Error::invalid(
            "points",
            format!("{n}: must be 2…{}", crate::limits::MAX_FREQ_POINTS),
        ));
    }
    let r = (fmax_hz / fmin_hz).ln();
    Ok((0..n)
        .map(|k| {
            if k == n - 1 {
                fmax_hz
            } else {
                fmin_hz * (r * k as f64 / (n - 1) as f64).exp()
            }
        })
        .collect())
}

impl StateSpace {
    /// Frequency response at `freqs_hz` (Hz): modal or Hessenberg path, with the checks and the
    /// dense fallback of [`FreqResponseEvaluator`].
    pub fn freq_response(&self, freqs_hz: &[f64]) -> Result<FreqResponse> {
        FreqResponseEvaluator::new(self).eval_hz(freqs_hz)
    }
}

/// G(s) by a dense complex LU of (sI − A). Fails where sI − A is singular (s is a pole).
///
/// The state coordinates are balanced first (exact power-of-two similarity, [`super::balance`]),
/// so that the conditioning test measures the problem, not the units of the states (metres
/// beside pascals would otherwise make a well-posed solve look singular).
pub fn eval_dense(sys: &StateSpace, s: Complex64) -> Result<Mat<Complex64>> {
    eval_dense_par(sys, s, faer::get_global_parallelism())
}

/// [`eval_dense`] with faer's parallelism given explicitly (sweeps pass `Par::Seq`).
pub fn eval_dense_par(sys: &StateSpace, s: Complex64, par: faer::Par) -> Result<Mat<Complex64>> {
    let n = sys.n_states();
    let mut ab = sys.a.clone();
    let t = super::balance::balance_in_place(&mut ab);
    let m_mat = Mat::<Complex64>::from_fn(n, n, |i, j| {
        let a = Complex64::new(-ab[(i, j)], 0.0);
        if i == j {
            a + s
        } else {
            a
        }
    });
    let rhs = Mat::<Complex64>::from_fn(n, sys.n_inputs(), |i, j| {
        Complex64::new(sys.b[(i, j)] / t[i], 0.0)
    });
    let x = super::dense::lu_solve(m_mat.as_ref(), rhs.as_ref(), par);
    let (nm, nx, nb) = (cnorm_inf(&m_mat), cnorm_inf(&x), cnorm_inf(&rhs));
    if !(nx.is_finite()) || (nb > 0.0 && nm * nx / nb > CONDITION_LIMIT) {
        return Err(Error::numerical(
            "frequency response",
            format!(
                "sI − A is singular to working precision at s = {s} (ω = {:.6} rad/s is a pole of the system)",
                s.im
            ),
        ));
    }
    let c = Mat::<Complex64>::from_fn(sys.n_outputs(), n, |i, j| {
        Complex64::new(sys.c[(i, j)] * t[j], 0.0)
    });
    let mut g = &c * &x;
    for i in 0..sys.n_outputs() {
        for j in 0..sys.n_inputs() {
            g[(i, j)] += Complex64::new(sys.d[(i, j)], 0.0);
        }
    }
    for j in 0..g.ncols() {
        for i in 0..g.nrows() {
            if !(g[(i, j)].re.is_finite() && g[(i, j)].im.is_finite()) {
                return Err(Error::numerical(
                    "frequency response",
                    format!("sI − A is singular at s = {s} (a pole on the imaginary axis)"),
                ));
            }
        }
    }
    Ok(g)
}

/// Infinity norm (max row sum of moduli) of a complex matrix.
fn cnorm_inf(m: &Mat<Complex64>) -> f64 {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)].norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solve the real system A X = B by LU with partial pivoting; `None` if A is singular
/// (non-finite result or relative residual above 1e-8).
pub fn solve_dense_real(a: &Mat<f64>, b: &Mat<f64>) -> Option<Mat<f64>> {
    solve_dense_real_par(a, b, faer::get_global_parallelism())
}

/// [`solve_dense_real`] with faer's parallelism given explicitly (the sweeps pass `Par::Seq`).
pub fn solve_dense_real_par(a: &Mat<f64>, b: &Mat<f64>, par: faer::Par) -> Option<Mat<f64>> {
    if a.nrows() == 0 {
        return Some(b.clone());
    }
    let x = super::dense::lu_solve(a.as_ref(), b.as_ref(), par);
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            if !x[(i, j)].is_finite() {
                return None;
            }
        }
    }
    let r = a * &x - b;
    let nr = r.norm_max();
    let scale = a.norm_max() * x.norm_max() + b.norm_max();
    if scale > 0.0 && nr / scale > 1e-8 {
        return None;
    }
    Some(x)
}

/// Unwrap a sequence of phases (degrees) so that consecutive values differ by less than 180°.
pub fn unwrap_deg(phases_deg: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(phases_deg.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for &p in phases_deg {
        if let Some(q) = prev {
            let mut d = p + offset - q;
            while d > 180.0 {
                offset -= 360.0;
                d -= 360.0;
            }
            while d < -180.0 {
                offset += 360.0;
                d += 360.0;
            }
        }
        let v = p + offset;
        out.push(v);
        prev = Some(v);
    }
    out
}

/// Phase in degrees, continuous in frequency and anchored at the low-frequency end.
///
/// `eval` returns the complex response at a slice of frequencies (Hz). The phase at every
/// requested frequency is found by tracking along a dense logarithmic path from `anchor_hz`
/// (a frequency low enough that the phase is that of the DC gain) through all requested
/// frequencies in increasing order, so the branch is right even for a sparse or unsorted list.
/// The path is limited to [`PHASE_PATH_MAX`] points (2 % steps: 1e-9…1e12 Hz takes ~2,500).
pub fn tracked_phase_deg(
    freqs_hz: &[f64],
    anchor_hz: f64,
    eval: impl Fn(&[f64]) -> Result<Vec<Complex64>>,
) -> Result<Vec<f64>> {
    if freqs_hz.is_empty() {
        return Ok(Vec::new());
    }
    let mut order: Vec<usize> = (0..freqs_hz.len()).collect();
    order.sort_by(|&a, &b| {
        freqs_hz[a]
            .partial_cmp(&freqs_hz[b])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    // Path: anchor → f_sorted[0] → … with ≤ 2 % ratio steps, marking the requested points.
    let mut path = Vec::new();
    let mut marks = Vec::with_capacity(order.len());
    let mut last = anchor_hz.min(freqs_hz[order[0]]).max(1e-300);
    path.push(last);
    for &k in &order {
        let f = freqs_hz[k];
        if !(f.is_finite() && f > 0.0) {
            return Err(Error::out_of_range("frequency", f, "must be finite and > 0 Hz"));
        }
        if f > last {
            // ln f − ln last, not ln(f / last): the ratio of 1e308 and 1e-300 overflows.
            let span = f.ln() - last.ln();
            let steps_f = (span / 0.02f64.ln_1p()).ceil();
            if path.len() as f64 + steps_f > PHASE_PATH_MAX as f64 {
                return Err(Error::invalid(
                    "frequencies",
                    format!(
                        "tracking the phase from {} Hz to {} Hz needs more than {PHASE_PATH_MAX} points; \
                         use frequencies within 1e-9…1e12 Hz",
                        crate::error::fmt_value(last),
                        crate::error::fmt_value(f)
                    ),
                ));
            }
            let steps = steps_f as usize;
            for s in 1..steps {
                path.push(last * (span * s as f64 / steps as f64).exp());
            }
            path.push(f);
            last = f;
        } else if path.last() != Some(&f) {
            path.push(f);
        }
        marks.push(path.len() - 1);
    }
    let vals = eval(&path)?;
    let raw: Vec<f64> = vals.iter().map(|v| v.arg().to_degrees()).collect();
    let unwrapped = unwrap_deg(&raw);
    let mut out = vec![0.0; freqs_hz.len()];
    for (i, &k) in order.iter().enumerate() {
        out[k] = unwrapped[marks[i]];
    }
    Ok(out)
}

/// Largest number of points on the phase-tracking path of [`tracked_phase_deg`].
pub const PHASE_PATH_MAX: usize = 4_000_000;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::modal_response::ModalBounds;

    fn random_system(n: usize, m: usize, p: usize, seed: u64) -> StateSpace {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(seed);
        let mut rnd = || rng.uniform() - 0.5;
        let mut a = Mat::from_fn(n, n, |_, _| rnd());
        for i in 0..n {
            a[(i, i)] -= 2.0; // keep it away from the imaginary axis
        }
        let b = Mat::from_fn(n, m, |_, _| rnd());
        let c = Mat::from_fn(p, n, |_, _| rnd());
        let d = Mat::from_fn(p, m, |_, _| rnd());
        StateSpace::new(a, b, c, d).unwrap()
    }

    #[test]
    fn hessenberg_path_equals_dense_solve() {
        let sys = random_system(30, 2, 3, 7);
        let freqs: Vec<f64> = (0..50).map(|k| 0.01 * 1.2f64.powi(k)).collect();
        let fr = sys.freq_response(&freqs).unwrap();
        assert_eq!(fr.fallbacks, 0);
        for (k, &f) in freqs.iter().enumerate() {
            let g = eval_dense(&sys, Complex64::new(0.0, 2.0 * std::f64::consts::PI * f)).unwrap();
            for i in 0..3 {
                for j in 0..2 {
                    let rel = (fr.get(k, i, j) - g[(i, j)]).norm() / g[(i, j)].norm().max(1e-300);
                    assert!(rel < 1e-11, "f = {f}: rel = {rel}");
                }
            }
        }
    }

    #[test]
    fn pole_on_axis_is_an_error_not_garbage() {
        // Undamped oscillator at 1 Hz, evaluated at exactly 1 Hz.
        let w = 2.0 * std::f64::consts::PI;
        let sys = StateSpace::new(
            faer::mat![[0.0, 1.0], [-w * w, 0.0]],
            faer::mat![[0.0], [1.0]],
            faer::mat![[1.0, 0.0]],
            faer::mat![[0.0]],
        )
        .unwrap();
        let r = sys.freq_response(&[1.0]);
        assert!(r.is_err(), "{r:?}");
    }

    #[test]
    fn dense_fallback_is_taken_and_agrees() {
        let sys = random_system(12, 1, 2, 3);
        let freqs: Vec<f64> = (0..20).map(|k| 0.05 * 1.5f64.powi(k)).collect();
        let fast = FreqResponseEvaluator::new(&sys).eval_hz(&freqs).unwrap();
        let dense = FreqResponseEvaluator::new(&sys)
            .with_backward_error_tol(0.0)
            .eval_hz(&freqs)
            .unwrap();
        assert_eq!(fast.fallbacks, 0);
        assert_eq!(dense.fallbacks, freqs.len());
        for (a, b) in fast.values.iter().zip(&dense.values) {
            assert!((a - b).norm() < 1e-11 * b.norm());
        }
    }

    #[test]
    fn modal_and_hessenberg_paths_agree() {
        // Two algorithms (eigendecomposition vs Hessenberg elimination) on a random 40-state
        // 2×3 system; 1e-10 relative: each is backward stable to ≤ 1e-10 (modal bound) and the
        // points are ≥ 1 away from the poles (|A| entries ≤ 0.5, diagonal −2), κ(sI − A) ≲ 10.
        let sys = random_system(40, 2, 3, 21);
        let freqs: Vec<f64> = (0..300).map(|k| 0.001 * 1.05f64.powi(k)).collect();
        let modal = FreqResponseEvaluator::new(&sys)
            .with_path(FreqResponsePath::Modal)
            .eval_hz(&freqs)
            .unwrap();
        let hess = FreqResponseEvaluator::new(&sys)
            .with_path(FreqResponsePath::Hessenberg)
            .eval_hz(&freqs)
            .unwrap();
        let auto = sys.freq_response(&freqs).unwrap();
        assert_eq!(modal.modal_points, freqs.len());
        assert_eq!(auto.modal_points, freqs.len(), "Auto picks the modal path here");
        assert_eq!(hess.modal_points, 0);
        for (a, b) in modal.values.iter().zip(&hess.values) {
            assert!((a - b).norm() <= 1e-10 * b.norm(), "{a} vs {b}");
        }
    }

    #[test]
    fn ill_conditioned_eigenvectors_fall_back_to_hessenberg() {
        // A Jordan-like block (−1 with coupling 1 to −1 − 1e-9): the eigenvectors are parallel
        // to 1e-9, κ(V) ≈ 1e9 > MODAL_MAX_COND, so Auto takes the Hessenberg path; forcing the
        // modal path, its backward-error bound rejects the points near the double pole.
        let a = faer::mat![[-1.0, 1.0, 0.0], [0.0, -1.0 - 1e-9, 1.0], [0.0, 0.0, -3.0]];
        let sys = StateSpace::new(
            a,
            faer::mat![[0.0], [0.0], [1.0]],
            faer::mat![[1.0, 0.0, 0.0]],
            faer::mat![[0.0]],
        )
        .unwrap();
        let ev = FreqResponseEvaluator::new(&sys);
        assert!(ev.modal_form().unwrap().kappa > MODAL_MAX_COND);
        let freqs: Vec<f64> = (0..100).map(|k| 0.01 * 1.05f64.powi(k)).collect();
        let auto = ev.eval_hz(&freqs).unwrap();
        assert_eq!(auto.modal_points, 0);
        let forced = FreqResponseEvaluator::new(&sys)
            .with_path(FreqResponsePath::Modal)
            .eval_hz(&freqs)
            .unwrap();
        assert!(forced.modal_points < freqs.len(), "{}", forced.modal_points);
        // Closed form: G(s) = 1 / ((s + 1)(s + 1 + 1e-9)(s + 3)); 1e-12 relative (Hessenberg path,
        // κ(sI − A) ≤ ~10 here).
        for (k, &f) in freqs.iter().enumerate() {
            let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let g = 1.0 / ((s + 1.0) * (s + 1.0 + 1e-9) * (s + 3.0));
            for fr in [&auto, &forced] {
                assert!((fr.values[k] - g).norm() < 1e-12 * g.norm(), "f = {f}");
            }
        }
    }

    /// The issue-12 distribution: `A = randn(n,n) − 1.5·√n·I`, `B = randn(n,2)`, `C = randn(2,n)`.
    fn issue_system(n: usize, seed: u64) -> StateSpace {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(seed);
        let shift = 1.5 * (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |i, j| rng.normal() - if i == j { shift } else { 0.0 });
        let b = Mat::from_fn(n, 2, |_, _| rng.normal());
        let c = Mat::from_fn(2, n, |_, _| rng.normal());
        StateSpace::new(a, b, c, Mat::zeros(2, 2)).unwrap()
    }

    /// Largest relative difference of `fr` from a dense LU solve over the points `ks`.
    fn max_rel_vs_dense(sys: &StateSpace, fr: &FreqResponse, ks: &[usize]) -> f64 {
        let (p, m) = (sys.n_outputs(), sys.n_inputs());
        let mut worst: f64 = 0.0;
        for &k in ks {
            let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * fr.freqs_hz[k]);
            let g = eval_dense(sys, s).unwrap();
            for i in 0..p {
                for j in 0..m {
                    worst = worst.max((fr.get(k, i, j) - g[(i, j)]).norm() / g[(i, j)].norm());
                }
            }
        }
        worst
    }

    /// Indices of the points at which the modal value fails its checks.
    fn modal_failures(ev: &FreqResponseEvaluator, freqs: &[f64]) -> Vec<usize> {
        let mf = ev.modal_form().unwrap();
        let mut scratch = ModalScratch::default();
        let mut g = vec![Complex64::new(0.0, 0.0); ev.p * ev.m];
        (0..freqs.len())
            .filter(|&k| {
                let b = mf.eval(
                    Complex64::new(0.0, 2.0 * std::f64::consts::PI * freqs[k]),
                    &mut g,
                    &mut scratch,
                );
                !b.accepted(MODAL_FORWARD_ERROR_TOL)
            })
            .collect()
    }

    /// The issue's grid, logspace(0, 4, 1000) rad/s, in Hz.
    fn issue_freqs_hz() -> Vec<f64> {
        (0..1000)
            .map(|k| 10f64.powf(4.0 * k as f64 / 999.0) / (2.0 * std::f64::consts::PI))
            .collect()
    }

    #[test]
    fn rescued_modal_points_agree_with_hessenberg_and_dense() {
        // An issue-12 system (n = 200, seed 1) at logspace(0, 4, 1000) rad/s: 40 points fail the
        // modal checks (cancellation near a near-zero of an entry). Each is rescued in the
        // state coordinates (measured componentwise backward error after one refinement step),
        // none needs the Hessenberg path. Their values agree with a dense LU and with the
        // Hessenberg path to 1e-10, as the modal ones do (issue 12).
        let sys = issue_system(200, 1);
        let freqs = issue_freqs_hz();
        let ev = FreqResponseEvaluator::new(&sys);
        let failed = modal_failures(&ev, &freqs);
        let auto = ev.eval_hz(&freqs).unwrap();
        eprintln!(
            "failed {} modal {} rescued {} fallbacks {}",
            failed.len(),
            auto.modal_points,
            auto.rescued_points,
            auto.fallbacks
        );
        assert!(
            failed.len() >= 10,
            "the case exercises the rescue: {} failures",
            failed.len()
        );
        assert_eq!(auto.modal_points, freqs.len() - failed.len());
        assert_eq!(auto.rescued_points, failed.len());
        assert_eq!(auto.fallbacks, 0);
        assert!(auto.max_backward_error <= BACKWARD_ERROR_TOL);
        let hess = FreqResponseEvaluator::new(&sys)
            .with_path(FreqResponsePath::Hessenberg)
            .eval_hz(&freqs)
            .unwrap();
        for (a, b) in auto.values.iter().zip(&hess.values) {
            assert!((a - b).norm() <= 1e-10 * b.norm(), "{a} vs {b}");
        }
        let rel = max_rel_vs_dense(&sys, &auto, &failed);
        let rel_h = max_rel_vs_dense(&sys, &hess, &failed);
        eprintln!("rescued vs dense {rel:e}, hessenberg vs dense {rel_h:e}");
        assert!(rel <= 1e-10, "rescued vs dense: {rel:e}");
        // The rescue's acceptance is its measured backward error: with a threshold nothing
        // meets, every failed point goes on to the Hessenberg path and then the dense one.
        let strict = FreqResponseEvaluator::new(&sys)
            .with_backward_error_tol(1e-300)
            .eval_hz(&freqs)
            .unwrap();
        assert_eq!(strict.rescued_points, 0);
        assert_eq!(strict.modal_points, auto.modal_points);
        assert_eq!(strict.fallbacks, failed.len());
    }

    #[test]
    fn only_the_failing_input_columns_are_rescued() {
        // Each input of a point is its own solve (sI − A) x_j = b_j with its own modal bounds
        // (ModalScratch::input_bounds, whose maxima are the point's bounds). On the n = 200
        // issue-12 system some failing points fail in one input only: there the passing column
        // keeps its modal value bit for bit, the failing one is re-solved in the state
        // coordinates, and both agree with a dense LU to 1e-10.
        let sys = issue_system(200, 1);
        let freqs = issue_freqs_hz();
        let ev = FreqResponseEvaluator::new(&sys);
        let mf = ev.modal_form().unwrap();
        let auto = ev.eval_hz(&freqs).unwrap();
        let (p, m) = (ev.p, ev.m);
        let mut scratch = ModalScratch::default();
        let mut g = vec![Complex64::new(0.0, 0.0); p * m];
        let mut mixed = Vec::new();
        for (k, &f) in freqs.iter().enumerate() {
            let b = mf.eval(
                Complex64::new(0.0, 2.0 * std::f64::consts::PI * f),
                &mut g,
                &mut scratch,
            );
            let cols: Vec<ModalBounds> = (0..m).map(|j| scratch.input_bounds(j)).collect();
            assert_eq!(b.backward, cols.iter().map(|c| c.backward).fold(0.0, f64::max));
            assert_eq!(b.forward, cols.iter().map(|c| c.forward).fold(0.0, f64::max));
            let pass: Vec<bool> = cols.iter().map(|c| c.accepted(MODAL_FORWARD_ERROR_TOL)).collect();
            if pass.iter().all(|&x| x) || !pass.iter().any(|&x| x) {
                continue;
            }
            mixed.push(k);
            for j in 0..m {
                for i in 0..p {
                    let (got, modal) = (auto.get(k, i, j), g[i * m + j]);
                    if pass[j] {
                        assert_eq!(got, modal, "f = {f}: a passing column keeps its modal value");
                    } else {
                        assert_ne!(got, modal, "f = {f}: a failing column is re-solved");
                    }
                }
            }
        }
        eprintln!("{} points fail in some inputs only", mixed.len());
        assert!(!mixed.is_empty(), "the case exercises a partly failing point");
        let rel = max_rel_vs_dense(&sys, &auto, &mixed);
        assert!(rel <= 1e-10, "mixed points vs dense: {rel:e}");
    }

    /// `k` first-order lags in series, poles −1 … −k: G(s) = Π 1/(s + j), states x_j' = −j x_j +
    /// x_{j−1} (x_0 = u), y = x_k.
    fn lag_chain(k: usize) -> StateSpace {
        let a = Mat::from_fn(k, k, |i, j| {
            if i == j {
                -((i + 1) as f64)
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let b = Mat::from_fn(k, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(1, k, |_, j| if j + 1 == k { 1.0 } else { 0.0 });
        StateSpace::new(a, b, c, Mat::zeros(1, 1)).unwrap()
    }

    #[test]
    fn chains_of_lags_are_rescued_and_match_the_product() {
        // Far above its poles a chain of k lags is ~ s⁻ᵏ, summed on the modal path from terms
        // ~ s⁻¹: the modal check rejects those points (cancellation up to 1e13 at k = 10).
        // In the state coordinates x = V y is poor in its small components, which the
        // componentwise residual (row i against (|sI − A||x| + |b|)_i) sees and one refinement
        // step repairs. Against the closed form Π 1/(s + j): the rescued points to 1e-13, better
        // than the accepted modal points (≤ 1e-10, estimate ≤ 1e-11) and as good as the
        // Hessenberg path.
        for k in [5, 10] {
            let sys = lag_chain(k);
            let freqs: Vec<f64> = (0..400).map(|q| 1e-3 * 1.04f64.powi(q)).collect();
            let exact: Vec<Complex64> = freqs
                .iter()
                .map(|&f| {
                    let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
                    (1..=k).fold(Complex64::new(1.0, 0.0), |acc, j| acc / (s + j as f64))
                })
                .collect();
            let rel = |fr: &FreqResponse, q: usize| (fr.values[q] - exact[q]).norm() / exact[q].norm();
            let ev = FreqResponseEvaluator::new(&sys);
            assert!(
                ev.modal_form().unwrap().kappa <= MODAL_MAX_COND,
                "Auto takes the modal path"
            );
            let failed = modal_failures(&ev, &freqs);
            let fr = ev.eval_hz(&freqs).unwrap();
            let hess = FreqResponseEvaluator::new(&sys)
                .with_path(FreqResponsePath::Hessenberg)
                .eval_hz(&freqs)
                .unwrap();
            assert!(failed.len() >= 100, "k = {k}: {} modal failures", failed.len());
            assert_eq!(fr.modal_points + failed.len(), freqs.len());
            eprintln!(
                "k = {k}: kappa {:e}, {} failed, {} rescued, {} dense",
                ev.modal_form().unwrap().kappa,
                failed.len(),
                fr.rescued_points,
                fr.fallbacks
            );
            // Most are rescued; where the modal inner solve is too inaccurate for the refinement
            // to converge (at the highest frequencies of the longer chain) the points go on to
            // the Hessenberg path.
            assert!(2 * fr.rescued_points >= failed.len(), "k = {k}");
            if k == 10 {
                assert!(
                    fr.rescued_points < failed.len(),
                    "k = 10: the Hessenberg path is exercised"
                );
            }
            assert_eq!(fr.fallbacks, 0);
            let worst_failed = failed.iter().map(|&q| rel(&fr, q)).fold(0.0, f64::max);
            let worst_hess_there = failed.iter().map(|&q| rel(&hess, q)).fold(0.0, f64::max);
            let worst = (0..freqs.len()).map(|q| rel(&fr, q)).fold(0.0, f64::max);
            eprintln!("k = {k}: worst at the failed points {worst_failed:e} (Hessenberg there {worst_hess_there:e}), worst {worst:e}");
            assert!(worst_failed <= 1e-13, "k = {k}: {worst_failed:e}");
            assert!(worst <= 1e-10, "k = {k}: {worst:e}");
        }
    }

    #[test]
    fn unwrap_removes_jumps() {
        let u = unwrap_deg(&[-170.0, 175.0, 160.0, -179.0]);
        assert_eq!(u, vec![-170.0, -185.0, -200.0, -179.0]);
        let v = unwrap_deg(&[10.0, 100.0, -170.0, -80.0]);
        assert_eq!(v, vec![10.0, 100.0, 190.0, 280.0]);
    }
}
