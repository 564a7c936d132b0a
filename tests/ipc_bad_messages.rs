//! Bad messages to `spatula serve`: each is refused and counted, `last_reason` names its
//! fault, good messages between them are still taken in, the process stays up, and a good goal
//! request afterwards still yields a plan.

use std::time::Duration;

use spatula_ipc::limits::MAX_OBJECTS;
use spatula_ipc::{GoalRequest, PlannerStatus};

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// Waits until the planner has refused `n` messages; checks that `last_reason` has each of
/// `words`.
fn refused(peer: &mut Peer, n: u64, what: &str, words: &[&str]) -> PlannerStatus {
    let s = peer.status_where(&format!("{what} to be refused"), SECS(5), |s| {
        s.rejected >= n
    });
    let reason = s
        .last_reason
        .as_str()
        .expect("last_reason is UTF-8")
        .to_string();
    assert_eq!(
        s.rejected, n,
        "{what}: refused {} messages, expected {n} (reason {reason:?})",
        s.rejected
    );
    for w in words {
        assert!(
            reason.contains(w),
            "{what}: last_reason {reason:?} should mention {w:?}"
        );
    }
    s
}

#[test]
fn ipc_bad_messages_are_refused_and_good_ones_still_plan() {
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("bad");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, SECS(10));
    assert_eq!(action_texts(&first)[0], "place(cup1, tray1)");

    let s0 = peer.observe_until_counted();
    assert_eq!(s0.rejected, 0);
    let mut n = 0;

    // (a) a NaN in a pose
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.objects[1].pose.translation[0] = f64::NAN;
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "an observation with a NaN pose",
        &[
            &format!("observation #{seq}"),
            "objects.pose.translation[1]",
            "NaN",
        ],
    );
    peer.observe_until_counted();

    // (b) an object the domain does not have
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.push(object_at("spoon7", "fork", [40, 44, 10, 26]))
        .unwrap();
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "an observation of an unknown object",
        &[&format!("observation #{seq}"), "unknown object `spoon7`"],
    );
    peer.observe_until_counted();

    // (c) n_objects past MAX_OBJECTS, written directly
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.n_objects = MAX_OBJECTS as u32 + 1;
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "an observation with too many objects",
        &[
            &format!("observation #{seq}"),
            "n_objects",
            &format!("{}", MAX_OBJECTS + 1),
            &format!("bound {MAX_OBJECTS}"),
        ],
    );
    peer.observe_until_counted();

    // (d) another domain's fingerprint
    let seq = peer.next_seq();
    let o = table1(fp ^ 0x5a5a, seq, 0);
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "an observation with a wrong fingerprint",
        &[
            &format!("observation #{seq}"),
            "fingerprint",
            &format!("{:#018x}", fp ^ 0x5a5a),
        ],
    );
    peer.observe_until_counted();

    // (e) a goal on an unknown object
    let g = GoalRequest::add(fp, 9, name("on"), &[name("spoon7"), name("table1")]).unwrap();
    peer.send_goal(&g);
    n += 1;
    refused(
        &mut peer,
        n,
        "a goal on an unknown object",
        &["goal 9", "unknown object `spoon7`"],
    );

    // More faults, each named: an unknown support, an unknown goal operation, an object given
    // as another concept, a predicate the domain does not have.
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.support = name("shelf3");
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "an unknown support",
        &["unknown support `shelf3`"],
    );

    let mut g = GoalRequest::withdraw(fp, 0);
    g.op = 7;
    peer.send_goal(&g);
    n += 1;
    refused(&mut peer, n, "an unknown goal op", &["goal 0", "op", "7"]);

    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.objects[0].concept = name("knife");
    peer.send_obs(&o);
    n += 1;
    refused(
        &mut peer,
        n,
        "a fork said to be a knife",
        &["`fork1` is a `fork`, not a `knife`"],
    );

    // An object seen 4.4 m off its 58 cm table, and one 2 cm past its edge (the tolerance is
    // 1): refused, naming the support's extent; one 1 cm past it is taken.
    for (x, words) in [
        (440, &["`knife1`", "is off `table1`", "x [0, 58]"]),
        (
            56,
            &[
                "`knife1` at x [56, 60]",
                "is off `table1`",
                "1 allowed beyond its edges",
            ],
        ),
    ] {
        let seq = peer.next_seq();
        let mut o = table1(fp, seq, 0);
        o.objects[1] = object_at("knife1", "knife", [x, x + 4, 10, 26]);
        peer.send_obs(&o);
        n += 1;
        refused(&mut peer, n, &format!("a knife at x = {x} cm"), words);
    }
    let seq = peer.next_seq();
    let mut o = table1(fp, seq, 0);
    o.objects[1] = object_at("knife1", "knife", [55, 59, 10, 26]);
    peer.send_obs(&o);
    let s = peer.observe_until_counted();
    assert_eq!(
        s.rejected, n,
        "a knife 1 cm over the edge is within the tolerance"
    );

    let g = GoalRequest::add(fp, 10, name("under"), &[name("cup1"), name("table1")]).unwrap();
    peer.send_goal(&g);
    n += 1;
    let last = refused(
        &mut peer,
        n,
        "a goal with an unknown predicate",
        &["goal 10", "under"],
    );

    // Still up, still on its first plan; the good observations were all counted.
    bus.assert_alive(serve);
    assert_eq!(last.plan_id, first.plan_id, "{}", peer.seen.summary());
    assert_eq!(last.replans, 0, "{}", peer.seen.summary());
    assert!(last.observations >= 5, "{}", peer.seen.summary());
    assert_eq!(peer.seen.plans.len(), 1, "{}", peer.seen.summary());
    let good = peer.observe_until_counted();
    assert_eq!(good.rejected, n, "a good observation was refused");
    assert!(good.plans_kept >= 5, "{}", peer.seen.summary());

    // A good request afterwards: withdraw the problem's goal 0, add it back under a new id.
    peer.send_goal(&GoalRequest::withdraw(fp, 0));
    let cleared = peer.plan_after(first.plan_id, SECS(10));
    // Without the goal nothing is done with the cup; the fork and knife still break the
    // layout knowledge and are re-placed (as `spatula plan` does on exp1 without its goal).
    let texts = action_texts(&cleared);
    assert!(
        texts.iter().all(|t| !t.contains("cup1")),
        "the cup's goal was withdrawn: {texts:?}"
    );
    peer.status_where("the status of the plan without the goal", SECS(5), |s| {
        s.plan_id == cleared.plan_id
    });
    let g = GoalRequest::add(fp, 100, name("on"), &[name("cup1"), name("table1")]).unwrap();
    peer.send_goal(&g);
    let again = peer.plan_after(cleared.plan_id, SECS(10));
    let texts = action_texts(&again);
    assert_eq!(texts.len(), 7, "{texts:?}");
    assert_eq!(texts[0], "place(cup1, tray1)", "{texts:?}");
    let s = peer.status_where("the status of the new plan", SECS(5), |s| {
        s.plan_id == again.plan_id
    });
    assert!(
        is(&s, spatula_ipc::PlannerState::Executing),
        "{}",
        peer.seen.summary()
    );
    assert_eq!(s.rejected, n, "{}", peer.seen.summary());
    assert_eq!(s.replans, 2, "{}", peer.seen.summary());
    bus.assert_alive(serve);
}
