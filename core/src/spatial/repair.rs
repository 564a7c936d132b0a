//! Which observed objects to re-place so that a support's layout adheres to the knowledge.
//!
//! A *repair* is a set of observed objects whose observations are left out of the layout (their
//! places become free, to be filled by new placement goals) such that the layout is
//! consistent. Repairs are offered fewest objects first, then most flexible first (lowest
//! rigidity). One piece serves `spatula check` (the best repairs) and the planner (every
//! repair, in order, as the resolvers of an adherence conflict).

use super::assign::keep;
use super::covers::for_each_cover;
use super::layout::{Layout, RectVars};
use crate::backtrack::Backtrack;
use crate::budget::{Budget, Limit};
use crate::model::{ConceptId, ObjectId};

/// An object seen on the support: its observed rectangle and the place of its concept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sighting {
    /// The object.
    pub object: ObjectId,
    /// Its concept.
    pub concept: ConceptId,
    /// The group whose instances its concept's places lie in, if any.
    pub group: Option<ConceptId>,
    /// Its observed rectangle.
    pub rect: RectVars,
    /// The place of its concept (the first instance's, where the support holds several:
    /// which one it takes is chosen with what is kept, [`super::assign::keep`]).
    pub place: RectVars,
    /// Whether a plan may re-place it.
    pub movable: bool,
}

/// A set of objects to re-place and the rigidity of the layout it leaves.
#[derive(Clone, Debug, PartialEq)]
pub struct Repair {
    /// Indices into the sightings, ascending.
    pub moved: Vec<usize>,
    /// Rigidity of the repaired layout (lower is more flexible).
    pub rigidity: f64,
}

/// Keeps every sighting not in `moved` (its observation takes a place of its concept,
/// [`keep`]) and reports the rigidity if the layout is consistent. The layout is left as it
/// was.
pub fn try_keep(
    layout: &mut Layout,
    sightings: &[Sighting],
    moved: &[usize],
    budget: &Budget,
) -> Option<f64> {
    let cp = layout.save_state();
    let kept: Vec<usize> = (0..sightings.len())
        .filter(|i| !moved.contains(i))
        .collect();
    let rigidity = keep(layout, sightings, &kept, budget).map(|_| layout.rigidity());
    layout.restore(cp);
    rigidity
}

/// Keeps only the sightings `kept` ([`keep`]); as [`try_keep`] otherwise.
fn try_keep_only(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
) -> Option<()> {
    let cp = layout.save_state();
    let ok = keep(layout, sightings, kept, budget).map(drop);
    layout.restore(cp);
    ok
}

/// Sightings that cannot stay even alone: every repair contains them. Stops at the budget's
/// limit.
pub fn forced(
    layout: &mut Layout,
    sightings: &[Sighting],
    budget: &Budget,
) -> Result<Vec<usize>, Limit> {
    let mut out = Vec::new();
    for i in 0..sightings.len() {
        if let Some(limit) = budget.out_of_time() {
            return Err(limit);
        }
        if try_keep_only(layout, sightings, &[i], budget).is_none() {
            out.push(i);
        }
    }
    Ok(out)
}

/// Pairs of free sightings (positions in `free`) that cannot both stay: every repair moves one
/// of each pair. Found by trying each pair alone; `None` past the budget's limit.
fn clashes(
    layout: &mut Layout,
    sightings: &[Sighting],
    free: &[usize],
    budget: &Budget,
) -> Option<Vec<(usize, usize)>> {
    let mut out = Vec::new();
    for a in 0..free.len() {
        if budget.out_of_time().is_some() {
            return None;
        }
        for b in a + 1..free.len() {
            if try_keep_only(layout, sightings, &[free[a], free[b]], budget).is_none() {
                out.push((a, b));
            }
        }
    }
    Some(out)
}

/// A lower bound on how many free sightings any repair moves: a greedy matching of the clashes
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

fn by_rigidity(out: &mut [Repair]) {
    out.sort_by(|a, b| {
        a.rigidity
            .total_cmp(&b.rigidity)
            .then_with(|| a.moved.cmp(&b.moved))
    });
}

/// Every repair that moves exactly `k` objects, most flexible first (ties: lowest indices
/// first). A repair must contain every `forced` index and only movable sightings. Sets that
/// leave two clashing sightings in place are skipped without a trial; still, the number of sets
/// grows as a binomial: past the budget's limit, the ones found so far are returned (a list
/// cut short proves nothing: the caller looks at the budget too).
pub fn repairs_of_size(
    layout: &mut Layout,
    sightings: &[Sighting],
    forced: &[usize],
    k: usize,
    budget: &Budget,
) -> Vec<Repair> {
    let mut out = Vec::new();
    if forced.len() > k || forced.iter().any(|&i| !sightings[i].movable) {
        return out;
    }
    let free: Vec<usize> = (0..sightings.len())
        .filter(|i| sightings[*i].movable && !forced.contains(i))
        .collect();
    let extra = k - forced.len();
    if extra > free.len() {
        return out;
    }
    let Some(clashes) = clashes(layout, sightings, &free, budget) else {
        return out;
    };
    if extra < at_least(&clashes, free.len()) {
        return out;
    }
    // The sets of `extra` among `free` that move one of every clashing pair, in
    // lexicographic order.
    let mut moved: Vec<usize> = Vec::with_capacity(k);
    let stop = || budget.out_of_time().is_some();
    for_each_cover(free.len(), &clashes, extra, &stop, &mut |chosen| {
        moved.clear();
        moved.extend_from_slice(forced);
        moved.extend((0..free.len()).filter(|&p| chosen[p]).map(|p| free[p]));
        moved.sort_unstable();
        if let Some(rigidity) = try_keep(layout, sightings, &moved, budget) {
            out.push(Repair {
                moved: moved.clone(),
                rigidity,
            });
        }
        budget.out_of_time().is_none()
    });
    by_rigidity(&mut out);
    out
}

/// The repairs with the fewest objects, most flexible first; `Ok(None)` when even re-placing
/// every movable object cannot make the layout consistent; the limit when the budget ran out
/// first.
pub fn minimal_repairs(
    layout: &mut Layout,
    sightings: &[Sighting],
    budget: &Budget,
) -> Result<Option<Vec<Repair>>, Limit> {
    let forced = forced(layout, sightings, budget)?;
    for k in forced.len()..=sightings.len() {
        let found = repairs_of_size(layout, sightings, &forced, k, budget);
        if let Some(limit) = budget.out_of_time() {
            return Err(limit);
        }
        if !found.is_empty() {
            return Ok(Some(found));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};
    use crate::scene::{build_layout, scenes};

    fn exp(layout: &str, problem: &str) -> crate::model::Program {
        read(&[
            Source::new("g5.spl", include_str!("../../../examples/domains/g5.spl")),
            Source::new("layout.spl", layout),
            Source::new("exp.spl", problem),
        ])
        .unwrap()
    }

    fn moved(p: &crate::model::Program, s: &[Sighting], r: &Repair) -> Vec<String> {
        r.moved
            .iter()
            .map(|&i| p.objects[s[i].object.ix()].name.clone())
            .collect()
    }

    #[test]
    fn experiment_1_needs_both_utensils_moved_and_both_are_forced() {
        let p = exp(
            include_str!("../../../examples/domains/layout-right.spl"),
            include_str!("../../../examples/domains/exp1.spl"),
        );
        let (mut layout, s) = build_layout(&p, &scenes(&p)[0]).unwrap();
        assert!(try_keep(&mut layout, &s, &[], &Budget::default()).is_none());
        assert_eq!(forced(&mut layout, &s, &Budget::default()), Ok(vec![0, 1]));
        let best = minimal_repairs(&mut layout, &s, &Budget::default())
            .unwrap()
            .unwrap();
        assert_eq!(best.len(), 1);
        assert_eq!(moved(&p, &s, &best[0]), ["fork1", "knife1"]);
    }

    #[test]
    fn experiment_3_needs_the_knife_only_and_the_layout_is_left_as_it_was() {
        let p = exp(
            include_str!("../../../examples/domains/layout-left.spl"),
            include_str!("../../../examples/domains/exp3.spl"),
        );
        let (mut layout, s) = build_layout(&p, &scenes(&p)[0]).unwrap();
        let before = layout.rigidity();
        let best = minimal_repairs(&mut layout, &s, &Budget::default())
            .unwrap()
            .unwrap();
        assert_eq!(
            best.iter().map(|r| moved(&p, &s, r)).collect::<Vec<_>>(),
            [vec!["knife1".to_string()]]
        );
        assert_eq!(layout.rigidity(), before, "trying repairs leaves no trace");
        let both = repairs_of_size(&mut layout, &s, &[], 2, &Budget::default());
        assert_eq!(both.len(), 1, "moving both also works, and comes later");
    }

    #[test]
    fn objects_that_all_clash_keep_exactly_one_and_clashing_pairs_are_never_tried() {
        // Sixteen objects seen in one spot, each concept right of the previous one: any one may
        // stay, the fifteen others move. Without the clash pruning this enumerates every
        // smaller set first (tens of thousands of trials).
        let n = 16;
        let mut text =
            String::from("space 1000\nconcept table support\nsize table [600,600] x [600,600]\n");
        text += "object table1 : table at [0,600] x [0,600]\n";
        for i in 0..n {
            text += &format!("concept c{i}\nsize c{i} [1,1] x [1,1]\nobject o{i} : c{i}\n");
            text += &format!("fluent f{i}: on(o{i}, table1) at [300,301] x [300,301]\n");
        }
        for i in 0..n - 1 {
            text += &format!("spatial c{i} <b, eq> c{}\n", i + 1);
        }
        let p = read(&[Source::new("many.spl", text)]).unwrap();
        let (mut layout, s) = build_layout(&p, &scenes(&p)[0]).unwrap();
        let free: Vec<usize> = (0..s.len()).collect();
        let all = clashes(&mut layout, &s, &free, &Budget::default()).unwrap_or_default();
        assert_eq!(all.len(), n * (n - 1) / 2);
        let best = minimal_repairs(&mut layout, &s, &Budget::default())
            .unwrap()
            .unwrap();
        assert_eq!(best.len(), n);
        assert!(best.iter().all(|r| r.moved.len() == n - 1));
    }
}
