//! The open pairs of one resource instance, scored.
//!
//! Each open pair stands for a pair of jobs ([`crate::plan::net::pairs`] keeps one pair of users per
//! pair of jobs that may overlap), and its resolvers are the two job precedences
//! ([`crate::plan::net::chains`]). A survey scores a pair by how many of the two may be posted and the
//! most room one leaves. The room is read from the bounds; whether a precedence may be posted
//! at all is a question to the temporal network ([`JobOrders`]), the costly part, so
//! it is asked only when the score needs it: not when the bounds already refuse it, and, for
//! a survey that only needs some of the scores ([`JobPairs::must`], [`JobPairs::room_bound`]),
//! not when the answer could not change what the survey finds.

use crate::plan::net::network::NodeId;
use crate::plan::net::pairs::JobOrders;

/// An open pair and what its two job precedences leave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PairScore {
    /// The pair (local indices, `a < b`): the users that stand for its two jobs.
    pub pair: (u32, u32),
    /// How many of the two job precedences are admissible.
    pub count: u32,
    /// The most room an admissible one leaves; `i64::MIN` if none is.
    pub room: i64,
}

/// One of a pair's two job precedences, as a survey knows it so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Room {
    /// The room it leaves ([`crate::plan::net::network::Network::precedence_slack`]): -1 when it
    /// cannot be posted.
    Known(i64),
    /// Not asked yet: the room it leaves if it can be posted (at least 0), and the users it
    /// orders ([`JobOrders::ends`]).
    Unasked(i64, (NodeId, NodeId)),
}

/// The scores of one survey, the buffers kept from survey to survey.
#[derive(Clone, Debug, Default)]
pub struct JobPairs {
    rooms: Vec<[Room; 2]>,
    /// Per user: the earliest its job may end and the latest it may start
    /// ([`JobOrders::job_bounds`]).
    bounds: Vec<(Option<i64>, i64)>,
}

impl JobPairs {
    /// The room the job of user `before` ending before the job of user `after` starts leaves
    /// if it may be posted, by the bounds alone (`None` when they refuse it): as
    /// [`crate::plan::net::network::Network::precedence_slack`] when it may be posted, from the survey's
    /// per-user bounds.
    #[inline]
    fn bound(&self, (a, b): (u32, u32), side: usize) -> Option<i64> {
        let (before, after) = if side == 0 { (a, b) } else { (b, a) };
        let end = self.bounds[before as usize].0?;
        let room = self.bounds[after as usize].1 - end;
        (room >= 0).then_some(room)
    }
}

impl JobPairs {
    /// Starts a survey of the open pairs of one instance (just refreshed), whose job
    /// precedences are `on`: each that the bounds refuse, or that is known since the
    /// refresh, is known; the others are asked when needed.
    pub fn begin(&mut self, on: &JobOrders<'_>) {
        on.job_bounds(&mut self.bounds);
        let mut rooms = std::mem::take(&mut self.rooms);
        rooms.clear();
        rooms.extend(on.pairs().iter().enumerate().map(|(k, &pair)| {
            [0, 1].map(|side| match self.bound(pair, side) {
                None => Room::Known(-1),
                Some(room) => match on.known(k, side) {
                    Some(true) => Room::Known(room),
                    Some(false) => Room::Known(-1),
                    None => Room::Unasked(room, on.ends(k, side)),
                },
            })
        }));
        self.rooms = rooms;
    }

    /// The room side `side` of pair `k` leaves, asked (by `ask`) if not known; `None` when
    /// `ask` does not say.
    fn resolve(
        &mut self,
        on: &JobOrders<'_>,
        k: usize,
        side: usize,
        ask: impl FnOnce(&JobOrders<'_>, usize, usize, (NodeId, NodeId)) -> Option<bool>,
    ) -> Option<i64> {
        let room = match self.rooms[k][side] {
            Room::Known(r) => r,
            Room::Unasked(bound, ends) => {
                let r = if ask(on, k, side, ends)? { bound } else { -1 };
                self.rooms[k][side] = Room::Known(r);
                r
            }
        };
        debug_assert_eq!(
            room,
            checked(on, k, side),
            "the survey's room is the network's"
        );
        Some(room)
    }

    /// The room side `side` of pair `k` leaves, asked if not known.
    fn room(&mut self, on: &JobOrders<'_>, k: usize, side: usize) -> i64 {
        self.resolve(on, k, side, |on, k, side, ends| Some(on.ask(k, side, ends)))
            .unwrap_or(-1)
    }

    /// Whether neither job of pair `k` may come before the other (the pair must overlap),
    /// asking no more than it takes to find one that may: first what the bounds and the
    /// kept solutions show, then a search.
    pub fn must(&mut self, on: &JobOrders<'_>, k: usize) -> bool {
        if self.rooms[k]
            .iter()
            .any(|r| matches!(r, Room::Known(r) if *r >= 0))
        {
            return false;
        }
        let shown = |on: &JobOrders<'_>, k, side, ends| on.shown(k, side, ends);
        if (0..2).any(|side| self.resolve(on, k, side, shown).is_some_and(|r| r >= 0)) {
            return false;
        }
        !(0..2).any(|side| self.room(on, k, side) >= 0)
    }

    /// The score of pair `k` after [`JobPairs::begin`], asking whatever is not known.
    pub fn score(&mut self, on: &JobOrders<'_>, k: usize) -> PairScore {
        let rooms = [self.room(on, k, 0), self.room(on, k, 1)];
        score_of(on.pairs()[k], rooms)
    }

    /// A lower bound on the room of pair `k` ([`PairScore::room`]) from what is known, and
    /// whether it is the room. After [`JobPairs::must`] for the pair, it is at least 0 unless
    /// the pair must overlap.
    pub fn room_bound(&self, k: usize) -> (i64, bool) {
        let (mut known, mut unasked) = (None, None);
        for r in self.rooms[k] {
            match r {
                Room::Known(r) if r >= 0 => known = known.max(Some(r)),
                Room::Known(_) => {}
                Room::Unasked(bound, _) => unasked = unasked.max(Some(bound)),
            }
        }
        match (known, unasked) {
            (None, None) => (i64::MIN, true),
            (Some(r), None) => (r, true),
            // What is not asked could only leave less room than what is known.
            (Some(r), Some(u)) => (r, u <= r),
            (None, Some(_)) => (i64::MIN, false),
        }
    }

    /// Scores every pair of one instance (just refreshed), asking whatever is not known, and
    /// calls `f` with each score in the order of the pairs. One pass over the pairs and what
    /// is known of them, nothing kept (the one-arm survey needs every score once, and keeping
    /// what [`JobPairs::begin`] keeps for a lazy survey would cost it more than it saves).
    pub fn survey(&mut self, on: &JobOrders<'_>, mut f: impl FnMut(PairScore)) {
        on.job_bounds(&mut self.bounds);
        for (k, &pair) in on.pairs().iter().enumerate() {
            let mut rooms = [-1; 2];
            for (side, room) in rooms.iter_mut().enumerate() {
                // (What the bounds refuse needs no asking.)
                if let Some(bound) = self.bound(pair, side) {
                    if on.admissible(k, side) {
                        *room = bound;
                    }
                }
            }
            debug_assert_eq!(rooms, [0, 1].map(|side| checked(on, k, side)));
            f(score_of(pair, rooms));
        }
    }
}

/// The score of `pair` whose two precedences leave `rooms`.
fn score_of(pair: (u32, u32), rooms: [i64; 2]) -> PairScore {
    let count = rooms.iter().filter(|r| **r >= 0).count() as u32;
    PairScore {
        pair,
        count,
        room: if count == 0 {
            i64::MIN
        } else {
            rooms[0].max(rooms[1])
        },
    }
}

/// The room side `side` of pair `k` leaves, asked afresh of the network (for the debug
/// checks).
fn checked(on: &JobOrders<'_>, k: usize, side: usize) -> i64 {
    let (before, after) = on.ends(k, side);
    on.net().precedence_slack(before, after)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::{holdings, program};
    use crate::plan::net::chains::Chains;
    use crate::plan::net::network::InstanceId;
    use crate::plan::Planner;
    use crate::temporal::allen::Range;

    #[test]
    fn one_pair_per_pair_of_jobs_scored_by_its_two_precedences() {
        // Six overlapping holdings; h0 meets h1 and h3 meets h4: four jobs, all overlapping.
        let text = holdings(1, [[(0, 50), (10, 90)]; 6]);
        let prog = program(&[("p.spl", &text)]);
        let Ok(mut p) = Planner::new(&prog) else {
            panic!("the holdings fit");
        };
        let users: Vec<_> = p.net.instances[InstanceId::new(0)]
            .users
            .iter()
            .map(|u| u.0)
            .collect();
        for (a, b) in [(0, 1), (3, 4)] {
            let (end, start) = (p.net.nodes[users[a]].end, p.net.nodes[users[b]].start);
            assert!(p.net.stn.constrain(end, start, Range::exact(0)).is_ok());
            p.net.note_meets(users[a], users[b]);
        }
        p.net.refresh();
        let mut chains = Chains::default();
        chains.build(p.net.view(), &p.net.instances[InstanceId::new(0)]);
        assert_eq!(chains.jobs(), 4);
        let pairs = p.net.pairs().of_instance(InstanceId::new(0)).to_vec();
        let mut jobs: Vec<_> = pairs
            .iter()
            .map(|&(a, b)| {
                let (ja, jb) = (chains.job(a as usize), chains.job(b as usize));
                (ja.min(jb), ja.max(jb))
            })
            .collect();
        jobs.sort_unstable();
        jobs.dedup();
        assert_eq!(jobs.len(), pairs.len(), "one pair per pair of jobs");
        assert_eq!(pairs.len(), 6, "every two of the four jobs may overlap");
        let mut jp = JobPairs::default();
        let mut exact = Vec::new();
        jp.survey(
            &p.net
                .pairs()
                .job_orders(p.net.view(), InstanceId::new(0), &chains),
            |s| exact.push(s),
        );
        assert_eq!(exact.len(), pairs.len());
        for s in &exact {
            let (a, b) = (s.pair.0 as usize, s.pair.1 as usize);
            let rooms =
                [chains.order(a, b), chains.order(b, a)].map(|(x, y)| p.net.precedence_slack(x, y));
            assert_eq!(s.count as usize, rooms.iter().filter(|r| **r >= 0).count());
            assert_eq!(s.room, rooms[0].max(rooms[1]));
        }
        // Asked one at a time, with the network's own jobs (what a survey asks is kept until
        // the next refresh): the bound never passes the room, and says when it is the room.
        for _ in 0..2 {
            p.net.refresh();
            let Some(own) = p.net.pairs().jobs(p.net.view(), InstanceId::new(0)) else {
                panic!("the jobs are current after a refresh");
            };
            let on = p
                .net
                .pairs()
                .job_orders(p.net.view(), InstanceId::new(0), own);
            jp.begin(&on);
            for (k, s) in exact.iter().enumerate() {
                let (least, known) = jp.room_bound(k);
                assert!(least <= s.room);
                assert_eq!(jp.must(&on, k), s.count == 0);
                let (after, _) = jp.room_bound(k);
                assert!(least <= after && after <= s.room);
                assert!(!known || least == s.room);
                assert_eq!(jp.score(&on, k), *s);
                assert_eq!(jp.room_bound(k), (s.room, true));
            }
        }
    }
}
