//! Limits and settings for reading: the most bytes one channel may take (checked against the
//! header before allocating), the loaded-volume cache's host-memory budget, and the terminal
//! progress bar of long loads.

use super::Fault;
use crate::volume::SampleType;
use std::sync::Arc;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_counts_quietly() {
        let p = Progress::bytes(100, "x");
        p.inc(40);
        p.inc(60);
        p.finish();
        Progress::none().inc(5);
    }

    #[test]
    fn limits_refuse_overflowing_dims() {
        let l = Limits { max_bytes: 1 << 30 };
        assert!(l.check_voxels([u32::MAX; 3], SampleType::U8).is_err());
        assert_eq!(l.check_voxels([4, 4, 4], SampleType::U16).ok(), Some(64));
        assert!(l
            .check_voxels([1 << 15, 1 << 15, 2], SampleType::F32)
            .is_err());
    }
}
