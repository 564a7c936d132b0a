//! The session's messages: the plan it publishes and its status.

use spatula_core::plan::Plan;

use super::{Outputs, Session};
use crate::geometry::rect_centre_in_robot;
use crate::{Name, PlanMessage, PlannedAction, PlannerState, PlannerStatus, Pose};

impl Session {
    /// Writes plan `id`, `p`, into `msg` (all zeros): in the loaned sample of the planner's
    /// port, or a box ([`Outputs::plan`]).
    pub(super) fn write_message(&mut self, id: u64, p: &Plan, msg: &mut PlanMessage) {
        msg.head(self.fingerprint, id, self.last_obs_seq);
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
    }

    /// Appends the status as it is now.
    pub fn status(&mut self, out: &mut impl Outputs) {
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
        s.next_action = self.current.as_ref().map_or(0, |c| c.next_action() as u32);
        s.last_latency_us = self.counters.last_latency_us;
        s.last_planning_us = self.counters.last_planning_us;
        s.observations = self.counters.observations;
        s.replans = self.counters.replans;
        s.plans_kept = self.counters.plans_kept;
        s.rejected = self.counters.rejected;
        s.incarnation = self.incarnation;
        s.dropped = self.counters.dropped;
        s.out_of_order = self.counters.out_of_order;
        s.stale = self.counters.stale;
        s.clock_skew_us = self.clock_skew_us();
        s.control = self.control as u32;
        s.recorder_dropped = self
            .recorder
            .as_ref()
            .map_or(0, |r| u32::try_from(r.dropped()).unwrap_or(u32::MAX));
        s.set_latency(self.counters.latency.summary());
        s.set_reason(&self.reason);
        out.status(&s);
    }
}
