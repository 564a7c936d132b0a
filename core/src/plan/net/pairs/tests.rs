//! The pair sets against the network and against a scan afresh.

use crate::backtrack::Backtrack;
use crate::plan::net::network::InstanceId;
use crate::plan::net::network::NodeId;
use proptest::prelude::*;

use super::Order;
use crate::plan::fixtures::{holdings, program};
use crate::plan::net::chains::Chains;
use crate::plan::net::network::Origin;
use crate::plan::Planner;
use crate::temporal::allen::Range;
use crate::temporal::stn::TimePoint;

/// Three holdings of one arm, each `(start lo, start hi)`, ending 50 to 60 after it.
const TEXT: &str = "resource arm = 1\nconcept thing\n\
    object t0 : thing\nobject t1 : thing\nobject t2 : thing\n\
    fluent h0: holding(t0) [[0,10],[50,70]] uses arm 1\n\
    fluent h1: holding(t1) [[0,10],[50,70]] uses arm 1\n\
    fluent h2: holding(t2) [[0,100],[50,200]] uses arm 1\n";

/// Whether the arm's instance is quiet.
fn quiet(p: &Planner) -> bool {
    p.net.pairs().is_quiet(p.net.view(), InstanceId::new(0))
}

fn pairs(p: &Planner) -> Vec<(u32, u32)> {
    let mut v = p.net.pairs().of_instance(InstanceId::new(0)).to_vec();
    v.sort();
    v
}

#[test]
fn pairs_follow_the_network_and_undo_with_it() {
    let prog = program(&[("p.spl", TEXT)]);
    let mut p = Planner::new(&prog).unwrap();
    p.net.refresh();
    assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
    let m = p.net.save_state();
    p.net.precede(NodeId::new(0), NodeId::new(2)).unwrap();
    p.net.refresh();
    assert_eq!(pairs(&p), vec![(0, 1), (1, 2)]);
    p.net.precede(NodeId::new(1), NodeId::new(2)).unwrap();
    p.net.refresh();
    assert_eq!(pairs(&p), vec![(0, 1)]);
    p.net.restore(m);
    assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
    // A refresh after the undo finds the same as a fresh scan.
    p.net.refresh();
    assert_eq!(pairs(&p), vec![(0, 1), (0, 2), (1, 2)]);
}

#[test]
fn an_instance_without_pairs_stays_quiet_until_its_users_change() {
    // Two holdings far apart, and a third that may overlap the first but is an open goal.
    let text = holdings(
        1,
        [
            [(0, 10), (20, 30)],
            [(100, 110), (150, 160)],
            [(0, 10), (20, 30)],
        ],
    );
    let prog = program(&[("p.spl", &text)]);
    let mut p = Planner::new(&prog).unwrap();
    let open = p.net.instances[InstanceId::new(0)].users[2].0;
    p.net.nodes[open].supported = false;
    assert!(!quiet(&p), "never refreshed");
    p.net.refresh();
    assert!(pairs(&p).is_empty());
    assert!(quiet(&p));
    // Something posted that changes no user: still quiet, and a refresh finds nothing
    // (a debug build refreshes it all the same and checks that nothing changed).
    let (a, b) = (
        p.net.instances[InstanceId::new(0)].users[0].0,
        p.net.instances[InstanceId::new(0)].users[1].0,
    );
    let late = p.net.nodes[b].start;
    p.net.stn.bound(late, Range::new(105, 110)).unwrap();
    p.net.precede(a, b).unwrap();
    assert!(quiet(&p));
    p.net.refresh();
    assert!(pairs(&p).is_empty());
    assert!(quiet(&p));
    // The open goal settled: it counts now, and pairs with the first.
    let m = p.net.save_state();
    p.net.set_supported(open);
    assert!(!quiet(&p), "a user counts that did not");
    p.net.refresh();
    assert_eq!(pairs(&p), vec![(0, 2)]);
    assert!(!quiet(&p), "a pair is open");
    p.net.restore(m);
    p.net.refresh();
    assert!(pairs(&p).is_empty());
    assert!(quiet(&p));
    // A new user: not quiet until refreshed.
    let kind = p.net.nodes[a].kind.clone();
    let u = p
        .net
        .add_node(kind, "new".into(), Origin::Effect, None, true);
    let start = p.net.nodes[u].start;
    p.net.stn.bound(start, Range::new(500, 600)).unwrap();
    p.net.add_user(InstanceId::new(0), u, 1);
    assert!(!quiet(&p), "a user was added");
    p.net.refresh();
    assert!(pairs(&p).is_empty());
    assert!(quiet(&p));
}

/// Every pair of users that stand for their jobs (each its job's first user that
/// counts), of different jobs that may overlap (each from its first user that counts to
/// its last), found afresh: the jobs built anew and each pair's two spans asked of the
/// temporal network.
fn scanned(p: &Planner) -> Vec<(u32, u32)> {
    let inst = &p.net.instances[InstanceId::new(0)];
    let mut jobs = Chains::default();
    jobs.build(p.net.view(), inst);
    let n = inst.users.len() as u32;
    let counts = |k: u32| {
        let node = &p.net.nodes[inst.users[k as usize].0];
        node.alias.is_none() && node.supported
    };
    // A job as a conflict sees it: from its first user that counts to its last.
    let span = |k: u32| {
        let mut members: Vec<u32> = (0..n)
            .filter(|&x| counts(x) && jobs.job(x as usize) == jobs.job(k as usize))
            .collect();
        members.sort_by_key(|&x| jobs.place(x as usize));
        let (first, last) = (members[0], members[members.len() - 1]);
        let node = |x: u32| &p.net.nodes[inst.users[x as usize].0];
        (node(first).start, node(last).end)
    };
    let stands = |k: u32| {
        counts(k) && (0..k).all(|x| !(counts(x) && jobs.job(x as usize) == jobs.job(k as usize)))
    };
    let mut v = Vec::new();
    for b in 0..n {
        for a in 0..b {
            if !(stands(a) && stands(b)) {
                continue;
            }
            let (sa, sb) = (span(a), span(b));
            let may = |x: (TimePoint, TimePoint), y: (TimePoint, TimePoint)| {
                !p.net.stn.distance_at_most(x.0, y.1, 0)
            };
            if counts(a)
                && counts(b)
                && jobs.job(a as usize) != jobs.job(b as usize)
                && may(sa, sb)
                && may(sb, sa)
            {
                v.push((a, b));
            }
        }
    }
    v.sort_unstable();
    v
}

/// A step of [`kept_pairs_are_the_pairs_a_fresh_scan_finds`].
#[derive(Clone, Debug)]
enum Step {
    Precede(usize, usize),
    Window(usize, i64, i64),
    /// Holding `k` meets holding `k + 1`: their jobs become one.
    Link(usize),
    /// Holding `k` counts from now on (an open goal settled).
    Support(usize),
    /// A new holding starting in `[lo, lo + w]`, meeting the last one if `.2`.
    AddUser(i64, i64, bool),
    /// A restore and a new holding before the sets are refreshed, as the search tries a
    /// choice's next resolver (the node and its points take ids the undo freed).
    RestoreThenAdd(i64, i64, bool),
    Save,
    /// A precedence posted and the state saved before the sets are refreshed.
    PrecedeThenSave(usize, usize),
    Restore,
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        4 => (0usize..9, 0usize..9).prop_map(|(a, b)| Step::Precede(a, b)),
        4 => (0usize..9, 0i64..300, 0i64..300).prop_map(|(a, lo, w)| Step::Window(a, lo, w)),
        1 => (0usize..8).prop_map(Step::Link),
        1 => (0usize..9).prop_map(Step::Support),
        2 => (0i64..300, 0i64..300, proptest::bool::ANY)
            .prop_map(|(lo, w, link)| Step::AddUser(lo, w, link)),
        2 => (0i64..300, 0i64..300, proptest::bool::ANY)
            .prop_map(|(lo, w, link)| Step::RestoreThenAdd(lo, w, link)),
        1 => Just(Step::Save),
        1 => (0usize..9, 0usize..9).prop_map(|(a, b)| Step::PrecedeThenSave(a, b)),
        2 => Just(Step::Restore),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    /// Refreshing keeps exactly the pairs a scan of every pair would find, whatever was
    /// posted and undone in between: an open pair kept without being asked again (its
    /// members did not move in the solution that showed it open, or no edge posted since
    /// may have closed it) is still open, and a job order kept is as the network has it.
    #[test]
    fn kept_pairs_are_the_pairs_a_fresh_scan_finds(
        steps in proptest::collection::vec(step(), 1..120),
        links in proptest::collection::vec(proptest::bool::weighted(0.3), 8),
        open in proptest::collection::vec(proptest::bool::weighted(0.2), 9),
    ) {
        let text = holdings(1, [[(0, 400), (0, 500)]; 9]);
        let prog = program(&[("p.spl", &text)]);
        let mut p = Planner::new(&prog).unwrap();
        let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
        // Some holdings meet the next: jobs of several users, as a pick, its holding and
        // its place are.
        for (k, pair) in users.windows(2).enumerate() {
            if links[k] {
                let (end, start) =
                    (p.net.nodes[pair[0]].end, p.net.nodes[pair[1]].start);
                if p.net.stn.constrain(end, start, Range::exact(0)).is_err() {
                    return Ok(());
                }
                p.net.note_meets(pair[0], pair[1]);
            }
        }
        // Some are open goals: they count only once settled.
        for (k, &u) in users.iter().enumerate() {
            if open[k] {
                p.net.nodes[u].supported = false;
            }
        }
        let mut saves = Vec::new();
        p.net.refresh();
        for s in steps {
            // The users as they are now (some made by steps, some undone): indices wrap.
            let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
            let n = users.len();
            let s = match s {
                Step::Precede(a, b) => Step::Precede(a % n, b % n),
                Step::PrecedeThenSave(a, b) => Step::PrecedeThenSave(a % n, b % n),
                Step::Window(a, lo, w) => Step::Window(a % n, lo, w),
                Step::Link(k) => Step::Link(k % (n - 1)),
                Step::Support(k) => Step::Support(k % n),
                s => s,
            };
            let add = |p: &mut Planner, lo: i64, w: i64, link: bool| {
                let users: Vec<NodeId> = p.net.instances[InstanceId::new(0)].users.iter().map(|u| u.0).collect();
                let n = users.len();
                let kind = p.net.nodes[users[0]].kind.clone();
                let u = p.net.add_node(kind, "new".into(), Origin::Effect, None, true);
                let start = p.net.nodes[u].start;
                let _ = p.net.stn.bound(start, Range::new(lo, lo + w));
                p.net.add_user(InstanceId::new(0), u, 1);
                let last = users[n - 1];
                let (end, start) = (p.net.nodes[last].end, start);
                if link && p.net.stn.constrain(end, start, Range::exact(0)).is_ok() {
                    p.net.note_meets(last, u);
                }
            };
            match s {
                Step::AddUser(lo, w, link) => add(&mut p, lo, w, link),
                Step::RestoreThenAdd(lo, w, link) => {
                    if let Some(m) = saves.pop() {
                        p.net.restore(m);
                    }
                    add(&mut p, lo, w, link);
                }
                Step::Precede(a, b) if a != b => {
                    let _ = p.net.precede(users[a], users[b]);
                }
                Step::Precede(..) => {}
                Step::Link(k) => {
                    let (end, start) =
                        (p.net.nodes[users[k]].end, p.net.nodes[users[k + 1]].start);
                    if p.net.stn.constrain(end, start, Range::exact(0)).is_ok() {
                        p.net.note_meets(users[k], users[k + 1]);
                    }
                }
                Step::Support(k) => p.net.set_supported(users[k]),
                Step::PrecedeThenSave(a, b) => {
                    if a != b {
                        let _ = p.net.precede(users[a], users[b]);
                    }
                    saves.push(p.net.save_state());
                }
                Step::Window(a, lo, w) => {
                    let start = p.net.nodes[users[a]].start;
                    let _ = p.net.stn.bound(start, Range::new(lo, lo + w));
                }
                Step::Save => saves.push(p.net.save_state()),
                Step::Restore => {
                    if let Some(m) = saves.pop() {
                        p.net.restore(m);
                    }
                }
            }
            p.net.refresh();
            let mut kept = pairs(&p);
            kept.dedup();
            prop_assert_eq!(kept, scanned(&p));
            // And each pair's two job precedences are as the network has them now: those
            // the refresh kept, and those asked (twice: the second answer is remembered).
            let set = &p.net.pairs().resource[InstanceId::new(0)];
            let jobs = p.net.pairs().jobs(p.net.view(), InstanceId::new(0)).expect("refreshed");
            let orders = p.net.pairs().job_orders(p.net.view(), InstanceId::new(0), jobs);
            for (k, &(a, b)) in set.pairs().iter().enumerate() {
                for (side, (x, y)) in [(a, b), (b, a)].into_iter().enumerate() {
                    let kept = set.orders[k][side].get();
                    let (x, y) = jobs.order(x as usize, y as usize);
                    let (x, y) = (p.net.nodes[x].end, p.net.nodes[y].start);
                    let now = !p.net.stn.distance_at_most(x, y, -1);
                    // (A refused one stays refused until a restore.)
                    let kept_now = match kept {
                        Order::Unasked => now,
                        Order::Refused => false,
                        Order::Shown(_) | Order::Searched => true,
                    };
                    prop_assert_eq!(kept_now, now, "a kept order is as the network has it");
                    let ends = orders.ends(k, side);
                    prop_assert!(orders.shown(k, side, ends).is_none_or(|shown| shown == now));
                    prop_assert_eq!(orders.ask(k, side, ends), now);
                    prop_assert!(!matches!(set.orders[k][side].get(), Order::Unasked));
                    prop_assert_eq!(orders.known(k, side), Some(now));
                }
            }
        }
    }
}
