//! The hole: a ring of fixed vertices of radius `R_h` in the plane `z = 0`.

/// Number of ring vertices for spacing `s`: `round(2 pi R_h / s)` (at least 3),
/// so the actual spacing is `2 pi R_h / n`. The paper's 0.05 d at `R_h = 10`
/// gives 1120, as in the LAMMPS reference files.
pub fn ring_count(radius: f64, spacing: f64) -> usize {
    ((2.0 * std::f64::consts::PI * radius / spacing).round() as usize).max(3)
}

/// Ring vertex `k` at angle `2 pi k / n`, starting on the +x axis.
pub fn ring_positions(radius: f64, n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [radius * a.cos(), radius * a.sin(), 0.0]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn paper_spacing() {
        assert_eq!(super::ring_count(10.0, 0.05 * 2f64.powf(1.0 / 6.0)), 1120);
    }
}
