//! `spatula validate PLAN.json FILE... [--json]`: the plan certificate (`spatula-validate`) on a
//! plan and the program it was made from.

use serde_json::{json, Value};
use spatula_validate::{validate_with, Options};

use crate::inputs::read_program;
use crate::{EXIT_BAD_INPUT, EXIT_NO, EXIT_OK, EXIT_TIMEOUT};

/// Validates the plan at `plan_path` against `files`; prints each violation on its own line (or
/// `{"valid": .., "violations": [{"kind": .., "message": ..}], "undecided": [..]}` with
/// `json`). Exits 0 when the plan is certified, 1 when it is not, 2 on bad input, and 3 when a
/// check ran past its budget (the plan is neither accepted nor rejected).
pub fn run(plan_path: &str, files: &[String], json: bool) -> u8 {
    let program = match read_program(files) {
        Ok(p) => p,
        Err(e) => {
            e.report(json);
            return EXIT_BAD_INPUT;
        }
    };
    let plan: Value = match std::fs::read(plan_path)
        .map_err(|e| format!("{plan_path}: cannot read the file: {e}"))
        .and_then(|b| serde_json::from_slice(&b).map_err(|e| format!("{plan_path}: not JSON: {e}")))
    {
        Ok(v) => v,
        Err(msg) => {
            eprintln!("spatula: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let options = Options {
        files: files.to_vec(),
        ..Options::default()
    };
    let report = match validate_with(&program, &plan, &options) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("spatula: {plan_path}: not a plan: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    if json {
        let violations: Vec<Value> = report
            .violations
            .iter()
            .map(|v| json!({"kind": v.kind(), "message": v.to_string()}))
            .collect();
        let undecided: Vec<Value> = report
            .undecided
            .iter()
            .map(|u| json!({"support": u.support, "message": u.to_string()}))
            .collect();
        println!(
            "{}",
            json!({"valid": report.is_valid(), "violations": violations, "undecided": undecided})
        );
    } else {
        for v in &report.violations {
            println!("{v}");
        }
        for u in &report.undecided {
            println!("{u}");
        }
        if report.is_valid() {
            println!("valid: the plan is certified");
        }
    }
    if !report.violations.is_empty() {
        EXIT_NO
    } else if !report.undecided.is_empty() {
        EXIT_TIMEOUT
    } else {
        EXIT_OK
    }
}
