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
//!   # any matrix may instead list its non-zero entries (0-based, repeats summed); `size = f`
//!   # is then required when `mass` is one of them:
//!   # stiffness = { rows = [0, 0, 1], cols = [0, 1, 1], values = [2e6, -1e6, 2e6] }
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
    /// f, the number of coordinates: needed when `mass` is given as entries, else optional
    /// (and then equal to the rows of `mass`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<usize>,
    /// M, f×f.
    pub mass: FileMatrix,
    /// D, f×f.
    pub damping: FileMatrix,
    /// G, f×f (per rad/s).
    pub gyroscopic: FileMatrix,
    /// Q, f×f.
    pub stiffness: FileMatrix,
    /// J_L, 2×f.
    pub bearing_jacobian: FileMatrix,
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
    pub map: FileMatrix,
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

/// A matrix in a matrix-form file: a list of rows (`m[i][j]` = M_ij), or its non-zero
/// entries (`{ rows = [...], cols = [...], values = [...] }`, 0-based indices, repeated
/// positions summed as in FE assembly). The entries form keeps a large banded model's file
/// O(non-zeros): ROSS's compressor is 1.1 MB as rows (2.6 % of the entries non-zero), and a
/// 5000-element rotor would be 3.2 GB per matrix.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum FileMatrix {
    /// Every entry, row by row.
    Rows(Vec<Vec<f64>>),
    /// Non-zero entries.
    Entries(MatrixEntries),
}

/// The entries form of a [`FileMatrix`]: `values[k]` at (`rows[k]`, `cols[k]`), 0-based.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixEntries {
    /// Row index of each entry.
    pub rows: Vec<usize>,
    /// Column index of each entry.
    pub cols: Vec<usize>,
    /// Value of each entry.
    pub values: Vec<f64>,
}

impl MatrixEntries {
    /// Append `value` at (`row`, `col`).
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.values.push(value);
    }
}

impl From<Vec<Vec<f64>>> for FileMatrix {
    fn from(rows: Vec<Vec<f64>>) -> Self {
        FileMatrix::Rows(rows)
    }
}

impl<'de> Deserialize<'de> for FileMatrix {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = FileMatrix;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a matrix: a list of rows, or a table `{ rows = [...], cols = [...], values = [...] }`",
                )
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<FileMatrix, A::Error> {
                let mut rows = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(r) = seq.next_element::<Vec<f64>>()? {
                    rows.push(r);
                }
                Ok(FileMatrix::Rows(rows))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<FileMatrix, A::Error> {
                MatrixEntries::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(FileMatrix::Entries)
            }
        }
        d.deserialize_any(V)
    }
}

impl FileMatrix {
    /// Rows as written (the rows form), for the row count that sets f.
    fn row_count(&self) -> Option<usize> {
        match self {
            FileMatrix::Rows(r) => Some(r.len()),
            FileMatrix::Entries(_) => None,
        }
    }

    /// Visit every non-zero entry `(row, col, value)` of an `nrows × ncols` matrix after
    /// checking the shape, the indices and that every value is finite; `name` words the error.
    fn for_each_nonzero(
        &self,
        name: &str,
        nrows: usize,
        ncols: usize,
        mut visit: impl FnMut(usize, usize, f64),
    ) -> Result<()> {
        match self {
            FileMatrix::Rows(rows) => {
                let m = to_mat(name, rows, nrows, ncols)?;
                for j in 0..ncols {
                    for i in 0..nrows {
                        if m[(i, j)] != 0.0 {
                            visit(i, j, m[(i, j)]);
                        }
                    }
                }
            }
            FileMatrix::Entries(e) => {
                let bad = |message: String| Err(Error::invalid(format!("rotor matrix `{name}`"), message));
                if e.rows.len() != e.values.len() || e.cols.len() != e.values.len() {
                    return bad(format!(
                        "`rows`, `cols` and `values` have {}, {} and {} entries: they must be equally long",
                        e.rows.len(),
                        e.cols.len(),
                        e.values.len()
                    ));
                }
                for k in 0..e.values.len() {
                    let (i, j, v) = (e.rows[k], e.cols[k], e.values[k]);
                    if i >= nrows || j >= ncols {
                        return bad(format!(
                            "entry {k} at ({i}, {j}) lies outside the {nrows}×{ncols} matrix (indices are 0-based)"
                        ));
                    }
                    if !v.is_finite() {
                        return bad(format!("entry {k} at ({i}, {j}) = {v} is not finite"));
                    }
                    if v != 0.0 {
                        visit(i, j, v);
                    }
                }
            }
        }
        Ok(())
    }

    /// The dense `nrows × ncols` matrix (entries summed where repeated).
    fn to_dense(&self, name: &str, nrows: usize, ncols: usize) -> Result<Mat<f64>> {
        if let FileMatrix::Rows(rows) = self {
            return to_mat(name, rows, nrows, ncols);
        }
        let mut m = Mat::<f64>::zeros(nrows, ncols);
        self.for_each_nonzero(name, nrows, ncols, |i, j, v| m[(i, j)] += v)?;
        Ok(m)
    }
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
    /// f: `size`, or the rows of `mass` (the two must agree where both are given).
    fn dim(&self) -> Result<usize> {
        let f = match (self.size, self.mass.row_count()) {
            (Some(n), Some(r)) if n != r => {
                return Err(Error::invalid(
                    "rotor `size`",
                    format!("is {n} but `mass` has {r} rows"),
                ))
            }
            (Some(n), _) => n,
            (None, Some(r)) => r,
            (None, None) => {
                return Err(Error::invalid(
                    "rotor `size`",
                    "is missing: it gives f, the number of coordinates, when `mass` is given as entries",
                ))
            }
        };
        if f == 0 {
            return Err(Error::invalid(
                "rotor matrix `mass`",
                "is empty: the rotor needs at least one coordinate",
            ));
        }
        Ok(f)
    }

    /// The vectors and tables every form shares: unbalance, coordinate names, speed terms.
    fn couplings(&self, f: usize) -> Result<(Vec<Complex64>, Vec<String>, Vec<SpeedTerm>)> {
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
                    map: t.map.to_dense(&format!("speed_term #{} map", k + 1), f, 2)?,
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
        Ok((unbalance, dof_names, speed_terms))
    }

    /// Build and validate the [`RotorModel`].
    pub fn to_model(&self) -> Result<RotorModel> {
        let f = self.dim()?;
        if !self.all_rows() {
            // rows are already in memory; entries with a large `size` would not be
            super::size::check("dense rotor model", super::size::dense_model_bytes(f))?;
        }
        let mass = self.mass.to_dense("mass", f, f)?;
        let damping = self.damping.to_dense("damping", f, f)?;
        let gyroscopic = self.gyroscopic.to_dense("gyroscopic", f, f)?;
        let stiffness = self.stiffness.to_dense("stiffness", f, f)?;
        let bearing_jacobian = self.bearing_jacobian.to_dense("bearing_jacobian", 2, f)?;
        let (unbalance, dof_names, speed_terms) = self.couplings(f)?;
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

    /// True when the four f×f matrices are all given as rows (then the dense model is built
    /// and checked whole, positive definiteness of M included).
    fn all_rows(&self) -> bool {
        [&self.mass, &self.damping, &self.gyroscopic, &self.stiffness]
            .iter()
            .all(|m| matches!(m, FileMatrix::Rows(_)))
    }

    /// Build the [`SparseRotor`] straight from the entries (memory O(non-zeros), no f×f
    /// matrix), checked as [`SparseRotor::validate`] and
    /// the dense model's coupling checks (J_L, speed tables) do.
    pub fn to_sparse_model(&self) -> Result<SparseRotor> {
        use super::sparse::{Part, Triplets};
        let f = self.dim()?;
        let entries: usize = [&self.mass, &self.damping, &self.gyroscopic, &self.stiffness]
            .iter()
            .map(|m| match m {
                FileMatrix::Rows(r) => r.iter().map(Vec::len).sum(),
                FileMatrix::Entries(e) => e.values.len(),
            })
            .sum();
        // pattern (index, 4 values), names, J_L and the speed terms' maps: refuse a `size`
        // the machine cannot hold before anything of that size is allocated
        let per_coordinate = 96 + 16 * (self.speed_term.len() as u64 + 1);
        super::size::check(
            "sparse rotor model",
            per_coordinate * f as u64 + 72 * entries as u64,
        )?;
        let mut t = Triplets::default();
        for (name, m, part) in [
            ("mass", &self.mass, Part::Mass),
            ("damping", &self.damping, Part::Damping),
            ("gyroscopic", &self.gyroscopic, Part::Gyroscopic),
            ("stiffness", &self.stiffness, Part::Stiffness),
        ] {
            m.for_each_nonzero(name, f, f, |i, j, v| t.add(part, i, j, v))?;
        }
        let bearing_jacobian = self.bearing_jacobian.to_dense("bearing_jacobian", 2, f)?;
        let (unbalance, dof_names, speed_terms) = self.couplings(f)?;
        super::model::check_couplings(&bearing_jacobian, &speed_terms, f)?;
        SparseRotor::from_triplets(f, t, bearing_jacobian, unbalance, dof_names, speed_terms)
    }

    /// The matrix form of a sparse model with its matrices (and the speed terms' maps) as
    /// entries: O(non-zeros), whatever the size (see [`FileMatrix`]). Exact zeros on the
    /// pattern are left out; J_L stays in rows (2×f).
    pub fn from_sparse(model: &SparseRotor) -> Self {
        let f = model.n_dof();
        let mut e: [MatrixEntries; 4] = Default::default();
        model.for_each_entry(|i, j, v| {
            for (k, &x) in v.iter().enumerate() {
                if x != 0.0 {
                    e[k].push(i, j, x);
                }
            }
        });
        let [mass, damping, gyroscopic, stiffness] = e.map(FileMatrix::Entries);
        let map_entries = |m: &Mat<f64>| {
            let mut out = MatrixEntries::default();
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    if m[(i, j)] != 0.0 {
                        out.push(i, j, m[(i, j)]);
                    }
                }
            }
            FileMatrix::Entries(out)
        };
        MatrixRotor {
            size: Some(f),
            mass,
            damping,
            gyroscopic,
            stiffness,
            bearing_jacobian: crate::io::matrix_rows::to_rows(&model.bearing_jacobian).into(),
            unbalance_re: Some(model.unbalance.iter().map(|c| c.re).collect()),
            unbalance_im: Some(model.unbalance.iter().map(|c| c.im).collect()),
            dof_names: Some(model.dof_names.clone()),
            speed_term: speed_terms_in_file(&model.speed_terms, map_entries),
        }
    }

    /// The matrix form of `model` (speed-dependent bearing tables included).
    pub fn from_model(model: &RotorModel) -> Result<Self> {
        let rows = crate::io::matrix_rows::to_rows;
        Ok(MatrixRotor {
            size: None,
            mass: rows(&model.mass).into(),
            damping: rows(&model.damping).into(),
            gyroscopic: rows(&model.gyroscopic).into(),
            stiffness: rows(&model.stiffness).into(),
            bearing_jacobian: rows(&model.bearing_jacobian).into(),
            unbalance_re: Some(model.unbalance.iter().map(|c| c.re).collect()),
            unbalance_im: Some(model.unbalance.iter().map(|c| c.im).collect()),
            dof_names: Some(model.dof_names.clone()),
            speed_term: speed_terms_in_file(&model.speed_terms, |m| rows(m).into()),
        })
    }
}

/// The speed terms as the file writes them, each map by `map` (rows or entries).
fn speed_terms_in_file(terms: &[SpeedTerm], map: impl Fn(&Mat<f64>) -> FileMatrix) -> Vec<MatrixSpeedTerm> {
    terms
        .iter()
        .map(|t| MatrixSpeedTerm {
            name: t.name.clone(),
            map: map(&t.map),
            speeds_hz: t
                .speeds_rad_s
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect(),
            stiffness_n_m: t.stiffness.clone(),
            damping_ns_m: t.damping.clone(),
            interpolation: t.interpolation,
        })
        .collect()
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
    /// Build the [`SparseRotor`]: the FE form assembles sparse directly (O(N) memory), so does
    /// the matrix form with its matrices as entries; with rows it goes through the dense model.
    /// Errors are prefixed with `origin`.
    pub fn to_sparse(&self, origin: &str) -> Result<SparseRotor> {
        let r = match self {
            RotorFile::Matrix(m) if m.rotor.all_rows() => {
                m.rotor.to_model().and_then(|d| SparseRotor::from_dense(&d))
            }
            RotorFile::Matrix(m) => m.rotor.to_sparse_model(),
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

/// The matrix-form TOML text of a sparse model with its matrices as entries (full precision;
/// see [`MatrixRotor::from_sparse`]).
pub fn to_matrix_entries_toml(model: &SparseRotor) -> Result<String> {
    crate::io::to_toml_string(&MatrixRotorFile {
        rotor: MatrixRotor::from_sparse(model),
    })
}

/// The matrix-form TOML text of `model` (full precision: numbers round-trip exactly).
pub fn to_matrix_toml(model: &RotorModel) -> Result<String> {
    crate::io::to_toml_string(&MatrixRotorFile {
        rotor: MatrixRotor::from_model(model)?,
    })
}
