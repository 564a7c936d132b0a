//! Which instance of its group each object of a group's concept takes, when a support holds
//! two instances or more: the assignment is part of the choice of what to keep where it was
//! seen (`language.md`, Extension 1). For an object whose concept has a single place (every
//! concept outside groups, and one instance) there is nothing to choose.

use super::apart::{can_be_apart, stuck};
use super::layout::{Layout, RectVars};
use super::repair::Sighting;
use crate::backtrack::Backtrack;
use crate::budget::Budget;
use crate::model::ConceptId;

/// Keeps every sighting of `kept` (indices) where it was seen, each in a place of its concept,
/// the instances that hold one of them kept apart; posts it and returns the place of every
/// sighting (the moved ones keep [`Sighting::place`]). `None`, with nothing left posted, when
/// no assignment can. On success the states its search saved stay saved: the caller takes it
/// back by restoring a level it saved before (which drops them).
///
/// Sightings with one place take it. The others are assigned in index order to the instances
/// whose place for their concept is still free, lowest first, and to one instance only of
/// those still empty (empty instances are alike: trying a second would try the same layout
/// again).
pub fn keep(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
) -> Option<Vec<RectVars>> {
    let mut found = None;
    let cp = layout.save_state();
    search(layout, sightings, kept, budget, &mut |_, places| {
        found = Some(places.to_vec());
        true
    });
    if found.is_none() {
        layout.restore(cp);
    }
    found
}

/// As [`keep`], calling `visit` with the layout (the assignment posted) and the places of
/// every assignment that keeps the sightings of `kept`, in the same order, until it returns
/// true. Leaves the layout as it was.
pub fn each_keep(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
    visit: &mut dyn FnMut(&mut Layout, &[RectVars]) -> bool,
) {
    let cp = layout.save_state();
    search(layout, sightings, kept, budget, visit);
    layout.restore(cp);
}

/// The search of [`keep`] and [`each_keep`]: `leaf` is called at each assignment that holds
/// (constraints posted); true stops the search there, leaving them posted.
fn search(
    layout: &mut Layout,
    sightings: &[Sighting],
    kept: &[usize],
    budget: &Budget,
    leaf: &mut dyn FnMut(&mut Layout, &[RectVars]) -> bool,
) {
    let mut places: Vec<RectVars> = sightings.iter().map(|s| s.place).collect();
    let mut grouped = Vec::new();
    for &i in kept {
        let s = &sightings[i];
        if layout.places_of(s.concept).len() > 1 {
            grouped.push(i);
        } else if layout.equal(s.rect, s.place).is_err() {
            return;
        }
    }
    let mut search = Search {
        layout,
        sightings,
        order: &grouped,
        taken: Vec::new(),
        places: &mut places,
        budget,
        leaf,
    };
    search.assign(0);
}

/// The assignment's search state.
struct Search<'a> {
    layout: &'a mut Layout,
    sightings: &'a [Sighting],
    /// The sightings to assign, in order.
    order: &'a [usize],
    /// `(group, concept, instance)` of every sighting assigned so far.
    taken: Vec<(Option<ConceptId>, ConceptId, usize)>,
    places: &'a mut Vec<RectVars>,
    budget: &'a Budget<'a>,
    /// Called at each assignment that holds: true stops there.
    leaf: &'a mut dyn FnMut(&mut Layout, &[RectVars]) -> bool,
}

impl Search<'_> {
    /// Assigns `order[at..]`; true (the constraints left posted) when it can.
    fn assign(&mut self, at: usize) -> bool {
        let Some(&i) = self.order.get(at) else {
            return self.instances_apart() && (self.leaf)(self.layout, self.places);
        };
        if self.budget.out_of_time().is_some() {
            return false;
        }
        let s = self.sightings[i];
        let count = self.layout.places_of(s.concept).len();
        let used = |taken: &[(Option<ConceptId>, ConceptId, usize)], k: usize| {
            taken.iter().any(|&(g, _, j)| g == s.group && j == k)
        };
        for k in 0..count {
            if self.taken.iter().any(|&(_, c, j)| c == s.concept && j == k) {
                continue; // its place for this concept holds another object
            }
            if !used(&self.taken, k) && (0..k).any(|j| !used(&self.taken, j)) {
                break; // a lower empty instance was tried: this one is alike
            }
            let place = self.layout.places_of(s.concept)[k];
            let cp = self.layout.save_state();
            if self.layout.equal(s.rect, place).is_ok() && self.apart_from_others(s.group, k) {
                self.taken.push((s.group, s.concept, k));
                self.places[i] = place;
                if self.assign(at + 1) {
                    return true;
                }
                self.taken.pop();
                self.places[i] = s.place;
            }
            self.layout.restore(cp);
        }
        false
    }

    /// Whether instance `k` of `group` may still be kept apart from each other instance of it
    /// that holds a kept object, pair by pair: what no side can keep apart now, no later
    /// assignment can (the whole is checked at the end, [`Search::instances_apart`]).
    fn apart_from_others(&self, group: Option<ConceptId>, k: usize) -> bool {
        let Some(g) = group else {
            return true;
        };
        let rects = self.layout.places_of(g);
        let Some(&own) = rects.get(k) else {
            return true;
        };
        self.taken
            .iter()
            .all(|&(other, _, j)| other != group || j == k || !stuck(self.layout, rects[j], own))
    }

    /// Whether the instances that hold a kept object may still be kept apart, group by group.
    /// (The empty ones are placed with the repair, [`crate::plan`]'s adherence: checking them
    /// here would pack every instance again for each set of objects tried.)
    fn instances_apart(&mut self) -> bool {
        let groups = self.layout.groups().to_vec();
        groups.iter().all(|&g| {
            let rects: Vec<RectVars> = (0..self.layout.places_of(g).len())
                .filter(|&k| {
                    self.taken
                        .iter()
                        .any(|&(group, _, j)| group == Some(g) && j == k)
                })
                .map(|k| self.layout.places_of(g)[k])
                .collect();
            rects.len() < 2 || can_be_apart(self.layout, &rects, self.budget).unwrap_or(false)
        })
    }
}
