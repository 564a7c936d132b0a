//! A control process: executes the planner's plans in simulated time and reports each action's
//! start and end. The same as `spatula sim control`, with the same options (`--help`).
//!
//! ```sh
//! cargo run --example control -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --fail "pick(knife1, table1)"
//! ```

#[path = "support/args.rs"]
mod args;

use clap::Parser;
use spatula_ipc::sim::control::run_control;

/// Executes the planner's plans in simulated time (as `spatula sim control`).
#[derive(Parser)]
#[command(name = "control", version)]
struct Cli {
    #[command(flatten)]
    args: args::common_args::ControlArgs,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    let program = args::program(&cli.args.files)?;
    let n = run_control(&program, &cli.args.config())?;
    println!("completed {n} actions");
    Ok(())
}
