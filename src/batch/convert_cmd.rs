//! `fluorender convert INPUT -o OUTPUT [--channel C] [--time T] [--gzip]`: one channel in memory
//! at a time.

use crate::cli::{Compress, ConvertArgs};
use crate::io;
use crate::io::tiff::write::Compression;
use std::borrow::Cow;

pub(super) fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    if let (Ok(a), Ok(b)) = (args.volume.input.canonicalize(), args.output.canonicalize()) {
        if a == b {
            return Err(crate::batch::UsageError(format!(
                "{}: the output is the input; write to another file",
                args.output.display()
            ))
            .into());
        }
    }
    let ds = io::open(&args.volume.input)?;
    let info = &ds.info;
    let nc = info.channels.len();
    let nt = info.time_points;
    for (what, idx, count) in [
        ("channel", args.volume.channel, nc),
        ("time point", args.volume.time, nt),
    ] {
        if let Some(i) = idx {
            if i >= count {
                return Err(io::IoError::OutOfRange {
                    path: args.volume.input.clone(),
                    what,
                    index: i,
                    count,
                }
                .into());
            }
        }
    }
    let channels: Vec<usize> = args
        .volume
        .channel
        .map_or_else(|| (0..nc).collect(), |c| vec![c]);
    let times: Vec<usize> = args
        .volume
        .time
        .map_or_else(|| (0..nt).collect(), |t| vec![t]);
    let Some(ch0) = info.channels.get(channels[0]) else {
        anyhow::bail!("{}: no channel to convert", args.volume.input.display());
    };
    let is_tiff = matches!(
        args.output
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("tif" | "tiff")
    );
    if args.compress == Compress::Lzw && !is_tiff {
        return Err(crate::batch::UsageError(
            "--compress lzw is for TIFF output; NRRD takes --compress deflate (gzip)".into(),
        )
        .into());
    }
    let opts = io::WriteOptions {
        gzip: args.compress == Compress::Deflate,
        tiff_compression: match args.compress {
            Compress::None => Compression::None,
            Compress::Lzw => Compression::Lzw,
            Compress::Deflate => Compression::Deflate,
        },
        bigtiff: None,
    };
    let start = std::time::Instant::now();
    let mut get = |c: usize, t: usize| -> Result<Cow<'_, crate::volume::Volume>, io::Fault> {
        ds.read(channels[c], times[t])
            .map(Cow::Owned)
            .map_err(|e| io::Fault::Invalid(e.to_string()))
    };
    io::write_streamed(
        &args.output,
        ch0.dims,
        ch0.sample_type,
        ch0.spacing,
        &ch0.unit,
        channels.len(),
        times.len(),
        &mut get,
        opts,
    )?;
    let peak = io::bench::peak_rss_bytes()
        .map_or("?".to_string(), |b| format!("{:.1}", b as f64 / 1048576.0));
    eprintln!(
        "fluorender convert: {} → {}: {} channel(s) × {} time point(s) of {}×{}×{} {:?} in {} ms, peak memory {peak} MiB",
        args.volume.input.display(),
        args.output.display(),
        channels.len(),
        times.len(),
        ch0.dims[0],
        ch0.dims[1],
        ch0.dims[2],
        ch0.sample_type,
        start.elapsed().as_millis()
    );
    Ok(())
}
