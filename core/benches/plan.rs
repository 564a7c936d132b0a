//! Planning time: the paper's five experiments, a larger tidy-up, the scaling family (N
//! objects each one place off, a robot with one or two arms and its tray) for N = 2 to 128, its
//! cost per search node, the crowded family (a packed row, half of which shifts sideways to
//! make room for one more object), the held family, random crowded tables, and a resource no
//! order fixes behind independent choices.

use std::time::{Duration, Instant};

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

/// Benches `plan` on each `(label, program text)` in group `name` (each checked to plan).
fn family(c: &mut Criterion, name: &str, cases: impl IntoIterator<Item = (String, String)>) {
    family_with(c, name, cases, assert_plans);
}

/// As [`family`], each case checked by `check` first (to plan, or to have no plan).
fn family_with(
    c: &mut Criterion,
    name: &str,
    cases: impl IntoIterator<Item = (String, String)>,
    check: impl Fn(&Program),
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for (label, text) in cases {
        let p = program(&[&text]);
        check(&p);
        group.bench_with_input(BenchmarkId::from_parameter(label), &p, |b, p| {
            b.iter(|| black_box(plan(p, &Options::default())))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    for arms in [1, 2] {
        let sizes = [2usize, 4, 8, 16, 32, 64, 128, 256];
        let cases = sizes.map(|n| (n.to_string(), scaling_family::problem(n, arms)));
        family(c, &format!("plan/scaling/{arms}-arm"), cases);
    }
}

/// Wall time divided by search nodes: how the cost of one node grows with the network.
fn per_node(c: &mut Criterion) {
    for arms in [1, 2] {
        let mut group = c.benchmark_group(format!("plan/per-node/{arms}-arm"));
        group.sample_size(10);
        for n in [8usize, 16, 32, 64] {
            let p = program(&[&scaling_family::problem(n, arms)]);
            assert_plans(&p);
            group.bench_with_input(BenchmarkId::from_parameter(n), &p, |b, p| {
                b.iter_custom(|iters| {
                    let mut per_node = Duration::ZERO;
                    for _ in 0..iters {
                        let started = Instant::now();
                        let report = black_box(plan(p, &Options::default()));
                        per_node += started.elapsed() / report.stats.nodes.max(1) as u32;
                    }
                    per_node
                })
            });
        }
        group.finish();
    }
}

fn crowded(c: &mut Criterion) {
    // With two arms the search thrashed from N = 16 on (52 707 nodes; N = 32 did not end in a
    // minute) until resource resolvers ordered whole jobs of the arm.
    for arms in [1, 2] {
        let cases =
            [4usize, 8, 16, 32, 64].map(|n| (n.to_string(), scaling_family::crowded(n, arms)));
        family(c, &format!("plan/crowded/{arms}-arm"), cases);
    }
}

fn held(c: &mut Criterion) {
    // The place of the object in hand is under an object that adheres: the fewest moves that
    // adherence asks for are never enough, and every set of them is refuted.
    for arms in [1, 2] {
        let cases = [6usize, 12, 24].map(|n| (n.to_string(), scaling_family::held(n, arms)));
        family(c, &format!("plan/held/{arms}-arm"), cases);
    }
}

fn settings(c: &mut Criterion) {
    // K place settings on one table that holds K instances of a group, every knife left of its
    // fork, against the same scene written out as K tables (no group). (Eight settings on
    // one table take seconds: the candidate repairs are not pruned; left out.)
    for arms in [1, 2] {
        for separate in [false, true] {
            let cases = [1usize, 2, 4]
                .map(|k| (k.to_string(), scaling_family::settings(k, arms, separate)));
            let name = if separate { "tables" } else { "groups" };
            family(c, &format!("plan/settings-{name}/{arms}-arm"), cases);
        }
        // Each setting disturbed its own way (`scaling K --settings --mixed`). (Twelve take
        // seconds: every repair of the fewest objects is tried, and their number grows as a
        // product over the settings; left out.)
        let cases = [4usize, 8].map(|k| (k.to_string(), scaling_family::mixed_settings(k, arms)));
        family(c, &format!("plan/settings-mixed/{arms}-arm"), cases);
    }
}

fn random_tables(c: &mut Criterion) {
    // Random crowded tables (`scaling N [ARMS] --random SEED`, 34 wide) on which chronological
    // search thrashed (thousands of nodes where a few dozen do, or no end in 20 s: 12-30; with
    // two arms 8-4 took 725 888 nodes and 8-11 did not end): the benchmark of learning from
    // failure. Only tables that plan (the bench checks it); 12-29 and 12-50 have no plan.
    // With two arms 12-41 and 12-57 did not end in 20 s until the search backjumped.
    for (arms, cases) in [
        (1u32, &[(10usize, 9u64), (12, 30), (12, 41), (12, 53)][..]),
        (2, &[(8, 4), (8, 11), (10, 11), (12, 41), (12, 57)][..]),
    ] {
        let cases = cases.iter().filter_map(|&(n, seed)| {
            scaling_family::random_table(seed, n, arms, 34, 10).map(|t| (format!("{n}-{seed}"), t))
        });
        let name = if arms == 1 {
            "plan/random-table".to_string()
        } else {
            format!("plan/random-table/{arms}-arm")
        };
        family(c, &name, cases);
    }
}

fn behind_choices(c: &mut Criterion) {
    // A resource no order fixes behind k independent choices (no plan): chronological search
    // takes about 5 * 2^k nodes (327 678 at k = 16), backjumping k + 3.
    let cases = [4usize, 8, 16, 32].map(|k| (k.to_string(), scaling_family::behind_choices(k)));
    family_with(c, "plan/behind-choices", cases, |p| {
        assert!(
            matches!(
                plan(p, &Options::default()).outcome,
                Outcome::Infeasible { .. }
            ),
            "the family has no plan"
        )
    });
}

criterion_group!(
    benches,
    behind_choices,
    experiments,
    scaling,
    per_node,
    crowded,
    held,
    settings,
    random_tables
);
criterion_main!(benches);
