//! A simple temporal network (difference constraints) built for search.
//!
//! The network keeps the full matrix of shortest distances `d(x, y)` — the tightest upper bound
//! on `t(y) − t(x)` — so that every bound and every pairwise distance is one load. Adding a
//! constraint `t(v) − t(u) ≤ w`:
//!
//! - is refused at once, touching nothing, when it closes a negative cycle (`d(v, u) + w < 0`);
//! - otherwise updates only the rows that reach `u` more cheaply through the new edge and the
//!   columns `v` reaches more cheaply (the standard incremental all-pairs update), writing each
//!   changed cell's old value to a trail.
//!
//! Undo is the [`Backtrack`] of [`crate::backtrack`]: restoring a saved [`Level`] pops the
//! trail back to it, so undo costs what the changes cost,
//! never a copy of the network. A cell is saved at most once between two saves (each cell
//! carries the epoch in which it was last saved), so a node that tightens one distance many
//! times trails it once. Points that an edge makes equal (an operator's `meets`) are merged:
//! the newer stops being updated and the older stands for it ([`Stn::freeze`]). Time points
//! are dense `u32` ids; point 0 is the origin, and
//! every point lies in `[0, horizon]`, so every distance is finite and fits an `i32`.

use super::allen::{Range, INF, NEG_INF};
use crate::backtrack::{Backtrack, Level, Trail};

/// A time point of a network: a dense index, 0 being the origin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TimePoint(pub u32);

impl TimePoint {
    /// The origin, time 0.
    pub const ORIGIN: TimePoint = TimePoint(0);

    fn ix(self) -> usize {
        self.0 as usize
    }
}

/// What posted an edge: an id the network's owner gives meaning to (the planner: the
/// decisions a constraint rests on). [`Cause::ROOT`] is the problem itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cause(pub u32);

impl Cause {
    /// The problem itself: what holds whatever is decided.
    pub const ROOT: Cause = Cause(0);
}

/// An edge as posted: `t(to) − t(from) ≤ w`, what posted it, and the next edge out of `from`.
#[derive(Clone, Copy, Debug)]
struct Posted {
    to: u32,
    w: i32,
    cause: Cause,
    next_out: u32,
}

/// No edge (end of an out-list).
const NO_EDGE: u32 = u32::MAX;

/// A constraint that would make the network inconsistent; the network is left unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("inconsistent: {to:?} − {from:?} ≤ {bound} closes a negative cycle")]
pub struct Inconsistent {
    /// Tail of the refused edge.
    pub from: TimePoint,
    /// Head of the refused edge.
    pub to: TimePoint,
    /// Its weight.
    pub bound: i64,
}

/// The largest horizon a network accepts (`language.md`: at most 2^29).
pub const MAX_HORIZON: i64 = 1 << 29;

/// The most points a planner's network is grown to: its matrices take 8 bytes per pair of
/// points, 512 MiB at this size. Planning stops before it ([`crate::budget::Limit`]).
pub const MAX_POINTS: usize = 8192;

/// One trail entry: a cell and its old value; or (cell == u32::MAX) "a point was added",
/// (cell == u32::MAX - 1) "point `old` was frozen", or (cell == u32::MAX - 2) "an edge out of
/// point `old` was posted".
///
/// Stamps need no restoring: epochs only grow, and restoring starts a new one, so a stamp left
/// by an undone change never equals the epoch in force.
#[derive(Clone, Copy, Debug)]
struct Entry {
    cell: u32,
    old: i32,
}

const POINT_ADDED: u32 = u32::MAX;
const POINT_FROZEN: u32 = u32::MAX - 1;
const EDGE_POSTED: u32 = u32::MAX - 2;

/// Saving and restoring every change: cells, points, edges and frozen points. Both start a new
/// epoch, so a cell changed after them is saved again.
impl Backtrack for Stn {
    fn save_state(&mut self) -> Level {
        self.epoch.set(self.epoch.get().wrapping_add(1));
        self.trail.save_state()
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
    }

    /// One undo back to `level`, however many saves it drops.
    fn restore(&mut self, level: Level) {
        if let Some(to) = self.trail.drop_saves_from(level) {
            self.undo_to(to);
        }
    }
}

/// A simple temporal network with incremental all-pairs propagation and trail-based undo.
#[derive(Clone, Debug)]
pub struct Stn {
    horizon: i32,
    n: usize,
    cap: usize,
    /// `d[i * cap + j]`: the tightest upper bound on `t(j) − t(i)`.
    d: Vec<i32>,
    /// Per cell: the epoch in which its old value was last saved to the trail.
    stamps: Vec<u32>,
    /// Bumped at every save and restore.
    epoch: std::cell::Cell<u32>,
    trail: Trail<Entry>,
    /// Points no longer kept up to date (see [`Stn::freeze`]).
    frozen: Vec<bool>,
    rows: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<i32>,
    /// Every edge that tightened a distance when posted, for [`Stn::explain`].
    posted: Vec<Posted>,
    /// Per point: its last posted out-edge (an index into `posted`), or [`NO_EDGE`].
    out_head: Vec<u32>,
    /// Per frozen point: the point it was made equal to.
    same_as: Vec<u32>,
    /// What the edges posted now are caused by.
    cause: Cause,
    /// Scratch of [`Stn::explain`]: the edge by which each point was reached, and a stamp.
    search: std::cell::RefCell<ExplainScratch>,
}

/// Reused space of the search [`Stn::explain`] makes.
#[derive(Clone, Debug, Default)]
struct ExplainScratch {
    /// Per point: the stamp of the search that reached it.
    seen: Vec<u32>,
    /// Per point: the point and edge it was reached by.
    via: Vec<(u32, u32)>,
    queue: Vec<u32>,
    stamp: u32,
}

impl Stn {
    /// A network with only the origin, for times in `[0, horizon]` (clamped to
    /// `[0, MAX_HORIZON]`).
    pub fn new(horizon: i64) -> Stn {
        Stn::with_capacity(horizon, 16)
    }

    /// As [`Stn::new`], with room for `points` time points before any reallocation.
    pub fn with_capacity(horizon: i64, points: usize) -> Stn {
        let cap = points.max(1);
        let mut d = vec![0; cap * cap];
        d[0] = 0;
        Stn {
            horizon: horizon.clamp(0, MAX_HORIZON) as i32,
            n: 1,
            cap,
            d,
            stamps: vec![0; cap * cap],
            epoch: std::cell::Cell::new(1),
            trail: Trail::default(),
            frozen: vec![false; cap],
            rows: Vec::new(),
            cols: Vec::new(),
            vals: Vec::new(),
            posted: Vec::new(),
            out_head: vec![NO_EDGE; cap],
            same_as: vec![0; cap],
            cause: Cause::ROOT,
            search: Default::default(),
        }
    }

    /// The cause recorded with every edge posted from now on.
    pub fn set_cause(&mut self, c: Cause) {
        self.cause = c;
    }

    /// The cause recorded with the edges posted now.
    pub fn cause(&self) -> Cause {
        self.cause
    }

    /// The horizon: every point lies in `[0, horizon]`.
    pub fn horizon(&self) -> i64 {
        i64::from(self.horizon)
    }

    /// How many points, the origin included.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Never true: the origin is always there.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bytes its matrices and undo trail use (what planning memory mostly is): the
    /// matrices as allocated, the trail as long as it is now.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.d.len() * size_of::<i32>()
            + self.stamps.len() * size_of::<u32>()
            + self.trail.len() * size_of::<Entry>()
            + self.posted.len() * size_of::<Posted>()
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> i32 {
        self.d[i * self.cap + j]
    }

    /// The tightest upper bound on `t(y) − t(x)`.
    #[inline]
    pub fn distance(&self, x: TimePoint, y: TimePoint) -> i64 {
        i64::from(self.at(self.live(x.0), self.live(y.0)))
    }

    /// The earliest time of `p`.
    #[inline]
    pub fn lower(&self, p: TimePoint) -> i64 {
        -i64::from(self.at(self.live(p.0), 0))
    }

    /// The latest time of `p`.
    #[inline]
    pub fn upper(&self, p: TimePoint) -> i64 {
        i64::from(self.at(0, self.live(p.0)))
    }

    /// `[lower, upper]` of `p`.
    pub fn bounds(&self, p: TimePoint) -> (i64, i64) {
        (self.lower(p), self.upper(p))
    }

    /// A new point in `[0, horizon]`, unrelated to the others.
    pub fn add_point(&mut self) -> TimePoint {
        if self.n == self.cap {
            self.grow();
        }
        let p = self.n;
        let h = self.horizon;
        for i in 0..p {
            // d(i, p) = d(i, 0) + H; d(p, j) = d(0, j).
            let v = self.at(i, 0) + h;
            self.d[i * self.cap + p] = v;
            self.d[p * self.cap + i] = self.at(0, i);
        }
        self.d[p * self.cap + p] = 0;
        self.frozen[p] = false;
        self.out_head[p] = NO_EDGE;
        self.n += 1;
        self.trail.push(Entry {
            cell: POINT_ADDED,
            old: 0,
        });
        // Every point lies in [0, horizon]: two edges of the problem's own.
        if p > 0 {
            self.record(0, p as u32, h, Cause::ROOT);
            self.record(p as u32, 0, 0, Cause::ROOT);
        }
        TimePoint(p as u32)
    }

    /// Records a posted edge `t(to) − t(from) ≤ w` for [`Stn::explain`].
    fn record(&mut self, from: u32, to: u32, w: i32, cause: Cause) {
        let i = self.posted.len() as u32;
        self.posted.push(Posted {
            to,
            w,
            cause,
            next_out: self.out_head[from as usize],
        });
        self.out_head[from as usize] = i;
        self.trail.push(Entry {
            cell: EDGE_POSTED,
            old: from as i32,
        });
    }

    fn grow(&mut self) {
        // Doubling, but not past the planner's limit while below it.
        let cap = if self.cap < MAX_POINTS {
            (self.cap * 2).min(MAX_POINTS)
        } else {
            self.cap * 2
        };
        let mut d = vec![0; cap * cap];
        for i in 0..self.n {
            d[i * cap..i * cap + self.n]
                .copy_from_slice(&self.d[i * self.cap..i * self.cap + self.n]);
        }
        // Trail entries name cells by their index in the matrix: re-index them too.
        let old = self.cap;
        for e in self.trail.events_mut() {
            if e.cell < EDGE_POSTED {
                let (i, j) = (e.cell as usize / old, e.cell as usize % old);
                e.cell = (i * cap + j) as u32;
            }
        }
        let mut stamps = vec![0; cap * cap];
        for i in 0..self.n {
            stamps[i * cap..i * cap + self.n]
                .copy_from_slice(&self.stamps[i * old..i * old + self.n]);
        }
        self.d = d;
        self.stamps = stamps;
        self.frozen.resize(cap, false);
        self.out_head.resize(cap, NO_EDGE);
        self.same_as.resize(cap, 0);
        self.cap = cap;
    }

    /// How many changes the trail holds: equal before and after a call that left the network
    /// as it was.
    pub fn changes(&self) -> usize {
        self.trail.len()
    }

    /// Undoes every change after the first `to` on the trail, points added included.
    fn undo_to(&mut self, to: usize) {
        while let Some(e) = self.trail.pop_above(to) {
            if e.cell == POINT_ADDED {
                self.n -= 1;
            } else if e.cell == POINT_FROZEN {
                self.frozen[e.old as usize] = false;
            } else if e.cell == EDGE_POSTED {
                if let Some(edge) = self.posted.pop() {
                    self.out_head[e.old as usize] = edge.next_out;
                }
            } else {
                self.d[e.cell as usize] = e.old;
            }
        }
        self.epoch.set(self.epoch.get().wrapping_add(1));
    }

    /// Stops keeping `p`'s row and column up to date, to save the work: `same_as` stands for
    /// it from now on, in queries, in constraints and in every shortest path. Only for a point
    /// made equal to `same_as`; undone by a restore like any change. Points that an edge
    /// makes equal are merged so by [`Stn::add_edge`] itself: calling this for them again does
    /// nothing.
    pub fn freeze(&mut self, p: TimePoint, same_as: TimePoint) {
        let (p, same_as) = (self.live(p.0), self.live(same_as.0));
        if p == same_as || p == 0 {
            return;
        }
        self.frozen[p] = true;
        self.same_as[p] = same_as as u32;
        self.trail.push(Entry {
            cell: POINT_FROZEN,
            old: p as i32,
        });
    }

    /// Is `d(x, y) ≤ k`: does every solution have `t(y) − t(x) ≤ k`?
    #[inline]
    pub fn distance_at_most(&self, x: TimePoint, y: TimePoint, k: i64) -> bool {
        self.distance(x, y) <= k
    }

    /// The room left for `t(y) − t(x)`: `None` when `t(y) ≥ t(x)` cannot hold, else the
    /// largest `t(y) − t(x)` still possible, `d(x, y)`.
    #[inline]
    pub fn room(&self, x: TimePoint, y: TimePoint) -> Option<i64> {
        let d = self.distance(x, y);
        (d >= 0).then_some(d)
    }

    /// Would `t(v) − t(u) ≤ w` keep the network consistent?
    pub fn admits_edge(&self, u: TimePoint, v: TimePoint, w: i64) -> bool {
        self.distance(v, u) + w >= 0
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
        // Check both directions before touching anything, so a refusal leaves no trace.
        if range.hi != INF && !self.admits_edge(x, y, range.hi) {
            return Err(Inconsistent {
                from: x,
                to: y,
                bound: range.hi,
            });
        }
        if range.lo != NEG_INF && !self.admits_edge(y, x, -range.lo) {
            return Err(Inconsistent {
                from: y,
                to: x,
                bound: -range.lo,
            });
        }
        if range.hi != INF {
            self.add_edge(x, y, range.hi)?;
        }
        if range.lo != NEG_INF {
            self.add_edge(y, x, -range.lo)?;
        }
        Ok(())
    }

    /// Posts `t(p) ∈ range`.
    pub fn bound(&mut self, p: TimePoint, range: Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }

    /// Posts `t(v) − t(u) ≤ w` and propagates it to every pair.
    ///
    /// When the edge makes its two ends equal, the newer one is frozen into the older
    /// ([`Stn::freeze`]): an operator's `meets` and `finishes` make a third of a plan's points
    /// equal to another, and each one merged is a row and a column no later edge updates.
    pub fn add_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent> {
        let refused = Inconsistent {
            from: u,
            to: v,
            bound: w,
        };
        let (lu, lv) = (
            TimePoint(self.live(u.0) as u32),
            TimePoint(self.live(v.0) as u32),
        );
        // Recorded as posted, between the points named: an explanation's path goes through
        // the edges that made points equal.
        self.propagate((u, v), lu, lv, w).map_err(|_| refused)?;
        let (u, v) = (lu, lv);
        if w == 0 && u != v && self.at(v.ix(), u.ix()) == 0 {
            let (old, new) = (u.min(v), u.max(v));
            self.freeze(new, old);
        }
        Ok(())
    }

    /// [`Stn::add_edge`] between live points `u` and `v` (recorded as `named`), without
    /// merging.
    fn propagate(
        &mut self,
        named: (TimePoint, TimePoint),
        u: TimePoint,
        v: TimePoint,
        w: i64,
    ) -> Result<(), Inconsistent> {
        let (ui, vi) = (u.ix(), v.ix());
        if w >= i64::from(self.at(ui, vi)) {
            return Ok(()); // implied already (also covers every w above the horizon)
        }
        if !self.admits_edge(u, v, w) {
            return Err(Inconsistent {
                from: u,
                to: v,
                bound: w,
            });
        }
        // Here -H <= -d(v,u) <= w < d(u,v) <= H, so w fits an i32 and so do the sums below.
        let w = w as i32;
        self.record(named.0 .0, named.1 .0, w, self.cause);
        let n = self.n;
        let cap = self.cap;
        self.rows.clear();
        self.cols.clear();
        for i in 0..n {
            if !self.frozen[i] && self.d[i * cap + ui] + w < self.d[i * cap + vi] {
                self.rows.push(i as u32);
            }
        }
        let (urow, vrow) = (ui * cap, vi * cap);
        self.vals.clear();
        for j in 0..n {
            let dv = self.d[vrow + j];
            if !self.frozen[j] && w + dv < self.d[urow + j] {
                self.cols.push(j as u32);
                self.vals.push(w + dv);
            }
        }
        let (cols, vals) = (&self.cols, &self.vals);
        let epoch = self.epoch.get();
        for &i in &self.rows {
            let base = i as usize * cap;
            let row = &mut self.d[base..base + n];
            let stamps = &mut self.stamps[base..base + n];
            let via = row[ui];
            for (&j, &wv) in cols.iter().zip(vals) {
                // via + w + d(v, j), with w folded into vals.
                let cand = via + wv;
                let j = j as usize;
                if cand < row[j] {
                    if stamps[j] != epoch {
                        self.trail.push(Entry {
                            cell: (base + j) as u32,
                            old: row[j],
                        });
                        stamps[j] = epoch;
                    }
                    row[j] = cand;
                }
            }
        }
        Ok(())
    }

    /// The point standing for `p` in the matrix: `p`, or what a frozen `p` was made equal to.
    fn live(&self, mut p: u32) -> usize {
        while self.frozen[p as usize] {
            p = self.same_as[p as usize];
        }
        p as usize
    }

    /// Why `t(y) − t(x) ≤ d(x, y)`: calls `f` with the cause of every edge on a shortest path
    /// of posted edges from `x` to `y` (the points' bounds are edges of [`Cause::ROOT`]).
    /// A refused constraint ([`Inconsistent`] `from → to`, `bound`) is explained by the path
    /// from `to` to `from`, which with it closes a negative cycle. Returns `false` if no such
    /// path is found (a network changed outside this type's methods): the caller must then
    /// assume every cause.
    pub fn explain(&self, x: TimePoint, y: TimePoint, f: &mut dyn FnMut(Cause)) -> bool {
        let (x, y) = (x.0, y.0);
        let target = self.live(y);
        let dist = |p: u32| self.at(self.live(p), target);
        let mut s = self.search.borrow_mut();
        let s = &mut *s;
        s.seen.resize(self.n, 0);
        s.via.resize(self.n, (0, 0));
        s.stamp = s.stamp.wrapping_add(1);
        if s.stamp == 0 {
            s.seen.iter_mut().for_each(|v| *v = 0);
            s.stamp = 1;
        }
        let stamp = s.stamp;
        s.queue.clear();
        s.queue.push(x);
        s.seen[x as usize] = stamp;
        // Breadth first over the tight edges (w + d(to, y) = d(from, y)): every path of them
        // from x to y is a shortest one.
        let mut head = 0;
        let mut found = x == y;
        while head < s.queue.len() && !found {
            let a = s.queue[head];
            head += 1;
            let da = dist(a);
            let mut e = self.out_head[a as usize];
            while e != NO_EDGE {
                let edge = self.posted[e as usize];
                let b = edge.to;
                if s.seen[b as usize] != stamp && edge.w + dist(b) == da {
                    s.seen[b as usize] = stamp;
                    s.via[b as usize] = (a, e);
                    if b == y {
                        found = true;
                        break;
                    }
                    s.queue.push(b);
                }
                e = edge.next_out;
            }
        }
        if !found {
            return false;
        }
        let mut p = y;
        while p != x {
            let (a, e) = s.via[p as usize];
            f(self.posted[e as usize].cause);
            p = a;
        }
        true
    }

    /// The earliest-time solution: every point at its lower bound (a solution of any
    /// consistent network).
    pub fn earliest(&self, p: TimePoint) -> i64 {
        self.lower(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn a_frozen_alias_leaves_every_other_distance_exact() {
        let mut stn = Stn::new(100);
        let a = stn.add_point();
        let b = stn.add_point();
        let alias = stn.add_point();
        stn.constrain(a, alias, Range::exact(0)).unwrap();
        stn.constrain(alias, b, Range::new(3, 9)).unwrap();
        let cp = stn.save_state();
        stn.freeze(alias, a);
        stn.constrain(a, b, Range::new(5, 6)).unwrap();
        assert_eq!(stn.distance(a, b), 6);
        assert_eq!(stn.distance(b, a), -5);
        stn.restore(cp);
        assert_eq!(stn.distance(a, b), 9);
        stn.constrain(a, b, Range::new(5, 6)).unwrap();
        assert_eq!(
            stn.distance(alias, b),
            6,
            "not frozen any more: kept up to date"
        );
    }

    #[test]
    fn points_made_equal_are_merged_and_undo_separates_them() {
        let mut stn = Stn::new(100);
        let a = stn.add_point();
        let b = stn.add_point();
        let c = stn.add_point();
        let cp = stn.save_state();
        stn.constrain(a, b, Range::exact(0)).unwrap();
        assert_eq!(
            stn.live(b.0),
            a.ix(),
            "the newer point is merged into the older"
        );
        // An edge on the merged point moves both.
        stn.constrain(b, c, Range::new(4, 6)).unwrap();
        stn.bound(a, Range::new(10, 20)).unwrap();
        assert_eq!(stn.distance(a, c), 6);
        assert_eq!(stn.distance(c, b), -4);
        assert_eq!(stn.bounds(b), (10, 20));
        assert_eq!(stn.bounds(c), (14, 26));
        // Asked to freeze what is merged already: nothing happens.
        stn.freeze(b, a);
        stn.freeze(a, b);
        assert_eq!(stn.live(a.0), a.ix());
        // An edge between the two is a constraint on one point.
        assert!(stn.constrain(a, b, Range::new(1, 2)).is_err());
        stn.restore(cp);
        assert_eq!(stn.live(b.0), b.ix());
        assert_eq!(stn.distance(a, b), 100);
        assert_eq!(stn.bounds(c), (0, 100));
    }

    #[test]
    fn undo_across_growth_with_a_frozen_point_restores_everything() {
        // Regression: growing the matrix re-indexed the "point frozen" markers of the trail as
        // if they were cells, and undoing them wrote far outside the matrix.
        let mut stn = Stn::with_capacity(100, 4);
        let a = stn.add_point();
        let b = stn.add_point();
        stn.constrain(a, b, Range::exact(0)).unwrap();
        let cp = stn.save_state();
        stn.freeze(b, a);
        let more: Vec<_> = (0..20).map(|_| stn.add_point()).collect();
        stn.constrain(a, more[19], Range::new(1, 5)).unwrap();
        stn.restore(cp);
        assert_eq!(stn.len(), 3);
        assert_eq!(stn.distance(a, b), 0);
        stn.constrain(a, b, Range::exact(0)).unwrap();
    }
}
