//! The Python client (`tests/python/client.py`, ctypes mirrors of `ipc/python/spatula_msgs.py`,
//! the `iceoryx2` 0.10.0 wheel) against the Rust planner: its observation is counted, it reads
//! the plan of exp1, and a goal request of its own yields a plan that accounts for its
//! observation.

use std::time::Duration;

use serde_json::Value;

use crate::ipc_util::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

fn texts(plan: &Value) -> Vec<String> {
    plan["actions"]
        .as_array()
        .unwrap_or_else(|| panic!("no actions in {plan}"))
        .iter()
        .map(|a| {
            let args: Vec<&str> = a["args"]
                .as_array()
                .expect("args")
                .iter()
                .map(|x| x.as_str().expect("arg"))
                .collect();
            format!("{}({})", a["name"].as_str().expect("name"), args.join(", "))
        })
        .collect()
}

#[test]
fn ipc_python_client_gets_the_plan_of_the_rust_planner() {
    // Fails (does not skip) when no interpreter with the pinned iceoryx2 can be had.
    let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
    let files = exp1();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("python");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    peer.plan_after(0, SECS(10));
    // The planner listens (its subscriber exists) before the client starts.
    peer.observe_until_counted();

    let script = crate::util::root().join("tests/python/client.py");
    let args = vec![
        script.to_string_lossy().into_owned(),
        bus.prefix.clone(),
        bus.robot.clone(),
    ];
    let client = bus.spawn("client.py", &python, &args);
    let status = bus.proc(client).wait_exit(SECS(20));
    bus.proc(client).wait_output(SECS(5));
    let log = bus.proc(client).log();
    let status = status.unwrap_or_else(|| panic!("client.py still running after 20 s:\n{log}"));
    assert!(status.success(), "client.py failed ({status}):\n{log}");
    let line = log
        .lines()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("client.py printed no JSON:\n{log}"));
    let out: Value = serde_json::from_str(line)
        .unwrap_or_else(|e| panic!("bad JSON from client.py ({e}):\n{log}"));

    // The plan it read, through the Python mirrors: exp1's 7 actions.
    let kept = &out["kept"];
    assert_eq!(kept["fingerprint"].as_u64(), Some(fp), "{out}");
    let t = texts(kept);
    assert_eq!(t.len(), 7, "{t:?}");
    assert_eq!(t[0], "place(cup1, tray1)", "{t:?}");
    // The tray has no geometry: placing on it has no placement.
    let first = &kept["actions"][0];
    assert_eq!(first["has_placement"], 0, "{first}");
    // Its observation was counted, agreed with the world, and the plan was kept.
    let counted = &out["counted"];
    assert!(counted["observations"].as_u64() >= Some(1), "{out}");
    assert_eq!(counted["rejected"].as_u64(), Some(0), "{out}");
    assert_eq!(counted["replans"].as_u64(), Some(0), "{out}");
    assert!(counted["plans_kept"].as_u64() >= Some(1), "{out}");

    // Its goal request made a plan, which accounts for its observation.
    let replanned = &out["replanned"];
    let t = texts(replanned);
    assert_eq!(t.len(), 7, "{t:?}");
    assert_eq!(t[0], "place(cup1, tray1)", "{t:?}");
    assert_eq!(
        replanned["observation_seq"], out["observation_seq"],
        "the new plan should account for the Python observation: {out}"
    );
    assert!(
        replanned["plan_id"].as_u64() > kept["plan_id"].as_u64(),
        "{out}"
    );
    // Placements on table1 are where the Python observation says the table is.
    let on_table: Vec<&Value> = replanned["actions"]
        .as_array()
        .expect("actions")
        .iter()
        .filter(|a| a["has_placement"] == 1 && a["support"] == "table1")
        .collect();
    assert!(!on_table.is_empty(), "{out}");
    for a in on_table {
        let r: Vec<f64> = a["rect"]
            .as_array()
            .expect("rect")
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let target: Vec<f64> = a["target_in_robot"]
            .as_array()
            .expect("target")
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let want = [
            0.6 + (r[0] + r[1]) / 200.0,
            -0.3 + (r[2] + r[3]) / 200.0,
            0.7,
        ];
        assert!(
            target.iter().zip(&want).all(|(g, w)| (g - w).abs() < 1e-9),
            "target {target:?}, expected {want:?}: {a}"
        );
    }

    // The Rust side saw the same.
    let s = peer.status_where("the status of the Python client's plan", SECS(5), |s| {
        s.plan_id == replanned["plan_id"].as_u64().unwrap_or(0)
    });
    assert_eq!(s.rejected, 0, "{}", peer.seen.summary());
    assert!(s.observations >= 1, "{}", peer.seen.summary());
    assert!(
        peer.seen
            .plans
            .iter()
            .any(|p| p.observation_seq == out["observation_seq"].as_u64().unwrap_or(0)),
        "{}",
        peer.seen.summary()
    );
    bus.assert_alive(serve);
}
