//! The bad-input corpus (`tests/bad/`, made by `tests/bad/make.py`): every file gives an error
//! naming the file and the reason — never a panic, never an allocation of what a lying header
//! claims — and `fluorender info` exits 1 with one `error:` line per file.

use crate::support::{run, text};
use fluorender::io;
use std::path::PathBuf;

fn corpus() -> Vec<PathBuf> {
    let d = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bad"));
    let mut v: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "py"))
        .collect();
    v.sort();
    assert!(v.len() >= 40, "corpus has {} files", v.len());
    v
}

/// Opens and reads every channel and time point; the first error.
fn read_all(p: &std::path::Path) -> Result<(), io::IoError> {
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "msk" => io::read_mask(p).map(|_| ()),
        "lbl" => io::read_labels(p).map(|_| ()),
        _ => {
            let ds = io::open(p)?;
            for c in 0..ds.info.channels.len() {
                for t in 0..ds.info.time_points {
                    ds.read(c, t)?;
                }
            }
            Ok(())
        }
    }
}

#[test]
fn every_bad_file_is_an_error_naming_the_file() {
    let mut wrong = Vec::new();
    for p in corpus() {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let start = std::time::Instant::now();
        match std::panic::catch_unwind(|| read_all(&p)) {
            Ok(Ok(())) => wrong.push(format!("{name}: read without error")),
            Ok(Err(e)) => {
                let msg = e.to_string();
                if !msg.contains(&name) {
                    wrong.push(format!("{name}: message does not name the file: {msg}"));
                }
                eprintln!("{msg}");
            }
            Err(_) => wrong.push(format!("{name}: panicked")),
        }
        // Refused before allocating: no lying header takes long.
        assert!(
            start.elapsed().as_secs_f64() < 2.0,
            "{name} took {:?}",
            start.elapsed()
        );
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn info_on_bad_files_exits_1_with_one_error_line_each() {
    let files = corpus();
    let args: Vec<String> = std::iter::once("info".to_string())
        .chain(
            files
                .iter()
                .filter(|p| {
                    !p.to_string_lossy().ends_with(".msk") && !p.to_string_lossy().ends_with(".lbl")
                })
                .map(|p| p.display().to_string()),
        )
        .collect();
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&argv, &[("FLUORENDER_MAX_ALLOC_MB", "512")]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{}", text(&o));
    let n = err.lines().filter(|l| l.starts_with("error: ")).count();
    // One per file, plus the summary line.
    assert_eq!(n, argv.len() - 1 + 1, "{}", text(&o));
    let bad = files
        .iter()
        .find(|p| p.to_string_lossy().ends_with("tiff_jpeg.tif"))
        .unwrap();
    let j = run(&["info", "--json", &bad.display().to_string()], &[]);
    assert_eq!(j.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(v["files"][0]["ok"], false);
    assert!(v["files"][0]["error"]
        .as_str()
        .unwrap()
        .contains("tiff_jpeg.tif"));
}
