//! What can be wrong with a plan, as data. Each variant prints as one sentence naming the
//! action (`a3 place(cup1, table1)`), fluent (`f4 on(fork1, table1)`), object or program line
//! it concerns.

use std::fmt;

/// A place in the program: `file:line`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// The file's name as given (or `input N` when names were not given).
    pub file: String,
    /// Line, from 1.
    pub line: u32,
}

impl fmt::Display for Line {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file, self.line)
    }
}

/// One way a plan fails the certificate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Violation {
    /// The JSON's status is not `plan`.
    NotAPlan {
        /// The status it has.
        status: String,
    },
    /// An action whose name is no operator.
    UnknownOperator {
        /// The action.
        action: String,
    },
    /// An action with the wrong number of arguments.
    WrongArity {
        /// The action.
        action: String,
        /// The operator's arity.
        expected: usize,
    },
    /// A name that is no object of the program.
    UnknownObject {
        /// The action or fluent.
        item: String,
        /// The name.
        name: String,
    },
    /// A fluent whose predicate (name and arity) the program never uses.
    UnknownPredicate {
        /// The fluent.
        fluent: String,
    },
    /// An action's `uses` differ from what its operator says.
    WrongUses {
        /// The action.
        action: String,
        /// What the operator says.
        expected: String,
        /// What the plan says.
        found: String,
    },
    /// A fluent's `uses` leave out (or lower) a usage the program gives it.
    MissingUse {
        /// The fluent.
        fluent: String,
        /// `located(cup1)`.
        resource: String,
        /// The amount the program gives.
        amount: i64,
    },
    /// A resource key that names no declared resource instance.
    UnknownResource {
        /// The action or fluent.
        item: String,
        /// The key.
        resource: String,
    },
    /// A scheduled time (or placement coordinate) outside the bounds the plan prints for it.
    OutsideBounds {
        /// The action or fluent.
        item: String,
        /// `start`, `end`, `x1`, ...
        what: &'static str,
        /// The scheduled value.
        value: i64,
        /// The printed bounds.
        bounds: (i64, i64),
    },
    /// An interval scheduled to end before it starts.
    EndsBeforeStart {
        /// The action or fluent.
        item: String,
        /// Start.
        start: i64,
        /// End.
        end: i64,
    },
    /// A time point outside `[0, horizon]`, or a coordinate outside `[0, space]`.
    OutsideHorizon {
        /// The action or fluent.
        item: String,
        /// The value.
        value: i64,
        /// The limit.
        limit: i64,
    },
    /// The plan's horizon is not the program's.
    WrongHorizon {
        /// The plan's.
        plan: i64,
        /// The program's.
        program: i64,
    },
    /// An operator's precondition or effect with no fluent of its atom in the plan.
    MissingPart {
        /// The action.
        action: String,
        /// `requires` or `achieves`.
        role: &'static str,
        /// The operator's label.
        label: String,
        /// The ground atom.
        atom: String,
    },
    /// No choice of fluents for an action's labels meets its constraints on the schedule.
    OperatorConstraint {
        /// The action.
        action: String,
        /// The constraint as written, with the fluents it was read on.
        constraint: String,
        /// How it fails.
        detail: String,
    },
    /// Two actions claim one fluent as their effect.
    SharedEffect {
        /// The fluent.
        fluent: String,
        /// The actions.
        actions: Vec<String>,
    },
    /// A goal, precondition or placement that is neither in the problem nor any action's effect.
    Unsupported {
        /// The fluent.
        fluent: String,
        /// Its origin as printed.
        origin: String,
    },
    /// A fluent printed as initial or observed that the problem does not declare.
    NotInProblem {
        /// The fluent.
        fluent: String,
        /// Its label.
        label: String,
    },
    /// A problem fluent that the plan leaves out.
    ProblemFluentMissing {
        /// Where it is declared.
        line: Line,
        /// Its label.
        label: String,
    },
    /// A problem fluent scheduled outside its declared `[[ls,us],[le,ue]]`.
    ProblemFluentBounds {
        /// Where it is declared.
        line: Line,
        /// The fluent.
        fluent: String,
        /// `start` or `end`.
        what: &'static str,
        /// The scheduled value.
        value: i64,
        /// The declared bounds.
        bounds: String,
    },
    /// A problem fluent placed outside its declared `at`.
    ProblemFluentAt {
        /// Where it is declared.
        line: Line,
        /// The fluent.
        fluent: String,
    },
    /// A goal that no fluent meets at the end of the plan.
    GoalUnmet {
        /// Where it is declared.
        line: Line,
        /// Its label.
        label: String,
        /// Its atom.
        atom: String,
    },
    /// A `constraint` line of the problem that the schedule breaks.
    ConstraintBroken {
        /// The line as read (`constraint o1 before g`).
        constraint: String,
        /// How it fails.
        detail: String,
    },
    /// A resource instance used beyond its capacity.
    OverCapacity {
        /// `located(fork1)`.
        resource: String,
        /// From this instant on.
        time: i64,
        /// The use at that instant.
        load: i128,
        /// The capacity.
        capacity: i64,
        /// The users at that instant.
        users: Vec<String>,
    },
    /// A spatial fluent on a bounded support with no placement.
    NoPlacement {
        /// The fluent.
        fluent: String,
    },
    /// A placement not inside its support.
    OutsideSupport {
        /// The fluent.
        fluent: String,
        /// The support.
        support: String,
    },
    /// A placement whose size the knowledge does not allow.
    WrongSize {
        /// The fluent or object.
        item: String,
        /// Width and height.
        size: (i64, i64),
        /// The allowed size, as written.
        allowed: String,
    },
    /// Two objects on one support that intersect while both are there.
    Clash {
        /// One fluent.
        a: String,
        /// The other.
        b: String,
        /// The time both hold.
        time: (i64, i64),
    },
    /// An object on a bounded support at the end whose `placements` entry is missing or wrong.
    FinalPlacement {
        /// The object.
        object: String,
        /// The support.
        support: String,
        /// What is wrong.
        detail: String,
    },
    /// An object seen on a bounded support that ends nowhere the plan can say.
    Lost {
        /// The object.
        object: String,
        /// Where it was seen.
        support: String,
    },
    /// An object marked as not moved that is not exactly where it was seen.
    NotWhereSeen {
        /// The object.
        object: String,
        /// The support.
        support: String,
    },
    /// A `moved` flag that does not tell what the plan did.
    MovedFlag {
        /// The object.
        object: String,
        /// The flag printed.
        claimed: bool,
    },
    /// A fixed object that the plan moves.
    FixedMoved {
        /// The object.
        object: String,
        /// The action or fluent that moves it.
        by: String,
    },
    /// Two objects of one concept on one support at the end.
    TwoOfAConcept {
        /// The support.
        support: String,
        /// The objects.
        objects: (String, String),
    },
    /// An object that ends on a support where its concept has no place: it belongs to a group
    /// the support holds no instance of.
    NoPlace {
        /// The object.
        object: String,
        /// The support.
        support: String,
    },
    /// An instance of a group on a support with two or more that the plan does not place
    /// (no `instances` entry for it).
    NoInstance {
        /// The support.
        support: String,
        /// The group.
        group: String,
        /// The instance (1-based).
        instance: u32,
    },
    /// Two instances of one group that intersect at the end.
    InstancesIntersect {
        /// The support.
        support: String,
        /// The group.
        group: String,
        /// The two instances (1-based).
        instances: (u32, u32),
    },
    /// A rule of the spatial knowledge that the final layout breaks.
    FinalRule {
        /// The support.
        support: String,
        /// The rule as written.
        rule: String,
        /// The axis and how it fails.
        detail: String,
    },
    /// An object's `at` that its final placement breaks.
    FinalAt {
        /// The object.
        object: String,
    },
    /// The final layout has no room for the knowledge's places (the STP is inconsistent).
    FinalLayout {
        /// The support.
        support: String,
    },
    /// The plan re-places more objects than necessary.
    NotFewest {
        /// The support.
        support: String,
        /// What the plan re-places.
        moved: Vec<String>,
        /// A smaller set that suffices.
        fewer: Vec<String>,
    },
    /// The plan makes more transit placements than a plan re-placing the same objects to the
    /// same final places needs (`language.md`, Extension 2: the fewest, after the objects).
    NotFewestTransits {
        /// How many the plan makes.
        transits: usize,
        /// How many a plan the certificate found makes.
        fewer: usize,
    },
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "nothing".into()
    } else {
        v.join(", ")
    }
}

impl Violation {
    /// A short name of the kind of violation (`over_capacity`), for JSON.
    pub fn kind(&self) -> &'static str {
        use Violation::*;
        match self {
            NotAPlan { .. } => "not_a_plan",
            UnknownOperator { .. } => "unknown_operator",
            WrongArity { .. } => "wrong_arity",
            UnknownObject { .. } => "unknown_object",
            UnknownPredicate { .. } => "unknown_predicate",
            WrongUses { .. } => "wrong_uses",
            MissingUse { .. } => "missing_use",
            UnknownResource { .. } => "unknown_resource",
            OutsideBounds { .. } => "outside_bounds",
            EndsBeforeStart { .. } => "ends_before_start",
            OutsideHorizon { .. } => "outside_horizon",
            WrongHorizon { .. } => "wrong_horizon",
            MissingPart { .. } => "missing_part",
            OperatorConstraint { .. } => "operator_constraint",
            SharedEffect { .. } => "shared_effect",
            Unsupported { .. } => "unsupported",
            NotInProblem { .. } => "not_in_problem",
            ProblemFluentMissing { .. } => "problem_fluent_missing",
            ProblemFluentBounds { .. } => "problem_fluent_bounds",
            ProblemFluentAt { .. } => "problem_fluent_at",
            GoalUnmet { .. } => "goal_unmet",
            ConstraintBroken { .. } => "constraint_broken",
            OverCapacity { .. } => "over_capacity",
            NoPlacement { .. } => "no_placement",
            OutsideSupport { .. } => "outside_support",
            WrongSize { .. } => "wrong_size",
            Clash { .. } => "clash",
            FinalPlacement { .. } => "final_placement",
            Lost { .. } => "lost",
            NotWhereSeen { .. } => "not_where_seen",
            MovedFlag { .. } => "moved_flag",
            FixedMoved { .. } => "fixed_moved",
            TwoOfAConcept { .. } => "two_of_a_concept",
            NoPlace { .. } => "no_place",
            NoInstance { .. } => "no_instance",
            InstancesIntersect { .. } => "instances_intersect",
            FinalRule { .. } => "final_rule",
            FinalAt { .. } => "final_at",
            FinalLayout { .. } => "final_layout",
            NotFewest { .. } => "not_fewest",
            NotFewestTransits { .. } => "not_fewest_transits",
        }
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Violation::*;
        match self {
            NotAPlan { status } => write!(f, "the outcome is `{status}`, not a plan"),
            UnknownOperator { action } => write!(f, "{action}: no operator has this name"),
            WrongArity { action, expected } => {
                write!(f, "{action}: the operator takes {expected} argument(s)")
            }
            UnknownObject { item, name } => write!(f, "{item}: `{name}` is no object of the program"),
            UnknownPredicate { fluent } => {
                write!(f, "{fluent}: the program never uses this predicate with this arity")
            }
            WrongUses { action, expected, found } => {
                write!(f, "{action} uses {found}, but its operator says {expected}")
            }
            MissingUse { fluent, resource, amount } => {
                write!(f, "{fluent} must use {amount} of {resource}, and the plan leaves it out")
            }
            UnknownResource { item, resource } => {
                write!(f, "{item} uses `{resource}`, which is no resource of the program")
            }
            OutsideBounds { item, what, value, bounds } => write!(
                f,
                "{item}: its {what} {value} lies outside its printed bounds [{}, {}]",
                bounds.0, bounds.1
            ),
            EndsBeforeStart { item, start, end } => {
                write!(f, "{item} is scheduled to end at {end}, before it starts at {start}")
            }
            OutsideHorizon { item, value, limit } => {
                write!(f, "{item}: {value} lies outside [0, {limit}]")
            }
            WrongHorizon { plan, program } => {
                write!(f, "the plan's horizon is {plan}, the program's {program}")
            }
            MissingPart { action, role, label, atom } => write!(
                f,
                "{action}: no fluent of the plan is its `{role} {label}: {atom}`"
            ),
            OperatorConstraint { action, constraint, detail } => {
                write!(f, "{action}: `{constraint}` does not hold on the schedule ({detail})")
            }
            SharedEffect { fluent, actions } => {
                write!(f, "{fluent} is the effect of several actions: {}", actions.join(", "))
            }
            Unsupported { fluent, origin } => write!(
                f,
                "{fluent} ({origin}) is supported by nothing: no problem fluent and no action's effect"
            ),
            NotInProblem { fluent, label } => write!(
                f,
                "{fluent} is printed as a problem fluent `{label}`, which the problem does not declare with this atom"
            ),
            ProblemFluentMissing { line, label } => {
                write!(f, "{line}: the fluent `{label}` is missing from the plan")
            }
            ProblemFluentBounds { line, fluent, what, value, bounds } => write!(
                f,
                "{line}: {fluent} has its {what} at {value}, outside the declared {bounds}"
            ),
            ProblemFluentAt { line, fluent } => {
                write!(f, "{line}: {fluent} is placed outside its declared `at`")
            }
            GoalUnmet { line, label, atom } => write!(
                f,
                "{line}: the goal `{label}: {atom}` holds in no fluent of the plan at the end"
            ),
            ConstraintBroken { constraint, detail } => {
                write!(f, "`{constraint}` does not hold on the schedule ({detail})")
            }
            OverCapacity { resource, time, load, capacity, users } => write!(
                f,
                "{resource} is used {load} > {capacity} from time {time}, by {}",
                users.join(", ")
            ),
            NoPlacement { fluent } => write!(f, "{fluent} is on a bounded support but has no placement"),
            OutsideSupport { fluent, support } => {
                write!(f, "{fluent} is placed outside {support}")
            }
            WrongSize { item, size, allowed } => write!(
                f,
                "{item} is {} x {}, but its size must be {allowed}",
                size.0, size.1
            ),
            Clash { a, b, time } => write!(
                f,
                "{a} and {b} intersect while both hold, from {} to {}",
                time.0, time.1
            ),
            FinalPlacement { object, support, detail } => {
                write!(f, "{object} on {support} at the end: {detail}")
            }
            Lost { object, support } => write!(
                f,
                "{object} was seen on {support} and ends neither there nor where a goal asks"
            ),
            NotWhereSeen { object, support } => write!(
                f,
                "{object} is marked as not moved but does not stand where it was seen on {support}"
            ),
            MovedFlag { object, claimed } => write!(
                f,
                "{object} is marked `moved: {claimed}`, but the plan {} it",
                if *claimed { "does not move" } else { "moves" }
            ),
            FixedMoved { object, by } => write!(f, "{object} is fixed, but {by} moves it"),
            TwoOfAConcept { support, objects } => write!(
                f,
                "{} and {} are of one concept and both end on {support}",
                objects.0, objects.1
            ),
            NoPlace { object, support } => write!(
                f,
                "{object} ends on {support}, where its concept has no place (its group is not held there)"
            ),
            NoInstance {
                support,
                group,
                instance,
            } => write!(
                f,
                "the plan does not say where instance {instance} of {group} lies on {support}"
            ),
            InstancesIntersect {
                support,
                group,
                instances,
            } => write!(
                f,
                "instances {} and {} of {group} intersect on {support}",
                instances.0, instances.1
            ),
            FinalRule { support, rule, detail } => write!(
                f,
                "the final layout on {support} breaks `spatial {rule}` ({detail})"
            ),
            FinalAt { object } => write!(f, "{object} ends outside its declared `at`"),
            FinalLayout { support } => write!(
                f,
                "the final layout on {support} leaves no room for the places the spatial knowledge demands"
            ),
            NotFewest { support, moved, fewer } => write!(
                f,
                "the plan re-places {} on {support}, but re-placing {} suffices",
                list(moved),
                list(fewer)
            ),
            NotFewestTransits { transits, fewer } => write!(
                f,
                "the plan makes {transits} transit placement(s), but re-placing the same objects \
                 to the same places takes {fewer}"
            ),
        }
    }
}
