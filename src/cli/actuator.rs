//! `hydrorotor actuator …`: derived constants and frequency response of the actuator.

use super::common::{load_actuator, parse_list};
use clap::{Args, Subcommand};
use hydrorotor::actuator::response::log_space_hz;
use hydrorotor::actuator::{bode, BodeRoute, ModelKind};
use hydrorotor::plot::bode::{bode_panels, BodeCurve};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub enum ActuatorCmd {
    /// Derived constants b, C_K, d_L, ω_K, cut-off, ω_α, ω_β, static gain (eq. 10–21).
    Info(InfoArgs),
    /// Frequency response x_L/U_V and ΔP_V/U_V (eq. 16–17) as CSV, optionally an SVG plot.
    Bode(BodeArgs),
    /// Time-domain run (nonlinear, eq. 13 or eq. 14) under step/sine/chirp/noise/CSV input.
    Simulate(Box<super::simulate::SimulateArgs>),
    /// State-space model (eq. 13 + 15 or eq. 14) as JSON for python-control, MATLAB, … (continuous,
    /// or zero-order hold with --sample-rate-hz).
    #[command(alias = "state-space")]
    Ss(SsArgs),
}

#[derive(Debug, Args)]
pub struct SsArgs {
    /// Actuator parameter file (TOML); default: the paper's Fig. 6 data.
    #[arg(long)]
    params: Option<PathBuf>,
    /// `full` (eq. 13 + 15: states x_L, ẋ_L, ΔP_V, Q_V, Q̇_V) or `simplified` (eq. 14).
    #[arg(long, default_value = "full")]
    model: ModelKind,
    #[command(flatten)]
    output: super::common::SsOutputArgs,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Actuator parameter file (TOML, `[actuator]` table); default: the paper's Fig. 6 data.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
pub struct BodeArgs {
    /// Actuator parameter file (TOML); default: the paper's Fig. 6 data.
    #[arg(long)]
    params: Option<PathBuf>,
    /// `full` (eq. 13, valve PT2) or `simplified` (eq. 14, F_valve = 1).
    #[arg(long, default_value = "full")]
    model: ModelKind,
    /// Lowest frequency, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.1)]
    fmin_hz: f64,
    /// Highest frequency, Hz.
    #[arg(allow_negative_numbers = true, long, default_value_t = 2000.0)]
    fmax_hz: f64,
    /// Number of log-spaced frequencies.
    #[arg(allow_negative_numbers = true, long, default_value_t = 400)]
    points: usize,
    /// Exactly these frequencies, Hz, comma-separated (overrides --fmin-hz/--fmax-hz/--points).
    #[arg(allow_hyphen_values = true, long)]
    freqs_hz: Option<String>,
    /// Output table, `.csv` or `.json` by extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of amplitude and phase.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
}

pub fn run(cmd: ActuatorCmd) -> anyhow::Result<()> {
    match cmd {
        ActuatorCmd::Info(a) => info(a),
        ActuatorCmd::Bode(a) => bode_cmd(a),
        ActuatorCmd::Simulate(a) => super::simulate::run(*a),
        ActuatorCmd::Ss(a) => ss_cmd(a),
    }
}

fn ss_cmd(a: SsArgs) -> anyhow::Result<()> {
    let p = load_actuator(a.params.as_ref())?;
    let sys = hydrorotor::actuator::actuator_state_space(&p, a.model)?;
    let source = a
        .params
        .as_ref()
        .map(|f| f.display().to_string())
        .unwrap_or_else(|| "Fig. 6 data".into());
    let desc = format!(
        "hydrorotor {} actuator, {} model ({}), parameters: {source}",
        env!("CARGO_PKG_VERSION"),
        match a.model {
            ModelKind::Full => "full",
            ModelKind::Simplified => "simplified",
        },
        match a.model {
            ModelKind::Full => "eq. 13 + 15",
            ModelKind::Simplified => "eq. 14 + 15",
        }
    );
    a.output.check()?;
    a.output.write(&sys, &desc)?;
    Ok(())
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let p = load_actuator(a.params.as_ref())?;
    let d = p.derived();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&d)?);
    } else {
        let src = a
            .params
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "built-in Fig. 6 data".into());
        println!("actuator: {src}");
        for (key, v, unit, meaning) in d.rows() {
            println!("{key:<22} {v:>14.6e} {unit:<6} {meaning}");
        }
    }
    Ok(())
}

fn bode_cmd(a: BodeArgs) -> anyhow::Result<()> {
    use hydrorotor::limits::{check_count, check_freqs_hz, MAX_FREQ_HZ, MAX_FREQ_POINTS, MIN_FREQ_HZ};
    let freqs = match &a.freqs_hz {
        Some(list) => {
            let f = parse_list("--freqs-hz", list)?;
            check_freqs_hz("--freqs-hz", &f)?;
            f
        }
        None => {
            for (flag, v) in [("--fmin-hz", a.fmin_hz), ("--fmax-hz", a.fmax_hz)] {
                hydrorotor::error::require_magnitude(flag, v, MIN_FREQ_HZ, MAX_FREQ_HZ)?;
            }
            check_count("--points", a.points, 2, MAX_FREQ_POINTS)?;
            log_space_hz(a.fmin_hz, a.fmax_hz, a.points)?
        }
    };
    super::common::check_table_out("--out", a.out.as_deref())?;
    let p = load_actuator(a.params.as_ref())?;
    let table = bode(&p, a.model, BodeRoute::StateSpace, &freqs)?;
    super::common::write_table("--out", a.out.as_deref(), &table.to_csv())?;
    if let Some(plot) = &a.plot {
        let name = match a.model {
            ModelKind::Full => "full (eq. 13)",
            ModelKind::Simplified => "simplified (eq. 14)",
        };
        let mk = |mag: Vec<f64>, ph: Vec<f64>| BodeCurve {
            name: name.into(),
            freqs_hz: freqs.clone(),
            mag,
            phase_deg: ph,
            dashed: false,
            markers: false,
        };
        let [xm, xp] = bode_panels(
            "x_L / U_V",
            "|x_L/U_V| (m/V)",
            &[mk(
                table.x.iter().map(|v| v.norm()).collect(),
                table.x_phase_deg.clone(),
            )],
            &[],
        );
        let [pm, pp] = bode_panels(
            "ΔP_V / U_V",
            "|ΔP_V/U_V| (Pa/V)",
            &[mk(
                table.p.iter().map(|v| v.norm()).collect(),
                table.p_phase_deg.clone(),
            )],
            &[],
        );
        let source = match &a.params {
            Some(f) => format!("parameters {}", f.display()),
            None => "Fig. 6 data".into(),
        };
        hydrorotor::plot::write_svg(
            plot,
            &format!("Actuator frequency response: {name} model, {source}"),
            &[xm, pm, xp, pp],
            2,
        )?;
    }
    Ok(())
}
