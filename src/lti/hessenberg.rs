//! Orthogonal reduction to upper Hessenberg form, A = Q H Qᵀ, by Householder reflections
//! (Golub & Van Loan, *Matrix Computations*, Alg. 7.4.2), with Q accumulated explicitly.
//!
//! Written here rather than taken from faer because the frequency-response solver needs Q as a
//! plain matrix to transform B and C, and H in a dense row-major array for its O(n²) sweeps.

use faer::Mat;

/// Result of [`hessenberg`]: `a = q · h · qᵀ`, `h` upper Hessenberg, `q` orthogonal.
#[derive(Debug, Clone)]
pub struct Hessenberg {
    /// Upper Hessenberg factor (entries below the first subdiagonal are exactly zero).
    pub h: Mat<f64>,
    /// Orthogonal factor.
    pub q: Mat<f64>,
}

/// Reduce the square matrix `a` to Hessenberg form.
pub fn hessenberg(a: &Mat<f64>) -> Hessenberg {
    let n = a.nrows();
    let mut h = a.clone();
    let mut q = Mat::<f64>::identity(n, n);
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 0..n.saturating_sub(2) {
        // Householder vector for h[k+1.., k]
        let mut alpha = 0.0;
        for i in (k + 1)..n {
            alpha += h[(i, k)] * h[(i, k)];
        }
        let alpha = alpha.sqrt();
        if alpha == 0.0 {
            continue;
        }
        let x0 = h[(k + 1, k)];
        let sign = if x0 >= 0.0 { 1.0 } else { -1.0 };
        v[k + 1] = x0 + sign * alpha;
        for i in (k + 2)..n {
            v[i] = h[(i, k)];
        }
        let vnorm2: f64 = ((k + 1)..n).map(|i| v[i] * v[i]).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        let beta = 2.0 / vnorm2;
        let vk = &v[(k + 1)..n];
        // h = P h : rows k+1.., all columns from k (column by column: faer is column-major)
        for j in k..n {
            let col = &mut h.col_as_slice_mut(j)[(k + 1)..n];
            let s = beta * col.iter().zip(vk).map(|(x, y)| x * y).sum::<f64>();
            for (x, y) in col.iter_mut().zip(vk) {
                *x -= s * y;
            }
        }
        // h = h P and q = q P : w = M v over the columns k+1.., then M −= β w vᵀ column-wise
        for m in [&mut h, &mut q] {
            w.iter_mut().for_each(|x| *x = 0.0);
            for (j, &vj) in ((k + 1)..n).zip(vk) {
                for (wi, x) in w.iter_mut().zip(m.col_as_slice(j)) {
                    *wi += x * vj;
                }
            }
            for (j, &vj) in ((k + 1)..n).zip(vk) {
                let f = beta * vj;
                for (x, wi) in m.col_as_slice_mut(j).iter_mut().zip(&w) {
                    *x -= f * wi;
                }
            }
        }
        h[(k + 1, k)] = -sign * alpha;
        for i in (k + 2)..n {
            h[(i, k)] = 0.0;
        }
    }
    Hessenberg { h, q }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_and_is_orthogonal() {
        let n = 9;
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
