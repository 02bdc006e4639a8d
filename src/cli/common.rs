//! Helpers shared by the commands: loading parameters, writing outputs, progress bars.

use hydrorotor::actuator::ActuatorParams;
use hydrorotor::Result;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The actuator parameters from `--params FILE`, or the paper's Fig. 6 values.
pub fn load_actuator(path: Option<&PathBuf>) -> Result<ActuatorParams> {
    match path {
        Some(p) => ActuatorParams::load(p),
        None => Ok(ActuatorParams::paper_fig6()),
    }
}

/// How `actuator ss` and `system ss` write a model: continuous or zero-order hold, balanced or
/// not, to a file or stdout (`io::state_space_file`, format `hydrorotor-state-space-1`).
#[derive(Debug, clap::Args)]
pub struct SsOutputArgs {
    /// Zero-order-hold discretisation at this sample rate, Hz; continuous when absent.
    #[arg(long, allow_negative_numbers = true)]
    sample_rate_hz: Option<f64>,
    /// JSON output; stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the state in power-of-two balanced coordinates (x = state_scale ⊙ x̃, the scale in
    /// the file): the same transfer functions, far better conditioned for tools that convert to
    /// transfer functions or reduce (python-control with slycot turned the unbalanced loop into 0).
    #[arg(long)]
    balanced: bool,
}

impl SsOutputArgs {
    /// Check `--sample-rate-hz` and the `.json` of `--out` (before the model is built).
    pub fn check(&self) -> Result<()> {
        if let Some(p) = &self.out {
            out_format("--out", p, &[OutFormat::Json])?;
        }
        match self.sample_rate_hz {
            Some(fs) => hydrorotor::error::require_positive("--sample-rate-hz", fs),
            None => Ok(()),
        }
    }

    /// Write `sys` with `description` as asked.
    pub fn write(&self, sys: &hydrorotor::lti::StateSpace, description: &str) -> Result<()> {
        use hydrorotor::io::state_space_file::StateSpaceFile;
        let file = if self.balanced {
            StateSpaceFile::from_model_balanced(sys, self.sample_rate_hz, description)?
        } else {
            StateSpaceFile::from_model(sys, self.sample_rate_hz, description)?
        };
        write_or_stdout(self.out.as_deref(), &file.to_json_string()?)
    }
}

/// Write `text` atomically to `out`, or to stdout when `out` is `None`.
pub fn write_or_stdout(out: Option<&Path>, text: &str) -> Result<()> {
    match out {
        Some(p) => hydrorotor::io::write_atomic(p, text.as_bytes()),
        None => {
            use std::io::Write;
            let mut so = std::io::stdout().lock();
            // A closed pipe (e.g. `| head`) is not an error worth reporting.
            let _ = so.write_all(text.as_bytes());
            let _ = so.flush();
            Ok(())
        }
    }
}

/// A progress bar on stderr when it is a terminal, hidden otherwise (pipes, CI).
#[allow(dead_code)]
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(len);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        pb.set_message(what.to_string());
        pb
    } else {
        indicatif::ProgressBar::hidden()
    }
}

/// Parse a comma-separated list of numbers (`1,10,110`).
pub fn parse_list(what: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| hydrorotor::Error::invalid(what, format!("`{s}` is not a number")))
        })
        .collect()
}

/// Parse a speed (or frequency) range, Hz: `A:B` with `count` points (flag `count_flag`),
/// equally spaced from A to B inclusive (0 ≤ A ≤ B, 2 ≤ N ≤ 10⁶, or N = 1 with A = B), or a
/// comma-separated list `a,b,c` (then without a count).
///
/// `A:B:N` is refused: MATLAB and numpy users read it as start:step:stop, so the count is named.
pub fn parse_speeds(flag: &str, text: &str, count: Option<usize>, count_flag: &str) -> Result<Vec<f64>> {
    parse_hz(
        flag,
        text,
        count,
        count_flag,
        hydrorotor::limits::MAX_SPEED_HZ,
        "speeds",
    )
}

/// As [`parse_speeds`] for frequencies: values up to [`hydrorotor::limits::MAX_FREQ_HZ`].
pub fn parse_freqs_hz(flag: &str, text: &str, count: Option<usize>, count_flag: &str) -> Result<Vec<f64>> {
    parse_hz(
        flag,
        text,
        count,
        count_flag,
        hydrorotor::limits::MAX_FREQ_HZ,
        "frequencies",
    )
}

fn parse_hz(
    flag: &str,
    text: &str,
    count: Option<usize>,
    count_flag: &str,
    max_hz: f64,
    what: &str,
) -> Result<Vec<f64>> {
    let bad = |m: &str| {
        hydrorotor::Error::invalid(
            flag,
            format!("`{text}`: {m} (write `{flag} A:B {count_flag} N` for N points from A to B Hz, or a list `{flag} 10,50,100`)"),
        )
    };
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let values: Vec<f64> = match parts.as_slice() {
        [list] => {
            if count.is_some() {
                return Err(bad(&format!("{count_flag} goes with a range A:B, not a list")));
            }
            let v = parse_list(flag, list)?;
            if v.is_empty() {
                return Err(bad("no speeds"));
            }
            v
        }
        [a, b] => {
            let a: f64 = a.parse().map_err(|_| bad("A is not a number"))?;
            let b: f64 = b.parse().map_err(|_| bad("B is not a number"))?;
            let Some(n) = count else {
                return Err(bad(&format!("a range needs the number of points, {count_flag} N")));
            };
            if !(a.is_finite() && b.is_finite()) || b < a {
                return Err(bad("need A <= B"));
            }
            if n > 1_000_000 {
                return Err(bad(&format!("{count_flag} must be <= 1000000")));
            }
            if n < 1 || (n == 1 && b != a) {
                return Err(bad(&format!("{count_flag} must be >= 2 (or 1 with A = B)")));
            }
            (0..n)
                .map(|i| if n == 1 { a } else { a + (b - a) * i as f64 / (n - 1) as f64 })
                .collect()
        }
        [a, b, n] => {
            return Err(hydrorotor::Error::invalid(
                flag,
                format!(
                    "`{text}` is ambiguous (start:step:stop or start:stop:count?): write `{flag} {a}:{b} {count_flag} {n}` for {n} points from {a} to {b} Hz"
                ),
            ))
        }
        _ => return Err(bad("expected A:B or a list")),
    };
    if let Some(v) = values
        .iter()
        .find(|v| !(v.is_finite() && **v >= 0.0 && **v <= max_hz))
    {
        return Err(bad(&format!(
            "{v} Hz: {what} must be finite, >= 0 and <= {} Hz",
            hydrorotor::error::fmt_value(max_hz)
        )));
    }
    Ok(values)
}

/// The format an output file's extension selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutFormat {
    /// `.csv`
    Csv,
    /// `.json`
    Json,
    /// `.toml`
    Toml,
}

/// clap value parser of the `--plot` flags: figures are SVG, so the file must end in `.svg`
/// (a `.png` name would otherwise get SVG bytes). Checked while parsing, before any work.
pub fn svg_path(text: &str) -> std::result::Result<PathBuf, String> {
    let p = PathBuf::from(text);
    match p.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => Ok(p),
        other => Err(format!(
            "figures are written as SVG only (no PNG or PDF): use a .svg file, e.g. {}{}",
            p.with_extension("svg").display(),
            match other {
                Some(e) => format!(" (`.{e}` given)"),
                None => " (no extension given)".into(),
            }
        )),
    }
}

/// The format of `--out`-like flag `flag` from its file's extension, one of `allowed`; an
/// extension not in the list (or none) is refused, so `--out b.json` never writes CSV.
pub fn out_format(flag: &str, path: &Path, allowed: &[OutFormat]) -> Result<OutFormat> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let found = match ext.as_deref() {
        Some("csv") => Some(OutFormat::Csv),
        Some("json") => Some(OutFormat::Json),
        Some("toml") => Some(OutFormat::Toml),
        _ => None,
    };
    match found {
        Some(f) if allowed.contains(&f) => Ok(f),
        _ => {
            let names: Vec<&str> = allowed
                .iter()
                .map(|f| match f {
                    OutFormat::Csv => ".csv",
                    OutFormat::Json => ".json",
                    OutFormat::Toml => ".toml",
                })
                .collect();
            Err(hydrorotor::Error::invalid(
                flag,
                format!(
                    "{}: the extension decides the format; use {}",
                    path.display(),
                    names.join(" or ")
                ),
            ))
        }
    }
}

/// Check a table output's extension (`.csv` or `.json`) before any work is done.
pub fn check_table_out(flag: &str, out: Option<&Path>) -> Result<()> {
    match out {
        Some(p) => out_format(flag, p, &[OutFormat::Csv, OutFormat::Json]).map(|_| ()),
        None => Ok(()),
    }
}

/// Check a `--verdict` file's extension (`.json`) before any work is done.
pub fn check_verdict_out(out: Option<&Path>) -> Result<()> {
    match out {
        Some(p) => out_format("--verdict", p, &[OutFormat::Json]).map(|_| ()),
        None => Ok(()),
    }
}

/// Write a table: CSV to stdout without a file, else CSV or JSON by the file's extension
/// (JSON: `{"columns": [...], "data": [[row], ...]}`, pandas' `orient="split"`).
pub fn write_table(flag: &str, out: Option<&Path>, table: &hydrorotor::io::CsvTable) -> Result<()> {
    match out {
        None => write_or_stdout(None, &table.to_csv_string()),
        Some(p) => match out_format(flag, p, &[OutFormat::Csv, OutFormat::Json])? {
            OutFormat::Json => write_or_stdout(Some(p), &table.to_json_string()),
            _ => write_or_stdout(Some(p), &table.to_csv_string()),
        },
    }
}

/// Parse an optional operating speed range `MIN:MAX` or single operating speed `N` (Hz).
pub fn operating_range(flag: &str, text: Option<&str>) -> Result<Option<(f64, f64)>> {
    text.map(|t| parse_operating_range(flag, t)).transpose()
}

/// Parse an operating speed range `MIN:MAX` or a single operating speed `N` (Hz).
fn parse_operating_range(flag: &str, text: &str) -> Result<(f64, f64)> {
    let bad = |m: &str| {
        hydrorotor::Error::invalid(
            flag,
            format!("`{text}`: {m} (expected MIN:MAX or N, Hz, e.g. 80:120)"),
        )
    };
    let v = text
        .split(':')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("`{}` is not a number", s.trim())))
        })
        .collect::<Result<Vec<f64>>>()?;
    let (lo, hi) = match v.as_slice() {
        [x] => (*x, *x),
        [a, b] => (*a, *b),
        _ => return Err(bad("one or two fields")),
    };
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) {
        return Err(bad("need 0 < MIN <= MAX"));
    }
    Ok((lo, hi))
}

/// The verdict on the unbalance response `amp(speeds)` (`exact`: the response at one speed):
/// whether its largest value is an interior resonance or beyond the range, and with an operating
/// range the API 617 check — the separation margin of each resonance peak (refined on `exact`)
/// and, for a displacement in metres (`amplitude_m`), the amplitude limit at the probe. The API
/// 617 table goes to stderr when the CSV went to stdout, else stdout; the verdict is returned
/// (for [`finish_verdict`] before the table is written, so `--strict` writes nothing).
pub fn report_sweep(
    speeds_hz: &[f64],
    amp: &[f64],
    exact: hydrorotor::standards::peaks::Exact,
    range: Option<(f64, f64)>,
    curve: &str,
    amplitude_m: bool,
    csv_on_stdout: bool,
) -> anyhow::Result<hydrorotor::verdict::Verdict> {
    use hydrorotor::standards::peaks::{
        api617_amplitude_check, api617_report_exact, api617_verdict, sweep_verdict,
    };
    let mut verdict = sweep_verdict(speeds_hz, amp, exact, curve)?;
    if let Some(range) = range {
        let checks = api617_report_exact(speeds_hz, amp, exact, range.0, range.1)?;
        let fails = checks.iter().filter(|c| c.pass == Some(false)).count();
        let text = format!(
            "API 617 separation margins of {curve}, {} (peaks and half-power points refined on the exact response, SM as a fraction of the nearer operating limit):\n{}{}\n",
            if range.0 == range.1 {
                format!("operating speed {} Hz", range.0)
            } else {
                format!("operating range {}–{} Hz", range.0, range.1)
            },
            hydrorotor::standards::api617_table(&checks),
            if fails > 0 {
                format!("{fails} critical speed(s) FAIL the API 617 separation margin")
            } else {
                "all critical speeds meet the API 617 separation margin".to_string()
            }
        );
        if csv_on_stdout {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
        let amp_check = if amplitude_m {
            Some(api617_amplitude_check(speeds_hz, amp, exact, range.0, range.1)?)
        } else {
            None
        };
        let api = api617_verdict(&checks, amp_check.as_ref(), curve);
        verdict.subject = api.subject.clone();
        verdict.merge(api);
    }
    Ok(verdict)
}

/// Spell the hints as flags, write `v` to `json` (if given), print it and judge it ([`judge`]).
pub fn finish_verdict(v: hydrorotor::verdict::Verdict, json: Option<&std::path::Path>) -> anyhow::Result<()> {
    let v = super::spell_hints(v);
    if let Some(p) = json {
        hydrorotor::io::write_atomic(p, serde_json::to_string_pretty(&v)?.as_bytes())?;
    }
    judge(&v)
}

/// `--strict` given (set once by [`super::run`]).
static STRICT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Set `--strict`.
pub fn set_strict(on: bool) {
    STRICT.store(on, std::sync::atomic::Ordering::Relaxed);
}

/// A result refused under `--strict` because its verdict has a failed check (exit code 3).
#[derive(Debug)]
pub struct Refused(pub String);

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

/// Print `v` on stderr; under `--strict` a failed check refuses the result (nothing more is
/// written, exit code 3).
pub fn judge(v: &hydrorotor::verdict::Verdict) -> anyhow::Result<()> {
    eprint!("{}", v.to_text());
    if STRICT.load(std::sync::atomic::Ordering::Relaxed) && !v.passed() {
        let names: Vec<&str> = v.failures().map(|c| c.name.as_str()).collect();
        return Err(Refused(format!(
            "--strict: the {} fails {} ({}); refused, no result written",
            v.subject,
            if names.len() == 1 {
                "a check".to_string()
            } else {
                format!("{} checks", names.len())
            },
            names.join(", ")
        ))
        .into());
    }
    Ok(())
}

/// Keys renamed to the one unit convention (`kxx_n_per_m`, `cxx_n_s_per_m`); the old spelling is
/// still read.
const RENAMED_KEYS: [(&str, &str); 10] = [
    ("k_xx_n_m", "kxx_n_per_m"),
    ("k_xy_n_m", "kxy_n_per_m"),
    ("k_yx_n_m", "kyx_n_per_m"),
    ("k_yy_n_m", "kyy_n_per_m"),
    ("c_xx_ns_m", "cxx_n_s_per_m"),
    ("c_xy_ns_m", "cxy_n_s_per_m"),
    ("c_yx_ns_m", "cyx_n_s_per_m"),
    ("c_yy_ns_m", "cyy_n_s_per_m"),
    ("stiffness_n_m", "stiffness_n_per_m"),
    ("damping_ns_m", "damping_n_s_per_m"),
];

/// The one-line note on stderr of [`load_rotor`] when the rotor file `path` uses old key names.
pub fn note_renamed_keys(path: &Path) {
    if let Ok(text) = std::fs::read_to_string(path) {
        let used: Vec<String> = RENAMED_KEYS
            .iter()
            .filter(|(old, _)| {
                text.lines().any(|l| {
                    let l = l.trim_start();
                    l.strip_prefix(old)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
            })
            .map(|(old, new)| format!("{old} → {new}"))
            .collect();
        if !used.is_empty() {
            defer_note(format!(
                "note: {}: deprecated key names (still read): {}",
                path.display(),
                used.join(", ")
            ));
        }
    }
}

/// Put the user's flags into an error the library raised in its own terms: `map` pairs a
/// library name (`start_hz`) with the flag that set it (`--from-hz`). The field of a range
/// error, the argument of an invalid-argument error and any mention in the explanation are
/// renamed; other errors pass unchanged.
pub fn in_flags(e: hydrorotor::Error, map: &[(&str, &str)]) -> hydrorotor::Error {
    use hydrorotor::Error;
    let rename = |name: String| -> String {
        map.iter()
            .find(|(lib, _)| *lib == name)
            .map(|(_, flag)| flag.to_string())
            .unwrap_or(name)
    };
    let rewrite = |text: String| -> String {
        let mut t = text;
        for (lib, flag) in map {
            t = replace_word(&t, lib, flag);
        }
        t
    };
    match e {
        Error::OutOfRange {
            file,
            field,
            value,
            allowed,
        } => Error::OutOfRange {
            file,
            field: rename(field),
            value,
            allowed: rewrite(allowed),
        },
        Error::InvalidArgument { what, message } => Error::InvalidArgument {
            what: rename(what),
            message: rewrite(message),
        },
        other => other,
    }
}

/// `text` with every whole-word `word` (not part of a longer identifier) replaced by `with`.
fn replace_word(text: &str, word: &str, with: &str) -> String {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(word) {
        let before = rest[..i].chars().next_back();
        let after = rest[i + word.len()..].chars().next();
        out.push_str(&rest[..i]);
        if before.is_some_and(is_ident) || after.is_some_and(is_ident) {
            out.push_str(word);
        } else {
            out.push_str(with);
        }
        rest = &rest[i + word.len()..];
    }
    out.push_str(rest);
    out
}

/// Load a rotor file (any form) and print its notes to stderr ([`print_rotor_notes`]).
pub fn load_rotor_noting(path: &Path, speeds_hz: &[f64]) -> Result<hydrorotor::rotor::RotorModel> {
    let (model, notes) = hydrorotor::rotor::load_rotor_noted(path)?;
    print_rotor_notes(path, &notes, &model.speed_terms, speeds_hz);
    Ok(model)
}

/// Print a loaded rotor file's notes to stderr: the file's own (ROSS import decisions,
/// negative bearing stiffness), where `speeds_hz` leave a bearing table, and one line when
/// it uses the old key names, so that versioned files keep working while their owners learn
/// the new names.
pub fn print_rotor_notes(
    path: &Path,
    notes: &[String],
    speed_terms: &[hydrorotor::rotor::SpeedTerm],
    speeds_hz: &[f64],
) {
    let w: Vec<f64> = speeds_hz.iter().map(|f| f * std::f64::consts::TAU).collect();
    for n in notes
        .iter()
        .chain(&hydrorotor::rotor::model::table_notes(speed_terms, &w))
    {
        defer_note(format!("note: {}: {n}", path.display()));
    }
    note_renamed_keys(path);
}

/// Notes kept for stderr until the command has succeeded: an error stays one line.
static NOTES: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Keep `line` for stderr; [`print_notes`] prints it once the command has succeeded, so a
/// refused run prints its one-line error alone.
pub fn defer_note(line: String) {
    NOTES.lock().unwrap_or_else(|e| e.into_inner()).push(line);
}

/// Print the notes kept by [`defer_note`] to stderr, in order (`main` calls it after a
/// successful run).
pub fn print_notes() {
    for n in NOTES.lock().unwrap_or_else(|e| e.into_inner()).drain(..) {
        eprintln!("{n}");
    }
}
