//! The scaling family (`examples/support/scaling_family.rs`) through the binary: every object
//! re-placed, the tray used exactly once to break the cycle, and the checker's approval.

#[path = "../examples/support/scaling_family.rs"]
pub mod scaling_family;

use std::path::PathBuf;

use crate::util;

#[test]
fn every_object_moves_and_the_tray_breaks_the_cycle_once() {
    for n in [2usize, 3, 5] {
        let test = format!("scaling_{n}");
        let file = util::write_spl(&test, "family.spl", &scaling_family::problem(n, 1));
        let files = vec![file];
        let (run, plan) = util::plan_json(&files);
        assert_eq!(run.code, 0, "n = {n}: {}", run.stderr);
        let acts = util::actions(&plan);
        assert_eq!(
            acts.len(),
            2 * n + 2,
            "n = {n}: a pick and a place each, and one round trip via the tray"
        );
        let via_tray: Vec<&util::Act> = acts
            .iter()
            .filter(|a| a.name == "place" && a.args[1] == "tray1")
            .collect();
        assert_eq!(via_tray.len(), 1, "n = {n}: one object waits on the tray");
        let moved = plan["placements"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["moved"] == true)
            .count();
        assert_eq!(moved, n, "n = {n}: every object is re-placed");
        util::assert_valid(&test, &plan.to_string(), &files, &[]);
    }
}

#[test]
fn the_crowded_row_shifts_one_side_to_make_room() {
    for (n, arms) in [(4usize, 1u32), (6, 1), (6, 2)] {
        let test = format!("crowded_{n}_{arms}");
        let file = util::write_spl(&test, "crowded.spl", &scaling_family::crowded(n, arms));
        let files = vec![file];
        let (run, plan) = util::plan_json(&files);
        assert_eq!(run.code, 0, "n = {n}: {}", run.stderr);
        let placements = plan["placements"].as_array().expect("placements");
        let moved: Vec<usize> = placements
            .iter()
            .filter(|p| p["moved"] == true && p["object"] != "new1")
            .filter_map(|p| p["object"].as_str()?.strip_prefix('o')?.parse().ok())
            .collect();
        // Exactly one side of the row moves: the objects left of the middle, or right of it.
        let mid = n / 2;
        let left: Vec<usize> = (1..=mid).collect();
        let right: Vec<usize> = (mid + 1..=n).collect();
        let mut sorted = moved.clone();
        sorted.sort_unstable();
        assert!(
            sorted == left || sorted == right,
            "n = {n}, {arms} arm(s): moved {sorted:?}"
        );
        // The new object stands between o{mid} and o{mid + 1}.
        let x = |name: &str| {
            placements
                .iter()
                .find(|p| p["object"] == name)
                .and_then(|p| Some((p["x1"].as_i64()?, p["x2"].as_i64()?)))
                .expect("placed")
        };
        let (a, m, b) = (
            x(&format!("o{mid}")),
            x("new1"),
            x(&format!("o{}", mid + 1)),
        );
        assert!(a.1 < m.0 && m.1 < b.0, "n = {n}: {a:?} {m:?} {b:?}");
        util::assert_valid(&test, &plan.to_string(), &files, &[]);
    }
}

#[test]
fn a_search_that_outgrows_its_memory_limit_stops_there() {
    let test = "scaling_memory";
    let file = util::write_spl(test, "family.spl", &scaling_family::problem(64, 1));
    let files = vec![file];
    // Set-up fits in 1 MiB, the search does not: exit 3, the reason named.
    let run = util::spatula_on("plan", &files, &["--json", "--memory-mib", "1"]);
    assert_eq!(run.code, 3, "{}{}", run.stdout, run.stderr);
    let json = run.json();
    assert_eq!(json["status"], "timeout", "{json}");
    let reason = json["reason"].as_str().unwrap_or_default();
    assert!(reason.contains("MiB"), "{reason}");
    // The network and its trail stay under 16 MiB all the way to the plan (issue 9's target
    // for this size): the search is not stopped there.
    let run = util::spatula_on("plan", &files, &["--json", "--memory-mib", "16"]);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.json()["status"], "plan");
}

#[test]
fn a_time_out_says_how_far_the_search_got() {
    // Sixty-four objects to shift with two arms take about 0.4 s in a release build, far more
    // than 200 ms in this test's build: the time-out names the depth reached and the conflict
    // it was deciding.
    let test = "shift_timeout";
    let file = util::write_spl(test, "shift.spl", &scaling_family::problem(64, 2));
    let run = util::spatula_on("plan", &[file], &["--json", "--timeout-ms", "200"]);
    assert_eq!(run.code, 3, "{}{}", run.stdout, run.stderr);
    let json = run.json();
    assert_eq!(json["reason"], "the time limit ran out", "{json}");
    assert!(json["progress"]["depth"].as_u64() > Some(0), "{json}");
    assert!(json["progress"]["open"].is_string(), "{json}");
}

#[test]
fn the_object_in_hand_moves_the_plate_that_lies_in_its_place() {
    // Adherence asks for the three strays to move; the cup's place is under the plate, which
    // adheres where it lies: every plan moves the plate too, never a bystander. Found without
    // trying every set of four (the final layout of a repair that keeps the plate cannot hold).
    for (n, arms) in [(6usize, 1u32), (9, 1), (12, 1), (12, 2)] {
        let test = format!("held_{n}_{arms}");
        let file = util::write_spl(&test, "held.spl", &scaling_family::held(n, arms));
        let files = vec![file];
        let (run, plan) = util::plan_json(&files);
        assert_eq!(run.code, 0, "n = {n}: {}", run.stderr);
        let mut moved: Vec<&str> = plan["placements"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["moved"] == true)
            .filter_map(|p| p["object"].as_str())
            .collect();
        moved.sort_unstable();
        assert_eq!(
            moved,
            ["cup1", "plate1", "stray01", "stray11", "stray21"],
            "n = {n}, {arms} arm(s)"
        );
        let nodes = plan["stats"]["search_nodes"].as_u64().unwrap_or(u64::MAX);
        assert!(nodes < 1000, "n = {n}, {arms} arm(s): {nodes} nodes");
        util::assert_valid(&test, &plan.to_string(), &files, &[]);
    }
}

#[test]
fn random_crowded_tables_of_eight_objects_plan_and_no_plan_breaks_a_rule() {
    // Every outcome is a plan or no plan (never the time limit), and the certificate finds no
    // rule broken. Where a plan moves (nearly) everything, whether fewer moves would do is
    // beyond the certificate's budget: such a plan is "undecided", not certified (seed 4).
    let (mut certified, mut undecided) = (0, 0);
    for seed in 1..=12 {
        let Some(text) = scaling_family::random_table(seed, 8, 1, 34, 10) else {
            continue;
        };
        let test = format!("random_{seed}");
        let (table, run, plan) = plan_text(&test, &text, &[]);
        match plan["status"].as_str() {
            Some("plan") => {
                let file = util::write_spl(&test, "plan.json", &plan.to_string());
                let v = util::spatula_on("validate", &[file, table], &["--json"]).json();
                assert_eq!(v["violations"], serde_json::json!([]), "seed {seed}: {v}");
                if v["valid"] == true {
                    certified += 1;
                } else {
                    undecided += 1;
                }
            }
            Some("infeasible") => {}
            _ => panic!("seed {seed}: {plan}\n{}", run.stderr),
        }
    }
    assert!(
        certified >= 4 && undecided <= 2,
        "{certified} certified, {undecided} undecided"
    );
}

#[test]
fn crowded_tables_are_decided_by_packing_the_final_places_first() {
    // 10 objects, seed 24: no repair's final layout can be packed. The packing search proves
    // it for every candidate before any branching (chronological search took 88 742 nodes).
    let text = scaling_family::random_table(24, 10, 1, 34, 10).expect("seed 24 fits");
    let table = util::write_spl("packing_24", "table.spl", &text);
    let run = util::spatula_on(
        "plan",
        std::slice::from_ref(&table),
        &["--json", "--explain-ms", "0"],
    );
    let out = run.json();
    assert_eq!(out["status"], "infeasible", "{out}");
    assert_eq!(out["stats"]["search_nodes"], 0, "{out}");
    // 12 objects, seed 41: the packing found when the repair is checked orders the sides of
    // the final places (chronological search took 59 225 nodes).
    let text = scaling_family::random_table(41, 12, 1, 34, 10).expect("seed 41 fits");
    plans_within_breaking_no_rule("packing_41", &text, 1000);
}

/// Writes `text` as test `test`'s problem and runs `spatula plan --json --timeout-ms 60000`
/// (and `extra`) on it: the file, the run and its JSON.
fn plan_text(test: &str, text: &str, extra: &[&str]) -> (PathBuf, util::Run, serde_json::Value) {
    let file = util::write_spl(test, "problem.spl", text);
    let mut args = vec!["--json", "--timeout-ms", "60000"];
    args.extend_from_slice(extra);
    let run = util::spatula_on("plan", std::slice::from_ref(&file), &args);
    let plan = run.json();
    (file, run, plan)
}

/// Plans `text` (as test `test`) and asserts a plan in fewer than `nodes` search nodes in
/// which the certificate finds no rule broken. (Whether fewer moves would do is beyond the
/// certificate's budget on these tables: "undecided", as for the random tables above.)
fn plans_within_breaking_no_rule(test: &str, text: &str, nodes: u64) {
    let (file, run, plan) = plan_text(test, text, &[]);
    assert_eq!(plan["status"], "plan", "{test}: {plan}\n{}", run.stderr);
    let used = plan["stats"]["search_nodes"].as_u64().unwrap_or(u64::MAX);
    assert!(used < nodes, "{test}: {used} nodes");
    let out = util::write_spl(test, "plan.json", &plan.to_string());
    let v = util::spatula_on("validate", &[out, file], &["--json"]).json();
    assert_eq!(v["violations"], serde_json::json!([]), "{test}: {v}");
}

#[test]
fn two_arms_order_whole_jobs_and_do_not_thrash() {
    // Pick, holding and place of one object are one use of an arm; ordering their parts one
    // pair at a time made the search thrash (725 888 nodes on this table, 52 707 on the row).
    for (test, text) in [
        (
            "two_arms_random_4",
            scaling_family::random_table(4, 8, 2, 34, 10).expect("seed 4 fits"),
        ),
        ("two_arms_crowded_16", scaling_family::crowded(16, 2)),
    ] {
        plans_within_breaking_no_rule(test, &text, 1000);
    }
}

#[test]
fn a_second_arm_never_loses_a_plan_or_adds_a_move() {
    // Every plan for one arm is a plan for two, so with two arms (whose resource conflicts are
    // resolved by ordering whole jobs) a table must plan whenever it plans with one, moving no
    // more objects (repairs are tried fewest first either way).
    let moved = |plan: &serde_json::Value| {
        plan["placements"]
            .as_array()
            .map_or(0, |p| p.iter().filter(|p| p["moved"] == true).count())
    };
    let mut planned = 0;
    for seed in 1..=24 {
        let mut outcomes = Vec::new();
        for arms in [1, 2] {
            let Some(text) = scaling_family::random_table(seed, 8, arms, 34, 10) else {
                continue;
            };
            let test = format!("arms_{seed}_{arms}");
            let (_, run, plan) = plan_text(&test, &text, &["--explain-ms", "0"]);
            let status = plan["status"].as_str().unwrap_or_default().to_string();
            assert!(
                status == "plan" || status == "infeasible",
                "seed {seed}, {arms} arm(s): {plan}\n{}",
                run.stderr
            );
            outcomes.push((status, moved(&plan)));
        }
        let [(one, moved_one), (two, moved_two)] = &outcomes[..] else {
            continue;
        };
        if one == "plan" {
            planned += 1;
            assert_eq!(two, "plan", "seed {seed}: one arm plans, two do not");
            assert!(
                moved_two <= moved_one,
                "seed {seed}: {moved_two} > {moved_one} moved"
            );
        }
    }
    assert!(planned >= 16, "only {planned} tables planned with one arm");
}

/// `plan` on `text` through the library (20-s limit), with the options `tweak` makes.
fn plan_lib(text: &str, tweak: fn(&mut spatula_core::plan::Options)) -> serde_json::Value {
    let program = spatula_core::lang::read(&[spatula_core::lang::Source::new("t.spl", text)])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut options = spatula_core::plan::Options {
        timeout: Some(std::time::Duration::from_secs(20)),
        ..Default::default()
    };
    tweak(&mut options);
    spatula_core::plan::output::json::report(&spatula_core::plan::plan(&program, &options))
}

/// A report without its statistics: the answer and the plan.
fn without_stats(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().map(|o| o.remove("stats"));
    v
}

fn nodes(v: &serde_json::Value) -> u64 {
    v["stats"]["search_nodes"].as_u64().unwrap_or(u64::MAX)
}

#[test]
fn a_resource_no_order_fixes_is_refuted_past_the_choices_it_does_not_rest_on() {
    // k independent choices, then a lift the busy arm cannot fit: the failure rests on none
    // of the k choices, so the search does not try their 2^k combinations.
    for k in [0usize, 2, 4, 8, 16] {
        let text = scaling_family::behind_choices(k);
        let (_, run, plan) = plan_text(&format!("behind_{k}"), &text, &["--explain-ms", "0"]);
        assert_eq!(
            plan["status"], "infeasible",
            "k = {k}: {plan}\n{}",
            run.stderr
        );
        assert!(
            nodes(&plan) <= k as u64 + 4,
            "k = {k}: {} nodes",
            nodes(&plan)
        );
        let reason = plan["reason"].as_str().unwrap_or_default();
        assert!(reason.starts_with("resource arm"), "k = {k}: {reason}");
    }
    // Chronologically, every combination is tried under each lift.
    let slow = plan_lib(&scaling_family::behind_choices(8), |o| {
        o.chronological = true
    });
    assert_eq!(slow["status"], "infeasible");
    assert!(nodes(&slow) >= 3 << 8, "{} nodes", nodes(&slow));
}

#[test]
fn backjumping_changes_no_plan_on_random_crowded_tables() {
    // What it skips holds no plan: the first plan found is the same one, in no more nodes.
    let mut compared = 0;
    for seed in 1..=12 {
        for arms in [1, 2] {
            let Some(text) = scaling_family::random_table(seed, 8, arms, 34, 10) else {
                continue;
            };
            let (jump, chrono) = (
                plan_lib(&text, |_| {}),
                plan_lib(&text, |o| o.chronological = true),
            );
            assert_eq!(
                jump["status"], chrono["status"],
                "seed {seed}, {arms} arm(s)"
            );
            assert!(nodes(&jump) <= nodes(&chrono), "seed {seed}, {arms} arm(s)");
            if jump["status"] == "plan" {
                assert_eq!(
                    without_stats(jump),
                    without_stats(chrono),
                    "seed {seed}, {arms} arm(s)"
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 12, "only {compared} plans compared");
}

#[test]
fn nogoods_cut_branches_that_remake_a_failure_and_change_no_plan() {
    // Two-arm tables (seed, objects) where a choice exhausted for reasons that rest on
    // constraints alone is met again in a later branch: the nogood cuts it there.
    let (mut cut, mut fewer) = (0, 0);
    for (seed, n) in [(21, 12), (10, 10), (31, 10), (59, 10)] {
        let text = scaling_family::random_table(seed, n, 2, 34, 10).expect("the table fits");
        let (learning, forgetful) = (
            plan_lib(&text, |_| {}),
            plan_lib(&text, |o| o.forget = true),
        );
        assert_eq!(learning["status"], "plan", "seed {seed}");
        assert!(nodes(&learning) <= nodes(&forgetful), "seed {seed}");
        fewer += usize::from(nodes(&learning) < nodes(&forgetful));
        cut += learning["stats"]["nogoods"]["cut"].as_u64().unwrap_or(0);
        assert_eq!(forgetful["stats"]["nogoods"]["learnt"], 0, "seed {seed}");
        assert_eq!(
            without_stats(learning),
            without_stats(forgetful),
            "seed {seed}"
        );
    }
    assert!(
        cut >= 4 && fewer >= 1,
        "{cut} branches cut, {fewer} tables in fewer nodes"
    );
}

#[test]
fn a_time_limit_holds_while_the_failure_is_explained() {
    // 500 independent choices behind a lift the arm cannot fit: the failure is found at once,
    // and its explanation (a trial per stretch of 1 500 lines) would take seconds. The limit
    // is the whole run's, explanation included; the explanation it leaves is unproven.
    let text = scaling_family::behind_choices(500);
    let file = util::write_spl("limit_explained", "problem.spl", &text);
    let started = std::time::Instant::now();
    let run = util::spatula_on(
        "plan",
        std::slice::from_ref(&file),
        &["--json", "--timeout-ms", "200"],
    );
    let took = started.elapsed();
    let out = run.json();
    // Found within the limit (infeasible, explained as far as time allowed) or not (timeout).
    match out["status"].as_str() {
        Some("infeasible") => assert_eq!(out["explanation_proven"], false, "{out}"),
        Some("timeout") => {}
        _ => panic!("{out}\n{}", run.stderr),
    }
    // The process's own start-up and exit are outside the limit: a margin for a busy machine.
    assert!(took.as_millis() < 200 + 400, "the run took {took:?}");
}
