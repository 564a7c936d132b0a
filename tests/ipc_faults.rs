//! Fault injection (issue 25): the three robot processes of experiment 1 (`serve --state`,
//! `sim perception --record`, `sim control --record`), and one of them killed with SIGKILL at
//! an action boundary (just after control reported an action's end) or in the middle of an
//! action, then started again at once or after a second. The oracle is the simulated robot's
//! own record (`sim/record.rs`: every action control completed, in order), replayed on the
//! problem file's world: every action was possible when it ran (its preconditions held, the arm
//! held at most one object), the run took no more actions than a run without faults, and the
//! goals hold when the planner says `Done`. An action control was interrupted in never
//! completed, so it is in the record once at most, when it was done again.
//!
//! Also a twin planner started at every point (refused, exit 2, naming the first's pid), and
//! perception's clock 2 s behind and ahead of the planner's (the skew measured, the views
//! after an action not taken as stale), alone and with the planner killed.
//!
//! Experiment 4 (PR2: two arms, a move between tables) has each process killed at its 13
//! points and restarted at once, and the planner restarted after a second too.
//!
//! `fault_count` says how many cases each test ran (printed, with `--nocapture`): 78 kills of
//! exp1, 52 of exp4, 13 twins, 6 skewed clocks: 149.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use spatula_core::model::{Arg, Program};
use spatula_core::world::World;
use spatula_ipc::sim::record::{apply, parse, step_call};
use spatula_ipc::{PeerState, PlannerState};

use crate::ipc_util::*;
use crate::util::experiment;

/// An experiment to run, and the wall milliseconds of its plan tick.
#[derive(Clone, Copy, Debug)]
pub struct Exp {
    /// Its number (`examples/domains/expN.spl`).
    pub n: u32,
    /// Wall milliseconds per plan tick.
    pub tick_ms: u64,
}

/// Experiment 1 (7 actions of 5 ticks: 200 ms each).
const EXP1: Exp = Exp { n: 1, tick_ms: 40 };
/// Experiment 4 (7 actions, 44 ticks in all, a move of 20: 1.1 s).
const EXP4: Exp = Exp { n: 4, tick_ms: 25 };

/// A directory of one case, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(prefix: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("{prefix}state"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch directory");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Which process is killed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Victim {
    Planner,
    Control,
    Perception,
}

/// Where in the run.
#[derive(Clone, Copy, Debug)]
pub enum Point {
    /// Just after control reported the end of its `k`-th action (from 1).
    After(usize),
    /// Half-way through control's `k`-th action (from 1).
    Within(usize),
}

/// The scheduled duration (ticks) of each action of the plan made without faults.
fn fault_free(program: &Program) -> Vec<i64> {
    use spatula_core::plan::{plan_in, Options, Outcome};
    match plan_in(program, None, &Options::default(), None).outcome {
        Outcome::Plan(p) => p.actions.iter().map(|a| a.at.1 - a.at.0).collect(),
        other => panic!("the experiment has a plan: {other:?}"),
    }
}

/// Replays the record on the problem's world; panics naming the first impossible action.
/// Returns the world at the end.
fn replay(program: &Program, record: &Path, context: &str) -> (World, Vec<String>) {
    let text = std::fs::read_to_string(record).unwrap_or_else(|e| panic!("record: {e}"));
    let steps = parse(&text).unwrap_or_else(|e| panic!("record: {e}\n{text}"));
    let mut world = World::new(program);
    let holding = program
        .predicates
        .iter()
        .position(|p| p.name == "holding")
        .expect("the domain has holding/1");
    let arms = program
        .resources
        .iter()
        .find(|r| r.name == "arm")
        .map_or(1, |r| r.capacity) as usize;
    let mut done = Vec::new();
    for s in &steps {
        let call = step_call(s);
        let op = program
            .operators
            .iter()
            .find(|o| o.name == s.op)
            .unwrap_or_else(|| panic!("{call}: no such operator"));
        let args: Vec<_> = s
            .args
            .iter()
            .map(|a| program.object(a).expect("a known object"))
            .collect();
        for t in &op.requires {
            let ground: Vec<_> = t
                .args
                .iter()
                .map(|a| match a {
                    Arg::Const(c) => *c,
                    Arg::Param(k) => args[*k],
                })
                .collect();
            let atom = spatula_core::model::GroundAtom {
                predicate: t.predicate,
                args: ground.clone(),
            };
            let holds = match program.spatial_args(&atom) {
                Some((obj, sup)) if program.is_bounded_support(sup) => {
                    world.on_support(sup).iter().any(|x| x.object == obj)
                }
                _ => world.facts().contains(&atom),
            };
            assert!(
                holds,
                "{context}: {call} (action {} of the record) was impossible: {} did not hold; \
                 done before: {done:?}",
                done.len() + 1,
                program.predicates[t.predicate.ix()].name,
            );
        }
        apply(program, &mut world, s);
        let held = world
            .facts()
            .iter()
            .filter(|f| f.predicate.ix() == holding)
            .count();
        assert!(
            held <= arms,
            "{context}: after {call} the {arms} arm(s) hold {held} objects; done before: \
             {done:?}"
        );
        done.push(call);
    }
    (world, done)
}

/// Waits until `proc`'s log has `needle` `n` times; false if the time ran out.
fn wait_count(bus: &mut Bus, proc: usize, needle: &str, n: usize, timeout: Duration) -> bool {
    let until = Instant::now() + timeout;
    while Instant::now() < until {
        if bus.proc(proc).log().matches(needle).count() >= n {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

/// What goes wrong in a case.
#[derive(Clone, Copy, Debug)]
pub enum Fault {
    /// Nothing but the clocks (the run of a skewed clock alone).
    None,
    /// This process killed with SIGKILL, started again after the delay.
    Kill(Victim, Duration),
    /// A second planner started on the same robot, prefix and state directory: it must exit
    /// 2 at once naming the first one's pid, and the first must go on.
    Twin,
}

/// Runs one case: `fault` at `point` of a run of exp1 whose perception's clock is `skew_ms`
/// off the planner's. Returns a line about it.
pub fn case(exp: Exp, fault: Fault, point: Point, skew_ms: i64) -> String {
    let files = experiment(exp.n);
    let program = program(&files);
    let fp = fingerprint_of(&files);
    let context = match fault {
        Fault::None => format!("exp{}: perception's clock {skew_ms} ms off", exp.n),
        Fault::Kill(victim, delay) => format!(
            "exp{}: {victim:?} killed {point:?}, restarted after {delay:?} (perception's \
             clock {skew_ms} ms off)",
            exp.n
        ),
        Fault::Twin => format!("exp{}: a twin planner started {point:?}", exp.n),
    };
    let mut bus = Bus::new("fault");
    let scratch = Scratch::new(&bus.prefix);
    let state = scratch.0.join("planner");
    let record = scratch.0.join("robot.record");
    let state_s = state.to_string_lossy().into_owned();
    let record_s = record.to_string_lossy().into_owned();
    let skew_s = skew_ms.to_string();
    let tick_s = exp.tick_ms.to_string();
    let durations = fault_free(&program);
    let serve_args = ["--state", &state_s, "--tick-ms", &tick_s];
    let perception_args = [
        "--rate",
        "20",
        "--record",
        &record_s,
        "--clock-skew-ms",
        &skew_s,
    ];
    let control_args = ["--tick-ms", &tick_s, "--record", &record_s];
    let serve = bus.serve(&files, &serve_args);
    let perception = bus.sim("perception", &files, &perception_args);
    let control = bus.sim("control", &files, &control_args);
    let (needle, k) = match point {
        Point::After(k) => ("[control] done", k),
        Point::Within(k) => ("[control] start", k),
    };
    assert!(
        wait_count(&mut bus, control, needle, k, Duration::from_secs(20)),
        "{context}: control never got there\n{}",
        bus.logs()
    );
    if let Point::Within(k) = point {
        // Half-way through (the first plan is the fault-free one).
        let ticks = durations.get(k - 1).copied().unwrap_or(1).max(1) as u64;
        std::thread::sleep(Duration::from_millis(exp.tick_ms * ticks / 2));
    }
    match fault {
        Fault::None => {}
        Fault::Kill(victim, delay) => {
            let victim_proc = match victim {
                Victim::Planner => serve,
                Victim::Control => control,
                Victim::Perception => perception,
            };
            bus.proc(victim_proc).kill9();
            std::thread::sleep(delay);
            match victim {
                Victim::Planner => bus.serve(&files, &serve_args),
                Victim::Control => bus.sim("control", &files, &control_args),
                Victim::Perception => bus.sim("perception", &files, &perception_args),
            };
        }
        Fault::Twin => {
            let twin = bus.serve(&files, &serve_args);
            let status = bus.proc(twin).wait_exit(Duration::from_secs(10));
            assert_eq!(
                status.and_then(|s| s.code()),
                Some(2),
                "{context}: the twin must exit 2\n{}",
                bus.logs()
            );
            let first = bus.proc(serve).pid().to_string();
            bus.proc(twin).wait_output(Duration::from_secs(2));
            let said = bus.proc(twin).log();
            assert!(
                said.contains(&first),
                "{context}: the twin names the planner serving (pid {first}): {said}"
            );
            bus.assert_alive(serve);
        }
    }
    // The planner that runs now, through a peer that joins now (the latched status first).
    let mut peer = Peer::new(&bus, fp);
    let done = peer.status_where(&format!("{context}: Done"), Duration::from_secs(30), |s| {
        is(s, PlannerState::Done) && s.control() == PeerState::Alive
    });
    let (world, actions) = replay(&program, &record, &context);
    assert!(
        world.goals_hold(),
        "{context}: the planner says Done ({}) but the robot's world does not hold the goals; \
         done: {actions:?}",
        state_of(&done)
    );
    let most = durations.len();
    assert!(
        actions.len() <= most,
        "{context}: {} actions where a run without faults takes {most}: {actions:?}",
        actions.len()
    );
    if skew_ms != 0 {
        // The planner measured the skew (its clock is ahead by -skew), and did not take the
        // views that follow an action for stale ones (at most one in flight per action end).
        let measured_ms = done.clock_skew_us / 1000;
        assert!(
            (measured_ms + skew_ms).abs() < 100,
            "{context}: clock_skew_us {} measured",
            done.clock_skew_us
        );
        assert!(
            done.stale as usize <= most,
            "{context}: {} views stale: {}",
            done.stale,
            state_of(&done)
        );
    }
    format!(
        "{context}: {} actions, {} views stale, clock_skew_us {}, ok",
        actions.len(),
        done.stale,
        done.clock_skew_us
    )
}

/// Every kill point of a run of `n` actions: after each action but the last, and within each.
fn points(n: usize) -> Vec<Point> {
    let mut v = Vec::new();
    for k in 1..=n {
        v.push(Point::Within(k));
        if k < n {
            v.push(Point::After(k));
        }
    }
    v
}

/// Runs `fault` at every point (perception's clock `skew_ms` off), each case to its end whatever the
/// others did; panics listing the cases that failed. Returns how many cases ran.
fn sweep(exp: Exp, fault: Fault, skew_ms: i64) -> usize {
    let n = fault_free(&program(&experiment(exp.n))).len();
    let pts = points(n);
    let mut failed = Vec::new();
    for &p in &pts {
        match std::panic::catch_unwind(|| case(exp, fault, p, skew_ms)) {
            Ok(line) => eprintln!("{line}"),
            Err(e) => failed.push(
                e.downcast_ref::<String>()
                    .cloned()
                    .unwrap_or_else(|| format!("{fault:?} {p:?}: failed")),
            ),
        }
    }
    eprintln!(
        "fault_count exp{} {fault:?}, clock {skew_ms} ms off: {} cases, {} failed",
        exp.n,
        pts.len(),
        failed.len()
    );
    assert!(
        failed.is_empty(),
        "{} of {} cases failed:\n{}",
        failed.len(),
        pts.len(),
        failed.join("\n")
    );
    pts.len()
}

#[test]
fn ipc_faults_planner_killed_and_restarted_at_once() {
    assert!(sweep(EXP1, Fault::Kill(Victim::Planner, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_planner_killed_and_restarted_after_a_second() {
    assert!(
        sweep(
            EXP1,
            Fault::Kill(Victim::Planner, Duration::from_secs(1)),
            0
        ) > 0
    );
}

#[test]
fn ipc_faults_control_killed_and_restarted_at_once() {
    assert!(sweep(EXP1, Fault::Kill(Victim::Control, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_control_killed_and_restarted_after_a_second() {
    assert!(
        sweep(
            EXP1,
            Fault::Kill(Victim::Control, Duration::from_secs(1)),
            0
        ) > 0
    );
}

#[test]
fn ipc_faults_perception_killed_and_restarted_at_once() {
    assert!(sweep(EXP1, Fault::Kill(Victim::Perception, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_perception_killed_and_restarted_after_a_second() {
    assert!(
        sweep(
            EXP1,
            Fault::Kill(Victim::Perception, Duration::from_secs(1)),
            0
        ) > 0
    );
}

#[test]
fn ipc_faults_a_twin_planner_is_refused_at_every_point() {
    assert!(sweep(EXP1, Fault::Twin, 0) > 0);
}

/// Perception's clock 2 s behind and 2 s ahead of the planner's: the run alone, and the
/// planner killed and restarted within an action and after one.
#[test]
fn ipc_faults_skewed_clocks() {
    let mut failed = Vec::new();
    let mut n = 0;
    for skew_ms in [-2000, 2000] {
        let cases = [
            (Fault::None, Point::After(1)),
            (
                Fault::Kill(Victim::Planner, Duration::ZERO),
                Point::Within(3),
            ),
            (
                Fault::Kill(Victim::Planner, Duration::ZERO),
                Point::After(4),
            ),
        ];
        for (fault, p) in cases {
            n += 1;
            match std::panic::catch_unwind(|| case(EXP1, fault, p, skew_ms)) {
                Ok(line) => eprintln!("{line}"),
                Err(e) => failed.push(
                    e.downcast_ref::<String>()
                        .cloned()
                        .unwrap_or_else(|| format!("{fault:?} {p:?} {skew_ms}: failed")),
                ),
            }
        }
    }
    eprintln!(
        "fault_count skewed clocks: {n} cases, {} failed",
        failed.len()
    );
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

#[test]
fn ipc_faults_exp4_planner_killed_and_restarted_at_once() {
    assert!(sweep(EXP4, Fault::Kill(Victim::Planner, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_exp4_control_killed_and_restarted_at_once() {
    assert!(sweep(EXP4, Fault::Kill(Victim::Control, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_exp4_perception_killed_and_restarted_at_once() {
    assert!(sweep(EXP4, Fault::Kill(Victim::Perception, Duration::ZERO), 0) > 0);
}

#[test]
fn ipc_faults_exp4_planner_killed_and_restarted_after_a_second() {
    assert!(
        sweep(
            EXP4,
            Fault::Kill(Victim::Planner, Duration::from_secs(1)),
            0
        ) > 0
    );
}
