//! The common constraint network (Definition 2 of the paper) and the caches kept with it.
//!
//! - [`network`]: fluents and actions as intervals of one temporal network, spatial fluents as
//!   rectangles of their support's layout, resource users per instance; saved and restored as
//!   one ([`crate::backtrack`]);
//! - [`node`]: nodes, instances and supports; [`view`]: the parts but the pair sets,
//!   borrowed together;
//! - [`pairs`]: the pairs of users and of spatial fluents that may still conflict;
//! - [`chains`]: resource users that meet, as jobs;
//! - [`job_pairs`], [`slacks`], [`pair_table`]: what a survey of a resource's pairs remembers;
//! - [`ids`]: the dense ids of nodes, instances and supports;
//! - [`fluent_index`]: the fluent nodes by atom;
//! - [`reason`]: the decision levels each posted constraint rests on.

pub mod chains;
pub mod fluent_index;
pub mod ids;
pub mod job_pairs;
pub mod network;
pub mod node;
pub mod pair_table;
pub mod pairs;
pub mod reason;
pub mod slacks;
pub mod view;
