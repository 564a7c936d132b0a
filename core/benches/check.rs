//! `spatula check` on the experiment tables: parse-free, the layout check and repairs only.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use spatula_core::check::check;
use spatula_core::lang::{read, Source};

const G5: &str = include_str!("../../examples/domains/g5.spl");
const PR2: &str = include_str!("../../examples/domains/pr2.spl");
const RIGHT: &str = include_str!("../../examples/domains/layout-right.spl");
const LEFT: &str = include_str!("../../examples/domains/layout-left.spl");

fn layout_check(c: &mut Criterion) {
    let cases: [(&str, Vec<&str>); 6] = [
        (
            "exp1",
            vec![G5, RIGHT, include_str!("../../examples/domains/exp1.spl")],
        ),
        (
            "exp2",
            vec![G5, RIGHT, include_str!("../../examples/domains/exp2.spl")],
        ),
        (
            "exp3",
            vec![G5, LEFT, include_str!("../../examples/domains/exp3.spl")],
        ),
        (
            "exp4",
            vec![PR2, include_str!("../../examples/domains/exp4.spl")],
        ),
        (
            "exp5",
            vec![PR2, include_str!("../../examples/domains/exp5.spl")],
        ),
        (
            "tidy7",
            vec![G5, RIGHT, include_str!("../../examples/domains/tidy.spl")],
        ),
    ];
    let mut group = c.benchmark_group("check");
    for (name, texts) in cases {
        let sources: Vec<Source> = texts.iter().map(|t| Source::new("f.spl", *t)).collect();
        let program = read(&sources).expect("the bench inputs parse");
        group.bench_function(name, |b| b.iter(|| black_box(check(&program))));
    }
    group.finish();
}

criterion_group!(benches, layout_check);
criterion_main!(benches);
