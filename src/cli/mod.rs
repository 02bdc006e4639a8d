//! Command-line interface: one file per command group.

mod actuator;
pub(crate) mod common;
mod identify;
mod membrane;
mod paper;
mod report;
mod rotor;
mod simulate;
mod system;
mod system_loop;
mod system_range;
mod uncertainty;

use clap::{Parser, Subcommand};

/// Model, simulate, identify and design an electrohydraulic active chamber actuator and the
/// rotor it controls.
#[derive(Debug, Parser)]
#[command(name = "hydrorotor", version, about, long_about = None)]
pub struct Cli {
    /// Refuse a result whose verdict has a failed check (exit code 3) instead of warning.
    #[arg(long, global = true)]
    strict: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The actuator alone (paper §3, §5): derived constants, frequency response.
    #[command(subcommand)]
    Actuator(actuator::ActuatorCmd),
    /// The rotor (§6.1): modal analysis, Campbell diagram, unbalance response, reduction.
    #[command(subcommand)]
    Rotor(rotor::RotorCmd),
    /// Membrane design from plate theory (§3): A*, c_L, K_M, K*, stresses, permitted-strain check.
    Membrane(membrane::MembraneArgs),
    /// Reproduce the paper's figures and numbers into a folder.
    Paper(paper::PaperArgs),
    /// Design review of a rotor (with an actuator and gain) as one self-contained HTML page.
    Report(Box<report::ReportArgs>),
    /// Identify actuator parameters from a noise-excited record or a measured FRF (§5, Fig. 8).
    Identify(Box<identify::IdentifyArgs>),
    /// The rotor with the active chamber system (eq. 23–30): eigenvalues, unbalance response,
    /// controller design and export, stability over speed, run-up.
    #[command(subcommand)]
    System(system::SystemCmd),
}

/// The library names its own arguments; these are the flags that carry them. A library
/// `InvalidArgument` or argument `OutOfRange` error anywhere in the chain is reported under the
/// flag (`invalid free: …` → `invalid --free: …`).
const FLAG_OF: [(&str, &str); 12] = [
    ("free", "--free"),
    ("samples", "--samples"),
    ("columns", "--columns"),
    ("window", "--window"),
    ("detrend", "--detrend"),
    ("residual", "--residual"),
    ("fmin_hz", "--fmin-hz"),
    ("fmax_hz", "--fmax-hz"),
    ("starts", "--starts"),
    ("points", "--points"),
    ("model", "--model"),
    ("node", "--node"),
];

/// The library's verdict hints name the setting to change by a key ([`hydrorotor::verdict::Hint`]);
/// this is how to change it on the command line.
const HINT_FLAG: [(&str, &str); 8] = [
    ("modes", "raise --modes"),
    ("input_hold=zoh", "add --zoh-input"),
    ("input_hold=continuous", "drop --zoh-input"),
    ("band_hz", "--fmin-hz/--fmax-hz"),
    ("speeds_hz", "widen --speeds-hz"),
    (
        "reduced_model",
        "`hydrorotor rotor reduce --model FILE --modes 6 --static-correction --out reduced.toml`, then `system design --rotor reduced.toml`; check the gain on the full model with `system margins` and `system stability`",
    ),
    ("start_gain", "--start gain.toml"),
    ("rtol", "tighten --rtol"),
];

/// `v` with each hint's setting spelled as the CLI's flag, appended to the hint's text (for
/// stderr and the JSON files the CLI writes).
pub fn spell_hints(mut v: hydrorotor::verdict::Verdict) -> hydrorotor::verdict::Verdict {
    for h in &mut v.hints {
        let flag = h
            .setting
            .as_deref()
            .and_then(|k| HINT_FLAG.iter().find(|(n, _)| *n == k))
            .map(|(_, f)| *f);
        if let Some(f) = flag {
            if !h.text.contains(f) {
                h.text = format!("{} ({f})", h.text);
            }
        }
    }
    v
}

/// `msg` (the one-line report of `e`) with library argument names replaced by the CLI's flags.
pub fn name_flags(mut msg: String, e: &anyhow::Error) -> String {
    let flag = |name: &str| FLAG_OF.iter().find(|(n, _)| *n == name).map(|(_, f)| *f);
    for cause in e.chain() {
        match cause.downcast_ref::<hydrorotor::Error>() {
            Some(hydrorotor::Error::InvalidArgument { what, .. }) => {
                if let Some(f) = flag(what) {
                    msg = msg.replacen(&format!("invalid {what}:"), &format!("invalid {f}:"), 1);
                }
            }
            Some(hydrorotor::Error::OutOfRange { file, field, .. }) if file.is_empty() => {
                if let Some(f) = flag(field) {
                    msg = msg.replacen(&format!("field `{field}`"), &format!("field `{f}`"), 1);
                }
            }
            _ => {}
        }
    }
    msg
}

/// Run the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    common::set_strict(cli.strict);
    match cli.command {
        Command::Actuator(cmd) => actuator::run(cmd),
        Command::Membrane(args) => membrane::run(args),
        Command::Paper(args) => paper::run(args),
        Command::Report(args) => report::run(*args),
        Command::Rotor(cmd) => rotor::run(cmd),
        Command::Identify(args) => identify::run(*args),
        Command::System(cmd) => system::run(cmd),
    }
}
