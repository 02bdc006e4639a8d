//! Input signals u(t) for time-domain runs: step, sine, linear and logarithmic chirp,
//! band-limited white noise (seeded, reproducible) and samples read from a CSV file.
//!
//! Every signal is defined for t ≥ 0 and is continuous there (the step jumps at t = 0, where the
//! integration starts), so the integrator never has to cross a discontinuity:
//!
//! - step: u = A for t ≥ 0.
//! - sine: u = A sin(2π f t).
//! - chirp: u = A sin φ(t) over [0, T], linear f(t) = f₀ + (f₁ − f₀) t/T or logarithmic
//!   f(t) = f₀ (f₁/f₀)^{t/T}, φ(t) = 2π ∫₀ᵗ f; after T the frequency stays f₁ (phase continuous).
//! - noise: a random-phase, Gaussian-amplitude spectrum that is flat on (0, B] and zero above,
//!   inverse-FFT'd onto a grid at 8·B (periodic over at least T) and interpolated by cubic
//!   Hermite (Catmull–Rom) splines; scaled to the RMS value A. The seed fixes the sequence.
//! - samples: (t, u) pairs with strictly increasing t, linear interpolation, end values held.

use crate::error::{Error, Result};
use std::f64::consts::PI;
use std::path::Path;

/// Sweep law of a chirp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    /// Frequency linear in time.
    Linear,
    /// Frequency exponential in time (equal time per octave).
    Log,
}

/// An input signal.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// u = amplitude for t ≥ 0.
    Step {
        /// Step height.
        amplitude: f64,
    },
    /// u = amplitude · sin(2π freq_hz t).
    Sine {
        /// Peak value.
        amplitude: f64,
        /// Frequency, Hz.
        freq_hz: f64,
    },
    /// Swept sine from f0_hz to f1_hz over duration_s.
    Chirp {
        /// Peak value.
        amplitude: f64,
        /// Start frequency, Hz.
        f0_hz: f64,
        /// End frequency, Hz.
        f1_hz: f64,
        /// Sweep time, s.
        duration_s: f64,
        /// Linear or logarithmic sweep.
        sweep: Sweep,
    },
    /// Band-limited white noise.
    Noise(BandLimitedNoise),
    /// Samples with linear interpolation.
    Samples(SampledSignal),
}

impl Signal {
    /// A sine, with the arguments checked.
    pub fn sine(amplitude: f64, freq_hz: f64) -> Result<Self> {
        check_amplitude(amplitude)?;
        crate::error::require_positive("freq_hz", freq_hz)?;
        Ok(Signal::Sine { amplitude, freq_hz })
    }

    /// A step, with the argument checked.
    pub fn step(amplitude: f64) -> Result<Self> {
        check_amplitude(amplitude)?;
        Ok(Signal::Step { amplitude })
    }

    /// A chirp, with the arguments checked.
    pub fn chirp(amplitude: f64, f0_hz: f64, f1_hz: f64, duration_s: f64, sweep: Sweep) -> Result<Self> {
        check_amplitude(amplitude)?;
        crate::error::require_positive("f0_hz", f0_hz)?;
        crate::error::require_positive("f1_hz", f1_hz)?;
        crate::error::require_positive("duration_s", duration_s)?;
        Ok(Signal::Chirp {
            amplitude,
            f0_hz,
            f1_hz,
            duration_s,
            sweep,
        })
    }

    /// The value at time `t_s`.
    pub fn value(&self, t_s: f64) -> f64 {
        match self {
            Signal::Step { amplitude } => *amplitude,
            Signal::Sine { amplitude, freq_hz } => amplitude * (2.0 * PI * freq_hz * t_s).sin(),
            Signal::Chirp {
                amplitude,
                f0_hz,
                f1_hz,
                duration_s,
                sweep,
            } => amplitude * chirp_phase(*f0_hz, *f1_hz, *duration_s, *sweep, t_s).sin(),
            Signal::Noise(n) => n.value(t_s),
            Signal::Samples(s) => s.value(t_s),
        }
    }

    /// Largest integration step that resolves the signal's own features, s (`None`: the error
    /// control sees them anyway because they are smooth).
    pub fn max_step_hint_s(&self) -> Option<f64> {
        match self {
            Signal::Noise(n) => Some(n.dt_s),
            Signal::Samples(s) => Some(s.min_spacing_s),
            _ => None,
        }
    }

    /// Largest |u| the signal reaches (for noise: 4 × RMS), used to scale tolerances.
    pub fn peak_estimate(&self) -> f64 {
        match self {
            Signal::Step { amplitude } | Signal::Sine { amplitude, .. } | Signal::Chirp { amplitude, .. } => {
                amplitude.abs()
            }
            Signal::Noise(n) => 4.0 * n.rms,
            Signal::Samples(s) => s.u.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        }
    }

    /// The signal sampled at `t_s`.
    pub fn sample(&self, t_s: &[f64]) -> Vec<f64> {
        t_s.iter().map(|&t| self.value(t)).collect()
    }
}

fn check_amplitude(a: f64) -> Result<()> {
    if a.is_finite() {
        Ok(())
    } else {
        Err(Error::out_of_range("amplitude", a, "must be finite"))
    }
}

/// Phase φ(t) = 2π ∫₀ᵗ f(τ) dτ of a chirp (see the module docs).
pub fn chirp_phase(f0: f64, f1: f64, duration_s: f64, sweep: Sweep, t: f64) -> f64 {
    let tt = t.min(duration_s);
    let phi = match sweep {
        Sweep::Linear => 2.0 * PI * (f0 * tt + 0.5 * (f1 - f0) * tt * tt / duration_s),
        Sweep::Log => {
            let ln_k = (f1 / f0).ln();
            if ln_k.abs() < 1e-12 {
                2.0 * PI * f0 * tt
            } else {
                2.0 * PI * f0 * duration_s / ln_k * ((ln_k * tt / duration_s).exp() - 1.0)
            }
        }
    };
    phi + 2.0 * PI * f1 * (t - tt).max(0.0)
}

/// Band-limited white noise, reproducible from a seed (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct BandLimitedNoise {
    /// RMS value over one period of the grid.
    pub rms: f64,
    /// Upper band edge B, Hz.
    pub bandwidth_hz: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// Grid spacing 1/(8 B), s.
    pub dt_s: f64,
    grid: Vec<f64>,
}

impl BandLimitedNoise {
    /// Noise with RMS `rms`, flat spectrum on (0, `bandwidth_hz`], not repeating within `duration_s`.
    pub fn new(rms: f64, bandwidth_hz: f64, duration_s: f64, seed: u64) -> Result<Self> {
        crate::error::require_non_negative("amplitude (noise RMS)", rms)?;
        crate::error::require_positive("bandwidth_hz", bandwidth_hz)?;
        crate::error::require_positive("duration_s", duration_s)?;
        let fs = 8.0 * bandwidth_hz;
        let need = (duration_s * fs).ceil() as usize + 4;
        if need > 1 << 26 {
            return Err(Error::invalid(
                "noise",
                format!("{need} grid points (duration × 8 × bandwidth) is too many; shorten the run or lower the bandwidth"),
            ));
        }
        let n = need.next_power_of_two().max(64);
        let df = fs / n as f64;
        let k_max = ((bandwidth_hz / df).floor() as usize).min(n / 2 - 1);
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(seed);
        let mut planner = realfft::RealFftPlanner::<f64>::new();
        let ifft = planner.plan_fft_inverse(n);
        let mut spec = ifft.make_input_vec();
        for c in spec.iter_mut().take(k_max + 1).skip(1) {
            *c = realfft::num_complex::Complex::new(rng.normal(), rng.normal());
        }
        let mut grid = ifft.make_output_vec();
        ifft.process(&mut spec, &mut grid)
            .map_err(|e| Error::numerical("noise generation (inverse FFT)", e.to_string()))?;
        let ms = grid.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let scale = if ms > 0.0 { rms / ms.sqrt() } else { 0.0 };
        grid.iter_mut().for_each(|v| *v *= scale);
        Ok(BandLimitedNoise {
            rms,
            bandwidth_hz,
            seed,
            dt_s: 1.0 / fs,
            grid,
        })
    }

    /// Value at `t_s` (periodic grid, Catmull–Rom interpolation, C¹).
    pub fn value(&self, t_s: f64) -> f64 {
        let n = self.grid.len();
        let x = t_s.max(0.0) / self.dt_s;
        let i = x.floor();
        let s = x - i;
        let i = i as usize;
        let g = |k: usize| self.grid[k % n];
        let (p0, p1, p2, p3) = (g(i + n - 1), g(i), g(i + 1), g(i + 2));
        // Catmull–Rom: tangents (p2 − p0)/2 and (p3 − p1)/2.
        let s2 = s * s;
        let s3 = s2 * s;
        0.5 * (2.0 * p1
            + (p2 - p0) * s
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * s2
            + (3.0 * p1 - p0 - 3.0 * p2 + p3) * s3)
    }
}

/// A signal given by samples (t, u), linearly interpolated; end values are held outside.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledSignal {
    /// Sample times, s, strictly increasing.
    pub t_s: Vec<f64>,
    /// Sample values.
    pub u: Vec<f64>,
    /// Smallest spacing of the sample times, s.
    pub min_spacing_s: f64,
}

impl SampledSignal {
    /// Build from samples; `origin` names the source in errors. Times must be finite and strictly
    /// increasing, values finite, at least two samples.
    pub fn new(t_s: Vec<f64>, u: Vec<f64>, origin: &str) -> Result<Self> {
        Self::build(t_s, u, origin, |k| format!("sample {k}"))
    }

    fn build(t_s: Vec<f64>, u: Vec<f64>, origin: &str, place: impl Fn(usize) -> String) -> Result<Self> {
        if t_s.len() != u.len() || t_s.len() < 2 {
            return Err(Error::Parse {
                file: origin.into(),
                message: format!(
                    "need at least two samples of equal length (got {} times, {} values)",
                    t_s.len(),
                    u.len()
                ),
            });
        }
        let mut min_spacing = f64::INFINITY;
        for k in 1..t_s.len() {
            let d = t_s[k] - t_s[k - 1];
            if d.is_nan() || d <= 0.0 {
                return Err(Error::Parse {
                    file: origin.into(),
                    message: format!(
                        "time column t_s is not strictly increasing at {} (t = {} after {})",
                        place(k),
                        t_s[k],
                        t_s[k - 1]
                    ),
                });
            }
            min_spacing = min_spacing.min(d);
        }
        if let Some(k) = t_s.iter().chain(&u).position(|v| !v.is_finite()) {
            return Err(Error::Parse {
                file: origin.into(),
                message: format!("non-finite value in entry {k}"),
            });
        }
        Ok(SampledSignal {
            t_s,
            u,
            min_spacing_s: min_spacing,
        })
    }

    /// Read columns `t_s` and `u_v` of a CSV file.
    pub fn from_csv(path: &Path) -> Result<Self> {
        let cols = crate::io::read_csv_columns(path, &["t_s", "u_v"])?;
        let mut it = cols.into_iter();
        let t = it.next().unwrap_or_default();
        let u = it.next().unwrap_or_default();
        // One header line: data sample k is on line k + 2.
        Self::build(t, u, &path.display().to_string(), |k| format!("line {}", k + 2))
    }

    /// First and last sample time, s.
    pub fn time_range_s(&self) -> (f64, f64) {
        (self.t_s[0], self.t_s[self.t_s.len() - 1])
    }

    /// Linearly interpolated value at `t_s` (binary search, O(log n)).
    pub fn value(&self, t_s: f64) -> f64 {
        let n = self.t_s.len();
        if t_s <= self.t_s[0] {
            return self.u[0];
        }
        if t_s >= self.t_s[n - 1] {
            return self.u[n - 1];
        }
        let k = self.t_s.partition_point(|&t| t <= t_s);
        let (t0, t1) = (self.t_s[k - 1], self.t_s[k]);
        let w = (t_s - t0) / (t1 - t0);
        self.u[k - 1] + w * (self.u[k] - self.u[k - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_frequency_is_derivative_of_phase() {
        // f(t) = φ'(t)/2π by central difference; tolerance 1e-6 relative covers the O(h²) error.
        for sweep in [Sweep::Linear, Sweep::Log] {
            let (f0, f1, tt) = (5.0, 300.0, 2.0);
            for &t in &[0.1, 0.7, 1.5, 1.99] {
                let h = 1e-6;
                let f_num = (chirp_phase(f0, f1, tt, sweep, t + h) - chirp_phase(f0, f1, tt, sweep, t - h))
                    / (2.0 * h)
                    / (2.0 * PI);
                let f_exact = match sweep {
                    Sweep::Linear => f0 + (f1 - f0) * t / tt,
                    Sweep::Log => f0 * (f1 / f0).powf(t / tt),
                };
                assert!(
                    (f_num - f_exact).abs() < 1e-6 * f_exact,
                    "{sweep:?} t={t}: {f_num} vs {f_exact}"
                );
            }
        }
    }

    #[test]
    fn noise_is_reproducible_band_limited_and_has_its_rms() {
        let a = BandLimitedNoise::new(0.5, 200.0, 1.0, 7).unwrap();
        let b = BandLimitedNoise::new(0.5, 200.0, 1.0, 7).unwrap();
        let c = BandLimitedNoise::new(0.5, 200.0, 1.0, 8).unwrap();
        assert_eq!(a.grid, b.grid);
        assert_ne!(a.grid, c.grid);
        // RMS of the grid is set exactly (round-off only).
        let n = a.grid.len() as f64;
        let rms = (a.grid.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        assert!((rms - 0.5).abs() < 1e-12);
        // No energy above the band: forward FFT of the grid.
        let mut planner = realfft::RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(a.grid.len());
        let mut x = a.grid.clone();
        let mut spec = fft.make_output_vec();
        fft.process(&mut x, &mut spec).unwrap();
        let df = 1.0 / (a.dt_s * n);
        let (mut inside, mut outside) = (0.0, 0.0);
        for (k, c) in spec.iter().enumerate() {
            if k as f64 * df <= 200.0 {
                inside += c.norm_sqr();
            } else {
                outside += c.norm_sqr();
            }
        }
        assert!(
            outside < 1e-20 * inside,
            "out-of-band energy {outside:e} vs {inside:e}"
        );
        // The interpolant passes through the grid points.
        for k in [0usize, 3, 100, 1000] {
            assert!((a.value(k as f64 * a.dt_s) - a.grid[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn samples_interpolate_and_reject_bad_time() {
        let s = SampledSignal::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, -2.0], "x").unwrap();
        assert_eq!(s.value(0.5), 1.0);
        assert_eq!(s.value(2.0), 0.0);
        assert_eq!(s.value(5.0), -2.0);
        let e = SampledSignal::new(vec![0.0, 2.0, 1.0], vec![0.0; 3], "in.csv").unwrap_err();
        assert!(e.to_string().contains("not strictly increasing"), "{e}");
        assert!(SampledSignal::new(vec![0.0, 1.0], vec![0.0, f64::NAN], "x").is_err());
    }
}
