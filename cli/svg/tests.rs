//! Tests of the whole picture: well formed, names everything, marks moves, deterministic.

use super::render;
use spatula_core::lang::{read, Source};
use spatula_core::model::Program;
use spatula_core::plan::Plan;
use spatula_core::plan::{plan, Options, Outcome};

fn planned(files: &[(&str, &str)]) -> (Program, Plan) {
    let sources: Vec<Source> = files.iter().map(|(n, t)| Source::new(*n, *t)).collect();
    let program = read(&sources).expect("the example reads");
    let report = plan(&program, &Options::default());
    let Outcome::Plan(p) = report.outcome else {
        panic!("the example has a plan");
    };
    (program, p)
}

fn exp1() -> (Program, Plan) {
    planned(&[
        ("g5.spl", include_str!("../../examples/domains/g5.spl")),
        (
            "layout-right.spl",
            include_str!("../../examples/domains/layout-right.spl"),
        ),
        ("exp1.spl", include_str!("../../examples/domains/exp1.spl")),
    ])
}

fn exp4() -> (Program, Plan) {
    planned(&[
        ("pr2.spl", include_str!("../../examples/domains/pr2.spl")),
        ("exp4.spl", include_str!("../../examples/domains/exp4.spl")),
    ])
}

fn well_formed(svg: &str) {
    assert!(svg.starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    let opened = svg.matches("<g>").count() + svg.matches("<g ").count();
    assert_eq!(opened, svg.matches("</g>").count());
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    assert_eq!(
        svg.matches("<title>").count(),
        svg.matches("</title>").count()
    );
}

#[test]
fn exp1_is_well_formed_and_names_everything() {
    let (program, p) = exp1();
    let svg = render(&program, &p);
    well_formed(&svg);
    for o in &program.objects {
        assert!(svg.contains(&o.name), "{} is missing", o.name);
    }
    for a in &p.actions {
        let label = format!("{}({})", a.name, a.args.join(", "));
        assert!(svg.contains(&label), "{label} is missing");
    }
}

#[test]
fn exp1_marks_moved_objects() {
    let (program, p) = exp1();
    let svg = render(&program, &p);
    assert!(p.placements.iter().any(|pl| pl.moved));
    for pl in &p.placements {
        let marker = format!(r#"class="object moved" data-object="{}""#, pl.object);
        assert_eq!(svg.contains(&marker), pl.moved, "{}", pl.object);
    }
    // Fork and knife move on the same table: a ghost and an arrow each.
    for o in ["fork1", "knife1"] {
        assert!(svg.contains(&format!(r#"class="ghost" data-object="{o}""#)));
    }
    assert_eq!(svg.matches(r#"class="move-arrow""#).count(), 2);
    // The cup's goal region is shaded.
    assert!(svg.contains(r#"class="region" data-object="cup1""#));
}

#[test]
fn exp4_draws_both_tables_and_the_base() {
    let (program, p) = exp4();
    let svg = render(&program, &p);
    well_formed(&svg);
    assert!(svg.contains(r#"data-support="table1""#));
    assert!(svg.contains(r#"data-support="table2""#));
    assert!(svg.contains("cup1 → table2"));
    assert!(svg.contains(r#"data-row="base""#));
    assert!(svg.contains(r#"data-row="arm (×2)""#));
    assert!(svg.contains("sense(table1)"));
}

#[test]
fn rendering_is_deterministic() {
    let (program, p) = exp4();
    assert_eq!(render(&program, &p), render(&program, &p));
}
