//! Real Schur form `A = Z T Zᵀ` (T quasi-upper triangular, Z orthogonal) and its reordering.
//!
//! The decomposition itself is nalgebra's Francis double-shift QR (`nalgebra::linalg::Schur`,
//! in the tree through diffsol; faer keeps its real Schur routine private). Written here:
//!
//! - the block structure of T (1×1 real eigenvalues, 2×2 complex pairs);
//! - the exchange of two adjacent diagonal blocks (LAPACK `dlaexc`, Bai & Demmel 1993): solve
//!   the small Sylvester equation `T₁₁ X − X T₂₂ = T₁₂`, take the orthogonal factor Q of
//!   `[−X; I]`, apply `Qᵀ T Q` and `Z Q`; the new lower-left block is ~ε‖T‖ and set to zero;
//! - [`RealSchur::reorder`]: move the blocks whose eigenvalues satisfy a predicate to the top
//!   by successive adjacent exchanges (LAPACK `dtrsen`), so that the first k columns of Z span
//!   the corresponding invariant subspace (the Schur-vector method of Laub 1979 for the CARE);
//! - [`solve_quasi_triangular_lyapunov`]: `Tᵀ Y + Y T = C` block by block (Bartels & Stewart
//!   1972), the core of the Schur Lyapunov solver.

use faer::Mat;
use num_complex::Complex64;

/// `a = z · t · zᵀ` with `t` quasi-upper triangular (standardised: every 2×2 diagonal block
/// holds a complex-conjugate pair) and `z` orthogonal.
#[derive(Debug, Clone)]
pub struct RealSchur {
    /// Quasi-upper-triangular factor (exact zeros below the subdiagonal and between blocks).
    pub t: Mat<f64>,
    /// Orthogonal Schur vectors.
    pub z: Mat<f64>,
    /// Sizes (1 or 2) of the diagonal blocks of `t`, top to bottom.
    pub blocks: Vec<usize>,
}

/// Real Schur decomposition of the square matrix `a`; `None` when the QR iteration does not
/// converge (in 100 sweeps per eigenvalue) or `a` holds a non-finite entry.
pub fn real_schur(a: &Mat<f64>) -> Option<RealSchur> {
    let n = a.nrows();
    if (0..n).any(|j| (0..n).any(|i| !a[(i, j)].is_finite())) {
        return None;
    }
    if n == 0 {
        return Some(RealSchur {
            t: Mat::zeros(0, 0),
            z: Mat::zeros(0, 0),
            blocks: Vec::new(),
        });
    }
    let m = nalgebra::DMatrix::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let (q, t) = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 100 * n.max(10))?.unpack();
    let mut t = Mat::from_fn(n, n, |i, j| if i > j + 1 { 0.0 } else { t[(i, j)] });
    let z = Mat::from_fn(n, n, |i, j| q[(i, j)]);
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            blocks.push(2);
            if i + 2 < n {
                t[(i + 2, i + 1)] = 0.0;
            }
            i += 2;
        } else {
            blocks.push(1);
            i += 1;
        }
    }
    if t.norm_max().is_finite() && z.norm_max().is_finite() {
        Some(RealSchur { t, z, blocks })
    } else {
        None
    }
}

impl RealSchur {
    /// Eigenvalue(s) of the diagonal block at row `start` of size `size` (a 2×2 block gives its
    /// conjugate pair, positive imaginary part first).
    fn block_eigenvalues(&self, start: usize, size: usize) -> Vec<Complex64> {
        let t = &self.t;
        if size == 1 {
            return vec![Complex64::new(t[(start, start)], 0.0)];
        }
        let (a, b, c, d) = (
            t[(start, start)],
            t[(start, start + 1)],
            t[(start + 1, start)],
            t[(start + 1, start + 1)],
        );
        let re = 0.5 * (a + d);
        let disc = 0.25 * (a - d) * (a - d) + b * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            vec![Complex64::new(re + s, 0.0), Complex64::new(re - s, 0.0)]
        } else {
            let im = (-disc).sqrt();
            vec![Complex64::new(re, im), Complex64::new(re, -im)]
        }
    }

    /// All eigenvalues, in the order of the diagonal blocks.
    pub fn eigenvalues(&self) -> Vec<Complex64> {
        let mut out = Vec::with_capacity(self.t.nrows());
        let mut start = 0;
        for &s in &self.blocks {
            out.extend(self.block_eigenvalues(start, s));
            start += s;
        }
        out
    }

    /// Move every diagonal block whose eigenvalue satisfies `select` to the top-left, keeping
    /// the relative order of the others; returns the number k of selected eigenvalues. Then
    /// `z[:, ..k]` is an orthonormal basis of their invariant subspace. Fails (`None`) only if
    /// an exchange meets a singular Sylvester equation (the two blocks share an eigenvalue,
    /// which a predicate separating them cannot select apart).
    pub fn reorder(&mut self, select: impl Fn(Complex64) -> bool) -> Option<usize> {
        let mut k_rows = 0; // rows already holding selected blocks
        let mut k_blocks = 0;
        let mut start = 0;
        for idx in 0..self.blocks.len() {
            let size = self.blocks[idx];
            let chosen = select(self.block_eigenvalues(start, size)[0]);
            if chosen {
                // Bubble block `idx` (at row `start`) up to block position `k_blocks`.
                let mut pos = start;
                for j in (k_blocks..idx).rev() {
                    let above = self.blocks[j];
                    self.swap_adjacent(pos - above, above, size)?;
                    self.blocks.swap(j, j + 1);
                    pos -= above;
                }
                k_rows += size;
                k_blocks += 1;
            }
            start += size;
        }
        Some(k_rows)
    }

    /// Exchange the adjacent diagonal blocks at rows `j..j+p` and `j+p..j+p+q`.
    fn swap_adjacent(&mut self, j: usize, p: usize, q: usize) -> Option<()> {
        let n = self.t.nrows();
        let k = p + q;
        // Sylvester T11 X − X T22 = T12, X p×q, unknowns x[a·q + b].
        let t11 = |a: usize, c: usize| self.t[(j + a, j + c)];
        let t22 = |a: usize, c: usize| self.t[(j + p + a, j + p + c)];
        let mut mat = [[0.0; 4]; 4];
        let mut rhs = [0.0; 4];
        for a in 0..p {
            for b in 0..q {
                let row = a * q + b;
                rhs[row] = self.t[(j + a, j + p + b)];
                for c in 0..p {
                    mat[row][c * q + b] += t11(a, c);
                }
                for c in 0..q {
                    mat[row][a * q + c] -= t22(c, b);
                }
            }
        }
        let scale = self.t.norm_max().max(f64::MIN_POSITIVE);
        let x = solve_small(mat, rhs, p * q, scale)?;
        // Householder QR of W = [−X; I] (k×q); Q (k×k) accumulated explicitly.
        let mut w = [[0.0; 2]; 4];
        for a in 0..p {
            for b in 0..q {
                w[a][b] = -x[a * q + b];
            }
        }
        for b in 0..q {
            w[p + b][b] = 1.0;
        }
        let mut qm = [[0.0; 4]; 4];
        for (i, row) in qm.iter_mut().enumerate().take(k) {
            row[i] = 1.0;
        }
        for col in 0..q {
            let norm: f64 = (col..k).map(|i| w[i][col] * w[i][col]).sum::<f64>().sqrt();
            if norm == 0.0 {
                continue;
            }
            let alpha = if w[col][col] >= 0.0 { -norm } else { norm };
            let mut v = [0.0; 4];
            v[col] = w[col][col] - alpha;
            for i in (col + 1)..k {
                v[i] = w[i][col];
            }
            let vv: f64 = (col..k).map(|i| v[i] * v[i]).sum();
            if vv == 0.0 {
                continue;
            }
            // W ← (I − 2vvᵀ/vᵀv) W ; Q ← Q (I − 2vvᵀ/vᵀv)
            for c in col..q {
                let s: f64 = (col..k).map(|i| v[i] * w[i][c]).sum::<f64>() * 2.0 / vv;
                for i in col..k {
                    w[i][c] -= s * v[i];
                }
            }
            for row in qm.iter_mut().take(k) {
                let s: f64 = (col..k).map(|i| row[i] * v[i]).sum::<f64>() * 2.0 / vv;
                for i in col..k {
                    row[i] -= s * v[i];
                }
            }
        }
        // T ← Qᵀ T Q on the window rows/columns; Z ← Z Q.
        let mut tmp = [0.0; 4];
        for c in j..n {
            for (i, t) in tmp.iter_mut().enumerate().take(k) {
                *t = (0..k).map(|l| qm[l][i] * self.t[(j + l, c)]).sum();
            }
            for i in 0..k {
                self.t[(j + i, c)] = tmp[i];
            }
        }
        for r in 0..(j + k) {
            for (i, t) in tmp.iter_mut().enumerate().take(k) {
                *t = (0..k).map(|l| self.t[(r, j + l)] * qm[l][i]).sum();
            }
            for i in 0..k {
                self.t[(r, j + i)] = tmp[i];
            }
        }
        for r in 0..n {
            for (i, t) in tmp.iter_mut().enumerate().take(k) {
                *t = (0..k).map(|l| self.z[(r, j + l)] * qm[l][i]).sum();
            }
            for i in 0..k {
                self.z[(r, j + i)] = tmp[i];
            }
        }
        // The block now at the bottom-left is (in exact arithmetic) zero.
        for r in (j + q)..(j + k) {
            for c in j..(j + q) {
                self.t[(r, c)] = 0.0;
            }
        }
        Some(())
    }
}

/// Solve the k×k system (k ≤ 4) by Gaussian elimination with complete pivoting; a pivot below
/// `ε·scale` is replaced by `ε·scale` (LAPACK `dlasy2`'s perturbation), so a nearly singular
/// Sylvester equation gives a large but finite answer; `None` if the answer is not finite.
fn solve_small(mut a: [[f64; 4]; 4], mut b: [f64; 4], k: usize, scale: f64) -> Option<[f64; 4]> {
    let small = f64::EPSILON * scale;
    let mut perm = [0usize, 1, 2, 3];
    for col in 0..k {
        let (mut pr, mut pc, mut best) = (col, col, -1.0);
        for (r, row) in a.iter().enumerate().take(k).skip(col) {
            for (c, v) in row.iter().enumerate().take(k).skip(col) {
                if v.abs() > best {
                    best = v.abs();
                    pr = r;
                    pc = c;
                }
            }
        }
        a.swap(col, pr);
        b.swap(col, pr);
        for row in a.iter_mut().take(k) {
            row.swap(col, pc);
        }
        perm.swap(col, pc);
        if a[col][col].abs() < small {
            a[col][col] = if a[col][col] < 0.0 { -small } else { small };
        }
        for r in (col + 1)..k {
            let l = a[r][col] / a[col][col];
            for c in col..k {
                a[r][c] -= l * a[col][c];
            }
            b[r] -= l * b[col];
        }
    }
    let mut y = [0.0; 4];
    for r in (0..k).rev() {
        let s: f64 = ((r + 1)..k).map(|c| a[r][c] * y[c]).sum();
        y[r] = (b[r] - s) / a[r][r];
    }
    let mut x = [0.0; 4];
    for i in 0..k {
        x[perm[i]] = y[i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Solve `Tᵀ Y + Y T = C` for Y, T quasi-upper triangular with diagonal blocks of sizes
/// `blocks` (Bartels & Stewart 1972): the (I, J) block satisfies
/// `T_IIᵀ Y_IJ + Y_IJ T_JJ = C_IJ − Σ_{K<I} T_KIᵀ Y_KJ − Σ_{K<J} Y_IK T_KJ`, solved in
/// lexicographic block order, each a Sylvester equation of at most 4 unknowns.
/// `None` if an eigenvalue pair λ_I + λ_J is zero to working precision.
pub fn solve_quasi_triangular_lyapunov(t: &Mat<f64>, blocks: &[usize], c: &Mat<f64>) -> Option<Mat<f64>> {
    let n = t.nrows();
    let mut starts = Vec::with_capacity(blocks.len());
    let mut s = 0;
    for &b in blocks {
        starts.push(s);
        s += b;
    }
    let scale = t.norm_max().max(f64::MIN_POSITIVE);
    let mut y = Mat::<f64>::zeros(n, n);
    for (bi, &ri) in starts.iter().enumerate() {
        let pi = blocks[bi];
        for (bj, &rj) in starts.iter().enumerate() {
            let pj = blocks[bj];
            let mut rhs = [0.0; 4];
            for a in 0..pi {
                for b in 0..pj {
                    let (i, j) = (ri + a, rj + b);
                    let mut v = c[(i, j)];
                    for k in 0..ri {
                        v -= t[(k, i)] * y[(k, j)];
                    }
                    for k in 0..rj {
                        v -= y[(i, k)] * t[(k, j)];
                    }
                    rhs[a * pj + b] = v;
                }
            }
            // Σ_c T[ri+c, ri+a] Y[c, b] + Σ_c Y[a, c] T[rj+c, rj+b]
            let mut mat = [[0.0; 4]; 4];
            for a in 0..pi {
                for b in 0..pj {
                    let row = a * pj + b;
                    for cc in 0..pi {
                        mat[row][cc * pj + b] += t[(ri + cc, ri + a)];
                    }
                    for cc in 0..pj {
                        mat[row][a * pj + cc] += t[(rj + cc, rj + b)];
                    }
                }
            }
            let x = solve_small(mat, rhs, pi * pj, scale)?;
            for a in 0..pi {
                for b in 0..pj {
                    y[(ri + a, rj + b)] = x[a * pj + b];
                }
            }
        }
    }
    Some(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, seed: u64) -> Mat<f64> {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(seed);
        Mat::from_fn(n, n, |_, _| rng.uniform() - 0.5)
    }

    #[test]
    fn reordered_schur_reconstructs_and_puts_the_stable_part_first() {
        // Tolerance 1e-12 on O(1) entries of a 40×40 matrix: a few hundred ulps from the QR
        // sweeps and some hundreds of 4×4 orthogonal exchanges.
        let n = 40;
        let a = test_matrix(n, 11);
        let mut s = real_schur(&a).unwrap();
        let before = s.eigenvalues();
        let k = s.reorder(|l| l.re < 0.0).unwrap();
        let want = before.iter().filter(|l| l.re < 0.0).count();
        assert_eq!(k, want);
        let ev = s.eigenvalues();
        assert!(ev[..k].iter().all(|l| l.re < 0.0) && ev[k..].iter().all(|l| l.re >= 0.0));
        let rec = &s.z * &s.t * s.z.transpose() - &a;
        assert!(rec.norm_max() < 1e-12, "reconstruction {:e}", rec.norm_max());
        let orth = s.z.transpose() * &s.z - Mat::<f64>::identity(n, n);
        assert!(orth.norm_max() < 1e-13);
        // The first k Schur vectors span an invariant subspace: A Z₁ = Z₁ T₁₁.
        let z1 = s.z.subcols(0, k).to_owned();
        let t11 = s.t.submatrix(0, 0, k, k).to_owned();
        let inv = &a * &z1 - &z1 * &t11;
        assert!(inv.norm_max() < 1e-12);
        // The eigenvalues are the same multiset as before reordering (to 1e-12).
        for l in &before {
            assert!(ev.iter().any(|m| (m - l).norm() < 1e-12), "{l} lost");
        }
    }

    #[test]
    fn quasi_triangular_lyapunov_satisfies_the_equation() {
        let n = 25;
        let mut a = test_matrix(n, 5);
        for i in 0..n {
            a[(i, i)] -= 1.5;
        }
        let s = real_schur(&a).unwrap();
        let c = test_matrix(n, 6);
        let y = solve_quasi_triangular_lyapunov(&s.t, &s.blocks, &c).unwrap();
        let r = s.t.transpose() * &y + &y * &s.t - &c;
        assert!(r.norm_max() < 1e-13 * y.norm_max().max(1.0), "{:e}", r.norm_max());
    }
}
