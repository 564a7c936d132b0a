//! The validation of each robot message, and the planner's reading of it, on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = spatula_fuzz::messages::message_input(data);
});
