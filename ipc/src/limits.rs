//! Every size bound of the messages, in one place.
//!
//! Changing any of these changes the wire layout: bump the `_v1` suffix of the affected
//! `#[type_name]`s (and the Python mirrors in `ipc/python/spatula_msgs.py`) when you do.

/// Bytes of a [`Name`](crate::name::Name): UTF-8, zero-padded, no terminator needed when full.
pub const NAME_LEN: usize = 32;

/// Objects one [`Observation`](crate::perception_to_planner::Observation) can carry.
pub const MAX_OBJECTS: usize = 32;

/// Arguments of a goal or a planned action.
pub const MAX_ARGS: usize = 4;

/// Actions one [`PlanMessage`](crate::planner_to_control::PlanMessage) can carry.
pub const MAX_ACTIONS: usize = 64;

/// Bytes of the planner status' `last_reason` text (UTF-8, zero-padded, truncated on write).
pub const REASON_LEN: usize = 160;

// Bounds on what the planner takes in (not layout bounds: changing them changes no message).

/// Goals the planner holds at once; a goal request adding one more is refused and counted.
/// The goal topic's subscriber buffer holds twice as many, so a burst of that many requests
/// reaches the planner whole and each one is either taken or refused, never dropped unseen.
pub const MAX_GOALS: usize = 32;

/// How far ahead of the planner's clock a time from outside (`capture_ns`, `stamp_ns`) may be,
/// ns: 10 s, for clocks of other processes that are a little off. A time further ahead is
/// refused; a time ahead within the window counts as the planner's own "now", so no time from
/// outside ever orders later messages beyond the planner's clock.
pub const MAX_FUTURE_NS: u64 = 10_000_000_000;

/// How far behind the planner's clock an observation's capture time may be, ns: 10 s. An older
/// view (an hour old, say, from a process whose clock is far off) is refused; the skew the
/// planner measures ([`PlannerStatus::clock_skew_us`](crate::PlannerStatus::clock_skew_us))
/// shows how far off the clocks are.
pub const MAX_AGE_NS: u64 = 10_000_000_000;
