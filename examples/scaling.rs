//! Prints one problem of the scaling family: `cargo run --example scaling -- 8 > s8.spl`,
//! then `spatula plan s8.spl`.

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
}

fn main() {
    print!("{}", scaling_family::problem(Cli::parse().n));
}
