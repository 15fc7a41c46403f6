//! Peer tools run on the same generated inputs in the same run (`benches/peers/peers.py`,
//! embedded here and written next to the inputs): VTK volume rendering, pyclesperanto filters on
//! the OpenCL device, scikit-image labelling and thresholds. A peer that cannot run is reported
//! as `{"missing": …}` or `{"error": …}`, never as a number.

use serde_json::{json, Value};
use std::path::Path;
use std::process::Command;

const SCRIPT: &str = include_str!("../../benches/peers/peers.py");

/// Runs `peers.py CMD ARGS…` with `python`; the script's JSON, or why there is none.
pub fn run(python: &Path, dir: &Path, cmd: &str, args: &[String]) -> Value {
    let script = dir.join("peers.py");
    if let Err(e) = std::fs::write(&script, SCRIPT) {
        return json!({ "error": format!("cannot write {}: {e}", script.display()) });
    }
    let out = Command::new(python)
        .arg(&script)
        .arg(cmd)
        .args(args)
        .output();
    match out {
        Err(e) => json!({ "missing": format!("{}: {e}", python.display()) }),
        Ok(o) => {
            let text = String::from_utf8_lossy(&o.stdout);
            match text
                .lines()
                .rev()
                .find_map(|l| serde_json::from_str::<Value>(l).ok())
            {
                Some(v) => v,
                None => {
                    let err = String::from_utf8_lossy(&o.stderr);
                    let last = err
                        .lines()
                        .rev()
                        .find(|l| !l.trim().is_empty())
                        .unwrap_or("no output");
                    if last.contains("ModuleNotFoundError") || last.contains("No module named") {
                        json!({ "missing": last.trim() })
                    } else {
                        json!({ "error": last.trim() })
                    }
                }
            }
        }
    }
}

/// Writes `bytes` to `dir/name` and returns the path as a string.
pub fn write_raw(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<String> {
    let p = dir.join(name);
    std::fs::write(&p, bytes).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
    Ok(p.display().to_string())
}

/// The demo atlas's first `n` channels (their occupied boxes) for `vtk-render`.
pub fn write_demo_manifest(dir: &Path, n: usize) -> anyhow::Result<String> {
    let atlas = crate::volume::demo::DemoAtlas::with_channels(n);
    let mut chans = Vec::new();
    for i in 0..n {
        let ch = atlas.channel(i);
        let raw = write_raw(dir, &format!("demo_{i:03}.u8"), &ch.voxels)?;
        chans.push(json!({
            "raw": raw,
            "offset": ch.bbox.offset,
            "size": ch.bbox.size,
            "color": ch.color,
        }));
    }
    let p = dir.join(format!("demo_{n}.json"));
    std::fs::write(
        &p,
        serde_json::to_string(&json!({ "dims": atlas.dims, "channels": chans }))?,
    )
    .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?;
    Ok(p.display().to_string())
}
