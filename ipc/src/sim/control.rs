//! A control simulator: it executes the latest plan's actions one after the other in simulated
//! time (each lasts its scheduled duration times a tick), and reports each start and end as
//! [`ActionFeedback`]. It can be told to fail one action once, to exercise replanning.

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use spatula_core::model::Program;

use super::{action_text, now_ns};
use crate::fingerprint::fingerprint;
use crate::services::{config_with_prefix, node, with_waitset, Transport};
use crate::{ActionFeedback, FeedbackKind, Inbox, IpcError, Outbox, PlanMessage, PlannerStatus};

mod word;
use word::{journaled, MAX_ENDS};

/// How the simulated robot behaves.
#[derive(Clone, Debug)]
pub struct ControlConfig {
    /// Robot name.
    pub robot: String,
    /// iceoryx2 prefix.
    pub prefix: String,
    /// Wall time of one plan tick.
    pub tick: Duration,
    /// Fail, once, the first action whose text (`pick(fork1, table1)`) is this.
    pub fail_once: Option<String>,
    /// Stop after this long (`None`: until SIGINT/SIGTERM).
    pub run_for: Option<Duration>,
    /// Print each action as it starts and ends.
    pub verbose: bool,
    /// The simulated robot's record ([`crate::sim::record`]): every action completed is
    /// appended, before its end is reported.
    pub record: Option<std::path::PathBuf>,
}

impl ControlConfig {
    /// Defaults: 20 ms per tick, no failure.
    pub fn new(robot: &str, prefix: &str) -> ControlConfig {
        ControlConfig {
            robot: robot.into(),
            prefix: prefix.into(),
            tick: Duration::from_millis(20),
            fail_once: None,
            run_for: None,
            verbose: true,
            record: None,
        }
    }
}

struct Running {
    incarnation: u64,
    plan_id: u64,
    index: usize,
    ends: Instant,
    fails: bool,
    text: String,
    step: crate::serve::journal::Step,
}

/// Runs the simulator; returns how many actions it completed.
pub fn run_control(program: &Program, cfg: &ControlConfig) -> Result<u64, IpcError> {
    let iox = config_with_prefix(&cfg.prefix)?;
    let r = control(program, cfg, &iox);
    // The last process of the prefix to leave leaves nothing in /dev/shm.
    crate::peers::tidy_shm(&iox, &cfg.prefix);
    r
}

/// [`run_control`] under the iceoryx2 configuration `iox`, until its node is dropped.
fn control(
    program: &Program,
    cfg: &ControlConfig,
    iox: &iceoryx2::config::Config,
) -> Result<u64, IpcError> {
    let iox = iox.clone();
    let node = node(
        &crate::peers::node_name(crate::peers::Role::Control, &cfg.robot),
        &iox,
    )?;
    let plans = Inbox::<PlanMessage>::open(&node, &cfg.robot)?;
    // The planner's status says which actions of its plan are done: a restarted control
    // resumes at the first one that is not.
    let statuses = Inbox::<PlannerStatus>::open(&node, &cfg.robot)?;
    let out = Outbox::<ActionFeedback>::open(&node, &cfg.robot)?;
    let fp = fingerprint(program);
    with_waitset(&[plans.listener(), statuses.listener()], |waitset| {
        drive(cfg, fp, &iox, &out, &plans, &statuses, waitset)
    })
}

/// The simulator's loop, woken through `waitset` by plans and statuses.
fn drive(
    cfg: &ControlConfig,
    fp: u64,
    iox: &iceoryx2::config::Config,
    out: &Outbox<ActionFeedback>,
    plans: &Inbox<PlanMessage>,
    statuses: &Inbox<PlannerStatus>,
    waitset: &WaitSet<Transport>,
) -> Result<u64, IpcError> {
    let started = Instant::now();
    let stop_at = cfg.run_for.map(|d| started + d);
    let record = match &cfg.record {
        Some(path) => Some(super::record::Record::open(path)?),
        None => None,
    };
    if let (Some(r), true) = (&record, cfg.verbose) {
        tracing::info!("record: {} action(s) done before", r.steps().len());
    }
    let mut sim = Sim {
        cfg,
        fp,
        iox,
        out,
        started,
        orphaned: false,
        plan: None,
        next: 0,
        running: None,
        failed_once: false,
        completed: 0,
        done_through: None,
        seq: 0,
        planner_pids: Vec::new(),
        ends: Vec::new(),
        last_end: None,
        told: 0,
        record,
    };
    // Woken by a plan (the planner also wakes us with the latched one when we join), or when
    // the running action ends; otherwise asleep. SIGINT/SIGTERM end the wait.
    loop {
        let wake = [sim.running.as_ref().map(|r| r.ends), stop_at]
            .into_iter()
            .flatten()
            .min();
        let result = match wake {
            Some(t) => waitset.wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                t.saturating_duration_since(Instant::now()),
            ),
            None => waitset.wait_and_process_once(|_| CallbackProgression::Continue),
        }
        .map_err(IpcError::waitset)?;
        if matches!(
            result,
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
        ) {
            break;
        }
        let mut told = None;
        statuses.drain_checked(fp, |s| {
            if let Ok(s) = s {
                if let Err(e) = sim.status(s) {
                    told.get_or_insert(e);
                }
            }
        })?;
        if let Some(e) = told {
            return Err(e);
        }
        plans.drain_checked(fp, |m| {
            if let Ok(m) = m {
                sim.offer(m);
            }
        })?;
        sim.step(Instant::now())?;
        if stop_at.is_some_and(|t| Instant::now() >= t) {
            break;
        }
    }
    Ok(sim.completed)
}

/// The simulated robot's state between wake-ups.
struct Sim<'a> {
    cfg: &'a ControlConfig,
    fp: u64,
    iox: &'a iceoryx2::config::Config,
    /// The plan's planner is gone: no action of it is started; the next plan is waited for.
    orphaned: bool,
    out: &'a Outbox<ActionFeedback>,
    started: Instant,
    plan: Option<PlanMessage>,
    next: usize,
    running: Option<Running>,
    failed_once: bool,
    completed: u64,
    /// From the planner's latest status: its incarnation and plan, and the first action of
    /// that plan not done yet.
    done_through: Option<(u64, u64, usize)>,
    /// The sequence number of the last feedback sent.
    seq: u64,
    /// The planner processes alive when the plan came: its planner is among them. A plan is
    /// followed only while one of them lives (a planner started meanwhile did not make it).
    planner_pids: Vec<u32>,
    /// The ends of actions (oldest first) that no status has shown in their planner's
    /// journal yet: told again to a planner that (re)joins, which may have taken over a
    /// journal written before them.
    ends: Vec<ActionFeedback>,
    /// The last end sent: told a new planner when nothing else is (a planner that took over
    /// a journal waits for control's word before its first plan).
    last_end: Option<ActionFeedback>,
    /// The planner incarnation last told of them.
    told: u64,
    /// The simulated robot's record, if kept.
    record: Option<super::record::Record>,
}

impl Sim<'_> {
    /// The next feedback sequence number.
    fn next_seq(&mut self) -> u64 {
        self.seq = self.seq.wrapping_add(1);
        self.seq
    }

    /// Takes a plan in, if it is a new one.
    fn offer(&mut self, m: &PlanMessage) {
        let same = |p: &PlanMessage| p.plan_id == m.plan_id && p.incarnation == m.incarnation;
        if !self.plan.as_ref().is_some_and(same) {
            if self.cfg.verbose {
                tracing::info!("plan {} received: {} actions", m.plan_id, m.n_actions);
            }
            self.plan = Some(*m);
            self.next = 0;
            self.planner_pids =
                crate::peers::look(self.iox, crate::peers::Role::Planner, &self.cfg.robot)
                    .map(|seen| seen.alive)
                    .unwrap_or_default();
            self.resume();
        }
    }

    /// Takes the planner's status in. A planner not told yet what control did (a planner
    /// that started since, maybe taking over the journal of the one that made the plan) is
    /// told: control knows what it did.
    fn status(&mut self, s: &PlannerStatus) -> Result<(), IpcError> {
        self.done_through = Some((s.incarnation, s.plan_id, s.next_action as usize));
        // A status goes out once the journal is written (but the `Planning` ones, sent while
        // a search runs): the ends it counts done are in it.
        if s.state != crate::PlannerState::Planning as u32 {
            self.ends.retain(|e| !journaled(e, s));
        }
        self.resume();
        self.tell(s)
    }

    /// With nothing running, skips the actions of the plan the planner has seen done (after a
    /// restart: the plan is latched, and so is what was done of it).
    fn resume(&mut self) {
        let (Some(p), Some((incarnation, plan_id, next)), None) =
            (&self.plan, self.done_through, &self.running)
        else {
            return;
        };
        let same = p.incarnation == incarnation && p.plan_id == plan_id;
        if same && next > self.next && self.next != usize::MAX {
            if self.cfg.verbose {
                tracing::info!(
                    "plan {plan_id}: actions before {next} done already, resuming there"
                );
            }
            self.next = next;
        }
    }

    /// Ends the running action if its time has come, then starts the next one.
    fn step(&mut self, now: Instant) -> Result<(), IpcError> {
        let t = now.duration_since(self.started).as_millis() as i64;
        if let Some(r) = self.running.take_if(|r| now >= r.ends) {
            let kind = if r.fails {
                FeedbackKind::Failed
            } else {
                FeedbackKind::Succeeded
            };
            let fb = ActionFeedback::new(
                self.fp,
                r.incarnation,
                r.plan_id,
                r.index as u32,
                kind,
                t,
                now_ns(),
            )
            .with_seq(self.next_seq());
            // In the record before the end is told: perception, woken by it, shows it done.
            if let (Some(rec), false) = (self.record.as_mut(), r.fails) {
                rec.push(r.step.clone())?;
            }
            // Logged once sent: a line in the log means the planner has the feedback coming
            // (a test that kills control on seeing it relies on that).
            self.out.send(&fb)?;
            if self.ends.len() >= MAX_ENDS {
                self.ends.remove(0);
            }
            self.ends.push(fb);
            self.last_end = Some(fb);
            if self.cfg.verbose {
                println!(
                    "[control] {} {}",
                    if r.fails { "FAILED" } else { "done   " },
                    r.text
                );
            }
            let replaced = self
                .plan
                .as_ref()
                .is_some_and(|p| (p.incarnation, p.plan_id) != (r.incarnation, r.plan_id));
            if r.fails || replaced {
                // Wait for the plan that takes the end into account (a plan that came while
                // the action ran was made without its effects: the planner makes another).
                if replaced && self.cfg.verbose {
                    tracing::info!("a plan came while it ran: waiting for the next one");
                }
                self.next = usize::MAX;
            }
            if !r.fails {
                self.completed += 1;
            }
        }
        if self.running.is_some() {
            return Ok(());
        }
        let Some(p) = self.plan.as_ref() else {
            return Ok(());
        };
        // Only once the planner's status names the plan: it says which actions are done (the
        // plan may reach a restarted control a moment before the status does).
        // And only once it counts the actions before this one done: control never runs ahead
        // of what the planner knows (and has journaled), whoever dies meanwhile.
        if !self.done_through.is_some_and(|(inc, id, next)| {
            inc == p.incarnation && id == p.plan_id && next >= self.next
        }) {
            return Ok(());
        }
        let Some(a) = p.actions().get(self.next) else {
            return Ok(());
        };
        // A plan whose planner died is not followed further: the planner that comes next knows
        // better (what was done, what changed meanwhile) and sends its own.
        let planner = crate::peers::look(self.iox, crate::peers::Role::Planner, &self.cfg.robot);
        let made_by = &self.planner_pids;
        if planner.is_ok_and(|seen| {
            seen.alive.is_empty()
                || (!made_by.is_empty() && !made_by.iter().any(|p| seen.alive.contains(p)))
        }) {
            if !std::mem::replace(&mut self.orphaned, true) && self.cfg.verbose {
                tracing::info!(
                    "plan {}: its planner is gone; waiting for the next plan",
                    p.plan_id
                );
            }
            return Ok(());
        }
        self.orphaned = false;
        let text = action_text(a);
        let fails = !self.failed_once && self.cfg.fail_once.as_deref() == Some(text.as_str());
        self.failed_once |= fails;
        let ticks = (a.scheduled[1] - a.scheduled[0]).max(1) as u32;
        let fb = ActionFeedback::new(
            self.fp,
            p.incarnation,
            p.plan_id,
            self.next as u32,
            FeedbackKind::Started,
            t,
            now_ns(),
        )
        .with_seq(self.seq.wrapping_add(1));
        self.seq = fb.seq;
        self.out.send(&fb)?;
        if self.cfg.verbose {
            println!("[control] start   {text}");
        }
        self.running = Some(Running {
            incarnation: p.incarnation,
            plan_id: p.plan_id,
            index: self.next,
            ends: now + self.cfg.tick * ticks,
            fails,
            text,
            step: super::record::step_of(a),
        });
        self.next += 1;
        Ok(())
    }
}
