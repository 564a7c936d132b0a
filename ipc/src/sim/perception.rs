//! A perception simulator: it publishes what is on each bounded support, at a chosen rate and
//! with noise, as [`Observation`]s; it follows the plans and feedback on the bus, so it sees the
//! objects that control moves where control put them.

use std::time::Duration;

use iceoryx2::prelude::*;
use spatula_core::model::{ObjectId, Program};
use spatula_core::scene::scenes;
use spatula_core::world::World;

use super::{ground_action, now_ns};
use crate::fingerprint::fingerprint;
use crate::joined::Joined;
use crate::services::{config_with_prefix, node, Transport};
use crate::{
    ActionFeedback, FeedbackKind, Inbox, IpcError, Name, Observation, ObservedObject, Outbox,
    PlanMessage, Pose,
};

/// How the simulated camera behaves.
#[derive(Clone, Debug)]
pub struct PerceptionConfig {
    /// Robot name.
    pub robot: String,
    /// iceoryx2 prefix.
    pub prefix: String,
    /// Observations per second (per support).
    pub rate_hz: f64,
    /// Uniform noise on positions, ± metres.
    pub noise_m: f64,
    /// Domain units per metre.
    pub units_per_metre: f64,
    /// Where each support is in the robot frame (the same for all here).
    pub support_in_robot: Pose,
    /// Give poses in the robot frame (with the transform) rather than the support's.
    pub robot_frame: bool,
    /// Stop after this many rounds (`None`: until SIGINT/SIGTERM).
    pub rounds: Option<u64>,
    /// Seed of the noise.
    pub seed: u64,
    /// How far this perception's clock is off (ns, negative: behind): added to every
    /// capture stamp, to try the planner against a clock that is not its own.
    pub clock_skew_ns: i64,
    /// The simulated robot's record ([`crate::sim::record`]): when given, the world shown is
    /// the files' with the recorded actions done, read again whenever control adds one
    /// (rather than followed from the plans and feedback on the bus).
    pub record: Option<std::path::PathBuf>,
}

impl PerceptionConfig {
    /// Defaults: 10 Hz, ±1 mm, a domain in centimetres, tables 60 cm ahead of the robot.
    pub fn new(robot: &str, prefix: &str) -> PerceptionConfig {
        PerceptionConfig {
            robot: robot.into(),
            prefix: prefix.into(),
            rate_hz: 10.0,
            noise_m: 0.001,
            units_per_metre: 100.0,
            support_in_robot: Pose::from_xyz_yaw(0.6, -0.3, 0.7, 0.0),
            robot_frame: false,
            rounds: None,
            seed: 7,
            clock_skew_ns: 0,
            record: None,
        }
    }
}

/// A small deterministic generator for the noise (xorshift64*).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (v >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The observation of one support in the simulated world.
pub fn observe(
    program: &Program,
    world: &World,
    support: ObjectId,
    seq: u64,
    cfg: &PerceptionConfig,
    noise: &mut dyn FnMut() -> f64,
) -> Observation {
    let fp = fingerprint(program);
    let name = |s: &str| Name::new(s).unwrap_or(Name::EMPTY);
    let stamp = u64::try_from(i128::from(now_ns()) + i128::from(cfg.clock_skew_ns)).unwrap_or(1);
    let mut msg = Observation::new(fp, seq, stamp, name(&program.objects[support.ix()].name));
    msg.support_in_robot = cfg.support_in_robot;
    msg.frame = u32::from(cfg.robot_frame);
    let upm = cfg.units_per_metre;
    for s in world.on_support(support) {
        let [x1, x2, y1, y2] = s.rect;
        let cx = (x1 + x2) as f64 / 2.0 / upm + noise() * cfg.noise_m;
        let cy = (y1 + y2) as f64 / 2.0 / upm + noise() * cfg.noise_m;
        let mut pose = Pose::from_xyz_yaw(cx, cy, 0.0, 0.0);
        if cfg.robot_frame {
            pose = Pose::from_isometry(&(cfg.support_in_robot.to_isometry() * pose.to_isometry()));
        }
        let obj = &program.objects[s.object.ix()];
        let o = ObservedObject::new(
            name(&obj.name),
            name(&program.concepts[obj.concept.ix()].name),
            pose,
            (x2 - x1) as f64 / upm,
            (y2 - y1) as f64 / upm,
        );
        let _ = msg.push(o);
    }
    msg
}

/// What a planned action that succeeded does to the simulated world.
fn apply(program: &Program, world: &mut World, a: &crate::PlannedAction) {
    let Some((op, args)) = ground_action(program, a) else {
        return;
    };
    let placed: Vec<(ObjectId, ObjectId, [i64; 4])> = if a.has_placement == 1 {
        let support = a.support.as_str().ok().and_then(|s| program.object(s));
        match (args.first(), support) {
            (Some(o), Some(s)) => vec![(*o, s, a.rect)],
            _ => Vec::new(),
        }
    } else {
        Vec::new()
    };
    world.action_succeeded(op, &args, &placed);
}

/// Runs the simulator; returns how many observations it published.
pub fn run_perception(program: &Program, cfg: &PerceptionConfig) -> Result<u64, IpcError> {
    let iox = config_with_prefix(&cfg.prefix)?;
    let r = perceive(program, cfg, &iox);
    // The last process of the prefix to leave leaves nothing in /dev/shm.
    crate::peers::tidy_shm(&iox, &cfg.prefix);
    r
}

/// [`run_perception`] under the iceoryx2 configuration `iox`, until its node is dropped.
fn perceive(
    program: &Program,
    cfg: &PerceptionConfig,
    iox: &iceoryx2::config::Config,
) -> Result<u64, IpcError> {
    let iox = iox.clone();
    let node = node(
        &crate::peers::node_name(crate::peers::Role::Perception, &cfg.robot),
        &iox,
    )?;
    let out = Outbox::<Observation>::open(&node, &cfg.robot)?;
    let plans = Inbox::<PlanMessage>::open(&node, &cfg.robot)?;
    let feedback = Inbox::<ActionFeedback>::open(&node, &cfg.robot)?;
    // A planner that starts (or restarts) announces itself: it is handed our last observations
    // (the topic's history) at once, without waiting for our next round.
    let joined = Joined::open(&node, &cfg.robot)?;
    let fp = fingerprint(program);
    let supports: Vec<ObjectId> = scenes(program).iter().map(|s| s.support).collect();
    let mut record = match &cfg.record {
        Some(path) => Some(super::record::Record::open(path)?),
        None => None,
    };
    let mut world = match &record {
        Some(r) => super::record::world_of(program, r.steps()),
        None => World::new(program),
    };
    let mut known: Vec<PlanMessage> = Vec::new();
    let mut pending: Vec<ActionFeedback> = Vec::new();
    let mut rng = Noise(cfg.seed.max(1));
    let period = Duration::from_secs_f64(1.0 / cfg.rate_hz.clamp(0.1, 100_000.0));
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let tick = waitset.attach_interval(period).map_err(IpcError::waitset)?;
    let _plan_guard = waitset
        .attach_notification(plans.listener())
        .map_err(IpcError::waitset)?;
    let _fb_guard = waitset
        .attach_notification(feedback.listener())
        .map_err(IpcError::waitset)?;
    let joined_guard = waitset
        .attach_notification(joined.listener())
        .map_err(IpcError::waitset)?;
    let mut seq = 0u64;
    // One round: every support, numbered on.
    let round = |world: &World, seq: &mut u64, rng: &mut Noise| -> Result<(), IpcError> {
        for &s in &supports {
            *seq += 1;
            let msg = observe(program, world, s, *seq, cfg, &mut || rng.next());
            out.send(&msg)?;
        }
        Ok(())
    };
    let done = |seq: u64| cfg.rounds.is_some_and(|r| seq >= r * supports.len() as u64);
    // The first round at once (a camera shows the table as soon as it is on), then one per
    // period.
    if !done(seq) {
        round(&world, &mut seq, &mut rng)?;
    }
    if done(seq) {
        return Ok(seq);
    }
    let mut failure = None;
    waitset
        .wait_and_process(|id| {
            if id.has_event_from(&joined_guard) {
                let handed = joined
                    .take()
                    .and_then(|any| if any { out.hand_history() } else { Ok(()) });
                failure = handed.err().or(failure.take());
            }
            // Plans and feedback first, whatever woke us: what is published must show every
            // action that has ended.
            {
                let r = plans.drain_checked(fp, |m| {
                    if let Ok(m) = m {
                        known.retain(|k| k.plan_id != m.plan_id || k.incarnation != m.incarnation);
                        known.push(*m);
                        if known.len() > 8 {
                            known.remove(0);
                        }
                    }
                });
                failure = r.err().or(failure.take());
            }
            {
                let r = feedback.drain_checked(fp, |m| {
                    if let Ok(m) = m {
                        if m.kind() == Ok(FeedbackKind::Succeeded) {
                            pending.push(*m);
                        }
                    }
                });
                failure = r.err().or(failure.take());
                // With a record, the world is control's: read again when it changed.
                if let Some(rec) = record.as_mut() {
                    pending.clear();
                    match rec.reload() {
                        Ok(true) => world = super::record::world_of(program, rec.steps()),
                        Ok(false) => {}
                        Err(e) => failure = Some(e),
                    }
                }
                // Feedback on a plan not received yet waits for it.
                pending.retain(|m| {
                    // Matched by planner incarnation and plan id: plan ids start at 1
                    // again with every planner.
                    let Some(plan) = known
                        .iter()
                        .find(|k| k.plan_id == m.plan_id && k.incarnation == m.incarnation)
                    else {
                        return true;
                    };
                    if let Some(a) = plan.actions().get(m.action as usize) {
                        apply(program, &mut world, a);
                    }
                    false
                });
            }
            // While feedback waits for its plan, what we would show is out of date.
            if id.has_event_from(&tick) && pending.is_empty() {
                if let Err(e) = round(&world, &mut seq, &mut rng) {
                    failure = Some(e);
                }
            }
            if failure.is_some() || done(seq) {
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        })
        .map_err(IpcError::waitset)?;
    match failure {
        Some(e) => Err(e),
        None => Ok(seq),
    }
}
