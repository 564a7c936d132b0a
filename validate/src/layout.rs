//! The layout of one bounded support as two simple temporal problems, one per axis, built from
//! the program's knowledge as data: one place per concept (the support's own, every concept of
//! the knowledge, every object's; a group, the rectangle of its one instance, and its concepts
//! only where the support holds it), each place's size, the support's `at`, every `spatial`
//! rule reduced by [`crate::allen`], and pins for the objects.

use spatula_core::model::{ConceptId, ObjectId, Program, RectBounds};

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
    concepts: Vec<ConceptId>,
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
        let mut concepts = vec![program.objects[support.ix()].concept];
        let known = program.knowledge.iter().flat_map(|r| [r.a, r.b]);
        let mine = objects.iter().map(|o| program.objects[o.ix()].concept);
        for c in known.chain(mine) {
            // A group (its one instance) and its concepts only where the support holds it.
            if !concepts.contains(&c) && program.has_place(c, support) {
                concepts.push(c);
            }
        }
        let n = 2 * concepts.len() + 1;
        let mut l = Layout {
            concepts,
            x: Stp::new(n),
            y: Stp::new(n),
        };
        let space = program.space;
        for (k, c) in l.concepts.clone().iter().enumerate() {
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
            let (Some(a), Some(b)) = (l.place(rule.a), l.place(rule.b)) else {
                continue;
            };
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
        l
    }

    /// The place of a concept.
    pub fn place(&self, c: ConceptId) -> Option<usize> {
        self.concepts.iter().position(|&k| k == c)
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
