//! `spatula serve`: the planner as a robot process over iceoryx2 (see `spatula_ipc::serve`).

use std::time::Duration;

use spatula_ipc::serve::{serve, ServeConfig};

use crate::args::Given;
use crate::{inputs, log, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

/// The iceoryx2 prefix when none is given: shared by every Spatula process of this machine.
pub const DEFAULT_PREFIX: &str = "spatula_";

/// Runs the command; returns the exit status.
pub fn run(g: &Given) -> u8 {
    let program = match inputs::read_program(&g.files) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let config = match config(g) {
        Ok(c) => c,
        Err(msg) => {
            eprintln!("spatula: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    log::init("planner");
    tracing::info!(
        "serving robot `{}` (prefix `{}`): {} objects, {} operators",
        config.robot,
        config.prefix,
        program.objects.len(),
        program.operators.len()
    );
    match serve(&program, &config) {
        Ok(summary) => {
            let c = summary.counters;
            tracing::info!(
                "stopped: {} observations, {} replans, {} plans kept, {} rejected",
                c.observations,
                c.replans,
                c.plans_kept,
                c.rejected
            );
            EXIT_OK
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_NO
        }
    }
}

fn config(g: &Given) -> Result<ServeConfig, String> {
    let mut c = ServeConfig::new(
        g.value("--robot").unwrap_or("robot"),
        g.value("--prefix").unwrap_or(DEFAULT_PREFIX),
    );
    if let Some(u) = g.number::<f64>("--units-per-metre", "a positive number")? {
        if !(u.is_finite() && u > 0.0) {
            return Err("`--units-per-metre` expects a positive number".into());
        }
        c.session.units_per_metre = u;
    }
    if let Some(t) = g.number::<i64>("--tolerance", "a whole number of domain units")? {
        c.session.tolerance = t.max(0);
    }
    if let Some(ms) = g.number::<u64>("--timeout-ms", "a number of milliseconds")? {
        c.session.planning_timeout = Some(Duration::from_millis(ms));
    }
    c.run_for = g
        .number::<u64>("--run-ms", "a number of milliseconds")?
        .map(Duration::from_millis);
    Ok(c)
}
