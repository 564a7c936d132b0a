//! A perception process: publishes what is on each table of the given problem, with noise, and
//! follows the plans control carries out. The same as `spatula sim perception`, with the same
//! options (`--help`).
//!
//! ```sh
//! cargo run --example perception -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --rate 20
//! ```

#[path = "support/args.rs"]
mod args;

use clap::Parser;
use spatula_ipc::sim::perception::run_perception;

/// Publishes what is on each table of the problem, with noise (as `spatula sim perception`).
#[derive(Parser)]
#[command(name = "perception", version)]
struct Cli {
    #[command(flatten)]
    args: args::common_args::PerceptionArgs,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    let program = args::program(&cli.args.files)?;
    let n = run_perception(&program, &cli.args.config())?;
    println!("published {n} observations");
    Ok(())
}
