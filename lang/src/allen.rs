//! Allen's interval relations with metric bounds, and convex disjunctions of them, as difference
//! constraints between the end points of two intervals (see `language.md`, "Temporal relations").
//!
//! The same relations serve time (fluents) and space (one axis of a rectangle in ARA+).

use std::fmt;

/// "No bound" on the upper side of a range.
pub const INF: i64 = i64::MAX;
/// "No bound" on the lower side of a range.
pub const NEG_INF: i64 = i64::MIN;

/// A closed range of integers `[lo, hi]`; `hi == INF` and `lo == NEG_INF` mean unbounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Range {
    /// Lower bound, or [`NEG_INF`].
    pub lo: i64,
    /// Upper bound, or [`INF`].
    pub hi: i64,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn new(lo: i64, hi: i64) -> Self {
        Range { lo, hi }
    }
    /// `[v, v]`.
    pub const fn exact(v: i64) -> Self {
        Range { lo: v, hi: v }
    }
    /// `[lo, inf)`.
    pub const fn at_least(lo: i64) -> Self {
        Range { lo, hi: INF }
    }
    /// The default bound of most relations: `[1, inf)`.
    pub const POSITIVE: Range = Range::at_least(1);
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lo = if self.lo == NEG_INF {
            "-inf".to_string()
        } else {
            self.lo.to_string()
        };
        if self.hi == INF {
            write!(f, "[{lo},inf)")
        } else {
            write!(f, "[{lo},{}]", self.hi)
        }
    }
}

/// One end point of the two intervals a relation `A rel B` speaks of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum End {
    /// a⁻, the start of A.
    AStart,
    /// a⁺, the end of A.
    AEnd,
    /// b⁻, the start of B.
    BStart,
    /// b⁺, the end of B.
    BEnd,
}

/// A difference constraint `x − y ∈ range` between end points of A and B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Difference {
    /// The minuend.
    pub x: End,
    /// The subtrahend.
    pub y: End,
    /// The admissible values of `x − y`.
    pub range: Range,
}

/// The thirteen atomic relations of Allen's interval algebra.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Allen {
    /// A ends before B starts.
    Before,
    /// A starts after B ends.
    After,
    /// A ends exactly when B starts.
    Meets,
    /// A starts exactly when B ends.
    MetBy,
    /// A starts first and ends inside B.
    Overlaps,
    /// B starts first and ends inside A.
    OverlappedBy,
    /// A lies strictly inside B.
    During,
    /// B lies strictly inside A.
    Contains,
    /// Same start, A ends first.
    Starts,
    /// Same start, B ends first.
    StartedBy,
    /// Same end, A starts last.
    Finishes,
    /// Same end, B starts last.
    FinishedBy,
    /// Same start and end.
    Equals,
}

use End::*;

impl Allen {
    /// All thirteen, in a fixed order.
    pub const ALL: [Allen; 13] = [
        Allen::Before,
        Allen::After,
        Allen::Meets,
        Allen::MetBy,
        Allen::Overlaps,
        Allen::OverlappedBy,
        Allen::During,
        Allen::Contains,
        Allen::Starts,
        Allen::StartedBy,
        Allen::Finishes,
        Allen::FinishedBy,
        Allen::Equals,
    ];

    /// Reads a relation name: long (`met-by`), short (`mi`) or the paper's inverse (`m^-1`).
    pub fn from_name(name: &str) -> Option<Allen> {
        let name = name
            .strip_suffix("^-1")
            .map_or_else(|| name.to_string(), |base| format!("{base}i"));
        Some(match name.as_str() {
            "before" | "b" => Allen::Before,
            "after" | "bi" => Allen::After,
            "meets" | "m" => Allen::Meets,
            "met-by" | "mi" => Allen::MetBy,
            "overlaps" | "o" => Allen::Overlaps,
            "overlapped-by" | "oi" => Allen::OverlappedBy,
            "during" | "d" => Allen::During,
            "contains" | "di" => Allen::Contains,
            "starts" | "s" => Allen::Starts,
            "started-by" | "si" => Allen::StartedBy,
            "finishes" | "f" => Allen::Finishes,
            "finished-by" | "fi" => Allen::FinishedBy,
            "equals" | "eq" => Allen::Equals,
            _ => return None,
        })
    }

    /// The long name used in the language.
    pub fn name(self) -> &'static str {
        match self {
            Allen::Before => "before",
            Allen::After => "after",
            Allen::Meets => "meets",
            Allen::MetBy => "met-by",
            Allen::Overlaps => "overlaps",
            Allen::OverlappedBy => "overlapped-by",
            Allen::During => "during",
            Allen::Contains => "contains",
            Allen::Starts => "starts",
            Allen::StartedBy => "started-by",
            Allen::Finishes => "finishes",
            Allen::FinishedBy => "finished-by",
            Allen::Equals => "equals",
        }
    }

    /// How many metric bounds the relation takes.
    pub fn arity(self) -> usize {
        match self {
            Allen::Meets | Allen::MetBy | Allen::Equals => 0,
            Allen::Overlaps | Allen::OverlappedBy => 3,
            Allen::During | Allen::Contains => 2,
            _ => 1,
        }
    }

    /// Signs of D0 = b⁻−a⁻, D1 = b⁺−a⁻, D2 = b⁻−a⁺, D3 = b⁺−a⁺ (−1, 0 or +1).
    pub fn signs(self) -> [i8; 4] {
        match self {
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

    /// The difference constraints of the relation with the given bounds; missing bounds take
    /// the default `[1, inf)`. The caller checks `bounds.len() <= self.arity()`.
    pub fn differences(self, bounds: &[Range]) -> Vec<Difference> {
        let b = |k: usize| bounds.get(k).copied().unwrap_or(Range::POSITIVE);
        let d = |x, y, range| Difference { x, y, range };
        let zero = Range::exact(0);
        match self {
            Allen::Before => vec![d(BStart, AEnd, b(0))],
            Allen::After => vec![d(AStart, BEnd, b(0))],
            Allen::Meets => vec![d(BStart, AEnd, zero)],
            Allen::MetBy => vec![d(AStart, BEnd, zero)],
            Allen::Overlaps => vec![
                d(BStart, AStart, b(0)),
                d(AEnd, BStart, b(1)),
                d(BEnd, AEnd, b(2)),
            ],
            Allen::OverlappedBy => vec![
                d(AStart, BStart, b(0)),
                d(BEnd, AStart, b(1)),
                d(AEnd, BEnd, b(2)),
            ],
            Allen::During => vec![d(AStart, BStart, b(0)), d(BEnd, AEnd, b(1))],
            Allen::Contains => vec![d(BStart, AStart, b(0)), d(AEnd, BEnd, b(1))],
            Allen::Starts => vec![d(AStart, BStart, zero), d(BEnd, AEnd, b(0))],
            Allen::StartedBy => vec![d(AStart, BStart, zero), d(AEnd, BEnd, b(0))],
            Allen::Finishes => vec![d(AStart, BStart, b(0)), d(AEnd, BEnd, zero)],
            Allen::FinishedBy => vec![d(BStart, AStart, b(0)), d(AEnd, BEnd, zero)],
            Allen::Equals => vec![d(AStart, BStart, zero), d(AEnd, BEnd, zero)],
        }
    }
}

impl fmt::Display for Allen {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A relation between two intervals: one atomic relation with metric bounds, or a convex set
/// of atomic relations without bounds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Relation {
    /// An atomic relation with up to [`Allen::arity`] bounds.
    Atomic(Allen, Vec<Range>),
    /// A convex disjunction (checked by [`Relation::convex_set`]).
    Set(Vec<Allen>),
}

/// A set of atomic relations that is not convex.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NotConvex {
    /// The smallest convex set that contains the given one.
    pub hull: Vec<Allen>,
}

/// The four differences D0..D3 as (x, y) pairs: D0 = b⁻−a⁻, D1 = b⁺−a⁻, D2 = b⁻−a⁺, D3 = b⁺−a⁺.
const DIFFS: [(End, End); 4] = [
    (BStart, AStart),
    (BEnd, AStart),
    (BStart, AEnd),
    (BEnd, AEnd),
];

/// The per-difference hull of a set of atomic relations, as `(min sign, max sign)` pairs.
fn sign_hull(rels: &[Allen]) -> [(i8, i8); 4] {
    let mut hull = [(i8::MAX, i8::MIN); 4];
    for r in rels {
        for (h, s) in hull.iter_mut().zip(r.signs()) {
            h.0 = h.0.min(s);
            h.1 = h.1.max(s);
        }
    }
    hull
}

impl Relation {
    /// Builds a disjunction, checking that it is convex. Duplicates are removed and the members
    /// sorted; a non-convex set is refused with the smallest convex set containing it.
    pub fn convex_set(rels: &[Allen]) -> Result<Relation, NotConvex> {
        let mut set: Vec<Allen> = rels.to_vec();
        set.sort();
        set.dedup();
        let hull = sign_hull(&set);
        let closure: Vec<Allen> = Allen::ALL
            .iter()
            .copied()
            .filter(|r| {
                r.signs()
                    .iter()
                    .zip(hull)
                    .all(|(s, (lo, hi))| lo <= *s && *s <= hi)
            })
            .collect();
        let mut closure_sorted = closure.clone();
        closure_sorted.sort();
        if closure_sorted == set {
            Ok(Relation::Set(set))
        } else {
            Err(NotConvex {
                hull: closure_sorted,
            })
        }
    }

    /// The difference constraints the relation posts.
    pub fn differences(&self) -> Vec<Difference> {
        match self {
            Relation::Atomic(rel, bounds) => rel.differences(bounds),
            Relation::Set(rels) => {
                let hull = sign_hull(rels);
                DIFFS
                    .iter()
                    .zip(hull)
                    .filter_map(|(&(x, y), (lo, hi))| {
                        let lo = match lo {
                            -1 => NEG_INF,
                            0 => 0,
                            _ => 1,
                        };
                        let hi = match hi {
                            1 => INF,
                            0 => 0,
                            _ => -1,
                        };
                        (lo != NEG_INF || hi != INF).then_some(Difference {
                            x,
                            y,
                            range: Range::new(lo, hi),
                        })
                    })
                    .collect()
            }
        }
    }
}

impl fmt::Display for Relation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Relation::Atomic(rel, bounds) => {
                write!(f, "{rel}")?;
                for b in bounds {
                    write!(f, "{b}")?;
                }
                Ok(())
            }
            Relation::Set(rels) => {
                let names: Vec<&str> = rels.iter().map(|r| r.name()).collect();
                write!(f, "{{{}}}", names.join(", "))
            }
        }
    }
}

/// A unary temporal constraint keyword.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryKind {
    /// `duration [l,u]`: end − start.
    Duration,
    /// `release [l,u]`: the start.
    Release,
    /// `deadline [l,u]`: the end.
    Deadline,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_in_all_three_forms() {
        for r in Allen::ALL {
            assert_eq!(Allen::from_name(r.name()), Some(r));
        }
        assert_eq!(Allen::from_name("m^-1"), Some(Allen::MetBy));
        assert_eq!(Allen::from_name("b^-1"), Some(Allen::After));
        assert_eq!(Allen::from_name("di"), Some(Allen::Contains));
        assert_eq!(Allen::from_name("sideways"), None);
    }

    #[test]
    fn every_atomic_relation_is_convex_alone() {
        for r in Allen::ALL {
            assert_eq!(Relation::convex_set(&[r]), Ok(Relation::Set(vec![r])));
        }
    }

    #[test]
    fn before_or_meets_is_convex_and_posts_a_plus_le_b_minus() {
        let rel = Relation::convex_set(&[Allen::Before, Allen::Meets]).unwrap();
        let diffs = rel.differences();
        assert!(diffs.contains(&Difference {
            x: BStart,
            y: AEnd,
            range: Range::at_least(0)
        }));
    }

    #[test]
    fn starts_or_overlaps_posts_the_papers_place_constraint() {
        let rel = Relation::convex_set(&[Allen::Starts, Allen::Overlaps]).unwrap();
        let diffs = rel.differences();
        // b⁻ − a⁻ ≥ 0 (the effect starts no earlier than the action), b⁺ − a⁺ ≥ 1.
        assert!(diffs.contains(&Difference {
            x: BStart,
            y: AStart,
            range: Range::at_least(0)
        }));
        assert!(diffs.contains(&Difference {
            x: BEnd,
            y: AEnd,
            range: Range::at_least(1)
        }));
    }

    #[test]
    fn before_or_after_is_not_convex_and_names_its_hull() {
        let err = Relation::convex_set(&[Allen::Before, Allen::After]).unwrap_err();
        assert_eq!(
            err.hull.len(),
            13,
            "the hull of before|after is every relation"
        );
        let err = Relation::convex_set(&[Allen::Before, Allen::Overlaps]).unwrap_err();
        assert_eq!(err.hull, vec![Allen::Before, Allen::Meets, Allen::Overlaps]);
    }

    #[test]
    fn atomic_defaults_are_one_to_infinity() {
        let d = Allen::During.differences(&[]);
        assert_eq!(d.len(), 2);
        assert!(d.iter().all(|c| c.range == Range::POSITIVE));
    }
}
