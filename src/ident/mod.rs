//! Identification of the actuator from measurements (paper §5.2, Fig. 8): the frequency
//! response of x_L and ΔP_V against a noise voltage U_V estimated from recorded time series,
//! and a least-squares fit of the actuator parameters of eq. 16–17 to it.
//!
//! - [`spectral`]: Welch auto/cross spectra, H1 estimate and coherence (scipy conventions).
//! - [`model`]: F_x, F_P (eq. 16–17) with analytic log-parameter derivatives, zero-order-hold
//!   and window-smoothing corrections.
//! - [`lm`]: Levenberg–Marquardt on faer's column-pivoted QR.
//! - [`fit`]: the weighted fit, several starts, standard errors, 95 % intervals, correlations,
//!   identifiability warnings.
//! - [`data`]: reading time records and FRF files; the measured FRF type.
//! - [`synthetic`]: noise-excited records simulated with the exact zero-order-hold
//!   discretisation of the linear actuator (eq. 13) plus sensor noise.
//! - [`verdict`]: how far a fit can be trusted (noise level, whiteness, coherence, excitation).
//! - [`rng`]: seeded xoshiro256** and Gaussian deviates (re-export of [`crate::rng`]).

pub mod data;
pub mod fit;
pub mod lm;
pub mod model;
/// The crate's random source, re-exported where the identification code first had it.
pub use crate::rng;
pub mod spectral;
pub mod synthetic;
pub mod verdict;
