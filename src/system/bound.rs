//! A certified lower bound on the unbalance-peak reduction that ANY linear controller can reach
//! with the actuator (the "why" when a reduction target is missed).
//!
//! At a frozen speed Ω the steady unbalance response of any output is affine in the valve
//! voltages' complex amplitudes u ∈ ℂ²: `o(u) = w + G u`, w the open-loop response and G the
//! response to u (eq. 25–29 with the loop open), whatever controller — static, scheduled,
//! dynamic, even one designed anew for each speed — produced u. The whirl-orbit major semi-axis
//! of an output pair (x, y) is `(|X + iY| + |X − iY|)/2`, convex in u. So
//! ```text
//!   r*(Ω) = min_{|u_1|, |u_2| ≤ U_max}  max_o  major_o(Ω, u) / P_o
//! ```
//! (P_o the open-loop peak of pair o over the speeds) is a convex problem in four real
//! variables, and a controller whose closed-loop peak ratios are all ≤ r must have
//! r ≥ max_Ω r*(Ω). Solved by the central-cut ellipsoid method with exact subgradients; its
//! cuts give a certified lower bound `f(u_k) − √(g_kᵀ P_k g_k)` on r*(Ω) beside the best value
//! found, so the result is a bound, not an estimate. The bound ignores stability and margins:
//! when it is below a target, actuator authority does not explain a miss (the controller
//! structure or the margin floor does); when it is above, no controller within the voltage limit
//! reaches the target.

use super::coupled::{CoupledSystem, OutputRow};
use super::response::{balanced_response, ellipse_major};
use crate::actuator::ActuatorParams;
use crate::error::{require_positive, Error, Result};
use crate::rotor::RotorModel;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;

const TAU: f64 = 2.0 * std::f64::consts::PI;
/// Ellipsoid iterations per speed (n = 4: the volume shrinks by ~e^{−1/8} per cut).
const ITERATIONS: usize = 600;

/// The bound at one speed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpeedBound {
    /// Rotor speed, Hz.
    pub speed_hz: f64,
    /// Certified lower bound on r*(Ω) (module docs).
    pub lower: f64,
    /// Best feasible value found (an upper bound on r*(Ω)).
    pub upper: f64,
    /// Largest |u_i| of the best point, V.
    pub voltage_v: f64,
}

/// The bound over speeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AuthorityBound {
    /// Names of the output pairs.
    pub pairs: Vec<String>,
    /// Open-loop peak of each pair over the speeds (orbit major semi-axis).
    pub open_peaks: Vec<f64>,
    /// Per speed.
    pub speeds: Vec<SpeedBound>,
    /// No controller within the voltage limit has all peak ratios below this (max over speeds
    /// of the certified lower bounds).
    pub ratio_lower_bound: f64,
    /// Speed where the bound is set, Hz.
    pub at_speed_hz: f64,
}

/// Per-speed data: w (open-loop) and G (response to u) of each pair's x and y.
struct PairData {
    w: Vec<[Complex64; 2]>,
    g: Vec<[[Complex64; 2]; 2]>,
}

fn pair_data(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pairs: &[OutputRow],
    speed_hz: f64,
) -> Result<PairData> {
    let omega = TAU * speed_hz;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(omega), pairs)?;
    let (n, f) = (cs.layout.n(), cs.layout.f);
    let u = rotor.unbalance();
    let b = Mat::from_fn(n, 4, |i, j| match j {
        0 | 1 => cs.plant.b[(i, j)],
        _ => {
            (0..f)
                .map(|c| cs.b_force[(i, c)] * if j == 2 { u[c].re } else { u[c].im })
                .sum::<f64>()
                * omega
                * omega
        }
    });
    let p0 = super::coupled::Measured::COUNT;
    let c = Mat::from_fn(pairs.len(), n, |i, j| cs.plant.c[(p0 + i, j)]);
    let h = balanced_response(&cs.plant.a, &b, &c, omega)?;
    let i = Complex64::new(0.0, 1.0);
    let mut d = PairData {
        w: Vec::new(),
        g: Vec::new(),
    };
    for k in 0..pairs.len() / 2 {
        let (rx, ry) = (2 * k, 2 * k + 1);
        d.w.push([h[(rx, 2)] + i * h[(rx, 3)], h[(ry, 2)] + i * h[(ry, 3)]]);
        d.g.push([[h[(rx, 0)], h[(rx, 1)]], [h[(ry, 0)], h[(ry, 1)]]]);
    }
    Ok(d)
}

/// `max_o major_o(u)/P_o` and a subgradient in (Re u₁, Im u₁, Re u₂, Im u₂).
fn objective(d: &PairData, peaks: &[f64], x: &[f64; 4]) -> (f64, [f64; 4]) {
    let u = [Complex64::new(x[0], x[1]), Complex64::new(x[2], x[3])];
    let i = Complex64::new(0.0, 1.0);
    let mut best = (f64::NEG_INFINITY, [0.0; 4]);
    for (o, (w, g)) in d.w.iter().zip(&d.g).enumerate() {
        let xo = w[0] + g[0][0] * u[0] + g[0][1] * u[1];
        let yo = w[1] + g[1][0] * u[0] + g[1][1] * u[1];
        let val = ellipse_major(xo, yo) / peaks[o];
        if val > best.0 {
            // major = (|a| + |b|)/2, a = X + iY, b = X − iY; ∂|a|/∂Re u_k = Re(ā A_k)/|a|,
            // ∂|a|/∂Im u_k = Re(ā i A_k)/|a| (zero where a = 0: a valid subgradient).
            let (a, b) = (xo + i * yo, xo - i * yo);
            let mut sg = [0.0; 4];
            for k in 0..2 {
                let (ak, bk) = (g[0][k] + i * g[1][k], g[0][k] - i * g[1][k]);
                for (z, zk) in [(a, ak), (b, bk)] {
                    if z.norm() > 0.0 {
                        sg[2 * k] += (z.conj() * zk).re / z.norm();
                        sg[2 * k + 1] += (z.conj() * i * zk).re / z.norm();
                    }
                }
            }
            best = (val, sg.map(|v| 0.5 * v / peaks[o]));
        }
    }
    best
}

/// Central-cut ellipsoid method for `min f` over `|u_1|, |u_2| ≤ u_max`.
fn solve(d: &PairData, peaks: &[f64], u_max: f64) -> (f64, f64, f64) {
    const N: f64 = 4.0;
    let mut x = [0.0f64; 4];
    // The ball of radius √2 U_max holds the feasible set.
    let r2 = 2.0 * u_max * u_max;
    let mut p = [[0.0f64; 4]; 4];
    for (k, row) in p.iter_mut().enumerate() {
        row[k] = r2;
    }
    let (mut lower, mut upper, mut volt) = (0.0f64, f64::INFINITY, 0.0);
    for _ in 0..ITERATIONS {
        // Feasibility cut on the most violated |u_k| ≤ U_max, else an objective cut.
        let m = [x[0].hypot(x[1]), x[2].hypot(x[3])];
        let k = if m[0] >= m[1] { 0 } else { 1 };
        let g = if m[k] > u_max {
            let mut g = [0.0; 4];
            g[2 * k] = x[2 * k] / m[k];
            g[2 * k + 1] = x[2 * k + 1] / m[k];
            g
        } else {
            let (f, g) = objective(d, peaks, &x);
            let pg = matvec(&p, &g);
            let gpg: f64 = g.iter().zip(&pg).map(|(a, b)| a * b).sum();
            // The optimum lies in the ellipsoid: f* ≥ f(x) + gᵀ(x* − x) ≥ f(x) − √(gᵀPg).
            lower = lower.max(f - gpg.max(0.0).sqrt());
            if f < upper {
                upper = f;
                volt = m[0].max(m[1]);
            }
            g
        };
        let pg = matvec(&p, &g);
        let gpg: f64 = g.iter().zip(&pg).map(|(a, b)| a * b).sum();
        if gpg <= 0.0 || !gpg.is_finite() {
            break;
        }
        let s = gpg.sqrt();
        for (xi, pgi) in x.iter_mut().zip(&pg) {
            *xi -= pgi / (s * (N + 1.0));
        }
        let c = N * N / (N * N - 1.0);
        for a in 0..4 {
            for b in 0..4 {
                p[a][b] = c * (p[a][b] - 2.0 / (N + 1.0) * pg[a] * pg[b] / gpg);
            }
        }
        if upper - lower <= 1e-9 * upper.max(1e-300) {
            break;
        }
    }
    (lower.min(upper), upper, volt)
}

fn matvec(p: &[[f64; 4]; 4], g: &[f64; 4]) -> [f64; 4] {
    let mut o = [0.0; 4];
    for (a, oa) in o.iter_mut().enumerate() {
        *oa = (0..4).map(|b| p[a][b] * g[b]).sum();
    }
    o
}

/// The bound (module docs) for the output pairs `pairs` (consecutive (x, y) rows, e.g. a node's
/// x, y, α, β) over `speeds_hz` with the voltage limit `voltage_limit_v` on each |u_i|.
pub fn authority_bound(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pairs: &[OutputRow],
    speeds_hz: &[f64],
    voltage_limit_v: f64,
) -> Result<AuthorityBound> {
    require_positive("voltage limit (V)", voltage_limit_v)?;
    if pairs.is_empty() || pairs.len() % 2 != 0 {
        return Err(Error::invalid(
            "authority bound",
            format!("needs output rows in (x, y) pairs, got {}", pairs.len()),
        ));
    }
    if speeds_hz.is_empty() {
        return Err(Error::invalid("authority bound", "no speeds given"));
    }
    if let Some(s) = speeds_hz.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(Error::out_of_range("speed (Hz)", *s, "> 0 and finite"));
    }
    super::coupled::check_compatible(rotor, actuator, pairs)?;
    let data: Vec<PairData> = speeds_hz
        .par_iter()
        .map(|&s| pair_data(rotor, actuator, pairs, s))
        .collect::<Result<_>>()?;
    let n_pairs = pairs.len() / 2;
    let open_peaks: Vec<f64> = (0..n_pairs)
        .map(|o| {
            data.iter()
                .map(|d| ellipse_major(d.w[o][0], d.w[o][1]))
                .fold(0.0, f64::max)
        })
        .collect();
    if open_peaks.iter().any(|p| !(p.is_finite() && *p > 0.0)) {
        return Err(Error::numerical(
            "authority bound",
            "an output pair has no open-loop unbalance response over the speeds",
        ));
    }
    let speeds: Vec<SpeedBound> = data
        .par_iter()
        .zip(speeds_hz.par_iter())
        .map(|(d, &s)| {
            let (lower, upper, voltage_v) = solve(d, &open_peaks, voltage_limit_v);
            SpeedBound {
                speed_hz: s,
                lower,
                upper,
                voltage_v,
            }
        })
        .collect();
    let worst = speeds
        .iter()
        .copied()
        .fold(None::<SpeedBound>, |b, s| match b {
            Some(b) if b.lower >= s.lower => Some(b),
            _ => Some(s),
        })
        .ok_or_else(|| Error::invalid("authority bound", "no speeds"))?;
    Ok(AuthorityBound {
        pairs: (0..n_pairs)
            .map(|o| format!("{}/{}", pairs[2 * o].name, pairs[2 * o + 1].name))
            .collect(),
        open_peaks,
        speeds,
        ratio_lower_bound: worst.lower,
        at_speed_hz: worst.speed_hz,
    })
}
