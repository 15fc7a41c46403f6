//! Command-line definitions (clap derive; doc comments are the help text).

use crate::gpu::GlBackend;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// A usage error found after parsing (exit status 2): a flag's value the command cannot use, a
/// missing input, a script that does not parse.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// FluoRender in Rust: many-channel fluorescence volume rendering and freehand segmentation.
///
/// Without a subcommand, opens the desktop window on FILES (volumes, or one .vrp project) or,
/// with none, on the embedded demo atlas. Every operation also runs headless through a
/// subcommand. Exit status: 0 success, 1 runtime error, 2 usage error.
#[derive(Debug, Parser)]
#[command(
    name = "fluorender",
    version,
    propagate_version = true,
    subcommand_negates_reqs = true,
    override_usage = "fluorender [OPTIONS] [FILES]...      (the desktop window)\n       fluorender [OPTIONS] <COMMAND> ...  (headless)"
)]
pub struct Cli {
    /// The desktop window's options (when no subcommand is given).
    #[command(flatten)]
    pub desktop: DesktopArgs,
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
    /// What to do (none: open the desktop window).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Options of the desktop window (`fluorender [FILES]`).
#[derive(Debug, Args)]
pub struct DesktopArgs {
    /// Volume files (TIFF, NRRD…) or one FluoRender project (.vrp) to open; none opens the
    /// embedded demo atlas.
    #[arg(value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Run a JSON script of UI actions in the window (the `script` subcommand's format; its
    /// `size` is the render view's size), one action per frame once the previous action's
    /// frame has finished drawing; exit when it ends (status 1 if an action failed).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Close the window after N frames (and after the script, if any).
    #[arg(long, value_name = "N")]
    pub exit_after_frames: Option<u64>,
    /// Window size in pixels (default 1400x900, or what the script's view size needs).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub window_size: Option<(u32, u32)>,
    /// Largest brick edge in voxels. FluoRender's streaming default is 256; the window uses 64
    /// so that one brick (the most a frame may overrun its budget by) stays short on software
    /// GL (see README, "Desktop").
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub brick_size: u32,
    /// Time budget of one frame in ms (FluoRender `up_time`): the view draws what fits and
    /// refines over the next frames.
    #[arg(long = "up-time", default_value_t = 100.0, value_name = "MS")]
    pub up_time_ms: f64,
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
    /// Run benchmarks and write results.json, SVG charts and index.html.
    Bench(BenchArgs),
    /// Drive the application without a person: run a JSON script of UI actions (load, select a
    /// channel, set a property, paint a stroke at pixel coordinates, undo, screenshot…).
    Script(ScriptArgs),
    /// Describe volume files: format, dims, channels, time points, sample type, spacing, value range.
    Info(InfoArgs),
    /// Convert a volume file to another format (.tif/.tiff, .nrrd/.nhdr); voxel values unchanged.
    Convert(ConvertArgs),
    /// Filter one channel with an OpenCL kernel in FluoRender's kernel_main form (--kernel) or
    /// a built-in filter (--builtin) and write the result.
    Filter(FilterArgs),
    /// Brush segmentation: apply a script of strokes drawn on a view, write the 3-D mask.
    Segment(SegmentArgs),
    /// Label connected components of a channel and write their statistics table (and labels).
    Components(ComponentsArgs),
    /// Measure rulers (line, polyline, protractor, locator) on a channel; intensity profiles.
    Measure(MeasureArgs),
    /// Channel arithmetic: add, sub, div, and (intersect), mask, delete, fill (holes).
    Calc(CalcArgs),
    /// Colocalisation matrix of two or more channels (methods 0 dot product, 1 min, 2 threshold).
    Colocalize(ColocalizeArgs),
    /// Describe FluoRender projects (.vrp): channels with their settings and resolved data
    /// paths, groups, view, camera (`info` routes .vrp files here too).
    ProjectInfo(ProjectInfoArgs),
    /// Open a FluoRender project (2.24 INI or 2.34 XML) and save it as a FluoRender 2.34 XML
    /// project (data paths relative to the new file's folder; unknown keys kept).
    ProjectSave(ProjectSaveArgs),
}

/// `project-info` options.
#[derive(Debug, Args)]
pub struct ProjectInfoArgs {
    /// Project files (.vrp).
    #[arg(required = true, value_name = "P.vrp")]
    pub files: Vec<PathBuf>,
    /// Print JSON (see README, "Projects").
    #[arg(long)]
    pub json: bool,
}

/// `project-save` options.
#[derive(Debug, Args)]
pub struct ProjectSaveArgs {
    /// The project to read.
    #[arg(value_name = "IN.vrp")]
    pub input: PathBuf,
    /// The project to write (FluoRender 2.34 XML).
    #[arg(short, long, value_name = "OUT.vrp")]
    pub output: PathBuf,
}

/// The one volume file a command reads (`INPUT`) and which channel (`--channel C`) and time
/// point (`--time T`) of it: flattened into `components`, `measure`, `filter` and `convert`.
///
/// The flags are the same everywhere; what an unset one means is each command's, so each sets
/// its own help (`mut_arg`) and default:
/// - `components`, `measure`: `--channel` defaults to 0 (shown in --help); no --time reads
///   the file's own time point (the first, or a `_T` file's) — these doc comments.
/// - `filter`: no default shown; unset reads channel 0 and the file's own time point
///   ([`io::read_volume`](crate::io::read_volume)), as before.
/// - `convert`: unset means every channel / every time point, so no default can stand in.
#[derive(Debug, Args)]
pub struct VolumeInput {
    /// The volume file.
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// Channel (0-based).
    #[arg(long, value_name = "C")]
    pub channel: Option<usize>,
    /// Time point (0-based); default the file's own (the first, or a `_T` file's).
    #[arg(long, value_name = "T")]
    pub time: Option<usize>,
}

impl VolumeInput {
    /// The channel, 0 where none was given.
    pub fn channel_or_first(&self) -> usize {
        self.channel.unwrap_or(0)
    }

    /// Reads the channel (0 where unset) at the time point (the file's own where unset).
    pub fn read(&self) -> Result<crate::volume::Volume, crate::io::IoError> {
        crate::io::read_volume(&self.input, self.channel, self.time)
    }
}

/// `segment` options.
///
/// The strokes are in pixels of the image `render` would draw with the same `--size` and view
/// flags (same camera). The script format is in README ("segment"). Prints a JSON summary.
#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// Volume files; their channels are listed in order (see `--channel`).
    #[arg(value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// Use the embedded demo atlas with N channels instead of files (default 8).
    #[arg(long, num_args = 0..=1, default_missing_value = "8", value_name = "N")]
    pub demo: Option<usize>,
    /// The stroke script (JSON).
    #[arg(long, value_name = "FILE.json")]
    pub strokes: PathBuf,
    /// The mask to write (.msk / .nrrd: 8-bit NRRD; .tif: 8-bit TIFF).
    #[arg(short, long, value_name = "MASK")]
    pub output: PathBuf,
    /// Start from this mask instead of an empty one.
    #[arg(long, value_name = "MASK")]
    pub mask: Option<PathBuf>,
    /// Also write the selection as a volume (data × mask), e.g. OUT.tif.
    #[arg(long, value_name = "OUT")]
    pub extract: Option<PathBuf>,
    /// Also write the rest (data × (1 − mask)).
    #[arg(long, value_name = "OUT")]
    pub delete: Option<PathBuf>,
    /// The channel to segment (index over all inputs' channels, 0-based).
    #[arg(long, default_value_t = 0, value_name = "C")]
    pub channel: usize,
    /// Time point of the inputs (0-based, as `render`).
    #[arg(long, default_value_t = 0, value_name = "T")]
    pub time: usize,
    /// Compute backend; default the fastest measured on CPUs (rust), see README.
    #[arg(long, value_enum, value_name = "opencl|rust")]
    pub backend: Option<crate::compute::Backend>,
    /// View size (as `render`).
    #[arg(long, default_value = "512x512", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Object rotation in degrees (as `render`).
    #[arg(long, default_value = "0,0,0", value_parser = parse_vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub rotate: [f64; 3],
    /// Zoom factor (as `render`).
    #[arg(long, default_value_t = 1.0, value_name = "F")]
    pub zoom: f64,
    /// Perspective projection (as `render`).
    #[arg(long)]
    pub persp: bool,
    /// 3-D gamma of every channel (as `render`; the brush sees the display's transfer function).
    #[arg(long, value_name = "G")]
    pub gamma: Option<f64>,
}

/// `filter` options.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["kernel", "builtin"])))]
#[command(mut_arg("input", |a| a.help("The volume file to read")))]
#[command(mut_arg("channel", |a| a.help("Channel of INPUT (0-based; default 0)")))]
#[command(mut_arg("time", |a| a.help("Time point of INPUT (0-based; default 0)")))]
pub struct FilterArgs {
    /// OpenCL C file in FluoRender's form: `__kernel void kernel_main(read_only image3d_t data,
    /// __global DWL* result, unsigned int x, unsigned int y, unsigned int z)` (README "Filters").
    #[arg(long, value_name = "FILE.cl")]
    pub kernel: Option<PathBuf>,
    /// A built-in filter (FluoRender's shipped kernels).
    #[arg(long, value_enum, value_name = "NAME")]
    pub builtin: Option<crate::compute::filter::BuiltinFilter>,
    /// The volume file to write (.tif/.tiff or .nrrd/.nhdr).
    #[arg(short, long, value_name = "OUT.tif")]
    pub output: PathBuf,
    /// INPUT, --channel, --time (after --output, where they were listed before).
    #[command(flatten)]
    pub volume: VolumeInput,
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
#[command(mut_arg("channel", |a| a.default_value("0")))]
pub struct ComponentsArgs {
    /// INPUT, --channel (default 0), --time.
    #[command(flatten)]
    pub volume: VolumeInput,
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
#[command(mut_arg("channel", |a| a.default_value("0")))]
pub struct MeasureArgs {
    /// Rulers JSON (see README "Rulers file").
    #[arg(long, value_name = "FILE.json")]
    pub rulers: PathBuf,
    /// INPUT, --channel (default 0), --time (after --rulers, where they were listed before).
    #[command(flatten)]
    pub volume: VolumeInput,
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
#[command(mut_arg("input", |a| a.help("The file to read")))]
#[command(mut_arg("channel", |a| a.help("Write only this channel (0-based); default all")))]
#[command(mut_arg("time", |a| a.help("Write only this time point (0-based); default all (TIFF) — NRRD needs one")))]
pub struct ConvertArgs {
    /// The file to write; the format follows the extension (.tif/.tiff: ImageJ TIFF; .nrrd/.nhdr: NRRD).
    #[arg(short, long, value_name = "OUTPUT")]
    pub output: PathBuf,
    /// INPUT, --channel, --time: unset means every channel / time point.
    #[command(flatten)]
    pub volume: VolumeInput,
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

/// `script` options.
#[derive(Debug, Args)]
pub struct ScriptArgs {
    /// The script (README "script"): `{ "size": [w, h], "actions": [ { "action": … }, … ] }`.
    #[arg(value_name = "FILE.json")]
    pub script: PathBuf,
    /// Print the log as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `bench` options.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which suite.
    #[arg(long, value_enum, default_value_t = crate::bench::Suite::All)]
    pub suite: crate::bench::Suite,
    /// Small sizes: finishes in under two minutes on 2 cores.
    #[arg(long)]
    pub quick: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Python with the peer tools (see `benches/peers/setup`); default
    /// `benches/peers/.venv/bin/python` when it exists, else `python3`. Peers that are missing
    /// are reported as missing.
    #[arg(long, env = "FLUORENDER_PYTHON", value_name = "PATH")]
    pub python: Option<PathBuf>,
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
///
/// The view: `--rotate X,Y,Z` turns the data by degrees about the volume centre in FluoRender's
/// order (about X, then the rotated Y, then the twice-rotated Z); `--rotate 0,0,0` looks down the
/// volume's −Z axis with X to the right and Y up, in orthographic projection. `--json` prints the
/// 4×4 matrix that takes voxel coordinates (x, y, z, 1) of each channel to pixel coordinates of
/// the image (divide by the 4th component; origin top-left, y down).
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Render a FluoRender project (.vrp, 2.24 INI or 2.34 XML): its volumes, groups, settings
    /// and camera. View flags given explicitly (--rotate, --zoom, --persp, --mix, --mode,
    /// --gamma, --alpha, --colormap, --sample-rate, --channels, --brick-size, --shading,
    /// --noise-reduction) override it.
    #[arg(long, value_name = "P.vrp", conflicts_with_all = ["demo", "inputs"])]
    pub project: Option<PathBuf>,
    /// Volume files to render (every channel of each; TIFF, OME-TIFF, ImageJ, NRRD, `_T` sequences).
    #[arg(value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// Time point of the inputs (0-based).
    #[arg(long, default_value_t = 0, value_name = "T")]
    pub time: usize,
    /// Also write the image in float as a 4-channel TIFF (top row first), for quantitative
    /// checks: R, G, B the finished image over the background (the base buffer, as
    /// FluoRender's 32-bit capture), A the data's coverage (the output buffer's alpha).
    #[arg(long, value_name = "OUT.tif")]
    pub float: Option<PathBuf>,
    /// Render the embedded demo atlas (procedural clonal units in a 256×256×128 brain); the
    /// optional value is the number of channels (default 96).
    #[arg(long, num_args = 0..=1, default_missing_value = "96", value_name = "N")]
    pub demo: Option<usize>,
    /// Output PNG.
    #[arg(short, long, default_value = "fluorender.png", value_name = "OUT.png")]
    pub output: PathBuf,
    /// Image size.
    #[arg(long, default_value = "512x512", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Object rotation in degrees.
    #[arg(long, default_value = "0,0,0", value_parser = parse_vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub rotate: [f64; 3],
    /// Zoom factor (FluoRender's scale).
    #[arg(long, default_value_t = 1.0, value_name = "F")]
    pub zoom: f64,
    /// Perspective instead of orthographic projection.
    #[arg(long)]
    pub persp: bool,
    /// How channels combine.
    #[arg(long, value_enum, default_value_t = crate::scene::MixMode::Composite)]
    pub mix: crate::scene::MixMode,
    /// Volume rendering (dvr) or maximum intensity projection (mip) for every channel.
    #[arg(long, value_enum, value_name = "dvr|mip")]
    pub mode: Option<crate::scene::RenderMode>,
    /// 3-D gamma of every channel (FluoRender `3dgamma`; default 0.7).
    #[arg(long, value_name = "G")]
    pub gamma: Option<f64>,
    /// Channel alpha (default 0.705882).
    #[arg(long, value_name = "A")]
    pub alpha: Option<f64>,
    /// Colour every channel with a colormap: rainbow, primary-secondary, hot, cool, diverging,
    /// monochrome, high-key, low-key, transparency (by intensity).
    #[arg(long, value_parser = parse_colormap, value_name = "NAME")]
    pub colormap: Option<u32>,
    /// Screen-space shadows on every channel (FluoRender's shadow; intensity 0.5 unless given).
    #[arg(long, num_args = 0..=1, default_missing_value = "0.5", value_name = "INTENSITY")]
    pub shadow: Option<f64>,
    /// Shading on every channel (FluoRender 2.34's lighting).
    #[arg(long)]
    pub shading: bool,
    /// Noise reduction on every channel (FluoRender's `noise_red`): slices drawn at
    /// `clamp(1/zoom_data, 0.5, 3.5)` of the view, resampled by the Lanczos/bicubic filter.
    #[arg(long)]
    pub noise_reduction: bool,
    /// Sample rate of every channel (default 2; slices per voxel diagonal, before FluoRender's
    /// data-size multipliers).
    #[arg(long, value_name = "R")]
    pub sample_rate: Option<f64>,
    /// Channels to show, e.g. `0,3,10-20` (default all).
    #[arg(long, value_parser = parse_list, value_name = "LIST")]
    pub channels: Option<IndexList>,
    /// Largest brick edge in voxels (FluoRender `force_brick_size`).
    #[arg(long, default_value_t = 256, value_name = "N")]
    pub brick_size: u32,
    /// Draw whole bricks: no empty-space clipping of the slices (the image is the same; for
    /// measuring what the clipping saves).
    #[arg(long)]
    pub no_empty_space_clip: bool,
    /// Draw progressively in frames of this many milliseconds (FluoRender's `up_time`) until
    /// done, and report the first frame; without it the frame is drawn in one go.
    #[arg(long, value_name = "MS")]
    pub budget_ms: Option<f64>,
    /// Also write a rotation movie: PNG frames `frame_0000.png`… into DIR (frame 0 is the
    /// `-o` image), `--frames` frames over `--degrees` about the view's `--axis`.
    #[arg(long, value_name = "DIR")]
    pub movie: Option<PathBuf>,
    /// Frames of `--movie`.
    #[arg(long, default_value_t = 36, value_name = "N", requires = "movie")]
    pub frames: u32,
    /// Total rotation of `--movie`, degrees.
    #[arg(
        long,
        default_value_t = 360.0,
        value_name = "D",
        allow_hyphen_values = true,
        requires = "movie"
    )]
    pub degrees: f64,
    /// Axis of the view `--movie` turns about.
    #[arg(long, value_enum, default_value_t = crate::app::MovieAxis::Y, requires = "movie")]
    pub axis: crate::app::MovieAxis,
    /// Print what was done as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parses `x,y,z`.
pub fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| format!("{p:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("{s:?} is not X,Y,Z, e.g. 30,-45,0")),
    }
}

/// Sorted unique indices, e.g. from `0,3,10-20`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IndexList(pub Vec<usize>);

/// Parses `0,3,10-20` into sorted unique indices.
pub fn parse_list(s: &str) -> Result<IndexList, String> {
    let mut out = std::collections::BTreeSet::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || format!("{part:?} is not an index or a range like 3-7");
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (
                    a.trim().parse().map_err(|_| bad())?,
                    b.trim().parse().map_err(|_| bad())?,
                );
                if a > b || b - a > 100_000 {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => {
                out.insert(part.parse().map_err(|_| bad())?);
            }
        }
    }
    if out.is_empty() {
        return Err("empty channel list".into());
    }
    Ok(IndexList(out.into_iter().collect()))
}

pub use crate::scene::settings::COLORMAPS;

/// Parses a colormap name (or its id).
pub fn parse_colormap(s: &str) -> Result<u32, String> {
    if let Ok(n) = s.parse::<u32>() {
        if crate::scene::range::COLORMAP.check_id(n).is_ok() {
            return Ok(n);
        }
    }
    COLORMAPS
        .iter()
        .position(|c| c.eq_ignore_ascii_case(s))
        .map(|i| i as u32)
        .ok_or_else(|| format!("unknown colormap {s:?}; one of {}", COLORMAPS.join(", ")))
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
    fn lists_vectors_colormaps() {
        assert_eq!(parse_list("3,0-2, 7").unwrap().0, vec![0, 1, 2, 3, 7]);
        assert!(parse_list("4-2").is_err());
        assert_eq!(parse_vec3("30,-45,0").unwrap(), [30.0, -45.0, 0.0]);
        assert!(parse_vec3("1,2").is_err());
        assert_eq!(parse_colormap("hot").unwrap(), 2);
        assert_eq!(parse_colormap("8").unwrap(), 8);
        assert!(parse_colormap("jet").is_err());
    }

    #[test]
    fn cli_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
