//! Planner → monitors: what the planner is doing, and how fast.
//!
//! Service `spatula/<robot>/status` (see [`crate::services`]); latched (history 1).

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::REASON_LEN;
use crate::name::Text;
use crate::perception_to_planner::check_fingerprint;
use crate::serve::latency_window::LatencySummary;

/// The planner's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum PlannerState {
    /// Nothing to do: no goal.
    Idle = 1,
    /// Searching for a plan.
    Planning = 2,
    /// A plan is out and being executed.
    Executing = 3,
    /// Every goal holds.
    Done = 4,
    /// No plan exists for the current goals and observations (`last_reason` says why).
    Infeasible = 5,
}

impl PlannerState {
    /// The state for a wire value.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] (`field: "state"`).
    pub fn from_u32(value: u32) -> Result<PlannerState, MessageError> {
        match value {
            1 => Ok(PlannerState::Idle),
            2 => Ok(PlannerState::Planning),
            3 => Ok(PlannerState::Executing),
            4 => Ok(PlannerState::Done),
            5 => Ok(PlannerState::Infeasible),
            _ => Err(MessageError::BadEnum {
                field: "state",
                index: 0,
                value,
            }),
        }
    }
}

/// The planner's status and counters.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_PlannerStatus_v5")]
pub struct PlannerStatus {
    /// Domain fingerprint ([`crate::fingerprint::fingerprint`]).
    pub fingerprint: u64,
    /// Sequence number, increasing.
    pub seq: u64,
    /// [`PlannerState`]: 1 idle, 2 planning, 3 executing, 4 done, 5 infeasible.
    pub state: u32,
    /// The index of the first action of plan `plan_id` not yet reported done (0 with no plan):
    /// a control process that restarts resumes there. (In `_v1`, padding.)
    pub next_action: u32,
    /// The current plan's id (0: none yet).
    pub plan_id: u64,
    /// Last observation-to-plan latency, microseconds.
    pub last_latency_us: u64,
    /// Time spent in the last planning call, microseconds.
    pub last_planning_us: u64,
    /// Observations received.
    pub observations: u64,
    /// Plans computed from scratch or repaired.
    pub replans: u64,
    /// Observations after which the current plan was kept.
    pub plans_kept: u64,
    /// Messages refused by validation.
    pub rejected: u64,
    /// The planner's incarnation, as its plans carry it
    /// ([`PlanMessage::incarnation`](crate::PlanMessage::incarnation)).
    pub incarnation: u64,
    /// Messages (observations, goals, feedback) lost in transport before the planner could
    /// read them: the gaps in each publisher's sequence numbers (a subscriber buffer that
    /// overflowed drops the oldest). (New in `_v3`.)
    pub dropped: u64,
    /// Sequence numbers that went back (or repeated) from the same publisher: a publisher that
    /// started its numbers again, or messages out of order. Never counted as drops. (New in
    /// `_v3`.) A jump forward by more than 2^32 counts here too (a publisher restarted with
    /// other numbers), not as drops (`_v4`).
    pub out_of_order: u64,
    /// Observations refused as stale: captured before the view already believed of their
    /// support, or before the last action ended. (New in `_v4`.)
    pub stale: u64,
    /// How far the planner's clock is ahead of perception's, microseconds (negative: behind),
    /// measured as the smallest gap between an observation's capture stamp and its reading
    /// over the latest 64 observations (0 before any). (New in `_v4`.)
    pub clock_skew_us: i64,
    /// [`PeerState`] of control: 0 never seen, 1 alive, 2 gone (its process died or left while
    /// a plan was out). (New in `_v4`.)
    pub control: u32,
    /// Records the flight recorder (`serve --record`) dropped so far because its writer fell
    /// behind, saturating at `u32::MAX`; 0 when the run is not recorded. (Was `reserved`,
    /// always 0, in earlier `_v4` planners: an old planner reads as one that dropped none.)
    pub recorder_dropped: u32,
    /// Observation-to-plan latency (as `last_latency_us`), nearest-rank median over the last
    /// `latency_plans` plans, microseconds (0 before any plan). (New in `_v5`, as the three
    /// after it; see [`LatencyWindow`](crate::serve::latency_window::LatencyWindow).)
    pub latency_p50_us: u64,
    /// The same latency's nearest-rank 99th percentile over those plans, microseconds (with
    /// fewer than 100 plans, the largest).
    pub latency_p99_us: u64,
    /// How many plans the latency figures are over: the last 100, or all so far if fewer.
    pub latency_plans: u32,
    /// The search's share of those plans' latency: their planning times (`last_planning_us`)
    /// summed over their latencies summed, per mille (0..=1000).
    pub search_permille: u32,
    /// Why the last plan failed or was replaced (free text, may be empty).
    pub last_reason: Text<REASON_LEN>,
}

const _: () = assert!(core::mem::size_of::<PlannerStatus>() == 312);
const _: () = assert!(core::mem::align_of::<PlannerStatus>() == 8);

/// What the planner knows of a peer process (the status' `control`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum PeerState {
    /// No such process seen since the planner started.
    Unseen = 0,
    /// It runs.
    Alive = 1,
    /// It was seen and is gone: its process died, or it left.
    Gone = 2,
}

impl PlannerStatus {
    /// What the status says of control (an unknown value reads as [`PeerState::Unseen`]).
    pub fn control(&self) -> PeerState {
        match self.control {
            1 => PeerState::Alive,
            2 => PeerState::Gone,
            _ => PeerState::Unseen,
        }
    }

    /// The latency figures (`latency_p50_us`, `latency_p99_us`, `latency_plans`,
    /// `search_permille`) together.
    pub fn latency(&self) -> LatencySummary {
        LatencySummary {
            plans: self.latency_plans,
            p50_us: self.latency_p50_us,
            p99_us: self.latency_p99_us,
            search_permille: self.search_permille,
        }
    }

    /// Sets the latency figures from `latency`.
    pub fn set_latency(&mut self, latency: LatencySummary) {
        self.latency_plans = latency.plans;
        self.latency_p50_us = latency.p50_us;
        self.latency_p99_us = latency.p99_us;
        self.search_permille = latency.search_permille;
    }

    /// A status in `state` with all counters zero.
    pub fn new(fingerprint: u64, seq: u64, state: PlannerState) -> Self {
        let mut s: PlannerStatus = bytemuck::Zeroable::zeroed();
        s.fingerprint = fingerprint;
        s.seq = seq;
        s.state = state as u32;
        s
    }

    /// The state.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] for an unknown value.
    pub fn state(&self) -> Result<PlannerState, MessageError> {
        PlannerState::from_u32(self.state)
    }

    /// Sets `last_reason`, truncated to [`REASON_LEN`] bytes at a character boundary.
    pub fn set_reason(&mut self, reason: &str) {
        self.last_reason = Text::new(reason);
    }

    /// Checks the status: fingerprint, `state`, `last_reason` (UTF-8, zero-padded).
    ///
    /// # Errors
    /// The first fault found, as a [`MessageError`].
    pub fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
        check_fingerprint(expected_fingerprint, self.fingerprint)?;
        self.state()?;
        self.last_reason
            .as_str()
            .map_err(|e| e.at("last_reason", 0))?;
        Ok(())
    }
}
