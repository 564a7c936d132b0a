//! The kept solutions: the witnesses besides the two extreme ones, repaired after each
//! constraint and scattered afresh one at a time, and when each point last moved in any of
//! them (the lanes [`SparseStn::apart`] names).

use super::{Dir, Entry, SparseStn, NONE, WITNESSES};
use crate::temporal::moves::{Lane, Moves, Tick};
use crate::temporal::stn::TimePoint;

/// After how many edges posted one witness is scattered afresh ([`SparseStn::rescatter`]).
/// A scatter costs a pass over every point and edge; 128 rather than 64 halves that, and the
/// witnesses drift no further than the one-arm survey can bear (callgrind, shift N = 64 one
/// arm: 425 M -> 389 M instructions; two arms: +0.4 %).
pub(super) const RESCATTER: u32 = 128;

/// A witness scattered afresh puts the points of each run of `2^SCATTER_BLOCK` consecutive
/// ones at the same fraction of their ranges ([`SparseStn::rescatter`]).
const SCATTER_BLOCK: u32 = 4;

/// Where point `p` goes in a witness scattered with `seed`, within room `[0, hi]`: a hash of
/// both (SplitMix64), spread over the room.
pub(super) fn scattered(p: u32, seed: u64, hi: i32) -> i32 {
    let mut z = (u64::from(p) ^ seed.rotate_left(32)).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z % (hi.max(0) as u64 + 1)) as i32
}

/// Which witnesses a repair moves: all of them (after a new constraint) or the one scattered
/// afresh.
#[derive(Clone, Copy, Debug)]
enum Lanes {
    All,
    One(usize),
}

impl Lanes {
    /// Notes that point `p` moved in these witnesses. A witness scattered afresh is stamped
    /// as a whole ([`Moves::scattered`]): what its repair moves needs no stamp of its own,
    /// and stamped, it would take with it every answer the other solutions showed about the
    /// point.
    #[inline]
    fn stamp(self, moves: &mut Moves, p: u32) {
        if let Lanes::All = self {
            moves.moved(p);
        }
    }

    /// `old` with each of these witnesses no later than `tail`'s plus `w`: what an edge of
    /// weight `w` from a point at `tail` asks of its head. Times lie in `[0, horizon]` and
    /// weights in `[-horizon, horizon]` (the horizon at most 2^29), so no sum overflows; the
    /// whole row is one vector operation.
    #[inline]
    fn lowered(self, old: [i32; WITNESSES], tail: &[i32; WITNESSES], w: i32) -> [i32; WITNESSES] {
        match self {
            Lanes::All => std::array::from_fn(|i| old[i].min(tail[i] + w)),
            Lanes::One(i) => {
                let mut new = old;
                new[i] = new[i].min(tail[i] + w);
                new
            }
        }
    }
}

impl SparseStn {
    /// Brings the witness solutions back to solutions after a constraint was posted: every
    /// point whose bounds moved (on the trail since `trailed`, in the change's list since
    /// `changed`) is put back in its bounds, and then points are moved earlier, never later,
    /// until every edge holds again (into `head`, the new edge's head, and out of every point
    /// moved earlier). Moving earlier never passes a point's earliest time, which is itself a
    /// solution, so this always ends with a solution.
    pub(super) fn repair_witnesses(&mut self, (trailed, changed): (usize, usize), head: u32) {
        self.queue.clear();
        let (on_trail, in_change) = (self.trail.len() - trailed, self.changing.len() - changed);
        for t in 0..on_trail + in_change {
            let e = if t < on_trail {
                self.trail.events()[trailed + t]
            } else {
                self.changing[changed + t - on_trail]
            };
            let p = match e {
                Entry::Lower(p, _) | Entry::Upper(p, _) => p,
                _ => continue,
            };
            let (lo, hi) = (self.lb[p as usize], self.ub[p as usize]);
            let old = self.witness[p as usize];
            let new = old.map(|t| t.clamp(lo, hi));
            self.witness[p as usize] = new;
            if new != old {
                self.moves.moved(p);
            }
            if new != old && !self.queued[p as usize] {
                self.queued[p as usize] = true;
                self.queue.push_back(p);
            }
        }
        if head != 0 && !self.queued[head as usize] {
            self.queued[head as usize] = true;
            self.queue.push_back(head);
        }
        // First every queued point against its in-edges, then whatever moves along out-edges.
        let pending = self.queue.len();
        self.lower_witnesses(Lanes::All, pending);
    }

    /// Moves witness points earlier until every edge holds again in the witnesses `which`,
    /// from the points queued: the first `pending` popped are first checked against their
    /// in-edges; every point that moves is checked along its out-edges.
    fn lower_witnesses(&mut self, which: Lanes, mut pending: usize) {
        while let Some(p) = self.queue.pop_front() {
            self.queued[p as usize] = false;
            if pending > 0 {
                pending -= 1;
                let mut best = self.witness[p as usize];
                let mut e = self.first(Dir::Down, p);
                while e != NONE {
                    let (from, w, next) = self.follow(Dir::Down, e);
                    e = next;
                    best = which.lowered(best, &self.witness[from as usize], w);
                }
                if best != self.witness[p as usize] {
                    self.witness[p as usize] = best;
                    which.stamp(&mut self.moves, p);
                }
            }
            let at = self.witness[p as usize];
            let mut e = self.first(Dir::Up, p);
            while e != NONE {
                let (to, w, next) = self.follow(Dir::Up, e);
                e = next;
                let old = self.witness[to as usize];
                let new = which.lowered(old, &at, w);
                if new != old {
                    self.witness[to as usize] = new;
                    which.stamp(&mut self.moves, to);
                    if !self.queued[to as usize] {
                        self.queued[to as usize] = true;
                        self.queue.push_back(to);
                    }
                }
            }
        }
    }

    /// Scatters one witness afresh (each in turn): every point at a scattered place within
    /// its bounds, then moved earlier until every edge holds. Repairs only ever move points
    /// earlier, so the points many constraints touch drift together; a fresh scatter keeps
    /// the points nothing orders apart again. Deterministic: the seeds follow a count.
    ///
    /// Points made together (an action's, its conditions' and effects': consecutive) are
    /// scattered together, each run of 2^[`SCATTER_BLOCK`] at one fraction of its range: scattered
    /// one by one, the start of what they make is dragged early by the repair and its end left
    /// late, so that everything long overlaps everything else in every witness; together, what
    /// they make stays short and apart from what other runs make. (Shift N = 128, two arms:
    /// the job orders no witness showed, each a search, 3.3 M -> 1.8 M.)
    pub(super) fn rescatter(&mut self) {
        self.scatters += 1;
        let i = (self.scatters % WITNESSES as u64) as usize;
        let seed = self.scatters << 8 | i as u64;
        self.moves.scattered(i);
        self.queue.clear();
        for p in 1..self.lb.len() {
            let (lo, hi) = (self.lb[p], self.ub[p]);
            let f = i64::from(scattered(p as u32 >> SCATTER_BLOCK, seed, 1 << 20));
            let room = i64::from(hi) - i64::from(lo);
            self.witness[p][i] = (i64::from(lo) + ((room * f) >> 20)) as i32;
            self.queued[p] = true;
            self.queue.push_back(p as u32);
        }
        // Every point queued: every edge is looked at from its tail.
        self.lower_witnesses(Lanes::One(i), 0);
    }

    /// The tick now: a point [`SparseStn::unmoved`] since it has not moved in any kept
    /// solution since this moment.
    pub fn now(&self) -> Tick {
        self.moves.now()
    }

    /// Moves the clock on for a change made beside the temporal network (a resource user
    /// added, say) that caches stamped with [`SparseStn::now`] must see, and returns the new
    /// tick: the network's one clock ([`crate::memo`]). No point moves.
    pub fn advance_clock(&mut self) -> Tick {
        self.moves.advance();
        self.moves.now()
    }

    /// Has `p` stayed where it was in `lane` since `since` (so that what `lane` showed about
    /// it then still holds)?
    #[inline]
    pub fn unmoved(&self, p: TimePoint, lane: Lane, since: Tick) -> bool {
        self.moves.unmoved(p, lane, since)
    }

    /// When each point last moved (see [`Moves`]).
    pub fn moves(&self) -> &Moves {
        &self.moves
    }

    /// Whether every witness is a solution: within every point's bounds and along every
    /// edge (for tests).
    #[cfg(test)]
    pub(crate) fn witnesses_hold(&self) -> bool {
        if !self.witnessed {
            return self.witness.is_empty();
        }
        let within = (0..self.lb.len()).all(|p| {
            self.witness[p]
                .iter()
                .all(|&t| (self.lb[p]..=self.ub[p]).contains(&t))
        });
        let along = self.edges.iter().all(|e| {
            let (a, b) = (self.witness[e.from as usize], self.witness[e.to as usize]);
            (0..WITNESSES).all(|i| b[i] - a[i] <= e.w)
        });
        within && along && self.witness[0] == [0; WITNESSES] && self.landmarks_exact()
    }

    /// Whether every landmark's distances are the shortest along the posted edges, both
    /// ways (for tests: a plain Bellman–Ford from each landmark).
    #[cfg(test)]
    fn landmarks_exact(&self) -> bool {
        use crate::temporal::landmarks::{Side, FAR};
        let n = self.lb.len();
        (0..self.landmarks.len()).all(|l| {
            [Side::From, Side::To].into_iter().all(|side| {
                let mut d = vec![i64::MAX; n];
                d[self.landmarks.point(l) as usize] = 0;
                for _ in 0..n {
                    for e in &self.edges {
                        let (a, b) = match side {
                            Side::From => (e.from, e.to),
                            Side::To => (e.to, e.from),
                        };
                        if d[a as usize] != i64::MAX {
                            let cand = d[a as usize] + i64::from(e.w);
                            d[b as usize] = d[b as usize].min(cand);
                        }
                    }
                }
                (0..n).all(|p| {
                    let got = self.landmarks.get(l, side, p as u32);
                    let want = d[p];
                    (got == FAR && want == i64::MAX) || i64::from(got) == want
                })
            })
        })
    }

    /// Where `p` lies in the kept solution `lane` (for tests).
    #[cfg(test)]
    pub(crate) fn in_lane(&self, p: TimePoint, lane: Lane) -> i64 {
        let p = p.0 as usize;
        i64::from(match lane {
            Lane::Earliest => self.lb[p],
            Lane::Latest => self.ub[p],
            Lane::Witness(i) => self.witness[p][usize::from(i)],
        })
    }
}
