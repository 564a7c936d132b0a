//! The planning language (`.spl`, see `language.md`): sources, tokens, syntax, and the checks
//! that turn a syntax tree into a [`crate::model::Program`].

pub mod ast;
pub mod error;
pub mod lexer;
pub mod parser;
pub mod resolve;
pub mod source;
mod suggest;

pub use error::{Hint, LangError};
pub use source::Source;

/// Parses and checks `sources`, read in order as one program.
pub fn read(sources: &[Source]) -> Result<crate::model::Program, LangError> {
    let decls = parser::parse(sources)?;
    resolve::resolve(sources, &decls)
}
