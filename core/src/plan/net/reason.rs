//! Why a constraint holds: the decisions it rests on.
//!
//! The search numbers its decisions by depth (level 1 is the first choice on the stack). Every
//! edge of the temporal network is posted under a [`Cause`]: the problem itself
//! ([`Cause::ROOT`]), one decision (the resolver chosen at a level), or a set of levels kept in
//! the [`Reasons`] arena (an implied resolver: forced because its alternatives were impossible,
//! for reasons of their own; a negated resolver: refuted by a branch that failed). A failure is
//! explained as the union of the causes of what it rests on ([`Levels`]), and the search jumps
//! back to the deepest level in it (conflict-directed backjumping, `search.rs`).
//!
//! A set of levels may also be *tainted*: it rests on something that more decisions could
//! undo — an open goal that nothing could support (another branch may bring a fluent for it),
//! an adherence or packing refutation, or a reason not known precisely (every level so far).
//! Such a reason is good for jumping back along this path, but not for a nogood: only an
//! untainted failure holds wherever its decisions are made again (`nogood.rs`). Taint goes
//! with a set through unions and through the arena.

use crate::backtrack::{Backtrack, Level};
use crate::temporal::stn::Cause;

/// Causes at or above this value name a set in the arena; below it, a decision level.
const DERIVED: u32 = 1 << 31;

/// A set of decision levels, as a bitset (bit `l` for level `l`; level 0 is never a member:
/// the problem itself needs no decision).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Levels {
    words: Vec<u64>,
    tainted: bool,
}

impl Levels {
    /// Empties the set (keeping its memory), untainted.
    pub fn clear(&mut self) {
        self.words.clear();
        self.tainted = false;
    }

    /// Marks the reason as one that more decisions could undo (see the module's docs).
    pub fn taint(&mut self) {
        self.tainted = true;
    }

    /// Does the reason rest on something more decisions could undo?
    pub fn is_tainted(&self) -> bool {
        self.tainted
    }

    /// The levels, lowest first.
    pub fn iter(&self) -> impl Iterator<Item = u32> + '_ {
        self.words.iter().enumerate().flat_map(|(i, &w)| {
            let mut rest = w;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let b = rest.trailing_zeros();
                    rest &= rest - 1;
                    i as u32 * 64 + b
                })
            })
        })
    }

    /// Adds level `l` (0 is ignored).
    pub fn insert(&mut self, l: u32) {
        if l == 0 {
            return;
        }
        let (w, b) = ((l / 64) as usize, l % 64);
        if self.words.len() <= w {
            self.words.resize(w + 1, 0);
        }
        self.words[w] |= 1 << b;
    }

    /// Adds every level from 1 to `l`: "everything decided so far", the answer when a
    /// reason is not known more precisely.
    pub fn insert_up_to(&mut self, l: u32) {
        let w = (l / 64) as usize;
        if self.words.len() <= w {
            self.words.resize(w + 1, 0);
        }
        for word in &mut self.words[..w] {
            *word = u64::MAX;
        }
        let b = l % 64;
        self.words[w] |= if b == 63 {
            u64::MAX
        } else {
            (1 << (b + 1)) - 1
        };
        self.words[0] &= !1; // level 0 is not a decision
                             // "Every level so far" is what is said when the reason is not known precisely.
        self.tainted = true;
    }

    /// Removes level `l`.
    pub fn remove(&mut self, l: u32) {
        if let Some(word) = self.words.get_mut((l / 64) as usize) {
            *word &= !(1 << (l % 64));
        }
    }

    /// Adds every level of `other`.
    pub fn union_with(&mut self, other: &Levels) {
        self.union_words(&other.words);
        self.tainted |= other.tainted;
    }

    fn union_words(&mut self, other: &[u64]) {
        if self.words.len() < other.len() {
            self.words.resize(other.len(), 0);
        }
        for (a, b) in self.words.iter_mut().zip(other) {
            *a |= b;
        }
    }

    /// The deepest level in the set, if any.
    pub fn max(&self) -> Option<u32> {
        self.words
            .iter()
            .enumerate()
            .rev()
            .find(|(_, w)| **w != 0)
            .map(|(i, w)| i as u32 * 64 + 63 - w.leading_zeros())
    }

    /// Whether the set is empty: what it explains holds whatever is decided.
    pub fn is_empty(&self) -> bool {
        self.max().is_none()
    }

    /// Whether level `l` is in the set.
    pub fn contains(&self, l: u32) -> bool {
        self.words
            .get((l / 64) as usize)
            .is_some_and(|w| w & (1 << (l % 64)) != 0)
    }

    /// Whether every level from 1 to `l` is in the set (so that, for a caller whose levels go
    /// no deeper than `l`, nothing more can be added to it).
    pub fn covers(&self, l: u32) -> bool {
        let (full, rest) = ((l + 1) / 64, (l + 1) % 64);
        let word = |w: u32| self.words.get(w as usize).copied().unwrap_or(0);
        // Bit 0 (level 0) never is a member: the first word must hold bits 1 up.
        let lacks = |w: u32, mask: u64| {
            let mask = if w == 0 { mask & !1 } else { mask };
            word(w) & mask != mask
        };
        !((0..full).any(|w| lacks(w, u64::MAX)) || (rest != 0 && lacks(full, (1 << rest) - 1)))
    }

    /// The only level of the set, when it has exactly one.
    fn single(&self) -> Option<u32> {
        let ones: u32 = self.words.iter().map(|w| w.count_ones()).sum();
        if ones == 1 {
            self.max()
        } else {
            None
        }
    }
}

/// The arena of the derived causes (sets of levels): only ever grown at the end, so a saved
/// state is how many sets it held.
#[derive(Clone, Debug, Default)]
pub struct Reasons {
    /// Per set: where its words start, how many, and whether it is tainted.
    sets: Vec<(u32, u32, bool)>,
    words: Vec<u64>,
    /// Per saved state: how many sets there were.
    saved: Vec<usize>,
}

impl Reasons {
    /// The cause of what decision `level` posts.
    pub fn decision(level: u32) -> Cause {
        Cause(level.min(DERIVED - 1))
    }

    /// A cause standing for `levels`: the root for none, the decision for one, a new set of
    /// the arena otherwise or when tainted (undone by [`Backtrack::restore`]; returns whether
    /// one was made).
    pub fn derive(&mut self, levels: &Levels) -> (Cause, bool) {
        if !levels.tainted {
            if levels.is_empty() {
                return (Cause::ROOT, false);
            }
            if let Some(l) = levels.single() {
                return (Reasons::decision(l), false);
            }
        }
        let start = self.words.len() as u32;
        let used = levels.words.len() - levels.words.iter().rev().take_while(|w| **w == 0).count();
        self.words.extend_from_slice(&levels.words[..used]);
        self.sets.push((start, used as u32, levels.tainted));
        (Cause(DERIVED | (self.sets.len() as u32 - 1)), true)
    }

    /// Adds the levels of cause `c` to `out`.
    pub fn add_to(&self, c: Cause, out: &mut Levels) {
        if c.0 < DERIVED {
            out.insert(c.0);
            return;
        }
        if let Some(&(start, len, tainted)) = self.sets.get((c.0 & !DERIVED) as usize) {
            out.union_words(&self.words[start as usize..(start + len) as usize]);
            out.tainted |= tainted;
        }
    }
}

impl Backtrack for Reasons {
    fn save_state(&mut self) -> Level {
        self.saved.push(self.sets.len());
        Level::new(self.saved.len() - 1)
    }

    fn num_saved(&self) -> usize {
        self.saved.len()
    }

    fn restore(&mut self, level: Level) {
        let Some(&sets) = self.saved.get(level.depth()) else {
            return;
        };
        self.saved.truncate(level.depth());
        if let Some(&(start, _, _)) = self.sets.get(sets) {
            self.words.truncate(start as usize);
        }
        self.sets.truncate(sets);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn levels_behave_as_a_set_of_numbers(
            ops in proptest::collection::vec((0u8..4, 0u32..300), 0..60),
        ) {
            let mut set = Levels::default();
            let mut reference = std::collections::BTreeSet::new();
            for (op, l) in ops {
                match op {
                    0 => {
                        set.insert(l);
                        if l > 0 {
                            reference.insert(l);
                        }
                    }
                    1 => {
                        set.remove(l);
                        reference.remove(&l);
                    }
                    2 => {
                        set.insert_up_to(l);
                        reference.extend(1..=l);
                    }
                    _ => {
                        let mut other = Levels::default();
                        other.insert(l);
                        other.insert(l / 2);
                        set.union_with(&other);
                        reference.extend([l, l / 2].into_iter().filter(|&x| x > 0));
                    }
                }
                prop_assert_eq!(set.max(), reference.iter().next_back().copied());
                prop_assert_eq!(set.is_empty(), reference.is_empty());
                for upto in [0, 1, l.saturating_sub(1), l, l + 1, 63, 64, 127, 128, 299] {
                    prop_assert_eq!(
                        set.covers(upto),
                        (1..=upto).all(|x| reference.contains(&x)),
                        "covers {}", upto
                    );
                }
            }
            // Through the arena and back.
            let mut arena = Reasons::default();
            let (c, _) = arena.derive(&set);
            let mut back = Levels::default();
            arena.add_to(c, &mut back);
            for l in 0..300 {
                prop_assert_eq!(back.contains(l), reference.contains(&l), "level {}", l);
                prop_assert_eq!(set.contains(l), reference.contains(&l), "level {}", l);
            }
        }
    }
}
