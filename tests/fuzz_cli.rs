//! Seeded fuzz test of the CLI: a few thousand runs over every command that reads a file or a
//! number, with mutated TOML and CSV inputs (numbers replaced by NaN/inf/huge/negative/tiny
//! values, lines dropped or doubled, truncated, binary bytes, CR-only line ends) and extreme flag
//! values. A run fails the test when it
//! - panics or dies of a signal (exit 101, SIGABRT from an allocation, …),
//! - runs longer than the per-run limit (a hang),
//! - exits 0 with a non-finite number (`inf`) in its output,
//! - exits non-zero and has changed an existing output file or left a `.NAME.tmp-PID` file,
//! - exits 2 with a message that is not one line.
//!
//! The source of randomness is the project's one seeded PRNG (`hydrorotor::rng`), so a failure
//! is reproduced by its run number. `HYDROROTOR_FUZZ_RUNS` sets the number of runs (default
//! 2000), `HYDROROTOR_FUZZ_SEED` the seed (default 14). The counts (runs, exits by code, longest
//! run) are printed at the end (`cargo test --release --test fuzz_cli -- --nocapture`).

use hydrorotor::rng::Xoshiro256;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const PER_RUN_LIMIT: Duration = Duration::from_secs(30);

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_hydrorotor")
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples").join(name)
}

/// Values that broke the CLI before (issue 14) and their neighbours.
const EXTREMES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "0",
    "-0",
    "-1",
    "5e-324",
    "1e-300",
    "1e-7",
    "18446744073709551616",
    "4294967297",
    "9223372036854775807",
    "100000000",
    "1e9",
    "1e5",
    "3",
    "x",
    "",
];

struct Rng(Xoshiro256);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        (self.0.next_u64() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
    fn chance(&mut self, p: f64) -> bool {
        self.0.uniform() < p
    }
}

/// Positions of the numbers in `text` (byte ranges of `[-+0-9.eE]` runs containing a digit).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let start = i;
        while i < b.len() && (b[i].is_ascii_digit() || b"+-.eE_".contains(&b[i])) {
            i += 1;
        }
        if i > start && b[start..i].iter().any(u8::is_ascii_digit) {
            // Not part of a word (a key like k_xx_n_m or a name like rotor2).
            let before_ok = start == 0 || !(b[start - 1].is_ascii_alphanumeric() || b[start - 1] == b'_');
            if before_ok {
                out.push((start, i));
            }
        }
        if i == start {
            i += 1;
        }
    }
    out
}

/// One mutation of a text input.
fn mutate(text: &str, rng: &mut Rng) -> Vec<u8> {
    let lines: Vec<&str> = text.split('\n').collect();
    match rng.below(8) {
        0..=2 => {
            // Replace one to three numbers by extreme values.
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.as_bytes().to_vec();
            }
            let mut picks: Vec<(usize, usize)> = (0..1 + rng.below(3)).map(|_| *rng.pick(&spans)).collect();
            picks.sort();
            picks.dedup();
            let mut out = String::new();
            let mut last = 0;
            for (a, b) in picks {
                if a < last {
                    continue;
                }
                out.push_str(&text[last..a]);
                out.push_str(rng.pick::<&str>(EXTREMES));
                last = b;
            }
            out.push_str(&text[last..]);
            out.into_bytes()
        }
        3 => {
            // Drop a line.
            let k = rng.below(lines.len());
            lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
                .into_bytes()
        }
        4 => {
            // Duplicate a line.
            let k = rng.below(lines.len());
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n").into_bytes()
        }
        5 => {
            // Truncate.
            let n = rng.below(text.len().max(1));
            text.as_bytes()[..n].to_vec()
        }
        6 => {
            // Binary bytes somewhere.
            let mut b = text.as_bytes().to_vec();
            let at = rng.below(b.len().max(1));
            let junk: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.0.next_u64() as u8).collect();
            b.splice(at..at, junk);
            b
        }
        _ => {
            // CR-only line ends, or a huge repeated value.
            if rng.chance(0.5) {
                text.replace('\n', "\r").into_bytes()
            } else {
                let spans = number_spans(text);
                if spans.is_empty() {
                    return text.as_bytes().to_vec();
                }
                let (a, b) = *rng.pick(&spans);
                format!("{}{}{}", &text[..a], "9".repeat(400), &text[b..]).into_bytes()
            }
        }
    }
}

/// The inputs every command template can use, generated once.
struct Inputs {
    dir: PathBuf,
    texts: BTreeMap<&'static str, String>,
}

fn prepare() -> Inputs {
    let dir = std::env::temp_dir().join(format!("hydrorotor-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&str]| {
        let o = Command::new(exe()).args(args).output().unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let p = |n: &str| dir.join(n).display().to_string();
    run(&[
        "actuator",
        "simulate",
        "--input",
        "noise",
        "--model",
        "linear",
        "--duration-s",
        "0.3",
        "--out",
        &p("sim.csv"),
    ]);
    run(&[
        "identify",
        "--data",
        &p("sim.csv"),
        "--starts",
        "1",
        "--out",
        &p("fit.toml"),
        "--frf-out",
        &p("frf.csv"),
    ]);
    run(&[
        "system",
        "design",
        "--out",
        &p("gain.toml"),
        "--check-speeds-hz",
        "10:20",
        "--check-speed-points",
        "2",
    ]);
    run(&[
        "system",
        "design-lqg",
        "--out",
        &p("lqg.json"),
        "--check-speeds-hz",
        "10:20",
        "--check-speed-points",
        "2",
    ]);
    run(&[
        "system",
        "design",
        "--speeds-hz",
        "10:100",
        "--speed-points",
        "5",
        "--schedule-points-hz",
        "30,80",
        "--check-speeds-hz",
        "10:20",
        "--check-speed-points",
        "2",
        "--out",
        &p("schedule.toml"),
    ]);
    let mut texts = BTreeMap::new();
    for (key, path) in [
        ("actuator", example("paper-actuator.toml")),
        ("nonlinear", example("paper-actuator-nonlinear.toml")),
        ("membrane", example("membrane-design.toml")),
        ("rotor_matrix", example("rotor-default.toml")),
        ("rotor_fe", example("rotor-friswell-5-9-1.toml")),
        ("rotor_ross", example("ross-rotor-damped.toml")),
        ("sim_csv", dir.join("sim.csv")),
        ("frf_csv", dir.join("frf.csv")),
        ("gain", dir.join("gain.toml")),
        ("lqg", dir.join("lqg.json")),
        ("schedule", dir.join("schedule.toml")),
    ] {
        let mut t = std::fs::read_to_string(&path).unwrap();
        if key == "sim_csv" {
            // Keep the time series short: the fuzz is about parsing and ranges, not length.
            t = t.lines().take(400).collect::<Vec<_>>().join("\n") + "\n";
        }
        texts.insert(key, t);
    }
    Inputs { dir, texts }
}

/// A command line with `{IN:key}` (a possibly mutated input file), `{OUT:name}` (an output
/// that exists beforehand with known content) and `{X}` (an extreme or ordinary value).
const TEMPLATES: &[&str] = &[
    "actuator info --params {IN:actuator}",
    "actuator bode --params {IN:actuator} --points {N:20} --fmin-hz {X:1} --fmax-hz {X:500} --out {OUT:a.csv} --plot {OUT:a.svg}",
    "actuator bode --freqs-hz {X:1},{X:10},{X:100} --out {OUT:a.csv}",
    "actuator ss --params {IN:actuator} --sample-rate-hz {X:1000} --out {OUT:a.json}",
    "actuator simulate --params {IN:nonlinear} --input step --duration-s {X:0.02} --sample-hz {X:2000} --out {OUT:s.csv} --report {OUT:s.json}",
    "actuator simulate --params {IN:actuator} --model linear --input sine --freq-hz {X:50} --amplitude-v {X:1} --duration-s 0.02 --out {OUT:s.csv} --plot {OUT:s.svg}",
    "membrane --design {IN:membrane} --out {OUT:m.toml}",
    "membrane --design {IN:membrane} --at {X:1e-5},{X:1e5}",
    "membrane --design {IN:membrane} --check {IN:sim_csv} --csv {OUT:m.csv}",
    "rotor modal --model {IN:rotor_matrix} --speed-hz {X:50} --modes {N:8}",
    "rotor modal --model {IN:rotor_fe} --speed-hz {X:50} --json",
    "rotor campbell --model {IN:rotor_fe} --speeds-hz 0:{X:100} --speed-points {N:3} --out {OUT:r.csv}",
    "rotor unbalance --model {IN:rotor_fe} --node {N:2} --speeds-hz 1:{X:100} --speed-points {N:5} --out {OUT:r.csv} --plot {OUT:r.svg}",
    "rotor modal --model {IN:rotor_ross} --speed-hz {X:50} --modes {N:8}",
    "rotor campbell --model {IN:rotor_ross} --speeds-hz 0:{X:100} --speed-points {N:3} --out {OUT:r.csv}",
    "rotor reduce --model {IN:rotor_matrix} --modes {N:2} --ref-speed-hz {X:0} --static-correction --out {OUT:r.toml}",
    "identify --frf {IN:frf_csv} --starts {N:1} --out {OUT:i.toml} --report {OUT:i.json}",
    "identify --data {IN:sim_csv} --starts 1 --out {OUT:i.toml} --frf-out {OUT:i.csv}",
    "system modal --speed-hz {X:100} --gain {IN:gain} --out {OUT:y.csv}",
    "system unbalance --gain {IN:gain} --speeds-hz 1:{X:200} --speed-points {N:5} --node 2 --out {OUT:y.csv}",
    "system stability --gain {IN:gain} --speeds-hz 1:{X:200} --speed-points {N:4} --out {OUT:y.csv} --modes-out {OUT:y2.csv}",
    "system runup --gain {IN:gain} --from-hz {X:0} --to-hz {X:20} --duration-s {X:0.02} --samples-per-rev {N:8} --actuator-model linear --out {OUT:y.csv}",
    "system export --gain {IN:gain} --sample-rate-hz {X:1000} --out {OUT:y.json}",
    "system ss --speed-hz {X:100} --gain {IN:gain} --out {OUT:y.json}",
    "system support --gain {IN:gain} --freqs-hz 1:{X:500} --points {N:5} --out {OUT:y.csv}",
    "system margins --gain {IN:gain} --speed-hz {X:100} --points {N:50}",
    "system design-lqg --speed-hz {X:100} --noise-ratio {X:0.01} --check-speeds-hz 10:{X:20} --check-speed-points {N:2} --out {OUT:y.json}",
    "system export --controller {IN:lqg} --sample-rate-hz {X:1000} --out {OUT:y.json}",
    "system modal --speed-hz {X:100} --controller {IN:lqg} --out {OUT:y.csv}",
    "system modal --speed-hz {X:100} --controller {IN:schedule} --out {OUT:y.csv}",
    "system unbalance --controller {IN:schedule} --speeds-hz 1:{X:200} --speed-points {N:5} --node 2 --out {OUT:y.csv}",
    "system unbalance --controller {IN:lqg} --speeds-hz 1:{X:200} --speed-points {N:5} --node 2 --out {OUT:y.csv}",
    "system runup --controller {IN:lqg} --from-hz {X:0} --to-hz {X:20} --duration-s {X:0.02} --samples-per-rev {N:8} --actuator-model linear --out {OUT:y.csv}",
    "system runup --controller {IN:schedule} --from-hz {X:0} --to-hz {X:20} --duration-s {X:0.02} --samples-per-rev {N:8} --out {OUT:y.csv}",
    "system support --controller {IN:schedule} --speed-hz {X:100} --freqs-hz 1:{X:500} --points {N:5} --out {OUT:y.csv}",
    "system support --controller {IN:lqg} --freqs-hz 1:{X:500} --points {N:5} --out {OUT:y.csv}",
    "system margins --controller {IN:lqg} --speed-hz {X:100} --points {N:50}",
    "system export --gain {IN:schedule} --sample-rate-hz {X:1000} --out {OUT:y.toml} --c-prefix sched",
    "system design --speeds-hz 10:{X:100} --speed-points {N:4} --margin-speeds {N:2} --schedule-points-hz {X:30},{X:80} --schedule-design windows --check-speeds-hz 10:{X:20} --check-speed-points {N:2} --out {OUT:y.toml}",
    "system design --speeds-hz 10:{X:100} --speed-points {N:3} --margin-speeds {N:2} --controller-states {N:2} --dynamic-goal worst --check-speeds-hz 10:{X:20} --check-speed-points {N:2} --out {OUT:y.json}",
];

#[derive(Default)]
struct Tally {
    runs: usize,
    by_code: BTreeMap<String, usize>,
    max_time: Duration,
    max_cmd: String,
    failures: Vec<String>,
}

fn one_run(k: usize, rng: &mut Rng, inputs: &Inputs, tally: &Mutex<Tally>) {
    let wd = inputs.dir.join(format!("run{}", k % 4096));
    let _ = std::fs::remove_dir_all(&wd);
    std::fs::create_dir_all(&wd).unwrap();
    let template = *rng.pick(TEMPLATES);
    let mut outputs = Vec::new();
    let mut args = Vec::new();
    for word in template.split(' ') {
        let mut w = String::new();
        let mut rest = word;
        while let Some(i) = rest.find('{') {
            w.push_str(&rest[..i]);
            let j = rest[i..].find('}').unwrap() + i;
            let slot = &rest[i + 1..j];
            let (kind, arg) = slot.split_once(':').unwrap();
            match kind {
                "IN" => {
                    let text = &inputs.texts[arg];
                    let bytes = if rng.chance(0.7) {
                        mutate(text, rng)
                    } else {
                        text.as_bytes().to_vec()
                    };
                    let ext = if arg.ends_with("csv") { "csv" } else { "toml" };
                    let p = wd.join(format!("{arg}.{ext}"));
                    std::fs::write(&p, bytes).unwrap();
                    w.push_str(&p.display().to_string());
                }
                "OUT" => {
                    let p = wd.join(arg);
                    std::fs::write(&p, format!("sentinel {arg}\n")).unwrap();
                    outputs.push(p.clone());
                    w.push_str(&p.display().to_string());
                }
                "X" => w.push_str(if rng.chance(0.35) {
                    rng.pick::<&str>(EXTREMES)
                } else {
                    arg
                }),
                "N" => w.push_str(if rng.chance(0.25) {
                    rng.pick::<&str>(EXTREMES)
                } else {
                    arg
                }),
                _ => unreachable!(),
            }
            rest = &rest[j + 1..];
        }
        w.push_str(rest);
        args.push(w);
    }
    // An `=` form so that values starting with `-` are taken as values.
    let mut argv: Vec<String> = Vec::new();
    let mut i = 0;
    while i < args.len() {
        if args[i].starts_with("--") && i + 1 < args.len() && !args[i + 1].starts_with("--") {
            argv.push(format!("{}={}", args[i], args[i + 1]));
            i += 2;
        } else {
            argv.push(args[i].clone());
            i += 1;
        }
    }
    let t0 = Instant::now();
    let mut child = Command::new(exe())
        .args(&argv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read the pipes in threads so a chatty child cannot block on a full pipe.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let ho = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut so, &mut v);
        v
    });
    let he = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = std::io::Read::read_to_end(&mut se, &mut v);
        v
    });
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if t0.elapsed() > PER_RUN_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let elapsed = t0.elapsed();
    let stdout = String::from_utf8_lossy(&ho.join().unwrap()).to_string();
    let stderr = String::from_utf8_lossy(&he.join().unwrap()).to_string();
    let line = format!("run {k}: hydrorotor {}", argv.join(" "));
    let fail = |why: String| {
        tally.lock().unwrap().failures.push(format!("{line}\n    {why}"));
    };
    let code = match status {
        None => {
            fail(format!("hang: killed after {PER_RUN_LIMIT:?}"));
            "timeout".to_string()
        }
        Some(st) => match st.code() {
            Some(c) => c.to_string(),
            None => "signal".to_string(),
        },
    };
    match code.as_str() {
        "0" => {
            // Non-finite numbers in what a successful run printed or wrote.
            let mut texts = vec![("stdout".to_string(), stdout.clone())];
            for p in &outputs {
                if let Ok(t) = std::fs::read_to_string(p) {
                    if !t.starts_with("sentinel ") {
                        texts.push((p.display().to_string(), t));
                    }
                }
            }
            for (what, t) in texts {
                if has_infinity(&t) {
                    fail(format!("exit 0 with a non-finite value in {what}"));
                }
            }
        }
        "2" | "1" => {
            if stderr.trim_end().lines().count() != 1 || stderr.len() > 1000 {
                fail(format!(
                    "message not one short line ({} bytes): {}",
                    stderr.len(),
                    short(&stderr)
                ));
            }
        }
        _ => fail(format!("exit {code}: {}", short(&stderr))),
    }
    if code != "0" {
        for p in &outputs {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            match std::fs::read_to_string(p) {
                Ok(t) if t == format!("sentinel {name}\n") => {}
                _ => fail(format!("failed run changed {name}")),
            }
        }
        for e in std::fs::read_dir(&wd).unwrap().flatten() {
            let n = e.file_name().to_string_lossy().to_string();
            if n.starts_with('.') && n.contains(".tmp-") {
                fail(format!("temporary file {n} left behind"));
            }
        }
    }
    let mut t = tally.lock().unwrap();
    t.runs += 1;
    *t.by_code.entry(code).or_default() += 1;
    if elapsed > t.max_time {
        t.max_time = elapsed;
        t.max_cmd = line;
    }
}

/// `inf` as a number in text (not inside a word such as `info`).
fn has_infinity(text: &str) -> bool {
    let lower = text.to_ascii_lowercase();
    let lb = lower.as_bytes();
    let mut from = 0;
    while let Some(i) = lower[from..].find("inf") {
        let at = from + i;
        let before = if at == 0 { b' ' } else { lb[at - 1] };
        let after = lb.get(at + 3).copied().unwrap_or(b' ');
        let word_before = before.is_ascii_alphabetic() || before == b'_';
        let word_after =
            (after.is_ascii_alphabetic() && !lower[at..].starts_with("infinity")) || after == b'_';
        if !word_before && !word_after {
            return true;
        }
        from = at + 3;
    }
    false
}

fn short(s: &str) -> String {
    let one: String = s.chars().map(|c| if c == '\n' { '⏎' } else { c }).collect();
    one.chars().take(300).collect()
}

#[test]
fn fuzz_cli_seeded() {
    let runs: usize = std::env::var("HYDROROTOR_FUZZ_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let seed: u64 = std::env::var("HYDROROTOR_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(14);
    let inputs = prepare();
    let tally = Mutex::new(Tally::default());
    let next = AtomicUsize::new(0);
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= runs {
                    break;
                }
                // One generator per run: run k is reproducible on its own.
                let mut rng = Rng(Xoshiro256::seed_from_u64(
                    seed.wrapping_mul(1_000_003).wrapping_add(k as u64),
                ));
                one_run(k, &mut rng, &inputs, &tally);
            });
        }
    });
    let t = tally.into_inner().unwrap();
    println!(
        "fuzz_cli: {} runs in {:.1} s (seed {seed}); exits by code: {:?}; longest run {:.2} s ({})",
        t.runs,
        t0.elapsed().as_secs_f64(),
        t.by_code,
        t.max_time.as_secs_f64(),
        t.max_cmd
    );
    if t.failures.is_empty() {
        let _ = std::fs::remove_dir_all(&inputs.dir);
    } else {
        // Kept for the post-mortem: each failing run's inputs are in its run<k> directory.
        println!(
            "fuzz_cli: inputs of the failing runs kept in {}",
            inputs.dir.display()
        );
    }
    assert!(
        t.failures.is_empty(),
        "{} failing runs:\n{}",
        t.failures.len(),
        t.failures.iter().take(40).cloned().collect::<Vec<_>>().join("\n")
    );
}
