//! The common constraint network of a search (Definition 2 of the paper): fluents and actions
//! as intervals of one temporal network, spatial fluents as rectangles of their support's
//! layout, resource users per resource instance.
//!
//! Every mutation goes through this module and leaves an event on the trail of the part it
//! changed ([`crate::backtrack`]); the network saves and restores all parts together, so a
//! search node's saved state is one [`Level`] and backtracking costs what the node changed.

use crate::backtrack::{Backtrack, Level, Trail};
use crate::id::IdVec;
use crate::model::{GroundAtom, ObjectId, Program, ResourceId};
use crate::plan::net::fluent_index::FluentIndex;
pub use crate::plan::net::ids::{InstanceId, NodeId, SupportId};
pub use crate::plan::net::node::{Instance, Node, NodeKind, Origin, SpatialFluent, SupportNet};
use crate::plan::net::pairs::PairSets;
use crate::plan::net::reason::{Levels, Reasons};
use crate::plan::net::view::NetView;
use crate::spatial::layout::{RectVars, Side};
use crate::temporal::allen::Range;
use crate::temporal::moves::{Apart, Tick};
use crate::temporal::sparse::SparseStn;
use crate::temporal::stn::{Cause, Inconsistent, TimePoint};

#[derive(Clone, Copy, Debug)]
enum Undo {
    NodeAdded,
    Supported(NodeId),
    Origin(NodeId, Origin),
    Alias(NodeId),
    UserAdded(InstanceId),
    InstanceAdded,
    SpatialAdded(SupportId),
    AdherenceDecided(SupportId),
    Implied,
    Hints(SupportId),
    Meets,
}

/// The [`NetView`] of a network, borrowing its fields one by one.
macro_rules! view_of {
    ($net:expr) => {
        NetView {
            stn: &$net.stn,
            nodes: &$net.nodes,
            instances: &$net.instances,
            supports: &$net.supports,
            meets: &$net.meets,
            reasons: &$net.reasons,
            jobs_changed: $net.jobs_changed,
        }
    };
}

/// The network.
#[derive(Clone, Debug)]
pub struct Network {
    /// Time.
    pub stn: SparseStn,
    /// Fluents and actions.
    pub nodes: IdVec<NodeId, Node>,
    /// Resource instances.
    pub instances: IdVec<InstanceId, Instance>,
    /// Bounded supports.
    pub supports: IdVec<SupportId, SupportNet>,
    /// Per bounded support: whether adherence to the spatial knowledge was decided on it.
    adherence_decided: IdVec<SupportId, bool>,
    /// Implied resolvers applied on the way to this state.
    implied: u32,
    /// How many nodes are transit placements ([`Origin::Transit`]).
    transits: u32,
    trail: Trail<Undo>,
    /// `(a, b, cause)`: node `a` ends exactly when node `b` starts, as an operator said
    /// (`meets`), and what posted it.
    meets: Vec<(NodeId, NodeId, Cause)>,
    /// The derived causes (sets of decision levels) of what was posted.
    reasons: Reasons,
    /// The tick of the last change to what jobs are made of (instances, users, `meets`,
    /// aliases), made or undone ([`Network::jobs_changed`]).
    jobs_changed: Tick,
    /// The pairs of resource users and of spatial fluents that may still conflict
    /// ([`crate::plan::net::pairs`]), brought up to date by [`Network::refresh`].
    pairs: PairSets,
    /// The fluent nodes by atom ([`Network::fluents_of`]).
    fluents: FluentIndex,
}

impl Network {
    /// An empty network for `program`, with the given supports.
    pub fn new(program: &Program, supports: Vec<SupportNet>) -> Network {
        let n_supports = supports.len();
        Network {
            // Room for the problem's fluents (two points each) and some actions.
            stn: SparseStn::witnessed(
                program.horizon,
                (1 + 4 * (program.fluents.len() + program.goals.len() + 8))
                    .min(crate::budget::MAX_POINTS),
            ),
            nodes: IdVec::new(),
            instances: IdVec::new(),
            supports: supports.into(),
            adherence_decided: IdVec::from_elem(false, n_supports),
            implied: 0,
            transits: 0,
            trail: Trail::default(),
            meets: Vec::new(),
            reasons: Reasons::default(),
            jobs_changed: Tick::NEVER,
            pairs: PairSets::default(),
            fluents: FluentIndex::default(),
        }
    }

    /// The parts of the network but its pair sets, borrowed together.
    pub fn view(&self) -> NetView<'_> {
        view_of!(self)
    }

    /// The horizon.
    pub fn horizon(&self) -> i64 {
        self.stn.horizon()
    }

    /// Takes back one change of the network's own trail.
    fn undo(&mut self, u: Undo) {
        match u {
            Undo::NodeAdded => {
                self.nodes.pop();
            }
            Undo::Supported(n) => self.nodes[n].supported = false,
            Undo::Origin(n, o) => {
                let now = std::mem::replace(&mut self.nodes[n].origin, o);
                self.count_transit(now, o);
            }
            Undo::Alias(n) => self.nodes[n].alias = None,
            Undo::UserAdded(i) => {
                let inst = &mut self.instances[i];
                inst.users.pop();
                inst.user_causes.pop();
                // (The restore moved the clock on: a stamp no refresh has seen.)
                inst.users_changed = self.jobs_changed;
            }
            Undo::InstanceAdded => {
                self.instances.pop();
            }
            Undo::SpatialAdded(k) => {
                self.supports[k].fluents.pop();
                self.supports[k].fluent_causes.pop();
            }
            Undo::AdherenceDecided(k) => self.adherence_decided[k] = false,
            Undo::Implied => self.implied -= 1,
            Undo::Hints(k) => self.supports[k].hints.clear(),
            Undo::Meets => {
                self.meets.pop();
            }
        }
    }

    /// Adds a node with a fresh interval (`end >= start`).
    pub fn add_node(
        &mut self,
        kind: NodeKind,
        label: String,
        origin: Origin,
        parent: Option<NodeId>,
        supported: bool,
    ) -> NodeId {
        let start = self.stn.add_point();
        let end = self.stn.add_point();
        // Two fresh points: `end − start >= 0` cannot fail.
        let _ = self.stn.constrain(start, end, Range::at_least(0));
        let id = self.nodes.next_key();
        if let NodeKind::Fluent(atom) = &kind {
            self.fluents.add(atom, id);
        }
        self.nodes.push(Node {
            kind,
            label,
            origin,
            start,
            end,
            parent,
            supported,
            alias: None,
            cause: self.stn.cause(),
            alias_cause: Cause::ROOT,
            supported_cause: Cause::ROOT,
        });
        self.trail.push(Undo::NodeAdded);
        id
    }

    /// The fluent nodes of `atom`, oldest first (aliases included: they keep their atom).
    pub fn fluents_of<'a>(&'a self, atom: &'a GroundAtom) -> impl Iterator<Item = NodeId> + 'a {
        self.fluents
            .candidates(atom)
            .iter()
            .copied()
            .filter(move |&i| matches!(&self.nodes[i].kind, NodeKind::Fluent(a) if a == atom))
    }

    /// Marks a goal or precondition as supported.
    pub fn set_supported(&mut self, n: NodeId) {
        if !self.nodes[n].supported {
            self.nodes[n].supported = true;
            self.nodes[n].supported_cause = self.stn.cause();
            self.trail.push(Undo::Supported(n));
        }
    }

    /// Changes what node `n` is said to come from (a precondition becomes a transit placement).
    pub fn set_origin(&mut self, n: NodeId, origin: Origin) {
        let old = std::mem::replace(&mut self.nodes[n].origin, origin);
        if old != origin {
            self.count_transit(old, origin);
            self.trail.push(Undo::Origin(n, old));
        }
    }

    /// Keeps the count of transit placements as a node's origin goes from `old` to `new`.
    fn count_transit(&mut self, old: Origin, new: Origin) {
        match (old == Origin::Transit, new == Origin::Transit) {
            (false, true) => self.transits += 1,
            (true, false) => self.transits -= 1,
            _ => {}
        }
    }

    /// How many transit placements the network holds.
    pub fn transits(&self) -> u32 {
        self.transits
    }

    /// Makes `n` an alias of `target` (unification): same interval, and `n` no longer counts.
    pub fn unify(&mut self, n: NodeId, target: NodeId) -> Result<(), Inconsistent> {
        let (a, b) = (&self.nodes[n], &self.nodes[target]);
        let (as_, ae, bs, be) = (a.start, a.end, b.start, b.end);
        self.stn.constrain(as_, bs, Range::exact(0))?;
        self.stn.constrain(ae, be, Range::exact(0))?;
        self.nodes[n].alias = Some(target);
        self.nodes[n].alias_cause = self.stn.cause();
        self.trail.push(Undo::Alias(n));
        self.jobs_changed = self.stn.advance_clock();
        self.set_supported(n);
        Ok(())
    }

    /// The instance of `resource(args)`, created on first use.
    pub fn instance(
        &mut self,
        program: &Program,
        resource: ResourceId,
        args: &[ObjectId],
    ) -> InstanceId {
        if let Some(i) = self
            .instances
            .position(|x| x.resource == resource && x.args == args)
        {
            return i;
        }
        let i = self.instances.push(Instance {
            resource,
            args: args.to_vec(),
            capacity: program.resources[resource.ix()].capacity,
            users: Vec::new(),
            user_causes: Vec::new(),
            users_changed: Tick::NEVER,
        });
        self.trail.push(Undo::InstanceAdded);
        self.jobs_changed = self.stn.advance_clock();
        self.instances[i].users_changed = self.jobs_changed;
        i
    }

    /// Records that `n` uses `amount` of instance `i`.
    pub fn add_user(&mut self, i: InstanceId, n: NodeId, amount: i64) {
        self.instances[i].users.push((n, amount));
        let cause = self.stn.cause();
        self.instances[i].user_causes.push(cause);
        self.trail.push(Undo::UserAdded(i));
        self.jobs_changed = self.stn.advance_clock();
        self.instances[i].users_changed = self.jobs_changed;
    }

    /// Registers a spatial fluent on bounded support `k`.
    pub fn add_spatial(&mut self, k: SupportId, f: SpatialFluent) {
        self.supports[k].fluents.push(f);
        let cause = self.stn.cause();
        self.supports[k].fluent_causes.push(cause);
        self.trail.push(Undo::SpatialAdded(k));
    }

    /// The pair sets, as the last [`Network::refresh`] left them.
    pub fn pairs(&self) -> &PairSets {
        &self.pairs
    }

    /// Brings every pair set up to date with the network as it is now.
    pub fn refresh(&mut self) {
        // (Field by field, so that the pair sets can be changed meanwhile.)
        let view = view_of!(self);
        self.pairs.refresh(view);
    }

    /// May the users `users` of instance `i` (all at once, pairwise) still conflict
    /// ([`PairSets::users_may_conflict`])?
    pub fn users_may_conflict(&self, i: InstanceId, users: &[NodeId]) -> bool {
        self.pairs.users_may_conflict(self.view(), i, users)
    }

    /// [`NetView::counts`] of this network.
    pub fn counts(&self, n: NodeId) -> bool {
        self.view().counts(n)
    }

    /// Sets the side hints of support `k` (which has none: a support's adherence is decided
    /// once on a branch).
    pub fn set_hints(&mut self, k: SupportId, sides: &[(RectVars, Side, RectVars)]) {
        if sides.is_empty() {
            return;
        }
        self.supports[k].hints.clear();
        self.supports[k].hints.extend_from_slice(sides);
        self.trail.push(Undo::Hints(k));
    }

    /// Records that node `a` ends exactly when node `b` starts (an operator's `meets`), for
    /// [`crate::plan::net::chains::Chains`].
    pub fn note_meets(&mut self, a: NodeId, b: NodeId) {
        self.meets.push((a, b, self.stn.cause()));
        self.trail.push(Undo::Meets);
        self.jobs_changed = self.stn.advance_clock();
    }

    /// The tick of the last change to what the resource jobs are made of: while it stays,
    /// so do the jobs ([`crate::memo`]).
    pub fn jobs_changed(&self) -> Tick {
        self.jobs_changed
    }

    /// Every `meets` recorded on the way to this state, with what posted it.
    pub fn meets(&self) -> &[(NodeId, NodeId, Cause)] {
        &self.meets
    }

    /// Counts one implied resolver applied (undone with the rest).
    pub fn note_implied(&mut self) {
        self.implied += 1;
        self.trail.push(Undo::Implied);
    }

    /// Whether adherence was decided on support `k` on the way to this state.
    pub fn adherence_decided(&self, k: SupportId) -> bool {
        self.adherence_decided[k]
    }

    /// How many implied resolvers were applied on the way to this state.
    pub fn implied(&self) -> u32 {
        self.implied
    }

    /// Notes that adherence was decided on support `k`.
    pub fn set_adherence_decided(&mut self, k: SupportId) {
        if !self.adherence_decided[k] {
            self.adherence_decided[k] = true;
            self.trail.push(Undo::AdherenceDecided(k));
        }
    }

    /// [`NetView::explain_node`] of this network.
    pub fn explain_node(&self, n: NodeId, out: &mut Levels) {
        self.view().explain_node(n, out)
    }

    /// [`NetView::explain_root`] of this network.
    pub fn explain_root(&self, n: NodeId, out: &mut Levels) {
        self.view().explain_root(n, out)
    }

    /// [`NetView::root`] of this network.
    pub fn root(&self, n: NodeId) -> NodeId {
        self.view().root(n)
    }

    /// [`NetView::may_overlap`] of this network.
    pub fn may_overlap(&self, a: NodeId, b: NodeId) -> bool {
        self.view().may_overlap(a, b)
    }

    /// [`NetView::overlap_shown`] of this network.
    pub fn overlap_shown(&self, a: NodeId, b: NodeId) -> Option<[Apart; 2]> {
        self.view().overlap_shown(a, b)
    }

    /// [`NetView::spans_overlap_shown`] of this network.
    pub fn spans_overlap_shown(
        &self,
        a: (TimePoint, TimePoint),
        b: (TimePoint, TimePoint),
    ) -> Option<[Apart; 2]> {
        self.view().spans_overlap_shown(a, b)
    }

    /// Can `a` and `b` be the same interval (same start, same end)?
    pub fn may_be_equal(&self, a: NodeId, b: NodeId) -> bool {
        let (a, b) = (&self.nodes[a], &self.nodes[b]);
        let nonneg = |x, y| !self.stn.distance_at_most(x, y, -1);
        nonneg(a.start, b.start)
            && nonneg(b.start, a.start)
            && nonneg(a.end, b.end)
            && nonneg(b.end, a.end)
    }

    /// Adds to `out` the levels why `a` and `b` cannot be the same interval (when
    /// [`Network::may_be_equal`] says so); `false` if they are not found.
    pub fn explain_not_equal(&self, a: NodeId, b: NodeId, out: &mut Levels) -> bool {
        let (a, b) = (&self.nodes[a], &self.nodes[b]);
        [
            (a.start, b.start),
            (b.start, a.start),
            (a.end, b.end),
            (b.end, a.end),
        ]
        .into_iter()
        .find(|&(x, y)| self.stn.distance_at_most(x, y, -1))
        .is_some_and(|(x, y)| self.explain_distance(x, y, out))
    }

    /// [`NetView::precedence_slack`] of this network.
    pub fn precedence_slack(&self, a: NodeId, b: NodeId) -> i64 {
        self.view().precedence_slack(a, b)
    }

    /// Posts `a` before `b`: a ends no later than b starts (intervals that meet do not overlap).
    pub fn precede(&mut self, a: NodeId, b: NodeId) -> Result<(), Inconsistent> {
        let (ae, bs) = (self.nodes[a].end, self.nodes[b].start);
        self.stn.constrain(ae, bs, Range::at_least(0))
    }

    /// Posts what follows as caused by `c` (nodes made and temporal edges posted).
    pub fn set_cause(&mut self, c: Cause) {
        self.stn.set_cause(c);
        for s in &mut self.supports {
            s.layout.set_cause(c);
        }
    }

    /// A cause standing for `levels` (undone with the rest on [`Backtrack::restore`]).
    pub fn derive(&mut self, levels: &Levels) -> Cause {
        self.reasons.derive(levels).0
    }

    /// [`NetView::add_cause`] of this network.
    pub fn add_cause(&self, c: Cause, out: &mut Levels) {
        self.view().add_cause(c, out)
    }

    /// Adds to `out` the levels why `t(y) − t(x) ≤ d(x, y)` (the causes on a shortest path);
    /// `false` if no path was found (the caller must then assume every level).
    pub fn explain_distance(&self, x: TimePoint, y: TimePoint, out: &mut Levels) -> bool {
        self.stn.explain(x, y, &mut |c| self.reasons.add_to(c, out))
    }

    /// Adds to `out` the levels why `a` cannot precede `b` (its [`Network::precedence_slack`]
    /// is negative); `false` if they are not found.
    pub fn explain_no_precedence(&self, a: NodeId, b: NodeId, out: &mut Levels) -> bool {
        let (a, b) = (&self.nodes[a], &self.nodes[b]);
        if self.stn.lower(a.end) >= self.horizon() {
            // a lasts to the horizon: d(a.end, origin) = -lower(a.end).
            return self.explain_distance(a.end, TimePoint::ORIGIN, out);
        }
        // (A negative room: d(a.end, b.start) ≤ -1.)
        self.stn
            .explain_at_most(a.end, b.start, -1, &mut |c| self.reasons.add_to(c, out))
    }

    /// Adds to `out` the levels why the refused constraint `e` could not hold: the path that
    /// closes a negative cycle with it (its own cause is the caller's to add).
    pub fn explain_refusal(&self, e: &Inconsistent, out: &mut Levels) -> bool {
        self.explain_distance(e.to, e.from, out)
    }

    /// Bounds of a node's start and end.
    pub fn interval_bounds(&self, n: NodeId) -> ((i64, i64), (i64, i64)) {
        let node = &self.nodes[n];
        (self.stn.bounds(node.start), self.stn.bounds(node.end))
    }
}

/// The network saves and restores every part together: the temporal network, each support's
/// layout, the fluent index, the reasons and its own trail (nodes, users, pairs, flags) all
/// save at once, so their levels stay equal and one [`Level`] stands for all of them.
impl Backtrack for Network {
    fn save_state(&mut self) -> Level {
        let level = self.trail.save_state();
        let stn = self.stn.save_state();
        debug_assert_eq!(stn, level, "the temporal network saved apart");
        for s in &mut self.supports {
            let l = s.layout.save_state();
            debug_assert_eq!(l, level, "a layout saved apart");
        }
        self.fluents.save_state();
        self.reasons.save_state();
        self.pairs.save_state();
        level
    }

    fn num_saved(&self) -> usize {
        self.trail.num_saved()
    }

    fn restore(&mut self, level: Level) {
        // What jobs are made of changes only with users, instances, aliases and `meets`.
        if self.trail.since(level).iter().any(|u| {
            matches!(
                u,
                Undo::UserAdded(_) | Undo::InstanceAdded | Undo::Alias(_) | Undo::Meets
            )
        }) {
            self.jobs_changed = self.stn.advance_clock();
        }
        self.stn.restore(level);
        for s in &mut self.supports {
            s.layout.restore(level);
        }
        self.fluents.restore(level);
        self.reasons.restore(level);
        self.pairs.restore(level);
        if let Some(to) = self.trail.drop_saves_from(level) {
            while let Some(u) = self.trail.pop_above(to) {
                self.undo(u);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::plan::fixtures::g5_right;
    use crate::plan::Planner;

    #[test]
    fn nothing_is_ordered_after_a_fluent_that_lasts_to_the_horizon() {
        let text = format!(
            "{}goal away: on(fork1, tray1)\n",
            include_str!("../../../../examples/domains/exp1.spl")
        );
        let program = g5_right(&text);
        let p = Planner::new(&program).unwrap();
        let node = |label: &str| p.net.nodes.position(|n| n.label == label).unwrap();
        let (cup, away, knife) = (node("cup"), node("away"), node("knife"));
        // Both goals hold until the horizon: either after the other would be an instant at
        // the horizon, so neither order is a way out; the knife's observation can still come
        // before either.
        assert!(p.net.precedence_slack(cup, away) < 0);
        assert!(p.net.precedence_slack(away, cup) < 0);
        assert!(p.net.precedence_slack(knife, cup) >= 0);
        // Without the rule the network itself would allow it (room 0).
        let (ce, as_) = (p.net.nodes[cup].end, p.net.nodes[away].start);
        assert_eq!(p.net.stn.room(ce, as_), Some(0));
    }
}
