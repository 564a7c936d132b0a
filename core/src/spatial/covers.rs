//! The sets of exactly `k` vertices that cover every edge of a graph (vertex covers, padded to
//! size `k` with any other vertices), in lexicographic order.
//!
//! Adherence asks for the repairs of a given size, and a repair must move one object of every
//! pair that cannot both stay (a *clash*): the candidate repairs are exactly these sets. Listing
//! every `k`-subset and filtering it costs a binomial even when few subsets cover (a packed row
//! split by a new object: all 16 × 16 pairs across the split clash, and of the 601 million
//! 16-subsets of 32 objects only 2 cover); this search decides vertices in order and, whenever
//! one is left out, takes in every later neighbour at once, so that a branch that would need
//! more than `k` vertices ends at once.

/// Calls `visit(chosen)` for every set of exactly `k` of the `n` vertices that contains an end
/// of every edge, in lexicographic order of the sets (as sorted index lists); stops when
/// `visit` returns `false`, or when `stop()` (asked every [`STOP_EVERY`] steps of the search)
/// returns `true`. `edges` are pairs of vertex indices below `n`.
pub fn for_each_cover(
    n: usize,
    edges: &[(usize, usize)],
    k: usize,
    stop: &dyn Fn() -> bool,
    visit: &mut dyn FnMut(&[bool]) -> bool,
) {
    if k > n {
        return;
    }
    let mut later: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in edges {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if lo == hi {
            // A vertex that clashes with itself must be in every cover.
            later[lo].push(lo);
        } else {
            later[lo].push(hi);
        }
    }
    let mut search = Search {
        later,
        chosen: vec![false; n],
        forced: vec![0; n],
        pending: 0,
        count: 0,
        k,
        steps: 0,
        stop,
    };
    search.at(0, visit);
}

/// How many steps of the search pass between two looks at `stop`.
pub const STOP_EVERY: u32 = 1024;

/// The state of the search: which vertices are in, which later ones an earlier exclusion
/// forces in (by how many), how many of those are still ahead.
struct Search<'s> {
    later: Vec<Vec<usize>>,
    chosen: Vec<bool>,
    forced: Vec<u32>,
    pending: usize,
    count: usize,
    k: usize,
    steps: u32,
    stop: &'s dyn Fn() -> bool,
}

impl Search<'_> {
    /// Decides vertex `i` and those after it. Returns `false` when told to stop.
    fn at(&mut self, i: usize, visit: &mut dyn FnMut(&[bool]) -> bool) -> bool {
        let n = self.chosen.len();
        self.steps += 1;
        if self.steps == STOP_EVERY {
            self.steps = 0;
            if (self.stop)() {
                return false;
            }
        }
        // Too many forced in, or too few vertices left to reach k.
        if self.count + self.pending > self.k || self.count + (n - i) < self.k {
            return true;
        }
        if i == n {
            return visit(&self.chosen);
        }
        let must = self.forced[i] > 0 || self.later[i].contains(&i);
        // In first: the lexicographic order of the sets.
        self.chosen[i] = true;
        self.count += 1;
        if self.forced[i] > 0 {
            self.pending -= 1;
        }
        let go_on = self.at(i + 1, visit);
        if self.forced[i] > 0 {
            self.pending += 1;
        }
        self.count -= 1;
        self.chosen[i] = false;
        if !go_on || must {
            return go_on;
        }
        // Out: every later neighbour comes in.
        for j in 0..self.later[i].len() {
            let u = self.later[i][j];
            if self.forced[u] == 0 {
                self.pending += 1;
            }
            self.forced[u] += 1;
        }
        let go_on = self.at(i + 1, visit);
        for j in 0..self.later[i].len() {
            let u = self.later[i][j];
            self.forced[u] -= 1;
            if self.forced[u] == 0 {
                self.pending -= 1;
            }
        }
        go_on
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every k-subset in lexicographic order, kept when it covers: the plain reference.
    fn brute(n: usize, edges: &[(usize, usize)], k: usize) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != k {
                continue;
            }
            let has = |v: usize| mask & (1 << v) != 0;
            if edges.iter().all(|&(a, b)| has(a) || has(b)) {
                out.push((0..n).filter(|&v| has(v)).collect());
            }
        }
        out.sort();
        out
    }

    fn listed(n: usize, edges: &[(usize, usize)], k: usize) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        for_each_cover(n, edges, k, &|| false, &mut |chosen| {
            out.push((0..n).filter(|&v| chosen[v]).collect());
            true
        });
        out
    }

    proptest! {
        #[test]
        fn the_covers_are_those_of_brute_force_in_its_order(
            n in 0usize..11,
            raw in proptest::collection::vec((0usize..11, 0usize..11), 0..20),
            k in 0usize..12,
        ) {
            let edges: Vec<(usize, usize)> =
                raw.into_iter().filter(|&(a, b)| a < n && b < n).collect();
            prop_assert_eq!(listed(n, &edges, k), brute(n, &edges, k));
        }
    }

    #[test]
    fn a_split_row_has_two_covers_of_half_its_size() {
        // All pairs across the split clash: only one side or the other.
        let edges: Vec<(usize, usize)> = (0..16)
            .flat_map(|a| (16..32).map(move |b| (a, b)))
            .collect();
        let covers = listed(32, &edges, 16);
        assert_eq!(covers, [(0..16).collect::<Vec<_>>(), (16..32).collect()]);
    }

    #[test]
    fn stopping_stops() {
        let mut seen = 0;
        for_each_cover(6, &[], 3, &|| false, &mut |_| {
            seen += 1;
            seen < 2
        });
        assert_eq!(seen, 2);
        // Asked to stop from outside: a search of many steps ends early.
        let mut found = 0;
        for_each_cover(24, &[], 12, &|| true, &mut |_| {
            found += 1;
            true
        });
        assert!(found < 2_704_156, "{found} of C(24, 12)");
    }
}
