//! Campbell diagram (rotor §6.1, eq. 22): tracked damped natural frequencies and damping ratios
//! against speed, from a [`Campbell`] result.

use super::{Panel, Series};
use crate::rotor::campbell::Campbell;
use crate::rotor::modal::Whirl;

/// Campbell plot: tracked frequencies vs speed (forward solid, backward dashed), the 1×
/// line (thin black, a reference: "1× (synchronous)") and the critical speeds.
pub fn campbell_panels(c: &Campbell) -> Vec<Panel> {
    let mut p = Panel::new("Campbell diagram", "speed (Hz)", "damped natural frequency (Hz)");
    for (m, tr) in c.tracks.iter().enumerate() {
        let fwd = tr.iter().filter(|x| x.whirl == Whirl::Forward).count();
        let bwd = tr.iter().filter(|x| x.whirl == Whirl::Backward).count();
        let label = if fwd > bwd {
            "F"
        } else if bwd > fwd {
            "B"
        } else {
            "mixed"
        };
        let s = Series::line(
            format!("mode {} ({label})", m + 1),
            c.track_speeds_hz(m).to_vec(),
            tr.iter().map(|x| x.freq_hz).collect(),
        );
        p = p.with(if bwd > fwd { s.dashed() } else { s });
    }
    let smax = *c.speeds_hz.last().unwrap_or(&0.0);
    let smin = c.speeds_hz[0];
    p = p.with(Series::line("1× (synchronous)", vec![smin, smax], vec![smin, smax]).reference());
    for cs in c.critical_speeds() {
        p = p.vline(cs.speed_hz, format!("{:.1} Hz", cs.speed_hz));
    }
    let mut d = Panel::new("damping", "speed (Hz)", "damping ratio (–)");
    for (m, tr) in c.tracks.iter().enumerate() {
        d = d.with(Series::line(
            format!("mode {}", m + 1),
            c.track_speeds_hz(m).to_vec(),
            // |ζ| below 1e-9 is the eigen-solver's rounding on an undamped mode (±1e-12 drew
            // as noise with a "-2.0e-28" tick): plotted as 0.
            tr.iter()
                .map(|x| {
                    if x.damping_ratio.abs() < 1e-9 {
                        0.0
                    } else {
                        x.damping_ratio
                    }
                })
                .collect(),
        ));
    }
    vec![p, d]
}
