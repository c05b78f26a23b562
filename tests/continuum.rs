//! Continuum limits of the lattice model (Seung & Nelson 1988).
mod common;
use dcone::energy::bend::Bend;
use dcone::energy::stretch::Stretch;
use dcone::energy::Term;
use dcone::mesh::disk::lattice_disk;

/// Energy per area of the bulk hinges of a disk bent onto a cylinder.
fn cylinder_energy_density(rc: f64) -> f64 {
    let d = 1.0;
    let disk = lattice_disk(30.0, d);
    let t = disk.topology();
    let x: Vec<f64> = disk.sites.iter().flat_map(|p| [rc * (p[0] / rc).sin(), p[1], rc * (1.0 - (p[0] / rc).cos())]).collect();
    let j = 2850.0;
    // average per edge orientation, so unequal counts cannot bias the mean
    let mut sum = [0.0; 3];
    let mut cnt = [0usize; 3];
    for h in &t.hinges {
        let (a, b) = (disk.sites[h[1]], disk.sites[h[2]]);
        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        if mid[0].hypot(mid[1]) > 15.0 {
            continue;
        }
        let ang = (b[1] - a[1]).atan2(b[0] - a[0]).rem_euclid(std::f64::consts::PI);
        let class = ((ang / (std::f64::consts::PI / 3.0)).round() as usize) % 3;
        let bend = Bend::new(disk.sites.len(), vec![*h], j);
        sum[class] += bend.energy(&x);
        cnt[class] += 1;
    }
    let mean = (0..3).map(|c| sum[c] / cnt[c] as f64).sum::<f64>() / 3.0;
    let area_per_edge = 3f64.sqrt() / 6.0 * d * d;
    mean / area_per_edge
}

#[test]
fn bending_a_cylinder_gives_b_equal_sqrt3_over_2_j() {
    let j = 2850.0;
    let b_continuum = 3f64.sqrt() / 2.0 * j;
    let mut last_err = f64::INFINITY;
    for rc in [10.0, 20.0, 40.0] {
        let w = cylinder_energy_density(rc);
        let b = 2.0 * rc * rc * w;
        let err = (b - b_continuum).abs() / b_continuum;
        println!("Rc = {rc}: B = {b:.4} vs (sqrt 3 / 2) J = {b_continuum:.4}, relative error {err:.2e}");
        assert!(err < 1e-2, "Rc = {rc}: B = {b}, expected {b_continuum} within 1%");
        assert!(err < last_err, "the error must shrink as the cylinder flattens");
        last_err = err;
    }
}

/// Energy per area of the bulk bonds of a disk under the affine strain `eps`.
fn strain_energy_density(eps: [[f64; 2]; 2], k: f64) -> f64 {
    let d = 2f64.powf(1.0 / 6.0);
    let disk = lattice_disk(30.0, d);
    let t = disk.topology();
    let x: Vec<f64> = disk
        .sites
        .iter()
        .flat_map(|p| {
            [p[0] + eps[0][0] * p[0] + eps[0][1] * p[1], p[1] + eps[1][0] * p[0] + eps[1][1] * p[1], 0.0]
        })
        .collect();
    let mut sum = [0.0; 3];
    let mut cnt = [0usize; 3];
    for b in &t.bonds {
        let (p, q) = (disk.sites[b[0]], disk.sites[b[1]]);
        if ((p[0] + q[0]) / 2.0).hypot((p[1] + q[1]) / 2.0) > 15.0 {
            continue;
        }
        let ang = (q[1] - p[1]).atan2(q[0] - p[0]).rem_euclid(std::f64::consts::PI);
        let class = ((ang / (std::f64::consts::PI / 3.0)).round() as usize) % 3;
        sum[class] += Stretch::new(disk.sites.len(), &[*b], &[d], k).energy(&x);
        cnt[class] += 1;
    }
    let mean = (0..3).map(|c| sum[c] / cnt[c] as f64).sum::<f64>() / 3.0;
    mean / (3f64.sqrt() / 6.0 * d * d)
}

#[test]
fn stretching_gives_young_modulus_2k_over_sqrt3_and_poisson_one_third() {
    let k = 5.7e5;
    let e = 1e-4;
    // w = lambda/2 (tr eps)^2 + mu eps:eps
    let w_uni = strain_energy_density([[e, 0.0], [0.0, 0.0]], k); // (lambda/2 + mu) e^2
    let w_bi = strain_energy_density([[e, 0.0], [0.0, e]], k); // 2 (lambda + mu) e^2
    let w_uni_y = strain_energy_density([[0.0, 0.0], [0.0, e]], k);
    let w_shear = strain_energy_density([[0.0, e], [e, 0.0]], k); // 2 mu e^2
    let l2m = 2.0 * w_uni / (e * e);
    let lm = w_bi / (2.0 * e * e);
    let mu = l2m - lm;
    let lambda = lm - mu;
    let y = 4.0 * mu * (lambda + mu) / (lambda + 2.0 * mu);
    let nu = lambda / (lambda + 2.0 * mu);
    let y_expected = 2.0 * k / 3f64.sqrt();
    println!("Y = {y:.6e} (2k/sqrt3 = {y_expected:.6e}), nu = {nu:.6}, mu from shear {:.6e} vs {mu:.6e}", w_shear / (2.0 * e * e));
    assert!((y - y_expected).abs() < 1e-2 * y_expected, "Y = {y}, expected {y_expected}");
    assert!((nu - 1.0 / 3.0).abs() < 1e-2 / 3.0, "nu = {nu}, expected 1/3");
    // isotropy: x and y uniaxial strains cost the same, and shear gives the same mu
    assert!((w_uni - w_uni_y).abs() < 1e-3 * w_uni);
    assert!((w_shear / (2.0 * e * e) - mu).abs() < 1e-2 * mu);
}
