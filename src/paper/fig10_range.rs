//! Fig. 10 beside a controller good over the whole run-up: the paper's single-speed gain
//! (designed at 100 Hz) against one constant gain designed over the speed range
//! ([`crate::system::range`]) and the actuator-authority bound ([`crate::system::bound`]),
//! on the same rotor and with the same measures: the closed-loop peak over all speeds of the
//! runner's orbit A and tilt φ against the open-loop peak, the smallest MIMO disk margin over
//! the speeds, the largest steady |U_V|.

use crate::actuator::ActuatorParams;
use crate::error::Result;
use crate::progress::NoProgress;
use crate::system::bound::authority_bound;
use crate::system::example::ExampleRotor;
use crate::system::margins::{loop_margins, MarginGrid};
use crate::system::range::{design_over_speeds, RangeOptions};
use crate::system::response::{ellipse_major, stability_sweep, unbalance_response};
use faer::Mat;
use rayon::prelude::*;

/// One controller's row.
struct Row {
    a_ratio: f64,
    phi_ratio: f64,
    disk_margin: f64,
    max_re_per_s: f64,
    max_voltage_v: f64,
}

/// Peak over the speeds of the orbit major semi-axis of outputs (i, i + 1); outputs 6, 7 are
/// the runner's x, y, 8, 9 its α, β.
fn peak(r: &crate::system::response::UnbalanceResponse, i: usize) -> f64 {
    r.outputs
        .iter()
        .map(|o| ellipse_major(o[i], o[i + 1]))
        .fold(0.0, f64::max)
}

/// The measures of `gain` on `ex` over `speeds_hz` (margins at `margin_speeds_hz`) against the
/// open-loop peaks `[A₀, φ₀]` over the same speeds.
fn measure(
    ex: &ExampleRotor,
    p: &ActuatorParams,
    gain: &Mat<f64>,
    speeds_hz: &[f64],
    margin_speeds_hz: &[f64],
    open_peaks: [f64; 2],
) -> Result<Row> {
    let closed = unbalance_response(&ex.rotor, p, Some(gain), &ex.runner, speeds_hz, &NoProgress)?;
    let disk = margin_speeds_hz
        .par_iter()
        .map(|&s| {
            Ok(loop_margins(&ex.rotor, p, gain, s, &MarginGrid::default())?
                .mimo_disk_margin
                .value)
        })
        .collect::<Result<Vec<f64>>>()?
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let max_re = stability_sweep(&ex.rotor, p, Some(gain), speeds_hz)?
        .iter()
        .map(|s| s.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(Row {
        a_ratio: peak(&closed, 6) / open_peaks[0],
        phi_ratio: peak(&closed, 8) / open_peaks[1],
        disk_margin: disk,
        max_re_per_s: max_re,
        max_voltage_v: closed
            .voltage
            .iter()
            .map(|u| u[0].norm().max(u[1].norm()))
            .fold(0.0, f64::max),
    })
}

/// The Markdown comparison of the paper's gain `paper_gain` (designed at `design_hz`) with the
/// range design over 2–250 Hz and the authority bound, and the range gain.
pub fn range_comparison(
    ex: &ExampleRotor,
    p: &ActuatorParams,
    paper_gain: &Mat<f64>,
    design_hz: f64,
) -> Result<(String, Mat<f64>)> {
    // 2 Hz steps for the design (125 speeds); the measures on a 1 Hz grid 1–250 Hz.
    let opts = RangeOptions {
        speeds_hz: (1..=125).map(|i| 2.0 * i as f64).collect(),
        ..Default::default()
    };
    let d = design_over_speeds(&ex.rotor, p, &ex.runner, &opts, Some(paper_gain), &NoProgress)?;
    let speeds: Vec<f64> = (1..=250).map(f64::from).collect();
    let margin_speeds: Vec<f64> = (0..=10).map(|i| 1.0 + 24.9 * i as f64).collect();
    let open = unbalance_response(&ex.rotor, p, None, &ex.runner, &speeds, &NoProgress)?;
    let open_peaks = [peak(&open, 6), peak(&open, 8)];
    let paper = measure(ex, p, paper_gain, &speeds, &margin_speeds, open_peaks)?;
    let range = measure(ex, p, &d.gain, &speeds, &margin_speeds, open_peaks)?;
    let b = authority_bound(&ex.rotor, p, &ex.runner, &speeds, opts.voltage_limit_v)?;
    let row = |name: &str, r: &Row| {
        format!(
            "| {name} | {:.1} % | {:.1} % | {:.3} | {:.3} 1/s | {:.3} V |\n",
            100.0 * (1.0 - r.a_ratio),
            100.0 * (1.0 - r.phi_ratio),
            r.disk_margin,
            r.max_re_per_s,
            r.max_voltage_v
        )
    };
    let mut md = String::from(
        "\n### One gain for the whole run-up, beside the paper's\n\n\
         The same two-mode rotor and unbalance; every controller judged by the same measures over \
         1–250 Hz (1 Hz steps): the reduction of the closed-loop peak over all speeds against the \
         open-loop peak, for the runner orbit A and the tilt φ; the smallest MIMO disk margin \
         (adaptive frequency grid) at 11 speeds from 1 to 250 Hz; the largest Re λ; the largest \
         steady |U_V|. The range design minimises the worst peak ratio of the runner, its tilt \
         and the bearing over 2–250 Hz with a disk-margin floor 0.5 and |U_V| ≤ 1 V \
         (`hydrorotor system design --speeds-hz 2:250 --speed-points 125`), started from the \
         paper's gain.\n\n\
         | controller | A peak reduction | φ peak reduction | min MIMO disk margin | max Re λ | max \\|U_V\\| |\n\
         |---|---|---|---|---|---|\n",
    );
    md.push_str(&row(
        &format!("paper: one gain designed at {design_hz} Hz"),
        &paper,
    ));
    md.push_str(&row("range design, 2–250 Hz", &range));
    md.push('\n');
    md.push_str(&format!(
        "Reading: {}; \
         the certified actuator-authority bound (`system::bound`, set at {:.0} Hz) shows that no \
         linear controller — static, scheduled or dynamic — brings A and φ both below {:.1} % of \
         their open-loop peaks with one actuator at the bearing, so a −90 % target on both is out \
         of reach on this machine. Range gain per axis: K_x = {:.4e} V/m, K_v = {:.4e} V·s/m, \
         K_p = {:.4e} V/Pa.\n",
        if range.a_ratio.max(range.phi_ratio) < paper.a_ratio.max(paper.phi_ratio) {
            format!(
                "over the whole run the range design's worst peak ratio is {:.1} % of the open loop against the paper gain's {:.1} %, at a smaller disk margin ({:.3} against {:.3}, above the floor 0.5)",
                100.0 * range.a_ratio.max(range.phi_ratio),
                100.0 * paper.a_ratio.max(paper.phi_ratio),
                range.disk_margin,
                paper.disk_margin
            )
        } else {
            "the range design does not improve on the paper gain's worst peak ratio here".to_string()
        },
        b.at_speed_hz,
        100.0 * b.ratio_lower_bound,
        d.gain[(0, 0)],
        d.gain[(0, 2)],
        d.gain[(0, 4)]
    ));
    Ok((md, d.gain))
}
