//! Issue 14's reproducers, one test per class: each bad input exits 2 with a one-line message
//! that names the flag or the file and the allowed range (or gives a correct result), within a
//! time limit, and leaves every existing output file exactly as it was.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_hydrorotor")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrorotor-robust-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .display()
        .to_string()
}

/// Run with a wall-clock limit (a hang is a failure, not a stuck test).
fn run(args: &[&str], limit_s: u64) -> Output {
    let mut child = Command::new(exe())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if t0.elapsed() > Duration::from_secs(limit_s) {
            let _ = child.kill();
            panic!("hydrorotor {args:?} ran longer than {limit_s} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Exit 2, one line on stderr that contains every `needles` entry, nothing too long.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = run(args, 60);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: expected exit 2, stderr: {err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.len() < 700, "{args:?}: message of {} bytes", err.len());
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: message lacks `{n}`: {err}");
    }
    err
}

/// A file with known content; returns its path.
fn sentinel(name: &str) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, format!("sentinel {name}\n")).unwrap();
    p
}

fn unchanged(p: &Path) {
    let name = p.file_name().unwrap().to_string_lossy().to_string();
    assert_eq!(
        std::fs::read_to_string(p).unwrap(),
        format!("sentinel {name}\n"),
        "{} was changed by a failing run",
        p.display()
    );
    // No temporary file of its own left beside it (`.NAME.tmp-PID`; other tests' runs write
    // into the same folder at the same time, so only this target's name is looked for).
    let prefix = format!(".{name}.tmp-");
    for e in std::fs::read_dir(p.parent().unwrap()).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        assert!(!n.starts_with(&prefix), "temporary file {n} left behind");
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The designed gain, made once for every test (a lock, so no test sees another's temporary
/// file in the shared folder).
fn gain_file() -> PathBuf {
    static GAIN: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    GAIN.get_or_init(|| {
        // Its own folder: the tests that look for stray temporary files in dir() must not see
        // the design's while it runs.
        let d = dir().join("gain");
        std::fs::create_dir_all(&d).unwrap();
        let g = d.join("design-gain.toml");
        let out = run(&["system", "design", "--out", &s(&g)], 120);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        g
    })
    .clone()
}

// 1. Run-up speed grid: panics and allocation failures.
#[test]
fn class01_runup_speed_grid() {
    let g = gain_file();
    let o = sentinel("c1.csv");
    for to in ["1e308", "18446744073709551616"] {
        refused(
            &[
                "system",
                "runup",
                "--gain",
                &s(&g),
                "--to-hz",
                to,
                "--duration-s",
                "0.05",
                "--out",
                &s(&o),
            ],
            &["--to-hz", "Hz"],
        );
    }
    refused(
        &[
            "system",
            "runup",
            "--gain",
            &s(&g),
            "--from-hz",
            "1e9",
            "--to-hz",
            "10",
            "--duration-s",
            "0.05",
            "--out",
            &s(&o),
        ],
        &["--from-hz", "100000"],
    );
    unchanged(&o);
}

// 2. Run-up samples: a 103 GB allocation.
#[test]
fn class02_runup_samples_per_rev() {
    let o = sentinel("c2.csv");
    refused(
        &[
            "system",
            "runup",
            "--to-hz",
            "50",
            "--duration-s",
            "0.05",
            "--samples-per-rev",
            "4294967297",
            "--out",
            &s(&o),
        ],
        &["--samples-per-rev", "10000"],
    );
    unchanged(&o);
}

// 3. Bode points: a 34 GB allocation.
#[test]
fn class03_bode_points() {
    let o = sentinel("c3.csv");
    refused(
        &["actuator", "bode", "--points", "4294967297", "--out", &s(&o)],
        &["--points", "1000000"],
    );
    unchanged(&o);
}

// 4. Bode at 1e308 Hz: unbounded phase tracking.
#[test]
fn class04_bode_huge_frequency() {
    let o = sentinel("c4.csv");
    refused(
        &["actuator", "bode", "--freqs-hz", "1e308", "--out", &s(&o)],
        &["--freqs-hz", "1e12"],
    );
    refused(
        &["actuator", "bode", "--freqs-hz", "10,inf", "--out", &s(&o)],
        &["--freqs-hz"],
    );
    unchanged(&o);
    // The largest allowed frequency still gives a finite answer.
    let out = run(&["actuator", "bode", "--freqs-hz", "1,1e12"], 60);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(!text.contains("nan") && !text.contains("inf"), "{text}");
}

// 5. A tiny nominal voltage made a clamp panic.
#[test]
fn class05_nominal_voltage() {
    let text = std::fs::read_to_string(example("paper-actuator-nonlinear.toml")).unwrap();
    let re = regex_free_replace(&text, "nominal_voltage_v", "1e-7");
    let f = dir().join("c5.toml");
    std::fs::write(&f, re).unwrap();
    let o = sentinel("c5.csv");
    refused(
        &[
            "actuator",
            "simulate",
            "--params",
            &s(&f),
            "--input",
            "step",
            "--out",
            &s(&o),
        ],
        &["c5.toml", "nominal_voltage_v", "1e-7"],
    );
    unchanged(&o);
}

/// `key = …` replaced by `key = value` on its line.
fn regex_free_replace(text: &str, key: &str, value: &str) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with(&format!("{key} "))
                || l.trim_start().starts_with(&format!("{key}="))
            {
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

// 6. FE element count: capacity overflow / 5.6 GB.
#[test]
fn class06_fe_count() {
    let text = std::fs::read_to_string(example("rotor-friswell-5-9-1.toml")).unwrap();
    assert!(text.contains("count"), "the example should use `count`");
    let o = sentinel("c6.csv");
    for (name, n) in [("c6a.toml", "9223372036854775807"), ("c6b.toml", "100000000")] {
        let f = dir().join(name);
        std::fs::write(&f, regex_free_replace(&text, "count", n)).unwrap();
        refused(
            &["rotor", "modal", "--model", &s(&f), "--speed-hz", "0"],
            &[name, "count", "100000"],
        );
        refused(
            &[
                "rotor",
                "unbalance",
                "--model",
                &s(&f),
                "--node",
                "1",
                "--speeds-hz",
                "0:10",
                "--speed-points",
                "3",
                "--out",
                &s(&o),
            ],
            &[name, "count", "100000"],
        );
    }
    unchanged(&o);
}

// 7. Hangs: a 4-billion-start fit, a 1e5 s run-up.
#[test]
fn class07_hangs() {
    let o = sentinel("c7.toml");
    let frf = dir().join("c7-frf.csv");
    std::fs::write(&frf, "freq_hz,x_re,x_im\n1,1,0\n").unwrap();
    refused(
        &[
            "identify",
            "--frf",
            &s(&frf),
            "--out",
            &s(&o),
            "--starts",
            "4294967297",
        ],
        &["--starts", "1000"],
    );
    let o2 = sentinel("c7.csv");
    refused(
        &[
            "system",
            "runup",
            "--to-hz",
            "250",
            "--duration-s",
            "1e5",
            "--out",
            &s(&o2),
        ],
        &["--duration-s", "revolutions"],
    );
    // The fuzz test's case: 4.3e9 s at 1e-300 samples/s is no samples but an integration the
    // solver cannot finish (3700 s already took its 1e7 steps, 26 s).
    refused(
        &[
            "actuator",
            "simulate",
            "--model",
            "nonlinear",
            "--input",
            "step",
            "--duration-s",
            "4294967297",
            "--sample-hz",
            "1e-300",
            "--out",
            &s(&o2),
        ],
        &["--duration-s", "at most 100 s"],
    );
    unchanged(&o);
    unchanged(&o2);
}

// 8. Silent nonsense in the membrane check.
#[test]
fn class08_membrane_nonsense() {
    let d = example("membrane-design.toml");
    refused(&["membrane", "--design", &d, "--at", "inf,1"], &["--at"]);
    refused(
        &["membrane", "--design", &d, "--at", "1e308,1e308"],
        &["--at X_M", "1e308"],
    );
    let text = std::fs::read_to_string(&d).unwrap();
    let f = dir().join("c8.toml");
    std::fs::write(&f, regex_free_replace(&text, "supply_pressure_pa", "1e308")).unwrap();
    refused(
        &["membrane", "--design", &s(&f)],
        &["c8.toml", "supply_pressure_pa", "1e9"],
    );
    let ts = dir().join("c8-ts.csv");
    std::fs::write(&ts, "t_s,x_m,p_pa\n0,0,0\n0.001,1e308,0\n").unwrap();
    let o = sentinel("c8-out.csv");
    refused(
        &["membrane", "--design", &d, "--check", &s(&ts), "--csv", &s(&o)],
        &["c8-ts.csv:3", "x_m", "1e308", "0.0417 m"],
    );
    unchanged(&o);
    // A sensible point still works and every number printed is finite.
    let out = run(&["membrane", "--design", &d, "--at", "1e-5,1e5"], 60);
    assert!(out.status.success());
    let t = String::from_utf8(out.stdout).unwrap();
    assert!(!t.contains("inf") && !t.contains("NaN"), "{t}");
}

// 9. Static correction was refused for every N (the augmented basis lost rank); now it works
// and keeps the static compliance at the bearing: J_L Q_r⁻¹ J_Lᵀ of the reduced model equals
// J_L Q⁻¹ J_Lᵀ of the full one (checked in tests/rotor_analyses.rs at 1e-9); here the CLI
// result is a valid model with the kept modes plus at most two static shapes.
#[test]
fn class09_static_correction() {
    for n in ["1", "2", "4"] {
        let o = dir().join(format!("c9-{n}.toml"));
        let out = run(
            &[
                "rotor",
                "reduce",
                "--model",
                &example("rotor-default.toml"),
                "--modes",
                n,
                "--static-correction",
                "--out",
                &s(&o),
            ],
            60,
        );
        assert!(
            out.status.success(),
            "--modes {n}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&o).unwrap();
        assert!(text.contains("static shape"), "{text}");
        // The result loads back as a rotor model.
        let m = run(&["rotor", "modal", "--model", &s(&o), "--speed-hz", "0"], 60);
        assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    }
}

// 10. Data safety: a failure replaces nothing; several outputs are all-or-nothing.
#[test]
fn class10_data_safety() {
    let g = sentinel("c10-gain.toml");
    refused(
        &[
            "system",
            "design",
            "--out",
            &s(&g),
            "--check-speeds-hz",
            "nan:10:5",
        ],
        &["--check-speeds-hz"],
    );
    unchanged(&g);
    refused(
        &[
            "system",
            "support",
            "--target",
            "5e6,2e4",
            "--target-hz",
            "50",
            "--gain-out",
            &s(&g),
            "--freqs-hz",
            "0:500:5",
        ],
        &["--freqs-hz"],
    );
    unchanged(&g);
    // Bode CSV fine, plot path impossible (its folder is a file): neither is replaced.
    let csv = sentinel("c10.csv");
    let blocker = sentinel("c10-blocker");
    let plot = blocker.join("x.svg");
    refused(
        &[
            "actuator",
            "bode",
            "--points",
            "20",
            "--out",
            &s(&csv),
            "--plot",
            &s(&plot),
        ],
        &["x.svg", "not a folder"],
    );
    unchanged(&csv);
    unchanged(&blocker);
    // A stale temporary file of a killed run (dead PID) is removed by the next run there.
    let stale = dir().join(".c10-ok.csv.tmp-4194304");
    std::fs::write(&stale, "partial").unwrap();
    let ok = dir().join("c10-ok.csv");
    let out = run(&["actuator", "bode", "--points", "20", "--out", &s(&ok)], 60);
    assert!(out.status.success());
    assert!(!stale.exists(), "stale temporary file kept");
    assert!(std::fs::read_to_string(&ok).unwrap().starts_with("freq_hz"));
}

// 10b. SIGTERM during a long run-up removes its streamed temporary file.
#[test]
fn class10_sigterm_removes_temporary_files() {
    let o = sentinel("c10-term.csv");
    let mut child = Command::new(exe())
        .args([
            "system",
            "runup",
            "--to-hz",
            "100",
            "--duration-s",
            "100",
            "--actuator-model",
            "linear",
            "--out",
            &s(&o),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let tmp = dir().join(format!(".c10-term.csv.tmp-{}", child.id()));
    let t0 = Instant::now();
    while !tmp.exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(tmp.exists(), "the run-up never started its temporary file");
    let st = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let status = child.wait().unwrap();
    assert!(!status.success());
    assert!(!tmp.exists(), "temporary file left after SIGTERM");
    unchanged(&o);
}

// 11. Messages: the user's flag, the file, short values.
#[test]
fn class11_messages() {
    let m = example("rotor-friswell-5-9-1.toml");
    refused(
        &[
            "rotor",
            "reduce",
            "--model",
            &m,
            "--modes",
            "2",
            "--ref-speed-hz=-1",
        ],
        &["--ref-speed-hz"],
    );
    let e = refused(
        &[
            "system",
            "runup",
            "--to-hz=5e-324",
            "--duration-s",
            "1",
            "--out",
            &s(&dir().join("c11.csv")),
        ],
        &["--to-hz"],
    );
    assert!(!e.contains("max_step_s"), "{e}");
    let text = std::fs::read_to_string(&m).unwrap();
    let f = dir().join("c11-bearing.toml");
    std::fs::write(&f, regex_free_replace(&text, "kyy_n_per_m", "1e308")).unwrap();
    refused(
        &["rotor", "modal", "--model", &s(&f), "--speed-hz", "0"],
        &["c11-bearing.toml", "kyy_n_per_m", "1e15"],
    );
    let long = format!("1{}", "0".repeat(308));
    let e = refused(&["actuator", "bode", "--freqs-hz", &long], &["--freqs-hz"]);
    assert!(!e.contains(&"0".repeat(30)), "{e}");
    // A CR-only file is quoted by its line, not whole.
    let cr = dir().join("c11-cr.toml");
    std::fs::write(&cr, "[actuator]\rxi_v = 0.7\r".repeat(40) + "bad = = 1\r").unwrap();
    let e = refused(&["actuator", "info", "--params", &s(&cr)], &["c11-cr.toml"]);
    assert!(e.len() < 400, "{e}");
    // A 100 000-element speed table is named by its length, not printed.
    let big: Vec<String> = (0..100_000).rev().map(|i| i.to_string()).collect();
    let spec = text.replacen(
        "kxx_n_per_m = 1e6\nkyy_n_per_m = 1e6",
        &format!(
            "speeds_hz = [{}]\nkxx_n_per_m = 1e6\nkyy_n_per_m = 1e6",
            big.join(",")
        ),
        1,
    );
    assert!(spec.len() > 100_000);
    let bf = dir().join("c11-big.toml");
    std::fs::write(&bf, spec).unwrap();
    let out = run(&["rotor", "modal", "--model", &s(&bf), "--speed-hz", "0"], 60);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.len() < 700, "message of {} bytes", err.len());
}

// 12. Limits: dense modal analysis of 2000 elements, an hour of run-up.
#[test]
fn class12_limits() {
    let text = std::fs::read_to_string(example("rotor-friswell-5-9-1.toml")).unwrap();
    let f = dir().join("c12.toml");
    // 1500 elements (f = 6004): the dense eigen-decomposition would need 6.4 GiB, refused
    // before allocation with the way out named (`--solver auto` takes the sparse path).
    std::fs::write(&f, regex_free_replace(&text, "count", "1500")).unwrap();
    refused(
        &[
            "rotor",
            "modal",
            "--model",
            &s(&f),
            "--speed-hz",
            "0",
            "--solver",
            "dense",
        ],
        &["memory", "GiB", "--solver sparse"],
    );
    // An hour at 250 Hz is within the limits (9e5 revolutions): accepted, then streamed (not
    // run here); 1e6 revolutions is the stated maximum.
    refused(
        &[
            "system",
            "runup",
            "--to-hz",
            "250",
            "--duration-s",
            "4001",
            "--out",
            &s(&dir().join("c12.csv")),
        ],
        &["--duration-s", "1e6"],
    );
}

// 13. ROSS rotor files (issue 16): a bad value in a file ROSS saved is refused in one line
// naming the file, ROSS's element and ROSS's field; a refusal leaves the outputs as they were.
#[test]
fn class13_ross_files() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ross/rotor_tapered.toml");
    let text = std::fs::read_to_string(&src).unwrap();
    let cases: [(&str, &str, &str, &[&str]); 8] = [
        (
            "L = 0.2\n",
            "L = -0.2\n",
            "c13-len.toml",
            &["ShaftElement_", "`L` = -0.2", "> 0"],
        ),
        (
            "L = 0.2\n",
            "L = nan\n",
            "c13-nan.toml",
            &["ShaftElement_", "`L` = NaN", "1e15"],
        ),
        (
            "odl = 0.05\n",
            "odl = 0.005\n",
            "c13-bore.toml",
            &["`idl` = 0.01", "`odl` = 0.005"],
        ),
        (
            "rho = 7810.0\n",
            "rho = 0.0\n",
            "c13-rho.toml",
            &["`material`", "`rho` = 0"],
        ),
        (
            "kxx = [ 20000000.0,]",
            "kxx = [ 1e308,]",
            "c13-kxx.toml",
            &["BearingElement_Bearing 0", "`kxx`[0] = 1e308"],
        ),
        (
            "kxx = [ 20000000.0,]",
            "kxx = [ \"stiff\",]",
            "c13-kstr.toml",
            &["BearingElement_Bearing 0", "`kxx`[0]", "not a number"],
        ),
        (
            "n = 2\nm = 20.0",
            "n = 12\nm = 20.0",
            "c13-disk.toml",
            &["DiskElement_Disk 0", "`n` = 12", "beyond the shaft"],
        ),
        (
            "[\"BearingElement_Bearing 1\"]",
            "[\"MagneticBearingElement_Bearing 1\"]",
            "c13-mag.toml",
            &["MagneticBearingElement_Bearing 1", "magnetic bearing"],
        ),
    ];
    let out = sentinel("c13-out.csv");
    for (from, to, name, needles) in cases {
        assert!(text.contains(from), "{name}: `{from}` not in the ROSS file");
        let f = dir().join(name);
        std::fs::write(&f, text.replacen(from, to, 1)).unwrap();
        let mut want = vec![name];
        want.extend_from_slice(needles);
        refused(&["rotor", "modal", "--model", &s(&f), "--speed-hz", "10"], &want);
        refused(
            &[
                "rotor",
                "campbell",
                "--model",
                &s(&f),
                "--speeds-hz",
                "0:50",
                "--speed-points",
                "3",
                "--out",
                &s(&out),
            ],
            &want,
        );
        unchanged(&out);
    }
    // The file itself reads, with its notes on stderr.
    let ok = run(&["rotor", "modal", "--model", &s(&src), "--speed-hz", "10"], 60);
    let err = String::from_utf8_lossy(&ok.stderr);
    assert!(ok.status.success(), "{err}");
    assert!(
        err.contains("read as a ROSS rotor (ross_version = 2.3.0)"),
        "{err}"
    );
    // --ross-out takes a .toml file, checked before any work.
    let block = sentinel("c13-block.txt");
    refused(
        &[
            "system",
            "support",
            "--points",
            "5",
            "--out",
            &s(&out),
            "--ross-out",
            &s(&block),
        ],
        &["--ross-out", ".toml"],
    );
    unchanged(&out);
    unchanged(&block);
}
