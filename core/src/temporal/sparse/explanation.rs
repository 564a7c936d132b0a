//! Why a distance holds: the constraints posted, each with its cause, and the search that
//! names the causes along a shortest path.

use std::cmp::Reverse;

use super::search::Search;
use super::{SparseStn, NONE};
use crate::temporal::stn::{Cause, TimePoint};

/// Reused space of [`SparseStn::explain`]'s search.
#[derive(Clone, Debug, Default)]
pub(super) struct ExplainScratch {
    search: Search,
    /// Per point reached: the posted constraint it was reached by ([`NONE`]: a bound of the
    /// problem's own), and from where.
    via: Vec<(u32, u32)>,
}

/// A constraint recorded for [`SparseStn::explain`]: `t(to) − t(from) ≤ w`, linked into
/// its tail's list.
#[derive(Clone, Copy, Debug)]
pub(super) struct Posted {
    pub(super) to: u32,
    pub(super) w: i32,
    pub(super) cause: Cause,
    /// The tail's previous constraint, or [`NONE`].
    pub(super) next: u32,
}

impl SparseStn {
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
}
