//! The one error type of the language: where (file, line, column) and what was expected.

use super::ast::Span;
use super::source::Source;

/// A fault in the input, located at a file, line and column.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{col}: {message}")]
pub struct LangError {
    /// The file's name as given.
    pub file: String,
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1.
    pub col: u32,
    /// What is wrong and what was expected.
    pub message: String,
}

impl LangError {
    /// An error at `span` of one of `sources`.
    pub fn at(sources: &[Source], span: Span, message: impl Into<String>) -> LangError {
        let file = sources
            .get(span.file as usize)
            .map_or_else(|| "<input>".to_string(), |s| s.name.clone());
        LangError {
            file,
            line: span.line,
            col: span.col,
            message: message.into(),
        }
    }
}
