//! Deterministic parallel loops shared by the terms.
//!
//! Work is cut into chunks of a fixed size (independent of the thread count);
//! each chunk is summed in order and the chunk sums are added sequentially.
use super::{Block, BlockSink};
use rayon::prelude::*;

/// Vertices (or elements) per parallel chunk.
pub const CHUNK: usize = 512;

/// Sum of `f(i)` for `i < n`, bit-identical for any thread count.
pub fn sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let n_chunks = n.div_ceil(CHUNK);
    let parts: Vec<f64> = (0..n_chunks)
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    parts.iter().sum()
}

/// For each vertex `i` (in parallel), `f(i)` returns an energy share and a
/// gradient share; the gradient is added to `grad[3i..3i+3]` and the energy
/// shares are summed deterministically.
pub fn per_vertex(grad: &mut [f64], f: impl Fn(usize) -> (f64, [f64; 3]) + Sync) -> f64 {
    let parts: Vec<f64> = grad
        .par_chunks_mut(3 * CHUNK)
        .enumerate()
        .map(|(c, gs)| {
            let mut e = 0.0;
            for (k, g) in gs.chunks_exact_mut(3).enumerate() {
                let (ei, gi) = f(c * CHUNK + k);
                e += ei;
                // the contact terms' shares are zero at most vertices: no
                // read-modify-write of the gradient there (adding zero
                // changes nothing but the sign of a zero)
                if gi != [0.0; 3] {
                    g[0] += gi[0];
                    g[1] += gi[1];
                    g[2] += gi[2];
                }
            }
            e
        })
        .collect();
    parts.iter().sum()
}

/// For each vertex `i` (in parallel) adds `f(i)` to `out[3i..3i+3]`.
pub fn per_vertex_add(out: &mut [f64], f: impl Fn(usize) -> [f64; 3] + Sync) {
    out.par_chunks_mut(3 * CHUNK).enumerate().for_each(|(c, os)| {
        for (k, o) in os.chunks_exact_mut(3).enumerate() {
            let v = f(c * CHUNK + k);
            if v != [0.0; 3] {
                o[0] += v[0];
                o[1] += v[1];
                o[2] += v[2];
            }
        }
    });
}

/// Sends `out` the blocks that `f(i, out)` appends for each `i < n`, in
/// order: the chunks are computed in parallel a few per thread at a time, and
/// each is handed on and dropped, so that no more than those few are held.
pub fn blocks(n: usize, out: &mut dyn BlockSink, f: impl Fn(usize, &mut Vec<Block>) + Sync) {
    let n_chunks = n.div_ceil(CHUNK);
    let wave = 8 * rayon::current_num_threads().max(1);
    for first in (0..n_chunks).step_by(wave) {
        let parts: Vec<Vec<Block>> = (first..(first + wave).min(n_chunks))
            .into_par_iter()
            .map(|c| {
                let mut v = Vec::new();
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    f(i, &mut v);
                }
                v
            })
            .collect();
        for p in &parts {
            out.put(p);
        }
    }
}
