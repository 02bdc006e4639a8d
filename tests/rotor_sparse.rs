//! The sparse path against the dense reference (issue 11): modes by shift-invert
//! Krylov–Schur and the unbalance response by sparse LU agree with the dense eigen-
//! decomposition and dense LU to 1e-9 on every mode both find, each mode with a small
//! backward error; the size guard refuses a dense model that cannot fit.
//!
//! Tolerance 1e-9 (relative): both paths are backward stable, so their eigenvalues differ by
//! about cond(λ)·1e-16; the Krylov pairs are converged to a relative residual of 1e-12 on the
//! shift-inverted operator, which bounds their eigenvalue error near 1e-12 for these
//! well-separated, nearly normal modes. 1e-9 leaves that margin and still fails on any
//! assembly or linearisation error (those show at 1e-3 or worse).
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::fe::{uniform_rotor, FeRotorSpec};
use hydrorotor::rotor::modal::{mac, modes_at};
use hydrorotor::rotor::sparse_modal::{modes_sparse, ModeTarget};
use hydrorotor::rotor::unbalance::{
    node_probe, node_probe_sparse, unbalance_response, unbalance_response_sparse,
};
use hydrorotor::rotor::SparseRotor;
use hydrorotor::units::RadPerS;
use std::f64::consts::PI;

fn models(n: usize) -> (FeRotorSpec, SparseRotor) {
    let spec = uniform_rotor(n);
    let sparse = spec.assemble_sparse().unwrap();
    (spec, sparse)
}

#[test]
fn sparse_modes_match_dense() {
    let (spec, sp) = models(25);
    let dense = spec.assemble().unwrap();
    assert_eq!(sp.n_dof(), 104);
    for speed_rad_s in [0.0, 800.0, 3000.0] {
        let d = modes_at(&dense, RadPerS(speed_rad_s)).unwrap();
        let s = modes_sparse(&sp, RadPerS(speed_rad_s), 12, ModeTarget::Lowest).unwrap();
        assert_eq!(s.len(), 12);
        for (k, (a, b)) in d.iter().zip(&s).enumerate() {
            let rel = (a.eigenvalue() - b.eigenvalue()).norm() / a.eigenvalue().norm();
            assert!(
                rel < 1e-9,
                "speed {speed_rad_s}: mode {k} {} vs {} ({rel:e})",
                a.freq_hz,
                b.freq_hz
            );
            // Krylov pairs converge to 1e-12 relative on S = (A − σB)⁻¹B; mapped back to the
            // quadratic, the backward error grows by the conditioning of that map (measured
            // 2e-12 here, up to 1.2e-10 on 404 coordinates); 1e-9 still fails on any wrong
            // pencil or shape (those give ≥ 1e-6)
            assert!(b.residual < 1e-9, "mode {k} residual {:e}", b.residual);
            assert!(a.residual < 1e-9, "dense mode {k} residual {:e}", a.residual);
            assert!(mac(&a.shape, &b.shape) > 1.0 - 1e-9, "mode {k} MAC");
            assert_eq!(a.whirl, b.whirl);
        }
    }
}

/// Isotropic bearings at rest: every frequency is double (forward = backward). A single
/// Krylov sequence sees one vector of each 2-dimensional eigenspace; the locked restart
/// from a fresh direction must find the second copy, so sparse lists both, as dense does.
#[test]
fn double_eigenvalues_at_rest_are_found_twice() {
    let mut spec = uniform_rotor(20);
    for b in &mut spec.bearing {
        b.k_yy_n_m = b.k_xx_n_m.clone();
    }
    let sp = spec.assemble_sparse().unwrap();
    let d = modes_at(&spec.assemble().unwrap(), RadPerS(0.0)).unwrap();
    let s = modes_sparse(&sp, RadPerS(0.0), 8, ModeTarget::Lowest).unwrap();
    for k in 0..8 {
        let rel = (d[k].eigenvalue() - s[k].eigenvalue()).norm() / d[k].eigenvalue().norm();
        assert!(rel < 1e-9, "mode {k}: {} vs {}", d[k].freq_hz, s[k].freq_hz);
    }
    assert!((s[0].freq_hz - s[1].freq_hz).abs() < 1e-9 * s[0].freq_hz);
}

/// Modes near a shift: the 4 modes nearest 400 Hz are the dense modes nearest 400 Hz.
#[test]
fn modes_near_a_shift() {
    let (spec, sp) = models(30);
    let w = 1500.0;
    let mut d = modes_at(&spec.assemble().unwrap(), RadPerS(w)).unwrap();
    d.sort_by(|a, b| (a.freq_hz - 400.0).abs().total_cmp(&(b.freq_hz - 400.0).abs()));
    d.truncate(4);
    d.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    let s = modes_sparse(&sp, RadPerS(w), 4, ModeTarget::NearHz(400.0)).unwrap();
    for (a, b) in d.iter().zip(&s) {
        let rel = (a.eigenvalue() - b.eigenvalue()).norm() / a.eigenvalue().norm();
        assert!(rel < 1e-9, "{} vs {}", a.freq_hz, b.freq_hz);
    }
}

#[test]
fn sparse_unbalance_matches_dense() {
    let (spec, sp) = models(40);
    let dense = spec.assemble().unwrap();
    let speeds: Vec<f64> = (0..60).map(|k| 0.5 + k as f64 * 3.1).collect();
    let pd = node_probe(&dense, "13").unwrap();
    let ps = node_probe_sparse(&sp, "13").unwrap();
    let a = unbalance_response(&dense, &pd, &speeds, &NoProgress).unwrap();
    let b = unbalance_response_sparse(&sp, &ps, &speeds, &NoProgress).unwrap();
    for (p, q) in a.iter().zip(&b) {
        let scale = p.x.norm() + p.y.norm();
        assert!(
            (p.x - q.x).norm() + (p.y - q.y).norm() < 1e-9 * scale,
            "at {} Hz",
            p.speed_hz
        );
    }
}

/// Speed-dependent, cross-coupled bearing tables go through the same pattern positions.
#[test]
fn speed_tables_match_dense() {
    let text = r#"
actuator_node = 12
[[material]]
name = "steel"
density_kg_m3 = 7810.0
youngs_modulus_pa = 211e9
poisson_ratio = 0.3
[[shaft]]
length_m = 0.1
outer_diameter_m = 0.05
inner_diameter_m = 0.0
material = "steel"
count = 12
[[disk]]
node = 6
mass_kg = 20.0
ip_kg_m2 = 0.4
id_kg_m2 = 0.2
[[bearing]]
node = 0
speeds_hz = [0.0, 100.0]
k_xx_n_m = [1e6, 2e6]
k_xy_n_m = [0.0, 3e5]
k_yx_n_m = [0.0, -3e5]
k_yy_n_m = [1.5e6, 2.5e6]
c_xx_ns_m = [100.0, 400.0]
c_yy_ns_m = 300.0
[[bearing]]
node = 12
k_xx_n_m = 1e6
k_yy_n_m = 1e6
c_xx_ns_m = 50.0
c_yy_ns_m = 50.0
[[unbalance]]
node = 6
magnitude_kg_m = 1e-4
phase_deg = 0.0
"#;
    let spec: FeRotorSpec = toml::from_str(text).unwrap();
    let dense = spec.assemble().unwrap();
    let sp = spec.assemble_sparse().unwrap();
    for hz in [0.0, 37.0, 150.0] {
        let w = 2.0 * PI * hz;
        let d = modes_at(&dense, RadPerS(w)).unwrap();
        let s = modes_sparse(&sp, RadPerS(w), 6, ModeTarget::Lowest).unwrap();
        for (a, b) in d.iter().zip(&s) {
            let rel = (a.eigenvalue() - b.eigenvalue()).norm() / a.eigenvalue().norm();
            assert!(rel < 1e-9, "{hz} Hz: {} vs {}", a.freq_hz, b.freq_hz);
        }
    }
    let speeds = [5.0, 50.0, 120.0];
    let a = unbalance_response(&dense, &node_probe(&dense, "6").unwrap(), &speeds, &NoProgress).unwrap();
    let b =
        unbalance_response_sparse(&sp, &node_probe_sparse(&sp, "6").unwrap(), &speeds, &NoProgress).unwrap();
    for (p, q) in a.iter().zip(&b) {
        assert!((p.x - q.x).norm() + (p.y - q.y).norm() < 1e-9 * (p.x.norm() + p.y.norm()));
    }
    // dense → sparse → dense is exact
    let back = SparseRotor::from_dense(&dense).unwrap().to_dense().unwrap();
    assert_eq!(back.stiffness_at(300.0), dense.stiffness_at(300.0));
}

/// Item 6: a 20 000-element rotor (80 004 coordinates) assembles sparse in O(N) memory,
/// while its dense form (4 × 51 GB) is refused before allocation with an error that says so.
#[test]
fn size_guard_refuses_dense_giant() {
    let spec = uniform_rotor(20_000);
    let sp = spec.assemble_sparse().unwrap();
    assert_eq!(sp.n_dof(), 80_004);
    let err = spec.assemble().unwrap_err().to_string();
    assert!(
        err.contains("too large for this machine") && err.contains("GiB"),
        "{err}"
    );
}

/// The banded LU (an FE rotor in its natural order: kl = ku = 7) and faer's general sparse LU
/// solve Z(s) alike (1e-9 relative); a model whose coordinates are scrambled is renumbered
/// by reverse Cuthill–McKee to a narrow band and gives the unbalance response of the natural
/// order (1e-9): the numbering changes only the rounding.
#[test]
fn banded_and_general_lu_agree() {
    use hydrorotor::rotor::sparse::{LuKind, ZSolver};
    use hydrorotor::rotor::RotorModel;
    use num_complex::Complex64 as C;
    let (spec, sp) = models(60);
    let banded = ZSolver::new(&sp).unwrap();
    assert_eq!(banded.lu_kind(), LuKind::Banded);
    assert_eq!(banded.band(), Some((7, 7)));
    let general = ZSolver::general(&sp).unwrap();
    assert_eq!(general.lu_kind(), LuKind::General);
    let f = sp.n_dof();
    for (s, w) in [
        (C::new(0.0, 300.0), 300.0),
        (C::new(-2.0, 1500.0), 800.0),
        (C::new(0.0, 0.0), 0.0),
    ] {
        let b: Vec<C> = (0..f).map(|i| C::new((i as f64 * 0.7).sin(), 1.0)).collect();
        let mut x1 = b.clone();
        assert!(banded.factor(s, w, "test").unwrap().solve_in_place(&mut x1));
        let mut x2 = b.clone();
        assert!(general.factor(s, w, "test").unwrap().solve_in_place(&mut x2));
        let scale = x2.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let diff = x1
            .iter()
            .zip(&x2)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(diff < 1e-9 * scale, "s = {s}: {diff:e} of {scale:e}");
    }
    // scramble: new coordinate k is old coordinate perm[k]
    let dense = spec.assemble().unwrap();
    let perm: Vec<usize> = (0..f).map(|k| (k * 37) % f).collect();
    let pm = |a: &faer::Mat<f64>| faer::Mat::from_fn(f, f, |i, j| a[(perm[i], perm[j])]);
    let scrambled = RotorModel {
        mass: pm(&dense.mass),
        damping: pm(&dense.damping),
        gyroscopic: pm(&dense.gyroscopic),
        stiffness: pm(&dense.stiffness),
        bearing_jacobian: faer::Mat::from_fn(2, f, |r, j| dense.bearing_jacobian[(r, perm[j])]),
        unbalance: perm.iter().map(|&o| dense.unbalance[o]).collect(),
        dof_names: perm.iter().map(|&o| dense.dof_names[o].clone()).collect(),
        speed_terms: dense
            .speed_terms
            .iter()
            .map(|t| {
                let mut t = t.clone();
                let map = t.map.clone();
                t.map = faer::Mat::from_fn(f, 2, |i, c| map[(perm[i], c)]);
                t
            })
            .collect(),
    };
    let sp2 = SparseRotor::from_dense(&scrambled).unwrap();
    let s2 = ZSolver::new(&sp2).unwrap();
    assert_eq!(s2.lu_kind(), LuKind::Banded);
    let (kl, ku) = s2.band().unwrap();
    assert!(kl + ku <= 40, "RCM band {kl} + {ku}");
    let speeds: Vec<f64> = (0..40).map(|k| 1.0 + k as f64 * 7.3).collect();
    let a =
        unbalance_response_sparse(&sp, &node_probe_sparse(&sp, "20").unwrap(), &speeds, &NoProgress).unwrap();
    let b = unbalance_response_sparse(
        &sp2,
        &node_probe_sparse(&sp2, "20").unwrap(),
        &speeds,
        &NoProgress,
    )
    .unwrap();
    for (p, q) in a.iter().zip(&b) {
        let scale = p.x.norm() + p.y.norm();
        assert!(
            (p.x - q.x).norm() + (p.y - q.y).norm() < 1e-9 * scale,
            "at {} Hz",
            p.speed_hz
        );
    }
}

/// Critical speeds on the sparse path (Campbell by Krylov–Schur, each crossing refined with the
/// few modes nearest the trial speed, `critical::modes_near_crossing`) equal those of the dense
/// path (dense Campbell, refinement on all modes) on a rotor both can solve. Each is Brent's
/// root to 1e-12 of the speed on eigenvalues accurate to ~1e-12 (sparse) and ~1e-13 (dense);
/// 1e-9 relative fails on a wrong mode followed (the next mode's crossing is ≥ 1e-3 away).
#[test]
fn sparse_critical_speeds_match_dense() {
    use hydrorotor::rotor::campbell::{campbell, campbell_sparse};
    use hydrorotor::rotor::critical::{
        modes_near_crossing, modes_near_crossing_from, refined_critical_speeds,
        refined_critical_speeds_guided,
    };
    let (spec, sp) = models(25);
    let dense = spec.assemble().unwrap();
    let speeds: Vec<f64> = (0..21).map(|i| 300.0 * i as f64 / 20.0).collect();
    let cd = campbell(&dense, &speeds, 8, &NoProgress).unwrap();
    let cs = campbell_sparse(&sp, &speeds, 8, &NoProgress).unwrap();
    let rd = refined_critical_speeds(&cd, &|s| modes_at(&dense, hydrorotor::units::Hz(s))).unwrap();
    let rs = refined_critical_speeds(&cs, &|s| modes_near_crossing(&sp, s, 12)).unwrap();
    // the command line's evaluator: Newton from the tracked mode, Krylov where refused
    let rn = refined_critical_speeds_guided(&cs, &|s, g| modes_near_crossing_from(&sp, s, 12, g)).unwrap();
    assert!(rd.len() >= 2, "only {} critical speeds in 0–300 Hz", rd.len());
    assert_eq!(rd.len(), rs.len());
    assert_eq!(rd.len(), rn.len());
    for (a, b) in rd.iter().zip(&rs).chain(rd.iter().zip(&rn)) {
        let rel = (a.speed_hz - b.speed_hz).abs() / a.speed_hz;
        assert!(
            rel < 1e-9,
            "dense {} Hz vs sparse {} Hz ({rel:e})",
            a.speed_hz,
            b.speed_hz
        );
        assert_eq!(a.whirl, b.whirl);
        assert!((a.damping_ratio - b.damping_ratio).abs() < 1e-8 * a.damping_ratio.abs().max(1e-3));
    }
}

/// Newton's method from the mode at a nearby speed (one grid step of a Campbell sweep) gives
/// the Krylov path's mode there: eigenvalue to 1e-9 relative (the sparse/dense agreement of
/// these tests), backward error ≤ 1e-14, same whirl; a guide whose shape belongs to another
/// mode never comes back as a mode with that guide's shape unless it is an eigenpair.
#[test]
fn newton_continues_a_mode_to_a_nearby_speed() {
    use hydrorotor::rotor::sparse_modal::mode_by_newton;
    let (_, sp) = models(60);
    let (w0, w1) = (600.0, 640.0);
    let before = modes_sparse(&sp, RadPerS(w0), 8, ModeTarget::Lowest).unwrap();
    let after = modes_sparse(&sp, RadPerS(w1), 8, ModeTarget::Lowest).unwrap();
    let mut continued = 0;
    for g in &before {
        let Some(m) = mode_by_newton(&sp, RadPerS(w1), g).unwrap() else {
            continue;
        };
        continued += 1;
        let k = (0..after.len())
            .max_by(|&a, &b| mac(&after[a].shape, &g.shape).total_cmp(&mac(&after[b].shape, &g.shape)))
            .unwrap();
        let rel = (m.eigenvalue() - after[k].eigenvalue()).norm() / after[k].eigenvalue().norm();
        assert!(
            rel < 1e-9,
            "{} Hz vs Krylov {} Hz ({rel:e})",
            m.freq_hz,
            after[k].freq_hz
        );
        assert!(
            m.residual <= 1e-14_f64.max(g.residual),
            "backward error {:e}",
            m.residual
        );
        assert_eq!(m.whirl, after[k].whirl);
    }
    assert!(continued >= 6, "Newton continued only {continued} of 8 modes");
    // the eigenvalue of mode 1 with the shape of mode 5: whatever comes back is an eigenpair
    // of the model at w1 with a shape like mode 5's, or nothing
    let mut wrong = before[0].clone();
    wrong.shape = before[4].shape.clone();
    if let Some(m) = mode_by_newton(&sp, RadPerS(w1), &wrong).unwrap() {
        assert!(m.residual <= 1e-14_f64.max(wrong.residual));
        assert!(mac(&m.shape, &before[4].shape) >= 0.9);
        assert!(after
            .iter()
            .any(|a| (a.eigenvalue() - m.eigenvalue()).norm() < 1e-8 * a.eigenvalue().norm()));
    }
}
