//! One output-feedback controller for a whole speed range (the run-up) — a static gain, or a
//! dynamic controller of a chosen order — designed by a gradient method with a disk-margin floor
//! and a voltage limit at every speed.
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
//!
//! **Dynamic controllers.** [`design_dynamic_over_speeds`] designs `ẋ_c = A_k x_c + B_k y`,
//! `u = C_k x_c + D_k y` with n_c states by the same method: the controller is a static gain on
//! the plant augmented with n_c integrators (the private `problem` submodule), so the objective,
//! the constraints and their exact gradients are those above with (A_a, B_a, C_a); the disk
//! margin uses the controller's `K(iω)` at the plant input. The static range design embedded
//! (`C_k = B_k = 0`, `A_k = −w₀ I`) is a saddle of the objective, so BFGS starts with `B_k` and
//! `C_k` perturbed, and the result is kept only if it beats the static design's objective
//! (otherwise the embedded static design is returned): never worse than its static start.
//! Two admissibility conditions join stability: every closed-loop pole has Re λ < −σ and
//! ζ ≥ [`crate::system::verdict::MIN_DAMPING_RATIO`], and the margin grid adds DC, 1e-4–0.1 Hz
//! and a 0.5 % band over the design speeds, where the controller's own resonances go.
//! Controller states are scaled as volts, rates by w₀ = 2π × the middle of the speed range.

mod optimise;
mod problem;

use super::control::GainStructure;
use super::coupled::OutputRow;
use super::dynamic::DynamicController;
use crate::actuator::ActuatorParams;
use crate::error::{require_positive, Error, Result};
use crate::progress::Progress;
use crate::rotor::RotorModel;
use faer::Mat;
use problem::{build, Problem};

/// What the controller measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// The six signals at the actuator ([`crate::system::Measured`]), with this structure.
    Output(GainStructure),
    /// Every state of z (eq. 25): the full-state reference bound.
    FullState,
}

/// What the dynamic range design ([`design_dynamic_over_speeds`]) improves on its static start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DynamicGoal {
    /// Every output pair: minimise max_o r_o / r_o⁰ (r_o⁰ the static design's peak ratio of
    /// pair o), so a result below 1 is better than the static gain on every peak; kept only if
    /// it is (the default: "at least as good" in every output, not only in the worst).
    #[default]
    EveryPair,
    /// The worst ratio alone, the static design's objective: a pair whose ratio is not the
    /// worst may get worse.
    Worst,
}

impl DynamicGoal {
    /// Whether the peak ratios `r` beat the start's `r0` by this goal, `r` measured as the
    /// design optimises it: `EveryPair` against the start's own ratios (every one below 1),
    /// `Worst` against the open loop (the largest below the start's largest).
    fn beats(&self, r: &[f64], r0: &[f64]) -> bool {
        let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        match self {
            DynamicGoal::EveryPair => r.iter().all(|v| *v < 1.0),
            DynamicGoal::Worst => worst(r) < worst(r0),
        }
    }

    /// `every-pair` or `worst`.
    pub fn as_str(&self) -> &'static str {
        match self {
            DynamicGoal::EveryPair => "every-pair",
            DynamicGoal::Worst => "worst",
        }
    }
}

/// The dynamic range design's own settings ([`design_dynamic_over_speeds`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DynamicOptions {
    /// Controller states n_c, 1 to [`MAX_CONTROLLER_STATES`].
    pub n_states: usize,
    /// What it must improve on the static start.
    pub goal: DynamicGoal,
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
    /// The static gain K, `u = −K y` (2×6 for output feedback, 2×(2f+6) for full state),
    /// physical units; for a dynamic design its feedthrough (`−D_k`).
    pub gain: Mat<f64>,
    /// The dynamic controller of a [`design_dynamic_over_speeds`] design (inputs the six
    /// measured signals, outputs the two valve voltages); `None` for a static gain.
    pub controller: Option<DynamicController>,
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
    /// Objective F at the start and at the end. For a dynamic design, F of its goal
    /// ([`DynamicGoal`]) from the embedded static design to the result: with `EveryPair` the
    /// ratios are those to the static design's peak ratios, so F starts near ln 1 = 0.
    pub objective: (f64, f64),
}

/// The design's figures for the gain K_a at `x`.
fn finish(
    pb: &Problem,
    x: &[f64],
    opts: &RangeOptions,
    names: Vec<String>,
    iterations: usize,
    objective: (f64, f64),
) -> Result<RangeDesign> {
    let k = pb.gain(x);
    let got = pb.achieved(x, &opts.speeds_hz)?;
    let p = pb.p_plant;
    let gain = k.subrows(0, 2).subcols(0, p).to_owned();
    let controller = if pb.nc == 0 {
        None
    } else {
        Some(DynamicController::named(problem::controller_state_space(
            &k, p, pb.nc,
        )?)?)
    };
    Ok(RangeDesign {
        gain,
        controller,
        output_names: names,
        peak_ratio: got.peak_ratio,
        peak_speed_hz: got.peak_speed_hz,
        grid_disk_margin: got.grid_disk_margin,
        max_voltage_v: got.max_voltage_v,
        max_re_per_s: pb.max_re(x)?,
        iterations,
        objective,
    })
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
    let (pb, names) = build(rotor, actuator, pair_outputs, opts, 0)?;
    let mut x = vec![0.0; pb.free.len()];
    if let Some(k0) = start {
        if k0.nrows() != 2 || k0.ncols() != pb.p_plant {
            return Err(Error::invalid(
                "start gain",
                format!("is {}×{}, expected 2×{}", k0.nrows(), k0.ncols(), pb.p_plant),
            ));
        }
        x = pb.to_x(k0);
    }
    let f0 = pb.eval(&x)?.f;
    let mut iterations = 0;
    for tau in [1e-1, 1e-2, 1e-3] {
        let (xn, it) = optimise::bfgs(&pb, x, tau, opts.max_iterations, 1, progress)?;
        x = xn;
        iterations += it;
    }
    let f_end = pb.eval(&x)?.f;
    finish(&pb, &x, opts, names, iterations, (f0, f_end))
}

/// Largest number of controller states [`design_dynamic_over_speeds`] takes.
pub const MAX_CONTROLLER_STATES: usize = 16;

/// Design a dynamic output-feedback controller with `n_states` states over `opts.speeds_hz`
/// (module docs), from the static gain `start` (2×6, e.g. [`design_over_speeds`]'s, which must
/// meet the constraints). BFGS runs `2 × opts.max_iterations` iterations at the final barrier
/// weight 10⁻³ so that the design never leaves its start's objective behind.
pub fn design_dynamic_over_speeds(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    opts: &RangeOptions,
    dynamic: DynamicOptions,
    start: &Mat<f64>,
    progress: &dyn Progress,
) -> Result<RangeDesign> {
    let DynamicOptions { n_states, goal } = dynamic;
    opts.validate()?;
    if !(1..=MAX_CONTROLLER_STATES).contains(&n_states) {
        return Err(Error::out_of_range(
            "controller states",
            n_states as f64,
            format!("1 to {MAX_CONTROLLER_STATES}"),
        ));
    }
    if opts.feedback == Feedback::FullState {
        return Err(Error::invalid(
            "dynamic range design",
            "feeds back the measured signals; a full-state reference is a static gain",
        ));
    }
    super::coupled::check_compatible(rotor, actuator, pair_outputs)?;
    let (mut pb, names) = build(rotor, actuator, pair_outputs, opts, n_states)?;
    let p = pb.p_plant;
    if start.nrows() != 2 || start.ncols() != p {
        return Err(Error::invalid(
            "start gain",
            format!("is {}×{}, expected 2×{p}", start.nrows(), start.ncols()),
        ));
    }
    // The static design embedded: K_yy = the static gain, K_cc = w₀ I, K_yc = K_cy = 0 — the
    // controller's states are stable and neither see nor act. It is a saddle of the objective
    // (the response depends on K_yc and K_cy only through their product), so BFGS starts from it
    // with both coupling blocks perturbed by ε (the product's effect is ε² against the static
    // gain's x ~ 5e-2), and the result is kept only if it beats the embedded static design.
    let mut k0 = Mat::<f64>::zeros(2 + n_states, p + n_states);
    for i in 0..2 {
        for j in 0..p {
            k0[(i, j)] = start[(i, j)];
        }
    }
    let mut x_static = pb.to_x(&k0);
    for (q, &(i, j)) in pb.free.iter().enumerate() {
        if i >= 2 && j >= p {
            x_static[q] = if i - 2 == j - p { 1.0 } else { 0.0 };
        }
    }
    // EveryPair: each pair's ratio measured against the static design's, by scaling its
    // normaliser (restored before the result is reported).
    let peak0 = pb.peak0.clone();
    let static_ratio = pb.achieved(&x_static, &opts.speeds_hz)?.peak_ratio;
    if goal == DynamicGoal::EveryPair {
        for (p0, r) in pb.peak0.iter_mut().zip(&static_ratio) {
            *p0 *= r.max(1e-9);
        }
    }
    let f_start = pb.eval(&x_static)?.f;
    // Every closed-loop pole decays at least at σ = min(1e-3 w₀, half the static design's
    // slowest decay): the controller's states stay off the imaginary axis between design speeds.
    let slowest = -pb.max_re(&x_static)?;
    pb.decay_floor = (1e-3 * pb.w0).min(0.5 * slowest).max(0.0);
    let mut eps = DYNAMIC_START_COUPLING;
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut iterations = 0;
    while eps > 1e-4 {
        let mut x = x_static.clone();
        for (q, &(i, j)) in pb.free.iter().enumerate() {
            if i < 2 && j >= p {
                x[q] = eps * (1.0 + q as f64).cos();
            } else if i >= 2 && j < p {
                x[q] = eps * (1.0 + q as f64).sin();
            }
        }
        match optimise::bfgs(&pb, x, 1e-3, 2 * opts.max_iterations, 5, progress) {
            Ok((x, it)) => {
                iterations += it;
                let f = pb.eval(&x)?.f;
                best = Some((x, f));
                break;
            }
            // The perturbed start broke a constraint: a smaller perturbation.
            Err(_) => eps *= 0.25,
        }
    }
    let x = match best {
        Some((x, f)) if f < f_start => {
            // Kept if it beats the static design by the goal's measure, on the true maxima.
            let r = pb.achieved(&x, &opts.speeds_hz)?.peak_ratio;
            if goal.beats(&r, &static_ratio) {
                x
            } else {
                x_static
            }
        }
        _ => x_static,
    };
    let f_end = pb.eval(&x)?.f;
    pb.peak0 = peak0;
    finish(&pb, &x, opts, names, iterations, (f_start, f_end))
}

/// A gain schedule's range design settings ([`design_schedule_over_speeds`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduleOptions {
    /// Schedule points, Hz, strictly increasing (at most [`MAX_SCHEDULE_POINTS`]).
    pub points_hz: Vec<f64>,
    /// What the schedule must improve on the constant start gain.
    pub goal: DynamicGoal,
}

/// Most points a jointly designed schedule takes.
pub const MAX_SCHEDULE_POINTS: usize = 32;

/// A jointly designed gain schedule and what it achieves (as [`RangeDesign`]).
#[derive(Debug, Clone)]
pub struct ScheduleDesign {
    /// The schedule (one gain per point, linear between, clamped).
    pub schedule: super::schedule::GainSchedule,
    /// Output pair names (as [`RangeDesign::output_names`]).
    pub output_names: Vec<String>,
    /// Each pair's closed-loop peak over the design speeds / its open-loop peak.
    pub peak_ratio: Vec<f64>,
    /// The same for the constant start gain.
    pub start_peak_ratio: Vec<f64>,
    /// Speed of each of those peaks, Hz.
    pub peak_speed_hz: Vec<f64>,
    /// Disk margin on the design grid (the smallest over the margin speeds).
    pub grid_disk_margin: f64,
    /// Largest steady unbalance voltage over the design speeds, V.
    pub max_voltage_v: f64,
    /// Largest closed-loop Re λ over the design speeds, 1/s.
    pub max_re_per_s: f64,
    /// BFGS iterations.
    pub iterations: usize,
    /// The goal's objective from the constant gain to the result.
    pub objective: (f64, f64),
    /// Whether the schedule beat the constant gain by the goal's measure (otherwise it is the
    /// constant gain at every point).
    pub improved: bool,
}

/// Design a gain schedule over `opts.speeds_hz` jointly: `K(Ω) = Σ_k w_k(Ω) K_k` with the
/// linear, end-clamped weights every analysis interpolates with, all points' gains optimised at
/// once on the static design's objective and constraints (every design speed sees the
/// interpolated gain; gradients by the chain rule through the weights). It starts from the
/// constant gain `start` (e.g. the static range design) at every point, where it achieves
/// exactly what that gain achieves, and keeps its result only if it beats it by the goal's
/// measure: never worse than one constant gain.
pub fn design_schedule_over_speeds(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    opts: &RangeOptions,
    schedule: &ScheduleOptions,
    start: &Mat<f64>,
    progress: &dyn Progress,
) -> Result<ScheduleDesign> {
    opts.validate()?;
    let pts = &schedule.points_hz;
    if pts.len() > MAX_SCHEDULE_POINTS {
        return Err(Error::invalid(
            "schedule points",
            format!("{} points: at most {MAX_SCHEDULE_POINTS}", pts.len()),
        ));
    }
    // Points (finite, ≥ 0, strictly increasing) and start gain as any schedule file's.
    super::controller::check_schedule(&super::schedule::GainSchedule {
        speeds_hz: pts.clone(),
        gains: vec![start.clone(); pts.len()],
    })?;
    super::coupled::check_compatible(rotor, actuator, pair_outputs)?;
    let (mut pb, names) = build(rotor, actuator, pair_outputs, opts, 0)?;
    let p = pb.p_plant;
    if start.nrows() != 2 || start.ncols() != p {
        return Err(Error::invalid(
            "start gain",
            format!("is {}×{}, expected 2×{p}", start.nrows(), start.ncols()),
        ));
    }
    let x1 = pb.to_x(start);
    let nf = x1.len();
    pb.sched = Some(problem::Sched::new(pts, &opts.speeds_hz));
    let x_const: Vec<f64> = (0..pts.len()).flat_map(|_| x1.iter().copied()).collect();
    let peak0 = pb.peak0.clone();
    let const_ratio = pb.achieved(&x_const, &opts.speeds_hz)?.peak_ratio;
    if schedule.goal == DynamicGoal::EveryPair {
        for (p0, r) in pb.peak0.iter_mut().zip(&const_ratio) {
            *p0 *= r.max(1e-9);
        }
    }
    let f_start = pb.eval(&x_const)?.f;
    let (x, iterations) =
        match optimise::bfgs(&pb, x_const.clone(), 1e-3, 2 * opts.max_iterations, 5, progress) {
            Ok(v) => v,
            Err(_) => (x_const.clone(), 0),
        };
    let f_end = pb.eval(&x)?.f;
    let r = pb.achieved(&x, &opts.speeds_hz)?.peak_ratio;
    let improved = f_end < f_start && schedule.goal.beats(&r, &const_ratio);
    let (x, f_end) = if improved { (x, f_end) } else { (x_const, f_start) };
    pb.peak0 = peak0;
    let got = pb.achieved(&x, &opts.speeds_hz)?;
    let gains = (0..pts.len())
        .map(|k| pb.gain(&x[k * nf..(k + 1) * nf]))
        .collect();
    Ok(ScheduleDesign {
        schedule: super::schedule::GainSchedule {
            speeds_hz: pts.clone(),
            gains,
        },
        output_names: names,
        peak_ratio: got.peak_ratio,
        start_peak_ratio: const_ratio,
        peak_speed_hz: got.peak_speed_hz,
        grid_disk_margin: got.grid_disk_margin,
        max_voltage_v: got.max_voltage_v,
        max_re_per_s: pb.max_re(&x)?,
        iterations,
        objective: (f_start, f_end),
        improved,
    })
}

/// ε of the dynamic design's start (x units, [`design_dynamic_over_speeds`]).
const DYNAMIC_START_COUPLING: f64 = 0.02;

#[cfg(test)]
mod tests {
    use super::problem::svd_max_2x2;
    use super::*;
    use num_complex::Complex64;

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
        // n_c = 0 is the static design; n_c = 2 adds the controller's K_yc, K_cy and K_cc
        // (K_cc near w₀ I so the controller's poles sit well inside the left half-plane).
        for nc in [0, 2] {
            let (pb, _) = build(&ex.rotor, &act, &ex.runner, &opts, nc).unwrap();
            let p = pb.p_plant;
            let x: Vec<f64> = pb
                .free
                .iter()
                .enumerate()
                .map(|(q, &(i, j))| {
                    let w = 0.05 * ((q as f64) * 1.7).sin();
                    if i >= 2 && j >= p && i - 2 == j - p {
                        1.0 + w
                    } else {
                        w
                    }
                })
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
                        "n_c {nc}, {name} variable {q} {:?}: exact {exact:e}, differences {fd:e}",
                        pb.free[q]
                    );
                }
            }
        }
        // A three-point schedule (points between, at and outside the design speeds, so that
        // clamped, interior and end weights all occur): the chain rule through the weights,
        // against the same central differences over all 3 × n_f variables.
        let (mut pb, _) = build(&ex.rotor, &act, &ex.runner, &opts, 0).unwrap();
        pb.sched = Some(problem::Sched::new(&[40.0, 120.0, 150.0], &opts.speeds_hz));
        let nx = pb.n_x();
        assert_eq!(nx, 3 * pb.free.len());
        let x: Vec<f64> = (0..nx).map(|q| 0.05 * ((q as f64) * 1.3).sin()).collect();
        let e = pb.eval(&x).unwrap();
        let h = 1e-6;
        let amax = |v: &[f64]| v.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for q in 0..nx {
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
                    "schedule, {name} variable {q}: exact {exact:e}, differences {fd:e}"
                );
            }
        }
    }

    #[test]
    fn schedule_weights_interpolate_as_the_analyses_do() {
        // gain_at of the schedule = interpolate_schedule of its point gains (clamped ends,
        // linear between), at speeds outside, at and between the points. The two evaluate the
        // two-term sum in different orders: rounding ≤ a few ulp of the terms, so 1e-14 of the
        // largest point-gain entry (a wrong weight is off by ≥ 1e-3 of it).
        let act = ActuatorParams::paper_fig6();
        let ex = crate::system::example::default_rotor_two_mode().unwrap();
        let speeds = vec![5.0, 40.0, 77.0, 120.0, 133.0, 150.0, 190.0];
        let opts = RangeOptions {
            speeds_hz: speeds.clone(),
            margin_speeds: 2,
            margin_grid_points: 60,
            ..Default::default()
        };
        let (mut pb, _) = build(&ex.rotor, &act, &ex.runner, &opts, 0).unwrap();
        let pts = [40.0, 120.0, 150.0];
        pb.sched = Some(problem::Sched::new(&pts, &speeds));
        let nf = pb.free.len();
        let x: Vec<f64> = (0..3 * nf).map(|q| 0.05 * ((q as f64) * 0.7).cos()).collect();
        let gains: Vec<Mat<f64>> = (0..3).map(|k| pb.gain(&x[k * nf..(k + 1) * nf])).collect();
        for (s, &hz) in speeds.iter().enumerate() {
            let a = pb.gain_at(&x, s);
            let b = crate::lti::c_code::interpolate_schedule(&pts, &gains, hz);
            for i in 0..a.nrows() {
                for j in 0..a.ncols() {
                    let scale = gains.iter().map(|g| g[(i, j)].abs()).fold(0.0, f64::max);
                    assert!(
                        (a[(i, j)] - b[(i, j)]).abs() <= 1e-14 * scale,
                        "{hz} Hz ({i}, {j}): {} vs {}",
                        a[(i, j)],
                        b[(i, j)]
                    );
                }
            }
        }
    }
}
