//! `hydrorotor identify`: estimate the FRF of x_L and ΔP_V from a noise-excited record (or read
//! one) and fit the actuator parameters to it (paper §5, Fig. 8).

use super::common::{load_actuator, progress};
use clap::Args;
use hydrorotor::actuator::ModelKind;
use hydrorotor::ident::data::{FrfData, TimeRecord};
use hydrorotor::ident::fit::{fit, FitOptions, FitResult, Residual};
use hydrorotor::ident::model::{InputHold, Param};
use hydrorotor::ident::spectral::{Detrend, WelchOptions, Window};
use hydrorotor::plot::fit_overlay::fit_panels;
use hydrorotor::Error;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Time record (CSV with a header), e.g. columns t_s,u_v,x_m,p_pa.
    #[arg(long, conflicts_with = "frf", required_unless_present = "frf")]
    data: Option<PathBuf>,
    /// Already-estimated FRF (CSV: freq_hz,x_re,x_im,p_re,p_im[,coherence]) instead of --data.
    #[arg(long)]
    frf: Option<PathBuf>,
    /// Column names of time, U_V, x_L, ΔP_V in --data (`-` for an output not recorded).
    #[arg(long, default_value = "t_s,u_v,x_m,p_pa")]
    columns: String,
    /// Parameters to fit (field or short names); the others stay at the --params values.
    #[arg(long, default_value = "c_l,k_pq,k_v,k_star")]
    free: String,
    /// Starting values and fixed parameters (TOML `[actuator]`); default: Fig. 6 data.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Lowest frequency fitted, Hz (default: 3 frequency bins for --data, first point for --frf).
    #[arg(allow_negative_numbers = true, long)]
    fmin_hz: Option<f64>,
    /// Highest frequency fitted, Hz (default: 0.45 × sample rate, or the last point).
    #[arg(allow_negative_numbers = true, long)]
    fmax_hz: Option<f64>,
    /// Samples per Welch segment (default: the largest power of two giving ≥ 16 averages).
    #[arg(allow_negative_numbers = true, long)]
    segment: Option<usize>,
    /// Overlap of Welch segments, samples (default: half a segment).
    #[arg(allow_negative_numbers = true, long)]
    overlap: Option<usize>,
    /// Welch window: hann, hamming, blackman, boxcar.
    #[arg(long, default_value = "hann")]
    window: Window,
    /// Detrending of each segment: none, constant, linear.
    #[arg(long, default_value = "constant")]
    detrend: Detrend,
    /// The input was a zero-order-hold staircase of the recorded samples (DAC command recorded).
    #[arg(long)]
    zoh_input: bool,
    /// Sample rate of the record behind --frf, Hz (needed with --zoh-input and --frf).
    #[arg(allow_negative_numbers = true, long)]
    sample_rate_hz: Option<f64>,
    /// Model fitted: full (eq. 13/16) or simplified (F_valve = 1).
    #[arg(long, default_value = "full")]
    model: ModelKind,
    /// Residual form: complex, log (log-magnitude and phase), log-mag.
    #[arg(long, default_value = "complex")]
    residual: Residual,
    /// Number of Levenberg–Marquardt starts.
    #[arg(allow_negative_numbers = true, long, default_value_t = 6)]
    starts: usize,
    /// Ignore the coherence (unit weights on the relative error).
    #[arg(long)]
    no_coherence_weighting: bool,
    /// Fitted parameter file (TOML `[actuator]`).
    #[arg(long)]
    out: PathBuf,
    /// JSON report: estimates, standard errors, 95 % intervals, correlations, warnings.
    #[arg(long)]
    report: Option<PathBuf>,
    /// SVG plot: measured vs fitted amplitude and phase (like Fig. 8) and coherence.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write the estimated FRF (CSV, readable by --frf).
    #[arg(long)]
    frf_out: Option<PathBuf>,
}

pub fn run(a: IdentifyArgs) -> anyhow::Result<()> {
    use super::common::{out_format, OutFormat};
    out_format("--out", &a.out, &[OutFormat::Toml])?;
    for (flag, p, f) in [
        ("--report", &a.report, OutFormat::Json),
        ("--frf-out", &a.frf_out, OutFormat::Csv),
    ] {
        if let Some(p) = p {
            out_format(flag, p, &[f])?;
        }
    }
    let start = load_actuator(a.params.as_ref())?;
    let free = Param::parse_list(&a.free)?;
    let (data, source) = if let Some(path) = &a.data {
        let cols: Vec<&str> = a.columns.split(',').map(str::trim).collect();
        let cols: [&str; 4] = cols.try_into().map_err(|c: Vec<&str>| {
            Error::invalid(
                "--columns",
                format!("expected 4 names (time, U_V, x_L, ΔP_V), got {}", c.len()),
            )
        })?;
        let rec = TimeRecord::load_csv(path, &cols)?;
        let nperseg = a
            .segment
            .unwrap_or_else(|| WelchOptions::default_nperseg(rec.t_s.len()));
        let opts = WelchOptions {
            nperseg,
            noverlap: a.overlap,
            window: a.window,
            detrend: a.detrend,
        };
        let (_spec, frf) = rec.estimate_frf(&opts)?;
        (frf, path.display().to_string())
    } else {
        let path = a.frf.as_ref().expect("clap requires --data or --frf");
        let mut frf = FrfData::load_csv(path)?;
        frf.sample_rate_hz = a.sample_rate_hz;
        (frf, path.display().to_string())
    };
    let hold = if a.zoh_input {
        let fs = data.sample_rate_hz.ok_or_else(|| {
            Error::invalid(
                "--zoh-input",
                "the sample rate is unknown: give --sample-rate-hz with --frf",
            )
        })?;
        InputHold::ZeroOrderHold { sample_rate_hz: fs }
    } else {
        InputHold::Continuous
    };
    let opts = FitOptions {
        free,
        kind: a.model,
        residual: a.residual,
        fmin_hz: a.fmin_hz,
        fmax_hz: a.fmax_hz,
        starts: a.starts,
        hold,
        coherence_weighting: !a.no_coherence_weighting,
        seed: 1,
    };
    let pb = progress(opts.starts as u64, "fitting");
    let res = fit(&data, &start, &opts, &pb)?;
    pb.finish_and_clear();

    let header =
        format!(
        "# Fitted by `hydrorotor identify` from {source}\n# free: {}; band {:.4}–{:.4} Hz; {} frequencies\n",
        res.options.free.iter().map(|q| q.field()).collect::<Vec<_>>().join(", "),
        res.band_hz[0],
        res.band_hz[1],
        res.n_frequencies
    );
    res.fitted.validate()?;
    hydrorotor::io::write_atomic(
        &a.out,
        format!("{header}{}", res.fitted.to_toml_string()?).as_bytes(),
    )?;
    if let Some(r) = &a.report {
        hydrorotor::io::write_atomic(r, serde_json::to_string_pretty(&res)?.as_bytes())?;
    }
    if let Some(f) = &a.frf_out {
        data.to_csv().write(f)?;
    }
    if let Some(pl) = &a.plot {
        let panels = fit_panels(&data, &res, None);
        hydrorotor::plot::write_svg(pl, &format!("Identification from {source}"), &panels, 2)?;
    }
    print_summary(&res);
    Ok(())
}

fn print_summary(res: &FitResult) {
    println!(
        "{:<18} {:>13} {:>13} {:>9} {:>27}",
        "parameter", "start", "estimate", "± rel.", "95 % interval"
    );
    for e in &res.estimates {
        println!(
            "{:<18} {:>13.5e} {:>13.5e} {:>8.3}% [{:.5e}, {:.5e}]",
            e.name,
            e.start,
            e.estimate,
            100.0 * e.rel_std_error,
            e.ci95[0],
            e.ci95[1]
        );
    }
    println!(
        "band {:.3}–{:.1} Hz, {} frequencies, rms weighted residual {:.3}, rms relative error {:.3e}",
        res.band_hz[0], res.band_hz[1], res.n_frequencies, res.rms_weighted_residual, res.rms_relative_error
    );
    for w in &res.warnings {
        eprintln!("warning: {w}");
    }
}
