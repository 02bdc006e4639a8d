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

/// Measured (markers) and fitted (line) amplitude and phase of each output, and the coherence.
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
        let mut curves = vec![
            BodeCurve {
                name: "measured (H1)".into(),
                freqs_hz: f.clone(),
                mag: meas.iter().map(|z| z.norm()).collect(),
                phase_deg: ph(&meas),
                dashed: false,
                markers: true,
            },
            BodeCurve {
                name: "fitted model".into(),
                freqs_hz: f.clone(),
                mag: model[o].iter().map(|z| z.norm()).collect(),
                phase_deg: ph(&model[o]),
                dashed: false,
                markers: false,
            },
        ];
        if let Some((name, r)) = &refm {
            curves.push(BodeCurve {
                name: (*name).into(),
                freqs_hz: f.clone(),
                mag: r[o].iter().map(|z| z.norm()).collect(),
                phase_deg: ph(&r[o]),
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
/// and imaginary parts, with the ±2 band a right model stays inside ~95 % of the time (Welch
/// data, unit variance); the verdict in the title.
pub fn residual_panels(res: &FitResult) -> Vec<Panel> {
    let mut out = Vec::new();
    for (o, name) in [('x', "x_L"), ('p', "ΔP_V")] {
        let pts: Vec<_> = res.residuals.iter().filter(|r| r.output == o).collect();
        if pts.is_empty() {
            continue;
        }
        let f: Vec<f64> = pts.iter().map(|r| r.freq_hz).collect();
        let (f0, f1) = (f[0], f[f.len() - 1]);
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
        p = p
            .with(Series::line("+2", vec![f0, f1], vec![2.0, 2.0]).dashed())
            .with(Series::line("−2", vec![f0, f1], vec![-2.0, -2.0]).dashed());
        out.push(p);
    }
    out
}
