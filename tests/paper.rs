//! The paper's worked examples (Mansouri & Pecora, ICRA 2014), each derived by hand in a comment
//! and checked through the binary.

use serde_json::{json, Value};

use crate::util;

/// The fluent labelled `label` in a `check --json` report.
fn fluent<'a>(report: &'a Value, label: &str) -> &'a Value {
    report["fluents"]
        .as_array()
        .expect("fluents")
        .iter()
        .find(|f| f["label"] == label)
        .unwrap_or_else(|| panic!("no fluent `{label}` in {report}"))
}

fn cup_on_table(knowledge: &str) -> String {
    format!(
        "concept table support
concept cup
{knowledge}
object table1 : table at [0,100] x [0,100]
object cup1 : cup
goal g: on(cup1, table1)
"
    )
}

/// Section II-C: a table of 100 x 100 and `f_G <d, d> table`. `d` with its default bounds is
/// x1 - 0 >= 1 and 100 - x2 >= 1 (likewise on y), with x1 <= x2: so x1 and x2 each range over
/// [1, 99], which is the paper's `[1,99][1,99][1,99][1,99]`.
#[test]
fn section_2c_cup_inside_the_table_gets_1_99_on_every_corner() {
    let t = "paper_2c";
    let file = util::write_spl(
        t,
        "contained.spl",
        &cup_on_table("spatial cup <d, d> table"),
    );
    let (run, report) = util::check_json(&[file]);
    assert_eq!(run.code, 0, "{report}");
    assert_eq!(report["consistent"], true, "{report}");
    let g = fluent(&report, "g");
    assert_eq!(
        g["rect"],
        json!({"x1": [1, 99], "x2": [1, 99], "y1": [1, 99], "y2": [1, 99]}),
        "{g}"
    );
    // Without the knowledge the goal's rectangle is only bounded by the space (`space`
    // defaults to 100000): "br(f_G) remains unbounded".
    let file = util::write_spl(t, "free.spl", &cup_on_table(""));
    let (run, report) = util::check_json(&[file]);
    assert_eq!(run.code, 0, "{report}");
    let g = fluent(&report, "g");
    assert_eq!(
        g["rect"],
        json!({"x1": [0, 100000], "x2": [0, 100000], "y1": [0, 100000], "y2": [0, 100000]}),
        "{g}"
    );
}

/// Section II-C's operator Place with `f' {m^-1} f_I`, on an unbounded table (no geometry, as
/// in the paper's text before the table's size is introduced).
fn place_domain(holding_end: &str) -> String {
    format!(
        "resource arm = 1
concept table support unbounded
concept cup
operator place(?obj, ?loc)
  duration [1, inf)
  uses arm 1
  requires h: holding(?obj) uses arm 1
  achieves o: on(?obj, ?loc)
  this met-by h
  this {{starts, overlaps}} o
end
object table1 : table
object cup1 : cup
fluent f_i: holding(cup1) [[10,10],{holding_end}] uses arm 1
goal g: on(cup1, table1)
"
    )
}

/// Section II-C: f_I = Hold(cup1) [[10,10],[11,inf)] unifies with Place's precondition and
/// `f' met-by f_I` sets f'⁻ = f_I⁺ in [11, inf): the place starts at 11 at the earliest, and
/// the earliest-time schedule starts it at exactly 11 (the paper's f' = [[11,11],[12,inf)]).
/// The propagated upper bound is not 11: f_I may last longer. It is H - 2 = 99998: the goal
/// ends at H, `{starts, overlaps}` gives f'⁺ < g⁺ = H, and f'⁻ <= f'⁺ - 1 (duration >= 1).
#[test]
fn section_2c_place_starts_when_holding_ends() {
    let t = "paper_place";
    let file = util::write_spl(t, "place.spl", &place_domain("[11,inf)"));
    let (run, plan) = util::plan_json(&[file]);
    assert_eq!(run.code, 0, "{plan}");
    let acts = util::actions(&plan);
    assert_eq!(acts.len(), 1, "one action: {plan}");
    let place = util::one(&acts, "place", &["cup1", "table1"]);
    assert_eq!(place.start, 11, "scheduled start: {plan}");
    let a = &plan["actions"][0];
    assert_eq!(a["start"], json!([11, 99998]), "{a}");
    assert_eq!(a["end"][0], 12, "f' ends at 12 at the earliest: {a}");
    // f_I is unified, not re-made: it ends exactly when the place starts.
    let fi = plan["fluents"]
        .as_array()
        .expect("fluents")
        .iter()
        .find(|f| f["label"] == "f_i")
        .unwrap_or_else(|| panic!("f_i in {plan}"));
    let fi_id = fi["id"].as_str().expect("id");
    assert_eq!(plan["schedule"][fi_id]["end"], 11, "{plan}");
    assert_eq!(
        plan["fluents"].as_array().map(Vec::len),
        Some(2),
        "f_I and f_G only: {plan}"
    );
    // When f_I's end is pinned to 11, the place's start is exactly [11, 11].
    let file = util::write_spl(t, "pinned.spl", &place_domain("[11,11]"));
    let (run, plan) = util::plan_json(&[file]);
    assert_eq!(run.code, 0, "{plan}");
    assert_eq!(plan["actions"][0]["start"], json!([11, 11]), "{plan}");
}

fn two_holdings(f2_start: &str) -> String {
    format!(
        "resource arm = 1
concept cup
concept fork
object cup1 : cup
object fork1 : fork
fluent f1: holding(cup1) [[5,5],[20,20]] uses arm 1
fluent f2: holding(fork1) [[5,{f2_start}],[50,50]] uses arm 1
"
    )
}

/// Section III-A: f1 = Hold(cup1) [[5,5],[20,20]] and f2 = Hold(fork1) [[5,10],[50,50]], each
/// using the arm of capacity 1. The paper offers `f1 {b} f2` and `f2 {b} f1` as resolvers, but
/// as stated neither can hold: f1 before f2 needs f2⁻ >= f1⁺ = 20 (even touching, since
/// intervals that meet do not overlap), and f2⁻ <= 10; f2 before f1 needs f1⁻ >= f2⁺ = 50, and
/// f1⁻ = 5. Both fluents start by 10 and end at 20 and 50, so they overlap on [10, 20] whatever
/// is done: the correct answer is "infeasible", naming the arm.
#[test]
fn section_3a_resource_example_as_stated_is_infeasible() {
    let t = "paper_resource";
    let file = util::write_spl(t, "as_stated.spl", &two_holdings("10"));
    let (run, out) = util::plan_json(std::slice::from_ref(&file));
    assert_eq!(run.code, 1, "{out}");
    assert_eq!(out["status"], "infeasible", "{out}");
    let reason = out["reason"].as_str().expect("reason");
    assert!(reason.contains("arm"), "{reason}");
    util::assert_valid(t, &run.stdout, &[file], &["--status", "infeasible"]);
    // Let f2 start as late as 30 and `f1 {b} f2` fits: f2 starts no earlier than f1 ends (20).
    let file = util::write_spl(t, "relaxed.spl", &two_holdings("30"));
    let (run, plan) = util::plan_json(std::slice::from_ref(&file));
    assert_eq!(run.code, 0, "{plan}");
    let f2 = plan["fluents"]
        .as_array()
        .expect("fluents")
        .iter()
        .find(|f| f["label"] == "f2")
        .unwrap_or_else(|| panic!("f2 in {plan}"))
        .clone();
    assert!(
        f2["start"][0].as_i64().is_some_and(|s| s >= 20) && f2["start"][1] == 30,
        "f2 is sequenced after f1: {f2}"
    );
    let id = f2["id"].as_str().expect("id");
    assert!(
        plan["schedule"][id]["start"]
            .as_i64()
            .is_some_and(|s| s >= 20),
        "{plan}"
    );
    util::assert_valid(t, &run.stdout, &[file], &[]);
}
