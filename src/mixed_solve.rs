//! Solves with a supernodal Cholesky factor `L L^T` whose values are stored
//! in single or double precision, in double-precision arithmetic (every
//! solve of a permuted supernodal `L L^T`, [`crate::sparse_cholesky::Cholesky::solve`]).
//!
//! A solve with the factor is a pass over its values and back (two reads of
//! 210 MB at R = 100): it runs at the memory's bandwidth, not the cores'.
//! Stored as `f32` the values are half the bytes. The solve is then exact
//! (to `f64` round-off) for `M = L32 L32^T`, a matrix within about
//! `eps32 |L| |L^T v|` of the Hessian along any `v`: a symmetric positive
//! definite preconditioner for CG on the exact Hessian (newton-pcg), whose
//! quality barely changes, not a factor to read eigenvalues or a tangent
//! from (those keep the `f64` solve).
//!
//! Layout (faer's supernodal factor): supernode `s` owns columns
//! `begin[s]..end[s]` (`nc` of them) and, below its dense lower-triangular
//! diagonal block, the rows `pattern(s)`; its values are one column-major
//! block of `(nc + pattern.len()) x nc` at `col_ptr_for_val[s]`. The sweeps
//! here are faer's (`SupernodalLltRef::solve_in_place_with_conj`) written as
//! column axpys and dots over that block, in the factor's own (permuted) order.
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

/// A stored factor value, read as `f64`.
pub trait Stored: Copy {
    fn get(self) -> f64;
    /// Four consecutive values from `p`, widened to `f64` lanes.
    ///
    /// # Safety
    /// `p` must point to four readable values, and the processor must have AVX2.
    #[cfg(target_arch = "x86_64")]
    unsafe fn load4(p: *const Self) -> std::arch::x86_64::__m256d;
}

impl Stored for f32 {
    #[inline(always)]
    fn get(self) -> f64 {
        self as f64
    }
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn load4(p: *const f32) -> std::arch::x86_64::__m256d {
        use std::arch::x86_64::*;
        _mm256_cvtps_pd(_mm_loadu_ps(p))
    }
}

impl Stored for f64 {
    #[inline(always)]
    fn get(self) -> f64 {
        self
    }
    #[cfg(target_arch = "x86_64")]
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn load4(p: *const f64) -> std::arch::x86_64::__m256d {
        std::arch::x86_64::_mm256_loadu_pd(p)
    }
}

/// `sum a_i b_i` over a stored column and a dense vector (eight partial sums,
/// so that the loop vectorizes).
#[inline(always)]
fn dot<T: Stored>(a: &[T], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (ac, bc) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for k in 0..8 {
            acc[k] += x[k].get() * y[k];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ar.iter().zip(br) {
        s += x.get() * y;
    }
    s
}

/// `y -= a t` over a stored column.
#[inline(always)]
fn axpy<T: Stored>(y: &mut [f64], a: &[T], t: f64) {
    for (y, a) in y.iter_mut().zip(a) {
        *y -= a.get() * t;
    }
}

/// Solves `L L^T y = x` in place, `x` in the factor's permuted order;
/// `tmp` is scratch (grown to the longest supernode pattern). Where the
/// processor has AVX2 and FMA the kernels over `BLOCK` columns are written
/// in its instructions ([`Avx2`]; the results are the same to round-off).
pub fn solve_permuted<T: Stored>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features the function is compiled for are present
            unsafe { sweeps_avx2(sym, val, x, tmp) };
            return;
        }
    }
    sweeps::<T, Portable>(sym, val, x, tmp)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sweeps_avx2<T: Stored>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    sweeps::<T, Avx2>(sym, val, x, tmp)
}

/// Columns taken together (each pass over the rows they share then serves
/// `BLOCK` columns: eight independent sums in a dot product, one load and
/// store of the target per eight columns in an axpy). A supernode's last
/// `nc % BLOCK` columns go in panels of 4, 2 and 1.
const BLOCK: usize = 8;

/// The sweeps' kernels over `W` stored columns of equal length.
trait Kernels<T: Stored> {
    /// `y -= sum_c a_c t_c`.
    fn axpy_cols<const W: usize>(y: &mut [f64], a: [&[T]; W], t: [f64; W]);
    /// `[sum_i a_c[i] b[i]]` for each column `c`.
    fn dot_cols<const W: usize>(a: [&[T]; W], b: &[f64]) -> [f64; W];
}

/// The kernels in plain Rust, for any processor.
struct Portable;

impl<T: Stored> Kernels<T> for Portable {
    #[inline(always)]
    fn axpy_cols<const W: usize>(y: &mut [f64], a: [&[T]; W], t: [f64; W]) {
        let n = y.len();
        let a = a.map(|c| &c[..n]);
        for i in 0..n {
            let mut s = 0.0;
            for c in 0..W {
                s += a[c][i].get() * t[c];
            }
            y[i] -= s;
        }
    }

    #[inline(always)]
    fn dot_cols<const W: usize>(a: [&[T]; W], b: &[f64]) -> [f64; W] {
        a.map(|c| dot(&c[..b.len()], b))
    }
}

/// The kernels in AVX2 and FMA instructions, four rows to a register. Its
/// safe methods call `target_feature` code: use it only through
/// `sweeps_avx2`, which [`solve_permuted`] calls after detecting both features.
#[cfg(target_arch = "x86_64")]
struct Avx2;

#[cfg(target_arch = "x86_64")]
impl<T: Stored> Kernels<T> for Avx2 {
    #[inline(always)]
    fn axpy_cols<const W: usize>(y: &mut [f64], a: [&[T]; W], t: [f64; W]) {
        // SAFETY: Avx2 is used only where the processor has AVX2 and FMA
        unsafe { axpy_cols_avx2(y, a, t) }
    }

    #[inline(always)]
    fn dot_cols<const W: usize>(a: [&[T]; W], b: &[f64]) -> [f64; W] {
        // SAFETY: as above
        unsafe { dot_cols_avx2(a, b) }
    }
}

#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn axpy_cols_avx2<T: Stored, const W: usize>(y: &mut [f64], a: [&[T]; W], t: [f64; W]) {
    use std::arch::x86_64::*;
    let n = y.len();
    let a = a.map(|c| &c[..n]);
    let tv = t.map(|v| _mm256_set1_pd(v));
    let whole = n / 4 * 4;
    let mut i = 0;
    while i < whole {
        // SAFETY: i + 4 <= n, and every column holds n values
        unsafe {
            // two chains of products, summed before they meet the target
            let mut s = [_mm256_setzero_pd(); 2];
            for c in 0..W {
                s[c % 2] = _mm256_fmadd_pd(T::load4(a[c].as_ptr().add(i)), tv[c], s[c % 2]);
            }
            let p = y.as_mut_ptr().add(i);
            _mm256_storeu_pd(p, _mm256_sub_pd(_mm256_loadu_pd(p), _mm256_add_pd(s[0], s[1])));
        }
        i += 4;
    }
    for i in whole..n {
        let mut s = 0.0;
        for c in 0..W {
            s += a[c][i].get() * t[c];
        }
        y[i] -= s;
    }
}

#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot_cols_avx2<T: Stored, const W: usize>(a: [&[T]; W], b: &[f64]) -> [f64; W] {
    use std::arch::x86_64::*;
    let n = b.len();
    let a = a.map(|c| &c[..n]);
    // at least four independent sums (two per column for narrow panels)
    let (mut acc, mut acc2) = ([_mm256_setzero_pd(); W], [_mm256_setzero_pd(); W]);
    let mut i = 0;
    if W < 4 {
        while i + 8 <= n {
            // SAFETY: i + 8 <= n, and every column holds n values
            unsafe {
                let (b0, b1) = (_mm256_loadu_pd(b.as_ptr().add(i)), _mm256_loadu_pd(b.as_ptr().add(i + 4)));
                for c in 0..W {
                    acc[c] = _mm256_fmadd_pd(T::load4(a[c].as_ptr().add(i)), b0, acc[c]);
                    acc2[c] = _mm256_fmadd_pd(T::load4(a[c].as_ptr().add(i + 4)), b1, acc2[c]);
                }
            }
            i += 8;
        }
    }
    while i + 4 <= n {
        // SAFETY: i + 4 <= n, and every column holds n values
        unsafe {
            let bv = _mm256_loadu_pd(b.as_ptr().add(i));
            for c in 0..W {
                acc[c] = _mm256_fmadd_pd(T::load4(a[c].as_ptr().add(i)), bv, acc[c]);
            }
        }
        i += 4;
    }
    let whole = i;
    std::array::from_fn(|c| {
        let mut l = [0.0f64; 4];
        // SAFETY: l holds four f64
        unsafe { _mm256_storeu_pd(l.as_mut_ptr(), _mm256_add_pd(acc[c], acc2[c])) };
        let mut out = (l[0] + l[2]) + (l[1] + l[3]);
        for i in whole..n {
            out += a[c][i].get() * b[i];
        }
        out
    })
}

/// Asks for the first lines of the next supernode's values ahead of its
/// sweep. The backward sweep walks the blocks from the end of the factor to
/// its start, which the processor's prefetcher does not follow; in the
/// forward sweep, where it does, a narrow supernode's block ends before the
/// prefetcher has caught up. Measured at R = 100 (faer's solve over the
/// single-precision sweeps): 1.69x without, 1.77x backward only, 1.94x both.
#[inline(always)]
fn prefetch<T>(block: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        let bytes = std::mem::size_of_val(block).min(PREFETCH_BYTES);
        let p = block.as_ptr() as *const i8;
        for off in (0..bytes).step_by(64) {
            // SAFETY: a prefetch of an address inside the slice; it reads nothing
            unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.add(off)) };
        }
    }
}

/// How much of a block [`prefetch`] asks for.
const PREFETCH_BYTES: usize = 4096;

/// Columns `j..j + W` of a supernode's block of `nr` rows, from row `from` on.
#[inline(always)]
fn panel<T, const W: usize>(block: &[T], nr: usize, j: usize, from: usize) -> [&[T]; W] {
    std::array::from_fn(|k| &block[(j + k) * nr + from..(j + k + 1) * nr])
}

/// `y -= sum over the block's columns j < t.len() of col(j)[from..] t_j`,
/// in panels of `BLOCK`, 4, 2 and 1 columns.
#[inline(always)]
fn axpy_range<T: Stored, K: Kernels<T>>(y: &mut [f64], block: &[T], nr: usize, from: usize, t: &[f64]) {
    let mut j = 0;
    while j + BLOCK <= t.len() {
        K::axpy_cols::<BLOCK>(y, panel(block, nr, j, from), std::array::from_fn(|k| t[j + k]));
        j += BLOCK;
    }
    if j + 4 <= t.len() {
        K::axpy_cols::<4>(y, panel(block, nr, j, from), std::array::from_fn(|k| t[j + k]));
        j += 4;
    }
    if j + 2 <= t.len() {
        K::axpy_cols::<2>(y, panel(block, nr, j, from), std::array::from_fn(|k| t[j + k]));
        j += 2;
    }
    if j < t.len() {
        K::axpy_cols::<1>(y, panel(block, nr, j, from), [t[j]]);
    }
}

/// `out[j] += col(j)[from..] . b` for the block's columns `j < out.len()`,
/// in panels of `BLOCK`, 4, 2 and 1 columns.
#[inline(always)]
fn dot_range<T: Stored, K: Kernels<T>>(out: &mut [f64], block: &[T], nr: usize, from: usize, b: &[f64]) {
    fn add<const W: usize>(out: &mut [f64], d: [f64; W]) {
        out.iter_mut().zip(d).for_each(|(o, v)| *o += v);
    }
    let mut j = 0;
    while j + BLOCK <= out.len() {
        add(&mut out[j..], K::dot_cols::<BLOCK>(panel(block, nr, j, from), b));
        j += BLOCK;
    }
    if j + 4 <= out.len() {
        add(&mut out[j..], K::dot_cols::<4>(panel(block, nr, j, from), b));
        j += 4;
    }
    if j + 2 <= out.len() {
        add(&mut out[j..], K::dot_cols::<2>(panel(block, nr, j, from), b));
        j += 2;
    }
    if j < out.len() {
        add(&mut out[j..], K::dot_cols::<1>(panel(block, nr, j, from), b));
    }
}

/// The forward and backward sweeps over the supernodes. A supernode's
/// diagonal block is solved in panels of `BLOCK` columns (a small triangle
/// column by column, then the panel's rows below it in one kernel call),
/// and the rows below the block through a gathered copy of their entries.
#[inline(always)]
fn sweeps<T: Stored, K: Kernels<T>>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    let ns = sym.n_supernodes();
    let (begin, end, cpv) = (sym.supernode_begin(), sym.supernode_end(), sym.col_ptr_for_val());
    assert_eq!(val.len(), cpv[ns] as usize, "factor values of another symbolic analysis");
    assert_eq!(x.len(), sym.nrows());
    let mut below: Vec<f64> = Vec::new();
    let mut t = [0.0f64; BLOCK];
    // forward: L y = x
    for s in 0..ns {
        let (s0, nc) = (begin[s] as usize, (end[s] - begin[s]) as usize);
        let pattern = sym.supernode(s).pattern();
        let (nr, np) = (nc + pattern.len(), pattern.len());
        let block = &val[cpv[s] as usize..cpv[s + 1] as usize];
        let col = |j: usize| &block[j * nr..(j + 1) * nr];
        if s + 1 < ns {
            prefetch(&val[cpv[s + 1] as usize..cpv[s + 2] as usize]);
        }
        // the diagonal block, a panel at a time (only the last panel is
        // narrower, and no rows of the block follow it)
        for j in (0..nc).step_by(BLOCK) {
            let w = BLOCK.min(nc - j);
            for jj in j..j + w {
                let c = col(jj);
                let xj = x[s0 + jj] / c[jj].get();
                x[s0 + jj] = xj;
                axpy(&mut x[s0 + jj + 1..s0 + j + w], &c[jj + 1..j + w], xj);
            }
            if j + w < nc {
                t.copy_from_slice(&x[s0 + j..s0 + j + BLOCK]);
                K::axpy_cols::<BLOCK>(&mut x[s0 + j + w..s0 + nc], panel(block, nr, j, j + w), t);
            }
        }
        // below it: gathered, scattered once
        tmp.clear();
        tmp.resize(np, 0.0);
        axpy_range::<T, K>(tmp, block, nr, nc, &x[s0..s0 + nc]);
        for (k, &r) in pattern.iter().enumerate() {
            x[r as usize] += tmp[k];
        }
    }
    // backward: L^T y = x
    for s in (0..ns).rev() {
        let (s0, nc) = (begin[s] as usize, (end[s] - begin[s]) as usize);
        let pattern = sym.supernode(s).pattern();
        let nr = nc + pattern.len();
        let block = &val[cpv[s] as usize..cpv[s + 1] as usize];
        let col = |j: usize| &block[j * nr..(j + 1) * nr];
        if s > 0 {
            prefetch(&val[cpv[s - 1] as usize..cpv[s] as usize]);
        }
        tmp.clear();
        tmp.extend(pattern.iter().map(|&r| x[r as usize]));
        // every column's product with the rows below the block first
        below.clear();
        below.resize(nc, 0.0);
        dot_range::<T, K>(&mut below, block, nr, nc, tmp);
        // the diagonal block, the forward's panels in reverse: a panel's
        // products with the rows after it, then its triangle
        for lo in (0..nc).step_by(BLOCK).rev() {
            let hi = (lo + BLOCK).min(nc);
            if hi < nc {
                let d = K::dot_cols::<BLOCK>(panel(block, nr, lo, hi), &x[s0 + hi..s0 + nc]);
                below[lo..hi].iter_mut().zip(d).for_each(|(b, v)| *b += v);
            }
            for jj in (lo..hi).rev() {
                let c = col(jj);
                let v = x[s0 + jj] - below[jj] - dot(&c[jj + 1..hi], &x[s0 + jj + 1..s0 + hi]);
                x[s0 + jj] = v / c[jj].get();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::solve_permuted;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::cholesky::llt::factor::LltRegularization;
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholeskyRaw, SymmetricOrdering};
    use faer::sparse::{SparseColMat, Triplet};
    use faer::{Conj, Par, Side};

    /// A 2D Laplacian-like SPD matrix on an `m x m` grid with 3x3 blocks
    /// (large enough for supernodes with patterns below their blocks).
    fn matrix(m: usize) -> SparseColMat<u32, f64> {
        let n = m * m;
        let mut t = Vec::new();
        let id = |i: usize, j: usize| i * m + j;
        for i in 0..m {
            for j in 0..m {
                let v = id(i, j);
                for a in 0..3 {
                    t.push(Triplet::new((3 * v + a) as u32, (3 * v + a) as u32, 8.5 + a as f64));
                    if a > 0 {
                        t.push(Triplet::new((3 * v + a) as u32, (3 * v) as u32, 0.3));
                    }
                }
                for (di, dj) in [(1usize, 0usize), (0, 1), (1, 1)] {
                    let (p, q) = (i + di, j + dj);
                    if p < m && q < m {
                        let u = id(p, q);
                        for a in 0..3 {
                            t.push(Triplet::new((3 * u + a) as u32, (3 * v + a) as u32, -1.0 - 0.1 * a as f64));
                        }
                    }
                }
            }
        }
        SparseColMat::try_new_from_triplets(3 * n, 3 * n, &t).unwrap()
    }

    #[test]
    fn the_sweeps_solve_as_faer_does_and_single_precision_stays_close() {
        let a = matrix(40);
        let n = a.ncols();
        let sym = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, Default::default()).unwrap();
        let mut val = vec![0.0; sym.len_val()];
        let mut work = MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        sym.factorize_numeric_llt(&mut val, a.as_ref(), Side::Lower, LltRegularization::default(), Par::Seq, MemStack::new(&mut work), Default::default()).unwrap();
        let SymbolicCholeskyRaw::Supernodal(sn) = sym.raw() else { panic!("a supernodal factor expected at n = {n}") };
        assert!((0..sn.n_supernodes()).any(|s| !sn.supernode(s).pattern().is_empty() && sn.supernode_end()[s] - sn.supernode_begin()[s] > 1));
        // every kernel width is used: panels of BLOCK with rows of the
        // diagonal block after them, and remainders of 4, 2 and 1 columns
        let widths: Vec<usize> = (0..sn.n_supernodes()).map(|s| (sn.supernode_end()[s] - sn.supernode_begin()[s]) as usize).collect();
        assert!(widths.iter().any(|&w| w > 2 * super::BLOCK), "widths {widths:?}");
        for bit in [4, 2, 1] {
            assert!(widths.iter().any(|&w| w % super::BLOCK & bit != 0), "no remainder with {bit} in widths {widths:?}");
        }
        let b: Vec<f64> = (0..n).map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0).collect();
        // faer's own solve
        let mut want = b.clone();
        let mut sw = MemBuffer::new(sym.solve_in_place_scratch::<f64>(1, Par::Seq));
        LltRef::new(&sym, &val).solve_in_place_with_conj(Conj::No, faer::MatMut::from_column_major_slice_mut(&mut want, n, 1), Par::Seq, MemStack::new(&mut sw));
        let (fwd, inv) = sym.perm().map(|p| p.arrays()).map(|(f, i)| (f.to_vec(), i.to_vec())).unwrap();
        // the kernels the processor runs (solve_permuted) or the portable ones
        let run = |single: bool, portable: bool| -> Vec<f64> {
            let mut x: Vec<f64> = fwd.iter().map(|&f| b[f as usize]).collect();
            let mut tmp = Vec::new();
            let v32: Vec<f32> = val.iter().map(|&v| v as f32).collect();
            match (single, portable) {
                (true, false) => solve_permuted(sn, &v32, &mut x, &mut tmp),
                (false, false) => solve_permuted(sn, &val, &mut x, &mut tmp),
                (true, true) => super::sweeps::<f32, super::Portable>(sn, &v32, &mut x, &mut tmp),
                (false, true) => super::sweeps::<f64, super::Portable>(sn, &val, &mut x, &mut tmp),
            }
            inv.iter().map(|&i| x[i as usize]).collect()
        };
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = |y: &[f64]| y.iter().zip(&want).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale;
        for portable in [false, true] {
            let (e64, e32) = (err(&run(false, portable)), err(&run(true, portable)));
            assert!(e64 < 1e-13, "double precision sweeps {e64:e} from faer's solve (portable {portable})");
            // single-precision values: the error of a well-conditioned system's
            // solve is of eps32, not of the double-precision round-off
            assert!(e32 < 1e-5 && e32 > 1e-10, "single precision {e32:e} (portable {portable})");
        }
    }
}
