//! The limits a planning run stops at before it finds or refutes a plan: time, cancellation
//! from outside, the size of the temporal network and the memory it holds. One [`Budget`] is looked at from the
//! first instruction of a run to the last — set-up and repair enumeration included — so that a
//! limit holds however the time is spent.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Which limit ended a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// The time limit ([`crate::plan::Options::timeout`]) ran out.
    Time,
    /// The run was cancelled from outside ([`crate::plan::Options::cancel`]).
    Cancelled,
    /// The temporal network would need more time points than it can hold.
    Size {
        /// The points it would need (at least).
        points: usize,
        /// The most it holds ([`MAX_POINTS`]).
        limit: usize,
    },
    /// The temporal network and its undo trail outgrew the memory limit.
    Memory {
        /// The bytes they held.
        bytes: usize,
        /// The limit ([`Budget::memory`]).
        limit: usize,
    },
    /// No plan makes at most `most` transit placements (`language.md`, Extension 2), and
    /// whether one with more exists was not decided: the searches past it were not complete.
    Transit {
        /// The most transit placements searched for completely.
        most: u32,
    },
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Limit::Time => write!(f, "the time limit ran out"),
            Limit::Cancelled => write!(f, "the run was cancelled"),
            Limit::Size { points, limit } => write!(
                f,
                "the temporal network would need {points} time points; it holds at most {limit}"
            ),
            Limit::Memory { bytes, limit } => write!(
                f,
                "the temporal network and its undo trail reached {} MiB; the limit is {} MiB",
                bytes >> 20,
                limit >> 20
            ),
            Limit::Transit { most } => write!(
                f,
                "no plan makes at most {most} transit placements; plans with more were not all searched"
            ),
        }
    }
}

/// The most time points a planning run's network holds (about 4 000 fluents): a problem that
/// needs more is refused before anything is built.
pub const MAX_POINTS: usize = 8192;

/// How many points the search keeps in reserve below [`MAX_POINTS`]: one step adds at most
/// one operator's fluents (two points each), far fewer than this.
pub const RESERVE: usize = 256;

/// The memory limit unless told otherwise: 1 GiB.
pub const DEFAULT_MEMORY: usize = 1 << 30;

/// Asked by a run wherever it looks at its time limit (in set-up and between search nodes), on
/// the run's own thread: `true` cancels the run. A caller that plans on the thread that takes
/// its inputs in takes them in here, and answers whether they made the run moot.
pub type Interrupt<'a> = &'a dyn Fn() -> bool;

/// When a run must stop.
#[derive(Clone)]
pub struct Budget<'a> {
    /// The time limit's end.
    pub deadline: Option<Instant>,
    /// Set from outside to cancel.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Asked on the run's thread: `true` cancels ([`Interrupt`]).
    pub interrupt: Option<Interrupt<'a>>,
    /// The most bytes the temporal network and its trail may hold.
    pub memory: usize,
}

impl std::fmt::Debug for Budget<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Budget")
            .field("deadline", &self.deadline)
            .field("cancel", &self.cancel)
            .field("interrupt", &self.interrupt.is_some())
            .field("memory", &self.memory)
            .finish()
    }
}

impl Default for Budget<'_> {
    fn default() -> Self {
        Budget {
            deadline: None,
            cancel: None,
            interrupt: None,
            memory: DEFAULT_MEMORY,
        }
    }
}

impl Budget<'_> {
    /// Which limit, if any, is reached now by a run whose network has `points` time points
    /// and holds `bytes`.
    pub fn exceeded(&self, points: usize, bytes: usize) -> Option<Limit> {
        if points + RESERVE > MAX_POINTS {
            return Some(Limit::Size {
                points,
                limit: MAX_POINTS,
            });
        }
        if bytes > self.memory {
            return Some(Limit::Memory {
                bytes,
                limit: self.memory,
            });
        }
        self.out_of_time()
    }

    /// Whether the time limit ran out or the run was cancelled (the size aside).
    pub fn out_of_time(&self) -> Option<Limit> {
        if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
            || self.interrupt.is_some_and(|ask| ask())
        {
            return Some(Limit::Cancelled);
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(Limit::Time);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn each_limit_is_named() {
        let none = Budget::default();
        assert_eq!(none.exceeded(10, 0), None);
        assert!(matches!(
            none.exceeded(MAX_POINTS, 0),
            Some(Limit::Size { .. })
        ));
        assert!(matches!(
            none.exceeded(10, DEFAULT_MEMORY + 1),
            Some(Limit::Memory { .. })
        ));
        let past = Budget {
            deadline: Instant::now().checked_sub(Duration::from_millis(1)),
            ..Budget::default()
        };
        assert_eq!(past.exceeded(10, 0), Some(Limit::Time));
        let flag = Arc::new(AtomicBool::new(true));
        let cancelled = Budget {
            cancel: Some(flag),
            ..Budget::default()
        };
        assert_eq!(cancelled.out_of_time(), Some(Limit::Cancelled));
        let asked = std::cell::Cell::new(0);
        let ask = || {
            asked.set(asked.get() + 1);
            asked.get() >= 2
        };
        let interrupted = Budget {
            interrupt: Some(&ask),
            ..Budget::default()
        };
        assert_eq!(interrupted.out_of_time(), None);
        assert_eq!(interrupted.out_of_time(), Some(Limit::Cancelled));
    }
}
