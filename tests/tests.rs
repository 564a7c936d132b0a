//! Spatula's integration tests: the `spatula` binary run as a user runs it. One module per
//! concern; shared helpers in `util.rs`. Run with `cargo test --test integration`.

// The paper's five experiments: plans certified by `spatula validate`, their shape, `check`, determinism.
mod experiments;
// Infeasible problems and the time limit: exit statuses and the JSON outcome.
mod outcomes;
// Wrong input: exit 2 with `file:line:col:` and what was expected; no panics on mutated input.
mod bad_input;
// The paper's worked examples (Sections II-C and III-A) through `check` and `plan`.
mod paper;
// Helpers: run the binary, temporary files, the independent plan validator.
mod util;
// An explanation is minimal: each of its lines is needed (shared by outcomes and properties).
mod minimal;
// Cross-process helpers: child processes, a bus guard per test, the test process as a peer.
mod ipc_util;
// An observation stream to a plan: kept while observations agree, redone on a confirmed move.
mod ipc_stream;
// Bad messages to the planner: refused, counted and named; good ones still plan.
mod ipc_bad_messages;
// A badly behaved peer: feedback for plans never issued, times from the future, goal floods.
mod ipc_abuse;
// Planning runs under pressure: bursts planned once; runs cancelled, published, timed out.
mod ipc_planning;
// Processes with nothing to do sleep; late joiners still get the latched plan and status.
mod ipc_idle;
// The planning thread's own scheduling: SCHED_FIFO and a CPU, or a clear refusal.
mod ipc_sched;
// A flood of bad messages: each counted, logged at a bounded rate with a summary.
mod ipc_flood;
// Messages lost in transport (a flood faster than the buffer): counted from sequence gaps.
mod ipc_drops;
// A restarted control resumes at the first action not done.
mod ipc_resume;
// Processes that die and come back: perception killed and restarted; serve over stale resources.
mod ipc_restart;
// The three robot processes: an action failure replans; `spatula demo` sets the table.
mod ipc_failure;
// The robot survives its own processes: twin planners, a dead control, clean exits (issue 25).
mod ipc_survival;
// Fault injection: each robot process killed at every action boundary and within every
// action, restarted at once and after a second; the simulated robot's record is the oracle.
mod ipc_faults;
// The Python client (tests/python/client.py) against the Rust planner.
mod ipc_python;
// The flight recorder: a recorded demo read by Foxglove's reader, replayed, cut by SIGKILL.
mod ipc_record;
// Transit placements: objects put down on a table to be picked up again, certified.
mod transit;
/// Transit placements against a brute force on small tables.
mod transit_brute;
// The scaling family: every object moves, the tray once, accepted by the checker.
mod scaling;
// The command line (clap): `--help` of every command, `--version`, wrong options exit 2, `--svg`.
mod cli;
// The certificate (spatula-validate) on the planner's plans, and on plans broken by hand.
mod certificate;
// `spatula validate`: exit statuses, one line per violation, `--json`.
mod validate_cli;
// Planner properties over generated problems: certified plans, honest time-outs, determinism.
mod properties;
// One test per bug fixed so far, named for the bug (and where the others are).
mod regression;
// The program docs/language.md builds, block by block: checked and planned as the page says.
mod docs;
// Every shell snippet of the READMEs and docs/: run (plan, check, validate), or held to `--help`.
/// Groups (several place settings per support): what the reader refuses, with file:line.
mod groups;
mod snippets;
