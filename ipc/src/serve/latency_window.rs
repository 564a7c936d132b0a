//! The latency of the last plans: observation → plan p50 and p99, and the search's share.
//!
//! [`LatencyWindow`] keeps, in a fixed array (nothing is allocated per plan, nothing sorted on
//! a plan's way: the figures are computed for the status that follows it), the last
//! [`WINDOW`] plans' latencies (from the input that made the plan due, usually an observation,
//! to the plan made: the status' `last_latency_us`) and the time their search took (the
//! planning call: `last_planning_us`). Its [`LatencySummary`] is what the status carries:
//!
//! - **p50 and p99, nearest rank**: of the `n` latencies in the window sorted ascending, the
//!   `p`-th percentile is the one of rank `⌈p · n / 100⌉` (ranks from 1), so always one of the
//!   latencies measured, never an interpolation; with `n < 100`, p99 is the largest.
//! - **the search's share, per mille**: the search times summed over the window, divided by
//!   the latencies summed (`1000 · Σ search / Σ latency`, rounded down). Where the time goes on
//!   the whole, not in one plan: near 1000, the search is the latency and a faster search (or
//!   a smaller problem) is what helps; well below, the time goes in waiting, batching and
//!   messaging. A search is counted at most as long as its latency, so the share is ≤ 1000.

/// How many plans the window holds.
pub const WINDOW: usize = 100;

/// The figures of a [`LatencyWindow`], as the status carries them (all 0 before any plan).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LatencySummary {
    /// Plans in the window (at most [`WINDOW`]).
    pub plans: u32,
    /// Nearest-rank median of the latencies, µs.
    pub p50_us: u64,
    /// Nearest-rank 99th percentile of the latencies, µs.
    pub p99_us: u64,
    /// Σ search / Σ latency over the window, per mille (0 when the latencies sum to 0).
    pub search_permille: u32,
}

impl std::fmt::Display for LatencySummary {
    /// `p50 1200 µs, p99 3400 µs over 100 plans, 85.3% searching`, or `no plan yet`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.plans == 0 {
            return f.write_str("no plan yet");
        }
        write!(
            f,
            "p50 {} µs, p99 {} µs over {} plan{}, {}.{}% searching",
            self.p50_us,
            self.p99_us,
            self.plans,
            if self.plans == 1 { "" } else { "s" },
            self.search_permille / 10,
            self.search_permille % 10
        )
    }
}

/// The last [`WINDOW`] plans' latencies and search times, in a ring.
#[derive(Clone, Debug)]
pub struct LatencyWindow {
    /// Latency of each plan, µs; the first `len` slots are filled.
    latency_us: [u64; WINDOW],
    /// Search time of each plan, µs (at most its latency).
    search_us: [u64; WINDOW],
    /// Where the next plan goes.
    next: usize,
    /// Slots filled.
    len: usize,
    /// The figures of the window as it is: computed at the first [`summary`] after a plan
    /// came in (for the status that follows the plan, once the plan is out: not on its way)
    /// and kept for the statuses after it (plans are fewer than statuses).
    ///
    /// [`summary`]: LatencyWindow::summary
    summary: std::cell::Cell<Option<LatencySummary>>,
}

impl Default for LatencyWindow {
    fn default() -> Self {
        LatencyWindow {
            latency_us: [0; WINDOW],
            search_us: [0; WINDOW],
            next: 0,
            len: 0,
            summary: std::cell::Cell::new(None),
        }
    }
}

/// Two windows are equal when they hold the same plans in the same slots, whether their
/// figures were computed yet or not.
impl PartialEq for LatencyWindow {
    fn eq(&self, other: &Self) -> bool {
        (self.latency_us, self.search_us, self.next, self.len)
            == (other.latency_us, other.search_us, other.next, other.len)
    }
}

impl Eq for LatencyWindow {}

impl LatencyWindow {
    /// Takes one plan in: `latency_us` from its input to it, `search_us` in its search (counted
    /// as at most `latency_us`); the oldest plan leaves a full window.
    pub fn push(&mut self, latency_us: u64, search_us: u64) {
        self.latency_us[self.next] = latency_us;
        self.search_us[self.next] = search_us.min(latency_us);
        self.next = (self.next + 1) % WINDOW;
        self.len = (self.len + 1).min(WINDOW);
        self.summary.set(None);
    }

    /// The figures of the plans in the window.
    pub fn summary(&self) -> LatencySummary {
        match self.summary.get() {
            Some(s) => s,
            None => {
                let s = self.compute();
                self.summary.set(Some(s));
                s
            }
        }
    }

    fn compute(&self) -> LatencySummary {
        let n = self.len;
        if n == 0 {
            return LatencySummary::default();
        }
        let mut sorted = self.latency_us;
        let sorted = &mut sorted[..n];
        sorted.sort_unstable();
        let total: u128 = sorted.iter().map(|&l| u128::from(l)).sum();
        let search: u128 = self.search_us[..n].iter().map(|&s| u128::from(s)).sum();
        // search ≤ total, so the quotient is ≤ 1000; none with total 0.
        let search_permille = (search * 1000)
            .checked_div(total)
            .map_or(0, |q| u32::try_from(q).unwrap_or(1000));
        LatencySummary {
            plans: n as u32,
            p50_us: sorted[nearest_rank(50, n) - 1],
            p99_us: sorted[nearest_rank(99, n) - 1],
            search_permille,
        }
    }
}

/// The nearest rank (from 1) of the `percent`-th percentile of `n ≥ 1` values: `⌈percent · n
/// / 100⌉`, at least 1.
fn nearest_rank(percent: usize, n: usize) -> usize {
    (percent * n).div_ceil(100).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The figures the simple way: the window's plans in a vector, sorted.
    fn reference(plans: &[(u64, u64)]) -> LatencySummary {
        let last = &plans[plans.len().saturating_sub(WINDOW)..];
        if last.is_empty() {
            return LatencySummary::default();
        }
        let mut lat: Vec<u64> = last.iter().map(|p| p.0).collect();
        lat.sort();
        let rank = |p: f64| ((p / 100.0 * lat.len() as f64).ceil() as usize).max(1);
        let total: u128 = lat.iter().map(|&l| l as u128).sum();
        let search: u128 = last.iter().map(|&(l, s)| s.min(l) as u128).sum();
        LatencySummary {
            plans: last.len() as u32,
            p50_us: lat[rank(50.0) - 1],
            p99_us: lat[rank(99.0) - 1],
            search_permille: (search * 1000).checked_div(total).unwrap_or(0) as u32,
        }
    }

    fn window_of(plans: &[(u64, u64)]) -> LatencyWindow {
        let mut w = LatencyWindow::default();
        for &(l, s) in plans {
            w.push(l, s);
        }
        w
    }

    #[test]
    fn empty_is_zero() {
        assert_eq!(
            LatencyWindow::default().summary(),
            LatencySummary::default()
        );
    }

    #[test]
    fn one_plan_is_every_percentile() {
        let s = window_of(&[(700, 350)]).summary();
        assert_eq!(
            (s.plans, s.p50_us, s.p99_us, s.search_permille),
            (1, 700, 700, 500)
        );
    }

    #[test]
    fn nearest_rank_of_one_to_a_hundred() {
        let plans: Vec<(u64, u64)> = (1..=100).rev().map(|l| (l, 0)).collect();
        let s = window_of(&plans).summary();
        assert_eq!((s.plans, s.p50_us, s.p99_us), (100, 50, 99));
        // Two values: p50 is the smaller (rank 1), p99 the larger (rank 2).
        let s = window_of(&[(9, 0), (4, 0)]).summary();
        assert_eq!((s.p50_us, s.p99_us), (4, 9));
    }

    #[test]
    fn the_oldest_leaves_a_full_window() {
        let mut plans = vec![(1_000_000, 1_000_000)];
        plans.extend((0..WINDOW).map(|_| (10, 1)));
        let s = window_of(&plans).summary();
        assert_eq!(
            (s.plans, s.p50_us, s.p99_us, s.search_permille),
            (100, 10, 10, 100)
        );
    }

    #[test]
    fn a_search_counts_at_most_its_latency() {
        let s = window_of(&[(100, 500)]).summary();
        assert_eq!(s.search_permille, 1000);
        assert_eq!(window_of(&[(0, 0)]).summary().search_permille, 0);
    }

    #[test]
    fn the_summary_reads_in_percent() {
        assert_eq!(LatencySummary::default().to_string(), "no plan yet");
        let s = window_of(&[(1200, 1024), (3400, 2900)]).summary();
        assert_eq!(
            s.to_string(),
            "p50 1200 µs, p99 3400 µs over 2 plans, 85.3% searching"
        );
    }

    #[test]
    fn huge_values_do_not_overflow() {
        let s = window_of(&vec![(u64::MAX, u64::MAX / 2); WINDOW]).summary();
        assert_eq!((s.p50_us, s.p99_us), (u64::MAX, u64::MAX));
        assert_eq!(s.search_permille, 499);
    }

    proptest! {
        #[test]
        fn agrees_with_sorting(
            plans in prop::collection::vec((0u64..5_000_000, 0u64..5_000_000), 0..250)
        ) {
            let w = window_of(&plans);
            let s = w.summary();
            prop_assert_eq!(s, reference(&plans));
            prop_assert!(s.p50_us <= s.p99_us);
            prop_assert!(s.search_permille <= 1000);
        }
    }
}
