//! Analyses on the rotor: whirl classification, Campbell tracking and critical speeds,
//! unbalance response against a closed form, Ritz reduction, speed-dependent bearings.
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::campbell::campbell;
use hydrorotor::rotor::modal::{modes_at, Whirl};
use hydrorotor::rotor::reduction::ritz_reduce;
use hydrorotor::rotor::unbalance::{node_probe, unbalance_response};
use hydrorotor::rotor::{rotor_from_toml_str, RotorModel};
use num_complex::Complex64;
use std::f64::consts::PI;

fn friswell_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/rotor-friswell-5-9-1.toml"
    ))
    .unwrap()
}

fn friswell() -> RotorModel {
    rotor_from_toml_str(&friswell_text(), "friswell.toml").unwrap()
}

/// The same rotor with 200 N·s/m bearing damping (finite resonance peaks).
fn friswell_damped() -> RotorModel {
    let t = friswell_text().replace(
        "kyy_n_per_m = 1e6\n",
        "kyy_n_per_m = 1e6\ncxx_n_s_per_m = 200.0\ncyy_n_s_per_m = 200.0\n",
    );
    rotor_from_toml_str(&t, "friswell-damped.toml").unwrap()
}

/// On an isotropic rotor every mode is a circular whirl: forward modes have no backward
/// component (|X − iY| ≈ 0 at every node) and vice versa, and the time-domain orbit of the
/// largest node turns from x towards y (x ẏ − y ẋ > 0) exactly for the forward ones. Forward
/// frequencies rise with speed and backward ones fall (gyroscopic stiffening), which checks
/// the sign of G against the convention independently of the classifier.
#[test]
fn isotropic_whirl_follows_sign_convention() {
    let m = friswell();
    let w = 4000.0 * PI / 30.0;
    let at0 = modes_at(&m, hydrorotor::units::RadPerS(0.0)).unwrap();
    let at = modes_at(&m, hydrorotor::units::RadPerS(w)).unwrap();
    let i = Complex64::new(0.0, 1.0);
    for (k, md) in at.iter().take(6).enumerate() {
        assert!(
            matches!(md.whirl, Whirl::Forward | Whirl::Backward),
            "{:?}",
            md.whirl
        );
        let mut best = (0.0, 0.0);
        for node in 0..=6 {
            let (x, y) = (md.shape[4 * node], md.shape[4 * node + 1]);
            let (fw, bw) = ((x + i * y).norm(), (x - i * y).norm());
            let minor = fw.min(bw);
            assert!(
                minor < 1e-8 * (fw + bw).max(1e-300) + 1e-12,
                "mode {k} node {node} not circular"
            );
            // x(t) = Re(X e^{iωt}): x ẏ − y ẋ at t = 0 is ω·Im(X·conj(Y))
            let momentum = md.eigenvalue_im_rad_s * (x * y.conj()).im;
            if fw + bw > best.0 {
                best = (fw + bw, momentum);
            }
        }
        assert_eq!(
            best.1 > 0.0,
            md.whirl == Whirl::Forward,
            "mode {k}: orbit direction vs classification"
        );
        let f0 = at0[2 * (k / 2)].freq_hz;
        match md.whirl {
            Whirl::Forward => assert!(md.freq_hz > f0, "forward mode {k} must stiffen"),
            Whirl::Backward => assert!(md.freq_hz < f0, "backward mode {k} must soften"),
            other => panic!("mode {k}: {other:?}"),
        }
    }
}

/// Tracking by MAC through crossings: over 0–500 Hz the backward branch of the third pair
/// falls through the forward branch of the second, so sorted order and tracked order differ
/// at the end; a tracked mode keeps its whirl at every speed (a swap at a crossing would flip
/// it) and ends on a true eigenvalue at the last speed.
#[test]
fn campbell_tracks_through_crossings() {
    let m = friswell();
    let speeds: Vec<f64> = (0..=100).map(|k| k as f64 * 5.0).collect();
    let c = campbell(&m, &speeds, 6, &NoProgress).unwrap();
    // the 6 modes of the first speed run through the whole range; modes that enter the lowest
    // 6 later (here 2) start their own tracks, so every speed lists its 6 lowest modes
    let from_start: Vec<usize> = (0..c.tracks.len()).filter(|&t| c.first[t] == 0).collect();
    assert_eq!(from_start.len(), 6);
    for k in 0..speeds.len() {
        let truth = modes_at(&m, hydrorotor::units::Hz(speeds[k])).unwrap();
        for md in truth.iter().take(6) {
            let listed = (0..c.tracks.len()).any(|t| {
                c.mode_at(t, k)
                    .is_some_and(|x| (x.freq_hz - md.freq_hz).abs() <= 1e-9 * md.freq_hz)
            });
            assert!(listed, "{} Hz at {} Hz not on any track", md.freq_hz, speeds[k]);
        }
    }
    for &t in &from_start {
        let tr = &c.tracks[t];
        assert_eq!(tr.len(), speeds.len());
        let w = tr[1].whirl;
        assert!(matches!(w, Whirl::Forward | Whirl::Backward), "track {t}: {w:?}");
        assert!(tr.iter().all(|md| md.whirl == w), "track {t} changes whirl");
    }
    let last: Vec<f64> = from_start.iter().map(|&t| c.tracks[t][100].freq_hz).collect();
    let mut sorted = last.clone();
    sorted.sort_by(f64::total_cmp);
    assert_ne!(
        last, sorted,
        "no crossing in this range: the test would be vacuous"
    );
    let truth = modes_at(&m, hydrorotor::units::RadPerS(2.0 * PI * 500.0)).unwrap();
    for f in &last {
        assert!(
            truth.iter().any(|md| (md.freq_hz - f).abs() < 1e-9 * f),
            "{f} Hz is not an eigenvalue"
        );
    }
    let csv = c.to_csv_string();
    assert!(csv.starts_with("speed_hz,mode,freq_hz,damping_ratio,log_dec,whirl\n"));
    assert_eq!(
        csv.lines().count(),
        1 + c.tracks.iter().map(Vec::len).sum::<usize>()
    );
}

/// Critical speeds from the 1× crossings, found by linear interpolation on a 1 Hz grid:
/// at each the mode's frequency equals the speed to the interpolation error O(h²·f'') —
/// checked to 1e-4 relative by a direct eigen-solution at the reported speed.
#[test]
fn critical_speeds_are_on_the_1x_line() {
    let m = friswell();
    let speeds: Vec<f64> = (0..=160).map(|k| k as f64).collect();
    let c = campbell(&m, &speeds, 6, &NoProgress).unwrap();
    let crit = c.critical_speeds();
    assert!(crit.len() >= 5, "{crit:?}");
    for cs in &crit {
        let modes = modes_at(&m, hydrorotor::units::RadPerS(2.0 * PI * cs.speed_hz)).unwrap();
        let best = modes
            .iter()
            .map(|md| (md.freq_hz - cs.speed_hz).abs() / cs.speed_hz)
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-4,
            "critical speed {} Hz: nearest mode off by {best:e}",
            cs.speed_hz
        );
    }
    // first forward critical lies between the 0-speed frequency and its 4000 rpm value
    let f1 = crit.iter().find(|c| c.whirl == Whirl::Forward).unwrap();
    assert!(f1.speed_hz > 13.79 && f1.speed_hz < 13.98, "{f1:?}");
}

/// Jeffcott rotor in matrix form (m, k, c isotropic, unbalance m·e on x/y): the closed form
/// is X = Ω² m e /(k − mΩ² + icΩ), Y = −iX (circular forward orbit, y lags x by 90°). One
/// 2×2 LU per speed: agreement to 1e-12 relative.
#[test]
fn jeffcott_closed_form() {
    let (mass, k, c, me) = (10.0, 1e6, 200.0, 1e-3);
    let text = format!(
        "[rotor]\nmass = [[{mass}, 0.0], [0.0, {mass}]]\ndamping = [[{c}, 0.0], [0.0, {c}]]\n\
         gyroscopic = [[0.0, 0.0], [0.0, 0.0]]\nstiffness = [[{k}, 0.0], [0.0, {k}]]\n\
         bearing_jacobian = [[1.0, 0.0], [0.0, 1.0]]\nunbalance_re = [{me}, 0.0]\nunbalance_im = [0.0, -{me}]\n\
         dof_names = [\"x1\", \"y1\"]\n"
    );
    let m = rotor_from_toml_str(&text, "jeffcott.toml").unwrap();
    let speeds: Vec<f64> = (0..=100).map(|k| k as f64 * 1.0).collect();
    let r = unbalance_response(&m, &node_probe(&m, "1").unwrap(), &speeds, &NoProgress).unwrap();
    for p in &r[1..] {
        let w = 2.0 * PI * p.speed_hz;
        let x = Complex64::new(w * w * me, 0.0) / Complex64::new(k - mass * w * w, c * w);
        let tol = 1e-12 * x.norm();
        assert!((p.x - x).norm() < tol);
        assert!((p.y - Complex64::new(0.0, -1.0) * x).norm() < tol);
        assert!((p.major_m() - x.norm()).abs() < tol && (p.minor_m() - x.norm()).abs() < tol);
        let dphi = (p.x_phase_deg() - p.y_phase_deg()).rem_euclid(360.0);
        assert!((dphi - 90.0).abs() < 1e-9, "y must lag x by 90°: {dphi}");
    }
    let t = hydrorotor::rotor::unbalance::to_csv_table(&r);
    assert_eq!(
        t.header.join(","),
        "speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,major_angle_rad"
    );
}

/// Ritz reduction of the 28-coordinate rotor (with bearing damping) to its 12 lowest
/// undamped modes at rest (cut 378 Hz): at 4000 rev/min the first six damped frequencies stay
/// within 1e-3 (measured ≤ 2.6e-4) and the unbalance response at disk node 4 from 0.5 to
/// 100 Hz, through three critical speeds, within 1e-2 relative (measured 1.5e-3).
#[test]
fn reduction_keeps_modes_and_unbalance_response() {
    let full = friswell_damped();
    let red = ritz_reduce(&full, 12, hydrorotor::units::RadPerS(0.0)).unwrap();
    assert_eq!(red.model.n_dof(), 12);
    assert_eq!(red.model.bearing_jacobian.ncols(), 12);
    // mass-normalised: M_r = I
    for i in 0..12 {
        for j in 0..12 {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((red.model.mass[(i, j)] - want).abs() < 1e-10);
        }
    }
    let w = 4000.0 * PI / 30.0;
    let a = modes_at(&full, hydrorotor::units::RadPerS(w)).unwrap();
    let b = modes_at(&red.model, hydrorotor::units::RadPerS(w)).unwrap();
    for (x, y) in a.iter().zip(&b).take(6) {
        let rel = (x.freq_hz - y.freq_hz).abs() / x.freq_hz;
        assert!(rel < 1e-3, "{} vs {} Hz", x.freq_hz, y.freq_hz);
        assert_eq!(x.whirl, y.whirl, "whirl from J_L in the reduced model");
    }
    let speeds: Vec<f64> = (1..=200).map(|k| k as f64 * 0.5).collect();
    let probe = node_probe(&full, "4").unwrap();
    let rf = unbalance_response(&full, &probe, &speeds, &NoProgress).unwrap();
    let rr = unbalance_response(&red.model, &(&probe * &red.basis), &speeds, &NoProgress).unwrap();
    for (p, q) in rf.iter().zip(&rr) {
        let e = ((p.x - q.x).norm() / p.x.norm()).max((p.y - q.y).norm() / p.y.norm());
        assert!(e < 1e-2, "{} Hz: rel. error {e:e}", p.speed_hz);
    }
    // too many modes is a clear error
    assert!(ritz_reduce(&full, 29, hydrorotor::units::RadPerS(0.0)).is_err());
}

/// Speed-dependent bearings: a table k_xx = [1e6, 2e6] at [0, 100] Hz gives exactly the
/// constant 1.5e6 model at 50 Hz (linear interpolation), and the end values beyond the table.
#[test]
fn bearing_tables_interpolate_linearly() {
    let base = friswell_text();
    let table = base.replacen(
        "node = 0\nkxx_n_per_m = 1e6\nkyy_n_per_m = 1e6\n",
        "node = 0\nspeeds_hz = [0.0, 100.0]\nkxx_n_per_m = [1e6, 2e6]\nkyy_n_per_m = 1e6\ncxy_n_s_per_m = [0.0, 40.0]\n",
        1,
    );
    assert_ne!(table, base);
    let mt = rotor_from_toml_str(&table, "table.toml").unwrap();
    assert_eq!(mt.speed_terms.len(), 1);
    let with = |k: f64, c: f64| {
        let t = base.replacen(
            "node = 0\nkxx_n_per_m = 1e6\n",
            &format!("node = 0\nkxx_n_per_m = {k}\ncxy_n_s_per_m = {c}\n"),
            1,
        );
        rotor_from_toml_str(&t, "const.toml").unwrap()
    };
    for (speed_hz, k, c) in [(50.0, 1.5e6, 20.0), (0.0, 1e6, 0.0), (250.0, 2e6, 40.0)] {
        let mc = with(k, c);
        let w = 2.0 * PI * speed_hz;
        let (qa, qb) = (mt.stiffness_at(w), mc.stiffness_at(w));
        let (pa, pb) = (mt.damping_at(w), mc.damping_at(w));
        for i in 0..qa.nrows() {
            for j in 0..qa.ncols() {
                assert!((qa[(i, j)] - qb[(i, j)]).abs() <= 1e-9 * qb.norm_max());
                assert!((pa[(i, j)] - pb[(i, j)]).abs() <= 1e-12 * pb.norm_max().max(1.0));
            }
        }
    }
    let e = rotor_from_toml_str(
        &table.replace("kxx_n_per_m = [1e6, 2e6]", "kxx_n_per_m = [1e6, 2e6, 3e6]"),
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`[[bearing]]` #1 (node 0)") && e.contains("kxx_n_per_m"),
        "{e}"
    );
}

/// Static correction: with the two shapes Q⁻¹J_Lᵀ in the basis the reduced model's static
/// compliance at the actuator bearing, J_L Q⁻¹ J_Lᵀ, equals the full one to rounding (1e-9
/// relative: the Ritz solution is exact when the exact solution lies in the basis), while
/// four modes alone miss a measurable part of it (> 1e-3); the kept modes are unchanged
/// (1e-9: they are exact eigenvectors of the augmented Rayleigh–Ritz problem).
#[test]
fn static_correction_restores_bearing_compliance() {
    use hydrorotor::lti::freq_response::solve_dense_real;
    use hydrorotor::rotor::reduction::ritz_reduce_static_corrected;
    let full = friswell_damped();
    let compliance = |m: &RotorModel| {
        let j = &m.bearing_jacobian;
        let x = solve_dense_real(&m.stiffness_at(0.0), &j.transpose().to_owned()).unwrap();
        j * &x
    };
    let h = compliance(&full);
    let plain = ritz_reduce(&full, 4, hydrorotor::units::RadPerS(0.0)).unwrap();
    let corr = ritz_reduce_static_corrected(&full, 4, hydrorotor::units::RadPerS(0.0)).unwrap();
    assert_eq!(corr.model.n_dof(), 6);
    let (hp, hc) = (compliance(&plain.model), compliance(&corr.model));
    let rel = |a: &faer::Mat<f64>| (a - &h).norm_max() / h.norm_max();
    println!(
        "bearing compliance error: plain {:e}, corrected {:e}",
        rel(&hp),
        rel(&hc)
    );
    assert!(rel(&hc) < 1e-9, "corrected: {:e}", rel(&hc));
    assert!(
        rel(&hp) > 1e-3,
        "plain 4 modes should miss static flexibility: {:e}",
        rel(&hp)
    );
    for k in 0..4 {
        assert!((plain.freqs_hz[k] - corr.freqs_hz[k]).abs() < 1e-9 * plain.freqs_hz[k]);
    }
    assert!(corr.freqs_hz[4] > corr.freqs_hz[3]);
}

/// Power balance of the steady unbalance response: from Xᴴ Z X = Xᴴ F with Z = Q − Ω²M +
/// iΩ(D + ΩG), Q, M, D symmetric and G skew, Im(Xᴴ F) = Ω Xᴴ D X — the mean power of the
/// unbalance force equals the power dissipated in the bearings, the gyroscopic forces doing no
/// work. Independent of the solver; checked to 1e-9 relative (rounding of one 28×28 LU,
/// amplified near resonance by the condition number ≈ 1e4) at 100 speeds.
#[test]
fn unbalance_power_balance() {
    use hydrorotor::rotor::unbalance::response_at;
    let m = friswell_damped();
    for k in 1..=100 {
        let w = 2.0 * PI * k as f64;
        let x = response_at(&m, hydrorotor::units::RadPerS(w)).unwrap();
        let f: Vec<Complex64> = m.unbalance.iter().map(|u| u * (w * w)).collect();
        let input: f64 = x.iter().zip(&f).map(|(a, b)| a.conj() * b).sum::<Complex64>().im;
        let mut dissipated = Complex64::new(0.0, 0.0);
        for i in 0..x.len() {
            for j in 0..x.len() {
                dissipated += x[i].conj() * m.damping[(i, j)] * x[j];
            }
        }
        let dissipated = w * dissipated.re;
        assert!(dissipated > 0.0);
        assert!(
            (input - dissipated).abs() < 1e-9 * dissipated,
            "{} Hz: {input} vs {dissipated}",
            k
        );
    }
}

/// J_L Q⁻¹ J_Lᵀ (2×2): the static compliance at the actuator bearing.
fn bearing_compliance(m: &RotorModel) -> faer::Mat<f64> {
    let q = m.stiffness_at(0.0);
    let qs = faer::Mat::<f64>::from_fn(q.nrows(), q.ncols(), |i, j| 0.5 * (q[(i, j)] + q[(j, i)]));
    let jt = m.bearing_jacobian.transpose().to_owned();
    let x = hydrorotor::lti::freq_response::solve_dense_real(&qs, &jt).unwrap();
    &m.bearing_jacobian * &x
}

/// The static-corrected reduction (issue 14: it was refused for every N on the shipped
/// matrix rotor) keeps the static compliance at the bearing exactly: J_L Q⁻¹ J_Lᵀ of the full
/// and of the reduced model agree to 1e-9 relative (the Gram–Schmidt and two dense solves lose
/// a few digits to the condition of Q; a missing static shape would leave an error of the
/// truncated modes' share, tens of per cent with one mode). The reduced mass stays the identity.
#[test]
fn static_correction_keeps_bearing_compliance() {
    use hydrorotor::rotor::reduction::ritz_reduce_static_corrected;
    let default = rotor_from_toml_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/rotor-default.toml"
        ))
        .unwrap(),
        "rotor-default.toml",
    )
    .unwrap();
    // The shipped matrix rotor is held only by the actuator (rigid-body modes, Q singular): the
    // reduction works and adds the two residual-flexibility shapes.
    for n in [2, 4] {
        let red = ritz_reduce_static_corrected(&default, n, hydrorotor::units::RadPerS(0.0)).unwrap();
        assert_eq!(red.model.n_dof(), n + 2, "default, n = {n}");
        assert!(red.freqs_hz.iter().all(|f| f.is_finite()));
    }
    for (name, model) in [("friswell", friswell())] {
        let full = bearing_compliance(&model);
        let scale = (0..2).map(|i| full[(i, i)].abs()).fold(0.0, f64::max);
        for n in [1, 2, 4] {
            let red = ritz_reduce_static_corrected(&model, n, hydrorotor::units::RadPerS(0.0)).unwrap();
            let f_r = red.model.n_dof();
            assert!(
                (n + 1..=n + 2).contains(&f_r),
                "{name} n = {n}: {f_r} coordinates"
            );
            let c = bearing_compliance(&red.model);
            for i in 0..2 {
                for j in 0..2 {
                    let err = (c[(i, j)] - full[(i, j)]).abs() / scale;
                    assert!(err < 1e-9, "{name} n = {n}: compliance [{i}][{j}] off by {err:e}");
                }
                for j in 0..f_r {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((red.model.mass[(i, j)] - want).abs() < 1e-12);
                }
            }
            // Plain truncation to one mode misses part of it: the correction is doing work.
            if n == 1 {
                let plain = ritz_reduce(&model, 1, hydrorotor::units::RadPerS(0.0)).unwrap();
                let q = plain.model.stiffness_at(0.0);
                let j0 = &plain.model.bearing_jacobian;
                let c0 = j0
                    * hydrorotor::lti::freq_response::solve_dense_real(&q, &j0.transpose().to_owned())
                        .unwrap_or_else(|| faer::Mat::zeros(1, 2));
                let err0 = (0..2)
                    .map(|i| (c0[(i, i)] - full[(i, i)]).abs())
                    .fold(0.0, f64::max)
                    / scale;
                assert!(err0 > 1e-3, "{name}: one mode alone already exact ({err0:e})?");
            }
        }
    }
}
