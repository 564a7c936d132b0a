//! Allen's relations with metric bounds, and convex sets of them, as difference constraints,
//! written here from the table of `language.md` ("Temporal relations") and not taken from the
//! planner: a wrong line in the planner's table then shows as a rejected plan.

use spatula_lang::allen::{Allen, Range, Relation};
use spatula_lang::model::UnaryKind;

/// An end point of `A rel B`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pt {
    /// a⁻
    As,
    /// a⁺
    Ae,
    /// b⁻
    Bs,
    /// b⁺
    Be,
}

/// `x − y ∈ [lo, hi]`; `None` is unbounded on that side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Diff {
    /// Minuend.
    pub x: Pt,
    /// Subtrahend.
    pub y: Pt,
    /// Lower bound, if any.
    pub lo: Option<i64>,
    /// Upper bound, if any.
    pub hi: Option<i64>,
}

/// `[lo, hi]` of a range, with the range's infinities as `None`.
pub fn ends(r: Range) -> (Option<i64>, Option<i64>) {
    (
        (r.lo != i64::MIN).then_some(r.lo),
        (r.hi != i64::MAX).then_some(r.hi),
    )
}

/// Whether `v` lies in `[lo, hi]`.
pub fn within(v: i128, lo: Option<i64>, hi: Option<i64>) -> bool {
    lo.is_none_or(|l| v >= i128::from(l)) && hi.is_none_or(|h| v <= i128::from(h))
}

fn diff(x: Pt, y: Pt, r: Range) -> Diff {
    let (lo, hi) = ends(r);
    Diff { x, y, lo, hi }
}

/// The spec's signs of D0 = b⁻−a⁻, D1 = b⁺−a⁻, D2 = b⁻−a⁺, D3 = b⁺−a⁺, from the relation's
/// meaning: `before` is a⁺ < b⁻, so every difference is positive, and so on.
fn signs(r: Allen) -> [i8; 4] {
    match r {
        Allen::Before => [1, 1, 1, 1],
        Allen::After => [-1, -1, -1, -1],
        Allen::Meets => [1, 1, 0, 1],
        Allen::MetBy => [-1, 0, -1, -1],
        Allen::Overlaps => [1, 1, -1, 1],
        Allen::OverlappedBy => [-1, 1, -1, -1],
        Allen::During => [-1, 1, -1, 1],
        Allen::Contains => [1, 1, -1, -1],
        Allen::Starts => [0, 1, -1, 1],
        Allen::StartedBy => [0, 1, -1, -1],
        Allen::Finishes => [-1, 1, -1, 0],
        Allen::FinishedBy => [1, 1, -1, 0],
        Allen::Equals => [0, 1, -1, 0],
    }
}

/// The difference constraints of `rel` (without the intervals' own `a⁺ − a⁻ ≥ 0`).
pub fn diffs(rel: &Relation) -> Vec<Diff> {
    use Pt::*;
    match rel {
        Relation::Atomic(r, bounds) => {
            let b = |k: usize| bounds.get(k).copied().unwrap_or(Range::new(1, i64::MAX));
            let zero = Range::new(0, 0);
            match r {
                Allen::Before => vec![diff(Bs, Ae, b(0))],
                Allen::After => vec![diff(As, Be, b(0))],
                Allen::Meets => vec![diff(Bs, Ae, zero)],
                Allen::MetBy => vec![diff(As, Be, zero)],
                Allen::Overlaps => vec![diff(Bs, As, b(0)), diff(Ae, Bs, b(1)), diff(Be, Ae, b(2))],
                Allen::OverlappedBy => {
                    vec![diff(As, Bs, b(0)), diff(Be, As, b(1)), diff(Ae, Be, b(2))]
                }
                Allen::During => vec![diff(As, Bs, b(0)), diff(Be, Ae, b(1))],
                Allen::Contains => vec![diff(Bs, As, b(0)), diff(Ae, Be, b(1))],
                Allen::Starts => vec![diff(As, Bs, zero), diff(Be, Ae, b(0))],
                Allen::StartedBy => vec![diff(As, Bs, zero), diff(Ae, Be, b(0))],
                Allen::Finishes => vec![diff(As, Bs, b(0)), diff(Ae, Be, zero)],
                Allen::FinishedBy => vec![diff(Bs, As, b(0)), diff(Ae, Be, zero)],
                Allen::Equals => vec![diff(As, Bs, zero), diff(Ae, Be, zero)],
            }
        }
        Relation::Set(members) => {
            const D: [(Pt, Pt); 4] = [(Bs, As), (Be, As), (Bs, Ae), (Be, Ae)];
            let mut out = Vec::new();
            for (k, &(x, y)) in D.iter().enumerate() {
                let s: Vec<i8> = members.iter().map(|r| signs(*r)[k]).collect();
                let (Some(&min), Some(&max)) = (s.iter().min(), s.iter().max()) else {
                    continue;
                };
                let lo = match min {
                    -1 => None,
                    0 => Some(0),
                    _ => Some(1),
                };
                let hi = match max {
                    1 => None,
                    0 => Some(0),
                    _ => Some(-1),
                };
                if lo.is_some() || hi.is_some() {
                    out.push(Diff { x, y, lo, hi });
                }
            }
            out
        }
    }
}

/// Values of the four end points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ends {
    /// a⁻, a⁺
    pub a: (i64, i64),
    /// b⁻, b⁺
    pub b: (i64, i64),
}

impl Ends {
    fn at(&self, p: Pt) -> i128 {
        i128::from(match p {
            Pt::As => self.a.0,
            Pt::Ae => self.a.1,
            Pt::Bs => self.b.0,
            Pt::Be => self.b.1,
        })
    }
}

/// The first difference of `rel` that the values break, as text (`b⁻ − a⁺ = 0, not in [1,inf)`).
pub fn broken(rel: &Relation, v: Ends) -> Option<String> {
    diffs(rel).into_iter().find_map(|d| {
        let got = v.at(d.x) - v.at(d.y);
        (!within(got, d.lo, d.hi)).then(|| {
            format!(
                "{} − {} = {got}, not in {}",
                name(d.x),
                name(d.y),
                bounds_text(d.lo, d.hi)
            )
        })
    })
}

/// Whether `rel` holds between the intervals.
pub fn holds(rel: &Relation, v: Ends) -> bool {
    broken(rel, v).is_none()
}

/// Whether a unary constraint holds on `(start, end)`.
pub fn unary_holds(kind: UnaryKind, iv: (i64, i64), r: Range) -> bool {
    let v = match kind {
        UnaryKind::Duration => i128::from(iv.1) - i128::from(iv.0),
        UnaryKind::Release => i128::from(iv.0),
        UnaryKind::Deadline => i128::from(iv.1),
    };
    let (lo, hi) = ends(r);
    within(v, lo, hi)
}

/// The language's name of a unary constraint.
pub fn unary_name(kind: UnaryKind) -> &'static str {
    match kind {
        UnaryKind::Duration => "duration",
        UnaryKind::Release => "release",
        UnaryKind::Deadline => "deadline",
    }
}

fn name(p: Pt) -> &'static str {
    match p {
        Pt::As => "a⁻",
        Pt::Ae => "a⁺",
        Pt::Bs => "b⁻",
        Pt::Be => "b⁺",
    }
}

/// `[lo,hi]` with infinities written as in the language.
pub fn bounds_text(lo: Option<i64>, hi: Option<i64>) -> String {
    let lo = lo.map_or("-inf".to_string(), |l| l.to_string());
    match hi {
        Some(h) => format!("[{lo},{h}]"),
        None => format!("[{lo},inf)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What each atomic relation means, in plain comparisons (Allen 1983).
    fn means(r: Allen, a: (i64, i64), b: (i64, i64)) -> bool {
        match r {
            Allen::Before => a.1 < b.0,
            Allen::After => b.1 < a.0,
            Allen::Meets => a.1 == b.0,
            Allen::MetBy => b.1 == a.0,
            Allen::Overlaps => a.0 < b.0 && b.0 < a.1 && a.1 < b.1,
            Allen::OverlappedBy => b.0 < a.0 && a.0 < b.1 && b.1 < a.1,
            Allen::During => b.0 < a.0 && a.1 < b.1,
            Allen::Contains => a.0 < b.0 && b.1 < a.1,
            Allen::Starts => a.0 == b.0 && a.1 < b.1,
            Allen::StartedBy => a.0 == b.0 && b.1 < a.1,
            Allen::Finishes => b.0 < a.0 && a.1 == b.1,
            Allen::FinishedBy => a.0 < b.0 && a.1 == b.1,
            Allen::Equals => a == b,
        }
    }

    /// Every interval with ends in `0..=5`.
    fn intervals() -> Vec<(i64, i64)> {
        (0..=5).flat_map(|s| (s..=5).map(move |e| (s, e))).collect()
    }

    #[test]
    fn each_atomic_relation_with_default_bounds_means_what_allen_says() {
        for r in Allen::ALL {
            let rel = Relation::Atomic(r, vec![]);
            for a in intervals() {
                for b in intervals() {
                    assert_eq!(
                        holds(&rel, Ends { a, b }),
                        means(r, a, b),
                        "{r} on {a:?} {b:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn each_singleton_set_means_its_relation_on_proper_intervals() {
        // On intervals of positive length the sign hull of one relation is the relation itself.
        for r in Allen::ALL {
            let rel = Relation::Set(vec![r]);
            for a in intervals().into_iter().filter(|(s, e)| s < e) {
                for b in intervals().into_iter().filter(|(s, e)| s < e) {
                    assert_eq!(
                        holds(&rel, Ends { a, b }),
                        means(r, a, b),
                        "{{{r}}} {a:?} {b:?}"
                    );
                }
            }
        }
    }

    /// A relation with bounds, two intervals, and whether it holds between them.
    type Case = (Allen, Vec<Range>, (i64, i64), (i64, i64), bool);

    #[test]
    fn metric_bounds_follow_the_table_line_by_line() {
        let r = |lo, hi| Range::new(lo, hi);
        let cases: Vec<Case> = vec![
            // before [l,u]: b⁻ − a⁺ ∈ [l,u]
            (Allen::Before, vec![r(10, 15)], (0, 5), (15, 20), true),
            (Allen::Before, vec![r(10, 15)], (0, 5), (21, 30), false),
            (Allen::Before, vec![r(10, 15)], (0, 5), (14, 30), false),
            // after: a⁻ − b⁺ ∈ [l,u]
            (Allen::After, vec![r(10, 15)], (25, 30), (0, 15), true),
            (Allen::After, vec![r(10, 15)], (24, 30), (0, 15), false),
            // overlaps: b⁻ − a⁻; a⁺ − b⁻; b⁺ − a⁺
            (
                Allen::Overlaps,
                vec![r(2, 2), r(3, 3), r(4, 4)],
                (0, 5),
                (2, 9),
                true,
            ),
            (
                Allen::Overlaps,
                vec![r(2, 2), r(3, 3), r(4, 4)],
                (0, 5),
                (2, 10),
                false,
            ),
            // overlapped-by: a⁻ − b⁻; b⁺ − a⁻; a⁺ − b⁺
            (
                Allen::OverlappedBy,
                vec![r(2, 2), r(3, 3), r(4, 4)],
                (2, 9),
                (0, 5),
                true,
            ),
            (
                Allen::OverlappedBy,
                vec![r(2, 2), r(3, 3), r(4, 4)],
                (2, 9),
                (0, 6),
                false,
            ),
            // during: a⁻ − b⁻ ∈ [l1,u1]; b⁺ − a⁺ ∈ [l2,u2]
            (
                Allen::During,
                vec![r(5, 5), r(5, 20)],
                (5, 10),
                (0, 30),
                true,
            ),
            (
                Allen::During,
                vec![r(5, 5), r(5, 20)],
                (5, 10),
                (0, 31),
                false,
            ),
            (
                Allen::During,
                vec![r(5, 5), r(5, 20)],
                (6, 10),
                (0, 30),
                false,
            ),
            // contains: b⁻ − a⁻; a⁺ − b⁺
            (
                Allen::Contains,
                vec![r(1, 1), r(2, 2)],
                (0, 10),
                (1, 8),
                true,
            ),
            (
                Allen::Contains,
                vec![r(1, 1), r(2, 2)],
                (0, 10),
                (1, 9),
                false,
            ),
            // starts: a⁻ = b⁻; b⁺ − a⁺ ∈ [l,u]
            (Allen::Starts, vec![r(3, 3)], (0, 5), (0, 8), true),
            (Allen::Starts, vec![r(3, 3)], (0, 5), (0, 9), false),
            // started-by: a⁻ = b⁻; a⁺ − b⁺
            (Allen::StartedBy, vec![r(3, 3)], (0, 8), (0, 5), true),
            (Allen::StartedBy, vec![r(3, 3)], (1, 8), (0, 5), false),
            // finishes: a⁻ − b⁻; a⁺ = b⁺
            (Allen::Finishes, vec![r(3, 3)], (3, 8), (0, 8), true),
            (Allen::Finishes, vec![r(3, 3)], (3, 8), (0, 9), false),
            // finished-by: b⁻ − a⁻; a⁺ = b⁺
            (Allen::FinishedBy, vec![r(3, 3)], (0, 8), (3, 8), true),
            (Allen::FinishedBy, vec![r(3, 3)], (0, 8), (4, 8), false),
            // a missing bound is [1,inf)
            (Allen::During, vec![r(5, 5)], (5, 10), (0, 10), false),
            (Allen::During, vec![r(5, 5)], (5, 10), (0, 11), true),
        ];
        for (rel, bounds, a, b, want) in cases {
            let r = Relation::Atomic(rel, bounds.clone());
            assert_eq!(
                holds(&r, Ends { a, b }),
                want,
                "{rel}{bounds:?} {a:?} {b:?}"
            );
        }
    }

    #[test]
    fn a_convex_set_posts_the_sign_hull() {
        // {starts, overlaps}: b⁻ − a⁻ ≥ 0, b⁺ − a⁻ ≥ 1, b⁻ − a⁺ ≤ −1, b⁺ − a⁺ ≥ 1.
        let rel = Relation::Set(vec![Allen::Overlaps, Allen::Starts]);
        let ends = |a, b| Ends { a, b };
        assert!(holds(&rel, ends((0, 5), (0, 9))), "starts");
        assert!(holds(&rel, ends((0, 5), (2, 9))), "overlaps");
        assert!(!holds(&rel, ends((1, 5), (0, 9))), "b starts first");
        assert!(!holds(&rel, ends((0, 9), (2, 9))), "same end");
        // {before, meets}: only b⁻ − a⁺ ≥ 0 is not implied by the others.
        let rel = Relation::Set(vec![Allen::Before, Allen::Meets]);
        assert!(holds(&rel, ends((0, 5), (5, 9))));
        assert!(holds(&rel, ends((0, 5), (6, 9))));
        assert!(!holds(&rel, ends((0, 5), (4, 9))));
        // {overlapped-by, finishes}: the pick's `this {oi, f} o`.
        let rel = Relation::Set(vec![Allen::OverlappedBy, Allen::Finishes]);
        assert!(
            holds(&rel, ends((4, 9), (0, 5))),
            "the object leaves during the pick"
        );
        assert!(holds(&rel, ends((4, 9), (0, 9))), "or as it ends");
        assert!(!holds(&rel, ends((4, 9), (0, 10))), "not after it");
        assert!(!holds(&rel, ends((4, 9), (0, 4))), "nor before it starts");
    }

    #[test]
    fn unary_constraints_read_duration_release_and_deadline() {
        let r = Range::new(5, i64::MAX);
        assert!(unary_holds(UnaryKind::Duration, (1, 6), r));
        assert!(!unary_holds(UnaryKind::Duration, (1, 5), r));
        assert!(unary_holds(UnaryKind::Release, (5, 5), r));
        assert!(!unary_holds(UnaryKind::Deadline, (0, 4), r));
    }
}
