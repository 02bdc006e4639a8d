//! Gain scheduling (system::schedule) against independent constructions: the frozen-speed
//! check between design points equals the eigenvalues of the measured plant closed through a
//! hand-interpolated gain (`StateSpace::feedback`), and the run-up with a schedule equals the
//! run-up with the constant gain the schedule gives at that speed.

use faer::Mat;
use hydrorotor::actuator::nonlinear::NonlinearParams;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::coupled::CoupledSystem;
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::range::RangeOptions;
use hydrorotor::system::runup::{run_up, run_up_scheduled, RunUpSpec};
use hydrorotor::system::schedule::{check_schedule, design_schedule, GainSchedule};

fn schedule() -> GainSchedule {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let w = DesignWeights::default();
    let g1 = design_output_feedback(&ex.rotor, &act, 50.0, &w, None)
        .unwrap()
        .gain;
    let g2 = design_output_feedback(&ex.rotor, &act, 190.0, &w, None)
        .unwrap()
        .gain;
    GainSchedule {
        speeds_hz: vec![50.0, 190.0],
        gains: vec![g1, g2],
    }
}

#[test]
fn frozen_check_between_points_equals_hand_interpolated_feedback() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let s = schedule();
    let speeds = [20.0, 80.0, 120.0, 170.0, 240.0];
    let chk = check_schedule(&ex.rotor, &act, &s, &speeds).unwrap();
    for c in &chk {
        // Independent: w by hand, clamped at the ends; the measured plant closed by
        // StateSpace::feedback (u = −K y).
        let w = ((c.speed_hz - 50.0) / 140.0).clamp(0.0, 1.0);
        let k = Mat::from_fn(2, 6, |i, j| {
            (1.0 - w) * s.gains[0][(i, j)] + w * s.gains[1][(i, j)]
        });
        let cs = CoupledSystem::new(
            &ex.rotor,
            &act,
            hydrorotor::units::RadPerS(std::f64::consts::TAU * c.speed_hz),
            &[],
        )
        .unwrap();
        let cl = cs.measured_plant().unwrap().feedback(&k).unwrap();
        let re = cl.spectral_abscissa().unwrap();
        println!(
            "{} Hz: max Re λ {:.4} (independent {re:.4}), disk margin {:.3}",
            c.speed_hz, c.max_re_per_s, c.disk_margin
        );
        // Same matrix by two assemblies, eigenvalues to ~1e-12 of |λ|max; limit 1e-9 relative
        // to the spectral radius scale (~1e4 1/s) → 1e-5 1/s.
        assert!((re - c.max_re_per_s).abs() <= 1e-5, "{} Hz", c.speed_hz);
        assert!(c.max_re_per_s < 0.0 && c.disk_margin > 0.0);
    }
}

#[test]
fn run_up_with_a_schedule_equals_constant_gain_at_constant_speed() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let s = schedule();
    for nonlinear in [None, Some(NonlinearParams::assumed_defaults())] {
        let spec = RunUpSpec {
            start_hz: 120.0,
            end_hz: 120.0,
            duration_s: 0.05,
            samples_per_rev: 8,
            voltage_limit_v: None,
            rtol: 1e-7,
            nonlinear,
        };
        let a = run_up_scheduled(&ex.rotor, &act, Some(&s), &ex.runner, &spec, &NoProgress).unwrap();
        let b = run_up(
            &ex.rotor,
            &act,
            Some(&s.gain_at(120.0)),
            &ex.runner,
            &spec,
            &NoProgress,
        )
        .unwrap();
        // The same right-hand side evaluated the same way: identical trajectories.
        assert_eq!(a.outputs, b.outputs);
        assert_eq!(a.voltage, b.voltage);
    }
}

#[test]
fn designed_schedule_is_stable_along_the_run_up() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let opts = RangeOptions {
        speeds_hz: (1..=25).map(|i| 10.0 * i as f64).collect(),
        margin_speeds: 4,
        max_iterations: 25,
        margin_grid_points: 200,
        ..Default::default()
    };
    let s = design_schedule(
        &ex.rotor,
        &act,
        &ex.runner,
        &[50.0, 190.0],
        &opts,
        None,
        &NoProgress,
    )
    .unwrap();
    let between: Vec<f64> = (0..=24).map(|i| 5.0 + 10.0 * i as f64).collect();
    let chk = check_schedule(&ex.rotor, &act, &s, &between).unwrap();
    let worst = chk.iter().map(|c| c.disk_margin).fold(f64::INFINITY, f64::min);
    let re = chk
        .iter()
        .map(|c| c.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "schedule: frozen-speed max Re λ {re:.4} 1/s, min disk margin {worst:.3} between the design speeds"
    );
    assert!(re < 0.0);
    // Run-up 0 → 250 Hz in 1 s with the linear actuator: bounded (|U_V| below 10 V).
    let spec = RunUpSpec {
        start_hz: 0.0,
        end_hz: 250.0,
        duration_s: 1.0,
        samples_per_rev: 8,
        voltage_limit_v: None,
        rtol: 1e-5,
        nonlinear: None,
    };
    let r = run_up_scheduled(&ex.rotor, &act, Some(&s), &ex.runner, &spec, &NoProgress).unwrap();
    let umax = r
        .voltage
        .iter()
        .map(|v| v[0].abs().max(v[1].abs()))
        .fold(0.0, f64::max);
    println!("scheduled run-up: |U_V| ≤ {umax:.3} V");
    assert!(umax < 10.0);
}

/// The joint schedule design (every point's gain at once, each speed seeing the interpolated
/// gain) on the two-mode rotor: it starts from the constant range design at both points and
/// must beat it on every pair (goal every-pair); what it reports equals the closed loop that
/// `unbalance_response_with` assembles with the schedule as a controller (1e-8: the same
/// complex solves in other coordinates), and the interpolated gain is stable at every 2.5 Hz
/// with MIMO disk margin ≥ 0.5 (adaptive grid) at every 10 Hz.
#[test]
fn joint_schedule_beats_the_constant_gain_on_every_pair() {
    use hydrorotor::system::controller::Controller;
    use hydrorotor::system::range::{
        design_over_speeds, design_schedule_over_speeds, DynamicGoal, ScheduleOptions,
    };
    use hydrorotor::system::response::unbalance_response_with;
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let opts = RangeOptions {
        speeds_hz: (0..50).map(|i| 2.0 + 248.0 * i as f64 / 49.0).collect(),
        ..Default::default()
    };
    let c = design_over_speeds(&ex.rotor, &act, &ex.runner, &opts, None, &NoProgress).unwrap();
    let so = ScheduleOptions {
        points_hz: vec![60.0, 180.0],
        goal: DynamicGoal::EveryPair,
    };
    let sd =
        design_schedule_over_speeds(&ex.rotor, &act, &ex.runner, &opts, &so, &c.gain, &NoProgress).unwrap();
    println!(
        "constant {:?} → joint schedule {:?}, {} iterations, grid margin {:.3}, |U| {:.3} V",
        c.peak_ratio, sd.peak_ratio, sd.iterations, sd.grid_disk_margin, sd.max_voltage_v
    );
    assert!(sd.improved);
    for (o, (r, r0)) in sd.peak_ratio.iter().zip(&c.peak_ratio).enumerate() {
        assert!(r < r0, "{}: schedule {r} vs constant {r0}", sd.output_names[o]);
        assert!(
            (sd.start_peak_ratio[o] - r0).abs() <= 1e-9 * r0,
            "start is not the constant gain"
        );
    }
    let ctl = Controller::schedule(sd.schedule.clone()).unwrap();
    let open =
        unbalance_response_with(&ex.rotor, &act, None, &ex.runner, &opts.speeds_hz, &NoProgress).unwrap();
    let closed = unbalance_response_with(
        &ex.rotor,
        &act,
        Some(&ctl),
        &ex.runner,
        &opts.speeds_hz,
        &NoProgress,
    )
    .unwrap();
    let peak = |r: &hydrorotor::system::response::UnbalanceResponse, ix: usize, iy: usize| {
        (0..r.speeds_hz.len())
            .map(|k| hydrorotor::system::response::ellipse_major(r.outputs[k][ix], r.outputs[k][iy]))
            .fold(0.0, f64::max)
    };
    for (o, (ix, iy)) in [(6, 7), (8, 9), (0, 1)].into_iter().enumerate() {
        let r = peak(&closed, ix, iy) / peak(&open, ix, iy);
        assert!(
            (r - sd.peak_ratio[o]).abs() <= 1e-8 * r,
            "{}: {r} vs {}",
            sd.output_names[o],
            sd.peak_ratio[o]
        );
    }
    let fine: Vec<f64> = (1..=100).map(|i| 2.5 * i as f64).collect();
    let chk = check_schedule(&ex.rotor, &act, &sd.schedule, &fine).unwrap();
    assert!(
        chk.iter().all(|c| c.max_re_per_s < 0.0),
        "unstable between the points"
    );
    let dm = chk
        .iter()
        .filter(|c| (c.speed_hz / 10.0).fract() == 0.0)
        .map(|c| c.disk_margin)
        .fold(f64::INFINITY, f64::min);
    assert!(dm >= 0.5, "disk margin {dm}");
}
