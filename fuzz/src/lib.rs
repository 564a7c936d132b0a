//! Spatula's fuzz targets' harnesses (see `README.md`). `sources` and `messages` are also
//! compiled into the regression tests of the normal suite, so they depend on the project's
//! crates only.

pub mod messages;
pub mod program;
pub mod regressions;
pub mod sources;
