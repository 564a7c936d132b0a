//! Why no Python interpreter with the pinned packages could be had, and how to fix it.

use std::path::PathBuf;

/// Install command suggested for a Debian-like machine missing Python pieces.
const APT: &str = "apt-get install python3 python3-venv python3-pip";

/// The set-up of the tests' Python failed. Each message names what is missing and the command
/// that installs it.
#[derive(Debug, Clone, thiserror::Error)]
pub enum PythonError {
    /// No base interpreter to make the virtual environment with.
    #[error(
        "the Python tests need Python 3, but `{base}` cannot be run ({detail}): install it \
         (e.g. `{APT}`), or set SPATULA_PYTHON to an interpreter that has {pins}",
        base = base.display(), pins = pins()
    )]
    NoPython {
        /// The interpreter looked for.
        base: PathBuf,
        /// The operating system's answer.
        detail: String,
    },
    /// `python3 -m venv` failed (Debian ships the venv module apart).
    #[error(
        "the Python tests make a virtual environment in {dir} with `{base} -m venv`, which \
         failed: install the venv module (e.g. `{APT}`)\n{detail}",
        dir = dir.display(), base = base.display()
    )]
    NoVenv {
        /// The base interpreter.
        base: PathBuf,
        /// Where the environment was to be.
        dir: PathBuf,
        /// What `venv` printed.
        detail: String,
    },
    /// The new environment has no pip.
    #[error(
        "the virtual environment {dir} has no pip ({detail}): install pip and ensurepip \
         (e.g. `{APT}`)",
        dir = dir.display()
    )]
    NoPip {
        /// The environment.
        dir: PathBuf,
        /// What `python -m pip --version` printed.
        detail: String,
    },
    /// `pip install` of the pins failed: most often the package index cannot be reached.
    #[error(
        "`{python} -m pip install {pins}` failed: the Python tests need these packages from the \
         package index (PyPI); check that it can be reached (proxy: `PIP_INDEX_URL`), or install \
         them into an interpreter yourself (`python3 -m pip install {pins}`) and set \
         SPATULA_PYTHON to it\n{detail}",
        python = python.display(), pins = pins()
    )]
    PipInstall {
        /// The environment's interpreter.
        python: PathBuf,
        /// pip's last lines.
        detail: String,
    },
    /// The interpreter named by `SPATULA_PYTHON` lacks a pin.
    #[error(
        "SPATULA_PYTHON={python} does not have the packages the Python tests need ({detail}): \
         run `{python} -m pip install {pins}`, or unset SPATULA_PYTHON to let the tests make \
         their own virtual environment",
        python = python.display(), pins = pins()
    )]
    OverrideLacks {
        /// The interpreter named.
        python: PathBuf,
        /// Which package is missing or of another version.
        detail: String,
    },
    /// The environment was installed but still lacks a pin (a broken install).
    #[error(
        "the virtual environment {dir} was installed but {detail}: delete {dir} and run the \
         tests again",
        dir = dir.display()
    )]
    Incomplete {
        /// The environment.
        dir: PathBuf,
        /// Which package is missing or of another version.
        detail: String,
    },
    /// A file of the set-up (the folder, the lock, the marker) could not be made or read.
    #[error("cannot {what} {path}: {detail}", path = path.display())]
    Io {
        /// What was being done.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating system's answer.
        detail: String,
    },
}

/// The pins as `pip install` arguments, space separated.
fn pins() -> String {
    crate::requirements().join(" ")
}
