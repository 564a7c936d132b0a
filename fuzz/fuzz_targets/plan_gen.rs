//! Read, check and plan (50 ms limit) on programs written from the examples' vocabulary.
//!
//! Set `SPATULA_FUZZ_PRINT=1` to print each program (to turn an artifact into the text stored
//! under `fuzz/regressions/plan_gen/`).
#![no_main]

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use spatula_fuzz::program::Spl;

static PRINT: LazyLock<bool> = LazyLock::new(|| std::env::var_os("SPATULA_FUZZ_PRINT").is_some());

fuzz_target!(|spl: Spl| {
    let text = spl.text();
    if *PRINT {
        println!("{text}");
    }
    spatula_fuzz::sources::plan_input(text.as_bytes());
});
