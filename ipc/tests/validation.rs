//! Every fault `validate` knows, for each message: typed, and saying where.

mod common;

use common::*;
use spatula_ipc::limits::*;
use spatula_ipc::*;

fn not_utf8() -> Name {
    let mut n = Name::EMPTY;
    n.0[..3].copy_from_slice(&[b'a', 0xc3, 0x28]);
    n
}

fn not_zero_padded() -> Name {
    let mut n = name("cup");
    n.0[10] = b'z';
    n
}

#[test]
fn filled_messages_are_valid() {
    filled_observation().validate(FP).unwrap();
    filled_goal().validate(FP).unwrap();
    filled_plan().validate(FP).unwrap();
    filled_feedback().validate(FP).unwrap();
    filled_status().validate(FP).unwrap();
    GoalRequest::withdraw(FP, 42).validate(FP).unwrap();
}

#[test]
fn wrong_fingerprint_everywhere() {
    let e = MessageError::WrongFingerprint {
        expected: 1,
        found: FP,
    };
    assert_eq!(filled_observation().validate(1), Err(e.clone()));
    assert_eq!(filled_goal().validate(1), Err(e.clone()));
    assert_eq!(filled_plan().validate(1), Err(e.clone()));
    assert_eq!(filled_feedback().validate(1), Err(e.clone()));
    assert_eq!(filled_status().validate(1), Err(e.clone()));
    assert_eq!(
        e.to_string(),
        "fingerprint 0x0123456789abcdef is not this domain's 0x0000000000000001"
    );
}

#[test]
fn observation_faults() {
    let ok = filled_observation();
    let check = |f: &dyn Fn(&mut Observation), want: MessageError| {
        let mut o = ok;
        f(&mut o);
        assert_eq!(o.validate(FP), Err(want));
    };
    check(
        &|o| o.frame = 2,
        MessageError::BadEnum {
            field: "frame",
            index: 0,
            value: 2,
        },
    );
    check(
        &|o| o.n_objects = MAX_OBJECTS as u32 + 1,
        MessageError::TooMany {
            field: "n_objects",
            index: 0,
            count: 33,
            max: 32,
        },
    );
    check(
        &|o| o.support = Name::EMPTY,
        MessageError::EmptyName {
            field: "support",
            index: 0,
        },
    );
    check(
        &|o| o.support = not_utf8(),
        MessageError::NotUtf8 {
            field: "support",
            index: 0,
        },
    );
    check(
        &|o| o.support = not_zero_padded(),
        MessageError::NotZeroPadded {
            field: "support",
            index: 0,
        },
    );
    check(
        &|o| o.support_in_robot.translation[2] = f64::NAN,
        MessageError::NotFinite {
            field: "support_in_robot.translation",
            index: 0,
        },
    );
    check(
        &|o| o.support_in_robot = bytemuck::Zeroable::zeroed(),
        MessageError::NotUnitQuaternion {
            field: "support_in_robot.rotation",
            index: 0,
            norm: 0.0,
        },
    );
    // an unknown (all-zero) support pose is fine with poses in the support frame
    let mut o = ok;
    o.frame = 0;
    o.support_in_robot = bytemuck::Zeroable::zeroed();
    o.validate(FP).unwrap();

    // faults in objects[1]
    let mut two = ok;
    let mut second = filled_object();
    second.name = name("knife1");
    two.push(second).unwrap();
    two.validate(FP).unwrap();
    let check1 = |f: &dyn Fn(&mut ObservedObject), want: MessageError| {
        let mut o = two;
        f(&mut o.objects[1]);
        assert_eq!(o.validate(FP), Err(want));
    };
    check1(
        &|x| x.name = Name::EMPTY,
        MessageError::EmptyName {
            field: "objects.name",
            index: 1,
        },
    );
    check1(
        &|x| x.concept = not_utf8(),
        MessageError::NotUtf8 {
            field: "objects.concept",
            index: 1,
        },
    );
    check1(
        &|x| x.name = name("fork1"),
        MessageError::DuplicateName {
            field: "objects.name",
            index: 1,
        },
    );
    check1(
        &|x| x.pose.translation[0] = f64::INFINITY,
        MessageError::NotFinite {
            field: "objects.pose.translation",
            index: 1,
        },
    );
    check1(
        &|x| x.pose.rotation[3] = f64::NEG_INFINITY,
        MessageError::NotFinite {
            field: "objects.pose.rotation",
            index: 1,
        },
    );
    check1(
        &|x| x.pose.rotation = [0.0, 0.0, 0.0, 2.0],
        MessageError::NotUnitQuaternion {
            field: "objects.pose.rotation",
            index: 1,
            norm: 2.0,
        },
    );
    check1(
        &|x| x.size[1] = f64::NAN,
        MessageError::NotFinite {
            field: "objects.size",
            index: 1,
        },
    );
    check1(
        &|x| x.size[0] = -0.01,
        MessageError::Negative {
            field: "objects.size",
            index: 1,
        },
    );
    // entries past n_objects are not looked at
    let mut o = ok;
    o.objects[5].pose.translation[0] = f64::NAN;
    o.objects[5].name = not_utf8();
    o.validate(FP).unwrap();
    assert_eq!(o.objects().len(), 1);
    // push stops at the bound
    let mut full = Observation::new(FP, 0, 0, name("table1"));
    for i in 0..MAX_OBJECTS {
        let mut x = filled_object();
        x.name = name(&format!("o{i}"));
        full.push(x).unwrap();
    }
    full.validate(FP).unwrap();
    assert!(matches!(
        full.push(filled_object()),
        Err(MessageError::TooMany {
            count: 33,
            max: 32,
            ..
        })
    ));
    // an insane count does not make objects() panic
    full.n_objects = u32::MAX;
    assert_eq!(full.objects().len(), MAX_OBJECTS);
}

#[test]
fn goal_faults() {
    let ok = filled_goal();
    let check = |f: &dyn Fn(&mut GoalRequest), want: MessageError| {
        let mut g = ok;
        f(&mut g);
        assert_eq!(g.validate(FP), Err(want));
    };
    for op in [0, 3, u32::MAX] {
        check(
            &move |g| g.op = op,
            MessageError::BadEnum {
                field: "op",
                index: 0,
                value: op,
            },
        );
    }
    check(
        &|g| g.n_args = 5,
        MessageError::TooMany {
            field: "n_args",
            index: 0,
            count: 5,
            max: MAX_ARGS,
        },
    );
    check(
        &|g| g.predicate = Name::EMPTY,
        MessageError::EmptyName {
            field: "predicate",
            index: 0,
        },
    );
    check(
        &|g| g.args[1] = Name::EMPTY,
        MessageError::EmptyName {
            field: "args",
            index: 1,
        },
    );
    check(
        &|g| g.args[0] = not_zero_padded(),
        MessageError::NotZeroPadded {
            field: "args",
            index: 0,
        },
    );
    // a withdraw ignores predicate and args
    let mut w = GoalRequest::withdraw(FP, 42);
    w.predicate = not_utf8();
    w.validate(FP).unwrap();
    assert_eq!(w.op(), Ok(GoalOp::Withdraw));
    assert!(matches!(
        GoalRequest::add(FP, 1, name("p"), &[name("a"); 5]),
        Err(MessageError::TooMany { count: 5, .. })
    ));
}

#[test]
fn plan_faults() {
    let mut ok = filled_plan();
    let mut second = filled_action();
    second.name = name("pick");
    ok.push(second).unwrap();
    ok.validate(FP).unwrap();
    let check = |f: &dyn Fn(&mut PlannedAction), want: MessageError| {
        let mut p = ok;
        f(&mut p.actions[1]);
        assert_eq!(p.validate(FP), Err(want));
    };
    let mut p = ok;
    p.n_actions = MAX_ACTIONS as u32 + 1;
    assert_eq!(
        p.validate(FP),
        Err(MessageError::TooMany {
            field: "n_actions",
            index: 0,
            count: 65,
            max: 64
        })
    );
    check(
        &|a| a.name = Name::EMPTY,
        MessageError::EmptyName {
            field: "actions.name",
            index: 1,
        },
    );
    check(
        &|a| a.n_args = 9,
        MessageError::TooMany {
            field: "actions.n_args",
            index: 1,
            count: 9,
            max: MAX_ARGS,
        },
    );
    // actions[1].args[1]: flattened index 1 * MAX_ARGS + 1
    check(
        &|a| a.args[1] = not_utf8(),
        MessageError::NotUtf8 {
            field: "actions.args",
            index: MAX_ARGS + 1,
        },
    );
    check(
        &|a| a.start = [5, 4],
        MessageError::BadInterval {
            field: "actions.start",
            index: 1,
            lo: 5,
            hi: 4,
        },
    );
    check(
        &|a| a.end = [100, -1],
        MessageError::BadInterval {
            field: "actions.end",
            index: 1,
            lo: 100,
            hi: -1,
        },
    );
    check(
        &|a| a.scheduled = [3, 2],
        MessageError::BadInterval {
            field: "actions.scheduled",
            index: 1,
            lo: 3,
            hi: 2,
        },
    );
    check(
        &|a| a.has_placement = 2,
        MessageError::BadEnum {
            field: "actions.has_placement",
            index: 1,
            value: 2,
        },
    );
    check(
        &|a| a.support = Name::EMPTY,
        MessageError::EmptyName {
            field: "actions.support",
            index: 1,
        },
    );
    check(
        &|a| a.rect = [10, 9, 0, 1],
        MessageError::BadInterval {
            field: "actions.rect.x",
            index: 1,
            lo: 10,
            hi: 9,
        },
    );
    check(
        &|a| a.rect = [0, 1, 7, 6],
        MessageError::BadInterval {
            field: "actions.rect.y",
            index: 1,
            lo: 7,
            hi: 6,
        },
    );
    check(
        &|a| a.target_in_robot.translation[1] = f64::NAN,
        MessageError::NotFinite {
            field: "actions.target_in_robot.translation",
            index: 1,
        },
    );
    check(
        &|a| a.target_in_robot.rotation = [0.0; 4],
        MessageError::NotUnitQuaternion {
            field: "actions.target_in_robot.rotation",
            index: 1,
            norm: 0.0,
        },
    );
    // without a placement, support, rect and target are not looked at
    let mut p = ok;
    let a = &mut p.actions[1];
    a.has_placement = 0;
    a.support = not_utf8();
    a.rect = [5, 0, 5, 0];
    a.target_in_robot.rotation = [f64::NAN; 4];
    p.validate(FP).unwrap();
    // push stops at the bound
    let mut full = PlanMessage::new(FP, 1, 1);
    for _ in 0..MAX_ACTIONS {
        full.push(filled_action()).unwrap();
    }
    assert!(matches!(
        full.push(filled_action()),
        Err(MessageError::TooMany {
            field: "n_actions",
            count: 65,
            ..
        })
    ));
    assert!(matches!(
        PlannedAction::new(name("x"), &[name("a"); 5], [0, 0], [0, 0], [0, 0]),
        Err(MessageError::TooMany { count: 5, .. })
    ));
}

#[test]
fn feedback_faults() {
    let ok = filled_feedback();
    for kind in [0, 4] {
        let mut f = ok;
        f.kind = kind;
        assert_eq!(
            f.validate(FP),
            Err(MessageError::BadEnum {
                field: "kind",
                index: 0,
                value: kind
            })
        );
    }
    let mut f = ok;
    f.action = MAX_ACTIONS as u32;
    assert_eq!(
        f.validate(FP),
        Err(MessageError::IndexOutOfRange {
            field: "action",
            value: 64,
            len: 64
        })
    );
    f.action = MAX_ACTIONS as u32 - 1;
    f.validate(FP).unwrap();
    assert_eq!(ok.kind(), Ok(FeedbackKind::Succeeded));
}

#[test]
fn status_faults() {
    let ok = filled_status();
    for state in [0, 6] {
        let mut s = ok;
        s.state = state;
        assert_eq!(
            s.validate(FP),
            Err(MessageError::BadEnum {
                field: "state",
                index: 0,
                value: state
            })
        );
    }
    let mut s = ok;
    s.last_reason.0[0] = 0xff;
    assert_eq!(
        s.validate(FP),
        Err(MessageError::NotUtf8 {
            field: "last_reason",
            index: 0
        })
    );
    let mut s = ok;
    s.last_reason.0[REASON_LEN - 1] = b'!';
    assert_eq!(
        s.validate(FP),
        Err(MessageError::NotZeroPadded {
            field: "last_reason",
            index: 0
        })
    );
    // a long reason is truncated at a char boundary and stays valid
    let mut s = ok;
    s.set_reason(&"é".repeat(REASON_LEN));
    s.validate(FP).unwrap();
    assert_eq!(s.last_reason.as_str().unwrap().len(), REASON_LEN);
    s.set_reason(&format!("x{}", "é".repeat(REASON_LEN)));
    assert_eq!(s.last_reason.as_str().unwrap().len(), REASON_LEN - 1);
    assert_eq!(ok.state(), Ok(PlannerState::Executing));
}

#[test]
fn errors_say_what_and_where() {
    let mut o = filled_observation();
    o.objects[0].size[0] = f64::NAN;
    let e = o.validate(FP).unwrap_err();
    assert_eq!(e.to_string(), "objects.size[0] is NaN or infinite");
    let e = Name::new(&"x".repeat(40)).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "name \"{}…\" is 40 bytes long, more than 32",
            "x".repeat(32)
        )
    );
}
