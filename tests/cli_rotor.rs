//! Command-line contracts of `hydrorotor rotor …`.

use hydrorotor::io::csv_table::parse_csv_columns;
use std::path::PathBuf;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
        .args(args)
        .output()
        .expect("run hydrorotor")
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-rotor-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotor-friswell-5-9-1.toml");

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

#[test]
fn modal_table_and_json() {
    let text = ok(&run(&[
        "rotor",
        "modal",
        "--model",
        MODEL,
        "--speed-hz",
        "66.6666666667",
        "--modes",
        "2",
    ]));
    assert!(
        text.contains("13.590") && text.contains("backward") && text.contains("forward"),
        "{text}"
    );
    // The undamped example: rounding-level damping is shown as 0, and said so.
    assert!(text.contains("shown as 0") && !text.contains("e-13"), "{text}");
    let json = ok(&run(&[
        "rotor",
        "modal",
        "--model",
        MODEL,
        "--speed-hz",
        "0",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["n_dof"], 28);
    let f0 = v["modes"][0]["freq_hz"].as_f64().unwrap();
    assert!((f0 - 86.65811435 / (2.0 * std::f64::consts::PI)).abs() < 1e-6);
}

#[test]
fn campbell_csv_plot_and_critical_speeds() {
    let d = tmpdir("campbell");
    let (csv, svg) = (d.join("c.csv"), d.join("c.svg"));
    let text = ok(&run(&[
        "rotor",
        "campbell",
        "--model",
        MODEL,
        "--speeds-hz",
        "0:100",
        "--speed-points",
        "51",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]));
    assert!(text.contains("critical speed 13.8"), "{text}");
    let body = std::fs::read_to_string(&csv).unwrap();
    assert!(body.starts_with("speed_hz,mode,freq_hz,damping_ratio,log_dec,whirl\n"));
    assert_eq!(body.lines().count(), 1 + 51 * 6);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn unbalance_csv_at_node_and_bearing() {
    let d = tmpdir("unbalance");
    for node in ["4", "bearing"] {
        let csv = d.join(format!("u{node}.csv"));
        ok(&run(&[
            "rotor",
            "unbalance",
            "--model",
            MODEL,
            "--node",
            node,
            "--speeds-hz",
            "1:60",
            "--speed-points",
            "60",
            "--out",
            csv.to_str().unwrap(),
            "--plot",
            d.join("u.svg").to_str().unwrap(),
        ]));
        let cols = hydrorotor::rotor::unbalance::CSV_COLUMNS;
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.starts_with(&cols.join(",")));
        let t = parse_csv_columns(&text, "u.csv", &cols).unwrap();
        assert_eq!(t[0].len(), 60);
        // isotropic rotor: circular orbits, |x| = |y| = semi-major axis
        for k in 0..60 {
            assert!((t[1][k] - t[3][k]).abs() <= 1e-9 * t[1][k]);
            assert!((t[5][k] - t[1][k]).abs() <= 1e-9 * t[1][k]);
        }
    }
}

#[test]
fn reduce_writes_a_loadable_matrix_model() {
    let d = tmpdir("reduce");
    let out = d.join("reduced.toml");
    ok(&run(&[
        "rotor",
        "reduce",
        "--model",
        MODEL,
        "--modes",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]));
    let text = ok(&run(&[
        "rotor",
        "modal",
        "--model",
        out.to_str().unwrap(),
        "--speed-hz",
        "0",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["n_dof"], 8);
    let f0 = v["modes"][0]["freq_hz"].as_f64().unwrap();
    assert!((f0 - 13.7920).abs() < 1e-3, "{f0}");
}

#[test]
fn bad_input_is_one_line_exit_2() {
    let d = tmpdir("bad");
    let bad_model = d.join("bad.toml");
    std::fs::write(
        &bad_model,
        std::fs::read_to_string(MODEL)
            .unwrap()
            .replace("node = 4\nwidth_m", "node = 12\nwidth_m"),
    )
    .unwrap();
    for (args, must) in [
        (
            vec![
                "rotor",
                "modal",
                "--model",
                bad_model.to_str().unwrap(),
                "--speed-hz",
                "0",
            ],
            "node 12",
        ),
        (
            vec![
                "rotor",
                "campbell",
                "--model",
                MODEL,
                "--speeds-hz",
                "10:5",
                "--speed-points",
                "3",
            ],
            "--speeds-hz",
        ),
        (
            vec![
                "rotor",
                "unbalance",
                "--model",
                MODEL,
                "--node",
                "7",
                "--speeds-hz",
                "0:10",
                "--speed-points",
                "3",
            ],
            "x7",
        ),
        (
            vec![
                "rotor",
                "modal",
                "--model",
                "/nonexistent/rotor.toml",
                "--speed-hz",
                "0",
            ],
            "/nonexistent/rotor.toml",
        ),
        (vec!["rotor", "reduce", "--model", MODEL, "--modes", "0"], "modes"),
    ] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(must),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn unbalance_api617_separation_margin_report() {
    // Friswell 5.9.1 at node 2: forward criticals near 13.8 and 45.9 Hz (undamped, so their AF
    // is large and API 617 asks the capped 16 % below / 26 % above).
    let base = [
        "rotor",
        "unbalance",
        "--model",
        MODEL,
        "--node",
        "2",
        "--speeds-hz",
        "1:100",
        "--speed-points",
        "991",
    ];
    // CSV on stdout, so the report goes to stderr and stdout stays a clean CSV.
    let mut args = base.to_vec();
    args.extend(["--operating-hz", "60:70"]);
    let out = run(&args);
    let csv = ok(&out);
    assert!(csv.starts_with("speed_hz,"), "{}", &csv[..40]);
    assert!(!csv.contains("API 617"));
    let report = String::from_utf8_lossy(&out.stderr);
    assert!(report.contains("operating range 60–70 Hz"), "{report}");
    assert_eq!(report.matches(" pass").count(), 2, "{report}");
    assert!(report.contains("all critical speeds meet"), "{report}");
    // 45.9 Hz inside 40–50 Hz fails; 13.8 Hz is 65 % below 40 Hz and passes.
    let d = tmpdir("api617");
    let csv_path = d.join("u.csv");
    let mut args = base.to_vec();
    args.extend(["--operating-hz", "40:50", "--out", csv_path.to_str().unwrap()]);
    let out = run(&args);
    let report = ok(&out);
    assert!(report.contains("INSIDE") && report.contains("FAIL"), "{report}");
    assert!(report.contains("1 critical speed(s) FAIL"), "{report}");
    // 45.9 Hz is 8.2 % below 50 Hz: less than the 16 % required.
    let mut args = base.to_vec();
    args.extend(["--operating-hz", "50", "--out", csv_path.to_str().unwrap()]);
    let report = ok(&run(&args));
    assert!(
        report.contains("operating speed 50 Hz") && report.contains("FAIL"),
        "{report}"
    );
    // Bad ranges: one-line errors naming the flag.
    for bad in ["0:10", "20:10", "abc", "1:2:3"] {
        let mut args = base.to_vec();
        args.extend(["--operating-hz", bad]);
        let out = run(&args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {e}");
        assert!(e.contains("--operating-hz") && e.contains(bad), "{e}");
    }
}

/// `rotor export` writes the FE example in matrix form (entries by default, rows on request);
/// both files give the FE model's modes exactly; a bad `--out` is refused before any work.
#[test]
fn export_writes_matrix_forms_with_the_same_modes() {
    let d = tmpdir("export");
    let modal = |model: &str| {
        ok(&run(&[
            "rotor",
            "modal",
            "--model",
            model,
            "--speed-hz",
            "50",
            "--json",
        ]))
    };
    let want: serde_json::Value = serde_json::from_str(&modal(MODEL)).unwrap();
    for form in ["entries", "rows"] {
        let out = d.join(format!("{form}.toml"));
        let text = ok(&run(&[
            "rotor",
            "export",
            "--model",
            MODEL,
            "--form",
            form,
            "--out",
            out.to_str().unwrap(),
        ]));
        assert!(text.is_empty(), "{text}");
        let body = std::fs::read_to_string(&out).unwrap();
        assert_eq!(body.contains("values = ["), form == "entries", "{form}");
        let got: serde_json::Value = serde_json::from_str(&modal(out.to_str().unwrap())).unwrap();
        assert_eq!(got["modes"], want["modes"], "{form}");
    }
    let bad = run(&[
        "rotor",
        "export",
        "--model",
        MODEL,
        "--out",
        d.join("x.csv").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!d.join("x.csv").exists());
}
