//! Fuzzing the inputs a user can break: scene files and LAMMPS data files,
//! mutated (values replaced by NaN, infinities, huge, tiny, negative and
//! zero numbers; lines swapped, duplicated, dropped; the text truncated).
//! `dcone eval` and `dcone minimize` never panic, never outlive their time
//! limit, and never exit 0 with a non-finite number in their output.
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BASE_SCENE: &str = "[sheet]\nradius = 6.0\n[initial]\nnoise = 0.01\nseed = 3\nz0 = 1.122\n[stretch]\nk = 5.7e5\n[bend]\nJ = 2850.0\n[self_avoid]\nepsilon = 100.0\nsigma = 1.0\n[hole]\nradius = 3.0\ncount = 336\n[load]\nforce = 200.0\n[minimize]\nftol = 1e-6\n";

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs dcone with `args`, killing it after `limit`: (exit code, stdout, seconds).
fn dcone(args: &[&str], limit: Duration) -> (Option<i32>, String, f64) {
    let t0 = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dcone")).args(args).stdout(Stdio::piped()).stderr(Stdio::null()).spawn().unwrap();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut out = String::new();
            use std::io::Read;
            child.stdout.take().unwrap().read_to_string(&mut out).unwrap();
            return (status.code(), out, t0.elapsed().as_secs_f64());
        }
        if t0.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("dcone {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Every number of a JSON value is finite (JSON has no NaN: dcone writes null).
fn nulls(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(path.into()),
        serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| nulls(x, &format!("{path}.{k}"), out)),
        serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(k, x)| nulls(x, &format!("{path}[{k}]"), out)),
        _ => {}
    }
}

/// The checks on one scene (and optional data file).
fn check(scene: &Path, data: Option<&Path>) {
    let scene_s = scene.to_str().unwrap();
    let mut eval = vec!["--threads", "1", "eval", scene_s, "--json"];
    let mut min = vec!["--threads", "1", "minimize", scene_s, "--json", "--time-limit", "2", "--max-iterations", "40", "--no-stability"];
    if let Some(d) = data {
        for v in [&mut eval, &mut min] {
            v.extend(["--lammps-data", d.to_str().unwrap()]);
        }
    }
    let (code, out, _) = dcone(&eval, Duration::from_secs(60));
    assert!(matches!(code, Some(0 | 2 | 3)), "eval exited with {code:?} (a panic is 101)");
    if code == Some(0) {
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("eval printed no JSON ({e}): {out}"));
        let mut bad = Vec::new();
        nulls(&v, "", &mut bad);
        assert!(bad.is_empty(), "eval exited 0 with non-finite {bad:?}");
    }
    let (code, out, seconds) = dcone(&min, Duration::from_secs(60));
    assert!(matches!(code, Some(0 | 2 | 3)), "minimize exited with {code:?}");
    // 2 s of minimization, plus building the model and writing the report
    assert!(seconds < 20.0, "minimize took {seconds} s with --time-limit 2");
    if code == Some(0) {
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["status"], "converged", "{out}");
        let mut bad = Vec::new();
        nulls(&v, "", &mut bad);
        // the skipped second-order check leaves its fields null, by design
        bad.retain(|p| !p.starts_with(".lambda"));
        assert!(bad.is_empty(), "minimize exited 0 with non-finite {bad:?}");
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Value(usize, &'static str),
    Swap(usize, usize),
    Duplicate(usize),
    Drop(usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let values = prop::sample::select(vec!["nan", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-1", "0.5", "18446744073709551617", "abc", ""]);
    prop_oneof![
        (any::<usize>(), values).prop_map(|(k, v)| Mutation::Value(k, v)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        any::<usize>().prop_map(Mutation::Duplicate),
        any::<usize>().prop_map(Mutation::Drop),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Applies a mutation: `Value` replaces the k-th number of the text.
fn mutate(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len();
    if n == 0 {
        return String::new();
    }
    match m {
        Mutation::Value(k, v) => {
            let spans: Vec<(usize, usize, usize)> = lines
                .iter()
                .enumerate()
                .flat_map(|(li, l)| {
                    let mut out = Vec::new();
                    let b = l.as_bytes();
                    let mut i = 0;
                    while i < b.len() {
                        if b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
                            let s = i;
                            while i < b.len() && (b[i].is_ascii_alphanumeric() || b"-+.".contains(&b[i])) {
                                i += 1;
                            }
                            out.push((li, s, i));
                        } else {
                            i += 1;
                        }
                    }
                    out
                })
                .collect();
            if let Some(&(li, s, e)) = spans.get(k % spans.len().max(1)) {
                let l = &lines[li];
                lines[li] = format!("{}{v}{}", &l[..s], &l[e..]);
            }
        }
        Mutation::Swap(a, b) => lines.swap(a % n, b % n),
        Mutation::Duplicate(a) => {
            let l = lines[a % n].clone();
            lines.insert(a % n, l);
        }
        Mutation::Drop(a) => {
            lines.remove(a % n);
        }
        Mutation::Truncate(a) => {
            let t = lines.join("\n");
            let cut = a % (t.len() + 1);
            let cut = (0..=cut).rev().find(|&c| t.is_char_boundary(c)).unwrap_or(0);
            return t[..cut].to_string();
        }
    }
    lines.join("\n") + "\n"
}

proptest! {
    // a fixed seed keeps CI reproducible; DCONE_FUZZ_SEED=N explores other cases
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, rng_seed: fuzz_seed(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_scene_files_never_panic_hang_or_pass_off_non_finite_numbers(m in mutation(), m2 in mutation()) {
        let text = mutate(&mutate(BASE_SCENE, &m), &m2);
        let path = dir().join(format!("scene-{}.toml", std::thread::current().name().unwrap_or("t").replace(':', "_")));
        std::fs::write(&path, &text).unwrap();
        check(&path, None);
    }

    #[test]
    fn mutated_lammps_data_files_never_panic_hang_or_pass_off_non_finite_numbers(m in mutation(), m2 in mutation()) {
        let base = base_data();
        let text = mutate(&mutate(&base, &m), &m2);
        let d = dir();
        let path = d.join("mutated.data");
        std::fs::write(&path, &text).unwrap();
        let scene = d.join("data-scene.toml");
        std::fs::write(&scene, BASE_SCENE).unwrap();
        check(&scene, Some(&path));
    }
}

fn fuzz_seed() -> proptest::test_runner::RngSeed {
    proptest::test_runner::RngSeed::Fixed(std::env::var("DCONE_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20261216))
}

/// Found by the fuzzing: a dihedral line duplicated (here in place of the
/// one before it) gave an edge two hinges and panicked in the bend term; it
/// is refused, naming the edge and the entries.
#[test]
fn a_duplicated_dihedral_is_refused() {
    let base = base_data();
    let lines: Vec<&str> = base.lines().collect();
    let at = lines.iter().position(|l| l.trim() == "Dihedrals").expect("Dihedrals section") + 2;
    let mut m: Vec<&str> = lines.clone();
    m[at] = lines[at + 1];
    let d = dir();
    let path = d.join("dup-dihedral.data");
    std::fs::write(&path, m.join("\n") + "\n").unwrap();
    let scene = d.join("dup-scene.toml");
    std::fs::write(&scene, BASE_SCENE).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dcone")).args(["eval", scene.to_str().unwrap(), "--lammps-data", path.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("two dihedrals share the edge") && err.contains("entries 1 and 2"), "{err}");
}

/// The base scene exported as a LAMMPS data file by dcone itself.
fn base_data() -> String {
    static DATA: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    DATA.get_or_init(|| {
        let d = dir().join("export");
        let scene = dir().join("base.toml");
        std::fs::write(&scene, BASE_SCENE).unwrap();
        let (code, _, _) = dcone(&["export-lammps", scene.to_str().unwrap(), "--out", d.to_str().unwrap()], Duration::from_secs(60));
        assert_eq!(code, Some(0));
        std::fs::read_to_string(d.join("model.data")).unwrap()
    })
    .clone()
}

#[test]
fn the_degenerate_starts_of_the_issue_end_quickly_and_loudly() {
    let d = dir();
    // a fold whose layers coincide: refused by the scene's range, naming the field
    let scene = d.join("tiny-fold.toml");
    std::fs::write(&scene, format!("{BASE_SCENE}\n").replace("[initial]\n", "[initial]\nshape = \"fold\"\nfold_radius = 1e-30\n")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dcone")).args(["minimize", scene.to_str().unwrap(), "--time-limit", "5"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("initial.fold_radius") && err.contains("0.05 <= fold_radius") && err.contains("tiny-fold.toml"), "{err}");
    // two vertices at the same position in a data file: refused before any work, naming both ids
    let base = base_data();
    let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
    let atoms = lines.iter().position(|l| l.trim_start().starts_with("Atoms")).unwrap();
    let first = atoms + 2;
    let xyz: Vec<String> = lines[first].split_whitespace().skip(3).take(3).map(str::to_string).collect();
    let mut second: Vec<String> = lines[first + 50].split_whitespace().map(str::to_string).collect();
    second.splice(3..6, xyz);
    let id = second[0].clone();
    lines[first + 50] = second.join(" ");
    let data = d.join("same-position.data");
    std::fs::write(&data, lines.join("\n") + "\n").unwrap();
    let base_scene = d.join("data-base.toml");
    std::fs::write(&base_scene, BASE_SCENE).unwrap();
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_dcone")).args(["minimize", base_scene.to_str().unwrap(), "--lammps-data", data.to_str().unwrap(), "--time-limit", "5"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(t0.elapsed().as_secs_f64() < 10.0);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("ids 1 and {id}")) || err.contains(&format!("and {id} are")), "{err}");
    // eval on it: finite (huge) energies are reported; a NaN start is refused
    let (code, _, _) = dcone(&["eval", base_scene.to_str().unwrap(), "--lammps-data", data.to_str().unwrap(), "--json"], Duration::from_secs(30));
    assert!(matches!(code, Some(0 | 3)));
}
