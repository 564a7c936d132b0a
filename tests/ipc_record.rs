//! The flight recorder (`serve --record`, `spatula replay`): a recorded demo read back by
//! Foxglove's own `mcap` reader (Python, the test venv) agrees with the planner's counters and
//! validates against its schemas, the scene against Foxglove's published one; replayed, it gives
//! the same plans, and with one feedback message changed it differs; a planner killed with
//! SIGKILL mid-recording leaves a file readable up to its last chunk; a size limit rolls over.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use serde_json::Value;

use crate::ipc_util::*;
use crate::util::{root, BIN};

const SECS: fn(u64) -> Duration = Duration::from_secs;

/// A scratch folder of this test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("spatula-record-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("scratch folder");
        Scratch(d)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `tests/python/recording.py WHAT ARGS...` in the test venv: its JSON line.
fn recording_py(what: &str, args: &[&Path]) -> Value {
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    let out = Command::new(python)
        .arg(root().join("tests/python/recording.py"))
        .arg(what)
        .args(args)
        .output()
        .expect("run recording.py");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "recording.py {what} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// `spatula replay ARGS...`: exit code and stdout.
fn replay(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN)
        .arg("replay")
        .args(args)
        .output()
        .expect("run spatula replay");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap_or(-1), text)
}

fn count(v: &Value, topic: &str) -> u64 {
    v[topic].as_u64().unwrap_or(0)
}

#[test]
fn ipc_record_a_demo_reads_back_in_foxgloves_reader_and_replays_the_same() {
    let dir = Scratch::new("demo");
    let run = dir.file("run.mcap");
    let run_s = run.to_string_lossy().into_owned();
    let mut bus = Bus::new("recdemo");
    let args: Vec<String> = [
        "demo",
        "--fail",
        "pick(knife1, table1)",
        "--timeout-ms",
        "25000",
        "--record",
        run_s.as_str(),
    ]
    .map(String::from)
    .to_vec();
    let d = bus.spatula("demo", &args);
    let status = bus.proc(d).wait_exit(SECS(30));
    bus.proc(d).wait_output(SECS(5));
    let log = bus.proc(d).log();
    assert!(
        status.is_some_and(|s| s.success()),
        "demo: {status:?}\n{log}"
    );

    // Read by Foxglove's reader; every message valid against its channel's schema, and the
    // scene's read into Foxglove's published protobuf definition of SceneUpdate.
    let s = recording_py("summary", &[&run, Path::new("--check")]);
    let t = |suffix: &str| format!("/spatula/demo/{suffix}");
    assert_eq!(s["statistics"], s["counted"], "{s}");
    for suffix in [
        "observation",
        "goal",
        "feedback",
        "plan",
        "status",
        "session",
    ] {
        assert_eq!(s["schemas"][t(suffix)][1], "jsonschema", "{s}");
        assert_eq!(s["schemas"][t(suffix)][2], "json", "{s}");
    }
    assert_eq!(s["schemas"][t("scene")][0], "foxglove.SceneUpdate", "{s}");
    assert!(count(&s["counted"], &t("scene")) > 0, "{s}");
    assert_eq!(
        s["attachments"],
        serde_json::json!([
            "examples/domains/g5.spl",
            "examples/domains/layout-right.spl",
            "examples/domains/exp1.spl"
        ])
    );
    let meta = &s["metadata"];
    let fp = fingerprint_of(&exp1());
    assert_eq!(meta["spatula"]["fingerprint"], format!("{fp:#018x}"), "{s}");
    assert_eq!(meta["recorder"]["dropped"], "0", "{s}");
    assert_eq!(s["last_status"]["recorder_dropped"], 0, "{s}");

    // The counts agree with the planner's last status, and with what perception sent.
    let last = &s["last_status"];
    let obs = count(&s["accepted"], &t("observation"));
    assert_eq!(last["observations"].as_u64(), Some(obs), "{s}");
    let refused: u64 = ["observation", "goal", "feedback"]
        .iter()
        .map(|x| count(&s["refused"], &t(x)))
        .sum();
    assert_eq!(last["rejected"].as_u64(), Some(refused), "{s}");
    let plans = count(&s["counted"], &t("plan"));
    assert_eq!(last["replans"].as_u64().map(|r| r + 1), Some(plans), "{s}");
    let sent: u64 = log
        .lines()
        .find_map(|l| l.split("[perception] stopped: published ").nth(1))
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("perception's count:\n{log}"));
    let taken = count(&s["counted"], &t("observation")) + last["dropped"].as_u64().unwrap_or(0);
    // The demo stops its processes together: perception may send one more after the planner
    // stopped reading.
    assert!(
        taken == sent || taken + 1 == sent,
        "taken {taken}, sent {sent}: {s}"
    );

    // Replayed through the session code: the same plans.
    let (code, out) = replay(&[&run_s]);
    assert_eq!(code, 0, "{out}");
    assert_eq!(out.trim(), format!("same: {plans} plans"));
    // With the files named, the same; --json prints each plan; --until stops early.
    let files: Vec<String> = exp1()
        .iter()
        .map(|f| f.to_string_lossy().into_owned())
        .collect();
    let mut with_files = vec![run_s.as_str()];
    with_files.extend(files.iter().map(String::as_str));
    with_files.push("--json");
    let (code, out) = replay(&with_files);
    assert_eq!(code, 0, "{out}");
    let printed = out.lines().filter(|l| l.starts_with('{')).count() as u64;
    assert_eq!(printed, plans, "{out}");
    let (code, out) = replay(&[&run_s, "--until", "0"]);
    assert_eq!((code, out.trim()), (0, "same: 0 plans"), "{out}");

    // Another domain's files: refused, both fingerprints named.
    let pr2 = crate::util::domain("pr2").to_string_lossy().into_owned();
    let exp4 = crate::util::domain("exp4").to_string_lossy().into_owned();
    let (code, out) = replay(&[&run_s, &pr2, &exp4]);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains(&format!("{fp:#018x}")), "{out}");

    // One feedback message changed (an action that succeeded said to have failed): differs.
    let altered = dir.file("altered.mcap");
    let changed = recording_py("alter", &[&run, &altered]);
    assert!(changed["record"].is_u64(), "{changed}");
    let (code, out) = replay(&[&altered.to_string_lossy()]);
    assert_eq!(code, 1, "{out}");
    assert!(out.starts_with("differs at record"), "{out}");
    assert!(
        out.contains("recorded") && out.contains("replayed"),
        "{out}"
    );
}

/// Starts serve with `--record FILE EXTRA...` and perception at `rate` Hz on a fresh bus.
fn record_busy(bus: &mut Bus, file: &Path, rate: &str, extra: &[&str]) -> usize {
    let files = exp1();
    let file = file.to_string_lossy().into_owned();
    let mut args = vec!["--record", file.as_str()];
    args.extend_from_slice(extra);
    let serve = bus.serve(&files, &args);
    bus.sim("perception", &files, &["--rate", rate]);
    serve
}

#[test]
fn ipc_record_a_planner_killed_mid_recording_leaves_a_readable_file() {
    let dir = Scratch::new("kill9");
    let run = dir.file("run.mcap");
    let mut bus = Bus::new("reckill");
    let serve = record_busy(&mut bus, &run, "300", &[]);
    // Several chunks written: a few hundred kB.
    let grown = (0..100).any(|_| {
        std::thread::sleep(Duration::from_millis(100));
        std::fs::metadata(&run).is_ok_and(|m| m.len() > 300_000)
    });
    assert!(grown, "the recording did not grow:\n{}", bus.logs());
    bus.proc(serve).kill9();
    let s = recording_py("stream", &[&run]);
    assert_eq!(s["complete"], false, "{s}");
    assert!(s["messages"].as_u64().unwrap_or(0) > 100, "{s}");
    let (code, out) = replay(&[&run.to_string_lossy()]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("cut short") && out.contains("same: 1 plans"),
        "{out}"
    );
}

#[test]
fn ipc_record_a_size_limit_rolls_over_to_numbered_files() {
    let dir = Scratch::new("roll");
    let run = dir.file("run.mcap");
    let mut bus = Bus::new("recroll");
    let serve = record_busy(&mut bus, &run, "500", &["--record-max-mib", "1"]);
    let second = dir.file("run.1.mcap");
    let rolled = (0..200).any(|_| {
        std::thread::sleep(Duration::from_millis(100));
        std::fs::metadata(&second).is_ok_and(|m| m.len() > 100_000)
    });
    assert!(rolled, "no second file:\n{}", bus.logs());
    let (status, _) = bus.proc(serve).terminate();
    assert!(status.is_some_and(|s| s.success()), "{}", bus.logs());
    // Read, not validated (the demo's test validates; thousands of messages take long).
    let first = recording_py("summary", &[&run]);
    let size = std::fs::metadata(&run).map_or(0, |m| m.len());
    assert!(size <= 1 << 20, "{size} bytes");
    assert_eq!(first["metadata"]["spatula"]["part"], "0", "{first}");
    let next = recording_py("summary", &[&second]);
    assert_eq!(next["metadata"]["spatula"]["part"], "1", "{next}");
    assert!(next["attachments"].as_array().is_some_and(|a| a.len() == 3));
    let (code, out) = replay(&[&run.to_string_lossy()]);
    assert_eq!((code, out.trim()), (0, "same: 1 plans"), "{out}");
}
