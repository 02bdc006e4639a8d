//! `hydrorotor system design --speeds-hz A:B --speed-points N`: one static gain — or, with
//! `--controller-states N`, one dynamic controller — over a speed range
//! ([`hydrorotor::system::range`]), verified afterwards with the adaptive loop margins and the
//! closed-loop eigenvalues at every check speed.

use super::common::progress;
use super::system::{load_gain, DesignArgs, DynamicGoalArg};
use hydrorotor::system::control::{GainStructure, StaticGain};
use hydrorotor::system::controller::Controller;
use hydrorotor::system::coupled::{CoupledSystem, Measured};
use hydrorotor::system::margins::{loop_margins_with, MarginGrid};
use hydrorotor::system::range::{
    design_dynamic_over_speeds, design_over_speeds, Feedback, RangeDesign, RangeOptions,
};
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
    let joint =
        !a.schedule_points_hz.is_empty() && a.schedule_design == super::system::ScheduleDesignArg::Joint;
    if a.dynamic_goal.is_some() && a.controller_states == 0 && !joint {
        return Err(hydrorotor::Error::invalid(
            "--dynamic-goal",
            "goes with --controller-states N or a joint schedule design (--schedule-points-hz)",
        )
        .into());
    }
    let spec = a.speeds_hz.as_deref().unwrap_or_default();
    let speeds = super::common::parse_speeds(
        "--speeds-hz",
        spec,
        spec.contains(':').then_some(a.speed_points),
        "--speed-points",
    )?;
    let sm = super::system::load_model_at(
        &a.model,
        super::system::top_speed(&speeds).max(super::system::top_speed(check_speeds)),
    )?;
    sm.state_reduction(true);
    let pairs = match a.node {
        Some(n) => sm.node_outputs(n)?,
        None => sm.ex.runner.clone(),
    };
    let (ex, act) = (sm.ex, sm.act);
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
    if let Some(p) = &a.out {
        let want = if a.controller_states > 0 {
            super::common::OutFormat::Json
        } else {
            super::common::OutFormat::Toml
        };
        super::common::out_format("--out", p, &[want])?;
    }
    if a.controller_states > hydrorotor::system::range::MAX_CONTROLLER_STATES {
        anyhow::bail!(
            "--controller-states {} is out of range: 0 (static gain) to {}",
            a.controller_states,
            hydrorotor::system::range::MAX_CONTROLLER_STATES
        );
    }
    let start = load_gain(a.start.as_ref())?;
    if !a.schedule_points_hz.is_empty() {
        return schedule(
            a,
            &ex,
            &act,
            &pairs,
            &opts,
            start.as_ref().map(|g| &g.gain),
            check_speeds,
        );
    }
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
    if a.controller_states > 0 {
        let pb = progress((2 * opts.max_iterations) as u64, "dynamic controller");
        let goal = a.dynamic_goal.unwrap_or(DynamicGoalArg::EveryPair).into();
        let dd = design_dynamic_over_speeds(
            &ex.rotor,
            &act,
            &pairs,
            &opts,
            hydrorotor::system::range::DynamicOptions {
                n_states: a.controller_states,
                goal,
            },
            &d.gain,
            &pb,
        )?;
        pb.finish();
        print_design(
            &format!(
                "dynamic controller, {} states (from the static gain, same constraints, goal {})",
                a.controller_states,
                goal.as_str()
            ),
            &dd,
        );

        if dd
            .peak_ratio
            .iter()
            .zip(&d.peak_ratio)
            .all(|(r, r0)| (r - r0).abs() <= 1e-9 * r0)
        {
            println!(
                "the dynamic controller found nothing better than the static gain by goal {}: it is the static gain with {} idle states",
                goal.as_str(),
                a.controller_states
            );
        } else {
            println!(
                "against the static gain: {}",
                pair_changes(&dd.output_names, &d.peak_ratio, &dd.peak_ratio)
            );
        }
        let k = dd
            .controller
            .clone()
            .ok_or_else(|| anyhow::anyhow!("internal: a dynamic design without a controller"))?;
        print_authority_bound(&ex.rotor, &act, &pairs, &speeds, &dd, &opts)?;
        let ctl = Controller::Dynamic(Box::new(k.clone()));
        let verdict = verify(&ex.rotor, &act, &ctl, &dd, check_speeds, &opts)?;
        super::common::finish_verdict(verdict, a.verdict.as_deref())?;
        let text = k
            .to_file(&format!(
                "hydrorotor dynamic range controller, {} states, designed over {}–{} Hz ({} speeds), disk-margin floor {}, voltage limit {} V",
                a.controller_states,
                speeds[0],
                speeds[speeds.len() - 1],
                speeds.len(),
                opts.disk_margin_floor,
                opts.voltage_limit_v
            ))
            .to_json_string()?;
        super::common::write_or_stdout(a.out.as_deref(), &text)?;
        if let Some(p) = &a.out {
            eprintln!("wrote the {} to {}", ctl.describe(), p.display());
        }
        return Ok(());
    }
    print_authority_bound(&ex.rotor, &act, &pairs, &speeds, &d, &opts)?;
    let ctl = Controller::gain(g.gain.clone())?;
    let verdict = verify(&ex.rotor, &act, &ctl, &d, check_speeds, &opts)?;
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
    ctl: &Controller,
    d: &RangeDesign,
    speeds: &[f64],
    opts: &RangeOptions,
) -> anyhow::Result<Verdict> {
    let pb = progress(speeds.len() as u64, "verifying margins");
    let grid = MarginGrid::default();
    let ms: Vec<Result<(f64, f64)>> = speeds
        .par_iter()
        .map(|&s| {
            let m = loop_margins_with(rotor, act, ctl, s, &grid)?;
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
    let ev = hydrorotor::system::response::eigenvalue_sweep_with(rotor, act, Some(ctl), speeds)?;
    let sweep = hydrorotor::system::response::stability_points(speeds, &ev);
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
    if let Some(c) = hydrorotor::system::verdict::damping_check(
        super::system::least_damped_in_band(speeds, &ev),
        super::system::top_speed(speeds),
    ) {
        v.push(c);
    }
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
    if v.checks
        .iter()
        .any(|c| c.name.starts_with("min MIMO disk margin") && !c.pass)
    {
        v.hints.push(hydrorotor::verdict::Hint::about(
            "margin_speeds",
            "constrain the disk margin at more design speeds (--margin-speeds)",
        ));
    }
    Ok(v)
}

/// `system design --speeds-hz … --schedule-points-hz P1,P2,…`: a gain schedule
/// ([`hydrorotor::system::schedule::design_schedule`]), verified at every check speed between
/// the points with the interpolated gain (frozen-speed eigenvalues, adaptive MIMO disk margin,
/// unbalance peaks against the open loop).
fn schedule(
    a: &DesignArgs,
    ex: &hydrorotor::system::example::ExampleRotor,
    act: &hydrorotor::actuator::ActuatorParams,
    pairs: &[hydrorotor::system::OutputRow],
    opts: &RangeOptions,
    start: Option<&faer::Mat<f64>>,
    check_speeds: &[f64],
) -> anyhow::Result<()> {
    use hydrorotor::system::response::{ellipse_major, unbalance_response_with};
    use hydrorotor::system::schedule::{check_schedule, design_schedule};
    if let Some(p) = &a.out {
        super::common::out_format("--out", p, &[super::common::OutFormat::Toml])?;
    }
    let points = &a.schedule_points_hz;
    // Without --start, the constant gain over all speeds starts the first point (continuation).
    let constant;
    let start = match start {
        Some(k) => Some(k),
        None => {
            let pb = progress((3 * opts.max_iterations) as u64, "constant gain (start)");
            constant = design_over_speeds(&ex.rotor, act, pairs, opts, None, &pb)?.gain;
            pb.finish_and_clear();
            Some(&constant)
        }
    };
    let s = if a.schedule_design == super::system::ScheduleDesignArg::Joint {
        let goal = a.dynamic_goal.unwrap_or(DynamicGoalArg::EveryPair).into();
        let k0 = start.ok_or_else(|| anyhow::anyhow!("internal: no start gain"))?;
        let pb = progress((2 * opts.max_iterations) as u64, "schedule design (joint)");
        let sd = hydrorotor::system::range::design_schedule_over_speeds(
            &ex.rotor,
            act,
            pairs,
            opts,
            &hydrorotor::system::range::ScheduleOptions {
                points_hz: points.clone(),
                goal,
            },
            k0,
            &pb,
        )?;
        pb.finish();

        if sd.improved {
            println!(
                "schedule designed jointly over {} points (goal {}, {} iterations); against the constant gain: {}; |U_V| ≤ {:.3} V; disk margin on the design grid ≥ {:.3}",
                points.len(),
                goal.as_str(),
                sd.iterations,
                pair_changes(&sd.output_names, &sd.start_peak_ratio, &sd.peak_ratio),
                sd.max_voltage_v,
                sd.grid_disk_margin
            );
        } else {
            println!(
                "the joint schedule design found nothing better than the constant gain by goal {}: every point holds that gain",
                goal.as_str()
            );
        }
        sd.schedule
    } else {
        let pb = progress((3 * opts.max_iterations * points.len()) as u64, "schedule design");
        let s = design_schedule(&ex.rotor, act, pairs, points, opts, start, &pb)?;
        pb.finish();
        s
    };
    let ctl = Controller::schedule(s.clone())?;
    let pb = progress(check_speeds.len() as u64, "verifying the schedule");
    let checks = check_schedule(&ex.rotor, act, &s, check_speeds)?;
    pb.finish_and_clear();
    let nop = hydrorotor::progress::NoProgress;
    let open = unbalance_response_with(&ex.rotor, act, None, pairs, check_speeds, &nop)?;
    let closed = unbalance_response_with(&ex.rotor, act, Some(&ctl), pairs, check_speeds, &nop)?;
    let ev = hydrorotor::system::response::eigenvalue_sweep_with(&ex.rotor, act, Some(&ctl), check_speeds)?;
    let (lo, hi) = (check_speeds[0], check_speeds[check_speeds.len() - 1]);
    let mut v = Verdict::new("system schedule design");
    let worst_re = checks.iter().fold((f64::NAN, f64::NEG_INFINITY), |b, c| {
        if c.max_re_per_s > b.1 {
            (c.speed_hz, c.max_re_per_s)
        } else {
            b
        }
    });
    v.push(Check::new(
        "closed-loop max Re λ over the check speeds (1/s)",
        worst_re.1,
        Bound::AtMost,
        0.0,
        format!(
            "the interpolated gain frozen at each of {} speeds over {lo}–{hi} Hz, least stable at {} Hz",
            check_speeds.len(),
            worst_re.0
        ),
    ));
    if let Some(c) = hydrorotor::system::verdict::damping_check(
        super::system::least_damped_in_band(check_speeds, &ev),
        super::system::top_speed(check_speeds),
    ) {
        v.push(c);
    }
    let worst_dm = checks.iter().fold((f64::NAN, f64::INFINITY), |b, c| {
        if c.disk_margin < b.1 {
            (c.speed_hz, c.disk_margin)
        } else {
            b
        }
    });
    v.push(Check::new(
        "min MIMO disk margin over the check speeds",
        worst_dm.1,
        Bound::AtLeast,
        opts.disk_margin_floor,
        format!(
            "adaptive frequency grid, the interpolated gain at each check speed; smallest at {} Hz",
            worst_dm.0
        ),
    ));
    let vmax = closed
        .voltage
        .iter()
        .map(|u| u[0].norm().max(u[1].norm()))
        .fold(0.0, f64::max);
    v.push(Check::new(
        "max steady |U_V| over the check speeds (V)",
        vmax,
        Bound::AtMost,
        opts.voltage_limit_v * (1.0 + 1e-6),
        "the largest valve voltage of the steady unbalance response with the interpolated gain",
    ));
    // Output pairs: the node's (x, y), (α, β) (outputs 6…), then the bearing (x_L, y_L).
    let mut pair_idx: Vec<(String, usize, usize)> = (0..pairs.len() / 2)
        .map(|k| {
            (
                format!("{}/{}", pairs[2 * k].name, pairs[2 * k + 1].name),
                6 + 2 * k,
                7 + 2 * k,
            )
        })
        .collect();
    pair_idx.push(("x_L/y_L".into(), 0, 1));
    for (name, ix, iy) in pair_idx {
        let peak = |r: &hydrorotor::system::response::UnbalanceResponse| {
            r.outputs
                .iter()
                .map(|o| ellipse_major(o[ix], o[iy]))
                .fold(0.0, f64::max)
        };
        let ratio = peak(&closed) / peak(&open);
        eprintln!(
            "{name}: closed-loop peak {:.1} % of the open loop's (−{:.1} %)",
            100.0 * ratio,
            100.0 * (1.0 - ratio)
        );
        v.push(Check::new(
            &format!("{name} peak, closed / open loop"),
            ratio,
            Bound::AtMost,
            1.0,
            "the closed-loop unbalance peak over the check speeds relative to the open loop's",
        ));
    }
    super::common::finish_verdict(v, a.verdict.as_deref())?;
    let file = ctl
        .to_schedule_file()
        .ok_or_else(|| anyhow::anyhow!("internal: not a schedule"))?;
    super::common::write_or_stdout(a.out.as_deref(), &hydrorotor::io::to_toml_string(&file)?)?;
    if let Some(p) = &a.out {
        eprintln!("wrote the {} to {}", ctl.describe(), p.display());
    }
    Ok(())
}

/// The actuator-authority bound ([`hydrorotor::system::bound`]) beside the design's ratios: how
/// far any linear controller within the voltage limit could go on the node's output pairs.
fn print_authority_bound(
    rotor: &hydrorotor::rotor::RotorModel,
    act: &hydrorotor::actuator::ActuatorParams,
    pairs: &[hydrorotor::system::OutputRow],
    speeds: &[f64],
    d: &RangeDesign,
    opts: &RangeOptions,
) -> Result<()> {
    let positive: Vec<f64> = speeds.iter().copied().filter(|s| *s > 0.0).collect();
    if positive.is_empty() || pairs.len() < 2 {
        return Ok(());
    }
    let b = hydrorotor::system::bound::authority_bound(rotor, act, pairs, &positive, opts.voltage_limit_v)?;
    let design_worst = d
        .output_names
        .iter()
        .zip(&d.peak_ratio)
        .filter(|(n, _)| b.pairs.contains(n))
        .map(|(_, r)| *r)
        .fold(0.0, f64::max);
    // Each pair alone: what the actuator could do for one output if the others were let go.
    let alone: Vec<String> = pairs
        .chunks(2)
        .map(|pair| -> Result<String> {
            let one = hydrorotor::system::bound::authority_bound(
                rotor,
                act,
                pair,
                &positive,
                opts.voltage_limit_v,
            )?;
            Ok(format!(
                "{} alone ≥ {:.2} %",
                one.pairs[0],
                100.0 * one.ratio_lower_bound
            ))
        })
        .collect::<Result<_>>()?;
    eprintln!(
        "actuator-authority bound: no linear controller (static, scheduled or dynamic) within ±{} V brings every one of {} below {:.2} % of its open-loop peak (certified lower bound, set at {} Hz); this design's worst of them: {:.2} %{}",
        opts.voltage_limit_v,
        b.pairs.join(", "),
        100.0 * b.ratio_lower_bound,
        b.at_speed_hz,
        100.0 * design_worst,
        if b.ratio_lower_bound > 0.1 {
            " — a −90 % target on all of them is out of the actuator's reach"
        } else {
            " — the actuator's authority does not exclude −90 %: the controller structure and the margin floor limit the design"
        }
    );
    eprintln!("  per output pair: {}", alone.join(", "));
    Ok(())
}

/// `name a % → b %` for each output pair, from the start's peak ratios to the result's.
fn pair_changes(names: &[String], from: &[f64], to: &[f64]) -> String {
    names
        .iter()
        .zip(from.iter().zip(to))
        .map(|(n, (r0, r))| format!("{n} {:.1} % → {:.1} %", 100.0 * r0, 100.0 * r))
        .collect::<Vec<_>>()
        .join(", ")
}
