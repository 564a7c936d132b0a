//! The reader on arbitrary bytes, split into 1 to 3 sources.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = spatula_fuzz::sources::read_input(data);
});
