//! Closed-form transfer functions of the actuator (paper eq. 1, 9–12, 16–17), evaluated at a
//! complex frequency `s` (use `s = iω` for a frequency response).
//!
//! These are the independent check of the state-space models in [`super::chamber`]: the two
//! routes are built from different equations of the paper (transfer functions versus the
//! time-domain eq. 13) and must agree.

use super::params::ActuatorParams;
use num_complex::Complex64;

/// Which actuator model a transfer function or state space describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// eq. 13: servo valve as PT2 (eq. 1), linear flow law (eq. 5), continuity (eq. 6).
    Full,
    /// eq. 14: the same with F_valve = 1 (valid below the valve's cut-off).
    Simplified,
}

impl std::str::FromStr for ModelKind {
    type Err = crate::error::Error;
    fn from_str(s: &str) -> crate::error::Result<Self> {
        match s {
            "full" => Ok(ModelKind::Full),
            "simplified" => Ok(ModelKind::Simplified),
            other => Err(crate::error::Error::invalid(
                "model",
                format!("`{other}` is not a model; use `full` or `simplified`"),
            )),
        }
    }
}

/// F_valve(s) = 1 / (1 + 2ξ_v s/ω_v + s²/ω_v²) (eq. 1); 1 for the simplified model.
pub fn f_valve(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    match kind {
        ModelKind::Simplified => Complex64::new(1.0, 0.0),
        ModelKind::Full => {
            let w = p.omega_v_rad_s;
            1.0 / (1.0 + 2.0 * p.xi_v / w * s + s * s / (w * w))
        }
    }
}

/// F_V(s) = F_valve · (A*K_v/K_pq) / (1 + C_K s), force per volt at blocked bearing (eq. 10), N/V.
pub fn f_v(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    f_valve(p, kind, s) * p.b_n_per_v() / (1.0 + p.c_k_s() * s)
}

/// F_L(s) = (A*²/K_pq) s / (1 + C_K s) + c_L, dynamic stiffness of the chamber (eq. 11), N/m.
pub fn f_l(p: &ActuatorParams, s: Complex64) -> Complex64 {
    let a2 = p.a_star_m2 * p.a_star_m2 / p.k_pq_m5_per_n_s;
    a2 * s / (1.0 + p.c_k_s() * s) + p.c_l_n_per_m
}

/// Characteristic polynomial of eq. 16: C_K m s³ + m s² + d_L s + c_L.
pub fn denominator_x(p: &ActuatorParams, s: Complex64) -> Complex64 {
    let m = p.mass_kg;
    ((p.c_k_s() * m * s + m) * s + p.d_l_ns_per_m()) * s + p.c_l_n_per_m
}

/// F_x(s) = x_L/U_V = b F_valve / (C_K m s³ + m s² + d_L s + c_L) (eq. 16), m/V.
pub fn f_x(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    p.b_n_per_v() * f_valve(p, kind, s) / denominator_x(p, s)
}

/// F_P(s) = ΔP_V/U_V = (m s² + c_L)/A* · F_x (eq. 17), Pa/V.
pub fn f_p(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    (p.mass_kg * s * s + p.c_l_n_per_m) / p.a_star_m2 * f_x(p, kind, s)
}

/// F*/U_V with the mass load of eq. 15: F* = m s² x_L, N/V.
pub fn f_force(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    p.mass_kg * s * s * f_x(p, kind, s)
}

/// Q_V/U_V = K_v F_valve (eq. 1), m³/(V·s).
pub fn f_flow(p: &ActuatorParams, kind: ModelKind, s: Complex64) -> Complex64 {
    p.k_v_m3_per_v_s * f_valve(p, kind, s)
}

/// α(s) = m s² + (m/C_K) s + d_L/C_K (eq. 18).
pub fn alpha(p: &ActuatorParams, s: Complex64) -> Complex64 {
    let ck = p.c_k_s();
    p.mass_kg * s * s + p.mass_kg / ck * s + p.d_l_ns_per_m() / ck
}

/// β(s) = m s² + c_L (eq. 20).
pub fn beta(p: &ActuatorParams, s: Complex64) -> Complex64 {
    p.mass_kg * s * s + p.c_l_n_per_m
}

/// `s = i·2π·f` for a frequency in Hz.
pub fn s_of_hz(freq_hz: f64) -> Complex64 {
    Complex64::new(0.0, 2.0 * std::f64::consts::PI * freq_hz)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq9_force_balance_holds_identically() {
        // F* = F_V U − F_L x with F* = m s² x (eq. 9, 15) ⇒ F_x = F_V / (m s² + F_L).
        let p = ActuatorParams::paper_fig6();
        for f in [0.1, 3.0, 110.0, 287.0, 1000.0] {
            let s = s_of_hz(f);
            for kind in [ModelKind::Full, ModelKind::Simplified] {
                let via_eq9 = f_v(&p, kind, s) / (p.mass_kg * s * s + f_l(&p, s));
                let rel = (via_eq9 - f_x(&p, kind, s)).norm() / f_x(&p, kind, s).norm();
                assert!(rel < 1e-13, "f = {f} Hz: rel = {rel}");
            }
        }
    }

    #[test]
    fn pressure_zero_at_omega_beta() {
        let p = ActuatorParams::paper_fig6();
        let s = Complex64::new(0.0, p.omega_beta_rad_s());
        assert!(beta(&p, s).norm() < 1e-9 * p.c_l_n_per_m);
        assert!(f_p(&p, ModelKind::Full, s).norm() < 1e-9 * f_p(&p, ModelKind::Full, s_of_hz(1.0)).norm());
    }

    #[test]
    fn alpha_vanishes_at_its_complex_root() {
        // Roots of α: s = −1/(2C_K) ± iω_α (eq. 18–19).
        let p = ActuatorParams::paper_fig6();
        let s = Complex64::new(-0.5 / p.c_k_s(), p.omega_alpha_rad_s());
        assert!(alpha(&p, s).norm() < 1e-9 * p.d_l_ns_per_m() / p.c_k_s());
    }
}
