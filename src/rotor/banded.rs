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
//! On x86-64 with AVX2 and FMA (detected at run time) the multiply-subtracts run two complex
//! numbers per 256-bit register (`vfmaddsub`), and the factor's rank-1 update keeps the
//! column of L (up to 8 entries) in registers across the up to kl + ku columns it updates:
//! the 5000-element rotor's 1000-speed unbalance sweep 3.4 → 2.45 s CPU.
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
pub struct BandLu<T = C> {
    n: usize,
    kl: usize,
    ku: usize,
    ab: Vec<T>,
    ipiv: Vec<usize>,
}

/// The entries of a [`BandLu`]: complex (Z(s) at complex s) or real (Z(σ) at a real shift,
/// half the storage and a quarter of the arithmetic). Each type chooses its kernels.
pub trait BandScalar:
    Copy
    + PartialEq
    + std::fmt::Debug
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::SubAssign
    + std::ops::MulAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// |re| + |im| (the pivot measure of LAPACK).
    fn cabs1(self) -> f64;
    /// [`BandLu::factor`] with this type's kernels.
    fn factor(lu: &mut BandLu<Self>) -> Result<(), usize>;
    /// [`BandLu::solve_range_in_place`] with this type's kernels.
    fn solve_range(lu: &BandLu<Self>, b: &mut [Self], b_from: usize, keep_from: usize);
}

impl BandScalar for C {
    const ZERO: C = C::new(0.0, 0.0);
    const ONE: C = C::new(1.0, 0.0);
    fn cabs1(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn factor(lu: &mut BandLu<C>) -> Result<(), usize> {
        #[cfg(target_arch = "x86_64")]
        if let Some(k) = avx2::SubScaled::detect() {
            // SAFETY: `detect` returned the token only because the CPU has AVX2 and FMA.
            return unsafe { lu.factor_avx2(k) };
        }
        lu.factor_with(Portable)
    }
    fn solve_range(lu: &BandLu<C>, b: &mut [C], b_from: usize, keep_from: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(k) = avx2::SubScaled::detect() {
            // SAFETY: `detect` returned the token only because the CPU has AVX2 and FMA.
            return unsafe { lu.solve_range_avx2(k, b, b_from, keep_from) };
        }
        lu.solve_range(Portable, b, b_from, keep_from)
    }
}

impl BandScalar for f64 {
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    fn cabs1(self) -> f64 {
        self.abs()
    }
    // real loops vectorise as they are: the portable kernels everywhere
    fn factor(lu: &mut BandLu<f64>) -> Result<(), usize> {
        lu.factor_with(Portable)
    }
    fn solve_range(lu: &BandLu<f64>, b: &mut [f64], b_from: usize, keep_from: usize) {
        lu.solve_range(Portable, b, b_from, keep_from)
    }
}

impl<T: BandScalar> BandLu<T> {
    /// Zeroed storage for matrices of the plan's shape.
    pub fn new(plan: &BandPlan) -> BandLu<T> {
        BandLu {
            n: plan.n,
            kl: plan.kl,
            ku: plan.ku,
            ab: vec![T::ZERO; plan.n * plan.ldab()],
            ipiv: vec![0; plan.n],
        }
    }

    /// The band storage, to be filled (after [`BandLu::clear`]) with the matrix entries at
    /// [`BandPlan::slot`] positions; the fill rows must stay zero.
    pub fn storage_mut(&mut self) -> &mut [T] {
        &mut self.ab
    }

    /// Set every stored entry to zero.
    pub fn clear(&mut self) {
        self.ab.iter_mut().for_each(|v| *v = T::ZERO);
    }

    /// Factorise the stored matrix in place (partial pivoting by |re| + |im|, as LAPACK).
    /// `Err(j)`: the pivot of column j is exactly zero (the matrix is singular). On x86-64
    /// with AVX2 and FMA (detected at run time) the multiply-subtracts of the rank-1 updates run
    /// two complex numbers per 256-bit register (`vfmaddsub`); elsewhere one at a time.
    /// The two round differently (a fused multiply-add per product): agreement to rounding
    /// is tested, not bit equality.
    pub fn factor(&mut self) -> Result<(), usize> {
        T::factor(self)
    }

    #[inline(always)]
    fn factor_with(&mut self, kernel: impl SubScaled<T>) -> Result<(), usize> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let ldab = 2 * kl + ku + 1;
        let kv = kl + ku;
        let cabs1 = T::cabs1;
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
            let recip = T::ONE / self.ab[col];
            for v in &mut self.ab[col + 1..=col + km] {
                *v *= recip;
            }
            // rank-1 update of rows j+1..=j+km, columns j+1..=ju: column c's row j at
            // (c − j − 1)·ldab + kv − (c − j) of the columns after j, a step of ldab − 1
            let (left, right) = self.ab.split_at_mut((j + 1) * ldab);
            kernel.rank1_update(right, &left[col + 1..=col + km], kv - 1, ldab - 1, ju - j);
        }
        match first_zero {
            Some(j) => Err(j),
            None => Ok(()),
        }
    }

    /// Solve A x = b in place with the factorisation (b in the banded order); AVX2 + FMA
    /// code where the CPU has them, as [`BandLu::factor`].
    pub fn solve_in_place(&self, b: &mut [T]) {
        self.solve_range_in_place(b, 0, 0)
    }

    /// As [`BandLu::solve_in_place`] where only entries `keep_from..` of x are wanted and `b`
    /// is zero before `b_from`: the forward elimination starts `kl` rows before `b_from` (an
    /// earlier row interchange swaps two zeros, an earlier elimination step adds zero) and the
    /// back substitution stops at `keep_from`, whose entries need only later ones. Entries of
    /// `b` before `keep_from` are left as partial sums, not solution values.
    pub fn solve_range_in_place(&self, b: &mut [T], b_from: usize, keep_from: usize) {
        T::solve_range(self, b, b_from, keep_from)
    }

    #[inline(always)]
    fn solve_range(&self, kernel: impl SubScaled<T>, b: &mut [T], b_from: usize, keep_from: usize) {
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
                kernel.sub_scaled(&mut b[j + 1..=j + lm], &self.ab[col + 1..=col + lm], bj);
            }
        }
        // U: upper triangular with kv superdiagonals, by columns
        for j in (keep_from.min(n)..n).rev() {
            let col = j * ldab + kv;
            let bj = b[j] / self.ab[col];
            b[j] = bj;
            let top = j.saturating_sub(kv);
            let len = j - top;
            kernel.sub_scaled(&mut b[top..j], &self.ab[col - len..col], bj);
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl BandLu<C> {
    #[target_feature(enable = "avx2,fma")]
    unsafe fn factor_avx2(&mut self, k: avx2::SubScaled) -> Result<(), usize> {
        self.factor_with(k)
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn solve_range_avx2(&self, k: avx2::SubScaled, b: &mut [C], b_from: usize, keep_from: usize) {
        self.solve_range(k, b, b_from, keep_from)
    }
}

/// The inner loops of the banded factor and solve.
trait SubScaled<T: BandScalar>: Copy {
    /// t ← t − l·u over equally long slices.
    fn sub_scaled(self, t: &mut [T], l: &[T], u: T);

    /// The factor's rank-1 update: for q < `ncols`, with u = a[start + q·step] (skipped when
    /// zero), a[start + q·step + 1 ..= start + q·step + l.len()] −= l·u.
    #[inline(always)]
    fn rank1_update(self, a: &mut [T], l: &[T], start: usize, step: usize, ncols: usize) {
        rank1_by_columns(self, a, l, start, step, ncols)
    }
}

/// [`SubScaled::rank1_update`] column by column with `kernel`'s `sub_scaled` (the default, and
/// the vector kernel's fallback for a long or out-of-range column).
#[inline(always)]
fn rank1_by_columns<T: BandScalar>(
    kernel: impl SubScaled<T>,
    a: &mut [T],
    l: &[T],
    start: usize,
    step: usize,
    ncols: usize,
) {
    for q in 0..ncols {
        let off = start + q * step;
        let u = a[off];
        if u != T::ZERO {
            kernel.sub_scaled(&mut a[off + 1..=off + l.len()], l, u);
        }
    }
}

/// One number at a time (any CPU).
#[derive(Clone, Copy)]
struct Portable;

impl<T: BandScalar> SubScaled<T> for Portable {
    #[inline(always)]
    fn sub_scaled(self, t: &mut [T], l: &[T], u: T) {
        for (t, &lp) in t.iter_mut().zip(l) {
            *t -= lp * u;
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::C;
    use std::arch::x86_64::*;

    /// Two complex numbers per 256-bit register: l·u = l·Re u ∓ swap(l)·Im u by one
    /// `fmaddsub` (even lanes subtract, odd lanes add). A token: only [`SubScaled::detect`]
    /// makes one, on a CPU with AVX2 and FMA, so its safe method may use them.
    #[derive(Clone, Copy)]
    pub struct SubScaled(());

    impl SubScaled {
        /// The token when the CPU has AVX2 and FMA.
        #[inline]
        pub fn detect() -> Option<SubScaled> {
            (is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")).then_some(SubScaled(()))
        }
    }

    impl super::SubScaled<C> for SubScaled {
        #[inline(always)]
        fn sub_scaled(self, t: &mut [C], l: &[C], u: C) {
            let n = t.len().min(l.len());
            let tp = t.as_mut_ptr() as *mut f64;
            let lp = l.as_ptr() as *const f64;
            // SAFETY: the token exists only on a CPU with AVX2 and FMA (`detect`); every load
            // and store covers complex entries k, k + 1 < n (or k < n) of the two slices,
            // whose f64 pairs are contiguous (Complex64 is #[repr(C)] {re, im}).
            unsafe {
                let ur = _mm256_set1_pd(u.re);
                let ui = _mm256_set1_pd(u.im);
                let mut k = 0;
                while k + 2 <= n {
                    let lv = _mm256_loadu_pd(lp.add(2 * k));
                    let ls = _mm256_permute_pd::<0b0101>(lv);
                    let prod = _mm256_fmaddsub_pd(lv, ur, _mm256_mul_pd(ls, ui));
                    let tv = _mm256_loadu_pd(tp.add(2 * k));
                    _mm256_storeu_pd(tp.add(2 * k), _mm256_sub_pd(tv, prod));
                    k += 2;
                }
                if k < n {
                    let lv = _mm_loadu_pd(lp.add(2 * k));
                    let ls = _mm_permute_pd::<0b01>(lv);
                    let prod = _mm_fmaddsub_pd(
                        lv,
                        _mm256_castpd256_pd128(ur),
                        _mm_mul_pd(ls, _mm256_castpd256_pd128(ui)),
                    );
                    let tv = _mm_loadu_pd(tp.add(2 * k));
                    _mm_storeu_pd(tp.add(2 * k), _mm_sub_pd(tv, prod));
                }
            }
        }

        /// As the default, with l (up to 8 entries: kl ≤ 8, an FE rotor has 7) held in
        /// registers across the columns instead of reloaded for each.
        #[inline(always)]
        fn rank1_update(self, a: &mut [C], l: &[C], start: usize, step: usize, ncols: usize) {
            let km = l.len();
            if ncols == 0 || km == 0 {
                return;
            }
            // every column's u and its km entries after it lie inside `a`: checked once here
            // (the raw accesses below rely on it)
            let last = start + (ncols - 1) * step + km;
            if km > 8 || last >= a.len() {
                return super::rank1_by_columns(self, a, l, start, step, ncols);
            }
            // SAFETY: AVX2 and FMA are present (the token); l has km ≤ 8 entries, and
            // start + q·step + km < a.len() for every q < ncols (checked above).
            unsafe {
                match km {
                    1 => update_fixed::<0, true>(a, l, start, step, ncols),
                    2 => update_fixed::<1, false>(a, l, start, step, ncols),
                    3 => update_fixed::<1, true>(a, l, start, step, ncols),
                    4 => update_fixed::<2, false>(a, l, start, step, ncols),
                    5 => update_fixed::<2, true>(a, l, start, step, ncols),
                    6 => update_fixed::<3, false>(a, l, start, step, ncols),
                    7 => update_fixed::<3, true>(a, l, start, step, ncols),
                    _ => update_fixed::<4, false>(a, l, start, step, ncols),
                }
            }
        }
    }

    /// The rank-1 update for l of 2·`P` (+ 1 when `T`) entries kept in registers.
    ///
    /// # Safety
    /// AVX2 and FMA must be available, l must have 2P + T entries and
    /// start + (ncols − 1)·step + l.len() < a.len().
    #[inline(always)]
    unsafe fn update_fixed<const P: usize, const T: bool>(
        a: &mut [C],
        l: &[C],
        start: usize,
        step: usize,
        ncols: usize,
    ) {
        let lp = l.as_ptr() as *const f64;
        let ap = a.as_mut_ptr() as *mut f64;
        let mut lv = [_mm256_setzero_pd(); P];
        let mut ls = [_mm256_setzero_pd(); P];
        for k in 0..P {
            lv[k] = _mm256_loadu_pd(lp.add(4 * k));
            ls[k] = _mm256_permute_pd::<0b0101>(lv[k]);
        }
        let (lt, lts) = if T {
            let v = _mm_loadu_pd(lp.add(4 * P));
            (v, _mm_permute_pd::<0b01>(v))
        } else {
            (_mm_setzero_pd(), _mm_setzero_pd())
        };
        for q in 0..ncols {
            let off = start + q * step;
            let u = *a.as_ptr().add(off);
            if u == C::new(0.0, 0.0) {
                continue;
            }
            let ur = _mm256_set1_pd(u.re);
            let ui = _mm256_set1_pd(u.im);
            let t = ap.add(2 * (off + 1));
            for k in 0..P {
                let prod = _mm256_fmaddsub_pd(lv[k], ur, _mm256_mul_pd(ls[k], ui));
                _mm256_storeu_pd(t.add(4 * k), _mm256_sub_pd(_mm256_loadu_pd(t.add(4 * k)), prod));
            }
            if T {
                let prod = _mm_fmaddsub_pd(
                    lt,
                    _mm256_castpd256_pd128(ur),
                    _mm_mul_pd(lts, _mm256_castpd256_pd128(ui)),
                );
                _mm_storeu_pd(t.add(4 * P), _mm_sub_pd(_mm_loadu_pd(t.add(4 * P)), prod));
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
            (33, 8, 6, 6),
            (35, 9, 9, 7),
            (20, 1, 1, 8),
            (21, 2, 11, 9),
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

    /// The factor and solve compiled with the vector kernels (AVX2 + FMA, where the CPU has
    /// them) and the portable ones agree to rounding (they differ by the fused multiply-adds):
    /// the LU factors to 1e-13 of the largest entry, for every band width the register kernel
    /// specialises (kl = 1..8) and the fallback beyond (kl = 9, 12).
    #[test]
    fn vector_and_portable_kernels_agree() {
        for kl in [1usize, 2, 3, 4, 5, 6, 7, 8, 9, 12] {
            let a = random_banded(50, kl, 7, 30 + kl as u64);
            let (_, mut fast) = loaded(&a);
            let mut portable = fast.clone();
            fast.factor().unwrap();
            portable.factor_with(Portable).unwrap();
            assert_eq!(fast.ipiv, portable.ipiv, "kl {kl}: same pivots");
            let scale = portable.ab.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (x, y) in fast.ab.iter().zip(&portable.ab) {
                assert!((x - y).norm() <= 1e-13 * scale, "kl {kl}: {x} vs {y}");
            }
            let b: Vec<C> = (0..50).map(|i| C::new(i as f64, 1.0)).collect();
            let (mut x1, mut x2) = (b.clone(), b);
            fast.solve_in_place(&mut x1);
            portable.solve_range(Portable, &mut x2, 0, 0);
            let xs = x2.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (u, v) in x1.iter().zip(&x2) {
                assert!((u - v).norm() <= 1e-11 * xs, "kl {kl}: {u} vs {v}");
            }
        }
    }

    /// The real factor (Z(σ) at a real shift) solves like faer's dense real LU, to 1e-12
    /// relative, pivoting included (random entries, kl ≠ ku).
    #[test]
    fn real_banded_solve_matches_dense() {
        let (n, kl, ku) = (45, 7, 5);
        let mut rng = crate::rng::Xoshiro256::seed_from_u64(17);
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            if i <= j + kl && j <= i + ku {
                rng.normal()
            } else {
                0.0
            }
        });
        let ac = Mat::<C>::from_fn(n, n, |i, j| C::new(a[(i, j)], 0.0));
        let (cp, ri) = csc(&ac);
        let plan = BandPlan::new(&cp, &ri).expect("banded");
        assert!(plan.new_of.is_none());
        let mut lu = BandLu::<f64>::new(&plan);
        for j in 0..n {
            for &i in &ri[cp[j]..cp[j + 1]] {
                let slot = plan.slot(i, j);
                lu.storage_mut()[slot] = a[(i, j)];
            }
        }
        lu.factor().unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).cos()).collect();
        let mut x = b.clone();
        lu.solve_in_place(&mut x);
        let xd = a.partial_piv_lu().solve(Mat::from_fn(n, 1, |i, _| b[i]));
        let scale = xd.norm_max();
        for i in 0..n {
            assert!((x[i] - xd[(i, 0)]).abs() <= 1e-12 * scale, "row {i}");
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
