//! The plan as the JSON of the CLI spec (`cli.md`): `status`, `actions`, `fluents`,
//! `schedule`, `placements`, `stats`. Ids are `a1..` for actions in plan order and `f1..` for
//! fluents in network order.
//!
//! The report is written straight from borrowed views of the plan ([`ReportJson`]), not
//! built as a tree of values first. Every object's keys come out sorted, as a map of them
//! would give them: the fields of each view are declared in that order.

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use serde_json::{json, Value};

use crate::plan::output::extract::{Departure, Instance, Placement, Plan, PlanAction, PlanFluent};
use crate::plan::report::{Outcome, Report};
use crate::spatial::layout::CornerBounds;

/// `{"x1": [lo, hi], ...}`.
pub fn corner_bounds(r: &CornerBounds) -> Value {
    serde_json::to_value(Bounds(r)).unwrap_or_default()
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
    // (Nothing in a report fails to serialize: its maps' keys are strings.)
    serde_json::to_value(ReportJson(r)).unwrap_or_default()
}

/// The report, serialized as [`report`] gives it (`serde_json::to_string` writes it without
/// building a [`Value`]).
pub struct ReportJson<'a>(pub &'a Report);

impl Serialize for ReportJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let r = self.0;
        let stats = StatsJson(r);
        match &r.outcome {
            Outcome::Plan(plan) => PlanJson { plan, stats }.serialize(s),
            Outcome::Infeasible { reason } => {
                let mut m = s.serialize_map(Some(3))?;
                m.serialize_entry("reason", reason)?;
                m.serialize_entry("stats", &stats)?;
                m.serialize_entry("status", "infeasible")?;
                m.end()
            }
            Outcome::Stopped(limit, progress) => {
                let mut m = s.serialize_map(Some(4))?;
                m.serialize_entry(
                    "progress",
                    &json!({"depth": progress.depth, "open": progress.open}),
                )?;
                m.serialize_entry("reason", &limit.to_string())?;
                m.serialize_entry("stats", &stats)?;
                m.serialize_entry("status", "timeout")?;
                m.end()
            }
        }
    }
}

struct StatsJson<'a>(&'a Report);

impl Serialize for StatsJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (r, d) = (&self.0.stats, &self.0.stats.settled);
        let mut m = s.serialize_map(Some(5))?;
        m.serialize_entry("backtracks", &r.backtracks)?;
        m.serialize_entry("micros", &r.micros)?;
        m.serialize_entry("nogoods", &json!({"cut": r.cut, "learnt": r.nogoods}))?;
        m.serialize_entry("search_nodes", &r.nodes)?;
        m.serialize_entry(
            "settled",
            &json!({"adherence": d.adherence, "causal": d.causal, "implied": d.implied,
                    "resource": d.resource, "spatial": d.spatial}),
        )?;
        m.end()
    }
}

struct PlanJson<'a> {
    plan: &'a Plan,
    stats: StatsJson<'a>,
}

impl Serialize for PlanJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let plan = self.plan;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("actions", &Each(&plan.actions, ActionJson))?;
        m.serialize_entry("fluents", &Each(&plan.fluents, FluentJson))?;
        m.serialize_entry("horizon", &plan.horizon)?;
        // Only where a support holds a group: the output of programs without is as it was.
        if !plan.instances.is_empty() {
            m.serialize_entry("instances", &Each(&plan.instances, |_, i| InstanceJson(i)))?;
        }
        m.serialize_entry("placements", &Placements(plan))?;
        m.serialize_entry("schedule", &Schedule(plan))?;
        m.serialize_entry("stats", &self.stats)?;
        m.serialize_entry("status", "plan")?;
        m.end()
    }
}

/// A sequence of `items`, each serialized as `view(index, item)` shows it.
struct Each<'a, T, F>(&'a [T], F);

impl<'a, T, V: Serialize, F: Fn(usize, &'a T) -> V> Serialize for Each<'a, T, F> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().enumerate().map(|(k, x)| (self.1)(k, x)))
    }
}

/// An id: `a` or `f` and a number from 1.
struct Id(char, usize);

impl Serialize for Id {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&format_args!("{}{}", self.0, self.1 + 1))
    }
}

/// What each resource instance is used for, by name: sorted, as a map gives them.
struct Uses<'a>(&'a [(String, i64)]);

impl Serialize for Uses<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut sorted: Vec<&(String, i64)> = self.0.iter().collect();
        sorted.sort_by(|x, y| x.0.cmp(&y.0));
        // A name used twice keeps its last amount, as inserting into a map would.
        sorted.dedup_by(|later, earlier| {
            let same = later.0 == earlier.0;
            if same {
                *earlier = *later;
            }
            same
        });
        s.collect_map(sorted.iter().map(|(k, v)| (k, v)))
    }
}

struct Rect<'a>(&'a [i64; 4]);

impl Serialize for Rect<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let r = self.0;
        s.collect_map([("x1", r[0]), ("x2", r[1]), ("y1", r[2]), ("y2", r[3])])
    }
}

struct Bounds<'a>(&'a CornerBounds);

impl Serialize for Bounds<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let r = self.0;
        let pair = |k: usize| [r[k].0, r[k].1];
        s.collect_map([
            ("x1", pair(0)),
            ("x2", pair(1)),
            ("y1", pair(2)),
            ("y2", pair(3)),
        ])
    }
}

struct ActionJson<'a>(usize, &'a PlanAction);

impl Serialize for ActionJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let a = self.1;
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry("args", &a.args)?;
        m.serialize_entry("end", &[a.end.0, a.end.1])?;
        m.serialize_entry("id", &Id('a', self.0))?;
        m.serialize_entry("name", &a.name)?;
        m.serialize_entry("start", &[a.start.0, a.start.1])?;
        m.serialize_entry("uses", &Uses(&a.uses))?;
        m.end()
    }
}

struct FluentJson<'a>(usize, &'a PlanFluent);

impl Serialize for FluentJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let f = self.1;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("args", &f.args)?;
        m.serialize_entry("end", &[f.end.0, f.end.1])?;
        m.serialize_entry("id", &Id('f', self.0))?;
        m.serialize_entry("label", &f.label)?;
        m.serialize_entry("origin", f.origin.name())?;
        if let Some(p) = &f.placement {
            m.serialize_entry("placement", &Rect(p))?;
        }
        m.serialize_entry("predicate", &f.predicate)?;
        if let Some(r) = &f.rect {
            m.serialize_entry("rect", &Bounds(r))?;
        }
        m.serialize_entry("start", &[f.start.0, f.start.1])?;
        m.serialize_entry("uses", &Uses(&f.uses))?;
        m.end()
    }
}

struct InstanceJson<'a>(&'a Instance);

impl Serialize for InstanceJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let i = self.0;
        let mut m = s.serialize_map(Some(7))?;
        m.serialize_entry("group", &i.group)?;
        m.serialize_entry("instance", &i.instance)?;
        m.serialize_entry("support", &i.support)?;
        for (k, v) in ["x1", "x2", "y1", "y2"].iter().zip(i.rect) {
            m.serialize_entry(k, &v)?;
        }
        m.end()
    }
}

/// The placements, then each object taken off its table for good: moved, and on no bounded
/// support.
struct Placements<'a>(&'a Plan);

impl Serialize for Placements<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let placed = self.0.placements.iter().map(PlacementJson::Placed);
        let gone = self.0.departures.iter().map(PlacementJson::Gone);
        s.collect_seq(placed.chain(gone))
    }
}

enum PlacementJson<'a> {
    Placed(&'a Placement),
    Gone(&'a Departure),
}

impl Serialize for PlacementJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        match self {
            PlacementJson::Placed(p) => {
                if let Some((group, instance)) = &p.group {
                    m.serialize_entry("group", group)?;
                    m.serialize_entry("instance", instance)?;
                }
                m.serialize_entry("moved", &p.moved)?;
                m.serialize_entry("object", &p.object)?;
                m.serialize_entry("support", &p.support)?;
                for (k, v) in ["x1", "x2", "y1", "y2"].iter().zip(p.rect) {
                    m.serialize_entry(k, &v)?;
                }
            }
            PlacementJson::Gone(d) => {
                m.serialize_entry("moved", &true)?;
                m.serialize_entry("object", &d.object)?;
                m.serialize_entry("support", &d.to)?;
            }
        }
        m.end()
    }
}

/// `{"a1": {"end": .., "start": ..}, ...}` for every action and fluent, the ids sorted as
/// strings (`a10` before `a2`), as a map gives them.
struct Schedule<'a>(&'a Plan);

impl Serialize for Schedule<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let plan = self.0;
        let mut entries: Vec<(String, (i64, i64))> = plan
            .actions
            .iter()
            .enumerate()
            .map(|(k, a)| (format!("a{}", k + 1), a.at))
            .chain(
                plan.fluents
                    .iter()
                    .enumerate()
                    .map(|(k, f)| (format!("f{}", k + 1), f.at)),
            )
            .collect();
        entries.sort_unstable_by(|x, y| x.0.cmp(&y.0));
        s.collect_map(entries.iter().map(|(id, at)| (id, Span(*at))))
    }
}

/// `{"end": .., "start": ..}`.
struct Span((i64, i64));

impl Serialize for Span {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map([("end", self.0 .1), ("start", self.0 .0)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::{exp1, exp5, program};
    use crate::plan::{plan, Options};

    /// The report written as it is serialized is the report as a tree of values, printed
    /// with its keys sorted.
    fn written_as_valued(r: &Report) {
        let text = serde_json::to_string(&ReportJson(r)).unwrap_or_default();
        assert_eq!(text, report(r).to_string());
    }

    #[test]
    fn a_report_is_written_with_its_keys_sorted_whatever_its_outcome() {
        for program in [exp1(), exp5()] {
            let r = plan(&program, &Options::default());
            assert!(matches!(r.outcome, Outcome::Plan(_)));
            written_as_valued(&r);
        }
        // Two holdings of one arm at the same time: no plan.
        let text = "resource arm = 1\nconcept thing\nobject a : thing\nobject b : thing\n\
                    fluent h0: holding(a) [[0,0],[10,10]] uses arm 1\n\
                    fluent h1: holding(b) [[0,0],[10,10]] uses arm 1\n";
        let r = plan(&program(&[("p.spl", text)]), &Options::default());
        assert!(matches!(r.outcome, Outcome::Infeasible { .. }));
        written_as_valued(&r);
        let v = report(&r);
        let keys: Vec<&String> = v.as_object().into_iter().flat_map(|m| m.keys()).collect();
        assert_eq!(keys, ["reason", "stats", "status"]);
    }
}
