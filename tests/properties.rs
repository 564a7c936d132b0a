//! Planner properties over generated problems (a random table, knowledge, observations, one or
//! two arms): every plan passes `spatula_validate::validate`; a time-out is never reported as
//! infeasible; a constraint added to an infeasible problem never yields a plan; the same input
//! gives the same plan; backjumping changes no answer; every line of an explanation is needed.

use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use serde_json::Value;
use spatula_core::lang::{read, Source};
use spatula_core::model::Program;
use spatula_core::plan::output::json::report;
use spatula_core::plan::{plan, Options};

/// One object of a generated problem.
#[derive(Clone, Debug)]
struct Thing {
    w: i64,
    h: i64,
    /// Where it is seen on the table (lower-left corner), or `None`: held, with a goal there.
    seen: Option<(i64, i64)>,
}

/// A generated problem.
#[derive(Clone, Debug)]
struct Problem {
    arms: u32,
    things: Vec<Thing>,
    /// `spatial c_a <rx, all> c_b`: (a, b, a left of b?, gap upper bound).
    rules: Vec<(usize, usize, bool, i64)>,
}

use crate::util::PICK_PLACE as OPERATORS;

const ANY: &str = "{b, bi, m, mi, o, oi, d, di, s, si, f, fi, eq}";

impl Problem {
    fn text(&self) -> String {
        let mut s = format!(
            "horizon 100000\nspace 1000\nresource arm = {}\nresource located(?obj) = 1\n\
             concept table support\nconcept tray support unbounded\n\
             object table1 : table at [0,60] x [0,40]\nobject tray1 : tray\n{OPERATORS}",
            self.arms
        );
        for (i, t) in self.things.iter().enumerate() {
            s.push_str(&format!(
                "concept c{i}\nsize c{i} [{w},{w}] x [{h},{h}]\n\
                 spatial c{i} <d[1,inf)[1,inf), d[1,inf)[1,inf)> table\nobject o{i} : c{i}\n",
                w = t.w,
                h = t.h
            ));
        }
        for &(a, b, left, gap) in &self.rules {
            let rel = if left { "b" } else { "bi" };
            s.push_str(&format!("spatial c{a} <{rel}[1,{gap}], {ANY}> c{b}\n"));
        }
        for (i, t) in self.things.iter().enumerate() {
            match t.seen {
                Some((x, y)) => s.push_str(&format!(
                    "fluent s{i}: on(o{i}, table1) [[0,0],[1,inf)] at [{x},{}] x [{y},{}] uses located(o{i}) 1\n",
                    x + t.w,
                    y + t.h
                )),
                None => s.push_str(&format!(
                    "fluent s{i}: holding(o{i}) [[0,0],[1,inf)] uses arm 1, located(o{i}) 1\n\
                     goal g{i}: on(o{i}, table1)\n"
                )),
            }
        }
        s
    }
}

fn problem() -> impl Strategy<Value = Problem> {
    let thing = (
        3i64..=8,
        3i64..=8,
        prop::option::weighted(0.8, (1i64..=45, 1i64..=25)),
    )
        .prop_map(|(w, h, seen)| Thing { w, h, seen });
    (1u32..=2, prop::collection::vec(thing, 1..=4))
        .prop_flat_map(|(arms, things)| {
            let n = things.len();
            let rule = (0..n, 0..n, any::<bool>(), 4i64..=20);
            let rules = prop::collection::vec(rule, 0..=n)
                .prop_map(|rs| rs.into_iter().filter(|(a, b, _, _)| a < b).collect());
            (Just(arms), Just(things), rules)
        })
        .prop_map(|(arms, things, rules)| Problem {
            arms,
            things,
            rules,
        })
}

fn program(text: &str) -> Program {
    read(&[Source::new("generated.spl", text)])
        .unwrap_or_else(|e| panic!("the generated problem reads: {e}\n{text}"))
}

/// Plans with a generous limit (so a slow case is a time-out, never a hang).
fn planned(p: &Program, limit: Duration) -> Value {
    report(&plan(
        p,
        &Options {
            timeout: Some(limit),
            ..Options::default()
        },
    ))
}

fn without_micros(mut v: Value) -> Value {
    if let Some(s) = v.get_mut("stats").and_then(Value::as_object_mut) {
        s.remove("micros");
    }
    v
}

const LIMIT: Duration = Duration::from_secs(20);

/// Search without backjumping (nor nogoods).
fn chronological(o: &mut Options) {
    o.chronological = true;
}

/// Backjumping without nogoods.
fn forgetful(o: &mut Options) {
    o.forget = true;
}

/// Backjumping only skips choices that played no part in a failure, and a nogood only cuts
/// a branch that makes again decisions no plan makes together: what they leave out holds no
/// plan, so the answer is the same as with the weaker search (`weaker`: chronological, or
/// backjumping without nogoods), and so is the first plan, found in no more nodes (each run
/// within `limit`; a time-out proves nothing).
fn same_answer_as_a_weaker_search(
    p: &Program,
    text: &str,
    limit: Duration,
    weaker: fn(&mut Options),
) -> Result<(), TestCaseError> {
    let options = |weak: bool| {
        let mut o = Options {
            timeout: Some(limit),
            ..Options::default()
        };
        if weak {
            weaker(&mut o);
        }
        o
    };
    let strong = report(&plan(p, &options(false)));
    let weak = report(&plan(p, &options(true)));
    if strong["status"] == "timeout" || weak["status"] == "timeout" {
        return Ok(());
    }
    prop_assert_eq!(&strong["status"], &weak["status"], "{}", text);
    let nodes = |v: &Value| v["stats"]["search_nodes"].as_u64().unwrap_or(u64::MAX);
    prop_assert!(
        nodes(&strong) <= nodes(&weak),
        "{} > {}\n{}",
        nodes(&strong),
        nodes(&weak),
        text
    );
    if strong["status"] == "plan" {
        let strip = |mut v: Value| {
            v.as_object_mut().map(|o| o.remove("stats"));
            v
        };
        prop_assert_eq!(strip(strong), strip(weak), "{}", text);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn every_plan_is_certified_and_the_same_input_gives_the_same_plan(pb in problem()) {
        let text = pb.text();
        let p = program(&text);
        let first = planned(&p, LIMIT);
        if first["status"] == "plan" {
            let r = spatula_validate::validate(&p, &first).expect("the planner's JSON is a plan");
            prop_assert!(r.is_valid(), "{r:#?}\n{text}\n{first}");
        }
        let again = planned(&p, LIMIT);
        if first["status"] != "timeout" && again["status"] != "timeout" {
            prop_assert_eq!(without_micros(first), without_micros(again), "{}", text);
        }
    }

    #[test]
    fn one_instance_of_a_group_plans_as_the_same_region_written_as_a_concept(pb in problem()) {
        // A table holding one `zone` that every object's place lies in, against the same
        // knowledge with `zone` an ordinary concept (a place that no object takes): the same
        // answer and the same plan; the group's placements name its instance, and its plan
        // is certified.
        let plain = pb.text();
        let mut zone = String::from(
            "size zone [20,60] x [20,40]\n\
             spatial zone <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n",
        );
        for i in 0..pb.things.len() {
            zone.push_str(&format!("spatial c{i} <d[0,inf)[0,inf), d[0,inf)[0,inf)> zone\n"));
        }
        let table = "object table1 : table at [0,60] x [0,40]";
        let ordinary = format!("{plain}concept zone\n{zone}");
        let grouped = format!(
            "{}concept zone group\n{zone}",
            plain.replace(table, &format!("{table} holds 1 zone"))
        );
        let (p, q) = (program(&ordinary), program(&grouped));
        let (a, mut b) = (planned(&p, LIMIT), planned(&q, LIMIT));
        if a["status"] == "timeout" || b["status"] == "timeout" {
            return Ok(());
        }
        if b["status"] == "plan" {
            let r = spatula_validate::validate(&q, &b).expect("the planner's JSON is a plan");
            prop_assert!(r.is_valid(), "{r:#?}\n{grouped}\n{b}");
            let placements = b["placements"].as_array().cloned().unwrap_or_default();
            for pl in placements.iter().filter(|pl| pl["support"] == "table1") {
                prop_assert!(pl["group"] == "zone" && pl["instance"] == 1, "{pl}");
            }
            prop_assert_eq!(b["instances"].as_array().map(Vec::len), Some(1), "{}", b);
            // What the group adds, taken off for the comparison.
            b.as_object_mut().map(|o| o.remove("instances"));
            for pl in b["placements"].as_array_mut().into_iter().flatten() {
                pl.as_object_mut().map(|o| {
                    o.remove("group");
                    o.remove("instance")
                });
            }
        }
        prop_assert_eq!(without_micros(a), without_micros(b), "{}", grouped);
    }

    #[test]
    fn backjumping_finds_the_same_plan_in_no_more_nodes(pb in problem()) {
        // It only skips choices that played no part in a failure: what it leaves out holds no
        // plan, so the first plan found is the same, and so is the answer.
        let text = pb.text();
        same_answer_as_a_weaker_search(&program(&text), &text, LIMIT, chronological)?;
    }

    #[test]
    fn nogoods_find_the_same_plan_in_no_more_nodes(pb in problem()) {
        let text = pb.text();
        same_answer_as_a_weaker_search(&program(&text), &text, LIMIT, forgetful)?;
    }

    #[test]
    fn a_time_out_is_never_reported_as_infeasible(pb in problem()) {
        let p = program(&pb.text());
        let full = planned(&p, LIMIT);
        let tiny = planned(&p, Duration::from_micros(50));
        prop_assert!(
            tiny["status"] == "timeout" || tiny["status"] == full["status"],
            "with a tiny limit: {}, without: {}", tiny["status"], full["status"]
        );
    }

    #[test]
    fn a_constraint_added_to_an_infeasible_problem_never_yields_a_plan(
        pb in problem(),
        deadline in 0i64..=200,
    ) {
        let text = pb.text();
        let p = program(&text);
        if planned(&p, LIMIT)["status"] == "infeasible" {
            let stricter = format!("{text}constraint deadline s0 [0,{deadline}]\n");
            let out = planned(&program(&stricter), LIMIT);
            prop_assert_ne!(&out["status"], "plan", "{}", stricter);
        }
    }
}

/// An atom of a generated operator: predicate index and argument index (`a`, `b`, `c`, `?x`,
/// `?y`).
type AtomIx = (usize, usize);

/// A generated operator: what it achieves, what it requires, whether it uses the arm, its
/// least duration.
type Op = (Vec<AtomIx>, Vec<AtomIx>, bool, i64);

/// A random causal domain: predicates `p0..p3` of one argument over objects `a`, `b`, `c`;
/// operators of two parameters that achieve one or two of them and require up to two, some
/// with the arm; a few initial fluents and goals with time windows. Made to exercise goal regression and the arm,
/// where backjumping must not skip a choice that matters.
#[derive(Clone, Debug)]
struct Causal {
    ops: Vec<Op>,
    facts: Vec<(usize, usize, i64)>,
    goals: Vec<(usize, usize, i64)>,
}

impl Causal {
    fn text(&self) -> String {
        let arg = |k: usize| ["a", "b", "c", "?x", "?y"][k];
        let mut s = String::from("horizon 200\nresource arm = 1\nconcept thing\n");
        for o in ["a", "b", "c"] {
            s += &format!("object {o} : thing\n");
        }
        for (i, (achieves, requires, arm, dur)) in self.ops.iter().enumerate() {
            s += &format!("operator op{i}(?x, ?y)\n  duration [{dur}, inf)\n");
            if *arm {
                s += "  uses arm 1\n";
            }
            for (k, (p, a)) in requires.iter().enumerate() {
                s += &format!("  requires r{k}: p{p}({})\n", arg(*a));
            }
            for (k, (p, a)) in achieves.iter().enumerate() {
                s += &format!("  achieves e{k}: p{p}({})\n  this meets e{k}\n", arg(*a));
            }
            for k in 0..requires.len() {
                s += &format!("  r{k} overlaps this\n");
            }
            s += "end\n";
        }
        for (i, (p, a, end)) in self.facts.iter().enumerate() {
            s += &format!("fluent f{i}: p{p}({}) [[0,0],[{end},{end}]]\n", arg(*a % 3));
        }
        for (i, (p, a, from)) in self.goals.iter().enumerate() {
            s += &format!(
                "goal g{i}: p{p}({}) [[{from},200],[{},200]]\n",
                arg(*a % 3),
                from + 1
            );
        }
        s
    }
}

fn causal() -> impl Strategy<Value = Causal> {
    // Effects name `a`, `b`, `c` or `?x`; preconditions also `?y`, which only they bind: its
    // objects are drawn from the fluents in the network.
    let op = (
        prop::collection::vec((0usize..4, 0usize..4), 1..=2),
        prop::collection::vec((0usize..4, 0usize..5), 0..=2),
        any::<bool>(),
        1i64..=20,
    );
    (
        prop::collection::vec(op, 1..=5),
        prop::collection::vec((0usize..4, 0usize..3, 1i64..=60), 0..=3),
        prop::collection::vec((0usize..4, 0usize..3, 0i64..=120), 1..=3),
    )
        .prop_map(|(ops, facts, goals)| Causal { ops, facts, goals })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn backjumping_changes_no_answer_on_random_causal_domains(c in causal()) {
        let text = c.text();
        let Ok(p) = read(&[Source::new("causal.spl", &text)]) else {
            return Ok(()); // a generated name clash or the like: not a problem of the search
        };
        same_answer_as_a_weaker_search(&p, &text, Duration::from_secs(2), chronological)?;
    }

    #[test]
    fn nogoods_change_no_answer_on_random_causal_domains(c in causal()) {
        let text = c.text();
        let Ok(p) = read(&[Source::new("causal.spl", &text)]) else {
            return Ok(());
        };
        same_answer_as_a_weaker_search(&p, &text, Duration::from_secs(2), forgetful)?;
    }
}

/// `spatula plan --json` on a generated problem; `Some(json)` when it says "infeasible" with
/// an explanation it proved minimal.
fn explained_by_the_binary(test: &str, text: &str) -> Option<Value> {
    let file = crate::util::write_spl(test, "generated.spl", text);
    let json = crate::util::spatula_on("plan", std::slice::from_ref(&file), &["--json"]).json();
    (json["status"] == "infeasible" && json["explanation_proven"] == true).then_some(json)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn every_line_of_an_explanation_is_needed_on_random_causal_domains(c in causal()) {
        let text = c.text();
        if read(&[Source::new("causal.spl", &text)]).is_err() {
            return Ok(());
        }
        let test = "explanation_minimal_causal";
        if let Some(json) = explained_by_the_binary(test, &text) {
            crate::minimal::assert_minimal(test, &text, &json);
        }
    }

    #[test]
    fn every_line_of_an_explanation_is_needed_on_random_tables(pb in problem()) {
        let text = pb.text();
        let test = "explanation_minimal_table";
        if let Some(json) = explained_by_the_binary(test, &text) {
            crate::minimal::assert_minimal(test, &text, &json);
        }
    }
}
