//! How far a shape is from axisymmetric: the azimuthal Fourier spectrum of a
//! field on the sheet (the height z, or a mode's z component), ring by ring.
//!
//! Vertices are binned by their radius in the reference (start) disk, one
//! lattice spacing per bin; in each bin the axisymmetric part `a + b r` is
//! fitted and removed, and the residual is projected on `cos m theta`,
//! `sin m theta` for `m = 1..=12`. `amplitude[m]` is the RMS over bins of the
//! amplitude of that harmonic (a pure `A cos(m theta)` field gives `A`). The
//! triangular lattice itself has six-fold symmetry, so an axisymmetric state
//! on it carries small `m = 6, 12` harmonics: the `asymmetry` sums all other
//! harmonics, and a d-cone, which breaks the six-fold symmetry too, shows there.
use serde::{Deserialize, Serialize};

pub const M_MAX: usize = 12;

#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Spectrum {
    /// `amplitude[m]` for `m = 0..=12` (`amplitude[0]` is unused, 0).
    pub amplitude: Vec<f64>,
}

impl Spectrum {
    /// RMS of the harmonics that the six-fold lattice does not carry (sigma).
    pub fn asymmetry(&self) -> f64 {
        (1..=M_MAX).filter(|m| m % 6 != 0).map(|m| self.amplitude[m].powi(2)).sum::<f64>().sqrt()
    }
    /// The dominant azimuthal wavenumber (1..=12).
    pub fn wavenumber(&self) -> usize {
        (1..=M_MAX).fold(1, |best, m| if self.amplitude[m] > self.amplitude[best] { m } else { best })
    }
}

/// Bins of the reference disk: `(theta, r)` per vertex and the vertices of each ring.
#[derive(Clone, Debug)]
pub struct Rings {
    polar: Vec<(f64, f64)>,
    bins: Vec<Vec<usize>>,
}

impl Rings {
    /// From the reference coordinates `x0` (`3 n`), bins of width `spacing`;
    /// the innermost ring (r < spacing) and bins with fewer than 12 vertices are skipped.
    pub fn new(x0: &[f64], spacing: f64) -> Self {
        let polar: Vec<(f64, f64)> = x0.chunks_exact(3).map(|c| (c[1].atan2(c[0]), c[0].hypot(c[1]))).collect();
        let r_max = polar.iter().map(|p| p.1).fold(0.0, f64::max);
        let nb = (r_max / spacing).floor() as usize + 1;
        let mut bins = vec![Vec::new(); nb];
        for (i, &(_, r)) in polar.iter().enumerate() {
            if r >= spacing {
                bins[((r / spacing) as usize).min(nb - 1)].push(i);
            }
        }
        bins.retain(|b| b.len() >= 12);
        Rings { polar, bins }
    }

    /// The spectrum of the z components of `v` (`3 n` values).
    pub fn spectrum(&self, v: &[f64]) -> Spectrum {
        let mut power = vec![0.0; M_MAX + 1];
        let mut weight = 0.0;
        for bin in &self.bins {
            let n = bin.len() as f64;
            // least-squares a + b r
            let (mut sr, mut sz, mut srr, mut srz) = (0.0, 0.0, 0.0, 0.0);
            for &i in bin {
                let (r, z) = (self.polar[i].1, v[3 * i + 2]);
                sr += r;
                sz += z;
                srr += r * r;
                srz += r * z;
            }
            let det = n * srr - sr * sr;
            let b = if det.abs() > 1e-12 * n * srr { (n * srz - sr * sz) / det } else { 0.0 };
            let a = (sz - b * sr) / n;
            for (m, p) in power.iter_mut().enumerate().skip(1) {
                let (mut c, mut s) = (0.0, 0.0);
                for &i in bin {
                    let (th, r) = self.polar[i];
                    let res = v[3 * i + 2] - a - b * r;
                    c += res * (m as f64 * th).cos();
                    s += res * (m as f64 * th).sin();
                }
                // A cos(m theta) gives c = A n / 2
                *p += n * ((2.0 * c / n).powi(2) + (2.0 * s / n).powi(2));
            }
            weight += n;
        }
        let amplitude = power.iter().map(|p| if weight > 0.0 { (p / weight).sqrt() } else { 0.0 }).collect();
        Spectrum { amplitude }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk() -> Vec<f64> {
        let d = crate::mesh::disk::lattice_disk(15.0, 1.0);
        d.sites.iter().flat_map(|s| [s[0], s[1], 0.0]).collect()
    }

    #[test]
    fn a_pure_harmonic_is_found_with_its_amplitude() {
        let x0 = disk();
        let rings = Rings::new(&x0, 1.0);
        for m in [1usize, 2, 3, 5] {
            let mut v = x0.clone();
            for c in v.chunks_exact_mut(3) {
                let (th, r) = (c[1].atan2(c[0]), c[0].hypot(c[1]));
                c[2] = 0.3 * r + 0.05 * (m as f64 * th + 0.4).cos();
            }
            let s = rings.spectrum(&v);
            assert_eq!(s.wavenumber(), m);
            assert!((s.amplitude[m] - 0.05).abs() < 2e-3, "m = {m}: {}", s.amplitude[m]);
            assert!((s.asymmetry() - 0.05).abs() < 3e-3);
        }
    }

    #[test]
    fn an_axisymmetric_cone_has_no_asymmetry() {
        let x0 = disk();
        let rings = Rings::new(&x0, 1.0);
        let mut v = x0.clone();
        for c in v.chunks_exact_mut(3) {
            let r: f64 = c[0].hypot(c[1]);
            c[2] = -0.4 * r + 0.01 * r * r;
        }
        assert!(rings.spectrum(&v).asymmetry() < 1e-3, "{:?}", rings.spectrum(&v));
    }
}
