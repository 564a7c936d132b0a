//! [`Latest`]: at most `hz` items per second, always the newest, none lost at the end of a
//! burst (the last one waits for its turn instead of being dropped).

use std::time::{Duration, Instant};

/// A rate limiter that keeps the latest item.
///
/// [`offer`](Latest::offer) an item whenever one comes; [`take`](Latest::take) returns the
/// newest item offered since the last one taken, once at least `1/hz` has passed since then.
/// Items superseded before their turn are counted in [`superseded`](Latest::superseded).
#[derive(Debug)]
pub struct Latest<T> {
    period: Duration,
    pending: Option<T>,
    last_sent: Option<Instant>,
    superseded: u64,
}

impl<T> Latest<T> {
    /// At most `hz` items per second; `hz <= 0` (or not finite) lets everything through.
    pub fn new(hz: f64) -> Latest<T> {
        let period = if hz.is_finite() && hz > 0.0 {
            Duration::from_secs_f64(1.0 / hz)
        } else {
            Duration::ZERO
        };
        Latest {
            period,
            pending: None,
            last_sent: None,
            superseded: 0,
        }
    }

    /// The minimum time between two items (zero: no limit).
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Offers an item; it replaces any item still waiting.
    pub fn offer(&mut self, item: T) {
        if self.pending.replace(item).is_some() {
            self.superseded += 1;
        }
    }

    /// The waiting item, if its turn has come at `now`.
    pub fn take(&mut self, now: Instant) -> Option<T> {
        let due = self
            .last_sent
            .is_none_or(|t| now.saturating_duration_since(t) >= self.period);
        if !due {
            return None;
        }
        let item = self.pending.take()?;
        self.last_sent = Some(now);
        Some(item)
    }

    /// When the waiting item's turn comes, if one is waiting (the caller sleeps until then).
    pub fn due(&self) -> Option<Instant> {
        self.pending.as_ref()?;
        Some(
            self.last_sent
                .map_or_else(Instant::now, |t| t + self.period),
        )
    }

    /// Whether an item is waiting.
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// How many items were replaced by a newer one before their turn.
    pub fn superseded(&self) -> u64 {
        self.superseded
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_latest_at_the_rate() {
        let t0 = Instant::now();
        let ms = |n| t0 + Duration::from_millis(n);
        let mut l = Latest::new(5.0); // 200 ms
        assert_eq!(l.period(), Duration::from_millis(200));
        assert_eq!(l.take(t0), None);
        l.offer(1);
        assert_eq!(l.take(t0), Some(1)); // the first goes at once
        l.offer(2);
        l.offer(3);
        assert!(l.is_pending());
        assert_eq!(l.take(ms(100)), None); // too early
        assert_eq!(l.take(ms(199)), None);
        assert_eq!(l.take(ms(200)), Some(3)); // the newest, 2 was superseded
        assert_eq!(l.superseded(), 1);
        assert!(!l.is_pending());
        assert_eq!(l.take(ms(500)), None); // nothing waiting
        l.offer(4);
        assert_eq!(l.take(ms(500)), Some(4)); // a period has passed: at once
    }

    #[test]
    fn zero_means_no_limit() {
        let t0 = Instant::now();
        for hz in [0.0, -1.0, f64::NAN] {
            let mut l = Latest::new(hz);
            for i in 0..5 {
                l.offer(i);
                assert_eq!(l.take(t0), Some(i));
            }
            assert_eq!(l.superseded(), 0);
        }
    }
}
