//! Adherence to the general spatial knowledge (Section III-C of the paper).
//!
//! Each bounded support carries one decision: which of the objects seen on it to re-place.
//! Its resolvers are the repairs of its layout (see [`crate::spatial::repair`]): fewest
//! objects first, then the most flexible layout first, all of them eventually, so the search
//! stays complete. A repair keeps every other object where it was seen (its observation takes
//! its concept's place and lasts to the horizon) and gives each re-placed object a new
//! placement goal after its observation, in its concept's place.

use super::conflict::Resolver;
use super::network::{NodeKind, Origin, SpatialFluent};
use super::Planner;
use crate::model::GroundAtom;
use crate::spatial::repair::repairs_of_size;
use crate::temporal::allen::Range;
use crate::temporal::stn::Inconsistent;

/// The first bounded support whose adherence is not decided yet.
pub fn undecided(p: &Planner) -> Option<usize> {
    (0..p.supports.len()).find(|&k| !p.net.flags[k])
}

/// The repairs of support `k` that re-place exactly `size` objects, in heuristic order.
pub fn resolvers(p: &mut Planner, k: usize, size: usize, out: &mut Vec<Resolver>) {
    let info = &p.supports[k];
    let repairs = repairs_of_size(
        &mut p.net.supports[k].layout,
        &info.sightings,
        &info.forced,
        size,
    );
    out.extend(repairs.into_iter().map(|r| Resolver::Repair {
        support: k,
        moved: r.moved,
    }));
}

/// The largest repair support `k` can need.
pub fn max_size(p: &Planner, k: usize) -> usize {
    p.supports[k].sightings.iter().filter(|s| s.movable).count()
}

/// The smallest repair support `k` can have.
pub fn min_size(p: &Planner, k: usize) -> usize {
    p.supports[k].forced.len()
}

/// Applies a repair of support `k`.
pub fn apply(p: &mut Planner, k: usize, moved: &[usize]) -> Result<(), Inconsistent> {
    let h = p.net.horizon();
    let support = p.net.supports[k].support;
    let on = p.program.on;
    for i in 0..p.supports[k].sightings.len() {
        let s = p.supports[k].sightings[i];
        let obs = p.supports[k].nodes[i];
        if !moved.contains(&i) {
            p.net.supports[k].layout.equal(s.rect, s.place)?;
            let end = p.net.nodes[obs as usize].end;
            p.net.stn.bound(end, Range::exact(h))?;
            continue;
        }
        let Some(on) = on else { continue };
        let atom = GroundAtom {
            predicate: on,
            args: vec![s.object, support],
        };
        let label = format!("{}_replaced", p.net.nodes[obs as usize].label);
        let goal = p.net.add_node(
            NodeKind::Fluent(atom),
            label,
            Origin::Replacement,
            None,
            false,
        );
        let (gs, ge) = (
            p.net.nodes[goal as usize].start,
            p.net.nodes[goal as usize].end,
        );
        let oe = p.net.nodes[obs as usize].end;
        p.net.stn.constrain(oe, gs, Range::POSITIVE)?;
        p.net.stn.bound(ge, Range::exact(h))?;
        p.net.add_spatial(
            k,
            SpatialFluent {
                node: goal,
                object: s.object,
                rect: s.place,
            },
        );
    }
    p.net.set_flag(k);
    Ok(())
}
