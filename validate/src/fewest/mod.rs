//! The fewest objects re-placed, by the certificate's own enumeration. On each bounded support,
//! the plan re-places a set `M` of the objects seen there (movable, and not taken away by a
//! goal). A set `C` would do when some final layout exists with the objects of `C` (and those a
//! goal brings) free, the others pinned where they were seen, and no two objects intersecting:
//! backtracking over the four ways to keep each pair apart. The plan passes when no smaller set
//! than `M` would do.
//!
//! Pruning, a necessary condition of this module's own: an object that cannot stay even with
//! every other movable object free must be in `C` (forced); two that cannot both stay (their
//! sightings intersect, or pinning both is inconsistent) need one of them in `C`, so `C` covers
//! these pairs, and disjoint cliques of such pairs bound `|C|` from below (all but one object of
//! each clique moves). Then part by part (the `parts` module): each part's least count is a bound that
//! the plan's count may meet at once; below it, the candidate sets are combinations of each
//! part's own sets, a combination dropped as soon as its parts so far cannot stay. Within a
//! budget of layout solves; past it the support is [`Undecided`].

use spatula_lang::model::{ConceptId, ConceptKind, ObjectId, RectBounds};

use crate::ctx::Ctx;
use crate::finals::{goal_elsewhere, observations, Final};
use crate::layout::{Axis, Layout};
use crate::reach::{area, reachable, Move, Rect};
use crate::Undecided;
use parts::Parts;

mod parts;

/// One support's problem: objects that end there and how each may be placed.
struct Scene<'a> {
    cx: &'a Ctx<'a>,
    support: ObjectId,
    /// Every object that ends on the support.
    objects: Vec<ObjectId>,
    /// Where each object of `objects` was seen (`None`: brought by a goal, always free).
    seen: Vec<Option<RectBounds>>,
    /// Layout solves left.
    budget: u64,
    /// The rectangle of each object in the last layout [`Scene::feasible`] found.
    last: Vec<Rect>,
    /// The layout of the knowledge alone (`objects` on `support`), solved; `None` when it
    /// does not hold.
    knowledge: Option<Layout>,
}

/// Out of budget.
struct Spent;

/// The place of an object that takes none ([`Scene::places`]).
const NO_PLACE: usize = usize::MAX;

/// What [`Scene::assign`] asks of each complete assignment: `(scene, pinned, instances,
/// layout)`, the layout solved with every pinned object in its place.
type Leaf = fn(&mut Scene, &[usize], &[u32], &Layout) -> Result<bool, Spent>;

/// An object put in an instance ([`Scene::placed`]).
enum Placed {
    /// Nothing to pin: the layout is as it was.
    Same,
    /// The layout with the object pinned, solved.
    New(Layout),
    /// The object cannot go there.
    Impossible,
}

impl Scene<'_> {
    fn spend(&mut self) -> Result<(), Spent> {
        if self.budget == 0 {
            return Err(Spent);
        }
        self.budget -= 1;
        Ok(())
    }

    /// Tries every way to put the objects of groups' concepts in instances (1-based, per
    /// object; 1 for any other) until `leaf` accepts one: an instance holds one object of a
    /// concept, of the instances still empty only the lowest is tried (they are alike), and a
    /// way is dropped as soon as the objects of `pinned` assigned so far cannot stay. Unless
    /// `place_free`, an object not in `pinned` takes no instance (0: it gets no place).
    fn assign(
        &mut self,
        pinned: &[usize],
        cur: &mut Vec<u32>,
        leaf: Leaf,
        place_free: bool,
        l: &Layout,
    ) -> Result<bool, Spent> {
        let at = cur.len();
        if at == self.objects.len() {
            return leaf(self, pinned, cur, l);
        }
        let program = self.cx.program;
        let concepts: Vec<_> = self
            .objects
            .iter()
            .map(|o| program.objects[o.ix()].concept)
            .collect();
        let concept = |i: usize| concepts[i];
        let count = program.places_on(concept(at), self.support);
        if count <= 1 || (!place_free && !pinned.contains(&at)) {
            let k = if count <= 1 { 1 } else { 0 };
            cur.push(k);
            let found = match self.placed(l, pinned, at, k)? {
                Placed::Same => self.assign(pinned, cur, leaf, place_free, l)?,
                Placed::New(next) => self.assign(pinned, cur, leaf, place_free, &next)?,
                Placed::Impossible => false,
            };
            cur.pop();
            return Ok(found);
        }
        let group = program.group_of(concept(at));
        let used = |cur: &[u32], k: u32| {
            (0..cur.len()).any(|i| program.group_of(concept(i)) == group && cur[i] == k)
        };
        for k in 1..=count {
            if (0..at).any(|i| cur[i] == k && concept(i) == concept(at)) {
                continue;
            }
            if !used(cur, k) && (1..k).any(|j| !used(cur, j)) {
                break;
            }
            let fresh = !used(cur, k);
            cur.push(k);
            let found = match self.placed(l, pinned, at, k)? {
                Placed::Same => self.assign(pinned, cur, leaf, place_free, l)?,
                // A new instance that no side keeps apart from one in use: no way on.
                Placed::New(next) => {
                    (!fresh || !pinned.contains(&at) || self.instance_apart(&next, group, k, cur))
                        && self.assign(pinned, cur, leaf, place_free, &next)?
                }
                Placed::Impossible => false,
            };
            cur.pop();
            if found {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Object `i` in instance `k` (0: none) of the solved layout `l`: its place pinned where
    /// it was seen when it is in `pinned`, and where the program fixes it.
    fn placed(&mut self, l: &Layout, pinned: &[usize], i: usize, k: u32) -> Result<Placed, Spent> {
        if k == 0 {
            return Ok(Placed::Same);
        }
        let program = self.cx.program;
        let o = &program.objects[self.objects[i].ix()];
        let Some(place) = l.place_in(o.concept, k) else {
            return Ok(Placed::Impossible);
        };
        let seen = if pinned.contains(&i) {
            self.seen[i]
        } else {
            None
        };
        if o.at.is_none() && seen.is_none() {
            return Ok(Placed::Same);
        }
        self.spend()?;
        let mut next = l.clone();
        let ok =
            o.at.iter()
                .chain(&seen)
                .all(|at| next.pin_solved(place, at));
        Ok(if ok {
            Placed::New(next)
        } else {
            Placed::Impossible
        })
    }

    /// The layout of the knowledge alone, solved (`None`: it does not hold).
    fn base(&mut self) -> Result<Option<Layout>, Spent> {
        self.spend()?;
        Ok(self.knowledge.clone())
    }

    /// The place of each object `inst` puts in an instance, [`NO_PLACE`] for the others.
    fn places(&self, l: &Layout, inst: &[u32]) -> Vec<usize> {
        let program = self.cx.program;
        inst.iter()
            .enumerate()
            .map(|(i, &k)| match k {
                0 => NO_PLACE,
                k => l
                    .place_in(program.objects[self.objects[i].ix()].concept, k)
                    .unwrap_or(NO_PLACE),
            })
            .collect()
    }

    /// Whether instance `k` of `group` may be kept apart, on some side, from each other
    /// instance of it that `inst` uses, in the solved layout `l`.
    fn instance_apart(&self, l: &Layout, group: Option<ConceptId>, k: u32, inst: &[u32]) -> bool {
        let Some(g) = group else {
            return true;
        };
        let program = self.cx.program;
        let Some(own) = l.place_in(g, k) else {
            return true;
        };
        let mut others: Vec<u32> = (0..inst.len())
            .filter(|&i| program.group_of(program.objects[self.objects[i].ix()].concept) == group)
            .map(|i| inst[i])
            .filter(|&j| j != k)
            .collect();
        others.sort_unstable();
        others.dedup();
        others.into_iter().all(|j| {
            let Some(other) = l.place_in(g, j) else {
                return true;
            };
            [
                (own, other, Axis::X),
                (other, own, Axis::X),
                (own, other, Axis::Y),
                (other, own, Axis::Y),
            ]
            .into_iter()
            .any(|(first, second, axis)| l.may_separate(first, second, axis))
        })
    }

    /// Whether a consistent layout exists with the objects at `pinned` (indices into
    /// `objects`) where they were seen, under some assignment to instances.
    fn layout(&mut self, pinned: &[usize]) -> Result<bool, Spent> {
        let leaf: Leaf = |_, _, _, _| Ok(true);
        let Some(base) = self.base()? else {
            return Ok(false);
        };
        self.assign(pinned, &mut Vec::new(), leaf, false, &base)
    }

    /// Whether objects `a` and `b` could stay where they were seen in one instance of their
    /// group (the first: before any is assigned, the instances are alike).
    fn share(&mut self, a: usize, b: usize) -> Result<bool, Spent> {
        let Some(base) = self.base()? else {
            return Ok(false);
        };
        let first = match self.placed(&base, &[a, b], a, 1)? {
            Placed::Impossible => return Ok(false),
            Placed::Same => base,
            Placed::New(l) => l,
        };
        Ok(!matches!(
            self.placed(&first, &[a, b], b, 1)?,
            Placed::Impossible
        ))
    }

    /// Whether the objects of `pinned` can stay where they were seen, apart from each other,
    /// in instances that can be kept apart, under some assignment: what [`Scene::feasible`]
    /// asks with the free objects left out (a necessary condition, far cheaper: it places
    /// nothing but what stays).
    fn stays(&mut self, pinned: &[usize]) -> Result<bool, Spent> {
        self.apart_under_assignment(pinned, false)
    }

    /// Whether a final layout exists with `pinned` kept, no two objects intersecting and no two
    /// instances of a group either, under some assignment to instances.
    fn feasible(&mut self, pinned: &[usize]) -> Result<bool, Spent> {
        self.apart_under_assignment(pinned, true)
    }

    /// [`Scene::feasible`] when `place_free`, else [`Scene::stays`].
    fn apart_under_assignment(
        &mut self,
        pinned: &[usize],
        place_free: bool,
    ) -> Result<bool, Spent> {
        let leaf: Leaf = |sc, _, inst, l| {
            let places = sc.places(l, inst);
            sc.apart_placed(l.clone(), places, inst)
        };
        let Some(base) = self.base()? else {
            return Ok(false);
        };
        self.assign(pinned, &mut Vec::new(), leaf, place_free, &base)
    }

    /// Whether the placed objects (`places`, [`NO_PLACE`] for those that take none) can be kept
    /// apart in `l`, and the instances of each group, all of them where every object is
    /// placed, else those `inst` uses.
    fn apart_placed(
        &mut self,
        l: Layout,
        mut places: Vec<usize>,
        inst: &[u32],
    ) -> Result<bool, Spent> {
        let placed: Vec<usize> = (0..places.len())
            .filter(|&i| places[i] != NO_PLACE)
            .collect();
        let all = placed.len() == self.objects.len();
        let mut pairs: Vec<(usize, usize)> = placed
            .iter()
            .enumerate()
            .flat_map(|(k, &a)| placed[k + 1..].iter().map(move |&b| (a, b)))
            .collect();
        for h in &self.cx.program.objects[self.support.ix()].holds {
            let first = places.len();
            let program = self.cx.program;
            let objects = &self.objects;
            let holds_one = |k: u32| {
                (0..inst.len()).any(|i| {
                    inst[i] == k
                        && program.group_of(program.objects[objects[i].ix()].concept)
                            == Some(h.group)
                })
            };
            places.extend(
                (1..=h.count)
                    .filter(|&k| all || holds_one(k))
                    .filter_map(|k| l.place_in(h.group, k)),
            );
            let last = places.len();
            pairs.extend((first..last).flat_map(|a| (a + 1..last).map(move |b| (a, b))));
        }
        self.apart(l, &places, &pairs)
    }

    fn apart(
        &mut self,
        l: Layout,
        places: &[usize],
        pairs: &[(usize, usize)],
    ) -> Result<bool, Spent> {
        let may_overlap = |a: usize, b: usize| {
            let (ra, rb) = (l.bounds(places[a]), l.bounds(places[b]));
            ra[0].0 < rb[1].1 && rb[0].0 < ra[1].1 && ra[2].0 < rb[3].1 && rb[2].0 < ra[3].1
        };
        let Some(k) = pairs.iter().position(|&(a, b)| may_overlap(a, b)) else {
            // The least value of every coordinate is a solution of each axis.
            // (Meant after [`Scene::feasible`], where every object has a place.)
            self.last = (0..self.objects.len())
                .map(|i| match places[i] {
                    NO_PLACE => [0; 4],
                    p => l.bounds(p).map(|(lo, _)| lo),
                })
                .collect();
            return Ok(true);
        };
        let (a, b) = pairs[k];
        let rest: Vec<(usize, usize)> = pairs[k + 1..].to_vec();
        let ways = [
            (a, b, Axis::X),
            (b, a, Axis::X),
            (a, b, Axis::Y),
            (b, a, Axis::Y),
        ];
        for (first, second, axis) in ways {
            self.spend()?;
            let mut next = l.clone();
            if next.separate(places[first], places[second], axis)
                && self.apart(next, places, &rest)?
            {
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// A lower bound on how many of `open` a repair re-places: greedily, disjoint cliques of pairs
/// that cannot both stay; all but one of each clique must move.
fn clique_bound(open: &[usize], edges: &[(usize, usize)]) -> usize {
    let adjacent = |a: usize, b: usize| edges.contains(&(a.min(b), a.max(b)));
    let mut used = vec![false; open.len()];
    let mut bound = 0;
    for i in 0..open.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut clique = vec![open[i]];
        for j in i + 1..open.len() {
            if !used[j] && clique.iter().all(|&c| adjacent(c, open[j])) {
                used[j] = true;
                clique.push(open[j]);
            }
        }
        bound += clique.len() - 1;
    }
    bound
}

/// Combinations of `from` of size `r`, in order, calling `f` on each until it returns `true`.
fn combinations(
    from: &[usize],
    r: usize,
    f: &mut dyn FnMut(&[usize]) -> Result<bool, Spent>,
) -> Result<Option<Vec<usize>>, Spent> {
    fn go(
        from: &[usize],
        r: usize,
        start: usize,
        cur: &mut Vec<usize>,
        f: &mut dyn FnMut(&[usize]) -> Result<bool, Spent>,
    ) -> Result<bool, Spent> {
        if cur.len() == r {
            return f(cur);
        }
        for i in start..from.len() {
            if from.len() - i < r - cur.len() {
                break;
            }
            cur.push(from[i]);
            if go(from, r, i + 1, cur, f)? {
                return Ok(true);
            }
            cur.pop();
        }
        Ok(false)
    }
    let mut cur = Vec::new();
    Ok(go(from, r, 0, &mut cur, f)?.then_some(cur))
}

fn intersects(a: &RectBounds, b: &RectBounds) -> bool {
    // Exact sightings: `lo` is the seen coordinate.
    a[0].lo < b[1].hi && b[0].lo < a[1].hi && a[2].lo < b[3].hi && b[2].lo < a[3].hi
}

/// Checks every support; reports a smaller repair as [`crate::Violation::NotFewest`] and a
/// support whose enumeration ran out of budget as [`Undecided`].
pub fn check(cx: &mut Ctx, finals: &[Final], budget: u64) -> Vec<Undecided> {
    let mut undecided = Vec::new();
    let mut found = Vec::new();
    for f in finals {
        match support(cx, f, budget) {
            Ok(Some(Found::Fewer(v))) => found.push(v),
            Ok(Some(Found::OutOfReach(fewer))) => undecided.push(Undecided {
                support: cx.name(f.support).into(),
                reason: format!(
                    "a layout with fewer objects re-placed ({}) exists, but no sequence of moves to it was found",
                    fewer.join(", ")
                ),
            }),
            Ok(None) => {}
            Err(Spent) => undecided.push(Undecided {
                support: cx.name(f.support).into(),
                reason: format!(
                    "the search for a repair with fewer objects than the plan's ran past its budget of {budget} layout solves"
                ),
            }),
        }
    }
    cx.out.extend(found);
    undecided
}

fn support(cx: &Ctx, f: &Final, budget: u64) -> Result<Option<Found>, Spent> {
    let program = cx.program;
    let mut objects = Vec::new();
    let mut seen = Vec::new();
    let mut candidates = Vec::new();
    let mut always = Vec::new();
    for (k, o, s) in observations(cx) {
        if s != f.support || goal_elsewhere(cx, o, s) || objects.contains(&o) {
            continue;
        }
        let i = objects.len();
        objects.push(o);
        seen.push(program.fluents[k].at);
        if program.concept_of(o).kind == ConceptKind::Movable {
            candidates.push(i);
        } else {
            always.push(i);
        }
    }
    for &(o, _, _) in &f.objects {
        if !objects.contains(&o) {
            objects.push(o);
            seen.push(None);
        }
    }
    let moved: Vec<usize> = candidates
        .iter()
        .copied()
        .filter(|&i| f.moved(cx, objects[i]))
        .collect();
    if moved.is_empty() {
        return Ok(None);
    }
    let mut knowledge = Layout::new(program, f.support, &objects);
    let mut sc = Scene {
        cx,
        support: f.support,
        knowledge: knowledge.solve().then_some(knowledge),
        objects,
        seen,
        budget,
        last: Vec::new(),
    };
    let with = |extra: &[usize]| -> Vec<usize> { always.iter().chain(extra).copied().collect() };
    let mut forced = Vec::new();
    let mut open = Vec::new();
    for &c in &candidates {
        if !sc.layout(&with(&[c]))? {
            forced.push(c);
        } else {
            open.push(c);
        }
    }
    let mut edges = Vec::new();
    for (k, &a) in open.iter().enumerate() {
        for &b in &open[k + 1..] {
            let clash = match (&sc.seen[a], &sc.seen[b]) {
                (Some(ra), Some(rb)) => intersects(ra, rb),
                _ => false,
            };
            if clash || !sc.layout(&with(&[a, b]))? {
                edges.push((a, b));
            }
        }
    }
    let lower = forced.len() + clique_bound(&open, &edges);
    tracing::debug!(
        support = cx.name(f.support),
        forced = forced.len(),
        pairs = edges.len(),
        lower,
        moved = moved.len(),
        "fewest"
    );
    let area = area(program, f.support);
    let exact = |r: &RectBounds| -> Rect { r.map(|b| b.lo) };
    let names = |v: &mut dyn Iterator<Item = usize>, sc: &Scene| -> Vec<String> {
        let mut n: Vec<String> = v.map(|i| cx.name(sc.objects[i]).to_string()).collect();
        n.sort();
        n
    };
    if lower >= moved.len() {
        return Ok(None); // the clique bound alone: no smaller set
    }
    // Part by part: a bound that the plan's count may already meet, else the sets below it.
    let mut parts = Parts::new(&mut sc, &open, &edges)?;
    let floor = forced.len() + parts.bound(&mut sc, &always, moved.len() - forced.len())?;
    tracing::debug!(parts = parts.count(), floor, "fewest by parts");
    // A smaller repair whose layout no plan was shown to reach, if any.
    let mut unreached: Option<Vec<String>> = None;
    for size in floor.max(lower)..moved.len() {
        let r = size - forced.len();
        let pick = parts.each_of_size(&mut sc, &always, r, &mut |sc, free: &[usize]| {
            let stay: Vec<usize> = open.iter().copied().filter(|c| !free.contains(c)).collect();
            let pinned = with(&stay);
            if !sc.feasible(&pinned)? {
                return Ok(false);
            }
            let staying: Vec<Rect> = pinned
                .iter()
                .filter_map(|&i| sc.seen[i].as_ref().map(exact))
                .collect();
            let moves: Vec<Move> = (0..sc.objects.len())
                .filter(|i| !pinned.contains(i))
                .map(|i| Move {
                    seen: sc.seen[i].as_ref().map(exact),
                    to: sc.last[i],
                })
                .collect();
            if reachable(program, area, &staying, &moves) {
                return Ok(true);
            }
            if unreached.is_none() {
                unreached = Some(names(&mut forced.iter().chain(free).copied(), sc));
            }
            Ok(false)
        })?;
        if let Some(mut free) = pick {
            free.sort_unstable();
            return Ok(Some(Found::Fewer(crate::Violation::NotFewest {
                support: cx.name(f.support).into(),
                moved: names(&mut moved.iter().copied(), &sc),
                fewer: names(&mut forced.iter().chain(&free).copied(), &sc),
            })));
        }
    }
    Ok(unreached.map(Found::OutOfReach))
}

/// What a support's check found against the plan.
enum Found {
    /// A smaller repair that a plan reaches.
    Fewer(crate::Violation),
    /// A smaller repair's layout (these objects re-placed) that no plan was shown to reach.
    OutOfReach(Vec<String>),
}
