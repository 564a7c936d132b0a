//! `spatula check` on the experiment tables: parse-free, the layout check and repairs only.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use spatula_core::budget::Budget;
use spatula_core::check::check;

#[path = "../../examples/support/experiments.rs"]
mod experiments;

fn layout_check(c: &mut Criterion) {
    let mut group = c.benchmark_group("check");
    for (name, program) in experiments::cases() {
        group.bench_function(name, |b| {
            b.iter(|| black_box(check(&program, &Budget::default())))
        });
    }
    group.finish();
}

criterion_group!(benches, layout_check);
criterion_main!(benches);
