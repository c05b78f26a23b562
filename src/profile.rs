//! Where the time goes: process-wide counters of wall time and calls per
//! phase of the solver, read as differences of two [`snapshot`]s (a step,
//! a run), and the peak resident memory.
//!
//! Two kinds of phase. *Kernels* (assembly, symbolic analysis, numeric
//! factorization, solves, Hessian-vector products, energy evaluations) are
//! exclusive: a kernel called inside another kernel on the same thread is
//! not timed again, so their times add up to at most the wall time.
//! *Stages* (the minimizations, the second-order check, the predictor,
//! the bracketing of events) enclose kernels and may enclose each other:
//! the second-order check of a trial inside a bracketing counts in both.
use serde::{Deserialize, Serialize};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// A timed phase (see the module docs for kernels and stages).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Phase {
    // kernels
    Assembly,
    Symbolic,
    Numeric,
    Solve,
    Hvp,
    Evaluate,
    // stages
    Minimize,
    Check,
    Predictor,
    Bracketing,
}

const N: usize = 10;
const NAMES: [&str; N] = ["assembly", "symbolic", "numeric", "solve", "hvp", "evaluate", "minimize", "check", "predictor", "bracketing"];

impl Phase {
    fn index(self) -> usize {
        self as usize
    }
    fn kernel(self) -> bool {
        self.index() < 6
    }
}

/// Minimizer iterations (Newton steps and the like), counted apart from time.
static ITERATIONS: AtomicU64 = AtomicU64::new(0);
static NANOS: [AtomicU64; N] = [const { AtomicU64::new(0) }; N];
static CALLS: [AtomicU64; N] = [const { AtomicU64::new(0) }; N];

thread_local! {
    /// True while a kernel is timed on this thread.
    static IN_KERNEL: Cell<bool> = const { Cell::new(false) };
}

/// Times `f` as `phase`.
pub fn timed<R>(phase: Phase, f: impl FnOnce() -> R) -> R {
    let _t = Timer::start(phase);
    f()
}

/// Times its own life as a phase (see [`timed`]).
pub struct Timer {
    phase: Phase,
    /// None for a kernel inside a kernel (not timed again).
    t0: Option<Instant>,
}

impl Timer {
    pub fn start(phase: Phase) -> Timer {
        if !phase.kernel() {
            // a stage: only the outermost of its kind times; while it runs,
            // a snapshot counts its time so far (a row accepted inside a
            // stage then gets the stage's time up to it, not the rest's)
            let mut open = OPEN.lock().unwrap_or_else(|e| e.into_inner());
            let slot = &mut open[phase.index()];
            let t0 = Instant::now();
            match slot {
                Some((_, depth)) => *depth += 1,
                None => {
                    *slot = Some((t0, 1));
                    CALLS[phase.index()].fetch_add(1, Ordering::Relaxed);
                }
            }
            return Timer { phase, t0: Some(t0) };
        }
        let nested = IN_KERNEL.with(|k| k.replace(true));
        Timer { phase, t0: (!nested).then(Instant::now) }
    }
}

/// The outermost open stage of each kind: (its start, its nesting depth).
static OPEN: std::sync::Mutex<[Option<(Instant, u32)>; N]> = std::sync::Mutex::new([None; N]);

impl Drop for Timer {
    fn drop(&mut self) {
        let i = self.phase.index();
        if !self.phase.kernel() {
            let mut open = OPEN.lock().unwrap_or_else(|e| e.into_inner());
            if let Some((t0, depth)) = open[i] {
                if depth > 1 {
                    open[i] = Some((t0, depth - 1));
                } else {
                    NANOS[i].fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
                    open[i] = None;
                }
            }
            return;
        }
        if let Some(t0) = self.t0 {
            NANOS[i].fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
            CALLS[i].fetch_add(1, Ordering::Relaxed);
            IN_KERNEL.with(|k| k.set(false));
        }
    }
}

/// Counts one minimizer iteration.
pub fn iteration() {
    ITERATIONS.fetch_add(1, Ordering::Relaxed);
}

/// The counters at one moment.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot {
    at: Instant,
    nanos: [u64; N],
    calls: [u64; N],
    iterations: u64,
}

pub fn snapshot() -> Snapshot {
    let open = *OPEN.lock().unwrap_or_else(|e| e.into_inner());
    let at = Instant::now();
    Snapshot {
        at,
        // an open stage counts up to now
        nanos: std::array::from_fn(|i| NANOS[i].load(Ordering::Relaxed) + open[i].map_or(0, |(t0, _)| at.duration_since(t0).as_nanos() as u64)),
        calls: std::array::from_fn(|i| CALLS[i].load(Ordering::Relaxed)),
        iterations: ITERATIONS.load(Ordering::Relaxed),
    }
}

/// Seconds and calls of one phase.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Spent {
    pub seconds: f64,
    pub calls: u64,
}

/// Where the time of an interval went (`run.json`'s `profile`, one per step
/// in `profile.csv`). Kernels add up to at most `seconds`; `other` is the
/// rest (bookkeeping, outputs, vector algebra, the intersection checks).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Breakdown {
    pub seconds: f64,
    pub assembly: Spent,
    pub symbolic: Spent,
    /// Numeric factorizations (`calls` = factorizations, failed tries of a shift included).
    pub numeric: Spent,
    pub solve: Spent,
    pub hvp: Spent,
    /// Energy (and gradient) evaluations.
    pub evaluate: Spent,
    /// Wall time outside the kernels.
    pub other: f64,
    pub minimize: Spent,
    /// The second-order check with the tangent it factorizes for.
    pub check: Spent,
    pub predictor: Spent,
    /// Locating and leaving the ends of branches (trials inside count here too).
    pub bracketing: Spent,
    pub iterations: u64,
    /// Peak resident memory of the process so far (bytes; 0 where unknown).
    pub peak_rss: u64,
}

impl Snapshot {
    /// What happened between `self` and `later`.
    pub fn until(&self, later: &Snapshot) -> Breakdown {
        let s = |i: usize| Spent { seconds: (later.nanos[i] - self.nanos[i]) as f64 * 1e-9, calls: later.calls[i] - self.calls[i] };
        let seconds = later.at.duration_since(self.at).as_secs_f64();
        let kernels: f64 = (0..6).map(|i| s(i).seconds).sum();
        Breakdown {
            seconds,
            assembly: s(0),
            symbolic: s(1),
            numeric: s(2),
            solve: s(3),
            hvp: s(4),
            evaluate: s(5),
            other: (seconds - kernels).max(0.0),
            minimize: s(6),
            check: s(7),
            predictor: s(8),
            bracketing: s(9),
            iterations: later.iterations - self.iterations,
            peak_rss: peak_rss(),
        }
    }

    /// Until now.
    pub fn elapsed(&self) -> Breakdown {
        self.until(&snapshot())
    }
}

impl Breakdown {
    /// The sum of two intervals (the peak memory is the larger).
    pub fn add(&mut self, o: &Breakdown) {
        let add = |a: &mut Spent, b: &Spent| {
            a.seconds += b.seconds;
            a.calls += b.calls;
        };
        self.seconds += o.seconds;
        add(&mut self.assembly, &o.assembly);
        add(&mut self.symbolic, &o.symbolic);
        add(&mut self.numeric, &o.numeric);
        add(&mut self.solve, &o.solve);
        add(&mut self.hvp, &o.hvp);
        add(&mut self.evaluate, &o.evaluate);
        self.other += o.other;
        add(&mut self.minimize, &o.minimize);
        add(&mut self.check, &o.check);
        add(&mut self.predictor, &o.predictor);
        add(&mut self.bracketing, &o.bracketing);
        self.iterations += o.iterations;
        self.peak_rss = self.peak_rss.max(o.peak_rss);
    }

    fn phases(&self) -> [(&'static str, Spent); N] {
        [
            (NAMES[0], self.assembly),
            (NAMES[1], self.symbolic),
            (NAMES[2], self.numeric),
            (NAMES[3], self.solve),
            (NAMES[4], self.hvp),
            (NAMES[5], self.evaluate),
            (NAMES[6], self.minimize),
            (NAMES[7], self.check),
            (NAMES[8], self.predictor),
            (NAMES[9], self.bracketing),
        ]
    }

    /// One line for the log: the kernels' seconds, the stages', the counts.
    pub fn line(&self) -> String {
        let mut s = format!("{:.2} s:", self.seconds);
        for (name, p) in self.phases() {
            if p.calls > 0 {
                s += &format!(" {name} {:.2} ({})", p.seconds, p.calls);
            }
        }
        s += &format!(" other {:.2}; {} iterations, {} factorizations, peak {:.0} MB", self.other, self.iterations, self.numeric.calls, self.peak_rss as f64 / 1e6);
        s
    }

    /// The header of [`Breakdown::csv_row`].
    pub fn csv_header() -> String {
        let mut h = String::from("step,seconds");
        for name in NAMES {
            h += &format!(",{name}_s,{name}_calls");
        }
        h + ",other_s,iterations,peak_rss_mb"
    }

    pub fn csv_row(&self, step: usize) -> String {
        let mut r = format!("{step},{:.6}", self.seconds);
        for (_, p) in self.phases() {
            r += &format!(",{:.6},{}", p.seconds, p.calls);
        }
        r + &format!(",{:.6},{},{:.1}", self.other, self.iterations, self.peak_rss as f64 / 1e6)
    }
}

/// Peak resident set size of this process (Linux `VmHWM`), bytes; 0 elsewhere.
pub fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok()))
        .map_or(0, |kb| kb * 1024)
}

/// Held by the tests that time stages and by those that run a
/// continuation inside this crate's test process: the open stages are
/// process-wide (one continuation per process), so a stage another test
/// thread holds open would absorb the timed one.
#[cfg(test)]
pub(crate) static TEST_EXCLUSIVE: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[cfg(test)]
mod tests {
    use super::*;

    /// A row accepted while a stage is open gets the stage's time up to it:
    /// a stage never counts more than the interval (before: a bracketing that
    /// accepted rows put all its time into the row after it).
    #[test]
    fn an_open_stage_counts_up_to_a_snapshot() {
        let _exclusive = super::TEST_EXCLUSIVE.lock().unwrap_or_else(|e| e.into_inner());
        let a = snapshot();
        let mid;
        {
            let _t = Timer::start(Phase::Predictor);
            // nested in itself: not counted twice
            let _u = Timer::start(Phase::Predictor);
            std::thread::sleep(std::time::Duration::from_millis(20));
            mid = snapshot();
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let end = snapshot();
        for (b, what) in [(a.until(&mid), "first"), (mid.until(&end), "second"), (a.until(&end), "whole")] {
            assert!(b.predictor.seconds >= 0.019, "{what}: {b:?}");
            assert!(b.predictor.seconds <= b.seconds + 1e-9, "{what}: the stage counts more than the interval: {b:?}");
        }
    }

    #[test]
    fn kernels_are_exclusive_and_stages_inclusive() {
        let _exclusive = super::TEST_EXCLUSIVE.lock().unwrap_or_else(|e| e.into_inner());
        let a = snapshot();
        timed(Phase::Check, || {
            timed(Phase::Assembly, || {
                // a kernel inside a kernel is not counted again
                timed(Phase::Hvp, || std::thread::sleep(std::time::Duration::from_millis(20)));
            });
        });
        let b = a.elapsed();
        // other tests of this process may run kernels concurrently: lower bounds only
        assert!(b.assembly.calls >= 1 && b.assembly.seconds >= 0.019);
        assert!(b.check.calls >= 1 && b.check.seconds >= b.assembly.seconds - 0.5);
        assert!(b.seconds >= 0.019 && b.peak_rss > 0);
        assert_eq!(Breakdown::csv_header().split(',').count(), b.csv_row(3).split(',').count());
    }
}
