//! Whether a domain fits the messages: every name a message may carry (objects, concepts,
//! predicates, operators) within [`NAME_LEN`] bytes, every predicate and operator within
//! [`MAX_ARGS`] arguments, and no bounded support with more objects than one observation
//! carries ([`MAX_OBJECTS`]). `spatula serve` and `spatula-bridge` both refuse at start, through
//! [`check`], a domain that does not, naming the file and line of each declaration at fault:
//! a name cut short or a scene truncated by perception would otherwise go unnoticed.

use spatula_core::lang::ast::Span;
use spatula_core::model::{GroundAtom, ObjectId, Program};

use crate::limits::{MAX_ARGS, MAX_OBJECTS, NAME_LEN};

/// One declaration the messages cannot carry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fault {
    /// The file's name as given (`<input>` when not known).
    pub file: String,
    /// Line of the declaration, from 1.
    pub line: u32,
    /// Column, from 1.
    pub col: u32,
    /// What does not fit and why, e.g. ``object `cup…` is 40 bytes long, more than the 32 a
    /// message carries``.
    pub message: String,
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.col, self.message
        )
    }
}

/// The domain does not fit the messages: every fault, in the order of the files.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the domain does not fit the robot messages:\n{}", lines(.0))]
pub struct DoesNotFit(pub Vec<Fault>);

fn lines(faults: &[Fault]) -> String {
    let all: Vec<String> = faults.iter().map(|f| format!("  {f}")).collect();
    all.join("\n")
}

/// Checks that every message about `program` can carry what it must. `files` are the names of
/// the sources the program was read from, in order (for the file of each fault).
///
/// # Errors
/// [`DoesNotFit`] with every declaration at fault.
pub fn check<S: AsRef<str>>(program: &Program, files: &[S]) -> Result<(), DoesNotFit> {
    let mut found: Vec<(Span, String)> = Vec::new();
    let names = program
        .concepts
        .iter()
        .map(|c| ("concept", &c.name, c.span))
        .chain(program.objects.iter().map(|o| ("object", &o.name, o.span)))
        .chain(
            program
                .predicates
                .iter()
                .map(|p| ("predicate", &p.name, p.span)),
        )
        .chain(
            program
                .operators
                .iter()
                .map(|o| ("operator", &o.name, o.span)),
        );
    for (what, name, span) in names {
        if name.len() > NAME_LEN {
            found.push((
                span,
                format!(
                    "{what} `{name}` is {} bytes long, more than the {NAME_LEN} a message carries",
                    name.len()
                ),
            ));
        }
    }
    for p in program.predicates.iter().filter(|p| p.arity > MAX_ARGS) {
        found.push((
            p.span,
            format!(
                "predicate `{}` has {} arguments, more than the {MAX_ARGS} a goal message carries",
                p.name, p.arity
            ),
        ));
    }
    for o in program
        .operators
        .iter()
        .filter(|o| o.params.len() > MAX_ARGS)
    {
        found.push((
            o.span,
            format!(
                "operator `{}` has {} parameters, more than the {MAX_ARGS} arguments a planned \
                 action carries",
                o.name,
                o.params.len()
            ),
        ));
    }
    for (support, n) in crowded_supports(program) {
        let s = &program.objects[support.ix()];
        found.push((
            s.span,
            format!(
                "support `{}` has {n} objects on it (in fluents and goals), more than the \
                 {MAX_OBJECTS} an observation carries",
                s.name
            ),
        ));
    }
    if found.is_empty() {
        return Ok(());
    }
    found.sort_by_key(|(s, _)| (s.file, s.line, s.col));
    let file = |span: Span| {
        files
            .get(span.file as usize)
            .map_or_else(|| "<input>".to_string(), |f| f.as_ref().to_string())
    };
    Err(DoesNotFit(
        found
            .into_iter()
            .map(|(span, message)| Fault {
                file: file(span),
                line: span.line,
                col: span.col,
                message,
            })
            .collect(),
    ))
}

/// Bounded supports that more than [`MAX_OBJECTS`] objects may stand on (the distinct objects of
/// the fluents and goals `on(object, support)`), with how many.
fn crowded_supports(program: &Program) -> Vec<(ObjectId, usize)> {
    let mut on: Vec<Vec<ObjectId>> = vec![Vec::new(); program.objects.len()];
    let atoms = program
        .fluents
        .iter()
        .chain(&program.goals)
        .map(|f| &f.atom);
    for (o, s) in atoms.filter_map(|a: &GroundAtom| program.spatial_args(a)) {
        if program.is_bounded_support(s) && !on[s.ix()].contains(&o) {
            on[s.ix()].push(o);
        }
    }
    on.iter()
        .enumerate()
        .filter(|(_, objs)| objs.len() > MAX_OBJECTS)
        .map(|(s, objs)| (ObjectId(s as u32), objs.len()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_core::lang::{read, Source};

    const DOMAIN: &str = "horizon 1000\nspace 1000\nresource arm = 1\n\
        concept table support\nconcept cup\n\
        object table1 : table at [0,500] x [0,500]\n";

    fn faults(problem: &str) -> Vec<Fault> {
        let sources = [Source::new("d.spl", DOMAIN), Source::new("p.spl", problem)];
        let program = read(&sources).unwrap_or_else(|e| panic!("{e}"));
        match check(&program, &["d.spl", "p.spl"]) {
            Ok(()) => Vec::new(),
            Err(DoesNotFit(f)) => f,
        }
    }

    fn cups_on_table(n: usize) -> String {
        (0..n)
            .map(|i| {
                let x = 10 * i;
                // A layout holds one object of each concept per support.
                format!(
                    "concept k{i}\nobject c{i} : k{i}\n\
                     fluent f{i}: on(c{i}, table1) [[0,0],[1,inf)] at [{x},{}] x [0,5]\n",
                    x + 5
                )
            })
            .collect()
    }

    #[test]
    fn a_domain_that_fits_passes() {
        assert_eq!(faults(&cups_on_table(MAX_OBJECTS)), []);
    }

    #[test]
    fn a_long_object_name_is_refused_at_its_declaration() {
        let long = "c".repeat(NAME_LEN + 1);
        let f = faults(&format!("object cup1 : cup\nobject {long} : cup\n"));
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!((f[0].file.as_str(), f[0].line, f[0].col), ("p.spl", 2, 8));
        assert!(f[0].message.contains(&format!("object `{long}`")), "{f:?}");
        assert!(f[0].message.contains("33 bytes"), "{f:?}");
        // Exactly NAME_LEN bytes fit.
        assert_eq!(
            faults(&format!("object {} : cup\n", "c".repeat(NAME_LEN))),
            []
        );
    }

    #[test]
    fn too_many_arguments_are_refused() {
        let f = faults(
            "object cup1 : cup\n\
             operator wipe(?a, ?b, ?c, ?d, ?e)\n  duration [1, inf)\nend\n\
             goal g: clean(cup1, cup1, cup1, cup1, cup1)\n",
        );
        assert_eq!(f.len(), 2, "{f:?}");
        assert_eq!(f[0].line, 2, "{f:?}");
        assert!(
            f[0].message.contains("operator `wipe` has 5 parameters"),
            "{f:?}"
        );
        assert_eq!(f[1].line, 5, "{f:?}");
        assert!(
            f[1].message.contains("predicate `clean` has 5 arguments"),
            "{f:?}"
        );
    }

    #[test]
    fn a_crowded_support_is_refused_at_its_declaration() {
        let f = faults(&cups_on_table(MAX_OBJECTS + 1));
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!((f[0].file.as_str(), f[0].line), ("d.spl", 6), "{f:?}");
        assert!(
            f[0].message.contains("support `table1` has 33 objects"),
            "{f:?}"
        );
    }
}
