//! The session and its journal ([`crate::serve::journal`]): what it writes, and how a session
//! takes over the journal of the planner before it.

use spatula_core::model::{ObjectId, OperatorId, Program};
use spatula_core::plan::output::extract::PlanAction;
use spatula_core::plan::Plan;

use super::{Current, Session};
use crate::serve::journal::{Goal, Journal, JournalPlan, Put, Step};

/// A plan's action as a journal step.
pub(super) fn step_of(a: &PlanAction) -> Step {
    Step {
        op: a.name.clone(),
        args: a.args.clone(),
        at: a.at,
        put: a.puts.as_ref().map(|p| Put {
            object: p.object.clone(),
            support: p.support.clone(),
            rect: p.rect,
        }),
    }
}

/// A ground action: its operator, its objects, and where it puts an object down.
type Ground = (
    OperatorId,
    Vec<ObjectId>,
    Vec<(ObjectId, ObjectId, [i64; 4])>,
);

/// A step's operator, objects and placement in `program`, or why it is not of its domain.
fn resolve(program: &Program, s: &Step) -> Result<Ground, String> {
    let op = program
        .operators
        .iter()
        .position(|o| o.name == s.op)
        .ok_or_else(|| format!("unknown operator `{}`", s.op))?;
    let object = |n: &str| {
        program
            .object(n)
            .ok_or_else(|| format!("unknown object `{n}` in {}", s.op))
    };
    let objects = s
        .args
        .iter()
        .map(|a| object(a))
        .collect::<Result<Vec<_>, _>>()?;
    let placed = match &s.put {
        Some(p) => vec![(object(&p.object)?, object(&p.support)?, p.rect)],
        None => Vec::new(),
    };
    Ok((OperatorId(op as u32), objects, placed))
}

/// A journal step as a plan's action (enough of it to follow its execution).
fn action_of(program: &Program, s: &Step) -> Result<PlanAction, String> {
    let (op, objects, _) = resolve(program, s)?;
    Ok(PlanAction {
        // Read from the journal: in no network of this planner.
        node: spatula_core::plan::net::ids::NodeId::default(),
        op,
        objects,
        name: s.op.clone(),
        args: s.args.clone(),
        start: (s.at.0, s.at.0),
        end: (s.at.1, s.at.1),
        uses: Vec::new(),
        at: s.at,
        puts: s
            .put
            .as_ref()
            .map(|p| spatula_core::plan::output::extract::Put {
                object: p.object.clone(),
                support: p.support.clone(),
                rect: p.rect,
            }),
    })
}

impl Session {
    /// Whether something the journal holds changed since [`journal_written`](Self::journal_written).
    pub fn journal_due(&self) -> bool {
        self.journal_due
    }

    /// The journal has been written as [`journal`](Self::journal) gave it.
    pub fn journal_written(&mut self) {
        self.journal_due = false;
    }

    /// What the journal holds now: the actions done, the goals, and the plans whose actions
    /// control may still report on (the current one, and any with an action running).
    pub fn journal(&self) -> Journal {
        let program = self.world.program();
        let goals = self
            .world
            .goals()
            .iter()
            .map(|(id, atom)| Goal {
                id: *id,
                predicate: program.predicates[atom.predicate.ix()].name.clone(),
                args: atom
                    .args
                    .iter()
                    .map(|o| program.objects[o.ix()].name.clone())
                    .collect(),
            })
            .collect();
        let plans = self
            .earlier
            .iter()
            .filter(|c| c.running.is_some())
            .chain(&self.current)
            .map(|c| JournalPlan {
                incarnation: c.incarnation,
                id: c.id,
                running: c.running,
                done: c.done.clone(),
                actions: c.plan.actions.iter().map(step_of).collect(),
            })
            .collect();
        Journal {
            fingerprint: self.fingerprint,
            incarnation: self.incarnation,
            done: self.done_steps.clone(),
            goals,
            plans,
        }
    }

    /// Takes over the journal of the planner before this one, before the first plan: the
    /// actions it saw done are replayed on the problem file's world (what the arm holds, what
    /// is on the unbounded supports), its goals replace the problem's, and its plans are kept
    /// so that control's word on them is understood: an action that was running when that
    /// planner ended holds the first plan back until control says how it ended, or until its
    /// watchdog, or control is seen gone (then it is taken as not done). Returns a line for
    /// the log.
    ///
    /// # Errors
    /// The journal is of another domain, or names what the domain has not; nothing is
    /// taken over then.
    pub fn restore(&mut self, j: &Journal) -> Result<String, String> {
        self.note(crate::record::Event::Restore);
        if j.fingerprint != self.fingerprint {
            return Err(format!(
                "written for another domain (fingerprint {:#x}; this one is {:#x})",
                j.fingerprint, self.fingerprint
            ));
        }
        let program = self.world.program().clone();
        let mut world = self.world.clone();
        for s in &j.done {
            let (op, objects, placed) = resolve(&program, s)?;
            world.action_succeeded(op, &objects, &placed);
        }
        let ids: Vec<u64> = world.goals().iter().map(|(id, _)| *id).collect();
        for id in ids {
            world.withdraw_goal(id);
        }
        for g in &j.goals {
            let args: Vec<&str> = g.args.iter().map(String::as_str).collect();
            let atom = spatula_core::world::atom(&program, &g.predicate, &args)
                .map_err(|e| e.to_string())?;
            world.add_goal(g.id, atom);
        }
        let now = self.clock.now();
        let mut plans = Vec::new();
        for p in &j.plans {
            let actions = p
                .actions
                .iter()
                .map(|s| action_of(&program, s))
                .collect::<Result<Vec<_>, _>>()?;
            plans.push(Current {
                incarnation: p.incarnation,
                id: p.id,
                plan: Plan {
                    horizon: 0,
                    actions,
                    fluents: Vec::new(),
                    placements: Vec::new(),
                    departures: Vec::new(),
                    instances: Vec::new(),
                },
                done: p.done.clone(),
                running: p.running,
                running_since: p.running.map(|_| now),
            });
        }
        let running = plans.iter().find_map(|c| {
            let i = c.running?;
            Some(format!(
                "action {i} of plan {} ({}) was running: waiting for control's word on it",
                c.id,
                super::execution::action_text(&c.plan.actions[i])
            ))
        });
        if running.is_some() {
            // Control was running it: a control not found at the first look is gone, and
            // the action's end unknown.
            self.control = crate::PeerState::Alive;
        }
        if !plans.is_empty() {
            // Control may have done more of them since the journal was written (the planner
            // died before writing the next one): the first plan waits for its word, or for it
            // to be seen gone, or for CONTROL_WORD_WAIT.
            self.awaiting_control = Some(now + super::CONTROL_WORD_WAIT);
        }
        self.world = world;
        self.earlier = plans;
        self.done_steps = j.done.clone();
        self.generation += 1;
        self.journal_due = true;
        let line = format!(
            "took over the journal of planner {:#x}: {} action(s) done, {} goal(s){}",
            j.incarnation,
            j.done.len(),
            j.goals.len(),
            running.map_or(String::new(), |r| format!("; {r}"))
        );
        self.reason = line.clone();
        Ok(line)
    }
}
