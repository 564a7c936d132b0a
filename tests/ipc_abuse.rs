//! `spatula serve` driven by a badly behaved peer (issue 10): feedback about plans it never
//! issued, times from far in the future, and floods of goals. Each is refused and counted with
//! its reason, changes nothing it should not, and nothing is lost unseen.

use std::time::Duration;

use spatula_ipc::limits::{MAX_FUTURE_NS, MAX_GOALS};
use spatula_ipc::services::{node, Transport};
use spatula_ipc::{ActionFeedback, FeedbackKind, GoalRequest, Outbox, PlannerStatus};

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// A feedback port of the test's own (the [`Peer`] has none: it plays perception and client).
struct Control {
    feedback: Outbox<ActionFeedback>,
    /// The incarnation of the planner its feedback is for (see [`Control::follow`]).
    incarnation: std::cell::Cell<u64>,
    /// The sequence number of the last feedback sent.
    seq: std::cell::Cell<u64>,
    _node: iceoryx2::node::Node<Transport>,
}

impl Control {
    fn new(bus: &Bus) -> Control {
        let n = node("test_control", &bus.config).expect("control node");
        Control {
            feedback: Outbox::open(&n, &bus.robot).expect("feedback outbox"),
            incarnation: std::cell::Cell::new(0),
            seq: std::cell::Cell::new(0),
            _node: n,
        }
    }

    /// Its feedback is for the planner that made `plan` from now on.
    fn follow(&self, plan: &spatula_ipc::PlanMessage) {
        self.incarnation.set(plan.incarnation);
    }

    fn send(&self, fp: u64, plan_id: u64, action: u32, kind: FeedbackKind, stamp_ns: u64) {
        let inc = self.incarnation.get();
        self.seq.set(self.seq.get() + 1);
        let f = ActionFeedback::new(fp, inc, plan_id, action, kind, 0, stamp_ns)
            .with_seq(self.seq.get());
        self.feedback.send(&f).expect("send feedback");
    }
}

/// Waits until `n` messages are refused; checks the count is exactly `n` and the reason has
/// each of `words`.
fn refused(peer: &mut Peer, n: u64, what: &str, words: &[&str]) -> PlannerStatus {
    let s = peer.status_where(&format!("{what} to be refused"), SECS(10), |s| {
        s.rejected >= n
    });
    let reason = s.last_reason.as_str().expect("UTF-8").to_string();
    assert_eq!(s.rejected, n, "{what}: reason {reason:?}");
    for w in words {
        assert!(
            reason.contains(w),
            "{what}: {reason:?} should mention {w:?}"
        );
    }
    s
}

#[test]
fn ipc_abuse_feedback_about_plans_never_issued_is_refused() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("abfb");
    let mut peer = Peer::new(&bus, fp);
    let control = Control::new(&bus);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    control.follow(&first);
    peer.observe_until_counted();
    let mut n = 0;
    for plan_id in [0, 999] {
        for kind in [FeedbackKind::Failed, FeedbackKind::Succeeded] {
            control.send(fp, plan_id, 0, kind, now_ns());
            n += 1;
            refused(
                &mut peer,
                n,
                &format!("feedback {kind:?} for plan {plan_id}"),
                &[&format!("plan {plan_id}"), "not issued"],
            );
        }
    }
    // An action the current plan does not have.
    control.send(fp, first.plan_id, 63, FeedbackKind::Failed, now_ns());
    n += 1;
    refused(&mut peer, n, "feedback for action 63", &["action 63"]);
    let s = peer.observe_until_counted();
    assert_eq!(s.replans, 0, "{}", peer.seen.summary());
    assert_eq!(s.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert_eq!(peer.seen.plans.len(), 1, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_abuse_a_time_from_the_future_is_refused_and_orders_nothing() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("abts");
    let mut peer = Peer::new(&bus, fp);
    let control = Control::new(&bus);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    control.follow(&first);
    let s0 = peer.observe_until_counted();
    // Action 0 starts, and "succeeds" at the end of time.
    control.send(fp, first.plan_id, 0, FeedbackKind::Started, now_ns());
    control.send(fp, first.plan_id, 0, FeedbackKind::Succeeded, u64::MAX);
    refused(&mut peer, 1, "a stamp at u64::MAX", &["stamp_ns", "future"]);
    // Just past the window is refused as well; an observation from the future too.
    control.send(
        fp,
        first.plan_id,
        0,
        FeedbackKind::Succeeded,
        now_ns() + MAX_FUTURE_NS + 5_000_000_000,
    );
    refused(
        &mut peer,
        2,
        "a stamp past the window",
        &["stamp_ns", "future"],
    );
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.capture_ns = u64::MAX;
    peer.send_obs(&o);
    refused(
        &mut peer,
        3,
        "an observation captured at u64::MAX",
        &["capture_ns", "future"],
    );
    // The action then really ends; later observations still count, and a confirmed move of
    // the knife replans.
    control.send(fp, first.plan_id, 0, FeedbackKind::Succeeded, now_ns());
    peer.observe_until_counted();
    let before = peer.seen.status.map_or(0, |s| s.plans_kept);
    assert!(before > s0.plans_kept, "{}", peer.seen.summary());
    let moved = peer.until_ticking(
        "a replan after the knife moved",
        SECS(10),
        Duration::from_millis(50),
        |p: &mut Peer| {
            let seq = p.next_seq();
            p.send_obs(&table1(p.fp, seq, 10));
        },
        |s| s.plans.iter().find(|p| p.plan_id > first.plan_id).copied(),
    );
    assert!(moved.plan_id > first.plan_id);
    let s = peer.status_where("the new plan's status", SECS(5), |s| {
        s.plan_id == moved.plan_id
    });
    assert_eq!(s.rejected, 3, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_abuse_goals_are_bounded_counted_and_idempotent() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("abgo");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    peer.observe_until_counted();
    // The problem's own goal 0 again, and once more under it: nothing to redo.
    let cup = || GoalRequest::add(fp, 0, name("on"), &[name("cup1"), name("table1")]).unwrap();
    peer.send_goal(&cup());
    peer.send_goal(&cup());
    peer.pump(Duration::from_millis(500));
    let s = peer.observe_until_counted();
    assert_eq!(
        s.replans,
        0,
        "an identical goal replanned: {}",
        peer.seen.summary()
    );
    assert_eq!(s.plan_id, first.plan_id);
    // A burst of distinct goals past the maximum: the world has one goal, so MAX_GOALS - 1 are
    // taken and the rest refused, every one accounted for.
    let burst = MAX_GOALS as u64 + 8;
    for id in 1..=burst {
        let g = GoalRequest::add(fp, id, name("on"), &[name("cup1"), name("table1")]).unwrap();
        peer.send_goal(&g);
    }
    let over = burst - (MAX_GOALS as u64 - 1);
    let s = refused(
        &mut peer,
        over,
        "goals past the maximum",
        &["goal", "maximum"],
    );
    assert!(
        s.last_reason
            .as_str()
            .unwrap()
            .contains(&MAX_GOALS.to_string()),
        "{:?}",
        s.last_reason.as_str()
    );
    peer.pump(Duration::from_millis(500));
    let s = peer.observe_until_counted();
    assert_eq!(s.rejected, over, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_abuse_positions_outside_the_space_bound_are_refused_readably() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("absp");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    peer.observe_until_counted();
    // The knife 9e13 m away: a finite number of centimetres, far outside `space 1000`.
    let far = |seq: u64, x: f64| {
        let mut o = spatula_ipc::Observation::new(fp, seq, now_ns(), name("table1"));
        o.support_in_robot = table_in_robot();
        o.push(object_at("fork1", "fork", FORK_RECT)).unwrap();
        let mut knife = object_at("knife1", "knife", KNIFE_RECT);
        knife.pose.translation[0] = x;
        o.push(knife).unwrap();
        o
    };
    let o = far(peer.next_seq(), 9e13);
    peer.send_obs(&o);
    refused(
        &mut peer,
        1,
        "a knife 9e13 m away",
        &["knife1", "outside", "space", "1000"],
    );
    // Beyond what the domain's integers hold: the number is printed readably, not in 300 digits.
    let o = far(peer.next_seq(), 1e300);
    peer.send_obs(&o);
    let s = refused(
        &mut peer,
        2,
        "a knife 1e300 m away",
        &["does not fit", "e302"],
    );
    let reason = s.last_reason.as_str().unwrap();
    assert!(reason.len() < 120, "{reason:?}");
    // The plan stands: nothing sane was seen to differ.
    let s = peer.observe_until_counted();
    assert_eq!(s.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert_eq!(s.replans, 0, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_abuse_feedback_for_an_action_done_already_is_refused() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("abdn");
    let mut peer = Peer::new(&bus, fp);
    let control = Control::new(&bus);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    control.follow(&first);
    peer.observe_until_counted();
    control.send(fp, first.plan_id, 0, FeedbackKind::Started, now_ns());
    control.send(fp, first.plan_id, 0, FeedbackKind::Succeeded, now_ns());
    let s = peer.status_where("action 0 done", SECS(10), |s| s.next_action == 1);
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    // Control reports it again, or starts it again: both refused.
    control.send(fp, first.plan_id, 0, FeedbackKind::Succeeded, now_ns());
    refused(
        &mut peer,
        1,
        "a second end of action 0",
        &["action 0", "done already"],
    );
    control.send(fp, first.plan_id, 0, FeedbackKind::Started, now_ns());
    refused(
        &mut peer,
        2,
        "a second start of action 0",
        &["action 0", "done already"],
    );
    let s = peer.observe_until_counted();
    assert_eq!(s.next_action, 1, "{}", peer.seen.summary());
    assert_eq!(s.replans, 0, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}

#[test]
fn ipc_abuse_feedback_meant_for_another_planner_is_refused() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("abin");
    let mut peer = Peer::new(&bus, fp);
    let control = Control::new(&bus);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    assert_ne!(first.incarnation, 0);
    peer.observe_until_counted();
    // Plan 1 of an earlier planner process: same id, another incarnation.
    let mut old = first;
    old.incarnation = first.incarnation ^ 1;
    control.follow(&old);
    control.send(fp, first.plan_id, 0, FeedbackKind::Failed, now_ns());
    refused(
        &mut peer,
        1,
        "feedback for another planner's plan 1",
        &["another planner", "incarnation"],
    );
    let s = peer.observe_until_counted();
    assert_eq!(s.replans, 0, "{}", peer.seen.summary());
    // The same feedback for this planner's plan counts.
    control.follow(&first);
    control.send(fp, first.plan_id, 0, FeedbackKind::Failed, now_ns());
    let replanned = peer.plan_after(first.plan_id, SECS(10));
    assert_eq!(replanned.incarnation, first.incarnation);
    bus.assert_alive(serve);
}
