//! The rotor with the active chamber system on one bearing, x and y axes (eq. 23–30).
//!
//! For a rotor `M q̈ + P(Ω) q̇ + Q(Ω) q = h` (eq. 22, [`RotorModel`]) whose actuator bearing moves
//! by `[x_L, y_L] = J_L q` (eq. 24) and receives the forces `h_B = J_Lᵀ [F*_x, F*_y]` (eq. 23) of
//! two actuator axes (eq. 13), the state
//! `z = [q, Q_Vx, Q_Vy, q̇, Q̇_Vx, Q̇_Vy, ΔP_Vx, ΔP_Vy]` (eq. 25, 2f + 6 entries) obeys
//! `ż = A z + B u + B_f h` (eq. 26) with `u = [U_Vx, U_Vy]` (eq. 27) and
//! ```text
//!     ⎡ 0          0          E_f      0           0            ⎤        ⎡ 0        ⎤
//!     ⎢ 0          0          0        E_2         0            ⎥        ⎢ 0        ⎥
//! A = ⎢ −M⁻¹Q̄      0          −M⁻¹P    0           M⁻¹J_LᵀA*    ⎥,   B = ⎢ 0        ⎥   (eq. 28, 29)
//!     ⎢ 0          −ω_v²E_2   0        −2ξ_vω_vE_2 0            ⎥        ⎢ K_vω_v²E_2⎥
//!     ⎣ 0          E_2/K*     −A*/K*·J_L 0         −K_pq/K*·E_2 ⎦        ⎣ 0        ⎦
//! ```
//! with `Q̄ = Q + J_Lᵀ J_L c_L` (eq. 30). The disturbance input `B_f = [0; 0; M⁻¹; 0; 0]` takes
//! generalised forces (the unbalance forcing `h = Ω² Re(u e^{iΩt})`).
//!
//! Measured outputs at the actuator, in this order (the controller's input vector):
//! `y = [x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy]`. Any linear combination of q (a node's displacement
//! or tilt) can be appended as an extra output ([`OutputRow`]).

use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::lti::freq_response::solve_dense_real;
use crate::lti::StateSpace;
use crate::rotor::RotorModel;
use crate::units::RadPerS;
use faer::Mat;

/// Indices and names of the measured outputs y (the order of the controller gain's columns).
#[derive(Debug, Clone, Copy)]
pub struct Measured;

impl Measured {
    /// x_L, m.
    pub const X_L: usize = 0;
    /// y_L, m.
    pub const Y_L: usize = 1;
    /// ẋ_L, m/s.
    pub const VX_L: usize = 2;
    /// ẏ_L, m/s.
    pub const VY_L: usize = 3;
    /// ΔP_Vx, Pa.
    pub const DP_X: usize = 4;
    /// ΔP_Vy, Pa.
    pub const DP_Y: usize = 5;
    /// Number of measured outputs.
    pub const COUNT: usize = 6;
    /// Names with units, in index order.
    pub const NAMES: [&'static str; 6] = ["x_l_m", "y_l_m", "vx_l_m_s", "vy_l_m_s", "dp_vx_pa", "dp_vy_pa"];
}

/// An extra output: `name = Σ_j row[j]·q_j` (a node displacement, a tilt angle, a modal
/// coordinate).
#[derive(Debug, Clone, PartialEq)]
pub struct OutputRow {
    /// Output name with unit, e.g. `x_runner_m`, `beta_runner_rad`.
    pub name: String,
    /// Coefficients over the f generalised coordinates.
    pub row: Vec<f64>,
}

/// Index ranges of the blocks of z (eq. 25) for a rotor with `f` coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of rotor coordinates f.
    pub f: usize,
}

impl StateLayout {
    /// First index of q.
    pub fn q(&self) -> usize {
        0
    }
    /// First index of [Q_Vx, Q_Vy].
    pub fn q_v(&self) -> usize {
        self.f
    }
    /// First index of q̇.
    pub fn qd(&self) -> usize {
        self.f + 2
    }
    /// First index of [Q̇_Vx, Q̇_Vy].
    pub fn qd_v(&self) -> usize {
        2 * self.f + 2
    }
    /// First index of [ΔP_Vx, ΔP_Vy].
    pub fn dp(&self) -> usize {
        2 * self.f + 4
    }
    /// Number of states 2f + 6.
    pub fn n(&self) -> usize {
        2 * self.f + 6
    }
}

/// The coupled system at one rotor speed: eq. 26 plus the disturbance input and the outputs.
#[derive(Debug, Clone)]
pub struct CoupledSystem {
    /// Block layout of the state.
    pub layout: StateLayout,
    /// Control plant `u → y`: A (eq. 28), B (eq. 29), C the measured outputs followed by the
    /// extra outputs, D = 0.
    pub plant: StateSpace,
    /// B_f (n×f): generalised forces h into ż.
    pub b_force: Mat<f64>,
    /// Rotor speed Ω, rad/s.
    pub speed_rad_s: f64,
}

/// Check that the rotor and the actuator fit together, with errors naming the mismatch.
pub fn check_compatible(rotor: &RotorModel, actuator: &ActuatorParams, extra: &[OutputRow]) -> Result<()> {
    actuator.validate()?;
    rotor.validate()?;
    check_bearing_and_outputs(rotor.bearing_jacobian().as_ref(), rotor.n_dof(), extra)
}

/// The actuator bearing's J_L (2×f, neither row all zeros: the bearing must move) and the
/// extra output rows (f coefficients each) of a rotor with f coordinates, dense or sparse.
pub(crate) fn check_bearing_and_outputs(
    j: faer::MatRef<'_, f64>,
    f: usize,
    extra: &[OutputRow],
) -> Result<()> {
    if j.nrows() != 2 || j.ncols() != f {
        return Err(Error::invalid(
            "bearing_jacobian",
            format!(
                "J_L is {}×{}, expected 2×{f} for a rotor with {f} coordinates",
                j.nrows(),
                j.ncols()
            ),
        ));
    }
    for r in 0..2 {
        if (0..f).all(|c| j[(r, c)] == 0.0) {
            return Err(Error::invalid(
                "bearing_jacobian",
                format!(
                    "row {r} ({}) is all zeros: the actuator bearing does not move",
                    ["x_L", "y_L"][r]
                ),
            ));
        }
    }
    for o in extra {
        if o.row.len() != f {
            return Err(Error::invalid(
                format!("output `{}`", o.name),
                format!("has {} coefficients, expected {f}", o.row.len()),
            ));
        }
    }
    Ok(())
}

impl CoupledSystem {
    /// Assemble eq. 25–30 for `rotor` with the two actuator axes `actuator` (both axes have the
    /// same parameters; `actuator.mass_kg` is the test-rig mass and is not used here) at rotor
    /// speed `speed` (`Hz(..)` or `RadPerS(..)`, see [`crate::units`]), with `extra` outputs
    /// appended after the six measured ones.
    pub fn new(
        rotor: &RotorModel,
        actuator: &ActuatorParams,
        speed: impl Into<RadPerS>,
        extra: &[OutputRow],
    ) -> Result<Self> {
        let speed_rad_s = speed.into().0;
        check_compatible(rotor, actuator, extra)?;
        if !speed_rad_s.is_finite() {
            return Err(Error::invalid(
                "rotor speed",
                format!("{speed_rad_s} rad/s is not finite"),
            ));
        }
        let f = rotor.n_dof();
        let lay = StateLayout { f };
        let n = lay.n();
        let jl = rotor.bearing_jacobian();
        let m = rotor.mass();
        let p_mat = rotor.damping_at(speed_rad_s);
        let c_l = actuator.c_l_n_per_m;
        let a_s = actuator.a_star_m2;
        let k_s = actuator.k_star_m5_per_n;
        let w = actuator.omega_v_rad_s;
        // Q̄ = Q + J_Lᵀ J_L c_L (eq. 30)
        let q_bar = rotor.stiffness_at(speed_rad_s) + jl.transpose() * jl * faer::Scale(c_l);
        // Right-hand sides that M⁻¹ multiplies: [Q̄, P, J_Lᵀ A*, E_f].
        let mut rhs = Mat::<f64>::zeros(f, 3 * f + 2);
        for i in 0..f {
            for k in 0..f {
                rhs[(i, k)] = q_bar[(i, k)];
                rhs[(i, f + k)] = p_mat[(i, k)];
            }
            for r in 0..2 {
                rhs[(i, 2 * f + r)] = jl[(r, i)] * a_s;
            }
            rhs[(i, 2 * f + 2 + i)] = 1.0;
        }
        let sol = solve_dense_real(m, &rhs)
            .ok_or_else(|| Error::numerical("coupled system", "the rotor mass matrix M is singular"))?;
        let mut a = Mat::<f64>::zeros(n, n);
        for i in 0..f {
            a[(lay.q() + i, lay.qd() + i)] = 1.0;
            for k in 0..f {
                a[(lay.qd() + i, lay.q() + k)] = -sol[(i, k)];
                a[(lay.qd() + i, lay.qd() + k)] = -sol[(i, f + k)];
            }
            for r in 0..2 {
                a[(lay.qd() + i, lay.dp() + r)] = sol[(i, 2 * f + r)];
            }
        }
        for r in 0..2 {
            a[(lay.q_v() + r, lay.qd_v() + r)] = 1.0;
            a[(lay.qd_v() + r, lay.q_v() + r)] = -w * w;
            a[(lay.qd_v() + r, lay.qd_v() + r)] = -2.0 * actuator.xi_v * w;
            a[(lay.dp() + r, lay.q_v() + r)] = 1.0 / k_s;
            a[(lay.dp() + r, lay.dp() + r)] = -actuator.k_pq_m5_per_n_s / k_s;
            for k in 0..f {
                a[(lay.dp() + r, lay.qd() + k)] = -a_s / k_s * jl[(r, k)];
            }
        }
        let mut b = Mat::<f64>::zeros(n, 2);
        for r in 0..2 {
            b[(lay.qd_v() + r, r)] = actuator.k_v_m3_per_v_s * w * w;
        }
        let mut b_force = Mat::<f64>::zeros(n, f);
        for i in 0..f {
            for k in 0..f {
                b_force[(lay.qd() + i, k)] = sol[(i, 2 * f + 2 + k)];
            }
        }
        let p_out = Measured::COUNT + extra.len();
        let mut c = Mat::<f64>::zeros(p_out, n);
        for r in 0..2 {
            for k in 0..f {
                c[(Measured::X_L + r, lay.q() + k)] = jl[(r, k)];
                c[(Measured::VX_L + r, lay.qd() + k)] = jl[(r, k)];
            }
            c[(Measured::DP_X + r, lay.dp() + r)] = 1.0;
        }
        for (e, o) in extra.iter().enumerate() {
            for k in 0..f {
                c[(Measured::COUNT + e, lay.q() + k)] = o.row[k];
            }
        }
        let d = Mat::<f64>::zeros(p_out, 2);
        let mut states: Vec<String> = rotor.dof_names.clone();
        states.extend(["q_vx_m3_s".into(), "q_vy_m3_s".into()]);
        states.extend(rotor.dof_names.iter().map(|s| format!("d_{s}")));
        states.extend([
            "dq_vx_m3_s2".into(),
            "dq_vy_m3_s2".into(),
            "dp_vx_pa".into(),
            "dp_vy_pa".into(),
        ]);
        let mut outputs: Vec<String> = Measured::NAMES.iter().map(|s| s.to_string()).collect();
        outputs.extend(extra.iter().map(|o| o.name.clone()));
        let plant = StateSpace::new(a, b, c, d)?.with_names(
            &states,
            &["u_vx_v".to_string(), "u_vy_v".to_string()],
            &outputs,
        )?;
        Ok(CoupledSystem {
            layout: lay,
            plant,
            b_force,
            speed_rad_s,
        })
    }

    /// The measured-output plant `u → y` (6 outputs), the one a controller sees.
    pub fn measured_plant(&self) -> Result<StateSpace> {
        self.plant
            .select_outputs(&(0..Measured::COUNT).collect::<Vec<_>>())
    }

    /// Closed-loop system matrix `A − B K C_y` for the static output feedback `u = −K y`
    /// (K is 2×6, columns in the order of [`Measured`]).
    pub fn closed_loop_a(&self, gain: &Mat<f64>) -> Result<Mat<f64>> {
        check_gain_shape(gain)?;
        let cy = self.plant.c.subrows(0, Measured::COUNT).to_owned();
        Ok(&self.plant.a - &self.plant.b * gain * &cy)
    }

    /// The plant for an external design tool: inputs `[U_Vx, U_Vy, h_1 … h_f]` (valve voltages,
    /// V, then the generalised forces on every rotor coordinate, N or N·m, named `h_<dof>`),
    /// all outputs (measured + extra). With `gain` the loop `u = −K y` is closed and the voltage
    /// inputs add to the controller's command (reference or disturbance injection).
    pub fn plant_with_forces(&self, gain: Option<&Mat<f64>>) -> Result<StateSpace> {
        let a = match gain {
            Some(k) => self.closed_loop_a(k)?,
            None => self.plant.a.clone(),
        };
        let (n, f) = (self.plant.n_states(), self.layout.f);
        let b = Mat::from_fn(n, 2 + f, |i, j| {
            if j < 2 {
                self.plant.b[(i, j)]
            } else {
                self.b_force[(i, j - 2)]
            }
        });
        let d = Mat::<f64>::zeros(self.plant.n_outputs(), 2 + f);
        let dof = &self.plant.state_names[..f];
        let mut inputs = self.plant.input_names.clone();
        inputs.extend(dof.iter().map(|q| format!("h_{q}")));
        let outputs: Vec<String> = self
            .plant
            .output_names
            .iter()
            .map(|o| output_name_with_unit(o))
            .collect();
        StateSpace::new(a, b, self.plant.c.clone(), d)?.with_names(&self.plant.state_names, &inputs, &outputs)
    }

    /// The system from generalised forces h to all outputs (measured + extra), with the loop
    /// `u = −K y` closed (`None`: open loop, u = 0).
    pub fn force_response_system(&self, gain: Option<&Mat<f64>>) -> Result<StateSpace> {
        let a = match gain {
            Some(k) => self.closed_loop_a(k)?,
            None => self.plant.a.clone(),
        };
        let d = Mat::<f64>::zeros(self.plant.n_outputs(), self.layout.f);
        StateSpace::new(a, self.b_force.clone(), self.plant.c.clone(), d)
    }
}

/// Largest magnitude of a controller gain entry (SI). A designed gain is about 1e3 V/m on x_L
/// and 1e-6 V/Pa on ΔP_V; 1e12 leaves nine orders of margin, while a gain near 1e308 overflows
/// the closed-loop matrix to inf (on which the eigen-solvers do not return).
pub const MAX_GAIN_ENTRY: f64 = 1e12;

/// Check that a controller gain is 2×6 (inputs [U_Vx, U_Vy] × measured outputs), finite and
/// within ±[`MAX_GAIN_ENTRY`].
pub fn check_gain_shape(gain: &Mat<f64>) -> Result<()> {
    if gain.nrows() != 2 || gain.ncols() != Measured::COUNT {
        return Err(Error::invalid(
            "controller gain",
            format!(
                "K is {}×{}, expected 2×6 (rows U_Vx, U_Vy; columns {})",
                gain.nrows(),
                gain.ncols(),
                Measured::NAMES.join(", ")
            ),
        ));
    }
    for i in 0..2 {
        for j in 0..Measured::COUNT {
            let k = gain[(i, j)];
            if !(k.is_finite() && k.abs() <= MAX_GAIN_ENTRY) {
                return Err(Error::invalid(
                    "controller gain",
                    format!(
                        "K[{i}][{j}] = {k:e} is out of range: each entry must be finite and within ±{MAX_GAIN_ENTRY:e} (SI: V/m, V·s/m, V/Pa)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The outputs `x{node}, y{node}, alpha{node}, beta{node}` of a node: from `known` rows with
/// those names (e.g. a reduced model's physical outputs) or else from coordinates of the rotor
/// with those names (FE models name their coordinates so). Fails naming what is missing.
/// The name of an output with its unit, for files: the measured outputs keep theirs; node
/// displacements `x<N>`, `y<N>` get `_m`, node slopes `alpha<N>`, `beta<N>` get `_rad`; any
/// other name is returned as it is.
pub fn output_name_with_unit(name: &str) -> String {
    if Measured::NAMES.contains(&name) {
        name.to_string()
    } else if name.starts_with("alpha") || name.starts_with("beta") {
        format!("{name}_rad")
    } else if name.starts_with('x') || name.starts_with('y') {
        format!("{name}_m")
    } else {
        name.to_string()
    }
}

pub fn node_outputs(rotor: &RotorModel, known: &[OutputRow], node: usize) -> Result<Vec<OutputRow>> {
    let f = rotor.n_dof();
    ["x", "y", "alpha", "beta"]
        .iter()
        .map(|c| {
            let name = format!("{c}{node}");
            if let Some(o) = known.iter().find(|o| o.name == name) {
                return Ok(o.clone());
            }
            match rotor.dof_names.iter().position(|d| *d == name) {
                Some(i) => Ok(OutputRow {
                    name,
                    row: (0..f).map(|j| if j == i { 1.0 } else { 0.0 }).collect(),
                }),
                None => Err(Error::invalid(
                    "node",
                    format!(
                        "node {node}: the rotor has no coordinate `{name}` (coordinates: {}); give the coordinate by index instead",
                        rotor.dof_names.join(", ")
                    ),
                )),
            }
        })
        .collect()
}
