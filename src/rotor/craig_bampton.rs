//! Craig–Bampton reduction of a large (sparse) rotor for the coupled system of eq. 25–30, whose
//! dense state space (2f + 6 states) and its eigen-decompositions are what a 5000-element rotor
//! cannot afford:
//!
//! q = T [q_b; η],   T = ⎡ I  0 ⎤  (boundary rows)
//!                       ⎣ Ψ  Φ ⎦  (interior rows),   Ψ = −Q_ii⁻¹ Q_ib,
//!
//! with the boundary coordinates q_b those the bearing Jacobian J_L touches (the actuator node's
//! x and y: kept physical, so J_L T is exact and the actuator sees the same bearing), the static
//! constraint modes Ψ and the n lowest fixed-interface modes Φ of (M_ii, Q_ii), mass-normalised.
//! Q is the symmetric part of the stiffness at rest, Q_s = (Q(0) + Q(0)ᵀ)/2 (bearing tables at
//! speed 0; the cross-coupling left out of the basis as in [`super::reduction`]). The reduced
//! model is `Tᵀ M T`, `Tᵀ D T`, `Tᵀ G T`, `Tᵀ Q T`, `J_L T`, `Tᵀ u` and the speed-dependent
//! terms with their maps projected (`Tᵀ T_b`): D, G, cross-coupling and speed dependence are all
//! kept; what is lost is the interior motion outside span Φ at frequencies near and above the
//! highest kept fixed-interface mode.
//!
//! Everything is sparse and O(N): Ψ by the banded LU of Q_ii ([`super::sparse::ZSolver`] at
//! s = 0), Φ by shift-invert Krylov–Schur ([`super::sparse_modal`]) on the undamped interior
//! model, followed by a Rayleigh–Ritz step on the real and imaginary parts of the returned
//! shapes (an isotropic rotor's double frequencies come back as any complex combination of their
//! two real shapes); the projections cost O(nnz·k + f·k²) for k = 2 + n coordinates. The dense
//! twin for small models is [`crate::system::example::craig_bampton`].
//!
//! [`mode_check`] states the accuracy: the reduced and the full rotor's lowest modes (on the
//! actuator's static stiffness c_L, the Q̄ of eq. 30) compared at a speed, worst relative error.

use super::modal::modes_at;
use super::model::{RotorModel, SpeedTerm};
use super::sparse::{Part, SparseRotor, Triplets, ZSolver};
use super::sparse_modal::{modes_sparse, ModeTarget};
use crate::error::{Error, Result};
use crate::units::Hz;
use faer::{Mat, Side};
use num_complex::Complex64;
use std::f64::consts::TAU;

/// How many fixed-interface modes to keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CbModes {
    /// Exactly this many (fewer only if the interior has fewer).
    Count(usize),
    /// The fewest whose highest frequency reaches `freq_hz` (at least 4), at most `max`.
    Cover {
        /// Frequency the kept modes must reach, Hz.
        freq_hz: f64,
        /// Upper limit on the count.
        max: usize,
    },
}

/// Default upper limit of [`CbModes::Cover`]: beyond it the dense coupled system (2·(2 + n) + 6
/// states) loses the speed the reduction is for.
pub const MAX_COVER_MODES: usize = 120;

/// A Craig–Bampton reduced rotor and its basis.
#[derive(Debug, Clone)]
pub struct CraigBampton {
    /// The reduced model: the boundary coordinates (their names kept), then `mode1` … `mode<n>`.
    pub model: RotorModel,
    /// T (f × (n_b + n)).
    pub basis: Mat<f64>,
    /// Indices of the boundary coordinates in the full model.
    pub boundary: Vec<usize>,
    /// Frequencies of the kept fixed-interface modes, Hz (boundary held).
    pub fixed_interface_hz: Vec<f64>,
    /// Coordinate names of the full model.
    pub full_dof_names: Vec<String>,
}

impl CraigBampton {
    /// Number of fixed-interface modes kept.
    pub fn n_modes(&self) -> usize {
        self.fixed_interface_hz.len()
    }

    /// The reduced row (over the reduced coordinates) of the full coordinate called `name`:
    /// that coordinate is `row · [q_b; η]` (a row of T). `None` if the full model has no such name.
    pub fn row_of(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.full_dof_names.iter().position(|n| n == name)?;
        Some((0..self.basis.ncols()).map(|c| self.basis[(i, c)]).collect())
    }
}

/// Sparse symmetric matrix entries (row, column, value) over the interior coordinates.
type Entries = Vec<(usize, usize, f64)>;

fn apply(e: &Entries, x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for &(i, j, v) in e {
        y[i] += v * x[j];
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Rayleigh–Ritz on span{Re v, Im v} of the Krylov shapes: M-orthonormal Ritz vectors of
/// (M, Q), ascending, with their eigenvalues ω².
fn rayleigh_ritz(
    m: &Entries,
    q: &Entries,
    shapes: &[Vec<Complex64>],
    ni: usize,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut mv = vec![0.0; ni];
    for s in shapes {
        // rotate so that the largest entry is real: a simple mode is then (nearly) real
        let big = s.iter().fold(
            Complex64::new(0.0, 0.0),
            |a, &b| if b.norm() > a.norm() { b } else { a },
        );
        let ph = if big.norm() > 0.0 {
            big.conj() / big.norm()
        } else {
            Complex64::new(1.0, 0.0)
        };
        for part in 0..2 {
            let mut v: Vec<f64> = s
                .iter()
                .map(|c| {
                    let c = c * ph;
                    if part == 0 {
                        c.re
                    } else {
                        c.im
                    }
                })
                .collect();
            apply(m, &v, &mut mv);
            let norm0 = dot(&v, &mv).sqrt();
            if !(norm0.is_finite() && norm0 > 0.0) {
                continue;
            }
            for _pass in 0..2 {
                for c in &cols {
                    apply(m, c, &mut mv);
                    let r = dot(&v, &mv);
                    for (vi, ci) in v.iter_mut().zip(c) {
                        *vi -= r * ci;
                    }
                }
            }
            apply(m, &v, &mut mv);
            let norm = dot(&v, &mv).sqrt();
            if norm > 1e-8 * norm0 {
                v.iter_mut().for_each(|x| *x /= norm);
                cols.push(v);
            }
        }
    }
    let p = cols.len();
    if p == 0 {
        return Err(Error::numerical(
            "Craig–Bampton reduction",
            "no fixed-interface mode found",
        ));
    }
    let mut qv = vec![vec![0.0; ni]; p];
    for (c, out) in cols.iter().zip(qv.iter_mut()) {
        apply(q, c, out);
    }
    let kr = Mat::<f64>::from_fn(p, p, |i, j| 0.5 * (dot(&cols[i], &qv[j]) + dot(&cols[j], &qv[i])));
    let evd = kr.self_adjoint_eigen(Side::Lower).map_err(|e| {
        Error::numerical(
            "Craig–Bampton reduction",
            format!("Rayleigh–Ritz eigen-decomposition failed: {e:?}"),
        )
    })?;
    let u = evd.U();
    let vals: Vec<f64> = (0..p).map(|k| evd.S()[k]).collect();
    let vecs = (0..p)
        .map(|k| {
            let mut v = vec![0.0; ni];
            for (c, col) in cols.iter().enumerate() {
                let w = u[(c, k)];
                for (vi, x) in v.iter_mut().zip(col) {
                    *vi += w * x;
                }
            }
            v
        })
        .collect();
    Ok((vals, vecs))
}

/// Craig–Bampton reduction of `full` keeping the boundary (actuator) coordinates and the
/// fixed-interface modes that `modes` asks for; see the module documentation.
pub fn craig_bampton_sparse(full: &SparseRotor, modes: CbModes) -> Result<CraigBampton> {
    let f = full.n_dof();
    let jl = &full.bearing_jacobian;
    let boundary: Vec<usize> = (0..f)
        .filter(|&j| jl[(0, j)] != 0.0 || jl[(1, j)] != 0.0)
        .collect();
    let nb = boundary.len();
    let ni = f - nb;
    if nb == 0 {
        return Err(Error::invalid(
            "Craig–Bampton reduction",
            "the bearing Jacobian J_L is all zeros",
        ));
    }
    match modes {
        CbModes::Count(n) if n == 0 || n > ni => {
            return Err(Error::invalid(
                "--cb-modes",
                format!("{n}: must be in 1..={ni} (the rotor's interior coordinates)"),
            ))
        }
        CbModes::Cover { freq_hz, max } if !(freq_hz.is_finite() && freq_hz > 0.0) || max == 0 => {
            return Err(Error::invalid(
                "Craig–Bampton reduction",
                format!("cover frequency {freq_hz} Hz must be finite and > 0, with at least one mode"),
            ))
        }
        _ => {}
    }
    // local index: interior position, or usize::MAX − boundary position
    let mut interior = Vec::with_capacity(ni);
    let mut local = vec![0usize; f];
    let mut bpos = vec![usize::MAX; f];
    for (c, &b) in boundary.iter().enumerate() {
        bpos[b] = c;
    }
    for j in 0..f {
        if bpos[j] == usize::MAX {
            local[j] = interior.len();
            interior.push(j);
        }
    }
    let mut t = Triplets::default();
    let mut m_e: Entries = Vec::new();
    let mut q_map: std::collections::HashMap<(usize, usize), f64> = std::collections::HashMap::new();
    let mut k_ib = vec![vec![0.0; ni]; nb];
    let mut add_q =
        |i: usize, j: usize, v: f64, q_map: &mut std::collections::HashMap<(usize, usize), f64>| {
            for (a, b) in [(i, j), (j, i)] {
                match (bpos[a] == usize::MAX, bpos[b] == usize::MAX) {
                    (true, true) => *q_map.entry((local[a], local[b])).or_insert(0.0) += 0.5 * v,
                    (true, false) => k_ib[bpos[b]][local[a]] += 0.5 * v,
                    _ => {}
                }
            }
        };
    full.for_each_entry(|i, j, [m, _, _, q]| {
        if bpos[i] == usize::MAX && bpos[j] == usize::MAX && m != 0.0 {
            t.add(Part::Mass, local[i], local[j], m);
            m_e.push((local[i], local[j], m));
        }
        if q != 0.0 {
            add_q(i, j, q, &mut q_map);
        }
    });
    for term in &full.speed_terms {
        let k = term.stiffness_at(0.0);
        let rows: Vec<usize> = (0..f)
            .filter(|&i| term.map[(i, 0)] != 0.0 || term.map[(i, 1)] != 0.0)
            .collect();
        for &a in &rows {
            for &b in &rows {
                let (ta, tb) = (
                    [term.map[(a, 0)], term.map[(a, 1)]],
                    [term.map[(b, 0)], term.map[(b, 1)]],
                );
                let v = ta[0] * (k[0] * tb[0] + k[1] * tb[1]) + ta[1] * (k[2] * tb[0] + k[3] * tb[1]);
                if v != 0.0 {
                    add_q(a, b, v, &mut q_map);
                }
            }
        }
    }
    let mut q_e: Entries = q_map.into_iter().map(|((i, j), v)| (i, j, v)).collect();
    q_e.sort_unstable_by_key(|e| (e.1, e.0));
    for &(i, j, v) in &q_e {
        t.add(Part::Stiffness, i, j, v);
    }
    let names: Vec<String> = interior.iter().map(|&i| full.dof_names[i].clone()).collect();
    let inner = SparseRotor::from_triplets(
        ni,
        t,
        Mat::<f64>::zeros(2, ni),
        vec![Complex64::new(0.0, 0.0); ni],
        names,
        Vec::new(),
    )?;
    // constraint modes Ψ = −Q_ii⁻¹ Q_ib
    let solver = ZSolver::new(&inner)?;
    let singular = || {
        Error::numerical(
            "Craig–Bampton reduction",
            "the interior stiffness Q_ii (actuator node held) is singular: the rotor needs a support \
             besides the actuator for static constraint modes (or run without reduction: --reduce never)",
        )
    };
    let fac = solver
        .factor(Complex64::new(0.0, 0.0), 0.0, "Craig–Bampton constraint modes")
        .map_err(|_| singular())?;
    let mut psi = Vec::with_capacity(nb);
    for col in &k_ib {
        let mut x: Vec<Complex64> = col.iter().map(|&v| Complex64::new(-v, 0.0)).collect();
        if !fac.solve_in_place(&mut x) {
            return Err(singular());
        }
        psi.push(x.iter().map(|c| c.re).collect::<Vec<f64>>());
    }
    drop(fac);
    // fixed-interface modes
    let (mut n_req, cover) = match modes {
        CbModes::Count(n) => (n, None),
        CbModes::Cover { freq_hz, max } => (12.min(max).min(ni), Some((freq_hz, max.min(ni)))),
    };
    let (vals, vecs) = loop {
        let found = modes_sparse(&inner, crate::units::RadPerS(0.0), n_req, ModeTarget::Lowest)?;
        let shapes: Vec<Vec<Complex64>> = found.iter().map(|m| m.shape.clone()).collect();
        let (vals, vecs) = rayleigh_ritz(&m_e, &q_e, &shapes, ni)?;
        let top_hz = vals
            .get(n_req.min(vals.len()).saturating_sub(1))
            .map(|v| v.max(0.0).sqrt() / TAU)
            .unwrap_or(0.0);
        match cover {
            Some((freq_hz, max)) if top_hz < freq_hz && n_req < max && found.len() >= n_req => {
                // ×1.5 rather than ×2: the Krylov cost grows faster than the mode count
                n_req = (n_req + n_req / 2).max(n_req + 4).min(max);
            }
            Some((freq_hz, _)) => {
                // the fewest modes reaching freq_hz (at least 4)
                let reach = vals
                    .iter()
                    .position(|v| v.max(0.0).sqrt() / TAU >= freq_hz)
                    .map(|k| k + 1)
                    .unwrap_or(vals.len());
                let keep = reach.max(4).min(n_req).min(vals.len());
                break (vals[..keep].to_vec(), vecs[..keep].to_vec());
            }
            None => {
                let keep = n_req.min(vals.len());
                break (vals[..keep].to_vec(), vecs[..keep].to_vec());
            }
        }
    };
    let n = vals.len();
    let k = nb + n;
    let mut tm = Mat::<f64>::zeros(f, k);
    for (c, &b) in boundary.iter().enumerate() {
        tm[(b, c)] = 1.0;
    }
    for (a, &i) in interior.iter().enumerate() {
        for c in 0..nb {
            tm[(i, c)] = psi[c][a];
        }
        for c in 0..n {
            tm[(i, nb + c)] = vecs[c][a];
        }
    }
    // X T for X = M, D, G, Q in one pass over the pattern, then Tᵀ (X T)
    let mut xt = [
        Mat::<f64>::zeros(f, k),
        Mat::<f64>::zeros(f, k),
        Mat::<f64>::zeros(f, k),
        Mat::<f64>::zeros(f, k),
    ];
    full.for_each_entry(|i, j, v| {
        for (x, val) in xt.iter_mut().zip(v) {
            if val != 0.0 {
                for c in 0..k {
                    x[(i, c)] += val * tm[(j, c)];
                }
            }
        }
    });
    let tt = tm.transpose();
    let [mass, damping, gyroscopic, stiffness] = xt.map(|x| tt * &x);
    let mass = Mat::from_fn(k, k, |i, j| 0.5 * (mass[(i, j)] + mass[(j, i)]));
    let unbalance = (0..k)
        .map(|c| (0..f).map(|i| full.unbalance[i] * tm[(i, c)]).sum())
        .collect();
    let mut dof_names: Vec<String> = boundary.iter().map(|&b| full.dof_names[b].clone()).collect();
    dof_names.extend((1..=n).map(|i| format!("mode{i}")));
    let model = RotorModel {
        mass,
        damping,
        gyroscopic,
        stiffness,
        bearing_jacobian: jl * &tm,
        unbalance,
        dof_names,
        speed_terms: full
            .speed_terms
            .iter()
            .map(|st| SpeedTerm {
                map: tt * &st.map,
                ..st.clone()
            })
            .collect(),
    };
    model.validate()?;
    Ok(CraigBampton {
        model,
        basis: tm,
        boundary,
        fixed_interface_hz: vals.iter().map(|v| v.max(0.0).sqrt() / TAU).collect(),
        full_dof_names: full.dof_names.clone(),
    })
}

/// The reduced rotor's accuracy: its lowest modes against the full model's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModeCheck {
    /// Rotor speed of the comparison, Hz.
    pub speed_hz: f64,
    /// Band of the comparison, Hz: the full model's modes up to it (at least the lowest one).
    pub band_hz: f64,
    /// Damped frequencies of the full model's modes compared, Hz.
    pub full_hz: Vec<f64>,
    /// The reduced model's modes of the same order, Hz.
    pub reduced_hz: Vec<f64>,
    /// Largest |f_reduced − f_full| / f_full over the compared modes.
    pub worst_rel_error: f64,
    /// Frequency of the full mode with that error, Hz.
    pub worst_at_hz: f64,
}

/// The speed-independent support `c` (N/m) on both rows of J_L: `J_Lᵀ c J_L`, as a speed term.
fn support_term(map: Mat<f64>, c_n_per_m: f64) -> SpeedTerm {
    SpeedTerm {
        name: "actuator static stiffness c_L".into(),
        map,
        speeds_rad_s: vec![0.0],
        stiffness: vec![[c_n_per_m, 0.0, 0.0, c_n_per_m]],
        damping: vec![[0.0; 4]],
        interpolation: Default::default(),
    }
}

/// Compare the lowest modes of `full` and of its reduction `cb`, both on the support stiffness
/// `support_n_per_m` at the actuator bearing (the actuator's c_L, eq. 30), at `speed_hz`: every
/// full mode up to `band_hz` (at least the lowest) against the reduced mode of the same order.
/// The full modes come from the sparse shift-invert path, the reduced ones from the dense
/// eigen-decomposition.
pub fn mode_check(
    full: &SparseRotor,
    cb: &CraigBampton,
    support_n_per_m: f64,
    speed_hz: f64,
    band_hz: f64,
) -> Result<ModeCheck> {
    let full_s = full.with_speed_term(support_term(
        full.bearing_jacobian.transpose().to_owned(),
        support_n_per_m,
    ))?;
    let mut red = cb.model.clone();
    red.speed_terms.push(support_term(
        red.bearing_jacobian.transpose().to_owned(),
        support_n_per_m,
    ));
    let reduced: Vec<f64> = modes_at(&red, Hz(speed_hz))?.iter().map(|m| m.freq_hz).collect();
    let in_band = reduced.iter().filter(|&&f| f <= band_hz).count();
    let want = (in_band + 2).max(4).min(full.n_dof());
    let full_modes: Vec<f64> = modes_sparse(&full_s, Hz(speed_hz), want, ModeTarget::Lowest)?
        .iter()
        .map(|m| m.freq_hz)
        .collect();
    let compared: Vec<f64> = full_modes
        .iter()
        .enumerate()
        .filter(|&(k, &f)| k == 0 || f <= band_hz)
        .map(|(_, &f)| f)
        .collect();
    let mut worst = (0.0f64, compared.first().copied().unwrap_or(0.0));
    let mut red_hz = Vec::with_capacity(compared.len());
    for (k, &f) in compared.iter().enumerate() {
        let r = reduced.get(k).copied().unwrap_or(f64::INFINITY);
        red_hz.push(r);
        let e = if f > 0.0 { (r - f).abs() / f } else { (r - f).abs() };
        if e > worst.0 || e.is_nan() {
            worst = (e, f);
        }
    }
    Ok(ModeCheck {
        speed_hz,
        band_hz,
        full_hz: compared,
        reduced_hz: red_hz,
        worst_rel_error: worst.0,
        worst_at_hz: worst.1,
    })
}
