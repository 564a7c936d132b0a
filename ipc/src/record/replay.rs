//! A recording replayed through the session code that made it: the recorded inputs read
//! again by the same [`Intake`] and applied by the same [`Session`] in the recorded batches,
//! its planning runs started and ended where the recording says, every clock reading taken
//! from the recording ([`ReplayClock`]); each plan that comes out is compared with the one
//! recorded.
//!
//! A replay starts from the problem file, so a run that took over a journal (`serve --state`)
//! is refused, as is a recording that dropped records or was made for another domain. A run
//! whose search ran out of its time limit may plan differently when replayed (the limit is
//! the machine's time, not the recording's).

use std::sync::Arc;
use std::time::Duration;

use serde_json::Value;
use spatula_core::model::Program;
use spatula_core::plan::{plan_in, Report};

use super::read::{Record, Recording};
use super::schema::Channel;
use crate::json;
use crate::serve::clock::{Clock, ReplayClock};
use crate::serve::inputs::Reader;
use crate::serve::intake::{At, Intake, Sample};
use crate::serve::session::{Input, Output, Run, Session, SessionConfig};

/// Why a recording cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Recorded with other domain files.
    #[error(
        "the recording was made for the domain with fingerprint {recorded}; these files' \
         fingerprint is {given:#018x}"
    )]
    Fingerprint {
        /// The recording's.
        recorded: String,
        /// The files'.
        given: u64,
    },
    /// The run took over a journal.
    #[error(
        "the recorded planner took over a journal (`serve --state`): a replay starts from \
         the problem file and cannot follow it"
    )]
    Journal,
    /// Records are missing.
    #[error("the recording dropped {0} record(s) (its writer fell behind): it cannot be replayed exactly")]
    Dropped(u64),
    /// The metadata lacks an entry, or has a bad one.
    #[error("the recording's metadata has no valid `{0}`")]
    Metadata(&'static str),
    /// A record cannot be read back.
    #[error("record {record}: {reason}")]
    Record {
        /// Its number.
        record: u64,
        /// What is wrong.
        reason: String,
    },
}

/// How a replay went.
#[derive(Clone, Debug)]
pub struct Replayed {
    /// Plans compared, equal.
    pub same: usize,
    /// The first difference, if any.
    pub difference: Option<Difference>,
}

/// Where the replay and the recording part.
#[derive(Clone, Debug)]
pub struct Difference {
    /// The record where it shows.
    pub record: u64,
    /// What differs.
    pub what: String,
    /// The plan recorded, if a plan differs.
    pub recorded: Option<Value>,
    /// The plan replayed, if a plan differs.
    pub replayed: Option<Value>,
}

/// The session's knobs as the recording's metadata gives them.
///
/// # Errors
/// [`ReplayError::Metadata`].
pub fn session_config(rec: &Recording) -> Result<SessionConfig, ReplayError> {
    fn get<T: std::str::FromStr>(rec: &Recording, key: &'static str) -> Result<T, ReplayError> {
        rec.meta(key)
            .and_then(|v| v.parse().ok())
            .ok_or(ReplayError::Metadata(key))
    }
    fn micros(rec: &Recording, key: &'static str) -> Result<Option<Duration>, ReplayError> {
        match rec.meta(key) {
            Some("") => Ok(None),
            _ => get(rec, key).map(|us| Some(Duration::from_micros(us))),
        }
    }
    Ok(SessionConfig {
        units_per_metre: get(rec, "units_per_metre")?,
        tolerance: get(rec, "tolerance")?,
        confirmations: get(rec, "confirmations")?,
        planning_timeout: micros(rec, "planning_timeout_us")?,
        action_timeout: micros(rec, "action_timeout_us")?
            .ok_or(ReplayError::Metadata("action_timeout_us"))?,
        tick: micros(rec, "tick_us")?,
    })
}

/// Checks that `rec` can be replayed on `program` (fingerprint `fingerprint`).
///
/// # Errors
/// [`ReplayError`].
pub fn check(rec: &Recording, fingerprint: u64) -> Result<(), ReplayError> {
    let recorded = rec
        .meta("fingerprint")
        .ok_or(ReplayError::Metadata("fingerprint"))?;
    if recorded != format!("{fingerprint:#018x}") {
        return Err(ReplayError::Fingerprint {
            recorded: recorded.to_string(),
            given: fingerprint,
        });
    }
    let dropped = rec.dropped();
    if dropped > 0 {
        return Err(ReplayError::Dropped(dropped));
    }
    let restored = rec
        .records
        .iter()
        .any(|r| r.channel == Channel::Session && r.json["event"] == "restore");
    if restored {
        return Err(ReplayError::Journal);
    }
    Ok(())
}

/// A planning run under way in the replay: started, its answer computed, not yet finished.
struct Running {
    run: Run,
    report: Report,
}

/// Replays `rec` on `program` (fingerprint `fingerprint`) up to record `until`, handing each
/// plan that comes out to `each_plan`; stops at the first difference.
///
/// # Errors
/// [`ReplayError`]: the recording cannot be replayed.
pub fn replay(
    program: &Program,
    fingerprint: u64,
    rec: &Recording,
    until: Option<u64>,
    mut each_plan: impl FnMut(&Value),
) -> Result<Replayed, ReplayError> {
    check(rec, fingerprint)?;
    let config = session_config(rec)?;
    let incarnation = rec
        .meta("incarnation")
        .and_then(|v| v.parse().ok())
        .ok_or(ReplayError::Metadata("incarnation"))?;
    let first_ns = rec.records.first().map_or(0, |r| r.t_ns);
    let clock = Arc::new(ReplayClock::at(first_ns));
    let reader = Reader {
        program,
        fingerprint,
        units_per_metre: config.units_per_metre,
        tolerance: config.tolerance,
    };
    let mut intake = Intake::new(reader, false).clocked(clock.clone());
    let mut session =
        Session::with_incarnation(program, fingerprint, config, incarnation).clocked(clock.clone());
    let mut pending: Vec<Input> = Vec::new();
    let mut running: Option<Running> = None;
    let mut out: Vec<Output> = Vec::new();
    let mut replayed: std::collections::VecDeque<Value> = Default::default();
    let mut same = 0;
    let mut last_recorded: Option<Value> = None;
    let differ = |record: u64, what: String| Difference {
        record,
        what,
        recorded: None,
        replayed: None,
    };
    // The index of the next step after each record: a step after which the planner looked
    // for a run (every step outside a run) and found none must leave the replay none due.
    let steps: Vec<usize> = (0..rec.records.len())
        .filter(|&i| rec.records[i].channel == Channel::Session)
        .collect();
    let next_step = |i: usize| {
        let at = steps.partition_point(|&s| s <= i);
        steps.get(at).map(|&s| &rec.records[s])
    };
    for (i, r) in rec.records.iter().enumerate() {
        if until.is_some_and(|u| r.record > u) {
            break;
        }
        clock.set(r.t_ns);
        match r.channel {
            Channel::Observation | Channel::Goal | Channel::Feedback => {
                read_input(&mut intake, r, fingerprint, clock.as_ref(), &mut pending)?;
            }
            Channel::Session => match r.json["event"].as_str().unwrap_or("") {
                "apply" => session.apply(std::mem::take(&mut pending)),
                "resume" => session.resume(std::mem::take(&mut pending)),
                "run" => {
                    let Some(run) = session.take_run() else {
                        let what = "the recorded planner started a planning run here; the \
                                    replay had none due"
                            .to_string();
                        return Ok(Replayed {
                            same,
                            difference: Some(differ(r.record, what)),
                        });
                    };
                    let report = plan_in(&run.problem, Some(&run.domain), &session.options(), None);
                    running = Some(Running { run, report });
                }
                "finish" => {
                    let Some(Running { run, report }) = running.take() else {
                        return Err(ReplayError::Record {
                            record: r.record,
                            reason: "a run finished that never started".into(),
                        });
                    };
                    let cancelled = r.json["cancelled"].as_bool().unwrap_or(false);
                    session.finish(run.ticket, report, cancelled, &mut out);
                    session.give_back(run.problem);
                    session.flush_plan_log();
                    for o in out.drain(..) {
                        if let Output::Plan(p) = o {
                            let j = json::plan_json(&p);
                            each_plan(&j);
                            replayed.push_back(j);
                        }
                    }
                }
                "control" => {
                    session.control_seen(r.json["alive"].as_bool().unwrap_or(false));
                }
                "expire" => {
                    if !session.expire() {
                        let what = "the recorded planner took a running action as failed \
                                    here (its watchdog); the replay did not"
                            .to_string();
                        return Ok(Replayed {
                            same,
                            difference: Some(differ(r.record, what)),
                        });
                    }
                }
                other => {
                    return Err(ReplayError::Record {
                        record: r.record,
                        reason: format!("unknown session event {other:?}"),
                    })
                }
            },

            Channel::Status => {
                // The status step may settle the state (executing → done) as it did.
                session.status(&mut Vec::new());
            }
            Channel::Plan => {
                let recorded = r.json["message"].clone();
                last_recorded = Some(recorded.clone());
                match replayed.pop_front() {
                    Some(j) if j == recorded => same += 1,
                    replay => {
                        let what = match &replay {
                            Some(_) => format!("plan {} differs", recorded["plan_id"]),
                            None => format!(
                                "plan {} was published; the replay made no plan here",
                                recorded["plan_id"]
                            ),
                        };
                        return Ok(Replayed {
                            same,
                            difference: Some(Difference {
                                record: r.record,
                                what,
                                recorded: Some(recorded),
                                replayed: replay,
                            }),
                        });
                    }
                }
            }
            Channel::Scene => {}
        }
        let looked = r.channel == Channel::Session && running.is_none();
        if looked && next_step(i).is_some_and(|n| n.json["event"] != "run") && session.run_due() {
            let replay = plan_now(&mut session);
            let what = match &last_recorded {
                Some(p) => format!(
                    "the replay makes a new plan here; the recorded planner kept plan {}",
                    p["plan_id"]
                ),
                None => "the replay makes a plan here; the recorded planner made none".into(),
            };
            return Ok(Replayed {
                same,
                difference: Some(Difference {
                    record: r.record,
                    what,
                    recorded: last_recorded,
                    replayed: replay,
                }),
            });
        }
    }
    let difference = replayed.pop_front().map(|extra| Difference {
        record: rec.records.last().map_or(0, |r| r.record),
        what: format!(
            "the replay made plan {}, which the recording does not have",
            extra["plan_id"]
        ),
        recorded: None,
        replayed: Some(extra),
    });
    Ok(Replayed { same, difference })
}

/// Plans now, to the end, as the planner would have: the plan made, if one was.
fn plan_now(session: &mut Session) -> Option<Value> {
    let run = session.take_run()?;
    let report = plan_in(&run.problem, Some(&run.domain), &session.options(), None);
    let mut out = Vec::new();
    session.finish(run.ticket, report, false, &mut out);
    out.into_iter().find_map(|o| match o {
        Output::Plan(p) => Some(json::plan_json(&p)),
        Output::Status(_) => None,
    })
}

/// Reads an input record again, as the planner read it then.
fn read_input(
    intake: &mut Intake<'_>,
    r: &Record,
    fingerprint: u64,
    clock: &dyn Clock,
    batch: &mut Vec<Input>,
) -> Result<(), ReplayError> {
    let bad = |reason: String| ReplayError::Record {
        record: r.record,
        reason,
    };
    let publisher = r.json["publisher"]
        .as_str()
        .and_then(|p| u128::from_str_radix(p.trim_start_matches("0x"), 16).ok())
        .ok_or_else(|| bad("no `publisher`".into()))?;
    let at = At {
        now: clock.now(),
        wall_ns: r.t_ns,
        mono_ns: 0,
    };
    let message = r.json["message"].clone();
    if let Some(reason) = r.json["refused"].as_str() {
        // Refused then: refused again, for the reason recorded (its JSON form may not say
        // all that was wrong: a fingerprint, a NaN, a name that does not decode).
        let (topic, seq) = (topic_of(r.channel), message["seq"].as_u64().unwrap_or(0));
        if let Some(topic) = topic {
            intake.refuse(topic, publisher, seq, reason.to_string(), batch);
        }
        return Ok(());
    }
    let read = match r.channel {
        Channel::Observation => json::observation_from_json(message, fingerprint)
            .map(|m| intake.read(publisher, Sample::Observation(&m), at, batch)),
        Channel::Goal => json::goal_from_json(message, fingerprint)
            .map(|m| intake.read(publisher, Sample::Goal(&m), at, batch)),
        Channel::Feedback => json::feedback_from_json(message, fingerprint)
            .map(|m| intake.read(publisher, Sample::Feedback(&m), at, batch)),
        _ => Ok(()),
    };
    read.map_err(|e| bad(e.to_string()))
}

/// The topic an input channel records.
fn topic_of(channel: Channel) -> Option<crate::Topic> {
    match channel {
        Channel::Observation => Some(crate::Topic::Observation),
        Channel::Goal => Some(crate::Topic::Goal),
        Channel::Feedback => Some(crate::Topic::Feedback),
        _ => None,
    }
}
