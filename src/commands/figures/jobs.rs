//! The runs behind the figures: each is `dcone run` or `dcone md` on a
//! scene written to `OUT/scenes/NAME.toml`, into `OUT/runs/NAME`, as a child
//! process of this binary (its own log, checkpoints and progress). A run
//! whose directory (or one given with `--from`) already holds the same
//! scene, finished, is reused; an unfinished one is resumed.
use crate::commands::compare::{read_curve, Curve};
use crate::commands::md::MdCheckpoint;
use crate::continuation::output::read_checkpoint;
use crate::continuation::state::RunState;
use crate::scene::Scene;
use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A finished quasi-static run.
pub struct QsRun {
    pub name: String,
    pub dir: PathBuf,
    pub state: RunState,
}

impl QsRun {
    /// Wall-clock seconds of the run, every invocation together.
    pub fn seconds(&self) -> f64 {
        self.state.seconds
    }
}

/// A finished MD pull.
pub struct MdRun {
    pub name: String,
    pub dir: PathBuf,
    pub curve: Curve,
    pub velocity: f64,
    pub seconds: f64,
}

pub struct Jobs {
    out: PathBuf,
    from: Vec<PathBuf>,
    exe: PathBuf,
    threads: Option<usize>,
    quiet: bool,
}

/// `dir` holds a finished `dcone run` of `scene`.
fn finished_run(dir: &Path, scene: &Scene) -> Option<RunState> {
    let s = read_checkpoint(&dir.join("checkpoint.json")).ok()?;
    (s.scene == *scene && s.finished.is_some()).then_some(s)
}

/// `dir` holds a finished `dcone md` of `scene`.
fn finished_md(dir: &Path, scene: &Scene) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("checkpoint.json")) else { return false };
    let Ok(ck) = serde_json::from_str::<MdCheckpoint>(&text) else { return false };
    // the checkpoint holds the pull's scene (no tip load, no rotation pin)
    ck.scene == crate::commands::md::pull_scene(scene.clone()) && ck.spec == scene.md && dir.join("md.json").exists() && md_done(&ck)
}

/// The pull reached its end (md.max_z or md.steps).
fn md_done(ck: &MdCheckpoint) -> bool {
    ck.spec.total_steps().is_ok_and(|n| ck.state.step >= n)
}

impl Jobs {
    pub fn new(out: &Path, from: &[PathBuf], threads: Option<usize>, quiet: bool) -> anyhow::Result<Self> {
        for d in ["scenes", "runs"] {
            std::fs::create_dir_all(out.join(d)).with_context(|| format!("creating {}", out.join(d).display()))?;
        }
        for f in from {
            if !f.is_dir() {
                bail!("--from {}: not a directory (give run directories written by dcone run or dcone md, or a directory holding them)", f.display());
            }
        }
        let exe = std::env::current_exe().context("locating the dcone binary")?;
        Ok(Jobs { out: out.to_path_buf(), from: from.to_vec(), exe, threads, quiet })
    }

    fn say(&self, line: &str) {
        if !self.quiet {
            eprintln!("figures: {line}");
        }
    }

    /// The scene file of run `name` (rewritten each time; the run's checkpoint
    /// is what guards against a run of another scene).
    fn scene_file(&self, name: &str, scene: &Scene) -> anyhow::Result<PathBuf> {
        let path = self.out.join("scenes").join(format!("{name}.toml"));
        let text = format!("# written by dcone figures for the run {name}\n{}", toml::to_string(scene).context("writing a scene as TOML")?);
        crate::io::write_atomic(&path, &text)?;
        Ok(path)
    }

    /// Runs this binary with `args`; on a terminal the child draws its own
    /// progress bar, otherwise it is quiet (its log is in its run.log).
    fn child(&self, args: &[&std::ffi::OsStr], what: &str, tolerated: &[i32]) -> anyhow::Result<()> {
        use std::io::IsTerminal;
        let mut c = Command::new(&self.exe);
        if let Some(n) = self.threads {
            c.arg("--threads").arg(n.to_string());
        }
        let bar = !self.quiet && std::io::stderr().is_terminal();
        c.args(args.iter().filter(|a| !(bar && **a == "--quiet"))).stdout(Stdio::null()).stderr(if self.quiet { Stdio::null() } else { Stdio::inherit() });
        let status = c.status().with_context(|| format!("starting {} for {what}", self.exe.display()))?;
        match status.code() {
            Some(0) => Ok(()),
            Some(k) if tolerated.contains(&k) => Ok(()),
            _ => bail!("{what}: {} exited with {status}; its log is in its run directory", self.exe.display()),
        }
    }

    /// Where under `--from` a run named `name` may be, in the order looked at:
    /// `DIR/NAME`, `DIR/runs/NAME` (a figures output), `DIR` itself.
    fn from_candidates<'a>(&'a self, name: &'a str) -> impl Iterator<Item = PathBuf> + 'a {
        self.from.iter().flat_map(move |f| [f.join(name), f.join("runs").join(name), f.clone()])
    }

    /// The quasi-static run `name` of `scene`, reused, resumed or run.
    pub fn quasi(&self, name: &str, scene: &Scene) -> anyhow::Result<QsRun> {
        if let Some((dir, state)) = self.from_candidates(name).find_map(|dir| finished_run(&dir, scene).map(|s| (dir, s))) {
            self.say(&format!("{name}: reusing {}", dir.display()));
            return Ok(QsRun { name: name.into(), dir, state });
        }
        let dir = self.out.join("runs").join(name);
        let ck = dir.join("checkpoint.json");
        if ck.exists() {
            let s = read_checkpoint(&ck)?;
            if s.scene != *scene {
                let changed = crate::commands::run::scene_changes(&s.scene, scene);
                bail!("{} holds a run of another scene ({}); remove it or use another --out", dir.display(), changed.join("; "));
            }
            if s.finished.is_some() {
                self.say(&format!("{name}: done before ({:.1} s)", s.seconds));
                return Ok(QsRun { name: name.into(), dir, state: s });
            }
        }
        let file = self.scene_file(name, scene)?;
        let resume = ck.exists();
        self.say(&format!("{name}: dcone run {}{} -> {}", file.display(), if resume { " --resume" } else { "" }, dir.display()));
        let mut args: Vec<&std::ffi::OsStr> = vec!["run".as_ref(), file.as_os_str(), "--out".as_ref(), dir.as_os_str(), "--quiet".as_ref()];
        if resume {
            args.push("--resume".as_ref());
        }
        // exit 3: the run ended on a failure it reports (kept: its rows are real)
        self.child(&args, name, &[3])?;
        let state = read_checkpoint(&ck)?;
        self.say(&format!("{name}: {} after {} rows, {:.1} s", state.finished.as_deref().unwrap_or("stopped"), state.rows.len(), state.seconds));
        Ok(QsRun { name: name.into(), dir, state })
    }

    /// The MD pull `name` of `scene` (its [md] as given), reused, resumed or run.
    pub fn md(&self, name: &str, scene: &Scene) -> anyhow::Result<MdRun> {
        let dir = match self.from_candidates(name).find(|dir| finished_md(dir, scene)) {
            Some(d) => {
                self.say(&format!("{name}: reusing {}", d.display()));
                d
            }
            None => {
                let dir = self.out.join("runs").join(name);
                if !finished_md(&dir, scene) {
                    let ck = dir.join("checkpoint.json");
                    let resume = ck.exists();
                    if resume {
                        let text = std::fs::read_to_string(&ck).with_context(|| format!("reading {}", ck.display()))?;
                        let old: MdCheckpoint = serde_json::from_str(&text).with_context(|| format!("{} is not a dcone md checkpoint", ck.display()))?;
                        if old.scene != crate::commands::md::pull_scene(scene.clone()) {
                            bail!("{} holds a pull of another scene; remove it or use another --out", dir.display());
                        }
                    }
                    let file = self.scene_file(name, scene)?;
                    self.say(&format!("{name}: dcone md {}{} -> {}", file.display(), if resume { " --resume" } else { "" }, dir.display()));
                    let mut args: Vec<&std::ffi::OsStr> = vec!["md".as_ref(), file.as_os_str(), "--out".as_ref(), dir.as_os_str(), "--quiet".as_ref()];
                    if resume {
                        args.push("--resume".as_ref());
                    }
                    self.child(&args, name, &[])?;
                }
                dir
            }
        };
        let curve = read_curve(&dir)?;
        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("md.json"))?)?;
        let seconds = json["seconds"].as_f64().unwrap_or(f64::NAN);
        let velocity = json["velocity"].as_f64().unwrap_or(f64::NAN);
        self.say(&format!("{name}: MD at V = {velocity}, {} rows, {seconds:.1} s", curve.points.len()));
        Ok(MdRun { name: name.into(), dir, curve, velocity, seconds })
    }
}
