//! Running an interpreter: whether it has the pinned packages, and a command's output as text.

use std::path::Path;
use std::process::{Command, Output};

/// A one-line Python program that exits 0 when every `name==version` argument is installed at that
/// version, and otherwise prints which one is not.
const CHECK: &str = "import sys, importlib.metadata as m
bad = []
for req in sys.argv[1:]:
    name, want = req.split('==')
    try:
        got = m.version(name)
    except m.PackageNotFoundError:
        bad.append(f'{name} is not installed')
        continue
    if got != want:
        bad.append(f'{name} is {got}, not {want}')
print('; '.join(bad))
sys.exit(1 if bad else 0)";

/// Ok when `python` has every pin at its version; otherwise what is missing.
pub fn has_packages(python: &Path) -> Result<(), String> {
    let out = Command::new(python)
        .arg("-c")
        .arg(CHECK)
        .args(crate::requirements())
        .output()
        .map_err(|e| format!("cannot run it: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(text(&out))
    }
}

/// What a command printed (stdout then stderr), trimmed to its last lines.
pub fn text(out: &Output) -> String {
    const LAST: usize = 20;
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = all.trim().lines().collect();
    lines[lines.len().saturating_sub(LAST)..].join("\n")
}
