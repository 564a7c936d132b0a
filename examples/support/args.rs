//! The examples' command line: the options of `spatula sim perception|control` (the very types
//! of `cli/common_args.rs`, included here), and the files given, read as one program.

use spatula_core::lang::{read, Source};
use spatula_core::model::Program;

// Each example uses one of perception's and control's options.
#[allow(dead_code)]
#[path = "../../cli/common_args.rs"]
pub mod common_args;

/// Reads `files` in order as one program.
pub fn program(files: &[String]) -> Result<Program, Box<dyn std::error::Error>> {
    let sources = files
        .iter()
        .map(|f| Ok(Source::new(f.as_str(), std::fs::read_to_string(f)?)))
        .collect::<Result<Vec<_>, std::io::Error>>()?;
    Ok(read(&sources)?)
}
