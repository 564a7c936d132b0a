//! Transit placements (`language.md`, Extension 2): an object put down on a bounded support to
//! be picked up again. Every plan is certified by `spatula validate`; the certificate is shown
//! to refuse a transit placement that breaks the rules.

use std::path::PathBuf;

use serde_json::Value;

use crate::util;

/// Experiment 1 without the tray and with a cup too large for any room left between the fork
/// and the knife (the issue's no-tray case): the files and the problem's text.
fn no_tray() -> Vec<PathBuf> {
    let g5 = std::fs::read_to_string(util::domain("g5")).expect("g5.spl");
    let domain: String = g5
        .lines()
        .filter(|l| !l.contains("tray"))
        .map(|l| {
            if l.starts_with("size cup") {
                "size cup [7,8] x [7,8]".to_string()
            } else {
                l.to_string()
            }
        })
        .map(|l| l + "\n")
        .collect();
    assert!(
        domain.contains("size cup [7,8]"),
        "g5.spl declares the cup's size"
    );
    vec![
        util::write_spl("transit_no_tray", "g5-no-tray.spl", &domain),
        util::domain("layout-right"),
        util::domain("exp1"),
    ]
}

/// The fluents of `plan` with origin `transit`.
fn transits(plan: &Value) -> Vec<Value> {
    plan["fluents"]
        .as_array()
        .map(|fs| {
            fs.iter()
                .filter(|f| f["origin"] == "transit")
                .cloned()
                .collect()
        })
        .unwrap_or_default()
}

/// The scheduled `[start, end]` of the fluent or action `id`.
fn scheduled(plan: &Value, id: &Value) -> (i64, i64) {
    let s = &plan["schedule"][id.as_str().unwrap_or_default()];
    (
        s["start"].as_i64().unwrap_or(-1),
        s["end"].as_i64().unwrap_or(-1),
    )
}

#[test]
fn without_a_tray_the_cup_waits_on_the_table_while_fork_and_knife_move() {
    let files = no_tray();
    // The paper's model has no plan here: nowhere to put the cup down.
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
    assert_eq!(plan["status"], "plan", "{plan}");
    let t = transits(&plan);
    assert_eq!(t.len(), 1, "one transit placement: {t:?}");
    assert_eq!(t[0]["args"], serde_json::json!(["cup1", "table1"]));
    let (start, end) = scheduled(&plan, &t[0]["id"]);
    let horizon = plan["horizon"].as_i64().unwrap_or(0);
    assert!(0 < start && start < end && end < horizon, "{start}..{end}");
    // The final placements are the final ones only: the cup's is its place, not the transit.
    let cup: Vec<&Value> = plan["placements"]
        .as_array()
        .map(|ps| ps.iter().filter(|p| p["object"] == "cup1").collect())
        .unwrap_or_default();
    assert_eq!(cup.len(), 1, "{}", plan["placements"]);
    assert_ne!(
        [&cup[0]["x1"], &cup[0]["y1"]],
        [&t[0]["placement"]["x1"], &t[0]["placement"]["y1"]],
        "the cup is set in its place, not left where it waited"
    );
    assert_eq!(
        util::moved_observed(&plan),
        vec!["fork1".to_string(), "knife1".to_string()]
    );
    // The drawing shows where the cup waited, as a ghost of its own.
    let svg = util::dir("transit_no_tray").join("plan.svg");
    let run = util::spatula_on("plan", &files, &["--svg", svg.to_str().unwrap_or_default()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let drawing = std::fs::read_to_string(&svg).unwrap_or_default();
    assert!(
        drawing.contains(r#"class="transit" data-object="cup1""#),
        "{drawing}"
    );
}

#[test]
fn with_a_tray_no_experiment_puts_anything_down_in_transit() {
    for n in 1..=5 {
        let (run, plan) = util::plan_json(&util::experiment(n));
        assert_eq!(plan["status"], "plan", "experiment {n}: {}", run.stderr);
        assert_eq!(transits(&plan), Vec::<Value>::new(), "experiment {n}");
    }
}

#[test]
fn two_blocks_in_each_others_places_swap_through_the_empty_side_table() {
    let files = vec![util::domain("side-table")];
    let (run, plan) = util::plan_json(&files);
    assert_eq!(plan["status"], "plan", "{}", run.stderr);
    let t = transits(&plan);
    assert_eq!(t.len(), 1, "{t:?}");
    assert_eq!(t[0]["args"][1], "table2", "no room on table1: {t:?}");
    let acts = util::actions(&plan);
    assert_eq!(acts.len(), 6, "{acts:?}");
    // Without the side table there is no plan, with transit placements or without; the
    // planner finds none with up to four and, the search past them being incomplete, says
    // no more than that.
    let text = std::fs::read_to_string(&files[0]).expect("side-table.spl");
    let alone: String = text
        .lines()
        .filter(|l| !l.contains("table2"))
        .map(|l| format!("{l}\n"))
        .collect();
    let file = util::write_spl("transit_alone", "one-table.spl", &alone);
    let (run, plan) = util::plan_json(&[file]);
    assert_undecided_past_four(&run, &plan);
}

/// Asserts that `plan` (of `run`) is no plan and no proof of none: none makes at most four
/// transit placements, and the search past that cut waits it could have made.
fn assert_undecided_past_four(run: &util::Run, plan: &Value) {
    assert_eq!(plan["status"], "timeout", "{plan}");
    assert_eq!(
        plan["reason"],
        "no plan makes at most 4 transit placements; plans with more were not all searched",
        "{plan}"
    );
    assert_eq!(run.code, 3, "{}", run.stderr);
}

#[test]
fn the_certificate_refuses_a_transit_placement_on_the_fork() {
    let files = no_tray();
    let (_, mut plan) = util::plan_json(&files);
    let fork = plan["fluents"]
        .as_array()
        .and_then(|fs| fs.iter().find(|f| f["label"] == "fork"))
        .map(|f| f["placement"].clone())
        .expect("the fork's observation");
    let Some(fs) = plan["fluents"].as_array_mut() else {
        panic!("fluents")
    };
    let Some(t) = fs.iter_mut().find(|f| f["origin"] == "transit") else {
        panic!("a transit placement")
    };
    // The cup put down where the fork lies, from the start: both are there at once.
    let (w, h) = (
        t["placement"]["x2"].as_i64().unwrap_or(0) - t["placement"]["x1"].as_i64().unwrap_or(0),
        t["placement"]["y2"].as_i64().unwrap_or(0) - t["placement"]["y1"].as_i64().unwrap_or(0),
    );
    let (x1, y1) = (
        fork["x1"].as_i64().unwrap_or(0),
        fork["y1"].as_i64().unwrap_or(0),
    );
    t["placement"] = serde_json::json!({"x1": x1, "x2": x1 + w, "y1": y1, "y2": y1 + h});
    let out = util::write_spl("transit_refused", "plan.json", &plan.to_string());
    let mut args = vec![out];
    args.extend(files);
    let v = util::spatula_on("validate", &args, &["--json"]).json();
    let kinds: Vec<&str> = v["violations"]
        .as_array()
        .map(|vs| vs.iter().filter_map(|x| x["kind"].as_str()).collect())
        .unwrap_or_default();
    assert!(kinds.contains(&"clash"), "{v}");
}

/// A table of four slots holding two pairs, each pair in the wrong order; one arm, no tray,
/// a side table with room for one block at a time.
fn two_swaps() -> String {
    let mut text = String::from(
        "horizon 10000\nspace 200\nresource arm = 1\nresource located(?obj) = 1\n\
         concept table support\n",
    );
    for c in ["a", "b", "c", "d"] {
        text += &format!(
            "concept {c}\nsize {c} [20,20] x [20,20]\n\
             spatial {c} <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\nobject {c}1 : {c}\n"
        );
    }
    text += "spatial a <m, eq> b\nspatial c <m, eq> d\n";
    text += util::PICK_PLACE;
    text +=
        "object table1 : table at [0,80] x [0,20]\nobject table2 : table at [100,120] x [0,20]\n";
    for (c, x) in [("b", 0), ("a", 20), ("d", 40), ("c", 60)] {
        text += &format!(
            "fluent f{c}: on({c}1, table1) [[0,0],[1,inf)] at [{x},{}] x [0,20] uses located({c}1) 1\n",
            x + 20
        );
    }
    text
}

#[test]
fn two_swaps_on_a_full_table_wait_twice() {
    let file = util::write_spl("transit_two_swaps", "two-swaps.spl", &two_swaps());
    let (run, plan) = util::plan_json(std::slice::from_ref(&file));
    assert_eq!(plan["status"], "plan", "{}", run.stderr);
    let t = transits(&plan);
    assert_eq!(t.len(), 2, "{t:?}");
    // The side table holds one block: two waits there do not overlap in time. (A block may
    // also wait on a free part of its own table, once the block seen there has left it.)
    let side: Vec<_> = t.iter().filter(|f| f["args"][1] == "table2").collect();
    if let [x, y] = side[..] {
        let (a, b) = (scheduled(&plan, &x["id"]), scheduled(&plan, &y["id"]));
        assert!(a.1 <= b.0 || b.1 <= a.0, "{a:?} {b:?}");
    }
    assert_eq!(
        util::moved_observed(&plan),
        ["a1", "b1", "c1", "d1"].map(String::from).to_vec()
    );
    // A side table that lies outside `space` is an error in the input, named.
    let outside = two_swaps().replace("space 200", "space 100");
    let file = util::write_spl("transit_two_swaps", "outside.spl", &outside);
    let (_, plan) = util::plan_json(&[file]);
    assert_eq!(plan["status"], "infeasible", "{plan}");
    let reason = plan["reason"].as_str().unwrap_or_default();
    assert!(
        reason.contains("`table2`") && reason.contains("space"),
        "{reason}"
    );
}

/// The side-table example with no side table, a table with room to spare above the two places,
/// and `a`'s place pinned to the table's left edge: the blocks still swap.
fn swap_with_room() -> String {
    let text = std::fs::read_to_string(util::domain("side-table")).expect("side-table.spl");
    let pinned = "spatial a <d[0,0][0,inf), d[0,0][0,inf)> table";
    let out: String = text
        .lines()
        .filter(|l| !l.contains("table2"))
        .map(|l| match l {
            l if l.starts_with("spatial a <d") => pinned.to_string(),
            l if l.starts_with("object table1") => {
                "object table1 : table at [0,40] x [0,45]".to_string()
            }
            l => l.to_string(),
        })
        .map(|l| l + "\n")
        .collect();
    assert!(out.contains(pinned) && out.contains("x [0,45]"), "{out}");
    out
}

#[test]
fn an_object_waits_on_a_free_part_of_its_own_table() {
    let file = util::write_spl("transit_own_table", "swap.spl", &swap_with_room());
    let (run, plan) = util::plan_json(std::slice::from_ref(&file));
    assert_eq!(plan["status"], "plan", "{plan}\n{}", run.stderr);
    let t = transits(&plan);
    assert_eq!(t.len(), 1, "one wait: {t:?}");
    assert_eq!(t[0]["args"][1], "table1", "{t:?}");
    // It waits above the two places (y from 20 up), where neither block ends.
    assert!(t[0]["placement"]["y1"].as_i64() >= Some(20), "{t:?}");
    assert_eq!(
        util::moved_observed(&plan),
        ["a1", "b1"].map(String::from).to_vec()
    );
    // Without the room there is nowhere to wait but where a block was: no plan, and no
    // proof of none past four transit placements.
    let full = swap_with_room().replace("x [0,45]", "x [0,20]");
    let file = util::write_spl("transit_own_table", "full.spl", &full);
    let (run, plan) = util::plan_json(&[file]);
    assert_undecided_past_four(&run, &plan);
}

/// `plan` with one more wait of the object of its first transit placement: picked up from
/// there and put down in the same spot again before the pick that ended it, everything from
/// that pick on ten ticks later.
fn wait_once_more(plan: &mut Value) {
    const D: i64 = 10;
    let horizon = plan["horizon"].as_i64().unwrap_or(0);
    let t = transits(plan)[0].clone();
    let object = t["args"][0].clone();
    let end = scheduled(plan, &t["id"]).1;
    let pick = plan["actions"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|a| a["name"] == "pick" && a["args"][0] == object)
        .map(|a| (scheduled(plan, &a["id"]).0, a.clone()))
        .filter(|(start, _)| *start < end)
        .max_by_key(|(start, _)| *start);
    let Some((s0, pick)) = pick else {
        panic!("the pick that ends {t}")
    };
    let later = |x: i64| if x < horizon { x + D } else { x };
    let bounds = |b: &Value| {
        let (lo, hi) = (b[0].as_i64().unwrap_or(0), b[1].as_i64().unwrap_or(0));
        if lo < horizon {
            serde_json::json!([lo + D, (hi + D).min(horizon)])
        } else {
            b.clone()
        }
    };
    let mut schedule = plan["schedule"].clone();
    for kind in ["actions", "fluents"] {
        for x in plan[kind].as_array_mut().into_iter().flatten() {
            let id = x["id"].as_str().unwrap_or_default().to_string();
            if id == t["id"] {
                continue;
            }
            let s = &mut schedule[&id];
            let (start, stop) = (
                s["start"].as_i64().unwrap_or(0),
                s["end"].as_i64().unwrap_or(0),
            );
            if start >= s0 {
                s["start"] = later(start).into();
                x["start"] = bounds(&x["start"]);
            }
            if stop > s0 {
                s["end"] = later(stop).into();
                x["end"] = bounds(&x["end"]);
            }
        }
    }
    let at = |a: i64, b: i64| serde_json::json!({"start": a, "end": b});
    let exact = |a: i64| serde_json::json!([a, a]);
    let holding = plan["fluents"]
        .as_array()
        .and_then(|fs| {
            fs.iter()
                .find(|f| f["predicate"] == "holding" && f["args"][0] == object)
        })
        .cloned()
        .expect("a holding of the object");
    let mut added = [
        ("a90", pick.clone(), "pick", s0, s0 + 5),
        ("a91", pick, "place", s0 + 5, s0 + 10),
        ("f90", holding, "", s0 + 5, s0 + 5),
        ("f91", t, "", s0 + 5, s0 + D + 1),
    ];
    for (id, x, name, start, stop) in &mut added {
        x["id"] = (*id).into();
        if !name.is_empty() {
            x["name"] = (*name).into();
        } else {
            x["label"] = format!("again.{id}").into();
        }
        x["start"] = exact(*start);
        x["end"] = exact(*stop);
        schedule[*id] = at(*start, *stop);
        let kind = if id.starts_with('a') {
            "actions"
        } else {
            "fluents"
        };
        if let Some(list) = plan[kind].as_array_mut() {
            list.push(x.clone());
        }
    }
    plan["schedule"] = schedule;
}

#[test]
fn a_plan_that_waits_more_than_needed_is_not_the_fewest() {
    let file = util::write_spl("transit_waits", "swap.spl", &swap_with_room());
    let (_, mut plan) = util::plan_json(std::slice::from_ref(&file));
    wait_once_more(&mut plan);
    assert_eq!(transits(&plan).len(), 2);
    let out = util::write_spl("transit_waits", "plan.json", &plan.to_string());
    let v = util::spatula_on("validate", &[out, file], &["--json"]).json();
    let kinds: Vec<&str> = v["violations"]
        .as_array()
        .map(|vs| vs.iter().filter_map(|x| x["kind"].as_str()).collect())
        .unwrap_or_default();
    assert_eq!(kinds, ["not_fewest_transits"], "{v}");
}
