//! Reading the input files into a checked program, with errors as the user should see them.

use spatula_core::lang::{self, Source};
use spatula_core::model::Program;

/// Reads and checks `files`; on failure, the message to print (file, line, column, what).
pub fn read_program(files: &[String]) -> Result<Program, String> {
    let mut sources = Vec::with_capacity(files.len());
    for f in files {
        let bytes = std::fs::read(f).map_err(|e| format!("{f}: cannot read the file: {e}"))?;
        sources.push(Source::from_bytes(f.clone(), bytes).map_err(|e| e.to_string())?);
    }
    lang::read(&sources).map_err(|e| e.to_string())
}
