//! The planning side of `spatula serve`, free of any transport: inputs in, messages out.
//!
//! A [`Session`] holds the world model, the plan being executed and the counters. It takes a
//! batch of [`Input`]s (a burst of observations of one support counts once: the latest), updates
//! the world, and replans only when the plan no longer fits: a goal came or went, an action
//! failed, or what is seen differs from what is expected by more than the tolerance. While an
//! action runs, replanning waits for its end, so a new plan always starts from a settled world.

use std::time::Instant;

use spatula_core::model::{GroundAtom, ObjectId, Program};
use spatula_core::plan::reasoners::domain::Domain;
use spatula_core::plan::{plan_in, Options, Outcome, Plan, Report};
use spatula_core::world::{Seen, World};

use crate::limits::MAX_GOALS;
use crate::{FeedbackKind, PlanMessage, PlannerState, PlannerStatus, Pose};
use plan_log::PlanLog;

/// How long, at most, a planner that took over a journal with plans waits for control's word
/// before its first plan (control tells it at once what it did since; this bounds the wait for
/// a control that says nothing).
pub const CONTROL_WORD_WAIT: std::time::Duration = std::time::Duration::from_millis(500);

/// What one support looked like, already checked and converted to the domain's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Sighting {
    /// The observation's sequence number.
    pub seq: u64,
    /// When it was captured (ns since the Unix epoch, on the sender's clock, which may be off
    /// the planner's: see `clock_gap_ns`).
    pub capture_ns: u64,
    /// The planner's clock when it was read, less the stamp as sent (ns): the transport's
    /// delay plus the skew between the two clocks (negative when the sender's clock is ahead).
    pub clock_gap_ns: i64,
    /// When it was received, for the latency figure.
    pub received: Instant,
    /// The support.
    pub support: ObjectId,
    /// What is on it.
    pub seen: Vec<Seen>,
    /// Where the support is in the robot frame.
    pub support_in_robot: Pose,
    /// When it was received, checked and taken in by the planner
    /// ([`Trace`](super::stages::Trace); zero where not taken, as in tests).
    pub trace: super::stages::Trace,
}

/// One input of the planner, checked.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A support was seen.
    Observation(Sighting),
    /// A goal to add (`Some`) or withdraw (`None`).
    Goal {
        /// Its id.
        id: u64,
        /// The goal, or `None` to withdraw.
        atom: Option<GroundAtom>,
        /// When it was received.
        received: Instant,
    },
    /// Control reports on an action.
    Feedback {
        /// The incarnation of the planner that made the plan: this one's, or the one whose
        /// journal this planner took over ([`Session::restore`]).
        incarnation: u64,
        /// The plan it belongs to.
        plan_id: u64,
        /// The action's index in that plan.
        action: u32,
        /// Started, succeeded or failed.
        kind: FeedbackKind,
        /// When the planner read it, on its own clock (ns since the Unix epoch; control's
        /// stamp is only checked, its clock may be off).
        read_ns: u64,
    },
    /// A message that was refused, and why.
    Rejected {
        /// One line: which message, what was wrong.
        reason: String,
    },
    /// The observations perception published before this planner started (handed over as the
    /// topic's history) are all in: the first plan need wait no longer.
    HistoryDone,
    /// What a message's sequence number says of the messages its publisher sent before it
    /// (see [`super::sequence`]): some were lost in transport, or the numbers went back.
    Sequence {
        /// The topic.
        topic: crate::Topic,
        /// The publisher (iceoryx2's port id).
        publisher: u128,
        /// The message's number.
        seq: u64,
        /// What it shows: [`Step::Gap`](super::sequence::Step::Gap),
        /// [`Step::Back`](super::sequence::Step::Back) or
        /// [`Step::Jump`](super::sequence::Step::Jump) (the others are not sent).
        step: super::sequence::Step,
    },
}

/// What the session publishes, as a list of them holds it ([`Outputs`] for `Vec<Output>`: in
/// tests and replays).
#[derive(Clone, Debug)]
pub enum Output {
    /// A new plan.
    Plan(Box<PlanMessage>),
    /// The status after a batch.
    Status(Box<PlannerStatus>),
}

/// Where the session puts what it publishes: the planner's ports (a plan written straight into
/// the loaned sample, `super::outgoing`), or a list of [`Output`]s.
pub trait Outputs {
    /// A new plan: `write` writes it into a message of all zeros (the one piece of code that
    /// writes plan messages, whatever their destination).
    fn plan(&mut self, write: impl FnOnce(&mut PlanMessage));
    /// A status.
    fn status(&mut self, status: &PlannerStatus);
}

impl Outputs for Vec<Output> {
    fn plan(&mut self, write: impl FnOnce(&mut PlanMessage)) {
        let mut msg: Box<PlanMessage> = bytemuck::zeroed_box();
        write(&mut msg);
        self.push(Output::Plan(msg));
    }

    fn status(&mut self, status: &PlannerStatus) {
        self.push(Output::Status(Box::new(*status)));
    }
}

/// Knobs of a session.
#[derive(Clone, Debug)]
pub struct SessionConfig {
    /// Domain units per metre (100 for a domain in centimetres).
    pub units_per_metre: f64,
    /// How far (domain units, any corner) an object may be seen from where it is expected
    /// before the plan is redone.
    pub tolerance: i64,
    /// Time limit of one planning run.
    pub planning_timeout: Option<std::time::Duration>,
    /// How many observations in a row must show a change before the plan is redone (1: the
    /// first; 2, the default, rides out a single glitch of perception).
    pub confirmations: u32,
    /// The cap of every action's watchdog: an action reported started and not ended after
    /// this long is taken as failed (control may be stuck), so replanning is not held up for
    /// ever.
    pub action_timeout: std::time::Duration,
    /// Wall time of one unit of plan time, when known: an action's watchdog is then twice its
    /// scheduled duration plus a second, within `action_timeout` (`None`: the cap alone).
    pub tick: Option<std::time::Duration>,
}

impl Default for SessionConfig {
    fn default() -> Self {
        SessionConfig {
            units_per_metre: 100.0,
            tolerance: 1,
            planning_timeout: Some(std::time::Duration::from_secs(5)),
            confirmations: 2,
            action_timeout: std::time::Duration::from_secs(60),
            tick: None,
        }
    }
}

struct Current {
    /// The planner that made it: this one, or the one whose journal this one took over.
    incarnation: u64,
    id: u64,
    plan: Plan,
    done: Vec<bool>,
    running: Option<usize>,
    /// When the running action started (for the watchdog).
    running_since: Option<Instant>,
}

impl Current {
    /// The index of the first action not done.
    fn next_action(&self) -> usize {
        self.done.iter().position(|d| !d).unwrap_or(self.done.len())
    }
}

/// Counters and figures, as the status message reports them.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Observations taken in (coalesced ones included).
    pub observations: u64,
    /// Goal requests taken in (not refused).
    pub goals: u64,
    /// Feedback messages taken in (not refused).
    pub feedback: u64,
    /// Plans made after the first.
    pub replans: u64,
    /// Observations after which the plan was kept.
    pub plans_kept: u64,
    /// Messages refused.
    pub rejected: u64,
    /// Input received → plan made, of the last plan, µs.
    pub last_latency_us: u64,
    /// Planning time of the last plan, µs.
    pub last_planning_us: u64,
    /// The latencies and planning times of the last plans made (the status' p50, p99 and
    /// search share).
    pub latency: super::latency_window::LatencyWindow,
    /// Planning runs that ran out of time.
    pub timeouts: u64,
    /// Planning runs cancelled (a newer input made them moot, or the process was ending).
    pub cancelled: u64,
    /// Messages lost in transport: the gaps in the publishers' sequence numbers.
    pub dropped: u64,
    /// Sequence numbers that went back or repeated, or jumped too far forward to be losses
    /// (a publisher restarted, or a reorder).
    pub out_of_order: u64,
    /// Observations refused as stale: captured before the view already believed of their
    /// support, or before the last action ended.
    pub stale: u64,
}

/// A planning run handed out by [`Session::take_run`]: the problem as the world is now, and
/// what [`Session::finish`] needs to take its answer back.
pub struct Run {
    /// The problem to plan.
    pub problem: Program,
    /// What its domain's operators tell, read once for the session ([`plan_in`]).
    pub domain: std::sync::Arc<Domain>,
    /// The rest, for [`Session::finish`].
    pub ticket: Ticket,
}

/// Which world a [`Run`] was made from, and when.
#[derive(Clone, Copy, Debug)]
pub struct Ticket {
    /// When the first input that made the run due arrived (for the latency figure).
    since: Instant,
    /// The session's generation when the run started.
    generation: u64,
    /// When the run started.
    pub started: Instant,
    /// The way of the observation that made the run due, so far (none when a goal, feedback
    /// or the start did); the planner adds the search's times.
    pub trace: Option<super::stages::Trace>,
}

/// The planner's state between messages.
pub struct Session {
    world: World,
    /// What the domain's operators tell the planner, read once for every run.
    domain: std::sync::Arc<Domain>,
    /// The problem of the last run, written over for the next ([`Session::give_back`]).
    spare_problem: Option<Program>,
    fingerprint: u64,
    config: SessionConfig,
    current: Option<Current>,
    /// Plans replaced recently: control may still report on the action it was running.
    earlier: Vec<Current>,
    /// The plan last dropped from `earlier`, freed once the plan that pushed it out is
    /// published ([`flush_plan_log`](Self::flush_plan_log)): a plan is a hundred allocations.
    retired: Option<Current>,
    next_plan_id: u64,
    /// Drawn at start, carried by every plan: tells this planner's plans from those of an
    /// earlier process whose ids were the same.
    incarnation: u64,
    dirty: Option<Instant>,
    /// Until when the first plan waits for control's word, after taking over a journal with
    /// plans control may have acted on since (see [`Session::restore`]).
    awaiting_control: Option<Instant>,
    /// Counts every change of the world or the goals: a planning run made from an older
    /// generation is moot.
    generation: u64,
    plans_made: u64,
    last_obs_seq: u64,
    status_seq: u64,
    state: PlannerState,
    reason: String,
    support_poses: Vec<(ObjectId, Pose)>,
    /// When the last action ended (when the planner read its end, on the planner's clock): an
    /// observation captured before it (its capture brought to the planner's clock by the skew
    /// measured) shows the world before that action and says nothing new.
    settled_ns: u64,
    /// Supports whose last observation differed from what was expected: a change counts only
    /// when the next observation confirms it (a single glitch of perception is not a reason to
    /// replan).
    suspect: Vec<(ObjectId, u32)>,
    /// Warnings about refused messages, rate-limited.
    reject_log: super::log_limit::RejectLog,
    /// Set while [`resume`](Self::resume) takes the history in: observations are believed at
    /// once.
    resuming: bool,
    /// Warnings about messages lost in transport or out of order, rate-limited.
    loss_log: super::log_limit::RejectLog,
    /// The capture time of the view last taken in, per support, on the planner's clock: an
    /// older one is stale.
    believed_ns: Vec<(ObjectId, u64)>,
    /// Warnings about stale observations, rate-limited.
    stale_log: super::log_limit::RejectLog,
    /// The clock skew between perception and the planner, estimated from the observations.
    skew: super::clock::Skew,
    /// The way of the first observation that made the plan unfit, while a plan is due.
    trace: Option<super::stages::Trace>,
    /// The way of the observation behind the last plan made, with the plan's id.
    last_trace: Option<(u64, super::stages::Trace)>,
    /// What to log about the plans made, once they are out ([`flush_plan_log`](Self::flush_plan_log)).
    plan_log: Vec<PlanLog>,
    /// What the planner knows of control's process.
    control: crate::PeerState,
    /// The actions that succeeded, in order, since the problem file's world (the journal's
    /// `done` lines).
    done_steps: Vec<super::journal::Step>,
    /// Something the journal holds changed since it was last written.
    journal_due: bool,
    /// Where the time comes from ([`Session::clocked`]).
    clock: std::sync::Arc<dyn super::clock::Clock>,
    /// Where its steps are recorded, if they are ([`Session::recording`]).
    recorder: Option<crate::record::Recorder>,
    /// Counters and figures.
    pub counters: Counters,
}

impl Session {
    /// A session on the world `program` describes; it plans at the first batch (or at
    /// [`Session::start`]), as `spatula plan` would on the same program.
    pub fn new(program: &Program, fingerprint: u64, config: SessionConfig) -> Session {
        Session::with_incarnation(program, fingerprint, config, new_incarnation())
    }

    /// As [`new`](Self::new), for the planner incarnation `incarnation` (see
    /// [`new_incarnation`]).
    pub fn with_incarnation(
        program: &Program,
        fingerprint: u64,
        config: SessionConfig,
        incarnation: u64,
    ) -> Session {
        let world = World::new(program);
        Session {
            domain: std::sync::Arc::new(Domain::of(program)),
            world,
            fingerprint,
            config,
            current: None,
            earlier: Vec::new(),
            retired: None,
            next_plan_id: 1,
            incarnation,
            // A plan is due at start, goals or not: adhering to the layout knowledge is a reason
            // to act by itself (`spatula plan` repairs a table that breaks it), and a problem
            // with nothing to do plans to the empty plan.
            dirty: Some(Instant::now()),
            awaiting_control: None,
            generation: 0,
            plans_made: 0,
            last_obs_seq: 0,
            status_seq: 0,
            state: PlannerState::Idle,
            reason: String::new(),
            support_poses: Vec::new(),
            settled_ns: 0,
            suspect: Vec::new(),
            reject_log: super::log_limit::RejectLog::default(),
            resuming: false,
            loss_log: super::log_limit::RejectLog::new("lost in transport", "reports of losses"),
            believed_ns: Vec::new(),
            stale_log: super::log_limit::RejectLog::new("stale observation", "stale observations"),
            skew: super::clock::Skew::default(),
            trace: None,
            last_trace: None,
            plan_log: Vec::new(),
            control: crate::PeerState::Unseen,
            done_steps: Vec::new(),
            journal_due: true,
            counters: Counters::default(),
            spare_problem: None,
            clock: super::clock::system(),
            recorder: None,
        }
    }

    /// The same session, taking the time from `clock` (a replay's recorded moments).
    #[must_use]
    pub fn clocked(mut self, clock: std::sync::Arc<dyn super::clock::Clock>) -> Session {
        if self.dirty.is_some() {
            self.dirty = Some(clock.now());
        }
        self.clock = clock;
        self
    }

    /// The same session, recording each of its steps ([`crate::record::Event`]) to `recorder`.
    #[must_use]
    pub fn recording(mut self, recorder: Option<crate::record::Recorder>) -> Session {
        self.recorder = recorder;
        self
    }

    /// Records a step, if the session is recorded.
    fn note(&self, event: crate::record::Event) {
        if let Some(r) = &self.recorder {
            r.record(self.clock.wall_ns(), crate::record::What::Event(event));
        }
    }

    /// The world model.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The state the status reports.
    pub fn state(&self) -> PlannerState {
        self.state
    }

    /// The plan being executed, with its id.
    pub fn plan(&self) -> Option<(u64, &Plan)> {
        self.current.as_ref().map(|c| (c.id, &c.plan))
    }

    /// Plans if a plan is due (at start: the problem's goals).
    pub fn start(&mut self, out: &mut impl Outputs) {
        self.handle(Vec::new(), out);
    }

    /// Takes a batch of inputs, plans once if a plan is due then (in this thread, to the end),
    /// and appends what to publish. The planner process does the same in steps, so that a run
    /// can be cancelled: [`apply`](Self::apply), [`take_run`](Self::take_run),
    /// [`finish`](Self::finish).
    pub fn handle(&mut self, inputs: Vec<Input>, out: &mut impl Outputs) {
        self.apply(inputs);
        self.plan_now(out);
        self.status(out);
    }

    /// Plans while a plan is due, in this thread.
    fn plan_now(&mut self, out: &mut impl Outputs) {
        while let Some(run) = self.take_run() {
            let report = plan_in(&run.problem, Some(&run.domain), &self.options(), None);
            self.finish(run.ticket, report, false, out);
            self.give_back(run.problem);
        }
        self.flush_plan_log();
        self.last_trace = None;
    }

    /// The planner's options for one run.
    pub fn options(&self) -> Options {
        Options {
            timeout: self.config.planning_timeout,
            ..Options::default()
        }
    }

    /// Takes a batch of inputs in, all of them, without planning: a burst is applied whole
    /// before the next planning run.
    pub fn apply(&mut self, inputs: Vec<Input>) {
        self.note(crate::record::Event::Apply);
        self.apply_inputs(inputs);
    }

    /// [`apply`](Self::apply), not recorded (the caller records the step).
    fn apply_inputs(&mut self, inputs: Vec<Input>) {
        let now = self.clock.now();
        self.reject_log.flush(now);
        self.loss_log.flush(now);
        self.stale_log.flush(now);
        // A burst of observations of one support: only the latest counts.
        let latest: Vec<usize> = inputs
            .iter()
            .enumerate()
            .filter_map(|(i, inp)| match inp {
                Input::Observation(s) => {
                    let superseded = inputs[i + 1..].iter().any(
                        |later| matches!(later, Input::Observation(t) if t.support == s.support),
                    );
                    (!superseded).then_some(i)
                }
                _ => None,
            })
            .collect();
        let mut observed = false;
        let mut changed = false;
        for (i, input) in inputs.into_iter().enumerate() {
            match input {
                Input::Observation(s) => {
                    self.counters.observations += 1;
                    self.last_obs_seq = self.last_obs_seq.max(s.seq);
                    if latest.contains(&i) {
                        let stale = self.counters.stale;
                        changed |= self.observe(s);
                        // A stale view is counted as such, not as one after which the plan
                        // was kept.
                        observed |= self.counters.stale == stale;
                    }
                }
                Input::Goal { id, atom, received } => {
                    let refused = self.counters.rejected;
                    if self.goal(id, atom) {
                        self.journal_due = true;
                        self.unfit(received);
                    }
                    if self.counters.rejected == refused {
                        self.counters.goals += 1;
                    }
                }
                Input::Feedback {
                    incarnation,
                    plan_id,
                    action,
                    kind,
                    read_ns,
                } => {
                    // Control has spoken: what it tells a new planner comes first.
                    self.awaiting_control = None;
                    if kind != FeedbackKind::Started {
                        self.settled_ns = self.settled_ns.max(read_ns);
                    }
                    let refused = self.counters.rejected;
                    self.feedback(incarnation, plan_id, action, kind);
                    if self.counters.rejected == refused {
                        self.counters.feedback += 1;
                    }
                }
                Input::Rejected { reason } => self.reject(reason),
                Input::Sequence {
                    topic,
                    publisher,
                    seq,
                    step,
                } => self.sequence(topic, publisher, seq, step),
                Input::HistoryDone => {}
            }
        }
        if observed && !changed && self.dirty.is_none() {
            self.counters.plans_kept += 1;
        }
        if let Some(t) = self.trace.as_mut().filter(|t| t.applied_ns == 0) {
            t.applied_ns = super::stages::mono_ns();
        }
    }

    /// Takes in, before the first plan, what perception published before this planner started
    /// (the observation topic's history): as [`apply`](Self::apply), except that every
    /// observation is believed at once, without waiting for another to confirm it. No plan
    /// is out yet to be kept from a glitch, and these are the latest world there is: a restarted
    /// planner resumes from it.
    pub fn resume(&mut self, inputs: Vec<Input>) {
        self.note(crate::record::Event::Resume);
        self.resuming = true;
        self.apply_inputs(inputs);
        self.resuming = false;
    }

    /// Marks the plan unfit (a plan is due) since `since`, and the world as changed.
    fn unfit(&mut self, since: Instant) {
        self.dirty.get_or_insert(since);
        self.generation += 1;
    }

    /// Whether a run taken from the session is moot: the world or the goals changed since.
    pub fn moot(&self, ticket: &Ticket) -> bool {
        self.generation != ticket.generation
    }

    /// Counts a refused message and reports it.
    fn reject(&mut self, reason: String) {
        self.counters.rejected += 1;
        self.reject_log.reject(&reason, self.clock.now());
        self.reason = reason;
    }

    /// Counts what a sequence number showed, and reports it (rate-limited).
    fn sequence(
        &mut self,
        topic: crate::Topic,
        publisher: u128,
        seq: u64,
        step: super::sequence::Step,
    ) {
        use super::sequence::Step;
        let what = match step {
            Step::Gap { after, lost } => {
                self.counters.dropped = self.counters.dropped.saturating_add(lost);
                format!(
                    "{} messages of publisher {publisher:#x}: #{seq} came after #{after} ({} \
                     lost so far, all publishers)",
                    super::log_limit::grouped(lost),
                    super::log_limit::grouped(self.counters.dropped)
                )
            }
            Step::Back { after } => {
                self.counters.out_of_order += 1;
                format!(
                    "none, but publisher {publisher:#x} went back from #{after} to #{seq} \
                     (restarted its numbering, or out of order)"
                )
            }
            Step::Jump { after } => {
                self.counters.out_of_order += 1;
                format!(
                    "none, but publisher {publisher:#x} jumped from #{after} to #{seq}, more \
                     than 2^32 ahead (taken as a restart of its numbering, not as losses)"
                )
            }
            Step::First | Step::Next => return,
        };
        let reason = format!("{}: {what}", topic.suffix());
        self.loss_log.reject(&reason, self.clock.now());
    }

    /// Adds (`Some`) or withdraws (`None`) goal `id`; true if the goals changed. Re-adding a
    /// goal as it is changes nothing; a new goal past [`MAX_GOALS`] is refused and counted.
    fn goal(&mut self, id: u64, atom: Option<GroundAtom>) -> bool {
        let Some(atom) = atom else {
            return self.world.withdraw_goal(id);
        };
        let goals = self.world.goals();
        if goals.iter().any(|(g, a)| *g == id && *a == atom) {
            return false;
        }
        let replaces = goals.iter().any(|(g, _)| *g == id);
        if !replaces && goals.len() >= MAX_GOALS {
            self.reject(format!(
                "goal {id}: {} goals held already, the maximum ({MAX_GOALS})",
                goals.len()
            ));
            return false;
        }
        self.world.add_goal(id, atom);
        true
    }

    /// The planning run due now, if one is: the plan is unfit and no action runs (a new plan
    /// always starts from a settled world). The state is `Planning` until [`finish`](Self::finish).
    pub fn take_run(&mut self) -> Option<Run> {
        if self.awaiting_control.is_some_and(|t| self.clock.now() < t) {
            return None;
        }
        self.awaiting_control = None;
        let running = self.action_running();
        let since = self.dirty.filter(|_| !running)?;
        self.dirty = None;
        self.note(crate::record::Event::Run);
        self.state = PlannerState::Planning;
        let problem = match self.spare_problem.take() {
            Some(mut p) => {
                self.world.refill_problem(&mut p);
                p
            }
            None => self.world.problem(),
        };
        Some(Run {
            domain: self.domain.clone(),
            problem,
            ticket: Ticket {
                since,
                generation: self.generation,
                started: self.clock.now(),
                trace: self.trace.take(),
            },
        })
    }

    /// Whether [`take_run`](Self::take_run) would hand out a run now (it changes nothing).
    pub fn run_due(&self) -> bool {
        let waiting = self.awaiting_control.is_some_and(|t| self.clock.now() < t);
        !waiting && self.dirty.is_some() && !self.action_running()
    }

    /// Whether an action of a plan (this one or one replaced) is running.
    fn action_running(&self) -> bool {
        self.current
            .iter()
            .chain(&self.earlier)
            .any(|c| c.running.is_some())
    }

    /// Takes back the problem of a run that is over, to be written over for the next
    /// ([`World::refill_problem`]) instead of made afresh.
    pub fn give_back(&mut self, problem: Program) {
        self.spare_problem = Some(problem);
    }

    /// A status while the run `ticket` is under way: state `Planning`, and how long it has
    /// taken so far as the planning time.
    pub fn planning_status(&mut self, ticket: &Ticket, out: &mut impl Outputs) {
        self.state = PlannerState::Planning;
        self.counters.last_planning_us = self
            .clock
            .now()
            .saturating_duration_since(ticket.started)
            .as_micros() as u64;
        self.status(out);
    }

    /// Takes in one observation; true if it makes the plan unfit.
    fn observe(&mut self, s: Sighting) -> bool {
        self.skew.sample(s.clock_gap_ns);
        if let Some(why) = self.stale(&s) {
            self.counters.stale += 1;
            let name = &self.world.program().objects[s.support.ix()].name;
            let reason = format!("observation #{} of {name}: {why}", s.seq);
            self.stale_log.reject(&reason, self.clock.now());
            return false;
        }
        let here = self.captured_here(&s);
        match self.believed_ns.iter_mut().find(|(k, _)| *k == s.support) {
            Some(b) => b.1 = here,
            None => self.believed_ns.push((s.support, here)),
        }
        // An all-zero pose means "not known" (allowed when poses are in the support's frame):
        // keep the last one known.
        if !s.support_in_robot.is_zero() {
            if let Some(p) = self.support_poses.iter_mut().find(|(k, _)| *k == s.support) {
                p.1 = s.support_in_robot;
            } else {
                self.support_poses.push((s.support, s.support_in_robot));
            }
        }
        let change = self
            .world
            .compare(s.support, &s.seen, self.config.tolerance);
        // What the running action does is expected: a pick empties a place, a place fills one.
        // (It may be an action of a plan replaced, or of the planner before.)
        let running: Vec<&spatula_core::plan::output::extract::PlanAction> = self
            .current
            .iter()
            .chain(&self.earlier)
            .filter_map(|c| c.running.and_then(|i| c.plan.actions.get(i)))
            .collect();
        let explained = |obj: ObjectId| {
            running
                .iter()
                .any(|a| a.objects.first() == Some(&obj) && a.objects.get(1) == Some(&s.support))
        };
        let differs: Vec<ObjectId> = change
            .moved
            .iter()
            .chain(&change.appeared)
            .chain(&change.vanished)
            .copied()
            .filter(|&o| !explained(o))
            .collect();
        if differs.is_empty() {
            self.suspect.retain(|(k, _)| *k != s.support);
            return false;
        }
        let seen = match self.suspect.iter_mut().find(|(k, _)| *k == s.support) {
            Some((_, n)) => {
                *n += 1;
                *n
            }
            None => {
                self.suspect.push((s.support, 1));
                1
            }
        };
        let needed = if self.resuming {
            1
        } else {
            self.config.confirmations
        };
        if seen < needed {
            return false; // wait for the next observations to confirm it
        }
        self.suspect.retain(|(k, _)| *k != s.support);
        // Logged once the plan it causes is out (flush_plan_log), and worded only then.
        let expected = self.world.on_support(s.support);
        let rect_in = |v: &[Seen], o: ObjectId| v.iter().find(|x| x.object == o).map(|x| x.rect);
        self.plan_log.push(PlanLog::Observed {
            seq: s.seq,
            support: s.support,
            differs: differs
                .iter()
                .map(|&o| (o, rect_in(expected, o), rect_in(&s.seen, o)))
                .collect(),
        });
        let support = s.support;
        // Compared above: taken in without comparing again.
        if self.world.replace_seen(support, s.seen).is_err() {
            return false;
        }
        if self.trace.is_none() && self.dirty.is_none() {
            self.trace = Some(s.trace);
        }
        self.unfit(s.received);
        true
    }

    /// When `s` was captured, on the planner's clock: its stamp plus the skew measured
    /// (perception's clock may be off by seconds either way; never later than its reading).
    fn captured_here(&self, s: &Sighting) -> u64 {
        let skew = self.skew.estimate_ns().unwrap_or(0).min(s.clock_gap_ns);
        u64::try_from(i128::from(s.capture_ns) + i128::from(skew)).unwrap_or(0)
    }

    /// Why observation `s` is stale, if it is: captured before the view already taken in of
    /// its support (it came late: the newer one stands), or before the last action ended (it
    /// shows the world before that action). Both on the planner's clock.
    fn stale(&self, s: &Sighting) -> Option<String> {
        let ms = |a: u64, b: u64| a.saturating_sub(b) as f64 / 1e6;
        let here = self.captured_here(s);
        if let Some(&(_, t)) = self.believed_ns.iter().find(|(k, _)| *k == s.support) {
            if here < t {
                return Some(format!(
                    "captured {:.1} ms before the view already believed",
                    ms(t, here)
                ));
            }
        }
        if here < self.settled_ns {
            return Some(format!(
                "captured {:.1} ms before the last action ended",
                ms(self.settled_ns, here)
            ));
        }
        None
    }

    /// The clock skew between perception and the planner, µs (see [`super::clock::Skew`]).
    pub fn clock_skew_us(&self) -> i64 {
        self.skew.estimate_ns().map_or(0, |ns| ns / 1000)
    }

    /// Takes the answer of the run `ticket` back. A run that was `cancelled`, or whose world
    /// changed while it ran, is dropped and due again; a plan is published; a time-out is
    /// logged and counted.
    pub fn finish(
        &mut self,
        ticket: Ticket,
        report: Report,
        cancelled: bool,
        out: &mut impl Outputs,
    ) {
        self.note(crate::record::Event::Finish { cancelled });
        let took = self.clock.now().saturating_duration_since(ticket.started);
        self.counters.last_planning_us = took.as_micros() as u64;
        if cancelled || self.moot(&ticket) {
            self.counters.cancelled += 1;
            // Logged once the plan that follows is out (flush_plan_log).
            let line = format!(
                "planning run cancelled after {} µs: {}",
                took.as_micros(),
                if self.moot(&ticket) {
                    "newer inputs made it moot; planning again"
                } else {
                    "the process is ending"
                }
            );
            self.log_later(line);
            let since = self.dirty.map_or(ticket.since, |d| d.min(ticket.since));
            self.dirty = Some(since);
            self.trace = ticket.trace.or(self.trace);
            return;
        }
        let since = ticket.since;
        self.counters.last_latency_us = self
            .clock
            .now()
            .saturating_duration_since(since)
            .as_micros() as u64;
        match report.outcome {
            Outcome::Plan(p) => {
                self.counters.latency.push(
                    self.counters.last_latency_us,
                    self.counters.last_planning_us,
                );
                let id = self.next_plan_id;
                self.next_plan_id += 1;
                if self.plans_made > 0 {
                    self.counters.replans += 1;
                }
                self.plans_made += 1;
                self.state = if p.actions.is_empty() {
                    PlannerState::Done
                } else if self.control == crate::PeerState::Gone {
                    PlannerState::Idle // out and latched: the next control takes it
                } else {
                    PlannerState::Executing
                };
                out.plan(|msg| self.write_message(id, &p, msg));
                if let Some(mut t) = ticket.trace {
                    t.message_ns = super::stages::mono_ns();
                    self.last_trace = Some((id, t));
                }
                // Logged once the plan is out (flush_plan_log): the robot waits for the plan,
                // not for the log, nor for the making of its lines.
                self.plan_log.push(PlanLog::Plan {
                    id,
                    actions: p.actions.len(),
                    planning_us: self.counters.last_planning_us,
                    stats: report.stats,
                });
                if let Some(old) = self.current.take() {
                    self.earlier.push(old);
                    if self.earlier.len() > 4 {
                        self.retired = Some(self.earlier.remove(0));
                    }
                }
                // A plan longer than a message carries is executed in slices: the actions sent
                // now, then a new plan from the world they leave.
                let mut p = p;
                p.actions.truncate(crate::limits::MAX_ACTIONS);
                self.journal_due = true;
                self.current = Some(Current {
                    incarnation: self.incarnation,
                    id,
                    done: vec![false; p.actions.len()],
                    plan: p,
                    running: None,
                    running_since: None,
                });
            }
            Outcome::Infeasible { reason } => {
                self.warn_later(format!("no plan: {reason}"));
                self.state = PlannerState::Infeasible;
                self.reason = reason;
                self.current = None;
            }
            Outcome::Stopped(limit, progress) => {
                self.counters.timeouts += 1;
                self.state = PlannerState::Infeasible;
                self.reason = format!(
                    "planning stopped after {} ms: {limit} ({} time-out{} so far)",
                    took.as_millis(),
                    self.counters.timeouts,
                    if self.counters.timeouts == 1 { "" } else { "s" }
                );
                self.warn_later(format!("{}; the search was {progress}", self.reason));
                self.current = None;
            }
        }
    }

    /// Logs what the rate limit of warnings still holds back (call it at the end).
    pub fn flush_log(&mut self) {
        self.reject_log.flush_all();
        self.loss_log.flush_all();
        self.stale_log.flush_all();
        self.flush_plan_log();
    }
}

/// A planner incarnation: the clock, the process id and a counter hashed together (two
/// sessions of one process differ too); never 0.
pub fn new_incarnation() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static SESSIONS: AtomicU64 = AtomicU64::new(0);
    let mut bytes = Vec::with_capacity(24);
    bytes.extend_from_slice(&crate::sim::now_ns().to_le_bytes());
    bytes.extend_from_slice(&u64::from(std::process::id()).to_le_bytes());
    bytes.extend_from_slice(&SESSIONS.fetch_add(1, Ordering::Relaxed).to_le_bytes());
    crate::fingerprint::fnv1a64(&bytes).max(1)
}

mod execution;
mod journaling;
mod plan_log;
mod wire;

#[cfg(test)]
mod tests;
