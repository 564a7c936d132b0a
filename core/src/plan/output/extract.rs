//! From a network with no conflict left to a plan: most-centred placements, the earliest-time
//! schedule, and the plan as plain data (names, bounds, usages).

use crate::id::IdVec;
use crate::plan::net::network::{NodeId, NodeKind, Origin};
use crate::plan::planner::Planner;
use crate::spatial::layout::{CornerBounds, Layout, RectVars, Side};
use crate::spatial::placement::place_most_centred;

/// An action of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanAction {
    /// Its node in the network.
    pub node: NodeId,
    /// The operator.
    pub op: crate::model::OperatorId,
    /// Its arguments.
    pub objects: Vec<crate::model::ObjectId>,
    /// The operator's name.
    pub name: String,
    /// Its arguments' names.
    pub args: Vec<String>,
    /// Bounds of its start.
    pub start: (i64, i64),
    /// Bounds of its end.
    pub end: (i64, i64),
    /// What it uses: `(resource, amount)`, `located(fork1)` style names.
    pub uses: Vec<(String, i64)>,
    /// Its scheduled start and end (the earliest-time solution).
    pub at: (i64, i64),
    /// Where it puts an object down on a bounded support, if it does: the placement of the
    /// spatial fluent it was added for (a final place, or a transit placement).
    pub puts: Option<Put>,
}

/// Where an action puts an object down on a bounded support.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Put {
    /// The object.
    pub object: String,
    /// The bounded support.
    pub support: String,
    /// `[x1, x2, y1, y2]`.
    pub rect: [i64; 4],
}

/// A fluent of the plan's network.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanFluent {
    /// Its node in the network.
    pub node: NodeId,
    /// The problem's label, or `action.label` for one an action brought.
    pub label: String,
    /// Its predicate.
    pub predicate: String,
    /// Its arguments' names.
    pub args: Vec<String>,
    /// Where it comes from.
    pub origin: Origin,
    /// Bounds of its start.
    pub start: (i64, i64),
    /// Bounds of its end.
    pub end: (i64, i64),
    /// What it uses.
    pub uses: Vec<(String, i64)>,
    /// For a spatial fluent on a bounded support: propagated corner bounds.
    pub rect: Option<CornerBounds>,
    /// For a spatial fluent on a bounded support: the most-centred rectangle `[x1, x2, y1, y2]`.
    pub placement: Option<[i64; 4]>,
    /// Its scheduled start and end.
    pub at: (i64, i64),
}

/// Where an object stands at the end of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Placement {
    /// The object.
    pub object: String,
    /// The bounded support.
    pub support: String,
    /// `[x1, x2, y1, y2]`.
    pub rect: [i64; 4],
    /// Whether the plan put it there.
    pub moved: bool,
    /// For an object of a group's concept: the group and the instance (1-based) it is in.
    pub group: Option<(String, u32)>,
}

/// The rectangle of one instance of a group at the end of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Instance {
    /// The bounded support that holds it.
    pub support: String,
    /// The group.
    pub group: String,
    /// Which instance (1-based).
    pub instance: u32,
    /// `[x1, x2, y1, y2]`, most-centred once the final placements are fixed.
    pub rect: [i64; 4],
}

/// An object seen on a bounded support that the plan takes off it for good.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Departure {
    /// The object.
    pub object: String,
    /// The bounded support it was seen on.
    pub from: String,
    /// The support it ends on (unbounded, so with no rectangle), if a goal says.
    pub to: Option<String>,
}

/// A feasible plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The horizon.
    pub horizon: i64,
    /// Actions, by earliest start, then name and arguments.
    pub actions: Vec<PlanAction>,
    /// Fluents, in the order they entered the network.
    pub fluents: Vec<PlanFluent>,
    /// Final placements on bounded supports, by support then object.
    pub placements: Vec<Placement>,
    /// Objects seen on a bounded support that end elsewhere (held, or on an unbounded support).
    pub departures: Vec<Departure>,
    /// The instances of groups on bounded supports, by support then group.
    pub instances: Vec<Instance>,
}

impl Plan {
    /// How many objects the plan re-places: put in a new place on a bounded support, or taken
    /// from one to end elsewhere.
    pub fn replaced(&self) -> usize {
        self.placements.iter().filter(|p| p.moved).count() + self.departures.len()
    }

    /// How many transit placements it makes ([`Origin::Transit`]).
    pub fn transits(&self) -> usize {
        self.fluents
            .iter()
            .filter(|f| f.origin == Origin::Transit)
            .count()
    }
}

/// Keeps the transit placement `r` off each of the final places `finals` (already fixed) where
/// the layout lets it, on the side with the most room: an object put down in passing is best
/// left where no later step needs to put anything. Where no side is possible it stays as the
/// search left it (it is gone before that place is taken).
fn keep_off(layout: &mut Layout, r: RectVars, finals: &[RectVars]) {
    for &f in finals {
        let mut sides = Side::ALL.map(|s| (layout.separation_slack(r, s, f), s));
        sides.sort_by_key(|&(slack, _)| std::cmp::Reverse(slack));
        for (slack, side) in sides {
            if slack >= 0 && layout.separate(r, side, f).is_ok() {
                break;
            }
        }
    }
}

/// Extracts the plan; fixes placements in the layouts (the planner is done with them).
pub fn extract(p: &mut Planner) -> Plan {
    let program = p.program;
    let name = |o: &crate::model::ObjectId| program.objects[o.ix()].name.clone();
    // Corner bounds before any placement is fixed, then placements: final fluents first (goals,
    // re-placements, objects that stay), each fixed before the next is chosen.
    let mut rects: IdVec<NodeId, Option<CornerBounds>> = IdVec::from_elem(None, p.net.nodes.len());
    let mut placements: IdVec<NodeId, Option<[i64; 4]>> = IdVec::from_elem(None, p.net.nodes.len());
    let mut finals = Vec::new();
    let mut instances = Vec::new();
    for k in p.net.supports.keys() {
        let support = p.net.supports[k].support;
        let fluents = p.net.supports[k].fluents.clone();
        for f in &fluents {
            rects[f.node] = Some(p.net.supports[k].layout.bounds(f.rect));
        }
        let replaced = |o| {
            fluents.iter().any(|g| {
                g.object == o
                    && matches!(
                        p.net.nodes[g.node].origin,
                        Origin::Replacement | Origin::Goal
                    )
            })
        };
        let mut order: Vec<(bool, usize)> = fluents
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let node = &p.net.nodes[f.node];
                let is_final = node.alias.is_none()
                    && match node.origin {
                        Origin::Goal | Origin::Replacement => true,
                        Origin::Observed => {
                            !replaced(f.object) && !crate::scene::has_goal(program, f.object)
                        }
                        _ => false,
                    };
                (!is_final, i)
            })
            .collect();
        order.sort();
        let mut placed_finals: Vec<RectVars> = Vec::new();
        for (not_final, i) in order {
            let f = fluents[i];
            let transit = p.net.nodes[f.node].origin == Origin::Transit;
            let layout = &mut p.net.supports[k].layout;
            if transit {
                keep_off(layout, f.rect, &placed_finals);
            }
            if !not_final {
                placed_finals.push(f.rect);
            }
            let rect = place_most_centred(layout, f.rect).unwrap_or_else(|_| {
                let b = layout.bounds(f.rect);
                [b[0].0, b[1].0, b[2].0, b[3].0]
            });
            placements[f.node] = Some(rect);
            if !not_final {
                let origin = p.net.nodes[f.node].origin;
                let concept = program.objects[f.object.ix()].concept;
                let group = program.concept_of(f.object).group.map(|g| {
                    // The instance whose place it is: the one fixed where it now is.
                    let at = layout.bounds(f.rect);
                    let k = layout
                        .places_of(concept)
                        .iter()
                        .position(|&pl| layout.bounds(pl) == at)
                        .unwrap_or(0);
                    (program.concepts[g.ix()].name.clone(), k as u32 + 1)
                });
                finals.push(Placement {
                    object: name(&f.object),
                    support: name(&support),
                    rect,
                    moved: origin != Origin::Observed,
                    group,
                });
            }
        }
        // Each instance around what ended in it.
        for h in &program.objects[support.ix()].holds {
            let layout = &mut p.net.supports[k].layout;
            for (i, place) in layout.places_of(h.group).to_vec().into_iter().enumerate() {
                let rect = place_most_centred(layout, place).unwrap_or_else(|_| {
                    let b = layout.bounds(place);
                    [b[0].0, b[1].0, b[2].0, b[3].0]
                });
                instances.push(Instance {
                    support: name(&support),
                    group: program.concepts[h.group.ix()].name.clone(),
                    instance: i as u32 + 1,
                    rect,
                });
            }
        }
    }
    finals.sort_by(|a, b| (&a.support, &a.object).cmp(&(&b.support, &b.object)));
    let mut departures = Vec::new();
    for s in &p.net.supports {
        for f in &s.fluents {
            let object = name(&f.object);
            let observed = p.net.nodes[f.node].origin == Origin::Observed;
            if !observed || finals.iter().any(|pl| pl.object == object) {
                continue;
            }
            let to = p
                .net
                .nodes
                .iter()
                .find_map(|n| match (&n.kind, n.origin, n.alias) {
                    (NodeKind::Fluent(atom), Origin::Goal, None) => program
                        .spatial_args(atom)
                        .filter(|(o, _)| *o == f.object)
                        .map(|(_, s)| name(&s)),
                    _ => None,
                });
            departures.push(Departure {
                object,
                from: name(&s.support),
                to,
            });
        }
    }

    // Each instance's name made once, not once per use.
    let keys: Vec<String> = p
        .net
        .instances
        .iter()
        .map(|inst| program.instance_key(inst.resource, &inst.args))
        .collect();
    let uses_of = |n: NodeId| -> Vec<(String, i64)> {
        p.net
            .instances
            .iter()
            .zip(&keys)
            .flat_map(|(inst, key)| {
                inst.users
                    .iter()
                    .filter(move |(u, _)| *u == n)
                    .map(move |(_, amount)| (key.clone(), *amount))
            })
            .collect()
    };
    let mut actions = Vec::new();
    let mut fluents = Vec::new();
    for (n, node) in p.net.nodes.enumerate() {
        if node.alias.is_some() {
            continue;
        }
        let (start, end) = p.net.interval_bounds(n);
        let at = (start.0, end.0);
        match &node.kind {
            NodeKind::Action { op, args } => actions.push(PlanAction {
                node: n,
                op: *op,
                objects: args.clone(),
                name: program.operators[op.ix()].name.clone(),
                args: args.iter().map(name).collect(),
                start,
                end,
                uses: uses_of(n),
                at,
                puts: node.parent.and_then(|g| {
                    let rect = placements[g]?;
                    let NodeKind::Fluent(atom) = &p.net.nodes[g].kind else {
                        return None;
                    };
                    let (object, support) = program.spatial_args(atom)?;
                    Some(Put {
                        object: name(&object),
                        support: name(&support),
                        rect,
                    })
                }),
            }),
            NodeKind::Fluent(atom) => {
                let label = match (node.origin, node.parent) {
                    (Origin::Precondition | Origin::Transit | Origin::Effect, Some(a)) => {
                        format!("{}#{}.{}", p.net.nodes[a].label, a, node.label)
                    }
                    _ => node.label.clone(),
                };
                fluents.push(PlanFluent {
                    node: n,
                    label,
                    predicate: program.predicates[atom.predicate.ix()].name.clone(),
                    args: atom.args.iter().map(name).collect(),
                    origin: node.origin,
                    start,
                    end,
                    uses: uses_of(n),
                    rect: rects[n],
                    placement: placements[n],
                    at,
                })
            }
        }
    }
    actions.sort_by(|a, b| (a.start.0, &a.name, &a.args).cmp(&(b.start.0, &b.name, &b.args)));
    Plan {
        horizon: p.net.horizon(),
        actions,
        fluents,
        placements: finals,
        departures,
        instances,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::program;
    use crate::spatial::layout::exact_rect;
    use crate::temporal::allen::Range;

    /// Whether two rectangles `[x1, x2, y1, y2]` share interior.
    fn intersect(a: &[i64; 4], b: &[i64; 4]) -> bool {
        a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3]
    }

    #[test]
    fn a_transit_placement_is_kept_off_the_final_places_where_there_is_room() {
        // A table 40 × 20 with a final place fixed in its middle: the most-centred spot for a
        // 10 × 10 object in passing would be on that place; kept off it, it lies beside it.
        let text = include_str!("../../../../examples/domains/side-table.spl");
        let program = program(&[("side-table.spl", text)]);
        let table = program.object("table1").expect("table1");
        let mut layout = Layout::bare(&program, table).unwrap();
        let size = Some((Range::exact(10), Range::exact(10)));
        let place = layout
            .add_inside(Some((Range::exact(16), Range::exact(20))))
            .unwrap();
        layout.pin(place, &exact_rect(12, 28, 0, 20)).unwrap();
        let mut plain = layout.clone();
        let r = layout.add_inside(size).unwrap();
        let rp = plain.add_inside(size).unwrap();
        let centred = place_most_centred(&mut plain, rp).unwrap();
        assert!(intersect(&centred, &[12, 28, 0, 20]), "{centred:?}");
        keep_off(&mut layout, r, &[place]);
        let kept = place_most_centred(&mut layout, r).unwrap();
        assert!(!intersect(&kept, &[12, 28, 0, 20]), "{kept:?}");
        assert!(kept[0] >= 0 && kept[1] <= 40, "inside the table: {kept:?}");
    }
}
