//! `dcone figures --quick` as CI runs it: every figure (PNG, SVG, CSV), the
//! table and figures.md are written, their numbers are finite and in the
//! ranges the physics allows, and a second invocation with `--from` reuses
//! every run instead of computing it again.
use std::path::{Path, PathBuf};
use std::process::Command;

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The numeric column `name` of a CSV written by dcone figures.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = read(path);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{}: no column {name} in {header:?}", path.display()));
    lines.filter_map(|l| l.split(',').nth(k).and_then(|v| v.parse().ok())).collect()
}

#[test]
fn figures_quick_writes_every_figure_and_the_table() {
    let out = std::env::temp_dir().join(format!("dcone-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let t0 = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_dcone")).args(["--threads", "1", "figures", "--quick", "--quiet", "--out", out.to_str().unwrap()]).output().unwrap();
    let first = t0.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "dcone figures --quick failed:\n{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    println!("{stdout}({first:.0} s)");
    for stem in ["fig6_force_z", "fig7b_collapse", "energies_z", "energy_maps", "fig7a_packing", "cone_force_z", "models"] {
        for ext in ["png", "svg", "csv"] {
            let p = out.join(format!("{stem}.{ext}"));
            let size = std::fs::metadata(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).len();
            assert!(size > 1000, "{} is only {size} bytes", p.display());
        }
    }
    for f in ["energy_before.vtk", "energy_after.vtk", "fig6_events.csv", "fig7b_fits.csv", "table.md", "table.csv", "figures.md"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // the VTK files carry every term's density as point data
    let vtk = read(&out.join("energy_after.vtk"));
    for k in ["SCALARS stretch", "SCALARS bend", "SCALARS self_avoid", "SCALARS hole"] {
        assert!(vtk.contains(k), "energy_after.vtk has no {k}");
    }
    // figures.md shows every figure and the table
    let md = read(&out.join("figures.md"));
    for png in ["fig6_force_z.png", "fig7b_collapse.png", "energies_z.png", "energy_maps.png", "fig7a_packing.png", "cone_force_z.png", "models.png"] {
        assert!(md.contains(&format!("({png})")), "figures.md does not show {png}");
    }
    let table = read(&out.join("table.md"));
    for q in ["exponent b of F ~ z^b before the d-cone", "collapse", "z of the first d-cone", "satellite d-cone", "cone: exponent", "analytic model"] {
        assert!(table.contains(q), "the table has no row on {q}");
    }
    // the fitted exponents lie between the plate (1) and the membrane (3)
    let fits = out.join("fig7b_fits.csv");
    for b in column(&fits, "exponent") {
        assert!(b > 1.0 && b < 3.0, "an exponent {b} outside (1, 3)");
    }
    for e in column(&fits, "exponent_err") {
        assert!(e.is_finite() && e > 0.0 && e < 0.2, "an exponent error {e}");
    }
    // the model choices: the reference has a d-cone, and every error is finite
    let models = out.join("models.csv");
    assert!(!column(&models, "dcone_force").is_empty());
    let errors = column(&models, "dcone_error");
    assert!(errors.iter().all(|e| e.is_finite() && *e >= 0.0), "{errors:?}");
    // a second invocation takes every run from the first
    let again = std::env::temp_dir().join(format!("dcone-figures-again-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&again);
    let o = Command::new(env!("CARGO_BIN_EXE_dcone"))
        .args(["--threads", "1", "figures", "--quick", "--out", again.to_str().unwrap(), "--from", out.join("runs").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("dcone run "), "a run was computed again:\n{stderr}");
    assert!(stderr.matches("reusing").count() >= 10, "{stderr}");
    assert_eq!(read(&out.join("table.md")), read(&again.join("table.md")), "the same runs give the same table");
    // `dcone bench models` is the models figure alone, from the same runs
    let bench = again.join("bench");
    let o = Command::new(env!("CARGO_BIN_EXE_dcone"))
        .args(["--threads", "1", "bench", "models", "--quick", "--quiet", "--out", bench.to_str().unwrap(), "--from", out.join("runs").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&out.join("models.csv")), read(&bench.join("models.csv")));
    let _ = std::fs::remove_dir_all(&again);
    let _ = std::fs::remove_dir_all(PathBuf::from(&out));
}
