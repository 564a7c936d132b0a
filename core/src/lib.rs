//! # spatula-core
//!
//! The reasoning core of Spatula, a planner for robots that reasons about space, time,
//! resources and causality together (Mansouri & Pecora, ICRA 2014).

#![warn(missing_docs)]

pub mod check;
pub mod lang;
pub mod model;
pub mod plan;
pub mod scene;
pub mod spatial;
pub mod temporal;
pub mod world;
