//! Interpolation of bearing and seal coefficient tables in speed (the speed-dependent terms
//! of eq. 22, [`crate::rotor::SpeedTerm`]).
//!
//! Two rules, chosen per table:
//! - [`Interpolation::Linear`]: piecewise linear between rows, held constant beyond the first
//!   and last rows (no extrapolation). The default of hydrorotor's own files.
//! - [`Interpolation::Ross`]: what ROSS 2.3.0 (`BearingElement._process_coefficient`) does for
//!   the table sizes where it is reproduced exactly: one row is a constant; two rows are the
//!   straight line through them and three rows the parabola through them (scipy `interp1d`
//!   with `kind = 1, 2`), both **extrapolated** beyond the table. For four rows or more ROSS
//!   fits scipy's `UnivariateSpline` (FITPACK `curfit`, cubic, smoothing factor s = number
//!   of rows), a smoothing spline that does not pass through its own rows; hydrorotor does
//!   not reproduce that fit, and [`check`] refuses `Ross` for such tables.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// How a coefficient table is interpolated in speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Piecewise linear, constant outside the table.
    #[default]
    Linear,
    /// ROSS 2.3.0's rule for tables of 1–3 rows: polynomial through the rows, extrapolated.
    Ross,
}

impl Interpolation {
    /// The name used in files (`linear`, `ross`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Ross => "ross",
        }
    }

    /// Whether the rule extrapolates beyond the table (otherwise it holds the end rows).
    pub fn extrapolates(&self) -> bool {
        matches!(self, Interpolation::Ross)
    }
}

/// Largest table ROSS's rule is reproduced for.
pub const ROSS_MAX_ROWS: usize = 3;

/// Check that `kind` can interpolate a table of `rows` rows; `item` names it in the error.
pub fn check(kind: Interpolation, rows: usize, item: &str) -> Result<()> {
    if kind == Interpolation::Ross && rows > ROSS_MAX_ROWS {
        return Err(Error::invalid(
            item,
            format!(
                "interpolation `ross` is reproduced for tables of at most {ROSS_MAX_ROWS} rows; \
                 this one has {rows}: ROSS fits a FITPACK smoothing spline (s = {rows}) that \
                 hydrorotor does not reproduce; use interpolation = \"linear\""
            ),
        ));
    }
    Ok(())
}

/// Value at `x` of the table (`xs` strictly increasing, `ys` of the same length ≥ 1).
pub fn interpolate(kind: Interpolation, xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 1 {
        return ys[0];
    }
    match kind {
        Interpolation::Linear => {
            if x <= xs[0] {
                return ys[0];
            }
            if x >= xs[n - 1] {
                return ys[n - 1];
            }
            let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
            let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
            ys[k - 1] + t * (ys[k] - ys[k - 1])
        }
        Interpolation::Ross => {
            // Lagrange form of the polynomial through the (at most three) rows; beyond
            // ROSS_MAX_ROWS `check` has refused the table, so n ≤ 3 here.
            (0..n)
                .map(|i| {
                    let w: f64 = (0..n)
                        .filter(|&j| j != i)
                        .map(|j| (x - xs[j]) / (xs[i] - xs[j]))
                        .product();
                    w * ys[i]
                })
                .sum()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows are reproduced exactly by both rules; linear holds, ROSS extrapolates the line
    /// / parabola (values checked by hand: y = 1 + 2x and y = x² through the rows).
    #[test]
    fn rows_and_ends() {
        let xs = [0.0, 1.0];
        let ys = [1.0, 3.0];
        assert_eq!(interpolate(Interpolation::Linear, &xs, &ys, 2.0), 3.0);
        assert_eq!(interpolate(Interpolation::Ross, &xs, &ys, 2.0), 5.0);
        assert_eq!(interpolate(Interpolation::Linear, &xs, &ys, 0.5), 2.0);
        let xs = [0.0, 1.0, 2.0];
        let ys = [0.0, 1.0, 4.0];
        for (x, y) in [(0.5, 0.25), (3.0, 9.0), (-1.0, 1.0), (2.0, 4.0)] {
            assert!((interpolate(Interpolation::Ross, &xs, &ys, x) - y).abs() < 1e-14);
        }
        assert!(check(Interpolation::Ross, 4, "t").is_err());
        assert!(check(Interpolation::Linear, 40, "t").is_ok());
    }
}
