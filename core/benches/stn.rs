//! The simple temporal network under search-like load: add constraints along a chain and
//! across it, propagate, and undo to a checkpoint.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use spatula_core::backtrack::Backtrack;
use spatula_core::temporal::allen::Range;
use spatula_core::temporal::stn::{Stn, TimePoint};

/// A network of `n` points: a chain of flexible gaps, as a plan's actions would be.
fn chain(n: usize) -> (Stn, Vec<TimePoint>) {
    let mut stn = Stn::with_capacity(100_000, n + 1);
    let pts: Vec<TimePoint> = (0..n).map(|_| stn.add_point()).collect();
    for w in pts.windows(2) {
        stn.constrain(w[0], w[1], Range::new(1, 50))
            .expect("a chain is consistent");
    }
    (stn, pts)
}

fn add_propagate_undo(c: &mut Criterion) {
    let mut group = c.benchmark_group("stn/add+propagate+undo");
    for n in [50usize, 200, 1000] {
        let (mut stn, pts) = chain(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            let mut k = 0usize;
            b.iter(|| {
                // Ten constraints as a search node would post them, then backtrack.
                let cp = stn.save_state();
                for step in 0..10 {
                    let i = (k * 7 + step * 13) % (n - 1);
                    let j = (i + 1 + (k + step) % 5).min(n - 1);
                    let _ = stn.constrain(pts[i], pts[j], Range::new(2, 200));
                }
                black_box(stn.lower(pts[n - 1]));
                stn.restore(cp);
                k += 1;
            });
        });
    }
    group.finish();
}

criterion_group!(benches, add_propagate_undo);
criterion_main!(benches);
