//! UI actions as data (serde: one JSON object per action, `"action"` names it).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One action of the UI (or a script line).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "kebab-case", deny_unknown_fields)]
pub enum AppCommand {
    /// Replace the scene with the embedded demo atlas of `channels` channels.
    LoadDemo {
        /// Number of demo channels (default 96).
        #[serde(default = "default_demo")]
        channels: usize,
    },
    /// Replace the scene with the channels of these volume files.
    Load {
        /// Files (TIFF, NRRD, …).
        paths: Vec<PathBuf>,
    },
    /// Replace the scene with a FluoRender project.
    OpenProject {
        /// The `.vrp` file.
        path: PathBuf,
    },
    /// Make a channel the current one (properties and the brush act on it).
    SelectChannel {
        /// Channel index.
        index: usize,
    },
    /// Show or hide a channel.
    SetVisible {
        /// Channel index.
        channel: usize,
        /// Shown.
        visible: bool,
    },
    /// Set a render property of the current channel (or `channel`): `gamma`, `alpha`,
    /// `luminance`, `lo_thresh`, `hi_thresh`, `sample_rate`, `mode` ("dvr"/"mip"),
    /// `colormap` (id), `shading`, `shadow`, `invert`, `color` ([r, g, b]).
    SetProperty {
        /// Channel (default: the current one).
        #[serde(default)]
        channel: Option<usize>,
        /// Property name.
        property: String,
        /// New value.
        value: serde_json::Value,
    },
    /// Rotate the camera by degrees (left drag).
    Orbit {
        /// Degrees about the view's up axis.
        dx: f64,
        /// Degrees about the view's right axis.
        dy: f64,
    },
    /// Pan by pixels of the view (right or middle drag).
    Pan {
        /// Pixels right.
        dx: f64,
        /// Pixels down.
        dy: f64,
    },
    /// Multiply the zoom (wheel).
    Zoom {
        /// Factor.
        factor: f64,
    },
    /// Paint a brush stroke on the view at pixel coordinates (origin top-left).
    Paint {
        /// Brush mode (default select).
        #[serde(default = "default_mode")]
        mode: crate::segment::SelectMode,
        /// Seed radius, pixels.
        r1: f64,
        /// Grow radius, pixels.
        r2: f64,
        /// Points `[x, y]` or `[x, y, pressure]`.
        points: Vec<Vec<f64>>,
        /// Iterations (default 10).
        #[serde(default = "default_iterations")]
        iterations: u32,
        /// Threshold, normalized (default 0.3).
        #[serde(default = "default_threshold")]
        threshold: f64,
    },
    /// Undo the last brush operation of the current channel.
    Undo,
    /// Redo it.
    Redo,
    /// Save the current channel's mask (.msk / .nrrd / .tif).
    SaveMask {
        /// File.
        path: PathBuf,
    },
    /// Render the view to a PNG.
    Screenshot {
        /// File.
        path: PathBuf,
    },
}

fn default_demo() -> usize {
    crate::volume::demo::DEFAULT_CHANNELS
}
fn default_mode() -> crate::segment::SelectMode {
    crate::segment::SelectMode::Select
}
fn default_iterations() -> u32 {
    10
}
fn default_threshold() -> f64 {
    0.3
}

/// A script: the view size and the actions, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    /// View size in pixels (default 512×512).
    #[serde(default = "default_size")]
    pub size: [u32; 2],
    /// The actions.
    pub actions: Vec<AppCommand>,
}

fn default_size() -> [u32; 2] {
    [512, 512]
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_documented_form() {
        let s: Script = serde_json::from_str(
            r#"{ "size": [64, 48], "actions": [
                { "action": "load-demo", "channels": 4 },
                { "action": "select-channel", "index": 2 },
                { "action": "set-property", "property": "gamma", "value": 1.2 },
                { "action": "paint", "r1": 5, "r2": 10, "points": [[10, 12], [14, 12, 0.8]] },
                { "action": "undo" },
                { "action": "screenshot", "path": "out.png" } ] }"#,
        )
        .unwrap();
        assert_eq!(s.size, [64, 48]);
        assert_eq!(s.actions.len(), 6);
        assert_eq!(s.actions[0], AppCommand::LoadDemo { channels: 4 });
        assert!(
            serde_json::from_str::<Script>(r#"{ "actions": [ { "action": "fly" } ] }"#).is_err()
        );
    }
}
