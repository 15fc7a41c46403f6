//! Embeds every file under `glsl/` and `opencl/` into the binary.
//!
//! The folders are walked, so a new shader or kernel is embedded (and tested)
//! without touching any list. At run time `--asset-dir DIR` (or the
//! `FLUORENDER_ASSET_DIR` variable) loads the same files from `DIR/glsl` and
//! `DIR/opencl` instead, for editing shaders without rebuilding.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            walk(root, &path, out);
        } else {
            let rel = path
                .strip_prefix(root)
                .expect("walked path is under its root")
                .to_string_lossy()
                .replace('\\', "/");
            out.push((rel, path));
        }
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let mut code = String::new();
    for (name, folder) in [("GLSL", "glsl"), ("OPENCL", "opencl")] {
        let root = manifest.join(folder);
        println!("cargo:rerun-if-changed={}", root.display());
        let mut files = Vec::new();
        walk(&root, &root, &mut files);
        writeln!(
            code,
            "/// Files embedded from `{folder}/`: (path relative to the folder, text)."
        )
        .ok();
        writeln!(code, "pub static {name}: &[(&str, &str)] = &[").ok();
        for (rel, path) in &files {
            println!("cargo:rerun-if-changed={}", path.display());
            writeln!(
                code,
                "    ({rel:?}, include_str!({:?})),",
                path.display().to_string()
            )
            .ok();
        }
        writeln!(code, "];").ok();
    }
    let out =
        PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("embedded_assets.rs");
    std::fs::write(&out, code).expect("write embedded_assets.rs");
}
