//! The parser's tests: the shared domain files, every declaration form, errors with their
//! line and column, and random or mutated text that must never panic.

use super::*;
use proptest::prelude::*;

const G5: &str = include_str!("../../../examples/domains/g5.spl");
const PR2: &str = include_str!("../../../examples/domains/pr2.spl");
const LAYOUT_LEFT: &str = include_str!("../../../examples/domains/layout-left.spl");
const LAYOUT_RIGHT: &str = include_str!("../../../examples/domains/layout-right.spl");
const EXP1: &str = include_str!("../../../examples/domains/exp1.spl");
const EXP2: &str = include_str!("../../../examples/domains/exp2.spl");
const EXP3: &str = include_str!("../../../examples/domains/exp3.spl");
const EXP4: &str = include_str!("../../../examples/domains/exp4.spl");
const EXP5: &str = include_str!("../../../examples/domains/exp5.spl");

const ALL: [(&str, &str); 9] = [
    ("g5.spl", G5),
    ("pr2.spl", PR2),
    ("layout-left.spl", LAYOUT_LEFT),
    ("layout-right.spl", LAYOUT_RIGHT),
    ("exp1.spl", EXP1),
    ("exp2.spl", EXP2),
    ("exp3.spl", EXP3),
    ("exp4.spl", EXP4),
    ("exp5.spl", EXP5),
];

fn parse_one(text: &str) -> Result<Vec<Decl>, LangError> {
    parse(&[Source::new("t.spl", text)])
}

fn parse_err(text: &str) -> LangError {
    parse_one(text).unwrap_err()
}

fn assert_err(text: &str, line: u32, col: u32, phrase: &str) {
    let e = parse_err(text);
    assert_eq!(
        (e.line, e.col),
        (line, col),
        "wrong position for {text:?}: {e}"
    );
    assert!(e.message.contains(phrase), "{phrase:?} not in: {e}");
}

fn operators(decls: &[Decl]) -> Vec<&Operator> {
    decls
        .iter()
        .filter_map(|d| match d {
            Decl::Operator(op) => Some(op),
            _ => None,
        })
        .collect()
}

fn fluent<'a>(decls: &'a [Decl], label: &str) -> &'a FluentDecl {
    decls
        .iter()
        .find_map(|d| match d {
            Decl::Fluent(f) | Decl::Goal(f) if f.label.name == label => Some(&**f),
            _ => None,
        })
        .unwrap()
}

fn exact(b: &Option<Bound>) -> i64 {
    let r = b.unwrap().range;
    assert_eq!(r.lo, r.hi);
    r.lo
}

fn const_names(args: &[Term]) -> Vec<&str> {
    args.iter()
        .map(|t| match t {
            Term::Const(i) | Term::Var(i) => i.name.as_str(),
        })
        .collect()
}

#[test]
fn every_shared_domain_file_parses_alone_and_in_runs() {
    for (name, text) in ALL {
        let decls = parse(&[Source::new(name, text)]);
        assert!(decls.is_ok(), "{name}: {:?}", decls.err());
    }
    let runs: [&[&str]; 5] = [
        &[G5, LAYOUT_RIGHT, EXP1],
        &[G5, LAYOUT_RIGHT, EXP2],
        &[G5, LAYOUT_LEFT, EXP3],
        &[PR2, EXP4],
        &[PR2, EXP5],
    ];
    for run in runs {
        let sources: Vec<Source> = run
            .iter()
            .enumerate()
            .map(|(i, t)| Source::new(format!("f{i}.spl"), *t))
            .collect();
        assert!(parse(&sources).is_ok());
    }
}

#[test]
fn g5_declarations() {
    let decls = parse_one(G5).unwrap();
    assert!(matches!(decls[0], Decl::Horizon(100000, _)));
    assert!(matches!(decls[1], Decl::Space(1000, _)));
    match &decls[2] {
        Decl::Resource {
            name,
            params,
            capacity,
        } => {
            assert_eq!((name.name.as_str(), params.len(), *capacity), ("arm", 0, 1));
        }
        d => panic!("{d:?}"),
    }
    match &decls[3] {
        Decl::Resource { name, params, .. } => {
            assert_eq!(name.name, "located");
            assert_eq!(params[0].name, "obj");
        }
        d => panic!("{d:?}"),
    }
    match &decls[5] {
        Decl::Concept { name, flags } => {
            assert_eq!(name.name, "tray");
            let flags: Vec<ConceptFlag> = flags.iter().map(|f| f.0).collect();
            assert_eq!(flags, vec![ConceptFlag::Support, ConceptFlag::Unbounded]);
        }
        d => panic!("{d:?}"),
    }
    let size = decls
        .iter()
        .find_map(|d| match d {
            Decl::Size {
                concept,
                width,
                height,
            } if concept.name == "fork" => Some((width.range, height.range)),
            _ => None,
        })
        .unwrap();
    assert_eq!(size, (Range::new(4, 5), Range::new(15, 18)));
    let spatial = decls
        .iter()
        .find_map(|d| match d {
            Decl::Spatial { a, rx, ry, b } if a.name == "fork" => Some((rx, ry, b)),
            _ => None,
        })
        .unwrap();
    match spatial {
        (
            RelationExpr::Atomic {
                rel: Allen::During,
                bounds: bx,
                ..
            },
            RelationExpr::Atomic {
                rel: Allen::During,
                bounds: by,
                ..
            },
            b,
        ) => {
            let bx: Vec<Range> = bx.iter().map(|b| b.range).collect();
            let by: Vec<Range> = by.iter().map(|b| b.range).collect();
            assert_eq!(bx, vec![Range::at_least(5), Range::at_least(5)]);
            assert_eq!(by, vec![Range::new(5, 20), Range::at_least(5)]);
            assert_eq!(b.name, "table");
        }
        s => panic!("{s:?}"),
    }
    let table = decls
        .iter()
        .find_map(|d| match d {
            Decl::Object {
                name, concept, at, ..
            } if name.name == "table1" => Some((concept, at)),
            _ => None,
        })
        .unwrap();
    assert_eq!(table.0.name, "table");
    let at = table.1.as_deref().unwrap();
    assert_eq!(
        [exact(&at.x1), exact(&at.x2), exact(&at.y1), exact(&at.y2)],
        [0, 58, 0, 58]
    );
}

#[test]
fn g5_operators() {
    let decls = parse_one(G5).unwrap();
    let ops = operators(&decls);
    assert_eq!(ops.len(), 2);
    let pick = ops[0];
    assert_eq!(pick.head.predicate.name, "pick");
    assert_eq!(const_names(&pick.head.args), vec!["obj", "loc"]);
    assert!(matches!(pick.head.args[0], Term::Var(_)));
    assert!(matches!(
        &pick.items[0],
        OperatorItem::Unary {
            kind: UnaryKind::Duration,
            target: None,
            bound
        } if bound.range == Range::at_least(5)
    ));
    assert!(matches!(&pick.items[1], OperatorItem::Uses(u) if u[0].resource.name == "arm"));
    match &pick.items[3] {
        OperatorItem::Achieves(f) => {
            assert_eq!(f.label.name, "h");
            assert_eq!(f.atom.predicate.name, "holding");
            assert_eq!(f.uses.len(), 2);
            assert_eq!(f.uses[1].resource.name, "located");
            assert_eq!(const_names(&f.uses[1].args), vec!["obj"]);
            assert_eq!(f.uses[1].amount, 1);
        }
        i => panic!("{i:?}"),
    }
    match &pick.items[5] {
        OperatorItem::Relation {
            a,
            rel: RelationExpr::Atomic { rel, bounds, .. },
            b,
        } => {
            assert_eq!(
                (a.name.as_str(), *rel, b.name.as_str()),
                ("h", Allen::MetBy, "this")
            );
            assert!(bounds.is_empty());
        }
        i => panic!("{i:?}"),
    }
    let place = ops[1];
    assert_eq!(place.head.predicate.name, "place");
    assert_eq!(place.items.len(), 6);
    assert!(matches!(&place.items[2], OperatorItem::Requires(f) if f.label.name == "h"));
    match &place.items[5] {
        OperatorItem::Relation {
            a,
            rel: RelationExpr::Set { members, span },
            b,
        } => {
            assert_eq!((a.name.as_str(), b.name.as_str()), ("this", "o"));
            let rels: Vec<Allen> = members.iter().map(|m| m.0).collect();
            assert_eq!(rels, vec![Allen::Starts, Allen::Overlaps]);
            assert_eq!((span.line, span.col), (41, 8));
            assert_eq!((members[1].1.line, members[1].1.col), (41, 17));
        }
        i => panic!("{i:?}"),
    }
}

#[test]
fn pr2_has_four_operators() {
    let decls = parse_one(PR2).unwrap();
    let ops = operators(&decls);
    let names: Vec<&str> = ops.iter().map(|o| o.head.predicate.name.as_str()).collect();
    assert_eq!(names, vec!["move", "sense", "pick", "place"]);
    // `b` is a label there even though it is also the short name of `before`.
    assert!(matches!(
        &ops[0].items[5],
        OperatorItem::Relation { a, rel: RelationExpr::Atomic { rel: Allen::MetBy, .. }, b }
            if a.name == "b" && b.name == "this"
    ));
}

#[test]
fn exp1_fluents() {
    let decls = parse_one(EXP1).unwrap();
    let fork = fluent(&decls, "fork");
    assert!(matches!(decls[3], Decl::Fluent(_)));
    assert_eq!(fork.atom.predicate.name, "on");
    assert_eq!(const_names(&fork.atom.args), vec!["fork1", "table1"]);
    assert!(matches!(fork.atom.args[0], Term::Const(_)));
    let iv = fork.interval.unwrap();
    assert_eq!(iv.start.range, Range::exact(0));
    assert_eq!(iv.end.range, Range::at_least(1));
    let at = fork.at.as_ref().unwrap();
    assert_eq!(
        [exact(&at.x1), exact(&at.x2), exact(&at.y1), exact(&at.y2)],
        [24, 28, 10, 26]
    );
    assert_eq!((at.span.line, at.span.col), (8, 50));
    assert_eq!(fork.uses.len(), 1);
    assert_eq!(fork.uses[0].resource.name, "located");
    assert_eq!(const_names(&fork.uses[0].args), vec!["fork1"]);
    assert_eq!(fork.uses[0].amount, 1);
    let held = fluent(&decls, "held");
    assert_eq!(held.uses.len(), 2);
    assert!(held.at.is_none());
    let cup = fluent(&decls, "cup");
    assert!(matches!(decls.last(), Some(Decl::Goal(_))));
    assert!(cup.interval.is_none() && cup.at.is_none() && cup.uses.is_empty());
    assert_eq!((cup.span.line, cup.span.col), (10, 1));
}

#[test]
fn multi_file_spans_carry_the_file_index() {
    let sources = [
        Source::new("g5.spl", G5),
        Source::new("layout-right.spl", LAYOUT_RIGHT),
        Source::new("exp1.spl", EXP1),
    ];
    let decls = parse(&sources).unwrap();
    let spatial_files: Vec<u32> = decls
        .iter()
        .filter_map(|d| match d {
            Decl::Spatial { a, .. } => Some(a.span.file),
            _ => None,
        })
        .collect();
    assert_eq!(spatial_files, vec![0, 0, 0, 1, 1]);
    let fork = fluent(&decls, "fork");
    assert_eq!(
        fork.span,
        Span {
            file: 2,
            line: 8,
            col: 1,
            len: 6
        }
    );
    let e = parse(&[
        Source::new("a.spl", "horizon 10\n"),
        Source::new("b.spl", "concept x\n  object"),
    ])
    .unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), ("b.spl", 2, 9));
    assert!(e.message.contains("found end of input"), "{e}");
}

#[test]
fn the_whole_grammar() {
    let text = "
        resource r(?a, ?b) = 3
        concept c fixed movable
        object o : c at x1[0,5] y2[3,inf)
        object p : c at [1,2] x [3,4]
        operator op(?x, k)
          release h [0,10]
          deadline [0,100]
          uses r(?x, k) 2, s 1
          requires h: p()
          achieves e: q(?x)
          this b^-1[3,4] h
          e overlaps[1,2][1,inf)[0,0] this
        end
        fluent f: p() uses s 1 at y1[1,1]
        goal g: q(a) [[0,5],[5,inf)]
        constraint f {b, m} g
        constraint deadline g [0,1000]
        constraint duration f [-3,7]
    ";
    let decls = parse_one(text).unwrap();
    assert_eq!(decls.len(), 10);
    match &decls[2] {
        Decl::Object { at: Some(at), .. } => {
            assert_eq!(at.x1.unwrap().range, Range::new(0, 5));
            assert!(at.x2.is_none() && at.y1.is_none());
            assert_eq!(at.y2.unwrap().range, Range::at_least(3));
        }
        d => panic!("{d:?}"),
    }
    let op = operators(&decls)[0];
    assert!(matches!(op.head.args[1], Term::Const(_)));
    assert!(matches!(
        &op.items[0],
        OperatorItem::Unary { kind: UnaryKind::Release, target: Some(t), .. } if t.name == "h"
    ));
    assert!(matches!(
        &op.items[1],
        OperatorItem::Unary {
            kind: UnaryKind::Deadline,
            target: None,
            ..
        }
    ));
    assert!(matches!(&op.items[3], OperatorItem::Requires(f) if f.atom.args.is_empty()));
    let rel_of = |item: &OperatorItem| match item {
        OperatorItem::Relation {
            rel: RelationExpr::Atomic { rel, bounds, .. },
            ..
        } => Some((*rel, bounds.iter().map(|b| b.range).collect::<Vec<_>>())),
        _ => None,
    };
    assert_eq!(
        rel_of(&op.items[5]),
        Some((Allen::After, vec![Range::new(3, 4)]))
    );
    assert_eq!(
        rel_of(&op.items[6]),
        Some((
            Allen::Overlaps,
            vec![Range::new(1, 2), Range::at_least(1), Range::exact(0)]
        ))
    );
    let f = fluent(&decls, "f");
    assert_eq!(f.uses[0].resource.name, "s");
    assert_eq!(f.at.as_ref().unwrap().y1.unwrap().range, Range::exact(1));
    let g = fluent(&decls, "g");
    assert_eq!(g.interval.unwrap().end.range, Range::at_least(5));
    assert!(matches!(
        &decls[7],
        Decl::ConstraintRelation { rel: RelationExpr::Set { members, .. }, .. }
            if members.len() == 2
    ));
    assert!(matches!(
        &decls[9],
        Decl::ConstraintUnary { kind: UnaryKind::Duration, bound, .. }
            if bound.range == Range::new(-3, 7)
    ));
    // Labels may be named like keywords outside their keyword position.
    let decls = parse_one("goal goal: on(cup1, table2)\nconstraint goal before goal").unwrap();
    assert_eq!(decls.len(), 2);
}

#[test]
fn error_missing_colon() {
    assert_err(
        "horizon 10\nfluent o1 on(fork1, table1)",
        2,
        11,
        "expected `:` after the fluent label, found name `on`",
    );
    assert_err(
        "object fork1 fork",
        1,
        14,
        "expected `:` after the object name",
    );
    assert_err(
        "fluent o1(a)",
        1,
        10,
        "expected `:` after the fluent label, found `(`",
    );
}

#[test]
fn error_unknown_character() {
    assert_err("concept cup\nconcept Fork", 2, 9, "found `F`");
    assert_err("size cup [1,2] @ [1,2]", 1, 16, "found `@`");
}

#[test]
fn error_inf_as_lower_bound() {
    assert_err(
        "operator p()\n  duration [inf,5]\nend",
        2,
        13,
        "`inf` is allowed only as an upper bound",
    );
}

#[test]
fn error_lower_exceeds_upper() {
    assert_err(
        "size cup [5,7] x\n [5,3]",
        2,
        2,
        "bad bound [5,3]: the lower bound exceeds the upper",
    );
}

#[test]
fn error_integer_too_big() {
    assert_err(
        "spatial a <b[1,536870913], d> b",
        1,
        16,
        "integer 536870913 is out of range",
    );
    assert_err("spatial a <b[-536870913,0], d> b", 1, 14, "out of range");
    assert!(parse_one("spatial a <b[-536870912,536870912], d> b").is_ok());
    assert_err("horizon 536870913", 1, 9, "between 1 and 536870912");
    assert_err("space 0", 1, 7, "bad `space` 0");
    assert_err("horizon 99999999999999999999", 1, 9, "too large");
}

#[test]
fn capacities_and_amounts_are_within_two_to_the_29() {
    assert_err(
        "resource r = 9223372036854775806",
        1,
        14,
        "bad capacity 9223372036854775806 of the resource `r`: expected an integer",
    );
    assert_err(
        "resource r = 536870913",
        1,
        14,
        "between 0 and 536870912 (2^29",
    );
    assert_err("resource r(?o) = -1", 1, 18, "bad capacity");
    assert_err(
        "fluent f: p() uses r 4611686018427387904",
        1,
        22,
        "bad amount 4611686018427387904 of `r` used",
    );
    assert_err("operator o()\n uses r -2\nend", 2, 9, "between 0 and");
    let e = parse_err("resource r = 536870913");
    assert_eq!(e.len, 9, "the whole integer is underlined");
    assert!(parse_one("resource r = 536870912\nfluent f: p() uses r 536870912, s 0").is_ok());
}

#[test]
fn spans_cover_the_token_or_the_whole_bound_or_set() {
    let e = parse_err("object a : b at x1[0,1] x1[0,1]");
    assert_eq!((e.col, e.len), (25, 2), "the repeated `x1`");
    let e = parse_err("size cup [5,7] x [5,   3]");
    assert_eq!((e.col, e.len), (18, 8), "the whole bound `[5,   3]`");
    let e = parse_err("size cup [5,\n3] x [1,1]");
    assert_eq!(
        (e.line, e.col, e.len),
        (1, 10, 1),
        "a bound across lines: its `[`"
    );
    let decls = parse_one("constraint f {b, m} g").unwrap();
    match &decls[0] {
        Decl::ConstraintRelation {
            rel: RelationExpr::Set { span, .. },
            ..
        } => assert_eq!((span.col, span.len), (14, 6)),
        d => panic!("{d:?}"),
    }
    let e = parse_err("horizon 10\nconcept");
    assert_eq!(
        (e.line, e.col, e.len),
        (2, 8, 0),
        "the end of input is a point"
    );
}

#[test]
fn misspelt_keywords_and_relations_get_a_suggestion() {
    let hint = |text: &str| parse_err(text).hint.map(|h| h.to_string());
    let dym = |s: &str| Some(format!("did you mean `{s}`?"));
    assert_eq!(hint("concept a suport"), dym("support"));
    assert_eq!(hint("concept a\nobjct b : a"), dym("object"));
    assert_eq!(hint("fluen f: p()"), dym("fluent"));
    assert_eq!(hint("fluent f: p() usse r 1"), dym("uses"));
    assert_eq!(hint("spatial a <durring, d> b"), dym("during"));
    assert_eq!(hint("constraint f met_by g"), dym("met-by"));
    assert_eq!(hint("spatial a <sideways, d> b"), None);
    assert_eq!(hint("widget a"), None);
    assert_eq!(
        hint("object a b"),
        None,
        "a missing `:` is not a misspelling"
    );
}

#[test]
fn error_unterminated_operator() {
    assert_err(
        "operator pick(?o)\n  duration [5,inf)\n  this meets h\n",
        3,
        15,
        "expected `end` to close the operator `pick` (line 1), found end of input",
    );
    assert_err(
        "operator pick(?o)\n  this meets h\nobject a : b",
        3,
        1,
        "expected `end` to close the operator `pick`",
    );
    // `b` is also `before`: still a missing `end`, not a relation line.
    assert_err(
        "operator pick(?o)\n  this meets h\nobject b : c",
        3,
        1,
        "expected `end` to close the operator `pick`",
    );
    // A label named like a keyword, once declared, may begin a relation line.
    assert!(parse_one("operator p()\n achieves object: q()\n object meets this\nend").is_ok());
}

#[test]
fn the_first_fault_in_reading_order_is_reported() {
    // A syntax error before a bad character: the tokens after it are never read.
    assert_err("object : c\nconcept Fork", 1, 8, "an object name");
    // A bad character where the parser stops, or before a later syntax error.
    assert_err("size cup [5,3] @", 1, 16, "found `@`");
    assert_err("concept @\nobject : c", 1, 9, "found `@`");
    assert_err("horizon 5\n# only\n@", 3, 1, "found `@`");
}

#[test]
fn error_empty_input() {
    for sources in [
        vec![Source::new("e.spl", "")],
        vec![Source::new("e.spl", "# only a comment\n\n   # another\n")],
        vec![Source::new("e.spl", "\n"), Source::new("f.spl", "  ")],
    ] {
        let e = parse(&sources).unwrap_err();
        assert_eq!((e.file.as_str(), e.line, e.col), ("e.spl", 1, 1));
        assert!(e.message.contains("the input is empty"), "{e}");
    }
    assert_eq!(parse(&[]).unwrap_err().line, 1);
}

#[test]
fn error_other_faults() {
    assert_err("widget a", 1, 1, "expected a declaration");
    assert_err("concept a suport", 1, 11, "expected a concept flag");
    assert_err(
        "spatial a <sideways, d> b",
        1,
        12,
        "unknown relation `sideways`",
    );
    assert_err("spatial a <{s[1,2], o}, d> b", 1, 14, "carry no bounds");
    assert_err("spatial a <{}, d> b", 1, 13, "a relation name in the set");
    assert_err(
        "size a [1,5) x [1,2]",
        1,
        12,
        "only `[l,inf)` ends with `)`",
    );
    assert_err(
        "object t : a at [0,inf) x [0,5]",
        1,
        17,
        "`inf` is not allowed",
    );
    assert_err("object t : a at uses", 1, 17, "after `at`");
    assert_err(
        "object t : a at x1[0,1] x1[0,1]",
        1,
        25,
        "`x1` is given twice",
    );
    assert_err(
        "fluent f: p() at [0,1] x [0,1] at [0,1] x [0,1]",
        1,
        32,
        "`at` is given twice",
    );
    assert_err("fluent f: p() use r 1", 1, 15, "`at`, `uses`");
    assert_err("fluent f: p uses r 1", 1, 13, "`p()`");
    assert_err("fluent f: p(A)", 1, 13, "found `A`");
    assert_err("fluent f: p(a b)", 1, 15, "`,` or `)`");
    assert_err(
        "goal g: p() uses r",
        1,
        19,
        "the amount (an integer) of `r`",
    );
    assert_err("resource r(x) = 1", 1, 12, "a parameter variable");
    assert_err("resource r 1", 1, 12, "expected `=`");
    assert_err("object met-by : c", 1, 8, "found relation name `met-by`");
    assert_err("end", 1, 1, "`end` only closes an `operator`");
    assert_err("operator p()\n  this\nend", 3, 1, "a relation after `this`");
    assert_err(
        "operator p()\n  requires h on()\nend",
        2,
        14,
        "after the precondition label",
    );
    assert_err("constraint a b", 1, 15, "a label after the relation");
}

/// Applies `edits` (kind, position, character) to the text, at character positions.
fn mutate(text: &str, edits: &[(u8, usize, char)]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for &(kind, pos, c) in edits {
        let n = chars.len();
        match kind % 3 {
            0 if n > 0 => {
                chars.remove(pos % n);
            }
            1 => chars.insert(pos % (n + 1), c),
            _ if n > 0 => chars[pos % n] = c,
            _ => chars.push(c),
        }
    }
    chars.into_iter().collect()
}

fn interesting_char() -> impl Strategy<Value = char> {
    prop_oneof![
        prop::sample::select(vec![
            '[', ']', '(', ')', '{', '}', '<', '>', ',', ':', '=', '-', '^', '?', '#', '\n', ' ',
            '\t', '0', '9', 'a', 'x', 'i', 'A', '@', 'é', '\u{0}',
        ]),
        any::<char>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn arbitrary_strings_never_panic(
        text in "\\PC*",
        bytes in prop::collection::vec(any::<u8>(), 0..200),
    ) {
        let _ = parse_one(&text);
        let lossy = String::from_utf8_lossy(&bytes).into_owned();
        let _ = parse(&[Source::new("a", lossy), Source::new("b", text)]);
    }

    #[test]
    fn mutated_domain_files_never_panic(
        file in 0..ALL.len(),
        edits in prop::collection::vec((any::<u8>(), any::<usize>(), interesting_char()), 1..8),
    ) {
        let text = ALL.get(file).map_or("", |f| f.1);
        let mutated = mutate(text, &edits);
        if let Err(e) = parse_one(&mutated) {
            prop_assert!(e.line >= 1 && e.col >= 1);
            prop_assert!(!e.message.is_empty());
        }
    }

    #[test]
    fn token_soup_never_panics(
        toks in prop::collection::vec(prop::sample::select(vec![
            "operator", "end", "fluent", "goal", "constraint", "at", "uses", "x", "x1",
            "inf", "duration", "this", "met-by", "b^-1", "{", "}", "[", "]", "(", ")",
            "<", ">", ",", ":", "=", "5", "-3", "?v", "a", "horizon", "size", "spatial",
            "resource", "concept", "support", "object", "requires", "achieves",
        ]), 0..60),
    ) {
        let _ = parse_one(&toks.join(" "));
    }
}
