//! Nogoods: what an exhausted choice proved, kept so that no later branch repeats it.
//!
//! When every resolver of a choice has failed, the search knows the levels the failure rests
//! on ([`Levels`]) and jumps back to the deepest. If that reason is not tainted (`reason.rs`:
//! it rests only on constraints, which more decisions can only add to), the decisions at
//! those levels cannot all be made together in any plan: a **nogood**. Each of its literals is
//! a decision as the search makes it — the resolver applied, and the resolvers of the same
//! choice tried before it, whose negations were posted with it. A later branch that makes
//! every one of them again (the same resolver, with at least those negations) fails at once,
//! for the levels where it made them.
//!
//! Resolvers name nodes and rectangles by their ids, which mean the same only while what made
//! them stays: a nogood is dropped when the search goes back above the choice before which all
//! its entities existed (its *anchor*).

use crate::backtrack::{Backtrack, Level};
use crate::plan::net::reason::Levels;
use crate::plan::search::conflict::Resolver;

/// The most nogoods kept: past it the oldest go (each is a linear check at every decision).
pub const CAPACITY: usize = 256;

/// One decision of a nogood.
#[derive(Clone, Debug, PartialEq)]
pub struct Literal {
    /// The resolver applied.
    pub resolver: Resolver,
    /// The resolvers of its choice tried before it (their negations were posted with it).
    pub negated: Vec<Resolver>,
}

/// A set of decisions that no plan makes together.
#[derive(Clone, Debug)]
struct Nogood {
    literals: Vec<Literal>,
    /// Valid while the stack holds more than this many choices.
    anchor: usize,
}

/// A decision on the search's path, as [`Nogoods::violated`] reads it: the resolver applied
/// at a level and the resolvers its choice tried before.
pub struct Decision<'a> {
    /// The resolver applied.
    pub resolver: &'a Resolver,
    /// The resolvers tried before it.
    pub tried: &'a [Resolver],
}

/// The nogoods learnt so far, and how often they cut a branch.
///
/// As a [`Backtrack`], its saved states are the search's choices: restoring to a level keeps
/// only the nogoods anchored above it (learning is what outlives a backtrack).
#[derive(Clone, Debug, Default)]
pub struct Nogoods {
    list: Vec<Nogood>,
    /// How many choices the stack holds (states saved).
    depth: usize,
    /// How many were learnt.
    pub learnt: u64,
    /// How many branches they cut.
    pub pruned: u64,
}

impl Literal {
    /// Does the decision make this literal: the same resolver, tried after at least the same
    /// others?
    fn made_by(&self, d: &Decision<'_>) -> bool {
        *d.resolver == self.resolver && self.negated.iter().all(|n| d.tried.contains(n))
    }
}

impl Nogoods {
    /// Keeps a nogood (valid while the stack holds more than `anchor` choices).
    pub fn learn(&mut self, literals: Vec<Literal>, anchor: usize) {
        if literals.is_empty() {
            return;
        }
        if self.list.len() == CAPACITY {
            self.list.remove(0);
        }
        self.list.push(Nogood { literals, anchor });
        self.learnt += 1;
    }

    /// Whether some nogood is made in full by the decisions of the path (`depth` of them,
    /// level `l` being `decision(l - 1)`) with the newest decision among its literals: adds
    /// to `why` the levels that make it.
    pub fn violated<'a>(
        &mut self,
        depth: usize,
        decision: impl Fn(usize) -> Decision<'a>,
        why: &mut Levels,
    ) -> bool {
        if depth == 0 || self.list.is_empty() {
            return false;
        }
        let newest = decision(depth - 1);
        let made = |l: &Literal| (0..depth).rev().find(|&i| l.made_by(&decision(i)));
        for g in &self.list {
            if !g.literals.iter().any(|l| l.made_by(&newest)) {
                continue;
            }
            if g.literals.iter().all(|l| made(l).is_some()) {
                for i in g.literals.iter().filter_map(made) {
                    why.insert(i as u32 + 1);
                }
                self.pruned += 1;
                return true;
            }
        }
        false
    }
}

impl Backtrack for Nogoods {
    fn save_state(&mut self) -> Level {
        self.depth += 1;
        Level::new(self.depth - 1)
    }

    fn num_saved(&self) -> usize {
        self.depth
    }

    /// Back to `level` choices: drops the nogoods whose entities may now mean something else
    /// (every time, also when that many choices are left already).
    fn restore(&mut self, level: Level) {
        self.depth = self.depth.min(level.depth());
        let depth = self.depth;
        self.list.retain(|g| g.anchor < depth);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on<'a>(path: &[Decision<'a>], i: usize) -> Decision<'a> {
        Decision {
            resolver: path[i].resolver,
            tried: path[i].tried,
        }
    }

    fn precede(before: u32, after: u32) -> Resolver {
        use crate::plan::net::network::NodeId;
        let (before, after) = (NodeId::new(before), NodeId::new(after));
        Resolver::Precede { before, after }
    }

    #[test]
    fn a_nogood_cuts_the_branch_that_makes_all_its_decisions_again() {
        let mut g = Nogoods::default();
        let lit = |r: Resolver, negated: Vec<Resolver>| Literal {
            resolver: r,
            negated,
        };
        g.learn(
            vec![
                lit(precede(1, 2), vec![]),
                lit(precede(3, 4), vec![precede(4, 3)]),
            ],
            1,
        );
        let (a, b, c) = (precede(1, 2), precede(3, 4), precede(5, 6));
        let tried = [precede(4, 3)];
        let at = |resolver, tried| Decision { resolver, tried };
        let mut why = Levels::default();
        // Made in full, the newest decision among them: cut, for the levels that made it.
        let path = [at(&a, &[][..]), at(&c, &[]), at(&b, &tried)];
        assert!(g.violated(path.len(), |i| on(&path, i), &mut why));
        assert_eq!(why.iter().collect::<Vec<_>>(), vec![1, 3]);
        // Without the negation it was learnt with, the decision is another one.
        let path = [at(&a, &[]), at(&b, &[])];
        assert!(!g.violated(path.len(), |i| on(&path, i), &mut Levels::default()));
        // Back above its anchor, it is gone.
        g.save_state();
        g.save_state();
        g.restore(Level::new(1));
        let path = [at(&a, &[]), at(&b, &tried)];
        assert!(!g.violated(path.len(), |i| on(&path, i), &mut Levels::default()));
        assert_eq!((g.learnt, g.pruned), (1, 1));
    }
}
