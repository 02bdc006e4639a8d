//! `hydrorotor report`: the design review of a rotor (and actuator, gain) as one HTML page.

use clap::Args;
use hydrorotor::report::rotor::{rotor_report, work_units, ReportInput, ReportOptions};
use hydrorotor::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Rotor file: hydrorotor matrix or FE form, or a ROSS 2.x rotor (`Rotor.save`); or, as the
    /// `system` commands take them, `example` (the two-mode example rotor) or `example-full`
    /// (its 10-coordinate model).
    #[arg(long)]
    rotor: PathBuf,
    /// Actuator parameter file (TOML `[actuator]`), or `fig6` for the paper's Fig. 6 data; the
    /// rotor alone (open loop only) when absent.
    #[arg(long)]
    actuator: Option<String>,
    /// Controller file — a static gain (`system design --out gain.toml`), a gain schedule or a
    /// dynamic controller (`system design-lqg`), recognised by content: adds the closed loop,
    /// loop margins and valve voltage. Needs --actuator.
    #[arg(long, visible_alias = "controller", requires = "actuator")]
    gain: Option<PathBuf>,
    /// Membrane design file (`hydrorotor membrane --design`); the example design when absent.
    #[arg(long, requires = "actuator")]
    membrane: Option<PathBuf>,
    /// Speed range of the sweeps `A:B`, Hz; default 0 to 1.3 × the top operating speed, or to
    /// 1.25 × the highest listed mode's natural frequency at standstill.
    #[arg(long, allow_hyphen_values = true)]
    speeds_hz: Option<String>,
    /// Operating speed range `MIN:MAX` (or one speed), Hz: API 617 separation margins and
    /// amplitude limit; not judged when absent.
    #[arg(long, allow_hyphen_values = true)]
    operating_hz: Option<String>,
    /// Node whose orbit is reported (and where the default unbalance sits); default the node
    /// with the largest translational mass.
    #[arg(long, allow_negative_numbers = true)]
    node: Option<usize>,
    /// Modes tracked in the Campbell diagram and listed.
    #[arg(long, allow_negative_numbers = true, default_value_t = 6)]
    modes: usize,
    /// Speeds of the Campbell diagram.
    #[arg(long, allow_negative_numbers = true, default_value_t = 61)]
    campbell_points: usize,
    /// Speeds of the unbalance sweeps.
    #[arg(long, allow_negative_numbers = true, default_value_t = 301)]
    speed_points: usize,
    /// Speeds at which the loop margins are computed (with --gain).
    #[arg(long, allow_negative_numbers = true, default_value_t = 12)]
    margin_points: usize,
    /// Output page (`.html`).
    #[arg(long, default_value = "report.html")]
    out: PathBuf,
}

fn range(flag: &str, text: &str) -> Result<(f64, f64)> {
    let bad = |m: &str| Error::invalid(flag, format!("`{text}`: {m} (expected A:B in Hz, e.g. 0:250)"));
    let v: Vec<&str> = text.split(':').collect();
    let [a, b] = v.as_slice() else {
        return Err(bad("expected two fields"));
    };
    let a: f64 = a.trim().parse().map_err(|_| bad("A is not a number"))?;
    let b: f64 = b.trim().parse().map_err(|_| bad("B is not a number"))?;
    let max = hydrorotor::limits::MAX_SPEED_HZ;
    if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a && b <= max) {
        return Err(bad(&format!("need 0 <= A < B <= {max} Hz")));
    }
    Ok((a, b))
}

pub fn run(a: ReportArgs) -> anyhow::Result<()> {
    if a.out.extension().and_then(|e| e.to_str()) != Some("html") {
        return Err(Error::invalid(
            "--out",
            format!(
                "{}: the report is HTML, the name must end in `.html`",
                a.out.display()
            ),
        )
        .into());
    }
    let speeds = a
        .speeds_hz
        .as_deref()
        .map(|t| range("--speeds-hz", t))
        .transpose()?;
    let operating = super::common::operating_range("--operating-hz", a.operating_hz.as_deref())?;
    for (flag, n, min) in [
        ("--modes", a.modes, 1),
        ("--campbell-points", a.campbell_points, 2),
        ("--speed-points", a.speed_points, 3),
        ("--margin-points", a.margin_points, 1),
    ] {
        if n < min || n > 100_000 {
            return Err(Error::invalid(flag, format!("{n}: must be {min}…100000")).into());
        }
    }
    let origin = a.rotor.display().to_string();
    let example = match origin.as_str() {
        "example" => Some(hydrorotor::system::example::default_rotor_two_mode()?.rotor),
        "example-full" => Some(hydrorotor::system::example::default_rotor_full().rotor),
        _ => None,
    };
    let file = match example {
        // The built-in examples in the matrix form, as `rotor reduce --out` writes them.
        Some(m) => {
            hydrorotor::rotor::file::RotorFile::Matrix(Box::new(hydrorotor::rotor::file::MatrixRotorFile {
                rotor: hydrorotor::rotor::file::MatrixRotor::from_model(&m)?,
            }))
        }
        None => {
            let text = hydrorotor::io::read_text(&a.rotor)?;
            hydrorotor::rotor::file::RotorFile::from_toml_str(&text, &origin)?
        }
    };
    let model = file.to_model(&origin)?;
    let notes = file.notes();
    super::common::print_rotor_notes(&a.rotor, &notes, &model.speed_terms, &[]);
    let actuator = match a.actuator.as_deref() {
        None => None,
        Some("fig6") => Some((
            hydrorotor::actuator::ActuatorParams::paper_fig6(),
            "Fig. 6 data".to_string(),
        )),
        Some(p) => Some((
            hydrorotor::actuator::ActuatorParams::load(std::path::Path::new(p))?,
            p.to_string(),
        )),
    };
    let gain = a
        .gain
        .as_ref()
        .map(|p| -> Result<_> {
            Ok((
                hydrorotor::system::controller::Controller::load(p)?,
                p.display().to_string(),
            ))
        })
        .transpose()?;
    let membrane = a
        .membrane
        .as_ref()
        .map(|p| -> Result<_> {
            Ok((
                hydrorotor::actuator::membrane::MembraneDesign::load(p)?,
                p.display().to_string(),
            ))
        })
        .transpose()?;
    let input = ReportInput {
        origin: &origin,
        file: &file,
        model: &model,
        notes: &notes,
        actuator: actuator.as_ref().map(|(p, n)| (p, n.as_str())),
        gain: gain.as_ref().map(|(g, n)| (g, n.as_str())),
        membrane: membrane.as_ref().map(|(m, n)| (m, n.as_str())),
        options: ReportOptions {
            speeds_hz: speeds,
            campbell_points: a.campbell_points,
            speed_points: a.speed_points,
            margin_points: a.margin_points,
            operating_hz: operating,
            node: a.node,
            n_modes: a.modes,
            ..ReportOptions::default()
        },
    };
    let pb = super::common::progress(work_units(&input), "report");
    let r = rotor_report(&input, &pb)?;
    pb.finish_and_clear();
    hydrorotor::io::write_atomic(&a.out, r.html.as_bytes())?;
    let failed: Vec<&str> = r
        .verdicts
        .iter()
        .filter(|v| !v.passed())
        .map(|v| v.subject.as_str())
        .collect();
    eprintln!(
        "wrote {} ({} figures; {} critical speed(s); {})",
        a.out.display(),
        r.n_figures,
        r.critical_speeds.len(),
        if failed.is_empty() {
            "every verdict passes".to_string()
        } else {
            format!("FAILED: {}", failed.join("; "))
        }
    );
    Ok(())
}
