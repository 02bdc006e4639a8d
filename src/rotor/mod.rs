//! The rotor (paper §6.1, eq. 22): M q̈ + P q̇ + Q q = Σ h.
//!
//! - [`model`]: [`RotorModel`], the rotor in generalised coordinates, whatever built it.
//! - [`fe`]: Timoshenko shaft elements, disks, bearings; assembly into a [`RotorModel`].
//! - [`file`](mod@file): model files in matrix form or FE form ([`load_rotor`]).
//! - [`modal`]: damped eigen-analysis at a speed, whirl direction.
//! - [`campbell`]: modes over speed, tracked by MAC; critical speeds.
//! - [`unbalance`]: steady unbalance response and orbits vs speed.
//! - [`sparse`]: [`SparseRotor`], the same model on one sparse pattern, and the LU of Z(s)
//!   reused over speeds — banded ([`banded`]) for an FE rotor, faer's sparse LU otherwise; [`sparse_modal`]: a few modes by shift-invert Krylov–Schur
//!   ([`krylov`]); [`size`]: memory estimates and the size guard, and the automatic choice
//!   between the dense and the sparse path.
//! - [`ross`]: ROSS 2.x rotor files read into the FE form; the actuator as a ROSS bearing.
//! - [`table`]: interpolation of bearing coefficient tables in speed.
//! - [`reduction`]: Ritz reduction to a few modes (optionally with static correction);
//!   [`craig_bampton`]: Craig–Bampton reduction of a large sparse rotor (actuator node kept)
//!   for the coupled system, with the accuracy check of its lowest modes.

pub mod banded;
pub mod builder;
pub mod campbell;
pub mod craig_bampton;
pub mod critical;
pub mod fe;
pub mod file;
pub mod krylov;
pub mod modal;
pub mod model;
pub mod reduction;
pub mod ross;
pub mod size;
pub mod sparse;
pub mod sparse_modal;
pub mod table;
pub mod unbalance;

pub use builder::RotorBuilder;
pub use file::{
    load_rotor, load_rotor_noted, load_rotor_sparse, load_rotor_sparse_noted, rotor_from_toml_str,
    to_matrix_entries_toml, to_matrix_toml,
};
pub use model::{RotorModel, SpeedTerm};
pub use sparse::SparseRotor;
