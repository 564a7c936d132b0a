//! A control process: executes the planner's plans in simulated time and reports each action's
//! start and end. The same as `spatula sim control`.
//!
//! ```sh
//! cargo run --example control -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --fail "pick(knife1, table1)"
//! ```

use spatula_core::lang::{read, Source};
use spatula_ipc::sim::control::{run_control, ControlConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opt = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let files: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(i, a)| !a.starts_with("--") && (*i == 0 || !args[i - 1].starts_with("--")))
        .map(|(_, a)| a)
        .collect();
    let sources = files
        .iter()
        .map(|f| Ok(Source::new(f.as_str(), std::fs::read_to_string(f)?)))
        .collect::<Result<Vec<_>, std::io::Error>>()?;
    let program = read(&sources)?;
    let mut cfg = ControlConfig::new(
        &opt("--robot").unwrap_or("robot".into()),
        &opt("--prefix").unwrap_or("spatula_".into()),
    );
    cfg.fail_once = opt("--fail");
    if let Some(ms) = opt("--tick-ms") {
        cfg.tick = std::time::Duration::from_millis(ms.parse()?);
    }
    let n = run_control(&program, &cfg)?;
    println!("completed {n} actions");
    Ok(())
}
