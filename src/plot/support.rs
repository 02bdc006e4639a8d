//! The actuator as a bearing (eq. 8, 11, 13 closed loop): support stiffness and damping against
//! frequency, from [`SupportCoefficients`].

use super::{Panel, Series};
use crate::system::support::SupportCoefficients;

/// Plot panels of a coefficient table: stiffness and damping against frequency (log axis),
/// direct terms xx (and yy where it differs), cross terms where any is non-zero; the passive
/// actuator dashed beside `controlled` when given. The damping axis is logarithmic when every
/// plotted damping is positive.
pub fn support_panels(
    passive: &[SupportCoefficients],
    controlled: Option<&[SupportCoefficients]>,
) -> Vec<Panel> {
    const TERMS: [(usize, usize, &str); 4] = [(0, 0, "xx"), (1, 1, "yy"), (0, 1, "xy"), (1, 0, "yx")];
    // A term is drawn when it differs from k_xx (yy) or from zero (cross terms) by more than
    // rounding: 1e-9 of the direct term.
    let differs = |c: &[SupportCoefficients], r: usize, col: usize| {
        let off = |a: f64, b: f64, scale: f64| (a - b).abs() > 1e-9 * scale.abs();
        c.iter().any(|p| {
            let (k, d) = (p.stiffness_n_per_m, p.damping_n_s_per_m);
            let (k0, d0) = (k[0][0], d[0][0]);
            if r == col {
                off(k[1][1], k0, k0) || off(d[1][1], d0, d0)
            } else {
                off(k[r][col], 0.0, k0) || off(d[r][col], 0.0, d0)
            }
        })
    };
    let mut k_panel =
        Panel::new("Support stiffness k(f)", "frequency, Hz", "stiffness, N/m").log(true, false);
    let mut c_panel = Panel::new("Support damping c(f)", "frequency, Hz", "damping, N·s/m").log(true, false);
    let mut add = |c: &[SupportCoefficients], label: &str, dashed: bool| {
        let xs: Vec<f64> = c.iter().map(|p| p.freq_hz).collect();
        for (r, col, name) in TERMS {
            if (r, col) != (0, 0) && !differs(c, r, col) {
                continue;
            }
            let k = Series::line(
                format!("k{name} {label}"),
                xs.clone(),
                c.iter().map(|p| p.stiffness_n_per_m[r][col]).collect(),
            );
            let d = Series::line(
                format!("c{name} {label}"),
                xs.clone(),
                c.iter().map(|p| p.damping_n_s_per_m[r][col]).collect(),
            );
            k_panel.series.push(if dashed { k.dashed() } else { k });
            c_panel.series.push(if dashed { d.dashed() } else { d });
        }
    };
    match controlled {
        Some(c) => {
            add(c, "with the gain", false);
            add(passive, "passive", true);
        }
        None => add(passive, "passive", false),
    }
    // Damping falls by decades above ω_K: a log axis when every plotted value is positive.
    let positive = c_panel
        .series
        .iter()
        .all(|s| s.ys.iter().all(|v| *v > 0.0 || !v.is_finite()));
    if positive {
        c_panel = c_panel.log(true, true);
    }
    vec![k_panel, c_panel]
}
