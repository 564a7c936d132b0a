//! Where the time of a replan goes: timestamps taken along the way from an observation's
//! arrival to the plan it caused, logged as one line per plan.
//!
//! The times are `CLOCK_MONOTONIC` nanoseconds ([`mono_ns`]): one clock for every process on
//! the machine, so that a peer that notes when it sent an observation and when it received the
//! plan (the latency example, `examples/latency.rs`) can put its own stages beside the planner's.
//! The line is
//!
//! ```text
//! stages of plan 7 (observation #1234), µs: validate 3, queued 0, world 6, problem 2,
//! search 240, message 4, publish 9; received at 5123456789 ns, published at 5123798765 ns
//! ```
//!
//! (one line), where each figure is the time since the end of the stage before, from the
//! planner's wake-up for the observation to the plan's publication (`queued` is the wait for
//! the rest of its burst, or for the running search's next look at its inputs; `problem` is
//! the making of the problem to search, and any wait for a running action or an earlier search
//! to end). The time from sending to
//! reception, and from publication to delivery, are the peer's to measure: it subtracts its own
//! [`mono_ns`] of sending from `received at`, and `published at` from its own of receiving.
//! [`StageLine::parse`] reads a line back.

/// `CLOCK_MONOTONIC`, nanoseconds: the same clock in every process of the machine.
pub fn mono_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer; CLOCK_MONOTONIC is
    // always supported on Linux.
    let r = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if r != 0 {
        return 0;
    }
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// The times an observation's way through the planner took, [`mono_ns`]; 0 where not taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trace {
    /// The observation's sequence number.
    pub seq: u64,
    /// The planner woke up for it.
    pub received_ns: u64,
    /// It was checked and converted.
    pub validated_ns: u64,
    /// It was taken in with its batch: at once, or, while a search runs, at the search's next
    /// look at its inputs.
    pub taken_ns: u64,
    /// The batch it came in was applied to the world (the plan found unfit).
    pub applied_ns: u64,
    /// The search began.
    pub search_start_ns: u64,
    /// The search ended.
    pub search_end_ns: u64,
    /// The plan message was made.
    pub message_ns: u64,
    /// The plan was published: in its subscribers' buffers, just before they are woken.
    pub published_ns: u64,
}

/// The names of the stages a planner's log line gives, in order ([`Trace::stages`]).
pub const STAGE_NAMES: [&str; 7] = [
    "validate", "queued", "world", "problem", "search", "message", "publish",
];

fn us(from: u64, to: u64) -> u64 {
    if from == 0 || to == 0 {
        0
    } else {
        to.saturating_sub(from) / 1000
    }
}

impl Trace {
    /// The stages, in µs: `(name, duration)` in order, from reception to publication (the
    /// names are [`STAGE_NAMES`]).
    pub fn stages(&self) -> [(&'static str, u64); STAGE_NAMES.len()] {
        let times = [
            us(self.received_ns, self.validated_ns),
            us(self.validated_ns, self.taken_ns),
            us(self.taken_ns, self.applied_ns),
            us(self.applied_ns, self.search_start_ns),
            us(self.search_start_ns, self.search_end_ns),
            us(self.search_end_ns, self.message_ns),
            us(self.message_ns, self.published_ns),
        ];
        std::array::from_fn(|k| (STAGE_NAMES[k], times[k]))
    }

    /// The log line of plan `plan_id` (see the module's documentation).
    pub fn line(&self, plan_id: u64) -> String {
        let stages: Vec<String> = self
            .stages()
            .iter()
            .map(|(name, t)| format!("{name} {t}"))
            .collect();
        format!(
            "stages of plan {plan_id} (observation #{}), µs: {}; received at {} ns, published \
             at {} ns",
            self.seq,
            stages.join(", "),
            self.received_ns,
            self.published_ns
        )
    }
}

/// A stages line read back ([`Trace::line`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StageLine {
    /// The plan.
    pub plan_id: u64,
    /// The observation that made it due.
    pub seq: u64,
    /// The stages in µs, in order.
    pub stages: Vec<(String, u64)>,
    /// When the planner woke for the observation ([`mono_ns`]).
    pub received_ns: u64,
    /// When the plan was published ([`mono_ns`]).
    pub published_ns: u64,
}

impl StageLine {
    /// Reads a line made by [`Trace::line`], anywhere in `text` (a log prefix is skipped);
    /// `None` if there is none.
    pub fn parse(text: &str) -> Option<StageLine> {
        let rest = &text[text.find("stages of plan ")? + "stages of plan ".len()..];
        let (plan_id, rest) = rest.split_once(" (observation #")?;
        let (seq, rest) = rest.split_once("), µs: ")?;
        let (stages, rest) = rest.split_once("; received at ")?;
        let (received, rest) = rest.split_once(" ns, published at ")?;
        let published = rest.trim_end().strip_suffix(" ns")?;
        let stages = stages
            .split(", ")
            .map(|s| {
                let (name, t) = s.rsplit_once(' ')?;
                Some((name.to_string(), t.parse().ok()?))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(StageLine {
            plan_id: plan_id.parse().ok()?,
            seq: seq.parse().ok()?,
            stages,
            received_ns: received.parse().ok()?,
            published_ns: published.parse().ok()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_reads_back() {
        let t = Trace {
            seq: 12,
            received_ns: 1_000_000,
            validated_ns: 1_003_000,
            taken_ns: 1_020_000,
            applied_ns: 1_026_000,
            search_start_ns: 1_040_000,
            search_end_ns: 1_280_000,
            message_ns: 1_295_000,
            published_ns: 1_304_000,
        };
        let line = format!("[planner] {}", t.line(7));
        let back = StageLine::parse(&line).expect("reads back");
        assert_eq!(back.plan_id, 7);
        assert_eq!(back.seq, 12);
        assert_eq!(back.received_ns, 1_000_000);
        assert_eq!(back.published_ns, 1_304_000);
        let names: Vec<&str> = back.stages.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, STAGE_NAMES);
        assert_eq!(back.stages[4].1, 240);
        assert_eq!(StageLine::parse("plan 7: 3 actions"), None);
    }

    #[test]
    fn a_stage_not_taken_is_zero() {
        let t = Trace {
            received_ns: 5,
            ..Trace::default()
        };
        assert!(t.stages().iter().all(|(_, d)| *d == 0));
    }

    #[test]
    fn the_clock_goes_forward() {
        let a = mono_ns();
        let b = mono_ns();
        assert!(a > 0 && b >= a);
    }
}
