//! An observation stream to a plan: `spatula serve` on experiment 1, observations of table1
//! from the test process at about 50 Hz; the plan is kept while they agree with it and redone
//! once a moved knife is confirmed by a second observation, or by the first with `--confirm 1`.

use spatula_ipc::PlannerState;
use std::time::Duration;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

#[test]
fn ipc_stream_agreeing_observations_keep_the_plan_and_a_confirmed_move_replans() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("stream");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);

    // The plan of exp1 comes out at start, from the problem's own goal.
    let first = peer.plan_after(0, SECS(10));
    let texts = action_texts(&first);
    assert_eq!(texts.len(), 7, "exp1 has 7 actions: {texts:?}");
    assert_eq!(texts[0], "place(cup1, tray1)", "{texts:?}");
    assert_eq!(first.fingerprint, fp);
    let status = peer.status_where("the first status", SECS(5), |s| s.plan_id == first.plan_id);
    assert_eq!(status.fingerprint, fp);
    assert!(
        is(&status, spatula_ipc::PlannerState::Executing),
        "{}",
        peer.seen.summary()
    );
    assert!(status.last_planning_us > 0, "{}", peer.seen.summary());
    // One plan: the window's percentiles are its latency.
    assert_eq!(status.latency_plans, 1, "{}", peer.seen.summary());
    assert_eq!(
        (status.latency_p50_us, status.latency_p99_us),
        (status.last_latency_us, status.last_latency_us)
    );

    // Observations that agree with the world: counted, the plan kept, no new plan.
    let stream = |p: &mut Peer| {
        let seq = p.next_seq();
        p.send_obs(&table1(p.fp, seq, 0));
    };
    let early = peer.until_ticking(
        "observations counted and plans kept",
        SECS(10),
        Duration::from_millis(20),
        stream,
        |s| {
            s.status
                .filter(|st| st.observations >= 5 && st.plans_kept >= 3)
        },
    );
    let late = peer.until_ticking(
        "plans_kept to keep growing",
        SECS(10),
        Duration::from_millis(20),
        stream,
        |s| {
            s.status
                .filter(|st| st.observations >= early.observations + 10)
                .filter(|st| st.plans_kept >= early.plans_kept + 3)
        },
    );
    assert_eq!(late.replans, 0, "{}", peer.seen.summary());
    assert_eq!(late.rejected, 0, "{}", peer.seen.summary());
    assert_eq!(late.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert!(late.last_planning_us > 0, "{}", peer.seen.summary());
    assert_eq!(
        peer.seen.plans.len(),
        1,
        "agreeing observations made a new plan: {}",
        peer.seen.summary()
    );
    bus.assert_alive(serve);

    // The knife moved 10 cm: one observation alone is not believed...
    peer.pump(Duration::from_millis(100));
    let before = peer.seen.status.expect("a status");
    let seq = peer.next_seq();
    peer.send_obs(&table1(fp, seq, 10));
    peer.status_where("the first moved observation to be counted", SECS(5), |s| {
        s.observations > before.observations
    });
    peer.pump(Duration::from_millis(300));
    assert_eq!(
        peer.seen.plans.len(),
        1,
        "a single observation of the moved knife made a new plan (no confirmation awaited): {}",
        peer.seen.summary()
    );
    let s = peer.seen.status.expect("a status");
    assert_eq!(s.replans, before.replans, "{}", peer.seen.summary());

    // ...the second confirms it: a new plan.
    let seq2 = peer.next_seq();
    peer.send_obs(&table1(fp, seq2, 10));
    let second = peer.plan_after(first.plan_id, SECS(10));
    let s = peer.status_where("the status of the new plan", SECS(5), |s| {
        s.plan_id == second.plan_id
    });
    assert!(s.replans > before.replans, "{}", peer.seen.summary());
    assert_eq!(s.replans, 1, "{}", peer.seen.summary());
    assert_eq!(
        second.observation_seq, seq2,
        "the new plan should account for the confirming observation"
    );
    assert!(s.last_planning_us > 0, "{}", peer.seen.summary());
    // Two plans made (the kept ones do not count): the latency over the window.
    assert_eq!(s.latency_plans, 2, "{}", peer.seen.summary());
    assert!(
        0 < s.latency_p50_us && s.latency_p50_us <= s.latency_p99_us,
        "p50 {} p99 {}",
        s.latency_p50_us,
        s.latency_p99_us
    );
    assert!(
        (1..=1000).contains(&s.search_permille),
        "search {}‰",
        s.search_permille
    );
    assert!(
        s.latency_p99_us >= s.last_latency_us,
        "{}",
        peer.seen.summary()
    );
    assert!(
        second.n_actions > 0,
        "the cup is still held: {:?}",
        action_texts(&second)
    );
    // Placements on table1 are given in the robot frame through the observed table pose.
    let t = table_in_robot().translation;
    let on_table: Vec<_> = second
        .actions()
        .iter()
        .filter(|a| a.has_placement == 1 && a.support.as_str() == Ok("table1"))
        .collect();
    assert!(!on_table.is_empty(), "{:?}", action_texts(&second));
    for a in on_table {
        let [x1, x2, y1, y2] = a.rect.map(|v| v as f64 / 100.0);
        let want = [t[0] + (x1 + x2) / 2.0, t[1] + (y1 + y2) / 2.0, t[2]];
        let got = a.target_in_robot.translation;
        assert!(
            got.iter().zip(&want).all(|(g, w)| (g - w).abs() < 1e-9),
            "{}: target {got:?}, expected {want:?}",
            spatula_ipc::sim::action_text(a)
        );
    }

    // The moved knife is now what is expected: more of the same keeps the new plan.
    let kept = peer.until_ticking(
        "the new plan to be kept",
        SECS(10),
        Duration::from_millis(20),
        |p: &mut Peer| {
            let seq = p.next_seq();
            p.send_obs(&table1(p.fp, seq, 10));
        },
        |st| st.status.filter(|x| x.plans_kept >= s.plans_kept + 5),
    );
    assert_eq!(kept.replans, 1, "{}", peer.seen.summary());
    assert_eq!(kept.plan_id, second.plan_id, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

/// The same confirmed move, from a perception that gives poses in the table's frame and leaves
/// `support_in_robot` all zero ("unknown", which `Observation::validate` allows for frame 0).
#[test]
fn ipc_stream_replan_after_observations_without_a_support_pose_is_valid() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("streamzero");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    for _ in 0..2 {
        let seq = peer.next_seq();
        let mut o = table1(fp, seq, 10);
        o.support_in_robot = bytemuck_zeroed_pose();
        assert!(o.validate(fp).is_ok(), "the observation itself is valid");
        peer.send_obs(&o);
        peer.pump(Duration::from_millis(100));
    }
    // Peer::drain panics with the validation error if the planner publishes an invalid plan.
    let second = peer.plan_after(first.plan_id, SECS(10));
    assert!(second.validate(fp).is_ok());
    bus.assert_alive(serve);
}

fn bytemuck_zeroed_pose() -> spatula_ipc::Pose {
    spatula_ipc::Pose {
        translation: [0.0; 3],
        rotation: [0.0; 4],
    }
}

/// `spatula serve EXTRA` on exp1: after its first plan, one observation of the knife moved 10 cm.
/// Returns whether that one observation made a new plan, seen once the planner has counted it.
fn one_moved_observation_replans(tag: &str, extra: &[&str]) -> bool {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new(tag);
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, extra);
    let first = peer.plan_after(0, SECS(10));
    // The planner's inputs are open before its first plan goes out: this one observation
    // reaches it.
    let seq = peer.next_seq();
    peer.send_obs(&table1(fp, seq, 10));
    // (A status in state Planning counts it too, before the plan made from it is out.)
    let counted = peer.status_where("the moved observation to be counted", SECS(10), |s| {
        s.observations >= 1 && !is(s, PlannerState::Planning)
    });
    assert_eq!(counted.observations, 1, "{}", peer.seen.summary());
    // A plan made from it goes out before the status that counts it: take in what is left.
    peer.until("one more look", SECS(1), |_| Some(()));
    bus.assert_alive(serve);
    let replanned = peer.seen.plans.iter().any(|p| p.plan_id > first.plan_id);
    let s = peer.seen.status.expect("a status");
    assert_eq!(
        replanned,
        s.replans == 1,
        "plans and status disagree: {}",
        peer.seen.summary()
    );
    if replanned {
        let second = peer.plan_after(first.plan_id, SECS(1));
        assert_eq!(second.observation_seq, seq, "{}", peer.seen.summary());
    }
    replanned
}

#[test]
fn ipc_stream_confirm_1_replans_on_a_single_moved_observation() {
    assert!(
        one_moved_observation_replans("confirm1", &["--confirm", "1"]),
        "with --confirm 1, one moved observation is enough"
    );
}

#[test]
fn ipc_stream_by_default_a_single_moved_observation_does_not_replan() {
    assert!(
        !one_moved_observation_replans("confirm2", &[]),
        "by default (--confirm 2) one moved observation is not believed"
    );
}
