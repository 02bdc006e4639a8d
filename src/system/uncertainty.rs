//! Closed-loop robustness under actuator-parameter uncertainty, by Monte Carlo (eq. 25–30 per
//! sample).
//!
//! The question after identification (§5): with the parameter uncertainty measured, how sure is
//! the loop to be stable and the unbalance peaks to stay low? Draw `N` actuator parameter sets
//! and run, per sample, the closed-loop analyses of the coupled system:
//!
//! - stability margin: the largest Re λ of the closed loop over the speed grid (< 0 is stable);
//! - the MIMO disk margin at the valve inputs ([`super::margins::loop_margins`]) at chosen speeds
//!   (0 where the loop is unstable there: no perturbation is needed to destabilise it);
//! - the unbalance response peaks over the speed grid at a node: the orbit's major semi-axis and
//!   the nutation angle (major semi-axis of the tilt orbit), each with its speed and whether it
//!   sits at an end of the grid (then it is a lower bound of the true peak, not a resonance).
//!
//! Distributions ([`Distribution`]):
//! - from an `identify` report: the Gaussian it states, in log-parameters,
//!   `ln θ ~ N(ln θ̂, D R D)` with `D = diag(rel_std_error)` (the standard error of ln θ, which is
//!   how the report's 95 % intervals `exp(ln θ̂ ± 1.96 SE)` are built) and `R` its correlation
//!   matrix; the parameters not fitted keep the report's values;
//! - from ranges: each listed parameter independently uniform or log-uniform in `[min, max]`.
//!
//! Sample `i` draws from its own random stream, seeded from `(seed, i)` alone ([`sample_seed`]),
//! and its analyses do not depend on the others: any split of the samples — rayon threads here,
//! Dask tasks from Python — gives bit-identical results.
//!
//! The probability of instability is reported with its Wilson score 95 % interval: with 0
//! unstable samples out of N, the upper bound is ≈ 3.84/N, never "0 %".

use super::coupled::{node_outputs, OutputRow};
use super::margins::{loop_margins, MarginGrid};
use super::response::{eigenvalues, ellipse_major, unbalance_response};
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::ident::model::Param;
use crate::progress::{NoProgress, Progress};
use crate::rng::Xoshiro256;
use crate::rotor::RotorModel;
use faer::Mat;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest number of samples accepted (10⁷ samples of the smallest model take hours).
pub const MAX_SAMPLES: usize = 10_000_000;

/// How one parameter of [`Distribution::Ranges`] is spread over `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spread {
    /// Uniform in the value.
    Uniform,
    /// Uniform in the logarithm of the value (for parameters known to a factor).
    LogUniform,
}

/// One parameter's range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamRange {
    /// The parameter.
    #[serde(serialize_with = "ser_param")]
    pub param: Param,
    /// Lower end, SI.
    pub min: f64,
    /// Upper end, SI.
    pub max: f64,
    /// Spread over the range.
    pub spread: Spread,
}

fn ser_param<S: serde::Serializer>(p: &Param, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(p.field())
}

/// Where the parameter sets come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// `ln θ ~ N(mean_ln, L Lᵀ)` over `params` (the Gaussian an `identify` report states).
    LogNormal {
        /// The uncertain parameters.
        params: Vec<Param>,
        /// ln θ̂.
        mean_ln: Vec<f64>,
        /// Lower Cholesky factor of the covariance of ln θ, row-major.
        chol: Vec<Vec<f64>>,
    },
    /// Independent ranges.
    Ranges(Vec<ParamRange>),
}

/// The part of an `identify --report` JSON file this module reads.
#[derive(Debug, Deserialize)]
struct ReportView {
    fitted: ActuatorParams,
    estimates: Vec<EstimateView>,
    correlation: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct EstimateView {
    name: String,
    estimate: f64,
    rel_std_error: f64,
}

/// The `[uncertainty]` table of a ranges file: one entry per parameter, by its TOML field name.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangesFile {
    uncertainty: std::collections::BTreeMap<String, RangeEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeEntry {
    min: f64,
    max: f64,
    #[serde(default = "default_spread")]
    spread: Spread,
}

fn default_spread() -> Spread {
    Spread::Uniform
}

fn param_by_field(name: &str) -> Option<Param> {
    Param::ALL
        .into_iter()
        .find(|p| p.field() == name || p.short() == name)
}

impl Distribution {
    /// The Gaussian of an `identify` report (JSON text), and the report's fitted actuator as the
    /// nominal one. `origin` names the file in errors.
    pub fn from_report_json(text: &str, origin: &str) -> Result<(Self, ActuatorParams)> {
        let r: ReportView = serde_json::from_str(text).map_err(|e| {
            Error::invalid(
                origin,
                format!("not an identify report (estimates, correlation, fitted): {e}"),
            )
        })?;
        r.fitted
            .validate()
            .map_err(|e| Error::invalid(origin, e.to_string()))?;
        let n = r.estimates.len();
        if n == 0 {
            return Err(Error::invalid(origin, "the report has no estimates"));
        }
        if r.correlation.len() != n || r.correlation.iter().any(|row| row.len() != n) {
            return Err(Error::invalid(
                origin,
                format!("correlation must be {n}×{n}, one row and column per estimate"),
            ));
        }
        let mut params = Vec::with_capacity(n);
        let mut mean_ln = Vec::with_capacity(n);
        let mut sd = Vec::with_capacity(n);
        for e in &r.estimates {
            let p = param_by_field(&e.name).ok_or_else(|| {
                Error::invalid(
                    origin,
                    format!("estimate `{}` is not an actuator parameter", e.name),
                )
            })?;
            if params.contains(&p) {
                return Err(Error::invalid(
                    origin,
                    format!("estimate `{}` appears twice", e.name),
                ));
            }
            if !(e.estimate.is_finite() && e.estimate > 0.0) {
                return Err(Error::out_of_range(
                    format!("{origin}: estimates.{}.estimate", e.name),
                    e.estimate,
                    "> 0",
                ));
            }
            if !(e.rel_std_error.is_finite() && (0.0..=10.0).contains(&e.rel_std_error)) {
                return Err(Error::out_of_range(
                    format!("{origin}: estimates.{}.rel_std_error", e.name),
                    e.rel_std_error,
                    "0…10 (the standard error of ln θ)",
                ));
            }
            params.push(p);
            mean_ln.push(e.estimate.ln());
            sd.push(e.rel_std_error);
        }
        for (i, row) in r.correlation.iter().enumerate() {
            for (j, &c) in row.iter().enumerate() {
                let ok = c.is_finite() && c.abs() <= 1.0 + 1e-12 && (i != j || (c - 1.0).abs() < 1e-9);
                if !ok || (r.correlation[j][i] - c).abs() > 1e-9 {
                    return Err(Error::out_of_range(
                        format!("{origin}: correlation[{i}][{j}]"),
                        c,
                        "a symmetric correlation matrix: |r| ≤ 1, 1 on the diagonal",
                    ));
                }
            }
        }
        let cov = Mat::from_fn(n, n, |i, j| sd[i] * sd[j] * r.correlation[i][j]);
        let chol = cholesky_psd(&cov).ok_or_else(|| {
            Error::invalid(
                origin,
                "the covariance of the estimates (rel_std_error and correlation) is not positive \
                 semi-definite",
            )
        })?;
        Ok((
            Distribution::LogNormal {
                params,
                mean_ln,
                chol,
            },
            r.fitted,
        ))
    }

    /// Read an `identify --report` JSON file (see [`Distribution::from_report_json`]).
    pub fn load_report(path: &Path) -> Result<(Self, ActuatorParams)> {
        let text = crate::io::read_text(path)?;
        Self::from_report_json(&text, &path.display().to_string())
    }

    /// Ranges from TOML text:
    ///
    /// ```toml
    /// [uncertainty]
    /// c_l_n_per_m = { min = 1.5e6, max = 1.8e6 }                             # uniform
    /// k_pq_m5_per_n_s = { min = 3e-12, max = 6e-12, spread = "log-uniform" }
    /// ```
    pub fn from_ranges_toml(text: &str, origin: &str) -> Result<Self> {
        let f: RangesFile = crate::io::from_toml_str(text, origin)?;
        if f.uncertainty.is_empty() {
            return Err(Error::invalid(origin, "[uncertainty] lists no parameter"));
        }
        let mut out = Vec::new();
        for (name, e) in &f.uncertainty {
            let param = param_by_field(name).ok_or_else(|| {
                Error::invalid(
                    origin,
                    format!(
                        "[uncertainty] `{name}` is not an actuator parameter; use any of {}",
                        Param::ALL.map(|p| p.field()).join(", ")
                    ),
                )
            })?;
            let (lo, hi) = ActuatorParams::MAGNITUDE_RANGE;
            for (what, v) in [("min", e.min), ("max", e.max)] {
                crate::error::require_magnitude(&format!("{origin}: uncertainty.{name}.{what}"), v, lo, hi)?;
            }
            if e.min > e.max {
                return Err(Error::invalid(
                    origin,
                    format!("uncertainty.{name}: min {} > max {}", e.min, e.max),
                ));
            }
            out.push(ParamRange {
                param,
                min: e.min,
                max: e.max,
                spread: e.spread,
            });
        }
        Ok(Distribution::Ranges(out))
    }

    /// Read a ranges TOML file (see [`Distribution::from_ranges_toml`]).
    pub fn load_ranges(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_ranges_toml(&text, &path.display().to_string())
    }

    /// The uncertain parameters, in the order of [`SampleOutcome::values`].
    pub fn params(&self) -> Vec<Param> {
        match self {
            Distribution::LogNormal { params, .. } => params.clone(),
            Distribution::Ranges(r) => r.iter().map(|r| r.param).collect(),
        }
    }

    /// The values of sample `index` (its own stream, [`sample_seed`]).
    pub fn draw(&self, seed: u64, index: usize) -> Vec<f64> {
        let mut rng = Xoshiro256::seed_from_u64(sample_seed(seed, index));
        match self {
            Distribution::LogNormal { mean_ln, chol, .. } => {
                let z: Vec<f64> = (0..mean_ln.len()).map(|_| rng.normal()).collect();
                mean_ln
                    .iter()
                    .zip(chol)
                    .map(|(m, row)| (m + row.iter().zip(&z).map(|(l, z)| l * z).sum::<f64>()).exp())
                    .collect()
            }
            Distribution::Ranges(r) => r
                .iter()
                .map(|r| {
                    let u = rng.uniform();
                    match r.spread {
                        Spread::Uniform => r.min + (r.max - r.min) * u,
                        Spread::LogUniform => (r.min.ln() + (r.max.ln() - r.min.ln()) * u).exp(),
                    }
                })
                .collect(),
        }
    }
}

/// The seed of sample `index`'s own stream: SplitMix64 of `seed` and `index`, so streams of
/// neighbouring samples are unrelated and independent of how samples are split into tasks.
pub fn sample_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Lower Cholesky factor of a symmetric positive semi-definite matrix (small: one row per
/// uncertain parameter). A pivot that is zero to rounding (perfectly correlated estimates) gives
/// a zero column; a clearly negative one means the matrix is not a covariance (`None`).
fn cholesky_psd(a: &Mat<f64>) -> Option<Vec<Vec<f64>>> {
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)]).fold(0.0_f64, f64::max);
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    let mut l = vec![vec![0.0; n]; n];
    for j in 0..n {
        let d = a[(j, j)] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d < -tol {
            return None;
        }
        let ljj = if d > tol { d.sqrt() } else { 0.0 };
        l[j][j] = ljj;
        for i in j + 1..n {
            let s = a[(i, j)] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            l[i][j] = if ljj > 0.0 { s / ljj } else { 0.0 };
        }
    }
    Some(l)
}

/// What to analyse per sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertaintySpec {
    /// Number of samples.
    pub samples: usize,
    /// Seed of the sample streams.
    pub seed: u64,
    /// Rotor speeds of the stability and unbalance analyses, Hz.
    pub speeds_hz: Vec<f64>,
    /// Rotor speeds at which the MIMO disk margin is computed, Hz (none: not computed).
    pub margin_speeds_hz: Vec<f64>,
    /// Node whose unbalance orbit and nutation peaks are reported (none: not computed).
    pub node: Option<usize>,
}

impl UncertaintySpec {
    /// Check counts and speeds before any work.
    pub fn validate(&self) -> Result<()> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(Error::out_of_range(
                "samples",
                self.samples as f64,
                format!("1…{MAX_SAMPLES}"),
            ));
        }
        if self.speeds_hz.is_empty() {
            return Err(Error::invalid("speeds", "at least one rotor speed is needed"));
        }
        for &s in self.speeds_hz.iter().chain(&self.margin_speeds_hz) {
            crate::error::require_in_range("rotor speed (Hz)", s, 0.0, 1e6)?;
        }
        Ok(())
    }
}

/// The analyses of one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleOutcome {
    /// Sample index (0-based).
    pub index: usize,
    /// The drawn values of the uncertain parameters, SI, in [`Distribution::params`] order.
    pub values: Vec<f64>,
    /// Largest Re λ of the loop over the speed grid, 1/s (< 0: stable at every speed).
    pub max_re_per_s: f64,
    /// Speed of that largest Re λ, Hz.
    pub max_re_speed_hz: f64,
    /// Smallest MIMO disk margin over the margin speeds (0 where unstable); `None` when no
    /// margin speed was asked for.
    pub min_disk_margin: Option<f64>,
    /// Peak orbit major semi-axis at the node over the speed grid, m, with its speed (Hz) and
    /// whether it lies at an end of the grid; `None` without a node.
    pub peak_major: Option<Peak>,
    /// Peak nutation angle (major semi-axis of the tilt orbit) at the node, rad.
    pub peak_nutation: Option<Peak>,
}

/// The largest value of a response over the speed grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Peak value.
    pub value: f64,
    /// Speed where it occurs on the grid, Hz.
    pub speed_hz: f64,
    /// The peak is the first or last grid point: the true maximum may lie beyond the range.
    pub at_edge: bool,
}

impl SampleOutcome {
    /// The sample's loop is stable at every speed of the grid.
    pub fn stable(&self) -> bool {
        self.max_re_per_s < 0.0
    }
}

fn grid_peak(speeds_hz: &[f64], values: &[f64]) -> Peak {
    let (k, v) = values
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    Peak {
        value: v,
        speed_hz: speeds_hz[k],
        at_edge: values.len() > 1 && (k == 0 || k + 1 == values.len()),
    }
}

/// What [`analyse`] finds for one sample: worst Re λ and its speed, smallest disk margin, and
/// the orbit and nutation peaks.
type Analysis = (f64, f64, Option<f64>, Option<Peak>, Option<Peak>);

/// The analysis of one sample with actuator `act` (no parallelism inside; deterministic).
fn analyse(
    rotor: &RotorModel,
    act: &ActuatorParams,
    gain: Option<&Mat<f64>>,
    extra: &[OutputRow],
    spec: &UncertaintySpec,
) -> Result<Analysis> {
    let mut worst = (f64::NEG_INFINITY, spec.speeds_hz[0]);
    for &s in &spec.speeds_hz {
        let ev = eigenvalues(rotor, act, gain, s)?;
        let m = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        if m > worst.0 {
            worst = (m, s);
        }
    }
    let min_dm = if spec.margin_speeds_hz.is_empty() {
        None
    } else {
        let mut dm = f64::INFINITY;
        for &s in &spec.margin_speeds_hz {
            let v = match gain {
                Some(k) => {
                    let ev = eigenvalues(rotor, act, Some(k), s)?;
                    if ev.iter().any(|l| l.re >= 0.0) {
                        0.0
                    } else {
                        loop_margins(rotor, act, k, s, &MarginGrid::default())?
                            .mimo_disk_margin
                            .value
                    }
                }
                // Open loop: there is no loop to perturb.
                None => f64::INFINITY,
            };
            dm = dm.min(v);
        }
        Some(dm)
    };
    let (pm, pt) = if extra.is_empty() {
        (None, None)
    } else {
        let r = unbalance_response(rotor, act, gain, extra, &spec.speeds_hz, &NoProgress)?;
        let major: Vec<f64> = r.outputs.iter().map(|o| ellipse_major(o[6], o[7])).collect();
        let nutation: Vec<f64> = r.outputs.iter().map(|o| ellipse_major(o[8], o[9])).collect();
        (
            Some(grid_peak(&spec.speeds_hz, &major)),
            Some(grid_peak(&spec.speeds_hz, &nutation)),
        )
    };
    Ok((worst.0, worst.1, min_dm, pm, pt))
}

/// Run samples `indices` (any sub-range of `0..spec.samples`), in parallel over samples. The
/// nominal actuator supplies every parameter the distribution leaves fixed. `known` are the
/// rotor's known physical output rows (the example's runner); `spec.node` selects the node.
#[allow(clippy::too_many_arguments)]
pub fn run_samples(
    rotor: &RotorModel,
    nominal: &ActuatorParams,
    known: &[OutputRow],
    gain: Option<&Mat<f64>>,
    dist: &Distribution,
    spec: &UncertaintySpec,
    indices: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<SampleOutcome>> {
    spec.validate()?;
    if indices.end > spec.samples || indices.start > indices.end {
        return Err(Error::invalid(
            "sample range",
            format!(
                "{}..{} is not inside 0..{}",
                indices.start, indices.end, spec.samples
            ),
        ));
    }
    nominal.validate()?;
    if let Some(k) = gain {
        super::coupled::check_gain_shape(k)?;
    }
    let extra = match spec.node {
        Some(n) => node_outputs(rotor, known, n)?,
        None => Vec::new(),
    };
    super::coupled::check_compatible(rotor, nominal, &extra)?;
    let params = dist.params();
    indices
        .into_par_iter()
        .map(|i| {
            let values = dist.draw(spec.seed, i);
            let mut act = *nominal;
            for (p, v) in params.iter().zip(&values) {
                p.set(&mut act, *v);
            }
            act.validate()
                .map_err(|e| Error::invalid(format!("sample {i}"), e.to_string()))?;
            let (max_re, at, dm, pm, pt) = analyse(rotor, &act, gain, &extra, spec)
                .map_err(|e| Error::numerical(format!("sample {i}"), e.to_string()))?;
            progress.inc(1);
            Ok(SampleOutcome {
                index: i,
                values,
                max_re_per_s: max_re,
                max_re_speed_hz: at,
                min_disk_margin: dm,
                peak_major: pm,
                peak_nutation: pt,
            })
        })
        .collect()
}

/// Quantiles and extremes of one metric over the samples it applies to.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricSummary {
    /// Column name of the metric.
    pub name: String,
    /// Samples counted (the stable ones for the unbalance peaks: an unstable loop has no steady
    /// response).
    pub count: usize,
    /// Smallest value.
    pub min: f64,
    /// 5 % quantile (linear interpolation between order statistics, as numpy's default).
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Indices of the (up to) five worst samples, worst first (largest, or smallest for the disk
    /// margin).
    pub worst: Vec<usize>,
}

/// The summary of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertaintySummary {
    /// Samples analysed.
    pub samples: usize,
    /// The uncertain parameters (TOML field names).
    pub params: Vec<String>,
    /// Samples unstable at some speed of the grid.
    pub unstable: usize,
    /// Estimated probability of instability, `unstable / samples`.
    pub p_unstable: f64,
    /// Wilson score 95 % interval of that probability.
    pub p_unstable_ci95: [f64; 2],
    /// Samples whose smallest disk margin is below [`DISK_MARGIN_FLOOR`] (None without margins).
    pub disk_margin_below_floor: Option<usize>,
    /// Per-metric quantiles.
    pub metrics: Vec<MetricSummary>,
}

/// Disk margin below which a sample is counted as poorly robust (the floor of the design checks).
pub const DISK_MARGIN_FLOOR: f64 = 0.3;

/// Wilson score interval for `k` successes out of `n` at 95 %.
pub fn wilson_ci95(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = crate::ident::fit::Z_975;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let den = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / den;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / den;
    // At k = 0 (k = n) the lower (upper) end is exactly 0 (1); the formula leaves rounding there.
    let lo = if k == 0.0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if k == n { 1.0 } else { (centre + half).min(1.0) };
    [lo, hi]
}

/// Quantile `q` of sorted values by linear interpolation (numpy's default "linear" method).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn metric(name: &str, items: &[(usize, f64)], smaller_is_worse: bool) -> MetricSummary {
    let mut v: Vec<f64> = items.iter().map(|x| x.1).collect();
    v.sort_by(f64::total_cmp);
    let mut w = items.to_vec();
    if smaller_is_worse {
        w.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    } else {
        w.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    }
    MetricSummary {
        name: name.into(),
        count: v.len(),
        min: v.first().copied().unwrap_or(f64::NAN),
        q05: quantile_sorted(&v, 0.05),
        q50: quantile_sorted(&v, 0.5),
        q95: quantile_sorted(&v, 0.95),
        max: v.last().copied().unwrap_or(f64::NAN),
        mean: if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        },
        worst: w.iter().take(5).map(|x| x.0).collect(),
    }
}

/// Summarise outcomes (in any order; sorted by index first, so the result does not depend on
/// how they were gathered).
pub fn summarize(dist: &Distribution, outcomes: &[SampleOutcome]) -> UncertaintySummary {
    let mut o: Vec<&SampleOutcome> = outcomes.iter().collect();
    o.sort_by_key(|s| s.index);
    let n = o.len();
    let unstable = o.iter().filter(|s| !s.stable()).count();
    let mut metrics = vec![metric(
        "max_re_per_s",
        &o.iter().map(|s| (s.index, s.max_re_per_s)).collect::<Vec<_>>(),
        false,
    )];
    let dm: Vec<(usize, f64)> = o
        .iter()
        .filter_map(|s| s.min_disk_margin.map(|d| (s.index, d)))
        .collect();
    let below = if o.iter().any(|s| s.min_disk_margin.is_some()) {
        metrics.push(metric("min_disk_margin", &dm, true));
        Some(dm.iter().filter(|x| x.1 < DISK_MARGIN_FLOOR).count())
    } else {
        None
    };
    for (name, get) in [
        (
            "peak_major_m",
            (|s: &SampleOutcome| s.peak_major) as fn(&SampleOutcome) -> Option<Peak>,
        ),
        ("peak_nutation_rad", |s: &SampleOutcome| s.peak_nutation),
    ] {
        let v: Vec<(usize, f64)> = o
            .iter()
            .filter(|s| s.stable())
            .filter_map(|s| get(s).map(|p| (s.index, p.value)))
            .collect();
        if o.iter().any(|s| get(s).is_some()) {
            metrics.push(metric(name, &v, false));
        }
    }
    UncertaintySummary {
        samples: n,
        params: dist.params().iter().map(|p| p.field().to_string()).collect(),
        unstable,
        p_unstable: if n > 0 {
            unstable as f64 / n as f64
        } else {
            f64::NAN
        },
        p_unstable_ci95: wilson_ci95(unstable, n),
        disk_margin_below_floor: below,
        metrics,
    }
}

/// The outcomes as a table: `sample`, one column per uncertain parameter (TOML field name),
/// `max_re_per_s, max_re_speed_hz, stable`, then `min_disk_margin` and the peak columns
/// (`peak_major_m, peak_major_speed_hz, peak_major_at_edge, peak_nutation_rad, …`) where computed.
/// Booleans are 0/1.
pub fn outcome_table(dist: &Distribution, outcomes: &[SampleOutcome]) -> crate::io::CsvTable {
    let mut header: Vec<String> = vec!["sample".into()];
    header.extend(dist.params().iter().map(|p| p.field().to_string()));
    header.extend(["max_re_per_s", "max_re_speed_hz", "stable"].map(String::from));
    let with_dm = outcomes.iter().any(|s| s.min_disk_margin.is_some());
    let with_peaks = outcomes.iter().any(|s| s.peak_major.is_some());
    if with_dm {
        header.push("min_disk_margin".into());
    }
    if with_peaks {
        for p in ["peak_major", "peak_nutation"] {
            let unit = if p == "peak_major" { "m" } else { "rad" };
            header.push(format!("{p}_{unit}"));
            header.push(format!("{p}_speed_hz"));
            header.push(format!("{p}_at_edge"));
        }
    }
    let mut t = crate::io::CsvTable::new(&header);
    let mut o: Vec<&SampleOutcome> = outcomes.iter().collect();
    o.sort_by_key(|s| s.index);
    for s in o {
        let mut row = vec![s.index as f64];
        row.extend(&s.values);
        row.extend([s.max_re_per_s, s.max_re_speed_hz, f64::from(u8::from(s.stable()))]);
        if with_dm {
            row.push(s.min_disk_margin.unwrap_or(f64::NAN));
        }
        if with_peaks {
            for p in [s.peak_major, s.peak_nutation] {
                let p = p.unwrap_or(Peak {
                    value: f64::NAN,
                    speed_hz: f64::NAN,
                    at_edge: false,
                });
                row.extend([p.value, p.speed_hz, f64::from(u8::from(p.at_edge))]);
            }
        }
        t.push(row);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_streams_are_split_invariant_and_distinct() {
        let d = Distribution::Ranges(vec![ParamRange {
            param: Param::CL,
            min: 1.0,
            max: 2.0,
            spread: Spread::Uniform,
        }]);
        let a = d.draw(7, 3);
        assert_eq!(a, d.draw(7, 3));
        assert_ne!(a, d.draw(7, 4));
        assert_ne!(a, d.draw(8, 3));
        assert!((1.0..=2.0).contains(&a[0]));
    }

    #[test]
    fn wilson_interval_known_values() {
        // 0 of 100: upper bound z²/(n+z²) = 3.8415/103.8415.
        let [lo, hi] = wilson_ci95(0, 100);
        assert_eq!(lo, 0.0);
        let z2 = crate::ident::fit::Z_975.powi(2);
        assert!((hi - z2 / (100.0 + z2)).abs() < 1e-15);
        // 50 of 100: centre 0.5, half-width 0.0962 (textbook value 0.4038…0.5962).
        let [lo, hi] = wilson_ci95(50, 100);
        assert!(
            (lo - 0.403_831).abs() < 1e-6 && (hi - 0.596_169).abs() < 1e-6,
            "{lo} {hi}"
        );
    }

    #[test]
    fn quantiles_match_numpy_linear() {
        // numpy.quantile([1, 2, 3, 4], [0.05, 0.5, 0.95]) = [1.15, 2.5, 3.85]
        let v = [1.0, 2.0, 3.0, 4.0];
        assert!((quantile_sorted(&v, 0.05) - 1.15).abs() < 1e-15);
        assert!((quantile_sorted(&v, 0.5) - 2.5).abs() < 1e-15);
        assert!((quantile_sorted(&v, 0.95) - 3.85).abs() < 1e-15);
    }

    #[test]
    fn cholesky_reproduces_covariance_and_accepts_perfect_correlation() {
        let a = Mat::from_fn(3, 3, |i, j| {
            [[4.0, 2.0, 0.4], [2.0, 2.0, 0.1], [0.4, 0.1, 1.0]][i][j]
        });
        let l = cholesky_psd(&a).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| l[i][k] * l[j][k]).sum();
                assert!((s - a[(i, j)]).abs() < 1e-14);
            }
        }
        let sing = Mat::from_fn(2, 2, |_, _| 1.0);
        assert!(cholesky_psd(&sing).is_some());
        let neg = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 1.5 });
        assert!(cholesky_psd(&neg).is_none());
    }

    #[test]
    fn lognormal_draws_have_the_stated_moments() {
        // ln θ ~ N(ln 2, 0.1²) and N(ln 3, 0.2²) with correlation 0.5: check the sample mean
        // and covariance of ln θ over 20 000 draws (standard error of the mean 7e-4 / 1.4e-3).
        let report = r#"{"fitted": {"xi_v":0.55,"omega_v_rad_s":1950.0,"k_pq_m5_per_n_s":4.23e-12,
          "k_v_m3_per_v_s":1.96e-5,"a_star_m2":6.54e-4,"k_star_m5_per_n":4.25e-14,
          "c_l_n_per_m":1.63e6,"mass_kg":3.41,"u_v0_v":1.0},
          "estimates":[{"name":"c_l_n_per_m","estimate":2.0,"rel_std_error":0.1},
                       {"name":"k_pq_m5_per_n_s","estimate":3.0,"rel_std_error":0.2}],
          "correlation":[[1.0,0.5],[0.5,1.0]]}"#;
        let (d, _) = Distribution::from_report_json(report, "r.json").unwrap();
        let n = 20_000;
        let x: Vec<Vec<f64>> = (0..n)
            .map(|i| d.draw(1, i).iter().map(|v| v.ln()).collect())
            .collect();
        let mean = |k: usize| x.iter().map(|r| r[k]).sum::<f64>() / n as f64;
        let (m0, m1) = (mean(0), mean(1));
        assert!((m0 - 2f64.ln()).abs() < 4.0 * 0.1 / (n as f64).sqrt());
        assert!((m1 - 3f64.ln()).abs() < 4.0 * 0.2 / (n as f64).sqrt());
        let cov = x.iter().map(|r| (r[0] - m0) * (r[1] - m1)).sum::<f64>() / (n - 1) as f64;
        // Target 0.5·0.1·0.2 = 0.01; its sampling SE is about 0.02·sqrt(1.25/n) = 1.6e-4.
        assert!((cov - 0.01).abs() < 8e-4, "{cov}");
    }
}
