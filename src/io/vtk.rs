//! Legacy VTK (ASCII POLYDATA) for ParaView: the sheet's vertices and
//! triangles, with the displacement from the start and an optional vector
//! field (a force, or a mode) as point data.
use std::fmt::Write as _;

/// `x0`: the reference positions (for the displacement field); `field`: an
/// optional named vector field, 3 values per vertex.
pub fn polydata(title: &str, x: &[f64], x0: &[f64], triangles: &[[usize; 3]], field: Option<(&str, &[f64])>) -> String {
    let n = x.len() / 3;
    let mut s = String::with_capacity(80 * n + 40 * triangles.len());
    let _ = writeln!(s, "# vtk DataFile Version 3.0\n{}\nASCII\nDATASET POLYDATA\nPOINTS {n} double", title.replace('\n', " "));
    for c in x.chunks_exact(3) {
        let _ = writeln!(s, "{:.12e} {:.12e} {:.12e}", c[0], c[1], c[2]);
    }
    if triangles.is_empty() {
        let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
        for i in 0..n {
            let _ = writeln!(s, "1 {i}");
        }
    } else {
        let _ = writeln!(s, "POLYGONS {} {}", triangles.len(), 4 * triangles.len());
        for t in triangles {
            let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
        }
    }
    let _ = writeln!(s, "POINT_DATA {n}\nVECTORS displacement double");
    for (c, c0) in x.chunks_exact(3).zip(x0.chunks_exact(3)) {
        let _ = writeln!(s, "{:.9e} {:.9e} {:.9e}", c[0] - c0[0], c[1] - c0[1], c[2] - c0[2]);
    }
    if let Some((name, f)) = field {
        let _ = writeln!(s, "VECTORS {name} double");
        for c in f.chunks_exact(3) {
            let _ = writeln!(s, "{:.9e} {:.9e} {:.9e}", c[0], c[1], c[2]);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn counts_match_the_mesh() {
        let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5];
        let s = super::polydata("t", &x, &x, &[[0, 1, 2]], Some(("force", &x)));
        assert!(s.contains("POINTS 3 double"));
        assert!(s.contains("POLYGONS 1 4\n3 0 1 2\n"));
        assert_eq!(s.lines().count(), 5 + 3 + 2 + 2 + 3 + 1 + 3);
    }
}
