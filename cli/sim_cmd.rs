//! `spatula sim perception|control`: the simulated perception and control processes.

use std::time::Duration;

use spatula_ipc::sim::control::{run_control, ControlConfig};
use spatula_ipc::sim::perception::{run_perception, PerceptionConfig};

use crate::args::Given;
use crate::serve_cmd::DEFAULT_PREFIX;
use crate::{inputs, log, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

/// Runs `sim ROLE`; returns the exit status.
pub fn run(role: &str, g: &Given) -> u8 {
    let program = match inputs::read_program(&g.files) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    log::init(role);
    let robot = g.value("--robot").unwrap_or("robot");
    let prefix = g.value("--prefix").unwrap_or(DEFAULT_PREFIX);
    let outcome = if role == "perception" {
        let mut c = PerceptionConfig::new(robot, prefix);
        let mut read = || -> Result<(), String> {
            if let Some(r) = g.number::<f64>("--rate", "observations per second")? {
                c.rate_hz = r;
            }
            if let Some(n) = g.number::<f64>("--noise-m", "metres")? {
                c.noise_m = n;
            }
            if let Some(u) = g.number::<f64>("--units-per-metre", "a positive number")? {
                c.units_per_metre = u;
            }
            c.rounds = g.number::<u64>("--rounds", "a number of rounds")?;
            c.robot_frame = g.flag("--robot-frame");
            Ok(())
        };
        if let Err(msg) = read() {
            eprintln!("spatula: {msg}");
            return EXIT_BAD_INPUT;
        }
        println!(
            "[perception] publishing at {} Hz, noise ±{} m",
            c.rate_hz, c.noise_m
        );
        run_perception(&program, &c).map(|n| format!("published {n} observations"))
    } else {
        let mut c = ControlConfig::new(robot, prefix);
        let mut read = || -> Result<(), String> {
            if let Some(ms) = g.number::<u64>("--tick-ms", "milliseconds")? {
                c.tick = Duration::from_millis(ms);
            }
            c.fail_once = g.value("--fail").map(str::to_string);
            c.run_for = g
                .number::<u64>("--run-ms", "milliseconds")?
                .map(Duration::from_millis);
            Ok(())
        };
        if let Err(msg) = read() {
            eprintln!("spatula: {msg}");
            return EXIT_BAD_INPUT;
        }
        run_control(&program, &c).map(|n| format!("completed {n} actions"))
    };
    match outcome {
        Ok(summary) => {
            println!("[{role}] stopped: {summary}");
            EXIT_OK
        }
        Err(e) => {
            eprintln!("[{role}] error: {e}");
            EXIT_NO
        }
    }
}
