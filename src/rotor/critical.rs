//! Critical speeds refined on the exact eigenvalues (eq. 22), not read off the sweep grid: a
//! critical speed is a root of g(Ω) = f_m(Ω) − Ω/2π, where f_m is the damped natural frequency
//! (Hz) of the tracked mode m. The Campbell sweep brackets each root (a sign change of g
//! between two grid speeds); Brent's method ([`crate::numeric::brent_root`]) then solves it on
//! the eigenvalues computed at each trial speed, the mode followed by its shape (largest modal
//! assurance criterion against the track at the nearer grid speed). Tolerance 1e-12 of the
//! speed: the result is limited by the eigenvalues' own accuracy (≈ 1e-13 relative here).
//!
//! The solver takes the eigen-analysis as a closure (`speed_hz → modes`), so any modal
//! method (dense, shift-invert) can be refined the same way.

use super::campbell::{Campbell, CriticalSpeed};
use super::modal::{mac, Mode, Whirl};
use crate::error::{Error, Result};
use crate::numeric::brent_root;
use rayon::prelude::*;
use serde::Serialize;

/// Relative tolerance of the refined speed.
pub const SPEED_RTOL: f64 = 1e-12;

/// A critical speed refined on the exact eigenvalues.
#[derive(Debug, Clone, Serialize)]
pub struct RefinedCritical {
    /// Mode number (1-based, as in the Campbell table).
    pub mode: usize,
    /// Whirl of the mode at the critical speed.
    pub whirl: Whirl,
    /// Critical speed, Hz (= the mode's damped natural frequency there).
    pub speed_hz: f64,
    /// Width of Brent's final bracket, Hz (the refinement's own uncertainty).
    pub bracket_hz: f64,
    /// The grid estimate (linear interpolation between the sweep speeds), Hz.
    pub grid_speed_hz: f64,
    /// Damping ratio of the mode at the critical speed.
    pub damping_ratio: f64,
}

/// Root of `freq_hz(speed) − speed` in `[lo_hz, hi_hz]` (the evaluator gives the damped natural
/// frequency of one mode at a speed, both Hz): (speed, bracket width).
pub fn refine_crossing(freq_hz: &dyn Fn(f64) -> Result<f64>, lo_hz: f64, hi_hz: f64) -> Result<(f64, f64)> {
    brent_root(
        &|s| Ok(freq_hz(s)? - s),
        lo_hz,
        hi_hz,
        SPEED_RTOL * hi_hz.abs().max(1e-300),
    )
}

/// The mode of `modes` most like `shape` (largest MAC).
fn follow<'a>(modes: &'a [Mode], shape: &[num_complex::Complex64]) -> Result<&'a Mode> {
    modes
        .iter()
        .max_by(|a, b| mac(&a.shape, shape).total_cmp(&mac(&b.shape, shape)))
        .ok_or_else(|| Error::numerical("critical speed", "no mode at a trial speed"))
}

/// Every 1× crossing of the Campbell diagram `c`, refined with the eigen-analysis `modes`
/// (`speed_hz → modes`, e.g. `|s| modes_at(&model, Hz(s))`).
pub fn refined_critical_speeds(
    c: &Campbell,
    modes: &(dyn Fn(f64) -> Result<Vec<Mode>> + Sync),
) -> Result<Vec<RefinedCritical>> {
    refined_critical_speeds_guided(c, &|s, _| modes(s))
}

/// As [`refined_critical_speeds`] with an eigen-analysis that is told which mode is wanted:
/// `modes(speed_hz, guide)`, `guide` the tracked mode at the nearer grid speed (e.g.
/// [`modes_near_crossing_from`]: Newton's method from the guide, a Krylov run only where
/// Newton is refused).
pub fn refined_critical_speeds_guided(
    c: &Campbell,
    modes: &(dyn Fn(f64, &Mode) -> Result<Vec<Mode>> + Sync),
) -> Result<Vec<RefinedCritical>> {
    let grid: Vec<CriticalSpeed> = c.critical_speeds();
    // The crossings are independent: refined in parallel, reported in the grid's order.
    grid.into_par_iter().map(|g| refine_one(c, &g, modes)).collect()
}

/// One grid crossing `g` of `c` refined (see [`refined_critical_speeds`]).
fn refine_one(
    c: &Campbell,
    g: &CriticalSpeed,
    modes: &(dyn Fn(f64, &Mode) -> Result<Vec<Mode>> + Sync),
) -> Result<RefinedCritical> {
    {
        let tr = &c.tracks[g.mode - 1];
        // The grid interval of the track (which may start or end inside the range) holding
        // the crossing.
        let sp = c.track_speeds_hz(g.mode - 1);
        let k = sp
            .windows(2)
            .position(|w| w[0] <= g.speed_hz && g.speed_hz <= w[1])
            .unwrap_or(0);
        let (lo, hi) = (sp[k], sp[(k + 1).min(sp.len() - 1)]);
        if hi <= lo {
            return Ok(RefinedCritical {
                mode: g.mode,
                whirl: g.whirl,
                speed_hz: g.speed_hz,
                bracket_hz: 0.0,
                grid_speed_hz: g.speed_hz,
                damping_ratio: tr[k].damping_ratio,
            });
        }
        let mid = 0.5 * (lo + hi);
        let mode_at = |s: f64| -> Result<Mode> {
            let guide = if s <= mid { &tr[k] } else { &tr[k + 1] };
            Ok(follow(&modes(s, guide)?, &guide.shape)?.clone())
        };
        let (speed, width) = refine_crossing(&|s| Ok(mode_at(s)?.freq_hz), lo, hi)?;
        let m = mode_at(speed)?;
        Ok(RefinedCritical {
            mode: g.mode,
            whirl: m.whirl,
            speed_hz: speed,
            bracket_hz: width,
            grid_speed_hz: g.speed_hz,
            damping_ratio: m.damping_ratio,
        })
    }
}

/// The verdict on a Campbell sweep and its refined critical speeds:
/// - **refinement**: the largest final Brent bracket as a fraction of its speed (or of 1e-3 of
///   the top speed, for a crossing near 0 Hz) ≤ 1e-9;
/// - **modes tracked high enough**: min over the sweep of f_top(Ω) − Ω ≥ 0, f_top the highest
///   tracked mode's damped frequency (Hz). While the highest tracked mode stays above the 1×
///   line, every higher mode (above it at each speed) does too, so no critical speed in the range
///   was missed; otherwise one may have been, and the hint says to track more modes.
pub fn campbell_verdict(c: &Campbell, crit: &[RefinedCritical]) -> crate::verdict::Verdict {
    use crate::verdict::{Bound, Check, Hint, Verdict};
    let mut v = Verdict::new("Campbell critical speeds");
    // Relative to the speed, or to 1e-3 of the sweep's top speed for a crossing near 0 Hz (a
    // free-body mode, e.g. a housing with nothing holding it): Brent's tolerance there is set
    // by the bracket's grid end, not by the tiny speed itself.
    let floor = 1e-3 * c.speeds_hz.iter().copied().fold(0.0, f64::max);
    let worst = crit
        .iter()
        .map(|r| r.bracket_hz / r.speed_hz.abs().max(floor).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    v.push(Check::new(
        "refinement bracket / speed",
        worst,
        Bound::AtMost,
        1e-9,
        format!(
            "{} critical speed(s), each a root of f_m(Ω) − Ω solved on the exact eigenvalues",
            crit.len()
        ),
    ));
    // The highest tracked mode at each speed (tracks may start or end inside the range).
    let top = c.speeds_hz.iter().enumerate().filter_map(|(k, &s)| {
        (0..c.tracks.len())
            .filter_map(|t| c.mode_at(t, k))
            .map(|m| m.freq_hz)
            .reduce(f64::max)
            .map(|f| (f - s, s))
    });
    let n_top = (0..c.speeds_hz.len())
        .map(|k| (0..c.tracks.len()).filter(|&t| c.mode_at(t, k).is_some()).count())
        .min()
        .unwrap_or(0);
    if !c.tracks.is_empty() {
        let (gap, at) = top.fold((f64::INFINITY, f64::NAN), |a, b| if b.0 < a.0 { b } else { a });
        v.push(Check::new(
            "highest tracked mode above 1× (Hz)",
            gap,
            Bound::AtLeast,
            0.0,
            format!(
                "the highest of the {n_top} tracked modes minus the spin speed, smallest at {at} Hz: below 0 an untracked higher mode may cross 1× in the range too"
            ),
        ));
        if gap < 0.0 {
            v.hint(Hint::about(
                "modes",
                format!(
                    "track more modes than {n_top}: the highest tracked one crosses the 1× line, so a critical speed of a higher mode may be missing"
                ),
            ));
        }
    }
    v
}

/// Modes the refinement of a crossing needs at trial speed `speed_hz` on the sparse path: the
/// tracked mode crosses 1× there, so its frequency is near `speed_hz`, and the
/// [`REFINE_NEAREST_MODES`] modes nearest `speed_hz` (shift-invert at i·2π·speed_hz) hold it at a
/// fraction of the cost of the lowest `n_lowest` the sweep computes (a basis of 26 Krylov
/// vectors instead of 2·n_lowest + 4 + max(16, …)). Where that shift fails (an undamped mode
/// exactly at the shift: Z(σ) singular) the lowest `n_lowest` are computed instead.
pub fn modes_near_crossing(
    model: &super::sparse::SparseRotor,
    speed_hz: f64,
    n_lowest: usize,
) -> Result<Vec<Mode>> {
    use super::sparse_modal::{modes_sparse, ModeTarget};
    let speed = crate::units::Hz(speed_hz);
    match modes_sparse(model, speed, REFINE_NEAREST_MODES, ModeTarget::NearHz(speed_hz)) {
        Ok(m) if !m.is_empty() => Ok(m),
        _ => modes_sparse(model, speed, n_lowest, ModeTarget::Lowest),
    }
}

/// The mode continuing `guide` at `speed_hz` by Newton's method
/// ([`super::sparse_modal::mode_by_newton`]: one banded LU per step), or where Newton is
/// refused (no convergence, another branch) the modes of [`modes_near_crossing`]: the
/// evaluator of [`refined_critical_speeds_guided`] on the sparse path.
pub fn modes_near_crossing_from(
    model: &super::sparse::SparseRotor,
    speed_hz: f64,
    n_lowest: usize,
    guide: &Mode,
) -> Result<Vec<Mode>> {
    match super::sparse_modal::mode_by_newton(model, crate::units::Hz(speed_hz), guide) {
        Ok(Some(m)) => Ok(vec![m]),
        _ => modes_near_crossing(model, speed_hz, n_lowest),
    }
}

/// Modes computed at each trial speed of a crossing's refinement on the sparse path
/// ([`modes_near_crossing`]).
pub const REFINE_NEAREST_MODES: usize = 6;
