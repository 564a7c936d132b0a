//! Prints one problem of the scaling family: `cargo run --example scaling -- 8 > s8.spl`,
//! then `spatula plan s8.spl`; `-- 8 2` for two arms, `-- 8 --crowded` for the crowded family,
//! `-- 8 --held` for the held family, `-- 12 --random 16` for random crowded table 16 with 12
//! objects (`--width`, `--max-size`), `-- 16 --behind` for a resource no order fixes behind 16
//! independent choices, `-- 4 --settings` for four place settings on one table that holds
//! four instances of a group (`--separate`: each on a table of its own, no group; `--mixed`:
//! each setting disturbed its own way).

#[path = "support/scaling_family.rs"]
mod scaling_family;

use clap::Parser;

/// Prints one problem of the scaling family (domain and problem in one program).
#[derive(Parser)]
#[command(name = "scaling", version)]
struct Cli {
    /// How many objects lie on the shelf, each one place off
    #[arg(value_name = "N", default_value_t = 8)]
    n: usize,
    /// How many arms the robot has (the capacity of `arm`)
    #[arg(value_name = "ARMS", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=8))]
    arms: u32,
    /// The crowded family instead: a packed row, half of which shifts to make room for one more
    #[arg(long, conflicts_with_all = ["held", "random"])]
    crowded: bool,
    /// The held family instead: the place of the object in hand is taken by one that adheres
    #[arg(long, conflicts_with = "random")]
    held: bool,
    /// The resource family instead: a lift that no order fits behind N independent choices
    #[arg(long, conflicts_with_all = ["crowded", "held", "random"])]
    behind: bool,
    /// A random crowded table instead, from this seed (N objects, one in hand)
    #[arg(long, value_name = "SEED")]
    random: Option<u64>,
    /// The random table's side
    #[arg(long, value_name = "W", default_value_t = 34, value_parser = clap::value_parser!(i64).range(20..=1000))]
    width: i64,
    /// Place settings instead: N settings, each knife seen left of its fork, on one table that
    /// holds N instances of a group
    #[arg(long, conflicts_with_all = ["crowded", "held", "random", "behind"])]
    settings: bool,
    /// With `--settings`: each setting on a table of its own, with no group
    #[arg(long, requires = "settings")]
    separate: bool,
    /// With `--settings`: each setting disturbed its own way in turn (the knife left of its
    /// fork, the cup in hand, the fork on the tray, the knife missing, the cup on the far side)
    #[arg(long, requires = "settings", conflicts_with = "separate")]
    mixed: bool,
    /// The random objects' largest side (the smallest is 5)
    #[arg(long, value_name = "S", default_value_t = 10, value_parser = clap::value_parser!(i64).range(5..=100))]
    max_size: i64,
}

fn main() {
    let cli = Cli::parse();
    let text = if let Some(seed) = cli.random {
        match scaling_family::random_table(seed, cli.n, cli.arms, cli.width, cli.max_size) {
            Some(t) => t,
            None => {
                eprintln!(
                    "seed {seed}: {} objects do not fit apart on a table {} wide",
                    cli.n, cli.width
                );
                std::process::exit(2);
            }
        }
    } else if cli.settings && cli.mixed {
        scaling_family::mixed_settings(cli.n, cli.arms)
    } else if cli.settings {
        scaling_family::settings(cli.n, cli.arms, cli.separate)
    } else if cli.behind {
        scaling_family::behind_choices(cli.n)
    } else if cli.crowded {
        scaling_family::crowded(cli.n, cli.arms)
    } else if cli.held {
        scaling_family::held(cli.n, cli.arms)
    } else {
        scaling_family::problem(cli.n, cli.arms)
    };
    print!("{text}");
}
