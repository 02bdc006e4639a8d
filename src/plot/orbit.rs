//! Rotor unbalance response (eq. 22): amplitudes and phases of the probe's x and y against speed,
//! from [`OrbitPoint`]s.

use super::{Panel, Series};
use crate::lti::freq_response::unwrap_deg;
use crate::rotor::unbalance::OrbitPoint;

/// A sweep of at most this many speeds also marks every point on its lines.
pub const MARK_POINTS_UP_TO: usize = 40;

/// Phases unwrapped along the sweep (no ±180° wrap drawn as a vertical jump), shifted by a
/// whole number of turns so that the first lies in (−180°, 180°].
pub fn unwrapped_phase_deg(phases_deg: &[f64]) -> Vec<f64> {
    let mut u = unwrap_deg(phases_deg);
    if let Some(first) = u.iter().copied().find(|v| v.is_finite()) {
        let turns = ((first - 180.0) / 360.0).ceil();
        for v in &mut u {
            *v -= 360.0 * turns;
        }
    }
    u
}

/// Plot panels: amplitudes (log) and phases vs speed. Lines (x solid, y dashed, the orbit's
/// major semi-axis as a pale band beneath them); markers on every point only for sweeps of at
/// most [`MARK_POINTS_UP_TO`] speeds; phases unwrapped ([`unwrapped_phase_deg`]).
pub fn unbalance_panels(points: &[OrbitPoint], probe_name: &str) -> Vec<Panel> {
    let s: Vec<f64> = points.iter().map(|p| p.speed_hz).collect();
    let col = |f: fn(&OrbitPoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
    let few = points.len() <= MARK_POINTS_UP_TO;
    let mark = |x: Series| if few { x.marked() } else { x };
    vec![
        Panel::new(
            format!("unbalance response at {probe_name}"),
            "speed (Hz)",
            "amplitude 0-peak (m)",
        )
        .log(false, true)
        .with(mark(Series::line("x", s.clone(), col(OrbitPoint::x_amp_m))))
        .with(mark(
            Series::line("y", s.clone(), col(OrbitPoint::y_amp_m)).dashed(),
        ))
        .with(Series::line("major semi-axis", s.clone(), col(OrbitPoint::major_m)).halo()),
        Panel::new("phase (unwrapped)", "speed (Hz)", "phase (deg)")
            .with(mark(Series::line(
                "x",
                s.clone(),
                unwrapped_phase_deg(&col(OrbitPoint::x_phase_deg)),
            )))
            .with(mark(
                Series::line("y", s, unwrapped_phase_deg(&col(OrbitPoint::y_phase_deg))).dashed(),
            )),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_unwrapped_and_first_in_range() {
        let p = unwrapped_phase_deg(&[170.0, 179.0, -179.0, -170.0, 100.0]);
        assert_eq!(p[..4], [170.0, 179.0, 181.0, 190.0]);
        assert!(p.windows(2).all(|w| (w[1] - w[0]).abs() <= 180.0));
        let p = unwrapped_phase_deg(&[540.0, 550.0]);
        assert_eq!(p, [180.0, 190.0]);
    }
}
