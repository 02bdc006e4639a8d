//! Dynamic output feedback for the coupled system (eq. 26–30): a controller
//! `ẋ_c = A_k x_c + B_k y`, `u = C_k x_c + D_k y` from the six measured signals y
//! ([`Measured`]) to the valve voltages u, its file format, the closed loop, and an
//! observer-based (LQG / H2) design that estimates the velocities from x_L and ΔP_V.
//!
//! **Closed loop.** With the plant `ż = A z + B u + B_f h`, `y = C_y z`:
//! ```text
//!   d/dt [z; x_c] = [A + B D_k C_y,  B C_k;  B_k C_y,  A_k] [z; x_c] + [B_f; 0] h
//! ```
//! A static gain `u = −K y` is the controller with no state and `D_k = −K`.
//!
//! **LQG design.** State feedback `u = −K_r ẑ` of [`super::control::design_lqr`] (the same
//! energy cost as the static design) and a Kalman–Bucy observer of z from the measured subset
//! `y_m = [x_L, y_L, ΔP_Vx, ΔP_Vy]` (no velocity sensor): `L = X C_mᵀ V⁻¹` from the dual CARE
//! `A X + X Aᵀ − X C_mᵀ V⁻¹ C_m X + W = 0`, W the design's initial-state covariance X₀ (the
//! unbalance direction plus equipartition, so the observer trusts the model where the cost
//! lives) and V = diag(v²) the sensor noise (`noise_ratio` × the measured signal's scale).
//! Controller: `A_k = A − B K_r − L C_m`, `B_k = L` on the measured columns (0 on the velocity
//! columns), `C_k = −K_r`, `D_k = 0`, all at the design speed and in the design's balanced
//! coordinates. The separation principle makes the loop stable at the design speed; at other
//! speeds A(Ω) differs (gyroscopic terms) and stability is checked, not assumed.

use super::control::{design_lqr_scaled, DesignWeights};
use super::coupled::{CoupledSystem, Measured, OutputRow};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::lti::riccati::care;
use crate::lti::StateSpace;
use crate::rotor::RotorModel;
use faer::Mat;
use std::path::Path;

/// The two controller outputs.
pub const OUTPUT_NAMES: [&str; 2] = ["u_vx_v", "u_vy_v"];

/// A linear time-invariant controller `y ↦ u` (continuous time).
#[derive(Debug, Clone)]
pub struct DynamicController {
    /// `ẋ_c = A x_c + B y`, `u = C x_c + D y`; inputs [`Measured::NAMES`], outputs
    /// [`OUTPUT_NAMES`].
    pub sys: StateSpace,
}

/// Largest |entry| of a controller's A, B and C: products of a few such entries stay finite.
pub const MAX_STATE_SPACE_ENTRY: f64 = 1e100;

/// Largest |pole| of a controller, rad/s: 2π × [`crate::limits::MAX_FREQ_HZ`].
pub const MAX_CONTROLLER_POLE_RAD_S: f64 = 2.0 * std::f64::consts::PI * crate::limits::MAX_FREQ_HZ;

impl DynamicController {
    /// Wrap a state space, checking its inputs (6) and outputs (2).
    pub fn new(sys: StateSpace) -> Result<Self> {
        if sys.n_inputs() != Measured::COUNT || sys.n_outputs() != 2 {
            return Err(Error::invalid(
                "controller",
                format!(
                    "has {} inputs and {} outputs; expected the 6 measured signals ({}) in and the 2 valve voltages out",
                    sys.n_inputs(),
                    sys.n_outputs(),
                    Measured::NAMES.join(", ")
                ),
            ));
        }
        for (name, m) in [("A", &sys.a), ("B", &sys.b), ("C", &sys.c), ("D", &sys.d)] {
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    let v = m[(i, j)];
                    // The feedthrough D is a static gain (−K): the static gains' bound holds.
                    let limit = if name == "D" {
                        super::coupled::MAX_GAIN_ENTRY
                    } else {
                        MAX_STATE_SPACE_ENTRY
                    };
                    if !(v.is_finite() && v.abs() <= limit) {
                        return Err(Error::invalid(
                            "controller",
                            format!(
                                "{name}[{i}][{j}] = {v:e} is out of range: each entry must be finite, A, B, C within ±{MAX_STATE_SPACE_ENTRY:e}, D within ±{:e}",
                                super::coupled::MAX_GAIN_ENTRY
                            ),
                        ));
                    }
                }
            }
        }
        if sys.n_states() > 0 {
            // A pole far beyond any frequency the analyses resolve makes the closed loop
            // numerically meaningless and the run-up's stiff integrator crawl.
            for l in sys.poles()? {
                if !(l.re.is_finite() && l.im.is_finite() && l.norm() <= MAX_CONTROLLER_POLE_RAD_S) {
                    return Err(Error::invalid(
                        "controller",
                        format!(
                            "has a pole at {l:.3e} rad/s: the poles of A must be finite with |λ| <= {MAX_CONTROLLER_POLE_RAD_S:.3e} rad/s (2π × {:e} Hz)",
                            crate::limits::MAX_FREQ_HZ
                        ),
                    ));
                }
            }
        }
        Ok(DynamicController { sys })
    }

    /// The static gain `u = −K y` as a controller (no state, D = −K).
    pub fn from_static(gain: &Mat<f64>) -> Result<Self> {
        super::coupled::check_gain_shape(gain)?;
        let d = Mat::from_fn(2, Measured::COUNT, |i, j| 0.0 - gain[(i, j)]);
        Self::named(StateSpace::new(
            Mat::zeros(0, 0),
            Mat::zeros(0, Measured::COUNT),
            Mat::zeros(2, 0),
            d,
        )?)
    }

    /// Wrap a state space with the standard state (`xc<i>`), input ([`Measured::NAMES`]) and
    /// output ([`OUTPUT_NAMES`]) names, so that its file reads back as a controller.
    pub fn named(sys: StateSpace) -> Result<Self> {
        let states: Vec<String> = (0..sys.n_states()).map(|i| format!("xc{i}")).collect();
        let inputs: Vec<String> = Measured::NAMES.iter().map(|s| s.to_string()).collect();
        let outputs: Vec<String> = OUTPUT_NAMES.iter().map(|s| s.to_string()).collect();
        Self::new(sys.with_names(&states, &inputs, &outputs)?)
    }

    /// Load a continuous-time controller from the state-space JSON format of
    /// [`crate::io::state_space_file`] (inputs must be [`Measured::NAMES`], outputs [`OUTPUT_NAMES`]).
    pub fn load(path: &Path) -> Result<Self> {
        let origin = path.display().to_string();
        let text = crate::io::read_text(path)?;
        let file = crate::io::state_space_file::StateSpaceFile::from_json_str(&text, &origin)?;
        if file
            .inputs
            .iter()
            .map(String::as_str)
            .ne(Measured::NAMES.iter().copied())
            || file
                .outputs
                .iter()
                .map(String::as_str)
                .ne(OUTPUT_NAMES.iter().copied())
        {
            return Err(Error::Parse {
                file: origin,
                message: format!(
                    "a controller's inputs must be {:?} and outputs {:?}, got {:?} and {:?}",
                    Measured::NAMES,
                    OUTPUT_NAMES,
                    file.inputs,
                    file.outputs
                ),
            });
        }
        match file.to_model(&origin)? {
            crate::io::state_space_file::StoredModel::Continuous(sys) => Self::new(sys),
            crate::io::state_space_file::StoredModel::Discrete(_) => Err(Error::Parse {
                file: origin,
                message: "a controller file must be continuous-time (`domain = \"continuous\"`); export discretises it".into(),
            }),
        }
    }

    /// The file form (continuous).
    pub fn to_file(&self, description: &str) -> crate::io::state_space_file::StateSpaceFile {
        crate::io::state_space_file::StateSpaceFile::continuous(&self.sys, description)
    }

    /// Number of controller states.
    pub fn n_states(&self) -> usize {
        self.sys.n_states()
    }

    /// Closed-loop matrices `(A_cl, B_h, C_all)` with `cs` (module docs): the state is
    /// `[z; x_c]`, `B_h` takes the generalised forces h, `C_all` gives the plant's outputs
    /// (measured + extra) followed by u.
    pub fn closed_loop(&self, cs: &CoupledSystem) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>)> {
        let (n, nc) = (cs.layout.n(), self.n_states());
        let cy = cs.plant.c.subrows(0, Measured::COUNT).to_owned();
        let k = &self.sys;
        let a_zz = &cs.plant.a + &cs.plant.b * &k.d * &cy;
        let a_zc = &cs.plant.b * &k.c;
        let a_cz = &k.b * &cy;
        let a = Mat::from_fn(n + nc, n + nc, |i, j| match (i < n, j < n) {
            (true, true) => a_zz[(i, j)],
            (true, false) => a_zc[(i, j - n)],
            (false, true) => a_cz[(i - n, j)],
            (false, false) => k.a[(i - n, j - n)],
        });
        let f = cs.layout.f;
        let bh = Mat::from_fn(n + nc, f, |i, j| if i < n { cs.b_force[(i, j)] } else { 0.0 });
        let p = cs.plant.n_outputs();
        let u_z = &k.d * &cy;
        let c = Mat::from_fn(p + 2, n + nc, |i, j| {
            if i < p {
                if j < n {
                    cs.plant.c[(i, j)]
                } else {
                    0.0
                }
            } else if j < n {
                u_z[(i - p, j)]
            } else {
                k.c[(i - p, j - n)]
            }
        });
        Ok((a, bh, c))
    }

    /// The loop transfer at the plant input, `L(s) = −G_c(s) C_y (sI − A)⁻¹ B` (2×2), as a
    /// state space with state `[z; x_c]` (the convention of [`super::margins`]: a static gain
    /// gives `L = K C_y (sI − A)⁻¹ B`).
    pub fn loop_transfer(&self, cs: &CoupledSystem) -> Result<StateSpace> {
        let (n, nc) = (cs.layout.n(), self.n_states());
        let cy = cs.plant.c.subrows(0, Measured::COUNT).to_owned();
        let k = &self.sys;
        let bkc = &k.b * &cy;
        let a = Mat::from_fn(n + nc, n + nc, |i, j| match (i < n, j < n) {
            (true, true) => cs.plant.a[(i, j)],
            (true, false) => 0.0,
            (false, true) => bkc[(i - n, j)],
            (false, false) => k.a[(i - n, j - n)],
        });
        let b = Mat::from_fn(n + nc, 2, |i, j| if i < n { cs.plant.b[(i, j)] } else { 0.0 });
        let dc = &k.d * &cy;
        let c = Mat::from_fn(
            2,
            n + nc,
            |i, j| if j < n { -dc[(i, j)] } else { -k.c[(i, j - n)] },
        );
        StateSpace::new(a, b, c, Mat::zeros(2, 2))
    }
}

/// Sensor noise of the LQG observer relative to the measured signals' scales.
pub const DEFAULT_NOISE_RATIO: f64 = 1e-2;

/// Observer-based LQG controller at `speed_hz` (module docs). `noise_ratio` (> 0) sets the
/// sensor noise relative to each measured signal's scale in the balanced design coordinates:
/// smaller trusts the sensors more (faster observer).
pub fn design_lqg(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    speed_hz: f64,
    weights: &DesignWeights,
    noise_ratio: f64,
) -> Result<DynamicController> {
    crate::error::require_positive("observer noise ratio", noise_ratio)?;
    let sc = design_lqr_scaled(rotor, actuator, speed_hz, weights)?;
    let n = sc.a.nrows();
    // Measured subset: x_L, y_L, ΔP_Vx, ΔP_Vy (rows of the scaled C).
    let rows = [Measured::X_L, Measured::Y_L, Measured::DP_X, Measured::DP_Y];
    let cm = Mat::from_fn(rows.len(), n, |i, j| sc.c[(rows[i], j)]);
    // Noise: a fraction of each scaled output's steady-state RMS under W (Lyapunov of the
    // state-feedback loop).
    let acl = &sc.a - &sc.b * &sc.k;
    let xs = crate::lti::riccati::lyapunov(&acl.transpose().to_owned(), &sc.x0)?;
    let vdiag: Vec<f64> = (0..rows.len())
        .map(|i| {
            let var: f64 = (0..n)
                .map(|a| (0..n).map(|b| cm[(i, a)] * xs[(a, b)] * cm[(i, b)]).sum::<f64>())
                .sum();
            (noise_ratio * noise_ratio * var).max(f64::MIN_POSITIVE)
        })
        .collect();
    let v = Mat::from_fn(rows.len(), rows.len(), |i, j| if i == j { vdiag[i] } else { 0.0 });
    let obs = care(
        &sc.a.transpose().to_owned(),
        &cm.transpose().to_owned(),
        &sc.x0,
        &v,
    )?;
    // Dual: obs.k = V⁻¹ C_m X, so L = obs.kᵀ (n × 4).
    let l = obs.k.transpose().to_owned();
    let ak = &sc.a - &sc.b * &sc.k - &l * &cm;
    // Inputs: physical y → scaled ỹ = y / sy; outputs u = su ũ, ũ = −K̃ x̂.
    let bk = Mat::from_fn(n, Measured::COUNT, |i, j| {
        rows.iter()
            .position(|&r| r == j)
            .map(|c| l[(i, c)] / sc.sy[j])
            .unwrap_or(0.0)
    });
    let ck = Mat::from_fn(2, n, |i, j| -sc.k[(i, j)] * sc.su[i]);
    let sys = StateSpace::new(ak, bk, ck, Mat::zeros(2, Measured::COUNT))?;
    DynamicController::named(sys)
}

/// Steady unbalance response amplitudes (complex, 0-peak) of the plant outputs (measured +
/// `extra`) and u at `speeds_hz` with a dynamic controller: `(iΩ − A_cl)⁻¹ B_h u Ω²`.
pub fn unbalance_response_dynamic(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: &DynamicController,
    extra: &[OutputRow],
    speeds_hz: &[f64],
) -> Result<Vec<Vec<num_complex::Complex64>>> {
    use num_complex::Complex64;
    let u = rotor.unbalance();
    speeds_hz
        .iter()
        .map(|&s| {
            let omega = std::f64::consts::TAU * s;
            let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(omega), extra)?;
            let (a, bh, c) = controller.closed_loop(&cs)?;
            let f = rotor.n_dof();
            let b = Mat::from_fn(a.nrows(), 2, |i, j| {
                (0..f)
                    .map(|k| bh[(i, k)] * if j == 0 { u[k].re } else { u[k].im })
                    .sum::<f64>()
                    * omega
                    * omega
            });
            let g = super::response::balanced_response(&a, &b, &c, omega)?;
            Ok((0..c.nrows())
                .map(|r| g[(r, 0)] + Complex64::new(0.0, 1.0) * g[(r, 1)])
                .collect())
        })
        .collect()
}

/// Closed-loop eigenvalues with a dynamic controller at `speed_hz`.
pub fn eigenvalues_dynamic(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: &DynamicController,
    speed_hz: f64,
) -> Result<Vec<num_complex::Complex64>> {
    let cs = CoupledSystem::new(
        rotor,
        actuator,
        crate::units::RadPerS(std::f64::consts::TAU * speed_hz),
        &[],
    )?;
    let (a, _, _) = controller.closed_loop(&cs)?;
    super::response::balanced_eigenvalues(&a)
}

impl DynamicController {
    /// The controller sampled at `sample_rate_hz` for a real-time target: zero-order hold of
    /// its input ([`crate::lti::zoh`]); a static gain stays `D = −K` exactly.
    pub fn discretise(&self, sample_rate_hz: f64) -> Result<crate::lti::DiscreteStateSpace> {
        crate::error::require_positive("sample_rate_hz", sample_rate_hz)?;
        crate::lti::zoh(&self.sys, 1.0 / sample_rate_hz)
    }
}
