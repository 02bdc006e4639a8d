//! Rotor unbalance response (eq. 22): amplitudes and phases of the probe's x and y against speed,
//! from [`OrbitPoint`]s.

use super::{Panel, Series};
use crate::rotor::unbalance::OrbitPoint;

/// Plot panels: amplitudes (log) and phases vs speed.
pub fn unbalance_panels(points: &[OrbitPoint], probe_name: &str) -> Vec<Panel> {
    let s: Vec<f64> = points.iter().map(|p| p.speed_hz).collect();
    let col = |f: fn(&OrbitPoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
    vec![
        Panel::new(
            format!("unbalance response at {probe_name}"),
            "speed (Hz)",
            "amplitude 0-peak (m)",
        )
        .log(false, true)
        .with(Series::line("x", s.clone(), col(OrbitPoint::x_amp_m)))
        .with(Series::line("y", s.clone(), col(OrbitPoint::y_amp_m)).dashed())
        .with(Series::line("major semi-axis", s.clone(), col(OrbitPoint::major_m)).markers()),
        Panel::new("phase", "speed (Hz)", "phase (deg)")
            .with(Series::line("x", s.clone(), col(OrbitPoint::x_phase_deg)))
            .with(Series::line("y", s, col(OrbitPoint::y_phase_deg)).dashed()),
    ]
}
