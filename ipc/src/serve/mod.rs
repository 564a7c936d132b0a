//! `spatula serve`: the planner as a robot process.
//!
//! One thread, with one iceoryx2 node ([`planning`]): it waits in a WaitSet on the
//! observation, goal and feedback services (no busy polling; SIGINT/SIGTERM end the wait
//! cleanly), checks and converts every message ([`inputs`], [`intake`]), runs the
//! [`session::Session`] on everything pending at once (a burst is applied whole, then planned
//! once), and publishes plans and status. The search runs on that thread too, taking inputs in
//! between its steps, and is cancelled as soon as a newer input makes it moot.
//!
//! Stale resources of dead processes are cleaned at start; a perception or control process that
//! dies and comes back is picked up again by the same services.

pub mod clock;
pub mod inputs;
pub mod intake;
pub mod journal;
pub mod latency_window;
pub mod lock;
pub mod log_limit;
mod outgoing;
pub mod planning;
pub mod sequence;
pub mod session;
pub mod stages;

use std::time::Duration;

use iceoryx2::prelude::*;
use spatula_core::model::Program;

use crate::fingerprint::fingerprint;
use crate::joined::Joined;
use crate::peers::{node_name, Role};
use crate::services::{config_with_prefix, node, Transport};
use crate::{ActionFeedback, GoalRequest, Inbox, IpcError, Observation, Outbox};
use intake::Inboxes;
use session::SessionConfig;

/// How to run the planner process.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// The robot's name: services are `spatula/<robot>/...`.
    pub robot: String,
    /// The iceoryx2 prefix isolating this robot's processes (and tests) from others.
    pub prefix: String,
    /// The planning session's knobs.
    pub session: SessionConfig,
    /// Stop after this long (tests and demos); `None` runs until SIGINT/SIGTERM.
    pub run_for: Option<Duration>,
    /// How long the first plan waits, when perception is running at start, for the
    /// observations it published before (its history, see [`DEFAULT_HISTORY_WAIT`]).
    pub history_wait: Duration,
    /// Where the planner keeps its journal ([`journal`]; `--state DIR`): replayed at start,
    /// rewritten after every change. `None`: no journal; a restarted planner starts from the
    /// problem file and what perception shows.
    pub state_dir: Option<std::path::PathBuf>,
    /// Where to record the run (`--record`, [`crate::record`]); `None`: not recorded.
    pub record: Option<crate::record::writer::RecordConfig>,
    /// After each pass, how long the planning thread polls its inputs before it blocks
    /// (`--spin-us`): an input that comes meanwhile costs no wake-up. Zero (the default):
    /// nothing keeps an idle planner awake.
    pub spin: Duration,
    /// The planning thread's scheduling (`--fifo`, `--cpu`; [`crate::sched`]), set once the
    /// recorder's thread has started (it keeps the process's) and before the first plan:
    /// refused, the planner stops ([`IpcError::Sched`]) before it has published anything.
    pub sched: crate::sched::Sched,
}

/// How long a starting planner waits for perception's history before its first plan, when the
/// observation topic has publishers: they hand it over as soon as they hear the planner joined
/// (`spatula/<robot>/joined`), in well under a millisecond; the wait only lasts this long when
/// a publisher does not listen for joiners (it then hands its history with its next send).
pub const DEFAULT_HISTORY_WAIT: Duration = Duration::from_millis(500);

impl ServeConfig {
    /// Defaults for `robot` under `prefix`.
    pub fn new(robot: &str, prefix: &str) -> ServeConfig {
        ServeConfig {
            robot: robot.into(),
            prefix: prefix.into(),
            session: SessionConfig::default(),
            run_for: None,
            history_wait: DEFAULT_HISTORY_WAIT,
            state_dir: None,
            record: None,
            spin: Duration::ZERO,
            sched: crate::sched::Sched::default(),
        }
    }
}

/// What the process did, when it stops.
#[derive(Clone, Debug, Default)]
pub struct ServeSummary {
    /// Dead nodes cleaned at start.
    pub cleaned: usize,
    /// The session's counters at the end.
    pub counters: session::Counters,
    /// What the recorder wrote, when the run was recorded.
    pub recorded: Option<crate::record::writer::Written>,
}

/// Removes what dead processes left under this prefix; returns how many nodes were cleaned.
pub fn clean_dead_nodes(config: &iceoryx2::config::Config) -> usize {
    let mut cleaned = 0;
    let _ = Node::<Transport>::list(config, |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                cleaned += 1;
            }
        }
        CallbackProgression::Continue
    });
    cleaned
}

/// Runs the planner process until SIGINT/SIGTERM (or `run_for`).
pub fn serve(program: &Program, config: &ServeConfig) -> Result<ServeSummary, IpcError> {
    // Every name, argument list and scene a message may carry must fit its fixed-size fields:
    // refuse the domain at start rather than send cut names or truncated scenes later. (The
    // command line checks first, with the file names, to exit 2.)
    crate::fits::check(program, &[] as &[&str])?;
    let iox = config_with_prefix(&config.prefix)?;
    // One planner per robot and prefix: a second one is refused here, before it touches a
    // service; the lock of a planner that died is free again.
    let lock = lock::PlannerLock::take(&iox, &config.robot, &config.prefix)?;
    let summary = serve_locked(program, config, &iox);
    drop(lock);
    if crate::peers::tidy_shm(&iox, &config.prefix) > 0 {
        tracing::debug!("removed the prefix' node counter from /dev/shm: no process left");
    }
    summary
}

/// [`serve`], the planner's lock taken.
fn serve_locked(
    program: &Program,
    config: &ServeConfig,
    iox: &iceoryx2::config::Config,
) -> Result<ServeSummary, IpcError> {
    let iox = iox.clone();
    let cleaned = clean_dead_nodes(&iox);
    if cleaned > 0 {
        tracing::info!("cleaned {cleaned} dead node(s) left by earlier processes");
    }
    let fp = fingerprint(program);
    let incarnation = session::new_incarnation();
    // The journal is read before any service is opened: one that cannot be taken over stops
    // the planner before it says anything to the robot.
    let mut journal = match &config.state_dir {
        Some(dir) => {
            let mut store = journal::Store::open(dir, &config.robot)?;
            let read = store.read()?;
            Some((store, read))
        }
        None => None,
    };
    // The inputs are open before the first plan goes out, so that no early feedback or goal
    // (their services keep no history) is lost.
    let node = node(&node_name(Role::Planner, &config.robot), &iox)?;
    let inboxes = Inboxes {
        observations: Inbox::<Observation>::open(&node, &config.robot)?,
        goals: Inbox::<GoalRequest>::open(&node, &config.robot)?,
        feedback: Inbox::<ActionFeedback>::open(&node, &config.robot)?,
        joined: Joined::open(&node, &config.robot)?,
    };
    let plans = Outbox::open(&node, &config.robot)?;
    let status = Outbox::open(&node, &config.robot)?;
    // The recorder starts before anything is taken in, and after the last step that may fail
    // before the planning thread runs: its file is finished once that thread has dropped its
    // end (SIGTERM included).
    let (recorder, writing) = match &config.record {
        Some(rc) => {
            let header = crate::record::writer::Header {
                robot: config.robot.clone(),
                fingerprint: fp,
                incarnation,
                session: config.session.clone(),
            };
            let program = std::sync::Arc::new(program.clone());
            let (recorder, writing) = crate::record::writer::start(rc.clone(), header, program)?;
            (Some(recorder), Some(writing))
        }
        None => (None, None),
    };
    let ports = outgoing::Ports {
        plans,
        status,
        recorder,
    };
    // Perception running already: its last observations (the topic's history) come as soon as
    // it hears that we joined; the first plan waits for them, so that a restarted planner
    // resumes from the world as perception last saw it.
    let resume = (inboxes.observations.publishers() > 0).then_some(config.history_wait);
    // This thread plans from here on; the recorder's, started above, stays as the process is.
    if !config.sched.is_default() {
        if let Err(e) = config.sched.apply() {
            let e = IpcError::from(e);
            tracing::error!("{e}");
            return Err(e);
        }
        tracing::info!("the planning thread runs under {}", config.sched);
    }
    let start = planning::Start {
        fingerprint: fp,
        incarnation,
        resume,
    };
    let counters = planning::run(
        program,
        &start,
        config,
        &iox,
        &inboxes,
        &ports,
        journal.as_mut().map(|(s, j)| (s, j.take())),
    );
    drop(ports);
    let recorded = match writing {
        Some(w) => Some(w.finish()?),
        None => None,
    };
    Ok(ServeSummary {
        cleaned,
        counters: counters?,
        recorded,
    })
}
