//! Shared helpers: run the `spatula` binary, write temporary `.spl` files, run the independent
//! plan checker (`../shared/tools/validate-plan`), and read the JSON the binary prints.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_spatula");

/// What one run of the binary gave.
#[derive(Debug)]
pub struct Run {
    /// Exit status (`-1` when killed by a signal).
    pub code: i32,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl Run {
    /// Standard output as JSON; panics with both streams when it is not JSON.
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.stdout).unwrap_or_else(|e| {
            panic!(
                "stdout is not JSON ({e}):\n--- stdout\n{}\n--- stderr\n{}",
                self.stdout, self.stderr
            )
        })
    }
}

fn to_run(out: Output) -> Run {
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `spatula ARGS...`.
pub fn spatula<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Run {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {BIN}: {e}"));
    to_run(out)
}

/// Runs `spatula CMD FILES... EXTRA...`.
pub fn spatula_on(cmd: &str, files: &[PathBuf], extra: &[&str]) -> Run {
    let mut args: Vec<std::ffi::OsString> = vec![cmd.into()];
    args.extend(files.iter().map(|f| f.clone().into_os_string()));
    args.extend(extra.iter().map(|s| (*s).into()));
    spatula(&args)
}

/// `spatula plan --json FILES...`, its exit status and JSON.
pub fn plan_json(files: &[PathBuf]) -> (Run, Value) {
    let run = spatula_on("plan", files, &["--json"]);
    let json = run.json();
    (run, json)
}

/// `spatula check --json FILES...`, its exit status and JSON.
pub fn check_json(files: &[PathBuf]) -> (Run, Value) {
    let run = spatula_on("check", files, &["--json"]);
    let json = run.json();
    (run, json)
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `examples/domains/NAME.spl`.
pub fn domain(name: &str) -> PathBuf {
    let p = root().join("examples/domains").join(format!("{name}.spl"));
    assert!(p.is_file(), "missing example file {}", p.display());
    p
}

/// The files of one of the paper's experiments (1..=5), in the order the README gives.
pub fn experiment(n: u32) -> Vec<PathBuf> {
    let names: &[&str] = match n {
        1 => &["g5", "layout-right", "exp1"],
        2 => &["g5", "layout-right", "exp2"],
        3 => &["g5", "layout-left", "exp3"],
        4 => &["pr2", "exp4"],
        5 => &["pr2", "exp5"],
        _ => panic!("there is no experiment {n}"),
    };
    names.iter().map(|n| domain(n)).collect()
}

/// The test's own directory, `$TMP/spatula-it-<pid>-<test>` (created on first use).
pub fn dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spatula-it-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

/// Writes `bytes` to `name` in the test's directory and returns the path.
pub fn write_raw(test: &str, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir(test).join(name);
    std::fs::write(&p, bytes).unwrap_or_else(|e| panic!("cannot write {}: {e}", p.display()));
    p
}

/// Writes a `.spl` file (or any text) to `name` in the test's directory and returns the path.
pub fn write_spl(test: &str, name: &str, text: &str) -> PathBuf {
    write_raw(test, name, text.as_bytes())
}

/// The shared directory: `$SPATULA_SHARED`, or `../shared` beside the repository.
pub fn shared_dir() -> PathBuf {
    match std::env::var_os("SPATULA_SHARED") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => root().join("../shared"),
    }
}

/// The independent plan checker; panics (the validator tests are required) when it is missing.
pub fn validator() -> PathBuf {
    let v = shared_dir().join("tools/validate-plan");
    assert!(
        v.is_file(),
        "the plan validator is required but {} does not exist (set SPATULA_SHARED to the \
         directory holding tools/validate-plan)",
        v.display()
    );
    v
}

/// Runs `python3 validate-plan PLAN.json FILES... EXTRA...` on `plan` (the JSON text the binary
/// printed); returns whether it accepted the plan and what it printed. Panics with a clear
/// message when python3 cannot be run.
pub fn validate(test: &str, plan: &str, files: &[PathBuf], extra: &[&str]) -> (bool, String) {
    let v = validator();
    let plan_file = write_spl(test, "plan.json", plan);
    let out = Command::new("python3")
        .arg(&v)
        .arg(&plan_file)
        .args(files)
        .args(extra)
        .output()
        .unwrap_or_else(|e| {
            panic!("the plan validator needs python3, which cannot be run ({e}); install python3")
        });
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if String::from_utf8_lossy(&out.stderr).contains("Traceback") {
        panic!("the plan validator crashed:\n{text}");
    }
    (out.status.success(), text)
}

/// Asserts that the validator accepts `plan`.
pub fn assert_valid(test: &str, plan: &str, files: &[PathBuf], extra: &[&str]) {
    let (ok, text) = validate(test, plan, files, extra);
    assert!(
        ok,
        "validate-plan rejects the plan ({extra:?}):\n{text}\n--- plan\n{plan}"
    );
}

/// One action of a plan with its scheduled times.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Act {
    /// `a1`, ...
    pub id: String,
    /// Operator name.
    pub name: String,
    /// Ground arguments.
    pub args: Vec<String>,
    /// Scheduled start.
    pub start: i64,
    /// Scheduled end.
    pub end: i64,
}

impl Act {
    /// `name(arg, ...)`, for messages.
    pub fn text(&self) -> String {
        format!("{}({})", self.name, self.args.join(", "))
    }

    /// Is this `name(args...)`?
    pub fn is(&self, name: &str, args: &[&str]) -> bool {
        self.name == name
            && self
                .args
                .iter()
                .map(String::as_str)
                .eq(args.iter().copied())
    }
}

/// The actions of a JSON plan, each with its `schedule` times.
pub fn actions(plan: &Value) -> Vec<Act> {
    let sched = &plan["schedule"];
    plan["actions"]
        .as_array()
        .unwrap_or_else(|| panic!("the plan has no `actions` array: {plan}"))
        .iter()
        .map(|a| {
            let id = a["id"].as_str().expect("action id").to_string();
            let at = &sched[&id];
            Act {
                name: a["name"].as_str().expect("action name").to_string(),
                args: a["args"]
                    .as_array()
                    .expect("action args")
                    .iter()
                    .map(|x| x.as_str().expect("argument").to_string())
                    .collect(),
                start: at["start"]
                    .as_i64()
                    .unwrap_or_else(|| panic!("no schedule for {id}")),
                end: at["end"]
                    .as_i64()
                    .unwrap_or_else(|| panic!("no schedule for {id}")),
                id,
            }
        })
        .collect()
}

/// The actions `name(args...)`.
pub fn find<'a>(acts: &'a [Act], name: &str, args: &[&str]) -> Vec<&'a Act> {
    acts.iter().filter(|a| a.is(name, args)).collect()
}

/// The single action `name(args...)`; panics when there is none or several.
pub fn one<'a>(acts: &'a [Act], name: &str, args: &[&str]) -> &'a Act {
    let found = find(acts, name, args);
    assert_eq!(
        found.len(),
        1,
        "expected exactly one {name}({}) in {:?}",
        args.join(", "),
        acts.iter().map(Act::text).collect::<Vec<_>>()
    );
    found[0]
}

/// The `placements` entry of `object`.
pub fn placement<'a>(plan: &'a Value, object: &str) -> &'a Value {
    plan["placements"]
        .as_array()
        .expect("placements")
        .iter()
        .find(|p| p["object"] == object)
        .unwrap_or_else(|| panic!("no placement for {object} in {}", plan["placements"]))
}

/// The objects the plan moved among `among`, sorted.
pub fn moved_among(plan: &Value, among: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = plan["placements"]
        .as_array()
        .expect("placements")
        .iter()
        .filter(|p| p["moved"] == true && among.contains(&p["object"].as_str().unwrap_or("")))
        .map(|p| p["object"].as_str().unwrap_or("").to_string())
        .collect();
    v.sort();
    v
}

/// The JSON text with the value of `"micros"` blanked out (it is the only field that may
/// differ between two runs).
pub fn without_micros(text: &str) -> String {
    let key = "\"micros\":";
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(key) {
        out.push_str(&rest[..i + key.len()]);
        rest = rest[i + key.len()..].trim_start_matches(|c: char| c.is_ascii_digit());
        out.push('_');
    }
    out.push_str(rest);
    out
}

/// Asserts that `stderr` places the error at `file:line:col:`.
pub fn assert_at(stderr: &str, file: &Path, line: u32, col: u32) {
    let want = format!("{}:{line}:{col}:", file.display());
    assert!(
        stderr.contains(&want),
        "expected the error at `{want}`, stderr was:\n{stderr}"
    );
}
