//! `hydrorotor actuator simulate`: time-domain run of the actuator (nonlinear, eq. 13 or
//! eq. 14) under a step, sine, chirp, noise or CSV input; CSV out, optional SVG plot, the
//! validity monitor on stderr.

use super::common::progress;
use clap::Args;
use hydrorotor::actuator::nonlinear::{NonlinearParams, SimFile};
use hydrorotor::actuator::ActuatorParams;
use hydrorotor::plot::{Panel, Series};
use hydrorotor::sim::{simulate_actuator, BandLimitedNoise, SampledSignal, Signal, SimModel, Sweep};
use hydrorotor::Error;
use std::path::PathBuf;

/// The `--input` argument.
#[derive(Debug, Clone, PartialEq)]
pub enum InputKind {
    Step,
    Sine,
    Chirp,
    Noise,
    Csv(PathBuf),
}

impl std::str::FromStr for InputKind {
    type Err = Error;
    fn from_str(s: &str) -> hydrorotor::Result<Self> {
        match s {
            "step" => Ok(InputKind::Step),
            "sine" => Ok(InputKind::Sine),
            "chirp" => Ok(InputKind::Chirp),
            "noise" => Ok(InputKind::Noise),
            _ => match s.strip_prefix("csv:") {
                Some(p) if !p.is_empty() => Ok(InputKind::Csv(PathBuf::from(p))),
                _ => Err(Error::invalid(
                    "--input",
                    format!("`{s}` is not a signal; use step, sine, chirp, noise or csv:FILE"),
                )),
            },
        }
    }
}

/// The `--sweep` argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepArg {
    Linear,
    Log,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Actuator file (TOML `[actuator]`, optional `[nonlinear]`); default: Fig. 6 data.
    #[arg(long)]
    params: Option<PathBuf>,
    /// `nonlinear` (√ valve, saturation, both chambers), `linear` (eq. 13) or `simplified` (eq. 14).
    #[arg(long, default_value = "nonlinear")]
    model: SimModel,
    /// step | sine | chirp | noise | csv:FILE (columns t_s, u_v).
    #[arg(long)]
    input: InputKind,
    /// Step height / sine and chirp peak / noise RMS, V; default: u_v0_v of the parameters.
    #[arg(long, allow_negative_numbers = true)]
    amplitude_v: Option<f64>,
    /// Sine frequency, or noise bandwidth (default 500 Hz), Hz.
    #[arg(long, allow_negative_numbers = true)]
    freq_hz: Option<f64>,
    /// Chirp start frequency, Hz.
    #[arg(long, allow_negative_numbers = true)]
    f0_hz: Option<f64>,
    /// Chirp end frequency, Hz.
    #[arg(long, allow_negative_numbers = true)]
    f1_hz: Option<f64>,
    /// Chirp law.
    #[arg(long, value_enum, default_value = "linear")]
    sweep: SweepArg,
    /// Simulated time, s (at most 100 s); default 0.5 s, or the end of the CSV input.
    #[arg(long, allow_negative_numbers = true)]
    duration_s: Option<f64>,
    /// Output sample rate, Hz.
    #[arg(long, default_value_t = 10000.0, allow_negative_numbers = true)]
    sample_hz: f64,
    /// Seed of the noise generator.
    #[arg(allow_negative_numbers = true, long, default_value_t = 1)]
    seed: u64,
    /// Relative tolerance of the integrator (absolute tolerances scale with it). The default
    /// 1e-8 meets 1e-4 of the peak ΔP_V on a 50 Hz sine (measured: 5.1e-5; 1e-6 gave 2.4e-3).
    #[arg(long, default_value_t = hydrorotor::sim::accuracy::DEFAULT_RTOL, allow_negative_numbers = true)]
    rtol: f64,
    /// Skip the accuracy estimate (a second run at rtol/100 compared with the result).
    #[arg(long)]
    no_error_estimate: bool,
    /// Output table, `.csv` or `.json` by extension; CSV on stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// SVG plot of input, x_L, ΔP_V and the chamber pressures.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// JSON file with the validity monitor.
    #[arg(long)]
    report: Option<PathBuf>,
}

/// The actuator file's `[actuator]` and `[nonlinear]` tables (Fig. 6 and the assumed
/// defaults, announced on stderr, where absent).
///
/// `nonlinear_model` says whether the values drive the model (the nonlinear valve and chambers)
/// or only the validity limits of a linear run; the note on stderr says which.
///
/// The note is returned, not printed: the caller prints it once the run has succeeded, so that
/// a refusal stays one line.
pub(super) fn load(
    path: Option<&PathBuf>,
    nonlinear_model: bool,
) -> hydrorotor::Result<(ActuatorParams, NonlinearParams, Option<String>)> {
    let file = match path {
        Some(p) => SimFile::load(p)?,
        None => SimFile {
            actuator: ActuatorParams::paper_fig6(),
            nonlinear: None,
        },
    };
    let mut note = None;
    let nl = file.nonlinear.unwrap_or_else(|| {
        let d = NonlinearParams::assumed_defaults();
        if !nonlinear_model {
            note = Some(format!(
                "note: no [nonlinear] table: the validity monitor's limits assume supply_pressure_diff_pa = {:e}, \
                 return_pressure_pa = {:e}, nominal_voltage_v = {}, cavitation_pressure_pa = {:e}",
                d.supply_pressure_diff_pa, d.return_pressure_pa, d.nominal_voltage_v, d.cavitation_pressure_pa
            ));
            return d;
        }
        note = Some(format!(
            "note: no [nonlinear] table: using ASSUMED values, not from the paper: \
             supply_pressure_diff_pa = {:e}, return_pressure_pa = {:e}, nominal_voltage_v = {}, \
             laminar_transition_pa = {:e}, cavitation_pressure_pa = {:e}, pressure_bound_band_pa = {:e}",
            d.supply_pressure_diff_pa,
            d.return_pressure_pa,
            d.nominal_voltage_v,
            d.laminar_transition_pa,
            d.cavitation_pressure_pa,
            d.pressure_bound_band_pa
        ));
        d
    });
    Ok((file.actuator, nl, note))
}

fn need(v: Option<f64>, flag: &str, input: &str) -> hydrorotor::Result<f64> {
    v.ok_or_else(|| Error::invalid(flag, format!("required for --input {input}")))
}

/// Highest input frequency (sine, chirp ends, noise band), Hz: three decades above the servo
/// valve's bandwidth; beyond it the integrator only resolves the input (minutes of work).
const MAX_INPUT_FREQ_HZ: f64 = 1e6;

fn build_signal(a: &SimulateArgs, amplitude: f64, duration_s: f64) -> hydrorotor::Result<Signal> {
    for (flag, f) in [
        ("--freq-hz", a.freq_hz),
        ("--f0-hz", a.f0_hz),
        ("--f1-hz", a.f1_hz),
    ] {
        if let Some(f) = f {
            if f.abs() > MAX_INPUT_FREQ_HZ {
                return Err(Error::out_of_range(
                    flag,
                    f,
                    format!("must be within ±{MAX_INPUT_FREQ_HZ:e} Hz"),
                ));
            }
        }
    }
    Ok(match &a.input {
        InputKind::Step => Signal::step(amplitude)?,
        InputKind::Sine => Signal::sine(amplitude, need(a.freq_hz, "--freq-hz", "sine")?)?,
        InputKind::Chirp => Signal::chirp(
            amplitude,
            need(a.f0_hz, "--f0-hz", "chirp")?,
            need(a.f1_hz, "--f1-hz", "chirp")?,
            duration_s,
            match a.sweep {
                SweepArg::Linear => Sweep::Linear,
                SweepArg::Log => Sweep::Log,
            },
        )?,
        InputKind::Noise => Signal::Noise(BandLimitedNoise::new(
            amplitude,
            a.freq_hz.unwrap_or(500.0),
            duration_s,
            a.seed,
        )?),
        InputKind::Csv(p) => Signal::Samples(SampledSignal::from_csv(p)?),
    })
}

fn positive(field: &str, v: f64) -> hydrorotor::Result<f64> {
    hydrorotor::error::require_positive(field, v)?;
    Ok(v)
}

/// Most output samples of one simulation.
const MAX_SAMPLES: f64 = 1e7;

/// Longest simulated time, s (a step response over 100 s takes about 2 s; 3700 s reached the
/// solver's 1e7 steps after 26 s).
const MAX_DURATION_S: f64 = 100.0;

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    let (p, nl, note) = load(a.params.as_ref(), matches!(a.model, SimModel::Nonlinear))?;
    super::common::check_table_out("--out", a.out.as_deref())?;
    if let Some(r) = &a.report {
        super::common::out_format("--report", r, &[super::common::OutFormat::Json])?;
    }
    let amplitude = a.amplitude_v.unwrap_or(p.u_v0_v);
    let sample_hz = positive("--sample-hz", a.sample_hz)?;
    let (signal, duration_s) = match &a.input {
        InputKind::Csv(path) => {
            let s = SampledSignal::from_csv(path)?;
            let (t0, t1) = s.time_range_s();
            if t0 > 0.0 {
                return Err(Error::invalid(
                    "--input",
                    format!(
                        "{}: the time column starts at {t0} s; it must start at or before 0",
                        path.display()
                    ),
                )
                .into());
            }
            let d = positive("--duration-s", a.duration_s.unwrap_or(t1))?;
            if d > t1 {
                return Err(Error::invalid(
                    "--duration-s",
                    format!("{d} s is beyond the end of {} (t = {t1} s)", path.display()),
                )
                .into());
            }
            (Signal::Samples(s), d)
        }
        _ => {
            let d = positive("--duration-s", a.duration_s.unwrap_or(0.5))?;
            (build_signal(&a, amplitude, d)?, d)
        }
    };
    if duration_s > MAX_DURATION_S {
        return Err(Error::invalid(
            "--duration-s",
            format!(
                "{} s is too long: at most {MAX_DURATION_S} s (the actuator settles within \
                 milliseconds, and the solver takes thousands of steps per simulated second)",
                hydrorotor::error::fmt_value(duration_s)
            ),
        )
        .into());
    }
    let n = (duration_s * sample_hz).ceil();
    // 1e7 samples: about 2 GB of CSV and a minute of work (1e6 took 6 s); more is not a record
    // anyone reads, and it is held in memory for the report.
    if n > MAX_SAMPLES {
        return Err(Error::invalid(
            "--sample-hz",
            format!("{n:e} samples (duration × sample rate) is too many; at most {MAX_SAMPLES:e}"),
        )
        .into());
    }
    let n = (n as usize).max(1);
    let t: Vec<f64> = (0..=n).map(|k| duration_s * k as f64 / n as f64).collect();
    let pb = progress(t.len() as u64, "simulating");
    let r = simulate_actuator(&p, &nl, a.model, &signal, &t, a.rtol, &pb)?;
    pb.finish_and_clear();
    // Accuracy: the same run at rtol/100 as the reference (the global error of the result).
    let accuracy = if a.no_error_estimate {
        None
    } else {
        Some(hydrorotor::sim::estimate_accuracy(&r, a.rtol, |tol| {
            simulate_actuator(
                &p,
                &nl,
                a.model,
                &signal,
                &t,
                tol,
                &hydrorotor::progress::NoProgress,
            )
        })?)
    };
    // Render everything before writing anything, so that a failure leaves no partial output.
    let csv = match &a.out {
        Some(p) if super::common::out_format("--out", p, &[super::common::OutFormat::Json]).is_ok() => {
            r.table.to_json_string()
        }
        _ => r.table.to_csv_string(),
    };
    let svg = match &a.plot {
        Some(_) => Some(plot(&r, &nl, a.model)?),
        None => None,
    };
    let verdict = accuracy.map(|acc| super::spell_hints(acc.verdict()));
    let report = match &a.report {
        Some(_) => {
            let mut j = serde_json::to_value(&r.report)?;
            if let (Some(obj), Some(v)) = (j.as_object_mut(), &verdict) {
                obj.insert("verdict".to_string(), serde_json::to_value(v)?);
            }
            Some(serde_json::to_string_pretty(&j)?)
        }
        None => None,
    };
    if let Some(v) = &verdict {
        super::common::judge(v)?;
    }
    super::common::write_or_stdout(a.out.as_deref(), &csv)?;
    if let (Some(path), Some(svg)) = (&a.plot, svg) {
        hydrorotor::io::write_atomic(path, svg.as_bytes())?;
    }
    if let (Some(path), Some(json)) = (&a.report, report) {
        hydrorotor::io::write_atomic(path, json.as_bytes())?;
    }
    if let Some(n) = &note {
        eprintln!("{n}");
    }
    eprintln!(
        "{} samples, {} steps ({} rejected), linear model valid: {}",
        t.len(),
        r.stats.steps,
        r.stats.rejected_steps,
        if r.report.linear_model_valid() {
            "yes"
        } else {
            "NO"
        }
    );
    for l in r.report.lines() {
        eprintln!("  {l}");
    }
    Ok(())
}

fn plot(
    r: &hydrorotor::sim::ActuatorRun,
    nl: &NonlinearParams,
    model: SimModel,
) -> hydrorotor::Result<String> {
    let col = |n: &str| r.table.column(n).unwrap_or_default();
    let t = col("t_s");
    // Limits are reference lines: drawn when within the data's scale, else named in a note (a
    // ±1.05e7 Pa supply limit flattened a ±3e5 Pa ΔP_V).
    let half = 0.5 * nl.supply_pressure_diff_pa;
    let un = nl.nominal_voltage_v;
    let mut panels = vec![
        Panel::new("input", "t (s)", "U_V (V)")
            .with(Series::line("U_V", t.clone(), col("u_v")))
            .hline(0.1 * un, "+U_N/10")
            .hline(-0.1 * un, "−U_N/10"),
        Panel::new("regulating distance", "t (s)", "x_L (m)").with(Series::line(
            "x_L",
            t.clone(),
            col("x_m"),
        )),
        Panel::new("chamber pressure difference", "t (s)", "ΔP_V (Pa)")
            .with(Series::line("ΔP_V", t.clone(), col("p_pa")))
            .hline(half, "+ΔP_S/2")
            .hline(-half, "−ΔP_S/2"),
    ];
    panels.push(match model {
        SimModel::Nonlinear => Panel::new("chamber pressures", "t (s)", "p (Pa, absolute)")
            .with(Series::line("p_A", t.clone(), col("p_a_pa")))
            .with(Series::line("p_B", t.clone(), col("p_b_pa")))
            .hline(nl.cavitation_pressure_pa, "cavitation floor")
            .hline(nl.return_pressure_pa + nl.supply_pressure_diff_pa, "supply P"),
        _ => Panel::new("control force", "t (s)", "F* (N)").with(Series::line(
            "F*",
            t.clone(),
            col("f_star_n"),
        )),
    });
    let title = match model {
        SimModel::Nonlinear => "Actuator time response (nonlinear model)",
        SimModel::Linear => "Actuator time response (linear model, eq. 13)",
        SimModel::Simplified => "Actuator time response (simplified model, eq. 14)",
    };
    hydrorotor::plot::render_svg(title, &panels, 2)
}
