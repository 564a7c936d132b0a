//! The planner's one thread in `spatula serve`: takes the inputs, runs the [`Session`],
//! publishes plans and status.
//!
//! It waits in one WaitSet on the observation, goal and feedback services, the joiners' event,
//! the running action's watchdog and the end of `run_for` (no busy polling; SIGINT/SIGTERM end
//! the wait cleanly), takes every sample waiting ([`Intake`]: sequence numbers followed,
//! checked, converted) and applies them whole (a burst is planned once); the samples' events
//! (system calls) are consumed once the plan is out, or while a search goes on, not on the
//! plan's way. The search runs here
//! too, so that no hand-off to another thread is waited for either way, and takes inputs in
//! while it lasts: the planner asks, wherever it looks at its time limit
//! ([`plan_in`]: in set-up and between search nodes), whether to go on. Asked, at
//! most every [`POLL_PERIOD`], this thread takes the samples waiting (a look at shared memory
//! first: no system call when none is), publishes a status in state `Planning` once the run has
//! lasted [`PLANNING_STATUS_DELAY`] and then every [`PLANNING_STATUS_PERIOD`], hands the
//! latched plan to subscribers that joined, and cancels the run as soon as an input changes the
//! world or the goals it was made from, or SIGINT/SIGTERM came.
//!
//! Each plan an observation caused is logged with the times of its stages once it is out
//! ([`super::stages`]); the other log lines of a plan wait for its publication too.

use std::cell::RefCell;
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use iceoryx2::waitset::{WaitSetGuard, WaitSetRunResult};
use iceoryx2_bb_posix::signal::SignalHandler;
use spatula_core::model::Program;
use spatula_core::plan::plan_in;

use super::inputs::Reader;
use super::intake::{Inboxes, Intake, Which};
use super::journal::{Journal, Store};
use super::outgoing::{Outgoing, Ports};
use super::session::{Counters, Input, Run, Session, Ticket};
use super::stages::mono_ns;
use super::ServeConfig;
use crate::services::Transport;
use crate::IpcError;

/// How often the status is published while a planning run lasts.
pub const PLANNING_STATUS_PERIOD: Duration = Duration::from_millis(100);

/// How long a planning run lasts before its first `Planning` status goes out: a shorter run is
/// never announced (its plan comes first), so that the status subscribers (control, monitors)
/// are not woken, and do not take a CPU from the search, for every quick replan.
pub const PLANNING_STATUS_DELAY: Duration = Duration::from_millis(5);

/// How often, at most, a planning run looks at the inputs: a run shorter than this never
/// does (its plan comes first), and a newer input waits at most this long past a search step.
pub const POLL_PERIOD: Duration = Duration::from_micros(500);

/// How often the planner looks at the node list for control's process: a control that dies is
/// noticed within this (iceoryx2 sees a dead node at once by the lock its process held).
pub const PEER_LOOK_PERIOD: Duration = Duration::from_millis(200);

/// When the planner looks at its peers next, and how.
struct Peers<'c> {
    config: &'c iceoryx2::config::Config,
    robot: &'c str,
    next: Instant,
}

impl Peers<'_> {
    /// When the next look is due, if the session wants looks.
    fn due(&self, session: &Session) -> Option<Instant> {
        session.wants_peer_looks().then_some(self.next)
    }

    /// Looks at control's node if it is time (or `now_anyway`: a subscriber joined); true if
    /// what the session knows changed.
    fn look(&mut self, session: &mut Session, now_anyway: bool) -> bool {
        let now = Instant::now();
        if !now_anyway && self.due(session).is_none_or(|t| now < t) {
            return false;
        }
        self.next = now + PEER_LOOK_PERIOD;
        match crate::peers::look(self.config, crate::peers::Role::Control, self.robot) {
            Ok(seen) => session.control_seen(!seen.alive.is_empty()),
            Err(e) => {
                tracing::debug!("no look at the peers: {e}");
                false
            }
        }
    }
}

/// Logs (with the plan's other lines) the stages of the plan just published at `published_ns`,
/// if an observation made it due.
fn log_stages(session: &mut Session, published_ns: Option<u64>) {
    if let Some((id, mut trace)) = session.take_trace() {
        trace.published_ns = published_ns.unwrap_or(0);
        let line = trace.line(id);
        session.log_later(line);
    }
}

/// How the planner starts.
#[derive(Clone, Copy, Debug)]
pub(super) struct Start {
    /// The domain's fingerprint.
    pub fingerprint: u64,
    /// This planner's incarnation.
    pub incarnation: u64,
    /// When perception was running at start: how long to wait for its history before the
    /// first plan.
    pub resume: Option<Duration>,
}

/// Stamps the observations of a batch as taken in (applied next).
fn stamp_taken(batch: &mut [Input]) {
    let taken_ns = mono_ns();
    for input in batch {
        if let Input::Observation(s) = input {
            s.trace.taken_ns = taken_ns;
        }
    }
}

/// The WaitSet and what is attached to it.
struct Waiting<'w> {
    waitset: &'w WaitSet<Transport>,
    observations: WaitSetGuard<'w, 'w, Transport>,
    goals: WaitSetGuard<'w, 'w, Transport>,
    feedback: WaitSetGuard<'w, 'w, Transport>,
    joined: WaitSetGuard<'w, 'w, Transport>,
}

/// What one wait brought.
#[derive(Default)]
struct Woken {
    /// Inputs taken.
    batch: Vec<Input>,
    /// A subscriber to the plans or status joined.
    joined: bool,
    /// SIGINT or SIGTERM.
    ended: bool,
}

impl<'w> Waiting<'w> {
    /// Waits for inputs (at most `timeout`), takes every sample waiting. The events of the
    /// samples taken before are consumed first ([`Intake::take`] leaves them): a sample that
    /// came meanwhile is taken without blocking (the WaitSet is only asked what else is due).
    fn wait(
        &self,
        inboxes: &Inboxes,
        intake: &mut Intake<'_>,
        timeout: Duration,
    ) -> Result<Woken, IpcError> {
        let mut woken = Woken::default();
        intake.consume_events(inboxes)?;
        let mut which = Intake::waiting(inboxes)?;
        let timeout = if which == Which::default() {
            timeout
        } else {
            Duration::ZERO
        };
        let mut failure = None;
        let result = self.waitset.wait_and_process_once_with_timeout(
            |id| {
                which.observations |= id.has_event_from(&self.observations);
                which.goals |= id.has_event_from(&self.goals);
                which.feedback |= id.has_event_from(&self.feedback);
                if id.has_event_from(&self.joined) {
                    match inboxes.joined.take() {
                        Ok(any) => woken.joined |= any,
                        Err(e) => drop(failure.get_or_insert(e)),
                    }
                }
                CallbackProgression::Continue
            },
            timeout,
        );
        if which != Which::default() {
            if let Err(e) = intake.take(inboxes, which, &mut woken.batch) {
                failure.get_or_insert(e);
            }
        }
        if let Some(e) = failure {
            return Err(e);
        }
        match result.map_err(IpcError::waitset)? {
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt => {
                woken.ended = true;
            }
            WaitSetRunResult::StopRequest | WaitSetRunResult::AllEventsHandled => {}
        }
        Ok(woken)
    }
}

/// Takes in the history perception hands over (up to [`Input::HistoryDone`], or `wait`),
/// believed at once ([`Session::resume`]); returns whether to go on (no SIGINT/SIGTERM).
fn resume(
    session: &mut Session,
    waiting: &Waiting<'_>,
    inboxes: &Inboxes,
    intake: &mut Intake<'_>,
    ports: &Ports,
    wait: Duration,
) -> Result<bool, IpcError> {
    let until = Instant::now() + wait;
    let mut history = Vec::new();
    let open = loop {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            tracing::info!(
                "perception handed over no observations within {} ms: planning without",
                wait.as_millis()
            );
            break true;
        }
        let woken = waiting.wait(inboxes, intake, left)?;
        if woken.joined {
            ports.hand_history()?;
        }
        let done = woken.batch.iter().any(|i| matches!(i, Input::HistoryDone));
        history.extend(woken.batch);
        if woken.ended {
            break false;
        }
        if done {
            break true;
        }
    };
    let seen = history
        .iter()
        .filter(|i| matches!(i, Input::Observation(_)))
        .count();
    if seen > 0 {
        tracing::info!(
            "resuming from {seen} observation(s) perception published before this planner started"
        );
    }
    stamp_taken(&mut history);
    session.resume(history);
    Ok(open)
}

/// Writes the journal if what it holds changed (a failure is logged, once per kind of
/// failure: the robot goes on, with a journal that may be behind).
fn save(session: &mut Session, journal: &mut Option<&mut Store>, failed: &mut Option<String>) {
    let Some(store) = journal.as_deref_mut() else {
        return;
    };
    if !session.journal_due() {
        return;
    }
    match store.write(&session.journal()) {
        Ok(_) => {
            session.journal_written();
            if failed.take().is_some() {
                tracing::info!("journal {} written again", store.path().display());
            }
        }
        Err(e) => {
            let text = e.to_string();
            if failed.as_deref() != Some(text.as_str()) {
                tracing::error!("{text}: a planner restarted now would not know all of it");
                *failed = Some(text);
            }
        }
    }
}

/// Runs until SIGINT/SIGTERM (or `config.run_for`); returns the session's counters. With a
/// journal (`journal`: its store, and what it held at start), the session takes it over first
/// and it is written before anything is published.
pub(super) fn run(
    program: &Program,
    start: &Start,
    config: &ServeConfig,
    iox: &iceoryx2::config::Config,
    inboxes: &Inboxes,
    ports: &Ports,
    journal: Option<(&mut Store, Option<Journal>)>,
) -> Result<Counters, IpcError> {
    let recorder = ports.recorder.clone();
    let mut peers = Peers {
        config: iox,
        robot: &config.robot,
        next: Instant::now(),
    };
    let reader = Reader {
        program,
        fingerprint: start.fingerprint,
        units_per_metre: config.session.units_per_metre,
        tolerance: config.session.tolerance,
    };
    let mut intake = Intake::new(reader, start.resume.is_some()).recording(recorder.clone());
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let attach = |l| waitset.attach_notification(l).map_err(IpcError::waitset);
    let waiting = Waiting {
        waitset: &waitset,
        observations: attach(inboxes.observations.listener())?,
        goals: attach(inboxes.goals.listener())?,
        feedback: attach(inboxes.feedback.listener())?,
        joined: attach(inboxes.joined.listener())?,
    };
    let deadline = config.run_for.map(|d| Instant::now() + d);
    let mut session = Session::with_incarnation(
        program,
        start.fingerprint,
        config.session.clone(),
        start.incarnation,
    )
    .recording(recorder);
    let (mut journal, held) = match journal {
        Some((store, held)) => (Some(store), held),
        None => (None, None),
    };
    if let (Some(store), Some(held)) = (journal.as_deref(), held) {
        let line = session.restore(&held).map_err(|reason| IpcError::Journal {
            path: store.path().display().to_string(),
            reason: format!("cannot be taken over: {reason}"),
        })?;
        tracing::info!("{line}");
    }
    let mut journal_failed = None;
    let mut out = Outgoing::new(ports);
    let mut open = match start.resume {
        Some(wait) => resume(&mut session, &waiting, inboxes, &mut intake, ports, wait)?,
        None => true,
    };
    // Whether to look at control's node at the next chance (at start, and when a subscriber
    // joined), whether the session wants looks or not.
    let mut joined = true;
    while open {
        while let Some(run) = session.take_run() {
            let inputs = Inputs {
                inboxes,
                intake: &mut intake,
                deadline,
            };
            let journaling = (&mut journal, &mut journal_failed);
            open = plan_watching(&mut session, run, inputs, &mut out, journaling)?;
            if !open {
                break;
            }
        }
        session.status(&mut out);
        save(&mut session, &mut journal, &mut journal_failed);
        out.publish()?;
        session.flush_plan_log();
        if !open {
            break;
        }
        out.prepare();
        // Idle: wait for inputs, for a subscriber that joined, for the running action's
        // watchdog, for a look at control's node while it executes, or for the end; nothing
        // else wakes the thread. Once after each pass (`--spin-us`), the inputs are polled a
        // while first: one that comes meanwhile costs no wake-up.
        let mut spin = config.spin;
        loop {
            let now = Instant::now();
            if deadline.is_some_and(|d| now >= d) {
                open = false;
                break;
            }
            if peers.look(&mut session, std::mem::take(&mut joined)) {
                break;
            }
            let until = [
                session.watchdog_due(),
                deadline,
                peers.due(&session),
                session.control_word_due(),
            ]
            .into_iter()
            .flatten()
            .min();
            let timeout = until.map_or(Duration::MAX, |t| t.saturating_duration_since(now));
            // The plan and status are out: the events of the samples taken are consumed now
            // (a listener's queue holds few: a sender's notification would fail on a full one).
            intake.consume_events(inboxes)?;
            let spun = match std::mem::take(&mut spin).min(timeout) {
                d if d.is_zero() => None,
                d => spin_for(inboxes, &mut intake, d)?,
            };
            let mut woken = match spun {
                Some(w) => w,
                None => waiting.wait(inboxes, &mut intake, timeout)?,
            };
            if woken.joined {
                ports.hand_history()?;
                // Maybe control (re)joined: look at once.
                joined = true;
            }
            if woken.ended {
                open = false;
            }
            if !woken.batch.is_empty() {
                stamp_taken(&mut woken.batch);
                session.apply(woken.batch);
                break;
            }
            let now = Instant::now();
            if !open
                || session.control_word_due().is_some_and(|t| now >= t)
                || (session.watchdog_due().is_some_and(|t| now >= t) && session.expire())
            {
                break;
            }
        }
    }
    session.flush_log();
    Ok(session.counters.clone())
}

/// Polls the inboxes (a look at shared memory: no system call) for up to `spin`; what comes
/// meanwhile is taken at once, without the wake-up of a blocked thread. `None` when nothing
/// came (or SIGINT/SIGTERM did: the wait that follows sees it).
fn spin_for(
    inboxes: &Inboxes,
    intake: &mut Intake<'_>,
    spin: Duration,
) -> Result<Option<Woken>, IpcError> {
    let until = Instant::now() + spin;
    while Instant::now() < until && !SignalHandler::termination_requested() {
        let which = Intake::waiting(inboxes)?;
        if which != Which::default() {
            let mut woken = Woken::default();
            intake.take(inboxes, which, &mut woken.batch)?;
            return Ok(Some(woken));
        }
        std::hint::spin_loop();
    }
    Ok(None)
}

/// Where a planning run takes inputs from meanwhile.
struct Inputs<'a, 'p> {
    inboxes: &'a Inboxes,
    intake: &'a mut Intake<'p>,
    /// The end of `run_for`.
    deadline: Option<Instant>,
}

/// What a run asks between its steps ([`Watch::go_on`]): the inputs, the outputs, and what was
/// seen meanwhile.
struct Watch<'a, 'p, 'o> {
    session: &'a mut Session,
    ticket: &'a Ticket,
    inputs: Inputs<'a, 'p>,
    out: &'a mut Outgoing<'o>,
    /// When the inputs were last looked at.
    polled: Instant,
    /// When the next `Planning` status is due.
    next_status: Instant,
    /// Whether to go on after the run (no SIGINT/SIGTERM, `run_for` not over).
    open: bool,
    /// Whether the run was cancelled (an input made it moot, or the end came).
    cancelled: bool,
    /// A port that failed meanwhile: returned once the run is over.
    failure: Option<IpcError>,
}

impl Watch<'_, '_, '_> {
    /// Takes in what came since the last look, at most every [`POLL_PERIOD`]; `false` once
    /// the run is moot.
    fn go_on(&mut self) -> bool {
        if self.cancelled {
            return false;
        }
        let now = Instant::now();
        if now < self.polled + POLL_PERIOD {
            return true;
        }
        self.polled = now;
        if SignalHandler::termination_requested() || self.inputs.deadline.is_some_and(|d| now >= d)
        {
            self.open = false;
            self.cancelled = true;
            return false;
        }
        let taken = Intake::waiting(self.inputs.inboxes).and_then(|which| {
            let mut batch = Vec::new();
            if which != Which::default() {
                self.inputs
                    .intake
                    .take(self.inputs.inboxes, which, &mut batch)?;
            }
            // The search goes on for a while (or is moot): nothing waits for these calls.
            self.inputs.intake.consume_events(self.inputs.inboxes)?;
            Ok(batch)
        });
        match taken {
            Ok(mut batch) if !batch.is_empty() => {
                stamp_taken(&mut batch);
                self.session.apply(batch);
                self.cancelled = self.session.moot(self.ticket);
            }
            Ok(_) => {}
            Err(e) => {
                self.failure.get_or_insert(e);
                self.cancelled = true;
            }
        }
        if !self.cancelled && now >= self.next_status {
            self.session.planning_status(self.ticket, self.out);
            keep(&mut self.failure, self.out.publish().map(drop));
            self.next_status += PLANNING_STATUS_PERIOD;
        }
        !self.cancelled
    }
}

/// Keeps the first failure of a port for after the run.
fn keep(failure: &mut Option<IpcError>, r: Result<(), IpcError>) {
    if let Err(e) = r {
        failure.get_or_insert(e);
    }
}

/// Runs `run` here, taking inputs in while it lasts; cancels it when they make it moot or the
/// end comes. Returns whether to go on.
fn plan_watching(
    session: &mut Session,
    run: Run,
    inputs: Inputs<'_, '_>,
    out: &mut Outgoing<'_>,
    (journal, failed): (&mut Option<&mut Store>, &mut Option<String>),
) -> Result<bool, IpcError> {
    let Run {
        problem,
        domain,
        mut ticket,
    } = run;
    let options = session.options();
    // The status saying that the search is under way goes out if it lasts.
    let next_status = ticket.started + PLANNING_STATUS_DELAY;
    let start_ns = mono_ns();
    let (report, open, cancelled, failure) = {
        let watch = RefCell::new(Watch {
            session: &mut *session,
            ticket: &ticket,
            inputs,
            out: &mut *out,
            polled: Instant::now(),
            next_status,
            open: true,
            cancelled: false,
            failure: None,
        });
        // Asked on this thread only, never re-entered: the borrow always succeeds.
        let interrupt = || watch.try_borrow_mut().is_ok_and(|mut w| !w.go_on());
        let report = plan_in(&problem, Some(&domain), &options, Some(&interrupt));
        let w = watch.into_inner();
        (report, w.open, w.cancelled, w.failure)
    };
    if let Some(t) = ticket.trace.as_mut() {
        t.search_start_ns = start_ns;
        t.search_end_ns = mono_ns();
    }
    if let Some(e) = failure {
        return Err(e);
    }
    session.finish(ticket, report, cancelled, out);
    session.give_back(problem);
    // The plan is in the journal before control can start it.
    save(session, journal, failed);
    let published = out.publish()?;
    log_stages(session, published);
    session.flush_plan_log();
    Ok(open)
}
