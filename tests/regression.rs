//! One test per bug fixed so far, named for the bug; each fails if its bug comes back. The
//! comment above a test names the commit that fixed it. Bugs whose regression test sits beside
//! the code (a unit test of a private piece) are listed with where that test is.
//!
//! Tested elsewhere:
//! - 72e0710, the STN trail was not re-indexed when the matrix grew: the property test
//!   `matches_floyd_warshall_with_undo` (core/src/temporal/stn.rs) adds points mid-search, and
//!   its shrunk failure is replayed first from core/proptest-regressions/temporal/stn.txt.
//! - 214732a, growing the STN re-indexed freeze markers as cells (panic on undo):
//!   `undo_across_growth_with_a_frozen_point_restores_everything` (core/src/temporal/stn.rs).
//! - 52ca823, negative durations were accepted: `a_negative_duration_is_a_bad_bound`
//!   (core/src/lang/resolve.rs); idle ground actions were offered:
//!   `an_action_whose_effect_is_its_own_precondition_is_never_offered` and fixed objects could
//!   be moved: `a_fixed_object_is_never_taken_from_where_it_is` (core/src/plan/causal.rs).
//! - 4916ccc, a placement goal already true of an observation moved its object needlessly:
//!   `a_goal_already_seen_true_moves_its_object_only_if_the_layout_needs_it` (core/src/plan/mod.rs).
//! - 871a656, an action that never ended held replanning up for ever:
//!   `an_action_that_never_ends_is_taken_as_failed_by_the_watchdog` (ipc/src/serve/session.rs).
//!
//! Not testable without a clock: 33f344b (the time limit was not checked while backtracking)
//! and the second half of 9b88406 (a resolver list cut short by the limit must not prove
//! infeasibility) depend on the moment the limit passes; `tests/outcomes.rs` checks that a
//! spent limit ends as `timeout`.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use spatula_core::budget::Budget;
use spatula_core::model::{OperatorId, Program};
use spatula_core::scene::{build_layout, scenes};
use spatula_core::spatial::repair::{forced, repairs_of_size};
use spatula_core::world::{Seen, World};
use spatula_ipc::serve::session::{Input, Output, Session, SessionConfig, Sighting};
use spatula_ipc::{GoalRequest, PlanMessage, Pose};

use crate::ipc_util::{self, Bus, Peer};
use crate::scaling::scaling_family;
use crate::util;

/// A one-armed domain with a bounded table and an unbounded tray, for small problems (its
/// operators are `util::PICK_PLACE`).
const ARM_DOMAIN: &str = "horizon 1000
space 100
resource arm = 1
resource located(?obj) = 1
concept table support
concept tray support unbounded
concept box
concept cup
size table [50,50] x [50,50]
size cup [5,5] x [5,5]
spatial cup <d, d> table
";

/// The objects of `ARM_DOMAIN`, after its operators.
const ARM_OBJECTS: &str = "object table1 : table at [0,50] x [0,50]
object tray1 : tray
object box1 : box
object cup1 : cup
";

/// `ARM_DOMAIN`, the operators, `ARM_OBJECTS` and `problem`, written for `test`.
fn arm_problem(test: &str, problem: &str) -> PathBuf {
    util::write_spl(
        test,
        "problem.spl",
        &format!("{ARM_DOMAIN}{}{ARM_OBJECTS}{problem}", util::PICK_PLACE),
    )
}

/// The plan messages among `out`.
fn plans(out: &[Output]) -> Vec<&PlanMessage> {
    out.iter()
        .filter_map(|o| match o {
            Output::Plan(p) => Some(p.as_ref()),
            Output::Status(_) => None,
        })
        .collect()
}

// 9b88406: the repair enumeration ignored the time limit (a binomial number of sets, minutes).
#[test]
fn repair_enumeration_stops_at_the_time_limit() {
    let p = ipc_util::program(&util::experiment(5));
    let table2 = p.object("table2").expect("table2");
    let scene = scenes(&p)
        .into_iter()
        .find(|s| s.support == table2)
        .expect("a scene on table2");
    let (mut layout, sightings) = build_layout(&p, &scene).expect("a layout");
    let forced = forced(&mut layout, &sightings, &Budget::default()).expect("no limit");
    assert!(forced.is_empty(), "{forced:?}");
    // Without a limit: both ways of moving one object (the knife, or the fork).
    let all = repairs_of_size(&mut layout, &sightings, &forced, 1, &Budget::default());
    assert_eq!(all.len(), 2, "{all:?}");
    // With a limit already past: it stops after the first set it tries.
    let past = Budget {
        deadline: Some(Instant::now()),
        ..Budget::default()
    };
    let cut = repairs_of_size(&mut layout, &sightings, &forced, 1, &past);
    assert!(cut.len() < all.len(), "the limit was ignored: {cut:?}");
}

// 44c3acf: `plan` and `check` panicked when the reader closed the pipe early (`| head -1`).
#[test]
fn a_reader_that_closes_the_pipe_early_does_not_make_plan_or_check_panic() {
    let files = util::experiment(1);
    for cmd in ["plan", "check"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_spatula"))
            .arg(cmd)
            .args(&files)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spatula runs");
        // Close our end of the pipe before spatula writes: its first write meets a broken pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("spatula ends");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{cmd}: {stderr}");
        assert!(
            stderr.is_empty(),
            "{cmd}: nothing to say about a closed pipe: {stderr}"
        );
    }
}

// 5f79bfa: serve opened its inputs after the first plan went out, so a goal or feedback sent in
// answer to that plan (their topics keep no history) could be lost. A race: this catches the bug
// only when the first plan wins it (the inputs used to be opened while the first plan was made).
#[test]
fn serve_listens_to_goals_and_observations_when_its_first_plan_arrives() {
    let files = ipc_util::exp1();
    let fp = ipc_util::fingerprint_of(&files);
    let mut bus = Bus::new("regr_open");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let first = peer.plan_after(0, Duration::from_secs(10));
    // The very moment the first plan is here, the planner's subscribers exist.
    peer.ports.goals.update_connections().expect("connections");
    peer.ports
        .observations
        .update_connections()
        .expect("connections");
    let on = |a: &str, b: &str| [ipc_util::name(a), ipc_util::name(b)];
    let goal = GoalRequest::add(fp, 100, ipc_util::name("on"), &on("cup1", "table1"))
        .expect("a goal request");
    let goal = goal.with_seq(peer.next_goal_seq());
    let delivered = peer.ports.goals.send(&goal).expect("send goal");
    assert_eq!(delivered, 1, "the planner did not listen to goals yet");
    let seq = peer.next_seq();
    let obs = ipc_util::table1(fp, seq, 0);
    let delivered = peer
        .ports
        .observations
        .send(&obs)
        .expect("send observation");
    assert_eq!(
        delivered, 1,
        "the planner did not listen to observations yet"
    );
    assert_eq!(first.plan_id, 1);
    bus.assert_alive(serve);
}

// 5f79bfa: an observation whose support pose is all zeros ("not known", allowed when poses are
// in the support's frame) replaced the last known pose, and targets were sent around the origin.
#[test]
fn an_unknown_support_pose_keeps_the_last_known() {
    let p = ipc_util::program(&ipc_util::exp1());
    let (fork, knife, table1) = (
        p.object("fork1").expect("fork1"),
        p.object("knife1").expect("knife1"),
        p.object("table1").expect("table1"),
    );
    let config = SessionConfig {
        confirmations: 1,
        ..SessionConfig::default()
    };
    let mut s = Session::new(&p, 42, config);
    let mut out = Vec::new();
    s.start(&mut out);
    let table_at = Pose::from_xyz_yaw(2.0, 3.0, 0.5, 0.0);
    let sighting = |seq: u64, fork_x: i64, pose: Pose| {
        Input::Observation(Sighting {
            seq,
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
            support_in_robot: pose,
            trace: Default::default(),
        })
    };
    let unknown = Pose {
        translation: [0.0; 3],
        rotation: [0.0; 4],
    };
    for (seq, fork_x, pose) in [(1, 2, table_at), (2, 6, unknown)] {
        out.clear();
        s.handle(vec![sighting(seq, fork_x, pose)], &mut out);
        let ps = plans(&out);
        let plan = ps
            .last()
            .unwrap_or_else(|| panic!("a moved fork replans (seq {seq})"));
        let on_table: Vec<_> = plan
            .actions()
            .iter()
            .filter(|a| a.has_placement == 1)
            .collect();
        assert!(!on_table.is_empty(), "seq {seq}: a placement on table1");
        for a in on_table {
            let [x, y, z] = a.target_in_robot.translation;
            // The table is at (2, 3, 0.5) m and 0.58 m wide: every target lies on it.
            assert!(
                (2.0..=2.6).contains(&x) && (3.0..=3.6).contains(&y) && (z - 0.5).abs() < 1e-9,
                "seq {seq}: target ({x}, {y}, {z}) is not on the table at (2, 3, 0.5)"
            );
        }
    }
}

// 52ca823: an infeasible outcome named the first decision of the search instead of the
// conflict that failed (here: the arm, busy for the whole horizon).
#[test]
fn infeasible_names_the_conflict_that_failed_most_often() {
    let file = arm_problem(
        "regr_reason",
        "fluent busy: holding(box1) [[0,0],[1000,1000]] uses arm 1, located(box1) 1
fluent c: on(cup1, tray1) [[0,0],[1,inf)] uses located(cup1) 1
goal g: on(cup1, table1)
",
    );
    let (run, json) = util::plan_json(&[file]);
    assert_eq!(run.code, 1, "{json}");
    assert_eq!(json["status"], "infeasible", "{json}");
    // The search decided something (how to achieve the goal) before it failed.
    assert!(json["stats"]["backtracks"].as_u64() >= Some(1), "{json}");
    let reason = json["reason"].as_str().unwrap_or_default();
    assert!(
        reason.starts_with("resource arm") && reason.contains("holding(box1)"),
        "the reason names the arm and what holds it: {reason}"
    );
}

// 52ca823: an object taken off a table for good (to the tray) was missing from `placements`,
// so it looked as if it had stayed.
#[test]
fn an_object_taken_off_its_table_for_good_is_listed_as_moved() {
    let file = arm_problem(
        "regr_departure",
        "fluent c: on(cup1, table1) [[0,0],[1,inf)] at [10,15] x [10,15] uses located(cup1) 1
goal g: on(cup1, tray1)
",
    );
    let (run, json) = util::plan_json(&[file]);
    assert_eq!(run.code, 0, "{json}");
    let placements = json["placements"].as_array().expect("placements");
    let cup: Vec<_> = placements
        .iter()
        .filter(|p| p["object"] == "cup1")
        .collect();
    assert_eq!(cup.len(), 1, "cup1 is listed once: {json}");
    assert_eq!(cup[0]["moved"], true, "{json}");
    assert_eq!(cup[0]["support"], "tray1", "{json}");
    assert!(cup[0].get("x1").is_none(), "no rectangle on a tray: {json}");
}

// 0bbaca2: the world model took an action reported with too few arguments as done, with
// object 0 for the missing ones (`on(cup1, <object 0>)` became true).
#[test]
fn an_action_with_the_wrong_arity_changes_nothing_in_the_world() {
    let p: Program = ipc_util::program(&ipc_util::exp1());
    let place = p
        .operators
        .iter()
        .position(|o| o.name == "place")
        .expect("place");
    let cup1 = p.object("cup1").expect("cup1");
    let mut world = World::new(&p);
    let before = world.facts().to_vec();
    world.action_succeeded(OperatorId(place as u32), &[cup1], &[]);
    assert_eq!(
        world.facts(),
        before,
        "place(cup1) is not an action of the domain"
    );
}

// af9d143: a plan longer than a message carries was kept whole while only its first actions
// were sent, so control could never finish it and the planner waited for ever.
#[test]
fn a_plan_longer_than_a_message_runs_in_slices() {
    // n objects that all move: 2n + 2 actions, more than the 64 a message carries. The goal
    // makes the session plan at start.
    let text = format!("{}goal g: on(o1, shelf1)\n", scaling_family::problem(32, 1));
    let file = util::write_spl("regr_slices", "family.spl", &text);
    let p = ipc_util::program(&[file]);
    let config = SessionConfig {
        planning_timeout: None, // a debug build on a loaded machine may take seconds
        ..SessionConfig::default()
    };
    let mut s = Session::new(&p, 7, config);
    let mut out = Vec::new();
    s.start(&mut out);
    let ps = plans(&out);
    assert_eq!(ps.len(), 1, "the first plan");
    let max = spatula_ipc::limits::MAX_ACTIONS;
    assert_eq!(ps[0].n_actions as usize, max);
    let (_, kept) = s.plan().expect("a plan in execution");
    assert_eq!(
        kept.actions.len(),
        max,
        "the plan executed is the slice that was sent"
    );
}

/// `spatula serve` on `text` (a domain that does not fit the messages): it refuses at start
/// rather than running until `--run-ms`. Returns its standard error.
fn serve_refuses(test: &str, text: &str) -> String {
    let file = util::write_spl(test, "domain.spl", text);
    let prefix = spatula_ipc::services::unique_prefix(test);
    let run = util::spatula_on("serve", &[file], &["--prefix", &prefix, "--run-ms", "3000"]);
    let _ = spatula_ipc::services::remove_shm_files(&prefix);
    assert_ne!(run.code, 0, "serve accepted the domain: {}", run.stderr);
    run.stderr
}

// af9d143: an operator with more parameters than a message carries was accepted, and its
// actions were sent with arguments cut off.
#[test]
fn serve_refuses_an_operator_with_more_arguments_than_a_message_carries() {
    let stderr = serve_refuses(
        "regr_arity",
        "concept c
object a : c
operator wide(?a, ?b, ?c, ?d, ?e)
  requires p: ready(?a, ?b, ?c, ?d, ?e)
  achieves q: done(?a)
end
goal g: done(a)
",
    );
    assert!(stderr.contains("wide"), "names the operator: {stderr}");
}

// 064eab5: names longer than a message's name field were accepted, and sent empty later.
#[test]
fn serve_refuses_names_longer_than_a_message_carries() {
    let long = "a_name_that_is_longer_than_thirty_two_bytes";
    let stderr = serve_refuses(
        "regr_names",
        &format!("concept c\nobject {long} : c\ngoal g: ready({long})\n"),
    );
    assert!(stderr.contains(long), "names the name: {stderr}");
}

// Backjumping (this session's review): a failure of an open goal was explained by the goal
// and its own unifications only, so the search jumped past a choice whose other resolver
// would have brought the fluent the goal needed (`switch_b` also puts something in `r2`,
// where `serve` can then happen): "infeasible" where a plan exists. The choices above that
// may bring such a fluent are now part of the reason (`causal::Reach`).
#[test]
fn backjumping_keeps_a_choice_whose_other_resolver_brings_what_a_goal_needs() {
    let text = "horizon 1000
operator serve(?x, ?r)
  duration [2, inf)
  requires a: at(?r)
  achieves s: served(?x)
  a contains this
  this meets s
end
operator switch_a(?l)
  duration [2, inf)
  achieves o: lit(?l)
  this meets o
end
operator switch_b(?l)
  duration [2, inf)
  achieves o: lit(?l)
  achieves h: at(r2)
  this meets o
  this meets h
end
concept thing
concept room
object cup : thing
object lamp : thing
object r1 : room
object r2 : room
object r3 : room
fluent f1: at(r1) [[0,0],[10,10]]
fluent f3: at(r3) [[0,0],[10,10]]
goal g1: served(cup) [[50,60],[51,inf)]
goal g2: lit(lamp)
";
    let file = util::write_spl("regr_backjump_reach", "problem.spl", text);
    let (run, plan) = util::plan_json(&[file]);
    assert_eq!(plan["status"], "plan", "{plan}\n{}", run.stderr);
    let acts: Vec<String> = util::actions(&plan).iter().map(|a| a.text()).collect();
    assert!(
        acts.contains(&"switch_b(lamp)".to_string())
            && acts.contains(&"serve(cup, r2)".to_string()),
        "{acts:?}"
    );
}

/// An open goal that declares a use (`g2 … uses r2 1`), later unified with a fluent that does
/// not: it counted as a user while open, so an order was posted for a conflict that vanished
/// with the unification, and outlived it; a nogood learnt from that order cut the branch with
/// the plan (found by a review of the nogoods, in the first of the two problems: there `opkb`
/// also achieves `ph(b)`). Plain backjumping lost the plan too (without it). An open goal now
/// counts as a user, or as a spatial fluent, once an action achieves it (`plan/overlaps.rs`).
#[test]
fn an_open_goal_unified_away_leaves_no_order_behind() {
    // The second problem: `opkb` without its side effect.
    let plain = OPEN_GOAL.replace(
        "  achieves e1: ph(b)\n  this meets e0\n  this meets e1\n",
        "  this meets e0\n",
    );
    assert_ne!(plain, OPEN_GOAL);
    for (name, text) in [("with_side_effect", OPEN_GOAL), ("without", plain.as_str())] {
        let file = util::write_spl("regr_open_goal_order", &format!("{name}.spl"), text);
        let (run, plan) = util::plan_json(std::slice::from_ref(&file));
        assert_eq!(plan["status"], "plan", "{name}: {plan}\n{}", run.stderr);
        util::assert_valid("regr_open_goal_order", &run.stdout, &[file], &[]);
    }
}

const OPEN_GOAL: &str = "horizon 200
resource arm = 1
resource r2 = 1
concept thing
object a : thing
object b : thing
object c : thing
operator opka(?x)
  duration [1, inf)
  achieves e0: pk(?x)
  achieves e1: q(?x)
  this meets e0
  this meets e1
end
operator opkb(?x)
  duration [1, inf)
  achieves e0: pk(?x)
  achieves e1: ph(b)
  this meets e0
  this meets e1
end
operator opha(?x)
  duration [10, 10]
  uses arm 1, r2 1
  achieves e0: ph(?x)
  this meets e0
end
operator ophb(?x)
  duration [10, 10]
  uses arm 1, r2 1
  achieves e0: ph(?x)
  this meets e0
end
operator ophc(?x)
  duration [10, 10]
  uses arm 1, r2 1
  achieves e0: ph(?x)
  this meets e0
end
fluent w: q(a) [[0,0],[1,inf)]
fluent w2: q(a) [[0,0],[1,inf)]
fluent fb: busy(b) [[0,25],[0,25]] uses arm 1
fluent fc: busy(c) [[0,25],[0,25]] uses arm 1
constraint duration fb [10,10]
constraint duration fc [10,10]
goal h: ph(a)
goal g2: q(a) [[0,25],[1,200]] uses r2 1
goal k: pk(a)
";
