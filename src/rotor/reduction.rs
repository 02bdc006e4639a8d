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
/// subspace), so the coordinates stay mass-normalised modes; the extra ones (up to two: a static
/// shape already inside span Φ adds nothing and is left out) lie above
/// the kept modes. The static shapes are formed from the truncated modes (residual
/// flexibility), so a rotor whose only support is the actuator (Q_s singular) works too.
pub fn ritz_reduce_static_corrected(
    model: &RotorModel,
    n_modes: usize,
    ref_speed: impl Into<crate::units::RadPerS>,
) -> Result<Reduction> {
    reduce_impl(model, n_modes, ref_speed.into().0, true)
}

/// The static shapes of the actuator forces that the kept modes miss: the residual flexibility
/// of the truncated elastic modes applied to J_Lᵀ,
///
/// S = Σ_{k ≥ n, λ_k > 0} φ_k (φ_kᵀ J_Lᵀ) / λ_k,
///
/// which for a supported rotor is Q⁻¹J_Lᵀ − Φ Λ⁻¹ Φᵀ J_Lᵀ (the static shapes minus their part in
/// span Φ), so span [Φ, S] ∋ Q⁻¹J_Lᵀ. Written with the modes instead of a solve with Q, it also
/// serves a rotor held only by the actuator (rigid-body modes with λ = 0, Q singular): those
/// modes are left out of the sum (λ_k ≤ 1e-10 max λ) — kept among the lowest n, they are in Φ.
fn residual_flexibility_shapes(vals: &[f64], all: &Mat<f64>, n_modes: usize, j_l: &Mat<f64>) -> Mat<f64> {
    let f = all.nrows();
    let lam_max = vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut out = Mat::<f64>::zeros(f, j_l.nrows());
    for k in n_modes..vals.len() {
        if vals[k] <= 1e-10 * lam_max {
            continue;
        }
        for c in 0..j_l.nrows() {
            // φ_kᵀ J_Lᵀ e_c = (J_L φ_k)_c
            let proj: f64 = (0..f).map(|i| j_l[(c, i)] * all[(i, k)]).sum::<f64>() / vals[k];
            for i in 0..f {
                out[(i, c)] += all[(i, k)] * proj;
            }
        }
    }
    out
}

/// `[Φ, S']`: the M-orthonormal modes Φ and the static shapes S made M-orthonormal to Φ and to
/// each other by modified Gram–Schmidt in the M inner product (twice, for orthogonality to
/// rounding). A static shape whose part outside span Φ (and the shapes before it) is below
/// 1e-8 of its M-norm is already represented by the basis and left out: it would only make
/// the reduced mass matrix singular. So TᵀMT = I and span T ⊇ span [Φ, S].
fn augmented_basis(m: &Mat<f64>, phi: &Mat<f64>, shapes: &Mat<f64>) -> Mat<f64> {
    let f = m.nrows();
    let m_dot = |a: &[f64], b: &[f64]| -> f64 {
        let mut acc = 0.0;
        for i in 0..f {
            let mut row = 0.0;
            for j in 0..f {
                row += m[(i, j)] * b[j];
            }
            acc += a[i] * row;
        }
        acc
    };
    let mut cols: Vec<Vec<f64>> = (0..phi.ncols())
        .map(|j| (0..f).map(|i| phi[(i, j)]).collect())
        .collect();
    for j in 0..shapes.ncols() {
        let mut v: Vec<f64> = (0..f).map(|i| shapes[(i, j)]).collect();
        let norm0 = m_dot(&v, &v).sqrt();
        if !(norm0.is_finite() && norm0 > 0.0) {
            continue;
        }
        for _pass in 0..2 {
            for c in &cols {
                let r = m_dot(c, &v);
                for i in 0..f {
                    v[i] -= r * c[i];
                }
            }
        }
        let norm = m_dot(&v, &v).sqrt();
        if norm > 1e-8 * norm0 {
            cols.push(v.iter().map(|x| x / norm).collect());
        }
    }
    Mat::<f64>::from_fn(f, cols.len(), |i, j| cols[j][i])
}

fn reduce_impl(model: &RotorModel, n_modes: usize, ref_speed_rad_s: f64, correct: bool) -> Result<Reduction> {
    let f = model.n_dof();
    let extra = if correct { 2 } else { 0 };
    if n_modes == 0 || n_modes + extra > f {
        return Err(Error::invalid(
            "modes",
            format!(
                "{n_modes}: must be in 1..={} (the model's {f} coordinates{})",
                f.saturating_sub(extra),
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
        let static_shapes = residual_flexibility_shapes(&vals, &all, n_modes, &model.bearing_jacobian);
        let t = augmented_basis(&model.mass, &phi, &static_shapes);
        let ks = t.transpose() * &qs * &t;
        let ks = Mat::<f64>::from_fn(t.ncols(), t.ncols(), |i, j| 0.5 * (ks[(i, j)] + ks[(j, i)]));
        // TᵀMT = I by construction: the Rayleigh–Ritz problem is the ordinary one of TᵀQT.
        let evd = ks.self_adjoint_eigen(Side::Lower).map_err(|e| {
            Error::numerical("static correction", format!("eigen-decomposition failed: {e:?}"))
        })?;
        phi = &t * evd.U();
        s = (0..t.ncols()).map(|i| evd.S()[i]).collect();
    }
    let n_modes = phi.ncols();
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
            interpolation: t.interpolation,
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
