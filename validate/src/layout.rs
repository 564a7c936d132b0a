//! The layout of one bounded support as two simple temporal problems, one per axis, built from
//! the program's knowledge as data: one place per concept (the support's own, every concept of
//! the knowledge, every object's; a group, the rectangle of its one instance, and its concepts
//! only where the support holds it), each place's size, the support's `at`, every `spatial`
//! rule reduced by [`crate::allen`], and pins for the objects.

use spatula_lang::model::{ConceptId, ObjectId, Program, RectBounds};

use crate::allen;
use crate::stp::Stp;

/// x or y.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The x axis (`x1`, `x2`).
    X,
    /// The y axis (`y1`, `y2`).
    Y,
}

/// The two axes of one support's layout.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Each place: its concept and instance (0 for a concept outside groups).
    concepts: Vec<(ConceptId, u32)>,
    x: Stp,
    y: Stp,
}

fn start(place: usize) -> usize {
    2 * place + 1
}

fn end(place: usize) -> usize {
    2 * place + 2
}

impl Layout {
    /// The layout of `support` with places for the concepts of `objects` too; not yet solved.
    pub fn new(program: &Program, support: ObjectId, objects: &[ObjectId]) -> Layout {
        let own = program.objects[support.ix()].concept;
        let mut concepts = vec![(own, 0)];
        let known = program.knowledge.iter().flat_map(|r| [r.a, r.b]);
        let mine = objects.iter().map(|o| program.objects[o.ix()].concept);
        for c in known.chain(mine) {
            // A group and its concepts: a place per instance the support holds (none where it
            // holds none); any other concept one.
            if c != own && !concepts.iter().any(|&(k, _)| k == c) {
                concepts.extend((0..program.places_on(c, support)).map(|i| (c, i)));
            }
        }
        let n = 2 * concepts.len() + 1;
        let mut l = Layout {
            concepts,
            x: Stp::new(n),
            y: Stp::new(n),
        };
        let space = program.space;
        for (k, (c, _)) in l.concepts.clone().iter().enumerate() {
            for stp in [&mut l.x, &mut l.y] {
                stp.post(start(k), 0, Some(0), Some(space));
                stp.post(end(k), 0, Some(0), Some(space));
                stp.post(end(k), start(k), Some(0), None);
            }
            if let Some((w, h)) = program.concepts[c.ix()].size {
                let (lo, hi) = allen::ends(w);
                l.x.post(end(k), start(k), lo, hi);
                let (lo, hi) = allen::ends(h);
                l.y.post(end(k), start(k), lo, hi);
            }
        }
        if let Some(at) = &program.objects[support.ix()].at {
            l.pin_bounds(0, at);
        }
        for rule in &program.knowledge {
            // Between two concepts of one group, instance by instance; otherwise between every
            // place of each side.
            let same_group = program.group_of(rule.a).is_some()
                && program.group_of(rule.a) == program.group_of(rule.b);
            let sides: Vec<(usize, usize)> = l
                .places(rule.a)
                .flat_map(|(a, ia)| l.places(rule.b).map(move |(b, ib)| (a, ia, b, ib)))
                .filter(|&(_, ia, _, ib)| !same_group || ia == ib)
                .map(|(a, _, b, _)| (a, b))
                .collect();
            for (a, b) in sides {
                for (stp, rel) in [(&mut l.x, &rule.rx), (&mut l.y, &rule.ry)] {
                    for d in allen::diffs(rel) {
                        let pt = |p: allen::Pt| match p {
                            allen::Pt::As => start(a),
                            allen::Pt::Ae => end(a),
                            allen::Pt::Bs => start(b),
                            allen::Pt::Be => end(b),
                        };
                        stp.post(pt(d.x), pt(d.y), d.lo, d.hi);
                    }
                }
            }
        }
        l
    }

    /// The places of a concept, with their instance (0-based), in order.
    fn places(&self, c: ConceptId) -> impl Iterator<Item = (usize, u32)> + '_ {
        self.concepts
            .iter()
            .enumerate()
            .filter(move |(_, &(k, _))| k == c)
            .map(|(p, &(_, i))| (p, i))
    }

    /// The place of a concept (its first instance's, for a group's concept).
    pub fn place(&self, c: ConceptId) -> Option<usize> {
        self.places(c).next().map(|(p, _)| p)
    }

    /// The place of concept `c` in instance `k` (1-based) of its group; for a concept outside
    /// groups, its one place whatever `k`.
    pub fn place_in(&self, c: ConceptId, k: u32) -> Option<usize> {
        let mut all = self.places(c).peekable();
        let first = *all.peek()?;
        if self.places(c).count() == 1 {
            return Some(first.0);
        }
        all.find(|&(_, i)| i + 1 == k).map(|(p, _)| p)
    }

    /// Bounds each corner of a place (before solving: no propagation).
    pub fn pin_bounds(&mut self, place: usize, at: &RectBounds) {
        let (lo, hi) = allen::ends(at[0]);
        self.x.post(start(place), 0, lo, hi);
        let (lo, hi) = allen::ends(at[1]);
        self.x.post(end(place), 0, lo, hi);
        let (lo, hi) = allen::ends(at[2]);
        self.y.post(start(place), 0, lo, hi);
        let (lo, hi) = allen::ends(at[3]);
        self.y.post(end(place), 0, lo, hi);
    }

    /// On a solved layout: bounds each corner of a place and keeps it solved; whether it
    /// stays consistent.
    pub fn pin_solved(&mut self, place: usize, at: &RectBounds) -> bool {
        let bound = |stp: &mut Stp, p: usize, r| {
            let (lo, hi) = allen::ends(r);
            lo.is_none_or(|lo| stp.add_at_least(p, 0, lo))
                && hi.is_none_or(|hi| stp.add_at_least(0, p, hi.saturating_neg()))
        };
        bound(&mut self.x, start(place), at[0])
            && bound(&mut self.x, end(place), at[1])
            && bound(&mut self.y, start(place), at[2])
            && bound(&mut self.y, end(place), at[3])
    }

    /// Fixes a place to the rectangle `[x1, x2, y1, y2]` (before solving).
    pub fn pin(&mut self, place: usize, r: &[i64; 4]) {
        self.x.post(start(place), 0, Some(r[0]), Some(r[0]));
        self.x.post(end(place), 0, Some(r[1]), Some(r[1]));
        self.y.post(start(place), 0, Some(r[2]), Some(r[2]));
        self.y.post(end(place), 0, Some(r[3]), Some(r[3]));
    }

    /// Solves both axes; whether the layout is consistent.
    pub fn solve(&mut self) -> bool {
        self.x.solve() && self.y.solve()
    }

    /// On a solved layout: the bounds of a place's corners `[x1, x2, y1, y2]`.
    pub fn bounds(&self, place: usize) -> [(i64, i64); 4] {
        [
            self.x.bounds(start(place)),
            self.x.bounds(end(place)),
            self.y.bounds(start(place)),
            self.y.bounds(end(place)),
        ]
    }

    /// On a solved layout: whether place `first` may be kept entirely before (or touching)
    /// `second` on `axis` ([`Layout::separate`] would succeed).
    pub fn may_separate(&self, first: usize, second: usize, axis: Axis) -> bool {
        let stp = match axis {
            Axis::X => &self.x,
            Axis::Y => &self.y,
        };
        stp.admits_at_least(start(second), end(first), 0)
    }

    /// On a solved layout: keeps place `first` entirely before (or touching) `second` on `axis`;
    /// whether the layout stays consistent.
    pub fn separate(&mut self, first: usize, second: usize, axis: Axis) -> bool {
        let stp = match axis {
            Axis::X => &mut self.x,
            Axis::Y => &mut self.y,
        };
        stp.add_at_least(start(second), end(first), 0)
    }
}
