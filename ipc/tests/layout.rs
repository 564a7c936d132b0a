//! Golden layouts: size, alignment, field offsets, type names and the exact bytes of one filled
//! value of every wire type. Also writes them to `target/tmp/spatula-ipc-layout.json` for
//! `ipc/python/test_layout.py`.
//!
//! A failure here means the wire format changed: bump the `_v1` type names and the Python
//! mirrors, then update the literals.

mod common;

use core::mem::{align_of, offset_of, size_of};

use common::*;
use serde_json::{json, Map, Value};
use spatula_ipc::limits::*;
use spatula_ipc::*;

fn h(hex: &str) -> Vec<u8> {
    assert!(hex.len().is_multiple_of(2), "odd hex literal");
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn zeros(n: usize) -> Vec<u8> {
    vec![0; n]
}

/// Checks that the fragments lie at the fields' offsets, cover the type, and equal its bytes.
macro_rules! golden {
    ($t:ty, $value:expr, { $($field:ident : $bytes:expr),* $(,)? }) => {{
        let mut expected: Vec<u8> = Vec::new();
        $(
            assert_eq!(
                expected.len(),
                offset_of!($t, $field),
                "{}::{} is not where the golden bytes put it",
                stringify!($t),
                stringify!($field)
            );
            expected.extend($bytes);
        )*
        assert_eq!(expected.len(), size_of::<$t>(), "{} size", stringify!($t));
        let value: $t = $value;
        let actual = bytemuck::bytes_of(&value);
        assert_eq!(hex(actual), hex(&expected), "{} bytes", stringify!($t));
        expected
    }};
}

fn pose_golden() -> Vec<u8> {
    golden!(Pose, filled_pose(), {
        translation: h("000000000000f03f00000000000004c0000000000000c03f"),
        rotation: h("00000000000000000000000000000000333333333333e33f9a9999999999e93f"),
    })
}

fn object_golden() -> Vec<u8> {
    golden!(ObservedObject, filled_object(), {
        name: h("666f726b31000000000000000000000000000000000000000000000000000000"),
        concept: h("666f726b00000000000000000000000000000000000000000000000000000000"),
        pose: h(concat!(
            "000000000000f03f00000000000004c0000000000000c03f0000000000000000",
            "0000000000000000333333333333e33f9a9999999999e93f",
        )),
        size: h("7b14ae47e17aa43f7b14ae47e17ac43f"),
    })
}

fn action_golden() -> Vec<u8> {
    golden!(PlannedAction, filled_action(), {
        name: h("706c616365000000000000000000000000000000000000000000000000000000"),
        args: h(concat!(
            "6375703100000000000000000000000000000000000000000000000000000000",
            "7461626c65310000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
        )),
        n_args: h("02000000"),
        has_placement: h("01000000"),
        start: h("0a000000000000001400000000000000"),
        end: h("0f00000000000000e803000000000000"),
        scheduled: h("0a000000000000000f00000000000000"),
        support: h("7461626c65310000000000000000000000000000000000000000000000000000"),
        rect: h("1b0000000000000021000000000000000e000000000000001400000000000000"),
        target_in_robot: h(concat!(
            "9a9999999999e93fe17a14ae47e1da3f666666666666e63f0000000000000000",
            "00000000000000000000000000000000000000000000f03f",
        )),
    })
}

#[test]
fn pose_layout() {
    assert_eq!((size_of::<Pose>(), align_of::<Pose>()), (56, 8));
    pose_golden();
}

#[test]
fn observed_object_layout() {
    assert_eq!(
        (size_of::<ObservedObject>(), align_of::<ObservedObject>()),
        (136, 8)
    );
    let bytes = object_golden();
    assert_eq!(bytes[64..120], pose_golden()[..]);
}

#[test]
fn observation_layout() {
    assert_eq!(
        (size_of::<Observation>(), align_of::<Observation>()),
        (4472, 8)
    );
    golden!(Observation, filled_observation(), {
        fingerprint: h("efcdab8967452301"),
        seq: h("0700000000000000"),
        capture_ns: h("01ca9a3b00000000"),
        support: h("7461626c65310000000000000000000000000000000000000000000000000000"),
        frame: h("01000000"),
        n_objects: h("01000000"),
        support_in_robot: h(concat!(
            "000000000000e03f000000000000d03f000000000000e83f0000000000000000",
            "00000000000000000000000000000000000000000000f03f",
        )),
        objects: [object_golden(), zeros((MAX_OBJECTS - 1) * size_of::<ObservedObject>())].concat(),
    });
}

#[test]
fn goal_request_layout() {
    assert_eq!(
        (size_of::<GoalRequest>(), align_of::<GoalRequest>()),
        (192, 8)
    );
    golden!(GoalRequest, filled_goal(), {
        fingerprint: h("efcdab8967452301"),
        id: h("2a00000000000000"),
        seq: h("0500000000000000"),
        op: h("01000000"),
        n_args: h("02000000"),
        predicate: h("6f6e000000000000000000000000000000000000000000000000000000000000"),
        args: h(concat!(
            "6375703100000000000000000000000000000000000000000000000000000000",
            "7461626c65310000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
        )),
    });
}

#[test]
fn planned_action_layout() {
    assert_eq!(
        (size_of::<PlannedAction>(), align_of::<PlannedAction>()),
        (336, 8)
    );
    let bytes = action_golden();
    assert_eq!(
        bytes[280..],
        *bytemuck::bytes_of(&filled_action().target_in_robot),
        "the target pose is a Pose"
    );
}

#[test]
fn plan_message_layout() {
    assert_eq!(
        (size_of::<PlanMessage>(), align_of::<PlanMessage>()),
        (21544, 8)
    );
    golden!(PlanMessage, filled_plan(), {
        fingerprint: h("efcdab8967452301"),
        plan_id: h("0300000000000000"),
        observation_seq: h("0700000000000000"),
        n_actions: h("01000000"),
        _pad: h("00000000"),
        incarnation: h("8877665544332211"),
        actions: [action_golden(), zeros((MAX_ACTIONS - 1) * size_of::<PlannedAction>())].concat(),
    });
}

#[test]
fn action_feedback_layout() {
    assert_eq!(
        (size_of::<ActionFeedback>(), align_of::<ActionFeedback>()),
        (56, 8)
    );
    golden!(ActionFeedback, filled_feedback(), {
        fingerprint: h("efcdab8967452301"),
        incarnation: h("8877665544332211"),
        plan_id: h("0300000000000000"),
        seq: h("0600000000000000"),
        action: h("00000000"),
        kind: h("02000000"),
        time: h("fbffffffffffffff"),
        stamp_ns: h("15cd5b0700000000"),
    });
}

#[test]
fn planner_status_layout() {
    assert_eq!(
        (size_of::<PlannerStatus>(), align_of::<PlannerStatus>()),
        (312, 8)
    );
    golden!(PlannerStatus, filled_status(), {
        fingerprint: h("efcdab8967452301"),
        seq: h("0900000000000000"),
        state: h("03000000"),
        next_action: h("00000000"),
        plan_id: h("0300000000000000"),
        last_latency_us: h("dc05000000000000"),
        last_planning_us: h("b004000000000000"),
        observations: h("6400000000000000"),
        replans: h("0400000000000000"),
        plans_kept: h("6000000000000000"),
        rejected: h("0100000000000000"),
        incarnation: h("8877665544332211"),
        dropped: h("4600000000000000"),
        out_of_order: h("0200000000000000"),
        stale: h("0500000000000000"),
        clock_skew_us: h("2efbffffffffffff"),
        control: h("01000000"),
        recorder_dropped: h("00000000"),
        latency_p50_us: h("7805000000000000"),
        latency_p99_us: h("280a000000000000"),
        latency_plans: h("64000000"),
        search_permille: h("20030000"),
        last_reason: h(concat!(
            "6b65707420706c616e2033000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
            "0000000000000000000000000000000000000000000000000000000000000000",
        )),
    });
}

#[test]
fn names_and_text_layout() {
    assert_eq!((size_of::<Name>(), align_of::<Name>()), (NAME_LEN, 1));
    assert_eq!(
        (
            size_of::<Text<REASON_LEN>>(),
            align_of::<Text<REASON_LEN>>()
        ),
        (REASON_LEN, 1)
    );
    assert_eq!(
        hex(bytemuck::bytes_of(&name("fork1"))),
        "666f726b31000000000000000000000000000000000000000000000000000000"
    );
}

#[test]
fn type_names() {
    assert_eq!(
        <Observation as Message>::type_name(),
        "spatula_Observation_v1"
    );
    assert_eq!(
        <GoalRequest as Message>::type_name(),
        "spatula_GoalRequest_v2"
    );
    assert_eq!(
        <PlanMessage as Message>::type_name(),
        "spatula_PlanMessage_v2"
    );
    assert_eq!(
        <ActionFeedback as Message>::type_name(),
        "spatula_ActionFeedback_v3"
    );
    assert_eq!(
        <PlannerStatus as Message>::type_name(),
        "spatula_PlannerStatus_v5"
    );
}

macro_rules! offsets {
    ($t:ty, [$($field:ident),* $(,)?]) => {{
        #[allow(unused_mut)]
        let mut m = Map::new();
        $( m.insert(stringify!($field).to_string(), json!(offset_of!($t, $field))); )*
        json!({ "size": size_of::<$t>(), "align": align_of::<$t>(), "fields": Value::Object(m) })
    }};
}

/// Writes sizes, offsets, type names, limits and the filled values' bytes for the Python side.
#[test]
fn write_layout_json() {
    let mut structs = Map::new();
    structs.insert("Name".into(), offsets!(Name, []));
    structs.insert("Pose".into(), offsets!(Pose, [translation, rotation]));
    structs.insert(
        "ObservedObject".into(),
        offsets!(ObservedObject, [name, concept, pose, size]),
    );
    structs.insert(
        "Observation".into(),
        offsets!(
            Observation,
            [
                fingerprint,
                seq,
                capture_ns,
                support,
                frame,
                n_objects,
                support_in_robot,
                objects
            ]
        ),
    );
    structs.insert(
        "GoalRequest".into(),
        offsets!(
            GoalRequest,
            [fingerprint, id, seq, op, n_args, predicate, args]
        ),
    );
    structs.insert(
        "PlannedAction".into(),
        offsets!(
            PlannedAction,
            [
                name,
                args,
                n_args,
                has_placement,
                start,
                end,
                scheduled,
                support,
                rect,
                target_in_robot
            ]
        ),
    );
    structs.insert(
        "PlanMessage".into(),
        offsets!(
            PlanMessage,
            [
                fingerprint,
                plan_id,
                observation_seq,
                n_actions,
                _pad,
                incarnation,
                actions
            ]
        ),
    );
    structs.insert(
        "ActionFeedback".into(),
        offsets!(
            ActionFeedback,
            [
                fingerprint,
                incarnation,
                plan_id,
                seq,
                action,
                kind,
                time,
                stamp_ns
            ]
        ),
    );
    structs.insert(
        "PlannerStatus".into(),
        offsets!(
            PlannerStatus,
            [
                fingerprint,
                seq,
                state,
                next_action,
                plan_id,
                last_latency_us,
                last_planning_us,
                observations,
                replans,
                plans_kept,
                rejected,
                incarnation,
                dropped,
                out_of_order,
                stale,
                clock_skew_us,
                control,
                recorder_dropped,
                latency_p50_us,
                latency_p99_us,
                latency_plans,
                search_permille,
                last_reason
            ]
        ),
    );
    let type_names = json!({
        "Observation": <Observation as Message>::type_name(),
        "GoalRequest": <GoalRequest as Message>::type_name(),
        "PlanMessage": <PlanMessage as Message>::type_name(),
        "ActionFeedback": <ActionFeedback as Message>::type_name(),
        "PlannerStatus": <PlannerStatus as Message>::type_name(),
    });
    let golden = json!({
        "Pose": hex(bytemuck::bytes_of(&filled_pose())),
        "ObservedObject": hex(bytemuck::bytes_of(&filled_object())),
        "Observation": hex(bytemuck::bytes_of(&filled_observation())),
        "GoalRequest": hex(bytemuck::bytes_of(&filled_goal())),
        "PlannedAction": hex(bytemuck::bytes_of(&filled_action())),
        "PlanMessage": hex(bytemuck::bytes_of(&filled_plan())),
        "ActionFeedback": hex(bytemuck::bytes_of(&filled_feedback())),
        "PlannerStatus": hex(bytemuck::bytes_of(&filled_status())),
    });
    let mut qos = Map::new();
    for t in Topic::ALL {
        let q = t.qos();
        qos.insert(
            t.suffix().into(),
            json!({
                "enable_safe_overflow": q.enable_safe_overflow,
                "history_size": q.history_size,
                "subscriber_max_buffer_size": q.subscriber_max_buffer_size,
                "subscriber_max_borrowed_samples": q.subscriber_max_borrowed_samples,
                "max_publishers": q.max_publishers,
                "max_subscribers": q.max_subscribers,
                "max_nodes": q.max_nodes,
            }),
        );
    }
    let doc = json!({
        "limits": {
            "NAME_LEN": NAME_LEN,
            "MAX_OBJECTS": MAX_OBJECTS,
            "MAX_ARGS": MAX_ARGS,
            "MAX_ACTIONS": MAX_ACTIONS,
            "REASON_LEN": REASON_LEN,
        },
        "structs": Value::Object(structs),
        "type_names": type_names,
        "qos": Value::Object(qos),
        "golden": golden,
    });
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("spatula-ipc-layout.json");
    let text = serde_json::to_string_pretty(&doc).unwrap();
    std::fs::write(&path, text).unwrap();
    // The Python mirror must agree byte for byte (ipc/python/test_layout.py, ctypes only).
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/test_layout.py");
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    let out = std::process::Command::new(&python)
        .arg(&script)
        .env("SPATULA_IPC_LAYOUT", &path)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} for the Python layout check: {e}",
                python.display()
            )
        });
    assert!(
        out.status.success(),
        "the Python mirror disagrees with the Rust layouts:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
