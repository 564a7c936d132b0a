//! The lines an explanation may name, and what dropping each one means.
//!
//! Most lines are dropped outright: a size, a piece of spatial knowledge, a fluent, a goal, a
//! `constraint`, the horizon. Two kinds of line are named elsewhere and cannot go: a resource's
//! capacity is lifted instead (the resource stops limiting anything), and a `fixed` concept
//! loses only its flag (its objects may be moved). Declarations of names (concepts, objects,
//! operators, `space`) are the vocabulary of the program, never a reason.

use crate::lang::ast::{ConceptFlag, Decl, Span};

/// A capacity that no problem reaches.
const LIFTED: i64 = 1 << 40;

/// One line an explanation may name: a declaration, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Candidate {
    /// Index into the declarations.
    pub decl: usize,
    /// Where it was read (its first token).
    pub span: Span,
}

/// The candidates of `decls`, in program order.
pub fn candidates(decls: &[Decl]) -> Vec<Candidate> {
    decls
        .iter()
        .enumerate()
        .filter_map(|(decl, d)| span(d).map(|span| Candidate { decl, span }))
        .collect()
}

/// The line of a declaration that may be part of a reason; `None` for vocabulary.
fn span(d: &Decl) -> Option<Span> {
    match d {
        Decl::Horizon(_, s) => Some(*s),
        Decl::Resource { name, .. } => Some(name.span),
        Decl::Concept { name, flags } => flags
            .iter()
            .any(|(f, _)| *f == ConceptFlag::Fixed)
            .then_some(name.span),
        Decl::Size { concept, .. } => Some(concept.span),
        Decl::Spatial { a, .. } => Some(a.span),
        Decl::Fluent(f) | Decl::Goal(f) => Some(f.span),
        Decl::ConstraintRelation { a, .. } => Some(a.span),
        Decl::ConstraintUnary { label, .. } => Some(label.span),
        Decl::Space(..) | Decl::Object { .. } | Decl::Operator(_) => None,
    }
}

/// `decls` with the candidates marked in `dropped` dropped (or relaxed), and candidate `bare`
/// (if any) kept [`bare`].
pub fn without(
    decls: &[Decl],
    candidates: &[Candidate],
    dropped: &[bool],
    bare: Option<usize>,
) -> Vec<Decl> {
    let mut gone = vec![false; decls.len()];
    for (c, _) in candidates.iter().zip(dropped).filter(|(_, d)| **d) {
        gone[c.decl] = true;
    }
    let bare = bare.map(|i| candidates[i].decl);
    decls
        .iter()
        .enumerate()
        .zip(gone)
        .filter_map(|((i, d), gone)| {
            if gone {
                relaxed(d)
            } else if bare == Some(i) {
                self::bare(d).or_else(|| Some(d.clone()))
            } else {
                Some(d.clone())
            }
        })
        .collect()
}

/// A fluent or goal with its atom and label only: no interval, place or resource use. What
/// is left of a fact that other lines name (a `constraint` on its label): whether it plays a
/// part of its own, or is only named, is whether the failure outlives this form.
pub fn bare(d: &Decl) -> Option<Decl> {
    let strip = |f: &crate::lang::ast::FluentDecl| {
        Box::new(crate::lang::ast::FluentDecl {
            interval: None,
            at: None,
            uses: Vec::new(),
            ..f.clone()
        })
    };
    match d {
        Decl::Fluent(f) => Some(Decl::Fluent(strip(f))),
        Decl::Goal(f) => Some(Decl::Goal(strip(f))),
        _ => None,
    }
}

/// What is left of a dropped declaration: nothing, or its relaxed form.
fn relaxed(d: &Decl) -> Option<Decl> {
    match d {
        Decl::Resource { name, params, .. } => Some(Decl::Resource {
            name: name.clone(),
            params: params.clone(),
            capacity: LIFTED,
        }),
        Decl::Concept { name, flags } => Some(Decl::Concept {
            name: name.clone(),
            flags: flags
                .iter()
                .filter(|(f, _)| *f != ConceptFlag::Fixed)
                .copied()
                .collect(),
        }),
        _ => None,
    }
}
