//! Run-up through the critical speeds: time simulation of the coupled system (eq. 26) with the
//! rotor speed ramped, unbalance forcing and the static output-feedback controller.
//!
//! Speed `Ω(t) = Ω₀ + Ω̇ t` (linear ramp, Ω̇ may be 0 for a constant-speed run), rotation angle
//! `θ(t) = Ω₀ t + Ω̇ t²/2`, unbalance forcing of an accelerating rotor
//! `h(t) = Re(u (Ω² − iΩ̇) e^{iθ})` (for F = m e Ω²cos θ + m e Ω̇ sin θ in x). The system matrix
//! A(Ω) is tabulated on a speed grid and interpolated linearly (exact when only the gyroscopic
//! term P = D + ΩG depends on speed). The valve voltage is `u_V = sat(−K y)` with an optional
//! limit ±`voltage_limit_v`. The actuator is either the linearised model of eq. 13 (eq. 5 flow
//! law; `nonlinear: None`) or, with `nonlinear: Some(..)`, the nonlinear valve and chambers of
//! [`crate::actuator::nonlinear`]: spool command clipped at ±U_N, the √ law of the four-way
//! valve (eq. 2–4) and both chamber pressures bounded between the cavitation floor and the
//! supply. The nonlinear run-up keeps the coupled state z of eq. 25 (ΔP_V per axis) and adds the
//! common-mode pressure p_A + p_B per axis; the chamber rows of A are replaced by
//! [`NonlinearActuator::chamber_rates`] with the bearing velocity J_L q̇ from the rotor.
//!
//! Integration by the stiff solver of [`crate::sim`] (BDF with error control) with the
//! Jacobian–vector product A_cl(Ω) v supplied. The envelope of the runner orbit radius per
//! revolution is compared with the steady response major semi-axis at the same speed.

use super::controller::Controller;
use super::coupled::{CoupledSystem, Measured, OutputRow};
use super::dynamic::DynamicController;
use super::response::{ellipse_major, unbalance_response};
use crate::actuator::nonlinear::{NonlinearActuator, NonlinearParams};
use crate::actuator::ActuatorParams;
use crate::error::{require_non_negative, require_positive, Error, Result};
use crate::progress::Progress;
use crate::rotor::RotorModel;
use crate::sim::ode::{OdeSystem, SimOptions};
use faer::Mat;
use num_complex::Complex64;

const TAU: f64 = 2.0 * std::f64::consts::PI;

use crate::limits::{MAX_REVOLUTIONS, MAX_SAMPLES, MAX_SPEED_HZ};

/// Most samples per revolution (the forcing is a sinusoid of the rotation: 16 resolve it).
pub const MAX_SAMPLES_PER_REV: usize = 10_000;

/// Lowest top speed of a run-up, Hz (below, a revolution takes longer than 1000 s).
pub const MIN_TOP_SPEED_HZ: f64 = 1e-3;

/// Settings of a run-up.
#[derive(Debug, Clone, PartialEq)]
pub struct RunUpSpec {
    /// Start speed, Hz.
    pub start_hz: f64,
    /// End speed, Hz (equal to `start_hz` for a constant-speed run).
    pub end_hz: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Samples per revolution at the highest speed.
    pub samples_per_rev: usize,
    /// Valve voltage limit ±U, V (`None`: unlimited, linear).
    pub voltage_limit_v: Option<f64>,
    /// Relative tolerance of the integration.
    pub rtol: f64,
    /// `Some`: the nonlinear valve and chambers with these parameters; `None`: eq. 13.
    pub nonlinear: Option<NonlinearParams>,
}

impl RunUpSpec {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        require_non_negative("start_hz", self.start_hz)?;
        require_non_negative("end_hz", self.end_hz)?;
        require_positive("duration_s", self.duration_s)?;
        require_positive("rtol", self.rtol)?;
        if let Some(u) = self.voltage_limit_v {
            require_positive("voltage_limit_v", u)?;
        }
        if let Some(nl) = &self.nonlinear {
            nl.validate()?;
        }
        crate::limits::check_count("samples_per_rev", self.samples_per_rev, 4, MAX_SAMPLES_PER_REV)?;
        for (field, v) in [("start_hz", self.start_hz), ("end_hz", self.end_hz)] {
            if v > MAX_SPEED_HZ {
                return Err(Error::out_of_range(
                    field,
                    v,
                    format!("must be 0…{} Hz", crate::error::fmt_value(MAX_SPEED_HZ)),
                ));
            }
        }
        let hi = self.start_hz.max(self.end_hz);
        if hi < MIN_TOP_SPEED_HZ {
            return Err(Error::out_of_range(
                "end_hz",
                hi,
                format!(
                    "the rotor does not turn: the higher of start_hz and end_hz must be at least {MIN_TOP_SPEED_HZ} Hz"
                ),
            ));
        }
        let revolutions = self.duration_s * hi;
        if revolutions > MAX_REVOLUTIONS {
            return Err(Error::out_of_range(
                "duration_s",
                self.duration_s,
                format!(
                    "{} revolutions at {} Hz; at most {} revolutions (duration_s ≤ {} s at this speed)",
                    crate::error::fmt_value(revolutions),
                    crate::error::fmt_value(hi),
                    crate::error::fmt_value(MAX_REVOLUTIONS),
                    crate::error::fmt_value(MAX_REVOLUTIONS / hi)
                ),
            ));
        }
        let samples = self.samples();
        if samples > MAX_SAMPLES as f64 {
            return Err(Error::invalid(
                "samples_per_rev",
                format!(
                    "{} samples over the run ({} per revolution × {} revolutions); at most {}",
                    crate::error::fmt_value(samples),
                    self.samples_per_rev,
                    crate::error::fmt_value(revolutions),
                    crate::error::fmt_value(MAX_SAMPLES as f64)
                ),
            ));
        }
        Ok(())
    }

    /// Number of output samples (the last one at `duration_s`).
    fn samples(&self) -> f64 {
        (self.duration_s * self.start_hz.max(self.end_hz) * self.samples_per_rev as f64)
            .ceil()
            .max(2.0)
            + 1.0
    }

    /// Speeds of the A(Ω) table: one per 2 Hz over the run's speed range.
    fn grid_len(&self) -> usize {
        let (lo, hi) = (self.start_hz.min(self.end_hz), self.start_hz.max(self.end_hz));
        if hi > lo {
            ((hi - lo) / 2.0).ceil() as usize + 1
        } else {
            1
        }
    }

    /// Speed at time t, rad/s.
    pub fn speed_rad_s(&self, t: f64) -> f64 {
        TAU * (self.start_hz + (self.end_hz - self.start_hz) * t / self.duration_s)
    }

    fn accel_rad_s2(&self) -> f64 {
        TAU * (self.end_hz - self.start_hz) / self.duration_s
    }

    fn angle_rad(&self, t: f64) -> f64 {
        TAU * self.start_hz * t + 0.5 * self.accel_rad_s2() * t * t
    }
}

/// Result of a run-up.
#[derive(Debug, Clone)]
pub struct RunUp {
    /// Sample times, s.
    pub t_s: Vec<f64>,
    /// Speed at each sample, Hz.
    pub speed_hz: Vec<f64>,
    /// Outputs at each sample (measured, then extra), in the order of `output_names`.
    pub outputs: Vec<Vec<f64>>,
    /// Output names.
    pub output_names: Vec<String>,
    /// Valve voltages [U_Vx, U_Vy] at each sample, V.
    pub voltage: Vec<[f64; 2]>,
    /// Accepted solver steps.
    pub steps: usize,
}

/// One sample of a streamed run-up ([`run_up_streaming`]).
#[derive(Debug, Clone, Copy)]
pub struct RunUpSample<'a> {
    /// Time, s.
    pub t_s: f64,
    /// Speed, Hz.
    pub speed_hz: f64,
    /// Outputs, in the order of `output_names`.
    pub outputs: &'a [f64],
    /// Output names (the same at every sample).
    pub output_names: &'a [String],
    /// Valve voltages [U_Vx, U_Vy], V.
    pub voltage: [f64; 2],
}

/// What a streamed run-up reports besides its samples.
#[derive(Debug, Clone)]
pub struct RunUpSummary {
    /// Output names.
    pub output_names: Vec<String>,
    /// Samples handed to the sink.
    pub samples: usize,
    /// Accepted solver steps.
    pub steps: usize,
}

struct RunUpOde {
    /// Closed-loop A(Ω) tables (without saturation: A − B K C) and the open-loop A.
    speeds: Vec<f64>,
    a_open: Vec<Mat<f64>>,
    b: Mat<f64>,
    cy: Mat<f64>,
    /// Gain schedule `(points Hz, gains)`, interpolated at the current speed; one point for a
    /// constant gain.
    gain: Option<(Vec<f64>, Vec<Mat<f64>>)>,
    /// A dynamic controller, whose state follows the plant's in the ODE state.
    dynamic: Option<DynamicController>,
    /// Plant states (the coupled z of eq. 25).
    n_plant: usize,
    b_force: Mat<f64>,
    unbalance: Vec<Complex64>,
    spec: RunUpSpec,
    names: Vec<String>,
    /// Voltage clip ±V: the user's limit and, for the nonlinear valve, U_N.
    clip_v: Option<f64>,
}

impl RunUpOde {
    fn a_at(&self, omega: f64, x: &[f64], out: &mut [f64]) {
        // Linear interpolation between the tabulated A(Ω) (held constant outside).
        let s = &self.speeds;
        let k = s.partition_point(|&v| v <= omega).clamp(1, s.len().max(2) - 1);
        let (i0, i1, w) = if s.len() == 1 {
            (0, 0, 0.0)
        } else {
            let w = ((omega - s[k - 1]) / (s[k] - s[k - 1])).clamp(0.0, 1.0);
            (k - 1, k, w)
        };
        let n = x.len();
        for (r, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for c in 0..n {
                let a = (1.0 - w) * self.a_open[i0][(r, c)] + w * self.a_open[i1][(r, c)];
                acc += a * x[c];
            }
            *o = acc;
        }
    }

    /// The gain at speed Ω (rad/s).
    fn gain_at(&self, omega: f64) -> Option<Mat<f64>> {
        self.gain
            .as_ref()
            .map(|(p, g)| crate::lti::c_code::interpolate_schedule(p, g, omega / TAU))
    }

    /// The measured outputs y = C_y z of the state `[z; x_c]`.
    fn measured(&self, x: &[f64]) -> [f64; Measured::COUNT] {
        let mut y = [0.0; Measured::COUNT];
        for (m, ym) in y.iter_mut().enumerate() {
            *ym = (0..self.n_plant).map(|c| self.cy[(m, c)] * x[c]).sum();
        }
        y
    }

    /// The unsaturated controller output at speed Ω for the state `[z; x_c]` (zero in open loop).
    fn command(&self, omega: f64, x: &[f64]) -> [f64; 2] {
        let mut u = [0.0; 2];
        let y = self.measured(x);
        if let Some(k) = &self.gain_at(omega) {
            for (r, ur) in u.iter_mut().enumerate() {
                *ur = -(0..Measured::COUNT).map(|m| k[(r, m)] * y[m]).sum::<f64>();
            }
        } else if let Some(d) = &self.dynamic {
            let xc = &x[self.n_plant..];
            for (r, ur) in u.iter_mut().enumerate() {
                *ur = (0..xc.len()).map(|j| d.sys.c[(r, j)] * xc[j]).sum::<f64>()
                    + (0..Measured::COUNT).map(|m| d.sys.d[(r, m)] * y[m]).sum::<f64>();
            }
        }
        u
    }

    /// The valve voltages: the command clipped at the voltage limit.
    fn voltage(&self, omega: f64, x: &[f64]) -> [f64; 2] {
        self.command(omega, x).map(|v| match self.clip_v {
            Some(l) => v.clamp(-l, l),
            None => v,
        })
    }

    /// `ẋ_c = A_k x_c + B_k y` of a dynamic controller into `out` (controller rows).
    fn controller_rates(&self, x: &[f64], out: &mut [f64]) {
        if let Some(d) = &self.dynamic {
            let y = self.measured(x);
            let xc = &x[self.n_plant..];
            for (r, o) in out.iter_mut().enumerate() {
                *o = (0..xc.len()).map(|j| d.sys.a[(r, j)] * xc[j]).sum::<f64>()
                    + (0..Measured::COUNT).map(|m| d.sys.b[(r, m)] * y[m]).sum::<f64>();
            }
        }
    }
}

impl OdeSystem for RunUpOde {
    fn dim(&self) -> usize {
        self.n_plant + self.dynamic.as_ref().map_or(0, |d| d.n_states())
    }

    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let omega = self.spec.speed_rad_s(t);
        let np = self.n_plant;
        self.controller_rates(x, &mut dxdt[np..]);
        let u = self.voltage(omega, x);
        let dxdt = &mut dxdt[..np];
        self.a_at(omega, &x[..np], dxdt);
        let th = self.spec.angle_rad(t);
        let factor =
            Complex64::new(omega * omega, -self.spec.accel_rad_s2()) * Complex64::from_polar(1.0, th);
        let h: Vec<f64> = self.unbalance.iter().map(|ui| (ui * factor).re).collect();
        for (r, d) in dxdt.iter_mut().enumerate() {
            *d += self.b[(r, 0)] * u[0] + self.b[(r, 1)] * u[1];
            for (c, hc) in h.iter().enumerate() {
                *d += self.b_force[(r, c)] * hc;
            }
        }
    }

    fn jac_vec(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        let _ = x;
        let omega = self.spec.speed_rad_s(t);
        let np = self.n_plant;
        // The controller is linear: its rows and the command are those of v (the unsaturated
        // loop; exact inside the voltage limit).
        self.controller_rates(v, &mut out[np..]);
        let u = self.command(omega, v);
        let out = &mut out[..np];
        self.a_at(omega, &v[..np], out);
        for (r, ur) in u.iter().enumerate() {
            for (i, o) in out.iter_mut().enumerate() {
                *o += self.b[(i, r)] * ur;
            }
        }
        true
    }

    fn state_names(&self) -> Vec<String> {
        let mut n = self.names.clone();
        n.extend((0..self.dim() - self.n_plant).map(|i| format!("xc{i}")));
        n
    }
}

/// The run-up with the nonlinear valve and chambers: state `[z, p_Σx, p_Σy]` (module docs).
struct NonlinearRunUpOde<'a> {
    lin: &'a RunUpOde,
    f: usize,
    chambers: NonlinearActuator<'a>,
}

impl OdeSystem for NonlinearRunUpOde<'_> {
    fn dim(&self) -> usize {
        self.lin.dim() + 2
    }

    fn rhs(&self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let n = self.lin.dim();
        let (z, p_sum) = x.split_at(n);
        let (dz, dp_sum) = dxdt.split_at_mut(n);
        self.lin.rhs(t, z, dz);
        let layout = super::coupled::StateLayout { f: self.f };
        let k_v = self.chambers.params.k_v_m3_per_v_s;
        for axis in 0..2 {
            // Spool position in volts: Q_V = K_v y (eq. 1).
            let y_v = z[layout.q_v() + axis] / k_v;
            // Bearing velocity ẋ_L / ẏ_L: measured outputs 2 and 3.
            let v: f64 = (0..self.lin.n_plant)
                .map(|c| self.lin.cy[(2 + axis, c)] * z[c])
                .sum();
            let dp = z[layout.dp() + axis];
            let (pa, pb) = (0.5 * (p_sum[axis] + dp), 0.5 * (p_sum[axis] - dp));
            let (dpa, dpb, _) = self.chambers.chamber_rates(pa, pb, y_v, v);
            dz[layout.dp() + axis] = dpa - dpb;
            dp_sum[axis] = dpa + dpb;
        }
    }

    fn state_names(&self) -> Vec<String> {
        let mut n = self.lin.state_names();
        n.extend(["p_sum_x_pa".to_string(), "p_sum_y_pa".to_string()]);
        n
    }
}

/// Simulate a run-up (module docs) and keep every sample. `extra` outputs are recorded beside
/// the measured ones. `progress` receives one increment per sample. For long runs use
/// [`run_up_streaming`], which holds no samples.
pub fn run_up(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
) -> Result<RunUp> {
    let c = gain.map(|k| Controller::gain(k.clone())).transpose()?;
    run_up_with(rotor, actuator, c.as_ref(), extra, spec, progress)
}

/// [`run_up`] with a gain schedule over speed ([`super::schedule`]): the valve voltage is
/// `sat(−K(Ω(t)) y)` with K interpolated at the current speed.
pub fn run_up_scheduled(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    schedule: Option<&super::schedule::GainSchedule>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
) -> Result<RunUp> {
    let c = schedule.map(|s| Controller::schedule(s.clone())).transpose()?;
    run_up_with(rotor, actuator, c.as_ref(), extra, spec, progress)
}

/// [`run_up`] with any controller ([`run_up_streaming_with`]), every sample kept.
pub fn run_up_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
) -> Result<RunUp> {
    spec.validate()?;
    // The kept samples: time, speed, outputs, voltages (~8 bytes each, outputs ~10).
    crate::limits::check_memory(
        "run-up samples",
        spec.samples() * 8.0 * (4.0 + 10.0 + extra.len() as f64),
        "shorten duration_s or lower samples_per_rev, or stream the run (run_up_streaming)",
    )?;
    let mut run = RunUp {
        t_s: Vec::new(),
        speed_hz: Vec::new(),
        outputs: Vec::new(),
        output_names: Vec::new(),
        voltage: Vec::new(),
        steps: 0,
    };
    let summary = run_up_streaming_with(rotor, actuator, controller, extra, spec, progress, &mut |s| {
        run.t_s.push(s.t_s);
        run.speed_hz.push(s.speed_hz);
        run.outputs.push(s.outputs.to_vec());
        run.voltage.push(s.voltage);
        Ok(())
    })?;
    run.output_names = summary.output_names;
    run.steps = summary.steps;
    Ok(run)
}

/// Simulate a run-up (module docs), handing each sample to `sink` as soon as it is computed:
/// memory does not grow with the duration. An error from `sink` (a full disk) stops the run.
pub fn run_up_streaming(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
    sink: &mut dyn FnMut(&RunUpSample) -> Result<()>,
) -> Result<RunUpSummary> {
    let c = gain.map(|k| Controller::gain(k.clone())).transpose()?;
    run_up_streaming_with(rotor, actuator, c.as_ref(), extra, spec, progress, sink)
}

/// [`run_up_streaming`] with a gain schedule over speed (see [`run_up_scheduled`]).
pub fn run_up_streaming_scheduled(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    schedule: Option<&super::schedule::GainSchedule>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
    sink: &mut dyn FnMut(&RunUpSample) -> Result<()>,
) -> Result<RunUpSummary> {
    spec.validate()?;
    let c = schedule.map(|s| Controller::schedule(s.clone())).transpose()?;
    run_up_streaming_with(rotor, actuator, c.as_ref(), extra, spec, progress, sink)
}

/// [`run_up_streaming`] with any controller ([`super::controller`]): a static gain, a schedule
/// (gain interpolated at the current speed) or a dynamic controller, whose state is integrated
/// with the plant's (`ẋ_c = A_k x_c + B_k y`, `u = sat(C_k x_c + D_k y)`, x_c(0) = 0).
pub fn run_up_streaming_with(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    extra: &[OutputRow],
    spec: &RunUpSpec,
    progress: &dyn Progress,
    sink: &mut dyn FnMut(&RunUpSample) -> Result<()>,
) -> Result<RunUpSummary> {
    spec.validate()?;
    let (gain, dynamic) = match controller {
        None => (None, None),
        Some(Controller::Static(k)) => {
            super::coupled::check_gain_shape(k)?;
            (Some((vec![0.0], vec![k.clone()])), None)
        }
        Some(Controller::Scheduled(s)) => {
            super::controller::check_schedule(s)?;
            (Some((s.speeds_hz.clone(), s.gains.clone())), None)
        }
        Some(Controller::Dynamic(d)) => (None, Some(d.as_ref().clone())),
    };
    let (lo, hi) = (spec.start_hz.min(spec.end_hz), spec.start_hz.max(spec.end_hz));
    let n_grid = spec.grid_len();
    // The A(Ω) table: one dense n × n matrix per grid speed (n = 2f + 6 coupled states).
    let n_states = 2 * rotor.n_dof() + 6;
    crate::limits::check_memory(
        "run-up speed table",
        crate::limits::dense_matrices_bytes(n_states, n_grid + 4),
        "narrow the speed range or use a smaller rotor model",
    )?;
    let speeds: Vec<f64> = (0..n_grid)
        .map(|i| TAU * (lo + (hi - lo) * i as f64 / (n_grid.max(2) - 1) as f64))
        .collect();
    // Keep only A(Ω) of each grid speed, and the first and last systems whole.
    let mut a_open = Vec::with_capacity(n_grid);
    let (mut first, mut last) = (None, None);
    for (i, &w) in speeds.iter().enumerate() {
        let cs = CoupledSystem::new(rotor, actuator, crate::units::RadPerS(w), extra)?;
        a_open.push(cs.plant.a.clone());
        if i == 0 {
            first = Some(cs);
        } else if i + 1 == n_grid {
            last = Some(cs);
        }
    }
    let first = first.ok_or_else(|| Error::invalid("run-up", "empty speed table"))?;
    let first = &first;
    let n = first.layout.n();
    let ode = RunUpOde {
        speeds: speeds.clone(),
        a_open,
        b: first.plant.b.clone(),
        cy: first.plant.c.subrows(0, Measured::COUNT).to_owned(),
        gain,
        dynamic,
        n_plant: first.layout.n(),
        b_force: first.b_force.clone(),
        unbalance: rotor.unbalance().to_vec(),
        spec: spec.clone(),
        names: first.plant.state_names.clone(),
        clip_v: match (spec.voltage_limit_v, &spec.nonlinear) {
            (Some(l), Some(nl)) => Some(l.min(nl.nominal_voltage_v)),
            (Some(l), None) => Some(l),
            (None, Some(nl)) => Some(nl.nominal_voltage_v),
            (None, None) => None,
        },
    };
    // Absolute tolerances from the steady response at the highest speed (each state's scale).
    let cs_hi = last.as_ref().unwrap_or(first);
    let frozen_hi = controller.map(|c| c.frozen_at(hi));
    let atol: Vec<f64> = state_scales(cs_hi, frozen_hi.as_ref(), rotor.unbalance())?
        .iter()
        .map(|s| s * spec.rtol)
        .collect();
    let mut opts = SimOptions::new(spec.rtol, atol);
    let n_samples = spec.samples() as usize;
    // At most 1/8 revolution per step (the forcing is periodic).
    opts.max_step_s = Some(0.125 / hi);
    opts.max_steps = 200 * n_samples + 100_000;
    let duration = spec.duration_s;
    let times = move |i: usize| duration * i as f64 / (n_samples - 1) as f64;
    let c = first.plant.c.clone();
    let n_ode = ode.dim();
    let output_names = first.plant.output_names.clone();
    let mut y = vec![0.0; c.nrows()];
    let mut count = 0usize;
    let mut emit = |t: f64, z: &[f64]| -> Result<()> {
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = (0..n).map(|j| c[(r, j)] * z[j]).sum();
        }
        count += 1;
        sink(&RunUpSample {
            t_s: t,
            speed_hz: spec.speed_rad_s(t) / TAU,
            outputs: &y,
            output_names: &output_names,
            voltage: ode.voltage(spec.speed_rad_s(t), &z[..n_ode]),
        })
    };
    let stats = match &spec.nonlinear {
        None => crate::sim::ode::integrate_streaming(
            &ode,
            &vec![0.0; n_ode],
            &times,
            n_samples,
            &opts,
            progress,
            &mut emit,
        )?,
        Some(nl) => {
            let still = crate::sim::signal::Signal::Step { amplitude: 0.0 };
            let chambers = NonlinearActuator::new(*actuator, *nl, &still)?;
            // The common-mode pressures get the tolerance of the pressure differences.
            let dp_tol = opts.atol[first.layout.dp()].max(opts.atol[first.layout.dp() + 1]);
            opts.atol.extend([dp_tol, dp_tol]);
            let ode_nl = NonlinearRunUpOde {
                lin: &ode,
                f: first.layout.f,
                chambers,
            };
            crate::sim::ode::integrate_streaming(
                &ode_nl,
                &vec![0.0; n_ode + 2],
                &times,
                n_samples,
                &opts,
                progress,
                &mut emit,
            )?
        }
    };
    Ok(RunUpSummary {
        output_names: first.plant.output_names.clone(),
        samples: count,
        steps: stats.steps,
    })
}

/// Magnitude of every state in the steady unbalance response at `cs.speed_rad_s`, floored per
/// block of z (q, Q_V, q̇, Q̇_V, ΔP_V) at 1e-5 of the block's largest: the scales of the absolute
/// tolerances.
fn state_scales(
    cs: &CoupledSystem,
    controller: Option<&super::controller::Frozen>,
    u: &[Complex64],
) -> Result<Vec<f64>> {
    let (a, _) = super::controller::closed_loop_parts(cs, controller)?;
    let (n, f, nt) = (cs.layout.n(), cs.layout.f, a.nrows());
    let omega = cs.speed_rad_s;
    let bu = Mat::from_fn(nt, 2, |i, j| {
        if i >= n {
            return 0.0;
        }
        (0..f)
            .map(|c| cs.b_force[(i, c)] * if j == 0 { u[c].re } else { u[c].im })
            .sum::<f64>()
            * omega
            * omega
    });
    let g = super::response::balanced_response(&a, &bu, &Mat::<f64>::identity(nt, nt), omega)?;
    let mag: Vec<f64> = (0..nt)
        .map(|i| (g[(i, 0)] + Complex64::new(0.0, 1.0) * g[(i, 1)]).norm())
        .collect();
    let l = cs.layout;
    // The plant's blocks, then the controller's state as one block.
    let blocks = [
        (l.q(), f),
        (l.q_v(), 2),
        (l.qd(), f),
        (l.qd_v(), 2),
        (l.dp(), 2),
        (n, nt - n),
    ];
    let mut out = mag.clone();
    for (start, len) in blocks {
        let m = mag[start..start + len].iter().copied().fold(0.0, f64::max);
        // A block the forcing does not reach (the valve states of an open loop stay exactly
        // 0) gets scale 1: any positive tolerance works there, while a denormal one makes the
        // Newton convergence test fail at t = 0.
        let floor = if m > 0.0 { 1e-5 * m } else { 1.0 };
        for o in &mut out[start..start + len] {
            *o = o.max(floor);
        }
    }
    Ok(out)
}

/// Envelope of the orbit radius `√(x² + y²)` of the output pair (`ix`, `iy`) per revolution:
/// (mean speed in Hz, maximum radius) for each complete revolution.
pub fn envelope_per_rev(run: &RunUp, ix: usize, iy: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut angle = 0.0;
    let mut start = 0;
    let mut peak: f64 = 0.0;
    for k in 0..run.t_s.len() {
        let r = run.outputs[k][ix].hypot(run.outputs[k][iy]);
        peak = peak.max(r);
        if k > 0 {
            angle += 0.5 * (run.speed_hz[k] + run.speed_hz[k - 1]) * (run.t_s[k] - run.t_s[k - 1]);
        }
        if angle >= 1.0 {
            let mean = run.speed_hz[start..=k].iter().sum::<f64>() / (k - start + 1) as f64;
            out.push((mean, peak));
            angle -= 1.0;
            start = k;
            peak = 0.0;
        }
    }
    out
}

/// The steady major semi-axis of the output pair (`ix`, `iy`) at each speed (Hz), for comparing
/// with [`envelope_per_rev`].
pub fn steady_major(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    extra: &[OutputRow],
    speeds_hz: &[f64],
    ix: usize,
    iy: usize,
) -> Result<Vec<f64>> {
    let r = unbalance_response(
        rotor,
        actuator,
        gain,
        extra,
        speeds_hz,
        &crate::progress::NoProgress,
    )?;
    Ok(r.outputs.iter().map(|o| ellipse_major(o[ix], o[iy])).collect())
}
