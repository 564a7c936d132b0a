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
//!
//! The parts: `propagation.rs` adds points and edges, propagates the bounds and keeps the
//! trail; `witnesses.rs` keeps the solutions besides the two extreme ones and when points
//! move in them; `questions.rs` answers the pairwise questions, `memo.rs` remembers their
//! answers and `search.rs` is the space their searches reuse; `explanation.rs` tells why a
//! distance holds; `probe.rs` searches from the newest edge.

use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use super::landmarks::{Landmarks, Side};
use super::moves::{Moves, Tick};
use super::stn::{Cause, TimePoint, MAX_HORIZON};
use crate::backtrack::{Backtrack, Level, Trail};
use explanation::{ExplainScratch, Posted};
use memo::{DistanceMemo, MemoSlot};
use search::Search;
use witnesses::RESCATTER;

mod explanation;
mod memo;
mod probe;
mod propagation;
mod questions;
mod search;
#[cfg(test)]
mod tests;
mod witnesses;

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
    /// When it was posted: unique over the network's life, as the clock never goes back
    /// and each edge is posted by a change of its own (see [`DistanceMemo`] and
    /// [`SparseStn::edges_since`]).
    posted: Tick,
}

/// Which bounds a propagation tightens: upper bounds along out-edges, or lower bounds along
/// in-edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dir {
    Up,
    Down,
}

/// One undoable change: twelve bytes (the trail of a long search holds millions). A bound or
/// a landmark's distance is put on the trail once between two saves, with the value it had
/// at the first ([`Trail::push_once`]); the change in progress lists the others it makes, so
/// that it can be taken back when it fails ([`SparseStn::changing`]).
#[derive(Clone, Copy, Debug)]
enum Entry {
    Lower(u32, i32),
    Upper(u32, i32),
    EdgeAdded,
    PointAdded,
    /// A constraint recorded for [`SparseStn::explain`], out of this point.
    Posted(u32),
    /// Landmark `.0`'s distance on side `.1` for point `.2` was `.3`.
    Reach(u8, Side, u32, i32),
}

const _: () = assert!(std::mem::size_of::<Entry>() == 12);

/// How many solutions the network keeps besides its two extreme ones (earliest and latest).
/// Each is a schedule of every point that satisfies every constraint, so the difference it
/// gives between two points is a lower bound on their distance: a witness where `y` is more
/// than `k` after `x` answers "is `d(x, y) ≤ k`?" with no at once. Points start at
/// scattered places in their range, so points nothing relates tend to lie apart.
pub const WITNESSES: usize = 8;

/// Saving and restoring every change: points, edges, bounds and the landmarks' reach (the
/// witnesses are not restored: taking constraints away leaves every solution one).
impl Backtrack for SparseStn {
    fn save_state(&mut self) -> Level {
        self.trail.save_state()
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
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
    /// Per point: where on the trail the old value of its lower and upper bound last went
    /// ([`Trail::push_once`]).
    lower_at: Vec<u32>,
    upper_at: Vec<u32>,
    /// Every bound and landmark distance the change in progress ([`SparseStn::constrain`],
    /// [`SparseStn::add_edge`]) moved that the trail does not hold (it holds only the first
    /// change between two saves), with its old value, oldest first: what takes the change
    /// back if it fails. With the trail since the change began, which points the witnesses
    /// must be repaired at.
    changing: Vec<Entry>,
    /// Propagation queue and membership, reused.
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    /// The landmarks' propagation heap, reused ([`SparseStn::reach`]).
    reaching: BinaryHeap<Reverse<(i64, u32)>>,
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
    memo: RefCell<DistanceMemo>,
    /// Searches from the newest edge, for [`SparseStn::apart_after_newest`].
    probe: RefCell<probe::Probe>,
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
            lower_at: Vec::with_capacity(points),
            upper_at: Vec::with_capacity(points),
            changing: Vec::new(),
            queue: VecDeque::new(),
            reaching: BinaryHeap::new(),
            queued: Vec::with_capacity(points),
            search: RefCell::new(Search::default()),
            explaining: RefCell::new(ExplainScratch::default()),
            memo: RefCell::new(DistanceMemo { slots: Vec::new() }),
            probe: RefCell::default(),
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

    /// The earliest-time solution: every point at its lower bound (a solution of any
    /// consistent network).
    pub fn earliest(&self, p: TimePoint) -> i64 {
        self.lower(p)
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

    /// The bytes its points, edges and undo trail use.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.lb.len() * (7 * size_of::<u32>() + 1)
            + self.witness.len() * size_of::<[i32; WITNESSES]>()
            + self.edges.len() * size_of::<Edge>()
            + (self.trail.len() + self.changing.capacity()) * size_of::<Entry>()
            + self.posted.len() * size_of::<Posted>()
            + self.memo.borrow().slots.len() * size_of::<MemoSlot>()
            + self.landmarks.bytes()
    }
}
