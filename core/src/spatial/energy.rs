//! Energetic reasoning on a layout: rectangles that must each cover part of a window cannot
//! cover more than the window's area between them.
//!
//! Every rectangle's lower-left corner ranges over its bounds and its sides are at least their
//! least lengths, so over every placement it covers at least `min_x × min_y` of a window
//! `[xa, xb) × [ya, yb)`, where `min_x` is the least overlap of its x-interval with `[xa, xb)`
//! (reached at one end of its range: the overlap is a trapezoid in the position) and `min_y`
//! likewise. When rectangles that must be kept apart cover more than a window's area this way,
//! no placement keeps them apart (the energetic reasoning of Beldiceanu and Carlsson's
//! non-overlapping rectangles, on windows as in Caseau and Laburthe's task intervals).
//!
//! The windows are the hulls of where two rectangles may lie (one rectangle's own range
//! included): `n (n + 1) / 2` windows, `n` rectangles each, so a check costs `O(n³)` and
//! allocates nothing. Tried against every window made from one rectangle's earliest start and
//! another's latest end on each axis (`O(n⁵)`): on random crowded tables of 12 objects it pruned
//! about as much at a third of the time.
//!
//! A necessary condition only: "overloaded" is a proof, "not overloaded" proves nothing.

use super::layout::{Axis, Layout, RectVars};

/// One rectangle on one axis: where its near side may lie (`lo..=hi`) and its least length.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Span {
    lo: i64,
    hi: i64,
    len: i64,
}

impl Span {
    /// The least overlap with `[a, b)` over every position.
    fn least_overlap(self, a: i64, b: i64) -> i64 {
        let overlap = |s: i64| ((s + self.len).min(b) - s.max(a)).max(0);
        overlap(self.lo).min(overlap(self.hi))
    }

    /// The hull of where `self` and `other` may lie.
    fn hull(self, other: Span) -> (i64, i64) {
        (
            self.lo.min(other.lo),
            (self.hi + self.len).max(other.hi + other.len),
        )
    }
}

/// A window `[x.0, x.1) × [y.0, y.1)` of a layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// From where to where on the x axis.
    pub x: (i64, i64),
    /// From where to where on the y axis.
    pub y: (i64, i64),
}

/// Energetic reasoning over one set of rectangles; keeps its buffers from call to call.
#[derive(Clone, Debug, Default)]
pub struct Energy {
    /// Least lengths per rectangle, `[x, y]`, read once: a search only ever lengthens them,
    /// so the first reading stays a lower bound.
    lens: Vec<[i64; 2]>,
    /// Per rectangle, `[x, y]`, as the layout is now.
    spans: Vec<[Span; 2]>,
}

impl Energy {
    /// Ready for `rects` of `layout` (reads their least side lengths).
    pub fn new(layout: &Layout, rects: &[RectVars]) -> Energy {
        let (x, y) = (layout.axis(Axis::X), layout.axis(Axis::Y));
        Energy {
            lens: rects
                .iter()
                .map(|r| [-x.distance(r.x2, r.x1), -y.distance(r.y2, r.y1)])
                .collect(),
            spans: Vec::with_capacity(rects.len()),
        }
    }

    /// A window that `rects` (as given to [`Energy::new`]) must cover more than the whole of,
    /// in `layout` as it is now; `None` when no window tried is.
    pub fn overloaded(&mut self, layout: &Layout, rects: &[RectVars]) -> Option<Window> {
        let (x, y) = (layout.axis(Axis::X), layout.axis(Axis::Y));
        self.spans.clear();
        self.spans
            .extend(rects.iter().zip(&self.lens).map(|(r, &[w, h])| {
                [
                    Span {
                        lo: x.lower(r.x1),
                        hi: x.upper(r.x1),
                        len: w,
                    },
                    Span {
                        lo: y.lower(r.y1),
                        hi: y.upper(r.y1),
                        len: h,
                    },
                ]
            }));
        let spans = &self.spans;
        for (p, sp) in spans.iter().enumerate() {
            for sq in &spans[p..] {
                let w = Window {
                    x: sp[0].hull(sq[0]),
                    y: sp[1].hull(sq[1]),
                };
                let area = (w.x.1 - w.x.0) * (w.y.1 - w.y.0);
                let covered: i64 = spans
                    .iter()
                    .map(|[sx, sy]| sx.least_overlap(w.x.0, w.x.1) * sy.least_overlap(w.y.0, w.y.1))
                    .sum();
                if covered > area {
                    return Some(w);
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(lo: i64, hi: i64, len: i64) -> Span {
        Span { lo, hi, len }
    }

    #[test]
    fn the_least_overlap_is_at_an_end_of_the_range() {
        // At 0 it covers 1 of [3, 8), at 10 nothing.
        assert_eq!(span(0, 10, 4).least_overlap(3, 8), 0);
        let pinned = span(4, 4, 4);
        assert_eq!(pinned.least_overlap(3, 8), 4);
        assert_eq!(pinned.least_overlap(6, 20), 2);
        assert_eq!(pinned.least_overlap(8, 20), 0);
        // [2, 6) and [3, 7) both cover [3, 6) whole.
        assert_eq!(span(2, 3, 4).least_overlap(3, 6), 3);
    }
}
