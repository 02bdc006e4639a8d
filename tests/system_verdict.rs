//! The design verdict (issue 13, case 4): `system design` on the full Friswell 5.9.1 rotor at
//! 50 Hz stops at once, cancels the valve leakage and leaves a loop with almost no margin — the
//! verdict flags it, suggests the reduced model, and `--strict` refuses it (exit 3, no gain file).
mod common;
use common::run;

#[test]
fn friswell_full_model_design_is_flagged_and_refused_under_strict() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-designverdict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gain = dir.join("gain.toml");
    let verdict = dir.join("verdict.json");
    let rotor = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotor-friswell-5-9-1.toml");
    let args = [
        "system",
        "design",
        "--rotor",
        rotor,
        "--speed-hz",
        "50",
        "--out",
        gain.to_str().unwrap(),
        "--verdict",
        verdict.to_str().unwrap(),
    ];
    let (code, _, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "WARN gain margin (dB)",
        "WARN MIMO disk margin",
        "WARN ω_K with the gain / passive",
        "rotor reduce",
    ] {
        assert!(err.contains(needle), "missing `{needle}` in:\n{err}");
    }
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&verdict).unwrap()).unwrap();
    let failed: Vec<&str> = j["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["pass"] == false)
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert!(
        failed.contains(&"disk margin") && failed.contains(&"cost reduction"),
        "{failed:?}"
    );
    std::fs::remove_file(&gain).unwrap();
    let mut strict = args.to_vec();
    strict.push("--strict");
    let (code, _, err) = run(&strict);
    assert_eq!(code, 3, "{err}");
    assert!(!gain.exists());
}

/// Issue 13, case 8: a loop with no gain crossover (a gain of 1e-3 V/m: |l| ≪ 1 everywhere) has
/// an unbounded phase margin, written `inf` as docs/margins.md says, and no crossover frequency
/// (`nan`); its gain margin is finite (the phase crossovers exist).
#[test]
fn margins_csv_writes_inf_for_an_unbounded_phase_margin() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-marginsinf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gain = dir.join("tiny.toml");
    std::fs::write(
        &gain,
        "gain = [[-1e-3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, -1e-3, 0.0, 0.0, 0.0, 0.0]]\n",
    )
    .unwrap();
    let (code, out, err) = run(&[
        "system",
        "margins",
        "--gain",
        gain.to_str().unwrap(),
        "--speeds-hz",
        "50,100",
    ]);
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for row in lines {
        let v: Vec<&str> = row.split(',').collect();
        for axis in ["x", "y"] {
            assert_eq!(v[col(&format!("pm_{axis}_deg"))], "inf", "{row}");
            assert_eq!(v[col(&format!("pm_{axis}_freq_hz"))], "nan", "{row}");
            assert!(
                v[col(&format!("gm_{axis}"))].parse::<f64>().unwrap().is_finite(),
                "{row}"
            );
        }
    }
}

/// The hint's way out works, and the damping floor sees what the other checks do not: the same
/// rotor reduced to 6 modes with static correction designs well at 50 Hz (cost −84 %, GM 8.0 dB,
/// PM 36.7°, disk 0.64, stable over 1–250 Hz), but the loop leaves a mode at ~256 Hz with
/// ζ ≈ 0.002 (resonance amplification ~250) — right at the top of the 1–250 Hz check range, so
/// the verdict warns and `--strict` refuses. Checked on the full Friswell model
/// (`system::verdict::assess_design`), the gain keeps GM ≥ 6 dB, PM ≥ 30°, disk margins ≥ 0.3,
/// ω_K and stability; only the damping floor fails there too.
#[test]
fn reduced_model_design_passes_every_check_but_the_damping_floor() {
    use hydrorotor::actuator::ActuatorParams;
    use hydrorotor::system::control::StaticGain;
    use hydrorotor::system::verdict::{assess_design, MIN_DAMPING_RATIO};
    let dir = std::env::temp_dir().join(format!("hydrorotor-reduceddesign-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let full = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotor-friswell-5-9-1.toml");
    let (reduced, gain, verdict) = (
        dir.join("reduced.toml"),
        dir.join("gain.toml"),
        dir.join("v.json"),
    );
    let (code, _, err) = run(&[
        "rotor",
        "reduce",
        "--model",
        full,
        "--modes",
        "6",
        "--static-correction",
        "--out",
        reduced.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let design = |strict: bool| {
        let mut args = vec![
            "system",
            "design",
            "--rotor",
            reduced.to_str().unwrap(),
            "--speed-hz",
            "50",
            "--out",
            gain.to_str().unwrap(),
            "--verdict",
            verdict.to_str().unwrap(),
        ];
        if strict {
            args.insert(0, "--strict");
        }
        run(&args)
    };
    let (code, _, err) = design(true);
    assert_eq!(code, 3, "{err}");
    assert!(!gain.exists(), "--strict wrote a refused gain");
    let (code, _, err) = design(false);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&verdict).unwrap()).unwrap();
    let checks = v["checks"].as_array().unwrap();
    let failing: Vec<&str> = checks
        .iter()
        .filter(|c| !c["pass"].as_bool().unwrap())
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(failing, ["closed-loop min damping ratio"], "{err}");
    let damping = checks
        .iter()
        .find(|c| c["name"] == "closed-loop min damping ratio")
        .unwrap();
    let zeta = damping["value"].as_f64().unwrap();
    assert!(zeta > 0.0 && zeta < MIN_DAMPING_RATIO, "{damping}");
    assert!(damping["detail"].as_str().unwrap().contains("256."), "{damping}");
    let g = StaticGain::load(&gain).unwrap();
    let rotor = hydrorotor::rotor::load_rotor(std::path::Path::new(full)).unwrap();
    let speeds: Vec<f64> = (0..50).map(|i| 1.0 + 249.0 * i as f64 / 49.0).collect();
    let (v, e) = assess_design(&rotor, &ActuatorParams::paper_fig6(), &g, 50.0, &speeds).unwrap();
    let failing: Vec<&str> = v
        .checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| c.name.as_str())
        .collect();
    println!("full model: {}", v.to_text());
    assert_eq!(failing, ["closed-loop min damping ratio"], "{}", v.to_text());
    let l = e.least_damped.unwrap();
    assert!(l.freq_hz > 200.0 && l.freq_hz < 300.0, "{l:?}");
}
