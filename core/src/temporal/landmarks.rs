//! Landmarks: distances along the edges to and from a few chosen points, kept as edges are
//! posted, so that "is `d(x, y) ≤ k`?" can be answered yes without a search when some
//! landmark `L` has `d(x, L) + d(L, y) ≤ k`.
//!
//! A pair the search orders through a chain of precedences is found ordered by walking the
//! chain, which grows with the plan; a landmark on the chain between its two points answers
//! at once. Some of the points made become one ([`is_landmark`], up to [`MAX`]): a fresh point
//! touches no edge, so its distances start unknown and grow as edges reach it. The distances are along
//! posted edges only (paths through the origin the bounds answer already), so each is an
//! upper bound on the true distance, which is all a yes needs; they change only by getting
//! shorter, each change goes to the network's trail, and undo restores them.

use crate::backtrack::NOWHERE;

/// No path known.
pub(super) const FAR: i32 = i32::MAX;

/// The first landmark, and the least spacing between two (in tests, small enough that the
/// networks of the property tests have landmarks: the rule is the same).
#[cfg(not(test))]
const FIRST: u32 = 64;
#[cfg(test)]
const FIRST: u32 = 2;

/// The most landmarks a network keeps (each named by a byte on the trail).
const MAX: usize = 32;
const _: () = assert!(MAX <= u8::MAX as usize + 1);

/// Whether point `p` becomes a landmark: about four per doubling of the points (64, 128,
/// 192, 256, 320, …, 512, 640, …, 1024, 1280, …), so their number grows with the logarithm
/// of the network and they spread over all of it.
fn is_landmark(p: u32) -> bool {
    if p < FIRST {
        return false;
    }
    let step = ((1u32 << (31 - p.leading_zeros())) / 4).max(FIRST);
    p.is_multiple_of(step)
}

/// Which way a landmark's distances go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    /// `d(L, p)`: along out-edges from the landmark.
    From,
    /// `d(p, L)`: along in-edges to it.
    To,
}

/// The landmarks of one network and their distances.
#[derive(Clone, Debug, Default)]
pub(super) struct Landmarks {
    /// The landmark points, in the order they were made.
    points: Vec<u32>,
    /// Per landmark: `d(L, p)` for every point (or [`FAR`]).
    from: Vec<Vec<i32>>,
    /// Per landmark: `d(p, L)` for every point (or [`FAR`]).
    to: Vec<Vec<i32>>,
    /// Per landmark and side, for every point: where on the network's trail the distance's
    /// old value last went (`Trail::push_once`).
    from_at: Vec<Vec<u32>>,
    to_at: Vec<Vec<u32>>,
}

impl Landmarks {
    /// The bytes their distances take.
    pub(super) fn bytes(&self) -> usize {
        self.from
            .iter()
            .chain(&self.to)
            .map(|row| row.len() * 4)
            .sum::<usize>()
            * 2
    }

    /// Landmark `l`'s point (for tests).
    #[cfg(test)]
    pub(super) fn point(&self, l: usize) -> u32 {
        self.points[l]
    }

    /// How many landmarks there are.
    pub(super) fn len(&self) -> usize {
        self.points.len()
    }

    /// Makes room for point `p` (the next point); it becomes a landmark when its turn comes.
    pub(super) fn add_point(&mut self, p: u32) {
        for row in self.from.iter_mut().chain(self.to.iter_mut()) {
            row.push(FAR);
        }
        for row in self.from_at.iter_mut().chain(self.to_at.iter_mut()) {
            row.push(NOWHERE);
        }
        if is_landmark(p) && self.points.len() < MAX {
            let mut row = vec![FAR; p as usize + 1];
            row[p as usize] = 0;
            self.points.push(p);
            self.from.push(row.clone());
            self.to.push(row);
            let at = vec![NOWHERE; p as usize + 1];
            self.from_at.push(at.clone());
            self.to_at.push(at);
        }
    }

    /// Forgets the last point (and the landmark it was, if it was one).
    pub(super) fn pop_point(&mut self, p: u32) {
        if self.points.last() == Some(&p) {
            self.points.pop();
            self.from.pop();
            self.to.pop();
            self.from_at.pop();
            self.to_at.pop();
        }
        for row in self.from.iter_mut().chain(self.to.iter_mut()) {
            row.pop();
        }
        for row in self.from_at.iter_mut().chain(self.to_at.iter_mut()) {
            row.pop();
        }
    }

    /// The distance on `side` of landmark `l` for point `p`.
    pub(super) fn get(&self, l: usize, side: Side, p: u32) -> i32 {
        let row = match side {
            Side::From => &self.from[l],
            Side::To => &self.to[l],
        };
        row[p as usize]
    }

    /// Sets it; returns the old value.
    pub(super) fn set(&mut self, l: usize, side: Side, p: u32, value: i32) -> i32 {
        let row = match side {
            Side::From => &mut self.from[l],
            Side::To => &mut self.to[l],
        };
        std::mem::replace(&mut row[p as usize], value)
    }

    /// Where on the trail the old value of landmark `l`'s distance on `side` for `p` last
    /// went.
    pub(super) fn trailed_at(&mut self, l: usize, side: Side, p: u32) -> &mut u32 {
        let row = match side {
            Side::From => &mut self.from_at[l],
            Side::To => &mut self.to_at[l],
        };
        &mut row[p as usize]
    }

    /// Whether some landmark puts `y` within `k` of `x` (`d(x, L) + d(L, y) ≤ k`).
    pub(super) fn within(&self, x: u32, y: u32, k: i64) -> bool {
        self.to.iter().zip(&self.from).any(|(to, from)| {
            let (a, b) = (to[x as usize], from[y as usize]);
            a != FAR && b != FAR && i64::from(a) + i64::from(b) <= k
        })
    }
}
