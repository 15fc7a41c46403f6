//! Shared helpers: contexts, the binary, skipping.

use fluorender::assets::Assets;
use fluorender::gpu::{GlBackend, GpuContext};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Whether we run in CI, where a missing backend must fail rather than skip.
pub fn in_ci() -> bool {
    std::env::var("CI")
        .map(|v| !v.is_empty() && v != "false" && v != "0")
        .unwrap_or(false)
}

/// Reports a missing capability: a skip locally, a failure in CI.
pub fn skip_or_fail(what: &str) {
    if in_ci() {
        panic!("CI=true but {what}; ci/setup installs it");
    }
    eprintln!("SKIP: {what}");
}

/// A headless context of `backend`, or `None` (after skip_or_fail) when it cannot be made.
pub fn headless_gpu(backend: GlBackend) -> Option<GpuContext> {
    match GpuContext::headless(backend) {
        Ok(c) => Some(c),
        Err(e) => {
            skip_or_fail(&format!("no {} context: {e}", backend.name()));
            None
        }
    }
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Assets read from the repository's folders (walked on disk, so no file is skipped).
pub fn disk_assets() -> Assets {
    Assets::from_dir(repo())
}

/// The compiled `fluorender` binary.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_fluorender"))
}

/// Runs the binary with `args` and extra environment.
pub fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(bin());
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("spawn fluorender")
}

/// A fresh scratch directory under the target folder.
pub fn scratch(name: &str) -> PathBuf {
    let d = repo().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Decodes a PNG into (width, height, RGBA8 top row first).
pub fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8();
    (img.width(), img.height(), img.into_raw())
}

/// stdout and stderr as text, for messages.
pub fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
