//! # spatula-lang
//!
//! Spatula's planning language (`.spl`, see `docs/language.md`): sources, tokens, syntax, the
//! checks that turn a syntax tree into a [`model::Program`], and Allen's relation types the
//! program is written in. It holds no reasoning: the planner (`spatula-core`) and the plan
//! certificate (`spatula-validate`) both read programs through it, and neither depends on the
//! other.
//!
//! ```
//! use spatula_lang::{read, Source};
//!
//! let text = "concept cup\nobject cup1 : cup\n";
//! let program = read(&[Source::new("p.spl", text)]).expect("a valid program");
//! assert_eq!(program.objects.len(), 1);
//! ```

#![warn(missing_docs)]

pub mod allen;
pub mod ast;
pub mod error;
pub mod lexer;
pub mod model;
pub mod parser;
pub mod resolve;
pub mod source;
mod suggest;

pub use error::{Hint, LangError};
pub use source::Source;

/// Parses and checks `sources`, read in order as one program.
pub fn read(sources: &[Source]) -> Result<model::Program, LangError> {
    read_with_decls(sources).map(|(_, program)| program)
}

/// Parses and checks `sources`, keeping the declarations as written (what the planner's
/// explanations drop lines from).
pub fn read_with_decls(sources: &[Source]) -> Result<(Vec<ast::Decl>, model::Program), LangError> {
    let decls = parser::parse(sources)?;
    let program = resolve::resolve(sources, &decls)?;
    Ok((decls, program))
}
