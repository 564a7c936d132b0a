//! The skew between another process' clock and the planner's, measured from the messages.
//!
//! Every observation carries its capture time on perception's clock; the planner notes its own
//! clock as it reads the message. The difference is the transport's delay plus the skew between
//! the clocks. The delay is never negative and, over iceoryx2, often a few microseconds: the
//! smallest difference over the last [`WINDOW`] observations is the skew, give or take the
//! shortest delay (perception's capture is taken as its send).

/// How many of the latest observations the skew is measured over.
pub const WINDOW: usize = 64;

/// The smallest clock gap over the last [`WINDOW`] samples.
#[derive(Clone, Debug, Default)]
pub struct Skew {
    gaps: Vec<i64>,
    /// Where the next sample goes once the window is full.
    next: usize,
}

impl Skew {
    /// Takes in one gap: the planner's clock when a message was read, less the sender's stamp
    /// on it, ns.
    pub fn sample(&mut self, gap_ns: i64) {
        if self.gaps.len() < WINDOW {
            self.gaps.push(gap_ns);
        } else {
            self.gaps[self.next] = gap_ns;
            self.next = (self.next + 1) % WINDOW;
        }
    }

    /// The estimate, ns: how far the planner's clock is ahead of the sender's (negative when it
    /// is behind); `None` before the first sample.
    pub fn estimate_ns(&self) -> Option<i64> {
        self.gaps.iter().copied().min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_gap_of_the_window_is_the_skew() {
        let mut s = Skew::default();
        assert_eq!(s.estimate_ns(), None);
        for g in [2_000_050, 2_000_010, 2_003_000] {
            s.sample(g);
        }
        assert_eq!(s.estimate_ns(), Some(2_000_010));
        // A window later, the old samples are gone: the clocks moved.
        for _ in 0..WINDOW {
            s.sample(-500_000);
        }
        assert_eq!(s.estimate_ns(), Some(-500_000));
    }
}
