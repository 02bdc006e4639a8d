//! The range design's problem, prebuilt: the balanced coupled plant (eq. 25–30) at every design
//! speed — augmented with the controller's n_c states for a dynamic design — the open-loop plant
//! on the disk-margin grid at the margin speeds, and the objective and constraint aggregates with
//! their exact gradients ([`super`] module docs).
//!
//! **Augmented plant.** A controller `ẋ_c = −K_cc x_c − K_cy y`, `u = −K_yy y − K_yc x_c` is the
//! static gain `u_a = −K_a y_a`, `K_a = [K_yy K_yc; K_cy K_cc]`, on the plant
//! `A_a = diag(A, 0)`, `B_a = [B 0; 0 I]`, `C_a = [C 0; 0 I]` (inputs u and ẋ_c, outputs y and
//! x_c). So every response formula of the static design holds unchanged with (A_a, B_a, C_a),
//! and n_c = 0 is the static design itself. The disk margin stays at the plant input: the loop
//! is `K(iω) H(iω)` with `K(iω) = K_yy − K_yc R K_cy`, `R = (iω I + K_cc)⁻¹`.

use super::{Feedback, RangeOptions};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::lti::StateSpace;
use crate::rotor::RotorModel;
use crate::system::coupled::{CoupledSystem, Measured, OutputRow};
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;

use crate::system::verdict::MIN_DAMPING_RATIO;
const TAU: f64 = 2.0 * std::f64::consts::PI;
/// Exponent of the smooth maximum of the response ratios.
const P_RATIO: f64 = 16.0;
/// Exponent of the smooth maxima of the constraints.
const Q_CON: f64 = 64.0;

/// One design speed, in balanced coordinates, augmented with the controller's states.
pub(super) struct SpeedData {
    pub(super) omega: f64,
    pub(super) a: Mat<f64>,
    pub(super) b: Mat<f64>,
    pub(super) c: Mat<f64>,
    /// B_f u Ω², complex.
    pub(super) f: Vec<Complex64>,
    /// Rows (x, y) per output pair, over the augmented state.
    pub(super) pairs: Vec<[Vec<f64>; 2]>,
}

/// One margin speed: the plant's H(iω) = C (iω − A)⁻¹ B (p×2) on the grid.
pub(super) struct MarginData {
    /// ω of each grid point, rad/s.
    omega: Vec<f64>,
    h: Vec<Mat<Complex64>>,
}

/// The problem, prebuilt.
pub(super) struct Problem {
    pub(super) speeds: Vec<SpeedData>,
    margins: Vec<MarginData>,
    /// Open-loop peak of each pair.
    pub(super) peak0: Vec<f64>,
    /// Free entries (i, j) of K_a.
    pub(super) free: Vec<(usize, usize)>,
    /// Open-loop peak of each plant output y_j.
    yscale: Vec<f64>,
    /// Plant outputs p (6 measured, or the full state).
    pub(super) p_plant: usize,
    /// Controller states n_c (0: static).
    pub(super) nc: usize,
    /// Rate scale of the controller states, rad/s (the design band's middle).
    pub(super) w0: f64,
    floor: f64,
    umax: f64,
    /// Closed-loop decay floor σ, 1/s: an iterate whose slowest pole has Re λ > −σ at a design
    /// speed counts as unstable (0 for the static design; the dynamic design's own states would
    /// otherwise creep toward s = 0, stable on the design speeds but not between them).
    pub(super) decay_floor: f64,
    /// Design-speed index of each margin speed.
    margin_speed_index: Vec<usize>,
    /// A gain schedule over speed instead of one gain (x holds one gain per point).
    pub(super) sched: Option<Sched>,
}

/// A gain schedule's parametrisation: `K(Ω_s) = Σ_k w_k(Ω_s) K_k` with the linear,
/// end-clamped interpolation weights of [`crate::lti::c_code::interpolate_schedule`].
pub(super) struct Sched {
    /// Number of points.
    pub(super) points: usize,
    /// The (point, weight) pairs at each design speed.
    pub(super) at_speed: Vec<[(usize, f64); 2]>,
}

impl Sched {
    /// Weights at `speeds_hz` for the increasing `points_hz`
    /// ([`crate::lti::c_code::schedule_weight`], the analyses' interpolation).
    pub(super) fn new(points_hz: &[f64], speeds_hz: &[f64]) -> Self {
        let n = points_hz.len();
        let at_speed = speeds_hz
            .iter()
            .map(|&s| {
                let (k, w) = crate::lti::c_code::schedule_weight(points_hz, s);
                if w == 0.0 {
                    [(k, 1.0), (k, 0.0)]
                } else {
                    [(k, 1.0 - w), (k + 1, w)]
                }
            })
            .collect();
        Sched { points: n, at_speed }
    }
}

/// Value, gradient (over the free entries of K_a) of the three aggregates.
pub(super) struct Eval {
    /// ln of the p-norm of the ratios.
    pub(super) f: f64,
    pub(super) gf: Vec<f64>,
    /// q-norm of σ̄ α_min (must stay < 1).
    pub(super) sm: f64,
    pub(super) gsm: Vec<f64>,
    /// q-norm of |U|/U_max (must stay < 1).
    pub(super) sv: f64,
    pub(super) gsv: Vec<f64>,
}

/// What a gain achieves, by plain evaluation on the design grid.
pub(super) struct Achieved {
    pub(super) peak_ratio: Vec<f64>,
    pub(super) peak_speed_hz: Vec<f64>,
    pub(super) max_voltage_v: f64,
    pub(super) grid_disk_margin: f64,
}

fn cmat(m: &Mat<f64>) -> Mat<Complex64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| Complex64::new(m[(i, j)], 0.0))
}

/// Largest singular value of a 2×2 complex matrix with its singular vectors (u, v): M v = σ u.
pub(super) fn svd_max_2x2(m: [[Complex64; 2]; 2]) -> (f64, [Complex64; 2], [Complex64; 2]) {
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

/// `S − ½I` for the loop `L = K H` (2×2): `S = (I + L)⁻¹`.
fn sensitivity_minus_half(l: &Mat<Complex64>) -> [[Complex64; 2]; 2] {
    let one = Complex64::new(1.0, 0.0);
    let m = [[one + l[(0, 0)], l[(0, 1)]], [l[(1, 0)], one + l[(1, 1)]]];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let half = Complex64::new(0.5, 0.0);
    [
        [m[1][1] / det - half, -m[0][1] / det],
        [-m[1][0] / det, m[0][0] / det - half],
    ]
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

/// The plant at one speed, balanced, not yet augmented.
fn plant_at(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pairs_q: &[[Vec<f64>; 2]],
    feedback: Feedback,
    s_hz: f64,
) -> Result<SpeedData> {
    let u = rotor.unbalance();
    let fdof = rotor.n_dof();
    let omega = TAU * s_hz;
    let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(omega), &[])?;
    let n = cs.layout.n();
    let c_phys = match feedback {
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
}

/// Append `nc` controller states to a plant (module docs): `diag(A, 0)`, `[B 0; 0 I]`,
/// `[C 0; 0 I]`, the force and the output rows padded with zeros.
fn augment(sd: SpeedData, nc: usize) -> SpeedData {
    if nc == 0 {
        return sd;
    }
    let (n, m, p) = (sd.a.nrows(), sd.b.ncols(), sd.c.nrows());
    let a = Mat::from_fn(
        n + nc,
        n + nc,
        |i, j| if i < n && j < n { sd.a[(i, j)] } else { 0.0 },
    );
    let b = Mat::from_fn(n + nc, m + nc, |i, j| match (i < n, j < m) {
        (true, true) => sd.b[(i, j)],
        (false, false) if i - n == j - m => 1.0,
        _ => 0.0,
    });
    let c = Mat::from_fn(p + nc, n + nc, |i, j| match (i < p, j < n) {
        (true, true) => sd.c[(i, j)],
        (false, false) if i - p == j - n => 1.0,
        _ => 0.0,
    });
    let mut f = sd.f;
    f.resize(n + nc, Complex64::new(0.0, 0.0));
    let pairs = sd
        .pairs
        .into_iter()
        .map(|[mut x, mut y]| {
            x.resize(n + nc, 0.0);
            y.resize(n + nc, 0.0);
            [x, y]
        })
        .collect();
    SpeedData {
        omega: sd.omega,
        a,
        b,
        c,
        f,
        pairs,
    }
}

/// Build the problem for a controller with `nc` states (0: a static gain).
pub(super) fn build(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    opts: &RangeOptions,
    nc: usize,
) -> Result<(Problem, Vec<String>)> {
    let (pairs_q, names) = output_pairs(rotor, pair_outputs);
    let plants: Vec<SpeedData> = opts
        .speeds_hz
        .par_iter()
        .map(|&s_hz| plant_at(rotor, actuator, &pairs_q, opts.feedback, s_hz))
        .collect::<Result<_>>()?;
    let p_plant = plants[0].c.nrows();
    let p_out = p_plant + nc;
    let free: Vec<(usize, usize)> = (0..2 + nc)
        .flat_map(|i| (0..p_out).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            if i >= 2 || j >= p_plant {
                return true;
            }
            match opts.feedback {
                Feedback::Output(s) => s.allowed(i, j),
                Feedback::FullState => true,
            }
        })
        .collect();
    // Open-loop response: peaks and measured scales.
    let mut peak0 = vec![0.0f64; pairs_q.len()];
    let mut yscale = vec![0.0f64; p_plant];
    for sd in &plants {
        let (z, _) = response(sd, &Mat::<f64>::zeros(2, p_plant))?;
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
    // Margin data at evenly chosen speeds, from the plant (the loop is broken at its input).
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
    let band = opts
        .speeds_hz
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), s| (l.min(*s), h.max(*s)));
    let base = crate::lti::freq_response::log_space_hz(0.1, 1e4, opts.margin_grid_points)?;
    let margins: Vec<MarginData> = m_idx
        .par_iter()
        .map(|&k| -> Result<MarginData> {
            let sd = &plants[k];
            let sys = StateSpace::new(sd.a.clone(), sd.b.clone(), sd.c.clone(), Mat::zeros(p_plant, 2))?;
            let mut freqs = base.clone();
            if nc > 0 {
                // The controller's own poles move with its gain, where no plant pole draws grid
                // points: it learns resonators at the critical speeds (lightly damped closed-loop
                // poles whose sensitivity peak is ~2ζ wide) and may creep toward s = 0. So DC,
                // 1e-4…0.1 Hz and a band of 0.5 % steps over the design speeds (½ lo … 2 hi) join
                // the grid; with closed-loop ζ ≥ MIN_DAMPING_RATIO (0.5 %) no such peak falls
                // between two points.
                freqs.push(0.0);
                freqs.extend(crate::lti::freq_response::log_space_hz(1e-4, 0.1, 12)?);
                let (flo, fhi) = (0.5 * band.0.max(0.2), 2.0 * band.1);
                let n = ((fhi / flo).ln() / 0.005).ceil() as usize + 1;
                freqs.extend(crate::lti::freq_response::log_space_hz(
                    flo,
                    fhi,
                    n.clamp(2, 4000),
                )?);
            }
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
                .map(|q| Mat::from_fn(p_plant, 2, |i, j| fr.get(q, i, j)))
                .collect();
            Ok(MarginData {
                omega: freqs.iter().map(|f| TAU * f).collect(),
                h,
            })
        })
        .collect::<Result<_>>()?;
    let w0 = TAU * (0.5 * (band.0 + band.1)).max(1.0);
    Ok((
        Problem {
            speeds: plants.into_iter().map(|sd| augment(sd, nc)).collect(),
            margins,
            peak0,
            free,
            yscale,
            p_plant,
            nc,
            w0,
            floor: opts.disk_margin_floor,
            umax: opts.voltage_limit_v,
            decay_floor: 0.0,
            margin_speed_index: m_idx,
            sched: None,
        },
        names,
    ))
}

/// (x + iy, x − iy) amplitudes of a pair.
pub(super) fn pair_amplitudes(x: &[f64], y: &[f64], z: &[Complex64]) -> (Complex64, Complex64) {
    let i = Complex64::new(0.0, 1.0);
    let (mut ax, mut ay) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    for m in 0..z.len() {
        ax += z[m] * x[m];
        ay += z[m] * y[m];
    }
    (ax + i * ay, ax - i * ay)
}

/// Steady response z and G⁻¹ at one speed for gain K (balanced coordinates; K physical).
pub(super) fn response(sd: &SpeedData, k: &Mat<f64>) -> Result<(Vec<Complex64>, Mat<Complex64>)> {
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

/// The controller seen at the plant input at one frequency: `K(iω)` (2×p), and for a dynamic
/// controller `K_yc R` (2×n_c) and `R K_cy` (n_c×p), `R = (iω I + K_cc)⁻¹`.
struct LoopGain {
    k: Mat<Complex64>,
    kyc_r: Mat<Complex64>,
    r_kcy: Mat<Complex64>,
}

impl Problem {
    /// Length of x: the free entries, once per schedule point.
    pub(super) fn n_x(&self) -> usize {
        self.free.len() * self.sched.as_ref().map_or(1, |s| s.points)
    }

    /// The (point, weight) pairs of the gain at design speed `s`.
    fn weights(&self, s: usize) -> [(usize, f64); 2] {
        match &self.sched {
            Some(sc) => sc.at_speed[s],
            None => [(0, 1.0), (0, 0.0)],
        }
    }

    /// K_a at design speed `s` (the one gain, or the schedule interpolated there).
    pub(super) fn gain_at(&self, x: &[f64], s: usize) -> Mat<f64> {
        let nf = self.free.len();
        let mut k = Mat::<f64>::zeros(2 + self.nc, self.p_plant + self.nc);
        for (pt, w) in self.weights(s) {
            if w == 0.0 {
                continue;
            }
            for (q, &(i, j)) in self.free.iter().enumerate() {
                k[(i, j)] += w * x[pt * nf + q] * self.dk(i, j);
            }
        }
        k
    }

    /// Adds the gradient `g` over one gain's free entries at design speed `s` to the gradient
    /// over x (the chain rule through the interpolation weights).
    fn scatter(&self, s: usize, g: &[f64], out: &mut [f64]) {
        let nf = self.free.len();
        for (pt, w) in self.weights(s) {
            if w == 0.0 {
                continue;
            }
            for q in 0..nf {
                out[pt * nf + q] += w * g[q];
            }
        }
    }

    pub(super) fn gain(&self, x: &[f64]) -> Mat<f64> {
        let mut k = Mat::<f64>::zeros(2 + self.nc, self.p_plant + self.nc);
        for (v, &(i, j)) in x.iter().zip(&self.free) {
            k[(i, j)] = v * self.dk(i, j);
        }
        k
    }

    /// dK_ij/dx for a free entry: `U_max/ŷ_j` for K_yy (x = 1 is a full-limit voltage),
    /// 1 for K_yc (controller states in volts), `w0 U_max/ŷ_j` for K_cy and `w0` for K_cc.
    pub(super) fn dk(&self, i: usize, j: usize) -> f64 {
        let p = self.p_plant;
        match (i < 2, j < p) {
            (true, true) => self.umax / self.yscale[j],
            (true, false) => 1.0,
            (false, true) => self.w0 * self.umax / self.yscale[j],
            (false, false) => self.w0,
        }
    }

    /// x of a gain K_a (its free entries, scaled).
    pub(super) fn to_x(&self, k: &Mat<f64>) -> Vec<f64> {
        self.free
            .iter()
            .map(|&(i, j)| k[(i, j)] / self.dk(i, j))
            .collect()
    }

    fn loop_gain(&self, k: &Mat<f64>, omega: f64) -> LoopGain {
        let (p, nc) = (self.p_plant, self.nc);
        let kyy = Mat::from_fn(2, p, |i, j| Complex64::new(k[(i, j)], 0.0));
        if nc == 0 {
            return LoopGain {
                k: kyy,
                kyc_r: Mat::zeros(2, 0),
                r_kcy: Mat::zeros(0, p),
            };
        }
        let m = Mat::from_fn(nc, nc, |a, b| {
            let v = Complex64::new(k[(2 + a, p + b)], 0.0);
            if a == b {
                v + Complex64::new(0.0, omega)
            } else {
                v
            }
        });
        let r = m.partial_piv_lu().inverse();
        let kyc = Mat::from_fn(2, nc, |i, b| Complex64::new(k[(i, p + b)], 0.0));
        let kcy = Mat::from_fn(nc, p, |a, j| Complex64::new(k[(2 + a, j)], 0.0));
        let kyc_r = &kyc * &r;
        let r_kcy = &r * &kcy;
        let through = &kyc_r * &kcy;
        let kw = &kyy - &through;
        LoopGain { k: kw, kyc_r, r_kcy }
    }

    /// Largest Re λ of A_a − B_a K_a C_a over the design speeds.
    /// Whether the closed loop with gain `k` is admissible at every design speed: every pole has
    /// Re λ < −decay_floor and, for a dynamic controller, damping ζ = −Re λ/|λ| ≥
    /// [`MIN_DAMPING_RATIO`] (the verdicts' floor; a learned resonator below it would also slip
    /// between the margin grid's points).
    pub(super) fn admissible(&self, x: &[f64]) -> Result<bool> {
        let ok: Vec<bool> = self
            .speeds
            .par_iter()
            .enumerate()
            .map(|(s, sd)| -> Result<bool> {
                let k = self.gain_at(x, s);
                let acl = &sd.a - &sd.b * (&k * &sd.c);
                let ev = acl
                    .eigenvalues()
                    .map_err(|e| Error::numerical("closed-loop eigenvalues", format!("{e:?}")))?;
                Ok(ev.iter().all(|l| {
                    l.re < -self.decay_floor && (self.nc == 0 || -l.re >= MIN_DAMPING_RATIO * l.norm())
                }))
            })
            .collect::<Result<_>>()?;
        Ok(ok.into_iter().all(|b| b))
    }

    pub(super) fn max_re(&self, x: &[f64]) -> Result<f64> {
        let v: Vec<f64> = self
            .speeds
            .par_iter()
            .enumerate()
            .map(|(s, sd)| -> Result<f64> {
                let k = self.gain_at(x, s);
                let acl = &sd.a - &sd.b * (&k * &sd.c);
                let ev = acl
                    .eigenvalues()
                    .map_err(|e| Error::numerical("closed-loop eigenvalues", format!("{e:?}")))?;
                Ok(ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
            })
            .collect::<Result<_>>()?;
        Ok(v.into_iter().fold(f64::NEG_INFINITY, f64::max))
    }

    pub(super) fn eval(&self, x: &[f64]) -> Result<Eval> {
        let nf = self.free.len();
        let nx = self.n_x();
        let m_in = 2 + self.nc;
        let p_out = self.p_plant + self.nc;
        // Per speed: Σ r^p and its gradient, Σ (|u|/U)^q and its gradient.
        type Acc = (f64, Vec<f64>, f64, Vec<f64>);
        let per: Vec<Acc> = self
            .speeds
            .par_iter()
            .enumerate()
            .map(|(s_idx, sd)| -> Result<Acc> {
                let k = self.gain_at(x, s_idx);
                let n = sd.a.nrows();
                let (z, ginv) = response(sd, &k)?;
                let y: Vec<Complex64> = (0..p_out)
                    .map(|j| (0..n).map(|m| z[m] * sd.c[(j, m)]).sum())
                    .collect();
                // G⁻¹ B (n×m) and H = C G⁻¹ B.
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
                    let mut wa = vec![Complex64::new(0.0, 0.0); m_in];
                    let mut wb = vec![Complex64::new(0.0, 0.0); m_in];
                    for m in 0..n {
                        if xr[m] == 0.0 && yr[m] == 0.0 {
                            continue;
                        }
                        let cp = Complex64::new(xr[m], 0.0) + i1 * yr[m];
                        let cm = Complex64::new(xr[m], 0.0) - i1 * yr[m];
                        for c in 0..m_in {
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
                        *g += dr_coef * ((ua * da).re + (ub * db).re) * self.dk(i, j);
                    }
                }
                // Voltage of the two valves: u = −K_a y_a (rows 0, 1);
                // ∂u_i/∂K_kl = −(I − K H)_ik y_l.
                let kh = cmat(&k) * &h;
                let mut sv = 0.0;
                let mut gv = vec![0.0; nf];
                for i in 0..2 {
                    let ui: Complex64 = -(0..p_out).map(|j| y[j] * k[(i, j)]).sum::<Complex64>();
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
                            *g += coef * (uc * du).re * self.dk(kk, l);
                        }
                    }
                }
                Ok((sr, gr, sv, gv))
            })
            .collect::<Result<_>>()?;
        let (mut sr, mut gr, mut sv, mut gv) = (0.0, vec![0.0; nx], 0.0, vec![0.0; nx]);
        for (s_idx, (a, b, c, d)) in per.into_iter().enumerate() {
            sr += a;
            sv += c;
            self.scatter(s_idx, &b, &mut gr);
            self.scatter(s_idx, &d, &mut gv);
        }
        // Margins: Σ (σ̄ α_min)^q over speeds and frequencies.
        let p = self.p_plant;
        let per_m: Vec<(f64, Vec<f64>)> = self
            .margins
            .par_iter()
            .enumerate()
            .map(|(m_idx, md)| {
                let k = self.gain_at(x, self.margin_speed_index[m_idx]);
                let mut s = 0.0;
                let mut g = vec![0.0; nf];
                for (h, &w) in md.h.iter().zip(&md.omega) {
                    let lg = self.loop_gain(&k, w);
                    let l = &lg.k * h;
                    let sm = sensitivity_minus_half(&l);
                    let (sig, u, v) = svd_max_2x2(sm);
                    let val = sig * self.floor;
                    if !val.is_finite() {
                        s = f64::INFINITY;
                        continue;
                    }
                    let tq = val.powf(Q_CON);
                    s += tq;
                    // dσ̄ = −Re(aᴴ dK(iω) b), a = Sᴴ u, b = H S v (S = sm + ½I).
                    let half = Complex64::new(0.5, 0.0);
                    let s_full = [[sm[0][0] + half, sm[0][1]], [sm[1][0], sm[1][1] + half]];
                    let a = [
                        s_full[0][0].conj() * u[0] + s_full[1][0].conj() * u[1],
                        s_full[0][1].conj() * u[0] + s_full[1][1].conj() * u[1],
                    ];
                    let sv2 = [
                        s_full[0][0] * v[0] + s_full[0][1] * v[1],
                        s_full[1][0] * v[0] + s_full[1][1] * v[1],
                    ];
                    let bvec: Vec<Complex64> =
                        (0..p).map(|j| h[(j, 0)] * sv2[0] + h[(j, 1)] * sv2[1]).collect();
                    // Dynamic part: α = aᴴ K_yc R, β = R K_cy b.
                    let alpha: Vec<Complex64> = (0..self.nc)
                        .map(|c| a[0].conj() * lg.kyc_r[(0, c)] + a[1].conj() * lg.kyc_r[(1, c)])
                        .collect();
                    let beta: Vec<Complex64> = (0..self.nc)
                        .map(|c| (0..p).map(|j| lg.r_kcy[(c, j)] * bvec[j]).sum())
                        .collect();
                    let coef = Q_CON * tq / sig;
                    for (gq, &(i, j)) in g.iter_mut().zip(&self.free) {
                        let gamma = match (i < 2, j < p) {
                            (true, true) => a[i].conj() * bvec[j],
                            (true, false) => -(a[i].conj() * beta[j - p]),
                            (false, true) => -(alpha[i - 2] * bvec[j]),
                            (false, false) => alpha[i - 2] * beta[j - p],
                        };
                        *gq += coef * (-gamma.re) * self.dk(i, j);
                    }
                }
                (s, g)
            })
            .collect();
        let (mut sm, mut gm) = (0.0, vec![0.0; nx]);
        for (m_idx, (a, b)) in per_m.into_iter().enumerate() {
            sm += a;
            self.scatter(self.margin_speed_index[m_idx], &b, &mut gm);
        }
        // Aggregates: F = ln(Σ r^p)/p, S = (Σ t^q)^{1/q}.
        let f = sr.ln() / P_RATIO;
        let gf = gr.iter().map(|g| g / (P_RATIO * sr)).collect();
        let norm = |s: f64, g: Vec<f64>| -> (f64, Vec<f64>) {
            if s <= 0.0 {
                return (0.0, vec![0.0; nx]);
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

    /// The peaks, voltage and grid disk margin that the gain K_a achieves over `speeds_hz` (the
    /// design speeds, in the order they were built).
    pub(super) fn achieved(&self, x: &[f64], speeds_hz: &[f64]) -> Result<Achieved> {
        let p_out = self.p_plant + self.nc;
        let mut peak_ratio = vec![0.0f64; self.peak0.len()];
        let mut peak_speed_hz = vec![0.0f64; self.peak0.len()];
        let mut max_voltage_v = 0.0f64;
        for (s_idx, (sd, &s_hz)) in self.speeds.iter().zip(speeds_hz).enumerate() {
            let k = &self.gain_at(x, s_idx);
            let (z, _) = response(sd, k)?;
            for (o, [xr, yr]) in sd.pairs.iter().enumerate() {
                let (a, b) = pair_amplitudes(xr, yr, &z);
                let r = 0.5 * (a.norm() + b.norm()) / self.peak0[o];
                if r > peak_ratio[o] {
                    peak_ratio[o] = r;
                    peak_speed_hz[o] = s_hz;
                }
            }
            let n = z.len();
            for i in 0..2 {
                let u: Complex64 = -(0..p_out)
                    .map(|j| k[(i, j)] * (0..n).map(|m| z[m] * sd.c[(j, m)]).sum::<Complex64>())
                    .sum::<Complex64>();
                max_voltage_v = max_voltage_v.max(u.norm());
            }
        }
        let mut worst_sigma = 0.0f64;
        for (m_idx, md) in self.margins.iter().enumerate() {
            let k = &self.gain_at(x, self.margin_speed_index[m_idx]);
            for (h, &w) in md.h.iter().zip(&md.omega) {
                let l = &self.loop_gain(k, w).k * h;
                worst_sigma = worst_sigma.max(svd_max_2x2(sensitivity_minus_half(&l)).0);
            }
        }
        Ok(Achieved {
            peak_ratio,
            peak_speed_hz,
            max_voltage_v,
            grid_disk_margin: 1.0 / worst_sigma,
        })
    }
}

/// The controller of an augmented gain K_a (p plant outputs, n_c states): u = −K_yy y − K_yc
/// x_c, ẋ_c = −K_cy y − K_cc x_c, i.e. A_k = −K_cc, B_k = −K_cy, C_k = −K_yc, D_k = −K_yy.
pub(super) fn controller_state_space(k: &Mat<f64>, p: usize, nc: usize) -> Result<StateSpace> {
    let neg =
        |r0: usize, c0: usize, nr: usize, ncol: usize| Mat::from_fn(nr, ncol, |i, j| -k[(r0 + i, c0 + j)]);
    StateSpace::new(
        neg(2, p, nc, nc),
        neg(2, 0, nc, p),
        neg(0, p, 2, nc),
        neg(0, 0, 2, p),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_gain_is_the_controllers_transfer_function() {
        // K(iω) = K_yy − K_yc (iω + K_cc)⁻¹ K_cy against the controller's own state space
        // (A_k = −K_cc, B_k = −K_cy, C_k = −K_yc, D_k = −K_yy), evaluated by lti's frequency
        // response: u = G_c(iω) y = −K(iω) y. Both are a few complex products: 1e-12.
        let (p, nc) = (6, 3);
        let pb = Problem {
            speeds: Vec::new(),
            margins: Vec::new(),
            peak0: Vec::new(),
            free: Vec::new(),
            yscale: vec![1.0; p],
            p_plant: p,
            nc,
            w0: 1.0,
            floor: 0.5,
            umax: 1.0,
            decay_floor: 0.0,
            margin_speed_index: Vec::new(),
            sched: None,
        };
        let k = Mat::from_fn(2 + nc, p + nc, |i, j| {
            let v = ((3 * i + 7 * j) as f64 * 0.37).sin();
            if i >= 2 && j >= p && i - 2 == j - p {
                40.0 + 10.0 * v
            } else {
                v
            }
        });
        let sys = controller_state_space(&k, p, nc).unwrap();
        let freqs = [0.3, 2.0, 6.4, 50.0];
        let fr = crate::lti::freq_response::FreqResponseEvaluator::new(&sys)
            .eval_hz(&freqs)
            .unwrap();
        for (q, f) in freqs.iter().enumerate() {
            let lg = pb.loop_gain(&k, TAU * f);
            for i in 0..2 {
                for j in 0..p {
                    let want = -fr.get(q, i, j);
                    assert!(
                        (lg.k[(i, j)] - want).norm() <= 1e-12 * (1.0 + want.norm()),
                        "{f} Hz ({i},{j}): {} vs {want}",
                        lg.k[(i, j)]
                    );
                }
            }
        }
    }
}
