//! Shared by the fuzz targets: one read of every channel of a file made from the input.

use crate::io;
use std::path::PathBuf;

/// A per-process scratch file on tmpfs where there is one.
pub fn scratch(ext: &str) -> PathBuf {
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    dir.join(format!("fluorender-fuzz-{}.{ext}", std::process::id()))
}

/// Writes `data` to the scratch file and reads every channel and time point (at most 16) under
/// a 64 MiB allocation limit: any outcome but a panic, a hang or an out-of-memory is fine.
pub fn exercise(data: &[u8], ext: &str) {
    let p = scratch(ext);
    if std::fs::write(&p, data).is_err() {
        return;
    }
    let settings = io::IoSettings {
        memory_budget: 64 << 20,
        limits: io::Limits { max_bytes: 64 << 20 },
    };
    if let Ok(ds) = io::open_single(&p, settings) {
        let mut n = 0;
        'outer: for c in 0..ds.info.channels.len() {
            for t in 0..ds.info.time_points {
                let _ = ds.read(c, t);
                n += 1;
                if n >= 16 {
                    break 'outer;
                }
            }
        }
    }
    let _ = io::read_mask(&p);
    let _ = io::read_labels(&p);
}
