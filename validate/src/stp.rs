//! A small simple temporal problem: all-pairs shortest paths by Floyd–Warshall, and one more
//! constraint on a solved problem in O(n²). Point 0 is the origin.
//!
//! `d[i][j]` bounds `x_j − x_i` from above; a negative cycle (`d[i][i] < 0`) is inconsistency.

/// No bound.
const INF: i64 = i64::MAX;

fn plus(a: i64, b: i64) -> i64 {
    if a == INF || b == INF {
        INF
    } else {
        a.saturating_add(b)
    }
}

/// A simple temporal problem over `n` points.
#[derive(Clone, Debug)]
pub struct Stp {
    n: usize,
    d: Vec<i64>,
}

impl Stp {
    /// `n` points, no constraint.
    pub fn new(n: usize) -> Stp {
        let mut d = vec![INF; n * n];
        for i in 0..n {
            d[i * n + i] = 0;
        }
        Stp { n, d }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Posts `x − y ∈ [lo, hi]` (`None`: unbounded) without propagating.
    pub fn post(&mut self, x: usize, y: usize, lo: Option<i64>, hi: Option<i64>) {
        let n = self.n;
        if let Some(hi) = hi {
            let c = &mut self.d[y * n + x];
            *c = (*c).min(hi);
        }
        if let Some(lo) = lo {
            let c = &mut self.d[x * n + y];
            *c = (*c).min(lo.saturating_neg());
        }
    }

    /// Floyd–Warshall; whether the problem is consistent.
    pub fn solve(&mut self) -> bool {
        let n = self.n;
        for k in 0..n {
            for i in 0..n {
                let dik = self.d[i * n + k];
                if dik == INF {
                    continue;
                }
                for j in 0..n {
                    let v = plus(dik, self.d[k * n + j]);
                    if v < self.d[i * n + j] {
                        self.d[i * n + j] = v;
                    }
                }
            }
        }
        self.consistent()
    }

    fn consistent(&self) -> bool {
        (0..self.n).all(|i| self.d[i * self.n + i] >= 0)
    }

    /// On a solved problem: whether `x − y ≥ lo` may be added (it closes no negative cycle).
    pub fn admits_at_least(&self, x: usize, y: usize, lo: i64) -> bool {
        plus(self.d[y * self.n + x], lo.saturating_neg()) >= 0
    }

    /// On a solved problem: adds `x − y ≥ lo` and keeps it solved; whether still consistent.
    pub fn add_at_least(&mut self, x: usize, y: usize, lo: i64) -> bool {
        // The edge x → y of weight −lo: x_y − x_x ≤ −lo.
        let n = self.n;
        let w = lo.saturating_neg();
        if plus(self.d[y * n + x], w) < 0 {
            return false;
        }
        if w >= self.d[x * n + y] {
            return true;
        }
        for i in 0..n {
            let ix = self.d[i * n + x];
            if ix == INF {
                continue;
            }
            for j in 0..n {
                let v = plus(plus(ix, w), self.d[y * n + j]);
                if v < self.d[i * n + j] {
                    self.d[i * n + j] = v;
                }
            }
        }
        self.consistent()
    }

    /// On a solved problem: the bounds `[lo, hi]` of point `p` relative to the origin.
    pub fn bounds(&self, p: usize) -> (i64, i64) {
        let n = self.n;
        let hi = self.d[p];
        let lo = self.d[p * n];
        (if lo == INF { i64::MIN } else { -lo }, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: is there an integer assignment in `[-r, r]` (origin 0) meeting every
    /// constraint?
    fn brute(n: usize, cs: &[(usize, usize, i64, i64)], r: i64) -> bool {
        let mut x = vec![-r; n];
        x[0] = 0;
        loop {
            if cs
                .iter()
                .all(|&(a, b, lo, hi)| (lo..=hi).contains(&(x[a] - x[b])))
            {
                return true;
            }
            let mut k = 1;
            loop {
                if k >= n {
                    return false;
                }
                if x[k] < r {
                    x[k] += 1;
                    break;
                }
                x[k] = -r;
                k += 1;
            }
        }
    }

    fn constraint(n: usize) -> impl Strategy<Value = (usize, usize, i64, i64)> {
        (0..n, 0..n, -3i64..=3, 0i64..=3).prop_map(|(a, b, lo, w)| (a, b, lo, lo + w))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn floyd_warshall_agrees_with_brute_force(cs in prop::collection::vec(constraint(4), 0..6)) {
            // Every point is also kept in [-3, 3] of the origin, so brute force can enumerate.
            let mut stp = Stp::new(4);
            let mut all = cs.clone();
            for p in 1..4 {
                all.push((p, 0, -3, 3));
            }
            for &(a, b, lo, hi) in &all {
                stp.post(a, b, Some(lo), Some(hi));
            }
            prop_assert_eq!(stp.solve(), brute(4, &all, 3));
        }

        #[test]
        fn adding_to_a_solved_problem_is_solving_again(
            cs in prop::collection::vec(constraint(4), 0..5),
            extra in (0usize..4, 0usize..4, -3i64..=3),
        ) {
            let mut stp = Stp::new(4);
            for p in 1..4 {
                stp.post(p, 0, Some(-3), Some(3));
            }
            for &(a, b, lo, hi) in &cs {
                stp.post(a, b, Some(lo), Some(hi));
            }
            if stp.solve() {
                let mut fresh = stp.clone();
                fresh.post(extra.0, extra.1, Some(extra.2), None);
                let want = fresh.solve();
                let got = stp.add_at_least(extra.0, extra.1, extra.2);
                prop_assert_eq!(got, want);
                if got {
                    for p in 0..4 {
                        prop_assert_eq!(stp.bounds(p), fresh.bounds(p));
                    }
                }
            }
        }
    }

    #[test]
    fn bounds_read_off_the_origin_row_and_column() {
        let mut stp = Stp::new(3);
        stp.post(1, 0, Some(2), Some(5));
        stp.post(2, 1, Some(1), Some(1));
        assert!(stp.solve());
        assert_eq!(stp.bounds(2), (3, 6));
        stp.post(2, 0, Some(7), None);
        assert!(!stp.solve());
    }
}
