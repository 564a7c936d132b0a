//! The syntax tree of a `.spl` program: what the parser reads, before any name is checked.
//!
//! Every node keeps the [`Span`] it was read from, so that the checks of [`super::resolve`] can
//! point at the file, line and column of a wrong name.

use crate::allen::{Allen, Range};

/// A stretch of the input on one line: which file (index into the sources given to the
/// parser), line and column where it starts (both counted from 1, columns in characters), and
/// how many characters it covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// Index of the source file in the order given.
    pub file: u32,
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1, in characters.
    pub col: u32,
    /// Length in characters; 0 for a point (such as the end of the input).
    pub len: u32,
}

impl Span {
    /// A point (length 0) at `file`, `line`, `col`.
    pub fn point(file: u32, line: u32, col: u32) -> Span {
        Span {
            file,
            line,
            col,
            len: 0,
        }
    }

    /// The column just past the span's last character.
    pub fn end_col(&self) -> u32 {
        self.col.saturating_add(self.len)
    }

    /// From the start of `self` to the end of `last`, when both are on one line and `last` does
    /// not start before `self`; otherwise `self` alone (a span never crosses lines).
    pub fn to(self, last: Span) -> Span {
        if last.file == self.file && last.line == self.line && last.col >= self.col {
            Span {
                len: last.end_col() - self.col,
                ..self
            }
        } else {
            self
        }
    }
}

/// A name (`cup1`, `on`, `this`) or a variable without its `?` (`obj` for `?obj`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ident {
    /// The text.
    pub name: String,
    /// Where it was read.
    pub span: Span,
}

/// An argument of an atom: a constant (an object name) or a variable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Term {
    /// An object name.
    Const(Ident),
    /// `?name`, stored without the `?`.
    Var(Ident),
}

/// `predicate(arg, ...)`; `p()` has no arguments.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Atom {
    /// The predicate name.
    pub predicate: Ident,
    /// The arguments in order.
    pub args: Vec<Term>,
}

/// A bound `[l,u]` or `[l,inf)` as written, with its position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bound {
    /// The range; `hi == allen::INF` for `inf)`.
    pub range: Range,
    /// Position of the opening bracket.
    pub span: Span,
}

/// A temporal (or one-axis spatial) relation as written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RelationExpr {
    /// `before[1,10]`, `d`, `overlaps[1,2][3,4]`: one relation and its bounds.
    Atomic {
        /// The relation.
        rel: Allen,
        /// Its bounds as written (the parser does not check how many).
        bounds: Vec<Bound>,
        /// Position of the relation name.
        span: Span,
    },
    /// `{starts, overlaps}`: a disjunction, convexity not yet checked.
    Set {
        /// The members with their positions.
        members: Vec<(Allen, Span)>,
        /// Position of the `{`.
        span: Span,
    },
}

/// `resource(args) amount` in a `uses` list: `arm 1`, `located(?obj) 1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ResourceUse {
    /// The resource name.
    pub resource: Ident,
    /// Its arguments (empty for a plain resource).
    pub args: Vec<Term>,
    /// The amount used.
    pub amount: i64,
}

/// Bounds on the four corner coordinates of a rectangle; `None` is unbounded.
/// `at [x1,x2] x [y1,y2]` is read as exact bounds on all four.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct RectBounds {
    /// Lower-left x.
    pub x1: Option<Bound>,
    /// Upper-right x.
    pub x2: Option<Bound>,
    /// Lower-left y.
    pub y1: Option<Bound>,
    /// Upper-right y.
    pub y2: Option<Bound>,
    /// Position of the `at` keyword.
    pub span: Span,
}

/// `[[ls,us],[le,ue]]`: bounds on the start and on the end of a fluent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntervalBounds {
    /// Bounds on the start.
    pub start: Bound,
    /// Bounds on the end.
    pub end: Bound,
}

/// A flag after `concept NAME`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConceptFlag {
    /// `support`: carries objects, never moved.
    Support,
    /// `unbounded`: a support without geometry.
    Unbounded,
    /// `fixed`: seen where it is, never re-placed.
    Fixed,
    /// `movable`: the default, may be written.
    Movable,
    /// `group`: a rectangle laid out by the planner on a support that holds it, with one
    /// place per concept related to it (Extension 1 of the language).
    Group,
}

/// `holds K G` in an object declaration: the support carries `K` instances of group `G`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HoldsDecl {
    /// How many instances (`K`).
    pub count: i64,
    /// Where `K` is written.
    pub count_span: Span,
    /// The group.
    pub group: Ident,
}

pub use crate::allen::UnaryKind;

/// One line of an operator's body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OperatorItem {
    /// `duration [l,u]` (target `None` = `this`) or `duration h [l,u]`; same for release and
    /// deadline.
    Unary {
        /// Which bound.
        kind: UnaryKind,
        /// The label it applies to, `None` for the action itself.
        target: Option<Ident>,
        /// The bound.
        bound: Bound,
    },
    /// `uses arm 1, ...`: what the action itself uses.
    Uses(Vec<ResourceUse>),
    /// `requires h: holding(?obj) uses arm 1`.
    Requires(LabeledAtom),
    /// `achieves o: on(?obj, ?loc) uses located(?obj) 1`.
    Achieves(LabeledAtom),
    /// `X rel Y` where X, Y are `this` or labels.
    Relation {
        /// Left side.
        a: Ident,
        /// The relation.
        rel: RelationExpr,
        /// Right side.
        b: Ident,
    },
}

/// `label: atom uses ...` inside an operator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabeledAtom {
    /// The local label.
    pub label: Ident,
    /// The fluent's atom.
    pub atom: Atom,
    /// Its resource usage.
    pub uses: Vec<ResourceUse>,
}

/// `operator head ... end`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Operator {
    /// `place(?obj, ?loc)`.
    pub head: Atom,
    /// The body lines in order.
    pub items: Vec<OperatorItem>,
    /// Position of the `operator` keyword.
    pub span: Span,
}

/// A `fluent` or `goal` line of a problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluentDecl {
    /// Its label.
    pub label: Ident,
    /// Its atom (constants only, checked later).
    pub atom: Atom,
    /// `[[ls,us],[le,ue]]`, if written.
    pub interval: Option<IntervalBounds>,
    /// `at ...`, if written.
    pub at: Option<RectBounds>,
    /// `uses ...`, empty if not written.
    pub uses: Vec<ResourceUse>,
    /// Position of the `fluent`/`goal` keyword.
    pub span: Span,
}

/// One top-level declaration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Decl {
    /// `horizon H`.
    Horizon(i64, Span),
    /// `space H_space`.
    Space(i64, Span),
    /// `resource name = cap` or `resource name(?v, ...) = cap`.
    Resource {
        /// Its name.
        name: Ident,
        /// Parameter variables (without `?`).
        params: Vec<Ident>,
        /// Capacity.
        capacity: i64,
    },
    /// `concept name flags...`.
    Concept {
        /// Its name.
        name: Ident,
        /// Flags in the order written.
        flags: Vec<(ConceptFlag, Span)>,
    },
    /// `object name : concept [at ...]`.
    Object {
        /// Its name.
        name: Ident,
        /// Its concept.
        concept: Ident,
        /// Its fixed rectangle, for supports (boxed, as the fluents are, to keep every
        /// declaration small: a large file holds millions).
        at: Option<Box<RectBounds>>,
        /// `holds K G` clauses, in the order written.
        holds: Vec<HoldsDecl>,
    },
    /// `size concept [lw,uw] x [lh,uh]`.
    Size {
        /// The concept.
        concept: Ident,
        /// Width bound.
        width: Bound,
        /// Height bound.
        height: Bound,
    },
    /// `spatial A <rx, ry> B`.
    Spatial {
        /// Left concept.
        a: Ident,
        /// Relation on x.
        rx: RelationExpr,
        /// Relation on y.
        ry: RelationExpr,
        /// Right concept.
        b: Ident,
    },
    /// An operator.
    Operator(Operator),
    /// `fluent label: atom ...`.
    Fluent(Box<FluentDecl>),
    /// `goal label: atom ...`.
    Goal(Box<FluentDecl>),
    /// `constraint A rel B`.
    ConstraintRelation {
        /// Left label.
        a: Ident,
        /// The relation.
        rel: RelationExpr,
        /// Right label.
        b: Ident,
    },
    /// `constraint duration A [l,u]` (and release, deadline).
    ConstraintUnary {
        /// Which bound.
        kind: UnaryKind,
        /// The label.
        label: Ident,
        /// The bound.
        bound: Bound,
    },
}
