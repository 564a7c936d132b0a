//! In-process iceoryx2 round trips through [`Outbox`] / [`Inbox`], each test in its own
//! isolated config (unique prefix), its shared-memory files removed afterwards.

mod common;

use std::time::{Duration, Instant};

use common::*;
use iceoryx2::prelude::*;
use spatula_ipc::services::{config_with_prefix, node, remove_shm_files, unique_prefix};
use spatula_ipc::*;

const ROBOT: &str = "r1";

/// A unique prefix and its config; removes `/dev/shm/<prefix>*` when dropped (declare it first
/// so that it is dropped after every node and port of the test).
struct Isolated {
    prefix: String,
    config: Config,
}

impl Isolated {
    fn new(tag: &str) -> Self {
        set_log_level(LogLevel::Error);
        let prefix = unique_prefix(tag);
        let config = config_with_prefix(&prefix).unwrap();
        Isolated { prefix, config }
    }
}

impl Drop for Isolated {
    fn drop(&mut self) {
        let _ = remove_shm_files(&self.prefix);
    }
}

#[test]
fn observations_cross_threads_through_a_waitset() {
    let iso = Isolated::new("ws");
    {
        let planner = node("planner", &iso.config).unwrap();
        let inbox = Inbox::<Observation>::open(&planner, ROBOT).unwrap();
        let waitset = WaitSetBuilder::new().create::<Transport>().unwrap();
        let guard = waitset.attach_notification(inbox.listener()).unwrap();

        let config = iso.config.clone();
        let sender = std::thread::spawn(move || {
            let perception = node("perception", &config).unwrap();
            let outbox = Outbox::<Observation>::open(&perception, ROBOT).unwrap();
            for seq in 1..=3 {
                let mut o = filled_observation();
                o.seq = seq;
                assert_eq!(outbox.send(&o).unwrap(), 1);
                std::thread::sleep(Duration::from_millis(20));
            }
        });

        let mut got = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(10);
        while got.len() < 3 && Instant::now() < deadline {
            waitset
                .wait_and_process_once_with_timeout(
                    |id| {
                        assert!(id.has_event_from(&guard));
                        inbox.drain_checked(FP, |o| got.push(*o.unwrap())).unwrap();
                        CallbackProgression::Continue
                    },
                    Duration::from_secs(1),
                )
                .unwrap();
        }
        sender.join().unwrap();
        assert_eq!(got.iter().map(|o| o.seq).collect::<Vec<_>>(), [1, 2, 3]);
        let mut want = filled_observation();
        want.seq = 3;
        assert_eq!(bytemuck::bytes_of(&got[2]), bytemuck::bytes_of(&want));
    }
}

fn round_trip<T: Message + PartialEq>(node: &Node<Transport>, msg: T) {
    let inbox = Inbox::<T>::open(node, ROBOT).unwrap();
    let outbox = Outbox::<T>::open(node, ROBOT).unwrap();
    assert_eq!(outbox.send(&msg).unwrap(), 1);
    let mut got = Vec::new();
    assert_eq!(
        inbox.drain_checked(FP, |m| got.push(*m.unwrap())).unwrap(),
        1
    );
    assert_eq!(got, [msg]);
    // drained: nothing left, events consumed
    assert_eq!(inbox.drain(|_| panic!("drained twice")).unwrap(), 0);
}

#[test]
fn every_topic_round_trips() {
    let iso = Isolated::new("all");
    {
        let n = node("all", &iso.config).unwrap();
        round_trip(&n, filled_observation());
        round_trip(&n, filled_goal());
        round_trip(&n, filled_plan());
        round_trip(&n, filled_feedback());
        round_trip(&n, filled_status());
    }
}

/// A plan of `n` actions, as made from an empty message.
fn plan_of(id: u64, n: usize) -> PlanMessage {
    let mut p = PlanMessage::new(FP, id, 7);
    for _ in 0..n {
        p.push(filled_action()).unwrap();
    }
    p
}

#[test]
fn plans_written_in_loaned_samples_are_whole_whatever_the_chunk_held() {
    let iso = Isolated::new("loan");
    {
        let n = node("loan", &iso.config).unwrap();
        let inbox = Inbox::<PlanMessage>::open(&n, ROBOT).unwrap();
        let outbox = Outbox::<PlanMessage>::open(&n, ROBOT).unwrap();
        // Long and short plans in turn, more than the segment has chunks, so that chunks are
        // loaned again over a longer plan; and one sent by copy in between (its chunk is
        // zeroed whole when loaned next).
        let sizes = [limits::MAX_ACTIONS, 1, 7, 0, 3, limits::MAX_ACTIONS, 2];
        for round in 0..6u64 {
            for (k, &size) in sizes.iter().enumerate() {
                let id = round * 100 + k as u64;
                let want = plan_of(id, size);
                if round == 3 && k == 2 {
                    let mut odd = want;
                    odd.actions[limits::MAX_ACTIONS - 1] = filled_action();
                    outbox.send(&odd).unwrap();
                } else {
                    let mut loan = outbox.loan(PlanMessage::clear).unwrap();
                    assert_eq!(
                        bytemuck::bytes_of(loan.payload()),
                        bytemuck::bytes_of(&PlanMessage::new(0, 0, 0)),
                        "a loaned plan is empty, all zeros"
                    );
                    let msg = loan.payload_mut();
                    msg.head(FP, id, 7);
                    for _ in 0..size {
                        msg.push(filled_action()).unwrap();
                    }
                    loan.send().unwrap();
                    outbox.notify().unwrap();
                }
                let mut got = Vec::new();
                inbox.drain(|p| got.push(*p)).unwrap();
                assert_eq!(got.len(), 1);
                if !(round == 3 && k == 2) {
                    assert_eq!(bytemuck::bytes_of(&got[0]), bytemuck::bytes_of(&want));
                }
            }
        }
    }
}

#[test]
fn a_late_subscriber_gets_the_latched_plan() {
    let iso = Isolated::new("latch");
    {
        let n = node("latch", &iso.config).unwrap();
        let outbox = Outbox::<PlanMessage>::open(&n, ROBOT).unwrap();
        let mut old = filled_plan();
        old.plan_id = 1;
        assert_eq!(outbox.send(&old).unwrap(), 0, "nobody listens yet");
        let plan = filled_plan();
        outbox.send(&plan).unwrap();
        let inbox = Inbox::<PlanMessage>::open(&n, ROBOT).unwrap();
        outbox.update_connections().unwrap();
        let mut got = Vec::new();
        inbox.drain(|p| got.push(p.plan_id)).unwrap();
        assert_eq!(got, [plan.plan_id], "history 1: only the newest plan");
    }
}

#[test]
fn observations_overflow_to_the_newest() {
    let iso = Isolated::new("ovf");
    {
        let n = node("ovf", &iso.config).unwrap();
        let inbox = Inbox::<Observation>::open(&n, ROBOT).unwrap();
        let outbox = Outbox::<Observation>::open(&n, ROBOT).unwrap();
        for seq in 1..=10 {
            let mut o = filled_observation();
            o.seq = seq;
            outbox.send(&o).unwrap();
        }
        let mut got = Vec::new();
        inbox.drain(|o| got.push(o.seq)).unwrap();
        assert_eq!(got, [7, 8, 9, 10], "buffer 4, safe overflow");
    }
}

#[test]
fn goals_are_buffered_up_to_16() {
    let iso = Isolated::new("goals");
    {
        let n = node("goals", &iso.config).unwrap();
        let inbox = Inbox::<GoalRequest>::open(&n, ROBOT).unwrap();
        let outbox = Outbox::<GoalRequest>::open(&n, ROBOT).unwrap();
        for id in 1..=16 {
            outbox.send(&GoalRequest::withdraw(FP, id)).unwrap();
        }
        let mut got = Vec::new();
        inbox.drain(|g| got.push(g.id)).unwrap();
        assert_eq!(got, (1..=16).collect::<Vec<_>>());
    }
}

#[test]
fn messages_of_another_domain_are_flagged() {
    let iso = Isolated::new("fp");
    {
        let n = node("fp", &iso.config).unwrap();
        let inbox = Inbox::<ActionFeedback>::open(&n, ROBOT).unwrap();
        let outbox = Outbox::<ActionFeedback>::open(&n, ROBOT).unwrap();
        let mut other = filled_feedback();
        other.fingerprint = 99;
        outbox.send(&other).unwrap();
        outbox.send(&filled_feedback()).unwrap();
        let mut got = Vec::new();
        inbox
            .drain_checked(FP, |r| got.push(r.map(|f| f.fingerprint)))
            .unwrap();
        assert_eq!(
            got,
            [
                Err(MessageError::WrongFingerprint {
                    expected: FP,
                    found: 99
                }),
                Ok(FP)
            ]
        );
    }
}

#[test]
fn prefixes_isolate_robots_and_tests() {
    let a = Isolated::new("iso_a");
    let b = Isolated::new("iso_b");
    {
        let na = node("a", &a.config).unwrap();
        let nb = node("b", &b.config).unwrap();
        let inbox_b = Inbox::<PlannerStatus>::open(&nb, ROBOT).unwrap();
        let inbox_a = Inbox::<PlannerStatus>::open(&na, ROBOT).unwrap();
        let outbox_a = Outbox::<PlannerStatus>::open(&na, ROBOT).unwrap();
        assert_eq!(outbox_a.send(&filled_status()).unwrap(), 1);
        assert_eq!(inbox_b.drain(|_| {}).unwrap(), 0);
        assert_eq!(inbox_a.drain(|_| {}).unwrap(), 1);
        // and robots under one prefix are apart too
        let inbox_r2 = Inbox::<PlannerStatus>::open(&na, "r2").unwrap();
        outbox_a.send(&filled_status()).unwrap();
        assert_eq!(inbox_r2.drain(|_| {}).unwrap(), 0);
    }
}

/// Same layout, another type name: what a peer built against an older layout looks like.
#[repr(C)]
#[derive(Clone, Copy, Debug, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_PlannerStatus_v0")]
struct OldStatus(PlannerStatus);

impl Message for OldStatus {
    const TOPIC: Topic = Topic::Status;
    fn validate(&self, fp: u64) -> Result<(), MessageError> {
        self.0.validate(fp)
    }
}

#[test]
fn another_type_name_is_refused() {
    let iso = Isolated::new("tn");
    {
        let n = node("tn", &iso.config).unwrap();
        let _current = Outbox::<PlannerStatus>::open(&n, ROBOT).unwrap();
        let err = Inbox::<OldStatus>::open(&n, ROBOT).err().unwrap();
        assert!(
            matches!(err, IpcError::PubSubService { .. }),
            "unexpected {err}"
        );
        assert!(err.to_string().contains("IncompatibleTypes"), "{err}");
    }
}

#[test]
fn names_and_prefixes_are_checked() {
    assert_eq!(
        Topic::Observation.service_path("pr2-a").unwrap(),
        "spatula/pr2-a/observation"
    );
    let paths: Vec<String> = Topic::ALL
        .iter()
        .map(|t| t.service_path("g5").unwrap())
        .collect();
    assert_eq!(
        paths,
        [
            "spatula/g5/observation",
            "spatula/g5/goal",
            "spatula/g5/plan",
            "spatula/g5/feedback",
            "spatula/g5/status"
        ]
    );
    for bad in ["", "a/b", "r 1", &"x".repeat(65)] {
        assert!(matches!(
            Topic::Goal.service_name(bad),
            Err(IpcError::BadRobotName(_))
        ));
    }
    assert!(matches!(
        config_with_prefix("a/b"),
        Err(IpcError::BadPrefix(_))
    ));
    assert!(matches!(
        config_with_prefix(""),
        Err(IpcError::BadPrefix(_))
    ));
    assert_ne!(unique_prefix("t"), unique_prefix("t"));
    let cfg = config_with_prefix("spatula_r1_").unwrap();
    assert_eq!(cfg.global.prefix.as_bytes(), b"spatula_r1_");
}

fn files_with_prefix(dir: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![std::path::PathBuf::from(dir)];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().is_dir() {
                stack.push(e.path());
            } else if name.starts_with(prefix) {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn a_clean_shutdown_leaves_only_the_node_counter_which_cleanup_removes() {
    let iso = Isolated::new("clean");
    {
        let n = node("clean", &iso.config).unwrap();
        let inbox = Inbox::<Observation>::open(&n, ROBOT).unwrap();
        let outbox = Outbox::<Observation>::open(&n, ROBOT).unwrap();
        outbox.send(&filled_observation()).unwrap();
        assert_eq!(inbox.drain(|_| {}).unwrap(), 1);
        assert!(files_with_prefix("/dev/shm", &iso.prefix).len() > 1);
    }
    let left = files_with_prefix("/dev/shm", &iso.prefix);
    assert!(
        left.iter().all(|f| f.ends_with("global_mgmt")),
        "left behind: {left:?}"
    );
    assert!(files_with_prefix("/tmp/iceoryx2", &iso.prefix).is_empty());
    assert_eq!(remove_shm_files(&iso.prefix).unwrap(), left.len());
    assert!(files_with_prefix("/dev/shm", &iso.prefix).is_empty());
}

/// Pins an iceoryx2 behaviour peers must know: a sample that was sent but not yet received
/// goes away with its publisher (keep an [`Outbox`] alive until the receivers have read).
#[test]
fn unread_samples_vanish_with_their_publisher() {
    let iso = Isolated::new("vanish");
    {
        let n = node("vanish", &iso.config).unwrap();
        let inbox = Inbox::<ActionFeedback>::open(&n, ROBOT).unwrap();
        {
            let outbox = Outbox::<ActionFeedback>::open(&n, ROBOT).unwrap();
            assert_eq!(outbox.send(&filled_feedback()).unwrap(), 1);
        }
        assert_eq!(inbox.drain(|_| {}).unwrap(), 0);
    }
}
