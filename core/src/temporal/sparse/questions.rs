//! The pairwise questions: distances and "is `d(x, y) ≤ k`?", answered by the bounds, the
//! kept solutions, the memo, the landmarks or a bounded search, cheapest first.

use std::cell::RefCell;
use std::cmp::Reverse;

use super::{probe, Dir, SparseStn, NONE, WITNESSES};
use crate::temporal::moves::{Apart, Lane};
use crate::temporal::stn::TimePoint;

impl SparseStn {
    /// Would `t(v) − t(u) ≤ w` keep the network consistent?
    pub fn admits_edge(&self, u: TimePoint, v: TimePoint, w: i64) -> bool {
        // Consistent unless it closes a negative cycle: unless d(v, u) < −w.
        !self.distance_at_most(v, u, w.saturating_neg().saturating_sub(1))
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

    /// A lower bound on `d(x, y)`, the most `t(y) − t(x)` in a solution the network keeps
    /// (the two extreme ones and the witnesses): no search. A path through an edge
    /// `u → v` of weight `w` is at least `distance_at_least(x, u) + w + distance_at_least(v, y)`
    /// long.
    #[inline]
    pub fn distance_at_least(&self, x: TimePoint, y: TimePoint) -> i64 {
        self.at_least(x.0, y.0)
    }

    /// A lower bound on `d(p, q)` from the two extreme solutions and the witnesses.
    #[inline]
    pub(super) fn at_least(&self, p: u32, q: u32) -> i64 {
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
}
