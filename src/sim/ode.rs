//! Error-controlled stiff integration of `ẋ = f(t, x)` on top of diffsol 0.19.
//!
//! [`integrate`] takes any [`OdeSystem`] (dimension, right-hand side, optionally the action of
//! the Jacobian), an initial state at `t_out[0]` and the sample times at which the state is
//! wanted; it returns a [`Trajectory`]. Steps are chosen by the solver's local error control
//! (`rtol`, `atol` per state, weighted RMS norm as in ode15s / CVODE); the samples come from the
//! solver's dense output (the BDF interpolating polynomial), so the step size is not tied to the
//! sample rate. A failed step (error test or Newton failures beyond the limits, step-count
//! limit, a non-finite state) is returned as [`Error::Numerical`] naming the time reached —
//! never a panic and never a trace with NaN in it.
//!
//! Without an analytic Jacobian the Jacobian–vector product is a forward difference with the
//! step `√ε · max(|x_j|, atol_j/rtol)` per state, i.e. scaled to each state's own magnitude
//! (pressures in Pa and displacements in m differ by 12 orders of magnitude here).

pub use crate::ode::OdeSystem;

use crate::error::{Error, Result};
use crate::progress::Progress;
use diffsol::{
    FaerLU, FaerMat, FaerVec, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Vector,
};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Variable-order (1–5) BDF/NDF (Shampine & Reichelt 1997, as ode15s): the default for stiff
    /// problems.
    #[default]
    Bdf,
    /// ESDIRK3(4), L-stable singly diagonally implicit Runge–Kutta (Jørgensen et al. 2018).
    Esdirk34,
    /// TR-BDF2 (Hosea & Shampine 1996), second order, L-stable.
    TrBdf2,
}

/// Tolerances and limits of one integration.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Relative tolerance of the local error test.
    pub rtol: f64,
    /// Absolute tolerance per state (length n), in the unit of each state.
    pub atol: Vec<f64>,
    /// Largest step allowed, s; `None` lets the error control decide alone. Set it when the input
    /// has short features (noise, measured samples) the error test could step over.
    pub max_step_s: Option<f64>,
    /// Limit on the number of accepted steps (an error when reached).
    pub max_steps: usize,
    /// Integration method.
    pub method: Method,
}

impl SimOptions {
    /// Options with relative tolerance `rtol` and absolute tolerances `atol` (one per state).
    pub fn new(rtol: f64, atol: Vec<f64>) -> Self {
        SimOptions {
            rtol,
            atol,
            max_step_s: None,
            max_steps: 10_000_000,
            method: Method::Bdf,
        }
    }

    /// Check the options against a system of dimension `n`.
    pub fn validate(&self, n: usize) -> Result<()> {
        crate::error::require_in_range("rtol", self.rtol, 0.0, 0.1)?;
        if self.rtol < 1e-14 {
            return Err(Error::out_of_range(
                "rtol",
                self.rtol,
                "must be in [1e-14, 0.1] (below 1e-14 round-off dominates)",
            ));
        }
        if self.atol.len() != n {
            return Err(Error::invalid(
                "atol",
                format!("{} absolute tolerances for {n} states", self.atol.len()),
            ));
        }
        for a in &self.atol {
            crate::error::require_positive("atol", *a)?;
        }
        if let Some(h) = self.max_step_s {
            crate::error::require_positive("max_step_s", h)?;
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("max_steps", "must be at least 1"));
        }
        Ok(())
    }
}

/// Work done by the solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SimStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the local error test.
    pub rejected_steps: usize,
    /// Newton iterations in total.
    pub newton_iterations: usize,
    /// Newton convergence failures (each followed by a smaller step).
    pub newton_failures: usize,
}

/// States sampled at the requested times.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times, s (as requested).
    pub t_s: Vec<f64>,
    /// `states[k]` is the state at `t_s[k]`.
    pub states: Vec<Vec<f64>>,
    /// Names of the states with units.
    pub state_names: Vec<String>,
    /// Solver statistics.
    pub stats: SimStats,
}

impl Trajectory {
    /// Time history of state `i`.
    pub fn state(&self, i: usize) -> Vec<f64> {
        self.states.iter().map(|x| x[i]).collect()
    }
}

/// Check that sample times are finite and non-decreasing, with at least two distinct values.
pub fn check_sample_times(t_out: &[f64]) -> Result<()> {
    if t_out.len() < 2 {
        return Err(Error::invalid("sample times", "need at least two sample times"));
    }
    for (k, w) in t_out.windows(2).enumerate() {
        if !w[0].is_finite() || !w[1].is_finite() || w[1] < w[0] {
            return Err(Error::invalid(
                "sample times",
                format!(
                    "must be finite and non-decreasing: t[{k}] = {}, t[{}] = {}",
                    w[0],
                    k + 1,
                    w[1]
                ),
            ));
        }
    }
    if t_out[t_out.len() - 1] <= t_out[0] {
        return Err(Error::invalid(
            "sample times",
            "last sample time must be after the first",
        ));
    }
    Ok(())
}

/// Integrate `sys` from `x0` at `t_out[0]` and return the states at every time in `t_out`.
///
/// `progress` receives one increment per sample written.
pub fn integrate(
    sys: &impl OdeSystem,
    x0: &[f64],
    t_out: &[f64],
    opts: &SimOptions,
    progress: &dyn Progress,
) -> Result<Trajectory> {
    check_sample_times(t_out)?;
    let names = sys.state_names();
    let mut states = Vec::with_capacity(t_out.len());
    let stats = integrate_streaming(
        sys,
        x0,
        &|k| t_out[k],
        t_out.len(),
        opts,
        progress,
        &mut |_t, x| {
            states.push(x.to_vec());
            Ok(())
        },
    )?;
    Ok(Trajectory {
        t_s: t_out.to_vec(),
        states,
        state_names: names,
        stats,
    })
}

/// As [`integrate`], with the sample times given as a function `times(k)`, k < `n_times`
/// (finite, non-decreasing, checked as they are used), and each sample handed to `sink(t, x)`
/// as soon as it is computed instead of being kept: memory does not grow with the number of
/// samples (an hour-long run-up streams to disk). An error from `sink` stops the integration.
pub fn integrate_streaming(
    sys: &impl OdeSystem,
    x0: &[f64],
    times: &dyn Fn(usize) -> f64,
    n_times: usize,
    opts: &SimOptions,
    progress: &dyn Progress,
    sink: &mut dyn FnMut(f64, &[f64]) -> Result<()>,
) -> Result<SimStats> {
    let n = sys.dim();
    if x0.len() != n {
        return Err(Error::invalid(
            "initial state",
            format!("{} values for {n} states", x0.len()),
        ));
    }
    if let Some((i, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::invalid(
            "initial state",
            format!("x0[{i}] = {v} is not finite"),
        ));
    }
    opts.validate(n)?;
    if n_times < 2 {
        return Err(Error::invalid("sample times", "need at least two sample times"));
    }
    let (t0, t_last) = (times(0), times(n_times - 1));
    if !(t0.is_finite() && t_last.is_finite() && t_last > t0) {
        return Err(Error::invalid(
            "sample times",
            format!("must be finite with the last after the first: t[0] = {t0}, t[last] = {t_last}"),
        ));
    }
    let fd_scale: Vec<f64> = opts.atol.iter().map(|a| a / opts.rtol).collect();
    let x0v = x0.to_vec();
    let build_err = |e: diffsol::DiffsolError| Error::numerical("ODE set-up", e.to_string());
    let mut problem = OdeBuilder::<FaerMat<f64>>::new()
        .t0(t0)
        .rtol(opts.rtol)
        .atol(opts.atol.iter().copied())
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| sys.rhs(t, x, y),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                if !sys.jac_vec(t, x, v, y) {
                    fd_jac_vec(sys, t, x, v, y, &fd_scale);
                }
            },
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0v),
            n,
        )
        .build()
        .map_err(build_err)?;
    problem.ode_options.max_number_timesteps = opts.max_steps;
    // One driver for every method; the solver types differ, hence the macro.
    macro_rules! run {
        ($solver:expr) => {
            drive(
                $solver.map_err(build_err)?,
                n,
                times,
                n_times,
                opts,
                progress,
                sink,
            )?
        };
    }
    let stats = match opts.method {
        Method::Bdf => run!(problem.bdf::<FaerLU<f64>>()),
        Method::Esdirk34 => run!(problem.esdirk34::<FaerLU<f64>>()),
        Method::TrBdf2 => run!(problem.tr_bdf2::<FaerLU<f64>>()),
    };
    Ok(stats)
}

/// Forward-difference Jacobian–vector product with a step scaled to the states touched by `v`.
fn fd_jac_vec(sys: &impl OdeSystem, t: f64, x: &[f64], v: &[f64], out: &mut [f64], scale: &[f64]) {
    let n = x.len();
    let vmax = v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    if vmax == 0.0 {
        out.fill(0.0);
        return;
    }
    // Smallest state magnitude among the directions in v: the step must be small for each of them.
    let mut mag = f64::INFINITY;
    for j in 0..n {
        if v[j] != 0.0 {
            mag = mag.min(x[j].abs().max(scale[j]) / v[j].abs());
        }
    }
    let h = f64::EPSILON.sqrt() * mag;
    let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + h * b).collect();
    let mut f0 = vec![0.0; n];
    sys.rhs(t, x, &mut f0);
    sys.rhs(t, &xp, out);
    for (o, f) in out.iter_mut().zip(&f0) {
        *o = (*o - f) / h;
    }
}

/// Step the solver to the last sample time, writing the dense output at every sample.
fn drive<'a, Eqn, S>(
    mut solver: S,
    n: usize,
    times: &dyn Fn(usize) -> f64,
    n_times: usize,
    opts: &SimOptions,
    progress: &dyn Progress,
    sink: &mut dyn FnMut(f64, &[f64]) -> Result<()>,
) -> Result<SimStats>
where
    Eqn: OdeEquations<T = f64, V = FaerVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let t0 = times(0);
    let t_end = times(n_times - 1);
    let fail = |t: f64, msg: String| {
        Error::numerical("ODE integration", format!("step failed at t = {t:e} s: {msg}"))
    };
    let next_stop = |t: f64| match opts.max_step_s {
        Some(h) => (t + h).min(t_end),
        None => t_end,
    };
    let mut stop = next_stop(t0);
    solver.set_stop_time(stop).map_err(|e| fail(t0, e.to_string()))?;
    let x0: Vec<f64> = solver.state().y.clone_as_vec();
    let mut k = 0;
    while k < n_times && times(k) <= t0 {
        sink(times(k), &x0)?;
        k += 1;
    }
    let mut row = vec![0.0; n];
    let mut t_prev = t0;
    progress.inc(k as u64);
    let mut buf = FaerVec::<f64>::zeros(n, *solver.state().y.context());
    while k < n_times {
        let reason = solver.step().map_err(|e| fail(solver.state().t, e.to_string()))?;
        let t_cur = solver.state().t;
        if let Some(i) = (0..n).find(|&i| !solver.state().y[i].is_finite()) {
            return Err(fail(t_cur, format!("state {i} is not finite")));
        }
        // A step can land on the stop time without reporting `TstopReached`; treat a time
        // within rounding of the stop as having reached it (otherwise the next `step` fails
        // with "stop time is at the current state time").
        // diffsol's own test (`handle_tstop`): |t − t_stop| ≤ 100 ε (|t| + |h|).
        // A time within that distance of t_end counts as the end, too.
        let roundoff = 100.0 * f64::EPSILON * (t_cur.abs() + solver.state().h.abs());
        let at_stop = matches!(reason, OdeSolverStopReason::TstopReached) || (t_cur - stop).abs() <= roundoff;
        let finished = (at_stop && stop >= t_end) || (t_end - t_cur).abs() <= roundoff;
        let mut written = 0u64;
        while k < n_times && (times(k) <= t_cur || finished) {
            let t_req = times(k);
            if !(t_req.is_finite() && t_req >= t_prev) {
                return Err(Error::invalid(
                    "sample times",
                    format!("must be finite and non-decreasing: t[{k}] = {t_req} after {t_prev}"),
                ));
            }
            t_prev = t_req;
            let tk = t_req.min(t_cur);
            solver
                .interpolate_inplace(tk, &mut buf)
                .map_err(|e| fail(tk, e.to_string()))?;
            for (i, r) in row.iter_mut().enumerate() {
                *r = buf[i];
            }
            if row.iter().any(|v| !v.is_finite()) {
                return Err(fail(tk, "interpolated state is not finite".into()));
            }
            sink(t_req, &row)?;
            k += 1;
            written += 1;
        }
        progress.inc(written);
        if at_stop && !finished {
            stop = next_stop(t_cur);
            solver
                .set_stop_time(stop)
                .map_err(|e| fail(t_cur, e.to_string()))?;
        }
    }
    let st = solver.get_statistics();
    Ok(SimStats {
        steps: st.number_of_steps,
        rejected_steps: st.number_of_error_test_failures,
        newton_iterations: st.number_of_nonlinear_solver_iterations,
        newton_failures: st.number_of_nonlinear_solver_fails,
    })
}

#[cfg(test)]
mod stop_time_tests {
    use super::*;
    use crate::progress::NoProgress;

    struct Decay;
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
            dxdt[0] = -x[0];
        }
    }

    /// Sample times that coincide with the stop times of a bounded step (h = 1/8 s exactly) must
    /// not trip the solver's "stop time is at the current state time" error; every method gives
    /// exp(−t) within 1e-7 at rtol 1e-9 (100 × rtol covers the global error growth of the
    /// second-order TR-BDF2 over 64 bounded steps).
    #[test]
    fn samples_on_stop_times_integrate_cleanly() {
        let t_out: Vec<f64> = (0..=64).map(|k| k as f64 / 64.0).collect();
        for method in [Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
            let mut opts = SimOptions::new(1e-9, vec![1e-13]);
            opts.max_step_s = Some(0.125);
            opts.method = method;
            let tr = integrate(&Decay, &[1.0], &t_out, &opts, &NoProgress).unwrap();
            for (k, &t) in t_out.iter().enumerate() {
                let err = (tr.states[k][0] - (-t).exp()).abs();
                assert!(err < 1e-7, "{method:?} at t = {t}: error {err:e}");
            }
        }
    }
}
