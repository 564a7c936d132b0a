//! Reading the input files into a checked program, with errors as the user should see them.

use spatula_core::lang::ast::Decl;
use spatula_core::lang::{self, LangError, Source};
use spatula_core::model::Program;

use crate::diagnostic::ReadError;

/// A program with what it was read from.
pub struct Input {
    /// The files' text.
    pub sources: Vec<Source>,
    /// The declarations as written.
    pub decls: Vec<Decl>,
    /// The checked program.
    pub program: Program,
}

/// Reads and checks `files`; on failure, the fault with the source line it points into.
pub fn read_program(files: &[String]) -> Result<Program, ReadError> {
    read_input(files).map(|i| i.program)
}

/// Reads and checks `files`, keeping the text and the declarations.
pub fn read_input(files: &[String]) -> Result<Input, ReadError> {
    let mut sources = Vec::with_capacity(files.len());
    for f in files {
        let bytes = std::fs::read(f).map_err(|e| ReadError::Io {
            file: f.clone(),
            message: format!("cannot read the file: {e}"),
        })?;
        match Source::from_bytes(f.clone(), bytes) {
            Ok(source) => sources.push(source),
            Err(error) => {
                // Not UTF-8: the line is shown with the bad bytes replaced.
                let text = std::fs::read(f)
                    .map(|b| String::from_utf8_lossy(&b).into_owned())
                    .unwrap_or_default();
                return Err(with_line(error, &text));
            }
        }
    }
    match lang::read_with_decls(&sources) {
        Ok((decls, program)) => Ok(Input {
            sources,
            decls,
            program,
        }),
        Err(error) => {
            let text = sources
                .iter()
                .find(|s| s.name == error.file)
                .map_or("", |s| s.text.as_str());
            Err(with_line(error, text))
        }
    }
}

/// The error with line `error.line` of `text`, if there is one.
fn with_line(error: LangError, text: &str) -> ReadError {
    let line = (error.line as usize)
        .checked_sub(1)
        .and_then(|i| text.split('\n').nth(i))
        .map(|l| l.strip_suffix('\r').unwrap_or(l).to_string());
    ReadError::Lang { error, line }
}
