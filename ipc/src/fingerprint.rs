//! The domain fingerprint every message carries, so that peers built for another domain are
//! refused.
//!
//! It is FNV-1a 64 over [`canonical_text`]: one line per resource (name, arity, capacity),
//! concept (name, kind), object (name, concept), predicate (name, arity) and operator (name,
//! parameters), each section sorted, so declaration order does not matter but any renamed,
//! added or removed item does. Problem parts (fluents, goals, constraints, horizon, space) and
//! the spatial knowledge are not included: they may change between runs of one domain.

use spatula_core::model::{ConceptKind, Program};

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(FNV_OFFSET, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(FNV_PRIME)
    })
}

/// The text the fingerprint is computed over (also handy to diff two peers' domains).
///
/// ```text
/// spatula-domain-v1
/// resource <name> <arity> <capacity>      (sorted)
/// concept <name> <support|bounded-support|fixed|movable>
/// object <name> <concept name>
/// predicate <name> <arity>
/// operator <name> <param> <param>...
/// ```
pub fn canonical_text(program: &Program) -> String {
    fn section(out: &mut String, mut lines: Vec<String>) {
        lines.sort();
        for l in lines {
            out.push_str(&l);
            out.push('\n');
        }
    }
    let mut out = String::from("spatula-domain-v1\n");
    section(
        &mut out,
        program
            .resources
            .iter()
            .map(|r| format!("resource {} {} {}", r.name, r.arity, r.capacity))
            .collect(),
    );
    section(
        &mut out,
        program
            .concepts
            .iter()
            .map(|c| {
                let kind = match c.kind {
                    ConceptKind::Support { bounded: true } => "bounded-support",
                    ConceptKind::Support { bounded: false } => "support",
                    ConceptKind::Fixed => "fixed",
                    ConceptKind::Movable => "movable",
                    ConceptKind::Group => "group",
                };
                format!("concept {} {kind}", c.name)
            })
            .collect(),
    );
    section(
        &mut out,
        program
            .objects
            .iter()
            .map(|o| {
                let concept = program
                    .concepts
                    .get(o.concept.ix())
                    .map_or("?", |c| c.name.as_str());
                // `holds` only where written: the fingerprints of domains without groups stay.
                let holds: String = o
                    .holds
                    .iter()
                    .map(|h| {
                        let g = program.concepts.get(h.group.ix()).map_or("?", |c| &c.name);
                        format!(" holds {} {g}", h.count)
                    })
                    .collect();
                format!("object {} {concept}{holds}", o.name)
            })
            .collect(),
    );
    section(
        &mut out,
        program
            .predicates
            .iter()
            .map(|p| format!("predicate {} {}", p.name, p.arity))
            .collect(),
    );
    section(
        &mut out,
        program
            .operators
            .iter()
            .map(|op| {
                let mut l = format!("operator {}", op.name);
                for p in &op.params {
                    l.push(' ');
                    l.push_str(p);
                }
                l
            })
            .collect(),
    );
    out
}

/// The domain fingerprint of `program`: FNV-1a 64 of [`canonical_text`].
pub fn fingerprint(program: &Program) -> u64 {
    fnv1a64(canonical_text(program).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_core::lang::ast::Span;
    use spatula_core::model::{Concept, ConceptId, Object, OperatorDef, Predicate, Resource};

    fn program() -> Program {
        Program {
            resources: vec![Resource {
                name: "arm".into(),
                arity: 0,
                capacity: 1,
            }],
            concepts: vec![
                Concept {
                    name: "Table".into(),
                    kind: ConceptKind::Support { bounded: true },
                    size: None,
                    group: None,
                    span: Span::default(),
                },
                Concept {
                    name: "Fork".into(),
                    kind: ConceptKind::Movable,
                    size: None,
                    group: None,
                    span: Span::default(),
                },
            ],
            objects: vec![
                Object {
                    name: "table1".into(),
                    concept: ConceptId(0),
                    at: None,
                    holds: Vec::new(),
                    span: Span::default(),
                },
                Object {
                    name: "fork1".into(),
                    concept: ConceptId(1),
                    at: None,
                    holds: Vec::new(),
                    span: Span::default(),
                },
            ],
            predicates: vec![Predicate {
                name: "on".into(),
                arity: 2,
                span: Span::default(),
            }],
            operators: vec![OperatorDef {
                name: "place".into(),
                params: vec!["obj".into(), "sup".into()],
                uses: vec![],
                requires: vec![],
                achieves: vec![],
                relations: vec![],
                unary: vec![],
                span: Span::default(),
            }],
            ..Program::default()
        }
    }

    #[test]
    fn fnv_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn canonical_text_is_pinned() {
        assert_eq!(
            canonical_text(&program()),
            "spatula-domain-v1\n\
             resource arm 0 1\n\
             concept Fork movable\n\
             concept Table bounded-support\n\
             object fork1 Fork\n\
             object table1 Table\n\
             predicate on 2\n\
             operator place obj sup\n"
        );
    }

    #[test]
    fn order_does_not_matter_but_content_does() {
        let p = program();
        let fp = fingerprint(&p);
        let mut q = p.clone();
        q.objects.reverse();
        assert_eq!(fingerprint(&q), fp);
        // problem parts are not part of the domain
        let mut q = p.clone();
        q.horizon = 1000;
        assert_eq!(fingerprint(&q), fp);

        let mut q = p.clone();
        q.resources[0].capacity = 2;
        assert_ne!(fingerprint(&q), fp);
        let mut q = p.clone();
        q.concepts[1].kind = ConceptKind::Fixed;
        assert_ne!(fingerprint(&q), fp);
        let mut q = p.clone();
        q.objects[1].concept = ConceptId(0);
        assert_ne!(fingerprint(&q), fp);
        let mut q = p.clone();
        q.predicates[0].arity = 3;
        assert_ne!(fingerprint(&q), fp);
        let mut q = p.clone();
        q.operators[0].params.pop();
        assert_ne!(fingerprint(&q), fp);
        let mut q = p;
        q.objects[0].name = "table2".into();
        assert_ne!(fingerprint(&q), fp);
    }
}
