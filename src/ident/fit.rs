//! Fit of actuator parameters to measured FRFs of x_L and ΔP_V (paper §5: c_L, K_pq, K_v, K*
//! determined by comparing measured transfer functions with eq. 16–17).
//!
//! - Parameters θ = ln(value) of any chosen subset ([`Param`]); the others stay at the
//!   starting values. Fitting logarithms keeps every parameter positive.
//! - Residuals per frequency and output, weighted by the inverse variance of the H1 estimate,
//!   w = γ² / ((1 − γ²)|Ĥ|²) (Bendat & Piersol: Var Ĥ ∝ (1 − γ²)|H|²/γ²), or 1/|Ĥ|² without
//!   coherence: `complex` r = √w (H(θ) − Ĥ); `log` r = √w' ln(H(θ)/Ĥ) (log-magnitude and phase);
//!   `log-mag` only ln|H(θ)| − ln|Ĥ| (for data whose phase is unreliable), w' = γ²/(1 − γ²).
//! - Levenberg–Marquardt ([`super::lm`]) from several starts (the given start and random
//!   log-uniform perturbations up to a factor 3); the lowest cost wins.
//! - Covariance of θ̂ by the sandwich J⁺ᵀ M J⁺ with a truncated-kernel (Newey–West style) meat
//!   over `correlated_bins` neighbouring frequencies, because Welch estimates at adjacent bins
//!   are correlated by the window (Hann: correlation ≈ 0.44 at one bin). Standard errors of the
//!   values by the delta method, 95 % intervals exp(θ̂ ± 1.96 SE) (always positive).
//! - Warnings when a parameter is poorly determined (relative SE > 30 %), when two are almost
//!   collinear (|r| > 0.98), when the model is insensitive to some parameter combination in the
//!   band, or when the starts disagree.

use super::data::FrfData;
use super::lm::{levenberg_marquardt, LmOptions, Residuals};
use super::model::{measured_model, InputHold, Output, Param};
use crate::actuator::{ActuatorParams, ModelKind};
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::rng::Xoshiro256;
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// Form of the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Residual {
    /// Weighted complex difference (default).
    Complex,
    /// Weighted complex logarithm of the ratio: log-magnitude and phase.
    Log,
    /// Log-magnitude only.
    LogMag,
}

impl std::str::FromStr for Residual {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "complex" => Ok(Residual::Complex),
            "log" => Ok(Residual::Log),
            "log-mag" => Ok(Residual::LogMag),
            other => Err(Error::invalid(
                "residual",
                format!("`{other}` is not a residual form; use complex, log or log-mag"),
            )),
        }
    }
}

/// Settings of a fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitOptions {
    /// Parameters to fit; the others keep their starting values.
    pub free: Vec<Param>,
    /// Model fitted: full (eq. 13/16 with the valve PT2) or simplified (F_valve = 1).
    pub kind: ModelKind,
    /// Residual form.
    pub residual: Residual,
    /// Lowest frequency used, Hz; default 3 bins above DC for Welch data, else the first point.
    pub fmin_hz: Option<f64>,
    /// Highest frequency used, Hz; default 0.45 fs when the sample rate is known, else the last.
    pub fmax_hz: Option<f64>,
    /// Number of starts (≥ 1).
    pub starts: usize,
    /// How the input was applied (zero-order hold or continuous).
    pub hold: InputHold,
    /// Weight by coherence when available.
    pub coherence_weighting: bool,
    /// Seed of the random starts.
    pub seed: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            free: Param::PAPER_FREE.to_vec(),
            kind: ModelKind::Full,
            residual: Residual::Complex,
            fmin_hz: None,
            fmax_hz: None,
            starts: 6,
            hold: InputHold::Continuous,
            coherence_weighting: true,
            seed: 1,
        }
    }
}

/// Estimate of one parameter.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ParamEstimate {
    /// TOML field name.
    pub name: String,
    /// Starting value.
    pub start: f64,
    /// Estimate.
    pub estimate: f64,
    /// Standard error of the estimate (delta method from the log-parameter).
    pub std_error: f64,
    /// Relative standard error = standard error of ln(value).
    pub rel_std_error: f64,
    /// 95 % interval, exp(ln θ̂ ± 1.96 SE).
    pub ci95: [f64; 2],
}

/// Outcome of one start.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StartOutcome {
    /// Starting values of the free parameters.
    pub start: Vec<f64>,
    /// Final cost ½‖r‖².
    pub cost: f64,
    /// Accepted LM steps.
    pub iterations: usize,
    /// LM met a stopping test.
    pub converged: bool,
    /// Run to convergence and compared (false: abandoned after the screening iterations
    /// because its cost stayed far above the best start's).
    pub kept: bool,
}

/// One weighted residual of the best fit (for the residual plot): unit variance when the model
/// is right and the data are Welch estimates made here.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct WeightedResidual {
    /// Frequency, Hz.
    pub freq_hz: f64,
    /// Output: `x` (x_L) or `p` (ΔP_V).
    pub output: char,
    /// Real part (log-magnitude for the log forms).
    pub re: f64,
    /// Imaginary part (phase for `log`; 0 for `log-mag`).
    pub im: f64,
    /// Relative error |H(θ̂) − Ĥ|/|Ĥ| there.
    pub rel_error: f64,
}

/// Refit with the other input hold (zero-order hold ↔ continuous), for the hint naming the
/// better one.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct HoldComparison {
    /// The other hold was a zero-order hold.
    pub other_is_zoh: bool,
    /// RMS weighted residual of the refit with the other hold.
    pub other_rms_weighted_residual: f64,
}

/// Result of [`fit`].
#[derive(Debug, Clone, serde::Serialize)]
pub struct FitResult {
    /// All parameters, the free ones at their estimates.
    pub fitted: ActuatorParams,
    /// The free parameters.
    pub estimates: Vec<ParamEstimate>,
    /// Correlation matrix of the estimates (order of `estimates`).
    pub correlation: Vec<Vec<f64>>,
    /// Final cost ½‖r‖² of the best start.
    pub cost: f64,
    /// ‖r‖ of the best start.
    pub residual_norm: f64,
    /// RMS of the weighted residuals; for Welch data ≈ 1 when the misfit is at the noise level.
    pub rms_weighted_residual: f64,
    /// RMS of |H(θ̂) − Ĥ| / |Ĥ| over the points used.
    pub rms_relative_error: f64,
    /// Frequency band used, Hz.
    pub band_hz: [f64; 2],
    /// Frequency points used.
    pub n_frequencies: usize,
    /// Scalar residuals.
    pub n_residuals: usize,
    /// Each start.
    pub starts: Vec<StartOutcome>,
    /// Warnings for the user (identifiability, convergence).
    pub warnings: Vec<String>,
    /// Settings.
    pub options: FitOptions,
    /// Window smoothing applied to the model, Hz (0 = none).
    pub window_sigma_hz: f64,
    /// Whiteness test of the residuals.
    pub whiteness: super::verdict::Whiteness,
    /// The fit refitted with the other input hold, when the sample rate is known.
    pub hold_comparison: Option<HoldComparison>,
    /// How far the fit can be trusted: the checks of [`super::verdict`] and hints.
    pub verdict: crate::verdict::Verdict,
    /// The weighted residuals of the best start.
    pub residuals: Vec<WeightedResidual>,
}

struct Point {
    /// Index of the frequency in the data grid.
    bin: usize,
    freq_hz: f64,
    /// (output index 0 = x, 1 = p, measured value, √weight)
    meas: Vec<(usize, Complex64, f64)>,
}

struct Problem<'a> {
    base: ActuatorParams,
    opts: &'a FitOptions,
    sigma_hz: f64,
    points: Vec<Point>,
}

impl Problem<'_> {
    fn params(&self, theta: &[f64]) -> ActuatorParams {
        let mut p = self.base;
        for (q, t) in self.opts.free.iter().zip(theta) {
            q.set(&mut p, t.exp());
        }
        p
    }

    fn per_point(&self) -> usize {
        match self.opts.residual {
            Residual::LogMag => 1,
            _ => 2,
        }
    }
}

impl Residuals for Problem<'_> {
    fn n_params(&self) -> usize {
        self.opts.free.len()
    }

    fn eval(&self, theta: &[f64]) -> Result<(Vec<f64>, Mat<f64>)> {
        let p = self.params(theta);
        p.validate()?;
        let np = self.n_params();
        let k = self.per_point();
        let n: usize = self.points.iter().map(|pt| pt.meas.len() * k).sum();
        let mut r = Vec::with_capacity(n);
        let mut j = Mat::<f64>::zeros(n, np);
        let mut row = 0;
        for pt in &self.points {
            let (h, dh) = measured_model(
                &p,
                self.opts.kind,
                self.opts.hold,
                self.sigma_hz,
                pt.freq_hz,
                &self.opts.free,
            );
            for &(o, meas, sw) in &pt.meas {
                match self.opts.residual {
                    Residual::Complex => {
                        let d = (h[o] - meas) * sw;
                        r.extend([d.re, d.im]);
                        for c in 0..np {
                            let g = dh[o][c] * sw;
                            j[(row, c)] = g.re;
                            j[(row + 1, c)] = g.im;
                        }
                    }
                    Residual::Log | Residual::LogMag => {
                        let d = (h[o] / meas).ln() * sw;
                        r.push(d.re);
                        if k == 2 {
                            r.push(d.im);
                        }
                        for c in 0..np {
                            let g = dh[o][c] / h[o] * sw;
                            j[(row, c)] = g.re;
                            if k == 2 {
                                j[(row + 1, c)] = g.im;
                            }
                        }
                    }
                }
                row += k;
            }
        }
        if r.iter().any(|v| !v.is_finite()) {
            return Err(Error::numerical("fit", "non-finite residual"));
        }
        Ok((r, j))
    }
}

/// 97.5 % quantile of the standard normal distribution.
pub const Z_975: f64 = 1.959963984540054;

fn build_points(data: &FrfData, opts: &FitOptions, band: [f64; 2]) -> Vec<Point> {
    let mut pts = Vec::new();
    for (k, &f) in data.freqs_hz.iter().enumerate() {
        if !(f >= band[0] && f <= band[1] && f > 0.0) {
            continue;
        }
        let mut meas = Vec::new();
        for m in &data.outputs {
            let h = m.h[k];
            let mag2 = h.norm_sqr();
            if !(mag2 > 0.0 && mag2.is_finite()) {
                continue;
            }
            let coh = match (&m.coherence, opts.coherence_weighting) {
                (Some(c), true) => Some(c[k]),
                _ => None,
            };
            // Inverse variance of Ĥ up to a common factor; 1 − γ² floored at 1e-10 so that
            // noise-free data (γ² = 1 to rounding) keep finite, relative weights.
            let w_rel = match coh {
                Some(g) if g <= 0.0 => 0.0,
                Some(g) => g / (1.0 - g).max(1e-10),
                None => 1.0,
            };
            if w_rel == 0.0 {
                continue;
            }
            // × 2 n_d: then each real residual has unit variance for Welch data, so the RMS
            // weighted residual ≈ 1 means "fitted to the noise level".
            let w_rel = w_rel * 2.0 * data.n_segments.unwrap_or(1) as f64;
            let w = match opts.residual {
                Residual::Complex => w_rel / mag2,
                _ => w_rel,
            };
            let o = match m.output {
                Output::X => 0,
                Output::P => 1,
            };
            meas.push((o, h, w.sqrt()));
        }
        if !meas.is_empty() {
            pts.push(Point {
                bin: k,
                freq_hz: f,
                meas,
            });
        }
    }
    pts
}

fn default_band(data: &FrfData, opts: &FitOptions) -> Result<[f64; 2]> {
    let f = &data.freqs_hz;
    if f.is_empty() {
        return Err(Error::invalid("FRF data", "no frequencies"));
    }
    let lo = match opts.fmin_hz {
        Some(v) => v,
        None => match (data.n_segments, f.len() > 3) {
            (Some(_), true) => 3.0 * (f[1] - f[0]),
            _ => f.iter().copied().find(|v| *v > 0.0).unwrap_or(f[0]),
        },
    };
    let hi = match (opts.fmax_hz, data.sample_rate_hz) {
        (Some(v), _) => v,
        (None, Some(fs)) => 0.45 * fs,
        (None, None) => f[f.len() - 1],
    };
    for (name, v) in [("fmin_hz", lo), ("fmax_hz", hi)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(name, format!("{v} must be finite and ≥ 0")));
        }
    }
    if lo >= hi {
        return Err(Error::invalid(
            "frequency band",
            format!("fmin {lo} Hz must be below fmax {hi} Hz"),
        ));
    }
    Ok([lo, hi])
}

/// Covariance of θ̂ for residuals that are stationary along the frequency axis but correlated
/// between neighbouring bins (Welch windows): Cov = (JᵀJ)⁻¹ (Σ_k,l J_kᵀ C_l J_{k+l}) (JᵀJ)⁻¹,
/// where J_k are the rows of frequency bin k and C_l the covariance between the residuals of
/// bins l apart, pooled over all bins (so it is estimated from thousands of pairs, not from the
/// few bins that carry the information about one parameter — a residual-by-residual HAC
/// sandwich is biased low there because Jᵀr = 0 at the optimum).
fn stationary_covariance(
    j: &Mat<f64>,
    r: &[f64],
    rows: &[(usize, usize)],
    n_types: usize,
    lag: usize,
) -> Result<Mat<f64>> {
    let p = j.ncols();
    let n = r.len();
    // rows[i] = (bin, type); index (bin, type) → row.
    let max_bin = rows.iter().map(|x| x.0).max().unwrap_or(0);
    let mut at = vec![vec![usize::MAX; n_types]; max_bin + 1];
    for (i, &(b, t)) in rows.iter().enumerate() {
        at[b][t] = i;
    }
    let bread = j.transpose() * j;
    let inv = bread.partial_piv_lu().solve(Mat::<f64>::identity(p, p));
    let mut meat = Mat::<f64>::zeros(p, p);
    for l in 0..=lag.min(max_bin) {
        // Pooled covariance C_l[a][b] = mean r(k, a) r(k + l, b).
        let mut c = vec![vec![0.0; n_types]; n_types];
        for (ta, row) in c.iter_mut().enumerate() {
            for (tb, cell) in row.iter_mut().enumerate() {
                let (mut acc, mut cnt) = (0.0, 0usize);
                for k in 0..=max_bin - l {
                    let (ia, ib) = (at[k][ta], at[k + l][tb]);
                    if ia != usize::MAX && ib != usize::MAX {
                        acc += r[ia] * r[ib];
                        cnt += 1;
                    }
                }
                *cell = if cnt > 0 { acc / cnt as f64 } else { 0.0 };
            }
        }
        for k in 0..=max_bin - l {
            for (ta, crow) in c.iter().enumerate() {
                let ia = at[k][ta];
                if ia == usize::MAX {
                    continue;
                }
                for (tb, &cab) in crow.iter().enumerate() {
                    let ib = at[k + l][tb];
                    if ib == usize::MAX || cab == 0.0 {
                        continue;
                    }
                    for a in 0..p {
                        for b in 0..p {
                            let v = j[(ia, a)] * cab * j[(ib, b)];
                            meat[(a, b)] += v;
                            if l > 0 {
                                meat[(b, a)] += v;
                            }
                        }
                    }
                }
            }
        }
    }
    let dof = n as f64 / (n as f64 - p as f64).max(1.0);
    let cov = &inv * &meat * &inv;
    let cov = Mat::<f64>::from_fn(p, p, |a, b| cov[(a, b)] * dof);
    if (0..p).any(|a| !(cov[(a, a)].is_finite() && cov[(a, a)] >= 0.0)) {
        return Err(Error::numerical(
            "fit covariance",
            "JᵀJ is singular: some free parameter has no influence on the data",
        ));
    }
    Ok(cov)
}

/// Fit the free parameters of `start` to the measured FRFs.
///
/// ```
/// use hydrorotor::actuator::ActuatorParams;
/// use hydrorotor::ident::fit::{fit, FitOptions};
/// use hydrorotor::ident::model::InputHold;
/// use hydrorotor::ident::spectral::WelchOptions;
/// use hydrorotor::ident::synthetic::{noise_excited_record, NoiseTest};
/// use hydrorotor::progress::NoProgress;
/// // A synthetic noise test of the Fig. 6 actuator (8 s at 1024 Hz, ZOH input, 1 % sensor noise).
/// let truth = ActuatorParams::paper_fig6();
/// let test = NoiseTest { sample_rate_hz: 1024.0, n_samples: 1 << 13, ..NoiseTest::paper_default(3) };
/// let (_, frf) = noise_excited_record(&truth, &test).unwrap().estimate_frf(&WelchOptions::new(512)).unwrap();
/// let opts = FitOptions {
///     fmin_hz: Some(2.0),
///     fmax_hz: Some(450.0),
///     hold: InputHold::ZeroOrderHold { sample_rate_hz: 1024.0 },
///     ..FitOptions::default()
/// };
/// let res = fit(&frf, &truth, &opts, &NoProgress).unwrap();
/// for e in &res.estimates {
///     // c_L, K_pq, K_v, K* back within 4 standard errors of the truth
///     assert!((e.estimate - e.start).abs() < 4.0 * e.std_error + 1e-12 * e.start.abs(), "{e:?}");
/// }
/// ```
pub fn fit(
    data: &FrfData,
    start: &ActuatorParams,
    opts: &FitOptions,
    progress: &dyn Progress,
) -> Result<FitResult> {
    start.validate()?;
    if opts.free.is_empty() {
        return Err(Error::invalid("free", "no parameter to fit"));
    }
    if opts.starts == 0 {
        return Err(Error::invalid("starts", "at least one start is needed"));
    }
    let band = default_band(data, opts)?;
    let points = build_points(data, opts, band);
    let np = opts.free.len();
    let n_meas: usize = points.iter().map(|p| p.meas.len()).sum();
    if n_meas * 2 <= np + 1 {
        return Err(Error::invalid(
            "frequency band",
            format!(
                "only {} usable frequency points in {:.4}–{:.4} Hz for {np} free parameters (points need coherence > 0 and a non-zero FRF)",
                points.len(),
                band[0],
                band[1]
            ),
        ));
    }
    let sigma_hz = data.window_sigma_hz.unwrap_or(0.0);
    let problem = Problem {
        base: *start,
        opts,
        sigma_hz,
        points,
    };
    let theta0: Vec<f64> = opts.free.iter().map(|q| q.get(start).ln()).collect();
    let mut rng = Xoshiro256::seed_from_u64(opts.seed);
    let lm_opts = LmOptions::default();
    // Screening: the given start runs to convergence; each random start gets SCREEN_ITER steps
    // and is continued to convergence only if its cost is then within KEEP_FACTOR of the best
    // (otherwise abandoned: it is heading for another, worse minimum or crawling along a
    // valley, and would not be chosen anyway).
    const SCREEN_ITER: usize = 25;
    const KEEP_FACTOR: f64 = 1.5;
    let screen = LmOptions {
        max_iter: SCREEN_ITER,
        ..lm_opts
    };
    let mut runs: Vec<(Vec<f64>, super::lm::LmResult)> = Vec::new();
    for s in 0..opts.starts {
        let th: Vec<f64> = if s == 0 {
            theta0.clone()
        } else {
            theta0
                .iter()
                .map(|t| t + 3f64.ln() * rng.uniform_in(-1.0, 1.0))
                .collect()
        };
        let res = levenberg_marquardt(&problem, &th, if s == 0 { &lm_opts } else { &screen });
        if let Ok(r) = res {
            runs.push((th, r));
        } // else: this start is outside the valid parameter region
    }
    let screened_best = runs.iter().map(|(_, r)| r.cost).fold(f64::INFINITY, f64::min);
    let mut best: Option<super::lm::LmResult> = None;
    let mut outcomes = Vec::new();
    for (th, mut res) in runs {
        let mut kept = true;
        if !res.converged {
            if res.cost <= KEEP_FACTOR * screened_best {
                let more = levenberg_marquardt(&problem, &res.theta, &lm_opts)?;
                let it = res.iterations + more.iterations;
                res = more;
                res.iterations = it;
            } else {
                kept = false;
            }
        }
        progress.inc(1);
        outcomes.push(StartOutcome {
            start: th.iter().map(|t| t.exp()).collect(),
            cost: res.cost,
            iterations: res.iterations,
            converged: res.converged,
            kept,
        });
        if kept && best.as_ref().map(|b| res.cost < b.cost).unwrap_or(true) {
            best = Some(res);
        }
    }
    let best = best.ok_or_else(|| Error::numerical("fit", "no start gave finite residuals"))?;
    let k = problem.per_point();
    let mut rows = Vec::with_capacity(best.residuals.len());
    for pt in &problem.points {
        for &(o, _, _) in &pt.meas {
            for c in 0..k {
                rows.push((pt.bin, o * k + c));
            }
        }
    }
    let cov = stationary_covariance(
        &best.jacobian,
        &best.residuals,
        &rows,
        2 * k,
        data.correlated_bins + 2,
    )?;
    let fitted = problem.params(&best.theta);
    let mut estimates = Vec::new();
    for (c, q) in opts.free.iter().enumerate() {
        let se = cov[(c, c)].sqrt();
        let v = best.theta[c].exp();
        estimates.push(ParamEstimate {
            name: q.field().to_string(),
            start: q.get(start),
            estimate: v,
            std_error: v * se,
            rel_std_error: se,
            ci95: [
                (best.theta[c] - Z_975 * se).exp(),
                (best.theta[c] + Z_975 * se).exp(),
            ],
        });
    }
    let correlation: Vec<Vec<f64>> = (0..np)
        .map(|a| {
            (0..np)
                .map(|b| {
                    let d = (cov[(a, a)] * cov[(b, b)]).sqrt();
                    if d > 0.0 {
                        (cov[(a, b)] / d).clamp(-1.0, 1.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let mut warnings = identifiability_warnings(&best.jacobian, &estimates, &correlation, &opts.free, band);
    let agree = outcomes
        .iter()
        .filter(|o| o.kept && (o.cost - best.cost).abs() <= 1e-6 * best.cost.max(1e-300))
        .count();
    if opts.starts > 1 && agree < 2 {
        warnings.push(format!(
            "only {agree} of {} starts reached the best minimum: the fit may have local minima; try more starts or a better start",
            opts.starts
        ));
    }
    if !best.converged {
        warnings.push(format!(
            "the fit stopped after {} iterations without converging",
            best.iterations
        ));
    }
    let n_res = best.residuals.len();
    let residual_norm = (2.0 * best.cost).sqrt();
    let (rel_each, rel) = relative_errors(&problem, &fitted);
    let white = super::verdict::whiteness(&best.residuals, &rows, 2 * k, data.correlated_bins + 1);
    let mut residuals = Vec::with_capacity(n_res / k);
    let mut i = 0;
    for pt in &problem.points {
        for &(o, _, _) in &pt.meas {
            residuals.push(WeightedResidual {
                freq_hz: pt.freq_hz,
                output: if o == 0 { 'x' } else { 'p' },
                re: best.residuals[i],
                im: if k == 2 { best.residuals[i + 1] } else { 0.0 },
                rel_error: rel_each[residuals.len()],
            });
            i += k;
        }
    }
    let rms_weighted_residual = residual_norm / (n_res as f64).sqrt();
    // The same fit with the other input hold, from the estimate (one start): names the better.
    let hold_comparison = match (data.sample_rate_hz, opts.hold) {
        (Some(fs), hold) => {
            let other = match hold {
                InputHold::Continuous => InputHold::ZeroOrderHold { sample_rate_hz: fs },
                InputHold::ZeroOrderHold { .. } => InputHold::Continuous,
            };
            let o2 = FitOptions {
                hold: other,
                ..opts.clone()
            };
            let p2 = Problem {
                base: fitted,
                opts: &o2,
                sigma_hz,
                points: build_points(data, &o2, band),
            };
            levenberg_marquardt(&p2, &best.theta, &lm_opts)
                .ok()
                .map(|r| HoldComparison {
                    other_is_zoh: matches!(other, InputHold::ZeroOrderHold { .. }),
                    other_rms_weighted_residual: (2.0 * r.cost / r.residuals.len().max(1) as f64).sqrt(),
                })
        }
        _ => None,
    };
    let mut result = FitResult {
        fitted,
        estimates,
        correlation,
        cost: best.cost,
        residual_norm,
        rms_weighted_residual,
        rms_relative_error: rel,
        band_hz: band,
        n_frequencies: problem.points.len(),
        n_residuals: n_res,
        starts: outcomes,
        warnings,
        options: opts.clone(),
        window_sigma_hz: sigma_hz,
        whiteness: white,
        hold_comparison,
        verdict: crate::verdict::Verdict::default(),
        residuals,
    };
    result.verdict = super::verdict::fit_verdict(data, &result, &white);
    if let Some(h) = hold_comparison {
        let (this, other) = (rms_weighted_residual, h.other_rms_weighted_residual);
        if !result.verdict.passed() && other < 0.5 * this {
            result.verdict.hint(crate::verdict::Hint::about(
                if h.other_is_zoh {
                    "input_hold=zoh"
                } else {
                    "input_hold=continuous"
                },
                format!(
                    "the data fit {:.1}× better with {} (rms weighted residual {other:.3} vs {this:.3}): {}",
                    this / other,
                    if h.other_is_zoh {
                        "a zero-order-hold input"
                    } else {
                        "a continuous input"
                    },
                    if h.other_is_zoh {
                        "the input looks like a DAC staircase of the recorded samples"
                    } else {
                        "the recorded U_V looks like the continuous input"
                    }
                ),
            ));
        }
    }
    Ok(result)
}

/// Relative errors |H(θ) − Ĥ|/|Ĥ| of every measurement (points, then outputs) and their rms.
fn relative_errors(problem: &Problem, p: &ActuatorParams) -> (Vec<f64>, f64) {
    let mut s = 0.0;
    let mut n = 0usize;
    let mut each = Vec::new();
    for pt in &problem.points {
        let (h, _) = measured_model(
            p,
            problem.opts.kind,
            problem.opts.hold,
            problem.sigma_hz,
            pt.freq_hz,
            &[],
        );
        for &(o, meas, _) in &pt.meas {
            let e = ((h[o] - meas) / meas).norm_sqr();
            each.push(e.sqrt());
            s += e;
            n += 1;
        }
    }
    (each, (s / n.max(1) as f64).sqrt())
}

fn identifiability_warnings(
    j: &Mat<f64>,
    est: &[ParamEstimate],
    corr: &[Vec<f64>],
    free: &[Param],
    band: [f64; 2],
) -> Vec<String> {
    let mut w = Vec::new();
    let bandtxt = format!("{:.3}–{:.1} Hz", band[0], band[1]);
    for e in est {
        if e.rel_std_error > 0.3 {
            w.push(format!(
                "`{}` is not identifiable from the data in {bandtxt}: relative standard error {:.0} %",
                e.name,
                100.0 * e.rel_std_error
            ));
        }
    }
    for a in 0..est.len() {
        for b in a + 1..est.len() {
            if corr[a][b].abs() > 0.98 {
                w.push(format!(
                    "`{}` and `{}` are almost collinear in {bandtxt} (correlation {:+.4}): the data determine mainly a combination of them",
                    est[a].name, est[b].name, corr[a][b]
                ));
            }
        }
    }
    // Sensitivity (independent of the noise level): eigen-decomposition of the column-scaled
    // JᵀJ; a tiny eigenvalue means some combination of parameters leaves the model unchanged.
    let p = j.ncols();
    let jtj = j.transpose() * j;
    let dsc: Vec<f64> = (0..p).map(|c| jtj[(c, c)].sqrt().max(1e-300)).collect();
    let scaled = Mat::<f64>::from_fn(p, p, |a, b| jtj[(a, b)] / (dsc[a] * dsc[b]));
    if let Ok(eig) = scaled.self_adjoint_eigen(faer::Side::Lower) {
        let s = eig.S().column_vector();
        let u = eig.U();
        let lmax = (0..p).map(|i| s[i]).fold(0.0, f64::max);
        if p > 1 && s[0] < 1e-8 * lmax {
            let mut parts: Vec<(f64, &str)> = (0..p).map(|i| (u[(i, 0)].abs(), free[i].field())).collect();
            parts.sort_by(|x, y| y.0.partial_cmp(&x.0).unwrap_or(std::cmp::Ordering::Equal));
            let names: Vec<&str> = parts.iter().filter(|(v, _)| *v > 0.2).map(|(_, n)| *n).collect();
            w.push(format!(
                "the model is insensitive to a combination of {} in {bandtxt} (relative eigenvalue {:.1e}): fix some of them or widen the band",
                names.join(", "),
                s[0] / lmax
            ));
        }
    }
    w
}

/// The fitted model "as measured" (same hold and smoothing as the fit) at `freqs_hz`:
/// `[F_x, F_P]` per frequency.
pub fn model_frf(
    p: &ActuatorParams,
    kind: ModelKind,
    hold: InputHold,
    sigma_hz: f64,
    freqs_hz: &[f64],
) -> [Vec<Complex64>; 2] {
    let mut x = Vec::with_capacity(freqs_hz.len());
    let mut pr = Vec::with_capacity(freqs_hz.len());
    for &f in freqs_hz {
        let (h, _) = measured_model(p, kind, hold, sigma_hz, f, &[]);
        x.push(h[0]);
        pr.push(h[1]);
    }
    [x, pr]
}
