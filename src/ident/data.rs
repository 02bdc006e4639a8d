//! Measured data for identification: a time record `t, U_V, x_L, ΔP_V` (CSV) and a frequency
//! response `freq_hz, x_re, x_im, p_re, p_im[, coherence]` (CSV), either read from a file or
//! estimated from the record by [`super::spectral`].

use super::model::Output;
use super::spectral::{welch_spectra, Spectra, WelchOptions, Window};
use crate::error::{Error, Result};
use crate::io::csv_table::parse_csv_columns;
use crate::io::CsvTable;
use num_complex::Complex64;
use std::path::Path;

/// One measured frequency response of an output to U_V.
#[derive(Debug, Clone)]
pub struct MeasuredFrf {
    /// Which output.
    pub output: Output,
    /// The FRF values at [`FrfData::freqs_hz`] (m/V or Pa/V).
    pub h: Vec<Complex64>,
    /// Ordinary coherence γ² per frequency, when known (used for weighting).
    pub coherence: Option<Vec<f64>>,
}

/// Measured FRFs of x_L and/or ΔP_V on a common frequency grid, with what is known about how
/// they were estimated.
#[derive(Debug, Clone)]
pub struct FrfData {
    /// Frequencies, Hz, increasing.
    pub freqs_hz: Vec<f64>,
    /// The outputs (x_L and/or ΔP_V).
    pub outputs: Vec<MeasuredFrf>,
    /// Number of averaged Welch segments, when estimated here.
    pub n_segments: Option<usize>,
    /// σ of the estimator's spectral window, Hz (the fit applies the matching smoothing);
    /// `None` when unknown or when the window has no finite second moment.
    pub window_sigma_hz: Option<f64>,
    /// Number of neighbouring frequency bins over which estimation errors are correlated
    /// (2 for Hann/Hamming, 4 for Blackman, 0 for boxcar); used for the standard errors.
    pub correlated_bins: usize,
    /// Sample rate of the underlying record, Hz, when known.
    pub sample_rate_hz: Option<f64>,
    /// Input autospectrum S_uu at [`FrfData::freqs_hz`] (V²/Hz), when estimated here (for the
    /// excitation-band check).
    pub input_psd: Option<Vec<f64>>,
}

/// Header of [`FrfData::to_csv`].
pub const FRF_HEADER: [&str; 7] = [
    "freq_hz",
    "x_re",
    "x_im",
    "p_re",
    "p_im",
    "x_coherence",
    "p_coherence",
];

impl FrfData {
    /// The measured FRF of `output`, if present.
    pub fn get(&self, output: Output) -> Option<&MeasuredFrf> {
        self.outputs.iter().find(|o| o.output == output)
    }

    /// H1 and coherence of the outputs of `spec` (in the order given by `outputs`).
    pub fn from_spectra(spec: &Spectra, outputs: &[Output]) -> Self {
        let o = spec.options;
        FrfData {
            freqs_hz: spec.freqs_hz.clone(),
            outputs: outputs
                .iter()
                .enumerate()
                .map(|(i, &output)| MeasuredFrf {
                    output,
                    h: spec.h1(i),
                    coherence: Some(spec.coherence(i)),
                })
                .collect(),
            n_segments: Some(spec.n_segments),
            window_sigma_hz: o.window.spectral_sigma_hz(o.nperseg, spec.fs_hz),
            correlated_bins: match o.window {
                Window::Boxcar => 0,
                Window::Hann | Window::Hamming => 2,
                Window::Blackman => 4,
            },
            sample_rate_hz: Some(spec.fs_hz),
            input_psd: Some(spec.s_uu.clone()),
        }
    }

    /// As CSV: `freq_hz`, then `x_re,x_im` and/or `p_re,p_im` for the outputs present, then
    /// `x_coherence` / `p_coherence` where known (the names of [`FRF_HEADER`]); frequencies > 0
    /// only (the DC bin carries no FRF information).
    pub fn to_csv(&self) -> CsvTable {
        let mut header = vec!["freq_hz"];
        for m in &self.outputs {
            header.extend(match m.output {
                Output::X => ["x_re", "x_im"],
                Output::P => ["p_re", "p_im"],
            });
        }
        for m in &self.outputs {
            if m.coherence.is_some() {
                header.push(match m.output {
                    Output::X => "x_coherence",
                    Output::P => "p_coherence",
                });
            }
        }
        let mut t = CsvTable::new(&header);
        for (k, f) in self.freqs_hz.iter().enumerate() {
            if *f <= 0.0 {
                continue;
            }
            let mut row = vec![*f];
            for m in &self.outputs {
                row.extend([m.h[k].re, m.h[k].im]);
            }
            for m in &self.outputs {
                if let Some(c) = &m.coherence {
                    row.push(c[k]);
                }
            }
            t.push(row);
        }
        t
    }

    /// Parse an FRF file held in memory: columns `freq_hz` and `x_re,x_im` and/or `p_re,p_im`;
    /// optional `coherence` (for both outputs) or `x_coherence` / `p_coherence`.
    pub fn from_csv_text(text: &str, origin: &str) -> Result<Self> {
        let header = csv_header(text);
        let has = |c: &str| header.iter().any(|h| h == c);
        let err = |m: String| Error::Parse {
            file: origin.to_string(),
            message: m,
        };
        let mut wanted = vec!["freq_hz"];
        let mut outs = Vec::new();
        for (out, re, im, coh) in [
            (Output::X, "x_re", "x_im", "x_coherence"),
            (Output::P, "p_re", "p_im", "p_coherence"),
        ] {
            if has(re) || has(im) {
                wanted.extend([re, im]);
                let c = if has(coh) {
                    Some(coh)
                } else if has("coherence") {
                    Some("coherence")
                } else {
                    None
                };
                outs.push((out, c));
            }
        }
        if outs.is_empty() {
            return Err(err(format!(
                "no FRF columns: expected x_re,x_im and/or p_re,p_im (columns are: {})",
                header.join(",")
            )));
        }
        for (_, c) in &outs {
            if let Some(c) = c {
                if !wanted.contains(c) {
                    wanted.push(c);
                }
            }
        }
        let cols = parse_csv_columns(text, origin, &wanted)?;
        let col = |name: &str| &cols[wanted.iter().position(|w| *w == name).unwrap()];
        let freqs = col("freq_hz").clone();
        for (k, w) in freqs.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(err(format!(
                    "line {}: freq_hz = {} is not larger than the previous {}; frequencies must increase",
                    k + 3,
                    w[1],
                    w[0]
                )));
            }
        }
        if let Some(k) = freqs.iter().position(|f| *f <= 0.0) {
            return Err(err(format!("line {}: freq_hz = {} must be > 0", k + 2, freqs[k])));
        }
        let mut outputs = Vec::new();
        for (out, coh) in outs {
            let (re, im) = match out {
                Output::X => ("x_re", "x_im"),
                Output::P => ("p_re", "p_im"),
            };
            let h = col(re)
                .iter()
                .zip(col(im))
                .map(|(a, b)| Complex64::new(*a, *b))
                .collect();
            let coherence = match coh {
                Some(c) => {
                    let v = col(c).clone();
                    if let Some(k) = v.iter().position(|g| !(0.0..=1.0).contains(g)) {
                        return Err(err(format!("line {}: {c} = {} is outside [0, 1]", k + 2, v[k])));
                    }
                    Some(v)
                }
                None => None,
            };
            outputs.push(MeasuredFrf {
                output: out,
                h,
                coherence,
            });
        }
        Ok(FrfData {
            freqs_hz: freqs,
            outputs,
            n_segments: None,
            window_sigma_hz: None,
            correlated_bins: 2,
            sample_rate_hz: None,
            input_psd: None,
        })
    }

    /// Read an FRF file (see [`FrfData::from_csv_text`]).
    pub fn load_csv(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_csv_text(&text, &path.display().to_string())
    }
}

/// The header fields of a CSV text (first line that is not a `#` comment).
fn csv_header(text: &str) -> Vec<String> {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.split(',').map(|s| s.trim().to_string()).collect())
        .unwrap_or_default()
}

/// A recorded time series: time, input voltage and the measured outputs.
#[derive(Debug, Clone)]
pub struct TimeRecord {
    /// Sample times, s (uniformly spaced).
    pub t_s: Vec<f64>,
    /// U_V, V.
    pub u_v: Vec<f64>,
    /// x_L, m, if recorded.
    pub x_m: Option<Vec<f64>>,
    /// ΔP_V, Pa, if recorded.
    pub p_pa: Option<Vec<f64>>,
    /// Column names `[t, u, x, p]` as in the file (for messages).
    pub names: [String; 4],
}

/// Default column names of a record file.
pub const RECORD_COLUMNS: [&str; 4] = ["t_s", "u_v", "x_m", "p_pa"];

impl TimeRecord {
    /// Parse a record held in memory; `columns` names the time, input, x_L and ΔP_V columns
    /// (`-` for an output that was not recorded).
    pub fn from_csv_text(text: &str, origin: &str, columns: &[&str; 4]) -> Result<Self> {
        if columns[2] == "-" && columns[3] == "-" {
            return Err(Error::invalid(
                "columns",
                "at least one of x_L and ΔP_V must be given",
            ));
        }
        if columns[0] == "-" || columns[1] == "-" {
            return Err(Error::invalid(
                "columns",
                "the time and input columns are required",
            ));
        }
        let wanted: Vec<&str> = columns.iter().copied().filter(|c| *c != "-").collect();
        let mut cols = parse_csv_columns(text, origin, &wanted)?.into_iter();
        let t = cols.next().unwrap_or_default();
        let u = cols.next().unwrap_or_default();
        let x = (columns[2] != "-").then(|| cols.next().unwrap_or_default());
        let p = (columns[3] != "-").then(|| cols.next().unwrap_or_default());
        let rec = TimeRecord {
            t_s: t,
            u_v: u,
            x_m: x,
            p_pa: p,
            names: columns.map(|s| s.to_string()),
        };
        rec.sample_rate_hz().map_err(|e| match e {
            Error::InvalidArgument { message, .. } => Error::Parse {
                file: origin.to_string(),
                message,
            },
            other => other,
        })?;
        Ok(rec)
    }

    /// Read a record file (see [`TimeRecord::from_csv_text`]).
    pub fn load_csv(path: &Path, columns: &[&str; 4]) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        Self::from_csv_text(&text, &path.display().to_string(), columns)
    }

    /// 1/Δt, checking that the time column increases uniformly (jitter ≤ 1e-4 Δt).
    pub fn sample_rate_hz(&self) -> Result<f64> {
        let t = &self.t_s;
        let name = &self.names[0];
        if t.len() < 2 {
            return Err(Error::invalid("record", format!("only {} sample(s)", t.len())));
        }
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        if dt.is_nan() || dt <= 0.0 {
            return Err(Error::invalid(
                "record",
                format!("column `{name}` does not increase"),
            ));
        }
        for (k, w) in t.windows(2).enumerate() {
            if ((w[1] - w[0]) - dt).abs() > 1e-4 * dt {
                return Err(Error::invalid(
                    "record",
                    format!(
                        "column `{name}` is not uniformly sampled: line {} steps by {:e} s, the mean step is {dt:e} s",
                        k + 3,
                        w[1] - w[0]
                    ),
                ));
            }
        }
        Ok(1.0 / dt)
    }

    /// Welch spectra of the recorded outputs against U_V, and the H1 FRF data.
    pub fn estimate_frf(&self, opts: &WelchOptions) -> Result<(Spectra, FrfData)> {
        let fs = self.sample_rate_hz()?;
        let mut ys: Vec<&[f64]> = Vec::new();
        let mut outs = Vec::new();
        let mut names: Vec<&str> = vec![self.names[1].as_str()];
        if let Some(x) = &self.x_m {
            ys.push(x);
            outs.push(Output::X);
            names.push(&self.names[2]);
        }
        if let Some(p) = &self.p_pa {
            ys.push(p);
            outs.push(Output::P);
            names.push(&self.names[3]);
        }
        let spec = welch_spectra(&self.u_v, &ys, &names, fs, opts)?;
        let frf = FrfData::from_spectra(&spec, &outs);
        Ok((spec, frf))
    }

    /// The record as CSV with the given column names.
    pub fn to_csv(&self) -> CsvTable {
        let mut header = vec![self.names[0].clone(), self.names[1].clone()];
        if self.x_m.is_some() {
            header.push(self.names[2].clone());
        }
        if self.p_pa.is_some() {
            header.push(self.names[3].clone());
        }
        let mut t = CsvTable::new(&header);
        for k in 0..self.t_s.len() {
            let mut row = vec![self.t_s[k], self.u_v[k]];
            if let Some(x) = &self.x_m {
                row.push(x[k]);
            }
            if let Some(p) = &self.p_pa {
                row.push(p[k]);
            }
            t.push(row);
        }
        t
    }
}
