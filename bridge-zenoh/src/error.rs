//! The bridge's error types: [`BridgeError`] for running it, [`GoalError`] for a goal that
//! came in over Zenoh. (Mistakes on the command line are clap's.)

use spatula_ipc::{IpcError, MessageError};

/// Why the bridge could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    /// A domain file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    ReadFile {
        /// The file as given.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The domain files do not make a program (file, line, column and what).
    #[error("{0}")]
    Domain(#[from] spatula_core::lang::LangError),
    /// The domain does not fit the robot messages (file and line of each declaration at fault).
    #[error("{0}")]
    DoesNotFit(#[from] spatula_ipc::fits::DoesNotFit),
    /// The robot name cannot be part of a key expression / service name.
    #[error("robot name {0:?} is not 1-64 of [A-Za-z0-9_-]")]
    BadRobot(String),
    /// An iceoryx2 operation failed.
    #[error("iceoryx2: {0}")]
    Ipc(#[from] IpcError),
    /// The Zenoh configuration could not be built or read.
    #[error("zenoh configuration: {what}: {source}")]
    ZenohConfig {
        /// Which setting or file.
        what: String,
        /// Zenoh's error.
        #[source]
        source: zenoh::Error,
    },
    /// A Zenoh operation failed (opening the session, declaring an entity, ...).
    #[error("zenoh: cannot {what}: {source}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's error.
        #[source]
        source: zenoh::Error,
    },
    /// The iceoryx2 WaitSet could not be created, attached to, or run.
    #[error("waitset: {0}")]
    WaitSet(String),
    /// A thread could not be started, or panicked.
    #[error("thread {name}: {reason}")]
    Thread {
        /// The thread's name.
        name: &'static str,
        /// What went wrong.
        reason: String,
    },
}

/// Why a goal received over Zenoh was not handed to the planner.
#[derive(Debug, thiserror::Error)]
pub enum GoalError {
    /// The payload is not the expected JSON object.
    #[error("not a goal request ({{\"id\": N, \"op\": \"add\"|\"withdraw\", ...}}): {0}")]
    Json(#[from] serde_json::Error),
    /// `op` is neither `add` nor `withdraw`.
    #[error("unknown op {0:?}: expected \"add\" or \"withdraw\"")]
    BadOp(String),
    /// An `add` without a predicate.
    #[error("an \"add\" needs a \"predicate\"")]
    MissingPredicate,
    /// A name is too long or has a NUL, or there are too many arguments.
    #[error("{0}")]
    Message(#[from] MessageError),
    /// The domain has no such predicate or object (or the arity is wrong).
    #[error("not a goal of this domain: {0}")]
    Domain(String),
}
