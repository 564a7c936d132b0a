//! An output file claimed before the work that fills it: opened (created if missing) at once,
//! so that a path that cannot be written is an error before any work is done; written at the
//! end. If nothing is written, it is left as it was: removed if this run created it, untouched
//! (not truncated) if it existed.

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// An output file opened for writing and not written yet.
#[derive(Debug)]
pub struct OutFile {
    path: PathBuf,
    file: File,
    created: bool,
    written: bool,
}

impl OutFile {
    /// Opens `path` for writing, creating it if it does not exist.
    ///
    /// # Errors
    /// `cannot write PATH: why` if it cannot be opened for writing (no such directory, a
    /// directory, no permission).
    pub fn claim(path: &Path) -> Result<OutFile, String> {
        let fail = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
        let (file, created) = match OpenOptions::new().write(true).create_new(true).open(path) {
            Ok(f) => (f, true),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => (
                OpenOptions::new().write(true).open(path).map_err(fail)?,
                false,
            ),
            Err(e) => return Err(fail(e)),
        };
        Ok(OutFile {
            path: path.to_path_buf(),
            file,
            created,
            written: false,
        })
    }

    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Replaces the file's content with `text`.
    ///
    /// # Errors
    /// `cannot write PATH: why`.
    pub fn write(mut self, text: &str) -> Result<(), String> {
        self.written = true;
        let path = self.path.display().to_string();
        self.file
            .set_len(0)
            .and_then(|()| self.file.write_all(text.as_bytes()))
            .and_then(|()| self.file.flush())
            .map_err(|e| format!("cannot write {path}: {e}"))
    }
}

impl Drop for OutFile {
    fn drop(&mut self) {
        if self.created && !self.written {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}
