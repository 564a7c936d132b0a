//! Time: Allen's relations with metric bounds and the simple temporal network they reduce to.

pub mod allen;
pub mod stn;
