//! Spatula's integration tests: the `spatula` binary run as a user runs it. One module per
//! concern; shared helpers in `util.rs`. Run with `cargo test --test integration`.

// The paper's five experiments: plans accepted by validate-plan, their shape, `check`, determinism.
mod experiments;
// Infeasible problems and the time limit: exit statuses and the JSON outcome.
mod outcomes;
// Wrong input: exit 2 with `file:line:col:` and what was expected; no panics on mutated input.
mod bad_input;
// The paper's worked examples (Sections II-C and III-A) through `check` and `plan`.
mod paper;
// Helpers: run the binary, temporary files, the independent plan validator.
mod util;
