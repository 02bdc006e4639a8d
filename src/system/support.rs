//! The actuator as the bearing housing feels it: frequency-dependent support stiffness and
//! damping coefficients, passive or under a static gain (eq. 8, 11, 13 with `u = −K y`) or any
//! frozen controller (a dynamic one as the complex gain `K(s) = −G_c(s)`).
//!
//! Per axis the chambers obey (eq. 13) `K* ΔṖ_V + K_pq ΔP_V + A* ẋ_L = Q_V`,
//! `Q_V = F_valve(s) K_v U_V` and push with `F* = A* ΔP_V − c_L x_L` (eq. 8). Closing
//! `U = −(K_x x + K_v' ẋ + K_p ΔP)` (the gain's position, velocity and pressure blocks, 2×2
//! each) and eliminating ΔP gives, for both axes at once,
//! ```text
//!     F* = −Z(s) x,   Z(s) = c_L I + A* M(s)⁻¹ N(s),
//!     M(s) = (K* s + K_pq) I + G(s) K_p,   N(s) = G(s) (K_x + s K_v') + A* s I,   G = F_valve K_v
//! ```
//! (`x = [x_L, y_L]`). Without a gain `Z = F_L(s)`, the chamber dynamic stiffness of eq. 11.
//! At `s = iω` the support is a frequency-dependent bearing in the usual rotordynamic form
//! `F = −(k + iω c) x`: `k_ij(ω) = Re Z_ij(iω)` (N/m), `c_ij(ω) = Im Z_ij(iω)/ω` (N·s/m), the
//! coefficient table programs such as ROSS take for a bearing element. It is exact for any
//! linear rotor attached at the actuator bearing: the coupled model of eq. 25–29 with the loop
//! closed is the rotor with `J_Lᵀ Z(s) J_L` added to its dynamic stiffness (tested).
//!
//! **Pressure feedback as a throttle** (paper §3.1.5). With only `K_p` (and `F_valve ≈ 1`),
//! `M = K* s + K_pq + K_v K_p`: the feedback adds the leakage `K_v K_p` between the two
//! chamber ports, exactly what "an additional passive throttle between the two output
//! orifices" would do, and moves `ω_K = K_pq/K*` to `(K_pq + K_v K_p)/K*` ([`throttle_reading`]).

use super::controller::Frozen;
use super::coupled::{check_gain_shape, Measured};
use crate::actuator::transfer::{f_valve, ModelKind};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// Vibration frequencies accepted by [`support_coefficients`] and [`gain_for_support`], Hz: far
/// beyond any rotor on either side, yet where s, s² and the valve polynomial stay finite.
pub const FREQ_RANGE_HZ: (f64, f64) = (1e-9, 1e12);

/// A 2×2 complex matrix, rows force direction (x, y), columns displacement (x, y).
pub type Matrix2c = [[Complex64; 2]; 2];

/// Support coefficients at one frequency: `F = −(k + iω c) [x_L, y_L]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportCoefficients {
    /// Excitation (vibration) frequency, Hz.
    pub freq_hz: f64,
    /// `k_ij = Re Z_ij(iω)`, N/m (rows force x, y; columns displacement x, y).
    pub stiffness_n_per_m: [[f64; 2]; 2],
    /// `c_ij = Im Z_ij(iω) / ω`, N·s/m.
    pub damping_n_s_per_m: [[f64; 2]; 2],
}

/// The (position, velocity, pressure) 2×2 blocks of a 2×6 gain, complex: a static gain's are
/// real; a dynamic controller's `K(s) = −G_c(s)` at one s.
type GainBlocks = [[[Complex64; 2]; 2]; 3];

/// The blocks of a 2×6 gain `k(r, c)`, columns as [`Measured`].
fn blocks_of(k: impl Fn(usize, usize) -> Complex64) -> GainBlocks {
    let mut b = [[[Complex64::new(0.0, 0.0); 2]; 2]; 3];
    for (kk, first) in [Measured::X_L, Measured::VX_L, Measured::DP_X]
        .into_iter()
        .enumerate()
    {
        for r in 0..2 {
            for c in 0..2 {
                b[kk][r][c] = k(r, first + c);
            }
        }
    }
    b
}

/// Z(s): the actuator forces are `F* = −Z(s) [x_L, y_L]` (both axes identical actuators,
/// valve PT2 of eq. 1 included). `gain`: 2×6 static output feedback `u = −K y` (columns
/// [`Measured::NAMES`]); `None` is the passive actuator (u = 0), whose Z is eq. 11's F_L on
/// the diagonal. Fails where `M(s)` is singular (s a pole of the chambers with the bearing
/// held).
pub fn dynamic_stiffness(
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    s: Complex64,
) -> Result<Matrix2c> {
    actuator.validate()?;
    z_of(actuator, &gain_blocks(gain)?, s)
}

/// [`dynamic_stiffness`] with any frozen controller ([`super::controller`]): a dynamic
/// controller `u = G_c(s) y` acts as the frequency-dependent gain `K(s) = −G_c(s)` in the
/// same elimination (its transfer evaluated at s).
pub fn dynamic_stiffness_with(
    actuator: &ActuatorParams,
    controller: Option<&Frozen>,
    s: Complex64,
) -> Result<Matrix2c> {
    actuator.validate()?;
    z_of(actuator, &frozen_blocks(controller, s)?, s)
}

/// The checked gain's (position, velocity, pressure) blocks; zeros for the passive actuator.
fn gain_blocks(gain: Option<&Mat<f64>>) -> Result<GainBlocks> {
    match gain {
        Some(g) => {
            check_gain_shape(g)?;
            Ok(blocks_of(|r, c| Complex64::new(g[(r, c)], 0.0)))
        }
        None => Ok(blocks_of(|_, _| Complex64::new(0.0, 0.0))),
    }
}

/// The blocks of a frozen controller at s.
fn frozen_blocks(controller: Option<&Frozen>, s: Complex64) -> Result<GainBlocks> {
    match controller {
        None => gain_blocks(None),
        Some(Frozen::Gain(k)) => gain_blocks(Some(k)),
        Some(Frozen::Dynamic(d)) => {
            let g = d.sys.eval_dense(s)?;
            if (0..2).any(|r| (0..Measured::COUNT).any(|c| !g[(r, c)].is_finite())) {
                return Err(Error::numerical(
                    "actuator support",
                    format!("the controller's transfer is not finite at s = {s} (a controller pole)"),
                ));
            }
            Ok(blocks_of(|r, c| -g[(r, c)]))
        }
    }
}

/// Z(s) for a validated actuator and checked gain blocks (the body of [`dynamic_stiffness`]).
fn z_of(actuator: &ActuatorParams, gain: &GainBlocks, s: Complex64) -> Result<Matrix2c> {
    if !s.is_finite() {
        return Err(Error::invalid(
            "actuator support",
            format!("s = {s} is not finite"),
        ));
    }
    let [kx, kv, kp] = gain;
    let g = f_valve(actuator, ModelKind::Full, s) * actuator.k_v_m3_per_v_s;
    let a_s = actuator.a_star_m2;
    let diag = actuator.k_star_m5_per_n * s + actuator.k_pq_m5_per_n_s;
    let eye = |r: usize, c: usize| if r == c { 1.0 } else { 0.0 };
    let m = |r: usize, c: usize| diag * eye(r, c) + g * kp[r][c];
    let n = |r: usize, c: usize| g * (kx[r][c] + s * kv[r][c]) + a_s * s * eye(r, c);
    let det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    let scale = m(0, 0).norm() * m(1, 1).norm() + m(0, 1).norm() * m(1, 0).norm();
    if det.norm() <= 1e-14 * scale {
        return Err(Error::numerical(
            "actuator support",
            format!("the chamber pressure equations are singular at s = {s} (a pole with the bearing held)"),
        ));
    }
    let inv = [[m(1, 1) / det, -m(0, 1) / det], [-m(1, 0) / det, m(0, 0) / det]];
    let mut z = [[Complex64::new(0.0, 0.0); 2]; 2];
    for (r, row) in z.iter_mut().enumerate() {
        for (c, zc) in row.iter_mut().enumerate() {
            *zc = actuator.c_l_n_per_m * eye(r, c) + a_s * (inv[r][0] * n(0, c) + inv[r][1] * n(1, c));
        }
    }
    Ok(z)
}

/// Support coefficients k(ω), c(ω) at each of `freqs_hz` (each finite and > 0).
pub fn support_coefficients(
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    freqs_hz: &[f64],
) -> Result<Vec<SupportCoefficients>> {
    if let Some(g) = gain {
        check_gain_shape(g)?;
    }
    let frozen = gain.map(|g| Frozen::Gain(g.clone()));
    support_coefficients_with(actuator, frozen.as_ref(), freqs_hz)
}

/// [`support_coefficients`] with any frozen controller ([`dynamic_stiffness_with`]).
pub fn support_coefficients_with(
    actuator: &ActuatorParams,
    controller: Option<&Frozen>,
    freqs_hz: &[f64],
) -> Result<Vec<SupportCoefficients>> {
    actuator.validate()?;
    freqs_hz
        .iter()
        .map(|&f| {
            crate::error::require_magnitude("frequency (Hz)", f, FREQ_RANGE_HZ.0, FREQ_RANGE_HZ.1)?;
            let w = TAU * f;
            let s = Complex64::new(0.0, w);
            let z = z_of(actuator, &frozen_blocks(controller, s)?, s)?;
            if z.iter().flatten().any(|v| !v.is_finite()) {
                return Err(Error::numerical(
                    "actuator support",
                    format!("the support coefficients overflow at {f} Hz"),
                ));
            }
            Ok(SupportCoefficients {
                freq_hz: f,
                stiffness_n_per_m: z.map(|row| row.map(|v| v.re)),
                damping_n_s_per_m: z.map(|row| row.map(|v| v.im / w)),
            })
        })
        .collect()
}

/// CSV column names of [`support_table`], ROSS's coefficient names with units.
pub const SUPPORT_COLUMNS: [&str; 9] = [
    "freq_hz",
    "kxx_n_per_m",
    "kxy_n_per_m",
    "kyx_n_per_m",
    "kyy_n_per_m",
    "cxx_n_s_per_m",
    "cxy_n_s_per_m",
    "cyx_n_s_per_m",
    "cyy_n_s_per_m",
];

/// The coefficients as a table with [`SUPPORT_COLUMNS`].
pub fn support_table(coeffs: &[SupportCoefficients]) -> crate::io::CsvTable {
    let mut t = crate::io::CsvTable::new(&SUPPORT_COLUMNS);
    for c in coeffs {
        let (k, d) = (c.stiffness_n_per_m, c.damping_n_s_per_m);
        t.push(vec![
            c.freq_hz, k[0][0], k[0][1], k[1][0], k[1][1], d[0][0], d[0][1], d[1][0], d[1][1],
        ]);
    }
    t
}

/// The pressure-feedback reading of one axis (paper §3.1.5): the leakage the gain's `K_p`
/// adds between the chamber ports, valid below the valve's cut-off (`F_valve ≈ 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrottleReading {
    /// `K_v·K_p`, the added leakage, m⁵/(N·s) (negative: the feedback removes leakage).
    pub added_leakage_m5_per_n_s: f64,
    /// `K_pq`, the valve's own leakage, m⁵/(N·s).
    pub valve_leakage_m5_per_n_s: f64,
    /// `ω_K/2π = K_pq/(2π K*)`, Hz.
    pub omega_k_open_hz: f64,
    /// `(K_pq + K_v K_p)/(2π K*)`, Hz.
    pub omega_k_closed_hz: f64,
}

/// [`ThrottleReading`] for axis `axis` (0 = x, 1 = y) of `gain`.
pub fn throttle_reading(actuator: &ActuatorParams, gain: &Mat<f64>, axis: usize) -> Result<ThrottleReading> {
    check_gain_shape(gain)?;
    if axis > 1 {
        return Err(Error::out_of_range("axis", axis as f64, "0 (x) or 1 (y)"));
    }
    let added = actuator.k_v_m3_per_v_s * gain[(axis, Measured::DP_X + axis)];
    let (kpq, ks) = (actuator.k_pq_m5_per_n_s, actuator.k_star_m5_per_n);
    Ok(ThrottleReading {
        added_leakage_m5_per_n_s: added,
        valve_leakage_m5_per_n_s: kpq,
        omega_k_open_hz: kpq / (TAU * ks),
        omega_k_closed_hz: (kpq + added) / (TAU * ks),
    })
}

/// The decentralised gain that makes the actuator a support of stiffness `stiffness_n_per_m`
/// and damping `damping_n_s_per_m` at the vibration frequency `freq_hz` (both axes alike), for
/// a chosen pressure gain `k_p_v_per_pa`.
///
/// For fixed K_p, Z is affine in `K_x + s K_v` (module docs): with `M = K* s + K_pq + G K_p`,
/// `Z = c_L + A*(G (K_x + s K_v) + A* s)/M`, so `Z(iω₀) = k + iω₀ c` is met exactly by
/// `K_x + iω₀ K_v = ((k + iω₀ c − c_L) M/A* − iω₀ A*)/G`. One frequency is matched; elsewhere the
/// support follows from the gain, and stability on a rotor is for the caller to check.
pub fn gain_for_support(
    actuator: &ActuatorParams,
    freq_hz: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    k_p_v_per_pa: f64,
) -> Result<Mat<f64>> {
    actuator.validate()?;
    crate::error::require_magnitude("target frequency (Hz)", freq_hz, FREQ_RANGE_HZ.0, FREQ_RANGE_HZ.1)?;
    // Bearings span ~1e4…1e10 N/m and ~1e1…1e7 N·s/m; beyond these bounds a value is a unit
    // error. K_p of 1e-3 V/Pa would put 1 kV on the valve per bar.
    for (name, v, bound) in [
        ("target stiffness (N/m)", stiffness_n_per_m, 1e13),
        ("target damping (N·s/m)", damping_n_s_per_m, 1e10),
        ("pressure gain K_p (V/Pa)", k_p_v_per_pa, 1e-3),
    ] {
        if !(v.is_finite() && v.abs() <= bound) {
            return Err(Error::out_of_range(
                name,
                v,
                format!("must be finite with magnitude ≤ {bound:e} (SI units)"),
            ));
        }
    }
    let w = TAU * freq_hz;
    let s = Complex64::new(0.0, w);
    let g = f_valve(actuator, ModelKind::Full, s) * actuator.k_v_m3_per_v_s;
    let a_s = actuator.a_star_m2;
    let m = actuator.k_star_m5_per_n * s + actuator.k_pq_m5_per_n_s + g * k_p_v_per_pa;
    let target = Complex64::new(stiffness_n_per_m, w * damping_n_s_per_m);
    let x = ((target - actuator.c_l_n_per_m) * m / a_s - a_s * s) / g;
    if !x.is_finite() {
        return Err(Error::numerical(
            "support synthesis",
            format!("the gain for k = {stiffness_n_per_m:e} N/m, c = {damping_n_s_per_m:e} N·s/m at {freq_hz} Hz overflows"),
        ));
    }
    let mut k = Mat::<f64>::zeros(2, 6);
    for axis in 0..2 {
        k[(axis, Measured::X_L + axis)] = x.re;
        k[(axis, Measured::VX_L + axis)] = x.im / w;
        k[(axis, Measured::DP_X + axis)] = k_p_v_per_pa;
    }
    Ok(k)
}
