//! One gain over the whole speed range (system::range) on the full default rotor: peak
//! reductions against the open loop and against the paper's single-speed design, disk margins
//! (adaptive grid, independent of the design's grid) and stability at every check speed, the
//! voltage limit.

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::example::default_rotor_full;
use hydrorotor::system::margins::{loop_margins, MarginGrid};
use hydrorotor::system::range::{design_over_speeds, RangeOptions};
use hydrorotor::system::response::{ellipse_major, stability_sweep, unbalance_response, UnbalanceResponse};
use rayon::prelude::*;

/// (bending peak of the runner displacement below 120 Hz, nutation peak of the runner tilt
/// above 120 Hz, largest |U_V|).
fn peaks(r: &UnbalanceResponse) -> (f64, f64, f64) {
    let mut out = (0.0f64, 0.0f64, 0.0f64);
    for ((s, o), v) in r.speeds_hz.iter().zip(&r.outputs).zip(&r.voltage) {
        if *s < 120.0 {
            out.0 = out.0.max(ellipse_major(o[6], o[7]));
        } else {
            out.1 = out.1.max(ellipse_major(o[8], o[9]));
        }
        out.2 = out.2.max(v[0].norm().max(v[1].norm()));
    }
    out
}

#[test]
fn one_gain_over_the_run_up_of_the_full_rotor() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_full();
    let opts = RangeOptions {
        speeds_hz: (1..=125).map(|i| 2.0 * i as f64).collect(),
        ..Default::default()
    };
    let d = design_over_speeds(&ex.rotor, &act, &ex.runner, &opts, None, &NoProgress).unwrap();
    println!(
        "range design: ratios {:?} at {:?} Hz, grid disk margin {:.3}, |U| {:.3} V, {} iterations, K = {:?}",
        d.peak_ratio, d.peak_speed_hz, d.grid_disk_margin, d.max_voltage_v, d.iterations, d.gain
    );
    // Verification on a finer grid than the design's, with the library's own analyses.
    let fine: Vec<f64> = (1..=500).map(|i| 0.5 * i as f64).collect();
    let open = unbalance_response(&ex.rotor, &act, None, &ex.runner, &fine, &NoProgress).unwrap();
    let closed = unbalance_response(&ex.rotor, &act, Some(&d.gain), &ex.runner, &fine, &NoProgress).unwrap();
    let single = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let paper = unbalance_response(
        &ex.rotor,
        &act,
        Some(&single.gain),
        &ex.runner,
        &fine,
        &NoProgress,
    )
    .unwrap();
    let (b0, n0, _) = peaks(&open);
    let (b1, n1, u1) = peaks(&closed);
    let (bp, np, _) = peaks(&paper);
    println!(
        "bending −{:.1} % (100 Hz design −{:.1} %), nutation −{:.1} % (100 Hz design −{:.1} %), |U_V| ≤ {u1:.3} V",
        100.0 * (1.0 - b1 / b0),
        100.0 * (1.0 - bp / b0),
        100.0 * (1.0 - n1 / n0),
        100.0 * (1.0 - np / n0)
    );
    // Measured (this commit, 2 Hz design grid): bending −88.2 % (100 Hz design −88.4 %),
    // nutation −75.6 % (100 Hz design −74.5 %). The design minimises the worst peak ratio, so it
    // must beat the single-speed design on the worse of the two and keep the voltage limit.
    assert!(
        (b1 / b0).max(n1 / n0) < (bp / b0).max(np / n0),
        "range design does not beat the 100 Hz design on the worst peak"
    );
    assert!(
        b1 < 0.15 * b0,
        "bending peak only −{:.1} %",
        100.0 * (1.0 - b1 / b0)
    );
    assert!(u1 <= opts.voltage_limit_v * (1.0 + 1e-9), "|U_V| = {u1} V");
    let worst_re = stability_sweep(&ex.rotor, &act, Some(&d.gain), &fine)
        .unwrap()
        .iter()
        .map(|p| p.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst_re < 0.0, "unstable: max Re λ = {worst_re}");
    // MIMO disk margin by the adaptive grid of system::margins at every 5 Hz of 0.5–250 Hz.
    let check: Vec<f64> = std::iter::once(0.5)
        .chain((1..=50).map(|i| 5.0 * i as f64))
        .collect();
    let dm = check
        .par_iter()
        .map(|&s| {
            loop_margins(&ex.rotor, &act, &d.gain, s, &MarginGrid::default())
                .unwrap()
                .mimo_disk_margin
                .value
        })
        .reduce(|| f64::INFINITY, f64::min);
    println!("verified MIMO disk margin ≥ {dm:.3} over 0.5–250 Hz");
    assert!(dm >= opts.disk_margin_floor, "disk margin {dm}");
}

/// Peak over the speeds of the whirl-orbit major semi-axis of the outputs (ix, iy).
fn pair_peak(r: &UnbalanceResponse, ix: usize, iy: usize) -> f64 {
    r.outputs
        .iter()
        .map(|o| ellipse_major(o[ix], o[iy]))
        .fold(0.0, f64::max)
}

#[test]
fn dynamic_controller_over_the_run_up_is_at_least_as_good_as_the_static_gain() {
    // The dynamic range design (4 states, started from the static range design), for both
    // goals, on the full rotor: what it reports is checked against the closed loop that system::dynamic assembles
    // on its own (DynamicController::closed_loop, a different code path from the design's
    // augmented static gain), and against the static design it started from.
    use hydrorotor::system::controller::Controller;
    use hydrorotor::system::margins::loop_margins_with;
    use hydrorotor::system::range::{design_dynamic_over_speeds, DynamicGoal, DynamicOptions};
    use hydrorotor::system::response::{eigenvalue_sweep_with, unbalance_response_with};
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_full();
    let opts = RangeOptions {
        speeds_hz: (1..=125).map(|i| 2.0 * i as f64).collect(),
        ..Default::default()
    };
    let d = design_over_speeds(&ex.rotor, &act, &ex.runner, &opts, None, &NoProgress).unwrap();
    let worst = |r: &[f64]| r.iter().copied().fold(0.0, f64::max);
    for goal in [DynamicGoal::EveryPair, DynamicGoal::Worst] {
        let dd = design_dynamic_over_speeds(
            &ex.rotor,
            &act,
            &ex.runner,
            &opts,
            DynamicOptions { n_states: 4, goal },
            &d.gain,
            &NoProgress,
        )
        .unwrap();
        let ctl = Controller::Dynamic(Box::new(dd.controller.clone().expect("a dynamic controller")));
        println!(
            "goal {}: static: ratios {:?}, objective {:?}; dynamic (4 states): ratios {:?} at {:?} Hz, objective {:?}, grid disk margin {:.3}, |U| {:.3} V, {} iterations",
            goal.as_str(), d.peak_ratio, d.objective, dd.peak_ratio, dd.peak_speed_hz, dd.objective, dd.grid_disk_margin, dd.max_voltage_v, dd.iterations
        );
        // The design keeps its BFGS result only if it beats the embedded static design by the
        // goal's measure; here it must (strictly better, not the fallback). EveryPair: every
        // pair's peak ratio below the static design's; Worst: the worst ratio below.
        assert!(dd.objective.1 < dd.objective.0, "objective {:?}", dd.objective);
        match goal {
            DynamicGoal::EveryPair => {
                for (o, (r, r0)) in dd.peak_ratio.iter().zip(&d.peak_ratio).enumerate() {
                    assert!(r < r0, "{}: dynamic {r} vs static {r0}", dd.output_names[o]);
                }
            }
            DynamicGoal::Worst => assert!(
                worst(&dd.peak_ratio) < worst(&d.peak_ratio),
                "dynamic worst ratio {} vs static {}",
                worst(&dd.peak_ratio),
                worst(&d.peak_ratio)
            ),
        }
        // Every closed-loop pole keeps the verdicts' damping floor at the design speeds.
        let cl = eigenvalue_sweep_with(&ex.rotor, &act, Some(&ctl), &opts.speeds_hz).unwrap();
        let zeta = cl
            .iter()
            .flatten()
            .map(|l| -l.re / l.norm())
            .fold(f64::INFINITY, f64::min);
        assert!(zeta >= 0.005 * (1.0 - 1e-9), "least closed-loop damping {zeta}");
        // The independently assembled closed loop gives the ratios the design reports (both are
        // one complex solve per speed of the same closed loop in different coordinates: 1e-8).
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
        for (o, (ix, iy)) in [(6, 7), (8, 9), (0, 1)].into_iter().enumerate() {
            let r = pair_peak(&closed, ix, iy) / pair_peak(&open, ix, iy);
            assert!(
                (r - dd.peak_ratio[o]).abs() <= 1e-8 * r,
                "{}: closed loop {r} vs design {}",
                dd.output_names[o],
                dd.peak_ratio[o]
            );
        }
        let vmax = closed
            .voltage
            .iter()
            .map(|u| u[0].norm().max(u[1].norm()))
            .fold(0.0, f64::max);
        assert!(
            (vmax - dd.max_voltage_v).abs() <= 1e-8 * vmax,
            "|U| {vmax} vs {}",
            dd.max_voltage_v
        );
        assert!(vmax <= opts.voltage_limit_v * (1.0 + 1e-9), "|U_V| = {vmax} V");
        // Stable at every 0.5 Hz, and the MIMO disk margin (adaptive grid) above the floor at every
        // 5 Hz of 0.5–250 Hz.
        let fine: Vec<f64> = (1..=500).map(|i| 0.5 * i as f64).collect();
        let worst_re = eigenvalue_sweep_with(&ex.rotor, &act, Some(&ctl), &fine)
            .unwrap()
            .iter()
            .flatten()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst_re < 0.0, "unstable: max Re λ = {worst_re}");
        let check: Vec<f64> = std::iter::once(0.5)
            .chain((1..=50).map(|i| 5.0 * i as f64))
            .collect();
        let dm = check
            .par_iter()
            .map(|&s| {
                loop_margins_with(&ex.rotor, &act, &ctl, s, &MarginGrid::default())
                    .unwrap()
                    .mimo_disk_margin
                    .value
            })
            .reduce(|| f64::INFINITY, f64::min);
        println!(
            "{}: verified MIMO disk margin ≥ {dm:.3} over 0.5–250 Hz, max Re λ {worst_re:.3e} 1/s",
            goal.as_str()
        );
        assert!(dm >= opts.disk_margin_floor, "disk margin {dm}");
    }
}
