//! Command-line contracts of `hydrorotor actuator …` and `hydrorotor paper`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run hydrorotor")
}

const GOOD: &str = "[actuator]
xi_v = 0.55
omega_v_rad_s = 1950.0
k_pq_m5_per_n_s = 4.23e-12
k_v_m3_per_v_s = 1.96e-5
a_star_m2 = 6.54e-4
k_star_m5_per_n = 4.25e-14
c_l_n_per_m = 1.63e6
mass_kg = 3.41
u_v0_v = 1.0
";

fn expect_input_error(file: &Path, must_mention: &[&str]) {
    let out = run(&["actuator", "info", "--params", file.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code for {}: {stderr}",
        file.display()
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "one-line error expected: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains(file.file_name().unwrap().to_str().unwrap()),
        "names the file: {stderr}"
    );
    for m in must_mention {
        assert!(stderr.contains(m), "error should mention `{m}`: {stderr}");
    }
    assert!(out.stdout.is_empty(), "no output on error");
}

#[test]
fn bad_parameter_files_give_one_line_errors_with_exit_code_2() {
    let d = tmpdir("bad");
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let negative = write("negative.toml", &GOOD.replace("4.25e-14", "-4.25e-14"));
    expect_input_error(&negative, &["k_star_m5_per_n", "-4.25e-14", "> 0"]);
    let missing = write("missing.toml", &GOOD.replace("c_l_n_per_m = 1.63e6\n", ""));
    expect_input_error(&missing, &["c_l_n_per_m", "missing"]);
    let typo = write("typo.toml", &GOOD.replace("mass_kg", "mas_kg"));
    expect_input_error(&typo, &["mas_kg"]);
    let text = write("text.toml", &GOOD.replace("0.55", "\"fast\""));
    expect_input_error(&text, &["xi_v", ":2:"]);
    let empty = write("empty.toml", "");
    expect_input_error(&empty, &["empty"]);
    expect_input_error(&d.join("does-not-exist.toml"), &["No such file"]);
}

#[test]
fn info_json_has_the_documented_keys() {
    let out = run(&["actuator", "info", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|s| s.as_str()).collect();
    let mut want = vec![
        "b_n_per_v",
        "c_k_s",
        "d_l_n_s_per_m",
        "omega_k_rad_s",
        "cutoff_hz",
        "f_alpha_hz",
        "f_alpha_approx_hz",
        "f_beta_hz",
        "static_gain_m_per_v",
    ];
    want.sort();
    let mut got = keys.clone();
    got.sort();
    assert_eq!(got, want);
    assert!((v["f_beta_hz"].as_f64().unwrap() - 110.036).abs() < 1e-3);
}

#[test]
fn bode_csv_contract() {
    let out = run(&["actuator", "bode", "--freqs-hz", "1,10,110"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "freq_hz,x_mag_m_per_v,x_phase_deg,p_mag_pa_per_v,p_phase_deg"
    );
    assert_eq!(lines.len(), 4);
    let freqs: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(freqs, vec![1.0, 10.0, 110.0]);
    // Writes the file and the plot atomically when asked; nothing else left in the folder.
    let d = tmpdir("bode");
    let csv = d.join("b.csv");
    let svg = d.join("b.svg");
    let out = run(&[
        "actuator",
        "bode",
        "--model",
        "simplified",
        "--points",
        "50",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 51);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        2,
        "no temporary files left"
    );
}

#[test]
fn bode_rejects_bad_ranges() {
    for args in [
        vec!["actuator", "bode", "--fmin-hz=-1"],
        vec!["actuator", "bode", "--fmax-hz=nan"],
        vec!["actuator", "bode", "--fmin-hz", "100", "--fmax-hz", "10"],
        vec!["actuator", "bode", "--points", "1"],
        vec!["actuator", "bode", "--freqs-hz", "1,abc"],
        vec!["actuator", "bode", "--freqs-hz", "0"],
        vec!["actuator", "bode", "--model", "fancy"],
    ] {
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"));
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn paper_command_writes_fig7_and_summary() {
    let d = tmpdir("paper");
    let out = run(&["paper", "--out", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["fig7.svg", "fig7.csv", "summary.md"] {
        assert!(d.join(f).exists(), "{f} missing");
    }
    let summary = std::fs::read_to_string(d.join("summary.md")).unwrap();
    for needle in ["2.2 Hz", "110 Hz", "287 Hz", "293 Hz", "not reproduced"] {
        assert!(summary.contains(needle), "summary lacks `{needle}`");
    }
    let csv = std::fs::read_to_string(d.join("fig7.csv")).unwrap();
    assert!(csv.starts_with("freq_hz,x_mag_m_per_v,x_phase_deg,p_mag_pa_per_v,p_phase_deg\n"));
    // Fig. 10: both resonances "considerably" reduced, the membranes within their permitted
    // values only with control (the example design).
    let reading = summary
        .lines()
        .find(|l| l.starts_with("Reading"))
        .expect("Fig. 10 reading");
    assert_eq!(
        reading.matches("a considerable reduction").count(),
        2,
        "{reading}"
    );
    let membranes = summary
        .lines()
        .find(|l| l.starts_with("Membranes"))
        .expect("membrane line");
    let sf = |tag: &str| -> f64 {
        let rest = &membranes[membranes.find(tag).unwrap() + tag.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    assert!(sf("open loop ") < 1.0 && sf("closed loop ") > 2.0, "{membranes}");
    // The support reading: the gain raises the damping at both criticals (the ratio column).
    for critical in ["| bending, ", "| nutation, "] {
        let row = summary
            .lines()
            .find(|l| l.starts_with(critical))
            .unwrap_or_else(|| panic!("support row {critical}"));
        let ratio: f64 = row
            .rsplit('(')
            .next()
            .unwrap()
            .split('×')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(ratio > 1.0, "{row}");
    }
    assert!(summary.contains("acts as a throttle between the chamber ports"));
    // Issue 13: the full model's closed-loop nutation curve is largest at 250 Hz, the end of the
    // sweep — labelled "beyond the range", its reduction only a bound; the interior peaks are
    // resonances with refined speeds (4 decimals) and no label.
    let nutation_full = summary
        .lines()
        .find(|l| l.starts_with("| φ, nutation critical (full model"))
        .expect("full-model nutation row");
    assert!(
        nutation_full.contains("largest at 250.0 Hz, the end of the range: the peak lies beyond the range")
            && nutation_full.contains("≤ ")
            && nutation_full.contains("(the closed-loop peak is beyond the range)"),
        "{nutation_full}"
    );
    let bending = summary
        .lines()
        .find(|l| l.starts_with("| A, bending critical"))
        .expect("bending row");
    assert!(!bending.contains("beyond"), "{bending}");
    // Loop margins of the Fig. 10 controller: at least the textbook 6 dB and 30° everywhere.
    let margins = summary
        .lines()
        .find(|l| l.starts_with("Loop margins"))
        .expect("loop margins line");
    let after = |tag: &str| -> f64 {
        let rest = &margins[margins.find(tag).unwrap_or_else(|| panic!("{tag}: {margins}")) + tag.len()..];
        rest.trim_start_matches('×')
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(after("smallest gain margin ") > 2.0, "{margins}");
    assert!(after("smallest phase margin ") > 30.0, "{margins}");
}

#[test]
fn example_file_loads_and_equals_defaults() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/paper-actuator.toml");
    let p = hydrorotor::actuator::ActuatorParams::load(&path).unwrap();
    assert_eq!(p, hydrorotor::actuator::ActuatorParams::paper_fig6());
}

#[test]
fn negative_numbers_reach_the_range_checks_and_errors_say_things_once() {
    // `--fmin-hz -1` (space-separated) must be read as a value, so the user gets the range
    // message naming the field, not clap's "unexpected argument '-1'".
    let out = run(&["actuator", "bode", "--fmin-hz", "-1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--fmin-hz") && stderr.contains("-1") && stderr.contains("> 0"),
        "{stderr}"
    );
    let out = run(&[
        "system",
        "stability",
        "--speeds-hz",
        "-1:10",
        "--speed-points",
        "5",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--speeds-hz") && stderr.contains("-1:10"),
        "{stderr}"
    );
    // A missing file: the OS error appears once.
    let d = tmpdir("missing");
    let missing = d.join("absent.toml");
    let out = run(&["actuator", "info", "--params", missing.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("absent.toml"), "{stderr}");
    assert_eq!(stderr.matches("(os error 2)").count(), 1, "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

#[test]
fn ss_export_matches_eq16_and_the_zoh() {
    use hydrorotor::actuator::transfer::{f_p, f_x};
    use hydrorotor::actuator::{ActuatorParams, ModelKind};
    use hydrorotor::io::state_space_file::{load, StoredModel};
    use num_complex::Complex64;
    let d = tmpdir("ss");
    let cont = d.join("act.json");
    let out = run(&["actuator", "ss", "--out", cont.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let StoredModel::Continuous(sys) = load(&cont).unwrap() else {
        panic!("continuous expected")
    };
    assert_eq!(sys.input_names, ["u_v_v"]);
    assert_eq!(&sys.output_names[..2], ["x_l_m", "dp_v_pa"]);
    // The file's model against the closed forms eq. 16–17 (independent of the state space):
    // rounding-level agreement, 1e-10 relative, from 1 Hz to 1 kHz.
    let p = ActuatorParams::paper_fig6();
    let mut worst: f64 = 0.0;
    let freqs = [1.0, 10.0, 110.0, 294.0, 1000.0];
    let h = sys.freq_response(&freqs).unwrap();
    for (k, f) in freqs.iter().enumerate() {
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let (fx, fp) = (f_x(&p, ModelKind::Full, s), f_p(&p, ModelKind::Full, s));
        worst = worst
            .max((h.get(k, 0, 0) - fx).norm() / fx.norm())
            .max((h.get(k, 1, 0) - fp).norm() / fp.norm());
    }
    assert!(worst < 1e-10, "{worst:e}");
    // The dense evaluation agrees too, on the unbalanced file model (metres beside pascals).
    for f in freqs {
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let g = sys.eval_dense(s).unwrap();
        let fx = f_x(&p, ModelKind::Full, s);
        assert!((g[(0, 0)] - fx).norm() < 1e-10 * fx.norm(), "{f} Hz");
    }
    // Balanced export (continuous and ZOH): the same closed forms, and the scale is written.
    for extra in [vec![], vec!["--sample-rate-hz", "10000"]] {
        let bal = d.join("act-bal.json");
        let mut args = vec!["actuator", "ss", "--balanced", "--out", bal.to_str().unwrap()];
        args.extend(extra.iter().copied());
        assert!(run(&args).status.success());
        let text = std::fs::read_to_string(&bal).unwrap();
        assert!(text.contains("\"state_scale\""));
        if let StoredModel::Continuous(b) = load(&bal).unwrap() {
            let hb = b.freq_response(&freqs).unwrap();
            for (k, f) in freqs.iter().enumerate() {
                let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
                let fx = f_x(&p, ModelKind::Full, s);
                assert!((hb.get(k, 0, 0) - fx).norm() < 1e-10 * fx.norm(), "{f} Hz");
            }
        } else {
            assert!(!extra.is_empty(), "continuous expected");
        }
    }
    // Discrete export: exactly the library's zero-order hold of the same model.
    let disc = d.join("act-zoh.json");
    let out = run(&[
        "actuator",
        "ss",
        "--sample-rate-hz",
        "10000",
        "--out",
        disc.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let StoredModel::Discrete(z) = load(&disc).unwrap() else {
        panic!("discrete expected")
    };
    let want = hydrorotor::lti::zoh(&sys, 1e-4).unwrap();
    assert_eq!((z.phi, z.gamma, z.dt_s), (want.phi, want.gamma, 1e-4));
    // Bad rate: one line naming the flag.
    let out = run(&["actuator", "ss", "--sample-rate-hz", "-5"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(e.contains("--sample-rate-hz") && e.contains("-5"), "{e}");
}
