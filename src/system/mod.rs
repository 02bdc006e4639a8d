//! The rotor with the active chamber system (paper §6, eq. 23–30): coupled state space,
//! controllers, unbalance response and run-up.
//!
//! - [`coupled`]: state space of eq. 25–29 for any [`crate::rotor::RotorModel`].
//! - [`controller`]: any controller (static gain, gain schedule, dynamic) from one file, frozen
//!   at a speed for the closed-loop analyses.
//! - [`example`]: the default rotor of Fig. 9 (full and two-mode).
//! - [`margins`]: gain, phase and disk margins of the control loop at the valve inputs.
//! - [`sparse_response`]: the exact unbalance response with a large sparse rotor (the actuator
//!   as its frequency-dependent support, one sparse LU per speed).
//! - [`support`]: the actuator as a frequency-dependent bearing, k(ω) and c(ω), passive or
//!   under a gain.
//! - [`verdict`]: the checks after any design (cost change, gain/phase/disk margins, passive
//!   damping kept, stability) with hints.

pub mod bound;
pub mod control;
pub mod controller;
pub mod coupled;
pub mod dynamic;
pub mod example;
pub mod margins;
pub mod range;
pub mod response;
pub mod runup;
pub mod schedule;
pub mod sparse_response;
pub mod support;
pub mod uncertainty;
pub mod verdict;

pub use coupled::{CoupledSystem, Measured, OutputRow};
