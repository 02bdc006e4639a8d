//! Verdicts on identification fits (issue 13, case 1–3): wrong fits flagged, right fits not.
//!
//! - The Fig. 8 record (the paper module's: Fig. 6 data, 2¹⁸ samples at 8192 Hz, ZOH input,
//!   1 % sensor noise, seed 8) fitted the right way (ZOH, from a start 20–30 % off): every
//!   check passes (no false alarm), every start kept converged.
//! - The same record fitted as a continuous input (no `--zoh-input`): flagged by the noise
//!   level and the whiteness test, and the hint names the zero-order hold as the better fit.
//! - Its FRF written to a file and fitted with the simplified model (F_valve = 1, wrong above
//!   ~100 Hz): flagged by the whiteness test (the noise level of a file
//!   is unknown).
//! - A record of the continuous-input simulator (`actuator simulate --model linear --input
//!   noise`) fitted with `--zoh-input`: flagged, the hint names the continuous input; `--strict`
//!   refuses it with exit code 3 and writes nothing.

use hydrorotor::actuator::{ActuatorParams, ModelKind};
use hydrorotor::ident::data::FrfData;
use hydrorotor::ident::fit::{fit, FitOptions, FitResult};
use hydrorotor::ident::model::{InputHold, Param};
use hydrorotor::ident::spectral::WelchOptions;
use hydrorotor::ident::synthetic::{noise_excited_record, NoiseTest};
use hydrorotor::progress::NoProgress;
mod common;
use common::run;

fn fig8_data() -> (ActuatorParams, ActuatorParams, FrfData) {
    let p = ActuatorParams::paper_fig6();
    let spec = NoiseTest {
        n_samples: 1 << 18,
        ..NoiseTest::paper_default(hydrorotor::paper::fig8::SEED)
    };
    let rec = noise_excited_record(&p, &spec).unwrap();
    let (_, data) = rec.estimate_frf(&WelchOptions::new(8192)).unwrap();
    let mut start = p;
    for (q, f) in Param::PAPER_FREE.iter().zip([1.3, 0.7, 1.2, 0.8]) {
        q.set(&mut start, q.get(&p) * f);
    }
    (p, start, data)
}

fn opts(hold: InputHold, starts: usize) -> FitOptions {
    FitOptions {
        fmax_hz: Some(800.0),
        starts,
        hold,
        ..FitOptions::default()
    }
}

fn failed(res: &FitResult) -> Vec<&str> {
    res.verdict.failures().map(|c| c.name.as_str()).collect()
}

#[test]
fn fig8_record_right_fit_passes_wrong_hold_is_flagged() {
    let (_, start, data) = fig8_data();
    let zoh = InputHold::ZeroOrderHold {
        sample_rate_hz: 8192.0,
    };
    // Right: ZOH, the default 6 starts.
    let right = fit(&data, &start, &opts(zoh, 6), &NoProgress).unwrap();
    assert!(right.verdict.passed(), "{}", right.verdict.to_text());
    assert!(right.verdict.hints.is_empty(), "{}", right.verdict.to_text());
    assert!(
        right.rms_weighted_residual < 1.5,
        "{}",
        right.rms_weighted_residual
    );
    for s in right.starts.iter().filter(|s| s.kept) {
        assert!(s.converged, "{:?}", right.starts);
    }
    let h = right.hold_comparison.unwrap();
    assert!(
        !h.other_is_zoh && h.other_rms_weighted_residual > 2.0 * right.rms_weighted_residual,
        "{h:?}"
    );
    // Wrong: the ZOH record taken as a continuous input.
    let wrong = fit(&data, &start, &opts(InputHold::Continuous, 3), &NoProgress).unwrap();
    let f = failed(&wrong);
    assert!(
        f.contains(&"rms weighted residual") && f.contains(&"residual whiteness p"),
        "{}",
        wrong.verdict.to_text()
    );
    assert!(
        wrong
            .verdict
            .hints
            .iter()
            .any(|h| h.setting.as_deref() == Some("input_hold=zoh")),
        "{}",
        wrong.verdict.to_text()
    );
    assert!(
        wrong.rms_weighted_residual > 2.0,
        "{}",
        wrong.rms_weighted_residual
    );
}

/// Issue 13, case 3: random starts used to run 175–300 LM iterations and end unconverged. With
/// screening (25 iterations, continued only within 1.5× of the best cost) every start that is
/// kept converges, for any seed of the random starts, and no start runs past the screening
/// unless it is kept.
#[test]
fn every_kept_start_converges_for_any_seed() {
    let (_, start, data) = fig8_data();
    let zoh = InputHold::ZeroOrderHold {
        sample_rate_hz: 8192.0,
    };
    for seed in 1..=5 {
        let o = FitOptions { seed, ..opts(zoh, 6) };
        let res = fit(&data, &start, &o, &NoProgress).unwrap();
        let its: Vec<(usize, bool, bool)> = res
            .starts
            .iter()
            .map(|s| (s.iterations, s.kept, s.converged))
            .collect();
        assert!(res.verdict.passed(), "seed {seed}: {}", res.verdict.to_text());
        for s in &res.starts {
            assert!(!s.kept || s.converged, "seed {seed}: {its:?}");
            assert!(s.kept || s.iterations <= 25, "seed {seed}: {its:?}");
        }
    }
}

#[test]
fn frf_file_with_the_wrong_model_is_flagged() {
    let (_, start, data) = fig8_data();
    let text = data.to_csv().to_csv_string();
    let file = FrfData::from_csv_text(&text, "fig8-frf.csv").unwrap();
    let zoh = InputHold::Continuous;
    // Right model on the file (continuous: the file has no sample rate): the relative error is
    // small, but the ZOH phase lag the continuous model lacks is structured — see below. The
    // simplified model misses the valve dynamics altogether.
    let wrong = fit(
        &file,
        &start,
        &FitOptions {
            kind: ModelKind::Simplified,
            ..opts(zoh, 1)
        },
        &NoProgress,
    )
    .unwrap();
    let f = failed(&wrong);
    assert!(f.contains(&"residual whiteness p"), "{}", wrong.verdict.to_text());
    assert!(wrong
        .verdict
        .checks
        .iter()
        .any(|c| c.name == "median relative error"));
    // A fit that cannot match (K* alone free, c_L held 3× too stiff): a relative error of tens
    // of percent, which the noise-free file cannot explain — flagged by the median relative error.
    let mut stiff = start;
    stiff.c_l_n_per_m *= 3.0;
    let bad = fit(
        &file,
        &stiff,
        &FitOptions {
            free: vec![Param::KStar],
            ..opts(zoh, 1)
        },
        &NoProgress,
    )
    .unwrap();
    let med = bad
        .verdict
        .checks
        .iter()
        .find(|c| c.name == "median relative error")
        .unwrap();
    assert!(!med.pass && med.value > 0.1, "{}", bad.verdict.to_text());
}

#[test]
fn simulated_continuous_record_fitted_as_zoh_is_flagged_and_refused_under_strict() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-identverdict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rec = dir.join("n.csv");
    let rec_s = rec.to_str().unwrap();
    let (code, _, err) = run(&[
        "actuator",
        "simulate",
        "--model",
        "linear",
        "--input",
        "noise",
        "--freq-hz",
        "500",
        "--amplitude-v",
        "0.5",
        "--seed",
        "7",
        "--duration-s",
        "8",
        "--out",
        rec_s,
    ]);
    assert_eq!(code, 0, "{err}");
    let out = dir.join("f.toml");
    let report = dir.join("f.json");
    let common = [
        "identify",
        "--data",
        rec_s,
        "--fmax-hz",
        "400",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ];
    // Right: continuous input, band inside the excitation; the residual plot is drawn.
    let plot = dir.join("res.svg");
    let mut right = common.to_vec();
    right.extend(["--residual-plot", plot.to_str().unwrap()]);
    let (code, _, err) = run(&right);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("all checks pass"), "{err}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"), "not an SVG");
    assert!(svg.contains("weighted residual"), "no residual axis in the plot");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(j["verdict"]["checks"].as_array().unwrap().len() >= 4, "{j}");
    // Wrong: --zoh-input on a continuous record.
    let mut wrong = common.to_vec();
    wrong.push("--zoh-input");
    let (code, _, err) = run(&wrong);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("WARN rms weighted residual") && err.contains("drop --zoh-input"),
        "{err}"
    );
    // Under --strict: refused, exit 3, nothing written.
    std::fs::remove_file(&out).unwrap();
    std::fs::remove_file(&report).unwrap();
    wrong.push("--strict");
    let (code, _, err) = run(&wrong);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("error: --strict: the identify fit fails"), "{err}");
    assert!(!out.exists() && !report.exists());
    // The band beyond the 500 Hz excitation (default fmax 0.45 fs = 4500 Hz) is flagged.
    let mut wide = common.to_vec();
    wide.truncate(3);
    wide.extend(["--out", out.to_str().unwrap()]);
    let (code, _, err) = run(&wide);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("WARN unexcited fraction") && err.contains("--fmax-hz"),
        "{err}"
    );
}

#[test]
fn frf_refuses_time_record_flags_and_needs_segment_with_window() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-identfrf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, _, data) = fig8_data();
    let frf = dir.join("frf.csv");
    data.to_csv().write(&frf).unwrap();
    let out = dir.join("f.toml");
    let base = [
        "identify",
        "--frf",
        frf.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for (extra, needle) in [
        (vec!["--overlap", "100"], "--overlap"),
        (vec!["--detrend", "linear"], "--detrend"),
        (vec!["--window", "hann"], "needs --segment"),
        (vec!["--segment", "8192"], "needs --window"),
        (vec!["--segment", "8192", "--window", "hann"], "--sample-rate-hz"),
    ] {
        let mut a = base.to_vec();
        a.extend(extra.iter());
        let (code, _, err) = run(&a);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(
            err.contains(needle) && err.lines().count() == 1,
            "{extra:?}: {err}"
        );
    }
    // Honoured: the window bias of the estimate is modelled, as for --data.
    let mut a = base.to_vec();
    a.extend([
        "--segment",
        "8192",
        "--window",
        "hann",
        "--sample-rate-hz",
        "8192",
        "--zoh-input",
        "--fmax-hz",
        "800",
    ]);
    let (code, _, err) = run(&a);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("PASS median relative error"), "{err}");
}
