//! Steady unbalance response of the coupled system (eq. 25–30) for a large sparse rotor, exactly
//! and without forming the 2f + 6 states: at each speed Ω the actuator, passive or under any
//! frozen controller, is the frequency-dependent support `F* = −Z_act(iΩ) [x_L, y_L]` of
//! [`super::support`] (exact for any linear rotor attached at the actuator bearing), so
//!
//! `(Q(Ω) + iΩ P(Ω) − Ω² M + J_Lᵀ Z_act(iΩ) J_L) q = Ω² u`
//!
//! is one sparse complex LU per speed ([`crate::rotor::sparse::ZSolver`], banded for an FE
//! rotor: O(N) time and memory), in parallel over speeds. The measured outputs follow from q:
//! `x = J_L q`, `ẋ = iΩ x`, `ΔP_V = (c_L x − Z_act x)/A*` (eq. 8), the valve voltages from the
//! controller, `U = −K y` (static gain or a schedule's gain at Ω) or `U = G_c(iΩ) y` (dynamic).
//! It equals the dense coupled response of [`super::response::unbalance_response_with`] to
//! rounding (tested to 1e-9).

use super::controller::{Controller, Frozen};
use super::coupled::{Measured, OutputRow};
use super::response::UnbalanceResponse;
use super::support::dynamic_stiffness_with;
use crate::actuator::ActuatorParams;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::rotor::model::SpeedTerm;
use crate::rotor::sparse::ZSolver;
use crate::rotor::SparseRotor;
use faer::Mat;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::TAU;

type C = Complex64;

/// The steady unbalance response at `speeds_hz` of the coupled system with the sparse rotor
/// `rotor`, the loop closed by `controller` (frozen at each speed) or open (`None`). Outputs:
/// the six measured ones, then `extra` (rows over the f coordinates). `coords[k]` holds the
/// amplitudes of the coordinates `keep_coords` only (in that order), not of all f.
pub fn unbalance_response_sparse(
    rotor: &SparseRotor,
    actuator: &ActuatorParams,
    controller: Option<&Controller>,
    extra: &[OutputRow],
    keep_coords: &[usize],
    speeds_hz: &[f64],
    progress: &dyn Progress,
) -> Result<UnbalanceResponse> {
    actuator.validate()?;
    rotor.validate()?;
    let f = rotor.n_dof();
    let jl = &rotor.bearing_jacobian;
    super::coupled::check_bearing_and_outputs(jl.as_ref(), f, extra)?;
    if let Some(&i) = keep_coords.iter().find(|&&i| i >= f) {
        return Err(Error::invalid("coordinate", format!("index {i} >= f = {f}")));
    }
    if let Some(s) = speeds_hz.iter().find(|s| !s.is_finite() || **s < 0.0) {
        return Err(Error::invalid(
            "rotor speed",
            format!("{s} Hz must be finite and >= 0"),
        ));
    }
    crate::rotor::size::check_analysis(
        f,
        rotor.nnz(),
        crate::rotor::size::SolverPath::Sparse,
        crate::rotor::size::Analysis::Unbalance {
            threads: rayon::current_num_threads(),
        },
    )?;
    // The pattern with the J_L block (a zero term), so the actuator's entries have positions.
    let with_block = rotor.with_speed_term(SpeedTerm {
        name: "actuator bearing (pattern only)".into(),
        map: jl.transpose().to_owned(),
        speeds_rad_s: vec![0.0],
        stiffness: vec![[0.0; 4]],
        damping: vec![[0.0; 4]],
        interpolation: Default::default(),
    })?;
    let solver = ZSolver::new(&with_block)?;
    let bnd: Vec<usize> = (0..f)
        .filter(|&j| jl[(0, j)] != 0.0 || jl[(1, j)] != 0.0)
        .collect();
    let sparse_rows = |row: &dyn Fn(usize) -> f64| -> Vec<(usize, f64)> {
        (0..f).filter(|&k| row(k) != 0.0).map(|k| (k, row(k))).collect()
    };
    let jl_rows: [Vec<(usize, f64)>; 2] = [0, 1].map(|r| sparse_rows(&|k| jl[(r, k)]));
    let extra_rows: Vec<Vec<(usize, f64)>> = extra.iter().map(|o| sparse_rows(&|k| o.row[k])).collect();
    let (c_l, a_s) = (actuator.c_l_n_per_m, actuator.a_star_m2);
    let per_speed: Vec<Result<super::response::SpeedAmplitudes>> = speeds_hz
        .par_iter()
        .map_init(
            || (None, vec![C::new(0.0, 0.0); f]),
            |(lu, q), &s_hz| {
                let w = TAU * s_hz;
                let s = C::new(0.0, w);
                let frozen = controller.map(|c| c.frozen_at(s_hz));
                let za = dynamic_stiffness_with(actuator, frozen.as_ref(), s)?;
                let mut added = Vec::with_capacity(bnd.len() * bnd.len());
                for &a in &bnd {
                    for &b in &bnd {
                        let mut v = C::new(0.0, 0.0);
                        for r in 0..2 {
                            for c in 0..2 {
                                v += jl[(r, a)] * za[r][c] * jl[(c, b)];
                            }
                        }
                        added.push((a, b, v));
                    }
                }
                solver.factor_into_plus(lu, s, w, &added, "coupled unbalance response")?;
                let lu = lu.as_ref().expect("factor_into_plus sets the factor");
                for (qi, u) in q.iter_mut().zip(&rotor.unbalance) {
                    *qi = u * (w * w);
                }
                if !lu.solve_in_place(q) {
                    return Err(Error::numerical(
                        "unbalance response",
                        format!("the system has an undamped eigenvalue at the rotor speed {s_hz} Hz"),
                    ));
                }
                let row = |r: &[(usize, f64)]| -> C { r.iter().map(|&(k, v)| q[k] * v).sum() };
                let x = [row(&jl_rows[0]), row(&jl_rows[1])];
                let dp: [C; 2] =
                    std::array::from_fn(|r| (c_l * x[r] - (za[r][0] * x[0] + za[r][1] * x[1])) / a_s);
                let mut out = vec![x[0], x[1], s * x[0], s * x[1], dp[0], dp[1]];
                let volt = voltages(frozen.as_ref(), &out, s)?;
                out.extend(extra_rows.iter().map(|r| row(r)));
                progress.inc(1);
                Ok((out, keep_coords.iter().map(|&i| q[i]).collect(), volt))
            },
        )
        .collect();
    UnbalanceResponse::from_speeds(speeds_hz, per_speed, extra)
}

/// The valve voltages `U` for the measured outputs `y` (first six of `y`) at s.
fn voltages(frozen: Option<&Frozen>, y: &[C], s: C) -> Result<[C; 2]> {
    let apply = |k: &dyn Fn(usize, usize) -> C| -> [C; 2] {
        std::array::from_fn(|r| (0..Measured::COUNT).map(|c| k(r, c) * y[c]).sum())
    };
    Ok(match frozen {
        None => [C::new(0.0, 0.0); 2],
        Some(Frozen::Gain(k)) => apply(&|r, c| C::new(-k[(r, c)], 0.0)),
        Some(Frozen::Dynamic(d)) => {
            let g: Mat<C> = d.sys.eval_dense(s)?;
            apply(&|r, c| g[(r, c)])
        }
    })
}
