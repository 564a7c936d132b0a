//! End-to-end: `spatula serve` + `spatula-bridge` (+ `spatula sim perception` or observations
//! published by the test) on a unique iceoryx2 prefix, watched over Zenoh on loopback with
//! scouting off and a unique port per test.
//!
//! Needs the planner binary: `cargo build -p spatula` (`cargo test --workspace` builds it).
//! The Python test's interpreter (with the pinned `eclipse-zenoh`) comes from
//! `spatula_testkit::python()`.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;
use serde_json::Value;
use spatula_bridge_zenoh::read_domain;
use spatula_ipc::services::{config_with_prefix, node};
use spatula_ipc::{GoalRequest, Inbox, Name, Observation, ObservedObject, Outbox, Pose};
use zenoh::Wait;

const WAIT: Duration = Duration::from_secs(30);

fn fingerprint() -> u64 {
    read_domain(&domain_files())
        .expect("the example domain reads")
        .fingerprint
}

fn name(s: &str) -> Name {
    Name::new(s).expect("a short name")
}

fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// Table1 as perception would see it, with the fork's centre at `fork_x` metres (it is at
/// 0.26 in experiment 1) and the knife where the problem says; poses in the table's frame,
/// the table 60 cm ahead of the robot (as `spatula sim perception` has it).
fn table(fp: u64, seq: u64, fork_x: f64) -> Observation {
    let mut o = Observation::new(fp, seq, now_ns(), name("table1"));
    // Known, so that the plan's targets are in the robot frame.
    o.support_in_robot = Pose::from_xyz_yaw(0.6, -0.3, 0.7, 0.0);
    for (n, c, x) in [("fork1", "fork", fork_x), ("knife1", "knife", 0.34)] {
        o.push(ObservedObject::new(
            name(n),
            name(c),
            Pose::from_xyz_yaw(x, 0.18, 0.0, 0.0),
            0.04,
            0.16,
        ))
        .expect("room for two objects");
    }
    o
}

fn ids(plan: &Value) -> Vec<String> {
    plan["actions"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|x| x["id"].as_str().unwrap_or("?").to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// Checks a plan JSON against the shape of `spatula plan --json`.
fn check_plan_shape(plan: &Value) {
    assert_eq!(plan["status"], "plan", "{plan}");
    let actions = plan["actions"].as_array().expect("actions");
    assert!(!actions.is_empty(), "{plan}");
    for (i, a) in actions.iter().enumerate() {
        assert_eq!(a["id"], format!("a{}", i + 1), "{a}");
        assert!(
            ["pick", "place"].contains(&a["name"].as_str().unwrap_or("")),
            "{a}"
        );
        assert!(a["args"].as_array().is_some_and(|x| !x.is_empty()), "{a}");
        for k in ["start", "end"] {
            let b = a[k].as_array().expect("bounds");
            assert_eq!(b.len(), 2, "{a}");
            assert!(b[0].as_i64() <= b[1].as_i64(), "{a}");
        }
        let s = &plan["schedule"][format!("a{}", i + 1)];
        assert!(s["start"].as_i64() <= s["end"].as_i64(), "{plan}");
    }
    // The goal: the cup is placed on the table, somewhere definite.
    let cup = plan["placements"]
        .as_array()
        .expect("placements")
        .iter()
        .find(|p| p["object"] == "cup1" && p["support"] == "table1")
        .unwrap_or_else(|| panic!("no placement of cup1 on table1: {plan}"));
    assert!(cup["x1"].as_i64() <= cup["x2"].as_i64(), "{cup}");
    assert!(cup["y1"].as_i64() <= cup["y2"].as_i64(), "{cup}");
    assert_eq!(
        cup["target"]["translation"].as_array().map(Vec::len),
        Some(3)
    );
    assert_eq!(cup["target"]["rotation"].as_array().map(Vec::len), Some(4));
    let by = cup["action"].as_str().expect("action id");
    assert!(ids(plan).iter().any(|i| i == by), "{plan}");
}

fn check_status_shape(status: &Value) {
    for k in [
        "seq",
        "plan_id",
        "observations",
        "replans",
        "plans_kept",
        "rejected",
        "last_latency_us",
        "last_planning_us",
        "latency_p50_us",
        "latency_p99_us",
        "latency_plans",
        "search_permille",
    ] {
        assert!(status[k].is_u64(), "{k} in {status}");
    }
    assert!(status["last_reason"].is_string(), "{status}");
    assert!(
        ["idle", "planning", "executing", "done", "infeasible"]
            .contains(&status["state"].as_str().unwrap_or("")),
        "{status}"
    );
}

/// (a) Observations published into iceoryx2 make a new plan; a Rust Zenoh subscriber gets the
/// plan, the status and the (rate-limited) observations as JSON; the liveliness token is
/// there.
#[test]
fn rust_subscriber_gets_plan_status_and_observations() {
    let _serial = serial();
    let p = port(1);
    let mut rig = Rig::new("bz_rust", "rz_a");
    rig.planner();
    rig.bridge("bridge", p, &["--max-observation-hz", "5"]);
    let session = session_connecting_to(p);
    let plans = subscribe(&session, "spatula/rz_a/plan");
    let statuses = subscribe(&session, "spatula/rz_a/status");
    let observations = subscribe(&session, "spatula/rz_a/observation");

    // The plan made at start reaches a subscriber that joins later (re-put on matching).
    let first = wait_for(&mut rig, &plans, WAIT, "first plan", |_| true);
    check_plan_shape(&first);
    let first_id = first["plan_id"].as_u64().expect("plan_id");

    // The fork is seen 14 cm left of where the problem has it: a new plan follows.
    let fp = fingerprint();
    let iox = config_with_prefix(&rig.prefix).expect("prefix");
    let n = node("test_perception", &iox).expect("node");
    let out = Outbox::<Observation>::open(&n, "rz_a").expect("observation outbox");
    let started = Instant::now();
    let mut seq = 0;
    let mut got_obs: Vec<Value> = Vec::new();
    let mut plan2 = None;
    while started.elapsed() < WAIT
        && (plan2.is_none() || started.elapsed() < Duration::from_secs(3))
    {
        seq += 1;
        out.send(&table(fp, seq, 0.12)).expect("send");
        std::thread::sleep(Duration::from_millis(50)); // 20 Hz
        got_obs.extend(drain(&observations));
        if plan2.is_none() {
            plan2 = drain(&plans)
                .into_iter()
                .find(|p| p["plan_id"].as_u64() > Some(first_id));
        }
        rig.assert_running();
    }
    let elapsed = started.elapsed().as_secs_f64();
    let plan2 = plan2.unwrap_or_else(|| panic!("no new plan after the fork moved\n{}", rig.logs()));
    check_plan_shape(&plan2);
    assert!(plan2["observation_seq"].as_u64() > Some(0), "{plan2}");

    // The status names the new plan and counts the observations.
    let id2 = plan2["plan_id"].as_u64();
    let status = wait_for(&mut rig, &statuses, WAIT, "status of the new plan", |s| {
        s["plan_id"].as_u64() == id2 && s["observations"].as_u64() > Some(0)
    });
    check_status_shape(&status);
    assert_eq!(status["state"], "executing", "{status}");
    assert_eq!(status["rejected"], 0, "{status}");
    assert!(status["replans"].as_u64() >= Some(1), "{status}");

    // Observations: forwarded, at most 5 per second of the 20 sent.
    assert!(!got_obs.is_empty(), "no observation forwarded");
    let max = (elapsed * 5.0).ceil() as usize + 2;
    assert!(
        got_obs.len() <= max,
        "{} observations in {elapsed:.1} s, more than 5 Hz allows",
        got_obs.len()
    );
    let o = &got_obs[got_obs.len() - 1];
    assert_eq!(o["support"], "table1", "{o}");
    assert_eq!(o["frame"], "support", "{o}");
    let fork = o["objects"]
        .as_array()
        .and_then(|objs| objs.iter().find(|x| x["name"] == "fork1"))
        .unwrap_or_else(|| panic!("no fork1 in {o}"));
    assert_eq!(fork["concept"], "fork");
    assert_eq!(fork["size"], serde_json::json!([0.04, 0.16]));
    assert!((fork["pose"]["translation"][0].as_f64().unwrap_or(0.0) - 0.12).abs() < 1e-9);

    assert_eq!(alive_tokens(&session, "rz_a"), 1, "liveliness token");
    drop(session);
    let status = rig.stop("bridge");
    assert!(
        status.success(),
        "bridge exit on SIGTERM: {status}\n{}",
        rig.logs()
    );
}

/// (b) A Python subscriber (eclipse-zenoh 1.10.2) gets the plan and the status.
#[test]
fn python_subscriber_gets_plan_and_status() {
    let _serial = serial();
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    let p = port(2);
    let mut rig = Rig::new("bz_py", "rz_b");
    rig.planner();
    rig.perception(10);
    rig.bridge("bridge", p, &[]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/monitor.py");
    let out = Command::new(&python)
        .args([
            script,
            "--connect",
            &endpoint(p),
            "--robot",
            "rz_b",
            "--no-query",
            "--timeout",
            "30",
        ])
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "monitor.py: {}\nstdout: {stdout}\nstderr: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        rig.logs()
    );
    let lines: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l:?}: {e}")))
        .collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    let plan = lines
        .iter()
        .find(|v| v["status"] == "plan")
        .unwrap_or_else(|| panic!("no plan in {stdout}"));
    check_plan_shape(plan);
    let status = lines
        .iter()
        .find(|v| v.get("state").is_some())
        .unwrap_or_else(|| panic!("no status in {stdout}"));
    check_status_shape(status);
    // The first status may be the one of the planning run (published while it lasts).
    assert!(
        status["state"] == "executing" || status["state"] == "planning",
        "{status}"
    );
    rig.assert_running();
}

/// (c) The queryable answers with the current plan and status; a message with another
/// domain's fingerprint is refused, counted and not forwarded.
#[test]
fn queryable_answers_with_the_current_plan_and_status() {
    let _serial = serial();
    let p = port(3);
    let mut rig = Rig::new("bz_query", "rz_c");
    rig.planner();
    rig.bridge("bridge", p, &[]);
    let session = session_connecting_to(p);
    let until = Instant::now() + WAIT;
    let state = loop {
        if let Some(s) = query_state(&session, "rz_c") {
            if !s["plan"].is_null() && !s["status"].is_null() {
                break s;
            }
        }
        assert!(
            Instant::now() < until,
            "no plan and status from the queryable\n{}",
            rig.logs()
        );
        rig.assert_running();
        std::thread::sleep(Duration::from_millis(200));
    };
    check_plan_shape(&state["plan"]);
    check_status_shape(&state["status"]);
    assert_eq!(
        state["plan"]["plan_id"], state["status"]["plan_id"],
        "{state}"
    );
    assert_eq!(state["status"]["state"], "executing", "{state}");
    assert_eq!(state["bridge"]["rejected"], 0, "{state}");

    // An observation of another domain: refused by the bridge, not forwarded.
    let observations = subscribe(&session, "spatula/rz_c/observation");
    let iox = config_with_prefix(&rig.prefix).expect("prefix");
    let n = node("test_intruder", &iox).expect("node");
    let out = Outbox::<Observation>::open(&n, "rz_c").expect("outbox");
    out.send(&table(fingerprint() ^ 1, 77, 0.26)).expect("send");
    let until = Instant::now() + WAIT;
    loop {
        let s = query_state(&session, "rz_c").unwrap_or_default();
        if s["bridge"]["rejected"].as_u64() >= Some(1) {
            break;
        }
        assert!(
            Instant::now() < until,
            "bridge did not refuse: {s}\n{}",
            rig.logs()
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_millis(500));
    let forwarded = drain(&observations);
    assert!(
        forwarded.is_empty(),
        "forwarded a refused message: {forwarded:?}"
    );
}

/// (d) With `--allow-goals`, a goal put over Zenoh reaches the planner: withdrawing goal 0
/// makes a new plan. Garbage and a goal the domain has not are refused, counted and answered
/// on `goal_refused`.
#[test]
fn goals_reach_the_planner_with_allow_goals() {
    let _serial = serial();
    let p = port(4);
    let mut rig = Rig::new("bz_goal_on", "rz_d");
    rig.planner();
    rig.bridge("bridge", p, &["--allow-goals"]);
    let session = session_connecting_to(p);
    let statuses = subscribe(&session, "spatula/rz_d/status");
    let refused = subscribe(&session, "spatula/rz_d/goal_refused");
    // The first status may be "planning" (plan 0) while the first plan is being made.
    let first = wait_for(&mut rig, &statuses, WAIT, "first plan's status", |s| {
        s["plan_id"].as_u64().is_some_and(|id| id >= 1) && s["state"] != "planning"
    });
    let first_id = first["plan_id"].as_u64().expect("plan_id");

    let goal = session
        .declare_publisher("spatula/rz_d/goal")
        .wait()
        .expect("goal publisher");
    let until = Instant::now() + WAIT;
    while !goal.matching_status().wait().is_ok_and(|m| m.matching()) {
        assert!(
            Instant::now() < until,
            "the bridge's goal subscriber never showed up"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    goal.put("not json").wait().expect("put");
    goal.put(r#"{"id": 4, "op": "add", "predicate": "under", "args": ["cup1", "table1"]}"#)
        .wait()
        .expect("put");
    goal.put(r#"{"id": 0, "op": "withdraw"}"#)
        .wait()
        .expect("put");
    let changed = wait_for(
        &mut rig,
        &statuses,
        WAIT,
        "status after the withdraw",
        |s| s["plan_id"].as_u64() > Some(first_id) || s["state"] == "done",
    );
    check_status_shape(&changed);
    let s = query_state(&session, "rz_d").unwrap_or_default();
    assert_eq!(s["bridge"]["goals"], 1, "{s}");
    assert_eq!(s["bridge"]["goals_refused"], 2, "{s}");
    // Each refusal is answered, with the goal's id when it had one.
    let no_id = wait_for(&mut rig, &refused, WAIT, "the refusal of garbage", |_| true);
    assert!(no_id["id"].is_null(), "{no_id}");
    let under = wait_for(&mut rig, &refused, WAIT, "the refusal of goal 4", |_| true);
    assert_eq!(under["id"], 4, "{under}");
    assert!(
        under["reason"]
            .as_str()
            .is_some_and(|r| r.contains("under")),
        "{under}"
    );
    // The goal thread ends with the session: SIGTERM still stops the bridge cleanly.
    let t = Instant::now();
    let status = rig.stop("bridge");
    assert!(
        status.success(),
        "bridge exit on SIGTERM: {status}\n{}",
        rig.logs()
    );
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "slow stop: {:?}",
        t.elapsed()
    );
}

/// (d') Without `--allow-goals` there is no goal subscriber: a put on the goal key reaches
/// nothing, and the planner gets no goal.
#[test]
fn goals_reach_nothing_without_allow_goals() {
    let _serial = serial();
    let p = port(5);
    let mut rig = Rig::new("bz_goal_off", "rz_e");
    rig.planner();
    rig.bridge("bridge", p, &[]);
    let session = session_connecting_to(p);
    let statuses = subscribe(&session, "spatula/rz_e/status");
    // Once the first plan is made (before it, the status says "planning").
    let first = wait_for(&mut rig, &statuses, WAIT, "first plan's status", |s| {
        s["plan_id"].as_u64().is_some_and(|id| id >= 1) && s["state"] != "planning"
    });

    // A spy on the planner's goal service.
    let iox = config_with_prefix(&rig.prefix).expect("prefix");
    let n = node("test_goal_spy", &iox).expect("node");
    let spy = Inbox::<GoalRequest>::open(&n, "rz_e").expect("goal inbox");

    let goal = session
        .declare_publisher("spatula/rz_e/goal")
        .wait()
        .expect("goal publisher");
    std::thread::sleep(Duration::from_secs(2)); // time for a subscriber to show up, if any
    assert!(
        !goal.matching_status().wait().is_ok_and(|m| m.matching()),
        "something subscribes to the goal key"
    );
    for _ in 0..3 {
        goal.put(r#"{"id": 0, "op": "withdraw"}"#)
            .wait()
            .expect("put");
        session
            .put("spatula/rz_e/goal", r#"{"id": 0, "op": "withdraw"}"#)
            .wait()
            .expect("put");
    }
    std::thread::sleep(Duration::from_secs(2));
    let mut goals = 0;
    spy.drain(|_| goals += 1).expect("drain");
    assert_eq!(goals, 0, "a goal reached the planner's goal service");
    let later = drain(&statuses);
    assert!(
        later
            .iter()
            .all(|s| s["plan_id"] == first["plan_id"] && s["state"] == first["state"]),
        "the planner's status changed: {first} → {later:?}"
    );
    let s = query_state(&session, "rz_e").unwrap_or_default();
    assert_eq!(s["status"]["plan_id"], first["plan_id"], "{s}");
    assert_eq!(s["bridge"]["goals"], 0, "{s}");
    rig.assert_running();
}

/// (e) The bridge is stopped (SIGTERM) and started again while the planner keeps publishing:
/// the subscriber gets statuses again, with higher seqs, and none is lost while it runs.
#[test]
fn bridge_restart_resumes() {
    let _serial = serial();
    let p = port(6);
    let mut rig = Rig::new("bz_restart", "rz_f");
    rig.planner();
    rig.perception(10);
    rig.bridge("bridge", p, &[]);
    let session = session_connecting_to(p);
    let statuses = subscribe(&session, "spatula/rz_f/status");
    let seq = |s: &Value| s["seq"].as_u64().unwrap_or(0);
    // Statuses flow (one per observation batch).
    let a = wait_for(
        &mut rig,
        &statuses,
        WAIT,
        "a status with observations",
        |s| s["observations"].as_u64() > Some(0),
    );
    let mut last = seq(&a);
    let mut before = vec![last];
    while before.len() < 10 {
        let s = wait_for(&mut rig, &statuses, WAIT, "more statuses", |_| true);
        before.push(seq(&s));
        last = last.max(seq(&s));
    }
    assert!(alive_tokens(&session, "rz_f") == 1, "liveliness token");

    let status = rig.stop("bridge");
    assert!(
        status.success(),
        "bridge exit on SIGTERM: {status}\n{}",
        rig.logs()
    );
    drain(&statuses);
    std::thread::sleep(Duration::from_millis(1500)); // the planner goes on
    assert_eq!(
        alive_tokens(&session, "rz_f"),
        0,
        "token still there after SIGTERM"
    );
    let silent = drain(&statuses);
    assert!(
        silent.is_empty(),
        "statuses while the bridge was down: {silent:?}"
    );

    rig.bridge("bridge2", p, &[]);
    let b = wait_for(
        &mut rig,
        &statuses,
        WAIT,
        "a status after the restart",
        |s| seq(s) > last,
    );
    let mut after = vec![seq(&b)];
    while after.len() < 10 {
        let s = wait_for(
            &mut rig,
            &statuses,
            WAIT,
            "statuses after the restart",
            |_| true,
        );
        after.push(seq(&s));
    }
    // At least 1.5 s at 10 Hz were missed while it was down, nothing after.
    assert!(after[0] > last + 5, "before {before:?}, after {after:?}");
    for w in after.windows(2) {
        assert!(
            w[1] == w[0] || w[1] == w[0] + 1,
            "a status was lost after the restart: {after:?}"
        );
    }
    for w in before.windows(2) {
        assert!(w[1] == w[0] || w[1] == w[0] + 1, "lost before: {before:?}");
    }
}

/// The lines between the markers of `tests/python/subscriber.py`, and the `python` block of
/// the README.
fn readme_snippet_and_file() -> (String, String) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |f: &str| {
        std::fs::read_to_string(format!("{dir}/{f}")).unwrap_or_else(|e| panic!("{f}: {e}"))
    };
    let file = read("tests/python/subscriber.py");
    let between = |text: &str, start: &str, end: &str| -> String {
        let from = text.find(start).map(|i| i + start.len());
        let to = text.find(end);
        match (from, to) {
            (Some(a), Some(b)) if a <= b => text[a..b].trim_matches('\n').to_string(),
            _ => panic!("no {start:?} ... {end:?} in {text}"),
        }
    };
    let in_file = between(
        &file,
        "# --- README snippet begins ---",
        "# --- README snippet ends ---",
    );
    let readme = read("README.md");
    let in_readme = between(&readme, "```python", "```\n\nIf the robot");
    (in_readme, in_file)
}

/// (13) The README's Python subscriber is the tested file.
#[test]
fn readme_python_subscriber_is_the_tested_file() {
    let (in_readme, in_file) = readme_snippet_and_file();
    assert_eq!(in_readme, in_file);
}

/// (13) The README's Python subscriber receives the plan and the status (its subscriber must
/// stay declared while it iterates).
#[test]
fn readme_python_subscriber_receives() {
    let _serial = serial();
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    let p = port(7);
    let mut rig = Rig::new("bz_rd", "rz_r");
    rig.planner();
    rig.bridge("bridge", p, &[]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/subscriber.py");
    let mut child = Command::new(&python)
        .arg(script)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .env("SPATULA_ZENOH", endpoint(p))
        .env("SPATULA_ROBOT", "rz_r")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let stdout = child.stdout.take().expect("piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
        {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    // Observations arrive several times a second: the first line comes soon.
    rig.perception(10);
    let line = rx.recv_timeout(Duration::from_secs(30));
    let _ = child.kill();
    let out = child.wait_with_output().ok();
    let line = line.unwrap_or_else(|_| {
        panic!(
            "the README's subscriber printed nothing in 30 s; stderr: {}\n{}",
            out.map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
                .unwrap_or_default(),
            rig.logs()
        )
    });
    assert!(line.starts_with("spatula/rz_r/"), "{line}");
    rig.assert_running();
}

/// Context switches of the main thread of `pid` so far (the forwarding loop's thread).
fn main_thread_switches(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/status"))
        .unwrap_or_default()
        .lines()
        .filter(|l| l.contains("ctxt_switches"))
        .filter_map(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        .sum()
}

/// (12) With nothing arriving, the forwarding loop sleeps: no timer wakes it (it woke 5 times
/// a second before), and it still forwards the latched plan it joined after.
#[test]
fn bridge_forwarding_loop_sleeps_when_nothing_arrives() {
    let _serial = serial();
    let p = port(8);
    let mut rig = Rig::new("bz_id", "rz_i");
    rig.planner();
    std::thread::sleep(Duration::from_millis(500));
    rig.bridge("bridge", p, &[]);
    let session = session_connecting_to(p);
    let until = Instant::now() + Duration::from_secs(20);
    let mut state = None;
    while state.is_none() && Instant::now() < until {
        state = query_state(&session, "rz_i").filter(|v| !v["plan"].is_null());
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(
        state.is_some(),
        "the latched plan never reached the bridge\n{}",
        rig.logs()
    );
    std::thread::sleep(Duration::from_millis(300));
    let pid = rig.pid("bridge");
    let before = main_thread_switches(pid);
    std::thread::sleep(Duration::from_secs(1));
    let n = main_thread_switches(pid) - before;
    eprintln!("bridge forwarding loop: {n} context switches in a quiet second");
    assert!(
        n <= 2,
        "the forwarding loop woke {n} times in a quiet second"
    );
    drop(session);
    rig.assert_running();
}
