//! Processes that die and come back: a perception process SIGKILLed and restarted while the
//! planner runs on; a planner started over the stale resources of a SIGKILLed one; a restarted
//! planner that resumes from the world as perception last saw it (issue 10, item 8).

use std::time::Duration;

use spatula_ipc::GoalRequest;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

#[test]
fn ipc_restart_perception_killed_and_restarted() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("restartperc");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    let perception = bus.sim("perception", &files, &["--rate", "20"]);
    let s = peer.status_where("observations from perception", SECS(10), |s| {
        s.observations >= 5
    });
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    assert!(s.plans_kept >= 1, "{}", peer.seen.summary());

    // A crash: no chance to leave the bus cleanly.
    bus.proc(perception).kill9();
    bus.assert_alive(serve);
    // The planner's status keeps coming: a request that changes nothing (withdrawing a goal
    // nobody added) wakes it, and its status says the observations stopped.
    peer.pump(Duration::from_millis(200));
    let frozen = peer.seen.status.expect("a status").observations;
    let statuses = peer.seen.statuses;
    peer.send_goal(&GoalRequest::withdraw(fp, 999));
    let woken = peer.until("a status after the goal request", SECS(5), |seen| {
        (seen.statuses > statuses).then_some(seen.status.expect("a status"))
    });
    peer.pump(Duration::from_millis(300));
    let later = peer.seen.status.expect("a status");
    assert_eq!(
        later.observations, frozen,
        "observations still came after perception was killed"
    );
    assert_eq!(woken.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert_eq!(woken.replans, 0, "{}", peer.seen.summary());
    bus.assert_alive(serve);

    // A new perception process on the same prefix is heard again.
    let again = bus.sim("perception", &files, &["--rate", "20"]);
    let s = peer.status_where("observations from the new perception", SECS(10), |s| {
        s.observations >= frozen + 5
    });
    bus.assert_alive(again);
    bus.assert_alive(serve);
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    assert_eq!(s.replans, 0, "{}", peer.seen.summary());
    assert_eq!(s.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert!(s.plans_kept > woken.plans_kept, "{}", peer.seen.summary());
    let log = bus.proc(again).log();
    assert!(
        !log.contains("error"),
        "the new perception reported an error:\n{log}"
    );
}

#[test]
fn ipc_restart_serve_over_the_stale_resources_of_a_killed_serve() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("restartserve");
    // The peer's node lives throughout, so that it is the new planner (not a node of ours
    // created after the crash) that meets the dead nodes.
    let mut peer = Peer::new(&bus, fp);
    let old = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    assert_eq!(action_texts(&first)[0], "place(cup1, tray1)");
    peer.observe_until_counted();
    bus.proc(old).kill9();

    // Its sequence numbers start again: forget what the old one said.
    peer.seen = Seen::default();
    let new = bus.serve(&files, &[]);
    assert!(
        bus.proc(new).wait_log("cleaned 1 dead node(s)", SECS(10)),
        "the new planner should clean the node of the killed one at start:\n{}",
        bus.logs()
    );
    let plan = peer.plan_after(0, SECS(10));
    let texts = action_texts(&plan);
    assert_eq!(texts.len(), 7, "{texts:?}");
    assert_eq!(texts[0], "place(cup1, tray1)", "{texts:?}");
    bus.assert_alive(new);

    // It hears observations and goals, and plans from them.
    let s = peer.observe_until_counted();
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    peer.send_goal(&GoalRequest::withdraw(fp, 0));
    let g = GoalRequest::add(fp, 100, name("on"), &[name("cup1"), name("table1")]).unwrap();
    peer.send_goal(&g);
    let replanned = peer.until("the plan for goal 100", SECS(10), |seen| {
        seen.plans
            .iter()
            .find(|p| p.plan_id > plan.plan_id && p.n_actions == 7)
            .copied()
    });
    assert_eq!(action_texts(&replanned)[0], "place(cup1, tray1)");
    let s = peer.status_where("the status of the new plan", SECS(5), |s| {
        s.plan_id == replanned.plan_id
    });
    // One replan for both goal requests, or two if they arrived apart.
    assert!((1..=2).contains(&s.replans), "{}", peer.seen.summary());
    bus.assert_alive(new);
}

#[test]
fn ipc_restart_serve_resumes_from_what_sim_perception_published_before() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("resumesim");
    let mut peer = Peer::new(&bus, fp);
    let old = bus.serve(&files, &[]);
    peer.plan_after(0, SECS(10));
    // One round at once, the next one 10 s later: the planner's restart falls in between.
    let perception = bus.sim("perception", &files, &["--rate", "0.1"]);
    peer.status_where("perception's first round", SECS(10), |s| {
        s.observations >= 1
    });
    bus.proc(old).kill9();
    peer.seen = Seen::default();
    let new = bus.serve(&files, &[]);
    let plan = peer.plan_after(0, SECS(10));
    assert!(
        plan.observation_seq >= 1,
        "the new planner's first plan should be made from perception's last round:\n{}",
        bus.logs()
    );
    assert!(
        bus.proc(new)
            .log()
            .contains("observation(s) perception published before this planner started"),
        "{}",
        bus.logs()
    );
    bus.assert_alive(new);
    bus.assert_alive(perception);
}

#[test]
fn ipc_restart_serve_resumes_from_the_latest_observation_without_perception_sending_again() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("resumeobs");
    // The peer plays perception: it publishes, and hands its history to whoever joins.
    let mut peer = Peer::new(&bus, fp);
    let old = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    // The knife was moved 10 cm: seen twice (apart: a burst counts once), the planner believes
    // it and replans.
    for n in 1..=2 {
        let seq = peer.next_seq();
        peer.send_obs(&table1(fp, seq, 10));
        peer.status_where("the moved knife to be counted", SECS(5), |s| {
            s.observations >= n
        });
    }
    let moved = peer.plan_after(first.plan_id, SECS(10));
    let last = peer.observations_sent();
    assert_eq!(moved.observation_seq, last, "{}", peer.seen.summary());
    assert_ne!(
        action_texts(&moved),
        action_texts(&first),
        "the moved knife should change the plan"
    );

    bus.proc(old).kill9();
    peer.seen = Seen::default();
    let new = bus.serve(&files, &[]);
    let plan = peer.plan_after(0, SECS(10));
    assert_eq!(
        peer.observations_sent(),
        last,
        "perception published nothing since"
    );
    assert_eq!(
        plan.observation_seq,
        last,
        "the new planner's first plan should be made from perception's latest observation; \
         it was made from #{} ({:?})",
        plan.observation_seq,
        action_texts(&plan)
    );
    assert_eq!(
        action_texts(&plan),
        action_texts(&moved),
        "the same world, the same plan"
    );
    let s = peer.status_where("the status of the first plan", SECS(5), |s| {
        s.plan_id == plan.plan_id
    });
    assert_eq!((s.replans, s.rejected), (0, 0), "{}", peer.seen.summary());
    assert_eq!(s.observations, 2, "both observations of the history");
    let log = bus.proc(new).log();
    assert!(
        log.contains("resuming from 2 observation(s)"),
        "the new planner should say what it resumed from:\n{log}"
    );
    bus.assert_alive(new);
}
