//! `spatula sim perception|control`: the simulated perception and control processes.

use spatula_ipc::sim::control::run_control;
use spatula_ipc::sim::perception::run_perception;

use crate::common_args::{ControlArgs, PerceptionArgs};
use crate::{inputs, log, EXIT_BAD_INPUT, EXIT_NO, EXIT_OK};

/// Which process `sim` runs.
#[derive(Clone, Debug, PartialEq, clap::Subcommand)]
pub enum Role {
    /// Publish what is on each support of the problem, with noise, following the plans control
    /// carries out
    Perception(PerceptionArgs),
    /// Carry out the planner's plans in simulated time, reporting each action's start and end
    Control(ControlArgs),
}

impl Role {
    fn name(&self) -> &'static str {
        match self {
            Role::Perception(_) => "perception",
            Role::Control(_) => "control",
        }
    }

    fn files(&self) -> &[String] {
        match self {
            Role::Perception(a) => &a.files,
            Role::Control(a) => &a.files,
        }
    }
}

/// Runs `sim ROLE`; returns the exit status.
pub fn run(role: &Role) -> u8 {
    let program = match inputs::read_program(role.files()) {
        Ok(p) => p,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let name = role.name();
    log::init(name);
    let outcome = match role {
        Role::Perception(a) => {
            let c = a.config();
            tracing::info!("publishing at {} Hz, noise ±{} m", c.rate_hz, c.noise_m);
            run_perception(&program, &c).map(|n| format!("published {n} observations"))
        }
        Role::Control(a) => {
            run_control(&program, &a.config()).map(|n| format!("completed {n} actions"))
        }
    };
    match outcome {
        Ok(summary) => {
            tracing::info!("stopped: {summary}");
            EXIT_OK
        }
        Err(e) => {
            tracing::error!("error: {e}");
            EXIT_NO
        }
    }
}
