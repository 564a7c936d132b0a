//! The planner's inputs as they arrive: each sample's sequence number followed first (what the
//! buffers lost is counted whatever the messages' faults, [`super::sequence`]), then the sample
//! checked and converted ([`Reader`]), in the order taken.

use std::sync::Arc;
use std::time::Instant;

use super::clock::Clock;
use super::inputs::Reader;
use super::sequence::{SeqTracker, Step};
use super::session::Input;
use super::stages::mono_ns;
use crate::joined::Joined;
use crate::record::{Received, Recorder, What};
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

/// One message as drained from an inbox (or read back from a recording).
#[derive(Clone, Copy, Debug)]
pub enum Sample<'m> {
    /// An observation.
    Observation(&'m Observation),
    /// A goal request.
    Goal(&'m GoalRequest),
    /// Action feedback.
    Feedback(&'m ActionFeedback),
}

impl Sample<'_> {
    /// The topic it came on.
    pub fn topic(&self) -> Topic {
        match self {
            Sample::Observation(_) => Topic::Observation,
            Sample::Goal(_) => Topic::Goal,
            Sample::Feedback(_) => Topic::Feedback,
        }
    }

    /// Its publisher's sequence number.
    pub fn seq(&self) -> u64 {
        match self {
            Sample::Observation(m) => m.seq,
            Sample::Goal(m) => m.seq,
            Sample::Feedback(m) => m.seq,
        }
    }

    /// A copy, to record.
    fn received(&self) -> Received {
        match self {
            Sample::Observation(m) => Received::Observation(Box::new(**m)),
            Sample::Goal(m) => Received::Goal(Box::new(**m)),
            Sample::Feedback(m) => Received::Feedback(**m),
        }
    }
}

/// When a drain happened.
#[derive(Clone, Copy, Debug)]
pub struct At {
    /// On the monotonic clock.
    pub now: Instant,
    /// ns since the Unix epoch (what the messages' stamps are checked against).
    pub wall_ns: u64,
    /// [`mono_ns`], for the stages' figures.
    pub mono_ns: u64,
}

/// Turns samples into [`Input`]s.
pub struct Intake<'p> {
    reader: Reader<'p>,
    seqs: SeqTracker,
    /// Until the first drain of the observations after start (perception's history, maybe
    /// nothing): then [`Input::HistoryDone`] follows it.
    awaiting_history: bool,
    clock: Arc<dyn Clock>,
    recorder: Option<Recorder>,
    /// The inboxes taken from since their events were last consumed
    /// ([`consume_events`](Self::consume_events)).
    events_due: Which,
}

impl<'p> Intake<'p> {
    /// Takes inputs for `reader`'s domain; `awaiting_history` when perception was running at
    /// start. The time comes from the system clock; nothing is recorded.
    pub fn new(reader: Reader<'p>, awaiting_history: bool) -> Intake<'p> {
        Intake {
            reader,
            seqs: SeqTracker::new(),
            awaiting_history,
            clock: super::clock::system(),
            recorder: None,
            events_due: Which::default(),
        }
    }

    /// The same, taking the time from `clock`.
    #[must_use]
    pub fn clocked(mut self, clock: Arc<dyn Clock>) -> Intake<'p> {
        self.clock = clock;
        self
    }

    /// The same, recording every sample it reads, with the verdict, to `recorder`.
    #[must_use]
    pub fn recording(mut self, recorder: Option<Recorder>) -> Intake<'p> {
        self.recorder = recorder;
        self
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

    /// Reads one sample of `publisher`, taken at `at`: its sequence number followed, then the
    /// message checked and converted, appended to `batch` (and recorded, with the verdict).
    pub fn read(&mut self, publisher: u128, sample: Sample<'_>, at: At, batch: &mut Vec<Input>) {
        self.follow(sample.topic(), publisher, sample.seq(), batch);
        let input = match sample {
            Sample::Observation(m) => {
                let mut input = self.reader.observation_at(m, at.now, at.wall_ns);
                if let Input::Observation(s) = &mut input {
                    s.trace.seq = s.seq;
                    s.trace.received_ns = at.mono_ns;
                    s.trace.validated_ns = mono_ns();
                }
                input
            }
            Sample::Goal(m) => self.reader.goal(m, at.now),
            Sample::Feedback(m) => self.reader.feedback_at(m, at.wall_ns),
        };
        if let Some(r) = &self.recorder {
            let refused = match &input {
                Input::Rejected { reason } => Some(reason.clone()),
                _ => None,
            };
            let message = sample.received();
            r.record(
                at.wall_ns,
                What::Input {
                    publisher,
                    message,
                    refused,
                },
            );
        }
        batch.push(input);
    }

    /// Takes a message on `topic` of `publisher`, numbered `seq`, as refused for `reason` (a
    /// replay of a message refused then): its sequence number followed, the refusal appended.
    pub fn refuse(
        &mut self,
        topic: Topic,
        publisher: u128,
        seq: u64,
        reason: String,
        batch: &mut Vec<Input>,
    ) {
        self.follow(topic, publisher, seq, batch);
        batch.push(Input::Rejected { reason });
    }

    /// Follows a sequence number: what it shows of losses or order is appended to `batch`.
    fn follow(&mut self, topic: Topic, publisher: u128, seq: u64, batch: &mut Vec<Input>) {
        let step = self.seqs.step(topic, publisher, seq);
        if !matches!(step, Step::First | Step::Next) {
            batch.push(Input::Sequence {
                topic,
                publisher,
                seq,
                step,
            });
        }
    }

    /// Appends to `batch` every sample waiting in the inboxes `which` names, as inputs. Their
    /// events are left for [`consume_events`](Self::consume_events), once what the samples
    /// bring is handled: the system calls of the events are not on the way of the plan (the
    /// caller consumes them soon: a listener's queue holds few).
    ///
    /// # Errors
    /// [`IpcError`] from a port; what was taken before it is in `batch`.
    pub fn take(
        &mut self,
        inboxes: &Inboxes,
        which: Which,
        batch: &mut Vec<Input>,
    ) -> Result<(), IpcError> {
        let at = At {
            now: self.clock.now(),
            wall_ns: self.clock.wall_ns(),
            mono_ns: mono_ns(),
        };
        self.events_due.observations |= which.observations;
        self.events_due.goals |= which.goals;
        self.events_due.feedback |= which.feedback;
        if which.observations {
            inboxes
                .observations
                .receive_from(|from, m| self.read(from, Sample::Observation(m), at, batch))?;
            if std::mem::take(&mut self.awaiting_history) {
                batch.push(Input::HistoryDone);
            }
        }
        if which.goals {
            inboxes
                .goals
                .receive_from(|from, m| self.read(from, Sample::Goal(m), at, batch))?;
        }
        if which.feedback {
            inboxes
                .feedback
                .receive_from(|from, m| self.read(from, Sample::Feedback(m), at, batch))?;
        }
        Ok(())
    }

    /// Consumes the events of the inboxes taken from since the last call: before blocking on
    /// them again, then looking for samples once more ([`waiting`](Self::waiting)): a sample
    /// whose event is consumed here is seen there, and one sent after has its event pending.
    ///
    /// # Errors
    /// [`IpcError::Wait`].
    pub fn consume_events(&mut self, inboxes: &Inboxes) -> Result<(), IpcError> {
        let due = std::mem::take(&mut self.events_due);
        if due.observations {
            inboxes.observations.consume_events()?;
        }
        if due.goals {
            inboxes.goals.consume_events()?;
        }
        if due.feedback {
            inboxes.feedback.consume_events()?;
        }
        Ok(())
    }
}
