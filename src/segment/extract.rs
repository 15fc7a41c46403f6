//! Extraction and deletion of the selection (§4.8): new channels `<name>_EXTRACTED` = data ×
//! mask and `<name>_DELETED` = data × (1 − mask), with the source's render settings; the
//! source is hidden.
//!
//! Output type: 16-bit if the source's `max_value` > 255, else 8-bit (FluoRender's
//! `CreateVolumeResult1`); float stays float. Values are the source's stored values times the
//! fractional mask (`raw · m/255`, rounded) — FluoRender multiplies the *texture* value, which
//! for 16-bit data whose max ≤ 255 would store `raw/65535` into 8 bits, i.e. erase the data;
//! here such data keeps its values (they fit in 8 bits). `max_value` is the source's, so the
//! copied transfer function shows the result exactly as the source.

use super::SegmentError;
use crate::scene::{Scene, SceneChannel};
use crate::volume::{Mask, Volume, Voxels};
use std::sync::Arc;

fn check(vol: &Volume, mask: &Mask) -> Result<(), SegmentError> {
    if vol.dims != mask.dims || mask.data.len() != vol.voxel_count() {
        return Err(SegmentError::MaskDims {
            channel: vol.name.clone(),
            dims: vol.dims,
            mask: mask.dims,
        });
    }
    Ok(())
}

fn apply(vol: &Volume, mask: &Mask, keep_selected: bool, suffix: &str) -> Volume {
    let w = |i: usize| -> f64 {
        let m = mask.data[i] as f64 / 255.0;
        if keep_selected {
            m
        } else {
            1.0 - m
        }
    };
    let to16 = vol.max_value > 255.0;
    let voxels = match &vol.voxels {
        Voxels::F32(v) => Voxels::F32(
            v.iter()
                .enumerate()
                .map(|(i, &x)| (x as f64 * w(i)) as f32)
                .collect(),
        ),
        _ => {
            let val = |i: usize| (vol.raw(i) * w(i)).round();
            if to16 {
                Voxels::U16(
                    (0..vol.voxel_count())
                        .map(|i| val(i).clamp(0.0, 65535.0) as u16)
                        .collect(),
                )
            } else {
                Voxels::U8(
                    (0..vol.voxel_count())
                        .map(|i| val(i).clamp(0.0, 255.0) as u8)
                        .collect(),
                )
            }
        }
    };
    let name = if !keep_selected && vol.name.contains("_DELETED") {
        vol.name.clone()
    } else {
        format!("{}{suffix}", vol.name)
    };
    Volume {
        name,
        dims: vol.dims,
        spacing: vol.spacing,
        unit: vol.unit.clone(),
        voxels,
        max_value: vol.max_value,
    }
}

/// `<name>_EXTRACTED` = data × mask.
pub fn extract_selection(vol: &Volume, mask: &Mask) -> Result<Volume, SegmentError> {
    check(vol, mask)?;
    Ok(apply(vol, mask, true, "_EXTRACTED"))
}

/// `<name>_DELETED` = data × (1 − mask) (a channel already named `_DELETED` keeps its name).
pub fn delete_selection(vol: &Volume, mask: &Mask) -> Result<Volume, SegmentError> {
    check(vol, mask)?;
    Ok(apply(vol, mask, false, "_DELETED"))
}

/// Adds the result of [`extract_selection`] (or [`delete_selection`] when `delete`) of channel
/// `channel` (whose voxels are `vol`) to the scene, in the source's groups, with its settings;
/// hides the source. A deletion of a channel already named `_DELETED` replaces it in place.
/// Returns the index of the new (or replaced) channel.
pub fn add_to_scene(
    scene: &mut Scene,
    channel: usize,
    vol: &Volume,
    mask: &Mask,
    delete: bool,
) -> Result<usize, SegmentError> {
    let result = if delete {
        delete_selection(vol, mask)?
    } else {
        extract_selection(vol, mask)?
    };
    let Some(src) = scene.channels.get(channel).cloned() else {
        return Err(SegmentError::Parameter {
            name: "channel",
            value: channel as f64,
            why: "no such channel in the scene",
        });
    };
    if delete && src.name.contains("_DELETED") {
        scene.channels[channel].source = Arc::new(result);
        return Ok(channel);
    }
    let new = SceneChannel {
        name: result.name.clone(),
        source: Arc::new(result),
        settings: src.settings.clone(),
    };
    scene.channels.push(new);
    let idx = scene.channels.len() - 1;
    for g in &mut scene.groups {
        if g.channels.contains(&channel) {
            g.channels.push(idx);
        }
    }
    scene.channels[channel].settings.visible = false;
    Ok(idx)
}
