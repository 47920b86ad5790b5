//! Fuzz the FAB header line parser and the decoding of the values after it.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = amray::io::plotfile::fuzz::fab(data);
});
