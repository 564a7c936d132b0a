//! Which jobs the jobs of entering users are paired with already, for one pairing of them.
//!
//! A user that comes to stand for its job (or whose job's ends change) is paired with every
//! other job's user, where the two jobs have no pair in the set yet. Few users enter at a
//! refresh, so instead of a table over every pair of jobs this keeps one row per entering job:
//! a pass over the set's pairs fills the rows, and each question is one look-up.

/// No row: the job is not entering.
const NONE: u32 = u32::MAX;

/// Per entering job, the jobs it has a pair with (reused from pairing to pairing).
#[derive(Clone, Debug, Default)]
pub(super) struct Held {
    /// Per job: its row, if it is entering.
    row: Vec<u32>,
    /// Per row, per job: whether the two have a pair.
    paired: Vec<bool>,
    jobs: usize,
}

impl Held {
    /// Starts a pairing among `jobs` jobs, of which `entering` (repeats allowed) enter: no
    /// pair held.
    pub(super) fn begin(&mut self, jobs: usize, entering: impl Iterator<Item = u32>) {
        self.jobs = jobs;
        self.row.clear();
        self.row.resize(jobs, NONE);
        let mut rows = 0;
        for j in entering {
            if self.row[j as usize] == NONE {
                self.row[j as usize] = rows;
                rows += 1;
            }
        }
        self.paired.clear();
        self.paired.resize(rows as usize * jobs, false);
    }

    /// Notes that jobs `a` and `b` have a pair.
    #[inline]
    pub(super) fn put(&mut self, a: u32, b: u32) {
        for (x, y) in [(a, b), (b, a)] {
            let r = self.row[x as usize];
            if r != NONE {
                self.paired[r as usize * self.jobs + y as usize] = true;
            }
        }
    }

    /// Whether entering job `a` and job `b` have a pair (`false` if `a` is not entering).
    #[inline]
    pub(super) fn get(&self, a: u32, b: u32) -> bool {
        let r = self.row[a as usize];
        r != NONE && self.paired[r as usize * self.jobs + b as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_of_the_entering_jobs_hold_their_pairs_both_ways() {
        let mut h = Held::default();
        h.begin(5, [3, 1, 3].into_iter());
        h.put(0, 3);
        h.put(1, 3);
        h.put(2, 4); // neither enters: nothing to keep
        assert!(h.get(3, 0) && h.get(3, 1) && h.get(1, 3));
        assert!(!h.get(1, 0) && !h.get(3, 2) && !h.get(2, 4));
        h.begin(5, [2].into_iter());
        assert!(!h.get(3, 0), "a new pairing holds nothing");
        h.put(4, 2);
        assert!(h.get(2, 4));
    }
}
