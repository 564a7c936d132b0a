//! A perception process: publishes what is on each table of the given problem, with noise, and
//! follows the plans control carries out. The same as `spatula sim perception`.
//!
//! ```sh
//! cargo run --example perception -- examples/domains/g5.spl examples/domains/layout-right.spl \
//!     examples/domains/exp1.spl --robot demo --prefix spatula_ --rate 20
//! ```

use spatula_core::lang::{read, Source};
use spatula_ipc::sim::perception::{run_perception, PerceptionConfig};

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
    let mut cfg = PerceptionConfig::new(
        &opt("--robot").unwrap_or("robot".into()),
        &opt("--prefix").unwrap_or("spatula_".into()),
    );
    if let Some(r) = opt("--rate") {
        cfg.rate_hz = r.parse()?;
    }
    let n = run_perception(&program, &cfg)?;
    println!("published {n} observations");
    Ok(())
}
