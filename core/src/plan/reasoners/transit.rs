//! Transit placements (`language.md`, Extension 2: a table as a buffer).
//!
//! A precondition `on(x, s)` with `s` a bounded support is, in the paper's model, settled only
//! by unification: with what was seen there, or with a placement the layout accounts for. A
//! planner that may also *bring* it (an action puts `x` down on `s` to pick it up again) makes
//! a transit placement: a fresh rectangle inside `s`, of `x`'s size, that no place and no
//! knowledge binds; spatial feasibility keeps it apart from whatever is on `s` meanwhile, like
//! any other spatial fluent.
//!
//! A plan is judged by the objects it re-places first, then by how many transit placements it
//! makes ([`crate::plan::plan`] searches with a limit on them: [`Planner::transit`]).

use crate::model::ObjectId;
use crate::plan::net::network::{NodeId, NodeKind, Origin, SpatialFluent, SupportId};
use crate::plan::planner::Planner;
use crate::temporal::stn::Inconsistent;

/// No limit on the transit placements of a plan but the regression's own (no action that
/// brought one repeats on its chain).
pub const UNLIMITED: u32 = u32::MAX;

/// The bounded support (its index among the network's supports) and the object of `goal`,
/// when `goal` is a precondition `on(x, s)` with `s` bounded: a goal that a transit
/// placement may settle.
/// `None` for a precondition whenever the planner allows no more transit placements.
pub fn target(p: &Planner, goal: NodeId) -> Option<(SupportId, ObjectId)> {
    let node = &p.net.nodes[goal];
    match node.origin {
        Origin::Transit => {}
        Origin::Precondition if p.net.transits() < p.transit => {}
        _ => return None,
    }
    let NodeKind::Fluent(atom) = &node.kind else {
        return None;
    };
    let (object, support) = p.program.spatial_args(atom)?;
    if !p.program.is_bounded_support(support) {
        return None;
    }
    let k = p.net.supports.position(|s| s.support == support)?;
    Some((k, object))
}

/// Whether `goal` is a precondition `on(x, s)` with `s` bounded that only the limit on transit
/// placements keeps from being one ([`target`] says no: none allowed, or as many as allowed
/// made already). Such a goal is settled by unification alone.
pub fn denied(p: &Planner, goal: NodeId) -> bool {
    let node = &p.net.nodes[goal];
    let NodeKind::Fluent(atom) = &node.kind else {
        return false;
    };
    node.origin == Origin::Precondition
        && p.program
            .spatial_args(atom)
            .is_some_and(|(_, s)| p.program.is_bounded_support(s))
        && target(p, goal).is_none()
}

/// Makes `goal`, which an action now brings, a transit placement: a rectangle of its
/// object's size inside the support, registered for spatial feasibility. Does nothing for a
/// goal that is not a [`target`].
pub fn place(p: &mut Planner, goal: NodeId) -> Result<(), Inconsistent> {
    let Some((k, object)) = target(p, goal) else {
        return Ok(());
    };
    let size = p.program.concept_of(object).size;
    let rect = p.net.supports[k].layout.add_inside(size)?;
    p.net.add_spatial(
        k,
        SpatialFluent {
            node: goal,
            object,
            rect,
        },
    );
    p.net.set_origin(goal, Origin::Transit);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::fixtures::program;
    use crate::plan::{search, Outcome};

    /// The side-table example: two blocks in each other's places, no room to spare on their
    /// table, an empty side table.
    fn side_table() -> crate::model::Program {
        program(&[(
            "side-table.spl",
            include_str!("../../../../examples/domains/side-table.spl"),
        )])
    }

    #[test]
    fn the_swap_needs_a_transit_placement_and_gets_one_on_the_side_table() {
        let program = side_table();
        let mut without = Planner::new(&program).unwrap();
        assert!(without.net.supports.iter().all(|s| s.fluents.len() == 2));
        let report = search::run(&mut without);
        assert!(
            matches!(report.outcome, Outcome::Infeasible { .. }),
            "no plan in the paper's model: {:?}",
            report.outcome
        );
        assert!(
            without.transit_denied.get(),
            "for want of transit placements"
        );
        let mut with = Planner::build(&program, Default::default(), UNLIMITED).unwrap();
        assert_eq!(
            with.net.supports.len(),
            2,
            "the empty side table has a layout"
        );
        let report = search::run(&mut with);
        let Outcome::Plan(first) = report.outcome else {
            panic!("a plan with transit placements: {:?}", report.outcome)
        };
        // The first plan found with no limit waits twice (on the side table, then in a spot
        // of its own table); planning proper finds the one that waits once.
        let Outcome::Plan(plan) = crate::plan::plan(&program, &Default::default()).outcome else {
            panic!("a plan")
        };
        assert_eq!(plan.replaced(), first.replaced());
        assert!(plan.transits() <= first.transits());
        let transit: Vec<_> = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Transit)
            .collect();
        assert_eq!(transit.len(), 1, "{transit:?}");
        assert_eq!(transit[0].args[1], "table2");
        let put = plan
            .actions
            .iter()
            .find(|a| a.name == "place" && a.args[1] == "table2")
            .and_then(|a| a.puts.clone())
            .expect("the place on the side table says where");
        assert_eq!(Some(put.rect), transit[0].placement);
        // Inside the side table (at [60,80] x [0,20]), of the block's size.
        let [x1, x2, y1, y2] = put.rect;
        assert!(
            60 <= x1 && x2 <= 80 && 0 <= y1 && y2 <= 20,
            "{:?}",
            put.rect
        );
        assert_eq!((x2 - x1, y2 - y1), (20, 20));
    }

    #[test]
    fn a_failure_that_no_transit_placement_can_mend_is_not_searched_again() {
        // A box to lift in one of two ways, each with the arm, which a holding keeps busy to
        // the horizon; a table and a way to put things on it, which no goal asks for.
        let text = "horizon 1000\nresource arm = 1\n\
            operator lift(?x)\n duration [5, 5]\n uses arm 1\n achieves l: lifted(?x)\n this meets l\nend\n\
            operator heave(?x)\n duration [5, 5]\n uses arm 1\n achieves l: lifted(?x)\n this meets l\nend\n\
            operator put(?x, ?s)\n duration [5, 5]\n uses arm 1\n achieves o: on(?x, ?s)\n this meets o\nend\n\
            concept box\nconcept table support\nobject box1 : box\nobject table1 : table at [0,50] x [0,50]\n\
            fluent busy: holding(box1) [[0,0],[1000,1000]] uses arm 1\ngoal up: lifted(box1)\n";
        let program = program(&[("busy.spl", text)]);
        let mut p = Planner::new(&program).unwrap();
        let report = search::run(&mut p);
        assert!(matches!(report.outcome, Outcome::Infeasible { .. }));
        assert!(!p.transit_denied.get(), "no goal was denied anything");
        let whole = crate::plan::plan(&program, &Default::default());
        assert!(matches!(whole.outcome, Outcome::Infeasible { .. }));
        assert!(report.stats.nodes > 0);
        assert_eq!(whole.stats.nodes, report.stats.nodes, "searched once");
    }

    #[test]
    fn no_goal_is_a_transit_target_unless_the_planner_allows_them() {
        // Experiment 1's plan picks the fork and the knife from the table: preconditions
        // `on(_, table1)`, settled by unification with what was seen.
        let program = crate::plan::fixtures::exp1();
        let mut p = Planner::new(&program).unwrap();
        assert!(matches!(search::run(&mut p).outcome, Outcome::Plan(_)));
        let count = |p: &Planner| {
            p.net
                .nodes
                .keys()
                .filter(|&n| target(p, n).is_some())
                .count()
        };
        assert_eq!(count(&p), 0);
        p.transit = UNLIMITED;
        assert!(count(&p) >= 2, "the picks of the fork and the knife");
    }

    /// A 5 × 1 table: a unit block `o0` seen at 4 that may end anywhere, a unit block `o1` seen
    /// at 2 that must end at 0, a block `o2` two wide seen at 0 that must end at 3. Every plan
    /// has `o2` wait twice on the table (`tests/transit_brute.rs`, its saved case).
    fn five_by_one() -> crate::model::Program {
        let side = include_str!("../../../../examples/domains/side-table.spl");
        let operators: String = side
            .split_inclusive('\n')
            .skip_while(|l| !l.starts_with("operator"))
            .take_while(|l| !l.starts_with("object"))
            .collect();
        let mut text = format!(
            "horizon 100000\nspace 100\nresource arm = 1\nresource located(?obj) = 1\n\
             concept table support\n{operators}object table1 : table at [0,5] x [0,1]\n"
        );
        for (i, w, window, seen) in [(0, 1, "[0,4]", 4), (1, 1, "[0,0]", 2), (2, 2, "[3,3]", 0)] {
            text += &format!(
                "concept c{i}\nsize c{i} [{w},{w}] x [1,1]\n\
                 spatial c{i} <d{window}[0,inf), d[0,0][0,inf)> table\nobject o{i} : c{i}\n\
                 fluent s{i}: on(o{i}, table1) [[0,0],[1,inf)] at [{seen},{}] x [0,1] uses located(o{i}) 1\n",
                seen + w
            );
        }
        program(&[("five.spl", &text)])
    }

    #[test]
    fn under_a_finite_limit_an_object_waits_twice_on_the_same_support() {
        let program = five_by_one();
        let mut three = Planner::build(&program, Default::default(), 3).unwrap();
        let Outcome::Plan(plan) = search::run(&mut three).outcome else {
            panic!("a plan within three transit placements")
        };
        assert_eq!((plan.replaced(), plan.transits()), (3, 3));
        let o2 = plan
            .fluents
            .iter()
            .filter(|f| f.origin == Origin::Transit && f.args[0] == "o2")
            .count();
        assert_eq!(o2, 2, "o2 waits twice on table1");
        // With any number, a transit-bringing action never repeats on a chain: no plan.
        let mut any = Planner::build(&program, Default::default(), UNLIMITED).unwrap();
        let report = search::run(&mut any);
        assert!(matches!(report.outcome, Outcome::Infeasible { .. }));
        // Planning proper deepens to three.
        let Outcome::Plan(planned) = crate::plan::plan(&program, &Default::default()).outcome
        else {
            panic!("a plan")
        };
        assert_eq!(planned.transits(), 3);
    }
}
