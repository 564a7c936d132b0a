//! The planning side of `spatula serve`, free of any transport: inputs in, messages out.
//!
//! A [`Session`] holds the world model, the plan being executed and the counters. It takes a
//! batch of [`Input`]s (a burst of observations of one support counts once: the latest), updates
//! the world, and replans only when the plan no longer fits: a goal came or went, an action
//! failed, or what is seen differs from what is expected by more than the tolerance. While an
//! action runs, replanning waits for its end, so a new plan always starts from a settled world.

use std::fmt::Write as _;
use std::time::Instant;

use spatula_core::model::{GroundAtom, ObjectId, Program};
use spatula_core::plan::reasoners::domain::Domain;
use spatula_core::plan::{plan_in, Options, Outcome, Plan, Report};
use spatula_core::world::{Rect, Seen, World};

use crate::geometry::rect_centre_in_robot;
use crate::limits::MAX_GOALS;
use crate::{FeedbackKind, Name, PlanMessage, PlannedAction, PlannerState, PlannerStatus, Pose};

/// What one support looked like, already checked and converted to the domain's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Sighting {
    /// The observation's sequence number.
    pub seq: u64,
    /// When it was captured (ns since the Unix epoch, the sender's clock).
    pub capture_ns: u64,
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
        /// The plan it belongs to.
        plan_id: u64,
        /// The action's index in that plan.
        action: u32,
        /// Started, succeeded or failed.
        kind: FeedbackKind,
        /// When control sent it (ns since the Unix epoch).
        stamp_ns: u64,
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
        /// What it shows: [`Step::Gap`](super::sequence::Step::Gap) or
        /// [`Step::Back`](super::sequence::Step::Back) (the others are not sent).
        step: super::sequence::Step,
    },
}

/// What the session publishes.
#[derive(Clone, Debug)]
pub enum Output {
    /// A new plan.
    Plan(Box<PlanMessage>),
    /// The status after a batch.
    Status(Box<PlannerStatus>),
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
    /// An action reported started and not ended after this long is taken as failed (control
    /// may have died mid-action), so replanning is not held up for ever.
    pub action_timeout: std::time::Duration,
}

impl Default for SessionConfig {
    fn default() -> Self {
        SessionConfig {
            units_per_metre: 100.0,
            tolerance: 1,
            planning_timeout: Some(std::time::Duration::from_secs(5)),
            confirmations: 2,
            action_timeout: std::time::Duration::from_secs(60),
        }
    }
}

struct Current {
    id: u64,
    plan: Plan,
    done: Vec<bool>,
    running: Option<usize>,
    /// When the running action started (for the watchdog).
    running_since: Option<Instant>,
}

/// Something to log once the plans are out.
enum PlanLog {
    /// A line as it is.
    Line(String),
    /// Observation `seq` of `support` differed from what was expected: each object that
    /// differs, where it was expected and where it was seen.
    Observed {
        seq: u64,
        support: ObjectId,
        differs: Vec<(ObjectId, Option<Rect>, Option<Rect>)>,
    },
    /// Plan `id` (found among the current and earlier plans when logged): how many actions it
    /// had, how long it took, the search's effort.
    Plan {
        id: u64,
        actions: usize,
        planning_us: u64,
        stats: spatula_core::plan::Stats,
    },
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
    /// Planning runs that ran out of time.
    pub timeouts: u64,
    /// Planning runs cancelled (a newer input made them moot, or the process was ending).
    pub cancelled: u64,
    /// Messages lost in transport: the gaps in the publishers' sequence numbers.
    pub dropped: u64,
    /// Sequence numbers that went back or repeated (a publisher restarted, or a reorder).
    pub out_of_order: u64,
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
    next_plan_id: u64,
    /// Drawn at start, carried by every plan: tells this planner's plans from those of an
    /// earlier process whose ids were the same.
    incarnation: u64,
    dirty: Option<Instant>,
    /// Counts every change of the world or the goals: a planning run made from an older
    /// generation is moot.
    generation: u64,
    plans_made: u64,
    last_obs_seq: u64,
    status_seq: u64,
    state: PlannerState,
    reason: String,
    support_poses: Vec<(ObjectId, Pose)>,
    /// When the last action ended: an observation captured before it shows the world before
    /// that action and says nothing new.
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
    /// The way of the first observation that made the plan unfit, while a plan is due.
    trace: Option<super::stages::Trace>,
    /// The way of the observation behind the last plan made, with the plan's id.
    last_trace: Option<(u64, super::stages::Trace)>,
    /// What to log about the plans made, once they are out ([`flush_plan_log`](Self::flush_plan_log)).
    plan_log: Vec<PlanLog>,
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
            next_plan_id: 1,
            incarnation,
            // A plan is due at start, goals or not: adhering to the layout knowledge is a reason
            // to act by itself (`spatula plan` repairs a table that breaks it), and a problem
            // with nothing to do plans to the empty plan.
            dirty: Some(Instant::now()),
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
            trace: None,
            last_trace: None,
            plan_log: Vec::new(),
            counters: Counters::default(),
            spare_problem: None,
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

    /// Takes an action that ran past the action timeout as failed; call it now and then (the
    /// planner does, when the running action's time is up). Plans then if a plan
    /// is due.
    pub fn watchdog(&mut self, out: &mut Vec<Output>) {
        if self.expire() {
            self.plan_now(out);
            self.status(out);
        }
    }

    /// When the running action will have run past the action timeout, if one runs.
    pub fn watchdog_due(&self) -> Option<Instant> {
        self.current
            .iter()
            .chain(&self.earlier)
            .filter_map(|c| c.running_since)
            .min()
            .map(|t| t + self.config.action_timeout)
    }

    /// Takes an action that ran past the action timeout as failed; true if one did (a plan is
    /// due then).
    pub fn expire(&mut self) -> bool {
        let limit = self.config.action_timeout;
        let mut expired = None;
        for c in self.current.iter_mut().chain(self.earlier.iter_mut()) {
            if let (Some(i), Some(t)) = (c.running, c.running_since) {
                if t.elapsed() >= limit {
                    c.running = None;
                    c.running_since = None;
                    expired = c
                        .plan
                        .actions
                        .get(i)
                        .map(|a| format!("{}({})", a.name, a.args.join(", ")));
                }
            }
        }
        let Some(a) = expired else { return false };
        self.reason = format!(
            "action {a} started {} s ago and never ended: taken as failed",
            limit.as_secs()
        );
        tracing::warn!("{}; replanning", self.reason);
        self.unfit(Instant::now());
        true
    }

    /// Plans if a plan is due (at start: the problem's goals).
    pub fn start(&mut self, out: &mut Vec<Output>) {
        self.handle(Vec::new(), out);
    }

    /// Takes a batch of inputs, plans once if a plan is due then (in this thread, to the end),
    /// and appends what to publish. The planner process does the same in steps, so that a run
    /// can be cancelled: [`apply`](Self::apply), [`take_run`](Self::take_run),
    /// [`finish`](Self::finish).
    pub fn handle(&mut self, inputs: Vec<Input>, out: &mut Vec<Output>) {
        self.apply(inputs);
        self.plan_now(out);
        self.status(out);
    }

    /// Plans while a plan is due, in this thread.
    fn plan_now(&mut self, out: &mut Vec<Output>) {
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
        self.reject_log.flush(Instant::now());
        self.loss_log.flush(Instant::now());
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
                        observed = true;
                        changed |= self.observe(s);
                    }
                }
                Input::Goal { id, atom, received } => {
                    let refused = self.counters.rejected;
                    if self.goal(id, atom) {
                        self.unfit(received);
                    }
                    if self.counters.rejected == refused {
                        self.counters.goals += 1;
                    }
                }
                Input::Feedback {
                    plan_id,
                    action,
                    kind,
                    stamp_ns,
                } => {
                    if kind != FeedbackKind::Started {
                        self.settled_ns = self.settled_ns.max(stamp_ns);
                    }
                    let refused = self.counters.rejected;
                    self.feedback(plan_id, action, kind);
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
        self.resuming = true;
        self.apply(inputs);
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
        self.reject_log.reject(&reason, Instant::now());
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
            Step::First | Step::Next => return,
        };
        let reason = format!("{}: {what}", topic.suffix());
        self.loss_log.reject(&reason, Instant::now());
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
        let running = self
            .current
            .iter()
            .chain(&self.earlier)
            .any(|c| c.running.is_some());
        let since = self.dirty.filter(|_| !running)?;
        self.dirty = None;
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
                started: Instant::now(),
                trace: self.trace.take(),
            },
        })
    }

    /// Takes back the problem of a run that is over, to be written over for the next
    /// ([`World::refill_problem`]) instead of made afresh.
    pub fn give_back(&mut self, problem: Program) {
        self.spare_problem = Some(problem);
    }

    /// A status while the run `ticket` is under way: state `Planning`, and how long it has
    /// taken so far as the planning time.
    pub fn planning_status(&mut self, ticket: &Ticket, out: &mut Vec<Output>) {
        self.state = PlannerState::Planning;
        self.counters.last_planning_us = ticket.started.elapsed().as_micros() as u64;
        self.status(out);
    }

    /// Takes in one observation; true if it makes the plan unfit.
    fn observe(&mut self, s: Sighting) -> bool {
        if s.capture_ns < self.settled_ns {
            return false; // taken before the last action ended: the world has moved on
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
        let running = self
            .current
            .as_ref()
            .and_then(|c| c.running.map(|i| &c.plan.actions[i]));
        let explained = |obj: ObjectId| {
            running.is_some_and(|a| {
                a.objects.first() == Some(&obj) && a.objects.get(1) == Some(&s.support)
            })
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
        if self
            .world
            .observe(support, s.seen, self.config.tolerance)
            .is_err()
        {
            return false;
        }
        if self.trace.is_none() && self.dirty.is_none() {
            self.trace = Some(s.trace);
        }
        self.unfit(s.received);
        true
    }

    fn feedback(&mut self, plan_id: u64, action: u32, kind: FeedbackKind) {
        // Feedback must name a plan this planner issued (the current one, or one replaced
        // recently whose running action control may still report on) and one of its actions;
        // anything else is refused and changes nothing.
        let is_current = self.current.as_ref().is_some_and(|c| c.id == plan_id);
        let known = self
            .current
            .iter()
            .chain(&self.earlier)
            .find(|c| c.id == plan_id);
        let fault = match known {
            None => Some(format!(
                "feedback for plan {plan_id}: not issued by this planner (current plan: {})",
                self.current.as_ref().map_or(0, |c| c.id)
            )),
            Some(c) if action as usize >= c.plan.actions.len() => Some(format!(
                "feedback for action {action} of plan {plan_id}, which has {} actions",
                c.plan.actions.len()
            )),
            Some(c) if c.done[action as usize] => Some(format!(
                "feedback {kind:?} for action {action} of plan {plan_id}, done already"
            )),
            Some(_) => None,
        };
        if let Some(reason) = fault {
            self.reject(reason);
            return;
        }
        let cur = if is_current {
            self.current.as_mut()
        } else {
            // An action of a replaced plan, started just before its replacement came out: its
            // effects count, and the plan made without them is redone once it ends.
            if kind != FeedbackKind::Started {
                self.unfit(Instant::now());
            }
            self.earlier.iter_mut().find(|c| c.id == plan_id)
        };
        let Some(cur) = cur else { return };
        let i = action as usize;
        let Some(a) = cur.plan.actions.get(i) else {
            return;
        };
        match kind {
            FeedbackKind::Started => {
                cur.running = Some(i);
                cur.running_since = Some(Instant::now());
            }
            FeedbackKind::Succeeded => {
                cur.running = None;
                cur.done[i] = true;
                let program = self.world.program();
                let placed: Vec<(ObjectId, ObjectId, [i64; 4])> = a
                    .puts
                    .iter()
                    .filter_map(|p| {
                        Some((
                            program.object(&p.object)?,
                            program.object(&p.support)?,
                            p.rect,
                        ))
                    })
                    .collect();
                let (op, objects) = (a.op, a.objects.clone());
                tracing::info!("done: {}({})", a.name, a.args.join(", "));
                let all_done = cur.done.iter().all(|d| *d);
                self.world.action_succeeded(op, &objects, &placed);
                self.generation += 1;
                if is_current && all_done && !self.world.goals_hold() {
                    self.unfit(Instant::now());
                }
            }
            FeedbackKind::Failed => {
                cur.running = None;
                self.reason = format!("action {}({}) failed", a.name, a.args.join(", "));
                tracing::warn!("{}: replanning", self.reason);
                self.unfit(Instant::now());
            }
        }
    }

    /// Takes the answer of the run `ticket` back. A run that was `cancelled`, or whose world
    /// changed while it ran, is dropped and due again; a plan is published; a time-out is
    /// logged and counted.
    pub fn finish(
        &mut self,
        ticket: Ticket,
        report: Report,
        cancelled: bool,
        out: &mut Vec<Output>,
    ) {
        let took = ticket.started.elapsed();
        self.counters.last_planning_us = took.as_micros() as u64;
        if cancelled || self.moot(&ticket) {
            self.counters.cancelled += 1;
            tracing::info!(
                "planning run cancelled after {} µs: {}",
                took.as_micros(),
                if self.moot(&ticket) {
                    "newer inputs made it moot; planning again"
                } else {
                    "the process is ending"
                }
            );
            let since = self.dirty.map_or(ticket.since, |d| d.min(ticket.since));
            self.dirty = Some(since);
            self.trace = ticket.trace.or(self.trace);
            return;
        }
        let since = ticket.since;
        self.counters.last_latency_us = since.elapsed().as_micros() as u64;
        match report.outcome {
            Outcome::Plan(p) => {
                let id = self.next_plan_id;
                self.next_plan_id += 1;
                if self.plans_made > 0 {
                    self.counters.replans += 1;
                }
                self.plans_made += 1;
                self.state = if p.actions.is_empty() {
                    PlannerState::Done
                } else {
                    PlannerState::Executing
                };
                out.push(Output::Plan(self.message(id, &p)));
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
                        self.earlier.remove(0);
                    }
                }
                // A plan longer than a message carries is executed in slices: the actions sent
                // now, then a new plan from the world they leave.
                let mut p = p;
                p.actions.truncate(crate::limits::MAX_ACTIONS);
                self.current = Some(Current {
                    id,
                    done: vec![false; p.actions.len()],
                    plan: p,
                    running: None,
                    running_since: None,
                });
            }
            Outcome::Infeasible { reason } => {
                tracing::warn!("no plan: {reason}");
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
                tracing::warn!("{}; the search was {progress}", self.reason);
                self.current = None;
            }
        }
    }

    fn message(&mut self, id: u64, p: &Plan) -> Box<PlanMessage> {
        let mut msg = PlanMessage::boxed(self.fingerprint, id, self.last_obs_seq);
        msg.incarnation = self.incarnation;
        if p.actions.len() > crate::limits::MAX_ACTIONS {
            self.reason = format!(
                "plan {id} has {} actions; the message carries the first {}",
                p.actions.len(),
                crate::limits::MAX_ACTIONS
            );
        }
        let program = self.world.program();
        for a in p.actions.iter().take(crate::limits::MAX_ACTIONS) {
            let name = |s: &str| Name::new(s).unwrap_or(Name::EMPTY);
            let mut args = [Name::EMPTY; crate::limits::MAX_ARGS];
            for (slot, s) in args.iter_mut().zip(&a.args) {
                *slot = name(s);
            }
            let Ok(mut action) = PlannedAction::new(
                name(&a.name),
                &args[..a.args.len().min(crate::limits::MAX_ARGS)],
                [a.start.0, a.start.1],
                [a.end.0, a.end.1],
                [a.at.0, a.at.1],
            ) else {
                continue;
            };
            if let Some(pl) = &a.puts {
                let support = program.object(&pl.support);
                let pose = support
                    .and_then(|s| self.support_poses.iter().find(|(k, _)| *k == s))
                    .map_or(Pose::IDENTITY, |(_, p)| *p);
                let target = rect_centre_in_robot(pl.rect, &pose, self.config.units_per_metre);
                action = action.with_placement(name(&pl.support), pl.rect, target);
            }
            let _ = msg.push(action);
        }
        msg
    }

    /// The way of the observation behind the last plan made, with the plan's id, once: the
    /// planner adds the time of publication and logs it ([`Trace::line`]).
    ///
    /// [`Trace::line`]: super::stages::Trace::line
    pub fn take_trace(&mut self) -> Option<(u64, super::stages::Trace)> {
        self.last_trace.take()
    }

    /// Logs what the plans made since the last call came from (the observations that showed a
    /// change), and the plans (each and its actions): the planner calls it once they
    /// are published, so that logging never delays a plan.
    pub fn flush_plan_log(&mut self) {
        if self.plan_log.is_empty() {
            return;
        }
        if !tracing::enabled!(tracing::Level::INFO) {
            self.plan_log.clear(); // nobody reads it: make none of it
            return;
        }
        // One event, one string: one write for the lot.
        let text = self.plan_log_text();
        if !text.is_empty() {
            tracing::info!("{text}");
        }
    }

    /// The lines [`flush_plan_log`](Self::flush_plan_log) logs, made now (the log emptied).
    fn plan_log_text(&mut self) -> String {
        let mut text = String::new();
        fn line(text: &mut String, args: std::fmt::Arguments<'_>) {
            if !text.is_empty() {
                text.push('\n');
            }
            let _ = text.write_fmt(args);
        }
        for entry in std::mem::take(&mut self.plan_log) {
            match entry {
                PlanLog::Line(l) => line(&mut text, format_args!("{l}")),
                PlanLog::Observed {
                    seq,
                    support,
                    differs,
                } => {
                    let objects = &self.world.program().objects;
                    line(
                        &mut text,
                        format_args!("observation #{seq} of {}: ", objects[support.ix()].name),
                    );
                    for (k, (o, was, now)) in differs.into_iter().enumerate() {
                        let name = &objects[o.ix()].name;
                        let sep = if k == 0 { "" } else { "; " };
                        let _ = match (was, now) {
                            (Some(w), Some(n)) => {
                                write!(text, "{sep}{name} expected at {w:?}, seen at {n:?}")
                            }
                            (None, Some(n)) => {
                                write!(text, "{sep}{name} seen at {n:?}, not expected")
                            }
                            _ => write!(text, "{sep}{name} expected, not seen"),
                        };
                    }
                }
                PlanLog::Plan {
                    id,
                    actions,
                    planning_us,
                    stats,
                } => {
                    let Some(c) = self
                        .current
                        .iter()
                        .chain(&self.earlier)
                        .find(|c| c.id == id)
                    else {
                        continue;
                    };
                    let moved: Vec<&str> = c
                        .plan
                        .fluents
                        .iter()
                        .filter(|f| {
                            f.origin == spatula_core::plan::net::network::Origin::Replacement
                        })
                        .filter_map(|f| f.args.first().map(String::as_str))
                        .collect();
                    line(
                        &mut text,
                        format_args!(
                            "plan {id}: {actions} actions in {planning_us} µs ({} search nodes; {})",
                            stats.nodes, stats.settled
                        ),
                    );
                    if !moved.is_empty() {
                        let _ = write!(
                            text,
                            "; re-places {} to adhere to the layout knowledge",
                            moved.join(", ")
                        );
                    }
                    for (k, a) in c.plan.actions.iter().enumerate() {
                        line(
                            &mut text,
                            format_args!(
                                "  a{:<2} [{:>3}, {:>3}] {}({})",
                                k + 1,
                                a.at.0,
                                a.at.1,
                                a.name,
                                a.args.join(", ")
                            ),
                        );
                    }
                }
            }
        }
        text
    }

    /// Adds a line to what [`flush_plan_log`](Self::flush_plan_log) logs next.
    pub fn log_later(&mut self, line: String) {
        self.plan_log.push(PlanLog::Line(line));
    }

    /// Logs what the rate limit of warnings still holds back (call it at the end).
    pub fn flush_log(&mut self) {
        self.reject_log.flush_all();
        self.loss_log.flush_all();
    }

    /// Appends the status as it is now.
    pub fn status(&mut self, out: &mut Vec<Output>) {
        if self.state == PlannerState::Executing {
            let finished = self
                .current
                .as_ref()
                .is_some_and(|c| c.done.iter().all(|d| *d));
            if finished && self.world.goals_hold() {
                self.state = PlannerState::Done;
            }
        }
        self.status_seq += 1;
        let mut s = PlannerStatus::new(self.fingerprint, self.status_seq, self.state);
        s.plan_id = self.current.as_ref().map_or(0, |c| c.id);
        s.next_action = self.current.as_ref().map_or(0, |c| {
            c.done.iter().position(|d| !d).unwrap_or(c.done.len()) as u32
        });
        s.last_latency_us = self.counters.last_latency_us;
        s.last_planning_us = self.counters.last_planning_us;
        s.observations = self.counters.observations;
        s.replans = self.counters.replans;
        s.plans_kept = self.counters.plans_kept;
        s.rejected = self.counters.rejected;
        s.incarnation = self.incarnation;
        s.dropped = self.counters.dropped;
        s.out_of_order = self.counters.out_of_order;
        s.set_reason(&self.reason);
        out.push(Output::Status(Box::new(s)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_core::lang::{read, Source};

    fn exp1() -> Program {
        let files = [
            ("g5.spl", include_str!("../../../examples/domains/g5.spl")),
            (
                "layout-right.spl",
                include_str!("../../../examples/domains/layout-right.spl"),
            ),
            (
                "exp1.spl",
                include_str!("../../../examples/domains/exp1.spl"),
            ),
        ];
        let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
        read(&sources).unwrap()
    }

    fn plans(out: &[Output]) -> Vec<&PlanMessage> {
        out.iter()
            .filter_map(|o| match o {
                Output::Plan(p) => Some(p.as_ref()),
                Output::Status(_) => None,
            })
            .collect()
    }

    fn last_status(out: &[Output]) -> PlannerStatus {
        out.iter()
            .rev()
            .find_map(|o| match o {
                Output::Status(s) => Some(**s),
                Output::Plan(_) => None,
            })
            .expect("every batch ends with a status")
    }

    fn table(p: &Program, fork_x: i64) -> Input {
        let (fork, knife, table1) = (
            p.object("fork1").unwrap(),
            p.object("knife1").unwrap(),
            p.object("table1").unwrap(),
        );
        Input::Observation(Sighting {
            seq: 1,
            capture_ns: u64::MAX / 2,
            received: Instant::now(),
            support: table1,
            seen: vec![
                Seen {
                    object: fork,
                    rect: [fork_x, fork_x + 4, 10, 26],
                },
                Seen {
                    object: knife,
                    rect: [32, 36, 10, 26],
                },
            ],
            support_in_robot: Pose::IDENTITY,
            trace: Default::default(),
        })
    }

    fn started() -> (Program, Session, Vec<Output>) {
        let p = exp1();
        let mut s = Session::new(&p, 42, SessionConfig::default());
        let mut out = Vec::new();
        s.start(&mut out);
        (p, s, out)
    }

    #[test]
    fn the_first_plan_comes_out_at_start() {
        let (_, s, out) = started();
        let ps = plans(&out);
        assert_eq!(ps.len(), 1);
        assert_eq!(ps[0].plan_id, 1);
        assert_eq!(ps[0].n_actions, 7);
        assert_eq!(ps[0].fingerprint, 42);
        assert_eq!(s.state(), PlannerState::Executing);
        let place = ps[0]
            .actions()
            .iter()
            .find(|a| a.has_placement == 1)
            .expect("a place on the table");
        assert_eq!(place.support.as_str().unwrap(), "table1");
        // Only an action that puts something down on a bounded support says where: the picks
        // (from the table too) and the place on the tray do not.
        for a in ps[0].actions() {
            let name = a.name.as_str().unwrap_or_default();
            let on_table = a.args().get(1).and_then(|s| s.as_str().ok()) == Some("table1");
            assert_eq!(
                a.has_placement == 1,
                name == "place" && on_table,
                "{name}: has_placement {}",
                a.has_placement
            );
        }
    }

    #[test]
    fn observations_that_agree_keep_the_plan_and_a_confirmed_move_replans() {
        let (p, mut s, _) = started();
        let mut out = Vec::new();
        s.handle(vec![table(&p, 24), table(&p, 24)], &mut out);
        assert!(plans(&out).is_empty());
        assert_eq!(last_status(&out).plans_kept, 1);
        assert_eq!(
            last_status(&out).observations,
            2,
            "a burst counts every observation"
        );
        out.clear();
        s.handle(vec![table(&p, 14)], &mut out);
        assert!(plans(&out).is_empty(), "one observation is not enough");
        s.handle(vec![table(&p, 14)], &mut out);
        let ps = plans(&out);
        assert_eq!(ps.len(), 1, "the second confirms the move");
        assert_eq!(ps[0].plan_id, 2);
        assert_eq!(last_status(&out).replans, 1);
    }

    #[test]
    fn a_failed_action_replans_and_a_running_action_defers_replanning() {
        let (_, mut s, _) = started();
        let mut out = Vec::new();
        let fb = |action, kind| Input::Feedback {
            plan_id: 1,
            action,
            kind,
            stamp_ns: 1,
        };
        s.handle(vec![fb(0, FeedbackKind::Started)], &mut out);
        s.handle(
            vec![Input::Goal {
                id: 9,
                atom: None,
                received: Instant::now(),
            }],
            &mut out,
        );
        assert!(plans(&out).is_empty());
        s.handle(
            vec![fb(0, FeedbackKind::Succeeded), fb(1, FeedbackKind::Started)],
            &mut out,
        );
        assert!(
            plans(&out).is_empty(),
            "withdrawing an unknown goal changes nothing"
        );
        s.handle(vec![fb(1, FeedbackKind::Failed)], &mut out);
        let ps = plans(&out);
        assert_eq!(ps.len(), 1);
        assert_eq!(
            ps[0].n_actions, 6,
            "the cup is on the tray already: six actions are left"
        );
        assert!(last_status(&out)
            .last_reason
            .as_str()
            .unwrap()
            .contains("failed"));
    }

    #[test]
    fn the_log_says_what_an_observation_showed_once_the_plan_is_out() {
        let (p, mut s, _) = started();
        let _ = s.plan_log_text();
        // Seen twice (confirmed): the fork 8 units left of where it was put.
        s.apply(vec![table(&p, 2)]);
        s.apply(vec![table(&p, 2)]);
        let text = s.plan_log_text();
        assert!(
            text.starts_with("observation #1 of table1: fork1 expected at ["),
            "{text}"
        );
        assert!(text.contains(", seen at [2, 6, 10, 26]"), "{text}");
        assert!(s.plan_log_text().is_empty(), "said once");
    }

    #[test]
    fn an_observation_older_than_the_last_action_is_ignored() {
        let (p, mut s, _) = started();
        let mut out = Vec::new();
        s.handle(
            vec![Input::Feedback {
                plan_id: 1,
                action: 0,
                kind: FeedbackKind::Started,
                stamp_ns: 10,
            }],
            &mut out,
        );
        s.handle(
            vec![Input::Feedback {
                plan_id: 1,
                action: 0,
                kind: FeedbackKind::Succeeded,
                stamp_ns: u64::MAX,
            }],
            &mut out,
        );
        out.clear();
        s.handle(vec![table(&p, 0), table(&p, 0)], &mut out);
        s.handle(vec![table(&p, 0)], &mut out);
        assert!(plans(&out).is_empty());
    }

    #[test]
    fn a_rejected_message_is_counted_and_reported() {
        let (_, mut s, _) = started();
        let mut out = Vec::new();
        s.handle(
            vec![Input::Rejected {
                reason: "observation #3: objects[0].pose is not finite".into(),
            }],
            &mut out,
        );
        let st = last_status(&out);
        assert_eq!(st.rejected, 1);
        assert!(st.last_reason.as_str().unwrap().contains("not finite"));
    }

    #[test]
    fn losses_and_numbers_that_go_back_are_counted_in_the_status() {
        use crate::serve::sequence::Step;
        let (_, mut s, _) = started();
        let mut out = Vec::new();
        let seqd = |step| Input::Sequence {
            topic: crate::Topic::Goal,
            publisher: 3,
            seq: 10,
            step,
        };
        s.handle(
            vec![
                seqd(Step::Gap { after: 2, lost: 7 }),
                seqd(Step::Back { after: 12 }),
                seqd(Step::Gap { after: 10, lost: 5 }),
            ],
            &mut out,
        );
        let st = last_status(&out);
        assert_eq!((st.dropped, st.out_of_order), (12, 1));
        assert_eq!((st.rejected, st.replans), (0, 0), "nothing else changes");
        assert!(plans(&out).is_empty());
    }

    #[test]
    fn the_history_taken_in_at_start_is_believed_at_once() {
        let p = exp1();
        let (fork, table1) = (p.object("fork1").unwrap(), p.object("table1").unwrap());
        let fork_at = |s: &Session| {
            s.world()
                .on_support(table1)
                .iter()
                .find(|x| x.object == fork)
                .map(|x| x.rect)
        };
        let mut s = Session::new(&p, 42, SessionConfig::default());
        s.resume(vec![table(&p, 14)]);
        assert_eq!(
            fork_at(&s),
            Some([14, 18, 10, 26]),
            "one observation is enough"
        );
        let mut out = Vec::new();
        s.start(&mut out);
        let ps = plans(&out);
        assert_eq!(ps.len(), 1);
        assert_eq!(ps[0].observation_seq, 1, "the first plan is made from it");
        // Afterwards, a change needs confirming again.
        out.clear();
        s.handle(vec![table(&p, 2)], &mut out);
        assert!(plans(&out).is_empty());
        assert_eq!(fork_at(&s), Some([14, 18, 10, 26]));
    }

    #[test]
    fn executing_every_action_ends_done() {
        let (_, mut s, out) = started();
        let n = plans(&out)[0].n_actions;
        let mut out = Vec::new();
        for i in 0..n {
            s.handle(
                vec![Input::Feedback {
                    plan_id: 1,
                    action: i,
                    kind: FeedbackKind::Started,
                    stamp_ns: 1,
                }],
                &mut out,
            );
            s.handle(
                vec![Input::Feedback {
                    plan_id: 1,
                    action: i,
                    kind: FeedbackKind::Succeeded,
                    stamp_ns: 2,
                }],
                &mut out,
            );
        }
        assert_eq!(s.state(), PlannerState::Done);
        assert!(plans(&out).is_empty(), "no replan along the way");
    }

    #[test]
    fn an_action_that_never_ends_is_taken_as_failed_by_the_watchdog() {
        let p = exp1();
        let config = SessionConfig {
            action_timeout: std::time::Duration::ZERO,
            ..SessionConfig::default()
        };
        let mut s = Session::new(&p, 42, config);
        let mut out = Vec::new();
        s.start(&mut out);
        out.clear();
        s.handle(
            vec![Input::Feedback {
                plan_id: 1,
                action: 0,
                kind: FeedbackKind::Started,
                stamp_ns: 1,
            }],
            &mut out,
        );
        assert!(plans(&out).is_empty());
        s.watchdog(&mut out);
        assert_eq!(plans(&out).len(), 1, "replanned without the lost action");
        assert!(last_status(&out)
            .last_reason
            .as_str()
            .unwrap()
            .contains("never ended"));
    }

    #[test]
    fn feedback_for_a_plan_never_issued_is_refused_and_changes_nothing() {
        let (_, mut s, _) = started();
        let mut out = Vec::new();
        for plan_id in [0, 999] {
            s.handle(
                vec![Input::Feedback {
                    plan_id,
                    action: 0,
                    kind: FeedbackKind::Failed,
                    stamp_ns: 1,
                }],
                &mut out,
            );
        }
        assert!(plans(&out).is_empty());
        let st = last_status(&out);
        assert_eq!((st.rejected, st.replans), (2, 0));
        assert!(st.last_reason.as_str().unwrap().contains("plan 999"));
    }

    #[test]
    fn an_identical_goal_is_a_no_op_and_goals_past_the_maximum_are_refused() {
        let (p, mut s, _) = started();
        let atom = spatula_core::world::atom(&p, "on", &["cup1", "table1"]).unwrap();
        let goal = |id| Input::Goal {
            id,
            atom: Some(atom.clone()),
            received: Instant::now(),
        };
        let mut out = Vec::new();
        s.handle(vec![goal(0)], &mut out);
        assert!(plans(&out).is_empty(), "the problem's goal again");
        let held = s.world().goals().len() as u64;
        let burst: Vec<Input> = (1..=MAX_GOALS as u64 + 3).map(goal).collect();
        s.handle(burst, &mut out);
        assert_eq!(s.world().goals().len(), MAX_GOALS);
        assert_eq!(last_status(&out).rejected, held + 3);
    }
}
