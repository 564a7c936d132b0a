//! A perception process: publishes what is on each table of the given problem, with noise, and
//! follows the plans control carries out. The same as `spatula sim perception`.
//!
//! ```sh
//! cargo run --example perception -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --rate 20
//! ```

#[path = "support/args.rs"]
mod args;

use spatula_ipc::sim::perception::{run_perception, PerceptionConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = args::Args::from_env();
    let program = args.program()?;
    let robot = args.opt("--robot").unwrap_or_else(|| "robot".into());
    let prefix = args.opt("--prefix").unwrap_or_else(|| "spatula_".into());
    let mut cfg = PerceptionConfig::new(&robot, &prefix);
    if let Some(r) = args.opt("--rate") {
        cfg.rate_hz = r.parse()?;
    }
    let n = run_perception(&program, &cfg)?;
    println!("published {n} observations");
    Ok(())
}
