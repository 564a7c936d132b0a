//! The layout of one bounded support under the general spatial knowledge (ARA+).
//!
//! A rectangle is two intervals, one per axis, and each axis is one [`SparseStn`]: `size` is a
//! duration, `at` absolute bounds, and `A <rx, ry> B` posts `rx` on the x network and `ry` on
//! the y network. Every concept of the knowledge, the support's own and the concepts of the
//! objects on the support each stand for one *place*; an object that stays where it was seen
//! takes its concept's place (equal rectangles). Observed rectangles are rectangles of their own,
//! so that a plan can leave an observation out of the layout when it re-places the object.
//! A group that the support holds (`holds K G`) has a place per instance, the instance's
//! rectangle, and so has each concept of the group, within that instance by the knowledge
//! (a rule between two concepts of the group holds instance by instance; any other rule holds
//! between every place of each side); on a support that does not hold it, neither the group
//! nor its concepts have a place. Keeping the instances apart is the caller's.

use crate::backtrack::{Backtrack, Level};
use crate::model::{ConceptId, ObjectId, Program, RectBounds};
use crate::temporal::allen::{Range, Relation, NEG_INF};
use crate::temporal::post;
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::{Cause, Inconsistent, TimePoint};

/// The four corner coordinates of a rectangle as points of the two axis networks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RectVars {
    /// Lower-left x, in the x network.
    pub x1: TimePoint,
    /// Upper-right x, in the x network.
    pub x2: TimePoint,
    /// Lower-left y, in the y network.
    pub y1: TimePoint,
    /// Upper-right y, in the y network.
    pub y2: TimePoint,
}

/// One of the two axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
}

/// Propagated bounds of the four corners: `[x1, x2, y1, y2]`, each `(lo, hi)`.
pub type CornerBounds = [(i64, i64); 4];

/// A side on which to keep rectangle `a` apart from rectangle `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// `a.x2 <= b.x1`.
    Left,
    /// `b.x2 <= a.x1`.
    Right,
    /// `a.y2 <= b.y1`.
    Below,
    /// `b.y2 <= a.y1`.
    Above,
}

impl Side {
    /// All four, in the order resolvers try them.
    pub const ALL: [Side; 4] = [Side::Left, Side::Right, Side::Below, Side::Above];

    /// The same separation seen from the other rectangle: `a` left of `b` is `b` right of `a`.
    pub fn mirror(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
            Side::Below => Side::Above,
            Side::Above => Side::Below,
        }
    }
}

/// Both axis networks saved and restored together.
impl Backtrack for Layout {
    fn save_state(&mut self) -> Level {
        let level = self.x.save_state();
        let y = self.y.save_state();
        debug_assert_eq!(level, y, "the axes are saved together");
        level
    }

    fn num_saved(&self) -> usize {
        self.x.num_saved()
    }

    fn restore(&mut self, level: Level) {
        self.x.restore(level);
        self.y.restore(level);
    }
}

/// The spatial network of one bounded support.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The support.
    pub support: ObjectId,
    x: SparseStn,
    y: SparseStn,
    /// The places of each concept, indexed by concept id: none, one, or one per instance of
    /// the group the concept's places lie in.
    place_of: Vec<Vec<RectVars>>,
    /// The concepts with a place, in creation order (the support's first).
    places: Vec<ConceptId>,
    /// The groups with two instances or more on this support: their places must be kept
    /// apart ([`Layout::groups`]).
    groups: Vec<ConceptId>,
}

impl Layout {
    /// The layout of `support` with the knowledge of `program`; places for the support's
    /// concept, every concept of the knowledge, and `extra` concepts (those of the objects on
    /// the support). Fails only when the knowledge itself is inconsistent on this support.
    pub fn new(
        program: &Program,
        support: ObjectId,
        extra: &[ConceptId],
    ) -> Result<Layout, Inconsistent> {
        let mut l = Layout::bare(program, support)?;
        // A group has one place per instance the support holds (none elsewhere), and so has
        // each concept of it, within that instance by the knowledge.
        let concepts = program.knowledge.iter().flat_map(|r| [r.a, r.b]);
        for c in concepts.chain(extra.iter().copied()) {
            let count = program.places_on(c, support);
            if count > 1 && program.group_of(c) == Some(c) && !l.groups.contains(&c) {
                l.groups.push(c);
            }
            l.ensure_places(program, c, count)?;
        }
        for rule in &program.knowledge {
            let (a, b) = (l.places_of(rule.a).to_vec(), l.places_of(rule.b).to_vec());
            // Within one group, instance by instance; otherwise between every place of each.
            let paired = a.len() > 1
                && a.len() == b.len()
                && program.group_of(rule.a).is_some()
                && program.group_of(rule.a) == program.group_of(rule.b);
            for (i, &pa) in a.iter().enumerate() {
                for (j, &pb) in b.iter().enumerate() {
                    if !paired || i == j {
                        l.relate(pa, &rule.rx, &rule.ry, pb)?;
                    }
                }
            }
        }
        Ok(l)
    }

    /// The layout of `support` with no knowledge: the support's own place only (its size and
    /// `at`), for a support that only transit placements may use. Fails when the support's
    /// size and `at` cannot hold together.
    pub fn bare(program: &Program, support: ObjectId) -> Result<Layout, Inconsistent> {
        let cap = 2 * (program.concepts.len() + 8) + 1;
        let mut l = Layout {
            support,
            x: SparseStn::with_capacity(program.space, cap),
            y: SparseStn::with_capacity(program.space, cap),
            place_of: vec![Vec::new(); program.concepts.len()],
            places: Vec::new(),
            groups: Vec::new(),
        };
        let own = program.objects[support.ix()].concept;
        l.ensure_places(program, own, 1)?;
        if let (Some(r), Some(at)) = (l.place(own), &program.objects[support.ix()].at) {
            l.pin(r, at)?;
        }
        Ok(l)
    }

    /// Gives concept `c` `count` places (each of its `size`) if it has none yet.
    fn ensure_places(
        &mut self,
        program: &Program,
        c: ConceptId,
        count: u32,
    ) -> Result<(), Inconsistent> {
        if count == 0 || !self.place_of[c.ix()].is_empty() {
            return Ok(());
        }
        for _ in 0..count {
            let r = self.add_rect();
            if let Some((w, h)) = program.concepts[c.ix()].size {
                self.x.constrain(r.x1, r.x2, w)?;
                self.y.constrain(r.y1, r.y2, h)?;
            }
            self.place_of[c.ix()].push(r);
        }
        self.places.push(c);
        Ok(())
    }

    /// The place of concept `c` (the first instance's, for a group's concept), if the layout
    /// has one.
    pub fn place(&self, c: ConceptId) -> Option<RectVars> {
        self.places_of(c).first().copied()
    }

    /// The groups with two instances or more here, whose places (the instances' rectangles)
    /// must not intersect: the layout does not keep them apart by itself.
    pub fn groups(&self) -> &[ConceptId] {
        &self.groups
    }

    /// Every place of concept `c`: one per instance for a group's concept (instance `k` is
    /// index `k - 1`), one for any other, none where it has no place.
    pub fn places_of(&self, c: ConceptId) -> &[RectVars] {
        self.place_of.get(c.ix()).map_or(&[], Vec::as_slice)
    }

    /// The concepts with a place, the support's first.
    pub fn places(&self) -> &[ConceptId] {
        &self.places
    }

    /// A new free rectangle inside `[0, space]²` (for an observation).
    pub fn add_rect(&mut self) -> RectVars {
        let x1 = self.x.add_point();
        let x2 = self.x.add_point();
        let y1 = self.y.add_point();
        let y2 = self.y.add_point();
        // A fresh pair of points cannot be inconsistent with `x2 - x1 >= 0`.
        let _ = self.x.constrain(x1, x2, Range::at_least(0));
        let _ = self.y.constrain(y1, y2, Range::at_least(0));
        RectVars { x1, x2, y1, y2 }
    }

    /// A new rectangle inside the support's own, of `size` (width, height) when given: a
    /// placement that takes no place of the layout and that no knowledge binds (a transit
    /// placement).
    pub fn add_inside(&mut self, size: Option<(Range, Range)>) -> Result<RectVars, Inconsistent> {
        let r = self.add_rect();
        let ge0 = Range::at_least(0);
        if let Some(s) = self.places.first().and_then(|&c| self.place(c)) {
            self.x.constrain(s.x1, r.x1, ge0)?;
            self.x.constrain(r.x2, s.x2, ge0)?;
            self.y.constrain(s.y1, r.y1, ge0)?;
            self.y.constrain(r.y2, s.y2, ge0)?;
        }
        if let Some((w, h)) = size {
            self.x.constrain(r.x1, r.x2, w)?;
            self.y.constrain(r.y1, r.y2, h)?;
        }
        Ok(r)
    }

    /// Posts `at`: absolute bounds on the four corners.
    pub fn pin(&mut self, r: RectVars, at: &RectBounds) -> Result<(), Inconsistent> {
        self.x.bound(r.x1, at[0])?;
        self.x.bound(r.x2, at[1])?;
        self.y.bound(r.y1, at[2])?;
        self.y.bound(r.y2, at[3])
    }

    /// Posts `a <rx, ry> b`.
    pub fn relate(
        &mut self,
        a: RectVars,
        rx: &Relation,
        ry: &Relation,
        b: RectVars,
    ) -> Result<(), Inconsistent> {
        post(&mut self.x, rx, (a.x1, a.x2), (b.x1, b.x2))?;
        post(&mut self.y, ry, (a.y1, a.y2), (b.y1, b.y2))
    }

    /// Posts `a = b` on both axes.
    pub fn equal(&mut self, a: RectVars, b: RectVars) -> Result<(), Inconsistent> {
        let z = Range::exact(0);
        self.x.constrain(a.x1, b.x1, z)?;
        self.x.constrain(a.x2, b.x2, z)?;
        self.y.constrain(a.y1, b.y1, z)?;
        self.y.constrain(a.y2, b.y2, z)
    }

    /// Keeps `a` on `side` of `b` (touching allowed).
    pub fn separate(&mut self, a: RectVars, side: Side, b: RectVars) -> Result<(), Inconsistent> {
        let ge0 = Range::at_least(0);
        match side {
            Side::Left => self.x.constrain(a.x2, b.x1, ge0),
            Side::Right => self.x.constrain(b.x2, a.x1, ge0),
            Side::Below => self.y.constrain(a.y2, b.y1, ge0),
            Side::Above => self.y.constrain(b.y2, a.y1, ge0),
        }
    }

    /// Keeps `a` off `side` of `b`: the negation of [`Layout::separate`] (`a` reaches past
    /// `b`'s near edge on that side by at least 1).
    pub fn exclude(&mut self, a: RectVars, side: Side, b: RectVars) -> Result<(), Inconsistent> {
        let past = Range::new(NEG_INF, -1);
        match side {
            Side::Left => self.x.constrain(a.x2, b.x1, past),
            Side::Right => self.x.constrain(b.x2, a.x1, past),
            Side::Below => self.y.constrain(a.y2, b.y1, past),
            Side::Above => self.y.constrain(b.y2, a.y1, past),
        }
    }

    /// How much room keeping `a` on `side` of `b` leaves: the largest gap it allows
    /// (negative: impossible).
    pub fn separation_slack(&self, a: RectVars, side: Side, b: RectVars) -> i64 {
        match side {
            Side::Left => self.x.distance(a.x2, b.x1),
            Side::Right => self.x.distance(b.x2, a.x1),
            Side::Below => self.y.distance(a.y2, b.y1),
            Side::Above => self.y.distance(b.y2, a.y1),
        }
    }

    /// Posts what follows as caused by `c`, on both axes.
    pub fn set_cause(&mut self, c: Cause) {
        self.x.set_cause(c);
        self.y.set_cause(c);
    }

    /// Why `a` cannot be kept on `side` of `b` (when [`Layout::separation_slack`] is
    /// negative): calls `f` with the causes of the constraints on the path that forbids it.
    /// `false` if none is found.
    pub fn explain_side(
        &self,
        a: RectVars,
        side: Side,
        b: RectVars,
        f: &mut dyn FnMut(Cause),
    ) -> bool {
        // (Forbidden: the two sides are at least 1 apart the wrong way, d ≤ -1.)
        match side {
            Side::Left => self.x.explain_at_most(a.x2, b.x1, -1, f),
            Side::Right => self.x.explain_at_most(b.x2, a.x1, -1, f),
            Side::Below => self.y.explain_at_most(a.y2, b.y1, -1, f),
            Side::Above => self.y.explain_at_most(b.y2, a.y1, -1, f),
        }
    }

    /// Can `a` be kept on `side` of `b`? (As `separation_slack(..) >= 0`, but decided by the
    /// bounds alone whenever they suffice.)
    pub fn side_possible(&self, a: RectVars, side: Side, b: RectVars) -> bool {
        match side {
            Side::Left => !self.x.distance_at_most(a.x2, b.x1, -1),
            Side::Right => !self.x.distance_at_most(b.x2, a.x1, -1),
            Side::Below => !self.y.distance_at_most(a.y2, b.y1, -1),
            Side::Above => !self.y.distance_at_most(b.y2, a.y1, -1),
        }
    }

    /// A side on which `a` lies of `b` in every solution of the layout as it stands, if any
    /// (`None`: they may still intersect).
    pub fn side_kept(&self, a: RectVars, b: RectVars) -> Option<Side> {
        let apart = [
            (Side::Left, self.x.distance_at_most(b.x1, a.x2, 0)),
            (Side::Right, self.x.distance_at_most(a.x1, b.x2, 0)),
            (Side::Below, self.y.distance_at_most(b.y1, a.y2, 0)),
            (Side::Above, self.y.distance_at_most(a.y1, b.y2, 0)),
        ];
        apart.iter().find(|(_, kept)| *kept).map(|(side, _)| *side)
    }

    /// Can `a` and `b` intersect (overlap on both axes; touching is not intersecting)?
    pub fn may_intersect(&self, a: RectVars, b: RectVars) -> bool {
        self.side_kept(a, b).is_none()
    }

    /// The propagated bounds of a rectangle's corners.
    pub fn bounds(&self, r: RectVars) -> CornerBounds {
        [
            self.x.bounds(r.x1),
            self.x.bounds(r.x2),
            self.y.bounds(r.y1),
            self.y.bounds(r.y2),
        ]
    }

    /// The network of one axis.
    pub fn axis(&self, axis: Axis) -> &SparseStn {
        match axis {
            Axis::X => &self.x,
            Axis::Y => &self.y,
        }
    }

    /// The network of one axis, to post on.
    pub fn axis_mut(&mut self, axis: Axis) -> &mut SparseStn {
        match axis {
            Axis::X => &mut self.x,
            Axis::Y => &mut self.y,
        }
    }

    /// Rigidity (`language.md`): the root mean square of `1 / (1 + ub − lb)` over the four corner
    /// coordinates of every place, the support's own included. 1 is rigid, near 0 flexible.
    pub fn rigidity(&self) -> f64 {
        let mut sum = 0.0;
        let mut count = 0usize;
        for r in self.places.iter().flat_map(|&c| self.places_of(c)) {
            for (lo, hi) in self.bounds(*r) {
                let v = 1.0 / (1.0 + (hi - lo) as f64);
                sum += v * v;
                count += 1;
            }
        }
        if count == 0 {
            0.0
        } else {
            (sum / count as f64).sqrt()
        }
    }
}

/// Exact corner bounds of a rectangle given as four coordinates.
pub fn exact_rect(x1: i64, x2: i64, y1: i64, y2: i64) -> RectBounds {
    [
        Range::exact(x1),
        Range::exact(x2),
        Range::exact(y1),
        Range::exact(y2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::{read, Source};

    fn table_program(extra: &str) -> Program {
        let text = format!(
            "space 1000\nconcept table support\nconcept cup\nsize table [100,100] x [100,100]\n\
             object table1 : table at [0,100] x [0,100]\nobject cup1 : cup\n{extra}"
        );
        read(&[Source::new("t.spl", text)]).unwrap()
    }

    #[test]
    fn a_cup_during_a_100_by_100_table_gets_1_to_99_on_every_corner() {
        // The paper, Section II-C.
        let p = table_program("spatial cup <d, d> table\n");
        let layout = Layout::new(&p, p.object("table1").unwrap(), &[]).unwrap();
        let cup = layout
            .place(p.objects[p.object("cup1").unwrap().ix()].concept)
            .unwrap();
        assert_eq!(layout.bounds(cup), [(1, 99); 4]);
    }

    #[test]
    fn separation_and_intersection_read_the_axis_networks() {
        let p = table_program("");
        let mut layout = Layout::new(&p, p.object("table1").unwrap(), &[]).unwrap();
        let a = layout.add_rect();
        let b = layout.add_rect();
        layout
            .pin(
                a,
                &[
                    Range::exact(10),
                    Range::exact(20),
                    Range::exact(10),
                    Range::exact(20),
                ],
            )
            .unwrap();
        layout
            .pin(
                b,
                &[
                    Range::new(15, 30),
                    Range::new(25, 40),
                    Range::exact(10),
                    Range::exact(20),
                ],
            )
            .unwrap();
        assert!(layout.may_intersect(a, b));
        assert_eq!(
            layout.separation_slack(a, Side::Left, b),
            10,
            "b.x1 may be 30: 10 past a.x2"
        );
        assert!(
            layout.separation_slack(a, Side::Below, b) < 0,
            "same rows: cannot be below"
        );
        let cp = layout.save_state();
        layout.separate(a, Side::Left, b).unwrap();
        assert!(!layout.may_intersect(a, b));
        layout.restore(cp);
        assert!(layout.may_intersect(a, b));
        assert!(layout.separate(a, Side::Below, b).is_err());
    }

    #[test]
    fn rigidity_is_one_for_exact_places_and_falls_with_room() {
        let p = table_program("");
        let cup_concept = p.objects[p.object("cup1").unwrap().ix()].concept;
        let mut layout = Layout::new(&p, p.object("table1").unwrap(), &[cup_concept]).unwrap();
        let cup = layout.place(cup_concept).unwrap();
        let loose = layout.rigidity();
        layout
            .pin(
                cup,
                &[
                    Range::exact(1),
                    Range::exact(2),
                    Range::exact(1),
                    Range::exact(2),
                ],
            )
            .unwrap();
        assert!((layout.rigidity() - 1.0).abs() < 1e-12);
        assert!(loose < 0.75, "the table is exact, the cup free: {loose}");
    }
}
