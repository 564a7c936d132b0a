//! Wrong input: every kind of error exits 2 and names `file:line:col:` at the offending token
//! with what was expected; wrong command lines exit 2 with the usage. And `check`/`plan` never
//! panic, whatever the bytes (a property over mutated experiment files).

use std::path::{Path, PathBuf};

use proptest::prelude::*;

use crate::util;

/// Writes `text` to `TEST.spl`, runs `check` and `plan` on it and asserts, for both: exit 2,
/// nothing on stdout, the error at `file:line:col:`, and every phrase in stderr. Returns the
/// stderr of `check`.
fn bad(test: &str, text: &str, line: u32, col: u32, phrases: &[&str]) -> String {
    let file = util::write_spl(test, &format!("{test}.spl"), text);
    bad_file(&file, std::slice::from_ref(&file), line, col, phrases)
}

fn bad_file(at: &Path, files: &[PathBuf], line: u32, col: u32, phrases: &[&str]) -> String {
    let mut first = None;
    for cmd in ["check", "plan"] {
        let run = util::spatula_on(cmd, files, &[]);
        assert_eq!(
            run.code, 2,
            "`{cmd}` on bad input exits 2\n--- stdout\n{}--- stderr\n{}",
            run.stdout, run.stderr
        );
        assert!(
            run.stdout.is_empty(),
            "`{cmd}`: nothing on stdout: {}",
            run.stdout
        );
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
        util::assert_at(&run.stderr, at, line, col);
        for p in phrases {
            assert!(
                run.stderr.contains(p),
                "`{cmd}`: expected `{p}` in the message:\n{}",
                run.stderr
            );
        }
        first.get_or_insert(run.stderr);
    }
    first.unwrap_or_default()
}

const CUP: &str = "concept cup\nobject cup1 : cup\n";

#[test]
fn syntax_error_missing_colon() {
    // `object cup1 cup`: the colon is missing before `cup` (column 13).
    bad(
        "syntax",
        "concept cup\nobject cup1 cup\n",
        2,
        13,
        &["expected `:`"],
    );
}

#[test]
fn unknown_concept() {
    bad(
        "unknown_concept",
        "concept cup\nobject cup1 : mug\n",
        2,
        15,
        &["unknown concept `mug`"],
    );
}

#[test]
fn unknown_object() {
    bad(
        "unknown_object",
        &format!("{CUP}fluent f: on(cup2, cup1)\n"),
        3,
        14,
        &["unknown object `cup2`"],
    );
}

#[test]
fn unknown_label_in_a_constraint() {
    bad(
        "unknown_label",
        &format!("{CUP}fluent f: holding(cup1)\nconstraint f before zz\n"),
        4,
        21,
        &["unknown label `zz`"],
    );
}

#[test]
fn unknown_resource() {
    bad(
        "unknown_resource",
        &format!("{CUP}fluent f: holding(cup1) uses arm 1\n"),
        3,
        30,
        &["unknown resource `arm`"],
    );
}

#[test]
fn variable_not_in_the_operator_head() {
    bad(
        "free_variable",
        "operator pick(?obj)\n  achieves h: holding(?thing)\nend\n",
        2,
        23,
        &["`?thing`", "head", "`pick`"],
    );
}

/// The relation names listed in the `{...}` after "smallest convex set" in `msg`.
fn smallest_convex_set(msg: &str) -> Vec<String> {
    let i = msg
        .find("smallest convex set")
        .unwrap_or_else(|| panic!("the message names the smallest convex set: {msg}"));
    let rest = &msg[i..];
    let (open, close) = (
        rest.find('{').expect("`{` of the set"),
        rest.find('}').expect("`}` of the set"),
    );
    let mut v: Vec<String> = rest[open + 1..close]
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    v.sort();
    v
}

fn sorted(names: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

#[test]
fn non_convex_set_names_the_smallest_convex_set() {
    let two = format!("{CUP}fluent f: holding(cup1)\nfluent g: holding(cup1)\n");
    // {before, after}: every one of the four differences can take either sign, so the hull is
    // the whole algebra.
    let msg = bad(
        "non_convex_all",
        &format!("{two}constraint f {{before, after}} g\n"),
        5,
        14,
        &["not convex", "{before, after}"],
    );
    let all = [
        "before",
        "after",
        "meets",
        "met-by",
        "overlaps",
        "overlapped-by",
        "during",
        "contains",
        "starts",
        "started-by",
        "finishes",
        "finished-by",
        "equals",
    ];
    assert_eq!(smallest_convex_set(&msg), sorted(&all), "{msg}");
    // {before, overlaps}: a starts first and ends first (D0 > 0, D3 > 0) and D2 is free, which
    // meets also satisfies.
    let msg = bad(
        "non_convex_meets",
        &format!("{two}constraint f {{before, overlaps}} g\n"),
        5,
        14,
        &["not convex"],
    );
    assert_eq!(
        smallest_convex_set(&msg),
        sorted(&["before", "meets", "overlaps"]),
        "{msg}"
    );
}

#[test]
fn bound_with_lower_above_upper() {
    // `fluent f: holding(cup1) [[5,3],...`: the start bound `[5,3]` is at column 26.
    bad(
        "bad_bound",
        &format!("{CUP}fluent f: holding(cup1) [[5,3],[1,inf)]\n"),
        3,
        26,
        &["[5,3]"],
    );
}

#[test]
fn inf_as_a_lower_bound() {
    bad(
        "inf_lower",
        &format!("{CUP}fluent f: holding(cup1) [[inf,3],[1,inf)]\n"),
        3,
        27,
        &["`inf`", "upper bound"],
    );
}

#[test]
fn horizon_and_space_at_most_two_to_the_29() {
    bad(
        "horizon_big",
        "horizon 536870913\n",
        1,
        9,
        &["horizon", "2^29"],
    );
    bad("space_big", "space 536870913\n", 1, 7, &["space", "2^29"]);
    // 2^29 itself is allowed.
    let ok = util::write_spl(
        "horizon_big",
        "max.spl",
        "horizon 536870912\nspace 536870912\n",
    );
    let run = util::spatula_on("check", &[ok], &[]);
    assert_eq!(run.code, 0, "2^29 is allowed: {}", run.stderr);
}

#[test]
fn empty_file() {
    bad("empty", "", 1, 1, &["empty"]);
}

#[test]
fn bytes_that_are_not_utf8() {
    let t = "not_utf8";
    let file = util::write_raw(t, "raw.spl", &[0xff, 0xfe]);
    bad_file(&file, std::slice::from_ref(&file), 1, 1, &["UTF-8"]);
    // A bad byte further on is placed on its line: `# caf\xe9` has it in column 6 of line 2.
    let file = util::write_raw(t, "later.spl", b"concept cup\n# caf\xe9\n");
    bad_file(&file, std::slice::from_ref(&file), 2, 6, &["UTF-8"]);
}

#[test]
fn two_objects_of_one_concept_on_one_support() {
    let text = "concept table support
concept cup
size cup [5,5] x [5,5]
spatial cup <d, d> table
object table1 : table at [0,100] x [0,100]
object cup1 : cup
object cup2 : cup
fluent c1: on(cup1, table1) [[0,0],[1,inf)] at [10,15] x [10,15]
fluent c2: on(cup2, table1) [[0,0],[1,inf)] at [50,55] x [50,55]
";
    // The error is at the declaration that puts the second cup on table1.
    bad("two_cups", text, 9, 1, &["`cup1`", "`cup2`", "`table1`"]);
}

#[test]
fn error_in_a_later_file_names_that_file_and_its_own_lines() {
    let t = "later_file";
    let second = util::write_spl(t, "problem.spl", "object fork1 : fork\nobject cup1 : mug\n");
    let files = [util::domain("g5"), second.clone()];
    bad_file(&second, &files, 2, 15, &["unknown concept `mug`"]);
}

#[test]
fn file_that_does_not_exist() {
    let missing = util::dir("missing").join("no-such-file.spl");
    for cmd in ["check", "plan"] {
        let run = util::spatula_on(cmd, std::slice::from_ref(&missing), &[]);
        assert_eq!(run.code, 2, "{}", run.stderr);
        assert!(
            run.stderr.contains(&missing.display().to_string()),
            "names the file: {}",
            run.stderr
        );
        assert!(run.stderr.contains("cannot read"), "{}", run.stderr);
    }
}

/// Runs `spatula ARGS` and asserts exit 2 with clap's message (which points to `--help`) and
/// `phrase` on stderr.
fn usage_error(args: &[&str], phrase: &str) {
    let run = util::spatula(args);
    assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
    assert!(run.stdout.is_empty(), "{args:?}: {}", run.stdout);
    assert!(run.stderr.contains("--help"), "{args:?}: {}", run.stderr);
    assert!(
        run.stderr.contains(phrase),
        "{args:?}: expected `{phrase}`: {}",
        run.stderr
    );
}

#[test]
fn command_line_errors_print_the_usage() {
    let g5 = util::domain("g5");
    let g5 = g5.to_str().expect("utf-8 path");
    usage_error(&[], "plan");
    usage_error(&["plan"], "<FILE>...");
    usage_error(&["check", "--json"], "<FILE>...");
    usage_error(&["check", "--bogus", g5], "--bogus");
    usage_error(&["plan", g5, "--frobnicate"], "--frobnicate");
    usage_error(&["frob", g5], "frob");
    usage_error(&["plan", g5, "--timeout-ms", "soon"], "soon");
    usage_error(&["plan", g5, "--timeout-ms"], "--timeout-ms");
    // And `--help` is not an error.
    let run = util::spatula(&["--help"]);
    assert_eq!(run.code, 0);
    assert!(run.stdout.contains("Usage: spatula"), "{}", run.stdout);
}

/// One edit of a text: delete, insert or replace at a position.
#[derive(Clone, Debug)]
enum Edit {
    Delete(prop::sample::Index),
    Insert(prop::sample::Index, &'static str),
    Replace(prop::sample::Index, &'static str),
}

const PIECES: &[&str] = &[
    " ",
    "\n",
    ":",
    ",",
    "[",
    "]",
    "(",
    ")",
    "{",
    "}",
    "?",
    "#",
    "-",
    "0",
    "7",
    "99999999999",
    "a",
    "z",
    "inf",
    "end",
    "é",
    "\u{0}",
    "<",
    ">",
];

fn edit() -> impl Strategy<Value = Edit> {
    let piece = prop::sample::select(PIECES);
    prop_oneof![
        any::<prop::sample::Index>().prop_map(Edit::Delete),
        (any::<prop::sample::Index>(), piece.clone()).prop_map(|(i, p)| Edit::Insert(i, p)),
        (any::<prop::sample::Index>(), piece).prop_map(|(i, p)| Edit::Replace(i, p)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<String> = text.chars().map(String::from).collect();
    for e in edits {
        match e {
            Edit::Delete(i) if !chars.is_empty() => {
                chars.remove(i.index(chars.len()));
            }
            Edit::Insert(i, p) => chars.insert(i.index(chars.len() + 1), p.to_string()),
            Edit::Replace(i, p) if !chars.is_empty() => {
                let k = i.index(chars.len());
                chars[k] = p.to_string();
            }
            _ => {}
        }
    }
    chars.concat()
}

/// Does `stderr` place an error at `FILE:line:col:` for one of `files`?
fn names_a_position(stderr: &str, files: &[PathBuf]) -> bool {
    files.iter().any(|f| {
        let key = format!("{}:", f.display());
        stderr.match_indices(&key).any(|(i, _)| {
            let rest = &stderr[i + key.len()..];
            let mut parts = rest.splitn(3, ':');
            let num = |s: Option<&str>| {
                s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()))
            };
            num(parts.next()) && num(parts.next()) && parts.next().is_some()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 40,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Mutated experiment files never make `check` or `plan` panic: exit 0, 1 or 2 (3 too for a
    /// time-limited `plan`), and a bad-input error names a file, line and column.
    #[test]
    fn mutated_experiments_never_panic(
        exp in 1u32..=5,
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let mut files = util::experiment(exp);
        let k = which.index(files.len());
        let text = std::fs::read_to_string(&files[k]).expect("experiment file");
        let name = files[k].file_name().expect("file name").to_string_lossy().into_owned();
        files[k] = util::write_spl("mutated", &name, &apply(&text, &edits));
        let check = util::spatula_on("check", &files, &[]);
        prop_assert!(
            [0, 1, 2].contains(&check.code),
            "check exited {}: {}", check.code, check.stderr
        );
        prop_assert!(!check.stderr.contains("panicked"), "check panicked: {}", check.stderr);
        if check.code == 2 {
            prop_assert!(
                names_a_position(&check.stderr, &files),
                "a bad-input error names file:line:col: {}", check.stderr
            );
        }
        let plan = util::spatula_on("plan", &files, &["--json", "--timeout-ms", "2000"]);
        prop_assert!(
            [0, 1, 2, 3].contains(&plan.code),
            "plan exited {}: {}", plan.code, plan.stderr
        );
        prop_assert!(!plan.stderr.contains("panicked"), "plan panicked: {}", plan.stderr);
        prop_assert_eq!(
            plan.code == 2, check.code == 2,
            "check and plan agree on what is bad input: {} / {}", check.stderr, plan.stderr
        );
    }
}
