//! The tests every simple temporal network of this crate must pass, against a plain reference:
//! Floyd–Warshall from scratch over the constraints posted so far. One harness serves the
//! all-pairs [`Stn`] and the [`SparseStn`], with witness solutions and without.

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use super::allen::Range;
use super::sparse::SparseStn;
use super::stn::{Cause, Inconsistent, Stn, TimePoint};
use crate::backtrack::Backtrack;

/// How the harness makes an empty network: for `[0, horizon]`, with room for `points`.
pub type Make<N> = fn(i64, usize) -> N;

/// The all-pairs network.
const ALL_PAIRS: Make<Stn> = Stn::with_capacity;
/// The sparse network as the layouts make it: bounds, edges and a memo.
const SPARSE: Make<SparseStn> = SparseStn::with_capacity;
/// The sparse network as the planner makes it: with witness solutions.
const WITNESSED: Make<SparseStn> = SparseStn::witnessed;

/// What the harness asks of a network, beside saving and restoring its state.
pub trait UnderTest: Backtrack {
    /// A new point.
    fn add_point(&mut self) -> TimePoint;
    /// Posts `t(v) − t(u) ≤ w`.
    fn add_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent>;
    /// Posts `t(y) − t(x) ∈ range`.
    fn constrain(&mut self, x: TimePoint, y: TimePoint, range: Range) -> Result<(), Inconsistent>;
    /// How many changes it holds (the same after a call that changed nothing).
    fn changes(&self) -> usize;
    /// How many points.
    fn len(&self) -> usize;
    /// The tightest upper bound on `t(y) − t(x)`.
    fn distance(&self, x: TimePoint, y: TimePoint) -> i64;
    /// Is `d(x, y) ≤ k`?
    fn distance_at_most(&self, x: TimePoint, y: TimePoint, k: i64) -> bool;
    /// The earliest time of `p`.
    fn lower(&self, p: TimePoint) -> i64;
    /// `[lower, upper]` of `p`.
    fn bounds(&self, p: TimePoint) -> (i64, i64);
    /// Posts `t(p) ∈ range`.
    fn bound(&mut self, p: TimePoint, range: Range) -> Result<(), Inconsistent> {
        self.constrain(TimePoint::ORIGIN, p, range)
    }
    /// The cause of what is posted next.
    fn set_cause(&mut self, c: Cause);
    /// The causes on a shortest path from `x` to `y`.
    fn explain(&self, x: TimePoint, y: TimePoint, f: &mut dyn FnMut(Cause)) -> bool;
    /// Whether the network's own invariants hold (the sparse network's witnesses).
    fn invariants_hold(&self) -> bool {
        true
    }
    /// Makes `p` (equal to `q` already) frozen, if the network can: whether it did.
    fn freeze(&mut self, _p: TimePoint, _q: TimePoint) -> bool {
        false
    }
}

macro_rules! under_test {
    ($net:ty $(, freeze = $freeze:ident)? $(, check = $check:ident)?) => {
        impl UnderTest for $net {
            $(
                fn invariants_hold(&self) -> bool {
                    <$net>::$check(self)
                }
            )?
            $(
                fn freeze(&mut self, p: TimePoint, q: TimePoint) -> bool {
                    <$net>::$freeze(self, p, q);
                    true
                }
            )?
            fn add_point(&mut self) -> TimePoint {
                <$net>::add_point(self)
            }
            fn add_edge(&mut self, u: TimePoint, v: TimePoint, w: i64) -> Result<(), Inconsistent> {
                <$net>::add_edge(self, u, v, w)
            }
            fn constrain(
                &mut self,
                x: TimePoint,
                y: TimePoint,
                range: Range,
            ) -> Result<(), Inconsistent> {
                <$net>::constrain(self, x, y, range)
            }
            fn changes(&self) -> usize {
                <$net>::changes(self)
            }
            fn len(&self) -> usize {
                <$net>::len(self)
            }
            fn distance(&self, x: TimePoint, y: TimePoint) -> i64 {
                <$net>::distance(self, x, y)
            }
            fn distance_at_most(&self, x: TimePoint, y: TimePoint, k: i64) -> bool {
                <$net>::distance_at_most(self, x, y, k)
            }
            fn lower(&self, p: TimePoint) -> i64 {
                <$net>::lower(self, p)
            }
            fn set_cause(&mut self, c: Cause) {
                <$net>::set_cause(self, c)
            }
            fn explain(&self, x: TimePoint, y: TimePoint, f: &mut dyn FnMut(Cause)) -> bool {
                <$net>::explain(self, x, y, f)
            }
            fn bounds(&self, p: TimePoint) -> (i64, i64) {
                <$net>::bounds(self, p)
            }
        }
    };
}

under_test!(Stn, freeze = freeze);
under_test!(SparseStn, check = witnesses_hold);

/// The reference: Floyd–Warshall from scratch over every constraint posted so far (point 0
/// the origin, every point in `[0, h]`); `None` when they are inconsistent.
pub fn floyd_warshall(n: usize, h: i64, edges: &[(usize, usize, i64)]) -> Option<Vec<Vec<i64>>> {
    const BIG: i64 = i64::MAX / 4;
    let mut d = vec![vec![BIG; n]; n];
    for (i, row) in d.iter_mut().enumerate() {
        row[i] = 0;
    }
    for row in d.iter_mut().skip(1) {
        row[0] = row[0].min(0);
    }
    for cell in d[0].iter_mut().skip(1) {
        *cell = (*cell).min(h);
    }
    for &(u, v, w) in edges {
        d[u][v] = d[u][v].min(w);
    }
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                let c = d[i][k].saturating_add(d[k][j]);
                if c < d[i][j] {
                    d[i][j] = c;
                }
            }
        }
        // A negative cycle through the first k points: stop here, before further rounds
        // compound the negative values (they grow geometrically) past `i64`.
        if (0..n).any(|i| d[i][i] < 0) {
            return None;
        }
    }
    Some(d)
}

/// One step of a random script.
#[derive(Clone, Debug)]
pub enum Op {
    /// `t(v) − t(u) ≤ w` (indices taken modulo the points there are).
    Edge(usize, usize, i64),
    /// `t(v) − t(u) ∈ [lo, hi]`: two edges posted as one change, all or nothing.
    Constrain(usize, usize, i64, i64),
    /// A new point.
    AddPoint,
    /// The state saved.
    Checkpoint,
    /// Back to the last state saved.
    Restore,
}

/// Random scripts over up to `n` point indices.
pub fn ops(n: usize) -> impl Strategy<Value = Vec<Op>> {
    let op = prop_oneof![
        6 => (0..n, 0..n, -5i64..40).prop_map(|(u, v, w)| Op::Edge(u, v, w)),
        2 => (0..n, 0..n, -5i64..20, 0i64..20)
            .prop_map(|(u, v, lo, span)| Op::Constrain(u, v, lo, lo + span)),
        1 => Just(Op::Checkpoint),
        1 => Just(Op::AddPoint),
        1 => Just(Op::Restore),
    ];
    proptest::collection::vec(op, 0..200)
}

/// Runs `script` on a network of `N` with `n0` points and on the reference: the same verdict
/// for every edge, the same distances (and bounded queries) after every step.
pub fn matches_floyd_warshall<N: UnderTest>(
    make: Make<N>,
    n0: usize,
    script: &[Op],
) -> Result<(), TestCaseError> {
    let h = 50;
    let mut stn = make(h, 3);
    for _ in 1..n0 {
        stn.add_point();
    }
    let mut n = n0;
    let mut edges: Vec<(usize, usize, i64)> = Vec::new();
    let mut saved: Vec<(crate::backtrack::Level, usize, usize)> = Vec::new();
    for op in script {
        match *op {
            Op::AddPoint => {
                prop_assert_eq!(stn.add_point(), TimePoint(n as u32));
                n += 1;
            }
            Op::Edge(u, v, w) => {
                let (u, v) = (u % n, v % n);
                let mut with = edges.clone();
                with.push((u, v, w));
                let reference = floyd_warshall(n, h, &with);
                let got = stn.add_edge(TimePoint(u as u32), TimePoint(v as u32), w);
                prop_assert_eq!(got.is_ok(), reference.is_some());
                if got.is_ok() {
                    edges = with;
                }
            }
            Op::Constrain(u, v, lo, hi) => {
                let (u, v) = (u % n, v % n);
                let mut with = edges.clone();
                with.extend([(u, v, hi), (v, u, -lo)]);
                let reference = floyd_warshall(n, h, &with);
                let got =
                    stn.constrain(TimePoint(u as u32), TimePoint(v as u32), Range::new(lo, hi));
                prop_assert_eq!(got.is_ok(), reference.is_some());
                if got.is_ok() {
                    edges = with;
                }
            }
            Op::Checkpoint => saved.push((stn.save_state(), edges.len(), n)),
            Op::Restore => {
                if let Some((cp, len, points)) = saved.pop() {
                    stn.restore(cp);
                    edges.truncate(len);
                    n = points;
                }
            }
        }
        prop_assert_eq!(stn.len(), n);
        prop_assert!(stn.invariants_hold());
        let Some(reference) = floyd_warshall(n, h, &edges) else {
            return Err(TestCaseError::fail(
                "the reference found the kept edges inconsistent",
            ));
        };
        for (i, row) in reference.iter().enumerate() {
            for (j, want) in row.iter().enumerate() {
                let (x, y) = (TimePoint(i as u32), TimePoint(j as u32));
                prop_assert_eq!(stn.distance(x, y), *want);
                prop_assert!(stn.distance_at_most(x, y, *want));
                prop_assert!(!stn.distance_at_most(x, y, *want - 1));
            }
        }
    }
    Ok(())
}

/// A chain of 40 points from a network made for 2: every distance kept through its growth.
pub fn growing_keeps_every_distance<N: UnderTest>(make: Make<N>) {
    let mut stn = make(1000, 2);
    let pts: Vec<_> = (0..40).map(|_| stn.add_point()).collect();
    for w in pts.windows(2) {
        assert!(stn.constrain(w[0], w[1], Range::new(1, 3)).is_ok());
    }
    assert_eq!(stn.lower(pts[39]), 39);
    assert_eq!(stn.distance(pts[0], pts[39]), 117);
}

/// Bounds follow the constraints, and undo restores them.
pub fn bounds_follow_constraints_and_undo_restores_them<N: UnderTest>(make: Make<N>) {
    let mut stn = make(100, 4);
    let a = stn.add_point();
    let b = stn.add_point();
    assert!(stn.bound(a, Range::new(10, 20)).is_ok());
    let cp = stn.save_state();
    assert!(stn.constrain(a, b, Range::new(5, 5)).is_ok());
    assert_eq!(stn.bounds(b), (15, 25));
    assert_eq!(stn.distance(a, b), 5);
    stn.restore(cp);
    assert_eq!(stn.bounds(b), (0, 100));
    assert_eq!(stn.bounds(a), (10, 20));
}

/// A negative cycle is refused, naming where it closed, and leaves nothing behind.
pub fn a_negative_cycle_is_refused_and_leaves_the_network_untouched<N: UnderTest>(make: Make<N>) {
    let mut stn = make(100, 4);
    let a = stn.add_point();
    let b = stn.add_point();
    assert!(stn.constrain(a, b, Range::at_least(10)).is_ok());
    let before = stn.changes();
    let err = stn.constrain(b, a, Range::at_least(1)).err();
    assert_eq!(err.map(|e| e.from), Some(a));
    assert_eq!(stn.changes(), before);
    assert_eq!(stn.distance(b, a), -10);
}

/// Every point lies in `[0, horizon]`.
pub fn points_past_the_horizon_are_inconsistent<N: UnderTest>(make: Make<N>) {
    let mut stn = make(10, 2);
    let a = stn.add_point();
    assert!(stn.bound(a, Range::exact(11)).is_err());
    assert!(stn.bound(a, Range::exact(10)).is_ok());
}

#[test]
fn both_networks_follow_constraints_refuse_cycles_and_keep_to_the_horizon() {
    bounds_follow_constraints_and_undo_restores_them(ALL_PAIRS);
    bounds_follow_constraints_and_undo_restores_them(SPARSE);
    bounds_follow_constraints_and_undo_restores_them(WITNESSED);
    a_negative_cycle_is_refused_and_leaves_the_network_untouched(ALL_PAIRS);
    a_negative_cycle_is_refused_and_leaves_the_network_untouched(SPARSE);
    a_negative_cycle_is_refused_and_leaves_the_network_untouched(WITNESSED);
    points_past_the_horizon_are_inconsistent(ALL_PAIRS);
    points_past_the_horizon_are_inconsistent(SPARSE);
    points_past_the_horizon_are_inconsistent(WITNESSED);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn the_all_pairs_network_matches_floyd_warshall_with_undo(n0 in 2usize..12, script in ops(40)) {
        matches_floyd_warshall(ALL_PAIRS, n0, &script)?;
    }

    #[test]
    fn the_sparse_network_matches_floyd_warshall_with_undo(n0 in 2usize..12, script in ops(40)) {
        matches_floyd_warshall(SPARSE, n0, &script)?;
        matches_floyd_warshall(WITNESSED, n0, &script)?;
    }

    #[test]
    fn both_networks_explain_by_paths_that_alone_give_the_distance_or_the_refusal(
        n in 2usize..8,
        script in proptest::collection::vec((0usize..8, 0usize..8, -30i64..30, any::<bool>()), 1..30),
    ) {
        explanations_are_paths(ALL_PAIRS, n, &script)?;
        explanations_are_paths(SPARSE, n, &script)?;
        explanations_are_paths(WITNESSED, n, &script)?;
    }
}

#[test]
fn the_reference_refuses_dense_negative_cycles_without_overflow() {
    // Every pair of 39 points at least 1 apart both ways: without stopping at the first
    // negative cycle, the rounds compound the distances to about -2.5e29, far past `i64`.
    let n = 40;
    let edges: Vec<_> = (1..n)
        .flat_map(|i| (1..n).filter(move |&j| j != i).map(move |j| (i, j, -1)))
        .collect();
    assert!(floyd_warshall(n, 50, &edges).is_none());
}

#[test]
fn both_networks_keep_every_distance_through_growth() {
    growing_keeps_every_distance(ALL_PAIRS);
    growing_keeps_every_distance(SPARSE);
    growing_keeps_every_distance(WITNESSED);
}

/// The edges among `posted` whose causes `net.explain(x, y)` names (edge `i` posted with
/// cause `i + 1`; the points' bounds, cause 0, the reference adds by itself).
fn explaining<N: UnderTest>(
    net: &N,
    posted: &[(usize, usize, i64)],
    x: usize,
    y: usize,
) -> Result<Vec<(usize, usize, i64)>, TestCaseError> {
    let mut causes = Vec::new();
    let found = net.explain(TimePoint(x as u32), TimePoint(y as u32), &mut |c| {
        causes.push(c.0)
    });
    prop_assert!(found, "a path from {} to {}", x, y);
    let mut out = Vec::new();
    for c in causes.into_iter().filter(|&c| c > 0) {
        prop_assert!(
            (c as usize) <= posted.len(),
            "cause {} of an undone edge",
            c
        );
        out.push(posted[c as usize - 1]);
    }
    Ok(out)
}

/// Explanations are paths of posted edges: those edges alone give the distance asked about,
/// or with a refused edge close a negative cycle; after an undo they name only what is left.
/// `script`: `(u, v, w, freeze)`, indices modulo `n` points (`freeze`: make `u` equal to `v`
/// and freeze it, where the network can).
pub fn explanations_are_paths<N: UnderTest>(
    make: Make<N>,
    n: usize,
    script: &[(usize, usize, i64, bool)],
) -> Result<(), TestCaseError> {
    let h = 50;
    let mut net = make(h, 4);
    for _ in 1..n {
        net.add_point();
    }
    // Every edge as posted (refused ones too, to keep indices = causes - 1).
    let mut posted: Vec<(usize, usize, i64)> = Vec::new();
    let mut frozen = vec![false; n];
    let half = script.len() / 2;
    let mut mark = None;
    for (k, &(u, v, w, freeze)) in script.iter().enumerate() {
        if k == half {
            mark = Some((net.save_state(), posted.len(), frozen.clone()));
        }
        let (u, v) = (u % n, v % n);
        if u == v || frozen[u] || frozen[v] {
            continue;
        }
        posted.push((u, v, w));
        net.set_cause(Cause(posted.len() as u32));
        match net.add_edge(TimePoint(u as u32), TimePoint(v as u32), w) {
            Err(e) => {
                // The path from the refused edge's head back to its tail, with it, is
                // already inconsistent on its own.
                let mut sub = explaining(&net, &posted, e.to.0 as usize, e.from.0 as usize)?;
                sub.push((u, v, w));
                prop_assert!(floyd_warshall(n, h, &sub).is_none(), "{:?}", sub);
            }
            Ok(()) if freeze && u != 0 => {
                // Make u equal to v and freeze it: later paths may pass through it.
                posted.push((v, u, -w));
                net.set_cause(Cause(posted.len() as u32));
                let equal = net
                    .add_edge(TimePoint(v as u32), TimePoint(u as u32), -w)
                    .is_ok();
                if equal && w == 0 && net.freeze(TimePoint(u as u32), TimePoint(v as u32)) {
                    frozen[u] = true;
                }
            }
            Ok(()) => {}
        }
    }
    let check = |net: &N, frozen: &[bool], upto: usize| -> Result<(), TestCaseError> {
        for x in 0..n {
            for y in 0..n {
                if frozen[x] || frozen[y] {
                    continue;
                }
                let sub = explaining(net, &posted[..upto], x, y)?;
                let reference = floyd_warshall(n, h, &sub);
                prop_assert!(reference.is_some());
                let d = reference.map_or(i64::MAX, |d| d[x][y]);
                prop_assert_eq!(
                    d,
                    net.distance(TimePoint(x as u32), TimePoint(y as u32)),
                    "{:?}",
                    sub
                );
            }
        }
        Ok(())
    };
    check(&net, &frozen, posted.len())?;
    if let Some((cp, upto, was_frozen)) = mark {
        net.restore(cp);
        check(&net, &was_frozen, upto)?;
    }
    Ok(())
}
