//! Industry measures for the unbalance response: amplification factor and separation margin
//! (API 684 tutorial / API 617 definitions) and permissible residual unbalance (ISO 21940-11).
//!
//! - Amplification factor by the half-power method: `AF = N_c / (N₂ − N₁)` where N₁ < N_c < N₂
//!   are the speeds at which the response falls to `peak/√2` on either side of the peak N_c
//!   (linear interpolation between samples).
//! - Separation margin of a critical speed from an operating speed: `SM = |N_c − N_op| / N_op`
//!   (as a fraction of the operating speed).
//! - API 617 (8th ed., §6.8.2; API 684 tutorial) *required* margins: none when AF < 2.5
//!   (critically damped); for a critical below the minimum operating speed
//!   `SM_req = min(16 %, 17 % · (1 − 1/(AF − 1.5)))`, of the minimum speed; above the maximum
//!   continuous speed `SM_req = min(26 %, 10 % + 17 % · (1 − 1/(AF − 1.5)))`, of the maximum
//!   speed; a critical with AF ≥ 2.5 inside the operating range fails ([`api617_check`]).
//! - Peaks, half-power points and the API 617 amplitude limit refined on the exact response:
//!   [`peaks`].
//! - ISO 21940-11: permissible specific unbalance `e_per = G / Ω_max` for a balance grade G
//!   (mm/s), and `U_per = e_per · m`.

pub mod peaks;

use crate::error::{require_positive, Result};

/// One resonance peak of a response curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalPeak {
    /// Speed of the peak N_c, Hz.
    pub speed_hz: f64,
    /// Peak amplitude.
    pub peak: f64,
    /// Lower half-power speed N₁, Hz (`None` if the curve does not fall below peak/√2 before
    /// its start).
    pub n1_hz: Option<f64>,
    /// Upper half-power speed N₂, Hz.
    pub n2_hz: Option<f64>,
}

impl CriticalPeak {
    /// Amplification factor N_c/(N₂ − N₁), if both half-power points exist.
    pub fn amplification_factor(&self) -> Option<f64> {
        match (self.n1_hz, self.n2_hz) {
            (Some(a), Some(b)) if b > a => Some(self.speed_hz / (b - a)),
            _ => None,
        }
    }

    /// Separation margin |N_c − N_op|/N_op from the operating speed `op_hz`.
    pub fn separation_margin(&self, op_hz: f64) -> f64 {
        (self.speed_hz - op_hz).abs() / op_hz
    }
}

/// The local maxima of `amp(speeds_hz)` that stand out by more than √2 from the minima between
/// them (resonance peaks), with their half-power points.
pub fn critical_peaks(speeds_hz: &[f64], amp: &[f64]) -> Vec<CriticalPeak> {
    let n = speeds_hz.len().min(amp.len());
    let mut out = Vec::new();
    for k in 1..n.saturating_sub(1) {
        if !(amp[k] > amp[k - 1] && amp[k] >= amp[k + 1]) {
            continue;
        }
        let half = amp[k] / std::f64::consts::SQRT_2;
        let cross = |range: &mut dyn Iterator<Item = usize>| -> Option<f64> {
            let mut prev = k;
            for j in range {
                if amp[j] > amp[k] {
                    return None; // a higher peak before the half-power point: not a resonance
                }
                if amp[j] <= half {
                    let t = (amp[prev] - half) / (amp[prev] - amp[j]);
                    return Some(speeds_hz[prev] + t * (speeds_hz[j] - speeds_hz[prev]));
                }
                prev = j;
            }
            None
        };
        let n1 = cross(&mut (0..k).rev());
        let n2 = cross(&mut (k + 1..n));
        if n1.is_some() || n2.is_some() {
            out.push(CriticalPeak {
                speed_hz: speeds_hz[k],
                peak: amp[k],
                n1_hz: n1,
                n2_hz: n2,
            });
        }
    }
    out
}

/// Where a critical speed lies relative to the operating speed range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RangeSide {
    /// Below the minimum operating speed.
    Below,
    /// Inside [minimum, maximum continuous] speed.
    Inside,
    /// Above the maximum continuous speed.
    Above,
}

/// API 617 required separation margin (fraction) for a critical with amplification factor `af`
/// on `side` of the operating range; `None` when no margin is required (AF < 2.5) or the side
/// is [`RangeSide::Inside`] (no margin can be met there).
pub fn api617_required_margin(af: f64, side: RangeSide) -> Option<f64> {
    if af.is_nan() || af < 2.5 {
        return None;
    }
    let base = 0.17 * (1.0 - 1.0 / (af - 1.5));
    match side {
        RangeSide::Below => Some(base.min(0.16)),
        RangeSide::Above => Some((0.10 + base).min(0.26)),
        RangeSide::Inside => None,
    }
}

/// One critical speed checked against API 617's separation-margin rule.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SeparationCheck {
    /// Critical speed N_c (response peak), Hz.
    pub speed_hz: f64,
    /// Peak amplitude (unit of the analysed curve).
    pub peak: f64,
    /// Amplification factor (half-power), when both half-power points lie in the sweep.
    pub amplification_factor: Option<f64>,
    /// Position relative to the operating range.
    pub side: RangeSide,
    /// Actual margin: (N_min − N_c)/N_min below, (N_c − N_max)/N_max above, 0 inside.
    pub actual_margin: f64,
    /// Required margin (fraction); `None` when none is required.
    pub required_margin: Option<f64>,
    /// Verdict; `None` when the AF is unknown (the peak is cut by the sweep's end).
    pub pass: Option<bool>,
}

/// Check one peak against the operating range [`min_hz`, `max_hz`] (min = max for a single
/// operating speed).
pub fn api617_check(peak: &CriticalPeak, min_hz: f64, max_hz: f64) -> SeparationCheck {
    let nc = peak.speed_hz;
    let (side, actual) = if nc < min_hz {
        (RangeSide::Below, (min_hz - nc) / min_hz)
    } else if nc > max_hz {
        (RangeSide::Above, (nc - max_hz) / max_hz)
    } else {
        (RangeSide::Inside, 0.0)
    };
    let af = peak.amplification_factor();
    let required = af.and_then(|a| api617_required_margin(a, side));
    let pass = af.map(|a| match side {
        _ if a < 2.5 => true,
        RangeSide::Inside => false,
        _ => actual >= required.unwrap_or(0.0),
    });
    SeparationCheck {
        speed_hz: nc,
        peak: peak.peak,
        amplification_factor: af,
        side,
        actual_margin: actual,
        required_margin: required,
        pass,
    }
}

/// Every resonance peak of `amp(speeds_hz)` checked against the operating range.
pub fn api617_report(
    speeds_hz: &[f64],
    amp: &[f64],
    min_hz: f64,
    max_hz: f64,
) -> Result<Vec<SeparationCheck>> {
    require_positive("minimum operating speed (Hz)", min_hz)?;
    require_positive("maximum continuous speed (Hz)", max_hz)?;
    if max_hz < min_hz {
        return Err(crate::error::Error::invalid(
            "operating speed range",
            format!("maximum {max_hz} Hz is below minimum {min_hz} Hz"),
        ));
    }
    Ok(critical_peaks(speeds_hz, amp)
        .iter()
        .map(|p| api617_check(p, min_hz, max_hz))
        .collect())
}

/// The checks as a plain-text table (one line per critical speed).
pub fn api617_table(checks: &[SeparationCheck]) -> String {
    let mut s = String::from(
        "critical_hz        peak      AF  position  SM_actual  SM_required  verdict
",
    );
    if checks.is_empty() {
        s.push_str("(no resonance peak in the sweep)\n");
    }
    for c in checks {
        let af = c
            .amplification_factor
            .map(|a| format!("{a:.2}"))
            .unwrap_or_else(|| "–".into());
        let req = match (c.amplification_factor, c.required_margin, c.side) {
            (None, _, _) => "–".to_string(),
            (Some(a), _, _) if a < 2.5 => "none".to_string(),
            (_, Some(r), _) => format!("{:.1} %", 100.0 * r),
            (_, None, _) => "outside range".to_string(),
        };
        let verdict = match c.pass {
            Some(true) => "pass",
            Some(false) => "FAIL",
            None => "AF unknown",
        };
        let side = match c.side {
            RangeSide::Below => "below",
            RangeSide::Inside => "INSIDE",
            RangeSide::Above => "above",
        };
        s.push_str(&format!(
            "{:>11.2} {:>11.4e} {:>7} {:>9} {:>9.1} % {:>12} {:>8}\n",
            c.speed_hz,
            c.peak,
            af,
            side,
            100.0 * c.actual_margin,
            req,
            verdict
        ));
    }
    s
}

/// ISO 21940-11 permissible residual unbalance `U_per = G m / Ω_max`, kg·m, for balance grade
/// `grade_mm_s` (e.g. 6.3 for G 6.3), rotor mass `mass_kg` and maximum service speed
/// `max_speed_hz`.
pub fn iso21940_permissible_unbalance_kg_m(grade_mm_s: f64, mass_kg: f64, max_speed_hz: f64) -> Result<f64> {
    require_positive("balance grade G (mm/s)", grade_mm_s)?;
    require_positive("rotor mass (kg)", mass_kg)?;
    require_positive("maximum speed (Hz)", max_speed_hz)?;
    Ok(grade_mm_s * 1e-3 * mass_kg / (2.0 * std::f64::consts::PI * max_speed_hz))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_power_af_of_an_oscillator_is_one_over_two_zeta() {
        // |H| = 1/√((1 − r²)² + (2ζr)²): AF → 1/(2ζ) for small ζ (Q factor). ζ = 0.02 → 25;
        // the exact half-power width gives 25 to O(ζ²) (tolerance 1 %).
        let z = 0.02;
        let speeds: Vec<f64> = (1..=20000).map(|i| i as f64 * 1e-4).collect();
        let amp: Vec<f64> = speeds
            .iter()
            .map(|r| 1.0 / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt())
            .collect();
        let p = critical_peaks(&speeds, &amp);
        assert_eq!(p.len(), 1);
        let af = p[0].amplification_factor().unwrap();
        assert!((af - 25.0).abs() < 0.25, "AF = {af}");
        assert!((p[0].separation_margin(1.25) - 0.2).abs() < 1e-3);
    }

    #[test]
    fn api617_required_margins() {
        // AF < 2.5: none; AF = 3.5: 17·(1 − 1/2) = 8.5 % below, 18.5 % above;
        // AF = 10: 17·(1 − 1/8.5) = 15.0 %, 25.0 %; AF = 30: capped at 16 % and 26 %.
        assert_eq!(api617_required_margin(2.4, RangeSide::Below), None);
        assert_eq!(api617_required_margin(f64::NAN, RangeSide::Below), None);
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
        assert!(close(api617_required_margin(2.5, RangeSide::Below), 0.0));
        assert!(close(api617_required_margin(3.5, RangeSide::Below), 0.085));
        assert!(close(api617_required_margin(3.5, RangeSide::Above), 0.185));
        assert!(close(
            api617_required_margin(10.0, RangeSide::Below),
            0.17 * (1.0 - 1.0 / 8.5)
        ));
        assert!(close(
            api617_required_margin(10.0, RangeSide::Above),
            0.10 + 0.17 * (1.0 - 1.0 / 8.5)
        ));
        assert!(close(api617_required_margin(30.0, RangeSide::Below), 0.16));
        assert!(close(api617_required_margin(30.0, RangeSide::Above), 0.26));
        assert_eq!(api617_required_margin(30.0, RangeSide::Inside), None);
    }

    #[test]
    fn api617_check_of_an_oscillator_peak() {
        // ζ = 0.02 at N_c = 1 (AF ≈ 25 → 16 % below, 26 % above required).
        let z = 0.02;
        let speeds: Vec<f64> = (1..=30000).map(|i| i as f64 * 1e-4).collect();
        let amp: Vec<f64> = speeds
            .iter()
            .map(|r| 1.0 / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt())
            .collect();
        // Operating 1.25–1.5: the critical is 20 % below the minimum speed → pass (16 %).
        let c = api617_report(&speeds, &amp, 1.25, 1.5).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].side, RangeSide::Below);
        assert!((c[0].actual_margin - 0.2).abs() < 1e-3);
        assert_eq!(c[0].required_margin, Some(0.16));
        assert_eq!(c[0].pass, Some(true));
        // Operating 1.1–1.5: 9.1 % below → fail.
        let c = api617_report(&speeds, &amp, 1.1, 1.5).unwrap();
        assert_eq!(c[0].pass, Some(false));
        // Operating 0.5–0.8: 25 % above the maximum, 26 % required → fail; 0.5–0.75: 33 % → pass.
        assert_eq!(
            api617_report(&speeds, &amp, 0.5, 0.8).unwrap()[0].pass,
            Some(false)
        );
        let c = api617_report(&speeds, &amp, 0.5, 0.75).unwrap();
        assert_eq!((c[0].side, c[0].pass), (RangeSide::Above, Some(true)));
        // Inside the range → fail; a heavily damped peak (ζ = 0.3, AF < 2.5) inside → pass.
        assert_eq!(
            api617_report(&speeds, &amp, 0.9, 1.1).unwrap()[0].pass,
            Some(false)
        );
        let damped: Vec<f64> = speeds
            .iter()
            .map(|r| 1.0 / ((1.0 - r * r).powi(2) + (2.0 * 0.3 * r).powi(2)).sqrt())
            .collect();
        let c = api617_report(&speeds, &damped, 0.9, 1.1).unwrap();
        assert!(c[0].amplification_factor.unwrap() < 2.5, "{:?}", c[0]);
        assert_eq!((c[0].required_margin, c[0].pass), (None, Some(true)));
        let t = api617_table(&c);
        assert!(t.contains("none") && t.contains("pass"), "{t}");
        assert!(api617_report(&speeds, &amp, 2.0, 1.0).is_err());
        assert!(api617_report(&speeds, &amp, 0.0, 1.0).is_err());
    }

    #[test]
    fn iso_grade_g6_3() {
        // G 6.3, 100 kg, 3000 rpm: e = 6.3e-3/(314.16) = 20.05 µm → U = 2.005e-3 kg·m.
        let u = iso21940_permissible_unbalance_kg_m(6.3, 100.0, 50.0).unwrap();
        assert!((u - 6.3e-3 * 100.0 / (100.0 * std::f64::consts::PI)).abs() < 1e-15);
        assert!((u - 2.005e-3).abs() < 1e-6);
        assert!(iso21940_permissible_unbalance_kg_m(-1.0, 1.0, 1.0).is_err());
    }
}
