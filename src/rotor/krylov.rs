//! Krylov–Schur iteration (Stewart 2001) for the few eigenvalues of largest modulus of a
//! linear operator S given only as y = S x — in this crate the shift-and-invert operator of
//! the rotor pencil (see [`super::sparse_modal`]). The long vectors are real ([`f64`]) when S
//! is real (a real shift σ: a conjugate pair of eigenvalues then lives in one real
//! two-dimensional subspace, and every vector operation costs a quarter of the complex one) or
//! complex ([`Complex64`], a complex shift).
//!
//! Each cycle extends an orthonormal basis V (n×(m+1)) by Arnoldi steps with classical
//! Gram–Schmidt as two matrix–vector products (faer's SIMD kernels) and one full
//! re-orthogonalisation (DGKS, "twice is enough"), so that S V_m = V_m H + v_{m+1} bᵀ. The
//! m×m Rayleigh quotient H is brought to complex Schur form H = U T Uᴴ (nalgebra), the
//! diagonal of T is reordered (Givens swaps as in LAPACK ztrexc) so the wanted Ritz values —
//! the largest |θ| — come first, and the basis is truncated to an orthonormal basis W of the
//! invariant subspace of the leading p Schur vectors: V ← V_m W, H ← Wᴴ H W, bᵀ ← bᵀ W.
//! For complex vectors W = U_p. For real vectors W is a real orthonormal basis of
//! span(Re U_p, Im U_p) = span(U_p) + span(Ū_p) — invariant too, because H is real — of
//! dimension p, or a little more where the cut at p splits a conjugate pair (the pair is then
//! kept whole). The truncation is an orthogonal similarity on an invariant subspace, so the
//! relation stays exact to rounding and a double eigenvalue costs nothing special.
//!
//! A Ritz pair (θ, V y) has residual ‖S V y − θ V y‖ = |bᵀ y| (‖y‖ = 1); it is converged when
//! that is ≤ `tol`·|θ|. The caller checks the eigenpairs of its own problem afterwards.

use crate::error::{Error, Result};
use crate::rng::Xoshiro256;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use nalgebra::DMatrix;
use num_complex::Complex64;

type C = Complex64;

/// The scalar of the Krylov vectors: `f64` for a real operator, `Complex64` otherwise.
pub trait Field:
    faer::traits::ComplexField
    + Copy
    + Send
    + Sync
    + std::fmt::Debug
    + Default
    + PartialEq
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Mul<f64, Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::AddAssign
    + 'static
{
    /// True for `f64`.
    const REAL: bool;
    /// The value as a complex number.
    fn to_c(self) -> C;
    /// From a complex number (for `f64` its real part, the imaginary part being zero).
    fn from_c(c: C) -> Self;
    /// A standard normal sample (both parts for a complex number).
    fn random(rng: &mut Xoshiro256) -> Self;
    /// |x|².
    fn abs2(self) -> f64;
    /// x = V y for a complex y (the Ritz vector of a Rayleigh-quotient eigenvector).
    fn combine(v: MatRef<'_, Self>, y: &[C]) -> Vec<C>;
}

impl Field for f64 {
    const REAL: bool = true;
    fn to_c(self) -> C {
        C::new(self, 0.0)
    }
    fn from_c(c: C) -> Self {
        c.re
    }
    fn random(rng: &mut Xoshiro256) -> Self {
        rng.normal()
    }
    fn abs2(self) -> f64 {
        self * self
    }
    fn combine(v: MatRef<'_, f64>, y: &[C]) -> Vec<C> {
        let (n, k) = (v.nrows(), v.ncols());
        let yy = Mat::<f64>::from_fn(k, 2, |i, j| if j == 0 { y[i].re } else { y[i].im });
        let mut x = Mat::<f64>::zeros(n, 2);
        matmul(x.as_mut(), Accum::Replace, v, yy.as_ref(), 1.0, Par::Seq);
        (0..n).map(|i| C::new(x[(i, 0)], x[(i, 1)])).collect()
    }
}

impl Field for C {
    const REAL: bool = false;
    fn to_c(self) -> C {
        self
    }
    fn from_c(c: C) -> Self {
        c
    }
    fn random(rng: &mut Xoshiro256) -> Self {
        C::new(rng.normal(), rng.normal())
    }
    fn abs2(self) -> f64 {
        self.norm_sqr()
    }
    fn combine(v: MatRef<'_, C>, y: &[C]) -> Vec<C> {
        let n = v.nrows();
        let mut x = vec![C::new(0.0, 0.0); n];
        let yy = MatRef::from_column_major_slice(y, y.len(), 1);
        matmul(
            MatMut::from_column_major_slice_mut(&mut x, n, 1),
            Accum::Replace,
            v,
            yy,
            C::new(1.0, 0.0),
            Par::Seq,
        );
        x
    }
}

/// The operator S of the iteration: `apply(x, y)` sets y = S x (and may fail).
pub type ApplyOp<'a, T> = dyn FnMut(&[T], &mut [T]) -> Result<()> + 'a;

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

/// Bytes the basis of `n`-vectors with options `o` needs (for the size guard): complex
/// vectors, the larger case (real vectors need half).
pub fn basis_bytes(n: usize, o: &KrylovOptions) -> u64 {
    (n as u64) * (o.basis as u64 + 1) * 16 * 2
}

fn norm<T: Field>(a: &[T]) -> f64 {
    a.iter().map(|x| x.abs2()).sum::<f64>().sqrt()
}

fn col<T: Field>(v: &Mat<T>, j: usize) -> &[T] {
    v.col(j).try_as_col_major().expect("contiguous").as_slice()
}

/// One classical Gram–Schmidt pass of `w` against the (orthonormal) columns of `v`:
/// c = Vᴴ w, w ← w − V c, with c added to `coef`.
fn cgs_pass<T: Field>(v: MatRef<'_, T>, w: &mut [T], coef: &mut [T], scratch: &mut [T]) {
    let (n, k) = (v.nrows(), v.ncols());
    let one = T::from_c(C::new(1.0, 0.0));
    matmul(
        MatMut::from_column_major_slice_mut(&mut scratch[..k], k, 1),
        Accum::Replace,
        v.adjoint(),
        MatRef::from_column_major_slice(w, n, 1),
        one,
        Par::Seq,
    );
    matmul(
        MatMut::from_column_major_slice_mut(w, n, 1),
        Accum::Add,
        v,
        MatRef::from_column_major_slice(&scratch[..k], k, 1),
        T::from_c(C::new(-1.0, 0.0)),
        Par::Seq,
    );
    for (c, s) in coef.iter_mut().zip(&scratch[..k]) {
        *c += *s;
    }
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

/// Schur form of `h` with the diagonal sorted by decreasing |θ|: (T, U), h = U T Uᴴ. A real
/// `h` (`real`: its imaginary parts are zero) goes through the real Schur form, a few times
/// cheaper than the complex one, whose 2×2 blocks are then triangularised by one unitary
/// rotation each ([`real_to_complex_schur`]).
fn sorted_schur(h: DMatrix<C>, real: bool) -> Result<(DMatrix<C>, DMatrix<C>)> {
    let m = h.nrows();
    let failed = || {
        Error::numerical(
            "Krylov–Schur",
            "the Schur form of the Rayleigh quotient did not converge",
        )
    };
    let (mut u, mut t) = if real {
        let hr = h.map(|c| c.re);
        let (q, tr) = nalgebra::linalg::Schur::try_new(hr, 1e-15, 10_000)
            .ok_or_else(failed)?
            .unpack();
        real_to_complex_schur(q.map(|v| C::new(v, 0.0)), tr.map(|v| C::new(v, 0.0)))
    } else {
        nalgebra::linalg::Schur::try_new(h, 1e-15, 10_000)
            .ok_or_else(failed)?
            .unpack()
    };
    for i in 0..m {
        for j in 0..i {
            t[(i, j)] = C::new(0.0, 0.0);
        }
    }
    // selection sort by swaps of neighbours: O(m³) on a matrix of a few dozen
    for pos in 0..m {
        let best = (pos..m)
            .max_by(|&a, &b| t[(a, a)].norm_sqr().total_cmp(&t[(b, b)].norm_sqr()))
            .expect("non-empty range");
        for k in (pos..best).rev() {
            swap_schur(&mut t, &mut u, k);
        }
    }
    Ok((t, u))
}

/// Complex Schur form (U, T) from a real one (Q, quasi-triangular T_r) given as complex
/// matrices: each 2×2 diagonal block (bottom to top) is made upper triangular by the unitary
/// rotation G whose first column is the block's eigenvector for one of its eigenvalues μ,
/// T ← G T Gᴴ on the two rows and columns, U ← U Gᴴ (the method of Golub & Van Loan §7.4; as
/// scipy's rsf2csf).
fn real_to_complex_schur(mut u: DMatrix<C>, mut t: DMatrix<C>) -> (DMatrix<C>, DMatrix<C>) {
    let n = t.nrows();
    for k in (1..n).rev() {
        let sub = t[(k, k - 1)];
        if sub.norm() <= f64::EPSILON * (t[(k - 1, k - 1)].norm() + t[(k, k)].norm()) {
            t[(k, k - 1)] = C::new(0.0, 0.0);
            continue;
        }
        // eigenvalues of [[a, b], [c, d]]: (a + d)/2 ± √(((a − d)/2)² + bc)
        let (a, b, d) = (t[(k - 1, k - 1)], t[(k - 1, k)], t[(k, k)]);
        let half = (a - d) / 2.0;
        let mu = (a + d) / 2.0 + (half * half + b * sub).sqrt();
        let x = mu - d;
        let r = (x.norm_sqr() + sub.norm_sqr()).sqrt();
        let (c, s) = (x / r, sub / r);
        // G = [[c̄, s̄], [−s, c]] is unitary; rows k−1, k of T ← G·rows
        for j in k - 1..n {
            let (p, q) = (t[(k - 1, j)], t[(k, j)]);
            t[(k - 1, j)] = c.conj() * p + s.conj() * q;
            t[(k, j)] = -s * p + c * q;
        }
        // columns k−1, k of T (rows 0..=k) and of U ← ·Gᴴ
        let rot = |m: &mut DMatrix<C>, rows: usize| {
            for i in 0..rows {
                let (p, q) = (m[(i, k - 1)], m[(i, k)]);
                m[(i, k - 1)] = p * c + q * s;
                m[(i, k)] = -p * s.conj() + q * c.conj();
            }
        };
        rot(&mut t, k + 1);
        rot(&mut u, n);
        t[(k, k - 1)] = C::new(0.0, 0.0);
    }
    (u, t)
}

/// 1e-15 of the largest |t_ij|: the smallest difference of diagonal entries
/// [`triangular_eigenvector`] divides by.
fn perturbation(t: &DMatrix<C>) -> f64 {
    1e-15
        * t.iter()
            .map(|v| v.norm_sqr())
            .fold(0.0, f64::max)
            .sqrt()
            .max(f64::MIN_POSITIVE)
}

/// Unit eigenvector of the upper triangular `t` for its diagonal entry `k` (back substitution;
/// near-equal diagonal entries are kept apart by `small`, as LAPACK ztrevc does).
fn triangular_eigenvector(t: &DMatrix<C>, k: usize, small: f64) -> Vec<C> {
    let m = t.nrows();
    let lam = t[(k, k)];
    let mut y = vec![C::new(0.0, 0.0); m];
    y[k] = C::new(1.0, 0.0);
    for i in (0..k).rev() {
        let s: C = (i + 1..=k).map(|j| t[(i, j)] * y[j]).sum();
        let mut d = t[(i, i)] - lam;
        if d.norm_sqr() < small * small {
            d = C::new(small, 0.0);
        }
        y[i] = -s / d;
    }
    let nrm = norm(&y);
    y.iter_mut().for_each(|v| *v /= nrm);
    y
}

/// Set column `col` of `v` to a random unit vector orthogonal to columns 0..col.
fn fresh_direction<T: Field>(v: &mut Mat<T>, col_at: usize, rng: &mut Xoshiro256) {
    let n = v.nrows();
    let mut w: Vec<T> = (0..n).map(|_| T::random(rng)).collect();
    let mut coef = vec![T::from_c(C::new(0.0, 0.0)); col_at.max(1)];
    let mut scratch = coef.clone();
    if col_at > 0 {
        for _pass in 0..2 {
            cgs_pass(v.as_ref().subcols(0, col_at), &mut w, &mut coef, &mut scratch);
        }
    }
    let nb = norm(&w);
    for (i, wi) in w.iter().enumerate() {
        v[(i, col_at)] = T::from_c(wi.to_c() / nb);
    }
}

/// True when the converged values equal those of the previous convergence as a set (each
/// matched to a distinct one within 1e-8 relative: conjugates of equal modulus may swap
/// places in the sorted Schur form); records them otherwise.
fn verified(previous: &mut Option<Vec<C>>, pairs: &[(C, Vec<C>, f64)]) -> bool {
    let now: Vec<C> = pairs.iter().map(|p| p.0).collect();
    let same = previous.as_ref().is_some_and(|prev| {
        let mut used = vec![false; prev.len()];
        prev.len() == now.len()
            && now.iter().all(|b| {
                let hit = (0..prev.len())
                    .find(|&k| !used[k] && (prev[k] - b).norm() <= 1e-8 * prev[k].norm().max(b.norm()));
                hit.map(|k| used[k] = true).is_some()
            })
    });
    *previous = Some(now);
    same
}

/// Converged restarts in a row whose values do not reproduce the previous ones, after which
/// the real iteration gives up (the caller then uses complex vectors). A real restart forms
/// Wᵀ H W anew, so a nearly double eigenvalue is re-computed each time and its two copies can
/// move by ~√(rounding) (seen: 3e-7 on the fixed-interface modes of a Craig–Bampton reduction);
/// the complex restart keeps the converged Schur block, and with it the values, exactly.
const REAL_UNVERIFIED_LIMIT: usize = 3;

/// Singular values below this (the columns of [Re U_p, Im U_p] have norms ~1) belong to
/// directions the two spans share: rank(span(U_p) + span(Ū_p)) is the count above it. The
/// shared directions' singular values are rounding (≤ 1e-13 measured); a conjugate missing
/// from U_p gives one of order the angle between the pair's vectors, far above.
const REAL_RANK_TOL: f64 = 1e-8;

/// Orthonormal basis W (m×r) of the invariant subspace to keep at a restart: the leading `p`
/// Schur vectors of `u` for complex vectors; for real vectors a real basis of
/// span(Re U_p, Im U_p), r ≥ p (r > p where the cut splits a conjugate pair).
fn restart_basis<T: Field>(u: &DMatrix<C>, p: usize) -> DMatrix<C> {
    let m = u.nrows();
    if !T::REAL {
        return u.columns(0, p).into_owned();
    }
    let ri = DMatrix::<f64>::from_fn(
        m,
        2 * p,
        |i, j| if j < p { u[(i, j)].re } else { u[(i, j - p)].im },
    );
    let svd = ri.svd(true, false);
    let uu = svd.u.expect("left singular vectors requested");
    let smax = svd.singular_values.max();
    let mut keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] > REAL_RANK_TOL * smax)
        .collect();
    keep.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    DMatrix::<C>::from_fn(m, keep.len(), |i, j| C::new(uu[(i, keep[j])], 0.0))
}

/// The `o.n_wanted` eigenvalues of largest modulus of the operator `apply` on vectors of
/// length `n` (`apply(x, y)` sets y = S x and may fail), from the start vector `start`.
/// Real vectors (`T = f64`) for a real operator: the eigenvalues come in conjugate pairs and
/// the returned vectors are complex either way. The real iteration fails (rather than return
/// values that move between restarts) where a nearly double eigenvalue does not settle in real
/// arithmetic (converged values that move by more than 1e-8 over 4 restarts in a row); run the
/// complex one then.
pub fn largest_eigenpairs<T: Field>(
    n: usize,
    apply: &mut ApplyOp<'_, T>,
    start: Vec<T>,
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
    let zero = T::from_c(C::new(0.0, 0.0));
    let mut v = Mat::<T>::zeros(n, m + 1);
    let mut h = DMatrix::<C>::zeros(m + 1, m);
    let s0 = norm(&start);
    if start.len() != n || !(s0 > 0.0 && s0.is_finite()) {
        return Err(Error::invalid(
            "Krylov–Schur",
            "start vector must be finite, non-zero and of the operator's size",
        ));
    }
    for (i, s) in start.iter().enumerate() {
        v[(i, 0)] = T::from_c(s.to_c() / s0);
    }
    let mut p = 0usize; // columns of V that are set, besides column p (the residual direction)
    let mut w = vec![zero; n];
    let mut rng = Xoshiro256::seed_from_u64(0x5eed);
    let mut previous: Option<Vec<C>> = None;
    let mut unverified = 0usize;
    let mut coef = vec![zero; m];
    let mut scratch = vec![zero; m];
    let mut vp = Mat::<T>::zeros(n, m);
    for _cycle in 0..=o.max_restarts {
        // Arnoldi from column p to m − 1
        for j in p..m {
            apply(col(&v, j), &mut w)?;
            coef[..=j].iter_mut().for_each(|c| *c = zero);
            for _pass in 0..2 {
                cgs_pass(
                    v.as_ref().subcols(0, j + 1),
                    &mut w,
                    &mut coef[..=j],
                    &mut scratch,
                );
            }
            let beta = norm(&w);
            for i in 0..=j {
                h[(i, j)] = coef[i].to_c();
            }
            h[(j + 1, j)] = C::new(beta, 0.0);
            let scale = coef[..=j].iter().map(|c| c.to_c().norm()).fold(beta, f64::max);
            if beta <= 1e-14 * scale {
                // invariant subspace: continue with a fresh direction orthogonal to V
                h[(j + 1, j)] = C::new(0.0, 0.0);
                fresh_direction(&mut v, j + 1, &mut rng);
            } else {
                for (i, wi) in w.iter().enumerate() {
                    v[(i, j + 1)] = T::from_c(wi.to_c() / beta);
                }
            }
        }
        // Rayleigh quotient and its sorted Schur form
        let hm = h.view((0, 0), (m, m)).into_owned();
        let b: Vec<C> = (0..m).map(|j| h[(m, j)]).collect();
        let (t, u) = sorted_schur(hm.clone(), T::REAL)?;
        // residuals of the wanted Ritz pairs
        let mut pairs = Vec::with_capacity(nev);
        let mut all_converged = true;
        let small = perturbation(&t);
        for k in 0..nev {
            let yt = triangular_eigenvector(&t, k, small);
            let y: Vec<C> = (0..m).map(|i| (0..=k).map(|l| u[(i, l)] * yt[l]).sum()).collect();
            let theta = t[(k, k)];
            let res = b.iter().zip(&y).map(|(bi, yi)| bi * yi).sum::<C>().norm()
                / theta.norm().max(f64::MIN_POSITIVE);
            if res.is_nan() || res > o.tol {
                all_converged = false;
                break;
            }
            pairs.push((theta, y, res));
        }
        let same = all_converged && verified(&mut previous, &pairs);
        unverified = if all_converged && !same { unverified + 1 } else { 0 };
        if T::REAL && unverified > REAL_UNVERIFIED_LIMIT {
            return Err(Error::numerical(
                "Krylov–Schur",
                format!(
                    "the {nev} converged eigenvalues moved by more than 1e-8 between {} restarts in \
                     real arithmetic (a nearly double eigenvalue re-formed at every restart): use \
                     complex vectors",
                    REAL_UNVERIFIED_LIMIT + 1
                ),
            ));
        }
        if same {
            return Ok(pairs
                .into_iter()
                .map(|(value, y, res)| {
                    let mut x = T::combine(v.as_ref().subcols(0, m), &y);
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
        // restart: keep the leading p Schur vectors (a conjugate pair whole, for real vectors);
        // after a first convergence keep exactly the nev converged ones and continue from a
        // random direction, so that a second copy of a multiple eigenvalue (which a single
        // Krylov sequence cannot see) shows up
        let lock = all_converged;
        let mut keep = if lock {
            nev
        } else {
            (nev + (m - nev) / 2).min(m - 1)
        };
        let wb = loop {
            let wb = restart_basis::<T>(&u, keep);
            if wb.ncols() < m || keep <= 1 {
                break wb;
            }
            keep -= 1;
        };
        let r = wb.ncols().min(m - 1);
        let wt = Mat::<T>::from_fn(m, r, |i, j| T::from_c(wb[(i, j)]));
        matmul(
            vp.as_mut().subcols_mut(0, r),
            Accum::Replace,
            v.as_ref().subcols(0, m),
            wt.as_ref(),
            T::from_c(C::new(1.0, 0.0)),
            Par::Seq,
        );
        for i in 0..n {
            let last = v[(i, m)];
            for l in 0..r {
                v[(i, l)] = vp[(i, l)];
            }
            v[(i, r)] = last;
        }
        let wr = wb.columns(0, r);
        let hp = wr.adjoint() * &hm * wr;
        h.fill(C::new(0.0, 0.0));
        for i in 0..r {
            for j in 0..r {
                h[(i, j)] = T::from_c(hp[(i, j)]).to_c();
            }
        }
        if lock {
            fresh_direction(&mut v, r, &mut rng);
        } else {
            for j in 0..r {
                h[(r, j)] = T::from_c((0..m).map(|c| b[c] * wr[(c, j)]).sum()).to_c();
            }
        }
        p = r;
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
        let (t, u) = sorted_schur(h.clone(), false).unwrap();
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

    /// The real path (real Schur form, then its 2×2 blocks rotated): a similarity, triangular
    /// and sorted, on a real matrix with complex eigenvalues (rounding: 1e-13).
    #[test]
    fn real_sorted_schur_is_a_similarity() {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(5);
        let m = 14;
        let h = DMatrix::<C>::from_fn(m, m, |_, _| C::new(rng.normal(), 0.0));
        let (t, u) = sorted_schur(h.clone(), true).unwrap();
        let back = &u * &t * u.adjoint();
        assert!((back - &h).norm() < 1e-13 * h.norm());
        assert!((u.adjoint() * &u - DMatrix::<C>::identity(m, m)).norm() < 1e-13);
        assert!(
            (0..m).any(|i| t[(i, i)].im.abs() > 0.1),
            "test needs complex eigenvalues"
        );
        for i in 1..m {
            assert!(t[(i, i)].norm() <= t[(i - 1, i - 1)].norm() * (1.0 + 1e-12));
            for j in 0..i {
                assert!(t[(i, j)].norm() < 1e-13);
            }
        }
        let (tc, _) = sorted_schur(h.clone(), false).unwrap();
        let mut b: Vec<C> = (0..m).map(|i| tc[(i, i)]).collect();
        for x in (0..m).map(|i| t[(i, i)]) {
            let k = (0..b.len())
                .min_by(|&i, &j| (b[i] - x).norm().total_cmp(&(b[j] - x).norm()))
                .unwrap();
            assert!((b[k] - x).norm() < 1e-12 * h.norm(), "{x} vs {}", b[k]);
            b.swap_remove(k);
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

    /// A real block-diagonal operator: 2×2 blocks [a b; −b a] (eigenvalues a ± ib, a double
    /// pair among them) and real 1×1 entries. The real iteration finds the 11 largest to
    /// 1e-12, each with a Ritz vector of residual ≤ 1e-10 for S.
    #[test]
    fn real_operator_finds_conjugate_pairs() {
        let nb = 150;
        let blocks: Vec<(f64, f64)> = (0..nb)
            .map(|i| match i {
                3 | 90 => (0.5, 4.0),
                _ => (1.0 / (1.0 + i as f64), 0.7 / (1.0 + i as f64)),
            })
            .collect();
        let n = 2 * nb + 7;
        let reals: Vec<f64> = (0..7).map(|k| 0.9 - 0.1 * k as f64).collect();
        let mut apply = |x: &[f64], y: &mut [f64]| -> Result<()> {
            for (k, &(a, b)) in blocks.iter().enumerate() {
                y[2 * k] = a * x[2 * k] + b * x[2 * k + 1];
                y[2 * k + 1] = -b * x[2 * k] + a * x[2 * k + 1];
            }
            for k in 0..7 {
                y[2 * nb + k] = reals[k] * x[2 * nb + k];
            }
            Ok(())
        };
        let start: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64 * 0.37).sin()).collect();
        // 11: the 11th largest |θ| completes the pair 0.5 ± 0.35i
        let pairs = largest_eigenpairs(n, &mut apply, start, &KrylovOptions::new(11)).unwrap();
        let mut want: Vec<C> = blocks
            .iter()
            .flat_map(|&(a, b)| [C::new(a, b), C::new(a, -b)])
            .chain(reals.iter().map(|&r| C::new(r, 0.0)))
            .collect();
        want.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        want.truncate(11);
        assert_eq!(pairs.len(), 11);
        for p in &pairs {
            let k = (0..want.len())
                .min_by(|&i, &j| (want[i] - p.value).norm().total_cmp(&(want[j] - p.value).norm()))
                .unwrap();
            assert!(
                (want[k] - p.value).norm() < 1e-12 * want[k].norm(),
                "{} vs {}",
                p.value,
                want[k]
            );
            want.swap_remove(k);
            // the Ritz vector is an eigenvector: ‖S x − θ x‖ ≤ 1e-10
            let xr: Vec<f64> = p.vector.iter().map(|c| c.re).collect();
            let xi: Vec<f64> = p.vector.iter().map(|c| c.im).collect();
            let (mut yr, mut yi) = (vec![0.0; n], vec![0.0; n]);
            apply(&xr, &mut yr).unwrap();
            apply(&xi, &mut yi).unwrap();
            let res: f64 = (0..n)
                .map(|i| (C::new(yr[i], yi[i]) - p.value * p.vector[i]).norm_sqr())
                .sum::<f64>()
                .sqrt();
            assert!(res < 1e-10, "residual {res}");
        }
    }
}
