//! Waiting in the examples that drive `spatula serve` from outside: blocked on a WaitSet of
//! event listeners until one fires or a deadline comes, never a sleep-poll.

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use spatula_ipc::{Inbox, IpcError, PlanMessage, Transport};

/// Blocks until one of `waitset`'s attachments fires or `until`, whichever is first. The
/// WaitSet's epoll timeout is whole milliseconds, rounded up (iceoryx2-bb-linux's
/// `Epoll::timed_wait`): without an event this returns up to a millisecond after `until`.
pub fn wait_until(waitset: &WaitSet<Transport>, until: Instant) -> Result<(), IpcError> {
    let left = until.saturating_duration_since(Instant::now());
    if !left.is_zero() {
        waitset
            .wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, left)
            .map_err(IpcError::waitset)?;
    }
    Ok(())
}

/// Waits at most `within` for the planner's first plan (`plans` attached to `waitset`): the
/// planner is up.
pub fn first_plan(
    waitset: &WaitSet<Transport>,
    plans: &Inbox<PlanMessage>,
    within: Duration,
) -> Result<(), Box<dyn std::error::Error>> {
    let up = Instant::now() + within;
    let mut first = false;
    while !first && Instant::now() < up {
        wait_until(waitset, up)?;
        plans.drain(|_| first = true)?;
    }
    if first {
        Ok(())
    } else {
        Err(format!(
            "the planner did not publish a plan within {} s",
            within.as_secs()
        )
        .into())
    }
}
