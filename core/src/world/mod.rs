//! The planner's picture of the world while a robot runs: what holds now, what was last seen
//! on each bounded support, and the goals; and the problem to plan from it.
//!
//! Replanning starts from the world as it is now: what the robot has done is part of that
//! world (an action that succeeded has ended its preconditions and begun its effects), so a
//! new plan never undoes finished work, and an action still running is waited for before the
//! world is planned from again. Observations replace what was seen on their support; the
//! planner keeps its plan unless what is seen differs from what it expects by more than a
//! tolerance.

pub mod effects;

use crate::model::{Arg, FluentDef, GroundAtom, ObjectId, OperatorId, PredicateId, Program, Usage};
use crate::temporal::allen::{Range, INF};
use effects::Deletes;

/// An exact rectangle `[x1, x2, y1, y2]`.
pub type Rect = [i64; 4];

/// One object seen on a support.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Seen {
    /// The object.
    pub object: ObjectId,
    /// Its footprint on the support.
    pub rect: Rect,
}

/// How an observation differs from what the planner expected on its support.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Change {
    /// Objects seen farther than the tolerance from where they were expected.
    pub moved: Vec<ObjectId>,
    /// Objects seen that were not expected there.
    pub appeared: Vec<ObjectId>,
    /// Objects expected there and not seen.
    pub vanished: Vec<ObjectId>,
}

impl Change {
    /// Nothing that matters changed.
    pub fn is_empty(&self) -> bool {
        self.moved.is_empty() && self.appeared.is_empty() && self.vanished.is_empty()
    }
}

/// `predicate(args)` by names, checked against the domain of `program`.
pub fn atom(program: &Program, predicate: &str, args: &[&str]) -> Result<GroundAtom, WorldError> {
    let pred = program
        .predicates
        .iter()
        .position(|p| p.name == predicate && p.arity == args.len())
        .ok_or_else(|| WorldError::UnknownPredicate(predicate.to_string(), args.len()))?;
    let args = args
        .iter()
        .map(|a| {
            program
                .object(a)
                .ok_or_else(|| WorldError::UnknownObject(a.to_string()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(GroundAtom {
        predicate: PredicateId(pred as u32),
        args,
    })
}

/// The world model.
#[derive(Clone, Debug)]
pub struct World {
    base: Program,
    deletes: Deletes,
    /// What holds now, but for placements on bounded supports.
    facts: Vec<GroundAtom>,
    /// What is on each bounded support: (support, objects).
    seen: Vec<(ObjectId, Vec<Seen>)>,
    /// Goals by id.
    goals: Vec<(u64, GroundAtom)>,
    /// Objects an action took off a support and nothing put anywhere since (held), each with
    /// the placement it left: it is to be put back there unless a goal says where it goes
    /// (a fact that holds now may end at any time in the problem, so without a goal the plan
    /// could leave an object in the gripper for ever).
    taken: Vec<(ObjectId, GroundAtom)>,
    /// By predicate: the first operator effect of it (operator, effect) with as many arguments
    /// as the predicate has, whose usages a fluent of it has ([`World::usage_into`]); looked
    /// up, not searched for, at every observation and refill.
    first_effect: Vec<Option<(usize, usize)>>,
    /// The usages of the objects seen and of each fact, kept from observation to observation
    /// ([`World::replace_seen`]).
    scratch: (Vec<Usage>, Vec<Usage>),
}

/// A goal refers to an object or predicate the domain does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WorldError {
    /// No such object.
    #[error("unknown object `{0}`")]
    UnknownObject(String),
    /// No such predicate with that many arguments.
    #[error("unknown predicate `{0}` with {1} argument(s)")]
    UnknownPredicate(String, usize),
    /// `on(x, s)` on something that is not a bounded support, from an observation.
    #[error("`{0}` is not a bounded support")]
    NotABoundedSupport(String),
}

impl World {
    /// The world a program's problem describes (its fluents as what holds now, its goals).
    pub fn new(program: &Program) -> World {
        let mut w = World {
            base: program.clone(),
            deletes: Deletes::of(program),
            facts: Vec::new(),
            seen: Vec::new(),
            goals: Vec::new(),
            taken: Vec::new(),
            first_effect: first_effects(program),
            scratch: (Vec::new(), Vec::new()),
        };
        for f in &program.fluents {
            match (program.spatial_args(&f.atom), &f.at) {
                (Some((obj, s)), Some(at)) if program.is_bounded_support(s) => {
                    let rect = [at[0].lo, at[1].lo, at[2].lo, at[3].lo];
                    w.support_mut(s).push(Seen { object: obj, rect });
                }
                _ => w.facts.push(f.atom.clone()),
            }
        }
        for (i, g) in program.goals.iter().enumerate() {
            w.goals.push((i as u64, g.atom.clone()));
        }
        w
    }

    /// The program the world was made from.
    pub fn program(&self) -> &Program {
        &self.base
    }

    fn support_mut(&mut self, s: ObjectId) -> &mut Vec<Seen> {
        if let Some(i) = self.seen.iter().position(|(k, _)| *k == s) {
            return &mut self.seen[i].1;
        }
        self.seen.push((s, Vec::new()));
        self.seen.sort_by_key(|(k, _)| *k);
        let i = self.seen.iter().position(|(k, _)| *k == s).unwrap_or(0);
        &mut self.seen[i].1
    }

    /// What is on support `s`, as expected now.
    pub fn on_support(&self, s: ObjectId) -> &[Seen] {
        self.seen
            .iter()
            .find(|(k, _)| *k == s)
            .map_or(&[], |(_, v)| v.as_slice())
    }

    /// The current goals.
    pub fn goals(&self) -> &[(u64, GroundAtom)] {
        &self.goals
    }

    /// What holds now, placements on bounded supports aside.
    pub fn facts(&self) -> &[GroundAtom] {
        &self.facts
    }

    /// How what was seen on `support` differs from what is expected there, by more than
    /// `tolerance` on any corner. Changes nothing.
    pub fn compare(&self, support: ObjectId, seen: &[Seen], tolerance: i64) -> Change {
        let before = self.on_support(support);
        let mut change = Change::default();
        for s in seen {
            match before.iter().find(|b| b.object == s.object) {
                Some(b)
                    if b.rect
                        .iter()
                        .zip(&s.rect)
                        .any(|(x, y)| (x - y).abs() > tolerance) =>
                {
                    change.moved.push(s.object)
                }
                Some(_) => {}
                None => change.appeared.push(s.object),
            }
        }
        for b in before {
            if !seen.iter().any(|s| s.object == b.object) {
                change.vanished.push(b.object);
            }
        }
        change
    }

    /// Takes in what was seen on `support` (it replaces what was seen there before) and says
    /// how it differs from what was expected, by more than `tolerance` on any corner.
    pub fn observe(
        &mut self,
        support: ObjectId,
        seen: Vec<Seen>,
        tolerance: i64,
    ) -> Result<Change, WorldError> {
        let change = self.compare(support, &seen, tolerance);
        self.replace_seen(support, seen)?;
        Ok(change)
    }

    /// As [`observe`](Self::observe), without saying how it differs: for a caller that
    /// compared already ([`compare`](Self::compare)).
    pub fn replace_seen(&mut self, support: ObjectId, seen: Vec<Seen>) -> Result<(), WorldError> {
        if !self.base.is_bounded_support(support) {
            return Err(WorldError::NotABoundedSupport(
                self.base.objects[support.ix()].name.clone(),
            ));
        }
        // An object seen here is nowhere else: it left its other supports, and every fact that
        // competes with its being here for a unit resource (being held: `located(x)`) is over.
        let Some(on) = self.base.on else {
            return Err(WorldError::UnknownPredicate("on".into(), 2));
        };
        // The usages of being here, of all the objects seen, and of each fact, in buffers kept
        // from observation to observation: a fact that competes with one object's is over,
        // so the facts are gone through once.
        let (mut here, mut theirs) = std::mem::take(&mut self.scratch);
        let mut n = 0;
        for s in &seen {
            let obj = s.object;
            for (k, v) in self.seen.iter_mut() {
                if *k != support {
                    v.retain(|x| x.object != obj);
                }
            }
            n = self.usage_at(on, &[obj, support], &mut here, n);
        }
        if n > 0 {
            let mut facts = std::mem::take(&mut self.facts);
            facts.retain(|f| !self.competes(f, &here[..n], &mut theirs));
            self.facts = facts;
        }
        self.scratch = (here, theirs);
        self.taken
            .retain(|(o, _)| !seen.iter().any(|x| x.object == *o));
        *self.support_mut(support) = seen;
        Ok(())
    }

    /// A placement given by names (`object` put on `support` at `rect`), as
    /// [`World::action_succeeded`] takes it; `None` if either is no object of the program.
    pub fn placement(
        &self,
        object: &str,
        support: &str,
        rect: Rect,
    ) -> Option<(ObjectId, ObjectId, Rect)> {
        Some((self.base.object(object)?, self.base.object(support)?, rect))
    }

    /// Records that the ground action `op(args)` succeeded; `placed` gives the rectangle of
    /// each object it put on a bounded support (its planned placement).
    pub fn action_succeeded(
        &mut self,
        op: OperatorId,
        args: &[ObjectId],
        placed: &[(ObjectId, ObjectId, Rect)],
    ) {
        let Some(def) = self.base.operators.get(op.ix()) else {
            return;
        };
        if args.len() != def.params.len() {
            return; // not a ground action of this operator: nothing is known to have changed
        }
        let ground = |t: &[Arg]| -> Vec<ObjectId> {
            t.iter()
                .map(|a| match a {
                    Arg::Const(c) => *c,
                    Arg::Param(k) => args[*k],
                })
                .collect()
        };
        let mut removed = Vec::new();
        let mut added = Vec::new();
        for (k, t) in def.requires.iter().enumerate() {
            if self.deletes.ends[op.ix()].get(k).copied().unwrap_or(false) {
                removed.push(GroundAtom {
                    predicate: t.predicate,
                    args: ground(&t.args),
                });
            }
        }
        for t in &def.achieves {
            added.push(GroundAtom {
                predicate: t.predicate,
                args: ground(&t.args),
            });
        }
        for atom in &removed {
            if let Some((obj, _)) = self.base.spatial_args(atom) {
                let put = added
                    .iter()
                    .any(|a| self.base.spatial_args(a).is_some_and(|(o, _)| o == obj));
                if !put {
                    self.taken.retain(|(o, _)| *o != obj);
                    self.taken.push((obj, atom.clone()));
                }
            }
        }
        for atom in &added {
            if let Some((obj, _)) = self.base.spatial_args(atom) {
                self.taken.retain(|(o, _)| *o != obj);
            }
        }
        for atom in removed {
            match self.base.spatial_args(&atom) {
                Some((obj, s)) if self.base.is_bounded_support(s) => {
                    self.support_mut(s).retain(|x| x.object != obj);
                }
                _ => self.facts.retain(|f| *f != atom),
            }
        }
        for atom in added {
            match self.base.spatial_args(&atom) {
                Some((obj, s)) if self.base.is_bounded_support(s) => {
                    let rect = placed
                        .iter()
                        .find(|(o, sup, _)| *o == obj && *sup == s)
                        .map(|(_, _, r)| *r);
                    if let Some(rect) = rect {
                        let v = self.support_mut(s);
                        v.retain(|x| x.object != obj);
                        v.push(Seen { object: obj, rect });
                    }
                }
                _ => {
                    if !self.facts.contains(&atom) {
                        self.facts.push(atom);
                    }
                }
            }
        }
    }

    /// Adds (or replaces) goal `id`.
    pub fn add_goal(&mut self, id: u64, atom: GroundAtom) {
        self.goals.retain(|(g, _)| *g != id);
        self.goals.push((id, atom));
    }

    /// Withdraws goal `id`; false if there was none.
    pub fn withdraw_goal(&mut self, id: u64) -> bool {
        let before = self.goals.len();
        self.goals.retain(|(g, _)| *g != id);
        self.goals.len() != before
    }

    /// `predicate(args)` by names, checked against the domain.
    pub fn atom(&self, predicate: &str, args: &[&str]) -> Result<GroundAtom, WorldError> {
        atom(&self.base, predicate, args)
    }

    /// The usage a fluent of `predicate(args)` has, written over `uses` (the buffers of the
    /// usages there kept): that of the first operator effect with its predicate (a place's
    /// `on(?obj, ?loc) uses located(?obj) 1`), ground with its arguments.
    fn usage_into(&self, predicate: PredicateId, args: &[ObjectId], uses: &mut Vec<Usage>) {
        let n = self.usage_at(predicate, args, uses, 0);
        uses.truncate(n);
    }

    /// As [`usage_into`](Self::usage_into), written over `uses` from slot `from` on (the slots
    /// after those written are left as they are); returns the end of those written.
    fn usage_at(
        &self,
        predicate: PredicateId,
        args: &[ObjectId],
        uses: &mut Vec<Usage>,
        from: usize,
    ) -> usize {
        let mut n = from;
        let looked_up = self
            .first_effect
            .get(predicate.ix())
            .copied()
            .flatten()
            .map(|(op, e)| &self.base.operators[op].achieves[e])
            .filter(|t| t.args.len() == args.len());
        // An atom of another arity than its predicate's: searched for, as the look-up has not.
        let effect = looked_up.or_else(|| {
            self.base
                .operators
                .iter()
                .flat_map(|op| &op.achieves)
                .find(|t| t.predicate == predicate && t.args.len() == args.len())
        });
        if let Some(t) = effect {
            // The object a parameter of the effect is bound to (its last place wins).
            let bound = |k: usize| {
                t.args
                    .iter()
                    .zip(args)
                    .rev()
                    .find_map(|(a, v)| (*a == Arg::Param(k)).then_some(*v))
            };
            let value = |a: &Arg| match a {
                Arg::Const(c) => Some(*c),
                Arg::Param(k) => bound(*k),
            };
            for u in &t.uses {
                if u.args.iter().any(|a| value(a).is_none()) {
                    continue;
                }
                if n == uses.len() {
                    uses.push(Usage {
                        resource: u.resource,
                        args: Vec::new(),
                        amount: u.amount,
                    });
                }
                let slot = &mut uses[n];
                slot.resource = u.resource;
                slot.amount = u.amount;
                slot.args.clear();
                slot.args.extend(u.args.iter().filter_map(value));
                n += 1;
            }
        }
        n
    }

    /// Whether fact `f` uses a unit-capacity resource instance that `usage` uses too (its own
    /// usages written in `buffer`).
    fn competes(&self, f: &GroundAtom, usage: &[Usage], buffer: &mut Vec<Usage>) -> bool {
        let n = self.usage_at(f.predicate, &f.args, buffer, 0);
        buffer[..n].iter().any(|u| {
            self.base.resources[u.resource.ix()].capacity == 1
                && usage
                    .iter()
                    .any(|v| v.resource == u.resource && v.args == u.args)
        })
    }

    /// The problem to plan from now: the domain, what holds now (from time 0 of the new plan),
    /// what is seen on each support (as observations), and the goals.
    pub fn problem(&self) -> Program {
        let mut p = self.base.clone();
        self.refill_problem(&mut p);
        p
    }

    /// Writes the problem to plan from now over `p`, a problem this world made before
    /// ([`World::problem`]): its domain stays as it is (nothing in the world changes it), and
    /// what holds now, what is seen and the goals are written over the last ones, their buffers
    /// kept (labels, arguments, usages). A planner that replans at every observation keeps one
    /// problem: it neither copies the domain nor allocates the problem's fluents each time.
    pub fn refill_problem(&self, p: &mut Program) {
        debug_assert!(
            p.objects.len() == self.base.objects.len()
                && p.operators.len() == self.base.operators.len(),
            "a problem of another domain"
        );
        p.constraints.clear();
        let (from_now, until_any) = (Range::exact(0), Range::new(1, INF));
        let mut k = 0;
        for (i, f) in self.facts.iter().enumerate() {
            let atom = (f.predicate, f.args.as_slice());
            let def = write_fluent(&mut p.fluents, k, ("now", Tail::Number(i as u64)), atom);
            (def.start, def.end, def.at) = (from_now, until_any, None);
            self.usage_into(f.predicate, &f.args, &mut def.uses);
            k += 1;
        }
        let Some(on) = self.base.on else {
            p.fluents.truncate(k);
            p.goals.clear();
            return;
        };
        for (s, objects) in &self.seen {
            for o in objects {
                let args = [o.object, *s];
                let name = &self.base.objects[o.object.ix()].name;
                let def = write_fluent(&mut p.fluents, k, ("seen_", Tail::Name(name)), (on, &args));
                let at = o.rect.map(Range::exact);
                (def.start, def.end, def.at) = (from_now, until_any, Some(at));
                self.usage_into(on, &args, &mut def.uses);
                k += 1;
            }
        }
        p.fluents.truncate(k);
        let any = Range::new(0, INF);
        let mut k = 0;
        for (id, g) in &self.goals {
            // A placement goal already true of what is seen needs no plan: the object is an
            // observation like any other (and re-placed if it breaks the layout).
            if self.goal_holds(g) {
                continue;
            }
            let atom = (g.predicate, g.args.as_slice());
            let def = write_fluent(&mut p.goals, k, ("goal", Tail::Number(*id)), atom);
            (def.start, def.end, def.at) = (any, any, None);
            def.uses.clear();
            k += 1;
        }
        // An object taken off a support goes back there, unless a goal says where it goes.
        for (obj, atom) in self.to_put_back() {
            let name = &self.base.objects[obj.ix()].name;
            let args = (atom.predicate, atom.args.as_slice());
            let def = write_fluent(&mut p.goals, k, ("back_", Tail::Name(name)), args);
            (def.start, def.end, def.at) = (any, any, None);
            def.uses.clear();
            k += 1;
        }
        p.goals.truncate(k);
    }

    /// The objects an action took off a support and nothing has put anywhere since, each with
    /// the placement it left (the plan puts them back there unless a goal says otherwise).
    pub fn taken(&self) -> &[(ObjectId, GroundAtom)] {
        &self.taken
    }

    /// Whether every goal holds in the world as it is (a placement goal holds when its object
    /// is seen on its support).
    /// (Nor is an object taken off a support left held: see [`World::taken`].)
    pub fn goals_hold(&self) -> bool {
        self.goals.iter().all(|(_, g)| self.goal_holds(g)) && self.to_put_back().next().is_none()
    }

    /// The objects taken off a support that no goal places, and not back yet.
    fn to_put_back(&self) -> impl Iterator<Item = (ObjectId, &GroundAtom)> + '_ {
        self.taken.iter().filter_map(|(obj, atom)| {
            let placed_by_goal = self
                .goals
                .iter()
                .any(|(_, g)| self.base.spatial_args(g).is_some_and(|(o, _)| o == *obj));
            (!placed_by_goal && !self.goal_holds(atom)).then_some((*obj, atom))
        })
    }

    fn goal_holds(&self, g: &GroundAtom) -> bool {
        match self.base.spatial_args(g) {
            Some((obj, s)) if self.base.is_bounded_support(s) => {
                self.on_support(s).iter().any(|x| x.object == obj)
            }
            _ => self.facts.contains(g),
        }
    }
}

/// By predicate, the first operator effect of it with as many arguments as the predicate has
/// (see [`World::usage_into`]).
fn first_effects(program: &Program) -> Vec<Option<(usize, usize)>> {
    let mut first = vec![None; program.predicates.len()];
    for (o, op) in program.operators.iter().enumerate() {
        for (e, t) in op.achieves.iter().enumerate() {
            let arity = program.predicates.get(t.predicate.ix()).map(|p| p.arity);
            if let Some(slot) = first.get_mut(t.predicate.ix()) {
                if slot.is_none() && arity == Some(t.args.len()) {
                    *slot = Some((o, e));
                }
            }
        }
    }
    first
}

/// What follows a label's prefix: `now3`, `seen_fork1`.
#[derive(Clone, Copy)]
enum Tail<'a> {
    Number(u64),
    Name(&'a str),
}

/// `prefix` and `tail` written over `label` (its buffer kept), unless it says that already: a
/// problem refilled keeps most of its labels (no formatting machinery either way).
fn write_label(label: &mut String, prefix: &str, tail: Tail<'_>) {
    let mut digits = [0u8; 20];
    let tail = match tail {
        Tail::Name(name) => name,
        Tail::Number(mut n) => {
            let mut at = digits.len();
            loop {
                at -= 1;
                digits[at] = b'0' + (n % 10) as u8;
                n /= 10;
                if n == 0 {
                    break;
                }
            }
            // ASCII digits.
            std::str::from_utf8(&digits[at..]).unwrap_or_default()
        }
    };
    let same = label.len() == prefix.len() + tail.len()
        && label.starts_with(prefix)
        && label.ends_with(tail);
    if !same {
        label.clear();
        label.push_str(prefix);
        label.push_str(tail);
    }
}

/// Entry `k` of `list` (appended when `k` is its length), with its label (`prefix` and `tail`)
/// and `atom` written over what it held, the buffers of its label and arguments kept; the rest
/// is the caller's to write (its bounds, placement and usages).
fn write_fluent<'l>(
    list: &'l mut Vec<FluentDef>,
    k: usize,
    (prefix, tail): (&str, Tail<'_>),
    (predicate, args): (PredicateId, &[ObjectId]),
) -> &'l mut FluentDef {
    if k == list.len() {
        list.push(FluentDef {
            label: String::new(),
            atom: GroundAtom {
                predicate,
                args: Vec::new(),
            },
            start: Range::exact(0),
            end: Range::exact(0),
            at: None,
            uses: Vec::new(),
            span: Default::default(),
        });
    }
    let def = &mut list[k];
    write_label(&mut def.label, prefix, tail);
    def.atom.predicate = predicate;
    def.atom.args.clear();
    def.atom.args.extend_from_slice(args);
    def.span = Default::default();
    def
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};
    use crate::plan::{plan, Options, Outcome, Plan};

    fn program(files: &[(&str, &str)]) -> Program {
        let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
        read(&sources).unwrap()
    }

    fn exp1() -> Program {
        program(&[
            ("g5.spl", include_str!("../../../examples/domains/g5.spl")),
            (
                "layout-right.spl",
                include_str!("../../../examples/domains/layout-right.spl"),
            ),
            (
                "exp1.spl",
                include_str!("../../../examples/domains/exp1.spl"),
            ),
        ])
    }

    fn plan_of(p: &Program) -> Plan {
        match plan(p, &Options::default()).outcome {
            Outcome::Plan(plan) => plan,
            other => panic!("expected a plan, got {other:?}"),
        }
    }

    /// Runs every action of the plan in order, as a controller that always succeeds would.
    fn execute(world: &mut World, plan: &Plan) {
        let p = world.program().clone();
        for a in &plan.actions {
            let placed: Vec<(ObjectId, ObjectId, Rect)> = plan
                .placements
                .iter()
                .filter(|pl| {
                    a.name == "place"
                        && a.args.first() == Some(&pl.object)
                        && a.args.get(1) == Some(&pl.support)
                })
                .filter_map(|pl| Some((p.object(&pl.object)?, p.object(&pl.support)?, pl.rect)))
                .collect();
            world.action_succeeded(a.op, &a.objects, &placed);
        }
    }

    #[test]
    fn the_problem_of_a_fresh_world_plans_like_the_files() {
        let p = exp1();
        let world = World::new(&p);
        let direct = plan_of(&p);
        let again = plan_of(&world.problem());
        let names = |pl: &Plan| {
            pl.actions
                .iter()
                .map(|a| format!("{}{:?}", a.name, a.args))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&direct), names(&again));
    }

    #[test]
    fn after_executing_the_plan_the_goals_hold_and_nothing_is_left_to_do() {
        let p = exp1();
        let mut world = World::new(&p);
        assert!(!world.goals_hold());
        let first = plan_of(&world.problem());
        execute(&mut world, &first);
        assert!(world.goals_hold());
        let table1 = p.object("table1").unwrap();
        assert_eq!(
            world.on_support(table1).len(),
            3,
            "fork, knife and cup on the table"
        );
        assert!(
            world.facts().is_empty(),
            "nothing held, nothing on the tray: {:?}",
            world.facts()
        );
        let rest = plan_of(&world.problem());
        assert!(
            rest.actions.is_empty(),
            "a finished world needs no action: {:?}",
            rest.actions
        );
    }

    #[test]
    fn a_label_is_written_over_unless_it_says_so_already() {
        let mut label = String::from("seen_knife1");
        for (prefix, tail, want) in [
            ("now", Tail::Number(0), "now0"),
            ("now", Tail::Number(10), "now10"),
            ("goal", Tail::Number(u64::MAX), "goal18446744073709551615"),
            ("seen_", Tail::Name("fork1"), "seen_fork1"),
            ("seen_", Tail::Name("fork1"), "seen_fork1"),
            ("back_", Tail::Name(""), "back_"),
            ("now", Tail::Number(1), "now1"),
            ("now1", Tail::Number(1), "now11"),
        ] {
            write_label(&mut label, prefix, tail);
            assert_eq!(label, want);
        }
    }

    #[test]
    fn a_problem_written_over_is_the_problem_made_afresh() {
        let p = exp1();
        let mut world = World::new(&p);
        let mut kept = world.problem();
        let first = plan_of(&kept);
        let mut head = first.clone();
        head.actions.truncate(3);
        execute(&mut world, &head);
        assert_ne!(kept, world.problem(), "the world moved on");
        world.refill_problem(&mut kept);
        assert_eq!(kept, world.problem());
    }

    #[test]
    fn half_way_replanning_never_redoes_finished_work() {
        let p = exp1();
        let mut world = World::new(&p);
        let first = plan_of(&world.problem());
        // The cup to the tray, then one utensil picked and placed.
        let done = 3;
        let moved = first.actions[1].args[0].clone();
        assert_eq!(
            first.actions[2].args[0], moved,
            "pick and place of one object: {:?}",
            first.actions
        );
        let mut head = first.clone();
        head.actions.truncate(done);
        execute(&mut world, &head);
        let rest = plan_of(&world.problem());
        assert_eq!(rest.actions.len(), first.actions.len() - done);
        assert!(
            !rest.actions.iter().any(|a| a.args.first() == Some(&moved)),
            "{moved} is not moved again"
        );
    }

    #[test]
    fn an_observation_within_tolerance_changes_nothing_and_a_moved_object_is_reported() {
        let p = exp1();
        let mut world = World::new(&p);
        let table1 = p.object("table1").unwrap();
        let fork = p.object("fork1").unwrap();
        let knife = p.object("knife1").unwrap();
        let seen = vec![
            Seen {
                object: fork,
                rect: [24, 28, 11, 27],
            },
            Seen {
                object: knife,
                rect: [32, 36, 10, 26],
            },
        ];
        assert!(world.observe(table1, seen, 1).unwrap().is_empty());
        let moved = vec![Seen {
            object: fork,
            rect: [20, 24, 10, 26],
        }];
        let change = world.observe(table1, moved, 1).unwrap();
        assert_eq!(change.moved, vec![fork]);
        assert_eq!(change.vanished, vec![knife]);
    }

    #[test]
    fn an_object_seen_on_the_table_is_no_longer_held() {
        let p = exp1();
        let mut world = World::new(&p);
        let table1 = p.object("table1").unwrap();
        let cup = p.object("cup1").unwrap();
        assert_eq!(world.facts().len(), 1);
        let mut seen = world.on_support(table1).to_vec();
        seen.push(Seen {
            object: cup,
            rect: [26, 32, 13, 19],
        });
        let change = world.observe(table1, seen, 0).unwrap();
        assert_eq!(change.appeared, vec![cup]);
        assert!(world.facts().is_empty());
    }

    #[test]
    fn an_object_left_held_by_a_pick_is_put_back_by_the_next_plan() {
        let p = exp1();
        let mut world = World::new(&p);
        let first = plan_of(&world.problem());
        // Done up to the pick of the second utensil: it is in the gripper, its place not done.
        let k = first
            .actions
            .iter()
            .rposition(|a| a.name == "pick" && a.args[1] == "table1")
            .expect("a utensil picked from the table");
        let held = first.actions[k].args[0].clone();
        let mut head = first.clone();
        head.actions.truncate(k + 1);
        execute(&mut world, &head);
        assert_eq!(world.taken().len(), 1, "{held} taken off table1");
        assert!(!world.goals_hold(), "{held} is still held");
        let rest = plan_of(&world.problem());
        let first_rest = &rest.actions[0];
        assert_eq!(
            (first_rest.name.as_str(), first_rest.args[0].as_str()),
            ("place", held.as_str()),
            "the held object is put down before anything is picked: {:?}",
            rest.actions
        );
        execute(&mut world, &rest);
        assert!(world.taken().is_empty());
        assert!(world.goals_hold());
    }
}
