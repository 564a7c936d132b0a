//! Control → planner: progress of the plan's actions.
//!
//! Service `spatula/<robot>/feedback` (see [`crate::services`]).

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::MAX_ACTIONS;
use crate::perception_to_planner::check_fingerprint;

/// What happened to an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum FeedbackKind {
    /// Execution began.
    Started = 1,
    /// It finished and achieved its effects.
    Succeeded = 2,
    /// It finished without achieving them.
    Failed = 3,
}

impl FeedbackKind {
    /// The kind for a wire value.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] (`field: "kind"`).
    pub fn from_u32(value: u32) -> Result<FeedbackKind, MessageError> {
        match value {
            1 => Ok(FeedbackKind::Started),
            2 => Ok(FeedbackKind::Succeeded),
            3 => Ok(FeedbackKind::Failed),
            _ => Err(MessageError::BadEnum {
                field: "kind",
                index: 0,
                value,
            }),
        }
    }
}

/// One event of one action of one plan.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_ActionFeedback_v3")]
pub struct ActionFeedback {
    /// Domain fingerprint ([`crate::fingerprint::fingerprint`]).
    pub fingerprint: u64,
    /// The incarnation of the planner that made the plan
    /// ([`PlanMessage::incarnation`](crate::PlanMessage::incarnation)): feedback meant for
    /// another planner process is refused.
    pub incarnation: u64,
    /// The plan the action belongs to.
    pub plan_id: u64,
    /// Sequence number of the sending publisher: one more for every feedback it sends (any
    /// start; wraps). The planner counts the gaps as feedback lost in transport. (New in `_v3`.)
    pub seq: u64,
    /// The action's index in that plan's `actions`.
    pub action: u32,
    /// [`FeedbackKind`]: 1 started, 2 succeeded, 3 failed.
    pub kind: u32,
    /// When it happened, in the plan's ticks.
    pub time: i64,
    /// When it happened, nanoseconds (sender's clock).
    pub stamp_ns: u64,
}

const _: () = assert!(core::mem::size_of::<ActionFeedback>() == 56);
const _: () = assert!(core::mem::align_of::<ActionFeedback>() == 8);

impl ActionFeedback {
    /// Feedback `kind` for action `action` of plan `plan_id` of the planner `incarnation`, with
    /// sequence number 0 (set it with [`with_seq`](Self::with_seq)).
    pub fn new(
        fingerprint: u64,
        incarnation: u64,
        plan_id: u64,
        action: u32,
        kind: FeedbackKind,
        time: i64,
        stamp_ns: u64,
    ) -> Self {
        ActionFeedback {
            fingerprint,
            incarnation,
            plan_id,
            seq: 0,
            action,
            kind: kind as u32,
            time,
            stamp_ns,
        }
    }

    /// The same feedback with sequence number `seq` (see [`seq`](Self::seq)).
    #[must_use]
    pub fn with_seq(mut self, seq: u64) -> ActionFeedback {
        self.seq = seq;
        self
    }

    /// The kind.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] for an unknown value.
    pub fn kind(&self) -> Result<FeedbackKind, MessageError> {
        FeedbackKind::from_u32(self.kind)
    }

    /// Checks the feedback: fingerprint, `kind`, `action < MAX_ACTIONS`. (Whether the plan has
    /// that many actions is for the planner to check against the plan it sent.)
    ///
    /// # Errors
    /// The first fault found, as a [`MessageError`].
    pub fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
        check_fingerprint(expected_fingerprint, self.fingerprint)?;
        self.kind()?;
        if self.action as usize >= MAX_ACTIONS {
            return Err(MessageError::IndexOutOfRange {
                field: "action",
                value: self.action.into(),
                len: MAX_ACTIONS as u64,
            });
        }
        Ok(())
    }
}
