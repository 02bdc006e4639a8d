//! Orthogonal reduction to upper Hessenberg form, A = Q H Qᵀ, by Householder reflections
//! (Golub & Van Loan, *Matrix Computations*, Alg. 7.4.2): faer's blocked reduction
//! (`faer::linalg::evd::hessenberg::hessenberg_in_place`, the first stage of its
//! eigensolver), then Q formed explicitly from the block Householder sequence, because the
//! frequency-response solver transforms B and C by it and sweeps H row by row.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::{evd, householder, qr};
use faer::{Conj, Mat, Par};

/// Result of [`hessenberg`]: `a = q · h · qᵀ`, `h` upper Hessenberg, `q` orthogonal.
#[derive(Debug, Clone)]
pub struct Hessenberg {
    /// Upper Hessenberg factor (entries below the first subdiagonal are exactly zero).
    pub h: Mat<f64>,
    /// Orthogonal factor.
    pub q: Mat<f64>,
}

/// Reduce the square matrix `a` to Hessenberg form (faer's global parallelism).
pub fn hessenberg(a: &Mat<f64>) -> Hessenberg {
    hessenberg_par(a, faer::get_global_parallelism())
}

/// [`hessenberg`] with the parallelism passed explicitly.
pub fn hessenberg_par(a: &Mat<f64>, par: Par) -> Hessenberg {
    let n = a.nrows();
    let mut h = a.clone();
    let mut q = Mat::<f64>::identity(n, n);
    if n < 3 {
        return Hessenberg { h, q };
    }
    let bs = qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut hh = Mat::<f64>::zeros(bs, n - 1);
    let req = StackReq::any_of(&[
        evd::hessenberg::hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default()),
        householder::apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(n - 1, bs, n - 1),
    ]);
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    evd::hessenberg::hessenberg_in_place(h.as_mut(), hh.as_mut(), par, stack, Default::default());
    householder::apply_block_householder_sequence_on_the_right_in_place_with_conj(
        h.as_ref().submatrix(1, 0, n - 1, n - 1),
        hh.as_ref(),
        Conj::No,
        q.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
        par,
        stack,
    );
    // Below the subdiagonal h holds the Householder vectors: zero them.
    for j in 0..n {
        for i in (j + 2)..n {
            h[(i, j)] = 0.0;
        }
    }
    Hessenberg { h, q }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_and_is_orthogonal() {
        for n in [1, 2, 3, 9, 70] {
            reconstructs(n);
        }
    }

    fn reconstructs(n: usize) {
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 4.0 + if i == j { 2.5 } else { 0.0 }
        });
        let hs = hessenberg(&a);
        let rec = &hs.q * &hs.h * hs.q.transpose();
        let qtq = hs.q.transpose() * &hs.q;
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (rec[(i, j)] - a[(i, j)]).abs() < 1e-12,
                    "reconstruction ({i},{j})"
                );
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((qtq[(i, j)] - id).abs() < 1e-13, "orthogonality ({i},{j})");
                if i > j + 1 {
                    assert_eq!(hs.h[(i, j)], 0.0);
                }
            }
        }
    }
}
