//! The memo: answers of the distance searches, kept while the edges they saw are all still
//! there and no edge posted since can open a path short enough.

use super::{Edge, SparseStn};
use crate::temporal::moves::Tick;

/// A direct-mapped cache of search answers, kept across changes.
///
/// An answer is a property of the edges alone (the bounds only prune the search), and the
/// edges are a stack: each is given a serial number never used again, so the serial of the
/// last edge an answer saw tells whether every edge it saw is still there. A path found
/// stays a path while they are. "No path" is checked again against each edge posted since:
/// a new path through `u → v` would be at least `d(x, u) + w + d(v, y)`, which the bounds
/// bound from below; when that exceeds `k` for every new edge, the answer stands.
#[derive(Clone, Debug)]
pub(super) struct DistanceMemo {
    pub(super) slots: Vec<MemoSlot>,
}

/// One cached answer: the question, and how far the network went when it was found.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct MemoSlot {
    x: u32,
    y: u32,
    k: i64,
    /// How many edges there were when the answer was found or last confirmed (0: none).
    edges: u32,
    /// When the last of them was posted ([`Tick::NEVER`] with no edges).
    posted: Tick,
    /// How many points there were: a point made since has no edge the answer saw.
    points: u32,
    /// Filled at all.
    filled: bool,
    answer: bool,
}

/// The memo's size: `2^bits` slots, from 256 up to 65 536 as the network grows (16 slots
/// per point).
const MEMO_BITS: std::ops::RangeInclusive<u32> = 8..=16;

/// How many edges posted since an answer are checked before searching again instead.
const RECHECK: usize = 48;

impl DistanceMemo {
    /// The slot of a question, if the memo has any.
    fn slot(&mut self, x: u32, y: u32, k: i64) -> Option<&mut MemoSlot> {
        let bits = self.slots.len().trailing_zeros();
        if self.slots.is_empty() {
            return None;
        }
        let h = (u64::from(x) << 32 | u64::from(y)) ^ (k as u64).rotate_left(17);
        let i = (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize;
        self.slots.get_mut(i)
    }

    /// Makes room for a network of `points` points (forgetting every answer when it grows).
    fn fit(&mut self, points: usize) {
        let want = (usize::BITS - (16 * points).leading_zeros())
            .clamp(*MEMO_BITS.start(), *MEMO_BITS.end());
        if self.slots.len() < 1 << want {
            self.slots = vec![MemoSlot::default(); 1 << want];
        }
    }
}

impl SparseStn {
    /// How many edges there are and when the last was posted ([`Tick::NEVER`] with none).
    fn edge_top(&self) -> (u32, Tick) {
        let n = self.edges.len();
        (
            n as u32,
            self.edges.last().map_or(Tick::NEVER, |e| e.posted),
        )
    }

    /// The cached answer to "is `d(x, y) ≤ k`?", if it still holds (see [`DistanceMemo`]).
    pub(super) fn remembered(&self, x: u32, y: u32, k: i64) -> Option<bool> {
        let mut memo = self.memo.borrow_mut();
        let slot = memo.slot(x, y, k)?;
        if !slot.filled || slot.x != x || slot.y != y || slot.k != k {
            return None;
        }
        let seen = slot.edges as usize;
        let intact =
            seen <= self.edges.len() && (seen == 0 || self.edges[seen - 1].posted == slot.posted);
        if !intact {
            return None;
        }
        if slot.answer {
            return Some(true);
        }
        // A new path from x leaves the edges seen by a new one out of a point that was there
        // (no edge seen touches a newer point); if that new edge goes to a new point, the
        // path comes back to the old ones (y among them) by a new edge too.
        let new = &self.edges[seen..];
        let old = slot.points;
        let opens = |e: &Edge| {
            if e.from >= old {
                return false;
            }
            let to_e = self.at_least(x, e.from) + i64::from(e.w);
            if e.to < old {
                return to_e + self.at_least(e.to, y) <= k;
            }
            new.iter().any(|c| {
                c.from >= old
                    && c.to < old
                    && to_e + self.at_least(e.to, c.from) + i64::from(c.w) + self.at_least(c.to, y)
                        <= k
            })
        };
        if new.len() > RECHECK || new.iter().any(opens) {
            return None;
        }
        (slot.edges, slot.posted) = self.edge_top();
        slot.points = self.lb.len() as u32;
        Some(false)
    }

    /// Caches `answer` to "is `d(x, y) ≤ k`?" as found with the edges and points there are
    /// now (see [`DistanceMemo`]).
    pub(super) fn remember(&self, x: u32, y: u32, k: i64, answer: bool) {
        let (edges, posted) = self.edge_top();
        let mut memo = self.memo.borrow_mut();
        memo.fit(self.lb.len());
        if let Some(slot) = memo.slot(x, y, k) {
            *slot = MemoSlot {
                x,
                y,
                k,
                edges,
                posted,
                points: self.lb.len() as u32,
                filled: true,
                answer,
            };
        }
    }
}
