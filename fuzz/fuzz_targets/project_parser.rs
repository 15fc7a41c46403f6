//! Fuzzes the project parser: any bytes must give a project or a typed error, never a panic,
//! and a parsed project must save and parse again.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(p) = fluorender::project::parse_str(&text, Path::new("fuzz.vrp")) {
        let xml = p.to_xml(Path::new("."));
        let q = fluorender::project::parse_str(&xml, Path::new("fuzz.vrp"))
            .expect("a saved project parses again");
        assert_eq!(q.volumes.len(), p.volumes.len());
        let _ = q.to_xml(Path::new("."));
    }
});
