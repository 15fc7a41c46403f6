//! Extraction and deletion of the selection (§4.8): new channels `<name>_EXTRACTED` = data ×
//! mask and `<name>_DELETED` = data × (1 − mask), with the source's render settings; the
//! source is hidden. Deleting from a channel already named `_DELETED` replaces it in place.
//!
//! The voxels are computed by [`crate::analysis::calc::apply_mask`] and
//! [`crate::analysis::calc::apply_inverted_mask`] — FluoRender's `VolumeCalculator` types
//! 5/6/7, which its brush's Extract and Delete buttons call (`VolumeSelector::Extract` /
//! `Erase` → `VolumeCalculator::CalculateGroup` → `CalculateSingle` → `CreateVolumeResult1`,
//! `Calculate/VolumeCalculator.cpp`): 16-bit if the source's `max_value` > 255, else 8-bit;
//! float stays float. This module adds the result to a scene as `CalculateSingle` does.

use super::SegmentError;
use crate::analysis::calc;
use crate::scene::{Scene, SceneChannel};
use crate::volume::{Mask, Volume};
use std::sync::Arc;

fn mask_dims(vol: &Volume, mask: &Mask) -> SegmentError {
    SegmentError::MaskDims {
        channel: vol.name.clone(),
        dims: vol.dims,
        mask: mask.dims,
    }
}

/// `<name>_EXTRACTED` = data × mask ([`calc::apply_mask`]).
pub fn extract_selection(vol: &Volume, mask: &Mask) -> Result<Volume, SegmentError> {
    calc::apply_mask(vol, mask).map_err(|_| mask_dims(vol, mask))
}

/// `<name>_DELETED` = data × (1 − mask); a channel already named `_DELETED` keeps its name
/// ([`calc::apply_inverted_mask`]).
pub fn delete_selection(vol: &Volume, mask: &Mask) -> Result<Volume, SegmentError> {
    calc::apply_inverted_mask(vol, mask).map_err(|_| mask_dims(vol, mask))
}

/// Adds the result of [`extract_selection`] (or [`delete_selection`] when `delete`) of channel
/// `channel` (whose voxels are `vol`) to the scene, in the source's groups, with its settings;
/// hides the source (`VolumeCalculator::CalculateSingle`, types 5/6). A deletion from a
/// channel whose name contains `_DELETED` replaces its voxels in place (type 7,
/// [`calc::deletes_in_place`]). Returns the index of the new (or replaced) channel.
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
    if delete && calc::deletes_in_place(&src.name) {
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
