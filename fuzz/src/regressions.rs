//! Replays the inputs stored under `fuzz/regressions/<target>/` (every file but `README.md`),
//! for the regression tests of the normal suite (`core/tests/fuzz_regressions.rs`,
//! `ipc/tests/fuzz_regressions.rs` include this file).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// The folder of `target`'s stored inputs (every crate of the repository is a sibling of
/// `fuzz/`).
pub fn folder(target: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions")
        .join(target)
}

/// Runs `run` on every stored input of `target`, each on its own so that one panic does not
/// hide the others, and returns how many ran (none when the target has no folder: it found
/// nothing).
///
/// # Panics
/// When `fuzz/regressions/` is not there or a folder cannot be read, or when `run` panicked on
/// some input (naming each).
pub fn replay(target: &str, run: impl Fn(&[u8])) -> usize {
    let dir = folder(target);
    let root = folder("README.md");
    assert!(root.is_file(), "{} is missing", root.display());
    if !dir.exists() {
        return 0;
    }
    let entries =
        std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()));
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    paths.sort();
    let failed: Vec<String> = paths
        .iter()
        .filter(|p| {
            let data = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            catch_unwind(AssertUnwindSafe(|| run(&data))).is_err()
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(failed.is_empty(), "panicked on {failed:?}");
    paths.len()
}
