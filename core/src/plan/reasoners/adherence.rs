//! Adherence to the general spatial knowledge (Section III-C of the paper).
//!
//! Each bounded support carries one decision: which of the objects seen on it to re-place.
//! Its resolvers are the repairs of its layout (see [`crate::spatial::repair`]): fewest
//! objects first, then the most flexible layout first, all of them eventually, so the search
//! stays complete. A repair keeps every other object where it was seen (its observation takes
//! its concept's place and lasts to the horizon) and gives each re-placed object a new
//! placement goal after its observation, in its concept's place. Where the support holds two
//! instances of a group or more, the repair also says which instance's place each object of
//! the group's concepts takes (the kept ones: each assignment that keeps them, in
//! [`crate::spatial::assign::each_keep`]'s order; the others and the goals: each set of free
//! places, lowest first; a resolver each) and how the instances are kept apart (the first sides
//! found).

use crate::backtrack::Backtrack;
use crate::budget::Limit;
use crate::model::GroundAtom;
use crate::plan::net::network::{NodeKind, Origin, SpatialFluent, SupportId};
use crate::plan::planner::{Planner, SupportInfo};
use crate::plan::search::conflict::Resolver;
use crate::spatial::apart::{each_apart, keep_apart, Apart};
use crate::spatial::assign::each_keep;
use crate::spatial::layout::{Layout, RectVars, Side};
use crate::spatial::parts::Parts;
use crate::spatial::repair::Repair;
use crate::temporal::allen::Range;
use crate::temporal::stn::Inconsistent;

/// The first bounded support whose adherence is not decided yet.
pub fn undecided(p: &Planner) -> Option<SupportId> {
    p.supports.keys().find(|&k| !p.net.adherence_decided(k))
}

/// The repairs of support `k` that re-place exactly `size` objects, in heuristic order;
/// those whose final layout cannot keep everything apart are left out (no plan could follow
/// them: everything on the support at the end is there at once).
pub fn resolvers(p: &mut Planner, k: SupportId, size: usize, out: &mut Vec<Resolver>) {
    let Ok(mut parts) = parts(p, k) else {
        return;
    };
    for r in repairs(p, k, &mut parts, size) {
        resolvers_of(p, k, &r, out);
    }
}

/// The free objects seen on support `k`, in the parts its repairs are listed by
/// ([`Parts`]); the limit when the budget ran out first. They hold while the support's
/// layout is as it is now.
pub fn parts(p: &mut Planner, k: SupportId) -> Result<Parts, Limit> {
    let info = &p.supports[k];
    let layout = &mut p.net.supports[k].layout;
    Parts::new(layout, &info.sightings, &info.forced, &p.budget)
}

/// The repairs of support `k` that re-place exactly `size` objects, in heuristic order
/// (fewest objects, then most flexible first), from its `parts` ([`parts`], its layout as it
/// was then): each gives the resolvers [`resolvers_of`] lists.
pub fn repairs(p: &mut Planner, k: SupportId, parts: &mut Parts, size: usize) -> Vec<Repair> {
    let info = &p.supports[k];
    let layout = &mut p.net.supports[k].layout;
    parts.repairs_of_size(layout, &info.sightings, size, &p.budget)
}

/// The resolvers of repair `r` of support `k`, in the order [`resolvers`] lists them (none
/// when its final layout cannot keep everything apart), into `out`.
pub fn resolvers_of(p: &mut Planner, k: SupportId, r: &Repair, out: &mut Vec<Resolver>) {
    let (program, budget) = (p.program, &p.budget);
    let info = &p.supports[k];
    let layout = &mut p.net.supports[k].layout;
    let n = info.sightings.len();
    let kept: Vec<usize> = (0..n).filter(|i| !r.moved.contains(i)).collect();
    // Each assignment that keeps the kept objects, the instances of each group apart, then
    // each way to give the others free places: a resolver each.
    each_keep(
        layout,
        &info.sightings,
        &kept,
        budget,
        &mut |layout, assigned| {
            let groups = layout.groups().to_vec();
            let mut push = |layout: &mut Layout, apart: &[(RectVars, Side, RectVars)]| {
                for places in final_places(program, info, layout, &r.moved, assigned) {
                    if let Some(sides) = packed(program, budget, info, layout, &r.moved, &places) {
                        out.push(Resolver::Repair {
                            support: k,
                            moved: r.moved.clone(),
                            sides,
                            places,
                            apart: apart.to_vec(),
                        });
                    }
                }
                budget.out_of_time().is_some()
            };
            let mut sides = Vec::new();
            each_arrangement(
                layout, info, assigned, &groups, budget, &mut sides, &mut push,
            );
            budget.out_of_time().is_some()
        },
    );
}

/// The sides that keep the final `places` apart, as the fluents that hold them (`None`: no
/// sides can; empty: not known within the search's bounds, or no `on` to check).
fn packed(
    program: &crate::model::Program,
    budget: &crate::budget::Budget,
    info: &SupportInfo,
    layout: &mut Layout,
    moved: &[usize],
    places: &[RectVars],
) -> Option<Vec<(RectVars, Side, RectVars)>> {
    // Past the limit the answer is "keep it": a list cut short proves nothing.
    // Without an `on` predicate re-placed objects get no goal: nothing to check.
    if program.on.is_none() {
        return Some(Vec::new());
    }
    // The search meets a final place as the fluent that holds it: a kept object's observation
    // (its rectangle made equal to the place), a re-placement goal (made with the place), or
    // a goal's fluent.
    let fluent_rect = |f: usize| match info.sightings.get(f) {
        Some(s) if !moved.contains(&f) => s.rect,
        Some(_) => places[f],
        None => info.finals[f],
    };
    match keep_apart(layout, places, budget).unwrap_or(Apart::Unknown) {
        Apart::Impossible => None,
        Apart::Unknown => Some(Vec::new()),
        Apart::Found(path) => Some(
            path.into_iter()
                .map(|(i, side, j)| (fluent_rect(i), side, fluent_rect(j)))
                .collect(),
        ),
    }
}

/// Every way to place the finals of support `k` (`SupportInfo::finals` order) once the
/// sightings not `moved` have taken `assigned`: where the concept of an object that the plan
/// puts on the support has several places (a group's instances), each set of free ones, lowest
/// first, the objects taking them in order; none when a concept has too few free (more
/// objects of it than instances).
fn final_places(
    program: &crate::model::Program,
    info: &SupportInfo,
    layout: &Layout,
    moved: &[usize],
    assigned: &[RectVars],
) -> Vec<Vec<RectVars>> {
    let n = info.sightings.len();
    let base: Vec<RectVars> = (0..info.finals.len())
        .map(|f| if f < n { assigned[f] } else { info.finals[f] })
        .collect();
    let taken: Vec<RectVars> = (0..n)
        .filter(|i| !moved.contains(i))
        .map(|i| base[i])
        .collect();
    // The finals the plan places, by concept (with several places), in order.
    let mut placed: Vec<(crate::model::ConceptId, Vec<usize>)> = Vec::new();
    for (f, object) in info.final_objects.iter().enumerate() {
        let concept = program.objects[object.ix()].concept;
        if (f >= n || moved.contains(&f)) && layout.places_of(concept).len() > 1 {
            match placed.iter_mut().find(|(c, _)| *c == concept) {
                Some((_, fs)) => fs.push(f),
                None => placed.push((concept, vec![f])),
            }
        }
    }
    let mut out = vec![base];
    for (concept, finals) in placed {
        let free: Vec<RectVars> = layout
            .places_of(concept)
            .iter()
            .filter(|pl| !taken.contains(pl))
            .copied()
            .collect();
        let mut ways = Vec::new();
        choose(&free, finals.len(), 0, &mut Vec::new(), &mut ways);
        let (ways, finals) = (&ways, &finals);
        out = out
            .into_iter()
            .flat_map(|places| {
                ways.iter().map(move |way| {
                    let mut next = places.clone();
                    for (&f, &place) in finals.iter().zip(way) {
                        next[f] = place;
                    }
                    next
                })
            })
            .collect();
    }
    out
}

/// Every `m` of `from` (in order, lowest first) appended to `out`.
fn choose(
    from: &[RectVars],
    m: usize,
    start: usize,
    cur: &mut Vec<RectVars>,
    out: &mut Vec<Vec<RectVars>>,
) {
    if cur.len() == m {
        out.push(cur.clone());
        return;
    }
    for i in start..from.len() {
        cur.push(from[i]);
        choose(from, m, i + 1, cur, out);
        cur.pop();
    }
}

/// What [`each_arrangement`] asks at each arrangement: true stops there.
type ArrangementVisit<'v> = dyn FnMut(&mut Layout, &[(RectVars, Side, RectVars)]) -> bool + 'v;

/// Calls `visit` with the layout (the sides posted) and the sides, for each way of keeping
/// apart the instances of each of `groups`, until it returns true; returns whether it did.
/// Instances that hold none of the kept objects (`assigned`) are alike: they are taken in the
/// order of their left edges, so that one arrangement of them stands for its permutations.
fn each_arrangement(
    layout: &mut Layout,
    info: &SupportInfo,
    assigned: &[RectVars],
    groups: &[crate::model::ConceptId],
    budget: &crate::budget::Budget,
    sides: &mut Vec<(RectVars, Side, RectVars)>,
    visit: &mut ArrangementVisit<'_>,
) -> bool {
    let Some((&g, rest)) = groups.split_first() else {
        return visit(layout, sides);
    };
    let rects = layout.places_of(g).to_vec();
    let cp = layout.save_state();
    // Instance k holds a kept object when some kept sighting's place is its place for the
    // sighting's concept.
    let holds = |layout: &Layout, k: usize| {
        info.sightings.iter().enumerate().any(|(i, s)| {
            s.group == Some(g) && layout.places_of(s.concept).get(k) == Some(&assigned[i])
        })
    };
    let empty: Vec<usize> = (0..rects.len()).filter(|&k| !holds(layout, k)).collect();
    let ordered = empty.windows(2).all(|w| {
        let (a, b) = (rects[w[0]], rects[w[1]]);
        layout
            .axis_mut(crate::spatial::layout::Axis::X)
            .constrain(a.x1, b.x1, Range::at_least(0))
            .is_ok()
    });
    let mut stopped = false;
    if ordered {
        let _ = each_apart(layout, &rects, budget, &mut |layout, path| {
            let mark = sides.len();
            sides.extend(path.iter().map(|&(i, side, j)| (rects[i], side, rects[j])));
            stopped = each_arrangement(layout, info, assigned, rest, budget, sides, visit);
            sides.truncate(mark);
            stopped
        });
    }
    layout.restore(cp);
    stopped
}

/// The largest repair support `k` can need.
pub fn max_size(p: &Planner, k: SupportId) -> usize {
    p.supports[k].sightings.iter().filter(|s| s.movable).count()
}

/// The smallest repair support `k` can have.
pub fn min_size(p: &Planner, k: SupportId) -> usize {
    p.supports[k].forced.len()
}

/// Applies a repair of support `k`.
pub fn apply(
    p: &mut Planner,
    k: SupportId,
    moved: &[usize],
    sides: &[(RectVars, Side, RectVars)],
    places: &[RectVars],
    apart: &[(RectVars, Side, RectVars)],
) -> Result<(), Inconsistent> {
    let h = p.net.horizon();
    let support = p.net.supports[k].support;
    let on = p.program.on;
    for &(a, side, b) in apart {
        p.net.supports[k].layout.separate(a, side, b)?;
    }
    // A goal whose place is an instance's takes the one chosen.
    let n = p.supports[k].sightings.len();
    for (f, &place) in places.iter().enumerate().skip(n) {
        let rect = p.supports[k].finals[f];
        if rect != place {
            p.net.supports[k].layout.equal(rect, place)?;
        }
    }
    for i in 0..n {
        let s = p.supports[k].sightings[i];
        let obs = p.supports[k].nodes[i];
        let place = places.get(i).copied().unwrap_or(s.place);
        if !moved.contains(&i) {
            p.net.supports[k].layout.equal(s.rect, place)?;
            let end = p.net.nodes[obs].end;
            p.net.stn.bound(end, Range::exact(h))?;
            continue;
        }
        let Some(on) = on else { continue };
        let atom = GroundAtom {
            predicate: on,
            args: vec![s.object, support],
        };
        let label = format!("{}_replaced", p.net.nodes[obs].label);
        let goal = p.net.add_node(
            NodeKind::Fluent(atom),
            label,
            Origin::Replacement,
            None,
            false,
        );
        let (gs, ge) = (p.net.nodes[goal].start, p.net.nodes[goal].end);
        let oe = p.net.nodes[obs].end;
        p.net.stn.constrain(oe, gs, Range::POSITIVE)?;
        p.net.stn.bound(ge, Range::exact(h))?;
        p.net.add_spatial(
            k,
            SpatialFluent {
                node: goal,
                object: s.object,
                rect: place,
            },
        );
    }
    p.net.set_adherence_decided(k);
    p.net.set_hints(k, sides);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::{exp1, exp5};

    fn names(p: &Planner, k: SupportId, r: &Resolver) -> Vec<String> {
        match r {
            Resolver::Repair { moved, .. } => moved
                .iter()
                .map(|&i| {
                    p.program.objects[p.supports[k].sightings[i].object.ix()]
                        .name
                        .clone()
                })
                .collect(),
            other => panic!("not a repair: {other:?}"),
        }
    }

    #[test]
    fn experiment_1_must_re_place_both_utensils() {
        let program = exp1();
        let mut p = Planner::new(&program).unwrap();
        assert_eq!(undecided(&p), Some(SupportId::new(0)));
        assert_eq!(
            min_size(&p, SupportId::new(0)),
            2,
            "each utensil alone breaks the knowledge"
        );
        let mut out = Vec::new();
        resolvers(&mut p, SupportId::new(0), 1, &mut out);
        assert!(out.is_empty(), "no single object repairs experiment 1");
        resolvers(&mut p, SupportId::new(0), 2, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(names(&p, SupportId::new(0), &out[0]), ["fork1", "knife1"]);
    }

    #[test]
    fn experiment_5_offers_the_knife_first_then_the_fork() {
        let program = exp5();
        let mut p = Planner::new(&program).unwrap();
        let table2 = p
            .net
            .supports
            .position(|s| program.objects[s.support.ix()].name == "table2")
            .unwrap();
        let mut out = Vec::new();
        resolvers(&mut p, table2, 1, &mut out);
        let order: Vec<Vec<String>> = out.iter().map(|r| names(&p, table2, r)).collect();
        assert_eq!(
            order,
            [vec!["knife1".to_string()], vec!["fork1".to_string()]]
        );
    }

    #[test]
    fn a_repair_ties_the_kept_and_adds_a_placement_goal_per_moved_object() {
        let program = exp5();
        let mut p = Planner::new(&program).unwrap();
        let k = p
            .net
            .supports
            .position(|s| program.objects[s.support.ix()].name == "table2")
            .unwrap();
        let before = p.net.nodes.len();
        let knife = p.supports[k]
            .sightings
            .iter()
            .position(|s| program.objects[s.object.ix()].name == "knife1")
            .unwrap();
        apply(&mut p, k, &[knife], &[], &[], &[]).unwrap();
        assert_eq!(p.net.nodes.len(), before + 1);
        let goal = p.net.nodes.last().unwrap();
        assert_eq!(goal.origin, crate::plan::net::network::Origin::Replacement);
        assert!(!goal.supported);
        // The fork stays: its observation lasts to the horizon.
        let fork = p.supports[k].nodes[1 - knife];
        assert_eq!(p.net.stn.lower(p.net.nodes[fork].end), program.horizon);
        assert!(p.net.adherence_decided(k), "the decision is taken");
    }
}
