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
//! Pairwise questions ("is `d(x, y) ≤ k`?", which the search asks about every pair that may
//! conflict at every node) are answered, cheapest first, by:
//! - the bounds: the path through the origin gives `d(x, y) ≤ ub(y) − lb(x)`, and every
//!   solution gives a lower bound on `d(x, y)`, the earliest and the latest among them;
//! - a few more solutions kept as witnesses ([`WITNESSES`]): each new constraint moves their
//!   points only as far as it must, and one at a time they are scattered afresh, so points
//!   that nothing relates lie apart in them;
//! - the answer found before, while the edges it saw are all still there and no edge posted
//!   since can open a path short enough (the memo);
//! - and last a bounded search: A* over the edges from `x`, guided and pruned by the least
//!   distance to `y` that the kept solutions allow.
//!
//! [`SparseStn::apart`] tells which kept solution showed a "no", and the network stamps each
//! point when it moves in any of them, and a witness as a whole when it is scattered afresh
//! ([`super::moves`]): a caller that keeps the answer knows when it must ask again.
//!
//! Memory follows what is posted: a few words per point and per edge (and a row per landmark,
//! of which there are a few dozen at most), never a matrix.
//! Undo is the [`Backtrack`] of [`crate::backtrack`]: restoring a saved [`Level`] pops the
//! trail back to it, so undo costs what the changes cost. The witnesses are not on the trail: taking constraints away leaves every solution
//! one. Time points are dense `u32` ids; point 0 is
//! the origin, and every point lies in `[0, horizon]`, so every distance fits an `i32`.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use super::allen::{Range, INF, NEG_INF};
use super::landmarks::{Landmarks, Side, FAR};
use super::moves::{Apart, Lane, Moves, Tick};
use super::stn::{Cause, Inconsistent, TimePoint, MAX_HORIZON};
use crate::backtrack::{Backtrack, Level, Trail};

mod probe;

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
    /// Unique over the network's life (see [`Memo`]).
    serial: u64,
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
    /// A constraint recorded for [`SparseStn::explain`], out of this point.
    Posted(u32),
    /// Landmark `.0`'s distance on side `.1` for point `.2` was `.3`.
    Reach(u32, Side, u32, i32),
}

/// How many solutions the network keeps besides its two extreme ones (earliest and latest).
/// Each is a schedule of every point that satisfies every constraint, so the difference it
/// gives between two points is a lower bound on their distance: a witness where `y` is more
/// than `k` after `x` answers "is `d(x, y) ≤ k`?" with no at once. Points start at
/// scattered places in their range, so points nothing relates tend to lie apart.
pub const WITNESSES: usize = 8;

/// After how many edges posted one witness is scattered afresh ([`SparseStn::rescatter`]).
const RESCATTER: u32 = 64;

/// A witness scattered afresh puts the points of each run of `2^SCATTER_BLOCK` consecutive
/// ones at the same fraction of their ranges ([`SparseStn::rescatter`]).
const SCATTER_BLOCK: u32 = 4;

/// Where point `p` goes in a witness scattered with `seed`, within room `[0, hi]`: a hash of
/// both (SplitMix64), spread over the room.
fn scattered(p: u32, seed: u64, hi: i32) -> i32 {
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

/// Scratch space of the distance searches, kept between calls so they allocate nothing.
#[derive(Clone, Debug, Default)]
struct Search {
    /// Best distance found per point, valid where `seen[p] == generation`, and the key it
    /// was queued with.
    dist: Vec<i64>,
    keys: Vec<i64>,
    seen: Vec<u32>,
    generation: u32,
    /// `(key, newest first, point)`: among equal keys the newest push goes first, so a search
    /// follows a chain of tight edges to its end before it widens.
    heap: BinaryHeap<Reverse<(i64, Reverse<u32>, u32)>>,
    pushes: u32,
}

impl Search {
    /// Starts a new search over `n` points.
    fn begin(&mut self, n: usize) {
        if self.seen.len() < n {
            self.seen.resize(n, 0);
            self.dist.resize(n, 0);
            self.keys.resize(n, 0);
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

    /// The distance of `p` if `key`, just popped, is the key it is queued with now (else the
    /// entry is stale).
    fn current(&self, p: u32, key: i64) -> Option<i64> {
        self.get(p).filter(|_| self.keys[p as usize] == key)
    }

    /// Records distance `d` for `p`, queued by `key`, when it improves on what `p` has;
    /// returns whether it did.
    fn relax(&mut self, p: u32, d: i64, key: i64) -> bool {
        if self.get(p).is_some_and(|old| old <= d) {
            return false;
        }
        self.seen[p as usize] = self.generation;
        self.dist[p as usize] = d;
        self.keys[p as usize] = key;
        self.pushes = self.pushes.wrapping_add(1);
        self.heap.push(Reverse((key, Reverse(self.pushes), p)));
        true
    }
}

/// Reused space of [`SparseStn::explain`]'s search.
#[derive(Clone, Debug, Default)]
struct ExplainScratch {
    search: Search,
    /// Per point reached: the posted constraint it was reached by ([`NONE`]: a bound of the
    /// problem's own), and from where.
    via: Vec<(u32, u32)>,
}

/// A constraint recorded for [`SparseStn::explain`]: `t(to) − t(from) ≤ w`, linked into
/// its tail's list.
#[derive(Clone, Copy, Debug)]
struct Posted {
    to: u32,
    w: i32,
    cause: Cause,
    /// The tail's previous constraint, or [`NONE`].
    next: u32,
}

/// Saving and restoring every change: points, edges, bounds and the landmarks' reach (the
/// witnesses are not restored: taking constraints away leaves every solution one).
impl Backtrack for SparseStn {
    fn save_state(&mut self) -> Level {
        self.trail.save_state()
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
    }

    fn restore_last(&mut self) {
        if let Some(n) = self.num_saved().checked_sub(1) {
            self.restore(Level::new(n));
        }
    }

    /// One undo back to `level`, however many saves it drops (the moves advance once).
    fn restore(&mut self, level: Level) {
        if let Some(to) = self.trail.drop_saves_from(level) {
            self.undo_to(to);
        }
    }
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
    trail: Trail<Entry>,
    /// Propagation queue and membership, reused.
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    search: RefCell<Search>,
    /// Scratch of [`SparseStn::explain`], kept between calls so it allocates nothing.
    explaining: RefCell<ExplainScratch>,
    /// Per point: its time in each witness solution (see [`WITNESSES`]), when the network
    /// keeps them ([`SparseStn::witnessed`]; else empty). Not on the trail: a solution stays
    /// one when constraints are taken away.
    witness: Vec<[i32; WITNESSES]>,
    witnessed: bool,
    /// Distances to and from a few points, when witnessed (see [`Landmarks`]).
    landmarks: Landmarks,
    /// Edges to post before the next [`SparseStn::rescatter`], and how many were done.
    scatter_in: u32,
    scatters: u64,
    /// Answers of [`SparseStn::distance_at_most`] searches, by pair.
    memo: RefCell<Memo>,
    /// Searches from the newest edge, for [`SparseStn::apart_after_newest`].
    probe: RefCell<probe::Probe>,
    /// The serial the next edge gets.
    next_serial: u64,
    /// Every edge posted that changed something (bounds included: from or to the origin),
    /// with its cause, for [`SparseStn::explain`].
    posted: Vec<Posted>,
    /// Per point: its last constraint in `posted`, or [`NONE`].
    posted_head: Vec<u32>,
    /// What the edges posted now are caused by.
    cause: Cause,
    /// When each point last moved in a kept solution (see [`Moves`]).
    moves: Moves,
}

/// A direct-mapped cache of search answers, kept across changes.
///
/// An answer is a property of the edges alone (the bounds only prune the search), and the
/// edges are a stack: each is given a serial number never used again, so the serial of the
/// last edge an answer saw tells whether every edge it saw is still there. A path found
/// stays a path while they are. "No path" is checked again against each edge posted since:
/// a new path through `u → v` would be at least `d(x, u) + w + d(v, y)`, which the bounds
/// bound from below; when that exceeds `k` for every new edge, the answer stands.
#[derive(Clone, Debug)]
struct Memo {
    slots: Vec<MemoSlot>,
}

#[derive(Clone, Copy, Debug, Default)]
struct MemoSlot {
    x: u32,
    y: u32,
    k: i64,
    /// How many edges there were when the answer was found or last confirmed (0: none).
    edges: u32,
    /// The serial of the last of them (0 with no edges; serials start at 1).
    serial: u64,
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

impl Memo {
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
            trail: Trail::default(),
            queue: VecDeque::new(),
            queued: Vec::with_capacity(points),
            search: RefCell::new(Search::default()),
            explaining: RefCell::new(ExplainScratch::default()),
            memo: RefCell::new(Memo { slots: Vec::new() }),
            probe: RefCell::default(),
            next_serial: 1,
            posted: Vec::new(),
            posted_head: Vec::with_capacity(points),
            witness: Vec::new(),
            witnessed: false,
            landmarks: Landmarks::default(),
            scatter_in: RESCATTER,
            scatters: 0,
            cause: Cause::ROOT,
            moves: Moves::default(),
        };
        stn.push_point(0);
        stn
    }

    fn push_point(&mut self, ub: i32) -> TimePoint {
        let p = self.lb.len() as u32;
        self.moves.advance();
        self.moves.push_point();
        self.lb.push(0);
        self.ub.push(ub);
        self.out_head.push(NONE);
        self.in_head.push(NONE);
        self.posted_head.push(NONE);
        if self.witnessed {
            self.witness
                .push(std::array::from_fn(|i| scattered(p, i as u64, ub)));
            self.landmarks.add_point(p);
        }
        self.queued.push(false);
        TimePoint(p)
    }

    /// As [`SparseStn::with_capacity`], keeping witness solutions ([`WITNESSES`]) and
    /// landmarks (distances to and from a few points): each constraint posted costs a little more, and most
    /// pairwise questions are answered from them at once. For a network asked about many
    /// pairs (the planner's).
    pub fn witnessed(horizon: i64, points: usize) -> SparseStn {
        let mut stn = SparseStn::with_capacity(horizon, points);
        stn.witnessed = true;
        stn.witness.reserve(points);
        stn.witness.push([0; WITNESSES]);
        stn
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
        self.trail.push(Entry::PointAdded);
        p
    }

    /// How many changes the trail holds: equal before and after a call that left the network
    /// as it was.
    pub fn changes(&self) -> usize {
        self.trail.len()
    }

    /// Undoes every change after the first `to` on the trail, points added included: a
    /// restore, or a change of its own taken back when it failed half-way.
    fn undo_to(&mut self, to: usize) {
        self.moves.advance();
        while let Some(e) = self.trail.pop_above(to) {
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

    /// The cause recorded with every constraint posted from now on.
    pub fn set_cause(&mut self, c: Cause) {
        self.cause = c;
    }

    /// The cause recorded with constraints posted now.
    pub fn cause(&self) -> Cause {
        self.cause
    }

    /// Why `t(y) − t(x) ≤ d(x, y)`: calls `f` with the cause of every constraint on a
    /// shortest path from `x` to `y` (found by Dijkstra over what was posted, on costs
    /// reduced by the earliest solution, which every posted constraint satisfies; the points'
    /// `[0, horizon]` bounds are the problem's own). Returns `false` when `y` cannot be
    /// reached.
    pub fn explain(&self, x: TimePoint, y: TimePoint, f: &mut dyn FnMut(Cause)) -> bool {
        self.explain_at_most(x, y, i64::MAX, f)
    }

    /// As [`SparseStn::explain`], knowing that `d(x, y) ≤ k`: the search leaves out every
    /// point farther than that (on reduced costs, which only grow along a path, no shortest
    /// path to `y` goes through one), the same path found with less of the network looked at
    /// (the points' horizon bounds, which the origin offers every point, mostly). Should `k`
    /// be wrong, the whole search is made. `k` is first bounded by the path through the
    /// origin, `ub(y) − lb(x)`.
    pub fn explain_at_most(
        &self,
        x: TimePoint,
        y: TimePoint,
        k: i64,
        f: &mut dyn FnMut(Cause),
    ) -> bool {
        // The path through the origin bounds d(x, y) too: the tighter bound leaves more out
        // and the search finds the same path (every point it leaves out would be looked at
        // only after y).
        let k = k.min(self.upper(y) - self.lower(x));
        let reach =
            k.saturating_add(i64::from(self.lb[x.0 as usize]) - i64::from(self.lb[y.0 as usize]));
        if self.explain_within(x, y, reach, f) {
            return true;
        }
        reach != i64::MAX && self.explain_within(x, y, i64::MAX, f)
    }

    /// [`SparseStn::explain`]'s search, through points at reduced distance `reach` at most.
    fn explain_within(
        &self,
        x: TimePoint,
        y: TimePoint,
        reach: i64,
        f: &mut dyn FnMut(Cause),
    ) -> bool {
        let n = self.lb.len();
        let h = i64::from(self.horizon);
        let mut scratch = self.explaining.borrow_mut();
        let ExplainScratch { search, via } = &mut *scratch;
        search.begin(n);
        if via.len() < n {
            via.resize(n, (NONE, NONE));
        }
        let lb = |p: u32| i64::from(self.lb[p as usize]);
        search.relax(x.0, 0, 0);
        via[x.0 as usize] = (NONE, NONE);
        let mut found = false;
        while let Some(Reverse((key, _, a))) = search.heap.pop() {
            if search.current(a, key).is_none() {
                continue; // stale
            }
            if a == y.0 {
                found = true;
                break;
            }
            let mut relax = |b: u32, w: i64, by: u32| {
                let reduced = key + w + lb(a) - lb(b);
                if reduced <= reach && search.relax(b, reduced, reduced) {
                    via[b as usize] = (by, a);
                }
            };
            let mut c = self.posted_head[a as usize];
            while c != NONE {
                let Posted { to, w, next, .. } = self.posted[c as usize];
                relax(to, i64::from(w), c);
                c = next;
            }
            // The problem's own bounds: every point in [0, horizon].
            if a == 0 {
                for b in 1..n as u32 {
                    relax(b, h, NONE);
                }
            } else {
                relax(0, 0, NONE);
            }
        }
        if !found {
            return false;
        }
        let mut p = y.0;
        let mut steps = 0;
        while p != x.0 && steps <= n {
            let (by, from) = via[p as usize];
            if by != NONE {
                f(self.posted[by as usize].cause);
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
        let at = self.trail.len();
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
            self.undo_to(at);
        }
        posted
    }

    /// Posts `t(p) ∈ range`.
    pub fn bound(&mut self, p: TimePoint, range: Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }

    /// Posts `t(v) − t(u) ≤ w` and propagates it to every bound it moves (and the witnesses). Refused (with the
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
        let at = self.trail.len();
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
                serial: self.next_serial,
            });
            self.next_serial += 1;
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
                self.repair_witnesses(at, v.0);
                self.scatter_in -= 1;
                if self.scatter_in == 0 {
                    self.scatter_in = RESCATTER;
                    self.rescatter();
                }
            }
            Ok(())
        } else {
            self.undo_to(at);
            Err(refuse)
        }
    }

    /// Brings the witness solutions back to solutions after a constraint was posted: every
    /// point whose bounds moved (the trail since `from`) is put back in its bounds, and then
    /// points are moved earlier, never later, until every edge holds again (into `head`, the
    /// new edge's head, and out of every point moved earlier). Moving earlier never passes a
    /// point's earliest time, which is itself a solution, so this always ends with a solution.
    fn repair_witnesses(&mut self, from: usize, head: u32) {
        let end = self.trail.len();
        self.queue.clear();
        for t in from..end {
            let p = match self.trail.events()[t] {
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
    /// the edges `dir` follows (a queue, Bellman–Ford order; the network has no negative
    /// cycle, so it ends).
    fn reach(&mut self, l: usize, side: Side, dir: Dir, start: u32, value: i32) {
        let old = self.landmarks.set(l, side, start, value);
        self.trail.push(Entry::Reach(l as u32, side, start, old));
        self.queue.clear();
        self.queue.push_back(start);
        self.queued[start as usize] = true;
        while let Some(p) = self.queue.pop_front() {
            self.queued[p as usize] = false;
            let here = self.landmarks.get(l, side, p);
            let mut e = self.first(dir, p);
            while e != NONE {
                let (q, w, next) = self.follow(dir, e);
                e = next;
                let cand = here.saturating_add(w);
                if cand < self.landmarks.get(l, side, q) {
                    let old = self.landmarks.set(l, side, q, cand);
                    self.trail.push(Entry::Reach(l as u32, side, q, old));
                    if !self.queued[q as usize] {
                        self.queued[q as usize] = true;
                        self.queue.push_back(q);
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
    fn rescatter(&mut self) {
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

    fn set_upper(&mut self, p: u32, value: i32) {
        self.trail.push(Entry::Upper(p, self.ub[p as usize]));
        self.ub[p as usize] = value;
        self.moves.moved(p);
    }

    fn set_lower(&mut self, p: u32, value: i32) {
        self.trail.push(Entry::Lower(p, self.lb[p as usize]));
        self.lb[p as usize] = value;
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
        self.path_search(x, y, via_origin - 1).unwrap_or(via_origin)
    }

    /// Is `d(x, y) ≤ k`: does every solution have `t(y) − t(x) ≤ k`?
    pub fn distance_at_most(&self, x: TimePoint, y: TimePoint, k: i64) -> bool {
        self.apart(x, y, k).is_none()
    }

    /// As [`SparseStn::distance_at_most`], the other way round and with the evidence:
    /// `None` when every solution has `t(y) − t(x) ≤ k`, else what showed one that does not
    /// (a kept solution, which stands while `x` and `y` do not move in it: [`SparseStn::unmoved`]).
    pub fn apart(&self, x: TimePoint, y: TimePoint, k: i64) -> Option<Apart> {
        if let Some(shown) = self.apart_shown(x, y, k) {
            return shown;
        }
        self.apart_searched(x, y, k, None)
    }

    /// [`SparseStn::apart`] where the bounds and the kept solutions do not decide it: the
    /// memo, else the landmarks or a search (`through`, if given, tried before them).
    fn apart_searched(
        &self,
        x: TimePoint,
        y: TimePoint,
        k: i64,
        through: Option<&RefCell<probe::Probe>>,
    ) -> Option<Apart> {
        let holds = match self.remembered(x.0, y.0, k) {
            Some(answer) => answer,
            None => {
                let answer = through.is_some_and(|p| p.borrow_mut().shows_within(self, x, y, k))
                    || (self.witnessed && self.landmarks.within(x.0, y.0, k))
                    || self.path_search(x, y, k).is_some();
                self.remember(x.0, y.0, k, answer);
                answer
            }
        };
        (!holds).then_some(Apart::Searched)
    }

    /// As [`SparseStn::apart`], for a question about what the newest edge may have settled:
    /// unless the memo knows, a path through it is looked for first, by two searches from its
    /// ends that the next such question goes on with (`probe.rs`), and only then one from `x`.
    pub fn apart_after_newest(&self, x: TimePoint, y: TimePoint, k: i64) -> Option<Apart> {
        if let Some(shown) = self.apart_shown(x, y, k) {
            return shown;
        }
        self.apart_searched(x, y, k, Some(&self.probe))
    }

    /// [`SparseStn::apart`] where the bounds and the kept solutions decide it, with no
    /// search and no memo: `None` when they do not.
    #[inline(always)]
    pub fn apart_shown(&self, x: TimePoint, y: TimePoint, k: i64) -> Option<Option<Apart>> {
        if x == y {
            return Some((k < 0).then_some(Apart::In(Lane::Earliest)));
        }
        if self.upper(y) - self.lower(x) <= k {
            return Some(None); // through the origin
        }
        // Both extreme solutions are solutions: d(x, y) is at least what each of them gives.
        if self.lower(y) - self.lower(x) > k {
            return Some(Some(Apart::In(Lane::Earliest)));
        }
        if self.upper(y) - self.upper(x) > k {
            return Some(Some(Apart::In(Lane::Latest)));
        }
        if x == TimePoint::ORIGIN || y == TimePoint::ORIGIN {
            // The bounds are exact there (and shown above: the origin is at 0 in both).
            let lane = if y == TimePoint::ORIGIN {
                Lane::Earliest
            } else {
                Lane::Latest
            };
            return Some(Some(Apart::In(lane)));
        }
        if self.witnessed && self.witnessed_apart(x.0, y.0) > k {
            let (wx, wy) = (&self.witness[x.0 as usize], &self.witness[y.0 as usize]);
            let i = (0..WITNESSES).find(|&i| i64::from(wy[i] - wx[i]) > k);
            return Some(Some(Apart::In(Lane::Witness(i.unwrap_or(0) as u8))));
        }
        None
    }

    /// The tick now: a point [`SparseStn::unmoved`] since it has not moved in any kept
    /// solution since this moment.
    pub fn now(&self) -> Tick {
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

    /// How many edges there are and the serial of the last (0 with none).
    fn edge_top(&self) -> (u32, u64) {
        let n = self.edges.len();
        (n as u32, self.edges.last().map_or(0, |e| e.serial))
    }

    /// The most `t(q) − t(p)` in a witness (a lower bound on `d(p, q)`; the network keeps
    /// witnesses). Every time lies in `[0, horizon]`, so no difference overflows; the
    /// differences are taken whole, which the compiler makes one vector operation.
    #[inline]
    fn witnessed_apart(&self, p: u32, q: u32) -> i64 {
        let (wp, wq) = (&self.witness[p as usize], &self.witness[q as usize]);
        let mut most = i32::MIN;
        for i in 0..WITNESSES {
            most = most.max(wq[i] - wp[i]);
        }
        i64::from(most)
    }

    /// A lower bound on `d(p, q)` from the two extreme solutions and the witnesses.
    #[inline]
    fn at_least(&self, p: u32, q: u32) -> i64 {
        if p == q {
            return 0;
        }
        let by_bounds = {
            let (p, q) = (p as usize, q as usize);
            (self.lb[q] - self.lb[p]).max(self.ub[q] - self.ub[p])
        };
        if self.witnessed {
            i64::from(by_bounds).max(self.witnessed_apart(p, q))
        } else {
            i64::from(by_bounds)
        }
    }

    /// The cached answer to "is `d(x, y) ≤ k`?", if it still holds (see [`Memo`]).
    fn remembered(&self, x: u32, y: u32, k: i64) -> Option<bool> {
        let mut memo = self.memo.borrow_mut();
        let slot = memo.slot(x, y, k)?;
        if !slot.filled || slot.x != x || slot.y != y || slot.k != k {
            return None;
        }
        let seen = slot.edges as usize;
        let intact =
            seen <= self.edges.len() && (seen == 0 || self.edges[seen - 1].serial == slot.serial);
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
        (slot.edges, slot.serial) = self.edge_top();
        slot.points = self.lb.len() as u32;
        Some(false)
    }

    fn remember(&self, x: u32, y: u32, k: i64, answer: bool) {
        let (edges, serial) = self.edge_top();
        let mut memo = self.memo.borrow_mut();
        memo.fit(self.lb.len());
        if let Some(slot) = memo.slot(x, y, k) {
            *slot = MemoSlot {
                x,
                y,
                k,
                edges,
                serial,
                points: self.lb.len() as u32,
                filled: true,
                answer,
            };
        }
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

    /// The length of a shortest path of edges from `x` to `y` if one is at most `k` long:
    /// A* over the edges, guided by the least distance to `y` every solution kept allows
    /// ([`SparseStn::at_least`]: consistent, since each solution satisfies every edge), which
    /// also prunes every point from which `y` cannot be reached within `k`.
    fn path_search(&self, x: TimePoint, y: TimePoint, k: i64) -> Option<i64> {
        let h = |p: u32| self.at_least(p, y.0);
        if h(x.0) > k {
            return None;
        }
        let mut s = self.search.borrow_mut();
        s.begin(self.len());
        s.relax(x.0, 0, h(x.0));
        while let Some(Reverse((key, _, p))) = s.heap.pop() {
            let Some(g) = s.current(p, key) else {
                continue; // stale
            };
            if p == y.0 {
                return Some(g);
            }
            let mut e = self.first(Dir::Up, p);
            while e != NONE {
                let (to, w, next_e) = self.follow(Dir::Up, e);
                e = next_e;
                let next = g + i64::from(w);
                let key = next + h(to);
                if key <= k {
                    s.relax(to, next, key);
                }
            }
        }
        None
    }

    /// The bytes its points, edges and undo trail use.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.lb.len() * (5 * size_of::<u32>() + 1)
            + self.witness.len() * size_of::<[i32; WITNESSES]>()
            + self.edges.len() * size_of::<Edge>()
            + self.trail.len() * size_of::<Entry>()
            + self.posted.len() * size_of::<Posted>()
            + self.memo.borrow().slots.len() * size_of::<MemoSlot>()
            + self.landmarks.bytes()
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
        within && along && self.witness[0] == [0; WITNESSES]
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

    /// The earliest-time solution: every point at its lower bound (a solution of any
    /// consistent network).
    pub fn earliest(&self, p: TimePoint) -> i64 {
        self.lower(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::temporal::conformance::{floyd_warshall, ops, Op};
    use proptest::prelude::*;

    /// Every kept solution of `stn`, by point: what [`Apart::In`] may point at.
    fn lanes(stn: &SparseStn) -> Vec<Lane> {
        let mut v = vec![Lane::Earliest, Lane::Latest];
        if stn.witnessed {
            v.extend((0..WITNESSES as u8).map(Lane::Witness));
        }
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// `apart` (and `apart_after_newest`) says "no" exactly when the reference distance
        /// exceeds `k`, and the kept solution it names shows it; a point whose place in a
        /// kept solution changed is never reported unmoved.
        #[test]
        fn evidence_shows_the_answer_and_every_move_is_stamped(
            n0 in 2usize..10,
            script in ops(30),
            witnessed: bool,
        ) {
            let h = 50;
            let mut stn = if witnessed {
                SparseStn::witnessed(h, 3)
            } else {
                SparseStn::with_capacity(h, 3)
            };
            for _ in 1..n0 {
                stn.add_point();
            }
            let mut edges: Vec<(usize, usize, i64)> = Vec::new();
            let mut saved: Vec<(Level, usize)> = Vec::new();
            for op in &script {
                let tick = stn.now();
                let before: Vec<Vec<i64>> = (0..stn.len())
                    .map(|p| lanes(&stn).iter().map(|&l| stn.in_lane(TimePoint(p as u32), l)).collect())
                    .collect();
                let n = stn.len();
                match *op {
                    Op::AddPoint => {
                        stn.add_point();
                    }
                    Op::Edge(u, v, w) => {
                        let (u, v) = (u % n, v % n);
                        if stn.add_edge(TimePoint(u as u32), TimePoint(v as u32), w).is_ok() {
                            edges.push((u, v, w));
                        }
                    }
                    Op::Checkpoint => saved.push((stn.save_state(), edges.len())),
                    Op::Restore => {
                        if let Some((cp, len)) = saved.pop() {
                            stn.restore(cp);
                            edges.truncate(len);
                        }
                    }
                }
                for (p, was) in before.iter().enumerate().take(stn.len()) {
                    let p = TimePoint(p as u32);
                    for (&lane, &old) in lanes(&stn).iter().zip(was) {
                        if stn.in_lane(p, lane) != old {
                            prop_assert!(!stn.unmoved(p, lane, tick), "{:?} moved in {:?}", p, lane);
                        }
                    }
                }
                let Some(d) = floyd_warshall(stn.len(), h, &edges) else {
                    return Err(TestCaseError::fail("the kept edges are inconsistent"));
                };
                for (i, row) in d.iter().enumerate() {
                    for (j, &dij) in row.iter().enumerate() {
                        let (x, y) = (TimePoint(i as u32), TimePoint(j as u32));
                        for k in [dij - 1, dij] {
                            // (Asked first, before a search from x fills the memo: the
                            // searches through the newest edge decide it.)
                            let after_newest = stn.apart_after_newest(x, y, k).is_some();
                            prop_assert_eq!(after_newest, dij > k, "through the newest edge");
                            let got = stn.apart(x, y, k);
                            prop_assert_eq!(got.is_some(), dij > k);
                            if let Some(Apart::In(lane)) = got {
                                prop_assert!(stn.in_lane(y, lane) - stn.in_lane(x, lane) > k);
                            }
                        }
                    }
                }
            }
        }
    }
    #[test]
    fn restore_removes_points_and_edges_added_since_the_save() {
        let mut stn = SparseStn::with_capacity(100, 4);
        let a = stn.add_point();
        let b = stn.add_point();
        stn.constrain(a, b, Range::exact(0)).unwrap();
        let cp = stn.save_state();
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
        let before = stn.changes();
        assert!(stn.constrain(c, a, Range::new(-1, 100)).is_err());
        assert_eq!(stn.changes(), before, "nothing left behind");
        assert!(stn.constrain(c, a, Range::new(-20, 100)).is_ok());
        assert_eq!(stn.distance(a, c), 20);
        assert_eq!(stn.distance(c, a), -2);
    }

    #[test]
    fn an_explanation_within_a_known_distance_names_what_the_whole_search_names() {
        // A chain a -> b -> c of causes 1 and 2, and a looser way round through d (cause 3).
        let mut stn = SparseStn::witnessed(1000, 8);
        let p: Vec<_> = (0..4).map(|_| stn.add_point()).collect();
        let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
        for (x, y, r, cause) in [
            (a, b, Range::new(3, 10), 1),
            (b, c, Range::new(4, 10), 2),
            (a, d, Range::new(0, 5), 3),
            (d, c, Range::new(0, 5), 3),
        ] {
            stn.set_cause(Cause(cause));
            assert!(stn.constrain(x, y, r).is_ok());
        }
        // d(c, a) = -7: a is at least 7 before c.
        assert_eq!(stn.distance(c, a), -7);
        let causes = |k: i64| {
            let mut out = Vec::new();
            let found = stn.explain_at_most(c, a, k, &mut |x| out.push(x.0));
            out.sort_unstable();
            (found, out)
        };
        let mut whole = Vec::new();
        assert!(stn.explain(c, a, &mut |x| whole.push(x.0)));
        whole.sort_unstable();
        assert_eq!(whole, vec![1, 2]);
        assert_eq!(causes(-1), (true, whole.clone()), "within a true bound");
        assert_eq!(
            causes(-7),
            (true, whole.clone()),
            "within the distance itself"
        );
        assert_eq!(causes(-8), (true, whole), "a wrong bound: the whole search");
    }
}
