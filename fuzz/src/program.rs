//! The `plan_gen` target's inputs: `.spl` programs written from the examples' vocabulary, so
//! that most inputs read and the planner, not the reader, is what gets fuzzed.
//!
//! [`Spl`] is built by `arbitrary` from the fuzzer's bytes and rendered as text with
//! [`Spl::text`]. It may start from one of the example domains and adds declarations of every
//! kind with names, labels and variables from small fixed lists (so they refer to one another)
//! and small numbers (capacities and amounts below 256: large ones are another campaign's
//! business, see README.md).

use std::fmt::Write;

use arbitrary::Arbitrary;

const CONCEPTS: [&str; 7] = ["table", "tray", "fork", "knife", "cup", "plate", "shelf"];
const OBJECTS: [&str; 8] = [
    "table1", "tray1", "fork1", "knife1", "cup1", "plate1", "table2", "shelf1",
];
/// Predicates and their arities.
const PREDICATES: [(&str, usize); 5] = [
    ("on", 2),
    ("holding", 1),
    ("robot_at", 1),
    ("sensed", 1),
    ("free", 0),
];
const RESOURCES: [&str; 3] = ["arm", "located", "base"];
const OPERATORS: [&str; 5] = ["pick", "place", "move", "sense", "wave"];
const VARIABLES: [&str; 4] = ["?obj", "?loc", "?from", "?to"];
const LABELS: [&str; 6] = ["h", "o", "r", "s", "a", "g"];
const FLAGS: [&str; 4] = ["support", "unbounded", "fixed", "movable"];
/// Relations and how many bounds each takes (as in the language's table).
const RELATIONS: [(&str, usize); 15] = [
    ("before", 1),
    ("after", 1),
    ("meets", 0),
    ("met-by", 0),
    ("overlaps", 3),
    ("overlapped-by", 3),
    ("during", 2),
    ("contains", 2),
    ("starts", 1),
    ("started-by", 1),
    ("finishes", 1),
    ("finished-by", 1),
    ("equals", 0),
    ("b", 1),
    ("di", 2),
];
const UNARY: [&str; 3] = ["duration", "release", "deadline"];

/// The example domains a program may start from.
const BASES: [&[&str]; 4] = [
    &[],
    &[
        include_str!("../../examples/domains/g5.spl"),
        include_str!("../../examples/domains/layout-right.spl"),
    ],
    &[
        include_str!("../../examples/domains/g5.spl"),
        include_str!("../../examples/domains/layout-left.spl"),
    ],
    &[include_str!("../../examples/domains/pr2.spl")],
];

/// Most declarations of one program.
const MAX_DECLS: usize = 24;
/// Most lines of one operator.
const MAX_LINES: usize = 10;

/// An index into one of the lists above.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Ix(u8);

impl Ix {
    fn of<T: Copy>(self, list: &[T]) -> T {
        list[usize::from(self.0) % list.len()]
    }
}

/// A bound `[lo, lo + width]` or `[lo, inf)`.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Bound {
    lo: u8,
    width: Option<u8>,
}

impl Bound {
    fn write(&self, out: &mut String) {
        match self.width {
            Some(w) => write!(out, "[{},{}]", self.lo, u16::from(self.lo) + u16::from(w)),
            None => write!(out, "[{},inf)", self.lo),
        }
        .unwrap_or(());
    }
}

/// A relation, atomic with or without bounds, or a set.
#[derive(Arbitrary, Clone, Debug)]
pub enum Relation {
    /// `rel` or `rel[l,u]...` (the right number of bounds when `bounds` is not empty).
    Atomic {
        /// Which relation.
        rel: Ix,
        /// Its bounds (used only up to the relation's count).
        bounds: Vec<Bound>,
    },
    /// `{r1, r2, ...}`.
    Set(Vec<Ix>),
}

impl Relation {
    fn write(&self, out: &mut String) {
        match self {
            Relation::Atomic { rel, bounds } => {
                let (name, n) = rel.of(&RELATIONS);
                out.push_str(name);
                if bounds.len() >= n {
                    for b in &bounds[..n] {
                        b.write(out);
                    }
                }
            }
            Relation::Set(members) => {
                out.push('{');
                for (k, m) in members.iter().take(4).enumerate() {
                    if k > 0 {
                        out.push_str(", ");
                    }
                    out.push_str(m.of(&RELATIONS).0);
                }
                out.push('}');
            }
        }
    }
}

/// `at [x, x + w] x [y, y + h]`.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Rect {
    x: u8,
    w: u8,
    y: u8,
    h: u8,
}

impl Rect {
    fn write(&self, out: &mut String) {
        let (x, y) = (u16::from(self.x), u16::from(self.y));
        write!(
            out,
            " at [{x},{}] x [{y},{}]",
            x + u16::from(self.w),
            y + u16::from(self.h)
        )
        .unwrap_or(());
    }
}

/// A resource use `R n` or `R(arg) n`; `arg` is a variable in an operator, an object elsewhere.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Use {
    resource: Ix,
    arg: Option<Ix>,
    amount: u8,
}

impl Use {
    fn write(&self, out: &mut String, args: &[&str]) {
        out.push_str(self.resource.of(&RESOURCES));
        if let Some(a) = self.arg {
            write!(out, "({})", a.of(args)).unwrap_or(());
        }
        write!(out, " {}", self.amount).unwrap_or(());
    }
}

fn write_uses(out: &mut String, uses: &[Use], args: &[&str]) {
    for (k, u) in uses.iter().take(3).enumerate() {
        out.push_str(if k == 0 { " uses " } else { ", " });
        u.write(out, args);
    }
}

/// `pred(a, b)` with the predicate's arity; arguments from `args`.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Atom {
    predicate: Ix,
    args: [Ix; 2],
}

impl Atom {
    fn write(&self, out: &mut String, args: &[&str]) {
        let (name, arity) = self.predicate.of(&PREDICATES);
        out.push_str(name);
        out.push('(');
        for (k, a) in self.args[..arity].iter().enumerate() {
            if k > 0 {
                out.push_str(", ");
            }
            out.push_str(a.of(args));
        }
        out.push(')');
    }
}

/// One line of an operator.
#[derive(Arbitrary, Clone, Debug)]
pub enum Line {
    /// `duration|release|deadline [l,u]`, of `this` or of a label.
    Unary(Ix, Option<Ix>, Bound),
    /// `uses R n`.
    Uses(Vec<Use>),
    /// `requires l: atom uses ...`.
    Requires(Ix, Atom, Vec<Use>),
    /// `achieves l: atom uses ...`.
    Achieves(Ix, Atom, Vec<Use>),
    /// `X rel Y`; `None` is `this`.
    Relation(Option<Ix>, Relation, Option<Ix>),
}

/// An operator.
#[derive(Arbitrary, Clone, Debug)]
pub struct Operator {
    name: Ix,
    params: Vec<Ix>,
    lines: Vec<Line>,
}

fn this_or(label: Option<Ix>) -> &'static str {
    label.map_or("this", |l| l.of(&LABELS))
}

impl Operator {
    fn write(&self, out: &mut String) {
        let params: Vec<&str> = self.params.iter().take(3).map(|p| p.of(&VARIABLES)).collect();
        let vars: &[&str] = if params.is_empty() { &VARIABLES } else { &params };
        write!(out, "operator {}({})\n", self.name.of(&OPERATORS), params.join(", "))
            .unwrap_or(());
        for line in self.lines.iter().take(MAX_LINES) {
            out.push_str("  ");
            match line {
                Line::Unary(kind, label, b) => {
                    out.push_str(kind.of(&UNARY));
                    if let Some(l) = label {
                        write!(out, " {}", l.of(&LABELS)).unwrap_or(());
                    }
                    out.push(' ');
                    b.write(out);
                }
                Line::Uses(uses) => write_uses(out, uses, vars),
                Line::Requires(l, atom, uses) | Line::Achieves(l, atom, uses) => {
                    let word = if matches!(line, Line::Requires(..)) {
                        "requires"
                    } else {
                        "achieves"
                    };
                    write!(out, "{word} {}: ", l.of(&LABELS)).unwrap_or(());
                    atom.write(out, vars);
                    write_uses(out, uses, vars);
                }
                Line::Relation(a, rel, b) => {
                    write!(out, "{} ", this_or(*a)).unwrap_or(());
                    rel.write(out);
                    write!(out, " {}", this_or(*b)).unwrap_or(());
                }
            }
            out.push('\n');
        }
        out.push_str("end\n");
    }
}

/// A fluent's or goal's `[[ls,us],[le,ue]]`.
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Interval {
    start: Bound,
    end: Bound,
}

/// One declaration.
#[derive(Arbitrary, Clone, Debug)]
pub enum Decl {
    /// `horizon N` (`u16`).
    Horizon(u16),
    /// `space N` (`u16`).
    Space(u16),
    /// `resource R = n` or `resource R(?obj) = n`.
    Resource(Ix, bool, u8),
    /// `concept C flags...`.
    Concept(Ix, Vec<Ix>),
    /// `object o : C at ...`.
    Object(Ix, Ix, Option<Rect>),
    /// `size C [w] x [h]`.
    Size(Ix, Bound, Bound),
    /// `spatial A <rx, ry> B`.
    Spatial(Ix, Relation, Relation, Ix),
    /// An operator.
    Operator(Operator),
    /// `fluent l: atom [[..],[..]] at ... uses ...`.
    Fluent(Ix, Atom, Option<Interval>, Option<Rect>, Vec<Use>),
    /// `goal l: atom [[..],[..]]`.
    Goal(Ix, Atom, Option<Interval>),
    /// `constraint A rel B`.
    Constraint(Ix, Relation, Ix),
    /// `constraint duration|release|deadline A [l,u]`.
    ConstraintUnary(Ix, Ix, Bound),
}

/// Labels of the problem: distinct from an operator's so that fluents and goals can be related.
const PROBLEM_LABELS: [&str; 6] = ["held", "fork", "knife", "cup", "goal", "base"];

impl Decl {
    fn write(&self, out: &mut String) {
        match self {
            Decl::Horizon(n) => write!(out, "horizon {n}").unwrap_or(()),
            Decl::Space(n) => write!(out, "space {n}").unwrap_or(()),
            Decl::Resource(r, param, cap) => {
                let p = if *param { "(?obj)" } else { "" };
                write!(out, "resource {}{p} = {cap}", r.of(&RESOURCES)).unwrap_or(());
            }
            Decl::Concept(c, flags) => {
                write!(out, "concept {}", c.of(&CONCEPTS)).unwrap_or(());
                for f in flags.iter().take(2) {
                    write!(out, " {}", f.of(&FLAGS)).unwrap_or(());
                }
            }
            Decl::Object(o, c, at) => {
                write!(out, "object {} : {}", o.of(&OBJECTS), c.of(&CONCEPTS)).unwrap_or(());
                if let Some(r) = at {
                    r.write(out);
                }
            }
            Decl::Size(c, w, h) => {
                write!(out, "size {} ", c.of(&CONCEPTS)).unwrap_or(());
                w.write(out);
                out.push_str(" x ");
                h.write(out);
            }
            Decl::Spatial(a, rx, ry, b) => {
                write!(out, "spatial {} <", a.of(&CONCEPTS)).unwrap_or(());
                rx.write(out);
                out.push_str(", ");
                ry.write(out);
                write!(out, "> {}", b.of(&CONCEPTS)).unwrap_or(());
            }
            Decl::Operator(op) => op.write(out),
            Decl::Fluent(l, atom, interval, at, uses) => {
                write!(out, "fluent {}: ", l.of(&PROBLEM_LABELS)).unwrap_or(());
                atom.write(out, &OBJECTS);
                write_interval(out, interval);
                if let Some(r) = at {
                    r.write(out);
                }
                write_uses(out, uses, &OBJECTS);
            }
            Decl::Goal(l, atom, interval) => {
                write!(out, "goal {}: ", l.of(&PROBLEM_LABELS)).unwrap_or(());
                atom.write(out, &OBJECTS);
                write_interval(out, interval);
            }
            Decl::Constraint(a, rel, b) => {
                write!(out, "constraint {} ", a.of(&PROBLEM_LABELS)).unwrap_or(());
                rel.write(out);
                write!(out, " {}", b.of(&PROBLEM_LABELS)).unwrap_or(());
            }
            Decl::ConstraintUnary(kind, a, b) => {
                let (k, l) = (kind.of(&UNARY), a.of(&PROBLEM_LABELS));
                write!(out, "constraint {k} {l} ").unwrap_or(());
                b.write(out);
            }
        }
        out.push('\n');
    }
}

fn write_interval(out: &mut String, interval: &Option<Interval>) {
    if let Some(i) = interval {
        out.push_str(" [");
        i.start.write(out);
        out.push(',');
        i.end.write(out);
        out.push(']');
    }
}

/// A program: an example domain (or none) and declarations.
#[derive(Arbitrary, Clone, Debug)]
pub struct Spl {
    base: Ix,
    decls: Vec<Decl>,
}

impl Spl {
    /// The program as one `.spl` text (the example domain first).
    pub fn text(&self) -> String {
        let mut out: String = self.base.of(&BASES).concat();
        for d in self.decls.iter().take(MAX_DECLS) {
            d.write(&mut out);
        }
        out
    }
}
