//! Planning time: the paper's five experiments, a larger tidy-up, and the scaling family
//! (N objects each one place off, a one-armed robot and its tray) for N = 2 to 64.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use spatula_core::lang::{read, Source};
use spatula_core::model::Program;
use spatula_core::plan::{plan, Options, Outcome};

#[path = "../../examples/support/scaling_family.rs"]
mod scaling_family;

const G5: &str = include_str!("../../examples/domains/g5.spl");
const PR2: &str = include_str!("../../examples/domains/pr2.spl");
const RIGHT: &str = include_str!("../../examples/domains/layout-right.spl");
const LEFT: &str = include_str!("../../examples/domains/layout-left.spl");

fn program(texts: &[&str]) -> Program {
    let sources: Vec<Source> = texts
        .iter()
        .enumerate()
        .map(|(i, t)| Source::new(format!("f{i}.spl"), *t))
        .collect();
    read(&sources).expect("the bench inputs parse")
}

/// The experiments and the tidy-up, by name.
pub fn cases() -> Vec<(&'static str, Program)> {
    vec![
        (
            "exp1",
            program(&[G5, RIGHT, include_str!("../../examples/domains/exp1.spl")]),
        ),
        (
            "exp2",
            program(&[G5, RIGHT, include_str!("../../examples/domains/exp2.spl")]),
        ),
        (
            "exp3",
            program(&[G5, LEFT, include_str!("../../examples/domains/exp3.spl")]),
        ),
        (
            "exp4",
            program(&[PR2, include_str!("../../examples/domains/exp4.spl")]),
        ),
        (
            "exp5",
            program(&[PR2, include_str!("../../examples/domains/exp5.spl")]),
        ),
        (
            "tidy7",
            program(&[G5, RIGHT, include_str!("../../examples/domains/tidy.spl")]),
        ),
    ]
}

fn assert_plans(p: &Program) {
    assert!(
        matches!(plan(p, &Options::default()).outcome, Outcome::Plan(_)),
        "the bench problem must plan"
    );
}

fn experiments(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan");
    for (name, p) in cases() {
        assert_plans(&p);
        group.bench_function(name, |b| {
            b.iter(|| black_box(plan(&p, &Options::default())))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan/scaling");
    group.sample_size(10);
    for n in [2usize, 4, 8, 16, 32, 64] {
        let p = program(&[&scaling_family::problem(n)]);
        assert_plans(&p);
        group.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| black_box(plan(p, &Options::default())))
        });
    }
    group.finish();
}

criterion_group!(benches, experiments, scaling);
criterion_main!(benches);
