//! One static output-feedback gain for a whole speed range (the run-up), designed by a
//! gradient method with a disk-margin floor and a voltage limit at every speed.
//!
//! **Problem.** For the coupled system `ż = A(Ω) z + B u + B_f h` (eq. 26–30) and the static
//! feedback `u = −K y`, `y = C z` (the six measured signals, or the full state for the
//! reference bound), at the design speeds Ω_s:
//! ```text
//!   minimise   F(K) = (1/p) ln Σ_{s,o} r_{s,o}(K)^p          (a smooth maximum, p = 16)
//!   subject to A − B K C stable at every Ω_s,
//!              MIMO disk margin α_s(K) ≥ α_min at every margin speed,
//!              |U_V,i(Ω_s)| ≤ U_max                  (steady unbalance voltage, both valves)
//! ```
//! where `r_{s,o}` is the whirl-orbit major semi-axis of output pair o (runner displacement,
//! runner tilt, bearing x_L/y_L) in the closed loop at Ω_s, divided by its open-loop peak over the
//! speeds: F → ln max r, so the design lowers the worst peak of every output relative to the
//! open loop. The steady unbalance amplitude at speed Ω is `z = (iΩ − A + BKC)⁻¹ B_f u Ω²`; its
//! derivative is `∂z = −G⁻¹ B ∂K C z` (`G = iΩ − A_cl`), so every gradient below is exact
//! (one complex inverse per speed).
//!
//! **Disk margin.** `α = 1/max_ω σ̄(S − ½I)`, `S = (I + K H(iω))⁻¹`, `H = C (iω − A)⁻¹ B` the
//! open-loop plant, which does not depend on K and is tabulated once per margin speed on a log
//! grid (plus dense points around every open-loop mode); `∂σ̄ = −Re(uᴴ S ∂K H S v)` with u, v
//! the singular vectors. The constraints enter as log barriers on smooth maxima
//! (q-norms, q = 64) of `σ̄ α_min` and `|U|/U_max`; the barrier weight is lowered 10⁻¹ → 10⁻³.
//!
//! **Method.** BFGS with a backtracking (Armijo) line search that rejects every trial point
//! that is unstable at a design speed or violates a constraint, from K = 0 (the passive
//! actuator, stable when the open loop is) or a given stabilising start. Variables are scaled
//! `K_ij = x_ij U_max / ŷ_j`, ŷ_j the open-loop peak of y_j, so x = 1 is a full-limit voltage.
//! The result is a local optimum; [`RangeDesign`] reports what it achieved, and the caller
//! verifies the margins with the adaptive [`super::margins::loop_margins`].

use super::control::GainStructure;
use super::coupled::{CoupledSystem, Measured, OutputRow};
use super::response::ellipse_major;
use crate::actuator::ActuatorParams;
use crate::error::{require_positive, Error, Result};
use crate::lti::StateSpace;
use crate::progress::Progress;
use crate::rotor::RotorModel;
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;

const TAU: f64 = 2.0 * std::f64::consts::PI;
/// Exponent of the smooth maximum of the response ratios.
const P_RATIO: f64 = 16.0;
/// Exponent of the smooth maxima of the constraints.
const Q_CON: f64 = 64.0;

/// What the controller measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// The six signals at the actuator ([`Measured`]), with this structure.
    Output(GainStructure),
    /// Every state of z (eq. 25): the full-state reference bound.
    FullState,
}

/// Settings of a range design.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeOptions {
    /// Speeds the response is evaluated at, Hz (the design grid).
    pub speeds_hz: Vec<f64>,
    /// Number of those speeds (spread evenly, ends included) at which the disk margin is
    /// constrained.
    pub margin_speeds: usize,
    /// Disk-margin floor α_min at every margin speed.
    pub disk_margin_floor: f64,
    /// Valve voltage limit U_max on the steady unbalance response, V.
    pub voltage_limit_v: f64,
    /// What is fed back.
    pub feedback: Feedback,
    /// BFGS iterations per barrier weight.
    pub max_iterations: usize,
    /// Frequencies of the disk-margin grid, log-spaced on [0.1 Hz, 10 kHz].
    pub margin_grid_points: usize,
}

impl Default for RangeOptions {
    /// 0.5–250 Hz in 0.5 Hz steps, 12 margin speeds, floor 0.5, 1 V, decentralised, 150
    /// iterations per stage, 600 margin frequencies.
    fn default() -> Self {
        RangeOptions {
            speeds_hz: (1..=500).map(|i| 0.5 * i as f64).collect(),
            margin_speeds: 12,
            disk_margin_floor: 0.5,
            voltage_limit_v: 1.0,
            feedback: Feedback::Output(GainStructure::Decentralised),
            max_iterations: 150,
            margin_grid_points: 600,
        }
    }
}

impl RangeOptions {
    /// Check ranges (errors name the field).
    pub fn validate(&self) -> Result<()> {
        if self.speeds_hz.is_empty() {
            return Err(Error::invalid("design speeds", "no speeds given"));
        }
        if let Some(s) = self.speeds_hz.iter().find(|s| !s.is_finite() || **s < 0.0) {
            return Err(Error::out_of_range("design speed (Hz)", *s, ">= 0 and finite"));
        }
        crate::error::require_in_range("disk margin floor", self.disk_margin_floor, 1e-3, 1.99)?;
        require_positive("voltage limit (V)", self.voltage_limit_v)?;
        if self.margin_speeds == 0 || self.max_iterations == 0 || self.margin_grid_points < 10 {
            return Err(Error::invalid(
                "range design",
                "margin speeds and iterations must be >= 1 and the margin grid >= 10 points",
            ));
        }
        Ok(())
    }
}

/// Result of a range design.
#[derive(Debug, Clone)]
pub struct RangeDesign {
    /// K (2×6 for output feedback, 2×(2f+6) for full state), physical units.
    pub gain: Mat<f64>,
    /// Names of the outputs o of the ratios.
    pub output_names: Vec<String>,
    /// Closed-loop peak / open-loop peak of each output pair over the design speeds.
    pub peak_ratio: Vec<f64>,
    /// Speed of each closed-loop peak, Hz.
    pub peak_speed_hz: Vec<f64>,
    /// Smallest disk margin on the design grid over the margin speeds (the verification with
    /// the adaptive grid is the caller's).
    pub grid_disk_margin: f64,
    /// Largest |U_V| of the steady unbalance response over the design speeds, V.
    pub max_voltage_v: f64,
    /// Largest Re λ of the closed loop over the design speeds, 1/s.
    pub max_re_per_s: f64,
    /// BFGS iterations used in all.
    pub iterations: usize,
    /// Objective F at the start and at the end.
    pub objective: (f64, f64),
}

/// One design speed, in balanced coordinates.
struct SpeedData {
    omega: f64,
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    /// B_f u Ω², complex.
    f: Vec<Complex64>,
    /// Rows (x, y) per output pair, over the balanced state.
    pairs: Vec<[Vec<f64>; 2]>,
}

/// One margin speed: H(iω) = C (iω − A)⁻¹ B (p×2) on the grid.
struct MarginData {
    h: Vec<Mat<Complex64>>,
}

/// The problem, prebuilt.
struct Problem {
    speeds: Vec<SpeedData>,
    margins: Vec<MarginData>,
    /// Open-loop peak of each pair.
    peak0: Vec<f64>,
    free: Vec<(usize, usize)>,
    /// K_ij = x U_max / yscale_j.
    yscale: Vec<f64>,
    p_out: usize,
    floor: f64,
    umax: f64,
}

/// Value, gradient (over the free entries of K) of the three aggregates.
struct Eval {
    /// ln of the p-norm of the ratios.
    f: f64,
    gf: Vec<f64>,
    /// q-norm of σ̄ α_min (must stay < 1).
    sm: f64,
    gsm: Vec<f64>,
    /// q-norm of |U|/U_max (must stay < 1).
    sv: f64,
    gsv: Vec<f64>,
}

fn cmat(m: &Mat<f64>) -> Mat<Complex64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| Complex64::new(m[(i, j)], 0.0))
}

/// Largest singular value of a 2×2 complex matrix with its singular vectors (u, v): M v = σ u.
fn svd_max_2x2(m: [[Complex64; 2]; 2]) -> (f64, [Complex64; 2], [Complex64; 2]) {
    // MᴴM = [[p, q], [q̄, r]].
    let p = m[0][0].norm_sqr() + m[1][0].norm_sqr();
    let r = m[0][1].norm_sqr() + m[1][1].norm_sqr();
    let q = m[0][0].conj() * m[0][1] + m[1][0].conj() * m[1][1];
    let half = 0.5 * (p + r);
    let disc = (0.25 * (p - r) * (p - r) + q.norm_sqr()).sqrt();
    let lam = half + disc;
    // Eigenvector of [[p, q], [q̄, r]] for λ: (q, λ − p) or (λ − r, q̄).
    let (v0, v1) =
        if (lam - p).abs() + q.norm() >= (lam - r).abs() + q.norm() && (q.norm() > 0.0 || lam - p != 0.0) {
            (q, Complex64::new(lam - p, 0.0))
        } else {
            (Complex64::new(lam - r, 0.0), q.conj())
        };
    let nv = (v0.norm_sqr() + v1.norm_sqr()).sqrt();
    let v = if nv > 0.0 {
        [v0 / nv, v1 / nv]
    } else {
        [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)]
    };
    let s = lam.max(0.0).sqrt();
    let mv = [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]];
    let u = if s > 0.0 {
        [mv[0] / s, mv[1] / s]
    } else {
        [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)]
    };
    (s, u, v)
}

/// Output pairs of the objective: every (x, y) pair of `pair_outputs` (consecutive rows over
/// q) and the bearing (x_L, y_L).
fn output_pairs(rotor: &RotorModel, pair_outputs: &[OutputRow]) -> (Vec<[Vec<f64>; 2]>, Vec<String>) {
    let f = rotor.n_dof();
    let jl = rotor.bearing_jacobian();
    let mut pairs = Vec::new();
    let mut names = Vec::new();
    for w in pair_outputs.chunks(2) {
        if let [x, y] = w {
            pairs.push([x.row.clone(), y.row.clone()]);
            names.push(format!("{}/{}", x.name, y.name));
        }
    }
    pairs.push([
        (0..f).map(|j| jl[(0, j)]).collect(),
        (0..f).map(|j| jl[(1, j)]).collect(),
    ]);
    names.push("x_L/y_L".into());
    (pairs, names)
}

fn build(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    opts: &RangeOptions,
) -> Result<(Problem, Vec<String>)> {
    let (pairs_q, names) = output_pairs(rotor, pair_outputs);
    let u = rotor.unbalance();
    let fdof = rotor.n_dof();
    let speeds: Vec<SpeedData> = opts
        .speeds_hz
        .par_iter()
        .map(|&s_hz| -> Result<SpeedData> {
            let omega = TAU * s_hz;
            let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(omega), &[])?;
            let n = cs.layout.n();
            let c_phys = match opts.feedback {
                Feedback::Output(_) => cs.plant.c.subrows(0, Measured::COUNT).to_owned(),
                Feedback::FullState => Mat::<f64>::identity(n, n),
            };
            let mut a = cs.plant.a.clone();
            let t = crate::lti::balance::balance_in_place(&mut a);
            let b = Mat::from_fn(n, 2, |i, j| cs.plant.b[(i, j)] / t[i]);
            let c = Mat::from_fn(c_phys.nrows(), n, |i, j| c_phys[(i, j)] * t[j]);
            let f = (0..n)
                .map(|i| {
                    let mut acc = Complex64::new(0.0, 0.0);
                    for k in 0..fdof {
                        acc += u[k] * cs.b_force[(i, k)];
                    }
                    acc * omega * omega / t[i]
                })
                .collect();
            let pairs = pairs_q
                .iter()
                .map(|[x, y]| {
                    let row = |r: &Vec<f64>| -> Vec<f64> {
                        (0..n).map(|j| if j < fdof { r[j] * t[j] } else { 0.0 }).collect()
                    };
                    [row(x), row(y)]
                })
                .collect();
            Ok(SpeedData {
                omega,
                a,
                b,
                c,
                f,
                pairs,
            })
        })
        .collect::<Result<_>>()?;
    let p_out = speeds[0].c.nrows();
    let free: Vec<(usize, usize)> = (0..2)
        .flat_map(|i| (0..p_out).map(move |j| (i, j)))
        .filter(|&(i, j)| match opts.feedback {
            Feedback::Output(s) => s.allowed(i, j),
            Feedback::FullState => true,
        })
        .collect();
    // Open-loop response: peaks and measured scales.
    let zero = Mat::<f64>::zeros(2, p_out);
    let mut peak0 = vec![0.0f64; pairs_q.len()];
    let mut yscale = vec![0.0f64; p_out];
    for sd in &speeds {
        let (z, _) = response(sd, &zero)?;
        for (o, [x, y]) in sd.pairs.iter().enumerate() {
            let (a, b) = pair_amplitudes(x, y, &z);
            peak0[o] = peak0[o].max(0.5 * (a.norm() + b.norm()));
        }
        for (j, ys) in yscale.iter_mut().enumerate() {
            let yj: Complex64 = (0..z.len()).map(|m| z[m] * sd.c[(j, m)]).sum();
            *ys = ys.max(yj.norm());
        }
    }
    if let Some(o) = peak0
        .iter()
        .position(|p| p.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
    {
        return Err(Error::invalid(
            "range design",
            format!(
                "output {} has no open-loop unbalance response (is the rotor unbalanced?)",
                names[o]
            ),
        ));
    }
    let ymax = yscale.iter().copied().fold(0.0, f64::max);
    for y in yscale.iter_mut() {
        // A state the unbalance does not reach gets the scale of the others.
        if (*y).partial_cmp(&(1e-12 * ymax)) != Some(std::cmp::Ordering::Greater) {
            *y = ymax.max(1.0);
        }
    }
    // Margin data at evenly chosen speeds.
    let ns = opts.speeds_hz.len();
    let m_idx: Vec<usize> = if opts.margin_speeds >= ns {
        (0..ns).collect()
    } else if opts.margin_speeds == 1 {
        vec![ns / 2]
    } else {
        let mut v: Vec<usize> = (0..opts.margin_speeds)
            .map(|k| ((k as f64) * (ns - 1) as f64 / (opts.margin_speeds - 1) as f64).round() as usize)
            .collect();
        v.dedup();
        v
    };
    let base = crate::lti::freq_response::log_space_hz(0.1, 1e4, opts.margin_grid_points)?;
    let margins: Vec<MarginData> = m_idx
        .par_iter()
        .map(|&k| -> Result<MarginData> {
            let sd = &speeds[k];
            let sys = StateSpace::new(sd.a.clone(), sd.b.clone(), sd.c.clone(), Mat::zeros(p_out, 2))?;
            let mut freqs = base.clone();
            for l in sys.poles()? {
                let fh = l.im / TAU;
                if fh > 0.1 && fh < 1e4 {
                    freqs.extend((-20..=20).map(|i| fh * (1.0 + 0.004 * i as f64)));
                }
            }
            freqs.sort_by(f64::total_cmp);
            let ev = crate::lti::freq_response::FreqResponseEvaluator::new(&sys);
            let fr = ev.eval_hz(&freqs)?;
            let h = (0..freqs.len())
                .map(|q| Mat::from_fn(p_out, 2, |i, j| fr.get(q, i, j)))
                .collect();
            Ok(MarginData { h })
        })
        .collect::<Result<_>>()?;
    Ok((
        Problem {
            speeds,
            margins,
            peak0,
            free,
            yscale,
            p_out,
            floor: opts.disk_margin_floor,
            umax: opts.voltage_limit_v,
        },
        names,
    ))
}

/// (x + iy, x − iy) amplitudes of a pair.
fn pair_amplitudes(x: &[f64], y: &[f64], z: &[Complex64]) -> (Complex64, Complex64) {
    let i = Complex64::new(0.0, 1.0);
    let (mut ax, mut ay) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    for m in 0..z.len() {
        ax += z[m] * x[m];
        ay += z[m] * y[m];
    }
    (ax + i * ay, ax - i * ay)
}

/// Steady response z and G⁻¹ at one speed for gain K (balanced coordinates; K physical).
fn response(sd: &SpeedData, k: &Mat<f64>) -> Result<(Vec<Complex64>, Mat<Complex64>)> {
    let n = sd.a.nrows();
    let kc = k * &sd.c;
    let bkc = &sd.b * &kc;
    let g = Mat::<Complex64>::from_fn(n, n, |i, j| {
        let v = Complex64::new(-sd.a[(i, j)] + bkc[(i, j)], 0.0);
        if i == j {
            v + Complex64::new(0.0, sd.omega)
        } else {
            v
        }
    });
    let ginv = g.partial_piv_lu().inverse();
    let z: Vec<Complex64> = (0..n)
        .map(|i| (0..n).map(|j| ginv[(i, j)] * sd.f[j]).sum())
        .collect();
    if z.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(Error::numerical(
            "range design",
            "iΩ is an eigenvalue of the closed loop",
        ));
    }
    Ok((z, ginv))
}

impl Problem {
    fn gain(&self, x: &[f64]) -> Mat<f64> {
        let mut k = Mat::<f64>::zeros(2, self.p_out);
        for (v, &(i, j)) in x.iter().zip(&self.free) {
            k[(i, j)] = v * self.umax / self.yscale[j];
        }
        k
    }

    /// dK_ij/dx for a free entry.
    fn dk(&self, j: usize) -> f64 {
        self.umax / self.yscale[j]
    }

    /// Largest Re λ of A − BKC over the design speeds.
    fn max_re(&self, k: &Mat<f64>) -> Result<f64> {
        let v: Vec<f64> = self
            .speeds
            .par_iter()
            .map(|sd| -> Result<f64> {
                let acl = &sd.a - &sd.b * (k * &sd.c);
                let ev = acl
                    .eigenvalues()
                    .map_err(|e| Error::numerical("closed-loop eigenvalues", format!("{e:?}")))?;
                Ok(ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
            })
            .collect::<Result<_>>()?;
        Ok(v.into_iter().fold(f64::NEG_INFINITY, f64::max))
    }

    fn eval(&self, x: &[f64]) -> Result<Eval> {
        let k = self.gain(x);
        let nf = self.free.len();
        let pmax = self.peak0.len();
        // Per speed: Σ r^p and its gradient, Σ (|u|/U)^q and its gradient, the ratios, max |u|.
        type Acc = (f64, Vec<f64>, f64, Vec<f64>);
        let per: Vec<Acc> = self
            .speeds
            .par_iter()
            .map(|sd| -> Result<Acc> {
                let n = sd.a.nrows();
                let (z, ginv) = response(sd, &k)?;
                let y: Vec<Complex64> = (0..self.p_out)
                    .map(|j| (0..n).map(|m| z[m] * sd.c[(j, m)]).sum())
                    .collect();
                // G⁻¹ B (n×2) and H = C G⁻¹ B.
                let gb = &ginv * cmat(&sd.b);
                let h = cmat(&sd.c) * &gb;
                let mut sr = 0.0;
                let mut gr = vec![0.0; nf];
                let i1 = Complex64::new(0.0, 1.0);
                for (o, [xr, yr]) in sd.pairs.iter().enumerate() {
                    let (a, b) = pair_amplitudes(xr, yr, &z);
                    let r = 0.5 * (a.norm() + b.norm()) / self.peak0[o];
                    sr += r.powf(P_RATIO);
                    // ∂a/∂K_ij = −(w_a G⁻¹ B)_i y_j with w_a = x + i y (row over the state).
                    let mut wa = [Complex64::new(0.0, 0.0); 2];
                    let mut wb = [Complex64::new(0.0, 0.0); 2];
                    for m in 0..n {
                        let cp = Complex64::new(xr[m], 0.0) + i1 * yr[m];
                        let cm = Complex64::new(xr[m], 0.0) - i1 * yr[m];
                        for c in 0..2 {
                            wa[c] += cp * gb[(m, c)];
                            wb[c] += cm * gb[(m, c)];
                        }
                    }
                    let ua = if a.norm() > 0.0 {
                        a.conj() / a.norm()
                    } else {
                        Complex64::new(0.0, 0.0)
                    };
                    let ub = if b.norm() > 0.0 {
                        b.conj() / b.norm()
                    } else {
                        Complex64::new(0.0, 0.0)
                    };
                    let dr_coef = P_RATIO * r.powf(P_RATIO - 1.0) * 0.5 / self.peak0[o];
                    for (g, &(i, j)) in gr.iter_mut().zip(&self.free) {
                        let da = -(wa[i] * y[j]);
                        let db = -(wb[i] * y[j]);
                        *g += dr_coef * ((ua * da).re + (ub * db).re) * self.dk(j);
                    }
                }
                // Voltage: u = −K y; ∂u_i/∂K_kl = −(I − K H)_ik y_l.
                let kh = cmat(&k) * &h;
                let mut sv = 0.0;
                let mut gv = vec![0.0; nf];
                for i in 0..2 {
                    let ui: Complex64 = -(0..self.p_out).map(|j| y[j] * k[(i, j)]).sum::<Complex64>();
                    let v = ui.norm() / self.umax;
                    sv += v.powf(Q_CON);
                    if ui.norm() > 0.0 {
                        let coef = Q_CON * v.powf(Q_CON - 1.0) / self.umax;
                        let uc = ui.conj() / ui.norm();
                        for (g, &(kk, l)) in gv.iter_mut().zip(&self.free) {
                            let ik = if i == kk {
                                Complex64::new(1.0, 0.0)
                            } else {
                                Complex64::new(0.0, 0.0)
                            };
                            let du = -(ik - kh[(i, kk)]) * y[l];
                            *g += coef * (uc * du).re * self.dk(l);
                        }
                    }
                }
                Ok((sr, gr, sv, gv))
            })
            .collect::<Result<_>>()?;
        let _ = pmax;
        let (mut sr, mut gr, mut sv, mut gv) = (0.0, vec![0.0; nf], 0.0, vec![0.0; nf]);
        for (a, b, c, d) in per {
            sr += a;
            sv += c;
            for q in 0..nf {
                gr[q] += b[q];
                gv[q] += d[q];
            }
        }
        // Margins: Σ (σ̄ α_min)^q over speeds and frequencies.
        let kc = cmat(&k);
        let per_m: Vec<(f64, Vec<f64>)> = self
            .margins
            .par_iter()
            .map(|md| {
                let mut s = 0.0;
                let mut g = vec![0.0; nf];
                let one = Complex64::new(1.0, 0.0);
                for h in &md.h {
                    let l = &kc * h;
                    let m = [[one + l[(0, 0)], l[(0, 1)]], [l[(1, 0)], one + l[(1, 1)]]];
                    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
                    let sm = [[m[1][1] / det, -m[0][1] / det], [-m[1][0] / det, m[0][0] / det]];
                    let half = Complex64::new(0.5, 0.0);
                    let (sig, u, v) = svd_max_2x2([[sm[0][0] - half, sm[0][1]], [sm[1][0], sm[1][1] - half]]);
                    let val = sig * self.floor;
                    if !val.is_finite() {
                        s = f64::INFINITY;
                        continue;
                    }
                    let tq = val.powf(Q_CON);
                    s += tq;
                    // a = Sᴴ u, bvec = H S v.
                    let a = [
                        sm[0][0].conj() * u[0] + sm[1][0].conj() * u[1],
                        sm[0][1].conj() * u[0] + sm[1][1].conj() * u[1],
                    ];
                    let sv2 = [
                        sm[0][0] * v[0] + sm[0][1] * v[1],
                        sm[1][0] * v[0] + sm[1][1] * v[1],
                    ];
                    let coef = Q_CON * tq / sig;
                    for (gq, &(i, j)) in g.iter_mut().zip(&self.free) {
                        let bj = h[(j, 0)] * sv2[0] + h[(j, 1)] * sv2[1];
                        *gq += coef * (-(a[i].conj() * bj).re) * self.dk(j);
                    }
                }
                (s, g)
            })
            .collect();
        let (mut sm, mut gm) = (0.0, vec![0.0; nf]);
        for (a, b) in per_m {
            sm += a;
            for q in 0..nf {
                gm[q] += b[q];
            }
        }
        // Aggregates: F = ln(Σ r^p)/p, S = (Σ t^q)^{1/q}.
        let f = sr.ln() / P_RATIO;
        let gf = gr.iter().map(|g| g / (P_RATIO * sr)).collect();
        let norm = |s: f64, g: Vec<f64>| -> (f64, Vec<f64>) {
            if s <= 0.0 {
                return (0.0, vec![0.0; nf]);
            }
            let val = s.powf(1.0 / Q_CON);
            let gg = g.iter().map(|x| val / (Q_CON * s) * x).collect();
            (val, gg)
        };
        let (smv, gsm) = norm(sm, gm);
        let (svv, gsv) = norm(sv, gv);
        Ok(Eval {
            f,
            gf,
            sm: smv,
            gsm,
            sv: svv,
            gsv,
        })
    }
}

/// Barrier objective Φ = F − τ (ln(1 − S_m) + ln(1 − S_v)) and its gradient; None when
/// infeasible (a constraint violated or the closed loop unstable).
fn barrier(pb: &Problem, x: &[f64], tau: f64) -> Result<Option<(f64, Vec<f64>)>> {
    let k = pb.gain(x);
    if pb.max_re(&k)? >= 0.0 {
        return Ok(None);
    }
    let e = match pb.eval(x) {
        Ok(e) => e,
        Err(_) => return Ok(None),
    };
    if !(e.sm < 1.0 && e.sv < 1.0 && e.f.is_finite()) {
        return Ok(None);
    }
    let phi = e.f - tau * ((1.0 - e.sm).ln() + (1.0 - e.sv).ln());
    let g = (0..x.len())
        .map(|q| e.gf[q] + tau * (e.gsm[q] / (1.0 - e.sm) + e.gsv[q] / (1.0 - e.sv)))
        .collect();
    Ok(Some((phi, g)))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// BFGS on the barrier objective from a feasible x; returns the new x and iterations used.
fn bfgs(
    pb: &Problem,
    mut x: Vec<f64>,
    tau: f64,
    max_it: usize,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, usize)> {
    let n = x.len();
    let Some((mut phi, mut g)) = barrier(pb, &x, tau)? else {
        return Err(Error::invalid(
            "range design",
            "the starting gain violates a constraint (unstable, disk margin below the floor or voltage above the limit)",
        ));
    };
    let mut hinv = Mat::<f64>::identity(n, n);
    let mut it = 0;
    while it < max_it {
        it += 1;
        progress.inc(1);
        let d: Vec<f64> = (0..n)
            .map(|i| -(0..n).map(|j| hinv[(i, j)] * g[j]).sum::<f64>())
            .collect();
        let mut slope = dot(&g, &d);
        let d = if slope >= 0.0 {
            hinv = Mat::identity(n, n);
            slope = -dot(&g, &g);
            g.iter().map(|v| -v).collect()
        } else {
            d
        };
        // Limit the first trial step to 0.5 in x (half the voltage limit per entry).
        let dmax = d.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let mut alpha = if dmax > 0.5 { 0.5 / dmax } else { 1.0 };
        let mut accepted = None;
        while alpha > 1e-10 {
            let xn: Vec<f64> = (0..n).map(|i| x[i] + alpha * d[i]).collect();
            if let Some((pn, gn)) = barrier(pb, &xn, tau)? {
                if pn <= phi + 1e-4 * alpha * slope {
                    accepted = Some((xn, pn, gn));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((xn, pn, gn)) = accepted else { break };
        let s: Vec<f64> = (0..n).map(|i| xn[i] - x[i]).collect();
        let yv: Vec<f64> = (0..n).map(|i| gn[i] - g[i]).collect();
        let sy = dot(&s, &yv);
        if sy > 1e-12 * dot(&s, &s).sqrt() * dot(&yv, &yv).sqrt() {
            // H⁺ = (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ.
            let rho = 1.0 / sy;
            let hy: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| hinv[(i, j)] * yv[j]).sum())
                .collect();
            let yhy = dot(&yv, &hy);
            for i in 0..n {
                for j in 0..n {
                    hinv[(i, j)] +=
                        -rho * (hy[i] * s[j] + s[i] * hy[j]) + (rho * rho * yhy + rho) * s[i] * s[j];
                }
            }
        }
        let rel = (phi - pn).abs() / phi.abs().max(1e-3);
        x = xn;
        phi = pn;
        g = gn;
        if rel < 1e-9 {
            break;
        }
    }
    Ok((x, it))
}

/// Design one static gain over `opts.speeds_hz` (module docs). `pair_outputs` lists (x, y)
/// output rows in pairs (e.g. the runner's x, y, α, β: two pairs); the bearing (x_L, y_L) is
/// always added. `start`: a stabilising gain (2×6 or 2×(2f+6) as the feedback), `None` = 0.
pub fn design_over_speeds(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    opts: &RangeOptions,
    start: Option<&Mat<f64>>,
    progress: &dyn Progress,
) -> Result<RangeDesign> {
    opts.validate()?;
    super::coupled::check_compatible(rotor, actuator, pair_outputs)?;
    let (pb, names) = build(rotor, actuator, pair_outputs, opts)?;
    let mut x = vec![0.0; pb.free.len()];
    if let Some(k0) = start {
        if k0.nrows() != 2 || k0.ncols() != pb.p_out {
            return Err(Error::invalid(
                "start gain",
                format!("is {}×{}, expected 2×{}", k0.nrows(), k0.ncols(), pb.p_out),
            ));
        }
        for (v, &(i, j)) in x.iter_mut().zip(&pb.free) {
            *v = k0[(i, j)] / pb.dk(j);
        }
    }
    let f0 = pb.eval(&x)?.f;
    let mut iterations = 0;
    for tau in [1e-1, 1e-2, 1e-3] {
        let (xn, it) = bfgs(&pb, x, tau, opts.max_iterations, progress)?;
        x = xn;
        iterations += it;
    }
    let k = pb.gain(&x);
    let e = pb.eval(&x)?;
    // Final figures, by plain evaluation.
    let mut peak_ratio = vec![0.0f64; pb.peak0.len()];
    let mut peak_speed_hz = vec![0.0f64; pb.peak0.len()];
    let mut max_voltage_v = 0.0f64;
    for (sd, &s_hz) in pb.speeds.iter().zip(&opts.speeds_hz) {
        let (z, _) = response(sd, &k)?;
        for (o, [xr, yr]) in sd.pairs.iter().enumerate() {
            let (a, b) = pair_amplitudes(xr, yr, &z);
            let r = 0.5 * (a.norm() + b.norm()) / pb.peak0[o];
            if r > peak_ratio[o] {
                peak_ratio[o] = r;
                peak_speed_hz[o] = s_hz;
            }
        }
        let n = z.len();
        for i in 0..2 {
            let u: Complex64 = -(0..pb.p_out)
                .map(|j| k[(i, j)] * (0..n).map(|m| z[m] * sd.c[(j, m)]).sum::<Complex64>())
                .sum::<Complex64>();
            max_voltage_v = max_voltage_v.max(u.norm());
        }
    }
    // The hard minimum disk margin on the grid.
    let kc = cmat(&k);
    let mut worst_sigma = 0.0f64;
    for md in &pb.margins {
        for h in &md.h {
            let l = &kc * h;
            let one = Complex64::new(1.0, 0.0);
            let m = [[one + l[(0, 0)], l[(0, 1)]], [l[(1, 0)], one + l[(1, 1)]]];
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            let half = Complex64::new(0.5, 0.0);
            let s = [
                [m[1][1] / det - half, -m[0][1] / det],
                [-m[1][0] / det, m[0][0] / det - half],
            ];
            worst_sigma = worst_sigma.max(svd_max_2x2(s).0);
        }
    }
    let _ = ellipse_major;
    Ok(RangeDesign {
        gain: k.clone(),
        output_names: names,
        peak_ratio,
        peak_speed_hz,
        grid_disk_margin: 1.0 / worst_sigma,
        max_voltage_v,
        max_re_per_s: pb.max_re(&k)?,
        iterations,
        objective: (f0, e.f),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svd_2x2_matches_definition() {
        let m = [
            [Complex64::new(1.0, 2.0), Complex64::new(-0.5, 0.3)],
            [Complex64::new(0.2, -1.0), Complex64::new(3.0, 0.1)],
        ];
        let (s, u, v) = svd_max_2x2(m);
        // M v = σ u, ‖u‖ = ‖v‖ = 1 and σ equals lti::margins::sigma_max_2x2.
        for i in 0..2 {
            let mv = m[i][0] * v[0] + m[i][1] * v[1];
            assert!((mv - u[i] * s).norm() < 1e-13 * s);
        }
        assert!(((u[0].norm_sqr() + u[1].norm_sqr()) - 1.0).abs() < 1e-14);
        assert!((s - crate::lti::margins::sigma_max_2x2(m)).abs() < 1e-13 * s);
    }

    #[test]
    fn gradients_match_central_differences() {
        // Exact gradients of the three aggregates against central differences on the two-mode
        // rotor at a gain inside the feasible set. Step 1e-6 in x (x ~ 0.05): truncation
        // O(h²) ~ 1e-12 and rounding ~1e-16/1e-6 = 1e-10 relative, so 1e-5 of the largest
        // gradient entry tests the formulas, not the arithmetic.
        let act = ActuatorParams::paper_fig6();
        let ex = crate::system::example::default_rotor_two_mode().unwrap();
        let opts = RangeOptions {
            speeds_hz: vec![20.0, 51.0, 120.0, 190.0],
            margin_speeds: 2,
            margin_grid_points: 60,
            ..Default::default()
        };
        let (pb, _) = build(&ex.rotor, &act, &ex.runner, &opts).unwrap();
        let x: Vec<f64> = (0..pb.free.len())
            .map(|i| 0.05 * ((i as f64) * 1.7).sin())
            .collect();
        let e = pb.eval(&x).unwrap();
        let h = 1e-6;
        let amax = |v: &[f64]| v.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for q in 0..x.len() {
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[q] += h;
            xm[q] -= h;
            let (ep, em) = (pb.eval(&xp).unwrap(), pb.eval(&xm).unwrap());
            for (name, exact, fd, scale) in [
                ("F", e.gf[q], (ep.f - em.f) / (2.0 * h), amax(&e.gf)),
                ("S_m", e.gsm[q], (ep.sm - em.sm) / (2.0 * h), amax(&e.gsm)),
                ("S_v", e.gsv[q], (ep.sv - em.sv) / (2.0 * h), amax(&e.gsv)),
            ] {
                assert!(
                    (exact - fd).abs() <= 1e-5 * scale,
                    "{name} variable {q}: exact {exact:e}, differences {fd:e}"
                );
            }
        }
    }
}
