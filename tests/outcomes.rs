//! How planning ends when there is no plan: `infeasible` (exit 1, with a reason naming what
//! clashes) and `timeout` (exit 3). Each problem is written here; each infeasible one has a
//! feasible twin, so the test shows what makes the difference.

use serde_json::Value;

use crate::minimal::{self, has_word};
use crate::util;

/// `plan --json` on one file with `text`.
fn plan_text(test: &str, name: &str, text: &str, extra: &[&str]) -> (util::Run, Value, String) {
    let file = util::write_spl(test, name, text);
    let mut args = vec!["--json"];
    args.extend_from_slice(extra);
    let run = util::spatula_on("plan", std::slice::from_ref(&file), &args);
    let json = run.json();
    let path = file.display().to_string();
    (run, json, path)
}

/// Asserts an infeasible outcome: exit 1, `{"status": "infeasible", "reason", "explanation",
/// "explanation_proven", "stats"}` and nothing else, accepted by the certificate as an
/// infeasible outcome (and rejected as a plan); an explanation whose every line is the file's
/// line, with a part to play, and needed: the file without it plans, or fails for another
/// reason. Returns the reason and the explanation's texts.
fn assert_infeasible(
    test: &str,
    run: &util::Run,
    json: &Value,
    file: &str,
) -> (String, Vec<String>) {
    assert_eq!(
        run.code, 1,
        "no plan exists: exit 1\n{}{}",
        run.stdout, run.stderr
    );
    assert_eq!(json["status"], "infeasible", "{json}");
    let mut keys: Vec<&String> = json.as_object().expect("object").keys().collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "explanation",
            "explanation_proven",
            "reason",
            "stats",
            "status"
        ],
        "an infeasible outcome carries its reason, explanation and stats only: {json}"
    );
    let files = [std::path::PathBuf::from(file)];
    util::assert_valid(test, &run.stdout, &files, &["--status", "infeasible"]);
    let (ok, text) = util::validate(test, &run.stdout, &files, &[]);
    assert!(
        !ok,
        "the certificate must not take `infeasible` for a plan: {text}"
    );
    let reason = json["reason"]
        .as_str()
        .filter(|r| !r.trim().is_empty())
        .unwrap_or_else(|| panic!("a non-empty reason: {json}"))
        .to_string();
    assert_eq!(json["explanation_proven"], true, "{json}");
    let source = std::fs::read_to_string(file).expect("the test's file");
    let lines: Vec<&str> = source.lines().collect();
    let explained = json["explanation"].as_array().expect("an explanation");
    assert!(!explained.is_empty(), "{json}");
    for e in explained {
        assert_eq!(e["file"], file, "{e}");
        let n = e["line"].as_u64().expect("a line number") as usize;
        assert_eq!(e["text"], lines[n - 1].trim(), "line {n} as written: {e}");
        assert!(e["role"].as_str().is_some_and(|r| !r.is_empty()), "{e}");
    }
    // Needed, every one: the program that is left fails alike, and without any of them not.
    let numbers = minimal::assert_minimal(test, &source, json);
    let texts = numbers
        .iter()
        .map(|&n| lines[n - 1].trim().to_string())
        .collect();
    (reason, texts)
}

/// Two objects held from 0 to 10 with one arm: no ordering can separate two intervals that
/// are both pinned to [0, 10]. The goal holds from the start and needs nothing.
fn two_holdings(capacity: u32) -> String {
    format!(
        "resource arm = {capacity}
concept thing
object a : thing
object b : thing
fluent ready: ready() [[0,0],[1,inf)]
fluent ha: holding(a) [[0,0],[10,10]] uses arm 1
fluent hb: holding(b) [[0,0],[10,10]] uses arm 1
goal g: ready()
"
    )
}

#[test]
fn resource_conflict_that_no_ordering_resolves_is_infeasible() {
    let t = "resource_conflict";
    let (run, json, file) = plan_text(t, "arm1.spl", &two_holdings(1), &[]);
    let (reason, lines) = assert_infeasible(t, &run, &json, &file);
    assert!(
        has_word(&reason, "arm"),
        "the reason names the resource `arm`: {reason}"
    );
    // The capacity and the two holdings; not the goal, which holds from the start.
    assert_eq!(
        lines,
        [
            "resource arm = 1",
            "fluent ha: holding(a) [[0,0],[10,10]] uses arm 1",
            "fluent hb: holding(b) [[0,0],[10,10]] uses arm 1"
        ]
    );
    // With two arms both can be held: the same problem plans.
    let (run, json, _) = plan_text(t, "arm2.spl", &two_holdings(2), &[]);
    assert_eq!(run.code, 0, "{json}");
    assert_eq!(json["status"], "plan");
}

/// A bounded table where the knowledge keeps every monitor 5 from the edges, a `fixed` monitor
/// seen in the corner, and a cup to put on the table.
fn monitor_in_the_corner(monitor: &str) -> String {
    format!(
        "horizon 1000
space 100
resource arm = 1
resource located(?obj) = 1
concept table support
concept monitor {monitor}
concept cup
size table [50,50] x [50,50]
size monitor [10,10] x [10,10]
size cup [5,5] x [5,5]
spatial monitor <d[5,inf)[5,inf), d[5,inf)[5,inf)> table
spatial cup <d[5,inf)[5,inf), d[5,inf)[5,inf)> table
{ops}object table1 : table at [0,50] x [0,50]
object mon1 : monitor
object cup1 : cup
fluent held: holding(cup1) [[0,0],[1,inf)] uses arm 1, located(cup1) 1
fluent m: on(mon1, table1) [[0,0],[1,inf)] at [0,10] x [0,10] uses located(mon1) 1
goal g: on(cup1, table1)
",
        ops = util::PICK_PLACE
    )
}

#[test]
fn layout_that_no_re_placement_fixes_is_infeasible() {
    let t = "fixed_layout";
    let (run, json, file) = plan_text(t, "fixed.spl", &monitor_in_the_corner("fixed"), &[]);
    let (reason, lines) = assert_infeasible(t, &run, &json, &file);
    // The monitor's fixedness, the margin the knowledge asks, and where it is seen.
    assert_eq!(
        lines,
        [
            "concept monitor fixed",
            "spatial monitor <d[5,inf)[5,inf), d[5,inf)[5,inf)> table",
            "fluent m: on(mon1, table1) [[0,0],[1,inf)] at [0,10] x [0,10] uses located(mon1) 1"
        ]
    );
    assert!(
        reason.contains("adherence") && has_word(&reason, "table1"),
        "the reason names adherence on table1: {reason}"
    );
    // `check` sees the same: table1's layout is broken and no repair exists.
    let (crun, report) = util::check_json(&[std::path::PathBuf::from(&file)]);
    assert_eq!(crun.code, 1, "{report}");
    let l = &report["layouts"][0];
    assert_eq!(l["support"], "table1", "{report}");
    assert_eq!(l["consistent"], false, "{report}");
    assert_eq!(l["repairs"], serde_json::json!([]), "{report}");
    // And the same lines explain it.
    let checked: Vec<&str> = report["explanation"]
        .as_array()
        .map(|a| a.iter().filter_map(|e| e["text"].as_str()).collect())
        .unwrap_or_default();
    assert_eq!(checked, lines, "{report}");
    assert_eq!(report["explanation_proven"], true, "{report}");
    // A movable monitor is simply re-placed.
    let (run, json, file) = plan_text(t, "movable.spl", &monitor_in_the_corner(""), &[]);
    assert_eq!(run.code, 0, "{json}");
    util::assert_valid(t, &run.stdout, &[file.into()], &["--moved", "mon1"]);
}

#[test]
fn goal_that_nothing_achieves_is_infeasible() {
    let t = "no_achiever";
    let text = "resource arm = 1
concept thing
object a : thing
operator cheer(?x)
  duration [1, inf)
  uses arm 1
  achieves g: cheered(?x)
  this meets g
end
goal g: happy(a)
";
    let (run, json, file) = plan_text(t, "happy.spl", text, &[]);
    let (reason, lines) = assert_infeasible(t, &run, &json, &file);
    assert_eq!(lines, ["goal g: happy(a)"]);
    assert!(
        reason.contains("happy(a)"),
        "the reason names the goal nothing achieves: {reason}"
    );
    // The goal an operator does achieve plans.
    let (run, json, _) = plan_text(t, "cheer.spl", &text.replace("happy", "cheered"), &[]);
    assert_eq!(run.code, 0, "{json}");
    assert_eq!(json["actions"][0]["name"], "cheer", "{json}");
}

/// `boxes` boxes to carry one at a time from one shelf to another.
fn carry_boxes(boxes: usize) -> String {
    let mut s = String::from(
        "resource arm = 1
resource located(?obj) = 1
concept shelf support unbounded
concept box
",
    );
    s += util::PICK_PLACE;
    s += "object left : shelf
object right : shelf
";
    for i in 0..boxes {
        s += &format!(
            "object box{i} : box\n\
             fluent at{i}: on(box{i}, left) [[0,0],[1,inf)] uses located(box{i}) 1\n\
             goal g{i}: on(box{i}, right)\n"
        );
    }
    s
}

fn assert_timeout(run: &util::Run, json: &Value) {
    assert_eq!(
        run.code, 3,
        "the time limit ran out: exit 3\n{}{}",
        run.stdout, run.stderr
    );
    assert_eq!(json["status"], "timeout", "{json}");
    let mut keys: Vec<&String> = json.as_object().expect("object").keys().collect();
    keys.sort();
    assert_eq!(
        keys,
        ["progress", "reason", "stats", "status"],
        "a timeout carries its reason, how far it got and stats only: {json}"
    );
    assert!(json["progress"]["depth"].is_u64(), "{json}");
    assert_eq!(json["reason"], "the time limit ran out", "{json}");
}

#[test]
fn zero_time_limit_stops_before_the_plan() {
    let t = "timeout";
    let text = carry_boxes(6);
    let (run, json, _) = plan_text(t, "boxes.spl", &text, &["--timeout-ms", "0"]);
    assert_timeout(&run, &json);
    // With time enough the same problem plans: 6 picks and 6 places.
    let (run, json, _) = plan_text(t, "boxes.spl", &text, &["--timeout-ms", "60000"]);
    assert_eq!(run.code, 0, "{json}");
    assert_eq!(json["actions"].as_array().map(Vec::len), Some(12), "{json}");
    // And an experiment of the paper.
    let run = util::spatula_on(
        "plan",
        &util::experiment(1),
        &["--json", "--timeout-ms", "0"],
    );
    assert_timeout(&run, &run.json());
}

#[test]
fn timeout_and_infeasible_print_a_line_without_json() {
    let t = "text_outcomes";
    let file = util::write_spl(t, "arm1.spl", &two_holdings(1));
    let run = util::spatula_on("plan", std::slice::from_ref(&file), &[]);
    assert_eq!(run.code, 1);
    assert!(run.stdout.starts_with("infeasible:"), "{}", run.stdout);
    assert!(has_word(&run.stdout, "arm"), "{}", run.stdout);
    let run = util::spatula_on("plan", &util::experiment(1), &["--timeout-ms", "0"]);
    assert_eq!(run.code, 3);
    assert!(run.stdout.starts_with("timeout"), "{}", run.stdout);
}

#[test]
fn check_keeps_to_its_time_limit() {
    // Experiment 1's table breaks the layout knowledge: the fewest-objects search runs, and a
    // limit already out stops it (exit 3); with time enough it finishes (exit 1: inconsistent).
    let run = util::spatula_on(
        "check",
        &util::experiment(1),
        &["--json", "--timeout-ms", "0"],
    );
    assert_eq!(run.code, 3, "{}{}", run.stdout, run.stderr);
    let json = run.json();
    assert_eq!(json["timeout"], "the time limit ran out", "{json}");
    assert!(json["consistent"].is_null(), "{json}");
    let run = util::spatula_on("check", &util::experiment(1), &["--timeout-ms", "60000"]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
}

#[test]
fn a_problem_too_large_for_the_network_is_refused_with_its_size() {
    let t = "too_large";
    let mut text = String::from("horizon 1000\nspace 100\nconcept thing\n");
    for i in 0..5000 {
        text.push_str(&format!(
            "object o{i} : thing\nfluent f{i}: p(o{i}) [[0,0],[1,inf)]\n"
        ));
    }
    let (run, json, _) = plan_text(t, "many.spl", &text, &[]);
    assert_eq!(run.code, 3, "{json}");
    assert_eq!(json["status"], "timeout", "{json}");
    let reason = json["reason"].as_str().unwrap_or_default();
    assert!(reason.contains("time points"), "{reason}");
}

/// Two concepts whose places must intersect (`b` inside `a`), both objects seen on the table,
/// and `bystanders` objects that adhere where they lie: no final layout exists, whatever is
/// re-placed. The bystanders play no part in the failure.
fn intersecting_places(bystanders: usize) -> String {
    seen_with_bystanders(bystanders, "spatial b <d, d> a\n")
}

/// `a1` and `b1` seen on the table where they overlap, `knowledge` about them, and
/// `bystanders` objects that adhere where they lie.
fn seen_with_bystanders(bystanders: usize, knowledge: &str) -> String {
    let mut s = String::from(
        "horizon 100000\nspace 1000\nresource arm = 1\nresource located(?obj) = 1\n\
         concept table support\nconcept tray support unbounded\n\
         size table [100,100] x [100,100]\nconcept a\nconcept b\n\
         size a [20,20] x [20,20]\nsize b [6,6] x [6,6]\n\
         spatial a <d[1,inf)[1,inf), d[1,inf)[1,inf)> table\n",
    );
    s.push_str(knowledge);
    s.push_str(
        "object table1 : table at [0,100] x [0,100]\nobject tray1 : tray\n\
         object a1 : a\nobject b1 : b\n\
         fluent sa: on(a1, table1) [[0,0],[1,inf)] at [10,30] x [10,30] uses located(a1) 1\n\
         fluent sb: on(b1, table1) [[0,0],[1,inf)] at [15,21] x [15,21] uses located(b1) 1\n",
    );
    s.push_str(crate::scaling::scaling_family::PICK_AND_PLACE);
    for i in 0..bystanders {
        let (x, y) = (40 + (i % 8) * 7, 40 + (i / 8) * 7);
        s.push_str(&format!(
            "concept c{i}\nsize c{i} [5,5] x [5,5]\n\
             spatial c{i} <d[1,inf)[1,inf), d[1,inf)[1,inf)> table\nobject o{i} : c{i}\n\
             fluent s{i}: on(o{i}, table1) [[0,0],[1,inf)] at [{x},{}] x [{y},{}] uses located(o{i}) 1\n",
            x + 5,
            y + 5
        ));
    }
    s
}

#[test]
fn places_that_must_intersect_are_refuted_before_any_search() {
    // Before: 2^k search nodes (every re-placement of the bystanders was tried). Now the final
    // places are found not to fit apart before the search begins, whatever k.
    for k in [0usize, 2, 4, 8, 16] {
        let t = format!("intersect_{k}");
        let (run, json, path) = plan_text(&t, "intersect.spl", &intersecting_places(k), &[]);
        let (reason, lines) = assert_infeasible(&t, &run, &json, &path);
        // The knowledge that makes the places intersect and the two objects seen: never a
        // bystander.
        assert_eq!(lines.len(), 3, "k = {k}: {lines:?}");
        assert_eq!(lines[0], "spatial b <d, d> a", "k = {k}: {lines:?}");
        assert!(lines[1].starts_with("fluent sa:"), "k = {k}: {lines:?}");
        assert!(lines[2].starts_with("fluent sb:"), "k = {k}: {lines:?}");
        assert!(
            has_word(&reason, "a1") && has_word(&reason, "b1") && has_word(&reason, "table1"),
            "k = {k}: {reason}"
        );
        assert_eq!(json["stats"]["search_nodes"], 0, "k = {k}: {json}");
    }
}

#[test]
fn objects_seen_overlapping_are_refuted_before_any_repair() {
    // a1 and b1 are seen where they overlap, both from time 0: no re-placement undoes what is
    // seen. Before: the search tried every repair of the bystanders (768 nodes with 8, over
    // 20 s with 16). Now the conflict that nothing resolves fails before any repair is chosen.
    for k in [0usize, 2, 4, 8, 16] {
        let t = format!("overlap_{k}");
        let text = seen_with_bystanders(k, "");
        let (run, json, path) = plan_text(&t, "overlap.spl", &text, &[]);
        let (reason, lines) = assert_infeasible(&t, &run, &json, &path);
        assert!(
            has_word(&reason, "a1") && has_word(&reason, "b1"),
            "k = {k}: {reason}"
        );
        assert_eq!(json["stats"]["search_nodes"], 0, "k = {k}: {json}");
        assert_eq!(
            lines.len(),
            2,
            "the two sightings, never a bystander: {lines:?}"
        );
        assert!(lines[0].starts_with("fluent sa:") && lines[1].starts_with("fluent sb:"));
    }
}

#[test]
fn constraints_in_a_cycle_are_the_explanation() {
    let t = "cycle";
    let text = "horizon 100\nconcept thing\nobject a : thing\nobject b : thing\nobject c : thing\n\
                fluent fa: ready(a) [[0,inf),[1,inf)]\nfluent fb: ready(b)\nfluent fc: ready(c)\n\
                constraint fa before fb\nconstraint fb before fc\nconstraint duration fc [50,60]\n\
                constraint duration fa [50,60]\nconstraint fc before fa\n";
    let (run, json, file) = plan_text(t, "cycle.spl", text, &[]);
    let (_, lines) = assert_infeasible(t, &run, &json, &file);
    // The three orders that make a cycle; the facts they name are not reasons of their own,
    // and the durations that cannot fit the horizon are a second reason, not this one.
    assert_eq!(
        lines,
        [
            "constraint fa before fb",
            "constraint fb before fc",
            "constraint fc before fa"
        ]
    );
    // `check` finds a temporal fault and one set of lines that cannot hold together.
    let (crun, report) = util::check_json(&[std::path::PathBuf::from(&file)]);
    assert_eq!(crun.code, 1, "{report}");
    let checked: Vec<&str> = report["explanation"]
        .as_array()
        .map(|a| a.iter().filter_map(|e| e["text"].as_str()).collect())
        .unwrap_or_default();
    assert!(!checked.is_empty() && checked.len() <= 4, "{report}");
    assert!(
        checked
            .iter()
            .all(|l| l.starts_with("constraint") || l.starts_with("horizon")),
        "{report}"
    );
}
