//! The limits a planning run stops at before it finds or refutes a plan: time, cancellation
//! from outside, and the size of the temporal network. One [`Budget`] is looked at from the
//! first instruction of a run to the last — set-up and repair enumeration included — so that a
//! limit holds however the time is spent.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::temporal::stn::MAX_POINTS;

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
        }
    }
}

/// How many points the search keeps in reserve below [`MAX_POINTS`]: one step adds at most
/// one operator's fluents (two points each), far fewer than this.
pub const RESERVE: usize = 256;

/// When a run must stop.
#[derive(Clone, Debug, Default)]
pub struct Budget {
    /// The time limit's end.
    pub deadline: Option<Instant>,
    /// Set from outside to cancel.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Budget {
    /// Which limit, if any, is reached now by a run whose network has `points` time points.
    pub fn exceeded(&self, points: usize) -> Option<Limit> {
        if points + RESERVE > MAX_POINTS {
            return Some(Limit::Size {
                points,
                limit: MAX_POINTS,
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
        assert_eq!(none.exceeded(10), None);
        assert!(matches!(
            none.exceeded(MAX_POINTS),
            Some(Limit::Size { .. })
        ));
        let past = Budget {
            deadline: Some(Instant::now() - Duration::from_millis(1)),
            cancel: None,
        };
        assert_eq!(past.exceeded(10), Some(Limit::Time));
        let flag = Arc::new(AtomicBool::new(true));
        let cancelled = Budget {
            deadline: None,
            cancel: Some(flag),
        };
        assert_eq!(cancelled.out_of_time(), Some(Limit::Cancelled));
    }
}
