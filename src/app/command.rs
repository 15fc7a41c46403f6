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
        /// Every brush parameter (the brush panel sends these); when given, its threshold
        /// replaces `threshold`.
        #[serde(default)]
        params: Option<crate::segment::BrushParams>,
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
    /// Replace every render setting of a channel (the properties panel).
    SetChannelSettings {
        /// Channel index.
        channel: usize,
        /// The new settings.
        settings: Box<crate::scene::ChannelSettings>,
    },
    /// Change a group: its mix mode, 2-D adjustment (also set on its channels, as FluoRender
    /// does), visibility or name; fields left out stay.
    SetGroup {
        /// Group index.
        group: usize,
        /// Mix mode.
        #[serde(default)]
        mix: Option<crate::scene::MixMode>,
        /// 2-D adjustment.
        #[serde(default)]
        tone: Option<crate::scene::ToneMap>,
        /// Drawn.
        #[serde(default)]
        visible: Option<bool>,
        /// Name.
        #[serde(default)]
        name: Option<String>,
    },
    /// Add an empty group at the end of the layer list.
    AddGroup,
    /// Move a channel to `position` in group `group`'s list (drag in the layer tree).
    MoveChannel {
        /// Channel index.
        channel: usize,
        /// Target group.
        group: usize,
        /// Position in the target group's list (clamped).
        position: usize,
    },
    /// Change view settings; fields left out stay.
    SetView {
        /// View mix mode.
        #[serde(default)]
        mix: Option<crate::scene::MixMode>,
        /// Background colour.
        #[serde(default)]
        background: Option<[f64; 3]>,
        /// View-level 2-D adjustment.
        #[serde(default)]
        tone: Option<crate::scene::ToneMap>,
        /// Depth attenuation.
        #[serde(default)]
        fog: Option<crate::scene::Fog>,
        /// Perspective projection.
        #[serde(default)]
        perspective: Option<bool>,
        /// Perspective angle of view, degrees.
        #[serde(default)]
        aov: Option<f64>,
    },
    /// Put the camera back to the default view of the first channel.
    ResetView,
    /// Set the brush tool (mode, radii, iterations, parameters) the view's painting uses.
    SetBrush {
        /// The tool.
        brush: super::BrushTool,
    },
    /// Save the whole desktop window, panels included, as a PNG (desktop only).
    WindowScreenshot {
        /// File.
        path: PathBuf,
    },
    /// Ask the window system for a new window size (desktop only).
    ResizeWindow {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// Minimise (or restore) the window (desktop only; without a window manager, as under
    /// Xvfb, the request may be ignored).
    MinimizeWindow {
        /// Minimised.
        #[serde(default = "yes")]
        minimized: bool,
    },
    /// Drag the mouse over the render view from `from` to `to` (view pixels) with `button`
    /// held, over `steps` frames, as a person would (desktop only): left rotates (or paints
    /// with the brush on), right or middle pans.
    Drag {
        /// Start, view pixels.
        from: [f64; 2],
        /// End, view pixels.
        to: [f64; 2],
        /// `left`, `right` or `middle` (default left).
        #[serde(default = "default_button")]
        button: String,
        /// Frames the move takes (default 10).
        #[serde(default = "default_steps")]
        steps: u32,
    },
    /// Press and release a key (desktop only): a letter, a digit, `escape`, `enter` or `f12`,
    /// optionally with Ctrl and Shift.
    Key {
        /// The key.
        key: String,
        /// Ctrl held.
        #[serde(default)]
        ctrl: bool,
        /// Shift held.
        #[serde(default)]
        shift: bool,
    },
    /// Quit, as File > Quit does: at once when nothing changed since the last load or save,
    /// else after asking (desktop only).
    Quit,
    /// Bring a tab of the tool panel to the front (desktop only): `properties`, `output`,
    /// `view`, `brush`, or a later panel's name in lower case.
    ShowPanel {
        /// Tab name.
        panel: String,
    },
    /// Set FluoRender 2.34's automatic threshold of the current channel as the brush threshold.
    AutoThreshold,
    /// Extract the current channel's selection into a new channel (`delete`: the channel
    /// without the selection, FluoRender's "Delete").
    Extract {
        /// Delete instead of extract.
        #[serde(default)]
        delete: bool,
    },
    /// Run an OpenCL kernel in FluoRender's `kernel_main` form on the current channel (or
    /// `channel`); the result becomes a new channel `<name>_CL` next to it (or replaces a
    /// channel already named `_CL`). Build errors are reported at the lines of `source`.
    RunKernel {
        /// The kernel's OpenCL C source.
        source: String,
        /// Its file name, for messages (default `kernel.cl`).
        #[serde(default = "default_kernel_name")]
        name: String,
        /// Channel (default: the current one).
        #[serde(default)]
        channel: Option<usize>,
    },
    /// Run a built-in filter (`box`, `gauss`, `median`, `min`, `max`, `sobel`, `laplacian`,
    /// `morph-gradient`, `binarize`, `sharpen`, `background`) on the current channel (or
    /// `channel`), as `run-kernel` does.
    RunFilter {
        /// The filter's name.
        builtin: String,
        /// Channel (default: the current one).
        #[serde(default)]
        channel: Option<usize>,
    },
    /// Save the scene as a FluoRender 2.34 XML project; channels read from no file are written
    /// next to it as NRRD.
    SaveProject {
        /// The `.vrp` file.
        path: PathBuf,
    },
    /// Render a rotation movie as PNG frames `frame_0000.png`… into `dir`: `frames` frames over
    /// `degrees` about the view's `axis`; the camera is put back afterwards.
    ExportMovie {
        /// Output folder (created if needed).
        dir: PathBuf,
        /// Number of frames (default 36).
        #[serde(default = "default_frames")]
        frames: u32,
        /// Total rotation, degrees (default 360).
        #[serde(default = "default_degrees")]
        degrees: f64,
        /// Axis of the view: `x`, `y` (default) or `z`.
        #[serde(default)]
        axis: MovieAxis,
    },
    /// Connected components of the current channel (a job): voxels above `threshold`
    /// (normalized, 1.0 = the channel's maximum), `connectivity` 6, 18 or 26, sizes in voxels,
    /// only inside the channel's selection when `selection`. The labels are shown in the view.
    Components {
        /// Normalized threshold (default 0: every non-zero voxel).
        #[serde(default)]
        threshold: f64,
        /// Neighbours that touch: 6, 18 or 26 (default 26).
        #[serde(default = "default_connectivity")]
        connectivity: u32,
        /// Drop components with fewer voxels.
        #[serde(default)]
        min_size: Option<u64>,
        /// Drop components with more voxels.
        #[serde(default)]
        max_size: Option<u64>,
        /// Only voxels inside the current selection.
        #[serde(default)]
        selection: bool,
    },
    /// Take the component labels off the view.
    ClearComponents,
    /// Write the component table (`.csv` comma-separated, otherwise tab-separated).
    ExportComponents {
        /// File.
        path: PathBuf,
    },
    /// Voxel count, min/max/mean/σ and histogram of the current channel and its selection (a job).
    ChannelStats,
    /// Add a point to the ruler being placed, picked along the view ray through pixel (`x`, `y`)
    /// in the current channel; a line ends after 2 points, a protractor after 3, a locator
    /// after 1, a polyline with [`AppCommand::FinishRuler`].
    AddRulerPoint {
        /// Pixels right.
        x: f64,
        /// Pixels down.
        y: f64,
        /// Ruler kind (default line).
        #[serde(default = "default_ruler_kind")]
        kind: crate::analysis::rulers::RulerKind,
        /// Which voxel along the ray (default the brightest).
        #[serde(default)]
        pick: crate::analysis::pick::RayPick,
    },
    /// End the ruler being placed (a polyline).
    FinishRuler,
    /// Delete ruler `index` (0-based, in the list's order).
    DeleteRuler {
        /// Ruler index.
        index: usize,
    },
    /// Write the rulers: `.json` as a rulers file for `fluorender measure`, otherwise a table
    /// (name, kind, channel, length, unit, angle, points; `.csv` comma-separated).
    ExportRulers {
        /// File.
        path: PathBuf,
    },
}

/// Which part of the application handles a command (one file of `app/state/` each, or the
/// desktop window).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Area {
    /// Loading and saving: the demo atlas, volume files, projects.
    Files,
    /// The current channel and its render settings.
    Channel,
    /// Groups and the layer list.
    Layers,
    /// Camera and view settings.
    View,
    /// The brush: strokes, undo, the mask, extraction.
    Brush,
    /// Rendered output: screenshots and movies (they need a GL context).
    Output,
    /// OpenCL kernels and built-in filters.
    Tools,
    /// Components, channel statistics, rulers.
    Analysis,
    /// The desktop window itself (its screenshot, size, panels, synthetic input, quitting).
    Window,
}

/// What a command leaves as it was.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    /// It changes the rendered scene (a redraw) and what a save would write.
    Changes,
    /// It changes only what is drawn over the view (rulers), which a save writes.
    Overlay,
    /// It changes neither: it looks (screenshots, saves, statistics) or sets a tool.
    Nothing,
}

/// Everything the application knows about a command besides its fields, in one place
/// ([`AppCommand::info`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CommandInfo {
    /// Its name: the `"action"` of a script line, the log's and the status bar's word for it.
    pub name: &'static str,
    /// Which part of the application handles it.
    pub area: Area,
    /// It runs as a job off the UI thread ([`super::AppState::prepare`]), its result applied
    /// when done.
    pub job: bool,
    /// What it changes.
    pub effect: Effect,
}

impl AppCommand {
    /// The command's name, area, whether it is a job and what it changes: one row per command.
    pub fn info(&self) -> CommandInfo {
        use AppCommand as C;
        use Area::*;
        use Effect::*;
        let (name, area, job, effect) = match self {
            C::LoadDemo { .. } => ("load-demo", Files, true, Changes),
            C::Load { .. } => ("load", Files, true, Changes),
            C::OpenProject { .. } => ("open-project", Files, true, Changes),
            C::SaveProject { .. } => ("save-project", Files, true, Nothing),
            C::SelectChannel { .. } => ("select-channel", Channel, false, Nothing),
            C::SetVisible { .. } => ("set-visible", Channel, false, Changes),
            C::SetProperty { .. } => ("set-property", Channel, false, Changes),
            C::SetChannelSettings { .. } => ("set-channel-settings", Channel, false, Changes),
            C::SetGroup { .. } => ("set-group", Layers, false, Changes),
            C::AddGroup => ("add-group", Layers, false, Changes),
            C::MoveChannel { .. } => ("move-channel", Layers, false, Changes),
            C::Orbit { .. } => ("orbit", View, false, Changes),
            C::Pan { .. } => ("pan", View, false, Changes),
            C::Zoom { .. } => ("zoom", View, false, Changes),
            C::SetView { .. } => ("set-view", View, false, Changes),
            C::ResetView => ("reset-view", View, false, Changes),
            C::Paint { .. } => ("paint", Brush, false, Changes),
            C::Undo => ("undo", Brush, false, Changes),
            C::Redo => ("redo", Brush, false, Changes),
            C::SaveMask { .. } => ("save-mask", Brush, false, Nothing),
            C::SetBrush { .. } => ("set-brush", Brush, false, Nothing),
            C::AutoThreshold => ("auto-threshold", Brush, false, Changes),
            C::Extract { .. } => ("extract", Brush, true, Changes),
            C::Screenshot { .. } => ("screenshot", Output, false, Nothing),
            C::ExportMovie { .. } => ("export-movie", Output, false, Nothing),
            C::RunKernel { .. } => ("run-kernel", Tools, true, Changes),
            C::RunFilter { .. } => ("run-filter", Tools, true, Changes),
            C::Components { .. } => ("components", Analysis, true, Changes),
            C::ClearComponents => ("clear-components", Analysis, false, Changes),
            C::ExportComponents { .. } => ("export-components", Analysis, false, Nothing),
            C::ChannelStats => ("channel-stats", Analysis, true, Nothing),
            C::AddRulerPoint { .. } => ("add-ruler-point", Analysis, false, Overlay),
            C::FinishRuler => ("finish-ruler", Analysis, false, Overlay),
            C::DeleteRuler { .. } => ("delete-ruler", Analysis, false, Overlay),
            C::ExportRulers { .. } => ("export-rulers", Analysis, false, Nothing),
            C::WindowScreenshot { .. } => ("window-screenshot", Window, false, Nothing),
            C::ResizeWindow { .. } => ("resize-window", Window, false, Nothing),
            C::MinimizeWindow { .. } => ("minimize-window", Window, false, Nothing),
            C::Drag { .. } => ("drag", Window, false, Nothing),
            C::Key { .. } => ("key", Window, false, Nothing),
            C::Quit => ("quit", Window, false, Nothing),
            C::ShowPanel { .. } => ("show-panel", Window, false, Nothing),
        };
        CommandInfo {
            name,
            area,
            job,
            effect,
        }
    }

    /// The command's name (its script `"action"`).
    pub fn name(&self) -> &'static str {
        self.info().name
    }

    /// Whether it runs as a job off the UI thread ([`super::AppState::prepare`]).
    pub fn is_job(&self) -> bool {
        self.info().job
    }

    /// Whether only the desktop window can run it.
    pub fn needs_window(&self) -> bool {
        self.info().area == Area::Window
    }

    /// Whether it renders the view (screenshots, movies), so needs a GL context.
    pub fn needs_gl(&self) -> bool {
        self.info().area == Area::Output
    }

    /// Whether the command needs no redraw: it only looks (screenshots, saving) or changes
    /// what is drawn over the view (rulers), and leaves the rendered scene as it was. Whether
    /// it changes what a save would write is [`Self::keeps_project`].
    pub fn keeps_scene(&self) -> bool {
        self.info().effect != Effect::Changes
    }

    /// Whether the command changes nothing the user would lose by closing without saving
    /// (`AppState::modified` stays as it was): [`Self::keeps_scene`] less the ruler edits,
    /// which projects save.
    pub fn keeps_project(&self) -> bool {
        self.info().effect == Effect::Nothing
    }
}

/// The view axis a movie rotates about.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum MovieAxis {
    /// The view's horizontal axis.
    X,
    /// The view's vertical axis.
    #[default]
    Y,
    /// The viewing direction.
    Z,
}

fn default_kernel_name() -> String {
    "kernel.cl".into()
}
fn default_frames() -> u32 {
    36
}
fn default_degrees() -> f64 {
    360.0
}
fn default_button() -> String {
    "left".into()
}
fn default_steps() -> u32 {
    10
}
fn yes() -> bool {
    true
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
fn default_connectivity() -> u32 {
    26
}
fn default_ruler_kind() -> crate::analysis::rulers::RulerKind {
    crate::analysis::rulers::RulerKind::Line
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

    /// One command of every kind (`info`'s match makes the compiler ask for a row of each;
    /// this list is what checks the rows against the serde names).
    fn one_of_each() -> Vec<AppCommand> {
        use AppCommand as C;
        let p = || PathBuf::from("x");
        vec![
            C::LoadDemo { channels: 2 },
            C::Load { paths: vec![p()] },
            C::OpenProject { path: p() },
            C::SaveProject { path: p() },
            C::SelectChannel { index: 0 },
            C::SetVisible {
                channel: 0,
                visible: true,
            },
            C::SetProperty {
                channel: None,
                property: "gamma".into(),
                value: 1.0.into(),
            },
            C::SetChannelSettings {
                channel: 0,
                settings: Box::default(),
            },
            C::SetGroup {
                group: 0,
                mix: None,
                tone: None,
                visible: None,
                name: None,
            },
            C::AddGroup,
            C::MoveChannel {
                channel: 0,
                group: 0,
                position: 0,
            },
            C::Orbit { dx: 1.0, dy: 0.0 },
            C::Pan { dx: 1.0, dy: 0.0 },
            C::Zoom { factor: 2.0 },
            C::SetView {
                mix: None,
                background: None,
                tone: None,
                fog: None,
                perspective: None,
                aov: None,
            },
            C::ResetView,
            C::Paint {
                mode: crate::segment::SelectMode::Select,
                r1: 1.0,
                r2: 2.0,
                points: Vec::new(),
                iterations: 1,
                threshold: 0.1,
                params: None,
            },
            C::Undo,
            C::Redo,
            C::SaveMask { path: p() },
            C::SetBrush {
                brush: Default::default(),
            },
            C::AutoThreshold,
            C::Extract { delete: false },
            C::Screenshot { path: p() },
            C::ExportMovie {
                dir: p(),
                frames: 2,
                degrees: 90.0,
                axis: MovieAxis::Y,
            },
            C::RunKernel {
                source: String::new(),
                name: "k.cl".into(),
                channel: None,
            },
            C::RunFilter {
                builtin: "box".into(),
                channel: None,
            },
            C::Components {
                threshold: 0.0,
                connectivity: 26,
                min_size: None,
                max_size: None,
                selection: false,
            },
            C::ClearComponents,
            C::ExportComponents { path: p() },
            C::ChannelStats,
            C::AddRulerPoint {
                x: 0.0,
                y: 0.0,
                kind: crate::analysis::rulers::RulerKind::Line,
                pick: Default::default(),
            },
            C::FinishRuler,
            C::DeleteRuler { index: 0 },
            C::ExportRulers { path: p() },
            C::WindowScreenshot { path: p() },
            C::ResizeWindow {
                width: 1,
                height: 1,
            },
            C::MinimizeWindow { minimized: true },
            C::Drag {
                from: [0.0; 2],
                to: [1.0; 2],
                button: "left".into(),
                steps: 1,
            },
            C::Key {
                key: "a".into(),
                ctrl: false,
                shift: false,
            },
            C::Quit,
            C::ShowPanel {
                panel: "view".into(),
            },
        ]
    }

    #[test]
    fn every_name_is_its_script_action_and_every_command_round_trips() {
        let all = one_of_each();
        let mut names: Vec<&str> = all.iter().map(|c| c.name()).collect();
        for c in &all {
            let v = serde_json::to_value(c).unwrap();
            assert_eq!(v["action"], c.name(), "{c:?}");
            assert_eq!(&serde_json::from_value::<AppCommand>(v).unwrap(), c);
            // Window commands neither run as jobs nor change the scene.
            if c.needs_window() {
                assert!(!c.is_job() && c.keeps_project(), "{}", c.name());
            }
        }
        names.sort();
        names.dedup();
        assert_eq!(
            names.len(),
            all.len(),
            "one sample per command, no name twice"
        );
    }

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
