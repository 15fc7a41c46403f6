#![no_main]
//! TIFF parser: header, IFD chain, ImageJ / OME / shaped descriptions, strip and tile decoding.

// The model modules, compiled in at the crate root as in the library.
#[allow(dead_code, unused_imports)]
#[path = "../../src/io/mod.rs"]
mod io;
#[allow(dead_code, unused_imports)]
#[path = "../../src/volume/mod.rs"]
mod volume;

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    common::exercise(data, "tif");
});
