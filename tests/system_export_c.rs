//! The rig export as C99: the generated header and source compile with `cc -std=c99
//! -pedantic -Wall -Werror`, and the compiled step function reproduces the Rust discrete
//! simulation ([`DiscreteStateSpace::simulate`]) to 1e-12 of the output scale — for a static
//! gain, an observer-based (LQG) controller with 26 states, and a gain schedule.
//!
//! Tolerance: both sides sum the same products in the same order, and the coefficients are
//! printed in shortest round-trip form (read back bit for bit), so differences come only from
//! the C compiler's evaluation (e.g. fused multiply-add), ~1e-16 per operation; 1e-12 of the
//! largest output leaves room for ~40 states × 2000 steps of such rounding without hiding a
//! wrong coefficient (which shows at O(1)).

use faer::Mat;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::lti::c_code::{discrete_to_c, interpolate_schedule, schedule_to_c, CCode};
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::dynamic::{design_lqg, DynamicController, DEFAULT_NOISE_RATIO};
use hydrorotor::system::example::default_rotor_two_mode;
use std::path::Path;
use std::process::Command;

/// A deterministic, broadband test signal for input j at step k.
fn signal(j: usize, k: usize, scale: f64) -> f64 {
    let t = k as f64;
    scale
        * ((0.013 * (j + 1) as f64 * t).sin()
            + 0.5 * (0.31 * t + j as f64).cos()
            + 0.2 * ((k * 7919 + j * 104729) % 1000) as f64 / 1000.0)
}

/// Compile `code` with a driver and return its printed outputs, one Vec per step.
fn run_c(dir: &Path, prefix: &str, code: &CCode, driver: &str) -> Vec<Vec<f64>> {
    std::fs::write(dir.join(format!("{prefix}.h")), &code.header).unwrap();
    std::fs::write(dir.join(format!("{prefix}.c")), &code.source).unwrap();
    std::fs::write(dir.join("main.c"), driver).unwrap();
    let exe = dir.join("drv");
    let out = Command::new("cc")
        .current_dir(dir)
        .args([
            "-std=c99",
            "-pedantic",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-O2",
            "-o",
        ])
        .arg(&exe)
        .args(["main.c", &format!("{prefix}.c"), "-lm"])
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "cc failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stderr),
        code.source
    );
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    String::from_utf8(run.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

fn c_array(v: &[Vec<f64>]) -> String {
    let rows: Vec<String> = v
        .iter()
        .map(|r| {
            format!(
                "{{{}}}",
                r.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    rows.join(",\n")
}

fn check_discrete(ctrl: &DynamicController, prefix: &str, steps: usize) {
    let fs = 10_000.0;
    let d = ctrl.discretise(fs).unwrap();
    let scales = [1e-5, 1e-5, 1e-3, 1e-3, 1e4, 1e4];
    let inputs: Vec<Vec<f64>> = (0..6)
        .map(|j| (0..steps).map(|k| signal(j, k, scales[j])).collect())
        .collect();
    let refs: Vec<&[f64]> = inputs.iter().map(|v| v.as_slice()).collect();
    let rust = d.simulate(&refs, None).unwrap();
    let code = discrete_to_c(&d, prefix, "test controller").unwrap();
    let by_step: Vec<Vec<f64>> = (0..steps)
        .map(|k| (0..6).map(|j| inputs[j][k]).collect())
        .collect();
    let driver = format!(
        "#include <stdio.h>\n#include \"{prefix}.h\"\nstatic const double IN[{steps}][6] = {{\n{}\n}};\n\
         int main(void) {{\n    {prefix}_state s; double u[2]; int k;\n    {prefix}_init(&s);\n\
         \x20   for (k = 0; k < {steps}; ++k) {{ {prefix}_step(&s, IN[k], u); printf(\"%.17g %.17g\\n\", u[0], u[1]); }}\n    return 0;\n}}\n",
        c_array(&by_step)
    );
    let dir = tempfile_dir(prefix);
    let c = run_c(&dir, prefix, &code, &driver);
    assert_eq!(c.len(), steps);
    let scale = rust.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    let err = (0..steps)
        .flat_map(|k| (0..2).map(move |i| (k, i)))
        .map(|(k, i)| (c[k][i] - rust[i][k]).abs())
        .fold(0.0, f64::max);
    println!(
        "{prefix}: {} states, max |C − Rust| = {err:e} (output scale {scale:e})",
        d.n_states()
    );
    assert!(err <= 1e-12 * scale, "{prefix}: {err:e} vs scale {scale:e}");
}

fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-c-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn static_gain_in_c_matches_rust() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let g = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    check_discrete(
        &DynamicController::from_static(&g.gain).unwrap(),
        "ctl_static",
        200,
    );
}

#[test]
fn lqg_controller_in_c_matches_rust() {
    let act = ActuatorParams::paper_fig6();
    let ex = default_rotor_two_mode().unwrap();
    let k = design_lqg(
        &ex.rotor,
        &act,
        100.0,
        &DesignWeights::default(),
        DEFAULT_NOISE_RATIO,
    )
    .unwrap();
    check_discrete(&k, "ctl_lqg", 2000);
}

#[test]
fn gain_schedule_in_c_matches_rust() {
    let points = [10.0, 60.0, 150.0, 250.0];
    let gains: Vec<Mat<f64>> = (0..4)
        .map(|s| {
            Mat::from_fn(2, 6, |i, j| {
                ((s * 12 + i * 6 + j) as f64 * 0.37).sin() * 10f64.powi(j as i32 - 3)
            })
        })
        .collect();
    let names: Vec<String> = (0..6).map(|j| format!("y{j}")).collect();
    let out: Vec<String> = vec!["u0".into(), "u1".into()];
    let code = schedule_to_c(&points, &gains, "speed_hz", &names, &out, "ctl_sched", "test").unwrap();
    let sigmas: Vec<f64> = (0..120).map(|k| -5.0 + 2.5 * k as f64).collect();
    let y: Vec<f64> = (0..6).map(|j| 1.0 + j as f64).collect();
    let driver = format!(
        "#include <stdio.h>\n#include \"ctl_sched.h\"\nint main(void) {{\n    ctl_sched_state s; double u[2]; int k;\n\
         \x20   const double y[6] = {{{}}};\n    ctl_sched_init(&s);\n\
         \x20   for (k = 0; k < 120; ++k) {{ ctl_sched_step(&s, -5.0 + 2.5 * k, y, u); printf(\"%.17g %.17g\\n\", u[0], u[1]); }}\n    return 0;\n}}\n",
        y.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ")
    );
    let c = run_c(&tempfile_dir("sched"), "ctl_sched", &code, &driver);
    for (k, &s) in sigmas.iter().enumerate() {
        let d = interpolate_schedule(&points, &gains, s);
        for i in 0..2 {
            let r: f64 = (0..6).map(|j| d[(i, j)] * y[j]).sum();
            assert!(
                (r - c[k][i]).abs() <= 1e-12 * r.abs().max(1e-3),
                "σ = {s}: C {} vs Rust {r}",
                c[k][i]
            );
        }
    }
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
}

#[test]
fn cli_lqg_design_and_c_export_write_all_files_or_none() {
    let dir = tempfile_dir("cli_lqg");
    let lqg = dir.join("lqg.json");
    let o = bin()
        .args([
            "system",
            "design-lqg",
            "--speed-hz",
            "100",
            "--check-speeds-hz",
            "50,100,200",
        ])
        .args(["--out", lqg.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("closed-loop max Re λ"), "no verdict: {err}");
    let out = dir.join("lqg-10k.toml");
    let o = bin()
        .args(["system", "export", "--controller", lqg.to_str().unwrap()])
        .args([
            "--sample-rate-hz",
            "10000",
            "--c-prefix",
            "lqg_rig",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists() && dir.join("lqg_rig.h").exists() && dir.join("lqg_rig.c").exists());
    // A prefix that is no C identifier is refused before anything is written.
    let bad = dir.join("bad.json");
    let o = bin()
        .args(["system", "export", "--controller", lqg.to_str().unwrap()])
        .args([
            "--sample-rate-hz",
            "10000",
            "--c-prefix",
            "9lqg",
            "--out",
            bad.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("9lqg"));
    assert!(!bad.exists() && !dir.join("9lqg.h").exists());
    // A controller file with a non-finite entry is refused naming the entry.
    let text = std::fs::read_to_string(&lqg).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut v2 = v.clone();
    v2["d"][0][0] = serde_json::json!(1e300);
    let broken = dir.join("broken.json");
    std::fs::write(&broken, serde_json::to_string(&v2).unwrap()).unwrap();
    let o = bin()
        .args(["system", "export", "--controller", broken.to_str().unwrap()])
        .args(["--sample-rate-hz", "10000", "--out", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!bad.exists());
}

/// The dynamic range design's file is a controller every analysis reads back: `system margins
/// --controller` and `system export` take it (the first version wrote generic signal names
/// u0…u5/y0, y1, which the loader refuses), with the standard signal names in the file.
#[test]
fn cli_dynamic_range_design_writes_a_controller_the_analyses_read() {
    let dir = tempfile_dir("cli_dyn_range");
    let ctl = dir.join("dyn.json");
    let o = bin()
        .args([
            "system",
            "design",
            "--speeds-hz",
            "20:200",
            "--speed-points",
            "10",
        ])
        .args(["--margin-speeds", "3", "--controller-states", "2"])
        .args(["--check-speeds-hz", "20:200", "--check-speed-points", "10"])
        .args(["--out", ctl.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(said.contains("dynamic controller, 2 states"), "{said}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&ctl).unwrap()).unwrap();
    assert_eq!(v["inputs"][0], "x_l_m");
    assert_eq!(v["outputs"][1], "u_vy_v");
    let o = bin()
        .args([
            "system",
            "margins",
            "--controller",
            ctl.to_str().unwrap(),
            "--speed-hz",
            "100",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("dyn-10k.json");
    let o = bin()
        .args(["system", "export", "--controller", ctl.to_str().unwrap()])
        .args(["--sample-rate-hz", "10000", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_range_design_refuses_a_b_n() {
    let o = bin()
        .args(["system", "design", "--speeds-hz", "2:250:50"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--speeds-hz 2:250 --speed-points 50"), "{e}");
}

#[test]
fn cli_exports_a_gain_schedule_as_c_that_interpolates_over_speed() {
    // A schedule file through `system export`: the written schedule reads back as the same
    // controller, and the C step function at speeds below, between and above the points gives
    // u = −K(speed) y with K interpolated as every analysis does (interpolate_schedule), to the
    // 1e-12 of this file's header.
    let dir = tempfile_dir("cli_sched");
    let sched = dir.join("sched.toml");
    let points = [20.0, 90.0, 200.0];
    let gains: Vec<Mat<f64>> = (0..3)
        .map(|s| {
            Mat::from_fn(2, 6, |i, j| {
                ((s * 12 + i * 6 + j) as f64 * 0.61).cos() * 10f64.powi(j as i32 - 2)
            })
        })
        .collect();
    let mut text = String::new();
    for (p, k) in points.iter().zip(&gains) {
        let rows: Vec<String> = (0..2)
            .map(|i| {
                let r: Vec<String> = (0..6).map(|j| format!("{:?}", k[(i, j)])).collect();
                format!("[{}]", r.join(", "))
            })
            .collect();
        text.push_str(&format!(
            "[[point]]\nspeed_hz = {p:?}\ngain = [{}]\n\n",
            rows.join(", ")
        ));
    }
    std::fs::write(&sched, text).unwrap();
    let out = dir.join("sched-rig.toml");
    let o = bin()
        .args(["system", "export", "--gain", sched.to_str().unwrap()])
        .args(["--sample-rate-hz", "5000", "--c-prefix", "ctl_speed"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("schedule"));
    let back = hydrorotor::system::controller::Controller::load(&out).unwrap();
    for s in [0.0, 20.0, 55.0, 150.0, 200.0, 260.0] {
        let (a, b) = (back.gain_at(s).unwrap(), interpolate_schedule(&points, &gains, s));
        for i in 0..2 {
            for j in 0..6 {
                assert_eq!(a[(i, j)], b[(i, j)], "written schedule differs at {s} Hz");
            }
        }
    }
    let code = CCode {
        header: std::fs::read_to_string(dir.join("ctl_speed.h")).unwrap(),
        source: std::fs::read_to_string(dir.join("ctl_speed.c")).unwrap(),
    };
    let speeds: Vec<f64> = (0..60).map(|k| -10.0 + 5.0 * k as f64).collect();
    let y: Vec<f64> = (0..6).map(|j| 0.5 + j as f64).collect();
    let driver = format!(
        "#include <stdio.h>\n#include \"ctl_speed.h\"\nint main(void) {{\n    ctl_speed_state s; double u[2]; int k;\n\
         \x20   const double y[6] = {{{}}};\n    ctl_speed_init(&s);\n\
         \x20   for (k = 0; k < 60; ++k) {{ ctl_speed_step(&s, -10.0 + 5.0 * k, y, u); printf(\"%.17g %.17g\\n\", u[0], u[1]); }}\n    return 0;\n}}\n",
        y.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ")
    );
    let c = run_c(&dir, "ctl_speed", &code, &driver);
    for (k, &s) in speeds.iter().enumerate() {
        let kk = interpolate_schedule(&points, &gains, s);
        for i in 0..2 {
            let want: f64 = -(0..6).map(|j| kk[(i, j)] * y[j]).sum::<f64>();
            assert!(
                (want - c[k][i]).abs() <= 1e-12 * want.abs().max(1e-3),
                "{s} Hz: C {} vs Rust {want}",
                c[k][i]
            );
        }
    }
}
