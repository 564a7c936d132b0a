//! The robot survives its own processes (issue 25): one planner per robot and prefix, a dead
//! control noticed within a second and the plan resumed by the next one, nothing left in
//! `/dev/shm` after every process ended cleanly.

use std::time::{Duration, Instant};

use spatula_ipc::{GoalRequest, PeerState, PlannerState};

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

#[test]
fn ipc_survival_a_twin_planner_is_refused_and_a_dead_ones_place_is_taken() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("twin");
    let mut peer = Peer::new(&bus, fp);
    let first = bus.serve(&files, &[]);
    let plan = peer.plan_after(0, SECS(10));
    let twin = bus.serve(&files, &[]);
    let status = bus.proc(twin).wait_exit(SECS(5));
    assert_eq!(
        status.and_then(|s| s.code()),
        Some(2),
        "{}",
        bus.proc(twin).log()
    );
    let pid = bus.proc(first).pid();
    let log = bus.proc(twin).log();
    assert!(
        log.contains(&format!("another planner (pid {pid})")),
        "the refusal names the other's pid:\n{log}"
    );
    bus.assert_alive(first);
    // A planner killed with SIGKILL holds nothing: the next one takes over at once.
    bus.proc(first).kill9();
    // A new peer: the next planner numbers its statuses from 1 again.
    drop(peer);
    let mut peer = Peer::new(&bus, fp);
    let next = bus.serve(&files, &[]);
    let taken = peer.until("a plan of the next planner", SECS(10), |s| {
        s.plans
            .iter()
            .find(|p| p.incarnation != plan.incarnation)
            .copied()
    });
    bus.assert_alive(next);
    assert_eq!(taken.plan_id, 1);
}

/// The actions control's log says it completed (`[control] done   X`).
fn done_actions(log: &str) -> Vec<String> {
    log.lines()
        .filter_map(|l| l.strip_prefix("[control] done   "))
        .map(str::to_string)
        .collect()
}

#[test]
fn ipc_survival_a_dead_control_is_noticed_within_a_second_and_the_next_resumes() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("deadctl");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &["--tick-ms", "100"]);
    let _perception = bus.sim("perception", &files, &["--rate", "20"]);
    let control = bus.sim("control", &files, &["--tick-ms", "100"]);
    peer.status_where("control seen, executing", SECS(10), |s| {
        s.control() == PeerState::Alive && is(s, PlannerState::Executing)
    });
    // Mid-action: the first action has started and lasts 5 ticks (500 ms).
    assert!(
        bus.proc(control).wait_log("[control] start", SECS(10)),
        "{}",
        bus.logs()
    );
    std::thread::sleep(Duration::from_millis(100));
    let t0 = Instant::now();
    bus.proc(control).kill9();
    let gone = peer.status_where("control gone", SECS(5), |s| {
        s.control() == PeerState::Gone && !is(s, PlannerState::Executing)
    });
    let noticed = t0.elapsed();
    eprintln!("dead control noticed after {} ms", noticed.as_millis());
    assert!(noticed < SECS(1), "noticed after {noticed:?}");
    assert!(
        gone.last_reason
            .as_str()
            .unwrap_or("")
            .contains("control is gone"),
        "{}",
        peer.seen.summary()
    );
    // Goals still change while control is away: a new goal is planned for at once.
    let plans = peer.seen.plans.len();
    peer.send_goal(&GoalRequest::add(fp, 77, name("on"), &[name("cup1"), name("table1")]).unwrap());
    peer.until("a plan for the new goal", SECS(10), |s| {
        (s.plans.len() > plans).then_some(())
    });
    // The next control resumes, and the table is set.
    let again = bus.sim("control", &files, &["--tick-ms", "20"]);
    let done = peer.status_where("done", SECS(30), |s| is(s, PlannerState::Done));
    assert_eq!(done.control(), PeerState::Alive);
    bus.assert_alive(serve);
    let mut all = done_actions(&bus.proc(control).log());
    all.extend(done_actions(&bus.proc(again).log()));
    let mut sorted = all.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), all.len(), "an action done twice: {all:?}");
}

#[test]
fn ipc_survival_a_clean_exit_of_every_process_leaves_nothing_in_dev_shm() {
    let files = exp1();
    let mut bus = Bus::new("cleanexit");
    let serve = bus.serve(&files, &[]);
    let perception = bus.sim("perception", &files, &["--rate", "20"]);
    let control = bus.sim("control", &files, &[]);
    assert!(
        bus.proc(control).wait_log("[control] done", SECS(10)),
        "{}",
        bus.logs()
    );
    for i in [control, perception, serve] {
        let (status, forced) = bus.proc(i).terminate();
        assert!(
            !forced && status.is_some_and(|s| s.success()),
            "{}",
            bus.logs()
        );
    }
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&bus.prefix))
        .collect();
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
}
