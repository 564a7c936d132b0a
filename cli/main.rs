//! `spatula`: the command line. Thin glue: read the arguments ([`command_line`]), run the
//! command. See `README.md` and the CLI spec for the commands and exit codes.

mod check_cmd;
mod command_line;
mod common_args;
mod demo_cmd;
mod diagnostic;
mod explanation;
mod inputs;
mod log;
mod out_file;
mod plan_cmd;
mod replay_cmd;
mod serve_cmd;
mod sim_cmd;
mod svg;
mod validate_cmd;

use std::process::ExitCode;

use clap::Parser;
use command_line::{Cli, Command};

/// Exit status: the plan was found or the check passed.
pub const EXIT_OK: u8 = 0;
/// Exit status: no plan exists, or the check found an inconsistency.
pub const EXIT_NO: u8 = 1;
/// Exit status: the input is wrong (clap exits with it too on a wrong command line).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status: the time limit ran out.
pub const EXIT_TIMEOUT: u8 = 3;

fn main() -> ExitCode {
    // A wrong command line: clap's message and exit 2; `--help` and `--version`: exit 0.
    let cli = Cli::parse();
    if cli.command.is_filter() {
        // Like any filter: when the reader of our output goes away (`| head`), stop quietly
        // instead of failing on the broken pipe.
        // SAFETY: setting a signal's disposition to its default before any thread starts.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    let code = match &cli.command {
        Command::Check(a) => check_cmd::run(a),
        Command::Plan(a) => plan_cmd::run(a),
        Command::Serve(a) => serve_cmd::run(a),
        Command::Sim { role } => sim_cmd::run(role),
        Command::Demo(a) => demo_cmd::run(a),
        Command::Validate(a) => validate_cmd::run(&a.plan, &a.files, a.json),
        Command::Replay(a) => replay_cmd::run(a),
    };
    ExitCode::from(code)
}
