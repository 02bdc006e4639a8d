//! Dense factorisations with the parallelism passed explicitly.
//!
//! faer's high-level methods (`Mat::eigen`, `Mat::partial_piv_lu`, …) read faer's
//! process-global parallelism setting. The library never changes that setting (it belongs to
//! the program); the speed sweeps, which already run their speeds in parallel on rayon, call
//! these functions with [`Par::Seq`] for the per-speed work instead.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::{evd, lu};
use faer::{Mat, MatRef, Par};
use num_complex::Complex64;

/// Solve `A X = B` by LU with partial pivoting (`A` square, real or complex). No check of the
/// result: a singular `A` gives non-finite entries, which the callers test for.
pub fn lu_solve<T: faer::traits::ComplexField>(a: MatRef<'_, T>, b: MatRef<'_, T>, par: Par) -> Mat<T> {
    let n = a.nrows();
    assert!(a.ncols() == n && b.nrows() == n, "lu_solve: shapes");
    let mut lu_mat = a.to_owned();
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let mut x = b.to_owned();
    let scratch =
        lu::partial_pivoting::factor::lu_in_place_scratch::<usize, T>(n, n, par, Default::default()).or(
            lu::partial_pivoting::solve::solve_in_place_scratch::<usize, T>(n, b.ncols(), par),
        );
    let mut buf = MemBuffer::new(scratch);
    let stack = MemStack::new(&mut buf);
    let (_, p) = lu::partial_pivoting::factor::lu_in_place(
        lu_mat.as_mut(),
        &mut perm,
        &mut perm_inv,
        par,
        stack,
        Default::default(),
    );
    // The packed factor holds L (unit lower, below the diagonal) and U (upper): the triangular
    // solves read only their own triangle.
    lu::partial_pivoting::solve::solve_in_place(lu_mat.as_ref(), lu_mat.as_ref(), p, x.as_mut(), par, stack);
    x
}

fn evd_scratch(n: usize, vectors: bool, par: Par) -> MemBuffer {
    let want = if vectors {
        evd::ComputeEigenvectors::Yes
    } else {
        evd::ComputeEigenvectors::No
    };
    MemBuffer::new(evd::evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::No,
        want,
        par,
        Default::default(),
    ))
}

/// Eigenvalues of a real square matrix.
pub fn eigenvalues_real(a: MatRef<'_, f64>, par: Par) -> Result<Vec<Complex64>, evd::EvdError> {
    let n = a.nrows();
    let (mut s_re, mut s_im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
    let mut buf = evd_scratch(n, false, par);
    evd::evd_real(
        a,
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )?;
    Ok((0..n).map(|k| Complex64::new(s_re[k], s_im[k])).collect())
}

/// Eigenvalues and right eigenvectors of a real square matrix in faer's packed real form: for
/// a real eigenvalue λ_j, column j of the matrix is its eigenvector; for a complex pair
/// (λ_j = a + ib, λ_{j+1} = a − ib, b ≠ 0), columns j and j + 1 hold u and w with eigenvectors
/// u ± i w. No conversion to complex storage (half the memory traffic of [`eigen_real`]).
pub fn eigen_real_packed(a: MatRef<'_, f64>, par: Par) -> Result<(Vec<Complex64>, Mat<f64>), evd::EvdError> {
    let n = a.nrows();
    let (mut s_re, mut s_im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
    let mut u_real = Mat::<f64>::zeros(n, n);
    let mut buf = evd_scratch(n, true, par);
    evd::evd_real(
        a,
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        Some(u_real.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )?;
    let mut s = vec![Complex64::new(0.0, 0.0); n];
    let mut j = 0;
    while j < n {
        if s_im[j] == 0.0 || j + 1 == n {
            s[j] = Complex64::new(s_re[j], s_im[j]);
            j += 1;
        } else {
            s[j] = Complex64::new(s_re[j], s_im[j]);
            s[j + 1] = Complex64::new(s_re[j], -s_im[j]);
            j += 2;
        }
    }
    Ok((s, u_real))
}

/// Eigenvalues and right eigenvectors (columns) of a real square matrix, as faer's
/// `Mat::eigen` returns them (a complex pair as u ± i v, the `+` first).
pub fn eigen_real(a: MatRef<'_, f64>, par: Par) -> Result<(Vec<Complex64>, Mat<Complex64>), evd::EvdError> {
    let n = a.nrows();
    let (s, u_real) = eigen_real_packed(a, par)?;
    let mut u = Mat::<Complex64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if s[j].im == 0.0 || j + 1 == n {
            for i in 0..n {
                u[(i, j)] = Complex64::new(u_real[(i, j)], 0.0);
            }
            j += 1;
        } else {
            for i in 0..n {
                u[(i, j)] = Complex64::new(u_real[(i, j)], u_real[(i, j + 1)]);
                u[(i, j + 1)] = Complex64::new(u_real[(i, j)], -u_real[(i, j + 1)]);
            }
            j += 2;
        }
    }
    Ok((s, u))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;

    /// The explicit-parallelism paths give what faer's global-parallelism methods give, bit for
    /// bit, sequential and parallel.
    #[test]
    fn same_as_faer_high_level() {
        let n = 37;
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
        });
        let b = Mat::<f64>::from_fn(n, 3, |i, j| (i + 2 * j) as f64);
        let want = a.partial_piv_lu().solve(&b);
        for par in [Par::Seq, Par::rayon(2)] {
            let x = lu_solve(a.as_ref(), b.as_ref(), par);
            assert_eq!(x, want);
        }
        let e = a.eigen().unwrap();
        let (s, u) = eigen_real(a.as_ref(), Par::Seq).unwrap();
        for k in 0..n {
            assert_eq!(s[k], e.S()[k]);
            for i in 0..n {
                assert_eq!(u[(i, k)], e.U()[(i, k)]);
            }
        }
        let ev = eigenvalues_real(a.as_ref(), Par::Seq).unwrap();
        assert_eq!(ev, a.eigenvalues().unwrap());
    }
}
