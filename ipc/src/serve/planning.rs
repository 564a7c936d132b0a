//! The planning thread of `spatula serve`: takes the checked inputs, runs the [`Session`],
//! publishes plans and status.
//!
//! The search itself runs on a worker thread of its own, so that this thread keeps taking
//! inputs in while it lasts: every input waiting when a run starts is applied first (a burst is
//! planned once), a status in state `Planning` goes out once the run has lasted
//! [`PLANNING_STATUS_DELAY`] and then every [`PLANNING_STATUS_PERIOD`], and the run is cancelled (through the planner's
//! [`Options::cancel`](spatula_core::plan::Options::cancel) flag, checked between search nodes)
//! as soon as an input changes the world or the goals it was made from, or the inputs end
//! (SIGINT/SIGTERM).
//!
//! Each plan an observation caused is logged with the times of its stages once it is out
//! ([`super::stages`]); the other log lines of a plan wait for its publication too.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crossbeam_channel::{select, Receiver};
use spatula_core::model::Program;
use spatula_core::plan::{plan, Options, Report};

use super::session::{Input, Output, Run, Session};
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

/// What the search thread hands back: the report, and when the search began and ended
/// ([`mono_ns`]).
struct Searched {
    report: Report,
    start_ns: u64,
    end_ns: u64,
}

/// The search, on a thread of its own: one problem in, one report out.
struct Worker {
    jobs: crossbeam_channel::Sender<(Program, Options)>,
    reports: Receiver<Searched>,
    cancel: Arc<AtomicBool>,
}

impl Worker {
    fn spawn() -> Result<Worker, IpcError> {
        let (jobs, job_rx) = crossbeam_channel::bounded::<(Program, Options)>(1);
        let (report_tx, reports) = crossbeam_channel::bounded(1);
        std::thread::Builder::new()
            .name("search".into())
            .spawn(move || {
                for (problem, options) in job_rx {
                    let start_ns = mono_ns();
                    let report = plan(&problem, &options);
                    let searched = Searched {
                        report,
                        start_ns,
                        end_ns: mono_ns(),
                    };
                    if report_tx.send(searched).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| IpcError::Thread(e.to_string()))?;
        Ok(Worker {
            jobs,
            reports,
            cancel: Arc::new(AtomicBool::new(false)),
        })
    }
}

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
    let worker = Worker::spawn()?;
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
            open = plan_cancellable(&mut session, run, &worker, &rx, &joined, &ports, &mut out)?;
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

/// Runs `run` on the worker while taking inputs in; cancels it when they make it moot or end.
/// Returns whether the inputs are still open.
fn plan_cancellable(
    session: &mut Session,
    run: Run,
    worker: &Worker,
    rx: &Receiver<Input>,
    joined: &Receiver<()>,
    ports: &Ports,
    out: &mut Vec<Output>,
) -> Result<bool, IpcError> {
    let Run {
        problem,
        mut ticket,
    } = run;
    worker.cancel.store(false, Ordering::SeqCst);
    let options = session.options(Some(Arc::clone(&worker.cancel)));
    if let Some(t) = ticket.trace.as_mut() {
        t.to_search_ns = mono_ns();
    }
    worker
        .jobs
        .send((problem, options))
        .map_err(|_| IpcError::Thread("the search thread ended".into()))?;
    // The status saying that the search is under way goes out if it lasts.
    let mut next_status = ticket.started + PLANNING_STATUS_DELAY;
    let mut open = true;
    let mut inputs = rx.clone();
    let mut joined = joined.clone();
    let report = loop {
        select! {
            recv(worker.reports) -> searched => {
                let searched =
                    searched.map_err(|_| IpcError::Thread("the search thread ended".into()))?;
                if let Some(t) = ticket.trace.as_mut() {
                    t.search_start_ns = searched.start_ns;
                    t.search_end_ns = searched.end_ns;
                    t.from_search_ns = mono_ns();
                }
                break searched.report;
            }
            recv(inputs) -> input => match input {
                Ok(first) => {
                    session.apply(batch(first, rx));
                    if session.moot(&ticket) {
                        worker.cancel.store(true, Ordering::SeqCst);
                    }
                }
                Err(_) => {
                    open = false;
                    inputs = crossbeam_channel::never();
                    worker.cancel.store(true, Ordering::SeqCst);
                }
            },
            recv(joined) -> j => match j {
                Ok(()) => ports.hand_history()?,
                Err(_) => joined = crossbeam_channel::never(),
            },
            recv(crossbeam_channel::at(next_status)) -> _ => {
                session.planning_status(&ticket, out);
                ports.publish(out)?;
                next_status += PLANNING_STATUS_PERIOD;
            }
        }
    };
    let cancelled = worker.cancel.load(Ordering::SeqCst);
    session.finish(ticket, report, cancelled, out);
    let published = ports.publish(out)?;
    log_stages(session, published);
    session.flush_plan_log();
    Ok(open)
}
