//! The scaling family (`examples/support/scaling_family.rs`) through the binary: every object
//! re-placed, the tray used exactly once to break the cycle, and the checker's approval.

#[path = "../examples/support/scaling_family.rs"]
pub mod scaling_family;

use crate::util;

#[test]
fn every_object_moves_and_the_tray_breaks_the_cycle_once() {
    for n in [2usize, 3, 5] {
        let test = format!("scaling_{n}");
        let file = util::write_spl(&test, "family.spl", &scaling_family::problem(n, 1));
        let files = vec![file];
        let (run, plan) = util::plan_json(&files);
        assert_eq!(run.code, 0, "n = {n}: {}", run.stderr);
        let acts = util::actions(&plan);
        assert_eq!(
            acts.len(),
            2 * n + 2,
            "n = {n}: a pick and a place each, and one round trip via the tray"
        );
        let via_tray: Vec<&util::Act> = acts
            .iter()
            .filter(|a| a.name == "place" && a.args[1] == "tray1")
            .collect();
        assert_eq!(via_tray.len(), 1, "n = {n}: one object waits on the tray");
        let moved = plan["placements"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["moved"] == true)
            .count();
        assert_eq!(moved, n, "n = {n}: every object is re-placed");
        util::assert_valid(&test, &plan.to_string(), &files, &[]);
    }
}
