//! Wrong input: every kind of error exits 2 and names `file:line:col:` at the offending token
//! with what was expected; wrong command lines exit 2 with the usage. And `check`/`plan` never
//! panic, whatever the bytes (a property over mutated experiment files).

use std::path::{Path, PathBuf};

use proptest::prelude::*;

use crate::util;

/// Writes `text` to `TEST.spl`, runs `check` and `plan` on it and asserts, for both: exit 2,
/// nothing on stdout, the error at `file:line:col:`, and every phrase in stderr. Returns the
/// stderr of `check`.
pub(crate) fn bad(test: &str, text: &str, line: u32, col: u32, phrases: &[&str]) -> String {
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

/// Asserts that `stderr` shows `source` (a line of the input) and, on the line below it, carets
/// exactly under the first `span` of that line, and nothing else on the caret line.
fn assert_caret(stderr: &str, source: &str, span: &str) {
    let lines: Vec<&str> = stderr.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.ends_with(&format!("| {source}")))
        .unwrap_or_else(|| panic!("the source line `{source}` is shown:\n{stderr}"));
    let shown = lines[at];
    let under = lines.get(at + 1).copied().unwrap_or("");
    let want = shown.len() - source.len() + source.find(span).expect("span in the line");
    let carets: Vec<usize> = under.match_indices('^').map(|(i, _)| i).collect();
    assert_eq!(
        carets,
        (want..want + span.len()).collect::<Vec<_>>(),
        "carets under `{span}`:\n{shown}\n{under}"
    );
    assert!(
        under.trim_start().starts_with("| "),
        "the caret line has the gutter: {under:?}"
    );
}

#[test]
fn the_caret_is_under_the_span() {
    let err = bad(
        "caret_name",
        "concept cup\nobject cup1 : mug\n",
        2,
        15,
        &["unknown concept `mug`"],
    );
    // The first line is still `error: FILE:line:col: message`, then the source and the caret.
    assert!(err.starts_with("error: "), "{err}");
    assert!(err
        .lines()
        .next()
        .is_some_and(|l| l.contains(":2:15: unknown concept")));
    assert_caret(&err, "object cup1 : mug", "mug");
    assert!(err.contains(" 2 | object cup1 : mug"), "{err}");
    // A bound is underlined whole, a token alone otherwise; tabs before it do not shift it.
    let err = bad(
        "caret_bound",
        &format!("{CUP}fluent f: holding(cup1)  [[5,3],[1,inf)]\n"),
        3,
        27,
        &["[5,3]"],
    );
    assert_caret(&err, "fluent f: holding(cup1)  [[5,3],[1,inf)]", "[5,3]");
    let err = bad("caret_tab", "\tobject\t: cup\n", 1, 9, &["object name"]);
    assert_caret(&err, "\tobject\t: cup", ":");
    // The lexer's faults too: the whole integer that is too large.
    let err = bad(
        "caret_int",
        "horizon 99999999999999999999\n",
        1,
        9,
        &["too large"],
    );
    assert_caret(&err, "horizon 99999999999999999999", "99999999999999999999");
    // No colours when stderr is not a terminal.
    assert!(!err.contains('\x1b'), "{err:?}");
}

#[test]
fn a_misspelt_name_gets_did_you_mean() {
    let text = "concept cup\nconcept table support\nobject table1 : table at [0,9] x [0,9]\n\
                object cup1 : cup\nfluent f: on(cup1, tabel1)\n";
    let err = bad(
        "did_you_mean_object",
        text,
        5,
        20,
        &["unknown object `tabel1`"],
    );
    assert_caret(&err, "fluent f: on(cup1, tabel1)", "tabel1");
    assert_eq!(
        err.lines().last(),
        Some("help: did you mean `table1`?"),
        "{err}"
    );
    let err = bad(
        "did_you_mean_concept",
        "concept cup\nobject cup1 : cpu\n",
        2,
        15,
        &["help: did you mean `cup`?"],
    );
    assert_caret(&err, "object cup1 : cpu", "cpu");
    bad(
        "did_you_mean_keyword",
        "concept cup\nobjetc cup1 : cup\n",
        2,
        1,
        &["help: did you mean `object`?"],
    );
    bad(
        "did_you_mean_relation",
        &format!("{CUP}fluent f: holding(cup1)\nfluent g: holding(cup1)\nconstraint f befor g\n"),
        5,
        14,
        &["unknown relation `befor`", "help: did you mean `before`?"],
    );
}

#[test]
fn an_unrelated_name_gets_no_suggestion() {
    let label = format!("{CUP}fluent f: holding(cup1)\nconstraint f before zz\n");
    for (test, text, line, col) in [
        ("no_hint_concept", "concept cup\nobject cup1 : mug\n", 2, 15),
        ("no_hint_label", label.as_str(), 4, 21),
        ("no_hint_decl", "concept cup\nwidget cup1\n", 2, 1),
    ] {
        let err = bad(test, text, line, col, &[]);
        assert!(
            !err.contains("help:") && !err.contains("did you mean"),
            "{test}: no suggestion: {err}"
        );
    }
}

#[test]
fn json_gives_the_error_on_stdout_too() {
    let t = "json_error";
    let file = util::write_spl(t, "bad.spl", "concept cup\nobject cup1 : cpu\n");
    for cmd in ["check", "plan"] {
        let run = util::spatula_on(cmd, std::slice::from_ref(&file), &["--json"]);
        assert_eq!(run.code, 2, "`{cmd} --json` exits 2: {}", run.stderr);
        util::assert_at(&run.stderr, &file, 2, 15);
        assert!(
            run.stderr.contains("help: did you mean `cup`?"),
            "{}",
            run.stderr
        );
        let v = run.json();
        assert_eq!(v["status"], "error", "{v}");
        let e = &v["error"];
        assert_eq!(e["file"], file.display().to_string(), "{v}");
        assert_eq!(
            (e["line"].as_u64(), e["col"].as_u64(), e["len"].as_u64()),
            (Some(2), Some(15), Some(3)),
            "{v}"
        );
        assert!(
            e["message"]
                .as_str()
                .is_some_and(|m| m.starts_with("unknown concept `cpu`")),
            "{v}"
        );
        assert_eq!(e["hint"], "did you mean `cup`?", "{v}");
    }
    // No hint is null; a file that cannot be read has no position.
    let file = util::write_spl(t, "unrelated.spl", "concept cup\nobject cup1 : mug\n");
    let v = util::spatula_on("check", std::slice::from_ref(&file), &["--json"]).json();
    assert!(v["error"]["hint"].is_null(), "{v}");
    let missing = util::dir(t).join("no-such-file.spl");
    let run = util::spatula_on("plan", std::slice::from_ref(&missing), &["--json"]);
    assert_eq!(run.code, 2);
    let v = run.json();
    assert_eq!(v["status"], "error");
    assert!(v["error"]["line"].is_null(), "{v}");
    assert!(
        v["error"]["message"]
            .as_str()
            .is_some_and(|m| m.contains("cannot read")),
        "{v}"
    );
}

/// Fuzzing found it: a capacity of 2^63 - 2 and two overlapping users of 2^62 each made the
/// planner's usage sum wrap, and the plan over-used the resource. Such numbers are now refused.
#[test]
fn capacities_and_amounts_past_two_to_the_29_are_refused() {
    let users = "concept thing\nobject a : thing\nobject b : thing\n\
                 fluent fa: holding(a) [[0,0],[10,10]] uses r 4611686018427387904\n\
                 fluent fb: holding(b) [[0,0],[10,10]] uses r 4611686018427387904\n\
                 goal g: holding(a)\n";
    let err = bad(
        "huge_capacity",
        &format!("resource r = 9223372036854775806\n{users}"),
        1,
        14,
        &["capacity", "9223372036854775806", "2^29"],
    );
    assert_caret(
        &err,
        "resource r = 9223372036854775806",
        "9223372036854775806",
    );
    bad(
        "huge_amount",
        &format!("resource r = 1\n{users}"),
        5,
        46,
        &["amount", "4611686018427387904", "2^29"],
    );
    // 2^29 itself is allowed, and two users of 2^29 over-use a capacity of 2^29: no plan.
    let ok = util::write_spl(
        "huge_capacity",
        "max.spl",
        "resource r = 536870912\nconcept thing\nobject a : thing\nobject b : thing\n\
         fluent fa: holding(a) [[0,0],[10,10]] uses r 536870912\n\
         fluent fb: holding(b) [[0,0],[10,10]] uses r 536870912\n",
    );
    let run = util::spatula_on("plan", &[ok], &[]);
    assert_eq!(run.code, 1, "no plan: {}{}", run.stdout, run.stderr);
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
    " holds 2 setting",
    " group",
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

    /// Mutated experiment files (and the one-setting example, for the group syntax) never make
    /// `check` or `plan` panic: exit 0, 1 or 2 (3 too for a time-limited `plan`), and a
    /// bad-input error names a file, line and column.
    #[test]
    fn mutated_experiments_never_panic(
        exp in 1u32..=6,
        which in any::<prop::sample::Index>(),
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let mut files = match exp {
            6 => vec![util::domain("one-setting")],
            n => util::experiment(n),
        };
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
