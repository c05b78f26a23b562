//! Straight-line fits in log-log coordinates: the exponent `b` of
//! `F = a z^b` over a stated range, with its standard error, and the local
//! exponent `d ln F / d ln z` along a curve.
use serde::Serialize;

/// An ordinary least-squares line `y = intercept + slope x`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Line {
    pub slope: f64,
    pub intercept: f64,
    /// Standard error of the slope (from the residuals; NaN with < 3 points).
    pub slope_err: f64,
    pub n: usize,
}

/// Least squares through `(x, y)`; `None` with fewer than 2 distinct x.
pub fn line(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let (mx, my) = (x[..n].iter().sum::<f64>() / n as f64, y[..n].iter().sum::<f64>() / n as f64);
    let sxx: f64 = x[..n].iter().map(|v| (v - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x[..n].iter().zip(&y[..n]).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let slope_err = if n > 2 {
        let rss: f64 = x[..n].iter().zip(&y[..n]).map(|(a, b)| (b - intercept - slope * a).powi(2)).sum();
        (rss / (n - 2) as f64 / sxx).sqrt()
    } else {
        f64::NAN
    };
    Some(Line { slope, intercept, slope_err, n })
}

/// `F = prefactor z^exponent` fitted over `lo <= z <= hi`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct PowerLaw {
    pub exponent: f64,
    /// Standard error of the exponent from the fit's residuals.
    pub exponent_err: f64,
    pub prefactor: f64,
    pub lo: f64,
    pub hi: f64,
    /// Points inside the range.
    pub n: usize,
}

/// The power law through the points with `lo <= z <= hi` and `z, F > 0`;
/// `None` with fewer than 2 such points.
pub fn power_law(z: &[f64], f: &[f64], lo: f64, hi: f64) -> Option<PowerLaw> {
    let (lx, ly): (Vec<f64>, Vec<f64>) =
        z.iter().zip(f).filter(|(a, b)| **a >= lo && **a <= hi && **a > 0.0 && **b > 0.0).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let l = line(&lx, &ly)?;
    Some(PowerLaw { exponent: l.slope, exponent_err: l.slope_err, prefactor: l.intercept.exp(), lo, hi, n: l.n })
}

/// The points (z ascending) thinned so that consecutive kept z differ by at
/// least the factor `1 + step`: the rows a bisection packs closely would make
/// the local exponent a ratio of round-off.
pub fn thinned(points: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &p in points {
        if out.last().is_none_or(|q| p.0 >= q.0 * (1.0 + step)) {
            out.push(p);
        }
    }
    out
}

/// `d ln F / d ln z` between neighbouring points (z sorted ascending, both
/// positive), at the geometric mean of each pair's z.
pub fn local_exponents(z: &[f64], f: &[f64]) -> Vec<(f64, f64)> {
    z.windows(2)
        .zip(f.windows(2))
        .filter(|(a, b)| a[0] > 0.0 && a[1] > a[0] && b[0] > 0.0 && b[1] > 0.0)
        .map(|(a, b)| ((a[0] * a[1]).sqrt(), (b[1] / b[0]).ln() / (a[1] / a[0]).ln()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// A synthetic power law with 1 % multiplicative noise: the fitted
    /// exponent is within 3 standard errors of the truth, and the error
    /// estimate is of the size that the noise implies.
    #[test]
    fn power_law_with_noise() {
        let mut rng = SplitMix64::new(7);
        let (a, b) = (3.7e4, 1.33);
        let z: Vec<f64> = (0..200).map(|k| 0.05 * 1.02f64.powi(k)).collect();
        let f: Vec<f64> = z.iter().map(|z| a * z.powf(b) * (1.0 + 0.01 * rng.uniform_pm1())).collect();
        let p = power_law(&z, &f, 0.1, 1.5).expect("points in range");
        println!("{p:?}");
        assert!((p.exponent - b).abs() < 3.0 * p.exponent_err, "{p:?}");
        assert!(p.exponent_err > 1e-4 && p.exponent_err < 3e-3, "{p:?}");
        assert!((p.prefactor / a - 1.0).abs() < 0.01, "{p:?}");
        assert!(p.n > 100 && p.n < 200);
        // exact data: exact exponent, locally too
        let f: Vec<f64> = z.iter().map(|z| a * z.powf(b)).collect();
        let p = power_law(&z, &f, 0.0, f64::INFINITY).unwrap();
        assert!((p.exponent - b).abs() < 1e-12 && p.exponent_err < 1e-12);
        assert!(local_exponents(&z, &f).iter().all(|(_, s)| (s - b).abs() < 1e-9));
    }

    #[test]
    fn thinning_keeps_a_spacing() {
        let p: Vec<(f64, f64)> = [1.0, 1.001, 1.002, 1.02, 1.5, 1.505, 2.0].iter().map(|&z| (z, z)).collect();
        let t = thinned(&p, 0.01);
        assert_eq!(t.iter().map(|q| q.0).collect::<Vec<_>>(), vec![1.0, 1.02, 1.5, 2.0]);
    }

    #[test]
    fn too_few_points() {
        assert!(power_law(&[1.0, 2.0], &[1.0, 2.0], 1.5, 3.0).is_none());
        assert!(line(&[1.0, 1.0], &[1.0, 2.0]).is_none());
    }
}
