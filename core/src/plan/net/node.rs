//! What the network is made of: nodes (fluents and actions), resource instances and their
//! users, bounded supports and their spatial fluents.

use crate::model::{GroundAtom, ObjectId, OperatorId, ResourceId};
use crate::plan::net::ids::NodeId;
use crate::spatial::layout::{Layout, RectVars, Side};
use crate::temporal::moves::Tick;
use crate::temporal::stn::{Cause, TimePoint};

/// Where a fluent comes from (the JSON plan's `origin`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// An initial fluent of the problem (no `at`).
    Initial,
    /// An observation: a spatial fluent with `at` on a bounded support.
    Observed,
    /// A goal of the problem.
    Goal,
    /// A precondition of an action in the plan.
    Precondition,
    /// An effect of an action in the plan.
    Effect,
    /// A new placement goal made by adherence to the spatial knowledge.
    Replacement,
    /// A transit placement: a precondition `on(x, s)` on a bounded support that an action
    /// brings (the object is put down there to be picked up again). It lies inside `s` and
    /// apart from what is there meanwhile, but takes no place of the layout.
    Transit,
    /// An action.
    Action,
}

impl Origin {
    /// The name used in the JSON plan.
    pub fn name(self) -> &'static str {
        match self {
            Origin::Initial => "initial",
            Origin::Observed => "observed",
            Origin::Goal => "goal",
            Origin::Precondition => "precondition",
            Origin::Effect => "effect",
            Origin::Replacement => "replacement",
            Origin::Transit => "transit",
            Origin::Action => "action",
        }
    }
}

/// What a node stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// A fluent: what holds.
    Fluent(GroundAtom),
    /// An action: a ground operator.
    Action {
        /// The operator.
        op: OperatorId,
        /// Its arguments, one per parameter.
        args: Vec<ObjectId>,
    },
}

/// A fluent or an action in the network.
#[derive(Clone, Debug)]
pub struct Node {
    /// Fluent or action.
    pub kind: NodeKind,
    /// The problem's label, or the operator's local label (`h`, `o`).
    pub label: String,
    /// Where it comes from.
    pub origin: Origin,
    /// Start point.
    pub start: TimePoint,
    /// End point.
    pub end: TimePoint,
    /// For a precondition: the action that requires it. For an action: the fluent it was
    /// added to support. Used to guard against regress loops.
    pub parent: Option<NodeId>,
    /// Whether causal support is settled (always true but for goals and preconditions).
    pub supported: bool,
    /// When unified with another fluent: that fluent (this node then only aliases it).
    pub alias: Option<NodeId>,
    /// What brought it into the network (the decision that made it, or the problem).
    pub cause: Cause,
    /// When unified: what unified it.
    pub alias_cause: Cause,
    /// For a goal or precondition once supported: what settled it (the expansion or
    /// unification chosen; a goal left open or unified would count otherwise as a user or a
    /// spatial fluent).
    pub supported_cause: Cause,
}

/// A resource instance and the nodes using it.
#[derive(Clone, Debug)]
pub struct Instance {
    /// The declared resource.
    pub resource: ResourceId,
    /// The instance's arguments.
    pub args: Vec<ObjectId>,
    /// Capacity.
    pub capacity: i64,
    /// Users and amounts (changed through [`crate::plan::net::network::Network::add_user`] and undone by
    /// [`crate::backtrack::Backtrack::restore`] only: `users_changed` stamps each change).
    pub users: Vec<(NodeId, i64)>,
    /// What made each of `users` a user (the decision that posted the use, or the problem).
    pub user_causes: Vec<Cause>,
    /// The tick of the last change to `users` (a user added or undone, or the instance made):
    /// equal ticks, the same users.
    pub(super) users_changed: Tick,
}

/// A spatial fluent on a bounded support: its node, object and rectangle in that layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SpatialFluent {
    /// The fluent's node.
    pub node: NodeId,
    /// The object placed.
    pub object: ObjectId,
    /// Its rectangle: an observed rectangle, or the place of the object's concept.
    pub rect: RectVars,
}

/// One bounded support's part of the network.
#[derive(Clone, Debug)]
pub struct SupportNet {
    /// The support.
    pub support: ObjectId,
    /// Its layout.
    pub layout: Layout,
    /// The spatial fluents on it.
    pub fluents: Vec<SpatialFluent>,
    /// Sides that keep the final places apart, from the repair chosen (`a` on `side` of `b`):
    /// the side spatial feasibility tries first for such a pair.
    pub hints: Vec<(RectVars, Side, RectVars)>,
    /// What registered each of `fluents` (the decision, or the problem).
    pub fluent_causes: Vec<Cause>,
}

impl SupportNet {
    /// The hinted side for keeping `a` apart from `b`, if any: `a` on that side of `b`.
    pub fn hint(&self, a: RectVars, b: RectVars) -> Option<Side> {
        self.hints.iter().find_map(|&(x, side, y)| {
            if (x, y) == (a, b) {
                Some(side)
            } else if (x, y) == (b, a) {
                Some(side.mirror())
            } else {
                None
            }
        })
    }
}
