//! The repairs of one support, listed part by part.
//!
//! The free sightings (movable, not forced) fall into *parts*. Keeping fewer objects never
//! makes a layout inconsistent, so a repair's restriction to one part — that part's moved
//! objects, every other part's free objects moved too — is itself consistent. The repairs of a
//! size are therefore among the combinations of each part's consistent sets, one set per part:
//! each part's are found on its own, a few objects at a time, and each combination is checked
//! whole, so the repairs and their order are those of a listing of every set of the size,
//! whatever the parts are.
//!
//! The parts only decide how fast that goes: a check of a combination fails where objects of
//! two parts could not stay together, and each such failure is paid for again in every
//! combination. So objects that may bear on each other share a part: two that cannot both
//! stay (a clash); two of one group that could stand in one instance of it (where a group's
//! objects are seen apart, each instance's objects, a place setting, make a part); and every
//! object whose concept has a single place (one layout relates them all). A table of K place
//! settings, each disturbed its own way, is then K small parts, its repairs found from the
//! settings one by one and one check per combination, where a listing of the sets of the
//! table's objects grows with the binomial of the table.

use super::covers::for_each_cover;
use super::layout::Layout;
use super::repair::{holds, keep_only, Repair, Sighting};
use crate::backtrack::Backtrack;
use crate::budget::{Budget, Limit};

/// The free sightings of one support split into parts, and each part's consistent sets found
/// so far. Computed from one layout state: a caller keeps it only while the layout is back in
/// that state (the planner keeps it with one adherence decision).
#[derive(Clone, Debug)]
pub struct Parts {
    /// The sightings every repair moves, ascending.
    forced: Vec<usize>,
    /// The sightings no repair may move, ascending.
    fixed: Vec<usize>,
    parts: Vec<Part>,
    /// Whether every repair is impossible (a forced sighting may not move).
    none: bool,
}

/// A part's consistent sets of one size: the sightings moved (ascending), and the rigidity
/// each leaves with every other free sighting moved.
type Sets = Vec<(Vec<usize>, f64)>;

/// One part of the free sightings.
#[derive(Clone, Debug)]
struct Part {
    /// Its sightings, ascending.
    members: Vec<usize>,
    /// Its clashes, as positions in `members`.
    clashes: Vec<(usize, usize)>,
    /// A lower bound on how many of its members any repair moves.
    least: usize,
    /// By how many of its members are moved: the consistent sets of moved sightings
    /// (ascending each, in lexicographic order) and the rigidity each leaves with every other
    /// free sighting moved, once listed.
    sets: Vec<Option<Sets>>,
}

impl Parts {
    /// Splits the free sightings of `sightings` (not in `forced`, movable) into parts, each
    /// clash found by keeping the pair alone; the limit when the budget ran out first.
    pub fn new(
        layout: &mut Layout,
        sightings: &[Sighting],
        forced: &[usize],
        budget: &Budget,
    ) -> Result<Parts, Limit> {
        let none = forced.iter().any(|&i| !sightings[i].movable);
        let free: Vec<usize> = (0..sightings.len())
            .filter(|i| sightings[*i].movable && !forced.contains(i))
            .collect();
        let fixed = (0..sightings.len())
            .filter(|&i| !sightings[i].movable)
            .collect();
        let clashes = clashes(layout, sightings, &free, budget)?;
        // Components by union-find over positions in `free`.
        let mut root: Vec<usize> = (0..free.len()).collect();
        fn find(root: &mut [usize], mut a: usize) -> usize {
            while root[a] != a {
                root[a] = root[root[a]];
                a = root[a];
            }
            a
        }
        let mut join = |a: usize, b: usize| {
            let (ra, rb) = (find(&mut root, a), find(&mut root, b));
            root[ra.max(rb)] = ra.min(rb);
        };
        for &(a, b) in &clashes {
            join(a, b);
        }
        let single: Vec<bool> = free
            .iter()
            .map(|&i| layout.places_of(sightings[i].concept).len() < 2)
            .collect();
        let mut first_single = None;
        for a in 0..free.len() {
            let sa = &sightings[free[a]];
            if single[a] {
                match first_single {
                    Some(f) => join(f, a),
                    None => first_single = Some(a),
                }
                continue;
            }
            for b in a + 1..free.len() {
                if !single[b] && may_share(layout, sa, &sightings[free[b]]) {
                    join(a, b);
                }
            }
        }
        let mut parts: Vec<Part> = Vec::new();
        let mut part_of = vec![usize::MAX; free.len()];
        let mut local = vec![0; free.len()];
        for p in 0..free.len() {
            let r = find(&mut root, p);
            if part_of[r] == usize::MAX {
                part_of[r] = parts.len();
                parts.push(Part {
                    members: Vec::new(),
                    clashes: Vec::new(),
                    least: 0,
                    sets: Vec::new(),
                });
            }
            let part = &mut parts[part_of[r]];
            local[p] = part.members.len();
            part.members.push(free[p]);
        }
        for &(a, b) in &clashes {
            let part = &mut parts[part_of[find(&mut root, a)]];
            part.clashes.push((local[a], local[b]));
        }
        for part in &mut parts {
            part.least = at_least(&part.clashes, part.members.len());
            part.sets = vec![None; part.members.len() + 1];
        }
        Ok(Parts {
            forced: forced.to_vec(),
            fixed,
            parts,
            none,
        })
    }

    /// A lower bound on how many objects any repair moves.
    pub fn least(&self) -> usize {
        self.forced.len() + self.parts.iter().map(|p| p.least).sum::<usize>()
    }

    /// How many parts the free sightings fall into.
    pub fn count(&self) -> usize {
        self.parts.len()
    }

    /// Every repair that moves exactly `k` objects, most flexible first (ties: lowest indices
    /// first): the forced sightings and, from each part, one of its consistent sets, the whole
    /// checked by keeping everything else. Past the budget's limit, the ones found so far (a
    /// list cut short proves nothing: the caller looks at the budget too).
    pub fn repairs_of_size(
        &mut self,
        layout: &mut Layout,
        sightings: &[Sighting],
        k: usize,
        budget: &Budget,
    ) -> Vec<Repair> {
        let mut out = Vec::new();
        if self.none || k < self.least() {
            return out;
        }
        let extra = k - self.forced.len();
        let free: usize = self.parts.iter().map(|p| p.members.len()).sum();
        if extra > free {
            return out;
        }
        // Each part's sets of every count a repair of size `k` may take from it.
        let floor = self.parts.iter().map(|p| p.least).sum::<usize>();
        for part in 0..self.parts.len() {
            let p = &self.parts[part];
            let top = p.members.len().min(extra - (floor - p.least));
            for m in p.least..=top {
                if self.parts[part].sets[m].is_none() {
                    let sets = self.part_sets(layout, sightings, part, m, budget);
                    if budget.out_of_time().is_some() {
                        return out;
                    }
                    self.parts[part].sets[m] = Some(sets);
                }
            }
        }
        if self.parts.is_empty() {
            // Nothing free: the forced objects alone, if the fixed ones can stay.
            if let Some(rigidity) = keep_only(layout, sightings, &self.fixed, budget) {
                out.push(Repair {
                    moved: self.forced.clone(),
                    rigidity,
                });
            }
        } else if let [part] = self.parts.as_slice() {
            // One part: its sets are the repairs, checked as they were listed.
            out.extend(part.sets[extra].iter().flatten().map(|(set, rigidity)| {
                let mut moved = self.forced.clone();
                moved.extend_from_slice(set);
                moved.sort_unstable();
                Repair {
                    moved,
                    rigidity: *rigidity,
                }
            }));
        } else {
            let mut taken = Taken {
                moved: self.forced.clone(),
                kept: self.fixed.clone(),
                sorted: Vec::new(),
            };
            self.combine(layout, sightings, 0, extra, &mut taken, budget, &mut out);
        }
        out.sort_by(|a, b| {
            a.rigidity
                .total_cmp(&b.rigidity)
                .then_with(|| a.moved.cmp(&b.moved))
        });
        out
    }

    /// The sets of `m` members of part `part` whose removal, with every other free sighting
    /// and the forced ones, leaves a consistent layout (the fixed sightings kept).
    fn part_sets(
        &self,
        layout: &mut Layout,
        sightings: &[Sighting],
        part: usize,
        m: usize,
        budget: &Budget,
    ) -> Sets {
        let p = &self.parts[part];
        let mut sets = Vec::new();
        let mut kept: Vec<usize> = Vec::with_capacity(self.fixed.len() + p.members.len());
        let stop = || budget.out_of_time().is_some();
        for_each_cover(p.members.len(), &p.clashes, m, &stop, &mut |chosen| {
            kept.clear();
            kept.extend_from_slice(&self.fixed);
            kept.extend(
                (0..chosen.len())
                    .filter(|&q| !chosen[q])
                    .map(|q| p.members[q]),
            );
            kept.sort_unstable();
            if let Some(rigidity) = keep_only(layout, sightings, &kept, budget) {
                let set = (0..chosen.len()).filter(|&q| chosen[q]);
                sets.push((set.map(|q| p.members[q]).collect(), rigidity));
            }
            budget.out_of_time().is_none()
        });
        sets
    }

    /// Picks a set for parts `part..` with `left` objects still to move between them: each
    /// choice is checked with the parts before it (what they keep, the later parts' objects
    /// moved, must hold: keeping more never mends it), and each whole combination's repair
    /// goes to `out`. Returns `false` past the budget's limit.
    #[allow(clippy::too_many_arguments)]
    fn combine(
        &self,
        layout: &mut Layout,
        sightings: &[Sighting],
        part: usize,
        left: usize,
        taken: &mut Taken,
        budget: &Budget,
        out: &mut Vec<Repair>,
    ) -> bool {
        let Some(p) = self.parts.get(part) else {
            return true;
        };
        let last = part + 1 == self.parts.len();
        let rest: usize = self.parts[part + 1..].iter().map(|q| q.least).sum();
        let rest_room: usize = self.parts[part + 1..].iter().map(|q| q.members.len()).sum();
        let Some(top) = left.checked_sub(rest) else {
            return true;
        };
        for m in p.least..=top.min(p.members.len()) {
            if left - m > rest_room {
                continue;
            }
            let Some(sets) = p.sets[m].as_ref() else {
                continue;
            };
            for (set, _) in sets {
                let marks = (taken.moved.len(), taken.kept.len());
                taken.moved.extend_from_slice(set);
                taken
                    .kept
                    .extend(p.members.iter().filter(|i| !set.contains(i)));
                taken.sorted.clone_from(&taken.kept);
                taken.sorted.sort_unstable();
                let go_on = if last {
                    if let Some(rigidity) = keep_only(layout, sightings, &taken.sorted, budget) {
                        let mut moved = taken.moved.clone();
                        moved.sort_unstable();
                        out.push(Repair { moved, rigidity });
                    }
                    true
                } else if holds(layout, sightings, &taken.sorted, budget) {
                    self.combine(layout, sightings, part + 1, left - m, taken, budget, out)
                } else {
                    true
                };
                taken.moved.truncate(marks.0);
                taken.kept.truncate(marks.1);
                if !go_on || budget.out_of_time().is_some() {
                    return false;
                }
            }
        }
        true
    }
}

/// What a combination of [`Parts::combine`] has taken so far.
struct Taken {
    /// The objects it moves: the forced ones, then each part's set.
    moved: Vec<usize>,
    /// The objects it keeps: the fixed ones, then each part's others.
    kept: Vec<usize>,
    /// `kept`, sorted (the order [`super::assign::keep`] assigns them in).
    sorted: Vec<usize>,
}

/// Whether sightings `a` and `b`, of two concepts of one group, could stand in one instance of
/// it (the first: before any is assigned, the instances are alike).
fn may_share(layout: &mut Layout, a: &Sighting, b: &Sighting) -> bool {
    if a.group.is_none() || a.group != b.group || a.concept == b.concept {
        return false;
    }
    let (Some(&pa), Some(&pb)) = (
        layout.places_of(a.concept).first(),
        layout.places_of(b.concept).first(),
    ) else {
        return false;
    };
    let cp = layout.save_state();
    let ok = layout.equal(a.rect, pa).is_ok() && layout.equal(b.rect, pb).is_ok();
    layout.restore(cp);
    ok
}

/// Pairs of free sightings (positions in `free`) that cannot both stay: every repair moves one
/// of each pair. Found by trying each pair alone; the limit when the budget ran out first.
pub(super) fn clashes(
    layout: &mut Layout,
    sightings: &[Sighting],
    free: &[usize],
    budget: &Budget,
) -> Result<Vec<(usize, usize)>, Limit> {
    let mut out = Vec::new();
    for a in 0..free.len() {
        if let Some(limit) = budget.out_of_time() {
            return Err(limit);
        }
        for b in a + 1..free.len() {
            if !holds(layout, sightings, &[free[a], free[b]], budget) {
                out.push((a, b));
            }
        }
    }
    Ok(out)
}

/// A lower bound on how many of `n` vertices any cover of `clashes` takes: a greedy matching
/// (each matched pair needs one of its own).
fn at_least(clashes: &[(usize, usize)], n: usize) -> usize {
    let mut used = vec![false; n];
    clashes
        .iter()
        .filter(|&&(a, b)| {
            let fresh = !used[a] && !used[b];
            if fresh {
                used[a] = true;
                used[b] = true;
            }
            fresh
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};
    use crate::scene::{build_layout, scenes};
    use crate::spatial::repair::{forced, try_keep};
    use proptest::prelude::*;

    /// Two place settings' worth of knowledge on one table, and a napkin outside the group.
    const KNOWLEDGE: &str = "space 200\nconcept table support\nconcept cup\nconcept fork\n\
        concept knife\nconcept napkin\nconcept setting group\n\
        size cup [5,7] x [5,7]\nsize fork [4,5] x [15,18]\nsize knife [4,5] x [15,18]\n\
        size napkin [6,8] x [6,8]\nsize setting [40,48] x [28,34]\nsize table [100,100] x [40,40]\n\
        spatial fork <b[3,15], d[0,inf)[0,inf)> knife\n\
        spatial cup <d[12,inf)[12,inf), d[3,inf)[3,inf)> setting\n\
        spatial fork <d[2,inf)[2,inf), d[2,inf)[2,inf)> setting\n\
        spatial knife <d[2,inf)[2,inf), d[2,inf)[2,inf)> setting\n\
        spatial setting <d[2,inf)[2,inf), d[2,inf)[2,inf)> table\n\
        spatial napkin <d[0,inf)[0,inf), d[0,inf)[0,inf)> table\n\
        object table1 : table at [0,100] x [0,40] holds 2 setting\n";

    const CONCEPTS: [(&str, i64, i64); 4] = [
        ("cup", 6, 6),
        ("fork", 4, 16),
        ("knife", 4, 16),
        ("napkin", 7, 7),
    ];

    /// Every set of `k` sightings with the forced ones, movable only, that leaves a consistent
    /// layout, in the order of [`Parts::repairs_of_size`]: the plain reference.
    fn brute(layout: &mut Layout, s: &[Sighting], forced: &[usize], k: usize) -> Vec<Repair> {
        let mut out = Vec::new();
        for mask in 0u32..(1 << s.len()) {
            let moved: Vec<usize> = (0..s.len()).filter(|&i| mask & (1 << i) != 0).collect();
            if moved.len() != k
                || moved.iter().any(|&i| !s[i].movable)
                || forced.iter().any(|f| !moved.contains(f))
            {
                continue;
            }
            if let Some(rigidity) = try_keep(layout, s, &moved, &Budget::default()) {
                out.push(Repair { moved, rigidity });
            }
        }
        out.sort_by(|a, b| {
            a.rigidity
                .total_cmp(&b.rigidity)
                .then_with(|| a.moved.cmp(&b.moved))
        });
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn the_parts_give_the_repairs_of_a_brute_force_in_its_order(
            seen in proptest::collection::vec((0usize..4, 0i64..96, 0i64..26), 1..9),
        ) {
            // At most one object of a concept per instance: two settings, one napkin.
            let mut count = [0; 4];
            let seen: Vec<_> = seen
                .into_iter()
                .filter(|&(c, _, _)| {
                    count[c] += 1;
                    count[c] <= if c == 3 { 1 } else { 2 }
                })
                .collect();
            let mut text = String::from(KNOWLEDGE);
            for (i, &(c, x, y)) in seen.iter().enumerate() {
                let (name, w, h) = CONCEPTS[c];
                let (x, y) = (x.min(100 - w), y.min(40 - h));
                text += &format!(
                    "object o{i} : {name}\nfluent f{i}: on(o{i}, table1) at [{x},{}] x [{y},{}]\n",
                    x + w,
                    y + h
                );
            }
            let p = match read(&[Source::new("t.spl", &text)]) {
                Ok(p) => p,
                Err(e) => return Err(TestCaseError::fail(format!("{e}:\n{text}"))),
            };
            let Ok((mut layout, s)) = build_layout(&p, &scenes(&p)[0]) else {
                return Ok(()); // the knowledge alone does not hold on this table
            };
            let budget = Budget::default();
            let Ok(forced) = forced(&mut layout, &s, &budget) else {
                return Err(TestCaseError::fail("no time limit"));
            };
            let Ok(mut parts) = Parts::new(&mut layout, &s, &forced, &budget) else {
                return Err(TestCaseError::fail("no time limit"));
            };
            for k in 0..=s.len() {
                let listed = parts.repairs_of_size(&mut layout, &s, k, &budget);
                let reference = brute(&mut layout, &s, &forced, k);
                prop_assert_eq!(&listed, &reference, "size {} of\n{}", k, text);
                if k < parts.least() {
                    prop_assert!(reference.is_empty(), "the bound holds");
                }
            }
        }
    }
}
