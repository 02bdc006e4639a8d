//! The rotor of eq. 22 in sparse form: M, D, G and Q share one compressed-column pattern, so
//! the dynamic stiffness Z(s) = Q(Ω) + s·P(Ω) + s²·M (P = D + Ω·G) is formed entry by entry in
//! O(nnz) and factorised by faer's sparse LU with one symbolic analysis for every speed.
//!
//! FE matrices are banded (an element couples two neighbouring nodes), so nnz ≈ 48 per node
//! and everything here — assembly, Z(s), the LU (fill stays inside the band), the solves —
//! costs O(N) in time and memory. The dense [`RotorModel`] stays the form of small models and
//! the reference of the tests; [`SparseRotor::from_dense`] and [`SparseRotor::to_dense`]
//! convert between the two (exactly: the values are copied, never recomputed).
//!
//! Speed-dependent bearing terms keep the [`SpeedTerm`] of the dense model (T is f×2, O(N));
//! their entries T·K_b(Ω)·Tᵀ are added on the pattern positions of the non-zero rows of T.

use super::banded::{BandLu, BandPlan, BandScalar};
use super::model::{RotorModel, SpeedTerm};
use crate::error::{Error, Result};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::Mat;
use num_complex::Complex64;

/// Which of the four matrices a triplet belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// M.
    Mass,
    /// D.
    Damping,
    /// G (per rad/s).
    Gyroscopic,
    /// Q.
    Stiffness,
}

/// Triplets (row, column, value, matrix) collected by an assembler; duplicates add up.
#[derive(Debug, Clone, Default)]
pub struct Triplets {
    entries: Vec<(usize, usize, f64, Part)>,
}

impl Triplets {
    /// Add `v` at (i, j) of matrix `part` (exact zeros are skipped).
    pub fn add(&mut self, part: Part, i: usize, j: usize, v: f64) {
        if v != 0.0 {
            self.entries.push((i, j, v, part));
        }
    }
}

/// The sparse rotor: values of M, D, G, Q on one pattern, plus J_L, the unbalance, the
/// coordinate names and the speed-dependent terms of [`RotorModel`].
#[derive(Debug, Clone)]
pub struct SparseRotor {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    mass: Vec<f64>,
    damping: Vec<f64>,
    gyroscopic: Vec<f64>,
    stiffness: Vec<f64>,
    /// For each speed term: (pattern position, row a, row b) of every pair of non-zero rows of T.
    term_slots: Vec<Vec<(usize, usize, usize)>>,
    /// J_L (2×f).
    pub bearing_jacobian: Mat<f64>,
    /// Unbalance distribution (kg·m per coordinate).
    pub unbalance: Vec<Complex64>,
    /// Coordinate names.
    pub dof_names: Vec<String>,
    /// Speed-dependent bearing terms (T dense f×2).
    pub speed_terms: Vec<SpeedTerm>,
}

fn nonzero_rows(t: &Mat<f64>) -> Vec<usize> {
    (0..t.nrows())
        .filter(|&i| t[(i, 0)] != 0.0 || t[(i, 1)] != 0.0)
        .collect()
}

impl SparseRotor {
    /// Build from triplets on `n` coordinates. The pattern is the union of the four matrices
    /// and of the speed terms' blocks, every diagonal entry included (so that Z(s) always has
    /// a structurally full diagonal).
    pub fn from_triplets(
        n: usize,
        triplets: Triplets,
        bearing_jacobian: Mat<f64>,
        unbalance: Vec<Complex64>,
        dof_names: Vec<String>,
        speed_terms: Vec<SpeedTerm>,
    ) -> Result<Self> {
        if let Some(&(i, j, _, _)) = triplets.entries.iter().find(|e| e.0 >= n || e.1 >= n) {
            return Err(Error::invalid(
                "sparse rotor",
                format!("entry ({i}, {j}) outside the {n}×{n} matrices"),
            ));
        }
        let mut keys: Vec<(usize, usize)> = triplets.entries.iter().map(|e| (e.1, e.0)).collect();
        keys.extend((0..n).map(|i| (i, i)));
        let rows_of_terms: Vec<Vec<usize>> = speed_terms.iter().map(|t| nonzero_rows(&t.map)).collect();
        for rows in &rows_of_terms {
            for &a in rows {
                for &b in rows {
                    keys.push((b, a));
                }
            }
        }
        keys.sort_unstable();
        keys.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(keys.len());
        for &(j, i) in &keys {
            col_ptr[j + 1] += 1;
            row_idx.push(i);
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        let nnz = row_idx.len();
        let mut s = SparseRotor {
            n,
            col_ptr,
            row_idx,
            mass: vec![0.0; nnz],
            damping: vec![0.0; nnz],
            gyroscopic: vec![0.0; nnz],
            stiffness: vec![0.0; nnz],
            term_slots: Vec::new(),
            bearing_jacobian,
            unbalance,
            dof_names,
            speed_terms,
        };
        for &(i, j, v, part) in &triplets.entries {
            let p = s.position(i, j).expect("every triplet is in the pattern");
            let target = match part {
                Part::Mass => &mut s.mass,
                Part::Damping => &mut s.damping,
                Part::Gyroscopic => &mut s.gyroscopic,
                Part::Stiffness => &mut s.stiffness,
            };
            target[p] += v;
        }
        s.term_slots = rows_of_terms
            .iter()
            .map(|rows| {
                let mut slots = Vec::with_capacity(rows.len() * rows.len());
                for &a in rows {
                    for &b in rows {
                        slots.push((s.position(a, b).expect("term block is in the pattern"), a, b));
                    }
                }
                slots
            })
            .collect();
        s.validate()?;
        Ok(s)
    }

    /// The sparse form of a dense model (entries that are exactly zero are left out).
    pub fn from_dense(model: &RotorModel) -> Result<Self> {
        let f = model.n_dof();
        let mut t = Triplets::default();
        for j in 0..f {
            for i in 0..f {
                t.add(Part::Mass, i, j, model.mass[(i, j)]);
                t.add(Part::Damping, i, j, model.damping[(i, j)]);
                t.add(Part::Gyroscopic, i, j, model.gyroscopic[(i, j)]);
                t.add(Part::Stiffness, i, j, model.stiffness[(i, j)]);
            }
        }
        SparseRotor::from_triplets(
            f,
            t,
            model.bearing_jacobian.clone(),
            model.unbalance.clone(),
            model.dof_names.clone(),
            model.speed_terms.clone(),
        )
    }

    /// Every stored entry as `(row, column, [m, d, g, q])` (the values of M, D, G and Q on the
    /// common pattern, zeros included), column by column.
    pub fn for_each_entry(&self, mut visit: impl FnMut(usize, usize, [f64; 4])) {
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                visit(
                    self.row_idx[p],
                    j,
                    [
                        self.mass[p],
                        self.damping[p],
                        self.gyroscopic[p],
                        self.stiffness[p],
                    ],
                );
            }
        }
    }

    /// The same model with one more speed-dependent term (a support added at some
    /// coordinates, e.g. the actuator's stiffness c_L at J_L); the pattern grows by its block.
    pub fn with_speed_term(&self, term: SpeedTerm) -> Result<SparseRotor> {
        let mut t = Triplets::default();
        self.for_each_entry(|i, j, v| {
            for (part, x) in [Part::Mass, Part::Damping, Part::Gyroscopic, Part::Stiffness]
                .into_iter()
                .zip(v)
            {
                t.add(part, i, j, x);
            }
        });
        let mut terms = self.speed_terms.clone();
        terms.push(term);
        SparseRotor::from_triplets(
            self.n,
            t,
            self.bearing_jacobian.clone(),
            self.unbalance.clone(),
            self.dof_names.clone(),
            terms,
        )
    }

    /// The dense form (refused by the size guard when the four f×f matrices would not fit).
    pub fn to_dense(&self) -> Result<RotorModel> {
        let f = self.n;
        super::size::check("dense rotor model", super::size::dense_model_bytes(f))?;
        let mut m = [
            Mat::<f64>::zeros(f, f),
            Mat::<f64>::zeros(f, f),
            Mat::<f64>::zeros(f, f),
            Mat::<f64>::zeros(f, f),
        ];
        for j in 0..f {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                m[0][(i, j)] = self.mass[p];
                m[1][(i, j)] = self.damping[p];
                m[2][(i, j)] = self.gyroscopic[p];
                m[3][(i, j)] = self.stiffness[p];
            }
        }
        let [mass, damping, gyroscopic, stiffness] = m;
        let model = RotorModel {
            mass,
            damping,
            gyroscopic,
            stiffness,
            bearing_jacobian: self.bearing_jacobian.clone(),
            unbalance: self.unbalance.clone(),
            dof_names: self.dof_names.clone(),
            speed_terms: self.speed_terms.clone(),
        };
        model.validate()?;
        Ok(model)
    }

    /// Number of generalised coordinates f.
    pub fn n_dof(&self) -> usize {
        self.n
    }

    /// Stored entries of the common pattern.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// (sub-, super-) diagonals of the band [`ZSolver`] factorises (natural or reverse
    /// Cuthill–McKee order), or `None` when it uses the general sparse LU.
    pub fn band(&self) -> Option<(usize, usize)> {
        BandPlan::new(&self.col_ptr, &self.row_idx).map(|p| (p.kl, p.ku))
    }

    /// Index of the coordinate called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|n| n == name)
    }

    fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
        self.row_idx[a..b].binary_search(&i).ok().map(|k| a + k)
    }

    /// Shapes and finiteness; M symmetric (to 1e-10 of its largest entry) with a positive
    /// diagonal. (Positive definiteness of a large M is not proven here; the sparse LU of
    /// the modal shift and of every speed reports a singular pencil.)
    pub fn validate(&self) -> Result<()> {
        let f = self.n;
        for (name, v) in [
            ("mass", &self.mass),
            ("damping", &self.damping),
            ("gyroscopic", &self.gyroscopic),
            ("stiffness", &self.stiffness),
        ] {
            if let Some(p) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    format!("rotor matrix `{name}`"),
                    format!("an entry in column {} is {} (not finite)", self.col_of(p), v[p]),
                ));
            }
        }
        let scale = self
            .mass
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        for j in 0..f {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[p];
                let q = self.position(j, i).map(|q| self.mass[q]).unwrap_or(0.0);
                if (self.mass[p] - q).abs() > 1e-10 * scale {
                    return Err(Error::invalid(
                        "rotor matrix `mass`",
                        format!(
                            "is not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {q}",
                            self.mass[p]
                        ),
                    ));
                }
            }
            let d = self.position(j, j).map(|p| self.mass[p]).unwrap_or(0.0);
            if d <= 0.0 {
                return Err(Error::invalid(
                    "rotor matrix `mass`",
                    format!("diagonal entry [{j}][{j}] = {d}: every coordinate needs inertia"),
                ));
            }
        }
        if self.bearing_jacobian.nrows() != 2 || self.bearing_jacobian.ncols() != f {
            return Err(Error::invalid("bearing_jacobian", format!("must be 2×{f}")));
        }
        if self.unbalance.len() != f || self.dof_names.len() != f {
            return Err(Error::invalid(
                "sparse rotor",
                format!("unbalance and dof_names need {f} entries"),
            ));
        }
        if self
            .speed_terms
            .iter()
            .any(|t| t.map.nrows() != f || t.map.ncols() != 2)
        {
            return Err(Error::invalid(
                "speed-dependent term",
                format!("map must be {f}×2"),
            ));
        }
        Ok(())
    }

    fn col_of(&self, p: usize) -> usize {
        self.col_ptr.partition_point(|&c| c <= p) - 1
    }

    /// Values of Z(s) = Q(Ω) + s·P(Ω) + s²·M on the pattern, at Laplace variable `s` and spin
    /// speed `speed_rad_s`.
    pub fn dynamic_stiffness_values(&self, s: Complex64, speed_rad_s: f64) -> Vec<Complex64> {
        let s2 = s * s;
        let mut z: Vec<Complex64> = (0..self.nnz())
            .map(|p| {
                let pv = self.damping_value(p, speed_rad_s);
                self.stiffness[p] + s * pv + s2 * self.mass[p]
            })
            .collect();
        self.add_speed_terms(s, speed_rad_s, |p, v| z[p] += v);
        z
    }

    /// P(Ω) = D + Ω·G at pattern position `p` (without the speed terms).
    #[inline(always)]
    fn damping_value(&self, p: usize, speed_rad_s: f64) -> f64 {
        self.damping[p] + speed_rad_s * self.gyroscopic[p]
    }

    /// Add Z(s) at spin `speed_rad_s` into `out`: the value of pattern position p goes to
    /// `out[slots[p]]` (a banded storage, for instance). `s` complex, or real (a real shift:
    /// Z(σ) is real).
    pub fn dynamic_stiffness_scatter<T: super::krylov::Field>(
        &self,
        s: T,
        speed_rad_s: f64,
        slots: &[usize],
        out: &mut [T],
    ) where
        f64: std::ops::Add<T, Output = T>,
    {
        let s2 = s * s;
        for (p, &q) in slots.iter().enumerate() {
            let pv = self.damping_value(p, speed_rad_s);
            out[q] += self.stiffness[p] + s * pv + s2 * self.mass[p];
        }
        self.speed_term_entries(speed_rad_s, |p, k, c| out[slots[p]] += k + s * c);
    }

    /// The speed terms T·(K_b(Ω) + s·C_b(Ω))·Tᵀ, entry by entry: `add(pattern position, value)`.
    fn add_speed_terms(&self, s: Complex64, speed_rad_s: f64, mut add: impl FnMut(usize, Complex64)) {
        self.speed_term_entries(speed_rad_s, |p, k, c| add(p, k + s * c));
    }

    /// The speed terms' stiffness and damping T·K_b(Ω)·Tᵀ and T·C_b(Ω)·Tᵀ entry by entry:
    /// `add(pattern position, stiffness, damping)`.
    fn speed_term_entries(&self, speed_rad_s: f64, mut add: impl FnMut(usize, f64, f64)) {
        for (t, slots) in self.speed_terms.iter().zip(&self.term_slots) {
            let k = t.stiffness_at(speed_rad_s);
            let c = t.damping_at(speed_rad_s);
            for &(p, a, b) in slots {
                let ta = [t.map[(a, 0)], t.map[(a, 1)]];
                let tb = [t.map[(b, 0)], t.map[(b, 1)]];
                let quad = |m: [f64; 4]| {
                    ta[0] * (m[0] * tb[0] + m[1] * tb[1]) + ta[1] * (m[2] * tb[0] + m[3] * tb[1])
                };
                add(p, quad(k), quad(c));
            }
        }
    }

    /// y = Z x for values `z` on the pattern (from [`SparseRotor::dynamic_stiffness_values`]).
    pub fn apply_values(&self, z: &[Complex64], x: &[Complex64]) -> Vec<Complex64> {
        let mut y = vec![Complex64::new(0.0, 0.0); self.n];
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[p]] += z[p] * x[j];
            }
        }
        y
    }

    /// The values of σ·M + P(Ω) on the pattern (P = D + Ω·G + the speed terms' damping
    /// T·C_b(Ω)·Tᵀ), for [`SparseRotor::apply_shift_invert_rhs`]: formed once per speed and
    /// shift, so the Krylov iteration's many products neither re-add Ω·G nor re-interpolate
    /// the bearing tables.
    pub fn shifted_damping_values<T: super::krylov::Field>(&self, sigma: T, speed_rad_s: f64) -> Vec<T> {
        let mut pv: Vec<f64> = (0..self.mass.len())
            .map(|p| self.damping_value(p, speed_rad_s))
            .collect();
        self.speed_term_entries(speed_rad_s, |p, _, c| pv[p] += c);
        pv.iter()
            .zip(&self.mass)
            .map(|(&d, &m)| sigma * m + T::from_c(Complex64::new(d, 0.0)))
            .collect()
    }

    /// y = −((σM + P(Ω)) x₁ + M x₂), the right-hand side of the shift-invert operator's solve
    /// (see [`super::sparse_modal`]), with `shifted` from
    /// [`SparseRotor::shifted_damping_values`]: one pass over the pattern.
    pub fn apply_shift_invert_rhs<T: super::krylov::Field>(
        &self,
        shifted: &[T],
        x1: &[T],
        x2: &[T],
        y: &mut [T],
    ) {
        y.iter_mut().for_each(|v| *v = T::default());
        for j in 0..self.n {
            let (a, b) = (x1[j], x2[j]);
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[p]] += shifted[p] * a + b * self.mass[p];
            }
        }
        y.iter_mut().for_each(|v| *v = -*v);
    }

    /// ‖·‖₁-like scales (largest absolute column sums) of M, P(Ω) and Q(Ω), for backward errors.
    pub fn norms_at(&self, speed_rad_s: f64) -> [f64; 3] {
        let mut out = [0.0f64; 3];
        let mut col = [0.0f64; 3];
        for j in 0..self.n {
            col.iter_mut().for_each(|c| *c = 0.0);
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                col[0] += self.mass[p].abs();
                col[1] += (self.damping_value(p, speed_rad_s)).abs();
                col[2] += self.stiffness[p].abs();
            }
            for k in 0..3 {
                out[k] = out[k].max(col[k]);
            }
        }
        for t in &self.speed_terms {
            let tn = (0..self.n)
                .map(|i| t.map[(i, 0)].abs() + t.map[(i, 1)].abs())
                .fold(0.0, f64::max);
            let k = t.stiffness_at(speed_rad_s);
            let c = t.damping_at(speed_rad_s);
            out[1] += tn * tn * c.iter().map(|v| v.abs()).sum::<f64>();
            out[2] += tn * tn * k.iter().map(|v| v.abs()).sum::<f64>();
        }
        out
    }

    /// The symbolic pattern as faer's type (cheap copy of the index arrays).
    pub fn symbolic(&self) -> Result<SymbolicSparseColMat<usize>> {
        Ok(SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        ))
    }
}

/// Which factorisation [`ZSolver`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LuKind {
    /// Banded LU ([`super::banded`]): natural or reverse Cuthill–McKee order, O(n·b²).
    Banded,
    /// faer's general sparse LU with its fill-reducing ordering (the fallback for wide bands).
    General,
}

enum ZKind {
    Band {
        plan: BandPlan,
        /// Band-storage index of every pattern position.
        slots: Vec<usize>,
    },
    General {
        symbolic: SymbolicSparseColMat<usize>,
        lu_symbolic: SymbolicLu<usize>,
    },
}

/// The LU of Z(s) for every s and speed on one analysis of the pattern: a banded LU when the
/// pattern (in its natural or reverse Cuthill–McKee order) is narrow — an FE rotor — and
/// faer's general sparse LU (one symbolic analysis) otherwise. Factorisation and solves cost
/// O(n·b²) and O(n·b) for a band b, O(nnz(L+U)) on the general path.
pub struct ZSolver<'a> {
    model: &'a SparseRotor,
    kind: ZKind,
}

/// Z(s) factorised at one (s, speed).
pub enum ZFactor<'s> {
    /// Banded LU and the numbering it uses.
    Band {
        /// The factorisation (its storage is reused by [`ZSolver::factor_into`]).
        lu: BandLu,
        /// The band plan of the solver.
        plan: &'s BandPlan,
    },
    /// General sparse LU.
    General(Box<Lu<usize, Complex64>>),
}

impl<'a> ZSolver<'a> {
    /// Analyse the pattern of `model` once; banded when narrow, general sparse otherwise.
    pub fn new(model: &'a SparseRotor) -> Result<Self> {
        match BandPlan::new(&model.col_ptr, &model.row_idx) {
            Some(plan) => {
                let mut slots = Vec::with_capacity(model.nnz());
                for j in 0..model.n {
                    for &i in &model.row_idx[model.col_ptr[j]..model.col_ptr[j + 1]] {
                        slots.push(plan.slot(i, j));
                    }
                }
                Ok(ZSolver {
                    model,
                    kind: ZKind::Band { plan, slots },
                })
            }
            None => Self::general(model),
        }
    }

    /// The general sparse LU whatever the band (the reference of the banded path in tests).
    pub fn general(model: &'a SparseRotor) -> Result<Self> {
        let symbolic = model.symbolic()?;
        let lu_symbolic = SymbolicLu::try_new(symbolic.as_ref())
            .map_err(|e| Error::numerical("sparse LU", format!("symbolic analysis failed: {e:?}")))?;
        Ok(ZSolver {
            model,
            kind: ZKind::General {
                symbolic,
                lu_symbolic,
            },
        })
    }

    /// The factorisation in use.
    pub fn lu_kind(&self) -> LuKind {
        match self.kind {
            ZKind::Band { .. } => LuKind::Banded,
            ZKind::General { .. } => LuKind::General,
        }
    }

    /// (sub-, super-) diagonals of the band, if banded.
    pub fn band(&self) -> Option<(usize, usize)> {
        match &self.kind {
            ZKind::Band { plan, .. } => Some((plan.kl, plan.ku)),
            ZKind::General { .. } => None,
        }
    }

    fn singular(what: &str, s: Complex64, speed_rad_s: f64, detail: String) -> Error {
        Error::numerical(
            what,
            format!(
                "Z(s) = Q + sP + s²M is singular at s = {s:.6e} 1/s, speed {:.6} Hz ({detail})",
                speed_rad_s / (2.0 * std::f64::consts::PI)
            ),
        )
    }

    /// Factorise Z(s) at spin `speed_rad_s`; `what` names the analysis in errors.
    pub fn factor(&self, s: Complex64, speed_rad_s: f64, what: &str) -> Result<ZFactor<'_>> {
        let mut slot = None;
        self.factor_into(&mut slot, s, speed_rad_s, what)?;
        Ok(slot.expect("factor_into sets the factor"))
    }

    /// As [`ZSolver::factor`], reusing the storage of the factor already in `slot` (a sweep
    /// over speeds allocates the band once per worker).
    pub fn factor_into<'s>(
        &'s self,
        slot: &mut Option<ZFactor<'s>>,
        s: Complex64,
        speed_rad_s: f64,
        what: &str,
    ) -> Result<()> {
        self.factor_into_plus(slot, s, speed_rad_s, &[], what)
    }

    /// As [`ZSolver::factor_into`] with `extra` entries `(row, column, value)` added to Z(s)
    /// before the factorisation (a frequency-dependent support, e.g. the actuator's impedance
    /// J_Lᵀ Z_act(s) J_L). Each entry must lie on the pattern (build the model with
    /// [`SparseRotor::with_speed_term`] to include a block); an entry off it is an error.
    pub fn factor_into_plus<'s>(
        &'s self,
        slot: &mut Option<ZFactor<'s>>,
        s: Complex64,
        speed_rad_s: f64,
        extra: &[(usize, usize, Complex64)],
        what: &str,
    ) -> Result<()> {
        let mut positions = Vec::with_capacity(extra.len());
        for &(i, j, v) in extra {
            let p = (i < self.model.n && j < self.model.n)
                .then(|| self.model.position(i, j))
                .flatten()
                .ok_or_else(|| {
                    Error::invalid(
                        what,
                        format!("added entry ({i}, {j}) is not on the sparse pattern"),
                    )
                })?;
            positions.push((p, v));
        }
        match &self.kind {
            ZKind::Band { plan, slots } => {
                let mut lu = match slot.take() {
                    Some(ZFactor::Band { lu, .. }) => lu,
                    _ => BandLu::new(plan),
                };
                lu.clear();
                self.model
                    .dynamic_stiffness_scatter(s, speed_rad_s, slots, lu.storage_mut());
                for &(p, v) in &positions {
                    lu.storage_mut()[slots[p]] += v;
                }
                lu.factor().map_err(|j| {
                    Self::singular(what, s, speed_rad_s, format!("zero pivot in banded column {j}"))
                })?;
                *slot = Some(ZFactor::Band { lu, plan });
            }
            ZKind::General {
                symbolic,
                lu_symbolic,
            } => {
                let mut values = self.model.dynamic_stiffness_values(s, speed_rad_s);
                for &(p, v) in &positions {
                    values[p] += v;
                }
                let z = SparseColMat::new(symbolic.clone(), values);
                let lu = Lu::try_new_with_symbolic(lu_symbolic.clone(), z.as_ref())
                    .map_err(|e| Self::singular(what, s, speed_rad_s, format!("{e:?}")))?;
                *slot = Some(ZFactor::General(Box::new(lu)));
            }
        }
        Ok(())
    }
}

/// Z(σ) at a real shift σ factorised in real arithmetic (banded pattern only): half the
/// storage and a quarter of the arithmetic of the complex factor, for the real Krylov
/// iteration of the lowest modes.
pub struct RealZFactor<'s> {
    lu: BandLu<f64>,
    plan: &'s BandPlan,
}

impl<'a> ZSolver<'a> {
    /// Z(`sigma`) factorised in real arithmetic where the pattern is banded (`None`: the
    /// general sparse path, which only has the complex factor).
    pub fn factor_real(&self, sigma: f64, speed_rad_s: f64, what: &str) -> Option<Result<RealZFactor<'_>>> {
        let ZKind::Band { plan, slots } = &self.kind else {
            return None;
        };
        let mut lu = BandLu::<f64>::new(plan);
        self.model
            .dynamic_stiffness_scatter(sigma, speed_rad_s, slots, lu.storage_mut());
        Some(
            lu.factor()
                .map_err(|j| {
                    Self::singular(
                        what,
                        Complex64::new(sigma, 0.0),
                        speed_rad_s,
                        format!("zero pivot in banded column {j}"),
                    )
                })
                .map(|()| RealZFactor { lu, plan }),
        )
    }
}

impl RealZFactor<'_> {
    /// Solve Z x = b in place (real); `false` if the result is not finite.
    pub fn solve_in_place(&self, b: &mut [f64]) -> bool {
        band_solve(&self.lu, self.plan, b, 0, 0);
        b.iter().all(|v| v.is_finite())
    }
}

impl ZFactor<'_> {
    /// Solve Z x = b in place; `false` if the result is not finite (a numerically singular Z).
    pub fn solve_in_place(&self, b: &mut [Complex64]) -> bool {
        match self {
            ZFactor::Band { lu, plan } => band_solve(lu, plan, b, 0, 0),
            ZFactor::General(lu) => {
                use faer::linalg::solvers::SolveCore;
                let n = b.len();
                let mut m = faer::MatMut::from_column_major_slice_mut(b, n, 1);
                lu.solve_in_place_with_conj(faer::Conj::No, m.as_mut());
            }
        }
        b.iter().all(|c| c.re.is_finite() && c.im.is_finite())
    }

    /// Solve Z x = b in place where only the entries `needed` of x are wanted (the banded LU
    /// then skips the elimination steps before b's first non-zero and the back substitution
    /// after the last needed entry: the same values, bit for bit, as [`ZFactor::solve_in_place`]);
    /// the other entries of `b` are left undefined. `false` if a needed entry is not finite.
    pub fn solve_for(&self, b: &mut [Complex64], needed: &[usize]) -> bool {
        match self {
            ZFactor::Band { lu, plan } => {
                let at = |i: usize| plan.new_of.as_ref().map_or(i, |p| p[i]);
                let b_from = (0..b.len())
                    .filter(|&i| b[i] != Complex64::new(0.0, 0.0))
                    .map(at)
                    .min()
                    .unwrap_or(b.len());
                let keep_from = needed.iter().map(|&i| at(i)).min().unwrap_or(b.len());
                band_solve(lu, plan, b, b_from, keep_from);
                needed.iter().all(|&i| b[i].re.is_finite() && b[i].im.is_finite())
            }
            ZFactor::General(_) => self.solve_in_place(b),
        }
    }

    /// Solve Z x = b in place for a real b when Z is real (factorised at a real s); `false` if
    /// the result is not finite. `scratch` holds the complex copy.
    pub fn solve_real_in_place(&self, b: &mut [f64], scratch: &mut Vec<Complex64>) -> bool {
        scratch.clear();
        scratch.extend(b.iter().map(|&v| Complex64::new(v, 0.0)));
        let ok = self.solve_in_place(scratch);
        for (bi, s) in b.iter_mut().zip(scratch.iter()) {
            *bi = s.re;
        }
        ok
    }
}

/// [`BandLu::solve_range_in_place`] of `b` given in the model's numbering: through the band
/// order when the plan renumbers (`b_from`, `keep_from` are positions in the band order).
fn band_solve<T: BandScalar>(lu: &BandLu<T>, plan: &BandPlan, b: &mut [T], b_from: usize, keep_from: usize) {
    match &plan.new_of {
        None => lu.solve_range_in_place(b, b_from, keep_from),
        Some(p) => {
            let mut x = vec![T::ZERO; b.len()];
            for (i, &bi) in b.iter().enumerate() {
                x[p[i]] = bi;
            }
            lu.solve_range_in_place(&mut x, b_from, keep_from);
            for (i, bi) in b.iter_mut().enumerate() {
                *bi = x[p[i]];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-coordinate model with a speed term: Z values equal the dense Z(s) entry by entry
    /// (same arithmetic up to the order of additions: 1e-14 relative).
    #[test]
    fn dynamic_stiffness_matches_dense() {
        let m = faer::mat![[2.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 3.0]];
        let d = faer::mat![[0.5, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.1]];
        let g = faer::mat![[0.0, 0.3, 0.0], [-0.3, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let k = faer::mat![[10.0, -2.0, 0.0], [-2.0, 8.0, -1.0], [0.0, -1.0, 5.0]];
        let bj = faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut dense = RotorModel::new(
            m,
            d,
            g,
            k,
            bj,
            vec![Complex64::new(1e-3, 0.0); 3],
            vec!["x0".into(), "y0".into(), "q".into()],
        )
        .unwrap();
        let mut map = Mat::<f64>::zeros(3, 2);
        map[(1, 0)] = 1.0;
        map[(2, 1)] = 0.5;
        dense.speed_terms.push(SpeedTerm {
            name: "b".into(),
            map,
            speeds_rad_s: vec![0.0, 100.0],
            stiffness: vec![[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]],
            damping: vec![[0.1, 0.2, 0.3, 0.4], [0.5, 0.6, 0.7, 0.8]],
            interpolation: Default::default(),
        });
        let sp = SparseRotor::from_dense(&dense).unwrap();
        let s = Complex64::new(-0.3, 7.0);
        let zd = dense.dynamic_stiffness(s, 40.0);
        let zs = sp.dynamic_stiffness_values(s, 40.0);
        for j in 0..3 {
            for p in sp.col_ptr[j]..sp.col_ptr[j + 1] {
                let i = sp.row_idx[p];
                assert!((zs[p] - zd[(i, j)]).norm() <= 1e-14 * zd[(i, j)].norm().max(1.0));
            }
        }
        let back = sp.to_dense().unwrap();
        assert_eq!(back.stiffness_at(40.0), dense.stiffness_at(40.0));
        assert_eq!(back.mass, dense.mass);
    }
}
