//! What the session logs about the plans it makes, once they are out: the observations that
//! made them due, the plans and their actions.

use std::fmt::Write as _;

use spatula_core::model::ObjectId;
use spatula_core::world::Rect;

use super::Session;

/// Something to log once the plans are out.
pub(super) enum PlanLog {
    /// A line as it is.
    Line(String),
    /// A warning as it is.
    Warn(String),
    /// Observation `seq` of `support` differed from what was expected: each object that
    /// differs, where it was expected and where it was seen.
    Observed {
        seq: u64,
        support: ObjectId,
        differs: Vec<(ObjectId, Option<Rect>, Option<Rect>)>,
    },
    /// Plan `id` (found among the current and earlier plans when logged): how many actions it
    /// had, how long it took, the search's effort.
    Plan {
        id: u64,
        actions: usize,
        planning_us: u64,
        stats: spatula_core::plan::Stats,
    },
}

impl Session {
    /// The way of the observation behind the last plan made, with the plan's id, once: the
    /// planner adds the time of publication and logs it ([`Trace::line`]).
    ///
    /// [`Trace::line`]: crate::serve::stages::Trace::line
    pub fn take_trace(&mut self) -> Option<(u64, crate::serve::stages::Trace)> {
        self.last_trace.take()
    }

    /// Logs what the plans made since the last call came from (the observations that showed a
    /// change), and the plans (each and its actions): the planner calls it once they
    /// are published, so that logging never delays a plan. The plan they replaced for good is
    /// freed here too.
    ///
    /// The warnings of the inputs taken since the last call (refused, lost in transport, stale:
    /// [`RejectLog::take_lines`](crate::serve::log_limit::RejectLog::take_lines)) and of the
    /// runs that found no plan are written first, here too: the plan does not wait for them.
    pub fn flush_plan_log(&mut self) {
        self.retired = None;
        self.write_warnings();
        if self.plan_log.is_empty() {
            return;
        }
        if !tracing::enabled!(tracing::Level::INFO) {
            self.plan_log.clear(); // nobody reads it: make none of it
            return;
        }
        // One event, one string: one write for the lot.
        let text = self.plan_log_text();
        if !text.is_empty() {
            tracing::info!("{text}");
        }
    }

    /// Writes the warnings due: the rate limiters' lines, then the runs' (taken out of the plan
    /// log, in order).
    pub(super) fn write_warnings(&mut self) {
        let limited = [
            &mut self.reject_log,
            &mut self.loss_log,
            &mut self.stale_log,
        ];
        for log in limited {
            for line in log.take_lines() {
                tracing::warn!("{line}");
            }
        }
        if self.plan_log.iter().any(|e| matches!(e, PlanLog::Warn(_))) {
            self.plan_log.retain(|e| match e {
                PlanLog::Warn(line) => {
                    tracing::warn!("{line}");
                    false
                }
                _ => true,
            });
        }
    }

    /// The lines [`flush_plan_log`](Self::flush_plan_log) logs, made now (the log emptied).
    pub(super) fn plan_log_text(&mut self) -> String {
        let mut text = String::new();
        fn line(text: &mut String, args: std::fmt::Arguments<'_>) {
            if !text.is_empty() {
                text.push('\n');
            }
            let _ = text.write_fmt(args);
        }
        for entry in std::mem::take(&mut self.plan_log) {
            match entry {
                PlanLog::Line(l) | PlanLog::Warn(l) => line(&mut text, format_args!("{l}")),
                PlanLog::Observed {
                    seq,
                    support,
                    differs,
                } => {
                    let objects = &self.world.program().objects;
                    line(
                        &mut text,
                        format_args!("observation #{seq} of {}: ", objects[support.ix()].name),
                    );
                    for (k, (o, was, now)) in differs.into_iter().enumerate() {
                        let name = &objects[o.ix()].name;
                        let sep = if k == 0 { "" } else { "; " };
                        let _ = match (was, now) {
                            (Some(w), Some(n)) => {
                                write!(text, "{sep}{name} expected at {w:?}, seen at {n:?}")
                            }
                            (None, Some(n)) => {
                                write!(text, "{sep}{name} seen at {n:?}, not expected")
                            }
                            _ => write!(text, "{sep}{name} expected, not seen"),
                        };
                    }
                }
                PlanLog::Plan {
                    id,
                    actions,
                    planning_us,
                    stats,
                } => {
                    let Some(c) = self
                        .current
                        .iter()
                        .chain(&self.earlier)
                        .find(|c| c.id == id)
                    else {
                        continue;
                    };
                    let moved: Vec<&str> = c
                        .plan
                        .fluents
                        .iter()
                        .filter(|f| {
                            f.origin == spatula_core::plan::net::network::Origin::Replacement
                        })
                        .filter_map(|f| f.args.first().map(String::as_str))
                        .collect();
                    line(
                        &mut text,
                        format_args!(
                            "plan {id}: {actions} actions in {planning_us} µs ({} search nodes; {})",
                            stats.nodes, stats.settled
                        ),
                    );
                    if !moved.is_empty() {
                        let _ = write!(
                            text,
                            "; re-places {} to adhere to the layout knowledge",
                            moved.join(", ")
                        );
                    }
                    for (k, a) in c.plan.actions.iter().enumerate() {
                        line(
                            &mut text,
                            format_args!(
                                "  a{:<2} [{:>3}, {:>3}] {}({})",
                                k + 1,
                                a.at.0,
                                a.at.1,
                                a.name,
                                a.args.join(", ")
                            ),
                        );
                    }
                }
            }
        }
        text
    }

    /// Adds a line to what [`flush_plan_log`](Self::flush_plan_log) logs next.
    pub fn log_later(&mut self, line: String) {
        self.plan_log.push(PlanLog::Line(line));
    }

    /// Adds a warning to what [`flush_plan_log`](Self::flush_plan_log) logs next.
    pub(super) fn warn_later(&mut self, line: String) {
        self.plan_log.push(PlanLog::Warn(line));
    }
}
