//! The range design's optimiser: BFGS with a backtracking (Armijo) line search on the log-barrier
//! objective `Φ = F − τ (ln(1 − S_m) + ln(1 − S_v))`, every trial point that is unstable at a
//! design speed or violates a constraint rejected ([`super`] module docs).

use super::problem::Problem;
use crate::error::{Error, Result};
use crate::progress::Progress;
use faer::Mat;

/// Barrier objective Φ = F − τ (ln(1 − S_m) + ln(1 − S_v)) and its gradient; None when
/// infeasible (a constraint violated or the closed loop unstable).
fn barrier(pb: &Problem, x: &[f64], tau: f64) -> Result<Option<(f64, Vec<f64>)>> {
    if !pb.admissible(x)? {
        return Ok(None);
    }
    let e = match pb.eval(x) {
        Ok(e) => e,
        Err(_) => return Ok(None),
    };
    if !(e.sm < 1.0 && e.sv < 1.0 && e.f.is_finite()) {
        return Ok(None);
    }
    let phi = e.f - tau * ((1.0 - e.sm).ln() + (1.0 - e.sv).ln());
    let g = (0..x.len())
        .map(|q| e.gf[q] + tau * (e.gsm[q] / (1.0 - e.sm) + e.gsv[q] / (1.0 - e.sv)))
        .collect();
    Ok(Some((phi, g)))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// BFGS on the barrier objective from a feasible x; returns the new x and iterations used.
/// It stops after `max_it` iterations, when no step along the search direction is accepted, or
/// after `stall` consecutive steps that each improve Φ by less than 1e-9 relative (1 for the
/// static design; more where the start sits near a saddle, as the dynamic design's does).
pub(super) fn bfgs(
    pb: &Problem,
    mut x: Vec<f64>,
    tau: f64,
    max_it: usize,
    stall: usize,
    progress: &dyn Progress,
) -> Result<(Vec<f64>, usize)> {
    let n = x.len();
    let Some((mut phi, mut g)) = barrier(pb, &x, tau)? else {
        return Err(Error::invalid(
            "range design",
            "the starting gain violates a constraint (unstable, disk margin below the floor or voltage above the limit)",
        ));
    };
    let mut hinv = Mat::<f64>::identity(n, n);
    let mut it = 0;
    let mut small = 0;
    while it < max_it {
        it += 1;
        progress.inc(1);
        let d: Vec<f64> = (0..n)
            .map(|i| -(0..n).map(|j| hinv[(i, j)] * g[j]).sum::<f64>())
            .collect();
        let mut slope = dot(&g, &d);
        let d = if slope >= 0.0 {
            hinv = Mat::identity(n, n);
            slope = -dot(&g, &g);
            g.iter().map(|v| -v).collect()
        } else {
            d
        };
        // Limit the first trial step to 0.5 in x (half the voltage limit per entry).
        let dmax = d.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let mut alpha = if dmax > 0.5 { 0.5 / dmax } else { 1.0 };
        let mut accepted = None;
        while alpha > 1e-10 {
            let xn: Vec<f64> = (0..n).map(|i| x[i] + alpha * d[i]).collect();
            if let Some((pn, gn)) = barrier(pb, &xn, tau)? {
                if pn <= phi + 1e-4 * alpha * slope {
                    accepted = Some((xn, pn, gn));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((xn, pn, gn)) = accepted else { break };
        let s: Vec<f64> = (0..n).map(|i| xn[i] - x[i]).collect();
        let yv: Vec<f64> = (0..n).map(|i| gn[i] - g[i]).collect();
        let sy = dot(&s, &yv);
        if sy > 1e-12 * dot(&s, &s).sqrt() * dot(&yv, &yv).sqrt() {
            // H⁺ = (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ.
            let rho = 1.0 / sy;
            let hy: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| hinv[(i, j)] * yv[j]).sum())
                .collect();
            let yhy = dot(&yv, &hy);
            for i in 0..n {
                for j in 0..n {
                    hinv[(i, j)] +=
                        -rho * (hy[i] * s[j] + s[i] * hy[j]) + (rho * rho * yhy + rho) * s[i] * s[j];
                }
            }
        }
        let rel = (phi - pn).abs() / phi.abs().max(1e-3);
        x = xn;
        phi = pn;
        g = gn;
        small = if rel < 1e-9 { small + 1 } else { 0 };
        if small >= stall.max(1) {
            break;
        }
    }
    Ok((x, it))
}
