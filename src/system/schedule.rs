//! Gain scheduling over rotor speed: static gains designed at a few speeds, interpolated
//! linearly in between (clamped outside), and checked along the schedule at frozen speeds.
//!
//! Each gain K_k is a range design ([`super::range`]) over the speeds nearer to its point than to
//! the neighbouring points, started from the previous point's gain (continuation along the
//! schedule). Between the points the controller uses `K(Ω) = (1 − w) K_k + w K_{k+1}`
//! ([`crate::lti::c_code::interpolate_schedule`], the same formula as the generated C code), so
//! stability and margins there are not implied by the design: [`check_schedule`] evaluates the
//! frozen-speed closed loop (eigenvalues, adaptive MIMO disk margin) at any speeds. The frozen
//! check is exact for a slowly varying speed; the run-up simulation is the check for a fast one.

use super::coupled::OutputRow;
use super::margins::{loop_margins, MarginGrid};
use super::range::{design_over_speeds, RangeOptions};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::rotor::RotorModel;
use faer::Mat;
use rayon::prelude::*;

/// Gains at increasing speeds.
#[derive(Debug, Clone)]
pub struct GainSchedule {
    /// Schedule points, Hz (increasing).
    pub speeds_hz: Vec<f64>,
    /// Gain at each point (2×6).
    pub gains: Vec<Mat<f64>>,
}

impl GainSchedule {
    /// The interpolated gain at `speed_hz`.
    pub fn gain_at(&self, speed_hz: f64) -> Mat<f64> {
        crate::lti::c_code::interpolate_schedule(&self.speeds_hz, &self.gains, speed_hz)
    }
}

/// Design a schedule with points `points_hz` over the speeds of `opts` (module docs). The first
/// point's design starts from `start` (e.g. the constant range design over all speeds), each
/// later point's from the previous point's gain.
pub fn design_schedule(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    pair_outputs: &[OutputRow],
    points_hz: &[f64],
    opts: &RangeOptions,
    start: Option<&Mat<f64>>,
    progress: &dyn Progress,
) -> Result<GainSchedule> {
    if points_hz.is_empty()
        || points_hz
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(Error::invalid(
            "schedule points",
            "need one or more increasing speeds (Hz)",
        ));
    }
    let mut gains: Vec<Mat<f64>> = Vec::with_capacity(points_hz.len());
    for (k, &p) in points_hz.iter().enumerate() {
        let lo = if k == 0 {
            f64::NEG_INFINITY
        } else {
            0.5 * (points_hz[k - 1] + p)
        };
        let hi = if k + 1 == points_hz.len() {
            f64::INFINITY
        } else {
            0.5 * (p + points_hz[k + 1])
        };
        let window: Vec<f64> = opts
            .speeds_hz
            .iter()
            .copied()
            .filter(|s| *s >= lo && *s <= hi)
            .collect();
        if window.is_empty() {
            return Err(Error::invalid(
                "schedule points",
                format!("no design speed lies in the window {lo}–{hi} Hz of point {p} Hz"),
            ));
        }
        let o = RangeOptions {
            speeds_hz: window,
            margin_speeds: opts.margin_speeds.min(opts.speeds_hz.len()).max(2),
            ..opts.clone()
        };
        let d = design_over_speeds(
            rotor,
            actuator,
            pair_outputs,
            &o,
            gains.last().or(start),
            progress,
        )?;
        gains.push(d.gain);
    }
    Ok(GainSchedule {
        speeds_hz: points_hz.to_vec(),
        gains,
    })
}

/// Frozen-speed check of a schedule at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleCheck {
    /// Speed, Hz.
    pub speed_hz: f64,
    /// Largest Re λ of the closed loop with the interpolated gain, 1/s.
    pub max_re_per_s: f64,
    /// MIMO disk margin (adaptive grid).
    pub disk_margin: f64,
}

/// Frozen-speed closed loop of the interpolated schedule at `speeds_hz` (in parallel).
pub fn check_schedule(
    rotor: &RotorModel,
    actuator: &ActuatorParams,
    schedule: &GainSchedule,
    speeds_hz: &[f64],
) -> Result<Vec<ScheduleCheck>> {
    speeds_hz
        .par_iter()
        .map(|&s| {
            let k = schedule.gain_at(s);
            let m = loop_margins(rotor, actuator, &k, s, &MarginGrid::default())?;
            Ok(ScheduleCheck {
                speed_hz: s,
                max_re_per_s: m.closed_loop_max_re_per_s,
                disk_margin: m.mimo_disk_margin.value,
            })
        })
        .collect()
}
