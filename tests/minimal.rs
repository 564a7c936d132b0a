//! An explanation is minimal: the program that is left of it fails for the same reason, and
//! without any one of its lines plans or fails for another reason. Checked through the binary,
//! for the hand-written infeasible problems (`outcomes.rs`) and generated ones
//! (`properties.rs`).

use serde_json::Value;

use crate::util;

/// `plan --json --explain-ms 0` on one file with `text`: exit status and JSON.
fn plan_text(test: &str, name: &str, text: &str) -> (i32, Value) {
    let file = util::write_spl(test, name, text);
    let run = util::spatula_on(
        "plan",
        std::slice::from_ref(&file),
        &["--json", "--explain-ms", "0"],
    );
    let json = run.json();
    (run.code, json)
}

/// What is left of a line of a program when an explanation drops it: nothing for a line that
/// may be a reason, a lifted capacity for a resource, a movable concept for a fixed one; the
/// line itself for the program's vocabulary.
fn dropped(line: &str) -> Option<String> {
    let t = line.trim();
    let word = t.split_whitespace().next().unwrap_or_default();
    match word {
        "resource" => Some(format!(
            "{}= 1000000",
            t.split('=').next().unwrap_or_default()
        )),
        "concept" => Some(t.replace(" fixed", "")),
        "horizon" | "size" | "spatial" | "fluent" | "goal" | "constraint" => None,
        _ => Some(line.to_string()),
    }
}

/// Does `text` contain `word` as a whole word?
pub fn has_word(text: &str, word: &str) -> bool {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .any(|w| w == word)
}

/// The program `source` keeps of the explanation's lines `numbers` (from 1), without line
/// `without`: every line that may be a reason (`docs/cli.md`) and is not kept goes; a fact
/// that the explanation's other lines name stays as a bare atom.
fn left(source: &str, numbers: &[usize], without: Option<usize>) -> String {
    let lines: Vec<&str> = source.lines().collect();
    let named: Vec<&str> = numbers.iter().map(|&n| lines[n - 1]).collect();
    let mut out = String::new();
    for (i, line) in lines.iter().enumerate() {
        let kept = numbers.contains(&(i + 1)) && without != Some(i + 1);
        let label = line
            .trim()
            .strip_prefix("fluent ")
            .and_then(|l| l.split(':').next());
        let bare = label
            .filter(|l| {
                named
                    .iter()
                    .any(|n| !n.starts_with("fluent") && has_word(n, l))
            })
            .and_then(|_| line.find(')').map(|end| line[..=end].to_string()));
        if let Some(l) = if kept {
            Some(line.to_string())
        } else {
            bare.or_else(|| dropped(line))
        } {
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}

/// Asserts that the explanation of `json` (an infeasible outcome of planning `source`) is
/// minimal: what is left of the program fails alike; without any one of its lines it plans,
/// or fails for another reason. Returns the explanation's line numbers.
pub fn assert_minimal(test: &str, source: &str, json: &Value) -> Vec<usize> {
    let reason = &json["reason"];
    let numbers: Vec<usize> = json["explanation"]
        .as_array()
        .expect("an explanation")
        .iter()
        .map(|e| e["line"].as_u64().expect("a line number") as usize)
        .collect();
    let (code, j) = plan_text(test, "left.spl", &left(source, &numbers, None));
    assert_eq!(
        (code, &j["reason"]),
        (1, reason),
        "what is left fails alike: {j}\n{source}"
    );
    let lines: Vec<&str> = source.lines().collect();
    for &n in &numbers {
        let name = format!("left-without-{n}.spl");
        let (code, j) = plan_text(test, &name, &left(source, &numbers, Some(n)));
        assert!(
            code == 0 || (code == 1 && &j["reason"] != reason),
            "line {n} ({}) is needed: without it what is left plans or fails otherwise, not {j}\n{source}",
            lines[n - 1]
        );
    }
    numbers
}
