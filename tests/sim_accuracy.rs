//! Simulation accuracy (issue 13, case 7): `actuator simulate` reports an error estimate of its
//! outputs (a second run at rtol/100) and the default tolerance meets 1e-4 of the peak on the
//! 50 Hz sine of the issue — checked here against an independent reference run at rtol 1e-11.
mod common;

/// (exit code, stderr).
fn run(args: &[&str]) -> (i32, String) {
    let (code, _, err) = common::run(args);
    (code, err)
}

fn column(path: &std::path::Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let i = lines.next().unwrap().split(',').position(|h| h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn default_tolerance_meets_1e4_of_the_peak_and_the_estimate_is_reported() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-simacc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (out, refp, json) = (dir.join("s.csv"), dir.join("ref.csv"), dir.join("r.json"));
    let sine = [
        "actuator",
        "simulate",
        "--input",
        "sine",
        "--freq-hz",
        "50",
        "--amplitude-v",
        "1",
        "--duration-s",
        "0.5",
    ];
    let mut a = sine.to_vec();
    a.extend(["--out", out.to_str().unwrap(), "--report", json.to_str().unwrap()]);
    let (code, err) = run(&a);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("PASS ΔP_V error / peak"), "{err}");
    let mut r = sine.to_vec();
    r.extend([
        "--rtol",
        "1e-11",
        "--no-error-estimate",
        "--out",
        refp.to_str().unwrap(),
    ]);
    assert_eq!(run(&r).0, 0);
    let (p, pr) = (column(&out, "p_pa"), column(&refp, "p_pa"));
    let peak = pr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let e = p.iter().zip(&pr).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / peak;
    assert!(e < 1e-4, "ΔP_V error {e:e} of the peak at the default rtol");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let est = j["verdict"]["checks"][1]["value"].as_f64().unwrap();
    // The estimate is of the right size: within a factor 3 of the true error.
    assert!(est < 3.0 * e && est > e / 3.0, "estimate {est:e} vs true {e:e}");
    // The old default 1e-6 is flagged.
    let mut loose = sine.to_vec();
    loose.extend(["--rtol", "1e-6", "--out", out.to_str().unwrap()]);
    let (code, err) = run(&loose);
    assert_eq!(code, 0);
    assert!(
        err.contains("WARN ΔP_V error / peak") && err.contains("tighten --rtol"),
        "{err}"
    );
}
