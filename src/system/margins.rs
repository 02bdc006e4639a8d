//! Stability margins of the actuator control loop `U_V = −K y` of the coupled system (eq. 26–29)
//! at one rotor speed, the loop broken at the valve inputs `U_Vx, U_Vy`.
//!
//! The loop transfer at the plant input is `L(s) = K C_y (sI − A)⁻¹ B` (2×2; A, B of eq. 28–29,
//! C_y the six measured outputs), evaluated by the Hessenberg frequency response
//! ([`crate::lti::freq_response`]). Reported, with the definitions of [`crate::lti::margins`]:
//! - loop-at-a-time margins at `U_Vx` with the `U_Vy` loop closed,
//!   `l_x = L_xx − L_xy L_yx / (1 + L_yy)`, and the same for `U_Vy` (what MATLAB's `loopmargin`
//!   calls loop-at-a-time margins);
//! - the MIMO balanced disk margin at the plant input, `1/max_ω σ̄(S − ½I)`, `S = (I + L)⁻¹`,
//!   a bound for simultaneous gain/phase changes in both channels.
//!
//! Margins have their classical meaning only when the closed loop is stable (and, for the loop
//! at one channel, the loop with only the other channel closed): [`LoopMargins`] reports the
//! closed-loop spectral abscissa beside them.

use super::controller::{closed_loop_parts, Controller, Frozen};
use super::coupled::{check_gain_shape, CoupledSystem, Measured};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::lti::freq_response::FreqResponseEvaluator;
use crate::lti::margins::{
    adaptive_samples, refined_max, sigma_max_2x2, siso_margins, AtFrequency, SisoMargins,
};
use crate::lti::StateSpace;
use crate::rotor::RotorModel;
use faer::Mat;
use num_complex::Complex64;

/// The loop's margins at one rotor speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LoopMargins {
    /// Rotor speed, Hz.
    pub speed_hz: f64,
    /// Largest real part of the closed-loop eigenvalues, 1/s (< 0: stable).
    pub closed_loop_max_re_per_s: f64,
    /// Loop-at-a-time margins at U_Vx (U_Vy loop closed) and at U_Vy (U_Vx loop closed).
    pub channels: [SisoMargins; 2],
    /// MIMO balanced disk margin at the plant input, `1/max σ̄(S − ½I)`.
    pub mimo_disk_margin: AtFrequency,
    /// Frequency samples used after the adaptive refinement.
    pub samples: usize,
}

/// The 2×2 loop transfer `L = K C_y (sI − A)⁻¹ B` of the coupled system at `speed_hz`.
pub fn loop_transfer(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: &Mat<f64>,
    speed_hz: f64,
) -> Result<StateSpace> {
    check_gain_shape(gain)?;
    crate::error::require_non_negative("rotor speed (Hz)", speed_hz)?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    loop_of(&cs, gain)
}

/// [`loop_transfer`] with any controller frozen at `speed_hz` ([`loop_margins_with`]).
pub fn loop_transfer_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: &Controller,
    speed_hz: f64,
) -> Result<StateSpace> {
    crate::error::require_non_negative("rotor speed (Hz)", speed_hz)?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    match controller.frozen_at(speed_hz) {
        Frozen::Gain(k) => loop_of(&cs, &k),
        Frozen::Dynamic(d) => d.loop_transfer(&cs),
    }
}

/// `L = K C_y (sI − A)⁻¹ B` of an assembled coupled system.
fn loop_of(cs: &CoupledSystem, gain: &Mat<f64>) -> Result<StateSpace> {
    let cy = cs.plant.c.subrows(0, Measured::COUNT).to_owned();
    let c = gain * &cy;
    StateSpace::new(cs.plant.a.clone(), cs.plant.b.clone(), c, Mat::zeros(2, 2))
}

/// Loop-at-a-time transfer at channel `i` (0 = U_Vx, 1 = U_Vy) from the 2×2 loop transfer `l`,
/// with the other loop closed: `L_ii − L_ij L_ji/(1 + L_jj)`.
pub fn one_loop(l: [[Complex64; 2]; 2], i: usize) -> Complex64 {
    let j = 1 - i;
    l[i][i] - l[i][j] * l[j][i] / (1.0 + l[j][j])
}

fn input_sensitivity_half(l: [[Complex64; 2]; 2]) -> f64 {
    let one = Complex64::new(1.0, 0.0);
    let m = [[one + l[0][0], l[0][1]], [l[1][0], one + l[1][1]]];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let s = [[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]];
    let half = Complex64::new(0.5, 0.0);
    sigma_max_2x2([[s[0][0] - half, s[0][1]], [s[1][0], s[1][1] - half]])
}

/// The frequency grid of [`loop_margins`]: `base_points` log-spaced points on
/// `[lo_hz, hi_hz]`, refined adaptively ([`adaptive_samples`]) up to `max_points`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginGrid {
    /// Lowest frequency, Hz.
    pub lo_hz: f64,
    /// Highest frequency, Hz (well beyond the valve's natural frequency).
    pub hi_hz: f64,
    /// Initial log-spaced points.
    pub base_points: usize,
    /// Largest number of points after refinement.
    pub max_points: usize,
}

impl Default for MarginGrid {
    /// 0.1 Hz … 10 kHz, 400 initial points, at most 200 000.
    fn default() -> Self {
        MarginGrid {
            lo_hz: 0.1,
            hi_hz: 1e4,
            base_points: 400,
            max_points: 200_000,
        }
    }
}

/// Margins of the loop closed by `gain` at rotor speed `speed_hz`, from L sampled on `grid`
/// (refined wherever l_x or l_y turns by more than 10° or changes by 20 % between samples).
pub fn loop_margins(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: &Mat<f64>,
    speed_hz: f64,
    grid: &MarginGrid,
) -> Result<LoopMargins> {
    check_gain_shape(gain)?;
    loop_margins_frozen(rotor, actuator, &Frozen::Gain(gain.clone()), speed_hz, grid)
}

/// [`loop_margins`] with any controller frozen at `speed_hz` ([`super::controller`]): for a
/// dynamic controller `G_c`, `L = −G_c C_y (sI − A)⁻¹ B` over the state `[z; x_c]`.
pub fn loop_margins_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: &Controller,
    speed_hz: f64,
    grid: &MarginGrid,
) -> Result<LoopMargins> {
    loop_margins_frozen(rotor, actuator, &controller.frozen_at(speed_hz), speed_hz, grid)
}

fn loop_margins_frozen(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    frozen: &Frozen,
    speed_hz: f64,
    grid: &MarginGrid,
) -> Result<LoopMargins> {
    for (field, f) in [
        ("lowest margin frequency (Hz)", grid.lo_hz),
        ("highest margin frequency (Hz)", grid.hi_hz),
    ] {
        crate::error::require_magnitude(field, f, 1e-9, 1e12)?;
    }
    crate::error::require_non_negative("rotor speed (Hz)", speed_hz)?;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    let sys = match frozen {
        Frozen::Gain(k) => loop_of(&cs, k)?,
        Frozen::Dynamic(d) => d.loop_transfer(&cs)?,
    };
    let ev = FreqResponseEvaluator::new(&sys);
    let batch = |fs: &[f64]| -> Result<Vec<[[Complex64; 2]; 2]>> {
        let fr = ev.eval_hz(fs)?;
        Ok((0..fs.len())
            .map(|k| {
                [
                    [fr.get(k, 0, 0), fr.get(k, 0, 1)],
                    [fr.get(k, 1, 0), fr.get(k, 1, 1)],
                ]
            })
            .collect())
    };
    let eval = |f: f64| -> Result<[[Complex64; 2]; 2]> { Ok(batch(&[f])?[0]) };
    let (freqs_hz, samples) = adaptive_samples(
        grid.lo_hz,
        grid.hi_hz,
        grid.base_points,
        grid.max_points,
        &batch,
        &|l| vec![one_loop(*l, 0), one_loop(*l, 1)],
    )?;
    let mut channels = Vec::with_capacity(2);
    for i in 0..2 {
        let li: Vec<Complex64> = samples.iter().map(|&l| one_loop(l, i)).collect();
        channels.push(siso_margins(&freqs_hz, &li, &|f| Ok(one_loop(eval(f)?, i)))?);
    }
    let half: Vec<f64> = samples.iter().map(|&l| input_sensitivity_half(l)).collect();
    if half.iter().any(|v| !v.is_finite()) {
        return Err(Error::numerical(
            "loop margins",
            format!("I + L is singular on the frequency grid at {speed_hz} Hz (a closed-loop pole on the imaginary axis)"),
        ));
    }
    let peak = refined_max(&freqs_hz, &half, &|f| Ok(input_sensitivity_half(eval(f)?)))?;
    let ev_cl = super::response::balanced_eigenvalues(&closed_loop_parts(&cs, Some(frozen))?.0)?;
    let max_re = ev_cl.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let [x, y]: [SisoMargins; 2] = channels
        .try_into()
        .map_err(|_| Error::numerical("loop margins", "two channels expected"))?;
    Ok(LoopMargins {
        speed_hz,
        closed_loop_max_re_per_s: max_re,
        channels: [x, y],
        mimo_disk_margin: AtFrequency {
            value: 1.0 / peak.value,
            freq_hz: peak.freq_hz,
        },
        samples: freqs_hz.len(),
    })
}
