//! The plan out of a finished search: [`extract`] fixes the placements most-centred and
//! reads the schedule, [`json`] writes it as the JSON of the CLI spec.

pub mod extract;
pub mod json;
