//! The actuator as a frequency-dependent bearing (`system::support`): eq. 11 and its closed-form
//! split into k and c, the static stiffness b·K_x of position feedback, pressure feedback as a
//! throttle, and — the second method — the coupled state space of eq. 25–29 with the loop
//! closed equals the rotor with J_Lᵀ Z(s) J_L added to its dynamic stiffness.

use faer::prelude::Solve;
use faer::Mat;
use hydrorotor::actuator::transfer::{f_l, s_of_hz};
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::system::coupled::{CoupledSystem, Measured};
use hydrorotor::system::example::default_rotor_full;
use hydrorotor::system::support::{
    dynamic_stiffness, support_coefficients, support_table, throttle_reading, SUPPORT_COLUMNS,
};
use hydrorotor::units::RadPerS;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// A gain of the size `system design` produces, plus cross-axis terms so that every block of
/// Z(s) is exercised.
fn gain_with_cross_terms() -> Mat<f64> {
    faer::mat![
        [-1177.0, 310.0, -8.66, 2.1, 8.68e-7, -1.9e-7],
        [-250.0, -1177.0, -1.7, -8.66, 2.5e-7, 8.68e-7],
    ]
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn passive_support_is_eq11_and_its_closed_form_k_and_c() {
    // Without a gain Z = F_L(s) = (A*²/K_pq) s/(1 + C_K s) + c_L on the diagonal (eq. 11) and
    // nothing across the axes. Split at s = iω:
    //   k(ω) = c_L + A*² K* ω² / (K_pq² + K*² ω²),  c(ω) = A*² K_pq / (K_pq² + K*² ω²).
    let p = ActuatorParams::paper_fig6();
    let (a2, kpq, ks, cl) = (
        p.a_star_m2.powi(2),
        p.k_pq_m5_per_n_s,
        p.k_star_m5_per_n,
        p.c_l_n_per_m,
    );
    let freqs: Vec<f64> = (0..120).map(|i| 0.05 * 1.08f64.powi(i)).collect();
    let coeffs = support_coefficients(&p, None, &freqs).unwrap();
    let mut worst: f64 = 0.0;
    for (c, &f) in coeffs.iter().zip(&freqs) {
        let z = dynamic_stiffness(&p, None, s_of_hz(f)).unwrap();
        worst = worst
            .max(rel(z[0][0], f_l(&p, s_of_hz(f))))
            .max(rel(z[1][1], z[0][0]));
        assert_eq!(z[0][1], Complex64::new(0.0, 0.0));
        assert_eq!(z[1][0], Complex64::new(0.0, 0.0));
        let w = TAU * f;
        let den = kpq * kpq + ks * ks * w * w;
        let k = cl + a2 * ks * w * w / den;
        let d = a2 * kpq / den;
        worst = worst
            .max((c.stiffness_n_per_m[0][0] - k).abs() / k)
            .max((c.damping_n_s_per_m[0][0] - d).abs() / d);
    }
    // 1e-12: the same rational function evaluated in two arrangements (a 2×2 solve against a
    // closed form); observed 6e-16.
    assert!(worst < 1e-12, "max rel. diff {worst:e}");
    // Physical limits: below ω_K the chambers are a damper A*²/K_pq on the spring c_L; far
    // above, the oil column is a spring A*²/K* and the damping falls as 1/ω².
    let low = &coeffs[0];
    assert!((low.damping_n_s_per_m[0][0] / (a2 / kpq) - 1.0).abs() < 1e-4);
    let high = support_coefficients(&p, None, &[1e5]).unwrap()[0];
    assert!((high.stiffness_n_per_m[0][0] / (cl + a2 / ks) - 1.0).abs() < 1e-5);
}

#[test]
fn position_feedback_adds_the_static_stiffness_b_times_k_x() {
    // At s = 0 with only K_x: Z(0) = c_L + A* K_v K_x / K_pq = c_L + b·K_x (b of eq. 14).
    let p = ActuatorParams::paper_fig6();
    let mut g = Mat::<f64>::zeros(2, 6);
    g[(0, Measured::X_L)] = -1177.0;
    g[(1, Measured::Y_L)] = 450.0;
    let z = dynamic_stiffness(&p, Some(&g), Complex64::new(0.0, 0.0)).unwrap();
    let b = p.b_n_per_v();
    for (axis, kx) in [(0, -1177.0), (1, 450.0)] {
        let expect = p.c_l_n_per_m + b * kx;
        assert!((z[axis][axis].re - expect).abs() <= 1e-12 * expect.abs());
        assert!(z[axis][axis].im.abs() <= 1e-12 * expect.abs());
    }
    assert_eq!(z[0][1].norm(), 0.0);
}

#[test]
fn pressure_feedback_is_a_throttle_between_the_ports() {
    // Paper §3.1.5: pressure feedback acts like "an additional passive throttle between the
    // two output orifices". With an ideal valve (ω_v → 10⁹ rad/s) the actuator with K_p only
    // is exactly the passive actuator with leakage K_pq + K_v·K_p.
    let mut p = ActuatorParams::paper_fig6();
    p.omega_v_rad_s = 1e9;
    let kp = 8.68e-7;
    let mut g = Mat::<f64>::zeros(2, 6);
    g[(0, Measured::DP_X)] = kp;
    g[(1, Measured::DP_Y)] = kp;
    let mut throttled = p;
    throttled.k_pq_m5_per_n_s += p.k_v_m3_per_v_s * kp;
    let mut worst: f64 = 0.0;
    for f in [0.1, 1.0, 10.0, 51.0, 192.0, 1000.0] {
        let s = s_of_hz(f);
        let a = dynamic_stiffness(&p, Some(&g), s).unwrap();
        let b = dynamic_stiffness(&throttled, None, s).unwrap();
        worst = worst.max(rel(a[0][0], b[0][0])).max(rel(a[1][1], b[1][1]));
    }
    // The valve PT2 at ω_v = 10⁹ rad/s differs from 1 by ≤ 2ξ·ω/ω_v ≈ 1e-5 at 1 kHz; observed 3.8e-7.
    assert!(worst < 1e-5, "max rel. diff {worst:e}");
    let r = throttle_reading(&p, &g, 0).unwrap();
    assert!((r.added_leakage_m5_per_n_s - p.k_v_m3_per_v_s * kp).abs() < 1e-24);
    let wk = p.k_pq_m5_per_n_s / (TAU * p.k_star_m5_per_n);
    assert!((r.omega_k_open_hz - wk).abs() < 1e-12 * wk);
    assert!((r.omega_k_closed_hz - throttled.k_pq_m5_per_n_s / (TAU * p.k_star_m5_per_n)).abs() < 1e-12 * wk);
    // Fig. 6 data and the designed K_p: ω_K moves from ≈16 Hz to ≈79 Hz (the note of the
    // controller design).
    assert!((r.omega_k_open_hz - 15.85).abs() < 0.05, "{}", r.omega_k_open_hz);
    assert!(
        r.omega_k_closed_hz > 70.0 && r.omega_k_closed_hz < 90.0,
        "{}",
        r.omega_k_closed_hz
    );
}

#[test]
fn coupled_state_space_equals_rotor_plus_support_dynamic_stiffness() {
    // Second method. The coupled model (eq. 25–29, valve, chambers, loop u = −K y closed in
    // the state space) against substructuring: the rotor's own Z_r(s) = s²M + sP(Ω) + Q(Ω)
    // plus J_Lᵀ Z(s) J_L, solved for the generalised forces. x_L, y_L must agree, at a
    // rotor speed (gyroscopic terms) and at excitation frequencies other than the speed.
    let ex = default_rotor_full();
    let rotor = &ex.rotor;
    let p = ActuatorParams::paper_fig6();
    let speed = TAU * 100.0;
    let jl = rotor.bearing_jacobian();
    let f = rotor.n_dof();
    let cs = CoupledSystem::new(rotor, &p, RadPerS(speed), &[]).unwrap();
    for gain in [None, Some(gain_with_cross_terms())] {
        let sys = cs.force_response_system(gain.as_ref()).unwrap();
        let mut worst: f64 = 0.0;
        for fhz in [3.0, 20.0, 51.0, 77.7, 150.0, 192.0, 300.0, 450.0] {
            let s = s_of_hz(fhz);
            let h = sys.eval_dense(s).unwrap();
            let zs = dynamic_stiffness(&p, gain.as_ref(), s).unwrap();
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
            // (J_L Z⁻¹)ᵀ = Z⁻ᵀ J_Lᵀ: solve with the transpose to get both output rows at once.
            let zt = Mat::<Complex64>::from_fn(f, f, |i, j| z[(j, i)]);
            let xt = zt.partial_piv_lu().solve(&jc);
            let mut scale: f64 = 0.0;
            for a in 0..2 {
                for j in 0..f {
                    scale = scale.max(h[(a, j)].norm());
                }
            }
            for a in 0..2 {
                for j in 0..f {
                    worst = worst.max((h[(Measured::X_L + a, j)] - xt[(j, a)]).norm() / scale);
                }
            }
        }
        // 1e-8 of the largest entry: a dense solve of the balanced 26-state model against a
        // 10×10 solve; the two share no code beyond the rotor matrices. Observed 8e-15.
        assert!(worst < 1e-8, "gain {:?}: max rel. diff {worst:e}", gain.is_some());
    }
}

#[test]
fn table_has_ross_columns_and_bad_input_is_refused() {
    let p = ActuatorParams::paper_fig6();
    let g = gain_with_cross_terms();
    let c = support_coefficients(&p, Some(&g), &[10.0, 20.0]).unwrap();
    let t = support_table(&c);
    assert_eq!(t.header, SUPPORT_COLUMNS.map(String::from).to_vec());
    assert_eq!(t.rows.len(), 2);
    assert_eq!(t.rows[1][0], 20.0);
    assert_eq!(t.rows[1][2], c[1].stiffness_n_per_m[0][1]);
    assert_eq!(t.rows[1][7], c[1].damping_n_s_per_m[1][0]);
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let e = support_coefficients(&p, None, &[bad]).unwrap_err().to_string();
        assert!(e.contains("frequency"), "{e}");
    }
    let e = dynamic_stiffness(&p, Some(&Mat::zeros(2, 5)), s_of_hz(1.0)).unwrap_err();
    assert!(
        e.to_string().contains("2×6") || e.to_string().contains("6"),
        "{e}"
    );
    let mut bad = p;
    bad.k_star_m5_per_n = -1.0;
    assert!(dynamic_stiffness(&bad, None, s_of_hz(1.0)).is_err());
    assert!(throttle_reading(&p, &g, 2).is_err());
}

#[test]
fn gain_for_support_meets_its_target_and_inverts_the_forward_map() {
    use hydrorotor::system::support::gain_for_support;
    let p = ActuatorParams::paper_fig6();
    // Round trip through the general 2×2 route of dynamic_stiffness.
    let mut worst: f64 = 0.0;
    for (f, k, c, kp) in [
        (51.0, 5e6, 2e4, 0.0),
        (51.0, 2.0e6, 1.5e4, 8.68e-7),
        (192.5, 1.2e7, 6e3, 8.68e-7),
        (3.0, 1e6, 1e5, -1e-7),
        (300.0, -2e6, 3e3, 2e-6),
    ] {
        let g = gain_for_support(&p, f, k, c, kp).unwrap();
        let z = dynamic_stiffness(&p, Some(&g), s_of_hz(f)).unwrap();
        let target = Complex64::new(k, TAU * f * c);
        worst = worst.max(rel(z[0][0], target)).max(rel(z[1][1], target));
        assert!(z[0][1].norm() <= 1e-12 * target.norm() && z[1][0].norm() <= 1e-12 * target.norm());
        for (r, col) in [(0, 1), (0, 3), (0, 5), (1, 0), (1, 2), (1, 4)] {
            assert_eq!(g[(r, col)], 0.0);
        }
    }
    // Two arrangements of the same rational function; observed 3.9e-16.
    assert!(worst < 1e-11, "max rel. diff {worst:e}");
    // Uniqueness: the support a gain gives at 51 Hz, asked for with that gain's K_p, returns
    // that gain's K_x and K_v.
    let k0 = gain_with_cross_terms();
    let mut dec = Mat::<f64>::zeros(2, 6);
    for axis in 0..2 {
        for first in [Measured::X_L, Measured::VX_L, Measured::DP_X] {
            dec[(axis, first + axis)] = k0[(0, first)];
        }
    }
    let c = support_coefficients(&p, Some(&dec), &[51.0]).unwrap()[0];
    let back = gain_for_support(
        &p,
        51.0,
        c.stiffness_n_per_m[0][0],
        c.damping_n_s_per_m[0][0],
        dec[(0, Measured::DP_X)],
    )
    .unwrap();
    for col in [Measured::X_L, Measured::VX_L] {
        assert!(
            (back[(0, col)] / dec[(0, col)] - 1.0).abs() < 1e-10,
            "{} vs {}",
            back[(0, col)],
            dec[(0, col)]
        );
    }
    // Closed form: ideal valve, K_p = 0, near-static target: K_x = (k − c_L)/b (eq. 14's b).
    let mut ideal = p;
    ideal.omega_v_rad_s = 1e9;
    let g = gain_for_support(&ideal, 1e-6, 9e5, 0.0, 0.0).unwrap();
    let expect = (9e5 - p.c_l_n_per_m) / p.b_n_per_v();
    assert!(
        (g[(0, Measured::X_L)] / expect - 1.0).abs() < 1e-6,
        "{} vs {expect}",
        g[(0, 0)]
    );
    for bad in [
        (0.0, 1e6, 1e3),
        (f64::NAN, 1e6, 1e3),
        (10.0, f64::INFINITY, 1e3),
        (10.0, 1e6, f64::NAN),
    ] {
        assert!(gain_for_support(&p, bad.0, bad.1, bad.2, 0.0).is_err(), "{bad:?}");
    }
}
