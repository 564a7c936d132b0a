//! The `plan_gen` target's inputs: `.spl` programs written from the examples' vocabulary, so
//! that most inputs read and the planner, not the reader, is what gets fuzzed.
//!
//! [`Spl`] is built by `arbitrary` from the fuzzer's bytes and rendered as text with
//! [`Spl::text`]. It may start from one of the example domains and adds declarations of every
//! kind, in the order domain, objects, fluents and goals, constraints, each name declared once;
//! names, labels and variables come from small fixed lists and what is declared so far (so
//! they refer to one another), numbers are small (capacities and amounts below 256: large ones
//! are another campaign's business, see README.md).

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

/// An example domain a program may start from, and what it declares.
struct Base {
    texts: &'static [&'static str],
    concepts: &'static [&'static str],
    objects: &'static [&'static str],
    /// Resources and whether each takes an argument.
    resources: &'static [(&'static str, bool)],
    operators: &'static [&'static str],
}

const G5: &str = include_str!("../../examples/domains/g5.spl");
const BASES: [Base; 4] = [
    Base {
        texts: &[],
        concepts: &[],
        objects: &[],
        resources: &[],
        operators: &[],
    },
    Base {
        texts: &[G5, include_str!("../../examples/domains/layout-right.spl")],
        concepts: &["table", "tray", "fork", "knife", "cup"],
        objects: &["table1", "tray1"],
        resources: &[("arm", false), ("located", true)],
        operators: &["pick", "place"],
    },
    Base {
        texts: &[G5, include_str!("../../examples/domains/layout-left.spl")],
        concepts: &["table", "tray", "fork", "knife", "cup"],
        objects: &["table1", "tray1"],
        resources: &[("arm", false), ("located", true)],
        operators: &["pick", "place"],
    },
    Base {
        texts: &[include_str!("../../examples/domains/pr2.spl")],
        concepts: &["table", "fork", "knife", "cup"],
        objects: &["table1", "table2"],
        resources: &[("arm", false), ("located", true), ("base", false)],
        operators: &["move", "sense", "pick", "place"],
    },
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
        let _ = match self.width {
            Some(w) => write!(out, "[{},{}]", self.lo, u16::from(self.lo) + u16::from(w)),
            None => write!(out, "[{},inf)", self.lo),
        };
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
        let (x2, y2) = (x + u16::from(self.w), y + u16::from(self.h));
        let _ = write!(out, " at [{x},{x2}] x [{y},{y2}]");
    }
}

/// A resource use `R n` or `R(arg) n` (the argument when the resource takes one).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub struct Use {
    resource: Ix,
    arg: Ix,
    amount: u8,
}

/// ` uses R n, ...` with resources of `ctx` and arguments from `args`.
fn write_uses(out: &mut String, ctx: &Ctx, uses: &[Use], args: &[&str]) {
    if ctx.resources.is_empty() || args.is_empty() {
        return;
    }
    for (k, u) in uses.iter().take(3).enumerate() {
        out.push_str(if k == 0 { " uses " } else { ", " });
        let (name, param) = u.resource.of(&ctx.resources);
        out.push_str(name);
        if param {
            let _ = write!(out, "({})", u.arg.of(args));
        }
        let _ = write!(out, " {}", u.amount);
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

/// `this`, or one of `labels` when there are any.
fn this_or(label: Option<Ix>, labels: &[&'static str]) -> &'static str {
    match label {
        Some(l) if !labels.is_empty() => l.of(labels),
        _ => "this",
    }
}

impl Operator {
    fn write(&self, out: &mut String, ctx: &mut Ctx) {
        if !fresh(&mut ctx.operators, self.name.of(&OPERATORS)) {
            return;
        }
        let mut params: Vec<&'static str> = Vec::new();
        for p in self.params.iter().take(3) {
            fresh(&mut params, p.of(&VARIABLES));
        }
        if params.is_empty() {
            params.push(VARIABLES[0]);
        }
        let _ = writeln!(
            out,
            "operator {}({})",
            self.name.of(&OPERATORS),
            params.join(", ")
        );
        let mut labels: Vec<&'static str> = Vec::new();
        for line in self.lines.iter().take(MAX_LINES) {
            match line {
                Line::Unary(kind, label, b) => {
                    let _ = write!(out, "  {} ", kind.of(&UNARY));
                    if label.is_some() && !labels.is_empty() {
                        let _ = write!(out, "{} ", this_or(*label, &labels));
                    }
                    b.write(out);
                }
                Line::Uses(uses) => {
                    out.push(' ');
                    write_uses(out, ctx, uses, &params);
                }
                Line::Requires(l, atom, uses) | Line::Achieves(l, atom, uses) => {
                    if !fresh(&mut labels, l.of(&LABELS)) {
                        continue;
                    }
                    let word = if matches!(line, Line::Requires(..)) {
                        "requires"
                    } else {
                        "achieves"
                    };
                    let _ = write!(out, "  {word} {}: ", l.of(&LABELS));
                    atom.write(out, &params);
                    write_uses(out, ctx, uses, &params);
                }
                Line::Relation(a, rel, b) => {
                    let _ = write!(out, "  {} ", this_or(*a, &labels));
                    rel.write(out);
                    let _ = write!(out, " {}", this_or(*b, &labels));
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

/// What the program declared so far: the names later declarations refer to. Declarations that
/// would repeat a name are left out, so that most programs read.
#[derive(Default)]
struct Ctx {
    horizon: bool,
    space: bool,
    concepts: Vec<&'static str>,
    sized: Vec<&'static str>,
    objects: Vec<&'static str>,
    resources: Vec<(&'static str, bool)>,
    operators: Vec<&'static str>,
    labels: Vec<&'static str>,
}

impl Ctx {
    fn of(base: &Base) -> Ctx {
        Ctx {
            horizon: !base.texts.is_empty(),
            space: !base.texts.is_empty(),
            concepts: base.concepts.to_vec(),
            sized: base
                .concepts
                .iter()
                .copied()
                .filter(|c| *c != "tray")
                .collect(),
            objects: base.objects.to_vec(),
            resources: base.resources.to_vec(),
            operators: base.operators.to_vec(),
            labels: Vec::new(),
        }
    }

    /// A declared concept (any, when none is).
    fn concept(&self, ix: Ix) -> &'static str {
        if self.concepts.is_empty() {
            ix.of(&CONCEPTS)
        } else {
            ix.of(&self.concepts)
        }
    }

    /// The declared objects (all, when none is).
    fn objects(&self) -> Vec<&'static str> {
        if self.objects.is_empty() {
            OBJECTS.to_vec()
        } else {
            self.objects.clone()
        }
    }
}

/// Adds `name` to `list` unless it is there; whether it was new.
fn fresh(list: &mut Vec<&'static str>, name: &'static str) -> bool {
    let new = !list.contains(&name);
    if new {
        list.push(name);
    }
    new
}

impl Decl {
    /// Where the declaration goes: the domain first, then objects, fluents, constraints.
    fn rank(&self) -> u8 {
        match self {
            Decl::Horizon(_) | Decl::Space(_) => 0,
            Decl::Resource(..) => 1,
            Decl::Concept(..) => 2,
            Decl::Object(..) => 3,
            Decl::Size(..) | Decl::Spatial(..) => 4,
            Decl::Operator(_) => 5,
            Decl::Fluent(..) | Decl::Goal(..) => 6,
            Decl::Constraint(..) | Decl::ConstraintUnary(..) => 7,
        }
    }

    fn write(&self, out: &mut String, ctx: &mut Ctx) {
        match self {
            Decl::Horizon(n) if !ctx.horizon => {
                ctx.horizon = true;
                let _ = write!(out, "horizon {n}");
            }
            Decl::Space(n) if !ctx.space => {
                ctx.space = true;
                let _ = write!(out, "space {n}");
            }
            Decl::Resource(r, param, cap) => {
                let name = r.of(&RESOURCES);
                if ctx.resources.iter().any(|(n, _)| *n == name) {
                    return;
                }
                ctx.resources.push((name, *param));
                let p = if *param { "(?obj)" } else { "" };
                let _ = write!(out, "resource {name}{p} = {cap}");
            }
            Decl::Concept(c, flags) => {
                let name = c.of(&CONCEPTS);
                if !fresh(&mut ctx.concepts, name) {
                    return;
                }
                let _ = write!(out, "concept {name}");
                let mut seen = Vec::new();
                for f in flags.iter().take(2) {
                    if fresh(&mut seen, f.of(&FLAGS)) {
                        let _ = write!(out, " {}", f.of(&FLAGS));
                    }
                }
            }
            Decl::Object(o, c, at) => {
                let name = o.of(&OBJECTS);
                if !fresh(&mut ctx.objects, name) {
                    return;
                }
                let _ = write!(out, "object {name} : {}", ctx.concept(*c));
                if let Some(r) = at {
                    r.write(out);
                }
            }
            Decl::Size(c, w, h) => {
                let concept = ctx.concept(*c);
                if !fresh(&mut ctx.sized, concept) {
                    return;
                }
                let _ = write!(out, "size {concept} ");
                w.write(out);
                out.push_str(" x ");
                h.write(out);
            }
            Decl::Spatial(a, rx, ry, b) => {
                let _ = write!(out, "spatial {} <", ctx.concept(*a));
                rx.write(out);
                out.push_str(", ");
                ry.write(out);
                let _ = write!(out, "> {}", ctx.concept(*b));
            }
            Decl::Operator(op) => op.write(out, ctx),
            Decl::Fluent(l, atom, interval, at, uses) => {
                let label = l.of(&PROBLEM_LABELS);
                if !fresh(&mut ctx.labels, label) {
                    return;
                }
                let objects = ctx.objects();
                let _ = write!(out, "fluent {label}: ");
                atom.write(out, &objects);
                write_interval(out, interval);
                if let Some(r) = at {
                    r.write(out);
                }
                write_uses(out, ctx, uses, &objects);
            }
            Decl::Goal(l, atom, interval) => {
                let label = l.of(&PROBLEM_LABELS);
                if !fresh(&mut ctx.labels, label) {
                    return;
                }
                let _ = write!(out, "goal {label}: ");
                atom.write(out, &ctx.objects());
                write_interval(out, interval);
            }
            Decl::Constraint(a, rel, b) if !ctx.labels.is_empty() => {
                let _ = write!(out, "constraint {} ", a.of(&ctx.labels));
                rel.write(out);
                let _ = write!(out, " {}", b.of(&ctx.labels));
            }
            Decl::ConstraintUnary(kind, a, b) if !ctx.labels.is_empty() => {
                let (k, l) = (kind.of(&UNARY), a.of(&ctx.labels));
                let _ = write!(out, "constraint {k} {l} ");
                b.write(out);
            }
            _ => return,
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
    /// The program as one `.spl` text: the example domain, then the declarations in the order
    /// of [`Decl::rank`], each name declared once.
    pub fn text(&self) -> String {
        let base = &BASES[usize::from(self.base.0) % BASES.len()];
        let mut out: String = base.texts.concat();
        let mut ctx = Ctx::of(base);
        let mut decls: Vec<&Decl> = self.decls.iter().take(MAX_DECLS).collect();
        decls.sort_by_key(|d| d.rank());
        for d in decls {
            d.write(&mut out, &mut ctx);
        }
        out
    }
}
