//! Which answers about a resource set's pairs the edges posted since the last refresh may
//! have changed.
//!
//! Every question a refresh or a survey asks about a pair is "is `d(x, y) > k`?" for one of
//! four points of each member: may the two jobs overlap (`x` the start of one's part that
//! counts, `y` the end of the other's, `k = 0`), may one job end before the other starts (`x`
//! the end of the one, `y` the start of the other, `k = −1`). Between two refreshes with no
//! restore, constraints are only added: a "no" stays a no, and a "yes" turns into a no only
//! through the bounds (checked again at once) or a path through an edge posted since, `x → u`,
//! `u → v` new, `v → y`. Each such path is at least `d(x, u) + w + d(v, y)` long, which the
//! solutions the network keeps bound from below ([`SparseStn::distance_at_least`]). So per new
//! edge it is enough to know which points could start such a path short enough with the best
//! end any point could give it, and which could end one: a question about two points that are
//! not both marked stands. The marks cost a few lower bounds per point and new edge, where
//! asking again cost a question per pair.

use crate::temporal::moves::Tick;
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::TimePoint;

/// The most edges posted since the last refresh for which marks are made; beyond, every
/// answer is asked again (as after a restore).
const MOST_EDGES: usize = 256;

/// The largest `k` the questions ask about (`k = 0` for overlaps, `−1` for orders): the marks
/// are made for it, which covers the others.
const MOST_K: i64 = 0;

/// The four points of a member that questions are about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct MemberPoints {
    /// The start of its job's part that counts (an overlap's `x`).
    pub(super) span_start: TimePoint,
    /// The end of its job (an order's `x`, the job before).
    pub(super) job_end: TimePoint,
    /// The end of its job's part that counts (an overlap's `y`).
    pub(super) span_end: TimePoint,
    /// The start of its job (an order's `y`, the job after).
    pub(super) job_start: TimePoint,
}

/// Per member of the set being refreshed: whether each of its points may be on a path
/// through a new edge short enough to change an answer.
#[derive(Clone, Debug, Default)]
pub(super) struct Openings {
    /// Per member: its points if they are those its answers were about ([`Openings::find`]).
    points: Vec<Option<MemberPoints>>,
    /// Per member: may a new path start at `span_start`, at `job_end`; end at `span_end`, at
    /// `job_start`.
    marks: Vec<[bool; 4]>,
    /// Whether the answers of the last refresh may be kept at all (no restore since, not too
    /// many edges).
    usable: bool,
    /// Per member, for the edge being marked: the lower bounds from its `x` points to the
    /// edge's tail and from the edge's head to its `y` points, in the order of `marks`
    /// (reused buffer).
    least: Vec<[i64; 4]>,
}

impl Openings {
    /// Marks the members' points for the edges `stn` posted since `since`, the last refresh
    /// (`hold`: no restore went back past it since). `points` gives, per member, its points
    /// if they are the ones the answers kept about it were about.
    pub(super) fn find(
        &mut self,
        stn: &SparseStn,
        since: Tick,
        hold: bool,
        points: impl Iterator<Item = Option<MemberPoints>>,
    ) {
        self.points.clear();
        self.points.extend(points);
        self.marks.clear();
        self.marks.resize(self.points.len(), [false; 4]);
        self.usable = false;
        if !hold {
            return; // points and edges may not be the ones the answers saw
        }
        let mut n = 0;
        for (u, v, w) in stn.edges_since(since) {
            n += 1;
            if n > MOST_EDGES {
                return;
            }
            self.mark(stn, u, v, w);
        }
        self.usable = true;
    }

    /// Marks the points that could start or end a path through `u → v` (weight `w`) short
    /// enough to change an answer, with the best other end any member gives.
    fn mark(&mut self, stn: &SparseStn, u: TimePoint, v: TimePoint, w: i64) {
        let least = |x: TimePoint, y: TimePoint| stn.distance_at_least(x, y);
        self.least.clear();
        let (mut best_start, mut best_end) = (i64::MAX, i64::MAX);
        for p in &self.points {
            let Some(p) = p else {
                self.least.push([i64::MAX; 4]);
                continue;
            };
            let l = [
                least(p.span_start, u),
                least(p.job_end, u),
                least(v, p.span_end),
                least(v, p.job_start),
            ];
            best_start = best_start.min(l[0]).min(l[1]);
            best_end = best_end.min(l[2]).min(l[3]);
            self.least.push(l);
        }
        let short = |a: i64, b: i64| a.saturating_add(w).saturating_add(b) <= MOST_K;
        if !short(best_start, best_end) {
            return; // no path through this edge is short enough
        }
        for (l, marks) in self.least.iter().zip(&mut self.marks) {
            for r in 0..2 {
                marks[r] |= short(l[r], best_end);
                marks[2 + r] |= short(best_start, l[2 + r]);
            }
        }
    }

    /// Whether the answers of the last refresh may be kept at all (no restore since, not too
    /// many edges): else no member is [settled](Openings::settled).
    #[inline]
    pub(super) fn usable(&self) -> bool {
        self.usable
    }

    /// Whether every answer kept about member `m`'s pairs stands as far as `m` is concerned:
    /// the answers may be kept, its points are those they were about, and no new edge may
    /// start or end a path at one of them. A pair of two such members needs no look, when
    /// neither has moved either.
    #[inline]
    pub(super) fn settled(&self, m: u32) -> bool {
        self.kept(m).is_some() && self.marks[m as usize] == [false; 4]
    }

    /// The points of member `m`, if its answers may be kept.
    fn kept(&self, m: u32) -> Option<&MemberPoints> {
        if !self.usable {
            return None;
        }
        self.points.get(m as usize)?.as_ref()
    }

    /// Whether what the last refresh found of "may the jobs of members `a` and `b` overlap"
    /// (yes) still holds without asking: no new edge may close either side, and the bounds
    /// still allow both (as they did, when neither member's points have moved since: `unmoved`).
    pub(super) fn still_overlap(&self, stn: &SparseStn, a: u32, b: u32, unmoved: bool) -> bool {
        let (Some(pa), Some(pb)) = (self.kept(a), self.kept(b)) else {
            return false;
        };
        let (ma, mb) = (self.marks[a as usize], self.marks[b as usize]);
        let side = |x: TimePoint, y: TimePoint, x_marked: bool, y_marked: bool| {
            !(x_marked && y_marked) && (unmoved || stn.upper(y) - stn.lower(x) > 0)
        };
        side(pa.span_start, pb.span_end, ma[0], mb[2])
            && side(pb.span_start, pa.span_end, mb[0], ma[2])
    }

    /// What the last refresh's answer `admissible` to "may the job of member `before` end
    /// before the job of member `after` starts" is now, if it can be told without asking: a
    /// no stays a no; a yes stays one while no new edge may close it and the bounds allow it
    /// (as they did, when neither member's points have moved since: `unmoved`).
    pub(super) fn order_now(
        &self,
        stn: &SparseStn,
        (before, after): (u32, u32),
        admissible: bool,
        unmoved: bool,
    ) -> Option<bool> {
        let (pb, pa) = (self.kept(before)?, self.kept(after)?);
        if !admissible {
            return Some(false);
        }
        let marked = self.marks[before as usize][1] && self.marks[after as usize][3];
        let (x, y) = (pb.job_end, pa.job_start);
        (!marked && (unmoved || stn.upper(y) - stn.lower(x) > -1)).then_some(true)
    }
}
