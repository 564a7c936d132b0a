//! The scratch space of the distance searches (A*, Dijkstra), reused between calls.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Scratch space of the distance searches, kept between calls so they allocate nothing.
#[derive(Clone, Debug, Default)]
pub(super) struct Search {
    /// Best distance found per point, valid where `seen[p] == generation`, and the key it
    /// was queued with.
    dist: Vec<i64>,
    keys: Vec<i64>,
    seen: Vec<u32>,
    /// The current search: `seen` marks the points it reached.
    pub(super) generation: u32,
    /// `(key, newest first, point)`: among equal keys the newest push goes first, so a search
    /// follows a chain of tight edges to its end before it widens.
    pub(super) heap: BinaryHeap<Reverse<(i64, Reverse<u32>, u32)>>,
    pushes: u32,
}

impl Search {
    /// Starts a new search over `n` points.
    pub(super) fn begin(&mut self, n: usize) {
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

    pub(super) fn get(&self, p: u32) -> Option<i64> {
        (self.seen[p as usize] == self.generation).then(|| self.dist[p as usize])
    }

    /// The distance of `p` if `key`, just popped, is the key it is queued with now (else the
    /// entry is stale).
    pub(super) fn current(&self, p: u32, key: i64) -> Option<i64> {
        self.get(p).filter(|_| self.keys[p as usize] == key)
    }

    /// Records distance `d` for `p`, queued by `key`, when it improves on what `p` has;
    /// returns whether it did.
    pub(super) fn relax(&mut self, p: u32, d: i64, key: i64) -> bool {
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
