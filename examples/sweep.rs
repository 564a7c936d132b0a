//! A bench binary: random crowded tables (`scaling N ARMS --random SEED`) planned one after the
//! other, each plan certified by `spatula-validate`; prints one line per table and the totals.
//! `cargo run --release --example sweep -- 12 2` (seeds 1–60, 20-s limit each);
//! `--chronological` plans without backjumping, `--forget` without nogoods, for comparison.

// Only the random tables of the families.
#[allow(dead_code)]
#[path = "support/scaling_family.rs"]
mod scaling_family;

use std::time::Duration;

use clap::Parser;
use spatula_core::lang::{read, Source};
use spatula_core::plan::output::json::report;
use spatula_core::plan::{plan, Options};

/// Plans random crowded tables and prints what it took.
#[derive(Parser)]
#[command(name = "sweep", version)]
struct Cli {
    /// Objects per table (one in hand)
    #[arg(value_name = "N", default_value_t = 12)]
    n: usize,
    /// Arms of the robot
    #[arg(value_name = "ARMS", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=8))]
    arms: u32,
    /// Seeds 1 to this
    #[arg(long, default_value_t = 60)]
    seeds: u64,
    /// Time limit per table, in milliseconds
    #[arg(long, default_value_t = 20_000)]
    timeout_ms: u64,
    /// Backtrack chronologically (no backjumping)
    #[arg(long)]
    chronological: bool,
    /// Backjump but keep no nogoods
    #[arg(long)]
    forget: bool,
}

fn main() {
    let cli = Cli::parse();
    let options = Options {
        timeout: Some(Duration::from_millis(cli.timeout_ms)),
        chronological: cli.chronological,
        forget: cli.forget,
        ..Options::default()
    };
    let (mut tables, mut plans, mut refuted, mut stopped, mut broken) = (0, 0, 0, 0, 0);
    let (mut nodes, mut micros, mut slowest) = (0u64, 0u64, (0u64, 0u64));
    println!("seed  status      nodes        µs  certificate");
    for seed in 1..=cli.seeds {
        let Some(text) = scaling_family::random_table(seed, cli.n, cli.arms, 34, 10) else {
            continue;
        };
        let program = match read(&[Source::new("table.spl", &text)]) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("seed {seed}: {e}");
                std::process::exit(2);
            }
        };
        let out = report(&plan(&program, &options));
        let status = out["status"].as_str().unwrap_or_default().to_string();
        let n = out["stats"]["search_nodes"].as_u64().unwrap_or(0);
        let us = out["stats"]["micros"].as_u64().unwrap_or(0);
        let certificate = match status.as_str() {
            "plan" => match spatula_validate::validate(&program, &out) {
                Ok(r) if r.violations.is_empty() => "ok".to_string(),
                Ok(r) => {
                    broken += 1;
                    format!("{} rule(s) broken", r.violations.len())
                }
                Err(e) => {
                    broken += 1;
                    format!("not a plan: {e}")
                }
            },
            _ => String::new(),
        };
        tables += 1;
        match status.as_str() {
            "plan" => plans += 1,
            "infeasible" => refuted += 1,
            _ => stopped += 1,
        }
        nodes += n;
        micros += us;
        if us > slowest.1 {
            slowest = (seed, us);
        }
        println!("{seed:>4}  {status:<10} {n:>6} {us:>9}  {certificate}");
    }
    println!(
        "{tables} tables: {plans} plans, {refuted} refuted, {stopped} stopped at the limit, \
         {broken} broken; {nodes} nodes, {:.2} s in all; slowest seed {} ({:.2} s)",
        micros as f64 / 1e6,
        slowest.0,
        slowest.1 as f64 / 1e6
    );
    if broken > 0 {
        std::process::exit(1);
    }
}
