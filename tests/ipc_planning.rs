//! `spatula serve`'s planning runs under pressure (issue 10, item 3): a burst of inputs is
//! applied whole and planned once; a run is published as `Planning` while it lasts, cancelled by
//! a newer input that makes it moot or by SIGTERM, and a run that times out is logged and
//! counted.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use spatula_ipc::{GoalRequest, PlannerState};

use crate::ipc_util::*;
use crate::util;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// `boxes` boxes to carry one at a time from `left` to `right` with one arm, within a horizon
/// one time unit too short: infeasible, and the search takes a long while to prove it (well
/// over a minute for 10 boxes in a debug build).
fn hard_problem(test: &str, boxes: usize) -> Vec<PathBuf> {
    let mut s = format!(
        "horizon {}\nresource arm = 1\nresource located(?obj) = 1\n\
         concept shelf support unbounded\nconcept box\n",
        10 * boxes - 1
    );
    s += util::PICK_PLACE;
    s += "object left : shelf\nobject right : shelf\n";
    for i in 0..boxes {
        s += &format!(
            "object box{i} : box\n\
             fluent at{i}: on(box{i}, left) [[0,0],[1,inf)] uses located(box{i}) 1\n\
             goal g{i}: on(box{i}, right)\n"
        );
    }
    vec![util::write_spl(test, "boxes.spl", &s)]
}

/// Waits for a status in state `Planning` whose run has lasted at least `at_least_us`.
fn planning(peer: &mut Peer, at_least_us: u64) -> spatula_ipc::PlannerStatus {
    peer.status_where(
        &format!("a Planning status after {at_least_us} µs of planning"),
        SECS(20),
        |s| is(s, PlannerState::Planning) && s.last_planning_us >= at_least_us,
    )
}

#[test]
fn ipc_planning_a_burst_of_goals_is_planned_once() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("plbu");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    let before = peer.observe_until_counted();
    // 16 new goals at once (each a distinct id, all achieved by the same actions).
    for id in 1..=16 {
        let g = GoalRequest::add(fp, id, name("on"), &[name("cup1"), name("table1")]).unwrap();
        peer.send_goal(&g);
    }
    peer.plan_after(first.plan_id, SECS(10));
    peer.pump(Duration::from_millis(500));
    let s = peer.observe_until_counted();
    // One plan for the burst; a second (or third) only if the sender was descheduled for longer
    // than a whole planning run in the middle of its burst. Before coalescing: 16.
    let replans = s.replans - before.replans;
    assert!(
        (1..=3).contains(&replans),
        "16 goals sent together gave {replans} plans: {}",
        peer.seen.summary()
    );
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_planning_sigterm_cancels_a_long_run() {
    let files = hard_problem("ipc_planning_sigterm", 10);
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("plst");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &["--timeout-ms", "600000"]);
    // The run is published while it lasts, and how long it has taken so far.
    let s1 = planning(&mut peer, 0);
    let s2 = planning(&mut peer, s1.last_planning_us + 1);
    assert!(s2.seq > s1.seq);
    assert!(peer.seen.plans.is_empty(), "{}", peer.seen.summary());
    let asked = Instant::now();
    let (status, killed) = bus.proc(serve).terminate();
    let took = asked.elapsed();
    eprintln!("serve ended {took:?} after SIGTERM, in the middle of a planning run");
    assert!(
        !killed,
        "serve did not end on SIGTERM while planning:\n{}",
        bus.logs()
    );
    assert!(status.is_some_and(|s| s.success()), "{status:?}");
    bus.proc(serve).wait_output(SECS(5));
    let log = bus.proc(serve).log();
    assert!(log.contains("cancelled"), "{log}");
}

#[test]
fn ipc_planning_a_newer_input_cancels_a_moot_run() {
    let files = hard_problem("ipc_planning_moot", 10);
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("plmo");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &["--timeout-ms", "600000"]);
    planning(&mut peer, 0);
    // Withdrawing every goal makes the run moot: the planner drops it and plans from the
    // goals as they are now (nothing to do).
    for id in 0..10 {
        peer.send_goal(&GoalRequest::withdraw(fp, id));
    }
    let p = peer.plan_after(0, SECS(20));
    assert_eq!(p.n_actions, 0, "{}", peer.seen.summary());
    let s = peer.status_where("Done", SECS(10), |s| is(s, PlannerState::Done));
    assert_eq!(s.plan_id, p.plan_id);
    assert_eq!(peer.seen.plans.len(), 1, "{}", peer.seen.summary());
    let log = bus.proc(serve).log();
    assert!(log.contains("cancelled"), "{log}");
    bus.assert_alive(serve);
}

#[test]
fn ipc_planning_a_time_out_is_logged_and_counted() {
    let files = hard_problem("ipc_planning_timeout", 10);
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("plto");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &["--timeout-ms", "200"]);
    let s = peer.status_where("Infeasible after the time-out", SECS(20), |s| {
        is(s, PlannerState::Infeasible)
    });
    let reason = s.last_reason.as_str().unwrap().to_string();
    assert!(reason.contains("1 time-out"), "{reason}");
    assert!(
        bus.proc(serve).wait_log("planning stopped after", SECS(10)),
        "{}",
        bus.logs()
    );
    bus.assert_alive(serve);
}

#[test]
fn ipc_planning_no_goals_but_a_broken_layout_is_repaired() {
    // The scaling family has no goal; its shelf breaks the layout knowledge, and `spatula plan`
    // repairs it: every object re-placed, one of them via the tray.
    let n = 3;
    let text = crate::scaling::scaling_family::problem(n, 1);
    let files = vec![util::write_spl("ipc_planning_repair", "family.spl", &text)];
    let (run, offline) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let offline = util::actions(&offline);
    assert_eq!(offline.len(), 2 * n + 2);
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("plre");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let p = peer.plan_after(0, SECS(10));
    let texts = action_texts(&p);
    let expected: Vec<String> = offline.iter().map(util::Act::text).collect();
    assert_eq!(texts, expected, "serve plans what `plan` plans");
    let s = peer.status_where("the repair under way", SECS(10), |s| s.plan_id == p.plan_id);
    assert!(is(&s, PlannerState::Executing), "{}", peer.seen.summary());
    bus.assert_alive(serve);
}
