//! Dynamic output feedback (system::dynamic) against independent constructions: the LQG
//! closed-loop spectrum equals the union of the LQR and observer spectra (separation principle),
//! the closed-loop unbalance response equals the transfer-function loop algebra of the plant and
//! controller evaluated separately, and a static gain wrapped as a controller reproduces the
//! static analyses.

use faer::Mat;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::coupled::CoupledSystem;
use hydrorotor::system::dynamic::{
    design_lqg, eigenvalues_dynamic, unbalance_response_dynamic, DynamicController, DEFAULT_NOISE_RATIO,
};
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::response::unbalance_response;
use num_complex::Complex64;

fn cinv(m: &Mat<Complex64>) -> Mat<Complex64> {
    use faer::linalg::solvers::DenseSolveCore;
    m.partial_piv_lu().inverse()
}

#[test]
fn lqg_closed_loop_is_stable_with_the_separated_spectrum_at_the_design_speed() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let k = design_lqg(
        &ex.rotor,
        &act,
        100.0,
        &DesignWeights::default(),
        DEFAULT_NOISE_RATIO,
    )
    .unwrap();
    let ev = eigenvalues_dynamic(&ex.rotor, &act, &k, 100.0).unwrap();
    let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    println!(
        "LQG: {} controller states, closed-loop max Re λ = {max_re:.4} 1/s",
        k.n_states()
    );
    assert!(max_re < 0.0);
    // Separation: spec(A_cl) = spec(A − B K_r) ∪ spec(A_k + L C_m − … ) — computed here as
    // spec(A − B K_r) ∪ spec(A − L C_m), with A − L C_m = A_k + B K_r in the controller's
    // coordinates (K_r = −C_k / su, so B K_r = −B̃ C̃_k … ): rebuilt from the scaled design.
    let sc =
        hydrorotor::system::control::design_lqr_scaled(&ex.rotor, &act, 100.0, &DesignWeights::default())
            .unwrap();
    let a_lqr = &sc.a - &sc.b * &sc.k;
    // A − L C_m = A_k + B̃ K̃ (A_k = Ã − B̃K̃ − L C_m).
    let a_obs = &k.sys.a + &sc.b * &sc.k;
    let mut sep: Vec<Complex64> = a_lqr.eigenvalues().unwrap();
    sep.extend(a_obs.eigenvalues().unwrap());
    let scale = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    // Every closed-loop eigenvalue has a partner in the separated set (eigenvalue conditioning
    // of the 36-state loop: observed ~1e-9 of the spectral radius; limit 1e-6).
    for l in &ev {
        let d = sep.iter().map(|s| (s - l).norm()).fold(f64::INFINITY, f64::min);
        assert!(
            d <= 1e-6 * scale,
            "λ = {l}: nearest separated eigenvalue {d:e} away"
        );
    }
    assert_eq!(ev.len(), sep.len());
}

#[test]
fn dynamic_closed_loop_response_equals_the_loop_algebra_of_separate_transfer_functions() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let k = design_lqg(
        &ex.rotor,
        &act,
        100.0,
        &DesignWeights::default(),
        DEFAULT_NOISE_RATIO,
    )
    .unwrap();
    let speeds = [20.0, 51.0, 100.0, 190.0];
    let dynr = unbalance_response_dynamic(&ex.rotor, &act, &k, &ex.runner, &speeds).unwrap();
    let u = ex.rotor.unbalance();
    for (si, &s) in speeds.iter().enumerate() {
        let omega = std::f64::consts::TAU * s;
        let cs = CoupledSystem::new(&ex.rotor, &act, hydrorotor::units::RadPerS(omega), &ex.runner).unwrap();
        let sp = Complex64::new(0.0, omega);
        // Open-loop transfer functions, evaluated separately: plant u → y_all, h → y_all, and the
        // controller y → u.
        let g = cs.plant_with_forces(None).unwrap().eval_dense(sp).unwrap(); // outputs × (2 + f)
        let gc = k.sys.eval_dense(sp).unwrap(); // 2 × 6
        let p = cs.plant.n_outputs();
        let f = ex.rotor.n_dof();
        let gyu = Mat::from_fn(p, 2, |i, j| g[(i, j)]);
        let w = Mat::from_fn(p, 1, |i, _| {
            (0..f).map(|c| g[(i, 2 + c)] * u[c]).sum::<Complex64>() * omega * omega
        });
        // u = G_c y_m, y = G_yu u + w  ⇒  u = (I − G_c G_mu)⁻¹ G_c w_m.
        let gmu = Mat::from_fn(6, 2, |i, j| gyu[(i, j)]);
        let wm = Mat::from_fn(6, 1, |i, _| w[(i, 0)]);
        let i2 = Mat::<Complex64>::identity(2, 2);
        let uu = cinv(&(&i2 - &gc * &gmu)) * (&gc * &wm);
        let y = &gyu * &uu + &w;
        let scale = (0..p).map(|i| y[(i, 0)].norm()).fold(0.0, f64::max);
        for i in 0..p {
            let e = (dynr[si][i] - y[(i, 0)]).norm();
            // Two routes through differently conditioned solves (36-state LU vs 2×2 loop
            // algebra on 18-state transfer functions): observed ~1e-12 relative; limit 1e-8.
            assert!(
                e <= 1e-8 * scale.max(y[(i, 0)].norm()),
                "{s} Hz output {i}: {} vs {}",
                dynr[si][i],
                y[(i, 0)]
            );
        }
        for r in 0..2 {
            assert!((dynr[si][p + r] - uu[(r, 0)]).norm() <= 1e-8 * uu[(r, 0)].norm().max(1e-30));
        }
    }
}

#[test]
fn a_static_gain_as_controller_reproduces_the_static_analyses() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let g = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let k = DynamicController::from_static(&g.gain).unwrap();
    let speeds = [30.0, 51.0, 192.0];
    let stat = unbalance_response(&ex.rotor, &act, Some(&g.gain), &ex.runner, &speeds, &NoProgress).unwrap();
    let dynr = unbalance_response_dynamic(&ex.rotor, &act, &k, &ex.runner, &speeds).unwrap();
    for s in 0..speeds.len() {
        let p = stat.outputs[s].len();
        for i in 0..p {
            let e = (stat.outputs[s][i] - dynr[s][i]).norm();
            assert!(e <= 1e-10 * stat.outputs[s][i].norm().max(1e-30), "output {i}");
        }
        for r in 0..2 {
            assert!((stat.voltage[s][r] - dynr[s][p + r]).norm() <= 1e-10 * stat.voltage[s][r].norm());
        }
    }
    // Loop transfer: the static convention L = K C_y (sI − A)⁻¹ B.
    let cs = CoupledSystem::new(
        &ex.rotor,
        &act,
        hydrorotor::units::RadPerS(std::f64::consts::TAU * 100.0),
        &[],
    )
    .unwrap();
    let l_dyn = k.loop_transfer(&cs).unwrap();
    let l_stat = hydrorotor::system::margins::loop_transfer(&ex.rotor, &act, &g.gain, 100.0).unwrap();
    for fhz in [5.0, 51.0, 300.0] {
        let sp = Complex64::new(0.0, std::f64::consts::TAU * fhz);
        let (a, b) = (l_dyn.eval_dense(sp).unwrap(), l_stat.eval_dense(sp).unwrap());
        for i in 0..2 {
            for j in 0..2 {
                assert!((a[(i, j)] - b[(i, j)]).norm() <= 1e-12 * b[(i, j)].norm().max(1e-12));
            }
        }
    }
}
