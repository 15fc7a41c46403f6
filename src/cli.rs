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
    /// Label connected components of a channel and write their statistics table (and labels).
    Components(ComponentsArgs),
    /// Measure rulers (line, polyline, protractor, locator) on a channel; intensity profiles.
    Measure(MeasureArgs),
    /// Channel arithmetic: add, sub, div, and (intersect), mask, delete, fill (holes).
    Calc(CalcArgs),
    /// Colocalisation matrix of two or more channels (methods 0 dot product, 1 min, 2 threshold).
    Colocalize(ColocalizeArgs),
}

/// Which component generator `components` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ComponentMethod {
    /// Exact connected-component labelling (default).
    Exact,
    /// FluoRender's growth-based generator (shuffled ids, stochastic max-label growth).
    Fluorender,
}

/// `components` options.
#[derive(Debug, Args)]
pub struct ComponentsArgs {
    /// The volume file.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// Channel (0-based).
    #[arg(long, default_value_t = 0, value_name = "C")]
    pub channel: usize,
    /// Time point (0-based); default the file's own (the first, or a `_T` file's).
    #[arg(long, value_name = "T")]
    pub time: Option<usize>,
    /// Only voxels selected in this mask (.msk NRRD or an 8-bit TIFF of the same dims).
    #[arg(long, value_name = "M")]
    pub mask: Option<PathBuf>,
    /// Foreground: voxels strictly above this, in the channel's own units (0–255, 0–65535, or
    /// float); with --normalized, in 0–1 of the channel's max value. Default 0 (exact) or 0.5
    /// normalized (fluorender method).
    #[arg(long, value_name = "T")]
    pub threshold: Option<f64>,
    /// Read --threshold as a normalized intensity (1.0 = the channel's max value).
    #[arg(long)]
    pub normalized: bool,
    /// Neighbourhood: 6 (faces), 18 (+ edges) or 26 (+ corners).
    #[arg(long, default_value_t = 26, value_parser = parse_connectivity, value_name = "6|18|26")]
    pub connectivity: u32,
    /// Drop components with fewer voxels.
    #[arg(long, value_name = "N")]
    pub min_size: Option<u64>,
    /// Drop components with more voxels.
    #[arg(long, value_name = "N")]
    pub max_size: Option<u64>,
    /// The statistics table: comma-separated for .csv, tab-separated (FluoRender's) otherwise.
    #[arg(long, value_name = "OUT.csv")]
    pub csv: PathBuf,
    /// Also write the label volume (.lbl NRRD uint32, or .tif).
    #[arg(long, value_name = "OUT.lbl|OUT.tif")]
    pub labels: Option<PathBuf>,
    /// Generator.
    #[arg(long, value_enum, default_value_t = ComponentMethod::Exact)]
    pub method: ComponentMethod,
    /// Implementation (exact: the same labels either way, rust is faster on CPUs; fluorender:
    /// FluoRender's kernels on the device, whose visiting order is the device's).
    #[arg(long, value_enum, default_value_t = crate::compute::Backend::Rust)]
    pub backend: crate::compute::Backend,
    /// Growth rounds of the fluorender method (0 = max(nx, ny, nz)).
    #[arg(long, default_value_t = 30, value_name = "N")]
    pub iterations: u32,
    /// Probe point for the Dist column, physical units.
    #[arg(long, value_parser = parse_point, value_name = "X,Y,Z")]
    pub probe: Option<[f64; 3]>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `measure` options.
#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// The volume file.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// Rulers JSON (see README "Rulers file").
    #[arg(long, value_name = "FILE.json")]
    pub rulers: PathBuf,
    /// Channel (0-based).
    #[arg(long, default_value_t = 0, value_name = "C")]
    pub channel: usize,
    /// Time point (0-based); default the file's own (the first, or a `_T` file's).
    #[arg(long, value_name = "T")]
    pub time: Option<usize>,
    /// Write the intensity profile of every ruler as CSV (and a chart beside it, .svg).
    #[arg(long, value_name = "OUT.csv")]
    pub profile: Option<PathBuf>,
    /// Where to draw the profile chart (default: the --profile path with .svg).
    #[arg(long, value_name = "OUT.svg")]
    pub chart: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `calc` operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CalcOpArg {
    /// clamp(A + B), `A_ADD_B`.
    Add,
    /// clamp(A − B), `A_SUB_B`.
    Sub,
    /// clamp(A / B) where both > 1e−5, `A_DIV_B`.
    Div,
    /// min(A, B), `A_AND_B`.
    And,
    /// A × mask B (a .msk, or a channel whose non-zero voxels are the mask), `A_EXTRACTED`.
    Mask,
    /// A × (1 − mask B), `A_DELETED`.
    Delete,
    /// Fill holes of A above --threshold, `A_FILLED` (no B).
    Fill,
}

/// `calc` options.
#[derive(Debug, Args)]
pub struct CalcArgs {
    /// Operation.
    #[arg(value_enum, value_name = "OP")]
    pub op: CalcOpArg,
    /// First operand (volume file).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// Second operand (volume file; a mask for mask/delete); not used by fill.
    #[arg(value_name = "B")]
    pub b: Option<PathBuf>,
    /// Output volume (.tif/.nrrd); an existing directory gets `<result name>.tif`.
    #[arg(short, long, value_name = "OUT")]
    pub output: PathBuf,
    /// Channel of A (0-based).
    #[arg(long, default_value_t = 0, value_name = "C")]
    pub channel_a: usize,
    /// Channel of B (0-based).
    #[arg(long, default_value_t = 0, value_name = "C")]
    pub channel_b: usize,
    /// Normalized threshold of fill (FluoRender's 0–1).
    #[arg(long, default_value_t = 0.5, value_name = "T")]
    pub threshold: f64,
}

/// `colocalize` options.
#[derive(Debug, Args)]
pub struct ColocalizeArgs {
    /// Channels, as FILE or FILE:C (0-based channel); two or more.
    #[arg(required = true, num_args = 2.., value_name = "FILE[:C]")]
    pub inputs: Vec<String>,
    /// 0 dot product, 1 min value, 2 threshold.
    #[arg(long, default_value_t = 0, value_name = "0|1|2")]
    pub method: u32,
    /// Count voxels instead of summing intensities.
    #[arg(long)]
    pub count: bool,
    /// Per-channel normalized range LOW,HIGH for method 2 (repeat once per channel).
    #[arg(long, value_name = "LOW,HIGH")]
    pub range: Vec<String>,
    /// Entries as a percentage of the row's diagonal.
    #[arg(long)]
    pub ratio: bool,
    /// Only voxels selected in every channel's mask: one .msk per channel, in order.
    #[arg(long, value_name = "M.msk")]
    pub mask: Vec<PathBuf>,
    /// Print JSON instead of a tab-separated matrix.
    #[arg(long)]
    pub json: bool,
}

/// Parses a connectivity: 6, 18 or 26.
pub fn parse_connectivity(s: &str) -> Result<u32, String> {
    match s.trim() {
        "6" => Ok(6),
        "18" => Ok(18),
        "26" => Ok(26),
        _ => Err(format!("{s:?}: use 6, 18 or 26")),
    }
}

/// Parses `X,Y,Z`.
pub fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{s:?} is not X,Y,Z"))?;
    match v.as_slice() {
        [x, y, z] => Ok([*x, *y, *z]),
        _ => Err(format!("{s:?} is not X,Y,Z")),
    }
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
