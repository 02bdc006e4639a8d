//! Controllers for the coupled system: static output feedback `u = −K y` on the measured
//! outputs `y = [x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy]` (the paper's "constant controller", §6.2),
//! given by the user or designed at one rotor speed, and full-state LQR for reference.
//!
//! **Cost.** `J = E ∫ (E_mech(t)/E_ref + |u(t)|²/U_ref²) dt` with the rotor's mechanical energy
//! `E_mech = ½(q̇ᵀ M q̇ + qᵀ Q̄ q)` (Q̄ of eq. 30, symmetric part), `E_ref = ½ c_L x_ref²` (the
//! membrane deflected by `displacement_ref_m`) and `U_ref = voltage_ref_v`; the expectation is
//! over initial states with covariance `X₀ = B_f W B_fᵀ + w_eq X_eq + ε E`: W spans the unbalance
//! forcing (Re u, Im u) of the rotor, so the design targets the unbalance response; X_eq puts
//! initial velocities with covariance M⁻¹ (equal kinetic energy in every mode, so that the
//! weakly excited nutation mode counts too); ε (1e-3 of the largest diagonal entry, in balanced
//! coordinates) keeps X₀ > 0. Energy weighting makes the
//! cost independent of the rotor's coordinates (FE nodes or modal).
//!
//! **Static output feedback** (Levine & Athans 1970; the descent iteration of Anderson & Moore,
//! *Optimal Control*, 1990, §13): for a stabilising K, `A_c = A − B K C`,
//! `A_cᵀ P + P A_c + Q + Cᵀ Kᵀ R K C = 0`, `A_c L + L A_cᵀ + X₀ = 0`, `J = tr(P X₀)`; the update
//! `K⁺ = R⁻¹ Bᵀ P L Cᵀ (C L Cᵀ)⁻¹` (row by row on the allowed entries for a decentralised gain,
//! R diagonal) is applied with step α ∈ {1, ½, ¼, …} chosen so that A_c stays stable and J
//! decreases. The start is K = 0 (the passive actuator) when the open loop is stable, or a user
//! gain; an unstable start is refused. The design is done in balanced coordinates (exact
//! power-of-two scaling of the states, outputs and inputs) and mapped back.
//!
//! **LQR**: `K = R⁻¹ Bᵀ X` from the CARE ([`crate::lti::riccati::care`]) with the same cost,
//! needing the full state.

use super::coupled::{check_gain_shape, CoupledSystem, Measured};
use crate::actuator::ActuatorParams;
use crate::error::{require_positive, Error, Result};
use crate::lti::freq_response::solve_dense_real;
use crate::lti::riccati::{care, lyapunov};
use crate::rotor::RotorModel;
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which entries of the 2×6 gain may be non-zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum GainStructure {
    /// U_Vx from (x_L, ẋ_L, ΔP_Vx) only, U_Vy from (y_L, ẏ_L, ΔP_Vy) only.
    Decentralised,
    /// All 12 entries.
    Full,
}

impl GainStructure {
    /// Whether entry (row, col) of K is free.
    pub fn allowed(&self, row: usize, col: usize) -> bool {
        match self {
            GainStructure::Full => true,
            GainStructure::Decentralised => col % 2 == row,
        }
    }
}

/// Design weights (file form: table `[design]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignWeights {
    /// x_ref, m: a rotor energy equal to the membrane's at this deflection costs as much as
    /// `voltage_ref_v` on one valve.
    pub displacement_ref_m: f64,
    /// U_ref, V.
    pub voltage_ref_v: f64,
    /// Weight of the equipartition part of X₀ (initial velocities with covariance ∝ M⁻¹, equal
    /// kinetic energy in every mode) relative to the unbalance part (both normalised to the same
    /// largest diagonal entry). 0 = unbalance direction only.
    pub equipartition_weight: f64,
    /// Gain structure.
    pub structure: GainStructure,
    /// Maximum descent iterations.
    pub max_iterations: usize,
}

impl Default for DesignWeights {
    /// x_ref = 0.3 mm, U_ref = 1 V, equipartition weight 100, decentralised, 300 iterations
    /// (chosen on the default rotor so that both resonance peaks drop and U_V stays < 1 V).
    fn default() -> Self {
        DesignWeights {
            displacement_ref_m: 3e-4,
            equipartition_weight: 100.0,
            voltage_ref_v: 1.0,
            structure: GainStructure::Decentralised,
            max_iterations: 300,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    design: DesignWeights,
}

impl DesignWeights {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        require_positive("displacement_ref_m", self.displacement_ref_m)?;
        require_positive("voltage_ref_v", self.voltage_ref_v)?;
        crate::error::require_non_negative("equipartition_weight", self.equipartition_weight)?;
        if self.max_iterations == 0 {
            return Err(Error::invalid("max_iterations", "must be >= 1"));
        }
        Ok(())
    }

    /// Load a `[design]` table.
    pub fn load(path: &Path) -> Result<Self> {
        let f: WeightsFile = crate::io::load_toml(path)?;
        f.design.validate().map_err(|e| e.in_file(path))?;
        Ok(f.design)
    }
}

/// A static output-feedback controller `u = −K y` with how it was obtained.
#[derive(Debug, Clone)]
pub struct StaticGain {
    /// K, 2×6 (rows U_Vx, U_Vy; columns [`Measured::NAMES`]), units V/m, V·s/m, V/Pa.
    pub gain: Mat<f64>,
    /// Rotor speed the design was done at, Hz.
    pub design_speed_hz: Option<f64>,
    /// Cost J of the final gain (None for a given gain).
    pub cost: Option<f64>,
    /// Cost J of the starting gain.
    pub initial_cost: Option<f64>,
    /// Descent iterations used.
    pub iterations: usize,
}

/// File form of a gain: `gain = [[…6…], […6…]]` plus optional metadata.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainFile {
    /// Rows U_Vx, U_Vy; columns x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy (SI: V/m, V·s/m, V/Pa).
    pub gain: Vec<Vec<f64>>,
    /// Design speed, Hz (informative).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_speed_hz: Option<f64>,
    /// Column names; when present they must be exactly [`Measured::NAMES`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<String>>,
    /// Cost J of the design (informative).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<f64>,
}

impl StaticGain {
    /// Wrap a user gain, checking its shape (2×6) and finiteness.
    pub fn given(gain: Mat<f64>) -> Result<Self> {
        check_gain_shape(&gain)?;
        Ok(StaticGain {
            gain,
            design_speed_hz: None,
            cost: None,
            initial_cost: None,
            iterations: 0,
        })
    }

    /// Parse a gain file (`origin` names it in errors).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let f: GainFile = crate::io::from_toml_str(text, origin)?;
        if let Some(names) = &f.outputs {
            if names
                .iter()
                .map(String::as_str)
                .ne(Measured::NAMES.iter().copied())
            {
                return Err(Error::Parse {
                    file: origin.into(),
                    message: format!(
                        "`outputs` must be {:?} (in this order), got {names:?}",
                        Measured::NAMES
                    ),
                });
            }
        }
        let rows = f.gain.len();
        let bad_row = f.gain.iter().position(|r| r.len() != Measured::COUNT);
        if rows != 2 || bad_row.is_some() {
            let cols = bad_row.map(|i| f.gain[i].len()).unwrap_or(Measured::COUNT);
            return Err(Error::Parse {
                file: origin.into(),
                message: format!(
                    "`gain` must be 2 rows (U_Vx, U_Vy) of 6 numbers ({}), got {rows} rows{}",
                    Measured::NAMES.join(", "),
                    bad_row
                        .map(|i| format!(", row {i} has {cols}"))
                        .unwrap_or_default()
                ),
            });
        }
        let k = Mat::from_fn(2, Measured::COUNT, |i, j| f.gain[i][j]);
        let mut g = StaticGain::given(k).map_err(|e| Error::Parse {
            file: origin.into(),
            message: e.to_string(),
        })?;
        g.design_speed_hz = f.design_speed_hz;
        g.cost = f.cost;
        Ok(g)
    }

    /// Load a gain file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The file form.
    pub fn to_file(&self) -> GainFile {
        GainFile {
            gain: (0..2)
                .map(|i| (0..Measured::COUNT).map(|j| self.gain[(i, j)]).collect())
                .collect(),
            design_speed_hz: self.design_speed_hz,
            outputs: Some(Measured::NAMES.iter().map(|s| s.to_string()).collect()),
            cost: self.cost,
        }
    }

    /// TOML text of [`StaticGain::to_file`].
    pub fn to_toml_string(&self) -> Result<String> {
        crate::io::to_toml_string(&self.to_file())
    }
}

/// The LQ problem in balanced coordinates.
struct Scaled {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    q: Mat<f64>,
    r_diag: Vec<f64>,
    x0: Mat<f64>,
    /// z = diag(t) z̃.
    t: Vec<f64>,
    /// u = diag(su) ũ.
    su: Vec<f64>,
    /// y = diag(sy) ỹ.
    sy: Vec<f64>,
}

fn pow2_near(x: f64) -> f64 {
    if x > 0.0 && x.is_finite() {
        2f64.powi(x.log2().round() as i32)
    } else {
        1.0
    }
}

fn scaled_problem(
    cs: &CoupledSystem,
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    w: &DesignWeights,
) -> Result<Scaled> {
    let lay = cs.layout;
    let (n, f) = (lay.n(), lay.f);
    let plant = &cs.plant;
    let cy = plant.c.subrows(0, Measured::COUNT).to_owned();
    // Physical weights.
    let omega = cs.speed_rad_s;
    let jl = rotor.bearing_jacobian();
    let q_bar = rotor.stiffness_at(omega) + jl.transpose() * jl * faer::Scale(actuator.c_l_n_per_m);
    let e_ref2 = actuator.c_l_n_per_m * w.displacement_ref_m.powi(2); // 2 E_ref
    let mut q = Mat::<f64>::zeros(n, n);
    for i in 0..f {
        for j in 0..f {
            q[(lay.q() + i, lay.q() + j)] = 0.5 * (q_bar[(i, j)] + q_bar[(j, i)]) / e_ref2;
            q[(lay.qd() + i, lay.qd() + j)] = rotor.mass()[(i, j)] / e_ref2;
        }
    }
    let u = rotor.unbalance();
    let wcol = Mat::from_fn(f, 2, |i, j| if j == 0 { u[i].re } else { u[i].im });
    let bw = &cs.b_force * &wcol;
    // Balance the states on A (exact powers of two).
    let mut ab = plant.a.clone();
    let t = crate::lti::balance::balance_in_place(&mut ab);
    let b = Mat::from_fn(n, 2, |i, j| plant.b[(i, j)] / t[i]);
    let c0 = Mat::from_fn(Measured::COUNT, n, |i, j| cy[(i, j)] * t[j]);
    let su: Vec<f64> = (0..2)
        .map(|j| 1.0 / pow2_near((0..n).map(|i| b[(i, j)].abs()).fold(0.0, f64::max)))
        .collect();
    let sy: Vec<f64> = (0..Measured::COUNT)
        .map(|i| pow2_near((0..n).map(|j| c0[(i, j)].abs()).fold(0.0, f64::max)))
        .collect();
    let b = Mat::from_fn(n, 2, |i, j| b[(i, j)] * su[j]);
    let c = Mat::from_fn(Measured::COUNT, n, |i, j| c0[(i, j)] / sy[i]);
    let mut qs = Mat::from_fn(n, n, |i, j| q[(i, j)] * t[i] * t[j]);
    let r_diag: Vec<f64> = su.iter().map(|s| s * s / w.voltage_ref_v.powi(2)).collect();
    let bws = Mat::from_fn(n, 2, |i, j| bw[(i, j)] / t[i]);
    let mut x0 = &bws * bws.transpose();
    if (0..n).all(|i| x0[(i, i)] <= 0.0) {
        return Err(Error::invalid(
            "controller design",
            "the rotor has no unbalance: the design needs the unbalance distribution to weight the cost",
        ));
    }
    if w.equipartition_weight > 0.0 {
        // Equipartition: initial velocities with covariance M⁻¹ (equal kinetic energy per mode).
        let minv = solve_dense_real(rotor.mass(), &Mat::<f64>::identity(f, f))
            .ok_or_else(|| Error::numerical("controller design", "the rotor mass matrix is singular"))?;
        let scale = (0..n).map(|i| x0[(i, i)]).fold(0.0, f64::max)
            / (0..f)
                .map(|i| minv[(i, i)] / (t[lay.qd() + i] * t[lay.qd() + i]))
                .fold(0.0, f64::max);
        let wgt = w.equipartition_weight;
        for i in 0..f {
            for j in 0..f {
                x0[(lay.qd() + i, lay.qd() + j)] +=
                    wgt * scale * minv[(i, j)] / (t[lay.qd() + i] * t[lay.qd() + j]);
            }
        }
    }
    let dmax = (0..n).map(|i| x0[(i, i)]).fold(0.0, f64::max);
    for i in 0..n {
        x0[(i, i)] += 1e-3 * dmax;
    }
    // Normalise the cost scale (J is then O(1) for the passive system).
    let qn = qs.norm_max();
    if qn > 0.0 {
        qs *= faer::Scale(1.0 / qn);
    }
    let r_diag = r_diag.iter().map(|r| r / qn.max(f64::MIN_POSITIVE)).collect();
    let x0 = x0 * faer::Scale(1.0 / dmax);
    Ok(Scaled {
        a: ab,
        b,
        c,
        q: qs,
        r_diag,
        x0,
        t,
        su,
        sy,
    })
}

/// Cost and the Lyapunov solutions for a scaled gain; Err when the loop is unstable.
fn evaluate(s: &Scaled, k: &Mat<f64>) -> Result<(f64, Mat<f64>, Mat<f64>)> {
    let kc = k * &s.c;
    let ac = &s.a - &s.b * &kc;
    let mut qk = s.q.clone();
    let rk = Mat::from_fn(2, s.a.nrows(), |i, j| s.r_diag[i] * kc[(i, j)]);
    qk += kc.transpose() * &rk;
    let p = lyapunov(&ac, &qk)?;
    let l = lyapunov(&ac.transpose().to_owned(), &s.x0)?;
    let j = (0..s.a.nrows())
        .map(|i| (0..s.a.nrows()).map(|m| p[(i, m)] * s.x0[(m, i)]).sum::<f64>())
        .sum();
    Ok((j, p, l))
}

/// Design a static output-feedback gain at rotor speed `speed_hz` by minimising the LQ cost
/// (module docs), starting from `start` (scaled to physical units; `None` = K = 0, the passive
/// actuator). Fails with a clear error when the start does not stabilise the loop.
pub fn design_output_feedback(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    speed_hz: f64,
    weights: &DesignWeights,
    start: Option<&Mat<f64>>,
) -> Result<StaticGain> {
    weights.validate()?;
    require_positive("design speed (Hz)", speed_hz)
        .or_else(|e| if speed_hz == 0.0 { Ok(()) } else { Err(e) })?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    let s = scaled_problem(&cs, rotor, actuator, weights)?;
    let to_scaled = |k: &Mat<f64>| Mat::from_fn(2, Measured::COUNT, |i, j| k[(i, j)] * s.sy[j] / s.su[i]);
    let to_phys = |k: &Mat<f64>| Mat::from_fn(2, Measured::COUNT, |i, j| k[(i, j)] * s.su[i] / s.sy[j]);
    let mut k = match start {
        Some(k0) => {
            check_gain_shape(k0)?;
            to_scaled(k0)
        }
        None => Mat::zeros(2, Measured::COUNT),
    };
    for i in 0..2 {
        for j in 0..Measured::COUNT {
            if !weights.structure.allowed(i, j) {
                k[(i, j)] = 0.0;
            }
        }
    }
    let (mut cost, mut p, mut l) = evaluate(&s, &k).map_err(|_| {
        let open = super::response::balanced_eigenvalues(&cs.closed_loop_a(&to_phys(&k)).unwrap_or_else(|_| cs.plant.a.clone()))
            .map(|ev| ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
            .unwrap_or(f64::NAN);
        Error::invalid(
            "controller design",
            format!(
                "the starting gain does not stabilise the coupled system at {speed_hz} Hz (max Re λ = {open:.4e} 1/s); \
                 give a stabilising start gain or another design speed"
            ),
        )
    })?;
    let initial_cost = cost;
    let mut iterations = 0;
    for it in 0..weights.max_iterations {
        iterations = it + 1;
        let n_mat = &s.c * &l * s.c.transpose();
        let mx = s.b.transpose() * &p * &l * s.c.transpose();
        let mut target = Mat::<f64>::zeros(2, Measured::COUNT);
        for i in 0..2 {
            let cols: Vec<usize> = (0..Measured::COUNT)
                .filter(|&j| weights.structure.allowed(i, j))
                .collect();
            let ns = Mat::from_fn(cols.len(), cols.len(), |a, b| n_mat[(cols[a], cols[b])]);
            let rhs = Mat::from_fn(cols.len(), 1, |a, _| mx[(i, cols[a])] / s.r_diag[i]);
            // K_i,S N_SS = M_i,S / r_i  ⇔  N_SS K_i,Sᵀ = (M_i,S / r_i)ᵀ (N symmetric).
            let sol = crate::lti::freq_response::solve_dense_real(&ns, &rhs).ok_or_else(|| {
                Error::numerical(
                    "controller design",
                    "C L Cᵀ is singular: the measured outputs are linearly dependent",
                )
            })?;
            for (a, &j) in cols.iter().enumerate() {
                target[(i, j)] = sol[(a, 0)];
            }
        }
        let dir = &target - &k;
        let mut alpha = 1.0;
        let mut accepted = None;
        while alpha > 1e-6 {
            let cand = &k + &dir * faer::Scale(alpha);
            if let Ok((jc, pc, lc)) = evaluate(&s, &cand) {
                if jc < cost {
                    accepted = Some((cand, jc, pc, lc));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((kn, jn, pn, ln)) = accepted else { break };
        let rel = (cost - jn) / cost.abs().max(f64::MIN_POSITIVE);
        k = kn;
        cost = jn;
        p = pn;
        l = ln;
        if rel < 1e-10 {
            break;
        }
    }
    Ok(StaticGain {
        gain: to_phys(&k),
        design_speed_hz: Some(speed_hz),
        cost: Some(cost),
        initial_cost: Some(initial_cost),
        iterations,
    })
}

/// Full-state LQR gain `u = −K z` (2 × (2f+6), physical units) for the same cost, and its cost
/// `tr(X X₀)` in the design's normalisation (a lower bound for any static output feedback).
pub fn design_lqr(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    speed_hz: f64,
    weights: &DesignWeights,
) -> Result<(Mat<f64>, f64)> {
    weights.validate()?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    let s = scaled_problem(&cs, rotor, actuator, weights)?;
    let r = Mat::from_fn(2, 2, |i, j| if i == j { s.r_diag[i] } else { 0.0 });
    let sol = care(&s.a, &s.b, &s.q, &r)?;
    let n = s.a.nrows();
    let cost = (0..n)
        .map(|i| (0..n).map(|m| sol.x[(i, m)] * s.x0[(m, i)]).sum::<f64>())
        .sum();
    // ũ = −K̃ z̃, u = su ũ, z̃ = z / t.
    let k = Mat::from_fn(2, n, |i, j| sol.k[(i, j)] * s.su[i] / s.t[j]);
    Ok((k, cost))
}

/// Cost of a static gain in the design's normalisation at `speed_hz` (for comparisons).
pub fn output_feedback_cost(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    speed_hz: f64,
    weights: &DesignWeights,
    gain: &Mat<f64>,
) -> Result<f64> {
    check_gain_shape(gain)?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    let s = scaled_problem(&cs, rotor, actuator, weights)?;
    let k = Mat::from_fn(2, Measured::COUNT, |i, j| gain[(i, j)] * s.sy[j] / s.su[i]);
    Ok(evaluate(&s, &k)?.0)
}

/// A static output-feedback controller as a discrete-time system for a real-time target, in the
/// model file format of [`crate::io::state_space_file`]: `x[k+1] = A x[k] + B y[k]`, `u[k] = C x[k] + D y[k]`
/// sampled at `sample_rate_hz`, inputs the six measured signals, outputs `u_vx_v, u_vy_v`. A
/// static gain has no state: under a zero-order hold it is exactly `D = −K` (A, B, C empty).
pub fn discrete_controller(
    gain: &StaticGain,
    sample_rate_hz: f64,
) -> Result<crate::io::state_space_file::StateSpaceFile> {
    require_positive("sample_rate_hz", sample_rate_hz)?;
    Ok(crate::io::state_space_file::StateSpaceFile {
        format: crate::io::state_space_file::FORMAT.into(),
        description: format!(
            "hydrorotor {} static output-feedback controller u = −K y, zero-order hold at {sample_rate_hz} Hz",
            env!("CARGO_PKG_VERSION")
        ),
        domain: crate::io::state_space_file::Domain::Discrete,
        dt_s: Some(1.0 / sample_rate_hz),
        states: vec![],
        inputs: Measured::NAMES.iter().map(|s| s.to_string()).collect(),
        outputs: vec!["u_vx_v".into(), "u_vy_v".into()],
        a: vec![],
        b: vec![],
        c: vec![vec![]; 2],
        d: (0..2)
            // 0.0 − k: a zero gain is written as 0, not −0.
            .map(|i| (0..Measured::COUNT).map(|j| 0.0 - gain.gain[(i, j)]).collect())
            .collect(),
        state_scale: None,
    })
}

/// The LQR design of [`design_lqr`] in its balanced coordinates (for observer-based designs):
/// `ż̃ = a z̃ + b ũ`, `ỹ = c z̃` (all six measured outputs), `ũ = −k z̃`, with `y = sy ⊙ ỹ`,
/// `u = su ⊙ ũ`, z = t ⊙ z̃, and the design's initial-state covariance `x0` (scaled).
#[derive(Debug, Clone)]
pub struct LqrScaled {
    /// Balanced A.
    pub a: Mat<f64>,
    /// Scaled B.
    pub b: Mat<f64>,
    /// Scaled C of the six measured outputs.
    pub c: Mat<f64>,
    /// LQR gain on the scaled state.
    pub k: Mat<f64>,
    /// Initial-state covariance (scaled, normalised).
    pub x0: Mat<f64>,
    /// Input scale.
    pub su: Vec<f64>,
    /// Output scale.
    pub sy: Vec<f64>,
    /// State scale.
    pub t: Vec<f64>,
}

/// [`design_lqr`] returning the scaled problem and gain ([`LqrScaled`]).
pub fn design_lqr_scaled(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    speed_hz: f64,
    weights: &DesignWeights,
) -> Result<LqrScaled> {
    weights.validate()?;
    let cs = CoupledSystem::new(
        rotor,
        actuator,
        crate::units::RadPerS(2.0 * std::f64::consts::PI * speed_hz),
        &[],
    )?;
    let s = scaled_problem(&cs, rotor, actuator, weights)?;
    let r = Mat::from_fn(2, 2, |i, j| if i == j { s.r_diag[i] } else { 0.0 });
    let sol = care(&s.a, &s.b, &s.q, &r)?;
    Ok(LqrScaled {
        a: s.a,
        b: s.b,
        c: s.c,
        k: sol.k,
        x0: s.x0,
        su: s.su,
        sy: s.sy,
        t: s.t,
    })
}
