//! How far a fit ([`super::fit`]) can be trusted: checks of the residuals against the noise
//! level and against each other, and of the data the fit used.
//!
//! - **Noise level** (Welch data estimated here): each weighted real residual has unit
//!   variance when the model is right (weights γ²·2n_d/((1 − γ²)|Ĥ|²), Bendat & Piersol), so
//!   the rms weighted residual is ≈ 1 for a right fit and its square is χ²/n. Limit 2: a
//!   misfit twice the noise level (the sampling spread of the rms at n ≥ 100 residuals is
//!   below 0.1).
//! - **Whiteness** (any data, scale-free): a right model leaves residuals that are
//!   uncorrelated beyond the bins the window correlates; a wrong one leaves a smooth, structured
//!   misfit. The residuals of each output and part (re, im) are taken along frequency every
//!   `correlated_bins + 1` bins (Hann: the correlation of Welch estimates 3 bins apart is 0,
//!   0.44 at one bin), and the Ljung–Box statistic Q = n(n+2) Σ_{k=1..L} ρ_k²/(n − k) over
//!   L = min(10, n/5) lags is summed over the series; under whiteness Q ~ χ² with ΣL degrees of
//!   freedom. The check fails when the upper-tail probability is below 1e-3 (Wilson–Hilferty
//!   normal approximation of χ², good to 1e-3 in p at ≥ 10 degrees of freedom).
//! - **Relative error** (FRF files, whose noise level is unknown): the median of
//!   |H(θ̂) − Ĥ|/|Ĥ| over the points ≤ 10 % (the median, not the rms: points of low coherence are
//!   noisy — on the Fig. 8 record the rms is 22 % for the right fit, the median ~1 %).
//! - **Coherence**: the fraction of the fitted points where every output has γ² < 0.5 (at most
//!   half of its power explained by the input) ≤ 20 % (one output may be noisy where the other
//!   carries the information: on the Fig. 8 record x_L has γ² < 0.5 at 24 % of the points above
//!   109 Hz while ΔP_V is clean).
//! - **Excitation band**: the fraction of the fitted points where the input spectrum S_uu is
//!   more than 30 dB below its 95th percentile over the band ≤ 5 % (the record does not excite
//!   there; a percentile, not the maximum, so that one spectral line does not set the level).
//! - **Starts**: every start kept converged.

use super::data::FrfData;
use super::fit::FitResult;
use crate::verdict::{Bound, Check, Verdict};

/// Limit of the rms weighted residual (× the noise level).
pub const RMS_LIMIT: f64 = 2.0;
/// Smallest acceptable upper-tail probability of the whiteness statistic.
pub const WHITENESS_P_MIN: f64 = 1e-3;
/// Limit of the median relative error for FRF files.
pub const REL_ERROR_LIMIT: f64 = 0.1;
/// Coherence below which a point counts as poorly excited.
pub const COHERENCE_LOW: f64 = 0.5;
/// Largest acceptable fraction of low-coherence points.
pub const LOW_COHERENCE_FRACTION: f64 = 0.2;
/// Input spectrum floor relative to its in-band 95th percentile (30 dB).
pub const EXCITATION_FLOOR: f64 = 1e-3;
/// Largest acceptable fraction of unexcited points.
pub const UNEXCITED_FRACTION: f64 = 0.05;

/// Result of the whiteness test.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Whiteness {
    /// Ljung–Box statistic summed over the residual series.
    pub q: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Upper-tail probability of Q under whiteness.
    pub p_value: f64,
}

/// Complementary error function (Numerical Recipes' Chebyshev fit, relative error < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Upper-tail probability of χ² with `dof` degrees of freedom at `q` (Wilson–Hilferty).
pub fn chi2_upper_tail(q: f64, dof: usize) -> f64 {
    let k = dof as f64;
    if k <= 0.0 {
        return 1.0;
    }
    let z = ((q / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Ljung–Box whiteness of the residuals `r` whose rows are (frequency bin, series type),
/// each series decimated to every `step` bins.
pub fn whiteness(r: &[f64], rows: &[(usize, usize)], n_types: usize, step: usize) -> Whiteness {
    let step = step.max(1);
    let (mut q, mut dof) = (0.0, 0usize);
    for t in 0..n_types {
        let mut series: Vec<(usize, f64)> = rows
            .iter()
            .zip(r)
            .filter(|((_, ty), _)| *ty == t)
            .map(|((b, _), v)| (*b, *v))
            .collect();
        series.sort_by_key(|x| x.0);
        for phase in 0..step {
            let e: Vec<f64> = series
                .iter()
                .filter(|(b, _)| b % step == phase)
                .map(|x| x.1)
                .collect();
            let n = e.len();
            let lags = (n / 5).min(10);
            if lags == 0 {
                continue;
            }
            let c0: f64 = e.iter().map(|v| v * v).sum();
            if c0 <= 0.0 {
                continue;
            }
            let nf = n as f64;
            for k in 1..=lags {
                let ck: f64 = (0..n - k).map(|j| e[j] * e[j + k]).sum();
                let rho = ck / c0;
                q += nf * (nf + 2.0) * rho * rho / (nf - k as f64);
            }
            dof += lags;
        }
    }
    // The `step` phases of one series are independent (they are `step` bins apart), so their
    // statistics add; dividing by the phases would only matter if they overlapped.
    Whiteness {
        q,
        dof,
        p_value: chi2_upper_tail(q, dof),
    }
}

/// The checks of a fit to `data` (band and settings in `res`).
pub fn fit_verdict(data: &FrfData, res: &FitResult, white: &Whiteness) -> Verdict {
    let mut v = Verdict::new("identify fit");
    let calibrated = data.n_segments.is_some() && res.options.coherence_weighting;
    if calibrated {
        v.push(Check::new(
            "rms weighted residual",
            res.rms_weighted_residual,
            Bound::AtMost,
            RMS_LIMIT,
            format!(
                "misfit in units of the estimated noise (≈ 1 when the model explains the data to the noise level); {:.1}× the noise level",
                res.rms_weighted_residual
            ),
        ));
    } else {
        let mut rel: Vec<f64> = res.residuals.iter().map(|r| r.rel_error).collect();
        rel.sort_by(f64::total_cmp);
        let median = rel.get(rel.len() / 2).copied().unwrap_or(f64::NAN);
        v.push(Check::new(
            "median relative error",
            median,
            Bound::AtMost,
            REL_ERROR_LIMIT,
            format!(
                "median |H(θ̂) − Ĥ|/|Ĥ| = {:.2} %, rms {:.2} % (the noise level of an FRF file is unknown, so the misfit is judged relative to the data; the median, because poorly coherent points are noisy)",
                100.0 * median,
                100.0 * res.rms_relative_error
            ),
        ));
    }
    v.push(Check::new(
        "residual whiteness p",
        white.p_value,
        Bound::AtLeast,
        WHITENESS_P_MIN,
        format!(
            "Ljung–Box Q = {:.1} on {} degrees of freedom (Q/dof {:.2}; ≈ 1 for residuals that are noise, ≫ 1 for a structured misfit the model cannot follow)",
            white.q,
            white.dof,
            white.q / white.dof.max(1) as f64
        ),
    ));
    // Points of the band, by frequency bin.
    let in_band: Vec<usize> = (0..data.freqs_hz.len())
        .filter(|&k| {
            let f = data.freqs_hz[k];
            f > 0.0 && f >= res.band_hz[0] && f <= res.band_hz[1]
        })
        .collect();
    let span = |ks: &[usize]| match (ks.first(), ks.last()) {
        (Some(&a), Some(&b)) => format!("{:.4}–{:.4} Hz", data.freqs_hz[a], data.freqs_hz[b]),
        _ => "nowhere".to_string(),
    };
    let coh: Vec<&Vec<f64>> = data.outputs.iter().filter_map(|m| m.coherence.as_ref()).collect();
    if !coh.is_empty() && !in_band.is_empty() {
        let low: Vec<usize> = in_band
            .iter()
            .copied()
            .filter(|&k| coh.iter().all(|c| c[k] < COHERENCE_LOW))
            .collect();
        let frac = low.len() as f64 / in_band.len() as f64;
        v.push(Check::new(
            "low-coherence fraction",
            frac,
            Bound::AtMost,
            LOW_COHERENCE_FRACTION,
            format!(
                "{} of {} fitted frequencies have coherence γ² < {COHERENCE_LOW} in every output ({}): the outputs there are mostly not caused by U_V",
                low.len(),
                in_band.len(),
                span(&low)
            ),
        ));
    }
    if let Some(suu) = &data.input_psd {
        if !in_band.is_empty() {
            let mut band: Vec<f64> = in_band.iter().map(|&k| suu[k]).collect();
            band.sort_by(f64::total_cmp);
            let reference = band[(band.len() - 1) * 95 / 100];
            let low: Vec<usize> = in_band
                .iter()
                .copied()
                .filter(|&k| suu[k] < EXCITATION_FLOOR * reference)
                .collect();
            let frac = low.len() as f64 / in_band.len() as f64;
            let c = Check::new(
                "unexcited fraction",
                frac,
                Bound::AtMost,
                UNEXCITED_FRACTION,
                format!(
                    "{} of {} fitted frequencies have an input spectrum S_uu 30 dB or more below its in-band 95th percentile ({}): the record does not excite them",
                    low.len(),
                    in_band.len(),
                    span(&low)
                ),
            );
            if !c.pass {
                v.hint(crate::verdict::Hint::about(
                    "band_hz",
                    format!(
                        "limit the fitted band to the excited frequencies (S_uu is low at {})",
                        span(&low)
                    ),
                ));
            }
            v.push(c);
        }
    }
    let kept = res.starts.iter().filter(|s| s.kept).count();
    let converged = res.starts.iter().filter(|s| s.kept && s.converged).count();
    v.push(Check::new(
        "converged starts",
        converged as f64,
        Bound::AtLeast,
        kept as f64,
        format!(
            "{converged} of the {kept} starts kept converged ({} abandoned as unpromising)",
            res.starts.len() - kept
        ),
    ));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// χ² tail against closed forms: dof 2 has P(Q > q) = e^{−q/2}; Wilson–Hilferty is good to
    /// ~1e-3 there and better at more degrees of freedom; erfc(1) = 0.157299207050285.
    #[test]
    fn chi2_tail() {
        assert!((erfc(1.0) - 0.157_299_207_050_285).abs() < 2e-8);
        assert!((erfc(-1.0) - (2.0 - 0.157_299_207_050_285)).abs() < 2e-8);
        let p = chi2_upper_tail(4.0, 2);
        assert!((p - (-2.0f64).exp()).abs() < 3e-3, "{p}");
        // dof 100: P(Q > 124.342) = 0.05 (tables).
        assert!((chi2_upper_tail(124.342, 100) - 0.05).abs() < 5e-4);
    }

    /// White Gaussian residuals pass, a smooth sine-shaped misfit fails.
    #[test]
    fn whiteness_of_noise_and_of_a_trend() {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(3);
        let n = 3000;
        let rows: Vec<(usize, usize)> = (0..n).map(|k| (k, 0)).collect();
        let noise: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let w = whiteness(&noise, &rows, 1, 3);
        assert!(
            w.p_value > 1e-3 && (w.q / w.dof as f64 - 1.0).abs() < 0.5,
            "{w:?}"
        );
        let trend: Vec<f64> = (0..n)
            .map(|k| noise[k] + 2.0 * (k as f64 / 200.0).sin())
            .collect();
        let w = whiteness(&trend, &rows, 1, 3);
        assert!(w.p_value < 1e-10, "{w:?}");
    }
}
