//! Space: bounded rectangles, ARA+ layouts of a support (one simple temporal network per axis),
//! repairs of layouts that break the knowledge (the candidate sets: covers of the clashes), the
//! assignment of objects to the instances of groups, and most-centred placements.

pub mod apart;
pub mod assign;
pub mod covers;
pub mod energy;
pub mod layout;
pub mod parts;
pub mod placement;
pub mod repair;
