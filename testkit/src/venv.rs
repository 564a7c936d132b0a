//! The tests' virtual environment: made once under the target directory, under a file lock, and
//! reused while its marker (written last) matches the pins.

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::PythonError;
use crate::probe;

/// The folder of the environment inside the target directory.
const DIR: &str = "py-venv";
/// The marker inside it, written once everything is installed.
const MARKER: &str = ".spatula-complete";

/// The workspace's target directory: `$CARGO_TARGET_DIR` (relative to the workspace root when
/// relative), otherwise `target/` beside this crate.
pub fn target_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(t) if !t.is_empty() => root.join(t),
        _ => root.join("target"),
    }
}

/// A virtual environment to make from a base interpreter.
#[derive(Debug, Clone)]
pub struct Venv {
    /// The interpreter that makes it (`python3` on the `PATH`).
    pub base: PathBuf,
    /// Where it lives.
    pub dir: PathBuf,
}

impl Venv {
    /// The environment `TARGET/py-venv`, made by `python3`.
    pub fn in_target(target: PathBuf) -> Venv {
        Venv {
            base: PathBuf::from("python3"),
            dir: target.join(DIR),
        }
    }

    /// Its interpreter.
    pub fn python(&self) -> PathBuf {
        if cfg!(windows) {
            self.dir.join("Scripts").join("python.exe")
        } else {
            self.dir.join("bin").join("python")
        }
    }

    /// What the marker holds: the pins and the folder (a copied environment is made anew).
    fn stamp(&self) -> String {
        format!(
            "{}\n{}\n",
            crate::requirements().join("\n"),
            self.dir.display()
        )
    }

    /// Its interpreter, after making the environment unless it is already complete.
    pub fn ensure(&self) -> Result<PathBuf, PythonError> {
        let parent = self.dir.parent().unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io("create", parent))?;
        let lock_path = self.dir.with_extension("lock");
        let lock = File::create(&lock_path).map_err(io("create", &lock_path))?;
        lock.lock().map_err(io("lock", &lock_path))?;
        let python = self.python();
        let marker = self.dir.join(MARKER);
        if python.exists() && fs::read_to_string(&marker).is_ok_and(|s| s == self.stamp()) {
            return Ok(python);
        }
        self.make(&python)?;
        let tmp = marker.with_extension("tmp");
        fs::write(&tmp, self.stamp()).map_err(io("write", &tmp))?;
        fs::rename(&tmp, &marker).map_err(io("write", &marker))?;
        Ok(python)
        // `lock` is released when dropped
    }

    /// Makes the environment from scratch and installs the pins.
    fn make(&self, python: &Path) -> Result<(), PythonError> {
        if self.dir.exists() {
            fs::remove_dir_all(&self.dir).map_err(io("remove the partial", &self.dir))?;
        }
        eprintln!(
            "spatula-testkit: making {} with {} (once)",
            self.dir.display(),
            crate::requirements().join(" ")
        );
        let out = Command::new(&self.base)
            .arg("-m")
            .arg("venv")
            .arg(&self.dir)
            .output()
            .map_err(|e| PythonError::NoPython {
                base: self.base.clone(),
                detail: e.to_string(),
            })?;
        if !out.status.success() {
            return Err(PythonError::NoVenv {
                base: self.base.clone(),
                dir: self.dir.clone(),
                detail: probe::text(&out),
            });
        }
        let pip = |args: &[&str]| {
            Command::new(python)
                .args(["-m", "pip", "--disable-pip-version-check", "--no-input"])
                .args(args)
                .output()
        };
        let no_pip = |detail: String| PythonError::NoPip {
            dir: self.dir.clone(),
            detail,
        };
        let out = pip(&["--version"]).map_err(|e| no_pip(e.to_string()))?;
        if !out.status.success() {
            return Err(no_pip(probe::text(&out)));
        }
        let reqs = crate::requirements();
        let mut args = vec!["install", "--quiet"];
        args.extend(reqs.iter().map(String::as_str));
        let failed = |detail: String| PythonError::PipInstall {
            python: python.to_path_buf(),
            detail,
        };
        let out = pip(&args).map_err(|e| failed(e.to_string()))?;
        if !out.status.success() {
            return Err(failed(probe::text(&out)));
        }
        probe::has_packages(python).map_err(|detail| PythonError::Incomplete {
            dir: self.dir.clone(),
            detail,
        })
    }
}

/// Maps an I/O error on `path` to [`PythonError::Io`].
fn io(what: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> PythonError {
    let path = path.to_path_buf();
    move |e| PythonError::Io {
        what,
        path,
        detail: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("spatula-testkit-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn no_base_interpreter_says_what_to_install() {
        let d = scratch("nopython");
        let venv = Venv {
            base: d.join("no-such-python3"),
            dir: d.join(DIR),
        };
        let err = venv.ensure().unwrap_err();
        assert!(matches!(err, PythonError::NoPython { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains("apt-get install python3"), "{msg}");
        assert!(
            msg.contains("iceoryx2==0.10.0 eclipse-zenoh==1.10.2"),
            "{msg}"
        );
        // no marker: the next call tries again
        assert!(!d.join(DIR).join(MARKER).exists());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_complete_environment_is_reused_without_running_python() {
        let d = scratch("reuse");
        // The base does not exist: reaching it would fail, so success means reuse.
        let venv = Venv {
            base: d.join("no-such-python3"),
            dir: d.join(DIR),
        };
        let python = venv.python();
        fs::create_dir_all(python.parent().unwrap()).unwrap();
        fs::write(&python, "").unwrap();
        fs::write(venv.dir.join(MARKER), venv.stamp()).unwrap();
        assert_eq!(venv.ensure().unwrap(), python);
        // A marker of other pins (or another folder) is stale: the environment is made anew.
        fs::write(venv.dir.join(MARKER), "iceoryx2==0.9.0\n").unwrap();
        assert!(matches!(venv.ensure(), Err(PythonError::NoPython { .. })));
        assert!(!python.exists(), "the stale environment is removed first");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_target_dir_defaults_beside_the_workspace() {
        if std::env::var_os("CARGO_TARGET_DIR").is_none() {
            let t = target_dir();
            assert!(t.ends_with("target"), "{}", t.display());
            assert!(t.parent().unwrap().join("Cargo.toml").exists());
        }
    }
}
