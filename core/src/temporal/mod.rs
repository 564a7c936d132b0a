//! Time: Allen's relations with metric bounds and the simple temporal network they reduce to.

/// Allen's relations with metric bounds (the language's types, reduced here to differences).
pub use spatula_lang::allen;
#[cfg(test)]
mod conformance;
mod landmarks;
pub mod moves;
pub mod sparse;
pub mod stn;

pub use allen::UnaryKind;
use allen::{Difference, End, Relation};
use stn::{Inconsistent, Stn, TimePoint};

/// A network that difference constraints can be posted to: the [`sparse::SparseStn`] that
/// keeps bounds and edges (the search's and the layouts'), or the all-pairs [`Stn`].
pub trait Differences {
    /// Posts `t(y) − t(x) ∈ range`; refused, with the network unchanged, when inconsistent.
    fn constrain(
        &mut self,
        x: TimePoint,
        y: TimePoint,
        range: allen::Range,
    ) -> Result<(), Inconsistent>;

    /// Posts `t(p) ∈ range`.
    fn bound(&mut self, p: TimePoint, range: allen::Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }
}

impl Differences for Stn {
    fn constrain(
        &mut self,
        x: TimePoint,
        y: TimePoint,
        range: allen::Range,
    ) -> Result<(), Inconsistent> {
        Stn::constrain(self, x, y, range)
    }
}

impl Differences for sparse::SparseStn {
    fn constrain(
        &mut self,
        x: TimePoint,
        y: TimePoint,
        range: allen::Range,
    ) -> Result<(), Inconsistent> {
        sparse::SparseStn::constrain(self, x, y, range)
    }
}

/// Posts one relation between two intervals `(a⁻, a⁺)` and `(b⁻, b⁺)` of one network.
pub fn post(
    stn: &mut impl Differences,
    rel: &Relation,
    a: (TimePoint, TimePoint),
    b: (TimePoint, TimePoint),
) -> Result<(), Inconsistent> {
    for Difference { x, y, range } in rel.differences() {
        let pt = |e: End| match e {
            End::AStart => a.0,
            End::AEnd => a.1,
            End::BStart => b.0,
            End::BEnd => b.1,
        };
        // x − y ∈ range  ⇔  t(x) − t(y) ∈ range: from y to x.
        stn.constrain(pt(y), pt(x), range)?;
    }
    Ok(())
}

/// Posts a unary constraint on the interval `(s, e)`.
pub fn post_unary(
    stn: &mut impl Differences,
    kind: UnaryKind,
    s: TimePoint,
    e: TimePoint,
    range: allen::Range,
) -> Result<(), Inconsistent> {
    match kind {
        UnaryKind::Duration => stn.constrain(s, e, range),
        UnaryKind::Release => stn.bound(s, range),
        UnaryKind::Deadline => stn.bound(e, range),
    }
}
