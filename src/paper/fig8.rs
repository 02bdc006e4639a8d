//! Fig. 8 (synthetic): the paper measured x_L and ΔP_V with noise excitation of U_V (§5.2). Here
//! a noise-excited record is simulated with the Fig. 6 data (exact zero-order-hold simulation
//! of eq. 13 with the load of eq. 15, 1 % sensor noise), the H1 frequency response is estimated
//! by Welch's method, and c_L, K_pq, K_v, K* are fitted to it from a start 20–30 % off — the
//! procedure of §5 — and compared with the Fig. 6 values that generated the data.

use super::{comparison_table, Comparison, Section};
use crate::actuator::ActuatorParams;
use crate::error::Result;
use crate::ident::fit::{fit, FitOptions};
use crate::ident::model::{InputHold, Output, Param};
use crate::ident::spectral::WelchOptions;
use crate::ident::synthetic::{noise_excited_record, NoiseTest};
use crate::plot::fit_overlay::fit_panels;
use crate::progress::NoProgress;
use std::path::Path;

/// Seed of the synthetic record (fixed so the summary is reproducible).
pub const SEED: u64 = 8;

/// Fig. 8: synthetic noise-excited measurement, H1 estimate, parameter fit.
pub fn fig8(p: &ActuatorParams, out_dir: &Path) -> Result<Section> {
    let spec = NoiseTest {
        n_samples: 1 << 18,
        ..NoiseTest::paper_default(SEED)
    };
    let rec = noise_excited_record(p, &spec)?;
    let welch = WelchOptions::new(8192);
    let (spectra, data) = rec.estimate_frf(&welch)?;
    let mut start = *p;
    for (q, f) in Param::PAPER_FREE.iter().zip([1.3, 0.7, 1.2, 0.8]) {
        q.set(&mut start, q.get(p) * f);
    }
    let opts = FitOptions {
        fmax_hz: Some(800.0),
        starts: 3,
        hold: InputHold::ZeroOrderHold {
            sample_rate_hz: spec.sample_rate_hz,
        },
        ..FitOptions::default()
    };
    let res = fit(&data, &start, &opts, &NoProgress)?;

    let csv = out_dir.join("fig8-frf.csv");
    data.to_csv().write(&csv)?;
    let json = out_dir.join("fig8-fit.json");
    crate::io::write_atomic(
        &json,
        serde_json::to_string_pretty(&res)
            .map_err(|e| crate::Error::invalid("JSON output", e.to_string()))?
            .as_bytes(),
    )?;
    let svg = out_dir.join("fig8.svg");
    let panels = fit_panels(&data, &res, Some(("Fig. 6 model (truth)", p)));
    crate::plot::write_svg(
        &svg,
        "Fig. 8 (synthetic) — noise excitation, H1 estimate and fitted model",
        &panels,
        2,
    )?;

    // Peak of the measured |x_L/U_V| above 150 Hz (the ω_α extremum; paper: 293 Hz measured).
    let hx = &data.get(Output::X).expect("x recorded").h;
    let peak_hz = data
        .freqs_hz
        .iter()
        .zip(hx)
        .filter(|(f, _)| **f > 150.0 && **f < 600.0)
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .map(|(f, _)| *f)
        .unwrap_or(f64::NAN);
    let mut rows = Vec::new();
    for e in &res.estimates {
        let q = Param::ALL
            .into_iter()
            .find(|q| q.field() == e.name)
            .expect("known field");
        // Show values in units of a power of ten so the table's fixed decimals keep the digits.
        let exp10 = q.get(p).log10().floor();
        let scale = 10f64.powf(exp10);
        rows.push(Comparison {
            quantity: format!("{} fitted", e.name),
            paper: (q.get(p) / scale * 1e12).round() / 1e12,
            computed: e.estimate / scale,
            unit: format!("×1e{exp10}"),
            note: format!(
                "start {:.4e}; ± {:.3} % (1 SE), 95 % interval [{:.5e}, {:.5e}]{}",
                e.start,
                100.0 * e.rel_std_error,
                e.ci95[0],
                e.ci95[1],
                if (e.ci95[0]..=e.ci95[1]).contains(&q.get(p)) {
                    "; contains the Fig. 6 value"
                } else {
                    "; does NOT contain the Fig. 6 value"
                }
            ),
        });
    }
    rows.push(Comparison {
        quantity: "peak of measured |x_L/U_V| (ω_α)".into(),
        paper: 293.0,
        computed: peak_hz,
        unit: "Hz".into(),
        note: format!(
            "largest |H1| bin of the synthetic record between 150 and 600 Hz (resolution {:.2} Hz); the paper's rig shows 293 Hz; the model curve of Fig. 7 peaks at 294.2 Hz",
            spectra.freqs_hz[1]
        ),
    });
    let mut md = String::from("## Fig. 8 (synthetic) — identification from noise excitation (§5.2)\n\n");
    md.push_str(&format!(
        "Record: {} samples at {} Hz of white U_V ({} V rms, zero-order hold) through the exact discretisation of eq. 13 \
         with the Fig. 6 data, 1 % sensor noise on x_L and ΔP_V. Welch H1: Hann, {} samples per segment, 50 % overlap, \
         {} averages. Fit: c_L, K_pq, K_v, K* by Levenberg–Marquardt on log-parameters, coherence-weighted complex \
         residuals in {:.2}–{:.0} Hz ({} frequencies), {} starts; rms weighted residual {:.3} (≈ 1 = noise level).\n\n",
        spec.n_samples,
        spec.sample_rate_hz,
        spec.input_rms_v,
        welch.nperseg,
        spectra.n_segments,
        res.band_hz[0],
        res.band_hz[1],
        res.n_frequencies,
        opts.starts,
        res.rms_weighted_residual
    ));
    md.push_str("\"paper\" is the Fig. 6 value that generated the data.\n\n");
    md.push_str(&comparison_table(&rows));
    for w in &res.warnings {
        md.push_str(&format!("\nwarning: {w}\n"));
    }
    md.push_str(
        "\nFiles: `fig8.svg`, `fig8-frf.csv` (H1 and coherence), `fig8-fit.json` (full fit report).\n",
    );
    Ok(Section {
        markdown: md,
        files: vec![svg, csv, json],
        comparisons: rows,
    })
}
