//! The session's unit tests.

use super::*;
use spatula_core::lang::{read, Source};

/// The incarnation of the sessions under test.
const INC: u64 = 0x5eed;

fn exp1() -> Program {
    let files = [
        (
            "g5.spl",
            include_str!("../../../../examples/domains/g5.spl"),
        ),
        (
            "layout-right.spl",
            include_str!("../../../../examples/domains/layout-right.spl"),
        ),
        (
            "exp1.spl",
            include_str!("../../../../examples/domains/exp1.spl"),
        ),
    ];
    let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
    read(&sources).unwrap()
}

fn plans(out: &[Output]) -> Vec<&PlanMessage> {
    out.iter()
        .filter_map(|o| match o {
            Output::Plan(p) => Some(p.as_ref()),
            Output::Status(_) => None,
        })
        .collect()
}

fn last_status(out: &[Output]) -> PlannerStatus {
    out.iter()
        .rev()
        .find_map(|o| match o {
            Output::Status(s) => Some(**s),
            Output::Plan(_) => None,
        })
        .expect("every batch ends with a status")
}

fn table(p: &Program, fork_x: i64) -> Input {
    let (fork, knife, table1) = (
        p.object("fork1").unwrap(),
        p.object("knife1").unwrap(),
        p.object("table1").unwrap(),
    );
    Input::Observation(Sighting {
        seq: 1,
        capture_ns: u64::MAX / 2,
        clock_gap_ns: 0,
        received: Instant::now(),
        support: table1,
        seen: vec![
            Seen {
                object: fork,
                rect: [fork_x, fork_x + 4, 10, 26],
            },
            Seen {
                object: knife,
                rect: [32, 36, 10, 26],
            },
        ],
        support_in_robot: Pose::IDENTITY,
        trace: Default::default(),
    })
}

fn started() -> (Program, Session, Vec<Output>) {
    let p = exp1();
    let mut s = Session::with_incarnation(&p, 42, SessionConfig::default(), INC);
    let mut out = Vec::new();
    s.start(&mut out);
    (p, s, out)
}

#[test]
fn the_first_plan_comes_out_at_start() {
    let (_, s, out) = started();
    let ps = plans(&out);
    assert_eq!(ps.len(), 1);
    assert_eq!(ps[0].plan_id, 1);
    assert_eq!(ps[0].n_actions, 7);
    assert_eq!(ps[0].fingerprint, 42);
    assert_eq!(s.state(), PlannerState::Executing);
    let place = ps[0]
        .actions()
        .iter()
        .find(|a| a.has_placement == 1)
        .expect("a place on the table");
    assert_eq!(place.support.as_str().unwrap(), "table1");
    // Only an action that puts something down on a bounded support says where: the picks
    // (from the table too) and the place on the tray do not.
    for a in ps[0].actions() {
        let name = a.name.as_str().unwrap_or_default();
        let on_table = a.args().get(1).and_then(|s| s.as_str().ok()) == Some("table1");
        assert_eq!(
            a.has_placement == 1,
            name == "place" && on_table,
            "{name}: has_placement {}",
            a.has_placement
        );
    }
}

#[test]
fn observations_that_agree_keep_the_plan_and_a_confirmed_move_replans() {
    let (p, mut s, _) = started();
    let mut out = Vec::new();
    s.handle(vec![table(&p, 24), table(&p, 24)], &mut out);
    assert!(plans(&out).is_empty());
    assert_eq!(last_status(&out).plans_kept, 1);
    assert_eq!(
        last_status(&out).observations,
        2,
        "a burst counts every observation"
    );
    out.clear();
    s.handle(vec![table(&p, 14)], &mut out);
    assert!(plans(&out).is_empty(), "one observation is not enough");
    s.handle(vec![table(&p, 14)], &mut out);
    let ps = plans(&out);
    assert_eq!(ps.len(), 1, "the second confirms the move");
    assert_eq!(ps[0].plan_id, 2);
    assert_eq!(last_status(&out).replans, 1);
}

#[test]
fn the_status_carries_the_latency_of_the_plans_made_not_of_those_kept() {
    let (p, mut s, out) = started();
    let first = last_status(&out);
    assert_eq!(first.latency_plans, 1);
    assert_eq!(first.latency_p50_us, first.last_latency_us);
    assert_eq!(first.latency_p99_us, first.last_latency_us);
    assert!(first.search_permille <= 1000);
    let mut out = Vec::new();
    s.handle(vec![table(&p, 24)], &mut out);
    assert_eq!(
        last_status(&out).latency_plans,
        1,
        "a plan kept is no plan made"
    );
    s.handle(vec![table(&p, 14)], &mut out);
    s.handle(vec![table(&p, 14)], &mut out);
    assert_eq!(plans(&out).len(), 1);
    let second = last_status(&out);
    assert_eq!(second.latency_plans, 2);
    let (l1, l2) = (first.last_latency_us, second.last_latency_us);
    // Nearest rank of two: p50 is the smaller, p99 the larger.
    assert_eq!(
        (second.latency_p50_us, second.latency_p99_us),
        (l1.min(l2), l1.max(l2))
    );
}

#[test]
fn a_failed_action_replans_and_a_running_action_defers_replanning() {
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    let fb = |action, kind| Input::Feedback {
        incarnation: INC,
        plan_id: 1,
        action,
        kind,
        read_ns: 1,
    };
    s.handle(vec![fb(0, FeedbackKind::Started)], &mut out);
    s.handle(
        vec![Input::Goal {
            id: 9,
            atom: None,
            received: Instant::now(),
        }],
        &mut out,
    );
    assert!(plans(&out).is_empty());
    s.handle(
        vec![fb(0, FeedbackKind::Succeeded), fb(1, FeedbackKind::Started)],
        &mut out,
    );
    assert!(
        plans(&out).is_empty(),
        "withdrawing an unknown goal changes nothing"
    );
    s.handle(vec![fb(1, FeedbackKind::Failed)], &mut out);
    let ps = plans(&out);
    assert_eq!(ps.len(), 1);
    assert_eq!(
        ps[0].n_actions, 6,
        "the cup is on the tray already: six actions are left"
    );
    assert!(last_status(&out)
        .last_reason
        .as_str()
        .unwrap()
        .contains("failed"));
}

#[test]
fn the_log_says_what_an_observation_showed_once_the_plan_is_out() {
    let (p, mut s, _) = started();
    let _ = s.plan_log_text();
    // Seen twice (confirmed): the fork 8 units left of where it was put.
    s.apply(vec![table(&p, 2)]);
    s.apply(vec![table(&p, 2)]);
    let text = s.plan_log_text();
    assert!(
        text.starts_with("observation #1 of table1: fork1 expected at ["),
        "{text}"
    );
    assert!(text.contains(", seen at [2, 6, 10, 26]"), "{text}");
    assert!(s.plan_log_text().is_empty(), "said once");
}

#[test]
fn an_observation_older_than_the_last_action_is_ignored() {
    let (p, mut s, _) = started();
    let mut out = Vec::new();
    s.handle(
        vec![Input::Feedback {
            incarnation: INC,
            plan_id: 1,
            action: 0,
            kind: FeedbackKind::Started,
            read_ns: 10,
        }],
        &mut out,
    );
    s.handle(
        vec![Input::Feedback {
            incarnation: INC,
            plan_id: 1,
            action: 0,
            kind: FeedbackKind::Succeeded,
            read_ns: u64::MAX,
        }],
        &mut out,
    );
    out.clear();
    s.handle(vec![table(&p, 0), table(&p, 0)], &mut out);
    s.handle(vec![table(&p, 0)], &mut out);
    assert!(plans(&out).is_empty());
}

#[test]
fn a_rejected_message_is_counted_and_reported() {
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    s.handle(
        vec![Input::Rejected {
            reason: "observation #3: objects[0].pose is not finite".into(),
        }],
        &mut out,
    );
    let st = last_status(&out);
    assert_eq!(st.rejected, 1);
    assert!(st.last_reason.as_str().unwrap().contains("not finite"));
}

#[test]
fn losses_and_numbers_that_go_back_are_counted_in_the_status() {
    use crate::serve::sequence::Step;
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    let seqd = |step| Input::Sequence {
        topic: crate::Topic::Goal,
        publisher: 3,
        seq: 10,
        step,
    };
    s.handle(
        vec![
            seqd(Step::Gap { after: 2, lost: 7 }),
            seqd(Step::Back { after: 12 }),
            seqd(Step::Gap { after: 10, lost: 5 }),
        ],
        &mut out,
    );
    let st = last_status(&out);
    assert_eq!((st.dropped, st.out_of_order), (12, 1));
    assert_eq!((st.rejected, st.replans), (0, 0), "nothing else changes");
    assert!(plans(&out).is_empty());
}

#[test]
fn the_history_taken_in_at_start_is_believed_at_once() {
    let p = exp1();
    let (fork, table1) = (p.object("fork1").unwrap(), p.object("table1").unwrap());
    let fork_at = |s: &Session| {
        s.world()
            .on_support(table1)
            .iter()
            .find(|x| x.object == fork)
            .map(|x| x.rect)
    };
    let mut s = Session::with_incarnation(&p, 42, SessionConfig::default(), INC);
    s.resume(vec![table(&p, 14)]);
    assert_eq!(
        fork_at(&s),
        Some([14, 18, 10, 26]),
        "one observation is enough"
    );
    let mut out = Vec::new();
    s.start(&mut out);
    let ps = plans(&out);
    assert_eq!(ps.len(), 1);
    assert_eq!(ps[0].observation_seq, 1, "the first plan is made from it");
    // Afterwards, a change needs confirming again.
    out.clear();
    s.handle(vec![table(&p, 2)], &mut out);
    assert!(plans(&out).is_empty());
    assert_eq!(fork_at(&s), Some([14, 18, 10, 26]));
}

#[test]
fn executing_every_action_ends_done() {
    let (_, mut s, out) = started();
    let n = plans(&out)[0].n_actions;
    let mut out = Vec::new();
    for i in 0..n {
        s.handle(
            vec![Input::Feedback {
                incarnation: INC,
                plan_id: 1,
                action: i,
                kind: FeedbackKind::Started,
                read_ns: 1,
            }],
            &mut out,
        );
        s.handle(
            vec![Input::Feedback {
                incarnation: INC,
                plan_id: 1,
                action: i,
                kind: FeedbackKind::Succeeded,
                read_ns: 2,
            }],
            &mut out,
        );
    }
    assert_eq!(s.state(), PlannerState::Done);
    assert!(plans(&out).is_empty(), "no replan along the way");
}

#[test]
fn an_action_that_never_ends_is_taken_as_failed_by_the_watchdog() {
    let p = exp1();
    let config = SessionConfig {
        action_timeout: std::time::Duration::ZERO,
        ..SessionConfig::default()
    };
    let mut s = Session::with_incarnation(&p, 42, config, INC);
    let mut out = Vec::new();
    s.start(&mut out);
    out.clear();
    s.handle(
        vec![Input::Feedback {
            incarnation: INC,
            plan_id: 1,
            action: 0,
            kind: FeedbackKind::Started,
            read_ns: 1,
        }],
        &mut out,
    );
    assert!(plans(&out).is_empty());
    s.watchdog(&mut out);
    assert_eq!(plans(&out).len(), 1, "replanned without the lost action");
    assert!(last_status(&out)
        .last_reason
        .as_str()
        .unwrap()
        .contains("never ended"));
}

#[test]
fn feedback_for_a_plan_never_issued_is_refused_and_changes_nothing() {
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    for plan_id in [0, 999] {
        s.handle(
            vec![Input::Feedback {
                incarnation: INC,
                plan_id,
                action: 0,
                kind: FeedbackKind::Failed,
                read_ns: 1,
            }],
            &mut out,
        );
    }
    assert!(plans(&out).is_empty());
    let st = last_status(&out);
    assert_eq!((st.rejected, st.replans), (2, 0));
    assert!(st.last_reason.as_str().unwrap().contains("plan 999"));
}

#[test]
fn an_identical_goal_is_a_no_op_and_goals_past_the_maximum_are_refused() {
    let (p, mut s, _) = started();
    let atom = spatula_core::world::atom(&p, "on", &["cup1", "table1"]).unwrap();
    let goal = |id| Input::Goal {
        id,
        atom: Some(atom.clone()),
        received: Instant::now(),
    };
    let mut out = Vec::new();
    s.handle(vec![goal(0)], &mut out);
    assert!(plans(&out).is_empty(), "the problem's goal again");
    let held = s.world().goals().len() as u64;
    let burst: Vec<Input> = (1..=MAX_GOALS as u64 + 3).map(goal).collect();
    s.handle(burst, &mut out);
    assert_eq!(s.world().goals().len(), MAX_GOALS);
    assert_eq!(last_status(&out).rejected, held + 3);
}

/// `table(p, fork_x)` captured at `capture_ns`.
fn table_at(p: &Program, fork_x: i64, seq: u64, capture_ns: u64) -> Input {
    let mut input = table(p, fork_x);
    if let Input::Observation(s) = &mut input {
        s.seq = seq;
        s.capture_ns = capture_ns;
    }
    input
}

fn feedback(plan_id: u64, action: u32, kind: FeedbackKind, read_ns: u64) -> Input {
    Input::Feedback {
        incarnation: INC,
        plan_id,
        action,
        kind,
        read_ns,
    }
}

#[test]
fn a_view_older_than_the_one_believed_is_stale_and_changes_nothing() {
    let (p, mut s, _) = started();
    let mut out = Vec::new();
    let base = 1_000_000_000_000;
    // Two confirming views of the fork moved, then one captured 2 s before them, showing it
    // back where it was: arrival order must not win.
    s.handle(vec![table_at(&p, 14, 1, base)], &mut out);
    s.handle(vec![table_at(&p, 14, 2, base + 1)], &mut out);
    let moved = s.world().on_support(p.object("table1").unwrap()).to_vec();
    out.clear();
    s.handle(vec![table_at(&p, 9, 3, base - 2_000_000_000)], &mut out);
    s.handle(vec![table_at(&p, 9, 4, base - 1_999_000_000)], &mut out);
    assert_eq!(s.world().on_support(p.object("table1").unwrap()), moved);
    let st = last_status(&out);
    assert_eq!(st.stale, 2, "both counted stale");
    assert!(plans(&out).is_empty());
}

#[test]
fn a_view_captured_before_the_last_action_ended_is_stale_not_kept() {
    let (p, mut s, _) = started();
    let mut out = Vec::new();
    s.handle(vec![feedback(1, 0, FeedbackKind::Started, 10)], &mut out);
    s.handle(
        vec![feedback(1, 0, FeedbackKind::Succeeded, 5_000)],
        &mut out,
    );
    let kept = s.counters.plans_kept;
    s.handle(vec![table_at(&p, 9, 1, 4_000)], &mut out);
    assert_eq!(s.counters.stale, 1);
    assert_eq!(s.counters.plans_kept, kept, "not counted as a plan kept");
}

#[test]
fn a_perception_clock_seconds_behind_is_brought_to_the_planners_before_the_stale_rule() {
    let (p, mut s, _) = started();
    let mut out = Vec::new();
    // The planner reads the end at `t`; perception's clock is 2 s behind the planner's.
    let t = 1_000_000_000_000;
    let behind = 2_000_000_000;
    s.handle(vec![feedback(1, 0, FeedbackKind::Started, t - 5)], &mut out);
    s.handle(vec![feedback(1, 0, FeedbackKind::Succeeded, t)], &mut out);
    let read_at = |seq, planner_ns: u64| {
        let mut input = table_at(&p, 9, seq, planner_ns - behind);
        if let Input::Observation(o) = &mut input {
            o.clock_gap_ns = behind as i64;
        }
        input
    };
    s.handle(vec![read_at(1, t - 10_000_000)], &mut out);
    assert_eq!(s.counters.stale, 1, "captured 10 ms before the end ended");
    s.handle(vec![read_at(2, t + 10_000_000)], &mut out);
    assert_eq!(
        s.counters.stale, 1,
        "captured 10 ms after the end (1.99 s before it on perception's clock): not stale"
    );
    assert_eq!(last_status(&out).clock_skew_us, 2_000_000);
}

#[test]
fn feedback_out_of_plan_order_is_refused() {
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    // Action 1 before action 0 is done: refused, whatever the kind.
    for kind in [FeedbackKind::Started, FeedbackKind::Succeeded] {
        s.handle(vec![feedback(1, 1, kind, 1)], &mut out);
    }
    assert_eq!(s.counters.rejected, 2);
    assert!(last_status(&out)
        .last_reason
        .as_str()
        .unwrap()
        .contains("out of plan order"));
    // An end never started is refused too; in order, all is taken.
    s.handle(vec![feedback(1, 0, FeedbackKind::Succeeded, 1)], &mut out);
    assert_eq!(s.counters.rejected, 3);
    s.handle(vec![feedback(1, 0, FeedbackKind::Started, 1)], &mut out);
    s.handle(vec![feedback(1, 0, FeedbackKind::Succeeded, 2)], &mut out);
    s.handle(vec![feedback(1, 1, FeedbackKind::Started, 3)], &mut out);
    assert_eq!(s.counters.rejected, 3);
    assert_eq!(last_status(&out).next_action, 1);
}

#[test]
fn control_gone_mid_action_leaves_executing_and_replans_without_it() {
    let (_, mut s, _) = started();
    let mut out = Vec::new();
    assert!(!s.control_seen(false), "never seen: nothing to say");
    assert!(s.control_seen(true));
    s.handle(vec![feedback(1, 0, FeedbackKind::Started, 1)], &mut out);
    assert_eq!(s.state(), PlannerState::Executing);
    out.clear();
    assert!(s.control_seen(false));
    s.handle(Vec::new(), &mut out);
    let st = last_status(&out);
    assert_eq!(st.control(), crate::PeerState::Gone);
    assert_ne!(s.state(), PlannerState::Executing);
    assert!(st.last_reason.as_str().unwrap().contains("control is gone"));
    assert_eq!(
        plans(&out).len(),
        1,
        "a new plan, the running action taken as not done"
    );
    assert_eq!(plans(&out)[0].plan_id, 2);
    // The next control resumes it.
    assert!(s.control_seen(true));
    s.handle(Vec::new(), &mut out);
    assert_eq!(s.state(), PlannerState::Executing);
    assert_eq!(last_status(&out).control(), crate::PeerState::Alive);
}

#[test]
fn the_watchdog_of_an_action_follows_its_duration_within_the_cap() {
    let p = exp1();
    let config = SessionConfig {
        tick: Some(std::time::Duration::from_millis(10)),
        action_timeout: std::time::Duration::from_secs(30),
        ..SessionConfig::default()
    };
    let mut s = Session::with_incarnation(&p, 42, config, INC);
    let mut out = Vec::new();
    s.start(&mut out);
    let before = Instant::now();
    s.handle(vec![feedback(1, 0, FeedbackKind::Started, 1)], &mut out);
    let due = s.watchdog_due().expect("an action runs");
    // Each action of exp1 lasts a few units: 2 × units × 10 ms + 1 s, far below the cap.
    assert!(due < before + std::time::Duration::from_secs(3), "{due:?}");
    assert!(due >= before + std::time::Duration::from_secs(1));
}

#[test]
fn a_planner_that_takes_over_the_journal_knows_what_was_done_and_waits_for_the_running_action() {
    let (p, mut a, out) = started();
    let first = *plans(&out)[0];
    assert!(first.n_actions >= 2, "exp1's plan has actions");
    let mut out = Vec::new();
    for input in [
        feedback(1, 0, FeedbackKind::Started, 1),
        feedback(1, 0, FeedbackKind::Succeeded, 2),
        feedback(1, 1, FeedbackKind::Started, 3),
    ] {
        a.handle(vec![input], &mut out);
    }
    // Through its text, as the file holds it.
    let text = a.journal().to_text();
    let journal = crate::serve::journal::Journal::parse(&text).expect("reads back");
    assert_eq!(journal.done.len(), 1, "{text}");
    // The next planner: another incarnation, the same problem file.
    let mut b = Session::with_incarnation(&p, 42, SessionConfig::default(), INC + 1);
    b.restore(&journal).expect("taken over");
    let mut out = Vec::new();
    b.start(&mut out);
    assert!(
        plans(&out).is_empty(),
        "no plan while the action the planner before saw started has not ended"
    );
    // Control's word on it: the action succeeded (feedback for the old planner's plan).
    let ended = Input::Feedback {
        incarnation: INC,
        plan_id: 1,
        action: 1,
        kind: FeedbackKind::Succeeded,
        read_ns: 4,
    };
    a.handle(vec![ended.clone()], &mut Vec::new());
    b.handle(vec![ended.clone()], &mut out);
    assert_eq!(
        b.counters.rejected,
        0,
        "{:?}",
        last_status(&out).last_reason.as_str()
    );
    assert_eq!(
        b.world().facts(),
        a.world().facts(),
        "the same world as the planner before"
    );
    let ps = plans(&out);
    assert_eq!(
        ps.len(),
        1,
        "planned once control said how the action ended"
    );
    assert_eq!(ps[0].incarnation, INC + 1);
    let texts = |m: &PlanMessage| -> Vec<String> {
        m.actions().iter().map(crate::sim::action_text).collect()
    };
    let done: Vec<String> = texts(&first)[..2].to_vec();
    for t in texts(ps[0]) {
        assert!(!done.contains(&t), "{t} done already, planned again");
    }
    // Told again (control tells every new planner): nothing changes, nothing refused.
    let facts = b.world().facts().to_vec();
    b.handle(vec![ended], &mut Vec::new());
    assert_eq!(b.counters.rejected, 0);
    assert_eq!(b.world().facts(), &facts[..]);
    // Feedback for a plan of a planner it never heard of is refused.
    b.handle(
        vec![Input::Feedback {
            incarnation: INC + 9,
            plan_id: 1,
            action: 0,
            kind: FeedbackKind::Started,
            read_ns: 5,
        }],
        &mut out,
    );
    assert_eq!(b.counters.rejected, 1);
    assert!(last_status(&out)
        .last_reason
        .as_str()
        .unwrap_or("")
        .contains("another planner"));
}

#[test]
fn a_journal_of_another_domain_or_with_unknown_names_is_not_taken_over() {
    let (p, a, _) = started();
    let mut j = a.journal();
    let mut b = Session::with_incarnation(&p, 42, SessionConfig::default(), INC + 1);
    j.fingerprint ^= 1;
    assert!(b.restore(&j).unwrap_err().contains("another domain"));
    j.fingerprint ^= 1;
    j.done.push(crate::serve::journal::Step {
        op: "teleport".into(),
        args: vec![],
        at: (0, 1),
        put: None,
    });
    assert!(b.restore(&j).unwrap_err().contains("teleport"));
}
