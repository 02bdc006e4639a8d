//! Critical speeds, peaks and amplification factors refined on the exact response (issue 13,
//! case 5–6), not read off the sweep grid.
//!
//! - Friswell et al. (2010) Example 5.9.1: the lateral critical speeds in 0–200 Hz equal ROSS
//!   2.3.0's to 1e-8 relative. ROSS's values: `tools/ross_critical_speeds.py` (Brent on ROSS's
//!   dense modal analysis), committed in `tests/data/friswell_5_9_1_critical_speeds_ross.csv`.
//!   The two codes build the same 6-element Timoshenko model; their natural frequencies agree
//!   to ~7e-9, so 1e-8 is what the comparison can show.
//! - The same critical speeds from a 21-point and a 201-point sweep agree to 1e-10 (the grid only
//!   brackets the roots).
//! - API 684 amplification factor of the Fig. 10 bending critical (two-mode example rotor, open
//!   loop) from 500 and 5000 sweep points: equal to 1e-6 (grid values were 41.65 and 44.96).
//! - The undamped Friswell rotor fails the API 617 amplitude limit at the probe.
mod common;
use common::run;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::progress::NoProgress;
use hydrorotor::rotor::campbell::campbell;
use hydrorotor::rotor::critical::refined_critical_speeds;
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::{load_rotor, RotorModel};
use hydrorotor::standards::peaks::{api617_amplitude_check, refined_peaks};
use hydrorotor::system::example::default_rotor_two_mode;
use hydrorotor::system::response::{ellipse_major, unbalance_response};
use std::path::Path;

fn friswell() -> RotorModel {
    load_rotor(&Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rotor-friswell-5-9-1.toml")).unwrap()
}

fn ross_values() -> Vec<f64> {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/friswell_5_9_1_critical_speeds_ross.csv"),
    )
    .unwrap();
    let mut v: Vec<f64> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("order"))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

fn ours(n: usize) -> Vec<f64> {
    let m = friswell();
    let speeds: Vec<f64> = (0..n).map(|i| 200.0 * i as f64 / (n - 1) as f64).collect();
    let c = campbell(&m, &speeds, 10, &NoProgress).unwrap();
    let mut v: Vec<f64> = refined_critical_speeds(&c, &|s| modes_at(&m, hydrorotor::units::Hz(s)))
        .unwrap()
        .iter()
        .map(|c| c.speed_hz)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[test]
fn friswell_critical_speeds_equal_ross_to_1e8() {
    let ross = ross_values();
    let fine = ours(201);
    assert_eq!(fine.len(), ross.len(), "{fine:?} vs {ross:?}");
    for (a, b) in fine.iter().zip(&ross) {
        assert!(
            (a / b - 1.0).abs() < 1e-8,
            "{a} vs ROSS {b} (rel {:e})",
            a / b - 1.0
        );
    }
    let coarse = ours(21);
    assert_eq!(coarse.len(), fine.len());
    for (a, b) in coarse.iter().zip(&fine) {
        assert!((a / b - 1.0).abs() < 1e-10, "{a} (21 points) vs {b} (201 points)");
    }
}

#[test]
fn fig10_bending_af_is_independent_of_the_grid() {
    let ex = default_rotor_two_mode().unwrap();
    let p = ActuatorParams::paper_fig6();
    let exact = |s: f64| -> hydrorotor::Result<f64> {
        let r = unbalance_response(&ex.rotor, &p, None, &ex.runner, &[s], &NoProgress)?;
        Ok(ellipse_major(r.outputs[0][6], r.outputs[0][7]))
    };
    let af = |n: usize| {
        let speeds: Vec<f64> = (1..=n).map(|i| 250.0 * i as f64 / n as f64).collect();
        let r = unbalance_response(&ex.rotor, &p, None, &ex.runner, &speeds, &NoProgress).unwrap();
        let a: Vec<f64> = r.outputs.iter().map(|o| ellipse_major(o[6], o[7])).collect();
        let peaks = refined_peaks(&speeds, &a, &exact).unwrap();
        let bending = peaks.iter().find(|p| p.speed_hz < 120.0).expect("bending peak");
        (bending.amplification_factor().unwrap(), bending.speed_hz)
    };
    let (a500, s500) = af(500);
    let (a5000, s5000) = af(5000);
    assert!(
        (a500 / a5000 - 1.0).abs() < 1e-6,
        "AF {a500} (500) vs {a5000} (5000)"
    );
    assert!((s500 / s5000 - 1.0).abs() < 1e-9, "{s500} vs {s5000}");
}

#[test]
fn undamped_rotor_fails_the_api617_amplitude_limit() {
    let m = friswell();
    let probe = hydrorotor::rotor::unbalance::node_probe(&m, "2").unwrap();
    let speeds: Vec<f64> = (1..=400).map(|i| 0.5 * i as f64).collect();
    let r = hydrorotor::rotor::unbalance::unbalance_response(&m, &probe, &speeds, &NoProgress).unwrap();
    let a: Vec<f64> = r.iter().map(|p| p.major_m()).collect();
    let exact = |s: f64| -> hydrorotor::Result<f64> {
        Ok(hydrorotor::rotor::unbalance::unbalance_response(&m, &probe, &[s], &NoProgress)?[0].major_m())
    };
    // Operating 40–50 Hz: the second pair of criticals (41.5 and 45.9 Hz) lies inside.
    let c = api617_amplitude_check(&speeds, &a, &exact, 40.0, 50.0).unwrap();
    assert!(c.max_pp_m > c.limit_pp_m, "{c:?}");
    assert_eq!(c.limit_pp_m, 25.4e-6);
}

/// Every sweep carries a verdict: `rotor campbell` with too few modes (the 6th of Friswell 5.9.1
/// is 68 Hz at 200 Hz spin: higher modes may cross 1× unseen — 10 modes find 8 criticals, 6 find
/// 6) is flagged and `--strict` refuses it; `rotor unbalance` over 1–10 Hz, still rising towards
/// the 13.75 Hz critical, has its largest response beyond the range.
#[test]
fn sweeps_carry_verdicts_too_few_modes_and_edge_peaks_are_flagged() {
    let dir = std::env::temp_dir().join(format!("hydrorotor-sweepverdict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/rotor-friswell-5-9-1.toml");
    let out = dir.join("c.csv");
    let camp = |modes: &str, strict: bool| {
        let mut a = vec![
            "rotor",
            "campbell",
            "--model",
            model,
            "--speeds-hz",
            "0:200",
            "--speed-points",
            "21",
            "--modes",
            modes,
            "--out",
            out.to_str().unwrap(),
        ];
        if strict {
            a.push("--strict");
        }
        run(&a)
    };
    let (code, _, err) = camp("6", false);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("WARN highest tracked mode above 1×") && err.contains("raise --modes"),
        "{err}"
    );
    let (code, _, err) = camp("10", false);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("verdict on the Campbell critical speeds: all checks pass"),
        "{err}"
    );
    std::fs::remove_file(&out).unwrap();
    let (code, _, err) = camp("6", true);
    assert_eq!(code, 3, "{err}");
    assert!(!out.exists());
    let table = dir.join("u.csv");
    let unb = |range: &str, strict: bool| {
        let mut a = vec![
            "rotor",
            "unbalance",
            "--model",
            model,
            "--node",
            "2",
            "--speeds-hz",
            range,
            "--speed-points",
            "40",
            "--out",
            table.to_str().unwrap(),
        ];
        if strict {
            a.push("--strict");
        }
        run(&a)
    };
    let (code, _, err) = unb("1:10", false);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("the peak lies beyond the range") && err.contains("widen --speeds-hz"),
        "{err}"
    );
    let (code, _, err) = unb("1:30", false);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("all checks pass") && err.contains("a resonance"),
        "{err}"
    );
    std::fs::remove_file(&table).unwrap();
    let (code, _, err) = unb("1:10", true);
    assert_eq!(code, 3, "{err}");
    assert!(!table.exists());
}

/// `example-full` on its own bearings has a free housing (x_h, y_h: the actuator holds it), so
/// mode 1 sits at ~0 Hz and crosses 1× at ~0 Hz. Brent's tolerance there is set by the bracket's
/// grid end, so the verdict judges that bracket against 1e-3 of the top speed, not against the
/// tiny speed (it failed with 2e-6 "relative" before); the other crossings still relative.
#[test]
fn a_crossing_near_zero_speed_is_judged_against_the_sweep_not_its_own_speed() {
    use hydrorotor::rotor::critical::campbell_verdict;
    let m = hydrorotor::system::example::default_rotor_full().rotor;
    let speeds: Vec<f64> = (0..=100).map(|i| 6.1 * i as f64).collect();
    let c = campbell(&m, &speeds, 9, &NoProgress).unwrap();
    let crit = refined_critical_speeds(&c, &|s| modes_at(&m, hydrorotor::units::Hz(s))).unwrap();
    let low = crit
        .iter()
        .find(|r| r.speed_hz < 0.01)
        .expect("a crossing near 0 Hz");
    assert!(
        low.bracket_hz <= 1e-9 * 1e-3 * 610.0,
        "bracket {}",
        low.bracket_hz
    );
    for r in crit.iter().filter(|r| r.speed_hz > 1.0) {
        assert!(
            r.bracket_hz <= 1e-9 * r.speed_hz,
            "{} Hz: bracket {}",
            r.speed_hz,
            r.bracket_hz
        );
    }
    assert!(campbell_verdict(&c, &crit).passed());
}
