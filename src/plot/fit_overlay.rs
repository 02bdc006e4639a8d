//! Fit overlay (like the paper's Fig. 8): measured H1 amplitude and phase as markers, the
//! fitted model as a line, optionally a reference model dashed, and the coherence.

use super::bode::{bode_panels, BodeCurve};
use super::{Panel, Series};
use crate::actuator::ActuatorParams;
use crate::ident::data::FrfData;
use crate::ident::fit::{model_frf, FitResult};
use crate::ident::model::Output;
use crate::lti::freq_response::unwrap_deg;
use num_complex::Complex64;

/// Each value of `other` moved by whole turns (360°) to lie within 180° of `reference` at the
/// same index: a measured phase drawn against its model (a noisy phase unwrapped on its own
/// can slip a turn at a notch, and then plotted 360° away from the model above it).
pub fn align_turns_pointwise(reference: &[f64], other: &[f64]) -> Vec<f64> {
    reference
        .iter()
        .zip(other)
        .map(|(r, o)| o - 360.0 * ((o - r) / 360.0).round())
        .collect()
}

/// `other` shifted as a whole by the number of turns that brings its median difference from
/// `reference` within ±180° (a second smooth curve beside the first).
pub fn align_turns_whole(reference: &[f64], other: &[f64]) -> Vec<f64> {
    let mut d: Vec<f64> = reference
        .iter()
        .zip(other)
        .map(|(r, o)| o - r)
        .filter(|v| v.is_finite())
        .collect();
    if d.is_empty() {
        return other.to_vec();
    }
    d.sort_by(f64::total_cmp);
    let turns = (d[d.len() / 2] / 360.0).round();
    other.iter().map(|o| o - 360.0 * turns).collect()
}

/// Measured (markers) and fitted (line) amplitude and phase of each output, and the coherence.
/// The fitted phase is unwrapped along frequency, the reference's shifted by whole turns to
/// follow it ([`align_turns_whole`]) and every measured phase moved by whole turns to the
/// fitted one ([`align_turns_pointwise`]).
pub fn fit_panels(data: &FrfData, res: &FitResult, reference: Option<(&str, &ActuatorParams)>) -> Vec<Panel> {
    let idx: Vec<usize> = (0..data.freqs_hz.len())
        .filter(|&k| data.freqs_hz[k] >= res.band_hz[0] && data.freqs_hz[k] <= res.band_hz[1])
        .collect();
    let f: Vec<f64> = idx.iter().map(|&k| data.freqs_hz[k]).collect();
    let model = model_frf(
        &res.fitted,
        res.options.kind,
        res.options.hold,
        res.window_sigma_hz,
        &f,
    );
    let refm = reference.map(|(name, p)| {
        (
            name,
            model_frf(p, res.options.kind, res.options.hold, res.window_sigma_hz, &f),
        )
    });
    let mut panels = Vec::new();
    let mut coh_panel = Panel::new("coherence γ²", "frequency (Hz)", "γ² (–)").log(true, false);
    for m in &data.outputs {
        let (o, title, label) = match m.output {
            Output::X => (0, "x_L / U_V", "|x_L/U_V| (m/V)"),
            Output::P => (1, "ΔP_V / U_V", "|ΔP_V/U_V| (Pa/V)"),
        };
        let meas: Vec<_> = idx.iter().map(|&k| m.h[k]).collect();
        let ph = |v: &[Complex64]| unwrap_deg(&v.iter().map(|z| z.arg().to_degrees()).collect::<Vec<_>>());
        let model_ph = ph(&model[o]);
        let mut curves = vec![
            BodeCurve {
                name: "measured (H1)".into(),
                freqs_hz: f.clone(),
                mag: meas.iter().map(|z| z.norm()).collect(),
                phase_deg: align_turns_pointwise(&model_ph, &ph(&meas)),
                dashed: false,
                markers: true,
            },
            BodeCurve {
                name: "fitted model".into(),
                freqs_hz: f.clone(),
                mag: model[o].iter().map(|z| z.norm()).collect(),
                phase_deg: model_ph.clone(),
                dashed: false,
                markers: false,
            },
        ];
        if let Some((name, r)) = &refm {
            curves.push(BodeCurve {
                name: (*name).into(),
                freqs_hz: f.clone(),
                mag: r[o].iter().map(|z| z.norm()).collect(),
                phase_deg: align_turns_whole(&model_ph, &ph(&r[o])),
                dashed: true,
                markers: false,
            });
        }
        let [pm, pp] = bode_panels(title, label, &curves, &[]);
        panels.push(pm);
        panels.push(pp);
        if let Some(c) = &m.coherence {
            coh_panel = coh_panel.with(Series::line(
                title,
                f.clone(),
                idx.iter().map(|&k| c[k]).collect(),
            ));
        }
    }
    if !coh_panel.series.is_empty() {
        panels.push(coh_panel);
    }
    panels
}

/// The weighted residuals of a fit against frequency (log axis), one panel per output, real
/// and imaginary parts, with the ±2 band (two reference lines) a right model stays inside ~95 %
/// of the time (Welch data, unit variance); the verdict in the title.
pub fn residual_panels(res: &FitResult) -> Vec<Panel> {
    let mut out = Vec::new();
    for (o, name) in [('x', "x_L"), ('p', "ΔP_V")] {
        let pts: Vec<_> = res.residuals.iter().filter(|r| r.output == o).collect();
        if pts.is_empty() {
            continue;
        }
        let f: Vec<f64> = pts.iter().map(|r| r.freq_hz).collect();
        let mut p = Panel::new(
            format!(
                "{name}: weighted residuals (rms {:.3}, whiteness p = {:.2e})",
                res.rms_weighted_residual, res.whiteness.p_value
            ),
            "frequency (Hz)",
            "weighted residual (–)",
        )
        .log(true, false)
        .with(Series::line("real part", f.clone(), pts.iter().map(|r| r.re).collect()).markers());
        if pts.iter().any(|r| r.im != 0.0) {
            p = p.with(
                Series::line("imaginary part", f.clone(), pts.iter().map(|r| r.im).collect()).markers(),
            );
        }
        p = p.hline(2.0, "+2").hline(-2.0, "−2");
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measured_phase_follows_the_model_by_whole_turns() {
        // Above a notch the measured phase, unwrapped on its own, lands a turn away.
        let model = [-100.0, -115.0, 65.0 - 360.0, -300.0, -320.0];
        let meas = [-101.0, -114.0, 66.0, 61.0, 40.0];
        let a = align_turns_pointwise(&model, &meas);
        assert!(a.iter().zip(&model).all(|(m, r)| (m - r).abs() <= 180.0), "{a:?}");
        assert_eq!(a[3], 61.0 - 360.0);
        let w = align_turns_whole(&model, &[260.0, 245.0, 65.0, 60.0, 40.0]);
        assert_eq!(w[0], -100.0);
    }
}
