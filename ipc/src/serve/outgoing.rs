//! What the planning thread publishes, held until it may go out: a plan is written straight
//! into a sample loaned from the plan port (no message is made elsewhere and copied in), the
//! statuses are kept in a buffer reused from batch to batch; [`Outgoing::publish`] sends them
//! once the journal holds what they say.

use super::session::Outputs;
use super::stages::mono_ns;
use crate::record::{Recorder, What};
use crate::services::Loan;
use crate::{IpcError, Outbox, PlanMessage, PlannerStatus};

/// The planner's outputs.
pub(super) struct Ports {
    /// The plans.
    pub plans: Outbox<PlanMessage>,
    /// The status.
    pub status: Outbox<PlannerStatus>,
    /// Where what is published is recorded, if it is.
    pub recorder: Option<Recorder>,
}

impl Ports {
    /// Hands the latched plan and status to subscribers that joined since they were sent.
    pub fn hand_history(&self) -> Result<(), IpcError> {
        self.plans.hand_history()?;
        self.status.hand_history()
    }
}

/// The session's outputs on their way to [`Ports`] ([`Outputs`]).
pub(super) struct Outgoing<'p> {
    ports: &'p Ports,
    /// The plan, written in its loaned sample, not sent yet.
    plan: Option<Loan<PlanMessage>>,
    /// A sample loaned for the next plan while nothing waited ([`Outgoing::prepare`]), cleared
    /// already: the plan is written in it on its way, without the loan's work.
    spare: Option<Loan<PlanMessage>>,
    /// The statuses, in order.
    statuses: Vec<PlannerStatus>,
    /// A loan that failed, for the next [`publish`](Outgoing::publish) to return.
    failure: Option<IpcError>,
}

impl<'p> Outgoing<'p> {
    /// Nothing to publish yet, on `ports`.
    pub fn new(ports: &'p Ports) -> Outgoing<'p> {
        Outgoing {
            ports,
            plan: None,
            spare: None,
            statuses: Vec::new(),
            failure: None,
        }
    }

    /// Sends what waits, the plan first; returns when the plan was in its subscribers'
    /// buffers ([`mono_ns`], before they are woken), if there was one. A plan is recorded
    /// from its sample (the only copy of it), and only when the run is recorded.
    ///
    /// # Errors
    /// A loan that failed meanwhile, or [`IpcError`] from the ports.
    pub fn publish(&mut self) -> Result<Option<u64>, IpcError> {
        if let Some(e) = self.failure.take() {
            self.plan = None;
            self.statuses.clear();
            return Err(e);
        }
        let recorder = self.ports.recorder.as_ref();
        let mut published = None;
        if let Some(plan) = self.plan.take() {
            let copy = recorder.map(|_| {
                let mut copy: Box<PlanMessage> = bytemuck::zeroed_box();
                *copy = *plan.payload();
                copy
            });
            plan.send()?;
            published = Some(mono_ns());
            self.ports.plans.notify()?;
            if let (Some(r), Some(copy)) = (recorder, copy) {
                r.record(crate::sim::now_ns(), What::Plan(copy));
            }
        }
        for s in self.statuses.drain(..) {
            self.ports.status.send(&s)?;
            if let Some(r) = recorder {
                r.record(crate::sim::now_ns(), What::Status(Box::new(s)));
            }
        }
        Ok(published)
    }
}

impl Outgoing<'_> {
    /// Loans the sample the next plan will be written in, and clears it, now that nothing
    /// waits (the planner is about to wait for inputs): that work is then off the plan's way.
    /// A loan refused here is asked again for the plan, whose own failure is then reported.
    pub fn prepare(&mut self) {
        if self.spare.is_none() && self.plan.is_none() {
            self.spare = self.ports.plans.loan(PlanMessage::clear).ok();
        }
    }
}

impl Outputs for Outgoing<'_> {
    fn plan(&mut self, write: impl FnOnce(&mut PlanMessage)) {
        let loaned = match self.spare.take() {
            Some(loan) => Ok(loan),
            None => self.ports.plans.loan(PlanMessage::clear),
        };
        match loaned {
            Ok(mut loan) => {
                write(loan.payload_mut());
                self.plan = Some(loan);
            }
            Err(e) => drop(self.failure.get_or_insert(e)),
        }
    }

    fn status(&mut self, status: &PlannerStatus) {
        self.statuses.push(*status);
    }
}
