//! Distances through the newest edge: what a constraint just posted may have settled.
//!
//! The questions asked right after a constraint is posted are often about what it settled:
//! pairs of points it ordered, each by a path through it. A search per question walks the same
//! path again and again (a chain of ordered jobs, each question one job further down it);
//! instead, one search back from the new edge's tail `u` and one forward from its head `v`,
//! each resumed where the last question left it, serve them all, as
//! `d(x, y) ≤ d(x, u) + w + d(v, y)`. What they find are paths, so a yes stands; a no says
//! nothing (the caller searches as before). Both searches run on costs reduced by the earliest
//! solution, as [`SparseStn::explain`]'s does, and are made again as soon as anything is posted
//! or undone. (The newest edge is the newest between two points: a bound posted since is not
//! one, and the searches then start from the edge before it.)

use std::cmp::Reverse;

use super::{Dir, Search, SparseStn};
use crate::memo::Memo;
use crate::temporal::moves::Tick;
use crate::temporal::stn::TimePoint;

/// The two searches from the newest edge, for the moment of the network's history they were
/// made for ([`SparseStn::now`]: it moves on with every constraint posted, every undo and
/// every point made).
#[derive(Clone, Debug, Default)]
pub(super) struct Probe {
    searches: Memo<Tick, Searches>,
}

/// The two searches of a [`Probe`].
#[derive(Clone, Debug, Default)]
struct Searches {
    /// The newest edge `u → v` and its weight.
    edge: (u32, u32, i64),
    /// `d(p, u)` for the points settled so far, along in-edges.
    back: Resumed,
    /// `d(v, p)` for the points settled so far, along out-edges.
    ahead: Resumed,
}

/// A single-source search that stops where a question is answered and goes on from there
/// for the next.
#[derive(Clone, Debug, Default)]
struct Resumed {
    search: Search,
    /// Per point: settled (its distance final) in the search's generation.
    settled: Vec<u32>,
}

impl Probe {
    /// Whether a path through the network's newest edge between two points (not a bound)
    /// shows `d(x, y) ≤ k`.
    pub(super) fn shows_within(
        &mut self,
        stn: &SparseStn,
        x: TimePoint,
        y: TimePoint,
        k: i64,
    ) -> bool {
        let now = stn.now();
        if !self.searches.is_for(now) {
            let Some(e) = stn.edges.last() else {
                return false;
            };
            self.searches.set(now, |s| {
                s.edge = (e.from, e.to, i64::from(e.w));
                s.back.begin(stn.lb.len(), e.from);
                s.ahead.begin(stn.lb.len(), e.to);
            });
        }
        let Some(s) = self.searches.get_mut(now) else {
            return false;
        };
        let (u, v, w) = s.edge;
        let lb = |p: u32| i64::from(stn.lb[p as usize]);
        // On reduced costs: the back search's key at `x` is d(x, u) + lb(x) − lb(u), the
        // forward one's at `y` d(v, y) + lb(v) − lb(y); both are at least 0.
        let room = k - w + lb(x.0) - lb(u) + lb(v) - lb(y.0);
        if room < 0 {
            return false;
        }
        let back_key = |p: u32, g: i64| g + lb(p) - lb(u);
        let Some((to_u, used)) = s.back.reach(stn, Dir::Down, x.0, room, back_key) else {
            return false;
        };
        let ahead_key = |p: u32, g: i64| g + lb(v) - lb(p);
        let Some((from_v, _)) = s.ahead.reach(stn, Dir::Up, y.0, room - used, ahead_key) else {
            return false;
        };
        to_u + w + from_v <= k
    }
}

impl Resumed {
    fn begin(&mut self, n: usize, source: u32) {
        self.search.begin(n);
        if self.settled.len() < n {
            self.settled.resize(n, 0);
        }
        if self.search.generation == 1 {
            // The generations start again (or for the first time): nothing is settled.
            self.settled.iter_mut().for_each(|s| *s = 0);
        }
        self.search.relax(source, 0, 0);
    }

    fn is_settled(&self, p: u32) -> bool {
        self.settled[p as usize] == self.search.generation
    }

    /// The distance of `target` and its key, settling points in order of key up to `most`
    /// (those beyond are left queued for the next question); `None` if it is not reached
    /// within it. `key` turns a point and its distance into its reduced key.
    fn reach(
        &mut self,
        stn: &SparseStn,
        dir: Dir,
        target: u32,
        most: i64,
        key: impl Fn(u32, i64) -> i64,
    ) -> Option<(i64, i64)> {
        loop {
            if self.is_settled(target) {
                let g = self.search.get(target)?;
                return Some((g, key(target, g)));
            }
            let &Reverse((k, _, p)) = self.search.heap.peek()?;
            if k > most {
                return None;
            }
            self.search.heap.pop();
            let Some(g) = self.search.current(p, k) else {
                continue; // stale
            };
            if self.is_settled(p) {
                continue;
            }
            self.settled[p as usize] = self.search.generation;
            let mut e = stn.first(dir, p);
            while e != super::NONE {
                let (next, w, after) = stn.follow(dir, e);
                e = after;
                if !self.is_settled(next) {
                    let d = g + i64::from(w);
                    self.search.relax(next, d, key(next, d));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Probe;
    use crate::backtrack::Backtrack;
    use crate::temporal::allen::Range;
    use crate::temporal::sparse::SparseStn;
    use crate::temporal::stn::TimePoint;

    /// Points `a0 … a5`, each at least 10 after the one before, and last `b`, at least 10
    /// before `a0`: the newest edge. `d(a_i, b) = −10 (i + 1)`, each path through it.
    fn chain() -> (SparseStn, Vec<TimePoint>, TimePoint) {
        let mut stn = SparseStn::witnessed(1000, 8);
        let a: Vec<TimePoint> = (0..6).map(|_| stn.add_point()).collect();
        for w in a.windows(2) {
            stn.constrain(w[0], w[1], Range::at_least(10)).unwrap();
        }
        let b = stn.add_point();
        stn.constrain(b, a[0], Range::at_least(10)).unwrap();
        (stn, a, b)
    }

    #[test]
    fn each_question_down_a_chain_is_answered_by_the_same_two_searches() {
        let (stn, a, b) = chain();
        let mut probe = Probe::default();
        let mut made_for: Option<crate::temporal::moves::Tick> = None;
        for (i, &p) in a.iter().enumerate() {
            let d = -10 * (i as i64 + 1);
            assert_eq!(stn.distance(p, b), d);
            assert!(
                probe.shows_within(&stn, p, b, d),
                "a{i}: the path through the edge"
            );
            assert!(
                !probe.shows_within(&stn, p, b, d - 1),
                "a{i}: no shorter path"
            );
            assert!(
                made_for.is_none() || made_for.is_some_and(|t| probe.searches.is_for(t)),
                "made once"
            );
            made_for = Some(stn.now());
        }
        // A question whose paths do not go through the newest edge: no answer.
        assert!(!probe.shows_within(&stn, a[0], a[5], 100));
    }

    #[test]
    fn an_undo_and_another_bound_make_the_searches_again() {
        let (mut stn, a, b) = chain();
        let mut probe = Probe::default();
        assert!(probe.shows_within(&stn, a[5], b, -60));
        let before = stn.now();
        assert!(probe.searches.is_for(before));
        // The same points and edges, another bound: the earliest solution the costs are
        // reduced by is not the one they were made with.
        let cp = stn.save_state();
        stn.bound(b, Range::new(0, 500)).unwrap();
        stn.restore(cp);
        stn.bound(b, Range::new(100, 500)).unwrap();
        assert!(probe.shows_within(&stn, a[5], b, -60));
        assert!(!probe.searches.is_for(before), "made again");
        assert!(probe.searches.is_for(stn.now()));
        assert!(!probe.shows_within(&stn, a[5], b, -61));
        // Gone with an undo: the newest edge is the one before it, and the chain no longer
        // reaches b.
        let mut stn = SparseStn::witnessed(1000, 8);
        let p: Vec<TimePoint> = (0..3).map(|_| stn.add_point()).collect();
        stn.constrain(p[0], p[1], Range::at_least(10)).unwrap();
        let cp = stn.save_state();
        stn.constrain(p[2], p[0], Range::at_least(10)).unwrap();
        assert!(probe.shows_within(&stn, p[1], p[2], -20));
        stn.restore(cp);
        assert!(!probe.shows_within(&stn, p[1], p[2], -20));
    }
}
