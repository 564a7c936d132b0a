//! A cached value and what it was computed from, in one place.
//!
//! Every cache of the planner that must stay coherent with backtracking is a [`Memo`]: the
//! value, and the stamp of the state it was computed for — a [`crate::temporal::moves::Tick`]
//! of the temporal network's clock, alone or with the id it was computed for. The network
//! only moves that clock forward (a restore moves it too), so a stamp taken before a change
//! or an undo is never the current one after it, and the memo is stale without anyone
//! resetting it. The value's buffers are kept from one computation to the next.

/// A value computed for the state stamped `S`.
#[derive(Clone, Debug, Default)]
pub struct Memo<S, T> {
    from: Option<S>,
    value: T,
}

impl<S: Copy + PartialEq, T> Memo<S, T> {
    /// The value, if it was computed for `now`.
    #[inline]
    pub fn get(&self, now: S) -> Option<&T> {
        (self.from == Some(now)).then_some(&self.value)
    }

    /// The value to carry on computing for `now` (a search resumed), if it is for `now`.
    #[inline]
    pub fn get_mut(&mut self, now: S) -> Option<&mut T> {
        (self.from == Some(now)).then_some(&mut self.value)
    }

    /// Whether the value was computed for `now`.
    #[inline]
    pub fn is_for(&self, now: S) -> bool {
        self.from == Some(now)
    }

    /// The value for `now`: computed again in place by `compute` unless it was for `now`.
    #[inline]
    pub fn ensure(&mut self, now: S, compute: impl FnOnce(&mut T)) -> &mut T {
        if self.from != Some(now) {
            compute(&mut self.value);
            self.from = Some(now);
        }
        &mut self.value
    }

    /// Stores what `compute` makes of the value for `now`, whatever it was for.
    #[inline]
    pub fn set(&mut self, now: S, compute: impl FnOnce(&mut T)) {
        compute(&mut self.value);
        self.from = Some(now);
    }

    /// Forgets what the value was for (it is kept as a buffer).
    #[inline]
    pub fn forget(&mut self) {
        self.from = None;
    }

    /// The value as last computed, for whatever state (a buffer to reuse, or a result read
    /// right after [`Memo::ensure`]).
    #[inline]
    pub fn value(&self) -> &T {
        &self.value
    }

    /// The value as last computed, to change in place; what it was for is forgotten.
    #[inline]
    pub fn value_mut(&mut self) -> &mut T {
        self.from = None;
        &mut self.value
    }
}

#[cfg(test)]
mod tests {
    use super::Memo;

    #[test]
    fn a_value_is_computed_again_only_for_another_stamp() {
        let mut m: Memo<u64, Vec<u64>> = Memo::default();
        assert!(m.get(1).is_none());
        let mut runs = 0;
        for now in [1, 1, 2, 2, 1] {
            m.ensure(now, |v| {
                runs += 1;
                v.clear();
                v.push(now);
            });
            assert_eq!(m.get(now), Some(&vec![now]));
        }
        assert_eq!(runs, 3);
        m.forget();
        assert!(!m.is_for(1));
        assert_eq!(m.value(), &vec![1], "the buffer stays");
    }
}
