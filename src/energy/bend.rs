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
//! `d(a_t . g)/dx_a = (x_b - x_c) x g` (cyclic) per corner. The three passes
//! are written over [`Real`], so the Hessian-vector product is the same code on
//! dual numbers (exact). The assembled Hessian uses the per-hinge kernel.
use super::parallel;
use super::{push_block, Entry, Term, TermKind};
use crate::csr::Csr;
use crate::geometry::vec3::{at, cross, dot, scale, sub};
use crate::geometry::{hinge, Dual, Real};
use rayon::prelude::*;
use std::collections::HashMap;

pub struct Bend {
    pub j: f64,
    pub hinges: Vec<[usize; 4]>,
    /// Triangles in the vertex order that defines their normal.
    tris: Vec<[u32; 3]>,
    /// Per hinge: its two triangles and the sign `s`.
    hinge_tris: Vec<(u32, u32, f64)>,
    /// Per triangle: `(other triangle, s)` for each hinge it belongs to.
    tri_hinges: Csr<(u32, f64)>,
    /// Per vertex: `(triangle, corner)` for each triangle it belongs to.
    vert_tris: Csr<(u32, u8)>,
}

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
        let nt = tris.len();
        let tri_hinges = Csr::from_pairs(
            nt,
            hinge_tris.iter().flat_map(|&(a, b, s)| [(a as usize, (b, s)), (b as usize, (a, s))]).collect::<Vec<_>>(),
        );
        let vert_tris = Csr::from_pairs(
            n_vertices,
            tris.iter().enumerate().flat_map(|(t, v)| (0..3).map(move |c| (v[c], (t as u32, c as u8)))).collect::<Vec<_>>(),
        );
        let tris = tris.iter().map(|t| t.map(|v| v as u32)).collect();
        Bend { j, hinges, tris, hinge_tris, tri_hinges, vert_tris }
    }

    /// Pass 1: each triangle's unit normal and `1 / |a_t|`.
    fn normals<T: Real>(&self, pos: &(impl Fn(usize) -> [T; 3] + Sync)) -> Vec<([T; 3], T)> {
        self.tris
            .par_iter()
            .with_min_len(parallel::CHUNK)
            .map(|t| {
                let [a, b, c] = t.map(|v| pos(v as usize));
                let n = cross(sub(b, a), sub(c, a));
                let inv = T::cst(1.0) / dot(n, n).sqrt();
                (scale(n, inv), inv)
            })
            .collect()
    }

    /// Pass 2: `g_t = dE/da_t` per triangle, and its share of the energy
    /// (each hinge split evenly between its two triangles).
    fn tri_gradients<T: Real>(&self, nrm: &[([T; 3], T)]) -> Vec<([T; 3], T)> {
        (0..self.tris.len())
            .into_par_iter()
            .with_min_len(parallel::CHUNK)
            .map(|t| {
                let (n, inv) = nrm[t];
                let mut gsum = [T::cst(0.0); 3];
                let mut cs = T::cst(0.0);
                let mut count = 0.0;
                for &(u, s) in self.tri_hinges.row(t) {
                    let m = scale(nrm[u as usize].0, T::cst(s));
                    cs += dot(n, m);
                    count += 1.0;
                    for a in 0..3 {
                        gsum[a] -= m[a];
                    }
                }
                // dE/dn = J gsum; dE/da = J inv (gsum - (n . gsum) n)
                let ng = dot(n, gsum);
                let g = [0, 1, 2].map(|a| (gsum[a] - ng * n[a]) * inv * self.j);
                (g, (T::cst(count) - cs) * (0.5 * self.j))
            })
            .collect()
    }

    /// Pass 3: the gradient at vertex `i` from its triangles.
    #[inline(always)]
    fn vertex<T: Real>(&self, pos: &impl Fn(usize) -> [T; 3], gt: &[([T; 3], T)], i: usize) -> [T; 3] {
        let mut s = [T::cst(0.0); 3];
        for &(t, c) in self.vert_tris.row(i) {
            let tri = self.tris[t as usize];
            let next = pos(tri[(c as usize + 1) % 3] as usize);
            let prev = pos(tri[(c as usize + 2) % 3] as usize);
            let d = cross(sub(next, prev), gt[t as usize].0);
            for a in 0..3 {
                s[a] += d[a];
            }
        }
        s
    }
}

impl Term for Bend {
    fn kind(&self) -> TermKind {
        TermKind::Bend
    }

    fn energy(&self, x: &[f64]) -> f64 {
        let nrm = self.normals(&|v| at(x, v));
        parallel::sum(self.hinge_tris.len(), |h| {
            let (a, b, s) = self.hinge_tris[h];
            self.j * (1.0 - s * dot(nrm[a as usize].0, nrm[b as usize].0))
        })
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        let pos = |v: usize| at(x, v);
        let gt = self.tri_gradients(&self.normals(&pos));
        parallel::per_vertex_add(grad, |i| self.vertex(&pos, &gt, i));
        parallel::sum(gt.len(), |t| gt[t].1)
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let pos = |i: usize| {
            let (p, d) = (at(x, i), at(v, i));
            [Dual::new(p[0], d[0]), Dual::new(p[1], d[1]), Dual::new(p[2], d[2])]
        };
        let gt = self.tri_gradients(&self.normals(&pos));
        parallel::per_vertex_add(out, |i| self.vertex(&pos, &gt, i).map(|c| c.eps));
    }

    fn hessian_triplets(&self, x: &[f64], out: &mut Vec<Entry>) {
        parallel::triplets(self.hinges.len(), out, |h, out| {
            let q = self.hinges[h];
            let p = q.map(|v| at(x, v));
            // column (s, a) of the 12x12 element Hessian: gradient along e_(s,a)
            let mut hm = [[[[0.0; 3]; 3]; 4]; 4]; // hm[row vertex][col vertex][r][c]
            for s in 0..4 {
                for a in 0..3 {
                    let mut pd = p.map(|v| v.map(Dual::konst));
                    pd[s][a].eps = 1.0;
                    let (_, g) = hinge::energy_gradient(self.j, pd);
                    for (t, gt) in g.iter().enumerate() {
                        for r in 0..3 {
                            hm[t][s][r][a] = gt[r].eps;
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
}
