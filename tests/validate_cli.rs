//! `spatula validate PLAN.json FILE... [--json]`: exit 0 for a certified plan, 1 with one line
//! per violation for a broken one, 2 for input that is not a plan or not a program.

use serde_json::Value;

use crate::util;

fn validate(test: &str, plan: &Value, extra: &[&str]) -> util::Run {
    let file = util::write_spl(test, "plan.json", &plan.to_string());
    let mut args: Vec<std::ffi::OsString> = vec!["validate".into(), file.into_os_string()];
    args.extend(util::experiment(1).into_iter().map(|f| f.into_os_string()));
    args.extend(extra.iter().map(|s| (*s).into()));
    util::spatula(&args)
}

#[test]
fn a_certified_plan_exits_0_and_says_so() {
    let (_, plan) = util::plan_json(&util::experiment(1));
    let run = validate("vcli_ok", &plan, &[]);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.stdout.trim(), "valid: the plan is certified");
    let run = validate("vcli_ok", &plan, &["--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(
        run.json(),
        serde_json::json!({"valid": true, "violations": [], "undecided": []})
    );
}

#[test]
fn a_broken_plan_exits_1_with_one_line_per_violation_naming_file_and_line() {
    let (_, mut plan) = util::plan_json(&util::experiment(1));
    // Drop the observed fork: the problem's line 8 of exp1.spl is missing from the plan.
    let fluents = plan["fluents"].as_array_mut().expect("fluents");
    let k = fluents
        .iter()
        .position(|f| f["label"] == "fork")
        .expect("fork");
    fluents.remove(k);
    let run = validate("vcli_broken", &plan, &[]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    let exp1 = util::domain("exp1").display().to_string();
    assert!(
        run.stdout
            .lines()
            .any(|l| l == format!("{exp1}:8: the fluent `fork` is missing from the plan")),
        "{}",
        run.stdout
    );
    let run = validate("vcli_broken", &plan, &["--json"]);
    assert_eq!(run.code, 1);
    let out = run.json();
    assert_eq!(out["valid"], false);
    let kinds: Vec<&str> = out["violations"]
        .as_array()
        .expect("violations")
        .iter()
        .filter_map(|v| v["kind"].as_str())
        .collect();
    assert!(kinds.contains(&"problem_fluent_missing"), "{out}");
}

#[test]
fn an_infeasible_outcome_is_no_plan_and_exits_1() {
    let run = validate(
        "vcli_infeasible",
        &serde_json::json!({"status": "infeasible", "reason": "x", "stats": {}}),
        &[],
    );
    assert_eq!(run.code, 1, "{}", run.stdout);
    assert!(run.stdout.contains("not a plan"), "{}", run.stdout);
}

#[test]
fn input_that_is_not_a_plan_or_not_a_program_exits_2() {
    let t = "vcli_bad";
    let run = validate(t, &serde_json::json!([1, 2]), &[]);
    assert_eq!(run.code, 2, "{}", run.stdout);
    assert!(run.stderr.contains("not a plan"), "{}", run.stderr);
    let bad_json = util::write_spl(t, "bad.json", "{ no");
    let run = util::spatula_on("validate", &[bad_json.clone(), util::domain("g5")], &[]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    let bad_spl = util::write_spl(t, "bad.spl", "concept\n");
    let (_, plan) = util::plan_json(&util::experiment(1));
    let plan_file = util::write_spl(t, "plan.json", &plan.to_string());
    let run = util::spatula_on("validate", &[plan_file, bad_spl], &[]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    let run = util::spatula_on("validate", &[bad_json], &[]);
    assert_eq!(run.code, 2, "the plan alone is not enough: {}", run.stderr);
}
