//! The Maxwell point of two coexisting branches: where their energies cross.
//!
//! Each branch is a set of samples `(u, G, dG/du)` of the energy the control
//! minimizes against the control `u`: under force control `u = F` and
//! `G = E_el - F z` (the load's potential up to a constant common to both
//! branches at equal F), whose derivative is `dG/dF = -z`; under
//! displacement control `u = z`, `G = E_el`, `dG/dz = F`. Between samples G
//! is the cubic Hermite interpolant of the values and slopes, exact to
//! fourth order, so sparse rows still place the crossing well.

/// One sample of a branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub u: f64,
    pub g: f64,
    pub dg: f64,
}

/// The crossing: the control, the common energy, and the slopes of the two branches there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub u: f64,
    pub g: f64,
    pub dg_a: f64,
    pub dg_b: f64,
}

/// Cubic Hermite interpolation of a branch at `u` (value, slope); None outside its samples.
pub fn interpolate(branch: &[Sample], u: f64) -> Option<(f64, f64)> {
    let mut s: Vec<Sample> = branch.to_vec();
    s.sort_by(|a, b| a.u.total_cmp(&b.u));
    s.dedup_by(|a, b| a.u == b.u);
    let k = s.windows(2).position(|w| w[0].u <= u && u <= w[1].u)?;
    let (a, b) = (s[k], s[k + 1]);
    let h = b.u - a.u;
    let t = (u - a.u) / h;
    let (h00, h10, h01, h11) = (2.0 * t.powi(3) - 3.0 * t * t + 1.0, t.powi(3) - 2.0 * t * t + t, -2.0 * t.powi(3) + 3.0 * t * t, t.powi(3) - t * t);
    let g = h00 * a.g + h10 * h * a.dg + h01 * b.g + h11 * h * b.dg;
    let (d00, d10, d01, d11) = (6.0 * t * t - 6.0 * t, 3.0 * t * t - 4.0 * t + 1.0, -6.0 * t * t + 6.0 * t, 3.0 * t * t - 2.0 * t);
    let dg = (d00 * a.g + d01 * b.g) / h + d10 * a.dg + d11 * b.dg;
    Some((g, dg))
}

/// The lowest of several sampled segments at `u` (value and slope of that segment).
pub fn envelope(segments: &[Vec<Sample>], u: f64) -> Option<(f64, f64)> {
    segments.iter().filter_map(|s| interpolate(s, u)).min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The crossing of `G_a - G_b`, each side the lowest of its segments (a
/// branch broken by jumps is several segments), in the window where both
/// are sampled, found on the union of their sample points and refined by
/// bisection; the one closest to the window's upper end if there are
/// several; None when the energies do not cross there.
pub fn maxwell(a: &[Vec<Sample>], b: &[Vec<Sample>]) -> Option<Crossing> {
    let all = |s: &[Vec<Sample>]| s.iter().flatten().copied().collect::<Vec<Sample>>();
    let (pa, pb) = (all(a), all(b));
    let span = |s: &[Sample]| s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.u), hi.max(p.u)));
    let ((a0, a1), (b0, b1)) = (span(&pa), span(&pb));
    let (lo, hi) = (a0.max(b0), a1.min(b1));
    if !(lo < hi) {
        return None;
    }
    let diff = |u: f64| -> Option<f64> { Some(envelope(a, u)?.0 - envelope(b, u)?.0) };
    let mut us: Vec<f64> = pa.iter().chain(&pb).map(|p| p.u).filter(|&u| u >= lo && u <= hi).chain([lo, hi]).collect();
    us.sort_by(f64::total_cmp);
    us.dedup();
    let mut found = None;
    for w in us.windows(2) {
        let (mut l, mut r) = (w[0], w[1]);
        // a gap between the segments of a side: no crossing is claimed there
        let (Some(dl), Some(dr)) = (diff(l), diff(r)) else { continue };
        if dl == 0.0 {
            found = Some(l);
            continue;
        }
        if dl * dr > 0.0 {
            continue;
        }
        let sl = dl.signum();
        for _ in 0..100 {
            let m = 0.5 * (l + r);
            match diff(m) {
                Some(dm) if dm.signum() == sl => l = m,
                Some(_) => r = m,
                None => break,
            }
        }
        found = Some(0.5 * (l + r));
    }
    let u = found?;
    let (ga, dga) = envelope(a, u)?;
    let (_, dgb) = envelope(b, u)?;
    Some(Crossing { u, g: ga, dg_a: dga, dg_b: dgb })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_is_exact_for_cubics() {
        let f = |u: f64| 0.3 * u.powi(3) - u * u + 2.0;
        let df = |u: f64| 0.9 * u * u - 2.0 * u;
        let s: Vec<Sample> = [0.0, 1.5, 4.0].iter().map(|&u| Sample { u, g: f(u), dg: df(u) }).collect();
        for u in [0.2, 1.0, 2.7, 3.9] {
            let (g, dg) = interpolate(&s, u).unwrap();
            assert!((g - f(u)).abs() < 1e-12 && (dg - df(u)).abs() < 1e-12, "{u}");
        }
        assert!(interpolate(&s, 4.1).is_none());
    }

    #[test]
    fn two_parabolas_cross_where_they_should() {
        // G_a = -u^2 / 2, G_b = -2 (u - 1)^2 - 0.5: they cross at u = 1 and 5/3; b is sampled around the first only
        let a: Vec<Sample> = (0..=8).map(|k| k as f64 * 0.25).map(|u| Sample { u, g: -0.5 * u * u, dg: -u }).collect();
        let b: Vec<Sample> = [0.6, 1.0, 1.4].iter().map(|&u| Sample { u, g: -2.0 * (u - 1.0f64).powi(2) - 0.5, dg: -4.0 * (u - 1.0) }).collect();
        let c = maxwell(&[a.clone()], &[b.clone()]).unwrap();
        assert!((c.u - 1.0).abs() < 1e-9, "{c:?}");
        assert!((c.g + 0.5).abs() < 1e-9 && (c.dg_a + 1.0).abs() < 1e-9 && c.dg_b.abs() < 1e-9);
        assert!(maxwell(&[a.clone()], &[vec![Sample { u: 5.0, g: 0.0, dg: 0.0 }, Sample { u: 6.0, g: 0.0, dg: 0.0 }]]).is_none());
        // a second segment of b lying higher does not hide the crossing of the lower one
        let high: Vec<Sample> = [0.5, 1.5].iter().map(|&u| Sample { u, g: 10.0, dg: 0.0 }).collect();
        assert!((maxwell(&[a], &[high, b]).unwrap().u - 1.0).abs() < 1e-9);
    }
}
