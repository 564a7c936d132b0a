//! An explanation of a failure as the user reads it: text under the reason, or JSON.

use serde_json::{json, Value};
use spatula_core::explain::Explanation;

/// The lines, each with its place and its part, under a heading.
pub fn text(e: &Explanation) -> String {
    use std::fmt::Write;
    if e.lines.is_empty() {
        return String::new();
    }
    let mut s = String::from(if e.proven {
        "because these lines cannot hold together (drop any one and the reason goes):\n"
    } else {
        "because of these lines (time ran out before each was tried: some may play no part):\n"
    });
    for l in &e.lines {
        let _ = writeln!(s, "  {}:{}: {}\n      {}", l.file, l.line, l.text, l.role);
    }
    s
}

/// `[{"file", "line", "text", "role"}, ...]`.
pub fn json(e: &Explanation) -> Value {
    e.lines
        .iter()
        .map(|l| json!({"file": l.file, "line": l.line, "text": l.text, "role": l.role}))
        .collect()
}
