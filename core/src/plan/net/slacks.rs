//! The room each job precedence leaves, remembered through one survey of the resource
//! conflicts.
//!
//! The resource resolvers order jobs, not users ([`crate::plan::net::chains`]): the sets of users that
//! the general survey lists, and the triples the two-arm survey scores, ask about the same job
//! precedences again and again, and the network does not change while a survey runs. A small
//! direct-mapped table, stamped per survey, answers the repeats without asking the temporal
//! network again. (The pairs of the one- and two-arm surveys are scored by pair of jobs,
//! [`crate::plan::net::job_pairs`].)

use crate::pass::Pass;
use crate::plan::net::network::{Network, NodeId};

/// The most slots of the table (a power of two); a survey of fewer pairs gets fewer, so
/// that a small problem does not clear a large table.
const SLOTS: usize = 4096;

/// One remembered answer: `(before, after, the pass that filled it, slack)`.
type Slot = (NodeId, NodeId, Pass, i64);

/// The table; [`Slacks::begin`] forgets it all at once.
#[derive(Clone, Debug, Default)]
pub struct Slacks {
    slots: Vec<Slot>,
    pass: Pass,
}

impl Slacks {
    /// Starts a survey of `pairs` open pairs: nothing remembered from before is valid any
    /// more. The table grows (to four slots a pair, at most 4 096) and never shrinks.
    pub fn begin(&mut self, pairs: usize) {
        let want = (4 * pairs).next_power_of_two().clamp(64, SLOTS);
        if self.slots.len() < want {
            self.slots.clear();
            self.slots
                .resize(want, (NodeId::default(), NodeId::default(), Pass::NONE, 0));
        }
        let slots = &mut self.slots;
        self.pass
            .next(|| slots.iter_mut().for_each(|s| s.2 = Pass::NONE));
    }

    /// [`Network::precedence_slack`]`(before, after)`, remembered since [`Slacks::begin`].
    pub fn get(&mut self, net: &Network, before: NodeId, after: NodeId) -> i64 {
        let h = (u64::from(before.raw()) << 32 | u64::from(after.raw()))
            .wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let i = (h >> (64 - self.slots.len().trailing_zeros())) as usize;
        let Some(slot) = self.slots.get_mut(i) else {
            return net.precedence_slack(before, after);
        };
        if slot.2 == self.pass && slot.0 == before && slot.1 == after {
            return slot.3;
        }
        let slack = net.precedence_slack(before, after);
        *slot = (before, after, self.pass, slack);
        slack
    }
}
