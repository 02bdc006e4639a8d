//! Damped eigen-analysis of the rotor at a spin speed (eq. 22 with h = 0):
//! (λ² M + λ P(Ω) + Q(Ω)) φ = 0, solved through the first-order companion form
//! A = [[0, I], [−M⁻¹Q, −M⁻¹P]] and a dense eigen-decomposition (faer `Mat::eigen`).
//!
//! Each underdamped mode is reported with its eigenvalue λ (re 1/s, im rad/s), damped
//! frequency Im λ/2π (Hz), damping ratio ζ = −Re λ/|λ|, logarithmic decrement
//! δ = −2π Re λ/Im λ, whirl direction and the (complex) mode shape.
//!
//! Whirl: at a node with complex amplitudes X, Y (x = Re(X e^{λt}), …) the orbit splits into a
//! forward circle of radius |X + iY|/2 (turning from x to y, with the spin) and a backward one
//! of radius |X − iY|/2. A mode is forward (backward) when every node that moves is forward
//! (backward), mixed when both occur, linear when every orbit is a straight line. Nodes are the `x<k>`/`y<k>` coordinate pairs; a model without
//! such names (matrix form, reduced model) uses the actuator bearing x_L, y_L = J_L q.

use super::model::RotorModel;
use crate::error::{Error, Result};
use crate::lti::balance::balance_in_place;
use crate::lti::freq_response::solve_dense_real_par;
use faer::Mat;
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// Direction of whirl of a mode, relative to the spin (from x towards y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    /// All nodes whirl with the spin.
    Forward,
    /// All nodes whirl against the spin.
    Backward,
    /// Some nodes forward, some backward (anisotropic supports).
    Mixed,
    /// Every node moves on a straight line (e.g. an anisotropic rotor at rest): no direction.
    Linear,
}

impl Whirl {
    /// `forward`, `backward` or `mixed`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
            Whirl::Linear => "linear",
        }
    }
}

/// One damped mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Real part of λ, 1/s.
    pub eigenvalue_re: f64,
    /// Imaginary part of λ, rad/s (> 0).
    pub eigenvalue_im_rad_s: f64,
    /// Damped natural frequency Im λ/2π, Hz.
    pub freq_hz: f64,
    /// Undamped natural frequency |λ|/2π, Hz.
    pub natural_freq_hz: f64,
    /// ζ = −Re λ/|λ|.
    pub damping_ratio: f64,
    /// δ = −2π Re λ/Im λ.
    pub log_dec: f64,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Backward error of the eigenpair (λ, φ) of the quadratic problem,
    /// ‖(λ²M + λP + Q)φ‖₁ / ((|λ|²‖M‖₁ + |λ|‖P‖₁ + ‖Q‖₁)‖φ‖₁): the relative change of the
    /// matrices for which the pair is exact (≈ 1e-16 × a small factor when fully accurate).
    pub residual: f64,
    /// Displacement part of the eigenvector (f entries), scaled so that its largest
    /// translation (`x<k>`/`y<k>` coordinate; any coordinate if there are none) is 1 (real).
    #[serde(skip)]
    pub shape: Vec<Complex64>,
}

impl Mode {
    /// λ as a complex number.
    pub fn eigenvalue(&self) -> Complex64 {
        Complex64::new(self.eigenvalue_re, self.eigenvalue_im_rad_s)
    }
}

/// The x/y coordinate pairs used for whirl classification, as rows of 2×f maps.
pub fn whirl_probes(model: &RotorModel) -> Vec<(usize, usize)> {
    whirl_probes_of(&model.dof_names)
}

/// The `x<k>`/`y<k>` index pairs among coordinate names `names` (O(f) with a hash map).
pub fn whirl_probes_of(names: &[String]) -> Vec<(usize, usize)> {
    let index: std::collections::HashMap<&str, usize> =
        names.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
    let mut pairs = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if let Some(rest) = name.strip_prefix('x') {
            if let Some(&j) = index.get(format!("y{rest}").as_str()) {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// Classify the whirl of a mode shape.
pub fn classify_whirl(model: &RotorModel, shape: &[Complex64]) -> Whirl {
    classify_whirl_with(&whirl_probes(model), &model.bearing_jacobian, shape)
}

/// Classify the whirl of `shape` from the x/y pairs `pairs` (or, if there are none, from the
/// actuator bearing J_L = `bearing_jacobian`).
pub fn classify_whirl_with(
    pairs: &[(usize, usize)],
    bearing_jacobian: &Mat<f64>,
    shape: &[Complex64],
) -> Whirl {
    let i = Complex64::new(0.0, 1.0);
    let amps: Vec<(f64, f64)> = if pairs.is_empty() {
        let j = bearing_jacobian;
        let row = |r: usize| -> Complex64 { (0..shape.len()).map(|k| shape[k] * j[(r, k)]).sum() };
        let (x, y) = (row(0), row(1));
        vec![((x + i * y).norm(), (x - i * y).norm())]
    } else {
        pairs
            .iter()
            .map(|&(a, b)| ((shape[a] + i * shape[b]).norm(), (shape[a] - i * shape[b]).norm()))
            .collect()
    };
    let biggest = amps.iter().map(|(f, b)| f + b).fold(0.0, f64::max);
    if biggest == 0.0 {
        return Whirl::Linear;
    }
    let (mut fwd, mut bwd) = (false, false);
    for (f, b) in amps {
        // nodes that hardly move (1e-4 of the largest orbit) or whose orbit is a line to
        // 1e-6 do not decide the direction
        if f + b < 1e-4 * biggest || (f - b).abs() <= 1e-6 * (f + b) {
            continue;
        }
        if f > b {
            fwd = true;
        } else {
            bwd = true;
        }
    }
    match (fwd, bwd) {
        (true, false) => Whirl::Forward,
        (false, true) => Whirl::Backward,
        (true, true) => Whirl::Mixed,
        (false, false) => Whirl::Linear,
    }
}

/// All underdamped modes (Im λ > 0) at spin speed `speed_rad_s`, sorted by damped frequency.
/// Overdamped (real) eigenvalues and rigid-body zeros are not modes and are left out.
///
/// `speed` is `Hz(..)` or `RadPerS(..)` ([`crate::units`]).
pub fn modes_at(model: &RotorModel, speed: impl Into<crate::units::RadPerS>) -> Result<Vec<Mode>> {
    modes_at_par(model, speed.into().0, faer::get_global_parallelism())
}

/// [`modes_at`] with faer's parallelism given explicitly (sweeps over speeds pass `Par::Seq`).
pub(crate) fn modes_at_par(model: &RotorModel, speed_rad_s: f64, par: faer::Par) -> Result<Vec<Mode>> {
    crate::limits::check_memory(
        "rotor modal analysis",
        crate::limits::dense_eigen_bytes(2 * model.n_dof()),
        &format!(
            "the dense eigen-decomposition of {} states is too large; use fewer shaft elements",
            2 * model.n_dof()
        ),
    )?;
    if !speed_rad_s.is_finite() {
        return Err(Error::invalid(
            "speed",
            format!("{speed_rad_s} rad/s is not finite"),
        ));
    }
    let f = model.n_dof();
    let q = model.stiffness_at(speed_rad_s);
    let p = model.damping_at(speed_rad_s);
    let mut rhs = Mat::<f64>::zeros(f, 2 * f);
    for i in 0..f {
        for j in 0..f {
            rhs[(i, j)] = q[(i, j)];
            rhs[(i, f + j)] = p[(i, j)];
        }
    }
    let minv = solve_dense_real_par(&model.mass, &rhs, par)
        .ok_or_else(|| Error::numerical("modal analysis", "the mass matrix M is singular"))?;
    let a = Mat::<f64>::from_fn(2 * f, 2 * f, |i, j| {
        if i < f {
            if j == f + i {
                1.0
            } else {
                0.0
            }
        } else {
            -minv[(i - f, j)]
        }
    });
    // exact power-of-two balancing: the blocks of A differ by ω² (1e8…1e14 for a stiff
    // shaft), which costs the unbalanced QR algorithm most of its digits
    let mut a = a;
    let d = balance_in_place(&mut a);
    let (s, u) = crate::lti::dense::eigen_real(a.as_ref(), par)
        .map_err(|e| Error::numerical("modal analysis", format!("eigen-decomposition failed: {e:?}")))?;
    let lam_scale = (0..2 * f).map(|k| s[k].norm()).fold(0.0, f64::max).max(1e-300);
    let probes = whirl_probes(model);
    let norm1 = |m: &Mat<f64>| -> f64 {
        (0..f)
            .map(|j| (0..f).map(|i| m[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let norms = [norm1(&model.mass), norm1(&p), norm1(&q)];
    let mut modes = Vec::new();
    for k in 0..2 * f {
        let lam: Complex64 = s[k];
        if lam.im <= 1e-9 * lam_scale {
            continue;
        }
        let shape: Vec<Complex64> = (0..f).map(|i| u[(i, k)] * d[i]).collect();
        let mut r = vec![Complex64::new(0.0, 0.0); f];
        for j in 0..f {
            let x = shape[j];
            for i in 0..f {
                r[i] += (q[(i, j)] + lam * (p[(i, j)] + lam * model.mass[(i, j)])) * x;
            }
        }
        let residual = backward_error(&r, &shape, lam, norms);
        modes.push(build_mode(&probes, &model.bearing_jacobian, lam, shape, residual));
    }
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(modes)
}

/// ‖r‖₁ / ((|λ|²‖M‖ + |λ|‖P‖ + ‖Q‖)‖φ‖₁) for the residual r = (λ²M + λP + Q)φ and the norms
/// `[‖M‖, ‖P‖, ‖Q‖]`.
pub fn backward_error(r: &[Complex64], shape: &[Complex64], lam: Complex64, norms: [f64; 3]) -> f64 {
    let l = lam.norm();
    let rn: f64 = r.iter().map(|c| c.norm()).sum();
    let xn: f64 = shape.iter().map(|c| c.norm()).sum();
    rn / ((l * l * norms[0] + l * norms[1] + norms[2]) * xn).max(f64::MIN_POSITIVE)
}

/// A [`Mode`] from the eigenvalue `lam` and the displacement part `shape` of its eigenvector:
/// the shape is scaled so that its largest translation (of the x/y pairs `probes`; any
/// coordinate if there are none) is 1, the whirl classified.
pub fn build_mode(
    probes: &[(usize, usize)],
    bearing_jacobian: &Mat<f64>,
    lam: Complex64,
    mut shape: Vec<Complex64>,
    residual: f64,
) -> Mode {
    let mut imax = 0;
    let mut best = -1.0;
    let mut consider = |i: usize, c: Complex64| {
        if c.norm() > best {
            best = c.norm();
            imax = i;
        }
    };
    if probes.is_empty() {
        for (i, c) in shape.iter().enumerate() {
            consider(i, *c);
        }
    } else {
        for &(a, b) in probes {
            consider(a, shape[a]);
            consider(b, shape[b]);
        }
    }
    let pivot = shape[imax];
    if pivot.norm() > 0.0 {
        for c in shape.iter_mut() {
            *c /= pivot;
        }
    }
    let whirl = classify_whirl_with(probes, bearing_jacobian, &shape);
    Mode {
        eigenvalue_re: lam.re,
        eigenvalue_im_rad_s: lam.im,
        freq_hz: lam.im / (2.0 * PI),
        natural_freq_hz: lam.norm() / (2.0 * PI),
        damping_ratio: -lam.re / lam.norm(),
        log_dec: -2.0 * PI * lam.re / lam.im,
        whirl,
        residual,
        shape,
    }
}

/// Modal assurance criterion |aᴴb|²/(|a|²|b|²) between two complex shapes (1 = same shape).
pub fn mac(a: &[Complex64], b: &[Complex64]) -> f64 {
    let ab: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab.norm_sqr() / (aa * bb)
    }
}
