//! Finite-element rotor models (Friswell et al. 2010, ch. 5): elements in [`element`], the
//! model-file form and its assembly into a [`crate::rotor::RotorModel`] or a
//! [`crate::rotor::SparseRotor`] in [`assembly`], a scalable test rotor in [`uniform`].

pub mod assembly;
pub mod element;
pub mod uniform;

pub use assembly::FeRotorSpec;
pub use element::{Disk, Material, ShaftElement};
pub use uniform::uniform_rotor;
