#![no_main]
//! Project parser: container sniffing, INI and XML, the mapping (legacy too) and the 2.34 writer.
//! Any bytes must give a project or a typed error, never a panic; a parsed project must save,
//! parse again with as many volumes, and save to the same text.

// The model modules, compiled in at the crate root as in the library.
#[allow(dead_code, unused_imports)]
#[path = "../../src/io/mod.rs"]
mod io;
#[allow(dead_code, unused_imports)]
#[path = "../../src/project/mod.rs"]
mod project;
#[allow(dead_code, unused_imports)]
#[path = "../../src/scene/mod.rs"]
mod scene;
#[allow(dead_code, unused_imports)]
#[path = "../../src/volume/mod.rs"]
mod volume;

use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(p) = project::parse_str(&text, Path::new("fuzz.vrp")) {
        let xml = p.to_xml(Path::new("."));
        let q = match project::parse_str(&xml, Path::new("fuzz.vrp")) {
            Ok(q) => q,
            Err(e) => panic!("a saved project does not parse again: {e}\n{xml}"),
        };
        assert_eq!(q.volumes.len(), p.volumes.len());
        assert_eq!(q.to_xml(Path::new(".")), xml, "a second save differs");
    }
});
