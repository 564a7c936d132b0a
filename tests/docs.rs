//! The `spl` blocks of `docs/language.md`, read in order, are one program; the page says what
//! `check` and `plan` make of it, and this holds them to it (so the examples cannot drift).

use crate::util;

/// The program of `docs/language.md`: its `spl` code blocks, in order.
fn program_of_the_page() -> String {
    let page = std::fs::read_to_string(util::root().join("docs/language.md"))
        .unwrap_or_else(|e| panic!("docs/language.md: {e}"));
    let mut program = String::new();
    let mut inside = false;
    for line in page.lines() {
        match (inside, line.trim_end()) {
            (false, "```spl") => inside = true,
            (true, "```") => inside = false,
            (true, l) => {
                program.push_str(l);
                program.push('\n');
            }
            _ => {}
        }
    }
    assert!(!inside, "an `spl` block is not closed");
    program
}

#[test]
fn the_language_page_is_one_program_that_checks_and_plans_as_it_says() {
    let text = program_of_the_page();
    assert!(text.contains("operator place"), "{text}");
    let file = util::write_spl("docs_language", "language.spl", &text);
    let files = vec![file];

    // check: the fork and the knife break the knowledge; moving both restores it.
    let (run, report) = util::check_json(&files);
    assert_eq!(run.code, 1, "{}{report}", run.stderr);
    let layout = &report["layouts"][0];
    assert_eq!(layout["support"], "table1", "{report}");
    assert_eq!(
        layout["breaking"],
        serde_json::json!(["fork", "knife"]),
        "{report}"
    );
    assert_eq!(
        layout["replace"],
        serde_json::json!(["fork1", "knife1"]),
        "{report}"
    );

    // plan: the cup waits on the tray, fork and knife are re-placed, the lamp stays.
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}{plan}", run.stderr);
    let acts = util::actions(&plan);
    assert_eq!(acts[0].name, "place", "{plan}");
    assert_eq!(acts[0].args, ["cup1", "tray1"], "{plan}");
    let placed = |obj: &str| {
        plan["placements"]
            .as_array()
            .and_then(|ps| ps.iter().find(|p| p["object"] == obj))
            .unwrap_or_else(|| panic!("no placement of {obj}: {plan}"))["moved"]
            .clone()
    };
    for obj in ["cup1", "fork1", "knife1"] {
        assert_eq!(placed(obj), true, "{obj}: {plan}");
    }
    assert_eq!(placed("lamp1"), false, "the fixed lamp stays: {plan}");
}
