//! `cargo bench --bench io`: load throughput (MB/s) of uncompressed / LZW / Deflate TIFF and
//! gzip NRRD against tifffile / pynrrd in the same run (see `fluorender::io::bench`). Prints the
//! JSON report. Options by environment: `FLUORENDER_BENCH_DIMS=WxHxD`,
//! `FLUORENDER_BENCH_PYTHON=/path/to/python` (empty: no comparison).

fn main() {
    // `cargo test --all-targets` runs bench binaries without `--bench`: do nothing then.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let mut opts = fluorender::io::bench::BenchOptions::default();
    if let Ok(d) = std::env::var("FLUORENDER_BENCH_DIMS") {
        let v: Vec<u32> = d.split('x').filter_map(|s| s.parse().ok()).collect();
        if v.len() == 3 {
            opts.dims = [v[0], v[1], v[2]];
        }
    }
    if let Ok(p) = std::env::var("FLUORENDER_BENCH_PYTHON") {
        opts.python = Some(p);
    }
    match fluorender::io::bench::io_benchmark(&opts) {
        Ok(v) => println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
