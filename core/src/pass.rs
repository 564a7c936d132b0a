//! Passes over a table whose answers hold within one pass only (a survey, a refresh): each
//! slot keeps the pass that filled it, so starting the next pass clears nothing. Such a table
//! is scratch space, not a cache kept across changes (those are [`crate::memo::Memo`]s).

/// The number of a pass; [`Pass::NONE`] is never current.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Pass(u32);

impl Pass {
    /// No pass: what an empty slot holds.
    pub const NONE: Pass = Pass(0);

    /// Moves on to the next pass. Once in 2³² passes the count wraps: `clear` must then set
    /// every slot's pass to [`Pass::NONE`].
    #[inline]
    pub fn next(&mut self, clear: impl FnOnce()) {
        self.0 = self.0.wrapping_add(1);
        if self.0 == 0 {
            clear();
            self.0 = 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Pass;

    #[test]
    fn a_pass_is_never_none_and_a_wrap_clears() {
        let mut p = Pass(u32::MAX - 1);
        let mut cleared = 0;
        p.next(|| cleared += 1);
        assert_eq!((p, cleared), (Pass(u32::MAX), 0));
        p.next(|| cleared += 1);
        assert_eq!((p, cleared), (Pass(1), 1));
        assert_ne!(p, Pass::NONE);
    }
}
