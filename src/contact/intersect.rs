//! Exact intersection tests: does the sheet pass through itself or the ring?
//!
//! Two triangles that share no vertex intersect exactly when an edge of one
//! meets the other (an intersection segment of two triangles ends on their
//! edges); an edge meets a triangle when its end points are not strictly on
//! one side of the triangle's plane and the three tetrahedra it forms with
//! the triangle's edges have one orientation. Coplanar cases are decided in
//! the plane (a flat sheet is all coplanar). Orientations are Shewchuk's
//! adaptive exact predicates (`robust`), so no rounding decides a verdict.
//! Candidate pairs come from a cell grid of triangle centroids whose cells
//! exceed the largest triangle; the ring is a closed polygon of its points.
use crate::neighbor::cells::CellGrid;
use rayon::prelude::*;
use robust::{orient2d, orient3d, Coord, Coord3D};

/// A found intersection: two sheet triangles (vertex indices), or a sheet
/// triangle and a ring segment (ring point indices).
#[derive(Clone, Debug, PartialEq)]
pub enum Intersection {
    Sheet { a: [usize; 3], b: [usize; 3] },
    Ring { triangle: [usize; 3], segment: [usize; 2] },
}

type P = [f64; 3];

fn c3(p: P) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

fn o3(a: P, b: P, c: P, d: P) -> f64 {
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// The two coordinates kept when projecting along the normal's largest component.
fn drop_axis(a: P, b: P, c: P) -> (usize, usize) {
    let (u, v) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let k = (0..3).fold(0, |k, i| if n[i].abs() > n[k].abs() { i } else { k });
    match k {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}

fn o2(a: P, b: P, c: P, axes: (usize, usize)) -> f64 {
    let pt = |p: P| Coord { x: p[axes.0], y: p[axes.1] };
    orient2d(pt(a), pt(b), pt(c))
}

fn same_side_or_on(a: f64, b: f64, c: f64) -> bool {
    (a >= 0.0 && b >= 0.0 && c >= 0.0) || (a <= 0.0 && b <= 0.0 && c <= 0.0)
}

/// 2-D segment-segment intersection (touching included).
fn segments_meet(p: P, q: P, a: P, b: P, axes: (usize, usize)) -> bool {
    let (d1, d2, d3, d4) = (o2(a, b, p, axes), o2(a, b, q, axes), o2(p, q, a, axes), o2(p, q, b, axes));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |a: P, b: P, p: P| (0..3).all(|k| p[k] >= a[k].min(b[k]) && p[k] <= a[k].max(b[k]));
    (d1 == 0.0 && on(a, b, p)) || (d2 == 0.0 && on(a, b, q)) || (d3 == 0.0 && on(p, q, a)) || (d4 == 0.0 && on(p, q, b))
}

/// Segment `pq` against triangle `abc`, all in one plane.
fn coplanar_segment_triangle(p: P, q: P, a: P, b: P, c: P) -> bool {
    let axes = drop_axis(a, b, c);
    let inside = |x: P| same_side_or_on(o2(a, b, x, axes), o2(b, c, x, axes), o2(c, a, x, axes));
    if o2(a, b, c, axes) == 0.0 {
        // a degenerate triangle: its edges
        return segments_meet(p, q, a, b, axes) || segments_meet(p, q, b, c, axes) || segments_meet(p, q, c, a, axes);
    }
    inside(p) || inside(q) || segments_meet(p, q, a, b, axes) || segments_meet(p, q, b, c, axes) || segments_meet(p, q, c, a, axes)
}

/// Does segment `pq` meet triangle `abc` (touching included)?
pub fn segment_triangle(p: P, q: P, a: P, b: P, c: P) -> bool {
    let (op, oq) = (o3(a, b, c, p), o3(a, b, c, q));
    if op == 0.0 && oq == 0.0 {
        return coplanar_segment_triangle(p, q, a, b, c);
    }
    if (op > 0.0 && oq > 0.0) || (op < 0.0 && oq < 0.0) {
        return false;
    }
    same_side_or_on(o3(p, q, a, b), o3(p, q, b, c), o3(p, q, c, a))
}

/// Do triangles `t` and `u` meet?
pub fn triangles_meet(t: [P; 3], u: [P; 3]) -> bool {
    (0..3).any(|k| segment_triangle(t[k], t[(k + 1) % 3], u[0], u[1], u[2])) || (0..3).any(|k| segment_triangle(u[k], u[(k + 1) % 3], t[0], t[1], t[2]))
}

fn vertex(x: &[f64], i: usize) -> P {
    [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
}

fn bbox(ps: &[P]) -> (P, P) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in ps {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn overlap(a: &(P, P), b: &(P, P)) -> bool {
    (0..3).all(|k| a.0[k] <= b.1[k] && b.0[k] <= a.1[k])
}

/// The first intersection (lowest triangle index) of the sheet `x` with
/// itself (triangles sharing a vertex are not tested against each other)
/// or with the closed polygon `ring`, if any.
pub fn first_intersection(x: &[f64], triangles: &[[usize; 3]], ring: &[[f64; 3]]) -> Option<Intersection> {
    if triangles.is_empty() {
        return None;
    }
    let tri: Vec<[P; 3]> = triangles.iter().map(|t| t.map(|i| vertex(x, i))).collect();
    let boxes: Vec<(P, P)> = tri.iter().map(|t| bbox(t)).collect();
    let centroids: Vec<f64> = tri.iter().flat_map(|t| (0..3).map(move |k| (t[0][k] + t[1][k] + t[2][k]) / 3.0)).collect();
    // two triangles that meet have centroids closer than the sum of their
    // largest centroid-to-corner distances: within one cell of 2 r_max
    let r_max = tri
        .iter()
        .zip(centroids.chunks_exact(3))
        .map(|(t, c)| t.iter().map(|p| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    if !r_max.is_finite() {
        return None;
    }
    let grid = CellGrid::new(&centroids, (2.0 * r_max).max(1e-9));
    let sheet = (0..tri.len()).into_par_iter().find_first(|&i| {
        let c = [centroids[3 * i], centroids[3 * i + 1], centroids[3 * i + 2]];
        let mut hit = false;
        grid.for_each_near(c, |j| {
            if hit || j <= i || !overlap(&boxes[i], &boxes[j]) || triangles[i].iter().any(|v| triangles[j].contains(v)) {
                return;
            }
            hit = triangles_meet(tri[i], tri[j]);
        });
        hit
    });
    if let Some(i) = sheet {
        let c = [centroids[3 * i], centroids[3 * i + 1], centroids[3 * i + 2]];
        let mut other = None;
        grid.for_each_near(c, |j| {
            if other.is_none() && j > i && overlap(&boxes[i], &boxes[j]) && !triangles[i].iter().any(|v| triangles[j].contains(v)) && triangles_meet(tri[i], tri[j]) {
                other = Some(j);
            }
        });
        return other.map(|j| Intersection::Sheet { a: triangles[i], b: triangles[j] });
    }
    if ring.len() < 2 {
        return None;
    }
    let segs: Vec<(P, P)> = (0..ring.len()).map(|k| (ring[k], ring[(k + 1) % ring.len()])).collect();
    let ring_box = bbox(ring);
    (0..tri.len()).into_par_iter().find_map_first(|i| {
        let b = &boxes[i];
        if !overlap(b, &ring_box) {
            return None;
        }
        segs.iter().position(|(p, q)| overlap(b, &bbox(&[*p, *q])) && segment_triangle(*p, *q, tri[i][0], tri[i][1], tri[i][2])).map(|k| Intersection::Ring {
            triangle: triangles[i],
            segment: [k, (k + 1) % ring.len()],
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [P; 3] = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];

    #[test]
    fn segments_through_and_past_a_triangle() {
        assert!(segment_triangle([0.5, 0.5, -1.0], [0.5, 0.5, 1.0], T[0], T[1], T[2]));
        assert!(!segment_triangle([1.5, 1.5, -1.0], [1.5, 1.5, 1.0], T[0], T[1], T[2]));
        assert!(!segment_triangle([0.5, 0.5, 0.1], [0.5, 0.5, 1.0], T[0], T[1], T[2]));
        // touching at an end point counts
        assert!(segment_triangle([0.5, 0.5, 0.0], [0.5, 0.5, 1.0], T[0], T[1], T[2]));
        // coplanar: inside, crossing an edge, outside
        assert!(segment_triangle([0.2, 0.2, 0.0], [0.3, 0.3, 0.0], T[0], T[1], T[2]));
        assert!(segment_triangle([-1.0, 0.5, 0.0], [1.0, 0.5, 0.0], T[0], T[1], T[2]));
        assert!(!segment_triangle([3.0, 3.0, 0.0], [4.0, 3.0, 0.0], T[0], T[1], T[2]));
    }

    #[test]
    fn a_flat_sheet_and_two_parallel_layers_do_not_intersect_but_a_tunnelled_one_does() {
        let d = crate::mesh::disk::lattice_disk(5.0, 1.0);
        let tris = d.triangles.clone();
        let n = d.sites.len();
        let flat: Vec<f64> = d.sites.iter().flat_map(|s| [s[0], s[1], 0.0]).collect();
        assert_eq!(first_intersection(&flat, &tris, &[]), None);
        // two copies, one 0.8 above the other: no intersection; one folded
        // through the other (tilted, so it crosses the plane): found
        let mut two = flat.clone();
        two.extend(d.sites.iter().flat_map(|s| [s[0], s[1], 0.8]));
        let mut tris2 = tris.clone();
        tris2.extend(tris.iter().map(|t| t.map(|i| i + n)));
        assert_eq!(first_intersection(&two, &tris2, &[]), None);
        let mut through = flat.clone();
        through.extend(d.sites.iter().flat_map(|s| [s[0], s[1], 0.3 * s[0] + 0.1]));
        assert!(matches!(first_intersection(&through, &tris2, &[]), Some(Intersection::Sheet { .. })));
        // a ring around the sheet misses it; a ring of radius 2 in its plane, 0.5 below, misses it; one crossing it does not
        let ring = |r: f64, z: f64| -> Vec<[f64; 3]> { (0..64).map(|k| { let a = k as f64 * std::f64::consts::TAU / 64.0; [r * a.cos(), r * a.sin(), z] }).collect() };
        assert_eq!(first_intersection(&flat, &tris, &ring(2.0, -0.5)), None);
        let tilted: Vec<f64> = d.sites.iter().flat_map(|s| [s[0], s[1], 0.4 * s[0]]).collect();
        assert!(matches!(first_intersection(&tilted, &tris, &ring(2.0, 0.0)), Some(Intersection::Ring { .. })));
    }
}
