//! Picture 1's facts: what stands on each bounded support before and after the plan, gathered
//! from the plan (observations, final placements, regions, transits, group instances).

use spatula_core::model::{ObjectId, Program};
use spatula_core::plan::net::network::Origin;
use spatula_core::plan::output::extract::PlanFluent;
use spatula_core::plan::Plan;
use spatula_core::temporal::allen::{INF, NEG_INF};

/// A rectangle `[x1, x2, y1, y2]` of some object.
pub(super) struct Item {
    /// The object's name.
    pub(super) object: String,
    /// `[x1, x2, y1, y2]`.
    pub(super) rect: [i64; 4],
}

/// What is drawn of one bounded support.
pub(super) struct Table {
    /// The support's name.
    pub(super) name: String,
    /// `[x1, x2, y1, y2]` of the support.
    pub(super) bounds: [i64; 4],
    /// Observations on it.
    pub(super) before: Vec<Item>,
    /// Final placements on it, and whether the plan moved each.
    pub(super) after: Vec<(Item, bool)>,
    /// Regions of goals and re-placements: `[x1.lo, x2.hi, y1.lo, y2.hi]`.
    pub(super) regions: Vec<Item>,
    /// For objects that leave it: where they end up (another support), if anywhere.
    pub(super) leaves_to: Vec<(String, Option<String>)>,
    /// For moved objects that arrive from elsewhere: where they were seen, if anywhere.
    pub(super) comes_from: Vec<(String, Option<String>)>,
    /// Transit placements on it (objects put down to be picked up again), with their
    /// scheduled time span.
    pub(super) transits: Vec<(Item, (i64, i64))>,
    /// Instances of groups on it at the end: `(group #k, rectangle)`.
    pub(super) instances: Vec<(String, [i64; 4])>,
}

impl Table {
    /// The support's extent in x, at least 1.
    pub(super) fn width(&self) -> f64 {
        (self.bounds[1] - self.bounds[0]).max(1) as f64
    }
    /// The support's extent in y, at least 1.
    pub(super) fn height(&self) -> f64 {
        (self.bounds[3] - self.bounds[2]).max(1) as f64
    }
}

/// Whether `f` is `on(_, support)`.
fn is_on(program: &Program, f: &PlanFluent, support: Option<&str>) -> bool {
    let on = program.on.map(|p| program.predicates[p.ix()].name.as_str());
    on == Some(f.predicate.as_str()) && f.args.len() == 2 && support.is_none_or(|s| f.args[1] == s)
}

/// The bounded supports with objects, in program order.
pub(super) fn tables(program: &Program, plan: &Plan) -> Vec<Table> {
    let mut out = Vec::new();
    for (i, o) in program.objects.iter().enumerate() {
        if !program.is_bounded_support(ObjectId(i as u32)) {
            continue;
        }
        let here = Some(o.name.as_str());
        let before: Vec<Item> = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Observed && is_on(program, f, here))
            .filter_map(|f| {
                f.placement.map(|rect| Item {
                    object: f.args[0].clone(),
                    rect,
                })
            })
            .collect();
        let after: Vec<(Item, bool)> = plan
            .placements
            .iter()
            .filter(|p| p.support == o.name)
            .map(|p| {
                let item = Item {
                    object: p.object.clone(),
                    rect: p.rect,
                };
                (item, p.moved)
            })
            .collect();
        let transits: Vec<(Item, (i64, i64))> = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Transit && is_on(program, f, here))
            .filter_map(|f| {
                let item = Item {
                    object: f.args[0].clone(),
                    rect: f.placement?,
                };
                Some((item, f.at))
            })
            .collect();
        if before.is_empty() && after.is_empty() && transits.is_empty() {
            continue;
        }
        let regions = plan
            .fluents
            .iter()
            .filter(|f| matches!(f.origin, Origin::Goal | Origin::Replacement))
            .filter(|f| is_on(program, f, here))
            .filter_map(|f| {
                f.rect.map(|b| Item {
                    object: f.args[0].clone(),
                    rect: [b[0].0, b[1].1, b[2].0, b[3].1],
                })
            })
            .collect();
        let finite = |v: i64| v != INF && v != NEG_INF;
        let bounds = match &o.at {
            Some(at) if at.iter().all(|r| finite(r.lo) && finite(r.hi)) => {
                [at[0].lo, at[1].hi, at[2].lo, at[3].hi]
            }
            _ => {
                // No geometry given: the extent of what stands on it, with a margin.
                let rects = before
                    .iter()
                    .chain(after.iter().map(|(it, _)| it))
                    .chain(transits.iter().map(|(it, _)| it));
                let mut b = [i64::MAX, i64::MIN, i64::MAX, i64::MIN];
                for it in rects {
                    b[0] = b[0].min(it.rect[0]);
                    b[1] = b[1].max(it.rect[1]);
                    b[2] = b[2].min(it.rect[2]);
                    b[3] = b[3].max(it.rect[3]);
                }
                [b[0] - 5, b[1] + 5, b[2] - 5, b[3] + 5]
            }
        };
        let leaves_to = before
            .iter()
            .filter(|b| !after.iter().any(|(a, _)| a.object == b.object))
            .map(|b| {
                let to = plan
                    .placements
                    .iter()
                    .find(|p| p.object == b.object)
                    .map(|p| p.support.clone());
                (b.object.clone(), to)
            })
            .collect();
        let comes_from = after
            .iter()
            .filter(|(a, moved)| *moved && !before.iter().any(|b| b.object == a.object))
            .map(|(a, _)| {
                let from = plan
                    .fluents
                    .iter()
                    .filter(|f| matches!(f.origin, Origin::Observed | Origin::Initial))
                    .find(|f| is_on(program, f, None) && f.args[0] == a.object)
                    .map(|f| f.args[1].clone());
                (a.object.clone(), from)
            })
            .collect();
        let instances = plan
            .instances
            .iter()
            .filter(|i| i.support == o.name)
            .map(|i| (format!("{} #{}", i.group, i.instance), i.rect))
            .collect();
        out.push(Table {
            name: o.name.clone(),
            bounds,
            before,
            after,
            regions,
            leaves_to,
            comes_from,
            transits,
            instances,
        });
    }
    out
}
