//! Data-file path resolution as FluoRender's `DataManager::SearchProjectPath` (§7.1): the path as
//! written (relative to the working directory), then successively longer tails of it under the
//! project's folder, then a recursive search of the project's folder for the file name.

use std::path::{Path, PathBuf};

/// How deep the recursive search goes below the project folder.
const MAX_DEPTH: usize = 8;
/// How many directory entries the recursive search looks at before it gives up.
const MAX_ENTRIES: usize = 200_000;

/// Where a path was looked for and whether it was found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Resolution {
    /// The file found, if any.
    pub found: Option<PathBuf>,
    /// Every candidate tried, in order (the recursive search is listed as `DIR/**/NAME`).
    pub searched: Vec<String>,
}

/// The components of a path as written, with Windows separators and drive prefixes handled and
/// `.`/`..` dropped.
fn components(written: &str) -> Vec<String> {
    let unified = written.replace('\\', "/");
    let mut parts: Vec<String> = unified
        .split('/')
        .filter(|p| !p.is_empty() && *p != "." && *p != "..")
        .map(str::to_string)
        .collect();
    if parts
        .first()
        .is_some_and(|p| p.len() == 2 && p.ends_with(':'))
    {
        parts.remove(0);
    }
    parts
}

/// Resolves `written` (a project's `path` value) for a project in `project_dir`.
pub fn resolve(written: &str, project_dir: &Path) -> Resolution {
    let mut searched = Vec::new();
    let as_written = PathBuf::from(written.replace('\\', "/"));
    searched.push(as_written.display().to_string());
    if !written.is_empty() && as_written.is_file() {
        return Resolution {
            found: Some(as_written),
            searched,
        };
    }
    let parts = components(written);
    for k in 1..=parts.len() {
        let mut p = project_dir.to_path_buf();
        for c in &parts[parts.len() - k..] {
            p.push(c);
        }
        searched.push(p.display().to_string());
        if p.is_file() {
            return Resolution {
                found: Some(p),
                searched,
            };
        }
    }
    if let Some(name) = parts.last() {
        searched.push(format!("{}/**/{name}", project_dir.display()));
        if let Some(p) = search(project_dir, name) {
            return Resolution {
                found: Some(p),
                searched,
            };
        }
    }
    Resolution {
        found: None,
        searched,
    }
}

/// Breadth-first search of `dir` for a file called `name` (exact match first, then ignoring
/// ASCII case); bounded in depth and entries.
fn search(dir: &Path, name: &str) -> Option<PathBuf> {
    let mut level = vec![dir.to_path_buf()];
    let mut seen = 0usize;
    let mut folded: Option<PathBuf> = None;
    for _ in 0..=MAX_DEPTH {
        let mut next = Vec::new();
        for d in &level {
            let Ok(rd) = std::fs::read_dir(d) else {
                continue;
            };
            let mut entries: Vec<_> = rd.flatten().collect();
            entries.sort_by_key(|e| e.file_name());
            for e in entries {
                seen += 1;
                if seen > MAX_ENTRIES {
                    return folded;
                }
                // Follows links (a linked data folder is common); depth and entries bound cycles.
                let Ok(meta) = std::fs::metadata(e.path()) else {
                    continue;
                };
                let fname = e.file_name();
                if meta.is_dir() {
                    next.push(e.path());
                } else if fname == std::ffi::OsStr::new(name) {
                    return Some(e.path());
                } else if folded.is_none() && fname.to_string_lossy().eq_ignore_ascii_case(name) {
                    folded = Some(e.path());
                }
            }
        }
        if folded.is_some() || next.is_empty() {
            break;
        }
        level = next;
    }
    folded
}

/// `target` written relative to `base` when it lies below it (with `/` separators), else
/// absolute — how a saved project refers to its data.
pub fn relative_to(target: &Path, base: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (t, b) = (abs(target), abs(base));
    // Lexically first (keeps a symlinked data folder relative), then with links resolved.
    let lexical = target.strip_prefix(base).ok().filter(|r| {
        !r.components()
            .any(|c| matches!(c, std::path::Component::ParentDir))
    });
    match lexical
        .map(Path::to_path_buf)
        .ok_or(())
        .or_else(|_| t.strip_prefix(&b).map(Path::to_path_buf))
    {
        Ok(rel) => {
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            format!("./{}", parts.join("/"))
        }
        Err(_) => t.display().to_string(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn tails_then_search() {
        let d = std::env::temp_dir().join(format!("fr-paths-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("Data/deep")).unwrap();
        std::fs::write(d.join("Data/zf.tif"), b"x").unwrap();
        std::fs::write(d.join("Data/deep/other.tif"), b"x").unwrap();
        // ./DATA/zf.tif: DATA differs in case, so the tails miss and the search finds it.
        let r = resolve("./DATA/zf.tif", &d);
        assert_eq!(r.found.as_deref(), Some(d.join("Data/zf.tif").as_path()));
        assert_eq!(r.searched.len(), 4, "{:?}", r.searched);
        // A Windows path whose tail exists under the project folder.
        let r = resolve("C:\\Users\\x\\Data\\zf.tif", &d);
        assert_eq!(r.found.as_deref(), Some(d.join("Data/zf.tif").as_path()));
        let r = resolve("/nowhere/other.tif", &d);
        assert_eq!(
            r.found.as_deref(),
            Some(d.join("Data/deep/other.tif").as_path())
        );
        // As written (here absolute; relative ones are relative to the working directory).
        let abs = d.join("Data/deep/other.tif");
        let r = resolve(abs.to_str().unwrap(), Path::new("/nonexistent"));
        assert_eq!(r.found.as_deref(), Some(abs.as_path()));
        assert_eq!(r.searched.len(), 1);
        let r = resolve("missing.tif", &d);
        assert!(r.found.is_none());
        assert_eq!(relative_to(&d.join("Data/zf.tif"), &d), "./Data/zf.tif");
        let _ = std::fs::remove_dir_all(&d);
    }
}
