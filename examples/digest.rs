//! A bench binary: what the planner answers on every family of `examples/scaling.rs` and on the
//! paper's experiments, one line per problem — the outcome, the search nodes and a digest of
//! the plan's JSON (its planning time left out). Two builds that print the same lines found
//! the same plans in the same number of nodes: `cargo run --release --example digest > new.txt`,
//! the same at the old commit, then `diff old.txt new.txt`.

#[path = "support/experiments.rs"]
mod experiments;
#[path = "support/scaling_family.rs"]
mod scaling_family;

use spatula_core::model::Program;
use spatula_core::plan::output::json::report;
use spatula_core::plan::{plan, Options};

/// Every problem, by name.
fn problems() -> Vec<(String, Program)> {
    let text = |t: String| experiments::program(&[&t]);
    let mut all: Vec<(String, Program)> = experiments::cases()
        .into_iter()
        .map(|(name, p)| (name.to_string(), p))
        .collect();
    for arms in [1, 2] {
        for n in [2, 4, 8, 16, 32, 64] {
            all.push((
                format!("shift-{n}-{arms}"),
                text(scaling_family::problem(n, arms)),
            ));
        }
        for n in [8, 16, 32, 64] {
            all.push((
                format!("crowded-{n}-{arms}"),
                text(scaling_family::crowded(n, arms)),
            ));
        }
        for k in [1, 2, 4] {
            for separate in [false, true] {
                let name = format!(
                    "settings-{k}-{arms}{}",
                    if separate { "-apart" } else { "" }
                );
                all.push((name, text(scaling_family::settings(k, arms, separate))));
            }
        }
        for k in [4, 8] {
            all.push((
                format!("settings-mixed-{k}-{arms}"),
                text(scaling_family::mixed_settings(k, arms)),
            ));
        }
    }
    for n in [2, 4, 8, 16] {
        all.push((format!("held-{n}"), text(scaling_family::held(n, 1))));
    }
    for k in [4, 8, 16] {
        all.push((
            format!("behind-{k}"),
            text(scaling_family::behind_choices(k)),
        ));
    }
    for seed in 1..=16 {
        if let Some(t) = scaling_family::random_table(seed, 12, 1, 34, 10) {
            all.push((format!("random-12-{seed}"), text(t)));
        }
    }
    all
}

/// FNV-1a over `bytes`.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn main() {
    for (name, program) in problems() {
        let mut out = report(&plan(&program, &Options::default()));
        if let Some(stats) = out.get_mut("stats").and_then(|s| s.as_object_mut()) {
            stats.remove("micros");
        }
        let status = out["status"].as_str().unwrap_or_default().to_string();
        let nodes = out["stats"]["search_nodes"].as_u64().unwrap_or(0);
        let digest = fnv(out.to_string().as_bytes());
        println!("{name:<22} {status:<10} {nodes:>6}  {digest:016x}");
    }
}
