//! When each point of a [`super::sparse::SparseStn`] last moved in the solutions the network
//! keeps, so that an answer one of them showed can be trusted again without asking.
//!
//! "`d(x, y) > k`" is shown by any solution in which `t(y) − t(x) > k`. The network keeps
//! solutions all along — the earliest and the latest times (its bounds) and the witnesses —
//! and each stays a solution whatever is posted or undone (the bounds follow every change, the
//! witnesses are repaired). So an answer shown by one of them stands for as long as neither
//! `x` nor `y` has moved in it: a caller that keeps the [`Lane`] an answer came from and the
//! [`Tick`] it was asked at knows without asking again ([`Moves::unmoved`]). A pair that may
//! still conflict is asked about at every node of the search; most of them are on points
//! that did not move.

use super::sparse::WITNESSES;
use super::stn::TimePoint;

/// A moment in a network's history: every change after it is stamped later.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Tick(u64);

impl Tick {
    /// Before anything: no point is unmoved since then.
    pub const NEVER: Tick = Tick(0);
    /// After everything: what is stamped so has always just moved.
    pub const ALWAYS: Tick = Tick(u64::MAX);
}

/// One of the solutions a network keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lane {
    /// Every point at its earliest time.
    Earliest,
    /// Every point at its latest time.
    Latest,
    /// Witness solution `i` (below [`WITNESSES`]).
    Witness(u8),
}

/// How "`d(x, y) > k`" was shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Apart {
    /// By a solution the network keeps: it stands while `x` and `y` do not move in it.
    In(Lane),
    /// By a search (or an answer remembered from one): nothing tells when it stops holding.
    Searched,
}

/// Per point, the tick of its last move in any kept solution and the tick it was made; per
/// witness, the tick it was last scattered afresh (which moves every point in it).
#[derive(Clone, Debug)]
pub struct Moves {
    now: u64,
    at: Vec<u64>,
    made: Vec<u64>,
    scattered: [u64; WITNESSES],
}

impl Default for Moves {
    fn default() -> Moves {
        Moves {
            now: 1,
            at: Vec::new(),
            made: Vec::new(),
            scattered: [0; WITNESSES],
        }
    }
}

impl Moves {
    /// The tick now: what moves from here on is stamped later.
    pub fn now(&self) -> Tick {
        Tick(self.now)
    }

    /// Starts a change: what it moves is stamped after every tick read before.
    pub(super) fn advance(&mut self) {
        self.now += 1;
    }

    /// A new point (moved now: it was not there before).
    pub(super) fn push_point(&mut self) {
        self.at.push(self.now);
        self.made.push(self.now);
    }

    /// The last point goes.
    pub(super) fn pop_point(&mut self) {
        self.at.pop();
        self.made.pop();
    }

    /// When `p` was made (a point undone and made again is made anew).
    #[inline]
    pub fn made(&self, p: TimePoint) -> Tick {
        Tick(self.made[p.0 as usize])
    }

    /// Point `p` moved in some kept solution.
    #[inline]
    pub(super) fn moved(&mut self, p: u32) {
        self.at[p as usize] = self.now;
    }

    /// Witness `i` was scattered afresh: every point moved in it.
    pub(super) fn scattered(&mut self, i: usize) {
        self.scattered[i] = self.now;
    }

    /// Has `p` stayed where it was in `lane` since `since`?
    #[inline]
    pub fn unmoved(&self, p: TimePoint, lane: Lane, since: Tick) -> bool {
        self.last_move(p) <= since && self.kept(lane, since)
    }

    /// When `p` last moved in a kept solution (other than by a witness scattered afresh).
    #[inline]
    pub fn last_move(&self, p: TimePoint) -> Tick {
        Tick(self.at[p.0 as usize])
    }

    /// Has no witness been scattered afresh since `since` (every lane [`Moves::kept`])?
    #[inline]
    pub fn all_kept(&self, since: Tick) -> bool {
        self.scattered.iter().all(|&s| s <= since.0)
    }

    /// Has `lane` not been scattered afresh since `since`?
    #[inline]
    pub fn kept(&self, lane: Lane, since: Tick) -> bool {
        match lane {
            Lane::Witness(i) => self.scattered[usize::from(i)] <= since.0,
            Lane::Earliest | Lane::Latest => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_move_or_a_scatter_after_the_tick_shows() {
        let mut m = Moves::default();
        m.push_point();
        m.push_point();
        let t = m.now();
        assert!(!m.unmoved(TimePoint(0), Lane::Earliest, Tick::NEVER));
        assert!(m.unmoved(TimePoint(0), Lane::Earliest, t));
        m.advance();
        m.moved(1);
        assert!(m.unmoved(TimePoint(0), Lane::Witness(3), t));
        assert!(!m.unmoved(TimePoint(1), Lane::Latest, t));
        m.scattered(3);
        assert!(!m.unmoved(TimePoint(0), Lane::Witness(3), t));
        assert!(m.unmoved(TimePoint(0), Lane::Witness(2), t));
        assert!(m.unmoved(TimePoint(1), Lane::Witness(2), m.now()));
    }
}
