//! Values by unordered pair of jobs, for one pass over a resource instance's open pairs.
//!
//! A pass (a survey grouping the open pairs, a refresh asking the temporal network about them)
//! meets each pair of jobs many times, once per pair of their users, and wants one answer per
//! pair of jobs. While the jobs are few enough the table is dense (`jobs²` slots, each stamped
//! with the pass that filled it, so a new pass clears nothing); beyond, a hash map.

use std::collections::HashMap;

use crate::pass::Pass;

/// The most slots of the dense table: up to 1 024 jobs. Beyond, a hash map.
const DENSE: usize = 1 << 20;

/// Values of type `T` by unordered pair of jobs, valid for the current pass.
#[derive(Clone, Debug, Default)]
pub struct PairTable<T> {
    /// Per pair `lo * jobs + hi`, while few enough: the pass that filled it and its value.
    dense: Vec<(Pass, T)>,
    /// Per pair beyond.
    sparse: HashMap<u64, T>,
    pass: Pass,
    jobs: u64,
    use_dense: bool,
}

impl<T: Copy + Default> PairTable<T> {
    /// Starts a pass over pairs of `jobs` jobs: every pair is empty.
    pub fn begin(&mut self, jobs: u32) {
        self.begin_within(jobs, DENSE);
    }

    /// [`PairTable::begin`] with a dense table of at most `most` slots.
    pub fn begin_within(&mut self, jobs: u32, most: usize) {
        self.jobs = u64::from(jobs);
        let slots = self.jobs * self.jobs;
        self.use_dense = slots <= most as u64;
        if self.use_dense && (self.dense.len() as u64) < slots {
            self.dense
                .resize(slots as usize, (Pass::NONE, T::default()));
        }
        self.sparse.clear();
        let dense = &mut self.dense;
        self.pass
            .next(|| dense.iter_mut().for_each(|s| s.0 = Pass::NONE));
    }

    fn key(&self, a: u32, b: u32) -> u64 {
        u64::from(a.min(b)) * self.jobs + u64::from(a.max(b))
    }

    /// The value of jobs `a` and `b` in this pass, if one was put.
    pub fn get(&self, a: u32, b: u32) -> Option<T> {
        let key = self.key(a, b);
        if self.use_dense {
            let slot = self.dense[key as usize];
            (slot.0 == self.pass).then_some(slot.1)
        } else {
            self.sparse.get(&key).copied()
        }
    }

    /// The value of jobs `a` and `b` in this pass, `make` putting it first if there is none.
    pub fn get_or_put(&mut self, a: u32, b: u32, make: impl FnOnce() -> T) -> T {
        let key = self.key(a, b);
        if self.use_dense {
            let slot = &mut self.dense[key as usize];
            if slot.0 != self.pass {
                *slot = (self.pass, make());
            }
            slot.1
        } else {
            *self.sparse.entry(key).or_insert_with(make)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pass_sees_only_its_own_values_dense_or_hashed() {
        for most in [DENSE, 0] {
            let mut t: PairTable<u32> = PairTable::default();
            t.begin_within(5, most);
            assert_eq!(t.get(1, 3), None);
            assert_eq!(t.get_or_put(3, 1, || 7), 7);
            assert_eq!(t.get(1, 3), Some(7), "unordered");
            assert_eq!(t.get_or_put(1, 3, || 9), 7, "put once");
            assert_eq!(t.get(0, 4), None);
            t.begin_within(5, most);
            assert_eq!(t.get(1, 3), None, "a new pass starts empty");
            // More jobs than before: the table grows.
            t.begin_within(9, most);
            assert_eq!(t.get_or_put(8, 7, || 2), 2);
            assert_eq!(t.get(7, 8), Some(2));
        }
    }
}
