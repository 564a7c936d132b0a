//! The planner's clock, and the skew between another process' clock and it.
//!
//! The session and its intake read the time only through a [`Clock`]: the process uses
//! [`SystemClock`]; `spatula replay` a [`ReplayClock`] set to each recorded moment, so that a
//! replay decides as the recorded run did (what is stale, which watchdog ran out).
//!
//! Every observation carries its capture time on perception's clock; the planner notes its own
//! clock as it reads the message. The difference is the transport's delay plus the skew between
//! the clocks. The delay is never negative and, over iceoryx2, often a few microseconds: the
//! smallest difference over the last [`WINDOW`] observations is the skew, give or take the
//! shortest delay (perception's capture is taken as its send).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Where the planner takes the time from.
pub trait Clock: std::fmt::Debug + Send + Sync {
    /// Now, on a monotonic clock.
    fn now(&self) -> Instant;
    /// Now, ns since the Unix epoch (the clock the messages' stamps are compared with).
    fn wall_ns(&self) -> u64;
}

/// The time as it passes.
#[derive(Clone, Copy, Debug, Default)]
pub struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> Instant {
        Instant::now()
    }

    fn wall_ns(&self) -> u64 {
        crate::sim::now_ns()
    }
}

/// The system clock, shared.
pub fn system() -> Arc<dyn Clock> {
    Arc::new(SystemClock)
}

/// A clock that says what it was set to: the moments of a recording. Its monotonic time is an
/// instant taken when it was made plus the wall time set since the first setting.
#[derive(Debug)]
pub struct ReplayClock {
    base: Instant,
    first_ns: AtomicU64,
    wall_ns: AtomicU64,
}

impl ReplayClock {
    /// A clock at `wall_ns`.
    pub fn at(wall_ns: u64) -> ReplayClock {
        ReplayClock {
            base: Instant::now(),
            first_ns: AtomicU64::new(wall_ns),
            wall_ns: AtomicU64::new(wall_ns),
        }
    }

    /// Sets it to `wall_ns` (ns since the Unix epoch); never earlier than the first setting.
    pub fn set(&self, wall_ns: u64) {
        let first = self.first_ns.load(Ordering::Relaxed);
        self.wall_ns.store(wall_ns.max(first), Ordering::Relaxed);
    }
}

impl Clock for ReplayClock {
    fn now(&self) -> Instant {
        let since = self.wall_ns.load(Ordering::Relaxed) - self.first_ns.load(Ordering::Relaxed);
        self.base + Duration::from_nanos(since)
    }

    fn wall_ns(&self) -> u64 {
        self.wall_ns.load(Ordering::Relaxed)
    }
}

/// How many of the latest observations the skew is measured over.
pub const WINDOW: usize = 64;

/// The smallest clock gap over the last [`WINDOW`] samples.
#[derive(Clone, Debug, Default)]
pub struct Skew {
    gaps: Vec<i64>,
    /// Where the next sample goes once the window is full.
    next: usize,
}

impl Skew {
    /// Takes in one gap: the planner's clock when a message was read, less the sender's stamp
    /// on it, ns.
    pub fn sample(&mut self, gap_ns: i64) {
        if self.gaps.len() < WINDOW {
            self.gaps.push(gap_ns);
        } else {
            self.gaps[self.next] = gap_ns;
            self.next = (self.next + 1) % WINDOW;
        }
    }

    /// The estimate, ns: how far the planner's clock is ahead of the sender's (negative when it
    /// is behind); `None` before the first sample.
    pub fn estimate_ns(&self) -> Option<i64> {
        self.gaps.iter().copied().min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_gap_of_the_window_is_the_skew() {
        let mut s = Skew::default();
        assert_eq!(s.estimate_ns(), None);
        for g in [2_000_050, 2_000_010, 2_003_000] {
            s.sample(g);
        }
        assert_eq!(s.estimate_ns(), Some(2_000_010));
        // A window later, the old samples are gone: the clocks moved.
        for _ in 0..WINDOW {
            s.sample(-500_000);
        }
        assert_eq!(s.estimate_ns(), Some(-500_000));
    }

    #[test]
    fn a_replay_clock_says_what_it_was_set_to() {
        let c = ReplayClock::at(1_000);
        let t0 = c.now();
        c.set(5_000);
        assert_eq!(c.wall_ns(), 5_000);
        assert_eq!(c.now() - t0, Duration::from_nanos(4_000));
        c.set(10);
        assert_eq!(c.wall_ns(), 1_000);
    }
}
