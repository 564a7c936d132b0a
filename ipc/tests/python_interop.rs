//! Rust ↔ Python over iceoryx2: the Rust side publishes an [`Observation`], the Python peer
//! (`ipc/python/interop_peer.py`, ctypes mirrors from `spatula_msgs.py`) receives it in a
//! WaitSet, checks it, and answers with an [`ActionFeedback`].
//!
//! The interpreter (with the pinned `iceoryx2` wheel) comes from `spatula_testkit::python()`;
//! the test fails, saying what to install, when it cannot be had.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use iceoryx2::prelude::*;
use spatula_ipc::services::{config_with_prefix, node, remove_shm_files, unique_prefix};
use spatula_ipc::*;

#[test]
fn python_receives_an_observation_and_answers() {
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    set_log_level(LogLevel::Error);
    let prefix = unique_prefix("py");
    let config = config_with_prefix(&prefix).unwrap();
    let robot = "pyr";
    {
        let n = node("rust", &config).unwrap();
        let outbox = Outbox::<Observation>::open(&n, robot).unwrap();
        let inbox = Inbox::<ActionFeedback>::open(&n, robot).unwrap();
        let waitset = WaitSetBuilder::new().create::<Transport>().unwrap();
        let _guard = waitset.attach_notification(inbox.listener()).unwrap();

        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/interop_peer.py");
        let mut child = Command::new(&python)
            .args([script, &prefix, robot, &format!("{FP:#x}")])
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        assert_eq!(lines.next().unwrap().unwrap(), "ready");

        let mut obs = filled_observation();
        obs.seq = 77;
        outbox.send(&obs).unwrap();

        let mut got = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(10);
        while got.is_empty() && Instant::now() < deadline {
            waitset
                .wait_and_process_once_with_timeout(
                    |_| {
                        inbox.drain_checked(FP, |f| got.push(*f.unwrap())).unwrap();
                        CallbackProgression::Continue
                    },
                    Duration::from_millis(500),
                )
                .unwrap();
        }
        // acknowledge: the peer keeps its publisher (and so the sample) until it sees this
        obs.seq = 78;
        outbox.send(&obs).unwrap();
        let rest: Vec<String> = lines.map_while(Result::ok).collect();
        assert!(child.wait().unwrap().success(), "python peer: {rest:?}");
        assert_eq!(rest, ["ok"]);
        assert_eq!(got.len(), 1, "no feedback from python");
        assert_eq!(got[0].plan_id, 77);
        assert_eq!(got[0].time, 1);
        assert_eq!(got[0].kind(), Ok(FeedbackKind::Started));
    }
    let _ = remove_shm_files(&prefix);
}
