//! The paper's reasoners, each finding its conflicts and their resolvers and applying a
//! resolver:
//!
//! - [`causal`]: goal regression over the operators (open goals, expansion, unification);
//! - [`resource`]: over-use of reusable resources, resolved by precedences between jobs;
//! - [`feasibility`]: concurrent objects on one support kept apart, in time or in space;
//! - [`adherence`]: observed placements that violate the layout knowledge, re-placed;
//! - [`transit`]: objects put down on a bounded support on the way;
//! - [`domain`]: what the operators tell, read once per domain.

pub mod adherence;
pub mod causal;
pub mod domain;
pub mod feasibility;
pub mod resource;
pub mod transit;
