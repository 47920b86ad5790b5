//! Fuzz the plotfile's top-level `Header` parser and its consistency checks.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = amray::io::plotfile::fuzz::header(text);
    }
});
