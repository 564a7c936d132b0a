//! The plan's execution as control reports it: feedback on its actions, and the watchdog
//! of an action that never ends.

use std::time::{Duration, Instant};

use spatula_core::model::ObjectId;

use super::{Output, Session};
use crate::{FeedbackKind, PlannerState};

/// `name(arg, ...)` of a planned action.
pub(super) fn action_text(a: &spatula_core::plan::output::extract::PlanAction) -> String {
    format!("{}({})", a.name, a.args.join(", "))
}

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

    /// Until when the first plan waits for control's word, if it does (after taking over a
    /// journal with plans).
    pub fn control_word_due(&self) -> Option<Instant> {
        self.awaiting_control
    }

    /// When the running action will have run past its watchdog, if one runs.
    pub fn watchdog_due(&self) -> Option<Instant> {
        self.current
            .iter()
            .chain(&self.earlier)
            .filter_map(|c| Some(c.running_since? + self.action_bound(c, c.running?)))
            .min()
    }

    /// How long action `i` of `c` may run before it is taken as failed: twice its scheduled
    /// duration plus a second when the wall time of a plan tick is known, never more than the
    /// cap ([`SessionConfig::action_timeout`](super::SessionConfig::action_timeout)).
    fn action_bound(&self, c: &super::Current, i: usize) -> Duration {
        let cap = self.config.action_timeout;
        let (Some(tick), Some(a)) = (self.config.tick, c.plan.actions.get(i)) else {
            return cap;
        };
        let units = u32::try_from((a.at.1 - a.at.0).max(1)).unwrap_or(u32::MAX);
        tick.saturating_mul(units)
            .saturating_mul(2)
            .saturating_add(Duration::from_secs(1))
            .min(cap)
    }

    /// Takes an action that ran past its watchdog as failed; true if one did (a plan is due
    /// then).
    pub fn expire(&mut self) -> bool {
        let now = self.clock.now();
        let mut expired = None;
        let bounds: Vec<Option<Duration>> = self
            .current
            .iter()
            .chain(&self.earlier)
            .map(|c| c.running.map(|i| self.action_bound(c, i)))
            .collect();
        for (c, bound) in self
            .current
            .iter_mut()
            .chain(self.earlier.iter_mut())
            .zip(bounds)
        {
            if let (Some(i), Some(t), Some(limit)) = (c.running, c.running_since, bound) {
                if now.duration_since(t) >= limit {
                    self.journal_due = true;
                    c.running = None;
                    c.running_since = None;
                    expired = c.plan.actions.get(i).map(|a| (action_text(a), limit));
                }
            }
        }
        let Some((a, limit)) = expired else {
            return false;
        };
        self.note(crate::record::Event::Expire);
        self.reason = format!(
            "action {a} started {:.1} s ago and never ended: taken as failed",
            limit.as_secs_f64()
        );
        tracing::warn!("{}; replanning", self.reason);
        self.unfit(now);
        true
    }

    /// Whether the planner should look at control's node now and then: while a plan is
    /// executed by a control seen before, or while control is gone (to see it come back). At
    /// other times the planner sleeps; a control that joins wakes it through the plans'
    /// subscribers joining.
    pub fn wants_peer_looks(&self) -> bool {
        use crate::PeerState;
        if self.awaiting_control.is_some() {
            return true;
        }
        let running = self
            .current
            .iter()
            .chain(&self.earlier)
            .any(|c| c.running.is_some());
        match self.control {
            PeerState::Unseen => false,
            PeerState::Gone => true,
            PeerState::Alive => running || self.state == PlannerState::Executing,
        }
    }

    /// Control's process was found alive (`true`) or gone (`false`) by the planner's look at
    /// the nodes; true when that changes what the planner knows (a status is due, and a plan
    /// may be). Gone, the action
    /// it was running is taken as not done (what it did is unknown; its effects never
    /// counted) and a plan is made again from the world as it is; the status leaves
    /// `Executing` and says that control is gone. Goals still come and go, and the plans made
    /// meanwhile wait, latched, for the next control, which resumes the plan.
    pub fn control_seen(&mut self, alive: bool) -> bool {
        use crate::PeerState;
        self.note(crate::record::Event::Control { alive });
        // No control: nobody to wait for.
        let waited = !alive && self.awaiting_control.take().is_some();
        let now = if alive {
            PeerState::Alive
        } else if self.control == PeerState::Unseen {
            return waited; // never seen: nothing to say, but the first plan may go
        } else {
            PeerState::Gone
        };
        if now == self.control {
            return false;
        }
        let back = self.control == PeerState::Gone;
        self.control = now;
        if alive {
            if back {
                self.reason = "control is back: it resumes the plan".into();
                tracing::info!("{}", self.reason);
            }
            let unfinished = self
                .current
                .as_ref()
                .is_some_and(|c| c.next_action() < c.done.len());
            if self.state == PlannerState::Idle && unfinished {
                self.state = PlannerState::Executing;
            }
        } else {
            let mut running = None;
            self.journal_due = true;
            for c in self.current.iter_mut().chain(self.earlier.iter_mut()) {
                if let Some(i) = c.running.take() {
                    c.running_since = None;
                    running = c.plan.actions.get(i).map(action_text);
                }
            }
            self.reason = match &running {
                Some(a) => format!(
                    "control is gone (its process ended) while running {a}: taken as not done"
                ),
                None => "control is gone (its process ended)".to_string(),
            };
            tracing::warn!("{}", self.reason);
            if running.is_some() {
                self.unfit(self.clock.now());
            }
            if self.state == PlannerState::Executing {
                self.state = PlannerState::Idle;
            }
        }
        true
    }

    pub(super) fn feedback(
        &mut self,
        incarnation: u64,
        plan_id: u64,
        action: u32,
        kind: FeedbackKind,
    ) {
        // Feedback must name a plan this planner issued (the current one, or one replaced
        // recently whose running action control may still report on), or one of the plans
        // of the planner whose journal it took over, and one of its actions; anything else is
        // refused and changes nothing. Plans are told apart by incarnation and id.
        let ours = incarnation == self.incarnation;
        let is_current = self
            .current
            .as_ref()
            .is_some_and(|c| c.incarnation == incarnation && c.id == plan_id);
        let known = self
            .current
            .iter()
            .chain(&self.earlier)
            .find(|c| c.incarnation == incarnation && c.id == plan_id);
        // Control tells a (re)joining planner how the last action it ran ended; of a plan
        // taken over from the journal, that may be an action the journal has done already.
        if !ours && kind != FeedbackKind::Started {
            if let Some(c) = known.filter(|c| c.done.get(action as usize) == Some(&true)) {
                tracing::debug!(
                    "control's report: action {action} of plan {} of the planner before \
                     (incarnation {incarnation:#x}) ended; the journal has it done already",
                    c.id
                );
                return;
            }
        }
        let fault = match known {
            None if !ours => Some(format!(
                "feedback for plan {plan_id}: made by another planner (incarnation \
                 {incarnation:#x}; this one is {:#x})",
                self.incarnation
            )),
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
            Some(c) if c.next_action() < action as usize => Some(format!(
                "feedback {kind:?} for action {action} of plan {plan_id} out of plan order: \
                 action {} is not done",
                c.next_action()
            )),
            // Of a plan taken over from the journal, the start may have reached the planner
            // before: control's word on the end is taken.
            Some(c)
                if ours
                    && kind == FeedbackKind::Succeeded
                    && c.running != Some(action as usize) =>
            {
                Some(format!(
                    "feedback {kind:?} for action {action} of plan {plan_id}, which was not \
                     reported started"
                ))
            }
            Some(_) => None,
        };
        let unplaced = !ours && known.is_none() && kind == FeedbackKind::Succeeded;
        if let Some(reason) = fault {
            self.reject(reason);
            // Control did something this planner cannot place (an action of a plan of a
            // planner before it, without its journal, done): the plan out may have been made
            // without it, and control waits for the next one. What changed, perception will
            // tell. (A failed action is taken as not done: nothing to redo.)
            if unplaced {
                self.unfit(self.clock.now());
            }
            return;
        }
        self.journal_due = true;
        let cur = if is_current {
            self.current.as_mut()
        } else {
            // An action of a replaced plan, started just before its replacement came out: its
            // effects count, and the plan made without them is redone once it ends.
            if kind != FeedbackKind::Started {
                self.unfit(self.clock.now());
            }
            self.earlier
                .iter_mut()
                .find(|c| c.incarnation == incarnation && c.id == plan_id)
        };
        let Some(cur) = cur else { return };
        let i = action as usize;
        let Some(a) = cur.plan.actions.get(i) else {
            return;
        };
        match kind {
            FeedbackKind::Started => {
                cur.running = Some(i);
                cur.running_since = Some(self.clock.now());
            }
            FeedbackKind::Succeeded => {
                cur.running = None;
                cur.done[i] = true;
                let placed: Vec<(ObjectId, ObjectId, [i64; 4])> = a
                    .puts
                    .iter()
                    .filter_map(|p| self.world.placement(&p.object, &p.support, p.rect))
                    .collect();
                let (op, objects) = (a.op, a.objects.clone());
                tracing::info!("done: {}", action_text(a));
                self.done_steps.push(super::journaling::step_of(a));
                let all_done = cur.done.iter().all(|d| *d);
                self.world.action_succeeded(op, &objects, &placed);
                self.generation += 1;
                if is_current && all_done && !self.world.goals_hold() {
                    self.unfit(self.clock.now());
                }
            }
            FeedbackKind::Failed => {
                cur.running = None;
                self.reason = format!("action {} failed", action_text(a));
                tracing::warn!("{}: replanning", self.reason);
                self.unfit(self.clock.now());
            }
        }
    }
}
