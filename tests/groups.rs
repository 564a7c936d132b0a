//! Groups (Extension 1 of the language: several place settings per support): every rule the
//! reader enforces is an error at the offending token, for `check` and `plan` alike. Until the
//! planner lays instances out, a program with a group is refused at the group, never planned as
//! if each support had one place per concept.

use crate::bad_input::bad;

/// A table for two, as in the language's specification.
const TABLE_FOR_TWO: &str = "\
horizon 1000
space 1000
concept table support
concept setting group
concept cup
concept fork
size setting [40,48] x [28,34]
spatial setting <d[2,inf)[2,inf), d[2,inf)[2,inf)> table
spatial cup <d[12,inf)[12,inf), d[3,inf)[3,inf)> setting
spatial fork <b[10,15], di> cup
object table1 : table at [0,100] x [0,40] holds 2 setting
";

/// `TABLE_FOR_TWO` and `more`, with the 1-based line and column of `needle` in line `line` of
/// the whole text.
fn with(more: &str, line: u32, needle: &str) -> (String, u32, u32) {
    let text = format!("{TABLE_FOR_TWO}{more}");
    let col = text
        .lines()
        .nth(line as usize - 1)
        .and_then(|l| l.find(needle))
        .map_or(0, |c| c as u32 + 1);
    assert!(col > 0, "`{needle}` is on line {line} of:\n{text}");
    (text, line, col)
}

#[test]
fn a_valid_table_for_two_is_refused_at_the_group_until_instances_are_laid_out() {
    let (text, line, col) = with("", 4, "setting");
    bad(
        "group_valid",
        &text,
        line,
        col,
        &["group", "not yet laid out"],
    );
}

#[test]
fn a_group_has_no_objects() {
    let (text, line, col) = with("object s1 : setting\n", 12, "setting");
    bad(
        "group_object",
        &text,
        line,
        col,
        &["groups have no objects"],
    );
}

#[test]
fn a_group_has_no_other_flag() {
    let text = TABLE_FOR_TWO.replace("concept setting group", "concept setting group fixed");
    bad("group_flag", &text, 4, 23, &["neither a support nor"]);
}

#[test]
fn a_concept_belongs_to_one_group_at_most() {
    let more = "concept bin group\nspatial cup <d, d> bin\n";
    let (text, line, col) = with(more, 13, "bin");
    bad(
        "group_two",
        &text,
        line,
        col,
        &["two groups", "`setting`", "`bin`"],
    );
}

#[test]
fn a_group_belongs_to_no_group() {
    let more = "concept bin group\nspatial bin <d, d> setting\n";
    let (text, line, col) = with(more, 13, "setting");
    bad("group_in_group", &text, line, col, &["between two groups"]);
}

#[test]
fn holds_needs_a_bounded_support() {
    let more = "concept tray support unbounded\nobject tray1 : tray holds 1 setting\n";
    let (text, line, col) = with(more, 13, "1 setting");
    bad(
        "holds_unbounded",
        &text,
        line,
        col,
        &["bounded support", "unbounded"],
    );
    let (text, line, col) = with("object cup1 : cup holds 1 setting\n", 12, "1 setting");
    bad("holds_not_support", &text, line, col, &["not a support"]);
}

#[test]
fn holds_needs_at_least_one_instance_and_a_group() {
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds 0 setting");
    bad("holds_zero", &text, 11, 49, &["1 to 64 instances"]);
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds 2 cup");
    bad("holds_cup", &text, 11, 51, &["`cup` is not a group"]);
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds two setting");
    bad("holds_two", &text, 11, 49, &["number of instances"]);
}

#[test]
fn a_grouped_object_is_seen_only_where_its_group_is_held() {
    let more = "object side1 : table at [0,50] x [0,50]\nobject cup1 : cup\n\
                fluent c: on(cup1, side1) [[0,0],[1,inf)] at [1,6] x [1,6]\n";
    let (text, line, col) = with(more, 14, "fluent");
    bad(
        "group_seen_elsewhere",
        &text,
        line,
        col,
        &["holds no `setting`", "holds K setting"],
    );
}
