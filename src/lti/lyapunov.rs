//! Lyapunov equation `Aᵀ X + X A + Q = 0` for a stable A, by two methods chosen by
//! conditioning.
//!
//! - **Bartels–Stewart** (Bartels & Stewart 1972): real Schur form `A = Z T Zᵀ`
//!   ([`super::schur`]), then `Tᵀ Y + Y T = −Zᵀ Q Z` block by block, `X = Z Y Zᵀ`. Backward
//!   stable up to the conditioning of the small Sylvester equations; the default.
//! - **Matrix sign function** of `[[A, 0], [Q, −Aᵀ]]` (Roberts 1971; Byers 1987): with
//!   determinantal scaling `c = |det A_k|^{1/n}`, `A_{k+1} = (A_k/c + c A_k⁻¹)/2`,
//!   `Q_{k+1} = (Q_k/c + c A_k⁻ᵀ Q_k A_k⁻¹)/2`; A_k → −E and Q_k → 2X quadratically. Built from
//!   blocked, parallel LU inverses (faer), it is the faster of the two for large, well
//!   conditioned A, and is chosen when `n ≥` [`SIGN_MIN_N`] and `κ₁(A) ≤` [`SIGN_MAX_COND`]
//!   (the iteration inverts A first; an ill-conditioned A loses digits there).
//!
//! Either method's answer is accepted only with a relative residual
//! `‖AᵀX + XA + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖Q‖_F)` ≤ [`RESIDUAL_TOL`]; if the chosen method
//! misses it, the other one is tried.

use super::schur::{real_schur, solve_quasi_triangular_lyapunov};
use crate::error::{Error, Result};
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// Largest accepted relative residual of a Lyapunov solution.
pub const RESIDUAL_TOL: f64 = 1e-8;

/// Smallest order for which the sign function is preferred (when A is well conditioned).
pub const SIGN_MIN_N: usize = 200;

/// Largest 1-norm condition number of A for which the sign function is preferred.
pub const SIGN_MAX_COND: f64 = 1e4;

/// Maximum sign-function iterations (quadratic convergence needs < 20 for well-posed problems).
pub(crate) const MAX_SIGN_ITER: usize = 100;

/// Which algorithm solved a Lyapunov equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LyapunovMethod {
    /// Real Schur form and block back substitution.
    BartelsStewart,
    /// Scaled Newton iteration for the matrix sign function.
    SignFunction,
}

/// A Lyapunov solution with its accuracy and the method that produced it.
#[derive(Debug, Clone)]
pub struct LyapunovSolution {
    /// X (symmetric).
    pub x: Mat<f64>,
    /// Relative residual (see the module documentation).
    pub residual: f64,
    /// The method whose answer was accepted.
    pub method: LyapunovMethod,
}

pub(crate) fn inverse(a: &Mat<f64>, what: &str) -> Result<Mat<f64>> {
    let inv = a.partial_piv_lu().inverse();
    if inv.norm_max().is_finite() {
        Ok(inv)
    } else {
        Err(Error::numerical(what, "singular matrix"))
    }
}

pub(crate) fn sym(x: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| 0.5 * (x[(i, j)] + x[(j, i)]))
}

/// |det a|^{1/n} from the LU factors (log-sum to avoid overflow).
pub(crate) fn det_scale(a: &Mat<f64>) -> f64 {
    let n = a.nrows();
    let lu = a.partial_piv_lu();
    let u = lu.U();
    let log_sum: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
    let c = (log_sum / n as f64).exp();
    if c.is_finite() && c > 0.0 {
        c
    } else {
        1.0
    }
}

/// 1-norm (largest column sum of moduli).
pub(crate) fn norm_1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Relative residual of `Aᵀ X + X A + Q` (Frobenius norms).
pub fn lyapunov_residual(a: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let ax = a.transpose() * x;
    let xa = x * a;
    let r = &ax + &xa + q;
    let den = ax.norm_l2() + xa.norm_l2() + q.norm_l2();
    if den > 0.0 {
        r.norm_l2() / den
    } else {
        0.0
    }
}

fn check_dims(a: &Mat<f64>, q: &Mat<f64>) -> Result<()> {
    let n = a.nrows();
    if a.ncols() != n || q.nrows() != n || q.ncols() != n {
        return Err(Error::invalid(
            "Lyapunov equation",
            format!(
                "A is {}×{}, Q is {}×{}",
                a.nrows(),
                a.ncols(),
                q.nrows(),
                q.ncols()
            ),
        ));
    }
    Ok(())
}

/// Solve `Aᵀ X + X A + Q = 0` (A stable, Q symmetric). Returns X (symmetric).
/// For `A L + L Aᵀ + Q = 0` call `lyapunov(&a.transpose().to_owned(), q)`.
pub fn lyapunov(a: &Mat<f64>, q: &Mat<f64>) -> Result<Mat<f64>> {
    lyapunov_solve(a, q).map(|s| s.x)
}

/// [`lyapunov`] with the residual and the method used: the sign function for large, well
/// conditioned A, Bartels–Stewart otherwise, the other one if the first misses the residual.
pub fn lyapunov_solve(a: &Mat<f64>, q: &Mat<f64>) -> Result<LyapunovSolution> {
    check_dims(a, q)?;
    let n = a.nrows();
    let sign_first = n >= SIGN_MIN_N && {
        let inv = a.partial_piv_lu().inverse();
        let kappa = norm_1(a) * norm_1(&inv);
        kappa.is_finite() && kappa <= SIGN_MAX_COND
    };
    type Solver = fn(&Mat<f64>, &Mat<f64>) -> Result<LyapunovSolution>;
    let (first, second): (Solver, Solver) = if sign_first {
        (lyapunov_sign, lyapunov_bartels_stewart)
    } else {
        (lyapunov_bartels_stewart, lyapunov_sign)
    };
    match first(a, q) {
        Ok(s) => Ok(s),
        Err(e) => match second(a, q) {
            Ok(s) => Ok(s),
            // An unstable A is reported by either; keep the first method's message.
            Err(_) => Err(e),
        },
    }
}

/// Bartels–Stewart solution without the residual gate, for callers that check their own
/// residual (Newton's method for the CARE, which passes `require_stable = false`: the equation
/// is solvable whenever no λ_i + λ_j vanishes). Fails if the Schur form does not converge, A
/// has an eigenvalue with Re λ ≥ 0 (when required), or the result is not finite.
pub(crate) fn bartels_stewart_raw(
    a: &Mat<f64>,
    q: &Mat<f64>,
    require_stable: bool,
) -> std::result::Result<Mat<f64>, String> {
    let s = real_schur(a).ok_or("the real Schur form of A did not converge")?;
    if let Some(l) = s
        .eigenvalues()
        .into_iter()
        .find(|l| require_stable && (l.re >= 0.0 || l.re.is_nan()))
    {
        return Err(format!(
            "A is not stable (eigenvalue {:.6e} {:+.6e}i has Re λ ≥ 0); the closed loop has an eigenvalue with Re λ ≥ 0",
            l.re, l.im
        ));
    }
    let c = -(s.z.transpose() * q * &s.z);
    let y = solve_quasi_triangular_lyapunov(&s.t, &s.blocks, &c)
        .ok_or("a Sylvester block is singular (λ_i + λ_j = 0)")?;
    let x = sym(&(&s.z * &y * s.z.transpose()));
    if x.norm_max().is_finite() {
        Ok(x)
    } else {
        Err("the solution is not finite".into())
    }
}

/// Solve by Bartels–Stewart, with the residual gate.
pub fn lyapunov_bartels_stewart(a: &Mat<f64>, q: &Mat<f64>) -> Result<LyapunovSolution> {
    check_dims(a, q)?;
    let x = bartels_stewart_raw(a, q, true).map_err(|m| Error::numerical("Lyapunov equation", m))?;
    accept(a, q, x, LyapunovMethod::BartelsStewart)
}

fn accept(a: &Mat<f64>, q: &Mat<f64>, x: Mat<f64>, method: LyapunovMethod) -> Result<LyapunovSolution> {
    let residual = lyapunov_residual(a, q, &x);
    if residual.is_nan() || residual > RESIDUAL_TOL {
        return Err(Error::numerical(
            "Lyapunov equation",
            format!("relative residual {residual:.2e} > {RESIDUAL_TOL:.0e} ({method:?})"),
        ));
    }
    Ok(LyapunovSolution { x, residual, method })
}

/// Solve by the scaled sign-function iteration, with the residual gate.
pub fn lyapunov_sign(a: &Mat<f64>, q: &Mat<f64>) -> Result<LyapunovSolution> {
    check_dims(a, q)?;
    let n = a.nrows();
    let mut ak = a.clone();
    let mut qk = q.clone();
    let id = Mat::<f64>::identity(n, n);
    for _ in 0..MAX_SIGN_ITER {
        let inv = inverse(&ak, "Lyapunov equation")?;
        let c = det_scale(&ak);
        let a_next = (&ak * faer::Scale(1.0 / c) + &inv * faer::Scale(c)) * faer::Scale(0.5);
        let q_next =
            (&qk * faer::Scale(1.0 / c) + inv.transpose() * &qk * &inv * faer::Scale(c)) * faer::Scale(0.5);
        let change = (&a_next - &ak).norm_l2() / a_next.norm_l2().max(1.0);
        ak = a_next;
        qk = sym(&q_next);
        if change < 1e-13 {
            break;
        }
    }
    // Converged to A_∞ = −E only if A was stable.
    let dev = (&ak + &id).norm_max();
    if dev.is_nan() || dev >= 1e-6 {
        return Err(Error::numerical(
            "Lyapunov equation",
            format!("A is not stable (sign(A) ≠ −E, deviation {dev:.2e}); the closed loop has an eigenvalue with Re λ ≥ 0"),
        ));
    }
    accept(a, q, qk * faer::Scale(0.5), LyapunovMethod::SignFunction)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_lyapunov_closed_form() {
        // a x + x a + q = 0 → x = −q/(2a)
        for f in [lyapunov_bartels_stewart, lyapunov_sign] {
            let x = f(&faer::mat![[-3.0]], &faer::mat![[5.0]]).unwrap().x;
            assert!((x[(0, 0)] - 5.0 / 6.0).abs() < 1e-14);
        }
    }

    #[test]
    fn lyapunov_rejects_unstable() {
        assert!(lyapunov(&faer::mat![[1.0]], &faer::mat![[1.0]]).is_err());
        let e = lyapunov_bartels_stewart(&faer::mat![[-1.0, 0.0], [0.0, 0.5]], &Mat::identity(2, 2))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not stable"), "{e}");
    }

    #[test]
    fn oscillator_lyapunov_closed_form() {
        // ẋ = [[0,1],[−k,−c]], Q = diag(0,1): the 2×2 equations give by hand
        // x22 = 1/(2c), x12 = 0, x11 = k/(2c). Tolerance 1e-12: a few ulps on O(1) numbers.
        // The eigenvalues are a complex pair: Bartels–Stewart takes the 2×2-block path.
        let (k, c) = (4.0, 0.5);
        let a = faer::mat![[0.0, 1.0], [-k, -c]];
        let q = faer::mat![[0.0, 0.0], [0.0, 1.0]];
        for f in [lyapunov_bartels_stewart, lyapunov_sign] {
            let x = f(&a, &q).unwrap().x;
            assert!((x[(1, 1)] - 1.0 / (2.0 * c)).abs() < 1e-12);
            assert!(x[(0, 1)].abs() < 1e-12);
            assert!((x[(0, 0)] - k / (2.0 * c)).abs() < 1e-12);
        }
    }

    #[test]
    fn both_methods_agree_on_a_random_stable_system() {
        // Two independent algorithms; 1e-10 relative: the equation's condition number here is
        // ~1e2 (eigenvalues within [−3, −1] ± 1.5i), so each is accurate to ~1e-13.
        let n = 30;
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(3);
        let mut a = Mat::from_fn(n, n, |_, _| (rng.uniform() - 0.5) * 0.5);
        for i in 0..n {
            a[(i, i)] -= 2.0;
        }
        let g = Mat::from_fn(n, n, |_, _| rng.uniform() - 0.5);
        let q = &g * g.transpose();
        let bs = lyapunov_bartels_stewart(&a, &q).unwrap();
        let sg = lyapunov_sign(&a, &q).unwrap();
        assert!(
            bs.residual < 1e-14 && sg.residual < 1e-13,
            "{} {}",
            bs.residual,
            sg.residual
        );
        let d = (&bs.x - &sg.x).norm_max() / bs.x.norm_max();
        assert!(d < 1e-10, "{d:e}");
        assert_eq!(
            lyapunov_solve(&a, &q).unwrap().method,
            LyapunovMethod::BartelsStewart
        );
    }

    #[test]
    fn bartels_stewart_is_exact_for_a_nearly_singular_a() {
        // A nearly singular stable A (eigenvalue −1e-9 beside −1, κ ≈ 1e9): Bartels–Stewart is
        // chosen and is exact to rounding for a diagonal A: x11 = 1/(2e-9), x22 = 1/2,
        // x12 = q12/(1 + 1e-9).
        let a = faer::mat![[-1e-9, 0.0], [0.0, -1.0]];
        let q = faer::mat![[1.0, 0.5], [0.5, 1.0]];
        let s = lyapunov_solve(&a, &q).unwrap();
        assert_eq!(s.method, LyapunovMethod::BartelsStewart);
        assert!((s.x[(0, 0)] - 0.5e9).abs() < 1e-12 * 0.5e9);
        assert!((s.x[(1, 1)] - 0.5).abs() < 1e-15);
        assert!((s.x[(0, 1)] - 0.5 / (1.0 + 1e-9)).abs() < 1e-15);
    }
}
