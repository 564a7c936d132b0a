//! A control process that dies and comes back (issue 10, item 9): it resumes the latched plan
//! at the first action not yet done, instead of from action 0, and the planner refuses
//! feedback for an action already done.

use std::time::Duration;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// The `start` lines of control's log, as action texts.
fn started(log: &str) -> Vec<String> {
    log.lines()
        .filter_map(|l| l.split("[control] start   ").nth(1))
        .map(str::to_string)
        .collect()
}

#[test]
fn ipc_resume_restarted_control_resumes_at_the_first_action_not_done() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("rsct");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let plan = peer.plan_after(0, SECS(10));
    let texts = action_texts(&plan);
    let control = bus.sim("control", &files, &["--tick-ms", "20"]);
    // Two actions done, then control dies (mid-way through the third, or between).
    let done_two = bus
        .proc(control)
        .wait_log(&format!("[control] done    {}", texts[1]), SECS(20));
    assert!(done_two, "{}", bus.logs());
    bus.proc(control).kill9();
    let before = started(&bus.proc(control).log()).len();
    assert!(before >= 2, "{}", bus.logs());
    let again = bus.sim("control", &files, &["--tick-ms", "20"]);
    assert!(
        bus.proc(again).wait_log("[control] start", SECS(10)),
        "{}",
        bus.logs()
    );
    let first = started(&bus.proc(again).log())[0].clone();
    assert_ne!(first, texts[0], "restarted from action 0:\n{}", bus.logs());
    assert!(
        texts[2..].contains(&first),
        "restarted at {first}, not at an action left to do of {texts:?}"
    );
    let s = peer.status_where("Done", SECS(30), |s| is(s, spatula_ipc::PlannerState::Done));
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    assert_eq!(s.plan_id, plan.plan_id, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_resume_control_takes_the_plans_of_a_restarted_planner() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("rsnp");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let old = peer.plan_after(0, SECS(10));
    let control = bus.sim("control", &files, &["--tick-ms", "200"]);
    assert!(
        bus.proc(control).wait_log("[control] start", SECS(10)),
        "{}",
        bus.logs()
    );
    // The planner crashes and comes back: its plan ids start again at 1.
    bus.proc(serve).kill9();
    // (A fresh peer: the new planner's status sequence starts again too.)
    drop(peer);
    let mut peer = Peer::new(&bus, fp);
    let again = bus.serve(&files, &[]);
    let new = peer.until("the new planner's plan", SECS(10), |s| {
        s.plans
            .iter()
            .find(|p| p.incarnation != old.incarnation)
            .copied()
    });
    assert_eq!(new.plan_id, old.plan_id, "both planners' first plan");
    let received = format!("[control] plan {} received", new.plan_id);
    peer.until_ticking(
        "control to take the new planner's plan",
        SECS(10),
        Duration::from_millis(50),
        |_| {},
        |_| (bus.proc(control).log().matches(&received).count() >= 2).then_some(()),
    );
    bus.assert_alive(again);
    bus.assert_alive(control);
}
