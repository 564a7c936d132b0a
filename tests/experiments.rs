//! The paper's five experiments (Section V) through `spatula plan --json` and `spatula check
//! --json`: every plan is accepted by the independent validator, and has the shape the paper
//! reports. Orders are read from the plan's `schedule`; no coordinates are hard-coded.

use std::path::PathBuf;

use serde_json::Value;

use crate::util::{self, placement, Act};

/// Plans experiment `n`, asserts exit 0 and that the certificate accepts the plan (with `--moved`
/// when given), and returns the JSON and its actions.
fn planned(n: u32, moved: &str) -> (Value, Vec<Act>) {
    let files = util::experiment(n);
    let (run, plan) = util::plan_json(&files);
    assert_eq!(
        run.code, 0,
        "experiment {n}: expected a plan (exit 0)\n{}{}",
        run.stdout, run.stderr
    );
    assert_eq!(plan["status"], "plan", "experiment {n}: {plan}");
    let test = format!("exp{n}");
    util::assert_valid(&test, &run.stdout, &files, &[]);
    util::assert_valid(&test, &run.stdout, &files, &["--moved", moved]);
    let acts = util::actions(&plan);
    (plan, acts)
}

fn names(acts: &[&Act]) -> Vec<String> {
    acts.iter().map(|a| a.text()).collect()
}

/// Every action mentioning `obj`.
fn touching<'a>(acts: &'a [Act], name: &str, obj: &str) -> Vec<&'a Act> {
    acts.iter()
        .filter(|a| a.name == name && a.args.first().is_some_and(|x| x == obj))
        .collect()
}

/// The exact placement of an observed fluent (`on(obj, _)`, origin `observed`).
fn observation(plan: &Value, obj: &str) -> Value {
    let f = plan["fluents"]
        .as_array()
        .expect("fluents")
        .iter()
        .find(|f| f["origin"] == "observed" && f["predicate"] == "on" && f["args"][0] == obj)
        .unwrap_or_else(|| panic!("no observation of {obj} among the fluents"));
    for k in ["x1", "x2", "y1", "y2"] {
        assert_eq!(
            f["rect"][k][0], f["rect"][k][1],
            "an observation is an exact rectangle: {f}"
        );
    }
    f["placement"].clone()
}

fn coords(p: &Value) -> [i64; 4] {
    ["x1", "x2", "y1", "y2"].map(|k| {
        p[k].as_i64()
            .unwrap_or_else(|| panic!("coordinate {k} missing in {p}"))
    })
}

#[test]
fn exp1_cup_waits_on_the_tray_while_fork_and_knife_are_re_placed() {
    let (plan, acts) = planned(1, "fork1,knife1");
    assert_eq!(placement(&plan, "fork1")["moved"], true);
    assert_eq!(placement(&plan, "knife1")["moved"], true);
    let to_tray = util::one(&acts, "place", &["cup1", "tray1"]);
    let from_tray = util::one(&acts, "pick", &["cup1", "tray1"]);
    let to_table = util::one(&acts, "place", &["cup1", "table1"]);
    let mut picks = touching(&acts, "pick", "fork1");
    picks.extend(touching(&acts, "pick", "knife1"));
    assert!(
        !touching(&acts, "pick", "fork1").is_empty()
            && !touching(&acts, "pick", "knife1").is_empty(),
        "fork1 and knife1 are both picked: {:?}",
        names(&picks)
    );
    for p in &picks {
        assert!(
            to_tray.start < p.start,
            "the cup goes on the tray ({}) before {} ({})",
            to_tray.start,
            p.text(),
            p.start
        );
        assert!(
            p.end <= to_table.start,
            "the cup goes on the table ({}) after {} ends ({})",
            to_table.start,
            p.text(),
            p.end
        );
    }
    assert!(
        from_tray.end <= to_table.start,
        "place(cup1, table1) at {} follows pick(cup1, tray1) ending at {}",
        to_table.start,
        from_tray.end
    );
}

#[test]
fn exp2_cup_first_then_the_utensils_swap_through_the_tray() {
    let (plan, acts) = planned(2, "fork1,knife1");
    let cup = util::one(&acts, "place", &["cup1", "table1"]);
    for a in acts.iter().filter(|a| a.id != cup.id) {
        assert!(
            cup.start < a.start,
            "place(cup1, table1) at {} comes first, but {} starts at {}",
            cup.start,
            a.text(),
            a.start
        );
    }
    assert!(
        util::find(&acts, "place", &["cup1", "tray1"]).is_empty(),
        "the cup never goes to the tray"
    );
    assert_eq!(placement(&plan, "fork1")["moved"], true);
    assert_eq!(placement(&plan, "knife1")["moved"], true);
    let via_tray: Vec<&str> = ["fork1", "knife1"]
        .into_iter()
        .filter(|&x| {
            let put = util::find(&acts, "place", &[x, "tray1"]);
            let took = util::find(&acts, "pick", &[x, "tray1"]);
            !put.is_empty() && put.iter().any(|p| took.iter().any(|t| p.end <= t.start))
        })
        .collect();
    assert_eq!(
        via_tray.len(),
        1,
        "exactly one utensil waits on the tray (placed there, then picked): {via_tray:?} in {:?}",
        acts.iter().map(Act::text).collect::<Vec<_>>()
    );
    let other = if via_tray[0] == "fork1" {
        "knife1"
    } else {
        "fork1"
    };
    assert!(
        util::find(&acts, "place", &[other, "tray1"]).is_empty(),
        "{other} goes straight to its new place"
    );
}

#[test]
fn exp3_only_the_knife_moves_between_fork_and_cup() {
    let (plan, acts) = planned(3, "knife1");
    let fork = placement(&plan, "fork1");
    assert_eq!(fork["moved"], false, "fork1 stays: {fork}");
    assert_eq!(
        coords(fork),
        coords(&observation(&plan, "fork1")),
        "fork1 ends where it was seen"
    );
    assert_eq!(placement(&plan, "knife1")["moved"], true);
    assert_eq!(
        util::moved_among(&plan, &["fork1", "knife1"]),
        ["knife1"],
        "only the knife is re-placed"
    );
    assert!(
        touching(&acts, "pick", "fork1").is_empty(),
        "fork1 is never picked"
    );
    let [fx1, fx2, ..] = coords(fork);
    let [kx1, kx2, ..] = coords(placement(&plan, "knife1"));
    let [cx1, ..] = coords(placement(&plan, "cup1"));
    assert!(fx1 < fx2 && kx1 < kx2);
    assert!(
        fx2 <= kx1 && kx2 <= cx1,
        "knife between fork and cup on x: fork.x2 {fx2} <= knife.x1 {kx1}, knife.x2 {kx2} <= cup.x1 {cx1}"
    );
}

#[test]
fn exp4_pr2_carries_the_cup_and_re_places_the_fork_without_a_tray() {
    let (plan, acts) = planned(4, "fork1");
    let chain = [
        util::one(&acts, "sense", &["table1"]),
        util::one(&acts, "pick", &["cup1", "table1"]),
        util::one(&acts, "move", &["table1", "table2"]),
        util::one(&acts, "sense", &["table2"]),
    ];
    for w in chain.windows(2) {
        assert!(
            w[0].end <= w[1].start,
            "{} [{}, {}] comes before {} [{}, {}]",
            w[0].text(),
            w[0].start,
            w[0].end,
            w[1].text(),
            w[1].start,
            w[1].end
        );
    }
    let sensed = chain[3];
    for last in [
        util::one(&acts, "place", &["cup1", "table2"]),
        util::one(&acts, "place", &["fork1", "table2"]),
    ] {
        assert!(
            sensed.end <= last.start,
            "{} at {} comes after sense(table2) ends at {}",
            last.text(),
            last.start,
            sensed.end
        );
    }
    for a in &acts {
        assert!(
            a.args.iter().all(|x| !x.contains("tray")),
            "no tray in the PR2 plan: {}",
            a.text()
        );
    }
    assert_eq!(
        util::moved_among(&plan, &["fork1", "knife1"]),
        ["fork1"],
        "only the fork is re-placed"
    );
    let fork = placement(&plan, "fork1");
    assert_eq!(fork["support"], "table2");
    assert_eq!(placement(&plan, "knife1")["moved"], false);
    assert_eq!(
        coords(placement(&plan, "knife1")),
        coords(&observation(&plan, "knife1"))
    );
}

#[test]
fn exp5_flexibility_picks_the_knife_over_the_fork() {
    let (plan, acts) = planned(5, "knife1");
    assert_eq!(placement(&plan, "knife1")["moved"], true);
    assert_eq!(placement(&plan, "fork1")["moved"], false);
    assert_eq!(
        coords(placement(&plan, "fork1")),
        coords(&observation(&plan, "fork1"))
    );
    assert!(
        touching(&acts, "pick", "fork1").is_empty(),
        "fork1 is never picked"
    );
    assert_eq!(touching(&acts, "pick", "knife1").len(), 1);
}

#[test]
fn every_experiment_plans_well_under_a_second_and_reports_its_effort() {
    for n in 1..=5 {
        let files = util::experiment(n);
        let t = std::time::Instant::now();
        let (run, plan) = util::plan_json(&files);
        let wall = t.elapsed();
        assert_eq!(run.code, 0, "experiment {n}");
        let stats = &plan["stats"];
        assert!(
            stats["search_nodes"].as_u64().is_some_and(|x| x > 0),
            "experiment {n}: stats.search_nodes present and positive: {stats}"
        );
        assert!(
            stats["backtracks"].as_u64().is_some(),
            "experiment {n}: {stats}"
        );
        let micros = stats["micros"]
            .as_u64()
            .unwrap_or_else(|| panic!("experiment {n}: no stats.micros: {stats}"));
        assert!(micros < 500_000, "experiment {n} took {micros} µs to plan");
        // The whole process (start-up, parsing, printing) too, with room for a loaded machine.
        assert!(
            wall.as_secs_f64() < 5.0,
            "experiment {n}: the run took {wall:?}"
        );
    }
}

#[test]
fn same_files_give_byte_identical_plans() {
    for n in 1..=5 {
        let files = util::experiment(n);
        let a = util::spatula_on("plan", &files, &["--json"]);
        let b = util::spatula_on("plan", &files, &["--json"]);
        assert_eq!(a.code, 0);
        assert!(
            a.stdout.contains("\"micros\":"),
            "experiment {n}: no micros to ignore in {}",
            a.stdout
        );
        assert_eq!(
            util::without_micros(&a.stdout),
            util::without_micros(&b.stdout),
            "experiment {n}: two runs differ"
        );
    }
}

/// `check --json` on experiment `n`: asserts exit 1 (the layout is broken), and returns the
/// layout entry of `support`.
fn checked(n: u32, support: &str) -> Value {
    let files: Vec<PathBuf> = util::experiment(n);
    let (run, report) = util::check_json(&files);
    assert_eq!(report["consistent"], false, "experiment {n}: {report}");
    assert_eq!(
        run.code, 1,
        "experiment {n}: `check` exits 1 when inconsistent"
    );
    let layouts = report["layouts"].as_array().expect("layouts");
    for l in layouts {
        for k in ["support", "consistent", "replace", "repairs"] {
            assert!(l.get(k).is_some(), "layout entry without `{k}`: {l}");
        }
    }
    let l = layouts
        .iter()
        .find(|l| l["support"] == support)
        .unwrap_or_else(|| panic!("experiment {n}: no layout for {support}: {report}"))
        .clone();
    assert_eq!(l["consistent"], false, "experiment {n}: {l}");
    l
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_str().expect("string").to_string())
        .collect()
}

#[test]
fn check_exp1_replaces_fork_and_knife() {
    let l = checked(1, "table1");
    assert_eq!(strings(&l["replace"]), ["fork1", "knife1"]);
    assert_eq!(strings(&l["repairs"][0]["objects"]), ["fork1", "knife1"]);
}

#[test]
fn check_exp2_replaces_both_utensils() {
    let l = checked(2, "table1");
    let mut r = strings(&l["replace"]);
    r.sort();
    assert_eq!(r, ["fork1", "knife1"]);
}

#[test]
fn check_exp3_replaces_the_knife() {
    let l = checked(3, "table1");
    assert_eq!(strings(&l["replace"]), ["knife1"]);
}

#[test]
fn check_exp4_replaces_the_fork_on_table2_only() {
    let l = checked(4, "table2");
    assert_eq!(strings(&l["replace"]), ["fork1"]);
    let (_, report) = util::check_json(&util::experiment(4));
    let t1 = report["layouts"]
        .as_array()
        .expect("layouts")
        .iter()
        .find(|l| l["support"] == "table1")
        .expect("table1 layout")
        .clone();
    assert_eq!(
        t1["consistent"], true,
        "the cup alone on table1 adheres: {t1}"
    );
    assert_eq!(strings(&t1["replace"]), Vec::<String>::new());
}

#[test]
fn check_exp5_prefers_the_knife_and_offers_the_fork() {
    let l = checked(5, "table2");
    assert_eq!(strings(&l["replace"]), ["knife1"]);
    let repairs = l["repairs"].as_array().expect("repairs");
    assert_eq!(strings(&repairs[0]["objects"]), ["knife1"]);
    // Moving either one alone would do (the paper): the fork is the second, more rigid, repair.
    let fork = repairs
        .iter()
        .find(|r| strings(&r["objects"]) == ["fork1"])
        .unwrap_or_else(|| panic!("re-placing the fork alone is a repair too: {l}"));
    let rig = |r: &Value| r["rigidity"].as_f64().expect("rigidity");
    assert!(
        rig(&repairs[0]) < rig(fork),
        "the knife's repair is the more flexible: {l}"
    );
}

#[test]
fn plan_json_has_the_shape_of_the_spec() {
    let origins = [
        "initial",
        "observed",
        "goal",
        "precondition",
        "effect",
        "replacement",
    ];
    for n in 1..=5 {
        let (_, plan) = util::plan_json(&util::experiment(n));
        let acts = plan["actions"].as_array().expect("actions");
        let fluents = plan["fluents"].as_array().expect("fluents");
        let sched = plan["schedule"].as_object().expect("schedule");
        assert_eq!(
            sched.len(),
            acts.len() + fluents.len(),
            "experiment {n}: one schedule entry per action and fluent"
        );
        // Sorted by earliest start, then name and arguments.
        let key = |a: &Value| {
            (
                a["start"][0].as_i64().expect("start"),
                a["name"].as_str().expect("name").to_string(),
                strings(&a["args"]),
            )
        };
        for w in acts.windows(2) {
            assert!(
                key(&w[0]) <= key(&w[1]),
                "experiment {n}: actions out of order: {} then {}",
                w[0],
                w[1]
            );
        }
        for x in acts.iter().chain(fluents) {
            let id = x["id"].as_str().expect("id");
            let at = &sched[id];
            let (s, e) = (at["start"].as_i64(), at["end"].as_i64());
            let (Some(s), Some(e)) = (s, e) else {
                panic!("experiment {n}: bad schedule for {id}: {at}")
            };
            let within = |b: &Value, t: i64| {
                b[0].as_i64().is_some_and(|lo| lo <= t) && b[1].as_i64().is_some_and(|hi| t <= hi)
            };
            assert!(
                s <= e && within(&x["start"], s) && within(&x["end"], e),
                "experiment {n}: {id} scheduled at [{s}, {e}] outside its bounds: {x}"
            );
        }
        for f in fluents {
            let origin = f["origin"].as_str().expect("origin");
            assert!(origins.contains(&origin), "experiment {n}: origin {origin}");
            if f["predicate"] == "on" && f.get("placement").is_some() {
                let p = &f["placement"];
                for k in ["x1", "x2", "y1", "y2"] {
                    let v = p[k].as_i64().expect("coordinate");
                    assert!(
                        f["rect"][k][0].as_i64().is_some_and(|lo| lo <= v)
                            && f["rect"][k][1].as_i64().is_some_and(|hi| v <= hi),
                        "experiment {n}: placement outside its rect: {f}"
                    );
                }
            }
        }
        // Every object re-placed on the support it was seen on has a `replacement` fluent.
        for p in plan["placements"].as_array().expect("placements") {
            let obj = p["object"].as_str().expect("object");
            let observed = fluents.iter().any(|f| {
                f["origin"] == "observed" && f["args"][0] == obj && f["args"][1] == p["support"]
            });
            if p["moved"] == true && observed {
                assert!(
                    fluents
                        .iter()
                        .any(|f| f["origin"] == "replacement" && f["args"][0] == obj),
                    "experiment {n}: {obj} is re-placed through a replacement goal"
                );
            }
        }
    }
}
