//! The examples' small command line: `.spl` files, then `--name value` options.

use spatula_core::lang::{read, Source};
use spatula_core::model::Program;

/// The arguments, read once.
pub struct Args(Vec<String>);

impl Args {
    /// This process's arguments.
    pub fn from_env() -> Args {
        Args(std::env::args().skip(1).collect())
    }

    /// The value after `--name`, if given.
    pub fn opt(&self, name: &str) -> Option<String> {
        let i = self.0.iter().position(|a| a == name)?;
        self.0.get(i + 1).cloned()
    }

    /// The files (arguments that are neither options nor their values), read as one program.
    pub fn program(&self) -> Result<Program, Box<dyn std::error::Error>> {
        let a = &self.0;
        let sources = a
            .iter()
            .enumerate()
            .filter(|(i, s)| !s.starts_with("--") && (*i == 0 || !a[i - 1].starts_with("--")))
            .map(|(_, f)| Ok(Source::new(f.as_str(), std::fs::read_to_string(f)?)))
            .collect::<Result<Vec<_>, std::io::Error>>()?;
        Ok(read(&sources)?)
    }
}
