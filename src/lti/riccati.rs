//! Continuous algebraic Riccati equation (CARE) `Aᵀ X + X A − X G X + Q = 0`, `G = B R⁻¹ Bᵀ`,
//! for LQR and output-feedback design; the Lyapunov solvers live in [`super::lyapunov`] (and
//! are re-exported here under their old names).
//!
//! Method:
//! 1. **Schur vectors** (Laub 1979): the real Schur form of the Hamiltonian
//!    `H = [[A, −G], [−Q, −Aᵀ]]` is reordered ([`super::schur`]) so that its n stable
//!    eigenvalues come first; with `[U₁₁; U₂₁]` the first n Schur vectors, `X = U₂₁ U₁₁⁻¹`.
//!    If the Schur iteration does not converge, the matrix sign function of H with
//!    determinantal scaling (Byers 1987) gives the stable subspace instead.
//! 2. **Newton refinement** in correction form (Kleinman 1968; Benner & Byers 1998):
//!    `(A − G X)ᵀ Δ + Δ (A − G X) + Res(X) = 0` by Bartels–Stewart, `X ← X + Δ`, while the
//!    relative residual decreases (at most [`MAX_NEWTON`] steps). Where U₁₁ is ill
//!    conditioned (‖X‖ large) this recovers the digits the subspace method lost.
//! 3. **Acceptance**: X symmetric, finite, `A − B K` stable (every eigenvalue Re λ < 0) and the
//!    relative residual `‖Res‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F)` at most
//!    [`CARE_RESIDUAL_TOL`], or, where the stable-subspace basis itself is ill conditioned, at
//!    most `100 ε κ₂(U₁₁)` — the accuracy that basis carries, which no subspace method (scipy's
//!    QZ included) beats and Newton's method could not improve because `A − G X` is then formed
//!    with cancellation. Such answers are returned (they are the stabilising solution) with
//!    [`CareSolution::subspace_condition`] saying why the residual is large. Otherwise the
//!    error says which condition for a stabilising
//!    solution fails ([`diagnose`]): (A, B) not stabilisable (a mode with Re λ ≥ 0 that B does
//!    not reach, by the PBH rank test), (Q, A) with an unobservable mode on the imaginary
//!    axis, or Hamiltonian eigenvalues on the imaginary axis.

use super::lyapunov::{bartels_stewart_raw, det_scale, inverse, sym, MAX_SIGN_ITER};
use super::schur::real_schur;
use crate::error::{Error, Result};
use faer::linalg::solvers::{Solve, SolveLstsq};
use faer::Mat;
use num_complex::Complex64;

pub use super::lyapunov::{lyapunov, lyapunov_residual, RESIDUAL_TOL};

/// Largest accepted relative residual of a CARE solution. The residual of a backward-stable
/// solver is of order ε·κ where κ grows with ‖X‖ (the random n = 100 benchmark of issue 12 has
/// ‖X‖ ≈ 6e10 and scipy reaches 1.7e-5 there); 1e-8 leaves room for κ up to ~1e7 and still
/// means seven correct digits in the equation's terms.
pub const CARE_RESIDUAL_TOL: f64 = 1e-8;

/// Maximum Newton refinement steps (quadratic convergence from the Schur-vector start needs
/// one to three).
pub const MAX_NEWTON: usize = 20;

/// Relative size below which a PBH singular value counts as zero in [`diagnose`].
const PBH_TOL: f64 = 1e-9;

/// How the starting stable invariant subspace of the Hamiltonian was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CareMethod {
    /// Ordered real Schur form of the Hamiltonian.
    SchurVectors,
    /// Scaled matrix sign function (used if the Schur iteration does not converge).
    SignFunction,
}

/// Solution of a CARE with its gain and accuracy.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// X, the stabilising solution (symmetric, ≥ 0).
    pub x: Mat<f64>,
    /// K = R⁻¹ Bᵀ X, the LQR gain (u = −K x).
    pub k: Mat<f64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    /// How the stable subspace was found.
    pub method: CareMethod,
    /// Newton refinement steps accepted.
    pub newton_steps: usize,
    /// Largest real part of the closed-loop eigenvalues of A − B K (< 0), 1/s.
    pub closed_loop_max_re: f64,
    /// κ₂(U₁₁) of the stable-subspace basis (1 for a perfectly conditioned problem, ≈ ‖X‖₂ when
    /// ‖X‖ is large); NaN for the sign-function start.
    pub subspace_condition: f64,
}

impl CareSolution {
    /// The residual this solution was accepted against: [`CARE_RESIDUAL_TOL`], or
    /// `100 ε κ₂(U₁₁)` where that is larger.
    pub fn accepted_residual(&self) -> f64 {
        accept_tol(self.subspace_condition)
    }
}

fn accept_tol(kappa_u11: f64) -> f64 {
    if kappa_u11.is_finite() {
        CARE_RESIDUAL_TOL.max(100.0 * f64::EPSILON * kappa_u11)
    } else {
        CARE_RESIDUAL_TOL
    }
}

fn g_matrix(b: &Mat<f64>, r: &Mat<f64>) -> Result<(Mat<f64>, Mat<f64>)> {
    let rinv = sym(&inverse(r, "CARE: R")?);
    Ok((sym(&(b * &rinv * b.transpose())), rinv))
}

/// The unreduced residual `Aᵀ X + X A − X G X + Q` and its relative size.
fn residual_parts(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> (Mat<f64>, f64) {
    let ax = a.transpose() * x;
    let xa = x * a;
    let xgx = x * g * x;
    let res = sym(&(&ax + &xa - &xgx + q));
    let den = ax.norm_l2() + xa.norm_l2() + xgx.norm_l2() + q.norm_l2();
    let rel = if den > 0.0 { res.norm_l2() / den } else { 0.0 };
    (res, if rel.is_nan() { f64::INFINITY } else { rel })
}

/// Relative residual of `Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q`.
pub fn care_residual(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, x: &Mat<f64>) -> Result<f64> {
    let (g, _) = g_matrix(b, r)?;
    Ok(residual_parts(a, &g, q, x).1)
}

/// Solve the CARE `Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0` (Q ≥ 0 symmetric, R > 0 symmetric) for
/// the stabilising X (see the module documentation for the method and the acceptance test).
/// Fails, naming the condition, when no stabilising solution exists.
pub fn care(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<CareSolution> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n
        || b.nrows() != n
        || q.nrows() != n
        || q.ncols() != n
        || r.nrows() != m
        || r.ncols() != m
    {
        return Err(Error::invalid(
            "CARE",
            format!(
                "dimensions do not agree: A {}×{}, B {}×{}, Q {}×{}, R {}×{}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                q.nrows(),
                q.ncols(),
                r.nrows(),
                r.ncols()
            ),
        ));
    }
    for (name, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if !mat.norm_max().is_finite() {
            return Err(Error::invalid("CARE", format!("{name} has a non-finite entry")));
        }
    }
    let (g, rinv) = g_matrix(b, r)?;
    let qs = sym(q);
    let h = hamiltonian(a, &g, &qs);
    let (x0, method, kappa) = match schur_start(&h, n) {
        Ok((x, kappa)) => (x, CareMethod::SchurVectors, kappa),
        Err(StartFailure::NoConvergence) => match sign_start(&h, n) {
            Some(x) => (x, CareMethod::SignFunction, f64::NAN),
            None => return Err(refusal(a, b, &qs, "neither the Schur nor the sign-function iteration converged")),
        },
        Err(StartFailure::Axis(count, re)) => {
            return Err(refusal(
                a,
                b,
                &qs,
                &format!("the Hamiltonian has {count} eigenvalues with Re λ < 0 instead of {n} (closest to the imaginary axis: Re λ = {re:.2e})"),
            ))
        }
        Err(StartFailure::SingularU11) => {
            return Err(refusal(a, b, &qs, "U₁₁ of the stable invariant subspace is singular"))
        }
    };
    let (x, residual, newton_steps) = newton_refine(a, &g, &qs, x0);
    let k = &rinv * b.transpose() * &x;
    let acl = a - b * &k;
    let closed_loop_max_re = acl
        .eigenvalues()
        .map(|ev| ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
        .unwrap_or(f64::NAN);
    if closed_loop_max_re >= 0.0 || closed_loop_max_re.is_nan() {
        return Err(refusal(
            a,
            b,
            &qs,
            &format!("the closed loop A − B K is not stable (max Re λ = {closed_loop_max_re:.3e})"),
        ));
    }
    let tol = accept_tol(kappa);
    if residual > tol || residual.is_nan() {
        return Err(Error::numerical(
            "CARE",
            format!("relative residual {residual:.2e} > {tol:.1e} after {newton_steps} Newton steps ({method:?} start, κ(U₁₁) = {kappa:.1e}); the closed loop is stable (max Re λ = {closed_loop_max_re:.3e})"),
        ));
    }
    Ok(CareSolution {
        x,
        k,
        residual,
        method,
        newton_steps,
        closed_loop_max_re,
        subspace_condition: kappa,
    })
}

fn hamiltonian(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        for j in 0..n {
            h[(i, j)] = a[(i, j)];
            h[(i, n + j)] = -g[(i, j)];
            h[(n + i, j)] = -q[(i, j)];
            h[(n + i, n + j)] = -a[(j, i)];
        }
    }
    h
}

enum StartFailure {
    NoConvergence,
    /// Number of stable eigenvalues found, and the smallest |Re λ|.
    Axis(usize, f64),
    SingularU11,
}

/// X = U₂₁ U₁₁⁻¹ from the ordered real Schur form of H, and κ₂(U₁₁).
fn schur_start(h: &Mat<f64>, n: usize) -> std::result::Result<(Mat<f64>, f64), StartFailure> {
    let mut s = real_schur(h).ok_or(StartFailure::NoConvergence)?;
    let ev = s.eigenvalues();
    let min_re = ev.iter().map(|l| l.re.abs()).fold(f64::INFINITY, f64::min);
    let count = s.reorder(|l| l.re < 0.0).ok_or(StartFailure::NoConvergence)?;
    if count != n {
        return Err(StartFailure::Axis(count, min_re));
    }
    let u11 = s.z.submatrix(0, 0, n, n).to_owned();
    let u21 = s.z.submatrix(n, 0, n, n).to_owned();
    // X U₁₁ = U₂₁  ⇔  U₁₁ᵀ Xᵀ = U₂₁ᵀ
    let xt = u11
        .transpose()
        .to_owned()
        .partial_piv_lu()
        .solve(u21.transpose().to_owned());
    let x = sym(&xt.transpose().to_owned());
    let kappa = u11
        .singular_values()
        .ok()
        .and_then(|sv| Some(sv.first()? / sv.last()?))
        .unwrap_or(f64::INFINITY);
    if x.norm_max().is_finite() {
        Ok((x, kappa))
    } else {
        Err(StartFailure::SingularU11)
    }
}

/// X from the sign function W of H: least squares `[W₁₂; W₂₂ + E] X = −[W₁₁ + E; W₂₁]`.
fn sign_start(h: &Mat<f64>, n: usize) -> Option<Mat<f64>> {
    let mut w = h.clone();
    for _ in 0..MAX_SIGN_ITER {
        let inv = inverse(&w, "CARE").ok()?;
        let c = det_scale(&w);
        let next = (&w * faer::Scale(1.0 / c) + &inv * faer::Scale(c)) * faer::Scale(0.5);
        let change = (&next - &w).norm_l2() / next.norm_l2().max(1.0);
        w = next;
        if change < 1e-12 {
            break;
        }
    }
    let lhs = Mat::from_fn(2 * n, n, |i, j| {
        w[(i, n + j)] + if i >= n && i - n == j { 1.0 } else { 0.0 }
    });
    let rhs = Mat::from_fn(2 * n, n, |i, j| -(w[(i, j)] + if i == j { 1.0 } else { 0.0 }));
    let x = sym(&lhs.qr().solve_lstsq(&rhs));
    x.norm_max().is_finite().then_some(x)
}

/// Newton's method in correction form from `x`, while the relative residual decreases.
/// Returns the best X, its residual and the number of accepted steps.
fn newton_refine(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, mut x: Mat<f64>) -> (Mat<f64>, f64, usize) {
    let (mut res, mut rel) = residual_parts(a, g, q, &x);
    let mut steps = 0;
    for _ in 0..MAX_NEWTON {
        if rel <= 10.0 * f64::EPSILON {
            break;
        }
        let acl = a - g * &x;
        let Ok(delta) = bartels_stewart_raw(&acl, &res, false) else {
            break;
        };
        let xn = sym(&(&x + &delta));
        let (res_n, rel_n) = residual_parts(a, g, q, &xn);
        if rel_n >= rel || rel_n.is_nan() {
            break;
        }
        let slow = rel_n > 0.5 * rel;
        x = xn;
        res = res_n;
        rel = rel_n;
        steps += 1;
        if slow {
            break;
        }
    }
    (x, rel, steps)
}

fn refusal(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, what: &str) -> Error {
    Error::numerical(
        "CARE",
        format!("no stabilising solution: {what}; {}", diagnose(a, b, q)),
    )
}

/// Which condition for a stabilising CARE solution fails, in words: (A, B) stabilisable
/// (`σ_min([A − λI, B]) > 0` for every eigenvalue λ of A with Re λ ≥ 0, the PBH test) and no
/// unobservable mode of (Q, A) on the imaginary axis (`σ_min([A − λI; Q]) > 0` there).
/// A singular value counts as zero below `1e-9 · ‖[A, B]‖_F` (resp. `‖[A; Q]‖_F`).
pub fn diagnose(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>) -> String {
    let n = a.nrows();
    let Ok(ev) = a.eigenvalues() else {
        return "the eigenvalues of A did not converge".into();
    };
    let norm_a = a.norm_l2();
    let axis_tol = 1e-8 * norm_a.max(f64::MIN_POSITIVE);
    let mut findings = Vec::new();
    let sigma_min = |m: Mat<Complex64>| -> f64 {
        m.singular_values()
            .ok()
            .and_then(|s| s.into_iter().reduce(f64::min))
            .unwrap_or(f64::NAN)
    };
    for l in ev.iter().filter(|l| l.re >= -axis_tol) {
        let l = Complex64::new(l.re, l.im);
        let m = b.ncols();
        // [A − λI, B]ᴴ (n+m)×n: its singular values are those of [A − λI, B].
        let pbh = Mat::<Complex64>::from_fn(n + m, n, |i, j| {
            if i < n {
                Complex64::new(a[(j, i)], 0.0)
                    - if i == j {
                        l.conj()
                    } else {
                        Complex64::new(0.0, 0.0)
                    }
            } else {
                Complex64::new(b[(j, i - n)], 0.0)
            }
        });
        let scale = (norm_a * norm_a + b.norm_l2() * b.norm_l2()).sqrt();
        let s = sigma_min(pbh);
        if s <= PBH_TOL * scale {
            findings.push(format!(
                "(A, B) is not stabilisable: the mode λ = {:.6e} {:+.6e}i (Re λ ≥ 0) is uncontrollable (σ_min[A − λI, B] = {s:.1e})",
                l.re, l.im
            ));
        }
        if l.re.abs() <= axis_tol {
            let obs = Mat::<Complex64>::from_fn(2 * n, n, |i, j| {
                if i < n {
                    Complex64::new(a[(i, j)], 0.0) - if i == j { l } else { Complex64::new(0.0, 0.0) }
                } else {
                    Complex64::new(q[(i - n, j)], 0.0)
                }
            });
            let scale = (norm_a * norm_a + q.norm_l2() * q.norm_l2()).sqrt();
            let s = sigma_min(obs);
            if s <= PBH_TOL * scale {
                findings.push(format!(
                    "(Q, A) is not detectable: the mode λ = {:.6e} {:+.6e}i on the imaginary axis is unobservable (σ_min[A − λI; Q] = {s:.1e})",
                    l.re, l.im
                ));
            }
        }
    }
    if findings.is_empty() {
        "(A, B) passes the stabilisability test and (Q, A) has no unobservable mode on the imaginary axis to working precision, so the Hamiltonian has eigenvalues on (or within rounding of) the imaginary axis".into()
    } else {
        findings.dedup();
        findings.join("; ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_care_closed_form() {
        // 2 a x − x² b²/r + q = 0 → x = r(a + sqrt(a² + b² q / r))/b²
        let (a, b, q, r) = (1.5, 2.0, 3.0, 0.7);
        let s = care(
            &faer::mat![[a]],
            &faer::mat![[b]],
            &faer::mat![[q]],
            &faer::mat![[r]],
        )
        .unwrap();
        let x = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!((s.x[(0, 0)] - x).abs() < 1e-12 * x);
        assert!(s.residual < 1e-14);
        assert_eq!(s.method, CareMethod::SchurVectors);
    }

    #[test]
    fn double_integrator_care_closed_form() {
        // ẍ = u, Q = diag(1, 0), R = 1: X = [[√2, 1], [1, √2]], K = [1, √2].
        let a = faer::mat![[0.0, 1.0], [0.0, 0.0]];
        let b = faer::mat![[0.0], [1.0]];
        let q = faer::mat![[1.0, 0.0], [0.0, 0.0]];
        let s = care(&a, &b, &q, &faer::mat![[1.0]]).unwrap();
        let r2 = 2f64.sqrt();
        let want = [[r2, 1.0], [1.0, r2]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((s.x[(i, j)] - want[i][j]).abs() < 1e-12);
            }
        }
        assert!((s.k[(0, 0)] - 1.0).abs() < 1e-12 && (s.k[(0, 1)] - r2).abs() < 1e-12);
    }

    #[test]
    fn uncontrollable_unstable_mode_is_refused_by_name() {
        // Mode 1 (λ = +1) has no input: no stabilising solution exists.
        let a = faer::mat![[1.0, 0.0], [0.0, -2.0]];
        let b = faer::mat![[0.0], [1.0]];
        let e = care(&a, &b, &Mat::identity(2, 2), &faer::mat![[1.0]])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not stabilisable") && e.contains("1.000000e0"), "{e}");
    }

    #[test]
    fn unobservable_mode_on_the_axis_is_refused_by_name() {
        // An undamped oscillator the cost does not see and the input does reach: the
        // Hamiltonian keeps ±i on the imaginary axis.
        let a = faer::mat![[0.0, 1.0], [-1.0, 0.0]];
        let b = faer::mat![[0.0], [1.0]];
        let e = care(&a, &b, &Mat::zeros(2, 2), &faer::mat![[1.0]])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not detectable") && e.contains("imaginary axis"),
            "{e}"
        );
    }
}
