//! # spatula-bridge-zenoh
//!
//! Watch, from another machine, what a robot's planner sees and decides: `spatula-bridge`
//! subscribes to the planner's iceoryx2 services of one robot (under one prefix) and puts each
//! message on Zenoh as JSON:
//!
//! | Zenoh key | what | JSON |
//! |---|---|---|
//! | `spatula/<robot>/plan` | every plan | [`json::plan_json`] (the `spatula plan --json` shape) |
//! | `spatula/<robot>/status` | every planner status | [`json::status_json`] |
//! | `spatula/<robot>/observation` | observations, at most `--max-observation-hz` (the latest) | [`json::observation_json`] |
//! | `spatula/<robot>/feedback` | action feedback | [`json::feedback_json`] |
//! | `spatula/<robot>/state` | queryable: `{"plan": …, "status": …, "bridge": counters}` | [`json::state_json`] |
//! | `spatula/<robot>/alive` | liveliness token while the bridge runs | |
//! | `spatula/<robot>/goal` | only with `--allow-goals`: goals in | [`json::parse_goal`] |
//!
//! Messages that fail `validate` against the domain's fingerprint are counted, logged and not
//! forwarded. The bridge is read-only unless `--allow-goals` is given: without it no goal
//! subscriber exists. Zenoh runs in peer mode on explicit endpoints, with multicast and gossip
//! scouting off (see [`config`]).
//!
//! Modules: [`config`] (command line, Zenoh configuration, keys), [`domain`] (reading the
//! domain files, refused if they do not fit the messages), [`json`] (messages ↔ JSON),
//! [`rate`] (the observation limiter), [`bridge`] (the loop), [`error`]; [`monitor`] is
//! `spatula-monitor`, the fleet's live web page.

#![warn(missing_docs)]

pub mod bridge;
pub mod config;
pub mod domain;
pub mod error;
pub mod json;
pub mod monitor;
pub mod rate;

pub use bridge::{run, Counters};
pub use config::{session_config, zenoh_config, BridgeConfig, Endpoints, Keys};
pub use domain::{read_domain, Domain};
pub use error::{BridgeError, GoalError};

/// Exit status: stopped by SIGINT/SIGTERM.
pub const EXIT_OK: u8 = 0;
/// Exit status: the bridge failed (Zenoh or iceoryx2).
pub const EXIT_FAILED: u8 = 1;
/// Exit status: bad command line or domain files.
pub const EXIT_BAD_INPUT: u8 = 2;

/// Sends `tracing` events to standard error (`LEVEL message`); Zenoh's own events only from
/// `WARN` up.
pub fn init_logging() {
    use tracing_subscriber::filter::{LevelFilter, Targets};
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    // In peer mode with gossip off (our default) Zenoh warns at every start that it "cannot
    // de-duplicate data traversing region gateways": there are no gateways on a direct link.
    let filter = Targets::new()
        .with_target("zenoh::net::routing::hat::peer", LevelFilter::ERROR)
        .with_target("zenoh", LevelFilter::WARN)
        .with_default(LevelFilter::INFO);
    let fmt = tracing_subscriber::fmt::layer()
        .with_target(false)
        .without_time()
        .with_ansi(false)
        .with_writer(std::io::stderr);
    let _ = tracing_subscriber::registry()
        .with(fmt)
        .with(filter)
        .try_init();
}

/// The whole command: parse `args` (the program name first, as `std::env::args_os` gives
/// them), read the domain, run the bridge; returns the exit status. A wrong command line
/// prints clap's message and returns [`EXIT_BAD_INPUT`]; `--help` and `--version` print and
/// return [`EXIT_OK`].
pub fn main_with_args<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    use clap::Parser;
    let config = match BridgeConfig::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return u8::try_from(e.exit_code()).unwrap_or(EXIT_BAD_INPUT);
        }
    };
    let domain = match read_domain(&config.files) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("spatula-bridge: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    init_logging();
    match run(&config, &domain) {
        Ok(c) => {
            tracing::info!(
                "stopped: {} plans, {} statuses, {} observations ({} skipped), {} feedback, \
                 {} refused, {} goals ({} refused)",
                c.plans,
                c.statuses,
                c.observations,
                c.observations_skipped,
                c.feedback,
                c.rejected,
                c.goals,
                c.goals_refused
            );
            EXIT_OK
        }
        Err(e) => {
            eprintln!("spatula-bridge: {e}");
            EXIT_FAILED
        }
    }
}
