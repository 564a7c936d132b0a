//! A simple temporal network stored as its edges: memory linear in what is posted.
//!
//! [`super::stn::Stn`] keeps every pairwise distance, which makes each one a load but costs
//! the square of the points in memory and up to that per constraint. This network keeps what
//! bounds need and no more: every point's bounds (its distances
//! from and to the origin) and the edges posted between points. Adding `t(v) − t(u) ≤ w`
//! propagates the bounds from the new edge with a queue (the incremental algorithm of Cesta
//! and Oddi): only the points whose bounds move are touched, and a negative cycle shows as
//! the propagation coming back to `u` or a point's bounds crossing. A refused constraint
//! leaves nothing behind.
//!
//! Pairwise distances, which the resolvers ask about for a few pairs at a time, are answered
//! on demand by a bounded search: Dijkstra on costs reduced by the earliest-time solution (so
//! every reduced cost is ≥ 0), pruned by the lower bounds on distances that the earliest and
//! the latest solutions give. [`SparseStn::distance_at_most`] answers "is `d(x, y) ≤ k`?" and usually
//! without any search at all, from the bounds alone.
//!
//! Memory follows what is posted: a few words per point and per edge, never a matrix.
//! [`SparseStn::restore`] pops the trail back to a [`Checkpoint`]: undo costs what the changes cost.
//! Time points are dense `u32` ids; point 0 is the origin, and every point lies in
//! `[0, horizon]`, so every distance fits an `i32`.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use super::allen::{Range, INF, NEG_INF};
use super::stn::{Cause, Inconsistent, TimePoint, MAX_HORIZON};

/// A position in the trail to come back to with [`SparseStn::restore`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Checkpoint(usize);

/// No edge (end of an adjacency list).
const NONE: u32 = u32::MAX;

/// An edge `t(to) − t(from) ≤ w`, linked into its tail's out-list and its head's in-list.
#[derive(Clone, Copy, Debug)]
struct Edge {
    from: u32,
    to: u32,
    w: i32,
    next_out: u32,
    next_in: u32,
}

/// Which bounds a propagation tightens: upper bounds along out-edges, or lower bounds along
/// in-edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dir {
    Up,
    Down,
}

/// One undoable change.
#[derive(Clone, Copy, Debug)]
enum Entry {
    Lower(u32, i32),
    Upper(u32, i32),
    EdgeAdded,
    PointAdded,
    /// A constraint recorded for [`SparseStn::explain`].
    Posted,
}

/// Scratch space of the distance searches, kept between calls so they allocate nothing.
#[derive(Clone, Debug, Default)]
struct Search {
    /// Best reduced distance found per point, valid where `seen[p] == generation`.
    dist: Vec<i64>,
    seen: Vec<u32>,
    generation: u32,
    /// `(reduced distance, newest first, point)`: among equal distances the newest push goes
    /// first, so a search follows a chain of tight edges to its end before it widens.
    heap: BinaryHeap<Reverse<(i64, Reverse<u32>, u32)>>,
    pushes: u32,
}

impl Search {
    /// Starts a new search over `n` points.
    fn begin(&mut self, n: usize) {
        if self.seen.len() < n {
            self.seen.resize(n, 0);
            self.dist.resize(n, 0);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        self.heap.clear();
        self.pushes = 0;
    }

    fn get(&self, p: u32) -> Option<i64> {
        (self.seen[p as usize] == self.generation).then(|| self.dist[p as usize])
    }

    /// Records `key` for `p` when it improves on what `p` has; returns whether it did.
    fn relax(&mut self, p: u32, key: i64) -> bool {
        if self.get(p).is_some_and(|d| d <= key) {
            return false;
        }
        self.seen[p as usize] = self.generation;
        self.dist[p as usize] = key;
        self.pushes = self.pushes.wrapping_add(1);
        self.heap.push(Reverse((key, Reverse(self.pushes), p)));
        true
    }
}

/// Reused space of [`SparseStn::explain`]'s search.
#[derive(Clone, Debug, Default)]
struct ExplainScratch {
    /// Out-lists of what was posted: `first[p]..first[p + 1]` into `order`.
    first: Vec<usize>,
    fill: Vec<usize>,
    order: Vec<usize>,
    dist: Vec<i64>,
    /// Per point: the posted constraint it was reached by (`usize::MAX`: a bound of the
    /// problem's own), and from where.
    via: Vec<(usize, u32)>,
    queued: Vec<bool>,
    queue: VecDeque<u32>,
}

/// A simple temporal network with incremental bounds propagation and trail-based undo.
#[derive(Clone, Debug)]
pub struct SparseStn {
    horizon: i32,
    /// Earliest time of each point: `−d(p, 0)`.
    lb: Vec<i32>,
    /// Latest time of each point: `d(0, p)`.
    ub: Vec<i32>,
    out_head: Vec<u32>,
    in_head: Vec<u32>,
    edges: Vec<Edge>,
    trail: Vec<Entry>,
    /// Propagation queue and membership, reused.
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    search: RefCell<Search>,
    /// Scratch of [`SparseStn::explain`], kept between calls so it allocates nothing.
    explaining: RefCell<ExplainScratch>,
    /// Answers of [`SparseStn::distance_at_most`] searches since the last change, by pair.
    memo: RefCell<Memo>,
    /// Bumped at every change, which invalidates the memo at once.
    version: u32,
    /// Every edge posted that changed something (bounds included: from or to the origin),
    /// with its cause, for [`SparseStn::explain`].
    posted: Vec<(u32, u32, i32, Cause)>,
    /// What the edges posted now are caused by.
    cause: Cause,
}

/// A direct-mapped cache of search answers: the search layer of a node asks about the same
/// pairs many times (every critical set a pair belongs to, then its resolvers), and the
/// network does not change in between.
#[derive(Clone, Debug)]
struct Memo {
    slots: Vec<MemoSlot>,
}

#[derive(Clone, Copy, Debug, Default)]
struct MemoSlot {
    x: u32,
    y: u32,
    k: i64,
    /// `version + 1` when filled (0: empty).
    stamp: u32,
    answer: bool,
}

const MEMO_BITS: u32 = 12;

impl Memo {
    fn slot(x: u32, y: u32, k: i64) -> usize {
        let h = (u64::from(x) << 32 | u64::from(y)) ^ (k as u64).rotate_left(17);
        (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - MEMO_BITS)) as usize
    }

    fn get(&self, version: u32, x: u32, y: u32, k: i64) -> Option<bool> {
        let s = self.slots.get(Memo::slot(x, y, k))?;
        (s.stamp == version.wrapping_add(1) && s.x == x && s.y == y && s.k == k).then_some(s.answer)
    }

    fn put(&mut self, version: u32, x: u32, y: u32, k: i64, answer: bool) {
        if self.slots.is_empty() {
            self.slots = vec![MemoSlot::default(); 1 << MEMO_BITS];
        }
        self.slots[Memo::slot(x, y, k)] = MemoSlot {
            x,
            y,
            k,
            stamp: version.wrapping_add(1),
            answer,
        };
    }
}

impl SparseStn {
    /// A network with only the origin, for times in `[0, horizon]` (clamped to
    /// `[0, MAX_HORIZON]`).
    pub fn new(horizon: i64) -> SparseStn {
        SparseStn::with_capacity(horizon, 16)
    }

    /// As [`SparseStn::new`], with room for `points` time points before any reallocation.
    pub fn with_capacity(horizon: i64, points: usize) -> SparseStn {
        let mut stn = SparseStn {
            horizon: horizon.clamp(0, MAX_HORIZON) as i32,
            lb: Vec::with_capacity(points),
            ub: Vec::with_capacity(points),
            out_head: Vec::with_capacity(points),
            in_head: Vec::with_capacity(points),
            edges: Vec::with_capacity(2 * points),
            trail: Vec::new(),
            queue: VecDeque::new(),
            queued: Vec::with_capacity(points),
            search: RefCell::new(Search::default()),
            explaining: RefCell::new(ExplainScratch::default()),
            memo: RefCell::new(Memo { slots: Vec::new() }),
            version: 0,
            posted: Vec::new(),
            cause: Cause::ROOT,
        };
        stn.push_point(0);
        stn
    }

    fn push_point(&mut self, ub: i32) -> TimePoint {
        let p = self.lb.len() as u32;
        self.lb.push(0);
        self.ub.push(ub);
        self.out_head.push(NONE);
        self.in_head.push(NONE);
        self.queued.push(false);
        TimePoint(p)
    }

    /// The horizon: every point lies in `[0, horizon]`.
    pub fn horizon(&self) -> i64 {
        i64::from(self.horizon)
    }

    /// How many points, the origin included.
    pub fn len(&self) -> usize {
        self.lb.len()
    }

    /// Never true: the origin is always there.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// How many edges between points are posted (bounds are not edges).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// The earliest time of `p`.
    #[inline]
    pub fn lower(&self, p: TimePoint) -> i64 {
        i64::from(self.lb[p.0 as usize])
    }

    /// The latest time of `p`.
    #[inline]
    pub fn upper(&self, p: TimePoint) -> i64 {
        i64::from(self.ub[p.0 as usize])
    }

    /// `[lower, upper]` of `p`.
    pub fn bounds(&self, p: TimePoint) -> (i64, i64) {
        (self.lower(p), self.upper(p))
    }

    /// A new point in `[0, horizon]`, unrelated to the others.
    pub fn add_point(&mut self) -> TimePoint {
        let p = self.push_point(self.horizon);
        self.version = self.version.wrapping_add(1);
        self.trail.push(Entry::PointAdded);
        p
    }

    /// Where the trail is now.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint(self.trail.len())
    }

    /// Undoes every change since `cp`, points added included.
    pub fn restore(&mut self, cp: Checkpoint) {
        if self.trail.len() > cp.0 {
            self.version = self.version.wrapping_add(1);
        }
        while self.trail.len() > cp.0 {
            let Some(e) = self.trail.pop() else { break };
            match e {
                Entry::Lower(p, old) => self.lb[p as usize] = old,
                Entry::Upper(p, old) => self.ub[p as usize] = old,
                Entry::EdgeAdded => {
                    if let Some(e) = self.edges.pop() {
                        self.out_head[e.from as usize] = e.next_out;
                        self.in_head[e.to as usize] = e.next_in;
                    }
                }
                Entry::Posted => {
                    self.posted.pop();
                }
                Entry::PointAdded => {
                    self.lb.pop();
                    self.ub.pop();
                    self.out_head.pop();
                    self.in_head.pop();
                    self.queued.pop();
                }
            }
        }
    }

    /// The cause recorded with every constraint posted from now on.
    pub fn set_cause(&mut self, c: Cause) {
        self.cause = c;
    }

    /// Why `t(y) − t(x) ≤ d(x, y)`: calls `f` with the cause of every constraint on a
    /// shortest path from `x` to `y` (found by a label-correcting search over what was
    /// posted; the points' `[0, horizon]` bounds are the problem's own). Returns `false` when
    /// `y` cannot be reached.
    pub fn explain(&self, x: TimePoint, y: TimePoint, f: &mut dyn FnMut(Cause)) -> bool {
        let n = self.lb.len();
        let h = i64::from(self.horizon);
        let mut scratch = self.explaining.borrow_mut();
        let ExplainScratch {
            first,
            fill,
            order,
            dist,
            via,
            queued,
            queue,
        } = &mut *scratch;
        first.clear();
        first.resize(n + 1, 0);
        for &(u, _, _, _) in &self.posted {
            first[u as usize + 1] += 1;
        }
        for p in 0..n {
            first[p + 1] += first[p];
        }
        fill.clear();
        fill.extend_from_slice(first);
        order.clear();
        order.resize(self.posted.len(), 0);
        for (i, &(u, _, _, _)) in self.posted.iter().enumerate() {
            order[fill[u as usize]] = i;
            fill[u as usize] += 1;
        }
        const FAR: i64 = i64::MAX / 4;
        dist.clear();
        dist.resize(n, FAR);
        via.clear();
        via.resize(n, (usize::MAX, 0));
        queued.clear();
        queued.resize(n, false);
        queue.clear();
        dist[x.0 as usize] = 0;
        queue.push_back(x.0);
        queued[x.0 as usize] = true;
        while let Some(a) = queue.pop_front() {
            queued[a as usize] = false;
            let da = dist[a as usize];
            let mut relax = |b: u32, w: i64, by: usize| {
                if da + w < dist[b as usize] {
                    dist[b as usize] = da + w;
                    via[b as usize] = (by, a);
                    if !queued[b as usize] {
                        queued[b as usize] = true;
                        queue.push_back(b);
                    }
                }
            };
            for &i in &order[first[a as usize]..first[a as usize + 1]] {
                let (_, b, w, _) = self.posted[i];
                relax(b, i64::from(w), i);
            }
            // The problem's own bounds: every point in [0, horizon].
            if a == 0 {
                for b in 1..n as u32 {
                    relax(b, h, usize::MAX);
                }
            } else {
                relax(0, 0, usize::MAX);
            }
        }
        if dist[y.0 as usize] >= FAR {
            return false;
        }
        let mut p = y.0;
        let mut steps = 0;
        while p != x.0 && steps <= n {
            let (by, from) = via[p as usize];
            if by != usize::MAX {
                f(self.posted[by].3);
            }
            p = from;
            steps += 1;
        }
        p == x.0
    }

    /// Would `t(v) − t(u) ≤ w` keep the network consistent?
    pub fn admits_edge(&self, u: TimePoint, v: TimePoint, w: i64) -> bool {
        // Consistent unless it closes a negative cycle: unless d(v, u) < −w.
        !self.distance_at_most(v, u, w.saturating_neg().saturating_sub(1))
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
        let cp = self.checkpoint();
        let posted = (|| {
            if range.hi != INF {
                self.add_edge(x, y, range.hi)?;
            }
            if range.lo != NEG_INF {
                self.add_edge(y, x, range.lo.saturating_neg())?;
            }
            Ok(())
        })();
        if posted.is_err() {
            self.restore(cp);
        }
        posted
    }

    /// Posts `t(p) ∈ range`.
    pub fn bound(&mut self, p: TimePoint, range: Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }

    /// Posts `t(v) − t(u) ≤ w` and propagates it to every bound it moves. Refused (with the
    /// network unchanged) when it closes a negative cycle.
    pub fn add_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent> {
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
        let cp = self.checkpoint();
        self.posted.push((u.0, v.0, w, self.cause));
        self.trail.push(Entry::Posted);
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
            });
            self.out_head[u.0 as usize] = e;
            self.in_head[v.0 as usize] = e;
            self.trail.push(Entry::EdgeAdded);
            self.version = self.version.wrapping_add(1);
            self.ub[u.0 as usize].checked_add(w).is_some_and(|cand| {
                cand >= self.ub[v.0 as usize] || self.tighten_upper(v.0, cand, u.0)
            }) && self.lb[v.0 as usize].checked_sub(w).is_some_and(|cand| {
                cand <= self.lb[u.0 as usize] || self.tighten_lower(u.0, cand, v.0)
            })
        };
        if ok {
            Ok(())
        } else {
            self.restore(cp);
            Err(refuse)
        }
    }

    fn set_upper(&mut self, p: u32, value: i32) {
        self.version = self.version.wrapping_add(1);
        self.trail.push(Entry::Upper(p, self.ub[p as usize]));
        self.ub[p as usize] = value;
    }

    fn set_lower(&mut self, p: u32, value: i32) {
        self.version = self.version.wrapping_add(1);
        self.trail.push(Entry::Lower(p, self.lb[p as usize]));
        self.lb[p as usize] = value;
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

    /// The first edge leaving `p` in direction `dir` (out-edges up, in-edges down).
    fn first(&self, dir: Dir, p: u32) -> u32 {
        match dir {
            Dir::Up => self.out_head[p as usize],
            Dir::Down => self.in_head[p as usize],
        }
    }

    /// Edge `e` followed in direction `dir`: the point it reaches, its weight, the next edge.
    fn follow(&self, dir: Dir, e: u32) -> (u32, i32, u32) {
        let edge = &self.edges[e as usize];
        match dir {
            Dir::Up => (edge.to, edge.w, edge.next_out),
            Dir::Down => (edge.from, edge.w, edge.next_in),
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

    /// The tightest upper bound on `t(y) − t(x)` (exact; a bounded search when the bounds do
    /// not decide it).
    pub fn distance(&self, x: TimePoint, y: TimePoint) -> i64 {
        let via_origin = self.upper(y) - self.lower(x);
        if x == y {
            return 0;
        }
        if x == TimePoint::ORIGIN || y == TimePoint::ORIGIN {
            return via_origin;
        }
        // Reduced by the earliest solution, the path through the origin costs ub(y) − lb(y).
        let limit = via_origin + self.lower(x) - self.lower(y);
        match self.reduced_search(x, y, limit - 1) {
            Some(key) => key - self.lower(x) + self.lower(y),
            None => via_origin,
        }
    }

    /// Is `d(x, y) ≤ k`: does every solution have `t(y) − t(x) ≤ k`?
    pub fn distance_at_most(&self, x: TimePoint, y: TimePoint, k: i64) -> bool {
        if x == y {
            return k >= 0;
        }
        if self.upper(y) - self.lower(x) <= k {
            return true; // through the origin
        }
        // Both extreme solutions are solutions: d(x, y) is at least what each of them gives.
        if self.lower(y) - self.lower(x) > k || self.upper(y) - self.upper(x) > k {
            return false;
        }
        if x == TimePoint::ORIGIN || y == TimePoint::ORIGIN {
            return false; // the bounds are exact there
        }
        if let Some(answer) = self.memo.borrow().get(self.version, x.0, y.0, k) {
            return answer;
        }
        let limit = k + self.lower(x) - self.lower(y);
        let answer = self.reduced_search(x, y, limit).is_some();
        self.memo
            .borrow_mut()
            .put(self.version, x.0, y.0, k, answer);
        answer
    }

    /// The room left for `t(y) − t(x)`, as the search ranks its choices by: `None` when
    /// `t(y) ≥ t(x)` cannot hold (`d(x, y) < 0`), else the bounds' estimate `ub(y) − lb(x)`
    /// of how far apart they may be (an upper bound on `d(x, y)`, and the slack measure of
    /// Cesta, Oddi and Smith's precedence-constraint posting). Exact where no chain of edges
    /// ties the two points tighter than their bounds do; use [`SparseStn::distance`] for the exact
    /// value.
    pub fn room(&self, x: TimePoint, y: TimePoint) -> Option<i64> {
        (!self.distance_at_most(x, y, -1)).then(|| self.upper(y) - self.lower(x))
    }

    /// Dijkstra from `x` over the edges, on costs reduced by the earliest solution, looking
    /// for `y` at reduced distance at most `limit`. Pruned by the latest solution too: a point
    /// `z` is worth reaching only if `d(x, z) + ub(y) − ub(z)` can still be within the limit.
    fn reduced_search(&self, x: TimePoint, y: TimePoint, limit: i64) -> Option<i64> {
        if limit < 0 {
            return None;
        }
        let mut s = self.search.borrow_mut();
        s.begin(self.len());
        s.relax(x.0, 0);
        let lx = self.lower(x);
        let (ly, uy) = (self.lower(y), self.upper(y));
        while let Some(Reverse((key, _, p))) = s.heap.pop() {
            if s.get(p).is_some_and(|d| d < key) {
                continue; // stale
            }
            if p == y.0 {
                return Some(key);
            }
            let lp = i64::from(self.lb[p as usize]);
            let mut e = self.out_head[p as usize];
            while e != NONE {
                let Edge {
                    to, w, next_out, ..
                } = self.edges[e as usize];
                e = next_out;
                let lt = i64::from(self.lb[to as usize]);
                let next = key + i64::from(w) + lp - lt;
                if next > limit {
                    continue;
                }
                // d(x, to) + (ub(y) − ub(to)) must stay within the reduced limit too.
                let real = next - lx + lt;
                let rest = uy - i64::from(self.ub[to as usize]);
                if real + rest + lx - ly > limit {
                    continue;
                }
                s.relax(to, next);
            }
        }
        None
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
    fn undo_removes_points_and_edges_added_since_the_checkpoint() {
        let mut stn = SparseStn::with_capacity(100, 4);
        let a = stn.add_point();
        let b = stn.add_point();
        stn.constrain(a, b, Range::exact(0)).unwrap();
        let cp = stn.checkpoint();
        let more: Vec<_> = (0..20).map(|_| stn.add_point()).collect();
        stn.constrain(a, more[19], Range::new(1, 5)).unwrap();
        stn.constrain(more[19], b, Range::new(-3, 50)).unwrap();
        assert_eq!(stn.distance(a, b), 0);
        stn.restore(cp);
        assert_eq!(stn.len(), 3);
        assert_eq!(stn.edge_count(), 2);
        assert_eq!(stn.distance(a, b), 0);
        assert_eq!(stn.bounds(a), (0, 100));
    }

    #[test]
    fn a_cycle_away_from_the_origin_is_refused() {
        let mut stn = SparseStn::new(1000);
        let a = stn.add_point();
        let b = stn.add_point();
        let c = stn.add_point();
        stn.constrain(a, b, Range::new(1, 10)).unwrap();
        stn.constrain(b, c, Range::new(1, 10)).unwrap();
        let before = stn.checkpoint();
        assert!(stn.constrain(c, a, Range::new(-1, 100)).is_err());
        assert_eq!(stn.checkpoint(), before, "nothing left behind");
        assert!(stn.constrain(c, a, Range::new(-20, 100)).is_ok());
        assert_eq!(stn.distance(a, c), 20);
        assert_eq!(stn.distance(c, a), -2);
    }
}
