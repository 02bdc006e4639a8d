//! The few modes of a large rotor (eq. 22 with h = 0) nearest a shift σ, by shift-and-invert
//! Krylov–Schur ([`super::krylov`]) on the linearised pencil
//!
//! A z = λ B z,  A = [[0, I], [−Q, −P]],  B = [[I, 0], [0, M]],  z = [φ; λφ],
//!
//! with S = (A − σB)⁻¹B applied through one sparse LU of Z(σ) = Q + σP + σ²M (f×f, not 2f×2f):
//! for x = [x₁; x₂], u = −Z(σ)⁻¹((P + σM)x₁ + Mx₂) and S x = [u; x₁ + σu]. The eigenvalues
//! θ of S largest in modulus are λ = σ + 1/θ nearest σ. σ = 0 gives the modes of lowest
//! |λ| (for a lightly damped rotor, the lowest frequencies); σ = i·2πf the modes nearest f.
//!
//! Every returned mode carries its backward error for the quadratic problem (computed with
//! the matrices themselves, not from the Krylov recurrence). Cost: one LU of Z(σ) (O(N) for
//! a banded FE rotor) and a few dozen solves and orthogonalisations of 2f-vectors per mode.

use super::krylov::{largest_eigenpairs, Field, KrylovOptions, RitzPair};
use super::modal::{backward_error, build_mode, whirl_probes_of, Mode};
use super::sparse::{SparseRotor, ZSolver};
use crate::error::{Error, Result};
use num_complex::Complex64;
use std::f64::consts::PI;

type C = Complex64;

/// Which modes to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModeTarget {
    /// Lowest |λ| (σ = 0; a small imaginary shift if Q(Ω) is singular).
    Lowest,
    /// Nearest a frequency, Hz (σ = i·2π·f).
    NearHz(f64),
}

/// Eigenvalues of S requested for `n_modes` modes: conjugate pairs and a few overdamped
/// (real) eigenvalues take slots too.
fn wanted_eigenvalues(n_modes: usize, target: ModeTarget) -> usize {
    match target {
        ModeTarget::Lowest => 2 * n_modes + 4,
        ModeTarget::NearHz(_) => n_modes + 4,
    }
}

/// The eigenvalue count to ask for next when `found` underdamped modes came out of `pairs`
/// eigenvalues of S and `n_modes` are needed: the slots per mode seen so far (conjugates and
/// overdamped eigenvalues among them) times the modes needed, plus the same margin as the first
/// request — at least 4 more than before, at most twice as many (twice when none was found).
/// Doubling blindly cost the compressor's low speeds, where 6 overdamped eigenvalues hide the
/// 16th mode a basis of 144 where 86–92 suffice.
fn grown_request(n_wanted: usize, pairs: usize, found: usize, n_modes: usize) -> usize {
    if found == 0 {
        return 2 * n_wanted;
    }
    let need = (n_modes * pairs).div_ceil(found) + 4;
    need.clamp(n_wanted + 4, 2 * n_wanted)
}

/// Krylov options for `n_modes` modes (also used by the size guard).
pub fn options_for(n_modes: usize, target: ModeTarget) -> KrylovOptions {
    KrylovOptions::new(wanted_eigenvalues(n_modes, target))
}

/// The `n_modes` underdamped modes (Im λ > 0) nearest the target at spin `speed`
/// (`units::Hz` or `units::RadPerS`), sorted by damped frequency. Fewer are returned only when
/// the model has fewer.
pub fn modes_sparse(
    model: &SparseRotor,
    speed: impl Into<crate::units::RadPerS>,
    n_modes: usize,
    target: ModeTarget,
) -> Result<Vec<Mode>> {
    let speed_rad_s = speed.into().0;
    if !speed_rad_s.is_finite() {
        return Err(Error::invalid(
            "speed",
            format!("{speed_rad_s} rad/s is not finite"),
        ));
    }
    if n_modes == 0 {
        return Err(Error::invalid("modes", "need at least one mode"));
    }
    let f = model.n_dof();
    let norms = model.norms_at(speed_rad_s);
    let solver = ZSolver::new(model)?;
    let mut sigma = match target {
        ModeTarget::Lowest => C::new(0.0, 0.0),
        ModeTarget::NearHz(hz) => {
            if !hz.is_finite() {
                return Err(Error::invalid("shift", format!("{hz} Hz is not finite")));
            }
            C::new(0.0, 2.0 * PI * hz)
        }
    };
    let mut factor = solver.factor(sigma, speed_rad_s, "sparse modal analysis");
    let singular = match &factor {
        Err(_) => true,
        Ok(fz) => {
            let mut probe = vec![C::new(1.0, 0.0); f];
            !fz.solve_in_place(&mut probe)
        }
    };
    if singular && target == ModeTarget::Lowest {
        // a free rotor: Q(Ω) singular; shift by 1e-3 of the scale √(‖Q‖/‖M‖) along iω
        sigma = C::new(0.0, 1e-3 * (norms[2] / norms[0]).sqrt().max(1.0));
        factor = solver.factor(sigma, speed_rad_s, "sparse modal analysis");
    }
    let factor = factor?;
    let real_factor = if sigma.im == 0.0 {
        solver.factor_real(sigma.re, speed_rad_s, "sparse modal analysis")
    } else {
        None
    };
    let probes = whirl_probes_of(&model.dof_names);
    let mut n_wanted = wanted_eigenvalues(n_modes, target);
    loop {
        let mut opts = KrylovOptions::new(n_wanted.min(2 * f - 1));
        opts.basis = opts.basis.min(2 * f);
        if opts.n_wanted >= opts.basis {
            opts.n_wanted = opts.basis - 1;
        }
        let pairs = if sigma.im == 0.0 {
            // a real shift: real operator, real Krylov vectors, a real factor where banded
            let mut scratch = Vec::with_capacity(f);
            let mut solve = |y: &mut [f64]| match &real_factor {
                Some(Ok(rf)) => rf.solve_in_place(y),
                _ => factor.solve_real_in_place(y, &mut scratch),
            };
            match shift_invert_pairs(model, sigma.re, speed_rad_s, &mut solve, &opts) {
                Ok(p) => p,
                // a nearly double eigenvalue that does not settle in real arithmetic (or any
                // other failure): the complex iteration, which keeps converged Schur blocks
                Err(_) => {
                    let mut solve = |y: &mut [C]| factor.solve_in_place(y);
                    shift_invert_pairs(model, sigma, speed_rad_s, &mut solve, &opts)?
                }
            }
        } else {
            let mut solve = |y: &mut [C]| factor.solve_in_place(y);
            shift_invert_pairs(model, sigma, speed_rad_s, &mut solve, &opts)?
        };
        let lam_scale = pairs
            .iter()
            .map(|p| (sigma + 1.0 / p.value).norm())
            .fold(0.0, f64::max)
            .max(1e-300);
        let mut modes = Vec::new();
        for p in &pairs {
            let lam = sigma + 1.0 / p.value;
            if lam.im <= 1e-9 * lam_scale {
                continue;
            }
            let shape: Vec<C> = p.vector[..f].to_vec();
            let z = model.dynamic_stiffness_values(lam, speed_rad_s);
            let r = model.apply_values(&z, &shape);
            let residual = backward_error(&r, &shape, lam, norms);
            modes.push(build_mode(&probes, &model.bearing_jacobian, lam, shape, residual));
        }
        modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        let exhausted = opts.n_wanted + 1 >= 2 * f;
        if modes.len() >= n_modes || exhausted {
            if let ModeTarget::NearHz(hz) = target {
                modes.sort_by(|a, b| (a.freq_hz - hz).abs().total_cmp(&(b.freq_hz - hz).abs()));
                modes.truncate(n_modes);
                modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
            } else {
                modes.truncate(n_modes);
            }
            return Ok(modes);
        }
        n_wanted = match target {
            ModeTarget::Lowest => grown_request(n_wanted, pairs.len(), modes.len(), n_modes),
            // near a frequency the basis is small and overdamped eigenvalues cluster beside
            // the shift (the compressor near 80 Hz: 5 modes among 10 and among 16): doubling
            // reaches the count in one step more often than the proportional estimate
            ModeTarget::NearHz(_) => 2 * n_wanted,
        };
    }
}

/// Newton steps at most in [`mode_by_newton`] (from a guide one grid step away it needs 2–4).
const NEWTON_MAX_STEPS: usize = 8;

/// The last Newton step, relative to |λ|, at which [`mode_by_newton`] stops: the error after
/// it is of the order of its square (quadratic convergence), so λ is as accurate as the
/// eigenvalue's conditioning allows (the iterates of a nearly double pair wander at 1e-10).
const NEWTON_STEP_RTOL: f64 = 1e-10;

/// The mode continuing `guide` (a mode of the same model at a nearby speed) at spin `speed`,
/// by Newton's method on the quadratic eigenproblem T(λ)φ = 0, T(λ) = Q(Ω) + λP(Ω) + λ²M
/// (inverse iteration for nonlinear eigenproblems, Ruhe 1973): w = T(λ)⁻¹T′(λ)φ,
/// λ ← λ − 1/(φᴴw), φ ← w/‖w‖, from the guide's λ and shape — one banded LU per step instead
/// of a Krylov run. Converged when the last step was at most 1e-10|λ| and the pair's
/// backward error (computed with the matrices, as every mode's) is at most max(the guide's,
/// 1e-14): the standard the Krylov path is held to. `None` (use [`modes_sparse`] instead) when
/// that is not reached in 8 steps, or the result is not an underdamped eigenvalue within 20 % of the
/// guide's with a shape of MAC ≥ 0.9 with the guide's: a jump to another branch (the other
/// whirl of a nearly double pair) is refused, not returned.
pub fn mode_by_newton(
    model: &SparseRotor,
    speed: impl Into<crate::units::RadPerS>,
    guide: &Mode,
) -> Result<Option<Mode>> {
    let speed_rad_s = speed.into().0;
    let f = model.n_dof();
    if !speed_rad_s.is_finite() || guide.shape.len() != f {
        return Ok(None);
    }
    let norms = model.norms_at(speed_rad_s);
    let solver = ZSolver::new(model)?;
    let lam0 = guide.eigenvalue();
    let nx = guide.shape.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    if !(nx > 0.0 && nx.is_finite()) {
        return Ok(None);
    }
    let mut lam = lam0;
    let mut x: Vec<C> = guide.shape.iter().map(|c| c / nx).collect();
    let target = guide.residual.max(1e-14);
    let residual_of = |lam: C, x: &[C]| {
        let z = model.dynamic_stiffness_values(lam, speed_rad_s);
        backward_error(&model.apply_values(&z, x), x, lam, norms)
    };
    for _ in 0..NEWTON_MAX_STEPS {
        let Ok(fz) = solver.factor(lam, speed_rad_s, "Newton step") else {
            return Ok(None);
        };
        // w = T(λ)⁻¹ T′(λ) x, T′(λ) = P + 2λM (its values on the pattern)
        let mut w = model.apply_values(&model.shifted_damping_values(2.0 * lam, speed_rad_s), &x);
        if !fz.solve_in_place(&mut w) {
            return Ok(None);
        }
        let d: C = x.iter().zip(&w).map(|(a, b)| a.conj() * b).sum();
        let nw = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        if !(d.norm() > 0.0 && nw > 0.0 && nw.is_finite()) {
            return Ok(None);
        }
        let step = 1.0 / d;
        lam -= step;
        x.iter_mut().zip(&w).for_each(|(a, b)| *a = b / nw);
        if !(lam.re.is_finite() && lam.im.is_finite()) || (lam - lam0).norm() > 0.2 * lam0.norm() {
            return Ok(None);
        }
        let residual = residual_of(lam, &x);
        // both: a tiny backward error alone does not pin down a nearly double eigenvalue
        // (seen: 3e-17 after one step while λ still moved by 3e-10 relative)
        if residual <= target && step.norm() <= NEWTON_STEP_RTOL * lam.norm() {
            if lam.im <= 0.0 || super::modal::mac(&x, &guide.shape) < 0.9 {
                return Ok(None);
            }
            let probes = whirl_probes_of(&model.dof_names);
            return Ok(Some(build_mode(
                &probes,
                &model.bearing_jacobian,
                lam,
                x,
                residual,
            )));
        }
    }
    Ok(None)
}

/// The eigenpairs of largest |θ| of S = (A − σB)⁻¹B (module doc) with vectors of the field of
/// σ: for x = [x₁; x₂], u = −Z(σ)⁻¹((P + σM)x₁ + Mx₂), S x = [u; x₁ + σu]. `solve` applies
/// Z(σ)⁻¹ in place (false: not finite).
fn shift_invert_pairs<T: Field>(
    model: &SparseRotor,
    sigma: T,
    speed_rad_s: f64,
    solve: &mut dyn FnMut(&mut [T]) -> bool,
    opts: &KrylovOptions,
) -> Result<Vec<RitzPair>> {
    let f = model.n_dof();
    let shifted = model.shifted_damping_values(sigma, speed_rad_s);
    let mut apply = |x: &[T], y: &mut [T]| -> Result<()> {
        let (x1, x2) = x.split_at(f);
        let (y1, y2) = y.split_at_mut(f);
        model.apply_shift_invert_rhs(&shifted, x1, x2, y1);
        if !solve(y1) {
            return Err(Error::numerical(
                "sparse modal analysis",
                format!(
                    "Z(σ) is numerically singular at σ = {:.6e} (an eigenvalue at the shift)",
                    sigma.to_c()
                ),
            ));
        }
        for i in 0..f {
            y2[i] = x1[i] + sigma * y1[i];
        }
        Ok(())
    };
    let mut rng = crate::rng::Xoshiro256::seed_from_u64(11);
    let start: Vec<T> = (0..2 * f).map(|_| T::random(&mut rng)).collect();
    largest_eigenpairs(2 * f, &mut apply, start, opts)
}

#[cfg(test)]
mod tests {
    use super::grown_request;

    /// The second request follows the slots per mode seen in the first; it grows by at least
    /// 4 and at most doubles (doubles when no mode was found).
    #[test]
    fn grown_request_follows_the_slots_per_mode() {
        // compressor at rest: 15 modes among 36 eigenvalues, 16 needed → ⌈16·36/15⌉ + 4
        assert_eq!(grown_request(36, 36, 15, 16), 43);
        assert_eq!(grown_request(36, 36, 0, 16), 72);
        // one short of 10 among 10: at least 4 more
        assert_eq!(grown_request(10, 10, 9, 10), 16);
        assert_eq!(grown_request(10, 10, 1, 10), 20);
        assert_eq!(grown_request(40, 40, 19, 20), 47);
    }
}
