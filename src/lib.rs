//! # hydrorotor
//!
//! Model, simulate, identify and design an electrohydraulic *active chamber* actuator — a servo
//! valve driving two elastic-membrane oil chambers that push on a bearing housing — and the
//! rotor it controls, after the paper *Hydraulic actuator system for rotor control*.
//!
//! All quantities are SI inside; names carry units where they are not obvious
//! (`freq_hz`, `pressure_pa`).
//!
//! ## Using the library (more in `docs/library.md`)
//!
//! - **Units.** A plain `f64` frequency or speed argument is in Hz and named so (`speed_hz`,
//!   `freq_hz`). The entry points where an angular speed is natural
//!   ([`system::CoupledSystem::new`], [`rotor::modal::modes_at`],
//!   [`rotor::unbalance::response_at`], [`rotor::reduction::ritz_reduce`]) take
//!   `impl Into<`[`units::RadPerS`]`>`: pass `Hz(100.0)` or `RadPerS(628.3)`; a bare number does
//!   not compile. Low-level matrix functions keep an `f64` named `speed_rad_s`.
//! - **Features.** `cli` (clap, indicatif, anyhow: the `hydrorotor` binary) and `plot`
//!   (plotters: SVG figures and [`paper`]) are on by default. With `default-features = false`
//!   the library keeps every model, analysis and file format, and the plot panel data
//!   ([`plot::Panel`]), without those crates.
//! - **Builders and defaults.** [`rotor::RotorBuilder`] (an FE rotor in a few lines, validated by
//!   the file reader's rules), [`actuator::ActuatorParams`]`::default()` (Fig. 6; set what you
//!   change with `..Default::default()`), [`system::control::DesignWeights`],
//!   [`ident::fit::FitOptions`], [`system::margins::MarginGrid`] implement `Default`.
//! - **Matrices.** Public matrices are faer 0.24 `Mat<f64>` / `Mat<c64>`. From a row-major slice:
//!   `Mat::from_fn(r, c, |i, j| v[i * c + j])`; to one: `(0..r).flat_map(|i| (0..c).map(move |j|
//!   m[(i, j)]))`. The features `nalgebra` and `ndarray` add [`convert`] (`to_nalgebra`,
//!   `from_nalgebra`, `to_ndarray`, `from_ndarray`).
//! - **No global state.** The library never changes faer's global parallelism; sweeps run their
//!   speeds in parallel on rayon and pass `Par::Seq` to the per-speed factorisations
//!   ([`lti::dense`]). A program may call `faer::set_global_parallelism` itself.
//! - **Errors** ([`Error`]) name the library's own fields and arguments (`fmin_hz`, `node`),
//!   never a CLI flag; the binary maps them to its flags.
//!
//! ```
//! use hydrorotor::actuator::ActuatorParams;
//! use hydrorotor::system::control::{design_output_feedback, DesignWeights};
//! use hydrorotor::system::example::default_rotor_two_mode;
//! use hydrorotor::system::CoupledSystem;
//! use hydrorotor::units::Hz;
//!
//! let actuator = ActuatorParams::paper_fig6();
//! let ex = default_rotor_two_mode().unwrap();
//! // Coupled system (eq. 25–30) at 100 Hz: the speed's unit is in its type.
//! let cs = CoupledSystem::new(&ex.rotor, &actuator, Hz(100.0), &[]).unwrap();
//! assert_eq!(cs.plant.n_inputs(), 2);
//! // Static output feedback designed at 100 Hz (an `f64` speed argument is Hz).
//! let design = design_output_feedback(&ex.rotor, &actuator, 100.0, &DesignWeights::default(), None).unwrap();
//! let closed = cs.closed_loop_a(&design.gain).unwrap();
//! let ev = hydrorotor::system::response::balanced_eigenvalues(&closed).unwrap();
//! assert!(ev.iter().all(|l| l.re < 0.0), "the designed loop is stable");
//! ```
//!
//! ## Paper equations and where they live
//!
//! | eq. | what | item |
//! |---|---|---|
//! | 1 | servo valve PT2, Q_V = K_v F_valve U_V | [`actuator::transfer::f_valve`], [`actuator::chamber`] |
//! | 5 | linearised flow law Q = Q_V − K_pq ΔP_V | [`actuator::chamber`] |
//! | 6 | continuity Q = A* ẋ_L + K* ΔṖ_V | [`actuator::chamber`] |
//! | 8 | force balance F* = A* ΔP_V − c_L x_L | [`actuator::chamber`], output `f_star_n` |
//! | 6–8 (membranes) | A* = n A_m, c_L = 2n c_m from plate theory | [`actuator::membrane::design`], [`actuator::membrane::plate`] |
//! | 7 | K* = V_L/(4β_K) + K_M | [`actuator::membrane::MembraneDerived`] |
//! | §3 | membrane stresses, permitted strain, safety factor | [`actuator::membrane::stress`], [`actuator::membrane::check`] |
//! | 9–11 | F* = F_V U_V − F_L x_L | [`actuator::transfer::f_v`], [`actuator::transfer::f_l`] |
//! | 12 | C_K = K*/K_pq | [`actuator::ActuatorParams::c_k_s`] |
//! | 13 | time-domain actuator model (full) | [`actuator::actuator_state_space`] with [`actuator::ModelKind::Full`] |
//! | 14 | simplified model, b, d_L | [`actuator::actuator_state_space`] with [`actuator::ModelKind::Simplified`], [`actuator::ActuatorParams::b_n_per_v`], [`actuator::ActuatorParams::d_l_ns_per_m`] |
//! | 15 | mass load F* = m s² x_L | [`actuator::chamber`] |
//! | 16 | F_x = x_L/U_V | [`actuator::transfer::f_x`] |
//! | 17 | F_P = ΔP_V/U_V | [`actuator::transfer::f_p`] |
//! | 18–19 | α(s), ω_α | [`actuator::transfer::alpha`], [`actuator::ActuatorParams::omega_alpha_rad_s`] |
//! | 20–21 | β(s), ω_β | [`actuator::transfer::beta`], [`actuator::ActuatorParams::omega_beta_rad_s`] |
//! | 22 | rotor M q̈ + P q̇ + Q q = h | [`rotor::RotorModel`] |
//! | 22 | FE rotor: Timoshenko shaft, disks, point masses, bearings (tables vs speed) → M, D, G, Q | [`rotor::fe`] |
//! | 22, 24 | rotor files: matrix form and FE form | [`rotor::load_rotor`], [`rotor::file`] |
//! | 22 | damped modes, whirl, log dec; Campbell (MAC tracking), critical speeds | [`rotor::modal::modes_at`], [`rotor::campbell::campbell`] |
//! | 22 | steady unbalance response h = Ω² Re(u e^{iΩt}) | [`rotor::unbalance::unbalance_response`] |
//! | 22, 24 | Ritz reduction to n modes (§6.1), reduced J_L | [`rotor::reduction::ritz_reduce`] |
//! | 24 | J_L, Jacobian of the actuator bearing | [`rotor::RotorModel::bearing_jacobian`] |
//! | 1, 2–4 | spool PT2 saturated at U_N; √ law of the loaded four-way valve with leakage | [`actuator::valve::FourWayValve`], [`actuator::valve::flow_sqrt`], [`actuator::nonlinear::NonlinearActuator`] |
//! | 5 (nonlinear check) | eq. 5 as the centre linearisation of eq. 2–4 | [`actuator::valve::flow_linear`], `tests/sim_nonlinear.rs` |
//! | 6–8, 15 (nonlinear) | both chambers as states (capacitance 2K* each), force, mass | [`actuator::nonlinear`] |
//! | 13–14 (time domain) | stiff integration of any model, validity monitor (§3.1.1) | [`sim::integrate`], [`sim::simulate_actuator`], [`sim::ValidityReport`] |
//! | Fig. 6 | actuator data | [`actuator::ActuatorParams::paper_fig6`] |
//! | Fig. 7 | simulated transfer characteristic | [`paper::fig7`] |
//! | 16–17 (fit) | F_x, F_P in polynomial form with ∂/∂ln θ; ZOH and window corrections | [`ident::model::frf_and_log_derivatives`], [`ident::model::measured_model`] |
//! | §5, Fig. 8 | H1 FRF and coherence from noise excitation (Welch) | [`ident::spectral::welch_spectra`] |
//! | §5 | fit of c_L, K_pq, K_v, K* (or any subset) with intervals | [`ident::fit::fit`] |
//! | Fig. 8 | synthetic noise-excited measurement and fit | [`paper::fig8`] |
//! | (13, sampled) | zero-order-hold discretisation, discrete simulation | [`lti::discrete::zoh`], [`lti::DiscreteStateSpace::simulate`] |
//! | 23–24 | h_B = J_Lᵀ F*, [x_L, y_L] = J_L q | [`system::coupled`] |
//! | 25–29 | coupled state z, ż = A z + B u | [`system::CoupledSystem::new`] |
//! | 30 | Q̄ = Q + J_Lᵀ J_L c_L | [`system::CoupledSystem::new`] |
//! | §6.2 | constant controller at 100 Hz, unbalance response | [`system::control`], [`system::response`], [`system::runup`] |
//! | 26–29 (closed loop) | gain, phase and disk margins of the loop at the valve inputs | [`system::margins`], [`lti::margins`] |
//! | 8, 11, 13 (closed loop) | the actuator as a frequency-dependent bearing k(ω), c(ω); pressure feedback as a throttle (§3.1.5) | [`system::support`] |
//! | Fig. 9–10 | rotor with the actuator, response with/without control | [`system::example`], [`paper::fig10`] |
//! | — | units of frequencies and speeds at the interfaces | [`units::Hz`], [`units::RadPerS`] |
//! | 22 (builder) | an FE rotor built in code | [`rotor::RotorBuilder`] |
//! | — | the one seeded random source (noise signals, synthetic records, multi-start) | [`rng::Xoshiro256`] |
//! | 13, 25–29 (export) | state-space models as JSON for python-control, MATLAB | [`io::state_space_file`], [`system::CoupledSystem::plant_with_forces`] |
//! | §6.2 (API) | API 617 required separation margins and verdicts | [`standards::api617_report`] |

pub mod actuator;
pub mod convert;
pub mod error;
pub mod ident;
pub mod io;
pub mod large_alloc;
pub mod limits;
pub mod lti;
pub mod numeric;
pub mod ode;
#[cfg(feature = "plot")]
pub mod paper;
pub mod plot;
pub mod progress;
#[cfg(feature = "plot")]
pub mod report;
pub mod rng;
pub mod rotor;
pub mod signal;
pub mod sim;
pub mod standards;
pub mod system;
pub mod units;
pub mod verdict;

pub use error::{Error, Result};
