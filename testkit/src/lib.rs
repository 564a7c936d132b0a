//! Spatula's test kit (dev-only, never published): what the tests need from outside the
//! repository, set up by the test command itself.
//!
//! One job today: [`python()`] gives a Python interpreter that has the pinned [`PACKAGES`] of the
//! interop tests (the `iceoryx2`, `eclipse-zenoh`, `mcap` and `jsonschema` wheels), so `cargo test --workspace` passes
//! on a machine with only Python 3 and pip. On first use it creates a virtual environment under
//! the workspace's target directory (`target/py-venv`) and installs the pins into it; later runs,
//! and other test binaries running at the same time, reuse it.
//!
//! ```no_run
//! let python = spatula_testkit::python().unwrap_or_else(|e| panic!("{e}"));
//! let status = std::process::Command::new(python).args(["-c", "import zenoh"]).status();
//! ```
//!
//! `SPATULA_PYTHON=/path/to/python` uses that interpreter instead (it must have the pins).
//! When the environment cannot be made, the [`PythonError`] says what is missing and the command
//! that installs it; tests fail with it rather than skip.

#![warn(missing_docs)]

mod error;
mod probe;
mod venv;

use std::path::PathBuf;
use std::sync::OnceLock;

pub use error::PythonError;

/// The Python packages the interop tests need, pinned: `iceoryx2` and `eclipse-zenoh` to the
/// versions of the Rust crates (`iceoryx2` refuses services of another version; the Zenoh wire
/// protocol follows the release); `mcap` (Foxglove's reader, not ours), `jsonschema` and
/// `foxglove-schemas-protobuf` (Foxglove's published message definitions) to read the flight
/// recorder's files back and check them against their schemas.
pub const PACKAGES: &[(&str, &str)] = &[
    ("iceoryx2", "0.10.0"),
    ("eclipse-zenoh", "1.10.2"),
    ("mcap", "1.6.0"),
    ("jsonschema", "4.26.0"),
    ("foxglove-schemas-protobuf", "0.4.0"),
    ("protobuf", "7.37.1"),
];

/// The environment variable that names an interpreter to use instead of the virtual environment.
pub const OVERRIDE_VAR: &str = "SPATULA_PYTHON";

/// The `pip install` arguments of [`PACKAGES`]: `name==version` each.
pub fn requirements() -> Vec<String> {
    PACKAGES.iter().map(|(n, v)| format!("{n}=={v}")).collect()
}

/// A Python interpreter that has [`PACKAGES`]: `$SPATULA_PYTHON` when set (checked), otherwise
/// the one of `target/py-venv`, made on first use with `python3 -m venv` and `pip install`.
///
/// Computed once per process; the virtual environment is shared by every test binary (a file
/// lock keeps concurrent set-ups apart, and a marker written last says it is complete).
pub fn python() -> Result<PathBuf, PythonError> {
    static PYTHON: OnceLock<Result<PathBuf, PythonError>> = OnceLock::new();
    PYTHON
        .get_or_init(|| match std::env::var_os(OVERRIDE_VAR) {
            Some(p) if !p.is_empty() => {
                let python = PathBuf::from(p);
                probe::has_packages(&python).map_err(|detail| PythonError::OverrideLacks {
                    python: python.clone(),
                    detail,
                })?;
                Ok(python)
            }
            _ => venv::Venv::in_target(venv::target_dir()).ensure(),
        })
        .clone()
}
