//! One sentence per line on the part it plays in a failure, from the line as written.

use std::fmt::Write;

use crate::lang::ast::{
    Atom, Bound, Decl, FluentDecl, RectBounds, RelationExpr, ResourceUse, Term,
};
use crate::temporal::allen::{Allen, Range, INF};
use crate::temporal::UnaryKind;

/// The part `d` plays, in a sentence without a final stop.
pub fn role(d: &Decl) -> String {
    match d {
        Decl::Horizon(h, _) => format!("every plan must end by time {h}"),
        Decl::Resource {
            name,
            params,
            capacity,
        } => {
            let each = if params.is_empty() { "" } else { "each " };
            let args = if params.is_empty() {
                String::new()
            } else {
                let p: Vec<String> = params.iter().map(|p| format!("?{}", p.name)).collect();
                format!("({})", p.join(", "))
            };
            format!(
                "{each}{}{args} serves at most {capacity} at a time",
                name.name
            )
        }
        Decl::Concept { name, .. } => {
            format!("every {} is fixed: it stays where it is seen", name.name)
        }
        Decl::Size {
            concept,
            width,
            height,
        } => format!(
            "a {} measures {} × {}",
            concept.name,
            amount(width.range),
            amount(height.range)
        ),
        Decl::Spatial { a, rx, ry, b } => {
            if is(rx, Allen::During) && is(ry, Allen::During) {
                let (mx, my) = (margins(rx), margins(ry));
                let room = match (mx.is_empty(), my.is_empty()) {
                    (true, true) => String::new(),
                    _ if mx == my => format!(", {mx} on both axes"),
                    (false, true) => format!(", {mx} on x"),
                    (true, false) => format!(", {my} on y"),
                    (false, false) => format!(", {mx} on x and {my} on y"),
                };
                format!("every {} must lie inside its {}{room}", a.name, b.name)
            } else {
                format!(
                    "every {} must be {} its {} along x and {} along y",
                    a.name,
                    relation(rx),
                    b.name,
                    relation(ry)
                )
            }
        }
        Decl::Fluent(f) => fact(f),
        Decl::Goal(f) => {
            let mut s = format!("the goal asks for {}", atom(&f.atom));
            if let Some(r) = &f.at {
                let _ = write!(s, " at {}", rect(r));
            }
            s
        }
        Decl::ConstraintRelation { a, rel, b } => {
            format!("{} must be {} {}", a.name, relation(rel), b.name)
        }
        Decl::ConstraintUnary { kind, label, bound } => match kind {
            UnaryKind::Duration => format!("{} must last {}", label.name, amount(bound.range)),
            UnaryKind::Release => format!("{} must start {}", label.name, time(bound.range)),
            UnaryKind::Deadline => format!("{} must end {}", label.name, time(bound.range)),
        },
        Decl::Space(..) | Decl::Object { .. } | Decl::Operator(_) => String::new(),
    }
}

/// A given fact: "cup1 is seen on table1 at `[10,20] × [5,15]`, using located(cup1) 1".
fn fact(f: &FluentDecl) -> String {
    let mut s = match (&f.at, f.atom.args.as_slice()) {
        (Some(r), [Term::Const(o), Term::Const(s)]) => {
            format!("{} is seen on {} at {}", o.name, s.name, rect(r))
        }
        _ => format!("{} holds", atom(&f.atom)),
    };
    if let Some(i) = &f.interval {
        let _ = write!(
            s,
            ", starting {} and ending {}",
            time(i.start.range),
            time(i.end.range)
        );
    }
    if !f.uses.is_empty() {
        let u: Vec<String> = f.uses.iter().map(usage).collect();
        let _ = write!(s, ", using {}", u.join(" and "));
    }
    s
}

fn usage(u: &ResourceUse) -> String {
    if u.args.is_empty() {
        format!("{} {}", u.resource.name, u.amount)
    } else {
        format!("{}({}) {}", u.resource.name, terms(&u.args), u.amount)
    }
}

fn atom(a: &Atom) -> String {
    format!("{}({})", a.predicate.name, terms(&a.args))
}

fn terms(ts: &[Term]) -> String {
    let names: Vec<String> = ts
        .iter()
        .map(|t| match t {
            Term::Const(i) => i.name.clone(),
            Term::Var(i) => format!("?{}", i.name),
        })
        .collect();
    names.join(", ")
}

/// `[x1,x2] × [y1,y2]` for exact corners, each corner's bound otherwise.
fn rect(r: &RectBounds) -> String {
    let side = |lo: &Option<Bound>, hi: &Option<Bound>| match (lo, hi) {
        (Some(l), Some(h)) if l.range.lo == l.range.hi && h.range.lo == h.range.hi => {
            format!("[{},{}]", l.range.lo, h.range.lo)
        }
        _ => format!("[{}, {}]", corner(lo), corner(hi)),
    };
    format!("{} × {}", side(&r.x1, &r.x2), side(&r.y1, &r.y2))
}

fn corner(b: &Option<Bound>) -> String {
    b.map_or_else(|| "any".to_string(), |b| amount(b.range))
}

/// `5` for `[5,5]`, `at least 5` for `[5,inf)`, the range otherwise.
fn amount(r: Range) -> String {
    if r.lo == r.hi {
        r.lo.to_string()
    } else if r.hi == INF {
        format!("at least {}", r.lo)
    } else {
        r.to_string()
    }
}

/// `at 5`, `at 5 or later`, `between 5 and 9`.
fn time(r: Range) -> String {
    if r.lo == r.hi {
        format!("at {}", r.lo)
    } else if r.hi == INF {
        format!("at {} or later", r.lo)
    } else {
        format!("between {} and {}", r.lo, r.hi)
    }
}

fn is(rel: &RelationExpr, want: Allen) -> bool {
    matches!(rel, RelationExpr::Atomic { rel, .. } if *rel == want)
}

/// The room a bounded `during` leaves on one axis: "at least 5 from each side"; empty
/// without bounds.
fn margins(rel: &RelationExpr) -> String {
    match rel {
        RelationExpr::Atomic { bounds, .. } => match bounds.as_slice() {
            [lo, hi] if lo.range == hi.range => format!("{} from each side", amount(lo.range)),
            [lo, hi] => format!(
                "{} from the low side and {} from the high side",
                amount(lo.range),
                amount(hi.range)
            ),
            _ => String::new(),
        },
        RelationExpr::Set { .. } => String::new(),
    }
}

/// `before[1,10]`, `{starts, during}` as written.
fn relation(rel: &RelationExpr) -> String {
    match rel {
        RelationExpr::Atomic { rel, bounds, .. } => {
            let b: String = bounds.iter().map(|b| b.range.to_string()).collect();
            format!("{rel}{b}")
        }
        RelationExpr::Set { members, .. } => {
            let m: Vec<String> = members.iter().map(|(a, _)| a.to_string()).collect();
            format!("{{{}}}", m.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::role;
    use crate::lang::{parser, Source};

    fn roles(text: &str) -> Vec<String> {
        let decls = parser::parse(&[Source::new("t.spl", text)]).expect("the snippet parses");
        decls.iter().map(role).collect()
    }

    #[test]
    fn each_line_says_what_it_asks_in_its_own_terms() {
        let r = roles(
            "horizon 100\nresource arm = 2\nresource located(?o) = 1\nsize cup [8,8] x [6,10]\n\
             spatial cup <d[1,inf)[1,inf), d> table\nspatial knife <before[2,4], during> fork\n\
             fluent h: holding(a) [[0,0],[5,inf)] uses arm 1\n\
             fluent s: on(c, t) at [1,9] x [2,8]\ngoal g: on(c, t)\n\
             constraint h before[1,inf) s\nconstraint duration h [3,5]\nconstraint deadline s [0,40]\n",
        );
        assert_eq!(
            r,
            [
                "every plan must end by time 100",
                "arm serves at most 2 at a time",
                "each located(?o) serves at most 1 at a time",
                "a cup measures 8 × [6,10]",
                "every cup must lie inside its table, at least 1 from each side on x",
                "every knife must be before[2,4] its fork along x and during along y",
                "holding(a) holds, starting at 0 and ending at 5 or later, using arm 1",
                "c is seen on t at [1,9] × [2,8]",
                "the goal asks for on(c, t)",
                "h must be before[1,inf) s",
                "h must last [3,5]",
                "s must end between 0 and 40",
            ]
        );
    }
}
