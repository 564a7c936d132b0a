//! The end of the plan: on every bounded support, the spatial fluents that hold at the horizon
//! are the final layout. Their `placements` entries match them, `moved` flags tell whether the
//! plan put the object there, objects seen there and not taken away by a goal are still there,
//! `fixed` objects never move, and the final layout satisfies the general spatial knowledge
//! (sizes, `spatial` rules with room for the places of absent concepts, `at`).

use spatula_lang::model::{ConceptKind, ObjectId};

use crate::allen::{self, Ends};
use crate::ctx::Ctx;
use crate::layout::Layout;
use crate::space::intersect;
use crate::violation::Violation;

/// What ends on one bounded support.
#[derive(Clone, Debug)]
pub struct Final {
    /// The support.
    pub support: ObjectId,
    /// Each object there at the end, its fluent and its placement.
    pub objects: Vec<(ObjectId, usize, [i64; 4])>,
}

impl Final {
    /// Whether the plan moved `o` there (its final fluent is not its observation).
    pub fn moved(&self, cx: &Ctx, o: ObjectId) -> bool {
        self.objects
            .iter()
            .any(|&(x, f, _)| x == o && cx.problem[f].is_none())
    }
}

/// The observations of the problem on bounded supports: (program fluent, object, support).
pub fn observations(cx: &Ctx) -> Vec<(usize, ObjectId, ObjectId)> {
    cx.program
        .fluents
        .iter()
        .enumerate()
        .filter(|(_, d)| d.at.is_some())
        .filter_map(|(k, d)| {
            let (o, s) = cx.program.spatial_args(&d.atom)?;
            cx.program.is_bounded_support(s).then_some((k, o, s))
        })
        .collect()
}

/// Whether a goal of the program takes `o` away from `s`: it names `o` and is not `on(o, s)`.
pub fn goal_elsewhere(cx: &Ctx, o: ObjectId, s: ObjectId) -> bool {
    cx.program
        .goals
        .iter()
        .any(|g| g.atom.args.contains(&o) && cx.program.spatial_args(&g.atom) != Some((o, s)))
}

/// The bounded supports the plan must answer for: those with an observation, a goal or a final
/// object, in object order. A support that only transit placements used (an object put down
/// and picked up again) ends as it was found: the plan does not answer for its layout.
fn supports(cx: &Ctx) -> Vec<ObjectId> {
    let h = cx.doc.horizon;
    let mut out: Vec<ObjectId> = observations(cx).iter().map(|x| x.2).collect();
    out.extend(cx.program.goals.iter().filter_map(|g| {
        let (_, s) = cx.program.spatial_args(&g.atom)?;
        cx.program.is_bounded_support(s).then_some(s)
    }));
    out.extend(
        (0..cx.doc.fluents.len())
            .filter(|&i| cx.doc.fluents[i].at.1 == h)
            .filter_map(|i| cx.on_bounded(i).map(|x| x.1)),
    );
    out.sort();
    out.dedup();
    out
}

/// Checks the end of the plan; returns what ends on each bounded support.
pub fn check(cx: &mut Ctx) -> Vec<Final> {
    let h = cx.doc.horizon;
    let mut finals = Vec::new();
    for s in supports(cx) {
        let objects: Vec<(ObjectId, usize, [i64; 4])> = (0..cx.doc.fluents.len())
            .filter(|&i| cx.doc.fluents[i].at.1 == h)
            .filter_map(|i| {
                let (o, sup) = cx.on_bounded(i)?;
                let p = cx.doc.fluents[i].placement?;
                (sup == s).then_some((o, i, p))
            })
            .collect();
        finals.push(Final {
            support: s,
            objects,
        });
    }
    for f in &finals {
        entries(cx, f);
        pairs(cx, f);
        adherence(cx, f);
    }
    stray_entries(cx, &finals);
    departures(cx, &finals);
    lost(cx, &finals);
    fixed(cx);
    finals
}

/// The `placements` entries with coordinates agree with the final fluents.
fn entries(cx: &mut Ctx, f: &Final) {
    let sname = cx.name(f.support).to_string();
    let mut out = Vec::new();
    let here: Vec<&crate::doc::PlacementDoc> = cx
        .doc
        .placements
        .iter()
        .filter(|p| p.support.as_deref() == Some(sname.as_str()))
        .collect();
    for &(o, i, p) in &f.objects {
        let oname = cx.name(o);
        let mine: Vec<_> = here.iter().filter(|e| e.object == oname).collect();
        let fl = &cx.doc.fluents[i];
        match mine.as_slice() {
            [] => out.push(Violation::FinalPlacement {
                object: oname.into(),
                support: sname.clone(),
                detail: format!(
                    "{} holds at the end but `placements` has no entry",
                    fl.text()
                ),
            }),
            [e] => {
                if e.rect != Some(p) {
                    out.push(Violation::FinalPlacement {
                        object: oname.into(),
                        support: sname.clone(),
                        detail: match e.rect {
                            Some(r) => format!(
                                "its entry {r:?} differs from the placement {p:?} of {}",
                                fl.text()
                            ),
                            None => format!(
                                "its entry has no coordinates, but {} places it at {p:?}",
                                fl.text()
                            ),
                        },
                    });
                }
                let moved = cx.problem[i].is_none();
                if e.moved != moved {
                    out.push(Violation::MovedFlag {
                        object: oname.into(),
                        claimed: e.moved,
                    });
                }
                if !e.moved {
                    if let Some(k) = cx.problem[i] {
                        let seen = cx.program.fluents[k].at;
                        if let (Some(at), Some(r)) = (seen, e.rect) {
                            let inside = r.iter().zip(&at).all(|(v, b)| {
                                let (lo, hi) = allen::ends(*b);
                                allen::within(i128::from(*v), lo, hi)
                            });
                            if !inside {
                                out.push(Violation::NotWhereSeen {
                                    object: oname.into(),
                                    support: sname.clone(),
                                });
                            }
                        }
                    }
                }
            }
            _ => out.push(Violation::FinalPlacement {
                object: oname.into(),
                support: sname.clone(),
                detail: "`placements` has several entries for it".into(),
            }),
        }
    }
    for e in &here {
        let held = f.objects.iter().any(|&(o, _, _)| cx.name(o) == e.object);
        if !held {
            out.push(Violation::FinalPlacement {
                object: e.object.clone(),
                support: sname.clone(),
                detail: "no fluent of the plan holds it there at the end".into(),
            });
        }
    }
    cx.out.extend(out);
}

/// Two objects of one concept, or two intersecting objects, at the end.
fn pairs(cx: &mut Ctx, f: &Final) {
    let mut out = Vec::new();
    for (k, a) in f.objects.iter().enumerate() {
        for b in &f.objects[k + 1..] {
            if a.0 == b.0 {
                continue;
            }
            let (ca, cb) = (
                cx.program.objects[a.0.ix()].concept,
                cx.program.objects[b.0.ix()].concept,
            );
            // One object of each concept per instance of its group: per support, outside groups.
            if ca == cb && instance_of(cx, a.0) == instance_of(cx, b.0) {
                out.push(Violation::TwoOfAConcept {
                    support: cx.name(f.support).into(),
                    objects: (cx.name(a.0).into(), cx.name(b.0).into()),
                });
            }
            let (ia, ib) = (cx.doc.fluents[a.1].at, cx.doc.fluents[b.1].at);
            let overlap_in_time = ia.0 < ib.1 && ib.0 < ia.1;
            if intersect(&a.2, &b.2) && !overlap_in_time {
                // (Pairs that overlap in time were reported by the spatial check.)
                out.push(Violation::Clash {
                    a: cx.doc.fluents[a.1].text(),
                    b: cx.doc.fluents[b.1].text(),
                    time: (cx.doc.horizon, cx.doc.horizon),
                });
            }
        }
    }
    cx.out.extend(out);
}

/// The instance (1-based) the plan puts `o` in: its placement's, or 1.
fn instance_of(cx: &Ctx, o: ObjectId) -> u32 {
    let name = cx.name(o);
    cx.doc
        .placements
        .iter()
        .find(|p| p.object == name)
        .and_then(|p| p.instance)
        .unwrap_or(1)
}

/// Pins each instance of a group on the support where the plan says it is, and checks that
/// every one is given (where the support holds two or more) and that no two intersect; false
/// (the violations reported) when not.
fn instances(cx: &mut Ctx, f: &Final, layout: &mut Layout) -> bool {
    let program = cx.program;
    let support = cx.name(f.support);
    let mut out = Vec::new();
    for h in &program.objects[f.support.ix()].holds {
        let group = &program.concepts[h.group.ix()].name;
        let mut rects: Vec<(u32, [i64; 4])> = Vec::new();
        for k in 1..=h.count {
            let given = cx
                .doc
                .instances
                .iter()
                .find(|i| i.support == support && &i.group == group && i.instance == k);
            match (given, layout.place_in(h.group, k)) {
                (Some(i), Some(place)) => {
                    layout.pin(place, &i.rect);
                    rects.push((k, i.rect));
                }
                // One instance: where the plan leaves it, the layout's solution says.
                (None, _) if h.count == 1 => {}
                _ => out.push(Violation::NoInstance {
                    support: support.into(),
                    group: group.clone(),
                    instance: k,
                }),
            }
        }
        for (a, (ka, ra)) in rects.iter().enumerate() {
            for (kb, rb) in &rects[a + 1..] {
                if intersect(ra, rb) {
                    out.push(Violation::InstancesIntersect {
                        support: support.into(),
                        group: group.clone(),
                        instances: (*ka, *kb),
                    });
                }
            }
        }
    }
    let ok = out.is_empty();
    cx.out.extend(out);
    ok
}

/// The final layout satisfies the knowledge: an STP per axis with every final object pinned.
fn adherence(cx: &mut Ctx, f: &Final) {
    let program = cx.program;
    let objs: Vec<ObjectId> = f.objects.iter().map(|x| x.0).collect();
    let mut layout = Layout::new(program, f.support, &objs);
    if !instances(cx, f, &mut layout) {
        return;
    }
    for &(o, _, p) in &f.objects {
        let concept = program.objects[o.ix()].concept;
        let Some(place) = layout.place_in(concept, instance_of(cx, o)) else {
            let (object, support) = (cx.name(o).to_string(), cx.name(f.support).to_string());
            cx.out.push(Violation::NoPlace { object, support });
            return;
        };
        layout.pin(place, &p);
        if let Some(at) = &program.objects[o.ix()].at {
            layout.pin_bounds(place, at);
        }
    }
    if layout.solve() {
        return;
    }
    // Say which rule breaks, where both sides are present.
    let sname = cx.name(f.support).to_string();
    let rect_of = |c| {
        if c == program.objects[f.support.ix()].concept {
            program.objects[f.support.ix()].at.as_ref().and_then(|at| {
                let v: Vec<i64> = at
                    .iter()
                    .filter_map(|r| (r.lo == r.hi).then_some(r.lo))
                    .collect();
                <[i64; 4]>::try_from(v).ok()
            })
        } else {
            f.objects
                .iter()
                .find(|x| program.objects[x.0.ix()].concept == c)
                .map(|x| x.2)
        }
    };
    let mut out = Vec::new();
    for rule in &program.knowledge {
        let (Some(a), Some(b)) = (rect_of(rule.a), rect_of(rule.b)) else {
            continue;
        };
        for (axis, rel, k) in [("x", &rule.rx, 0), ("y", &rule.ry, 2)] {
            let v = Ends {
                a: (a[k], a[k + 1]),
                b: (b[k], b[k + 1]),
            };
            if let Some(d) = allen::broken(rel, v) {
                out.push(Violation::FinalRule {
                    support: sname.clone(),
                    rule: format!(
                        "{} <{}, {}> {}",
                        program.concepts[rule.a.ix()].name,
                        rule.rx,
                        rule.ry,
                        program.concepts[rule.b.ix()].name
                    ),
                    detail: format!("on {axis}: {d}"),
                });
            }
        }
    }
    for &(o, _, p) in &f.objects {
        if let Some(at) = &program.objects[o.ix()].at {
            let inside = p.iter().zip(at).all(|(v, r)| {
                let (lo, hi) = allen::ends(*r);
                allen::within(i128::from(*v), lo, hi)
            });
            if !inside {
                out.push(Violation::FinalAt {
                    object: cx.name(o).into(),
                });
            }
        }
    }
    if out.is_empty() {
        out.push(Violation::FinalLayout { support: sname });
    }
    cx.out.extend(out);
}

/// Entries with coordinates on a support where nothing of the plan ends.
fn stray_entries(cx: &mut Ctx, finals: &[Final]) {
    let mut out = Vec::new();
    for e in cx.doc.placements.iter().filter(|e| e.rect.is_some()) {
        let known = finals
            .iter()
            .any(|f| e.support.as_deref() == Some(cx.name(f.support)));
        if !known {
            out.push(Violation::FinalPlacement {
                object: e.object.clone(),
                support: e.support.clone().unwrap_or_else(|| "no support".into()),
                detail: "no fluent of the plan holds it there at the end".into(),
            });
        }
    }
    cx.out.extend(out);
}

/// Entries without coordinates: objects taken to a support without geometry (or held).
fn departures(cx: &mut Ctx, finals: &[Final]) {
    let mut out = Vec::new();
    for e in cx.doc.placements.iter().filter(|e| e.rect.is_none()) {
        let Some(o) = cx.program.object(&e.object) else {
            out.push(Violation::UnknownObject {
                item: "a `placements` entry".into(),
                name: e.object.clone(),
            });
            continue;
        };
        if !e.moved {
            out.push(Violation::MovedFlag {
                object: e.object.clone(),
                claimed: false,
            });
        }
        if let Some(f) = finals.iter().find(|f| f.objects.iter().any(|x| x.0 == o)) {
            out.push(Violation::FinalPlacement {
                object: e.object.clone(),
                support: cx.name(f.support).into(),
                detail: "it ends there, but its entry has no coordinates".into(),
            });
        }
        let to = e.support.as_deref().and_then(|s| cx.program.object(s));
        let to_bounded = to.is_some_and(|s| cx.program.is_bounded_support(s));
        let ends_there = |s| {
            (0..cx.doc.fluents.len()).any(|i| {
                cx.doc.fluents[i].at.1 == cx.doc.horizon
                    && cx.atoms[i]
                        .as_ref()
                        .and_then(|a| cx.program.spatial_args(a))
                        == Some((o, s))
            })
        };
        if let Some(s) = to.filter(|&s| !to_bounded && !ends_there(s)) {
            out.push(Violation::FinalPlacement {
                object: e.object.clone(),
                support: cx.name(s).into(),
                detail: "no fluent of the plan holds it there at the end".into(),
            });
        }
        if to_bounded {
            out.push(Violation::FinalPlacement {
                object: e.object.clone(),
                support: e.support.clone().unwrap_or_default(),
                detail: "an entry on a bounded support needs coordinates".into(),
            });
        }
    }
    cx.out.extend(out);
}

/// An object seen on a bounded support ends there, unless a goal takes it elsewhere.
fn lost(cx: &mut Ctx, finals: &[Final]) {
    let mut out = Vec::new();
    for (_, o, s) in observations(cx) {
        let there = finals
            .iter()
            .any(|f| f.support == s && f.objects.iter().any(|x| x.0 == o));
        if !there && !goal_elsewhere(cx, o, s) {
            out.push(Violation::Lost {
                object: cx.name(o).into(),
                support: cx.name(s).into(),
            });
        }
    }
    cx.out.extend(out);
}

/// A fixed object keeps its observations to the end and is the subject of no effect.
fn fixed(cx: &mut Ctx) {
    let h = cx.doc.horizon;
    let mut out = Vec::new();
    for (i, f) in cx.doc.fluents.iter().enumerate() {
        let Some(atom) = &cx.atoms[i] else {
            continue;
        };
        let Some((o, _)) = cx.program.spatial_args(atom) else {
            continue;
        };
        if cx.program.concept_of(o).kind != ConceptKind::Fixed {
            continue;
        }
        let object = cx.name(o).to_string();
        if let Some(a) = cx.effect_of[i] {
            out.push(Violation::FixedMoved {
                object,
                by: cx.doc.actions[a].text(),
            });
        } else if cx.problem[i].is_some() && f.at.1 != h {
            let by: Vec<String> = cx
                .chosen
                .iter()
                .enumerate()
                .filter(|(_, c)| c.as_ref().is_some_and(|c| c.requires.contains(&i)))
                .map(|(a, _)| cx.doc.actions[a].text())
                .collect();
            out.push(Violation::FixedMoved {
                object,
                by: if by.is_empty() {
                    format!("the end of {} at {}", f.text(), f.at.1)
                } else {
                    by.join(", ")
                },
            });
        }
    }
    cx.out.extend(out);
}
