//! One planner per robot and prefix: a planner holds an exclusive `flock(2)` on
//! `<iceoryx2 root>/<prefix>planner_<robot>.lock`, with its pid written in it, for as long as
//! it runs. A second planner finds the lock held and is refused, with the other's pid; the
//! kernel drops the lock of a process that dies, however it dies, so a planner started after a
//! `kill -9` takes over at once. The file is removed at a clean exit.
//!
//! A lock file rather than the node list: two planners started at the same moment would each
//! see the other's node and both give up (or neither see the other and both run); `flock` lets
//! exactly one of them win.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::os::unix::fs::MetadataExt;
use std::path::PathBuf;

use iceoryx2::prelude::SemanticString as _;

use crate::IpcError;

/// The lock a running planner holds; released (and its file removed) on drop.
#[derive(Debug)]
pub struct PlannerLock {
    file: File,
    path: PathBuf,
}

/// Where the lock of `robot`'s planner under `config`'s prefix lives.
pub fn lock_path(config: &iceoryx2::config::Config, robot: &str) -> PathBuf {
    let root = String::from_utf8_lossy(config.global.root_path().as_bytes()).into_owned();
    let prefix = String::from_utf8_lossy(config.global.prefix.as_bytes()).into_owned();
    PathBuf::from(root).join(format!("{prefix}planner_{robot}.lock"))
}

impl PlannerLock {
    /// Takes the lock of `robot`'s planner under `config`'s prefix.
    ///
    /// # Errors
    /// [`IpcError::TwinPlanner`] when another live process holds it, [`IpcError::Lock`] when
    /// the file cannot be made.
    pub fn take(
        config: &iceoryx2::config::Config,
        robot: &str,
        prefix: &str,
    ) -> Result<PlannerLock, IpcError> {
        let path = lock_path(config, robot);
        let failed = |source| IpcError::Lock {
            path: path.display().to_string(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(failed)?;
        }
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(failed)?;
            // SAFETY: flock(2) on a descriptor this function owns.
            let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
            if r != 0 {
                let err = std::io::Error::last_os_error();
                if err.raw_os_error() != Some(libc::EWOULDBLOCK) {
                    return Err(failed(err));
                }
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(IpcError::TwinPlanner {
                    pid: text.trim().parse().unwrap_or(0),
                    robot: robot.into(),
                    prefix: prefix.into(),
                    path: path.display().to_string(),
                });
            }
            // The holder before us may have removed the file between our open and our lock:
            // then we hold the lock of a file nobody else finds, so take it again.
            let same = match (file.metadata(), std::fs::metadata(&path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            file.set_len(0).map_err(failed)?;
            file.rewind().map_err(failed)?;
            writeln!(file, "{}", std::process::id()).map_err(failed)?;
            return Ok(PlannerLock { file, path });
        }
    }

    /// The lock file.
    pub fn path(&self) -> &std::path::Path {
        &self.path
    }
}

impl Drop for PlannerLock {
    fn drop(&mut self) {
        // Removed while still locked: a planner waiting on the old file sees it gone and
        // opens the path anew.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::services::{config_with_prefix, unique_prefix};

    #[test]
    fn a_second_lock_is_refused_with_the_pid_and_free_again_once_dropped() {
        let prefix = unique_prefix("lock");
        let cfg = config_with_prefix(&prefix).expect("prefix");
        let first = PlannerLock::take(&cfg, "r1", &prefix).expect("first");
        match PlannerLock::take(&cfg, "r1", &prefix) {
            Err(IpcError::TwinPlanner { pid, .. }) => assert_eq!(pid, std::process::id()),
            other => panic!("expected a twin planner refusal, got {other:?}"),
        }
        let other_robot = PlannerLock::take(&cfg, "r2", &prefix).expect("another robot");
        let path = first.path().to_path_buf();
        drop(first);
        assert!(!path.exists(), "removed at a clean exit");
        let again = PlannerLock::take(&cfg, "r1", &prefix).expect("free again");
        drop(again);
        drop(other_robot);
    }
}
