//! Time-domain simulation: a small ODE layer over diffsol and the input signals.
//!
//! - [`ode`]: [`integrate`] any [`OdeSystem`] ([`crate::ode`]: dimension, f(t, x), optional
//!   Jacobian–vector product) with error control (rtol/atol), output at requested sample times, step
//!   failure as an error; [`SimOptions`], [`Trajectory`].
//! - [`linear`]: any [`crate::lti::StateSpace`] plus input signals as an [`OdeSystem`].
//! - [`signal`] ([`crate::signal`], below the models): step, sine, linear/log chirp, band-limited white noise (seeded), CSV samples.
//! - [`actuator`]: one actuator run (nonlinear, eq. 13 or eq. 14) into a table + monitor.
//! - [`monitor`]: when and how far a run left the linear model's range (§3.1.1).
//! - [`accuracy`]: the error of a run's outputs, from a second run at rtol/100, and its verdict.
//!
//! A first-order system is integrated like this:
//! ```
//! use hydrorotor::sim::{integrate, OdeSystem, SimOptions};
//! struct Decay;
//! impl OdeSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -2.0 * x[0]; }
//! }
//! let t: Vec<f64> = (0..=10).map(|k| 0.1 * k as f64).collect();
//! let traj = integrate(&Decay, &[1.0], &t, &SimOptions::new(1e-8, vec![1e-12]),
//!                      &hydrorotor::progress::NoProgress).unwrap();
//! assert!((traj.states[10][0] - (-2.0f64).exp()).abs() < 1e-6);
//! ```

pub mod accuracy;
pub mod actuator;
pub mod linear;
pub mod monitor;
pub mod ode;

/// The input signals live below the models ([`crate::signal`]); re-exported here.
pub use crate::signal;
pub use crate::signal::{BandLimitedNoise, SampledSignal, Signal, Sweep};
pub use accuracy::{estimate_accuracy, Accuracy};
pub use actuator::{simulate_actuator, ActuatorRun, SimModel};
pub use linear::LinearOde;
pub use monitor::{Excursion, ValidityReport};
pub use ode::{integrate, Method, OdeSystem, SimOptions, SimStats, Trajectory};
