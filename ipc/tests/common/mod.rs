//! Messages with every field set to a distinctive value, shared by the tests (and mirrored by
//! `ipc/python/test_layout.py`, which must build byte-identical ones).

#![allow(dead_code)]

use spatula_ipc::*;

pub const FP: u64 = 0x0123_4567_89ab_cdef;

pub fn name(s: &str) -> Name {
    Name::new(s).unwrap()
}

pub fn filled_pose() -> Pose {
    Pose {
        translation: [1.0, -2.5, 0.125],
        rotation: [0.0, 0.0, 0.6, 0.8],
    }
}

pub fn filled_object() -> ObservedObject {
    ObservedObject::new(name("fork1"), name("fork"), filled_pose(), 0.04, 0.16)
}

pub fn filled_observation() -> Observation {
    let mut o = Observation::new(FP, 7, 1_000_000_001, name("table1"));
    o.frame = 1;
    o.support_in_robot = Pose {
        translation: [0.5, 0.25, 0.75],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };
    o.push(filled_object()).unwrap();
    o
}

pub fn filled_goal() -> GoalRequest {
    GoalRequest::add(FP, 42, name("on"), &[name("cup1"), name("table1")])
        .unwrap()
        .with_seq(5)
}

pub fn filled_action() -> PlannedAction {
    PlannedAction::new(
        name("place"),
        &[name("cup1"), name("table1")],
        [10, 20],
        [15, 1000],
        [10, 15],
    )
    .unwrap()
    .with_placement(
        name("table1"),
        [27, 33, 14, 20],
        Pose {
            translation: [0.8, 0.42, 0.7],
            rotation: [0.0, 0.0, 0.0, 1.0],
        },
    )
}

pub fn filled_plan() -> PlanMessage {
    let mut p = PlanMessage::new(FP, 3, 7);
    p.incarnation = 0x1122_3344_5566_7788;
    p.push(filled_action()).unwrap();
    p
}

pub fn filled_feedback() -> ActionFeedback {
    ActionFeedback::new(
        FP,
        0x1122_3344_5566_7788,
        3,
        0,
        FeedbackKind::Succeeded,
        -5,
        123_456_789,
    )
    .with_seq(6)
}

pub fn filled_status() -> PlannerStatus {
    let mut s = PlannerStatus::new(FP, 9, PlannerState::Executing);
    s.plan_id = 3;
    s.last_latency_us = 1500;
    s.last_planning_us = 1200;
    s.observations = 100;
    s.replans = 4;
    s.plans_kept = 96;
    s.rejected = 1;
    s.incarnation = 0x1122_3344_5566_7788;
    s.dropped = 70;
    s.out_of_order = 2;
    s.stale = 5;
    s.clock_skew_us = -1234;
    s.control = 1;
    s.latency_p50_us = 1400;
    s.latency_p99_us = 2600;
    s.latency_plans = 100;
    s.search_permille = 800;
    s.set_reason("kept plan 3");
    s
}
