//! Connected components of the current channel and its statistics (both jobs): the labels are
//! shown in the view in component colours until cleared, the table is what the analysis
//! panel sorts and `export-components` writes.

use super::super::jobs::{Apply, JobCtx, Work};
use super::super::{AppCommand, AppState, CommandOutcome};
use crate::analysis::components::{components, ComponentOptions, Connectivity, Threshold};
use crate::analysis::stats::{self, ComponentStats, StatsOptions};
use crate::scene::ColorMode;
use crate::volume::{LabelVolume, Mask, Volume};
use anyhow::{bail, Context as _};
use std::sync::Arc;
use std::time::Instant;

/// The components of one channel, as the analysis panel shows them.
#[derive(Clone, Debug)]
pub struct AnalysisResult {
    /// The channel analysed.
    pub channel: usize,
    /// Its name then.
    pub channel_name: String,
    /// One row per component, in label order.
    pub rows: Vec<ComponentStats>,
    /// The label volume (also in `scene.labels[channel]` while shown).
    pub labels: Arc<LabelVolume>,
    /// Only voxels inside the channel's selection were labelled.
    pub in_selection: bool,
    /// The parameters: normalized threshold, connectivity, min and max size.
    pub params: (f64, u32, Option<u64>, Option<u64>),
    /// Time to read the channel's voxels, milliseconds.
    pub read_ms: f64,
    /// Labelling and statistics time, milliseconds.
    pub ms: f64,
    /// Bumped for every new result (the panel re-sorts when it changes).
    pub serial: u64,
    /// The channel's colour mode before the labels were shown (restored by clearing).
    pub previous_mode: ColorMode,
}

/// Intensity statistics of a set of voxels (a whole channel or its selection).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IntensityStats {
    /// Voxels counted.
    pub voxels: u64,
    /// Minimum, in the channel's units.
    pub min: f64,
    /// Maximum, in the channel's units.
    pub max: f64,
    /// Mean, in the channel's units.
    pub mean: f64,
    /// Population standard deviation, in the channel's units.
    pub sigma: f64,
    /// Voxel counts of [`HISTOGRAM_BINS`] equal bins of the normalized intensity 0–1.
    pub histogram: Vec<u64>,
}

/// Bins of the channel histogram.
pub const HISTOGRAM_BINS: usize = 256;

/// Statistics of one channel and of its selection.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ChannelStatistics {
    /// The channel.
    pub channel: usize,
    /// Its name then.
    pub channel_name: String,
    /// Every voxel.
    pub all: IntensityStats,
    /// The selected voxels, when the channel has a selection.
    pub selection: Option<IntensityStats>,
}

/// Statistics of `vol`'s voxels (inside `mask` when given).
pub fn intensity_stats(vol: &Volume, mask: Option<&Mask>) -> IntensityStats {
    let mut hist = vec![0u64; HISTOGRAM_BINS];
    let (mut n, mut sum, mut sum2) = (0u64, 0.0f64, 0.0f64);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..vol.voxel_count() {
        if let Some(m) = mask {
            if m.data.get(i).copied().unwrap_or(0) == 0 {
                continue;
            }
        }
        let v = vol.normalized(i);
        n += 1;
        sum += v;
        sum2 += v * v;
        lo = lo.min(v);
        hi = hi.max(v);
        let bin = ((v.clamp(0.0, 1.0) * HISTOGRAM_BINS as f64) as usize).min(HISTOGRAM_BINS - 1);
        hist[bin] += 1;
    }
    let scale = vol.max_value;
    let (mean, sigma) = if n > 0 {
        let m = sum / n as f64;
        (m, (sum2 / n as f64 - m * m).max(0.0).sqrt())
    } else {
        (0.0, 0.0)
    };
    IntensityStats {
        voxels: n,
        min: if n > 0 { lo * scale } else { 0.0 },
        max: if n > 0 { hi * scale } else { 0.0 },
        mean: mean * scale,
        sigma: sigma * scale,
        histogram: hist,
    }
}

/// Names of the columns the panel shows, in order ([`cell`] gives their values).
pub const TABLE_COLUMNS: [&str; 13] = [
    "ID", "Voxels", "SumI", "Mean", "Sigma", "Min", "Max", "PosX", "PosY", "PosZ", "PhysN",
    "SurfN", "PcaL",
];

/// The value of column `col` of [`TABLE_COLUMNS`] for `r`.
pub fn cell(r: &ComponentStats, col: usize) -> f64 {
    match col {
        0 => r.id as f64,
        1 => r.sum_n as f64,
        2 => r.sum_i,
        3 => r.mean,
        4 => r.sigma,
        5 => r.min,
        6 => r.max,
        7 => r.pos[0],
        8 => r.pos[1],
        9 => r.pos[2],
        10 => r.phys_n,
        11 => r.surf_n as f64,
        _ => r.pca_l,
    }
}

/// Row indices of `rows` sorted by column `col`, descending when asked; ties by ascending id.
pub fn sorted_order(rows: &[ComponentStats], col: usize, descending: bool) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| {
        let o = cell(&rows[a], col).total_cmp(&cell(&rows[b], col));
        let o = if descending { o.reverse() } else { o };
        o.then(rows[a].id.cmp(&rows[b].id))
    });
    order
}

/// The job of [`AppCommand::Components`] and [`AppCommand::ChannelStats`].
pub(in crate::app) fn prepare(s: &AppState, cmd: &AppCommand) -> anyhow::Result<Work> {
    let c = s.channel(None)?;
    let ch = s.scene.channels[c].clone();
    let mask = s.scene.masks.get(&c).map(|m| m.mask.clone());
    Ok(match cmd.clone() {
        AppCommand::Components {
            threshold,
            connectivity,
            min_size,
            max_size,
            selection,
        } => {
            let connectivity = Connectivity::from_neighbours(connectivity)?;
            if !threshold.is_finite() {
                bail!("components: threshold {threshold} is not a number");
            }
            let mask = match (selection, mask) {
                (false, _) => None,
                (true, Some(m)) if m.selected() > 0 => Some(m),
                (true, _) => bail!(
                    "components in the selection: channel {c} has no selection; paint one with the brush first"
                ),
            };
            let opts = ComponentOptions {
                threshold: Threshold::Normalized(threshold),
                connectivity,
                min_size,
                max_size,
            };
            Box::new(move |ctx: &JobCtx| {
                let t = Instant::now();
                let vol = ctx.read_channel(&ch)?;
                let read_ms = t.elapsed().as_secs_f64() * 1e3;
                ctx.progress(0.3, "labelling");
                let t = Instant::now();
                let l = components(
                    &vol,
                    mask.as_deref(),
                    &opts,
                    crate::compute::Backend::Rust,
                    None,
                )?;
                ctx.check()?;
                ctx.progress(0.7, format!("measuring {} components", l.count()));
                let rows = stats::analyze(&vol, &l.labels, l.count(), &StatsOptions::default())?;
                ctx.check()?;
                let ms = t.elapsed().as_secs_f64() * 1e3;
                let labels = Arc::new(l.labels);
                Ok(Box::new(move |s: &mut AppState| {
                    s.still_channel(c, &ch.name, "labelling", "shown")?;
                    let previous_mode = match &s.analysis {
                        Some(a) if a.channel == c => a.previous_mode,
                        _ => s.scene.channels[c].settings.main_mode,
                    };
                    clear_components(s);
                    s.scene.labels.insert(c, labels.clone());
                    s.scene.channels[c].settings.main_mode = ColorMode::Component;
                    let serial = s.analysis_serial + 1;
                    s.analysis_serial = serial;
                    let n = rows.len();
                    s.analysis = Some(AnalysisResult {
                        channel: c,
                        channel_name: ch.name.clone(),
                        rows,
                        labels,
                        in_selection: selection,
                        params: (threshold, connectivity.neighbours(), min_size, max_size),
                        read_ms,
                        ms,
                        serial,
                        previous_mode,
                    });
                    Ok(CommandOutcome::text(format!(
                        "components of channel {c} ({}): {n} components; read {read_ms:.0} ms, labelled and measured in {ms:.0} ms",
                        ch.name
                    )))
                }) as Apply)
            })
        }
        AppCommand::ChannelStats => Box::new(move |ctx: &JobCtx| {
            let vol = ctx.read_channel(&ch)?;
            ctx.progress(0.5, "counting");
            let all = intensity_stats(&vol, None);
            ctx.check()?;
            let selection = mask
                .filter(|m| m.selected() > 0 && m.dims == vol.dims)
                .map(|m| intensity_stats(&vol, Some(&m)));
            Ok(Box::new(move |s: &mut AppState| {
                let text = format!(
                    "channel {c} ({}): {} voxels, mean {:.4}, sigma {:.4}{}",
                    ch.name,
                    all.voxels,
                    all.mean,
                    all.sigma,
                    selection
                        .as_ref()
                        .map(|x| format!("; selection {} voxels, mean {:.4}", x.voxels, x.mean))
                        .unwrap_or_default()
                );
                s.channel_stats = Some(ChannelStatistics {
                    channel: c,
                    channel_name: ch.name.clone(),
                    all,
                    selection,
                });
                Ok(CommandOutcome::text(text))
            }) as Apply)
        }),
        _ => bail!("{cmd:?} is not an analysis job; this is a bug"),
    })
}

/// Takes the component labels off the view and restores the channel's colour mode.
pub(super) fn clear_components(s: &mut AppState) -> bool {
    let Some(a) = s.analysis.take() else {
        return false;
    };
    s.scene.labels.remove(&a.channel);
    if let Some(ch) = s.scene.channels.get_mut(a.channel) {
        if ch.settings.main_mode == ColorMode::Component {
            ch.settings.main_mode = a.previous_mode;
        }
    }
    true
}

/// [`AppCommand::ClearComponents`] and [`AppCommand::ExportComponents`].
pub(super) fn apply(s: &mut AppState, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
    Ok(match cmd {
        AppCommand::ClearComponents => {
            if clear_components(s) {
                CommandOutcome::text("component labels cleared")
            } else {
                CommandOutcome::text("no components to clear")
            }
        }
        AppCommand::ExportComponents { path } => {
            let a = s
                .analysis
                .as_ref()
                .context("no components to export: run components first")?;
            stats::write_table(path, &a.rows)?;
            CommandOutcome::text(format!(
                "wrote {} components of channel {} to {}",
                a.rows.len(),
                a.channel,
                path.display()
            ))
        }
        _ => return Err(crate::app::state::misrouted(cmd)),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn vol(dims: [u32; 3], f: impl Fn(u32, u32, u32) -> u8) -> Volume {
        crate::volume::test_volume_u8(dims, f)
    }

    #[test]
    fn the_table_sorts_by_any_column() {
        let row = |id: u32, n: u64, mean: f64| ComponentStats {
            id,
            pos: [0.0; 3],
            sum_n: n,
            sum_i: 0.0,
            phys_n: 0.0,
            phys_i: 0.0,
            surf_n: 0,
            surf_i: 0.0,
            mean,
            sigma: 0.0,
            min: 0.0,
            max: 0.0,
            dist: 0.0,
            pca_l: 0.0,
            bbox_min: [0; 3],
            bbox_max: [0; 3],
        };
        let rows = vec![
            row(1, 5, 9.0),
            row(2, 50, 1.0),
            row(3, 5, 4.0),
            row(4, 7, 2.5),
        ];
        assert_eq!(sorted_order(&rows, 1, true), vec![1, 3, 0, 2]);
        assert_eq!(sorted_order(&rows, 1, false), vec![0, 2, 3, 1]);
        assert_eq!(sorted_order(&rows, 3, false), vec![1, 3, 2, 0]);
        assert_eq!(sorted_order(&rows, 0, true), vec![3, 2, 1, 0]);
        assert_eq!(TABLE_COLUMNS[1], "Voxels");
    }

    #[test]
    fn intensity_statistics_inside_and_outside_a_mask() {
        let v = vol([4, 1, 1], |x, _, _| [0, 51, 102, 255][x as usize]);
        let s = intensity_stats(&v, None);
        assert_eq!(s.voxels, 4);
        assert!((s.mean - 102.0).abs() < 1e-9);
        assert!((s.max - 255.0).abs() < 1e-9 && s.min == 0.0);
        assert_eq!(s.histogram.iter().sum::<u64>(), 4);
        assert_eq!(s.histogram[HISTOGRAM_BINS - 1], 1);
        let m = Mask {
            dims: [4, 1, 1],
            data: vec![0, 255, 255, 0],
        };
        let s = intensity_stats(&v, Some(&m));
        assert_eq!(s.voxels, 2);
        assert!((s.mean - 76.5).abs() < 1e-9);
        assert!((s.sigma - 25.5).abs() < 1e-9);
    }
}
