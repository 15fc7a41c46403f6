//! Shader and kernel sources: embedded at build time, or read from disk while developing.
//!
//! Every file of `glsl/` and `opencl/` is compiled into the binary (see `build.rs`), so the
//! program runs from any directory. Setting `--asset-dir DIR` (env `FLUORENDER_ASSET_DIR`)
//! makes [`Assets`] read `DIR/glsl/...` and `DIR/opencl/...` from disk instead, so a shader can
//! be edited and reloaded without a rebuild.

use std::path::{Path, PathBuf};

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded_assets.rs"));
}

/// Which asset folder a file lives in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AssetKind {
    /// GLSL shaders, `glsl/`.
    Glsl,
    /// OpenCL C kernels, `opencl/`.
    OpenCl,
}

impl AssetKind {
    /// The folder name under the repository (or `--asset-dir`) root.
    pub fn folder(self) -> &'static str {
        match self {
            AssetKind::Glsl => "glsl",
            AssetKind::OpenCl => "opencl",
        }
    }

    fn embedded(self) -> &'static [(&'static str, &'static str)] {
        match self {
            AssetKind::Glsl => embedded::GLSL,
            AssetKind::OpenCl => embedded::OPENCL,
        }
    }
}

/// Errors reading an asset.
#[derive(Debug, thiserror::Error)]
pub enum AssetError {
    /// The file is neither embedded nor present in the asset directory.
    #[error("no {kind} asset named {name:?} (looked in {where_})")]
    NotFound {
        /// Folder kind, `glsl` or `opencl`.
        kind: &'static str,
        /// Requested relative path.
        name: String,
        /// Where it was looked for.
        where_: String,
    },
    /// Reading from the asset directory failed.
    #[error("cannot read {path}: {source}; check --asset-dir")]
    Io {
        /// Full path tried.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// An `#include` chain is too deep or circular.
    #[error("#include nesting deeper than 16 in {0}: circular include?")]
    IncludeDepth(String),
}

/// Source of shader and kernel files.
#[derive(Clone, Debug, Default)]
pub struct Assets {
    /// When set, files are read from `dir/glsl` and `dir/opencl` instead of the embedded copies.
    pub dir: Option<PathBuf>,
}

impl Assets {
    /// Embedded assets only.
    pub fn embedded() -> Self {
        Self { dir: None }
    }

    /// Assets read from `dir/glsl` and `dir/opencl`.
    pub fn from_dir(dir: impl Into<PathBuf>) -> Self {
        Self {
            dir: Some(dir.into()),
        }
    }

    /// From `--asset-dir` / `FLUORENDER_ASSET_DIR` if given, else embedded.
    pub fn from_option(dir: Option<&Path>) -> Self {
        match dir {
            Some(d) => Self::from_dir(d),
            None => Self::embedded(),
        }
    }

    /// Text of one file, `name` relative to its folder (e.g. `"demo_mip.frag"`).
    pub fn source(&self, kind: AssetKind, name: &str) -> Result<String, AssetError> {
        if let Some(dir) = &self.dir {
            let path = dir.join(kind.folder()).join(name);
            return std::fs::read_to_string(&path).map_err(|source| {
                if source.kind() == std::io::ErrorKind::NotFound {
                    AssetError::NotFound {
                        kind: kind.folder(),
                        name: name.to_string(),
                        where_: path.display().to_string(),
                    }
                } else {
                    AssetError::Io { path, source }
                }
            });
        }
        kind.embedded()
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| (*s).to_string())
            .ok_or_else(|| AssetError::NotFound {
                kind: kind.folder(),
                name: name.to_string(),
                where_: "the embedded files".into(),
            })
    }

    /// Every file of a folder, sorted, relative to it.
    pub fn list(&self, kind: AssetKind) -> Result<Vec<String>, AssetError> {
        if let Some(dir) = &self.dir {
            let root = dir.join(kind.folder());
            let mut out = Vec::new();
            list_dir(&root, &root, &mut out)?;
            out.sort();
            return Ok(out);
        }
        let mut out: Vec<String> = kind.embedded().iter().map(|(n, _)| n.to_string()).collect();
        out.sort();
        Ok(out)
    }

    /// Source with `#include "file"` lines replaced by that file's text (relative to the folder)
    /// and `defines` inserted right after the `#version` line (or at the top when there is none).
    pub fn preprocessed(
        &self,
        kind: AssetKind,
        name: &str,
        defines: &[(String, String)],
    ) -> Result<String, AssetError> {
        let body = self.expand_includes(kind, name, 0)?;
        let mut define_text = String::new();
        for (k, v) in defines {
            define_text.push_str(&format!("#define {k} {v}\n"));
        }
        if define_text.is_empty() {
            return Ok(body);
        }
        let mut out = String::with_capacity(body.len() + define_text.len());
        let mut inserted = false;
        for line in body.lines() {
            out.push_str(line);
            out.push('\n');
            if !inserted && line.trim_start().starts_with("#version") {
                out.push_str(&define_text);
                inserted = true;
            }
        }
        if !inserted {
            out.insert_str(0, &define_text);
        }
        Ok(out)
    }

    fn expand_includes(
        &self,
        kind: AssetKind,
        name: &str,
        depth: usize,
    ) -> Result<String, AssetError> {
        if depth > 16 {
            return Err(AssetError::IncludeDepth(name.to_string()));
        }
        let src = self.source(kind, name)?;
        let mut out = String::with_capacity(src.len());
        for line in src.lines() {
            match parse_include(line) {
                Some(inc) => {
                    out.push_str(&self.expand_includes(kind, inc, depth + 1)?);
                }
                None => {
                    out.push_str(line);
                    out.push('\n');
                }
            }
        }
        Ok(out)
    }
}

/// One program of `glsl/`: a fragment shader and the vertex shader it is linked with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderPair {
    /// Vertex stage file.
    pub vert: String,
    /// Fragment stage file.
    pub frag: String,
}

/// The programs of `glsl/` by its conventions, or every file that breaks them:
///
/// * `.vert` and `.frag` files are stages, `.glsl` files are snippets for `#include`;
/// * `X.frag` links with `// @vertex Y.vert` if it says so in its first lines, else `X.vert`;
/// * every `.vert` is used by some `.frag`, and every `.glsl` is included by some stage.
///
/// The shader tests compile every pair this returns, so no file can go untested.
pub fn shader_programs(assets: &Assets) -> Result<Vec<ShaderPair>, String> {
    let files = assets.list(AssetKind::Glsl).map_err(|e| e.to_string())?;
    let mut problems = Vec::new();
    let mut pairs = Vec::new();
    let mut used_verts = std::collections::BTreeSet::new();
    let mut included = std::collections::BTreeSet::new();
    for f in &files {
        let ok_ext = f.ends_with(".vert") || f.ends_with(".frag") || f.ends_with(".glsl");
        if !ok_ext {
            problems.push(format!(
                "glsl/{f}: unknown kind (use .vert, .frag or .glsl)"
            ));
            continue;
        }
        if f.ends_with(".glsl") {
            continue;
        }
        let src = assets
            .source(AssetKind::Glsl, f)
            .map_err(|e| e.to_string())?;
        collect_includes(assets, &src, &mut included, 0);
        if let Some(stem) = f.strip_suffix(".frag") {
            let directive = src.lines().take(5).find_map(|l| {
                l.trim()
                    .strip_prefix("// @vertex")
                    .map(|v| v.trim().to_string())
            });
            let vert = directive.unwrap_or_else(|| format!("{stem}.vert"));
            if files.contains(&vert) {
                used_verts.insert(vert.clone());
                pairs.push(ShaderPair {
                    vert,
                    frag: f.clone(),
                });
            } else {
                problems.push(format!(
                    "glsl/{f}: its vertex shader glsl/{vert} does not exist"
                ));
            }
        }
    }
    for f in &files {
        if f.ends_with(".vert") && !used_verts.contains(f) {
            problems.push(format!("glsl/{f}: no .frag links with it"));
        }
        if f.ends_with(".glsl") && !included.contains(f) {
            problems.push(format!("glsl/{f}: included by no shader"));
        }
    }
    if problems.is_empty() {
        Ok(pairs)
    } else {
        Err(problems.join("\n"))
    }
}

fn collect_includes(
    assets: &Assets,
    src: &str,
    into: &mut std::collections::BTreeSet<String>,
    depth: usize,
) {
    if depth > 16 {
        return;
    }
    for line in src.lines() {
        if let Some(inc) = parse_include(line) {
            if into.insert(inc.to_string()) {
                if let Ok(s) = assets.source(AssetKind::Glsl, inc) {
                    collect_includes(assets, &s, into, depth + 1);
                }
            }
        }
    }
}

/// `#include "x"` → `Some("x")`.
pub fn parse_include(line: &str) -> Option<&str> {
    let rest = line.trim().strip_prefix("#include")?.trim();
    rest.strip_prefix('"')?.strip_suffix('"')
}

fn list_dir(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<(), AssetError> {
    let rd = std::fs::read_dir(dir).map_err(|source| AssetError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            list_dir(root, &p, out)?;
        } else if let Ok(rel) = p.strip_prefix(root) {
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn include_parse() {
        assert_eq!(parse_include("#include \"a/b.glsl\""), Some("a/b.glsl"));
        assert_eq!(parse_include("  #include \"x\"  "), Some("x"));
        assert_eq!(parse_include("#version 330 core"), None);
    }

    #[test]
    fn embedded_folders_are_not_empty_and_match_disk() {
        let a = Assets::embedded();
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for kind in [AssetKind::Glsl, AssetKind::OpenCl] {
            let emb = a.list(kind).unwrap();
            assert!(!emb.is_empty(), "{} is empty", kind.folder());
            let disk = Assets::from_dir(root).list(kind).unwrap();
            assert_eq!(
                emb,
                disk,
                "embedded {} differs from disk: rebuild",
                kind.folder()
            );
        }
    }

    #[test]
    fn defines_go_after_version() {
        let dir = std::env::temp_dir().join(format!("fr_assets_{}", std::process::id()));
        std::fs::create_dir_all(dir.join("glsl")).unwrap();
        std::fs::write(
            dir.join("glsl/a.frag"),
            "#version 330 core\n#include \"b.glsl\"\nvoid main(){}\n",
        )
        .unwrap();
        std::fs::write(dir.join("glsl/b.glsl"), "float f(){return X;}\n").unwrap();
        let a = Assets::from_dir(&dir);
        let s = a
            .preprocessed(AssetKind::Glsl, "a.frag", &[("X".into(), "1.0".into())])
            .unwrap();
        assert_eq!(
            s,
            "#version 330 core\n#define X 1.0\nfloat f(){return X;}\nvoid main(){}\n"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
