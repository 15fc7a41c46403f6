//! Components benchmark: `cargo bench --bench components [-- --dims 512x512x256 --reps 3
//! --opencl --no-python]`. Prints the JSON report of `fluorender::analysis::bench::run`
//! (26-connected labelling, Rust vs cc3d vs scipy.ndimage.label in the same run) and writes
//! it to `target/bench-components.json`. Set `FLUORENDER_BENCH_PYTHON` to a Python that has
//! `cc3d` and `scipy` (e.g. a virtual environment's `bin/python`).

use fluorender::analysis::bench::{run, BenchOptions};

fn main() {
    // `cargo test --all-targets` (ci/test) runs bench targets too, without `--bench`: only
    // check that it builds then.
    if !std::env::args().any(|a| a == "--bench") {
        eprintln!("components bench: not run (use cargo bench --bench components)");
        return;
    }
    let mut opts = BenchOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--dims" => {
                if let Some(d) = args.next().and_then(|s| fluorender_dims(&s)) {
                    opts.dims = d;
                }
            }
            "--reps" => {
                if let Some(r) = args.next().and_then(|s| s.parse().ok()) {
                    opts.reps = r;
                }
            }
            "--opencl" => opts.opencl = true,
            "--no-python" => opts.skip_python = true,
            _ => {} // cargo bench passes --bench
        }
    }
    let cl = if opts.opencl {
        fluorender::compute::open(None, &fluorender::assets::Assets::embedded()).unwrap_or(None)
    } else {
        None
    };
    let report = run(&opts, cl.as_ref());
    let text = serde_json::to_string_pretty(&report).unwrap_or_default();
    println!("{text}");
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-components.json");
    if let Err(e) = std::fs::write(&out, &text) {
        eprintln!("{}: {e}", out.display());
    }
}

fn fluorender_dims(s: &str) -> Option<[u32; 3]> {
    let v: Vec<u32> = s.split('x').filter_map(|p| p.parse().ok()).collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}
