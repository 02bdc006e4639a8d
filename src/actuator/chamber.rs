//! State-space models of one actuator axis loaded by the test-rig mass (eq. 13–15).
//!
//! **Full model** (eq. 13 with the load of eq. 15), states
//! `[x_l_m, v_l_m_s, dp_v_pa, q_v_m3_s, dq_v_m3_s2]`:
//! ```text
//! m ẍ_L          = A* ΔP_V − c_L x_L                    (eq. 8, 15)
//! K* ΔṖ_V        = Q_V − K_pq ΔP_V − A* ẋ_L             (eq. 5, 6)
//! Q̈_V / ω_v²     = K_v U_V − Q_V − (2ξ_v/ω_v) Q̇_V        (eq. 1)
//! ```
//! **Simplified model** (eq. 14, F_valve = 1), states `[x_l_m, v_l_m_s, f_star_n]`:
//! ```text
//! m ẍ_L          = F*
//! C_K Ḟ* + F*    = b U_V − c_L x_L − d_L ẋ_L             (eq. 14)
//! ```
//! Both have the input `u_v_v` (U_V) and the outputs, in this order,
//! `x_l_m` (x_L), `dp_v_pa` (ΔP_V), `f_star_n` (F*), `q_v_m3_s` (Q_V).

use super::params::ActuatorParams;
pub use super::transfer::ModelKind;
use crate::error::Result;
use crate::lti::StateSpace;
use faer::Mat;

/// Output indices of the actuator state-space models.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorOutputs;

impl ActuatorOutputs {
    /// x_L, bearing displacement (regulating distance), m.
    pub const X_L: usize = 0;
    /// ΔP_V, chamber pressure difference, Pa.
    pub const DP_V: usize = 1;
    /// F*, control force on the bearing housing, N.
    pub const F_STAR: usize = 2;
    /// Q_V, unloaded valve flow, m³/s.
    pub const Q_V: usize = 3;
    /// Output names with units, in index order.
    pub const NAMES: [&'static str; 4] = ["x_l_m", "dp_v_pa", "f_star_n", "q_v_m3_s"];
}

/// Build the state-space model of the actuator driving the mass `p.mass_kg`.
///
/// ```
/// use hydrorotor::actuator::{actuator_state_space, ActuatorParams, ModelKind};
/// // Fig. 6 data, with a stiffer membrane pack: set what you change.
/// let p = ActuatorParams { c_l_n_per_m: 2.0e6, ..ActuatorParams::default() };
/// let sys = actuator_state_space(&p, ModelKind::Full).unwrap();
/// assert!(sys.poles().unwrap().iter().all(|l| l.re < 0.0));
/// // x_L/U_V near s = 0 (eq. 16): a positive static gain.
/// let g = sys.eval_dense(hydrorotor::lti::C64::new(0.0, 1e-9)).unwrap();
/// assert!(g[(0, 0)].re > 0.0);
/// ```
pub fn actuator_state_space(p: &ActuatorParams, kind: ModelKind) -> Result<StateSpace> {
    p.validate()?;
    let m = p.mass_kg;
    let a_s = p.a_star_m2;
    let c_l = p.c_l_n_per_m;
    match kind {
        ModelKind::Full => {
            let ks = p.k_star_m5_per_n;
            let w = p.omega_v_rad_s;
            let mut a = Mat::<f64>::zeros(5, 5);
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -c_l / m;
            a[(1, 2)] = a_s / m;
            a[(2, 1)] = -a_s / ks;
            a[(2, 2)] = -p.k_pq_m5_per_n_s / ks;
            a[(2, 3)] = 1.0 / ks;
            a[(3, 4)] = 1.0;
            a[(4, 3)] = -w * w;
            a[(4, 4)] = -2.0 * p.xi_v * w;
            let mut b = Mat::<f64>::zeros(5, 1);
            b[(4, 0)] = p.k_v_m3_per_v_s * w * w;
            let mut c = Mat::<f64>::zeros(4, 5);
            c[(0, 0)] = 1.0;
            c[(1, 2)] = 1.0;
            c[(2, 0)] = -c_l;
            c[(2, 2)] = a_s;
            c[(3, 3)] = 1.0;
            let d = Mat::<f64>::zeros(4, 1);
            StateSpace::new(a, b, c, d)?.with_names(
                &["x_l_m", "v_l_m_s", "dp_v_pa", "q_v_m3_s", "dq_v_m3_s2"],
                &["u_v_v"],
                &ActuatorOutputs::NAMES,
            )
        }
        ModelKind::Simplified => {
            let ck = p.c_k_s();
            let mut a = Mat::<f64>::zeros(3, 3);
            a[(0, 1)] = 1.0;
            a[(1, 2)] = 1.0 / m;
            a[(2, 0)] = -c_l / ck;
            a[(2, 1)] = -p.d_l_ns_per_m() / ck;
            a[(2, 2)] = -1.0 / ck;
            let mut b = Mat::<f64>::zeros(3, 1);
            b[(2, 0)] = p.b_n_per_v() / ck;
            let mut c = Mat::<f64>::zeros(4, 3);
            c[(0, 0)] = 1.0;
            c[(1, 0)] = c_l / a_s; // ΔP_V = (F* + c_L x_L)/A*   (eq. 8)
            c[(1, 2)] = 1.0 / a_s;
            c[(2, 2)] = 1.0;
            let mut d = Mat::<f64>::zeros(4, 1);
            d[(3, 0)] = p.k_v_m3_per_v_s; // Q_V = K_v U_V with F_valve = 1
            StateSpace::new(a, b, c, d)?.with_names(
                &["x_l_m", "v_l_m_s", "f_star_n"],
                &["u_v_v"],
                &ActuatorOutputs::NAMES,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_gains_match_closed_form() {
        let p = ActuatorParams::paper_fig6();
        for kind in [ModelKind::Full, ModelKind::Simplified] {
            let g = actuator_state_space(&p, kind).unwrap().dc_gain().unwrap();
            let x0 = p.static_gain_m_per_v();
            assert!((g[(ActuatorOutputs::X_L, 0)] - x0).abs() < 1e-12 * x0);
            // ΔP_V(0) = c_L x_L(0) / A*
            let p0 = p.c_l_n_per_m * x0 / p.a_star_m2;
            assert!((g[(ActuatorOutputs::DP_V, 0)] - p0).abs() < 1e-12 * p0);
            assert!(g[(ActuatorOutputs::F_STAR, 0)].abs() < 1e-9 * p.b_n_per_v());
            assert!((g[(ActuatorOutputs::Q_V, 0)] - p.k_v_m3_per_v_s).abs() < 1e-12 * p.k_v_m3_per_v_s);
        }
    }
}
