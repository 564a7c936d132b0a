//! Real plans from the planner, accepted as they are, and hand-broken in each way the
//! certificate checks, each rejected for the right reason (by violation kind).

use serde_json::{json, Value};
use spatula_core::plan::{json::report, plan, Options};
use spatula_lang::model::{ConceptKind, Program};
use spatula_lang::{read, Source};
use spatula_validate::{validate, validate_with, BadPlan, Report};

use crate::scaling::scaling_family;

fn domain(name: &str) -> Source {
    let path = format!("{}/examples/domains/{name}.spl", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Source::new(format!("{name}.spl"), text)
}

fn program(names: &[&str], extra: &str) -> Program {
    let mut sources: Vec<Source> = names.iter().map(|n| domain(n)).collect();
    if !extra.is_empty() {
        sources.push(Source::new("extra.spl", extra));
    }
    read(&sources).unwrap_or_else(|e| panic!("{names:?}: {e}"))
}

fn experiment(n: u32) -> Program {
    match n {
        1 => program(&["g5", "layout-right", "exp1"], ""),
        2 => program(&["g5", "layout-right", "exp2"], ""),
        3 => program(&["g5", "layout-left", "exp3"], ""),
        4 => program(&["pr2", "exp4"], ""),
        _ => program(&["pr2", "exp5"], ""),
    }
}

/// The planner's plan, as `plan --json` prints it.
fn planned(p: &Program) -> Value {
    let r = report(&plan(p, &Options::default()));
    assert_eq!(r["status"], "plan", "{r}");
    r
}

fn kinds(r: &Report) -> Vec<&'static str> {
    r.violations.iter().map(|v| v.kind()).collect()
}

fn assert_valid(p: &Program, v: &Value) {
    let r = validate(p, v).expect("a plan");
    assert!(r.is_valid(), "{:#?}\n{v}", r);
}

/// Asserts the edited plan is rejected, with `kind` among the reasons; returns the messages.
fn assert_rejected(p: &Program, v: &Value, kind: &str) -> Vec<String> {
    let r = validate(p, v).expect("a plan");
    assert!(
        kinds(&r).contains(&kind),
        "expected `{kind}` among {:?}:\n{}",
        kinds(&r),
        r.violations
            .iter()
            .map(|v| format!("  {v}\n"))
            .collect::<String>()
    );
    r.violations.iter().map(|v| v.to_string()).collect()
}

/// The index of the action `name(args)`.
fn action(v: &Value, name: &str, args: &[&str]) -> usize {
    v["actions"]
        .as_array()
        .unwrap()
        .iter()
        .position(|a| a["name"] == name && a["args"] == json!(args))
        .unwrap_or_else(|| panic!("no {name}{args:?} in {v}"))
}

/// The index of the fluent labelled `label`.
fn fluent(v: &Value, label: &str) -> usize {
    v["fluents"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f["label"] == label)
        .unwrap_or_else(|| panic!("no fluent {label} in {v}"))
}

fn id(v: &Value, key: &str, i: usize) -> String {
    v[key][i]["id"].as_str().unwrap().to_string()
}

/// The `placements` entry of `object`.
fn entry<'v>(v: &'v mut Value, object: &str) -> &'v mut Value {
    v["placements"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|p| p["object"] == object)
        .unwrap_or_else(|| panic!("no placement of {object}"))
}

#[test]
fn the_planners_plans_for_the_five_experiments_and_the_tidy_up_are_certified() {
    for n in 1..=5 {
        let p = experiment(n);
        assert_valid(&p, &planned(&p));
    }
    let p = program(&["g5", "layout-right", "tidy"], "");
    assert_valid(&p, &planned(&p));
}

#[test]
fn the_scaling_family_is_certified_up_to_sixteen_objects() {
    let cases: Vec<(usize, u32)> = [2usize, 3, 5, 8, 16]
        .into_iter()
        .flat_map(|n| [(n, 1), (n, 2)])
        .collect();
    certify(scaling_family::problem, &cases);
}

/// Plans and certifies a family's problem for each `(n, arms)`.
fn certify(family: fn(usize, u32) -> String, cases: &[(usize, u32)]) {
    for &(n, arms) in cases {
        let p = read(&[Source::new("family.spl", family(n, arms))]).unwrap();
        assert_valid(&p, &planned(&p));
    }
}

#[test]
fn the_crowded_family_is_certified() {
    certify(
        scaling_family::crowded,
        &[(4, 1), (8, 1), (16, 1), (8, 2), (12, 2)],
    );
}

#[test]
fn the_held_family_is_certified() {
    certify(
        scaling_family::held,
        &[(6, 1), (12, 1), (24, 1), (12, 2), (24, 2)],
    );
}

#[test]
fn an_object_taken_to_the_tray_by_its_goal_is_no_re_placement() {
    // The README's known limit of the Python checker: the knife leaves the table for its goal.
    let p = program(
        &["g5", "layout-right", "exp3"],
        "object tray2 : tray\ngoal away: on(knife1, tray2)\n",
    );
    let v = planned(&p);
    let knife = v["placements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["object"] == "knife1")
        .cloned();
    assert_eq!(knife.map(|k| k["moved"].clone()), Some(json!(true)), "{v}");
    assert_valid(&p, &v);
}

#[test]
fn a_status_other_than_plan_is_not_a_plan_and_bad_json_is_bad_input() {
    let p = experiment(1);
    let r = validate(&p, &json!({"status": "infeasible", "reason": "x"})).unwrap();
    assert_eq!(kinds(&r), ["not_a_plan"]);
    let mut v = planned(&p);
    v["actions"][0]["start"] = json!("soon");
    assert!(matches!(validate(&p, &v), Err(BadPlan::WrongType { .. })));
    let mut v = planned(&p);
    v.as_object_mut().unwrap().remove("schedule");
    assert_eq!(validate(&p, &v), Err(BadPlan::Missing("schedule".into())));
}

#[test]
fn an_action_that_is_no_ground_operator_is_rejected() {
    let p = experiment(1);
    let mut v = planned(&p);
    v["actions"][0]["name"] = json!("teleport");
    assert_rejected(&p, &v, "unknown_operator");
    let mut v = planned(&p);
    v["actions"][0]["args"] = json!(["cup1", "table9"]);
    assert_rejected(&p, &v, "unknown_object");
    let mut v = planned(&p);
    v["actions"][0]["uses"] = json!({});
    let msgs = assert_rejected(&p, &v, "wrong_uses");
    assert!(
        msgs.iter().any(|m| m.starts_with("a1 place(cup1, tray1)")),
        "{msgs:?}"
    );
}

#[test]
fn a_shifted_action_breaks_its_operators_constraints() {
    let p = experiment(1);
    let mut v = planned(&p);
    let a = id(&v, "actions", action(&v, "place", &["cup1", "table1"]));
    let s = v["schedule"][&a]["start"].as_i64().unwrap();
    v["schedule"][&a]["start"] = json!(s + 2);
    v["schedule"][&a]["end"] = json!(s + 7);
    let msgs = assert_rejected(&p, &v, "operator_constraint");
    assert!(
        msgs.iter()
            .any(|m| m.contains("place(cup1, table1)") && m.contains("met-by")),
        "{msgs:?}"
    );
}

#[test]
fn a_schedule_outside_its_printed_bounds_or_backwards_is_rejected() {
    let p = experiment(1);
    let mut v = planned(&p);
    let a = id(&v, "actions", 0);
    v["schedule"][&a]["start"] = json!(0);
    assert_rejected(&p, &v, "outside_bounds");
    let mut v = planned(&p);
    v["schedule"][&a]["end"] = json!(0);
    assert_rejected(&p, &v, "ends_before_start");
}

#[test]
fn a_dropped_action_leaves_what_it_achieved_unsupported() {
    let p = experiment(1);
    let mut v = planned(&p);
    let k = action(&v, "place", &["cup1", "tray1"]);
    v["actions"].as_array_mut().unwrap().remove(k);
    let msgs = assert_rejected(&p, &v, "unsupported");
    assert!(
        msgs.iter().any(|m| m.contains("on(cup1, tray1)")),
        "{msgs:?}"
    );
}

#[test]
fn a_precondition_whose_support_is_dropped_is_rejected() {
    // Experiment 4: without `sense(table2)`, nothing makes `sensed(table2)` true.
    let p = experiment(4);
    let mut v = planned(&p);
    let k = action(&v, "sense", &["table2"]);
    v["actions"].as_array_mut().unwrap().remove(k);
    let msgs = assert_rejected(&p, &v, "unsupported");
    assert!(
        msgs.iter().any(|m| m.contains("sensed(table2)")),
        "{msgs:?}"
    );
    // Dropping the fluent itself leaves the actions that need it without it.
    let mut v = planned(&p);
    let f = v["fluents"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f["predicate"] == "sensed" && f["args"] == json!(["table2"]))
        .unwrap();
    v["fluents"].as_array_mut().unwrap().remove(f);
    let msgs = assert_rejected(&p, &v, "missing_part");
    assert!(
        msgs.iter()
            .any(|m| m.contains("requires s: sensed(table2)")),
        "{msgs:?}"
    );
}

#[test]
fn a_dropped_problem_fluent_is_named_by_its_line() {
    let p = experiment(1);
    let mut v = planned(&p);
    let f = fluent(&v, "fork");
    v["fluents"].as_array_mut().unwrap().remove(f);
    let msgs = assert_rejected(&p, &v, "problem_fluent_missing");
    assert!(
        msgs.iter()
            .any(|m| m.starts_with("input 3:8: the fluent `fork`")),
        "{msgs:?}"
    );
}

#[test]
fn an_over_used_resource_is_rejected() {
    let p = experiment(1);
    let mut v = planned(&p);
    // The fork lying on the table now also takes the arm, which holds the cup from 0.
    let f = fluent(&v, "fork");
    v["fluents"][f]["uses"]["arm"] = json!(1);
    let msgs = assert_rejected(&p, &v, "over_capacity");
    assert!(
        msgs.iter()
            .any(|m| m.starts_with("arm is used 2 > 1 from time 0")),
        "{msgs:?}"
    );
}

#[test]
fn capacities_near_i64_max_do_not_wrap() {
    let mut p = read(&[Source::new(
        "big.spl",
        "resource big = 10\nfluent a: p() [[0,0],[10,10]] uses big 1\nfluent b: q() [[0,0],[10,10]] uses big 1\n",
    )])
    .unwrap();
    p.resources[0].capacity = i64::MAX - 1;
    for f in &mut p.fluents {
        f.uses[0].amount = 1 << 62;
    }
    let f = |id: &str, label: &str, pred: &str| {
        json!({"id": id, "label": label, "predicate": pred, "args": [], "origin": "initial",
               "start": [0, 0], "end": [10, 10], "uses": {"big": 1i64 << 62}})
    };
    let v = json!({"status": "plan", "horizon": 100000, "actions": [],
                   "fluents": [f("f1", "a", "p"), f("f2", "b", "q")],
                   "schedule": {"f1": {"start": 0, "end": 10}, "f2": {"start": 0, "end": 10}},
                   "placements": []});
    assert_rejected(&p, &v, "over_capacity");
}

#[test]
fn two_objects_that_intersect_while_both_are_there_are_rejected() {
    let p = experiment(1);
    let mut v = planned(&p);
    let fork = fluent(&v, "fork_replaced");
    let knife = fluent(&v, "knife_replaced");
    let rect = v["fluents"][fork]["placement"].clone();
    v["fluents"][knife]["placement"] = rect.clone();
    for k in ["x1", "x2", "y1", "y2"] {
        entry(&mut v, "knife1")[k] = rect[k].clone();
    }
    let msgs = assert_rejected(&p, &v, "clash");
    assert!(
        msgs.iter()
            .any(|m| m.contains("on(knife1, table1)") && m.contains("on(fork1, table1)")),
        "{msgs:?}"
    );
}

#[test]
fn an_unmoved_object_whose_final_placement_changes_is_rejected() {
    // Experiment 3 keeps the fork where it was seen.
    let p = experiment(3);
    let mut v = planned(&p);
    let e = entry(&mut v, "fork1");
    assert_eq!(e["moved"], false);
    e["x1"] = json!(e["x1"].as_i64().unwrap() + 1);
    e["x2"] = json!(e["x2"].as_i64().unwrap() + 1);
    assert_rejected(&p, &v, "not_where_seen");
    // Moving its fluent with it breaks the observation's `at`.
    let f = fluent(&v, "fork");
    let pl = v["fluents"][f]["placement"].clone();
    v["fluents"][f]["placement"]["x1"] = json!(pl["x1"].as_i64().unwrap() + 1);
    v["fluents"][f]["placement"]["x2"] = json!(pl["x2"].as_i64().unwrap() + 1);
    assert_rejected(&p, &v, "problem_fluent_at");
}

#[test]
fn a_final_layout_that_breaks_the_knowledge_is_rejected() {
    // Experiment 1: the fork must lie 10..15 left of the cup; put it 4 further left.
    let p = experiment(1);
    let mut v = planned(&p);
    let f = fluent(&v, "fork_replaced");
    for k in ["x1", "x2"] {
        let x = v["fluents"][f]["placement"][k].as_i64().unwrap() - 4;
        v["fluents"][f]["placement"][k] = json!(x);
        v["fluents"][f]["rect"][k] = json!([x, x]);
        entry(&mut v, "fork1")[k] = json!(x);
    }
    let msgs = assert_rejected(&p, &v, "final_rule");
    assert!(
        msgs.iter()
            .any(|m| m.contains("fork <before[10,15], contains> cup")),
        "{msgs:?}"
    );
}

#[test]
fn a_wrong_moved_flag_is_rejected() {
    let p = experiment(3);
    let mut v = planned(&p);
    entry(&mut v, "fork1")["moved"] = json!(true);
    assert_rejected(&p, &v, "moved_flag");
    let mut v = planned(&p);
    entry(&mut v, "knife1")["moved"] = json!(false);
    assert_rejected(&p, &v, "moved_flag");
}

/// Experiment 3's plan, edited so that it also picks the fork up and puts it back where it
/// was: a correct plan in every way but that it re-places one object more than necessary.
fn exp3_moving_the_fork_too(v: &Value) -> Value {
    let mut v = v.clone();
    let h = v["horizon"].as_i64().unwrap();
    let last = v["actions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            v["schedule"][a["id"].as_str().unwrap()]["end"]
                .as_i64()
                .unwrap()
        })
        .max()
        .unwrap();
    let (s, m, e) = (last, last + 5, last + 10);
    let f = fluent(&v, "fork");
    let seen = v["fluents"][f]["placement"].clone();
    let fid = id(&v, "fluents", f);
    v["schedule"][&fid]["end"] = json!(s + 1);
    v["fluents"][f]["end"] = json!([s + 1, h]);
    let acts = v["actions"].as_array_mut().unwrap();
    for (aid, name, t0, t1) in [("a90", "pick", s, m), ("a91", "place", m, e)] {
        acts.push(json!({"id": aid, "name": name, "args": ["fork1", "table1"],
                         "start": [t0, t0], "end": [t1, t1], "uses": {"arm": 1}}));
    }
    let rect = json!({"x1": [seen["x1"], seen["x1"]], "x2": [seen["x2"], seen["x2"]],
                      "y1": [seen["y1"], seen["y1"]], "y2": [seen["y2"], seen["y2"]]});
    let fl = v["fluents"].as_mut_array();
    fl.push(
        json!({"id": "f90", "label": "h", "predicate": "holding", "args": ["fork1"],
                   "origin": "precondition", "start": [m, m], "end": [m, m],
                   "uses": {"arm": 1, "located(fork1)": 1}}),
    );
    fl.push(json!({"id": "f91", "label": "fork_replaced", "predicate": "on", "args": ["fork1", "table1"],
                   "origin": "replacement", "start": [m, m], "end": [h, h],
                   "uses": {"located(fork1)": 1}, "rect": rect, "placement": seen}));
    for (k, t) in [
        ("a90", (s, m)),
        ("a91", (m, e)),
        ("f90", (m, m)),
        ("f91", (m, h)),
    ] {
        v["schedule"][k] = json!({"start": t.0, "end": t.1});
    }
    entry(&mut v, "fork1")["moved"] = json!(true);
    v
}

trait MutArray {
    fn as_mut_array(&mut self) -> &mut Vec<Value>;
}

impl MutArray for Value {
    fn as_mut_array(&mut self) -> &mut Vec<Value> {
        self.as_array_mut().expect("an array")
    }
}

#[test]
fn a_plan_that_re_places_an_extra_object_is_not_the_fewest() {
    let p = experiment(3);
    let v = exp3_moving_the_fork_too(&planned(&p));
    let r = validate(&p, &v).unwrap();
    assert_eq!(kinds(&r), ["not_fewest"], "{r:#?}");
    assert_eq!(
        r.violations[0].to_string(),
        "the plan re-places fork1, knife1 on table1, but re-placing knife1 suffices"
    );
}

#[test]
fn a_fixed_object_that_the_plan_moves_is_rejected() {
    let mut p = experiment(3);
    let fork = p.concepts.iter().position(|c| c.name == "fork").unwrap();
    p.concepts[fork].kind = ConceptKind::Fixed;
    let v = exp3_moving_the_fork_too(&planned(&experiment(3)));
    let msgs = assert_rejected(&p, &v, "fixed_moved");
    assert!(
        msgs.iter()
            .any(|m| m == "fork1 is fixed, but a91 place(fork1, table1) moves it"),
        "{msgs:?}"
    );
}

#[test]
fn a_goal_that_does_not_hold_at_the_end_is_rejected() {
    let p = experiment(1);
    let mut v = planned(&p);
    let g = id(&v, "fluents", fluent(&v, "cup"));
    let h = v["horizon"].as_i64().unwrap();
    v["schedule"][&g]["end"] = json!(h - 1);
    let msgs = assert_rejected(&p, &v, "goal_unmet");
    assert!(
        msgs.iter()
            .any(|m| m.contains("the goal `cup: on(cup1, table1)`")),
        "{msgs:?}"
    );
}

#[test]
fn a_broken_constraint_line_is_rejected() {
    let p = experiment(1);
    let v = planned(&p);
    // The same plan against the problem with one more line: the cup before the knife.
    let stricter = program(
        &["g5", "layout-right", "exp1"],
        "constraint cup before knife\n",
    );
    let msgs = assert_rejected(&stricter, &v, "constraint_broken");
    assert!(
        msgs.iter()
            .any(|m| m.starts_with("`constraint cup before knife`")),
        "{msgs:?}"
    );
    // And a line the plan keeps.
    let kept = program(
        &["g5", "layout-right", "exp1"],
        "constraint knife before cup\n",
    );
    assert_valid(&kept, &v);
}

#[test]
fn an_enumeration_past_its_budget_is_undecided_not_passed() {
    let p = program(&["g5", "layout-right", "tidy"], "");
    let v = planned(&p);
    let options = spatula_validate::Options {
        budget: 3,
        ..Default::default()
    };
    let r = validate_with(&p, &v, &options).unwrap();
    assert!(r.violations.is_empty(), "{r:#?}");
    assert_eq!(r.undecided.len(), 1, "{r:#?}");
    assert!(!r.is_valid());
}

/// `k` objects seen on a table in the reverse of the order the knowledge wants: every two clash,
/// so all but one must move.
fn reversed_row(k: usize) -> String {
    let mut s = String::from(
        "horizon 100000\nspace 1000\nresource arm = 1\nresource located(?obj) = 1\n\
         concept table support\nconcept tray support unbounded\n\
         object table1 : table at [0,200] x [0,100]\nobject tray1 : tray\n",
    );
    let g5 = std::fs::read_to_string(format!(
        "{}/examples/domains/g5.spl",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("g5.spl");
    let ops =
        &g5[g5.find("operator pick").expect("pick")..g5.find("object table1").expect("table1")];
    s.push_str(ops);
    for i in 0..k {
        let x = 10 * (k - i);
        s.push_str(&format!(
            "concept c{i}\nsize c{i} [4,4] x [4,4]\nspatial c{i} <d[1,inf)[1,inf), d[1,inf)[1,inf)> table\n\
             object o{i} : c{i}\nfluent s{i}: on(o{i}, table1) [[0,0],[1,inf)] at [{x},{}] x [10,14] uses located(o{i}) 1\n",
            x + 4
        ));
    }
    for i in 1..k {
        s.push_str(&format!("spatial c{} <b[1,inf), eq> c{i}\n", i - 1));
    }
    s
}

#[test]
fn a_row_in_reverse_order_is_certified_by_the_clique_bound() {
    let p = read(&[Source::new("row.spl", reversed_row(10))]).unwrap();
    let v = planned(&p);
    let r = validate_with(
        &p,
        &v,
        &spatula_validate::Options {
            budget: 200,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        r.is_valid(),
        "all but one move, and the bound proves it with no search: {r:#?}"
    );
}

#[test]
fn a_departure_to_where_the_object_is_not_is_rejected() {
    let p = program(
        &["g5", "layout-right", "exp3"],
        "object tray2 : tray\ngoal away: on(knife1, tray2)\n",
    );
    let mut v = planned(&p);
    entry(&mut v, "knife1")["support"] = json!("tray1");
    assert_rejected(&p, &v, "final_placement");
}

/// Every number of `v`, as a path of keys and indices.
fn number_paths(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Number(_) => out.push(path.clone()),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(json!(i));
                number_paths(x, path, out);
                path.pop();
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                path.push(json!(k));
                number_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at_path<'v>(v: &'v mut Value, path: &[Value]) -> &'v mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        _ => &mut v[k.as_u64().unwrap_or(0) as usize],
    })
}

#[test]
fn extreme_numbers_anywhere_never_panic_and_are_judged() {
    let p = experiment(4);
    let v = planned(&p);
    let mut paths = Vec::new();
    number_paths(&v, &mut Vec::new(), &mut paths);
    for path in paths.iter().filter(|p| p[0] != "stats") {
        for x in [i64::MIN, -1, i64::MAX] {
            let mut w = v.clone();
            *at_path(&mut w, path) = json!(x);
            // Bad input or a verdict, never a panic; and never a silent pass of a changed time,
            // coordinate or amount that the plan relies on.
            let relied_on = ["schedule", "placements", "horizon"]
                .iter()
                .any(|k| path[0] == *k)
                || path.iter().any(|k| k == "placement")
                || path.iter().any(|k| k == "uses") && {
                    // A use over an interval of no length takes nothing at any instant.
                    let item =
                        &v[path[0].as_str().unwrap_or("")][path[1].as_u64().unwrap_or(0) as usize];
                    let at = &v["schedule"][item["id"].as_str().unwrap_or("")];
                    at["start"] != at["end"]
                };
            if let Ok(r) = validate(&p, &w) {
                assert!(!relied_on || !r.is_valid(), "{path:?} = {x} passes");
            }
        }
    }
}
