//! The command line itself (clap): `--help` of every command lists its options, `--version`,
//! wrong options and values exit 2 with clap's message, and `plan --svg` to a path it cannot
//! write fails before planning.

use crate::util;

/// Every command, and the options its `--help` must list.
const COMMANDS: &[(&[&str], &[&str])] = &[
    (&[], &["plan", "check", "serve", "sim", "demo", "--version"]),
    (
        &["plan"],
        &["<FILE>...", "--json", "--svg <OUT.svg>", "--timeout-ms <N>"],
    ),
    (&["check"], &["<FILE>...", "--json"]),
    (
        &["serve"],
        &[
            "<FILE>...",
            "--robot <NAME>",
            "--prefix <P>",
            "--units-per-metre <U>",
            "--tolerance <T>",
            "--confirm <N>",
            "--timeout-ms <MS>",
            "--run-ms <MS>",
            "--history-wait-ms <MS>",
        ],
    ),
    (&["sim"], &["perception", "control"]),
    (
        &["sim", "perception"],
        &[
            "<FILE>...",
            "--robot <NAME>",
            "--prefix <P>",
            "--rate <HZ>",
            "--noise-m <M>",
            "--robot-frame",
            "--rounds <N>",
            "--units-per-metre <U>",
        ],
    ),
    (
        &["sim", "control"],
        &[
            "<FILE>...",
            "--robot <NAME>",
            "--prefix <P>",
            "--tick-ms <MS>",
            "--fail <ACTION>",
            "--run-ms <MS>",
        ],
    ),
    (
        &["demo"],
        &[
            "--experiment <EXP>",
            "exp5",
            "--fail <ACTION>",
            "--timeout-ms <MS>",
        ],
    ),
];

#[test]
fn every_command_has_a_help_listing_its_options() {
    for (cmd, options) in COMMANDS {
        let mut args = cmd.to_vec();
        args.push("--help");
        let run = util::spatula(&args);
        assert_eq!(run.code, 0, "{args:?}: {}", run.stderr);
        assert!(run.stderr.is_empty(), "{args:?}: {}", run.stderr);
        let usage = format!("Usage: spatula {}", cmd.join(" "));
        assert!(
            run.stdout.contains(usage.trim_end()),
            "{args:?}:\n{}",
            run.stdout
        );
        for o in *options {
            assert!(
                run.stdout.contains(o),
                "{args:?}: `{o}` is not in the help:\n{}",
                run.stdout
            );
        }
    }
    // `help CMD` says the same as `CMD --help`.
    assert_eq!(
        util::spatula(&["help", "serve"]).stdout,
        util::spatula(&["serve", "--help"]).stdout
    );
}

#[test]
fn the_defaults_shown_are_the_ones_used() {
    let serve = util::spatula(&["serve", "--help"]).stdout;
    let defaults = spatula_ipc::serve::session::SessionConfig::default();
    for (option, default) in [
        ("--confirm", defaults.confirmations.to_string()),
        ("--tolerance", defaults.tolerance.to_string()),
        ("--units-per-metre", defaults.units_per_metre.to_string()),
        (
            "--timeout-ms",
            defaults
                .planning_timeout
                .map_or(0, |d| d.as_millis())
                .to_string(),
        ),
        (
            "--history-wait-ms",
            spatula_ipc::serve::DEFAULT_HISTORY_WAIT
                .as_millis()
                .to_string(),
        ),
    ] {
        let line = serve
            .lines()
            .find(|l| l.trim_start().starts_with(option))
            .unwrap_or_else(|| panic!("no {option} in\n{serve}"));
        assert!(
            line.contains(&format!("[default: {default}]")),
            "{option}: expected the default {default}: {line}"
        );
    }
}

#[test]
fn version() {
    let version = env!("CARGO_PKG_VERSION");
    let run = util::spatula(&["--version"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(run.stdout, format!("spatula {version}\n"));
    // Every command knows it too (clap names it `spatula-plan`, ...).
    for args in [&["plan", "--version"][..], &["sim", "control", "-V"]] {
        let run = util::spatula(args);
        assert_eq!(run.code, 0, "{args:?}: {}", run.stderr);
        let want = format!("spatula-{} {version}\n", args[..args.len() - 1].join("-"));
        assert_eq!(run.stdout, want, "{args:?}");
    }
}

/// Runs `spatula ARGS` and asserts exit 2, nothing on stdout and `message` (clap's) on stderr.
fn refused(args: &[&str], message: &str) {
    let run = util::spatula(args);
    assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
    assert!(run.stdout.is_empty(), "{args:?}: {}", run.stdout);
    assert!(
        run.stderr.starts_with("error: ") && run.stderr.contains(message),
        "{args:?}: expected `{message}`:\n{}",
        run.stderr
    );
}

#[test]
fn unknown_options_and_bad_values_exit_2_with_clap_s_message() {
    let files = util::experiment(1);
    let f: Vec<&str> = files
        .iter()
        .map(|p| p.to_str().expect("utf-8 path"))
        .collect();
    let with = |cmd: &[&'static str], extra: &[&'static str]| -> Vec<&str> {
        let mut a = cmd.to_vec();
        a.extend(&f);
        a.extend(extra);
        a
    };
    refused(
        &with(&["serve"], &["--bogus"]),
        "unexpected argument '--bogus' found",
    );
    refused(
        &with(&["serve"], &["--timeout-ms", "abc"]),
        "invalid value 'abc' for '--timeout-ms <MS>'",
    );
    refused(
        &["demo", "--timeout-ms", "abc"],
        "invalid value 'abc' for '--timeout-ms <MS>'",
    );
    refused(
        &with(&["serve"], &["--confirm", "0"]),
        "invalid value '0' for '--confirm <N>'",
    );
    refused(
        &with(&["serve"], &["--units-per-metre", "-1"]),
        "invalid value '-1' for '--units-per-metre <U>': expected a finite number above 0",
    );
    refused(
        &with(&["sim", "perception"], &["--units-per-metre", "0"]),
        "invalid value '0' for '--units-per-metre <U>'",
    );
    refused(
        &with(&["sim", "perception"], &["--rate", "fast"]),
        "invalid value 'fast' for '--rate <HZ>'",
    );
    refused(
        &with(&["sim", "control"], &["--tick-ms", "5ms"]),
        "invalid value '5ms' for '--tick-ms <MS>'",
    );
    refused(
        &["demo", "--experiment", "exp9"],
        "[possible values: exp1, exp2, exp3, exp4, exp5]",
    );
    refused(&["sim", "camera"], "unrecognized subcommand 'camera'");
    refused(&["check"], "<FILE>...");
}

#[test]
fn plan_svg_to_a_path_it_cannot_write_exits_2_before_planning() {
    let files = util::experiment(1);
    let dir = util::dir("svg_unwritable");
    for bad in [dir.join("no/such/dir/plan.svg"), dir.clone()] {
        let bad = bad.to_str().expect("utf-8 path").to_string();
        let run = util::spatula_on("plan", &files, &["--svg", &bad]);
        assert_eq!(run.code, 2, "{bad}: {}", run.stderr);
        assert!(
            run.stdout.is_empty(),
            "{bad}: a plan was printed:\n{}",
            run.stdout
        );
        assert!(
            run.stderr.contains(&format!("cannot write {bad}")),
            "{bad}: {}",
            run.stderr
        );
    }
    // A path it can write gets the drawing.
    let good = dir.join("plan.svg");
    let run = util::spatula_on("plan", &files, &["--svg", good.to_str().expect("utf-8")]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let svg = std::fs::read_to_string(&good).expect("the drawing");
    assert!(svg.contains("<svg"), "{svg}");
    assert!(run.stdout.starts_with("plan: "), "{}", run.stdout);
}

#[test]
fn plan_svg_is_left_as_it_was_when_nothing_is_drawn() {
    let dir = util::dir("svg_untouched");
    let missing = dir.join("missing.spl");
    let missing = missing.to_str().expect("utf-8 path");
    // A new file is not left behind empty...
    let new = dir.join("new.svg");
    let run = util::spatula(&["plan", missing, "--svg", new.to_str().expect("utf-8")]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(!new.exists(), "an empty {} was left behind", new.display());
    // ...and an existing one is not truncated.
    let old = util::write_raw("svg_untouched", "old.svg", b"<svg>earlier</svg>");
    let run = util::spatula(&["plan", missing, "--svg", old.to_str().expect("utf-8")]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert_eq!(
        std::fs::read_to_string(&old).expect("still there"),
        "<svg>earlier</svg>"
    );
}
