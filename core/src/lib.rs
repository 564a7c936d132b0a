//! # spatula-core
//!
//! The reasoning core of Spatula, a planner for robots that reasons about space, time,
//! resources and causality together (Mansouri & Pecora, ICRA 2014).

#![warn(missing_docs)]

pub mod lang;
pub mod temporal;
