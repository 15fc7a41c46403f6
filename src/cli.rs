//! Command-line definitions (clap derive; doc comments are the help text).

use crate::gpu::GlBackend;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// FluoRender in Rust: many-channel fluorescence volume rendering and freehand segmentation.
///
/// Every operation runs headless from the command line. Exit status: 0 success, 1 runtime
/// error, 2 usage error.
#[derive(Debug, Parser)]
#[command(name = "fluorender", version, propagate_version = true)]
pub struct Cli {
    /// Log level on stderr.
    #[arg(long, global = true, value_enum, default_value_t = LogLevel::Warn, value_name = "LEVEL")]
    pub log: LogLevel,
    /// OpenGL backend: osmesa (software, off-screen), egl (headless EGL device), window, or
    /// auto (a window where one is wanted and a display exists, else EGL, else OSMesa).
    #[arg(long, global = true, value_enum, default_value_t = GlBackend::Auto, value_name = "BACKEND")]
    pub gl: GlBackend,
    /// OpenCL device: `P:D` (platform and device index, see `doctor`) or part of its name.
    /// Default: the first GPU, else the first CPU device.
    #[arg(
        long,
        global = true,
        env = "FLUORENDER_CL_DEVICE",
        value_name = "P:D|NAME"
    )]
    pub cl_device: Option<String>,
    /// Read shaders and kernels from DIR/glsl and DIR/opencl instead of the copies embedded in
    /// the binary (for editing them without rebuilding; e.g. `--asset-dir .` in the repository).
    #[arg(long, global = true, env = "FLUORENDER_ASSET_DIR", value_name = "DIR")]
    pub asset_dir: Option<PathBuf>,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// `--log` levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LogLevel {
    /// Only lost work.
    Error,
    /// Recovered problems too (default).
    Warn,
    /// Rare user-facing events.
    Info,
    /// Resource creation.
    Debug,
    /// Per frame.
    Trace,
}

impl LogLevel {
    /// The tracing level.
    pub fn level(self) -> tracing::Level {
        match self {
            LogLevel::Error => tracing::Level::ERROR,
            LogLevel::Warn => tracing::Level::WARN,
            LogLevel::Info => tracing::Level::INFO,
            LogLevel::Debug => tracing::Level::DEBUG,
            LogLevel::Trace => tracing::Level::TRACE,
        }
    }
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Report the OpenGL backends, OpenCL platforms and devices, and the paths the program will use.
    Doctor(DoctorArgs),
    /// Render to an image file.
    Render(RenderArgs),
    /// Describe volume files: format, dims, channels, time points, sample type, spacing, value range.
    Info(InfoArgs),
    /// Convert a volume file to another format (.tif/.tiff, .nrrd/.nhdr); voxel values unchanged.
    Convert(ConvertArgs),
    /// Filter one channel with an OpenCL kernel in FluoRender's kernel_main form (--kernel) or
    /// a built-in filter (--builtin) and write the result.
    Filter(FilterArgs),
}

/// `filter` options.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["kernel", "builtin"])))]
pub struct FilterArgs {
    /// OpenCL C file in FluoRender's form: `__kernel void kernel_main(read_only image3d_t data,
    /// __global DWL* result, unsigned int x, unsigned int y, unsigned int z)` (README "Filters").
    #[arg(long, value_name = "FILE.cl")]
    pub kernel: Option<PathBuf>,
    /// A built-in filter (FluoRender's shipped kernels).
    #[arg(long, value_enum, value_name = "NAME")]
    pub builtin: Option<crate::compute::filter::BuiltinFilter>,
    /// The volume file to read.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// The volume file to write (.tif/.tiff or .nrrd/.nhdr).
    #[arg(short, long, value_name = "OUT.tif")]
    pub output: PathBuf,
    /// Channel of INPUT (0-based; default 0).
    #[arg(long, value_name = "C")]
    pub channel: Option<usize>,
    /// Time point of INPUT (0-based; default 0).
    #[arg(long, value_name = "T")]
    pub time: Option<usize>,
    /// Run N times; passes after the first run in place on the result.
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Replace the channel (keep its name) instead of making `<name>_CL`; a channel whose name
    /// contains `_CL` is always filtered in place, as in FluoRender.
    #[arg(long)]
    pub in_place: bool,
    /// opencl or rust; default: OpenCL for --kernel, the measured default for --builtin.
    #[arg(long, value_enum, value_name = "BACKEND")]
    pub backend: Option<crate::compute::Backend>,
    /// Brick size in voxels per side (OpenCL runs brick by brick).
    #[arg(long, default_value_t = crate::compute::filter::DEFAULT_BRICK_SIZE, value_name = "N", value_parser = clap::value_parser!(u32).range(2..))]
    pub brick_size: u32,
    /// How far (voxels) a --kernel reads around the voxel it writes; bricks get this much
    /// neighbourhood so results have no seams (default 8).
    #[arg(long, value_name = "N")]
    pub halo: Option<u32>,
    /// Print what was done as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `info` options.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Files to describe (TIFF, OME-TIFF, ImageJ hyperstacks, `_T` sequences, NRRD, .msk, .lbl).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print JSON (stable layout, see README).
    #[arg(long)]
    pub json: bool,
    /// Read headers only: skip the value ranges (which read every voxel).
    #[arg(long)]
    pub header_only: bool,
}

/// `convert` options.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The file to read.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// The file to write; the format follows the extension (.tif/.tiff: ImageJ TIFF; .nrrd/.nhdr: NRRD).
    #[arg(short, long, value_name = "OUTPUT")]
    pub output: PathBuf,
    /// Write only this channel (0-based); default all.
    #[arg(long, value_name = "C")]
    pub channel: Option<usize>,
    /// Write only this time point (0-based); default all (TIFF) — NRRD needs one.
    #[arg(long, value_name = "T")]
    pub time: Option<usize>,
    /// Compression: none (default), lzw (TIFF only), deflate (TIFF Deflate, NRRD gzip).
    #[arg(long, value_enum, default_value_t = Compress::None, value_name = "KIND")]
    pub compress: Compress,
}

/// `convert --compress` kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Compress {
    /// Uncompressed.
    None,
    /// LZW with predictor (TIFF).
    Lzw,
    /// Deflate with predictor (TIFF) or gzip (NRRD).
    Deflate,
}

/// `doctor` options.
#[derive(Debug, Args)]
pub struct DoctorArgs {
    /// Print the report as JSON (stable layout, see README).
    #[arg(long)]
    pub json: bool,
    /// Also open a window to probe the window backend (needs a display).
    #[arg(long)]
    pub window: bool,
    /// Also run the GL⇄CL round trip (host → CL image → kernel → host → GL texture → host)
    /// and report whether the values survived.
    #[arg(long)]
    pub self_test: bool,
}

/// `render` options.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Render the embedded demo atlas (96 procedural clonal units in a 256×256×128 brain).
    #[arg(long, required = true)]
    pub demo: bool,
    /// Number of demo channels to draw (1..=1024).
    #[arg(long, default_value_t = crate::volume::demo::DEFAULT_CHANNELS, value_name = "N")]
    pub channels: usize,
    /// Output PNG.
    #[arg(
        short,
        long,
        default_value = "fluorender-demo.png",
        value_name = "OUT.png"
    )]
    pub output: PathBuf,
    /// Image size.
    #[arg(long, default_value = "512x512", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Print what was done as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parses `WxH` (each 1..=16384).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("{s:?} is not WxH, e.g. 512x512"))?;
    let p = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("{v:?} is not a whole number"))?;
        if (1..=16384).contains(&n) {
            Ok(n)
        } else {
            Err(format!("{n} is outside 1..=16384"))
        }
    };
    Ok((p(w)?, p(h)?))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("512x256").unwrap(), (512, 256));
        assert_eq!(parse_size("64X64").unwrap(), (64, 64));
        assert!(parse_size("0x5").is_err());
        assert!(parse_size("12").is_err());
        assert!(parse_size("axb").is_err());
    }

    #[test]
    fn cli_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
