//! Any controller in every closed-loop analysis (system::controller): the scheduled and dynamic
//! closed loops of the unbalance response, eigenvalues, loop margins, support reading and
//! run-up against independently assembled references — the transfer-function loop algebra of
//! separately evaluated plant and controller, a hand-interpolated gain closed by
//! `StateSpace::feedback`, substructuring (rotor + J_Lᵀ Z(s) J_L), and the steady response for
//! a run-up at constant speed — and the controller file formats with their errors.

use faer::prelude::Solve;
use faer::Mat;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::controller::{Controller, Frozen};
use hydrorotor::system::coupled::{CoupledSystem, Measured};
use hydrorotor::system::dynamic::{design_lqg, DynamicController, DEFAULT_NOISE_RATIO};
use hydrorotor::system::example::{default_rotor_full, default_rotor_two_mode};
use hydrorotor::system::response::{eigenvalues_with, unbalance_response, unbalance_response_with};
use hydrorotor::system::schedule::GainSchedule;
use num_complex::Complex64;
use std::f64::consts::TAU;

fn lqg() -> DynamicController {
    let ex = default_rotor_two_mode().unwrap();
    design_lqg(
        &ex.rotor,
        &ActuatorParams::paper_fig6(),
        100.0,
        &DesignWeights::default(),
        DEFAULT_NOISE_RATIO,
    )
    .unwrap()
}

fn schedule() -> GainSchedule {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let w = DesignWeights::default();
    let g = |s| design_output_feedback(&ex.rotor, &act, s, &w, None).unwrap().gain;
    GainSchedule {
        speeds_hz: vec![50.0, 190.0],
        gains: vec![g(50.0), g(190.0)],
    }
}

/// The schedule's gain at `speed_hz`, interpolated here by hand (clamped at the ends).
fn by_hand(s: &GainSchedule, speed_hz: f64) -> Mat<f64> {
    let w = ((speed_hz - 50.0) / 140.0).clamp(0.0, 1.0);
    Mat::from_fn(2, 6, |i, j| {
        (1.0 - w) * s.gains[0][(i, j)] + w * s.gains[1][(i, j)]
    })
}

fn cinv(m: &Mat<Complex64>) -> Mat<Complex64> {
    use faer::linalg::solvers::DenseSolveCore;
    m.partial_piv_lu().inverse()
}

/// Closed-loop outputs and voltages at speed Ω from the open-loop transfer functions evaluated
/// separately: plant (u, h) → y_all at s = iΩ, the controller `gc` (y_m → u, 2×6) at s:
/// `u = (I − G_c G_mu)⁻¹ G_c w_m`, `y = G_yu u + w`.
fn loop_algebra(
    cs: &CoupledSystem,
    u: &[Complex64],
    omega: f64,
    gc: &Mat<Complex64>,
) -> (Vec<Complex64>, [Complex64; 2]) {
    let sp = Complex64::new(0.0, omega);
    let g = cs.plant_with_forces(None).unwrap().eval_dense(sp).unwrap();
    let p = cs.plant.n_outputs();
    let f = u.len();
    let gyu = Mat::from_fn(p, 2, |i, j| g[(i, j)]);
    let w = Mat::from_fn(p, 1, |i, _| {
        (0..f).map(|c| g[(i, 2 + c)] * u[c]).sum::<Complex64>() * omega * omega
    });
    let gmu = Mat::from_fn(6, 2, |i, j| gyu[(i, j)]);
    let wm = Mat::from_fn(6, 1, |i, _| w[(i, 0)]);
    let uu = cinv(&(Mat::<Complex64>::identity(2, 2) - gc * &gmu)) * (gc * &wm);
    let y = &gyu * &uu + &w;
    ((0..p).map(|i| y[(i, 0)]).collect(), [uu[(0, 0)], uu[(1, 0)]])
}

fn assert_close(a: Complex64, b: Complex64, scale: f64, tol: f64, what: &str) {
    assert!(
        (a - b).norm() <= tol * scale.max(b.norm()).max(1e-300),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn dynamic_and_scheduled_unbalance_responses_equal_the_loop_algebra() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let u = ex.rotor.unbalance().to_vec();
    let d = lqg();
    let s = schedule();
    let speeds = [20.0, 51.0, 100.0, 120.0, 190.0, 230.0];
    for ctl in [
        Controller::Dynamic(Box::new(d.clone())),
        Controller::schedule(s.clone()).unwrap(),
    ] {
        let r =
            unbalance_response_with(&ex.rotor, &act, Some(&ctl), &ex.runner, &speeds, &NoProgress).unwrap();
        for (k, &sp) in speeds.iter().enumerate() {
            let omega = TAU * sp;
            let cs =
                CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::RadPerS(omega), &ex.runner).unwrap();
            let gc = match &ctl {
                Controller::Dynamic(d) => d.sys.eval_dense(Complex64::new(0.0, omega)).unwrap(),
                _ => {
                    let kk = by_hand(&s, sp);
                    Mat::from_fn(2, 6, |i, j| Complex64::new(-kk[(i, j)], 0.0))
                }
            };
            let (y, v) = loop_algebra(&cs, &u, omega, &gc);
            let scale = y.iter().map(|v| v.norm()).fold(0.0, f64::max);
            // Two routes through differently conditioned solves (a 36-state LU against 2×2 loop
            // algebra on separately evaluated transfer functions): observed ≤ 1e-11 relative;
            // limit 1e-8.
            for (i, yi) in y.iter().enumerate() {
                assert_close(
                    r.outputs[k][i],
                    *yi,
                    if i < 6 { 0.0 } else { scale },
                    1e-8,
                    &format!("{} at {sp} Hz, output {i}", ctl.describe()),
                );
            }
            for a in 0..2 {
                assert_close(
                    r.voltage[k][a],
                    v[a],
                    0.0,
                    1e-8,
                    &format!("{} at {sp} Hz, U_V{a}", ctl.describe()),
                );
            }
        }
    }
}

#[test]
fn a_schedule_frozen_at_a_speed_is_the_hand_interpolated_static_loop() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let s = schedule();
    let ctl = Controller::schedule(s.clone()).unwrap();
    for sp in [10.0, 50.0, 97.3, 190.0, 260.0] {
        // Eigenvalues: the measured plant closed by StateSpace::feedback with the gain by hand.
        let ev = eigenvalues_with(&ex.rotor, &act, Some(&ctl), sp).unwrap();
        let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::Hz(sp), &[]).unwrap();
        let cl = cs.measured_plant().unwrap().feedback(&by_hand(&s, sp)).unwrap();
        let re = cl.spectral_abscissa().unwrap();
        let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        // Same matrix by two assemblies; 1e-9 of the spectral radius scale (~1e4 1/s).
        assert!((re - max_re).abs() <= 1e-5, "{sp} Hz: {max_re} vs {re}");
        // Unbalance response: the static path with the hand-interpolated gain, bit for bit up to
        // the summation order of −K C_y (1e-12).
        let a = unbalance_response_with(&ex.rotor, &act, Some(&ctl), &ex.runner, &[sp], &NoProgress).unwrap();
        let b = unbalance_response(
            &ex.rotor,
            &act,
            Some(&by_hand(&s, sp)),
            &ex.runner,
            &[sp],
            &NoProgress,
        )
        .unwrap();
        for (x, y) in a.outputs[0].iter().zip(&b.outputs[0]) {
            assert_close(*x, *y, 0.0, 1e-12, &format!("{sp} Hz"));
        }
    }
}

#[test]
fn dynamic_loop_transfer_is_minus_controller_times_plant() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let d = lqg();
    let ctl = Controller::Dynamic(Box::new(d.clone()));
    let sp = 80.0;
    let l = hydrorotor::system::margins::loop_transfer_with(&ex.rotor, &act, &ctl, sp).unwrap();
    let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::Hz(sp), &[]).unwrap();
    let plant = cs.measured_plant().unwrap();
    for fhz in [0.7, 12.0, 51.0, 140.0, 600.0, 3000.0] {
        let s = Complex64::new(0.0, TAU * fhz);
        let (gl, gp, gc) = (
            l.eval_dense(s).unwrap(),
            plant.eval_dense(s).unwrap(),
            d.sys.eval_dense(s).unwrap(),
        );
        let want = -(&gc * &gp);
        for i in 0..2 {
            for j in 0..2 {
                assert_close(
                    gl[(i, j)],
                    want[(i, j)],
                    0.0,
                    1e-9,
                    &format!("L[{i}][{j}] at {fhz} Hz"),
                );
            }
        }
    }
    // The margins with the controller: a stable loop (the LQG design speed is 100 Hz) with a
    // finite positive MIMO disk margin, and the closed loop's spectral abscissa is the
    // eigenvalue route's.
    let m = hydrorotor::system::margins::loop_margins_with(&ex.rotor, &act, &ctl, sp, &Default::default())
        .unwrap();
    let ev = eigenvalues_with(&ex.rotor, &act, Some(&ctl), sp).unwrap();
    let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    assert!((m.closed_loop_max_re_per_s - max_re).abs() <= 1e-9 * max_re.abs().max(1.0));
    assert!(max_re < 0.0 && m.mimo_disk_margin.value > 0.0 && m.mimo_disk_margin.value.is_finite());
    assert_eq!(ev.len(), cs.layout.n() + d.n_states());
}

#[test]
fn dynamic_support_reading_equals_substructuring_of_the_coupled_loop() {
    // The coupled model with the dynamic controller's state closed in (state [z; x_c]) against
    // the rotor's own Z_r(s) plus J_Lᵀ Z(s) J_L with Z from the support reading, solved for the
    // generalised forces: x_L, y_L must agree at excitation frequencies other than the speed.
    let ex = default_rotor_full();
    let rotor = &ex.rotor;
    let p = ActuatorParams::paper_fig6();
    let speed = TAU * 100.0;
    let jl = rotor.bearing_jacobian();
    let f = rotor.n_dof();
    let d = design_lqg(rotor, &p, 100.0, &DesignWeights::default(), DEFAULT_NOISE_RATIO).unwrap();
    let cs = CoupledSystem::new(rotor, &p, hydrorotor::units::RadPerS(speed), &[]).unwrap();
    let (a, bh, c) = d.closed_loop(&cs).unwrap();
    let sys = hydrorotor::lti::StateSpace::new(a, bh, c.subrows(0, 2).to_owned(), Mat::zeros(2, f)).unwrap();
    let frozen = Frozen::Dynamic(&d);
    let mut worst: f64 = 0.0;
    for fhz in [3.0, 20.0, 51.0, 77.7, 150.0, 192.0, 300.0, 450.0] {
        let s = Complex64::new(0.0, TAU * fhz);
        let h = sys.eval_dense(s).unwrap();
        let zs = hydrorotor::system::support::dynamic_stiffness_with(&p, Some(&frozen), s).unwrap();
        let mut z = rotor.dynamic_stiffness(s, speed);
        for i in 0..f {
            for j in 0..f {
                let mut acc = Complex64::new(0.0, 0.0);
                for a in 0..2 {
                    for b in 0..2 {
                        acc += jl[(a, i)] * zs[a][b] * jl[(b, j)];
                    }
                }
                z[(i, j)] += acc;
            }
        }
        let jc = Mat::<Complex64>::from_fn(f, 2, |i, a| Complex64::new(jl[(a, i)], 0.0));
        let zt = Mat::<Complex64>::from_fn(f, f, |i, j| z[(j, i)]);
        let xt = zt.partial_piv_lu().solve(&jc);
        let scale = (0..2)
            .flat_map(|a| (0..f).map(move |j| (a, j)))
            .map(|(a, j)| h[(a, j)].norm())
            .fold(0.0, f64::max);
        for a in 0..2 {
            for j in 0..f {
                worst = worst.max((h[(Measured::X_L + a, j)] - xt[(j, a)]).norm() / scale);
            }
        }
    }
    // A dense solve of the balanced 26+18-state loop against a 10×10 solve; observed ~1e-12.
    assert!(worst < 1e-8, "max rel. diff {worst:e}");
    // The coefficient table uses the same Z at s = iω.
    let t = hydrorotor::system::support::support_coefficients_with(&p, Some(&frozen), &[51.0]).unwrap();
    let z51 = hydrorotor::system::support::dynamic_stiffness_with(
        &p,
        Some(&frozen),
        Complex64::new(0.0, TAU * 51.0),
    )
    .unwrap();
    assert_eq!(t[0].stiffness_n_per_m[0][1], z51[0][1].re);
}

#[test]
fn dynamic_run_up_at_constant_speed_settles_to_the_steady_response() {
    // Linear actuator, constant speed: after the transients decay the runner orbit equals the
    // steady closed-loop response of unbalance_response_with (the controller's state integrated
    // with the plant's). The LQG loop's slowest pole is about −43 1/s: 2 s is ~86 time
    // constants.
    use hydrorotor::system::response::ellipse_major;
    use hydrorotor::system::runup::{run_up_streaming_with, RunUpSpec};
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let ctl = Controller::Dynamic(Box::new(lqg()));
    let sp = 120.0;
    let spec = RunUpSpec {
        start_hz: sp,
        end_hz: sp,
        duration_s: 2.0,
        samples_per_rev: 32,
        voltage_limit_v: None,
        rtol: 1e-8,
        nonlinear: None,
    };
    let mut rmax: f64 = 0.0;
    let mut umax: f64 = 0.0;
    run_up_streaming_with(
        &ex.rotor,
        &act,
        Some(&ctl),
        &ex.runner,
        &spec,
        &NoProgress,
        &mut |s| {
            if s.t_s > 1.9 {
                rmax = rmax.max(s.outputs[6].hypot(s.outputs[7]));
                umax = umax.max(s.voltage[0].abs());
            }
            Ok(())
        },
    )
    .unwrap();
    let r = unbalance_response_with(&ex.rotor, &act, Some(&ctl), &ex.runner, &[sp], &NoProgress).unwrap();
    let major = ellipse_major(r.outputs[0][6], r.outputs[0][7]);
    let u0 = r.voltage[0][0].norm();
    println!("run-up radius {rmax:.6e} vs steady major {major:.6e}; |U_Vx| {umax:.6e} vs {u0:.6e}");
    // 32 samples per revolution see the peak within cos(π/32) (0.5 %); limit 1 %.
    assert!((rmax - major).abs() <= 0.01 * major, "{rmax} vs {major}");
    assert!((umax - u0).abs() <= 0.01 * u0, "{umax} vs {u0}");
}

#[test]
fn controller_files_of_every_kind_load_and_bad_ones_name_the_field() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-ctlfiles-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = schedule();
    // Schedule: written, read back exactly.
    let text = hydrorotor::io::to_toml_string(
        &Controller::schedule(s.clone())
            .unwrap()
            .to_schedule_file()
            .unwrap(),
    )
    .unwrap();
    let p = dir.join("sched.toml");
    std::fs::write(&p, &text).unwrap();
    match Controller::load(&p).unwrap() {
        Controller::Scheduled(r) => {
            assert_eq!(r.speeds_hz, s.speeds_hz);
            for (a, b) in r.gains.iter().zip(&s.gains) {
                assert_eq!(a, b);
            }
        }
        other => panic!("read as {}", other.describe()),
    }
    // Static gain and dynamic controller by content.
    let g = hydrorotor::system::control::StaticGain::given(s.gains[0].clone()).unwrap();
    let pg = dir.join("gain.toml");
    std::fs::write(&pg, g.to_toml_string().unwrap()).unwrap();
    assert!(matches!(Controller::load(&pg).unwrap(), Controller::Static(_)));
    let pd = dir.join("lqg.json");
    std::fs::write(&pd, lqg().to_file("test").to_json_string().unwrap()).unwrap();
    assert!(matches!(Controller::load(&pd).unwrap(), Controller::Dynamic(d) if d.n_states() > 0));
    // Bad schedules: the error names the point and the field.
    let bad = [
        (
            text.replacen("speed_hz = 190.0", "speed_hz = 40.0", 1),
            "point[1].speed_hz",
        ),
        (
            text.replacen("speed_hz = 50.0", "speed_hz = -5.0", 1),
            "point[0].speed_hz",
        ),
        (
            text.replacen("speed_hz = 50.0", "speed_hz = nan", 1),
            "point[0].speed_hz",
        ),
        (
            text.replacen("speed_hz = 50.0", "speed_hz = 50.0\nweight = 1", 1),
            "weight",
        ),
        ("point = []\n".to_string(), "one or more points"),
        (
            "[[point]]\nspeed_hz = 1.0\ngain = [[1.0, 2.0]]\n".to_string(),
            "point[0].gain",
        ),
    ];
    for (t, want) in bad {
        let pb = dir.join("bad.toml");
        std::fs::write(&pb, &t).unwrap();
        let e = Controller::load(&pb).unwrap_err().to_string();
        assert!(e.contains(want) && e.contains("bad.toml"), "{want}: {e}");
    }
    // Bad dynamic controllers: an absurd entry of A (the fuzz found −1e308, which made the
    // run-up's stiff integrator crawl past its 30 s limit) or a pole beyond 2π × 10¹² rad/s is
    // refused when the file is read, naming the entry or the pole.
    let good = lqg();
    let scaled = |i: usize, j: usize, v: f64| {
        let mut sys = good.sys.clone();
        sys.a[(i, j)] = v;
        sys
    };
    for (sys, want) in [
        (scaled(3, 5, -1e308), "A[3][5] = -1e308"),
        (scaled(0, 0, -1e13), "pole"),
        (scaled(0, 0, f64::NAN), "A[0][0]"),
    ] {
        let e = DynamicController::new(sys).unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
