//! The HTML reports: `paper --out DIR` writes `DIR/report.html`, `report --rotor R` the design
//! review. Each page must be self-contained (no address, no external file), well formed, hold
//! every section and figure, and print the library's own numbers.

mod common;
use common::run;
use std::path::PathBuf;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-report-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// HTML elements that have no end tag.
const VOID: [&str; 14] = [
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr",
    "param",
];

/// Check that `html` is well formed in the XML sense the reports promise: every non-void
/// element closed in order, attribute values quoted, `&` only in character references, no `<`
/// in text. Returns the number of elements per name.
fn check_well_formed(html: &str) -> std::collections::HashMap<String, usize> {
    let b = html.as_bytes();
    let mut stack: Vec<String> = Vec::new();
    let mut count = std::collections::HashMap::new();
    let mut i = 0;
    let line = |i: usize| html[..i].matches('\n').count() + 1;
    while i < b.len() {
        match b[i] {
            b'<' => {
                if html[i..].starts_with("<!--") {
                    i += html[i..].find("-->").expect("unclosed comment") + 3;
                    continue;
                }
                if html[i..].starts_with("<!DOCTYPE") {
                    i += html[i..].find('>').unwrap() + 1;
                    continue;
                }
                // Scan to the closing `>` outside quotes.
                let mut j = i + 1;
                let mut quote: Option<u8> = None;
                while j < b.len() {
                    match (quote, b[j]) {
                        (None, b'"') | (None, b'\'') => quote = Some(b[j]),
                        (Some(q), c) if c == q => quote = None,
                        (None, b'<') => panic!("`<` inside a tag at line {}", line(i)),
                        (None, b'>') => break,
                        _ => {}
                    }
                    j += 1;
                }
                assert!(j < b.len(), "unclosed tag at line {}", line(i));
                let tag = &html[i + 1..j];
                let closing = tag.starts_with('/');
                let self_closing = tag.ends_with('/');
                let name: String = tag
                    .trim_start_matches('/')
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                    .collect::<String>()
                    .to_ascii_lowercase();
                assert!(!name.is_empty(), "bad tag `<{tag}>` at line {}", line(i));
                if closing {
                    let open = stack
                        .pop()
                        .unwrap_or_else(|| panic!("`</{name}>` without opening at line {}", line(i)));
                    assert_eq!(open, name, "`</{name}>` closes `<{open}>` at line {}", line(i));
                } else {
                    *count.entry(name.clone()).or_insert(0) += 1;
                    // Attributes: name="value" pairs (or bare names).
                    let attrs = tag[name.len()..].trim_end_matches('/');
                    let mut k = 0;
                    let ab = attrs.as_bytes();
                    while k < ab.len() {
                        if ab[k].is_ascii_whitespace() {
                            k += 1;
                            continue;
                        }
                        let start = k;
                        while k < ab.len() && ab[k] != b'=' && !ab[k].is_ascii_whitespace() {
                            k += 1;
                        }
                        assert!(k > start, "bad attribute in `<{tag}>`");
                        if k < ab.len() && ab[k] == b'=' {
                            k += 1;
                            let q = ab[k];
                            assert!(
                                q == b'"' || q == b'\'',
                                "unquoted attribute in `<{tag}>` at line {}",
                                line(i)
                            );
                            k += 1;
                            while ab[k] != q {
                                k += 1;
                            }
                            k += 1;
                        }
                    }
                    if !self_closing && !VOID.contains(&name.as_str()) {
                        stack.push(name.clone());
                    }
                    // Raw text elements.
                    if name == "style" || name == "script" {
                        let end = format!("</{name}>");
                        let e = html[j..].find(&end).expect("unclosed style");
                        i = j + e;
                        continue;
                    }
                }
                i = j + 1;
            }
            b'&' => {
                let rest = &html[i + 1..];
                let end = rest.find(';').expect("`&` without `;`");
                let ent = &rest[..end];
                let ok = (ent.starts_with('#') && ent[1..].chars().all(|c| c.is_ascii_digit()) && end > 1)
                    || (!ent.is_empty() && ent.chars().all(|c| c.is_ascii_alphanumeric()));
                assert!(ok, "bare `&` at line {}: `&{ent};`", line(i));
                i += end + 2;
            }
            _ => i += 1,
        }
    }
    assert!(stack.is_empty(), "unclosed elements at the end: {stack:?}");
    count
}

/// No address, no external file, no script: the page opens the same anywhere.
fn check_self_contained(html: &str) {
    for needle in [
        "http://", "https://", "src=", "<link", "<script", "url(", "@import", "<img", "<iframe",
    ] {
        assert!(!html.contains(needle), "page contains `{needle}`");
    }
}

#[test]
fn checker_finds_broken_html() {
    let ok = "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><style>a>b{}</style></head><body><p a=\"x>y\">1 &amp; 2</p><svg><g/></svg></body></html>";
    check_well_formed(ok);
    for bad in [
        "<p><div></p></div>",
        "<p>a & b</p>",
        "<p>",
        "<p x=1>a</p>",
        "</p>",
    ] {
        assert!(
            std::panic::catch_unwind(|| check_well_formed(bad)).is_err(),
            "accepted `{bad}`"
        );
    }
}

#[test]
fn paper_report_is_one_self_contained_page_with_the_summary_numbers() {
    let d = tmpdir("paper");
    let (code, _, err) = run(&["paper", "--out", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    check_self_contained(&html);
    let n = check_well_formed(&html);
    // Fig. 7, Fig. 8, Fig. 10: one inline SVG each.
    assert_eq!(n.get("svg"), Some(&3), "{n:?}");
    for id in ["summary", "fig7", "fig8", "fig10"] {
        assert!(
            html.contains(&format!("<h2 id=\"{id}\">")),
            "section {id} missing"
        );
    }
    // The figures are the files written beside the page.
    for f in ["fig7.svg", "fig8.svg", "fig10.svg"] {
        let svg = std::fs::read_to_string(d.join(f)).unwrap();
        let body = svg.split_once('>').unwrap().1;
        assert!(html.contains(body), "{f} not inline as written");
    }
    // Numbers: the library's own (Fig. 7 derived constants), as printed in summary.md.
    let p = hydrorotor::actuator::ActuatorParams::paper_fig6();
    let dv = p.derived();
    for v in [dv.cutoff_hz, dv.f_beta_hz, dv.f_alpha_hz] {
        let s = format!("{v:.4} Hz");
        assert!(html.contains(&s), "page lacks {s}");
    }
    // Every table row of summary.md is on the page (escaped the same way).
    let summary = std::fs::read_to_string(d.join("summary.md")).unwrap();
    let rows = summary
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| quantity"))
        .count();
    let html_rows = html.matches("<tr>").count();
    assert!(
        html_rows >= rows,
        "{html_rows} HTML rows for {rows} Markdown rows"
    );
    // Readings: the 287 Hz disagreement is called out with both numbers.
    assert!(html.contains("Does not agree."));
    let s = format!("paper 287 Hz, computed {:.4} Hz", dv.f_alpha_hz);
    assert!(html.contains(&s), "ω_α reading missing: {s}");
    assert!(html.contains("Reading (two-mode model):"));
}

/// `n` equally spaced speeds from `a` to `b` (the report's grid).
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect()
}

#[test]
fn rotor_report_of_a_ross_rotor_alone_states_the_campbell_critical_speeds() {
    let d = tmpdir("rotor");
    let out = d.join("r.html");
    let rotor = format!(
        "{}/tests/data/ross/rotor_example.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let (code, _, err) = run(&[
        "report",
        "--rotor",
        &rotor,
        "--speeds-hz",
        "0:160",
        "--campbell-points",
        "33",
        "--speed-points",
        "81",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    check_self_contained(&html);
    let n = check_well_formed(&html);
    // Geometry drawing, Campbell diagram, unbalance response.
    assert_eq!(n.get("svg"), Some(&3), "{n:?}");
    for id in ["geometry", "campbell", "modes", "unbalance"] {
        assert!(
            html.contains(&format!("<h2 id=\"{id}\">")),
            "section {id} missing"
        );
    }
    for id in ["coupled", "margins", "demand"] {
        assert!(
            !html.contains(&format!("<h2 id=\"{id}\">")),
            "section {id} without an actuator"
        );
    }
    assert!(
        html.contains("No actuator given"),
        "open-loop-only statement missing"
    );
    assert!(html.contains("No operating speed range given"));
    // The critical speeds printed are the library's Campbell result, refined.
    use hydrorotor::rotor::{campbell::campbell, critical::refined_critical_speeds, modal::modes_at};
    let model = hydrorotor::rotor::load_rotor(std::path::Path::new(&rotor)).unwrap();
    let tracked = 6 + hydrorotor::report::rotor::SPARE_TRACKS;
    let c = campbell(
        &model,
        &linspace(0.0, 160.0, 33),
        tracked,
        &hydrorotor::progress::NoProgress,
    )
    .unwrap();
    let crit = refined_critical_speeds(&c, &|s| modes_at(&model, hydrorotor::units::Hz(s))).unwrap();
    assert!(!crit.is_empty());
    for cs in &crit {
        let s = format!("{:.6} Hz", cs.speed_hz);
        assert!(html.contains(&s), "critical speed {s} not on the page");
    }
    // The first mode at standstill, as `rotor modal` gives it.
    let m0 = &modes_at(&model, hydrorotor::units::Hz(0.0)).unwrap()[0];
    assert!(html.contains(&format!("{:.4} Hz", m0.freq_hz)));
    // No unbalance in a ROSS file: the ISO 21940 default is said.
    assert!(html.contains("ISO 21940"));
}

#[test]
fn rotor_report_with_actuator_and_gain_has_closed_loop_margins_and_demand() {
    use hydrorotor::system::control::{design_output_feedback, DesignWeights};
    let d = tmpdir("rotor-gain");
    let ex = hydrorotor::system::example::default_rotor_two_mode().unwrap();
    let p = hydrorotor::actuator::ActuatorParams::paper_fig6();
    let g = design_output_feedback(&ex.rotor, &p, 100.0, &DesignWeights::default(), None).unwrap();
    let gain = d.join("gain.toml");
    std::fs::write(&gain, g.to_toml_string().unwrap()).unwrap();
    let rotor = format!("{}/examples/rotor-default.toml", env!("CARGO_MANIFEST_DIR"));
    let out = d.join("r.html");
    let (code, _, err) = run(&[
        "report",
        "--rotor",
        &rotor,
        "--actuator",
        "fig6",
        "--gain",
        gain.to_str().unwrap(),
        "--operating-hz",
        "80:120",
        "--speeds-hz",
        "0:160",
        "--campbell-points",
        "31",
        "--speed-points",
        "101",
        "--margin-points",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    check_self_contained(&html);
    let n = check_well_formed(&html);
    // Matrix form: no drawing; Campbell, unbalance, coupled response, margins, demand.
    assert_eq!(n.get("svg"), Some(&5), "{n:?}");
    for id in [
        "geometry",
        "campbell",
        "modes",
        "unbalance",
        "coupled",
        "stability",
        "margins",
        "demand",
    ] {
        assert!(
            html.contains(&format!("<h2 id=\"{id}\">")),
            "section {id} missing"
        );
    }
    assert!(html.contains("Matrix form"));
    assert!(html.contains("Closed loop, node"));
    assert!(html.contains("API 617"));
    // The closed-loop margin at the first margin speed, as `system margins` computes it.
    use hydrorotor::system::margins::{loop_margins, MarginGrid};
    let model = hydrorotor::rotor::load_rotor(std::path::Path::new(&rotor)).unwrap();
    // Margin speeds: 4 from 160/4 to 160 Hz.
    let first = 40.0;
    let m = loop_margins(&model, &p, &g.gain, first, &MarginGrid::default()).unwrap();
    let s = format!(
        "{:.3} at {:.1} Hz",
        m.mimo_disk_margin.value, m.mimo_disk_margin.freq_hz
    );
    assert!(html.contains(&s), "MIMO disk margin {s} not on the page");
}

#[test]
fn rotor_report_with_a_dynamic_controller_closes_its_loop() {
    // An LQG controller file (`system design-lqg`) in place of a gain: the page names it, has
    // the closed-loop sections, and its margin at the first margin speed is the library's for
    // the same controller (loop_margins_with).
    use hydrorotor::system::control::DesignWeights;
    use hydrorotor::system::controller::Controller;
    let d = tmpdir("rotor-lqg");
    let p = hydrorotor::actuator::ActuatorParams::paper_fig6();
    let rotor = format!("{}/examples/rotor-default.toml", env!("CARGO_MANIFEST_DIR"));
    let model = hydrorotor::rotor::load_rotor(std::path::Path::new(&rotor)).unwrap();
    let k = hydrorotor::system::dynamic::design_lqg(
        &model,
        &p,
        100.0,
        &DesignWeights::default(),
        hydrorotor::system::dynamic::DEFAULT_NOISE_RATIO,
    )
    .unwrap();
    let file = d.join("lqg.json");
    std::fs::write(&file, k.to_file("test").to_json_string().unwrap()).unwrap();
    let out = d.join("r.html");
    let (code, _, err) = run(&[
        "report",
        "--rotor",
        &rotor,
        "--actuator",
        "fig6",
        "--controller",
        file.to_str().unwrap(),
        "--speeds-hz",
        "0:160",
        "--campbell-points",
        "31",
        "--speed-points",
        "101",
        "--margin-points",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    check_self_contained(&html);
    let n = check_well_formed(&html);
    assert_eq!(n.get("svg"), Some(&5), "{n:?}");
    assert!(html.contains(&format!("dynamic controller with {} states", k.n_states())));
    assert!(html.contains("Closed loop, node"));
    let ctl = Controller::Dynamic(Box::new(k));
    let m =
        hydrorotor::system::margins::loop_margins_with(&model, &p, &ctl, 40.0, &Default::default()).unwrap();
    let s = format!(
        "{:.3} at {:.1} Hz",
        m.mimo_disk_margin.value, m.mimo_disk_margin.freq_hz
    );
    assert!(html.contains(&s), "MIMO disk margin {s} not on the page");
}

#[test]
fn names_are_escaped_and_bad_input_leaves_the_report_untouched() {
    let d = tmpdir("bad");
    let src = format!(
        "{}/tests/data/ross/rotor_tapered.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let odd = d.join("a&b<c>.toml");
    std::fs::copy(&src, &odd).unwrap();
    let out = d.join("r.html");
    let (code, _, err) = run(&[
        "report",
        "--rotor",
        odd.to_str().unwrap(),
        "--campbell-points",
        "9",
        "--speed-points",
        "31",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    check_well_formed(&html);
    assert!(html.contains("a&amp;b&lt;c&gt;.toml"));
    assert!(!html.contains("a&b<c>"));

    // An existing report stays as it was on every bad input.
    std::fs::write(&out, "OLD").unwrap();
    let bad_rotor = d.join("bad.toml");
    let text = std::fs::read_to_string(&src).unwrap();
    let bad = text.replacen("rho = ", "rho = -", 1);
    assert_ne!(bad, text);
    std::fs::write(&bad_rotor, bad).unwrap();
    let o = out.to_str().unwrap();
    let b = bad_rotor.to_str().unwrap();
    let missing = d.join("missing.toml");
    let m = missing.to_str().unwrap();
    for (args, needle) in [
        (vec!["report", "--rotor", b, "--out", o], "bad.toml"),
        (vec!["report", "--rotor", m, "--out", o], "missing.toml"),
        (
            vec!["report", "--rotor", &src, "--operating-hz", "120:80", "--out", o],
            "--operating-hz",
        ),
        (
            vec!["report", "--rotor", &src, "--speeds-hz", "0:-5", "--out", o],
            "--speeds-hz",
        ),
        (
            vec!["report", "--rotor", &src, "--actuator", m, "--out", o],
            "missing.toml",
        ),
        (
            vec![
                "report",
                "--rotor",
                &src,
                "--out",
                d.join("r.pdf").to_str().unwrap(),
            ],
            "--out",
        ),
        (
            vec!["report", "--rotor", &src, "--modes", "0", "--out", o],
            "--modes",
        ),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "OLD",
            "{args:?} touched the report"
        );
    }
}
