//! The plan's execution as control reports it: feedback on its actions, and the watchdog
//! of an action that never ends.

use std::time::Instant;

use spatula_core::model::ObjectId;

use super::{Output, Session};
use crate::FeedbackKind;

impl Session {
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

    pub(super) fn feedback(&mut self, plan_id: u64, action: u32, kind: FeedbackKind) {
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
}
