//! Campbell diagram: the damped modes of eq. 22 over a range of spin speeds, with each mode
//! *tracked* from speed to speed by its shape (modal assurance criterion between neighbouring
//! speeds), not by sorting frequencies, so that crossing forward and backward branches keep
//! their identity. Tracks start and end inside the range: a mode that enters the lowest n
//! (falls from above, or turns from overdamped to oscillatory) starts a track where it
//! appears, so the table lists at every speed the n lowest modes that `rotor modal` finds. Critical speeds are where a tracked mode crosses the 1× line
//! (freq_hz = speed_hz), found by linear interpolation between neighbouring speeds.
//!
//! The speeds are solved in parallel (rayon; faer runs sequentially inside each task), the
//! tracking is a cheap sequential pass afterwards.

use super::modal::{mac, modes_at_par, Mode, Whirl};
use super::model::RotorModel;
use super::size::SolverPath;
use super::sparse::SparseRotor;
use super::sparse_modal::{modes_sparse, ModeTarget};
use crate::error::{Error, Result};
use crate::progress::Progress;
use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// A Campbell diagram. Track `m` holds one mode at each of the speeds
/// `speeds_hz[first[m]..first[m] + tracks[m].len()]`: a track starts where its mode enters
/// the lowest `n_modes` (or turns from overdamped to oscillatory) and ends where it leaves
/// the computed set, so at every speed the n lowest modes are all on some track.
#[derive(Debug, Clone)]
pub struct Campbell {
    /// Spin speeds, Hz.
    pub speeds_hz: Vec<f64>,
    /// Tracked modes, numbered by the speed where they start, then by frequency.
    pub tracks: Vec<Vec<Mode>>,
    /// Index into `speeds_hz` of the first mode of each track.
    pub first: Vec<usize>,
    /// Which implementation computed the modes.
    pub path: SolverPath,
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

/// Extra modes computed beyond the tracked ones, so that a mode moving out of (or into) the
/// lowest n can still be matched.
pub const SPARE_MODES: usize = 4;

/// Shapes with a modal assurance criterion below this are not the same mode.
const MAC_MIN: f64 = 0.5;

fn check_campbell_args(speeds_hz: &[f64], n_modes: usize) -> Result<()> {
    if speeds_hz.is_empty() {
        return Err(Error::invalid("speeds", "need at least one speed"));
    }
    if n_modes == 0 {
        return Err(Error::invalid("modes", "need at least one mode"));
    }
    if !speeds_hz.iter().all(|s| s.is_finite()) || !speeds_hz.windows(2).all(|w| w[1] > w[0]) {
        return Err(Error::invalid("speeds", "must be finite and strictly increasing"));
    }
    Ok(())
}

/// Compute the Campbell diagram of the lowest `n_modes` modes over `speeds_hz` (increasing)
/// with the dense eigen-decomposition at each speed.
pub fn campbell(
    model: &RotorModel,
    speeds_hz: &[f64],
    n_modes: usize,
    progress: &dyn Progress,
) -> Result<Campbell> {
    check_campbell_args(speeds_hz, n_modes)?;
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
    track(speeds_hz, per_speed, n_modes, SolverPath::Dense)
}

/// As [`campbell`] for a [`SparseRotor`]: the lowest `n_modes` + [`SPARE_MODES`] modes at each
/// speed by shift-invert Krylov–Schur (speeds in parallel, memory O(N) per worker).
pub fn campbell_sparse(
    model: &SparseRotor,
    speeds_hz: &[f64],
    n_modes: usize,
    progress: &dyn Progress,
) -> Result<Campbell> {
    check_campbell_args(speeds_hz, n_modes)?;
    super::size::check_analysis(
        model.n_dof(),
        model.nnz(),
        SolverPath::Sparse,
        super::size::Analysis::Campbell {
            n_modes: n_modes + SPARE_MODES,
            threads: rayon::current_num_threads(),
        },
    )?;
    let per_speed: Vec<Vec<Mode>> = speeds_hz
        .par_iter()
        .map(|&s| {
            let m = modes_sparse(
                model,
                crate::units::Hz(s),
                n_modes + SPARE_MODES,
                ModeTarget::Lowest,
            )?;
            progress.inc(1);
            Ok(m)
        })
        .collect::<Result<_>>()?;
    track(speeds_hz, per_speed, n_modes, SolverPath::Sparse)
}

/// Modes whose frequencies agree to this (relative) are one double root.
const DOUBLE_ROOT_RTOL: f64 = 1e-6;

/// The fraction of `v`'s squared norm in the span of `basis` (the MAC generalised to a
/// plane: 1 when `v` lies in it), by modified Gram–Schmidt; directions already spanned to
/// 1e-8 relative are skipped.
fn subspace_mac(basis: &[&[Complex64]], v: &[Complex64]) -> f64 {
    let vv: f64 = v.iter().map(|x| x.norm_sqr()).sum();
    if vv == 0.0 {
        return 0.0;
    }
    let mut q: Vec<Vec<Complex64>> = Vec::with_capacity(basis.len());
    for b in basis {
        let mut w = b.to_vec();
        let bb: f64 = w.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        for qi in &q {
            let d: Complex64 = qi.iter().zip(&w).map(|(x, y)| x.conj() * y).sum();
            w.iter_mut().zip(qi).for_each(|(y, x)| *y -= d * x);
        }
        let n: f64 = w.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        if n > 1e-8 * bb {
            w.iter_mut().for_each(|y| *y /= n);
            q.push(w);
        }
    }
    q.iter()
        .map(|qi| {
            qi.iter()
                .zip(v)
                .map(|(x, y)| x.conj() * y)
                .sum::<Complex64>()
                .norm_sqr()
        })
        .sum::<f64>()
        / vv
}

/// Link the modes of neighbouring speeds into tracks: greedy assignment by decreasing MAC
/// (ties by frequency closeness, MAC ≥ 0.5 required); a mode among the lowest `n_modes` at
/// its speed that continues no track starts one; a track whose mode is not found ends.
fn track(speeds_hz: &[f64], per_speed: Vec<Vec<Mode>>, n_modes: usize, path: SolverPath) -> Result<Campbell> {
    if let Some((k, _)) = per_speed.iter().enumerate().find(|(_, m)| m.len() < n_modes) {
        return Err(Error::invalid(
            "modes",
            format!(
                "{n_modes} modes requested but only {} underdamped modes exist at {} Hz",
                per_speed[k].len(),
                speeds_hz[k]
            ),
        ));
    }
    let mut tracks: Vec<Vec<Mode>> = Vec::new();
    let mut first: Vec<usize> = Vec::new();
    let mut active: Vec<usize> = Vec::new();
    for (k, cand) in per_speed.into_iter().enumerate() {
        let mut pairs = Vec::with_capacity(active.len() * cand.len());
        for (a, &t) in active.iter().enumerate() {
            let last = tracks[t].last().expect("tracks are never empty");
            // At a double root (an isotropic rotor at rest) the solver's two eigenvectors are
            // any basis of the pair's plane, possibly nearly parallel: compare with the plane.
            let cluster: Vec<&[Complex64]> = active
                .iter()
                .map(|&u| tracks[u].last().expect("tracks are never empty"))
                .filter(|o| (o.freq_hz - last.freq_hz).abs() <= DOUBLE_ROOT_RTOL * last.freq_hz.abs())
                .map(|o| o.shape.as_slice())
                .collect();
            for (c, m) in cand.iter().enumerate() {
                let mac_v = if cluster.len() > 1 {
                    subspace_mac(&cluster, &m.shape)
                } else {
                    mac(&last.shape, &m.shape)
                };
                if mac_v >= MAC_MIN {
                    let df = (m.freq_hz - last.freq_hz).abs() / last.freq_hz.abs().max(1e-300);
                    pairs.push((mac_v, -df, a, c));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
        let mut a_done = vec![false; active.len()];
        let mut c_to: Vec<Option<usize>> = vec![None; cand.len()];
        for (_, _, a, c) in pairs {
            if !a_done[a] && c_to[c].is_none() {
                a_done[a] = true;
                c_to[c] = Some(active[a]);
            }
        }
        let mut next_active = Vec::with_capacity(cand.len());
        for (c, m) in cand.into_iter().enumerate() {
            match c_to[c] {
                Some(t) => {
                    tracks[t].push(m);
                    next_active.push(t);
                }
                None if c < n_modes => {
                    tracks.push(vec![m]);
                    first.push(k);
                    next_active.push(tracks.len() - 1);
                }
                None => {}
            }
        }
        active = next_active;
    }
    // spare-only stubs never reach the table; tracks are numbered by start, then frequency
    let mut order: Vec<usize> = (0..tracks.len()).collect();
    order.sort_by(|&a, &b| {
        first[a]
            .cmp(&first[b])
            .then(tracks[a][0].freq_hz.total_cmp(&tracks[b][0].freq_hz))
    });
    let mut tracks_sorted = Vec::with_capacity(tracks.len());
    let mut first_sorted = Vec::with_capacity(tracks.len());
    let mut slots: Vec<Option<Vec<Mode>>> = tracks.into_iter().map(Some).collect();
    for &t in &order {
        tracks_sorted.push(slots[t].take().expect("each track once"));
        first_sorted.push(first[t]);
    }
    let mut c = Campbell {
        speeds_hz: speeds_hz.to_vec(),
        tracks: tracks_sorted,
        first: first_sorted,
        path,
    };
    resolve_degenerate_whirl(&mut c);
    Ok(c)
}

/// At a double root (e.g. an isotropic rotor at rest) the eigenvectors of the pair are any
/// combination of forward and backward, so the whirl found there means nothing: take it from
/// the nearest speed of the same track where the direction is clear.
fn resolve_degenerate_whirl(c: &mut Campbell) {
    let n_speeds = c.speeds_hz.len();
    for k in 0..n_speeds {
        for t in 0..c.tracks.len() {
            let Some(f) = c.mode_at(t, k).map(|m| m.freq_hz) else {
                continue;
            };
            let double = (0..c.tracks.len()).any(|u| {
                u != t
                    && c.mode_at(u, k)
                        .is_some_and(|m| (m.freq_hz - f).abs() <= 1e-6 * f.abs())
            });
            if !double {
                continue;
            }
            let (lo, len) = (c.first[t], c.tracks[t].len());
            let i = k - lo;
            let nearest = (1..len).find_map(|d| {
                [i.checked_sub(d), Some(i + d)]
                    .into_iter()
                    .flatten()
                    .filter(|&j| j < len)
                    .map(|j| c.tracks[t][j].whirl)
                    .find(|w| matches!(w, Whirl::Forward | Whirl::Backward))
            });
            if let Some(w) = nearest {
                c.tracks[t][i].whirl = w;
            }
        }
    }
}

impl Campbell {
    /// Mode of track `track` at speed index `k`, if the track covers that speed.
    pub fn mode_at(&self, track: usize, k: usize) -> Option<&Mode> {
        let lo = self.first[track];
        k.checked_sub(lo).and_then(|i| self.tracks[track].get(i))
    }

    /// The speeds (Hz) covered by track `track`.
    pub fn track_speeds_hz(&self, track: usize) -> &[f64] {
        let lo = self.first[track];
        &self.speeds_hz[lo..lo + self.tracks[track].len()]
    }

    /// Critical speeds: sign changes of freq_hz − speed_hz along each track.
    pub fn critical_speeds(&self) -> Vec<CriticalSpeed> {
        let mut out = Vec::new();
        for (m, tr) in self.tracks.iter().enumerate() {
            let sp = self.track_speeds_hz(m);
            for k in 1..tr.len() {
                let (s0, s1) = (sp[k - 1], sp[k]);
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
            for m in 0..self.tracks.len() {
                let Some(md) = self.mode_at(m, k) else {
                    continue;
                };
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
