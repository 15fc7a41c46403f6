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
    /// gzip-compress NRRD output.
    #[arg(long)]
    pub gzip: bool,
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
