//! Tests of the network against Floyd–Warshall, and of undo, refusals and explanations.

use super::{SparseStn, WITNESSES};
use crate::backtrack::{Backtrack, Level};
use crate::temporal::allen::Range;
use crate::temporal::conformance::{floyd_warshall, ops, Op};
use crate::temporal::moves::{Apart, Lane};
use crate::temporal::stn::{Cause, TimePoint};
use proptest::prelude::*;

/// Every kept solution of `stn`, by point: what [`Apart::In`] may point at.
fn lanes(stn: &SparseStn) -> Vec<Lane> {
    let mut v = vec![Lane::Earliest, Lane::Latest];
    if stn.witnessed {
        v.extend((0..WITNESSES as u8).map(Lane::Witness));
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// `apart` (and `apart_after_newest`) says "no" exactly when the reference distance
    /// exceeds `k`, and the kept solution it names shows it; a point whose place in a
    /// kept solution changed is never reported unmoved.
    #[test]
    fn evidence_shows_the_answer_and_every_move_is_stamped(
        n0 in 2usize..10,
        script in ops(30),
        witnessed: bool,
    ) {
        let h = 50;
        let mut stn = if witnessed {
            SparseStn::witnessed(h, 3)
        } else {
            SparseStn::with_capacity(h, 3)
        };
        for _ in 1..n0 {
            stn.add_point();
        }
        let mut edges: Vec<(usize, usize, i64)> = Vec::new();
        let mut saved: Vec<(Level, usize)> = Vec::new();
        for op in &script {
            let tick = stn.now();
            let before: Vec<Vec<i64>> = (0..stn.len())
                .map(|p| lanes(&stn).iter().map(|&l| stn.in_lane(TimePoint(p as u32), l)).collect())
                .collect();
            let n = stn.len();
            match *op {
                Op::AddPoint => {
                    stn.add_point();
                }
                Op::Edge(u, v, w) => {
                    let (u, v) = (u % n, v % n);
                    if stn.add_edge(TimePoint(u as u32), TimePoint(v as u32), w).is_ok() {
                        edges.push((u, v, w));
                    }
                }
                // (One edge at a time here: what "the newest edge" is asked about.)
                Op::Constrain(..) => {}
                Op::Checkpoint => saved.push((stn.save_state(), edges.len())),
                Op::Restore => {
                    if let Some((cp, len)) = saved.pop() {
                        stn.restore(cp);
                        edges.truncate(len);
                    }
                }
            }
            for (p, was) in before.iter().enumerate().take(stn.len()) {
                let p = TimePoint(p as u32);
                for (&lane, &old) in lanes(&stn).iter().zip(was) {
                    if stn.in_lane(p, lane) != old {
                        prop_assert!(!stn.unmoved(p, lane, tick), "{:?} moved in {:?}", p, lane);
                    }
                }
            }
            let Some(d) = floyd_warshall(stn.len(), h, &edges) else {
                return Err(TestCaseError::fail("the kept edges are inconsistent"));
            };
            for (i, row) in d.iter().enumerate() {
                for (j, &dij) in row.iter().enumerate() {
                    let (x, y) = (TimePoint(i as u32), TimePoint(j as u32));
                    for k in [dij - 1, dij] {
                        // (Asked first, before a search from x fills the memo: the
                        // searches through the newest edge decide it.)
                        let after_newest = stn.apart_after_newest(x, y, k).is_some();
                        prop_assert_eq!(after_newest, dij > k, "through the newest edge");
                        let got = stn.apart(x, y, k);
                        prop_assert_eq!(got.is_some(), dij > k);
                        if let Some(Apart::In(lane)) = got {
                            prop_assert!(stn.in_lane(y, lane) - stn.in_lane(x, lane) > k);
                        }
                    }
                }
            }
        }
    }
}
#[test]
fn restore_removes_points_and_edges_added_since_the_save() {
    let mut stn = SparseStn::with_capacity(100, 4);
    let a = stn.add_point();
    let b = stn.add_point();
    stn.constrain(a, b, Range::exact(0)).unwrap();
    let cp = stn.save_state();
    let more: Vec<_> = (0..20).map(|_| stn.add_point()).collect();
    stn.constrain(a, more[19], Range::new(1, 5)).unwrap();
    stn.constrain(more[19], b, Range::new(-3, 50)).unwrap();
    assert_eq!(stn.distance(a, b), 0);
    stn.restore(cp);
    assert_eq!(stn.len(), 3);
    assert_eq!(stn.edge_count(), 2);
    assert_eq!(stn.distance(a, b), 0);
    assert_eq!(stn.bounds(a), (0, 100));
}

#[test]
fn a_cycle_away_from_the_origin_is_refused() {
    let mut stn = SparseStn::new(1000);
    let a = stn.add_point();
    let b = stn.add_point();
    let c = stn.add_point();
    stn.constrain(a, b, Range::new(1, 10)).unwrap();
    stn.constrain(b, c, Range::new(1, 10)).unwrap();
    let before = stn.changes();
    assert!(stn.constrain(c, a, Range::new(-1, 100)).is_err());
    assert_eq!(stn.changes(), before, "nothing left behind");
    assert!(stn.constrain(c, a, Range::new(-20, 100)).is_ok());
    assert_eq!(stn.distance(a, c), 20);
    assert_eq!(stn.distance(c, a), -2);
}

#[test]
fn an_explanation_within_a_known_distance_names_what_the_whole_search_names() {
    // A chain a -> b -> c of causes 1 and 2, and a looser way round through d (cause 3).
    let mut stn = SparseStn::witnessed(1000, 8);
    let p: Vec<_> = (0..4).map(|_| stn.add_point()).collect();
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    for (x, y, r, cause) in [
        (a, b, Range::new(3, 10), 1),
        (b, c, Range::new(4, 10), 2),
        (a, d, Range::new(0, 5), 3),
        (d, c, Range::new(0, 5), 3),
    ] {
        stn.set_cause(Cause(cause));
        assert!(stn.constrain(x, y, r).is_ok());
    }
    // d(c, a) = -7: a is at least 7 before c.
    assert_eq!(stn.distance(c, a), -7);
    let causes = |k: i64| {
        let mut out = Vec::new();
        let found = stn.explain_at_most(c, a, k, &mut |x| out.push(x.0));
        out.sort_unstable();
        (found, out)
    };
    let mut whole = Vec::new();
    assert!(stn.explain(c, a, &mut |x| whole.push(x.0)));
    whole.sort_unstable();
    assert_eq!(whole, vec![1, 2]);
    assert_eq!(causes(-1), (true, whole.clone()), "within a true bound");
    assert_eq!(
        causes(-7),
        (true, whole.clone()),
        "within the distance itself"
    );
    assert_eq!(causes(-8), (true, whole), "a wrong bound: the whole search");
}
