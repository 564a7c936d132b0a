//! Messages lost in transport (issue 10, item 5): a publisher faster than the planner's
//! subscriber buffer loses messages before the planner reads them (the buffer overwrites its
//! oldest). The planner counts them from the gaps in each publisher's sequence numbers and
//! reports them in the status, so that every message sent is accounted for: dropped + taken in
//! + refused = sent.

use std::time::Duration;

use spatula_ipc::{GoalRequest, PlannerStatus, Topic};

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// Every observation the planner has accounted for: taken in, refused, or lost in transport.
fn accounted(s: &PlannerStatus) -> u64 {
    s.observations + s.rejected + s.dropped
}

#[test]
fn ipc_drops_a_flood_faster_than_the_buffer_is_counted_and_adds_up_to_what_was_sent() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("drops");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    // The planner's subscriber exists once the first plan is out: from then on every
    // observation sent reaches its buffer, or is counted as lost.
    peer.plan_after(0, SECS(10));
    peer.observe_until_counted();
    let sent = peer.observations_sent();
    let s = peer.status_where("the first observations accounted for", SECS(10), |s| {
        accounted(s) >= sent
    });
    assert_eq!(
        (accounted(&s), s.dropped, s.out_of_order),
        (sent, 0, 0),
        "{}",
        peer.seen.summary()
    );

    // A burst published faster than the planner reads: the listeners are woken only at its end,
    // so the planner's buffer (4 observations) holds the last few and the rest are overwritten.
    let buffer = Topic::Observation.qos().subscriber_max_buffer_size as u64;
    const BURST: u64 = 400;
    for _ in 0..BURST {
        let seq = peer.next_seq();
        peer.ports
            .observations
            .publish(&table1(fp, seq, 0))
            .expect("publish observation");
    }
    peer.ports.observations.notify().expect("notify");
    let sent = peer.observations_sent();
    let s = peer.status_where("the burst accounted for", SECS(10), |s| {
        accounted(s) >= sent
    });
    assert_eq!(accounted(&s), sent, "{}", peer.seen.summary());
    assert!(
        s.dropped >= BURST - 2 * buffer,
        "a burst of {BURST} into a buffer of {buffer}: only {} counted as dropped; {}",
        s.dropped,
        peer.seen.summary()
    );
    assert_eq!(s.out_of_order, 0, "{}", peer.seen.summary());
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());

    // A flood as fast as this process can send, each observation waking the planner: whatever
    // the planner keeps up with, the sum still adds up.
    const FLOOD: u64 = 3000;
    for _ in 0..FLOOD {
        let seq = peer.next_seq();
        peer.send_obs(&table1(fp, seq, 0));
    }
    let sent = peer.observations_sent();
    let f = peer.status_where("the flood accounted for", SECS(20), |t| {
        accounted(t) >= sent
    });
    assert_eq!(accounted(&f), sent, "{}", peer.seen.summary());
    assert!(f.dropped >= s.dropped, "{}", peer.seen.summary());
    assert_eq!(f.out_of_order, 0, "{}", peer.seen.summary());

    // The losses are logged, at a bounded rate.
    peer.pump(Duration::from_millis(200));
    let log = bus.proc(serve).log();
    let lines = log
        .lines()
        .filter(|l| l.contains("lost in transport"))
        .count();
    assert!(
        (1..=10).contains(&lines),
        "{lines} lines about losses in the log:\n{log}"
    );
    bus.assert_alive(serve);
}

#[test]
fn ipc_drops_goal_requests_lost_in_transport_are_counted_too() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("dropsgoal");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    peer.plan_after(0, SECS(10));
    // One request the planner reads: from then on it follows this publisher's numbers.
    let statuses = peer.seen.statuses;
    peer.send_goal(&GoalRequest::withdraw(fp, 999));
    peer.until("a status after the first request", SECS(10), |s| {
        (s.statuses > statuses).then_some(())
    });
    // A burst of requests (withdrawing goals nobody added: each a no-op) three times the
    // buffer, the planner woken at its end. A planner that happens to wake during the burst
    // (the machine busy, the burst slow) may read it all in pieces and lose nothing: then
    // another burst, until some are lost.
    let buffer = Topic::Goal.qos().subscriber_max_buffer_size as u64;
    let burst = 3 * buffer;
    let mut sent = 0;
    let mut lost = None;
    for _ in 0..5 {
        for _ in 0..burst {
            let g = GoalRequest::withdraw(fp, 1000 + sent).with_seq(peer.next_goal_seq());
            peer.ports.goals.publish(&g).expect("publish goal");
            sent += 1;
        }
        peer.ports.goals.notify().expect("notify");
        lost = peer.within(
            SECS(2),
            Duration::from_millis(100),
            |_| {},
            |seen| seen.status.filter(|s| s.dropped > 0),
        );
        if lost.is_some() {
            break;
        }
    }
    let Some(s) = lost else {
        panic!(
            "{sent} requests into a buffer of {buffer}, none counted as lost; {}",
            peer.seen.summary()
        );
    };
    // At least the last buffer's worth of each burst is read.
    assert!(
        s.dropped <= sent - buffer,
        "{sent} requests into a buffer of {buffer}: {} counted as lost; {}",
        s.dropped,
        peer.seen.summary()
    );
    assert_eq!(
        (s.out_of_order, s.rejected),
        (0, 0),
        "{}",
        peer.seen.summary()
    );
    assert!(
        bus.proc(serve)
            .wait_log("lost in transport: goal: ", SECS(5)),
        "{}",
        bus.logs()
    );
    bus.assert_alive(serve);
}
