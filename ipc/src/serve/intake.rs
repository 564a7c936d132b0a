//! The planner's inputs as they arrive: each sample's sequence number followed first (what the
//! buffers lost is counted whatever the messages' faults, [`super::sequence`]), then the sample
//! checked and converted ([`Reader`]), in the order taken.

use std::time::Instant;

use super::inputs::Reader;
use super::sequence::{SeqTracker, Step};
use super::session::Input;
use super::stages::mono_ns;
use crate::joined::Joined;
use crate::{ActionFeedback, GoalRequest, Inbox, IpcError, Observation, Topic};

/// The planner's inputs: the three topics it subscribes to, and the joiners' event.
pub struct Inboxes {
    /// Perception's observations.
    pub observations: Inbox<Observation>,
    /// Clients' goals.
    pub goals: Inbox<GoalRequest>,
    /// Control's feedback.
    pub feedback: Inbox<ActionFeedback>,
    /// "A subscriber to the plans or the status joined".
    pub joined: Joined,
}

/// Which inboxes to take from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Which {
    /// The observations.
    pub observations: bool,
    /// The goals.
    pub goals: bool,
    /// The feedback.
    pub feedback: bool,
}

/// Turns samples into [`Input`]s.
pub struct Intake<'p> {
    reader: Reader<'p>,
    seqs: SeqTracker,
    /// Until the first drain of the observations after start (perception's history, maybe
    /// nothing): then [`Input::HistoryDone`] follows it.
    awaiting_history: bool,
}

impl<'p> Intake<'p> {
    /// Takes inputs for `reader`'s domain; `awaiting_history` when perception was running at
    /// start.
    pub fn new(reader: Reader<'p>, awaiting_history: bool) -> Intake<'p> {
        Intake {
            reader,
            seqs: SeqTracker::new(),
            awaiting_history,
        }
    }

    /// Which inboxes have samples waiting (a look at shared memory: no system call).
    ///
    /// # Errors
    /// [`IpcError::Connection`].
    pub fn waiting(inboxes: &Inboxes) -> Result<Which, IpcError> {
        Ok(Which {
            observations: inboxes.observations.has_samples()?,
            goals: inboxes.goals.has_samples()?,
            feedback: inboxes.feedback.has_samples()?,
        })
    }

    /// Appends to `batch` every sample waiting in the inboxes `which` names, as inputs.
    ///
    /// # Errors
    /// [`IpcError`] from a port; what was taken before it is in `batch`.
    pub fn take(
        &mut self,
        inboxes: &Inboxes,
        which: Which,
        batch: &mut Vec<Input>,
    ) -> Result<(), IpcError> {
        let now = Instant::now();
        let now_ns = mono_ns();
        let Intake {
            reader,
            seqs,
            awaiting_history,
        } = self;
        let mut follow = |batch: &mut Vec<Input>, topic: Topic, publisher: u128, seq: u64| {
            let step = seqs.step(topic, publisher, seq);
            if !matches!(step, Step::First | Step::Next) {
                batch.push(Input::Sequence {
                    topic,
                    publisher,
                    seq,
                    step,
                });
            }
        };
        if which.observations {
            inboxes.observations.drain_from(|from, m| {
                follow(batch, Topic::Observation, from, m.seq);
                let mut input = reader.observation(m, now);
                if let Input::Observation(s) = &mut input {
                    s.trace.seq = s.seq;
                    s.trace.received_ns = now_ns;
                    s.trace.validated_ns = mono_ns();
                }
                batch.push(input);
            })?;
            if std::mem::take(awaiting_history) {
                batch.push(Input::HistoryDone);
            }
        }
        if which.goals {
            inboxes.goals.drain_from(|from, m| {
                follow(batch, Topic::Goal, from, m.seq);
                batch.push(reader.goal(m, now));
            })?;
        }
        if which.feedback {
            inboxes.feedback.drain_from(|from, m| {
                follow(batch, Topic::Feedback, from, m.seq);
                batch.push(reader.feedback(m));
            })?;
        }
        Ok(())
    }
}
