//! A checked program: every name resolved to a dense id, every relation checked for convexity.
//!
//! [`crate::read`] builds it from `.spl` sources; the checker and the planner read it.

use crate::allen::{Range, Relation, INF, NEG_INF};

macro_rules! dense_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);
        impl $name {
            /// The index into the program's table.
            pub fn ix(self) -> usize {
                self.0 as usize
            }
        }
    };
}

dense_id!(
    /// An object of the program.
    ObjectId
);
dense_id!(
    /// A concept of the program.
    ConceptId
);
dense_id!(
    /// A declared resource (parameterised or not).
    ResourceId
);
dense_id!(
    /// A predicate: a name and an arity.
    PredicateId
);
dense_id!(
    /// An operator.
    OperatorId
);

/// What kind of thing a concept's objects are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConceptKind {
    /// Carries objects and is never moved; `bounded == false` for a support without geometry.
    Support {
        /// Whether the support has geometry (spatial reasoning happens on it).
        bounded: bool,
    },
    /// Seen where it is, never re-placed.
    Fixed,
    /// May be re-placed by a plan.
    Movable,
    /// A group (Extension 1 of the language): no objects; a support that holds it carries
    /// instances of it, each a rectangle the planner lays out with one place per concept of
    /// the group.
    Group,
}

/// A concept.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Concept {
    /// Its name.
    pub name: String,
    /// Support, fixed or movable.
    pub kind: ConceptKind,
    /// `size` knowledge: (width, height), if given.
    pub size: Option<(Range, Range)>,
    /// The group it belongs to (a `spatial` line relates the two), if any.
    pub group: Option<ConceptId>,
    /// Where it was declared (for messages).
    pub span: crate::ast::Span,
}

/// `holds K G`: a support carries `count` instances of group `group`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Holds {
    /// The group.
    pub group: ConceptId,
    /// How many instances (at least 1, at most [`MAX_INSTANCES`]).
    pub count: u32,
}

/// The most instances of one group a support holds.
pub const MAX_INSTANCES: u32 = 64;

/// Bounds on the corners of a rectangle: `[x1, x2, y1, y2]`.
pub type RectBounds = [Range; 4];

/// A rectangle with no bounds at all.
pub const UNBOUNDED_RECT: RectBounds = [Range::new(NEG_INF, INF); 4];

/// An object.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Object {
    /// Its name.
    pub name: String,
    /// Its concept.
    pub concept: ConceptId,
    /// Its rectangle, for supports declared with `at`.
    pub at: Option<RectBounds>,
    /// The groups it holds instances of, for bounded supports (`holds K G`).
    pub holds: Vec<Holds>,
    /// Where it was declared (for messages).
    pub span: crate::ast::Span,
}

/// A reusable resource.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Resource {
    /// Its name.
    pub name: String,
    /// Number of parameters (`located(?obj)` has one): one instance per argument tuple.
    pub arity: usize,
    /// Capacity of each instance.
    pub capacity: i64,
}

/// A predicate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Predicate {
    /// Its name.
    pub name: String,
    /// Its arity.
    pub arity: usize,
    /// Where it is first used (predicates are not declared; for messages).
    pub span: crate::ast::Span,
}

/// A ground atom `p(o1, ..., on)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GroundAtom {
    /// The predicate.
    pub predicate: PredicateId,
    /// The arguments.
    pub args: Vec<ObjectId>,
}

/// A ground resource usage: `amount` of the instance `resource(args)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Usage {
    /// The resource.
    pub resource: ResourceId,
    /// The instance's arguments.
    pub args: Vec<ObjectId>,
    /// How much.
    pub amount: i64,
}

/// A fluent or goal of the problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluentDef {
    /// Its label.
    pub label: String,
    /// What holds.
    pub atom: GroundAtom,
    /// Bounds on its start.
    pub start: Range,
    /// Bounds on its end.
    pub end: Range,
    /// Its observed placement (`at`), for observations.
    pub at: Option<RectBounds>,
    /// What it uses.
    pub uses: Vec<Usage>,
    /// Where it was declared (for messages).
    pub span: crate::ast::Span,
}

/// An argument in an operator: one of its parameters, or a constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Arg {
    /// The k-th parameter of the head.
    Param(usize),
    /// A fixed object.
    Const(ObjectId),
}

/// A resource usage inside an operator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UsageTemplate {
    /// The resource.
    pub resource: ResourceId,
    /// The instance's arguments.
    pub args: Vec<Arg>,
    /// How much.
    pub amount: i64,
}

/// A precondition or effect of an operator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluentTemplate {
    /// Its local label.
    pub label: String,
    /// Its predicate.
    pub predicate: PredicateId,
    /// Its arguments.
    pub args: Vec<Arg>,
    /// What it uses.
    pub uses: Vec<UsageTemplate>,
}

/// `this` or one of the operator's labelled fluents.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The action itself.
    This,
    /// The k-th precondition.
    Requires(usize),
    /// The k-th effect.
    Achieves(usize),
}

/// Which bound a unary constraint sets.
pub use crate::allen::UnaryKind;

/// An operator (Definition 7 of the paper).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OperatorDef {
    /// Its name: the action's predicate.
    pub name: String,
    /// Its parameters' names (without `?`).
    pub params: Vec<String>,
    /// What the action itself uses.
    pub uses: Vec<UsageTemplate>,
    /// Its preconditions.
    pub requires: Vec<FluentTemplate>,
    /// Its effects.
    pub achieves: Vec<FluentTemplate>,
    /// Binary constraints among its parts.
    pub relations: Vec<(Part, Relation, Part)>,
    /// Unary constraints on its parts.
    pub unary: Vec<(UnaryKind, Part, Range)>,
    /// Where it was declared (for messages).
    pub span: crate::ast::Span,
}

/// A fluent or goal of the problem, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LabelRef {
    /// Index into [`Program::fluents`].
    Fluent(usize),
    /// Index into [`Program::goals`].
    Goal(usize),
}

/// A `constraint` line of the problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LabelConstraint {
    /// `constraint A rel B`.
    Relation(LabelRef, Relation, LabelRef),
    /// `constraint duration A [l,u]` and the like.
    Unary(UnaryKind, LabelRef, Range),
}

/// One rule of the general spatial knowledge: `spatial A <rx, ry> B`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpatialRule {
    /// Left concept.
    pub a: ConceptId,
    /// Relation on the x projections.
    pub rx: Relation,
    /// Relation on the y projections.
    pub ry: Relation,
    /// Right concept.
    pub b: ConceptId,
}

/// A whole checked program: domain and problem.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Program {
    /// Every time point lies in `[0, horizon]`.
    pub horizon: i64,
    /// Every coordinate lies in `[0, space]`.
    pub space: i64,
    /// Resources by id.
    pub resources: Vec<Resource>,
    /// Concepts by id.
    pub concepts: Vec<Concept>,
    /// Objects by id.
    pub objects: Vec<Object>,
    /// Predicates by id.
    pub predicates: Vec<Predicate>,
    /// The general spatial knowledge.
    pub knowledge: Vec<SpatialRule>,
    /// Operators by id.
    pub operators: Vec<OperatorDef>,
    /// Initial and observed fluents.
    pub fluents: Vec<FluentDef>,
    /// Goals.
    pub goals: Vec<FluentDef>,
    /// Constraints between problem labels.
    pub constraints: Vec<LabelConstraint>,
    /// The spatial predicate `on/2`, if the program uses it.
    pub on: Option<PredicateId>,
}

impl Program {
    /// The concept of an object.
    pub fn concept_of(&self, o: ObjectId) -> &Concept {
        &self.concepts[self.objects[o.ix()].concept.ix()]
    }

    /// Whether an object is a support with geometry.
    pub fn is_bounded_support(&self, o: ObjectId) -> bool {
        matches!(
            self.concept_of(o).kind,
            ConceptKind::Support { bounded: true }
        )
    }

    /// Whether an object is a support.
    pub fn is_support(&self, o: ObjectId) -> bool {
        matches!(self.concept_of(o).kind, ConceptKind::Support { .. })
    }

    /// Whether plans may re-place the object.
    pub fn is_movable(&self, o: ObjectId) -> bool {
        self.concept_of(o).kind == ConceptKind::Movable
    }

    /// `Some((object, support))` when the atom is the spatial fluent `on(object, support)`.
    pub fn spatial_args(&self, atom: &GroundAtom) -> Option<(ObjectId, ObjectId)> {
        match (self.on, atom.args.as_slice()) {
            (Some(on), [o, s]) if atom.predicate == on => Some((*o, *s)),
            _ => None,
        }
    }

    /// `name(arg, ...)` of an atom, for messages and output.
    pub fn atom_text(&self, atom: &GroundAtom) -> String {
        let args: Vec<&str> = atom
            .args
            .iter()
            .map(|o| self.objects[o.ix()].name.as_str())
            .collect();
        format!(
            "{}({})",
            self.predicates[atom.predicate.ix()].name,
            args.join(", ")
        )
    }

    /// `resource(args)` of a usage, as the JSON plan names it (`located(fork1)`).
    pub fn usage_key(&self, u: &Usage) -> String {
        self.instance_key(u.resource, &u.args)
    }

    /// `resource(args)`, as the JSON plan names a resource instance (`located(fork1)`).
    pub fn instance_key(&self, resource: ResourceId, args: &[ObjectId]) -> String {
        let mut key = self.resources[resource.ix()].name.clone();
        for (i, o) in args.iter().enumerate() {
            key.push(if i == 0 { '(' } else { ',' });
            key.push_str(&self.objects[o.ix()].name);
        }
        if !args.is_empty() {
            key.push(')');
        }
        key
    }

    /// How many instances of `group` `support` holds (0 when it holds none).
    pub fn instances(&self, support: ObjectId, group: ConceptId) -> u32 {
        self.objects[support.ix()]
            .holds
            .iter()
            .filter(|h| h.group == group)
            .map(|h| h.count)
            .sum()
    }

    /// The group whose instances concept `c`'s places lie in: the group itself, the group `c`
    /// belongs to, or none.
    pub fn group_of(&self, c: ConceptId) -> Option<ConceptId> {
        let concept = &self.concepts[c.ix()];
        match concept.kind {
            ConceptKind::Group => Some(c),
            _ => concept.group,
        }
    }

    /// How many places concept `c` has on bounded support `support`: one per instance for a
    /// group, or a concept of one, where the support holds it (none elsewhere); one for every
    /// other concept.
    pub fn places_on(&self, c: ConceptId, support: ObjectId) -> u32 {
        match self.group_of(c) {
            Some(g) => self.instances(support, g),
            None => 1,
        }
    }

    /// The object named `name`.
    pub fn object(&self, name: &str) -> Option<ObjectId> {
        self.objects
            .iter()
            .position(|o| o.name == name)
            .map(|i| ObjectId(i as u32))
    }
}
