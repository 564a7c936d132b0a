//! `spatula-monitor`: a live page of every robot whose bridge the monitor reaches over Zenoh.
//!
//! It finds robots by their bridges' liveliness tokens (`spatula/*/alive`), asks each new
//! one's `spatula/<robot>/state` once, and follows `plan`, `status`, `observation`,
//! `feedback` (and `goal_refused`) of every robot. A robot whose token goes is shown as gone,
//! its last state kept. The page (served by the monitor, its files embedded) shows one card
//! per robot, updated by server-sent events: the tables to scale, the plan as a timeline with
//! its progress, the planner's status and latency, and the errors of messages it could not
//! read.
//!
//! Read-only unless `--allow-goals`: then the page's form puts goals on
//! `spatula/<robot>/goal` (the bridge takes them only with its own `--allow-goals`).
//!
//! Modules: [`config`] (command line), [`messages`] (the bridge's JSON, read and checked),
//! [`fleet`] (what is known of each robot), [`hub`] (the fleet shared, and its changes
//! waited for), [`watch`] (Zenoh), [`http`] (a strict HTTP/1.1 server), [`routes`] (what it
//! serves), [`events`] (the event stream), [`page`] (the embedded files), [`goal`] (the goal
//! form), [`error`].

pub mod config;
pub mod error;
pub mod events;
pub mod fleet;
pub mod goal;
pub mod http;
pub mod hub;
pub mod messages;
pub mod page;
pub mod routes;
pub mod watch;

use std::net::TcpListener;
use std::sync::Arc;

pub use config::MonitorConfig;
pub use error::MonitorError;

use routes::{GoalSink, Routes};

/// Runs the monitor until the process is stopped (SIGINT/SIGTERM end it; it leaves nothing
/// behind).
///
/// # Errors
/// [`MonitorError`] if `--http` is refused or cannot be bound, or Zenoh cannot start.
pub fn run(config: &MonitorConfig) -> Result<(), MonitorError> {
    if !config.http_allowed() {
        return Err(MonitorError::NotLoopback(config.http));
    }
    let listener = TcpListener::bind(config.http).map_err(|source| MonitorError::Bind {
        addr: config.http,
        source,
    })?;
    let addr = listener.local_addr().unwrap_or(config.http);
    if !addr.ip().is_loopback() {
        tracing::warn!(
            "serving on {addr}, off loopback (--http-any): anyone who reaches it sees the robots"
        );
    }
    let hub = Arc::new(Hub::new());
    let watch = watch::Watch::start(config, hub.clone())?;
    let goals: Option<Arc<dyn GoalSink>> = if config.allow_goals {
        Some(Arc::new(watch.goal_sink()))
    } else {
        None
    };
    let mut routes = Routes::new(hub, goals, config.units_per_metre);
    if addr.ip().is_loopback() {
        routes = routes.only_hosts(Routes::loopback_hosts(addr));
    }
    let routes = Arc::new(routes);
    tracing::info!(
        "watching spatula/*/alive on {}; page on http://{addr}/ ({})",
        if config.connect.is_empty() {
            "the configured endpoints".to_string()
        } else {
            config.connect.join(", ")
        },
        if config.allow_goals {
            "goals allowed"
        } else {
            "read-only"
        }
    );
    http::serve(listener, routes);
    watch.close();
    Ok(())
}

/// The whole command: parse `args` (program name first), run; returns the exit status
/// ([`crate::EXIT_BAD_INPUT`] for a bad command line or a refused `--http`,
/// [`crate::EXIT_FAILED`] if it cannot start).
pub fn main_with_args<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    use clap::Parser;
    let config = match MonitorConfig::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return u8::try_from(e.exit_code()).unwrap_or(crate::EXIT_BAD_INPUT);
        }
    };
    crate::init_logging();
    match run(&config) {
        Ok(()) => crate::EXIT_OK,
        Err(e @ MonitorError::NotLoopback(_)) => {
            eprintln!("spatula-monitor: {e}");
            crate::EXIT_BAD_INPUT
        }
        Err(e) => {
            eprintln!("spatula-monitor: {e}");
            crate::EXIT_FAILED
        }
    }
}

use hub::Hub;
