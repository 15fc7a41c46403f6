//! An open file as a [`Dataset`]: headers read at [`open`], one channel at one time point read
//! on demand ([`Dataset::load`]) through a cache bounded by the memory budget; the mask and
//! label side files FluoRender keeps next to the data.

use super::{detect, read_labels, read_mask, sequence};
use super::{Fault, IoError, IoSettings, Limits, Progress};
use crate::volume::{DatasetInfo, LabelVolume, Mask, Volume, Voxels};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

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

/// An open file: headers read, voxels loaded on demand and cached under a memory budget.
pub struct Dataset {
    /// What the headers say.
    pub info: DatasetInfo,
    /// FluoRender's `max_value` per channel when the header fixes it (ImageJ `max=`).
    pub(super) header_max: Option<f64>,
    pub(super) reader: Box<dyn ChannelReader>,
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

/// Opens one file (no sequence detection): its format's headers ([`detect`]).
pub fn open_single(path: &Path, settings: IoSettings) -> Result<Dataset, IoError> {
    super::format::open_as(detect(path)?, path, settings)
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
