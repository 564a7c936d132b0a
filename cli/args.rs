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
    /// `spatula plan FILE... [--json] [--svg OUT] [--timeout-ms N]`.
    Plan(crate::plan_cmd::PlanArgs),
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
    let mut svg = None;
    let mut timeout_ms = None;
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => json = true,
            "--svg" if cmd == "plan" => {
                svg = Some(it.next().ok_or("`--svg` expects a file name")?.clone());
            }
            "--timeout-ms" if cmd == "plan" => {
                let v = it
                    .next()
                    .ok_or("`--timeout-ms` expects a number of milliseconds")?;
                timeout_ms = Some(v.parse::<u64>().map_err(|_| {
                    format!("`--timeout-ms` expects a number of milliseconds, found `{v}`")
                })?);
            }
            opt if opt.starts_with("--") => {
                return Err(format!("unknown option `{opt}` for `{cmd}`"))
            }
            file => files.push(file.to_string()),
        }
    }
    if files.is_empty() {
        return Err(format!("`{cmd}` expects at least one .spl file"));
    }
    match cmd.as_str() {
        "check" => Ok(Command::Check { files, json }),
        "plan" => Ok(Command::Plan(crate::plan_cmd::PlanArgs {
            files,
            json,
            svg,
            timeout_ms,
        })),
        other => Err(format!(
            "unknown command `{other}`: expected `plan` or `check`"
        )),
    }
}
