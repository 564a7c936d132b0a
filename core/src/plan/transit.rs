//! Transit placements (`language.md`, Extension 2: a table as a buffer).
//!
//! A precondition `on(x, s)` with `s` a bounded support is, in the paper's model, settled only
//! by unification: with what was seen there, or with a placement the layout accounts for. A
//! planner that may also *bring* it (an action puts `x` down on `s` to pick it up again) makes
//! a transit placement: a fresh rectangle inside `s`, of `x`'s size, that no place and no
//! knowledge binds; spatial feasibility keeps it apart from whatever is on `s` meanwhile, like
//! any other spatial fluent.
//!
//! The planner searches without them first ([`super::plan`]), so that a problem that has a
//! plan with unbounded supports (a tray) only keeps it; transit placements are allowed only
//! once that search has proved there is none.

use super::network::{NodeId, NodeKind, Origin, SpatialFluent};
use super::Planner;
use crate::model::ObjectId;
use crate::temporal::stn::Inconsistent;

/// The bounded support (its index among the network's supports) and the object of `goal`,
/// when `goal` is a precondition `on(x, s)` with `s` bounded: a goal that a transit
/// placement may settle.
/// `None` whenever the planner does not allow transit placements.
pub fn target(p: &Planner, goal: NodeId) -> Option<(usize, ObjectId)> {
    if !p.transit {
        return None;
    }
    let node = &p.net.nodes[goal as usize];
    if !matches!(node.origin, Origin::Precondition | Origin::Transit) {
        return None;
    }
    let NodeKind::Fluent(atom) = &node.kind else {
        return None;
    };
    let (object, support) = p.program.spatial_args(atom)?;
    if !p.program.is_bounded_support(support) {
        return None;
    }
    let k = p.net.supports.iter().position(|s| s.support == support)?;
    Some((k, object))
}

/// Makes `goal`, which an action now brings, a transit placement: a rectangle of its
/// object's size inside the support, registered for spatial feasibility. Does nothing for a
/// goal that is not a [`target`].
pub fn place(p: &mut Planner, goal: NodeId) -> Result<(), Inconsistent> {
    let Some((k, object)) = target(p, goal) else {
        return Ok(());
    };
    let size = p.program.concept_of(object).size;
    let rect = p.net.supports[k].layout.add_inside(size)?;
    p.net.add_spatial(
        k,
        SpatialFluent {
            node: goal,
            object,
            rect,
        },
    );
    p.net.set_origin(goal, Origin::Transit);
    Ok(())
}
