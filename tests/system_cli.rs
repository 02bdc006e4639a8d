//! CLI contract of `hydrorotor system …`: columns, counts, exit codes and one-line errors.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-system-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn modal_prints_all_2f_plus_6_eigenvalues() {
    let out = bin()
        .args(["system", "modal", "--speed-hz", "100"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "re_per_s,im_rad_s,freq_hz,damping_ratio");
    // Two-mode example: f = 6 → 18 eigenvalues, all stable in open loop.
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 18);
    assert!(rows.iter().all(|r| r[0] < 0.0));
    // Sorted by |λ|.
    let m: Vec<f64> = rows.iter().map(|r| r[0].hypot(r[1])).collect();
    assert!(m.windows(2).all(|w| w[0] <= w[1] * (1.0 + 1e-12)));
}

#[test]
fn design_then_unbalance_and_export() {
    let gain = tmp("gain.toml");
    let st = bin()
        .args(["system", "design", "--speed-hz", "100", "--out"])
        .arg(&gain)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(String::from_utf8_lossy(&st.stderr).contains("closed loop stable"));
    let csv = tmp("u.csv");
    let st = bin()
        .args([
            "system",
            "unbalance",
            "--speeds-hz",
            "1:250",
            "--speed-points",
            "50",
            "--node",
            "2",
            "--gain",
        ])
        .arg(&gain)
        .arg("--out")
        .arg(&csv)
        .status()
        .unwrap();
    assert!(st.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("speed_hz,x_amp_m,x_phase_deg,y_amp_m,y_phase_deg,major_m,nutation_rad\n"));
    assert_eq!(text.lines().count(), 51);
    let json = tmp("ctrl.json");
    let st = bin()
        .args(["system", "export", "--sample-rate-hz", "5000", "--gain"])
        .arg(&gain)
        .arg("--out")
        .arg(&json)
        .status()
        .unwrap();
    assert!(st.success());
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["d"].as_array().unwrap().len(), 2);
    assert_eq!(v["dt_s"], 1.0 / 5000.0);
    assert_eq!(v["format"], "hydrorotor-state-space-1");
    // The same file format as `ss`: the library reads it back, D = −K, no states.
    let hydrorotor::io::state_space_file::StoredModel::Discrete(c) =
        hydrorotor::io::state_space_file::load(&json).unwrap()
    else {
        panic!("discrete controller expected")
    };
    let k = hydrorotor::system::control::StaticGain::load(&gain).unwrap();
    assert_eq!((c.phi.nrows(), c.d.nrows(), c.d.ncols()), (0, 2, 6));
    // The TOML form carries the same fields and reads back to the same D.
    let toml = tmp("ctrl.toml");
    assert!(bin()
        .args(["system", "export", "--sample-rate-hz", "5000", "--gain"])
        .arg(&gain)
        .arg("--out")
        .arg(&toml)
        .status()
        .unwrap()
        .success());
    let hydrorotor::io::state_space_file::StoredModel::Discrete(ct) =
        hydrorotor::io::state_space_file::load(&toml).unwrap()
    else {
        panic!("discrete controller expected")
    };
    assert_eq!(ct.d, c.d);
    for i in 0..2 {
        for j in 0..6 {
            assert_eq!(c.d[(i, j)], -k.gain[(i, j)]);
        }
    }
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let bad = tmp("bad.toml");
    std::fs::write(&bad, "gain = [[1, 2, 3, 4, 5], [1, 2, 3, 4, 5]]\n").unwrap();
    for args in [
        vec![
            "system",
            "modal",
            "--speed-hz",
            "10",
            "--gain",
            bad.to_str().unwrap(),
        ],
        vec![
            "system",
            "unbalance",
            "--speeds-hz",
            "5:1",
            "--speed-points",
            "3",
            "--node",
            "2",
            "--out",
            "/tmp/x.csv",
        ],
        vec![
            "system",
            "unbalance",
            "--speeds-hz",
            "1:5",
            "--speed-points",
            "3",
            "--node",
            "9",
            "--out",
            "/tmp/x.csv",
        ],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: "), "{err}");
    }
}

#[test]
fn unbalance_api617_report_on_stdout() {
    // Open-loop example rotor at node 2 (runner): the bending critical near 51 Hz is sharp
    // (AF ≈ 44 → 16 % required below). Operating at 100 Hz: 49 % margin, pass; at 58 Hz: 12 %
    // below, fail.
    let out_csv = tmp("api617.csv");
    let run = |op: &str| {
        bin()
            .args([
                "system",
                "unbalance",
                "--node",
                "2",
                "--speeds-hz",
                "1:150",
                "--speed-points",
                "300",
                "--operating-hz",
                op,
                "--out",
                out_csv.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    let out = run("100");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("operating speed 100 Hz") && text.contains("pass"),
        "{text}"
    );
    assert!(!text.contains("FAIL"), "{text}");
    let out = run("58:80");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("FAIL"), "{text}");
}

#[test]
fn ss_export_has_the_modal_eigenvalues_open_and_closed_loop() {
    use hydrorotor::io::state_space_file::{load, StoredModel};
    let gain = tmp("ss-gain.toml");
    assert!(bin()
        .args([
            "system",
            "design",
            "--speed-hz",
            "100",
            "--out",
            gain.to_str().unwrap()
        ])
        .output()
        .unwrap()
        .status
        .success());
    for with_gain in [false, true] {
        let json = tmp(&format!("ss-{with_gain}.json"));
        let mut args = vec![
            "system",
            "ss",
            "--speed-hz",
            "100",
            "--node",
            "2",
            "--out",
            json.to_str().unwrap(),
        ];
        let mut modal = vec!["system", "modal", "--speed-hz", "100"];
        if with_gain {
            args.extend(["--gain", gain.to_str().unwrap()]);
            modal.extend(["--gain", gain.to_str().unwrap()]);
        }
        let out = bin().args(&args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let StoredModel::Continuous(sys) = load(&json).unwrap() else {
            panic!("continuous expected")
        };
        // Two-mode example: f = 6 → 18 states; inputs U_Vx, U_Vy + 6 forces; 6 + 4 outputs.
        assert_eq!((sys.n_states(), sys.n_inputs(), sys.n_outputs()), (18, 8, 10));
        assert_eq!(&sys.input_names[..3], ["u_vx_v", "u_vy_v", "h_x_h"]);
        assert_eq!(
            &sys.output_names[6..],
            ["x2_m", "y2_m", "alpha2_rad", "beta2_rad"]
        );
        // Its poles are the eigenvalues `system modal` prints (same assembly, 1e-9 relative).
        let text = String::from_utf8(bin().args(&modal).output().unwrap().stdout).unwrap();
        let listed: Vec<(f64, f64)> = text
            .lines()
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                (v[0], v[1])
            })
            .collect();
        let poles = sys.poles().unwrap();
        assert_eq!(poles.len(), listed.len());
        for p in &poles {
            let best = listed
                .iter()
                .map(|(re, im)| ((p.re - re).powi(2) + (p.im - im).powi(2)).sqrt() / p.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9, "pole {p} not in `system modal` (closest {best:e})");
        }
    }
}

#[test]
fn stability_modes_out_and_plot() {
    // The per-eigenvalue table agrees with the summary columns speed by speed, and the plot is
    // written with both panels.
    let (modes, summary, svg) = (tmp("modes.csv"), tmp("stab.csv"), tmp("stab.svg"));
    let out = bin()
        .args([
            "system",
            "stability",
            "--speeds-hz",
            "0:200",
            "--speed-points",
            "21",
        ])
        .args(["--out", summary.to_str().unwrap()])
        .args(["--modes-out", modes.to_str().unwrap()])
        .args(["--plot", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = hydrorotor::io::read_csv_columns(&modes, &["speed_hz", "freq_hz", "damping_ratio", "re_per_s"])
        .unwrap();
    let s = hydrorotor::io::read_csv_columns(&summary, &["speed_hz", "max_re_per_s", "min_damping_ratio"])
        .unwrap();
    assert_eq!(s[0].len(), 21);
    for (k, &speed) in s[0].iter().enumerate() {
        let rows: Vec<usize> = (0..m[0].len()).filter(|&i| m[0][i] == speed).collect();
        // 18 states: 9 rows when every eigenvalue is complex; more with real ones.
        assert!(rows.len() >= 9, "{speed} Hz: {} rows", rows.len());
        let max_re = rows.iter().map(|&i| m[3][i]).fold(f64::NEG_INFINITY, f64::max);
        let min_z = rows.iter().map(|&i| m[2][i]).fold(f64::INFINITY, f64::min);
        assert_eq!(max_re, s[1][k]);
        assert_eq!(min_z, s[2][k]);
        // Sorted by frequency within a speed.
        assert!(rows.windows(2).all(|w| m[1][w[0]] <= m[1][w[1]]));
    }
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("damped natural frequencies") && plot.contains("damping ratio"));
    let bad = bin()
        .args([
            "system",
            "stability",
            "--speeds-hz",
            "0:200",
            "--speed-points",
            "21",
            "--plot-fmax-hz",
            "-1",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--plot-fmax-hz"));
}

#[test]
fn support_table_plot_and_reading() {
    // Passive: the CSV's xx coefficients are eq. 11 split into k and c; --at-hz prints them.
    let csv = tmp("support.csv");
    let svg = tmp("support.svg");
    let out = bin()
        .args([
            "system",
            "support",
            "--freqs-hz",
            "2:400",
            "--points",
            "50",
            "--at-hz",
            "51,192",
        ])
        .args(["--out", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cols = hydrorotor::system::support::SUPPORT_COLUMNS;
    let t = hydrorotor::io::read_csv_columns(&csv, &cols).unwrap();
    assert_eq!(t[0].len(), 50);
    let p = hydrorotor::actuator::ActuatorParams::paper_fig6();
    for (k, &f) in t[0].iter().enumerate() {
        let z = hydrorotor::actuator::transfer::f_l(&p, hydrorotor::actuator::transfer::s_of_hz(f));
        let w = std::f64::consts::TAU * f;
        assert!((t[1][k] / z.re - 1.0).abs() < 1e-12);
        assert!((t[5][k] / (z.im / w) - 1.0).abs() < 1e-12);
        assert_eq!((t[2][k], t[3][k], t[6][k], t[7][k]), (0.0, 0.0, 0.0, 0.0));
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("51.000") && err.contains("192.000"), "{err}");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("Support stiffness") && plot.contains("Support damping"));

    // With a designed gain: stdout CSV, a passive → controlled reading and the throttle line.
    let gain = tmp("support-gain.toml");
    let st = bin()
        .args(["system", "design", "--out", gain.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(st.status.success());
    let design_err = String::from_utf8_lossy(&st.stderr);
    assert!(
        design_err.contains("actuator support at the open-loop modes"),
        "{design_err}"
    );
    // … and the designed loop's classical margins.
    assert!(
        design_err.contains("loop margins at 100 Hz") && design_err.contains("gain margin ×4.2"),
        "{design_err}"
    );
    let out = bin()
        .args([
            "system",
            "support",
            "--freqs-hz",
            "10:20",
            "--points",
            "3",
            "--at-hz",
            "51",
        ])
        .args(["--gain", gain.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 4);
    assert!(text.starts_with("freq_hz,kxx_n_per_m,"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("→") && err.contains("throttle"), "{err}");

    for (args, flag) in [
        (vec!["--freqs-hz", "0:10", "--points", "5"], "--freqs-hz"),
        (vec!["--freqs-hz", "5:1", "--points", "5"], "--freqs-hz"),
        (vec!["--at-hz", "-3"], "--at-hz"),
        (vec!["--freqs-hz", "1e-300:1e300", "--points", "3"], "--freqs-hz"),
    ] {
        let bad = bin().args(["system", "support"]).args(&args).output().unwrap();
        assert_eq!(bad.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&bad.stderr);
        assert!(e.contains(flag) && e.lines().count() == 1, "{e}");
    }
}

#[test]
fn margins_table_json_sweep_plot_and_errors() {
    let gain = tmp("margins-gain.toml");
    assert!(bin()
        .args(["system", "design", "--out", gain.to_str().unwrap()])
        .output()
        .unwrap()
        .status
        .success());
    let g = gain.to_str().unwrap();
    let svg = tmp("margins.svg");
    let out = bin()
        .args(["system", "margins", "--gain", g, "--plot", svg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        table.contains("closed loop stable") && table.contains("MIMO"),
        "{table}"
    );
    assert!(std::fs::read_to_string(&svg).unwrap().contains("loop transfer"));
    let out = bin()
        .args(["system", "margins", "--gain", g, "--json"])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ch = j["channels"].as_array().unwrap();
    assert_eq!(ch.len(), 2);
    // The rotor is axisymmetric and the gain decentralised and symmetric: both channels alike.
    let gm = |c: &serde_json::Value| c["upper_gain_margin"]["value"].as_f64().unwrap();
    assert!(gm(&ch[0]) > 2.0 && (gm(&ch[0]) / gm(&ch[1]) - 1.0).abs() < 1e-9);
    assert!(
        j["mimo_disk_margin"]["value"].as_f64().unwrap()
            <= ch[0]["disk_margin"]["value"].as_f64().unwrap() * (1.0 + 1e-9)
    );

    let csv = tmp("margins.csv");
    let out = bin()
        .args([
            "system",
            "margins",
            "--gain",
            g,
            "--speeds-hz",
            "50:150",
            "--speed-points",
            "3",
            "--points",
            "2000",
        ])
        .args(["--out", csv.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("speed_hz,max_re_per_s,gm_x,gm_x_freq_hz,pm_x_deg"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[1][0], 100.0);
    // The 100 Hz row equals the one-speed result up to the grid (2000 vs 4000 points): the
    // crossings are refined, so the margins agree closely.
    assert!(
        (rows[1][2] / gm(&ch[0]) - 1.0).abs() < 1e-9,
        "{} vs {}",
        rows[1][2],
        gm(&ch[0])
    );
    assert!(rows.iter().all(|r| r[1] < 0.0));

    for (args, flag) in [
        (vec!["--fmax-hz", "0.05"], "--fmax-hz"),
        (vec!["--fmin-hz", "-1"], "--fmin-hz"),
        (vec!["--points", "3"], "--points"),
        (vec!["--speed-hz", "-5"], "--speed-hz"),
        (vec!["--fmax-hz", "1e300"], "--fmax-hz"),
    ] {
        let bad = bin()
            .args(["system", "margins", "--gain", g])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&bad.stderr);
        assert!(e.contains(flag) && e.lines().count() == 1, "{e}");
    }
}

#[test]
fn support_synthesises_a_gain_for_a_target_support() {
    let gain = tmp("synth-gain.toml");
    let g = gain.to_str().unwrap();
    let out = bin()
        .args([
            "system",
            "support",
            "--target",
            "2.78e6,1.37e4",
            "--target-hz",
            "51",
        ])
        .args([
            "--pressure-gain-v-per-pa",
            "8.675e-7",
            "--gain-out",
            g,
            "--freqs-hz",
            "51:51",
            "--points",
            "1",
        ])
        .args(["--plot", tmp("synth.svg").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(row[0], 51.0);
    assert!(
        (row[1] / 2.78e6 - 1.0).abs() < 1e-10 && (row[5] / 1.37e4 - 1.0).abs() < 1e-10,
        "{row:?}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("K_x =") && !err.contains("note:"), "{err}");
    let svg = std::fs::read_to_string(tmp("synth.svg")).unwrap();
    assert!(svg.contains("synthesised for k,c = 2.78e6,1.37e4"));
    // The file is a gain the other commands take: close to the designed support, it is stable.
    let st = bin()
        .args([
            "system",
            "stability",
            "--gain",
            g,
            "--speeds-hz",
            "1:250",
            "--speed-points",
            "26",
        ])
        .output()
        .unwrap();
    assert!(st.status.success());
    assert!(!String::from_utf8_lossy(&st.stderr).contains("unstable"));
    // A stiff target without pressure feedback: the static support turns negative, and says so.
    let out = bin()
        .args([
            "system",
            "support",
            "--target",
            "5e6,2e4",
            "--target-hz",
            "51",
            "--gain-out",
            g,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("static support stiffness Z(0)"));
    for args in [
        vec!["--target", "5e6", "--target-hz", "51", "--gain-out", g],
        vec!["--target", "5e6,x", "--target-hz", "51", "--gain-out", g],
        vec!["--target", "5e6,2e4", "--target-hz", "0", "--gain-out", g],
        vec!["--target", "5e6,2e4", "--gain-out", g],
        vec![
            "--target",
            "5e6,2e4",
            "--target-hz",
            "51",
            "--gain-out",
            g,
            "--gain",
            g,
        ],
        vec!["--target", "1e300,1", "--target-hz", "51", "--gain-out", g],
        vec!["--target", "5e6,2e4", "--target-hz", "1e-300", "--gain-out", g],
    ] {
        let bad = bin().args(["system", "support"]).args(&args).output().unwrap();
        assert_eq!(bad.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn balanced_ss_export_has_the_same_transfer_functions_and_its_scale() {
    use hydrorotor::io::state_space_file::{load, StateSpaceFile, StoredModel};
    let plain = tmp("ss-plain.json");
    let bal = tmp("ss-balanced.json");
    for (path, extra) in [(&plain, None), (&bal, Some("--balanced"))] {
        let mut args = vec![
            "system",
            "ss",
            "--speed-hz",
            "100",
            "--out",
            path.to_str().unwrap(),
        ];
        args.extend(extra);
        assert!(bin().args(&args).output().unwrap().status.success());
    }
    let (StoredModel::Continuous(p), StoredModel::Continuous(b)) =
        (load(&plain).unwrap(), load(&bal).unwrap())
    else {
        panic!("continuous expected")
    };
    let file = StateSpaceFile::from_json_str(&std::fs::read_to_string(&bal).unwrap(), "bal").unwrap();
    let t = file.state_scale.clone().expect("state_scale written");
    assert!(
        StateSpaceFile::from_json_str(&std::fs::read_to_string(&plain).unwrap(), "plain")
            .unwrap()
            .state_scale
            .is_none()
    );
    // Exact similarity by powers of two: Ã_ij = A_ij · t_j / t_i bit for bit, B̃ = T⁻¹B, C̃ = CT.
    let n = p.n_states();
    assert_eq!(t.len(), n);
    for i in 0..n {
        assert_eq!(
            t[i],
            2f64.powi(t[i].log2().round() as i32),
            "t[{i}] = {} is not a power of two",
            t[i]
        );
        for j in 0..n {
            assert_eq!(b.a[(i, j)], p.a[(i, j)] * t[j] / t[i]);
        }
        for j in 0..p.n_inputs() {
            assert_eq!(b.b[(i, j)], p.b[(i, j)] / t[i]);
        }
    }
    for i in 0..p.n_outputs() {
        for j in 0..n {
            assert_eq!(b.c[(i, j)], p.c[(i, j)] * t[j]);
        }
    }
    // So the transfer functions agree (two Hessenberg reductions of different matrices: 1e-10).
    let freqs = [1.0, 51.0, 192.0, 300.0, 2000.0];
    let (fp, fb) = (p.freq_response(&freqs).unwrap(), b.freq_response(&freqs).unwrap());
    for k in 0..freqs.len() {
        for o in 0..p.n_outputs() {
            for i in 0..p.n_inputs() {
                let (x, y) = (fp.get(k, o, i), fb.get(k, o, i));
                assert!(
                    (x - y).norm() <= 1e-10 * x.norm().max(1e-300),
                    "{k} {o} {i}: {x} vs {y}"
                );
            }
        }
    }
    // A bad scale is named.
    let mut short = file.clone();
    short.state_scale = Some(t[..n - 1].to_vec());
    let mut negative = file.clone();
    negative.state_scale = Some(t.iter().map(|v| -v).collect());
    for (bad, why) in [(short, "entries"), (negative, "> 0")] {
        let msg = bad.to_model("f.json").map(|_| ()).unwrap_err().to_string();
        assert!(msg.contains("state_scale") && msg.contains(why), "{msg}");
    }
}

/// A uniform FE rotor of `n` elements (the example file's 2000 rescaled), written to a file.
fn uniform_file(n: usize) -> std::path::PathBuf {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/rotor-uniform-2000.toml"
    ))
    .unwrap()
    .replace("actuator_node = 2000", &format!("actuator_node = {n}"))
    .replace("count = 2000", &format!("count = {n}"))
    .replace("length_m = 0.00075", &format!("length_m = {:?}", 1.5 / n as f64))
    .replace("node = 666", &format!("node = {}", n / 3))
    .replace("node = 1333", &format!("node = {}", 2 * n / 3))
    .replace("node = 2000", &format!("node = {n}"));
    let p = tmp(&format!("uniform-{n}.toml"));
    std::fs::write(&p, src).unwrap();
    p
}

fn csv_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Above 400 coordinates (`--reduce auto`) `system unbalance` solves the full model sparse and
/// exactly: the same table as the full dense coupled model (`--reduce off`) to 1e-9 of the
/// peak (both exact; CSV keeps 17 digits), and it says which path ran.
#[test]
fn large_rotor_unbalance_is_sparse_and_exact() {
    let rotor = uniform_file(101);
    let run = |extra: &[&str]| {
        let out = bin()
            .args(["system", "unbalance", "--rotor", rotor.to_str().unwrap()])
            .args(["--speeds-hz", "5,20,55,90,140", "--node", "33"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        (
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let (sparse, note) = run(&[]);
    assert!(
        note.contains("path: sparse exact (408 coordinates, not reduced"),
        "{note}"
    );
    let (dense, note_d) = run(&["--reduce", "off"]);
    assert!(
        !note_d.contains("sparse") && !note_d.contains("Craig"),
        "{note_d}"
    );
    let (a, b) = (csv_rows(&sparse), csv_rows(&dense));
    assert_eq!(a.len(), 5);
    let peak = b.iter().map(|r| r[5]).fold(0.0, f64::max);
    for (x, y) in a.iter().zip(&b) {
        assert!((x[5] - y[5]).abs() < 1e-9 * peak, "{x:?} vs {y:?}");
    }
}

/// `system modal` on a large rotor runs on the Craig–Bampton reduction and states its accuracy;
/// its lowest coupled modes are those of the full model (`--reduce off`) to the stated error
/// (measured 0.03 % at 195 Hz; here checked below 160 Hz to 0.05 %).
#[test]
fn large_rotor_modal_is_reduced_and_stated() {
    let rotor = uniform_file(101);
    let run = |extra: &[&str]| {
        let out = bin()
            .args([
                "system",
                "modal",
                "--rotor",
                rotor.to_str().unwrap(),
                "--speed-hz",
                "40",
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        (
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(out.stderr).unwrap(),
        )
    };
    let (red, note) = run(&[]);
    assert!(
        note.contains("rotor reduced by Craig–Bampton to 15 coordinates (from 408")
            && note.contains("lowest modes within"),
        "{note}"
    );
    let (full, _) = run(&["--reduce", "off"]);
    let low = |t: &str| {
        let mut f: Vec<f64> = csv_rows(t)
            .into_iter()
            .filter(|r| r[1] > 0.0 && r[2] < 160.0)
            .map(|r| r[2])
            .collect();
        f.sort_by(f64::total_cmp);
        f
    };
    let (a, b) = (low(&red), low(&full));
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    assert!(a.len() >= 6);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 5e-4 * y, "{x} vs {y}");
    }
    // --reduce N keeps N fixed-interface modes; the rows of the table grow with it
    let (red30, note30) = run(&["--reduce", "30"]);
    assert!(note30.contains("to 32 coordinates"), "{note30}");
    assert_eq!(csv_rows(&red30).len(), 2 * 32 + 6);
    assert_eq!(csv_rows(&red).len(), 2 * 15 + 6);
}

/// The full dense coupled system of an 8004-coordinate rotor (16 014 states) is refused before
/// allocation with the memory it would need and the way out.
#[test]
fn full_dense_coupled_system_too_large_is_refused() {
    let out = bin()
        .args(["system", "modal", "--rotor"])
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/rotor-uniform-2000.toml"
        ))
        .args(["--speed-hz", "40", "--reduce", "off"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("coupled system with the full rotor (8004 coordinates, 16014 states")
            && err.contains("needs about")
            && err.contains("--reduce auto"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
