//! Fig. 10: response of the unbalanced rotor running through the critical speeds, without and
//! with the "constant controller" designed for the rotor frequency 100 Hz (§6.2), on the
//! default rotor of Fig. 9 ([`crate::system::example`], two-mode model as in the paper).
//!
//! Scaling: `A` is the major semi-axis of the runner's whirl orbit and `φ` that of its tilt
//! (nutation angle) orbit, both steady 0-peak amplitudes under the rotor's unbalance; `A₀` and
//! `φ₀` are the **open-loop peaks** of A and φ over the plotted speed range, so the open-loop
//! curves peak at 1 and the closed-loop curves read directly as the fraction of the
//! uncontrolled resonance amplitude left. (The paper does not state its A₀, φ₀.)

use super::Section;
use crate::actuator::ActuatorParams;
use crate::error::Result;
use crate::io::CsvTable;
use crate::plot::{Panel, Series};
use crate::progress::NoProgress;
use crate::standards::peaks::{largest_peak, refined_peaks, Exact, Peak};
use crate::system::control::{design_lqr, design_output_feedback, DesignWeights};
use crate::system::example::{default_rotor_full, default_rotor_two_mode, ExampleRotor};
use crate::system::response::{ellipse_major, stability_sweep, unbalance_response};
use faer::Mat;
use std::path::Path;

/// Largest values of one curve below and above `split_hz`, refined on the exact response
/// `exact` when interior, [`Peak::BeyondRange`] when at an end of the part of the sweep.
fn two_peaks(speeds: &[f64], v: &[f64], split_hz: f64, exact: Exact) -> Result<[Peak; 2]> {
    let pick = |keep: &dyn Fn(f64) -> bool| -> Result<Peak> {
        let idx: Vec<usize> = (0..speeds.len()).filter(|&k| keep(speeds[k])).collect();
        let s: Vec<f64> = idx.iter().map(|&k| speeds[k]).collect();
        let vals: Vec<f64> = idx.iter().map(|&k| v[k]).collect();
        Ok(largest_peak(&s, &vals, exact)?.unwrap_or(Peak::BeyondRange {
            speed_hz: f64::NAN,
            value: f64::NAN,
        }))
    };
    Ok([pick(&|s| s < split_hz)?, pick(&|s| s >= split_hz)?])
}

/// Offsets from a refined peak, in units of its half-power half-width, at which the plot adds
/// points: a lightly damped resonance a grid step or two wide is drawn as its real shape, not
/// as a two-point spike.
const PEAK_OFFSETS: [f64; 13] = [
    0.0, 0.03, 0.07, 0.15, 0.25, 0.4, 0.6, 0.8, 1.0, 1.4, 2.0, 3.0, 5.0,
];

/// The plot's speeds: the sweep, and around every resonance of each curve (peak and half-power
/// speeds refined on its exact response, `standards::peaks::refined_peaks`) points at
/// [`PEAK_OFFSETS`] half-power half-widths on both sides of the peak (a grid step when a
/// half-power speed is missing), inside the sweep's range.
pub(crate) fn refined_plot_speeds(speeds: &[f64], curves: &[(&[f64], Exact)]) -> Result<Vec<f64>> {
    let (lo, hi) = (speeds[0], speeds[speeds.len() - 1]);
    let step = (hi - lo) / (speeds.len().max(2) - 1) as f64;
    let mut out = speeds.to_vec();
    for (v, exact) in curves {
        for pk in refined_peaks(speeds, v, *exact)? {
            let w = match (pk.n1_hz, pk.n2_hz) {
                (Some(a), Some(b)) => 0.5 * (b - a),
                _ => step,
            };
            for o in PEAK_OFFSETS {
                for s in [pk.speed_hz - o * w, pk.speed_hz + o * w] {
                    if s >= lo && s <= hi {
                        out.push(s);
                    }
                }
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
    Ok(out)
}

/// The exact curve of [`curves`] at one speed: `which` 0 = A (runner orbit), 1 = φ (tilt).
fn exact_curve<'a>(
    ex: &'a ExampleRotor,
    p: &'a ActuatorParams,
    gain: Option<&'a Mat<f64>>,
    which: usize,
) -> impl Fn(f64) -> Result<f64> + Sync + 'a {
    move |s: f64| {
        let r = unbalance_response(&ex.rotor, p, gain, &ex.runner, &[s], &NoProgress)?;
        let o = &r.outputs[0];
        Ok(if which == 0 {
            ellipse_major(o[6], o[7])
        } else {
            ellipse_major(o[8], o[9])
        })
    }
}

struct Curves {
    open: crate::system::response::UnbalanceResponse,
    closed: crate::system::response::UnbalanceResponse,
    a_open: Vec<f64>,
    a_closed: Vec<f64>,
    phi_open: Vec<f64>,
    phi_closed: Vec<f64>,
    u_max_v: f64,
    dp_max_pa: f64,
}

fn curves(ex: &ExampleRotor, p: &ActuatorParams, gain: &Mat<f64>, speeds: &[f64]) -> Result<Curves> {
    let open = unbalance_response(&ex.rotor, p, None, &ex.runner, speeds, &NoProgress)?;
    let closed = unbalance_response(&ex.rotor, p, Some(gain), &ex.runner, speeds, &NoProgress)?;
    let a = |r: &crate::system::response::UnbalanceResponse| {
        r.outputs.iter().map(|o| ellipse_major(o[6], o[7])).collect()
    };
    let phi = |r: &crate::system::response::UnbalanceResponse| {
        r.outputs.iter().map(|o| ellipse_major(o[8], o[9])).collect()
    };
    let u_max_v = closed
        .voltage
        .iter()
        .map(|v| v[0].norm().max(v[1].norm()))
        .fold(0.0, f64::max);
    let dp_max_pa = closed
        .outputs
        .iter()
        .map(|o| o[4].norm().max(o[5].norm()))
        .fold(0.0, f64::max);
    Ok(Curves {
        a_open: a(&open),
        a_closed: a(&closed),
        phi_open: phi(&open),
        phi_closed: phi(&closed),
        u_max_v,
        dp_max_pa,
        open,
        closed,
    })
}

/// The example membrane design (`examples/membrane-design.toml`, compiled in): Fig. 6-like
/// constants; the paper does not give its membranes' geometry.
const MEMBRANE_DESIGN: &str = include_str!("../../examples/membrane-design.toml");

/// Smallest membrane safety factor over the sweep (both axes, one revolution at 72 phases per
/// speed): (speed Hz, factor).
fn min_membrane_sf(
    r: &crate::system::response::UnbalanceResponse,
    checker: &crate::actuator::membrane::StressChecker,
) -> (f64, f64) {
    let sf = crate::system::response::membrane_safety_factors(r, checker, 72);
    r.speeds_hz
        .iter()
        .zip(&sf)
        .map(|(&s, v)| (s, v[0].min(v[1])))
        .fold((f64::NAN, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
}

/// API 684 amplification factor (half-power) and separation margin from the design speed for
/// every resonance peak of the given curves, with API 617's required margin and verdict, as a
/// Markdown table.
fn api684_table(speeds: &[f64], curves: &[(&str, &Vec<f64>, Exact)], op_hz: f64) -> Result<String> {
    let mut s = format!(
        "\nAPI 684 amplification factor (half-power method; peak and half-power speeds refined on the exact response), separation margin from the operating speed \
         {op_hz} Hz and API 617's required margin (none for AF < 2.5; else min(16 %, 17 %·(1 − 1/(AF − 1.5))) \
         below, min(26 %, 10 % + 17 %·(1 − 1/(AF − 1.5))) above):\n\n\
         | curve | critical speed | AF | SM | SM required | API 617 |\n|---|---|---|---|---|---|\n"
    );
    for (name, v, exact) in curves {
        for p in refined_peaks(speeds, v, *exact)? {
            let c = crate::standards::api617_check(&p, op_hz, op_hz);
            let af = c
                .amplification_factor
                .map(|a| format!("{a:.4}"))
                .unwrap_or_else(|| "–".into());
            let req = match (c.amplification_factor, c.required_margin) {
                (None, _) => "–".to_string(),
                (Some(a), _) if a < 2.5 => "none".to_string(),
                (_, Some(r)) => format!("{:.1} %", 100.0 * r),
                (_, None) => "–".to_string(),
            };
            let verdict = match c.pass {
                Some(true) => "pass",
                Some(false) => "FAIL",
                None => "AF unknown",
            };
            s.push_str(&format!(
                "| {name} | {:.4} Hz | {af} | {:.0} % | {req} | {verdict} |\n",
                p.speed_hz,
                100.0 * p.separation_margin(op_hz)
            ));
        }
    }
    Ok(s)
}

/// What the gain does at the bearing (`system::support`): support stiffness and damping,
/// passive and with the gain, at the open-loop critical speeds, and the pressure feedback read
/// as a throttle (paper §3.1.5).
fn support_reading(p: &ActuatorParams, gain: &Mat<f64>, at: &[(&str, f64)]) -> Result<String> {
    use crate::system::support::{support_coefficients, throttle_reading};
    let freqs: Vec<f64> = at.iter().map(|a| a.1).collect();
    let passive = support_coefficients(p, None, &freqs)?;
    let with = support_coefficients(p, Some(gain), &freqs)?;
    let mut md = String::from(
        "\nWhat the gain does at the bearing (`hydrorotor system support`): the actuator is a support \
         F = −(k + iωc)·x_L whose coefficients depend on the vibration frequency; at the open-loop \
         critical speeds\n\n\
         | critical | k passive | k with the gain | c passive | c with the gain |\n|---|---|---|---|---|\n",
    );
    for ((name, f), (o, c)) in at.iter().zip(passive.iter().zip(&with)) {
        md.push_str(&format!(
            "| {name}, {f:.1} Hz | {:.3e} N/m | {:.3e} N/m | {:.3e} N·s/m | {:.3e} N·s/m ({:.1}×) |\n",
            o.stiffness_n_per_m[0][0],
            c.stiffness_n_per_m[0][0],
            o.damping_n_s_per_m[0][0],
            c.damping_n_s_per_m[0][0],
            c.damping_n_s_per_m[0][0] / o.damping_n_s_per_m[0][0],
        ));
    }
    let t = throttle_reading(p, gain, 0)?;
    let low_hz = 1.0;
    let c_low = |k: Option<&Mat<f64>>| -> Result<f64> {
        Ok(support_coefficients(p, k, &[low_hz])?[0].damping_n_s_per_m[0][0])
    };
    let (c0, c1) = (c_low(None)?, c_low(Some(gain))?);
    let low = if c1 < c0 {
        "the controller trades part of that low-frequency damping for damping at the criticals"
    } else {
        "the controller adds damping at low frequency as well"
    };
    md.push_str(&format!(
        "\nThe pressure feedback K_p acts as a throttle between the chamber ports (§3.1.5): it adds \
         the leakage K_v·K_p = {:.3e} m⁵/(N·s) to the valve's K_pq = {:.3e}, so ω_K = K_pq/K* moves from \
         {:.1} Hz to {:.1} Hz (valve taken ideal). The passive chambers damp mainly below ω_K (an oil \
         damper A*²/K_pq that falls as 1/ω² above it); at {low_hz} Hz c is {c0:.3e} N·s/m passive and \
         {c1:.3e} N·s/m with the gain: {low}.\n",
        t.added_leakage_m5_per_n_s, t.valve_leakage_m5_per_n_s, t.omega_k_open_hz, t.omega_k_closed_hz
    ));
    Ok(md)
}

/// The loop margins of the controller (`system::margins`) at the design speed and their worst
/// over 5–250 Hz rotor speed.
fn margins_reading(ex: &ExampleRotor, p: &ActuatorParams, gain: &Mat<f64>, design_hz: f64) -> Result<String> {
    use crate::lti::margins::{disk_gain_range, disk_phase_deg, AtFrequency};
    use crate::system::margins::{loop_margins, MarginGrid};
    let grid = MarginGrid::default();
    let m = loop_margins(&ex.rotor, p, gain, design_hz, &grid)?;
    let c = &m.channels[0];
    let gm = |g: Option<AtFrequency>| match g {
        Some(g) => format!(
            "×{:.2} ({:.1} dB) at {:.1} Hz",
            g.value,
            20.0 * g.value.log10(),
            g.freq_hz
        ),
        None => "unbounded".into(),
    };
    let pm = match c.phase_margin_deg {
        Some(p) => format!("{:.1}° at {:.1} Hz", p.value.abs(), p.freq_hz),
        None => "— (no gain crossover)".into(),
    };
    let (lo, hi) = disk_gain_range(c.disk_margin.value);
    let mut worst_gm = f64::INFINITY;
    let mut worst_pm = f64::INFINITY;
    let mut worst_disk = (f64::INFINITY, 0.0);
    for i in 1..=50 {
        let speed = 5.0 * i as f64;
        let w = loop_margins(&ex.rotor, p, gain, speed, &grid)?;
        for ch in &w.channels {
            if let Some(g) = ch.upper_gain_margin {
                worst_gm = worst_gm.min(g.value);
            }
            if let Some(p) = ch.phase_margin_deg {
                worst_pm = worst_pm.min(p.value.abs());
            }
        }
        if w.mimo_disk_margin.value < worst_disk.0 {
            worst_disk = (w.mimo_disk_margin.value, speed);
        }
    }
    Ok(format!(
        "\nLoop margins (`hydrorotor system margins`, loop broken at the valve inputs, one axis with the \
         other closed) at the design speed {design_hz} Hz: gain margin {}, phase margin {pm}, disk margin \
         {:.3} (gain ×{lo:.2}…×{hi:.2}, phase ±{:.1}°), both inputs at once {:.3}. Over 5–250 Hz rotor speed \
         (every 5 Hz): smallest gain margin ×{worst_gm:.2} ({:.1} dB), smallest phase margin {worst_pm:.1}°, \
         smallest MIMO disk margin {:.3} (at {:.0} Hz).\n",
        gm(c.upper_gain_margin),
        c.disk_margin.value,
        disk_phase_deg(c.disk_margin.value),
        m.mimo_disk_margin.value,
        20.0 * worst_gm.log10(),
        worst_disk.0,
        worst_disk.1,
    ))
}

/// Fig. 10 a/b into `out_dir` (`fig10.csv`, `fig10.svg`) and the closed-loop numbers.
pub fn fig10(p: &ActuatorParams, out_dir: &Path) -> Result<Section> {
    let ex = default_rotor_two_mode()?;
    let full = default_rotor_full();
    let weights = DesignWeights::default();
    let design_hz = 100.0;
    let g = design_output_feedback(&ex.rotor, p, design_hz, &weights, None)?;
    let speeds: Vec<f64> = (1..=500).map(|i| 0.5 * i as f64).collect();
    let c = curves(&ex, p, &g.gain, &speeds)?;
    let cf = curves(&full, p, &g.gain, &speeds)?;
    let k = Some(&g.gain);
    let (ea_o, ea_c) = (exact_curve(&ex, p, None, 0), exact_curve(&ex, p, k, 0));
    let (ep_o, ep_c) = (exact_curve(&ex, p, None, 1), exact_curve(&ex, p, k, 1));
    let (fa_o, fa_c) = (exact_curve(&full, p, None, 0), exact_curve(&full, p, k, 0));
    let (fp_o, fp_c) = (exact_curve(&full, p, None, 1), exact_curve(&full, p, k, 1));
    // The plot and the CSV: the sweep plus points around every refined peak.
    let plot_speeds = refined_plot_speeds(
        &speeds,
        &[
            (&c.a_open, &ea_o),
            (&c.a_closed, &ea_c),
            (&c.phi_open, &ep_o),
            (&c.phi_closed, &ep_c),
        ],
    )?;
    let cp = curves(&ex, p, &g.gain, &plot_speeds)?;
    let cfp = curves(&full, p, &g.gain, &plot_speeds)?;
    // A₀, φ₀: the open-loop peaks, refined (the plot's points include them).
    let a0 = cp.a_open.iter().copied().fold(0.0, f64::max);
    let phi0 = cp.phi_open.iter().copied().fold(0.0, f64::max);
    let scale = |v: &[f64], s: f64| v.iter().map(|x| x / s).collect::<Vec<_>>();

    let mut t = CsvTable::new(&[
        "speed_hz",
        "a_open_m",
        "a_closed_m",
        "phi_open_rad",
        "phi_closed_rad",
        "a_open_scaled",
        "a_closed_scaled",
        "phi_open_scaled",
        "phi_closed_scaled",
        "a_closed_full_model_m",
        "phi_closed_full_model_rad",
    ]);
    for k in 0..plot_speeds.len() {
        t.push(vec![
            plot_speeds[k],
            cp.a_open[k],
            cp.a_closed[k],
            cp.phi_open[k],
            cp.phi_closed[k],
            cp.a_open[k] / a0,
            cp.a_closed[k] / a0,
            cp.phi_open[k] / phi0,
            cp.phi_closed[k] / phi0,
            cfp.a_closed[k],
            cfp.phi_closed[k],
        ]);
    }
    let csv = out_dir.join("fig10.csv");
    t.write(&csv)?;
    let panel_a = Panel::new(
        format!("a) runner displacement, A₀ = {a0:.3e} m (open-loop peak)"),
        "rotor frequency (Hz)",
        "A / A₀",
    )
    .with(Series::line(
        "without control",
        plot_speeds.clone(),
        scale(&cp.a_open, a0),
    ))
    .with(Series::line("with control", plot_speeds.clone(), scale(&cp.a_closed, a0)).dashed())
    .vline(design_hz, "controller designed here");
    let panel_b = Panel::new(
        format!("b) nutation angle, φ₀ = {phi0:.3e} rad (open-loop peak)"),
        "rotor frequency (Hz)",
        "φ / φ₀",
    )
    .with(Series::line(
        "without control",
        plot_speeds.clone(),
        scale(&cp.phi_open, phi0),
    ))
    .with(Series::line("with control", plot_speeds.clone(), scale(&cp.phi_closed, phi0)).dashed())
    .vline(design_hz, "controller designed here");
    let svg = out_dir.join("fig10.svg");
    crate::plot::write_svg(
        &svg,
        "Fig. 10: unbalanced rotor through the critical speeds",
        &[panel_a, panel_b],
        1,
    )?;

    let split = 120.0;
    let [ao1, _] = two_peaks(&speeds, &c.a_open, split, &ea_o)?;
    let [ac1, _] = two_peaks(&speeds, &c.a_closed, split, &ea_c)?;
    let [_, po2] = two_peaks(&speeds, &c.phi_open, split, &ep_o)?;
    let [_, pc2] = two_peaks(&speeds, &c.phi_closed, split, &ep_c)?;
    let [fo1, _] = two_peaks(&speeds, &cf.a_open, split, &fa_o)?;
    let [fc1, _] = two_peaks(&speeds, &cf.a_closed, split, &fa_c)?;
    let [_, fpo2] = two_peaks(&speeds, &cf.phi_open, split, &fp_o)?;
    let [_, fpc2] = two_peaks(&speeds, &cf.phi_closed, split, &fp_c)?;
    let sweep = stability_sweep(&ex.rotor, p, Some(&g.gain), &speeds)?;
    let margin = sweep
        .iter()
        .map(|s| s.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let sweep_full = stability_sweep(&full.rotor, p, Some(&g.gain), &speeds)?;
    let margin_full = sweep_full
        .iter()
        .map(|s| s.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let open_margin = stability_sweep(&ex.rotor, p, None, &speeds)?
        .iter()
        .map(|s| s.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let (_, j_lqr) = design_lqr(&ex.rotor, p, design_hz, &weights)?;
    let k = &g.gain;
    // A largest value at an end of the (part) sweep is not a resonance: labelled "beyond the
    // range", and a reduction against it is only a bound.
    let cell = |pk: &Peak, unit: &str| match pk {
        Peak::Resonance { speed_hz, value, .. } => format!("{value:.4e} {unit} at {speed_hz:.4} Hz"),
        Peak::BeyondRange { speed_hz, value } => {
            format!("≥ {value:.4e} {unit} — largest at {speed_hz:.1} Hz, the end of the range: the peak lies beyond the range")
        }
    };
    let row = |name: &str, o: Peak, cl: Peak, unit: &str| {
        let r = 100.0 * (1.0 - cl.value() / o.value());
        let red = match (o.beyond_range(), cl.beyond_range()) {
            (false, false) => format!("{r:.1} %"),
            (false, true) => format!("≤ {r:.1} % (the closed-loop peak is beyond the range)"),
            (true, false) => format!("≥ {r:.1} % (the open-loop peak is beyond the range)"),
            (true, true) => "— (both peaks beyond the range)".to_string(),
        };
        format!("| {name} | {} | {} | {red} |\n", cell(&o, unit), cell(&cl, unit))
    };
    let mut md = String::from(
        "## Fig. 10 — unbalanced rotor through the critical speeds, with and without control\n\n",
    );
    md.push_str(
        "Default rotor of Fig. 9 (`hydrorotor system example`): steel shaft on journal bearings with a 31 kg \
         runner at mid-span, the left bearing housing on the active chamber system (Fig. 6 data, x and y axes); two-mode \
         model (housing kept, two shapes per plane, Craig–Bampton). Unbalance 5·10⁻⁴ kg·m at the runner. \
         Controller: static output feedback `U_V = −K y`, y = [x_L, y_L, ẋ_L, ẏ_L, ΔP_Vx, ΔP_Vy] at the \
         actuator only, decentralised per axis, designed at 100 Hz by the LQ descent (Levine–Athans). \
         A₀, φ₀ = open-loop peaks of the runner displacement and nutation angle over 0.5–250 Hz.\n\n",
    );
    md.push_str(&format!(
        "A₀ = {a0:.4e} m, φ₀ = {phi0:.4e} rad (refined peaks; the plot and `fig10.csv` add points \
         around every resonance to the 0.5 Hz sweep, {} speeds in all).\n\n",
        plot_speeds.len()
    ));
    md.push_str(&format!(
        "Gain per axis: K_x = {:.4e} V/m, K_v = {:.4e} V·s/m, K_p = {:.4e} V/Pa ({} iterations, cost {:.4e} \
         from {:.4e} passive; full-state LQR bound {:.4e}).\n\n",
        k[(0, 0)],
        k[(0, 2)],
        k[(0, 4)],
        g.iterations,
        g.cost.unwrap_or(f64::NAN),
        g.initial_cost.unwrap_or(f64::NAN),
        j_lqr
    ));
    md.push_str("| peak | without control | with control | reduction |\n|---|---|---|---|\n");
    md.push_str(&row("A, bending critical (two-mode)", ao1, ac1, "m"));
    md.push_str(&row("φ, nutation critical (two-mode)", po2, pc2, "rad"));
    md.push_str(&row("A, bending critical (full model, same K)", fo1, fc1, "m"));
    md.push_str(&row(
        "φ, nutation critical (full model, same K)",
        fpo2,
        fpc2,
        "rad",
    ));
    let reading = |what: &str, o: Peak, cl: Peak| {
        if cl.beyond_range() || o.beyond_range() {
            return format!(
                "the {what} peak lies beyond the range ({}), so no reduction is claimed",
                if cl.beyond_range() {
                    "closed loop"
                } else {
                    "open loop"
                }
            );
        }
        let r = 1.0 - cl.value() / o.value();
        if r >= 0.5 {
            format!(
                "the {what} peak drops by {:.0} % — a considerable reduction, as the paper reports",
                100.0 * r
            )
        } else if r > 0.0 {
            format!(
                "the {what} peak drops by only {:.0} %, short of the paper's \"considerable reduction\"",
                100.0 * r
            )
        } else {
            format!("the {what} peak is not reduced ({:+.0} %)", -100.0 * r)
        }
    };
    md.push_str(&format!(
        "\nStability margin (max Re λ over 0.5–250 Hz): open loop {open_margin:.3} 1/s; closed loop \
         {margin:.3} 1/s (two-mode), {margin_full:.3} 1/s (full model). Actuator demand along the closed-loop \
         sweep: |U_V| ≤ {:.3} V, |ΔP_V| ≤ {:.3e} Pa.\n\n\
         Reading (two-mode model): {}; {}. With control the nutation resonance lies at {:.1} Hz \
         ({:.1} Hz without).\n\n\
         Files: `fig10.csv`, `fig10.svg`.\n",
        c.u_max_v,
        c.dp_max_pa,
        reading("bending", ao1, ac1),
        reading("nutation", po2, pc2),
        pc2.speed_hz(),
        po2.speed_hz()
    ));
    md.push_str(&support_reading(
        p,
        k,
        &[("bending", ao1.speed_hz()), ("nutation", po2.speed_hz())],
    )?);
    md.push_str(&margins_reading(&ex, p, k, design_hz)?);
    md.push_str(&super::fig10_range::range_comparison(&ex, p, k, design_hz)?.0);
    let design = crate::actuator::membrane::MembraneDesign::from_toml_str(
        MEMBRANE_DESIGN,
        "examples/membrane-design.toml",
    )?;
    let checker = crate::actuator::membrane::StressChecker::new(&design, &design.derive()?)?;
    let (so, sf_open) = min_membrane_sf(&c.open, &checker);
    let (sc, sf_closed) = min_membrane_sf(&c.closed, &checker);
    let verdict = |sf: f64| {
        if sf < 1.0 {
            "permitted stress/strain EXCEEDED"
        } else {
            "within the permitted values"
        }
    };
    md.push_str(&format!(
        "\nMembranes (the example design `examples/membrane-design.toml`, Fig. 6-like constants — the paper \
         gives no membrane geometry): smallest safety factor min(σ_perm/σ, ε_perm/ε) over the sweep, both \
         axes, one revolution per speed: open loop {sf_open:.3} at {so:.1} Hz ({}), closed loop {sf_closed:.3} \
         at {sc:.1} Hz ({}).\n",
        verdict(sf_open),
        verdict(sf_closed)
    ));
    md.push_str(&api684_table(
        &speeds,
        &[
            ("A open", &c.a_open, &ea_o),
            ("A closed", &c.a_closed, &ea_c),
            ("φ open", &c.phi_open, &ep_o),
            ("φ closed", &c.phi_closed, &ep_c),
        ],
        design_hz,
    )?);
    Ok(Section {
        markdown: md,
        files: vec![csv, svg],
        comparisons: Vec::new(),
    })
}
