//! The three robot processes together: an action that fails makes the planner replan and the
//! table still gets set; and `spatula demo` end to end.

use std::time::Duration;

use spatula_ipc::PlannerState;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

#[test]
fn ipc_failure_of_an_action_triggers_a_replan_and_the_table_is_set() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("failure");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    bus.sim("perception", &files, &["--rate", "20"]);
    // Control starts once the planner has taken in an observation, i.e. once its I/O thread
    // listens (see the test of early feedback below).
    peer.status_where("an observation from perception", SECS(10), |s| {
        s.observations >= 1
    });
    let control = bus.sim(
        "control",
        &files,
        &["--fail", "pick(knife1, table1)", "--tick-ms", "5"],
    );
    let done = peer.status_where("Done with a replan", SECS(30), |s| {
        is(s, PlannerState::Done) && s.replans >= 1
    });
    assert!(done.plan_id > first.plan_id, "{}", peer.seen.summary());
    assert_eq!(done.rejected, 0, "{}", peer.seen.summary());
    assert!(
        done.last_reason
            .as_str()
            .unwrap_or("")
            .contains("pick(knife1, table1) failed"),
        "{}",
        peer.seen.summary()
    );
    // The plan after the failure starts again with the knife.
    let after = peer
        .seen
        .plans
        .iter()
        .find(|p| p.plan_id > first.plan_id)
        .copied()
        .expect("a second plan");
    assert_eq!(
        action_texts(&after).first().map(String::as_str),
        Some("pick(knife1, table1)"),
        "{:?}",
        action_texts(&after)
    );
    bus.assert_alive(serve);
    // The planner is Done once the last feedback arrived; control's line saying so may still be
    // on its way through the pipe.
    let finished = bus
        .proc(control)
        .wait_log("done    place(cup1, table1)", SECS(10));
    let log = bus.proc(control).log();
    assert!(
        log.contains("FAILED pick(knife1, table1)"),
        "control's output:\n{log}"
    );
    assert_eq!(
        log.matches("FAILED").count(),
        1,
        "the action fails once:\n{log}"
    );
    assert!(finished, "control's output:\n{log}");
}

/// Control's first feedback, sent as soon as the first plan is out, must reach the planner.
/// Three planners in turn, each answered at once, as a quick control would.
#[test]
fn ipc_failure_feedback_sent_right_after_the_first_plan_is_not_lost() {
    use spatula_ipc::{ActionFeedback, FeedbackKind, Outbox};
    let files = exp1();
    let fp = fingerprint_of(&files);
    for round in 0..3 {
        let mut bus = Bus::new("earlyfb");
        let mut peer = Peer::new(&bus, fp);
        let n = spatula_ipc::services::node("test_control", &bus.config).expect("node");
        let feedback = Outbox::<ActionFeedback>::open(&n, &bus.robot).expect("feedback outbox");
        let serve = bus.serve(&files, &[]);
        let first = peer.plan_after(0, SECS(10));
        for (seq, kind) in [(1, FeedbackKind::Started), (2, FeedbackKind::Succeeded)] {
            let fb =
                ActionFeedback::new(fp, first.incarnation, first.plan_id, 0, kind, 0, now_ns())
                    .with_seq(seq);
            feedback.send(&fb).expect("send feedback");
        }
        assert!(
            bus.proc(serve)
                .wait_log("done: place(cup1, tray1)", SECS(3)),
            "round {round}: the planner lost the feedback on plan {}'s first action:\n{}",
            first.plan_id,
            bus.logs()
        );
    }
}

/// Runs `spatula demo ARGS...` and returns its output; fails after 30 s.
fn demo(args: &[&str]) -> String {
    let mut bus = Bus::new("demo");
    let mut all = vec!["demo".to_string()];
    all.extend(args.iter().map(|s| s.to_string()));
    all.extend(["--timeout-ms".to_string(), "25000".to_string()]);
    let d = bus.spatula("demo", &all);
    let status = bus.proc(d).wait_exit(SECS(30));
    bus.proc(d).wait_output(SECS(5));
    let log = bus.proc(d).log();
    let status = status.unwrap_or_else(|| panic!("demo {args:?} still running after 30 s:\n{log}"));
    assert!(status.success(), "demo {args:?}: {status}\n{log}");
    log
}

#[test]
fn ipc_failure_demo_sets_the_table() {
    let log = demo(&[]);
    assert!(log.contains("[demo] the table is set"), "{log}");
    // The planner's lines carry the latency over the plans made (one at least by then).
    assert!(log.contains("; latency p50 "), "{log}");
    assert!(
        log.contains("[control] done    place(cup1, table1)"),
        "{log}"
    );
}

#[test]
fn ipc_failure_demo_with_a_failure_sets_the_table() {
    let log = demo(&["--fail", "pick(knife1, table1)"]);
    assert!(
        log.contains("[control] FAILED pick(knife1, table1)"),
        "{log}"
    );
    assert!(log.contains("[demo] the table is set"), "{log}");
}

#[test]
fn ipc_failure_demo_exp4_sets_the_table() {
    let log = demo(&["--experiment", "exp4"]);
    assert!(log.contains("[demo] the table is set"), "{log}");
}
