//! What a file holds, known from its headers alone: channels × time points, each channel's
//! dims, spacing, unit, sample type, name and where it comes from. No voxels: those are read
//! on demand by `io::Dataset`.

use super::SampleType;
use serde::Serialize;
use std::path::PathBuf;

/// One channel of a dataset (the same for every time point).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Index in the file (0-based).
    pub index: usize,
    /// FluoRender's volume name: the file name, plus `_Ch<index+1>` when the file has several
    /// channels (`DataManager::LoadVolumeData`).
    pub name: String,
    /// The channel's own name in the file (OME `Channel/@Name`, ImageJ `Labels`), if any.
    pub label: Option<String>,
    /// The file it is read from (the first one of a time sequence).
    pub source: PathBuf,
    /// Size in voxels (x, y, z).
    pub dims: [u32; 3],
    /// Voxel spacing (x, y, z) in `unit`.
    pub spacing: [f64; 3],
    /// Unit of `spacing` (e.g. `µm`; empty when unknown).
    pub unit: String,
    /// How voxels are stored once loaded.
    pub sample_type: SampleType,
    /// `max_value` when the headers fix it (8-bit: 255; 16-bit with an ImageJ `max=`);
    /// otherwise known only after the voxels are scanned.
    pub max_value: Option<f64>,
}

impl ChannelInfo {
    /// Bytes of one time point of this channel once loaded.
    pub fn bytes(&self) -> u64 {
        self.dims
            .iter()
            .fold(self.sample_type.bytes() as u64, |a, &d| {
                a.saturating_mul(d as u64)
            })
    }

    /// FluoRender's `scalar_scale` for a given `max_value` (see `Volume::scalar_scale`).
    pub fn scalar_scale(&self, max_value: f64) -> f64 {
        match self.sample_type {
            SampleType::U8 => 1.0,
            SampleType::U16 => 65535.0 / max_value.max(1.0),
            SampleType::F32 => 1.0 / if max_value > 0.0 { max_value } else { 1.0 },
        }
    }
}

/// Channels × time points of one file (or one time sequence of files).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DatasetInfo {
    /// The file opened.
    pub path: PathBuf,
    /// Format label, e.g. `tiff`, `imagej-tiff`, `ome-tiff`, `nrrd`.
    pub format: String,
    /// The channels.
    pub channels: Vec<ChannelInfo>,
    /// Number of time points.
    pub time_points: usize,
    /// The files of a time sequence (`name_T0001.tif` …), one per time point; empty otherwise.
    pub sequence: Vec<PathBuf>,
}

impl DatasetInfo {
    /// Bytes of every channel at every time point once loaded.
    pub fn total_bytes(&self) -> u64 {
        self.channels.iter().map(ChannelInfo::bytes).sum::<u64>() * self.time_points as u64
    }
}
