//! The rotor in generalised coordinates (eq. 22): M q̈ + P(Ω) q̇ + Q(Ω) q = h,
//! with P(Ω) = D + Ω·G (damping plus gyroscopic), the bearing Jacobian J_L of the actuator
//! bearing (eq. 24: [x_L, y_L] = J_L q) and the unbalance distribution.
//!
//! This is the interface between rotor builders (FE assembly, matrix files, modal reduction)
//! and the analyses (modal, unbalance, the coupled system of eq. 25–30). Analyses use only the
//! accessors [`RotorModel::mass`], [`RotorModel::damping_at`], [`RotorModel::stiffness_at`],
//! [`RotorModel::bearing_jacobian`] and [`RotorModel::unbalance`], so builders can add
//! speed-dependent terms (bearing coefficients interpolated in speed) without changing them.

use super::table::{interpolate, Interpolation};
use crate::error::{Error, Result};
use faer::Mat;
use num_complex::Complex64;

/// A rotor model with f generalised coordinates.
#[derive(Debug, Clone)]
pub struct RotorModel {
    /// M, mass matrix (f×f, symmetric positive definite).
    pub mass: Mat<f64>,
    /// D, speed-independent damping (f×f).
    pub damping: Mat<f64>,
    /// G, gyroscopic matrix per rad/s of spin (f×f, skew-symmetric): P(Ω) = D + Ω·G.
    pub gyroscopic: Mat<f64>,
    /// Q, stiffness matrix (f×f), eq. 22.
    pub stiffness: Mat<f64>,
    /// J_L, Jacobian of translation of the actuator bearing (2×f), eq. 24.
    pub bearing_jacobian: Mat<f64>,
    /// Unbalance distribution u (f entries, kg·m): h(t) = Ω²·Re(u·e^{iΩt}).
    pub unbalance: Vec<Complex64>,
    /// Names of the coordinates, e.g. `x3`, `beta3`, `mode1`.
    pub dof_names: Vec<String>,
    /// Speed-dependent contributions (bearing coefficient tables) added by
    /// [`RotorModel::stiffness_at`] and [`RotorModel::damping_at`]; empty for constant models.
    pub speed_terms: Vec<SpeedTerm>,
}

/// A 2×2 bearing-like contribution whose coefficients depend on speed:
/// Q(Ω) += T·K_b(Ω)·Tᵀ and P(Ω) += T·C_b(Ω)·Tᵀ, with T (f×2) mapping the bearing's x, y
/// force to the coordinates (for an FE model T selects the node's x and y; after a Ritz
/// reduction T = Φᵀ T_full).
///
/// Coefficients are interpolated in speed by [`SpeedTerm::interpolation`]: linearly between
/// the table rows and held constant beyond them (the default), or by ROSS's rule
/// ([`crate::rotor::table`]).
#[derive(Debug, Clone)]
pub struct SpeedTerm {
    /// Name of the item (e.g. `bearing at node 0`), for messages.
    pub name: String,
    /// T (f×2).
    pub map: Mat<f64>,
    /// Table speeds, rad/s, strictly increasing (at least one).
    pub speeds_rad_s: Vec<f64>,
    /// Stiffness `[k_xx, k_xy, k_yx, k_yy]`, N/m, one row per table speed.
    pub stiffness: Vec<[f64; 4]>,
    /// Damping `[c_xx, c_xy, c_yx, c_yy]`, N·s/m, one row per table speed.
    pub damping: Vec<[f64; 4]>,
    /// How the table is interpolated in speed.
    pub interpolation: Interpolation,
}

impl SpeedTerm {
    /// The coefficient table interpolated at `speed_rad_s` by [`SpeedTerm::interpolation`].
    fn interp(&self, table: &[[f64; 4]], speed_rad_s: f64) -> [f64; 4] {
        std::array::from_fn(|i| {
            let col: Vec<f64> = table.iter().map(|r| r[i]).collect();
            interpolate(self.interpolation, &self.speeds_rad_s, &col, speed_rad_s)
        })
    }

    /// The table's speed range `(first, last)`, rad/s.
    pub fn speed_range_rad_s(&self) -> (f64, f64) {
        (
            self.speeds_rad_s[0],
            self.speeds_rad_s[self.speeds_rad_s.len() - 1],
        )
    }

    /// Stiffness coefficients `[k_xx, k_xy, k_yx, k_yy]` at `speed_rad_s`.
    pub fn stiffness_at(&self, speed_rad_s: f64) -> [f64; 4] {
        self.interp(&self.stiffness, speed_rad_s)
    }

    /// Damping coefficients `[c_xx, c_xy, c_yx, c_yy]` at `speed_rad_s`.
    pub fn damping_at(&self, speed_rad_s: f64) -> [f64; 4] {
        self.interp(&self.damping, speed_rad_s)
    }

    /// Add T·C·Tᵀ for the 2×2 coefficients `c` to `target`.
    fn add_to(&self, target: &mut Mat<f64>, c: [f64; 4]) {
        let c2 = faer::mat![[c[0], c[1]], [c[2], c[3]]];
        let tc = &self.map * &c2;
        *target += &tc * self.map.transpose();
    }
}

impl RotorModel {
    /// Number of generalised coordinates f.
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// The mass matrix M.
    pub fn mass(&self) -> &Mat<f64> {
        &self.mass
    }

    /// P(Ω) = D + Ω·G at spin speed `speed_rad_s`.
    pub fn damping_at(&self, speed_rad_s: f64) -> Mat<f64> {
        let mut p = &self.damping + &self.gyroscopic * faer::Scale(speed_rad_s);
        for t in &self.speed_terms {
            t.add_to(&mut p, t.damping_at(speed_rad_s));
        }
        p
    }

    /// Q(Ω), the stiffness at spin speed `speed_rad_s` (constant unless a builder adds
    /// speed-dependent bearing stiffness).
    pub fn stiffness_at(&self, speed_rad_s: f64) -> Mat<f64> {
        let mut q = self.stiffness.clone();
        for t in &self.speed_terms {
            t.add_to(&mut q, t.stiffness_at(speed_rad_s));
        }
        q
    }

    /// A model without speed-dependent terms; checked by [`RotorModel::validate`].
    pub fn new(
        mass: Mat<f64>,
        damping: Mat<f64>,
        gyroscopic: Mat<f64>,
        stiffness: Mat<f64>,
        bearing_jacobian: Mat<f64>,
        unbalance: Vec<Complex64>,
        dof_names: Vec<String>,
    ) -> Result<Self> {
        let m = RotorModel {
            mass,
            damping,
            gyroscopic,
            stiffness,
            bearing_jacobian,
            unbalance,
            dof_names,
            speed_terms: Vec::new(),
        };
        m.validate()?;
        Ok(m)
    }

    /// The dynamic stiffness Z(s) = Q(Ω) + s·P(Ω) + s²·M at Laplace variable `s` and spin
    /// speed `speed_rad_s` (f×f complex); Z(iΩ) X = Ω² u is the steady unbalance response.
    pub fn dynamic_stiffness(&self, s: Complex64, speed_rad_s: f64) -> Mat<Complex64> {
        let q = self.stiffness_at(speed_rad_s);
        let p = self.damping_at(speed_rad_s);
        let s2 = s * s;
        Mat::from_fn(self.n_dof(), self.n_dof(), |i, j| {
            q[(i, j)] + s * p[(i, j)] + s2 * self.mass[(i, j)]
        })
    }

    /// The model with the coordinates `removed` held at zero (rigid constraints, e.g. a
    /// pinned support fixing a node's x and y): their rows and columns are deleted.
    pub fn without_dofs(&self, removed: &[usize]) -> Result<RotorModel> {
        let f = self.n_dof();
        if let Some(&bad) = removed.iter().find(|&&i| i >= f) {
            return Err(Error::invalid(
                "constrained coordinate",
                format!("index {bad} >= f = {f}"),
            ));
        }
        let keep: Vec<usize> = (0..f).filter(|i| !removed.contains(i)).collect();
        let n = keep.len();
        let sub = |m: &Mat<f64>| Mat::from_fn(n, n, |i, j| m[(keep[i], keep[j])]);
        let m = RotorModel {
            mass: sub(&self.mass),
            damping: sub(&self.damping),
            gyroscopic: sub(&self.gyroscopic),
            stiffness: sub(&self.stiffness),
            bearing_jacobian: Mat::from_fn(2, n, |i, j| self.bearing_jacobian[(i, keep[j])]),
            unbalance: keep.iter().map(|&i| self.unbalance[i]).collect(),
            dof_names: keep.iter().map(|&i| self.dof_names[i].clone()).collect(),
            speed_terms: self
                .speed_terms
                .iter()
                .map(|t| SpeedTerm {
                    map: Mat::from_fn(n, 2, |i, j| t.map[(keep[i], j)]),
                    ..t.clone()
                })
                .collect(),
        };
        m.validate()?;
        Ok(m)
    }

    /// One note per speed-dependent table that `speeds_rad_s` leave (see [`table_notes`]).
    pub fn table_notes(&self, speeds_rad_s: &[f64]) -> Vec<String> {
        table_notes(&self.speed_terms, speeds_rad_s)
    }

    /// Index of the coordinate called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|n| n == name)
    }

    /// J_L (2×f).
    pub fn bearing_jacobian(&self) -> &Mat<f64> {
        &self.bearing_jacobian
    }

    /// The unbalance distribution (kg·m per coordinate, complex).
    pub fn unbalance(&self) -> &[Complex64] {
        &self.unbalance
    }

    /// Check shapes, finiteness and the symmetry/definiteness of M. The error names the matrix
    /// and the entry.
    pub fn validate(&self) -> Result<()> {
        let f = self.n_dof();
        let square = |name: &str, m: &Mat<f64>| -> Result<()> {
            if m.nrows() != f || m.ncols() != f {
                return Err(Error::invalid(
                    format!("rotor matrix `{name}`"),
                    format!("is {}×{}, expected {f}×{f}", m.nrows(), m.ncols()),
                ));
            }
            for i in 0..f {
                for j in 0..f {
                    if !m[(i, j)].is_finite() {
                        return Err(Error::invalid(
                            format!("rotor matrix `{name}`"),
                            format!("entry [{i}][{j}] = {} is not finite", m[(i, j)]),
                        ));
                    }
                }
            }
            Ok(())
        };
        square("mass", &self.mass)?;
        square("damping", &self.damping)?;
        square("gyroscopic", &self.gyroscopic)?;
        square("stiffness", &self.stiffness)?;
        let scale = self.mass.norm_max().max(f64::MIN_POSITIVE);
        for i in 0..f {
            for j in 0..i {
                if (self.mass[(i, j)] - self.mass[(j, i)]).abs() > 1e-10 * scale {
                    return Err(Error::invalid(
                        "rotor matrix `mass`",
                        format!(
                            "is not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                            self.mass[(i, j)],
                            self.mass[(j, i)]
                        ),
                    ));
                }
            }
        }
        if f > 0 && self.mass.llt(faer::Side::Lower).is_err() {
            return Err(Error::invalid(
                "rotor matrix `mass`",
                "is not positive definite (every coordinate needs inertia)",
            ));
        }
        if self.unbalance.len() != f {
            return Err(Error::invalid(
                "unbalance",
                format!("has {} entries, expected {f}", self.unbalance.len()),
            ));
        }
        check_couplings(&self.bearing_jacobian, &self.speed_terms, f)?;
        if self.dof_names.len() != f {
            return Err(Error::invalid(
                "dof_names",
                format!("has {} entries, expected {f}", self.dof_names.len()),
            ));
        }
        Ok(())
    }
}

/// Checks of J_L (2×f, finite, not all zero) and of the speed-dependent terms (f×2 maps,
/// finite tables with strictly increasing speeds, a table the interpolation can use), shared
/// by [`RotorModel::validate`] and the sparse models.
pub(crate) fn check_couplings(
    bearing_jacobian: &Mat<f64>,
    speed_terms: &[SpeedTerm],
    f: usize,
) -> Result<()> {
    if bearing_jacobian.nrows() != 2 || bearing_jacobian.ncols() != f {
        return Err(Error::invalid(
            "bearing_jacobian",
            format!(
                "is {}×{}, expected 2×{f} (J_L maps the {f} coordinates to x_L, y_L)",
                bearing_jacobian.nrows(),
                bearing_jacobian.ncols()
            ),
        ));
    }
    let bj_scale = bearing_jacobian.norm_max();
    if !bj_scale.is_finite() || bj_scale == 0.0 {
        return Err(Error::invalid(
            "bearing_jacobian",
            "must have finite entries and not be all zero",
        ));
    }
    for t in speed_terms {
        let ok_shape = t.map.nrows() == f && t.map.ncols() == 2;
        let n = t.speeds_rad_s.len();
        let ok_table = n >= 1
            && t.stiffness.len() == n
            && t.damping.len() == n
            && t.speeds_rad_s.windows(2).all(|w| w[1] > w[0])
            && t.speeds_rad_s.iter().all(|v| v.is_finite())
            && t.stiffness
                .iter()
                .chain(&t.damping)
                .flatten()
                .all(|v| v.is_finite());
        if !ok_shape || !ok_table {
            return Err(Error::invalid(
                format!("speed-dependent term `{}`", t.name),
                "needs a f×2 map and finite tables with strictly increasing speeds",
            ));
        }
        super::table::check(t.interpolation, n, &format!("speed-dependent term `{}`", t.name))?;
    }
    Ok(())
}

/// One note per speed-dependent table that `speeds_rad_s` leave (below its first or above
/// its last row), saying whether the coefficients are held or extrapolated there.
pub fn table_notes(speed_terms: &[SpeedTerm], speeds_rad_s: &[f64]) -> Vec<String> {
    let (lo, hi) = speeds_rad_s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &w| {
            (a.min(w), b.max(w))
        });
    let hz = 1.0 / (2.0 * std::f64::consts::PI);
    speed_terms
        .iter()
        .filter(|t| t.speeds_rad_s.len() > 1)
        .filter_map(|t| {
            let (a, b) = t.speed_range_rad_s();
            (lo < a || hi > b).then(|| {
                format!(
                    "speeds {:.4}..{:.4} Hz leave the table of `{}` ({:.4}..{:.4} Hz): its \
                     coefficients are {} there ({} interpolation)",
                    lo * hz,
                    hi * hz,
                    t.name,
                    a * hz,
                    b * hz,
                    if t.interpolation.extrapolates() {
                        "extrapolated"
                    } else {
                        "held at the end rows"
                    },
                    t.interpolation.as_str()
                )
            })
        })
        .collect()
}
