//! Which observed objects to re-place so that a support's layout adheres to the knowledge.
//!
//! A *repair* is a set of observed objects whose observations are left out of the layout (their
//! places become free, to be filled by new placement goals) such that the layout is
//! consistent. Repairs are offered fewest objects first, then most flexible first (lowest
//! rigidity). One piece serves `spatula check` (the best repairs) and the planner (every
//! repair, in order, as the resolvers of an adherence conflict).

use super::assign::keep;
use super::layout::{Layout, RectVars};
use super::parts::Parts;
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
    let kept: Vec<usize> = (0..sightings.len())
        .filter(|i| !moved.contains(i))
        .collect();
    keep_only(layout, sightings, &kept, budget)
}

/// Keeps only the sightings `kept` ([`keep`]) and reports the rigidity if the layout is
/// consistent; the layout is left as it was.
pub(super) fn keep_only(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
) -> Option<f64> {
    kept_then(layout, sightings, kept, budget, Layout::rigidity)
}

/// Whether keeping only the sightings `kept` ([`keep`]) leaves a consistent layout; the
/// layout is left as it was.
pub(super) fn holds(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
) -> bool {
    kept_then(layout, sightings, kept, budget, |_| ()).is_some()
}

/// Keeps only the sightings `kept` and, if the layout is consistent, reads it with `read`;
/// the layout is left as it was.
fn kept_then<T>(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
    read: impl FnOnce(&Layout) -> T,
) -> Option<T> {
    let cp = layout.save_state();
    let out = keep(layout, sightings, kept, budget).map(|_| read(layout));
    layout.restore(cp);
    out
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
        if !holds(layout, sightings, &[i], budget) {
            out.push(i);
        }
    }
    Ok(out)
}

/// Every repair that moves exactly `k` objects, most flexible first (ties: lowest indices
/// first). A repair must contain every `forced` index and only movable sightings. The sets are
/// found part by part ([`Parts`]); past the budget's limit, the ones found so far are returned
/// (a list cut short proves nothing: the caller looks at the budget too).
pub fn repairs_of_size(
    layout: &mut Layout,
    sightings: &[Sighting],
    forced: &[usize],
    k: usize,
    budget: &Budget,
) -> Vec<Repair> {
    match Parts::new(layout, sightings, forced, budget) {
        Ok(mut parts) => parts.repairs_of_size(layout, sightings, k, budget),
        Err(_) => Vec::new(),
    }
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
    let mut parts = Parts::new(layout, sightings, &forced, budget)?;
    for k in parts.least()..=sightings.len() {
        let found = parts.repairs_of_size(layout, sightings, k, budget);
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
        let all = crate::spatial::parts::clashes(&mut layout, &s, &free, &Budget::default())
            .unwrap_or_default();
        assert_eq!(all.len(), n * (n - 1) / 2);
        let best = minimal_repairs(&mut layout, &s, &Budget::default())
            .unwrap()
            .unwrap();
        assert_eq!(best.len(), n);
        assert!(best.iter().all(|r| r.moved.len() == n - 1));
    }
}
