//! Every shell snippet of the READMEs and `docs/` is tested, so that none drifts from the
//! program: the ```sh blocks of `README.md`, `bridge-zenoh/README.md` and `docs/*.md`, and the
//! `$ ` lines of their ```text blocks.
//!
//! - `spatula plan`, `check` and `validate` lines are run as written (through `sh`, in a
//!   directory of their own where `target/release/spatula` and `spatula` are this build's
//!   binary and `examples/` the repository's), and must not end in bad input;
//! - other `spatula` lines (`serve`, `sim`, `demo`: they run until stopped) must name a command
//!   whose `--help` lists every option they use; `cargo run --release -- ARGS` is `spatula ARGS`;
//! - `cargo` lines must name packages, examples and benches that exist;
//! - `target/release/examples/NAME` lines: the example exists and declares every option used;
//! - `spatula-bridge`, `spatula-monitor` and `python3 bridge-zenoh/...` lines are parsed by the
//!   bridge's own tests (`bridge-zenoh/tests/snippets.rs`: the bridge's and the monitor's
//!   parsers, the Python monitor's `argparse` options);
//! - anything else fails this test, until it is tested or listed in [`NOT_TESTED`] with why.
//!
//! The README's Python subscriber is `bridge-zenoh/tests/python/subscriber.py`, checked
//! identical and run by the bridge's tests.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util;

/// Snippet lines that are not tested, by their start, and why.
const NOT_TESTED: [(&str, &str); 0] = [];

/// The documents whose snippets are tested.
fn documents() -> Vec<PathBuf> {
    let root = util::root();
    let mut docs = vec![root.join("README.md"), root.join("bridge-zenoh/README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "md"))
                .collect()
        })
        .unwrap_or_default();
    pages.sort();
    docs.extend(pages);
    docs
}

/// The command lines of a document's shell snippets: continuations joined, comments and blank
/// lines dropped; with the line number where each starts.
fn command_lines(text: &str) -> Vec<(usize, String)> {
    let mut lines = Vec::new();
    let mut fence: Option<&str> = None;
    let mut pending: Option<(usize, String)> = None;
    for (i, raw) in text.lines().enumerate() {
        let trimmed = raw.trim_end();
        if let Some(kind) = trimmed.strip_prefix("```") {
            fence = match fence {
                None => Some(kind.trim()),
                Some(_) => None,
            };
            continue;
        }
        let line = match fence {
            Some("sh") => trimmed,
            Some("text") => match trimmed.strip_prefix("$ ") {
                Some(l) => l,
                None => continue,
            },
            _ => continue,
        };
        // A comment after the command, or a whole-line comment.
        let code = match line.find(" #") {
            Some(k) => &line[..k],
            None if line.trim_start().starts_with('#') => "",
            None => line,
        }
        .trim();
        let (joined, continues) = match code.strip_suffix('\\') {
            Some(c) => (c.trim(), true),
            None => (code, false),
        };
        let entry = pending.get_or_insert_with(|| (i + 1, String::new()));
        if !joined.is_empty() {
            if !entry.1.is_empty() {
                entry.1.push(' ');
            }
            entry.1.push_str(joined);
        }
        if !continues {
            if let Some((n, l)) = pending.take() {
                if !l.is_empty() {
                    lines.push((n, l));
                }
            }
        }
    }
    lines
}

/// The `--options` of a command line.
fn options(words: &[&str]) -> Vec<String> {
    words
        .iter()
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .map(|w| w.split('=').next().unwrap_or(w).to_string())
        .collect()
}

/// A directory where the snippets run: the binary as `target/release/spatula` and `spatula`,
/// the repository's `examples/`.
fn sandbox() -> PathBuf {
    let dir = util::dir("snippets");
    let bin = dir.join("target/release");
    std::fs::create_dir_all(&bin).unwrap_or_else(|e| panic!("{}: {e}", bin.display()));
    let link = |from: &Path, to: &Path| {
        let _ = std::fs::remove_file(to);
        std::os::unix::fs::symlink(from, to)
            .unwrap_or_else(|e| panic!("{} -> {}: {e}", to.display(), from.display()));
    };
    link(Path::new(util::BIN), &bin.join("spatula"));
    link(&util::root().join("examples"), &dir.join("examples"));
    dir
}

/// Runs a `plan`, `check` or `validate` line as written.
fn run(line: &str, dir: &Path) -> Result<(), String> {
    let path = format!(
        "{}:{}",
        dir.join("target/release").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("sh")
        .args(["-e", "-c", line])
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .map_err(|e| format!("cannot run sh: {e}"))?;
    let code = out.status.code();
    // 0: done; 1: a proven "no" (check's faults, no plan); 2: bad input; 3: a limit.
    if matches!(code, Some(0) | Some(1)) {
        Ok(())
    } else {
        Err(format!(
            "exit {code:?}\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

/// A `spatula` command that runs until stopped: its `--help` must list every option used.
fn parses(args: &[&str]) -> Result<(), String> {
    let command: Vec<&str> = args
        .iter()
        .take_while(|a| !a.starts_with('-') && !a.contains('.') && !a.contains('/'))
        .copied()
        .collect();
    if command.is_empty() {
        return Err("no command".into());
    }
    let mut help_args = command.clone();
    help_args.push("--help");
    let help = util::spatula(&help_args);
    if help.code != 0 {
        return Err(format!(
            "`spatula {}` fails: {}",
            help_args.join(" "),
            help.stderr
        ));
    }
    let unknown: Vec<String> = options(args)
        .into_iter()
        .filter(|o| !help.stdout.contains(o.as_str()))
        .collect();
    if unknown.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "`spatula {}` has no {}",
            command.join(" "),
            unknown.join(", ")
        ))
    }
}

/// The workspace's packages: (name, directory).
fn packages() -> Vec<(String, PathBuf)> {
    let root = util::root();
    let mut dirs = vec![root.clone()];
    if let Ok(entries) = std::fs::read_dir(&root) {
        dirs.extend(entries.filter_map(|e| e.ok().map(|e| e.path())));
    }
    dirs.into_iter()
        .filter_map(|d| {
            let manifest = std::fs::read_to_string(d.join("Cargo.toml")).ok()?;
            let package = manifest.split("[package]").nth(1)?;
            let name = package
                .lines()
                .find_map(|l| l.trim().strip_prefix("name = "))?
                .trim_matches('"')
                .to_string();
            Some((name, d))
        })
        .collect()
}

/// A `cargo` line: the packages, examples and benches it names exist.
fn cargo(words: &[&str]) -> Result<(), String> {
    let (words, after) = match words.iter().position(|w| *w == "--") {
        Some(k) => (&words[..k], Some(&words[k + 1..])),
        None => (words, None),
    };
    let packages = packages();
    let value = |flag: &str| {
        words
            .iter()
            .position(|w| *w == flag)
            .and_then(|k| words.get(k + 1))
            .copied()
    };
    let dir = match value("-p") {
        Some(p) => packages
            .iter()
            .find(|(n, _)| n == p)
            .map(|(_, d)| d.clone())
            .ok_or_else(|| format!("no package {p}"))?,
        None => util::root(),
    };
    if let Some(e) = value("--example") {
        let file = dir.join("examples").join(format!("{e}.rs"));
        if !file.is_file() {
            return Err(format!("no example {}", file.display()));
        }
    }
    if let Some(b) = value("--bench") {
        let file = dir.join("benches").join(format!("{b}.rs"));
        if !file.is_file() {
            return Err(format!("no bench {}", file.display()));
        }
    }
    match (words.get(1), after) {
        // `cargo run --release -- ARGS`: the binary's arguments.
        (Some(&"run"), Some(args)) if value("--example").is_none() => parses(args),
        _ => Ok(()),
    }
}

/// A `target/release/examples/NAME` line: the example exists and declares every option.
fn example(name: &str, words: &[&str]) -> Result<(), String> {
    let file = util::root().join("examples").join(format!("{name}.rs"));
    let source = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    let missing: Vec<String> = options(words)
        .into_iter()
        .filter(|o| {
            let field = o.trim_start_matches('-').replace('-', "_");
            !source.contains(&format!("    {field}: "))
        })
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} declares no {}",
            file.display(),
            missing.join(", ")
        ))
    }
}

/// Checks one command line; `Ok(false)` when it is another test's.
fn check(line: &str, dir: &Path) -> Result<bool, String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let first = words.first().copied().unwrap_or("");
    if first.ends_with("spatula-bridge")
        || first.ends_with("spatula-monitor")
        || line.starts_with("python3 bridge-zenoh/")
    {
        return Ok(false); // bridge-zenoh/tests/snippets.rs
    }
    if let Some((_, why)) = NOT_TESTED.iter().find(|(start, _)| line.starts_with(start)) {
        eprintln!("not tested ({why}): {line}");
        return Ok(true);
    }
    if first == "spatula" || first == "target/release/spatula" {
        return match words.get(1) {
            Some(&("plan" | "check" | "validate")) => run(line, dir),
            _ => parses(&words[1..]),
        }
        .map(|()| true);
    }
    if first == "cargo" {
        return cargo(&words).map(|()| true);
    }
    if let Some(name) = first.strip_prefix("target/release/examples/") {
        return example(name, &words[1..]).map(|()| true);
    }
    Err("not a kind of snippet this test knows: test it, or list it in NOT_TESTED".into())
}

#[test]
fn snippets_every_shell_snippet_of_the_docs_runs_or_parses() {
    let dir = sandbox();
    let mut failures = Vec::new();
    let mut tested = 0;
    for doc in documents() {
        let text =
            std::fs::read_to_string(&doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
        for (n, line) in command_lines(&text) {
            match check(&line, &dir) {
                Ok(true) => tested += 1,
                Ok(false) => {}
                Err(why) => failures.push(format!("{}:{n}: {line}\n  {why}", doc.display())),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(tested >= 8, "only {tested} snippet lines found");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn snippets_lines_are_read_as_a_shell_reads_them() {
    let text = "```sh\n# a comment\ntarget/release/spatula plan a.spl \\\n    --json   # why\n\
                cargo test --workspace\n```\n```text\n$ spatula check a.spl\noutput\n```\n\
                ```json\n{}\n```\n";
    assert_eq!(
        command_lines(text),
        [
            (3, "target/release/spatula plan a.spl --json".to_string()),
            (5, "cargo test --workspace".to_string()),
            (8, "spatula check a.spl".to_string()),
        ]
    );
}
