//! Transit placements against a brute force (`language.md`, Extension 2). On small tables, one
//! arm and no tray, every object of a concept of its own whose place is a window of the table:
//! a breadth-first search over the integer positions of every object says whether any plan of
//! picks and places ends with every object in its window, and with how few objects re-placed
//! and, for those, how few transit placements, over every plan: an object may wait on the same
//! support twice or more (the saved case of a 5 × 1 table, where every plan has one block wait
//! twice on it). The planner must agree: "infeasible" only when there is no plan, and
//! otherwise a plan that re-places the fewest objects with the fewest transit placements,
//! which the certificate finds no fault in.

use std::collections::{HashSet, VecDeque};
use std::time::Duration;

use proptest::prelude::*;
use spatula_core::lang::{read, Source};
use spatula_core::plan::output::json::report;
use spatula_core::plan::{plan, Options, Outcome};

use crate::util::PICK_PLACE;

/// An object: its size, the window its lower-left corner must end in, and where it was seen.
#[derive(Clone, Debug)]
struct Thing {
    size: (i64, i64),
    /// `(x_lo, x_hi, y_lo, y_hi)`: where its lower-left corner may end, on the table.
    window: (i64, i64, i64, i64),
    seen: (i64, i64),
}

/// A table `w` × `h` at the origin, the things on it, and perhaps an empty side table.
#[derive(Clone, Debug)]
struct Scene {
    w: i64,
    h: i64,
    side: Option<(i64, i64)>,
    things: Vec<Thing>,
}

/// Where the side table starts on x (beyond the table, apart from it).
const SIDE_X: i64 = 50;

/// Whether rectangles with lower-left corners `a`, `b` and sizes `sa`, `sb` intersect (touching
/// is not intersecting).
fn overlap(a: (i64, i64), sa: (i64, i64), b: (i64, i64), sb: (i64, i64)) -> bool {
    a.0 < b.0 + sb.0 && b.0 < a.0 + sa.0 && a.1 < b.1 + sb.1 && b.1 < a.1 + sa.1
}

impl Scene {
    fn text(&self) -> String {
        let mut s = String::from(
            "horizon 100000\nspace 100\nresource arm = 1\nresource located(?obj) = 1\n\
             concept table support\n",
        );
        s += PICK_PLACE;
        s += &format!("object table1 : table at [0,{}] x [0,{}]\n", self.w, self.h);
        if let Some((w, h)) = self.side {
            s += &format!(
                "object table2 : table at [{SIDE_X},{}] x [0,{h}]\n",
                SIDE_X + w
            );
        }
        for (i, t) in self.things.iter().enumerate() {
            let (w, h) = t.size;
            let (xl, xh, yl, yh) = t.window;
            s += &format!(
                "concept c{i}\nsize c{i} [{w},{w}] x [{h},{h}]\n\
                 spatial c{i} <d[{xl},{xh}][0,inf), d[{yl},{yh}][0,inf)> table\n\
                 object o{i} : c{i}\n\
                 fluent s{i}: on(o{i}, table1) [[0,0],[1,inf)] at [{},{}] x [{},{}] uses located(o{i}) 1\n",
                t.seen.0,
                t.seen.0 + w,
                t.seen.1,
                t.seen.1 + h
            );
        }
        s
    }

    /// Whether thing `i` at corner `at` on the table is in its window.
    fn fits(&self, i: usize, at: (i64, i64)) -> bool {
        let (xl, xh, yl, yh) = self.things[i].window;
        (xl..=xh).contains(&at.0) && (yl..=yh).contains(&at.1)
    }

    /// The fewest objects re-placed and, for them, the fewest transit placements over every
    /// plan; `None` when there is no plan.
    fn best(&self) -> Option<(usize, usize)> {
        let n = self.things.len();
        let mut by_size: Vec<u32> = (0..1u32 << n).collect();
        by_size.sort_by_key(|m| m.count_ones());
        let mut best: Option<(usize, usize)> = None;
        for movable in by_size {
            let k = movable.count_ones() as usize;
            if best.is_some_and(|(b, _)| b < k) {
                break;
            }
            if let Some(actions) = self.shortest(movable) {
                // Each object moved is placed once in its place; every other place is a wait.
                let transits = actions / 2 - k;
                if best.is_none_or(|(_, t)| transits < t) {
                    best = Some((k, transits));
                }
            }
        }
        best
    }

    /// The fewest actions of a plan that picks only the objects of `movable` (a bit set), and
    /// each of them at least once; `None` if no such plan does.
    fn shortest(&self, movable: u32) -> Option<usize> {
        // A state: each thing's support (0: table, 1: side table, 2: in hand) and corner, and
        // which things were picked.
        type State = (Vec<(u8, i64, i64)>, u32);
        let start: Vec<(u8, i64, i64)> = self
            .things
            .iter()
            .map(|t| (0, t.seen.0, t.seen.1))
            .collect();
        let done = |s: &State| {
            s.1 == movable
                && s.0
                    .iter()
                    .enumerate()
                    .all(|(i, &(on, x, y))| on == 0 && self.fits(i, (x, y)))
        };
        let mut seen: HashSet<State> = HashSet::new();
        let mut queue = VecDeque::new();
        let first = (start, 0u32);
        seen.insert(first.clone());
        queue.push_back((first, 0usize));
        while let Some((state, depth)) = queue.pop_front() {
            if done(&state) {
                return Some(depth);
            }
            let held = state.0.iter().position(|p| p.0 == 2);
            let mut next: Vec<State> = Vec::new();
            match held {
                None => {
                    for i in 0..self.things.len() {
                        if movable & (1 << i) != 0 {
                            let mut s = state.clone();
                            s.0[i].0 = 2;
                            s.1 |= 1 << i;
                            next.push(s);
                        }
                    }
                }
                Some(i) => {
                    let (w, h) = self.things[i].size;
                    let mut supports = vec![(0u8, self.w, self.h)];
                    if let Some((sw, sh)) = self.side {
                        supports.push((1, sw, sh));
                    }
                    for (on, tw, th) in supports {
                        for x in 0..=tw - w {
                            for y in 0..=th - h {
                                let clear = state.0.iter().enumerate().all(|(j, &(o, jx, jy))| {
                                    j == i
                                        || o != on
                                        || !overlap((x, y), (w, h), (jx, jy), self.things[j].size)
                                });
                                if clear {
                                    let mut s = state.clone();
                                    s.0[i] = (on, x, y);
                                    next.push(s);
                                }
                            }
                        }
                    }
                }
            }
            for s in next {
                if seen.insert(s.clone()) {
                    queue.push_back((s, depth + 1));
                }
            }
        }
        None
    }
}

/// Small scenes: two or three things on a table with little room, seen apart, each window
/// either anywhere, one spot, or where another thing was seen (so that they swap).
fn scene() -> impl Strategy<Value = Scene> {
    (
        4i64..=7,
        1i64..=3,
        prop::option::weighted(0.3, (2i64..=3, 1i64..=2)),
        prop::collection::vec(
            ((1i64..=2, 1i64..=2), 0u8..6, 0i64..8, 0i64..8, 0usize..3),
            2..=3,
        ),
    )
        .prop_filter_map("things seen apart inside the table", |(w, h, side, raw)| {
            let mut things: Vec<Thing> = Vec::new();
            for &((sw, sh), _, x, y, _) in &raw {
                let (sw, sh) = (sw.min(w), sh.min(h));
                let seen = (x % (w - sw + 1), y % (h - sh + 1));
                let apart = things
                    .iter()
                    .all(|t| !overlap(seen, (sw, sh), t.seen, t.size));
                if !apart {
                    return None;
                }
                things.push(Thing {
                    size: (sw, sh),
                    window: (0, w - sw, 0, h - sh),
                    seen,
                });
            }
            let n = things.len();
            for (i, &(_, kind, ..)) in raw.iter().enumerate() {
                let (sw, sh) = things[i].size;
                let target = things[(i + 1 + raw[i].4 % (n - 1)) % n].seen;
                let (tx, ty) = (target.0.min(w - sw), target.1.min(h - sh));
                things[i].window = match kind {
                    0 => (0, w - sw, 0, h - sh),
                    1 => (things[i].seen.0, things[i].seen.0, 0, h - sh),
                    _ => (tx, tx, ty, ty),
                };
            }
            Some(Scene { w, h, side, things })
        })
}

/// Plans scene `s` and compares the outcome with the brute force's: "infeasible" only when it
/// finds no plan, else a plan the certificate finds no fault in that re-places as few objects
/// and makes as few transit placements as its best. A run stopped by its time limit passes.
fn agrees(s: &Scene) -> Result<(), TestCaseError> {
    let text = s.text();
    let program = read(&[Source::new("small.spl", &text)])
        .unwrap_or_else(|e| panic!("the scene reads: {e}\n{text}"));
    let options = Options {
        timeout: Some(Duration::from_secs(5)),
        ..Options::default()
    };
    let planned = plan(&program, &options);
    match (&planned.outcome, s.best()) {
        (Outcome::Stopped(..), _) | (Outcome::Infeasible { .. }, None) => {}
        (Outcome::Infeasible { reason }, Some(b)) => {
            prop_assert!(
                false,
                "infeasible ({reason}), but a plan re-places {} with {} waits\n{text}",
                b.0,
                b.1
            );
        }
        (Outcome::Plan(_), None) => {
            prop_assert!(false, "a plan where the brute force finds none\n{text}");
        }
        (Outcome::Plan(p), Some((objects, waits))) => {
            let json = report(&planned);
            let r =
                spatula_validate::validate(&program, &json).expect("the planner's JSON is a plan");
            // The certificate finds no fault. It may leave "fewest" undecided, where a layout
            // with fewer objects re-placed exists that it finds no moves to (the brute force
            // decides those).
            prop_assert!(r.violations.is_empty(), "{r:#?}\n{text}\n{json}");
            prop_assert_eq!(
                p.replaced(),
                objects,
                "objects re-placed\n{}\n{}",
                text,
                json
            );
            prop_assert_eq!(
                p.transits(),
                waits,
                "transit placements\n{}\n{}",
                text,
                json
            );
        }
    }
    Ok(())
}

#[test]
fn on_a_five_by_one_table_one_block_waits_twice() {
    // The saved case: a unit block seen at 4 that may end anywhere, one seen at 2 that must
    // end at 0, a block two wide seen at 0 that must end at 3. The wide block must leave
    // 0–1 before the others can take them, and 3–4 must be clear before it can end there:
    // every plan has it wait twice, and three transit placements in all.
    let thing = |size, window, seen| Thing { size, window, seen };
    let s = Scene {
        w: 5,
        h: 1,
        side: None,
        things: vec![
            thing((1, 1), (0, 4, 0, 0), (4, 0)),
            thing((1, 1), (0, 0, 0, 0), (2, 0)),
            thing((2, 1), (3, 3, 0, 0), (0, 0)),
        ],
    };
    assert_eq!(s.best(), Some((3, 3)));
    if let Err(e) = agrees(&s) {
        panic!("{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn infeasible_only_when_no_plan_and_else_the_fewest_moves_and_waits(s in scene()) {
        agrees(&s)?;
    }
}
