//! The uncertainty sweep (`system::uncertainty`, `system uncertainty`): every per-sample number
//! against the analysis it repeats, run independently; split invariance; the report's Gaussian;
//! the CLI's outputs and refusals.

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::ident::model::Param;
use hydrorotor::progress::NoProgress;
use hydrorotor::system::control::{design_output_feedback, DesignWeights};
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::margins::{loop_margins, MarginGrid};
use hydrorotor::system::response::{ellipse_major, stability_sweep, unbalance_response};
use hydrorotor::system::uncertainty::{
    outcome_table, run_samples, summarize, Distribution, ParamRange, Spread, UncertaintySpec,
};
use std::process::Command;

fn ranges() -> Distribution {
    Distribution::Ranges(vec![
        ParamRange {
            param: Param::CL,
            min: 1.4e6,
            max: 1.9e6,
            spread: Spread::Uniform,
        },
        // Up to 8× the nominal valve gain: some samples lose stability under the 100 Hz gain.
        ParamRange {
            param: Param::KV,
            min: 1.0e-5,
            max: 1.6e-4,
            spread: Spread::LogUniform,
        },
    ])
}

fn spec(samples: usize) -> UncertaintySpec {
    UncertaintySpec {
        samples,
        seed: 9,
        speeds_hz: (0..30).map(|i| 5.0 + 8.0 * i as f64).collect(),
        margin_speeds_hz: vec![100.0],
        node: Some(2),
    }
}

#[test]
fn every_sample_equals_the_analyses_it_repeats() {
    let ex = default_rotor_two_mode().unwrap();
    let act = ActuatorParams::paper_fig6();
    let g = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let dist = ranges();
    let sp = spec(12);
    let out = run_samples(
        &ex.rotor,
        &act,
        &ex.runner,
        Some(&g.gain),
        &dist,
        &sp,
        0..12,
        &NoProgress,
    )
    .unwrap();
    assert_eq!(out.len(), 12);
    let mut unstable = 0;
    for s in &out {
        let mut a = act;
        a.c_l_n_per_m = s.values[0];
        a.k_v_m3_per_v_s = s.values[1];
        // Stability: the stability sweep of `system stability`, run on its own.
        let st = stability_sweep(&ex.rotor, &a, Some(&g.gain), &sp.speeds_hz).unwrap();
        let worst = st
            .iter()
            .map(|p| p.max_re_per_s)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(s.max_re_per_s, worst, "sample {}", s.index);
        unstable += usize::from(!s.stable());
        // Disk margin: `system margins` at 100 Hz (0 when unstable there).
        let st100 = stability_sweep(&ex.rotor, &a, Some(&g.gain), &[100.0]).unwrap();
        let dm = if st100[0].max_re_per_s >= 0.0 {
            0.0
        } else {
            loop_margins(&ex.rotor, &a, &g.gain, 100.0, &MarginGrid::default())
                .unwrap()
                .mimo_disk_margin
                .value
        };
        assert_eq!(s.min_disk_margin, Some(dm));
        // Peaks: the largest orbit major semi-axis of `system unbalance --node 2`.
        let extra = hydrorotor::system::coupled::node_outputs(&ex.rotor, &ex.runner, 2).unwrap();
        let r = unbalance_response(&ex.rotor, &a, Some(&g.gain), &extra, &sp.speeds_hz, &NoProgress).unwrap();
        let major: Vec<f64> = r.outputs.iter().map(|o| ellipse_major(o[6], o[7])).collect();
        let (k, m) = major
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        let p = s.peak_major.unwrap();
        assert_eq!((p.value, p.speed_hz), (m, sp.speeds_hz[k]));
        assert_eq!(p.at_edge, k == 0 || k + 1 == major.len());
    }
    // The range reaches 8× K_v: the sweep must see both outcomes, or it tests nothing.
    assert!(unstable > 0 && unstable < 12, "{unstable} of 12 unstable");
    let sum = summarize(&dist, &out);
    assert_eq!(sum.unstable, unstable);
    assert_eq!(sum.p_unstable, unstable as f64 / 12.0);
    // Peaks are summarised over the stable samples only (an unstable loop has no steady state).
    let peaks = sum.metrics.iter().find(|m| m.name == "peak_major_m").unwrap();
    assert_eq!(peaks.count, 12 - unstable);
}

#[test]
fn any_split_gives_the_same_outcomes() {
    let ex = default_rotor_two_mode().unwrap();
    let act = ActuatorParams::paper_fig6();
    let g = design_output_feedback(&ex.rotor, &act, 100.0, &DesignWeights::default(), None).unwrap();
    let dist = ranges();
    let sp = spec(10);
    let run = |r: std::ops::Range<usize>| {
        run_samples(
            &ex.rotor,
            &act,
            &ex.runner,
            Some(&g.gain),
            &dist,
            &sp,
            r,
            &NoProgress,
        )
        .unwrap()
    };
    let whole = run(0..10);
    let mut parts = run(6..10);
    parts.extend(run(0..3));
    parts.extend(run(3..6));
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let seq = one_thread.install(|| run(0..10));
    assert_eq!(whole, seq);
    let t1 = outcome_table(&dist, &whole).to_csv_string();
    assert_eq!(t1, outcome_table(&dist, &parts).to_csv_string());
    assert_eq!(summarize(&dist, &whole), summarize(&dist, &parts));
    assert!(run_samples(&ex.rotor, &act, &ex.runner, None, &dist, &sp, 5..11, &NoProgress).is_err());
}

#[test]
fn a_degenerate_range_is_the_nominal_actuator() {
    let ex = default_rotor_two_mode().unwrap();
    let act = ActuatorParams::paper_fig6();
    let dist = Distribution::Ranges(vec![ParamRange {
        param: Param::CL,
        min: act.c_l_n_per_m,
        max: act.c_l_n_per_m,
        spread: Spread::LogUniform,
    }]);
    let sp = UncertaintySpec {
        margin_speeds_hz: vec![],
        ..spec(3)
    };
    let out = run_samples(&ex.rotor, &act, &ex.runner, None, &dist, &sp, 0..3, &NoProgress).unwrap();
    let st = stability_sweep(&ex.rotor, &act, None, &sp.speeds_hz).unwrap();
    let worst = st
        .iter()
        .map(|p| p.max_re_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    for s in &out {
        // exp(ln c) may differ from c in the last bit: 1 ulp-level tolerance.
        assert!((s.values[0] / act.c_l_n_per_m - 1.0).abs() < 4e-16);
        assert!((s.max_re_per_s - worst).abs() <= 1e-9 * worst.abs());
        assert_eq!(s.min_disk_margin, None);
    }
}

#[test]
fn report_gaussian_is_refused_when_not_a_covariance() {
    let fitted = serde_json::to_string(&ActuatorParams::paper_fig6()).unwrap();
    let bad = format!(
        r#"{{"fitted": {fitted}, "estimates": [
            {{"name": "c_l_n_per_m", "estimate": 1.6e6, "rel_std_error": 0.1}},
            {{"name": "k_pq_m5_per_n_s", "estimate": 4e-12, "rel_std_error": 0.1}},
            {{"name": "k_v_m3_per_v_s", "estimate": 2e-5, "rel_std_error": 0.1}}],
          "correlation": [[1, 0.9, -0.9], [0.9, 1, 0.9], [-0.9, 0.9, 1]]}}"#
    );
    let e = Distribution::from_report_json(&bad, "r.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("r.json") && e.contains("positive semi-definite"),
        "{e}"
    );
    let e = Distribution::from_report_json("{}", "r.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not an identify report"), "{e}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydrorotor"))
}

#[test]
fn cli_writes_samples_summary_and_plot_and_refuses_bad_input() {
    let dir = std::env::temp_dir().join(format!("hr-unc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let g = dir.join("g.toml");
    let ok = bin()
        .args(["system", "design", "--speed-hz", "100", "--out"])
        .arg(&g)
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let r = dir.join("r.toml");
    std::fs::write(
        &r,
        "[uncertainty]\nc_l_n_per_m = { min = 1.4e6, max = 1.9e6 }\nk_v = { min = 1e-5, max = 1.6e-4, spread = \"log-uniform\" }\n",
    )
    .unwrap();
    let (csv, sum, svg) = (dir.join("s.csv"), dir.join("s.json"), dir.join("s.svg"));
    let o = bin()
        .args(["system", "uncertainty", "--gain"])
        .arg(&g)
        .arg("--ranges")
        .arg(&r)
        .args([
            "--samples",
            "16",
            "--seed",
            "9",
            "--speeds-hz",
            "5:237",
            "--speed-points",
            "30",
            "--margin-speeds-hz",
            "100",
            "--node",
            "2",
            "--out",
        ])
        .arg(&csv)
        .arg("--summary")
        .arg(&sum)
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("Wilson 95 % interval"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "sample,c_l_n_per_m,k_v_m3_per_v_s,max_re_per_s,max_re_speed_hz,stable,min_disk_margin,\
         peak_major_m,peak_major_speed_hz,peak_major_at_edge,peak_nutation_rad,peak_nutation_speed_hz,peak_nutation_at_edge"
    );
    assert_eq!(text.lines().count(), 17);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&sum).unwrap()).unwrap();
    assert_eq!(s["samples"], 16);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // Same seed: the same samples, bit for bit (the per-sample streams).
    let again = bin()
        .args(["system", "uncertainty", "--gain"])
        .arg(&g)
        .arg("--ranges")
        .arg(&r)
        .args([
            "--samples",
            "16",
            "--seed",
            "9",
            "--speeds-hz",
            "5:237",
            "--speed-points",
            "30",
            "--margin-speeds-hz",
            "100",
            "--node",
            "2",
        ])
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&again.stdout), text);
    // Refusals: exit 2, one line naming the flag; no output written.
    for (args, needle) in [
        (vec!["--samples", "0"], "--samples"),
        (vec!["--samples", "20000000"], "--samples"),
        (vec!["--margin-speeds-hz", "100"], "--margin-speeds-hz"),
    ] {
        let mut c = bin();
        c.args(["system", "uncertainty", "--ranges"]).arg(&r).args([
            "--speeds-hz",
            "5:250",
            "--speed-points",
            "10",
        ]);
        if needle != "--margin-speeds-hz" {
            c.arg("--gain").arg(&g);
        }
        let o = c.args(&args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains(needle) && e.trim().lines().count() == 1,
            "{args:?}: {e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
