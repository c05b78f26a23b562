//! The evaluations since the last checkpoint (`journal/` in the run's
//! directory), so that a run killed between checkpoints loses no
//! minimization it finished.
//!
//! A checkpoint is written when a row is accepted; between two, a bracket
//! may take dozens of trials (on the paper's sheet 400 to 1,100 s, each
//! trial 20 to 400 s). Every [`Runner::evaluate`](super::Runner) (a
//! minimization, its second-order check and tangent) writes its result
//! here, one file per evaluation, keyed by everything the evaluation reads
//! (its start, target, branch, travel, iteration limit, whether it runs
//! Newton-Raphson, the soft mode handed to it). A resumed run replays the
//! journal in order: an evaluation whose key is the next entry's takes that
//! entry's result instead of computing it, and the run goes on exactly as
//! the interrupted one did. The next checkpoint clears the journal.
//!
//! What an evaluation leaves behind besides its result is the factor it
//! held (the next trial's preconditioner or chord, and its vertex order):
//! the check's at the evaluated state, which a resumed run rebuilds as a
//! checkpoint's; the minimizer's own (a departed or failed trial's), of the
//! Hessian at one of its iterates, which the entry keeps with the shift and
//! a fingerprint of the matrix; or none. A journal is replayed up to its
//! last entry whose factor the resumed run can rebuild, so that the curve
//! after the replay is the uninterrupted run's to the last bit; the entries
//! after it (a factor of another matrix, or a failed factorization's) are
//! computed again. Time: each entry carries its profile, added to
//! the row it belongs to and to the run's seconds.
use super::trial::Candidate;
use crate::error::{Error, Result};
use crate::profile::Breakdown;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The factor an evaluation left held.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub enum Held {
    /// None.
    Nothing,
    /// The second-order check's at the evaluated state, with its vertex order.
    Check(Vec<u32>),
    /// Another (a minimizer's, of the Hessian at one of its iterates, maybe
    /// shifted): what it factorized, and the factor's state besides its values.
    Factor { made: crate::sparse_cholesky::Made, order: Vec<u32>, single: bool, tag: Option<(u64, u64)> },
    /// One a resumed run cannot rebuild (a failed factorization's, or
    /// one of a matrix other than the evaluation's Hessian).
    Other,
}

/// One evaluation. (`key` and `held` first: [`Journal::open`] reads only them.)
#[derive(Clone, Serialize, Deserialize)]
pub struct Entry {
    pub key: u64,
    pub held: Held,
    pub candidate: Candidate,
    /// The check's lowest mode (not serialized with the stability elsewhere).
    pub mode: Vec<f64>,
    /// Where its time went.
    pub spent: Breakdown,
}

impl Entry {
    /// The candidate with its mode put back.
    pub fn into_candidate(self) -> Candidate {
        let mut c = self.candidate;
        if let Some(s) = c.stability.as_mut() {
            s.mode = self.mode;
        }
        c
    }
}

/// The key of an evaluation: a 64-bit hash (FNV-1a over the words, as
/// the factor's fingerprints) of everything it reads.
pub struct Key(u64);

impl Key {
    pub fn new() -> Key {
        Key(crate::sparse_cholesky::FNV_OFFSET)
    }
    pub fn word(self, w: u64) -> Key {
        Key(crate::sparse_cholesky::fnv_step(self.0, w))
    }
    pub fn f64s(self, v: &[f64]) -> Key {
        v.iter().fold(self.word(v.len() as u64), |k, x| k.word(x.to_bits()))
    }
    pub fn str(self, s: &str) -> Key {
        s.bytes().fold(self.word(s.len() as u64), |k, b| k.word(b as u64))
    }
    pub fn finish(self) -> u64 {
        self.0
    }
}

/// The journal of one run directory. Entries are read from their files as
/// they are replayed, one at a time (a bracket's on the paper's sheet may
/// be a gigabyte).
pub struct Journal {
    dir: PathBuf,
    /// Entries to replay (files `0..replay`), and the next one.
    replay: usize,
    next: usize,
    /// Files in the directory (the next one's number).
    files: usize,
}

fn file(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("{i:06}.bin"))
}

/// The leading fields `T` of entry `i` (None: no file, or unreadable).
fn read<T: serde::de::DeserializeOwned>(dir: &Path, i: usize) -> Option<T> {
    let bytes = std::fs::read(file(dir, i)).ok()?;
    postcard::take_from_bytes::<T>(&bytes).ok().map(|(t, _)| t)
}

impl Journal {
    /// The journal of the run in `run_dir`: emptied for a new run; for a
    /// resumed one, its entries up to the last whose factor can be rebuilt
    /// (the rest removed, as far as the directory lets it), unreadable
    /// entries ending it.
    pub fn open(run_dir: &Path, resume: bool) -> Journal {
        let dir = run_dir.join("journal");
        let mut replay = 0;
        if resume {
            for i in 0.. {
                let Some((_key, held)) = read::<(u64, Held)>(&dir, i) else { break };
                if held != Held::Other {
                    replay = i + 1;
                }
            }
        }
        let j = Journal { dir, files: replay, replay, next: 0 };
        let _ = j.remove_from(replay);
        j
    }

    /// Entries waiting to be replayed.
    pub fn pending(&self) -> usize {
        self.replay - self.next
    }

    /// The next entry, if its key is `key`: taken. Otherwise (or where its
    /// file cannot be read) the rest of the journal is dropped (the run has
    /// gone another way) and None.
    pub fn take(&mut self, key: u64) -> Option<Entry> {
        if self.pending() == 0 {
            return None;
        }
        match read::<Entry>(&self.dir, self.next) {
            Some(e) if e.key == key => {
                self.next += 1;
                Some(e)
            }
            _ => {
                self.discard();
                None
            }
        }
    }

    /// Drops the entries not replayed (their files too, so that a later
    /// resume does not meet them after this run's new entries).
    pub fn discard(&mut self) {
        if self.pending() > 0 {
            let _ = self.remove_from(self.next);
            self.files = self.next;
            self.replay = self.next;
        }
    }

    /// Writes an evaluation's entry (atomically).
    pub fn record(&mut self, e: &Entry) -> Result<()> {
        std::fs::create_dir_all(&self.dir).map_err(|err| Error::io(&self.dir, err))?;
        let bytes = postcard::to_allocvec(e).map_err(|err| Error::io(&self.dir, std::io::Error::other(err.to_string())))?;
        crate::io::write_atomic(&file(&self.dir, self.files), bytes)?;
        self.files += 1;
        Ok(())
    }

    /// Empties the journal (a checkpoint was written).
    pub fn clear(&mut self) -> Result<()> {
        self.remove_from(0)?;
        self.replay = 0;
        self.next = 0;
        self.files = 0;
        Ok(())
    }

    /// Removes the files from number `i` on.
    fn remove_from(&self, i: usize) -> Result<()> {
        let Ok(dir) = std::fs::read_dir(&self.dir) else { return Ok(()) };
        for f in dir.flatten() {
            let name = f.file_name();
            let n = name.to_str().and_then(|s| s.strip_suffix(".bin")).and_then(|s| s.parse::<usize>().ok());
            if n.is_none_or(|n| n >= i) {
                std::fs::remove_file(f.path()).map_err(|err| Error::io(&f.path(), err))?;
            }
        }
        Ok(())
    }
}

impl Held {
    /// For the log.
    pub fn describe(&self) -> &'static str {
        match self {
            Held::Nothing => "no factor held",
            Held::Check(_) => "the check's factor held",
            Held::Factor { .. } => "a minimizer's factor held",
            Held::Other => "a factor held that cannot be rebuilt",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::solve::Target;
    use crate::continuation::trial::Verdict;
    use crate::minimize::{Report, Termination};

    fn entry(key: u64, held: Held) -> Entry {
        let report = Report { method: "newton".into(), status: Termination::Departed, message: "far".into(), iterations: 7, evaluations: 9, hvps: 0, factorizations: 3, energy: -1.5, max_force: f64::NAN, force_norm: f64::INFINITY, tip_z: -0.25, seconds: 0.5 };
        let stability = crate::stability::Stability { lambda_min: -1e-9, lambda_min_all: f64::NAN, lambda_rotation: 0.0, shift: 1e-7, steps: 5, residual: 2e-10, mode: Vec::new() };
        let candidate = Candidate {
            target: Target::Displacement(0.3),
            x: vec![0.1, -0.0, f64::MIN_POSITIVE],
            force: 12.5,
            z: 0.3,
            report,
            energies: Default::default(),
            stability: Some(stability),
            spectrum: Default::default(),
            branch: "+mode".into(),
            tangent: None,
            slope: f64::NAN,
            moved: 0.2,
            reach: f64::INFINITY,
            verdict: Verdict::Departed,
            antisymmetric: Some((-2e-9, true)),
        };
        Entry { key, candidate, mode: vec![0.6, 0.8, 0.0], held, spent: Default::default() }
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dcone-journal-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn entries_round_trip_bit_for_bit_with_their_mode() {
        let d = dir("roundtrip");
        let mut j = Journal::open(&d, false);
        j.record(&entry(7, Held::Check(vec![2, 0, 1]))).unwrap();
        let mut j = Journal::open(&d, true);
        assert_eq!(j.pending(), 1);
        assert!(j.take(8).is_none(), "another key");
        // (a mismatch drops the rest: nothing left to replay, no file left)
        assert_eq!(j.pending(), 0);
        assert_eq!(std::fs::read_dir(d.join("journal")).unwrap().count(), 0);
        j.record(&entry(7, Held::Check(vec![2, 0, 1]))).unwrap();
        let mut j = Journal::open(&d, true);
        let e = j.take(7).expect("the entry");
        assert_eq!(e.held, Held::Check(vec![2, 0, 1]));
        let c = e.into_candidate();
        assert_eq!(c.stability.as_ref().unwrap().mode, vec![0.6, 0.8, 0.0]);
        assert!(c.slope.is_nan() && c.report.max_force.is_nan() && c.report.force_norm == f64::INFINITY);
        assert_eq!(c.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), [0.1f64, -0.0, f64::MIN_POSITIVE].map(f64::to_bits));
        assert_eq!((c.verdict, c.target, c.antisymmetric, c.branch.as_str()), (Verdict::Departed, Target::Displacement(0.3), Some((-2e-9, true)), "+mode"));
        assert_eq!(c.report.status, Termination::Departed);
    }

    #[test]
    fn a_journal_is_replayed_up_to_its_last_rebuildable_factor() {
        let d = dir("prefix");
        let mut j = Journal::open(&d, false);
        for (k, held) in [(1, Held::Nothing), (2, Held::Check(vec![0])), (3, Held::Other), (4, Held::Other)] {
            j.record(&entry(k, held)).unwrap();
        }
        let mut j = Journal::open(&d, true);
        assert_eq!(j.pending(), 2);
        assert_eq!(std::fs::read_dir(d.join("journal")).unwrap().count(), 2, "the entries after it removed");
        assert!(j.take(1).is_some() && j.take(2).is_some() && j.take(3).is_none());
        // a new run empties it; a checkpoint too
        j.record(&entry(5, Held::Nothing)).unwrap();
        assert_eq!(Journal::open(&d, false).pending(), 0);
        let mut j = Journal::open(&d, true);
        assert_eq!(j.pending(), 0, "a new run's open removed the files");
        j.record(&entry(6, Held::Nothing)).unwrap();
        j.clear().unwrap();
        assert_eq!(Journal::open(&d, true).pending(), 0);
    }

    #[test]
    fn keys_tell_apart_what_an_evaluation_reads() {
        let k = |x: &[f64], s: &str| Key::new().f64s(x).str(s).finish();
        assert_eq!(k(&[1.0, 2.0], "a"), k(&[1.0, 2.0], "a"));
        assert_ne!(k(&[1.0, 2.0], "a"), k(&[1.0, 2.0 + f64::EPSILON * 2.0], "a"));
        assert_ne!(k(&[1.0, 2.0], "a"), k(&[1.0, 2.0], "b"));
        assert_ne!(k(&[1.0], "a"), k(&[1.0, 0.0], "a"));
        assert_ne!(k(&[0.0], ""), k(&[-0.0], ""));
    }
}
