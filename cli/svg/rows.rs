//! Picture 2's facts: the timeline's rows, with the bar of every action and fluent on them.

use spatula_core::model::Program;
use spatula_core::plan::net::network::Origin;
use spatula_core::plan::output::extract::PlanFluent;
use spatula_core::plan::Plan;

use super::bars::Bar;
use super::colours::{darker, Colours, INK, NEUTRAL};

/// One row of the timeline.
pub(super) struct Row {
    /// The row's name, in the left column.
    pub(super) name: String,
    /// The object's colour, for an object's row.
    pub(super) swatch: Option<&'static str>,
    /// Its bars, in no particular order.
    pub(super) bars: Vec<Bar>,
    /// Height of one lane's bars: tall for actions, low for fluents.
    pub(super) bar_h: f64,
}

impl Row {
    /// Whether it is a row of actions (tall bars, labels on up to three lines), not of fluents.
    pub(super) fn of_actions(&self) -> bool {
        self.bar_h >= 28.0
    }
}

/// `name(arg, arg, ...)`, as the plan writes an action or a fluent.
fn call(name: &str, args: &[String]) -> String {
    format!("{}({})", name, args.join(", "))
}

/// The rows: resource instances that are not per-object, actions using none, then objects.
pub(super) fn timeline_rows(
    program: &Program,
    plan: &Plan,
    colours: &Colours,
    cap: i64,
) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    // Resource instances from what the actions use, in declaration order, then by name.
    let per_object = |key: &str| match key.split_once('(') {
        Some((_, args)) => args
            .trim_end_matches(')')
            .split(',')
            .any(|a| colours.of(a.trim()).is_some()),
        None => false,
    };
    let mut keys: Vec<(usize, String)> = Vec::new();
    for a in &plan.actions {
        for (k, _) in &a.uses {
            if per_object(k) || keys.iter().any(|(_, m)| m == k) {
                continue;
            }
            let base = k.split('(').next().unwrap_or(k);
            let ix = program
                .resources
                .iter()
                .position(|r| r.name == base)
                .unwrap_or(usize::MAX);
            keys.push((ix, k.clone()));
        }
    }
    keys.sort();
    let action_bar = |a: &spatula_core::plan::output::extract::PlanAction| {
        let fill = a.args.iter().find_map(|x| colours.of(x)).unwrap_or(NEUTRAL);
        let label = call(&a.name, &a.args);
        Bar {
            start: a.at.0,
            end: a.at.1,
            open: false,
            stacks: {
                let mut one_per_arg = vec![a.name.clone()];
                one_per_arg.extend(a.args.iter().cloned());
                vec![
                    vec![a.name.clone(), a.args.join(", ")],
                    vec![label.clone()],
                    one_per_arg,
                ]
            },
            title: format!(
                "{label}: {} → {} (start in [{}, {}], end in [{}, {}])",
                a.at.0, a.at.1, a.start.0, a.start.1, a.end.0, a.end.1
            ),
            label,
            fill,
            opacity: 0.85,
            stroke: darker(fill, 0.55),
            class: "action",
        }
    };
    for (ix, key) in &keys {
        let capacity = program.resources.get(*ix).map_or(1, |r| r.capacity);
        let name = if capacity > 1 {
            format!("{key} (×{capacity})")
        } else {
            key.clone()
        };
        let bars = plan
            .actions
            .iter()
            .filter(|a| a.uses.iter().any(|(k, _)| k == key))
            .map(action_bar)
            .collect();
        rows.push(Row {
            name,
            swatch: None,
            bars,
            bar_h: 34.0,
        });
    }
    let unused: Vec<Bar> = plan
        .actions
        .iter()
        .filter(|a| !a.uses.iter().any(|(k, _)| keys.iter().any(|(_, m)| m == k)))
        .map(action_bar)
        .collect();
    if !unused.is_empty() {
        rows.push(Row {
            name: "other actions".to_string(),
            swatch: None,
            bars: unused,
            bar_h: 34.0,
        });
    }
    // Fluents: per object, then those about supports only (the robot's place, ...).
    let fluent_bar = |f: &PlanFluent, about: Option<&str>| {
        let others: Vec<&str> = f
            .args
            .iter()
            .map(String::as_str)
            .filter(|a| Some(*a) != about)
            .collect();
        let label = match (about, others.is_empty()) {
            (Some(_), true) => f.predicate.clone(),
            (Some(_), false) => format!("{} {}", f.predicate, others.join(", ")),
            (None, _) => call(&f.predicate, &f.args),
        };
        let fill = about.and_then(|o| colours.of(o)).unwrap_or(NEUTRAL);
        let (opacity, stroke) = match f.origin {
            Origin::Goal | Origin::Replacement => (0.75, INK.to_string()),
            Origin::Observed | Origin::Initial => (0.35, darker(fill, 0.6)),
            _ => (0.55, darker(fill, 0.6)),
        };
        let until = if f.at.1 >= plan.horizon {
            format!("the horizon ({})", f.at.1)
        } else {
            f.at.1.to_string()
        };
        Bar {
            start: f.at.0,
            end: f.at.1,
            open: f.at.1 > cap,
            title: format!(
                "{} [{}, {}]: {} → {until}",
                call(&f.predicate, &f.args),
                f.label,
                f.origin.name(),
                f.at.0
            ),
            stacks: vec![vec![label.clone()]],
            label,
            fill,
            opacity,
            stroke,
            class: "fluent",
        }
    };
    for (name, c) in &colours.by_name {
        let bars: Vec<Bar> = plan
            .fluents
            .iter()
            .filter(|f| f.args.iter().any(|a| a == name))
            .map(|f| fluent_bar(f, Some(name)))
            .collect();
        if !bars.is_empty() {
            rows.push(Row {
                name: name.clone(),
                swatch: Some(c),
                bars,
                bar_h: 17.0,
            });
        }
    }
    let rest: Vec<Bar> = plan
        .fluents
        .iter()
        .filter(|f| !f.args.iter().any(|a| colours.of(a).is_some()))
        .map(|f| fluent_bar(f, None))
        .collect();
    if !rest.is_empty() {
        rows.push(Row {
            name: "other fluents".to_string(),
            swatch: None,
            bars: rest,
            bar_h: 17.0,
        });
    }
    rows
}
