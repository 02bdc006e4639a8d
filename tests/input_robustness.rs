//! "Bad input never panics": every file reader, fed mutated versions of the committed example
//! files (lines dropped or duplicated, values replaced by negative, zero, huge, non-finite or
//! non-numeric tokens, bytes flipped), returns `Ok` or a one-line `Err` — and whatever it accepts
//! can be used downstream (derived constants, modes, stresses) without a panic or a non-finite
//! result slipping through silently.

use hydrorotor::actuator::membrane::{MembraneDesign, StressChecker};
use hydrorotor::actuator::nonlinear::SimFile;
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::io::state_space_file::StateSpaceFile;
use hydrorotor::rotor::modal::modes_at;
use hydrorotor::rotor::rotor_from_toml_str;
use hydrorotor::system::control::StaticGain;
use proptest::prelude::*;

fn example(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

const TOKENS: [&str; 14] = [
    "-1.0", "0.0", "1e308", "-1e-300", "nan", "inf", "-inf", "\"text\"", "[]", "[1, 2]", "true", "", "{",
    "0.4999",
];

/// One edit of a text: 0 drop a line, 1 duplicate a line, 2 replace the value after `=` (or
/// the line) with a token, 3 flip one byte to an ASCII character.
fn mutate(text: &str, edits: &[(u8, usize, usize)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for &(kind, at, tok) in edits {
        if lines.is_empty() {
            break;
        }
        let i = at % lines.len();
        match kind % 4 {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => {
                let t = TOKENS[tok % TOKENS.len()];
                lines[i] = match lines[i].split_once('=') {
                    Some((k, _)) => format!("{k}= {t}"),
                    None => t.to_string(),
                };
            }
            _ => {
                let mut b = lines[i].clone().into_bytes();
                if !b.is_empty() {
                    let j = tok % b.len();
                    b[j] = b"-=[]{}\".,0e9x#\n"[at % 15];
                }
                lines[i] = String::from_utf8_lossy(&b).into_owned();
            }
        }
    }
    lines.join("\n") + "\n"
}

fn edits() -> impl Strategy<Value = Vec<(u8, usize, usize)>> {
    prop::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..4)
}

fn one_line(e: &hydrorotor::Error) {
    let s = e.to_string();
    assert!(!s.is_empty());
    assert!(!s.contains('\n'), "not one line: {s}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn actuator_files(e in edits()) {
        let text = mutate(&example("paper-actuator-nonlinear.toml"), &e);
        match SimFile::from_toml_str(&text, "m.toml") {
            Ok(f) => {
                // Accepted parameters are physical: every derived constant is finite.
                let d = f.actuator.derived();
                for v in [d.b_n_per_v, d.c_k_s, d.d_l_ns_per_m, d.cutoff_hz, d.f_beta_hz] {
                    prop_assert!(v.is_finite(), "{:?}", d);
                }
            }
            Err(err) => one_line(&err),
        }
        if let Err(err) = ActuatorParams::from_toml_str(&text, "m.toml") {
            one_line(&err);
        }
    }

    #[test]
    fn rotor_files(e in edits()) {
        let text = mutate(&example("rotor-friswell-5-9-1.toml"), &e);
        match rotor_from_toml_str(&text, "r.toml") {
            Ok(model) => {
                if let Ok(modes) = modes_at(&model, hydrorotor::units::RadPerS(100.0)) {
                    for m in modes {
                        prop_assert!(m.freq_hz.is_finite() && m.damping_ratio.is_finite());
                    }
                }
            }
            Err(err) => one_line(&err),
        }
    }

    #[test]
    fn membrane_designs(e in edits()) {
        let text = mutate(&example("membrane-design.toml"), &e);
        match MembraneDesign::from_toml_str(&text, "d.toml") {
            Ok(d) => {
                if let Ok(derived) = d.derive() {
                    prop_assert!(derived.axis.a_star_m2.is_finite() && derived.axis.k_star_m5_per_n > 0.0);
                    if let Ok(ch) = StressChecker::new(&d, &derived) {
                        let (r, _) = ch.eval(0.0, 1e-5, 1e5);
                        prop_assert!(!r.safety_factor.is_nan());
                    }
                }
            }
            Err(err) => one_line(&err),
        }
    }

    #[test]
    fn gain_and_state_space_files(e in edits()) {
        let gain = "gain = [[-928.5, 0.0, -8.0, 0.0, 7.35e-7, 0.0], [0.0, -928.5, 0.0, -8.0, 0.0, 7.35e-7]]\n";
        if let Err(err) = StaticGain::from_toml_str(&mutate(gain, &e), "k.toml") {
            one_line(&err);
        }
        let sys = hydrorotor::actuator::actuator_state_space(
            &ActuatorParams::paper_fig6(),
            hydrorotor::actuator::ModelKind::Full,
        )
        .unwrap();
        let json = StateSpaceFile::continuous(&sys, "a").to_json_string().unwrap();
        match StateSpaceFile::from_json_str(&mutate(&json, &e), "s.json") {
            Ok(f) => {
                if let Err(err) = f.to_model("s.json") {
                    one_line(&err);
                }
            }
            Err(err) => one_line(&err),
        }
    }

    #[test]
    fn csv_tables(e in edits()) {
        let mut csv = String::from("t_s,x_m,p_pa\n");
        for k in 0..20 {
            csv.push_str(&format!("{},{},{}\n", k as f64 * 1e-3, 1e-5 * k as f64, 1e4 * k as f64));
        }
        match hydrorotor::io::csv_table::parse_csv_columns(&mutate(&csv, &e), "c.csv", &["t_s", "x_m", "p_pa"]) {
            Ok(cols) => prop_assert!(cols.iter().all(|c| c.len() == cols[0].len())),
            Err(err) => one_line(&err),
        }
    }
}
