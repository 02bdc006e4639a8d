//! `hydrorotor system design --speeds-hz A:B --speed-points N`: one static gain over a speed range
//! ([`hydrorotor::system::range`]), verified afterwards with the adaptive loop margins and the
//! closed-loop eigenvalues at every check speed.

use super::common::progress;
use super::system::{load_gain, load_model, DesignArgs};
use hydrorotor::system::control::{GainStructure, StaticGain};
use hydrorotor::system::coupled::{node_outputs, CoupledSystem, Measured};
use hydrorotor::system::margins::{loop_margins, MarginGrid};
use hydrorotor::system::range::{design_over_speeds, Feedback, RangeDesign, RangeOptions};
use hydrorotor::system::response::stability_sweep;
use hydrorotor::verdict::{Bound, Check, Verdict};
use hydrorotor::Result;
use rayon::prelude::*;

fn print_design(label: &str, d: &RangeDesign) {
    let ratios: Vec<String> = d
        .output_names
        .iter()
        .zip(d.peak_ratio.iter().zip(&d.peak_speed_hz))
        .map(|(n, (r, s))| {
            format!(
                "{n} {:.1} % of open loop (−{:.1} %, worst at {s} Hz)",
                100.0 * r,
                100.0 * (1.0 - r)
            )
        })
        .collect();
    eprintln!(
        "{label}: {}; |U_V| ≤ {:.3} V; disk margin on the design grid ≥ {:.3}; max Re λ = {:.4e} 1/s; {} iterations",
        ratios.join(", "),
        d.max_voltage_v,
        d.grid_disk_margin,
        d.max_re_per_s,
        d.iterations
    );
}

pub(super) fn design(a: &DesignArgs, check_speeds: &[f64]) -> anyhow::Result<()> {
    let spec = a.speeds_hz.as_deref().unwrap_or_default();
    let speeds = super::common::parse_speeds(
        "--speeds-hz",
        spec,
        spec.contains(':').then_some(a.speed_points),
        "--speed-points",
    )?;
    let (ex, act) = load_model(&a.model)?;
    let pairs = match a.node {
        Some(n) => node_outputs(&ex.rotor, &ex.runner, n)?,
        None => ex.runner.clone(),
    };
    let structure = a.structure.unwrap_or(GainStructure::Decentralised);
    let opts = RangeOptions {
        speeds_hz: speeds.clone(),
        margin_speeds: a.margin_speeds,
        disk_margin_floor: a.disk_margin_min,
        voltage_limit_v: a.voltage_limit_v,
        feedback: Feedback::Output(structure),
        ..Default::default()
    };
    // Names the user's flags in range errors.
    if let Err(e) = opts.validate() {
        anyhow::bail!("--disk-margin-min/--voltage-limit-v/--margin-speeds: {e}");
    }
    let start = load_gain(a.start.as_ref())?;
    let pb = progress((3 * opts.max_iterations) as u64, "range design");
    let d = design_over_speeds(
        &ex.rotor,
        &act,
        &pairs,
        &opts,
        start.as_ref().map(|g| &g.gain),
        &pb,
    )?;
    pb.finish();
    let mut g = StaticGain::given(d.gain.clone())?;
    g.design_speed_hz = None;
    eprintln!(
        "designed over {}–{} Hz ({} speeds)",
        speeds[0],
        speeds[speeds.len() - 1],
        speeds.len(),
    );
    print_design("output feedback", &d);
    if a.full_state_reference {
        let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::RadPerS(0.0), &[])?;
        let cy = cs.plant.c.subrows(0, Measured::COUNT).to_owned();
        let k0 = &d.gain * &cy;
        let fs = RangeOptions {
            feedback: Feedback::FullState,
            ..opts.clone()
        };
        let pb = progress((3 * opts.max_iterations) as u64, "full-state reference");
        let dfs = design_over_speeds(&ex.rotor, &act, &pairs, &fs, Some(&k0), &pb)?;
        pb.finish();
        print_design(
            "full-state reference (same constraints, started from the output gain)",
            &dfs,
        );
    }
    let verdict = verify(&ex.rotor, &act, &g, &d, check_speeds, &opts)?;
    super::common::finish_verdict(verdict, a.verdict.as_deref())?;
    super::common::write_or_stdout(a.out.as_deref(), &g.to_toml_string()?)?;
    if let Some(p) = &a.out {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Disk margin (adaptive grid) and stability at every check speed, as the design's verdict.
fn verify(
    rotor: &hydrorotor::rotor::RotorModel,
    act: &hydrorotor::actuator::ActuatorParams,
    g: &StaticGain,
    d: &RangeDesign,
    speeds: &[f64],
    opts: &RangeOptions,
) -> anyhow::Result<Verdict> {
    let pb = progress(speeds.len() as u64, "verifying margins");
    let grid = MarginGrid::default();
    let ms: Vec<Result<(f64, f64)>> = speeds
        .par_iter()
        .map(|&s| {
            let m = loop_margins(rotor, act, &g.gain, s, &grid)?;
            hydrorotor::progress::Progress::inc(&pb, 1);
            Ok((s, m.mimo_disk_margin.value))
        })
        .collect();
    pb.finish();
    let ms: Vec<(f64, f64)> = ms.into_iter().collect::<Result<_>>()?;
    let worst = ms
        .iter()
        .copied()
        .fold((f64::NAN, f64::INFINITY), |b, p| if p.1 < b.1 { p } else { b });
    let sweep = stability_sweep(rotor, act, Some(&g.gain), speeds)?;
    let least = hydrorotor::system::verdict::least_stable(&sweep);
    let (re_hz, max_re) = least
        .map(|p| (p.speed_hz, p.max_re_per_s))
        .unwrap_or((f64::NAN, f64::NAN));
    let (lo, hi) = (speeds[0], speeds[speeds.len() - 1]);
    let mut v = Verdict::new("system range design");
    v.push(Check::new(
        "closed-loop max Re λ over the check speeds (1/s)",
        max_re,
        Bound::AtMost,
        0.0,
        format!("the least stable closed-loop eigenvalue over {lo}–{hi} Hz ({} speeds), at {re_hz} Hz; ≥ 0: unstable there", speeds.len()),
    ));
    v.push(Check::new(
        "min MIMO disk margin over the check speeds",
        worst.1,
        Bound::AtLeast,
        opts.disk_margin_floor,
        format!(
            "the smallest MIMO disk margin (adaptive frequency grid) over {lo}–{hi} Hz, at {} Hz; below the floor the design grid missed a margin dip",
            worst.0
        ),
    ));
    v.push(Check::new(
        "max steady |U_V| over the design speeds (V)",
        d.max_voltage_v,
        Bound::AtMost,
        opts.voltage_limit_v * (1.0 + 1e-6),
        "the largest valve voltage of the steady unbalance response; above the limit the valve saturates and the linear results do not hold",
    ));
    for (name, r) in d.output_names.iter().zip(&d.peak_ratio) {
        v.push(Check::new(
            &format!("{name} peak, closed / open loop"),
            *r,
            Bound::AtMost,
            1.0,
            "the closed-loop unbalance peak over the design speeds relative to the open loop's; above 1 the controller makes this output worse",
        ));
    }
    if !v.checks[1].pass {
        v.hints.push(hydrorotor::verdict::Hint::about(
            "margin_speeds",
            "constrain the disk margin at more design speeds (--margin-speeds)",
        ));
    }
    Ok(v)
}
