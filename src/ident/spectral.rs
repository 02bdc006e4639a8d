//! Welch spectral estimates from sampled records: auto- and cross-spectral densities, the H1
//! frequency-response estimate and the ordinary coherence, for one input and several outputs
//! at once (paper §5.2: x_L and ΔP_V measured against the noise voltage U_V, Fig. 8).
//!
//! Conventions are those of `scipy.signal.welch` / `csd` / `coherence`:
//! - segments of `nperseg` samples, `noverlap` overlap (default `nperseg/2`), the last partial
//!   segment dropped; number of segments `(n − noverlap) / (nperseg − noverlap)`;
//! - each segment detrended (`constant` = mean removed, default; `linear`; `none`) and
//!   multiplied by a periodic ("DFT-even") window, Hann by default;
//! - one-sided density scaling `2 / (fs Σ w²)` (DC and, for even `nperseg`, Nyquist not
//!   doubled), averaged by the mean over segments; `S_uy = mean(conj(U)·Y)`.
//!
//! H1 = S_uy / S_uu is unbiased by output noise; γ² = |S_uy|² / (S_uu S_yy).

use crate::error::{require_positive, Error, Result};
use num_complex::Complex64;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Data window applied to each segment (periodic form, as `scipy.signal.get_window`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    /// Hann, 0.5 − 0.5 cos(2πn/N) (default).
    Hann,
    /// Hamming, 0.54 − 0.46 cos(2πn/N).
    Hamming,
    /// Blackman, 0.42 − 0.5 cos(2πn/N) + 0.08 cos(4πn/N).
    Blackman,
    /// Rectangular (no window).
    Boxcar,
}

impl std::str::FromStr for Window {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "hann" => Ok(Window::Hann),
            "hamming" => Ok(Window::Hamming),
            "blackman" => Ok(Window::Blackman),
            "boxcar" => Ok(Window::Boxcar),
            other => Err(Error::invalid(
                "window",
                format!("`{other}` is not a window; use hann, hamming, blackman or boxcar"),
            )),
        }
    }
}

impl Window {
    /// The `n` window samples.
    pub fn samples(self, n: usize) -> Vec<f64> {
        let nf = n as f64;
        (0..n)
            .map(|k| {
                let x = 2.0 * PI * k as f64 / nf;
                match self {
                    Window::Hann => 0.5 - 0.5 * x.cos(),
                    Window::Hamming => 0.54 - 0.46 * x.cos(),
                    Window::Blackman => 0.42 - 0.5 * x.cos() + 0.08 * (2.0 * x).cos(),
                    Window::Boxcar => 1.0,
                }
            })
            .collect()
    }

    /// Standard deviation σ (Hz) of the normalised spectral window |W(f)|² / ∫|W|², for windows
    /// that go smoothly to zero at both ends (Hann, Blackman); `None` for windows with a jump
    /// at the ends (Hamming, boxcar), whose spectral window has no finite second moment.
    ///
    /// By Parseval, `∫ ν² |W(ν)|² dν / ∫ |W|² dν = Σ (w[n] − w[n−1])² / Σ w² · (fs / 2π)²`, with
    /// w = 0 outside the segment. For Hann this is fs / (N √3). The expected H1 estimate under
    /// white input is the true FRF smoothed by this spectral window: H + ½ H'' σ² + O(σ⁴).
    pub fn spectral_sigma_hz(self, nperseg: usize, fs_hz: f64) -> Option<f64> {
        let w = self.samples(nperseg);
        let n = w.len();
        let edge = w[0].abs().max(w[n - 1].abs());
        if edge > 50.0 / (n as f64 * n as f64) {
            return None;
        }
        let mut d2 = w[0] * w[0] + w[n - 1] * w[n - 1];
        for k in 1..n {
            d2 += (w[k] - w[k - 1]).powi(2);
        }
        let w2: f64 = w.iter().map(|v| v * v).sum();
        Some((d2 / w2).sqrt() * fs_hz / (2.0 * PI))
    }
}

/// Trend removed from each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Detrend {
    /// No detrending.
    None,
    /// Subtract the segment mean (default, as scipy).
    Constant,
    /// Subtract the least-squares straight line.
    Linear,
}

impl std::str::FromStr for Detrend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Detrend::None),
            "constant" => Ok(Detrend::Constant),
            "linear" => Ok(Detrend::Linear),
            other => Err(Error::invalid(
                "detrend",
                format!("`{other}` is not a detrend mode; use none, constant or linear"),
            )),
        }
    }
}

fn detrend_in_place(x: &mut [f64], mode: Detrend) {
    let n = x.len() as f64;
    match mode {
        Detrend::None => {}
        Detrend::Constant => {
            let m = x.iter().sum::<f64>() / n;
            x.iter_mut().for_each(|v| *v -= m);
        }
        Detrend::Linear => {
            // Least squares a + b (k − k̄).
            let kbar = (n - 1.0) / 2.0;
            let m = x.iter().sum::<f64>() / n;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, v) in x.iter().enumerate() {
                let dk = k as f64 - kbar;
                sxy += dk * (v - m);
                sxx += dk * dk;
            }
            let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
            for (k, v) in x.iter_mut().enumerate() {
                *v -= m + b * (k as f64 - kbar);
            }
        }
    }
}

/// Settings of a Welch estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WelchOptions {
    /// Samples per segment (≥ 8). The frequency resolution is fs / nperseg.
    pub nperseg: usize,
    /// Overlap in samples; `None` means `nperseg / 2`.
    pub noverlap: Option<usize>,
    /// Data window.
    pub window: Window,
    /// Detrending of each segment.
    pub detrend: Detrend,
}

impl WelchOptions {
    /// Hann window, 50 % overlap, constant detrend, the given segment length.
    pub fn new(nperseg: usize) -> Self {
        WelchOptions {
            nperseg,
            noverlap: None,
            window: Window::Hann,
            detrend: Detrend::Constant,
        }
    }

    /// A default segment length for a record of `n` samples: the largest power of two that
    /// still gives at least 16 averages with 50 % overlap (at least 64, at most 65 536).
    pub fn default_nperseg(n: usize) -> usize {
        let segments = |s: usize| if n < s { 0 } else { (n - s / 2) / (s / 2) };
        let mut seg = 64usize;
        while seg < 65_536 && segments(2 * seg) >= 16 {
            seg *= 2;
        }
        seg
    }
}

/// Averaged spectra of one input `u` and several outputs `y_i`, one-sided densities.
#[derive(Debug, Clone)]
pub struct Spectra {
    /// Frequencies k·fs/nperseg, Hz, k = 0 … nperseg/2.
    pub freqs_hz: Vec<f64>,
    /// S_uu, input auto-spectral density (unit²/Hz).
    pub s_uu: Vec<f64>,
    /// S_yy per output.
    pub s_yy: Vec<Vec<f64>>,
    /// S_uy = mean(conj(U) Y) per output.
    pub s_uy: Vec<Vec<Complex64>>,
    /// Number of averaged segments.
    pub n_segments: usize,
    /// Settings used.
    pub options: WelchOptions,
    /// Sample rate, Hz.
    pub fs_hz: f64,
}

/// Largest sample magnitude the spectral estimate accepts (its squares stay finite).
pub const MAX_SAMPLE_MAGNITUDE: f64 = 1e150;

fn check_signal(name: &str, x: &[f64]) -> Result<()> {
    if let Some(k) = x.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "signal",
            format!("`{name}` sample {k} is {} (not finite)", x[k]),
        ));
    }
    // The spectra sum products of samples: beyond 1e150 they overflow to inf (no physical
    // record of volts, metres or pascals comes near).
    if let Some(k) = x.iter().position(|v| v.abs() > MAX_SAMPLE_MAGNITUDE) {
        return Err(Error::invalid(
            "signal",
            format!(
                "`{name}` sample {k} is {:e}: beyond ±1e150, where the spectra's sums of products overflow",
                x[k]
            ),
        ));
    }
    Ok(())
}

/// Welch auto and cross spectra of `u` against each output in `ys` (named by `names`, input
/// first, for error messages), sampled at `fs_hz`.
///
/// Errors: non-finite samples, outputs of another length than the input, a record shorter than
/// one segment, an overlap not smaller than the segment, or an input without excitation
/// (constant after detrending).
pub fn welch_spectra(
    u: &[f64],
    ys: &[&[f64]],
    names: &[&str],
    fs_hz: f64,
    opts: &WelchOptions,
) -> Result<Spectra> {
    require_positive("sample rate (Hz)", fs_hz)?;
    let name = |i: usize| names.get(i).copied().unwrap_or("signal");
    let nperseg = opts.nperseg;
    if nperseg < 8 {
        return Err(Error::invalid(
            "segment length",
            format!("{nperseg} samples per segment; at least 8 are needed"),
        ));
    }
    let noverlap = opts.noverlap.unwrap_or(nperseg / 2);
    if noverlap >= nperseg {
        return Err(Error::invalid(
            "segment overlap",
            format!("overlap {noverlap} must be smaller than the segment length {nperseg}"),
        ));
    }
    let n = u.len();
    check_signal(name(0), u)?;
    for (i, y) in ys.iter().enumerate() {
        if y.len() != n {
            return Err(Error::invalid(
                "signal lengths",
                format!(
                    "`{}` has {} samples but `{}` has {n}; all columns must have the same length",
                    name(i + 1),
                    y.len(),
                    name(0)
                ),
            ));
        }
        check_signal(name(i + 1), y)?;
    }
    if n < nperseg {
        return Err(Error::invalid(
            "segment length",
            format!(
                "the record has {n} samples, fewer than one segment of {nperseg}; use a shorter segment or a longer record"
            ),
        ));
    }
    {
        let mut all = u.to_vec();
        detrend_in_place(&mut all, opts.detrend);
        let peak = u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rms = (all.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        if rms == 0.0 || rms <= 1e-12 * peak {
            return Err(Error::invalid(
                "input signal",
                format!(
                    "`{}` is constant (rms {rms:e} after {:?} detrending): no excitation, the frequency response cannot be estimated",
                    name(0),
                    opts.detrend
                ),
            ));
        }
    }
    let step = nperseg - noverlap;
    let n_segments = (n - noverlap) / step;
    let nf = nperseg / 2 + 1;
    let w = opts.window.samples(nperseg);
    let w2: f64 = w.iter().map(|v| v * v).sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nperseg);
    let mut buf = fft.make_input_vec();
    let mut spec_u = fft.make_output_vec();
    let mut spec_y = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut s_uu = vec![0.0; nf];
    let mut s_yy = vec![vec![0.0; nf]; ys.len()];
    let mut s_uy = vec![vec![Complex64::new(0.0, 0.0); nf]; ys.len()];
    let fft_err = |e: realfft::FftError| Error::numerical("FFT", e.to_string());
    let mut transform = |x: &[f64], out: &mut Vec<Complex64>| -> Result<()> {
        buf.copy_from_slice(x);
        detrend_in_place(&mut buf, opts.detrend);
        for (b, wk) in buf.iter_mut().zip(&w) {
            *b *= wk;
        }
        fft.process_with_scratch(&mut buf, out, &mut scratch)
            .map_err(fft_err)
    };
    for s in 0..n_segments {
        let r = s * step..s * step + nperseg;
        transform(&u[r.clone()], &mut spec_u)?;
        for (k, v) in spec_u.iter().enumerate() {
            s_uu[k] += v.norm_sqr();
        }
        for (i, y) in ys.iter().enumerate() {
            transform(&y[r.clone()], &mut spec_y)?;
            for k in 0..nf {
                s_yy[i][k] += spec_y[k].norm_sqr();
                s_uy[i][k] += spec_u[k].conj() * spec_y[k];
            }
        }
    }
    // One-sided density scaling, mean over segments.
    let scale_at = |k: usize| {
        let one_sided = if k == 0 || (nperseg % 2 == 0 && k == nf - 1) {
            1.0
        } else {
            2.0
        };
        one_sided / (fs_hz * w2 * n_segments as f64)
    };
    for k in 0..nf {
        let c = scale_at(k);
        s_uu[k] *= c;
        for i in 0..ys.len() {
            s_yy[i][k] *= c;
            s_uy[i][k] *= c;
        }
    }
    Ok(Spectra {
        freqs_hz: (0..nf).map(|k| k as f64 * fs_hz / nperseg as f64).collect(),
        s_uu,
        s_yy,
        s_uy,
        n_segments,
        options: WelchOptions {
            noverlap: Some(noverlap),
            ..*opts
        },
        fs_hz,
    })
}

/// Power spectral density of one signal (as `scipy.signal.welch`): (frequencies Hz, density).
pub fn psd(x: &[f64], fs_hz: f64, opts: &WelchOptions) -> Result<(Vec<f64>, Vec<f64>)> {
    let s = welch_spectra(x, &[], &["x"], fs_hz, opts)?;
    Ok((s.freqs_hz, s.s_uu))
}

impl Spectra {
    /// Threshold below which a bin has (numerically) no input power: 1e-13 · max S_uu. There H1
    /// and γ² are reported as 0.
    fn dead_threshold(&self) -> f64 {
        1e-13 * self.s_uu.iter().fold(0.0f64, |m, v| m.max(*v))
    }

    /// H1 = S_uy / S_uu of output `i`.
    pub fn h1(&self, i: usize) -> Vec<Complex64> {
        let dead = self.dead_threshold();
        (0..self.freqs_hz.len())
            .map(|k| {
                if self.s_uu[k] <= dead {
                    Complex64::new(0.0, 0.0)
                } else {
                    self.s_uy[i][k] / self.s_uu[k]
                }
            })
            .collect()
    }

    /// Ordinary coherence γ² = |S_uy|² / (S_uu S_yy) of output `i`, in [0, 1].
    pub fn coherence(&self, i: usize) -> Vec<f64> {
        let dead = self.dead_threshold();
        (0..self.freqs_hz.len())
            .map(|k| {
                let den = self.s_uu[k] * self.s_yy[i][k];
                if self.s_uu[k] <= dead || den <= 0.0 {
                    0.0
                } else {
                    (self.s_uy[i][k].norm_sqr() / den).clamp(0.0, 1.0)
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_scipy_values() {
        // scipy.signal.welch([1,2,3,4], fs=1, nperseg=4, window='boxcar', detrend=False)
        //   X = [10, −2+2i, −2, −2−2i] → [100, 2·8, 4]/4 = [25, 4, 1].
        let x = [1.0, 2.0, 3.0, 4.0, 0.0, 0.0, 0.0, 0.0];
        let mut o = WelchOptions::new(8);
        o.window = Window::Boxcar;
        o.detrend = Detrend::None;
        // Same idea with nperseg = 8 (the minimum): X_k = Σ x_n e^{−iπkn/4}.
        let (f, p) = psd(&x, 1.0, &o).unwrap();
        assert_eq!(f.len(), 5);
        let xk = |k: usize| -> Complex64 {
            (0..8)
                .map(|n| x[n] * Complex64::from_polar(1.0, -PI * (k * n) as f64 / 4.0))
                .sum()
        };
        for (k, pk) in p.iter().enumerate() {
            let one = if k == 0 || k == 4 { 1.0 } else { 2.0 };
            let want = one * xk(k).norm_sqr() / 8.0;
            assert!((pk - want).abs() < 1e-13 * want.max(1.0), "k = {k}");
        }
        assert!((p[0] - 12.5).abs() < 1e-13); // |10|²/8
    }

    #[test]
    fn hann_window_periodic_and_sigma() {
        let w = Window::Hann.samples(4);
        let want = [0.0, 0.5, 1.0, 0.5];
        for (a, b) in w.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
        // σ = fs/(N√3) for Hann (continuous limit); discretisation error O(1/N²).
        let s = Window::Hann.spectral_sigma_hz(4096, 8192.0).unwrap();
        assert!((s / (2.0 / 3f64.sqrt()) - 1.0).abs() < 1e-5, "{s}");
        assert!(Window::Hamming.spectral_sigma_hz(4096, 8192.0).is_none());
        assert!(Window::Boxcar.spectral_sigma_hz(4096, 8192.0).is_none());
        assert!(Window::Blackman.spectral_sigma_hz(4096, 8192.0).is_some());
    }

    #[test]
    fn detrend_linear_removes_ramp() {
        let mut x: Vec<f64> = (0..16).map(|k| 3.0 + 0.5 * k as f64).collect();
        detrend_in_place(&mut x, Detrend::Linear);
        assert!(x.iter().all(|v| v.abs() < 1e-13));
    }

    #[test]
    fn default_segment_gives_enough_averages() {
        for n in [1000, 100_000, 1_000_000] {
            let seg = WelchOptions::default_nperseg(n);
            assert!(seg.is_power_of_two());
            let segs = (n - seg / 2) / (seg / 2);
            assert!(
                (16..40).contains(&segs) || seg == 64,
                "{n}: {seg} gives {segs} segments"
            );
        }
    }
}
