//! Fuzz the VisMF `Cell_H` parser.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = amray::io::plotfile::fuzz::cell_header(text);
    }
});
