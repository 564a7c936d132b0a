//! From syntax to a checked [`Program`]: every name resolved, every relation checked.
//!
//! Faults found here: unknown or duplicate names (concept, object, label, resource), a variable
//! that is not in the operator's head, a constant where a variable is expected or the reverse,
//! too many bounds on a relation, a non-convex set (the message names its convex hull), an `at`
//! on a fluent that is not `on(object, support)`, and two objects of one concept on one support.
//! An unknown name comes with the closest declared name of its kind, if one is close
//! (by edit distance, see `suggest.rs`).

use std::collections::HashMap;

use super::ast::{self, Decl, Ident, RelationExpr, Span, Term};
use super::error::LangError;
use super::source::{file_start, Source};
use super::suggest::did_you_mean;
use crate::allen::{Range, Relation, INF, NEG_INF};
use crate::model::*;

/// Checks `decls` (read from `sources`) and builds the program.
pub fn resolve(sources: &[Source], decls: &[Decl]) -> Result<Program, LangError> {
    Resolver::new(sources).run(decls)
}

struct Resolver<'s> {
    sources: &'s [Source],
    p: Program,
    concepts: HashMap<String, ConceptId>,
    objects: HashMap<String, ObjectId>,
    resources: HashMap<String, ResourceId>,
    predicates: HashMap<(String, usize), PredicateId>,
    labels: HashMap<String, LabelRef>,
    operators: HashMap<String, Span>,
}

/// Does a relation between a `this`/label pair, or a pair of concepts, have its place?
fn unbounded() -> Range {
    Range::new(NEG_INF, INF)
}

impl<'s> Resolver<'s> {
    fn new(sources: &'s [Source]) -> Self {
        Resolver {
            sources,
            p: Program {
                horizon: 100_000,
                space: 100_000,
                ..Program::default()
            },
            concepts: HashMap::new(),
            objects: HashMap::new(),
            resources: HashMap::new(),
            predicates: HashMap::new(),
            labels: HashMap::new(),
            operators: HashMap::new(),
        }
    }

    fn err(&self, span: Span, msg: impl Into<String>) -> LangError {
        LangError::at(self.sources, span, msg)
    }

    /// An error for the unknown `name`, with the closest of `known` as a hint.
    fn unknown<'k, V: 'k>(
        &self,
        name: &Ident,
        known: impl IntoIterator<Item = (&'k String, V)>,
        msg: String,
    ) -> LangError {
        let hint = did_you_mean(
            &name.name,
            known.into_iter().map(|(k, _)| k.as_str()),
            |c| c.to_string(),
        );
        self.err(name.span, msg).with_hint(hint)
    }

    fn run(mut self, decls: &[Decl]) -> Result<Program, LangError> {
        if decls.is_empty() {
            return Err(self.err(
                file_start(0),
                "the input is empty: expected a declaration such as `horizon`, `concept`, `object`, `fluent` or `goal`",
            ));
        }
        // Declarations may come in any order across files, so names are collected first.
        for d in decls {
            match d {
                Decl::Horizon(h, _) => self.p.horizon = *h,
                Decl::Space(s, _) => self.p.space = *s,
                Decl::Concept { name, flags } => self.concept(name, flags)?,
                Decl::Resource {
                    name,
                    params,
                    capacity,
                } => self.resource(name, params, *capacity)?,
                _ => {}
            }
        }
        for d in decls {
            if let Decl::Object {
                name,
                concept,
                at,
                holds,
            } = d
            {
                self.object(name, concept, at.as_deref(), holds)?;
            }
        }
        for d in decls {
            match d {
                Decl::Size {
                    concept,
                    width,
                    height,
                } => {
                    let c = self.concept_id(concept)?;
                    self.p.concepts[c.ix()].size = Some((width.range, height.range));
                }
                Decl::Spatial { a, rx, ry, b } => {
                    let rule = SpatialRule {
                        a: self.concept_id(a)?,
                        rx: self.relation(rx)?,
                        ry: self.relation(ry)?,
                        b: self.concept_id(b)?,
                    };
                    self.belong(rule.a, rule.b, b.span)?;
                    self.p.knowledge.push(rule);
                }
                Decl::Operator(op) => self.operator(op)?,
                Decl::Fluent(f) => self.fluent(f, false)?,
                Decl::Goal(f) => self.fluent(f, true)?,
                _ => {}
            }
        }
        for d in decls {
            match d {
                Decl::ConstraintRelation { a, rel, b } => {
                    let c = LabelConstraint::Relation(
                        self.label(a)?,
                        self.relation(rel)?,
                        self.label(b)?,
                    );
                    self.p.constraints.push(c);
                }
                Decl::ConstraintUnary { kind, label, bound } => {
                    self.unary_bound(*kind, bound)?;
                    let c = LabelConstraint::Unary(*kind, self.label(label)?, bound.range);
                    self.p.constraints.push(c);
                }
                _ => {}
            }
        }
        self.grouped_objects_seen_where_their_group_is()?;
        self.one_object_per_concept_and_support()?;
        Ok(self.p)
    }

    /// A `spatial` line between `a` and `b` (the line's second concept at `span`): a concept
    /// related to a group belongs to it; it may belong to one group only, and a group to none.
    fn belong(&mut self, a: ConceptId, b: ConceptId, span: Span) -> Result<(), LangError> {
        let is_group = |c: ConceptId| self.p.concepts[c.ix()].kind == ConceptKind::Group;
        let (group, member) = match (is_group(a), is_group(b)) {
            (false, false) => return Ok(()),
            (true, true) => {
                return Err(self.err(
                    span,
                    format!(
                        "`spatial` between two groups, `{}` and `{}`: a group belongs to no group",
                        self.p.concepts[a.ix()].name,
                        self.p.concepts[b.ix()].name
                    ),
                ))
            }
            (true, false) => (a, b),
            (false, true) => (b, a),
        };
        if matches!(
            self.p.concepts[member.ix()].kind,
            ConceptKind::Support { .. }
        ) {
            return Ok(()); // the support's relation holds for every instance on it
        }
        match self.p.concepts[member.ix()].group {
            Some(other) if other != group => Err(self.err(
                span,
                format!(
                    "concept `{}` is related to two groups, `{}` and `{}`: a concept belongs to one group at most",
                    self.p.concepts[member.ix()].name,
                    self.p.concepts[other.ix()].name,
                    self.p.concepts[group.ix()].name
                ),
            )),
            _ => {
                self.p.concepts[member.ix()].group = Some(group);
                Ok(())
            }
        }
    }

    /// An object of a grouped concept seen on a bounded support has a place there only if the
    /// support holds its group.
    fn grouped_objects_seen_where_their_group_is(&self) -> Result<(), LangError> {
        for f in &self.p.fluents {
            let Some((obj, support)) = self.p.spatial_args(&f.atom) else {
                continue;
            };
            let concept = &self.p.concepts[self.p.objects[obj.ix()].concept.ix()];
            let Some(group) = concept.group else { continue };
            if f.at.is_some()
                && self.p.is_bounded_support(support)
                && self.p.instances(support, group) == 0
            {
                return Err(self.err(
                    f.span,
                    format!(
                        "`{}` (a `{}`, of group `{}`) is seen on `{}`, which holds no `{}`: declare it \
                         with `holds K {}`",
                        self.p.objects[obj.ix()].name,
                        concept.name,
                        self.p.concepts[group.ix()].name,
                        self.p.objects[support.ix()].name,
                        self.p.concepts[group.ix()].name,
                        self.p.concepts[group.ix()].name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A duration is never negative, nor a release or deadline before time 0.
    fn unary_bound(&self, kind: ast::UnaryKind, bound: &ast::Bound) -> Result<(), LangError> {
        if bound.range.hi < 0 {
            let what = match kind {
                ast::UnaryKind::Duration => "a duration",
                ast::UnaryKind::Release => "a release time",
                ast::UnaryKind::Deadline => "a deadline",
            };
            return Err(self.err(
                bound.span,
                format!(
                    "bad bound {}: {what} cannot be negative; expected an upper bound of 0 or more",
                    bound.range
                ),
            ));
        }
        Ok(())
    }

    fn concept(
        &mut self,
        name: &Ident,
        flags: &[(ast::ConceptFlag, Span)],
    ) -> Result<(), LangError> {
        if self.concepts.contains_key(&name.name) {
            return Err(self.err(
                name.span,
                format!("concept `{}` is declared twice", name.name),
            ));
        }
        use ast::ConceptFlag as F;
        let has = |f: F| flags.iter().any(|(g, _)| *g == f);
        let kind = if has(F::Group) {
            if let Some((_, span)) = flags.iter().find(|(f, _)| *f != F::Group) {
                return Err(self.err(
                    *span,
                    format!(
                        "concept `{}` is a group: a group is neither a support nor `fixed` or `movable`",
                        name.name
                    ),
                ));
            }
            ConceptKind::Group
        } else if has(F::Support) {
            if has(F::Fixed) || has(F::Movable) {
                return Err(self.err(
                    name.span,
                    format!(
                        "concept `{}`: a support is neither `fixed` nor `movable`",
                        name.name
                    ),
                ));
            }
            ConceptKind::Support {
                bounded: !has(F::Unbounded),
            }
        } else if let Some((_, span)) = flags.iter().find(|(f, _)| *f == F::Unbounded) {
            return Err(self.err(*span, "`unbounded` is only for a `support` concept"));
        } else if has(F::Fixed) {
            if has(F::Movable) {
                return Err(self.err(
                    name.span,
                    format!("concept `{}` cannot be both fixed and movable", name.name),
                ));
            }
            ConceptKind::Fixed
        } else {
            ConceptKind::Movable
        };
        let id = ConceptId(self.p.concepts.len() as u32);
        self.p.concepts.push(Concept {
            name: name.name.clone(),
            kind,
            size: None,
            group: None,
            span: name.span,
        });
        self.concepts.insert(name.name.clone(), id);
        Ok(())
    }

    fn resource(&mut self, name: &Ident, params: &[Ident], capacity: i64) -> Result<(), LangError> {
        if self.resources.contains_key(&name.name) {
            return Err(self.err(
                name.span,
                format!("resource `{}` is declared twice", name.name),
            ));
        }
        let id = ResourceId(self.p.resources.len() as u32);
        self.p.resources.push(Resource {
            name: name.name.clone(),
            arity: params.len(),
            capacity,
        });
        self.resources.insert(name.name.clone(), id);
        Ok(())
    }

    fn object(
        &mut self,
        name: &Ident,
        concept: &Ident,
        at: Option<&ast::RectBounds>,
        holds: &[ast::HoldsDecl],
    ) -> Result<(), LangError> {
        if self.objects.contains_key(&name.name) {
            return Err(self.err(
                name.span,
                format!("object `{}` is declared twice", name.name),
            ));
        }
        let c = self.concept_id(concept)?;
        let kind = self.p.concepts[c.ix()].kind;
        if kind == ConceptKind::Group {
            return Err(self.err(
                concept.span,
                format!(
                    "`{}` is a group: groups have no objects (a support holds instances of one: `holds K {}`)",
                    concept.name, concept.name
                ),
            ));
        }
        let mut held = Vec::with_capacity(holds.len());
        for h in holds {
            if kind != (ConceptKind::Support { bounded: true }) {
                return Err(self.err(
                    h.count_span,
                    format!(
                        "`holds` is for a bounded support: `{}` is a `{}`{}",
                        name.name,
                        concept.name,
                        if matches!(kind, ConceptKind::Support { .. }) {
                            ", an unbounded support (no geometry to lay instances out on)"
                        } else {
                            ", not a support"
                        }
                    ),
                ));
            }
            if !(1..=i64::from(MAX_INSTANCES)).contains(&h.count) {
                return Err(self.err(
                    h.count_span,
                    format!(
                        "`holds {}`: a support holds 1 to {MAX_INSTANCES} instances of a group",
                        h.count
                    ),
                ));
            }
            let g = self.concept_id(&h.group)?;
            if self.p.concepts[g.ix()].kind != ConceptKind::Group {
                return Err(self.err(
                    h.group.span,
                    format!(
                        "`holds {} {}`: `{}` is not a group (declare it with `concept {} group`)",
                        h.count, h.group.name, h.group.name, h.group.name
                    ),
                ));
            }
            if held.iter().any(|x: &Holds| x.group == g) {
                return Err(self.err(
                    h.group.span,
                    format!("`{}` holds `{}` twice", name.name, h.group.name),
                ));
            }
            held.push(Holds {
                group: g,
                count: h.count as u32,
            });
        }
        let id = ObjectId(self.p.objects.len() as u32);
        self.p.objects.push(Object {
            name: name.name.clone(),
            concept: c,
            at: at.map(rect_bounds),
            holds: held,
            span: name.span,
        });
        self.objects.insert(name.name.clone(), id);
        Ok(())
    }

    fn concept_id(&self, name: &Ident) -> Result<ConceptId, LangError> {
        self.concepts.get(&name.name).copied().ok_or_else(|| {
            self.unknown(
                name,
                &self.concepts,
                format!(
                    "unknown concept `{}`: expected a concept declared with `concept {}`",
                    name.name, name.name
                ),
            )
        })
    }

    fn object_id(&self, name: &Ident) -> Result<ObjectId, LangError> {
        self.objects.get(&name.name).copied().ok_or_else(|| {
            self.unknown(
                name,
                &self.objects,
                format!(
                    "unknown object `{}`: expected an object declared with `object {} : CONCEPT`",
                    name.name, name.name
                ),
            )
        })
    }

    fn label(&self, name: &Ident) -> Result<LabelRef, LangError> {
        self.labels.get(&name.name).copied().ok_or_else(|| {
            self.unknown(
                name,
                &self.labels,
                format!(
                    "unknown label `{}`: expected the label of a `fluent` or `goal`",
                    name.name
                ),
            )
        })
    }

    fn predicate(&mut self, name: &Ident, arity: usize) -> PredicateId {
        let key = (name.name.clone(), arity);
        if let Some(id) = self.predicates.get(&key) {
            return *id;
        }
        let id = PredicateId(self.p.predicates.len() as u32);
        self.p.predicates.push(Predicate {
            name: name.name.clone(),
            arity,
            span: name.span,
        });
        if name.name == "on" && arity == 2 {
            self.p.on = Some(id);
        }
        self.predicates.insert(key, id);
        id
    }

    fn relation(&self, rel: &RelationExpr) -> Result<Relation, LangError> {
        match rel {
            RelationExpr::Atomic { rel, bounds, span } => {
                if bounds.len() > rel.arity() {
                    let at = bounds.get(rel.arity()).map_or(*span, |b| b.span);
                    return Err(self.err(
                        at,
                        format!(
                            "`{rel}` takes {} bound{}, found {}",
                            rel.arity(),
                            if rel.arity() == 1 { "" } else { "s" },
                            bounds.len()
                        ),
                    ));
                }
                Ok(Relation::Atomic(
                    *rel,
                    bounds.iter().map(|b| b.range).collect(),
                ))
            }
            RelationExpr::Set { members, span } => {
                let rels: Vec<_> = members.iter().map(|(r, _)| *r).collect();
                Relation::convex_set(&rels).map_err(|e| {
                    let hull: Vec<&str> = e.hull.iter().map(|r| r.name()).collect();
                    let given: Vec<&str> = rels.iter().map(|r| r.name()).collect();
                    self.err(
                        *span,
                        format!(
                            "the set {{{}}} is not convex; the smallest convex set containing it is {{{}}}",
                            given.join(", "),
                            hull.join(", ")
                        ),
                    )
                })
            }
        }
    }

    fn usage(
        &self,
        u: &ast::ResourceUse,
        arg: &mut dyn FnMut(&Term) -> Result<Arg, LangError>,
    ) -> Result<UsageTemplate, LangError> {
        let id = self
            .resources
            .get(&u.resource.name)
            .copied()
            .ok_or_else(|| {
                self.unknown(
                    &u.resource,
                    &self.resources,
                    format!(
                        "unknown resource `{}`: expected a resource declared with `resource`",
                        u.resource.name
                    ),
                )
            })?;
        let decl = &self.p.resources[id.ix()];
        if decl.arity != u.args.len() {
            return Err(self.err(
                u.resource.span,
                format!(
                    "resource `{}` takes {} argument(s), found {}",
                    decl.name,
                    decl.arity,
                    u.args.len()
                ),
            ));
        }
        let args = u
            .args
            .iter()
            .map(&mut *arg)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(UsageTemplate {
            resource: id,
            args,
            amount: u.amount,
        })
    }

    fn operator(&mut self, op: &ast::Operator) -> Result<(), LangError> {
        let name = &op.head.predicate;
        if let Some(first) = self.operators.get(&name.name) {
            let first = *first;
            return Err(self.err(
                name.span,
                format!(
                    "operator `{}` is declared twice (first at line {})",
                    name.name, first.line
                ),
            ));
        }
        self.operators.insert(name.name.clone(), name.span);
        let mut params: Vec<String> = Vec::new();
        for t in &op.head.args {
            match t {
                Term::Var(v) if !params.contains(&v.name) => params.push(v.name.clone()),
                Term::Var(v) => {
                    return Err(self.err(
                        v.span,
                        format!("parameter `?{}` appears twice in the head", v.name),
                    ))
                }
                Term::Const(c) => {
                    return Err(self.err(
                        c.span,
                        format!(
                            "expected a variable `?name` in the operator head, found `{}`",
                            c.name
                        ),
                    ))
                }
            }
        }
        let arg_of = |r: &Resolver, t: &Term| -> Result<Arg, LangError> {
            match t {
                Term::Var(v) => params
                    .iter()
                    .position(|p| *p == v.name)
                    .map(Arg::Param)
                    .ok_or_else(|| {
                        let hint = did_you_mean(&v.name, params.iter().map(String::as_str), |c| {
                            format!("?{c}")
                        });
                        r.err(
                            v.span,
                            format!(
                                "variable `?{}` is not in the head of operator `{}`",
                                v.name, op.head.predicate.name
                            ),
                        )
                        .with_hint(hint)
                    }),
                Term::Const(c) => r.object_id(c).map(Arg::Const),
            }
        };
        let mut def = OperatorDef {
            name: name.name.clone(),
            params: Vec::new(),
            uses: Vec::new(),
            requires: Vec::new(),
            achieves: Vec::new(),
            relations: Vec::new(),
            unary: Vec::new(),
            span: name.span,
        };
        let mut labels: HashMap<String, Part> = HashMap::new();
        for item in &op.items {
            match item {
                ast::OperatorItem::Requires(la) | ast::OperatorItem::Achieves(la) => {
                    if la.label.name == "this" || labels.contains_key(&la.label.name) {
                        return Err(self.err(
                            la.label.span,
                            format!("label `{}` is used twice in this operator", la.label.name),
                        ));
                    }
                    let args = la
                        .atom
                        .args
                        .iter()
                        .map(|t| arg_of(self, t))
                        .collect::<Result<Vec<_>, _>>()?;
                    let uses = la
                        .uses
                        .iter()
                        .map(|u| self.usage(u, &mut |t| arg_of(self, t)))
                        .collect::<Result<Vec<_>, _>>()?;
                    let predicate = self.predicate(&la.atom.predicate, args.len());
                    let t = FluentTemplate {
                        label: la.label.name.clone(),
                        predicate,
                        args,
                        uses,
                    };
                    let part = if matches!(item, ast::OperatorItem::Requires(_)) {
                        def.requires.push(t);
                        Part::Requires(def.requires.len() - 1)
                    } else {
                        def.achieves.push(t);
                        Part::Achieves(def.achieves.len() - 1)
                    };
                    labels.insert(la.label.name.clone(), part);
                }
                _ => {}
            }
        }
        let part = |r: &Resolver, id: &Ident| -> Result<Part, LangError> {
            if id.name == "this" {
                return Ok(Part::This);
            }
            labels.get(&id.name).copied().ok_or_else(|| {
                let this = "this".to_string();
                r.unknown(
                    id,
                    labels.iter().chain([(&this, &Part::This)]),
                    format!("unknown label `{}`: expected `this` or a label of a `requires`/`achieves` line", id.name),
                )
            })
        };
        for item in &op.items {
            match item {
                ast::OperatorItem::Uses(us) => {
                    for u in us {
                        let t = self.usage(u, &mut |t| arg_of(self, t))?;
                        def.uses.push(t);
                    }
                }
                ast::OperatorItem::Unary {
                    kind,
                    target,
                    bound,
                } => {
                    self.unary_bound(*kind, bound)?;
                    let p = match target {
                        None => Part::This,
                        Some(id) => part(self, id)?,
                    };
                    def.unary.push((*kind, p, bound.range));
                }
                ast::OperatorItem::Relation { a, rel, b } => {
                    let r = (part(self, a)?, self.relation(rel)?, part(self, b)?);
                    def.relations.push(r);
                }
                _ => {}
            }
        }
        def.params = params;
        self.p.operators.push(def);
        Ok(())
    }

    fn fluent(&mut self, f: &ast::FluentDecl, goal: bool) -> Result<(), LangError> {
        if self.labels.contains_key(&f.label.name) || f.label.name == "this" {
            return Err(self.err(
                f.label.span,
                format!("label `{}` is used twice", f.label.name),
            ));
        }
        let mut args = Vec::new();
        for t in &f.atom.args {
            match t {
                Term::Const(c) => args.push(self.object_id(c)?),
                Term::Var(v) => {
                    return Err(self.err(
                        v.span,
                        format!("expected an object name, found the variable `?{}` (variables belong in operators)", v.name),
                    ))
                }
            }
        }
        let predicate = self.predicate(&f.atom.predicate, args.len());
        let atom = GroundAtom { predicate, args };
        let uses = f
            .uses
            .iter()
            .map(|u| {
                self.usage(u, &mut |t| match t {
                    Term::Const(c) => self.object_id(c).map(Arg::Const),
                    Term::Var(v) => Err(self.err(
                        v.span,
                        format!("expected an object name, found `?{}`", v.name),
                    )),
                })
            })
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .map(|u| Usage {
                resource: u.resource,
                args: u
                    .args
                    .iter()
                    .filter_map(|a| match a {
                        Arg::Const(o) => Some(*o),
                        Arg::Param(_) => None,
                    })
                    .collect(),
                amount: u.amount,
            })
            .collect();
        let spatial = self.p.spatial_args(&atom);
        if let Some((obj, support)) = spatial {
            if !self.p.is_support(support) {
                let span = match f.atom.args.get(1) {
                    Some(Term::Const(c)) => c.span,
                    _ => f.atom.predicate.span,
                };
                return Err(self.err(
                    span,
                    format!(
                        "expected a support as the second argument of `on`, found `{}` of concept `{}`",
                        self.p.objects[support.ix()].name,
                        self.p.concept_of(support).name
                    ),
                ));
            }
            if self.p.is_support(obj) {
                return Err(self.err(
                    f.atom.predicate.span,
                    "a support is never on another object",
                ));
            }
        }
        if let Some(at) = &f.at {
            if spatial.is_none() {
                return Err(self.err(
                    at.span,
                    "`at` is only for a spatial fluent `on(object, support)`",
                ));
            }
        }
        let (start, end) = match f.interval {
            Some(iv) => (iv.start.range, iv.end.range),
            None => (unbounded(), unbounded()),
        };
        let def = FluentDef {
            label: f.label.name.clone(),
            atom,
            start,
            end,
            at: f.at.as_ref().map(rect_bounds),
            uses,
            span: f.span,
        };
        let r = if goal {
            self.p.goals.push(def);
            LabelRef::Goal(self.p.goals.len() - 1)
        } else {
            self.p.fluents.push(def);
            LabelRef::Fluent(self.p.fluents.len() - 1)
        };
        self.labels.insert(f.label.name.clone(), r);
        Ok(())
    }

    /// A layout holds at most one object of each concept per support (`language.md`).
    fn one_object_per_concept_and_support(&self) -> Result<(), LangError> {
        let mut seen: HashMap<(ObjectId, ConceptId), ObjectId> = HashMap::new();
        for f in self.p.fluents.iter().chain(&self.p.goals) {
            let Some((obj, support)) = self.p.spatial_args(&f.atom) else {
                continue;
            };
            if !self.p.is_bounded_support(support) {
                continue;
            }
            let concept = self.p.objects[obj.ix()].concept;
            if self.p.concepts[concept.ix()]
                .group
                .is_some_and(|g| self.p.instances(support, g) > 0)
            {
                continue; // one per instance: the planner assigns them
            }
            match seen.get(&(support, concept)) {
                Some(other) if *other != obj => {
                    return Err(self.err(
                        f.span,
                        format!(
                            "`{}` and `{}` are both of concept `{}` on `{}`: a layout holds one object of each concept per support",
                            self.p.objects[other.ix()].name,
                            self.p.objects[obj.ix()].name,
                            self.p.concepts[concept.ix()].name,
                            self.p.objects[support.ix()].name
                        ),
                    ))
                }
                _ => {
                    seen.insert((support, concept), obj);
                }
            }
        }
        Ok(())
    }
}

fn rect_bounds(r: &ast::RectBounds) -> RectBounds {
    let get = |b: &Option<ast::Bound>| b.map_or_else(unbounded, |b| b.range);
    [get(&r.x1), get(&r.x2), get(&r.y1), get(&r.y2)]
}

#[cfg(test)]
mod tests {
    use crate::{read, Source};

    fn error(text: &str) -> crate::LangError {
        match read(&[Source::new("t.spl", text)]) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e,
        }
    }

    #[test]
    fn a_negative_duration_is_a_bad_bound() {
        let e = error("operator op()\n  duration [-5,-3]\nend\n");
        assert_eq!((e.line, e.col), (2, 12));
        assert!(e.message.contains("cannot be negative"), "{}", e.message);
    }

    #[test]
    fn unknown_names_point_at_the_name() {
        let e = error("concept cup\nobject cup1 : mug\n");
        assert_eq!((e.line, e.col), (2, 15));
        assert!(e.message.contains("unknown concept `mug`"));
        let e = error("concept c\nobject a : c\nfluent f: p(a) uses arm 1\n");
        assert!(e.message.contains("unknown resource `arm`"));
    }

    /// The hint of the error for `text`, as shown.
    fn hint(text: &str) -> Option<String> {
        error(text).hint.map(|h| h.to_string())
    }

    fn dym(name: &str) -> Option<String> {
        Some(format!("did you mean `{name}`?"))
    }

    #[test]
    fn a_misspelt_name_gets_the_closest_declared_name_of_its_kind() {
        let decls =
            "resource arm = 1\nresource located(?o) = 1\nconcept cup\nconcept table support\n\
                     object cup1 : cup\nobject table1 : table\n";
        // Concept: `cpu` is one swap from `cup`, and an object named `cup1` is not a concept.
        let e = error(&format!("{decls}object cup2 : cpu\n"));
        assert_eq!((e.line, e.col, e.len), (7, 15, 3));
        assert_eq!(e.hint.map(|h| h.to_string()), dym("cup"));
        // Object.
        assert_eq!(
            hint(&format!("{decls}fluent f: on(cup1, tabel1)\n")),
            dym("table1")
        );
        // Resource, with arguments.
        assert_eq!(
            hint(&format!(
                "{decls}fluent f: holding(cup1) uses locatd(cup1) 1\n"
            )),
            dym("located")
        );
        assert_eq!(
            hint(&format!("{decls}fluent f: holding(cup1) uses ram 1\n")),
            dym("arm")
        );
        // Label of a constraint.
        assert_eq!(
            hint(&format!(
                "{decls}fluent held: holding(cup1)\nconstraint duration hled [1,2]\n"
            )),
            dym("held")
        );
        // Label or `this` in an operator, and a variable of its head.
        let op = |line: &str| {
            format!("{decls}operator pick(?obj)\n  requires h: free()\n  achieves held: holding(?obj)\n  {line}\nend\n")
        };
        assert_eq!(hint(&op("thsi meets held")), dym("this"));
        assert_eq!(hint(&op("this meets hedl")), dym("held"));
        assert_eq!(hint(&op("uses located(?ojb) 1")), dym("?obj"));
    }

    #[test]
    fn an_unrelated_name_gets_no_suggestion() {
        let decls = "concept cup\nconcept fork\nobject cup1 : cup\n";
        assert_eq!(hint(&format!("{decls}object m : mug\n")), None);
        assert_eq!(hint(&format!("{decls}fluent f: on(cup1, spoon)\n")), None);
        // No resource is declared at all.
        assert_eq!(hint(&format!("{decls}fluent f: p() uses arm 1\n")), None);
        // A name of another kind is not offered: `cup1` is an object, not a concept.
        assert_eq!(hint(&format!("{decls}object c : cup2\n")), dym("cup"));
        assert_eq!(hint(&format!("{decls}fluent f: on(cup1, fork)\n")), None);
    }

    #[test]
    fn a_variable_outside_the_head_is_refused() {
        let e = error("operator op(?x)\n  requires r: p(?y)\nend\n");
        assert_eq!((e.line, e.col), (2, 17));
        assert!(e.message.contains("`?y` is not in the head"));
    }

    #[test]
    fn a_non_convex_set_names_its_hull() {
        let e = error("concept c\nspatial c <{before, overlaps}, d> c\n");
        assert!(
            e.message.contains("{before, meets, overlaps}"),
            "{}",
            e.message
        );
    }

    #[test]
    fn too_many_bounds_and_duplicates_are_refused() {
        assert!(error("concept c\nspatial c <d[1,2][3,4][5,6], d> c\n")
            .message
            .contains("takes 2 bounds"));
        assert!(error("concept c\nconcept c\n")
            .message
            .contains("declared twice"));
    }

    #[test]
    fn two_objects_of_one_concept_on_one_support_name_both() {
        let text = "concept table support\nconcept cup\nobject t : table at [0,9] x [0,9]\n\
                    object a : cup\nobject b : cup\n\
                    fluent fa: on(a, t) at [1,2] x [1,2]\nfluent fb: on(b, t) at [5,6] x [5,6]\n";
        let e = error(text);
        assert!(e.message.contains("`a` and `b`"), "{}", e.message);
        assert_eq!(e.line, 7);
    }
}
