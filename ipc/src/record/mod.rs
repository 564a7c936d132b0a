//! The flight recorder: every input the planner takes (accepted or refused, with the reason),
//! every plan and status it publishes and every step of its session, in an MCAP file
//! (`spatula serve --record RUN.mcap`), and the replay of such a file through the same session
//! code (`spatula replay`).
//!
//! The planning thread only copies each message into an [`Item`] and hands it to the writer
//! thread through a bounded channel ([`Recorder`]); what does not fit is dropped and counted,
//! never waited for. The writer thread ([`writer`]) turns the items into records ([`encode`]:
//! the JSON form of [`crate::json`] in an envelope) on one channel per topic ([`schema`]), with the domain files attached; a
//! recording is read back by [`read`] and replayed by [`replay`]. [`scene`] draws the tables for
//! Foxglove's 3D panel.

pub mod encode;
pub mod read;
pub mod replay;
pub mod scene;
pub mod schema;
pub mod writer;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use crossbeam_channel::{Receiver, Sender, TrySendError};

use crate::{ActionFeedback, GoalRequest, Observation, PlanMessage, PlannerStatus};

/// How many items the planning thread may be ahead of the writer thread before it drops them.
pub const QUEUE: usize = 4096;

/// A message the planner took in, as it came.
#[derive(Clone, Debug)]
pub enum Received {
    /// An observation.
    Observation(Box<Observation>),
    /// A goal request.
    Goal(Box<GoalRequest>),
    /// Action feedback.
    Feedback(ActionFeedback),
}

/// A step of the planner's session, recorded so that a replay takes the same steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// The inputs recorded since the last step were applied, as one batch.
    Apply,
    /// As [`Event::Apply`], for the history perception handed over at start (believed at once).
    Resume,
    /// A planning run started.
    Run,
    /// The run ended; `cancelled` when an input made it moot or the process was ending.
    Finish {
        /// Whether the run was cancelled.
        cancelled: bool,
    },
    /// The planner looked at control's node.
    Control {
        /// Whether control was seen alive.
        alive: bool,
    },
    /// A running action's watchdog ran out.
    Expire,
    /// The session took over a journal (`serve --state`): a replay cannot start from it.
    Restore,
}

/// What an [`Item`] records.
#[derive(Clone, Debug)]
pub enum What {
    /// A message taken in.
    Input {
        /// Its publisher (iceoryx2's port id).
        publisher: u128,
        /// The message.
        message: Received,
        /// Why it was refused, if it was.
        refused: Option<String>,
    },
    /// A plan published.
    Plan(Box<PlanMessage>),
    /// A status published.
    Status(Box<PlannerStatus>),
    /// A step of the session.
    Event(Event),
}

/// One record, numbered in the order the planning thread made them.
#[derive(Clone, Debug)]
pub struct Item {
    /// Its number: 0, 1, ... (a gap is a record dropped).
    pub record: u64,
    /// When, on the planner's clock (ns since the Unix epoch).
    pub t_ns: u64,
    /// What.
    pub what: What,
}

#[derive(Debug, Default)]
struct Counts {
    next: AtomicU64,
    dropped: AtomicU64,
}

/// The planning thread's end of the recorder: cheap to clone, never blocks.
#[derive(Clone, Debug)]
pub struct Recorder {
    tx: Sender<Item>,
    counts: Arc<Counts>,
}

impl Recorder {
    /// A recorder whose items come out of the receiver, at most `capacity` waiting.
    pub fn channel(capacity: usize) -> (Recorder, Receiver<Item>) {
        let (tx, rx) = crossbeam_channel::bounded(capacity);
        let recorder = Recorder {
            tx,
            counts: Arc::default(),
        };
        (recorder, rx)
    }

    /// Hands `what`, at `t_ns`, to the writer; counts it as dropped when the writer is behind.
    pub fn record(&self, t_ns: u64, what: What) {
        let record = self.counts.next.fetch_add(1, Ordering::Relaxed);
        match self.tx.try_send(Item { record, t_ns, what }) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.counts.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// How many records were dropped so far.
    pub fn dropped(&self) -> u64 {
        self.counts.dropped.load(Ordering::Relaxed)
    }

    /// The counts, for the writer (which must not hold a sender: the channel closes when the
    /// planner's last one is dropped).
    pub fn tally(&self) -> Tally {
        Tally(self.counts.clone())
    }
}

/// How many records were made and dropped, read by the writer.
#[derive(Clone, Debug)]
pub struct Tally(Arc<Counts>);

impl Tally {
    /// Records made so far.
    pub fn made(&self) -> u64 {
        self.0.next.load(Ordering::Relaxed)
    }

    /// Records dropped so far (the writer was behind).
    pub fn dropped(&self) -> u64 {
        self.0.dropped.load(Ordering::Relaxed)
    }
}
