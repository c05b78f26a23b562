//! Sparse Cholesky of a shifted Hessian, `H + s I`, on faer's supernodal
//! factorization: the symbolic analysis (fill-reducing ordering, elimination
//! tree) is done once per sparsity pattern, and the numeric factor and the
//! solves' workspace live in buffers kept between calls (fresh allocations
//! of the factor's size cost as much in page faults as the work); the
//! factorization's own workspace lives only while it runs. The shift is added to the
//! Hessian's own diagonal for the factorization and the diagonal restored
//! after it, bit for bit, rather than copied with the values (224 MB at R = 290.7).
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use crate::ordering::{permutation, vertex_order};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LdltRef, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering};
use faer::sparse::SparseColMat;
use faer::{Conj, Par, Side};

#[derive(Default)]
pub struct Cholesky {
    /// The analysed sparsity pattern: its size and a fingerprint of its
    /// columns and rows (a copy would cost as much memory as the Hessian's
    /// indices, 224 MB at R = 290.7; two patterns of one size that differ
    /// in one index never share the fingerprint).
    pattern: (usize, usize, u64),
    symbolic: Option<SymbolicCholesky<u32>>,
    /// positions of the diagonal entries in the matrix values
    diagonal: Vec<usize>,
    factor: Vec<f64>,
    work: Option<MemBuffer>,
    work_size: usize,
    ok: bool,
    /// The shift of the last successful factorization.
    shift: f64,
    /// The values are an `L D L^T` (no pivoting; indefinite allowed), not
    /// an `L L^T` (a definite one demoted is `L sqrt(D)`, an `L L^T`).
    ldlt: bool,
    /// Its negative pivots (the matrix's negative eigenvalues); 0 for an `L L^T`.
    negative: usize,
    /// The vertex order of the symbolic analysis, and one to use for the
    /// next analysis instead of computing it (a resumed run's).
    order: Vec<u32>,
    preset: Option<Vec<u32>>,
    /// The values are stored in single precision ([`Cholesky::demote`]),
    /// the solves' permuted right-hand side and their pattern scratch.
    single: bool,
    permuted: Vec<f64>,
    gathered: Vec<f64>,
    /// What the values are a factor of, when the factorizer says so (the
    /// second-order check: fingerprints of the state and of the free
    /// coordinates); cleared by every factorization.
    pub tag: Option<(u64, u64)>,
    /// What the values are a factorization of ([`Made`]); None after a failed one.
    made: Option<Made>,
}

/// What a successful factorization factorized: the state, the shift, the
/// kind, and a fingerprint of the matrix (pattern and values), so that a
/// resumed run can rebuild the identical factor ([`Cholesky::rebuild`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct Made {
    pub x: Vec<f64>,
    pub shift: f64,
    pub ldlt: bool,
    pub matrix: u64,
    /// A definite `L D L^T` rewritten as `L sqrt(D)` ([`Cholesky::definite_to_llt`]),
    /// which the rebuilt factor is too (its solves then round as the original's).
    /// (The journal stores `Made` with postcard, which has no field defaults:
    /// the field came with the runner's `JOURNAL_FORMAT` 3, whose keys older
    /// entries do not match.)
    pub as_llt: bool,
}

/// A sparse matrix's pattern: its size and a fingerprint of its columns and rows.
fn pattern_of(h: &SparseColMat<u32, f64>) -> (usize, usize, u64) {
    let s = h.symbolic();
    (s.ncols(), s.row_idx().len(), fnv(s.col_ptr().iter().chain(s.row_idx()).map(|&i| i as u64)))
}

/// Fingerprint of a sparse matrix's pattern (its fingerprint `pattern`) and values.
fn matrix_fingerprint(pattern: u64, h: &SparseColMat<u32, f64>) -> u64 {
    fnv(std::iter::once(pattern).chain(h.val().iter().map(|v| v.to_bits())))
}

/// Fingerprints of a state's bits and of a free-coordinate mask (to
/// recognize what a factor belongs to).
pub fn fingerprint(x: &[f64], free: &[bool]) -> (u64, u64) {
    (fnv(x.iter().map(|v| v.to_bits())), free_fingerprint(free))
}

/// The free-coordinate half of [`fingerprint`].
pub fn free_fingerprint(free: &[bool]) -> u64 {
    fnv(free.iter().map(|&f| f as u64))
}

/// FNV-1a over 64-bit words.
fn fnv(words: impl Iterator<Item = u64>) -> u64 {
    words.fold(FNV_OFFSET, fnv_step)
}

/// FNV-1a's start, and one step of it over a 64-bit word (also the
/// continuation journal's keys).
pub(crate) const FNV_OFFSET: u64 = 0xcbf29ce484222325;
pub(crate) fn fnv_step(h: u64, word: u64) -> u64 {
    (h ^ word).wrapping_mul(0x100000001b3)
}

/// The columns of a supernodal factor's values in order, as (where the
/// column starts, its index `j` in its supernode, the supernode block's
/// rows `nr`): supernode `s`'s values are one column-major `nr x nc` block
/// at `col_ptr_for_val[s]`, its diagonal at `start + j`.
fn supernode_columns(sn: &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<u32>) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
    let (begin, end, cpv) = (sn.supernode_begin(), sn.supernode_end(), sn.col_ptr_for_val());
    (0..sn.n_supernodes()).flat_map(move |s| {
        let nc = (end[s] - begin[s]) as usize;
        let nr = nc + sn.supernode(s).pattern().len();
        (0..nc).map(move |j| (cpv[s] as usize + j * nr, j, nr))
    })
}

fn req_bytes(r: StackReq) -> usize {
    r.size_bytes()
}

impl Cholesky {
    /// Factorizes `h + shift I` (lower triangle read); `x` (the vertex
    /// positions) drives the nested-dissection ordering when the sparsity
    /// pattern is new. False if it is not numerically positive definite.
    pub fn factor(&mut self, h: &mut SparseColMat<u32, f64>, shift: f64, x: &[f64]) -> bool {
        self.factor_as(h, shift, x, false)
    }

    /// Factorizes `h + shift I` as `L D L^T` without pivoting: an indefinite
    /// matrix factorizes too, unless a pivot vanishes (false). Without
    /// pivoting it may be inaccurate: check a solve's residual before trusting it.
    pub fn factor_ldlt(&mut self, h: &mut SparseColMat<u32, f64>, shift: f64, x: &[f64]) -> bool {
        self.factor_as(h, shift, x, true)
    }

    fn factor_as(&mut self, h: &mut SparseColMat<u32, f64>, shift: f64, x: &[f64], ldlt: bool) -> bool {
        let s = h.symbolic();
        self.tag = None;
        self.single = false;
        let pattern = pattern_of(h);
        if self.symbolic.is_none() || self.pattern != pattern {
            let _t = crate::profile::Timer::start(crate::profile::Phase::Symbolic);
            let order = self.preset.take().filter(|o| 3 * o.len() == h.ncols()).unwrap_or_else(|| vertex_order(s, x));
            let (fwd, inv) = permutation(&order);
            let perm = PermRef::new_checked(&fwd, &inv, fwd.len());
            let Ok(sym) = factorize_symbolic_cholesky(s, Side::Lower, SymmetricOrdering::Custom(perm), Default::default()) else {
                self.ok = false;
                return false;
            };
            self.order = order;
            self.pattern = pattern;
            self.diagonal = (0..h.ncols())
                .filter_map(|c| (s.col_ptr()[c] as usize..s.col_ptr()[c + 1] as usize).find(|&k| s.row_idx()[k] as usize == c))
                .collect();
            self.factor = vec![0.0; sym.len_val()];
            self.symbolic = Some(sym);
        }
        let sym = self.symbolic.as_ref().expect("symbolic");
        // the factorization's workspace lives only while it runs (346 MB at
        // R = 290.7, where the solves need 6 MB); the solves' is kept
        let req = if ldlt {
            sym.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default())
        } else {
            sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
        };
        let mut scratch = MemBuffer::new(req);
        let solve_req = sym.solve_in_place_scratch::<f64>(1, Par::Seq);
        if self.work.is_none() || self.work_size < req_bytes(solve_req) {
            self.work = Some(MemBuffer::new(solve_req));
            self.work_size = req_bytes(solve_req);
        }
        // the shift on the Hessian's own diagonal, restored below
        let saved: Vec<f64> = if shift != 0.0 { self.diagonal.iter().map(|&k| h.val()[k]).collect() } else { Vec::new() };
        if shift != 0.0 {
            let val = h.val_mut();
            self.diagonal.iter().for_each(|&k| val[k] += shift);
        }
        let a = h.as_ref();
        let stack = MemStack::new(&mut scratch);
        let _t = crate::profile::Timer::start(crate::profile::Phase::Numeric);
        self.ldlt = ldlt;
        self.ok = if ldlt {
            sym.factorize_numeric_ldlt(&mut self.factor, a, Side::Lower, LdltRegularization::default(), Par::Seq, stack, Default::default()).is_ok()
                && self.factor.iter().all(|v| v.is_finite())
        } else {
            sym.factorize_numeric_llt(&mut self.factor, a, Side::Lower, LltRegularization::default(), Par::Seq, stack, Default::default()).is_ok()
        };
        drop(_t);
        self.negative = if self.ok && ldlt { self.count_negative_pivots() } else { 0 };
        if shift != 0.0 {
            let val = h.val_mut();
            self.diagonal.iter().zip(&saved).for_each(|(&k, &v)| val[k] = v);
        }
        if self.ok {
            self.shift = shift;
            // (the fingerprint of the matrix as factorized, its shift restored)
            self.made = Some(Made { x: x.to_vec(), shift, ldlt, matrix: matrix_fingerprint(pattern.2, h), as_llt: false });
        } else {
            self.made = None;
        }
        self.ok
    }

    /// What the values are a factorization of (None: no successful one).
    pub fn made(&self) -> Option<&Made> {
        self.made.as_ref()
    }

    /// The factor `made` describes, of `h` (the matrix at `made.x`), in the
    /// vertex order `order`: None where `h` is not the matrix it was
    /// (its fingerprint differs) or the factorization fails.
    pub fn rebuild(made: &Made, h: &mut SparseColMat<u32, f64>, order: Vec<u32>) -> Option<Cholesky> {
        if matrix_fingerprint(pattern_of(h).2, h) != made.matrix {
            return None;
        }
        let mut c = Cholesky::with_order(order);
        if !c.factor_as(h, made.shift, &made.x, made.ldlt) || (made.as_llt && !c.definite_to_llt()) {
            return None;
        }
        Some(c)
    }

    /// The shift of the last factorization when it succeeded and `H +
    /// shift I` was positive definite (its values are an `L L^T`, or an `L D
    /// L^T` with no negative pivot, of it at some earlier state), else None.
    pub fn factored_shift(&self) -> Option<f64> {
        (self.ok && self.negative == 0).then_some(self.shift)
    }

    /// The last factorization succeeded and was of the Hessian itself, not
    /// shifted (an `L L^T` or an `L D L^T`).
    pub fn unshifted(&self) -> bool {
        self.ok && self.shift == 0.0
    }

    /// The last factorization succeeded (an `L L^T` of any shift or an `L D L^T`).
    pub fn factored_ok(&self) -> bool {
        self.ok
    }

    /// True when the last factorization was an `L D L^T` of an indefinite
    /// matrix (a negative pivot).
    pub fn is_indefinite(&self) -> bool {
        self.ok && self.negative > 0
    }

    /// Solves `(H + s I) x = b` in place with the last successful factor.
    pub fn solve(&mut self, b: &mut [f64]) {
        assert!(self.ok, "solve without a successful factorization");
        let _t = crate::profile::Timer::start(crate::profile::Phase::Solve);
        let sym = self.symbolic.as_ref().expect("symbolic");
        let n = b.len();
        // a supernodal L L^T (single or double precision): the sweeps of
        // crate::mixed_solve, about 1.3x faer's own solve on this factor
        if let (SymbolicCholeskyRaw::Supernodal(sn), Some(perm), false) = (sym.raw(), sym.perm(), self.ldlt) {
            let (fwd, inv) = perm.arrays();
            self.permuted.clear();
            self.permuted.extend(fwd.iter().map(|&f| b[f as usize]));
            if self.single {
                let values: &[f32] = &bytemuck::cast_slice::<f64, f32>(&self.factor)[..self.factor.len()];
                crate::mixed_solve::solve_permuted(sn, values, &mut self.permuted, &mut self.gathered);
            } else {
                crate::mixed_solve::solve_permuted(sn, &self.factor, &mut self.permuted, &mut self.gathered);
            }
            b.iter_mut().zip(inv).for_each(|(v, &i)| *v = self.permuted[i as usize]);
            return;
        }
        assert!(!self.single, "demoted: a permuted supernodal factor");
        let stack = MemStack::new(self.work.as_mut().expect("work"));
        let rhs = faer::MatMut::from_column_major_slice_mut(b, n, 1);
        if self.ldlt {
            LdltRef::new(sym, &self.factor).solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
        } else {
            LltRef::new(sym, &self.factor).solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack);
        }
    }

    /// Rewrites a definite supernodal `L D L^T` (no negative pivot) as the
    /// `L L^T` factor `L sqrt(D)` of the same matrix, in place (column `j`
    /// scaled by `sqrt(d_j)`, which becomes its diagonal), so that its
    /// solves run the sweeps of [`crate::mixed_solve`] (faer's `L D L^T`
    /// solve is about 1.3x slower at R = 100). True when the factor is
    /// (now) a double-precision `L L^T` (false for a demoted one, whose
    /// values are single precision, and for a simplicial `L D L^T`, left
    /// as it is); `negative_pivots` is then None, as for any `L L^T`.
    pub fn definite_to_llt(&mut self) -> bool {
        if !self.ok || self.negative > 0 || self.single {
            return false;
        }
        if !self.ldlt {
            return true;
        }
        let Some(sym) = self.symbolic.as_ref() else { return false };
        let SymbolicCholeskyRaw::Supernodal(sn) = sym.raw() else { return false };
        for (col, j, nr) in supernode_columns(sn) {
            let root = self.factor[col + j].sqrt();
            self.factor[col + j] = root;
            self.factor[col + j + 1..col + nr].iter_mut().for_each(|v| *v *= root);
        }
        self.ldlt = false;
        if let Some(m) = self.made.as_mut() {
            m.as_llt = true;
        }
        true
    }

    /// Stores the values of a successful supernodal `L L^T` factor (or of a
    /// definite `L D L^T`, as `L sqrt(D)`: [`Cholesky::definite_to_llt`]) in
    /// single precision, in place (the first half of the same buffer: no
    /// memory is added), so that its solves read half the bytes
    /// ([`crate::mixed_solve`]); the next factorization stores them in double
    /// precision again. For a factor that preconditions CG only: its solves
    /// are those of a matrix within about 1e-7 (relative) of the factored
    /// one, which no eigenvalue, tangent or chord step should be read from,
    /// so `tag` is cleared. True when the values are (now) single precision.
    pub fn demote(&mut self) -> bool {
        if self.single || !self.ok || self.negative > 0 {
            return self.single;
        }
        let Some(sym) = self.symbolic.as_ref() else { return false };
        let (SymbolicCholeskyRaw::Supernodal(_), true) = (sym.raw(), sym.perm().is_some()) else { return false };
        if !self.definite_to_llt() {
            return false;
        }
        // value i (bytes 8i..8i+8) becomes bytes 4i..4i+4: written only over
        // values already read
        let words: &mut [u32] = bytemuck::cast_slice_mut(&mut self.factor[..]);
        for i in 0..words.len() / 2 {
            let v = f64::from_ne_bytes(bytemuck::cast([words[2 * i], words[2 * i + 1]]));
            words[i] = (v as f32).to_bits();
        }
        self.single = true;
        self.tag = None;
        true
    }

    /// The negative pivots of an `L D L^T` factor: by Sylvester's law of
    /// inertia, the factorized matrix's negative eigenvalues. None for an
    /// `L L^T`, failed or single-precision factor.
    pub fn negative_pivots(&self) -> Option<usize> {
        (self.ok && self.ldlt).then_some(self.negative)
    }

    /// The negative entries of `D` in a fresh `L D L^T`'s values.
    fn count_negative_pivots(&self) -> usize {
        let v = &self.factor;
        let Some(sym) = self.symbolic.as_ref() else { return 0 };
        match sym.raw() {
            // D on the diagonal of each supernode's block
            SymbolicCholeskyRaw::Supernodal(sn) => supernode_columns(sn).filter(|&(col, j, _)| v[col + j] < 0.0).count(),
            SymbolicCholeskyRaw::Simplicial(si) => {
                let (cp, ri) = (si.col_ptr(), si.row_idx());
                (0..si.nrows())
                    .filter(|&c| (cp[c] as usize..cp[c + 1] as usize).find(|&k| ri[k] as usize == c).is_some_and(|k| v[k] < 0.0))
                    .count()
            }
        }
    }

    /// True while the values are single precision ([`Cholesky::demote`]).
    pub fn is_single(&self) -> bool {
        self.single
    }

    /// An empty factor whose first symbolic analysis uses `order`.
    pub fn with_order(order: Vec<u32>) -> Cholesky {
        Cholesky { preset: Some(order), ..Default::default() }
    }

    /// The vertex order of the current symbolic analysis (empty before the first).
    pub fn vertex_order(&self) -> &[u32] {
        &self.order
    }

    /// Nonzeros of the factor.
    pub fn factor_nnz(&self) -> usize {
        self.factor.len()
    }
}

/// The floating-point work of a supernode of `width` columns with `rows`
/// rows below them in a supernodal Cholesky factorization:
/// `w^3/3 + p w^2 + p^2 w` (its dense factor, its panel's solve, its update).
pub fn supernode_flops(width: usize, rows: usize) -> f64 {
    let (w, p) = (width as f64, rows as f64);
    w * w * w / 3.0 + p * w * w + p * p * w
}

/// The floating-point work of a numeric factorization with this symbolic
/// analysis (0 for a simplicial one): the sum of [`supernode_flops`].
pub fn factor_flops(sym: &SymbolicCholesky<u32>) -> f64 {
    match sym.raw() {
        SymbolicCholeskyRaw::Supernodal(sn) => {
            let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
            (0..sn.n_supernodes()).map(|k| supernode_flops((end[k] - begin[k]) as usize, sn.supernode(k).pattern().len())).sum()
        }
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::Cholesky;
    use faer::sparse::{SparseColMat, Triplet};

    #[test]
    fn a_demoted_factor_solves_to_single_precision_and_a_new_factorization_restores_double() {
        // a grid of 3-dof vertices coupled to their neighbours (SPD, both triangles stored)
        let m = 60;
        let id = |i: usize, j: usize| i * m + j;
        let mut t = Vec::new();
        let mut x = Vec::new();
        for i in 0..m {
            for j in 0..m {
                x.extend([i as f64, j as f64, 0.0]);
                let v = id(i, j);
                for a in 0..3 {
                    t.push(Triplet::new((3 * v + a) as u32, (3 * v + a) as u32, 16.5 + a as f64));
                }
                for (p, q) in [(i + 1, j), (i, j + 1), (i + 1, j + 1), (i + 2, j), (i, j + 2)] {
                    if p < m && q < m {
                        let u = id(p, q);
                        for a in 0..3 {
                            t.push(Triplet::new((3 * u + a) as u32, (3 * v + a) as u32, -1.5));
                            t.push(Triplet::new((3 * v + a) as u32, (3 * u + a) as u32, -1.5));
                        }
                    }
                }
            }
        }
        let n = 3 * m * m;
        let mut h = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, &t).unwrap();
        let mut c = Cholesky::default();
        assert!(c.factor(&mut h, 0.5, &x));
        c.tag = Some((1, 2));
        let b: Vec<f64> = (0..n).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
        let solve = |c: &mut Cholesky| {
            let mut y = b.clone();
            c.solve(&mut y);
            y
        };
        let y64 = solve(&mut c);
        assert!(c.demote(), "a supernodal L L^T factor is demoted");
        assert_eq!(c.tag, None, "a demoted factor claims no state");
        assert_eq!(c.factored_shift(), Some(0.5));
        let y32 = solve(&mut c);
        let scale = y64.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let diff = y32.iter().zip(&y64).fold(0.0f64, |a, (p, q)| a.max((p - q).abs())) / scale;
        assert!(diff > 0.0 && diff < 1e-6, "single-precision solve {diff:e} from the double one");
        // (H + 0.5 I) y32 = b to single precision: a preconditioner of the same matrix
        let mut r = b.clone();
        for (col, w) in y32.iter().enumerate() {
            let (cp, ri, val) = (h.symbolic().col_ptr(), h.symbolic().row_idx(), h.val());
            for k in cp[col] as usize..cp[col + 1] as usize {
                r[ri[k] as usize] -= val[k] * w;
            }
            r[col] -= 0.5 * w;
        }
        let res = r.iter().fold(0.0f64, |a, v| a.max(v.abs())) / b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(res < 1e-6, "residual {res:e}");
        assert!(c.factor(&mut h, 0.5, &x));
        assert_eq!(solve(&mut c), y64, "the next factorization is double precision again");
    }

    /// `L (x) I_3 + I (x) B - shift I`: the 5-point Laplacian `L` of an
    /// `m x m` grid (Dirichlet) for each coordinate of a vertex, the three
    /// coupled at every vertex by `B` (both triangles stored); the positions;
    /// and the count of its negative eigenvalues, the sums
    /// `beta_b + 4 - 2 cos(j pi / (m + 1)) - 2 cos(k pi / (m + 1))` below
    /// `shift` (`beta` the eigenvalues of `B`: the two terms commute).
    fn laplacians(m: usize, shift: f64) -> (SparseColMat<u32, f64>, Vec<f64>, usize) {
        const B: [[f64; 3]; 3] = [[0.5, 0.3, 0.2], [0.3, 1.0, 0.1], [0.2, 0.1, 1.7]];
        let id = |i: usize, j: usize| i * m + j;
        let (mut t, mut x) = (Vec::new(), Vec::new());
        for i in 0..m {
            for j in 0..m {
                x.extend([i as f64, j as f64, 0.0]);
                let v = id(i, j);
                for a in 0..3 {
                    for b in 0..3 {
                        let diagonal = if a == b { 4.0 - shift } else { 0.0 };
                        t.push(Triplet::new((3 * v + a) as u32, (3 * v + b) as u32, B[a][b] + diagonal));
                    }
                    for (p, q) in [(i + 1, j), (i, j + 1)] {
                        if p < m && q < m {
                            let u = id(p, q);
                            t.push(Triplet::new((3 * u + a) as u32, (3 * v + a) as u32, -1.0));
                            t.push(Triplet::new((3 * v + a) as u32, (3 * u + a) as u32, -1.0));
                        }
                    }
                }
            }
        }
        let c = |j: usize| 2.0 * (j as f64 * std::f64::consts::PI / (m + 1) as f64).cos();
        let beta = nalgebra::SymmetricEigen::new(nalgebra::Matrix3::from_fn(|a, b| B[a][b])).eigenvalues;
        let negative = beta.iter().map(|&bb| (1..=m).flat_map(|j| (1..=m).map(move |k| (j, k))).filter(|&(j, k)| bb + 4.0 - c(j) - c(k) < shift).count()).sum();
        let n = 3 * m * m;
        (SparseColMat::try_new_from_triplets(n, n, &t).unwrap(), x, negative)
    }

    #[test]
    fn an_ldlt_factor_counts_the_negative_eigenvalues() {
        use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
        let mut kinds = std::collections::BTreeSet::new();
        for (m, shift) in [(3, 0.0), (3, 1.93), (3, 4.31), (40, 0.0), (40, 0.77), (40, 3.13)] {
            let (mut h, x, want) = laplacians(m, shift);
            let mut c = Cholesky::default();
            assert!(c.factor_ldlt(&mut h, 0.0, &x), "m = {m}, shift {shift}");
            kinds.insert(matches!(c.symbolic.as_ref().unwrap().raw(), SymbolicCholeskyRaw::Supernodal(_)));
            assert_eq!(c.negative_pivots(), Some(want), "m = {m}, shift {shift}");
            assert!(shift == 0.0 || want > 0, "the shift {shift} makes no eigenvalue negative");
            // an L L^T says nothing
            if want == 0 {
                assert!(c.factor(&mut h, 0.0, &x));
                assert_eq!(c.negative_pivots(), None);
            }
        }
        assert_eq!(kinds.len(), 2, "both layouts, simplicial and supernodal, met: {kinds:?}");
    }

    #[test]
    fn a_definite_ldlt_serves_as_a_cholesky_factor_and_demotes_to_one() {
        // positive definite (shift 0.2: the lowest eigenvalue is about 0.16);
        // supernodal at m = 40
        let (mut h, x, negative) = laplacians(40, 0.2);
        assert_eq!(negative, 0);
        let n = h.ncols();
        let b: Vec<f64> = (0..n).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
        let solved = |c: &mut Cholesky| {
            let mut y = b.clone();
            c.solve(&mut y);
            y
        };
        let mut llt = Cholesky::default();
        assert!(llt.factor(&mut h, 0.0, &x));
        let want = solved(&mut llt);
        let mut ldlt = Cholesky::default();
        assert!(ldlt.factor_ldlt(&mut h, 0.0, &x));
        // a definite factor: its shift is known, it is no saddle's
        assert_eq!((ldlt.factored_shift(), ldlt.is_indefinite(), ldlt.negative_pivots()), (Some(0.0), false, Some(0)));
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let off = |y: &[f64]| y.iter().zip(&want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
        assert!(off(&solved(&mut ldlt)) < 1e-12, "L D L^T against L L^T: {:e}", off(&solved(&mut ldlt)));
        // rewritten as L sqrt(D) in double precision: an L L^T solving as the other does
        let mut as_llt = Cholesky::default();
        assert!(as_llt.factor_ldlt(&mut h, 0.0, &x) && as_llt.definite_to_llt());
        assert_eq!((as_llt.factored_shift(), as_llt.negative_pivots()), (Some(0.0), None));
        assert!(off(&solved(&mut as_llt)) < 1e-12, "L sqrt(D) against L L^T: {:e}", off(&solved(&mut as_llt)));
        // a resumed run's rebuild of it is rewritten too: the same solve to the last bit
        let made = as_llt.made().cloned().unwrap();
        assert!(made.as_llt);
        let mut rebuilt = Cholesky::rebuild(&made, &mut h, as_llt.vertex_order().to_vec()).unwrap();
        assert_eq!(solved(&mut rebuilt), solved(&mut as_llt));
        // demoted: L sqrt(D) in single precision, as close as the L L^T's own demotion
        assert!(llt.demote() && ldlt.demote());
        let (a, d) = (off(&solved(&mut llt)), off(&solved(&mut ldlt)));
        assert!(d < 1e-5 && d < 10.0 * a.max(1e-7), "demoted: L D L^T {d:e}, L L^T {a:e}");
        assert_eq!(ldlt.factored_shift(), Some(0.0));
        // an indefinite one is never demoted, and has no definite shift
        let (mut g, x, negative) = laplacians(40, 0.77);
        assert!(negative > 0);
        let mut c = Cholesky::default();
        assert!(c.factor_ldlt(&mut g, 0.0, &x));
        assert_eq!((c.factored_shift(), c.is_indefinite(), c.demote(), c.definite_to_llt()), (None, true, false, false));
        assert_eq!(c.negative_pivots(), Some(negative));
    }
}
