//! A kink of a branch past the R = 100 d-cone is crossed, not reported as
//! a jump. `data/states/r100_z6.17.f64` is the equilibrium of
//! `problems/bench/run_r100.toml` at z = 6.17 sigma on its folded branch
//! (the run's own path, commit fde340d; 28,789 vertices, f64
//! little-endian). Between z = 6.176 and 6.179 contacts change and
//! lambda_min falls from 5.4e-3 to 1.1e-3 at once: the tangent turns, so a
//! step across it lands beyond its reach from the tangent's prediction.
//! Walked in steps of 3e-3 the branch goes on through it, F rising,
//! no state lost (README, Kinks of the folded branch); the run with the
//! binary before bracketed it and, where the bracket was already as
//! narrow as its tolerance, reported a `jump` or a `bifurcation`. Here the
//! one step 6.17 -> 6.20, its bracket tolerance wider than the step, must
//! land on the state the fine walk (steps of 2.5e-3) reaches, and say
//! nothing happened.
use dcone::continuation::RunState;
use dcone::scene::{build_model, Scene};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixture() -> Vec<f64> {
    let bytes = std::fs::read(root().join("data/states/r100_z6.17.f64")).unwrap();
    bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect()
}

/// `run_r100.toml` from z = 6.17 to 6.20 in steps of `step`, branch ends
/// located to `tolerance`.
fn scene(step: f64, tolerance: f64) -> Scene {
    let text = std::fs::read_to_string(root().join("problems/bench/run_r100.toml")).unwrap();
    let head = &text[..text.find("[run]").unwrap()];
    let run = format!("[run]\ncontrol = \"displacement\"\nstart = 6.17\nstep = {step}\nmax_step = {step}\nmax_z = 6.2\nfc_tolerance = {tolerance}\ntrace_back = false\n");
    Scene::from_toml(&format!("{head}{run}[minimize]\nmethod = \"newton-pcg\"\n")).unwrap()
}

fn walk(step: f64, tolerance: f64, name: &str) -> RunState {
    let scene = scene(step, tolerance);
    let model = build_model(&scene);
    let x = fixture();
    assert_eq!(x.len(), model.mesh.positions.len());
    let start = RunState::start(scene.clone(), x, step, None);
    let dir = std::env::temp_dir().join(format!("dcone-kink-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = dcone::continuation::run(scene, model, &dir, Some(start), false, false).unwrap();
    assert!(!s.failed, "{name}: {:?}", s.finished);
    s
}

fn located(s: &RunState) -> Vec<&str> {
    let kinds = ["jump", "bifurcation", "limit_point", "branch_found", "symmetry_breaking", "dcone"];
    s.events.iter().map(|e| e.kind.as_str()).filter(|k| kinds.contains(k)).collect()
}

#[test]
fn a_kink_past_the_r100_dcone_is_crossed_as_the_fine_walk_crosses_it() {
    let fine = walk(2.5e-3, 1e-3, "fine");
    // a bracket as wide as the step (4 % of z): a step that lands beyond
    // its reach is an end of the branch unless it is shown to be a kink
    // (without that test this step reported a `bifurcation`, 0 bisections)
    let coarse = walk(3e-2, 0.05, "coarse");
    let zs = |s: &RunState| s.rows.iter().map(|r| r.z).collect::<Vec<f64>>();
    eprintln!("fine: {:?}", fine.rows.iter().map(|r| (r.z, r.force, r.lambda_min)).collect::<Vec<_>>());
    eprintln!("coarse: {:?}", coarse.rows.iter().map(|r| (r.z, r.force, r.lambda_min)).collect::<Vec<_>>());
    // the fine walk meets the kink: lambda_min falls more than twofold in one step, F goes on rising
    assert!(located(&fine).is_empty(), "{:?}", fine.events);
    let f = &fine.rows;
    assert!(f.windows(2).any(|w| w[1].lambda_min < 0.5 * w[0].lambda_min), "no kink on the fine walk");
    assert!(f.windows(2).all(|w| w[1].force > w[0].force && w[1].status == "minimum"));
    // the coarse step crosses it: no event, its rows the midpoint and the end
    assert!(located(&coarse).is_empty(), "{:?}", coarse.events);
    let zc = zs(&coarse);
    assert_eq!(zc.len(), 3, "{zc:?}");
    assert!((zc[1] - 6.185).abs() < 1e-9 && (zc[2] - 6.2).abs() < 1e-9, "{zc:?}");
    // on the fine walk's states: the same F at z = 6.185 and 6.2, the same sheet at 6.2
    for r in &coarse.rows[1..] {
        let g = f.iter().find(|q| (q.z - r.z).abs() < 1e-9).expect("the fine walk has the coarse z");
        assert!((r.force - g.force).abs() < 1e-4 * g.force, "z = {}: F {} against the fine walk's {}", r.z, r.force, g.force);
    }
    let far = coarse.x.iter().zip(&fine.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(far < 1e-2, "the coarse and fine states at z = 6.2 differ by {far} sigma");
}
