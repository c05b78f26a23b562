//! Solves with a supernodal Cholesky factor `L L^T` whose values are stored
//! in single precision, in double-precision arithmetic.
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
}

impl Stored for f32 {
    #[inline(always)]
    fn get(self) -> f64 {
        self as f64
    }
}

impl Stored for f64 {
    #[inline(always)]
    fn get(self) -> f64 {
        self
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
/// `tmp` is scratch (grown to the longest supernode pattern). The sweeps
/// are compiled for AVX2 and FMA too, and run so where the processor has
/// them (the results are the same to round-off).
pub fn solve_permuted<T: Stored>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the features the function is compiled for are present
            unsafe { sweeps_avx2(sym, val, x, tmp) };
            return;
        }
    }
    sweeps(sym, val, x, tmp)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sweeps_avx2<T: Stored>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    sweeps(sym, val, x, tmp)
}

/// Columns taken together below a supernode's diagonal block (each pass
/// over the gathered pattern then serves four columns).
const BLOCK: usize = 4;

/// `y -= sum_c a_c t_c` over `BLOCK` stored columns.
#[inline(always)]
fn axpy_block<T: Stored>(y: &mut [f64], a: [&[T]; BLOCK], t: [f64; BLOCK]) {
    let n = y.len();
    let [a0, a1, a2, a3] = a;
    let (a0, a1, a2, a3) = (&a0[..n], &a1[..n], &a2[..n], &a3[..n]);
    for i in 0..n {
        y[i] -= a0[i].get() * t[0] + a1[i].get() * t[1] + a2[i].get() * t[2] + a3[i].get() * t[3];
    }
}

/// `[sum_i a_c[i] b[i]]` for `BLOCK` stored columns (four partial sums each).
#[inline(always)]
fn dot_block<T: Stored>(a: [&[T]; BLOCK], b: &[f64]) -> [f64; BLOCK] {
    let n = b.len();
    let a = a.map(|c| &c[..n]);
    let mut acc = [[0.0f64; 4]; BLOCK];
    let whole = n / 4 * 4;
    let mut i = 0;
    while i < whole {
        for c in 0..BLOCK {
            for k in 0..4 {
                acc[c][k] += a[c][i + k].get() * b[i + k];
            }
        }
        i += 4;
    }
    let mut out = acc.map(|v| (v[0] + v[2]) + (v[1] + v[3]));
    for i in whole..n {
        for c in 0..BLOCK {
            out[c] += a[c][i].get() * b[i];
        }
    }
    out
}

#[inline(always)]
fn sweeps<T: Stored>(sym: &SymbolicSupernodalCholesky<u32>, val: &[T], x: &mut [f64], tmp: &mut Vec<f64>) {
    let ns = sym.n_supernodes();
    let (begin, end, cpv) = (sym.supernode_begin(), sym.supernode_end(), sym.col_ptr_for_val());
    assert_eq!(val.len(), cpv[ns] as usize, "factor values of another symbolic analysis");
    assert_eq!(x.len(), sym.nrows());
    let mut below: Vec<f64> = Vec::new();
    // forward: L y = x
    for s in 0..ns {
        let (s0, nc) = (begin[s] as usize, (end[s] - begin[s]) as usize);
        let pattern = sym.supernode(s).pattern();
        let (nr, np) = (nc + pattern.len(), pattern.len());
        let block = &val[cpv[s] as usize..cpv[s + 1] as usize];
        let col = |j: usize| &block[j * nr..(j + 1) * nr];
        // the diagonal block
        for j in 0..nc {
            let c = col(j);
            let xj = x[s0 + j] / c[j].get();
            x[s0 + j] = xj;
            axpy(&mut x[s0 + j + 1..s0 + nc], &c[j + 1..nc], xj);
        }
        // below it: gathered, scattered once
        tmp.clear();
        tmp.resize(np, 0.0);
        let mut j = 0;
        while j + BLOCK <= nc {
            let cols = [col(j), col(j + 1), col(j + 2), col(j + 3)].map(|c| &c[nc..]);
            axpy_block(tmp, cols, [x[s0 + j], x[s0 + j + 1], x[s0 + j + 2], x[s0 + j + 3]]);
            j += BLOCK;
        }
        for j in j..nc {
            axpy(tmp, &col(j)[nc..], x[s0 + j]);
        }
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
        tmp.clear();
        tmp.extend(pattern.iter().map(|&r| x[r as usize]));
        // every column's product with the rows below the block first
        below.clear();
        below.resize(nc, 0.0);
        let mut j = 0;
        while j + BLOCK <= nc {
            let cols = [col(j), col(j + 1), col(j + 2), col(j + 3)].map(|c| &c[nc..]);
            below[j..j + BLOCK].copy_from_slice(&dot_block(cols, tmp));
            j += BLOCK;
        }
        for j in j..nc {
            below[j] = dot(&col(j)[nc..], tmp);
        }
        for j in (0..nc).rev() {
            let c = col(j);
            let v = x[s0 + j] - below[j] - dot(&c[j + 1..nc], &x[s0 + j + 1..s0 + nc]);
            x[s0 + j] = v / c[j].get();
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
        let b: Vec<f64> = (0..n).map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0).collect();
        // faer's own solve
        let mut want = b.clone();
        let mut sw = MemBuffer::new(sym.solve_in_place_scratch::<f64>(1, Par::Seq));
        LltRef::new(&sym, &val).solve_in_place_with_conj(Conj::No, faer::MatMut::from_column_major_slice_mut(&mut want, n, 1), Par::Seq, MemStack::new(&mut sw));
        let (fwd, inv) = sym.perm().map(|p| p.arrays()).map(|(f, i)| (f.to_vec(), i.to_vec())).unwrap();
        let run = |single: bool| -> Vec<f64> {
            let mut x: Vec<f64> = fwd.iter().map(|&f| b[f as usize]).collect();
            let mut tmp = Vec::new();
            if single {
                let v32: Vec<f32> = val.iter().map(|&v| v as f32).collect();
                solve_permuted(sn, &v32, &mut x, &mut tmp);
            } else {
                solve_permuted(sn, &val, &mut x, &mut tmp);
            }
            inv.iter().map(|&i| x[i as usize]).collect()
        };
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = |y: &[f64]| y.iter().zip(&want).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale;
        let (e64, e32) = (err(&run(false)), err(&run(true)));
        assert!(e64 < 1e-13, "double precision sweeps {e64:e} from faer's solve");
        // single-precision values: the error of a well-conditioned system's
        // solve is of eps32, not of the double-precision round-off
        assert!(e32 < 1e-5 && e32 > 1e-10, "single precision {e32:e}");
    }
}
