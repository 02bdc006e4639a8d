//! Steady unbalance response of the coupled system vs rotor speed, open or closed loop, and the
//! closed-loop eigenvalues over the speed range.
//!
//! At every speed Ω the system matrix A(Ω) (eq. 28, P = D + ΩG) is its own: the response to the
//! unbalance forcing `h = Ω² Re(u e^{iΩt})` is the complex amplitude
//! `z = (iΩ E − A_cl(Ω))⁻¹ B_f u Ω²`, `A_cl = A − B K C_y` for the static output feedback
//! `u_V = −K y` (or A with the loop open), by one dense complex LU per speed, in parallel over
//! speeds. Outputs are 0-peak complex amplitudes: `y(t) = Re(Y e^{iΩt})`.
//!
//! For a node with displacement amplitudes (X, Y) the whirl orbit is an ellipse with major
//! semi-axis `|X + iY|/2 + |X − iY|/2` ([`ellipse_major`]); the same for the tilt (α, β) gives the
//! nutation angle.

use super::controller::{closed_loop_parts, Controller};
use super::coupled::{CoupledSystem, Measured, OutputRow};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::progress::Progress;
use crate::rotor::RotorModel;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;

/// 2π.
const TAU: f64 = 2.0 * std::f64::consts::PI;

/// Unbalance response at a list of speeds.
#[derive(Debug, Clone)]
pub struct UnbalanceResponse {
    /// Rotor speeds, Hz.
    pub speeds_hz: Vec<f64>,
    /// Output names: the six measured outputs, then the extra outputs.
    pub output_names: Vec<String>,
    /// `outputs[k][i]`: complex 0-peak amplitude of output i at speed k.
    pub outputs: Vec<Vec<Complex64>>,
    /// `coords[k][j]`: complex amplitude of generalised coordinate j at speed k.
    pub coords: Vec<Vec<Complex64>>,
    /// `voltage[k]`: valve voltages [U_Vx, U_Vy] (zero in open loop).
    pub voltage: Vec<[Complex64; 2]>,
}

/// One speed's (outputs, coordinates, valve voltages).
pub(crate) type SpeedAmplitudes = (Vec<Complex64>, Vec<Complex64>, [Complex64; 2]);

impl UnbalanceResponse {
    /// The response from each speed's amplitudes (the first error stops it), with the six
    /// measured outputs and then `extra` named.
    pub(crate) fn from_speeds(
        speeds_hz: &[f64],
        per_speed: Vec<Result<SpeedAmplitudes>>,
        extra: &[OutputRow],
    ) -> Result<Self> {
        let mut outputs = Vec::with_capacity(speeds_hz.len());
        let mut coords = Vec::with_capacity(speeds_hz.len());
        let mut voltage = Vec::with_capacity(speeds_hz.len());
        for r in per_speed {
            let (o, q, v) = r?;
            outputs.push(o);
            coords.push(q);
            voltage.push(v);
        }
        let mut output_names: Vec<String> = Measured::NAMES.iter().map(|s| s.to_string()).collect();
        output_names.extend(extra.iter().map(|o| o.name.clone()));
        Ok(UnbalanceResponse {
            speeds_hz: speeds_hz.to_vec(),
            output_names,
            outputs,
            coords,
            voltage,
        })
    }

    /// The amplitudes of output `i` at every speed.
    pub fn output(&self, i: usize) -> Vec<Complex64> {
        self.outputs.iter().map(|o| o[i]).collect()
    }

    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.output_names.iter().position(|n| n == name)
    }

    /// The orbit of a node as a table with [`NODE_COLUMNS`], from the four extra outputs
    /// `x, y, α, β` that [`super::coupled::node_outputs`] appends after the six measured ones:
    /// amplitudes and phases of x and y, the major semi-axis of the (x, y) orbit and the nutation
    /// angle (major semi-axis of the (α, β) orbit). `None` when those outputs are absent.
    pub fn node_table(&self) -> Option<crate::io::CsvTable> {
        if self.output_names.len() < 10 {
            return None;
        }
        let mut t = crate::io::CsvTable::new(&NODE_COLUMNS);
        for (k, o) in self.outputs.iter().enumerate() {
            let (x, y, al, be) = (o[6], o[7], o[8], o[9]);
            t.push(vec![
                self.speeds_hz[k],
                x.norm(),
                x.arg().to_degrees(),
                y.norm(),
                y.arg().to_degrees(),
                ellipse_major(x, y),
                ellipse_major(al, be),
            ]);
        }
        Some(t)
    }

    /// Generalised coordinate `i` as a table `speed_hz, amp, phase_deg`; `None` when `i` is out
    /// of range.
    pub fn coordinate_table(&self, i: usize) -> Option<crate::io::CsvTable> {
        if self.coords.first().is_some_and(|q| i >= q.len()) {
            return None;
        }
        let mut t = crate::io::CsvTable::new(&["speed_hz", "amp", "phase_deg"]);
        for (k, q) in self.coords.iter().enumerate() {
            t.push(vec![self.speeds_hz[k], q[i].norm(), q[i].arg().to_degrees()]);
        }
        Some(t)
    }
}

/// Columns of [`UnbalanceResponse::node_table`] (`system unbalance --node`): as `rotor
/// unbalance --node`, but the last column is the nutation angle, the major semi-axis of the
/// (α, β) orbit (`rotor unbalance` gives the orbit's axis angle there).
pub const NODE_COLUMNS: [&str; 7] = [
    "speed_hz",
    "x_amp_m",
    "x_phase_deg",
    "y_amp_m",
    "y_phase_deg",
    "major_m",
    "nutation_rad",
];

/// Major semi-axis of the ellipse `(Re(X e^{iωt}), Re(Y e^{iωt}))`: the largest radius of the
/// orbit, `|X + iY|/2 + |X − iY|/2` (sum of the forward and backward circular components).
pub fn ellipse_major(x: Complex64, y: Complex64) -> f64 {
    let i = Complex64::new(0.0, 1.0);
    0.5 * ((x + i * y).norm() + (x - i * y).norm())
}

/// Steady unbalance response of the coupled system at `speeds_hz` with the loop closed by
/// `gain` (2×6, `u_V = −K y`) or open (`None`). `extra` outputs are appended to the six measured
/// ones. Fails at a speed where iΩ is an eigenvalue of the system (undamped resonance).
///
/// ```
/// use hydrorotor::actuator::ActuatorParams;
/// use hydrorotor::progress::NoProgress;
/// use hydrorotor::system::example::default_rotor_two_mode;
/// use hydrorotor::system::response::{ellipse_major, unbalance_response};
/// let ex = default_rotor_two_mode().unwrap();
/// let speeds_hz = [20.0, 50.0, 100.0];
/// let r = unbalance_response(&ex.rotor, &ActuatorParams::paper_fig6(), None, &ex.runner, &speeds_hz, &NoProgress)
///     .unwrap();
/// // Outputs: six measured (x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy), then the runner's x2, y2, α2, β2.
/// let a: Vec<f64> = r.outputs.iter().map(|o| ellipse_major(o[6], o[7])).collect();
/// assert!(a.iter().all(|v| v.is_finite() && *v > 0.0));
/// ```
pub fn unbalance_response(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    extra: &[OutputRow],
    speeds_hz: &[f64],
    progress: &dyn Progress,
) -> Result<UnbalanceResponse> {
    let c = gain.map(|k| Controller::gain(k.clone())).transpose()?;
    unbalance_response_with(rotor, actuator, c.as_ref(), extra, speeds_hz, progress)
}

/// [`unbalance_response`] with any controller ([`super::controller`]): at each speed the loop is
/// closed by the controller frozen at that speed (a schedule's interpolated gain, a dynamic
/// controller's state joining the system's); `None` is the open loop.
pub fn unbalance_response_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    extra: &[OutputRow],
    speeds_hz: &[f64],
    progress: &dyn Progress,
) -> Result<UnbalanceResponse> {
    super::coupled::check_compatible(rotor, actuator, extra)?;
    if let Some(s) = speeds_hz.iter().find(|s| !s.is_finite() || **s < 0.0) {
        return Err(Error::invalid(
            "rotor speed",
            format!("{s} Hz must be finite and >= 0"),
        ));
    }
    let f = rotor.n_dof();
    let u = rotor.unbalance();
    // Speeds in parallel; each speed's solve sequential (no nested parallelism).
    type PerSpeed = (Vec<Complex64>, Vec<Complex64>, [Complex64; 2]);
    let per_speed: Vec<Result<PerSpeed>> = speeds_hz
        .par_iter()
        .map(|&s_hz| {
            let omega = TAU * s_hz;
            let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(omega), extra)?;
            let frozen = controller.map(|c| c.frozen_at(s_hz));
            let (a, u_rows) = closed_loop_parts(&cs, frozen.as_ref())?;
            // Input columns: B_f Re(u) Ω², B_f Im(u) Ω² (zero on a controller's state);
            // outputs: all outputs, then q, then the valve voltages.
            let (n, nt) = (cs.layout.n(), a.nrows());
            let b = Mat::from_fn(nt, 2, |i, j| {
                if i >= n {
                    return 0.0;
                }
                let mut acc = 0.0;
                for c in 0..f {
                    let uc = if j == 0 { u[c].re } else { u[c].im };
                    acc += cs.b_force[(i, c)] * uc;
                }
                acc * omega * omega
            });
            let p = cs.plant.n_outputs();
            let c = Mat::from_fn(p + f + 2, nt, |i, j| {
                if i < p {
                    if j < n {
                        cs.plant.c[(i, j)]
                    } else {
                        0.0
                    }
                } else if i < p + f {
                    if j == i - p {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    u_rows[(i - p - f, j)]
                }
            });
            let g = balanced_response_par(&a, &b, &c, omega, faer::Par::Seq).map_err(|_| {
                Error::numerical(
                    "unbalance response",
                    format!("the system has an undamped eigenvalue at the rotor speed {s_hz} Hz"),
                )
            })?;
            let i = Complex64::new(0.0, 1.0);
            let amp: Vec<Complex64> = (0..p + f + 2).map(|r| g[(r, 0)] + i * g[(r, 1)]).collect();
            let volt = [amp[p + f], amp[p + f + 1]];
            progress.inc(1);
            Ok((amp[..p].to_vec(), amp[p..p + f].to_vec(), volt))
        })
        .collect();
    UnbalanceResponse::from_speeds(speeds_hz, per_speed, extra)
}

/// `C (iω E − A)⁻¹ B` by a dense complex LU after exact power-of-two balancing of A
/// (`Ã = T⁻¹ A T`, so `(iω − A)⁻¹ = T (iω − Ã)⁻¹ T⁻¹`): the coupled state mixes metres, m³/s and
/// pascals, and unbalanced the LU's condition bound is meaningless.
pub fn balanced_response(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, omega: f64) -> Result<Mat<Complex64>> {
    balanced_response_par(a, b, c, omega, faer::get_global_parallelism())
}

fn balanced_response_par(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    omega: f64,
    par: faer::Par,
) -> Result<Mat<Complex64>> {
    let mut ab = a.clone();
    let t = crate::lti::balance::balance_in_place(&mut ab);
    let n = a.nrows();
    let bb = Mat::from_fn(n, b.ncols(), |i, j| b[(i, j)] / t[i]);
    let cb = Mat::from_fn(c.nrows(), n, |i, j| c[(i, j)] * t[j]);
    let sys = StateSpace::new(ab, bb, cb, Mat::zeros(c.nrows(), b.ncols()))?;
    crate::lti::freq_response::eval_dense_par(&sys, Complex64::new(0.0, omega), par)
}

/// Eigenvalue summary of the coupled system at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityPoint {
    /// Rotor speed, Hz.
    pub speed_hz: f64,
    /// Largest real part of the eigenvalues, 1/s (stability margin: < 0 is stable).
    pub max_re_per_s: f64,
    /// Smallest damping ratio −Re λ/|λ| among the eigenvalues.
    pub min_damping_ratio: f64,
}

/// Closed-loop (or open-loop, `gain = None`) eigenvalues of the coupled system at `speed_hz`,
/// sorted by modulus (both members of each conjugate pair).
pub fn eigenvalues(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    speed_hz: f64,
) -> Result<Vec<Complex64>> {
    let c = gain.map(|k| Controller::gain(k.clone())).transpose()?;
    eigenvalues_par(
        rotor,
        actuator,
        c.as_ref(),
        speed_hz,
        faer::get_global_parallelism(),
    )
}

/// [`eigenvalues`] with any controller frozen at `speed_hz` ([`super::controller`]); a dynamic
/// controller's states add their eigenvalues.
pub fn eigenvalues_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    speed_hz: f64,
) -> Result<Vec<Complex64>> {
    eigenvalues_par(
        rotor,
        actuator,
        controller,
        speed_hz,
        faer::get_global_parallelism(),
    )
}

fn eigenvalues_par(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    speed_hz: f64,
    par: faer::Par,
) -> Result<Vec<Complex64>> {
    let cs = CoupledSystem::new(rotor, actuator, crate::units::Hz(speed_hz), &[])?;
    let frozen = controller.map(|c| c.frozen_at(speed_hz));
    let (a, _) = closed_loop_parts(&cs, frozen.as_ref())?;
    let n = a.nrows();
    StateSpace::new(a, Mat::zeros(n, 0), Mat::zeros(0, n), Mat::zeros(0, 0))?.poles_par(par)
}

/// Eigenvalues of `a` by [`StateSpace::poles`] (which balances first: the coupled state mixes
/// metres, m³/s and pascals), sorted by modulus, then imaginary part.
pub fn balanced_eigenvalues(a: &Mat<f64>) -> Result<Vec<Complex64>> {
    let n = a.nrows();
    StateSpace::new(a.clone(), Mat::zeros(n, 0), Mat::zeros(0, n), Mat::zeros(0, 0))?.poles()
}

/// All eigenvalues of the coupled system at each of `speeds_hz` (as [`eigenvalues`]), in
/// parallel over speeds.
pub fn eigenvalue_sweep(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    speeds_hz: &[f64],
) -> Result<Vec<Vec<Complex64>>> {
    let c = gain.map(|k| Controller::gain(k.clone())).transpose()?;
    eigenvalue_sweep_with(rotor, actuator, c.as_ref(), speeds_hz)
}

/// [`eigenvalue_sweep`] with any controller, frozen at each speed ([`super::controller`]).
pub fn eigenvalue_sweep_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    speeds_hz: &[f64],
) -> Result<Vec<Vec<Complex64>>> {
    // Speeds in parallel; each speed's eigenvalues sequential (no nested parallelism).
    speeds_hz
        .par_iter()
        .map(|&s| eigenvalues_par(rotor, actuator, controller, s, faer::Par::Seq))
        .collect()
}

/// Damping ratio ζ = −Re λ/|λ| (1 for λ = 0).
pub fn damping_ratio(l: Complex64) -> f64 {
    if l.norm() > 0.0 {
        -l.re / l.norm()
    } else {
        1.0
    }
}

/// Stability margin and minimum damping over `speeds_hz`, in parallel over speeds.
pub fn stability_sweep(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    speeds_hz: &[f64],
) -> Result<Vec<StabilityPoint>> {
    let sweep = eigenvalue_sweep(rotor, actuator, gain, speeds_hz)?;
    Ok(stability_points(speeds_hz, &sweep))
}

/// Stability margin and minimum damping of an [`eigenvalue_sweep`] over `speeds_hz`.
pub fn stability_points(speeds_hz: &[f64], sweep: &[Vec<Complex64>]) -> Vec<StabilityPoint> {
    speeds_hz
        .iter()
        .zip(sweep)
        .map(|(&s, ev)| StabilityPoint {
            speed_hz: s,
            max_re_per_s: ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max),
            min_damping_ratio: ev.iter().map(|&l| damping_ratio(l)).fold(f64::INFINITY, f64::min),
        })
        .collect()
}

/// The least damped mode of an eigenvalue sweep within a frequency band.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LeastDamped {
    /// Rotor speed, Hz.
    pub speed_hz: f64,
    /// Damped frequency |Im λ|/2π of the mode, Hz.
    pub freq_hz: f64,
    /// Its damping ratio −Re λ/|λ|.
    pub damping_ratio: f64,
}

/// The smallest damping ratio among the eigenvalues of `sweep` (one list per speed of
/// `speeds_hz`) whose damped frequency is at most `fmax_hz`: the modes a run through those
/// speeds can excite. `None` when no eigenvalue lies in the band.
pub fn least_damped_below(speeds_hz: &[f64], sweep: &[Vec<Complex64>], fmax_hz: f64) -> Option<LeastDamped> {
    let mut best: Option<LeastDamped> = None;
    for (&s, ev) in speeds_hz.iter().zip(sweep) {
        for &l in ev {
            let f = l.im.abs() / TAU;
            if f > fmax_hz {
                continue;
            }
            let z = damping_ratio(l);
            if best.is_none_or(|b| z < b.damping_ratio) {
                best = Some(LeastDamped {
                    speed_hz: s,
                    freq_hz: f,
                    damping_ratio: z,
                });
            }
        }
    }
    best
}

/// The eigenvalue sweep as CSV rows `speed_hz, freq_hz, damping_ratio, re_per_s`, one row per
/// eigenvalue with Im λ ≥ 0 (one of each conjugate pair), by frequency at each speed.
pub fn eigenvalue_table(speeds_hz: &[f64], sweep: &[Vec<Complex64>]) -> crate::io::CsvTable {
    let mut t = crate::io::CsvTable::new(&["speed_hz", "freq_hz", "damping_ratio", "re_per_s"]);
    for (&s, ev) in speeds_hz.iter().zip(sweep) {
        let mut rows: Vec<[f64; 4]> = ev
            .iter()
            .filter(|l| l.im >= 0.0)
            .map(|&l| [s, l.im / TAU, damping_ratio(l), l.re])
            .collect();
        rows.sort_by(|a, b| a[1].total_cmp(&b[1]));
        for r in rows {
            t.push(r.to_vec());
        }
    }
    t
}

/// Peak of `values` over the sweep: (index, value). `None` for an empty slice.
pub fn peak(values: &[f64]) -> Option<(usize, f64)> {
    values
        .iter()
        .copied()
        .enumerate()
        .fold(None, |best, (i, v)| match best {
            Some((_, bv)) if bv >= v => best,
            _ => Some((i, v)),
        })
}

/// Membrane safety factor along an unbalance sweep (the membrane part of the actuator demand,
/// §3): for each speed and axis, the smallest min(σ_perm/σ, ε_perm/ε) of the membranes over
/// one revolution of x_L(θ) = Re(X e^{iθ}), ΔP_V(θ) = Re(P e^{iθ}), θ on `phases` equally
/// spaced points (the rest pressure of the design is included by the checker). Returns
/// `[x axis, y axis]` per speed.
pub fn membrane_safety_factors(
    r: &UnbalanceResponse,
    checker: &crate::actuator::membrane::check::StressChecker,
    phases: usize,
) -> Vec<[f64; 2]> {
    let phases = phases.max(4);
    // Speeds in parallel (rayon): each is independent and costs phases × 2 checker evaluations.
    r.outputs
        .par_iter()
        .map(|o| {
            let mut sf = [f64::INFINITY; 2];
            for (axis, s) in sf.iter_mut().enumerate() {
                // Measured outputs: [x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy].
                let (x, p) = (o[axis], o[4 + axis]);
                for k in 0..phases {
                    let e = Complex64::from_polar(1.0, TAU * k as f64 / phases as f64);
                    let (res, _) = checker.eval(0.0, (x * e).re, (p * e).re);
                    *s = s.min(res.safety_factor);
                }
            }
            sf
        })
        .collect()
}
