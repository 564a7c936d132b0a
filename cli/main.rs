//! `spatula`: the command line. Thin glue: read the arguments, read the files, call the core,
//! print. See `README.md` and the CLI spec for the commands and exit codes.

mod args;
mod check_cmd;
mod demo_cmd;
mod inputs;
mod log;
mod plan_cmd;
mod serve_cmd;
mod sim_cmd;
mod svg;
mod validate_cmd;

use std::process::ExitCode;

/// Exit status: the plan was found or the check passed.
pub const EXIT_OK: u8 = 0;
/// Exit status: no plan exists, or the check found an inconsistency.
pub const EXIT_NO: u8 = 1;
/// Exit status: the input is wrong.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status: the time limit ran out.
pub const EXIT_TIMEOUT: u8 = 3;

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let cmd = match args::parse(&argv) {
        Ok(cmd) => cmd,
        Err(msg) => {
            eprintln!("spatula: {msg}\n\n{}", args::USAGE);
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    if matches!(
        cmd,
        args::Command::Check(_) | args::Command::Plan(_) | args::Command::Validate(_)
    ) {
        // Like any filter: when the reader of our output goes away (`| head`), stop quietly
        // instead of failing on the broken pipe.
        // SAFETY: setting a signal's disposition to its default before any thread starts.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    let code = match cmd {
        args::Command::Help => {
            println!("{}", args::USAGE);
            EXIT_OK
        }
        args::Command::Check(g) => check_cmd::run(&g.files, g.flag("--json")),
        args::Command::Plan(g) => match plan_cmd::PlanArgs::from(&g) {
            Ok(p) => plan_cmd::run(&p),
            Err(msg) => {
                eprintln!("spatula: {msg}\n\n{}", args::USAGE);
                EXIT_BAD_INPUT
            }
        },
        args::Command::Serve(g) => serve_cmd::run(&g),
        args::Command::Sim(role, g) => sim_cmd::run(&role, &g),
        args::Command::Demo(g) => demo_cmd::run(&g),
        args::Command::Validate(g) => {
            validate_cmd::run(&g.files[0], &g.files[1..], g.flag("--json"))
        }
    };
    ExitCode::from(code)
}
