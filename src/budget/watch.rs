//! A long phase's view of its render: the cancel flag, the time budget's deadline, the
//! memory budget and a progress line to the calling thread. A phase that runs in chunks
//! asks [`Watch::stop`] before each chunk and calls [`Watch::tick`] after it; ticks are
//! sent at most every [`TICK_INTERVAL`], so the caller's thread wakes during the phase
//! (the Python binding runs its signal handlers there: Ctrl-C, SIGALRM).

use super::MemoryBudget;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The least time between two progress events of one phase.
pub const TICK_INTERVAL: Duration = Duration::from_millis(50);

/// Where a phase's progress goes (the render's event channel).
pub trait Ticker: Sync {
    /// `phase` has done `done` of `total` units of work.
    fn phase_progress(&self, phase: &str, done: u64, total: u64);
}

/// See the module doc.
pub struct Watch<'a> {
    cancel: &'a AtomicBool,
    deadline: Option<Instant>,
    pub memory: MemoryBudget,
    ticker: Option<&'a dyn Ticker>,
    phase: &'static str,
    origin: Instant,
    /// Nanoseconds after `origin` of the last tick.
    last_tick: AtomicU64,
    /// Set once the deadline passed (a phase stopped by time, not by the user).
    timed_out: AtomicBool,
}

impl<'a> Watch<'a> {
    pub fn new(
        cancel: &'a AtomicBool,
        deadline: Option<Instant>,
        memory: MemoryBudget,
        ticker: Option<&'a dyn Ticker>,
        phase: &'static str,
    ) -> Watch<'a> {
        Watch {
            cancel,
            deadline,
            memory,
            ticker,
            phase,
            origin: Instant::now(),
            last_tick: AtomicU64::new(0),
            timed_out: AtomicBool::new(false),
        }
    }

    /// Only a cancel flag: no deadline, no events, no memory limit.
    pub fn cancel_only(cancel: &'a AtomicBool) -> Watch<'a> {
        Watch::new(cancel, None, MemoryBudget::unlimited(), None, "")
    }

    /// The same render's watch for another phase.
    pub fn phase(&self, phase: &'static str) -> Watch<'a> {
        Watch::new(self.cancel, self.deadline, self.memory, self.ticker, phase)
    }

    /// This watch with its deadline brought forward to `share` of the time left, so that
    /// a phase which would overrun leaves the rest of the budget to the phases after it.
    pub fn share(mut self, share: f64) -> Watch<'a> {
        if let Some(d) = self.deadline {
            let left = d.saturating_duration_since(Instant::now());
            self.deadline = Some(Instant::now() + left.mul_f64(share.clamp(0.0, 1.0)));
        }
        self
    }

    pub fn name(&self) -> &'static str {
        self.phase
    }

    /// Whether the phase should stop starting work: cancelled, or past the deadline.
    pub fn stop(&self) -> bool {
        if self.cancel.load(Ordering::Relaxed) {
            return true;
        }
        match self.deadline {
            Some(d) if Instant::now() >= d => {
                self.timed_out.store(true, Ordering::Relaxed);
                true
            }
            _ => false,
        }
    }

    /// Whether the user cancelled (as opposed to the time budget running out).
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Whether [`Self::stop`] saw the deadline pass.
    pub fn timed_out(&self) -> bool {
        self.timed_out.load(Ordering::Relaxed)
    }

    /// Report `done` of `total` (rate-limited to one event per [`TICK_INTERVAL`]).
    pub fn tick(&self, done: u64, total: u64) {
        let Some(t) = self.ticker else { return };
        let now = self.origin.elapsed().as_nanos() as u64;
        let last = self.last_tick.load(Ordering::Relaxed);
        if now.saturating_sub(last) < TICK_INTERVAL.as_nanos() as u64 && last != 0 {
            return;
        }
        if self
            .last_tick
            .compare_exchange(last, now.max(1), Ordering::Relaxed, Ordering::Relaxed)
            .is_ok()
        {
            t.phase_progress(self.phase, done, total);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    struct Count(Mutex<Vec<(u64, u64)>>);
    impl Ticker for Count {
        fn phase_progress(&self, _: &str, d: u64, t: u64) {
            self.0.lock().unwrap().push((d, t));
        }
    }

    #[test]
    fn stops_on_cancel_and_deadline_and_rate_limits_ticks() {
        let c = AtomicBool::new(false);
        let count = Count(Mutex::new(Vec::new()));
        let w = Watch::new(&c, None, MemoryBudget::unlimited(), Some(&count), "x");
        assert!(!w.stop());
        for i in 0..1000 {
            w.tick(i, 1000);
        }
        // the first tick goes out, the rest within 50 ms are dropped
        let n = count.0.lock().unwrap().len();
        assert!((1..=3).contains(&n), "{n} ticks");
        c.store(true, Ordering::Relaxed);
        assert!(w.stop() && w.cancelled() && !w.timed_out());
        let c2 = AtomicBool::new(false);
        let past = Instant::now() - Duration::from_millis(1);
        let w2 = Watch::new(&c2, Some(past), MemoryBudget::unlimited(), None, "y");
        assert!(w2.stop() && w2.timed_out() && !w2.cancelled());
    }
}
