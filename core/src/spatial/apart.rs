//! Whether rectangles of a layout can all be kept apart: for every pair that may intersect, one
//! of the four sides (left, right, below, above) such that the layout stays consistent.
//!
//! Everything on a support at the end of a plan is there at the same time, so spatial
//! feasibility needs exactly this of the final places. [`stuck_pair`] (a pair that no side can
//! keep apart even alone) is cheap and refutes at once a problem whose knowledge forces two
//! places to intersect, however many other objects there are (the search would otherwise try
//! every repair of them); [`can_be_apart`], a small search, drops candidate repairs whose final
//! layout cannot hold before any branching on time or actions. Both answer "no" only when it
//! is proved: a search too large for its bounds answers "yes" (it proves nothing), so that
//! pruning never loses a plan.
//!
//! The search branches on the pair with the fewest sides left and tries its sides in turn,
//! each with the sides tried before it excluded ([`Layout::exclude`]): the branches partition
//! the layouts, so no layout is searched twice. At every step it first asks the energetic
//! bound ([`super::energy`]) whether some region must hold more area than it has. On 31 random
//! crowded tables of 12 objects (`scaling 12 --random SEED`) this took the hardest refutation
//! from more than 8 M steps (not decided in 30 s) to 168 k steps (1.5 s), and the other
//! candidates from up to 79 k steps to a few hundred.

use super::energy::Energy;
use super::layout::{Layout, RectVars, Side};
use crate::backtrack::Backtrack;
use crate::budget::{Budget, Limit};

/// The most pairs that may intersect for which [`can_be_apart`] searches (beyond: "yes").
pub const MAX_OPEN_PAIRS: usize = 256;

/// The most steps [`can_be_apart`] takes (beyond: "yes"). A step costs 5–10 µs on 12
/// rectangles, so a check takes at most a few seconds (within the planner's time limit, when
/// it has one); the hardest refutation seen on random tables of 12 objects took 168 k steps.
pub const MAX_STEPS: u32 = 400_000;

/// A side for each pair: `(i, side, j)`, rectangle `i` on `side` of rectangle `j`.
pub type Sides = [(usize, Side, usize)];

/// What [`each_apart`] asks at each way it finds: true stops there.
pub type ApartVisit<'v> = dyn FnMut(&mut Layout, &Sides) -> bool + 'v;

/// What [`keep_apart`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Apart {
    /// A choice of sides that keeps every two apart: `(i, side, j)`, rectangle `i` on `side`
    /// of rectangle `j`, for every pair.
    Found(Vec<(usize, Side, usize)>),
    /// No choice of sides can.
    Impossible,
    /// The search was too large for its bounds: nothing is proved.
    Unknown,
}

/// Searches for a choice of sides that keeps every two of `rects` apart in `layout`, which
/// is left as it was. A backtracking search over the pairs that may still intersect, the one
/// with the fewest sides left first; stops at the budget's limit.
pub fn keep_apart(
    layout: &mut Layout,
    rects: &[RectVars],
    budget: &Budget,
) -> Result<Apart, Limit> {
    Ok(match search(layout, rects, budget, None, false)? {
        Some((Some(true), path)) => Apart::Found(path),
        Some((Some(false), _)) => Apart::Impossible,
        _ => Apart::Unknown,
    })
}

/// Calls `visit` with the layout (the sides posted) and the side of every pair, for each way
/// of keeping every two of `rects` apart, until it returns true: the ways [`keep_apart`]'s
/// search finds one after the other (its branches partition the layouts, so no way is given
/// twice). Gives none where the search is beyond its bounds ([`MAX_OPEN_PAIRS`],
/// [`MAX_STEPS`]). The layout is left as it was.
pub fn each_apart(
    layout: &mut Layout,
    rects: &[RectVars],
    budget: &Budget,
    visit: &mut ApartVisit<'_>,
) -> Result<(), Limit> {
    search(layout, rects, budget, Some(visit), false).map(drop)
}

/// What the search found (`None`: its steps ran out) and, when found, the side of every pair.
type Searched = (Option<bool>, Vec<(usize, Side, usize)>);

/// The search of [`keep_apart`] and [`each_apart`]: `None` beyond [`MAX_OPEN_PAIRS`], else
/// what it found (`None`: the steps ran out) and, when found, the side of every pair. With
/// `decide_only`, it branches on the first pair with one side left it meets, not the first
/// with the fewest.
fn search<'a>(
    layout: &'a mut Layout,
    rects: &'a [RectVars],
    budget: &'a Budget<'a>,
    visit: Option<&'a mut ApartVisit<'a>>,
    decide_only: bool,
) -> Result<Option<Searched>, Limit> {
    let open: Vec<(u32, u32)> = (0..rects.len() as u32)
        .flat_map(|i| (i + 1..rects.len() as u32).map(move |j| (i, j)))
        .filter(|&(i, j)| layout.may_intersect(rects[i as usize], rects[j as usize]))
        .take(MAX_OPEN_PAIRS + 1)
        .collect();
    if open.len() > MAX_OPEN_PAIRS {
        return Ok(None);
    }
    let cp = layout.save_state();
    let mut search = Search {
        energy: Energy::new(layout, rects),
        layout,
        rects,
        budget,
        steps: 0,
        path: Vec::new(),
        visit,
        decide_only,
        open,
    };
    let found = search.step(0);
    let path = std::mem::take(&mut search.path);
    search.layout.restore(cp);
    Ok(Some((found?, path)))
}

/// Whether a choice of sides may keep every two of `rects` apart in `layout` ([`keep_apart`]):
/// `false` only when no choice can.
pub fn can_be_apart(
    layout: &mut Layout,
    rects: &[RectVars],
    budget: &Budget,
) -> Result<bool, Limit> {
    // Only the answer is wanted: the search may branch on any pair with one side left (the
    // answer is the same; the sides found would not be the ones `keep_apart` gives).
    let found = search(layout, rects, budget, None, true)?;
    Ok(!matches!(found, Some((Some(false), _))))
}

/// The first pair of `rects` (by index) that no side can keep apart even alone.
pub fn stuck_pair(layout: &Layout, rects: &[RectVars]) -> Option<(usize, usize)> {
    (0..rects.len())
        .flat_map(|i| (i + 1..rects.len()).map(move |j| (i, j)))
        .find(|&(i, j)| stuck(layout, rects[i], rects[j]))
}

/// Whether no side can keep `a` and `b` apart in `layout`, even alone.
pub fn stuck(layout: &Layout, a: RectVars, b: RectVars) -> bool {
    layout.may_intersect(a, b) && Side::ALL.iter().all(|&s| !layout.side_possible(a, s, b))
}

/// The search's state.
struct Search<'a> {
    layout: &'a mut Layout,
    rects: &'a [RectVars],
    energy: Energy,
    budget: &'a Budget<'a>,
    steps: u32,
    /// The sides chosen on the way to this step; once found, the side of every pair.
    path: Vec<(usize, Side, usize)>,
    /// Called at each way found ([`each_apart`]): true stops there; without, the first stops.
    visit: Option<&'a mut ApartVisit<'a>>,
    /// Whether only the answer is wanted ([`can_be_apart`]).
    decide_only: bool,
    /// The pairs that may intersect, as `(i, j)` with `i < j`, step by step: each step's
    /// after the one before's.
    open: Vec<(u32, u32)>,
}

impl Search<'_> {
    /// `Some(found)`, or `None` when the steps ran out. When found, `path` is the choice.
    fn step(&mut self, from: usize) -> Result<Option<bool>, Limit> {
        if let Some(limit) = self.budget.out_of_time() {
            return Err(limit);
        }
        self.steps += 1;
        if self.steps > MAX_STEPS {
            return Ok(None);
        }
        let (layout, rects) = (&*self.layout, self.rects);
        // The pair that may intersect with the fewest admissible sides, among those that
        // could at the step before (a pair kept apart stays apart): they are carried on to
        // the next step in their order.
        let (here, end) = (from, self.open.len());
        let mut best: Option<(usize, usize, usize)> = None;
        let mut q = here;
        while q < end {
            let (i, j) = self.open[q];
            q += 1;
            let (i, j) = (i as usize, j as usize);
            let (a, b) = (rects[i], rects[j]);
            if !layout.may_intersect(a, b) {
                continue;
            }
            self.open.push((i as u32, j as u32));
            let sides = Side::ALL
                .iter()
                .filter(|&&s| layout.side_possible(a, s, b))
                .count();
            if sides == 0 {
                self.open.truncate(end);
                return Ok(Some(false));
            }
            if best.is_none_or(|(n, _, _)| sides < n) {
                best = Some((sides, i, j));
            }
            if sides == 1 && self.decide_only {
                break;
            }
        }
        self.open.extend_from_within(q..end);
        let result = self.branch(best, end);
        self.open.truncate(end);
        result
    }

    /// Branches on pair `best` (`(sides, i, j)`; none: every pair is apart), the pairs that
    /// may intersect from `open[from..]` on.
    fn branch(
        &mut self,
        best: Option<(usize, usize, usize)>,
        from: usize,
    ) -> Result<Option<bool>, Limit> {
        let (layout, rects) = (&*self.layout, self.rects);
        let Some((_, i, j)) = best else {
            // Apart: record the side every pair now lies on (the sides chosen and those the
            // exclusions imply), so that posting them alone keeps everything apart.
            let mut all = Vec::new();
            for i in 0..rects.len() {
                for j in i + 1..rects.len() {
                    if let Some(side) = layout.side_kept(rects[i], rects[j]) {
                        all.push((i, side, j));
                    }
                }
            }
            return Ok(Some(match self.visit.as_mut() {
                None => {
                    self.path = all;
                    true
                }
                Some(visit) => visit(self.layout, &all),
            }));
        };
        // A region the rectangles must cover more than the whole of: no choice of sides helps.
        if self.energy.overloaded(layout, rects).is_some() {
            return Ok(Some(false));
        }
        let (a, b) = (rects[i], rects[j]);
        // Each side in turn, the sides tried before it excluded: the branches partition the
        // layouts, so none is searched twice.
        let outer = self.layout.save_state();
        let mut result = Ok(Some(false));
        for side in Side::ALL {
            if self.layout.side_possible(a, side, b) {
                let cp = self.layout.save_state();
                self.path.push((i, side, j));
                let found = match self.layout.separate(a, side, b) {
                    Ok(()) => self.step(from),
                    Err(_) => Ok(Some(false)),
                };
                self.layout.restore(cp);
                if !matches!(found, Ok(Some(false))) {
                    result = found;
                    break;
                }
                self.path.pop();
            }
            if self.layout.exclude(a, side, b).is_err() {
                break;
            }
        }
        self.layout.restore(outer);
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};
    use crate::scene::scenes;

    fn layout(knowledge: &str) -> (Layout, Vec<RectVars>) {
        let text = format!(
            "space 100\nconcept table support\nconcept a\nconcept b\nconcept c\n\
             size table [30,30] x [30,30]\nsize b [10,10] x [10,10]\n\
             size c [10,10] x [10,10]\n{knowledge}\
             object table1 : table at [0,30] x [0,30]\nobject a1 : a\nobject b1 : b\nobject c1 : c\n\
             goal ga: on(a1, table1)\ngoal gb: on(b1, table1)\ngoal gc: on(c1, table1)\n"
        );
        let p = read(&[Source::new("t.spl", &text)]).unwrap();
        let scene = &scenes(&p)[0];
        let l = Layout::new(&p, scene.support, &scene.concepts(&p)).unwrap();
        let rects = ["a1", "b1", "c1"]
            .iter()
            .filter_map(|o| l.place(p.objects[p.object(o)?.ix()].concept))
            .collect();
        (l, rects)
    }

    #[test]
    fn three_squares_fit_a_table_three_wide() {
        let (mut l, rects) = layout("size a [10,10] x [10,10]\n");
        assert_eq!(rects.len(), 3);
        assert_eq!(can_be_apart(&mut l, &rects, &Budget::default()), Ok(true));
        assert_eq!(stuck_pair(&l, &rects), None);
    }

    #[test]
    fn a_place_inside_another_cannot_be_kept_apart() {
        let (mut l, rects) = layout("spatial b <d, d> a\nsize a [20,20] x [20,20]\n");
        let before = l.bounds(rects[0]);
        assert_eq!(can_be_apart(&mut l, &rects, &Budget::default()), Ok(false));
        assert_eq!(stuck_pair(&l, &rects), Some((0, 1)));
        assert_eq!(l.bounds(rects[0]), before, "the layout is left as it was");
    }

    #[test]
    fn more_area_than_the_table_is_refuted_before_any_side_is_chosen() {
        const INSIDE: &str = "spatial a <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n\
            spatial b <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n\
            spatial c <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n";
        // 30 × 25 and two 10 × 10 squares: 950 of a table of 900.
        let (mut l, rects) = layout(&format!("{INSIDE}size a [30,30] x [25,25]\n"));
        let window = Energy::new(&l, &rects).overloaded(&l, &rects);
        assert_eq!(
            window.map(|w| (w.x.1 - w.x.0) * (w.y.1 - w.y.0)),
            Some(900),
            "the whole table"
        );
        assert_eq!(can_be_apart(&mut l, &rects, &Budget::default()), Ok(false));
        // One unit less each way and it fits: 29 × 20 leaves a strip of 30 × 10 for both.
        let (mut l, rects) = layout(&format!("{INSIDE}size a [29,29] x [20,20]\n"));
        assert_eq!(Energy::new(&l, &rects).overloaded(&l, &rects), None);
        assert_eq!(can_be_apart(&mut l, &rects, &Budget::default()), Ok(true));
    }

    /// Every assignment of sides to every pair, tried in turn: the plain reference.
    fn brute(layout: &mut Layout, rects: &[RectVars]) -> bool {
        let pairs: Vec<(usize, usize)> = (0..rects.len())
            .flat_map(|i| (i + 1..rects.len()).map(move |j| (i, j)))
            .collect();
        (0..4usize.pow(pairs.len() as u32)).any(|code| {
            let cp = layout.save_state();
            let mut c = code;
            let ok = pairs.iter().all(|&(i, j)| {
                let side = Side::ALL[c % 4];
                c /= 4;
                layout.separate(rects[i], side, rects[j]).is_ok()
            });
            layout.restore(cp);
            ok
        })
    }

    proptest::proptest! {
        #[test]
        fn the_search_agrees_with_trying_every_assignment(
            sizes in proptest::collection::vec((2i64..14, 2i64..14), 2..5),
            rules in proptest::collection::vec((0usize..4, 0usize..4, 0usize..6, 0usize..6), 0..4),
            table in 12i64..30,
        ) {
            const RELATIONS: [&str; 6] = ["b", "d", "o", "m", "s", "f"];
            let mut text = format!(
                "space 100\nconcept table support\nsize table [{table},{table}] x [{table},{table}]\n\
                 object table1 : table at [0,{table}] x [0,{table}]\n"
            );
            for (i, (w, h)) in sizes.iter().enumerate() {
                text.push_str(&format!(
                    "concept c{i}\nsize c{i} [{w},{w}] x [{h},{h}]\n\
                     spatial c{i} <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n\
                     object o{i} : c{i}\ngoal g{i}: on(o{i}, table1)\n"
                ));
            }
            for &(a, b, rx, ry) in &rules {
                if a < sizes.len() && b < sizes.len() && a != b {
                    text.push_str(&format!(
                        "spatial c{a} <{}, {}> c{b}\n",
                        RELATIONS[rx], RELATIONS[ry]
                    ));
                }
            }
            let Ok(p) = read(&[Source::new("t.spl", &text)]) else {
                return Ok(()); // e.g. a relation the reader refuses: not this property's case
            };
            let scene = &scenes(&p)[0];
            let Ok(mut l) = Layout::new(&p, scene.support, &scene.concepts(&p)) else {
                return Ok(()); // inconsistent knowledge: nothing to keep apart
            };
            let rects: Vec<RectVars> = (0..sizes.len())
                .filter_map(|i| l.place(p.objects[p.object(&format!("o{i}"))?.ix()].concept))
                .collect();
            let expected = brute(&mut l, &rects);
            if expected {
                let overload = Energy::new(&l, &rects).overloaded(&l, &rects);
                proptest::prop_assert_eq!(overload, None, "overloaded, yet apart");
            }
            proptest::prop_assert_eq!(can_be_apart(&mut l, &rects, &Budget::default()), Ok(expected));
            if let Ok(Apart::Found(path)) = keep_apart(&mut l, &rects, &Budget::default()) {
                // The choice found is a certificate: with its sides no two intersect.
                let cp = l.save_state();
                for &(i, side, j) in &path {
                    proptest::prop_assert!(l.separate(rects[i], side, rects[j]).is_ok());
                }
                for i in 0..rects.len() {
                    for j in i + 1..rects.len() {
                        proptest::prop_assert!(!l.may_intersect(rects[i], rects[j]));
                    }
                }
                l.restore(cp);
            }
            if stuck_pair(&l, &rects).is_some() {
                proptest::prop_assert!(!expected, "a stuck pair, yet apart");
            }
        }
    }

    #[test]
    fn the_limit_stops_it() {
        let (mut l, rects) = layout("size a [10,10] x [10,10]\n");
        let past = Budget {
            deadline: Some(std::time::Instant::now()),
            ..Budget::default()
        };
        assert_eq!(can_be_apart(&mut l, &rects, &past), Err(Limit::Time));
    }
}
