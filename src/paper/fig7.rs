//! Fig. 7: simulated transfer characteristic of x_L and ΔP_V per volt (eq. 16–17) with the
//! Fig. 6 data, and the characteristic numbers of §5.1 against the paper's.

use super::{comparison_table, Comparison, Section};
use crate::actuator::response::{find_characteristic_frequencies, log_space_hz};
use crate::actuator::transfer::{f_x, s_of_hz};
use crate::actuator::{bode, ActuatorParams, BodeRoute, ModelKind};
use crate::error::Result;
use crate::plot::bode::{bode_panels, BodeCurve};
use std::f64::consts::PI;
use std::path::Path;

/// The load mass for which the exact eq. 19 gives `f_alpha_hz` (other parameters fixed), kg.
pub fn mass_for_f_alpha(p: &ActuatorParams, f_alpha_hz: f64) -> f64 {
    let w = 2.0 * PI * f_alpha_hz;
    let ck = p.c_k_s();
    p.d_l_ns_per_m() / (ck * (w * w + 1.0 / (4.0 * ck * ck)))
}

/// Highest frequency up to which |F_x| stays within 3 dB of the PT1 b/(c_L + d_L s) (§5.1:
/// "PT1 behaviour up to a frequency of about 170 Hz"), Hz.
pub fn pt1_validity_hz(p: &ActuatorParams, kind: ModelKind) -> f64 {
    let pt1 = |f: f64| {
        let s = s_of_hz(f);
        (p.b_n_per_v() / (p.c_l_n_per_m + p.d_l_ns_per_m() * s)).norm()
    };
    let mut last_ok = 0.0;
    for k in 0..=4000 {
        let f = 1.0 * 1000f64.powf(k as f64 / 4000.0);
        let ratio = f_x(p, kind, s_of_hz(f)).norm() / pt1(f);
        if (ratio.log10() * 20.0).abs() <= 3.0 {
            last_ok = f;
        } else {
            break;
        }
    }
    last_ok
}

/// Fig. 7: simulated transfer characteristic of x_L and ΔP_V per volt, Fig. 6 data.
pub fn fig7(p: &ActuatorParams, out_dir: &Path) -> Result<Section> {
    let freqs = log_space_hz(0.1, 2000.0, 600)?;
    let full = bode(p, ModelKind::Full, BodeRoute::StateSpace, &freqs)?;
    let simp = bode(p, ModelKind::Simplified, BodeRoute::StateSpace, &freqs)?;
    let csv_path = out_dir.join("fig7.csv");
    full.to_csv().write(&csv_path)?;
    let csv_simp = out_dir.join("fig7-simplified.csv");
    simp.to_csv().write(&csv_simp)?;

    let d = p.derived();
    let found = find_characteristic_frequencies(p, ModelKind::Full);
    let vlines = vec![
        (d.cutoff_hz, format!("c_L/d_L {:.2} Hz", d.cutoff_hz)),
        (d.f_beta_hz, format!("ω_β {:.1} Hz", d.f_beta_hz)),
        (d.f_alpha_hz, format!("ω_α {:.1} Hz", d.f_alpha_hz)),
    ];
    let curve = |name: &str, f: &[f64], m: Vec<f64>, ph: Vec<f64>, dashed| BodeCurve {
        name: name.into(),
        freqs_hz: f.to_vec(),
        mag: m,
        phase_deg: ph,
        dashed,
        markers: false,
    };
    let xs = [
        curve(
            "full (eq. 13)",
            &freqs,
            full.x.iter().map(|v| v.norm()).collect(),
            full.x_phase_deg.clone(),
            false,
        ),
        curve(
            "simplified (eq. 14)",
            &freqs,
            simp.x.iter().map(|v| v.norm()).collect(),
            simp.x_phase_deg.clone(),
            true,
        ),
    ];
    let ps = [
        curve(
            "full (eq. 13)",
            &freqs,
            full.p.iter().map(|v| v.norm()).collect(),
            full.p_phase_deg.clone(),
            false,
        ),
        curve(
            "simplified (eq. 14)",
            &freqs,
            simp.p.iter().map(|v| v.norm()).collect(),
            simp.p_phase_deg.clone(),
            true,
        ),
    ];
    let [xm, xp] = bode_panels("x_L / U_V", "|x_L/U_V| (m/V)", &xs, &vlines);
    let [pm, pp] = bode_panels("ΔP_V / U_V", "|ΔP_V/U_V| (Pa/V)", &ps, &vlines);
    let svg_path = out_dir.join("fig7.svg");
    crate::plot::write_svg(
        &svg_path,
        "Fig. 7 — simulated transfer characteristic (Fig. 6 data)",
        &[xm, pm, xp, pp],
        2,
    )?;

    let m287 = mass_for_f_alpha(p, 287.0);
    let rows = vec![
        Comparison {
            quantity: "low-frequency cut-off c_L/d_L".into(),
            paper: 2.2,
            computed: d.cutoff_hz,
            unit: "Hz".into(),
            note: format!(
                "c_L/d_L with d_L = A*²/K_pq + C_K c_L (eq. 14); the −3 dB point of the full-model curve is {:.4} Hz",
                found.x_minus3db_hz
            ),
        },
        Comparison {
            quantity: "ω_β, zero of F_P".into(),
            paper: 110.0,
            computed: d.f_beta_hz,
            unit: "Hz".into(),
            note: format!(
                "sqrt(c_L/m) (eq. 21); the notch located numerically on |F_P| is at {:.4} Hz",
                found.p_notch_hz
            ),
        },
        Comparison {
            quantity: "ω_α computed (eq. 19, exact)".into(),
            paper: 287.0,
            computed: d.f_alpha_hz,
            unit: "Hz".into(),
            note: format!(
                "not reproduced: the Fig. 6 data give {:.2} Hz by the exact eq. 19 and {:.2} Hz by its approximation sqrt(A*²/(K*m)); \
                 287 Hz would need m = {:.3} kg instead of {} kg (or K*, A* off by a similar few per cent), so the paper's \
                 simulation probably used slightly different data than printed in Fig. 6",
                d.f_alpha_hz, d.f_alpha_approx_hz, m287, p.mass_kg
            ),
        },
        Comparison {
            quantity: "ω_α measured (Fig. 8)".into(),
            paper: 293.0,
            computed: found.x_peak_hz,
            unit: "Hz".into(),
            note: "peak of |F_x| above 100 Hz located numerically on the full-model curve (golden section to 1e-12)".into(),
        },
        Comparison {
            quantity: "extremum of |F_x| \"at approximately 300 Hz\"".into(),
            paper: 300.0,
            computed: found.x_peak_hz,
            unit: "Hz".into(),
            note: "same peak; the paper gives only a rounded value".into(),
        },
        Comparison {
            quantity: "PT1 behaviour \"up to about 170 Hz\"".into(),
            paper: 170.0,
            computed: pt1_validity_hz(p, ModelKind::Full),
            unit: "Hz".into(),
            note: "highest frequency at which |F_x| stays within 3 dB of the PT1 b/(c_L + d_L s); the paper's \
                   criterion is not stated, so only the order of magnitude is comparable"
                .into(),
        },
    ];
    let mut md = String::from("## Fig. 7 — transfer characteristic of the actuator (eq. 16–17)\n\n");
    md.push_str(
        "Computed from the state-space models (eq. 13 full, eq. 14 simplified) through the Hessenberg \
         frequency-response solver; the closed forms eq. 16–17 agree to 1e-10 (see the tests).\n\n",
    );
    md.push_str(&format!(
        "Derived constants: b = {:.2} N/V, C_K = {:.6} s, d_L = {:.1} N·s/m, ω_K = 1/C_K = {:.3} rad/s, \
         static gain b/c_L = {:.4e} m/V.\n\n",
        d.b_n_per_v, d.c_k_s, d.d_l_ns_per_m, d.omega_k_rad_s, d.static_gain_m_per_v
    ));
    md.push_str(&comparison_table(&rows));
    md.push_str("\nFiles: `fig7.svg`, `fig7.csv` (full model), `fig7-simplified.csv`.\n");
    Ok(Section {
        markdown: md,
        files: vec![svg_path, csv_path, csv_simp],
        comparisons: rows,
    })
}
