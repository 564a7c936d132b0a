//! The decision variables of the search (the paper's conflicts) and their values (resolvers).

use crate::model::{ObjectId, OperatorId};
use crate::plan::net::network::{InstanceId, NodeId, SupportId};
use crate::spatial::layout::{RectVars, Side};

/// Something the network must settle before it is a feasible plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Conflict {
    /// Which observed objects on bounded support `support` (index into the network's supports)
    /// to re-place so that its layout adheres to the knowledge.
    Adherence {
        /// The support's index.
        support: SupportId,
    },
    /// Two spatial fluents on one support that may overlap in time and in space.
    Spatial {
        /// The support's index.
        support: SupportId,
        /// One fluent.
        a: NodeId,
        /// The other.
        b: NodeId,
    },
    /// A goal or precondition with no support yet.
    Causal {
        /// The open fluent.
        goal: NodeId,
    },
    /// Users of a resource instance that may overlap in time and together over-use it.
    Resource {
        /// The instance.
        instance: InstanceId,
        /// The users (a minimal critical set).
        users: Vec<NodeId>,
    },
}

/// One way to settle a conflict.
#[derive(Clone, Debug, PartialEq)]
pub enum Resolver {
    /// Re-place these sightings (indices into the support's sightings); keep the others.
    Repair {
        /// The support's index.
        support: SupportId,
        /// Sightings to re-place.
        moved: Vec<usize>,
        /// Sides that keep the final places apart, found when the repair was checked
        /// (`a` on `side` of `b`): spatial feasibility tries them first.
        sides: Vec<(RectVars, Side, RectVars)>,
        /// The place each of the support's finals takes (`SupportInfo::finals` order): an
        /// object of a group's concept takes an instance's, chosen with the repair.
        places: Vec<RectVars>,
        /// Sides that keep the instances of the support's groups apart, posted with it.
        apart: Vec<(RectVars, Side, RectVars)>,
    },
    /// `before` ends no later than `after` starts.
    Precede {
        /// The earlier node.
        before: NodeId,
        /// The later node.
        after: NodeId,
    },
    /// Keep rectangle `a` on `side` of rectangle `b` on support `support`.
    Separate {
        /// The support's index.
        support: SupportId,
        /// One rectangle.
        a: RectVars,
        /// Which side.
        side: Side,
        /// The other rectangle.
        b: RectVars,
    },
    /// The goal is the fluent `with` (unification).
    Unify {
        /// The open fluent.
        goal: NodeId,
        /// The fluent it becomes.
        with: NodeId,
    },
    /// Add the ground action `op(args)`, whose effect `effect` is the goal.
    Expand {
        /// The open fluent.
        goal: NodeId,
        /// The operator.
        op: OperatorId,
        /// Which of its effects is the goal.
        effect: usize,
        /// Its arguments.
        args: Vec<ObjectId>,
    },
}
