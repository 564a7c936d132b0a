//! The bridge's shell snippets in `README.md` and `bridge-zenoh/README.md` (the ```sh blocks):
//! every `spatula-bridge` line parses with the bridge's own command line, every
//! `spatula-monitor` line with the monitor's (a trailing `&` dropped), and every
//! `python3 bridge-zenoh/tests/python/monitor.py` line uses only options the monitor declares.
//! (The other snippets are the root package's `tests/snippets.rs`. Neither runs these two: they
//! name a robot's address on another network.)

use std::path::{Path, PathBuf};

use clap::Parser;
use spatula_bridge_zenoh::monitor::MonitorConfig;
use spatula_bridge_zenoh::BridgeConfig;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from(".."), Path::to_path_buf)
}

/// The command lines of the ```sh blocks: continuations joined, comments dropped.
fn command_lines(text: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut inside = false;
    let mut pending = String::new();
    for raw in text.lines() {
        let line = raw.trim_end();
        if let Some(kind) = line.strip_prefix("```") {
            inside = !inside && kind.trim() == "sh";
            continue;
        }
        if !inside {
            continue;
        }
        let code = match line.find(" #") {
            Some(k) => &line[..k],
            None if line.trim_start().starts_with('#') => "",
            None => line,
        }
        .trim();
        let (code, continues) = match code.strip_suffix('\\') {
            Some(c) => (c.trim(), true),
            None => (code, false),
        };
        if !code.is_empty() {
            if !pending.is_empty() {
                pending.push(' ');
            }
            pending.push_str(code);
        }
        if !continues && !pending.is_empty() {
            lines.push(std::mem::take(&mut pending));
        }
    }
    lines
}

#[test]
fn snippets_of_the_bridge_parse_with_its_command_line_and_the_monitors() {
    let monitor = std::fs::read_to_string(root().join("bridge-zenoh/tests/python/monitor.py"))
        .expect("the monitor");
    let mut bridge_lines = 0;
    let mut monitor_lines = 0;
    let mut web_monitor_lines = 0;
    for doc in ["README.md", "bridge-zenoh/README.md"] {
        let text = std::fs::read_to_string(root().join(doc)).expect("the README");
        for line in command_lines(&text) {
            let words: Vec<&str> = line.split_whitespace().collect();
            let Some(first) = words.first() else { continue };
            if first.ends_with("spatula-bridge") {
                bridge_lines += 1;
                // The files are named from the repository's root, as the README runs them.
                if let Err(e) = BridgeConfig::try_parse_from(&words) {
                    panic!("{doc}: `{line}` does not parse:\n{e}");
                }
            } else if first.ends_with("spatula-monitor") {
                web_monitor_lines += 1;
                let args: Vec<&str> = words.iter().copied().filter(|w| *w != "&").collect();
                if let Err(e) = MonitorConfig::try_parse_from(&args) {
                    panic!("{doc}: `{line}` does not parse:\n{e}");
                }
            } else if line.starts_with("python3 bridge-zenoh/tests/python/monitor.py") {
                monitor_lines += 1;
                for option in words.iter().filter(|w| w.starts_with("--")) {
                    let declared = format!("add_argument(\"{option}\"");
                    assert!(
                        monitor.contains(&declared),
                        "{doc}: `{line}`: the monitor has no {option}"
                    );
                }
            }
        }
    }
    assert!(bridge_lines >= 2, "{bridge_lines} spatula-bridge lines");
    assert!(monitor_lines >= 2, "{monitor_lines} monitor lines");
    assert!(
        web_monitor_lines >= 2,
        "{web_monitor_lines} spatula-monitor lines"
    );
}
