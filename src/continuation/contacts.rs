//! Where contacts enter or leave the WCA cutoff between two states of a
//! branch: the points where the Hessian, and with it lambda_min, jumps.
//!
//! WCA's curvature just inside its cutoff is `72 epsilon / rc^2` and zero
//! beyond, so each pair (two sheet vertices, or a sheet vertex and a ring
//! vertex) that crosses the cutoff moves the Hessian by a step. Along a
//! branch lambda_min is then smooth only between such crossings. Regula
//! falsi on it across one is no model of it: at R = 100 the end at z =
//! 2.858 sigma is four ring contacts leaving the cutoff at once, lambda_min
//! +1.7e-3 on one side and -4.8e-4 on the other, and the bracket crept to
//! it in 11 trials ([`super::instability::bracket_rule`] now aims beside
//! the crossings instead, in 6).
//!
//! A crossing's place on the branch is the pair's squared distance
//! extrapolated to the cutoff along the branch's tangent from the nearer of
//! the two states (both on the branch: a bracket's ends), exact to second
//! order in the distance from it. Interpolated linearly between them
//! instead, it is off by the turn of the branch at the crossing itself (the
//! Hessian jumps there, and the tangent with it): at R = 100 the estimates
//! of the crossing at z = 2.858 fell short by a fifth of the bracket, and
//! five trials crept up to it. Its weight is the jump it makes in the
//! Rayleigh quotient of the two states' lowest modes (the larger): a pair
//! where the critical mode does not move cannot make it cross.
use crate::energy::{PairAt, Term};

/// A place where pairs leave the cutoff.
///
/// Only pairs leaving it can end a stable branch with a jump: a pair
/// entering adds `phi''(rc) r r^T / r^2`, a positive semidefinite step, to
/// the Hessian (WCA's slope is zero at its cutoff), and no eigenvalue falls
/// there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The control, `h` of [`Side`] (extrapolated along a tangent, or
    /// interpolated).
    pub h: f64,
    /// The jump of the modes' Rayleigh quotient (the larger of the two
    /// states'; summed over the pairs merged into this crossing).
    pub jump: f64,
    /// Pairs merged into it.
    pub pairs: usize,
}

/// A state of a branch as [`leaving_between`] reads it: where it is along
/// the bracket (`h`), its coordinates, and where they are known the
/// branch's tangent there and the lowest mode. The tangent is dx per unit
/// of the control, and `dx/dh = along * tangent` (`along` -1 where the run
/// traces a branch back).
pub struct Side<'a> {
    pub h: f64,
    pub x: &'a [f64],
    pub tangent: Option<&'a [f64]>,
    pub along: f64,
    pub mode: Option<&'a [f64]>,
}

impl Side<'_> {
    /// Where the pair `p` of this state reaches the cutoff along the tangent.
    fn extrapolated(&self, p: &PairAt) -> f64 {
        self.h - p.gap / (self.along * p.rate)
    }
}

/// Every pair of `terms` within the cutoff at `a` and beyond it at `b`, as
/// crossings in the control between them, sorted, those within `merge` of
/// each other merged (a symmetric sheet's pairs cross in groups). Each is
/// placed from the state it lies nearer to by the linear interpolation of
/// its squared distance, along that state's tangent; linearly where there
/// is no tangent or the extrapolation strays more than half the bracket
/// from the interpolation (near a fold the tangent grows without bound).
pub fn leaving_between(terms: &[Box<dyn Term>], a: &Side, b: &Side, merge: f64) -> Vec<Crossing> {
    let mut found: Vec<Crossing> = Vec::new();
    for t in terms {
        let (mut ka, mut kb) = (Vec::new(), Vec::new());
        t.contacts(a.x, &mut ka);
        t.contacts(b.x, &mut kb);
        ka.sort_unstable();
        kb.sort_unstable();
        for key in only_in_first(&ka, &kb) {
            let (pa, pb) = (t.contact_pair(a.x, key, a.tangent, a.mode), t.contact_pair(b.x, key, b.tangent, b.mode));
            // (inside at a, beyond at b: the gaps differ in sign)
            if !(pa.gap < 0.0 && pb.gap >= 0.0) {
                continue;
            }
            let linear = a.h + (b.h - a.h) * pa.gap / (pa.gap - pb.gap);
            let (near, p) = if (linear - a.h).abs() <= (b.h - linear).abs() { (a, &pa) } else { (b, &pb) };
            let newton = near.extrapolated(p);
            let h = if (newton - linear).abs() <= 0.5 * (b.h - a.h).abs() { newton } else { linear };
            let jump = [pa.jump, pb.jump].into_iter().filter(|j| j.is_finite()).fold(0.0, f64::max);
            found.push(Crossing { h, jump, pairs: 1 });
        }
    }
    merged(found, merge)
}

/// Where the pairs of `terms` within the cutoff at `a` leave it along `a`'s
/// tangent before the control `until` (beyond `a.h`): the one-sided form
/// of [`leaving_between`], where no state of the branch is known beyond
/// `a` (a bracket whose far end departed from the branch). Empty without a
/// tangent.
pub fn leaving_ahead(terms: &[Box<dyn Term>], a: &Side, until: f64, merge: f64) -> Vec<Crossing> {
    let mut found: Vec<Crossing> = Vec::new();
    if a.tangent.is_some() {
        for t in terms {
            let mut keys = Vec::new();
            t.contacts(a.x, &mut keys);
            for key in keys {
                let p = t.contact_pair(a.x, key, a.tangent, a.mode);
                let h = a.extrapolated(&p);
                if a.along * p.rate > 0.0 && h > a.h && h < until {
                    found.push(Crossing { h, jump: if p.jump.is_finite() { p.jump } else { 0.0 }, pairs: 1 });
                }
            }
        }
    }
    merged(found, merge)
}

/// `found` sorted, those within `merge` of each other merged.
fn merged(mut found: Vec<Crossing>, merge: f64) -> Vec<Crossing> {
    found.sort_by(|p, q| p.h.total_cmp(&q.h));
    let mut merged: Vec<Crossing> = Vec::new();
    for c in found {
        match merged.last_mut() {
            Some(m) if c.h - m.h <= merge => {
                m.h = (m.h * m.pairs as f64 + c.h) / (m.pairs + 1) as f64;
                m.jump += c.jump;
                m.pairs += 1;
            }
            _ => merged.push(c),
        }
    }
    merged
}

/// The keys of the sorted list `a` not in the sorted list `b`.
fn only_in_first(a: &[u64], b: &[u64]) -> Vec<u64> {
    let mut j = 0;
    a.iter()
        .filter(|&&k| {
            while j < b.len() && b[j] < k {
                j += 1;
            }
            !(j < b.len() && b[j] == k)
        })
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::hole::HoleRing;

    #[test]
    fn keys_only_in_the_first_sorted_list() {
        assert_eq!(only_in_first(&[1, 3, 5, 7], &[3, 4, 7, 9]), vec![1, 5]);
        assert_eq!(only_in_first(&[2], &[]), vec![2]);
        assert!(only_in_first(&[], &[2]).is_empty() && only_in_first(&[2, 8], &[2, 8]).is_empty());
    }

    /// One sheet vertex moving straight away from a ring vertex along x,
    /// from 0.9 to 1.3 sigma over h in [0, 1] (the cutoff 2^(1/6) = 1.1225,
    /// crossed at h = 0.5612): without tangents the squared distance is
    /// interpolated linearly; with them extrapolated from the nearer state
    /// along its tangent, a Newton step on the squared distance, within
    /// 0.04 of the place here and exact to second order as the states close
    /// in. A mode along the pair's axis jumps by the cutoff's curvature,
    /// one across it not at all.
    #[test]
    fn a_pair_leaving_the_cutoff_is_placed_between_the_states_and_weighed_by_the_mode() {
        let ring: Vec<Box<dyn Term>> = vec![Box::new(HoleRing::new(vec![[0.0, 0.0, 0.0]], 1.0, 1.0))];
        let rc = 2f64.powf(1.0 / 6.0);
        let exact = (rc - 0.9) / 0.4;
        let (along, across, tangent): ([f64; 3], [f64; 3], [f64; 3]) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.4, 0.0, 0.0]);
        // the crossings between the states at ha and hb of the path, with
        // the tangents where `t`, and modes
        let found = |ha: f64, hb: f64, t: bool, modes: Option<(&[f64], &[f64])>| {
            let (xa, xb) = ([0.9 + 0.4 * ha, 0.0, 0.0], [0.9 + 0.4 * hb, 0.0, 0.0]);
            let tt = t.then_some(&tangent[..]);
            let a = Side { h: ha, x: &xa, tangent: tt, along: 1.0, mode: modes.map(|m| m.0) };
            let b = Side { h: hb, x: &xb, tangent: tt, along: 1.0, mode: modes.map(|m| m.1) };
            leaving_between(&ring, &a, &b, 1e-6)
        };
        let linear = found(0.0, 1.0, false, Some((&along, &across)));
        assert_eq!(linear.len(), 1);
        let h = (rc * rc - 0.81) / (1.69 - 0.81);
        assert!((linear[0].h - h).abs() < 1e-12, "{} against {h}", linear[0].h);
        let curvature = 72.0 / (rc * rc);
        assert!((linear[0].jump - curvature).abs() < 1e-9 * curvature, "{}", linear[0].jump);
        // the same pair seen from the far state enters the cutoff: none
        assert!(found(1.0, 0.0, false, None).is_empty());
        // from h = 1 (the nearer: 0.48 of the bracket to go, linearly)
        let newton = found(0.0, 1.0, true, None);
        assert!((newton[0].h - (1.0 - (1.69 - rc * rc) / 1.04)).abs() < 1e-12 && (newton[0].h - exact).abs() < 0.04, "{}", newton[0].h);
        assert_eq!(newton[0].jump, 0.0, "no mode: no weight");
        // the error falls as the square of the states' distance from it
        let errors: Vec<f64> = [0.2, 0.02].iter().map(|w| (found(exact - w, exact + 2.0 * w, true, None)[0].h - exact).abs()).collect();
        assert!(errors[1] < 0.02 * errors[0] && errors[1] < 1e-3, "{errors:?}");
        // both states within the cutoff, or both beyond it: no crossing
        assert!(found(0.25, 0.5, false, None).is_empty() && found(0.7, 0.9, true, None).is_empty());
        // one-sided, from h = 0 along its tangent: (rc^2 - 0.81) / 0.72;
        // not before `until`, nor without a tangent, nor for a pair
        // closing in (the path reversed)
        let x0 = [0.9, 0.0, 0.0];
        let reversed = [-0.4, 0.0, 0.0];
        let from = |t: Option<&[f64]>, sign: f64, until: f64| leaving_ahead(&ring, &Side { h: 0.0, x: &x0, tangent: t, along: sign, mode: Some(&along) }, until, 1e-6);
        let one = from(Some(&tangent), 1.0, 1.0);
        assert!(one.len() == 1 && (one[0].h - (rc * rc - 0.81) / 0.72).abs() < 1e-12 && (one[0].jump - curvature).abs() < 1e-9 * curvature, "{one:?}");
        assert!(from(Some(&tangent), 1.0, 0.6).is_empty() && from(None, 1.0, 1.0).is_empty() && from(Some(&reversed), 1.0, 1.0).is_empty());
        // traced back (h against the control), the reversed tangent leaves
        assert_eq!(from(Some(&reversed), -1.0, 1.0), one);
    }
}
