//! Nonlinear model of one actuator axis loaded by the test-rig mass: spool PT2 with saturation
//! (eq. 1), square-root four-way valve with leakage (eq. 2–5, see [`super::valve`]), both
//! chambers as states (continuity eq. 6–7), membrane force (eq. 8) and the mass (eq. 15).
//!
//! States, in this order (pressures relative to the centre pressure (P+R)/2 for the error
//! control; add [`NonlinearActuator::centre_pa`] for absolute values):
//! ```text
//! x_l_m, v_l_m_s, p_a_rel_pa, p_b_rel_pa, spool_v, spool_rate_v_s, vol_m3
//! ÿ/ω_v² + 2ξ_v ẏ/ω_v + y = sat(U_V)                   spool in volts, sat at ±U_N (eq. 1)
//! 2K* ṗ_A = (Q_A − A* ẋ_L) · γ_A,  2K* ṗ_B = (Q_B + A* ẋ_L) · γ_B   (eq. 6–7 per chamber)
//! m ẍ_L = A* (p_A − p_B) − c_L x_L                     (eq. 8, 15)
//! V̇ = Q = (Q_A − Q_B)/2                                 (volume delivered, for eq. 6)
//! ```
//! The flow law uses sat(y) (spool end stops at ±U_N). Each chamber holds the half volume
//! V_L/2, so its capacitance is V_L/(2β_K) = 2K* by eq. 7 (K_M split alike); subtracting the two
//! continuity equations gives exactly eq. 6, Q = A* ẋ_L + K* ΔṖ_V. γ is the pressure bound:
//! 1 inside the band, falling smoothly (3s² − 2s³) to 0 at the cavitation floor for a falling
//! pressure and at the supply pressure P for a rising one; where γ < 1 the fluid is taken as
//! infinitely compliant (gas release / relief), which is the only place eq. 6 does not hold.
//!
//! At the centre (all states 0, U_V = 0) the linearisation is eq. 13 in the coordinates
//! (x_L, ẋ_L, ΔP_V = p_A − p_B, Q_V = K_v y, Q̇_V) plus a decoupled common-mode pressure
//! p_A + p_B with the pole −K_pq/K*; `tests/sim_nonlinear.rs` checks this.

use super::params::ActuatorParams;
use super::valve::FourWayValve;
use crate::error::{require_magnitude, require_non_negative, Error, Result};
use crate::ode::OdeSystem;
use crate::signal::Signal;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Parameters of the nonlinear model that the paper does not give. The defaults are
/// **assumptions** (typical industrial servo-hydraulics), not values from the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NonlinearParams {
    /// ΔP_S = P − R, supply pressure difference (eq. 3–4), Pa. Assumed 21 MPa (210 bar).
    pub supply_pressure_diff_pa: f64,
    /// R, return pressure, absolute, Pa. Assumed 0.1 MPa (tank at atmosphere; the paper: R ≈ 0).
    pub return_pressure_pa: f64,
    /// U_N, nominal (rated) voltage of the servo valve, V. Assumed 10 V, the usual rating.
    pub nominal_voltage_v: f64,
    /// p_tr, width of the laminar core of the √ law (eq. 2) around zero pressure drop, Pa.
    /// Assumed 0.1 MPa (1 bar).
    pub laminar_transition_pa: f64,
    /// Cavitation floor of the chamber pressures, absolute, Pa. Assumed 10 kPa (air release).
    pub cavitation_pressure_pa: f64,
    /// Width of the band above the floor (and below the supply) over which the pressure bound
    /// acts, Pa. Assumed 50 kPa.
    pub pressure_bound_band_pa: f64,
}

impl Default for NonlinearParams {
    fn default() -> Self {
        Self::assumed_defaults()
    }
}

impl NonlinearParams {
    /// The documented assumptions (not paper values): 210 bar supply, 1 bar return, U_N = 10 V,
    /// 1 bar laminar core, 0.1 bar cavitation floor, 0.5 bar bound band.
    pub const fn assumed_defaults() -> Self {
        NonlinearParams {
            supply_pressure_diff_pa: 21.0e6,
            return_pressure_pa: 1.0e5,
            nominal_voltage_v: 10.0,
            laminar_transition_pa: 1.0e5,
            cavitation_pressure_pa: 1.0e4,
            pressure_bound_band_pa: 5.0e4,
        }
    }

    /// Check ranges: all finite; ΔP_S, U_N, p_tr, band > 0; R, floor ≥ 0; floor + band < R;
    /// p_tr and band < ΔP_S/4.
    pub fn validate(&self) -> Result<()> {
        // Plausible magnitudes (SI): outside them a value is a unit or typing error, and the
        // √ law and the voltage clip lose meaning (U_N = 1e-7 V made the clip range empty).
        require_magnitude("supply_pressure_diff_pa", self.supply_pressure_diff_pa, 1e4, 1e9)?;
        require_non_negative("return_pressure_pa", self.return_pressure_pa)?;
        require_magnitude("nominal_voltage_v", self.nominal_voltage_v, 1e-3, 1e4)?;
        require_magnitude("laminar_transition_pa", self.laminar_transition_pa, 1e-3, 1e8)?;
        require_non_negative("cavitation_pressure_pa", self.cavitation_pressure_pa)?;
        require_magnitude("pressure_bound_band_pa", self.pressure_bound_band_pa, 1e-3, 1e8)?;
        for (field, v) in [
            ("return_pressure_pa", self.return_pressure_pa),
            ("cavitation_pressure_pa", self.cavitation_pressure_pa),
        ] {
            if v > 1e8 {
                return Err(Error::out_of_range(field, v, "must be 0…1e8 Pa (SI units)"));
            }
        }
        let quarter = 0.25 * self.supply_pressure_diff_pa;
        let range = |field: &str, value: f64, allowed: String| Error::out_of_range(field, value, allowed);
        if self.laminar_transition_pa >= quarter {
            return Err(range(
                "laminar_transition_pa",
                self.laminar_transition_pa,
                format!("must be < supply_pressure_diff_pa/4 = {quarter:e}"),
            ));
        }
        if self.pressure_bound_band_pa >= quarter {
            return Err(range(
                "pressure_bound_band_pa",
                self.pressure_bound_band_pa,
                format!("must be < supply_pressure_diff_pa/4 = {quarter:e}"),
            ));
        }
        let top = self.return_pressure_pa - self.pressure_bound_band_pa;
        if self.cavitation_pressure_pa >= top {
            return Err(range(
                "cavitation_pressure_pa",
                self.cavitation_pressure_pa,
                format!("must be < return_pressure_pa − pressure_bound_band_pa = {top:e}"),
            ));
        }
        Ok(())
    }
}

/// An actuator file with an optional `[nonlinear]` table next to `[actuator]`. When the table
/// is present every field of it is required.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimFile {
    /// The linear-model parameters (Fig. 6).
    pub actuator: ActuatorParams,
    /// The nonlinear-model parameters; `None` means the assumed defaults.
    pub nonlinear: Option<NonlinearParams>,
}

impl SimFile {
    /// Parse and validate; `origin` names the text in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let f: SimFile = crate::io::from_toml_str(text, origin)?;
        let at = |e: Error| e.in_file(Path::new(origin));
        f.actuator.validate().map_err(at)?;
        if let Some(nl) = &f.nonlinear {
            nl.validate().map_err(at)?;
        }
        Ok(f)
    }

    /// Load and validate a file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
}

/// State indices of [`NonlinearActuator`].
#[derive(Debug, Clone, Copy)]
pub struct NlState;

impl NlState {
    /// x_L, m.
    pub const X: usize = 0;
    /// ẋ_L, m/s.
    pub const V: usize = 1;
    /// p_A − (P+R)/2, Pa.
    pub const PA: usize = 2;
    /// p_B − (P+R)/2, Pa.
    pub const PB: usize = 3;
    /// Spool opening y, V (Q_V = K_v y).
    pub const Y: usize = 4;
    /// ẏ, V/s.
    pub const YDOT: usize = 5;
    /// ∫Q dt, m³.
    pub const VOL: usize = 6;
    /// Names with units, in index order.
    pub const NAMES: [&'static str; 7] = [
        "x_l_m",
        "v_l_m_s",
        "p_a_rel_pa",
        "p_b_rel_pa",
        "spool_v",
        "spool_rate_v_s",
        "vol_m3",
    ];
}

/// The nonlinear actuator driven by an input voltage signal.
#[derive(Debug, Clone)]
pub struct NonlinearActuator<'a> {
    /// Linear-model parameters.
    pub params: ActuatorParams,
    /// Nonlinear parameters.
    pub nl: NonlinearParams,
    /// The valve built from both.
    pub valve: FourWayValve,
    input: &'a Signal,
}

fn smoothstep(s: f64) -> f64 {
    if s <= 0.0 {
        0.0
    } else if s >= 1.0 {
        1.0
    } else {
        s * s * (3.0 - 2.0 * s)
    }
}

impl<'a> NonlinearActuator<'a> {
    /// Validate both parameter sets and build the model driven by `input` (U_V in volts).
    pub fn new(params: ActuatorParams, nl: NonlinearParams, input: &'a Signal) -> Result<Self> {
        params.validate()?;
        nl.validate()?;
        let valve = FourWayValve {
            k_v_m3_per_v_s: params.k_v_m3_per_v_s,
            k_pq_m5_per_n_s: params.k_pq_m5_per_n_s,
            supply_pa: nl.return_pressure_pa + nl.supply_pressure_diff_pa,
            return_pa: nl.return_pressure_pa,
            laminar_transition_pa: nl.laminar_transition_pa,
        };
        Ok(NonlinearActuator {
            params,
            nl,
            valve,
            input,
        })
    }

    /// (P + R)/2, absolute chamber pressure at rest, Pa.
    pub fn centre_pa(&self) -> f64 {
        self.valve.centre_pa()
    }

    /// The state at rest (valve centred, chambers at (P+R)/2).
    pub fn rest_state(&self) -> Vec<f64> {
        vec![0.0; 7]
    }

    /// Pressure-bound factor γ of one chamber for absolute pressure `p` changing with sign of `rate`.
    fn bound(&self, p_abs: f64, rate: f64) -> f64 {
        let band = self.nl.pressure_bound_band_pa;
        if rate < 0.0 {
            smoothstep((p_abs - self.nl.cavitation_pressure_pa) / band)
        } else {
            smoothstep((self.valve.supply_pa - p_abs) / band)
        }
    }

    /// Pressure rates of both chambers and the load flow for chamber pressures `pa_rel_pa`,
    /// `pb_rel_pa` (relative to [`NonlinearActuator::centre_pa`]), spool position `y_v` (volts,
    /// clipped at ±U_N here) and bearing velocity `v_m_s`: eq. 6 per chamber with the √ law of
    /// the valve and the pressure bounds. Returns `(dp_a/dt, dp_b/dt, Q)` in Pa/s, Pa/s, m³/s.
    ///
    /// This is the chamber half of [`NonlinearActuator::rhs_u`], shared with the coupled
    /// rotor run-up, where the bearing velocity comes from the rotor.
    pub fn chamber_rates(&self, pa_rel_pa: f64, pb_rel_pa: f64, y_v: f64, v_m_s: f64) -> (f64, f64, f64) {
        let p = &self.params;
        let un = self.nl.nominal_voltage_v;
        let c = self.centre_pa();
        let (pa, pb) = (c + pa_rel_pa, c + pb_rel_pa);
        let (qa, qb) = self.valve.port_flows(y_v.clamp(-un, un), pa, pb);
        let ra = qa - p.a_star_m2 * v_m_s;
        let rb = qb + p.a_star_m2 * v_m_s;
        let cap = 2.0 * p.k_star_m5_per_n;
        (
            ra / cap * self.bound(pa, ra),
            rb / cap * self.bound(pb, rb),
            0.5 * (qa - qb),
        )
    }

    /// Right-hand side for a given input voltage `u_v` (the [`OdeSystem`] evaluates the signal).
    pub fn rhs_u(&self, x: &[f64], u_v: f64, dxdt: &mut [f64]) {
        let p = &self.params;
        let un = self.nl.nominal_voltage_v;
        let v = x[NlState::V];
        let (dpa, dpb, q) = self.chamber_rates(x[NlState::PA], x[NlState::PB], x[NlState::Y], v);
        let w = p.omega_v_rad_s;
        dxdt[NlState::X] = v;
        dxdt[NlState::V] =
            (p.a_star_m2 * (x[NlState::PA] - x[NlState::PB]) - p.c_l_n_per_m * x[NlState::X]) / p.mass_kg;
        dxdt[NlState::PA] = dpa;
        dxdt[NlState::PB] = dpb;
        dxdt[NlState::Y] = x[NlState::YDOT];
        dxdt[NlState::YDOT] =
            w * w * (u_v.clamp(-un, un) - x[NlState::Y]) - 2.0 * p.xi_v * w * x[NlState::YDOT];
        dxdt[NlState::VOL] = q;
    }

    /// Load flow Q = (Q_A − Q_B)/2 at state `x`, m³/s.
    pub fn load_flow(&self, x: &[f64]) -> f64 {
        let un = self.nl.nominal_voltage_v;
        let c = self.centre_pa();
        self.valve.load_flow(
            x[NlState::Y].clamp(-un, un),
            c + x[NlState::PA],
            c + x[NlState::PB],
        )
    }

    /// Typical magnitude of each state for an input of `u_peak_v` volts (tolerance scaling).
    pub fn state_scales(&self, u_peak_v: f64) -> Vec<f64> {
        let p = &self.params;
        let u = u_peak_v
            .abs()
            .clamp(1e-6_f64.min(self.nl.nominal_voltage_v), self.nl.nominal_voltage_v);
        let x = p.static_gain_m_per_v() * u;
        let dp = (p.k_v_m3_per_v_s / p.k_pq_m5_per_n_s * u).min(self.nl.supply_pressure_diff_pa);
        let w = p.omega_alpha_rad_s().max(p.omega_beta_rad_s());
        vec![x, x * w, dp, dp, u, u * p.omega_v_rad_s, p.a_star_m2 * x]
    }
}

impl OdeSystem for NonlinearActuator<'_> {
    fn dim(&self) -> usize {
        7
    }

    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        self.rhs_u(x, self.input.value(t), dxdt);
    }

    fn state_names(&self) -> Vec<String> {
        NlState::NAMES.iter().map(|s| s.to_string()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        NonlinearParams::assumed_defaults().validate().unwrap();
        let mut nl = NonlinearParams::assumed_defaults();
        nl.cavitation_pressure_pa = 2e5;
        let e = nl.validate().unwrap_err().to_string();
        assert!(e.contains("cavitation_pressure_pa"), "{e}");
        let mut nl = NonlinearParams::assumed_defaults();
        nl.supply_pressure_diff_pa = -1.0;
        assert!(nl
            .validate()
            .unwrap_err()
            .to_string()
            .contains("supply_pressure_diff_pa"));
    }

    #[test]
    fn file_with_partial_nonlinear_table_is_rejected() {
        let base = ActuatorParams::paper_fig6().to_toml_string().unwrap();
        let f = SimFile::from_toml_str(&base, "a.toml").unwrap();
        assert!(f.nonlinear.is_none());
        let partial = format!("{base}\n[nonlinear]\nsupply_pressure_diff_pa = 2e7\n");
        let e = SimFile::from_toml_str(&partial, "b.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("b.toml") && e.contains("missing field"), "{e}");
    }
}
