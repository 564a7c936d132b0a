//! Space: bounded rectangles, ARA+ layouts of a support (one simple temporal network per axis),
//! repairs of layouts that break the knowledge, and most-centred placements.

pub mod layout;
pub mod placement;
pub mod repair;
