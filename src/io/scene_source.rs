//! Channels of an opened file as voxel sources for the scene: headers are read at open, voxels
//! when the renderer first asks for a brick, through the dataset's host-memory cache; and
//! [`Scene::from_files`], the scene of a list of files.

use super::{Dataset, IoError};
use crate::scene::{ChannelSettings, Scene, SceneChannel, VoxelSource};
use crate::volume::{SampleType, Volume, VoxelBox};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

impl Scene {
    /// The channels of `files` at time point `time` (headers read now, voxels when first drawn),
    /// in file then channel order, with FluoRender's default colours over all of them
    /// ([`crate::scene::settings::default_color`]). A file with fewer time points fails with
    /// [`IoError::OutOfRange`] (`what` = `"time point"`); no file is read past the first error.
    pub fn from_files(files: &[PathBuf], time: usize) -> Result<Scene, IoError> {
        let mut sources = Vec::new();
        for path in files {
            let ds = Arc::new(super::open(path)?);
            if time >= ds.info.time_points.max(1) {
                return Err(IoError::OutOfRange {
                    path: path.clone(),
                    what: "time point",
                    index: time,
                    count: ds.info.time_points,
                });
            }
            for c in 0..ds.info.channels.len() {
                let name = ds.info.channels[c].name.clone();
                sources.push((name, LazyChannel::new(ds.clone(), c, time)));
            }
        }
        let n = sources.len();
        let channels = sources
            .into_iter()
            .enumerate()
            .map(|(i, (name, src))| SceneChannel {
                name,
                source: Arc::new(src),
                settings: ChannelSettings::with_color(crate::scene::settings::default_color(i, n)),
            })
            .collect();
        Ok(Scene::new(channels))
    }
}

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
