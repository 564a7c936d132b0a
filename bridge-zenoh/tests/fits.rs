//! A domain the robot messages cannot carry is refused at start, the same way by the planner
//! (`spatula serve`) and by the bridge: exit 2, naming the file and line of each declaration at
//! fault (both check through `spatula_ipc::fits::check`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use spatula_ipc::limits::{MAX_ARGS, MAX_OBJECTS, NAME_LEN};
use spatula_ipc::services::{remove_shm_files, unique_prefix};

const DOMAIN: &str = "horizon 1000\nspace 1000\nresource arm = 1\n\
                      concept table support\nconcept cup\n\
                      object table1 : table at [0,800] x [0,100]\n";

/// `domain.spl` (above: table1 is declared on line 6) and `problem.spl` (`problem`) in a fresh
/// directory.
fn files(test: &str, problem: &str) -> Vec<PathBuf> {
    let dir =
        std::env::temp_dir().join(format!("spatula-bridge-fits-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).expect("write");
        p
    };
    vec![write("domain.spl", DOMAIN), write("problem.spl", problem)]
}

/// Runs `program ARGS` to its end (killed after 30 s: a refused domain ends at once).
fn run(program: &Path, args: &[String]) -> Output {
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", program.display()));
    let until = Instant::now() + Duration::from_secs(30);
    while child.try_wait().ok().flatten().is_none() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait_with_output().expect("output")
}

/// Runs `spatula serve` and `spatula-bridge` on `files`; asserts that each exits 2 with every
/// `expected` line (`FILE:LINE:COL: ...`) on stderr, and that both say the same.
fn both_refuse(files: &[PathBuf], expected: &[(&Path, u32, &str)]) {
    let prefix = unique_prefix("fits");
    let mut args: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    args.extend([
        "--robot".into(),
        "fits".into(),
        "--prefix".into(),
        prefix.clone(),
    ]);
    let mut serve_args = vec!["serve".to_string()];
    serve_args.extend(args.iter().cloned());
    let mut messages = Vec::new();
    for (name, program, args) in [
        ("serve", common::spatula_bin(), serve_args),
        ("bridge", common::bridge_bin(), args),
    ] {
        let out = run(&program, &args);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        for (file, line, what) in expected {
            let at = format!("{}:{line}:", file.display());
            assert!(
                stderr.lines().any(|l| l.contains(&at) && l.contains(what)),
                "{name}: expected `{at} ... {what}` in:\n{stderr}"
            );
        }
        messages.push(
            stderr
                .lines()
                .filter(|l| l.contains(".spl:"))
                .map(str::to_string)
                .collect::<Vec<_>>(),
        );
    }
    let _ = remove_shm_files(&prefix);
    assert_eq!(
        messages[0], messages[1],
        "serve and the bridge say different things"
    );
}

#[test]
fn a_name_longer_than_a_message_carries_is_refused_by_both() {
    let long = "c".repeat(NAME_LEN + 1);
    let f = files("name", &format!("object cup1 : cup\nobject {long} : cup\n"));
    both_refuse(
        &f,
        &[(
            &f[1],
            2,
            &format!("object `{long}` is {} bytes long", NAME_LEN + 1),
        )],
    );
}

#[test]
fn more_objects_on_a_support_than_an_observation_carries_are_refused_by_both() {
    let n = MAX_OBJECTS + 1;
    let problem: String = (0..n)
        .map(|i| {
            // A layout holds one object of each concept per support.
            format!(
                "concept k{i}\nobject c{i} : k{i}\n\
                 fluent f{i}: on(c{i}, table1) [[0,0],[1,inf)] at [{x},{}] x [0,5]\n",
                20 * i + 5,
                x = 20 * i
            )
        })
        .collect();
    let f = files("crowded", &problem);
    both_refuse(
        &f,
        &[(&f[0], 6, &format!("support `table1` has {n} objects"))],
    );
}

#[test]
fn predicates_and_operators_with_more_arguments_than_a_message_carries_are_refused_by_both() {
    let n = MAX_ARGS + 1;
    let vars: Vec<String> = (0..n).map(|i| format!("?a{i}")).collect();
    let cups = vec!["cup1"; n].join(", ");
    let f = files(
        "arity",
        &format!(
            "object cup1 : cup\noperator wipe({})\n  duration [1, inf)\nend\ngoal g: clean({cups})\n",
            vars.join(", ")
        ),
    );
    both_refuse(
        &f,
        &[
            (&f[1], 2, &format!("operator `wipe` has {n} parameters")),
            (&f[1], 5, &format!("predicate `clean` has {n} arguments")),
        ],
    );
}
