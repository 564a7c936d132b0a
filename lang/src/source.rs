//! Input files as the parser sees them: a name and UTF-8 text.

use super::ast::Span;
use super::error::LangError;

/// One input file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    /// The name used in error messages (usually the path as given).
    pub name: String,
    /// The text.
    pub text: String,
}

impl Source {
    /// A source from text already in memory.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Source {
        Source {
            name: name.into(),
            text: text.into(),
        }
    }

    /// A source from raw bytes; bytes that are not UTF-8 are an error at their line and column.
    pub fn from_bytes(name: impl Into<String>, bytes: Vec<u8>) -> Result<Source, LangError> {
        let name = name.into();
        match String::from_utf8(bytes) {
            Ok(text) => Ok(Source { name, text }),
            Err(e) => {
                let bytes = e.as_bytes();
                let good = e.utf8_error().valid_up_to();
                // The prefix up to the bad byte is valid UTF-8, so this cannot fail; fall back
                // to an empty prefix rather than panic.
                let prefix = std::str::from_utf8(&bytes[..good]).unwrap_or("");
                let line = prefix.matches('\n').count() as u32 + 1;
                let col = prefix.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
                Err(LangError {
                    file: name,
                    line,
                    col,
                    len: 1,
                    hint: None,
                    message: format!(
                        "the file is not UTF-8 text (byte 0x{:02x} at offset {good}); expected a UTF-8 .spl file",
                        bytes[good]
                    ),
                })
            }
        }
    }
}

/// The point at the first character of a file, for faults of a whole file (e.g. it is empty).
pub fn file_start(file: u32) -> Span {
    Span::point(file, 1, 1)
}
