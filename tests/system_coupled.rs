//! Coupled rotor + actuator system (eq. 23–30): hand-assembled reference, actuator transfer
//! functions recovered from a rigid-mass rotor, closed-loop poles, reductions, bad input.

use faer::Mat;
use hydrorotor::actuator::transfer::{f_p, f_x, s_of_hz};
use hydrorotor::actuator::{ActuatorParams, ModelKind};
use hydrorotor::rotor::RotorModel;
use hydrorotor::system::control::StaticGain;
use hydrorotor::system::coupled::{CoupledSystem, Measured, StateLayout};
use hydrorotor::system::example::{craig_bampton, default_rotor_full};
use hydrorotor::system::response::{balanced_eigenvalues, eigenvalues};
use hydrorotor::units::{Hz, RadPerS};
use num_complex::Complex64;

/// A small matrix-form rotor, f = 2, with a full (non-diagonal) mass matrix.
fn small_rotor() -> RotorModel {
    RotorModel {
        mass: faer::mat![[4.0, 0.5], [0.5, 2.0]],
        damping: faer::mat![[30.0, -5.0], [-5.0, 20.0]],
        gyroscopic: faer::mat![[0.0, 0.3], [-0.3, 0.0]],
        stiffness: faer::mat![[2.0e6, -4.0e5], [-4.0e5, 1.0e6]],
        bearing_jacobian: faer::mat![[1.0, 0.2], [-0.1, 0.8]],
        unbalance: vec![Complex64::new(1e-4, 0.0), Complex64::new(0.0, -1e-4)],
        dof_names: vec!["q1".into(), "q2".into()],
        speed_terms: Vec::new(),
    }
}

#[test]
fn eq28_matches_hand_assembly_entry_by_entry() {
    let r = small_rotor();
    let p = ActuatorParams::paper_fig6();
    let omega = 2.0 * std::f64::consts::PI * 80.0;
    let cs = CoupledSystem::new(&r, &p, RadPerS(omega), &[]).unwrap();
    // Hand assembly: 2×2 inverse by the adjugate, blocks placed by hand, eq. 28–30.
    let (m11, m12, m21, m22) = (4.0, 0.5, 0.5, 2.0);
    let det = m11 * m22 - m12 * m21;
    let mi = [[m22 / det, -m12 / det], [-m21 / det, m11 / det]];
    let j = [[1.0, 0.2], [-0.1, 0.8]];
    let c_l = p.c_l_n_per_m;
    let k = [[2.0e6, -4.0e5], [-4.0e5, 1.0e6]];
    let pm = [[30.0, -5.0 + 0.3 * omega], [-5.0 - 0.3 * omega, 20.0]];
    let mut qbar = k;
    for a in 0..2 {
        for b in 0..2 {
            qbar[a][b] += c_l * (j[0][a] * j[0][b] + j[1][a] * j[1][b]);
        }
    }
    let mul = |x: &[[f64; 2]; 2], y: &[[f64; 2]; 2]| {
        let mut o = [[0.0; 2]; 2];
        for a in 0..2 {
            for b in 0..2 {
                o[a][b] = x[a][0] * y[0][b] + x[a][1] * y[1][b];
            }
        }
        o
    };
    let jt = [[j[0][0], j[1][0]], [j[0][1], j[1][1]]];
    let miq = mul(&mi, &qbar);
    let mip = mul(&mi, &pm);
    let mij = mul(&mi, &jt);
    let (a_s, ks, w, xi) = (p.a_star_m2, p.k_star_m5_per_n, p.omega_v_rad_s, p.xi_v);
    // z = [q1 q2 Qx Qy q1' q2' Qx' Qy' Px Py]
    let mut want = [[0.0f64; 10]; 10];
    want[0][4] = 1.0;
    want[1][5] = 1.0;
    want[2][6] = 1.0;
    want[3][7] = 1.0;
    for a in 0..2 {
        for b in 0..2 {
            want[4 + a][b] = -miq[a][b];
            want[4 + a][4 + b] = -mip[a][b];
            want[4 + a][8 + b] = mij[a][b] * a_s;
            want[8 + a][4 + b] = -a_s / ks * j[a][b];
        }
        want[6 + a][2 + a] = -w * w;
        want[6 + a][6 + a] = -2.0 * xi * w;
        want[8 + a][2 + a] = 1.0 / ks;
        want[8 + a][8 + a] = -p.k_pq_m5_per_n_s / ks;
    }
    let a = &cs.plant.a;
    for r_ in 0..10 {
        for c in 0..10 {
            let (got, exp) = (a[(r_, c)], want[r_][c]);
            // Relative 1e-12: the only rounding is in the 2×2 solve / products.
            assert!(
                (got - exp).abs() <= 1e-12 * exp.abs().max(1e-300) || (exp == 0.0 && got == 0.0),
                "A[{r_}][{c}] = {got:e}, hand {exp:e}"
            );
        }
    }
    // B (eq. 29): K_v ω_v² in the Q̇_V rows only.
    for r_ in 0..10 {
        for c in 0..2 {
            let exp = if r_ == 6 + c {
                p.k_v_m3_per_v_s * w * w
            } else {
                0.0
            };
            assert_eq!(cs.plant.b[(r_, c)], exp, "B[{r_}][{c}]");
        }
    }
    // Disturbance input B_f = [0; 0; M⁻¹; 0; 0].
    for a in 0..2 {
        for b in 0..2 {
            assert!((cs.b_force[(4 + a, b)] - mi[a][b]).abs() < 1e-15);
        }
    }
    // Measured outputs y = [x_L, y_L, ẋ_L, ẏ_L, ΔP_x, ΔP_y].
    let c = &cs.plant.c;
    for a in 0..2 {
        for b in 0..2 {
            assert_eq!(c[(Measured::X_L + a, b)], j[a][b]);
            assert_eq!(c[(Measured::VX_L + a, 4 + b)], j[a][b]);
        }
        assert_eq!(c[(Measured::DP_X + a, 8 + a)], 1.0);
    }
    assert_eq!(StateLayout { f: 2 }.n(), 10);
}

#[test]
fn rigid_mass_rotor_reproduces_eq16_17() {
    // A rigid mass m on the actuator in x and y (q = [x, y], J_L = E): the coupled system's
    // U_Vx → x_L and U_Vx → ΔP_Vx must be F_x and F_P of eq. 16–17 with the valve PT2.
    let p = ActuatorParams::paper_fig6();
    let m = p.mass_kg;
    let r = RotorModel {
        mass: faer::mat![[m, 0.0], [0.0, m]],
        damping: Mat::zeros(2, 2),
        gyroscopic: Mat::zeros(2, 2),
        stiffness: Mat::zeros(2, 2),
        bearing_jacobian: faer::mat![[1.0, 0.0], [0.0, 1.0]],
        unbalance: vec![Complex64::new(0.0, 0.0); 2],
        dof_names: vec!["x".into(), "y".into()],
        speed_terms: Vec::new(),
    };
    let cs = CoupledSystem::new(&r, &p, Hz(0.0), &[]).unwrap();
    let freqs: Vec<f64> = (0..200).map(|i| 0.1 * 1.05f64.powi(i)).collect();
    let fr = cs.plant.freq_response(&freqs).unwrap();
    let mut worst: f64 = 0.0;
    for (k, &f) in freqs.iter().enumerate() {
        let s = s_of_hz(f);
        let x = fr.get(k, Measured::X_L, 0);
        let dp = fr.get(k, Measured::DP_X, 0);
        let ex = f_x(&p, ModelKind::Full, s);
        let ep = f_p(&p, ModelKind::Full, s);
        worst = worst
            .max((x - ex).norm() / ex.norm())
            .max((dp - ep).norm() / ep.norm());
        // No cross-coupling between the axes.
        assert!(fr.get(k, Measured::Y_L, 0).norm() <= 1e-12 * ex.norm());
    }
    // 1e-9: two independent routes (Hessenberg solve of the 10-state model vs the closed
    // form) over 11 decades of amplitude; observed ≈1e-13.
    assert!(worst < 1e-9, "max rel. diff {worst:e}");
}

#[test]
fn closed_loop_poles_equal_eig_of_a_minus_bkc() {
    let r = small_rotor();
    let p = ActuatorParams::paper_fig6();
    let cs = CoupledSystem::new(&r, &p, RadPerS(300.0), &[]).unwrap();
    let k = faer::mat![
        [-2000.0, 300.0, -10.0, 1.0, 2e-6, 0.0],
        [100.0, -1500.0, 0.5, -8.0, 0.0, 1e-6]
    ];
    // Route 1: the library's closed-loop eigenvalues.
    let ev = eigenvalues(&r, &p, Some(&k), 300.0 / (2.0 * std::f64::consts::PI)).unwrap();
    // Route 2: A − B K C assembled here from the plant matrices.
    let cy = cs.plant.c.subrows(0, 6).to_owned();
    let acl = &cs.plant.a - &cs.plant.b * &k * &cy;
    let ev2 = balanced_eigenvalues(&acl).unwrap();
    // Route 3: StateSpace::feedback (u = v − K y) on the measured plant.
    let fb = cs.measured_plant().unwrap().feedback(&k).unwrap();
    let ev3 = balanced_eigenvalues(&fb.a).unwrap();
    assert_eq!(ev.len(), 10);
    for i in 0..10 {
        // 1e-9 relative to |λ|: eigenvalues of the same matrix by the same QR iteration.
        assert!(
            (ev[i] - ev2[i]).norm() <= 1e-9 * ev[i].norm(),
            "{} vs {}",
            ev[i],
            ev2[i]
        );
        assert!(
            (ev[i] - ev3[i]).norm() <= 1e-9 * ev[i].norm(),
            "{} vs {}",
            ev[i],
            ev3[i]
        );
    }
}

#[test]
fn reduction_with_all_modes_is_exact_and_two_modes_keep_the_criticals() {
    let p = ActuatorParams::paper_fig6();
    let full = default_rotor_full();
    let exact = craig_bampton(&full, 8).unwrap();
    for speed_hz in [0.0, 100.0] {
        let a = eigenvalues(&full.rotor, &p, None, speed_hz).unwrap();
        let b = eigenvalues(&exact.rotor, &p, None, speed_hz).unwrap();
        assert_eq!(a.len(), b.len());
        for x in &a {
            // A change of coordinates: same spectrum to 1e-8 relative (QR on different matrices;
            // matched to the nearest eigenvalue because the x/y pairs are double).
            let d = b.iter().map(|y| (x - y).norm()).fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-8 * x.norm(), "{x}: nearest differs by {d:e}");
        }
    }
    // Two modes per plane: the first two modes within 1 % in frequency (Ritz: from above).
    let two = craig_bampton(&full, 4).unwrap();
    let osc = |v: Vec<Complex64>| {
        v.into_iter()
            .filter(|l| l.im > 1.0 && l.re > -200.0)
            .map(|l| l.im)
            .collect::<Vec<_>>()
    };
    let a = osc(eigenvalues(&full.rotor, &p, None, 0.0).unwrap());
    let b = osc(eigenvalues(&two.rotor, &p, None, 0.0).unwrap());
    for i in 0..2 {
        assert!(
            (b[i] - a[i]).abs() < 0.01 * a[i],
            "mode {i}: {} vs {} rad/s",
            b[i],
            a[i]
        );
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let p = ActuatorParams::paper_fig6();
    let mut r = small_rotor();
    r.bearing_jacobian = Mat::zeros(2, 3);
    let e = CoupledSystem::new(&r, &p, Hz(0.0), &[]).unwrap_err().to_string();
    assert!(e.contains("bearing_jacobian") && e.contains("2×2"), "{e}");
    let cs = CoupledSystem::new(&small_rotor(), &p, Hz(0.0), &[]).unwrap();
    let e = cs.closed_loop_a(&Mat::zeros(2, 5)).unwrap_err().to_string();
    assert!(e.contains("2×5") && e.contains("expected 2×6"), "{e}");
    let e = StaticGain::from_toml_str("gain = [[1, 2, 3, 4, 5, 6], [1, 2, 3]]\n", "k.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("k.toml") && e.contains("row 1 has 3"), "{e}");
    let e = StaticGain::from_toml_str("gain = [[1, 2, 3, 4, 5, 6]]\n", "k.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("got 1 rows"), "{e}");
    let e = StaticGain::from_toml_str(
        "gain = [[1, 2, 3, 4, 5, 6], [1, 2, 3, 4, 5, 6]]\ngian = 3\n",
        "k.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("gian"), "{e}");
    let ok =
        StaticGain::from_toml_str("gain = [[1, 2, 3, 4, 5, 6], [6, 5, 4, 3, 2, 1]]\n", "k.toml").unwrap();
    assert_eq!(ok.gain[(1, 0)], 6.0);
    // Round trip through the file form.
    let back = StaticGain::from_toml_str(&ok.to_toml_string().unwrap(), "rt").unwrap();
    assert_eq!(back.gain, ok.gain);
}

#[test]
fn committed_example_file_is_the_built_in_rotor() {
    // examples/rotor-default.toml is written by `hydrorotor system example --full`.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rotor-default.toml");
    let loaded = hydrorotor::rotor::load_rotor(&path).unwrap();
    let built = default_rotor_full().rotor;
    // Full-precision TOML round trip: exact.
    assert_eq!(loaded.mass, built.mass);
    assert_eq!(loaded.stiffness, built.stiffness);
    assert_eq!(loaded.damping, built.damping);
    assert_eq!(loaded.gyroscopic, built.gyroscopic);
    assert_eq!(loaded.bearing_jacobian, built.bearing_jacobian);
    assert_eq!(loaded.unbalance, built.unbalance);
    assert_eq!(loaded.dof_names, built.dof_names);
}
