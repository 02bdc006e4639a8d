//! Stated maxima for counts, sizes and durations, and the memory estimate that every large
//! allocation is checked against before it is made.
//!
//! A request that would exceed one of these is refused with a one-line error naming the input,
//! the value and the limit, instead of aborting on allocation or running for days. The numbers
//! are far above any sensible engineering use (a 10⁶-point Bode plot, an hour of run-up at 250 Hz)
//! and far below what breaks the process.
//!
//! [`check_memory`] is the one place to add estimates for new analyses; the rotor's dense and
//! sparse paths estimate their memory in `rotor::size` and check it against
//! [`MEMORY_BUDGET_BYTES`] (and the memory the machine has free) there.

use crate::error::{Error, Result};

/// Largest working memory an analysis may plan for, bytes (4 GiB).
pub const MEMORY_BUDGET_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Largest number of frequencies of one frequency sweep (Bode, support, margins grids).
pub const MAX_FREQ_POINTS: usize = 1_000_000;

/// Largest number of speeds of one speed sweep.
pub const MAX_SPEEDS: usize = 1_000_000;

/// Frequencies of a sweep, Hz: [`MIN_FREQ_HZ`, `MAX_FREQ_HZ`] (outside, a value is a unit error
/// and the phase tracking / rounding of `2πf` break down).
pub const MIN_FREQ_HZ: f64 = 1e-9;
/// See [`MIN_FREQ_HZ`].
pub const MAX_FREQ_HZ: f64 = 1e12;

/// Highest rotor speed, Hz (6·10⁶ rpm; the fastest machines turn at ~3·10⁴ Hz).
pub const MAX_SPEED_HZ: f64 = 1e5;

/// Largest number of output samples of one time simulation.
pub const MAX_SAMPLES: usize = 100_000_000;

/// Largest number of rotor revolutions of one run-up (an hour at 250 Hz is 9·10⁵).
pub const MAX_REVOLUTIONS: f64 = 1e6;

/// Largest input file (TOML, CSV), bytes (1 GiB).
pub const MAX_INPUT_FILE_BYTES: u64 = 1 << 30;

/// Largest number of shaft elements of an FE rotor file (after `count` is expanded).
pub const MAX_SHAFT_ELEMENTS: usize = 100_000;

/// Refuse `what` when its working memory `bytes` exceeds [`MEMORY_BUDGET_BYTES`]; `hint` says
/// how to make it smaller.
pub fn check_memory(what: &str, bytes: f64, hint: &str) -> Result<()> {
    if bytes.is_finite() && bytes <= MEMORY_BUDGET_BYTES {
        Ok(())
    } else {
        Err(Error::invalid(
            what,
            format!(
                "needs about {} of memory, more than the {} allowed; {hint}",
                fmt_bytes(bytes),
                fmt_bytes(MEMORY_BUDGET_BYTES)
            ),
        ))
    }
}

/// Bytes of `count` dense real `n × n` matrices.
pub fn dense_matrices_bytes(n: usize, count: usize) -> f64 {
    (n as f64) * (n as f64) * 8.0 * count as f64
}

/// Bytes of a dense real eigen-decomposition of an `n × n` matrix with complex eigenvectors
/// (the matrix, its Schur form and workspace, and the complex eigenvector matrix: about six
/// real `n × n` arrays).
pub fn dense_eigen_bytes(n: usize) -> f64 {
    dense_matrices_bytes(n, 6)
}

/// `n` as a human-readable byte count (`4.0 GiB`).
pub fn fmt_bytes(n: f64) -> String {
    if !n.is_finite() {
        return "an unbounded amount".into();
    }
    let units = ["B", "kiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = n;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u + 1 == units.len() && v >= 1024.0 {
        return format!("{} {}", crate::error::fmt_value(v), units[u]);
    }
    format!("{v:.1} {}", units[u])
}

/// Check a count `n` given as `what` against `[lo, hi]`.
pub fn check_count(what: &str, n: usize, lo: usize, hi: usize) -> Result<()> {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        Err(Error::invalid(
            what,
            format!("{n} is out of range: must be {lo}…{hi}"),
        ))
    }
}

/// Check sweep frequencies (Hz) given as `what`: at least one, at most [`MAX_FREQ_POINTS`], each
/// finite and within [`MIN_FREQ_HZ`, `MAX_FREQ_HZ`].
pub fn check_freqs_hz(what: &str, freqs_hz: &[f64]) -> Result<()> {
    check_count(
        &format!("{what} (number of frequencies)"),
        freqs_hz.len(),
        1,
        MAX_FREQ_POINTS,
    )?;
    for &f in freqs_hz {
        crate::error::require_magnitude(what, f, MIN_FREQ_HZ, MAX_FREQ_HZ)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_guard_refuses_above_budget_and_says_how_much() {
        assert!(check_memory("x", 1e9, "").is_ok());
        let e = check_memory("rotor modal", dense_eigen_bytes(16_008), "use fewer elements")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("11.5 GiB") && e.contains("4.0 GiB") && e.contains("fewer"),
            "{e}"
        );
        assert!(check_memory("x", f64::NAN, "").is_err());
    }

    #[test]
    fn counts_and_frequencies() {
        assert!(check_count("--points", 4_294_967_297, 2, MAX_FREQ_POINTS).is_err());
        assert!(check_freqs_hz("--freqs-hz", &[1.0, 1e308]).is_err());
        assert!(check_freqs_hz("--freqs-hz", &[]).is_err());
        assert!(check_freqs_hz("--freqs-hz", &[1e-3, 1e6]).is_ok());
        assert_eq!(fmt_bytes(1536.0), "1.5 kiB");
    }
}
