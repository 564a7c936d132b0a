//! Control's word to a planner: which ends of actions a planner has journaled (from its
//! status), and what a planner that (re)joins is told of what control did since.

use super::{now_ns, Sim};
use crate::{ActionFeedback, FeedbackKind, IpcError, PlannerStatus};

/// The most action ends kept for a planner that may need telling.
pub(super) const MAX_ENDS: usize = 64;

/// Whether status `s` shows the end `e` in its planner's journal: an action of its plan before
/// the first not done, or of an earlier plan of it once an action of this one is done (control
/// ends an action before it starts one of another plan, and the planner takes feedback in
/// order).
pub(super) fn journaled(e: &ActionFeedback, s: &PlannerStatus) -> bool {
    e.incarnation == s.incarnation
        && ((e.plan_id == s.plan_id && e.action < s.next_action)
            || (e.plan_id < s.plan_id && s.next_action > 0))
}

impl Sim<'_> {
    /// Tells the planner of status `s`, once, how the actions of other planners' plans
    /// ended that no status showed journaled, and which one runs: in order, as control sent
    /// them, with fresh sequence numbers. A planner that took over the journal applies what
    /// it had not (the rest it has done already); one that has no journal cannot place them.
    pub(super) fn tell(&mut self, s: &PlannerStatus) -> Result<(), IpcError> {
        if self.told == s.incarnation {
            return Ok(());
        }
        let mut ends: Vec<ActionFeedback> = self
            .ends
            .iter()
            .filter(|e| e.incarnation != s.incarnation)
            .copied()
            .collect();
        let running = self
            .running
            .as_ref()
            .filter(|r| r.incarnation != s.incarnation)
            .map(|r| (r.incarnation, r.plan_id, r.index));
        if ends.is_empty() && running.is_none() {
            // All it did is journaled: the last end says so (the planner has it done).
            match self.last_end.filter(|e| e.incarnation != s.incarnation) {
                Some(e) => ends.push(e),
                None => return Ok(()),
            }
        }
        self.told = s.incarnation;
        let t = self.started.elapsed().as_millis() as i64;
        let started = running.map(|(incarnation, plan_id, index)| {
            ActionFeedback::new(
                self.fp,
                incarnation,
                plan_id,
                index as u32,
                FeedbackKind::Started,
                t,
                now_ns(),
            )
        });
        for end in ends.into_iter().chain(started) {
            let fb = end.with_seq(self.next_seq());
            self.out.send(&fb)?;
            if self.cfg.verbose {
                let how = match FeedbackKind::from_u32(end.kind) {
                    Ok(FeedbackKind::Failed) => "failed",
                    Ok(FeedbackKind::Started) => "runs",
                    _ => "succeeded",
                };
                tracing::info!(
                    "told planner {:#x}: action {} of plan {} (planner {:#x}) {how}",
                    s.incarnation,
                    end.action,
                    end.plan_id,
                    end.incarnation,
                );
            }
        }
        Ok(())
    }
}
