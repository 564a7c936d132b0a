//! `spatula serve`: the planner as a robot process.
//!
//! Two threads, each with its own iceoryx2 node:
//!
//! - the **I/O thread** waits in a WaitSet on the observation, goal and feedback services (no
//!   busy polling; SIGINT/SIGTERM end the wait cleanly), checks and converts every message
//!   ([`inputs`]) and hands the results to the planning thread over a crossbeam channel;
//! - the **planning thread** ([`planning`]) takes everything pending at once (a burst is applied
//!   whole, then planned once), runs the [`session::Session`], and publishes plans and status;
//!   the search runs on this thread too, taking inputs in between its steps, and is cancelled
//!   as soon as a newer input makes it moot.
//!
//! Stale resources of dead processes are cleaned at start; a perception or control process that
//! dies and comes back is picked up again by the same services.

pub mod inputs;
pub mod log_limit;
pub mod planning;
pub mod sequence;
pub mod session;
pub mod stages;

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use spatula_core::model::Program;

use crate::fingerprint::fingerprint;
use crate::joined::Joined;
use crate::services::{config_with_prefix, node, Transport};
use crate::{ActionFeedback, GoalRequest, Inbox, IpcError, Observation, Topic};
use planning::planning_thread;
use session::{Input, SessionConfig};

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
        }
    }
}

/// What the process did, when it stops.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ServeSummary {
    /// Dead nodes cleaned at start.
    pub cleaned: usize,
    /// The session's counters at the end.
    pub counters: session::Counters,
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
    let cleaned = clean_dead_nodes(&iox);
    if cleaned > 0 {
        tracing::info!("cleaned {cleaned} dead node(s) left by earlier processes");
    }
    let fp = fingerprint(program);
    let incarnation = session::new_incarnation();
    // The inputs are open before the first plan goes out, so that no early feedback or goal
    // (their services keep no history) is lost.
    let node = node("spatula_planner_io", &iox)?;
    let inboxes = Inboxes {
        observations: Inbox::<Observation>::open(&node, &config.robot)?,
        goals: Inbox::<GoalRequest>::open(&node, &config.robot)?,
        feedback: Inbox::<ActionFeedback>::open(&node, &config.robot)?,
        joined: Joined::open(&node, &config.robot)?,
    };
    // Perception running already: its last observations (the topic's history) come as soon as
    // it hears that we joined; the first plan waits for them, so that a restarted planner
    // resumes from the world as perception last saw it.
    let resume = (inboxes.observations.publishers() > 0).then_some(config.history_wait);
    let (tx, rx) = crossbeam_channel::unbounded::<Input>();
    // "Somebody subscribed to the plans or the status": at most one pending, that is enough.
    let (joined_tx, joined_rx) = crossbeam_channel::bounded::<()>(1);
    let planning = {
        let program = program.clone();
        let config = config.clone();
        let iox = iox.clone();
        std::thread::Builder::new()
            .name("planning".into())
            .spawn(move || {
                let start = planning::Start {
                    fingerprint: fp,
                    incarnation,
                    resume,
                };
                planning_thread(&program, &start, &config, &iox, rx, joined_rx)
            })
            .map_err(|e| IpcError::Thread(e.to_string()))?
    };
    let io = io_thread(
        program,
        fp,
        incarnation,
        config,
        &inboxes,
        tx,
        joined_tx,
        resume.is_some(),
    );
    let counters = planning
        .join()
        .unwrap_or_else(|_| Ok(session::Counters::default()))?;
    io?;
    Ok(ServeSummary { cleaned, counters })
}

/// The planner's inputs.
struct Inboxes {
    observations: Inbox<Observation>,
    goals: Inbox<GoalRequest>,
    feedback: Inbox<ActionFeedback>,
    joined: Joined,
}

#[allow(clippy::too_many_arguments)]
fn io_thread(
    program: &Program,
    fp: u64,
    incarnation: u64,
    config: &ServeConfig,
    inboxes: &Inboxes,
    tx: crossbeam_channel::Sender<Input>,
    joined_tx: crossbeam_channel::Sender<()>,
    awaiting_history: bool,
) -> Result<(), IpcError> {
    let Inboxes {
        observations,
        goals,
        feedback,
        joined,
    } = inboxes;
    let reader = inputs::Reader {
        program,
        fingerprint: fp,
        units_per_metre: config.session.units_per_metre,
        incarnation,
    };
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let attach = |l| waitset.attach_notification(l).map_err(IpcError::waitset);
    let obs_guard = attach(observations.listener())?;
    let goal_guard = attach(goals.listener())?;
    let fb_guard = attach(feedback.listener())?;
    let joined_guard = attach(joined.listener())?;
    let deadline = config.run_for.map(|d| Instant::now() + d);
    let stop_guard = match config.run_for {
        Some(d) => Some(waitset.attach_interval(d).map_err(IpcError::waitset)?),
        None => None,
    };
    let mut failure: Option<IpcError> = None;
    // Every sample's sequence number is checked before the sample is: what the buffers lost
    // is counted whatever the messages' faults (`sequence`).
    let mut seqs = sequence::SeqTracker::new();
    // The first drain of the observations after start takes what the publishers handed over
    // (their history, maybe nothing): then the first plan need wait no longer.
    let mut awaiting_history = awaiting_history;
    let result = waitset.wait_and_process(|id| {
        let now = Instant::now();
        let now_ns = stages::mono_ns();
        let send = |input: Input| tx.send(input).is_ok();
        let mut ok = true;
        let mut follow = |topic: Topic, publisher: u128, seq: u64| -> bool {
            match seqs.step(topic, publisher, seq) {
                sequence::Step::First | sequence::Step::Next => true,
                step => send(Input::Sequence {
                    topic,
                    publisher,
                    seq,
                    step,
                }),
            }
        };
        if id.has_event_from(&obs_guard) {
            let r = observations.drain_from(|from, m| {
                ok &= follow(Topic::Observation, from, m.seq);
                let mut input = reader.observation(m, now);
                if let Input::Observation(s) = &mut input {
                    s.trace.seq = s.seq;
                    s.trace.received_ns = now_ns;
                    s.trace.validated_ns = stages::mono_ns();
                }
                ok &= send(input);
            });
            if let Err(e) = r {
                failure = Some(e);
            }
            if awaiting_history {
                awaiting_history = false;
                ok &= send(Input::HistoryDone);
            }
        }
        if id.has_event_from(&goal_guard) {
            let r = goals.drain_from(|from, m| {
                ok &= follow(Topic::Goal, from, m.seq);
                ok &= send(reader.goal(m, now));
            });
            if let Err(e) = r {
                failure = Some(e);
            }
        }
        if id.has_event_from(&fb_guard) {
            let r = feedback.drain_from(|from, m| {
                ok &= follow(Topic::Feedback, from, m.seq);
                ok &= send(reader.feedback(m));
            });
            if let Err(e) = r {
                failure = Some(e);
            }
        }
        if id.has_event_from(&joined_guard) {
            match joined.take() {
                // Full: the planning thread has one to take already.
                Ok(true) => drop(joined_tx.try_send(())),
                Ok(false) => {}
                Err(e) => failure = Some(e),
            }
        }
        let timed_out = stop_guard.as_ref().is_some_and(|g| id.has_event_from(g))
            && deadline.is_some_and(|d| now >= d);
        if !ok || failure.is_some() || timed_out {
            CallbackProgression::Stop
        } else {
            CallbackProgression::Continue
        }
    });
    drop(tx); // the planning thread ends when the channel closes
    if let Some(e) = failure {
        return Err(e);
    }
    result.map(|_| ()).map_err(IpcError::waitset)
}
