//! Rescue of the modal frequency-response points that fail their checks, in the state
//! coordinates, before the Hessenberg path is asked.
//!
//! A modal point fails ([`super::modal_response`]) where its backward-error bound is too loose
//! or the modal sum `Σ_i c̃_ki y_ij` cancels (near a near-zero of one entry: on the issue-12
//! system, n = 400, the terms reach 10⁴ times the sum at 38 of 1000 points). That cancellation
//! belongs to the modal basis, not to the problem, so for the failing columns of a chunk,
//! together (real matrix products with many columns). A column is one input j of one point s,
//! the solve `(sI − A) x = b_j`: each input has its own modal bounds
//! ([`super::modal_response::ModalScratch::input_bounds`]), and only the inputs that fail them
//! are re-solved, the others keep their checked modal values (a near-zero of one entry G_kj
//! fails input j only: all 38 failing points of the issue-12 n = 400 system fail in one of
//! their two inputs). Per column:
//!
//! 1. `x = V y` (`= V_r (T y)`: real V_r times the complex `T y`).
//! 2. The residual `r = b − (sI − A) x`, computed directly with the balanced A, and the
//!    componentwise backward error `ω = max_i |r_i| / (|sI − A| |x| + |b|)_i` (Oettli & Prager
//!    1964: x solves exactly a system whose every entry of sI − A and b is perturbed by at most
//!    the relative amount ω). A measured quantity, not a model.
//! 3. Fixed-precision iterative refinement with the modal solver as the inner solve,
//!    `δx = V (sI − Λ)⁻¹ V⁻¹ r` (`V⁻¹ = T⁻¹ V_r⁻¹` by the stored LU of V_r), `x ← x + δx`, back
//!    to 2, with LAPACK's `dgerfs` rule: go on while ω is above the floor `√(n+2)·ε` (the
//!    typical rounding of the residual itself, below which ω is not measurable) and at least
//!    halved by the last step, at most [`MAX_REFINEMENT_STEPS`] times (Skeel 1980; Higham 2002,
//!    §12.2: when the inner solver is not too unstable, one or two steps reach a componentwise
//!    backward error of order ε).
//! 4. Accept only a converged refinement, `ω ≤ √(n+2)·ε` (and ≤ the evaluator's threshold,
//!    [`super::freq_response::BACKWARD_ERROR_TOL`] by default), away from a pole by the
//!    Hessenberg path's normwise test ([`super::freq_response::CONDITION_LIMIT`]). Then
//!    `G = C x + D`, formed in the state coordinates by compensated dot products (Ogita, Rump &
//!    Oishi 2005), so the rounding of that sum is ≤ u|g| plus a second-order term, whatever its
//!    cancellation.
//!
//! Why this is enough: the error of an accepted entry is at most ω times its componentwise
//! (Skeel) condition number to first order, plus u — the accuracy of a componentwise
//! backward-stable solve, which the Hessenberg path (accepted on a normwise backward error
//! ≤ 1e4 ε, with an uncompensated output sum) does not promise more of. The modal forward-error
//! estimate and its threshold are not involved and not relaxed: no modal value that fails them
//! is used. Where the refinement stalls (the modal inner solve too inaccurate: a chain of
//! 10 lags above ~1 kHz, say) the point goes to the Hessenberg path, then, if need be, the
//! dense one.
//!
//! Measured: on the issue-12 n = 400 system all 38 failing points converge after one step
//! (ω from ~2e-14 to ~3e-16) and agree with a dense LU to 1e-13 (the Hessenberg path: 4e-13);
//! on chains of 5 and 10 lags the failing points (rescued or, where the refinement stalls, on
//! the Hessenberg path) match Π 1/(s + j) to 1.5e-15. Cost per column O(n²) per step
//! (products with A, |A|, V_r and the LU of V_r), batched: ~4 ms for the 38 columns at
//! n = 400, against the Hessenberg reduction (15 ms) plus 0.7 ms per point.

use super::modal_response::{modulus, ModalForm};
use super::C64;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par};

/// Most refinement steps per column (LAPACK's `dgerfs` uses 5).
pub const MAX_REFINEMENT_STEPS: usize = 5;

/// The balanced system the residuals are measured against.
#[derive(Debug, Clone, Copy)]
pub(super) struct StateSystem<'a> {
    /// Balanced A (n×n).
    pub a: MatRef<'a, f64>,
    /// Balanced B (n×m).
    pub b: MatRef<'a, f64>,
    /// Balanced C (p×n).
    pub c: MatRef<'a, f64>,
    /// D, row-major p×m.
    pub d: &'a [f64],
    /// Σ_l |a_il| per row, for ‖sI − A‖∞ in O(n) per point.
    pub row_abs: &'a [f64],
    /// |A| entry by entry (n×n), for the componentwise denominators |sI − A| |x|.
    pub abs_a: MatRef<'a, f64>,
    /// Largest componentwise backward error accepted (the Hessenberg path's threshold).
    pub tol: f64,
}

/// A rescued column: column j of G (p values) and the measured componentwise backward error of
/// its refined state solution.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Refined {
    pub g: Vec<C64>,
    pub backward: f64,
}

/// Error-free transformation `a + b = s + e` (Knuth's TwoSum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let z = s - a;
    (s, (a - (s - z)) + (b - z))
}

/// Error-free transformation `a · b = p + e` (Dekker's TwoProduct with Veltkamp's splitting,
/// no FMA needed; exact unless a product over/underflows, caught by the finiteness check).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    const SPLIT: f64 = 134_217_729.0; // 2²⁷ + 1
    let p = a * b;
    let split = |v: f64| {
        let c = SPLIT * v;
        let hi = c - (c - v);
        (hi, v - hi)
    };
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    (p, al * bl - (((p - ah * bh) - al * bh) - ah * bl))
}

/// `init + Σ x_l y_l` as if in twice the working precision, then rounded (Ogita, Rump & Oishi
/// 2005, Dot2): error ≤ u |result| + γ_n² Σ |x_l y_l|, so the cancellation in the sum costs
/// nothing at working precision.
fn dot2(init: f64, terms: impl Iterator<Item = (f64, f64)>) -> f64 {
    let (mut p, mut s) = (init, 0.0);
    for (x, y) in terms {
        let (h, r) = two_prod(x, y);
        let (p2, q) = two_sum(p, h);
        p = p2;
        s += q + r;
    }
    p + s
}

#[inline]
fn cabs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// `x = V (sI − Λ)⁻¹ ỹ` for every column `col` (a point and one of its inputs, at the complex
/// frequency `s[col]`: real part in column 2·col of the result, imaginary part in the next);
/// `ytil(i, col)` is the modal right-hand side ỹ_i of that column.
fn state_from_modal(mf: &ModalForm, s: &[C64], ytil: impl Fn(usize, usize) -> C64) -> Mat<f64> {
    let n = mf.lambda.len();
    let kc = s.len();
    // Z = T y with y_i = ỹ_i / (s − λ_i): a real mode keeps y_j; a pair (j, j + 1) with
    // v_j = u + i w, v_{j+1} = u − i w gives V y = u (y_j + y_{j+1}) + w · i (y_j − y_{j+1}).
    let mut z = Mat::<f64>::zeros(n, 2 * kc);
    for (col, &sq) in s.iter().enumerate() {
        for &(j, w) in &mf.groups {
            let yj = ytil(j, col) / (sq - mf.lambda[j]);
            let (zj, zj1) = if w == 1 {
                (yj, None)
            } else {
                let yj1 = ytil(j + 1, col) / (sq - mf.lambda[j + 1]);
                let d = yj - yj1;
                (yj + yj1, Some(C64::new(-d.im, d.re)))
            };
            z[(j, 2 * col)] = zj.re;
            z[(j, 2 * col + 1)] = zj.im;
            if let Some(v) = zj1 {
                z[(j + 1, 2 * col)] = v.re;
                z[(j + 1, 2 * col + 1)] = v.im;
            }
        }
    }
    let mut x = Mat::<f64>::zeros(n, 2 * kc);
    matmul(
        x.as_mut(),
        Accum::Replace,
        mf.vr.as_ref(),
        z.as_ref(),
        1.0,
        Par::Seq,
    );
    x
}

#[inline]
fn entry(x: &Mat<f64>, i: usize, col: usize) -> C64 {
    C64::new(x[(i, 2 * col)], x[(i, 2 * col + 1)])
}

#[inline]
fn cmod(z: C64) -> f64 {
    modulus(z.re, z.im)
}

/// Residuals `r = b_j − (sI − A) x` of the columns `cols` (frequency and input; same layout as
/// `x`) and, per column, the componentwise backward error `ω = max_i |r_i| / (|sI − A| |x| +
/// |b_j|)_i` (Oettli & Prager 1964), ∞ if the column is too close to a pole by the normwise
/// test ‖sI − A‖∞ ‖x‖∞ / ‖b_j‖∞ > [`super::freq_response::CONDITION_LIMIT`] (a lower bound of
/// κ∞(sI − A), as the Hessenberg path's test over all inputs) or if anything is not finite.
fn residual(sys: &StateSystem<'_>, cols: &[(C64, usize)], x: &Mat<f64>) -> (Mat<f64>, Vec<f64>) {
    let n = sys.a.nrows();
    let kc = cols.len();
    let mut r = Mat::<f64>::zeros(n, 2 * kc);
    // r ← A x (real product on the split columns), then r_i += b_i − s x_i.
    matmul(r.as_mut(), Accum::Replace, sys.a, x.as_ref(), 1.0, Par::Seq);
    // |A| |x| for the componentwise denominators.
    let absx = Mat::<f64>::from_fn(n, kc, |i, col| cmod(entry(x, i, col)));
    let mut ax = Mat::<f64>::zeros(n, kc);
    matmul(
        ax.as_mut(),
        Accum::Replace,
        sys.abs_a,
        absx.as_ref(),
        1.0,
        Par::Seq,
    );
    let mut omega = vec![0.0; kc];
    for (col, &(sq, j)) in cols.iter().enumerate() {
        let norm_m = (0..n)
            .map(|i| {
                let aii = sys.a[(i, i)];
                sys.row_abs[i] - aii.abs() + cabs1(sq - aii)
            })
            .fold(0.0, f64::max);
        let (mut w, mut norm_x, mut norm_b): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let aii = sys.a[(i, i)];
            let xi = entry(x, i, col);
            let bij = sys.b[(i, j)];
            let ri = entry(&r, i, col) + bij - sq * xi;
            r[(i, 2 * col)] = ri.re;
            r[(i, 2 * col + 1)] = ri.im;
            // (|sI − A| |x|)_i: |A||x| with the diagonal term |a_ii| replaced by |s − a_ii|.
            let den = (ax[(i, col)] - aii.abs() * absx[(i, col)]).max(0.0)
                + cmod(sq - aii) * absx[(i, col)]
                + bij.abs();
            let rn = cmod(ri);
            if rn > 0.0 {
                w = w.max(if den > 0.0 { rn / den } else { f64::INFINITY });
            }
            norm_x = norm_x.max(cabs1(xi));
            norm_b = norm_b.max(bij.abs());
        }
        if !(w.is_finite() && norm_x.is_finite()) {
            w = f64::INFINITY;
        }
        if norm_b > 0.0 && norm_m * norm_x / norm_b > super::freq_response::CONDITION_LIMIT {
            w = f64::INFINITY;
        }
        omega[col] = w;
    }
    (r, omega)
}

/// The columns `keep` (indices into the complex columns of `x`).
fn select_cols(x: &Mat<f64>, keep: &[usize]) -> Mat<f64> {
    Mat::from_fn(x.nrows(), 2 * keep.len(), |i, c| x[(i, 2 * keep[c / 2] + c % 2)])
}

/// Try to rescue the columns `cols` — (complex frequency s, input j), each the solve
/// `(sI − A) x = b_j` — in the state coordinates (module doc): `Some` where the measured
/// componentwise backward error of the refined state solution is ≤ `sys.tol`, with column j
/// of G(s) (p values), `None` where the Hessenberg path must decide.
pub(super) fn rescue(mf: &ModalForm, sys: &StateSystem<'_>, cols: &[(C64, usize)]) -> Vec<Option<Refined>> {
    let (n, m, p) = (sys.a.nrows(), sys.b.ncols(), sys.c.nrows());
    let mut out: Vec<Option<Refined>> = vec![None; cols.len()];
    if cols.is_empty() || n == 0 {
        return out;
    }
    // Columns still open (indices into cols), their state solutions and last backward errors.
    let mut open: Vec<usize> = (0..cols.len()).collect();
    let mut prev = vec![f64::INFINITY; cols.len()];
    // Below this the measured ω is the rounding of its own residual (√(n+2) ε: the typical
    // error of an (n+2)-term sum, Higham & Mary 2019); refining further cannot be seen.
    let floor = ((n + 2) as f64).sqrt() * f64::EPSILON;
    let s_of = |set: &[usize]| -> Vec<C64> { set.iter().map(|&q| cols[q].0).collect() };
    let mut x = state_from_modal(mf, &s_of(&open), |i, col| mf.bt[i * m + cols[col].1]);
    for step in 0..=MAX_REFINEMENT_STEPS {
        let co: Vec<(C64, usize)> = open.iter().map(|&q| cols[q]).collect();
        let (r, omega) = residual(sys, &co, &x);
        let mut still = Vec::new();
        for (k, &q) in open.iter().enumerate() {
            let w = omega[k];
            // LAPACK's dgerfs rule: refine while ω is above the floor and at least halved by
            // the last step, at most MAX_REFINEMENT_STEPS times.
            if w.is_finite() && w > floor && w <= 0.5 * prev[q] && step < MAX_REFINEMENT_STEPS {
                prev[q] = w;
                still.push(k);
                continue;
            }
            // Accepted only where the refinement converged to the floor (and the caller's
            // threshold allows it): a stalled refinement means the modal inner solve is too
            // inaccurate, and the Hessenberg path is the better judge.
            if w.is_nan() || w > floor.min(sys.tol) {
                continue;
            }
            // Column j of G = C x + D in the state coordinates by compensated dot products.
            let j = cols[q].1;
            let g: Vec<C64> = (0..p)
                .map(|i| {
                    let d = sys.d[i * m + j];
                    let re = dot2(d, (0..n).map(|l| (sys.c[(i, l)], x[(l, 2 * k)])));
                    let im = dot2(0.0, (0..n).map(|l| (sys.c[(i, l)], x[(l, 2 * k + 1)])));
                    C64::new(re, im)
                })
                .collect();
            if g.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
                out[q] = Some(Refined { g, backward: w });
            }
        }
        if still.is_empty() {
            break;
        }
        // Correction δx = V (sI − Λ)⁻¹ T⁻¹ V_r⁻¹ r for the open columns; T⁻¹ = ½[[1, −i], [1, i]]
        // per pair: ỹ_j = (q_j − i q_{j+1}) / 2, ỹ_{j+1} = (q_j + i q_{j+1}) / 2.
        let rs = select_cols(&r, &still);
        let qv = mf.lu.solve(&rs);
        let pair_first: Vec<Option<bool>> = {
            let mut v = vec![None; n];
            for &(j, w) in &mf.groups {
                if w == 2 {
                    v[j] = Some(true);
                    v[j + 1] = Some(false);
                }
            }
            v
        };
        let sv: Vec<C64> = still.iter().map(|&k| co[k].0).collect();
        let dx = state_from_modal(mf, &sv, |i, col| match pair_first[i] {
            None => entry(&qv, i, col),
            Some(first) => {
                let (qj, qj1) = if first {
                    (entry(&qv, i, col), entry(&qv, i + 1, col))
                } else {
                    (entry(&qv, i - 1, col), entry(&qv, i, col))
                };
                let iq = C64::new(-qj1.im, qj1.re);
                if first {
                    (qj - iq) * 0.5
                } else {
                    (qj + iq) * 0.5
                }
            }
        });
        x = select_cols(&x, &still) + dx;
        open = still.iter().map(|&k| open[k]).collect();
    }
    out
}
