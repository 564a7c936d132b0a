//! Adding points and edges: the incremental propagation of the bounds (and of the
//! landmarks' distances) from each new edge, and the trail that undoes it all.

use std::cmp::Reverse;

use super::explanation::Posted;
use super::witnesses::{scattered, RESCATTER};
use super::{Dir, Edge, Entry, SparseStn, NONE};
use crate::backtrack::{Trail, NOWHERE};
use crate::temporal::allen::{Range, INF, NEG_INF};
use crate::temporal::landmarks::{Side, FAR};
use crate::temporal::moves::Tick;
use crate::temporal::stn::{Inconsistent, TimePoint};

impl SparseStn {
    /// A new point in `[0, ub]` with no edges (and, when witnessed, scattered places in the
    /// witnesses and room in the landmarks), not on the trail: [`SparseStn::add_point`] puts
    /// it there.
    pub(super) fn push_point(&mut self, ub: i32) -> TimePoint {
        let p = self.lb.len() as u32;
        self.moves.advance();
        self.moves.push_point();
        self.lb.push(0);
        self.ub.push(ub);
        self.out_head.push(NONE);
        self.in_head.push(NONE);
        self.posted_head.push(NONE);
        self.lower_at.push(NOWHERE);
        self.upper_at.push(NOWHERE);
        if self.witnessed {
            self.witness
                .push(std::array::from_fn(|i| scattered(p, i as u64, ub)));
            self.landmarks.add_point(p);
        }
        self.queued.push(false);
        TimePoint(p)
    }

    /// A new point in `[0, horizon]`, unrelated to the others.
    pub fn add_point(&mut self) -> TimePoint {
        let p = self.push_point(self.horizon);
        self.trail.push(Entry::PointAdded);
        p
    }

    /// How many changes the trail holds: equal before and after a call that left the network
    /// as it was.
    pub fn changes(&self) -> usize {
        self.trail.len()
    }

    /// Undoes every change after the first `to` on the trail, points added included: a
    /// restore, or the end of a change taken back ([`SparseStn::change`]).
    pub(super) fn undo_to(&mut self, to: usize) {
        self.moves.advance();
        while let Some(e) = self.trail.pop_above(to) {
            match e {
                Entry::Lower(..) | Entry::Upper(..) | Entry::Reach(..) => self.put_back(e),
                Entry::EdgeAdded => {
                    if let Some(e) = self.edges.pop() {
                        self.out_head[e.from as usize] = e.next_out;
                        self.in_head[e.to as usize] = e.next_in;
                    }
                }
                Entry::Posted(from) => {
                    if let Some(c) = self.posted.pop() {
                        self.posted_head[from as usize] = c.next;
                    }
                }
                Entry::PointAdded => {
                    self.lb.pop();
                    self.ub.pop();
                    self.out_head.pop();
                    self.in_head.pop();
                    self.posted_head.pop();
                    self.lower_at.pop();
                    self.upper_at.pop();
                    self.moves.pop_point();
                    if self.witnessed {
                        self.witness.pop();
                        self.landmarks.pop_point(self.lb.len() as u32);
                    }
                    self.queued.pop();
                }
            }
        }
    }

    /// Puts back the old value a bound's or a landmark distance's entry holds.
    fn put_back(&mut self, e: Entry) {
        match e {
            Entry::Lower(p, old) => {
                self.lb[p as usize] = old;
                self.moves.moved(p);
            }
            Entry::Upper(p, old) => {
                self.ub[p as usize] = old;
                self.moves.moved(p);
            }
            Entry::Reach(l, side, p, old) => {
                self.landmarks.set(l as usize, side, p, old);
            }
            Entry::EdgeAdded | Entry::PointAdded | Entry::Posted(_) => {}
        }
    }

    /// Records the old value of a bound or a landmark's distance, `e`, whose position on the
    /// trail is kept at `at`: on the trail unless it went there since the last save, else in
    /// the change in progress (which a failure puts back, as the trail cannot).
    #[inline]
    fn record(
        trail: &mut Trail<Entry>,
        changing: &mut Vec<Entry>,
        at: &mut u32,
        e: Entry,
        same: impl FnOnce(&Entry) -> bool,
    ) {
        if !trail.push_once(at, e, same) {
            changing.push(e);
        }
    }

    /// Makes one change (`post` posting edges): all of it, or, when it fails, none of it.
    /// The trail holds only a value's first change since the last save, so a value that an
    /// earlier change moved is put back from the change's own list ([`SparseStn::changing`]),
    /// newest first, before the trail is popped back.
    fn change(
        &mut self,
        post: impl FnOnce(&mut SparseStn) -> Result<(), Inconsistent>,
    ) -> Result<(), Inconsistent> {
        let at = self.trail.len();
        self.changing.clear();
        let done = post(self);
        if done.is_err() {
            while let Some(e) = self.changing.pop() {
                self.put_back(e);
            }
            self.undo_to(at);
        }
        done
    }

    /// Posts `t(y) − t(x) ∈ range` (either side may be unbounded).
    pub fn constrain(
        &mut self,
        x: TimePoint,
        y: TimePoint,
        range: Range,
    ) -> Result<(), Inconsistent> {
        if range.lo > range.hi {
            return Err(Inconsistent {
                from: x,
                to: y,
                bound: range.hi,
            });
        }
        self.change(|stn| {
            if range.hi != INF {
                stn.post_edge(x, y, range.hi)?;
            }
            if range.lo != NEG_INF {
                stn.post_edge(y, x, range.lo.saturating_neg())?;
            }
            Ok(())
        })
    }

    /// Posts `t(p) ∈ range`.
    pub fn bound(&mut self, p: TimePoint, range: Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }

    /// The edges posted since `since` that may be the first one posted since on a path
    /// between two points that were there at `since`: those out of such a point (a path from
    /// one reaches a point made since only by an edge posted since), as `(u, v, w)` for
    /// `t(v) − t(u) ≤ w`, newest first. Constraints to or from the origin are bounds, not
    /// edges: a caller that kept an answer about `d(x, y)` checks the bounds again
    /// ([`SparseStn::upper`] − [`SparseStn::lower`]) and asks whether one of these edges may
    /// be on a shorter path ([`SparseStn::distance_at_least`]). Only the caller knows whether
    /// a restore since went back past `since` (the network it had then may have lost edges,
    /// and its points' ids may be taken by new ones): then these edges tell nothing.
    pub fn edges_since(
        &self,
        since: Tick,
    ) -> impl Iterator<Item = (TimePoint, TimePoint, i64)> + '_ {
        self.edges
            .iter()
            .rev()
            .take_while(move |e| e.posted > since)
            .filter(move |e| self.moves.made(TimePoint(e.from)) <= since)
            .map(|e| (TimePoint(e.from), TimePoint(e.to), i64::from(e.w)))
    }

    /// Posts `t(v) − t(u) ≤ w` and propagates it to every bound it moves (and the
    /// witnesses). Refused (with the network unchanged) when it closes a negative cycle.
    pub fn add_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent> {
        self.change(|stn| stn.post_edge(u, v, w))
    }

    /// [`SparseStn::add_edge`] within a change: on a refusal, the change takes it back.
    fn post_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent> {
        let refuse = Inconsistent {
            from: u,
            to: v,
            bound: w,
        };
        let h = i64::from(self.horizon);
        if u == v {
            return if w >= 0 { Ok(()) } else { Err(refuse) };
        }
        // Implied by the bounds (a path through the origin), which covers every w above the
        // horizon: nothing to post.
        if w >= self.upper(v) - self.lower(u) {
            return Ok(());
        }
        // Here w < ub(v) − lb(u) <= H; and w < −H could never hold.
        if w < -h {
            return Err(refuse);
        }
        let w = w as i32;
        let moved_from = (self.trail.len(), self.changing.len());
        self.moves.advance();
        self.posted.push(Posted {
            to: v.0,
            w,
            cause: self.cause,
            next: self.posted_head[u.0 as usize],
        });
        self.posted_head[u.0 as usize] = (self.posted.len() - 1) as u32;
        self.trail.push(Entry::Posted(u.0));
        let ok = if u == TimePoint::ORIGIN {
            self.tighten_upper(v.0, w, NONE)
        } else if v == TimePoint::ORIGIN {
            self.tighten_lower(u.0, -w, NONE)
        } else {
            let e = self.edges.len() as u32;
            self.edges.push(Edge {
                from: u.0,
                to: v.0,
                w,
                next_out: self.out_head[u.0 as usize],
                next_in: self.in_head[v.0 as usize],
                posted: self.moves.now(),
            });
            self.out_head[u.0 as usize] = e;
            self.in_head[v.0 as usize] = e;
            self.trail.push(Entry::EdgeAdded);
            self.ub[u.0 as usize].checked_add(w).is_some_and(|cand| {
                cand >= self.ub[v.0 as usize] || self.tighten_upper(v.0, cand, u.0)
            }) && self.lb[v.0 as usize].checked_sub(w).is_some_and(|cand| {
                cand <= self.lb[u.0 as usize] || self.tighten_lower(u.0, cand, v.0)
            })
        };
        if ok {
            if self.witnessed {
                if u != TimePoint::ORIGIN && v != TimePoint::ORIGIN {
                    self.reach_landmarks(u.0, v.0, w);
                }
                self.repair_witnesses(moved_from, v.0);
                self.scatter_in -= 1;
                if self.scatter_in == 0 {
                    self.scatter_in = RESCATTER;
                    self.rescatter();
                }
            }
            Ok(())
        } else {
            Err(refuse)
        }
    }

    /// Carries the new edge `u → v` (weight `w`) into every landmark's distances: from a
    /// landmark along out-edges past `v`, to a landmark along in-edges before `u`.
    fn reach_landmarks(&mut self, u: u32, v: u32, w: i32) {
        for l in 0..self.landmarks.len() {
            for (side, dir, (at, next)) in
                [(Side::From, Dir::Up, (u, v)), (Side::To, Dir::Down, (v, u))]
            {
                let here = self.landmarks.get(l, side, at);
                if here == FAR {
                    continue;
                }
                let cand = here.saturating_add(w);
                if cand >= self.landmarks.get(l, side, next) {
                    continue;
                }
                self.reach(l, side, dir, next, cand);
            }
        }
    }

    /// Lowers landmark `l`'s distance on `side` at `start` to `value` and carries it on along
    /// the edges `dir` follows, each point's distance set once: Dijkstra's order, over the
    /// edges' costs reduced by the earliest solution (`w + lb(u) − lb(v) ≥ 0` for an edge
    /// `u → v` of weight `w`, which every solution satisfies). Most reduced costs are zero
    /// (the edges tight in the earliest solution): the points reached at the key being done
    /// wait in a queue, the others in a heap. (A queue alone, in the order points were
    /// reached, lowered each about ten times at shift N = 64 with one arm.)
    fn reach(&mut self, l: usize, side: Side, dir: Dir, start: u32, value: i32) {
        let old = self.landmarks.set(l, side, start, value);
        self.record_reach(l, side, start, old);
        // A distance less this potential orders the points as the reduced costs do.
        let key = |lb: &[i32], p: u32, d: i32| match side {
            Side::From => i64::from(d) - i64::from(lb[p as usize]),
            Side::To => i64::from(d) + i64::from(lb[p as usize]),
        };
        let mut later = std::mem::take(&mut self.reaching);
        later.clear();
        self.queue.clear();
        self.queue.push_back(start);
        let mut now = key(&self.lb, start, value);
        loop {
            let p = match self.queue.pop_front() {
                Some(p) => p,
                None => match later.pop() {
                    Some(Reverse((k, p))) => {
                        if key(&self.lb, p, self.landmarks.get(l, side, p)) != k {
                            continue; // lowered again since: done at its lower key
                        }
                        now = k;
                        p
                    }
                    None => break,
                },
            };
            let here = self.landmarks.get(l, side, p);
            let mut e = self.first(dir, p);
            while e != NONE {
                let (q, w, next) = self.follow(dir, e);
                e = next;
                let cand = here.saturating_add(w);
                if cand < self.landmarks.get(l, side, q) {
                    let old = self.landmarks.set(l, side, q, cand);
                    self.record_reach(l, side, q, old);
                    let k = key(&self.lb, q, cand);
                    if k == now {
                        self.queue.push_back(q);
                    } else {
                        later.push(Reverse((k, q)));
                    }
                }
            }
        }
        self.reaching = later;
    }

    fn record_reach(&mut self, l: usize, side: Side, p: u32, old: i32) {
        let at = self.landmarks.trailed_at(l, side, p);
        let l = l as u8;
        let e = Entry::Reach(l, side, p, old);
        let same = |e: &Entry| matches!(*e, Entry::Reach(m, t, q, _) if (m, t, q) == (l, side, p));
        SparseStn::record(&mut self.trail, &mut self.changing, at, e, same);
    }

    #[inline]
    fn set_upper(&mut self, p: u32, value: i32) {
        let old = std::mem::replace(&mut self.ub[p as usize], value);
        let at = &mut self.upper_at[p as usize];
        let same = |e: &Entry| matches!(*e, Entry::Upper(q, _) if q == p);
        let e = Entry::Upper(p, old);
        SparseStn::record(&mut self.trail, &mut self.changing, at, e, same);
        self.moves.moved(p);
    }

    #[inline]
    fn set_lower(&mut self, p: u32, value: i32) {
        let old = std::mem::replace(&mut self.lb[p as usize], value);
        let at = &mut self.lower_at[p as usize];
        let same = |e: &Entry| matches!(*e, Entry::Lower(q, _) if q == p);
        let e = Entry::Lower(p, old);
        SparseStn::record(&mut self.trail, &mut self.changing, at, e, same);
        self.moves.moved(p);
    }

    /// Lowers `ub(start)` to `value` and propagates along out-edges. False on a negative
    /// cycle: the bounds of a point cross, or the propagation lowers `ub(cycle)` (the tail of
    /// the new edge: any new negative cycle goes through it).
    fn tighten_upper(&mut self, start: u32, value: i32, cycle: u32) -> bool {
        self.tighten(Dir::Up, start, value, cycle)
    }

    /// Raises `lb(start)` to `value` and propagates along in-edges; as
    /// [`SparseStn::tighten_upper`] backwards.
    fn tighten_lower(&mut self, start: u32, value: i32, cycle: u32) -> bool {
        self.tighten(Dir::Down, start, -value, cycle)
    }

    /// The bound `dir` tightens, as an upper bound: `ub`, or `−lb` (a lower bound is an upper
    /// bound of the reversed network).
    fn near(&self, dir: Dir, p: u32) -> i32 {
        match dir {
            Dir::Up => self.ub[p as usize],
            Dir::Down => -self.lb[p as usize],
        }
    }

    /// The opposite bound in the same orientation: `near` may not go below it.
    fn far(&self, dir: Dir, p: u32) -> i32 {
        match dir {
            Dir::Up => self.lb[p as usize],
            Dir::Down => -self.ub[p as usize],
        }
    }

    fn set_near(&mut self, dir: Dir, p: u32, value: i32) {
        match dir {
            Dir::Up => self.set_upper(p, value),
            Dir::Down => self.set_lower(p, -value),
        }
    }

    /// Lowers `near(start)` to `value` and propagates it (one queue, Bellman–Ford order);
    /// false on a negative cycle (see [`SparseStn::tighten_upper`]).
    fn tighten(&mut self, dir: Dir, start: u32, value: i32, cycle: u32) -> bool {
        if value >= self.near(dir, start) {
            return true;
        }
        if value < self.far(dir, start) {
            return false;
        }
        self.set_near(dir, start, value);
        self.queue.clear();
        self.queue.push_back(start);
        self.queued[start as usize] = true;
        let mut ok = true;
        while let Some(x) = self.queue.pop_front() {
            self.queued[x as usize] = false;
            if !ok {
                continue;
            }
            let bx = self.near(dir, x);
            let mut e = self.first(dir, x);
            while e != NONE {
                let (to, w, next) = self.follow(dir, e);
                e = next;
                let cand = bx + w;
                if cand < self.near(dir, to) {
                    if to == cycle || cand < self.far(dir, to) {
                        ok = false;
                        break;
                    }
                    self.set_near(dir, to, cand);
                    if !self.queued[to as usize] {
                        self.queued[to as usize] = true;
                        self.queue.push_back(to);
                    }
                }
            }
        }
        ok
    }
}
