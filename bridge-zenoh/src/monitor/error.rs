//! The monitor's error type.

use crate::error::BridgeError;

/// Why the monitor could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum MonitorError {
    /// The Zenoh configuration could not be built (bad endpoint, unreadable file).
    #[error("{0}")]
    Config(#[from] BridgeError),
    /// A Zenoh operation failed (opening the session, declaring a subscriber, ...).
    #[error("zenoh: cannot {what}: {source}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's error.
        #[source]
        source: zenoh::Error,
    },
    /// `--http` names an address off this machine and `--http-any` was not given.
    #[error(
        "--http {0} is not a loopback address: the page shows the robots to anyone who can \
         reach it; add --http-any to serve it there anyway"
    )]
    NotLoopback(std::net::SocketAddr),
    /// The HTTP listener could not be bound.
    #[error("cannot listen for HTTP on {addr}: {source}")]
    Bind {
        /// The address asked for.
        addr: std::net::SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// A thread could not be started.
    #[error("cannot start the {name} thread: {source}")]
    Thread {
        /// The thread's name.
        name: &'static str,
        /// Why.
        source: std::io::Error,
    },
}
