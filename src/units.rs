//! Frequencies and speeds at the library's interfaces.
//!
//! The convention (see the crate docs): a plain `f64` frequency or speed argument is in **Hz**
//! and its name says so (`speed_hz`, `freq_hz`). The entry points where an angular speed is
//! natural — [`crate::system::CoupledSystem::new`], [`crate::rotor::modal::modes_at`],
//! [`crate::rotor::unbalance::response_at`], [`crate::rotor::reduction::ritz_reduce`] — take
//! `impl Into<RadPerS>`: a bare number does not compile, `Hz(100.0)` and `RadPerS(628.3)` both
//! do, and the compiler converts. Low-level matrix functions keep an `f64` whose name carries
//! the unit (`speed_rad_s`).
//!
//! ```
//! use hydrorotor::units::{Hz, RadPerS};
//! let w: RadPerS = Hz(50.0).into();
//! assert_eq!(w.0, std::f64::consts::TAU * 50.0);
//! assert!((Hz::from(w).0 - 50.0).abs() < 1e-12);
//! ```

use std::f64::consts::TAU;

/// A frequency or rotor speed in hertz (revolutions or cycles per second).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Hz(pub f64);

/// An angular frequency or rotor speed in rad/s.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct RadPerS(pub f64);

impl From<Hz> for RadPerS {
    /// ω = 2π f (the same bits as `2.0 * PI * f`).
    fn from(f: Hz) -> Self {
        RadPerS(TAU * f.0)
    }
}

impl From<RadPerS> for Hz {
    /// f = ω / 2π.
    fn from(w: RadPerS) -> Self {
        Hz(w.0 / TAU)
    }
}

impl Hz {
    /// The value in rad/s.
    pub fn rad_s(self) -> f64 {
        RadPerS::from(self).0
    }
}

impl RadPerS {
    /// The value in Hz.
    pub fn hz(self) -> f64 {
        Hz::from(self).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hz → rad/s is exactly the 2π·f the library used before (TAU = 2.0 * PI exactly).
    #[test]
    fn conversion_is_exact_2pi() {
        for f in [0.0, 1.0, 51.0, 100.0, 1234.5678] {
            assert_eq!(Hz(f).rad_s(), 2.0 * std::f64::consts::PI * f);
            assert!((RadPerS(Hz(f).rad_s()).hz() - f).abs() <= 1e-15 * f.max(1.0));
        }
    }
}
