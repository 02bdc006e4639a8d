//! Actuator parameters (paper Fig. 6) and the derived constants of eq. 10–14 and 18–21.
//!
//! Model files carry the SI unit in every field name:
//!
//! ```toml
//! [actuator]
//! xi_v = 0.55                  # ξ_v, servo-valve damping ratio (–)
//! omega_v_rad_s = 1950.0       # ω_v, servo-valve natural frequency
//! k_pq_m5_per_n_s = 4.23e-12   # K_pq, leakage coefficient (eq. 5)
//! k_v_m3_per_v_s = 1.96e-5     # K_v, loop gain of the servo valve (eq. 1)
//! a_star_m2 = 6.54e-4          # A*, characteristic membrane area (eq. 6, 8)
//! k_star_m5_per_n = 4.25e-14   # K*, oil compressibility and membrane buckling (eq. 7)
//! c_l_n_per_m = 1.63e6         # c_L, membrane stiffness (eq. 8)
//! mass_kg = 3.41               # m, load mass of the test rig (eq. 15)
//! u_v0_v = 1.0                 # U_V0, amplitude of the input voltage
//! ```
//!
//! Every field is required: a missing field is an error, never a silent default.

use crate::error::{require_in_range, require_magnitude, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// Physical parameters of one actuator axis (one servo valve, two opposing chambers) and the
/// load mass of the test rig. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    /// ξ_v, damping ratio of the servo valve (eq. 1), dimensionless.
    pub xi_v: f64,
    /// ω_v, natural frequency of the servo valve (eq. 1), rad/s.
    pub omega_v_rad_s: f64,
    /// K_pq, leakage coefficient (eq. 5), m⁵/(N·s).
    pub k_pq_m5_per_n_s: f64,
    /// K_v, loop gain of the servo valve (eq. 1), m³/(V·s).
    pub k_v_m3_per_v_s: f64,
    /// A*, characteristic membrane area (eq. 6, 8), m².
    pub a_star_m2: f64,
    /// K*, oil compressibility and membrane buckling (eq. 6, 7), m⁵/N.
    pub k_star_m5_per_n: f64,
    /// c_L, membrane stiffness in the force direction (eq. 8), N/m.
    pub c_l_n_per_m: f64,
    /// m, mass loading the actuator on the test rig (eq. 15), kg.
    pub mass_kg: f64,
    /// U_V0, amplitude of the input voltage used for the paper's plots, V.
    pub u_v0_v: f64,
}

/// The on-disk form of an actuator file: one `[actuator]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorFile {
    /// The actuator parameters.
    pub actuator: ActuatorParams,
}

impl Default for ActuatorParams {
    /// The values of the paper's Fig. 6.
    fn default() -> Self {
        Self::paper_fig6()
    }
}

impl ActuatorParams {
    /// The data of the paper's Fig. 6 (test facility of Fig. 4).
    pub const fn paper_fig6() -> Self {
        ActuatorParams {
            xi_v: 0.55,
            omega_v_rad_s: 1950.0,
            k_pq_m5_per_n_s: 4.23e-12,
            k_v_m3_per_v_s: 1.96e-5,
            a_star_m2: 6.54e-4,
            k_star_m5_per_n: 4.25e-14,
            c_l_n_per_m: 1.63e6,
            mass_kg: 3.41,
            u_v0_v: 1.0,
        }
    }

    /// Upper bound accepted for ξ_v. A servo valve is an underdamped or mildly overdamped PT2;
    /// values beyond this are almost certainly a unit or typing error.
    pub const XI_V_MAX: f64 = 10.0;

    /// Smallest and largest magnitude accepted for any parameter in SI units. Real actuators
    /// span about 1e-15 (K*) to 1e7 (c_L); a value outside 1e-30…1e30 is a unit or typing error,
    /// and inside it no derived constant (products and ratios of three parameters) overflows.
    pub const MAGNITUDE_RANGE: (f64, f64) = (1e-30, 1e30);

    /// Check every field: finite and > 0 within [`Self::MAGNITUDE_RANGE`], ξ_v in (0, 10]. The
    /// error names the field, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        require_in_range("xi_v", self.xi_v, 0.0, Self::XI_V_MAX)?;
        let (lo, hi) = Self::MAGNITUDE_RANGE;
        for (field, v) in [
            ("omega_v_rad_s", self.omega_v_rad_s),
            ("k_pq_m5_per_n_s", self.k_pq_m5_per_n_s),
            ("k_v_m3_per_v_s", self.k_v_m3_per_v_s),
            ("a_star_m2", self.a_star_m2),
            ("k_star_m5_per_n", self.k_star_m5_per_n),
            ("c_l_n_per_m", self.c_l_n_per_m),
            ("mass_kg", self.mass_kg),
            ("u_v0_v", self.u_v0_v),
        ] {
            require_magnitude(field, v, lo, hi)?;
        }
        Ok(())
    }

    /// Parse and validate an actuator file held in memory; `origin` names it in errors.
    ///
    /// An optional `[nonlinear]` table (parameters of the nonlinear model, see
    /// [`super::nonlinear::SimFile`]) is accepted and validated, so one file serves every command.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        Ok(super::nonlinear::SimFile::from_toml_str(text, origin)?.actuator)
    }

    /// Load and validate an actuator file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The TOML text of this parameter set (round-trips through [`ActuatorParams::from_toml_str`]).
    pub fn to_toml_string(&self) -> Result<String> {
        crate::io::to_toml_string(&ActuatorFile { actuator: *self })
    }

    /// Save atomically as TOML.
    pub fn save(&self, path: &Path) -> Result<()> {
        self.validate()?;
        crate::io::write_atomic(path, self.to_toml_string()?.as_bytes())
    }

    /// b = A*·K_v / K_pq, gain of the control voltage on the force (eq. 10, 14), N/V.
    pub fn b_n_per_v(&self) -> f64 {
        self.a_star_m2 * self.k_v_m3_per_v_s / self.k_pq_m5_per_n_s
    }

    /// C_K = K* / K_pq, lag coefficient of the control force (eq. 12), s.
    pub fn c_k_s(&self) -> f64 {
        self.k_star_m5_per_n / self.k_pq_m5_per_n_s
    }

    /// d_L = A*²/K_pq + C_K·c_L, passive damping coefficient (eq. 14), N·s/m.
    pub fn d_l_ns_per_m(&self) -> f64 {
        self.a_star_m2 * self.a_star_m2 / self.k_pq_m5_per_n_s + self.c_k_s() * self.c_l_n_per_m
    }

    /// ω_K = 1 / C_K, corner of the force lag (§3.1.5), rad/s.
    pub fn omega_k_rad_s(&self) -> f64 {
        1.0 / self.c_k_s()
    }

    /// Low-frequency cut-off c_L / d_L of F_x (§5.1), rad/s.
    pub fn cutoff_rad_s(&self) -> f64 {
        self.c_l_n_per_m / self.d_l_ns_per_m()
    }

    /// ω_α = sqrt(d_L/(C_K m) − 1/(4 C_K²)), the exact root of α(s) (eq. 18–19), rad/s.
    ///
    /// Returns `NaN` when the radicand is negative (α(s) has no oscillatory root).
    pub fn omega_alpha_rad_s(&self) -> f64 {
        let ck = self.c_k_s();
        let r = self.d_l_ns_per_m() / (ck * self.mass_kg) - 1.0 / (4.0 * ck * ck);
        if r >= 0.0 {
            r.sqrt()
        } else {
            f64::NAN
        }
    }

    /// ω_α ≈ sqrt(A*² / (K* m)), the approximation of eq. 19, rad/s.
    pub fn omega_alpha_approx_rad_s(&self) -> f64 {
        (self.a_star_m2 * self.a_star_m2 / (self.k_star_m5_per_n * self.mass_kg)).sqrt()
    }

    /// ω_β = sqrt(c_L / m), the zero of F_P (eq. 20–21), rad/s.
    pub fn omega_beta_rad_s(&self) -> f64 {
        (self.c_l_n_per_m / self.mass_kg).sqrt()
    }

    /// Static gain of F_x: b / c_L (eq. 16 at s = 0), m/V.
    pub fn static_gain_m_per_v(&self) -> f64 {
        self.b_n_per_v() / self.c_l_n_per_m
    }

    /// All derived quantities at once, for reports.
    pub fn derived(&self) -> DerivedQuantities {
        let hz = |w: f64| w / (2.0 * PI);
        DerivedQuantities {
            b_n_per_v: self.b_n_per_v(),
            c_k_s: self.c_k_s(),
            d_l_ns_per_m: self.d_l_ns_per_m(),
            omega_k_rad_s: self.omega_k_rad_s(),
            cutoff_hz: hz(self.cutoff_rad_s()),
            f_alpha_hz: hz(self.omega_alpha_rad_s()),
            f_alpha_approx_hz: hz(self.omega_alpha_approx_rad_s()),
            f_beta_hz: hz(self.omega_beta_rad_s()),
            static_gain_m_per_v: self.static_gain_m_per_v(),
        }
    }
}

/// Derived constants of the actuator (eq. 10–14, 18–21), with units in the names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DerivedQuantities {
    /// b = A*K_v/K_pq, N/V (eq. 14).
    pub b_n_per_v: f64,
    /// C_K = K*/K_pq, s (eq. 12).
    pub c_k_s: f64,
    /// d_L = A*²/K_pq + C_K c_L, N·s/m (eq. 14). Key `d_l_n_s_per_m` in files (N·s/m written
    /// `n_s_per_m` everywhere); the old `d_l_ns_per_m` is still read.
    #[serde(rename = "d_l_n_s_per_m", alias = "d_l_ns_per_m")]
    pub d_l_ns_per_m: f64,
    /// ω_K = 1/C_K, rad/s (§3.1.5).
    pub omega_k_rad_s: f64,
    /// c_L/d_L expressed in Hz (§5.1).
    pub cutoff_hz: f64,
    /// ω_α/2π from the exact root of α(s) (eq. 19), Hz.
    pub f_alpha_hz: f64,
    /// ω_α/2π from the approximation sqrt(A*²/(K* m)) (eq. 19), Hz.
    pub f_alpha_approx_hz: f64,
    /// ω_β/2π = sqrt(c_L/m)/2π (eq. 21), Hz.
    pub f_beta_hz: f64,
    /// b/c_L, m/V.
    pub static_gain_m_per_v: f64,
}

impl DerivedQuantities {
    /// Rows `(key, value, unit, meaning)` for human-readable tables.
    pub fn rows(&self) -> Vec<(&'static str, f64, &'static str, &'static str)> {
        vec![
            ("b_n_per_v", self.b_n_per_v, "N/V", "b = A*·K_v/K_pq (eq. 14)"),
            ("c_k_s", self.c_k_s, "s", "C_K = K*/K_pq (eq. 12)"),
            (
                "d_l_n_s_per_m",
                self.d_l_ns_per_m,
                "N·s/m",
                "d_L = A*²/K_pq + C_K·c_L (eq. 14)",
            ),
            (
                "omega_k_rad_s",
                self.omega_k_rad_s,
                "rad/s",
                "ω_K = 1/C_K (§3.1.5)",
            ),
            (
                "cutoff_hz",
                self.cutoff_hz,
                "Hz",
                "low-frequency cut-off c_L/d_L (§5.1)",
            ),
            (
                "f_alpha_hz",
                self.f_alpha_hz,
                "Hz",
                "ω_α, exact root of α(s) (eq. 19)",
            ),
            (
                "f_alpha_approx_hz",
                self.f_alpha_approx_hz,
                "Hz",
                "ω_α ≈ sqrt(A*²/(K*·m)) (eq. 19)",
            ),
            ("f_beta_hz", self.f_beta_hz, "Hz", "ω_β = sqrt(c_L/m) (eq. 21)"),
            (
                "static_gain_m_per_v",
                self.static_gain_m_per_v,
                "m/V",
                "F_x(0) = b/c_L (eq. 16)",
            ),
        ]
    }
}

/// Parameters accepted by error messages and docs; kept beside the struct so they cannot drift.
pub const FIELD_NAMES: [&str; 9] = [
    "xi_v",
    "omega_v_rad_s",
    "k_pq_m5_per_n_s",
    "k_v_m3_per_v_s",
    "a_star_m2",
    "k_star_m5_per_n",
    "c_l_n_per_m",
    "mass_kg",
    "u_v0_v",
];
