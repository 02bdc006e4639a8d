//! Resonance peaks, half-power points and API 617 amplitude limits on the **exact** response:
//! the sweep grid only brackets them. A peak found at grid speed k is maximised by Brent's
//! method on [N_{k−1}, N_{k+1}] ([`crate::numeric::brent_max`], x tolerance 1e-12 N — the
//! location is then limited by √ε of the amplitude's curvature, ≈ 1e-8 of the half-power width)
//! and its location polished to the root of a symmetric difference of the response (≈ 1e-9 of
//! the half-width for an asymmetric peak; see `polish_max`), and each
//! half-power speed solved by Brent's root finder on |X(N)| − peak/√2 in the grid interval that
//! brackets it (tolerance 1e-12 N). The amplification factor AF = N_c/(N₂ − N₁) is then
//! independent of the grid (to 1e-9 relative, tested to 1e-6 between 500 and 5000 points).
//!
//! A largest value at the first or last speed of the sweep is not a resonance: the response is
//! still rising there, the peak (if any) lies **beyond the range** ([`Peak::BeyondRange`]).
//!
//! API 617 (8th edition, 2014, Part 1, lateral analysis — the same formula as the 7th edition,
//! 2002) limits the predicted unbalance response at each probe over the operating speed range to
//! `A₁ = 25.4 µm · √(12 000/N_mc)` peak-to-peak, and never more than 25.4 µm, N_mc the maximum
//! continuous speed in rpm (the analysis unbalance is 4 × U_max, U_max = 6350 W/N g·mm —
//! the model's unbalance is taken as given). Checked here on the orbit's major axis
//! (2 × semi-major, the largest peak-to-peak any probe direction sees).

use super::{api617_check, critical_peaks, CriticalPeak, SeparationCheck};
use crate::error::{Error, Result};
use crate::numeric::{brent_max, brent_root};
use crate::verdict::{Bound, Check, Hint, Verdict};

/// The edition the API 617 rules here are quoted from.
pub const API617_EDITION: &str = "API 617 8th ed. (2014), Part 1";

/// Relative tolerance of refined speeds.
const RTOL: f64 = 1e-12;

/// The exact response: speed (Hz) → amplitude.
pub type Exact<'a> = &'a (dyn Fn(f64) -> Result<f64> + Sync);

/// The largest value of a response over a sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Peak {
    /// An interior maximum, refined on the exact response.
    Resonance {
        /// Speed of the maximum, Hz.
        speed_hz: f64,
        /// The maximum.
        value: f64,
        /// Width of Brent's final bracket, Hz.
        bracket_hz: f64,
    },
    /// The largest value is at the first or last speed: a peak, if any, lies beyond the range.
    BeyondRange {
        /// The edge speed, Hz.
        speed_hz: f64,
        /// The value there (a lower bound of the peak).
        value: f64,
    },
}

impl Peak {
    /// Speed, Hz.
    pub fn speed_hz(&self) -> f64 {
        match *self {
            Peak::Resonance { speed_hz, .. } | Peak::BeyondRange { speed_hz, .. } => speed_hz,
        }
    }
    /// Value.
    pub fn value(&self) -> f64 {
        match *self {
            Peak::Resonance { value, .. } | Peak::BeyondRange { value, .. } => value,
        }
    }
    /// At the edge of the sweep?
    pub fn beyond_range(&self) -> bool {
        matches!(self, Peak::BeyondRange { .. })
    }
}

/// Maximum of `exact` near grid index `k` of `speeds` (an interior local maximum of the grid).
fn refine_max(speeds: &[f64], k: usize, exact: Exact) -> Result<(f64, f64, f64)> {
    let (a, b) = (speeds[k - 1], speeds[k + 1]);
    let (x, v, w) = brent_max(exact, a, b, RTOL * b.abs())?;
    Ok(match polish_max(exact, x, v, b - a)? {
        Some((xp, vp)) if vp >= v => (xp, vp, w),
        _ => (x, v, w),
    })
}

/// The location of a maximum found by [`brent_max`] to √ε of the curvature, polished to the
/// root of the symmetric difference d(x) = f(x + h) − f(x − h) (a secant root, ε-limited): with
/// the peak's half-width scale w = √(f/|f″|) (= half the half-power width of a resonance), h =
/// 5e-5 w moves the root by ≈ h²f‴/(3f″) ≈ 1e-9 w of an asymmetric peak (0 for a symmetric
/// one) and rounding moves it by ≈ ε w²/(2h) ≈ 2e-12 w, against ≈ 1e-8 w for Brent's maximiser. `None` when the curvature is
/// not that of a maximum or d has no sign change within ±2e-3 w.
fn polish_max(exact: Exact, x: f64, v: f64, bracket: f64) -> Result<Option<(f64, f64)>> {
    let s0 = 1e-3 * bracket;
    let curv = (exact(x + s0)? - 2.0 * v + exact(x - s0)?) / (s0 * s0);
    if !(curv < 0.0 && v > 0.0) {
        return Ok(None);
    }
    let w = (v / -curv).sqrt();
    let (h, d) = (5e-5 * w, 2e-3 * w);
    let diff = |y: f64| -> Result<f64> { Ok(exact(y + h)? - exact(y - h)?) };
    let (lo, hi) = (x - d, x + d);
    if diff(lo)? <= 0.0 || diff(hi)? >= 0.0 {
        return Ok(None);
    }
    let (xp, _) = brent_root(&diff, lo, hi, RTOL * hi.abs())?;
    Ok(Some((xp, exact(xp)?)))
}

/// The largest value of `amp` over `speeds` (the grid samples of `exact`), refined when it is
/// an interior maximum; [`Peak::BeyondRange`] at an edge. `None` for an empty sweep.
pub fn largest_peak(speeds: &[f64], amp: &[f64], exact: Exact) -> Result<Option<Peak>> {
    let n = speeds.len().min(amp.len());
    let Some(k) = (0..n).max_by(|&i, &j| amp[i].total_cmp(&amp[j])) else {
        return Ok(None);
    };
    if k == 0 || k == n - 1 {
        return Ok(Some(Peak::BeyondRange {
            speed_hz: speeds[k],
            value: amp[k],
        }));
    }
    let (s, v, w) = refine_max(speeds, k, exact)?;
    Ok(Some(Peak::Resonance {
        speed_hz: s,
        value: v,
        bracket_hz: w,
    }))
}

/// The resonance peaks of [`critical_peaks`], each refined on `exact`: peak speed and value by
/// maximisation, half-power speeds by root finding.
pub fn refined_peaks(speeds: &[f64], amp: &[f64], exact: Exact) -> Result<Vec<CriticalPeak>> {
    let n = speeds.len().min(amp.len());
    let mut out = Vec::new();
    for g in critical_peaks(speeds, amp) {
        let k = (1..n - 1)
            .find(|&k| speeds[k] == g.speed_hz)
            .ok_or_else(|| Error::numerical("peak refinement", "grid peak not on the grid"))?;
        let (nc, peak, _) = refine_max(speeds, k, exact)?;
        let half = peak / std::f64::consts::SQRT_2;
        let h = |s: f64| -> Result<f64> { Ok(exact(s)? - half) };
        // Walk outwards on the grid to the first sample at or below the half-power level; the
        // root lies between it and the previous sample (or the refined peak).
        let side = |range: &mut dyn Iterator<Item = usize>| -> Result<Option<f64>> {
            let mut inner = nc;
            for j in range {
                if amp[j] > peak {
                    return Ok(None); // a higher peak first: not this resonance's flank
                }
                if amp[j] <= half {
                    let (lo, hi) = (inner.min(speeds[j]), inner.max(speeds[j]));
                    return Ok(Some(brent_root(&h, lo, hi, RTOL * hi.abs())?.0));
                }
                inner = speeds[j];
            }
            Ok(None)
        };
        let n1 = if g.n1_hz.is_some() {
            side(&mut (0..k).rev().filter(|&j| speeds[j] < nc))?
        } else {
            None
        };
        let n2 = if g.n2_hz.is_some() {
            side(&mut (k..n).filter(|&j| speeds[j] > nc))?
        } else {
            None
        };
        out.push(CriticalPeak {
            speed_hz: nc,
            peak,
            n1_hz: n1,
            n2_hz: n2,
        });
    }
    Ok(out)
}

/// The verdict on a response sweep: is its largest value an interior resonance (refined on
/// `exact`) or at an end of the sweep, where the peak lies **beyond the range**? The check's
/// value is the number of sweep speeds between the largest sample and the nearer end (0 at an
/// end; at least 1 passes).
pub fn sweep_verdict(speeds: &[f64], amp: &[f64], exact: Exact, curve: &str) -> Result<Verdict> {
    let mut v = Verdict::new(&format!("response sweep of {curve}"));
    let n = speeds.len().min(amp.len());
    let Some(k) = (0..n).max_by(|&i, &j| amp[i].total_cmp(&amp[j])) else {
        return Ok(v);
    };
    let Some(p) = largest_peak(speeds, amp, exact)? else {
        return Ok(v);
    };
    v.push(Check::new(
        "sweep speeds between the largest response and the end",
        k.min(n - 1 - k) as f64,
        Bound::AtLeast,
        1.0,
        match p {
            Peak::Resonance { speed_hz, value, .. } => {
                format!("a resonance, {value:e} at {speed_hz} Hz (refined on the exact response)")
            }
            Peak::BeyondRange { speed_hz, value } => format!(
                "largest value {value:e} at {speed_hz} Hz, the end of the sweep: the peak lies beyond the range"
            ),
        },
    ));
    if p.beyond_range() {
        v.hint(Hint::about(
            "speeds_hz",
            "the response is still rising at the end of the sweep: extend the speed range past it",
        ));
    }
    Ok(v)
}

/// API 617 unbalance-response amplitude limit A₁, m peak-to-peak, for the maximum continuous
/// speed `mcs_hz`: 25.4 µm · √(12 000 rpm / N_mc), at most 25.4 µm.
pub fn api617_amplitude_limit_m(mcs_hz: f64) -> f64 {
    let rpm = 60.0 * mcs_hz;
    (25.4e-6 * (12_000.0 / rpm).sqrt()).min(25.4e-6)
}

/// The largest amplitude in the operating range.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AmplitudeCheck {
    /// Largest peak-to-peak amplitude (2 × the 0-peak response) in [min, max], m.
    pub max_pp_m: f64,
    /// Where, Hz.
    pub at_hz: f64,
    /// A₁, m peak-to-peak.
    pub limit_pp_m: f64,
    /// Largest peak-to-peak amplitude over the whole sweep, m, and where (Hz).
    pub sweep_max_pp_m: (f64, f64),
}

/// API 617 amplitude check of the 0-peak response `amp` (exact: `exact`) over the operating
/// range [`min_hz`, `max_hz`].
pub fn api617_amplitude_check(
    speeds: &[f64],
    amp: &[f64],
    exact: Exact,
    min_hz: f64,
    max_hz: f64,
) -> Result<AmplitudeCheck> {
    let mut best = (exact(min_hz)?, min_hz);
    let at_max = exact(max_hz)?;
    if at_max > best.0 {
        best = (at_max, max_hz);
    }
    let n = speeds.len().min(amp.len());
    for k in 0..n {
        if speeds[k] >= min_hz && speeds[k] <= max_hz && amp[k] > best.0 {
            best = (amp[k], speeds[k]);
        }
    }
    for p in refined_peaks(speeds, amp, exact)? {
        if p.speed_hz >= min_hz && p.speed_hz <= max_hz && p.peak > best.0 {
            best = (p.peak, p.speed_hz);
        }
    }
    let sweep = largest_peak(speeds, amp, exact)?.map(|p| (2.0 * p.value(), p.speed_hz()));
    Ok(AmplitudeCheck {
        max_pp_m: 2.0 * best.0,
        at_hz: best.1,
        limit_pp_m: api617_amplitude_limit_m(max_hz),
        sweep_max_pp_m: sweep.unwrap_or((f64::NAN, f64::NAN)),
    })
}

/// The verdict on an unbalance sweep: each critical's separation margin (API 617's rule) and
/// the amplitude limit at the probe.
pub fn api617_verdict(checks: &[SeparationCheck], amp: Option<&AmplitudeCheck>, probe: &str) -> Verdict {
    let mut v = Verdict::new(&format!("{API617_EDITION} unbalance response at {probe}"));
    for c in checks {
        match (c.amplification_factor, c.pass) {
            (Some(af), Some(pass)) => {
                let mut ch = Check::new(
                    &format!("separation margin at {:.6} Hz", c.speed_hz),
                    c.actual_margin,
                    Bound::AtLeast,
                    c.required_margin.unwrap_or(0.0),
                    format!(
                        "AF {af:.4} (half-power, refined); critical {} the operating range",
                        match c.side {
                            super::RangeSide::Below => "below",
                            super::RangeSide::Inside => "INSIDE",
                            super::RangeSide::Above => "above",
                        }
                    ),
                );
                ch.pass = pass;
                v.push(ch);
            }
            _ => v.hint(Hint::about(
                "speeds_hz",
                format!(
                    "the peak at {:.6} Hz has a half-power point outside the sweep: its AF and margin are unknown — widen the speed range",
                    c.speed_hz
                ),
            )),
        }
    }
    if let Some(a) = amp {
        v.push(Check::new(
            "amplitude in the operating range (m p-p)",
            a.max_pp_m,
            Bound::AtMost,
            a.limit_pp_m,
            format!(
                "largest orbit major axis at {:.6} Hz; A₁ = 25.4 µm·√(12000/N_mc rpm) ≤ 25.4 µm; over the whole sweep {:.4e} m p-p at {:.6} Hz",
                a.at_hz, a.sweep_max_pp_m.0, a.sweep_max_pp_m.1
            ),
        ));
    }
    v
}

/// [`super::api617_report`] with the peaks refined on `exact`.
pub fn api617_report_exact(
    speeds_hz: &[f64],
    amp: &[f64],
    exact: Exact,
    min_hz: f64,
    max_hz: f64,
) -> Result<Vec<SeparationCheck>> {
    super::api617_report(speeds_hz, amp, min_hz, max_hz)?; // validates the range
    Ok(refined_peaks(speeds_hz, amp, exact)?
        .iter()
        .map(|p| api617_check(p, min_hz, max_hz))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn osc(z: f64) -> impl Fn(f64) -> Result<f64> + Sync {
        move |r: f64| Ok(1.0 / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt())
    }

    /// The AF of a single oscillator from grids of 50 and 5000 points agrees to 1e-9 and with
    /// the closed form: half-power points r² = 1 − 2ζ² ∓ 2ζ√(1 − ζ²)·… solved exactly.
    #[test]
    fn af_is_independent_of_the_grid() {
        let z = 0.02;
        let f = osc(z);
        let af = |n: usize| {
            let s: Vec<f64> = (0..n).map(|i| 0.5 + i as f64 / (n - 1) as f64).collect();
            let a: Vec<f64> = s.iter().map(|&x| f(x).unwrap()).collect();
            let p = refined_peaks(&s, &a, &f).unwrap();
            assert_eq!(p.len(), 1);
            p[0]
        };
        let (a, b) = (af(50), af(5000));
        let (fa, fb) = (
            a.amplification_factor().unwrap(),
            b.amplification_factor().unwrap(),
        );
        assert!((fa / fb - 1.0).abs() < 1e-9, "{fa} {fb}");
        // Exact: |H|² = 1/(2·peak²) ⇔ (1 − r²)² + 4ζ²r² = 8ζ²(1 − ζ²).
        let c = 8.0 * z * z * (1.0 - z * z);
        let b2 = 2.0 - 4.0 * z * z; // r⁴ − b2 r² + 1 − c = 0
        let disc = (b2 * b2 - 4.0 * (1.0 - c)).sqrt();
        let (r1, r2) = (((b2 - disc) / 2.0).sqrt(), ((b2 + disc) / 2.0).sqrt());
        let nc = (1.0 - 2.0 * z * z).sqrt();
        assert!(
            (fb - nc / (r2 - r1)).abs() < 1e-9 * fb,
            "{fb} vs {}",
            nc / (r2 - r1)
        );
    }

    #[test]
    fn edge_maximum_is_beyond_the_range() {
        let f = osc(0.02);
        let s: Vec<f64> = (0..100).map(|i| 0.2 + 0.7 * i as f64 / 99.0).collect();
        let a: Vec<f64> = s.iter().map(|&x| f(x).unwrap()).collect();
        let p = largest_peak(&s, &a, &f).unwrap().unwrap();
        assert!(p.beyond_range() && p.speed_hz() == s[99], "{p:?}");
        let s: Vec<f64> = (0..100).map(|i| 0.5 + i as f64 / 99.0).collect();
        let a: Vec<f64> = s.iter().map(|&x| f(x).unwrap()).collect();
        let p = largest_peak(&s, &a, &f).unwrap().unwrap();
        assert!(
            !p.beyond_range() && (p.speed_hz() - (1.0 - 2.0 * 0.0004f64).sqrt()).abs() < 1e-9,
            "{p:?}"
        );
    }

    #[test]
    fn api617_amplitude_limit() {
        // 12 000 rpm (200 Hz): 25.4 µm; 48 000 rpm: 12.7 µm; below 12 000 rpm: capped at 25.4 µm.
        assert!((api617_amplitude_limit_m(200.0) - 25.4e-6).abs() < 1e-18);
        assert!((api617_amplitude_limit_m(800.0) - 12.7e-6).abs() < 1e-18);
        assert_eq!(api617_amplitude_limit_m(50.0), 25.4e-6);
    }
}
