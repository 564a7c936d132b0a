//! # spatula-ipc
//!
//! Spatula's messages on the robot: fixed-layout, zero-copy structs exchanged over iceoryx2
//! shared memory between perception, goal clients, the planner, control and monitors.
//!
//! * One file per direction: [`perception_to_planner`] ([`Observation`]),
//!   [`client_to_planner`] ([`GoalRequest`]), [`planner_to_control`] ([`PlanMessage`]),
//!   [`control_to_planner`] ([`ActionFeedback`]), [`planner_status`] ([`PlannerStatus`]).
//!   Every message is `#[repr(C)]`, `bytemuck::Pod` (no implicit padding), has an explicit
//!   versioned iceoryx2 type name (`spatula_<Msg>_v<N>`) and a `validate` method; bounds are in
//!   [`limits`]; Python `ctypes` mirrors are in `ipc/python/spatula_msgs.py`.
//! * [`fits`]: whether a domain fits the messages (names, arguments, objects per support),
//!   checked at start by the planner and the bridge.
//! * [`fingerprint`]: every message carries the domain's fingerprint so that peers built for
//!   another domain are refused.
//! * [`geometry`]: observed poses → integer rectangles on a support, and back.
//! * [`services`]: service names and QoS per topic, isolated configs, typed [`Outbox`] /
//!   [`Inbox`] ports.
//! * [`sched`]: a thread's scheduling (SCHED_FIFO, a CPU), for `serve --fifo` and `--cpu`.
//!
//! All numbers are little-endian native layout (the peers share memory on one machine).

#![warn(missing_docs)]

pub mod client_to_planner;
pub mod control_to_planner;
pub mod error;
pub mod fingerprint;
pub mod fits;
pub mod geometry;
pub mod joined;
pub mod json;
pub mod limits;
pub mod name;
pub mod peers;
pub mod perception_to_planner;
pub mod planner_status;
pub mod planner_to_control;
pub mod record;
pub mod sched;
pub mod serve;
pub mod services;
pub mod sim;

pub use client_to_planner::{GoalOp, GoalRequest};
pub use control_to_planner::{ActionFeedback, FeedbackKind};
pub use error::MessageError;
pub use name::{Name, Text};
pub use perception_to_planner::{Frame, Observation, ObservedObject, Pose};
pub use planner_status::{PeerState, PlannerState, PlannerStatus};
pub use planner_to_control::{PlanMessage, PlannedAction};
pub use services::{with_waitset, Inbox, IpcError, Outbox, Qos, Topic, Transport};

/// A top-level message: its topic and its validation. Implemented by the five messages.
pub trait Message:
    Copy + core::fmt::Debug + iceoryx2::prelude::ZeroCopySend + bytemuck::Pod + 'static
{
    /// The topic it travels on.
    const TOPIC: Topic;

    /// The iceoryx2 type name (`#[type_name]`), which peers in other languages must use.
    fn type_name() -> &'static str {
        // SAFETY: `ZeroCopySend::type_name` is `unsafe` only because implementing the trait by
        // hand is; calling it for a derived implementation just returns the literal.
        unsafe { <Self as iceoryx2::prelude::ZeroCopySend>::type_name() }
    }

    /// Checks the message (see each type's `validate`).
    ///
    /// # Errors
    /// The first fault found.
    fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError>;
}

macro_rules! message {
    ($t:ty, $topic:expr) => {
        impl Message for $t {
            const TOPIC: Topic = $topic;
            fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
                <$t>::validate(self, expected_fingerprint)
            }
        }
    };
}

message!(Observation, Topic::Observation);
message!(GoalRequest, Topic::Goal);
message!(PlanMessage, Topic::Plan);
message!(ActionFeedback, Topic::Feedback);
message!(PlannerStatus, Topic::Status);
