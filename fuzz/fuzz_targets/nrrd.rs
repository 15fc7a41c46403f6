#![no_main]
//! NRRD parser: header fields, encodings (raw, ascii, gzip, bzip2), byte and line skips.

// The model modules, compiled in at the crate root as in the library.
#[allow(dead_code, unused_imports)]
#[path = "../../src/io/mod.rs"]
mod io;
#[allow(dead_code, unused_imports)]
#[path = "../../src/volume/mod.rs"]
mod volume;

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    common::exercise(data, "nrrd");
});
