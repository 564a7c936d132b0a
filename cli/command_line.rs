//! The command line's grammar (clap): the commands and, beside each command, its options. The
//! usage, `--help` of every command and `--version` are generated from these types, so they
//! cannot drift from what is parsed; a wrong command line exits 2 with clap's message.

use clap::{Parser, Subcommand};

use crate::common_args::{ExplainArgs, ProgramFiles};
use crate::demo_cmd::DemoArgs;
use crate::plan_cmd::PlanArgs;
use crate::replay_cmd::ReplayArgs;
use crate::serve_cmd::ServeArgs;
use crate::sim_cmd::Role;
use crate::{EXIT_BAD_INPUT, EXIT_NO, EXIT_OK, EXIT_TIMEOUT};

/// The exit statuses of `plan` and `check`.
fn exit_status() -> String {
    format!(
        "Exit status: {EXIT_OK} plan found / check passed, {EXIT_NO} no plan / inconsistent, \
         {EXIT_BAD_INPUT} bad input, {EXIT_TIMEOUT} time limit"
    )
}

/// The exit statuses of the robot processes.
fn process_exit_status() -> String {
    format!(
        "Exit status: {EXIT_OK} stopped (SIGINT/SIGTERM or --run-ms), {EXIT_NO} failure, \
         {EXIT_BAD_INPUT} bad input"
    )
}

/// The exit statuses of the demo.
fn demo_exit_status() -> String {
    format!(
        "Exit status: {EXIT_OK} the table is set, {EXIT_NO} it is not, {EXIT_BAD_INPUT} bad input"
    )
}

/// The exit statuses of `validate`.
fn validate_exit_status() -> String {
    format!(
        "Exit status: {EXIT_OK} the plan is valid, {EXIT_NO} it is not, {EXIT_BAD_INPUT} bad input, \
         {EXIT_TIMEOUT} the fewest-objects check ran out of its budget (undecided)"
    )
}

/// The exit statuses of `replay`.
fn replay_exit_status() -> String {
    format!(
        "Exit status: {EXIT_OK} every plan the same, {EXIT_NO} a plan differs, {EXIT_BAD_INPUT} \
         bad input (an unreadable recording, another domain's, one that dropped records)"
    )
}

/// Spatula: an on-robot task planner that reasons about space, time, resources and causality.
#[derive(Debug, Parser)]
#[command(
    name = "spatula",
    version,
    propagate_version = true,
    arg_required_else_help = true,
    after_help = exit_status()
)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Read the files as one program, plan, and print the plan as a table (or JSON)
    #[command(after_help = exit_status())]
    Plan(PlanArgs),
    /// Check names, convexity and the problem's constraints, with no search: print the bounds
    /// of every fluent, and the fewest objects to re-place where a layout breaks the knowledge
    #[command(after_help = exit_status())]
    Check(CheckArgs),
    /// The planner as a robot process on iceoryx2: observations, goals and feedback in,
    /// plans and status out
    #[command(after_help = process_exit_status())]
    Serve(ServeArgs),
    /// A simulated robot process: perception or control
    #[command(after_help = process_exit_status())]
    Sim {
        /// Which process.
        #[command(subcommand)]
        role: Role,
    },
    /// Planner, perception and control as three processes on one bus, watched until the
    /// table is set
    #[command(after_help = demo_exit_status())]
    Demo(DemoArgs),
    /// Check a plan (the JSON of `plan --json`) against the program with plain arithmetic,
    /// sharing no reasoning with the planner, and print every violation
    #[command(after_help = validate_exit_status())]
    Validate(ValidateArgs),
    /// Play a recording of `serve --record` back through the planner's session and check
    /// that every plan comes out as recorded
    #[command(after_help = replay_exit_status())]
    Replay(ReplayArgs),
}

impl Command {
    /// Whether the command is a filter whose output may go to a pipe (`plan`, `check`, `validate`).
    pub fn is_filter(&self) -> bool {
        matches!(
            self,
            Command::Plan(_) | Command::Check(_) | Command::Validate(_)
        )
    }
}

/// What `check` was asked.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub files: ProgramFiles,
    /// Print the report as JSON
    #[arg(long)]
    pub json: bool,
    /// Time limit of the check, in milliseconds [default: none]
    #[arg(long, value_name = "N")]
    pub timeout_ms: Option<u64>,
    #[command(flatten)]
    pub explain: ExplainArgs,
}

/// What `validate` was asked.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct ValidateArgs {
    /// The plan: the JSON `spatula plan --json` prints
    #[arg(value_name = "PLAN.json")]
    pub plan: String,
    #[command(flatten)]
    pub files: ProgramFiles,
    /// Print the verdict as JSON
    #[arg(long)]
    pub json: bool,
}
