//! The CLI conventions of docs/conventions.md: speed ranges that cannot be misread, the output
//! extension decides the format (or is refused), stdout as the default table output,
//! `--coordinate` by name, shortest round-trip numbers, one TOML matrix row per line, the old
//! bearing keys still read with a note, and the run-up plot.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-conventions-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn err2(o: &Output) -> String {
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    e
}

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotor-friswell-5-9-1.toml");

#[test]
fn a_b_n_is_refused_with_the_spelling_that_works() {
    let e = err2(&run(&[
        "rotor",
        "campbell",
        "--model",
        MODEL,
        "--speeds-hz",
        "0:100:1000",
    ]));
    assert!(e.contains("--speeds-hz 0:100 --speed-points 1000"), "{e}");
    let e = err2(&run(&[
        "rotor",
        "campbell",
        "--model",
        MODEL,
        "--speeds-hz",
        "0:100",
    ]));
    assert!(e.contains("--speed-points N"), "{e}");
    let e = err2(&run(&["system", "support", "--freqs-hz", "1:500:500"]));
    assert!(e.contains("--freqs-hz 1:500 --points 500"), "{e}");
    // A range and a list give the same rows.
    let range = ok(&run(&[
        "rotor",
        "campbell",
        "--model",
        MODEL,
        "--speeds-hz",
        "0:100",
        "--speed-points",
        "3",
    ]));
    let list = ok(&run(&[
        "rotor",
        "campbell",
        "--model",
        MODEL,
        "--speeds-hz",
        "0,50,100",
    ]));
    assert_eq!(range, list);
    assert!(range.lines().nth(1).unwrap().starts_with("0,"), "{range}");
}

#[test]
fn the_extension_decides_the_format_or_is_refused() {
    let json = tmp("bode.json");
    ok(&run(&[
        "actuator",
        "bode",
        "--freqs-hz",
        "1,10,110",
        "--out",
        json.to_str().unwrap(),
    ]));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["columns"][0], "freq_hz");
    assert_eq!(v["data"].as_array().unwrap().len(), 3);
    assert_eq!(v["data"][2][0], 110.0);
    let csv = ok(&run(&["actuator", "bode", "--freqs-hz", "1,10,110"]));
    // Same numbers in both.
    let row: Vec<f64> = csv
        .lines()
        .nth(3)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    for (k, x) in row.iter().enumerate() {
        assert_eq!(v["data"][2][k].as_f64().unwrap().to_bits(), x.to_bits());
    }
    let txt = tmp("bode.txt");
    let e = err2(&run(&["actuator", "bode", "--out", txt.to_str().unwrap()]));
    assert!(e.contains("--out") && e.contains(".csv or .json"), "{e}");
    assert!(!txt.exists());
    let e = err2(&run(&[
        "system",
        "ss",
        "--speed-hz",
        "10",
        "--out",
        tmp("p.csv").to_str().unwrap(),
    ]));
    assert!(e.contains(".json"), "{e}");
    let e = err2(&run(&[
        "system",
        "design",
        "--out",
        tmp("g.json").to_str().unwrap(),
    ]));
    assert!(e.contains(".toml"), "{e}");
}

#[test]
fn tables_default_to_stdout_and_coordinates_go_by_name() {
    let by_name = ok(&run(&[
        "system",
        "unbalance",
        "--rotor",
        "example-full",
        "--speeds-hz",
        "10,50",
        "--coordinate",
        "x2",
    ]));
    let by_index = ok(&run(&[
        "system",
        "unbalance",
        "--rotor",
        "example-full",
        "--speeds-hz",
        "10,50",
        "--coordinate",
        "4",
    ]));
    assert_eq!(by_name, by_index);
    assert!(by_name.starts_with("speed_hz,amp,phase_deg\n"), "{by_name}");
    let e = err2(&run(&[
        "system",
        "unbalance",
        "--rotor",
        "example-full",
        "--speeds-hz",
        "10",
        "--coordinate",
        "x9",
    ]));
    assert!(e.contains("x9") && e.contains("beta2"), "{e}");
    let node = ok(&run(&[
        "system",
        "unbalance",
        "--speeds-hz",
        "10,50",
        "--node",
        "2",
    ]));
    assert!(node.starts_with("speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,nutation_rad\n"));
    let rotor = ok(&run(&[
        "rotor",
        "unbalance",
        "--model",
        MODEL,
        "--node",
        "2",
        "--speeds-hz",
        "10",
    ]));
    assert!(rotor.starts_with("speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,major_angle_rad\n"));
    // Shortest round trip with an exponent for small numbers: no long runs of zeros.
    assert!(!rotor.contains("0.0000"), "{rotor}");
    let sim = ok(&run(&[
        "actuator",
        "simulate",
        "--model",
        "linear",
        "--input",
        "step",
        "--duration-s",
        "0.01",
    ]));
    assert!(sim.starts_with("t_s,u_v,x_m,p_pa"), "{}", &sim[..80]);
}

#[test]
fn linear_runs_do_not_announce_the_nonlinear_assumptions() {
    let o = run(&[
        "actuator",
        "simulate",
        "--model",
        "linear",
        "--input",
        "step",
        "--duration-s",
        "0.01",
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !e.contains("ASSUMED"), "{e}");
    assert!(e.contains("validity monitor"), "{e}");
    let o = run(&["actuator", "simulate", "--input", "step", "--duration-s", "0.01"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("ASSUMED"));
}

#[test]
fn toml_outputs_are_shortest_and_matrices_one_row_per_line() {
    let act = ok(&run(&[
        "membrane",
        "--design",
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/membrane-design.toml"),
        "--out",
        tmp("m.toml").to_str().unwrap(),
    ]));
    let _ = act;
    let text = std::fs::read_to_string(tmp("m.toml")).unwrap();
    assert!(text.contains("k_pq_m5_per_n_s = 4.23e-12\n"), "{text}");
    let rotor = ok(&run(&["system", "example", "--full"]));
    let lines = rotor.lines().count();
    // 5 matrices of 10 rows + J_L (2 rows) + names: far fewer than one number per line (600).
    assert!(lines < 120, "{lines} lines");
    assert!(rotor.contains("mass = [\n    ["), "{}", &rotor[..400]);
    // Reads back to the same model.
    let path = tmp("ex.toml");
    std::fs::write(&path, &rotor).unwrap();
    let a = ok(&run(&[
        "system",
        "modal",
        "--rotor",
        "example-full",
        "--speed-hz",
        "50",
    ]));
    let b = ok(&run(&[
        "system",
        "modal",
        "--rotor",
        path.to_str().unwrap(),
        "--speed-hz",
        "50",
    ]));
    assert_eq!(a, b);
}

#[test]
fn old_bearing_keys_are_read_with_a_note() {
    let new = std::fs::read_to_string(MODEL).unwrap();
    assert!(new.contains("kxx_n_per_m"));
    let old = new
        .replace("kxx_n_per_m", "k_xx_n_m")
        .replace("kyy_n_per_m", "k_yy_n_m");
    let p = tmp("old-keys.toml");
    std::fs::write(&p, old).unwrap();
    let a = run(&["rotor", "modal", "--model", MODEL, "--speed-hz", "10"]);
    let b = run(&[
        "rotor",
        "modal",
        "--model",
        p.to_str().unwrap(),
        "--speed-hz",
        "10",
    ]);
    let ea = String::from_utf8_lossy(&a.stderr);
    let eb = String::from_utf8_lossy(&b.stderr);
    assert!(ea.is_empty(), "{ea}");
    assert!(
        eb.contains("k_xx_n_m → kxx_n_per_m") && eb.trim_end().lines().count() == 1,
        "{eb}"
    );
    // Same numbers apart from the file name in the heading.
    let body = |o: &Output| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .skip(1)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(body(&a), body(&b));
}

#[test]
fn runup_plots() {
    let svg = tmp("runup.svg");
    let out = ok(&run(&[
        "system",
        "runup",
        "--to-hz",
        "60",
        "--duration-s",
        "0.2",
        "--node",
        "2",
        "--actuator-model",
        "linear",
        "--plot",
        svg.to_str().unwrap(),
    ]));
    assert!(out.starts_with("t_s,speed_hz,x_l_m"), "{}", &out[..60]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("<svg") && s.contains("node 2") && s.contains("valve voltages"));
}

#[test]
fn gain_and_fitted_files_default_to_stdout_and_read_back() {
    // `system design` without --out: the gain TOML on stdout, byte for byte the file --out writes.
    let piped = ok(&run(&["system", "design", "--speed-hz", "100"]));
    let file = tmp("design-gain.toml");
    ok(&run(&[
        "system",
        "design",
        "--speed-hz",
        "100",
        "--out",
        file.to_str().unwrap(),
    ]));
    assert_eq!(piped, std::fs::read_to_string(&file).unwrap());
    let g = tmp("piped-gain.toml");
    std::fs::write(&g, &piped).unwrap();
    ok(&run(&[
        "system",
        "modal",
        "--gain",
        g.to_str().unwrap(),
        "--speed-hz",
        "100",
    ]));
    // `identify` without --out: the fitted [actuator] TOML on stdout, the summary on stderr.
    let sim = tmp("ident-sim.csv");
    ok(&run(&[
        "actuator",
        "simulate",
        "--input",
        "noise",
        "--model",
        "linear",
        "--duration-s",
        "0.3",
        "--out",
        sim.to_str().unwrap(),
    ]));
    let o = run(&["identify", "--data", sim.to_str().unwrap(), "--starts", "1"]);
    let fitted = ok(&o);
    assert!(fitted.contains("[actuator]"), "{fitted}");
    assert!(
        !fitted.contains("95 % interval"),
        "the summary belongs on stderr: {fitted}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("95 % interval"));
    let p = tmp("fitted.toml");
    std::fs::write(&p, &fitted).unwrap();
    ok(&run(&["actuator", "info", "--params", p.to_str().unwrap()]));
}

/// `--plot x.png` was written as SVG bytes under a .png name (issue 16 part 3): every plot flag
/// now refuses any extension but .svg while parsing, before any work, and writes nothing.
#[test]
fn plots_are_svg_only() {
    let png = tmp("bode.png");
    let csv = tmp("bode-with-png.csv");
    for (args, flag) in [
        (
            vec![
                "actuator",
                "bode",
                "--points",
                "5",
                "--out",
                csv.to_str().unwrap(),
                "--plot",
                png.to_str().unwrap(),
            ],
            "--plot",
        ),
        (
            vec![
                "rotor",
                "campbell",
                "--model",
                MODEL,
                "--speeds-hz",
                "0:10",
                "--speed-points",
                "2",
                "--plot",
                png.to_str().unwrap(),
            ],
            "--plot",
        ),
        (
            vec!["system", "support", "--points", "5", "--plot", "support.PDF"],
            "--plot",
        ),
        (
            vec!["identify", "--frf", "x.csv", "--residual-plot", "r"],
            "--residual-plot",
        ),
    ] {
        let e = err2(&run(&args));
        assert!(
            e.contains(flag) && e.contains("SVG only") && e.contains(".svg"),
            "{args:?}: {e}"
        );
    }
    assert!(!png.exists() && !csv.exists());
    // Upper-case .SVG is an SVG name too.
    let svg = tmp("bode.SVG");
    ok(&run(&[
        "actuator",
        "bode",
        "--points",
        "5",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}
