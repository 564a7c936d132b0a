//! The plan as the JSON of the CLI spec (`cli.md`): `status`, `actions`, `fluents`,
//! `schedule`, `placements`, `stats`. Ids are `a1..` for actions in plan order and `f1..` for
//! fluents in network order.

use serde_json::{json, Map, Value};

use super::extract::Plan;
use super::{Outcome, Report};
use crate::spatial::layout::CornerBounds;

/// `{"x1": [lo, hi], ...}`.
pub fn corner_bounds(r: &CornerBounds) -> Value {
    json!({"x1": [r[0].0, r[0].1], "x2": [r[1].0, r[1].1], "y1": [r[2].0, r[2].1], "y2": [r[3].0, r[3].1]})
}

fn rect(r: &[i64; 4]) -> Value {
    json!({"x1": r[0], "x2": r[1], "y1": r[2], "y2": r[3]})
}

fn uses(u: &[(String, i64)]) -> Value {
    let mut m = Map::new();
    for (k, v) in u {
        m.insert(k.clone(), json!(v));
    }
    Value::Object(m)
}

/// The ids the JSON gives each action and fluent, in the plan's order.
pub fn ids(plan: &Plan) -> (Vec<String>, Vec<String>) {
    (
        (1..=plan.actions.len()).map(|i| format!("a{i}")).collect(),
        (1..=plan.fluents.len()).map(|i| format!("f{i}")).collect(),
    )
}

/// The whole report as JSON.
pub fn report(r: &Report) -> Value {
    let d = &r.stats.settled;
    let stats = json!({"search_nodes": r.stats.nodes, "backtracks": r.stats.backtracks, "micros": r.stats.micros,
                       "settled": {"adherence": d.adherence, "spatial": d.spatial, "causal": d.causal,
                                   "resource": d.resource, "implied": d.implied},
                       "nogoods": {"learnt": r.stats.nogoods, "cut": r.stats.cut}});
    match &r.outcome {
        Outcome::Plan(plan) => plan_json(plan, stats),
        Outcome::Infeasible { reason } => {
            json!({"status": "infeasible", "reason": reason, "stats": stats})
        }
        Outcome::Stopped(limit, progress) => json!({
            "status": "timeout", "reason": limit.to_string(), "stats": stats,
            "progress": {"depth": progress.depth, "open": progress.open},
        }),
    }
}

fn plan_json(plan: &Plan, stats: Value) -> Value {
    let (aids, fids) = ids(plan);
    let mut schedule = Map::new();
    let actions: Vec<Value> = plan
        .actions
        .iter()
        .zip(&aids)
        .map(|(a, id)| {
            schedule.insert(id.clone(), json!({"start": a.at.0, "end": a.at.1}));
            json!({"id": id, "name": a.name, "args": a.args, "start": [a.start.0, a.start.1],
                   "end": [a.end.0, a.end.1], "uses": uses(&a.uses)})
        })
        .collect();
    let fluents: Vec<Value> = plan
        .fluents
        .iter()
        .zip(&fids)
        .map(|(f, id)| {
            schedule.insert(id.clone(), json!({"start": f.at.0, "end": f.at.1}));
            let mut v = json!({"id": id, "label": f.label, "predicate": f.predicate, "args": f.args,
                               "origin": f.origin.name(), "start": [f.start.0, f.start.1],
                               "end": [f.end.0, f.end.1], "uses": uses(&f.uses)});
            if let Some(r) = &f.rect {
                v["rect"] = corner_bounds(r);
            }
            if let Some(p) = &f.placement {
                v["placement"] = rect(p);
            }
            v
        })
        .collect();
    let placements: Vec<Value> = plan
        .placements
        .iter()
        .map(|p| {
            let mut v = json!({"object": p.object, "support": p.support, "x1": p.rect[0],
                               "x2": p.rect[1], "y1": p.rect[2], "y2": p.rect[3],
                               "moved": p.moved});
            if let Some((group, instance)) = &p.group {
                v["group"] = json!(group);
                v["instance"] = json!(instance);
            }
            v
        })
        // An object taken off its table for good: moved, and on no bounded support.
        .chain(
            plan.departures
                .iter()
                .map(|d| json!({"object": d.object, "support": d.to, "moved": true})),
        )
        .collect();
    let mut out = json!({"status": "plan", "horizon": plan.horizon, "actions": actions,
                         "fluents": fluents, "schedule": schedule, "placements": placements,
                         "stats": stats});
    // Only where a support holds a group: the output of programs without is as it was.
    if !plan.instances.is_empty() {
        let instances: Vec<Value> = plan
            .instances
            .iter()
            .map(|i| {
                json!({"support": i.support, "group": i.group, "instance": i.instance,
                       "x1": i.rect[0], "x2": i.rect[1], "y1": i.rect[2], "y2": i.rect[3]})
            })
            .collect();
        out["instances"] = json!(instances);
    }
    out
}
