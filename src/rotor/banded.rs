//! Banded complex LU with partial pivoting (the algorithm of LAPACK's zgbtf2/zgbtrs, written
//! here: no well-kept pure-Rust banded solver exists) for the dynamic stiffness
//! Z(s) = Q + sP + s²M of an FE rotor.
//!
//! An FE rotor with sequentially numbered nodes is banded: an element couples the 4
//! coordinates of two neighbouring nodes, so every entry lies within 7 of the diagonal
//! (bearings and disks are local). The LU of a matrix with kl sub- and ku superdiagonals
//! keeps its fill inside kl sub- and kl + ku superdiagonals even with row interchanges, and
//! costs n·kl·(kl + ku) complex multiply-adds (factor) and n·(2kl + ku) (solve) — for a
//! 5000-element rotor (20 004 coordinates, kl = ku = 7) about 2·10⁶ and 4·10⁵, against the
//! general sparse LU's symbolic bookkeeping per factorisation.
//!
//! A pattern whose natural order is not banded (a coordinate coupled to a far one: a link
//! or support coordinate numbered at the end) is renumbered by reverse Cuthill–McKee
//! ([`BandPlan::new`] keeps whichever of the two orders has the smaller band). When even
//! that band is wide, [`BandPlan::new`] returns `None` and the caller keeps the general
//! sparse LU.
//!
//! Storage is LAPACK's: entry (i, j) at `ab[j·ldab + kl + ku + i − j]`, ldab = 2kl + ku + 1;
//! the first kl rows of each column hold the fill of the row interchanges.

use num_complex::Complex64;

type C = Complex64;

/// Banded factorisation is chosen when its work per coordinate, (kl + 1)(kl + ku + 1), is at
/// most this many times the stored entries per coordinate of the pattern (an FE rotor:
/// 8·15 = 120 against 12 entries per coordinate).
pub const BAND_WORK_PER_ENTRY: usize = 64;

/// A numbering of the coordinates and the band it gives.
#[derive(Debug, Clone)]
pub struct BandPlan {
    /// Order size.
    pub n: usize,
    /// Subdiagonals.
    pub kl: usize,
    /// Superdiagonals.
    pub ku: usize,
    /// `new_of[old]`: position of coordinate `old` in the banded order (`None`: natural).
    pub new_of: Option<Vec<usize>>,
}

fn band_of(col_ptr: &[usize], row_idx: &[usize], new_of: Option<&[usize]>) -> (usize, usize) {
    let n = col_ptr.len() - 1;
    let (mut kl, mut ku) = (0usize, 0usize);
    for j in 0..n {
        let jn = new_of.map_or(j, |p| p[j]);
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            let inew = new_of.map_or(i, |p| p[i]);
            if inew > jn {
                kl = kl.max(inew - jn);
            } else {
                ku = ku.max(jn - inew);
            }
        }
    }
    (kl, ku)
}

/// Reverse Cuthill–McKee order of the symmetrised pattern: `new_of[old]`. Each connected
/// component starts from a node of minimal degree; neighbours are visited by increasing
/// degree.
pub fn reverse_cuthill_mckee(col_ptr: &[usize], row_idx: &[usize]) -> Vec<usize> {
    let n = col_ptr.len() - 1;
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    let degree: Vec<usize> = adj.iter().map(Vec::len).collect();
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&v| (degree[v], v));
    for &start in &by_degree {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        let mut head = order.len();
        order.push(start);
        while head < order.len() {
            let v = order[head];
            head += 1;
            let mut next: Vec<usize> = adj[v].iter().copied().filter(|&u| !seen[u]).collect();
            next.sort_by_key(|&u| (degree[u], u));
            for u in next {
                seen[u] = true;
                order.push(u);
            }
        }
    }
    order.reverse();
    let mut new_of = vec![0usize; n];
    for (k, &old) in order.iter().enumerate() {
        new_of[old] = k;
    }
    new_of
}

impl BandPlan {
    /// The band of the pattern (compressed columns, square) in its natural order or in reverse
    /// Cuthill–McKee order, whichever is narrower; `None` when the banded LU would cost more
    /// than [`BAND_WORK_PER_ENTRY`] operations per stored entry (then use the general sparse LU).
    pub fn new(col_ptr: &[usize], row_idx: &[usize]) -> Option<BandPlan> {
        let n = col_ptr.len() - 1;
        if n == 0 {
            return None;
        }
        let work = |kl: usize, ku: usize| (kl + 1) * (kl + ku + 1);
        let (kl0, ku0) = band_of(col_ptr, row_idx, None);
        let mut plan = BandPlan {
            n,
            kl: kl0,
            ku: ku0,
            new_of: None,
        };
        let nnz = row_idx.len();
        let fits = |p: &BandPlan| work(p.kl, p.ku) * n <= BAND_WORK_PER_ENTRY * nnz;
        if !fits(&plan) {
            let perm = reverse_cuthill_mckee(col_ptr, row_idx);
            let (kl1, ku1) = band_of(col_ptr, row_idx, Some(&perm));
            if work(kl1, ku1) < work(kl0, ku0) {
                plan = BandPlan {
                    n,
                    kl: kl1,
                    ku: ku1,
                    new_of: Some(perm),
                };
            }
        }
        fits(&plan).then_some(plan)
    }

    /// Leading dimension of the band storage, 2kl + ku + 1.
    pub fn ldab(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Index in the band storage of entry (i, j) of the matrix in its *original* numbering.
    pub fn slot(&self, i: usize, j: usize) -> usize {
        let (i, j) = match &self.new_of {
            Some(p) => (p[i], p[j]),
            None => (i, j),
        };
        j * self.ldab() + self.kl + self.ku + i - j
    }
}

/// A banded LU factorisation (P·A = L·U with L unit lower, kl subdiagonals, U with kl + ku
/// superdiagonals); the storage is reused from one factorisation to the next.
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<C>,
    ipiv: Vec<usize>,
}

impl BandLu {
    /// Zeroed storage for matrices of the plan's shape.
    pub fn new(plan: &BandPlan) -> BandLu {
        BandLu {
            n: plan.n,
            kl: plan.kl,
            ku: plan.ku,
            ab: vec![C::new(0.0, 0.0); plan.n * plan.ldab()],
            ipiv: vec![0; plan.n],
        }
    }

    /// The band storage, to be filled (after [`BandLu::clear`]) with the matrix entries at
    /// [`BandPlan::slot`] positions; the fill rows must stay zero.
    pub fn storage_mut(&mut self) -> &mut [C] {
        &mut self.ab
    }

    /// Set every stored entry to zero.
    pub fn clear(&mut self) {
        self.ab.iter_mut().for_each(|v| *v = C::new(0.0, 0.0));
    }

    /// Factorise the stored matrix in place (partial pivoting by |re| + |im|, as LAPACK).
    /// `Err(j)`: the pivot of column j is exactly zero (the matrix is singular). On x86-64
    /// with AVX2 and FMA (detected at run time) the same code is compiled for those
    /// instructions: identical operations, a wider register file.
    pub fn factor(&mut self) -> Result<(), usize> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function is compiled for (checked above).
            return unsafe { self.factor_avx2() };
        }
        self.factor_portable()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn factor_avx2(&mut self) -> Result<(), usize> {
        self.factor_portable()
    }

    #[inline(always)]
    fn factor_portable(&mut self) -> Result<(), usize> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let ldab = 2 * kl + ku + 1;
        let kv = kl + ku;
        let cabs1 = |c: C| c.re.abs() + c.im.abs();
        let mut ju = 0usize;
        let mut first_zero = None;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let col = j * ldab + kv;
            let mut jp = 0usize;
            let mut best = cabs1(self.ab[col]);
            for p in 1..=km {
                let a = cabs1(self.ab[col + p]);
                if a > best {
                    best = a;
                    jp = p;
                }
            }
            self.ipiv[j] = j + jp;
            if best == 0.0 {
                first_zero.get_or_insert(j);
                continue;
            }
            ju = ju.max((j + ku + jp).min(n - 1));
            if jp != 0 {
                // swap rows j and j + jp in columns j..=ju (entry (i, c) at c·ldab + kv + i − c)
                for c in j..=ju {
                    let base = c * ldab + kv - (c - j);
                    self.ab.swap(base, base + jp);
                }
            }
            if km == 0 {
                continue;
            }
            let recip = C::new(1.0, 0.0) / self.ab[col];
            for v in &mut self.ab[col + 1..=col + km] {
                *v *= recip;
            }
            // rank-1 update of rows j+1..=j+km, columns j+1..=ju
            let (left, right) = self.ab.split_at_mut((j + 1) * ldab);
            let l = &left[col + 1..=col + km];
            for c in j + 1..=ju {
                let off = (c - j - 1) * ldab + kv - (c - j);
                let u = right[off];
                if u == C::new(0.0, 0.0) {
                    continue;
                }
                for (t, &lp) in right[off + 1..=off + km].iter_mut().zip(l) {
                    *t -= lp * u;
                }
            }
        }
        match first_zero {
            Some(j) => Err(j),
            None => Ok(()),
        }
    }

    /// Solve A x = b in place with the factorisation (b in the banded order); AVX2 + FMA
    /// code where the CPU has them, as [`BandLu::factor`].
    pub fn solve_in_place(&self, b: &mut [C]) {
        self.solve_range_in_place(b, 0, 0)
    }

    /// As [`BandLu::solve_in_place`] where only entries `keep_from..` of x are wanted and `b`
    /// is zero before `b_from`: the forward elimination starts `kl` rows before `b_from` (an
    /// earlier row interchange swaps two zeros, an earlier elimination step adds zero) and the
    /// back substitution stops at `keep_from`, whose entries need only later ones. Entries of
    /// `b` before `keep_from` are left as partial sums, not solution values.
    pub fn solve_range_in_place(&self, b: &mut [C], b_from: usize, keep_from: usize) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function is compiled for (checked above).
            return unsafe { self.solve_range_avx2(b, b_from, keep_from) };
        }
        self.solve_range(b, b_from, keep_from)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn solve_range_avx2(&self, b: &mut [C], b_from: usize, keep_from: usize) {
        self.solve_range(b, b_from, keep_from)
    }

    #[inline(always)]
    fn solve_range(&self, b: &mut [C], b_from: usize, keep_from: usize) {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let ldab = 2 * kl + ku + 1;
        let kv = kl + ku;
        // L: row interchanges and unit lower elimination
        if kl > 0 {
            for j in b_from.saturating_sub(kl)..n.saturating_sub(1) {
                let lm = kl.min(n - 1 - j);
                let l = self.ipiv[j];
                if l != j {
                    b.swap(l, j);
                }
                let bj = b[j];
                let col = j * ldab + kv;
                for (t, &lp) in b[j + 1..=j + lm].iter_mut().zip(&self.ab[col + 1..=col + lm]) {
                    *t -= lp * bj;
                }
            }
        }
        // U: upper triangular with kv superdiagonals, by columns
        for j in (keep_from.min(n)..n).rev() {
            let col = j * ldab + kv;
            let bj = b[j] / self.ab[col];
            b[j] = bj;
            let top = j.saturating_sub(kv);
            let len = j - top;
            for (t, &u) in b[top..j].iter_mut().zip(&self.ab[col - len..col]) {
                *t -= u * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    fn random_banded(n: usize, kl: usize, ku: usize, seed: u64) -> Mat<C> {
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(seed);
        Mat::from_fn(n, n, |i, j| {
            if i <= j + kl && j <= i + ku {
                C::new(rng.normal(), rng.normal())
            } else {
                C::new(0.0, 0.0)
            }
        })
    }

    fn csc(a: &Mat<C>) -> (Vec<usize>, Vec<usize>) {
        let n = a.nrows();
        let mut cp = vec![0];
        let mut ri = Vec::new();
        for j in 0..n {
            for i in 0..n {
                if a[(i, j)] != C::new(0.0, 0.0) {
                    ri.push(i);
                }
            }
            cp.push(ri.len());
        }
        (cp, ri)
    }

    /// The band plan of `a` and an unfactored band LU holding `a`'s entries.
    fn loaded(a: &Mat<C>) -> (BandPlan, BandLu) {
        let (cp, ri) = csc(a);
        let plan = BandPlan::new(&cp, &ri).expect("banded");
        let mut lu = BandLu::new(&plan);
        for j in 0..a.ncols() {
            for &i in &ri[cp[j]..cp[j + 1]] {
                let s = plan.slot(i, j);
                lu.storage_mut()[s] = a[(i, j)];
            }
        }
        (plan, lu)
    }

    fn band_solve(a: &Mat<C>, b: &[C]) -> Vec<C> {
        let n = a.nrows();
        let (plan, mut lu) = loaded(a);
        lu.factor().unwrap();
        let mut x = vec![C::new(0.0, 0.0); n];
        match &plan.new_of {
            Some(p) => (0..n).for_each(|i| x[p[i]] = b[i]),
            None => x.copy_from_slice(b),
        }
        lu.solve_in_place(&mut x);
        match &plan.new_of {
            Some(p) => (0..n).map(|i| x[p[i]]).collect(),
            None => x,
        }
    }

    /// Random complex banded matrices (including kl ≠ ku and pivoting rows): the banded
    /// solve equals faer's dense LU solve to 1e-12 relative.
    #[test]
    fn banded_solve_matches_dense() {
        for (n, kl, ku, seed) in [
            (40, 3, 5, 1u64),
            (57, 7, 7, 2),
            (30, 0, 2, 3),
            (25, 4, 0, 4),
            (1, 0, 0, 5),
        ] {
            let a = random_banded(n, kl, ku, seed);
            let b: Vec<C> = (0..n).map(|i| C::new(1.0 + i as f64, -0.5 * i as f64)).collect();
            let x = band_solve(&a, &b);
            let bm = Mat::from_fn(n, 1, |i, _| b[i]);
            let xd = a.partial_piv_lu().solve(bm.as_ref());
            let scale = (0..n).map(|i| xd[(i, 0)].norm()).fold(0.0, f64::max);
            for i in 0..n {
                assert!(
                    (x[i] - xd[(i, 0)]).norm() <= 1e-12 * scale,
                    "n {n} kl {kl} ku {ku} row {i}"
                );
            }
        }
    }

    /// The ranged solve gives the full solve's entries from `keep_from` on, bit for bit, for a
    /// right-hand side that is zero before `b_from` (rows interchanged on the way: pivoting).
    #[test]
    fn ranged_solve_equals_full_solve_on_the_kept_entries() {
        let (n, kl, ku) = (60, 5, 3);
        let a = random_banded(n, kl, ku, 21);
        let (_plan, mut lu) = loaded(&a);
        lu.factor().unwrap();
        for (b_from, keep_from) in [(0, 0), (17, 0), (0, 31), (25, 40), (59, 59), (3, 58)] {
            let b: Vec<C> = (0..n)
                .map(|i| {
                    if i < b_from {
                        C::new(0.0, 0.0)
                    } else {
                        C::new(1.0 + i as f64, -0.5)
                    }
                })
                .collect();
            let mut full = b.clone();
            lu.solve_in_place(&mut full);
            let mut part = b.clone();
            lu.solve_range_in_place(&mut part, b_from, keep_from);
            assert_eq!(
                &full[keep_from..],
                &part[keep_from..],
                "b_from {b_from}, keep_from {keep_from}"
            );
        }
    }

    /// A banded matrix whose last coordinate is coupled to the first (a "link" numbered far
    /// away) is renumbered by reverse Cuthill–McKee to a narrow band, and still solves to 1e-12.
    #[test]
    fn far_coupling_is_renumbered() {
        let n = 200;
        let mut a = random_banded(n, 2, 2, 9);
        for i in 0..n {
            a[(i, i)] += C::new(10.0, 0.0);
        }
        a[(0, n - 1)] = C::new(1.0, 0.5);
        a[(n - 1, 0)] = C::new(-0.5, 1.0);
        let (cp, ri) = csc(&a);
        let plan = BandPlan::new(&cp, &ri).expect("banded after RCM");
        assert!(plan.new_of.is_some() && plan.kl + plan.ku <= 12, "{plan:?}");
        let b: Vec<C> = (0..n).map(|i| C::new((i as f64).sin(), 1.0)).collect();
        let x = band_solve(&a, &b);
        let xd = a.partial_piv_lu().solve(Mat::from_fn(n, 1, |i, _| b[i]));
        for i in 0..n {
            assert!((x[i] - xd[(i, 0)]).norm() <= 1e-12 * xd.norm_max());
        }
    }

    /// A dense pattern is not banded: the plan refuses it.
    #[test]
    fn dense_pattern_is_refused() {
        let a = random_banded(100, 99, 99, 4);
        let (cp, ri) = csc(&a);
        assert!(BandPlan::new(&cp, &ri).is_none());
    }

    /// An exactly singular matrix reports its zero pivot.
    #[test]
    fn singular_is_reported() {
        let n = 10;
        let mut a = random_banded(n, 1, 1, 6);
        for j in 0..n {
            a[(3, j)] = C::new(0.0, 0.0);
        }
        let (_, mut lu) = loaded(&a);
        assert!(lu.factor().is_err());
    }
}
