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
    read_with_decls(sources).map(|(_, program)| program)
}

/// Parses and checks `sources`, keeping the declarations as written (what
/// [`crate::explain`] drops lines from).
pub fn read_with_decls(
    sources: &[Source],
) -> Result<(Vec<ast::Decl>, crate::model::Program), LangError> {
    let decls = parser::parse(sources)?;
    let program = resolve::resolve(sources, &decls)?;
    Ok((decls, program))
}
