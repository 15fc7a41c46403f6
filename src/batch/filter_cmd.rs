//! `fluorender filter (--kernel FILE.cl | --builtin NAME) INPUT -o OUT [--channel C] [--time T]
//! [--repeat N] [--in-place] [--backend opencl|rust] [--brick-size N] [--halo N] [--json]`:
//! one channel in, the filtered channel out. The work is `compute::filter::filter_volume`.

use super::UsageError;
use crate::assets::Assets;
use crate::cli::{Cli, FilterArgs};
use crate::compute::filter::{filter_volume, FilterError, FilterKernel, FilterOptions};
use crate::compute::{self, Backend};
use crate::io;

/// What `filter` did, as printed with `--json`.
#[derive(Debug, serde::Serialize)]
pub struct FilterSummary {
    /// The input file.
    pub input: String,
    /// The output file.
    pub output: String,
    /// The kernel file or `builtin NAME`.
    pub kernel: String,
    /// The result channel's name (`<name>_CL`, or the source's in place).
    pub channel: String,
    /// Volume size.
    pub dims: [u32; 3],
    /// Which backend ran.
    pub backend: Backend,
    /// OpenCL device used, if any.
    pub device: Option<String>,
    /// Bricks per pass.
    pub bricks: usize,
    /// Passes.
    pub passes: u32,
    /// Milliseconds filtering (not reading or writing).
    pub filter_ms: f64,
}

fn usage_or_runtime(e: FilterError) -> anyhow::Error {
    if e.is_usage() {
        UsageError(e.to_string()).into()
    } else {
        e.into()
    }
}

pub(super) fn run(cli: &Cli, args: &FilterArgs, assets: &Assets) -> anyhow::Result<()> {
    let kernel = match (&args.kernel, args.builtin) {
        (Some(path), None) => {
            if args.backend == Some(Backend::Rust) {
                return Err(UsageError(format!(
                    "{}: --backend rust runs only the built-in filters (--builtin NAME); a user kernel runs on OpenCL (--backend opencl)",
                    path.display()
                ))
                .into());
            }
            FilterKernel::from_file(path)?
        }
        (None, Some(b)) => FilterKernel::Builtin(b),
        _ => {
            return Err(UsageError("give either --kernel FILE.cl or --builtin NAME".into()).into())
        }
    };
    let volume = args.volume.read()?;
    // No device is needed for a Rust run; a missing one is reported by filter_volume when
    // OpenCL is asked for.
    let cl = if args.backend == Some(Backend::Rust) {
        None
    } else {
        compute::open(cli.cl_device.as_deref(), assets)?
    };
    let opts = FilterOptions {
        backend: args.backend,
        repeat: args.repeat,
        in_place: args.in_place,
        brick_size: args.brick_size,
        halo: args.halo,
    };
    let out =
        filter_volume(cl.as_ref(), assets, &volume, &kernel, &opts).map_err(usage_or_runtime)?;
    io::write_volume(&args.output, &out.volume)?;
    let summary = FilterSummary {
        input: args.volume.input.display().to_string(),
        output: args.output.display().to_string(),
        kernel: kernel.label(),
        channel: out.volume.name.clone(),
        dims: out.volume.dims,
        backend: out.backend,
        device: match out.backend {
            Backend::Opencl => cl.as_ref().map(|c| c.device_name().to_string()),
            Backend::Rust => None,
        },
        bricks: out.bricks,
        passes: out.passes,
        filter_ms: out.elapsed_ms,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let [nx, ny, nz] = summary.dims;
        println!(
            "fluorender filter: {} on {} ({nx}×{ny}×{nz}) → {} as {}",
            summary.kernel, summary.input, summary.output, summary.channel
        );
        println!(
            "  {} pass(es) on {}{}, {} brick(s) per pass, {:.0} ms",
            summary.passes,
            match summary.backend {
                Backend::Opencl => "OpenCL",
                Backend::Rust => "Rust",
            },
            summary
                .device
                .as_ref()
                .map(|d| format!(" ({d})"))
                .unwrap_or_default(),
            summary.bricks,
            summary.filter_ms
        );
    }
    Ok(())
}
