//! Reading and writing volume files: TIFF (plain, ImageJ hyperstack, OME-TIFF, tifffile shaped,
//! FluoRender `_T` time sequences), NRRD (`.nrrd`, `.nhdr`), and FluoRender's `.msk` / `.lbl`
//! side files. No GL, no CL.
//!
//! ## Lazy and bounded
//!
//! [`open`] reads headers only and gives a [`Dataset`]: channels × time points with dims,
//! spacing, unit and sample type ([`DatasetInfo`]). [`Dataset::load`] reads one channel at one
//! time point into a [`Volume`] when it is needed; loaded volumes are kept in a cache bounded by
//! a host-memory budget ([`IoSettings::memory_budget`]) and dropped least-recently-used first.
//! Before any allocation the size a header claims is checked against the file length and
//! against [`Limits::max_bytes`], so a lying header is refused, never allocated.
//!
//! ## Sample types
//!
//! Volumes keep u8 / u16 / f32 (float stays float). Other stored types map as follows (TIFF and
//! NRRD alike): int8 → u8 `+128`; int16 → u16 `+32768` (FluoRender's signed short rule);
//! int32 / uint32 / int64 / uint64 / double → f32 (values kept, exact below 2²⁴). Masks are
//! uint8 and labels uint32 exactly.
//!
//! ## Names
//!
//! A channel's name is FluoRender's: the file name, plus `_Ch<n>` (1-based) when the file has
//! several channels. Mask and label side files are `<data path without extension>[_T<t>][_C<c>]
//! .msk|.lbl` (`_T` only with several time points, `_C` only with several channels;
//! `TIFReader::GetCurMaskName`), see [`side_file`].

pub mod bench;
pub mod nrrd;
pub mod scene_source;
pub mod sequence;
pub mod source;
pub mod tiff;

use crate::volume::{ChannelInfo, DatasetInfo, LabelVolume, Mask, SampleType, Volume, Voxels};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Errors reading or writing a volume file; each names the file and what to do.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Os {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Neither the extension nor the first bytes name a known format.
    #[error("{}: unknown format (readable: .tif/.tiff, .nrrd/.nhdr, .msk, .lbl; writable: .tif/.tiff, .nrrd, .nhdr)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is malformed.
    #[error("{}: invalid file: {reason}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The file ends before what its header says it holds.
    #[error("{}: truncated: {reason} (the file may be incomplete; copy it again)", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// A valid file using something this reader does not implement.
    #[error("{}: unsupported: {reason} (convert it, e.g. with Fiji or tifffile, to uncompressed or LZW/Deflate TIFF or NRRD)", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is not supported.
        reason: String,
    },
    /// Loading would need more memory than allowed.
    #[error("{}: needs {need} bytes for one channel, more than the limit of {limit} bytes (raise FLUORENDER_MAX_ALLOC_MB, or crop/split the data)", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Bytes needed.
        need: u64,
        /// The limit.
        limit: u64,
    },
    /// A channel or time index past the end.
    #[error("{}: {what} {index} does not exist (the file has {count}; indices start at 0)", path.display())]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// `channel` or `time point`.
        what: &'static str,
        /// Index asked for.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// Something to write does not fit the format or another argument.
    #[error("{}: cannot write: {reason}", path.display())]
    Unwritable {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// A problem found by a parser, before the file path is attached ([`Fault::at`]).
#[derive(Debug)]
pub enum Fault {
    /// OS error.
    Io(std::io::Error),
    /// Malformed.
    Invalid(String),
    /// Ends early.
    Truncated(String),
    /// Not implemented.
    Unsupported(String),
    /// Over the limit.
    TooLarge {
        /// Bytes needed.
        need: u64,
        /// The limit.
        limit: u64,
    },
    /// Channel index past the end (index, count).
    NoChannel(usize, usize),
}

impl Fault {
    /// The error naming `path`.
    pub fn at(self, path: &Path) -> IoError {
        let path = path.to_path_buf();
        match self {
            Fault::Io(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => IoError::Truncated {
                path,
                reason: e.to_string(),
            },
            Fault::Io(source) => IoError::Os { path, source },
            Fault::Invalid(reason) => IoError::Invalid { path, reason },
            Fault::Truncated(reason) => IoError::Truncated { path, reason },
            Fault::Unsupported(reason) => IoError::Unsupported { path, reason },
            Fault::TooLarge { need, limit } => IoError::TooLarge { path, need, limit },
            Fault::NoChannel(index, count) => IoError::OutOfRange {
                path,
                what: "channel",
                index,
                count,
            },
        }
    }
}

/// Allocation limits for reading.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Most bytes one channel at one time point may take once loaded.
    pub max_bytes: u64,
}

impl Default for Limits {
    /// `FLUORENDER_MAX_ALLOC_MB` if set, else the machine's physical memory (16 GiB if unknown).
    fn default() -> Self {
        let mb = std::env::var("FLUORENDER_MAX_ALLOC_MB")
            .ok()
            .and_then(|v| v.parse::<u64>().ok());
        Self {
            max_bytes: mb.map_or_else(|| physical_memory().unwrap_or(16 << 30), |m| m << 20),
        }
    }
}

impl Limits {
    /// Checks a channel of `dims` × `st` fits; returns the voxel count.
    pub fn check_voxels(&self, dims: [u32; 3], st: SampleType) -> Result<usize, Fault> {
        let n = dims
            .iter()
            .try_fold(1u64, |a, &d| a.checked_mul(d as u64))
            .unwrap_or(u64::MAX);
        let need = n.saturating_mul(st.bytes() as u64);
        if need > self.max_bytes || n > usize::MAX as u64 / 8 {
            return Err(Fault::TooLarge {
                need,
                limit: self.max_bytes,
            });
        }
        Ok(n as usize)
    }
}

/// `MemTotal` from /proc/meminfo, in bytes.
pub fn physical_memory() -> Option<u64> {
    meminfo("MemTotal:")
}

fn meminfo(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Settings for reading (FluoRender keeps the analogue in its memory settings).
#[derive(Clone, Copy, Debug)]
pub struct IoSettings {
    /// Host bytes the loaded-volume cache of one dataset may hold; least recently used volumes
    /// are dropped beyond it (a volume in use elsewhere stays alive until released).
    pub memory_budget: u64,
    /// Allocation limits.
    pub limits: Limits,
}

impl Default for IoSettings {
    /// Budget `FLUORENDER_MEMORY_BUDGET_MB` if set, else half the physical memory.
    fn default() -> Self {
        let mb = std::env::var("FLUORENDER_MEMORY_BUDGET_MB")
            .ok()
            .and_then(|v| v.parse::<u64>().ok());
        Self {
            memory_budget: mb.map_or_else(|| physical_memory().unwrap_or(8 << 30) / 2, |m| m << 20),
            limits: Limits::default(),
        }
    }
}

/// Progress of a load: shown on stderr (indicatif) once a load has taken over a second.
#[derive(Clone)]
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    start: std::time::Instant,
    shown: Arc<std::sync::atomic::AtomicBool>,
}

impl Progress {
    /// No progress display.
    pub fn none() -> Self {
        Self {
            bar: None,
            start: std::time::Instant::now(),
            shown: Arc::new(false.into()),
        }
    }

    /// A bar of `total` bytes, drawn only after a second and only on a terminal.
    pub fn bytes(total: u64, label: &str) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} {bar:30} {bytes}/{total_bytes} {bytes_per_sec}",
        ) {
            bar.set_style(style);
        }
        bar.set_message(label.to_string());
        Self {
            bar: Some(bar),
            start: std::time::Instant::now(),
            shown: Arc::new(false.into()),
        }
    }

    /// Adds `n` bytes done.
    pub fn inc(&self, n: u64) {
        if let Some(bar) = &self.bar {
            bar.inc(n);
            use std::sync::atomic::Ordering;
            if !self.shown.load(Ordering::Relaxed)
                && self.start.elapsed().as_secs_f64() > 1.0
                && !self.shown.swap(true, Ordering::Relaxed)
            {
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            }
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Something that reads channel `c` at time `t` of an open file.
pub trait ChannelReader: Send + Sync {
    /// Reads the samples (x fastest, then y, then z).
    fn read(
        &self,
        c: usize,
        t: usize,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Voxels, Fault>;
}

/// The formats recognised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TIFF of any flavour.
    Tiff,
    /// NRRD (attached or detached).
    Nrrd,
}

/// The format of `path`, from its first bytes, else its extension.
pub fn detect(path: &Path) -> Result<Format, IoError> {
    let mut magic = [0u8; 8];
    let n = {
        use std::io::Read;
        let mut f = std::fs::File::open(path).map_err(|e| Fault::Io(e).at(path))?;
        let mut n = 0;
        while n < 8 {
            match f.read(&mut magic[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) => return Err(Fault::Io(e).at(path)),
            }
        }
        n
    };
    let m = &magic[..n];
    if m.starts_with(b"II*\0")
        || m.starts_with(b"MM\0*")
        || m.starts_with(b"II+\0")
        || m.starts_with(b"MM\0+")
    {
        return Ok(Format::Tiff);
    }
    if m.starts_with(b"NRRD") {
        return Ok(Format::Nrrd);
    }
    match ext(path).as_str() {
        "tif" | "tiff" => {
            Err(Fault::Invalid("not a TIFF file (wrong magic bytes)".into()).at(path))
        }
        "nrrd" | "nhdr" | "msk" | "lbl" => {
            Err(Fault::Invalid("not a NRRD file (no NRRD000x magic line)".into()).at(path))
        }
        _ => Err(IoError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

fn ext(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// An open file: headers read, voxels loaded on demand and cached under a memory budget.
pub struct Dataset {
    /// What the headers say.
    pub info: DatasetInfo,
    /// FluoRender's `max_value` per channel when the header fixes it (ImageJ `max=`).
    header_max: Option<f64>,
    reader: Box<dyn ChannelReader>,
    settings: IoSettings,
    cache: Mutex<Cache>,
}

impl std::fmt::Debug for Dataset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dataset")
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

#[derive(Default)]
struct Cache {
    /// Most recently used last.
    entries: VecDeque<((usize, usize), Arc<Volume>)>,
    bytes: u64,
    histograms: Vec<((usize, usize), Arc<crate::volume::histogram::Histogram>)>,
}

/// Opens `path` (headers only) with default settings.
pub fn open(path: &Path) -> Result<Dataset, IoError> {
    open_with(path, IoSettings::default())
}

/// Opens `path` (headers only).
pub fn open_with(path: &Path, settings: IoSettings) -> Result<Dataset, IoError> {
    if let Some(seq) = sequence::detect(path) {
        if seq.len() > 1 {
            return sequence::open(path, seq, settings);
        }
    }
    open_single(path, settings)
}

/// Opens one file (no sequence detection).
pub fn open_single(path: &Path, settings: IoSettings) -> Result<Dataset, IoError> {
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match detect(path)? {
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            let h = &r.header;
            let header_max = match h.sample_type {
                SampleType::U8 => Some(255.0),
                SampleType::U16 => h.max.filter(|m| *m > 0.0),
                SampleType::F32 => None,
            };
            let channels = (0..h.channels)
                .map(|i| ChannelInfo {
                    index: i,
                    name: channel_name(&file_name, i, h.channels),
                    label: h.channel_names.get(i).cloned().flatten(),
                    source: path.to_path_buf(),
                    dims: h.dims,
                    spacing: h.spacing,
                    unit: h.unit.clone(),
                    sample_type: h.sample_type,
                    max_value: header_max,
                })
                .collect();
            let info = DatasetInfo {
                path: path.to_path_buf(),
                format: h.format.to_string(),
                channels,
                time_points: h.frames.max(1),
                sequence: Vec::new(),
            };
            Ok(Dataset::new(info, header_max, Box::new(r), settings))
        }
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let h = &r.header;
            let st = h.scalar.sample_type();
            let header_max = (st == SampleType::U8).then_some(255.0);
            let nc = h.channels();
            let channels = (0..nc)
                .map(|i| ChannelInfo {
                    index: i,
                    name: channel_name(&file_name, i, nc),
                    label: None,
                    source: path.to_path_buf(),
                    dims: h.dims(),
                    spacing: h.spacing,
                    unit: h.unit.clone(),
                    sample_type: st,
                    max_value: header_max,
                })
                .collect();
            let info = DatasetInfo {
                path: path.to_path_buf(),
                format: "nrrd".into(),
                channels,
                time_points: 1,
                sequence: Vec::new(),
            };
            Ok(Dataset::new(info, header_max, Box::new(r), settings))
        }
    }
}

/// FluoRender's volume name: the file name, `_Ch<i+1>` appended when there are several channels.
pub fn channel_name(file_name: &str, i: usize, channels: usize) -> String {
    if channels > 1 {
        format!("{file_name}_Ch{}", i + 1)
    } else {
        file_name.to_string()
    }
}

impl Dataset {
    /// A dataset over a reader.
    pub fn new(
        info: DatasetInfo,
        header_max: Option<f64>,
        reader: Box<dyn ChannelReader>,
        settings: IoSettings,
    ) -> Self {
        Self {
            info,
            header_max,
            reader,
            settings,
            cache: Mutex::new(Cache::default()),
        }
    }

    /// The file opened.
    pub fn path(&self) -> &Path {
        &self.info.path
    }

    fn check(&self, c: usize, t: usize) -> Result<(), IoError> {
        if c >= self.info.channels.len() {
            return Err(IoError::OutOfRange {
                path: self.info.path.clone(),
                what: "channel",
                index: c,
                count: self.info.channels.len(),
            });
        }
        if t >= self.info.time_points {
            return Err(IoError::OutOfRange {
                path: self.info.path.clone(),
                what: "time point",
                index: t,
                count: self.info.time_points,
            });
        }
        Ok(())
    }

    /// Reads channel `c` at time `t` without caching it.
    pub fn read(&self, c: usize, t: usize) -> Result<Volume, IoError> {
        self.check(c, t)?;
        let ch = &self.info.channels[c];
        let path = self.source_of(t);
        let progress = Progress::bytes(ch.bytes(), &ch.name);
        let voxels = self
            .reader
            .read(c, t, &self.settings.limits, &progress)
            .map_err(|f| f.at(&path))?;
        progress.finish();
        let want = ch.dims.iter().map(|&d| d as usize).product::<usize>();
        if voxels.len() != want {
            return Err(IoError::Invalid {
                path,
                reason: format!("read {} voxels for dims {:?}", voxels.len(), ch.dims),
            });
        }
        // The header's max_value (8-bit, ImageJ max=) spares the scan.
        let max_value = self
            .header_max
            .unwrap_or_else(|| crate::volume::default_max_value(&voxels));
        Ok(Volume {
            name: ch.name.clone(),
            dims: ch.dims,
            spacing: ch.spacing,
            unit: ch.unit.clone(),
            voxels,
            max_value,
        })
    }

    fn source_of(&self, t: usize) -> PathBuf {
        self.info
            .sequence
            .get(t)
            .cloned()
            .unwrap_or_else(|| self.info.path.clone())
    }

    /// Channel `c` at time `t`, from the cache or read now; the cache then drops least recently
    /// used volumes until it fits the memory budget (keeping at least this one).
    pub fn load(&self, c: usize, t: usize) -> Result<Arc<Volume>, IoError> {
        self.check(c, t)?;
        if let Ok(mut cache) = self.cache.lock() {
            if let Some(i) = cache.entries.iter().position(|(k, _)| *k == (c, t)) {
                if let Some(e) = cache.entries.remove(i) {
                    let v = e.1.clone();
                    cache.entries.push_back(e);
                    return Ok(v);
                }
            }
            // Make room before reading so the peak is the budget plus one volume.
            let need = self.info.channels[c].bytes();
            cache.evict_to(self.settings.memory_budget.saturating_sub(need));
        }
        let vol = Arc::new(self.read(c, t)?);
        if let Ok(mut cache) = self.cache.lock() {
            cache.bytes += vol.voxels.len() as u64 * vol.voxels.sample_type().bytes() as u64;
            cache.entries.push_back(((c, t), vol.clone()));
            cache.evict_to(self.settings.memory_budget.max(1));
        }
        Ok(vol)
    }

    /// Bytes of voxels the cache holds.
    pub fn resident_bytes(&self) -> u64 {
        self.cache.lock().map(|c| c.bytes).unwrap_or(0)
    }

    /// (channel, time) pairs the cache holds, least recently used first.
    pub fn resident(&self) -> Vec<(usize, usize)> {
        self.cache
            .lock()
            .map(|c| c.entries.iter().map(|(k, _)| *k).collect())
            .unwrap_or_default()
    }

    /// Drops every cached volume.
    pub fn drop_all(&self) {
        if let Ok(mut c) = self.cache.lock() {
            c.entries.clear();
            c.bytes = 0;
        }
    }

    /// The histogram (256 bins over the value range) of channel `c` at time `t`, computed once.
    pub fn histogram(
        &self,
        c: usize,
        t: usize,
    ) -> Result<Arc<crate::volume::histogram::Histogram>, IoError> {
        if let Ok(cache) = self.cache.lock() {
            if let Some((_, h)) = cache.histograms.iter().find(|(k, _)| *k == (c, t)) {
                return Ok(h.clone());
            }
        }
        let vol = self.load(c, t)?;
        let h = Arc::new(crate::volume::histogram::Histogram::of(&vol, 256));
        if let Ok(mut cache) = self.cache.lock() {
            cache.histograms.push(((c, t), h.clone()));
        }
        Ok(h)
    }

    /// Where FluoRender looks for the mask of channel `c` at time `t`.
    pub fn mask_path(&self, c: usize, t: usize) -> PathBuf {
        self.side_path(c, t, "msk")
    }

    /// Where FluoRender looks for the label volume of channel `c` at time `t`.
    pub fn label_path(&self, c: usize, t: usize) -> PathBuf {
        self.side_path(c, t, "lbl")
    }

    fn side_path(&self, c: usize, t: usize, ext: &str) -> PathBuf {
        if self.info.sequence.is_empty() {
            side_file(
                &self.info.path,
                t,
                c,
                self.info.time_points,
                self.info.channels.len(),
                ext,
            )
        } else {
            // File sequences use the frame's own file name.
            side_file(&self.source_of(t), 0, c, 1, self.info.channels.len(), ext)
        }
    }

    /// The mask next to the data for channel `c` at time `t`, if there is one.
    pub fn load_mask(&self, c: usize, t: usize) -> Result<Option<Mask>, IoError> {
        let p = self.mask_path(c, t);
        if !p.exists() {
            return Ok(None);
        }
        let m = read_mask(&p)?;
        self.check_dims(&p, m.dims, c)?;
        Ok(Some(m))
    }

    /// The label volume next to the data for channel `c` at time `t`, if there is one.
    pub fn load_labels(&self, c: usize, t: usize) -> Result<Option<LabelVolume>, IoError> {
        let p = self.label_path(c, t);
        if !p.exists() {
            return Ok(None);
        }
        let l = read_labels(&p)?;
        self.check_dims(&p, l.dims, c)?;
        Ok(Some(l))
    }

    fn check_dims(&self, p: &Path, dims: [u32; 3], c: usize) -> Result<(), IoError> {
        let want = self.info.channels.get(c).map(|ch| ch.dims).unwrap_or(dims);
        if dims != want {
            return Err(IoError::Invalid {
                path: p.to_path_buf(),
                reason: format!("side file is {dims:?} voxels, its channel {want:?}"),
            });
        }
        Ok(())
    }
}

impl Cache {
    fn evict_to(&mut self, budget: u64) {
        while self.bytes > budget && !self.entries.is_empty() {
            if let Some((_, v)) = self.entries.pop_front() {
                self.bytes = self
                    .bytes
                    .saturating_sub(v.voxels.len() as u64 * v.voxels.sample_type().bytes() as u64);
            }
        }
    }
}

/// FluoRender's side-file name: `<data path without extension>[_T<t>][_C<c>].<ext>`, `_T` only
/// when `time_points > 1`, `_C` only when `channels > 1`.
pub fn side_file(
    data: &Path,
    t: usize,
    c: usize,
    time_points: usize,
    channels: usize,
    ext: &str,
) -> PathBuf {
    let stem = data
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut name = stem;
    if time_points > 1 {
        name += &format!("_T{t}");
    }
    if channels > 1 {
        name += &format!("_C{c}");
    }
    name += ".";
    name += ext;
    data.with_file_name(name)
}

/// Reads channel `channel` (default 0) at time `time` (default 0) of any readable file, with
/// FluoRender's name, spacing, unit and `max_value`.
///
/// For a file of a `_T` time sequence the default time point is that file's own.
pub fn read_volume(
    path: &Path,
    channel: Option<usize>,
    time: Option<usize>,
) -> Result<Volume, IoError> {
    let ds = open(path)?;
    let t = time.unwrap_or_else(|| ds.info.sequence.iter().position(|p| p == path).unwrap_or(0));
    ds.read(channel.unwrap_or(0), t)
}

fn writable(path: &Path) -> Result<&'static str, IoError> {
    match ext(path).as_str() {
        "tif" | "tiff" => Ok("tiff"),
        "nrrd" | "nhdr" | "msk" | "lbl" => Ok("nrrd"),
        _ => Err(IoError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Writes one volume, by extension: `.tif/.tiff` (ImageJ TIFF with spacing and unit),
/// `.nrrd` (NRRD, attached raw data), `.nhdr` (detached header + `<stem>.raw`).
pub fn write_volume(path: &Path, vol: &Volume) -> Result<(), IoError> {
    write_channels(path, &[vol], WriteOptions::default())
}

/// Options for [`write_channels`].
#[derive(Clone, Copy, Debug, Default)]
pub struct WriteOptions {
    /// gzip-compress NRRD data.
    pub gzip: bool,
    /// TIFF strip compression.
    pub tiff_compression: tiff::write::Compression,
    /// Force BigTIFF on or off (`None`: only past 4 GiB).
    pub bigtiff: Option<bool>,
}

/// Writes volumes of the same dims and sample type as the channels of one file (TIFF:
/// ImageJ hyperstack; NRRD: a 4th axis).
pub fn write_channels(path: &Path, vols: &[&Volume], opts: WriteOptions) -> Result<(), IoError> {
    let first = vols.first().ok_or_else(|| IoError::Unwritable {
        path: path.to_path_buf(),
        reason: "no channel to write".into(),
    })?;
    for v in vols {
        if v.dims != first.dims || v.voxels.sample_type() != first.voxels.sample_type() {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "channels differ in dims or type ({:?} {:?} vs {:?} {:?})",
                    v.dims,
                    v.voxels.sample_type(),
                    first.dims,
                    first.voxels.sample_type()
                ),
            });
        }
    }
    let st = first.voxels.sample_type();
    let n = vols.len();
    let get = |c: usize| -> Result<std::borrow::Cow<'_, Volume>, Fault> {
        Ok(std::borrow::Cow::Borrowed(vols[c]))
    };
    write_streamed(
        path,
        first.dims,
        st,
        first.spacing,
        &first.unit,
        n,
        1,
        &mut |c, _t| get(c),
        opts,
    )
}

/// Writes `channels × frames` volumes fetched one at a time by `get(c, t)` (so a converter
/// holds one channel in memory). NRRD holds one time point.
#[allow(clippy::too_many_arguments)]
pub fn write_streamed<'a>(
    path: &Path,
    dims: [u32; 3],
    st: SampleType,
    spacing: [f64; 3],
    unit: &str,
    channels: usize,
    frames: usize,
    get: &mut dyn FnMut(usize, usize) -> Result<std::borrow::Cow<'a, Volume>, Fault>,
    opts: WriteOptions,
) -> Result<(), IoError> {
    let check = |v: &Volume| -> Result<(), Fault> {
        if v.dims != dims || v.voxels.sample_type() != st {
            return Err(Fault::Invalid(format!(
                "channel {} is {:?} {:?}, expected {dims:?} {st:?}",
                v.name,
                v.dims,
                v.voxels.sample_type()
            )));
        }
        Ok(())
    };
    let kind = writable(path)?;
    let result = if kind == "tiff" {
        let (bits, fmt) = match st {
            SampleType::U8 => (8, 1),
            SampleType::U16 => (16, 1),
            SampleType::F32 => (32, 3),
        };
        let plan = tiff::write::Plan {
            dims,
            bits,
            sample_format: fmt,
            channels,
            frames,
            spacing,
            unit: unit.to_string(),
            compression: opts.tiff_compression,
            bigtiff: opts.bigtiff,
        };
        tiff::write::write(path, &plan, |c, t, w| {
            let v = get(c, t)?;
            check(&v)?;
            write_voxels(w, &v.voxels)?;
            Ok(Some(match st {
                SampleType::U16 => (0.0, v.max_value),
                _ => crate::volume::histogram::value_range(&v.voxels),
            }))
        })
    } else {
        if frames > 1 {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "NRRD holds one time point, the data has {frames}: pick one with --time"
                ),
            });
        }
        let scalar = match st {
            SampleType::U8 => nrrd::Scalar::U8,
            SampleType::U16 => nrrd::Scalar::U16,
            SampleType::F32 => nrrd::Scalar::F32,
        };
        let plan = nrrd::NrrdPlan {
            scalar,
            dims,
            channels,
            spacing,
            unit: unit.to_string(),
            encoding: if opts.gzip {
                nrrd::Encoding::Gzip
            } else {
                nrrd::Encoding::Raw
            },
        };
        nrrd::write(path, &plan, |c, w| {
            let v = get(c, 0)?;
            check(&v)?;
            write_voxels(w, &v.voxels)
        })
    };
    result.map_err(|f| f.at(path))
}

fn write_voxels(w: &mut dyn std::io::Write, v: &Voxels) -> Result<(), Fault> {
    match v {
        Voxels::U8(d) => w.write_all(d),
        Voxels::U16(d) => tiff::write::put_le(w, d, |x| x.swap_bytes()),
        Voxels::F32(d) => tiff::write::put_le(w, d, |x| f32::from_bits(x.to_bits().swap_bytes())),
    }
    .map_err(Fault::Io)
}

/// Reads a mask: `.msk`/`.nrrd` (3-D uint8 NRRD) or `.tif` (8-bit TIFF).
pub fn read_mask(path: &Path) -> Result<Mask, IoError> {
    match detect(path)? {
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let data = r.read_mask().map_err(|f| f.at(path))?;
            Ok(Mask {
                dims: r.header.dims(),
                data,
            })
        }
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            if r.header.sample_type != SampleType::U8 || r.header.channels != 1 {
                return Err(IoError::Invalid {
                    path: path.to_path_buf(),
                    reason: "a mask TIFF must be one 8-bit channel".into(),
                });
            }
            match r
                .read(0, 0, &Limits::default(), &Progress::none())
                .map_err(|f| f.at(path))?
            {
                Voxels::U8(data) => Ok(Mask {
                    dims: r.header.dims,
                    data,
                }),
                _ => Err(Fault::Invalid("mask data".into()).at(path)),
            }
        }
    }
}

/// Writes a mask: `.msk`/`.nrrd` as 3-D uint8 NRRD with spacing (FluoRender's `MSKWriter`),
/// `.tif` as 8-bit TIFF.
pub fn write_mask(path: &Path, m: &Mask, spacing: [f64; 3]) -> Result<(), IoError> {
    let want = m.dims.iter().map(|&d| d as usize).product::<usize>();
    if m.data.len() != want {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            reason: format!("mask has {} voxels for dims {:?}", m.data.len(), m.dims),
        });
    }
    let r = match writable(path)? {
        "tiff" => {
            let plan = tiff::write::Plan {
                dims: m.dims,
                bits: 8,
                sample_format: 1,
                channels: 1,
                frames: 1,
                spacing,
                unit: String::new(),
                compression: tiff::write::Compression::None,
                bigtiff: None,
            };
            tiff::write::write(path, &plan, |_, _, w| {
                w.write_all(&m.data).map_err(Fault::Io)?;
                Ok(None)
            })
        }
        _ => {
            let plan = nrrd::NrrdPlan {
                scalar: nrrd::Scalar::U8,
                dims: m.dims,
                channels: 1,
                spacing,
                unit: String::new(),
                encoding: nrrd::Encoding::Raw,
            };
            nrrd::write(path, &plan, |_, w| w.write_all(&m.data).map_err(Fault::Io))
        }
    };
    r.map_err(|f| f.at(path))
}

/// Reads a label volume: `.lbl`/`.nrrd` (3-D uint32/int32 NRRD) or `.tif` (32-bit unsigned TIFF).
pub fn read_labels(path: &Path) -> Result<LabelVolume, IoError> {
    match detect(path)? {
        Format::Nrrd => {
            let r = nrrd::NrrdReader::open(path).map_err(|f| f.at(path))?;
            let labels = r.read_labels().map_err(|f| f.at(path))?;
            Ok(LabelVolume {
                dims: r.header.dims(),
                spacing: r.header.spacing,
                labels,
            })
        }
        Format::Tiff => {
            let r = tiff::TiffReader::open(path).map_err(|f| f.at(path))?;
            let labels = r.read_u32().map_err(|f| f.at(path))?;
            Ok(LabelVolume {
                dims: r.header.dims,
                spacing: r.header.spacing,
                labels,
            })
        }
    }
}

/// Writes a label volume: `.lbl`/`.nrrd` as 3-D uint32 NRRD, `.tif` as 32-bit unsigned TIFF.
pub fn write_labels(path: &Path, l: &LabelVolume) -> Result<(), IoError> {
    let want = l.dims.iter().map(|&d| d as usize).product::<usize>();
    if l.labels.len() != want {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            reason: format!(
                "label volume has {} voxels for dims {:?}",
                l.labels.len(),
                l.dims
            ),
        });
    }
    let r = match writable(path)? {
        "tiff" => {
            let plan = tiff::write::Plan {
                dims: l.dims,
                bits: 32,
                sample_format: 1,
                channels: 1,
                frames: 1,
                spacing: l.spacing,
                unit: String::new(),
                compression: tiff::write::Compression::None,
                bigtiff: None,
            };
            tiff::write::write(path, &plan, |_, _, w| {
                tiff::write::put_le(w, &l.labels, |x| x.swap_bytes()).map_err(Fault::Io)?;
                Ok(None)
            })
        }
        _ => {
            let plan = nrrd::NrrdPlan {
                scalar: nrrd::Scalar::U32,
                dims: l.dims,
                channels: 1,
                spacing: l.spacing,
                unit: String::new(),
                encoding: nrrd::Encoding::Raw,
            };
            nrrd::write(path, &plan, |_, w| {
                tiff::write::put_le(w, &l.labels, |x| x.swap_bytes()).map_err(Fault::Io)
            })
        }
    };
    r.map_err(|f| f.at(path))
}
