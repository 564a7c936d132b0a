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
