//! A control simulator: it executes the latest plan's actions one after the other in simulated
//! time (each lasts its scheduled duration times a tick), and reports each start and end as
//! [`ActionFeedback`]. It can be told to fail one action once, to exercise replanning.

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use spatula_core::model::Program;

use super::{action_text, now_ns};
use crate::fingerprint::fingerprint;
use crate::services::{config_with_prefix, node, Transport};
use crate::{ActionFeedback, FeedbackKind, Inbox, IpcError, Outbox, PlanMessage};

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
        }
    }
}

struct Running {
    plan_id: u64,
    index: usize,
    ends: Instant,
    fails: bool,
    text: String,
}

/// Runs the simulator; returns how many actions it completed.
pub fn run_control(program: &Program, cfg: &ControlConfig) -> Result<u64, IpcError> {
    let iox = config_with_prefix(&cfg.prefix)?;
    let node = node("spatula_control", &iox)?;
    let plans = Inbox::<PlanMessage>::open(&node, &cfg.robot)?;
    let out = Outbox::<ActionFeedback>::open(&node, &cfg.robot)?;
    let fp = fingerprint(program);
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let step = (cfg.tick / 4).max(Duration::from_millis(1));
    let _tick = waitset.attach_interval(step).map_err(IpcError::waitset)?;
    let _plan_guard = waitset
        .attach_notification(plans.listener())
        .map_err(IpcError::waitset)?;
    let started = Instant::now();
    let mut plan: Option<PlanMessage> = None;
    let mut next = 0usize;
    let mut running: Option<Running> = None;
    let mut failed_once = false;
    let mut completed = 0u64;
    let mut failure = None;
    waitset
        .wait_and_process(|_id| {
            // Every wake, not only on a plan event: a plan latched before we joined arrives
            // without one.
            {
                let r = plans.drain_checked(fp, |m| {
                    if let Ok(m) = m {
                        if plan.as_ref().is_none_or(|p| p.plan_id != m.plan_id) {
                            if cfg.verbose {
                                println!(
                                    "[control] plan {} received: {} actions",
                                    m.plan_id, m.n_actions
                                );
                            }
                            plan = Some(*m);
                            next = 0;
                        }
                    }
                });
                failure = r.err().or(failure.take());
            }
            {
                let now = Instant::now();
                if let Some(r) = running.as_ref().filter(|r| now >= r.ends) {
                    let kind = if r.fails {
                        FeedbackKind::Failed
                    } else {
                        FeedbackKind::Succeeded
                    };
                    let t = now.duration_since(started).as_millis() as i64;
                    let fb = ActionFeedback::new(fp, r.plan_id, r.index as u32, kind, t, now_ns());
                    if cfg.verbose {
                        println!(
                            "[control] {} {}",
                            if r.fails { "FAILED" } else { "done   " },
                            r.text
                        );
                    }
                    if let Err(e) = out.send(&fb) {
                        failure = Some(e);
                    }
                    if r.fails {
                        // Wait for the plan that takes the failure into account.
                        next = usize::MAX;
                    } else {
                        completed += 1;
                    }
                    running = None;
                }
                if running.is_none() {
                    if let Some(p) = plan.as_ref() {
                        if let Some(a) = p.actions().get(next) {
                            let text = action_text(a);
                            let fails =
                                !failed_once && cfg.fail_once.as_deref() == Some(text.as_str());
                            failed_once |= fails;
                            let ticks = (a.scheduled[1] - a.scheduled[0]).max(1) as u32;
                            let t = now.duration_since(started).as_millis() as i64;
                            let fb = ActionFeedback::new(
                                fp,
                                p.plan_id,
                                next as u32,
                                FeedbackKind::Started,
                                t,
                                now_ns(),
                            );
                            if cfg.verbose {
                                println!("[control] start   {text}");
                            }
                            if let Err(e) = out.send(&fb) {
                                failure = Some(e);
                            }
                            running = Some(Running {
                                plan_id: p.plan_id,
                                index: next,
                                ends: now + cfg.tick * ticks,
                                fails,
                                text,
                            });
                            next += 1;
                        }
                    }
                }
            }
            let timed_out = cfg.run_for.is_some_and(|d| started.elapsed() >= d);
            if failure.is_some() || timed_out {
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        })
        .map_err(IpcError::waitset)?;
    match failure {
        Some(e) => Err(e),
        None => Ok(completed),
    }
}
