//! Warnings about refused messages, at a bounded rate: a flood of bad messages must not flood
//! the log. Per kind of message (the first word of the reason: `observation`, `goal`,
//! `feedback`), the first [`PER_WINDOW`] refusals of each one-second window are logged in full;
//! the rest are counted and summed up in one line when the window is over ("1 234 similar
//! rejected in the last second"), at the next refusal or [`flush`](RejectLog::flush). Every
//! refusal is still counted in the status. The same limiter, with its own words
//! ([`RejectLog::new`]), bounds the warnings about messages lost in transport.
//!
//! The lines are not written where a refusal is counted, which is on the way of a plan (a
//! burst after the planner was kept off its CPU loses observations, and its plan would wait
//! for the write): they wait in the limiter until the caller takes them
//! ([`RejectLog::take_lines`]), once the plan is out.

use std::time::{Duration, Instant};

/// Refusals of one kind logged in full per window.
pub const PER_WINDOW: u64 = 3;

/// The length of a window.
pub const WINDOW: Duration = Duration::from_secs(1);

#[derive(Debug)]
struct Kind {
    name: String,
    since: Instant,
    logged: u64,
    suppressed: u64,
    last: String,
}

/// The rate limiter (see the [module docs](self)).
#[derive(Debug)]
pub struct RejectLog {
    kinds: Vec<Kind>,
    /// What a line in full starts with (`rejected`).
    label: &'static str,
    /// What the summary line counts (`N similar rejected in the last second`).
    noun: &'static str,
    /// The lines due, oldest first ([`take_lines`](Self::take_lines)).
    pending: Vec<String>,
}

impl Default for RejectLog {
    fn default() -> Self {
        RejectLog::new("rejected", "rejected")
    }
}

impl RejectLog {
    /// A limiter whose lines in full read `<label>: <reason>` and whose summaries read
    /// `N similar <noun> in the last second (...)`. The [`Default`] is for refusals
    /// (`rejected`, `rejected`).
    pub fn new(label: &'static str, noun: &'static str) -> RejectLog {
        RejectLog {
            kinds: Vec::new(),
            label,
            noun,
            pending: Vec::new(),
        }
    }

    /// Logs (or counts) the refusal `reason` at `now`: its line, if it has one, waits for
    /// [`take_lines`](Self::take_lines).
    pub fn reject(&mut self, reason: &str, now: Instant) {
        self.flush(now);
        let name = reason.split([' ', ':']).next().unwrap_or_default();
        let i = match self.kinds.iter().position(|k| k.name == name) {
            Some(i) => i,
            None => {
                self.kinds.push(Kind {
                    name: name.to_string(),
                    since: now,
                    logged: 0,
                    suppressed: 0,
                    last: String::new(),
                });
                self.kinds.len() - 1
            }
        };
        let k = &mut self.kinds[i];
        if k.logged < PER_WINDOW {
            k.logged += 1;
            self.pending.push(format!("{}: {reason}", self.label));
        } else {
            k.suppressed += 1;
            k.last = reason.to_string();
        }
    }

    /// Ends the windows over at `now`, the summary of each that suppressed lines made a line
    /// due ([`take_lines`](Self::take_lines)).
    pub fn flush(&mut self, now: Instant) {
        let noun = self.noun;
        let pending = &mut self.pending;
        self.kinds.retain(|k| {
            if now.duration_since(k.since) < WINDOW {
                return true;
            }
            if k.suppressed > 0 {
                pending.push(format!(
                    "{} similar {noun} in the last second ({} messages; the last: {})",
                    grouped(k.suppressed),
                    k.name,
                    k.last
                ));
            }
            false
        });
    }

    /// The lines due since the last call, oldest first, for the caller to log (as warnings).
    pub fn take_lines(&mut self) -> std::vec::Drain<'_, String> {
        self.pending.drain(..)
    }

    /// Logs the summaries of every window still open (at the end).
    pub fn flush_all(&mut self) {
        self.flush(Instant::now() + WINDOW);
    }
}

/// `n` with its digits in groups of three, separated by spaces: `1 234 567`.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_are_grouped_by_three() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1234), "1 234");
        assert_eq!(grouped(1_234_567), "1 234 567");
    }

    #[test]
    fn a_window_logs_a_few_and_counts_the_rest() {
        let mut log = RejectLog::default();
        let t = Instant::now();
        for _ in 0..10 {
            log.reject("goal 3: bad", t);
        }
        log.reject("feedback for plan 2: bad", t);
        assert_eq!(log.kinds.len(), 2);
        assert_eq!((log.kinds[0].logged, log.kinds[0].suppressed), (3, 7));
        assert_eq!((log.kinds[1].logged, log.kinds[1].suppressed), (1, 0));
        log.reject("goal 4: bad", t + WINDOW);
        assert_eq!(log.kinds.len(), 1, "both windows ended, a new one began");
        assert_eq!((log.kinds[0].logged, log.kinds[0].suppressed), (1, 0));
        let lines: Vec<String> = log.take_lines().collect();
        assert_eq!(lines.len(), 3 + 1 + 1 + 1, "{lines:?}");
        assert_eq!(lines[0], "rejected: goal 3: bad");
        assert!(
            lines[4].starts_with("7 similar rejected in the last second (goal messages"),
            "{lines:?}"
        );
        assert_eq!(log.take_lines().count(), 0, "taken once");
    }
}
