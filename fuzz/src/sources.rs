//! What the `read`, `plan` and `plan_gen` fuzz targets do with one input, shared with their
//! regression tests (`core/tests/fuzz_regressions.rs` includes this file), so a stored input is
//! replayed exactly as the fuzzer ran it.
//!
//! An input is 1 to 3 sources separated by the byte `0xff`, which never occurs in UTF-8 text:
//! a seed made of example files stays readable, and bytes that are not UTF-8 still reach the
//! reader (any `0xff` past the second, and every other invalid byte).

use std::time::Duration;

use spatula_core::check::check;
use spatula_core::lang::{read, LangError, Source};
use spatula_core::model::Program;
use spatula_core::plan::output::json;
use spatula_core::plan::{plan, Options};

/// The byte between two sources of an input.
pub const SEPARATOR: u8 = 0xff;

/// The names the sources of an input get, in order (at most three sources).
pub const SOURCE_NAMES: [&str; 3] = ["a.spl", "b.spl", "c.spl"];

/// The planner's time limit in the `plan` targets.
pub const PLAN_TIME_LIMIT: Duration = Duration::from_millis(50);

/// Splits `data` at its first two separators into sources (bytes that are not UTF-8 are the
/// reader's error, as for a file).
pub fn sources(data: &[u8]) -> Result<Vec<Source>, LangError> {
    data.splitn(SOURCE_NAMES.len(), |&b| b == SEPARATOR)
        .zip(SOURCE_NAMES)
        .map(|(part, name)| Source::from_bytes(name, part.to_vec()))
        .collect()
}

/// The `read` target: reads the sources of `data` as one program. Any `Ok` or `Err` is fine;
/// a panic is the finding.
pub fn read_input(data: &[u8]) -> Result<Program, LangError> {
    let program = read(&sources(data)?);
    if let Err(e) = &program {
        // The error must render (it is what the user sees).
        let _ = e.to_string();
    }
    program
}

/// The `plan` target: reads `data`, and when it is a program, checks it and plans for it under
/// [`PLAN_TIME_LIMIT`], then renders the report as the CLI's JSON.
pub fn plan_input(data: &[u8]) {
    if let Ok(program) = read_input(data) {
        plan_program(&program);
    }
}

/// `spatula check` and `spatula plan --json` on a program, under [`PLAN_TIME_LIMIT`].
pub fn plan_program(program: &Program) {
    let options = Options {
        timeout: Some(PLAN_TIME_LIMIT),
        ..Options::default()
    };
    let _ = check(program, &options.budget(std::time::Instant::now(), None));
    let report = plan(program, &options);
    let _ = json::report(&report).to_string();
}
