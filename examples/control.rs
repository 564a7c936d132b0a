//! A control process: executes the planner's plans in simulated time and reports each action's
//! start and end. The same as `spatula sim control`.
//!
//! ```sh
//! cargo run --example control -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --fail "pick(knife1, table1)"
//! ```

#[path = "support/args.rs"]
mod args;

use spatula_ipc::sim::control::{run_control, ControlConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = args::Args::from_env();
    let program = args.program()?;
    let robot = args.opt("--robot").unwrap_or_else(|| "robot".into());
    let prefix = args.opt("--prefix").unwrap_or_else(|| "spatula_".into());
    let mut cfg = ControlConfig::new(&robot, &prefix);
    cfg.fail_once = args.opt("--fail");
    if let Some(ms) = args.opt("--tick-ms") {
        cfg.tick = std::time::Duration::from_millis(ms.parse()?);
    }
    let n = run_control(&program, &cfg)?;
    println!("completed {n} actions");
    Ok(())
}
