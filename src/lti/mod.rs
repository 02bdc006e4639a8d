//! Linear time-invariant systems, with no physics in them.
//!
//! - [`state_space`]: [`StateSpace`] `ẋ = A x + B u, y = C x + D u`; poles, DC gain,
//!   output feedback, output selection.
//! - [`balance`]: exact (power-of-two) diagonal balancing of A.
//! - [`dense`]: LU solve and eigen-decomposition with faer's parallelism passed explicitly.
//! - [`hessenberg`]: orthogonal Hessenberg reduction A = Q H Qᵀ (Householder).
//! - [`freq_response`]: frequency response at many frequencies in O(n²) per frequency on the
//!   Hessenberg form (Laub 1981) or O(n·m·p) on the modal form ([`modal_response`]), chosen by
//!   the eigenvector condition number, with backward-error checks and a dense fallback.
//! - [`schur`]: real Schur form (nalgebra) with block reordering and the quasi-triangular
//!   Lyapunov solve.
//! - [`lyapunov`]: Lyapunov equations by Bartels–Stewart or the matrix sign function, chosen by
//!   conditioning.
//! - [`riccati`]: the CARE by the Schur-vector method with Newton refinement, refusing only
//!   problems without a stabilising solution and naming the failed condition.
//! - [`discrete`]: matrix exponential, zero-order-hold discretisation (Van Loan 1978) and
//!   discrete-time simulation.
//! - [`margins`]: gain, phase and disk margins and the sensitivity peak of a loop from L(iω).
//! - [`c_code`]: a discrete-time system or a gain schedule as C99 code for a real-time target.
//!
//! No files here: the state-space file format is [`crate::io::state_space_file`].

pub mod balance;
pub mod c_code;
pub mod dense;
pub mod discrete;
pub mod freq_response;
pub mod hessenberg;
pub mod lyapunov;
pub mod margins;
pub mod modal_refine;
pub mod modal_response;
pub mod riccati;
pub mod schur;
pub mod state_space;

pub use discrete::{expm, zoh, DiscreteStateSpace};
pub use freq_response::{FreqResponse, FreqResponseMethod, FreqResponsePath};
pub use state_space::StateSpace;

/// Complex double, the same type as `faer::c64` and `num_complex::Complex64`.
pub type C64 = num_complex::Complex64;
