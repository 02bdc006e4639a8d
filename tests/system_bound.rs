//! The actuator-authority bound (system::bound): its certificate closes, no feasible voltage
//! found by independent random search (on a separately evaluated transfer function) beats it,
//! and real controllers — a static gain, a range design, an LQG controller — never beat it.

use faer::Mat;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::rng::Xoshiro256;
use hydrorotor::system::bound::authority_bound;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::controller::Controller;
use hydrorotor::system::coupled::{CoupledSystem, Measured};
use hydrorotor::system::dynamic::{design_lqg, DEFAULT_NOISE_RATIO};
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::response::{ellipse_major, unbalance_response_with};
use num_complex::Complex64;
use std::f64::consts::TAU;

#[test]
fn bound_certificate_closes_and_random_search_does_not_beat_it() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let speeds: Vec<f64> = (1..=50).map(|i| 5.0 * i as f64).collect();
    let b = authority_bound(&ex.rotor, &act, &ex.runner, &speeds, 1.0).unwrap();
    println!(
        "bound {:.4e} at {} Hz; pairs {:?}, open peaks {:?}",
        b.ratio_lower_bound, b.at_speed_hz, b.pairs, b.open_peaks
    );
    for s in &b.speeds {
        // The ellipsoid's gap after its cuts: 1e-6 relative (4 variables, 600 cuts).
        assert!(s.lower <= s.upper && s.upper - s.lower <= 1e-6 * s.upper, "{s:?}");
        assert!(s.voltage_v <= 1.0 + 1e-12);
    }
    // Random feasible voltages at three speeds, the objective from plant_with_forces evaluated
    // densely (another route than the bound's balanced solve): none below the lower bound.
    let u = ex.rotor.unbalance();
    let f = ex.rotor.n_dof();
    let mut rng = Xoshiro256::seed_from_u64(17);
    for &k in &[9usize, 19, 39] {
        let sp = speeds[k];
        let omega = TAU * sp;
        let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::RadPerS(omega), &ex.runner).unwrap();
        let g = cs
            .plant_with_forces(None)
            .unwrap()
            .eval_dense(Complex64::new(0.0, omega))
            .unwrap();
        let p0 = Measured::COUNT;
        let resp = |v: [Complex64; 2], row: usize| {
            g[(p0 + row, 0)] * v[0]
                + g[(p0 + row, 1)] * v[1]
                + (0..f).map(|c| g[(p0 + row, 2 + c)] * u[c]).sum::<Complex64>() * omega * omega
        };
        let obj = |v: [Complex64; 2]| {
            (0..2)
                .map(|o| ellipse_major(resp(v, 2 * o), resp(v, 2 * o + 1)) / b.open_peaks[o])
                .fold(0.0, f64::max)
        };
        let mut best = f64::INFINITY;
        for _ in 0..20_000 {
            let v = [0, 1].map(|_| Complex64::from_polar(rng.uniform().sqrt(), TAU * rng.uniform()));
            best = best.min(obj(v));
        }
        let s = b.speeds[k];
        println!(
            "{sp} Hz: bound [{:.6e}, {:.6e}], random search {best:.6e}",
            s.lower, s.upper
        );
        // Two routes to the same transfer function: 1e-9 relative.
        assert!(best >= s.lower * (1.0 - 1e-9), "{sp} Hz: {best} < {}", s.lower);
    }
}

#[test]
fn real_controllers_never_beat_the_bound() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let speeds: Vec<f64> = (1..=50).map(|i| 5.0 * i as f64).collect();
    let b = authority_bound(&ex.rotor, &act, &ex.runner, &speeds, 1.0).unwrap();
    let w = DesignWeights::default();
    let k100 = design_output_feedback(&ex.rotor, &act, 100.0, &w, None)
        .unwrap()
        .gain;
    let lqg = design_lqg(&ex.rotor, &act, 100.0, &w, DEFAULT_NOISE_RATIO).unwrap();
    let big: Mat<f64> = &k100 * 3.0;
    for ctl in [
        Controller::gain(k100.clone()).unwrap(),
        Controller::gain(big).unwrap(),
        Controller::Dynamic(Box::new(lqg)),
    ] {
        let r =
            unbalance_response_with(&ex.rotor, &act, Some(&ctl), &ex.runner, &speeds, &NoProgress).unwrap();
        let mut worst: f64 = 0.0;
        for (k, s) in b.speeds.iter().enumerate() {
            let o = &r.outputs[k];
            let ratio = (0..2)
                .map(|p| ellipse_major(o[6 + 2 * p], o[7 + 2 * p]) / b.open_peaks[p])
                .fold(0.0, f64::max);
            let volt = r.voltage[k][0].norm().max(r.voltage[k][1].norm());
            worst = worst.max(ratio);
            if volt <= 1.0 {
                assert!(
                    ratio >= s.lower * (1.0 - 1e-9),
                    "{} at {} Hz: ratio {ratio} below the bound {}",
                    ctl.describe(),
                    s.speed_hz,
                    s.lower
                );
            }
        }
        println!(
            "{}: worst ratio {worst:.4} ≥ bound {:.4}",
            ctl.describe(),
            b.ratio_lower_bound
        );
        assert!(worst >= b.ratio_lower_bound * (1.0 - 1e-9));
    }
}
