//! What every check reads: the program, the plan, its actions and fluents resolved to the
//! program's names (ground), and the violations found so far.

use spatula_lang::ast::Span;
use spatula_lang::model::{GroundAtom, ObjectId, OperatorId, PredicateId, Program};

use crate::doc::PlanDoc;
use crate::violation::{Line, Violation};

/// A plan's action resolved to the program: its operator and arguments.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroundAction {
    /// The operator.
    pub op: OperatorId,
    /// The arguments.
    pub args: Vec<ObjectId>,
}

/// The fluents (indices) an action's labels stand for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Assignment {
    /// One per `requires` label.
    pub requires: Vec<usize>,
    /// One per `achieves` label.
    pub achieves: Vec<usize>,
}

/// The shared state of one validation.
pub struct Ctx<'a> {
    /// The program.
    pub program: &'a Program,
    /// The plan.
    pub doc: &'a PlanDoc,
    files: &'a [String],
    /// Each action resolved, or `None` when its names are not the program's.
    pub acts: Vec<Option<GroundAction>>,
    /// Each fluent's atom, or `None` when its names are not the program's.
    pub atoms: Vec<Option<GroundAtom>>,
    /// For each fluent, the problem fluent (index into `program.fluents`) it is.
    pub problem: Vec<Option<usize>>,
    /// For each fluent, the action (index) whose effect it is.
    pub effect_of: Vec<Option<usize>>,
    /// For each action, the fluents chosen for its labels.
    pub chosen: Vec<Option<Assignment>>,
    /// Violations found so far.
    pub out: Vec<Violation>,
}

impl<'a> Ctx<'a> {
    /// Resolves the plan's names.
    pub fn new(program: &'a Program, doc: &'a PlanDoc, files: &'a [String]) -> Ctx<'a> {
        let mut cx = Ctx {
            program,
            doc,
            files,
            acts: Vec::new(),
            atoms: Vec::new(),
            problem: vec![None; doc.fluents.len()],
            effect_of: vec![None; doc.fluents.len()],
            chosen: vec![None; doc.actions.len()],
            out: Vec::new(),
        };
        if doc.horizon != program.horizon {
            cx.out.push(Violation::WrongHorizon {
                plan: doc.horizon,
                program: program.horizon,
            });
        }
        for a in &doc.actions {
            let g = cx.ground_action(a);
            cx.acts.push(g);
        }
        for f in &doc.fluents {
            let item = f.text();
            let args = cx.objects(&item, &f.args);
            let pred = program
                .predicates
                .iter()
                .position(|p| p.name == f.predicate && p.arity == f.args.len());
            if pred.is_none() {
                cx.out.push(Violation::UnknownPredicate {
                    fluent: item.clone(),
                });
            }
            cx.atoms.push(match (pred, args) {
                (Some(p), Some(args)) => Some(GroundAtom {
                    predicate: PredicateId(p as u32),
                    args,
                }),
                _ => None,
            });
        }
        cx
    }

    fn ground_action(&mut self, a: &crate::doc::ActionDoc) -> Option<GroundAction> {
        let item = a.text();
        let Some(op) = self.program.operators.iter().position(|o| o.name == a.name) else {
            self.out.push(Violation::UnknownOperator { action: item });
            return None;
        };
        let def = &self.program.operators[op];
        if def.params.len() != a.args.len() {
            self.out.push(Violation::WrongArity {
                action: item,
                expected: def.params.len(),
            });
            return None;
        }
        let args = self.objects(&item, &a.args)?;
        Some(GroundAction {
            op: OperatorId(op as u32),
            args,
        })
    }

    fn objects(&mut self, item: &str, names: &[String]) -> Option<Vec<ObjectId>> {
        let mut out = Vec::with_capacity(names.len());
        for n in names {
            match self.program.object(n) {
                Some(o) => out.push(o),
                None => {
                    self.out.push(Violation::UnknownObject {
                        item: item.to_string(),
                        name: n.clone(),
                    });
                    return None;
                }
            }
        }
        Some(out)
    }

    /// `file:line` of a span.
    pub fn line(&self, span: Span) -> Line {
        Line {
            file: self
                .files
                .get(span.file as usize)
                .cloned()
                .unwrap_or_else(|| format!("input {}", span.file + 1)),
            line: span.line,
        }
    }

    /// An object's name.
    pub fn name(&self, o: ObjectId) -> &'a str {
        &self.program.objects[o.ix()].name
    }

    /// `(object, support)` of fluent `i` when it is `on(object, support)` on a bounded support.
    pub fn on_bounded(&self, i: usize) -> Option<(ObjectId, ObjectId)> {
        let atom = self.atoms[i].as_ref()?;
        self.program
            .spatial_args(atom)
            .filter(|&(_, s)| self.program.is_bounded_support(s))
    }
}
