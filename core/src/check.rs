//! `spatula check`: propagate what the problem states, with no search and no planning.
//!
//! Time: one network with every fluent and goal of the problem and the `constraint` lines.
//! Space: on every bounded support, the observations and goals on it form one layout under the
//! general spatial knowledge; when the observations break it, the fewest objects whose
//! re-placement restores it are reported (most flexible first).

use crate::backtrack::Backtrack;
use crate::budget::{Budget, Limit};
use crate::model::{LabelConstraint, LabelRef, Program};
use crate::scene::{build_layout, scenes};
use crate::spatial::assign::keep;
use crate::spatial::layout::CornerBounds;
use crate::spatial::repair::{minimal_repairs, try_keep};
use crate::temporal::allen::Range;
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::TimePoint;
use crate::temporal::{post, post_unary};

/// Bounds of one fluent or goal of the problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluentBounds {
    /// Its label.
    pub label: String,
    /// Bounds of its start.
    pub start: (i64, i64),
    /// Bounds of its end.
    pub end: (i64, i64),
    /// For a spatial fluent on a bounded support: the bounds of the place its object takes.
    pub rect: Option<CornerBounds>,
}

/// The verdict on one support's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutVerdict {
    /// The support's name.
    pub support: String,
    /// Whether the observations and goals on it adhere to the knowledge as they are.
    pub consistent: bool,
    /// When not: each set of fewest objects whose re-placement restores it, most flexible
    /// first, with its rigidity. Empty when no re-placement can (or none is needed).
    pub repairs: Vec<(Vec<String>, f64)>,
    /// The labels of the observations that break it: those some fewest re-placement moves.
    pub breaking: Vec<String>,
    /// The instances of groups the support holds: (group, instance from 1, corner bounds), as
    /// the layout is or as the best repair leaves it.
    pub instances: Vec<(String, u32, CornerBounds)>,
}

/// What `spatula check` found.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// Temporally consistent and every layout adheres.
    pub consistent: bool,
    /// Why the temporal network is inconsistent, if it is.
    pub temporal_fault: Option<String>,
    /// Every fluent, then every goal, in declaration order.
    pub fluents: Vec<FluentBounds>,
    /// One verdict per bounded support with something on it.
    pub layouts: Vec<LayoutVerdict>,
}

/// Runs the check within `budget` (its time limit and cancellation: the size of the sparse
/// network `check` uses follows what is posted); the limit if it was reached first.
pub fn check(program: &Program, budget: &Budget) -> Result<CheckReport, Limit> {
    let all: Vec<(&crate::model::FluentDef, LabelRef)> = program
        .fluents
        .iter()
        .enumerate()
        .map(|(i, f)| (f, LabelRef::Fluent(i)))
        .chain(
            program
                .goals
                .iter()
                .enumerate()
                .map(|(i, g)| (g, LabelRef::Goal(i))),
        )
        .collect();
    // Only bounds are read here: the sparse network's memory and work follow what is posted.
    let mut stn = SparseStn::with_capacity(program.horizon, 2 * all.len() + 1);
    let points: Vec<(TimePoint, TimePoint)> = all
        .iter()
        .map(|_| (stn.add_point(), stn.add_point()))
        .collect();
    let index = |r: LabelRef| match r {
        LabelRef::Fluent(i) => i,
        LabelRef::Goal(i) => program.fluents.len() + i,
    };
    let mut temporal_fault = None;
    let mut fault = |what: String| {
        if temporal_fault.is_none() {
            temporal_fault = Some(what);
        }
    };
    for ((f, _), &(s, e)) in all.iter().zip(&points) {
        let ok = stn.constrain(s, e, Range::at_least(0)).is_ok()
            && stn.bound(s, f.start).is_ok()
            && stn.bound(e, f.end).is_ok();
        if !ok {
            fault(format!("the bounds of `{}` cannot hold", f.label));
        }
    }
    for c in &program.constraints {
        let ok = match c {
            LabelConstraint::Relation(a, rel, b) => {
                post(&mut stn, rel, points[index(*a)], points[index(*b)]).is_ok()
            }
            LabelConstraint::Unary(kind, a, range) => {
                let (s, e) = points[index(*a)];
                post_unary(&mut stn, *kind, s, e, *range).is_ok()
            }
        };
        if !ok {
            let (a, b) = match c {
                LabelConstraint::Relation(a, _, b) => (*a, Some(*b)),
                LabelConstraint::Unary(_, a, _) => (*a, None),
            };
            let name = |r: LabelRef| all[index(r)].0.label.clone();
            fault(match b {
                Some(b) => format!(
                    "the constraint between `{}` and `{}` cannot hold",
                    name(a),
                    name(b)
                ),
                None => format!("the constraint on `{}` cannot hold", name(a)),
            });
        }
    }
    let mut fluents: Vec<FluentBounds> = all
        .iter()
        .zip(&points)
        .map(|((f, _), &(s, e))| FluentBounds {
            label: f.label.clone(),
            start: stn.bounds(s),
            end: stn.bounds(e),
            rect: None,
        })
        .collect();

    let mut layouts = Vec::new();
    for scene in scenes(program) {
        if let Some(limit) = budget.out_of_time() {
            return Err(limit);
        }
        let support = program.objects[scene.support.ix()].name.clone();
        let Ok((mut layout, sightings)) = build_layout(program, &scene) else {
            layouts.push(LayoutVerdict {
                support,
                consistent: false,
                repairs: Vec::new(),
                breaking: Vec::new(),
                instances: Vec::new(),
            });
            continue;
        };
        let consistent = try_keep(&mut layout, &sightings, &[], budget).is_some();
        let repairs = if consistent {
            Vec::new()
        } else {
            minimal_repairs(&mut layout, &sightings, budget)?.unwrap_or_default()
        };
        // Report the places of the layout as it is, or as the best repair leaves it.
        let moved: Vec<usize> = repairs.first().map(|r| r.moved.clone()).unwrap_or_default();
        let cp = layout.save_state();
        let kept: Vec<usize> = (0..sightings.len())
            .filter(|i| !moved.contains(i))
            .collect();
        let mut instances = Vec::new();
        if let Some(places) = keep(&mut layout, &sightings, &kept, budget) {
            for h in &program.objects[scene.support.ix()].holds {
                let group = &program.concepts[h.group.ix()].name;
                for (k, &place) in layout.places_of(h.group).iter().enumerate() {
                    instances.push((group.clone(), k as u32 + 1, layout.bounds(place)));
                }
            }
            for (k, &(fi, _)) in scene.observed.iter().enumerate() {
                let r = if moved.contains(&k) {
                    sightings[k].rect
                } else {
                    places[k]
                };
                fluents[fi].rect = Some(layout.bounds(r));
            }
            // A goal's place where its concept has one; an instance's is chosen by the plan.
            for &(gi, obj) in &scene.goals {
                if let [place] = layout.places_of(program.objects[obj.ix()].concept) {
                    fluents[program.fluents.len() + gi].rect = Some(layout.bounds(*place));
                }
            }
        }
        layout.restore(cp);
        let mut breaking: Vec<usize> = repairs
            .iter()
            .flat_map(|r| r.moved.iter().copied())
            .collect();
        breaking.sort_unstable();
        breaking.dedup();
        layouts.push(LayoutVerdict {
            support,
            consistent,
            instances,
            breaking: breaking
                .iter()
                .map(|&k| program.fluents[scene.observed[k].0].label.clone())
                .collect(),
            repairs: repairs
                .iter()
                .map(|r| {
                    let names = r
                        .moved
                        .iter()
                        .map(|&i| program.objects[sightings[i].object.ix()].name.clone())
                        .collect();
                    (names, r.rigidity)
                })
                .collect(),
        });
    }
    Ok(CheckReport {
        consistent: temporal_fault.is_none() && layouts.iter().all(|l| l.consistent),
        temporal_fault,
        fluents,
        layouts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};

    #[test]
    fn experiment_1_breaks_the_layout_and_names_fork_and_knife() {
        let p = read(&[
            Source::new("g5.spl", include_str!("../../examples/domains/g5.spl")),
            Source::new(
                "r.spl",
                include_str!("../../examples/domains/layout-right.spl"),
            ),
            Source::new("e.spl", include_str!("../../examples/domains/exp1.spl")),
        ])
        .unwrap();
        let past = Budget {
            deadline: Some(std::time::Instant::now()),
            ..Budget::default()
        };
        assert_eq!(check(&p, &past).err(), Some(Limit::Time));
        let r = check(&p, &Budget::default()).unwrap();
        assert!(!r.consistent);
        assert!(r.temporal_fault.is_none());
        assert_eq!(r.layouts.len(), 1);
        assert_eq!(r.layouts[0].repairs[0].0, ["fork1", "knife1"]);
        let cup = r.fluents.iter().find(|f| f.label == "cup").unwrap();
        let rect = cup.rect.expect("the cup's place, in the repaired layout");
        assert!(
            rect[0].0 >= 19 && rect[1].1 <= 39,
            "between fork and knife places: {rect:?}"
        );
    }

    #[test]
    fn an_impossible_constraint_is_a_temporal_fault_naming_its_labels() {
        let text = "concept c\nobject a : c\nfluent f: p(a) [[0,0],[5,5]]\nfluent g: p(a) [[0,0],[5,5]]\nconstraint f before g\n";
        let p = read(&[Source::new("t.spl", text)]).unwrap();
        let r = check(&p, &Budget::default()).unwrap();
        assert!(!r.consistent);
        let fault = r.temporal_fault.unwrap();
        assert!(fault.contains("`f`") && fault.contains("`g`"), "{fault}");
    }
}
