//! CARE and Lyapunov solvers against scipy and the closed-form CAREX cases (issue 12).
//!
//! Data: tests/data/care_random_n100.json and tests/data/carex.json, written by
//! tools/compare/care_data.py (numpy/scipy); the known solutions of CAREX are the closed forms
//! of Benner, Laub & Mehrmann (1995), evaluated in double precision.

use faer::Mat;
use hydrorotor::lti::lyapunov::{lyapunov_bartels_stewart, lyapunov_sign};
use hydrorotor::lti::riccati::{care, CareMethod};
use serde_json::Value;

fn mat(v: &Value) -> Mat<f64> {
    let rows = v.as_array().unwrap();
    let ncols = rows[0].as_array().unwrap().len();
    Mat::from_fn(rows.len(), ncols, |i, j| rows[i][j].as_f64().unwrap())
}

fn load(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn random_care_of_issue_12_is_solved_better_than_scipy() {
    // numpy default_rng(1): A = randn(100,100) (unstable, eigenvalues to |λ| ≈ 10), B =
    // randn(100,4), Q = I, R = I. ‖X‖ ≈ 6e10: U₁₁ has κ ≈ 1e11, and scipy's relative residual
    // is 1.7e-5. Required: residual ≤ 2e-5 (the issue) and ≤ scipy's, a stable closed loop.
    let d = load("care_random_n100.json");
    let (a, b, q, r) = (mat(&d["a"]), mat(&d["b"]), mat(&d["q"]), mat(&d["r"]));
    let s = care(&a, &b, &q, &r).unwrap();
    let scipy_res = d["residual_scipy"].as_f64().unwrap();
    println!(
        "residual {:.2e} (scipy {scipy_res:.2e}), {} Newton steps, closed loop max Re λ {:.4}, κ(U₁₁) {:.2e}",
        s.residual, s.newton_steps, s.closed_loop_max_re, s.subspace_condition
    );
    assert!(s.residual <= 2e-5 && s.residual <= scipy_res);
    assert!(s.closed_loop_max_re < 0.0);
    assert_eq!(s.method, CareMethod::SchurVectors);
    // Both are the stabilising solution: they agree to the accuracy the conditioning allows
    // (scipy's own residual 1.7e-5 bounds its relative error loosely; 1e-3 relative).
    let xs = mat(&d["x_scipy"]);
    let diff = (&s.x - &xs).norm_l2() / xs.norm_l2();
    println!("relative difference to scipy's X: {diff:.2e}");
    assert!(diff < 1e-3, "{diff:e}");
}

#[test]
fn carex_closed_form_cases_are_solved_to_their_known_solutions() {
    // Tolerance per case: the relative error to the closed form must be no worse than scipy's
    // (stored beside the data) or 1e-12, whichever is larger. The well-conditioned cases thus
    // need ~1e-12, the ill-conditioned ones (2.1: X₁₁ ≈ 2e12; 2.5: Q indefinite with a
    // near-double Hamiltonian eigenvalue; 2.6: ‖X‖ ≈ 1e12 with κ(X) ≈ 1e18; 4.2: a 21×21 Jordan
    // block, X(1, n) = 1) may lose what the condition number costs any backward-stable solver,
    // but no more than scipy loses.
    for c in load("carex.json").as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        let s = care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("CAREX {name}: {e}"));
        let err = if let Some(x) = c.get("x") {
            let x = mat(x);
            (&s.x - &x).norm_l2() / x.norm_l2()
        } else {
            let k = c["known_entry"].as_array().unwrap();
            let (i, j, v) = (
                k[0].as_u64().unwrap() as usize,
                k[1].as_u64().unwrap() as usize,
                k[2].as_f64().unwrap(),
            );
            (s.x[(i, j)] - v).abs() / v.abs()
        };
        let scipy = c["scipy_rel_error"].as_f64().unwrap();
        println!(
            "CAREX {name:<28} rel. error {err:.2e} (scipy {scipy:.2e}), residual {:.2e} (scipy {:.2e}), {} Newton steps",
            s.residual,
            c["residual_scipy"].as_f64().unwrap(),
            s.newton_steps
        );
        assert!(
            err <= scipy.max(1e-12),
            "CAREX {name}: {err:e} > scipy's {scipy:e}"
        );
        assert!(s.closed_loop_max_re < 0.0, "CAREX {name}");
    }
}

#[test]
fn lyapunov_methods_agree_with_the_care_closed_loop() {
    // The CARE identity (A − BK)ᵀX + X(A − BK) + Q + KᵀRK = 0 gives an independent Lyapunov
    // problem with known solution X: both Lyapunov methods must return it.
    let c = &load("carex.json")[7]; // 4.1, n = 64
    let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
    let x = mat(&c["x"]);
    let k = &r * b.transpose() * &x; // R = I
    let acl = &a - &b * &k;
    let qk = &q + k.transpose() * &r * &k;
    for (name, f) in [
        (
            "Bartels–Stewart",
            lyapunov_bartels_stewart as fn(&Mat<f64>, &Mat<f64>) -> _,
        ),
        ("sign", lyapunov_sign),
    ] {
        let s = f(&acl, &qk).unwrap();
        let err = (&s.x - &x).norm_l2() / x.norm_l2();
        assert!(err < 1e-13, "{name}: {err:e}");
    }
}
