//! Krylov–Schur iteration (Stewart 2001) for the few eigenvalues of largest modulus of a
//! complex linear operator S given only as y = S x — in this crate the shift-and-invert
//! operator of the rotor pencil (see [`super::sparse_modal`]).
//!
//! Each cycle extends an orthonormal basis V (n×(m+1)) by Arnoldi steps with classical
//! Gram–Schmidt and one full re-orthogonalisation (DGKS, "twice is enough"), so that
//! S V_m = V_m H + v_{m+1} bᵀ. The m×m Rayleigh quotient H is brought to complex Schur form
//! H = U T Uᴴ (nalgebra), the diagonal of T is reordered (Givens swaps as in LAPACK ztrexc) so
//! the wanted Ritz values — the largest |θ| — come first, and the basis is truncated to the
//! leading p Schur vectors: V_p ← V_m U_p, H ← T_p, bᵀ ← bᵀ U_p. The truncation is a unitary
//! similarity, so the relation stays exact and a double eigenvalue costs nothing special.
//!
//! A Ritz pair (θ, V y) has residual ‖S V y − θ V y‖ = |bᵀ y| (‖y‖ = 1); it is converged when
//! that is ≤ `tol`·|θ|. The caller checks the eigenpairs of its own problem afterwards.

use crate::error::{Error, Result};
use faer::Mat;
use nalgebra::DMatrix;
use num_complex::Complex64;

type C = Complex64;

/// The operator S of the iteration: `apply(x, y)` sets y = S x (and may fail).
pub type ApplyOp<'a> = dyn FnMut(&[C], &mut [C]) -> Result<()> + 'a;

/// A converged Ritz pair of S.
#[derive(Debug, Clone)]
pub struct RitzPair {
    /// θ, the eigenvalue of S.
    pub value: C,
    /// The Ritz vector (unit 2-norm).
    pub vector: Vec<C>,
    /// |bᵀ y|/|θ|, the relative residual of the pair for S.
    pub relative_residual: f64,
}

/// Settings of the iteration.
#[derive(Debug, Clone, Copy)]
pub struct KrylovOptions {
    /// Eigenvalues wanted (largest |θ|).
    pub n_wanted: usize,
    /// Basis size m (> n_wanted); default n_wanted + max(16, n_wanted).
    pub basis: usize,
    /// Relative residual at which a pair is converged.
    pub tol: f64,
    /// Restart cycles before giving up.
    pub max_restarts: usize,
}

impl KrylovOptions {
    /// `n_wanted` eigenvalues with the default basis, tol 1e-12 and 200 restarts.
    pub fn new(n_wanted: usize) -> Self {
        KrylovOptions {
            n_wanted,
            basis: n_wanted + n_wanted.max(16),
            tol: 1e-12,
            max_restarts: 200,
        }
    }
}

/// Bytes the basis of `n`-vectors with options `o` needs (for the size guard).
pub fn basis_bytes(n: usize, o: &KrylovOptions) -> u64 {
    (n as u64) * (o.basis as u64 + 1) * 16 * 2
}

fn dot(a: &[C], b: &[C]) -> C {
    a.iter().zip(b).map(|(x, y)| x.conj() * y).sum()
}

fn norm(a: &[C]) -> f64 {
    a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt()
}

/// Givens rotation (cs real, sn) with [cs sn; −conj(sn) cs]·[f; g] = [r; 0] (LAPACK zlartg).
fn givens(f: C, g: C) -> (f64, C) {
    let (af, ag) = (f.norm(), g.norm());
    if ag == 0.0 {
        return (1.0, C::new(0.0, 0.0));
    }
    if af == 0.0 {
        return (0.0, g.conj() / ag);
    }
    let n = af.hypot(ag);
    (af / n, (f / af) * g.conj() / n)
}

/// Swap the diagonal entries k, k+1 of the upper triangular `t`, updating the Schur
/// vectors `u` (ztrexc).
fn swap_schur(t: &mut DMatrix<C>, u: &mut DMatrix<C>, k: usize) {
    let n = t.nrows();
    let (t11, t22) = (t[(k, k)], t[(k + 1, k + 1)]);
    let (cs, sn) = givens(t[(k, k + 1)], t22 - t11);
    for j in k + 2..n {
        let (x, y) = (t[(k, j)], t[(k + 1, j)]);
        t[(k, j)] = x * cs + sn * y;
        t[(k + 1, j)] = y * cs - sn.conj() * x;
    }
    for i in 0..k {
        let (x, y) = (t[(i, k)], t[(i, k + 1)]);
        t[(i, k)] = x * cs + sn.conj() * y;
        t[(i, k + 1)] = y * cs - sn * x;
    }
    t[(k, k)] = t22;
    t[(k + 1, k + 1)] = t11;
    for i in 0..n {
        let (x, y) = (u[(i, k)], u[(i, k + 1)]);
        u[(i, k)] = x * cs + sn.conj() * y;
        u[(i, k + 1)] = y * cs - sn * x;
    }
}

/// Schur form of `h` with the diagonal sorted by decreasing |θ|: (T, U), h = U T Uᴴ.
fn sorted_schur(h: DMatrix<C>) -> Result<(DMatrix<C>, DMatrix<C>)> {
    let m = h.nrows();
    let schur = nalgebra::linalg::Schur::try_new(h, 1e-15, 10_000).ok_or_else(|| {
        Error::numerical(
            "Krylov–Schur",
            "the Schur form of the Rayleigh quotient did not converge",
        )
    })?;
    let (mut u, mut t) = schur.unpack();
    for i in 0..m {
        for j in 0..i {
            t[(i, j)] = C::new(0.0, 0.0);
        }
    }
    // selection sort by swaps of neighbours: O(m³) on a matrix of a few dozen
    for pos in 0..m {
        let best = (pos..m)
            .max_by(|&a, &b| t[(a, a)].norm().total_cmp(&t[(b, b)].norm()))
            .expect("non-empty range");
        for k in (pos..best).rev() {
            swap_schur(&mut t, &mut u, k);
        }
    }
    Ok((t, u))
}

/// Unit eigenvector of the upper triangular `t` for its diagonal entry `k` (back substitution;
/// near-equal diagonal entries are kept apart by a tiny perturbation, as LAPACK ztrevc does).
fn triangular_eigenvector(t: &DMatrix<C>, k: usize) -> Vec<C> {
    let m = t.nrows();
    let lam = t[(k, k)];
    let small = 1e-15
        * t.iter()
            .map(|v| v.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
    let mut y = vec![C::new(0.0, 0.0); m];
    y[k] = C::new(1.0, 0.0);
    for i in (0..k).rev() {
        let s: C = (i + 1..=k).map(|j| t[(i, j)] * y[j]).sum();
        let mut d = t[(i, i)] - lam;
        if d.norm() < small {
            d = C::new(small, 0.0);
        }
        y[i] = -s / d;
    }
    let nrm = norm(&y);
    y.iter_mut().for_each(|v| *v /= nrm);
    y
}

/// Set column `col` of `v` to a random unit vector orthogonal to columns 0..col.
fn fresh_direction(v: &mut Mat<C>, col: usize, rng: &mut crate::rng::Xoshiro256) {
    let n = v.nrows();
    let mut w: Vec<C> = (0..n).map(|_| C::new(rng.normal(), rng.normal())).collect();
    for _pass in 0..2 {
        for i in 0..col {
            let vi = v.col(i).try_as_col_major().expect("contiguous").as_slice();
            let d = dot(vi, &w);
            for (wk, vk) in w.iter_mut().zip(vi) {
                *wk -= d * vk;
            }
        }
    }
    let nb = norm(&w);
    for i in 0..n {
        v[(i, col)] = w[i] / nb;
    }
}

/// True when the converged values equal those of the previous convergence (to 1e-8
/// relative); records them otherwise.
fn verified(previous: &mut Option<Vec<C>>, pairs: &[(C, Vec<C>, f64)]) -> bool {
    let now: Vec<C> = pairs.iter().map(|p| p.0).collect();
    let same = previous.as_ref().is_some_and(|prev| {
        prev.len() == now.len()
            && prev
                .iter()
                .zip(&now)
                .all(|(a, b)| (a - b).norm() <= 1e-8 * a.norm().max(b.norm()))
    });
    *previous = Some(now);
    same
}

/// The `o.n_wanted` eigenvalues of largest modulus of the operator `apply` on vectors of
/// length `n` (`apply(x, y)` sets y = S x and may fail), from the start vector `start`.
pub fn largest_eigenpairs(
    n: usize,
    apply: &mut ApplyOp<'_>,
    start: Vec<C>,
    o: &KrylovOptions,
) -> Result<Vec<RitzPair>> {
    let nev = o.n_wanted;
    let m = o.basis.min(n);
    if nev == 0 || nev >= m {
        return Err(Error::invalid(
            "Krylov–Schur",
            format!("{nev} eigenvalues wanted with a basis of {m} (operator of size {n}): need 0 < wanted < basis"),
        ));
    }
    let mut v = Mat::<C>::zeros(n, m + 1);
    let mut h = DMatrix::<C>::zeros(m + 1, m);
    let s0 = norm(&start);
    if !(s0 > 0.0 && s0.is_finite()) {
        return Err(Error::invalid(
            "Krylov–Schur",
            "start vector must be finite and non-zero",
        ));
    }
    for i in 0..n {
        v[(i, 0)] = start[i] / s0;
    }
    let mut p = 0usize; // columns of V that are set, besides column p (the residual direction)
    let mut w = vec![C::new(0.0, 0.0); n];
    let mut rng = crate::rng::Xoshiro256::seed_from_u64(0x5eed);
    let mut previous: Option<Vec<C>> = None;
    let mut coef = vec![C::new(0.0, 0.0); m];
    for _cycle in 0..=o.max_restarts {
        // Arnoldi from column p to m − 1
        for j in p..m {
            apply(
                v.col(j).try_as_col_major().expect("contiguous").as_slice(),
                &mut w,
            )?;
            coef[..=j].iter_mut().for_each(|c| *c = C::new(0.0, 0.0));
            for _pass in 0..2 {
                for (i, c) in coef.iter_mut().enumerate().take(j + 1) {
                    let vi = v.col(i).try_as_col_major().expect("contiguous").as_slice();
                    let d = dot(vi, &w);
                    *c += d;
                    for (wk, vk) in w.iter_mut().zip(vi) {
                        *wk -= d * vk;
                    }
                }
            }
            let beta = norm(&w);
            for i in 0..=j {
                h[(i, j)] = coef[i];
            }
            h[(j + 1, j)] = C::new(beta, 0.0);
            let scale = coef[..=j].iter().map(|c| c.norm()).fold(beta, f64::max);
            if beta <= 1e-14 * scale {
                // invariant subspace: continue with a fresh direction orthogonal to V
                h[(j + 1, j)] = C::new(0.0, 0.0);
                fresh_direction(&mut v, j + 1, &mut rng);
            } else {
                w.iter_mut().for_each(|x| *x /= beta);
                for i in 0..n {
                    v[(i, j + 1)] = w[i];
                }
            }
        }
        // Rayleigh quotient and its sorted Schur form
        let hm = h.view((0, 0), (m, m)).into_owned();
        let b: Vec<C> = (0..m).map(|j| h[(m, j)]).collect();
        let (t, u) = sorted_schur(hm)?;
        // residuals of the wanted Ritz pairs
        let mut pairs = Vec::with_capacity(nev);
        let mut all_converged = true;
        for k in 0..nev {
            let yt = triangular_eigenvector(&t, k);
            let y: Vec<C> = (0..m).map(|i| (0..=k).map(|l| u[(i, l)] * yt[l]).sum()).collect();
            let theta = t[(k, k)];
            let res = dot(&b.iter().map(|x| x.conj()).collect::<Vec<_>>(), &y).norm()
                / theta.norm().max(f64::MIN_POSITIVE);
            if res.is_nan() || res > o.tol {
                all_converged = false;
                break;
            }
            pairs.push((theta, y, res));
        }
        if all_converged && verified(&mut previous, &pairs) {
            return Ok(pairs
                .into_iter()
                .map(|(value, y, res)| {
                    let mut x = vec![C::new(0.0, 0.0); n];
                    for (l, yl) in y.iter().enumerate() {
                        let vl = v.col(l).try_as_col_major().expect("contiguous").as_slice();
                        for (xi, vi) in x.iter_mut().zip(vl) {
                            *xi += vi * yl;
                        }
                    }
                    let nx = norm(&x);
                    x.iter_mut().for_each(|c| *c /= nx);
                    RitzPair {
                        value,
                        vector: x,
                        relative_residual: res,
                    }
                })
                .collect());
        }
        // restart: keep the leading p Schur vectors; after a first convergence keep exactly
        // the nev converged ones and continue from a random direction, so that a second copy
        // of a multiple eigenvalue (which a single Krylov sequence cannot see) shows up
        let lock = all_converged;
        p = if lock {
            nev
        } else {
            (nev + (m - nev) / 2).min(m - 1)
        };
        let mut vp = Mat::<C>::zeros(n, p);
        for l in 0..p {
            for c in 0..m {
                let ucl = u[(c, l)];
                if ucl == C::new(0.0, 0.0) {
                    continue;
                }
                let vc = v.col(c).try_as_col_major().expect("contiguous").as_slice();
                let dst = vp
                    .col_mut(l)
                    .try_as_col_major_mut()
                    .expect("contiguous")
                    .as_slice_mut();
                for (d, s) in dst.iter_mut().zip(vc) {
                    *d += s * ucl;
                }
            }
        }
        for i in 0..n {
            let last = v[(i, m)];
            for l in 0..p {
                v[(i, l)] = vp[(i, l)];
            }
            v[(i, p)] = last;
        }
        h.fill(C::new(0.0, 0.0));
        for i in 0..p {
            for j in i..p {
                h[(i, j)] = t[(i, j)];
            }
        }
        if lock {
            fresh_direction(&mut v, p, &mut rng);
        } else {
            for j in 0..p {
                h[(p, j)] = (0..m).map(|c| b[c] * u[(c, j)]).sum();
            }
        }
    }
    Err(Error::numerical(
        "Krylov–Schur",
        format!(
            "{nev} eigenvalues not converged to {:e} after {} restarts (basis {m})",
            o.tol, o.max_restarts
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reordering keeps H = U T Uᴴ and T triangular, sorted by |θ| (rounding: 1e-13).
    #[test]
    fn sorted_schur_is_a_similarity() {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(3);
        let m = 12;
        let h = DMatrix::<C>::from_fn(m, m, |_, _| C::new(rng.normal(), rng.normal()));
        let (t, u) = sorted_schur(h.clone()).unwrap();
        let back = &u * &t * u.adjoint();
        assert!((back - &h).norm() < 1e-13 * h.norm());
        assert!((u.adjoint() * &u - DMatrix::<C>::identity(m, m)).norm() < 1e-13);
        for i in 1..m {
            assert!(t[(i, i)].norm() <= t[(i - 1, i - 1)].norm());
            for j in 0..i {
                assert!(t[(i, j)].norm() < 1e-13);
            }
        }
    }

    /// A diagonal operator with known eigenvalues, including a double one: the 6 largest are
    /// found (both copies of the double value) to 1e-12.
    #[test]
    fn finds_largest_of_known_spectrum() {
        let n = 300;
        let d: Vec<C> = (0..n)
            .map(|i| match i {
                7 | 150 => C::new(0.0, 5.0),
                _ => C::new(1.0 / (1.0 + i as f64), 0.3 / (1.0 + i as f64)),
            })
            .collect();
        let mut apply = |x: &[C], y: &mut [C]| -> Result<()> {
            for i in 0..x.len() {
                y[i] = d[i] * x[i];
            }
            Ok(())
        };
        let start = (0..n)
            .map(|i| C::new(1.0 + (i as f64 * 0.37).sin(), 0.1))
            .collect();
        let pairs = largest_eigenpairs(n, &mut apply, start, &KrylovOptions::new(6)).unwrap();
        let mut want: Vec<C> = d.clone();
        want.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        for (p, w) in pairs.iter().zip(&want) {
            assert!((p.value - w).norm() < 1e-12 * w.norm(), "{} vs {}", p.value, w);
        }
    }
}
