//! Runs the filter benchmark now (what `fluorender bench --suite filters` will call):
//!
//! ```sh
//! FLUORENDER_PYTHON=/path/to/venv/bin/python cargo run --release --example bench_filters -- \
//!     [--size 256] [--reps 2] [--out target/bench-filters] [--filters box,gauss,...]
//! cargo run --release --example bench_filters -- --replot filters.json   # redraw filters.svg
//! ```
//!
//! Prints a table and writes `filters.json` and `filters.svg` into the output folder.

use fluorender::assets::Assets;
use fluorender::compute::filter::bench::{self, BenchOptions};
use fluorender::compute::filter::BuiltinFilter;

fn main() -> anyhow::Result<()> {
    let mut opts = BenchOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .ok_or_else(|| anyhow::anyhow!("{a} needs a value"))
        };
        match a.as_str() {
            "--size" => opts.dims = [value()?.parse()?; 3],
            "--reps" => opts.reps = value()?.parse()?,
            "--out" => opts.out_dir = value()?.into(),
            "--replot" => {
                let json = std::path::PathBuf::from(value()?);
                let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json)?)?;
                let svg = json.with_extension("svg");
                bench::chart(&r, &svg).map_err(|e| anyhow::anyhow!("{}: {e}", svg.display()))?;
                println!("wrote {}", svg.display());
                return Ok(());
            }
            "--filters" => {
                opts.filters = value()?
                    .split(',')
                    .map(|n| {
                        BuiltinFilter::from_name(n)
                            .ok_or_else(|| anyhow::anyhow!("unknown filter {n:?}"))
                    })
                    .collect::<anyhow::Result<_>>()?
            }
            other => anyhow::bail!("unknown option {other}"),
        }
    }
    let assets = Assets::embedded();
    let cl = fluorender::compute::open(None, &assets)?;
    let r = bench::run(cl.as_ref(), &assets, &opts)?;
    println!(
        "{:<15} {:>4} {:>11} {:>9} {:>9}   {:>9} {:>7} {:>7}",
        "filter", "type", "opencl ms", "rust ms", "scipy ms", "err opencl", "scipy", "faster"
    );
    let f = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.0}"));
    for row in r["results"].as_array().into_iter().flatten() {
        println!(
            "{:<15} {:>4} {:>11} {:>9} {:>9}   {:>9} {:>7} {:>7}",
            row["filter"].as_str().unwrap_or(""),
            row["type"].as_str().unwrap_or(""),
            f(&row["ms"]["opencl"]),
            f(&row["ms"]["rust"]),
            f(&row["ms"]["scipy"]),
            f(&row["max_error_lsb"]["opencl"]),
            f(&row["max_error_lsb"]["scipy"]),
            row["faster_of_ours"].as_str().unwrap_or(""),
        );
    }
    println!(
        "wrote {}/filters.json and filters.svg",
        opts.out_dir.display()
    );
    Ok(())
}
