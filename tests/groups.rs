//! Groups (Extension 1 of the language: several place settings per support): every rule the
//! reader enforces is an error at the offending token, for `check` and `plan` alike; tables for
//! one, two and four are planned, each object in an instance of its own concept's group, and
//! certified; the certificate catches instances that intersect, are missing or hold two of a
//! concept.

use crate::bad_input::bad;
use crate::util;

/// A table for two, as in the language's specification.
const TABLE_FOR_TWO: &str = "\
horizon 1000
space 1000
concept table support
concept setting group
concept cup
concept fork
size setting [40,48] x [28,34]
spatial setting <d[2,inf)[2,inf), d[2,inf)[2,inf)> table
spatial cup <d[12,inf)[12,inf), d[3,inf)[3,inf)> setting
spatial fork <b[10,15], di> cup
object table1 : table at [0,100] x [0,40] holds 2 setting
";

/// `TABLE_FOR_TWO` and `more`, with the 1-based line and column of `needle` in line `line` of
/// the whole text.
fn with(more: &str, line: u32, needle: &str) -> (String, u32, u32) {
    let text = format!("{TABLE_FOR_TWO}{more}");
    let col = text
        .lines()
        .nth(line as usize - 1)
        .and_then(|l| l.find(needle))
        .map_or(0, |c| c as u32 + 1);
    assert!(col > 0, "`{needle}` is on line {line} of:\n{text}");
    (text, line, col)
}

#[test]
fn one_setting_is_laid_out_and_planned_and_its_plan_certified() {
    let files = [util::domain("one-setting")];
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // The knife is seen left of the fork, the knowledge wants it right: one of them moves, and
    // the cup (held) is set.
    let moved = util::moved_among(&plan, &["cup1", "fork1", "knife1"]);
    assert!(moved.contains(&"cup1".to_string()), "{moved:?}");
    assert_eq!(moved.len(), 2, "{moved:?}");
    for object in ["cup1", "fork1", "knife1"] {
        let p = util::placement(&plan, object);
        assert_eq!(
            (&p["group"], &p["instance"]),
            (&"setting".into(), &1.into()),
            "{p}"
        );
    }
    // The setting is on the table, 2 from its edges, and holds its three places.
    let instances = plan["instances"].as_array().expect("instances");
    assert_eq!(instances.len(), 1, "{plan}");
    let i = &instances[0];
    let at = |v: &serde_json::Value, k: &str| v[k].as_i64().unwrap_or(i64::MIN);
    assert!(
        at(i, "x1") >= 2 && at(i, "x2") <= 98 && at(i, "y1") >= 2 && at(i, "y2") <= 38,
        "{i}"
    );
    for object in ["cup1", "fork1", "knife1"] {
        let p = util::placement(&plan, object);
        let inside = at(p, "x1") >= at(i, "x1")
            && at(p, "x2") <= at(i, "x2")
            && at(p, "y1") >= at(i, "y1")
            && at(p, "y2") <= at(i, "y2");
        assert!(inside, "{object} {p} lies within the setting {i}");
    }
}

#[test]
fn a_goal_on_a_support_that_holds_no_instance_has_no_place() {
    let text = std::fs::read_to_string(util::domain("one-setting"))
        .expect("the example")
        .replace("goal cup: on(cup1, table1)", "goal cup: on(cup1, side1)")
        + "object side1 : table at [0,100] x [0,40]\n";
    let file = util::write_spl("group_no_place", "no-place.spl", &text);
    let run = util::spatula_on("plan", &[file], &[]);
    assert_eq!(run.code, 1, "infeasible: {}{}", run.stdout, run.stderr);
    assert!(
        run.stdout
            .contains("`cup1` (a `cup`, of group `setting`) has no place on `side1`"),
        "{}",
        run.stdout
    );
}

/// [`bad`] on `TABLE_FOR_TWO` and `more`, the error at `needle` in line `line`.
fn bad_with(test: &str, more: &str, line: u32, needle: &str, phrases: &[&str]) {
    let (text, line, col) = with(more, line, needle);
    bad(test, &text, line, col, phrases);
}

#[test]
fn a_group_has_no_objects() {
    bad_with(
        "group_object",
        "object s1 : setting\n",
        12,
        "setting",
        &["groups have no objects"],
    );
}

#[test]
fn a_group_has_no_other_flag() {
    let text = TABLE_FOR_TWO.replace("concept setting group", "concept setting group fixed");
    bad("group_flag", &text, 4, 23, &["neither a support nor"]);
}

#[test]
fn a_concept_belongs_to_one_group_at_most() {
    let more = "concept bin group\nspatial cup <d, d> bin\n";
    bad_with(
        "group_two",
        more,
        13,
        "bin",
        &["two groups", "`setting`", "`bin`"],
    );
}

#[test]
fn a_group_belongs_to_no_group() {
    let more = "concept bin group\nspatial bin <d, d> setting\n";
    bad_with(
        "group_in_group",
        more,
        13,
        "setting",
        &["between two groups"],
    );
}

#[test]
fn holds_needs_a_bounded_support() {
    let more = "concept tray support unbounded\nobject tray1 : tray holds 1 setting\n";
    bad_with(
        "holds_unbounded",
        more,
        13,
        "1 setting",
        &["bounded support", "unbounded"],
    );
    bad_with(
        "holds_not_support",
        "object cup1 : cup holds 1 setting\n",
        12,
        "1 setting",
        &["not a support"],
    );
}

#[test]
fn holds_needs_at_least_one_instance_and_a_group() {
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds 0 setting");
    bad("holds_zero", &text, 11, 49, &["1 to 64 instances"]);
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds 2 cup");
    bad("holds_cup", &text, 11, 51, &["`cup` is not a group"]);
    let text = TABLE_FOR_TWO.replace("holds 2 setting", "holds two setting");
    bad("holds_two", &text, 11, 49, &["number of instances"]);
}

#[test]
fn a_grouped_object_is_seen_only_where_its_group_is_held() {
    let more = "object side1 : table at [0,50] x [0,50]\nobject cup1 : cup\n\
                fluent c: on(cup1, side1) [[0,0],[1,inf)] at [1,6] x [1,6]\n";
    bad_with(
        "group_seen_elsewhere",
        more,
        14,
        "fluent",
        &["holds no `setting`", "holds K setting"],
    );
}

#[test]
fn check_reports_the_instance_and_the_picture_draws_it() {
    let files = [util::domain("one-setting")];
    let (run, check) = util::check_json(&files);
    assert_eq!(
        run.code, 1,
        "the knife breaks the knowledge: {}",
        run.stderr
    );
    let layout = &check["layouts"][0];
    assert_eq!(layout["support"], "table1", "{check}");
    let instance = &layout["instances"][0];
    assert_eq!(
        (&instance["group"], &instance["instance"]),
        (&"setting".into(), &1.into()),
        "{layout}"
    );
    // As the best repair leaves it: within the table, 2 from its edges, around the fork.
    let lo = |k: &str| instance["rect"][k][0].as_i64().unwrap_or(i64::MIN);
    let hi = |k: &str| instance["rect"][k][1].as_i64().unwrap_or(i64::MAX);
    assert!(
        lo("x1") >= 2 && hi("x2") <= 98 && hi("x1") <= 38,
        "{instance}"
    );
    let svg = util::dir("group_svg").join("plan.svg");
    let svg_arg = svg.to_string_lossy().into_owned();
    let run = util::spatula_on("plan", &files, &["--svg", &svg_arg]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&svg).expect("the picture");
    assert_eq!(
        text.matches(r#"class="instance""#).count(),
        1,
        "one dashed frame"
    );
    assert!(text.contains("setting #1"), "its title names the instance");
}

/// The placements of `plan` on `table1`: `(object, instance)`.
fn instances_of(plan: &serde_json::Value) -> Vec<(String, u64)> {
    let mut out: Vec<(String, u64)> = plan["placements"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|p| p["support"] == "table1")
        .map(|p| {
            let object = p["object"].as_str().unwrap_or_default().to_string();
            (object, p["instance"].as_u64().unwrap_or(0))
        })
        .collect();
    out.sort();
    out
}

#[test]
fn a_table_for_two_with_one_setting_wrong_re_places_one_utensil_of_it() {
    let files = [util::domain("two-settings")];
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // The second setting's knife (or fork) moves, and the second cup is set; the first
    // setting is kept as it is.
    let moved = util::moved_among(
        &plan,
        &["cup1", "fork1", "knife1", "cup2", "fork2", "knife2"],
    );
    assert_eq!(moved.len(), 2, "{moved:?}");
    assert!(moved.contains(&"cup2".to_string()), "{moved:?}");
    assert!(
        moved.iter().any(|m| m == "fork2" || m == "knife2"),
        "{moved:?}"
    );
    // Each setting holds one of each, the first the first three objects.
    let inst = instances_of(&plan);
    let of = |o: &str| inst.iter().find(|(x, _)| x == o).map(|x| x.1);
    for (a, b) in [
        ("cup1", "fork1"),
        ("fork1", "knife1"),
        ("cup2", "fork2"),
        ("fork2", "knife2"),
    ] {
        assert_eq!(of(a), of(b), "{a} and {b} share a setting: {inst:?}");
    }
    assert_ne!(of("cup1"), of("cup2"), "{inst:?}");
    assert_eq!(
        plan["instances"].as_array().map(Vec::len),
        Some(2),
        "{plan}"
    );
}

#[test]
fn a_table_for_four_with_every_setting_disturbed_plans_and_is_certified() {
    let files = [util::domain("four-settings")];
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // One utensil per setting: four moves, and four distinct instances, one cup in each.
    let objects: Vec<String> = (1..=4)
        .flat_map(|i| [format!("cup{i}"), format!("fork{i}"), format!("knife{i}")])
        .collect();
    let names: Vec<&str> = objects.iter().map(String::as_str).collect();
    assert_eq!(util::moved_among(&plan, &names).len(), 4, "{plan}");
    let inst = instances_of(&plan);
    let mut cups: Vec<u64> = inst
        .iter()
        .filter(|(o, _)| o.starts_with("cup"))
        .map(|x| x.1)
        .collect();
    cups.sort_unstable();
    assert_eq!(cups, [1, 2, 3, 4], "{inst:?}");
}

#[test]
fn a_third_cup_for_two_full_settings_has_no_plan() {
    let text = std::fs::read_to_string(util::domain("two-settings"))
        .expect("the example")
        .replace(
            "fluent f2: on(fork2, table1)  [[0,0],[1,inf)] at [70,74] x [10,26]",
            "fluent f2: on(fork2, table1)  [[0,0],[1,inf)] at [60,64] x [10,26]",
        )
        .replace(
            "fluent k2: on(knife2, table1) [[0,0],[1,inf)] at [60,64] x [10,26]",
            "fluent k2: on(knife2, table1) [[0,0],[1,inf)] at [70,74] x [10,26]",
        )
        + "object cup3 : cup\nfluent c3: on(cup3, tray1) [[0,0],[1,inf)] uses located(cup3) 1\n\
           goal g3: on(cup3, table1)\n";
    let file = util::write_spl("group_third_cup", "third.spl", &text);
    let run = util::spatula_on("plan", &[file], &["--json"]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.json()["status"], "infeasible", "{}", run.stdout);
}

#[test]
fn the_certificate_catches_instances_that_intersect_are_missing_or_hold_two_of_a_concept() {
    let files = [util::domain("two-settings")];
    let (run, plan) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // `spatula validate` alone: the second opinion need not know groups.
    let tampered = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut p = plan.clone();
        edit(&mut p);
        let file = util::write_spl("group_tampered", "plan.json", &p.to_string());
        let mut args: Vec<std::ffi::OsString> = vec!["validate".into(), file.into()];
        args.extend(files.iter().map(|f| f.clone().into_os_string()));
        let run = util::spatula(&args);
        (run.code == 0, format!("{}{}", run.stdout, run.stderr))
    };
    let (ok, out) = tampered(&|p| {
        let x1 = p["instances"][0]["x1"].as_i64().unwrap_or(0);
        p["instances"][1]["x1"] = (x1 + 1).into();
    });
    assert!(!ok && out.contains("intersect"), "{out}");
    let (ok, out) = tampered(&|p| {
        if let Some(list) = p["instances"].as_array_mut() {
            list.pop();
        }
    });
    assert!(
        !ok && out.contains("does not say where instance 2"),
        "{out}"
    );
    let (ok, out) = tampered(&|p| {
        for pl in p["placements"].as_array_mut().into_iter().flatten() {
            if pl["object"] == "knife2" {
                pl["instance"] = 1.into();
            }
        }
    });
    assert!(
        !ok && out.contains("knife1 and knife2 are of one concept"),
        "{out}"
    );
}

#[test]
fn settings_on_one_table_need_the_moves_of_the_same_settings_on_tables_of_their_own() {
    // `scaling K ARMS --settings [--separate]`: every knife left of its fork, so every setting
    // re-places one of them (here its knife, parked on the tray meanwhile), whether it is an
    // instance on a shared table or a table of its own; both plans are certified.
    use crate::scaling::scaling_family::settings;
    for (k, arms) in [(2, 1), (3, 2)] {
        let grouped = util::write_spl(
            "settings_family",
            &format!("g{k}.spl"),
            &settings(k, arms, false),
        );
        let separate = util::write_spl(
            "settings_family",
            &format!("s{k}.spl"),
            &settings(k, arms, true),
        );
        let (run, plan) = util::plan_json(&[grouped]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        let (run, apart) = util::plan_json(&[separate]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        let moves = |p: &serde_json::Value| {
            p["placements"]
                .as_array()
                .into_iter()
                .flatten()
                .filter(|x| x["moved"] == true)
                .count()
        };
        assert_eq!(moves(&plan), k, "{plan}");
        assert_eq!(moves(&plan), moves(&apart), "{plan}\n{apart}");
    }
}

#[test]
fn serve_plans_a_table_for_two_as_plan_does() {
    // The robot process takes a domain with groups (every name fits the messages), and from
    // the file's own sightings plans what `spatula plan` plans: the objects assigned to the
    // settings alike.
    use crate::ipc_util::{action_texts, fingerprint_of, Bus, Peer};
    let files = vec![util::domain("two-settings")];
    let (run, offline) = util::plan_json(&files);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let expected: Vec<String> = util::actions(&offline)
        .iter()
        .map(util::Act::text)
        .collect();
    let fp = fingerprint_of(&files);
    let mut bus = Bus::new("grsv");
    let mut peer = Peer::new(&bus, fp);
    let serve = bus.serve(&files, &[]);
    let p = peer.plan_after(0, std::time::Duration::from_secs(10));
    assert_eq!(action_texts(&p), expected, "serve plans what `plan` plans");
    bus.assert_alive(serve);
}

#[test]
fn five_settings_each_disturbed_its_own_way_are_each_mended() {
    // `scaling 5 ARMS --settings --mixed`: the knife of the first left of its fork, the second
    // cup in hand, the third fork on the tray, the fourth knife missing, the fifth cup on the
    // far side. The plan mends each and nothing else; it is certified.
    use crate::scaling::scaling_family::mixed_settings;
    for arms in [1, 2] {
        let file = util::write_spl(
            "settings_mixed",
            &format!("m{arms}.spl"),
            &mixed_settings(5, arms),
        );
        let (run, plan) = util::plan_json(&[file]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        let mut moved: Vec<&str> = plan["placements"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|x| x["moved"] == true)
            .filter_map(|x| x["object"].as_str())
            .collect();
        moved.sort_unstable();
        assert_eq!(moved, ["cup2", "cup5", "fork3", "knife1"], "{plan}");
    }
}
