//! Campbell diagram: the damped modes of eq. 22 over a range of spin speeds, with each mode
//! *tracked* from speed to speed by its shape (modal assurance criterion between neighbouring
//! speeds), not by sorting frequencies, so that crossing forward and backward branches keep
//! their identity. Critical speeds are where a tracked mode crosses the 1× line
//! (freq_hz = speed_hz), found by linear interpolation between neighbouring speeds.
//!
//! The speeds are solved in parallel (rayon; faer runs sequentially inside each task), the
//! tracking is a cheap sequential pass afterwards.

use super::modal::{mac, modes_at_par, Mode, Whirl};
use super::model::RotorModel;
use crate::error::{Error, Result};
use crate::progress::Progress;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// A Campbell diagram: `tracks[m][k]` is mode `m` at `speeds_hz[k]`.
#[derive(Debug, Clone)]
pub struct Campbell {
    /// Spin speeds, Hz.
    pub speeds_hz: Vec<f64>,
    /// Tracked modes, numbered by frequency order at the first speed.
    pub tracks: Vec<Vec<Mode>>,
}

/// A critical speed: a tracked mode crossing the 1× line.
#[derive(Debug, Clone, Serialize)]
pub struct CriticalSpeed {
    /// Mode number (1-based, as in the Campbell table).
    pub mode: usize,
    /// Whirl of the mode at the crossing.
    pub whirl: Whirl,
    /// Speed, Hz (= the mode's damped frequency there).
    pub speed_hz: f64,
}

/// Extra modes computed beyond the tracked ones, so that a mode entering from above can
/// be matched.
const SPARE_MODES: usize = 4;

/// Compute the Campbell diagram of the lowest `n_modes` modes over `speeds_hz` (increasing).
pub fn campbell(
    model: &RotorModel,
    speeds_hz: &[f64],
    n_modes: usize,
    progress: &dyn Progress,
) -> Result<Campbell> {
    if speeds_hz.is_empty() {
        return Err(Error::invalid("speeds", "need at least one speed"));
    }
    if n_modes == 0 {
        return Err(Error::invalid("modes", "need at least one mode"));
    }
    if !speeds_hz.iter().all(|s| s.is_finite()) || !speeds_hz.windows(2).all(|w| w[1] > w[0]) {
        return Err(Error::invalid("speeds", "must be finite and strictly increasing"));
    }
    // Speeds in parallel; each speed's factorisations sequential (no nested parallelism).
    let per_speed: Vec<Vec<Mode>> = speeds_hz
        .par_iter()
        .map(|&s| {
            let mut m = modes_at_par(model, 2.0 * PI * s, faer::Par::Seq)?;
            m.truncate(n_modes + SPARE_MODES);
            progress.inc(1);
            Ok(m)
        })
        .collect::<Result<_>>()?;
    let available = per_speed.iter().map(Vec::len).min().unwrap_or(0);
    if available < n_modes {
        return Err(Error::invalid(
            "modes",
            format!("{n_modes} modes requested but only {available} underdamped modes exist at some speed"),
        ));
    }
    let mut tracks: Vec<Vec<Mode>> = per_speed[0][..n_modes].iter().map(|m| vec![m.clone()]).collect();
    for cand in &per_speed[1..] {
        // greedy assignment by decreasing MAC (ties broken by frequency closeness)
        let mut pairs = Vec::with_capacity(n_modes * cand.len());
        for (t, tr) in tracks.iter().enumerate() {
            let last = tr.last().expect("tracks are never empty");
            for (c, m) in cand.iter().enumerate() {
                let df = (m.freq_hz - last.freq_hz).abs() / last.freq_hz.abs().max(1e-300);
                pairs.push((mac(&last.shape, &m.shape), -df, t, c));
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
        let mut t_done = vec![false; n_modes];
        let mut c_done = vec![false; cand.len()];
        let mut assigned = vec![usize::MAX; n_modes];
        for (_, _, t, c) in pairs {
            if !t_done[t] && !c_done[c] {
                t_done[t] = true;
                c_done[c] = true;
                assigned[t] = c;
            }
        }
        for (t, &c) in assigned.iter().enumerate() {
            tracks[t].push(cand[c].clone());
        }
    }
    resolve_degenerate_whirl(&mut tracks);
    Ok(Campbell {
        speeds_hz: speeds_hz.to_vec(),
        tracks,
    })
}

/// At a double root (e.g. an isotropic rotor at rest) the eigenvectors of the pair are any
/// combination of forward and backward, so the whirl found there means nothing: take it from
/// the nearest speed of the same track where the direction is clear.
fn resolve_degenerate_whirl(tracks: &mut [Vec<Mode>]) {
    let n_speeds = tracks.first().map(Vec::len).unwrap_or(0);
    for k in 0..n_speeds {
        for t in 0..tracks.len() {
            let f = tracks[t][k].freq_hz;
            let double = tracks
                .iter()
                .enumerate()
                .any(|(u, tr)| u != t && (tr[k].freq_hz - f).abs() <= 1e-6 * f.abs());
            if !double {
                continue;
            }
            let nearest = (1..n_speeds).find_map(|d| {
                [k.checked_sub(d), Some(k + d)]
                    .into_iter()
                    .flatten()
                    .filter(|&j| j < n_speeds)
                    .map(|j| tracks[t][j].whirl)
                    .find(|w| matches!(w, Whirl::Forward | Whirl::Backward))
            });
            if let Some(w) = nearest {
                tracks[t][k].whirl = w;
            }
        }
    }
}

impl Campbell {
    /// Critical speeds: sign changes of freq_hz − speed_hz along each track.
    pub fn critical_speeds(&self) -> Vec<CriticalSpeed> {
        let mut out = Vec::new();
        for (m, tr) in self.tracks.iter().enumerate() {
            for k in 1..tr.len() {
                let (s0, s1) = (self.speeds_hz[k - 1], self.speeds_hz[k]);
                let g0 = tr[k - 1].freq_hz - s0;
                let g1 = tr[k].freq_hz - s1;
                if g0 == 0.0 {
                    out.push(CriticalSpeed {
                        mode: m + 1,
                        whirl: tr[k - 1].whirl,
                        speed_hz: s0,
                    });
                } else if g0 * g1 < 0.0 {
                    let t = g0 / (g0 - g1);
                    out.push(CriticalSpeed {
                        mode: m + 1,
                        whirl: if t < 0.5 { tr[k - 1].whirl } else { tr[k].whirl },
                        speed_hz: s0 + t * (s1 - s0),
                    });
                }
            }
        }
        out.sort_by(|a, b| a.speed_hz.total_cmp(&b.speed_hz));
        out
    }

    /// CSV text with columns `speed_hz,mode,freq_hz,damping_ratio,log_dec,whirl`
    /// (whirl as `forward`, `backward`, `mixed` or `linear`).
    pub fn to_csv_string(&self) -> String {
        use crate::io::csv_table::format_number;
        let mut out = String::from("speed_hz,mode,freq_hz,damping_ratio,log_dec,whirl\n");
        for (k, s) in self.speeds_hz.iter().enumerate() {
            for (m, tr) in self.tracks.iter().enumerate() {
                let md = &tr[k];
                out.push_str(&format!(
                    "{},{},{},{},{},{}\n",
                    format_number(*s),
                    m + 1,
                    format_number(md.freq_hz),
                    format_number(md.damping_ratio),
                    format_number(md.log_dec),
                    md.whirl.as_str()
                ));
            }
        }
        out
    }
}
