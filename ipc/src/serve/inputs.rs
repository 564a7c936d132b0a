//! From wire messages to the planner's inputs: every message is validated (fingerprint, finite
//! numbers, counts, names) and every name resolved against the domain; a message that fails
//! becomes [`Input::Rejected`] with the reason, never a panic.

use std::time::Instant;

use spatula_core::model::Program;
use spatula_core::world::Seen;

use super::session::{Input, Sighting};
use crate::geometry::footprint_on_support;
use crate::limits::{MAX_AGE_NS, MAX_FUTURE_NS};
use crate::{ActionFeedback, GoalOp, GoalRequest, MessageError, Observation};

/// Converts messages for one domain.
#[derive(Clone, Debug)]
pub struct Reader<'p> {
    /// The domain.
    pub program: &'p Program,
    /// Its fingerprint.
    pub fingerprint: u64,
    /// Domain units per metre.
    pub units_per_metre: f64,
    /// How far (domain units) an object may be seen beyond the edges of its support.
    pub tolerance: i64,
}

/// The rectangle `[x1, x2, y1, y2]` a support's `at` declares, when all four edges are bounded.
pub fn support_extent(
    program: &Program,
    support: spatula_core::model::ObjectId,
) -> Option<[i64; 4]> {
    let at = program.objects.get(support.ix())?.at.as_ref()?;
    let extent = [at[0].lo, at[1].hi, at[2].lo, at[3].hi];
    // An unbounded edge is ±i64::MAX (the language's infinity).
    let unbounded = |v: i64| v.unsigned_abs() >= i64::MAX.unsigned_abs();
    (!extent.iter().any(|&v| unbounded(v))).then_some(extent)
}

impl Reader<'_> {
    /// An observation, or why it is refused, read now.
    pub fn observation(&self, msg: &Observation, received: Instant) -> Input {
        self.observation_at(msg, received, crate::sim::now_ns())
    }

    /// An observation, or why it is refused, read at `now_ns` (the planner's clock, ns since
    /// the Unix epoch).
    pub fn observation_at(&self, msg: &Observation, received: Instant, now_ns: u64) -> Input {
        self.try_observation(msg, received, now_ns)
            .unwrap_or_else(|reason| Input::Rejected {
                reason: format!("observation #{}: {reason}", msg.seq),
            })
    }

    fn try_observation(
        &self,
        msg: &Observation,
        received: Instant,
        now_ns: u64,
    ) -> Result<Input, String> {
        msg.validate(self.fingerprint).map_err(|e| e.to_string())?;
        if msg.capture_ns == 0 {
            return Err("capture_ns is 0: the view is not stamped".into());
        }
        // Refused far in the future; kept as stamped (the stale rule brings it to the
        // planner's clock by the skew measured).
        sane_time("capture_ns", msg.capture_ns, now_ns)?;
        let capture_ns = msg.capture_ns;
        let clock_gap_ns =
            i64::try_from(i128::from(now_ns) - i128::from(msg.capture_ns)).unwrap_or(i64::MIN);
        if clock_gap_ns > MAX_AGE_NS as i64 {
            return Err(format!(
                "captured {:.1} s before the planner's clock (at most {} s allowed)",
                clock_gap_ns as f64 / 1e9,
                MAX_AGE_NS / 1_000_000_000
            ));
        }
        let support_name = msg.support.as_str().map_err(|e| e.to_string())?;
        let support = self
            .program
            .object(support_name)
            .ok_or_else(|| format!("unknown support `{support_name}`"))?;
        if !self.program.is_bounded_support(support) {
            return Err(format!("`{support_name}` is not a bounded support"));
        }
        let mut seen = Vec::with_capacity(msg.objects().len());
        for (i, o) in msg.objects().iter().enumerate() {
            let name = o
                .name
                .as_str()
                .map_err(|e| MessageError::at(e, "objects.name", i).to_string())?;
            let object = self
                .program
                .object(name)
                .ok_or_else(|| format!("unknown object `{name}`"))?;
            let concept = o
                .concept
                .as_str()
                .map_err(|e| MessageError::at(e, "objects.concept", i).to_string())?;
            let declared = &self.program.concept_of(object).name;
            if !concept.is_empty() && concept != declared {
                return Err(format!("`{name}` is a `{declared}`, not a `{concept}`"));
            }
            if self.program.is_support(object) {
                return Err(format!(
                    "`{name}` is a support, not an object on `{support_name}`"
                ));
            }
            let rect =
                footprint_on_support(o, msg.frame, &msg.support_in_robot, self.units_per_metre)
                    .map_err(|e| MessageError::at(e, "objects.pose", i).to_string())?;
            let space = self.program.space;
            if rect.iter().any(|&v| !(0..=space).contains(&v)) {
                let [x1, x2, y1, y2] = rect;
                return Err(format!(
                    "objects[{i}] `{name}` at x [{x1}, {x2}] y [{y1}, {y2}] is outside the \
                     space bound [0, {space}]"
                ));
            }
            if let Some([sx1, sx2, sy1, sy2]) = support_extent(self.program, support) {
                let t = self.tolerance;
                let [x1, x2, y1, y2] = rect;
                if x1 < sx1 - t || x2 > sx2 + t || y1 < sy1 - t || y2 > sy2 + t {
                    return Err(format!(
                        "objects[{i}] `{name}` at x [{x1}, {x2}] y [{y1}, {y2}] is off \
                         `{support_name}` (x [{sx1}, {sx2}] y [{sy1}, {sy2}], {t} allowed \
                         beyond its edges)"
                    ));
                }
            }
            seen.push(Seen { object, rect });
        }
        Ok(Input::Observation(Sighting {
            seq: msg.seq,
            capture_ns,
            clock_gap_ns,
            received,
            support,
            seen,
            support_in_robot: msg.support_in_robot,
            trace: Default::default(),
        }))
    }

    /// A goal request, or why it is refused.
    pub fn goal(&self, msg: &GoalRequest, received: Instant) -> Input {
        let go = || -> Result<Input, String> {
            msg.validate(self.fingerprint).map_err(|e| e.to_string())?;
            match msg.op().map_err(|e| e.to_string())? {
                GoalOp::Withdraw => Ok(Input::Goal {
                    id: msg.id,
                    atom: None,
                    received,
                }),
                GoalOp::Add => {
                    let predicate = msg.predicate.as_str().map_err(|e| e.to_string())?;
                    let args = msg
                        .args()
                        .iter()
                        .map(|a| a.as_str().map_err(|e| e.to_string()))
                        .collect::<Result<Vec<&str>, _>>()?;
                    let atom = spatula_core::world::atom(self.program, predicate, &args)
                        .map_err(|e| e.to_string())?;
                    Ok(Input::Goal {
                        id: msg.id,
                        atom: Some(atom),
                        received,
                    })
                }
            }
        };
        go().unwrap_or_else(|reason| Input::Rejected {
            reason: format!("goal {}: {reason}", msg.id),
        })
    }

    /// Action feedback, or why it is refused, read now.
    pub fn feedback(&self, msg: &ActionFeedback) -> Input {
        self.feedback_at(msg, crate::sim::now_ns())
    }

    /// Action feedback, or why it is refused, read at `now_ns` (the planner's clock, ns since
    /// the Unix epoch).
    pub fn feedback_at(&self, msg: &ActionFeedback, now_ns: u64) -> Input {
        let go = || -> Result<Input, String> {
            msg.validate(self.fingerprint).map_err(|e| e.to_string())?;
            // Which planner's plan it is about is for the session to say: its own, or one of
            // the planner whose journal it took over.
            Ok(Input::Feedback {
                incarnation: msg.incarnation,
                plan_id: msg.plan_id,
                action: msg.action,
                kind: msg.kind().map_err(|e| e.to_string())?,
                read_ns: sane_time("stamp_ns", msg.stamp_ns, now_ns).map(|()| now_ns)?,
            })
        };
        go().unwrap_or_else(|reason| Input::Rejected {
            reason: format!("feedback for plan {}: {reason}", msg.plan_id),
        })
    }
}

/// A time from outside, checked against the planner's clock `now_ns`: refused when more than
/// [`MAX_FUTURE_NS`] ahead.
fn sane_time(field: &str, t: u64, now_ns: u64) -> Result<(), String> {
    if t > now_ns.saturating_add(MAX_FUTURE_NS) {
        return Err(format!(
            "{field} {t} is {:.1} s in the future of the planner's clock (at most {} s allowed)",
            (t - now_ns) as f64 / 1e9,
            MAX_FUTURE_NS / 1_000_000_000
        ));
    }
    Ok(())
}
