//! Bending: `sum over hinges of J (1 + cos phi) = J (1 - n1 . n2)`
//! (Seung & Nelson 1988; zero for a flat sheet). LAMMPS: `dihedral_style
//! harmonic` with `K = J, d = +1, n = 1`.
//!
//! NOTE: evaluated through the triangles, not hinge by hinge. Each triangle's
//! unit normal is computed once (a hinge-by-hinge loop computes each normal
//! three times); a hinge is then one dot product, `J (1 - s n_t . n_u)`, with
//! `s = +-1` reconciling the two triangles' vertex orders with the hinge's
//! `(i, j, k)`, `(l, k, j)` convention of [`crate::geometry::hinge`]. The
//! gradient goes back the same way: `dE/dn_t` summed over the triangle's
//! hinges, projected to `dE/da_t` (`a_t` the unnormalised normal), and
//! `d(a_t . g)/dx_a = (x_b - x_c) x g` (cyclic) per corner, added straight
//! into the gradient in colour classes ([`Coloring`]). The passes are
//! written over [`Real`]; on dual numbers they give the exact
//! Hessian-vector product ([`Bend::hvp_dual`]), which the tests compare with
//! [`Term::hvp`]: their tangent written out in f64 on the state's parts kept
//! in a [`Linearization`]. The assembled Hessian uses the per-hinge kernel.
use super::coloring::Coloring;
use super::kept::KeptAt;
use super::parallel;
use super::{push_block, BlockSink, Term, TermKind};
use crate::geometry::vec3::{add, at, cross, dot, scale, sub};
use crate::geometry::{dual::DualN, hinge, Dual, Real};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

pub struct Bend {
    /// Fixed at construction: the kept linearization holds it.
    j: f64,
    pub hinges: Vec<[usize; 4]>,
    /// Triangles in the vertex order that defines their normal.
    tris: Vec<[u32; 3]>,
    /// Per hinge: its two triangles and the sign `s`.
    hinge_tris: Vec<(u32, u32, f64)>,
    /// Per triangle: its (at most three) hinge partners, each the other
    /// triangle's index with the sign `s` in the top bit; `NONE` if absent.
    partners: Vec<[u32; 3]>,
    /// Triangles in classes that share no vertex.
    coloring: Coloring,
    /// Reused normals buffer of the f64 passes (a fresh 32-byte-per-triangle
    /// allocation each call costs page faults comparable to the work).
    scratch: Mutex<Vec<([f64; 3], f64)>>,
    /// The same for the dual-number pass ([`Bend::hvp_dual`]).
    scratch_dual: Mutex<Vec<([Dual<f64>; 3], Dual<f64>)>>,
    /// The Hessian-vector product's state-dependent parts, kept while
    /// products repeat at one state (an inner CG, a Lanczos run).
    linearization: KeptAt<Linearization>,
}

/// What [`Term::hvp`] needs of the state alone, computed once per state:
/// per triangle its unit normal and `1 / |a_t|`, `g_t = dE/da_t` and
/// `gsum_t = dE/dn_t / J`; and the tangent normals of the current product.
#[derive(Default)]
struct Linearization {
    nrm: Vec<([f64; 3], f64)>,
    g: Vec<[f64; 6]>,
    /// Per triangle `d n_t` along the product's direction and `q_t = (n_t . d a_t) / |a_t|`.
    dn: Vec<([f64; 3], f64)>,
}

/// No partner.
const NONE: u32 = u32::MAX;
/// Top bit of a partner: the hinge's sign `s` is -1.
const NEGATIVE: u32 = 1 << 31;

/// Orientation of `(a, b, c)` relative to the stored order `o` of the same set.
fn orientation(o: [usize; 3], t: [usize; 3]) -> f64 {
    let cyc = [[o[0], o[1], o[2]], [o[1], o[2], o[0]], [o[2], o[0], o[1]]];
    if cyc.contains(&t) {
        1.0
    } else {
        -1.0
    }
}

impl Bend {
    pub fn new(n_vertices: usize, hinges: Vec<[usize; 4]>, j: f64) -> Self {
        let mut index: HashMap<[usize; 3], usize> = HashMap::new();
        let mut tris: Vec<[usize; 3]> = Vec::new();
        let mut tri_of = |t: [usize; 3]| -> (usize, f64) {
            let mut key = t;
            key.sort_unstable();
            let id = *index.entry(key).or_insert_with(|| {
                tris.push(t);
                tris.len() - 1
            });
            (id, orientation(tris[id], t))
        };
        let mut hinge_tris = Vec::with_capacity(hinges.len());
        for &[i, jv, k, l] in &hinges {
            let (t1, s1) = tri_of([i, jv, k]);
            let (t2, s2) = tri_of([l, k, jv]);
            hinge_tris.push((t1 as u32, t2 as u32, s1 * s2));
        }
        // NOTE: number the triangles in vertex order, so that the passes walk
        // positions and normals nearly sequentially (discovery order does not).
        let nt = tris.len();
        let mut perm: Vec<usize> = (0..nt).collect();
        perm.sort_by_key(|&t| {
            let mut k = tris[t];
            k.sort_unstable();
            k
        });
        let mut new_id = vec![0u32; nt];
        for (new, &old) in perm.iter().enumerate() {
            new_id[old] = new as u32;
        }
        let tris: Vec<[usize; 3]> = perm.iter().map(|&t| tris[t]).collect();
        for h in &mut hinge_tris {
            *h = (new_id[h.0 as usize], new_id[h.1 as usize], h.2);
        }
        let mut partners = vec![[NONE; 3]; nt];
        for &(a, b, s) in &hinge_tris {
            let flag = if s < 0.0 { NEGATIVE } else { 0 };
            for (t, u) in [(a, b), (b, a)] {
                let slot = partners[t as usize].iter_mut().find(|p| **p == NONE).expect("a triangle has at most three hinges");
                *slot = u | flag;
            }
        }
        let coloring = Coloring::new(n_vertices, &tris);
        let tris = tris.iter().map(|t| t.map(|v| v as u32)).collect();
        Bend { j, hinges, tris, hinge_tris, partners, coloring, scratch: Mutex::new(Vec::new()), scratch_dual: Mutex::new(Vec::new()), linearization: KeptAt::default() }
    }

    /// Pass 1: each triangle's unit normal and `1 / |a_t|`.
    fn normals<T: Real>(&self, pos: &(impl Fn(usize) -> [T; 3] + Sync), out: &mut Vec<([T; 3], T)>) {
        out.resize(self.tris.len(), ([T::cst(0.0); 3], T::cst(0.0)));
        out.par_chunks_mut(parallel::CHUNK).enumerate().for_each(|(c, chunk)| {
            for (k, slot) in chunk.iter_mut().enumerate() {
                let t = &self.tris[c * parallel::CHUNK + k];
                let (a, b, cc) = (pos(t[0] as usize), pos(t[1] as usize), pos(t[2] as usize));
                let n = cross(sub(b, a), sub(cc, a));
                let inv = T::cst(1.0) / dot(n, n).sqrt();
                *slot = (scale(n, inv), inv);
            }
        });
    }

    /// Pass 2, for one triangle: `g_t = dE/da_t` from the normals of its
    /// hinge partners, and its share of the energy (each hinge split evenly
    /// between its two triangles).
    #[inline(always)]
    fn tri_gradient<T: Real>(&self, nrm: &[([T; 3], T)], t: usize) -> ([T; 3], T) {
        let (g, _, e) = self.tri_gradient_parts(nrm, t);
        (g, e)
    }

    /// [`Bend::tri_gradient`] with `gsum_t` (`dE/dn_t = J gsum_t`) too.
    #[inline(always)]
    fn tri_gradient_parts<T: Real>(&self, nrm: &[([T; 3], T)], t: usize) -> ([T; 3], [T; 3], T) {
        let (n, inv) = nrm[t];
        let (gsum, count) = self.partner_sum(t, |u| nrm[u].0);
        // dE/dn = J gsum; dE/da = J inv (gsum - (n . gsum) n); the hinges'
        // sum of s n . m is -n . gsum
        let ng = dot(n, gsum);
        let f = inv * self.j;
        let g = [(gsum[0] - ng * n[0]) * f, (gsum[1] - ng * n[1]) * f, (gsum[2] - ng * n[2]) * f];
        (g, gsum, (T::cst(count) + ng) * (0.5 * self.j))
    }

    /// `-sum over t's hinge partners u of s m(u)`, and their count: `gsum_t`
    /// for `m` the normals, its tangent for `m` the tangent normals.
    #[inline(always)]
    fn partner_sum<T: Real>(&self, t: usize, m: impl Fn(usize) -> [T; 3]) -> ([T; 3], f64) {
        let mut sum = [T::cst(0.0); 3];
        let mut count = 0.0;
        for &p in &self.partners[t] {
            if p == NONE {
                continue;
            }
            // branch-free: the sign's bit is data, not control flow
            let sign = 1.0 - 2.0 * (p >> 31) as f64;
            let mu = m((p & !NEGATIVE) as usize);
            count += 1.0;
            for a in 0..3 {
                sum[a] -= mu[a] * sign;
            }
        }
        (sum, count)
    }

    /// Pass 3, for one triangle `(a, b, c)`: `d(a_t . g)/dx_a = (x_b - x_c) x g`
    /// and cyclically; `emit(vertex, contribution)`.
    #[inline(always)]
    fn corners<T: Real>(&self, pos: &impl Fn(usize) -> [T; 3], t: usize, g: [T; 3], mut emit: impl FnMut(usize, [T; 3])) {
        let tri = &self.tris[t];
        let (ia, ib, ic) = (tri[0] as usize, tri[1] as usize, tri[2] as usize);
        let (a, b, c) = (pos(ia), pos(ib), pos(ic));
        // the three corners' terms sum to zero: the third is minus the others
        let (da, db) = (cross(sub(b, c), g), cross(sub(c, a), g));
        emit(ia, da);
        emit(ib, db);
        emit(ic, [-(da[0] + db[0]), -(da[1] + db[1]), -(da[2] + db[2])]);
    }

    /// Passes 2 and 3 fused, triangle by triangle in colour classes.
    fn scatter<T: Real>(
        &self,
        pos: &(impl Fn(usize) -> [T; 3] + Sync),
        nrm: &mut Vec<([T; 3], T)>,
        out: &mut [f64],
        part: impl Fn(T) -> f64 + Sync,
    ) -> f64 {
        self.normals(pos, nrm);
        let nrm = &*nrm;
        self.coloring.scatter(out, |t, sink| {
            let (g, e) = self.tri_gradient(nrm, t);
            self.corners(pos, t, g, |v, d| sink.add(v, [part(d[0]), part(d[1]), part(d[2])]));
            e.re()
        })
    }
}

impl Bend {
    /// The Hessian-vector product as the gradient's passes on dual numbers
    /// (exact, but about three times [`Term::hvp`]'s cost); the tests' reference.
    pub fn hvp_dual(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let pos = |i: usize| {
            let (p, d) = (at(x, i), at(v, i));
            [Dual::new(p[0], d[0]), Dual::new(p[1], d[1]), Dual::new(p[2], d[2])]
        };
        let mut nrm = self.scratch_dual.lock().expect("bend scratch");
        self.scatter(&pos, &mut nrm, out, |c: Dual<f64>| c.eps);
    }

    /// [`Term::hvp`] on the parts kept at `x`.
    fn hvp_kept(&self, lin: &mut Linearization, x: &[f64], v: &[f64], out: &mut [f64]) {
        // pass 1: d n_t = (d a_t - (n_t . d a_t) n_t) / |a_t|
        let nrm = &lin.nrm;
        lin.dn.resize(self.tris.len(), ([0.0; 3], 0.0));
        lin.dn.par_chunks_mut(parallel::CHUNK).enumerate().for_each(|(c, chunk)| {
            for (k, slot) in chunk.iter_mut().enumerate() {
                let t = c * parallel::CHUNK + k;
                let tri = &self.tris[t];
                let (ia, ib, ic) = (tri[0] as usize, tri[1] as usize, tri[2] as usize);
                let (a, b, cc) = (at(x, ia), at(x, ib), at(x, ic));
                let (va, vb, vc) = (at(v, ia), at(v, ib), at(v, ic));
                let da = add(cross(sub(vb, va), sub(cc, a)), cross(sub(b, a), sub(vc, va)));
                let (n, inv) = nrm[t];
                let q = inv * dot(n, da);
                *slot = ([inv * da[0] - q * n[0], inv * da[1] - q * n[1], inv * da[2] - q * n[2]], q);
            }
        });
        // passes 2 and 3: d g_t, then the corners' d((x_b - x_c) x g_t)
        let (g, dn) = (&lin.g, &lin.dn);
        self.coloring.scatter(out, |t, sink| {
            let (n, inv) = nrm[t];
            let (dnt, q) = dn[t];
            let gt = &g[t];
            let (gv, gsum) = ([gt[0], gt[1], gt[2]], [gt[3], gt[4], gt[5]]);
            let (dgsum, _) = self.partner_sum(t, |u| dn[u].0);
            // g = f (gsum - ng n), f = J / |a|: d f = -q f, and
            // d g = -q g + f (d gsum - d(ng) n - ng d n)
            let ng = dot(n, gsum);
            let dng = dot(dnt, gsum) + dot(n, dgsum);
            let f = inv * self.j;
            let dg: [f64; 3] = std::array::from_fn(|a| -q * gv[a] + f * (dgsum[a] - dng * n[a] - ng * dnt[a]));
            let tri = &self.tris[t];
            let (ia, ib, ic) = (tri[0] as usize, tri[1] as usize, tri[2] as usize);
            let (a, b, c) = (at(x, ia), at(x, ib), at(x, ic));
            let (va, vb, vc) = (at(v, ia), at(v, ib), at(v, ic));
            let da = add(cross(sub(b, c), dg), cross(sub(vb, vc), gv));
            let db = add(cross(sub(c, a), dg), cross(sub(vc, va), gv));
            sink.add(ia, da);
            sink.add(ib, db);
            sink.add(ic, [-(da[0] + db[0]), -(da[1] + db[1]), -(da[2] + db[2])]);
            0.0
        });
    }
}

impl Term for Bend {
    fn kind(&self) -> TermKind {
        TermKind::Bend
    }

    fn energy(&self, x: &[f64]) -> f64 {
        let mut nrm = self.scratch.lock().expect("bend scratch");
        self.normals(&|v| at(x, v), &mut nrm);
        let nrm = &*nrm;
        parallel::sum(self.hinge_tris.len(), |h| {
            let (a, b, s) = self.hinge_tris[h];
            self.j * (1.0 - s * dot(nrm[a as usize].0, nrm[b as usize].0))
        })
    }

    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        for &[i, j, k, l] in &self.hinges {
            let e = hinge::energy(self.j, [at(x, i), at(x, j), at(x, k), at(x, l)]);
            // the hinge's energy lives on its shared edge j-k
            out[j] += 0.5 * e;
            out[k] += 0.5 * e;
        }
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        let mut nrm = self.scratch.lock().expect("bend scratch");
        self.scatter(&|v: usize| at(x, v), &mut nrm, grad, |c: f64| c)
    }

    /// NOTE: the tangent of the gradient's passes written out in f64, on
    /// the state's parts kept in a [`Linearization`]: a repeated product
    /// costs no square root or division (2.3x faster than the dual-number
    /// pass, [`Bend::hvp_dual`], which the tests compare it with, at R = 290.7).
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let refresh = |lin: &mut Linearization| {
            self.normals(&|i| at(x, i), &mut lin.nrm);
            let nrm = &lin.nrm;
            lin.g.resize(self.tris.len(), [0.0; 6]);
            lin.g.par_chunks_mut(parallel::CHUNK).enumerate().for_each(|(c, chunk)| {
                for (k, slot) in chunk.iter_mut().enumerate() {
                    let (g, gsum, _) = self.tri_gradient_parts(nrm, c * parallel::CHUNK + k);
                    *slot = [g[0], g[1], g[2], gsum[0], gsum[1], gsum[2]];
                }
            });
        };
        self.linearization.with(x, refresh, |lin| self.hvp_kept(lin, x, v, out));
    }

    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink) {
        parallel::blocks(self.hinges.len(), out, |h, out| {
            let q = self.hinges[h];
            let p = q.map(|v| at(x, v));
            // the 12x12 element Hessian from one gradient kernel carrying the
            // 12 directions e_(s,a) at once: column (s, a) in eps[3 s + a]
            let mut pd = [[DualN::<12>::konst(0.0); 3]; 4];
            for s in 0..4 {
                for a in 0..3 {
                    pd[s][a] = DualN::seed(p[s][a], 3 * s + a);
                }
            }
            let (_, g) = hinge::energy_gradient(self.j, pd);
            let mut hm = [[[[0.0; 3]; 3]; 4]; 4]; // hm[row vertex][col vertex][r][c]
            for (t, gt) in g.iter().enumerate() {
                for r in 0..3 {
                    for s in 0..4 {
                        for a in 0..3 {
                            hm[t][s][r][a] = gt[r].eps[3 * s + a];
                        }
                    }
                }
            }
            for t in 0..4 {
                for s in 0..4 {
                    push_block(out, q[t], q[s], &hm[t][s]);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::disk::lattice_disk;
    use crate::rng::SplitMix64;

    #[test]
    fn triangle_evaluation_equals_hinge_by_hinge() {
        let disk = lattice_disk(6.0, 1.0);
        let t = disk.topology();
        let mut rng = SplitMix64::new(4);
        let x: Vec<f64> = disk.sites.iter().flat_map(|p| [p[0], p[1], 0.0]).map(|c| c + 0.2 * rng.uniform_pm1()).collect();
        // hinges with both orientations of their triangles, as a LAMMPS file may list them
        let mut hinges = t.hinges.clone();
        for h in hinges.iter_mut().step_by(3) {
            *h = [h[3], h[2], h[1], h[0]];
        }
        let bend = Bend::new(disk.sites.len(), hinges.clone(), 2850.0);
        let mut g = vec![0.0; x.len()];
        let e = bend.energy_gradient(&x, &mut g);
        let mut e_ref = 0.0;
        let mut g_ref = vec![0.0; x.len()];
        for q in &hinges {
            let (eh, gh) = hinge::energy_gradient(2850.0, q.map(|v| at(&x, v)));
            e_ref += eh;
            for s in 0..4 {
                for a in 0..3 {
                    g_ref[3 * q[s] + a] += gh[s][a];
                }
            }
        }
        assert!((e - e_ref).abs() < 1e-10 * e_ref && (bend.energy(&x) - e_ref).abs() < 1e-10 * e_ref);
        let gmax = g_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in g.iter().zip(&g_ref) {
            assert!((a - b).abs() < 1e-10 * gmax);
        }
    }

    #[test]
    fn the_kept_linearization_gives_the_dual_number_product_at_each_state() {
        let disk = lattice_disk(6.0, 1.0);
        let t = disk.topology();
        let mut rng = SplitMix64::new(9);
        let mut hinges = t.hinges.clone();
        for h in hinges.iter_mut().step_by(4) {
            *h = [h[3], h[2], h[1], h[0]];
        }
        let bend = Bend::new(disk.sites.len(), hinges, 2850.0);
        let flat: Vec<f64> = disk.sites.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
        // two states, each visited twice with new directions: the kept
        // parts must follow the state, not the first one seen
        let x1: Vec<f64> = flat.iter().map(|c| c + 0.3 * rng.uniform_pm1()).collect();
        let x2: Vec<f64> = flat.iter().map(|c| c + 0.3 * rng.uniform_pm1()).collect();
        for (k, x) in [&x1, &x1, &x2, &x1, &x2].into_iter().enumerate() {
            let v: Vec<f64> = (0..x.len()).map(|_| rng.uniform_pm1()).collect();
            let (mut h, mut h_ref) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            // the last product while the kept parts are held elsewhere (a
            // nested parallel loop): computed apart, not waited for
            let held = (k == 4).then(|| bend.linearization.hold());
            bend.hvp(x, &v, &mut h);
            drop(held);
            bend.hvp_dual(x, &v, &mut h_ref);
            let scale = h_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 1.0);
            for (a, b) in h.iter().zip(&h_ref) {
                assert!((a - b).abs() < 1e-12 * scale, "{a} against {b}");
            }
        }
    }
}
