//! The one error type of the language: where (file, line, column, length) and what was
//! expected, with an optional hint such as the declared name closest to a misspelt one.
//!
//! The error is data: its `Display` is the one line `file:line:col: message`; showing the
//! source line, a caret under the span and the hint is left to the program that prints it.

use std::fmt;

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
    /// Column, from 1, in characters.
    pub col: u32,
    /// How many characters the fault covers from `col` (0 for a point such as the end of the
    /// input).
    pub len: u32,
    /// What is wrong and what was expected.
    pub message: String,
    /// A suggestion for the fix, if there is one.
    pub hint: Option<Hint>,
}

/// A suggestion attached to a [`LangError`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Hint {
    /// A misspelt name: the declared name (of the kind expected) closest to it, written as it
    /// should appear in the source (`cup`, `?obj`).
    DidYouMean(String),
}

/// `did you mean `cup`?`
impl fmt::Display for Hint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Hint::DidYouMean(name) => write!(f, "did you mean `{name}`?"),
        }
    }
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
            len: span.len,
            message: message.into(),
            hint: None,
        }
    }

    /// The same error with `hint` (none when `hint` is `None`).
    pub fn with_hint(self, hint: Option<Hint>) -> LangError {
        LangError { hint, ..self }
    }
}
