//! Read, check and plan (50 ms limit) on programs written from the examples' vocabulary.
//!
//! With `SPATULA_FUZZ_WRITE=FILE` each program is also written to FILE (to turn an artifact
//! into the text stored under `fuzz/regressions/plan_gen/`).
#![no_main]

use std::path::PathBuf;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use spatula_fuzz::program::Spl;

static WRITE: LazyLock<Option<PathBuf>> =
    LazyLock::new(|| std::env::var_os("SPATULA_FUZZ_WRITE").map(PathBuf::from));

fuzz_target!(|spl: Spl| {
    let text = spl.text();
    if let Some(path) = &*WRITE {
        if let Err(e) = std::fs::write(path, &text) {
            eprintln!("cannot write {}: {e}", path.display());
        }
    }
    spatula_fuzz::sources::plan_input(text.as_bytes());
});
