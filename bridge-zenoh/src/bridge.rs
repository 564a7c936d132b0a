//! The bridge itself: iceoryx2 in, Zenoh out (and goals the other way, when allowed).
//!
//! * The **forwarding loop** (the calling thread) waits in an iceoryx2 WaitSet on the
//!   listeners of the plan, status, observation and feedback services (no busy polling, no
//!   timer unless an observation is held back by the rate limit; SIGINT/SIGTERM end the wait
//!   cleanly). Whatever woke it, it drains every inbox: each message is validated against the
//!   domain's fingerprint (refused ones are counted and logged, not forwarded), turned into
//!   JSON ([`crate::json`]) and put on Zenoh with `CongestionControl::Drop` (a slow link never
//!   blocks the loop). Observations go through a [`Latest`] limiter. The latched plan and
//!   status reach a bridge started late with an event too: its inboxes announce themselves to
//!   the planner ([`spatula_ipc::joined`]).
//! * Zenoh subscribers are not latched: when a plan or status publisher goes from "nobody
//!   listens" to "somebody listens", the last plan and status are put again (from Zenoh's
//!   matching callback); and the
//!   queryable `spatula/<robot>/state` answers any late joiner with both.
//! * The liveliness token `spatula/<robot>/alive` shows the bridge is up.
//! * With [`BridgeConfig::allow_goals`], a **goal thread** takes JSON goals from a Zenoh
//!   subscriber on `spatula/<robot>/goal`, checks them ([`crate::json::parse_goal`]) and
//!   publishes [`GoalRequest`]s to the planner through its own iceoryx2 node; a goal it
//!   refuses is counted, logged and answered on `spatula/<robot>/goal_refused` with
//!   `{"id": N or null, "reason": "..."}`. Without it, no goal subscriber is declared at all.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use serde_json::{json, Value};
use spatula_ipc::serve::clean_dead_nodes;
use spatula_ipc::services::{config_with_prefix, node, Transport};
use spatula_ipc::{
    ActionFeedback, GoalRequest, Inbox, Message, Observation, Outbox, PlanMessage, PlannerStatus,
};
use zenoh::bytes::Encoding;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

use crate::config::{zenoh_config, BridgeConfig, Keys};
use crate::domain::Domain;
use crate::error::BridgeError;
use crate::json;
use crate::rate::Latest;

/// What the bridge did, per topic.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Plans put on Zenoh.
    pub plans: u64,
    /// Statuses put on Zenoh.
    pub statuses: u64,
    /// Observations put on Zenoh.
    pub observations: u64,
    /// Observations not forwarded because a newer one came before their turn.
    pub observations_skipped: u64,
    /// Feedback messages put on Zenoh.
    pub feedback: u64,
    /// Messages from iceoryx2 that failed `validate` (not forwarded).
    pub rejected: u64,
    /// Goals handed to the planner.
    pub goals: u64,
    /// Goals refused (bad JSON, unknown predicate or object, ...).
    pub goals_refused: u64,
    /// Zenoh puts that failed.
    pub put_errors: u64,
}

impl Counters {
    /// The counters as a JSON object (part of the `state` answer).
    pub fn to_json(&self) -> Value {
        json!({
            "plans": self.plans,
            "statuses": self.statuses,
            "observations": self.observations,
            "observations_skipped": self.observations_skipped,
            "feedback": self.feedback,
            "rejected": self.rejected,
            "goals": self.goals,
            "goals_refused": self.goals_refused,
            "put_errors": self.put_errors,
        })
    }
}

/// What the forwarding loop, the queryable and the goal thread share.
#[derive(Debug, Default)]
struct Shared {
    plan: Option<Value>,
    status: Option<Value>,
    counters: Counters,
}

type SharedState = Arc<Mutex<Shared>>;

fn lock(s: &SharedState) -> std::sync::MutexGuard<'_, Shared> {
    s.lock().unwrap_or_else(PoisonError::into_inner)
}

fn zerr(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> BridgeError {
    let what = what.into();
    move |source| BridgeError::Zenoh { what, source }
}

fn waitset_err(e: impl std::fmt::Debug) -> BridgeError {
    BridgeError::WaitSet(format!("{e:?}"))
}

/// Whether the `n`-th event of a kind deserves a log line (1st, 2nd, 4th, 8th, ...): a peer
/// that sends garbage at 100 Hz must not flood the log.
fn worth_logging(n: u64) -> bool {
    n.is_power_of_two()
}

/// The four Zenoh publishers.
struct Publishers {
    plan: Publisher<'static>,
    status: Publisher<'static>,
    observation: Publisher<'static>,
    feedback: Publisher<'static>,
}

fn declare_publisher(session: &Session, key: &str) -> Result<Publisher<'static>, BridgeError> {
    session
        .declare_publisher(key.to_string())
        .congestion_control(CongestionControl::Drop)
        .encoding(Encoding::APPLICATION_JSON)
        .wait()
        .map_err(zerr(format!("declare a publisher on {key}")))
}

/// Runs the bridge until SIGINT/SIGTERM; returns what it did.
///
/// # Errors
/// [`BridgeError`] if the Zenoh session or an entity cannot be set up, an iceoryx2 service
/// cannot be opened, or the WaitSet fails.
pub fn run(config: &BridgeConfig, domain: &Domain) -> Result<Counters, BridgeError> {
    let keys = Keys::new(&config.robot)?;
    let iox = config_with_prefix(&config.prefix)?;
    let cleaned = clean_dead_nodes(&iox);
    if cleaned > 0 {
        tracing::info!("cleaned {cleaned} dead iceoryx2 node(s) left by earlier processes");
    }
    let zconfig = zenoh_config(config)?;
    let session = zenoh::open(zconfig)
        .wait()
        .map_err(zerr("open the Zenoh session"))?;
    let result = run_session(config, domain, &keys, &iox, &session);
    if let Err(e) = session.close().wait() {
        tracing::warn!("closing the Zenoh session: {e}");
    }
    result
}

fn run_session(
    config: &BridgeConfig,
    domain: &Domain,
    keys: &Keys,
    iox: &iceoryx2::config::Config,
    session: &Session,
) -> Result<Counters, BridgeError> {
    let shared: SharedState = Arc::default();
    let _alive = session
        .liveliness()
        .declare_token(keys.alive.clone())
        .wait()
        .map_err(zerr(format!("declare the liveliness token {}", keys.alive)))?;
    let _state = {
        let shared = shared.clone();
        let key = keys.state.clone();
        session
            .declare_queryable(keys.state.clone())
            .callback(move |query| {
                let answer = {
                    let s = lock(&shared);
                    let mut v = json::state_json(s.plan.as_ref(), s.status.as_ref());
                    v["bridge"] = s.counters.to_json();
                    v.to_string()
                };
                if let Err(e) = query
                    .reply(key.clone(), answer)
                    .encoding(Encoding::APPLICATION_JSON)
                    .wait()
                {
                    tracing::warn!("cannot answer a query on {key}: {e}");
                }
            })
            .wait()
            .map_err(zerr(format!("declare the queryable {}", keys.state)))?
    };
    let pubs = Publishers {
        plan: declare_publisher(session, &keys.plan)?,
        status: declare_publisher(session, &keys.status)?,
        observation: declare_publisher(session, &keys.observation)?,
        feedback: declare_publisher(session, &keys.feedback)?,
    };
    // A subscriber that appears gets the last plan and status again (Zenoh does not latch),
    // put from the matching callback itself: the forwarding loop need not wake for it.
    let matching = |p: &Publisher<'static>, what: &str| {
        let (session, shared) = (session.clone(), shared.clone());
        let (plan_key, status_key) = (keys.plan.clone(), keys.status.clone());
        p.matching_listener()
            .callback(move |status| {
                if status.matching() {
                    let (plan, status) = {
                        let s = lock(&shared);
                        (s.plan.clone(), s.status.clone())
                    };
                    for (key, v) in [(&plan_key, plan), (&status_key, status)] {
                        if let Some(v) = v {
                            put_on(&session, key, &v, &shared);
                        }
                    }
                }
            })
            .wait()
            .map_err(zerr(format!("declare a matching listener for {what}")))
    };
    let _plan_matching = matching(&pubs.plan, &keys.plan)?;
    let _status_matching = matching(&pubs.status, &keys.status)?;

    let goals = if config.allow_goals {
        let subscriber = session
            .declare_subscriber(keys.goal.clone())
            .wait()
            .map_err(zerr(format!(
                "declare the goal subscriber on {}",
                keys.goal
            )))?;
        Some(GoalThread::start(
            subscriber,
            iox.clone(),
            config.robot.clone(),
            domain.clone(),
            shared.clone(),
            Refusals {
                session: session.clone(),
                key: keys.goal_refused.clone(),
            },
        )?)
    } else {
        None
    };
    tracing::info!(
        "bridging robot `{}` (prefix `{}`) to Zenoh under spatula/{}/: plan, status, observation \
         (at most {}), feedback; queryable {}; goals {}",
        config.robot,
        config.prefix,
        config.robot,
        if config.max_observation_hz > 0.0 {
            format!("{} Hz", config.max_observation_hz)
        } else {
            "every one".into()
        },
        keys.state,
        if config.allow_goals {
            format!("accepted on {}", keys.goal)
        } else {
            "refused (read-only)".into()
        }
    );
    let result = forward(config, domain, iox, &pubs, &shared);
    // Close the session before joining: that ends the goal subscriber's `recv`.
    drop(pubs);
    if let Err(e) = session.close().wait() {
        tracing::warn!("closing the Zenoh session: {e}");
    }
    if let Some(g) = goals {
        g.join()?;
    }
    let counters = lock(&shared).counters.clone();
    result.map(|()| counters)
}

/// Validates `msg`; counts and logs a refusal.
fn accept<T: Message>(msg: &T, fingerprint: u64, what: &str, shared: &SharedState) -> bool {
    match msg.validate(fingerprint) {
        Ok(()) => true,
        Err(e) => {
            let n = {
                let mut s = lock(shared);
                s.counters.rejected += 1;
                s.counters.rejected
            };
            if worth_logging(n) {
                tracing::warn!("{what} refused, not forwarded: {e} ({n} refused so far)");
            }
            false
        }
    }
}

/// Puts `value` on `key` through the session, as the publishers do (JSON, dropped rather than
/// blocking); failures are counted as [`put`]'s are.
fn put_on(session: &Session, key: &str, value: &Value, shared: &SharedState) {
    let put = session
        .put(key.to_string(), value.to_string())
        .congestion_control(CongestionControl::Drop)
        .encoding(Encoding::APPLICATION_JSON)
        .wait();
    if let Err(e) = put {
        let n = {
            let mut s = lock(shared);
            s.counters.put_errors += 1;
            s.counters.put_errors
        };
        if worth_logging(n) {
            tracing::warn!("zenoh put on {key} failed: {e}");
        }
    }
}

fn put(publisher: &Publisher<'static>, value: &Value, shared: &SharedState) -> bool {
    match publisher.put(value.to_string()).wait() {
        Ok(()) => true,
        Err(e) => {
            let n = {
                let mut s = lock(shared);
                s.counters.put_errors += 1;
                s.counters.put_errors
            };
            if worth_logging(n) {
                tracing::warn!("zenoh put on {} failed: {e}", publisher.key_expr());
            }
            false
        }
    }
}

/// The forwarding loop (see the [module docs](self)).
fn forward(
    config: &BridgeConfig,
    domain: &Domain,
    iox: &iceoryx2::config::Config,
    pubs: &Publishers,
    shared: &SharedState,
) -> Result<(), BridgeError> {
    let fp = domain.fingerprint;
    let node = node("spatula_bridge", iox)?;
    let plans = Inbox::<PlanMessage>::open(&node, &config.robot)?;
    let statuses = Inbox::<PlannerStatus>::open(&node, &config.robot)?;
    let observations = Inbox::<Observation>::open(&node, &config.robot)?;
    let feedback = Inbox::<ActionFeedback>::open(&node, &config.robot)?;
    let mut limiter = Latest::<Box<Observation>>::new(config.max_observation_hz);
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(waitset_err)?;
    let attach = |l| waitset.attach_notification(l).map_err(waitset_err);
    let _plan_guard = attach(plans.listener())?;
    let _status_guard = attach(statuses.listener())?;
    let _observation_guard = attach(observations.listener())?;
    let _feedback_guard = attach(feedback.listener())?;
    let mut skipped_seen = 0;
    // Woken by a message, or when the observation held back by the rate limit is due;
    // otherwise asleep (the latched plan and status reach a late-joining bridge with an event:
    // it announces itself, see `spatula_ipc::joined`).
    let outcome = loop {
        let result = match limiter.due() {
            Some(t) => waitset.wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                t.saturating_duration_since(Instant::now()),
            ),
            None => waitset.wait_and_process_once(|_| CallbackProgression::Continue),
        }
        .map_err(waitset_err)?;
        if matches!(
            result,
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt
        ) {
            break result;
        }
        // Plans before statuses: a status naming plan N follows plan N on the wire too.
        let mut step = || -> Result<(), BridgeError> {
            plans.drain(|m| {
                if accept(m, fp, "plan", shared) {
                    let v = json::plan_json(m);
                    let ok = put(&pubs.plan, &v, shared);
                    let mut s = lock(shared);
                    s.counters.plans += u64::from(ok);
                    s.plan = Some(v);
                }
            })?;
            statuses.drain(|m| {
                if accept(m, fp, "status", shared) {
                    let v = json::status_json(m);
                    let ok = put(&pubs.status, &v, shared);
                    let mut s = lock(shared);
                    s.counters.statuses += u64::from(ok);
                    s.status = Some(v);
                }
            })?;
            feedback.drain(|m| {
                if accept(m, fp, "feedback", shared) {
                    let ok = put(&pubs.feedback, &json::feedback_json(m), shared);
                    lock(shared).counters.feedback += u64::from(ok);
                }
            })?;
            observations.drain(|m| {
                if accept(m, fp, "observation", shared) {
                    limiter.offer(Box::new(*m));
                }
            })?;
            if let Some(o) = limiter.take(Instant::now()) {
                let ok = put(&pubs.observation, &json::observation_json(&o), shared);
                lock(shared).counters.observations += u64::from(ok);
            }
            if limiter.superseded() != skipped_seen {
                skipped_seen = limiter.superseded();
                lock(shared).counters.observations_skipped = skipped_seen;
            }
            Ok(())
        };
        step()?;
    };
    match outcome {
        WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt => {
            tracing::info!("stopping: SIGINT/SIGTERM");
        }
        other => tracing::info!("stopping: {other:?}"),
    }
    Ok(())
}

/// Where the goal thread says why it refused a goal.
struct Refusals {
    session: Session,
    key: String,
}

impl Refusals {
    /// Puts `{"id": id, "reason": reason}` on `spatula/<robot>/goal_refused`.
    fn tell(&self, id: Option<u64>, reason: &str, shared: &SharedState) {
        put_on(
            &self.session,
            &self.key,
            &json!({"id": id, "reason": reason}),
            shared,
        );
    }
}

/// The id of a goal that was refused, if its JSON has one.
fn goal_id(payload: &[u8]) -> Option<u64> {
    serde_json::from_slice::<Value>(payload)
        .ok()
        .and_then(|v| v.get("id").and_then(Value::as_u64))
}

/// The thread that hands goals from Zenoh to the planner.
struct GoalThread {
    handle: std::thread::JoinHandle<()>,
}

impl GoalThread {
    /// Starts the thread; returns once its iceoryx2 publisher is open (or failed to open).
    fn start(
        subscriber: Subscriber<FifoChannelHandler<Sample>>,
        iox: iceoryx2::config::Config,
        robot: String,
        domain: Domain,
        shared: SharedState,
        refusals: Refusals,
    ) -> Result<GoalThread, BridgeError> {
        let (ready_tx, ready_rx) = std::sync::mpsc::sync_channel::<Result<(), BridgeError>>(1);
        let handle = std::thread::Builder::new()
            .name("goals".into())
            .spawn(move || {
                let opened = node("spatula_bridge_goals", &iox)
                    .and_then(|n| Outbox::<GoalRequest>::open(&n, &robot).map(|o| (n, o)));
                let (_node, outbox) = match opened {
                    Ok(x) => {
                        let _ = ready_tx.send(Ok(()));
                        x
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e.into()));
                        return;
                    }
                };
                // Ends when the session closes. Requests are numbered as this publisher sends
                // them (the planner counts the gaps as lost).
                let mut seq = 0u64;
                while let Ok(sample) = subscriber.recv() {
                    hand_goal(&sample, &domain, &outbox, &shared, &refusals, &mut seq);
                }
            })
            .map_err(|e| BridgeError::Thread {
                name: "goals",
                reason: e.to_string(),
            })?;
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(GoalThread { handle }),
            Ok(Err(e)) => {
                let _ = handle.join();
                Err(e)
            }
            Err(_) => Err(BridgeError::Thread {
                name: "goals",
                reason: "ended before it was ready".into(),
            }),
        }
    }

    fn join(self) -> Result<(), BridgeError> {
        self.handle.join().map_err(|_| BridgeError::Thread {
            name: "goals",
            reason: "panicked".into(),
        })
    }
}

/// Checks one goal from Zenoh and publishes it to the planner.
fn hand_goal(
    sample: &Sample,
    domain: &Domain,
    outbox: &Outbox<GoalRequest>,
    shared: &SharedState,
    refusals: &Refusals,
    seq: &mut u64,
) {
    let payload = sample.payload().to_bytes();
    let goal = match json::parse_goal(&payload, &domain.program, domain.fingerprint) {
        Ok(g) => g,
        Err(e) => {
            lock(shared).counters.goals_refused += 1;
            tracing::warn!("goal refused: {e}");
            refusals.tell(goal_id(&payload), &e.to_string(), shared);
            return;
        }
    };
    *seq = seq.wrapping_add(1);
    let goal = goal.with_seq(*seq);
    match outbox.send(&goal) {
        Ok(delivered) => {
            lock(shared).counters.goals += 1;
            let what = match goal.op() {
                Ok(spatula_ipc::GoalOp::Add) => {
                    let args: Vec<String> = goal.args().iter().map(ToString::to_string).collect();
                    format!("add {}({})", goal.predicate, args.join(", "))
                }
                _ => "withdraw".to_string(),
            };
            if delivered == 0 {
                tracing::warn!("goal {} ({what}): no planner is listening", goal.id);
            } else {
                tracing::info!("goal {} ({what}) handed to the planner", goal.id);
            }
        }
        Err(e) => {
            lock(shared).counters.goals_refused += 1;
            tracing::warn!("goal {}: cannot publish it: {e}", goal.id);
            refusals.tell(
                Some(goal.id),
                &format!("cannot hand it to the planner: {e}"),
                shared,
            );
        }
    }
}
