//! The sheet's mirror symmetry about the x axis (`y -> -y`), where the
//! mesh has it: the hexagonal lattice with a row along x, centred on the
//! tip, and a ring whose first vertex is on the x axis.
//!
//! At a symmetry breaking of a six-fold-symmetric scene to a wavenumber
//! that is not a multiple of 3 (2 on the paper's sheet), the critical
//! eigenvalue is a degenerate pair (cos 2 theta, sin 2 theta) and Lanczos
//! returns some combination of the two: the wrinkle it starts is oriented
//! anywhere against the lattice, which then turns it along the nearly
//! neutral mode of its orientation. The mode's mirror-symmetric part starts
//! the wrinkle on a lattice mirror line instead (the sign of the descent
//! picks one of the two, 0 or 30 degrees); on the branch that follows the
//! orientation mode is antisymmetric, so the force has no component along
//! it while the branch keeps its mirror. On the R = 20 six-fold scene the
//! part was 0.358 (events within 4.4e-6); on the paper's sheet Lanczos
//! returned the mode symmetric already, and there the mirror-aligned
//! wrinkle sits at the maximum of its orientation energy (lambda_min
//! drifting through -1e-8 at z = 0.455 sigma).
#[derive(Clone, Debug)]
pub struct Mirror {
    /// The vertex at `(x, -y, z)` of each vertex of the reference sheet.
    partner: Vec<usize>,
}

impl Mirror {
    /// The map of the reference positions `x0` onto their mirror images
    /// (to 1e-6 of the spacing `d`), None when some vertex has none.
    pub fn of(x0: &[f64], d: f64) -> Option<Mirror> {
        let key = |x: f64, y: f64| ((x / (1e-6 * d)).round() as i64, (y / (1e-6 * d)).round() as i64);
        let index: std::collections::HashMap<(i64, i64), usize> = x0.chunks_exact(3).enumerate().map(|(i, c)| (key(c[0], c[1]), i)).collect();
        let partner: Option<Vec<usize>> = x0.chunks_exact(3).map(|c| index.get(&key(c[0], -c[1])).copied()).collect();
        partner.filter(|p| p.len() == index.len()).map(|partner| Mirror { partner })
    }

    /// `M v`: the mirror image of a field of displacements or positions.
    pub fn image(&self, v: &[f64]) -> Vec<f64> {
        let mut w = vec![0.0; v.len()];
        for (i, &j) in self.partner.iter().enumerate() {
            w[3 * i] = v[3 * j];
            w[3 * i + 1] = -v[3 * j + 1];
            w[3 * i + 2] = v[3 * j + 2];
        }
        w
    }

    /// The largest per-coordinate distance between `x` and its mirror image.
    pub fn asymmetry(&self, x: &[f64]) -> f64 {
        self.partner.iter().enumerate().fold(0.0, |m, (i, &j)| {
            m.max((x[3 * i] - x[3 * j]).abs()).max((x[3 * i + 1] + x[3 * j + 1]).abs()).max((x[3 * i + 2] - x[3 * j + 2]).abs())
        })
    }

    /// The symmetric part `(v + M v) / 2`.
    pub fn symmetric_part(&self, v: &[f64]) -> Vec<f64> {
        v.iter().zip(self.image(v)).map(|(a, b)| 0.5 * (a + b)).collect()
    }

    /// `v <- (v + M v) / 2` in place, exactly symmetric in floating point: a
    /// vertex and its partner get the same x and z (`0.5 (a + b)` either
    /// way round) and opposite y, and a vertex on the axis y = 0. A state
    /// made symmetric so stays symmetric to the last bit under steps made so.
    pub fn symmetrize(&self, v: &mut [f64]) {
        for (i, &j) in self.partner.iter().enumerate() {
            if j < i {
                continue;
            }
            let (x, y, z) = (0.5 * (v[3 * i] + v[3 * j]), 0.5 * (v[3 * i + 1] - v[3 * j + 1]), 0.5 * (v[3 * i + 2] + v[3 * j + 2]));
            v[3 * i] = x;
            v[3 * i + 1] = y;
            v[3 * i + 2] = z;
            v[3 * j] = x;
            v[3 * j + 1] = -y;
            v[3 * j + 2] = z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Mirror;

    #[test]
    fn a_symmetric_lattice_maps_onto_itself_and_splits_fields() {
        // a row along x and its mirrored rows
        let pts = [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.5, 0.866), (0.5, -0.866), (-0.5, 0.866), (-0.5, -0.866)];
        let x0: Vec<f64> = pts.iter().flat_map(|&(x, y)| [x, y, 0.0]).collect();
        let m = Mirror::of(&x0, 1.0).expect("mirror-symmetric");
        assert_eq!(m.asymmetry(&x0), 0.0);
        let v: Vec<f64> = (0..x0.len()).map(|k| (k as f64 * 0.37).sin()).collect();
        let s = m.symmetric_part(&v);
        assert!(m.asymmetry(&s) < 1e-15);
        // the antisymmetric rest is odd
        let a: Vec<f64> = v.iter().zip(&s).map(|(v, s)| v - s).collect();
        assert!(m.image(&a).iter().zip(&a).all(|(p, q)| (p + q).abs() < 1e-15));
        // in place, to the last bit
        let mut w = v.clone();
        m.symmetrize(&mut w);
        assert_eq!(m.asymmetry(&w), 0.0);
        assert!(w.iter().zip(&s).all(|(a, b)| (a - b).abs() < 1e-15));
        // one vertex off the mirror: no map
        let mut x1 = x0.clone();
        x1[9 + 1] += 0.1;
        assert!(Mirror::of(&x1, 1.0).is_none());
    }
}
