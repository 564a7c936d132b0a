//! The problem's own fluents, goals and `constraint` lines: every initial or observed fluent
//! of the plan is one the problem declares (its bounds, `at` and uses kept), every goal holds
//! in some fluent at the end, and every `constraint` line holds on the schedule.

use spatula_lang::model::{FluentDef, LabelConstraint, LabelRef};

use crate::allen::{self, Ends};
use crate::ctx::Ctx;
use crate::violation::Violation;

fn range_text(r: spatula_lang::allen::Range) -> String {
    let (lo, hi) = allen::ends(r);
    allen::bounds_text(lo, hi)
}

/// Pairs each initial or observed fluent of the plan with the problem fluent of its label and
/// atom, and checks that it keeps what the problem declares.
pub fn match_fluents(cx: &mut Ctx) {
    let program = cx.program;
    let mut taken = vec![false; program.fluents.len()];
    for (i, f) in cx.doc.fluents.iter().enumerate() {
        if f.origin != "initial" && f.origin != "observed" {
            continue;
        }
        let found = program.fluents.iter().enumerate().position(|(k, d)| {
            !taken[k] && d.label == f.label && cx.atoms[i].as_ref() == Some(&d.atom)
        });
        let Some(k) = found else {
            cx.out.push(Violation::NotInProblem {
                fluent: f.text(),
                label: f.label.clone(),
            });
            continue;
        };
        taken[k] = true;
        cx.problem[i] = Some(k);
        kept(cx, i, &program.fluents[k]);
    }
    for (k, d) in program.fluents.iter().enumerate() {
        if !taken[k] {
            cx.out.push(Violation::ProblemFluentMissing {
                line: cx.line(d.span),
                label: d.label.clone(),
            });
        }
    }
}

/// Whether `(start, end)` lies in a fluent's declared start and end bounds; the first that fails.
fn outside(d: &FluentDef, at: (i64, i64)) -> Option<(&'static str, i64)> {
    let inside = |v: i64, r: spatula_lang::allen::Range| {
        let (lo, hi) = allen::ends(r);
        allen::within(i128::from(v), lo, hi)
    };
    if !inside(at.0, d.start) {
        Some(("start", at.0))
    } else if !inside(at.1, d.end) {
        Some(("end", at.1))
    } else {
        None
    }
}

fn kept(cx: &mut Ctx, i: usize, d: &FluentDef) {
    let f = &cx.doc.fluents[i];
    let line = cx.line(d.span);
    if let Some((what, value)) = outside(d, f.at) {
        cx.out.push(Violation::ProblemFluentBounds {
            line: line.clone(),
            fluent: f.text(),
            what,
            value,
            bounds: format!("[{},{}]", range_text(d.start), range_text(d.end)),
        });
    }
    if let Some(at) = &d.at {
        let inside = f.placement.is_some_and(|p| {
            p.iter().zip(at).all(|(v, r)| {
                let (lo, hi) = allen::ends(*r);
                allen::within(i128::from(*v), lo, hi)
            })
        });
        if !inside {
            cx.out.push(Violation::ProblemFluentAt {
                line,
                fluent: f.text(),
            });
        }
    }
    for u in &d.uses {
        let key = cx.program.usage_key(u);
        let has = f.uses.iter().any(|(k, n)| *k == key && *n >= u.amount);
        if !has {
            cx.out.push(Violation::MissingUse {
                fluent: f.text(),
                resource: key,
                amount: u.amount,
            });
        }
    }
}

/// For each goal, the fluent of the plan that meets it (its atom, holding at the end, within
/// the goal's bounds), if any: the one printed with the goal's label first.
pub fn goal_fluents(cx: &Ctx) -> Vec<Option<usize>> {
    let h = cx.doc.horizon;
    cx.program
        .goals
        .iter()
        .map(|g| {
            let meets = |i: &usize| {
                let f = &cx.doc.fluents[*i];
                cx.atoms[*i].as_ref() == Some(&g.atom) && f.at.1 == h && outside(g, f.at).is_none()
            };
            let mut all = 0..cx.doc.fluents.len();
            all.clone()
                .filter(meets)
                .find(|&i| cx.doc.fluents[i].label == g.label)
                .or_else(|| all.find(meets))
        })
        .collect()
}

/// Every goal holds in some fluent at the end of the plan.
pub fn check_goals(cx: &mut Ctx) {
    let met = goal_fluents(cx);
    for (g, m) in cx.program.goals.iter().zip(met) {
        if m.is_none() {
            cx.out.push(Violation::GoalUnmet {
                line: cx.line(g.span),
                label: g.label.clone(),
                atom: cx.program.atom_text(&g.atom),
            });
        }
    }
}

/// Every `constraint` line holds between the fluents its labels stand for.
pub fn check_constraints(cx: &mut Ctx) {
    let goals = goal_fluents(cx);
    let fluent_of = |r: &LabelRef| match r {
        LabelRef::Fluent(k) => cx.problem.iter().position(|p| *p == Some(*k)),
        LabelRef::Goal(k) => goals[*k],
    };
    let label = |r: &LabelRef| match r {
        LabelRef::Fluent(k) => cx.program.fluents[*k].label.clone(),
        LabelRef::Goal(k) => cx.program.goals[*k].label.clone(),
    };
    let mut out = Vec::new();
    for c in &cx.program.constraints {
        match c {
            LabelConstraint::Relation(a, rel, b) => {
                let (Some(fa), Some(fb)) = (fluent_of(a), fluent_of(b)) else {
                    continue;
                };
                let v = Ends {
                    a: cx.doc.fluents[fa].at,
                    b: cx.doc.fluents[fb].at,
                };
                if let Some(detail) = allen::broken(rel, v) {
                    out.push(Violation::ConstraintBroken {
                        constraint: format!("constraint {} {rel} {}", label(a), label(b)),
                        detail: format!(
                            "with a = {}, b = {}: {detail}",
                            cx.doc.fluents[fa].text(),
                            cx.doc.fluents[fb].text()
                        ),
                    });
                }
            }
            LabelConstraint::Unary(kind, a, range) => {
                let Some(fa) = fluent_of(a) else {
                    continue;
                };
                let f = &cx.doc.fluents[fa];
                if !allen::unary_holds(*kind, f.at, *range) {
                    out.push(Violation::ConstraintBroken {
                        constraint: format!(
                            "constraint {} {} {}",
                            allen::unary_name(*kind),
                            label(a),
                            range_text(*range)
                        ),
                        detail: format!("{} is scheduled at [{}, {}]", f.text(), f.at.0, f.at.1),
                    });
                }
            }
        }
    }
    cx.out.extend(out);
}
