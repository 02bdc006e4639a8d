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
    /// With --frf: the segment the file was estimated with (with --window and
    /// --sample-rate-hz, so that the fit models that window's bias).
    #[arg(allow_negative_numbers = true, long)]
    segment: Option<usize>,
    /// Overlap of Welch segments, samples (default: half a segment); --data only.
    #[arg(allow_negative_numbers = true, long)]
    overlap: Option<usize>,
    /// Welch window: hann (default), hamming, blackman, boxcar. With --frf: the window the file
    /// was estimated with (needs --segment and --sample-rate-hz).
    #[arg(long)]
    window: Option<Window>,
    /// Detrending of each segment: none, constant (default), linear; --data only.
    #[arg(long)]
    detrend: Option<Detrend>,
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
    /// Fitted parameter file (`.toml`, an `[actuator]` table); the TOML on stdout when absent
    /// (the summary table then goes to stderr).
    #[arg(long)]
    out: Option<PathBuf>,
    /// JSON report: estimates, standard errors, 95 % intervals, correlations, warnings.
    #[arg(long)]
    report: Option<PathBuf>,
    /// SVG plot: measured vs fitted amplitude and phase (like Fig. 8) and coherence.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
    /// Write the estimated FRF (CSV, readable by --frf).
    #[arg(long)]
    frf_out: Option<PathBuf>,
    /// SVG plot of the weighted residuals against frequency (unit variance when the model
    /// explains the data to the noise level).
    #[arg(long, value_parser = super::common::svg_path)]
    residual_plot: Option<PathBuf>,
}

/// Most Levenberg–Marquardt starts (each is a full fit; 1000 take minutes).
const MAX_STARTS: usize = 1000;

pub fn run(a: IdentifyArgs) -> anyhow::Result<()> {
    use super::common::{out_format, OutFormat};
    if let Some(p) = &a.out {
        out_format("--out", p, &[OutFormat::Toml])?;
    }
    for (flag, p, f) in [
        ("--report", &a.report, OutFormat::Json),
        ("--frf-out", &a.frf_out, OutFormat::Csv),
    ] {
        if let Some(p) = p {
            out_format(flag, p, &[f])?;
        }
    }
    hydrorotor::limits::check_count("--starts", a.starts, 1, MAX_STARTS)?;
    for (flag, v) in [("--fmin-hz", a.fmin_hz), ("--fmax-hz", a.fmax_hz)] {
        if let Some(f) = v {
            use hydrorotor::limits::{MAX_FREQ_HZ, MIN_FREQ_HZ};
            hydrorotor::error::require_magnitude(flag, f, MIN_FREQ_HZ, MAX_FREQ_HZ)?;
        }
    }
    if let Some(fs) = a.sample_rate_hz {
        hydrorotor::error::require_magnitude("--sample-rate-hz", fs, 1e-6, 1e12)?;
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
            window: a.window.unwrap_or(Window::Hann),
            detrend: a.detrend.unwrap_or(Detrend::Constant),
        };
        let (_spec, frf) = rec.estimate_frf(&opts)?;
        (frf, path.display().to_string())
    } else {
        let path = a.frf.as_ref().expect("clap requires --data or --frf");
        let mut frf = FrfData::load_csv(path)?;
        frf.sample_rate_hz = a.sample_rate_hz;
        frf_estimator(&mut frf, &a)?;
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
    let mut res = fit(&data, &start, &opts, &pb)?;
    pb.finish_and_clear();
    res.verdict = super::spell_hints(res.verdict);
    // The summary on stdout, unless stdout carries the fitted file.
    let summary = summary_text(&res);
    if a.out.is_some() {
        print!("{summary}");
    } else {
        eprint!("{summary}");
    }
    super::common::judge(&res.verdict)?;

    let header =
        format!(
        "# Fitted by `hydrorotor identify` from {source}\n# free: {}; band {:.4}–{:.4} Hz; {} frequencies\n",
        res.options.free.iter().map(|q| q.field()).collect::<Vec<_>>().join(", "),
        res.band_hz[0],
        res.band_hz[1],
        res.n_frequencies
    );
    res.fitted.validate()?;
    super::common::write_or_stdout(
        a.out.as_deref(),
        &format!("{header}{}", res.fitted.to_toml_string()?),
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
    if let Some(pl) = &a.residual_plot {
        let panels = hydrorotor::plot::fit_overlay::residual_panels(&res);
        hydrorotor::plot::write_svg(
            pl,
            &format!("Weighted residuals of the fit to {source}"),
            &panels,
            1,
        )?;
    }
    Ok(())
}

/// What is known about how an FRF file was estimated: --window and --segment (with
/// --sample-rate-hz) make the fit model that window's bias and correlation; the Welch settings
/// that only act on a time record are refused.
fn frf_estimator(frf: &mut FrfData, a: &IdentifyArgs) -> anyhow::Result<()> {
    for (given, flag) in [
        (a.overlap.is_some(), "--overlap"),
        (a.detrend.is_some(), "--detrend"),
    ] {
        if given {
            return Err(Error::invalid(
                flag,
                "acts on a time record (--data) only; an FRF file is already estimated",
            )
            .into());
        }
    }
    match (a.window, a.segment) {
        (None, None) => Ok(()),
        (Some(w), Some(n)) => {
            let fs = a.sample_rate_hz.ok_or_else(|| {
                Error::invalid(
                    "--window/--segment",
                    "with --frf they need --sample-rate-hz (the record's sample rate) to model the window bias",
                )
            })?;
            if n < 2 {
                return Err(Error::invalid("--segment", format!("{n} samples: need at least 2")).into());
            }
            frf.window_sigma_hz = w.spectral_sigma_hz(n, fs);
            frf.correlated_bins = match w {
                Window::Boxcar => 0,
                Window::Hann | Window::Hamming => 2,
                Window::Blackman => 4,
            };
            Ok(())
        }
        (Some(_), None) => Err(Error::invalid(
            "--window",
            "with --frf it needs --segment (samples per segment the file was estimated with) and --sample-rate-hz",
        )
        .into()),
        (None, Some(_)) => Err(Error::invalid(
            "--segment",
            "with --frf it needs --window (the window the file was estimated with) and --sample-rate-hz",
        )
        .into()),
    }
}

/// The fit's table (estimates, intervals, band, residuals); warnings go to stderr at once.
fn summary_text(res: &FitResult) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<18} {:>13} {:>13} {:>9} {:>27}",
        "parameter", "start", "estimate", "± rel.", "95 % interval"
    );
    let mut unbounded = Vec::new();
    for e in &res.estimates {
        // A standard error without bound (a parameter the record does not determine) is said
        // in words, not printed as `inf`.
        let (rel, ci) = if e.rel_std_error.is_finite() && e.ci95.iter().all(|v| v.is_finite()) {
            (
                format!("{:>8.3}%", 100.0 * e.rel_std_error),
                format!("[{:.5e}, {:.5e}]", e.ci95[0], e.ci95[1]),
            )
        } else {
            unbounded.push(e.name.as_str());
            (format!("{:>9}", "unbounded"), "not determined".to_string())
        };
        let _ = writeln!(
            out,
            "{:<18} {:>13.5e} {:>13.5e} {rel} {ci}",
            e.name, e.start, e.estimate
        );
    }
    if !unbounded.is_empty() {
        eprintln!(
            "warning: the record does not determine {} (unbounded standard error): do not use these estimates",
            unbounded.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "band {:.3}–{:.1} Hz, {} frequencies, rms weighted residual {:.3}, rms relative error {:.3e}",
        res.band_hz[0], res.band_hz[1], res.n_frequencies, res.rms_weighted_residual, res.rms_relative_error
    );
    for w in &res.warnings {
        eprintln!("warning: {w}");
    }
    let kept = res.starts.iter().filter(|s| s.kept).count();
    if kept < res.starts.len() {
        eprintln!(
            "{} of {} starts abandoned after the screening (cost stayed above 1.5× the best)",
            res.starts.len() - kept,
            res.starts.len()
        );
    }
    out
}
