//! Channels of an opened file as voxel sources for the scene: headers are read at open, voxels
//! when the renderer first asks for a brick, through the dataset's host-memory cache.

use super::Dataset;
use crate::scene::VoxelSource;
use crate::volume::{SampleType, Volume, VoxelBox};
use std::sync::{Arc, OnceLock};

/// One channel at one time point of a dataset, read on first use.
pub struct LazyChannel {
    dataset: Arc<Dataset>,
    channel: usize,
    time: usize,
    max_value: OnceLock<f64>,
    previous: OnceLock<Option<Arc<dyn VoxelSource>>>,
}

impl LazyChannel {
    /// Channel `channel` at time `time` of `dataset`.
    pub fn new(dataset: Arc<Dataset>, channel: usize, time: usize) -> Self {
        Self {
            dataset,
            channel,
            time,
            max_value: OnceLock::new(),
            previous: OnceLock::new(),
        }
    }

    fn info(&self) -> &crate::volume::dataset::ChannelInfo {
        &self.dataset.info.channels[self.channel]
    }

    fn volume(&self) -> Option<Arc<Volume>> {
        match self.dataset.load(self.channel, self.time) {
            Ok(v) => Some(v),
            Err(e) => {
                tracing::error!("{e}");
                None
            }
        }
    }
}

impl VoxelSource for LazyChannel {
    fn dims(&self) -> [u32; 3] {
        self.info().dims
    }
    fn sample_type(&self) -> SampleType {
        self.info().sample_type
    }
    fn max_value(&self) -> f64 {
        *self.max_value.get_or_init(|| match self.info().max_value {
            Some(m) => m,
            None => self.volume().map(|v| v.max_value).unwrap_or(1.0),
        })
    }
    fn spacing(&self) -> [f64; 3] {
        self.info().spacing
    }
    /// The same channel at `time − 1` of the dataset (none at time 0).
    fn previous_time(&self) -> Option<Arc<dyn VoxelSource>> {
        self.previous
            .get_or_init(|| {
                (self.time > 0).then(|| {
                    Arc::new(LazyChannel::new(
                        self.dataset.clone(),
                        self.channel,
                        self.time - 1,
                    )) as Arc<dyn VoxelSource>
                })
            })
            .clone()
    }
    /// A read error is logged and the box reads as zeros (the channel shows nothing there).
    fn read_box(&self, b: &VoxelBox, out: &mut [u8]) {
        match self.volume() {
            Some(v) => v.read_box(b, out),
            None => out.fill(0),
        }
    }
}
