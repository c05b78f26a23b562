//! Finite-difference checks of every term and of the whole model: gradient
//! against energy, Hessian-vector product against gradient, assembled
//! Hessian against the Hessian-vector product. Configurations: flat with
//! noise and ring contacts, a smooth cone, a fold with many self-contacts,
//! a generated cone mesh, and the smooth ring.
mod common;
use common::*;
use dcone::energy::Term;
use dcone::testing::check_term;
use dcone::Model;

const H: f64 = 1e-5;

fn check_all_terms(label: &str, model: &Model, x: &[f64]) {
    assert!(!model.terms.is_empty());
    for t in &model.terms {
        for seed in 1..=2 {
            let r = check_term(t.as_ref(), x, seed, H);
            println!("{label} {:?} seed {seed}: {r:?}", t.kind());
            assert!(r.gradient < 1e-7, "{label} {:?}: gradient vs energy {:e}", t.kind(), r.gradient);
            assert!(r.hvp < 1e-6, "{label} {:?}: hvp vs gradient {:e}", t.kind(), r.hvp);
            assert!(r.assembled < 1e-12, "{label} {:?}: assembled Hessian vs hvp {:e}", t.kind(), r.assembled);
        }
        // the per-vertex shares (the energy density maps) add up to the energy
        let mut shares = vec![0.0; x.len() / 3];
        t.vertex_energies(x, &mut shares);
        let (sum, e) = (shares.iter().sum::<f64>(), t.energy(x));
        println!("{label} {:?}: vertex shares {sum:.15e} energy {e:.15e}", t.kind());
        assert!((sum - e).abs() <= 1e-12 * e.abs().max(1e-300) + 1e-300, "{label} {:?}: vertex shares sum to {sum:e}, energy {e:e}", t.kind());
        assert!(shares.iter().all(|s| s.is_finite() && *s >= -1e-12 * e.abs()), "{label} {:?}: a negative share", t.kind());
    }
}

/// The whole model (all terms and the load) as one term.
struct Whole<'a>(&'a Model);
impl Term for Whole<'_> {
    fn kind(&self) -> dcone::energy::TermKind {
        dcone::energy::TermKind::Load
    }
    fn energy(&self, x: &[f64]) -> f64 {
        self.0.energy(x)
    }
    fn energy_gradient(&self, x: &[f64], g: &mut [f64]) -> f64 {
        let mut own = vec![0.0; x.len()];
        let e = self.0.energy_gradient(x, &mut own);
        g.iter_mut().zip(&own).for_each(|(a, b)| *a += b);
        e
    }
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let mut own = vec![0.0; x.len()];
        self.0.hvp(x, v, &mut own);
        out.iter_mut().zip(&own).for_each(|(a, b)| *a += b);
    }
    fn hessian_blocks(&self, x: &[f64], out: &mut dyn dcone::energy::BlockSink) {
        for t in &self.0.terms {
            t.hessian_blocks(x, out);
        }
    }
    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        for (_, v) in self.0.vertex_energies(x) {
            out.iter_mut().zip(&v).for_each(|(a, b)| *a += b);
        }
    }
}

fn check_whole(label: &str, model: &Model, x: &[f64]) {
    let r = check_term(&Whole(model), x, 9, H);
    println!("{label} whole model: {r:?}");
    assert!(r.gradient < 1e-7 && r.hvp < 1e-6 && r.assembled < 1e-12, "{label} whole model: {r:?}");
    // the terms' blocks make a symmetric Hessian (the assembly stores its
    // lower triangle only, so the check is on the blocks as emitted)
    let mut blocks = Vec::new();
    Whole(model).hessian_blocks(x, &mut blocks);
    let n = x.len();
    let mut dense_t = vec![vec![0.0; n]; n];
    for b in &blocks {
        for r in 0..3 {
            for c in 0..3 {
                dense_t[3 * b.row as usize + r][3 * b.col as usize + c] += b.m[r][c];
            }
        }
    }
    let mut asym: f64 = 0.0;
    let mut big: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            asym = asym.max((dense_t[i][j] - dense_t[j][i]).abs());
            big = big.max(dense_t[i][j].abs());
        }
    }
    assert!(asym <= 1e-12 * big, "{label}: Hessian asymmetry {asym} of {big}");
}

#[test]
fn reference_cases_all_terms() {
    let sc = scene("radius = 20.0", "");
    for case in CASES {
        let (mut model, x) = case_model(case, &sc);
        model.set_force(100.0);
        check_all_terms(case, &model, &x);
    }
}

#[test]
fn contacts_are_exercised() {
    // the checks above are only meaningful if contacts exist
    let sc = scene("radius = 20.0", "");
    let (model, x) = case_model("c_fold", &sc);
    let e = model.energies(&x, None);
    assert!(e.self_avoid > 1e3 && e.hole > 0.0, "{e:?}");
    let (model, x) = case_model("a_flat_noise", &sc);
    assert!(model.energies(&x, None).hole > 1.0);
}

#[test]
fn whole_model_small_sheets() {
    // small sheets keep the dense symmetry check cheap
    let sc = scene_with_hole("radius = 5.0", "[initial]\nshape = \"fold\"\nnoise = 0.03\nz0 = 0.3\n", 3.0);
    let (mut model, x) = generated(&sc);
    model.set_force(250.0);
    assert!(model.energies(&x, None).self_avoid > 0.0);
    check_all_terms("fold R=5", &model, &x);
    check_whole("fold R=5", &model, &x);
}

#[test]
fn generated_cone_mesh() {
    // apex below the ring plane so that the cone passes through the ring
    let sc = scene_with_hole("shape = \"cone\"\nradius = 12.0\ndeficit_deg = 135.0", "[initial]\nnoise = 0.02\nz0 = -3.4\n", 4.0);
    let (model, x) = generated(&sc);
    assert!(model.energies(&x, None).hole > 0.0, "the cone must touch the ring");
    check_all_terms("cone R=12", &model, &x);
}

#[test]
fn smooth_ring_derivatives() {
    let sc = scene("radius = 20.0", "");
    let mut sc = sc;
    sc.hole.as_mut().unwrap().model = dcone::scene::HoleModel::Smooth;
    let (model, x) = case_model("a_flat_noise", &sc);
    let hole = model.term(dcone::energy::TermKind::Hole).unwrap();
    assert!(hole.energy(&x) > 1.0);
    for seed in 1..=3 {
        let r = check_term(hole, &x, seed, H);
        println!("smooth ring: {r:?}");
        assert!(r.gradient < 1e-7 && r.hvp < 1e-6 && r.assembled < 1e-12, "{r:?}");
    }
}
