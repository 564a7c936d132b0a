//! Planning time: the paper's five experiments, a larger tidy-up, and the scaling family
//! (N objects each one place off, a one-armed robot and its tray) for N = 2 to 64.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use spatula_core::model::Program;
use spatula_core::plan::{plan, Options, Outcome};

#[path = "../../examples/support/experiments.rs"]
mod experiments;
#[path = "../../examples/support/scaling_family.rs"]
mod scaling_family;

use experiments::{cases, program};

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
        let p = program(&[&scaling_family::problem(n, 1)]);
        assert_plans(&p);
        group.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
            b.iter(|| black_box(plan(p, &Options::default())))
        });
    }
    group.finish();
}

criterion_group!(benches, experiments, scaling);
criterion_main!(benches);
