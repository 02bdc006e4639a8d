//! `hydrorotor system uncertainty`: closed-loop robustness under actuator-parameter uncertainty
//! (Monte Carlo over an `identify` report's Gaussian or over ranges; `system::uncertainty`).

use super::common::{parse_list, parse_speeds, progress, write_or_stdout};
use super::system::{load_gain, load_model, ModelArgs};
use clap::Args;
use hydrorotor::system::uncertainty::{
    outcome_table, run_samples, summarize, Distribution, UncertaintySpec, UncertaintySummary,
    DISK_MARGIN_FLOOR,
};
use hydrorotor::Error;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct UncertaintyArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Controller gain file; the passive actuator (open loop) when absent.
    #[arg(long)]
    gain: Option<PathBuf>,
    /// `identify --report` JSON: draw ln θ from the Gaussian it states (estimates, standard
    /// errors, correlations); its fitted actuator is the nominal one.
    #[arg(long, conflicts_with_all = ["ranges", "actuator"], required_unless_present = "ranges")]
    report: Option<PathBuf>,
    /// TOML with an `[uncertainty]` table: `field = { min = …, max = …, spread = "uniform" |
    /// "log-uniform" }` per actuator parameter (TOML field names, SI).
    #[arg(long)]
    ranges: Option<PathBuf>,
    /// Number of samples (1 … 10⁷).
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// Seed: sample i draws from its own stream seeded by (seed, i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rotor speeds of the stability and unbalance analyses, Hz: a range `A:B` with
    /// --speed-points N (N equally spaced speeds from A to B), or a list `a,b,c`.
    #[arg(allow_hyphen_values = true, long)]
    speeds_hz: String,
    /// Number of equally spaced speeds of an `A:B` --speeds-hz range.
    #[arg(allow_negative_numbers = true, long)]
    speed_points: Option<usize>,
    /// Rotor speeds at which the MIMO disk margin is computed, Hz, comma-separated (needs --gain).
    #[arg(allow_hyphen_values = true, long)]
    margin_speeds_hz: Option<String>,
    /// Node whose unbalance orbit and nutation peaks are reported (the example's runner is 2).
    #[arg(long)]
    node: Option<usize>,
    /// Per-sample CSV; stdout when absent.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Summary JSON (quantiles, probability of instability with its 95 % interval, worst
    /// samples).
    #[arg(long)]
    summary: Option<PathBuf>,
    /// SVG histograms of the metrics.
    #[arg(long, value_parser = super::common::svg_path)]
    plot: Option<PathBuf>,
}

pub fn run(a: UncertaintyArgs) -> anyhow::Result<()> {
    let speeds = parse_speeds("--speeds-hz", &a.speeds_hz, a.speed_points, "--speed-points")?;
    let margin_speeds = match &a.margin_speeds_hz {
        Some(t) => {
            if a.gain.is_none() {
                return Err(Error::invalid(
                    "--margin-speeds-hz",
                    "needs --gain (the margins of an open loop are not defined)",
                )
                .into());
            }
            parse_list("--margin-speeds-hz", t)?
        }
        None => Vec::new(),
    };
    let (ex, act) = load_model(&a.model)?;
    let (dist, nominal) = match (&a.report, &a.ranges) {
        (Some(r), None) => Distribution::load_report(r)?,
        (None, Some(r)) => (Distribution::load_ranges(r)?, act),
        _ => return Err(Error::invalid("--report", "give --report or --ranges").into()),
    };
    let gain = load_gain(a.gain.as_ref())?;
    let spec = UncertaintySpec {
        samples: a.samples,
        seed: a.seed,
        speeds_hz: speeds,
        margin_speeds_hz: margin_speeds,
        node: a.node,
    };
    spec.validate()?;
    let pb = progress(a.samples as u64, "uncertainty");
    let t0 = std::time::Instant::now();
    let out = run_samples(
        &ex.rotor,
        &nominal,
        &ex.runner,
        gain.as_ref().map(|g| &g.gain),
        &dist,
        &spec,
        0..a.samples,
        &pb,
    )?;
    pb.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let summary = summarize(&dist, &out);
    // Render everything before writing anything.
    let csv = outcome_table(&dist, &out).to_csv_string();
    let json = serde_json::to_string_pretty(&summary)?;
    let svg = match &a.plot {
        Some(_) => Some(plot(&summary, &out)?),
        None => None,
    };
    if let (Some(p), Some(svg)) = (&a.plot, &svg) {
        hydrorotor::io::write_atomic(p, svg.as_bytes())?;
    }
    if let Some(p) = &a.summary {
        hydrorotor::io::write_atomic(p, json.as_bytes())?;
    }
    write_or_stdout(a.out.as_deref(), &csv)?;
    print_summary(&summary, elapsed);
    Ok(())
}

fn print_summary(s: &UncertaintySummary, elapsed_s: f64) {
    eprintln!(
        "{} samples of {} in {elapsed_s:.2} s ({:.0} samples/s)",
        s.samples,
        s.params.join(", "),
        s.samples as f64 / elapsed_s.max(1e-9)
    );
    eprintln!(
        "unstable at some speed: {} of {} — P = {:.4} (Wilson 95 % interval {:.4}…{:.4})",
        s.unstable, s.samples, s.p_unstable, s.p_unstable_ci95[0], s.p_unstable_ci95[1]
    );
    if let Some(n) = s.disk_margin_below_floor {
        eprintln!(
            "MIMO disk margin below {DISK_MARGIN_FLOOR}: {n} of {} samples",
            s.samples
        );
    }
    eprintln!(
        "{:<16} {:>7} {:>13} {:>13} {:>13} {:>13} {:>13}",
        "metric", "count", "min", "5 %", "median", "95 %", "max"
    );
    for m in &s.metrics {
        eprintln!(
            "{:<16} {:>7} {:>13.5e} {:>13.5e} {:>13.5e} {:>13.5e} {:>13.5e}   worst: {:?}",
            m.name, m.count, m.min, m.q05, m.q50, m.q95, m.max, m.worst
        );
    }
}

fn plot(
    s: &UncertaintySummary,
    out: &[hydrorotor::system::uncertainty::SampleOutcome],
) -> hydrorotor::Result<String> {
    use hydrorotor::plot::histogram::histogram_panel;
    let mut panels = Vec::new();
    for m in &s.metrics {
        let values: Vec<f64> = match m.name.as_str() {
            "max_re_per_s" => out.iter().map(|o| o.max_re_per_s).collect(),
            "min_disk_margin" => out.iter().filter_map(|o| o.min_disk_margin).collect(),
            "peak_major_m" => out
                .iter()
                .filter(|o| o.stable())
                .filter_map(|o| o.peak_major.map(|p| p.value))
                .collect(),
            "peak_nutation_rad" => out
                .iter()
                .filter(|o| o.stable())
                .filter_map(|o| o.peak_nutation.map(|p| p.value))
                .collect(),
            _ => continue,
        };
        // Peaks in µm and µrad (tick labels of 1e-4-sized values collide); a limit line only
        // where it lies inside the data's range, else the panel title says where it is.
        let (label, scale, limit) = match m.name.as_str() {
            "max_re_per_s" => ("max Re λ over speed (1/s)", 1.0, Some((0.0, "stability limit"))),
            "min_disk_margin" => ("MIMO disk margin", 1.0, Some((DISK_MARGIN_FLOOR, "floor 0.3"))),
            "peak_major_m" => ("peak orbit major semi-axis (µm)", 1e6, None),
            _ => ("peak nutation angle (µrad)", 1e6, None),
        };
        let values: Vec<f64> = values.iter().map(|v| v * scale).collect();
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (limit, title) = match limit {
            Some((x, name)) if x >= lo && x <= hi => (Some((x, name)), m.name.clone()),
            Some((x, name)) => (
                None,
                format!(
                    "{} ({name} at {x}: {} the range)",
                    m.name,
                    if x < lo { "below" } else { "above" }
                ),
            ),
            None => (None, m.name.clone()),
        };
        let q = [m.q05 * scale, m.q50 * scale, m.q95 * scale];
        panels.push(histogram_panel(&title, label, &values, 40, q, limit));
    }
    hydrorotor::plot::render_svg(
        &format!(
            "Closed loop under parameter uncertainty: {} of {} samples unstable (P ≤ {:.2e}, Wilson 95 %)",
            s.unstable, s.samples, s.p_unstable_ci95[1]
        ),
        &panels,
        2,
    )
}
