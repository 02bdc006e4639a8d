//! The coupled system (eq. 25–30) with a large FE rotor (issue 11 item 5): the exact sparse
//! unbalance response and the Craig–Bampton reduced rotor against the full dense model, on a
//! uniform rotor that both can solve.

use faer::Mat;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::craig_bampton::{craig_bampton_sparse, mode_check, CbModes};
use hydrorotor::rotor::fe::uniform_rotor;
use hydrorotor::rotor::{RotorModel, SparseRotor};
use hydrorotor::system::controller::Controller;
use hydrorotor::system::coupled::OutputRow;
use hydrorotor::system::example::{craig_bampton, ExampleRotor};
use hydrorotor::system::response::{eigenvalues_with, unbalance_response_with};
use hydrorotor::system::sparse_response::unbalance_response_sparse;
use num_complex::Complex64;
use std::f64::consts::TAU;

fn models(n: usize) -> (SparseRotor, RotorModel) {
    let sp = uniform_rotor(n).assemble_sparse().unwrap();
    let dense = sp.to_dense().unwrap();
    (sp, dense)
}

/// A static gain on x_L, y_L and their velocities (V/m, V·s/m): small enough to keep the
/// loop stable, large enough to move the response (checked below).
fn gain() -> Controller {
    let mut k = Mat::<f64>::zeros(2, 6);
    k[(0, 0)] = 2e3;
    k[(1, 1)] = 2e3;
    k[(0, 2)] = 5.0;
    k[(1, 3)] = 5.0;
    Controller::Static(k)
}

fn row_of(model: &RotorModel, name: &str) -> OutputRow {
    let i = model.dof_index(name).unwrap();
    OutputRow {
        name: name.into(),
        row: (0..model.n_dof())
            .map(|j| if j == i { 1.0 } else { 0.0 })
            .collect(),
    }
}

/// Sparse exact coupled unbalance response = dense coupled response, open loop and under a
/// gain, at the measured outputs, an interior node and the kept coordinates. Both solve the
/// same linear system (the sparse path eliminates the actuator states analytically, the dense
/// one keeps them), so they differ by rounding only: 1e-9 relative to the largest amplitude
/// of each output; a missing
/// actuator term shows as the gain's effect, checked below to be > 1e-2.
#[test]
fn sparse_coupled_unbalance_matches_dense() {
    let (sp, dense) = models(60);
    let act = ActuatorParams::paper_fig6();
    let speeds: Vec<f64> = (0..40).map(|k| 2.0 + 4.0 * k as f64).collect();
    let extra = vec![row_of(&dense, "x20"), row_of(&dense, "beta40")];
    let keep = [dense.dof_index("y30").unwrap(), 0];
    let ctl = gain();
    let mut moved = 0.0f64;
    let mut open_x: Vec<Complex64> = Vec::new();
    for c in [None, Some(&ctl)] {
        let d = unbalance_response_with(&dense, &act, c, &extra, &speeds, &NoProgress).unwrap();
        let s = unbalance_response_sparse(&sp, &act, c, &extra, &keep, &speeds, &NoProgress).unwrap();
        assert_eq!(d.output_names, s.output_names);
        for o in 0..d.output_names.len() {
            let (a, b) = (d.output(o), s.output(o));
            let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(scale > 0.0);
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                let e = (x - y).norm() / scale;
                assert!(
                    e < 1e-9,
                    "{} at {} Hz: {x} vs {y} ({e:e})",
                    d.output_names[o],
                    speeds[k]
                );
            }
        }
        for (k, (dq, sq)) in d.coords.iter().zip(&s.coords).enumerate() {
            for (c, &i) in keep.iter().enumerate() {
                let scale = d.coords.iter().map(|q| q[i].norm()).fold(0.0, f64::max);
                assert!(
                    (dq[i] - sq[c]).norm() < 1e-9 * scale,
                    "coordinate {i} at {} Hz",
                    speeds[k]
                );
            }
        }
        for (dv, sv) in d.voltage.iter().zip(&s.voltage) {
            for r in 0..2 {
                assert!(
                    (dv[r] - sv[r]).norm() <= 1e-9 * dv[r].norm().max(1e-300),
                    "{dv:?} vs {sv:?}"
                );
            }
        }
        match c {
            None => open_x = d.output(0),
            Some(_) => {
                for (a, b) in open_x.iter().zip(d.output(0)) {
                    moved = moved.max((a - b).norm() / a.norm());
                }
            }
        }
    }
    assert!(
        moved > 1e-2,
        "the gain does not change the response ({moved:e}): the test is blind"
    );
}

/// Nearest-neighbour match of each reduced coupled eigenvalue below `band_hz` in the full list.
fn worst_match(full: &[Complex64], reduced: &[Complex64], band_hz: f64) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut n = 0;
    for l in reduced.iter().filter(|l| l.im > 0.0 && l.im / TAU <= band_hz) {
        let d = full.iter().map(|m| (m - l).norm()).fold(f64::INFINITY, f64::min);
        worst = worst.max(d / l.norm());
        n += 1;
    }
    (worst, n)
}

/// The Craig–Bampton rotor (sparse construction) against the full dense model in the coupled
/// system at 40 Hz: coupled eigenvalues below 300 Hz (rotor and actuator modes) and the coupled
/// unbalance response (x_L, y_L, ΔP_Vx and the interior node x20 through its basis row) at
/// 3…148 Hz, open loop and under a gain. Measured with 24 fixed-interface modes: eigenvalues
/// 6.4e-6 relative, response 2.2e-5 of the peak, [`mode_check`] 4.5e-5 (at 276 Hz); the
/// tolerances (3e-5, 1e-4, 2e-4) are about 4× those, and the 4-mode reduction (6.7e-4) must
/// be worse, so a reduction that stops converging with the mode count fails. Not exact by
/// construction: the truncated interior modes are what is lost. The dense twin
/// [`craig_bampton`] with as many modes is no more accurate (measured 1.9e-2 on these
/// eigenvalues; the cause of its larger error is not investigated here).
#[test]
fn craig_bampton_coupled_matches_full() {
    let (sp, dense) = models(60);
    let act = ActuatorParams::paper_fig6();
    let cb = craig_bampton_sparse(&sp, CbModes::Count(24)).unwrap();
    assert_eq!(cb.model.n_dof(), 26);
    assert_eq!(cb.boundary.len(), 2);
    let speed_hz = 40.0;
    let full_ev = eigenvalues_with(&dense, &act, None, speed_hz).unwrap();
    let red_ev = eigenvalues_with(&cb.model, &act, None, speed_hz).unwrap();
    let (e24, n24) = worst_match(&full_ev, &red_ev, 300.0);
    assert!(n24 >= 4, "only {n24} coupled modes below 300 Hz");
    assert!(e24 < 3e-5, "coupled eigenvalues: worst relative error {e24:e}");
    let cb4 = craig_bampton_sparse(&sp, CbModes::Count(4)).unwrap();
    let ev4 = eigenvalues_with(&cb4.model, &act, None, speed_hz).unwrap();
    let (e4, _) = worst_match(&full_ev, &ev4, 300.0);
    assert!(e4 > e24, "4 modes ({e4:e}) not worse than 24 ({e24:e})");

    // the dense twin with the same number of modes
    let twin = craig_bampton(
        &ExampleRotor {
            rotor: dense.clone(),
            runner: Vec::new(),
        },
        24,
    )
    .unwrap();
    let twin_ev = eigenvalues_with(&twin.rotor, &act, None, speed_hz).unwrap();
    let (et, _) = worst_match(&full_ev, &twin_ev, 300.0);
    assert!(
        e24 <= et,
        "sparse Craig–Bampton {e24:e} less accurate than the dense twin {et:e}"
    );

    // unbalance response at x_L and x20 (reduced row from the basis)
    let speeds: Vec<f64> = (0..30).map(|k| 3.0 + 5.0 * k as f64).collect();
    let full_extra = vec![row_of(&dense, "x20")];
    let red_extra = vec![OutputRow {
        name: "x20".into(),
        row: cb.row_of("x20").unwrap(),
    }];
    let ctl = gain();
    for c in [None, Some(&ctl)] {
        let d = unbalance_response_with(&dense, &act, c, &full_extra, &speeds, &NoProgress).unwrap();
        let r = unbalance_response_with(&cb.model, &act, c, &red_extra, &speeds, &NoProgress).unwrap();
        for o in [0, 1, 4, 6] {
            let (a, b) = (d.output(o), r.output(o));
            let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let worst = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).norm() / scale)
                .fold(0.0, f64::max);
            assert!(worst < 1e-4, "{}: worst {worst:e}", d.output_names[o]);
        }
    }

    // the accuracy statement of the output
    let chk = mode_check(&sp, &cb, act.c_l_n_per_m, speed_hz, 300.0).unwrap();
    assert!(!chk.full_hz.is_empty());
    assert_eq!(chk.full_hz.len(), chk.reduced_hz.len());
    assert!(chk.worst_rel_error < 2e-4, "{chk:?}");
    let chk4 = mode_check(&sp, &cb4, act.c_l_n_per_m, speed_hz, 300.0).unwrap();
    assert!(chk4.worst_rel_error >= chk.worst_rel_error, "{chk4:?} vs {chk:?}");
}

/// `Cover` keeps the fewest fixed-interface modes reaching the frequency.
#[test]
fn craig_bampton_cover() {
    let (sp, _) = models(60);
    let cb = craig_bampton_sparse(
        &sp,
        CbModes::Cover {
            freq_hz: 2000.0,
            max: 60,
        },
    )
    .unwrap();
    let hz = &cb.fixed_interface_hz;
    assert!(hz.len() >= 4 && hz.len() < 60, "{hz:?}");
    assert!(*hz.last().unwrap() >= 2000.0, "{hz:?}");
    if hz.len() > 4 {
        assert!(hz[hz.len() - 2] < 2000.0, "{hz:?}");
    }
    assert!(hz.windows(2).all(|w| w[0] <= w[1] * (1.0 + 1e-12)));
}
