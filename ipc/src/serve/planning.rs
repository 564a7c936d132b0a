//! The planning thread of `spatula serve`: takes the checked inputs, runs the [`Session`],
//! publishes plans and status.
//!
//! The search runs on this thread too (no hand-off to wake another thread for, either way), and
//! keeps taking inputs in while it lasts: the planner asks this thread, wherever it looks at its
//! time limit ([`plan_interruptible`]: in set-up and between search nodes), whether to go on.
//! Asked, this thread applies what the I/O thread has sent meanwhile, publishes a status in
//! state `Planning` once the run has lasted [`PLANNING_STATUS_DELAY`] and then every
//! [`PLANNING_STATUS_PERIOD`], hands the latched plan to subscribers that joined, and cancels the
//! run as soon as an input changes the world or the goals it was made from, or the inputs end
//! (SIGINT/SIGTERM). Every input waiting when a run starts is applied first (a burst is planned
//! once). Asking costs two empty-channel checks and a clock read when nothing came.
//!
//! Each plan an observation caused is logged with the times of its stages once it is out
//! ([`super::stages`]); the other log lines of a plan wait for its publication too.

use std::cell::RefCell;
use std::time::{Duration, Instant};

use crossbeam_channel::{select, Receiver, TryRecvError};
use spatula_core::model::Program;
use spatula_core::plan::plan_interruptible;

use super::session::{Input, Output, Run, Session, Ticket};
use super::stages::mono_ns;
use super::ServeConfig;
use crate::services::node;
use crate::{IpcError, Outbox, PlanMessage, PlannerStatus};

/// How often the status is published while a planning run lasts.
pub const PLANNING_STATUS_PERIOD: Duration = Duration::from_millis(100);

/// How long a planning run lasts before its first `Planning` status goes out: a shorter run is
/// never announced (its plan comes first), so that the status subscribers (control, monitors)
/// are not woken, and do not take a CPU from the search, for every quick replan.
pub const PLANNING_STATUS_DELAY: Duration = Duration::from_millis(5);

/// The planning thread's ports.
struct Ports {
    plans: Outbox<PlanMessage>,
    status: Outbox<PlannerStatus>,
}

impl Ports {
    /// Hands the latched plan and status to subscribers that joined since they were sent.
    fn hand_history(&self) -> Result<(), IpcError> {
        self.plans.hand_history()?;
        self.status.hand_history()
    }

    /// Publishes `out`; returns when the last plan was in its subscribers' buffers
    /// ([`mono_ns`], before they are woken), if there was a plan.
    fn publish(&self, out: &mut Vec<Output>) -> Result<Option<u64>, IpcError> {
        let mut published = None;
        for o in out.drain(..) {
            match o {
                Output::Plan(p) => {
                    self.plans.publish(&p)?;
                    published = Some(mono_ns());
                    self.plans.notify()?;
                }
                Output::Status(s) => {
                    self.status.send(&s)?;
                }
            }
        }
        Ok(published)
    }
}

/// Takes what is waiting behind `first`, whole; the observations are stamped as taken.
fn batch(first: Input, rx: &Receiver<Input>) -> Vec<Input> {
    let taken_ns = mono_ns();
    let mut batch = vec![first];
    batch.extend(rx.try_iter());
    for input in &mut batch {
        if let Input::Observation(s) = input {
            s.trace.taken_ns = taken_ns;
        }
    }
    batch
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

/// How the planning thread starts.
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

/// Takes in the history the I/O thread hands over (up to [`Input::HistoryDone`], or `wait`),
/// believed at once ([`Session::resume`]); returns whether the inputs are still open.
fn resume(session: &mut Session, rx: &Receiver<Input>, wait: Duration) -> bool {
    let until = std::time::Instant::now() + wait;
    let mut history = Vec::new();
    let open = loop {
        match rx.recv_deadline(until) {
            Ok(Input::HistoryDone) => break true,
            Ok(input) => history.push(input),
            Err(crossbeam_channel::RecvTimeoutError::Timeout) => {
                tracing::info!(
                    "perception handed over no observations within {} ms: planning without",
                    wait.as_millis()
                );
                break true;
            }
            Err(crossbeam_channel::RecvTimeoutError::Disconnected) => break false,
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
    session.resume(history);
    open
}

/// Runs until the inputs end; returns the session's counters.
pub(super) fn planning_thread(
    program: &Program,
    start: &Start,
    config: &ServeConfig,
    iox: &iceoryx2::config::Config,
    rx: Receiver<Input>,
    joined: Receiver<()>,
) -> Result<super::session::Counters, IpcError> {
    let node = node("spatula_planner_out", iox)?;
    let ports = Ports {
        plans: Outbox::open(&node, &config.robot)?,
        status: Outbox::open(&node, &config.robot)?,
    };
    let mut session = Session::with_incarnation(
        program,
        start.fingerprint,
        config.session.clone(),
        start.incarnation,
    );
    let mut out = Vec::new();
    let mut open = match start.resume {
        Some(wait) => resume(&mut session, &rx, wait),
        None => true,
    };
    // Replaced by a channel that never fires once the I/O thread has dropped its end.
    let mut joined = joined;
    while open {
        while let Some(run) = session.take_run() {
            open = plan_watching(&mut session, run, &rx, &joined, &ports, &mut out)?;
            if !open {
                break;
            }
        }
        session.status(&mut out);
        ports.publish(&mut out)?;
        session.flush_plan_log();
        if !open {
            break;
        }
        // Idle: wait for inputs, for a subscriber that joined, or for the running action's
        // watchdog; nothing else wakes the thread.
        loop {
            let watchdog = session
                .watchdog_due()
                .map_or_else(crossbeam_channel::never, crossbeam_channel::at);
            select! {
                recv(rx) -> input => {
                    match input {
                        Ok(first) => session.apply(batch(first, &rx)),
                        Err(_) => open = false,
                    }
                    break;
                }
                recv(joined) -> j => match j {
                    Ok(()) => ports.hand_history()?,
                    Err(_) => joined = crossbeam_channel::never(),
                },
                recv(watchdog) -> _ => {
                    if session.expire() {
                        break;
                    }
                }
            }
        }
    }
    session.flush_log();
    Ok(session.counters.clone())
}

/// What a run asks between its steps ([`Watch::go_on`]): the inputs, the ports, and what was
/// seen meanwhile.
struct Watch<'a> {
    session: &'a mut Session,
    ticket: &'a Ticket,
    rx: &'a Receiver<Input>,
    joined: Option<&'a Receiver<()>>,
    ports: &'a Ports,
    out: &'a mut Vec<Output>,
    /// When the next `Planning` status is due.
    next_status: Instant,
    /// Whether the inputs are still open.
    open: bool,
    /// Whether the run was cancelled (an input made it moot, or the inputs ended).
    cancelled: bool,
    /// A port that failed meanwhile: returned once the run is over.
    failure: Option<IpcError>,
}

impl Watch<'_> {
    /// Takes in what came since the last call; `false` once the run is moot.
    fn go_on(&mut self) -> bool {
        if self.cancelled {
            return false;
        }
        match self.rx.try_recv() {
            Ok(first) => {
                self.session.apply(batch(first, self.rx));
                self.cancelled = self.session.moot(self.ticket);
            }
            Err(TryRecvError::Disconnected) => {
                self.open = false;
                self.cancelled = true;
            }
            Err(TryRecvError::Empty) => {}
        }
        if let Some(joined) = self.joined {
            match joined.try_recv() {
                Ok(()) => keep(&mut self.failure, self.ports.hand_history()),
                Err(TryRecvError::Disconnected) => self.joined = None,
                Err(TryRecvError::Empty) => {}
            }
        }
        if !self.cancelled && Instant::now() >= self.next_status {
            self.session.planning_status(self.ticket, self.out);
            keep(&mut self.failure, self.ports.publish(self.out).map(drop));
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

/// Runs `run` here, taking inputs in while it lasts; cancels it when they make it moot or end.
/// Returns whether the inputs are still open.
fn plan_watching(
    session: &mut Session,
    run: Run,
    rx: &Receiver<Input>,
    joined: &Receiver<()>,
    ports: &Ports,
    out: &mut Vec<Output>,
) -> Result<bool, IpcError> {
    let Run {
        problem,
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
            rx,
            joined: Some(joined),
            ports,
            out: &mut *out,
            next_status,
            open: true,
            cancelled: false,
            failure: None,
        });
        // Asked on this thread only, never re-entered: the borrow always succeeds.
        let interrupt = || watch.try_borrow_mut().is_ok_and(|mut w| !w.go_on());
        let report = plan_interruptible(&problem, &options, Some(&interrupt));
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
    let published = ports.publish(out)?;
    log_stages(session, published);
    session.flush_plan_log();
    Ok(open)
}
