//! The command line's grammar (hand-written: two commands and four options).

/// What to do.
#[derive(Debug, PartialEq, Eq)]
pub enum Command {
    /// `spatula check FILE... [--json]`.
    Check {
        /// Input files, in order.
        files: Vec<String>,
        /// Print JSON.
        json: bool,
    },
    /// `--help`.
    Help,
}

/// Printed on `--help` and after a usage error.
pub const USAGE: &str = "usage:
  spatula plan FILE... [--json] [--svg OUT.svg] [--timeout-ms N]
  spatula check FILE... [--json]

exit status: 0 plan found / check passed, 1 no plan / inconsistent, 2 bad input, 3 time limit";

/// Reads the arguments (without the program name).
pub fn parse(argv: &[String]) -> Result<Command, String> {
    let Some((cmd, rest)) = argv.split_first() else {
        return Err("expected a command: `plan` or `check`".into());
    };
    if cmd == "--help" || cmd == "-h" || cmd == "help" {
        return Ok(Command::Help);
    }
    let mut files = Vec::new();
    let mut json = false;
    for a in rest {
        match a.as_str() {
            "--json" => json = true,
            opt if opt.starts_with("--") => return Err(format!("unknown option `{opt}` for `{cmd}`")),
            file => files.push(file.to_string()),
        }
    }
    if files.is_empty() {
        return Err(format!("`{cmd}` expects at least one .spl file"));
    }
    match cmd.as_str() {
        "check" => Ok(Command::Check { files, json }),
        other => Err(format!("unknown command `{other}`: expected `plan` or `check`")),
    }
}
