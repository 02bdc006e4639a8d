//! Coupled-system eigenvalues against rotor speed (eq. 25–29): damped frequencies and damping
//! ratios, open and closed loop, from an eigenvalue sweep.

use super::{Panel, Series};
use crate::system::response::damping_ratio;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// Damped frequency and damping ratio of every eigenvalue against speed (markers), for the open
/// loop and, with a closed-loop sweep, the closed loop; frequencies above `fmax_hz` are left out
/// (the valve and chamber poles). The frequency panel carries the 1× line (a black reference
/// line). Damping ratios are on a log axis (they span decades); eigenvalues with ζ ≤ 0
/// (undamped or unstable), which a log axis cannot show, are counted in a note with the
/// smallest ζ.
pub fn eigenvalue_panels(
    speeds_hz: &[f64],
    open: &[Vec<Complex64>],
    closed: Option<&[Vec<Complex64>]>,
    fmax_hz: f64,
) -> Vec<Panel> {
    let points = |sweep: &[Vec<Complex64>], what: fn(Complex64) -> f64| {
        let (mut xs, mut ys) = (Vec::new(), Vec::new());
        for (&s, ev) in speeds_hz.iter().zip(sweep) {
            // Real poles (Im λ at rounding level) have no frequency to draw: below 1 mHz is left out.
            for &l in ev.iter().filter(|l| l.im / TAU > 1e-3 && l.im / TAU <= fmax_hz) {
                xs.push(s);
                ys.push(what(l));
            }
        }
        (xs, ys)
    };
    let freq = |l: Complex64| l.im / TAU;
    let mut f_panel = Panel::new("damped natural frequencies", "rotor speed (Hz)", "frequency (Hz)");
    let mut z_panel = Panel::new("damping ratio", "rotor speed (Hz)", "ζ (–)").log(false, true);
    let (x, y) = points(open, freq);
    f_panel = f_panel.with(Series::line("open loop", x, y).markers());
    let (x, y) = points(open, damping_ratio);
    z_panel = z_panel.with(Series::line("open loop", x, y).markers());
    if let Some(c) = closed {
        let (x, y) = points(c, freq);
        f_panel = f_panel.with(Series::line("closed loop", x, y).markers());
        let (x, y) = points(c, damping_ratio);
        z_panel = z_panel.with(Series::line("closed loop", x, y).markers());
    }
    for (name, s) in [("open loop", Some(open)), ("closed loop", closed)] {
        let Some(s) = s else { continue };
        let (_, z) = points(s, damping_ratio);
        let bad: Vec<f64> = z.iter().copied().filter(|z| *z <= 0.0).collect();
        if !bad.is_empty() {
            let min = bad.iter().copied().fold(f64::INFINITY, f64::min);
            z_panel = z_panel.note(format!(
                "{name}: {} eigenvalue(s) with ζ ≤ 0 (undamped or unstable) not shown on the log axis, smallest ζ = {min:.3e}",
                bad.len()
            ));
        }
    }
    let top = speeds_hz.iter().copied().fold(0.0, f64::max).min(fmax_hz);
    f_panel = f_panel.with(Series::line("1× (synchronous)", vec![0.0, top], vec![0.0, top]).reference());
    vec![f_panel, z_panel]
}
