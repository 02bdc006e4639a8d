//! Ritz (modal) reduction of a rotor model, as the paper does in §6.1 with two mode shapes:
//! q ≈ Φ η with Φ the n lowest undamped, mass-normalised modes at a reference speed,
//!
//! (Q_s(Ω_ref)) φ = ω² M φ,  Φᵀ M Φ = I,  Q_s = (Q + Qᵀ)/2 (cross-coupling left out of the basis),
//!
//! giving the reduced model M_r = ΦᵀMΦ (= I), D_r = ΦᵀDΦ, G_r = ΦᵀGΦ, Q_r = ΦᵀQΦ, the
//! reduced bearing Jacobian J_L·Φ (eq. 24), the unbalance Φᵀu and the speed-dependent
//! bearing terms with their maps projected (T_r = ΦᵀT). All of D, G, the cross-coupling and
//! speed dependence are kept (projected); what is lost is the motion outside span Φ — modes
//! above the cut and the static flexibility of the truncated modes.

use super::model::{RotorModel, SpeedTerm};
use crate::error::{Error, Result};
use faer::{Mat, Side};

/// A reduced model and its basis.
#[derive(Debug, Clone)]
pub struct Reduction {
    /// The reduced model (coordinates `mode1` … `mode<n>`).
    pub model: RotorModel,
    /// Φ (f×n), mass-normalised.
    pub basis: Mat<f64>,
    /// Undamped natural frequencies of the kept modes at the reference speed, Hz.
    pub freqs_hz: Vec<f64>,
}

/// Mass-normalised eigenvectors of K φ = ω² M φ (M symmetric positive definite, K
/// symmetric), ascending: M = L Lᵀ, C = L⁻¹ K L⁻ᵀ = V Λ Vᵀ, Φ = L⁻ᵀ V, so ΦᵀMΦ = I.
fn mass_normalised_modes(m: &Mat<f64>, k: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>)> {
    let f = m.nrows();
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| Error::numerical("modal reduction", "M is not positive definite"))?;
    let l = llt.L();
    let mut x = k.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let c = Mat::<f64>::from_fn(f, f, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::numerical("modal reduction", format!("eigen-decomposition failed: {e:?}")))?;
    let mut phi = evd.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(phi.as_mut());
    Ok(((0..f).map(|i| evd.S()[i]).collect(), phi))
}

/// Reduce `model` to its `n_modes` lowest undamped modes at `ref_speed` (`Hz(..)` or
/// `RadPerS(..)`, [`crate::units`]).
pub fn ritz_reduce(
    model: &RotorModel,
    n_modes: usize,
    ref_speed: impl Into<crate::units::RadPerS>,
) -> Result<Reduction> {
    reduce_impl(model, n_modes, ref_speed.into().0, false)
}

/// As [`ritz_reduce`], with the basis augmented by the static deflection shapes of the two
/// actuator forces, Q_s⁻¹ J_Lᵀ (modal truncation augmentation): the reduced model then has
/// `n_modes + 2` coordinates and reproduces the static compliance at the actuator bearing,
/// J_L Q_s⁻¹ J_Lᵀ, exactly — the truncated modes' contribution that a controller acting at
/// the bearing would otherwise miss. The basis is re-diagonalised (Rayleigh–Ritz on the
/// subspace), so the coordinates stay mass-normalised modes; the two extra ones lie above
/// the kept modes. Needs Q_s nonsingular (a supported rotor).
pub fn ritz_reduce_static_corrected(
    model: &RotorModel,
    n_modes: usize,
    ref_speed: impl Into<crate::units::RadPerS>,
) -> Result<Reduction> {
    reduce_impl(model, n_modes, ref_speed.into().0, true)
}

fn reduce_impl(model: &RotorModel, n_modes: usize, ref_speed_rad_s: f64, correct: bool) -> Result<Reduction> {
    let f = model.n_dof();
    let extra = if correct { 2 } else { 0 };
    if n_modes == 0 || n_modes + extra > f {
        return Err(Error::invalid(
            "modes",
            format!(
                "{n_modes}: must be in 1..={} (the model's {f} coordinates{})",
                f - extra,
                if correct { " less the 2 static shapes" } else { "" }
            ),
        ));
    }
    let q = model.stiffness_at(ref_speed_rad_s);
    let qs = Mat::<f64>::from_fn(f, f, |i, j| 0.5 * (q[(i, j)] + q[(j, i)]));
    let (vals, all) = mass_normalised_modes(&model.mass, &qs)?;
    let mut phi = Mat::<f64>::from_fn(f, n_modes, |i, j| all[(i, j)]);
    let mut s: Vec<f64> = vals[..n_modes].to_vec();
    if correct {
        let static_shapes =
            crate::lti::freq_response::solve_dense_real(&qs, &model.bearing_jacobian.transpose().to_owned())
                .ok_or_else(|| {
                    Error::numerical("static correction", "Q is singular (the rotor is not supported)")
                })?;
        let t = Mat::<f64>::from_fn(f, n_modes + 2, |i, j| {
            if j < n_modes {
                phi[(i, j)]
            } else {
                static_shapes[(i, j - n_modes)]
            }
        });
        let ms = t.transpose() * &model.mass * &t;
        let ks = t.transpose() * &qs * &t;
        let (sv, psi) = mass_normalised_modes(&ms, &ks)?;
        phi = &t * &psi;
        s = sv;
    }
    let n_modes = n_modes + extra;
    let freqs_hz = (0..n_modes)
        .map(|k| s[k].max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    let pt = phi.transpose();
    let project = |m: &Mat<f64>| -> Mat<f64> { pt * m * &phi };
    let unbalance = (0..n_modes)
        .map(|k| (0..f).map(|i| model.unbalance[i] * phi[(i, k)]).sum())
        .collect();
    let speed_terms = model
        .speed_terms
        .iter()
        .map(|t| SpeedTerm {
            name: t.name.clone(),
            map: pt * &t.map,
            speeds_rad_s: t.speeds_rad_s.clone(),
            stiffness: t.stiffness.clone(),
            damping: t.damping.clone(),
        })
        .collect();
    let reduced = RotorModel {
        mass: project(&model.mass),
        damping: project(&model.damping),
        gyroscopic: project(&model.gyroscopic),
        stiffness: project(&model.stiffness),
        bearing_jacobian: &model.bearing_jacobian * &phi,
        unbalance,
        dof_names: (1..=n_modes).map(|k| format!("mode{k}")).collect(),
        speed_terms,
    };
    // symmetrise M_r (ΦᵀMΦ = I up to rounding) so validation's symmetry check is exact
    let mut reduced = reduced;
    let mr = reduced.mass.clone();
    reduced.mass = Mat::from_fn(n_modes, n_modes, |i, j| 0.5 * (mr[(i, j)] + mr[(j, i)]));
    reduced.validate()?;
    Ok(Reduction {
        model: reduced,
        basis: phi,
        freqs_hz,
    })
}
