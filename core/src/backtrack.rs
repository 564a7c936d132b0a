//! The one undo mechanism of every reasoner: a [`Trail`] of events with saved states, and the
//! [`Backtrack`] trait that lets the search save and restore everything together.
//!
//! Every structure that a search node changes (the temporal network, each layout, the pair
//! sets, the fluent index, the reasons, the nogoods) records what it changed as events on a
//! trail of its own and implements [`Backtrack`]; the network composes them and keeps one
//! stack of saved levels, so one [`Level`] undoes all of it at once. Undo costs what the
//! changes cost, never a copy.
//!
//! The shape is Aries' (`solver/src/backtrack/`): [`Backtrack::save_state`] returns the level
//! of the state saved, [`Backtrack::restore`] comes back to exactly that state and drops the
//! save and every later one. Unlike Aries', `restore` is the one to implement (every part
//! here undoes many saves in one pass) and `restore_last` follows from it.

/// No position on a trail: what [`Trail::push_once`] is given for a thing never recorded.
pub const NOWHERE: u32 = u32::MAX;

/// A saved state: how many states were saved before it (the root's first save is level 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Level(u32);

impl Level {
    /// The first save.
    pub const ROOT: Level = Level(0);

    /// The level of the `depth`-th save (0-based).
    pub fn new(depth: usize) -> Level {
        Level(u32::try_from(depth).unwrap_or(u32::MAX))
    }

    /// How many saves came before this one.
    pub fn depth(self) -> usize {
        self.0 as usize
    }
}

/// Something that can save its state and come back to it.
pub trait Backtrack {
    /// Saves the current state: [`Backtrack::restore`] with the level returned comes back to
    /// exactly it.
    fn save_state(&mut self) -> Level;

    /// How many states are saved.
    fn num_saved(&self) -> usize;

    /// Undoes everything since `level` was saved, and drops that save and every later one
    /// (one undo, however many saves it drops).
    fn restore(&mut self, level: Level);

    /// Undoes everything since the last saved state, and drops that save.
    fn restore_last(&mut self) {
        if let Some(n) = self.num_saved().checked_sub(1) {
            self.restore(Level::new(n));
        }
    }

    /// Undoes everything since `level` was saved and saves again at once: `level` stays the
    /// state to come back to (a choice trying its next resolver).
    fn rewind(&mut self, level: Level) {
        self.restore(level);
        let again = self.save_state();
        debug_assert_eq!(again, level, "rewound to a level never saved");
    }
}

/// Events in the order they happened, with the positions of the saved states among them.
#[derive(Clone, Debug)]
pub struct Trail<E> {
    events: Vec<E>,
    saved: Vec<usize>,
}

impl<E> Default for Trail<E> {
    fn default() -> Trail<E> {
        Trail {
            events: Vec::new(),
            saved: Vec::new(),
        }
    }
}

impl<E> Trail<E> {
    /// Records an event.
    #[inline]
    pub fn push(&mut self, event: E) {
        self.events.push(event);
    }

    /// How many events are recorded.
    #[inline]
    pub fn len(&self) -> usize {
        self.events.len()
    }

    /// Whether no event is recorded.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    /// The events recorded, oldest first.
    #[inline]
    pub fn events(&self) -> &[E] {
        &self.events
    }

    /// The events recorded since the last saved state (all of them when none is saved).
    pub fn since_last_save(&self) -> &[E] {
        let from = self.saved.last().copied().unwrap_or(0);
        &self.events[from.min(self.events.len())..]
    }

    /// Saves the current position.
    pub fn save_state(&mut self) -> Level {
        let level = Level::new(self.saved.len());
        self.saved.push(self.events.len());
        level
    }

    /// Records `event`, the old value of one thing, unless that thing's old value is on the
    /// trail since the last save already: a restore needs only the oldest, so a value that
    /// changes many times between two saves takes one event. `at` is where the caller keeps
    /// the position of its last event for that thing ([`NOWHERE`] for none) and
    /// `same` recognises that event; the position is checked against the trail, so one
    /// popped since, or taken by another event, is never trusted. Returns whether `event` was
    /// recorded.
    ///
    /// A change that may fail half-way and must then be taken back keeps its own list of
    /// what it changed: what this leaves off the trail a failed change cannot pop.
    #[inline]
    pub fn push_once(&mut self, at: &mut u32, event: E, same: impl FnOnce(&E) -> bool) -> bool {
        let from = self.saved.last().copied().unwrap_or(0);
        let i = *at as usize;
        if i >= from && self.events.get(i).is_some_and(same) {
            return false;
        }
        *at = u32::try_from(self.events.len()).unwrap_or(NOWHERE);
        self.events.push(event);
        true
    }

    /// How many states are saved.
    #[inline]
    pub fn num_saved(&self) -> usize {
        self.saved.len()
    }

    /// The events recorded since `level` was saved (all of them for a level not saved).
    pub fn since(&self, level: Level) -> &[E] {
        let from = self.saved.get(level.depth()).copied().unwrap_or(0);
        &self.events[from.min(self.events.len())..]
    }

    /// The events recorded, oldest first, to be rewritten in place (ids renumbered when the
    /// structure they point into is laid out again); none is added or removed.
    pub fn events_mut(&mut self) -> &mut [E] {
        &mut self.events
    }

    /// Drops the save of `level` and every later one, and returns the position the events
    /// must be popped back to ([`Trail::pop_above`]); `None` when `level` is not saved.
    pub fn drop_saves_from(&mut self, level: Level) -> Option<usize> {
        let to = self.saved.get(level.depth()).copied()?;
        self.saved.truncate(level.depth());
        Some(to)
    }

    /// The newest event if more than `len` are recorded, taken off the trail: the loop of an
    /// undo that needs the whole structure while it pops (`while let Some(e) =
    /// trail.pop_above(to)`). Also how a structure takes back a change of its own that
    /// failed half-way, to a position read with [`Trail::len`] (never below the last save).
    #[inline]
    pub fn pop_above(&mut self, len: usize) -> Option<E> {
        debug_assert!(self.saved.last().is_none_or(|&s| s <= len), "below a save");
        if self.events.len() > len {
            self.events.pop()
        } else {
            None
        }
    }

    /// Pops every event back to where `level` was saved (newest first, through `undo`), and
    /// drops that save and every later one.
    pub fn restore_with(&mut self, level: Level, mut undo: impl FnMut(E)) {
        if let Some(to) = self.drop_saves_from(level) {
            while let Some(e) = self.pop_above(to) {
                undo(e);
            }
        }
    }

    /// The bytes its events and saves take.
    pub fn bytes(&self) -> usize {
        self.events.capacity() * std::mem::size_of::<E>()
            + self.saved.capacity() * std::mem::size_of::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A counter list undone through a trail: the smallest [`Backtrack`].
    #[derive(Default)]
    struct Stack {
        items: Vec<u32>,
        trail: Trail<()>,
    }

    impl Stack {
        fn push(&mut self, x: u32) {
            self.items.push(x);
            self.trail.push(());
        }
    }

    impl Backtrack for Stack {
        fn save_state(&mut self) -> Level {
            self.trail.save_state()
        }
        fn num_saved(&self) -> usize {
            self.trail.num_saved()
        }
        fn restore(&mut self, level: Level) {
            let items = &mut self.items;
            self.trail.restore_with(level, |()| {
                items.pop();
            });
        }
    }

    #[test]
    fn restore_comes_back_to_the_state_saved_and_drops_later_saves() {
        let mut s = Stack::default();
        s.push(1);
        let a = s.save_state();
        s.push(2);
        let b = s.save_state();
        s.push(3);
        assert_eq!((a, b), (Level::ROOT, Level::new(1)));
        s.restore(b);
        assert_eq!(s.items, [1, 2]);
        assert_eq!(s.num_saved(), 1);
        s.push(4);
        s.restore(a);
        assert_eq!(s.items, [1]);
        assert_eq!(s.num_saved(), 0);
        // Nothing saved: nothing to undo.
        s.restore_last();
        assert_eq!(s.items, [1]);
    }

    /// A value changed many times between two saves is recorded once per save, and a
    /// restore still comes back to it.
    #[test]
    fn push_once_records_a_value_once_per_save() {
        let mut trail: Trail<(u8, i32)> = Trail::default();
        let mut at = [NOWHERE; 2];
        let mut value = [0i32; 2];
        let mut set = |trail: &mut Trail<(u8, i32)>, value: &mut [i32; 2], k: u8, v: i32| {
            let old = std::mem::replace(&mut value[k as usize], v);
            trail.push_once(&mut at[k as usize], (k, old), |e| e.0 == k)
        };
        trail.save_state();
        assert!(set(&mut trail, &mut value, 0, 1));
        assert!(!set(&mut trail, &mut value, 0, 2));
        assert!(set(&mut trail, &mut value, 1, 5));
        let inner = trail.save_state();
        assert!(
            set(&mut trail, &mut value, 0, 3),
            "a new save records it again"
        );
        assert!(!set(&mut trail, &mut value, 0, 4));
        trail.restore_with(inner, |(k, old)| value[k as usize] = old);
        assert_eq!(value, [2, 5]);
        // Its event popped, the position is not trusted: recorded again.
        assert!(set(&mut trail, &mut value, 0, 6));
        trail.restore_with(Level::ROOT, |(k, old)| value[k as usize] = old);
        assert_eq!(value, [0, 0]);
        assert!(trail.is_empty());
    }

    #[test]
    fn rewind_keeps_the_level_for_the_next_try() {
        let mut s = Stack::default();
        let root = s.save_state();
        for x in 0..3 {
            s.push(x);
            s.rewind(root);
            assert!(s.items.is_empty());
            assert_eq!(s.num_saved(), 1);
        }
        assert_eq!(s.trail.since_last_save().len(), 0);
    }
}
