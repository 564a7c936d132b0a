//! Replanning inside the planner process: from a new observation (an object moved) to a new
//! plan message, through the session (world update, planning, message), no transport.

use std::time::Instant;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use spatula_core::model::Program;
use spatula_core::world::Seen;
use spatula_ipc::serve::session::{Input, Output, Session, SessionConfig, Sighting};
use spatula_ipc::Pose;

#[path = "../../examples/support/experiments.rs"]
mod experiments;

/// The observation of the support of the problem's last observation, with its first object
/// shifted by `dx` units.
fn sighting(p: &Program, session: &Session, dx: i64) -> Input {
    let last = p
        .fluents
        .iter()
        .rev()
        .find_map(|f| p.spatial_args(&f.atom).filter(|_| f.at.is_some()));
    let (_, support) = last.expect("the problem observes a support");
    let mut seen: Vec<Seen> = session.world().on_support(support).to_vec();
    if let Some(first) = seen.first_mut() {
        first.rect[0] += dx;
        first.rect[1] += dx;
    }
    Input::Observation(Sighting {
        seq: 1,
        capture_ns: u64::MAX / 2,
        clock_gap_ns: 0,
        received: Instant::now(),
        support,
        seen,
        support_in_robot: Pose::IDENTITY,
        trace: Default::default(),
    })
}

fn replan(c: &mut Criterion) {
    let cases = experiments::cases();
    let mut group = c.benchmark_group("replan");
    for (name, p) in &cases {
        let config = SessionConfig {
            confirmations: 1,
            ..SessionConfig::default()
        };
        let mut session = Session::new(p, 1, config);
        let mut out = Vec::new();
        session.start(&mut out);
        let mut shift = 1;
        group.bench_function(*name, |b| {
            b.iter(|| {
                // Each observation moves the object by one unit more than the tolerance the
                // other way: every one forces a new plan.
                shift = -shift;
                let input = sighting(p, &session, 2 * shift);
                out.clear();
                session.handle(vec![input], &mut out);
                let planned = out.iter().any(|o| matches!(o, Output::Plan(_)));
                assert!(planned, "{name}: the observation must force a plan");
                black_box(&out);
            })
        });
    }
    group.finish();
}

/// The problem to search, made from the world afresh or written over the last one (as the
/// planner does): a stage of every replan; and the reading of the domain's operators, which
/// the session does once.
fn problem(c: &mut Criterion) {
    let cases = experiments::cases();
    let mut group = c.benchmark_group("problem");
    for (name, p) in &cases {
        let world = spatula_core::world::World::new(p);
        group.bench_function(format!("{name}/made"), |b| {
            b.iter(|| black_box(world.problem()))
        });
        let mut kept = world.problem();
        group.bench_function(format!("{name}/refilled"), |b| {
            b.iter(|| {
                world.refill_problem(&mut kept);
                black_box(&kept);
            })
        });
        // What the session reads once instead of at every run.
        group.bench_function(format!("{name}/domain"), |b| {
            b.iter(|| black_box(spatula_core::plan::reasoners::domain::Domain::of(p)))
        });
    }
    group.finish();
}

criterion_group!(benches, replan, problem);
criterion_main!(benches);
