//! What an action changes when it has run: its effects begin, and the preconditions it ends
//! stop holding.
//!
//! A precondition ends with the action when the operator's own constraints force it to end no
//! later than the action does (`this met-by h`, `this {overlapped-by, finishes} o`); one that
//! may outlast the action (`this during r`) still holds. This is read off the operator once, in
//! a scratch network, so no operator needs a hand-written delete list.

use crate::model::{OperatorDef, Part, Program};
use crate::temporal::allen::Range;
use crate::temporal::stn::{Stn, TimePoint};
use crate::temporal::{post, post_unary};

/// For each operator, which of its preconditions the action ends.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Deletes {
    /// `ends[op][k]`: whether operator `op` ends its k-th precondition.
    pub ends: Vec<Vec<bool>>,
}

impl Deletes {
    /// Reads every operator of `program`.
    pub fn of(program: &Program) -> Deletes {
        Deletes {
            ends: program
                .operators
                .iter()
                .map(|op| ends_of(op, program.horizon))
                .collect(),
        }
    }
}

fn ends_of(op: &OperatorDef, horizon: i64) -> Vec<bool> {
    let mut stn = Stn::new(horizon);
    let mut iv = || {
        let s = stn.add_point();
        let e = stn.add_point();
        (s, e)
    };
    let this = iv();
    let requires: Vec<(TimePoint, TimePoint)> = op.requires.iter().map(|_| iv()).collect();
    let achieves: Vec<(TimePoint, TimePoint)> = op.achieves.iter().map(|_| iv()).collect();
    let at = |p: Part| match p {
        Part::This => this,
        Part::Requires(k) => requires[k],
        Part::Achieves(k) => achieves[k],
    };
    let mut ok = true;
    for &(s, e) in std::iter::once(&this).chain(&requires).chain(&achieves) {
        ok &= stn.constrain(s, e, Range::at_least(0)).is_ok();
    }
    for (a, rel, b) in &op.relations {
        ok &= post(&mut stn, rel, at(*a), at(*b)).is_ok();
    }
    for (kind, part, range) in &op.unary {
        let (s, e) = at(*part);
        ok &= post_unary(&mut stn, *kind, s, e, *range).is_ok();
    }
    requires
        .iter()
        // The precondition ends no later than the action: t(this.end) − t(pre.end) ≥ 0 always.
        .map(|&(_, pe)| ok && stn.distance(this.1, pe) <= 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};

    #[test]
    fn pick_ends_the_placement_place_ends_the_holding_during_keeps_the_base() {
        let g5 = include_str!("../../../examples/domains/pr2.spl");
        let program = read(&[Source::new("pr2.spl", g5)]).unwrap();
        let d = Deletes::of(&program);
        let by_name = |n: &str| {
            let i = program.operators.iter().position(|o| o.name == n).unwrap();
            (&program.operators[i], &d.ends[i])
        };
        let (pick, ends) = by_name("pick");
        let labels: Vec<(&str, bool)> = pick
            .requires
            .iter()
            .map(|t| t.label.as_str())
            .zip(ends.iter().copied())
            .collect();
        assert_eq!(labels, vec![("o", true), ("r", false), ("s", false)]);
        let (_, ends) = by_name("place");
        assert_eq!(ends, &vec![true, false, false]);
        let (_, ends) = by_name("move");
        assert_eq!(ends, &vec![true]);
        let (_, ends) = by_name("sense");
        assert_eq!(ends, &vec![false]);
    }
}
