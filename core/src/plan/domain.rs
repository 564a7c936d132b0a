//! What a program's operators tell the planner, read once per domain: which preconditions
//! each operator ends, and which predicates the regression of a goal may bring.
//!
//! Neither depends on the problem. A robot's planner replans the same domain again and again
//! from the world as it is: it reads these once ([`Domain::of`]) and hands them to every run
//! ([`super::plan_in`]) instead of reading every operator's constraints again each time.

use super::causal::Reach;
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
