//! `dcone bench eval`: median times of energy+gradient and of one
//! Hessian-vector product, optionally against LAMMPS' force evaluation of
//! the same configuration measured in the same run.
use super::cli::BenchEvalArgs;
use super::export::export;
use super::load_model;
use crate::io::lammps_run::{loop_time, run_lmp};
use crate::io::{lammps_script, write_atomic};
use crate::rng::SplitMix64;
use serde::Serialize;
use std::time::Instant;

#[derive(Serialize)]
pub struct BenchEvalReport {
    pub n_vertices: usize,
    pub threads: usize,
    pub repeat: usize,
    pub energy_gradient_ms: f64,
    /// The Hessian-vector product repeated at one state (what an inner CG
    /// or a Lanczos run does: the terms keep the state's parts).
    pub hvp_ms: f64,
    /// The first Hessian-vector product at a new state (which computes them).
    pub hvp_new_state_ms: f64,
    pub energy_ms: f64,
    /// Sheet-sheet pairs within the cutoff at this configuration.
    pub n_contacts: usize,
    /// Energy+gradient time of each term alone (ms, medians).
    pub terms_ms: std::collections::BTreeMap<&'static str, f64>,
    /// The Hessian-vector product of each term alone, repeated at one state
    /// as `hvp_ms` (ms, medians; their sum leaves out the zeroing of the product).
    pub hvp_terms_ms: std::collections::BTreeMap<&'static str, f64>,
    /// The second-order kernels at this configuration (ms, medians): the
    /// terms' 3x3 Hessian blocks alone, the assembled sparse Hessian (blocks
    /// included), its numeric Cholesky (the symbolic analysis kept), one solve.
    pub hessian_blocks_ms: f64,
    pub assembly_ms: f64,
    pub factorization_ms: f64,
    pub solve_ms: f64,
    /// Nonzeros of the assembled Hessian and of its Cholesky factor.
    pub hessian_nnz: usize,
    pub factor_nnz: usize,
    /// LAMMPS time per force evaluation (`run N` / N), when `--lammps`.
    pub lammps_ms: Option<f64>,
    /// LAMMPS' time over dcone's energy+gradient timed right before it (a
    /// round's own timing, not `energy_gradient_ms`); with `--rounds`, the
    /// median of the rounds' ratios (the upper of the two middle ones for
    /// an even count, as for every median here).
    pub speedup_vs_lammps: Option<f64>,
    /// With `--lammps`, each round's `[energy_gradient_ms, lammps_ms]`,
    /// timed one right after the other.
    pub lammps_rounds: Vec<[f64; 2]>,
    /// LAMMPS' fastest round over dcone's fastest (contention on a shared
    /// machine only slows a kernel down, so the fastest round is the nearest
    /// to each code's own speed).
    pub speedup_fastest: Option<f64>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn time_ms(repeat: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    median(
        (0..repeat.max(1))
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

pub fn run_eval(a: BenchEvalArgs) -> anyhow::Result<()> {
    let (scene, model, x) = load_model(&a.config.scene, a.config.lammps_data.as_deref(), a.config.force)?;
    model.check_start(&x)?;
    let n = x.len();
    let mut g = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut rng = SplitMix64::new(3);
    let v: Vec<f64> = (0..n).map(|_| rng.uniform_pm1()).collect();
    let energy_gradient_ms = time_ms(a.repeat, || {
        std::hint::black_box(model.energy_gradient(&x, &mut g));
    });
    let hvp_ms = time_ms(a.repeat, || model.hvp(&x, &v, &mut out));
    // two states taken in turn, so that each product is at a new one
    let x_other: Vec<f64> = x.iter().zip(&v).map(|(p, d)| p + 1e-9 * d).collect();
    let mut turn = false;
    let hvp_new_state_ms = time_ms(a.repeat, || {
        turn = !turn;
        model.hvp(if turn { &x_other } else { &x }, &v, &mut out)
    });
    let energy_ms = time_ms(a.repeat, || {
        std::hint::black_box(model.energy(&x));
    });
    let n_contacts =
        model.term(crate::energy::TermKind::SelfAvoid).and_then(|t| t.pair_stats(&x)).map_or(0, |s| s.2);
    let (mut terms_ms, mut hvp_terms_ms) = (std::collections::BTreeMap::new(), std::collections::BTreeMap::new());
    for t in &model.terms {
        terms_ms.insert(t.kind().key(), time_ms(a.repeat, || {
            std::hint::black_box(t.energy_gradient(&x, &mut g));
        }));
        hvp_terms_ms.insert(t.kind().key(), time_ms(a.repeat, || t.hvp(&x, &v, &mut out)));
    }
    // the second-order kernels (force control, tip on the axis)
    let p = crate::minimize::Problem::new(&model, crate::minimize::TipMode::Axis);
    let mut blocks = Vec::new();
    let hessian_blocks_ms = time_ms(a.repeat, || {
        blocks.clear();
        for t in &model.terms {
            t.hessian_blocks(&x, &mut blocks);
        }
    });
    let assembly_ms = time_ms(a.repeat, || {
        std::hint::black_box(p.hessian(&x));
    });
    let mut h = p.hessian(&x);
    let mut chol = crate::sparse_cholesky::Cholesky::default();
    // the shift Newton would use here (0 where the Hessian is definite)
    let mu_min = 1e-12 * crate::minimize::newton::diagonal_scale(&h);
    let shift = crate::minimize::newton::factor_shifted(&p, &mut chol, &mut h, 0.0, mu_min, &x).ok_or_else(|| anyhow::anyhow!("no shift made the Hessian factorizable"))?;
    let factorization_ms = time_ms(a.repeat, || {
        std::hint::black_box(chol.factor(&mut h, shift, &x));
    });
    let mut b = v.clone();
    let solve_ms = time_ms(a.repeat, || {
        b.copy_from_slice(&v);
        chol.solve(&mut b);
    });
    let (hessian_nnz, factor_nnz) = (h.val().len(), chol.factor_nnz());
    let mut rounds: Vec<[f64; 2]> = Vec::new();
    if a.lammps {
        let dir = std::env::temp_dir().join(format!("dcone-bench-{}", std::process::id()));
        export(&scene, &model, &x, &dir, "dcone bench")?;
        let steps = a.repeat.max(1);
        write_atomic(&dir.join("in.bench"), &lammps_script::bench_script(steps))?;
        for _ in 0..a.rounds {
            // dcone's energy and gradient, then LAMMPS' loop, back to back
            let ours = time_ms(a.repeat, || {
                std::hint::black_box(model.energy_gradient(&x, &mut g));
            });
            let log = run_lmp(&dir, "in.bench")?;
            let secs = loop_time(&log).ok_or_else(|| anyhow::anyhow!("no `Loop time` in {}/log.lammps", dir.display()))?;
            rounds.push([ours, secs * 1e3 / steps as f64]);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    // one round: its times; more: the medians of each and of the ratios
    let lammps_ms = (!rounds.is_empty()).then(|| median(rounds.iter().map(|r| r[1]).collect()));
    let speedup_vs_lammps = (!rounds.is_empty()).then(|| median(rounds.iter().map(|r| r[1] / r[0]).collect()));
    let fastest = |k: usize| rounds.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min);
    let speedup_fastest = (!rounds.is_empty()).then(|| fastest(1) / fastest(0));
    let r = BenchEvalReport {
        n_vertices: model.n_vertices(),
        threads: rayon::current_num_threads(),
        repeat: a.repeat,
        energy_gradient_ms,
        hvp_ms,
        hvp_new_state_ms,
        energy_ms,
        n_contacts,
        terms_ms,
        hvp_terms_ms,
        hessian_blocks_ms,
        assembly_ms,
        factorization_ms,
        solve_ms,
        hessian_nnz,
        factor_nnz,
        lammps_ms,
        speedup_vs_lammps,
        lammps_rounds: rounds,
        speedup_fastest,
    };
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} vertices, {} threads, {} contacts: energy+gradient {:.3} ms, hvp {:.3} ms ({:.3} ms at a new state), energy {:.3} ms (medians of {})",
            r.n_vertices, r.threads, r.n_contacts, r.energy_gradient_ms, r.hvp_ms, r.hvp_new_state_ms, r.energy_ms, r.repeat
        );
        let listed = |m: &std::collections::BTreeMap<&str, f64>| m.iter().map(|(k, v)| format!("{k} {v:.3} ms")).collect::<Vec<_>>().join(", ");
        println!("energy+gradient per term: {}", listed(&r.terms_ms));
        println!("hvp per term: {}", listed(&r.hvp_terms_ms));
        println!(
            "Hessian blocks {:.3} ms, assembly (blocks included) {:.3} ms ({} nonzeros), numeric Cholesky {:.3} ms ({} nonzeros in the factor), solve {:.3} ms",
            r.hessian_blocks_ms, r.assembly_ms, r.hessian_nnz, r.factorization_ms, r.factor_nnz, r.solve_ms
        );
        if r.lammps_rounds.len() > 1 {
            let each: Vec<String> = r.lammps_rounds.iter().map(|[d, l]| format!("{d:.2}/{l:.2} ms {:.2}x", l / d)).collect();
            println!("rounds (dcone energy+gradient / LAMMPS force evaluation): {}", each.join(", "));
        }
        if let (Some(l), Some(s)) = (r.lammps_ms, r.speedup_vs_lammps) {
            let of = if r.lammps_rounds.len() > 1 { format!(" (medians of {} rounds)", r.lammps_rounds.len()) } else { String::new() };
            println!("LAMMPS force evaluation {l:.3} ms per step: {}{of}", speed_words(s));
            if let (true, Some(f)) = (r.lammps_rounds.len() > 1, r.speedup_fastest) {
                println!("fastest rounds: {}", speed_words(f));
            }
        }
    }
    Ok(())
}

/// "dcone is 2.00x faster" or "dcone is 1.56x slower" for a time ratio `s` = LAMMPS / dcone.
pub fn speed_words(s: f64) -> String {
    if s.is_nan() {
        "LAMMPS not timed".into()
    } else if s >= 1.0 {
        format!("dcone is {s:.2}x faster")
    } else {
        format!("dcone is {:.2}x slower", 1.0 / s)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn slower_is_not_called_faster() {
        assert_eq!(super::speed_words(2.0), "dcone is 2.00x faster");
        assert_eq!(super::speed_words(0.64), "dcone is 1.56x slower");
        assert_eq!(super::speed_words(f64::NAN), "LAMMPS not timed");
    }
}
