//! The command line's grammar (hand-written: a few commands, each with its own options).

use std::str::FromStr;

/// The files and options given to a command.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Given {
    /// Input files, in order.
    pub files: Vec<String>,
    opts: Vec<(String, Option<String>)>,
}

impl Given {
    /// Whether `--name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.opts.iter().any(|(k, _)| k == name)
    }

    /// The value of `--name VALUE`, if given.
    pub fn value(&self, name: &str) -> Option<&str> {
        self.opts
            .iter()
            .rev()
            .find(|(k, _)| k == name)
            .and_then(|(_, v)| v.as_deref())
    }

    /// The value of `--name VALUE` read as a `T`.
    pub fn number<T: FromStr>(&self, name: &str, what: &str) -> Result<Option<T>, String> {
        self.value(name)
            .map(|v| {
                v.parse::<T>()
                    .map_err(|_| format!("`{name}` expects {what}, found `{v}`"))
            })
            .transpose()
    }
}

/// What to do.
#[derive(Debug, PartialEq, Eq)]
pub enum Command {
    /// `spatula check FILE... [--json]`.
    Check(Given),
    /// `spatula plan FILE... [--json] [--svg OUT] [--timeout-ms N]`.
    Plan(Given),
    /// `spatula serve DOMAIN.spl [PROBLEM.spl]...`.
    Serve(Given),
    /// `spatula sim perception|control FILE...`.
    Sim(String, Given),
    /// `spatula demo`.
    Demo(Given),
    /// `spatula validate PLAN.json FILE... [--json]`: the plan is the first file.
    Validate(Given),
    /// `--help`.
    Help,
}

/// Printed on `--help` and after a usage error.
pub const USAGE: &str = "usage:
  spatula plan FILE... [--json] [--svg OUT.svg] [--timeout-ms N]
  spatula check FILE... [--json]
  spatula validate PLAN.json FILE... [--json]
  spatula serve FILE... [--robot NAME] [--prefix P] [--units-per-metre U] [--tolerance T] [--confirm N] [--run-ms N]
  spatula sim perception FILE... [--robot NAME] [--prefix P] [--rate HZ] [--noise-m M] [--robot-frame] [--rounds N]
  spatula sim control FILE... [--robot NAME] [--prefix P] [--tick-ms MS] [--fail ACTION] [--run-ms N]
  spatula demo [--experiment exp1|exp2|exp3|exp4|exp5] [--fail ACTION]

exit status: 0 plan found / check passed, 1 no plan / inconsistent, 2 bad input, 3 time limit";

/// Options of each command: (name, takes a value).
fn options(cmd: &str) -> &'static [(&'static str, bool)] {
    const IPC: [(&str, bool); 2] = [("--robot", true), ("--prefix", true)];
    match cmd {
        "check" | "validate" => &[("--json", false)],
        "plan" => &[("--json", false), ("--svg", true), ("--timeout-ms", true)],
        "serve" => &[
            IPC[0],
            IPC[1],
            ("--units-per-metre", true),
            ("--tolerance", true),
            ("--run-ms", true),
            ("--timeout-ms", true),
            ("--confirm", true),
        ],
        "perception" => &[
            IPC[0],
            IPC[1],
            ("--rate", true),
            ("--noise-m", true),
            ("--robot-frame", false),
            ("--rounds", true),
            ("--units-per-metre", true),
        ],
        "control" => &[
            IPC[0],
            IPC[1],
            ("--tick-ms", true),
            ("--fail", true),
            ("--run-ms", true),
        ],
        "demo" => &[
            ("--experiment", true),
            ("--fail", true),
            ("--timeout-ms", true),
        ],
        _ => &[],
    }
}

fn read(cmd: &str, rest: &[String]) -> Result<Given, String> {
    let known = options(cmd);
    let mut g = Given::default();
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        if a.starts_with("--") {
            let Some(&(name, takes)) = known.iter().find(|(n, _)| n == a) else {
                return Err(format!("unknown option `{a}` for `{cmd}`"));
            };
            let value = if takes {
                Some(
                    it.next()
                        .ok_or_else(|| format!("`{name}` expects a value"))?
                        .clone(),
                )
            } else {
                None
            };
            g.opts.push((name.to_string(), value));
        } else {
            g.files.push(a.clone());
        }
    }
    if cmd != "demo" && g.files.is_empty() {
        return Err(format!("`{cmd}` expects at least one .spl file"));
    }
    Ok(g)
}

/// Reads the arguments (without the program name).
pub fn parse(argv: &[String]) -> Result<Command, String> {
    let Some((cmd, rest)) = argv.split_first() else {
        return Err("expected a command: `plan`, `check`, `serve`, `sim` or `demo`".into());
    };
    match cmd.as_str() {
        "--help" | "-h" | "help" => Ok(Command::Help),
        "check" => Ok(Command::Check(read(cmd, rest)?)),
        "plan" => Ok(Command::Plan(read(cmd, rest)?)),
        "serve" => Ok(Command::Serve(read(cmd, rest)?)),
        "demo" => Ok(Command::Demo(read(cmd, rest)?)),
        "validate" => {
            let g = read(cmd, rest)?;
            if g.files.len() < 2 {
                return Err("`validate` expects the plan, then at least one .spl file".into());
            }
            Ok(Command::Validate(g))
        }
        "sim" => match rest.split_first() {
            Some((role, rest)) if role == "perception" || role == "control" => {
                Ok(Command::Sim(role.clone(), read(role, rest)?))
            }
            _ => Err("`sim` expects `perception` or `control`".into()),
        },
        other => Err(format!(
            "unknown command `{other}`: expected `plan`, `check`, `serve`, `sim` or `demo`"
        )),
    }
}
