//! Causality: each action is an instance of its operator on the plan's fluents. For every
//! action, a small backtracking search picks a fluent for each `requires` and `achieves` label
//! (the same ground atom) such that the operator's relations and unary constraints hold on the
//! schedule; then one choice per action such that no fluent is the effect of two actions and
//! every fluent that is not the problem's is some action's effect.

use spatula_lang::model::{Arg, GroundAtom, ObjectId, OperatorDef, Part, UsageTemplate};

use crate::allen::{self, Ends};
use crate::ctx::{Assignment, Ctx};
use crate::violation::Violation;

/// Search steps allowed per action and for the choice among actions.
const STEPS: u64 = 200_000;
/// Choices kept per action.
const KEEP: usize = 16;

fn ground(args: &[Arg], binding: &[ObjectId]) -> Vec<ObjectId> {
    args.iter()
        .map(|a| match a {
            Arg::Const(c) => *c,
            Arg::Param(k) => binding[*k],
        })
        .collect()
}

/// `resource(args)` keys and amounts of usage templates, summed per key, sorted.
pub fn ground_uses(cx: &Ctx, uses: &[UsageTemplate], binding: &[ObjectId]) -> Vec<(String, i64)> {
    let mut out: Vec<(String, i64)> = Vec::new();
    for u in uses {
        let key = cx.program.usage_key(&spatula_lang::model::Usage {
            resource: u.resource,
            args: ground(&u.args, binding),
            amount: u.amount,
        });
        match out.iter_mut().find(|(k, _)| *k == key) {
            Some(e) => e.1 = e.1.saturating_add(u.amount),
            None => out.push((key, u.amount)),
        }
    }
    out.sort();
    out
}

fn uses_text(u: &[(String, i64)]) -> String {
    if u.is_empty() {
        return "nothing".into();
    }
    u.iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// One action's search: its operator, binding and the candidates of each label.
struct Search<'c> {
    def: &'c OperatorDef,
    this: (i64, i64),
    /// Requires first, then achieves: candidate fluents of each.
    candidates: Vec<Vec<usize>>,
    at: Vec<(i64, i64)>,
    steps: u64,
    found: Vec<Vec<usize>>,
}

impl Search<'_> {
    fn slot(&self, p: Part) -> Option<usize> {
        match p {
            Part::This => None,
            Part::Requires(k) => Some(k),
            Part::Achieves(k) => Some(self.def.requires.len() + k),
        }
    }

    fn interval(&self, p: Part, chosen: &[usize]) -> Option<(i64, i64)> {
        match self.slot(p) {
            None => Some(self.this),
            Some(s) => chosen.get(s).map(|&f| self.at[f]),
        }
    }

    /// Constraints that can be read with the first `n` slots chosen and that fail.
    fn broken(&self, chosen: &[usize], only_last: bool) -> Option<(String, String)> {
        let last = chosen.len().checked_sub(1);
        let touches = |p: Part| only_last && self.slot(p) == last;
        for (a, rel, b) in &self.def.relations {
            if only_last && !(touches(*a) || touches(*b)) {
                continue;
            }
            let (Some(ia), Some(ib)) = (self.interval(*a, chosen), self.interval(*b, chosen))
            else {
                continue;
            };
            if let Some(d) = allen::broken(rel, Ends { a: ia, b: ib }) {
                return Some((format!("{} {rel} {}", self.part(*a), self.part(*b)), d));
            }
        }
        for (kind, p, range) in &self.def.unary {
            if only_last && !touches(*p) {
                continue;
            }
            let Some(iv) = self.interval(*p, chosen) else {
                continue;
            };
            if !allen::unary_holds(*kind, iv, *range) {
                let (lo, hi) = allen::ends(*range);
                return Some((
                    format!(
                        "{} {} {}",
                        allen::unary_name(*kind),
                        self.part(*p),
                        allen::bounds_text(lo, hi)
                    ),
                    format!("it is scheduled at [{}, {}]", iv.0, iv.1),
                ));
            }
        }
        None
    }

    fn part(&self, p: Part) -> String {
        match p {
            Part::This => "this".into(),
            Part::Requires(k) => self.def.requires[k].label.clone(),
            Part::Achieves(k) => self.def.achieves[k].label.clone(),
        }
    }

    fn run(&mut self, chosen: &mut Vec<usize>) {
        if self.found.len() >= KEEP || self.steps >= STEPS {
            return;
        }
        self.steps += 1;
        if chosen.len() == self.candidates.len() {
            self.found.push(chosen.clone());
            return;
        }
        let slot = chosen.len();
        for k in 0..self.candidates[slot].len() {
            let f = self.candidates[slot][k];
            // One fluent is never two effects of one action.
            let n_req = self.def.requires.len();
            if slot >= n_req && chosen[n_req..].contains(&f) {
                continue;
            }
            chosen.push(f);
            if self.broken(chosen, true).is_none() {
                self.run(chosen);
            }
            chosen.pop();
        }
    }

    /// The full choice (ignoring constraints) that breaks the fewest constraints: its first
    /// broken one, for the message.
    fn explain(&mut self) -> Option<(String, String)> {
        let mut best: Option<(usize, (String, String))> = None;
        let mut idx = vec![0usize; self.candidates.len()];
        let mut steps = 0u64;
        loop {
            let chosen: Vec<usize> = idx
                .iter()
                .zip(&self.candidates)
                .map(|(&i, c)| c[i])
                .collect();
            let n = self.count_broken(&chosen);
            if let Some(b) = self.broken(&chosen, false) {
                if best.as_ref().is_none_or(|(m, _)| n < *m) {
                    best = Some((n, b));
                }
            }
            steps += 1;
            let mut k = 0;
            loop {
                if k == idx.len() || steps >= STEPS {
                    return best.map(|(_, b)| b);
                }
                idx[k] += 1;
                if idx[k] < self.candidates[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }

    fn count_broken(&self, chosen: &[usize]) -> usize {
        let rel = self.def.relations.iter().filter(|(a, rel, b)| {
            match (self.interval(*a, chosen), self.interval(*b, chosen)) {
                (Some(ia), Some(ib)) => !allen::holds(rel, Ends { a: ia, b: ib }),
                _ => false,
            }
        });
        let un = self.def.unary.iter().filter(|(kind, p, range)| {
            self.interval(*p, chosen)
                .is_some_and(|iv| !allen::unary_holds(*kind, iv, *range))
        });
        rel.count() + un.count()
    }
}

/// The valid choices of fluents for action `i`'s labels (requires then achieves), reporting why
/// there is none.
fn choices(cx: &mut Ctx, i: usize) -> Vec<Vec<usize>> {
    let Some(g) = cx.acts[i].clone() else {
        return Vec::new();
    };
    let def = &cx.program.operators[g.op.ix()];
    let a = &cx.doc.actions[i];
    let expected = ground_uses(cx, &def.uses, &g.args);
    let mut found = a.uses.clone();
    found.sort();
    if found != expected {
        cx.out.push(Violation::WrongUses {
            action: a.text(),
            expected: uses_text(&expected),
            found: uses_text(&found),
        });
    }
    let atom = |t: &spatula_lang::model::FluentTemplate| GroundAtom {
        predicate: t.predicate,
        args: ground(&t.args, &g.args),
    };
    let mut candidates = Vec::new();
    let mut missing = Vec::new();
    let parts = def
        .requires
        .iter()
        .map(|t| ("requires", t))
        .chain(def.achieves.iter().map(|t| ("achieves", t)));
    for (role, t) in parts {
        let want = atom(t);
        let c: Vec<usize> = (0..cx.doc.fluents.len())
            .filter(|&f| cx.atoms[f].as_ref() == Some(&want))
            .filter(|&f| role == "requires" || cx.problem[f].is_none())
            .collect();
        if c.is_empty() {
            missing.push(Violation::MissingPart {
                action: a.text(),
                role,
                label: t.label.clone(),
                atom: cx.program.atom_text(&want),
            });
        }
        candidates.push(c);
    }
    if !missing.is_empty() {
        cx.out.extend(missing);
        return Vec::new();
    }
    let mut s = Search {
        def,
        this: a.at,
        candidates,
        at: cx.doc.fluents.iter().map(|f| f.at).collect(),
        steps: 0,
        found: Vec::new(),
    };
    if let Some((constraint, detail)) = s.broken(&[], false) {
        // A constraint on `this` alone: no choice of fluents helps.
        cx.out.push(Violation::OperatorConstraint {
            action: a.text(),
            constraint,
            detail,
        });
        return Vec::new();
    }
    s.run(&mut Vec::new());
    if s.found.is_empty() {
        let (constraint, detail) = s.explain().unwrap_or_else(|| {
            (
                "its constraints".into(),
                "no choice of fluents meets them".into(),
            )
        });
        cx.out.push(Violation::OperatorConstraint {
            action: a.text(),
            constraint,
            detail,
        });
    }
    s.found
}

fn split(cx: &Ctx, i: usize, choice: &[usize]) -> Assignment {
    let n = cx.acts[i]
        .as_ref()
        .map_or(0, |g| cx.program.operators[g.op.ix()].requires.len());
    Assignment {
        requires: choice[..n].to_vec(),
        achieves: choice[n..].to_vec(),
    }
}

/// One choice per action: effects disjoint, every fluent that is not the problem's covered.
fn select(options: &[Vec<Assignment>], needed: &[bool], n_fluents: usize) -> Option<Vec<usize>> {
    fn go(
        k: usize,
        options: &[Vec<Assignment>],
        used: &mut Vec<bool>,
        pick: &mut Vec<usize>,
        needed: &[bool],
        steps: &mut u64,
    ) -> bool {
        *steps += 1;
        if *steps > STEPS {
            return false;
        }
        if k == options.len() {
            return needed.iter().zip(used.iter()).all(|(n, u)| !n || *u);
        }
        if options[k].is_empty() {
            pick.push(usize::MAX);
            if go(k + 1, options, used, pick, needed, steps) {
                return true;
            }
            pick.pop();
            return false;
        }
        for (j, o) in options[k].iter().enumerate() {
            if o.achieves.iter().any(|&f| used[f]) {
                continue;
            }
            for &f in &o.achieves {
                used[f] = true;
            }
            pick.push(j);
            if go(k + 1, options, used, pick, needed, steps) {
                return true;
            }
            pick.pop();
            for &f in &o.achieves {
                used[f] = false;
            }
        }
        false
    }
    let mut pick = Vec::new();
    let mut steps = 0;
    go(
        0,
        options,
        &mut vec![false; n_fluents],
        &mut pick,
        needed,
        &mut steps,
    )
    .then_some(pick)
}

/// Checks every action against its operator and that every fluent is supported.
pub fn check(cx: &mut Ctx) {
    let n = cx.doc.actions.len();
    let mut options: Vec<Vec<Assignment>> = Vec::with_capacity(n);
    for i in 0..n {
        let found = choices(cx, i);
        options.push(found.iter().map(|c| split(cx, i, c)).collect());
    }
    let needed: Vec<bool> = cx.problem.iter().map(Option::is_none).collect();
    let pick = select(&options, &needed, cx.doc.fluents.len()).unwrap_or_else(|| {
        // No choice covers everything: the first choice of each action, for the messages.
        options
            .iter()
            .map(|o| if o.is_empty() { usize::MAX } else { 0 })
            .collect()
    });
    let mut claims: Vec<Vec<usize>> = vec![Vec::new(); cx.doc.fluents.len()];
    for (i, &j) in pick.iter().enumerate() {
        let Some(a) = options[i].get(j) else {
            continue;
        };
        for &f in &a.achieves {
            claims[f].push(i);
        }
        cx.chosen[i] = Some(a.clone());
    }
    for (f, by) in claims.iter().enumerate() {
        if by.len() > 1 {
            cx.out.push(Violation::SharedEffect {
                fluent: cx.doc.fluents[f].text(),
                actions: by.iter().map(|&i| cx.doc.actions[i].text()).collect(),
            });
        }
        cx.effect_of[f] = by.first().copied();
        if by.is_empty() && cx.problem[f].is_none() {
            let fl = &cx.doc.fluents[f];
            cx.out.push(Violation::Unsupported {
                fluent: fl.text(),
                origin: fl.origin.clone(),
            });
        }
    }
    effect_uses(cx);
}

/// An effect uses at least what its operator's `achieves` line gives it.
fn effect_uses(cx: &mut Ctx) {
    let mut out = Vec::new();
    for (i, a) in cx.chosen.iter().enumerate() {
        let (Some(a), Some(g)) = (a, &cx.acts[i]) else {
            continue;
        };
        let def = &cx.program.operators[g.op.ix()];
        for (t, &f) in def.achieves.iter().zip(&a.achieves) {
            let fl = &cx.doc.fluents[f];
            for (key, amount) in ground_uses(cx, &t.uses, &g.args) {
                if !fl.uses.iter().any(|(k, n)| *k == key && *n >= amount) {
                    out.push(Violation::MissingUse {
                        fluent: fl.text(),
                        resource: key,
                        amount,
                    });
                }
            }
        }
    }
    cx.out.extend(out);
}
