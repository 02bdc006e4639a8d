//! Rotor model files (TOML), in two forms, told apart by their top-level keys:
//!
//! - **matrix form** (a `[rotor]` table), for rotors from other programs (eq. 22, 24):
//!   ```toml
//!   [rotor]
//!   mass = [[...], ...]               # M, f × f, symmetric positive definite
//!   damping = [[...], ...]            # D
//!   gyroscopic = [[...], ...]         # G; P(Ω) = D + Ω·G, Ω in rad/s
//!   stiffness = [[...], ...]          # Q (eq. 22)
//!   bearing_jacobian = [[...], [...]] # J_L, 2 × f: [x_L, y_L] = J_L·q (eq. 24)
//!   unbalance_re = [...]              # optional, f entries, kg·m: h(t) =
//!   unbalance_im = [...]              #   Ω²·Re((unbalance_re + i·unbalance_im)·e^{iΩt})
//!   dof_names = ["x0", "y0", ...]     # optional; `x<k>`/`y<k>` pairs name node k
//!
//!   [[rotor.speed_term]]              # optional, any number: speed-dependent bearings
//!   name = "bearing at node 0"        #   Q(Ω) += T·K_b(Ω)·Tᵀ, P(Ω) += T·C_b(Ω)·Tᵀ
//!   map = [[1.0, 0.0], [0.0, 1.0], ...]   # T, f × 2
//!   speeds_hz = [0.0, 50.0]
//!   stiffness_n_per_m = [[1e6, 0, 0, 1e6], [2e6, 0, 0, 2e6]]  # [k_xx, k_xy, k_yx, k_yy] per speed
//!   damping_n_s_per_m = [[0, 0, 0, 0], [100, 0, 0, 100]]     # (old keys stiffness_n_m, damping_ns_m still read)
//!   ```
//! - **FE form** (`[[shaft]]`, `[[material]]`, … at top level), see
//!   [`crate::rotor::fe::assembly`].
//! - **ROSS form**: a file saved by ROSS 2.x (`Rotor.save`), recognised by its content
//!   (`ross_version`, `ShaftElement_…` tables) and read into the FE form, see
//!   [`crate::rotor::ross`].
//!
//! Every error names the file, the item and the value.

use super::fe::FeRotorSpec;
use super::model::{RotorModel, SpeedTerm};
use super::ross::{from_ross_table, is_ross, RossImport};
use super::sparse::SparseRotor;
use super::table::Interpolation;
use crate::error::{Error, Result};
use crate::io::{from_toml_str, read_text};
use faer::Mat;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `[rotor]` table of the matrix form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixRotor {
    /// M, f×f.
    pub mass: Vec<Vec<f64>>,
    /// D, f×f.
    pub damping: Vec<Vec<f64>>,
    /// G, f×f (per rad/s).
    pub gyroscopic: Vec<Vec<f64>>,
    /// Q, f×f.
    pub stiffness: Vec<Vec<f64>>,
    /// J_L, 2×f.
    pub bearing_jacobian: Vec<Vec<f64>>,
    /// Re u, f entries, kg·m (zero if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unbalance_re: Option<Vec<f64>>,
    /// Im u, f entries, kg·m (zero if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unbalance_im: Option<Vec<f64>>,
    /// Coordinate names (default `q0`, `q1`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dof_names: Option<Vec<String>>,
    /// Speed-dependent bearing terms (`[[rotor.speed_term]]`), e.g. of a reduced FE model
    /// with bearing tables.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_term: Vec<MatrixSpeedTerm>,
}

/// A speed-dependent 2×2 bearing term in matrix form: Q(Ω) += T K_b(Ω) Tᵀ,
/// P(Ω) += T C_b(Ω) Tᵀ, coefficients interpolated linearly in speed (see
/// [`crate::rotor::SpeedTerm`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixSpeedTerm {
    /// Name, for messages.
    pub name: String,
    /// T, f × 2.
    pub map: Vec<Vec<f64>>,
    /// Table speeds, Hz, strictly increasing.
    pub speeds_hz: Vec<f64>,
    /// `[k_xx, k_xy, k_yx, k_yy]` per speed, N/m.
    #[serde(rename = "stiffness_n_per_m", alias = "stiffness_n_m")]
    pub stiffness_n_m: Vec<[f64; 4]>,
    /// `[c_xx, c_xy, c_yx, c_yy]` per speed, N·s/m.
    #[serde(rename = "damping_n_s_per_m", alias = "damping_ns_m")]
    pub damping_ns_m: Vec<[f64; 4]>,
    /// `linear` (default) or `ross` (see [`crate::rotor::table`]).
    #[serde(default, skip_serializing_if = "is_linear")]
    pub interpolation: Interpolation,
}

fn is_linear(i: &Interpolation) -> bool {
    *i == Interpolation::Linear
}

/// The matrix-form file: one `[rotor]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixRotorFile {
    /// The matrices.
    pub rotor: MatrixRotor,
}

fn to_mat(name: &str, rows: &[Vec<f64>], nrows: usize, ncols: usize) -> Result<Mat<f64>> {
    use crate::io::matrix_rows::{from_rows, RowsDefect};
    from_rows(rows, nrows, ncols).map_err(|d| {
        Error::invalid(
            format!("rotor matrix `{name}`"),
            match d {
                RowsDefect::Rows { found } => {
                    format!("has {found} rows, expected {nrows} (f = {ncols} from the rows of `mass`)")
                }
                RowsDefect::RowLength { row, found } => format!(
                    "row {row} has {found} entries, expected {ncols} (the matrix must be {nrows}×{ncols})"
                ),
                RowsDefect::NonFinite { row, col, value } => {
                    format!("entry [{row}][{col}] = {value} is not finite")
                }
            },
        )
    })
}

impl MatrixRotor {
    /// Build and validate the [`RotorModel`].
    pub fn to_model(&self) -> Result<RotorModel> {
        let f = self.mass.len();
        if f == 0 {
            return Err(Error::invalid(
                "rotor matrix `mass`",
                "is empty: the rotor needs at least one coordinate",
            ));
        }
        let mass = to_mat("mass", &self.mass, f, f)?;
        let damping = to_mat("damping", &self.damping, f, f)?;
        let gyroscopic = to_mat("gyroscopic", &self.gyroscopic, f, f)?;
        let stiffness = to_mat("stiffness", &self.stiffness, f, f)?;
        let bearing_jacobian = to_mat("bearing_jacobian", &self.bearing_jacobian, 2, f)?;
        let part = |name: &str, v: &Option<Vec<f64>>| -> Result<Vec<f64>> {
            match v {
                None => Ok(vec![0.0; f]),
                Some(v) if v.len() != f => Err(Error::invalid(
                    format!("rotor `{name}`"),
                    format!("has {} entries, expected f = {f}", v.len()),
                )),
                Some(v) => match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                    Some((i, x)) => Err(Error::invalid(
                        format!("rotor `{name}`"),
                        format!("entry [{i}] = {x} is not finite"),
                    )),
                    None => Ok(v.clone()),
                },
            }
        };
        let re = part("unbalance_re", &self.unbalance_re)?;
        let im = part("unbalance_im", &self.unbalance_im)?;
        let unbalance = re.iter().zip(&im).map(|(&r, &i)| Complex64::new(r, i)).collect();
        let dof_names = match &self.dof_names {
            Some(n) => n.clone(),
            None => (0..f).map(|i| format!("q{i}")).collect(),
        };
        let speed_terms = self
            .speed_term
            .iter()
            .enumerate()
            .map(|(k, t)| {
                Ok(SpeedTerm {
                    name: t.name.clone(),
                    map: to_mat(&format!("speed_term #{} map", k + 1), &t.map, f, 2)?,
                    speeds_rad_s: t
                        .speeds_hz
                        .iter()
                        .map(|h| h * 2.0 * std::f64::consts::PI)
                        .collect(),
                    stiffness: t.stiffness_n_m.clone(),
                    damping: t.damping_ns_m.clone(),
                    interpolation: t.interpolation,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let model = RotorModel {
            mass,
            damping,
            gyroscopic,
            stiffness,
            bearing_jacobian,
            unbalance,
            dof_names,
            speed_terms,
        };
        model.validate()?;
        Ok(model)
    }

    /// The matrix form of `model` (speed-dependent bearing tables included).
    pub fn from_model(model: &RotorModel) -> Result<Self> {
        let rows = crate::io::matrix_rows::to_rows;
        Ok(MatrixRotor {
            mass: rows(&model.mass),
            damping: rows(&model.damping),
            gyroscopic: rows(&model.gyroscopic),
            stiffness: rows(&model.stiffness),
            bearing_jacobian: rows(&model.bearing_jacobian),
            unbalance_re: Some(model.unbalance.iter().map(|c| c.re).collect()),
            unbalance_im: Some(model.unbalance.iter().map(|c| c.im).collect()),
            dof_names: Some(model.dof_names.clone()),
            speed_term: model
                .speed_terms
                .iter()
                .map(|t| MatrixSpeedTerm {
                    name: t.name.clone(),
                    map: rows(&t.map),
                    speeds_hz: t
                        .speeds_rad_s
                        .iter()
                        .map(|w| w / (2.0 * std::f64::consts::PI))
                        .collect(),
                    stiffness_n_m: t.stiffness.clone(),
                    damping_ns_m: t.damping.clone(),
                    interpolation: t.interpolation,
                })
                .collect(),
        })
    }
}

/// Which form a rotor file is in.
#[derive(Debug, Clone, PartialEq)]
pub enum RotorFile {
    /// `[rotor]` table of matrices.
    Matrix(Box<MatrixRotorFile>),
    /// Shaft elements, disks, bearings.
    Fe(Box<FeRotorSpec>),
    /// A ROSS 2.x rotor, read into the FE form.
    Ross(Box<RossImport>),
}

impl RotorFile {
    /// Parse `text`; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        // A `[rotor]` (matrix form) or `[[shaft]]` (FE form) header line: parse typed at once, so
        // a large matrix file (ROSS's compressor: 1.1 MB, 0.13 s) is read once, not twice.
        // Anything else, or a typed parse that fails, goes through the detection below, whose
        // errors name the line.
        let header = |h: &str| text.lines().any(|l| l.trim() == h);
        if header("[rotor]") {
            if let Ok(m) = from_toml_str(text, origin) {
                return Ok(RotorFile::Matrix(Box::new(m)));
            }
        } else if header("[[shaft]]") {
            if let Ok(f) = from_toml_str(text, origin) {
                return Ok(RotorFile::Fe(Box::new(f)));
            }
        }
        let table: toml::Table = from_toml_str(text, origin)?;
        if is_ross(&table) {
            let import = from_ross_table(&table).map_err(|e| in_file(origin, e))?;
            Ok(RotorFile::Ross(Box::new(import)))
        } else if table.contains_key("rotor") {
            Ok(RotorFile::Matrix(Box::new(from_toml_str(text, origin)?)))
        } else if table.contains_key("shaft") {
            Ok(RotorFile::Fe(Box::new(from_toml_str(text, origin)?)))
        } else {
            Err(Error::Parse {
                file: origin.to_string(),
                message: "not a rotor model: expected a `[rotor]` table (matrix form), `[[shaft]]` \
                          elements (FE form) or a ROSS 2.x rotor (`ross_version`, \
                          `ShaftElement_…` tables)"
                    .into(),
            })
        }
    }

    /// Build the [`RotorModel`]; errors are prefixed with `origin`.
    pub fn to_model(&self, origin: &str) -> Result<RotorModel> {
        let r = match self {
            RotorFile::Matrix(m) => m.rotor.to_model(),
            RotorFile::Fe(s) => s.assemble(),
            RotorFile::Ross(r) => r.spec.assemble(),
        };
        r.map_err(|e| in_file(origin, e))
    }

    /// Remarks on the file that are not errors (what a ROSS import decided, negative
    /// bearing stiffness), one sentence each.
    pub fn notes(&self) -> Vec<String> {
        match self {
            RotorFile::Matrix(_) => Vec::new(),
            RotorFile::Fe(s) => s.notes(),
            RotorFile::Ross(r) => {
                let mut n = vec![format!(
                    "read as a ROSS rotor (ross_version = {})",
                    r.ross_version.as_deref().unwrap_or("not given")
                )];
                n.extend(r.notes.iter().cloned());
                n
            }
        }
    }
}

/// An argument error of a model built from file `origin` becomes a parse error of that file.
fn in_file(origin: &str, e: Error) -> Error {
    match e {
        Error::InvalidArgument { what, message } => Error::Parse {
            file: origin.to_string(),
            message: format!("{what}: {message}"),
        },
        // A singular M or an indefinite model comes from the file's numbers: say which file.
        Error::Numerical { what, message } => Error::Parse {
            file: origin.to_string(),
            message: format!("{what}: {message}"),
        },
        other => other.in_file(std::path::Path::new(origin)),
    }
}

impl RotorFile {
    /// Build the [`SparseRotor`]: the FE form assembles sparse directly (O(N) memory), the
    /// matrix form goes through the dense model. Errors are prefixed with `origin`.
    pub fn to_sparse(&self, origin: &str) -> Result<SparseRotor> {
        let r = match self {
            RotorFile::Matrix(m) => m.rotor.to_model().and_then(|d| SparseRotor::from_dense(&d)),
            RotorFile::Fe(s) => s.assemble_sparse(),
            RotorFile::Ross(r) => r.spec.assemble_sparse(),
        };
        r.map_err(|e| in_file(origin, e))
    }
}

/// Load a rotor model file in any form as a [`SparseRotor`] (see [`RotorFile::to_sparse`]).
pub fn load_rotor_sparse(path: &Path) -> Result<SparseRotor> {
    Ok(load_rotor_sparse_noted(path)?.0)
}

/// Load a rotor model file in any form as a [`SparseRotor`], with the file's notes
/// ([`RotorFile::notes`]).
pub fn load_rotor_sparse_noted(path: &Path) -> Result<(SparseRotor, Vec<String>)> {
    let text = read_text(path)?;
    let origin = path.display().to_string();
    let file = RotorFile::from_toml_str(&text, &origin)?;
    let model = file.to_sparse(&origin)?;
    Ok((model, file.notes()))
}

/// Parse a rotor model from TOML text in either form.
pub fn rotor_from_toml_str(text: &str, origin: &str) -> Result<RotorModel> {
    RotorFile::from_toml_str(text, origin)?.to_model(origin)
}

/// Load a rotor model file in any form.
pub fn load_rotor(path: &Path) -> Result<RotorModel> {
    Ok(load_rotor_noted(path)?.0)
}

/// Load a rotor model file in any form, with the file's notes ([`RotorFile::notes`]).
pub fn load_rotor_noted(path: &Path) -> Result<(RotorModel, Vec<String>)> {
    let text = read_text(path)?;
    let origin = path.display().to_string();
    let file = RotorFile::from_toml_str(&text, &origin)?;
    let model = file.to_model(&origin)?;
    Ok((model, file.notes()))
}

/// The matrix-form TOML text of `model` (full precision: numbers round-trip exactly).
pub fn to_matrix_toml(model: &RotorModel) -> Result<String> {
    crate::io::to_toml_string(&MatrixRotorFile {
        rotor: MatrixRotor::from_model(model)?,
    })
}
