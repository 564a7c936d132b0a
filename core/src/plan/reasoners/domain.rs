//! What a program's operators tell the planner, read once per domain: which preconditions
//! each operator ends, and which predicates the regression of a goal may bring.
//!
//! Neither depends on the problem. A robot's planner replans the same domain again and again
//! from the world as it is: it reads these once ([`Domain::of`]) and hands them to every run
//! ([`crate::plan::plan_in`]) instead of reading every operator's constraints again each time.

use crate::model::Program;
use crate::world::effects::Deletes;

/// The planner's facts about a program's operators.
#[derive(Clone, Debug)]
pub struct Domain {
    /// Which preconditions each operator ends (read off its constraints).
    pub ends: Deletes,
    /// Which predicates the regression of a goal may bring.
    pub reach: Reach,
    /// What it was read from: a hash of the operators' and predicates' names, the horizon.
    read_from: (u64, i64),
}

impl Domain {
    /// Reads the operators of `program`.
    pub fn of(program: &Program) -> Domain {
        Domain {
            ends: Deletes::of(program),
            reach: Reach::of(program),
            read_from: Self::shape(program),
        }
    }

    /// Whether this was read from a program with operators and predicates of `program`'s
    /// names, in its order, and its horizon: a problem of the same domain. (A check of names,
    /// not of every constraint: the caller reads the domain from the same files.)
    pub fn fits(&self, program: &Program) -> bool {
        self.read_from == Self::shape(program)
    }

    fn shape(program: &Program) -> (u64, i64) {
        // FNV-1a over how many operators there are, then the names, each ended by a zero
        // byte (so that no name moves from one list to the other unseen).
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let count = (program.operators.len() as u64).to_le_bytes();
        let names = program.operators.iter().map(|o| o.name.as_bytes());
        let names = names.chain(program.predicates.iter().map(|p| p.name.as_bytes()));
        for b in count
            .into_iter()
            .chain(names.flat_map(|n| n.iter().copied().chain([0])))
        {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        (h, program.horizon)
    }
}

/// Which predicates the regression of a goal may bring into the network: for each predicate
/// `q`, every predicate of an effect or a precondition of an operator that achieves `q`, and
/// so on through the preconditions (which become goals in turn). Static, per program.
#[derive(Clone, Debug, Default)]
pub struct Reach {
    /// `brings[q][r]`: regressing a goal of predicate `q` may add fluents of predicate `r`.
    brings: Vec<Vec<bool>>,
    /// `feeds[q][r]`: a goal of predicate `q` may be settled by a fluent of predicate `r`
    /// (`r == q`: unification) or have its expansions' arguments drawn from one (a
    /// precondition of an operator achieving `q`).
    feeds: Vec<Vec<bool>>,
}

impl Reach {
    /// The relation for `program`.
    pub fn of(program: &crate::model::Program) -> Reach {
        let n = program.predicates.len();
        let mut direct = vec![vec![false; n]; n];
        let mut pre = vec![vec![false; n]; n];
        let mut feeds = vec![vec![false; n]; n];
        for (q, row) in feeds.iter_mut().enumerate() {
            row[q] = true;
        }
        for op in &program.operators {
            for e in &op.achieves {
                let q = e.predicate.ix();
                for t in op.achieves.iter().chain(&op.requires) {
                    direct[q][t.predicate.ix()] = true;
                }
                for t in &op.requires {
                    pre[q][t.predicate.ix()] = true;
                    feeds[q][t.predicate.ix()] = true;
                }
            }
        }
        // brings(q) = direct(q) ∪ brings(r) for each precondition r of q: to a fixpoint.
        let mut brings = direct;
        let mut changed = true;
        while changed {
            changed = false;
            for q in 0..n {
                for r in 0..n {
                    if !pre[q][r] || q == r {
                        continue;
                    }
                    let from = brings[r].clone();
                    for (t, b) in from.into_iter().enumerate() {
                        if b && !brings[q][t] {
                            brings[q][t] = true;
                            changed = true;
                        }
                    }
                }
            }
        }
        Reach { brings, feeds }
    }

    /// Whether regressing a goal of predicate `from` (or placing one, for `on`) may bring a
    /// fluent that could settle a goal of predicate `goal` or feed its expansions.
    pub fn may_matter(&self, from: usize, goal: usize) -> bool {
        let (Some(brings), Some(feeds)) = (self.brings.get(from), self.feeds.get(goal)) else {
            return true;
        };
        (0..feeds.len()).any(|r| feeds[r] && (brings[r] || r == from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::{exp1, exp5};
    use crate::plan::{plan, plan_in, Options};

    #[test]
    fn a_domain_read_once_serves_its_problems_and_only_them() {
        let (a, b) = (exp1(), exp5());
        let domain = Domain::of(&a);
        assert!(domain.fits(&a));
        assert!(!domain.fits(&b), "exp5's PR2 has other operators");
        let options = Options::default();
        let fresh = plan(&a, &options);
        let once = plan_in(&a, Some(&domain), &options, None);
        assert_eq!(
            format!("{:?}", fresh.outcome),
            format!("{:?}", once.outcome)
        );
        assert_eq!(fresh.stats.nodes, once.stats.nodes);
        // One that does not fit is read again, not misused.
        let other = plan_in(&b, Some(&domain), &options, None);
        assert_eq!(
            format!("{:?}", plan(&b, &options).outcome),
            format!("{:?}", other.outcome)
        );
    }
}
