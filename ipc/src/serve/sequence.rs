//! Messages lost in transport, found from sequence numbers.
//!
//! A subscriber's buffer that is full overwrites its oldest sample (the topics use safe
//! overflow), so a publisher faster than the planner loses messages before the planner reads,
//! let alone validates, them. Every message the planner takes in (observations, goals, feedback)
//! carries its publisher's sequence number, one more per message; the publisher is iceoryx2's
//! own id of the sending port, from the sample's header (a restarted process has a new one).
//!
//! A [`SeqTracker`] keeps, per (topic, publisher), the last number seen:
//!
//! * the first message of a publisher (new, or forgotten, see [`MAX_PUBLISHERS`]) counts
//!   nothing: what it sent before the planner listened was never meant for it;
//! * the next number (wrapping from `u64::MAX` to 0) counts nothing;
//! * a jump forward by `k + 1` counts `k` lost;
//! * a jump forward by more than [`MAX_GAP`] (2^32) is a publisher that restarted its numbering
//!   elsewhere (or numbers wildly): counted out of order, never as that many losses;
//! * a number that repeats or goes back (by up to half the number space) is a restart of the
//!   publisher's numbering or a reorder: counted [out of order](SeqTracker::out_of_order), never
//!   as negative losses, and the publisher is followed from that number on. (After a lone late
//!   message, the next one on time counts the numbers in between once more as lost: iceoryx2
//!   delivers one publisher's samples in order, so this takes a publisher that misnumbers.)
//!
//! The numbers are the senders' word: a sender that numbers wrongly makes the counts wrong, never
//! the planner fail.

use crate::Topic;

/// Publishers followed at once (all topics together). Past it, the least recently seen is
/// forgotten: its next message counts as a first one, and what it lost meanwhile is not counted.
pub const MAX_PUBLISHERS: usize = 64;

/// What one message says about its publisher's numbering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// The first message of a publisher not followed yet: nothing to compare with.
    First,
    /// The number after the last one: nothing lost.
    Next,
    /// `lost` numbers were skipped: that many messages lost in transport.
    Gap {
        /// The last number seen before.
        after: u64,
        /// How many numbers were skipped.
        lost: u64,
    },
    /// The number repeated or went back: the publisher restarted its numbering, or messages
    /// came out of order.
    Back {
        /// The last number seen before.
        after: u64,
    },
    /// The number jumped forward by more than [`MAX_GAP`]: no transport loses that many; the
    /// publisher restarted with other numbers (counted as out of order, not as drops).
    Jump {
        /// The last number seen before.
        after: u64,
    },
}

/// The largest jump forward counted as messages lost (2^32): more is a publisher that
/// restarted its numbering elsewhere (a wild number), never billions of drops.
pub const MAX_GAP: u64 = 1 << 32;

#[derive(Clone, Copy, Debug)]
struct Entry {
    topic: Topic,
    publisher: u128,
    last: u64,
    /// When it was last seen, in [`SeqTracker::tick`]s.
    seen: u64,
}

/// The last sequence number of every publisher followed, and the totals (see the
/// [module docs](self)).
#[derive(Clone, Debug)]
pub struct SeqTracker {
    entries: Vec<Entry>,
    capacity: usize,
    /// Counts the messages seen: orders the entries by how recently they were seen.
    tick: u64,
    dropped: u64,
    out_of_order: u64,
    forgotten: u64,
}

impl Default for SeqTracker {
    fn default() -> Self {
        SeqTracker::with_capacity(MAX_PUBLISHERS)
    }
}

impl SeqTracker {
    /// A tracker of at most [`MAX_PUBLISHERS`] publishers.
    pub fn new() -> SeqTracker {
        SeqTracker::default()
    }

    /// A tracker of at most `capacity` publishers (at least one).
    pub fn with_capacity(capacity: usize) -> SeqTracker {
        let capacity = capacity.max(1);
        SeqTracker {
            entries: Vec::with_capacity(capacity),
            capacity,
            tick: 0,
            dropped: 0,
            out_of_order: 0,
            forgotten: 0,
        }
    }

    /// Takes in message number `seq` of `publisher` on `topic`; says what it shows and adds it
    /// to the totals.
    pub fn step(&mut self, topic: Topic, publisher: u128, seq: u64) -> Step {
        self.tick += 1;
        let tick = self.tick;
        let Some(e) = self
            .entries
            .iter_mut()
            .find(|e| e.publisher == publisher && e.topic == topic)
        else {
            if self.entries.len() >= self.capacity {
                if let Some(oldest) = (0..self.entries.len()).min_by_key(|&i| self.entries[i].seen)
                {
                    self.entries.swap_remove(oldest);
                    self.forgotten += 1;
                }
            }
            self.entries.push(Entry {
                topic,
                publisher,
                last: seq,
                seen: tick,
            });
            return Step::First;
        };
        let after = e.last;
        e.last = seq;
        e.seen = tick;
        let ahead = seq.wrapping_sub(after);
        if ahead == 1 {
            Step::Next
        } else if ahead == 0 || ahead > u64::MAX / 2 {
            self.out_of_order += 1;
            Step::Back { after }
        } else if ahead > MAX_GAP {
            self.out_of_order += 1;
            Step::Jump { after }
        } else {
            let lost = ahead - 1;
            self.dropped = self.dropped.saturating_add(lost);
            Step::Gap { after, lost }
        }
    }

    /// Messages lost in transport so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Numbers that repeated or went back so far.
    pub fn out_of_order(&self) -> u64 {
        self.out_of_order
    }

    /// Publishers forgotten so far to keep within the capacity.
    pub fn forgotten(&self) -> u64 {
        self.forgotten
    }

    /// Publishers followed now.
    pub fn publishers(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OBS: Topic = Topic::Observation;

    #[test]
    fn in_order_counts_nothing_and_a_gap_of_k_counts_k() {
        let mut t = SeqTracker::new();
        assert_eq!(t.step(OBS, 1, 10), Step::First);
        assert_eq!(t.step(OBS, 1, 11), Step::Next);
        assert_eq!(t.step(OBS, 1, 15), Step::Gap { after: 11, lost: 3 });
        assert_eq!(t.step(OBS, 1, 16), Step::Next);
        assert_eq!((t.dropped(), t.out_of_order()), (3, 0));
    }

    #[test]
    fn a_wild_jump_is_a_restart_not_drops() {
        let mut t = SeqTracker::new();
        t.step(OBS, 1, 5);
        assert_eq!(t.step(OBS, 1, 5 + (1 << 40)), Step::Jump { after: 5 });
        assert_eq!(
            t.step(OBS, 1, 6 + (1 << 40)),
            Step::Next,
            "followed from there"
        );
        assert_eq!(
            t.step(OBS, 1, 6 + (1 << 40) + MAX_GAP),
            Step::Gap {
                after: 6 + (1 << 40),
                lost: MAX_GAP - 1
            },
            "2^32 ahead is still a gap"
        );
        assert_eq!((t.dropped(), t.out_of_order()), (MAX_GAP - 1, 1));
    }

    #[test]
    fn a_first_message_counts_nothing_whatever_its_number() {
        let mut t = SeqTracker::new();
        assert_eq!(t.step(OBS, 1, 1_000_000), Step::First);
        assert_eq!(t.step(Topic::Goal, 1, 5), Step::First, "topics apart");
        assert_eq!(t.dropped(), 0);
    }

    #[test]
    fn numbers_wrap_without_loss() {
        let mut t = SeqTracker::new();
        t.step(OBS, 1, u64::MAX - 1);
        assert_eq!(t.step(OBS, 1, u64::MAX), Step::Next);
        assert_eq!(t.step(OBS, 1, 0), Step::Next);
        assert_eq!(
            t.step(OBS, 1, 3),
            Step::Gap { after: 0, lost: 2 },
            "a gap across the wrap"
        );
        t.step(OBS, 1, u64::MAX);
        assert_eq!(
            t.step(OBS, 1, 2),
            Step::Gap {
                after: u64::MAX,
                lost: 2
            }
        );
        assert_eq!((t.dropped(), t.out_of_order()), (4, 1));
    }

    #[test]
    fn a_restart_is_out_of_order_never_a_negative_loss_and_is_followed_from_there() {
        let mut t = SeqTracker::new();
        for seq in 1..=500 {
            t.step(OBS, 7, seq);
        }
        assert_eq!(t.step(OBS, 7, 1), Step::Back { after: 500 });
        assert_eq!(t.step(OBS, 7, 2), Step::Next, "followed from the new start");
        assert_eq!(t.step(OBS, 7, 4), Step::Gap { after: 2, lost: 1 });
        assert_eq!((t.dropped(), t.out_of_order()), (1, 1));
    }

    #[test]
    fn a_repeat_and_a_reorder_are_out_of_order() {
        let mut t = SeqTracker::new();
        t.step(OBS, 1, 5);
        assert_eq!(t.step(OBS, 1, 5), Step::Back { after: 5 }, "a repeat");
        assert_eq!(t.step(OBS, 1, 7), Step::Gap { after: 5, lost: 1 });
        assert_eq!(t.step(OBS, 1, 6), Step::Back { after: 7 }, "6 came late");
        assert_eq!(t.step(OBS, 1, 7), Step::Next);
        assert_eq!((t.dropped(), t.out_of_order()), (1, 2));
    }

    #[test]
    fn publishers_are_counted_apart() {
        let mut t = SeqTracker::new();
        for p in 0..10u128 {
            t.step(OBS, p, 100 * p as u64);
        }
        for p in 0..10u128 {
            // publisher p skips p numbers
            let next = 100 * p as u64 + 1 + p as u64;
            t.step(OBS, p, next);
        }
        assert_eq!(t.dropped(), (0..10).sum::<u64>());
        assert_eq!((t.publishers(), t.out_of_order()), (10, 0));
    }

    #[test]
    fn past_the_capacity_the_least_recently_seen_is_forgotten() {
        let mut t = SeqTracker::with_capacity(3);
        t.step(OBS, 1, 1);
        t.step(OBS, 2, 1);
        t.step(OBS, 3, 1);
        t.step(OBS, 1, 2); // 2 is now the least recently seen
        assert_eq!(t.step(OBS, 4, 1), Step::First);
        assert_eq!(t.publishers(), 3);
        assert_eq!(t.forgotten(), 1);
        assert_eq!(t.step(OBS, 1, 3), Step::Next, "1 is still followed");
        assert_eq!(t.step(OBS, 3, 2), Step::Next, "3 too");
        assert_eq!(
            t.step(OBS, 2, 50),
            Step::First,
            "2 was forgotten: its gap is not counted"
        );
        assert_eq!(t.dropped(), 0);
        // Many publishers: the table stays bounded.
        let mut t = SeqTracker::new();
        for p in 0..10 * MAX_PUBLISHERS as u128 {
            t.step(OBS, p, 0);
        }
        assert_eq!(t.publishers(), MAX_PUBLISHERS);
        assert_eq!(t.forgotten(), 9 * MAX_PUBLISHERS as u64);
    }
}
