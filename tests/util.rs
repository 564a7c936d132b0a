//! Shared helpers: run the `spatula` binary, write temporary `.spl` files, certify every plan
//! with `spatula validate` (and `../shared/tools/validate-plan` as a second opinion when it is
//! there), and read the JSON the binary prints.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// `pick` and `place` of a one-armed robot (resources `arm` and `located(?obj)`), for the
/// small programs the tests write.
pub const PICK_PLACE: &str = "operator pick(?obj, ?loc)
  duration [5, inf)
  uses arm 1
  requires o: on(?obj, ?loc) uses located(?obj) 1
  achieves h: holding(?obj) uses arm 1, located(?obj) 1
  this {overlapped-by, finishes} o
  h met-by this
end
operator place(?obj, ?loc)
  duration [5, inf)
  uses arm 1
  requires h: holding(?obj) uses arm 1, located(?obj) 1
  achieves o: on(?obj, ?loc) uses located(?obj) 1
  this met-by h
  this {starts, overlaps} o
end
";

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

/// `spatula plan --json FILES...`, its exit status and JSON; a plan is certified by
/// `spatula validate` before it is returned.
pub fn plan_json(files: &[PathBuf]) -> (Run, Value) {
    let run = spatula_on("plan", files, &["--json"]);
    let json = run.json();
    if json["status"] == "plan" {
        certify(&run.stdout, files);
    }
    (run, json)
}

/// Asserts that `spatula validate` certifies `plan` (the JSON text) for `files`.
pub fn certify(plan: &str, files: &[PathBuf]) {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let plan_file = write_spl("certify", &format!("plan{n}.json"), plan);
    let mut args: Vec<std::ffi::OsString> = vec!["validate".into(), plan_file.into()];
    args.extend(files.iter().map(|f| f.clone().into_os_string()));
    let run = spatula(&args);
    assert_eq!(
        run.code, 0,
        "spatula validate rejects the plan:\n{}{}\n--- plan\n{plan}",
        run.stdout, run.stderr
    );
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

/// The independent Python plan checker, when it is there (a second opinion, never required).
pub fn second_opinion() -> Option<PathBuf> {
    Some(shared_dir().join("tools/validate-plan")).filter(|v| v.is_file())
}

/// Runs `python3 validate-plan PLAN.json FILES... EXTRA...` when the checker exists; whether it
/// accepted the plan and what it printed.
fn run_second_opinion(
    plan_file: &Path,
    files: &[PathBuf],
    extra: &[&str],
) -> Option<(bool, String)> {
    let v = second_opinion()?;
    let out = Command::new("python3")
        .arg(&v)
        .arg(plan_file)
        .args(files)
        .args(extra)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "{} exists but python3 cannot be run ({e}); install python3",
                v.display()
            )
        });
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if String::from_utf8_lossy(&out.stderr).contains("Traceback") {
        panic!("the second-opinion validator crashed:\n{text}");
    }
    Some((out.status.success(), text))
}

/// The objects `placements` marks as moved on the bounded support they were seen on, goal
/// objects left out (they move because of their goal), sorted.
pub fn moved_observed(plan: &Value) -> Vec<String> {
    let fluents = plan["fluents"].as_array().cloned().unwrap_or_default();
    let on = |f: &Value| (f["args"][0].clone(), f["args"][1].clone());
    let seen: Vec<(Value, Value)> = fluents
        .iter()
        .filter(|f| f["origin"] == "observed")
        .map(on)
        .collect();
    let goal: Vec<Value> = fluents
        .iter()
        .filter(|f| f["origin"] == "goal" && f["predicate"] == "on")
        .map(|f| f["args"][0].clone())
        .collect();
    let mut v: Vec<String> = plan["placements"]
        .as_array()
        .map(|ps| {
            ps.iter()
                .filter(|p| p["moved"] == true && p.get("x1").is_some())
                .filter(|p| seen.contains(&(p["object"].clone(), p["support"].clone())))
                .filter(|p| !goal.contains(&p["object"]))
                .filter_map(|p| p["object"].as_str())
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Checks `plan` (the JSON text the binary printed) with `spatula validate` (always), the extra
/// expectations `--status S` (the outcome is `S`, not a plan) and `--moved a,b` (exactly these
/// observed objects are re-placed) as plain assertions on the JSON, and with the Python checker
/// as a second opinion when it exists. Returns whether all accept the plan and what they said.
pub fn validate(test: &str, plan: &str, files: &[PathBuf], extra: &[&str]) -> (bool, String) {
    let plan_file = write_spl(test, "plan.json", plan);
    let json: Value = serde_json::from_str(plan)
        .unwrap_or_else(|e| panic!("the plan to validate is not JSON ({e}):\n{plan}"));
    let mut ok = true;
    let mut text = String::new();
    let value = |name: &str| {
        extra.iter().position(|a| *a == name).map(|i| {
            extra
                .get(i + 1)
                .copied()
                .unwrap_or_else(|| panic!("{name} needs a value"))
        })
    };
    if let Some(status) = value("--status").filter(|s| *s != "plan") {
        assert_eq!(
            json["status"], status,
            "expected the outcome `{status}`: {plan}"
        );
        text.push_str(&format!("ok: status {status}\n"));
    } else {
        let mut args: Vec<std::ffi::OsString> = vec!["validate".into(), plan_file.clone().into()];
        args.extend(files.iter().map(|f| f.clone().into_os_string()));
        let run = spatula(&args);
        assert!(
            run.code == 0 || run.code == 1,
            "spatula validate must certify or reject, not exit {}:\n{}{}",
            run.code,
            run.stdout,
            run.stderr
        );
        ok &= run.code == 0;
        text.push_str(&format!("spatula validate:\n{}{}", run.stdout, run.stderr));
        if let Some(moved) = value("--moved") {
            let mut want: Vec<String> = moved
                .split(',')
                .filter(|x| !x.is_empty())
                .map(String::from)
                .collect();
            want.sort();
            let got = moved_observed(&json);
            if got != want {
                ok = false;
                text.push_str(&format!("the plan re-places {got:?}, expected {want:?}\n"));
            }
        }
    }
    if let Some((theirs, said)) = run_second_opinion(&plan_file, files, extra) {
        ok &= theirs;
        text.push_str(&format!("validate-plan (second opinion):\n{said}"));
    }
    (ok, text)
}

/// Asserts that `spatula validate` (and the second opinion, when there) accepts `plan`.
pub fn assert_valid(test: &str, plan: &str, files: &[PathBuf], extra: &[&str]) {
    let (ok, text) = validate(test, plan, files, extra);
    assert!(
        ok,
        "the plan is rejected ({extra:?}):\n{text}\n--- plan\n{plan}"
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
