//! The domain the bridge checks messages against: the same files `spatula serve` reads.

use spatula_core::lang::{self, Source};
use spatula_core::model::Program;
use spatula_ipc::fingerprint::fingerprint;

/// A domain read from its files, and its fingerprint.
#[derive(Clone, Debug)]
pub struct Domain {
    /// The program the files make.
    pub program: Program,
    /// Its fingerprint ([`spatula_ipc::fingerprint`]): messages carrying another are refused.
    pub fingerprint: u64,
}

/// Reads `files` in order as one program, refused if it does not fit the robot messages (the
/// check `spatula serve` makes, [`spatula_ipc::fits::check`]).
///
/// # Errors
/// [`BridgeError::ReadFile`](crate::BridgeError::ReadFile) if a file cannot be read,
/// [`BridgeError::Domain`](crate::BridgeError::Domain) (file, line, column) if they do not
/// make a program, [`BridgeError::DoesNotFit`](crate::BridgeError::DoesNotFit) if the messages
/// cannot carry it.
pub fn read_domain(files: &[String]) -> Result<Domain, crate::BridgeError> {
    let mut sources = Vec::with_capacity(files.len());
    for f in files {
        let bytes = std::fs::read(f).map_err(|source| crate::BridgeError::ReadFile {
            file: f.clone(),
            source,
        })?;
        sources.push(Source::from_bytes(f.clone(), bytes)?);
    }
    let program = lang::read(&sources)?;
    spatula_ipc::fits::check(&program, files)?;
    let fingerprint = fingerprint(&program);
    Ok(Domain {
        program,
        fingerprint,
    })
}
