//! Initial positions: flat, folded, and a seeded random perturbation.
use crate::rng::SplitMix64;

/// The flat sheet at height `z0`.
pub fn flat(sites: &[[f64; 2]], z0: f64) -> Vec<f64> {
    sites.iter().flat_map(|p| [p[0], p[1], z0]).collect()
}

/// The half `x > 0` folded over on top of the half `x < 0` around a half
/// cylinder of radius `r_fold` (layer gap `2 r_fold`): a contact-rich state.
pub fn folded(sites: &[[f64; 2]], z0: f64, r_fold: f64) -> Vec<f64> {
    let arc = std::f64::consts::PI * r_fold;
    sites
        .iter()
        .flat_map(|p| {
            let (x, y) = (p[0], p[1]);
            if x <= 0.0 {
                [x, y, z0]
            } else if x < arc {
                let a = x / r_fold;
                [r_fold * a.sin(), y, z0 + r_fold * (1.0 - a.cos())]
            } else {
                [-(x - arc), y, z0 + 2.0 * r_fold]
            }
        })
        .collect()
}

/// Adds uniform noise in `[-amplitude, amplitude]` to every coordinate, in
/// vertex order, from `seed`. Vertices in `keep_on_axis` keep x and y (the
/// tip stays on the axis).
pub fn perturb(x: &mut [f64], amplitude: f64, seed: u64, keep_on_axis: &[usize]) {
    if amplitude == 0.0 {
        return;
    }
    let mut rng = SplitMix64::new(seed);
    for (i, c) in x.iter_mut().enumerate() {
        let u = rng.uniform_pm1();
        if i % 3 != 2 && keep_on_axis.contains(&(i / 3)) {
            continue;
        }
        *c += amplitude * u;
    }
}
