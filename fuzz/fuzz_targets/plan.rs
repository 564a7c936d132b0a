//! Read, check and plan (50 ms limit) on arbitrary bytes, split into 1 to 3 sources.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    spatula_fuzz::sources::plan_input(data);
});
